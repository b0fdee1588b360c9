//! # eca-io: camera descriptions and tables in and out
//!
//! The library between the geometry core ([`eca_core`]) and the front ends
//! (the `eca` command, the explorer): presets, TOML/JSON descriptions of
//! both formats with the schema check and closest-key suggestions, `--set`
//! overrides ([`config`]), the CSV writer with the toolkit's number format
//! ([`csv`]), column selection ([`mod@columns`]), the tables the CLI and the
//! explorer share ([`tables`]), and the one error type
//! ([`error::Error`]) whose kind a front end maps to its own reporting.
//!
//! ```
//! // A preset, an override, validated: the Table I camera moved to 150 mm.
//! let loaded = eca_io::config::load(
//!     Some("bishop-focused"),
//!     None,
//!     &["main_lens.position=150".to_string()],
//! )?;
//! let validated = loaded.validate()?;
//! assert!(matches!(validated, eca_io::config::Validated::MicroLens(_)));
//! # Ok::<(), eca_io::Error>(())
//! ```

#![warn(missing_docs)]

pub mod columns;
pub mod config;
pub mod csv;
pub mod error;
pub mod prescription;
pub mod tables;

pub use error::{Detail, Error, ErrorKind, Result};

/// Most bytes of a text input read whole (a config file, a depth list):
/// 16 MiB, far beyond any real description, so that `--config /dev/zero`
/// is refused instead of filling memory.
pub const MAX_TEXT_INPUT: u64 = 16 << 20;

/// Reads the file `path` given to option `option` whole, at most
/// [`MAX_TEXT_INPUT`] bytes, with [`read_text_file`]'s errors (for inputs
/// whose encoding is decided by their reader, as a Zemax file's).
pub fn read_file_bytes(path: &std::path::Path, option: &str) -> Result<Vec<u8>> {
    use std::io::Read;
    let shown = path.display();
    let file = std::fs::File::open(path).map_err(|e| {
        Error::input(format!(
            "{option} {shown}: cannot read the file ({e}); allowed: a readable text file"
        ))
    })?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err(Error::input(format!(
            "{option} {shown}: is a directory; allowed: a readable text file"
        )));
    }
    let mut bytes = Vec::new();
    file.take(MAX_TEXT_INPUT + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| {
            Error::input(format!(
                "{option} {shown}: cannot read the file ({e}); allowed: a readable text file"
            ))
        })?;
    if bytes.len() as u64 > MAX_TEXT_INPUT {
        return Err(Error::input(format!(
            "{option} {shown}: larger than {} MiB; allowed: a text file of at most {} MiB",
            MAX_TEXT_INPUT >> 20,
            MAX_TEXT_INPUT >> 20
        )));
    }
    Ok(bytes)
}

/// Reads the text file `path` given to option `option` (e.g. `--config`),
/// at most [`MAX_TEXT_INPUT`] bytes. Every failure is bad input naming the
/// option and the file: missing, unreadable, a directory, too large, not
/// UTF-8.
///
/// ```
/// let e = eca_io::read_text_file(std::path::Path::new("/nonexistent.toml"), "--config")
///     .unwrap_err();
/// assert_eq!(e.kind(), eca_io::ErrorKind::Input);
/// assert!(e.message().starts_with("--config /nonexistent.toml: cannot read"));
/// ```
pub fn read_text_file(path: &std::path::Path, option: &str) -> Result<String> {
    let shown = path.display();
    let bytes = read_file_bytes(path, option)?;
    String::from_utf8(bytes).map_err(|e| {
        Error::input(format!(
            "{option} {shown}: not UTF-8 text (invalid byte at offset {}); allowed: a UTF-8 text file",
            e.utf8_error().valid_up_to()
        ))
    })
}
