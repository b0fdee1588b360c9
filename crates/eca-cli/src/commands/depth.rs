//! `eca depth`: depth from disparity between two cameras of a
//! two-dimensional lattice ECA (docs/model.md, "Depth from disparity").

use super::{load_model, write_table};
use crate::args::DepthArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

pub use eca_io::tables::DepthColumn;

fn parse_pair(s: &str) -> Option<(f64, f64)> {
    let mut it = s.split(',').map(|v| v.trim().parse::<f64>());
    let x = it.next()?.ok()?;
    let y = match it.next() {
        Some(v) => v.ok()?,
        None => 0.0,
    };
    (it.next().is_none() && x.is_finite() && y.is_finite()).then_some((x, y))
}

pub(super) fn run(args: DepthArgs) -> Result<()> {
    let cols = columns::select::<DepthColumn>(args.columns.columns.as_deref(), "depth", &[])?;
    let (i, j) = args
        .cameras
        .split_once(',')
        .and_then(|(a, b)| Some((a.trim().parse::<usize>().ok()?, b.trim().parse::<usize>().ok()?)))
        .ok_or_else(|| {
            CliError::input(format!(
                "--cameras {}: allowed two camera indices I,J (the `camera` column of `eca cameras`)",
                args.cameras
            ))
        })?;
    if !(args.sigma.is_finite() && args.sigma >= 0.0) {
        return Err(CliError::input(format!(
            "--sigma {}: allowed a finite uncertainty >= 0 virtual pixels",
            args.sigma
        )));
    }
    let (_, model) = load_model(&args.source)?;
    let l = model.as_lattice().ok_or_else(|| {
        CliError::input(
            "`eca depth` needs a two-dimensional lattice camera; for a section model see the \
             disparity of `eca axis`",
        )
    })?;
    if let Some(why) = eca_io::tables::missing_lattice_camera(l, (i, j)) {
        return Err(CliError::input(format!("--cameras: {why}")));
    }
    let no_depth = || {
        CliError::input(format!(
            "--cameras {i},{j}: no depth from disparity: the cameras share a centre, or a \
             centre or sensor plane is at infinity"
        ))
    };
    if let Some(list) = &args.disparity {
        let ds: Vec<(f64, f64)> = list
            .split(';')
            .map(|s| {
                parse_pair(s).ok_or_else(|| {
                    CliError::input(format!(
                        "--disparity `{s}`: allowed DX or DX,DY in virtual pixels (finite), \
                         measurements separated by `;`"
                    ))
                })
            })
            .collect::<Result<_>>()?;
        return write_table(&args.output, |out: &mut CsvOut<'_>, _| {
            out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
            for d in ds {
                let row = eca_io::tables::DepthRow::from_disparity(l, (i, j), d, args.sigma)
                    .ok_or_else(no_depth)?;
                for &c in &cols {
                    row.cell(c).write(out)?;
                }
                out.end_row()?;
            }
            Ok(())
        });
    }
    let (Some(from), Some(to), Some(steps)) = (args.from, args.to, args.steps) else {
        return Err(CliError::input(
            "give --disparity DX[,DY] or a depth range --from Z --to Z --steps N",
        ));
    };
    if !(from.is_finite() && to.is_finite()) || steps == 0 || steps > 10_000_000 {
        return Err(CliError::input(format!(
            "--from {from} --to {to} --steps {steps}: allowed finite depths (mm) and 1 to \
             10000000 steps"
        )));
    }
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        for k in 0..steps {
            let z = eca_core::field::sample_at(from, to, steps, k);
            let row = eca_io::tables::DepthRow::at_depth(l, (i, j), z, args.sigma);
            for &c in &cols {
                row.cell(c).write(out)?;
            }
            out.end_row()?;
        }
        Ok(())
    })
}
