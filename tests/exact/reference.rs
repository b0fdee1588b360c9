//! The exact ECA of a micro-lens camera, from the imaging matrices alone.
//!
//! Conventions (docs/model.md, "Conventions"): MLA at `z = 0`, sensor at `z = -b`, main lens
//! back principal plane at `H_z`, front at `H_z + L_H`. Lens `t` (0-based) at
//! `x_t = t_p + d_p (t - (n_p-1)/2)`, pixel `v` at `x_v = d_s (v - (n_s-1)/2)`.
//! Pixel image `L_main · L_t · (x, -b, 1)`, micro-lens image
//! `L_main · (x, 0, 1)`.

use eca_core::spec::{AfocalCentre, CameraSpec};
use eca_core::{DofStatus, Nature};
use num_bigint::BigInt;
use num_traits::{One, Signed, ToPrimitive, Zero};

use super::geometry::{HP, M3, line_slope};
use super::rational::{Q, abs, ceil_i64, floor_i64, q, qi, qr};

/// Which ECA (docs/model.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// One camera per micro-lens, centred on P_W (`b ≠ f_p`).
    Focused,
    /// Afocal, one camera per pixel offset, centred on Q_W.
    AfocalQw,
    /// Afocal, one camera per micro-lens, centred on P_W.
    AfocalPw,
}

/// What a camera is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Micro-lens `t` with its paired pixels `v_lo..=v_hi`.
    Lens { t: i64, v_lo: i64, v_hi: i64 },
    /// Pixel offset `j` (pixels `m t + j`) over lenses `t_lo..=t_hi`.
    Offset {
        j: i64,
        m: i64,
        t_lo: i64,
        t_hi: i64,
    },
}

/// An exact extended real.
#[derive(Clone, Debug, PartialEq)]
pub enum Ext {
    /// `-∞`.
    NegInf,
    /// A finite value.
    Fin(Q),
    /// `+∞`.
    PosInf,
}

/// The exact depth of field.
#[derive(Clone, Debug, PartialEq)]
pub struct Dof {
    /// Near limit.
    pub near: Ext,
    /// Far limit.
    pub far: Ext,
    /// Total extent.
    pub total: Ext,
    /// Status.
    pub status: DofStatus,
}

/// One exact virtual camera.
#[derive(Clone, Debug)]
pub struct Camera {
    /// Its layout.
    pub layout: Layout,
    /// The centre (homogeneous).
    pub centre: HP,
    /// Nature of the centre plane.
    pub centre_nature: Nature,
    /// Signed image width of the camera aperture (lower edge → upper edge).
    pub aperture_pitch: Q,
    /// z of the virtual-sensor plane, `None` at infinity.
    pub sensor_z: Option<Q>,
    /// Nature of the sensor plane.
    pub sensor_nature: Nature,
    /// Image of the outer edge of the first virtual pixel (on-plane value).
    pub sensor_lo: Q,
    /// Image of the outer edge of the last virtual pixel.
    pub sensor_hi: Q,
    /// Centre of the extent.
    pub sensor_centre: Q,
    /// Signed virtual pixel pitch.
    pub pixel_pitch: Q,
    /// Number of virtual pixels.
    pub pixels: i64,
    /// First element imaged (pixel or lens index).
    pub first_element: i64,
    /// Slope of the line from the centre to the sensor centre (`None`:
    /// perpendicular to the axis).
    pub view_slope: Option<Q>,
    /// Slopes of the lines from the centre to the two sensor edges.
    pub edge_slopes: (Q, Q),
}

impl Camera {
    /// `(|s1 - s0|, 1 + s0 s1)`: the exact arguments of the angle of view's
    /// `atan2`.
    pub fn aov_args(&self) -> (Q, Q) {
        let (s0, s1) = &self.edge_slopes;
        (abs(&(s1 - s0)), Q::one() + s0 * s1)
    }
}

/// The exact inputs of a camera description.
#[derive(Clone, Debug)]
pub struct Inputs {
    pub ds: Q,
    pub ns: i64,
    pub dp: Q,
    pub fp: Q,
    pub np: i64,
    pub b: Q,
    pub tp: Q,
    /// `(f_H, H_z, L_H)`.
    pub main: Option<(Q, Q, Q)>,
    pub afocal_pw: bool,
}

impl Inputs {
    /// The exact values of a spec's `f64` inputs.
    pub fn of(spec: &CameraSpec) -> Inputs {
        Inputs {
            ds: q(spec.sensor.pixel_pitch),
            ns: spec.sensor.pixels,
            dp: q(spec.mla.pitch),
            fp: q(spec.mla.focal_length),
            np: spec.mla.lenses,
            b: q(spec.mla.sensor_distance),
            tp: q(spec.mla.shift),
            main: spec.main_lens.as_ref().map(|m| {
                (
                    q(m.focal_length),
                    q(m.position),
                    q(m.principal_plane_separation),
                )
            }),
            afocal_pw: spec.eca.afocal_centre == AfocalCentre::Pw,
        }
    }

    /// `x_t` for any integer `t`.
    pub fn lens_x(&self, t: i64) -> Q {
        &self.tp + &self.dp * qr(2 * t - self.np + 1, 2)
    }

    /// `x_v` for any integer `v`.
    pub fn pixel_x(&self, v: i64) -> Q {
        &self.ds * qr(2 * v - self.ns + 1, 2)
    }
}

/// The exact ECA.
pub struct Eca {
    pub inp: Inputs,
    pub kind: Kind,
    /// `L_main` (identity without a main lens).
    pub main: M3,
    /// z of the exit principal plane of the main optics (0 without).
    pub exit_z: Q,
    /// The lens of each pixel under the straight-behind rule.
    pub lens_of_pixel: Vec<Option<i64>>,
    /// Lenses with at least one paired pixel.
    pub lens_range: Option<(i64, i64)>,
    /// The cameras' layouts, in index order.
    pub layouts: Vec<Layout>,
    /// Afocal Q_W grid `(m, base)`.
    pub grid: Option<(i64, i64)>,
}

/// The plane report.
#[derive(Clone, Debug)]
pub struct Planes {
    pub p_z: Option<Q>,
    pub p_nature: Nature,
    pub q_z: Option<Q>,
    pub q_nature: Nature,
    pub q_front_focal: bool,
    pub front_focal_plane: Option<Q>,
}

fn nature(z: &Option<Q>, exit_z: &Q) -> Nature {
    match z {
        None => Nature::AtInfinity,
        Some(z) if z >= exit_z => Nature::Real,
        Some(_) => Nature::Virtual,
    }
}

impl Eca {
    /// Pairs, groups and builds the matrices of `spec` (which must validate).
    pub fn new(spec: &CameraSpec) -> Eca {
        let inp = Inputs::of(spec);
        let afocal = inp.b == inp.fp;
        let kind = match (afocal, inp.afocal_pw) {
            (false, _) => Kind::Focused,
            (true, false) => Kind::AfocalQw,
            (true, true) => Kind::AfocalPw,
        };
        let (main, exit_z) = match &inp.main {
            Some((f, h, l)) => (M3::lens(f, &Q::zero(), h, l), h + l),
            None => (M3::identity(), Q::zero()),
        };
        // Straight behind: x_t - d_p/2 <= x_v < x_t + d_p/2, i.e.
        // t = ⌊(x_v - t_p)/d_p + n_p/2⌋ = ⌊α (2v - n_s + 1) + β⌋ with
        // α = d_s/(2 d_p), β = n_p/2 - t_p/d_p; evaluated over one common
        // integer denominator (fast), then the defining inequalities are
        // checked exactly wherever the lens changes.
        let alpha = &inp.ds / (&inp.dp * qi(2));
        let beta = qr(inp.np, 2) - &inp.tp / &inp.dp;
        let den: BigInt = alpha.denom() * beta.denom();
        let an: BigInt = alpha.numer() * beta.denom();
        let bn: BigInt = beta.numer() * alpha.denom();
        let cells: Vec<i64> = (0..inp.ns)
            .map(|v| {
                let num = &an * BigInt::from(2 * v - inp.ns + 1) + &bn;
                let t = &num / &den;
                let t = if (&num - &t * &den).is_negative() {
                    t - 1
                } else {
                    t
                };
                t.to_i64()
                    .unwrap_or_else(|| panic!("lens index out of range"))
            })
            .collect();
        let half = &inp.dp / qi(2);
        let inside = |v: i64, t: i64| {
            let xv = inp.pixel_x(v);
            let xt = inp.lens_x(t);
            &xt - &half <= xv && xv < &xt + &half
        };
        for v in 0..inp.ns as usize {
            let changes = v == 0 || cells[v] != cells[v - 1] || v + 1 == inp.ns as usize;
            if changes {
                assert!(inside(v as i64, cells[v]), "pairing of pixel {v}");
                if v > 0 {
                    assert!(
                        inside(v as i64 - 1, cells[v - 1]),
                        "pairing of pixel {}",
                        v - 1
                    );
                    assert!(!inside(v as i64 - 1, cells[v]) || cells[v] == cells[v - 1]);
                }
            }
        }
        let lens_of_pixel: Vec<Option<i64>> = cells
            .into_iter()
            .map(|t| (0..inp.np).contains(&t).then_some(t))
            .collect();
        let paired: Vec<i64> = lens_of_pixel.iter().flatten().copied().collect();
        let lens_range = paired.first().zip(paired.last()).map(|(&a, &b)| (a, b));
        let mut grid = None;
        let layouts = match kind {
            Kind::Focused | Kind::AfocalPw => {
                let mut out: Vec<Layout> = Vec::new();
                for (v, t) in lens_of_pixel.iter().enumerate() {
                    let Some(t) = *t else { continue };
                    let v = v as i64;
                    match out.last_mut() {
                        Some(Layout::Lens { t: lt, v_hi, .. }) if *lt == t => *v_hi = v,
                        _ => out.push(Layout::Lens {
                            t,
                            v_lo: v,
                            v_hi: v,
                        }),
                    }
                }
                out
            }
            Kind::AfocalQw => {
                let (lr0, lr1) = lens_range.expect("validated camera has a paired lens");
                let m = floor_i64(&(&inp.dp / &inp.ds + qr(1, 2))).max(1);
                let mid = (inp.np / 2).clamp(lr0, lr1);
                // First pixel (any index) at or after the lower edge of the
                // reference lens.
                let lower = inp.lens_x(mid) - &inp.dp / qi(2);
                let v0 = ceil_i64(&(lower / &inp.ds + qr(inp.ns - 1, 2)));
                let base = v0 - m * mid;
                grid = Some((m, base));
                (base..base + m)
                    .filter_map(|j| {
                        // Lenses t with 0 <= m t + j <= n_s - 1, 0 <= t < n_p.
                        let t_lo = ceil_i64(&qr(-j, m)).max(0);
                        let t_hi = floor_i64(&qr(inp.ns - 1 - j, m)).min(inp.np - 1);
                        (t_lo <= t_hi).then_some(Layout::Offset { j, m, t_lo, t_hi })
                    })
                    .collect()
            }
        };
        Eca {
            inp,
            kind,
            main,
            exit_z,
            lens_of_pixel,
            lens_range,
            layouts,
            grid,
        }
    }

    /// Number of cameras.
    pub fn len(&self) -> usize {
        self.layouts.len()
    }

    /// Whether the ECA has no camera.
    pub fn is_empty(&self) -> bool {
        self.layouts.is_empty()
    }

    /// `L_main · L_t`.
    pub fn full_matrix(&self, t: i64) -> M3 {
        let lt = M3::lens(&self.inp.fp, &self.inp.lens_x(t), &Q::zero(), &Q::zero());
        self.main.mul(&lt)
    }

    /// Image of the lens-plane point `x` (micro-lens image).
    pub fn lens_image(&self, x: Q) -> HP {
        self.main.apply(&HP::at(x, Q::zero()))
    }

    /// Image of the pixel-plane point `x` through lens matrix `full`.
    pub fn pixel_image(&self, full: &M3, x: Q) -> HP {
        full.apply(&HP::at(x, -&self.inp.b))
    }

    /// The pixels `(first, last)` of lens `t` under this ECA's grouping.
    pub fn pixels_of_lens(&self, t: i64) -> Option<(i64, i64)> {
        match self.grid {
            Some((m, base)) => {
                let lo = (m * t + base).max(0);
                let hi = (m * t + base + m - 1).min(self.inp.ns - 1);
                (lo <= hi).then_some((lo, hi))
            }
            None => {
                let mut it = self
                    .lens_of_pixel
                    .iter()
                    .enumerate()
                    .filter(|(_, l)| **l == Some(t))
                    .map(|(v, _)| v as i64);
                let lo = it.next()?;
                Some((lo, it.next_back().unwrap_or(lo)))
            }
        }
    }

    /// Camera `i`, exactly.
    pub fn camera(&self, i: usize) -> Camera {
        let layout = self.layouts[i];
        let inp = &self.inp;
        let two = qi(2);
        let (centre, ap_lo, ap_hi, s_lo, s_hi, n, first) = match layout {
            Layout::Lens { t, v_lo, v_hi } => {
                let xt = inp.lens_x(t);
                let full = self.full_matrix(t);
                let hd = &inp.dp / &two;
                let hs = &inp.ds / &two;
                (
                    self.lens_image(xt.clone()),
                    self.lens_image(&xt - &hd),
                    self.lens_image(&xt + &hd),
                    self.pixel_image(&full, inp.pixel_x(v_lo) - &hs),
                    self.pixel_image(&full, inp.pixel_x(v_hi) + &hs),
                    v_hi - v_lo + 1,
                    v_lo,
                )
            }
            Layout::Offset { j, m, t_lo, t_hi } => {
                let v_r = m * t_lo + j;
                let full = self.full_matrix(t_lo);
                let xv = inp.pixel_x(v_r);
                let hd = &inp.dp / &two;
                let hs = &inp.ds / &two;
                (
                    self.pixel_image(&full, xv.clone()),
                    self.pixel_image(&full, &xv - &hs),
                    self.pixel_image(&full, &xv + &hs),
                    self.lens_image(inp.lens_x(t_lo) - &hd),
                    self.lens_image(inp.lens_x(t_hi) + &hd),
                    t_hi - t_lo + 1,
                    t_lo,
                )
            }
        };
        let centre_z = centre.plane_z();
        let sensor_z = s_lo.plane_z();
        assert_eq!(sensor_z, s_hi.plane_z(), "sensor edges on one plane");
        assert_eq!(centre_z, ap_lo.plane_z(), "aperture on the centre plane");
        assert_eq!(centre_z, ap_hi.plane_z(), "aperture on the centre plane");
        let lo = s_lo.on_plane();
        let hi = s_hi.on_plane();
        let mid = (&lo + &hi) / &two;
        // The sensor-centre point: on the sensor plane at `mid` (a direction
        // when the plane is at infinity).
        let mid_pt = match &sensor_z {
            Some(z) => HP::at(mid.clone(), z.clone()),
            None => HP {
                x: mid.clone(),
                z: Q::one(),
                w: Q::zero(),
            },
        };
        let slope = |p: &HP| {
            line_slope(&centre, p).unwrap_or_else(|| panic!("line perpendicular to the axis"))
        };
        let edge_slopes = (slope(&s_lo), slope(&s_hi));
        Camera {
            layout,
            centre_nature: nature(&centre_z, &self.exit_z),
            aperture_pitch: ap_hi.on_plane() - ap_lo.on_plane(),
            sensor_nature: nature(&sensor_z, &self.exit_z),
            sensor_z,
            pixel_pitch: (&hi - &lo) / qi(n),
            sensor_lo: lo,
            sensor_hi: hi,
            sensor_centre: mid,
            pixels: n,
            first_element: first,
            view_slope: line_slope(&centre, &mid_pt),
            edge_slopes,
            centre,
        }
    }

    /// The plane report.
    pub fn planes(&self) -> Planes {
        let p = self.lens_image(Q::zero());
        let full = self.full_matrix(0);
        let qq = self.pixel_image(&full, self.inp.pixel_x(0));
        let p_z = p.plane_z();
        let q_z = qq.plane_z();
        Planes {
            p_nature: nature(&p_z, &self.exit_z),
            q_nature: nature(&q_z, &self.exit_z),
            p_z,
            q_z,
            q_front_focal: self.inp.main.is_some() && self.kind != Kind::Focused,
            front_focal_plane: self.inp.main.as_ref().map(|(f, h, l)| h + l + f),
        }
    }

    /// The signed pitches `(D_p, D_s)` of the micro-lens images per +1 lens
    /// index and of the pixel images per +1 pixel index (through the middle
    /// lens).
    pub fn pitches(&self) -> (Q, Q) {
        let d_p = self.lens_image(self.inp.lens_x(1)).on_plane()
            - self.lens_image(self.inp.lens_x(0)).on_plane();
        let full = self.full_matrix(self.inp.np / 2);
        let d_s = self.pixel_image(&full, self.inp.pixel_x(1)).on_plane()
            - self.pixel_image(&full, self.inp.pixel_x(0)).on_plane();
        (d_p, d_s)
    }
}

/// The depth of field of a camera (docs/model.md, `properties.rs` docs).
pub fn depth_of_field(cam: &Camera) -> Dof {
    let a = abs(&cam.aperture_pitch);
    let p = abs(&cam.pixel_pitch);
    let two = qi(2);
    match (cam.centre.plane_z(), cam.sensor_z.clone()) {
        (Some(zc), Some(zs)) => {
            let l = &zc - &zs;
            let near = Ext::Fin(&zs + &p * &l / (&a + &p));
            if a > p {
                let far = &zs - &p * &l / (&a - &p);
                let total = abs(&(&two * &a * &p * &l / (&a * &a - &p * &p)));
                Dof {
                    near,
                    far: Ext::Fin(far),
                    total: Ext::Fin(total),
                    status: DofStatus::Finite,
                }
            } else if a == p {
                // Far limit at infinity, on the side of the sensor away from
                // the camera.
                let far = if l.is_positive() {
                    Ext::NegInf
                } else {
                    Ext::PosInf
                };
                Dof {
                    near,
                    far,
                    total: Ext::PosInf,
                    status: DofStatus::Hyperfocal,
                }
            } else {
                // The gap of unsharpness around the centre, lower z first
                // (as with the sensor at infinity, which has no side).
                let Ext::Fin(n) = near else { unreachable!() };
                let f = &zs + &p * &l / (&p - &a);
                let (lo, hi) = if f < n { (f, n) } else { (n, f) };
                Dof {
                    near: Ext::Fin(lo),
                    far: Ext::Fin(hi),
                    total: Ext::PosInf,
                    status: DofStatus::Infinite,
                }
            }
        }
        // Camera at infinity, angular aperture a: |z - z_s| <= p / a.
        (None, Some(zs)) => {
            let half = &p / &a;
            Dof {
                near: Ext::Fin(&zs - &half),
                far: Ext::Fin(&zs + &half),
                total: Ext::Fin(&two * &half),
                status: DofStatus::Finite,
            }
        }
        // Sensor at infinity, angular pixel p: gap |z - z_c| < a / p.
        (Some(zc), None) => {
            let half = &a / &p;
            Dof {
                near: Ext::Fin(&zc - &half),
                far: Ext::Fin(&zc + &half),
                total: Ext::PosInf,
                status: DofStatus::Infinite,
            }
        }
        (None, None) => panic!("both planes at infinity"),
    }
}
