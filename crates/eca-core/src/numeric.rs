//! Compensated arithmetic and the named tolerances of the core.
//!
//! The ECA's closed forms are ratios whose denominators vanish at the
//! singular configurations (`H_z = f_H`: P_W at infinity; `(H_z - f_H)(b - f_p)
//! = b f_p`: Q_W at infinity; `d_p |w_Q| = f_p d_s |H_z - f_H|`: hyperfocal).
//! Evaluated naively, those denominators are differences of nearly equal
//! products and lose every digit exactly where users look. This module gives
//! the two tools that keep them exact:
//!
//! * [`Dd`], a double-double number (an unevaluated sum `hi + lo` with about
//!   106 bits), built from the error-free transformations [`two_sum`] and
//!   [`two_prod`] (the latter uses a fused multiply-add);
//! * [`exact_sign_of_sum`], the exact sign of a sum of `f64` terms (a
//!   Shewchuk-style nonoverlapping expansion), so that "is this plane at
//!   infinity" is decided on the exact value of the inputs, never on a rounded
//!   one.
//!
//! References: T. J. Dekker (1971), "A floating-point technique for extending
//! the available precision"; J. R. Shewchuk (1997), "Adaptive precision
//! floating-point arithmetic and fast robust geometric predicates".

use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

#[cfg(target_feature = "fma")]
use crate::float::Float;

/// Named tolerances. Every approximate classification of the core uses one of
/// these; exact classifications (at infinity, hyperfocal, afocal) use none.
pub mod tol {
    /// Relative tolerance under which `mla.pitch / sensor.pixel_pitch` counts
    /// as the integer nearest to it when grouping afocal two-aperture elements
    /// by pixel offset. Decimal inputs such as `0.135 / 0.009` are not exact
    /// in binary; 1e-9 accepts any such ratio typed with up to 9 significant
    /// digits and rejects real mismatches (a 14.7-pixel pitch).
    pub const PITCH_RATIO: f64 = 1e-9;
}

/// Error-free sum: returns `(s, e)` with `s = fl(a + b)` and `a + b = s + e`
/// exactly (Knuth's TwoSum; no branch, no precondition on magnitudes).
#[inline]
pub fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// Error-free product: returns `(p, e)` with `p = fl(a * b)` and
/// `a * b = p + e` exactly (barring underflow and overflow beyond 2^996).
///
/// With hardware FMA (`target_feature = "fma"`) this is one fused
/// multiply-add; without it, Dekker's splitting product, which is exact too
/// and much faster than a software `fma` call.
#[inline]
pub fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    #[cfg(target_feature = "fma")]
    {
        let e = a.mul_add_(b, -p);
        (p, e)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        let (ah, al) = split(a);
        let (bh, bl) = split(b);
        let e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
        (p, e)
    }
}

/// `⌊x⌋` as an integer, exact for `|x| < 2⁶³` (a cast and a comparison: no
/// call to `floor` on targets without a rounding instruction); saturates
/// beyond, 0 for NaN.
#[inline]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    i - i64::from((i as f64) > x)
}

/// Dekker's split: `a = hi + lo` with both halves of at most 26 bits.
#[cfg_attr(target_feature = "fma", allow(dead_code))]
#[inline]
pub(crate) fn split(a: f64) -> (f64, f64) {
    const SPLITTER: f64 = 134_217_729.0; // 2^27 + 1
    let c = SPLITTER * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let e = b - (s - a);
    (s, e)
}

/// A double-double number `hi + lo` with `|lo| <= ulp(hi) / 2`: about 106
/// significant bits, enough to evaluate the ECA's denominators and numerators
/// so that one final rounding to `f64` dominates the error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dd {
    /// Leading part (the value rounded to `f64`).
    pub hi: f64,
    /// Trailing part.
    pub lo: f64,
}

impl Dd {
    /// The exact value of an `f64`.
    #[inline]
    pub const fn from_f64(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// The exact sum of two `f64`.
    #[inline]
    pub fn sum(a: f64, b: f64) -> Dd {
        let (hi, lo) = two_sum(a, b);
        Dd { hi, lo }
    }

    /// The exact difference of two `f64`.
    #[inline]
    pub fn diff(a: f64, b: f64) -> Dd {
        Dd::sum(a, -b)
    }

    /// The exact product of two `f64`.
    #[inline]
    pub fn prod(a: f64, b: f64) -> Dd {
        let (hi, lo) = two_prod(a, b);
        Dd { hi, lo }
    }

    /// Rounds to the nearest `f64` (within one ulp of correct rounding).
    #[inline]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// `self + b` for an `f64` `b`.
    #[inline]
    pub fn add_f64(self, b: f64) -> Dd {
        let (s, e) = two_sum(self.hi, b);
        let (hi, lo) = quick_two_sum(s, e + self.lo);
        Dd { hi, lo }
    }

    /// `self * b` for an `f64` `b`.
    #[inline]
    pub fn mul_f64(self, b: f64) -> Dd {
        let (p, e) = two_prod(self.hi, b);
        let (hi, lo) = quick_two_sum(p, e + self.lo * b);
        Dd { hi, lo }
    }

    /// `|self|`.
    #[inline]
    pub fn abs(self) -> Dd {
        if self.hi < 0.0 || (self.hi == 0.0 && self.lo < 0.0) {
            self.neg()
        } else {
            self
        }
    }

    /// Sign of the double-double value (exact for the represented value).
    #[inline]
    pub fn signum_ordering(self) -> Ordering {
        if self.hi != 0.0 {
            self.hi.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
        } else {
            self.lo.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
        }
    }
}

impl Add for Dd {
    type Output = Dd;
    /// `self + b`.
    #[inline]
    fn add(self, b: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Sub for Dd {
    type Output = Dd;
    /// `self - b`.
    #[inline]
    fn sub(self, b: Dd) -> Dd {
        self.add(b.neg())
    }
}

impl Neg for Dd {
    type Output = Dd;
    /// `-self`.
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Mul for Dd {
    type Output = Dd;
    /// `self * b`.
    #[inline]
    fn mul(self, b: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, b.hi);
        let e = e + (self.hi * b.lo + self.lo * b.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }
}

impl Div for Dd {
    type Output = Dd;
    /// `self / b`. Precondition: `b` is not zero (the result is then
    /// non-finite; callers test the exact sign first).
    #[inline]
    fn div(self, b: Dd) -> Dd {
        let q1 = self.hi / b.hi;
        let r = self.sub(b.mul_f64(q1));
        let q2 = r.hi / b.hi;
        let r = r.sub(b.mul_f64(q2));
        let q3 = r.hi / b.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo }.add_f64(q3)
    }
}

/// Most terms [`exact_sign_of_sum`] accepts.
pub const MAX_EXACT_TERMS: usize = 48;

/// The exact sign of `terms[0] + terms[1] + ...`, computed with a growing
/// nonoverlapping expansion (Shewchuk's Grow-Expansion), so no rounding can
/// flip it. Returns `Ordering::Equal` exactly when the real sum is zero.
///
/// At most [`MAX_EXACT_TERMS`] terms (more is a bug in the caller and panics
/// in debug builds; in release builds the extra terms are ignored).
pub fn exact_sign_of_sum(terms: &[f64]) -> Ordering {
    debug_assert!(terms.len() <= MAX_EXACT_TERMS);
    let mut expansion = [0.0f64; MAX_EXACT_TERMS];
    let mut len = 0usize;
    for &t in terms.iter().take(MAX_EXACT_TERMS) {
        // Grow-Expansion: add t to the expansion, keeping components exact.
        let mut q = t;
        let mut out = 0usize;
        for i in 0..len {
            let (s, e) = two_sum(q, expansion[i]);
            if e != 0.0 {
                expansion[out] = e;
                out += 1;
            }
            q = s;
        }
        if q != 0.0 {
            expansion[out] = q;
            out += 1;
        }
        len = out;
    }
    // Components are nonoverlapping and increasing in magnitude: the last
    // nonzero one carries the sign.
    if len == 0 {
        Ordering::Equal
    } else {
        expansion[len - 1]
            .partial_cmp(&0.0)
            .unwrap_or(Ordering::Equal)
    }
}

/// Appends the exact terms of the product `a * b` (two `f64`) to `out`.
#[inline]
pub(crate) fn push_prod(out: &mut TermList, a: f64, b: f64) {
    let (p, e) = two_prod(a, b);
    out.push(p);
    out.push(e);
}

/// Appends the exact terms of the product `(a.hi + a.lo) * (b.hi + b.lo)`.
pub(crate) fn push_prod_dd(out: &mut TermList, a: Dd, b: Dd) {
    push_prod(out, a.hi, b.hi);
    push_prod(out, a.hi, b.lo);
    push_prod(out, a.lo, b.hi);
    push_prod(out, a.lo, b.lo);
}

/// A fixed-capacity list of terms whose exact sum's sign is wanted.
pub(crate) struct TermList {
    terms: [f64; MAX_EXACT_TERMS],
    len: usize,
}

impl TermList {
    pub(crate) fn new() -> Self {
        TermList {
            terms: [0.0; MAX_EXACT_TERMS],
            len: 0,
        }
    }
    pub(crate) fn push(&mut self, t: f64) {
        debug_assert!(self.len < MAX_EXACT_TERMS);
        if self.len < MAX_EXACT_TERMS {
            self.terms[self.len] = t;
            self.len += 1;
        }
    }
    pub(crate) fn as_slice(&self) -> &[f64] {
        &self.terms[..self.len]
    }
    pub(crate) fn sign(&self) -> Ordering {
        exact_sign_of_sum(&self.terms[..self.len])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sum_is_exact() {
        let (s, e) = two_sum(1.0, 1e-20);
        assert_eq!(s, 1.0);
        assert_eq!(e, 1e-20);
    }

    #[test]
    fn floor_i64_is_floor() {
        for x in [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.5,
            -2.5,
            1e15 + 0.5,
            -1e15 - 0.5,
            4.5e15,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
        assert_eq!(floor_i64(f64::from_bits(0x3fef_ffff_ffff_ffff)), 0);
        assert_eq!(floor_i64(-f64::MIN_POSITIVE), -1);
    }

    #[test]
    fn two_prod_is_exact() {
        let a = 1.0 + f64::EPSILON;
        let (p, e) = two_prod(a, a);
        assert_eq!(p, 1.0 + 2.0 * f64::EPSILON);
        assert_eq!(e, f64::EPSILON * f64::EPSILON);
    }

    #[test]
    fn exact_sign_sees_through_cancellation() {
        // 1e16 + 1 - 1e16 is 1, but rounds to 0 in f64.
        assert_eq!(exact_sign_of_sum(&[1e16, 1.0, -1e16]), Ordering::Greater);
        assert_eq!(exact_sign_of_sum(&[1e16, -1.0, -1e16]), Ordering::Less);
        assert_eq!(exact_sign_of_sum(&[0.1, -0.1]), Ordering::Equal);
        assert_eq!(exact_sign_of_sum(&[]), Ordering::Equal);
    }

    #[test]
    fn dd_division_is_accurate() {
        let q = Dd::from_f64(1.0).div(Dd::from_f64(3.0));
        // 1/3 to ~106 bits: q * 3 - 1 is tiny.
        let r = q.mul_f64(3.0).add_f64(-1.0);
        assert!(r.to_f64().abs() < 1e-31);
    }
}
