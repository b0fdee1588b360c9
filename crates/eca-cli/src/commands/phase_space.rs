//! `eca phase-space`: the phase-space cells of every two-aperture element at
//! an evaluation plane (paper Sec. V-B, Fig. 7).

use super::{Progress, load_model, write_table};
use crate::args::{NamedPlane, PhaseSpaceArgs};
use crate::columns::{self, Column};
use crate::error::{CliError, Result};

pub use eca_io::tables::CellColumn;

pub(super) fn run(args: PhaseSpaceArgs) -> Result<()> {
    let cols = columns::select::<CellColumn>(args.columns.columns.as_deref(), "phase-space", &[])?;
    let (_, model) = load_model(&args.source)?;
    if model.as_lattice().is_some() {
        return Err(super::not_for_lattice("phase-space"));
    }
    let (p_w, q_w) = model
        .section_planes()
        .unwrap_or((eca_core::PlaneZ::Infinity, eca_core::PlaneZ::Infinity));
    let z = match (args.plane_z, args.plane) {
        (Some(z), None) => {
            if !z.is_finite() {
                return Err(CliError::input(format!(
                    "--plane-z {z}: not allowed; allowed: a finite z in mm"
                )));
            }
            z
        }
        (None, Some(p)) => {
            let (name, info) = match p {
                NamedPlane::Pw => ("pw", p_w),
                NamedPlane::Qw => ("qw", q_w),
            };
            info.finite().ok_or_else(|| {
                CliError::input(format!(
                    "--plane {name}: the plane is at infinity for this camera (the main lens \
                     images it to infinity), so it cannot be an evaluation plane; allowed: a \
                     finite plane, e.g. --plane {} or --plane-z Z",
                    if name == "pw" { "qw" } else { "pw" }
                ))
            })?
        }
        _ => {
            return Err(CliError::input(
                "no evaluation plane given; allowed: --plane-z Z (mm) or --plane pw|qw",
            ));
        }
    };
    let need_cells = cols
        .iter()
        .any(|c| !matches!(c, CellColumn::Camera | CellColumn::Element));
    write_table(&args.output, |out, to_terminal| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        // (camera, element-in-camera, geometry) in order, from either model.
        let rows = model
            .phase_space_cells(need_cells.then_some(z))
            .ok_or_else(|| super::not_for_lattice("phase-space"))?;
        let n_cams = model.len();
        let progress = Progress::new(n_cams as u64, 1 << 16, to_terminal, "cells");
        let mut last = usize::MAX;
        for (i, k, c) in rows {
            if i != last {
                progress.inc(1);
                last = i;
            }
            for &col in &cols {
                eca_io::tables::cell_value(col, i, k, c.as_ref()).write(out)?;
            }
            out.end_row()?;
        }
        progress.finish();
        Ok(())
    })
}
