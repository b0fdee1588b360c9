//! # eca-core: the Equivalent Camera Array model of light-field cameras
//!
//! A light-field camera — a micro-lens array behind a main lens, focused or
//! afocal, and the other designs of the paper's Fig. 3 — is abstracted as a
//! virtual array of cameras in object space, its **Equivalent Camera Array**
//! (L. Mignard-Debise, J. Restrepo, I. Ihrke, "A Unifying First-Order Model
//! for Light-Field Cameras: the Equivalent Camera Array", IEEE TCI 3(4),
//! 2017). This crate builds the ECA from a camera description and computes
//! its first-order properties.
//!
//! ## Conventions (docs/model.md, identical to the paper's)
//!
//! * 2D meridional plane `(x, z)`, lengths in **millimetres**, angles in
//!   **radians**, measured from +z and positive toward +x (`tan = dx/dz`).
//! * The micro-lens array (MLA) is at `z = 0`, the sensor at `z = -b`, the
//!   main lens' back principal plane at `z = H_z`, its front principal plane
//!   at `H_z + L_H`; object space is at larger z. Rays run sensor → object.
//! * Micro-lens `t ∈ 0..n_p` has centre `x_t = t_p + d_p (t - (n_p-1)/2)`;
//!   pixel `v ∈ 0..n_s` has centre `x_v = d_s (v - (n_s-1)/2)` (paper
//!   indices are ours plus one).
//! * Points are homogeneous ([`homogeneous::HPoint`]); a point at infinity is
//!   a direction and stays one. No NaN and no `f64::INFINITY` stand-in is
//!   produced anywhere: infinite values are typed
//!   ([`homogeneous::PlaneZ`], [`homogeneous::ExtReal`]).
//! * On a plane at infinity a "position" is a slope `dx/dz` and a pitch is a
//!   slope pitch.
//!
//! ## Example: the Table I camera
//!
//! ```
//! use eca_core::{Eca, CameraSpec};
//!
//! let camera = CameraSpec::table_i_focused().validate()?;
//! let eca = Eca::new(&camera);
//! assert_eq!(eca.len(), 273);
//! let cam0 = eca.camera(0).expect("camera 0 exists");
//! println!("camera 0 view direction: {:.6}°", cam0.view_direction.to_degrees());
//! // The focused view direction is -atan(x_t / f_H), whatever H_z (up to
//! // the binary rounding of 0.135 = 15 × 0.009, which is not exact).
//! let moved = eca.with_main_lens_position(150.0)?;
//! let again = moved.camera(0).unwrap();
//! assert!((again.view_direction - cam0.view_direction).abs() < 1e-12);
//! # Ok::<(), eca_core::SpecError>(())
//! ```
//!
//! ## Features
//!
//! * `std` (default): float functions from the standard library,
//!   `std::error::Error` for the error types.
//! * `libm`: float functions from `libm`, for `#![no_std]` targets (with
//!   `alloc`). One of `std` and `libm` is required.
//! * `serde`: `Serialize`/`Deserialize` for the camera descriptions (TOML and
//!   JSON configs) and the results.

#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

extern crate alloc;

mod arctan;
pub mod design;
pub mod eca;
pub mod elements;
pub mod existence;
pub mod family;
pub mod field;
mod float;
pub mod grid;
pub mod homogeneous;
pub mod keys;
pub mod lattice_eca;
pub mod model;
mod numeric;
pub mod optics;
pub mod options;
pub mod phase_space;
pub mod prescription;
pub mod properties;
pub mod raytrace;
pub mod spec;
pub mod validity;

pub use design::{DesignEca, DesignSpec};
/// The same closed forms evaluated plainly in `f32`/`f64`, without the
/// compensated arithmetic: the bare loop that the benchmarks and the
/// accuracy report compare the model against. Not the model's answer.
pub use eca::closed_form::plain;
pub use eca::{Eca, EcaKind, Method, PlaneReport};
pub use field::Field;
pub use homogeneous::{ExtReal, HPoint, Nature, PlaneZ, Position};
pub use model::{AnyEca, Description, ElementBudget, Validated};
pub use properties::{DepthOfField, DofStatus, PhysicalCamera, VirtualCamera};
pub use spec::lattice;
pub use spec::{Camera, CameraSpec, SpecError};
