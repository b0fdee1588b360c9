//! Arc tangents without a branch, for loops the compiler can vectorise: the
//! view direction and the angle of view of the filtered evaluation
//! (`eca::closed_form`), camera by camera and over blocks of cameras
//! (`eca::columns`).
//!
//! The method is the classic one of fdlibm's `atan` (Sun Microsystems,
//! 1993), whose published constants these are: `|x|` is reduced to
//! `|r| ≤ 7/16` by one of five exact-enough rational maps, `atan(c) + atan(r)`
//! with `c ∈ {0, 1/2, 1, 3/2, ∞}` and `atan(c)` kept in two parts, and
//! `atan(r)` is an odd minimax polynomial of degree 23. Instead of branching
//! on the interval, every lane computes the same operations with the
//! interval's map and constants selected, so the result equals the branching
//! algorithm's bit for bit (`x / 1` is exact). Its error is
//! below one ulp; the tests compare it with the platform's `atan` and
//! `atan2`.
//!
//! [`atan2_pos`] is the angle of a point `(x, y)` with `y ≥ 0` (the angle of
//! view): the quotient `y / |x|` carries its rounding error as a correction
//! into the polynomial's small terms, so the division adds no error of its
//! own.

/// `atan(c)` in two parts for the reduction points `c = 1/2, 1, 3/2, ∞`
/// (bit patterns, exact).
const ATAN_HI: [f64; 4] = [
    f64::from_bits(0x3FDD_AC67_0561_BB4F),
    f64::from_bits(0x3FE9_21FB_5444_2D18),
    f64::from_bits(0x3FEF_730B_D281_F69B),
    f64::from_bits(0x3FF9_21FB_5444_2D18),
];
const ATAN_LO: [f64; 4] = [
    f64::from_bits(0x3C7A_2B7F_222F_65E2),
    f64::from_bits(0x3C81_A626_3314_5C07),
    f64::from_bits(0x3C70_0788_7AF0_CBBD),
    f64::from_bits(0x3C91_A626_3314_5C07),
];
/// The odd polynomial `atan(r) = r − r (z T(z))`, `z = r²`.
const AT: [f64; 11] = [
    f64::from_bits(0x3FD5_5555_5555_550D),
    f64::from_bits(0xBFC9_9999_9998_EBC4),
    f64::from_bits(0x3FC2_4924_9200_83FF),
    f64::from_bits(0xBFBC_71C6_FE23_1671),
    f64::from_bits(0x3FB7_45CD_C54C_206E),
    f64::from_bits(0xBFB3_B0F2_AF74_9A6D),
    f64::from_bits(0x3FB1_0D66_A0D0_3D51),
    f64::from_bits(0xBFAD_DE2D_52DE_FD9A),
    f64::from_bits(0x3FA9_7B4B_2476_0DEB),
    f64::from_bits(0xBFA2_B444_2C6A_6C2F),
    f64::from_bits(0x3F90_AD3A_E322_DA11),
];

const SIGN: u64 = 1 << 63;

/// `atan(a + c)` for `a ≥ 0` (or NaN) and a correction `c` far below an ulp
/// of `a`, before the sign; `cr` is the correction of the result,
/// `c / (1 + a²)` (d atan / da), given by the caller (`0` for a plain
/// argument).
#[inline(always)]
fn atan_abs(a: f64, cr: f64) -> f64 {
    // The interval of `a` (fdlibm's thresholds 7/16, 11/16, 19/16, 39/16).
    let (i0, i1, i2, i3) = (a < 0.4375, a < 0.6875, a < 1.1875, a < 2.4375);
    let pick = |v: [f64; 5]| {
        if i0 {
            v[0]
        } else if i1 {
            v[1]
        } else if i2 {
            v[2]
        } else if i3 {
            v[3]
        } else {
            v[4]
        }
    };
    // r = a, (2a − 1)/(2 + a), (a − 1)/(a + 1), (a − 1.5)/(1 + 1.5a), −1/a.
    let num = pick([a, 2.0 * a - 1.0, a - 1.0, a - 1.5, -1.0]);
    let den = pick([1.0, 2.0 + a, a + 1.0, 1.0 + 1.5 * a, a]);
    let hi = pick([0.0, ATAN_HI[0], ATAN_HI[1], ATAN_HI[2], ATAN_HI[3]]);
    let lo = pick([0.0, ATAN_LO[0], ATAN_LO[1], ATAN_LO[2], ATAN_LO[3]]);
    let r = num / den;
    let z = r * r;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    // hi − ((r (s1 + s2) − lo − cr) − r): with hi = lo = 0 this is
    // r − (r (s1 + s2) − cr), the unreduced form, exactly.
    hi - (((r * (s1 + s2) - lo) - cr) - r)
}

/// `atan(x)` (radians), within one ulp, without a branch (module docs).
/// NaN gives NaN, `±∞` gives `±π/2`, and `atan(−0) = −0`.
#[inline(always)]
pub(crate) fn atan(x: f64) -> f64 {
    let a = f64::from_bits(x.to_bits() & !SIGN);
    let v = atan_abs(a, 0.0);
    f64::from_bits(v.to_bits() | (x.to_bits() & SIGN))
}

/// Dekker's split of `x` into two halves of 26 bits.
#[inline(always)]
fn split(x: f64) -> (f64, f64) {
    let c = 134_217_729.0 * x; // 2^27 + 1
    let hi = c - (c - x);
    (hi, x - hi)
}

/// The angle `atan2(y, x)` of a point with `y ≥ 0` (radians, in `[0, π]`),
/// without a branch and without the division's rounding (module docs); what
/// the angle of view is. `atan2_pos(0, 0) = 0`; NaN gives NaN, and so does
/// `∞ / ∞`; an infinite `x` or `y` alone gives the limit. Where the exact
/// remainder is out of reach (`|x| ≥ 2⁹⁹⁵`, where Dekker's split overflows,
/// `y < 2⁻⁹⁰⁰`, where its products underflow, or a quotient of `2⁶⁰` or
/// more) the quotient is taken as rounded, within half an ulp.
#[inline(always)]
pub(crate) fn atan2_pos(y: f64, x: f64) -> f64 {
    let ax = f64::from_bits(x.to_bits() & !SIGN);
    let q = y / ax;
    // The division's remainder y − q |x|, exactly (Dekker's product: q |x|
    // = p + e exactly, y − p is exact near y, and the remainder is a
    // float), then the correction c = remainder / |x|.
    let (qh, ql) = split(q);
    let (xh, xl) = split(ax);
    let p = q * ax;
    let e = ((qh * xh - p) + qh * xl + ql * xh) + ql * xl;
    // The correction of the angle, remainder / (|x| (1 + q²)) (d atan / dq
    // = 1 / (1 + q²)), in one division. Beyond 2^60 it is noise next to
    // π/2's own rounding (and ∞/∞ is NaN either way).
    let cr = ((y - p) - e) / (ax + ax * (q * q));
    // 2^60, 2^995 and 2^-900 (the remainder's reach, see above); the
    // selection discards the NaN or infinity the split gives there.
    let exact = (q < (1u64 << 60) as f64)
        & (ax < f64::from_bits(0x7E20_0000_0000_0000))
        & (y >= f64::from_bits(0x07B0_0000_0000_0000));
    let cr = if exact { cr } else { 0.0 };
    let a = atan_abs(q, cr);
    // x < 0: π − a, with π in two parts; x = ±0: a = π/2.
    let pi_hi = 2.0 * ATAN_HI[3];
    let pi_lo = 2.0 * ATAN_LO[3];
    let reflected = pi_hi - (a - pi_lo);
    let v = if x >= 0.0 { a } else { reflected };
    // y = 0 and x = 0 (either sign): q is NaN above; the angle is 0.
    if y == 0.0 && x == 0.0 { 0.0 } else { v }
}

/// The angle between two rays of slopes `s0` and `s1` whose difference is
/// `ds` (`s1 − s0`, given separately when it is known more exactly):
/// `atan2(|ds|, 1 + s0 s1)`, with `1 + s0 s1` rounded once. The angle of
/// view of the filtered evaluation.
#[inline(always)]
pub(crate) fn angle_between(ds: f64, s0: f64, s1: f64) -> f64 {
    use crate::float::Float;
    atan2_pos(f64::from_bits(ds.to_bits() & !SIGN), s0.mul_add_(s1, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulps (of the larger magnitude's spacing) between two
    /// finite floats of one sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// A fixed pseudo-random sequence (SplitMix64).
    fn rng(seed: u64) -> impl FnMut() -> u64 {
        let mut s = seed;
        move || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
    }

    #[test]
    fn special_values() {
        assert!(atan(f64::NAN).is_nan());
        assert_eq!(atan(f64::INFINITY), core::f64::consts::FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -core::f64::consts::FRAC_PI_2);
        assert_eq!(atan(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(atan(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(atan(1.0), core::f64::consts::FRAC_PI_4);
        assert_eq!(atan(5e-324), 5e-324);
        assert_eq!(atan(1e300), core::f64::consts::FRAC_PI_2);
        assert_eq!(atan2_pos(0.0, 0.0), 0.0);
        assert_eq!(atan2_pos(0.0, -0.0), 0.0);
        assert_eq!(atan2_pos(0.0, 1.0), 0.0);
        assert_eq!(atan2_pos(0.0, -1.0), core::f64::consts::PI);
        assert_eq!(atan2_pos(1.0, 0.0), core::f64::consts::FRAC_PI_2);
        assert_eq!(atan2_pos(1.0, 1.0), core::f64::consts::FRAC_PI_4);
        assert!(atan2_pos(f64::NAN, 1.0).is_nan());
        // Where the remainder is out of reach: the limits, never NaN.
        assert_eq!(atan2_pos(1.0, 2e300), libm::atan2(1.0, 2e300));
        assert_eq!(atan2_pos(1.0, 1e308), libm::atan2(1.0, 1e308));
        assert_eq!(atan2_pos(f64::MAX, f64::MAX), core::f64::consts::FRAC_PI_4);
        assert_eq!(
            atan2_pos(f64::MAX, -f64::MAX),
            3.0 * core::f64::consts::FRAC_PI_4
        );
        assert_eq!(atan2_pos(0.0, f64::INFINITY), 0.0);
        assert_eq!(atan2_pos(1.0, f64::INFINITY), 0.0);
        assert_eq!(atan2_pos(1.0, f64::NEG_INFINITY), core::f64::consts::PI);
        assert_eq!(atan2_pos(f64::INFINITY, 1.0), core::f64::consts::FRAC_PI_2);
        assert_eq!(atan2_pos(f64::MAX, 1.0), core::f64::consts::FRAC_PI_2);
        assert!(atan2_pos(f64::INFINITY, f64::INFINITY).is_nan());
        for (y, x) in [
            (1e-310, 1.0),
            (1e-300, 3e-300),
            (5e-324, 1e-320),
            (3e-290, 7e-291),
        ] {
            let (a, b) = (atan2_pos(y, x), libm::atan2(y, x));
            assert!(ulps(a, b) <= 1, "{y:e} {x:e}: {a:e} {b:e}");
        }
        assert!(atan2_pos(1.0, f64::NAN).is_nan());
    }

    /// Equal to the branching algorithm of the `libm` crate (fdlibm's
    /// `atan`) bit for bit: the selection changes nothing.
    #[test]
    fn atan_is_fdlibms_atan() {
        let mut next = rng(7);
        for k in 0..400_000 {
            // Every binade from 2^-40 to 2^40, and the interval edges.
            let x = match k % 4 {
                0 => f64::from_bits(next()),
                _ => {
                    let m = (next() >> 11) as f64 / (1u64 << 53) as f64;
                    let e = (next() % 81) as i32 - 40;
                    (if next() & 1 == 0 { 1.0 } else { -1.0 }) * (1.0 + m) * 2f64.powi(e)
                }
            };
            let (a, b) = (atan(x), libm::atan(x));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{x:e}: {a:e} {b:e}"
            );
        }
        for x in [
            0.4375,
            0.6875,
            1.1875,
            2.4375,
            2f64.powi(66),
            2f64.powi(-27),
        ] {
            for y in [
                f64::from_bits(x.to_bits() - 1),
                x,
                f64::from_bits(x.to_bits() + 1),
            ] {
                assert_eq!(atan(y).to_bits(), libm::atan(y).to_bits(), "{y:e}");
                assert_eq!(atan(-y).to_bits(), libm::atan(-y).to_bits(), "{y:e}");
            }
        }
    }

    /// Within one ulp of the platform's arc tangents (correctly rounded in
    /// almost every case), over slopes and angles of view of every size.
    #[cfg(feature = "std")]
    #[test]
    fn within_one_ulp_of_the_platform() {
        let mut next = rng(11);
        let mut worst = (0, 0);
        let mut diff = (0u32, 0u32, 0u32);
        for _ in 0..400_000 {
            let m = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = (next() % 61) as i32 - 30;
            let x = (1.0 + m) * 2f64.powi(e);
            worst.0 = worst.0.max(ulps(atan(x), x.atan()));
            diff.0 += u32::from(atan(x) != x.atan());
            // Two slopes of a camera: y = |s1 − s0|, x = 1 + s0 s1.
            let s0 = 4.0 * ((next() >> 11) as f64 / (1u64 << 53) as f64) - 2.0;
            let s1 = s0
                + ((next() >> 11) as f64 / (1u64 << 53) as f64)
                    * 2f64.powi(-((next() % 30) as i32));
            let (y, x) = ((s1 - s0).abs(), s0.mul_add(s1, 1.0));
            worst.1 = worst.1.max(ulps(atan2_pos(y, x), y.atan2(x)));
            diff.1 += u32::from(atan2_pos(y, x) != y.atan2(x));
            diff.2 += u32::from(atan(y / x) != y.atan2(x));
        }
        assert!(worst.0 <= 1 && worst.1 <= 1, "{worst:?}");
        // They differ in about 1 % of the arguments (0.75 % and 0.3 % on
        // 2026-12-23); the plain atan(y / x) differs in 21 % of them.
        assert!(diff.0 < 8000 && diff.1 < 8000, "{diff:?}");
        assert!(diff.2 > 40_000, "{diff:?}");
    }
}
