//! Straight-behind pairing of pixels with micro-lenses (DESIGN.md §3),
//! decided exactly on the binary values of the inputs.
//!
//! Pixel `v` belongs to lens `t` when `x_t - d_p/2 ≤ x_v < x_t + d_p/2`. Both
//! comparisons are signs of sums of products of inputs; they are evaluated
//! with an exact expansion, so a pixel centre that lies exactly on a lens edge
//! goes to the lens on its right, as the half-open rule says, whatever the
//! rounding of `x_v` and `x_t` would suggest.

use core::cmp::Ordering;

use crate::float::Float;
use crate::numeric::{TermList, push_prod};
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

/// The pixels paired with lens `t` (inclusive range), or `None` if none.
pub(crate) fn pixel_range_of_lens(c: &Camera, t: u32) -> Option<(u32, u32)> {
    let t = t as i64;
    let n = c.pixels() as i64;
    // First pixel at or after the lower edge.
    let lower = c.lens_centre_i(t) - 0.5 * c.mla_pitch();
    let mut lo = ((lower / c.pixel_pitch()) + (n as f64 - 1.0) * 0.5).floor_() as i64;
    for _ in 0..4 {
        if !after_lower_edge(c, lo, t) {
            lo += 1;
        } else if after_lower_edge(c, lo - 1, t) {
            lo -= 1;
        } else {
            break;
        }
    }
    // Last pixel before the upper edge.
    let upper = c.lens_centre_i(t) + 0.5 * c.mla_pitch();
    let mut hi = ((upper / c.pixel_pitch()) + (n as f64 - 1.0) * 0.5).floor_() as i64;
    for _ in 0..4 {
        if !before_upper_edge(c, hi, t) {
            hi -= 1;
        } else if before_upper_edge(c, hi + 1, t) {
            hi += 1;
        } else {
            break;
        }
    }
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
}
