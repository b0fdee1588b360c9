//! Phase space of the ECA (paper Sec. V-B, Fig. 7).
//!
//! At an evaluation plane `z = z_e` a ray is `(u, s)`: its height `u` on the
//! plane and its slope `s = dx/dz`. The rays of a two-aperture element are
//! those through both of its apertures; in phase space they fill a
//! parallelogram whose corners are the four rays joining an edge of the
//! micro-lens image to an edge of the pixel image. Moving the plane by `Δz`
//! shears every cell along u: `u' = u + Δz · s`.
//!
//! ```
//! use eca_core::{CameraSpec, Eca};
//! use eca_core::phase_space::cell;
//! let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
//! let element = eca.element(2047).unwrap();
//! let c = cell(&element, 500.0).unwrap();
//! // Shearing: at another plane the slopes are the same, heights move.
//! let d = cell(&element, 600.0).unwrap();
//! assert!((d.corners[0].1 - c.corners[0].1).abs() < 1e-12);
//! assert!((d.corners[0].0 - (c.corners[0].0 + 100.0 * c.corners[0].1)).abs() < 1e-9);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use crate::elements::TwoApertureElement;
use crate::float::Float;
use crate::homogeneous::HPoint;

/// A phase-space cell: the four corner rays `(u, s)` of one two-aperture
/// element at an evaluation plane, in order around the parallelogram:
/// (P edge 0, Q edge 0), (P edge 0, Q edge 1), (P edge 1, Q edge 1),
/// (P edge 1, Q edge 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Micro-lens index of the element.
    pub lens: u32,
    /// Pixel index of the element.
    pub pixel: u32,
    /// Corner rays `(u mm, s = dx/dz)`.
    pub corners: [(f64, f64); 4],
}

/// The ray through two homogeneous points as `(u, s)` at `z_e`, or `None`
/// when the points coincide or the ray is perpendicular to the axis.
pub fn ray_at(a: HPoint, b: HPoint, z_e: f64) -> Option<(f64, f64)> {
    let dx = a.w * b.x - b.w * a.x;
    let dz = a.w * b.z - b.w * a.z;
    if dz == 0.0 {
        return None;
    }
    let s = dx / dz;
    let (x0, z0) = a.to_cartesian().or_else(|| b.to_cartesian())?;
    let u = s.mul_add_(z_e - z0, x0);
    Some((u, s))
}

/// The phase-space cell of an element at the plane `z_e`; `None` when a
/// corner ray is perpendicular to the axis (never for a paraxial system).
pub fn cell(e: &TwoApertureElement, z_e: f64) -> Option<Cell> {
    let [p0, p1] = e.dmu_edges;
    let [q0, q1] = e.pixel_edges;
    Some(Cell {
        lens: e.lens,
        pixel: e.pixel,
        corners: [
            ray_at(p0, q0, z_e)?,
            ray_at(p0, q1, z_e)?,
            ray_at(p1, q1, z_e)?,
            ray_at(p1, q0, z_e)?,
        ],
    })
}
