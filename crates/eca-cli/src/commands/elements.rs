//! `eca elements`: one row per two-aperture element.

use eca_core::eca::TwoApertureElement;
use eca_core::homogeneous::HPoint;

use super::{AnyEca, load_model, write_table};
use crate::args::CamerasArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::Result;

eca_io::columns! {
    /// The columns of the element table. Image positions are `x` on their plane
    /// (a slope `dx/dz` when the plane is at infinity, with `_z_mm = inf`).
    /// `fraction` is the part of the DMU element's aperture that rays from the
    /// pixel centre get through (1 without vignetting), and
    /// `effective_lo_mm`/`effective_hi_mm` that part on the DMU plane.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum ElementColumn {
        Camera => "camera",
        DmuElement => "dmu_element",
        Pixel => "pixel",
        Fraction => "fraction",
        EffectiveLo => "effective_lo_mm",
        EffectiveHi => "effective_hi_mm",
        PixelImageX => "pixel_image_x_mm",
        PixelImageZ => "pixel_image_z_mm",
        DmuImageX => "dmu_image_x_mm",
        DmuImageZ => "dmu_image_z_mm",
    }
}

fn on_plane(p: HPoint) -> (f64, f64) {
    match p.to_cartesian() {
        Some((x, z)) => (x, z),
        None => (if p.z == 0.0 { 0.0 } else { p.x / p.z }, f64::INFINITY),
    }
}

struct Row {
    camera: usize,
    element: u32,
    pixel: u32,
    fraction: f64,
    effective: (f64, f64),
    geo: Option<TwoApertureElement>,
}

fn write_row(out: &mut CsvOut<'_>, cols: &[ElementColumn], r: &Row) -> Result<()> {
    for &c in cols {
        let g = r.geo.as_ref();
        match c {
            ElementColumn::Camera => out.u64(r.camera as u64)?,
            ElementColumn::DmuElement => out.u64(u64::from(r.element))?,
            ElementColumn::Pixel => out.u64(u64::from(r.pixel))?,
            ElementColumn::Fraction => out.f64(r.fraction)?,
            ElementColumn::EffectiveLo => out.f64(r.effective.0)?,
            ElementColumn::EffectiveHi => out.f64(r.effective.1)?,
            ElementColumn::PixelImageX => out.opt_f64(g.map(|g| on_plane(g.pixel_centre).0))?,
            ElementColumn::PixelImageZ => out.opt_f64(g.map(|g| on_plane(g.pixel_centre).1))?,
            ElementColumn::DmuImageX => out.opt_f64(g.map(|g| on_plane(g.dmu_centre).0))?,
            ElementColumn::DmuImageZ => out.opt_f64(g.map(|g| on_plane(g.dmu_centre).1))?,
        }
    }
    out.end_row()
}

pub(super) fn run(args: CamerasArgs) -> Result<()> {
    super::no_lens_type(&args, "elements")?;
    let cols = columns::select::<ElementColumn>(args.columns.columns.as_deref(), "elements", &[])?;
    let need_geo = cols.iter().any(|c| {
        matches!(
            c,
            ElementColumn::PixelImageX
                | ElementColumn::PixelImageZ
                | ElementColumn::DmuImageX
                | ElementColumn::DmuImageZ
        )
    });
    let (_, model) = load_model(&args.source)?;
    if matches!(model, AnyEca::Lattice(_)) {
        return Err(super::not_for_lattice("elements"));
    }
    write_table(&args.output, |out, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        match &model {
            AnyEca::MicroLens(eca) => {
                let c = eca.camera_spec();
                for i in 0..eca.len() {
                    for (t, v) in eca.camera_elements(i) {
                        let centre = c.lens_centre(t);
                        let half = 0.5 * c.mla_pitch();
                        let r = Row {
                            camera: i,
                            element: t,
                            pixel: v,
                            fraction: 1.0,
                            effective: (centre - half, centre + half),
                            geo: need_geo.then(|| eca.element_of(t, v)),
                        };
                        write_row(out, &cols, &r)?;
                    }
                }
            }
            AnyEca::Design(d) => {
                for (i, cam) in d.cameras().iter().enumerate() {
                    for e in &d.elements()[cam.elements.0..cam.elements.1] {
                        let r = Row {
                            camera: i,
                            element: e.element,
                            pixel: e.pixel,
                            fraction: e.fraction,
                            effective: e.effective,
                            geo: need_geo.then(|| d.element_geometry(e)),
                        };
                        write_row(out, &cols, &r)?;
                    }
                }
            }
            AnyEca::Lattice(_) => unreachable!("rejected above"),
        }
        Ok(())
    })
}
