//! # eca-cli: the `eca` command
//!
//! Raw arguments ([`args`], clap) → a validated job ([`config`]: presets,
//! TOML/JSON files, `--set` overrides; [`columns`]: `--columns`) → the core
//! ([`eca_core`]) → a CSV table ([`csvout`]). The binary's `main` only calls
//! [`run`].
//!
//! Errors ([`error::CliError`]) are reported once, as one line on stderr,
//! with exit code 2 for bad input and 1 for other failures. A closed stdout
//! (`eca … | head`) ends the command quietly with exit code 0. Output files
//! are written atomically: a failed run leaves none behind.
//!
//! ```
//! // The library entry point takes the arguments the binary would get.
//! let code = eca_cli::run(["eca", "presets", "--columns", "name"]);
//! assert_eq!(code, std::process::ExitCode::SUCCESS);
//! ```

#![warn(missing_docs)]

pub mod args;
pub mod commands;
pub mod csvout;
pub mod error;
pub mod heatmap;
pub mod signals;

// The libraries the commands are built on.
use eca_fit as validation;
use eca_io::{columns, config};

use std::ffi::OsString;
use std::io::Write;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches};

use crate::columns::Column;

use crate::error::{CliError, ErrorKind};

/// Runs the `eca` command with the given arguments (the first is the program
/// name) and returns its exit code. Prints errors to stderr; never panics on
/// user input.
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let parsed = command()
        .try_get_matches_from(args)
        .and_then(|m| args::Cli::from_arg_matches(&m));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => return clap_error(&e),
    };
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => report(&e),
    }
}

/// Prints an error (one line) and returns its exit code.
fn report(e: &CliError) -> ExitCode {
    if e.kind() != ErrorKind::BrokenPipe {
        // Nothing sensible is left to do if stderr is gone too.
        let _ = writeln!(std::io::stderr(), "eca: error: {e}");
    }
    ExitCode::from(error::exit_code(e))
}

/// clap's errors: help and version go to stdout as clap prints them; a usage
/// error becomes one line (its message and tip, without the usage block).
fn clap_error(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind as K;
    match e.kind() {
        K::DisplayHelp | K::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        // `eca` alone: one line, not the whole help on stderr.
        K::DisplayHelpOnMissingArgumentOrSubcommand => report(&CliError::input(format!(
            "no command given; allowed: {} (`eca --help` describes them)",
            subcommands().join(", ")
        ))),
        _ => {
            let text = e.render().to_string();
            let parts: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:"))
                .filter(|l| !l.is_empty() && !l.starts_with("For more information"))
                .collect();
            let mut msg = parts.join("; ");
            if let Some(rest) = msg.strip_prefix("error: ") {
                msg = rest.to_owned();
            }
            if e.kind() == K::InvalidSubcommand {
                msg.push_str(&format!("; allowed: {}", subcommands().join(", ")));
            }
            report(&CliError::input(msg))
        }
    }
}

/// Names of the commands, for error messages.
fn subcommands() -> Vec<String> {
    args::Cli::command()
        .get_subcommands()
        .map(|c| c.get_name().to_owned())
        .collect()
}

/// The rays file format, in the help of `simulate-rays` and `fit`.
const RAYS_HELP: &str = "\
Rays file (CSV, one row per pixel and displacement; columns by name, any order):
  dz_mm         main-lens displacement ΔZ (mm), added to main_lens.position
  subview       sub-view index: the ECA camera index of `eca cameras`
  pixel         pixel of the sub-view image; rays with the same pixel in different
                sub-views correspond (afocal: the micro-lens index t; focused: the
                pixel's place in its micro-image)
  sensor_pixel  sensor pixel index v (optional)
  x_mm, z_mm    a point of the ray (mm); simulated rays: where they leave the main
                lens (its front principal plane)
  dir_x, dir_z  the ray direction toward object space (any non-zero length)
Simulated rays are the chief rays of the first-order model: pixel centre -> micro-lens
centre -> thick main lens (optionally tilted about its back principal point).";

/// The output of `fit`, in its help.
const FIT_HELP: &str = "\
Rays file: the columns of `eca simulate-rays --help` (dz_mm, subview, pixel,
[sensor_pixel,] x_mm, z_mm, dir_x, dir_z).

Output (-o FILE or stdout), TOML for the fitted keys, with comments:
  main_lens.focal_length = F # ± U mm (standard uncertainty)
  main_lens.principal_plane_separation, main_lens.position (at ΔZ = 0), mla.shift alike
  # residual centre_x_mm | centre_z_mm | view_direction_deg | best_focus_z_mm: count, rms,
    max |measured - fitted|, sigma (typical standard uncertainty of the data)
  # optical axis (fitted) and the residual variance
The camera given (--preset/--config/--set) is the start of the fit and supplies the
sensor and micro-lens array; it must be afocal (b = f_p), like the paper's Lytro.
Errors (exit 2): missing columns, bad or non-finite numbers (row and column named),
fewer than 2 sub-views, parallel rays, data that do not determine the parameters.
A solver that does not converge exits with 1.";

/// The clap command, with the valid column names (and sweep keys) in each
/// command's help, taken from the column enums so they cannot drift.
fn command() -> clap::Command {
    fn names<C: Column>() -> String {
        C::ALL
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>()
            .join(", ")
    }
    let cameras = names::<commands::CameraColumn>();
    let keys = eca_core::spec::NUMERIC_KEYS.join(", ");
    let presets = config::preset_names().join(", ");
    args::Cli::command()
        .after_help(format!("Presets: {presets}"))
        .mut_subcommand("cameras", |c| c.after_help(format!("Columns: {cameras}")))
        .mut_subcommand("planes", |c| {
            c.after_help(format!("Columns: {}", names::<commands::PlaneColumn>()))
        })
        .mut_subcommand("sweep", |c| {
            c.after_help(format!(
                "Keys: {keys}\n\nColumns (after the varied key): {cameras}\n\n\
                 Columns with --summary: {}",
                names::<commands::SummaryColumn>()
            ))
        })
        .mut_subcommand("phase-space", |c| {
            c.after_help(format!("Columns: {}", names::<commands::CellColumn>()))
        })
        .mut_subcommand("simulate-rays", |c| c.after_help(RAYS_HELP))
        .mut_subcommand("fit", |c| c.after_help(FIT_HELP))
        .mut_subcommand("presets", |c| {
            c.after_help(format!("Columns: {}", names::<commands::PresetColumn>()))
        })
}
