//! The commands: each turns its raw arguments into a validated job, runs it
//! through the core and writes the result.
//!
//! Every command follows the same pattern: a module with a column enum
//! ([`crate::columns::Column`]), a `run(args) -> Result<()>`, and a line in
//! [`run`].

mod axis;
mod cameras;
mod compare;
mod elements;
mod fit;
mod grid;
mod map;
mod matching;
mod phase_space;
mod physical;
mod planes;
mod presets;
mod simulate_rays;
mod sweep;
mod validate;

use std::io::IsTerminal;

use eca_core::Eca;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::args::{CameraSource, Cli, Command};
use crate::config::{self, Loaded};
use crate::csvout::{CsvOut, Sink};
use crate::error::Result;

pub use axis::AxisColumn;
pub use cameras::CameraColumn;
pub use map::MapColumn;
pub use phase_space::CellColumn;
pub use physical::PhysicalColumn;
pub use planes::PlaneColumn;
pub use presets::PresetColumn;
pub use sweep::{SummaryColumn, Vary};

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Cameras(a) => cameras::run(a),
        Command::Planes(a) => planes::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Axis(a) => axis::run(a),
        Command::Map(a) => map::run(a),
        Command::PhaseSpace(a) => phase_space::run(a),
        Command::Presets(a) => presets::run(a),
        Command::Validate(a) => validate::run(a),
        Command::SimulateRays(a) => simulate_rays::run(a),
        Command::Physical(a) => physical::run(a),
        Command::Fit(a) => fit::run(a),
        Command::Elements(a) => elements::run(a),
        Command::Matching(a) => matching::run(a),
        Command::Grid(a) => grid::run(a),
        Command::Compare(a) => compare::run(a),
    }
}

/// The ECA of a command's camera: the micro-lens ECA of the paper's model,
/// or the general path's (general designs, and micro-lens cameras with
/// another pairing rule or vignetting).
#[allow(clippy::large_enum_variant)] // one per command run
pub(crate) enum Model {
    /// A micro-lens camera under the paper's rule.
    Lens(Eca),
    /// A general design (x section).
    Design(eca_core::design::DesignEca),
}

impl Model {
    /// Whether an exact ECA exists.
    fn existence(&self) -> eca_core::design::Existence {
        match self {
            Model::Lens(e) => e.existence(),
            Model::Design(d) => d.existence().clone(),
        }
    }

    /// Prints a warning on stderr when no exact ECA exists (O(1) for a
    /// micro-lens ECA that is exact).
    fn warn(&self) {
        if let Model::Lens(e) = self {
            if e.is_exact() {
                return;
            }
        }
        let ex = self.existence();
        if !ex.exact {
            eprintln!("warning: {}", ex.reason);
        }
    }

    /// The field model.
    fn field(&self) -> Result<eca_core::field::Field> {
        match self {
            Model::Lens(e) => Ok(eca_core::field::Field::new(e)),
            Model::Design(d) => {
                let cams: Vec<eca_core::VirtualCamera> =
                    d.cameras().iter().map(|c| c.camera).collect();
                let dof = cams.first().map(|c| c.depth_of_field).ok_or_else(|| {
                    crate::error::CliError::input(
                        "the design has no camera: no pixel is paired with a DMU element",
                    )
                })?;
                eca_core::field::Field::from_cameras(&cams, dof).ok_or_else(|| {
                    crate::error::CliError::input(
                        "the design's cameras lie on different planes, which the field \
                         properties do not support",
                    )
                })
            }
        }
    }

    /// Every camera (materialised).
    fn cameras(&self) -> Vec<eca_core::VirtualCamera> {
        match self {
            Model::Lens(e) => e.cameras().collect(),
            Model::Design(d) => d.cameras().iter().map(|c| c.camera).collect(),
        }
    }
}

/// Most two-aperture elements a command builds through the general path
/// (about 0.5 GB of element records).
pub const MAX_DESIGN_ELEMENTS: u64 = 16_000_000;

/// Loads, validates and builds the ECA of a camera of either format,
/// warning on stderr when no exact ECA exists.
fn load_model(source: &CameraSource) -> Result<(config::Validated, Model)> {
    let loaded = config::load_any(
        source.preset.as_deref(),
        source.config.as_deref(),
        &source.sets,
    )?;
    let v = config::validate_any(&loaded)?;
    if let (config::Description::MicroLens(spec), config::Validated::Design(_)) = (&loaded.desc, &v)
    {
        let afocal = spec.mla.sensor_distance == spec.mla.focal_length;
        if afocal && spec.eca.afocal_centre == eca_core::spec::AfocalCentre::Qw {
            eprintln!(
                "warning: with eca.pairing = \"{}\"{} the general path builds the P_W-centred \
                 cameras (one per micro-lens); the Q_W-centred afocal ECA is built under the \
                 paper's straight-behind rule without vignetting only",
                spec.eca.pairing.as_str(),
                if spec.eca.vignetting {
                    " and vignetting"
                } else {
                    ""
                }
            );
        }
    }
    if let config::Validated::Design(d) = &v {
        // The general path materialises every two-aperture element.
        let x = d.x();
        let per_pixel = match d.pairing() {
            eca_core::design::Pairing::All => x.elements.len(),
            _ => 1,
        };
        let work = u64::from(x.pixels) * per_pixel as u64;
        if work > MAX_DESIGN_ELEMENTS {
            return Err(crate::error::CliError::input(format!(
                "sensor.pixels = {}: {work} two-aperture elements through the general path; \
                 allowed: at most {MAX_DESIGN_ELEMENTS} (fewer pixels or elements; micro-lens \
                 cameras under the paper's rule have no such limit)",
                x.pixels
            )));
        }
    }
    let m = match &v {
        config::Validated::MicroLens(c) => Model::Lens(Eca::new(c)),
        config::Validated::Design(d) => Model::Design(eca_core::design::DesignEca::new(d)),
    };
    m.warn();
    Ok((v, m))
}

/// Loads the camera description of a command, with its overrides.
fn load(source: &CameraSource) -> Result<Loaded> {
    config::load(
        source.preset.as_deref(),
        source.config.as_deref(),
        &source.sets,
    )
}

/// Writes a CSV table to the output of a command: opens the sink, lets
/// `body` write the table, flushes and commits (renames the file into
/// place). On error nothing is committed.
fn write_table(
    output: &crate::args::OutputArgs,
    body: impl FnOnce(&mut CsvOut<'_>, bool) -> Result<()>,
) -> Result<()> {
    let mut sink = Sink::open(output.output.as_deref())?;
    let to_terminal = sink.is_terminal();
    {
        let mut out = CsvOut::new(sink.writer());
        body(&mut out, to_terminal)?;
        out.finish()?;
    }
    sink.commit()
}

/// A progress bar on stderr, shown only for long runs, only when stderr is
/// a terminal and the table does not go to that terminal too.
struct Progress(Option<ProgressBar>);

impl Progress {
    /// A bar over `total` units, shown when `total >= min_total`.
    fn new(total: u64, min_total: u64, output_is_terminal: bool, what: &'static str) -> Progress {
        let show = total >= min_total && !output_is_terminal && std::io::stderr().is_terminal();
        if !show {
            return Progress(None);
        }
        let style = ProgressStyle::with_template(
            "{msg} [{bar:40}] {human_pos}/{human_len} ({elapsed} elapsed, {eta} left)",
        )
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
            .with_style(style)
            .with_message(what);
        Progress(Some(bar))
    }

    /// Advances by `n` units.
    #[inline]
    fn inc(&self, n: u64) {
        if let Some(b) = &self.0 {
            b.inc(n);
        }
    }

    /// Removes the bar.
    fn finish(self) {
        if let Some(b) = self.0 {
            b.finish_and_clear();
        }
    }
}
