//! An independent exact-rational reference for the ECA (docs/model.md).
//!
//! Everything here is built from 3×3 homogeneous matrices over
//! [`BigRational`](num_rational::BigRational), starting from the exact binary
//! values of the `f64` inputs. Nothing is rounded until a value is compared
//! with the core, and then only once ([`rational::to_f64`], correctly
//! rounded).
//!
//! * [`rational`]: exact values, correctly rounded conversion to `f64`, ulp
//!   distances;
//! * [`geometry`]: homogeneous points and matrices (thin lens, translation,
//!   lens with an offset axis and separated principal planes);
//! * [`reference`]: pairing, grouping and every per-camera property, the
//!   depth of field and the plane report, from the matrices alone;
//! * [`lattice`]: nearest-lens pairing on two-dimensional lattices and each
//!   lens's camera in both sections;
//! * [`field`]: which cameras see a point, real and theoretical baselines and
//!   accuracies, the depth of field at a point, and the continuous camera
//!   family, from the exact cameras and matrices.

pub mod field;
pub mod geometry;
pub mod lattice;
pub mod rational;
pub mod reference;
