//! The closed forms evaluated plainly, in `f32` or `f64`: no exact
//! differences, no compensated products, no exact signs.
//!
//! These are the same dimensional formulas as the compensated fast path of
//! `eca::closed_form` (the table there), written the way one would write them
//! first. They exist for two reasons:
//!
//! * `f32` is what a renderer may use for drawing; the accuracy report
//!   (`docs/accuracy.md`) says what it costs in digits.
//! * `f64` is the **bare scalar loop**: the fewest operations that give the
//!   properties, the yardstick of the performance targets
//!   (`docs/benchmarks.md`).
//!
//! Results are not NaN-free near singular configurations (a `0/0` can
//! appear in the plain arithmetic) and carry no plane natures: use
//! [`Eca::camera`] for results. A plane is reported at infinity only when its
//! plain weight is exactly zero.
//!
//! ```
//! use eca_core::{CameraSpec, Eca};
//! use eca_core::plain;
//!
//! let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
//! let fast = eca.camera(100).unwrap();
//! let p = plain::camera::<f32>(&eca, 100).unwrap();
//! assert!((p.view_direction as f64 - fast.view_direction).abs() < 1e-6);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::eca::{Eca, Layout};
use crate::float::Float;

/// A float type the plain closed forms can be evaluated in (`f32`, `f64`).
pub trait Real:
    Float
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// `x` rounded to this type.
    fn of(x: f64) -> Self;
    /// Zero.
    const ZERO: Self;
    /// One.
    const ONE: Self;
}

impl Real for f64 {
    #[inline]
    fn of(x: f64) -> f64 {
        x
    }
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
}

impl Real for f32 {
    #[inline]
    fn of(x: f64) -> f32 {
        x as f32
    }
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
}

/// The per-camera properties of the plain evaluation.
///
/// Positions follow [`crate::VirtualCamera`]: when a plane is at infinity
/// (its `z` is `None`) the positions on it are slopes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlainCamera<F> {
    /// Camera centre x (a slope when `centre_z` is `None`).
    pub centre_x: F,
    /// z of the centre plane, `None` at infinity.
    pub centre_z: Option<F>,
    /// z of the virtual-sensor plane, `None` at infinity.
    pub sensor_z: Option<F>,
    /// Centre of the virtual-sensor extent (a slope at infinity).
    pub sensor_centre: F,
    /// Edges of the virtual-sensor extent (`min ≤ max`; slopes at infinity).
    pub sensor_min: F,
    /// See `sensor_min`.
    pub sensor_max: F,
    /// View direction (rad).
    pub view_direction: F,
    /// Angle of view (rad).
    pub angle_of_view: F,
    /// Depth-of-field limits `(near, far)`: `None` when a limit is at
    /// infinity or either plane is.
    pub dof: (Option<F>, Option<F>),
}

/// Configuration terms in `F`, computed once per ECA.
#[derive(Clone, Copy, Debug)]
pub struct PlainTerms<F> {
    b: F,
    fp: F,
    ds: F,
    dp: F,
    tp: F,
    c_s: F,
    c_p: F,
    g: F,
    e: F,
    z_p: Option<F>,
    z_q: Option<F>,
    front_focal: F,
    /// `-f/g` (or `-1/f` at infinity), `f/w_Q` (or `1/(H e - b f_p)`),
    /// `1/(b f)`, `f/f_p`, `-1/(f_p f)`.
    kp: F,
    kq: F,
    inv_bf: F,
    fo: F,
    inv_fpf: F,
    /// Depth-of-field limits, common to all cameras of the ECA.
    dof: (Option<F>, Option<F>),
}

impl<F: Real> PlainTerms<F> {
    /// The terms of `eca`, or `None` without a main lens.
    pub fn new(eca: &Eca) -> Option<PlainTerms<F>> {
        let c = eca.sensor_side().camera();
        let m = c.main_lens()?;
        let x = F::of;
        let (f, h, l) = (
            x(m.focal_length),
            x(m.position),
            x(m.principal_plane_separation),
        );
        let (b, fp) = (x(c.sensor_distance()), x(c.mla_focal_length()));
        let g = h - f;
        let e = b - fp;
        let w_q = g * e - b * fp;
        let n_p = h * (h + l) - f * l;
        let z_p = (g != F::ZERO).then(|| n_p / g);
        let z_q = (w_q != F::ZERO).then(|| (e * n_p - b * fp * (h + l + f)) / w_q);
        let (ds, dp) = (x(c.pixel_pitch()), x(c.mla_pitch()));
        let front_focal = h + l + f;
        // Aperture and pixel widths: |D_p| and |D_s| on P_W and Q_W
        // (micro-lens-centred cameras), or the pixel-offset aperture
        // |f d_s / f_p| on the front focal plane and |D_p| (afocal Q_W).
        let dof = match eca.kind() {
            crate::EcaKind::AfocalQw => Self::dof(
                Some(front_focal),
                (f * ds / fp).abs_(),
                z_p,
                (dp * f / g).abs_(),
            ),
            _ => Self::dof(z_p, (dp * f / g).abs_(), z_q, (fp * ds * f / w_q).abs_()),
        };
        Some(PlainTerms {
            b,
            fp,
            ds,
            dp,
            tp: x(c.shift()),
            c_s: x((c.pixels() as f64 - 1.0) * 0.5),
            c_p: x((c.lenses() as f64 - 1.0) * 0.5),
            g,
            e,
            z_p,
            z_q,
            front_focal,
            kp: if z_p.is_some() { -f / g } else { -F::ONE / f },
            kq: if z_q.is_some() {
                f / w_q
            } else {
                F::ONE / (h * e - b * fp)
            },
            inv_bf: F::ONE / (b * f),
            fo: f / fp,
            inv_fpf: -F::ONE / (fp * f),
            dof,
        })
    }

    /// Depth-of-field limits for centre plane `zc`, aperture width `a`,
    /// sensor plane `zs` and pixel width `p`.
    fn dof(zc: Option<F>, a: F, zs: Option<F>, p: F) -> (Option<F>, Option<F>) {
        match (zc, zs) {
            (Some(zc), Some(zs)) => {
                let near = (a * zs + p * zc) / (a + p);
                let d = a - p;
                let far = (d != F::ZERO).then(|| (a * zs - p * zc) / d);
                (Some(near), far)
            }
            _ => (None, None),
        }
    }

    /// Camera `index` of `eca` (the ECA these terms were made from).
    pub fn camera(&self, eca: &Eca, index: usize) -> Option<PlainCamera<F>> {
        let layout = eca.layout(index)?;
        let x = F::of;
        let half = x(0.5);
        let lens_x = |t: F| self.dp * (t - self.c_p) + self.tp;
        Some(match layout {
            Layout::MicroLens { t, v_lo, v_hi } => {
                let x_t = lens_x(x(t as f64));
                let at = |a: F| {
                    let off = self.ds * a - x_t;
                    let q = (self.fp * off - self.e * x_t) * self.kq;
                    let s = (self.g * off - self.b * x_t) * self.inv_bf;
                    (q, s)
                };
                let (q_lo, s_lo) = at(x(v_lo as f64) - self.c_s - half);
                let (q_hi, s_hi) = at(x(v_hi as f64) - self.c_s + half);
                let (q_mid, s_mid) = at((x(v_lo as f64) + x(v_hi as f64)) * half - self.c_s);
                PlainCamera {
                    centre_x: self.kp * x_t,
                    centre_z: self.z_p,
                    sensor_z: self.z_q,
                    sensor_centre: q_mid,
                    sensor_min: if q_lo < q_hi { q_lo } else { q_hi },
                    sensor_max: if q_lo < q_hi { q_hi } else { q_lo },
                    view_direction: s_mid.atan_(),
                    angle_of_view: (s_hi - s_lo).abs_().atan2_(F::ONE + s_lo * s_hi),
                    dof: self.dof,
                }
            }
            Layout::PixelOffset { j, m, t_lo, t_hi } => {
                let a_r = x((m * t_lo as i64 + j) as f64) - self.c_s;
                let o = lens_x(x(t_lo as f64)) - self.ds * a_r;
                let at = |t: F| {
                    let xl = lens_x(t);
                    (self.kp * xl, (self.g * o + self.fp * xl) * self.inv_fpf)
                };
                let (p_lo, s_lo) = at(x(t_lo as f64) - half);
                let (p_hi, s_hi) = at(x(t_hi as f64) + half);
                let (p_mid, s_mid) = at((x(t_lo as f64) + x(t_hi as f64)) * half);
                PlainCamera {
                    centre_x: self.fo * o,
                    centre_z: Some(self.front_focal),
                    sensor_z: self.z_p,
                    sensor_centre: p_mid,
                    sensor_min: if p_lo < p_hi { p_lo } else { p_hi },
                    sensor_max: if p_lo < p_hi { p_hi } else { p_lo },
                    view_direction: s_mid.atan_(),
                    angle_of_view: (s_hi - s_lo).abs_().atan2_(F::ONE + s_lo * s_hi),
                    dof: self.dof,
                }
            }
        })
    }
}

/// Camera `index` of `eca` by the plain closed forms in `F` (`None` without
/// a main lens or for an index out of range). For many cameras build
/// [`PlainTerms`] once and call [`PlainTerms::camera`].
pub fn camera<F: Real>(eca: &Eca, index: usize) -> Option<PlainCamera<F>> {
    PlainTerms::<F>::new(eca)?.camera(eca, index)
}
