//! Two-dimensional arrays: rectangular pixel and lens grids in x and y.
//!
//! With rotationally symmetric optics on one axis and rectangular grids, the
//! first-order imaging separates: the x coordinates of every image follow
//! from the x section (x pixel and lens grids) and the y coordinates from the
//! y section, through the same matrices, and image planes are the same in
//! both. Virtual camera `(i, j)` of the full grid therefore has the x centre
//! and x view direction of camera `i` of the x-section ECA and the y ones of
//! camera `j` of the y-section ECA, on their common centre plane.
//!
//! ```
//! use eca_core::{CameraSpec, Eca};
//! let mut spec = CameraSpec::table_i_focused();
//! spec.sensor.pixels_y = Some(2730);
//! spec.mla.lenses_y = Some(182);
//! let camera = spec.validate()?;
//! let ex = Eca::new(&camera);
//! let ey = Eca::new(&camera.y_camera().unwrap());
//! let xs: Vec<_> = ex.cameras().collect();
//! let ys: Vec<_> = ey.cameras().collect();
//! let grid: Vec<_> = eca_core::grid::grid(&xs, &ys).collect();
//! assert_eq!(grid.len(), 273 * 182);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use crate::float::Float;
use crate::homogeneous::{PlaneZ, Position};
use crate::properties::VirtualCamera;

/// One camera of a two-dimensional ECA.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GridCamera {
    /// Index in the x section.
    pub ix: u32,
    /// Index in the y section.
    pub iy: u32,
    /// Centre `(x, y)` on the centre plane (mm), or the direction slopes
    /// `(dx/dz, dy/dz)` when the plane is at infinity.
    pub centre: (f64, f64),
    /// The centre plane.
    pub centre_z: PlaneZ,
    /// View directions in the xz and yz planes (rad).
    pub view_direction: (f64, f64),
    /// Angles of view in the xz and yz planes (rad).
    pub angle_of_view: (f64, f64),
    /// Virtual pixels along x and y.
    pub pixels: (u32, u32),
}

/// Whether two centre planes agree (to 1e-9 relative).
fn same_plane(a: Position, b: Position) -> bool {
    match (a.plane(), b.plane()) {
        (PlaneZ::Infinity, PlaneZ::Infinity) => true,
        (PlaneZ::Finite(x), PlaneZ::Finite(y)) => {
            (x - y).abs_() <= 1e-9 * (1.0 + x.abs_().max(y.abs_()))
        }
        _ => false,
    }
}

/// The full grid of cameras `(i, j)`, row by row (`j` outer), from the x-
/// and y-section cameras. Pairs whose centre planes differ (not possible for
/// one optical train) are skipped.
pub fn grid<'a>(
    xs: &'a [VirtualCamera],
    ys: &'a [VirtualCamera],
) -> impl Iterator<Item = GridCamera> + 'a {
    grid_lazy(
        xs.len(),
        ys.len(),
        move |i| xs.get(i).copied(),
        move |j| ys.get(j).copied(),
    )
}

/// The full grid as [`grid`], with the section cameras computed when needed
/// (`x(i)`, `y(j)`: the lazy micro-lens ECA's `camera`): memory O(1)
/// whatever the sections' sizes, each x camera computed once per row.
pub fn grid_lazy<'a>(
    nx: usize,
    ny: usize,
    x: impl Fn(usize) -> Option<VirtualCamera> + Copy + 'a,
    y: impl Fn(usize) -> Option<VirtualCamera> + 'a,
) -> impl Iterator<Item = GridCamera> + 'a {
    (0..ny).filter_map(y).flat_map(move |cy| {
        (0..nx)
            .filter_map(x)
            .filter(move |cx| same_plane(cx.centre, cy.centre))
            .map(move |cx| GridCamera {
                ix: cx.index,
                iy: cy.index,
                centre: (cx.centre.on_plane(), cy.centre.on_plane()),
                centre_z: cx.centre.plane(),
                view_direction: (cx.view_direction, cy.view_direction),
                angle_of_view: (cx.angle_of_view, cy.angle_of_view),
                pixels: (cx.sensor.pixels, cy.sensor.pixels),
            })
    })
}
