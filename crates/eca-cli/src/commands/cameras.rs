//! `eca cameras`: one row per virtual camera (docs/model.md, "CSV output").

use eca_core::Eca;

use super::{AnyEca, Progress, load_model, write_table};
use crate::args::CamerasArgs;
use crate::columns::{self, Column};
use crate::csvout::CsvOut;
use crate::error::{CliError, Result};

pub use eca_io::tables::{CameraColumn, LatticeColumn, camera_cell as cell, write_lattice_cameras};

/// A value written before each camera row (the varied value of a sweep).
#[derive(Clone, Copy, Debug)]
pub(super) enum Lead {
    Float(f64),
    Int(i64),
}

impl Lead {
    #[inline]
    pub(super) fn write(self, out: &mut CsvOut<'_>) -> Result<()> {
        match self {
            Lead::Float(v) => out.f64(v),
            Lead::Int(v) => out.i64(v),
        }
    }
}

/// Writes one row per camera of `eca`, computing only what `cols` need.
pub(super) fn write_rows(
    out: &mut CsvOut<'_>,
    eca: &Eca,
    cols: &[CameraColumn],
    lead: Option<Lead>,
    progress: Option<&Progress>,
) -> Result<()> {
    let need_camera = cols.iter().any(|c| c.needs_camera());
    let props = CameraColumn::properties(cols);
    let dof = eca.depth_of_field();
    // The core computes the cameras a block at a time.
    let mut cameras = need_camera.then(|| eca.cameras_selected(props));
    for i in 0..eca.len() {
        let cam = match &mut cameras {
            Some(it) => Some(it.next().ok_or_else(|| {
                CliError::failure(format!(
                    "internal error: camera {i} of {} is missing; this is a bug",
                    eca.len()
                ))
            })?),
            None => None,
        };
        if let Some(l) = lead {
            l.write(out)?;
        }
        for &c in cols {
            cell(out, c, i, cam.as_ref(), &dof)?;
        }
        out.end_row()?;
        if let Some(p) = progress
            && i % 4096 == 4095
        {
            p.inc(4096);
        }
    }
    Ok(())
}

/// Header names of `cols`.
pub(super) fn names(cols: &[CameraColumn]) -> Vec<&'static str> {
    cols.iter().map(|c| c.name()).collect()
}

/// Columns only general designs have (DMU element, pixels paired,
/// vignetting, pixel-offset grouping); written after the [`CameraColumn`]s
/// by default.
pub const DESIGN_COLUMNS: &[&str] = eca_io::tables::DesignColumn::NAMES;

fn design_rows(args: &CamerasArgs, d: &eca_core::design::DesignEca) -> Result<()> {
    // Columns of both kinds, in the order asked for.
    enum Col {
        Cam(CameraColumn),
        Extra(usize),
    }
    let cols: Vec<Col> = match args.columns.columns.as_deref() {
        None => CameraColumn::ALL
            .iter()
            .map(|&c| Col::Cam(c))
            .chain((0..DESIGN_COLUMNS.len()).map(Col::Extra))
            .collect(),
        Some(spec) => {
            let cams = columns::select::<CameraColumn>(Some(spec), "cameras", DESIGN_COLUMNS)?;
            let mut out = Vec::new();
            let mut ci = cams.into_iter();
            for name in spec.split(',').map(str::trim) {
                match DESIGN_COLUMNS.iter().position(|n| *n == name) {
                    Some(k) => out.push(Col::Extra(k)),
                    None => out.extend(ci.next().map(Col::Cam)),
                }
            }
            out
        }
    };
    write_table(&args.output, |out, _| {
        let names: Vec<&str> = cols
            .iter()
            .map(|c| match c {
                Col::Cam(c) => c.name(),
                Col::Extra(k) => DESIGN_COLUMNS[*k],
            })
            .collect();
        out.header(&names)?;
        for (i, dc) in d.cameras().iter().enumerate() {
            for c in &cols {
                match c {
                    Col::Cam(c) => cell(out, *c, i, Some(&dc.camera), &dc.camera.depth_of_field)?,
                    Col::Extra(k) => eca_io::tables::design_value(
                        <eca_io::tables::DesignColumn as Column>::ALL[*k],
                        dc,
                    )
                    .write(out)?,
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}

fn lattice_rows(args: &CamerasArgs, l: &eca_core::lattice_eca::LatticeEca) -> Result<()> {
    let cols = columns::select::<LatticeColumn>(args.columns.columns.as_deref(), "cameras", &[])?;
    let types = l.types().len();
    if let Some(t) = args.lens_type
        && usize::from(t) >= types
    {
        return Err(CliError::input(format!(
            "--lens-type {t} is out of range: this array has lens types 0 to {}",
            types - 1
        )));
    }
    write_table(&args.output, |out, to_terminal| {
        let progress = Progress::new(l.len() as u64, 1 << 18, to_terminal, "cameras");
        let cameras = l
            .cameras()
            .enumerate()
            .inspect(|(k, _)| {
                if k % 4096 == 4095 {
                    progress.inc(4096);
                }
            })
            .filter(|(_, cam)| args.lens_type.is_none_or(|t| t == cam.lens_type))
            .map(|(_, cam)| cam);
        write_lattice_cameras(out, &cols, cameras)?;
        progress.finish();
        Ok(())
    })
}

pub(super) fn run(args: CamerasArgs) -> Result<()> {
    let (_, model) = load_model(&args.source)?;
    let eca = match model {
        AnyEca::Lattice(l) => return lattice_rows(&args, &l),
        _ if args.lens_type.is_some_and(|t| t != 0) => {
            return Err(CliError::input(format!(
                "--lens-type {}: this camera has one lens type, 0",
                args.lens_type.unwrap_or(0)
            )));
        }
        AnyEca::MicroLens(eca) => eca,
        AnyEca::Design(d) => return design_rows(&args, &d),
    };
    let cols = columns::select::<CameraColumn>(args.columns.columns.as_deref(), "cameras", &[])?;
    write_table(&args.output, |out, to_terminal| {
        out.header(&names(&cols))?;
        let progress = Progress::new(eca.len() as u64, 1 << 20, to_terminal, "cameras");
        write_rows(out, &eca, &cols, None, Some(&progress))?;
        progress.finish();
        Ok(())
    })
}
