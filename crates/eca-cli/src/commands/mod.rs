//! The commands: each turns its raw arguments into a validated job, runs it
//! through the core and writes the result.
//!
//! Every command follows the same pattern: a module with a column enum
//! ([`crate::columns::Column`]), a `run(args) -> Result<()>`, and a line in
//! [`run`].

mod axis;
mod cameras;
mod compare;
mod depth;
mod elements;
mod fit;
mod focus;
mod grid;
mod lens;
mod map;
mod map_lattice;
mod matching;
mod phase_space;
mod physical;
mod planes;
mod presets;
mod see;
mod simulate_rays;
mod sweep;
mod validate;
mod validity;

use std::io::IsTerminal;

use eca_core::{AnyEca, ElementBudget};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::args::{CameraSource, Cli, Command};
use crate::config::{self, Loaded};
use crate::csvout::{CsvOut, Sink};
use crate::error::Result;

pub use axis::AxisColumn;
pub use cameras::CameraColumn;
pub use depth::DepthColumn;
pub use focus::{FocusColumn, TypeColumn};
pub use lens::LensColumn;
pub use map::MapColumn;
pub use phase_space::CellColumn;
pub use physical::PhysicalColumn;
pub use planes::PlaneColumn;
pub use presets::PresetColumn;
pub use see::SeeColumn;
pub use sweep::{SummaryColumn, Vary};
pub use validity::ValidityColumn;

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
        Command::Focus(a) => focus::run(a),
        Command::Depth(a) => depth::run(a),
        Command::See(a) => see::run(a),
        Command::Lens(a) => lens::run(a),
        Command::Validity(a) => validity::run(a),
    }
}

/// Prints a warning on stderr when no exact ECA exists (O(1) for a
/// micro-lens ECA that is exact).
fn warn_existence(eca: &AnyEca) {
    if !eca.is_exact() {
        crate::error::warn(eca.existence().reason());
    }
}

/// The field model of an ECA (bad input when a design has none).
fn field_of(eca: &AnyEca) -> Result<eca_core::field::Field> {
    eca.field()
        .map_err(|e| crate::error::CliError::input(e.to_string()))
}

/// Loads, validates and builds the ECA of a camera of either format under
/// the default element budget, warning on stderr about the routing and
/// when no exact ECA exists.
fn load_model(source: &CameraSource) -> Result<(config::Validated, AnyEca)> {
    let loaded = config::load(
        source.preset.as_deref(),
        source.config.as_deref(),
        &source.sets,
    )?;
    let v = loaded.validate()?;
    if matches!(v, config::Validated::Design(_))
        && let Some(note) = loaded.desc.routing_note()
    {
        crate::error::warn(note);
    }
    let m = v
        .build(ElementBudget::DEFAULT)
        .map_err(|e| crate::error::CliError::input(e.to_string()))?;
    warn_existence(&m);
    Ok((v, m))
}

/// The error of a command that does not cover two-dimensional lattices
/// yet.
fn not_for_lattice(command: &str) -> crate::error::CliError {
    crate::error::CliError::input(format!(
        "`eca {command}` works on section models; this camera has a two-dimensional lattice \
         (use `eca cameras`, `eca focus` or `eca depth`)"
    ))
}

/// Rejects `--lens-type` on commands without a type filter.
fn no_lens_type(args: &crate::args::CamerasArgs, command: &str) -> Result<()> {
    match args.lens_type {
        Some(_) => Err(crate::error::CliError::input(format!(
            "--lens-type applies to `eca cameras`, not to `eca {command}`"
        ))),
        None => Ok(()),
    }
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
