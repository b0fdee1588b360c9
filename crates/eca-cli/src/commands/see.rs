//! `eca see`: which cameras of a two-dimensional lattice ECA see points in
//! 3D (docs/model.md, "Two-dimensional cameras").

use super::{load_model, write_table};
use crate::args::SeeArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

eca_io::columns! {
    /// The columns of the point table.
    ///
    /// * `cameras_seeing`: how many cameras' fields of view (the cones of
    ///   their virtual sensors' bounding rectangles) hold the point;
    /// * `baseline_mm`: the largest distance between their centres (0 for
    ///   one, empty for none, `inf` for centres at infinity);
    ///   `baseline_x_mm`, `baseline_y_mm`: the centres' extent along x and y;
    /// * `camera_list`: their indices, `;`-separated.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum SeeColumn {
        X => "x_mm",
        Y => "y_mm",
        Z => "z_mm",
        CamerasSeeing => "cameras_seeing",
        Baseline => "baseline_mm",
        BaselineX => "baseline_x_mm",
        BaselineY => "baseline_y_mm",
        CameraList => "camera_list",
    }
}

fn parse_point(s: &str) -> Option<(f64, f64, f64)> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()?;
    match v[..] {
        [x, y, z] => Some((x, y, z)),
        _ => None,
    }
}

pub(super) fn run(args: SeeArgs) -> Result<()> {
    let cols = columns::select::<SeeColumn>(args.columns.columns.as_deref(), "see", &[])?;
    let points: Vec<(f64, f64, f64)> = args
        .at
        .split(';')
        .map(|s| {
            parse_point(s).ok_or_else(|| {
                CliError::input(format!(
                    "--at `{s}`: allowed points X,Y,Z of finite numbers (mm), separated by `;`"
                ))
            })
        })
        .collect::<Result<_>>()?;
    let (_, model) = load_model(&args.source)?;
    let l = model.as_lattice().ok_or_else(|| {
        CliError::input(
            "`eca see` needs a two-dimensional lattice camera; for a section model see \
             `eca axis` and `eca map`",
        )
    })?;
    if let Some(t) = args.lens_type
        && usize::from(t) >= l.types().len()
    {
        return Err(CliError::input(format!(
            "--lens-type {t} is out of range: this array has lens types 0 to {}",
            l.types().len() - 1
        )));
    }
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        for &p in &points {
            let s = l.sight(p, args.lens_type);
            for &c in &cols {
                match c {
                    SeeColumn::X => out.f64(p.0)?,
                    SeeColumn::Y => out.f64(p.1)?,
                    SeeColumn::Z => out.f64(p.2)?,
                    SeeColumn::CamerasSeeing => out.u64(s.cameras.len() as u64)?,
                    SeeColumn::Baseline => match s.baseline {
                        Some(b) => out.ext(b)?,
                        None => out.empty()?,
                    },
                    SeeColumn::BaselineX => out.opt_f64(s.extent.map(|e| e.0))?,
                    SeeColumn::BaselineY => out.opt_f64(s.extent.map(|e| e.1))?,
                    SeeColumn::CameraList => {
                        let list: Vec<String> = s.cameras.iter().map(u64::to_string).collect();
                        out.str(&list.join(";"))?
                    }
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}
