//! Exact homogeneous geometry of the meridional plane: points `(x̂, ẑ, ŵ)`
//! and 3×3 matrices over the rationals (paper eq. 5–8).

use num_traits::{One, Zero};

use super::rational::Q;

/// A homogeneous point; `w == 0` is a point at infinity (a direction).
#[derive(Clone, Debug, PartialEq)]
pub struct HP {
    /// `x̂`.
    pub x: Q,
    /// `ẑ`.
    pub z: Q,
    /// `ŵ`.
    pub w: Q,
}

impl HP {
    /// The finite point `(x, z)`.
    pub fn at(x: Q, z: Q) -> HP {
        HP { x, z, w: Q::one() }
    }

    /// Whether the point is at infinity (exactly).
    pub fn at_infinity(&self) -> bool {
        self.w.is_zero()
    }

    /// The transversal value on the point's plane: `x̂/ŵ`, or the slope
    /// `x̂/ẑ` of the direction when at infinity.
    pub fn on_plane(&self) -> Q {
        if self.at_infinity() {
            assert!(!self.z.is_zero(), "direction perpendicular to the axis");
            &self.x / &self.z
        } else {
            &self.x / &self.w
        }
    }

    /// `z` of the point's plane, `None` at infinity.
    pub fn plane_z(&self) -> Option<Q> {
        (!self.at_infinity()).then(|| &self.z / &self.w)
    }
}

/// Slope `dx/dz` of the line through two homogeneous points (either may be
/// at infinity); `None` for a line perpendicular to the axis.
pub fn line_slope(c: &HP, s: &HP) -> Option<Q> {
    let dx = &c.w * &s.x - &s.w * &c.x;
    let dz = &c.w * &s.z - &s.w * &c.z;
    (!dz.is_zero()).then(|| dx / dz)
}

/// A 3×3 matrix acting on column vectors `(x̂, ẑ, ŵ)`; `m[row][col]`.
#[derive(Clone, Debug, PartialEq)]
pub struct M3(pub [[Q; 3]; 3]);

impl M3 {
    /// A matrix from integer-free rational rows.
    pub fn rows(r: [[Q; 3]; 3]) -> M3 {
        M3(r)
    }

    /// The identity.
    pub fn identity() -> M3 {
        let (o, z) = (Q::one(), Q::zero());
        M3::rows([
            [o.clone(), z.clone(), z.clone()],
            [z.clone(), o.clone(), z.clone()],
            [z.clone(), z, o],
        ])
    }

    /// Translation `T(dx, dz)`: rows `[[1,0,dx],[0,1,dz],[0,0,1]]`.
    pub fn translation(dx: Q, dz: Q) -> M3 {
        let (o, z) = (Q::one(), Q::zero());
        M3::rows([
            [o.clone(), z.clone(), dx],
            [z.clone(), o.clone(), dz],
            [z.clone(), z, o],
        ])
    }

    /// Thin lens of focal length `f` at the origin: rows
    /// `[[f,0,0],[0,f,0],[0,1,f]]`.
    pub fn thin_lens(f: &Q) -> M3 {
        let z = Q::zero();
        M3::rows([
            [f.clone(), z.clone(), z.clone()],
            [z.clone(), f.clone(), z.clone()],
            [z, Q::one(), f.clone()],
        ])
    }

    /// A lens of focal length `f` with axis at `x_c`, input principal plane
    /// at `z_c` and output principal plane at `z_c + sep`:
    /// `T(x_c, z_c + sep) · L(f) · T(-x_c, -z_c)`.
    pub fn lens(f: &Q, x_c: &Q, z_c: &Q, sep: &Q) -> M3 {
        M3::translation(x_c.clone(), z_c + sep)
            .mul(&M3::thin_lens(f))
            .mul(&M3::translation(-x_c, -z_c))
    }

    /// `self · other` (apply `other` first).
    pub fn mul(&self, other: &M3) -> M3 {
        let a = &self.0;
        let b = &other.0;
        let e = |i: usize, j: usize| -> Q { (0..3).map(|k| &a[i][k] * &b[k][j]).sum() };
        M3::rows([
            [e(0, 0), e(0, 1), e(0, 2)],
            [e(1, 0), e(1, 1), e(1, 2)],
            [e(2, 0), e(2, 1), e(2, 2)],
        ])
    }

    /// `self · p`.
    pub fn apply(&self, p: &HP) -> HP {
        let m = &self.0;
        let r = |i: usize| -> Q { &m[i][0] * &p.x + &m[i][1] * &p.z + &m[i][2] * &p.w };
        HP {
            x: r(0),
            z: r(1),
            w: r(2),
        }
    }

    /// The determinant.
    pub fn det(&self) -> Q {
        let m = &self.0;
        &m[0][0] * (&m[1][1] * &m[2][2] - &m[1][2] * &m[2][1])
            - &m[0][1] * (&m[1][0] * &m[2][2] - &m[1][2] * &m[2][0])
            + &m[0][2] * (&m[1][0] * &m[2][1] - &m[1][1] * &m[2][0])
    }
}
