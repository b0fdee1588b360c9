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

mod filtered;
pub mod plain;

use alloc::vec::Vec;
use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::arctan;
use crate::eca::columns::CameraColumns;
use crate::eca::{Eca, EcaKind, Layout, LensPosition, PlaneInfo, PlaneReport};
use crate::family::Family;
use crate::float::Float;
use crate::homogeneous::{Nature, PlaneZ, Position};
use crate::numeric::{Dd, TermList, push_prod, push_prod_dd};
use crate::properties::{
    CameraAperture, DepthOfField, DofInput, Properties, VirtualCamera, VirtualSensor,
    angle_between, depth_of_field,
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
    /// Width of a lens aperture along this section (mm; `d_p` unless the
    /// lattice says otherwise): the focused cameras' aperture in the DOF.
    ap: f64,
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
    /// The filtered evaluation's coefficients (`None`: every camera takes
    /// the compensated evaluation).
    fast: Option<filtered::FocusedCoeffs>,
}

/// Configuration-level coefficients of the per-camera closed forms. They
/// carry every singular denominator (`g`, `w_Q`) and are computed once per
/// main-lens position; a camera then evaluates its numerators from the exact
/// input products (`d_p k`, `d_s a` with exact integer-valued `k`, `a`) and
/// multiplies, so a value that is exactly zero comes out exactly zero and
/// cancellation happens only among nearly exact quantities.
#[derive(Clone, Copy, Debug)]
struct Coeffs {
    /// P_W value of lens-plane `x`: `kp · x` (`-f/g`, or `-1/f` at infinity).
    kp: Dd,
    /// Afocal: centre x of offset `o` is `fo · o` (`f/f_p`); chief-ray slope
    /// through lens-plane `x` is `(g o + f_p x) · inv_fpf` (`-1/(f_p f)`).
    fo: Dd,
    inv_fpf: Dd,
    /// Focused, per pixel-plane coordinate `a` (pixel units) behind lens
    /// `x_t`: the Q_W value is `kq (f_p d_s a - b x_t)` (because
    /// `f_p + e = b`, with `e = b - f_p`) and the chief-ray slope
    /// `s_a a - s_b x_t`, with `kq = f / w_Q` (`1 / (H e - b f_p)` when Q_W
    /// is at infinity), `s_a = g d_s / (b f)` and `s_b = (g + b) / (b f)`.
    /// Three products per value instead of eight.
    kq: Dd,
    fp_ds: Dd,
    s_a: Dd,
    s_b: Dd,
}

impl Coeffs {
    #[allow(clippy::too_many_arguments)]
    fn new(
        f: f64,
        b: f64,
        fp: f64,
        g: Dd,
        w_q: Dd,
        p_inf: bool,
        q_inf: bool,
        q_inf_den: Dd,
        ds: f64,
    ) -> Coeffs {
        let one = Dd::from_f64(1.0);
        let kq = if q_inf {
            one.div(q_inf_den)
        } else {
            Dd::from_f64(f).div(w_q)
        };
        let inv_bf = one.div(Dd::prod(b, f));
        Coeffs {
            kp: if p_inf {
                one.div(Dd::from_f64(f)).neg()
            } else {
                Dd::from_f64(f).div(g).neg()
            },
            fo: Dd::from_f64(f).div(Dd::from_f64(fp)),
            inv_fpf: one.div(Dd::prod(fp, f)).neg(),
            kq,
            fp_ds: Dd::prod(fp, ds),
            s_a: g.mul_f64(ds).mul(inv_bf),
            s_b: g.add_f64(b).mul(inv_bf),
        }
    }
}

/// The cameras of one block of the filtered evaluation by columns.
pub(crate) const BLOCK: usize = 64;

/// The per-camera inputs of the filtered evaluation of micro-lens cameras,
/// as columns: lens offset `τ = t − c_p`, the pixel-plane coordinates
/// `[a_lo, a_hi, a_mid]` and the pixel count. They depend on the sensor side
/// only, so a sweep's layout table keeps them (`Eca::with_layout_table`).
#[derive(Clone, Debug)]
pub(crate) struct LensInputs {
    tau: Vec<f64>,
    a: [Vec<f64>; 3],
    pixels: Vec<f64>,
    /// Each camera's lens and first pixel.
    lens_first: Vec<(u32, u32)>,
}

impl LensInputs {
    /// The inputs of `layouts` of camera `c`, or `None` unless every layout
    /// is a micro-lens camera's.
    pub(crate) fn new(c: &Camera, layouts: &[Layout]) -> Option<LensInputs> {
        let (c_s, c_p) = Terms::centres(c);
        let n = layouts.len();
        let mut out = LensInputs {
            tau: Vec::with_capacity(n),
            a: [
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ],
            pixels: Vec::with_capacity(n),
            lens_first: Vec::with_capacity(n),
        };
        for l in layouts {
            let Layout::MicroLens { t, v_lo, v_hi } = *l else {
                return None;
            };
            out.tau.push(t as f64 - c_p);
            let a = Terms::pixel_coordinates(c_s, v_lo, v_hi);
            for (col, v) in out.a.iter_mut().zip(a) {
                col.push(v);
            }
            out.pixels.push(f64::from(v_hi - v_lo + 1));
            out.lens_first.push((t, v_lo));
        }
        Some(out)
    }
}

/// A bound `ρ` on the relative error of the filtered evaluation's
/// double-double coefficients (`filtered`): each double-double operation
/// is within `8 u²` (relative) of its exact result, at most eight of them
/// make a coefficient, and the product errors inside `w_Q = g e − b f_p` (or
/// `H_z e − b f_p` with Q_W at infinity) are amplified by the cancellation,
/// `|g e| / |w_Q|`.
fn coefficient_error(g: Dd, e: Dd, h: f64, w_q: Dd, q_inf_den: Dd, q_inf: bool) -> f64 {
    const U2: f64 = f64::EPSILON * f64::EPSILON * 0.25; // 2^-106
    let amplification = if q_inf {
        (e.hi * h).abs() / q_inf_den.hi.abs()
    } else {
        (g.hi * e.hi).abs() / w_q.hi.abs()
    };
    U2 * (8.0 * (1.0 + amplification) + 64.0)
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
        let k = Coeffs::new(
            f,
            b,
            fp,
            g,
            w_q,
            z_p.is_none(),
            z_q.is_none(),
            q_inf_den,
            c.pixel_pitch(),
        );
        let (c_s, c_p) = Terms::centres(c);
        let mut terms = Terms {
            f,
            h,
            l,
            b,
            fp,
            ds: c.pixel_pitch(),
            dp: c.mla_pitch(),
            tp: c.shift(),
            ap: c.mla_pitch(),
            c_s,
            c_p,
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
            fast: filtered::FocusedCoeffs::new(
                k.kp,
                k.kq,
                k.fp_ds,
                k.s_a,
                k.s_b,
                b,
                c.mla_pitch(),
                c.shift(),
                c.pixels(),
                c.lenses(),
                coefficient_error(g, e, h, w_q, q_inf_den, z_q.is_none()),
            ),
        };
        terms.d_p = terms.compute_d_p();
        terms.d_s = terms.compute_d_s();
        terms
    }

    /// `(c_s, c_p)`: the centre pixel and the centre lens, `(n − 1) / 2`.
    fn centres(c: &Camera) -> (f64, f64) {
        (
            (c.pixels() as f64 - 1.0) * 0.5,
            (c.lenses() as f64 - 1.0) * 0.5,
        )
    }

    /// The focused cameras' aperture in object space: the image of the lens
    /// aperture on P_W (mm; a slope width when P_W is at infinity).
    pub(crate) fn aperture_width(&self) -> f64 {
        if self.p_at_infinity() {
            (self.ap / self.f).abs_()
        } else {
            Dd::prod(self.f, self.ap).div(self.g).abs().to_f64()
        }
    }

    /// The same terms with the lens aperture `width` (mm) along this
    /// section (a circular aperture or a hexagonal cell's extent).
    pub(crate) fn with_aperture(mut self, width: f64) -> Terms {
        self.ap = width;
        self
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
        // |D_p| (length, or slope width at infinity): the image of the lens
        // aperture (focused) or of the lens pitch (afocal Q_W pixels).
        let lens_width = match kind {
            EcaKind::Focused | EcaKind::AfocalPw => self.ap,
            EcaKind::AfocalQw => self.dp,
        };
        let dp_width = if self.p_at_infinity() {
            Dd::from_f64(lens_width).div(Dd::from_f64(self.f))
        } else {
            Dd::prod(self.f, lens_width).div(g_abs)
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
                    push_prod(&mut t, ws * self.ap, w);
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

    /// The rounding residual of the camera-centre plane's z: the exact z is
    /// `z.to_f64() + residual` to about 106 bits.
    pub(crate) fn centre_residual(&self, kind: EcaKind) -> f64 {
        let z = match kind {
            EcaKind::AfocalQw => Some(self.front_focal),
            _ => self.z_p,
        };
        z.map_or(0.0, |z| {
            let hi = z.to_f64();
            z.sub(Dd::from_f64(hi)).to_f64()
        })
    }

    /// The rounding residual of the coincidence plane's z (front focal
    /// plane, or P_W for the afocal Q_W ECA).
    pub(crate) fn coincidence_residual(&self, kind: EcaKind) -> f64 {
        let z = match kind {
            EcaKind::AfocalQw => self.z_p,
            _ => Some(self.front_focal),
        };
        z.map_or(0.0, |z| {
            let hi = z.to_f64();
            z.sub(Dd::from_f64(hi)).to_f64()
        })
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

    /// One virtual camera from its layout, with at least the properties
    /// `props` (the others NaN).
    pub(crate) fn camera(
        &self,
        eca: &Eca,
        index: u32,
        layout: Layout,
        props: Properties,
    ) -> VirtualCamera {
        if let Layout::MicroLens { t, v_lo, v_hi } = layout {
            let a = Self::pixel_coordinates(self.c_s, v_lo, v_hi);
            let n = v_hi - v_lo + 1;
            if let Some(c) = self.lens_camera_filtered(eca.main.dof, index, t, a, n, v_lo, props) {
                return c;
            }
        }
        self.camera_compensated(eca, index, layout, props)
    }

    /// Appends cameras `first..first + n` (at most [`BLOCK`] of them) with
    /// the properties `props` (the others NaN) to `out` by the filtered
    /// evaluation of a block ([`Terms::fill_focused`]), each assembled as
    /// [`Terms::camera`] assembles it, bit for bit. Returns how many it
    /// appended from the start (fewer where a camera is not a focused
    /// micro-lens camera).
    pub(crate) fn cameras_block(
        &self,
        eca: &Eca,
        first: usize,
        n: usize,
        props: Properties,
        out: &mut Vec<VirtualCamera>,
    ) -> usize {
        let n = n.min(BLOCK);
        let mut cols = [[0.0; BLOCK]; 7];
        let [c, q_lo, q_hi, q_mid, vd, aov, npix] = &mut cols;
        let mut slots = CameraColumns {
            pixels: Some(&mut npix[..n]),
            sensor_centre: Some(&mut q_mid[..n]),
            sensor_min: Some(&mut q_lo[..n]),
            sensor_max: Some(&mut q_hi[..n]),
            view_direction: Some(&mut vd[..n]),
            angle_of_view: Some(&mut aov[..n]),
            ..CameraColumns::default()
        };
        if self.p_at_infinity() {
            slots.centre_slope = Some(&mut c[..n]);
        } else {
            slots.centre_x = Some(&mut c[..n]);
        }
        let mut lens_first = [(0u32, 0u32); BLOCK];
        let done = self.fill_focused(eca, first, n, props, &mut slots, Some(&mut lens_first));
        let dof = eca.main.dof;
        out.extend((0..done).map(|j| {
            let (t, v_lo) = lens_first[j];
            // `focused_camera` takes the sensor's edges in either order: the
            // minimum and the maximum give them back.
            self.focused_camera(
                dof,
                (first + j) as u32,
                t,
                c[j],
                [q_lo[j], q_hi[j], q_mid[j]],
                vd[j],
                aov[j],
                npix[j] as u32,
                v_lo,
            )
        }));
        done
    }

    /// Writes cameras `first..first + n` into `out` by blocks of the
    /// filtered evaluation (`Eca::fill_columns`), the numbers of
    /// [`Terms::camera`] bit for bit. Returns how many it wrote from the
    /// start: all `n`, or fewer where a camera is not a focused micro-lens
    /// camera or the filter does not apply (the caller does the rest one
    /// camera at a time).
    ///
    /// `record`, when given, receives each written camera's lens and first
    /// pixel (element `i` for camera `first + i`).
    pub(crate) fn fill_focused(
        &self,
        eca: &Eca,
        first: usize,
        n: usize,
        props: Properties,
        out: &mut CameraColumns<'_>,
        mut record: Option<&mut [(u32, u32)]>,
    ) -> usize {
        const LANES: usize = BLOCK;
        let Some(fast) = &self.fast else {
            return 0;
        };
        let want = filtered::Want::of(props);
        // What every focused camera shares (`focused_camera`).
        let centre_z = self.p_plane().to_f64();
        let sensor_z = self.q_plane().to_f64();
        let p_inf = self.p_at_infinity();
        let mut tau = [0.0; LANES];
        let mut a = [[0.0; LANES]; 3];
        let mut npix = [0.0; LANES];
        let mut v = [[0.0; LANES]; 4];
        let table = eca.sensor.lens_inputs.as_deref();
        let mut start = 0;
        while start < n {
            let m = LANES.min(n - start);
            let at = first + start;
            let (tau, a, npix): (&[f64], [&[f64]; 3], &[f64]) = match table {
                Some(t) => {
                    if let Some(r) = record.as_deref_mut() {
                        r[start..start + m].copy_from_slice(&t.lens_first[at..at + m]);
                    }
                    (
                        &t.tau[at..at + m],
                        [
                            &t.a[0][at..at + m],
                            &t.a[1][at..at + m],
                            &t.a[2][at..at + m],
                        ],
                        &t.pixels[at..at + m],
                    )
                }
                None => {
                    for j in 0..m {
                        let Some(Layout::MicroLens { t, v_lo, v_hi }) = eca.layout(at + j) else {
                            return start;
                        };
                        tau[j] = t as f64 - self.c_p;
                        let [a0, a1, a2] = Self::pixel_coordinates(self.c_s, v_lo, v_hi);
                        a[0][j] = a0;
                        a[1][j] = a1;
                        a[2][j] = a2;
                        npix[j] = f64::from(v_hi - v_lo + 1);
                        if let Some(r) = record.as_deref_mut() {
                            r[start + j] = (t, v_lo);
                        }
                    }
                    let [a0, a1, a2] = &a;
                    (&tau[..m], [&a0[..m], &a1[..m], &a2[..m]], &npix[..m])
                }
            };
            let span = start..start + m;
            let mut ok = true;
            let [v0, v1, v2, v3] = &mut v;
            if want.centre {
                ok &= fast.batch_centres(tau, &mut v0[..m]);
                let (xs, nan_slot) = if p_inf {
                    (&mut out.centre_slope, &mut out.centre_x)
                } else {
                    (&mut out.centre_x, &mut out.centre_slope)
                };
                if let Some(s) = xs {
                    s[span.clone()].copy_from_slice(&v0[..m]);
                }
                if let Some(s) = nan_slot {
                    s[span.clone()].fill(f64::NAN);
                }
            } else {
                for s in [&mut out.centre_x, &mut out.centre_slope]
                    .into_iter()
                    .flatten()
                {
                    s[span.clone()].fill(f64::NAN);
                }
            }
            for (slot, x) in [
                (&mut out.centre_z, centre_z),
                (&mut out.sensor_z, sensor_z),
                (&mut out.aperture_pitch, self.d_p),
                (&mut out.pixel_pitch, self.d_s),
            ] {
                if let Some(s) = slot {
                    s[span.clone()].fill(x);
                }
            }
            if let Some(s) = &mut out.pixels {
                s[span.clone()].copy_from_slice(npix);
            }
            if want.sensor {
                ok &= fast.batch_sensor(tau, a, [&mut v0[..m], &mut v1[..m], &mut v2[..m]]);
                if let Some(s) = &mut out.sensor_centre {
                    s[span.clone()].copy_from_slice(&v2[..m]);
                }
                if let Some(s) = &mut out.sensor_min {
                    for (o, (&lo, &hi)) in s[span.clone()].iter_mut().zip(v0.iter().zip(v1.iter()))
                    {
                        *o = lo.min(hi);
                    }
                }
                if let Some(s) = &mut out.sensor_max {
                    for (o, (&lo, &hi)) in s[span.clone()].iter_mut().zip(v0.iter().zip(v1.iter()))
                    {
                        *o = lo.max(hi);
                    }
                }
            } else {
                for s in [
                    &mut out.sensor_centre,
                    &mut out.sensor_min,
                    &mut out.sensor_max,
                ]
                .into_iter()
                .flatten()
                {
                    s[span.clone()].fill(f64::NAN);
                }
            }
            if want.slope_mid || want.slope_edges {
                ok &= fast.batch_slopes(
                    tau,
                    a,
                    [&mut v0[..m], &mut v1[..m], &mut v2[..m], &mut v3[..m]],
                    want.slope_edges,
                    want.slope_mid,
                );
            }
            let degrees = out.degrees;
            let unit = |r: f64| CameraColumns::in_unit(degrees, r);
            if let Some(s) = &mut out.view_direction {
                let s = &mut s[span.clone()];
                if want.slope_mid {
                    for (o, &x) in s.iter_mut().zip(v2.iter()) {
                        *o = unit(arctan::atan(x));
                    }
                } else {
                    s.fill(f64::NAN);
                }
            }
            if let Some(s) = &mut out.angle_of_view {
                let s = &mut s[span.clone()];
                if want.slope_edges {
                    for (o, ((&d, &lo), &hi)) in
                        s.iter_mut().zip(v3.iter().zip(v0.iter()).zip(v1.iter()))
                    {
                        *o = unit(angle_between(d, lo, hi));
                    }
                } else {
                    s.fill(f64::NAN);
                }
            }
            if !ok {
                // The cameras with a value the filter does not certify, by
                // the compensated evaluation (as `Terms::camera` does).
                for j in 0..m {
                    let coords = [a[0][j], a[1][j], a[2][j]];
                    if fast.values(tau[j], coords, want).is_none()
                        && let Some(layout) = eca.layout(at + j)
                    {
                        let cam = self.camera_compensated(eca, (at + j) as u32, layout, props);
                        out.put(start + j, &cam);
                    }
                }
            }
            start += m;
        }
        n
    }

    /// One virtual camera from its layout by the compensated evaluation,
    /// with the properties `props` (the others NaN).
    pub(crate) fn camera_compensated(
        &self,
        eca: &Eca,
        index: u32,
        layout: Layout,
        props: Properties,
    ) -> VirtualCamera {
        let dof = eca.main.dof;
        match layout {
            Layout::MicroLens { t, v_lo, v_hi } => {
                let a = Self::pixel_coordinates(self.c_s, v_lo, v_hi);
                let n = v_hi - v_lo + 1;
                let x_t = self.lens_x(t as f64);
                self.lens_camera(dof, index, t, x_t, a, n, v_lo)
                    .0
                    .keep(props)
            }
            Layout::PixelOffset { j, m, t_lo, t_hi } => {
                let a_r = (m * t_lo as i64 + j) as f64 - self.c_s;
                // o = x_t - x_v of the representative element.
                let o = self.lens_x(t_lo as f64).sub(Dd::prod(self.ds, a_r));
                let n = t_hi - t_lo + 1;
                self.offset_camera(
                    dof,
                    index,
                    j,
                    o,
                    [
                        self.lens_x(t_lo as f64 - 0.5),
                        self.lens_x(t_hi as f64 + 0.5),
                        self.lens_x((t_lo as f64 + t_hi as f64) * 0.5),
                    ],
                    Dd::prod(self.dp, n as f64),
                    n,
                    t_lo,
                )
                .0
                .keep(props)
            }
        }
    }

    /// The pixel-plane coordinates (pixels from the sensor centre) of the
    /// outer edges and the middle of pixels `v_lo..=v_hi`: exact
    /// half-integers.
    #[inline]
    fn pixel_coordinates(c_s: f64, v_lo: u32, v_hi: u32) -> [f64; 3] {
        [
            v_lo as f64 - c_s - 0.5,
            v_hi as f64 - c_s + 0.5,
            (v_lo as f64 + v_hi as f64) * 0.5 - c_s,
        ]
    }

    /// Whether camera `layout` is computed by the filtered evaluation with
    /// every property (`false`: it falls back to the compensated one).
    pub(crate) fn is_filtered(&self, layout: Layout) -> bool {
        match (layout, &self.fast) {
            (Layout::MicroLens { t, v_lo, v_hi }, Some(fast)) => fast
                .values(
                    t as f64 - self.c_p,
                    Self::pixel_coordinates(self.c_s, v_lo, v_hi),
                    filtered::Want::ALL,
                )
                .is_some(),
            _ => false,
        }
    }

    /// The focused camera of lens `t` by the filtered evaluation
    /// (`filtered`), or `None` when a value is not certified.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn lens_camera_filtered(
        &self,
        dof: DepthOfField,
        index: u32,
        t: u32,
        a: [f64; 3],
        n: u32,
        first: u32,
        props: Properties,
    ) -> Option<VirtualCamera> {
        let want = filtered::Want::of(props);
        let v = self.fast.as_ref()?.values(t as f64 - self.c_p, a, want)?;
        let nan = f64::NAN;
        let pick = |wanted: bool, x: f64| if wanted { x } else { nan };
        Some(self.focused_camera(
            dof,
            index,
            t,
            pick(want.centre, v.centre),
            v.q.map(|q| pick(want.sensor, q)),
            if want.slope_mid {
                arctan::atan(v.s[2])
            } else {
                nan
            },
            if want.slope_edges {
                angle_between(v.span, v.s[0], v.s[1])
            } else {
                nan
            },
            n,
            first,
        ))
    }

    /// Assembles the focused camera of lens `t` from its values: the centre's
    /// x (a slope at infinity), the sensor positions `[lo, hi, mid]`, the
    /// view direction and the angle of view.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn focused_camera(
        &self,
        dof: DepthOfField,
        index: u32,
        t: u32,
        centre_v: f64,
        [q_lo, q_hi, q_mid]: [f64; 3],
        view_direction: f64,
        angle_of_view: f64,
        n: u32,
        first: u32,
    ) -> VirtualCamera {
        let centre = match self.z_p {
            None => Position::AtInfinity { slope: centre_v },
            Some(z) => Position::Finite {
                x: centre_v,
                z: z.to_f64(),
            },
        };
        VirtualCamera {
            index,
            aperture: CameraAperture::MicroLens(t),
            centre,
            centre_nature: self.p_nature,
            aperture_pitch: self.d_p,
            sensor: VirtualSensor {
                plane: self.q_plane(),
                nature: self.q_nature,
                centre: q_mid,
                min: q_lo.min(q_hi),
                max: q_lo.max(q_hi),
                pixel_pitch: self.d_s,
                pixels: n,
                first_element: first,
            },
            view_direction,
            angle_of_view,
            depth_of_field: dof,
        }
    }

    /// The camera of the lens centred at `x_t` (lens-plane x, mm) whose
    /// paired pixels span the pixel-plane coordinates `[a_lo, a_hi]` (pixel
    /// units from the sensor centre, outer pixel edges) with the middle
    /// `a_mid`; also the chief-ray slopes of the two edges.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn lens_camera(
        &self,
        dof: DepthOfField,
        index: u32,
        t: u32,
        x_t: Dd,
        [a_lo, a_hi, a_mid]: [f64; 3],
        n: u32,
        first: u32,
    ) -> (VirtualCamera, f64, f64) {
        self.lens_camera_dd(
            dof,
            index,
            t,
            x_t,
            [Dd::from_f64(a_lo), Dd::from_f64(a_hi), Dd::from_f64(a_mid)],
            n,
            first,
        )
    }

    /// [`Terms::lens_camera`] with the pixel-plane coordinates in
    /// double-double (a cut's projected pixels); bit for bit
    /// [`Terms::lens_camera`] where they are `f64`s.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn lens_camera_dd(
        &self,
        dof: DepthOfField,
        index: u32,
        t: u32,
        x_t: Dd,
        [a_lo, a_hi, a_mid]: [Dd; 3],
        n: u32,
        first: u32,
    ) -> (VirtualCamera, f64, f64) {
        let k = &self.k;
        let centre_v = k.kp.mul(x_t).to_f64();
        let b_x = x_t.mul_f64(self.b);
        let s_x = k.s_b.mul(x_t);
        let at = |a: Dd| {
            let q = self.lens_image_of(b_x, a);
            let s = k.s_a.mul(a).sub(s_x).to_f64();
            (q, s)
        };
        let (q_lo, s_lo) = at(a_lo);
        let (q_hi, s_hi) = at(a_hi);
        let (q_mid, s_mid) = at(a_mid);
        let span = k.s_a.mul(a_hi.sub(a_lo)).to_f64();
        let cam = self.focused_camera(
            dof,
            index,
            t,
            centre_v,
            [q_lo, q_hi, q_mid],
            arctan::atan(s_mid),
            angle_between(span, s_lo, s_hi),
            n,
            first,
        );
        (cam, s_lo, s_hi)
    }

    /// The image on Q_W (its value there: mm, or a slope at infinity) of
    /// the pixel-plane coordinate `d_s a` (pixel units `a`) behind the lens
    /// centred at `x_t`: the point [`Terms::lens_camera`] images for its
    /// virtual sensor's ends.
    pub(crate) fn lens_image(&self, x_t: Dd, a: Dd) -> f64 {
        self.lens_image_of(x_t.mul_f64(self.b), a)
    }

    /// [`Terms::lens_image`] with `b x_t` given. The Q_W numerator
    /// `f_p d_s a - b x_t` first, then the singular factor: a near-zero
    /// value keeps its digits.
    #[inline]
    fn lens_image_of(&self, b_x: Dd, a: Dd) -> f64 {
        let k = &self.k;
        k.fp_ds.mul(a).sub(b_x).mul(k.kq).to_f64()
    }

    /// The chief-ray slope through lens `x_t` and pixel-plane coordinate
    /// `a` (pixel units) of a focused camera.
    pub(crate) fn lens_slope(&self, x_t: Dd, a: f64) -> f64 {
        self.k.s_a.mul_f64(a).sub(self.k.s_b.mul(x_t)).to_f64()
    }

    /// The afocal camera of element offset `o = x_t - x_v` (mm) whose
    /// lenses span the lens-plane points `[x_lo, x_hi]` (outer edges) with
    /// the middle `x_mid`, `width = x_hi - x_lo`; also the chief-ray slopes
    /// of the two edges.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn offset_camera(
        &self,
        dof: DepthOfField,
        index: u32,
        j: i64,
        o: Dd,
        [x_lo, x_hi, x_mid]: [Dd; 3],
        width: Dd,
        n: u32,
        first: u32,
    ) -> (VirtualCamera, f64, f64) {
        let k = &self.k;
        let g_o = self.g.mul(o);
        // P_W value and chief-ray slope of lens-plane point x.
        let at = |x: Dd| {
            let p = k.kp.mul(x).to_f64();
            let s = g_o.add(x.mul_f64(self.fp)).mul(k.inv_fpf).to_f64();
            (p, s)
        };
        let (p_lo, s_lo) = at(x_lo);
        let (p_hi, s_hi) = at(x_hi);
        let (p_mid, s_mid) = at(x_mid);
        // s_hi - s_lo = -width / f.
        let span = -(width.div(Dd::from_f64(self.f)).to_f64());
        let zf = self.front_focal.to_f64();
        let centre_nature = if zf >= self.h + self.l {
            Nature::Real
        } else {
            Nature::Virtual
        };
        let cam = VirtualCamera {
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
                centre: p_mid,
                min: p_lo.min(p_hi),
                max: p_lo.max(p_hi),
                pixel_pitch: self.d_p,
                pixels: n,
                first_element: first,
            },
            view_direction: arctan::atan(s_mid),
            angle_of_view: angle_between(span, s_lo, s_hi),
            depth_of_field: dof,
        };
        (cam, s_lo, s_hi)
    }

    /// The sub-aperture camera grouped by offset from the micro-image
    /// centres (projections of the exit-pupil centre at `e` mm in front of
    /// the lens plane through the lens centres) of an afocal array: `o` is
    /// the micro-image centre minus the pixel (mm, the same for every lens
    /// where the offsets are equal), the lenses span the lens-plane points
    /// `[x_lo, x_hi]` with the middle `x_mid`, `width = x_hi - x_lo`.
    ///
    /// With `b = f_p`, every chief ray of offset `o` crosses the exit-pupil
    /// plane at `X = e o / b`, whatever its lens: the camera's centre is
    /// the main lens's image of that point, on the entrance pupil, with
    /// `u_E = H - e`, `g_E = u_E - f`: `z = H + L + f u_E / g_E`,
    /// `x = -f X / g_E` (the slope `-X / f` at infinity when `g_E = 0`).
    /// The object-space chief-ray slope through lens-plane `x` is
    /// `-g o / (b f) + g_E x / (e f)`. The depth of field is the elements'
    /// (`dof`, the same as the Q_W grouping's).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn pupil_camera(
        &self,
        dof: DepthOfField,
        index: u32,
        j: i64,
        o: Dd,
        e: f64,
        [x_lo, x_hi, x_mid]: [Dd; 3],
        width: Dd,
        n: u32,
        first: u32,
    ) -> (VirtualCamera, f64, f64) {
        let u_e = Dd::diff(self.h, e);
        let g_e = u_e.sub(Dd::from_f64(self.f));
        let inv_bf = Dd::from_f64(1.0).div(Dd::prod(self.b, self.f));
        let k_x = g_e.div(Dd::prod(e, self.f));
        let g_o = self.g.mul(o).mul(inv_bf);
        let at = |x: Dd| {
            let p = self.k.kp.mul(x).to_f64();
            let s = k_x.mul(x).sub(g_o).to_f64();
            (p, s)
        };
        let (p_lo, s_lo) = at(x_lo);
        let (p_hi, s_hi) = at(x_hi);
        let (p_mid, s_mid) = at(x_mid);
        let span = k_x.mul(width).to_f64();
        // X = e o / b on the exit-pupil plane.
        let big_x = o.mul_f64(e).div(Dd::from_f64(self.b));
        let (centre, centre_nature, pitch) = if g_e.hi == 0.0 {
            (
                Position::AtInfinity {
                    slope: big_x.div(Dd::from_f64(self.f)).neg().to_f64(),
                },
                Nature::AtInfinity,
                -(Dd::prod(e, self.ds).div(Dd::prod(self.b, self.f)).to_f64()),
            )
        } else {
            let v = Dd::from_f64(self.f).mul(u_e).div(g_e);
            let k_c = Dd::from_f64(self.f).div(g_e).neg();
            let nature = if v.signum_ordering() == Ordering::Less {
                Nature::Virtual
            } else {
                Nature::Real
            };
            (
                Position::Finite {
                    x: k_c.mul(big_x).to_f64(),
                    z: Dd::sum(self.h, self.l).add(v).to_f64(),
                },
                nature,
                // o falls by d_s per offset step.
                k_c.mul(Dd::prod(e, self.ds))
                    .div(Dd::from_f64(self.b))
                    .neg()
                    .to_f64(),
            )
        };
        let cam = VirtualCamera {
            index,
            aperture: CameraAperture::PixelOffset(j),
            centre,
            centre_nature,
            aperture_pitch: pitch,
            sensor: VirtualSensor {
                plane: self.p_plane(),
                nature: self.p_nature,
                centre: p_mid,
                min: p_lo.min(p_hi),
                max: p_lo.max(p_hi),
                pixel_pitch: self.d_p,
                pixels: n,
                first_element: first,
            },
            view_direction: arctan::atan(s_mid),
            angle_of_view: angle_between(span, s_lo, s_hi),
            depth_of_field: dof,
        };
        (cam, s_lo, s_hi)
    }
}
