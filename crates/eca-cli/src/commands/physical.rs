//! `eca physical`: the equivalent physical camera array (paper Sec. VII-A).
//!
//! The ECA fixes each virtual camera's centre, aperture and object-side
//! pixel footprint, not its focal length. For a chosen focal length this
//! prints, per virtual camera, the real camera that samples the same rays:
//! a thin lens of that focal length at the centre, with the camera's
//! aperture, and a sensor at `sensor_distance_mm` behind it with pixels
//! `pixel_pitch_mm` apart ([`eca_core::PhysicalCamera`]). Cameras whose
//! centre is at infinity have no such camera: their row has empty cells.

use super::{load_model, write_table};
use crate::args::PhysicalArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

eca_io::columns! {
    /// The columns of `eca physical`.
    ///
    /// * `camera`: the virtual camera index.
    /// * `center_x_mm`, `center_z_mm`: the lens position (the camera centre).
    /// * `aperture_mm`: lens diameter (the virtual camera's aperture width).
    /// * `f_number`: focal length / aperture.
    /// * `sensor_distance_mm`: sensor behind the lens (`inf` when the
    ///   virtual-sensor plane is one focal length away; negative: not
    ///   realisable).
    /// * `pixel_pitch_mm`: signed pitch of the physical pixels.
    /// * `realisable`: `true` when the sensor distance is finite and positive.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum PhysicalColumn {
        Camera => "camera",
        CenterX => "center_x_mm",
        CenterZ => "center_z_mm",
        Aperture => "aperture_mm",
        FNumber => "f_number",
        SensorDistance => "sensor_distance_mm",
        PixelPitch => "pixel_pitch_mm",
        Realisable => "realisable",
    }
}

/// Parses `--focal-length`.
fn focal_length(text: &str) -> Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(f) if f.is_finite() && f != 0.0 => Ok(f),
        _ => Err(CliError::input(format!(
            "--focal-length {text}: not allowed; allowed: a finite, nonzero length in mm"
        ))),
    }
}

pub(super) fn run(args: PhysicalArgs) -> Result<()> {
    let f = focal_length(&args.focal_length)?;
    let cols = columns::select::<PhysicalColumn>(args.columns.columns.as_deref(), "physical", &[])?;
    let (_, model) = load_model(&args.source)?;
    let cameras: Vec<_> = model.cameras().collect();
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        for (i, cam) in cameras.iter().enumerate() {
            let p = cam.physical(f);
            for &c in &cols {
                match (c, &p) {
                    (PhysicalColumn::Camera, _) => out.u64(i as u64)?,
                    (_, None) => out.empty()?,
                    (PhysicalColumn::CenterX, Some(p)) => out.f64(p.centre.0)?,
                    (PhysicalColumn::CenterZ, Some(p)) => out.f64(p.centre.1)?,
                    (PhysicalColumn::Aperture, Some(p)) => out.f64(p.aperture)?,
                    (PhysicalColumn::FNumber, Some(p)) => out.f64(p.f_number)?,
                    (PhysicalColumn::SensorDistance, Some(p)) => out.ext(p.sensor_distance)?,
                    (PhysicalColumn::PixelPitch, Some(p)) => out.ext(p.pixel_pitch)?,
                    (PhysicalColumn::Realisable, Some(p)) => {
                        out.str(if p.realisable { "true" } else { "false" })?
                    }
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}
