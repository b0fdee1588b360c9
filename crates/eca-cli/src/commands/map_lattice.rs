//! `eca map` of a two-dimensional lattice camera: the 3D field (docs/model.md,
//! "Fields in three dimensions") over the x–z, y–z or x–y plane, as CSV (the
//! columns of `eca see`) or a PNG figure.

use eca_core::ExtReal;
use eca_core::field::sample_at;
use eca_core::lattice_eca::LatticeEca;

use super::map::{camera_name, check_png_size, quantity_label};
use super::see::{PointRow, SeeColumn, check_lens_type};
use super::{Progress, write_table};
use crate::args::{MapArgs, MapFormat, MapPlane};
use crate::columns::Column;
use crate::csvout::{CsvOut, Sink};
use crate::error::{CliError, Result};

/// The grid of a lattice map: the horizontal and vertical axes (ranges,
/// counts, names) and the point at each pair of samples.
struct Grid {
    plane: MapPlane,
    at: f64,
    h: ((f64, f64), usize, &'static str),
    v: ((f64, f64), usize, &'static str),
}

impl Grid {
    fn of(args: &MapArgs) -> Result<Grid> {
        let need = super::map::required;
        let n = |n: usize, what: &str| super::map::count(n, what);
        let refuse = |given: bool, what: &str, plane: &str| {
            if given {
                Err(CliError::input(format!(
                    "{what} does not apply to a {plane} map (it varies the other two \
                     coordinates)"
                )))
            } else {
                Ok(())
            }
        };
        Ok(match args.plane {
            MapPlane::Xz => {
                refuse(args.y_range.is_some(), "--y-range", "xz")?;
                Grid {
                    plane: MapPlane::Xz,
                    at: args.at.unwrap_or(0.0),
                    h: (
                        need(&args.z_range, "--z-range", "xz")?,
                        n(args.nz, "--nz")?,
                        "z (mm)",
                    ),
                    v: (
                        need(&args.x_range, "--x-range", "xz")?,
                        n(args.nx, "--nx")?,
                        "x (mm)",
                    ),
                }
            }
            MapPlane::Yz => {
                refuse(args.x_range.is_some(), "--x-range", "yz")?;
                Grid {
                    plane: MapPlane::Yz,
                    at: args.at.unwrap_or(0.0),
                    h: (
                        need(&args.z_range, "--z-range", "yz")?,
                        n(args.nz, "--nz")?,
                        "z (mm)",
                    ),
                    v: (
                        need(&args.y_range, "--y-range", "yz")?,
                        n(args.ny, "--ny")?,
                        "y (mm)",
                    ),
                }
            }
            MapPlane::Xy => {
                refuse(args.z_range.is_some(), "--z-range", "xy")?;
                let at = args.at.ok_or_else(|| {
                    CliError::input("--at is required for an xy map: the depth z (mm)")
                })?;
                Grid {
                    plane: MapPlane::Xy,
                    at,
                    h: (
                        need(&args.x_range, "--x-range", "xy")?,
                        n(args.nx, "--nx")?,
                        "x (mm)",
                    ),
                    v: (
                        need(&args.y_range, "--y-range", "xy")?,
                        n(args.ny, "--ny")?,
                        "y (mm)",
                    ),
                }
            }
        })
    }

    /// Every point, the horizontal axis outer (as the section map: z outer).
    fn points(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        let ((h0, h1), nh, _) = self.h;
        let ((v0, v1), nv, _) = self.v;
        (0..nh).flat_map(move |ih| {
            let h = sample_at(h0, h1, nh as u64, ih as u64);
            (0..nv).map(move |iv| {
                let v = sample_at(v0, v1, nv as u64, iv as u64);
                match self.plane {
                    MapPlane::Xz => (v, self.at, h),
                    MapPlane::Yz => (self.at, v, h),
                    MapPlane::Xy => (h, v, self.at),
                }
            })
        })
    }

    fn len(&self) -> usize {
        self.h.1 * self.v.1
    }
}

pub(super) fn run(args: &MapArgs, l: &LatticeEca, format: MapFormat) -> Result<()> {
    check_lens_type(l, args.lens_type)?;
    let grid = Grid::of(args)?;
    match format {
        MapFormat::Csv => csv(args, l, &grid),
        MapFormat::Png => png(args, l, &grid),
    }
}

fn csv(args: &MapArgs, l: &LatticeEca, grid: &Grid) -> Result<()> {
    let cols = super::see::many_point_columns(args.columns.columns.as_deref(), "map")?;
    write_table(&args.output, |out: &mut CsvOut<'_>, to_terminal| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        let progress = Progress::new(grid.len() as u64, 20_000, to_terminal, "map");
        for p in grid.points() {
            PointRow::new(l, p, args.lens_type, &cols).write(out, &cols, p)?;
            out.end_row()?;
            progress.inc(1);
        }
        progress.finish();
        Ok(())
    })
}

fn png(args: &MapArgs, l: &LatticeEca, grid: &Grid) -> Result<()> {
    check_png_size(grid.len(), "the map's grid")?;
    if args.columns.columns.is_some() {
        return Err(CliError::input(
            "--columns applies to CSV maps; a PNG map shows one --quantity",
        ));
    }
    let numeric: Vec<SeeColumn> = SeeColumn::ALL
        .iter()
        .copied()
        .filter(|c| {
            !matches!(
                c,
                SeeColumn::X | SeeColumn::Y | SeeColumn::Z | SeeColumn::CameraList
            )
        })
        .collect();
    let name = args.quantity.as_deref().unwrap_or("baseline_mm");
    let quantity = numeric
        .iter()
        .copied()
        .find(|c| c.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = numeric.iter().map(|c| c.name()).collect();
            let hint = eca_core::spec::closest_key(name, &names)
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            CliError::input(format!(
                "--quantity = `{name}` is unknown for a lattice camera{hint}; allowed: {}",
                names.join(", ")
            ))
        })?;
    let values: Vec<Option<ExtReal>> = grid
        .points()
        .map(|p| PointRow::new(l, p, args.lens_type, &[quantity]).value(quantity))
        .collect();
    let label = quantity_label(name, args.log);
    let plane = match grid.plane {
        MapPlane::Xz => format!("x–z plane at y = {} mm", grid.at),
        MapPlane::Yz => format!("y–z plane at x = {} mm", grid.at),
        MapPlane::Xy => format!("x–y plane at z = {} mm", grid.at),
    };
    let types = match args.lens_type {
        Some(t) => format!(", lens type {t}"),
        None => String::new(),
    };
    let title = format!("{label} — {}, {plane}{types}", camera_name(args));
    let fig = crate::heatmap::Figure {
        title: &title,
        label: &label,
        x: grid.v.0,
        z: grid.h.0,
        axes: (grid.h.2, grid.v.2),
        log: args.log,
    };
    let (rgb, w, h) = crate::heatmap::figure(&values, grid.v.1, grid.h.1, &fig)?;
    let mut sink = Sink::open(args.output.output.as_deref())?;
    crate::heatmap::write_figure_png(&mut sink.writer(), &rgb, w, h)?;
    sink.commit()
}
