//! Whether an exact ECA exists (paper Sec. VII-A, IV-C): every two-aperture
//! element grouped under a common aperture, no pixel claimed twice.

use alloc::string::String;

/// Whether an exact ECA exists (paper Sec. VII-A and IV-C).
#[derive(Clone, Debug, PartialEq)]
pub struct Existence {
    /// True when every element could be grouped under a common aperture.
    pub exact: bool,
    /// Pixels that more than one element claimed (each was kept by the
    /// element whose chief ray is nearest the pupil centre).
    pub conflicting_pixels: u32,
    /// Pixels no element claimed (unpaired, incl. fully vignetted ones).
    pub unpaired_pixels: u32,
    /// Why not, in words (empty when exact).
    pub reason: String,
}
