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
pub mod tables;

pub use error::{Error, ErrorKind, Result};
