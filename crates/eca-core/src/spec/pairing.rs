//! Straight-behind pairing of pixels with micro-lenses (docs/model.md),
//! decided exactly on the binary values of the inputs.
//!
//! Pixel `v` belongs to lens `t` when `x_t - d_p/2 ≤ x_v < x_t + d_p/2`. Both
//! comparisons are signs of sums of products of inputs; they are evaluated
//! with an exact expansion, so a pixel centre that lies exactly on a lens edge
//! goes to the lens on its right, as the half-open rule says, whatever the
//! rounding of `x_v` and `x_t` would suggest.

use core::cmp::Ordering;

use crate::float::Float;
use crate::numeric::{TermList, floor_i64, push_prod};
use crate::spec::Camera;

/// Sign of `x_v - (x_t + s·d_p/2)` for integers `v`, `t` (any, even outside
/// the sensor or the array) and `s = ±1`, exactly.
fn edge_sign(c: &Camera, v: i64, t: i64, s: f64) -> Ordering {
    let a = v as f64 - (c.pixels() as f64 - 1.0) * 0.5;
    let k = t as f64 - (c.lenses() as f64 - 1.0) * 0.5 + 0.5 * s;
    let mut terms = TermList::new();
    push_prod(&mut terms, c.pixel_pitch(), a);
    terms.push(-c.shift());
    push_prod(&mut terms, -c.mla_pitch(), k);
    terms.sign()
}

/// Whether pixel `v` lies at or after the lower edge of lens `t`.
fn after_lower_edge(c: &Camera, v: i64, t: i64) -> bool {
    edge_sign(c, v, t, -1.0) != Ordering::Less
}

/// Whether pixel `v` lies strictly before the upper edge of lens `t`.
fn before_upper_edge(c: &Camera, v: i64, t: i64) -> bool {
    edge_sign(c, v, t, 1.0) == Ordering::Less
}

/// The lens of the (unbounded) array whose cell contains pixel `v`'s centre;
/// may be outside `0..n_p`.
pub(crate) fn cell_of_pixel(c: &Camera, v: i64) -> i64 {
    let xv = c.pixel_pitch() * (v as f64 - (c.pixels() as f64 - 1.0) * 0.5);
    let u = (xv - c.shift()) / c.mla_pitch() + c.lenses() as f64 * 0.5;
    let mut t = u.floor_() as i64;
    let scale = u.abs_()
        + c.lenses() as f64
        + (xv / c.mla_pitch()).abs_()
        + (c.shift() / c.mla_pitch()).abs_();
    if !near_integer(u, scale) {
        return t;
    }
    // The estimate is off by at most one near an edge; fix it exactly.
    for _ in 0..4 {
        if !after_lower_edge(c, v, t) {
            t -= 1;
        } else if !before_upper_edge(c, v, t) {
            t += 1;
        } else {
            break;
        }
    }
    t
}

/// The lens of pixel `v`, or `None` when the pixel is behind no lens.
pub(crate) fn lens_of_pixel(c: &Camera, v: u32) -> Option<u32> {
    let t = cell_of_pixel(c, v as i64);
    if (0..c.lenses() as i64).contains(&t) {
        Some(t as u32)
    } else {
        None
    }
}

/// First and last lens that have at least one paired pixel. Because
/// `d_p ≥ d_s` (validated), every lens between them has one too.
pub(crate) fn paired_lens_range(c: &Camera) -> Option<(u32, u32)> {
    let first = cell_of_pixel(c, 0).max(0);
    let last = cell_of_pixel(c, c.pixels() as i64 - 1).min(c.lenses() as i64 - 1);
    if first <= last {
        Some((first as u32, last as u32))
    } else {
        None
    }
}

/// `u` is within rounding distance of an integer: the fast answer cannot be
/// trusted and the exact predicate decides.
#[inline]
fn near_integer(u: f64, scale: f64) -> bool {
    // The estimate carries a few roundings of quantities of size `scale`;
    // 64 ulps of margin is ample and still leaves the exact path rare.
    let nearest = if u.abs_() < 4.0e15 {
        floor_i64(u + 0.5) as f64
    } else {
        (u + 0.5).floor_()
    };
    (u - nearest).abs_() <= 64.0 * f64::EPSILON * scale
}

/// The pixels paired with lens `t` (inclusive range), or `None` if none.
///
/// Pixel `v` is at or after the lower edge iff `v ≥ u_lo` with
/// `u_lo = (x_t - d_p/2)/d_s + (n_s-1)/2`, and before the upper edge iff
/// `v < u_hi`. The `f64` estimate is used when it is far from an integer;
/// otherwise exact predicates decide.
pub(crate) fn pixel_range_of_lens(c: &Camera, t: u32) -> Option<(u32, u32)> {
    let t = t as i64;
    let n = c.pixels() as i64;
    let c_s = (n as f64 - 1.0) * 0.5;
    let x_t = c.lens_centre_i(t);
    let half = 0.5 * c.mla_pitch() / c.pixel_pitch();
    let centre = x_t / c.pixel_pitch() + c_s;
    let scale = centre.abs_() + c_s + half + (x_t / c.pixel_pitch()).abs_();
    let u_lo = centre - half;
    let u_hi = centre + half;
    let lo = if near_integer(u_lo, scale) {
        let mut lo = floor_i64(u_lo);
        for _ in 0..4 {
            if !after_lower_edge(c, lo, t) {
                lo += 1;
            } else if after_lower_edge(c, lo - 1, t) {
                lo -= 1;
            } else {
                break;
            }
        }
        lo
    } else {
        floor_i64(u_lo) + 1
    };
    let hi = if near_integer(u_hi, scale) {
        let mut hi = floor_i64(u_hi);
        for _ in 0..4 {
            if !before_upper_edge(c, hi, t) {
                hi -= 1;
            } else if before_upper_edge(c, hi + 1, t) {
                hi += 1;
            } else {
                break;
            }
        }
        hi
    } else {
        floor_i64(u_hi)
    };
    let lo = lo.max(0);
    let hi = hi.min(n - 1);
    if lo <= hi {
        Some((lo as u32, hi as u32))
    } else {
        None
    }
}

impl Camera {
    /// Centre of lens `t` for any integer `t` (possibly outside the array).
    #[inline]
    pub(crate) fn lens_centre_i(&self, t: i64) -> f64 {
        let k = t as f64 - (self.lenses() as f64 - 1.0) * 0.5;
        self.mla_pitch().mul_add_(k, self.shift())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::CameraSpec;

    #[test]
    fn table_i_has_fifteen_pixels_per_lens() {
        let c = CameraSpec::table_i_focused().validate().unwrap();
        assert_eq!(paired_lens_range(&c), Some((0, 272)));
        for t in 0..273 {
            let (lo, hi) = pixel_range_of_lens(&c, t).unwrap();
            assert_eq!((lo, hi), (15 * t, 15 * t + 14));
        }
        for v in 0..4095 {
            assert_eq!(lens_of_pixel(&c, v), Some(v / 15));
        }
    }

    #[test]
    fn ties_go_right() {
        // Dyadic values: d_s = 1, d_p = 2, n_s = 4, n_p = 2, t_p = 0.5.
        // Pixel centres -1.5, -0.5, 0.5, 1.5; lens cells [-1.5, 0.5), [0.5, 2.5).
        let mut s = CameraSpec::table_i_focused();
        s.sensor.pixel_pitch = 1.0;
        s.sensor.pixels = 4;
        s.mla.pitch = 2.0;
        s.mla.lenses = 2;
        s.mla.shift = 0.5;
        let c = s.validate().unwrap();
        assert_eq!(lens_of_pixel(&c, 0), Some(0));
        assert_eq!(lens_of_pixel(&c, 1), Some(0));
        assert_eq!(lens_of_pixel(&c, 2), Some(1));
        assert_eq!(lens_of_pixel(&c, 3), Some(1));
        assert_eq!(pixel_range_of_lens(&c, 0), Some((0, 1)));
        assert_eq!(pixel_range_of_lens(&c, 1), Some((2, 3)));
    }

    /// The fast path agrees with the exact predicates everywhere, including
    /// pixel centres exactly on lens edges.
    #[test]
    fn fast_pairing_equals_exact_pairing() {
        let mut specs = alloc::vec::Vec::new();
        for (ds, dp, shift, ns, np) in [
            (0.009, 0.135, 0.0, 4095, 273),
            (0.009, 0.135, 0.0045, 4095, 273),
            (0.009, 0.135, -0.02, 4095, 273),
            (1.0 / 64.0, 0.25, 1.0 / 128.0, 256, 16),
            (1.0 / 64.0, 0.25, 0.0, 255, 17),
            (0.0014, 0.014, 0.0007, 3280, 328),
            (0.001, 0.0137, 0.0003, 5000, 400),
        ] {
            let mut s = CameraSpec::table_i_focused();
            s.sensor.pixel_pitch = ds;
            s.mla.pitch = dp;
            s.mla.shift = shift;
            s.sensor.pixels = ns;
            s.mla.lenses = np;
            specs.push(s);
        }
        for s in specs {
            let c = s.validate().unwrap();
            for t in 0..c.lenses() {
                // Only pixels near the lens can belong to it.
                let centre = c.lens_centre(t) / c.pixel_pitch() + (c.pixels() as f64 - 1.0) * 0.5;
                let reach = 2.0 * c.mla_pitch() / c.pixel_pitch() + 2.0;
                let from = (centre - reach).max(0.0) as u32;
                let to = ((centre + reach).max(0.0) as u32).min(c.pixels());
                let exact: alloc::vec::Vec<u32> = (from..to)
                    .filter(|&v| {
                        after_lower_edge(&c, v as i64, t as i64)
                            && before_upper_edge(&c, v as i64, t as i64)
                    })
                    .collect();
                let expect = exact.first().map(|&lo| (lo, *exact.last().unwrap()));
                assert_eq!(pixel_range_of_lens(&c, t), expect, "lens {t}");
                for &v in &exact {
                    assert_eq!(lens_of_pixel(&c, v), Some(t));
                }
            }
        }
    }
}
