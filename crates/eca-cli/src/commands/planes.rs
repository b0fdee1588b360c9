//! `eca planes`: P_W, Q_W and the main lens' front focal plane (paper
//! Table II).

use eca_core::eca::PlaneInfo;

use super::{AnyEca, load_model, write_table};
use crate::args::PlanesArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::Result;

eca_io::columns! {
    /// The columns of the plane table: one row each for `pw`, `qw` and
    /// `front_focal`.
    ///
    /// * `z_mm`: the plane's z (`inf` at infinity; empty for the front focal
    ///   plane without a main lens).
    /// * `nature`: `real`, `virtual` or `infinity` (empty for the front focal
    ///   plane, which is not an image).
    /// * `table_ii`: the letter of the paper's Table II: `R`, `V`, `F` (front
    ///   focal plane) or `∞`.
    /// * `configuration`: `galilean` (b < f_p), `afocal` or `keplerian`.
    /// * `lens_position`: the Table II column: `images-mla` (P_W at infinity),
    ///   `images-pixel-image` (Q_W at infinity), `neither`, `no-main-lens`.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum PlaneColumn {
        Plane => "plane",
        Z => "z_mm",
        Nature => "nature",
        TableII => "table_ii",
        Configuration => "configuration",
        LensPosition => "lens_position",
    }
}

enum Row {
    Image(PlaneInfo),
    FrontFocal(Option<f64>),
}

pub(super) fn run(args: PlanesArgs) -> Result<()> {
    let cols = columns::select::<PlaneColumn>(args.columns.columns.as_deref(), "planes", &[])?;
    let (_, model) = load_model(&args.source)?;
    // One report per lens type (one for a section model).
    let reports: Vec<(Option<u8>, eca_core::PlaneReport)> = match &model {
        AnyEca::MicroLens(eca) => vec![(None, eca.planes())],
        AnyEca::Design(d) => return design_planes(&args, &cols, d),
        AnyEca::Lattice(l) => {
            let n = l.types().len() as u8;
            (0..n)
                .filter_map(|t| l.planes(t).map(|r| ((n > 1).then_some(t), r)))
                .collect()
        }
    };
    let names: Vec<[String; 3]> = reports
        .iter()
        .map(|(t, _)| {
            let suffix = t.map(|t| format!(":{t}")).unwrap_or_default();
            [
                format!("pw{suffix}"),
                format!("qw{suffix}"),
                format!("front_focal{suffix}"),
            ]
        })
        .collect();
    let rows: Vec<(&str, Row, &eca_core::PlaneReport)> = reports
        .iter()
        .zip(&names)
        .flat_map(|((_, r), n)| {
            [
                (n[0].as_str(), Row::Image(r.p_w), r),
                (n[1].as_str(), Row::Image(r.q_w), r),
                (n[2].as_str(), Row::FrontFocal(r.front_focal_plane), r),
            ]
        })
        .collect();
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        for (name, row, report) in &rows {
            for &c in &cols {
                match (c, row) {
                    (PlaneColumn::Plane, _) => out.str(name)?,
                    (PlaneColumn::Z, Row::Image(p)) => out.f64(p.z.to_f64())?,
                    (PlaneColumn::Z, Row::FrontFocal(z)) => out.opt_f64(*z)?,
                    (PlaneColumn::Nature, Row::Image(p)) => out.str(p.nature.as_str())?,
                    (PlaneColumn::Nature, Row::FrontFocal(_)) => out.empty()?,
                    (PlaneColumn::TableII, Row::Image(p)) => out.str(p.table_ii_letter())?,
                    (PlaneColumn::TableII, Row::FrontFocal(z)) => {
                        if z.is_some() {
                            out.str("F")?
                        } else {
                            out.empty()?
                        }
                    }
                    (PlaneColumn::Configuration, _) => out.str(report.configuration.as_str())?,
                    (PlaneColumn::LensPosition, _) => out.str(report.lens_position.as_str())?,
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}

/// The planes of a general design: the camera-centre plane (`pw`), the
/// virtual-sensor plane (`qw`) and the main optics' front focal plane (the
/// image of the DMU side's plane at infinity); Table II does not apply.
fn design_planes(
    args: &PlanesArgs,
    cols: &[PlaneColumn],
    d: &eca_core::design::DesignEca,
) -> Result<()> {
    use eca_core::homogeneous::HPoint;
    let first = d.cameras().first().map(|c| c.camera);
    let main = d.design().main();
    let front = if main.is_empty() {
        None
    } else {
        let p = main
            .iter()
            .fold(HPoint::direction(0.0, 1.0), |p, o| o.lens.matrix().apply(p));
        p.to_cartesian().map(|(_, z)| z)
    };
    write_table(&args.output, |out: &mut CsvOut<'_>, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        let rows = [
            ("pw", first.map(|c| (c.centre.plane(), c.centre_nature))),
            ("qw", first.map(|c| (c.sensor.plane, c.sensor.nature))),
        ];
        for (name, plane) in rows {
            for &c in cols {
                match c {
                    PlaneColumn::Plane => out.str(name)?,
                    PlaneColumn::Z => out.opt_f64(plane.map(|p| p.0.to_f64()))?,
                    PlaneColumn::Nature => match plane {
                        Some(p) => out.str(p.1.as_str())?,
                        None => out.empty()?,
                    },
                    _ => out.empty()?,
                }
            }
            out.end_row()?;
        }
        for &c in cols {
            match c {
                PlaneColumn::Plane => out.str("front_focal")?,
                PlaneColumn::Z => out.opt_f64(front)?,
                PlaneColumn::TableII if front.is_some() => out.str("F")?,
                _ => out.empty()?,
            }
        }
        out.end_row()
    })
}
