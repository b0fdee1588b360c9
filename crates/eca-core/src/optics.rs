//! First-order imaging with homogeneous matrices (paper Sec. III-A, eq. 5–8).
//!
//! A [`Transform`] is a 3×3 matrix acting on homogeneous meridional points
//! `(x̂, ẑ, ŵ)` ([`HPoint`]). Imaging runs in the direction of the light in
//! our convention: from the sensor side (small `z`) toward object space
//! (large `z`).
//!
//! * thin lens of focal length `f` at the origin (eq. 6, restricted to 2D):
//!   `L = [[f,0,0],[0,f,0],[0,1,f]]`, i.e. `z' = f z / (z + f)` and
//!   `x' = f x / (z + f)` (eq. 3–4);
//! * lens centred at `(x_c, z_c)`: `T(x_c, z_c) · L · T(-x_c, -z_c)` (eq. 7);
//! * thick lens with input principal plane at `z_c` and output principal
//!   plane at `z_c + B`: `T(x_c, z_c + B) · L · T(-x_c, -z_c)` (eq. 8).
//!
//! ```
//! use eca_core::homogeneous::HPoint;
//! use eca_core::optics::Lens;
//! // A 50 mm lens at z = 0 images a point 100 mm before it 100 mm after it.
//! let lens = Lens::thin(50.0, 0.0);
//! let img = lens.matrix().apply(HPoint::from_cartesian(1.0, -100.0));
//! let (x, z) = img.to_cartesian().unwrap();
//! assert!((z - 100.0).abs() < 1e-12 && (x + 1.0).abs() < 1e-12);
//! ```

use glam::{DMat3, DVec3};

use crate::homogeneous::{HPoint, Nature, PlaneZ};

/// A projective map of the meridional plane, as a 3×3 homogeneous matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform(pub DMat3);

impl Transform {
    /// The identity (optics that are absent, Fig. 4).
    pub const IDENTITY: Transform = Transform(DMat3::IDENTITY);

    /// A matrix from its rows `(x̂, ẑ, ŵ)`.
    #[inline]
    pub fn from_rows(r: [[f64; 3]; 3]) -> Transform {
        Transform(DMat3::from_cols(
            DVec3::new(r[0][0], r[1][0], r[2][0]),
            DVec3::new(r[0][1], r[1][1], r[2][1]),
            DVec3::new(r[0][2], r[1][2], r[2][2]),
        ))
    }

    /// The rows of the matrix.
    #[inline]
    pub fn rows(&self) -> [[f64; 3]; 3] {
        let m = self.0.transpose();
        [
            m.x_axis.to_array(),
            m.y_axis.to_array(),
            m.z_axis.to_array(),
        ]
    }

    /// Translation by `(dx, dz)`.
    #[inline]
    pub fn translation(dx: f64, dz: f64) -> Transform {
        Transform::from_rows([[1.0, 0.0, dx], [0.0, 1.0, dz], [0.0, 0.0, 1.0]])
    }

    /// Thin lens of focal length `f` at the origin (paper eq. 6).
    #[inline]
    pub fn thin_lens_at_origin(f: f64) -> Transform {
        Transform::from_rows([[f, 0.0, 0.0], [0.0, f, 0.0], [0.0, 1.0, f]])
    }

    /// `self · other`: apply `other` first, then `self`.
    #[inline]
    pub fn then_after(self, other: Transform) -> Transform {
        Transform(self.0 * other.0)
    }

    /// `next · self`: apply `self` first, then `next`.
    #[inline]
    pub fn then(self, next: Transform) -> Transform {
        Transform(next.0 * self.0)
    }

    /// The inverse map, or `None` if the matrix is singular.
    pub fn try_inverse(&self) -> Option<Transform> {
        let d = self.0.determinant();
        if d == 0.0 || !d.is_finite() {
            None
        } else {
            Some(Transform(self.0.inverse()))
        }
    }

    /// Applies the map to a homogeneous point. Never divides.
    #[inline]
    pub fn apply(&self, p: HPoint) -> HPoint {
        HPoint::from_dvec3(self.0 * p.to_dvec3())
    }

    /// The image of the axial plane `z` (homogeneous `(ẑ, ŵ)` of its axis
    /// point) — valid for maps whose `ŵ'` does not depend on `x`, which is
    /// every composition of lenses and translations with axes parallel to z.
    #[inline]
    pub fn image_of_axis_point(&self, z: PlaneZ) -> HPoint {
        match z {
            PlaneZ::Finite(z) => self.apply(HPoint::from_cartesian(0.0, z)),
            PlaneZ::Infinity => self.apply(HPoint::direction(0.0, 1.0)),
        }
    }
}

/// A thin or thick lens with its axis parallel to z (paper eq. 7–8).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Lens {
    /// Focal length `f` (mm); nonzero.
    pub focal_length: f64,
    /// Transversal position of the lens axis (mm).
    pub axis_x: f64,
    /// `z` of the input (sensor-side) principal plane (mm).
    pub principal_plane_z: f64,
    /// Signed distance `B` from the input to the output principal plane
    /// (mm); zero for a thin lens.
    pub principal_plane_separation: f64,
}

impl Lens {
    /// A thin lens of focal length `f` on the axis at `z`.
    #[inline]
    pub fn thin(f: f64, z: f64) -> Lens {
        Lens {
            focal_length: f,
            axis_x: 0.0,
            principal_plane_z: z,
            principal_plane_separation: 0.0,
        }
    }

    /// A thick lens on the axis: input principal plane at `z`, output
    /// principal plane at `z + separation`.
    #[inline]
    pub fn thick(f: f64, z: f64, separation: f64) -> Lens {
        Lens {
            focal_length: f,
            axis_x: 0.0,
            principal_plane_z: z,
            principal_plane_separation: separation,
        }
    }

    /// `z` of the output (object-side) principal plane.
    #[inline]
    pub fn exit_plane_z(&self) -> f64 {
        self.principal_plane_z + self.principal_plane_separation
    }

    /// `z` of the focal plane on the output side ("front focal plane" of a
    /// main lens in the paper's wording).
    #[inline]
    pub fn output_focal_plane_z(&self) -> f64 {
        self.exit_plane_z() + self.focal_length
    }

    /// The imaging matrix `T(x_c, z_c + B) · L(f) · T(-x_c, -z_c)` (eq. 7–8).
    pub fn matrix(&self) -> Transform {
        Transform::translation(self.axis_x, self.exit_plane_z())
            .then_after(Transform::thin_lens_at_origin(self.focal_length))
            .then_after(Transform::translation(
                -self.axis_x,
                -self.principal_plane_z,
            ))
    }

    /// The conjugate of the plane `z` through this lens: where its image
    /// lies, its nature and its transversal magnification.
    pub fn conjugate(&self, z: PlaneZ) -> Conjugate {
        let m = self.matrix();
        let img = m.image_of_axis_point(z);
        let plane = PlaneZ::from_homogeneous(img.z, img.w);
        let nature = nature_after(plane, self.exit_plane_z());
        // x̂' = f (x - x_c) + x_c ŵ' ⇒ d(x'/ŵ')/dx = f / ŵ' on a finite pair.
        let magnification = match (z, plane) {
            (PlaneZ::Finite(_), PlaneZ::Finite(_)) => Some(self.focal_length / img.w),
            _ => None,
        };
        Conjugate {
            plane,
            nature,
            magnification,
        }
    }
}

/// The nature of an image plane relative to the exit principal plane
/// `exit_z` of the last optics: real on the object-space side (`z ≥ exit_z`),
/// virtual before it, or at infinity.
#[inline]
pub fn nature_after(plane: PlaneZ, exit_z: f64) -> Nature {
    match plane {
        PlaneZ::Infinity => Nature::AtInfinity,
        PlaneZ::Finite(z) if z >= exit_z => Nature::Real,
        PlaneZ::Finite(_) => Nature::Virtual,
    }
}

/// The image of a plane: where, of what nature, with what magnification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conjugate {
    /// The image plane.
    pub plane: PlaneZ,
    /// Real, virtual or at infinity.
    pub nature: Nature,
    /// Transversal magnification `x'/x`; `None` when either plane is at
    /// infinity (there the map between positions and slopes is angular).
    pub magnification: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_lens_equation() {
        // 1/z' - 1/z = 1/f with z = -120, f = 40 ⇒ z' = 60.
        let c = Lens::thin(40.0, 0.0).conjugate(PlaneZ::Finite(-120.0));
        assert_eq!(c.plane, PlaneZ::Finite(60.0));
        assert_eq!(c.nature, Nature::Real);
        assert_eq!(c.magnification, Some(-0.5));
    }

    #[test]
    fn focal_plane_goes_to_infinity() {
        let c = Lens::thick(25.0, 10.0, -3.0).conjugate(PlaneZ::Finite(-15.0));
        assert_eq!(c.plane, PlaneZ::Infinity);
        assert_eq!(c.nature, Nature::AtInfinity);
        let c = Lens::thick(25.0, 10.0, -3.0).conjugate(PlaneZ::Infinity);
        assert_eq!(c.plane, PlaneZ::Finite(32.0));
    }

    #[test]
    fn virtual_image_inside_focal_length() {
        let c = Lens::thin(50.0, 0.0).conjugate(PlaneZ::Finite(-25.0));
        assert_eq!(c.plane, PlaneZ::Finite(-50.0));
        assert_eq!(c.nature, Nature::Virtual);
        assert_eq!(c.magnification, Some(2.0));
    }

    #[test]
    fn inverse_undoes() {
        let m = Lens::thick(80.0, 100.0, 5.0).matrix();
        let inv = m.try_inverse().unwrap();
        let p = HPoint::from_cartesian(0.3, -0.42);
        let back = inv.apply(m.apply(p));
        assert!(back.same_point(&p, 1e-14));
    }
}
