//! Exact field properties (docs/model.md: field of view, real and
//! theoretical baseline, accuracy, depth of field) of an exact ECA
//! ([`super::reference`]), in rationals.
//!
//! Definitions, as implemented here:
//!
//! * **Projection.** A point `X = (x̂, ẑ, ŵ)` (homogeneous, `ŵ = 0` for a
//!   direction) seen through a centre `(c, z_c)` meets the virtual-sensor
//!   plane `z = z_s` at `p = ((z_s ŵ - ẑ) c + (z_c - z_s) x̂) / (z_c ŵ - ẑ)`
//!   (the line `μ C + ν X` cut by the plane), i.e. `p = A + B c`; undefined
//!   when `X` lies on the centre plane.
//! * **Field of view.** Camera `i` sees `X` iff `p` lies in its closed
//!   sensor extent `[min, max]` widened on both sides by the core's band
//!   `FOV_EDGE_TOL · max(|min|, |max|, max - min)` (the core's closed test
//!   has that tolerance; the reference adopts it so that points rounded
//!   from exact edges are seen). A point on the centre plane is seen only
//!   by a camera whose centre it is, within `FOV_EDGE_TOL · max(|c|,
//!   max - min)` (the centre analogue of the band). A camera whose distance
//!   from the band edge is within a factor two of the band
//!   (`[band/2, 2 band]`) is reported as ambiguous: no f64 answer there can
//!   be held to the exact one.
//! * **Family.** Derived here from the exact matrices: focused (and afocal
//!   P_W-centred), camera `τ` is micro-lens `x_t = t_p + d_p (τ - c_p)`
//!   with the full cell `x_t ± d_p/2` of pixel-plane points as its sensor;
//!   afocal Q_W-centred, camera `τ` is the pixel-plane point of index
//!   `m c_p + τ` behind the middle lens (`x = t_p`) (its image depends only
//!   on the offset from the lens, checked), with the whole MLA as sensor.
//!   Affinity in `τ` of centre and edges is checked exactly.
//! * **Baselines.** Real: the distance between the extreme exact centres of
//!   the cameras that see the point (0 for one, undefined for none).
//!   Theoretical: with `κ = B dc - de`, camera `τ` sees the point iff
//!   `l0 - A - B c0 ≤ τ κ ≤ h0 - A - B c0`; for `κ ≠ 0` an interval
//!   `[τa, τb]`, baseline `(τb - τa) |dc|`; for `κ = 0` every `τ` (baseline
//!   `+∞`) or none (undefined); 0 on the centre plane (the family camera
//!   through the point alone sees it).
//! * **Accuracy.** The intersection of two nappes, each the convex wedge
//!   `n_k · (Y - apex) ≥ 0` of the two lines apex → sensor edge, oriented by
//!   the point at the query depth that projects onto the pixel centre.
//!   Real: the extreme cameras, each with the pixel containing the
//!   projection (half-open `[lo, hi)` from the low end, clamped to the
//!   sensor); theoretical: the end cameras `τa`, `τb`, each with an ideal
//!   pixel centred on the projection. Vertices are the pairwise line
//!   intersections inside all half-planes (integer arithmetic, no rounding);
//!   the region is unbounded iff its recession cone `{d : n_k · d ≥ 0}` is
//!   not `{0}` (its extreme rays are among the lines' directions).
//!   Unbounded in x iff a recession direction has `d_x ≠ 0`; in z iff one has
//!   `d_z ≠ 0`. A region containing a point at infinity is unbounded. With
//!   `κ = 0` (end cameras at infinity) the limit: the ideal pixel's
//!   footprint at the point's depth across, 0 along the axis.
//! * **Depth of field.** The shadow of the (common) aperture cast from the
//!   point onto the sensor plane is at most one (common) pixel:
//!   `a |z - z_s| ≤ p |z - z_c|` (limits included; `a ≤ p` at infinity).

use eca_core::field::FOV_EDGE_TOL;
use num_bigint::BigInt;
use num_traits::{One, Signed, ToPrimitive, Zero};

use super::geometry::{HP, M3};
use super::rational::{Q, abs, floor_i64, q, qi, qr, to_f64};
use super::reference::{self as exact, Ext, Kind, Layout};

/// An exact object point.
#[derive(Clone, Debug, PartialEq)]
pub enum Pt {
    /// The finite point `(x, z)`.
    Finite { x: Q, z: Q },
    /// The direction of slope `dx/dz`.
    AtInfinity { slope: Q },
}

impl Pt {
    /// The exact value of an `f64` point.
    pub fn of(p: eca_core::field::ObjectPoint) -> Pt {
        match p {
            eca_core::field::ObjectPoint::Finite { x, z } => Pt::Finite { x: q(x), z: q(z) },
            eca_core::field::ObjectPoint::AtInfinity { slope } => {
                Pt::AtInfinity { slope: q(slope) }
            }
        }
    }

    fn homogeneous(&self) -> HP {
        match self {
            Pt::Finite { x, z } => HP::at(x.clone(), z.clone()),
            Pt::AtInfinity { slope } => HP {
                x: slope.clone(),
                z: Q::one(),
                w: Q::zero(),
            },
        }
    }
}

/// The continuous camera family: camera `τ` has centre `c0 + τ dc` and
/// ideal sensor `[l0 + τ de, h0 + τ de]`, ideal pixel width `pixel`.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    pub c0: Q,
    pub dc: Q,
    pub l0: Q,
    pub h0: Q,
    pub de: Q,
    pub pixel: Q,
}

impl Family {
    /// Centre of camera `τ`.
    pub fn centre(&self, tau: &Q) -> Q {
        &self.c0 + tau * &self.dc
    }
}

/// One exact camera as the field needs it.
#[derive(Clone, Debug)]
pub struct Cam {
    /// Centre value on the centre plane.
    pub c: Q,
    /// Sensor extent `[lo, hi]` (ascending).
    pub lo: Q,
    pub hi: Q,
    /// Virtual pixel width (> 0) and count.
    pub pixel: Q,
    pub n: i64,
    /// Family parameter (lens index or pixel offset).
    pub tau: i64,
    band: Q,
    centre_band: Q,
    /// Correctly rounded copies of `c`, `lo`, `hi` (for filters).
    pub cf: f64,
    pub lof: f64,
    pub hif: f64,
    bandf: f64,
}

/// Which family cameras see a point.
#[derive(Clone, Debug, PartialEq)]
pub enum Ends {
    /// `τ ∈ [ta, tb]`.
    Bounded(Q, Q),
    /// Every `τ` (`κ = 0` and inside).
    All,
    /// None (`κ = 0` and outside), or undefined (on the centre plane).
    Nothing,
}

/// The x- and z-extent of an accuracy region, with how close the
/// configuration is to the boundedness boundary.
#[derive(Clone, Debug)]
pub struct Acc {
    pub trans: Ext,
    pub long: Ext,
    /// Closeness to the boundedness boundary: the smallest `sin²` of the
    /// acute angle between a ray of one nappe and a ray of the other (1 when
    /// no pair is acute, or not applicable). The region is unbounded iff the
    /// two nappes' direction sectors overlap, which changes only where two
    /// such rays coincide.
    pub min_sin2: f64,
    /// A projection lies within 1e-9 pixel of an interior pixel edge (the
    /// choice of the real pixel is ill-posed in f64).
    pub pixel_edge: bool,
}

/// The exact field properties at one point.
#[derive(Clone, Debug)]
pub struct Props {
    /// Indices of the cameras that see the point, ascending.
    pub seen: Vec<usize>,
    /// Some camera is within the ambiguity window of its band edge.
    pub ambiguous: bool,
    pub baseline: Option<Ext>,
    pub ends: Ends,
    pub baseline_theory: Option<Ext>,
    pub accuracy: Option<Acc>,
    pub accuracy_theory: Option<Acc>,
    /// `None` within 1e-9 (relative) of a depth-of-field limit.
    pub in_dof: Option<bool>,
    /// `(A, B)` of the projection `p = A + B c` (`None` on the centre
    /// plane).
    pub projection: Option<(Q, Q)>,
}

/// The exact field model of an ECA (both planes finite).
pub struct Field {
    pub kind: Kind,
    pub zc: Q,
    pub zs: Q,
    pub cams: Vec<Cam>,
    pub family: Family,
    /// Common aperture and pixel widths (depth of field).
    pub aperture: Q,
    pub dof_pixel: Q,
}

fn half() -> Q {
    qr(1, 2)
}

fn minmax(a: Q, b: Q) -> (Q, Q) {
    if a <= b { (a, b) } else { (b, a) }
}

/// The exact family of `r` and its two planes `(z_c, z_s)`.
pub fn family(r: &exact::Eca) -> (Family, Q, Q) {
    let inp = &r.inp;
    let cp = qr(inp.np - 1, 2);
    let cs = qr(inp.ns - 1, 2);
    let zero = Q::zero();
    let through = |x_lens: &Q| r.main.mul(&M3::lens(&inp.fp, x_lens, &zero, &zero));
    // (centre, lower edge, upper edge, pixel width, z_c, z_s) of camera τ.
    let camera = |tau: &Q| -> (Q, Q, Q, Q, Q, Q) {
        match r.kind {
            Kind::Focused | Kind::AfocalPw => {
                let xt = &inp.tp + &inp.dp * (tau - &cp);
                let full = through(&xt);
                let centre = r.lens_image(xt.clone());
                let e0 = r.pixel_image(&full, &xt - &inp.dp * half());
                let e1 = r.pixel_image(&full, &xt + &inp.dp * half());
                let p0 = r.pixel_image(&full, &xt - &inp.ds * half());
                let p1 = r.pixel_image(&full, &xt + &inp.ds * half());
                let zs = e0.plane_z().expect("finite sensor plane");
                assert_eq!(e1.plane_z().as_ref(), Some(&zs));
                let (l, h) = minmax(e0.on_plane(), e1.on_plane());
                (
                    centre.on_plane(),
                    l,
                    h,
                    abs(&(p1.on_plane() - p0.on_plane())),
                    centre.plane_z().expect("finite centre plane"),
                    zs,
                )
            }
            Kind::AfocalQw => {
                let (m, _) = r.grid.expect("afocal grid");
                let xv = &inp.ds * (qi(m) * &cp + tau - &cs);
                let centre = r.pixel_image(&through(&inp.tp), xv.clone());
                // The image depends only on the offset from the lens: the
                // same offset behind lens 0 gives the same point.
                let x0 = inp.lens_x(0);
                let other = r.pixel_image(&through(&x0), &xv - &inp.tp + &x0);
                assert_eq!(centre.on_plane(), other.on_plane(), "afocal offset");
                let a = r.lens_image(inp.lens_x(0) - &inp.dp * half());
                let b = r.lens_image(inp.lens_x(inp.np - 1) + &inp.dp * half());
                let zs = a.plane_z().expect("finite sensor plane");
                let (l, h) = minmax(a.on_plane(), b.on_plane());
                let pix = abs(&(r.lens_image(inp.lens_x(1)).on_plane()
                    - r.lens_image(inp.lens_x(0)).on_plane()));
                (
                    centre.on_plane(),
                    l,
                    h,
                    pix,
                    centre.plane_z().expect("finite centre plane"),
                    zs,
                )
            }
        }
    };
    let (c0, l0, h0, pixel, zc, zs) = camera(&Q::zero());
    let (c1, l1, h1, p1, zc1, zs1) = camera(&Q::one());
    assert_eq!((&zc1, &zs1, &p1), (&zc, &zs, &pixel), "planes common");
    let f = Family {
        dc: &c1 - &c0,
        de: &l1 - &l0,
        c0,
        l0,
        h0,
        pixel,
    };
    assert_eq!(&h1 - &f.h0, f.de, "edges move together");
    // Affine in τ: check at two more parameters, one not an integer.
    for tau in [qi(2), qr(-17, 3)] {
        let (c, l, h, p, _, _) = camera(&tau);
        assert_eq!(c, f.centre(&tau), "centre affine in τ");
        assert_eq!(l, &f.l0 + &tau * &f.de, "edge affine in τ");
        assert_eq!(h, &f.h0 + &tau * &f.de, "edge affine in τ");
        assert_eq!(p, f.pixel, "pixel constant");
    }
    (f, zc, zs)
}

/// The band of a sensor extent.
fn band_of(lo: &Q, hi: &Q) -> Q {
    let w = hi - lo;
    let s = abs(lo).max(abs(hi)).max(w);
    q(FOV_EDGE_TOL) * s
}

/// An unreduced fraction `n / d` (`d > 0`): the nappe arithmetic needs no
/// gcd, which is most of the cost of [`Q`] operations.
#[derive(Clone)]
struct Frac {
    n: BigInt,
    d: BigInt,
}

impl Frac {
    fn of(v: &Q) -> Frac {
        Frac {
            n: v.numer().clone(),
            d: v.denom().clone(),
        }
    }

    fn add(&self, o: &Frac) -> Frac {
        Frac {
            n: &self.n * &o.d + &o.n * &self.d,
            d: &self.d * &o.d,
        }
    }

    fn sub(&self, o: &Frac) -> Frac {
        Frac {
            n: &self.n * &o.d - &o.n * &self.d,
            d: &self.d * &o.d,
        }
    }

    fn mul(&self, o: &Frac) -> Frac {
        Frac {
            n: &self.n * &o.n,
            d: &self.d * &o.d,
        }
    }
}

/// `n / d` in f64, roughly (a closeness measure, not a result).
fn approx_ratio(n: &BigInt, d: &BigInt) -> f64 {
    let top = |v: &BigInt| -> (f64, i64) {
        let bits = v.bits() as i64;
        let shift = (bits - 60).max(0);
        let t: BigInt = v >> (shift as usize);
        (t.to_f64().unwrap_or(0.0), shift)
    };
    let (a, ea) = top(n);
    let (b, eb) = top(d);
    if b == 0.0 {
        return f64::INFINITY;
    }
    a / b * 2f64.powi((ea - eb).clamp(-2000, 2000) as i32)
}

/// A line `a x + b z + k = 0` with integer coefficients, oriented so that
/// `a x + b z + k ≥ 0` is the kept side.
struct Line {
    a: BigInt,
    b: BigInt,
    k: BigInt,
}

impl Line {
    /// The line through `(c, z_c)` and `(e, z_s)`, keeping the side of
    /// `inside`.
    fn through(c: &Frac, zc: &Frac, e: &Frac, zs: &Frac, inside: &(Frac, Frac)) -> Line {
        // Normal (-(z_s - z_c), e - c) to the direction (e - c, z_s - z_c);
        // over the common denominator D = a.d b.d.
        let a = zc.sub(zs);
        let b = e.sub(c);
        // (a c + b z_c) D, exactly: numerators over a.d b.d.
        let ac = a.mul(c);
        let bz = b.mul(zc);
        let k_frac = ac.add(&bz);
        let da = &b.d * &k_frac.d;
        let db = &a.d * &k_frac.d;
        let dk = &a.d * &b.d;
        let (ia, ib, ik) = (&a.n * &da, &b.n * &db, -(&k_frac.n * &dk));
        // Side of the interior point (x = X/dx, z = Z/dz).
        let (ix, iz) = inside;
        let o = &ia * &ix.n * &iz.d + &ib * &iz.n * &ix.d + &ik * &ix.d * &iz.d;
        assert!(!o.is_zero(), "interior point on a nappe boundary");
        let flip = o.is_negative();
        let sgn = |v: BigInt| if flip { -v } else { v };
        Line {
            a: sgn(ia),
            b: sgn(ib),
            k: sgn(ik),
        }
    }

    /// `a d_x + b d_z` for a direction `d`.
    fn dot(&self, d: &(BigInt, BigInt)) -> BigInt {
        &self.a * &d.0 + &self.b * &d.1
    }
}

/// One nappe: its two boundary lines and its two rays from the apex
/// (integer-scaled directions).
struct Nappe {
    lines: [Line; 2],
    rays: [(BigInt, BigInt); 2],
}

impl Nappe {
    /// The nappe with apex `(c, z_c)` over sensor values `[e0, e1]` (on
    /// `z_s`), on the side of depth `z`.
    fn new(c: &Q, zc: &Q, e0: &Q, e1: &Q, zs: &Q, z: &Q) -> Nappe {
        let (c, zc, e0, e1, zs, z) = (
            Frac::of(c),
            Frac::of(zc),
            Frac::of(e0),
            Frac::of(e1),
            Frac::of(zs),
            Frac::of(z),
        );
        // Interior reference: the point at depth z that projects onto the
        // middle of [e0, e1]: c + s (em - c), s = (z - zc)/(zs - zc).
        let num = z.sub(&zc);
        let den = zs.sub(&zc);
        let s = Frac {
            n: &num.n * &den.d,
            d: &num.d * &den.n,
        };
        let s = if s.d.is_negative() {
            Frac { n: -s.n, d: -s.d }
        } else {
            s
        };
        let em = {
            let sum = e0.add(&e1);
            Frac {
                n: sum.n,
                d: sum.d * BigInt::from(2),
            }
        };
        let inside = (c.add(&s.mul(&em.sub(&c))), z.clone());
        // Rays: sign(s) (e - c, z_s - z_c), scaled to integers.
        let ray = |e: &Frac| {
            let dx = e.sub(&c);
            let dz = &den;
            let (x, z) = (&dx.n * &dz.d, &dz.n * &dx.d);
            if s.n.is_negative() { (-x, -z) } else { (x, z) }
        };
        Nappe {
            lines: [
                Line::through(&c, &zc, &e0, &zs, &inside),
                Line::through(&c, &zc, &e1, &zs, &inside),
            ],
            rays: [ray(&e0), ray(&e1)],
        }
    }
}

/// x- and z-extent of the intersection of two nappes, and the smallest
/// `sin²` between a line of one and a line of the other.
fn region(nappes: [Nappe; 2]) -> Option<(Ext, Ext, f64)> {
    let lines: Vec<&Line> = nappes.iter().flat_map(|n| n.lines.iter()).collect();
    // Recession cone {d : a_k d_x + b_k d_z ≥ 0 ∀k}; its extreme rays are
    // along the lines, d = ±(b, -a).
    let mut rec: Vec<(BigInt, BigInt)> = Vec::new();
    for l in &lines {
        for d in [(l.b.clone(), -&l.a), (-&l.b, l.a.clone())] {
            if lines.iter().all(|m| !m.dot(&d).is_negative()) {
                rec.push(d);
            }
        }
    }
    let spread = rec
        .iter()
        .any(|u| rec.iter().any(|v| !(&u.0 * &v.1 - &u.1 * &v.0).is_zero()));
    let x_inf = spread || rec.iter().any(|d| !d.0.is_zero());
    let z_inf = spread || rec.iter().any(|d| !d.1.is_zero());
    // Vertices (X/D, Z/D) with D > 0, inside every half-plane.
    let mut verts: Vec<(BigInt, BigInt, BigInt)> = Vec::new();
    for i in 0..4 {
        for j in i + 1..4 {
            let (p, r) = (lines[i], lines[j]);
            let mut d = &p.a * &r.b - &r.a * &p.b;
            if d.is_zero() {
                continue;
            }
            let mut x = &p.b * &r.k - &r.b * &p.k;
            let mut z = &r.a * &p.k - &p.a * &r.k;
            if d.is_negative() {
                (x, z, d) = (-x, -z, -d);
            }
            if lines
                .iter()
                .all(|m| !(&m.a * &x + &m.b * &z + &m.k * &d).is_negative())
            {
                verts.push((x, z, d));
            }
        }
    }
    if verts.is_empty() {
        // A pointed non-empty region has a vertex.
        return None;
    }
    let extent = |coord: &dyn Fn(&(BigInt, BigInt, BigInt)) -> &BigInt, inf: bool| {
        if inf {
            return Ext::PosInf;
        }
        // Compare n1/d1 with n2/d2 (d > 0) by cross-multiplication.
        let less = |u: &(BigInt, BigInt, BigInt), v: &(BigInt, BigInt, BigInt)| {
            coord(u) * &v.2 < coord(v) * &u.2
        };
        let mut lo = &verts[0];
        let mut hi = &verts[0];
        for v in &verts[1..] {
            if less(v, lo) {
                lo = v;
            }
            if less(hi, v) {
                hi = v;
            }
        }
        let val = |v: &(BigInt, BigInt, BigInt)| Q::new(coord(v).clone(), v.2.clone());
        Ext::Fin(val(hi) - val(lo))
    };
    let trans = extent(&|v| &v.0, x_inf);
    let long = extent(&|v| &v.1, z_inf);
    let mut min_sin2 = 1.0f64;
    for u in &nappes[0].rays {
        for v in &nappes[1].rays {
            if (&u.0 * &v.0 + &u.1 * &v.1).is_positive() {
                let c = &u.0 * &v.1 - &u.1 * &v.0;
                let n = (&u.0 * &u.0 + &u.1 * &u.1) * (&v.0 * &v.0 + &v.1 * &v.1);
                min_sin2 = min_sin2.min(approx_ratio(&(&c * &c), &n));
            }
        }
    }
    Some((trans, long, min_sin2))
}

/// Relative size of the window around a decision boundary inside which the
/// reference reports ambiguity.
const EDGE_WINDOW: f64 = 1e-9;

impl Field {
    /// Builds every exact camera of `r` (both planes must be finite).
    ///
    /// The cameras come from two exact affine maps read off the matrices:
    /// the micro-lens image `P(x)` of a lens-plane point and the pixel image
    /// `V(x, x_t)` of a pixel-plane point through the lens centred at `x_t`
    /// (both affine: every lens matrix has third row `(0, *, *)`, so `ŵ` does
    /// not depend on `x` or `x_t`). Affinity is checked at a generic point,
    /// and the cameras so built are checked equal to
    /// [`exact::Eca::camera`] at five indices (that path multiplies
    /// BigRational matrices per camera, 15 times slower).
    pub fn new(r: &exact::Eca) -> Field {
        let (family, zc, zs) = family(r);
        let inp = &r.inp;
        let zero = Q::zero();
        let lens_at = |xt: &Q| r.main.mul(&M3::lens(&inp.fp, xt, &zero, &zero));
        let p_val = |x: Q| r.lens_image(x).on_plane();
        let (p0, p1) = {
            let a = p_val(Q::zero());
            let b = p_val(Q::one());
            let d = &b - &a;
            (a, d)
        };
        let v_val = |x: Q, xt: &Q| r.pixel_image(&lens_at(xt), x).on_plane();
        let v0 = v_val(Q::zero(), &Q::zero());
        let vx = v_val(Q::one(), &Q::zero()) - &v0;
        let vt = v_val(Q::zero(), &Q::one()) - &v0;
        let (gx, gt) = (qr(37, 100), qr(-19, 10));
        assert_eq!(p_val(gx.clone()), &p0 + &p1 * &gx, "P affine");
        assert_eq!(
            v_val(gx.clone(), &gt),
            &v0 + &vx * &gx + &vt * &gt,
            "V affine"
        );
        let p = |x: &Q| &p0 + &p1 * x;
        let v = |x: &Q, xt: &Q| &v0 + &vx * x + &vt * xt;
        let half_s = &inp.ds * half();
        let half_p = &inp.dp * half();
        let mut cams = Vec::with_capacity(r.len());
        for layout in &r.layouts {
            let (c, e0, e1, pixel, n, tau) = match *layout {
                Layout::Lens { t, v_lo, v_hi } => {
                    let xt = inp.lens_x(t);
                    (
                        p(&xt),
                        v(&(inp.pixel_x(v_lo) - &half_s), &xt),
                        v(&(inp.pixel_x(v_hi) + &half_s), &xt),
                        abs(&(&vx * &inp.ds)),
                        v_hi - v_lo + 1,
                        t,
                    )
                }
                Layout::Offset { j, m, t_lo, t_hi } => (
                    v(&inp.pixel_x(m * t_lo + j), &inp.lens_x(t_lo)),
                    p(&(inp.lens_x(t_lo) - &half_p)),
                    p(&(inp.lens_x(t_hi) + &half_p)),
                    abs(&(&p1 * &inp.dp)),
                    t_hi - t_lo + 1,
                    j,
                ),
            };
            let (lo, hi) = minmax(e0, e1);
            let band = band_of(&lo, &hi);
            let centre_band = q(FOV_EDGE_TOL) * abs(&c).max(&hi - &lo);
            cams.push(Cam {
                cf: to_f64(&c),
                lof: to_f64(&lo),
                hif: to_f64(&hi),
                bandf: to_f64(&band),
                pixel,
                n,
                c,
                lo,
                hi,
                tau,
                band,
                centre_band,
            });
        }
        let len = cams.len();
        let mut aperture = None;
        for i in [0, 1, len / 2, len - 2, len - 1] {
            let e = r.camera(i);
            let cam = &cams[i];
            assert_eq!(e.centre.plane_z().as_ref(), Some(&zc), "centre plane");
            assert_eq!(e.sensor_z.as_ref(), Some(&zs), "sensor plane");
            assert_eq!(e.centre.on_plane(), cam.c, "camera {i}: centre");
            let (lo, hi) = minmax(e.sensor_lo.clone(), e.sensor_hi.clone());
            assert_eq!((&lo, &hi), (&cam.lo, &cam.hi), "camera {i}: sensor");
            assert_eq!(abs(&e.pixel_pitch), cam.pixel, "camera {i}: pixel");
            assert_eq!(e.pixels, cam.n, "camera {i}: pixels");
            if aperture.is_none() {
                aperture = Some((abs(&e.aperture_pitch), abs(&e.pixel_pitch)));
            }
        }
        let (aperture, dof_pixel) = aperture.expect("a camera");
        Field {
            kind: r.kind,
            zc,
            zs,
            cams,
            family,
            aperture,
            dof_pixel,
        }
    }

    /// `(A, B)` with `p = A + B c`, `None` on the centre plane.
    pub fn projection(&self, p: &Pt) -> Option<(Q, Q)> {
        let x = p.homogeneous();
        let den = &self.zc * &x.w - &x.z;
        if den.is_zero() {
            return None;
        }
        let b = (&self.zs * &x.w - &x.z) / &den;
        let a = (&self.zc - &self.zs) * &x.x / &den;
        Some((a, b))
    }

    fn on_centre_plane(&self, p: &Pt) -> Option<Q> {
        match p {
            Pt::Finite { x, z } if *z == self.zc => Some(x.clone()),
            _ => None,
        }
    }

    /// `(seen, ambiguous)` for camera `cam` and projection `(a, b)`.
    fn sees(&self, cam: &Cam, (a, b): &(Q, Q), (af, bf): (f64, f64)) -> (bool, bool) {
        // A filter in f64: its error is far below `err`, so where it decides
        // the exact comparison could only agree.
        let pf = af + bf * cam.cf;
        let err = 1e-13 * (af.abs() + (bf * cam.cf).abs() + cam.lof.abs() + cam.hif.abs());
        if pf >= cam.lof + err && pf <= cam.hif - err {
            return (true, false);
        }
        let outer = 2.0 * cam.bandf + err;
        if pf < cam.lof - outer || pf > cam.hif + outer {
            return (false, false);
        }
        let p = a + b * &cam.c;
        let dist = if p < cam.lo {
            &cam.lo - &p
        } else if p > cam.hi {
            &p - &cam.hi
        } else {
            Q::zero()
        };
        let seen = dist <= cam.band;
        let ambiguous = dist >= &cam.band * half() && dist <= &cam.band * qi(2);
        (seen, ambiguous)
    }

    /// The cameras that see `p` (projection `pr`), ascending, and whether
    /// any is ambiguous.
    fn seeing_with(&self, p: &Pt, pr: Option<&(Q, Q)>) -> (Vec<usize>, bool) {
        let mut seen = Vec::new();
        let mut amb = false;
        if let Some(x) = self.on_centre_plane(p) {
            let xf = to_f64(&x);
            for (i, c) in self.cams.iter().enumerate() {
                // Filter: farther than a millionth of the extent scale.
                if (xf - c.cf).abs() > 1e-6 * (c.cf.abs() + c.hif - c.lof) {
                    continue;
                }
                let d = abs(&(&x - &c.c));
                if d <= c.centre_band {
                    seen.push(i);
                }
                amb |= d >= &c.centre_band * half() && d <= &c.centre_band * qi(2);
            }
            return (seen, amb);
        }
        let pr = pr.expect("off the centre plane");
        let prf = (to_f64(&pr.0), to_f64(&pr.1));
        for (i, c) in self.cams.iter().enumerate() {
            let (s, a) = self.sees(c, pr, prf);
            if s {
                seen.push(i);
            }
            amb |= a;
        }
        (seen, amb)
    }

    /// The family cameras that see the point of projection `pr`.
    fn ends_with(&self, pr: Option<&(Q, Q)>) -> Ends {
        let Some((a, b)) = pr else {
            return Ends::Nothing;
        };
        let f = &self.family;
        let kappa = b * &f.dc - &f.de;
        let base = a + b * &f.c0;
        if kappa.is_zero() {
            return if f.l0 <= base && base <= f.h0 {
                Ends::All
            } else {
                Ends::Nothing
            };
        }
        let (ta, tb) = minmax((&f.l0 - &base) / &kappa, (&f.h0 - &base) / &kappa);
        Ends::Bounded(ta, tb)
    }

    /// Whether `p` is in the common depth of field: the shadow of the
    /// aperture cast from `p` onto the sensor plane is at most one pixel.
    pub fn in_dof(&self, p: &Pt) -> Option<bool> {
        let (shadow_num, pix) = match p {
            // a |z - z_s| ≤ p |z - z_c|.
            Pt::Finite { z, .. } => (
                &self.aperture * abs(&(z - &self.zs)),
                &self.dof_pixel * abs(&(z - &self.zc)),
            ),
            Pt::AtInfinity { .. } => (self.aperture.clone(), self.dof_pixel.clone()),
        };
        let gap = abs(&(&shadow_num - &pix));
        if !pix.is_zero() && gap <= q(EDGE_WINDOW) * &pix && !gap.is_zero() {
            return None;
        }
        Some(shadow_num <= pix)
    }

    /// The nappe of camera apex `c` over `[e0, e1]` on the side of `z`.
    fn nappe(&self, c: &Q, e0: &Q, e1: &Q, z: &Q) -> Nappe {
        Nappe::new(c, &self.zc, e0, e1, &self.zs, z)
    }

    fn real_accuracy(&self, p: &Pt, pr: Option<&(Q, Q)>, a: usize, b: usize) -> Option<Acc> {
        let Pt::Finite { z, .. } = p else {
            return Some(Acc {
                trans: Ext::PosInf,
                long: Ext::PosInf,
                min_sin2: 1.0,
                pixel_edge: false,
            });
        };
        let pr = pr?;
        let mut edge = false;
        let nappes = [a, b].map(|i| {
            let cam = &self.cams[i];
            let pp = &pr.0 + &pr.1 * &cam.c;
            let u = (&pp - &cam.lo) / &cam.pixel;
            let m = floor_i64(&u).clamp(0, cam.n - 1);
            let frac = &u - u.round();
            let r = floor_i64(&u.round());
            edge |= (1..cam.n).contains(&r) && abs(&frac) <= q(EDGE_WINDOW);
            let e0 = &cam.lo + qi(m) * &cam.pixel;
            let e1 = &e0 + &cam.pixel;
            self.nappe(&cam.c, &e0, &e1, z)
        });
        let (t, l, s) = region(nappes)?;
        Some(Acc {
            trans: t,
            long: l,
            min_sin2: s,
            pixel_edge: edge,
        })
    }

    fn theory_accuracy(&self, p: &Pt, pr: Option<&(Q, Q)>, ends: &Ends) -> Option<Acc> {
        let f = &self.family;
        match (p, ends) {
            (Pt::AtInfinity { .. }, Ends::Bounded(..)) => Some(Acc {
                trans: Ext::PosInf,
                long: Ext::PosInf,
                min_sin2: 1.0,
                pixel_edge: false,
            }),
            (Pt::AtInfinity { .. }, Ends::All) => Some(Acc {
                trans: Ext::PosInf,
                long: Ext::Fin(Q::zero()),
                min_sin2: 1.0,
                pixel_edge: false,
            }),
            // End cameras infinitely far: the region tends to the ideal
            // pixel's footprint at the point's depth across, to nothing
            // along the axis.
            (Pt::Finite { z, .. }, Ends::All) => Some(Acc {
                trans: Ext::Fin(&f.pixel * abs(&((z - &self.zc) / (&self.zs - &self.zc)))),
                long: Ext::Fin(Q::zero()),
                min_sin2: 1.0,
                pixel_edge: false,
            }),
            (Pt::Finite { z, .. }, Ends::Bounded(ta, tb)) if ta != tb => {
                let (a, b) = pr?;
                let nappes = [ta, tb].map(|t| {
                    let c = f.centre(t);
                    let pp = a + b * &c;
                    let hw = &f.pixel * half();
                    self.nappe(&c, &(&pp - &hw), &(&pp + &hw), z)
                });
                let (t, l, s) = region(nappes)?;
                Some(Acc {
                    trans: t,
                    long: l,
                    min_sin2: s,
                    pixel_edge: false,
                })
            }
            _ => None,
        }
    }

    /// The theoretical quantities at `p`: the family cameras that see it,
    /// the theoretical baseline and the theoretical accuracy.
    pub fn theory(&self, p: &Pt) -> (Ends, Option<Ext>, Option<Acc>) {
        self.theory_with(p, self.projection(p).as_ref())
    }

    fn theory_with(&self, p: &Pt, pr: Option<&(Q, Q)>) -> (Ends, Option<Ext>, Option<Acc>) {
        let ends = self.ends_with(pr);
        let baseline = match (&ends, self.on_centre_plane(p)) {
            // The family camera through the point alone sees it.
            (_, Some(_)) => Some(Ext::Fin(Q::zero())),
            (Ends::Bounded(ta, tb), None) => Some(Ext::Fin((tb - ta) * abs(&self.family.dc))),
            (Ends::All, None) => Some(Ext::PosInf),
            (Ends::Nothing, None) => None,
        };
        let acc = self.theory_accuracy(p, pr, &ends);
        (ends, baseline, acc)
    }

    /// Every field property at `p`.
    pub fn query(&self, p: &Pt) -> Props {
        let pr = self.projection(p);
        let (seen, ambiguous) = self.seeing_with(p, pr.as_ref());
        let baseline = match (seen.first(), seen.last()) {
            (Some(&a), Some(&b)) => {
                let (lo, hi) = minmax(self.cams[a].c.clone(), self.cams[b].c.clone());
                Some(Ext::Fin(hi - lo))
            }
            _ => None,
        };
        let (ends, baseline_theory, accuracy_theory) = self.theory_with(p, pr.as_ref());
        let accuracy = match (seen.first(), seen.last()) {
            (Some(&a), Some(&b)) if seen.len() >= 2 => self.real_accuracy(p, pr.as_ref(), a, b),
            _ => None,
        };
        Props {
            seen,
            ambiguous,
            baseline,
            ends,
            baseline_theory,
            accuracy,
            accuracy_theory,
            in_dof: self.in_dof(p),
            projection: pr,
        }
    }

    /// How far the projection of `p` through camera `i` lies outside its
    /// sensor extent, in units of the tolerance band (0 inside; `None` on
    /// the centre plane).
    pub fn outside_in_bands(&self, i: usize, p: &Pt) -> Option<f64> {
        let (a, b) = self.projection(p)?;
        let cam = &self.cams[i];
        let pp = a + b * &cam.c;
        let d = if pp < cam.lo {
            &cam.lo - &pp
        } else if pp > cam.hi {
            &pp - &cam.hi
        } else {
            Q::zero()
        };
        Some(to_f64(&(d / &cam.band)))
    }

    /// The point at depth `z` on the line from the centre of camera `i`
    /// through its lower (`upper == false`) or upper sensor edge: a point
    /// exactly on the boundary of its field of view.
    pub fn edge_point(&self, i: usize, upper: bool, z: &Q) -> Pt {
        let cam = &self.cams[i];
        let e = if upper { &cam.hi } else { &cam.lo };
        let s = (z - &self.zc) / (&self.zs - &self.zc);
        Pt::Finite {
            x: &cam.c + s * (e - &cam.c),
            z: z.clone(),
        }
    }
}
