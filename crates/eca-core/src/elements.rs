//! Two-aperture elements: a pixel and the DMU element it is paired with, as
//! imaged into object space (paper Sec. III-A, Fig. 2). The unit of the
//! phase-space view and of `eca elements`.

use crate::homogeneous::HPoint;

/// A two-aperture element (paper Fig. 2, right): the images of a pixel and of
/// its micro-lens aperture in object space. Edges are ordered by ascending
/// element coordinate (lower edge first, before imaging).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoApertureElement {
    /// Micro-lens index `t`.
    pub lens: u32,
    /// Pixel index `v`.
    pub pixel: u32,
    /// Centre of the micro-lens image (on P_W).
    pub dmu_centre: HPoint,
    /// Edges of the micro-lens image.
    pub dmu_edges: [HPoint; 2],
    /// Centre of the pixel image (on Q_W).
    pub pixel_centre: HPoint,
    /// Edges of the pixel image.
    pub pixel_edges: [HPoint; 2],
}
