//! eca-core's field properties ([`eca_core::field::Field`]) against the
//! exact-rational reference ([`crate::exact::field`]).
//!
//! On Table I focused and afocal at several main-lens positions, with
//! `L_H ≠ 0` and `t_p ≠ 0` variants, for random points, points exactly on
//! field-of-view edges (built in rationals, rounded once), camera centres,
//! points on the centre and sensor planes, far points and points at
//! infinity:
//!
//! * the cameras that see the point, their count and the extreme cameras
//!   agree exactly (except where the reference reports the point within a
//!   factor two of the tolerance band, which none of these points is);
//! * the real baseline in ulps (at most [`BASELINE_MAX_ULPS`]);
//! * the theoretical baseline in relative error, at most
//!   [`THEORY_BASELINE_K`] `· ε · cond` where `cond` is the condition of the
//!   computation in the core's representation ([`theory_condition`]; the
//!   ulps are reported too);
//! * the accuracies (real and theoretical) in relative error, at most
//!   [`ACC_REL`], and finite versus infinite exactly, except within
//!   [`NEAR_BOUNDARY_SIN`] of the boundedness boundary;
//! * `in_dof` exactly (except within 1e-9 of a depth-of-field limit);
//! * the core's continuous family against the exact one in ulps, and the
//!   exact family against the corrected on-axis closed forms of
//!   `docs/appendix-errata.md`, exactly;
//! * the paper's statements (Sec. V-D, Figs. 11–12) on dense sweeps, and no
//!   NaN on a grid that includes every special plane.
//!
//! Points on the camera-centre plane and on the sensor plane are semantic:
//! the reference evaluates the exact plane, the core is given its own
//! (rounded) plane value, as a user passing the reported plane would.
//! Likewise a camera centre: the exact centre for the reference, the core's
//! reported centre for the core.
//!
//! Run with `--nocapture` to see the measured maxima.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::sync::{Arc, Mutex, OnceLock};

use eca_core::field::{Field, ObjectPoint, PointProperties, Quantities};
use eca_core::spec::{CameraSpec, MainLensSpec};
use eca_core::{DofStatus, Eca, EcaKind, ExtReal, Position};
use num_traits::{Signed, Zero};

use crate::exact::field::{self as xf, Acc, Ends, Pt};
use crate::exact::rational::{Q, abs, q, qi, qr, rel_err, to_f64, ulps};
use crate::exact::reference::{self as exact, Ext, Kind};

/// Largest ulp error of the real baseline.
pub const BASELINE_MAX_ULPS: u64 = 8;
/// The theoretical baseline's relative error is at most this many `ε`
/// times its condition number.
pub const THEORY_BASELINE_K: f64 = 16.0;
/// Largest relative error of the accuracies (the core's region code is
/// plain f64).
pub const ACC_REL: f64 = 1e-9;
/// Regions whose nappes have two rays within this angle (sine) of each
/// other are near the boundedness boundary: finite/infinite and errors are
/// reported, not required.
pub const NEAR_BOUNDARY_SIN: f64 = 1e-9;

// ---------------------------------------------------------------------------
// Configurations.

struct Case {
    name: String,
    spec: CameraSpec,
}

impl Case {
    fn main(&self) -> &MainLensSpec {
        self.spec
            .main_lens
            .as_ref()
            .expect("Table I has a main lens")
    }

    fn shifted(&self) -> bool {
        self.spec.mla.shift != 0.0
    }

    /// z of the main lens' front focal plane.
    fn z_f(&self) -> f64 {
        let m = self.main();
        m.position + m.principal_plane_separation + m.focal_length
    }

    /// z of the front principal plane (object space is beyond it).
    fn z_obj(&self) -> f64 {
        let m = self.main();
        m.position + m.principal_plane_separation
    }
}

fn variant(kind: &str, base: &CameraSpec, h: f64, l_h: f64, t_p: f64) -> Case {
    let mut spec = base.clone();
    spec.mla.shift = t_p;
    let m: &mut MainLensSpec = spec.main_lens.as_mut().expect("Table I has a main lens");
    m.position = h;
    m.principal_plane_separation = l_h;
    let mut name = format!("{kind} H_z={h}");
    if l_h != 0.0 {
        let _ = write!(name, " L_H={l_h}");
    }
    if t_p != 0.0 {
        let _ = write!(name, " t_p={t_p}");
    }
    Case { name, spec }
}

/// Table I at H_z = 90, 100, 150, and three variants with `L_H ≠ 0` and/or
/// `t_p ≠ 0`.
fn cases(focused: bool) -> Vec<Case> {
    let (kind, base) = if focused {
        ("focused", CameraSpec::table_i_focused())
    } else {
        ("afocal", CameraSpec::table_i_afocal())
    };
    vec![
        variant(kind, &base, 90.0, 0.0, 0.0),
        variant(kind, &base, 100.0, 0.0, 0.0),
        variant(kind, &base, 150.0, 0.0, 0.0),
        variant(kind, &base, 100.0, 5.0, 0.0),
        variant(kind, &base, 150.0, -3.0, 0.004),
        variant(kind, &base, 90.0, 0.0, -0.02),
    ]
}

fn all_cases() -> Vec<Case> {
    let mut v = cases(true);
    v.extend(cases(false));
    v
}

/// The core's ECA and field of a case.
fn core(case: &Case) -> (Eca, Field) {
    let eca = Eca::new(&case.spec.validate().expect("valid Table I variant"));
    let field = Field::new(&eca);
    (eca, field)
}

/// The exact field of a case, built once per test binary (BigRational
/// cameras are the slow part).
fn exact_field(case: &Case) -> Arc<xf::Field> {
    type Cells = HashMap<String, Arc<OnceLock<Arc<xf::Field>>>>;
    static CACHE: OnceLock<Mutex<Cells>> = OnceLock::new();
    let cell = {
        let mut map = CACHE
            .get_or_init(Default::default)
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        map.entry(case.name.clone()).or_default().clone()
    };
    cell.get_or_init(|| Arc::new(xf::Field::new(&exact::Eca::new(&case.spec))))
        .clone()
}

/// The core's centre and sensor plane values.
fn core_planes(eca: &Eca) -> (f64, f64) {
    let c = eca.camera(0).expect("a camera");
    (
        c.centre.plane().finite().expect("finite centre plane"),
        c.sensor.plane.finite().expect("finite sensor plane"),
    )
}

// ---------------------------------------------------------------------------
// Measurements.

#[derive(Default)]
struct Report {
    max: BTreeMap<&'static str, (f64, String)>,
    counts: BTreeMap<&'static str, usize>,
    notes: Vec<String>,
    failures: Vec<String>,
}

impl Report {
    fn record(&mut self, name: &'static str, err: f64, ctx: impl FnOnce() -> String) {
        let e = self
            .max
            .entry(name)
            .or_insert((f64::NEG_INFINITY, String::new()));
        if err > e.0 {
            *e = (err, ctx());
        }
    }

    fn count(&mut self, name: &'static str) {
        *self.counts.entry(name).or_default() += 1;
    }

    fn fail(&mut self, ctx: &str, what: impl std::fmt::Display) {
        self.failures.push(format!("{ctx}: {what}"));
    }

    fn check(&mut self, ok: bool, ctx: &str, what: impl FnOnce() -> String) {
        if !ok {
            self.fail(ctx, what());
        }
    }

    fn finish(self, title: &str) {
        let mut s = format!("== {title}\n");
        if !self.max.is_empty() {
            let _ = writeln!(s, "  measured maxima:");
        }
        for (k, (v, w)) in &self.max {
            let _ = writeln!(s, "    {k:<34} {v:>11.3e}   at {w}");
        }
        if !self.counts.is_empty() {
            let _ = writeln!(s, "  counts:");
        }
        for (k, v) in &self.counts {
            let _ = writeln!(s, "    {k:<54} {v}");
        }
        for n in &self.notes {
            let _ = writeln!(s, "  note: {n}");
        }
        println!("{s}");
        assert!(
            self.failures.is_empty(),
            "{title}: {} failures:\n{}",
            self.failures.len(),
            self.failures
                .iter()
                .take(40)
                .cloned()
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
}

fn ext_f64(e: &Ext) -> f64 {
    match e {
        Ext::NegInf => f64::NEG_INFINITY,
        Ext::Fin(v) => to_f64(v),
        Ext::PosInf => f64::INFINITY,
    }
}

/// Every length the core returned, named.
fn props_f64(p: &PointProperties) -> Vec<(&'static str, ExtReal)> {
    [
        ("baseline", p.baseline),
        ("baseline_theory", p.baseline_theory),
        ("trans_accuracy", p.trans_accuracy),
        ("long_accuracy", p.long_accuracy),
        ("trans_accuracy_theory", p.trans_accuracy_theory),
        ("long_accuracy_theory", p.long_accuracy_theory),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.map(|v| (k, v)))
    .collect()
}

// ---------------------------------------------------------------------------
// Test points.

/// A point: its exact meaning and what the core is given.
struct TestPoint {
    label: String,
    exact: Pt,
    core: ObjectPoint,
    /// A camera that must see the point (and whether it alone must).
    must_see: Option<(usize, bool)>,
}

impl TestPoint {
    /// An f64 point, exact as given.
    fn plain(label: impl Into<String>, core: ObjectPoint) -> TestPoint {
        TestPoint {
            label: label.into(),
            exact: Pt::of(core),
            core,
            must_see: None,
        }
    }

    fn axis(z: f64) -> TestPoint {
        TestPoint::plain(format!("axis z={z}"), ObjectPoint::Finite { x: 0.0, z })
    }

    /// An exact point rounded once to f64; both models judge the rounded
    /// point (its exact value), so a point rounded off an edge relies on the
    /// tolerance band.
    fn rounded(label: impl Into<String>, exact: Pt) -> TestPoint {
        let core = match &exact {
            Pt::Finite { x, z } => ObjectPoint::Finite {
                x: to_f64(x),
                z: to_f64(z),
            },
            Pt::AtInfinity { slope } => ObjectPoint::AtInfinity {
                slope: to_f64(slope),
            },
        };
        TestPoint {
            label: label.into(),
            exact: Pt::of(core),
            core,
            must_see: None,
        }
    }

    /// The point at `x` on a plane: exact plane `z` for the reference, the
    /// core's value `zf` of that plane for the core.
    fn on_plane(label: &str, x: f64, z: &Q, zf: f64) -> TestPoint {
        TestPoint {
            label: format!("{label} x={x}"),
            exact: Pt::Finite {
                x: q(x),
                z: z.clone(),
            },
            core: ObjectPoint::Finite { x, z: zf },
            must_see: None,
        }
    }
}

/// A deterministic LCG in `[0, 1)`.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The x-range of the union of all fields of view at depth `z` (f64).
fn fov_range(ef: &xf::Field, z: f64) -> (f64, f64) {
    let (zc, zs) = (to_f64(&ef.zc), to_f64(&ef.zs));
    let s = (z - zc) / (zs - zc);
    let mut r = (f64::INFINITY, f64::NEG_INFINITY);
    for cam in &ef.cams {
        for e in [cam.lof, cam.hif] {
            let x = cam.cf + s * (e - cam.cf);
            r = (r.0.min(x), r.1.max(x));
        }
    }
    r
}

/// The regular test points of a case (away from the planes where the
/// family's κ or the region size vanishes; those are in
/// [`singular_plane_points`]).
fn points(case: &Case, eca: &Eca, ef: &xf::Field, seed: u64) -> Vec<TestPoint> {
    let z_obj = case.z_obj();
    let (zc, zs) = (to_f64(&ef.zc), to_f64(&ef.zs));
    let (core_zc, core_zs) = core_planes(eca);
    let n = ef.cams.len();
    let mut out = Vec::new();
    // Random points over the union of the fields of view (and a margin).
    let mut rng = Lcg(seed);
    let z_hi = 3.0 * zc.max(zs);
    for k in 0..32 {
        let z = if k % 4 == 3 {
            z_hi * (1e5 / z_hi).powf(rng.next())
        } else {
            z_obj + 1.0 + (z_hi - z_obj - 1.0) * rng.next()
        };
        let (a, b) = fov_range(ef, z);
        let m = 0.1 * (b - a);
        let x = a - m + (b - a + 2.0 * m) * rng.next();
        out.push(TestPoint::plain(
            format!("random ({x}, {z})"),
            ObjectPoint::Finite { x, z },
        ));
    }
    // Exactly on the edges of some fields of view, both sides of the centre
    // plane.
    for i in [0, 1, n / 2, n - 2, n - 1] {
        for upper in [false, true] {
            for z in [0.5 * (z_obj + zc), 1.7 * zc + 100.0, 20000.0] {
                let p = ef.edge_point(i, upper, &q(z));
                let side = if upper { "max" } else { "min" };
                let mut tp = TestPoint::rounded(format!("edge of camera {i} ({side}) at z={z}"), p);
                tp.must_see = Some((i, false));
                out.push(tp);
            }
        }
    }
    // Camera centres.
    for i in [0, 1, n / 2, n - 1] {
        let Some(Position::Finite { x, z }) = eca.camera(i).map(|c| c.centre) else {
            panic!("finite centre expected");
        };
        out.push(TestPoint {
            label: format!("centre of camera {i}"),
            exact: Pt::Finite {
                x: ef.cams[i].c.clone(),
                z: ef.zc.clone(),
            },
            core: ObjectPoint::Finite { x, z },
            must_see: Some((i, true)),
        });
    }
    // On the centre and sensor planes.
    let (c0, c1) = (ef.cams[0].cf, ef.cams[1].cf);
    for x in [0.0, c0 + 0.3 * (c1 - c0), 0.5 * (c0 + c1), 1000.0] {
        out.push(TestPoint::on_plane("centre plane", x, &ef.zc, core_zc));
    }
    for x in [0.0, 0.5 * (c0 + c1)] {
        out.push(TestPoint::on_plane("sensor plane", x, &ef.zs, core_zs));
    }
    // On the axis, including one millimetre from the special planes.
    let z_f = case.z_f();
    for z in [z_obj + 1.0, 300.0, 700.0, 1000.0, 5000.0] {
        out.push(TestPoint::axis(z));
    }
    for z0 in [z_f, zs, zc] {
        for z in [z0 - 1.0, z0 + 1.0] {
            if z > z_obj {
                out.push(TestPoint::axis(z));
            }
        }
    }
    // Far points and points at infinity.
    for x in [0.0, 40.0, -3000.0] {
        out.push(TestPoint::plain(
            format!("far x={x}"),
            ObjectPoint::Finite { x, z: 1e5 },
        ));
    }
    for slope in [0.0, 0.02, -0.1] {
        out.push(TestPoint::plain(
            format!("infinity slope={slope}"),
            ObjectPoint::AtInfinity { slope },
        ));
    }
    out
}

/// Points at and near the planes where the family's `κ = B dc - de`
/// vanishes (focused: the front focal plane; afocal: the sensor plane P_W)
/// and near the camera-centre plane (where the accuracy regions shrink to
/// nothing), on and off the axis.
fn singular_plane_points(case: &Case, eca: &Eca, ef: &xf::Field) -> Vec<TestPoint> {
    let (zc, zs) = (to_f64(&ef.zc), to_f64(&ef.zs));
    let (_, core_zs) = core_planes(eca);
    let focused = ef.kind == Kind::Focused;
    let z_kappa = if focused { case.z_f() } else { zs };
    let mut out = Vec::new();
    for x in [0.0, 1.0] {
        if focused {
            // z_F is a small integer: exactly representable.
            out.push(TestPoint::plain(
                format!("front focal plane x={x}"),
                ObjectPoint::Finite { x, z: z_kappa },
            ));
        } else {
            out.push(TestPoint::on_plane("sensor plane", x, &ef.zs, core_zs));
        }
        for z0 in [z_kappa, zc] {
            for z in [z0 * (1.0 - 1e-9), z0 * (1.0 + 1e-9), z0 - 1e-3, z0 + 1e-3] {
                out.push(TestPoint::plain(
                    format!("({x}, {z})"),
                    ObjectPoint::Finite { x, z },
                ));
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------
// Comparisons.

/// Condition number (in units of ε) of the theoretical baseline as the core
/// computes it: the family stores `l0`, `h0` (so `h0 - l0` carries
/// `(|l0| + |h0|)/(h0 - l0)`), the interval ends are quotients
/// `(l0 - base)/κ`, `(h0 - base)/κ` (their difference carries
/// `(|ta| + |tb|)/(tb - ta)`), `κ = B dc - de` cancels
/// (`(|B dc| + |de|)/|κ|`), and `B` depends on the input `z`
/// (`|z dB/dz dc / κ|`). Evaluated in f64 from the exact values.
fn theory_condition(ef: &xf::Field, p: &Pt, want: &xf::Props) -> f64 {
    let f = &ef.family;
    let (Ends::Bounded(ta, tb), Some((_, b))) = (&want.ends, &want.projection) else {
        return 1.0;
    };
    let (l0, h0, dc, de) = (to_f64(&f.l0), to_f64(&f.h0), to_f64(&f.dc), to_f64(&f.de));
    let (ta, tb, b) = (to_f64(ta), to_f64(tb), to_f64(b));
    let kappa = b * dc - de;
    let mut c = 1.0 + (l0.abs() + h0.abs()) / (h0 - l0);
    c += (ta.abs() + tb.abs()) / (tb - ta);
    c += ((b * dc).abs() + de.abs()) / kappa.abs();
    if let Pt::Finite { z, .. } = p {
        let (z, zc, zs) = (to_f64(z), to_f64(&ef.zc), to_f64(&ef.zs));
        let db = (zs - zc) / ((zc - z) * (zc - z));
        c += (z * db * dc / kappa).abs();
    }
    c
}

fn compare_acc(
    rep: &mut Report,
    ctx: &str,
    names: (&'static str, &'static str),
    exact: Option<&Acc>,
    got: (Option<ExtReal>, Option<ExtReal>),
) {
    match (exact, got) {
        (None, (None, None)) => {}
        (Some(a), (Some(t), Some(l))) => {
            let near = a.min_sin2 < NEAR_BOUNDARY_SIN * NEAR_BOUNDARY_SIN;
            if near {
                rep.count("accuracy near boundedness boundary (reported)");
            }
            for (name, e, g) in [(names.0, &a.trans, t), (names.1, &a.long, l)] {
                let (e, g) = (ext_f64(e), g.to_f64());
                if e.is_infinite() != g.is_infinite() {
                    if near {
                        rep.count("  of which finite/infinite differs");
                    } else {
                        rep.fail(ctx, format!("{name}: exact {e:e}, core {g:e}"));
                    }
                    continue;
                }
                let err = rel_err(g, e, 0.0);
                if near {
                    rep.record("accuracy rel (near boundary)", err, || ctx.to_string());
                    continue;
                }
                rep.record(name, err, || format!("{ctx} (exact {e:e}, got {g:e})"));
                if err > ACC_REL {
                    rep.fail(ctx, format!("{name}: exact {e:e}, core {g:e}, rel {err:e}"));
                }
            }
        }
        (e, g) => rep.fail(
            ctx,
            format!(
                "{} presence: exact {:?}, core {g:?}",
                names.0,
                e.map(|a| (ext_f64(&a.trans), ext_f64(&a.long)))
            ),
        ),
    }
}

fn check_point(rep: &mut Report, field: &Field, ef: &xf::Field, ctx: &str, tp: &TestPoint) {
    let got = field.query(tp.core, Quantities::ALL);
    for (k, v) in props_f64(&got) {
        if v.to_f64().is_nan() || v == ExtReal::NegInfinity || v.to_f64() < 0.0 {
            rep.fail(ctx, format!("{k} = {v:?}"));
        }
    }
    let want = ef.query(&tp.exact);
    rep.count("points");
    if want.ambiguous {
        rep.count("points in the band's ambiguity window (skipped)");
        return;
    }
    let seen: Vec<u32> = field.cameras_seeing(tp.core).collect();
    if let Some((i, alone)) = tp.must_see {
        let ok = want.seen.contains(&i) && (!alone || want.seen.len() == 1);
        rep.check(ok, ctx, || {
            format!("exact: camera {i} should see it: {:?}", want.seen)
        });
        if let Some(out) = ef.outside_in_bands(i, &tp.exact) {
            rep.record("edge points: outside the exact edge (bands)", out, || {
                ctx.to_string()
            });
            if out > 0.0 {
                rep.count("edge points outside the exact edge, inside the band");
            }
        }
    }
    let want_seen: Vec<u32> = want.seen.iter().map(|&i| i as u32).collect();
    if seen != want_seen {
        rep.fail(
            ctx,
            format!("cameras seeing: core {seen:?}, exact {want_seen:?}"),
        );
        return;
    }
    rep.check(got.cameras_seeing as usize == want.seen.len(), ctx, || {
        format!("count {} != {}", got.cameras_seeing, want.seen.len())
    });
    let ext = want.seen.first().zip(want.seen.last());
    let core_ext = got.extreme_cameras.map(|(a, b)| (a as usize, b as usize));
    rep.check(core_ext == ext.map(|(a, b)| (*a, *b)), ctx, || {
        format!("extremes {core_ext:?} vs {ext:?}")
    });
    match want.seen.len() {
        0 => rep.count("points seen by no camera"),
        1 => rep.count("points seen by one camera"),
        _ => rep.count("points seen by several cameras"),
    }

    // Real baseline.
    match (&want.baseline, got.baseline) {
        (None, None) => {}
        (Some(Ext::Fin(e)), Some(ExtReal::Finite(g))) => {
            let e = to_f64(e);
            let u = ulps(g, e);
            rep.record("baseline (ulps)", u as f64, || {
                format!("{ctx} (exact {e:e}, got {g:e})")
            });
            rep.check(u <= BASELINE_MAX_ULPS, ctx, || {
                format!("baseline {g:e} vs exact {e:e}: {u} ulps")
            });
        }
        (e, g) => rep.fail(ctx, format!("baseline: exact {e:?}, core {g:?}")),
    }

    // Theoretical baseline.
    match (&want.baseline_theory, got.baseline_theory) {
        (None, None) => {}
        (Some(Ext::PosInf), Some(ExtReal::PosInfinity)) => {
            rep.count("infinite theoretical baselines")
        }
        (Some(Ext::Fin(e)), Some(ExtReal::Finite(g))) => {
            let ef64 = to_f64(e);
            let err = rel_err(g, ef64, 0.0);
            let cond = theory_condition(ef, &tp.exact, &want);
            let u = ulps(g, ef64);
            let c = || format!("{ctx} (exact {ef64:e}, got {g:e}, cond {cond:.1})");
            rep.record("baseline_theory (ulps)", u as f64, c);
            rep.record("baseline_theory (rel)", err, c);
            let norm = err / (f64::EPSILON * cond);
            rep.record("baseline_theory (rel/(ε·cond))", norm, c);
            rep.check(norm <= THEORY_BASELINE_K, ctx, || {
                format!("baseline_theory {g:e} vs exact {ef64:e}: rel {err:e}, cond {cond:.1}")
            });
        }
        (e, g) => rep.fail(
            ctx,
            format!(
                "baseline_theory: exact {:?}, core {g:?}",
                e.as_ref().map(ext_f64)
            ),
        ),
    }

    // Accuracies.
    if want.accuracy.as_ref().is_some_and(|a| a.pixel_edge) {
        rep.count("real accuracy with a projection on a pixel edge (skipped)");
    } else {
        compare_acc(
            rep,
            ctx,
            ("trans_accuracy (rel)", "long_accuracy (rel)"),
            want.accuracy.as_ref(),
            (got.trans_accuracy, got.long_accuracy),
        );
    }
    compare_acc(
        rep,
        ctx,
        ("trans_accuracy_theory (rel)", "long_accuracy_theory (rel)"),
        want.accuracy_theory.as_ref(),
        (got.trans_accuracy_theory, got.long_accuracy_theory),
    );
    for (acc, name) in [
        (&want.accuracy, "real accuracy regions unbounded"),
        (
            &want.accuracy_theory,
            "theoretical accuracy regions unbounded",
        ),
    ] {
        if acc
            .as_ref()
            .is_some_and(|a| matches!(a.trans, Ext::PosInf) || matches!(a.long, Ext::PosInf))
        {
            rep.count(name);
        }
    }

    // Depth of field.
    match want.in_dof {
        Some(d) => rep.check(d == got.in_dof, ctx, || {
            format!("in_dof: exact {d}, core {}", got.in_dof)
        }),
        None => rep.count("points at a depth-of-field limit (skipped)"),
    }
}

fn check_case(
    rep: &mut Report,
    case: &Case,
    pts: impl Fn(&Case, &Eca, &xf::Field) -> Vec<TestPoint>,
) {
    let (eca, field) = core(case);
    let ef = exact_field(case);
    assert_eq!(field.len(), ef.cams.len(), "{}: camera count", case.name);
    // Exact centres are monotone in the index (the extreme cameras are the
    // lowest and highest index).
    let up = ef.cams[1].c > ef.cams[0].c;
    for w in ef.cams.windows(2) {
        assert_eq!(w[1].c > w[0].c, up, "{}: centres monotone", case.name);
    }
    for tp in pts(case, &eca, &ef) {
        let ctx = format!("{} {}", case.name, tp.label);
        check_point(rep, &field, &ef, &ctx, &tp);
    }
}

#[test]
fn focused_field_against_exact() {
    let mut rep = Report::default();
    for (k, case) in cases(true).iter().enumerate() {
        check_case(&mut rep, case, |c, e, x| points(c, e, x, 0x5EED + k as u64));
    }
    rep.finish("focused field against the exact reference");
}

#[test]
fn afocal_field_against_exact() {
    let mut rep = Report::default();
    for (k, case) in cases(false).iter().enumerate() {
        check_case(&mut rep, case, |c, e, x| points(c, e, x, 0xAF0C + k as u64));
    }
    rep.finish("afocal field against the exact reference");
}

/// At and within 1e-9 / 1e-3 mm of the plane where the family's κ vanishes
/// (theoretical baseline infinite, end cameras at or near infinity) and of
/// the camera-centre plane (accuracy regions of vanishing size).
#[test]
fn singular_planes_against_exact() {
    let mut rep = Report::default();
    for case in all_cases() {
        check_case(&mut rep, &case, singular_plane_points);
    }
    rep.finish("near the κ = 0 and camera-centre planes, against the exact reference");
}

// ---------------------------------------------------------------------------
// The family.

/// The core's continuous family against the exact one (ulps), and the
/// exact family against the real exact cameras.
#[test]
fn family_against_exact() {
    let mut rep = Report::default();
    for case in all_cases() {
        let (eca, field) = core(&case);
        let ef = exact_field(&case);
        let ctx = case.name.as_str();
        let f = eca.family();
        rep.check(field.family() == f, ctx, || {
            "Field::family != Eca::family".into()
        });
        let x = &ef.family;
        for (name, got, want) in [
            ("family.c0 (ulps)", f.c0, &x.c0),
            ("family.dc (ulps)", f.dc, &x.dc),
            ("family.l0 (ulps)", f.l0, &x.l0),
            ("family.h0 (ulps)", f.h0, &x.h0),
            ("family.de (ulps)", f.de, &x.de),
            ("family.pixel (ulps)", f.pixel, &x.pixel),
        ] {
            let w = to_f64(want);
            let u = ulps(got, w);
            rep.record(name, u as f64, || {
                format!("{ctx} (exact {w:e}, got {got:e})")
            });
            rep.check(u <= 4, ctx, || {
                format!("{name}: {got:e} vs exact {w:e}, {u} ulps")
            });
        }
        // The family parameter of every camera, and its centre on the
        // family (exactly for micro-lens cameras; afocal cameras reference
        // their first lens, which is off the ideal grid by d_p - m d_s ≠ 0 in
        // binary: measured).
        for (i, cam) in ef.cams.iter().enumerate() {
            rep.check(eca.family_tau(i) == cam.tau as f64, ctx, || {
                format!("family_tau({i}) = {} != {}", eca.family_tau(i), cam.tau)
            });
            let c = x.centre(&qi(cam.tau));
            match eca.kind() {
                EcaKind::AfocalQw => {
                    let r = to_f64(&abs(&(&c - &cam.c))) / to_f64(&abs(&x.dc));
                    rep.record("afocal |c_real - c_family|/dc", r, || {
                        format!("{ctx} cam {i}")
                    });
                    rep.check(r < 1e-12, ctx, || {
                        format!("camera {i} off the family by {r:e}")
                    });
                }
                _ => rep.check(c == cam.c, ctx, || format!("camera {i} not on the family")),
            }
        }
    }
    rep.finish("continuous family against the exact one");
}

/// The exact family against the corrected on-axis closed forms of
/// docs/appendix-errata.md, exactly: baseline for every variant (it does
/// not depend on the point's x nor on t_p), accuracies for t_p = 0.
#[test]
fn errata_closed_forms_against_exact_family() {
    let mut checked = 0;
    for case in all_cases() {
        let ef = exact_field(&case);
        let inp = exact::Inputs::of(&case.spec);
        let (f, h, l) = inp.main.clone().expect("main lens");
        let g = &h - &f;
        let z_f = &h + &l + &f;
        let z_p = &l + &h * &h / &g;
        let focused = ef.kind == Kind::Focused;
        let np = qi(inp.np);
        let baseline = |z: &Q| {
            if focused {
                &inp.dp * &f * abs(&(&z_p - z)) / (&inp.b * abs(&(&z_f - z)))
            } else {
                &np * &inp.dp * &f * abs(&(&z_f - z)) / (abs(&g) * abs(&(&z_p - z)))
            }
        };
        let width = |z: &Q| {
            if focused {
                &inp.ds * abs(&g) * abs(&(&z_p - z)) / (&inp.b * &f)
            } else {
                &inp.dp * abs(&(&z_f - z)) / &f
            }
        };
        let zc = if focused { z_p.clone() } else { z_f.clone() };
        assert_eq!(ef.zc, zc, "{}: camera plane", case.name);
        // Depths: ordinary ones, and exactly at the boundedness boundary
        // B = w and a hair either side.
        let mut depths: Vec<Q> = [120.5, 300.0, 537.5, 700.0, 1000.0, 6000.0, 1e5]
            .iter()
            .map(|&z| q(z))
            .collect();
        let boundary = if focused {
            &z_f + &inp.dp * &f * &f / (&inp.ds * abs(&g))
        } else {
            &z_p + &np * &f * &f / abs(&g)
        };
        let hair = qr(1, 1 << 30);
        depths.extend([&boundary - &hair, boundary.clone(), &boundary + &hair]);
        for z in depths {
            if z == ef.zc || z == z_f || z == z_p {
                continue;
            }
            for x in [Q::zero(), qr(37, 8)] {
                let p = Pt::Finite {
                    x: x.clone(),
                    z: z.clone(),
                };
                let (_, baseline_theory, accuracy_theory) = ef.theory(&p);
                let ctx = format!("{} ({}, {})", case.name, to_f64(&x), to_f64(&z));
                let b = baseline(&z);
                assert_eq!(
                    baseline_theory,
                    Some(Ext::Fin(b.clone())),
                    "{ctx}: baseline"
                );
                checked += 1;
                if case.shifted() || !x.is_zero() {
                    continue;
                }
                let w = width(&z);
                let acc = accuracy_theory.expect("theoretical accuracy");
                let (trans, long) = if b > w {
                    let lo = qi(2) * &b * &w * abs(&(&z - &zc)) / (&b * &b - &w * &w);
                    (Ext::Fin(w.clone()), Ext::Fin(lo))
                } else if b == w {
                    (Ext::Fin(w.clone()), Ext::PosInf)
                } else {
                    (Ext::PosInf, Ext::PosInf)
                };
                assert_eq!((&acc.trans, &acc.long), (&trans, &long), "{ctx}: accuracy");
                checked += 1;
            }
        }
    }
    println!("== errata closed forms: {checked} exact equalities");
}

// ---------------------------------------------------------------------------
// The paper's statements.

/// Real baseline: a whole number of camera spacings, never above the
/// theoretical one (dense z sweep on and off the axis, both presets and the
/// L_H variant; the t_p variants are measured: a shifted MLA makes the real
/// pixel blocks up to half a pixel wider than the ideal cells). The exact
/// reference on a subsample.
#[test]
fn real_baseline_is_whole_spacings_below_theory() {
    let mut rep = Report::default();
    for case in all_cases() {
        let (eca, field) = core(&case);
        let ef = exact_field(&case);
        let spacing = eca.family().dc.abs();
        let n = eca.len() as f64;
        let z_obj = case.z_obj();
        let zs: Vec<f64> = (0..=800)
            .map(|k| {
                let t = k as f64 / 800.0;
                z_obj + 1.0 + (z_obj + 1.0) * ((1e5 / (z_obj + 1.0)).powf(t) - 1.0)
            })
            .collect();
        for (k, &z) in zs.iter().enumerate() {
            for x in [0.0, 7.5, -40.0] {
                let ctx = format!("{} ({x}, {z})", case.name);
                let p = field.query(ObjectPoint::Finite { x, z }, Quantities::ALL);
                let (Some(ExtReal::Finite(b)), Some(bt)) = (p.baseline, p.baseline_theory) else {
                    continue;
                };
                rep.count("points with a real baseline");
                let steps = b / spacing;
                let err = (steps - steps.round()).abs();
                rep.record("real baseline / spacing - integer", err, || ctx.clone());
                rep.check(err < 1e-9, &ctx, || format!("{steps} spacings"));
                rep.check(steps.round() <= n - 1.0, &ctx, || {
                    format!("{steps} > N - 1")
                });
                let above = match bt {
                    ExtReal::Finite(bt) => b > bt * (1.0 + 1e-12),
                    _ => false,
                };
                if above {
                    if case.shifted() {
                        rep.count("t_p ≠ 0: real baseline above the theoretical");
                    } else {
                        rep.fail(&ctx, format!("real {b} above theoretical {bt:?}"));
                    }
                }
                if k % 200 != 0 || x == -40.0 {
                    continue;
                }
                // The exact reference: the same, exactly.
                let e = ef.query(&Pt::of(ObjectPoint::Finite { x, z }));
                let (Some(Ext::Fin(eb)), Some(ebt)) = (&e.baseline, &e.baseline_theory) else {
                    rep.fail(&ctx, "exact reference has no baseline");
                    continue;
                };
                let ratio = eb / abs(&ef.family.dc);
                let frac = abs(&(&ratio - ratio.round()));
                rep.record(
                    "exact real baseline / spacing - integer",
                    to_f64(&frac),
                    || ctx.clone(),
                );
                rep.check(frac < q(1e-12), &ctx, || {
                    format!("exact {} spacings", to_f64(&ratio))
                });
                if ef.kind == Kind::Focused {
                    rep.check(frac.is_zero(), &ctx, || "exact: not a whole number".into());
                }
                if let Ext::Fin(ebt) = ebt
                    && eb > ebt
                {
                    rep.notes.push(format!(
                        "{ctx}: exact real baseline {} above the theoretical {}",
                        to_f64(eb),
                        to_f64(ebt)
                    ));
                    if !case.shifted() {
                        rep.fail(&ctx, "exact real baseline above the theoretical");
                    }
                }
            }
        }
    }
    rep.finish("real baseline: whole spacings, below the theoretical one");
}

/// Focused: the theoretical baseline is infinite at the front focal plane
/// and largest there (it grows toward the plane from both sides), and the
/// real one reaches (N − 1)·spacing there.
#[test]
fn focused_baseline_is_largest_at_the_front_focal_plane() {
    let mut rep = Report::default();
    for case in cases(true) {
        let (eca, field) = core(&case);
        let ef = exact_field(&case);
        let z_f = case.z_f();
        assert_eq!(Some(z_f), eca.planes().front_focal_plane, "{}", case.name);
        let n = eca.len();
        let span = (&ef.cams[n - 1].c - &ef.cams[0].c).abs();
        for x in [0.0, 0.25] {
            let ctx = format!("{} ({x}, z_F = {z_f})", case.name);
            let pt = ObjectPoint::Finite { x, z: z_f };
            let e = ef.query(&Pt::of(pt));
            rep.check(e.ends == Ends::All, &ctx, || "exact: κ ≠ 0".into());
            rep.check(e.seen.len() == n, &ctx, || {
                format!("exact: {} cameras see it", e.seen.len())
            });
            let p = field.query(pt, Quantities::ALL);
            rep.check(
                p.baseline_theory == Some(ExtReal::PosInfinity),
                &ctx,
                || format!("theoretical baseline {:?}, not +inf", p.baseline_theory),
            );
            rep.check(p.cameras_seeing as usize == n, &ctx, || {
                format!("{} cameras see it", p.cameras_seeing)
            });
            match p.baseline {
                Some(ExtReal::Finite(b)) => {
                    let u = ulps(b, to_f64(&span));
                    rep.record("real baseline at z_F (ulps)", u as f64, || ctx.clone());
                    rep.check(u <= BASELINE_MAX_ULPS, &ctx, || {
                        format!("real baseline {b} vs (N-1) spacing {}", to_f64(&span))
                    });
                }
                b => rep.fail(&ctx, format!("real baseline {b:?}")),
            }
            // Growing toward z_F from both sides (core and exact).
            for side in [-1.0, 1.0] {
                let mut last_core = 0.0;
                let mut last_exact = Q::zero();
                for k in 0..=6 {
                    let z = z_f + side * 10f64.powi(2 - k);
                    if z <= case.z_obj() {
                        continue;
                    }
                    let c = field
                        .query(ObjectPoint::Finite { x, z }, Quantities::ALL)
                        .baseline_theory
                        .and_then(ExtReal::finite)
                        .unwrap_or(f64::NAN);
                    rep.check(c > last_core, &ctx, || {
                        format!("core not growing at z = {z}")
                    });
                    last_core = c;
                    let Some(Ext::Fin(e)) = ef.theory(&Pt::of(ObjectPoint::Finite { x, z })).1
                    else {
                        rep.fail(&ctx, "exact: no finite theoretical baseline");
                        continue;
                    };
                    rep.check(e > last_exact, &ctx, || {
                        format!("exact not growing at z = {z}")
                    });
                    last_exact = e;
                }
            }
        }
    }
    rep.finish("focused: the baseline at the front focal plane");
}

/// Afocal: the real baseline is (m − 1)·spacing over the whole depth of
/// field (every camera sees the axis there).
#[test]
fn afocal_real_baseline_is_largest_over_the_depth_of_field() {
    let mut rep = Report::default();
    for case in cases(false) {
        let (eca, field) = core(&case);
        let ef = exact_field(&case);
        let n = eca.len();
        let spacing = eca.family().dc.abs();
        let dof = eca.depth_of_field();
        assert_eq!(dof.status, DofStatus::Finite, "{}", case.name);
        let (a, b) = (dof.near.to_f64(), dof.far.to_f64());
        let span = (&ef.cams[n - 1].c - &ef.cams[0].c).abs();
        for k in 0..=60 {
            let z = a + (b - a) * k as f64 / 60.0;
            let ctx = format!("{} axis z={z}", case.name);
            let p = field.query(ObjectPoint::Finite { x: 0.0, z }, Quantities::ALL);
            rep.check(p.in_dof, &ctx, || "not in the depth of field".into());
            let Some(ExtReal::Finite(bl)) = p.baseline else {
                rep.fail(&ctx, format!("baseline {:?}", p.baseline));
                continue;
            };
            let steps = bl / spacing;
            rep.record("|steps - (m - 1)|", (steps - (n - 1) as f64).abs(), || {
                ctx.clone()
            });
            rep.check((steps - (n - 1) as f64).abs() < 1e-9, &ctx, || {
                format!("{steps} spacings, not {}", n - 1)
            });
            if k % 10 == 0 {
                let e = ef.query(&Pt::of(ObjectPoint::Finite { x: 0.0, z }));
                rep.check(e.seen.len() == n, &ctx, || {
                    format!("exact: {} cameras see it", e.seen.len())
                });
                let u = ulps(bl, to_f64(&span));
                rep.record("real baseline vs exact span (ulps)", u as f64, || {
                    ctx.clone()
                });
                rep.check(u <= BASELINE_MAX_ULPS, &ctx, || {
                    format!("{u} ulps from the exact span")
                });
            }
        }
    }
    rep.finish("afocal: the real baseline over the depth of field");
}

/// The baselines are smallest (0) at the camera-centre plane: the axis
/// point there is a camera centre (t_p = 0), seen by that camera only; the
/// theoretical baseline is 0 there and grows away from it.
#[test]
fn baselines_vanish_at_the_camera_centre_plane() {
    let mut rep = Report::default();
    for case in all_cases() {
        let (eca, field) = core(&case);
        let ef = exact_field(&case);
        let (core_zc, _) = core_planes(&eca);
        let ctx = format!("{} axis on the centre plane", case.name);
        let exact_pt = Pt::Finite {
            x: Q::zero(),
            z: ef.zc.clone(),
        };
        let e = ef.query(&exact_pt);
        let p = field.query(ObjectPoint::Finite { x: 0.0, z: core_zc }, Quantities::ALL);
        rep.check(
            p.baseline_theory == Some(ExtReal::Finite(0.0)),
            &ctx,
            || format!("theoretical baseline {:?}", p.baseline_theory),
        );
        rep.check(e.baseline_theory == Some(Ext::Fin(Q::zero())), &ctx, || {
            "exact theoretical baseline not 0".into()
        });
        let want = e.seen.iter().map(|&i| i as u32).collect::<Vec<_>>();
        let got: Vec<u32> = field
            .cameras_seeing(ObjectPoint::Finite { x: 0.0, z: core_zc })
            .collect();
        rep.check(got == want, &ctx, || {
            format!("core {got:?}, exact {want:?}")
        });
        if !case.shifted() {
            rep.check(e.seen.len() == 1, &ctx, || {
                format!("exact: {} cameras see it", e.seen.len())
            });
            rep.check(p.baseline == Some(ExtReal::Finite(0.0)), &ctx, || {
                format!("real baseline {:?}", p.baseline)
            });
        }
        // The theoretical baseline grows away from the plane on both sides.
        for side in [-1.0, 1.0] {
            let mut last = 0.0;
            for k in (0..=6).rev() {
                let z = core_zc + side * 10f64.powi(1 - k);
                if z <= case.z_obj() {
                    continue;
                }
                let bt = field
                    .query(ObjectPoint::Finite { x: 0.0, z }, Quantities::ALL)
                    .baseline_theory
                    .and_then(ExtReal::finite)
                    .unwrap_or(f64::NAN);
                rep.check(bt > last, &ctx, || format!("not growing at z = {z}: {bt}"));
                last = bt;
            }
        }
    }
    rep.finish("baselines at the camera-centre plane");
}

/// No NaN, no negative length and no −∞ anywhere on a grid that includes
/// every special plane, field-of-view edges, huge coordinates and
/// directions.
#[test]
fn no_nan_on_a_grid_with_edges() {
    let mut rep = Report::default();
    for case in all_cases() {
        let (eca, field) = core(&case);
        let ef = exact_field(&case);
        let (core_zc, core_zs) = core_planes(&eca);
        let dof = eca.depth_of_field();
        let mut zs = vec![
            case.z_obj(),
            case.z_obj() + 1e-9,
            case.z_f(),
            case.z_f() + 1e-9,
            core_zc,
            core_zs,
            dof.near.to_f64(),
            dof.far.to_f64(),
            1e5,
            1e12,
            1e300,
        ];
        zs.extend((0..25).map(|k| case.z_obj() + 40.0 * k as f64));
        let n = ef.cams.len();
        for &z in &zs {
            let (a, b) = fov_range(&ef, z.min(1e6));
            let mut xs: Vec<f64> = (0..=24).map(|k| a + (b - a) * k as f64 / 24.0).collect();
            xs.extend([0.0, 1e6, -1e6, 1e300]);
            for i in [0, n / 2, n - 1] {
                for upper in [false, true] {
                    if z < 1e6 && i != n / 2 {
                        xs.push(to_f64(match &ef.edge_point(i, upper, &q(z)) {
                            Pt::Finite { x, .. } => x,
                            Pt::AtInfinity { .. } => unreachable!(),
                        }));
                    }
                }
                xs.push(ef.cams[i].cf);
            }
            for x in xs {
                let pt = ObjectPoint::Finite { x, z };
                let p = field.query(pt, Quantities::ALL);
                rep.count("grid points");
                for (k, v) in props_f64(&p) {
                    if v.to_f64().is_nan() || v == ExtReal::NegInfinity || v.to_f64() < 0.0 {
                        rep.fail(
                            &format!("{} ({x:e}, {z})", case.name),
                            format!("{k} = {v:?}"),
                        );
                    }
                }
                rep.check(
                    p.cameras_seeing as usize == field.cameras_seeing(pt).count(),
                    &case.name,
                    || format!("({x:e}, {z}): count differs from cameras_seeing"),
                );
            }
        }
        for slope in [0.0, 1e-300, 0.05, -0.05, 1e3, -1e300] {
            let p = field.query(ObjectPoint::AtInfinity { slope }, Quantities::ALL);
            for (k, v) in props_f64(&p) {
                if v.to_f64().is_nan() || v == ExtReal::NegInfinity || v.to_f64() < 0.0 {
                    rep.fail(
                        &format!("{} slope {slope}", case.name),
                        format!("{k} = {v:?}"),
                    );
                }
            }
        }
    }
    rep.finish("no NaN on a grid with edges");
}
