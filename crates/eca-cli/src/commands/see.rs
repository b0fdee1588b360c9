//! `eca see`: which cameras of a two-dimensional lattice ECA see points in
//! 3D (docs/model.md, "Two-dimensional cameras").

use eca_core::ExtReal;
use eca_core::lattice_eca::LatticeEca;

use super::{load_model, write_table};
use crate::args::SeeArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

/// The columns of the point table, defined once in `eca-io`.
pub use eca_io::tables::SightColumn as SeeColumn;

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

/// Refuses a lens type the array does not have.
pub(super) fn check_lens_type(l: &LatticeEca, lens_type: Option<u8>) -> Result<()> {
    match lens_type {
        Some(t) if usize::from(t) >= l.types().len() => Err(CliError::input(format!(
            "--lens-type {t} is out of range: this array has lens types 0 to {}",
            l.types().len() - 1
        ))),
        _ => Ok(()),
    }
}

/// The columns of a point table written for many points (a lattice's
/// `eca map` and `eca axis`): `--columns`, or every column but the camera
/// list (one per point would dwarf the table).
pub(super) fn many_point_columns(spec: Option<&str>, command: &str) -> Result<Vec<SeeColumn>> {
    match spec {
        Some(spec) => columns::select::<SeeColumn>(Some(spec), command, &[]),
        None => Ok(SeeColumn::ALL
            .iter()
            .copied()
            .filter(|c| *c != SeeColumn::CameraList)
            .collect()),
    }
}

/// One row of the point table (`eca see`, a lattice's `eca map`).
pub(super) struct PointRow(eca_io::tables::SightRow);

impl PointRow {
    /// Evaluates `p` for the columns `cols` (only what they need).
    pub(super) fn new(
        l: &LatticeEca,
        p: (f64, f64, f64),
        lens_type: Option<u8>,
        cols: &[SeeColumn],
    ) -> PointRow {
        PointRow(eca_io::tables::SightRow::new(l, p, lens_type, cols))
    }

    /// The value of a numeric column (`None`: undefined).
    pub(super) fn value(&self, c: SeeColumn) -> Option<ExtReal> {
        match self.0.cell(c) {
            Some(eca_io::tables::Cell::Empty) | None => None,
            Some(cell) => cell.as_f64().map(|v| {
                if v == f64::INFINITY {
                    ExtReal::PosInfinity
                } else if v == f64::NEG_INFINITY {
                    ExtReal::NegInfinity
                } else {
                    ExtReal::Finite(v)
                }
            }),
        }
    }

    /// Writes the columns `cols` of the point.
    pub(super) fn write(
        &self,
        out: &mut CsvOut<'_>,
        cols: &[SeeColumn],
        _p: (f64, f64, f64),
    ) -> Result<()> {
        for &c in cols {
            match self.0.cell(c) {
                Some(cell) => cell.write(out)?,
                None => {
                    let list: Vec<String> = self.0.cameras().iter().map(u64::to_string).collect();
                    out.str(&list.join(";"))?
                }
            }
        }
        Ok(())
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
    check_lens_type(l, args.lens_type)?;
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        out.header(&cols.iter().map(|c| c.name()).collect::<Vec<_>>())?;
        for &p in &points {
            PointRow::new(l, p, args.lens_type, &cols).write(out, &cols, p)?;
            out.end_row()?;
        }
        Ok(())
    })
}
