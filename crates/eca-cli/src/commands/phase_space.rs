//! `eca phase-space`: the phase-space cells of every two-aperture element at
//! an evaluation plane (paper Sec. V-B, Fig. 7).

use eca_core::phase_space::{Cell, cell};

use super::{AnyEca, Progress, load_model, write_table};
use crate::args::{NamedPlane, PhaseSpaceArgs};
use crate::columns::{self, Column};
use crate::error::{CliError, Result};

eca_io::columns! {
    /// The columns of the cell table: the camera, the element's index within
    /// it (ascending virtual pixel), and the four corner rays `(u, s)` in order
    /// around the parallelogram (u = ray height at the plane in mm, s = slope
    /// dx/dz). Corner 0 joins edge 0 of the micro-lens image (on P_W) to edge 0
    /// of the pixel image (on Q_W), corner 1 P-edge 0 to Q-edge 1, corner 2
    /// P-edge 1 to Q-edge 1, corner 3 P-edge 1 to Q-edge 0
    /// ([`eca_core::phase_space::Cell`]). Empty cells for a corner ray
    /// perpendicular to the axis (never for a paraxial system).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum CellColumn {
        Camera => "camera",
        Element => "element",
        U0 => "u0_mm",
        S0 => "s0",
        U1 => "u1_mm",
        S1 => "s1",
        U2 => "u2_mm",
        S2 => "s2",
        U3 => "u3_mm",
        S3 => "s3",
    }
}

pub(super) fn run(args: PhaseSpaceArgs) -> Result<()> {
    let cols = columns::select::<CellColumn>(args.columns.columns.as_deref(), "phase-space", &[])?;
    let (_, model) = load_model(&args.source)?;
    if matches!(model, AnyEca::Lattice(_)) {
        return Err(super::not_for_lattice("phase-space"));
    }
    let (p_w, q_w) = match &model {
        AnyEca::MicroLens(eca) => (eca.planes().p_w.z, eca.planes().q_w.z),
        AnyEca::Design(d) => match d.cameras().first() {
            Some(c) => (c.camera.centre.plane(), c.camera.sensor.plane),
            None => (eca_core::PlaneZ::Infinity, eca_core::PlaneZ::Infinity),
        },
        AnyEca::Lattice(_) => unreachable!("rejected above"),
    };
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
        let rows: Box<dyn Iterator<Item = (usize, usize, Option<Cell>)> + '_> = match &model {
            AnyEca::MicroLens(eca) => Box::new((0..eca.len()).flat_map(move |i| {
                eca.camera_elements(i).enumerate().map(move |(k, (t, v))| {
                    (
                        i,
                        k,
                        if need_cells {
                            cell(&eca.element_of(t, v), z)
                        } else {
                            None
                        },
                    )
                })
            })),
            AnyEca::Lattice(_) => Box::new(std::iter::empty()),
            AnyEca::Design(d) => {
                Box::new(d.cameras().iter().enumerate().flat_map(move |(i, cam)| {
                    d.elements()[cam.elements.0..cam.elements.1]
                        .iter()
                        .enumerate()
                        .map(move |(k, e)| {
                            (
                                i,
                                k,
                                if need_cells {
                                    cell(&d.element_geometry(e), z)
                                } else {
                                    None
                                },
                            )
                        })
                }))
            }
        };
        let n_cams = model.len();
        let progress = Progress::new(n_cams as u64, 1 << 16, to_terminal, "cells");
        let mut last = usize::MAX;
        for (i, k, c) in rows {
            if i != last {
                progress.inc(1);
                last = i;
            }
            for &col in &cols {
                let corner = |n: usize| c.map(|c| c.corners[n]);
                match col {
                    CellColumn::Camera => out.u64(i as u64)?,
                    CellColumn::Element => out.u64(k as u64)?,
                    CellColumn::U0 => out.opt_f64(corner(0).map(|r| r.0))?,
                    CellColumn::S0 => out.opt_f64(corner(0).map(|r| r.1))?,
                    CellColumn::U1 => out.opt_f64(corner(1).map(|r| r.0))?,
                    CellColumn::S1 => out.opt_f64(corner(1).map(|r| r.1))?,
                    CellColumn::U2 => out.opt_f64(corner(2).map(|r| r.0))?,
                    CellColumn::S2 => out.opt_f64(corner(2).map(|r| r.1))?,
                    CellColumn::U3 => out.opt_f64(corner(3).map(|r| r.0))?,
                    CellColumn::S3 => out.opt_f64(corner(3).map(|r| r.1))?,
                }
            }
            out.end_row()?;
        }
        progress.finish();
        Ok(())
    })
}
