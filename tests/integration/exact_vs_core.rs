//! eca-core against the exact-rational reference ([`crate::exact`]).
//!
//! Every per-camera quantity, the depth of field, the pitches and the plane
//! report of eca-core are compared with the exact values rounded once to
//! `f64`:
//!
//! * the default path ([`Eca::camera`], closed form with compensated
//!   arithmetic) in **ulps**, at most [`CF_MAX_ULPS`] for every quantity;
//! * the plain-`f64` matrix path ([`Method::Matrix`]) in relative error, at
//!   most [`MATRIX_REL_REGULAR`] away from singularities and on exactly
//!   singular dyadic configurations, [`MATRIX_REL_NEAR`] within 1e-9 of a
//!   singularity (closer than that its errors are measured and reported, not
//!   bounded);
//! * every exact classification (plane at infinity, natures, depth-of-field
//!   status, pairing, camera counts, layouts) must agree exactly, for the
//!   matrix path too except within ~1e-12 of a singularity (its
//!   disagreements there are reported).
//!
//! Without a main lens there is no closed form; the default path is the
//! matrix path and is held to the matrix tolerance.
//!
//! Run with `--nocapture` to see the measured maxima per quantity.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use eca_core::eca::LensPosition;
use eca_core::properties::CameraAperture;
use eca_core::spec::{AfocalCentre, CameraSpec, Configuration};
use eca_core::{
    DepthOfField, Eca, EcaKind, ExtReal, Method, PlaneReport, PlaneZ, Position, VirtualCamera,
};
use num_traits::Zero;

use crate::exact::rational::{Q, q, qi, rel_err, to_f64, ulps};
use crate::exact::reference::{self as exact, Ext, Kind, Layout};
pub use eca_tests::stress_set::{
    afocal_hyperfocal_positions, at_h, focused_hyperfocal_positions, q_infinity_position, with_main,
};

/// Largest ulp error accepted from the closed-form (default) path.
pub const CF_MAX_ULPS: u64 = 4;
/// Largest error, in ulps, of a camera the default path's filter certifies
/// (its derivation: `eca_core::eca::closed_form::filtered`, docs/accuracy.md).
pub const FILTERED_MAX_ULPS: u64 = 2;
/// Largest relative error accepted from the matrix path away from
/// singularities (and exactly at them, with dyadic inputs).
pub const MATRIX_REL_REGULAR: f64 = 1e-12;
/// Largest relative error accepted from the matrix path within 1e-9
/// (relative) of a singularity.
pub const MATRIX_REL_NEAR: f64 = 1e-4;
/// Within 1e-9 of a singularity the matrix path's relative error is bounded
/// by `MATRIX_VERY_NEAR_K · u / ε`, `ε` the configuration's relative distance
/// from the singular value and `u` the unit roundoff: the quantity is a
/// difference that cancels to `ε` of its terms, each carrying a few
/// roundings. The largest `rel · ε / u` the stress sets measure is about
/// 420 (`dof.far` at an afocal hyperfocal position, ε = 1e-14); values that
/// are infinite on one side only are classification differences, reported
/// separately.
pub const MATRIX_VERY_NEAR_K: f64 = 1e3;

/// How close a configuration is to a singularity: its [`Class`] and its
/// relative distance `eps` from the singular value.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    pub class: Class,
    pub eps: f64,
}

impl Class {
    /// This class at relative distance `eps` from the singularity.
    pub fn at(self, eps: f64) -> Placement {
        Placement { class: self, eps }
    }
}

impl From<Class> for Placement {
    /// A class without a measured distance: the nearest the class allows
    /// (the weakest bound).
    fn from(class: Class) -> Placement {
        let eps = match class {
            Class::Regular => 1e-2,
            Class::ExactSingular => 0.0,
            Class::Near => 1e-9,
            Class::VeryNear => f64::EPSILON,
        };
        Placement { class, eps }
    }
}

/// How close a configuration is to a singularity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// Away from every singularity.
    Regular,
    /// Exactly at a singularity (dyadic inputs).
    ExactSingular,
    /// Within 1e-9 (relative) of one.
    Near,
    /// Within 1e-12 or a few ulps of one.
    VeryNear,
}

/// Which cameras to check.
#[derive(Clone, Copy, Debug)]
pub enum Which {
    All,
    /// 0, 1, middle, last - 1, last.
    Spread,
}

/// One configuration under test.
pub struct Config {
    pub name: String,
    pub spec: CameraSpec,
    pub which: Which,
    pub class: Class,
    /// Relative distance from the nearest singular value.
    pub eps: f64,
}

impl Config {
    pub fn new(name: impl Into<String>, spec: CameraSpec, at: impl Into<Placement>) -> Config {
        let at = at.into();
        Config {
            name: name.into(),
            spec,
            which: Which::Spread,
            class: at.class,
            eps: at.eps,
        }
    }
}

/// Running maxima of one error measure per quantity.
#[derive(Default)]
pub struct Stats {
    max: BTreeMap<&'static str, (f64, String)>,
}

impl Stats {
    fn record(&mut self, name: &'static str, err: f64, ctx: &dyn Fn() -> String) {
        let e = self.max.entry(name).or_insert((0.0, String::new()));
        if e.1.is_empty() || err > e.0 {
            *e = (err, ctx());
        }
    }

    fn table(&self, title: &str) -> String {
        let mut s = format!("{title}\n");
        for (k, (v, w)) in &self.max {
            let _ = writeln!(s, "  {k:<24} {v:>12.3e}   at {w}");
        }
        s
    }
}

/// Collected measurements and failures.
#[derive(Default)]
pub struct Harness {
    /// Closed form, ulps.
    pub cf: Stats,
    /// Matrix path, relative error, by class.
    pub mx: BTreeMap<&'static str, Stats>,
    /// Classification disagreements of the matrix path near singularities
    /// (reported, not failures).
    pub mx_class_notes: Vec<String>,
    /// Matrix path within 1e-9 of a singularity: the largest
    /// `rel · ε / u` (asserted at most [`MATRIX_VERY_NEAR_K`]).
    pub mx_very_near: Stats,
    pub failures: Vec<String>,
    pub cameras_checked: usize,
    /// Cameras the default path's filter certified (each checked against
    /// [`FILTERED_MAX_ULPS`]).
    pub filtered: usize,
}

fn class_key(c: Class) -> &'static str {
    match c {
        Class::Regular => "regular",
        Class::ExactSingular => "exact-singular",
        Class::Near => "near (1e-9)",
        Class::VeryNear => "very near (<=1e-12)",
    }
}

fn ext_f64(e: &Ext) -> f64 {
    match e {
        Ext::NegInf => f64::NEG_INFINITY,
        Ext::Fin(v) => to_f64(v),
        Ext::PosInf => f64::INFINITY,
    }
}

fn ext_real_f64(e: ExtReal) -> f64 {
    e.to_f64()
}

/// A quantity to compare: name, exact value rounded to f64, core value, and
/// the magnitude under which the matrix path's relative error is measured
/// against an absolute floor.
#[derive(Clone, Copy)]
struct Val {
    name: &'static str,
    exact: f64,
    got: f64,
    floor: f64,
}

/// Every f64 of a camera, named (for NaN checks and comparisons).
pub fn camera_fields(c: &VirtualCamera) -> Vec<(&'static str, f64)> {
    let mut v = Vec::new();
    match c.centre {
        Position::Finite { x, z } => {
            v.push(("centre.x", x));
            v.push(("centre.z", z));
        }
        Position::AtInfinity { slope } => v.push(("centre.slope", slope)),
    }
    v.push(("aperture_pitch", c.aperture_pitch));
    if let PlaneZ::Finite(z) = c.sensor.plane {
        v.push(("sensor.z", z));
    }
    v.push(("sensor.centre", c.sensor.centre));
    v.push(("sensor.min", c.sensor.min));
    v.push(("sensor.max", c.sensor.max));
    v.push(("sensor.pixel_pitch", c.sensor.pixel_pitch));
    v.push(("view_direction", c.view_direction));
    v.push(("angle_of_view", c.angle_of_view));
    v.extend(dof_fields(&c.depth_of_field));
    v
}

/// Every f64 of a depth of field.
pub fn dof_fields(d: &DepthOfField) -> Vec<(&'static str, f64)> {
    vec![
        ("dof.near", ext_real_f64(d.near)),
        ("dof.far", ext_real_f64(d.far)),
        ("dof.total", ext_real_f64(d.total)),
    ]
}

/// Every f64 of a plane report.
pub fn plane_fields(p: &PlaneReport) -> Vec<(&'static str, f64)> {
    let mut v = vec![
        ("planes.p_w.z", p.p_w.z.to_f64()),
        ("planes.q_w.z", p.q_w.z.to_f64()),
    ];
    if let Some(f) = p.front_focal_plane {
        v.push(("planes.front_focal", f));
    }
    v
}

/// Panics if any f64 is NaN.
pub fn assert_no_nan(ctx: &str, fields: &[(&'static str, f64)]) {
    for (k, x) in fields {
        assert!(!x.is_nan(), "{ctx}: {k} is NaN");
    }
}

fn expected_camera_vals(e: &exact::Camera, d: &exact::Dof, c: &VirtualCamera) -> Vec<Val> {
    let mut out = Vec::new();
    let ap = to_f64(&e.aperture_pitch).abs();
    let width = to_f64(&(&e.sensor_hi - &e.sensor_lo)).abs();
    let mut push = |name, exact: f64, got: f64, floor: f64| {
        out.push(Val {
            name,
            exact,
            got,
            floor,
        })
    };
    match (e.centre.plane_z(), c.centre) {
        (Some(z), Position::Finite { x: cx, z: cz }) => {
            push("centre.x", to_f64(&e.centre.on_plane()), cx, ap);
            push("centre.z", to_f64(&z), cz, 0.0);
        }
        (None, Position::AtInfinity { slope }) => {
            push("centre.slope", to_f64(&e.centre.on_plane()), slope, ap);
        }
        _ => {} // reported as a classification failure
    }
    push(
        "aperture_pitch",
        to_f64(&e.aperture_pitch),
        c.aperture_pitch,
        0.0,
    );
    if let (Some(z), PlaneZ::Finite(cz)) = (&e.sensor_z, c.sensor.plane) {
        push("sensor.z", to_f64(z), cz, 0.0);
    }
    let (lo, hi) = if e.sensor_lo <= e.sensor_hi {
        (&e.sensor_lo, &e.sensor_hi)
    } else {
        (&e.sensor_hi, &e.sensor_lo)
    };
    push("sensor.min", to_f64(lo), c.sensor.min, width);
    push("sensor.max", to_f64(hi), c.sensor.max, width);
    push(
        "sensor.centre",
        to_f64(&e.sensor_centre),
        c.sensor.centre,
        width,
    );
    push(
        "sensor.pixel_pitch",
        to_f64(&e.pixel_pitch),
        c.sensor.pixel_pitch,
        0.0,
    );
    let aov = {
        let (n, d) = e.aov_args();
        to_f64(&n).atan2(to_f64(&d))
    };
    let vd = match &e.view_slope {
        Some(s) => to_f64(s).atan(),
        None => std::f64::consts::FRAC_PI_2.copysign(c.view_direction),
    };
    // The natural scale of a view direction: the angle of view, or the
    // angular aperture for a camera at infinity (whose angle of view is 0).
    let vd_floor = if e.centre.at_infinity() { ap } else { aov };
    push("view_direction", vd, c.view_direction, vd_floor);
    push("angle_of_view", aov, c.angle_of_view, 0.0);
    out.extend(dof_vals(d, &c.depth_of_field));
    out
}

fn dof_vals(d: &exact::Dof, c: &DepthOfField) -> Vec<Val> {
    let total = ext_f64(&d.total);
    let fl = if total.is_finite() { total.abs() } else { 0.0 };
    vec![
        Val {
            name: "dof.near",
            exact: ext_f64(&d.near),
            got: c.near.to_f64(),
            floor: fl,
        },
        Val {
            name: "dof.far",
            exact: ext_f64(&d.far),
            got: c.far.to_f64(),
            floor: fl,
        },
        Val {
            name: "dof.total",
            exact: total,
            got: c.total.to_f64(),
            floor: 0.0,
        },
    ]
}

/// Exact classifications of a camera: `Err(description)` on disagreement.
fn classify_camera(
    e: &exact::Camera,
    d: &exact::Dof,
    c: &VirtualCamera,
    index: usize,
) -> Vec<String> {
    let mut bad = Vec::new();
    let mut want = |ok: bool, what: String| {
        if !ok {
            bad.push(what)
        }
    };
    want(
        c.index as usize == index,
        format!("index {} != {index}", c.index),
    );
    let centre_inf = e.centre.at_infinity();
    want(
        matches!(c.centre, Position::AtInfinity { .. }) == centre_inf,
        format!(
            "centre at infinity: exact {centre_inf}, core {:?}",
            c.centre
        ),
    );
    want(
        c.centre_nature == e.centre_nature,
        format!(
            "centre nature {:?} != {:?}",
            c.centre_nature, e.centre_nature
        ),
    );
    want(
        c.sensor.plane.is_at_infinity() == e.sensor_z.is_none(),
        format!(
            "sensor at infinity: exact {}, core {:?}",
            e.sensor_z.is_none(),
            c.sensor.plane
        ),
    );
    want(
        c.sensor.nature == e.sensor_nature,
        format!(
            "sensor nature {:?} != {:?}",
            c.sensor.nature, e.sensor_nature
        ),
    );
    want(
        c.sensor.pixels as i64 == e.pixels,
        format!("pixels {} != {}", c.sensor.pixels, e.pixels),
    );
    want(
        c.sensor.first_element as i64 == e.first_element,
        format!(
            "first element {} != {}",
            c.sensor.first_element, e.first_element
        ),
    );
    let aperture = match e.layout {
        Layout::Lens { t, .. } => CameraAperture::MicroLens(t as u32),
        Layout::Offset { j, .. } => CameraAperture::PixelOffset(j),
    };
    want(
        c.aperture == aperture,
        format!("aperture {:?} != {aperture:?}", c.aperture),
    );
    want(
        c.depth_of_field.status == d.status,
        format!("dof status {:?} != {:?}", c.depth_of_field.status, d.status),
    );
    want(
        c.depth_of_field.near.is_infinite() == !matches!(d.near, Ext::Fin(_))
            && c.depth_of_field.far.is_infinite() == !matches!(d.far, Ext::Fin(_))
            && c.depth_of_field.total.is_infinite() == !matches!(d.total, Ext::Fin(_)),
        format!("dof infinities {:?} vs {d:?}", c.depth_of_field),
    );
    bad
}

fn subset(len: usize, which: Which) -> Vec<usize> {
    let mut v: Vec<usize> = match which {
        Which::All => (0..len).collect(),
        Which::Spread => vec![0, 1, len / 2, len.saturating_sub(2), len.saturating_sub(1)],
    };
    v.retain(|&i| i < len);
    v.sort_unstable();
    v.dedup();
    v
}

impl Harness {
    fn fail(&mut self, ctx: &str, what: impl std::fmt::Display) {
        self.failures.push(format!("{ctx}: {what}"));
    }

    fn compare(&mut self, ctx: &str, cfg: &Config, vals: &[Val], matrix: bool) {
        let class = cfg.class;
        // An infinite depth of field reports its gap in increasing z. Within
        // an ulp of a hyperfocal position the plain-f64 matrix path can get
        // the sign of p - A wrong, which moves its far edge to the other side
        // of the centre and with it the order: the matrix path's gap is
        // compared as the unordered pair it is (the closed form, in order).
        let mut owned;
        let mut vals = vals;
        let pos = |n: &str| vals.iter().position(|v| v.name == n);
        if matrix && let (Some(i), Some(j)) = (pos("dof.near"), pos("dof.far")) {
            let (a, b) = (vals[i], vals[j]);
            let straight = rel_err(a.got, a.exact, a.floor).max(rel_err(b.got, b.exact, b.floor));
            let swapped = rel_err(b.got, a.exact, a.floor).max(rel_err(a.got, b.exact, b.floor));
            if swapped < straight {
                owned = vals.to_vec();
                owned[i].got = b.got;
                owned[j].got = a.got;
                vals = &owned;
            }
        }
        for v in vals {
            if v.got.is_nan() {
                self.fail(ctx, format!("{} is NaN", v.name));
                continue;
            }
            if matrix {
                let err = rel_err(v.got, v.exact, v.floor);
                let c = || format!("{ctx} (exact {:e}, got {:e})", v.exact, v.got);
                if class == Class::VeryNear && v.exact.is_finite() && v.got.is_finite() {
                    let scaled = err * cfg.eps.max(f64::EPSILON) / (0.5 * f64::EPSILON);
                    self.mx_very_near.record(v.name, scaled, &c);
                }
                self.mx
                    .entry(class_key(class))
                    .or_default()
                    .record(v.name, err, &c);
            } else {
                let u = ulps(v.got, v.exact) as f64;
                let c = || format!("{ctx} (exact {:e}, got {:e})", v.exact, v.got);
                self.cf.record(v.name, u, &c);
            }
        }
    }

    /// Checks one configuration: pairing, counts, planes, DOF, pitches and
    /// the selected cameras by both methods.
    pub fn check(&mut self, cfg: &Config) {
        let ctx = cfg.name.as_str();
        let camera = match cfg.spec.validate() {
            Ok(c) => c,
            Err(e) => {
                self.fail(ctx, format!("does not validate: {e}"));
                return;
            }
        };
        let eca = Eca::new(&camera);
        let r = exact::Eca::new(&cfg.spec);
        // The matrix path must classify exactly except within ~1e-12 of a
        // singularity, where plain f64 cannot.
        let strict_matrix = cfg.class != Class::VeryNear;

        // Kind, counts, pairing.
        let kind = match r.kind {
            Kind::Focused => EcaKind::Focused,
            Kind::AfocalQw => EcaKind::AfocalQw,
            Kind::AfocalPw => EcaKind::AfocalPw,
        };
        if eca.kind() != kind {
            self.fail(ctx, format!("kind {:?} != {kind:?}", eca.kind()));
        }
        if eca.len() != r.len() {
            self.fail(ctx, format!("camera count {} != {}", eca.len(), r.len()));
            return;
        }
        let conf = if r.inp.b < r.inp.fp {
            Configuration::Galilean
        } else if r.inp.b > r.inp.fp {
            Configuration::Keplerian
        } else {
            Configuration::Afocal
        };
        if camera.configuration() != conf {
            self.fail(ctx, format!("configuration {:?}", camera.configuration()));
        }
        for (v, t) in r.lens_of_pixel.iter().enumerate() {
            let core = camera.lens_of_pixel(v as u32).map(i64::from);
            if core != *t {
                self.fail(
                    ctx,
                    format!("lens of pixel {v}: core {core:?}, exact {t:?}"),
                );
            }
        }
        let core_range = camera
            .paired_lens_range()
            .map(|(a, b)| (i64::from(a), i64::from(b)));
        if core_range != r.lens_range {
            self.fail(
                ctx,
                format!("paired lens range {core_range:?} != {:?}", r.lens_range),
            );
        }
        for t in 0..r.inp.np {
            let core = eca
                .sensor_side()
                .pixels_of_lens(t as u32)
                .map(|(a, b)| (i64::from(a), i64::from(b)));
            let want = r.pixels_of_lens(t);
            if core != want {
                self.fail(
                    ctx,
                    format!("pixels of lens {t}: core {core:?}, exact {want:?}"),
                );
            }
        }
        for (i, l) in r.layouts.iter().enumerate() {
            let elems: Vec<(u32, u32)> = eca.camera_elements(i).collect();
            let want: Vec<(u32, u32)> = match *l {
                Layout::Lens { t, v_lo, v_hi } => {
                    (v_lo..=v_hi).map(|v| (t as u32, v as u32)).collect()
                }
                Layout::Offset { j, m, t_lo, t_hi } => (t_lo..=t_hi)
                    .map(|t| (t as u32, (m * t + j) as u32))
                    .collect(),
            };
            if elems != want {
                self.fail(ctx, format!("elements of camera {i} differ"));
            }
        }

        // Two-aperture elements of a few pixels: same lens as the grouping,
        // images equal to the exact ones (matrix path, projective distance).
        for v in [0, r.inp.ns / 3, r.inp.ns / 2, r.inp.ns - 1] {
            let lens = (0..r.inp.np).find(|&t| {
                r.pixels_of_lens(t)
                    .is_some_and(|(lo, hi)| lo <= v && v <= hi)
            });
            let el = eca.element(v as u32);
            if el.map(|e| i64::from(e.lens)) != lens {
                self.fail(
                    ctx,
                    format!("element({v}) lens {:?} != {lens:?}", el.map(|e| e.lens)),
                );
                continue;
            }
            let (Some(el), Some(t)) = (el, lens) else {
                continue;
            };
            if !matches!(cfg.class, Class::Regular | Class::ExactSingular) {
                continue;
            }
            let full = r.full_matrix(t);
            let hd = &r.inp.dp / qi(2);
            let hs = &r.inp.ds / qi(2);
            let (xt, xv) = (r.inp.lens_x(t), r.inp.pixel_x(v));
            let pairs = [
                (el.dmu_centre, r.lens_image(xt.clone())),
                (el.dmu_edges[0], r.lens_image(&xt - &hd)),
                (el.dmu_edges[1], r.lens_image(&xt + &hd)),
                (el.pixel_centre, r.pixel_image(&full, xv.clone())),
                (el.pixel_edges[0], r.pixel_image(&full, &xv - &hs)),
                (el.pixel_edges[1], r.pixel_image(&full, &xv + &hs)),
            ];
            for (k, (got, want)) in pairs.iter().enumerate() {
                let want = eca_core::HPoint::new(to_f64(&want.x), to_f64(&want.z), to_f64(&want.w));
                if !got.same_point(&want, 1e-10) {
                    self.fail(
                        ctx,
                        format!("element({v}) point {k}: {got:?} vs exact {want:?}"),
                    );
                }
            }
        }

        // Planes.
        let planes = eca.planes();
        assert_no_nan(ctx, &plane_fields(&planes));
        let rp = r.planes();
        let mut pv = Vec::new();
        for (name, ez, en, core) in [
            ("planes.p_w.z", &rp.p_z, rp.p_nature, planes.p_w),
            ("planes.q_w.z", &rp.q_z, rp.q_nature, planes.q_w),
        ] {
            match (ez, core.z) {
                (Some(z), PlaneZ::Finite(cz)) => pv.push(Val {
                    name,
                    exact: to_f64(z),
                    got: cz,
                    floor: 0.0,
                }),
                (None, PlaneZ::Infinity) => {}
                _ => self.fail(ctx, format!("{name}: exact {ez:?}, core {:?}", core.z)),
            }
            if core.nature != en {
                self.fail(ctx, format!("{name} nature {:?} != {en:?}", core.nature));
            }
        }
        if planes.q_w.front_focal != rp.q_front_focal || planes.p_w.front_focal {
            self.fail(ctx, "front-focal flags");
        }
        match (&rp.front_focal_plane, planes.front_focal_plane) {
            (Some(z), Some(cz)) => pv.push(Val {
                name: "planes.front_focal",
                exact: to_f64(z),
                got: cz,
                floor: 0.0,
            }),
            (None, None) => {}
            _ => self.fail(ctx, "front focal plane presence"),
        }
        let lens_position = match (&r.inp.main, &rp.p_z, &rp.q_z) {
            (None, _, _) => LensPosition::NoMainLens,
            (Some(_), None, _) => LensPosition::ImagesMla,
            (Some(_), Some(_), None) => LensPosition::ImagesPixelImage,
            _ => LensPosition::Neither,
        };
        if planes.lens_position != lens_position {
            self.fail(
                ctx,
                format!(
                    "lens position {:?} != {lens_position:?}",
                    planes.lens_position
                ),
            );
        }
        if planes.configuration != conf {
            self.fail(ctx, "plane report configuration");
        }
        self.compare(ctx, cfg, &pv, false);

        // Pitches.
        let (dp, ds) = r.pitches();
        let (cdp, cds) = eca.pitches();
        let pitch_vals = [
            Val {
                name: "pitches.D_p",
                exact: to_f64(&dp),
                got: cdp,
                floor: 0.0,
            },
            Val {
                name: "pitches.D_s",
                exact: to_f64(&ds),
                got: cds,
                floor: 0.0,
            },
        ];
        self.compare(ctx, cfg, &pitch_vals, r.inp.main.is_none());

        // The common depth of field, from camera 0's exact geometry.
        let cam0 = r.camera(0);
        let dof = exact::depth_of_field(&cam0);
        let core_dof = eca.depth_of_field();
        assert_no_nan(ctx, &dof_fields(&core_dof));
        if core_dof.status != dof.status {
            self.fail(
                ctx,
                format!("ECA dof status {:?} != {:?}", core_dof.status, dof.status),
            );
        }
        self.compare(ctx, cfg, &dof_vals(&dof, &core_dof), r.inp.main.is_none());

        // Cameras.
        let (a0, p0) = (
            crate::exact::rational::abs(&cam0.aperture_pitch),
            crate::exact::rational::abs(&cam0.pixel_pitch),
        );
        for i in subset(r.len(), cfg.which) {
            let e = r.camera(i);
            // The depth of field is common to all cameras (exactly).
            if crate::exact::rational::abs(&e.aperture_pitch) != a0
                || crate::exact::rational::abs(&e.pixel_pitch) != p0
            {
                self.fail(
                    ctx,
                    format!("camera {i}: aperture or pixel width not common"),
                );
            }
            let methods: &[(Method, bool)] = if r.inp.main.is_some() {
                &[
                    (Method::ClosedForm, false),
                    (Method::Compensated, false),
                    (Method::Matrix, true),
                ]
            } else {
                // Without a main lens there is no closed form: the default
                // is the plain-f64 matrix path, held to its tolerance.
                &[(Method::Matrix, true)]
            };
            for &(method, is_matrix) in methods {
                let cctx = format!("{ctx} cam {i} {method:?}");
                let Some(c) = eca.camera_with(i, method) else {
                    self.fail(&cctx, "missing");
                    continue;
                };
                assert_no_nan(&cctx, &camera_fields(&c));
                if !is_matrix {
                    // The default accessor is the closed form.
                    if method == Method::ClosedForm && eca.camera(i) != Some(c) {
                        self.fail(&cctx, "camera(i) differs from camera_with(i, default)");
                    }
                    if c.depth_of_field != core_dof {
                        self.fail(&cctx, "camera dof differs from the ECA's");
                    }
                } else if r.inp.main.is_none() {
                    // Without a main lens the default is the matrix path.
                    if eca.camera(i) != Some(c) {
                        self.fail(&cctx, "camera(i) is not the matrix path");
                    }
                    // Each camera's depth of field comes from its own f64
                    // pitches; the ECA's from the configuration. Measured,
                    // not required to be identical.
                    let (a, b) = (dof_fields(&c.depth_of_field), dof_fields(&core_dof));
                    let vals: Vec<Val> = a
                        .iter()
                        .zip(&b)
                        .map(|(x, y)| Val {
                            name: match x.0 {
                                "dof.near" => "dof.near camera-vs-eca",
                                "dof.far" => "dof.far camera-vs-eca",
                                _ => "dof.total camera-vs-eca",
                            },
                            exact: y.1,
                            got: x.1,
                            floor: 0.0,
                        })
                        .collect();
                    self.compare(&cctx, cfg, &vals, true);
                }
                let bad = classify_camera(&e, &dof, &c, i);
                for b in bad {
                    if is_matrix && !strict_matrix {
                        self.mx_class_notes.push(format!("{cctx}: {b}"));
                    } else {
                        self.fail(&cctx, b);
                    }
                }
                let vals = expected_camera_vals(&e, &dof, &c);
                // The filter's promise: a camera it certifies is within
                // FILTERED_MAX_ULPS of exact in every property.
                if method == Method::ClosedForm && eca.is_filtered(i) == Some(true) {
                    self.filtered += 1;
                    for v in &vals {
                        let u = ulps(v.got, v.exact);
                        if u > FILTERED_MAX_ULPS {
                            self.fail(
                                &cctx,
                                format!(
                                    "filtered {}: {u} ulps > {FILTERED_MAX_ULPS} (exact {:e}, got {:e})",
                                    v.name, v.exact, v.got
                                ),
                            );
                        }
                    }
                }
                // (Matrix errors within 1e-9 of a singularity are bounded by
                // MATRIX_VERY_NEAR_K · u / ε.)
                self.compare(&cctx, cfg, &vals, is_matrix);
            }
            self.cameras_checked += 1;
        }
    }

    /// Prints the measurements and panics on any failure or any error above
    /// the accepted bounds.
    pub fn finish(self, title: &str) {
        let mut report = format!(
            "== {title}: {} cameras checked, {} of them by the filtered evaluation\n{}",
            self.cameras_checked,
            self.filtered,
            self.cf.table("closed form (default path), max ulps")
        );
        for (k, s) in &self.mx {
            report.push_str(&s.table(&format!("matrix path, max relative error, {k}")));
        }
        report.push_str(&self.mx_very_near.table(&format!(
            "matrix path within 1e-9 of a singularity, max rel · ε / u (bound {MATRIX_VERY_NEAR_K})"
        )));
        if !self.mx_class_notes.is_empty() {
            let _ = writeln!(
                report,
                "matrix path classification differences near singularities ({}):",
                self.mx_class_notes.len()
            );
            for n in self.mx_class_notes.iter().take(10) {
                let _ = writeln!(report, "  {n}");
            }
        }
        println!("{report}");
        let mut failures = self.failures;
        for (k, (v, w)) in &self.cf.max {
            if *v > CF_MAX_ULPS as f64 {
                failures.push(format!("closed form {k}: {v} ulps > {CF_MAX_ULPS} at {w}"));
            }
        }
        for (k, (v, w)) in &self.mx_very_near.max {
            if *v > MATRIX_VERY_NEAR_K {
                failures.push(format!(
                    "matrix very near {k}: rel · ε / u = {v:e} > {MATRIX_VERY_NEAR_K:e} at {w}"
                ));
            }
        }
        for (class, s) in &self.mx {
            let tol = if *class == class_key(Class::Near) {
                MATRIX_REL_NEAR
            } else if *class == class_key(Class::VeryNear) {
                continue;
            } else {
                MATRIX_REL_REGULAR
            };
            for (k, (v, w)) in &s.max {
                if *v > tol {
                    failures.push(format!("matrix {class} {k}: rel {v:e} > {tol:e} at {w}"));
                }
            }
        }
        assert!(
            failures.is_empty(),
            "{} failures:\n{}",
            failures.len(),
            failures.join("\n")
        );
    }
}

// ---------------------------------------------------------------------------
// Configurations.

/// `x (1 + r)` in f64.
pub fn rel(x: f64, r: f64) -> f64 {
    x * (1.0 + r)
}

fn next_up(x: f64) -> f64 {
    if x >= 0.0 {
        f64::from_bits(x.to_bits() + 1)
    } else {
        f64::from_bits(x.to_bits() - 1)
    }
}

fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// Values at and around an exact singular value `x`: `x (1 ± 1e-9)` (Near),
/// `x (1 ± 1e-12)` and the nearest f64 and its two neighbours (VeryNear).
fn around(x: &Q) -> Vec<(String, f64, Placement)> {
    let n = to_f64(x);
    // The nearest f64 and its neighbours: within 1.5 ulps of the singular
    // value (VeryNear's default distance, the weakest bound).
    vec![
        ("(1-1e-9)".into(), rel(n, -1e-9), Class::Near.at(1e-9)),
        ("(1+1e-9)".into(), rel(n, 1e-9), Class::Near.at(1e-9)),
        (
            "(1-1e-12)".into(),
            rel(n, -1e-12),
            Class::VeryNear.at(1e-12),
        ),
        ("(1+1e-12)".into(), rel(n, 1e-12), Class::VeryNear.at(1e-12)),
        ("nearest-1ulp".into(), next_down(n), Class::VeryNear.into()),
        ("nearest".into(), n, Class::VeryNear.into()),
        ("nearest+1ulp".into(), next_up(n), Class::VeryNear.into()),
    ]
}

fn table_i_sweep(kind_name: &str, base: &CameraSpec) -> Vec<Config> {
    let mut out = Vec::new();
    let variants: Vec<(String, CameraSpec)> = vec![
        ("".into(), base.clone()),
        (
            " L_H=5".into(),
            with_main(base, |m| m.principal_plane_separation = 5.0),
        ),
        (
            " L_H=-3".into(),
            with_main(base, |m| m.principal_plane_separation = -3.0),
        ),
        (" t_p=0.004".into(), {
            let mut s = base.clone();
            s.mla.shift = 0.004;
            s
        }),
        (" t_p=-0.02".into(), {
            let mut s = base.clone();
            s.mla.shift = -0.02;
            s
        }),
    ];
    for (vn, spec) in &variants {
        for h in [81.0, 90.0, 100.0, 120.0, 160.0, 200.0] {
            out.push(Config::new(
                format!("{kind_name}{vn} H_z={h}"),
                at_h(spec, h),
                Class::Regular,
            ));
        }
    }
    out
}

pub fn run(title: &str, configs: &[Config]) {
    let mut h = Harness::default();
    for c in configs {
        h.check(c);
    }
    h.finish(title);
}

#[test]
fn table_i_focused_all_cameras() {
    let mut c = Config::new(
        "Table I focused H_z=100",
        CameraSpec::table_i_focused(),
        Class::Regular,
    );
    c.which = Which::All;
    let mut a = Config::new(
        "Table I afocal H_z=100",
        CameraSpec::table_i_afocal(),
        Class::Regular,
    );
    a.which = Which::All;
    run("Table I, all cameras", &[c, a]);
}

#[test]
fn table_i_focused_sweep() {
    run(
        "Table I focused: H_z, L_H, t_p sweep",
        &table_i_sweep("focused", &CameraSpec::table_i_focused()),
    );
}

#[test]
fn table_i_afocal_sweep() {
    let mut configs = table_i_sweep("afocal", &CameraSpec::table_i_afocal());
    let mut pw = CameraSpec::table_i_afocal();
    pw.eca.afocal_centre = AfocalCentre::Pw;
    for h in [81.0, 100.0, 160.0] {
        configs.push(Config::new(
            format!("afocal-pw H_z={h}"),
            at_h(&pw, h),
            Class::Regular,
        ));
    }
    let mut galilean = CameraSpec::table_i_focused();
    galilean.mla.sensor_distance = 0.28;
    for h in [81.0, 100.0, 200.0] {
        configs.push(Config::new(
            format!("galilean b=0.28 H_z={h}"),
            at_h(&galilean, h),
            Class::Regular,
        ));
    }
    run("Table I afocal (Q_W and P_W) and Galilean", &configs);
}

#[test]
fn near_singularities_focused() {
    let base = CameraSpec::table_i_focused();
    let mut configs = Vec::new();
    // P_W at infinity: H_z = f_H.
    for (n, h, class) in around(&q(80.0)) {
        configs.push(Config::new(
            format!("P_W inf H_z=f_H{n}"),
            at_h(&base, h),
            class,
        ));
    }
    // Q_W at infinity: H_z = 82.1 in decimal, exactly f_H + b f_p/(b - f_p)
    // in the binary inputs.
    for r in [-1e-9, 1e-9] {
        configs.push(Config::new(
            format!("Q_W inf H_z=82.1(1{r:+e})"),
            at_h(&base, rel(82.1, r)),
            Class::Near,
        ));
    }
    for (n, h, class) in around(&q_infinity_position(&base)) {
        configs.push(Config::new(
            format!("Q_W inf exact{n}"),
            at_h(&base, h),
            class,
        ));
    }
    // Hyperfocal positions (≈ 81.575 and 83.15).
    let hyper = focused_hyperfocal_positions(&base);
    assert_eq!(hyper.len(), 2, "two hyperfocal positions");
    assert!((to_f64(&hyper[0]) - 81.575).abs() < 1e-9);
    assert!((to_f64(&hyper[1]) - 83.15).abs() < 1e-9);
    for hz in &hyper {
        for (n, h, class) in around(hz) {
            configs.push(Config::new(
                format!("hyperfocal {:.4}{n}", to_f64(hz)),
                at_h(&base, h),
                class,
            ));
        }
    }
    // b = f_p (1 ± ε): almost afocal.
    for (n, b, class) in around(&q(0.35)) {
        if b == 0.35 {
            continue; // that is the afocal camera
        }
        let mut s = base.clone();
        s.mla.sensor_distance = b;
        configs.push(Config::new(format!("b=f_p{n}"), s, class));
    }
    run("focused, near the singularities", &configs);
}

#[test]
fn near_singularities_galilean() {
    // b < f_p: w_Q = g e - b f_p vanishes only for g < 0 (H_z < f_H).
    let mut base = CameraSpec::table_i_focused();
    base.mla.sensor_distance = 0.28;
    let mut configs = Vec::new();
    for (n, h, class) in around(&q_infinity_position(&base)) {
        configs.push(Config::new(
            format!("galilean Q_W inf{n}"),
            at_h(&base, h),
            class,
        ));
    }
    let hyper = focused_hyperfocal_positions(&base);
    assert!(!hyper.is_empty(), "a Galilean hyperfocal position");
    for hz in &hyper {
        for (n, h, class) in around(hz) {
            configs.push(Config::new(
                format!("galilean hyperfocal {:.4}{n}", to_f64(hz)),
                at_h(&base, h),
                class,
            ));
        }
    }
    for (n, h, class) in around(&q(80.0)) {
        configs.push(Config::new(
            format!("galilean H_z=f_H{n}"),
            at_h(&base, h),
            class,
        ));
    }
    // Main lens closer than one focal length: P_W virtual.
    for h in [40.0, 60.0, 79.0] {
        configs.push(Config::new(
            format!("galilean H_z={h}"),
            at_h(&base, h),
            Class::Regular,
        ));
        configs.push(Config::new(
            format!("focused H_z={h}"),
            at_h(&CameraSpec::table_i_focused(), h),
            Class::Regular,
        ));
        configs.push(Config::new(
            format!("afocal H_z={h}"),
            at_h(&CameraSpec::table_i_afocal(), h),
            Class::Regular,
        ));
    }
    run("Galilean near the singularities; virtual P_W", &configs);
}

#[test]
fn near_singularities_afocal() {
    let base = CameraSpec::table_i_afocal();
    let mut configs = Vec::new();
    for (n, h, class) in around(&q(80.0)) {
        configs.push(Config::new(
            format!("afocal H_z=f_H{n}"),
            at_h(&base, h),
            class,
        ));
    }
    for hz in afocal_hyperfocal_positions(&base) {
        for (n, h, class) in around(&hz) {
            configs.push(Config::new(
                format!("afocal hyperfocal {:.4}{n}", to_f64(&hz)),
                at_h(&base, h),
                class,
            ));
        }
    }
    run("afocal, near the singularities", &configs);
}

/// A dyadic camera: `(d_s, n_s)`, `(d_p, n_p)`, `(f_p, b)`, `(f_H, H_z)`.
fn dyadic(
    (ds, ns): (f64, i64),
    (dp, np): (f64, i64),
    (fp, b): (f64, f64),
    (f, h): (f64, f64),
) -> CameraSpec {
    eca_tests::stress_set::micro_lens(
        (ds, ns),
        (dp, np),
        (fp, b),
        0.0,
        Some(eca_tests::stress_set::main_lens(f, 40.0, 0.0, h)),
    )
}

#[test]
fn exactly_at_singularities() {
    let mut configs = Vec::new();
    let exact = Class::ExactSingular;
    // P_W at infinity, focused and afocal (80.0 == f_H exactly).
    configs.push(Config::new(
        "focused H_z=f_H exactly",
        at_h(&CameraSpec::table_i_focused(), 80.0),
        exact,
    ));
    configs.push(Config::new(
        "afocal H_z=f_H exactly",
        at_h(&CameraSpec::table_i_afocal(), 80.0),
        exact,
    ));
    let mut pw = at_h(&CameraSpec::table_i_afocal(), 80.0);
    pw.eca.afocal_centre = AfocalCentre::Pw;
    configs.push(Config::new("afocal-pw H_z=f_H exactly", pw, exact));
    let mut s = at_h(&CameraSpec::table_i_focused(), 80.0);
    s.mla.shift = -0.02;
    s.main_lens.as_mut().unwrap().principal_plane_separation = 5.0;
    configs.push(Config::new("focused H_z=f_H t_p=-0.02 L_H=5", s, exact));
    // Q_W at infinity: (H_z - f_H)(b - f_p) = 0.5 · 0.25 = b f_p.
    let qinf = dyadic((0.0078125, 256), (0.0625, 32), (0.25, 0.5), (64.0, 64.5));
    configs.push(Config::new("dyadic Q_W at infinity", qinf.clone(), exact));
    let mut s = qinf.clone();
    s.main_lens.as_mut().unwrap().principal_plane_separation = -3.0;
    s.mla.shift = 0.01171875;
    configs.push(Config::new("dyadic Q_W at infinity L_H=-3 t_p", s, exact));
    // Hyperfocal: d_p |w_Q| = 2 d_s · 0.125 = f_p d_s |g| with g = 1.
    let hyper = dyadic((0.0078125, 128), (0.015625, 64), (0.25, 0.5), (64.0, 65.0));
    configs.push(Config::new("dyadic hyperfocal", hyper, exact));
    // Afocal hyperfocal: d_s |g| = f_p d_p with d_p = 4 d_s, f_p = 1/4, g = ±1.
    configs.push(Config::new(
        "dyadic afocal hyperfocal g=1",
        dyadic((0.0078125, 128), (0.03125, 32), (0.25, 0.25), (64.0, 65.0)),
        exact,
    ));
    configs.push(Config::new(
        "dyadic afocal hyperfocal g=-1",
        dyadic((0.0078125, 128), (0.03125, 32), (0.25, 0.25), (64.0, 63.0)),
        exact,
    ));
    // Pixel centres exactly on lens edges (ties go right), focused and afocal.
    let mut tie = dyadic((0.125, 64), (0.5, 16), (0.25, 0.5), (64.0, 70.0));
    tie.mla.shift = 0.0625;
    let mut c = Config::new("dyadic pairing ties", tie.clone(), Class::Regular);
    c.which = Which::All;
    configs.push(c);
    let mut tie_afocal = tie.clone();
    tie_afocal.mla.sensor_distance = 0.25;
    let mut c = Config::new("dyadic pairing ties, afocal", tie_afocal, Class::Regular);
    c.which = Which::All;
    configs.push(c);
    // A partially covered sensor (lenses hanging off both ends).
    let mut partial = tie.clone();
    partial.mla.lenses = 20;
    partial.mla.shift = -0.3125;
    let mut c = Config::new(
        "dyadic lenses off the sensor",
        partial.clone(),
        Class::Regular,
    );
    c.which = Which::All;
    configs.push(c);
    partial.mla.sensor_distance = 0.25;
    let mut c = Config::new(
        "dyadic lenses off the sensor, afocal",
        partial,
        Class::Regular,
    );
    c.which = Which::All;
    configs.push(c);
    // No main lens: the MLA is the camera array.
    let mut bare = CameraSpec::table_i_focused();
    bare.main_lens = None;
    configs.push(Config::new(
        "no main lens, focused",
        bare.clone(),
        Class::Regular,
    ));
    bare.mla.sensor_distance = 0.35;
    configs.push(Config::new("no main lens, afocal", bare, Class::Regular));
    run("exactly at the singularities (dyadic inputs)", &configs);
}

#[test]
fn conversion_is_correctly_rounded() {
    use num_bigint::BigInt;
    use num_rational::BigRational;
    use num_traits::ToPrimitive;
    let check = |x: &Q| {
        let r = to_f64(x);
        assert!(!r.is_nan());
        if r.is_finite() {
            let d = |y: f64| crate::exact::rational::abs(&(x - q(y)));
            let here = d(r);
            for nb in [next_up(r), next_down(r)] {
                if nb.is_finite() {
                    let there = d(nb);
                    assert!(here <= there, "{x} -> {r:e} is not nearest");
                    if here == there {
                        assert_eq!(r.to_bits() & 1, 0, "{x}: tie not to even");
                    }
                }
            }
        } else {
            // Overflow: beyond MAX + half an ulp.
            let max = q(f64::MAX);
            let half_ulp = (q(f64::MAX) - q(next_down(f64::MAX))) / qi(2);
            assert!(crate::exact::rational::abs(x) >= max + half_ulp);
        }
        // num's conversion, for the record: it must agree too.
        let theirs = x.to_f64().unwrap_or(f64::NAN);
        assert_eq!(theirs.to_bits(), r.to_bits(), "num disagrees on {x}");
    };
    // Round trips, subnormals, extremes.
    for v in [
        1.0,
        -1.0,
        0.1,
        0.009,
        0.135,
        82.1,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        1e-310,
        -2.5e-320,
        1e300,
    ] {
        assert_eq!(to_f64(&q(v)).to_bits(), v.to_bits(), "round trip {v:e}");
        check(&q(v));
    }
    // Exact ties: 1 + 2^-53 → 1 (even), 1 + 3·2^-53 → 1 + 2^-51 (even).
    let two53 = BigRational::from_integer(BigInt::from(1u64 << 53));
    assert_eq!(to_f64(&(qi(1) + qi(1) / &two53)), 1.0);
    assert_eq!(
        to_f64(&(qi(1) + qi(3) / &two53)),
        1.0 + 4.0 * f64::EPSILON / 2.0
    );
    // Half the smallest subnormal rounds to 0; a bit more to 5e-324.
    let tiny = q(5e-324);
    assert_eq!(to_f64(&(&tiny / qi(2))), 0.0);
    assert_eq!(
        to_f64(&(&tiny * crate::exact::rational::qr(51, 100))),
        5e-324
    );
    // Overflow to infinity.
    assert_eq!(to_f64(&(q(f64::MAX) * qi(2))), f64::INFINITY);
    assert_eq!(to_f64(&(q(f64::MAX) * qi(-2))), f64::NEG_INFINITY);
    // Many quotients near ties and of all sizes (a deterministic LCG).
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        s
    };
    for _ in 0..3000 {
        let n = BigInt::from(next() >> (next() % 60)) * BigInt::from(next() | 1);
        let d = BigInt::from(next() >> (next() % 60) | 1);
        let sh = (next() % 2200) as i64 - 1100;
        let mut x = BigRational::new(n, d);
        let p2 = BigRational::from_integer(BigInt::from(1u8) << (sh.unsigned_abs() as usize));
        if sh >= 0 {
            x *= p2;
        } else {
            x /= p2;
        }
        check(&x);
        // Exactly half-way between two neighbours.
        let r = to_f64(&x);
        if r.is_finite() && r != 0.0 {
            let mid = (q(r) + q(next_up(r.abs()).copysign(r))) / qi(2);
            check(&mid);
        }
    }
}

#[test]
fn ulp_distance() {
    assert_eq!(ulps(0.0, -0.0), 0);
    assert_eq!(ulps(1.0, next_up(1.0)), 1);
    assert_eq!(ulps(-5e-324, 5e-324), 2);
    assert_eq!(ulps(f64::INFINITY, f64::INFINITY), 0);
    assert_eq!(ulps(f64::MAX, f64::INFINITY), 1);
    assert!(ulps(f64::NEG_INFINITY, f64::INFINITY) > 1 << 62);
}

#[test]
fn exact_matrices_agree_with_core_optics() {
    // The core's main-lens matrix, entry by entry, is the rounding of the
    // exact one for the Table I main lens (all entries are exact products of
    // the inputs here), and the micro-lens matrix likewise.
    let spec = CameraSpec::table_i_focused();
    let eca = Eca::new(&spec.validate().unwrap());
    let r = exact::Eca::new(&spec);
    let core = eca.main_matrix().rows();
    for (i, row) in core.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            assert_eq!(v, to_f64(&r.main.0[i][j]), "main[{i}][{j}]");
        }
    }
    let core = eca.dmu_matrix(0).rows();
    let lt = crate::exact::geometry::M3::lens(&r.inp.fp, &r.inp.lens_x(0), &Q::zero(), &Q::zero());
    for (i, row) in core.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            assert!(ulps(v, to_f64(&lt.0[i][j])) <= 1, "dmu[{i}][{j}]");
        }
    }
    // det of a lens matrix is f³.
    let f = q(80.0);
    assert_eq!(r.main.det(), &f * &f * &f);
}
