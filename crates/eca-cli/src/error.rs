//! The error type of the command, and how it maps to exit codes.
//!
//! Every error is reported exactly once, by [`crate::run`], as one line on
//! stderr: `eca: error: <message>`. The message names the parameter (or key,
//! column, file), the bad value and what is allowed. The type is the I/O
//! libraries' [`eca_io::Error`]; this module decides the exit codes.

use std::fmt;
use std::io;

pub use eca_io::error::{Error as CliError, ErrorKind, Result, one_line};

/// The process exit code of an error: 2 for bad input, 1 for other
/// failures, 0 for a closed stdout.
pub fn exit_code(e: &CliError) -> u8 {
    match e.kind() {
        ErrorKind::Input => 2,
        ErrorKind::BrokenPipe => 0,
        _ => 1,
    }
}

/// Prints `warning: <message>` on stderr (one line). A closed or full
/// stderr is ignored: a warning nobody can read never ends the command
/// (`eprintln!` would panic).
pub fn warn(message: impl fmt::Display) {
    use std::io::Write;
    let line = one_line(&message.to_string());
    let _ = writeln!(io::stderr().lock(), "warning: {line}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes() {
        assert_eq!(exit_code(&CliError::input("x")), 2);
        assert_eq!(exit_code(&CliError::failure("x")), 1);
        let pipe = io::Error::from(io::ErrorKind::BrokenPipe);
        assert_eq!(exit_code(&CliError::io("writing", &pipe)), 0);
    }
}
