//! The tables the CLI and the explorer both write: the same columns, the
//! same number format ([`crate::csv::CsvOut`]).

use eca_core::properties::VirtualCamera;
use eca_core::{DepthOfField, PlaneZ, Position};

use crate::csv::CsvOut;
use crate::error::Result;

crate::columns! {
    /// The columns of the per-camera table, (`eca cameras`; docs/model.md, "CSV output").
    ///
    /// Positions on a plane at infinity are slopes `dx/dz`: a centre at
    /// infinity has `center_z_mm = inf`, an empty `center_x_mm` and its
    /// direction in `center_slope`; a finite centre has an empty `center_slope`.
    /// A virtual sensor at infinity has `sensor_z_mm = inf` and slopes in the
    /// sensor x columns (and a slope pitch in `pixel_pitch_mm`; likewise
    /// `aperture_pitch_mm` for a centre at infinity).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum CameraColumn {
        Camera => "camera",
        CenterX => "center_x_mm",
        CenterZ => "center_z_mm",
        CenterSlope => "center_slope",
        SensorZ => "sensor_z_mm",
        SensorCenterX => "sensor_center_x_mm",
        SensorMinX => "sensor_min_x_mm",
        SensorMaxX => "sensor_max_x_mm",
        AperturePitch => "aperture_pitch_mm",
        PixelPitch => "pixel_pitch_mm",
        Pixels => "pixels",
        ViewDirection => "view_direction_deg",
        AngleOfView => "angle_of_view_deg",
        DofNear => "dof_near_z_mm",
        DofFar => "dof_far_z_mm",
        Dof => "dof_mm",
        DofStatus => "dof_status",
    }
}

impl CameraColumn {
    /// Whether the column needs the camera's properties computed (the index
    /// and the depth of field, common to the whole ECA, do not).
    pub fn needs_camera(self) -> bool {
        !matches!(
            self,
            CameraColumn::Camera
                | CameraColumn::DofNear
                | CameraColumn::DofFar
                | CameraColumn::Dof
                | CameraColumn::DofStatus
        )
    }
}

/// Writes the cell of column `c` for camera `index` (`cam`: its properties,
/// when a column needs them; `dof`: the depth of field of the ECA).
#[inline]
pub fn camera_cell(
    out: &mut CsvOut<'_>,
    c: CameraColumn,
    index: usize,
    cam: Option<&VirtualCamera>,
    dof: &DepthOfField,
) -> Result<()> {
    use CameraColumn as C;
    match c {
        C::Camera => return out.u64(index as u64),
        C::DofNear => return out.ext(dof.near),
        C::DofFar => return out.ext(dof.far),
        C::Dof => return out.ext(dof.total),
        C::DofStatus => return out.str(dof.status.as_str()),
        _ => {}
    }
    let Some(v) = cam else {
        return out.empty();
    };
    match c {
        C::CenterX => out.opt_f64(match v.centre {
            Position::Finite { x, .. } => Some(x),
            Position::AtInfinity { .. } => None,
        }),
        C::CenterZ => out.f64(v.centre.plane().to_f64()),
        C::CenterSlope => out.opt_f64(match v.centre {
            Position::Finite { .. } => None,
            Position::AtInfinity { slope } => Some(slope),
        }),
        C::SensorZ => out.f64(match v.sensor.plane {
            PlaneZ::Finite(z) => z,
            PlaneZ::Infinity => f64::INFINITY,
        }),
        C::SensorCenterX => out.f64(v.sensor.centre),
        C::SensorMinX => out.f64(v.sensor.min),
        C::SensorMaxX => out.f64(v.sensor.max),
        C::AperturePitch => out.f64(v.aperture_pitch),
        C::PixelPitch => out.f64(v.sensor.pixel_pitch),
        C::Pixels => out.u64(u64::from(v.sensor.pixels)),
        C::ViewDirection => out.f64(v.view_direction.to_degrees()),
        C::AngleOfView => out.f64(v.angle_of_view.to_degrees()),
        C::Camera | C::DofNear | C::DofFar | C::Dof | C::DofStatus => out.empty(),
    }
}

/// Writes a whole camera table (header and one row per camera) of
/// `cameras` with columns `cols`, each camera's own depth of field in the
/// DOF columns.
///
/// ```
/// use eca_core::{CameraSpec, Eca};
/// use eca_io::columns::Column;
/// use eca_io::tables::{CameraColumn, write_cameras};
/// let eca = Eca::new(&CameraSpec::table_i_afocal().validate()?);
/// let mut bytes = Vec::new();
/// let mut out = eca_io::csv::CsvOut::new(Box::new(&mut bytes));
/// write_cameras(&mut out, CameraColumn::ALL, eca.cameras())?;
/// out.finish()?;
/// let text = String::from_utf8(bytes).unwrap();
/// assert!(text.starts_with("camera,center_x_mm,"));
/// assert_eq!(text.lines().count(), 1 + eca.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_cameras(
    out: &mut CsvOut<'_>,
    cols: &[CameraColumn],
    cameras: impl IntoIterator<Item = VirtualCamera>,
) -> Result<()> {
    use crate::columns::Column;
    let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
    out.header(&names)?;
    for (i, cam) in cameras.into_iter().enumerate() {
        for &c in cols {
            camera_cell(out, c, i, Some(&cam), &cam.depth_of_field)?;
        }
        out.end_row()?;
    }
    Ok(())
}

crate::columns! {
    /// The columns of the per-camera table of a two-dimensional lattice
    /// (`eca cameras` on a hexagonal, rotated or multi-focus camera;
    /// docs/model.md, "Two-dimensional cameras").
    ///
    /// The x columns keep the names of the section table; each has its y
    /// twin. `lens_i`, `lens_j` name the lens (per-lens cameras), `offset_u`,
    /// `offset_v` the pixel offset (sub-aperture cameras); the others are
    /// empty. `view_angle_from_axis_deg` is the angle of the view direction
    /// from the axis; `solid_angle_sr` the field of view's solid angle.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum LatticeColumn {
        Camera => "camera",
        LensI => "lens_i",
        LensJ => "lens_j",
        OffsetU => "offset_u",
        OffsetV => "offset_v",
        LensType => "lens_type",
        CenterX => "center_x_mm",
        CenterY => "center_y_mm",
        CenterZ => "center_z_mm",
        CenterSlope => "center_slope",
        CenterSlopeY => "center_slope_y",
        SensorZ => "sensor_z_mm",
        SensorCenterX => "sensor_center_x_mm",
        SensorCenterY => "sensor_center_y_mm",
        SensorMinX => "sensor_min_x_mm",
        SensorMaxX => "sensor_max_x_mm",
        SensorMinY => "sensor_min_y_mm",
        SensorMaxY => "sensor_max_y_mm",
        PixelPitch => "pixel_pitch_mm",
        PixelPitchY => "pixel_pitch_y_mm",
        Pixels => "pixels",
        ViewDirection => "view_direction_deg",
        ViewDirectionY => "view_direction_y_deg",
        ViewAngleFromAxis => "view_angle_from_axis_deg",
        AngleOfView => "angle_of_view_deg",
        AngleOfViewY => "angle_of_view_y_deg",
        SolidAngle => "solid_angle_sr",
        DofNear => "dof_near_z_mm",
        DofFar => "dof_far_z_mm",
        Dof => "dof_mm",
        DofStatus => "dof_status",
    }
}

/// Writes the cell of column `c` for the lattice camera `cam`.
pub fn lattice_cell(
    out: &mut CsvOut<'_>,
    c: LatticeColumn,
    cam: &eca_core::lattice_eca::LatticeCamera,
) -> Result<()> {
    use LatticeColumn as C;
    let finite = |p: Position| match p {
        Position::Finite { x, .. } => Some(x),
        Position::AtInfinity { .. } => None,
    };
    let slope = |p: Position| match p {
        Position::Finite { .. } => None,
        Position::AtInfinity { slope } => Some(slope),
    };
    let (x, y) = (&cam.x, &cam.y);
    let dof = &cam.depth_of_field;
    match c {
        C::Camera => out.u64(cam.index),
        C::LensI => opt_i64(out, cam.lens.map(|l| l.i)),
        C::LensJ => opt_i64(out, cam.lens.map(|l| l.j)),
        C::OffsetU => opt_i64(out, cam.offset.map(|o| o.0)),
        C::OffsetV => opt_i64(out, cam.offset.map(|o| o.1)),
        C::LensType => out.u64(u64::from(cam.lens_type)),
        C::CenterX => out.opt_f64(finite(x.centre)),
        C::CenterY => out.opt_f64(finite(y.centre)),
        C::CenterZ => out.f64(x.centre.plane().to_f64()),
        C::CenterSlope => out.opt_f64(slope(x.centre)),
        C::CenterSlopeY => out.opt_f64(slope(y.centre)),
        C::SensorZ => out.f64(x.sensor.plane.to_f64()),
        C::SensorCenterX => out.f64(x.sensor.centre),
        C::SensorCenterY => out.f64(y.sensor.centre),
        C::SensorMinX => out.f64(x.sensor.min),
        C::SensorMaxX => out.f64(x.sensor.max),
        C::SensorMinY => out.f64(y.sensor.min),
        C::SensorMaxY => out.f64(y.sensor.max),
        C::PixelPitch => out.f64(x.sensor.pixel_pitch),
        C::PixelPitchY => out.f64(y.sensor.pixel_pitch),
        C::Pixels => out.u64(cam.pixels),
        C::ViewDirection => out.f64(x.view_direction.to_degrees()),
        C::ViewDirectionY => out.f64(y.view_direction.to_degrees()),
        C::ViewAngleFromAxis => out.f64(cam.angle_from_axis().to_degrees()),
        C::AngleOfView => out.f64(x.angle_of_view.to_degrees()),
        C::AngleOfViewY => out.f64(y.angle_of_view.to_degrees()),
        C::SolidAngle => out.f64(cam.solid_angle),
        C::DofNear => out.ext(dof.near),
        C::DofFar => out.ext(dof.far),
        C::Dof => out.ext(dof.total),
        C::DofStatus => out.str(dof.status.as_str()),
    }
}

fn opt_i64(out: &mut CsvOut<'_>, v: Option<i64>) -> Result<()> {
    match v {
        Some(v) => out.i64(v),
        None => out.empty(),
    }
}
