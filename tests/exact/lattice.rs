//! The exact reference of the two-dimensional model (docs/model.md,
//! "Two-dimensional cameras"): nearest-lens pairing and each lens's camera,
//! in rationals from the binary inputs.
//!
//! The lattice's row pitch is taken as the model defines it: the `f64` the
//! description gives, or `pitch·√3/2` rounded once (a binary value like the
//! inputs). A rotated lattice is the exact rotation by the binary cosine
//! and sine the model rounds once ([`Lattice::rotation_cos_sin`]).

use eca_core::lattice::{Lattice, LensId};
use eca_core::options::{LatticeKind, RowAxis};
use num_traits::{One, Zero};

use super::geometry::{HP, M3, line_slope};
use super::rational::{Q, q, qi, qr};

/// The exact lattice of a validated lattice camera.
pub struct ExactLattice {
    kind: LatticeKind,
    /// `(cos, sin)` of a rotated lattice.
    rotation: Option<(Q, Q)>,
    rows: RowAxis,
    pitch: Q,
    row_pitch: Q,
    offset: (Q, Q),
    n: (i64, i64),
    ds: (Q, Q),
    ns: (i64, i64),
}

impl ExactLattice {
    /// From the core's validated lattice (its binary values).
    pub fn of(l: &Lattice) -> ExactLattice {
        let s = l.sensor();
        let (c, sn) = l.rotation_cos_sin();
        ExactLattice {
            kind: l.kind(),
            rotation: (l.rotation() != 0.0).then(|| (q(c), q(sn))),
            rows: l.rows(),
            pitch: q(l.pitch()),
            row_pitch: q(l.row_pitch()),
            offset: (q(l.offset().0), q(l.offset().1)),
            n: (i64::from(l.lenses().0), i64::from(l.lenses().1)),
            ds: (q(s.pitch.0), q(s.pitch.1)),
            ns: (i64::from(s.pixels.0), i64::from(s.pixels.1)),
        }
    }

    /// Lens `(i, j)`'s centre on the sensor axes.
    pub fn lens_centre(&self, i: i64, j: i64) -> (Q, Q) {
        let shift = match self.kind {
            LatticeKind::Rectangular => Q::zero(),
            LatticeKind::Hexagonal => qr(j.rem_euclid(2), 2),
        };
        let u = &self.pitch * (qi(i) + shift - qr(self.n.0 - 1, 2));
        let w = &self.row_pitch * (qi(j) - qr(self.n.1 - 1, 2));
        let (x, y) = match self.rows {
            RowAxis::X => (u, w),
            RowAxis::Y => (w, u),
        };
        let (x, y) = match &self.rotation {
            None => (x, y),
            Some((c, s)) => (c * &x - s * &y, s * &x + c * &y),
        };
        (&self.offset.0 + x, &self.offset.1 + y)
    }

    /// Lens `(i, j)`'s centre before the rotation and the offset, with
    /// absolute values (`|c·x₀| + |s·y₀| + |offset|` per axis): the scale of
    /// the rounding of the model's rotated centres.
    pub fn centre_scale(&self, i: i64, j: i64) -> (Q, Q) {
        let shift = match self.kind {
            LatticeKind::Rectangular => Q::zero(),
            LatticeKind::Hexagonal => qr(j.rem_euclid(2), 2),
        };
        let u = super::rational::abs(&(&self.pitch * (qi(i) + shift - qr(self.n.0 - 1, 2))));
        let w = super::rational::abs(&(&self.row_pitch * (qi(j) - qr(self.n.1 - 1, 2))));
        let (x, y) = match self.rows {
            RowAxis::X => (u, w),
            RowAxis::Y => (w, u),
        };
        let (ca, sa) = match &self.rotation {
            None => (Q::one(), Q::zero()),
            Some((c, s)) => (super::rational::abs(c), super::rational::abs(s)),
        };
        (
            super::rational::abs(&self.offset.0) + &ca * &x + &sa * &y,
            super::rational::abs(&self.offset.1) + &sa * &x + &ca * &y,
        )
    }

    /// Squared distance from pixel `(a, b)`'s centre to lens `(i, j)`'s.
    pub fn distance2(&self, a: i64, b: i64, i: i64, j: i64) -> Q {
        let (px, py) = self.pixel_centre(a, b);
        let (cx, cy) = self.lens_centre(i, j);
        (&px - &cx) * (&px - &cx) + (&py - &cy) * (&py - &cy)
    }

    /// Pixel `(a, b)`'s centre.
    pub fn pixel_centre(&self, a: i64, b: i64) -> (Q, Q) {
        (
            &self.ds.0 * qr(2 * a - self.ns.0 + 1, 2),
            &self.ds.1 * qr(2 * b - self.ns.1 + 1, 2),
        )
    }

    /// The lens whose cell holds pixel `(a, b)`'s centre (nearest centre;
    /// ties to the later row, then the later lens), if in the array.
    pub fn lens_of_pixel(&self, a: i64, b: i64) -> Option<LensId> {
        let LensId { i, j } = self.nearest_lens(a, b);
        ((0..self.n.0).contains(&i) && (0..self.n.1).contains(&j)).then_some(LensId { i, j })
    }

    /// The lens of the unbounded lattice whose cell holds pixel `(a, b)`'s
    /// centre (nearest centre; ties to the later row, then the later lens).
    pub fn nearest_lens(&self, a: i64, b: i64) -> LensId {
        let (px, py) = self.pixel_centre(a, b);
        // Undo the offset and the rotation (exactly: the inverse of the
        // rounded rotation), then a rough lattice position and an
        // exhaustive search around it.
        let (px, py) = match &self.rotation {
            None => (px, py),
            Some((c, s)) => {
                let (dx, dy) = (&px - &self.offset.0, &py - &self.offset.1);
                let n = c * c + s * s;
                (
                    (c * &dx + s * &dy) / &n + &self.offset.0,
                    (c * &dy - s * &dx) / &n + &self.offset.1,
                )
            }
        };
        let (pu, pw) = match self.rows {
            RowAxis::X => (px.clone(), py.clone()),
            RowAxis::Y => (py.clone(), px.clone()),
        };
        let (ou, ow) = match self.rows {
            RowAxis::X => (self.offset.0.clone(), self.offset.1.clone()),
            RowAxis::Y => (self.offset.1.clone(), self.offset.0.clone()),
        };
        let j0 = super::rational::floor_i64(&((pw - ow) / &self.row_pitch + qr(self.n.1 - 1, 2)));
        let i0 = super::rational::floor_i64(&((pu - ou) / &self.pitch + qr(self.n.0 - 1, 2)));
        let mut best: Option<(Q, (i64, i64))> = None;
        // The floors are within one row and one lens of the nearest centre.
        for j in j0 - 1..=j0 + 2 {
            for i in i0 - 1..=i0 + 2 {
                let d = self.distance2(a, b, i, j);
                let better = match &best {
                    None => true,
                    Some((bd, bk)) => d < *bd || (d == *bd && (j, i) > *bk),
                };
                if better {
                    best = Some((d, (j, i)));
                }
            }
        }
        let (_, (j, i)) = best.expect("sixteen candidates");
        LensId { i, j }
    }
}

/// One exact section view of a lattice camera.
pub struct ExactView {
    /// Centre (homogeneous).
    pub centre: HP,
    /// The virtual sensor's outer edges (on-plane values).
    pub sensor: (Q, Q),
    /// The virtual sensor's plane z (`None` at infinity).
    pub sensor_z: Option<Q>,
    /// Slope from the centre to the middle of the sensor extent.
    pub view_slope: Option<Q>,
    /// Slopes to the two edges.
    pub edge_slopes: (Q, Q),
}

/// The exact section view of a lens at `x_t` whose pixels span the sensor
/// coordinates `[lo, hi]` (outer edges), through the main lens `(f, H, L)`,
/// lens focal length `fp` and sensor distance `b`.
pub fn lens_view(main: &(Q, Q, Q), fp: &Q, b: &Q, x_t: &Q, lo: &Q, hi: &Q) -> ExactView {
    let (f, h, l) = main;
    let m = M3::lens(f, &Q::zero(), h, l);
    let full = m.mul(&M3::lens(fp, x_t, &Q::zero(), &Q::zero()));
    let centre = m.apply(&HP::at(x_t.clone(), Q::zero()));
    let s_lo = full.apply(&HP::at(lo.clone(), -b.clone()));
    let s_hi = full.apply(&HP::at(hi.clone(), -b.clone()));
    let mid = (s_lo.on_plane() + s_hi.on_plane()) / qi(2);
    let mid_pt = match s_lo.plane_z() {
        Some(z) => HP::at(mid, z),
        None => HP {
            x: mid,
            z: Q::one(),
            w: Q::zero(),
        },
    };
    ExactView {
        view_slope: line_slope(&centre, &mid_pt),
        edge_slopes: (
            line_slope(&centre, &s_lo).expect("edge slope"),
            line_slope(&centre, &s_hi).expect("edge slope"),
        ),
        sensor: (s_lo.on_plane(), s_hi.on_plane()),
        sensor_z: s_lo.plane_z(),
        centre,
    }
}
