//! `eca axis`: field properties along the optical axis (or a line parallel
//! to it), one row per depth (docs/model.md, "CSV output"; paper Figs. 11–12).

use std::path::Path;

use eca_core::ExtReal;
use eca_core::field::{ObjectPoint, PointProperties, Quantities};

use super::{Progress, load_model, write_table};
use crate::args::AxisArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

/// The columns of the axis table (and of the map table after `x_mm`),
/// defined once in `eca-io` for every front end.
pub use eca_io::tables::FieldColumn as AxisColumn;

/// The quantities the chosen columns need (nothing else is computed).
pub(super) fn quantities(cols: &[AxisColumn]) -> Quantities {
    eca_io::tables::field_quantities(cols)
}

/// Writes the property cells of one point (every column but `z_mm`).
pub(super) fn write_point(out: &mut CsvOut<'_>, c: AxisColumn, p: &PointProperties) -> Result<()> {
    match c {
        AxisColumn::Z => Ok(()),
        c => Ok(eca_io::tables::field_value(c, None, p).write(out)?),
    }
}

/// Parses one depth: a finite number or `inf` (the point at infinity).
fn parse_depth(s: &str, what: &str) -> Result<Option<f64>> {
    let t = s.trim();
    if matches!(t, "inf" | "+inf" | "infinity" | "+infinity") {
        return Ok(None);
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        _ => Err(CliError::input(format!(
            "{what} = `{t}` is not a depth: allowed a finite number of mm or `inf`"
        ))),
    }
}

/// The depths of a command: a list (`--at`, `--at-file`; `None` is the
/// point at infinity) or an even range computed as it is written (memory
/// O(1) whatever `--steps`).
pub(super) enum Depths {
    List(Vec<Option<f64>>),
    Range { from: f64, to: f64, steps: u64 },
}

impl Depths {
    pub(super) fn len(&self) -> u64 {
        match self {
            Depths::List(v) => v.len() as u64,
            Depths::Range { steps, .. } => *steps,
        }
    }

    pub(super) fn iter(&self) -> Box<dyn Iterator<Item = Option<f64>> + '_> {
        match self {
            Depths::List(v) => Box::new(v.iter().copied()),
            &Depths::Range { from, to, steps } => Box::new(
                (0..steps).map(move |i| Some(eca_core::field::sample_at(from, to, steps, i))),
            ),
        }
    }
}

/// The depths of the command, in order.
fn depths(args: &AxisArgs) -> Result<Depths> {
    depths_of(
        args.at.as_deref(),
        args.at_file.as_deref(),
        (args.from, args.to, args.steps),
    )
}

/// The depths from `--at`, `--at-file` or `--from/--to/--steps`.
pub(super) fn depths_of(
    at: Option<&str>,
    at_file: Option<&Path>,
    (from, to, steps): (Option<f64>, Option<f64>, Option<u64>),
) -> Result<Depths> {
    let given = [at.is_some(), at_file.is_some(), from.is_some()]
        .iter()
        .filter(|&&b| b)
        .count();
    if given != 1 {
        return Err(CliError::input(
            "depths: give exactly one of --from/--to/--steps, --at Z1,Z2,... or --at-file FILE",
        ));
    }
    if let Some(list) = at {
        return list
            .split(',')
            .map(|s| parse_depth(s, "--at"))
            .collect::<Result<Vec<_>>>()
            .map(Depths::List);
    }
    if let Some(path) = at_file {
        return read_depth_file(path).map(Depths::List);
    }
    let (Some(from), Some(to), Some(steps)) = (from, to, steps) else {
        return Err(CliError::input(
            "depths: --from, --to and --steps go together (e.g. --from 150 --to 1000 --steps 851)",
        ));
    };
    if !from.is_finite() || !to.is_finite() {
        return Err(CliError::input(format!(
            "--from {from} --to {to}: allowed finite depths in mm"
        )));
    }
    if steps == 0 || steps > 100_000_000 {
        return Err(CliError::input(format!(
            "--steps = {steps} is out of range: allowed 1 to 100000000"
        )));
    }
    Ok(Depths::Range { from, to, steps })
}

fn read_depth_file(path: &Path) -> Result<Vec<Option<f64>>> {
    let text = eca_io::read_text_file(path, "--at-file")?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        out.push(parse_depth(
            line,
            &format!("--at-file {} line {}", path.display(), i + 1),
        )?);
    }
    if out.is_empty() {
        return Err(CliError::input(format!(
            "--at-file {}: no depth in the file; allowed one z (mm) or `inf` per line",
            path.display()
        )));
    }
    Ok(out)
}

pub(super) fn run(args: AxisArgs) -> Result<()> {
    for (name, v) in [("--x", args.x), ("--y", args.y)] {
        if let Some(v) = v
            && !v.is_finite()
        {
            return Err(CliError::input(format!(
                "{name} = {v} is out of range: allowed a finite transversal position in mm"
            )));
        }
    }
    let zs = depths(&args)?;
    let (_, model) = load_model(&args.source)?;
    if let Some(l) = model.as_lattice() {
        return lattice(&args, l, &zs);
    }
    if args.y.is_some() || args.lens_type.is_some() {
        return Err(CliError::input(
            "--y and --lens-type need a two-dimensional lattice camera; a section model's \
             line is (x, z)",
        ));
    }
    let cols = columns::select::<AxisColumn>(args.columns.columns.as_deref(), "axis", &[])?;
    let field = super::field_of(&model)?;
    let want = quantities(&cols);
    let x = args.x.unwrap_or(0.0);
    write_table(&args.output, |out: &mut CsvOut<'_>, to_terminal| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        let progress = Progress::new(zs.len(), 200_000, to_terminal, "axis");
        for z in zs.iter() {
            let point = match z {
                Some(z) => ObjectPoint::Finite { x, z },
                None => ObjectPoint::AtInfinity { slope: 0.0 },
            };
            let p = field.query(point, want);
            for &c in &cols {
                match c {
                    AxisColumn::Z => match z {
                        Some(z) => out.f64(z)?,
                        None => out.ext(ExtReal::PosInfinity)?,
                    },
                    _ => write_point(out, c, &p)?,
                }
            }
            out.end_row()?;
            progress.inc(1);
        }
        progress.finish();
        Ok(())
    })
}

/// The axis table of a two-dimensional lattice camera: the point table of
/// `eca see` (without the camera list unless `--columns` asks for it) at
/// `(x, y, z)` for each depth.
fn lattice(args: &AxisArgs, l: &eca_core::lattice_eca::LatticeEca, zs: &Depths) -> Result<()> {
    use super::see::PointRow;
    super::see::check_lens_type(l, args.lens_type)?;
    let cols = super::see::many_point_columns(args.columns.columns.as_deref(), "axis")?;
    if let Depths::List(v) = zs
        && v.iter().any(Option::is_none)
    {
        return Err(CliError::input(
            "--at inf: a two-dimensional lattice camera's field is computed at finite depths; \
             allowed finite depths in mm",
        ));
    }
    let (x, y) = (args.x.unwrap_or(0.0), args.y.unwrap_or(0.0));
    write_table(&args.output, |out: &mut CsvOut<'_>, to_terminal| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        let progress = Progress::new(zs.len(), 20_000, to_terminal, "axis");
        for z in zs.iter().flatten() {
            let p = (x, y, z);
            PointRow::new(l, p, args.lens_type, &cols).write(out, &cols, p)?;
            out.end_row()?;
            progress.inc(1);
        }
        progress.finish();
        Ok(())
    })
}
