//! `eca see`: which cameras of a two-dimensional lattice ECA see points in
//! 3D (docs/model.md, "Two-dimensional cameras").

use eca_core::ExtReal;
use eca_core::field::{LatticePoint, lattice_point};
use eca_core::lattice_eca::{LatticeEca, PointSight};

use super::{load_model, write_table};
use crate::args::SeeArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

eca_io::columns! {
    /// The columns of the point table.
    ///
    /// * `cameras_seeing`: how many cameras' fields of view (the cones of
    ///   their virtual sensors: the paired pixels per lens, the array's
    ///   extent per sub-aperture) hold the point;
    /// * `baseline_mm`: the largest distance between their centres (0 for
    ///   one, empty for none, `inf` for centres at infinity);
    ///   `baseline_x_mm`, `baseline_y_mm`: the centres' extent along x and y;
    /// * `trans_accuracy_x_mm`, `trans_accuracy_y_mm`, `long_accuracy_mm`:
    ///   the accuracies per axis (docs/model.md, "Fields in three
    ///   dimensions"; empty for fewer than two cameras, `inf` unbounded);
    /// * `in_dof`: the depth is in a considered lens type's depth of field;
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
        TransAccuracyX => "trans_accuracy_x_mm",
        TransAccuracyY => "trans_accuracy_y_mm",
        LongAccuracy => "long_accuracy_mm",
        InDof => "in_dof",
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

/// What the point table needs at one point: the sight always, the
/// accuracies only when a column asks for them.
pub(super) struct PointRow {
    sight: PointSight,
    field: Option<LatticePoint>,
}

impl PointRow {
    /// Evaluates `p` for the columns `cols`.
    pub(super) fn new(
        l: &LatticeEca,
        p: (f64, f64, f64),
        lens_type: Option<u8>,
        cols: &[SeeColumn],
    ) -> PointRow {
        let wants_field = cols.iter().any(|c| {
            matches!(
                c,
                SeeColumn::TransAccuracyX
                    | SeeColumn::TransAccuracyY
                    | SeeColumn::LongAccuracy
                    | SeeColumn::InDof
            )
        });
        PointRow {
            sight: l.sight(p, lens_type),
            field: wants_field.then(|| lattice_point(l, p, lens_type)),
        }
    }

    /// The value of a numeric column (`None`: undefined); `None` for the
    /// coordinates and the list.
    pub(super) fn value(&self, c: SeeColumn) -> Option<ExtReal> {
        let f = self.field.as_ref();
        match c {
            SeeColumn::CamerasSeeing => Some(ExtReal::Finite(self.sight.cameras.len() as f64)),
            SeeColumn::Baseline => self.sight.baseline,
            SeeColumn::BaselineX => self.sight.extent.map(|e| ExtReal::Finite(e.0)),
            SeeColumn::BaselineY => self.sight.extent.map(|e| ExtReal::Finite(e.1)),
            SeeColumn::TransAccuracyX => f.and_then(|f| f.trans_accuracy_x),
            SeeColumn::TransAccuracyY => f.and_then(|f| f.trans_accuracy_y),
            SeeColumn::LongAccuracy => f.and_then(|f| f.long_accuracy),
            SeeColumn::InDof => f.map(|f| ExtReal::Finite(if f.in_dof { 1.0 } else { 0.0 })),
            SeeColumn::X | SeeColumn::Y | SeeColumn::Z | SeeColumn::CameraList => None,
        }
    }

    /// Writes the columns `cols` of the point `p`.
    pub(super) fn write(
        &self,
        out: &mut CsvOut<'_>,
        cols: &[SeeColumn],
        p: (f64, f64, f64),
    ) -> Result<()> {
        for &c in cols {
            match c {
                SeeColumn::X => out.f64(p.0)?,
                SeeColumn::Y => out.f64(p.1)?,
                SeeColumn::Z => out.f64(p.2)?,
                SeeColumn::CamerasSeeing => out.u64(self.sight.cameras.len() as u64)?,
                SeeColumn::InDof => out.str(if self.field.as_ref().is_some_and(|f| f.in_dof) {
                    "true"
                } else {
                    "false"
                })?,
                SeeColumn::CameraList => {
                    let list: Vec<String> = self.sight.cameras.iter().map(u64::to_string).collect();
                    out.str(&list.join(";"))?
                }
                c => match self.value(c) {
                    Some(v) => out.ext(v)?,
                    None => out.empty()?,
                },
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
