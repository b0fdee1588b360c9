//! The options of the camera descriptions: the pairing rule, the afocal
//! centre, the DMU kind and the micro-lens lattice's kind, row axis and
//! aperture — each with its config names ([`Choice::ALL`],
//! [`Choice::as_str`]) and `FromStr`, so that every front end lists and
//! parses them from this one place.

use core::fmt;
use core::str::FromStr;

/// A value that is one of a few named choices.
pub trait Choice: Copy + PartialEq + Sized + 'static {
    /// The key it is set with (`eca.pairing`).
    const KEY: &'static str;
    /// Every choice, in documentation order.
    const ALL: &'static [Self];
    /// The config names, in the order of [`Choice::ALL`].
    const NAMES: &'static [&'static str];
    /// Its config name.
    fn as_str(self) -> &'static str {
        let i = Self::ALL.iter().position(|c| *c == self).unwrap_or(0);
        Self::NAMES[i]
    }
    /// The config names, in the order of [`Choice::ALL`].
    fn names() -> impl Iterator<Item = &'static str> {
        Self::NAMES.iter().copied()
    }
    /// The choice named `name`.
    fn parse(name: &str) -> Result<Self, UnknownChoice> {
        Self::ALL
            .iter()
            .copied()
            .find(|c| c.as_str() == name)
            .ok_or(UnknownChoice {
                key: Self::KEY,
                allowed: Self::NAMES.to_vec(),
            })
    }
}

/// A name that is none of a key's choices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownChoice {
    /// The key.
    pub key: &'static str,
    /// The allowed names.
    pub allowed: alloc::vec::Vec<&'static str>,
}

impl fmt::Display for UnknownChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: allowed: {}", self.key, self.allowed.join(", "))
    }
}

#[cfg(feature = "std")]
impl std::error::Error for UnknownChoice {}

macro_rules! from_str_by_choice {
    ($t:ty) => {
        impl $t {
            /// Its config name (as [`Choice::as_str`], callable without the
            /// trait in scope).
            pub fn as_str(self) -> &'static str {
                <$t as Choice>::as_str(self)
            }
        }
        impl FromStr for $t {
            type Err = UnknownChoice;
            fn from_str(s: &str) -> Result<Self, UnknownChoice> {
                <$t as Choice>::parse(s)
            }
        }
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

/// Which ECA to build for an afocal camera (`b = f_p`), paper Fig. 7.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum AfocalCentre {
    /// Cameras centred on Q_W (the main lens' front focal plane), one per
    /// relative pixel offset (Fig. 7 right). The default.
    #[default]
    Qw,
    /// Cameras centred on P_W, one per micro-lens (Fig. 7 middle).
    Pw,
}

impl Choice for AfocalCentre {
    const KEY: &'static str = "eca.afocal_centre";
    const ALL: &'static [AfocalCentre] = &[AfocalCentre::Qw, AfocalCentre::Pw];
    const NAMES: &'static [&'static str] = &["qw", "pw"];
}
from_str_by_choice!(AfocalCentre);

/// How a general design's two-aperture elements are grouped into virtual
/// cameras (docs/model.md, "Sub-aperture cameras").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Grouping {
    /// One camera per DMU element, centred on the element's image (P_W for
    /// a micro-lens array). The default.
    #[default]
    Element,
    /// One camera per pixel offset from each element's micro-image centre
    /// (the sub-aperture cameras of an afocal array, as light-field decoders
    /// form them): under straight-behind pairing the centre is the lens
    /// centre projected along the axis and the cameras are centred on Q_W;
    /// under the pupil rules it is the projection of the pupil centre and
    /// the cameras are centred on the entrance pupil.
    PixelOffset,
}

impl Choice for Grouping {
    const KEY: &'static str = "eca.grouping";
    const ALL: &'static [Grouping] = &[Grouping::Element, Grouping::PixelOffset];
    const NAMES: &'static [&'static str] = &["element", "pixel-offset"];
}
from_str_by_choice!(Grouping);

/// How pixels are paired with DMU elements (docs/model.md, "Pairing").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Pairing {
    /// The paper's rule: the pixel (as imaged by the relay, unfolded by the
    /// element's mirrors) projected along z onto the DMU plane lies in the
    /// element's cell `[c - p/2, c + p/2)`.
    #[default]
    StraightBehind,
    /// By micro-image centres: the pixel belongs to the element whose
    /// micro-image centre (the projection of the pupil centre through the
    /// element centre) is nearest, i.e. the chief ray from the pixel through
    /// the pupil centre crosses the DMU plane in the element's cell.
    MicroImageCentre,
    /// The paper's KaleidoCamera rule (Sec. IV-C): the pixel pairs with every
    /// element whose chief ray (pixel → element centre) passes through the
    /// pupil aperture. A pixel may get none (under-filled micro-images) or
    /// several (over-filled: no exact ECA; the ray nearest the pupil centre
    /// is kept).
    PupilProjection,
    /// Time-multiplexed (programmable aperture): every pixel pairs with every
    /// element, one exposure per element.
    All,
}

impl Choice for Pairing {
    const KEY: &'static str = "eca.pairing";
    const ALL: &'static [Pairing] = &[
        Pairing::StraightBehind,
        Pairing::MicroImageCentre,
        Pairing::PupilProjection,
        Pairing::All,
    ];
    const NAMES: &'static [&'static str] = &[
        "straight-behind",
        "micro-image-centre",
        "pupil-projection",
        "all",
    ];
}

/// What the directional multiplexing unit is made of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DmuKind {
    /// A regular array of lenses (`pitch`, `count`, `focal_length`,
    /// optional `aperture` ≤ pitch, `shift`).
    #[default]
    LensArray,
    /// A regular array of pinholes or open cells (`pitch`, `count`,
    /// `aperture` ≤ pitch, `shift`); no refraction.
    PinholeArray,
    /// Explicit apertures (an aperture mask, e.g. a programmable aperture):
    /// `centres` (ascending) and one `aperture` width; no refraction.
    Apertures,
    /// A pickup lens (`focal_length`, `aperture`, offset `shift`) at the
    /// entrance of a mirror light pipe of width `pitch`: the mirrors make
    /// `count` (odd) virtual copies of the lens and of everything behind it,
    /// at `k·pitch`, mirrored for odd `k` (paper Fig. 3d).
    LightPipe,
}

impl Choice for DmuKind {
    const KEY: &'static str = "dmu.kind";
    const ALL: &'static [DmuKind] = &[
        DmuKind::LensArray,
        DmuKind::PinholeArray,
        DmuKind::Apertures,
        DmuKind::LightPipe,
    ];
    const NAMES: &'static [&'static str] =
        &["lens-array", "pinhole-array", "apertures", "light-pipe"];
}

from_str_by_choice!(Pairing);
from_str_by_choice!(DmuKind);

/// The micro-lens lattice of a two-dimensional array (`mla.lattice`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum LatticeKind {
    /// Lenses on a rectangular grid (`mla.pitch` along x, `mla.pitch_y`
    /// along y). Unrotated, it is the product of an x and a y section.
    #[default]
    Rectangular,
    /// Lenses in rows `mla.pitch` apart along the row, rows `mla.row_pitch`
    /// apart (default `pitch·√3/2`: a regular hexagonal array), every other
    /// row shifted by half a pitch along the row.
    Hexagonal,
}

impl Choice for LatticeKind {
    const KEY: &'static str = "mla.lattice";
    const ALL: &'static [LatticeKind] = &[LatticeKind::Rectangular, LatticeKind::Hexagonal];
    const NAMES: &'static [&'static str] = &["rectangular", "hexagonal"];
}

/// The sensor axis the rows of a hexagonal lattice run along (`mla.rows`),
/// before the array's rotation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum RowAxis {
    /// Rows along x (lens `i` of row `j` at `x ∝ i + (j mod 2)/2`).
    #[default]
    X,
    /// Rows along y (the lattice transposed).
    Y,
}

impl Choice for RowAxis {
    const KEY: &'static str = "mla.rows";
    const ALL: &'static [RowAxis] = &[RowAxis::X, RowAxis::Y];
    const NAMES: &'static [&'static str] = &["x", "y"];
}

/// The aperture of each micro-lens (`mla.aperture`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum ApertureShape {
    /// The lattice cell (rectangle or hexagon): a fill factor of one.
    #[default]
    Cell,
    /// A circle of diameter `mla.aperture_diameter` (at most the cell's
    /// inscribed circle).
    Circle,
}

impl Choice for ApertureShape {
    const KEY: &'static str = "mla.aperture";
    const ALL: &'static [ApertureShape] = &[ApertureShape::Cell, ApertureShape::Circle];
    const NAMES: &'static [&'static str] = &["cell", "circle"];
}

/// Which vertex of a lens prescription `main_lens.position` places
/// (`main_lens.vertex`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum LensVertex {
    /// The first surface's vertex (object side).
    First,
    /// The last surface's vertex (image side, nearest the micro-lens
    /// array).
    #[default]
    Last,
}

impl Choice for LensVertex {
    const KEY: &'static str = "main_lens.vertex";
    const ALL: &'static [LensVertex] = &[LensVertex::First, LensVertex::Last];
    const NAMES: &'static [&'static str] = &["first", "last"];
}

from_str_by_choice!(LatticeKind);
from_str_by_choice!(RowAxis);
from_str_by_choice!(ApertureShape);
from_str_by_choice!(LensVertex);

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip<C: Choice + PartialEq + core::fmt::Debug>() {
        assert!(!C::ALL.is_empty());
        for &c in C::ALL {
            assert_eq!(C::parse(c.as_str()), Ok(c));
        }
        let e = C::parse("nonsense").unwrap_err();
        assert_eq!(e.key, C::KEY);
        assert_eq!(e.allowed, C::names().collect::<alloc::vec::Vec<_>>());
        assert_eq!(C::ALL.len(), C::NAMES.len());
    }

    #[test]
    fn names_round_trip() {
        round_trip::<Pairing>();
        round_trip::<AfocalCentre>();
        round_trip::<Grouping>();
        round_trip::<DmuKind>();
        round_trip::<LatticeKind>();
        round_trip::<RowAxis>();
        round_trip::<ApertureShape>();
        round_trip::<LensVertex>();
        assert_eq!("micro-image-centre".parse(), Ok(Pairing::MicroImageCentre));
        assert_eq!(Pairing::All.to_string(), "all");
    }
}
