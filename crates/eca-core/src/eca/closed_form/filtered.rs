//! The filtered evaluation of the focused cameras: plain `f64` arithmetic
//! with a certified error bound, and the compensated evaluation of
//! [`Terms::lens_camera`](super::Terms::lens_camera) only where the bound
//! could exceed what the default path promises.
//!
//! Every per-camera value of a focused camera of micro-lens `t` is affine in
//! two exact half-integers: `τ = t − c_p` (the lens index from the array's
//! centre) and `a`, a pixel-plane coordinate in pixels from the sensor centre
//! (a pixel edge or the middle of the lens's pixels):
//!
//! | value | form | coefficients (once per main-lens position, double-double) |
//! |---|---|---|
//! | centre x (or slope) | `C₁ τ + C₀` | `C₁ = k_p d_p`, `C₀ = k_p t_p` |
//! | sensor position at `a` | `Q_a a − Q_t τ − Q₀` | `Q_a = k_q f_p d_s`, `Q_t = k_q b d_p`, `Q₀ = k_q b t_p` |
//! | chief-ray slope at `a` | `S_a a − S_t τ − S₀` | `S_a = s_a`, `S_t = s_b d_p`, `S₀ = s_b t_p` |
//! | slope span | `S_a (a_hi − a_lo)` | |
//!
//! The coefficients carry every singular denominator (`g = H_z − f_H`,
//! `w_Q`), computed once from the exact differences, so that nothing cancels
//! per camera near the singular positions. A camera then costs a few
//! products and sums in `f64`:
//!
//! * each coefficient's leading part is split into two halves of 26 bits
//!   (Dekker's split, once per position). The upper half times `τ` or `a`
//!   (at most 27 significant bits: at most 2²⁶ pixels and lenses per
//!   section) is **exact**; the rest (the lower half plus the trailing
//!   part, rounded once) is `2⁻²⁶` smaller and its product is rounded;
//! * the two leading products and the constant's leading part are added
//!   with error-free sums (`two_sum`); the small terms are added plainly to
//!   the tail, and the value is rounded once.
//!
//! **The bound.** Let `M = |u₁| + |t₁| + |C.hi|` be the sum of the
//! magnitudes of the three leading terms. The tail's roundings (the rests'
//! own, their products', the additions') are at most `2⁻⁷³ M`. The
//! coefficients are within `ρ` (relative) of their exact values, so they
//! contribute at most `ρ M`. The final rounding is at most `u |v|`
//! (`u = 2⁻⁵³`). So `|v − exact| ≤ u |v| + (2⁻⁷³ + ρ) M`.
//!
//! `ρ` is bounded once per position, from two facts: each double-double
//! operation is within `8 u²` (relative) of its exact result, and the
//! cancellation in `w_Q` (or in `H_z e − b f_p`) amplifies its products'
//! errors by `|g e| / |w_Q|`.
//!
//! The filter accepts `v` when `|v| ≥ κ M` with `κ = 2⁵⁵ (2⁻⁷³ + ρ)`, which
//! is `2⁻¹⁸` plus a little away from the singular positions. Then
//! `|v − exact| ≤ 1.25 u |v|`, at most one float lies strictly between `v`
//! and the exact value, and `v` is within **2 ulps** of the correctly
//! rounded value.
//!
//! The camera is computed again by the compensated evaluation:
//!
//! * when the terms cancel (a value near zero: a view direction along the
//!   axis);
//! * when a coefficient is outside `[10⁻²⁷⁰, 10²⁷⁰]` (where a product could
//!   underflow or overflow);
//! * when a value is not finite.
//!
//! When `κ > 2⁻⁶` (within about 1e-13 of a singular position), every camera
//! is computed by the compensated evaluation. The bound assumes no underflow
//! in the double-double intermediates, which validated inputs (lengths in
//! `[1e-12, 1e9]` mm) guarantee.
//!
//! The view direction and the angle of view are the arc tangents of these
//! certified slopes, as in the compensated evaluation: their own rounding
//! comes on top of the bound. The stress tests measure every property of
//! every certified camera within 2 ulps of exact, the angles included.

use core::ops::{Mul, Neg};

use crate::numeric::{Dd, split, two_sum};

/// The largest threshold `κ` for which the filtered evaluation is used at
/// all: beyond it (coefficients too inexact, within about 1e-13 of a
/// singular position) every camera takes the compensated evaluation.
const MAX_KAPPA: f64 = 1.0 / 64.0;

/// A coefficient ready for exact products with small half-integers: its
/// double-double value `hi + lo` as `h1` (the upper 26 bits of `hi`) and
/// `rest = fl(h2 + lo)`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Split {
    h1: f64,
    /// `fl(h2 + lo)`: the rest, whose product goes into the tail.
    rest: f64,
}

impl Split {
    pub(super) fn new(c: Dd) -> Split {
        let (h1, h2) = split(c.hi);
        Split {
            h1,
            rest: h2 + c.lo,
        }
    }

    fn neg(self) -> Split {
        Split {
            h1: -self.h1,
            rest: -self.rest,
        }
    }

    /// Whether products with multipliers of magnitude in `[2⁻¹, 2²⁷]` can
    /// neither underflow nor overflow.
    fn in_range(&self) -> bool {
        in_range(self.h1) && (self.rest == 0.0 || in_range(self.rest))
    }
}

fn in_range(x: f64) -> bool {
    const LO: f64 = 1.0e-270; // < 2^-896
    const HI: f64 = 1.0e270;
    x == 0.0 || (LO..=HI).contains(&x.abs())
}

/// The part of an affine value shared by the values of one camera:
/// `B m + C` kept unrounded as `hi + tail`, with the magnitude of its leading
/// terms.
#[derive(Clone, Copy, Debug)]
struct Base {
    hi: f64,
    tail: f64,
    mag: f64,
}

impl Base {
    #[inline(always)]
    fn new(b: &Split, m: f64, c: Dd) -> Base {
        let t1 = b.h1 * m;
        let (hi, e) = two_sum(t1, c.hi);
        Base {
            hi,
            tail: (e + b.rest * m) + c.lo,
            mag: t1.abs() + c.hi.abs(),
        }
    }

    /// The base's own value, when certified with threshold `kappa`.
    #[inline]
    fn value(&self, kappa: f64) -> Option<f64> {
        let (v, mag) = self.raw();
        certified(v, mag, kappa)
    }

    /// The base's own value and the magnitude of its leading terms.
    #[inline(always)]
    fn raw(&self) -> (f64, f64) {
        (self.hi + self.tail, self.mag)
    }

    /// `A a + self`, when certified with threshold `kappa`.
    #[inline(always)]
    fn plus(&self, coef: &Split, a: f64, kappa: f64) -> Option<f64> {
        let (v, mag) = self.plus_raw(coef, a);
        certified(v, mag, kappa)
    }

    /// `A a + self` and the magnitude of its leading terms, uncertified:
    /// the one formula of [`Base::plus`] and the batches.
    #[inline(always)]
    fn plus_raw(&self, coef: &Split, a: f64) -> (f64, f64) {
        let u1 = coef.h1 * a;
        let (s, e) = two_sum(u1, self.hi);
        let v = s + ((e + self.tail) + coef.rest * a);
        (v, u1.abs() + self.mag)
    }
}

/// Whether `v` fails the filter with leading magnitude `mag` (NaN fails):
/// the negation of [`certified`], branch-free for the batches.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail: `!(x >= y)`
fn fails(v: f64, mag: f64, kappa: f64) -> bool {
    !(v.abs() >= kappa * mag)
}

#[inline(always)]
fn certified(v: f64, mag: f64, kappa: f64) -> Option<f64> {
    // NaN fails the comparison; `mag` is finite (the coefficients are in
    // range and the multipliers bounded).
    (v.abs() >= kappa * mag).then_some(v)
}

/// `A w` for an exact integer `w` (no cancellation: the rest is at most
/// `2⁻²⁶` of the leading half, whatever its sign).
#[inline]
fn product(coef: &Split, w: f64) -> f64 {
    coef.h1 * w + coef.rest * w
}

/// The per-position coefficients of the focused cameras (module docs).
#[derive(Clone, Copy, Debug)]
pub(super) struct FocusedCoeffs {
    c1: Split,
    c0: Dd,
    qa: Split,
    qt: Split,
    q0: Dd,
    sa: Split,
    st: Split,
    s0: Dd,
    /// The filter's threshold `κ` (module docs).
    kappa: f64,
}

/// The values of one focused camera that its properties need.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct FocusedValues {
    pub(super) centre: f64,
    pub(super) q: [f64; 3],
    pub(super) s: [f64; 3],
    pub(super) span: f64,
}

/// Which values to evaluate.
#[derive(Clone, Copy, Debug)]
pub(super) struct Want {
    pub(super) centre: bool,
    pub(super) sensor: bool,
    pub(super) slope_mid: bool,
    pub(super) slope_edges: bool,
}

impl Want {
    /// The values the properties `props` need.
    pub(super) fn of(props: crate::properties::Properties) -> Want {
        use crate::properties::Properties as P;
        Want {
            centre: props.contains(P::CENTRE),
            sensor: props.contains(P::SENSOR),
            slope_mid: props.contains(P::VIEW_DIRECTION),
            slope_edges: props.contains(P::ANGLE_OF_VIEW),
        }
    }

    /// Every value.
    pub(super) const ALL: Want = Want {
        centre: true,
        sensor: true,
        slope_mid: true,
        slope_edges: true,
    };
}

/// The largest `|2τ|` and `|2a|` for which the split products are exact.
const MAX_TWICE: f64 = 134_217_728.0; // 2^27

impl FocusedCoeffs {
    /// The coefficients, or `None` when the filtered evaluation does not
    /// apply (a section of more than 2²⁶ pixels or lenses, or a coefficient
    /// out of range): every camera then takes the compensated evaluation.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        kp: Dd,
        kq: Dd,
        fp_ds: Dd,
        s_a: Dd,
        s_b: Dd,
        b: f64,
        dp: f64,
        tp: f64,
        pixels: u32,
        lenses: u32,
        rho: f64,
    ) -> Option<FocusedCoeffs> {
        if f64::from(pixels) + 1.0 > MAX_TWICE || f64::from(lenses) + 1.0 > MAX_TWICE {
            return None;
        }
        // 2^55 (2^-73 + ρ); NaN and infinity fail the comparison below.
        let kappa = 36_028_797_018_963_968.0 * (1.0 / 9_444_732_965_739_290_427_392.0 + rho);
        if kappa.is_nan() || kappa > MAX_KAPPA {
            return None;
        }
        let kq_b = kq.mul_f64(b);
        let k = FocusedCoeffs {
            c1: Split::new(kp.mul_f64(dp)),
            c0: kp.mul_f64(tp),
            qa: Split::new(kq.mul(fp_ds)),
            qt: Split::new(kq_b.mul_f64(dp)).neg(),
            q0: kq_b.mul_f64(tp).neg(),
            sa: Split::new(s_a),
            st: Split::new(s_b.mul_f64(dp)).neg(),
            s0: s_b.mul_f64(tp).neg(),
            kappa,
        };
        let splits_ok = [k.c1, k.qa, k.qt, k.sa, k.st].iter().all(Split::in_range);
        let consts_ok = [k.c0, k.q0, k.s0].iter().all(|c| in_range(c.hi));
        (splits_ok && consts_ok).then_some(k)
    }

    /// The values of the camera of lens offset `tau` (`t − c_p`) at the
    /// pixel-plane coordinates `[a_lo, a_hi, a_mid]`, or `None` when one of
    /// them is not certified.
    #[inline(always)]
    pub(super) fn values(&self, tau: f64, a: [f64; 3], want: Want) -> Option<FocusedValues> {
        let mut out = FocusedValues::default();
        let k = self.kappa;
        if want.centre {
            out.centre = Base::new(&self.c1, tau, self.c0).value(k)?;
        }
        if want.sensor {
            let base = Base::new(&self.qt, tau, self.q0);
            for (q, &a) in out.q.iter_mut().zip(&a) {
                *q = base.plus(&self.qa, a, k)?;
            }
        }
        if want.slope_mid || want.slope_edges {
            let base = Base::new(&self.st, tau, self.s0);
            if want.slope_edges {
                out.s[0] = base.plus(&self.sa, a[0], k)?;
                out.s[1] = base.plus(&self.sa, a[1], k)?;
                out.span = product(&self.sa, a[1] - a[0]);
            }
            if want.slope_mid {
                out.s[2] = base.plus(&self.sa, a[2], k)?;
            }
        }
        Some(out)
    }

    /// The centres (x, or slope at infinity) of cameras of lens offsets
    /// `tau` into `out` (the shorter length): the values of
    /// [`FocusedCoeffs::values`], bit for bit, computed lane by lane without
    /// a branch. Whether every one is certified.
    #[inline]
    pub(super) fn batch_centres(&self, tau: &[f64], out: &mut [f64]) -> bool {
        let k = self.kappa;
        let mut bad = false;
        for (o, &t) in out.iter_mut().zip(tau) {
            let (v, mag) = Base::new(&self.c1, t, self.c0).raw();
            bad |= fails(v, mag, k);
            *o = v;
        }
        !bad
    }

    /// The sensor positions `[lo, hi, mid]` of cameras of lens offsets `tau`
    /// at pixel-plane coordinates `a` (one slice per coordinate, as in
    /// [`FocusedCoeffs::values`]) into `out`; whether every one is certified.
    #[inline]
    pub(super) fn batch_sensor(&self, tau: &[f64], a: [&[f64]; 3], out: [&mut [f64]; 3]) -> bool {
        let k = self.kappa;
        let mut bad = false;
        let n = tau.len().min(a.iter().map(|s| s.len()).min().unwrap_or(0));
        let [o0, o1, o2] = out;
        let n = n.min(o0.len()).min(o1.len()).min(o2.len());
        let [a0, a1, a2] = a;
        for i in 0..n {
            let base = Base::new(&self.qt, tau[i], self.q0);
            let (v0, m0) = base.plus_raw(&self.qa, a0[i]);
            let (v1, m1) = base.plus_raw(&self.qa, a1[i]);
            let (v2, m2) = base.plus_raw(&self.qa, a2[i]);
            bad |= fails(v0, m0, k) | fails(v1, m1, k) | fails(v2, m2, k);
            o0[i] = v0;
            o1[i] = v1;
            o2[i] = v2;
        }
        !bad
    }

    /// The chief-ray slopes of cameras of lens offsets `tau` at the
    /// coordinates `a`: `[lo, hi, mid]` and the span `hi − lo` into `out`
    /// (`edges`: the first two and the span; `mid`: the third), as in
    /// [`FocusedCoeffs::values`]; whether every one is certified.
    #[inline]
    pub(super) fn batch_slopes(
        &self,
        tau: &[f64],
        a: [&[f64]; 3],
        out: [&mut [f64]; 4],
        edges: bool,
        mid: bool,
    ) -> bool {
        let k = self.kappa;
        let mut bad = false;
        let [a0, a1, a2] = a;
        let [o0, o1, o2, span] = out;
        let n = [
            a0.len(),
            a1.len(),
            a2.len(),
            o0.len(),
            o1.len(),
            o2.len(),
            span.len(),
        ]
        .into_iter()
        .fold(tau.len(), usize::min);
        if edges {
            for i in 0..n {
                let base = Base::new(&self.st, tau[i], self.s0);
                let (v0, m0) = base.plus_raw(&self.sa, a0[i]);
                let (v1, m1) = base.plus_raw(&self.sa, a1[i]);
                bad |= fails(v0, m0, k) | fails(v1, m1, k);
                o0[i] = v0;
                o1[i] = v1;
                span[i] = product(&self.sa, a1[i] - a0[i]);
            }
        }
        if mid {
            for i in 0..n {
                let base = Base::new(&self.st, tau[i], self.s0);
                let (v2, m2) = base.plus_raw(&self.sa, a2[i]);
                bad |= fails(v2, m2, k);
                o2[i] = v2;
            }
        }
        !bad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_products_are_exact() {
        // With no trailing part the rest is the lower half: both products
        // are exact, and their error-free sum is the exact product.
        let hi = 0.1 / 3.0;
        let c = Split::new(Dd::from_f64(hi));
        for a in [0.5, 1.5, 12345.5, 67108863.5] {
            let (p, e) = crate::numeric::two_prod(hi, a);
            assert_eq!(two_sum(c.h1 * a, c.rest * a), (p, e), "{a}");
        }
    }

    #[test]
    fn a_cancelling_value_is_not_certified() {
        // 1e16·0.5 − 5e15 cancels to 0: not certified.
        let k = 1.0 / 65536.0;
        let base = Base::new(&Split::new(Dd::from_f64(1e16)), 0.5, Dd::from_f64(-5e15));
        assert_eq!(base.value(k), None);
        let base = Base::new(&Split::new(Dd::from_f64(3.0)), 0.5, Dd::from_f64(-1.0));
        assert_eq!(base.value(k), Some(0.5));
        assert_eq!(base.plus(&Split::new(Dd::from_f64(f64::NAN)), 1.0, k), None);
        // 1 + 2^-20 − 1 cancels by 20 bits: refused at 2^-16, kept at 2^-24.
        let base = Base::new(&Split::new(Dd::from_f64(1.0)), 1.0, Dd::from_f64(-1.0));
        let c = Split::new(Dd::from_f64(1.0 / 1_048_576.0));
        assert_eq!(base.plus(&c, 1.0, k), None);
        assert_eq!(
            base.plus(&c, 1.0, 1.0 / 16_777_216.0),
            Some(1.0 / 1_048_576.0)
        );
    }
}
