//! Ray-traced estimates of the virtual-camera properties.
//!
//! The estimate works the way one would work from measured rays (paper
//! Sec. VI): trace `n` rays of a virtual camera through the optical train,
//! then recover its properties from the traced rays alone.
//!
//! * A ray is the line through two of its points. The imaging matrices map
//!   points, and a collineation maps lines to lines, so the object-space ray
//!   is the line through the images of two sensor-space points (homogeneous:
//!   points at infinity are traced like any other).
//! * **Centre**: the least-squares intersection of the `n` chief rays of the
//!   camera (through its shared aperture's centre, from `n` points spread
//!   evenly over its pixel extent); at infinity when the rays are parallel
//!   to working precision.
//! * **View direction**: slope of the ray from the centre of the extent.
//! * **Angle of view**: the angle between the two outermost sampled rays,
//!   so it converges to the exact value as `1/n` (the samples sit half a
//!   step inside the extent's edges).
//! * **Sensor plane**: the least-squares intersection of `n` rays from the
//!   centre of the extent through points spread over the shared aperture.
//!
//! The depth of field is not estimated. This is a reference for the accuracy
//! report (`docs/accuracy.md`); use [`Eca::camera`] for results.
//!
//! ```
//! use eca_core::{CameraSpec, Eca};
//! use eca_core::raytrace;
//!
//! let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
//! let exact = eca.camera(10).unwrap();
//! let traced = raytrace::camera(&eca, 10, 1001).unwrap();
//! assert!((traced.view_direction - exact.view_direction).abs() < 1e-12);
//! assert!((traced.angle_of_view - exact.angle_of_view).abs() < 1e-2 * exact.angle_of_view);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use crate::eca::{Eca, Layout};
use crate::float::Float;
use crate::homogeneous::HPoint;
use crate::optics::Transform;
use crate::properties::angle_between;

/// The ray-traced estimate of one virtual camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayTracedCamera {
    /// Estimated centre (homogeneous; at infinity when the traced chief rays
    /// are parallel).
    pub centre: HPoint,
    /// Estimated virtual-sensor point at the centre of the extent
    /// (homogeneous).
    pub sensor: HPoint,
    /// View direction (rad).
    pub view_direction: f64,
    /// Angle of view (rad).
    pub angle_of_view: f64,
    /// Number of rays traced for the centre (and again for the sensor).
    pub rays: u32,
}

/// A line `a x + b z + c w = 0` through two homogeneous points.
#[inline]
pub(crate) fn line(p: HPoint, q: HPoint) -> [f64; 3] {
    [
        p.z * q.w - p.w * q.z,
        p.w * q.x - p.x * q.w,
        p.x * q.z - p.z * q.x,
    ]
}

/// Slope `dx/dz` of a line (`None` for a line perpendicular to the axis).
#[inline]
pub(crate) fn slope(l: [f64; 3]) -> Option<f64> {
    // a x + b z = -c: direction (dx, dz) = (b, -a).
    (l[0] != 0.0).then(|| -l[1] / l[0])
}

/// Least-squares intersection of lines (each normalised so that its
/// residual is a distance): the point minimising the sum of squared
/// distances, or the common direction (a point at infinity) when the normal
/// equations are singular to working precision.
pub(crate) fn intersect(lines: impl Iterator<Item = [f64; 3]>) -> HPoint {
    let (mut saa, mut sab, mut sbb, mut sac, mut sbc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut da, mut db) = (0.0, 0.0);
    for l in lines {
        let n = (l[0] * l[0] + l[1] * l[1]).sqrt_();
        if n == 0.0 {
            continue;
        }
        let (a, b, c) = (l[0] / n, l[1] / n, l[2] / n);
        // Orient the normals alike before summing the directions.
        let (a, b, c) = if a < 0.0 { (-a, -b, -c) } else { (a, b, c) };
        saa += a * a;
        sab += a * b;
        sbb += b * b;
        sac += a * c;
        sbc += b * c;
        da += b;
        db -= a;
    }
    let det = saa * sbb - sab * sab;
    let scale = saa + sbb;
    if det.abs_() <= 1e-14 * scale * scale {
        // Parallel rays: the centre is their common direction.
        return HPoint::direction(da, db);
    }
    // [saa sab; sab sbb] (x, z) = -(sac, sbc)
    HPoint::from_cartesian(
        (-sac * sbb + sbc * sab) / det,
        (-sbc * saa + sac * sab) / det,
    )
}

/// Evenly spread sample `k` of `n` in `[lo, hi]`, half a step from each end.
#[inline]
pub(crate) fn sample(lo: f64, hi: f64, k: u32, n: u32) -> f64 {
    lo + (hi - lo) * ((k as f64 + 0.5) / n as f64)
}

/// The estimate from the traced centre and sensor point and the slopes of
/// the middle and the two outermost chief rays.
fn estimate(
    centre: HPoint,
    sensor: HPoint,
    s_mid: f64,
    s0: f64,
    s1: f64,
    n: u32,
) -> RayTracedCamera {
    RayTracedCamera {
        centre,
        sensor,
        view_direction: s_mid.atan_(),
        angle_of_view: angle_between(s1 - s0, s0, s1),
        rays: n,
    }
}

/// Camera `index` of `eca` estimated from `rays` traced rays (at least 2;
/// fewer are taken as 2). `None` for an index out of range.
pub fn camera(eca: &Eca, index: usize, rays: u32) -> Option<RayTracedCamera> {
    let n = rays.max(2);
    let c = eca.sensor_side().camera();
    let main = eca.main_matrix();
    let b = c.sensor_distance();
    let (ds, dp) = (c.pixel_pitch(), c.mla_pitch());
    match eca.layout(index)? {
        Layout::MicroLens { t, v_lo, v_hi } => {
            let full: Transform = main.then_after(eca.dmu_matrix(t));
            let x_t = c.lens_centre(t);
            let lens = main.apply(HPoint::from_cartesian(x_t, 0.0));
            let lo = c.pixel_centre(v_lo) - 0.5 * ds;
            let hi = c.pixel_centre(v_hi) + 0.5 * ds;
            let chief = |x: f64| line(full.apply(HPoint::from_cartesian(x, -b)), lens);
            let centre = intersect((0..n).map(|k| chief(sample(lo, hi, k, n))));
            let mid = full.apply(HPoint::from_cartesian(0.5 * (lo + hi), -b));
            let sensor = intersect((0..n).map(|k| {
                let x = sample(x_t - 0.5 * dp, x_t + 0.5 * dp, k, n);
                line(mid, main.apply(HPoint::from_cartesian(x, 0.0)))
            }));
            let s_mid = slope(line(mid, lens)).unwrap_or(0.0);
            let s0 = slope(chief(sample(lo, hi, 0, n))).unwrap_or(0.0);
            let s1 = slope(chief(sample(lo, hi, n - 1, n))).unwrap_or(0.0);
            Some(estimate(centre, sensor, s_mid, s0, s1, n))
        }
        Layout::PixelOffset { j, m, t_lo, t_hi } => {
            // Every element (t, m t + j) sends its chief rays with the same
            // slope o / b between the MLA and the main lens.
            let v = (m * t_lo as i64 + j) as u32;
            let o = c.lens_centre(t_lo) - c.pixel_centre(v);
            let dir = main.apply(HPoint::direction(o, b));
            let lo = c.lens_centre(t_lo) - 0.5 * dp;
            let hi = c.lens_centre(t_hi) + 0.5 * dp;
            let chief = |x: f64| line(main.apply(HPoint::from_cartesian(x, 0.0)), dir);
            let centre = intersect((0..n).map(|k| chief(sample(lo, hi, k, n))));
            let x_mid = 0.5 * (lo + hi);
            let mid = main.apply(HPoint::from_cartesian(x_mid, 0.0));
            // Rays from the lens-plane point x_mid over one pixel's spread of
            // slopes: they meet at its image, on the sensor plane (P_W).
            let sensor = intersect((0..n).map(|k| {
                let u = sample(o - 0.5 * ds, o + 0.5 * ds, k, n);
                line(mid, main.apply(HPoint::direction(u, b)))
            }));
            let s_mid = slope(chief(x_mid)).unwrap_or(0.0);
            let s0 = slope(chief(sample(lo, hi, 0, n))).unwrap_or(0.0);
            let s1 = slope(chief(sample(lo, hi, n - 1, n))).unwrap_or(0.0);
            Some(estimate(centre, sensor, s_mid, s0, s1, n))
        }
    }
}
