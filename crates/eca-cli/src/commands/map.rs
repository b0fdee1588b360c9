//! `eca map`: field properties over a 2D region — the paper's "baseline map
//! of the whole object space" — as CSV or a PNG heat map: the `(x, z)`
//! section of any camera, or for a two-dimensional lattice camera any of
//! the planes x–z, y–z and x–y at a depth.

use eca_core::ExtReal;
use eca_core::field::PointProperties;

use super::axis::{AxisColumn, quantities, write_point};
use super::{Progress, load_model, write_table};
use crate::args::{MapArgs, MapFormat, MapPlane};
use crate::columns::{self, Column};
use crate::csvout::{CsvOut, Sink};
use crate::error::{CliError, Result};
use eca_core::model::AnyEca;

/// The columns of the map table: `x_mm`, then the columns of `eca axis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum MapColumn {
    X,
    Prop(AxisColumn),
}

/// `x_mm`, then every column of `eca axis` in its order.
const MAP_COLUMNS: [MapColumn; <AxisColumn as Column>::ALL.len() + 1] = {
    let axis = <AxisColumn as Column>::ALL;
    let mut all = [MapColumn::X; <AxisColumn as Column>::ALL.len() + 1];
    let mut i = 0;
    while i < axis.len() {
        all[i + 1] = MapColumn::Prop(axis[i]);
        i += 1;
    }
    all
};

impl Column for MapColumn {
    const ALL: &'static [MapColumn] = &MAP_COLUMNS;

    fn name(self) -> &'static str {
        match self {
            MapColumn::X => "x_mm",
            MapColumn::Prop(c) => c.name(),
        }
    }
}

/// Parses `A:B` into two finite numbers.
pub(super) fn range(s: &str, what: &str) -> Result<(f64, f64)> {
    let bad = || {
        CliError::input(format!(
            "{what} = `{s}` is not a range: allowed START:STOP with finite numbers in mm"
        ))
    };
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    if !a.is_finite() || !b.is_finite() {
        return Err(bad());
    }
    Ok((a, b))
}

pub(super) fn count(n: usize, what: &str) -> Result<usize> {
    if (1..=20_000).contains(&n) {
        Ok(n)
    } else {
        Err(CliError::input(format!(
            "{what} = {n} is out of range: allowed 1 to 20000"
        )))
    }
}

/// A required range argument.
pub(super) fn required(arg: &Option<String>, what: &str, plane: &str) -> Result<(f64, f64)> {
    match arg {
        Some(s) => range(s, what),
        None => Err(CliError::input(format!(
            "{what} is required for a {plane} map: allowed START:STOP with finite numbers in mm"
        ))),
    }
}

pub(super) fn run(args: MapArgs) -> Result<()> {
    let format = match args.format {
        Some(f) => f,
        None => match args.output.output.as_deref().and_then(|p| p.extension()) {
            Some(e) if e.eq_ignore_ascii_case("png") => MapFormat::Png,
            _ => MapFormat::Csv,
        },
    };
    let (_, model) = load_model(&args.source)?;
    if let Some(l) = model.as_lattice() {
        return super::map_lattice::run(&args, l, format);
    }
    if args.plane != MapPlane::Xz {
        return Err(CliError::input(
            "--plane yz and xy need a two-dimensional lattice camera; a section model maps \
             its (x, z) plane (--plane xz)",
        ));
    }
    for (given, what) in [
        (args.at.is_some(), "--at"),
        (args.y_range.is_some(), "--y-range"),
        (args.lens_type.is_some(), "--lens-type"),
    ] {
        if given {
            return Err(CliError::input(format!(
                "{what} needs a two-dimensional lattice camera; a section model maps its (x, z) \
                 plane"
            )));
        }
    }
    let xr = required(&args.x_range, "--x-range", "xz")?;
    let zr = required(&args.z_range, "--z-range", "xz")?;
    let nx = count(args.nx, "--nx")?;
    let nz = count(args.nz, "--nz")?;
    match format {
        MapFormat::Csv => run_csv(&args, &model, xr, zr, nx, nz),
        MapFormat::Png => run_png(&args, &model, xr, zr, nx, nz),
    }
}

fn run_csv(
    args: &MapArgs,
    model: &AnyEca,
    xr: (f64, f64),
    zr: (f64, f64),
    nx: usize,
    nz: usize,
) -> Result<()> {
    let cols = columns::select::<MapColumn>(args.columns.columns.as_deref(), "map", &[])?;
    let props: Vec<AxisColumn> = cols
        .iter()
        .filter_map(|c| match c {
            MapColumn::Prop(p) => Some(*p),
            MapColumn::X => None,
        })
        .collect();
    let field = super::field_of(model)?;
    let want = quantities(&props);
    write_table(&args.output, |out: &mut CsvOut<'_>, to_terminal| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        let progress = Progress::new((nx * nz) as u64, 200_000, to_terminal, "map");
        let mut result = Ok(());
        field.map(xr, zr, nx, nz, want, |_, _, x, z, p| {
            if result.is_err() {
                return;
            }
            result = (|| {
                for &c in &cols {
                    match c {
                        MapColumn::X => out.f64(x)?,
                        MapColumn::Prop(AxisColumn::Z) => out.f64(z)?,
                        MapColumn::Prop(c) => write_point(out, c, p)?,
                    }
                }
                out.end_row()?;
                progress.inc(1);
                Ok(())
            })();
        });
        progress.finish();
        result
    })
}

/// The value of the mapped quantity at a point: `None` undefined, or an
/// extended real.
fn value(c: AxisColumn, p: &PointProperties) -> Option<ExtReal> {
    match c {
        AxisColumn::Z => None,
        AxisColumn::CamerasSeeing => Some(ExtReal::Finite(f64::from(p.cameras_seeing))),
        AxisColumn::Baseline => p.baseline,
        AxisColumn::BaselineTheory => p.baseline_theory,
        AxisColumn::TransAccuracy => p.trans_accuracy,
        AxisColumn::TransAccuracyTheory => p.trans_accuracy_theory,
        AxisColumn::LongAccuracy => p.long_accuracy,
        AxisColumn::LongAccuracyTheory => p.long_accuracy_theory,
        AxisColumn::InDof => Some(ExtReal::Finite(if p.in_dof { 1.0 } else { 0.0 })),
    }
}

/// Most pixels of a PNG map (4096 × 4096): the image is held whole (about
/// 20 bytes a pixel with its values). CSV maps stream, whatever their size.
pub const MAX_PNG_PIXELS: usize = 1 << 24;

/// Refuses a PNG map of more than [`MAX_PNG_PIXELS`] pixels.
pub(super) fn check_png_size(n: usize, what: &str) -> Result<()> {
    if n > MAX_PNG_PIXELS {
        return Err(CliError::input(format!(
            "{what}: {n} pixels for a PNG map; allowed: at most {MAX_PNG_PIXELS} (4096 x 4096; a \
             CSV map has no such limit)"
        )));
    }
    Ok(())
}

/// The camera's name in a figure's title.
pub(super) fn camera_name(args: &MapArgs) -> String {
    match (&args.source.preset, &args.source.config) {
        (Some(p), _) => format!("preset {p}"),
        (None, Some(c)) => c.file_name().map_or_else(
            || c.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        ),
        (None, None) => "camera".to_owned(),
    }
}

/// A column name as a colour-bar label with its unit.
pub(super) fn quantity_label(name: &str, log: bool) -> String {
    let label = match name.strip_suffix("_mm") {
        Some(base) => format!("{} (mm)", base.replace('_', " ")),
        None if name == "in_dof" => "in depth of field (1 yes, 0 no)".to_owned(),
        None => name.replace('_', " "),
    };
    if log {
        format!("{label}, log scale")
    } else {
        label
    }
}

fn run_png(
    args: &MapArgs,
    model: &AnyEca,
    xr: (f64, f64),
    zr: (f64, f64),
    nx: usize,
    nz: usize,
) -> Result<()> {
    check_png_size(nx * nz, &format!("--nx {nx} --nz {nz}"))?;
    let name = args.quantity.as_deref().unwrap_or("baseline_mm");
    let quantity = AxisColumn::ALL
        .iter()
        .copied()
        .filter(|c| *c != AxisColumn::Z)
        .find(|c| c.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = AxisColumn::ALL[1..].iter().map(|c| c.name()).collect();
            let hint = eca_core::spec::closest_key(name, &names)
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            CliError::input(format!(
                "--quantity = `{name}` is unknown{hint}; allowed: {}",
                names.join(", ")
            ))
        })?;
    if args.columns.columns.is_some() {
        return Err(CliError::input(
            "--columns applies to CSV maps; a PNG map shows one --quantity",
        ));
    }
    let field = super::field_of(model)?;
    let want = quantities(&[quantity]);
    let mut values: Vec<Option<ExtReal>> = Vec::with_capacity(nx * nz);
    field.map(xr, zr, nx, nz, want, |_, _, _, _, p| {
        values.push(value(quantity, p));
    });
    let camera = camera_name(args);
    let label = quantity_label(name, args.log);
    let title = format!("{label} — {camera}");
    let fig = crate::heatmap::Figure {
        title: &title,
        label: &label,
        x: xr,
        z: zr,
        axes: ("z (mm)", "x (mm)"),
        log: args.log,
    };
    let (rgb, w, h) = crate::heatmap::figure(&values, nx, nz, &fig)?;
    let mut sink = Sink::open(args.output.output.as_deref())?;
    crate::heatmap::write_figure_png(&mut sink.writer(), &rgb, w, h)?;
    sink.commit()
}
