//! `eca-viz`: the desktop explorer of Equivalent Camera Arrays. All logic is
//! in the library; see `eca-viz --help`.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = eca_viz::cli::Args::parse();
    match eca_viz::cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eca_viz::cli::stderr_line(format_args!("eca-viz: error: {e:#}"));
            ExitCode::from(1)
        }
    }
}
