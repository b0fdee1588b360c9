//! `eca matching`: the f-number matching check (paper Sec. IV-C), whether an
//! exact ECA exists, and what the pairing rule and vignetting change.

use eca_core::design::{DesignEca, Pairing};

use super::{AnyEca, load_model, write_table};
use crate::args::CamerasArgs;
use crate::columns::{self, Column};
use crate::config::Validated;
use crate::error::Result;

eca_io::columns! {
    /// The columns of the matching report (one row).
    ///
    /// * `micro_image_mm`: the pupil projected through the central element's
    ///   centre onto the sensor; `micro_image_pitch_mm`: the spacing of
    ///   neighbouring micro-image centres; `fnumber_ratio` their ratio (1
    ///   matched, > 1 over-filled micro-images that overlap, < 1 under-filled
    ///   ones with gaps); empty when the design has no pupil on the object side
    ///   of the DMU with a diameter.
    /// * `cameras_paper`, `elements_paper`: the same camera under the paper's
    ///   straight-behind rule without vignetting.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum MatchingColumn {
        Pairing => "pairing",
        Vignetting => "vignetting",
        Exact => "exact",
        Cameras => "cameras",
        Elements => "elements",
        UnpairedPixels => "unpaired_pixels",
        ConflictingPixels => "conflicting_pixels",
        MeanFraction => "mean_aperture_fraction",
        MicroImage => "micro_image_mm",
        MicroImagePitch => "micro_image_pitch_mm",
        Ratio => "fnumber_ratio",
        Status => "fnumber_status",
        CamerasPaper => "cameras_paper",
        ElementsPaper => "elements_paper",
    }
}

pub(super) fn run(args: CamerasArgs) -> Result<()> {
    super::no_lens_type(&args, "matching")?;
    let cols = columns::select::<MatchingColumn>(args.columns.columns.as_deref(), "matching", &[])?;
    let (validated, model) = load_model(&args.source)?;
    if matches!(model, AnyEca::Lattice(_)) {
        return Err(super::not_for_lattice("matching"));
    }
    // Everything through the general path, so that the micro-lens camera
    // gets its pupil check too.
    let design = match &validated {
        Validated::Design(d) => d.clone(),
        Validated::MicroLens(c) => eca_core::design::DesignSpec::from_camera(&c.to_spec())
            .validate()
            .map_err(|e| crate::error::CliError::input(e.to_string()))?,
    };
    let budget = |d: &eca_core::design::Design| {
        eca_core::ElementBudget::DEFAULT
            .check(d)
            .map_err(|e| crate::error::CliError::input(e.to_string()))
    };
    let eca = match model {
        AnyEca::Design(d) => d,
        AnyEca::Lattice(_) => unreachable!("rejected above"),
        AnyEca::MicroLens(_) => {
            budget(&design)?;
            DesignEca::new(&design)
        }
    };
    let paper = match design.with_options(Pairing::StraightBehind, false) {
        Some(d) => {
            budget(&d)?;
            Some(DesignEca::new(&d))
        }
        None => None,
    };
    let m = eca.matching();
    let ex = eca.existence();
    let n_el = eca.elements().len();
    let mean = if n_el == 0 {
        0.0
    } else {
        eca.elements().iter().map(|e| e.fraction).sum::<f64>() / n_el as f64
    };
    write_table(&args.output, |out, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        for &c in &cols {
            match c {
                MatchingColumn::Pairing => out.str(design.pairing().as_str())?,
                MatchingColumn::Vignetting => {
                    out.str(if design.vignetting() { "true" } else { "false" })?
                }
                MatchingColumn::Exact => out.str(if ex.exact { "true" } else { "false" })?,
                MatchingColumn::Cameras => out.u64(eca.cameras().len() as u64)?,
                MatchingColumn::Elements => out.u64(n_el as u64)?,
                MatchingColumn::UnpairedPixels => out.u64(u64::from(ex.unpaired_pixels))?,
                MatchingColumn::ConflictingPixels => out.u64(u64::from(ex.conflicting_pixels))?,
                MatchingColumn::MeanFraction => out.f64(mean)?,
                MatchingColumn::MicroImage => out.opt_f64(m.map(|m| m.micro_image))?,
                MatchingColumn::MicroImagePitch => out.opt_f64(m.map(|m| m.micro_image_pitch))?,
                MatchingColumn::Ratio => out.opt_f64(m.map(|m| m.ratio))?,
                MatchingColumn::Status => match m {
                    Some(m) => out.str(m.status())?,
                    None => out.empty()?,
                },
                MatchingColumn::CamerasPaper => match &paper {
                    Some(p) => out.u64(p.cameras().len() as u64)?,
                    None => out.empty()?,
                },
                MatchingColumn::ElementsPaper => match &paper {
                    Some(p) => out.u64(p.elements().len() as u64)?,
                    None => out.empty()?,
                },
            }
        }
        out.end_row()
    })
}
