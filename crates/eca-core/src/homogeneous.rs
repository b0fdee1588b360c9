//! Homogeneous 2D geometry of the meridional plane `(x, z)`.
//!
//! A point is `(x̂, ẑ, ŵ)`; its Cartesian position is `(x̂/ŵ, ẑ/ŵ)` when
//! `ŵ ≠ 0`. When `ŵ = 0` the point is **at infinity**: it is the direction
//! `(x̂, ẑ)` and stays one. Nothing here divides by a zero `ŵ`, and nothing
//! turns a point at infinity into `NaN` or `f64::INFINITY`: conversions to
//! Cartesian return `Option`.
//!
//! The paper's imaging matrices (eq. 5–8) act on these points; see
//! [`crate::optics`].

use glam::DVec3;

/// A point of the homogeneous meridional plane (paper eq. 5).
///
/// `(x̂, ẑ, ŵ)` and `(λx̂, λẑ, λŵ)` are the same point for every `λ ≠ 0`.
/// A point with `ŵ = 0` is a point at infinity, i.e. a direction: the two
/// opposite directions `(x̂, ẑ)` and `(-x̂, -ẑ)` are the same point.
///
/// ```
/// use eca_core::homogeneous::HPoint;
/// let p = HPoint::new(2.0, 6.0, 2.0);
/// assert_eq!(p.to_cartesian(), Some((1.0, 3.0)));
/// let d = HPoint::direction(1.0, 4.0);
/// assert_eq!(d.to_cartesian(), None);
/// assert_eq!(d.slope(), Some(0.25));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HPoint {
    /// Homogeneous transversal coordinate `x̂`.
    pub x: f64,
    /// Homogeneous axial coordinate `ẑ`.
    pub z: f64,
    /// Homogeneous weight `ŵ`; zero for a point at infinity.
    pub w: f64,
}

impl HPoint {
    /// A point from its homogeneous coordinates.
    #[inline]
    pub const fn new(x: f64, z: f64, w: f64) -> Self {
        HPoint { x, z, w }
    }

    /// The finite point `(x, z)` (weight 1).
    #[inline]
    pub const fn from_cartesian(x: f64, z: f64) -> Self {
        HPoint { x, z, w: 1.0 }
    }

    /// The point at infinity in direction `(dx, dz)`.
    #[inline]
    pub const fn direction(dx: f64, dz: f64) -> Self {
        HPoint {
            x: dx,
            z: dz,
            w: 0.0,
        }
    }

    /// Whether the point is at infinity (`ŵ == 0` exactly).
    #[inline]
    pub fn is_at_infinity(&self) -> bool {
        self.w == 0.0
    }

    /// The Cartesian position `(x, z)`, or `None` at infinity.
    #[inline]
    pub fn to_cartesian(&self) -> Option<(f64, f64)> {
        if self.w == 0.0 {
            None
        } else {
            Some((self.x / self.w, self.z / self.w))
        }
    }

    /// Slope `dx/dz` of the direction of a point at infinity, or of the line
    /// from the origin to a finite point. `None` when `ẑ == 0` (a direction
    /// perpendicular to the axis, or a point on the plane `z = 0`).
    #[inline]
    pub fn slope(&self) -> Option<f64> {
        if self.z == 0.0 {
            None
        } else {
            Some(self.x / self.z)
        }
    }

    /// The coordinates as a glam vector `(x̂, ẑ, ŵ)`.
    #[inline]
    pub fn to_dvec3(self) -> DVec3 {
        DVec3::new(self.x, self.z, self.w)
    }

    /// A point from a glam vector `(x̂, ẑ, ŵ)`.
    #[inline]
    pub fn from_dvec3(v: DVec3) -> Self {
        HPoint::new(v.x, v.y, v.z)
    }

    /// The same point with coordinates multiplied by `s ≠ 0`.
    #[inline]
    pub fn scaled(self, s: f64) -> Self {
        HPoint::new(self.x * s, self.z * s, self.w * s)
    }

    /// Whether two homogeneous points are the same projective point, up to a
    /// relative tolerance `rel` on the 2×2 minors (`rel = 0` asks for exact
    /// proportionality).
    pub fn same_point(&self, other: &HPoint, rel: f64) -> bool {
        let a = self.to_dvec3();
        let b = other.to_dvec3();
        a.cross(b).length() <= rel * a.length() * b.length()
    }
}

/// An axial coordinate that may be infinite: the `z` of a plane or of a
/// depth-of-field limit. `f64::INFINITY` never stands in for it; the CSV
/// writer prints `inf` from the typed value.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ExtReal {
    /// Minus infinity.
    NegInfinity,
    /// A finite value.
    Finite(f64),
    /// Plus infinity.
    PosInfinity,
}

impl ExtReal {
    /// The finite value, if any.
    #[inline]
    pub fn finite(self) -> Option<f64> {
        match self {
            ExtReal::Finite(v) => Some(v),
            _ => None,
        }
    }

    /// Whether the value is infinite (either sign).
    #[inline]
    pub fn is_infinite(self) -> bool {
        !matches!(self, ExtReal::Finite(_))
    }

    /// The value as an IEEE `f64` (`±inf` for the infinities), for output
    /// layers such as CSV writers and plots.
    #[inline]
    pub fn to_f64(self) -> f64 {
        match self {
            ExtReal::NegInfinity => f64::NEG_INFINITY,
            ExtReal::Finite(v) => v,
            ExtReal::PosInfinity => f64::INFINITY,
        }
    }

    /// Plus or minus infinity, by the sign of `s` (`s > 0` gives `+∞`).
    #[inline]
    pub fn infinity_toward(s: f64) -> ExtReal {
        if s > 0.0 {
            ExtReal::PosInfinity
        } else {
            ExtReal::NegInfinity
        }
    }
}

/// Where a plane perpendicular to the axis lies: at a finite `z`, or at
/// infinity.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PlaneZ {
    /// The plane `z = value` (mm).
    Finite(f64),
    /// The plane at infinity. Positions on it are slopes `dx/dz`.
    Infinity,
}

impl PlaneZ {
    /// The plane of homogeneous axial coordinates `(ẑ, ŵ)`: finite when
    /// `ŵ ≠ 0`.
    #[inline]
    pub fn from_homogeneous(z: f64, w: f64) -> PlaneZ {
        if w == 0.0 {
            PlaneZ::Infinity
        } else {
            PlaneZ::Finite(z / w)
        }
    }

    /// The finite `z`, if any.
    #[inline]
    pub fn finite(self) -> Option<f64> {
        match self {
            PlaneZ::Finite(z) => Some(z),
            PlaneZ::Infinity => None,
        }
    }

    /// Whether the plane is at infinity.
    #[inline]
    pub fn is_at_infinity(self) -> bool {
        matches!(self, PlaneZ::Infinity)
    }

    /// `z` as an IEEE `f64` (`inf` at infinity) for output layers.
    #[inline]
    pub fn to_f64(self) -> f64 {
        match self {
            PlaneZ::Finite(z) => z,
            PlaneZ::Infinity => f64::INFINITY,
        }
    }
}

/// The nature of an image plane (paper Table II).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Nature {
    /// The image lies on the object-space side of the last optics' exit
    /// principal plane: rays really converge there.
    Real,
    /// The image lies before the exit principal plane: rays only appear to
    /// come from it.
    Virtual,
    /// The image is at infinity (its homogeneous weight is exactly zero).
    AtInfinity,
}

impl Nature {
    /// Short lower-case name (`real`, `virtual`, `infinity`).
    pub fn as_str(self) -> &'static str {
        match self {
            Nature::Real => "real",
            Nature::Virtual => "virtual",
            Nature::AtInfinity => "infinity",
        }
    }
}

/// A point on a plane perpendicular to the axis: a Cartesian position when
/// the plane is finite, a direction (slope) when it is at infinity.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Position {
    /// The finite point `(x, z)` (mm).
    Finite {
        /// Transversal coordinate (mm).
        x: f64,
        /// Axial coordinate (mm).
        z: f64,
    },
    /// A point at infinity in the direction of slope `dx/dz`.
    AtInfinity {
        /// Slope `dx/dz` of the direction.
        slope: f64,
    },
}

impl Position {
    /// The transversal value on its plane: `x` when finite, the slope when at
    /// infinity (the convention of the CSV columns).
    #[inline]
    pub fn on_plane(self) -> f64 {
        match self {
            Position::Finite { x, .. } => x,
            Position::AtInfinity { slope } => slope,
        }
    }

    /// The plane the point lies on.
    #[inline]
    pub fn plane(self) -> PlaneZ {
        match self {
            Position::Finite { z, .. } => PlaneZ::Finite(z),
            Position::AtInfinity { .. } => PlaneZ::Infinity,
        }
    }

    /// The Cartesian position, if finite.
    #[inline]
    pub fn cartesian(self) -> Option<(f64, f64)> {
        match self {
            Position::Finite { x, z } => Some((x, z)),
            Position::AtInfinity { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinity_is_a_value() {
        let d = HPoint::direction(3.0, -6.0);
        assert!(d.is_at_infinity());
        assert_eq!(d.to_cartesian(), None);
        assert_eq!(d.slope(), Some(-0.5));
        assert_eq!(PlaneZ::from_homogeneous(5.0, 0.0), PlaneZ::Infinity);
        assert_eq!(PlaneZ::from_homogeneous(5.0, 2.0), PlaneZ::Finite(2.5));
    }

    #[test]
    fn scaling_changes_nothing() {
        let p = HPoint::new(1.0, 2.0, 4.0);
        assert!(p.same_point(&p.scaled(-3.0), 1e-15));
        assert!(!p.same_point(&HPoint::new(1.0, 2.0, 5.0), 1e-15));
    }
}
