//! The validation pipeline of the paper (Sec. VI): from the world rays of a
//! light-field camera's pixels to its main lens.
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
//! use eca_cli::validation::{extract, fit, rays};
//! let truth = eca_cli::config::load(Some("lytro-f01"), None, &[])?.spec;
//! let opts = rays::SimulateOptions { displacements: rays::linspace(0.0, 4.0, 3), ..Default::default() };
//! let rays = rays::simulate(&truth.validate().unwrap(), &opts)?;
//! let props = extract::extract(&rays, extract::ExtractOptions { exclude: 1, axis: None })?;
//! let mut start = truth.clone();
//! start.set("main_lens.position", 30.0).unwrap();
//! let report = fit::fit(&start, &props)?;
//! let h = report.get("main_lens.position").unwrap();
//! assert!((h.value - 26.4).abs() < 1e-6 * 26.4);
//! let panels = eca_cli::validation::plot::plot_data(&report, 50);
//! assert_eq!(panels.len(), 4);
//! # Ok::<(), eca_cli::error::CliError>(())
//! ```

pub mod extract;
pub mod fit;
pub mod plot;
pub mod rays;
