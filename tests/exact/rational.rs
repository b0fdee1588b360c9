//! Exact rationals: construction from `f64`, correctly rounded conversion
//! back, and ulp distances.

use num_bigint::{BigInt, BigUint};
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// The exact rationals.
pub type Q = BigRational;

/// The exact value of a finite `f64`.
pub fn q(x: f64) -> Q {
    BigRational::from_float(x).unwrap_or_else(|| panic!("non-finite input {x}"))
}

/// The integer `i` as a rational.
pub fn qi(i: i64) -> Q {
    BigRational::from_integer(BigInt::from(i))
}

/// The rational `n / d`.
pub fn qr(n: i64, d: i64) -> Q {
    BigRational::new(BigInt::from(n), BigInt::from(d))
}

/// `⌊x⌋` as an `i64`.
pub fn floor_i64(x: &Q) -> i64 {
    x.floor()
        .to_integer()
        .to_i64()
        .unwrap_or_else(|| panic!("floor out of i64 range"))
}

/// `⌈x⌉` as an `i64`.
pub fn ceil_i64(x: &Q) -> i64 {
    x.ceil()
        .to_integer()
        .to_i64()
        .unwrap_or_else(|| panic!("ceil out of i64 range"))
}

/// `|x|`.
pub fn abs(x: &Q) -> Q {
    x.abs()
}

/// The `f64` nearest to `x`, ties to even (IEEE round-to-nearest), with
/// overflow to `±inf` and gradual underflow. Written here rather than taken
/// from `num` so that the rounding is known; checked against the definition
/// (and against `num`) in `exact_vs_core::conversion_is_correctly_rounded`.
pub fn to_f64(x: &Q) -> f64 {
    if x.is_zero() {
        return 0.0;
    }
    let neg = x.is_negative();
    let n: BigUint = x.numer().abs().to_biguint().unwrap_or_default();
    let d: BigUint = x.denom().abs().to_biguint().unwrap_or_default();
    // n/d lies in [2^(e-1), 2^(e+1)).
    let e = n.bits() as i64 - d.bits() as i64;
    // Scale so that the integer quotient has 55 or 56 bits.
    let s = 55 - e;
    let (num, den) = if s >= 0 {
        (n << (s as u64), d)
    } else {
        (n, d << ((-s) as u64))
    };
    let qt: BigUint = &num / &den;
    let sticky = !(&num % &den).is_zero();
    let k = qt.bits() as i64;
    // Weight of the last kept bit: 53 significant bits, or 2^-1074 when the
    // result is subnormal.
    let lsb_exp = (k - 1 - s - 52).max(-1074);
    let drop = (lsb_exp + s) as u64; // >= k - 53 >= 2
    let mut mant: BigUint = &qt >> drop;
    let rem: BigUint = &qt - (&mant << drop);
    let half: BigUint = BigUint::one() << (drop - 1);
    let round_up = match rem.cmp(&half) {
        core::cmp::Ordering::Greater => true,
        core::cmp::Ordering::Less => false,
        core::cmp::Ordering::Equal => sticky || mant.bit(0),
    };
    if round_up {
        mant += 1u32;
    }
    // mant ≤ 2^53. The bit pattern ((lsb_exp + 1074) << 52) + mant is the
    // value mant · 2^lsb_exp for normal and subnormal results alike (a carry
    // into bit 53 bumps the exponent field, as it should).
    let mant = mant.to_u64().unwrap_or(u64::MAX);
    let biased = (lsb_exp + 1074) as u64;
    let bits = if biased >= 2047 {
        f64::INFINITY.to_bits()
    } else {
        (biased << 52)
            .checked_add(mant)
            .unwrap_or(f64::INFINITY.to_bits())
            .min(f64::INFINITY.to_bits())
    };
    let v = f64::from_bits(bits);
    if neg { -v } else { v }
}

/// Position of `x` on the line of all `f64` ordered by value: consecutive
/// floats differ by one, `0.0` and `-0.0` coincide.
fn ordinal(x: f64) -> i128 {
    let b = x.to_bits();
    let mag = (b & !(1u64 << 63)) as i128;
    if b >> 63 == 1 { -mag } else { mag }
}

/// Distance in ulps between two non-NaN `f64` (`0 == -0`; two infinities of
/// the same sign are 0 apart).
pub fn ulps(a: f64, b: f64) -> u64 {
    assert!(!a.is_nan() && !b.is_nan(), "NaN in an ulp comparison");
    let d = (ordinal(a) - ordinal(b)).unsigned_abs();
    d.min(u64::MAX as u128) as u64
}

/// Relative difference `|a - b| / max(|b|, floor)`, `0` when equal
/// (infinities of the same sign included), `inf` for mismatched infinities.
pub fn rel_err(got: f64, exact: f64, floor: f64) -> f64 {
    if got == exact {
        return 0.0;
    }
    if got.is_infinite() || exact.is_infinite() {
        return f64::INFINITY;
    }
    (got - exact).abs() / exact.abs().max(floor)
}
