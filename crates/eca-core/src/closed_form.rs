//! The closed-form fast path for micro-lens cameras with a main lens (the
//! paper's Appendix, corrected; see `docs/appendix-errata.md`).
//!
//! Everything is written in dimensional form with
//! `g = H_z - f_H` and `e = b - f_p`, both computed exactly
//! ([`Dd::diff`]), so that the singular denominators keep all their digits:
//!
//! | quantity | closed form |
//! |---|---|
//! | P_W weight | `w_P = -g` (P_W at infinity iff `H_z = f_H`) |
//! | P_W z | `(H_z (H_z + L_H) - f_H L_H) / g` |
//! | P_W x of lens-plane x | `-f_H x / g`; slope `-x / f_H` at infinity |
//! | Q_W weight | `w_Q = g e - b f_p` |
//! | Q_W z | `(e N_P - b f_p (H_z + L_H + f_H)) / w_Q`, `N_P` the P_W numerator |
//! | Q_W x of pixel x behind lens x_t | `f_H (f_p x - b x_t) / w_Q`; slope `(f_p x - b x_t)/(H_z e - b f_p)` at infinity |
//! | `D_p`, `D_s` | `-f_H d_p / g`, `f_H f_p d_s / w_Q` (paper: `-d_p/(γ-1)`, `-d_s/(βδ-(β-1)(γ-1))`) |
//! | chief-ray slope through lens x_t and pixel x | `-(g (x_t - x) + b x_t) / (b f_H)` |
//! | afocal chief-ray slope, offset `o = x_t - x_v`, lens-plane x | `-(g o + f_p x) / (f_p f_H)` |
//!
//! The view direction is the chief-ray slope at the centre of the virtual
//! sensor, the angle of view the angle between the chief rays of its two
//! edges. Each is derived from the imaging matrices (`crate::eca` docs) and
//! checked against the matrix path and an exact-rational reference in the
//! test suite.

use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::eca::{Eca, EcaKind, Layout, LensPosition, PlaneInfo, PlaneReport};
use crate::field::Family;
use crate::float::Float;
use crate::homogeneous::{Nature, PlaneZ, Position};
use crate::numeric::{Dd, TermList, push_prod, push_prod_dd};
use crate::properties::{
    CameraAperture, DepthOfField, DofInput, VirtualCamera, VirtualSensor, depth_of_field,
};
use crate::spec::{Camera, MainLens};

/// Configuration-level terms of the closed forms (everything that depends on
/// the main lens but not on the camera index).
#[derive(Clone, Debug)]
pub(crate) struct Terms {
    f: f64,
    h: f64,
    l: f64,
    b: f64,
    fp: f64,
    ds: f64,
    dp: f64,
    tp: f64,
    /// `(n_s - 1) / 2` and `(n_p - 1) / 2`.
    c_s: f64,
    c_p: f64,
    /// `g = H_z - f_H`, exact.
    g: Dd,
    /// `w_Q = g e - b f_p`.
    w_q: Dd,
    w_q_sign: Ordering,
    /// `H_z e - b f_p` (ẑ/f_H of a Q_W point; the slope denominator at
    /// infinity).
    q_inf_den: Dd,
    z_p: Option<Dd>,
    z_q: Option<Dd>,
    p_nature: Nature,
    q_nature: Nature,
    front_focal: Dd,
    /// Per-camera affine coefficients, precomputed once per main-lens
    /// position (see [`Coeffs`]).
    k: Coeffs,
    /// `D_p` and `D_s`, cached.
    d_p: f64,
    d_s: f64,
}

/// The closed forms are affine in the integer-valued camera coordinates
/// (`k = t - c_p` for a lens, `a = v - c_s` for a pixel, both exact in
/// `f64`), so each ECA precomputes their coefficients in double-double and a
/// camera costs a handful of `Dd × f64` products — no division, no exact
/// predicate.
#[derive(Clone, Copy, Debug)]
struct Coeffs {
    /// P_W value of lens-plane coordinate `x = t_p + d_p k`: `p0 + p1 k`.
    p0: Dd,
    p1: Dd,
    /// Q_W value of pixel `a` behind lens `k`: `q0 + qa a + qk k`.
    q0: Dd,
    qa: Dd,
    qk: Dd,
    /// Chief-ray slope through lens `k` and pixel `a`: `s0 + sk k + sa a`.
    s0: Dd,
    sk: Dd,
    sa: Dd,
    /// Afocal: centre x of offset `o` is `fo · o`; chief-ray slope through
    /// lens-plane `k'` is `ao · o + t0 + t1 k'`.
    fo: Dd,
    ao: Dd,
    t0: Dd,
    t1: Dd,
}

impl Coeffs {
    #[allow(clippy::too_many_arguments)]
    fn new(
        f: f64,
        b: f64,
        fp: f64,
        ds: f64,
        dp: f64,
        tp: f64,
        g: Dd,
        w_q: Dd,
        p_inf: bool,
        q_inf: bool,
        q_inf_den: Dd,
    ) -> Coeffs {
        let one = Dd::from_f64(1.0);
        // P_W: -f x / g, or the slope -x / f at infinity.
        let kp = if p_inf {
            one.div(Dd::from_f64(f)).neg()
        } else {
            Dd::from_f64(f).div(g).neg()
        };
        // Q_W: Kq (f_p x - b x_t), Kq = f / w_Q, or 1 / (H e - b f_p).
        let kq = if q_inf {
            one.div(q_inf_den)
        } else {
            Dd::from_f64(f).div(w_q)
        };
        let bf = Dd::prod(b, f);
        let gb = g.add_f64(b);
        Coeffs {
            p0: kp.mul_f64(tp),
            p1: kp.mul_f64(dp),
            q0: kq.mul(Dd::prod(b, tp)).neg(),
            qa: kq.mul(Dd::prod(fp, ds)),
            qk: kq.mul(Dd::prod(b, dp)).neg(),
            // -[(g + b) x_t - g x] / (b f).
            s0: gb.mul_f64(tp).div(bf).neg(),
            sk: gb.mul_f64(dp).div(bf).neg(),
            sa: g.mul_f64(ds).div(bf),
            fo: Dd::from_f64(f).div(Dd::from_f64(fp)),
            // -[g o + f_p x] / (f_p f) = -(g / (f_p f)) o - x / f.
            ao: g.div(Dd::prod(fp, f)).neg(),
            t0: Dd::from_f64(tp).div(Dd::from_f64(f)).neg(),
            t1: Dd::from_f64(dp).div(Dd::from_f64(f)).neg(),
        }
    }
}

/// `c0 + c1 · k` for an exact `k`.
#[inline]
fn affine(c0: Dd, c1: Dd, k: f64) -> Dd {
    c1.mul_f64(k).add(c0)
}

/// The exact terms of `w_Q = g e - b f_p`.
fn w_q_terms(out: &mut TermList, g: Dd, e: Dd, b: f64, fp: f64) {
    push_prod_dd(out, g, e);
    push_prod(out, -b, fp);
}

impl Terms {
    /// The terms of camera `c` with main lens `m`.
    pub(crate) fn new(c: &Camera, m: &MainLens) -> Terms {
        let (f, h, l) = (m.focal_length, m.position, m.principal_plane_separation);
        let (b, fp) = (c.sensor_distance(), c.mla_focal_length());
        let g = Dd::diff(h, f);
        let e = Dd::diff(b, fp);
        let w_q = g.mul(e).sub(Dd::prod(b, fp));
        let mut t = TermList::new();
        w_q_terms(&mut t, g, e, b, fp);
        let w_q_sign = t.sign();
        let q_inf_den = e.mul_f64(h).sub(Dd::prod(b, fp));
        // N_P = H (H + L) - f L.
        let n_p = Dd::prod(h, h).add(Dd::prod(h, l)).sub(Dd::prod(f, l));
        let z_p = (g.hi != 0.0).then(|| n_p.div(g));
        let n_q = e
            .mul(n_p)
            .sub(Dd::prod(b, fp).mul(Dd::sum(h, l).add_f64(f)));
        let z_q = (w_q_sign != Ordering::Equal).then(|| n_q.div(w_q));
        // z_P - (H + L) = f H / g: real iff g > 0.
        let p_nature = match g.signum_ordering() {
            Ordering::Equal => Nature::AtInfinity,
            Ordering::Greater => Nature::Real,
            Ordering::Less => Nature::Virtual,
        };
        // z_Q - (H + L) = f (H e - b f_p) / w_Q.
        let q_nature = if w_q_sign == Ordering::Equal {
            Nature::AtInfinity
        } else {
            let mut t = TermList::new();
            push_prod(&mut t, h, e.hi);
            push_prod(&mut t, h, e.lo);
            push_prod(&mut t, -b, fp);
            let s = t.sign();
            if s == Ordering::Equal || s == w_q_sign {
                Nature::Real
            } else {
                Nature::Virtual
            }
        };
        let (ds, dp, tp) = (c.pixel_pitch(), c.mla_pitch(), c.shift());
        let k = Coeffs::new(
            f,
            b,
            fp,
            ds,
            dp,
            tp,
            g,
            w_q,
            z_p.is_none(),
            z_q.is_none(),
            q_inf_den,
        );
        let mut terms = Terms {
            f,
            h,
            l,
            b,
            fp,
            ds: c.pixel_pitch(),
            dp: c.mla_pitch(),
            tp: c.shift(),
            c_s: (c.pixels() as f64 - 1.0) * 0.5,
            c_p: (c.lenses() as f64 - 1.0) * 0.5,
            g,
            w_q,
            w_q_sign,
            q_inf_den,
            z_p,
            z_q,
            p_nature,
            q_nature,
            front_focal: Dd::sum(h, l).add_f64(f),
            k,
            d_p: 0.0,
            d_s: 0.0,
        };
        terms.d_p = terms.compute_d_p();
        terms.d_s = terms.compute_d_s();
        terms
    }

    fn p_at_infinity(&self) -> bool {
        self.z_p.is_none()
    }

    fn q_at_infinity(&self) -> bool {
        self.z_q.is_none()
    }

    /// `D_p`: signed pitch of the micro-lens images per +1 lens index.
    #[inline]
    pub(crate) fn d_p(&self) -> f64 {
        self.d_p
    }

    /// `D_s`: signed pitch of the pixel images per +1 pixel index.
    #[inline]
    pub(crate) fn d_s(&self) -> f64 {
        self.d_s
    }

    fn compute_d_p(&self) -> f64 {
        if self.p_at_infinity() {
            -self.dp / self.f
        } else {
            Dd::prod(self.f, self.dp).div(self.g).neg().to_f64()
        }
    }

    fn compute_d_s(&self) -> f64 {
        let num = Dd::prod(self.fp, self.ds);
        if self.q_at_infinity() {
            num.div(self.q_inf_den).to_f64()
        } else {
            num.mul_f64(self.f).div(self.w_q).to_f64()
        }
    }

    /// Lens centre `x_t` in double-double.
    #[inline]
    fn lens_x(&self, t: f64) -> Dd {
        Dd::prod(self.dp, t - self.c_p).add_f64(self.tp)
    }

    /// Position on P_W of the lens-plane point `x`.
    #[inline]
    fn p_pos(&self, x: Dd) -> f64 {
        if self.p_at_infinity() {
            -(x.to_f64() / self.f)
        } else {
            x.mul_f64(self.f).div(self.g).neg().to_f64()
        }
    }

    fn p_plane(&self) -> PlaneZ {
        match self.z_p {
            Some(z) => PlaneZ::Finite(z.to_f64()),
            None => PlaneZ::Infinity,
        }
    }

    fn q_plane(&self) -> PlaneZ {
        match self.z_q {
            Some(z) => PlaneZ::Finite(z.to_f64()),
            None => PlaneZ::Infinity,
        }
    }

    /// The depth of field shared by all cameras of the ECA.
    pub(crate) fn depth_of_field(&self, kind: EcaKind) -> DepthOfField {
        let g_abs = self.g.abs();
        let g_sign = if self.g.signum_ordering() == Ordering::Less {
            -1.0
        } else {
            1.0
        };
        // |D_p| (length, or slope width at infinity).
        let dp_width = if self.p_at_infinity() {
            Dd::from_f64(self.dp).div(Dd::from_f64(self.f))
        } else {
            Dd::prod(self.f, self.dp).div(g_abs)
        };
        let ds_width = if self.q_at_infinity() {
            Dd::prod(self.fp, self.ds).div(self.q_inf_den.abs())
        } else {
            Dd::prod(self.fp, self.ds)
                .mul_f64(self.f)
                .div(self.w_q.abs())
        };
        match kind {
            EcaKind::Focused | EcaKind::AfocalPw => {
                // sign(A - p) = sign(d_p |w_Q| - f_p d_s |g|).
                let mut t = TermList::new();
                let ws = if self.w_q_sign == Ordering::Less {
                    -1.0
                } else {
                    1.0
                };
                let e = Dd::diff(self.b, self.fp);
                let mut wt = TermList::new();
                w_q_terms(&mut wt, self.g, e, self.b, self.fp);
                for &w in wt.as_slice() {
                    push_prod(&mut t, ws * self.dp, w);
                }
                let (p1, p2) = crate::numeric::two_prod(self.fp, self.ds);
                for pk in [p1, p2] {
                    push_prod(&mut t, -g_sign * pk, self.g.hi);
                    push_prod(&mut t, -g_sign * pk, self.g.lo);
                }
                depth_of_field(DofInput {
                    centre_z: self.z_p,
                    aperture: dp_width,
                    sensor_z: self.z_q,
                    pixel: ds_width,
                    a_minus_p: t.sign(),
                })
            }
            EcaKind::AfocalQw => {
                // A = f d_s / f_p on Q_W; p = |D_p| on P_W.
                // sign(A - p) = sign(d_s |g| - f_p d_p).
                let mut t = TermList::new();
                push_prod(&mut t, g_sign * self.ds, self.g.hi);
                push_prod(&mut t, g_sign * self.ds, self.g.lo);
                push_prod(&mut t, -self.fp, self.dp);
                depth_of_field(DofInput {
                    centre_z: Some(self.front_focal),
                    aperture: Dd::prod(self.f, self.ds).div(Dd::from_f64(self.fp)),
                    sensor_z: self.z_p,
                    pixel: dp_width,
                    a_minus_p: t.sign(),
                })
            }
        }
    }

    /// The continuous, unclamped camera family of the ECA (the theoretical
    /// cameras of Fig. 11): camera `τ` has its centre at `c0 + τ·dc` and its
    /// ideal virtual sensor `[l0 + τ·de, h0 + τ·de]` on the sensor plane.
    /// Focused: `τ` is the lens index and every lens has a full cell of
    /// `d_p/d_s` pixels. Afocal (Q_W): `τ` is the pixel offset `j` and every
    /// camera sees the whole micro-lens array.
    pub(crate) fn family(&self, kind: EcaKind, m: i64) -> Family {
        match kind {
            EcaKind::Focused | EcaKind::AfocalPw => {
                let x0 = self.lens_x(0.0);
                let (c0, dc) = (self.p_pos(x0), self.d_p());
                // Q_W value of x_t + σ d_p/2 through lens x_t:
                // Kq ((f_p - b) x_t + σ f_p d_p / 2).
                let kq = if self.q_at_infinity() {
                    Dd::from_f64(1.0).div(self.q_inf_den)
                } else {
                    Dd::from_f64(self.f).div(self.w_q)
                };
                let fmb = Dd::diff(self.fp, self.b);
                let base = kq.mul(fmb).mul(x0).to_f64();
                let half = kq
                    .mul(Dd::prod(self.fp, self.dp))
                    .abs()
                    .mul_f64(0.5)
                    .to_f64();
                Family {
                    c0,
                    dc,
                    l0: base - half,
                    h0: base + half,
                    de: kq.mul(fmb).mul_f64(self.dp).to_f64(),
                    pixel: self.d_s().abs_(),
                }
            }
            EcaKind::AfocalQw => {
                // o(j) = x_t - x_v = t_p - d_s (j - c_s + m c_p) (ideal m d_s = d_p).
                let o0 = Dd::prod(self.ds, m as f64 * self.c_p - self.c_s)
                    .neg()
                    .add_f64(self.tp);
                let c0 = o0.mul_f64(self.f).div(Dd::from_f64(self.fp)).to_f64();
                let dc = -(Dd::prod(self.f, self.ds)
                    .div(Dd::from_f64(self.fp))
                    .to_f64());
                let n_p = 2.0 * self.c_p + 1.0;
                let a = self.p_pos(self.lens_x(-0.5));
                let b = self.p_pos(self.lens_x(n_p - 0.5));
                Family {
                    c0,
                    dc,
                    l0: a.min(b),
                    h0: a.max(b),
                    de: 0.0,
                    pixel: self.d_p().abs_(),
                }
            }
        }
    }

    /// The plane report (Table II).
    pub(crate) fn plane_report(&self, c: &Camera) -> PlaneReport {
        let lens_position = if self.p_at_infinity() {
            LensPosition::ImagesMla
        } else if self.q_at_infinity() {
            LensPosition::ImagesPixelImage
        } else {
            LensPosition::Neither
        };
        PlaneReport {
            configuration: c.configuration(),
            lens_position,
            p_w: PlaneInfo {
                z: self.p_plane(),
                nature: self.p_nature,
                front_focal: false,
            },
            q_w: PlaneInfo {
                z: self.q_plane(),
                nature: self.q_nature,
                front_focal: c.is_afocal(),
            },
            front_focal_plane: Some(self.front_focal.to_f64()),
        }
    }

    /// One virtual camera from its layout.
    pub(crate) fn camera(&self, eca: &Eca, index: u32, layout: Layout) -> VirtualCamera {
        let dof = eca.main.dof;
        let k = &self.k;
        match layout {
            Layout::MicroLens { t, v_lo, v_hi } => {
                let kt = t as f64 - self.c_p;
                let centre_v = affine(k.p0, k.p1, kt).to_f64();
                let centre = match self.z_p {
                    None => Position::AtInfinity { slope: centre_v },
                    Some(z) => Position::Finite {
                        x: centre_v,
                        z: z.to_f64(),
                    },
                };
                let a_lo = v_lo as f64 - self.c_s - 0.5;
                let a_hi = v_hi as f64 - self.c_s + 0.5;
                let a_mid = (v_lo as f64 + v_hi as f64) * 0.5 - self.c_s;
                let q_base = affine(k.q0, k.qk, kt);
                let s_base = affine(k.s0, k.sk, kt);
                let q_lo = affine(q_base, k.qa, a_lo).to_f64();
                let q_hi = affine(q_base, k.qa, a_hi).to_f64();
                let s_lo = affine(s_base, k.sa, a_lo).to_f64();
                let s_hi = affine(s_base, k.sa, a_hi).to_f64();
                let n = v_hi - v_lo + 1;
                VirtualCamera {
                    index,
                    aperture: CameraAperture::MicroLens(t),
                    centre,
                    centre_nature: self.p_nature,
                    aperture_pitch: self.d_p,
                    sensor: VirtualSensor {
                        plane: self.q_plane(),
                        nature: self.q_nature,
                        centre: affine(q_base, k.qa, a_mid).to_f64(),
                        min: q_lo.min(q_hi),
                        max: q_lo.max(q_hi),
                        pixel_pitch: self.d_s,
                        pixels: n,
                        first_element: v_lo,
                    },
                    view_direction: affine(s_base, k.sa, a_mid).to_f64().atan_(),
                    angle_of_view: angle_between(k.sa.mul_f64(n as f64).to_f64(), s_lo, s_hi),
                    depth_of_field: dof,
                }
            }
            Layout::PixelOffset { j, m, t_lo, t_hi } => {
                let k_r = t_lo as f64 - self.c_p;
                let a_r = (m * t_lo as i64 + j) as f64 - self.c_s;
                // o = x_t - x_v = t_p + d_p k_r - d_s a_r.
                let o = Dd::prod(self.dp, k_r)
                    .add(Dd::prod(-self.ds, a_r))
                    .add_f64(self.tp);
                let k_lo = t_lo as f64 - self.c_p - 0.5;
                let k_hi = t_hi as f64 - self.c_p + 0.5;
                let k_mid = (t_lo as f64 + t_hi as f64) * 0.5 - self.c_p;
                let p_lo = affine(k.p0, k.p1, k_lo).to_f64();
                let p_hi = affine(k.p0, k.p1, k_hi).to_f64();
                let s_base = k.ao.mul(o).add(k.t0);
                let s_lo = affine(s_base, k.t1, k_lo).to_f64();
                let s_hi = affine(s_base, k.t1, k_hi).to_f64();
                let n = t_hi - t_lo + 1;
                let zf = self.front_focal.to_f64();
                let centre_nature = if zf >= self.h + self.l {
                    Nature::Real
                } else {
                    Nature::Virtual
                };
                VirtualCamera {
                    index,
                    aperture: CameraAperture::PixelOffset(j),
                    centre: Position::Finite {
                        x: k.fo.mul(o).to_f64(),
                        z: zf,
                    },
                    centre_nature,
                    aperture_pitch: -(k.fo.mul_f64(self.ds).to_f64()),
                    sensor: VirtualSensor {
                        plane: self.p_plane(),
                        nature: self.p_nature,
                        centre: affine(k.p0, k.p1, k_mid).to_f64(),
                        min: p_lo.min(p_hi),
                        max: p_lo.max(p_hi),
                        pixel_pitch: self.d_p,
                        pixels: n,
                        first_element: t_lo,
                    },
                    view_direction: affine(s_base, k.t1, k_mid).to_f64().atan_(),
                    angle_of_view: angle_between(k.t1.mul_f64(n as f64).to_f64(), s_lo, s_hi),
                    depth_of_field: dof,
                }
            }
        }
    }
}

/// The angle between two lines of slopes `s0`, `s1` through one point, given
/// their slope difference `ds = s1 - s0` computed without cancellation:
/// `atan2(|ds|, 1 + s0 s1)`, in `[0, π)`.
#[inline]
pub(crate) fn angle_between(ds: f64, s0: f64, s1: f64) -> f64 {
    ds.abs_().atan2_(s0.mul_add_(s1, 1.0))
}
