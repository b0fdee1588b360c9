//! # eca-fit: the validation pipeline of the paper (Sec. VI)
//!
//! From the world rays of a light-field camera's pixels to its main lens.
//! Used by the `eca simulate-rays` and `eca fit` commands and by the
//! explorer's fit panel.
//!
//! 1. [`rays`]: ray data, measured (read from CSV) or simulated from the
//!    first-order model ([`rays::simulate`], with optional noise and tilt).
//! 2. [`extract`]: the properties of the sub-views — centres of perspective,
//!    view directions, the best-focus plane, a common optical axis.
//! 3. [`fit`]: the global weighted least-squares fit (eq. 11) of the main
//!    lens' focal length, principal-plane separation, position at ΔZ = 0
//!    and the MLA shift `t_p`, with standard uncertainties.
//! 4. [`plot`]: measured against fitted properties per displacement (the
//!    paper's Figs. 15 and 16), as data ([`plot::plot_data`]) and as a PNG.
//!
//! ```
//! use eca_fit::{extract, fit, rays};
//! let truth = eca_io::config::load(Some("lytro-f01"), None, &[])?.camera_spec()?.clone();
//! let opts = rays::SimulateOptions { displacements: rays::linspace(0.0, 4.0, 3), ..Default::default() };
//! let rays = rays::simulate(&truth.validate().unwrap(), &opts)?;
//! let props = extract::extract(&rays, extract::ExtractOptions { exclude: 1, axis: None })?;
//! let mut start = truth.clone();
//! start.set("main_lens.position", 30.0).unwrap();
//! let report = fit::fit(&start, &props)?;
//! let h = report.get("main_lens.position").unwrap();
//! assert!((h.value - 26.4).abs() < 1e-6 * 26.4);
//! let panels = eca_fit::plot::plot_data(&report, 50);
//! assert_eq!(panels.len(), 4);
//! # Ok::<(), eca_fit::Error>(())
//! ```

#![warn(missing_docs)]

pub mod extract;
pub mod fit;
pub mod plot;
pub mod rays;

/// The error type of the pipeline: the I/O libraries' error (bad data is
/// [`ErrorKind::Input`], a solver that does not converge
/// [`ErrorKind::Failure`]).
pub use eca_io::error::{Error, ErrorKind, Result};
