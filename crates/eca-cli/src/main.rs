//! `eca`: the command-line face of the ECA toolkit. All the work is done by
//! the `eca_cli` library; see `eca --help`.

fn main() -> std::process::ExitCode {
    eca_cli::run(std::env::args_os())
}
