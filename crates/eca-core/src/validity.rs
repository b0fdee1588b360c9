//! How far the first-order model holds for a real main lens
//! (docs/validity.md): each virtual camera's chief rays traced through the
//! real surfaces of the lens prescription instead of its paraxial matrix.
//!
//! A virtual camera of the section model is a bundle of chief rays between
//! the micro-lens array and the main lens: per micro-lens, the rays from
//! its paired pixels through the lens centre; per pixel offset (afocal
//! Q_W cameras), the parallel rays of one offset from the lens centres.
//! The first-order model maps them through the thick lens, where they meet
//! at the camera's centre. Here `rays` of them, spread evenly over the
//! camera's extent as in [`crate::raytrace`], are traced through the real
//! surfaces ([`crate::prescription::Prescription::trace_to_object`]: exact sphere intersections,
//! Snell's law, the clear semi-diameters vignetting). From the rays that
//! reach object space:
//!
//! * **real centre**: their least-squares intersection;
//! * **real view direction**: the middle ray's slope (of the ray nearest
//!   the middle of the extent, when it is vignetted);
//! * **real angle of view**: the angle between the two outermost rays that
//!   get through;
//! * **spread**: the root mean square distance of the rays from the
//!   first-order centre (0 when the first-order model holds), and the
//!   distance between the real and the first-order centres.
//!
//! ```
//! use eca_core::{CameraSpec, Eca};
//! use eca_core::prescription::{PrescriptionSpec, Prescription, Surface};
//! use eca_core::spec::MainLensSpec;
//!
//! // The Table I focused camera behind a biconvex singlet.
//! let lens = Prescription::new(
//!     vec![
//!         Surface { radius: 80.0, thickness: 5.0, index: 1.5, semi_diameter: 20.0, stop: true },
//!         Surface { radius: -80.0, thickness: 0.0, index: 1.0, semi_diameter: 20.0, stop: false },
//!     ],
//!     None,
//! )?;
//! let mut spec = CameraSpec::table_i_focused();
//! let mut m = MainLensSpec::thick(0.0, 0.0, 0.0, 100.0);
//! m.prescription = Some(PrescriptionSpec::of(&lens));
//! spec.main_lens = Some(m);
//! let eca = Eca::new(&spec.validate()?);
//! let v = eca_core::validity::camera(&eca, 136, 101).expect("a camera");
//! // The camera on the axis: every ray gets through, its view direction is
//! // the axis; the singlet's spherical aberration moves its centre.
//! assert_eq!(v.traced, 101);
//! assert_eq!(v.real_view_direction, Some(0.0));
//! assert!(v.centre_deviation.unwrap() > 1.0 && v.spread.unwrap() > 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use alloc::vec::Vec;

use crate::eca::{Eca, Layout};
use crate::float::Float;
use crate::homogeneous::HPoint;
use crate::prescription::Traced;
use crate::properties::angle_between;
use crate::raytrace::{intersect, line, sample, slope};

/// One virtual camera's real rays against its first-order model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraValidity {
    /// Rays traced.
    pub rays: u32,
    /// Rays that reached object space (the others were vignetted, missed a
    /// surface or were totally reflected).
    pub traced: u32,
    /// The least-squares intersection of the traced rays (homogeneous; at
    /// infinity when they are parallel); `None` with fewer than two.
    pub real_centre: Option<HPoint>,
    /// Slope angle of the middle traced ray (rad).
    pub real_view_direction: Option<f64>,
    /// Angle between the outermost traced rays (rad).
    pub real_angle_of_view: Option<f64>,
    /// Root mean square distance of the traced rays from the first-order
    /// centre (mm); `None` for a centre at infinity or no traced ray.
    pub spread: Option<f64>,
    /// Distance between the real and the first-order centres (mm), both
    /// finite.
    pub centre_deviation: Option<f64>,
}

/// One chief ray of a camera as traced through the real lens, for drawing.
#[derive(Clone, Debug, PartialEq)]
pub struct RayPath {
    /// Where it leaves the micro-lens array (`(x, z)`, `z = 0`).
    pub start: (f64, f64),
    /// Where it meets each surface it reaches, in the order met.
    pub hits: Vec<(f64, f64)>,
    /// Its fate: in object space (with its direction) or lost.
    pub traced: Traced,
}

/// The z of the lens's last vertex as the camera places it.
fn last_vertex(eca: &Eca) -> Option<f64> {
    let anchor = eca.sensor_side().camera().main_lens()?.anchor?;
    Some(match anchor.vertex {
        crate::options::LensVertex::Last => anchor.vertex_position,
        crate::options::LensVertex::First => anchor.vertex_position - anchor.first_order.length,
    })
}

/// The paths of `rays` chief rays of camera `index` (as [`camera`] traces
/// them) through the main lens's prescription; `None` as for [`camera`].
pub fn camera_rays(eca: &Eca, index: usize, rays: u32) -> Option<Vec<RayPath>> {
    let lens = eca.camera_spec().prescription()?;
    let last = last_vertex(eca)?;
    let rays = image_rays(eca, index, rays.max(2))?;
    Some(
        rays.into_iter()
            .map(|(p, d)| {
                let mut hits = Vec::new();
                let traced = lens.trace_with_path(last, p, d, &mut hits);
                RayPath {
                    start: p,
                    hits,
                    traced,
                }
            })
            .collect(),
    )
}

/// An image-space ray: a point `(x, z)` and a direction `(dx, dz)`.
type ImageRay = ((f64, f64), (f64, f64));

/// The image-space chief rays of camera `index`: a point on the MLA plane
/// and a direction toward the main lens.
fn image_rays(eca: &Eca, index: usize, n: u32) -> Option<Vec<ImageRay>> {
    let c = eca.sensor_side().camera();
    let b = c.sensor_distance();
    let (ds, dp) = (c.pixel_pitch(), c.mla_pitch());
    Some(match eca.layout(index)? {
        Layout::MicroLens { t, v_lo, v_hi } => {
            let x_t = c.lens_centre(t);
            let lo = c.pixel_centre(v_lo) - 0.5 * ds;
            let hi = c.pixel_centre(v_hi) + 0.5 * ds;
            (0..n)
                .map(|k| ((x_t, 0.0), (x_t - sample(lo, hi, k, n), b)))
                .collect()
        }
        Layout::PixelOffset { j, m, t_lo, t_hi } => {
            let v = (m * t_lo as i64 + j) as u32;
            let o = c.lens_centre(t_lo) - c.pixel_centre(v);
            let lo = c.lens_centre(t_lo) - 0.5 * dp;
            let hi = c.lens_centre(t_hi) + 0.5 * dp;
            (0..n)
                .map(|k| ((sample(lo, hi, k, n), 0.0), (o, b)))
                .collect()
        }
    })
}

/// Camera `index` of `eca`, whose main lens is a prescription (placed as
/// the camera's description places it), with `rays` chief rays (at least
/// 2). `None` for an index out of range or a camera without a prescription
/// main lens.
pub fn camera(eca: &Eca, index: usize, rays: u32) -> Option<CameraValidity> {
    let n = rays.max(2);
    let lens = eca.camera_spec().prescription()?;
    let last = last_vertex(eca)?;
    let image_rays = image_rays(eca, index, n)?;
    // Object-space rays, in order over the extent (None: lost).
    let object: Vec<Option<[f64; 3]>> = image_rays
        .iter()
        .map(|&(p, d)| match lens.trace_to_object(last, p, d) {
            Traced::Object { point, direction } => Some(line(
                HPoint::from_cartesian(point.0, point.1),
                HPoint::from_cartesian(point.0 + direction.0, point.1 + direction.1),
            )),
            _ => None,
        })
        .collect();
    let got: Vec<[f64; 3]> = object.iter().flatten().copied().collect();
    let traced = got.len() as u32;
    let first = eca.camera(index)?;
    let fo_centre = match first.centre {
        crate::homogeneous::Position::Finite { x, z } => Some((x, z)),
        _ => None,
    };
    let distance = |l: &[f64; 3], (x, z): (f64, f64)| {
        let nrm = (l[0] * l[0] + l[1] * l[1]).sqrt_();
        (l[0] * x + l[1] * z + l[2]).abs_() / nrm
    };
    let real_centre = (traced >= 2).then(|| intersect(got.iter().copied()));
    let spread = fo_centre.filter(|_| traced > 0).map(|p| {
        let s: f64 = got
            .iter()
            .map(|l| {
                let d = distance(l, p);
                d * d
            })
            .sum();
        (s / traced as f64).sqrt_()
    });
    let centre_deviation = match (real_centre, fo_centre) {
        (Some(r), Some((x, z))) if r.w != 0.0 => {
            let (rx, rz) = (r.x / r.w, r.z / r.w);
            let (ex, ez) = (rx - x, rz - z);
            Some((ex * ex + ez * ez).sqrt_())
        }
        _ => None,
    };
    // The middle ray, or the traced one nearest the middle.
    let mid = (0..n as usize)
        .filter(|&k| object[k].is_some())
        .min_by_key(|&k| (2 * k).abs_diff(n as usize - 1));
    let real_view_direction = mid.and_then(|k| slope(object[k]?)).map(|s| s.atan_());
    let real_angle_of_view = match (got.first(), got.last()) {
        (Some(a), Some(z)) if traced >= 2 => match (slope(*a), slope(*z)) {
            (Some(s0), Some(s1)) => Some(angle_between(s1 - s0, s0, s1)),
            _ => None,
        },
        _ => None,
    };
    Some(CameraValidity {
        rays: n,
        traced,
        real_centre,
        real_view_direction,
        real_angle_of_view,
        spread,
        centre_deviation,
    })
}
