//! Whether an exact ECA exists (paper Sec. VII-A, IV-C): every two-aperture
//! element grouped under a common aperture, no pixel claimed twice.

use alloc::string::{String, ToString};
use core::fmt;

/// Why no exact ECA exists.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ExistenceIssue {
    /// An afocal camera asked for its Q_W-centred ECA, but the micro-lens
    /// pitch is not an integer number of pixels (`ratio` pixels per lens):
    /// pixels at one offset behind different micro-lenses share no
    /// aperture on Q_W. The P_W-centred cameras (exact) are built instead.
    NonIntegerPitchRatio {
        /// `mla.pitch / sensor.pixel_pitch`.
        ratio: f64,
    },
    /// Pixels paired with more than one DMU element (overlapping
    /// micro-images: the f-number matching rule of Sec. IV-C is broken).
    /// Each was kept by the element whose chief ray passes nearest the pupil
    /// centre.
    ConflictingPixels {
        /// How many pixels.
        count: u32,
    },
    /// Sub-aperture cameras (one per pixel offset) were asked for, but the
    /// micro-image centres lie at different offsets from the pixel grid
    /// (hexagonal or rotated lattices, a micro-image pitch that is not a
    /// whole number of pixels): elements are grouped by nearest offset.
    UnequalOffsets {
        /// The largest deviation of an element's offset from its camera's
        /// (mm on the sensor).
        spread: f64,
    },
    /// Pixel-offset cameras were asked for, but the relay optics image the
    /// sensor to infinity, where pixel offsets from the micro-image centres
    /// are undefined: one camera per DMU element is built instead.
    OffsetsUndefined,
}

impl fmt::Display for ExistenceIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ExistenceIssue::NonIntegerPitchRatio { ratio } => write!(
                f,
                "no exact Q_W-centred ECA: mla.pitch / sensor.pixel_pitch = {ratio} pixels per \
                 micro-lens is not an integer, so pixels at one offset behind different \
                 micro-lenses do not share an aperture on Q_W; the P_W-centred cameras (one \
                 per micro-lens, exact) are reported instead"
            ),
            ExistenceIssue::ConflictingPixels { count } => write!(
                f,
                "{count} pixel(s) are paired with more than one DMU element (overlapping \
                 micro-images, the f-number matching rule of Sec. IV-C is broken): their \
                 elements cannot be grouped under one aperture per camera; each was kept by \
                 the element whose chief ray passes nearest the pupil centre"
            ),
            ExistenceIssue::UnequalOffsets { spread } => write!(
                f,
                "no exact sub-aperture ECA: the micro-image centres lie at different \
                 offsets from the pixel grid (up to {spread} mm from the cameras' offsets); \
                 the elements are grouped by nearest offset, as a light-field decoder \
                 resamples them"
            ),
            ExistenceIssue::OffsetsUndefined => f.write_str(
                "no pixel-offset cameras: the relay optics image the sensor to infinity, \
                 where offsets from the micro-image centres are undefined; one camera per \
                 DMU element is reported instead",
            ),
        }
    }
}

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
    /// Why not (`None` when exact).
    pub issue: Option<ExistenceIssue>,
}

impl Existence {
    /// Why not, in words (empty when exact).
    pub fn reason(&self) -> String {
        self.issue.map(|i| i.to_string()).unwrap_or_default()
    }
}
