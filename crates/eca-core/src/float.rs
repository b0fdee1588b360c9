//! Float functions that work with and without `std`.
//!
//! `core` lacks `sqrt`, `atan` and friends; with the `std` feature they come
//! from the standard library, otherwise from `libm`. The sealed [`Float`]
//! trait keeps call sites reading `x.atan()` in both builds.

#[cfg(all(not(feature = "std"), not(feature = "libm")))]
compile_error!("eca-core needs either the `std` or the `libm` feature for float functions");

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for f32 {}
}

/// Float functions used by the core, from `std` or `libm`.
///
/// Sealed: implemented for `f64` and `f32` only.
pub trait Float: sealed::Sealed + Copy {
    /// Absolute value.
    fn abs_(self) -> Self;
    /// Arc tangent, in radians.
    fn atan_(self) -> Self;
    /// Four-quadrant arc tangent of `self / x`, in radians.
    fn atan2_(self, x: Self) -> Self;
    /// Fused multiply-add `self * a + b` with a single rounding.
    fn mul_add_(self, a: Self, b: Self) -> Self;
    /// Largest integer not greater than `self`.
    fn floor_(self) -> Self;
    /// Square root.
    fn sqrt_(self) -> Self;
    /// Sine (radians).
    fn sin_(self) -> Self;
    /// Cosine (radians).
    fn cos_(self) -> Self;
    /// Tangent (radians).
    fn tan_(self) -> Self;
}

macro_rules! impl_float {
    ($t:ty, $abs:ident, $atan:ident, $atan2:ident, $fma:ident, $floor:ident, $sqrt:ident, $sin:ident, $cos:ident, $tan:ident) => {
        impl Float for $t {
            #[inline]
            fn abs_(self) -> Self {
                // Clearing the sign bit works everywhere, with or without std.
                <$t>::from_bits(self.to_bits() & !(1 << (<$t>::BITS_MINUS_ONE)))
            }
            #[inline]
            fn atan_(self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.atan()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$atan(self)
                }
            }
            #[inline]
            fn atan2_(self, x: Self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.atan2(x)
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$atan2(self, x)
                }
            }
            #[inline]
            fn mul_add_(self, a: Self, b: Self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.mul_add(a, b)
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$fma(self, a, b)
                }
            }
            #[inline]
            fn floor_(self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.floor()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$floor(self)
                }
            }
            #[inline]
            fn sqrt_(self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.sqrt()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$sqrt(self)
                }
            }
            #[inline]
            fn sin_(self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.sin()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$sin(self)
                }
            }
            #[inline]
            fn tan_(self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.tan()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$tan(self)
                }
            }
            #[inline]
            fn cos_(self) -> Self {
                #[cfg(feature = "std")]
                {
                    self.cos()
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$cos(self)
                }
            }
        }
    };
}

trait BitsMinusOne {
    const BITS_MINUS_ONE: u32;
}
impl BitsMinusOne for f64 {
    const BITS_MINUS_ONE: u32 = 63;
}
impl BitsMinusOne for f32 {
    const BITS_MINUS_ONE: u32 = 31;
}

impl_float!(f64, fabs, atan, atan2, fma, floor, sqrt, sin, cos, tan);
impl_float!(
    f32, fabsf, atanf, atan2f, fmaf, floorf, sqrtf, sinf, cosf, tanf
);

#[cfg(test)]
mod tests {
    use super::Float;

    #[test]
    fn functions_match_expectations() {
        assert_eq!((-2.5f64).abs_(), 2.5);
        assert_eq!((-0.0f64).abs_().to_bits(), 0.0f64.to_bits());
        assert_eq!(1.0f64.atan_(), core::f64::consts::FRAC_PI_4);
        assert_eq!(0.0f64.atan2_(-1.0), core::f64::consts::PI);
        assert_eq!(2.0f64.mul_add_(3.0, 1.0), 7.0);
        assert_eq!((-1.5f64).floor_(), -2.0);
        assert_eq!(9.0f32.sqrt_(), 3.0);
    }
}
