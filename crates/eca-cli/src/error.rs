//! The one error type of the command, and how it maps to exit codes.
//!
//! Every error is reported exactly once, by [`crate::run`], as one line on
//! stderr: `eca: error: <message>`. The message names the parameter (or key,
//! column, file), the bad value and what is allowed.

use std::fmt;
use std::io;

/// What kind of failure an error is; decides the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Bad input: an argument, a config file, a value (exit code 2).
    Input,
    /// Anything else: I/O failures, internal errors (exit code 1).
    Failure,
    /// The reader of stdout went away (`eca … | head`): not an error, the
    /// command ends quietly with exit code 0.
    BrokenPipe,
}

/// An error of the `eca` command: a kind and a one-line message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CliError {
    kind: ErrorKind,
    message: String,
}

impl CliError {
    /// Bad input (exit code 2). Line breaks in `message` become spaces.
    pub fn input(message: impl Into<String>) -> CliError {
        CliError::new(ErrorKind::Input, message.into())
    }

    /// A failure that is not the user's input (exit code 1).
    pub fn failure(message: impl Into<String>) -> CliError {
        CliError::new(ErrorKind::Failure, message.into())
    }

    /// An I/O error while doing `context`; a broken pipe becomes
    /// [`ErrorKind::BrokenPipe`].
    pub fn io(context: impl fmt::Display, err: &io::Error) -> CliError {
        if err.kind() == io::ErrorKind::BrokenPipe {
            CliError::new(ErrorKind::BrokenPipe, String::new())
        } else {
            CliError::new(ErrorKind::Failure, format!("{context}: {err}"))
        }
    }

    /// A CSV writer error while writing `context`.
    pub fn csv(context: impl fmt::Display, err: csv::Error) -> CliError {
        match err.into_kind() {
            csv::ErrorKind::Io(e) => CliError::io(context, &e),
            other => CliError::failure(format!("{context}: {other:?}")),
        }
    }

    fn new(kind: ErrorKind, message: String) -> CliError {
        let message = one_line(&message);
        CliError { kind, message }
    }

    /// The kind of error.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The one-line message (empty for a broken pipe).
    pub fn message(&self) -> &str {
        &self.message
    }

    /// The process exit code: 2 for bad input, 1 for other failures, 0 for a
    /// closed stdout.
    pub fn exit_code(&self) -> u8 {
        match self.kind {
            ErrorKind::Input => 2,
            ErrorKind::Failure => 1,
            ErrorKind::BrokenPipe => 0,
        }
    }

    /// The same error with `prefix: ` in front of the message.
    pub fn context(mut self, prefix: impl fmt::Display) -> CliError {
        if self.kind != ErrorKind::BrokenPipe {
            self.message = format!("{prefix}: {}", self.message);
        }
        self
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

/// Collapses line breaks and runs of white space so that a message fits on
/// one line.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Shorthand for results of the command.
pub type Result<T, E = CliError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes() {
        assert_eq!(CliError::input("x").exit_code(), 2);
        assert_eq!(CliError::failure("x").exit_code(), 1);
        let pipe = io::Error::from(io::ErrorKind::BrokenPipe);
        assert_eq!(CliError::io("writing", &pipe).exit_code(), 0);
    }

    #[test]
    fn messages_are_one_line() {
        let e = CliError::input("a\n  b\tc").context("ctx");
        assert_eq!(e.message(), "ctx: a b c");
    }
}
