//! `eca focus`: what each lens type of a multi-focus array does with a
//! point at depth z (docs/model.md, "Multi-focus arrays").

use eca_core::lattice_eca::LatticeEca;

use super::axis::depths_of;
use super::{load_model, write_table};
use crate::args::FocusArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

eca_io::columns! {
    /// The columns of the per-depth table.
    ///
    /// * `best_type`, `blur_px`: the lens type with the least blur, and its
    ///   blur in virtual pixels (≤ 1 is in focus).
    /// * `in_focus_types`: the types whose depth of field holds z,
    ///   `;`-separated (empty: none).
    /// * `virtual_depth`: `a / B`, the main lens' image of the point `a` mm
    ///   in front of the MLA over the sensor distance `B`.
    /// * `resolution_ratio`: `min(1, 1/|v|) / max(1, blur)`, the effective
    ///   lateral resolution over the sensor's.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum FocusColumn {
        Z => "z_mm",
        BestType => "best_type",
        Blur => "blur_px",
        InFocusTypes => "in_focus_types",
        VirtualDepth => "virtual_depth",
        ResolutionRatio => "resolution_ratio",
    }
}

eca_io::columns! {
    /// The columns of the per-type table (`--types`).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum TypeColumn {
        LensType => "lens_type",
        FocalLength => "focal_length_mm",
        PwZ => "p_w_z_mm",
        QwZ => "q_w_z_mm",
        QwNature => "q_w_nature",
        DofNear => "dof_near_z_mm",
        DofFar => "dof_far_z_mm",
        Dof => "dof_mm",
        DofStatus => "dof_status",
    }
}

fn lattice_of(model: &eca_core::AnyEca) -> Result<&LatticeEca> {
    model.as_lattice().ok_or_else(|| {
        CliError::input(
            "`eca focus` needs a two-dimensional lattice camera (mla.lattice, mla.types, ...); \
             this camera is a section model: see `eca planes` and `eca axis`",
        )
    })
}

fn types_table(args: &FocusArgs, l: &LatticeEca) -> Result<()> {
    let cols =
        columns::select::<TypeColumn>(args.columns.columns.as_deref(), "focus --types", &[])?;
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        for t in 0..l.types().len() as u8 {
            let (Some(planes), Some(dof)) = (l.planes(t), l.depth_of_field(t)) else {
                continue;
            };
            for &c in &cols {
                match c {
                    TypeColumn::LensType => out.u64(u64::from(t))?,
                    TypeColumn::FocalLength => out.opt_f64(l.type_focal_length(t))?,
                    TypeColumn::PwZ => out.f64(planes.p_w.z.to_f64())?,
                    TypeColumn::QwZ => out.f64(planes.q_w.z.to_f64())?,
                    TypeColumn::QwNature => out.str(planes.q_w.nature.as_str())?,
                    TypeColumn::DofNear => out.ext(dof.near)?,
                    TypeColumn::DofFar => out.ext(dof.far)?,
                    TypeColumn::Dof => out.ext(dof.total)?,
                    TypeColumn::DofStatus => out.str(dof.status.as_str())?,
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}

pub(super) fn run(args: FocusArgs) -> Result<()> {
    if args.types {
        let (_, model) = load_model(&args.source)?;
        return types_table(&args, lattice_of(&model)?);
    }
    let cols = columns::select::<FocusColumn>(args.columns.columns.as_deref(), "focus", &[])?;
    let zs = depths_of(
        args.at.as_deref(),
        args.at_file.as_deref(),
        (args.from, args.to, args.steps),
    )?;
    let (_, model) = load_model(&args.source)?;
    let l = lattice_of(&model)?;
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        for z in zs.iter() {
            let Some(z) = z else {
                return Err(CliError::input(
                    "`eca focus` depths: `inf` is not allowed; allowed: finite depths in mm",
                ));
            };
            let f = l.focus(z);
            for &c in &cols {
                match c {
                    FocusColumn::Z => out.f64(z)?,
                    FocusColumn::BestType => out.u64(u64::from(f.best_type))?,
                    FocusColumn::Blur => out.ext(f.best_blur)?,
                    FocusColumn::InFocusTypes => {
                        let list: Vec<String> = (0..32)
                            .filter(|t| f.in_focus & (1 << t) != 0)
                            .map(|t: u32| t.to_string())
                            .collect();
                        out.str(&list.join(";"))?
                    }
                    FocusColumn::VirtualDepth => out.ext(f.virtual_depth)?,
                    FocusColumn::ResolutionRatio => out.f64(f.resolution_ratio)?,
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}
