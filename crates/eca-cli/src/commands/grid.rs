//! `eca grid`: the two-dimensional grid of virtual cameras.

use eca_core::design::DesignEca;
use eca_core::grid::grid_lazy;
use eca_core::{Eca, VirtualCamera};

use super::{AnyEca, load_model, write_table};
use crate::args::CamerasArgs;
use crate::columns::{self, Column};
use crate::config::Validated;
use crate::error::{CliError, Result};

eca_io::columns! {
    /// The columns of the grid table: one row per camera `(camera_x,
    /// camera_y)`, row by row. On a centre plane at infinity (`center_z_mm =
    /// inf`) the centre columns hold the direction slopes `dx/dz`, `dy/dz`.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum GridColumn {
        CameraX => "camera_x",
        CameraY => "camera_y",
        CenterX => "center_x_mm",
        CenterY => "center_y_mm",
        CenterZ => "center_z_mm",
        ViewDirectionX => "view_direction_x_deg",
        ViewDirectionY => "view_direction_y_deg",
        AngleOfViewX => "angle_of_view_x_deg",
        AngleOfViewY => "angle_of_view_y_deg",
        PixelsX => "pixels_x",
        PixelsY => "pixels_y",
    }
}

fn no_y() -> CliError {
    CliError::input(
        "this camera has no y extent; allowed: a config with sensor.pixels_y and mla.lenses_y \
         (micro-lens cameras) or dmu.count_y / dmu.centres_y (general designs)",
    )
}

pub(super) fn run(args: CamerasArgs) -> Result<()> {
    super::no_lens_type(&args, "grid")?;
    let cols = columns::select::<GridColumn>(args.columns.columns.as_deref(), "grid", &[])?;
    let (validated, model) = load_model(&args.source)?;
    if matches!(model, AnyEca::Lattice(_)) {
        return Err(super::not_for_lattice("grid"));
    }
    // The micro-lens sections are lazy (a camera in O(1), nothing stored);
    // a design's are stored by the general path anyway.
    let (ex, ey, dx, dy): (
        Option<&Eca>,
        Option<Eca>,
        Vec<VirtualCamera>,
        Vec<VirtualCamera>,
    ) = match (&validated, &model) {
        (Validated::MicroLens(c), AnyEca::MicroLens(ex)) => {
            let cy = c.y_camera().ok_or_else(no_y)?;
            (Some(ex), Some(Eca::new(&cy)), Vec::new(), Vec::new())
        }
        (Validated::Design(d), AnyEca::Design(dx)) => {
            let dy = DesignEca::new_y(d).ok_or_else(no_y)?;
            if !dy.existence().exact {
                crate::error::warn(format_args!("(y section) {}", dy.existence().reason()));
            }
            (
                None,
                None,
                dx.cameras().iter().map(|c| c.camera).collect(),
                dy.cameras().iter().map(|c| c.camera).collect(),
            )
        }
        _ => {
            return Err(CliError::failure(
                "internal error: model and description differ",
            ));
        }
    };
    let (nx, ny) = match (ex, &ey) {
        (Some(ex), Some(ey)) => (ex.len(), ey.len()),
        _ => (dx.len(), dy.len()),
    };
    let x = |i: usize| match ex {
        Some(e) => e.camera(i),
        None => dx.get(i).copied(),
    };
    let y = |j: usize| match &ey {
        Some(e) => e.camera(j),
        None => dy.get(j).copied(),
    };
    // Each section's cameras share one centre plane: compare the first ones.
    if let (Some(cx), Some(cy)) = (x(0), y(0))
        && grid_lazy(1, 1, |_| Some(cx), |_| Some(cy)).next().is_none()
    {
        // Say why instead of printing a header alone.
        let plane = |c: &VirtualCamera| match c.centre.plane() {
            eca_core::PlaneZ::Finite(z) => format!("z = {} mm", eca_core::spec::Num(z)),
            eca_core::PlaneZ::Infinity => "infinity".to_owned(),
        };
        return Err(CliError::input(format!(
            "no two-dimensional camera: the x section's cameras are centred at {} and the y \
             section's at {}, and a camera of the grid needs one centre for both (an afocal \
             camera gets its Q_W-centred ECA only along a direction with a whole number of \
             pixels per lens, and falls back to the P_W-centred one along the other); allowed: \
             sections whose centres share a plane, e.g. eca.afocal_centre = \"pw\" for the \
             P_W-centred grid",
            plane(&cx),
            plane(&cy)
        )));
    }
    write_table(&args.output, |out, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        for g in grid_lazy(nx, ny, x, y) {
            for &c in &cols {
                match c {
                    GridColumn::CameraX => out.u64(u64::from(g.ix))?,
                    GridColumn::CameraY => out.u64(u64::from(g.iy))?,
                    GridColumn::CenterX => out.f64(g.centre.0)?,
                    GridColumn::CenterY => out.f64(g.centre.1)?,
                    GridColumn::CenterZ => out.f64(g.centre_z.to_f64())?,
                    GridColumn::ViewDirectionX => out.f64(g.view_direction.0.to_degrees())?,
                    GridColumn::ViewDirectionY => out.f64(g.view_direction.1.to_degrees())?,
                    GridColumn::AngleOfViewX => out.f64(g.angle_of_view.0.to_degrees())?,
                    GridColumn::AngleOfViewY => out.f64(g.angle_of_view.1.to_degrees())?,
                    GridColumn::PixelsX => out.u64(u64::from(g.pixels.0))?,
                    GridColumn::PixelsY => out.u64(u64::from(g.pixels.1))?,
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}
