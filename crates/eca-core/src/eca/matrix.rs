//! The general optical-train path: every quantity from the homogeneous
//! imaging matrices in plain `f64` (paper Sec. IV-A, Fig. 4).
//!
//! Pixel image `L_main · L_DMU(t) · pixel`, micro-lens image
//! `L_main · (x_t, 0)`. This path makes no assumption on the main optics
//! beyond their being a projective map with `ŵ'` independent of `x`, and is
//! the reference the closed forms are tested against.

use crate::eca::{Eca, EcaKind, Layout, LensPosition, PlaneInfo, PlaneReport, TwoApertureElement};
use crate::float::Float;
use crate::homogeneous::{HPoint, Nature, PlaneZ};
use crate::optics::{Transform, nature_after};
use crate::properties::{
    CameraAperture, CameraPoints, DepthOfField, VirtualCamera, dof_from, on_plane,
};
use crate::spec::Camera;

/// Two maps applied in turn (first, then second) rather than composed:
/// composing `L_main · L_t` first cancels digits in the pixel-image weight.
struct Sequential(Transform, Transform);

impl Sequential {
    #[inline]
    fn apply(&self, p: HPoint) -> HPoint {
        self.1.apply(self.0.apply(p))
    }
}

struct Geometry {
    centre: HPoint,
    aperture_edges: [HPoint; 2],
    sensor_edges: [HPoint; 2],
    sensor_mid: HPoint,
}

fn pixel_point(c: &Camera, a: f64) -> HPoint {
    HPoint::from_cartesian(c.pixel_pitch() * a, -c.sensor_distance())
}

fn lens_point(c: &Camera, k: f64) -> HPoint {
    HPoint::from_cartesian(c.mla_pitch().mul_add_(k, c.shift()), 0.0)
}

/// One virtual camera through the matrices.
pub(crate) fn camera(eca: &Eca, index: u32, layout: Layout) -> VirtualCamera {
    let c = &eca.sensor.camera;
    let m = eca.main.matrix;
    let c_s = (c.pixels() as f64 - 1.0) * 0.5;
    let c_p = (c.lenses() as f64 - 1.0) * 0.5;
    let (geo, aperture, n, first) = match layout {
        Layout::MicroLens { t, v_lo, v_hi } => {
            let k = t as f64 - c_p;
            let full = Sequential(eca.dmu_matrix(t), m);
            let geo = Geometry {
                centre: m.apply(lens_point(c, k)),
                aperture_edges: [
                    m.apply(lens_point(c, k - 0.5)),
                    m.apply(lens_point(c, k + 0.5)),
                ],
                sensor_edges: [
                    full.apply(pixel_point(c, v_lo as f64 - c_s - 0.5)),
                    full.apply(pixel_point(c, v_hi as f64 - c_s + 0.5)),
                ],
                sensor_mid: full.apply(pixel_point(c, (v_lo as f64 + v_hi as f64) * 0.5 - c_s)),
            };
            (geo, CameraAperture::MicroLens(t), v_hi - v_lo + 1, v_lo)
        }
        Layout::PixelOffset {
            j,
            m: per,
            t_lo,
            t_hi,
        } => {
            let v_r = per * t_lo as i64 + j;
            let a = v_r as f64 - c_s;
            let full = Sequential(eca.dmu_matrix(t_lo), m);
            let geo = Geometry {
                centre: full.apply(pixel_point(c, a)),
                aperture_edges: [
                    full.apply(pixel_point(c, a - 0.5)),
                    full.apply(pixel_point(c, a + 0.5)),
                ],
                sensor_edges: [
                    m.apply(lens_point(c, t_lo as f64 - c_p - 0.5)),
                    m.apply(lens_point(c, t_hi as f64 - c_p + 0.5)),
                ],
                sensor_mid: m.apply(lens_point(c, (t_lo as f64 + t_hi as f64) * 0.5 - c_p)),
            };
            (geo, CameraAperture::PixelOffset(j), t_hi - t_lo + 1, t_lo)
        }
    };
    VirtualCamera::from_points(CameraPoints {
        index,
        aperture,
        centre: geo.centre,
        aperture_edges: geo.aperture_edges,
        sensor_edges: geo.sensor_edges,
        sensor_mid: geo.sensor_mid,
        pixels: n,
        first_element: first,
        exit_z: eca.main.exit_z,
    })
}

/// The two-aperture element of lens `t` and pixel `v`.
pub(crate) fn element(eca: &Eca, t: u32, v: u32) -> TwoApertureElement {
    let c = &eca.sensor.camera;
    let m = eca.main.matrix;
    let full = Sequential(eca.dmu_matrix(t), m);
    let k = t as f64 - (c.lenses() as f64 - 1.0) * 0.5;
    let a = v as f64 - (c.pixels() as f64 - 1.0) * 0.5;
    TwoApertureElement {
        lens: t,
        pixel: v,
        dmu_centre: m.apply(lens_point(c, k)),
        dmu_edges: [
            m.apply(lens_point(c, k - 0.5)),
            m.apply(lens_point(c, k + 0.5)),
        ],
        pixel_centre: full.apply(pixel_point(c, a)),
        pixel_edges: [
            full.apply(pixel_point(c, a - 0.5)),
            full.apply(pixel_point(c, a + 0.5)),
        ],
    }
}

/// `(D_p, D_s)` through the matrices (centre lens, centre pixel).
pub(crate) fn pitches(eca: &Eca) -> (f64, f64) {
    let c = &eca.sensor.camera;
    let m = eca.main.matrix;
    let p0 = on_plane(m.apply(lens_point(c, 0.0)));
    let p1 = on_plane(m.apply(lens_point(c, 1.0)));
    let t = c.lenses() / 2;
    let full = Sequential(eca.dmu_matrix(t), m);
    let q0 = on_plane(full.apply(pixel_point(c, 0.0)));
    let q1 = on_plane(full.apply(pixel_point(c, 1.0)));
    (p1 - p0, q1 - q0)
}

/// Depth of field and plane report of a camera without a main lens: the
/// micro-lens array is the camera array (P_W = P, Q_W = Q').
pub(crate) fn no_main_lens_config(c: &Camera, kind: EcaKind) -> (DepthOfField, PlaneReport) {
    let q_w = c.mla_focal_length() - c.sensor_distance();
    let q_plane = if c.is_afocal() {
        PlaneZ::Infinity
    } else {
        PlaneZ::Finite(-c.sensor_distance() * c.mla_focal_length() / q_w)
    };
    let p_plane = PlaneZ::Finite(0.0);
    let ds = if c.is_afocal() {
        c.pixel_pitch() / c.mla_focal_length()
    } else {
        c.pixel_pitch() * c.mla_focal_length() / q_w.abs_()
    };
    let dp = c.mla_pitch();
    let dof = match kind {
        EcaKind::AfocalQw => dof_from(q_plane, ds, p_plane, dp),
        _ => dof_from(p_plane, dp, q_plane, ds),
    };
    let planes = PlaneReport {
        configuration: c.configuration(),
        lens_position: LensPosition::NoMainLens,
        p_w: PlaneInfo {
            z: p_plane,
            nature: Nature::Real,
            front_focal: false,
        },
        q_w: PlaneInfo {
            z: q_plane,
            nature: nature_after(q_plane, 0.0),
            front_focal: false,
        },
        front_focal_plane: None,
    };
    (dof, planes)
}

/// The continuous camera family without a main lens (the micro-lens array
/// is the camera array): see [`crate::family::Family`].
pub(crate) fn family(eca: &Eca, m: i64) -> crate::family::Family {
    let c = &eca.sensor.camera;
    let (ds, dp, fp, b, tp) = (
        c.pixel_pitch(),
        c.mla_pitch(),
        c.mla_focal_length(),
        c.sensor_distance(),
        c.shift(),
    );
    let c_s = (c.pixels() as f64 - 1.0) * 0.5;
    let c_p = (c.lenses() as f64 - 1.0) * 0.5;
    let x0 = tp - dp * c_p;
    match eca.kind() {
        EcaKind::AfocalQw => {
            let o0 = tp - ds * (m as f64 * c_p - c_s);
            crate::family::Family {
                c0: o0 / fp,
                dc: -ds / fp,
                l0: x0 - 0.5 * dp,
                h0: x0 + dp * (2.0 * c_p) + 0.5 * dp,
                de: 0.0,
                pixel: dp,
            }
        }
        _ => {
            // Q' value of x through lens x_t: Kq (f_p x - b x_t).
            let kq = if c.is_afocal() {
                -1.0 / (b * fp)
            } else {
                1.0 / (fp - b)
            };
            let base = kq * (fp - b) * x0;
            let half = 0.5 * (kq * fp * dp).abs_();
            crate::family::Family {
                c0: x0,
                dc: dp,
                l0: base - half,
                h0: base + half,
                de: kq * (fp - b) * dp,
                pixel: (kq * fp * ds).abs_(),
            }
        }
    }
}
