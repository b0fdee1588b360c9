//! Property tests: projective invariants of the imaging matrices, and random
//! valid cameras (several decades of every length, both signs of `L_H` and
//! `t_p`, Keplerian, Galilean, afocal) that must never produce NaN or panic,
//! and whose closed form must equal the matrix path away from singularities.

use eca_core::optics::{Lens, Transform};
use eca_core::spec::{AfocalCentre, CameraSpec};
use eca_core::{Eca, EcaKind, HPoint, Method, PlaneZ, Position, VirtualCamera};
use proptest::prelude::*;

use crate::exact::geometry::{HP, M3};
use crate::exact::rational::{Q, q, to_f64};
use crate::exact_vs_core::{assert_no_nan, camera_fields, dof_fields, plane_fields};

// ---------------------------------------------------------------------------
// Strategies.

/// `10^e` for `e` uniform in `[lo, hi)`.
fn decades(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e: f64| 10f64.powf(e))
}

/// A signed value `±10^e`, or zero.
fn signed_decades(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        3 => (decades(lo, hi), any::<bool>()).prop_map(|(v, neg)| if neg { -v } else { v }),
    ]
}

fn lens_strategy() -> impl Strategy<Value = Lens> {
    (
        signed_decades(-3.0, 3.0).prop_filter("nonzero focal length", |f| *f != 0.0),
        signed_decades(-3.0, 2.0),
        signed_decades(-3.0, 3.0),
        signed_decades(-3.0, 2.0),
    )
        .prop_map(|(f, x, z, sep)| Lens {
            focal_length: f,
            axis_x: x,
            principal_plane_z: z,
            principal_plane_separation: sep,
        })
}

fn point_strategy() -> impl Strategy<Value = HPoint> {
    (signed_decades(-3.0, 3.0), signed_decades(-3.0, 3.0))
        .prop_map(|(x, z)| HPoint::from_cartesian(x, z))
}

/// The sensor–MLA configuration to draw.
#[derive(Clone, Copy, Debug)]
enum Mode {
    Keplerian,
    Galilean,
    Afocal,
    AfocalPw,
}

/// Where to put the main lens.
#[derive(Clone, Copy, Debug)]
enum Place {
    /// `H_z = f_H · r`, `r` drawn over two decades.
    Free(f64),
    /// Exactly one focal length from the MLA (P_W at infinity).
    AtFocal,
    /// Q_W at infinity, as computed in f64 (within an ulp or so).
    QInfinity,
    /// A hyperfocal position, as computed in f64.
    Hyperfocal(bool),
    /// Within `r` (relative) of the focal length.
    NearFocal(f64),
}

fn mode_strategy() -> impl Strategy<Value = Mode> {
    prop_oneof![
        Just(Mode::Keplerian),
        Just(Mode::Galilean),
        Just(Mode::Afocal),
        Just(Mode::AfocalPw),
    ]
}

fn place_strategy() -> impl Strategy<Value = Place> {
    prop_oneof![
        6 => decades(-1.0, 1.0).prop_map(Place::Free),
        1 => Just(Place::AtFocal),
        1 => Just(Place::QInfinity),
        1 => any::<bool>().prop_map(Place::Hyperfocal),
        1 => signed_decades(-15.0, -6.0).prop_map(Place::NearFocal),
    ]
}

/// A random camera description (not necessarily valid: callers skip the
/// ones that do not validate).
fn spec_strategy() -> impl Strategy<Value = CameraSpec> {
    (
        // Global scale of all lengths, then each length in its own decades.
        decades(-5.0, 4.0),
        decades(-3.0, -1.0), // d_s
        (1u32..40, decades(0.0, 1.6)),
        1i64..3000,                                 // n_s
        decades(-0.7, 0.7),                         // lens coverage of the sensor
        decades(-0.5, 2.0),                         // f_p / d_p
        (mode_strategy(), decades(-2.0, 0.3)),      // b offset
        (decades(0.0, 3.0), place_strategy()),      // f_H, placement
        signed_decades(-3.0, 2.0),                  // L_H / f_H
        (signed_decades(-3.0, 0.5), any::<bool>()), // t_p / d_p
    )
        .prop_map(
            |(scale, ds, (m, ratio), ns, cover, fp_rel, (mode, db), (f, place), lh, (tp, half))| {
                let ds = ds * scale;
                let afocal = matches!(mode, Mode::Afocal | Mode::AfocalPw);
                // Afocal Q_W cameras need an integer number of pixels per lens.
                let dp = if matches!(mode, Mode::Afocal) {
                    ds * m as f64
                } else {
                    ds * ratio
                };
                let np = (((ns as f64) * ds / dp * cover).round() as i64).max(1);
                let fp = dp * fp_rel;
                let b = match mode {
                    Mode::Keplerian => fp * (1.0 + db),
                    Mode::Galilean => fp * (1.0 - db.min(0.99)),
                    _ => fp,
                };
                let f = f * scale * 10.0;
                let e = b - fp;
                let bfp = b * fp;
                let h = match place {
                    Place::Free(r) => f * r,
                    Place::AtFocal => f,
                    Place::NearFocal(r) => f * (1.0 + r),
                    Place::QInfinity if !afocal => f + bfp / e,
                    Place::Hyperfocal(first) if !afocal => {
                        // d_p |g e - b f_p| = f_p d_s |g|
                        let s = if first { 1.0 } else { -1.0 };
                        f + dp * bfp / (dp * e - s * fp * ds)
                    }
                    Place::Hyperfocal(first) if afocal => {
                        let g = fp * dp / ds;
                        if first { f + g } else { f - g }
                    }
                    _ => f * 1.5,
                };
                let shift = tp * dp + if half { 0.5 * ds } else { 0.0 };
                let mut s = eca_tests::stress_set::micro_lens(
                    (ds, ns),
                    (dp, np),
                    (fp, b),
                    shift,
                    Some(eca_tests::stress_set::main_lens(f, f * 0.5, lh * f, h)),
                );
                if matches!(mode, Mode::AfocalPw) {
                    s.eca.afocal_centre = AfocalCentre::Pw;
                }
                s
            },
        )
}

/// Camera indices to look at: both ends, the middle, and a few more.
fn indices(len: usize, extra: u64) -> Vec<usize> {
    let mut v = vec![0, 1, len / 2, len.saturating_sub(2), len.saturating_sub(1)];
    if len > 0 {
        v.push((extra % len as u64) as usize);
        v.push(((extra >> 20) % len as u64) as usize);
    }
    v.retain(|&i| i < len);
    v.sort_unstable();
    v.dedup();
    v
}

// ---------------------------------------------------------------------------
// Imaging invariants.

fn exact_point(p: &HPoint) -> HP {
    HP {
        x: q(p.x),
        z: q(p.z),
        w: q(p.w),
    }
}

fn exact_lens(l: &Lens) -> M3 {
    M3::lens(
        &q(l.focal_length),
        &q(l.axis_x),
        &q(l.principal_plane_z),
        &q(l.principal_plane_separation),
    )
}

/// Whether `a` (f64) and `e` (exact) are the same projective point within a
/// relative tolerance on the 2×2 minors.
fn near_exact(a: &HPoint, e: &HP, rel: f64) -> bool {
    let ev = [to_f64(&e.x), to_f64(&e.z), to_f64(&e.w)];
    a.same_point(&HPoint::new(ev[0], ev[1], ev[2]), rel)
}

fn norm_m(m: &Transform) -> f64 {
    m.rows().iter().flatten().map(|v| v * v).sum::<f64>().sqrt()
}

fn norm_p(p: &HPoint) -> f64 {
    (p.x * p.x + p.z * p.z + p.w * p.w).sqrt()
}

/// A first-order bound on the relative (projective) error of a result
/// computed from matrices and a point of the given norms: a few dozen
/// rounding errors of the largest intermediate, relative to the result.
fn bound(norms: &[f64], result: &HPoint) -> f64 {
    let size: f64 = norms.iter().product();
    (64.0 * f64::EPSILON * size / norm_p(result)).max(1e-15)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Imaging a point and imaging it back with the inverse matrix returns
    /// the start (as a projective point).
    #[test]
    fn inverse_imaging_returns_the_start(lens in lens_strategy(), p in point_strategy()) {
        let m = lens.matrix();
        let inv = m.try_inverse().expect("a lens matrix is invertible (det = f³)");
        let img = m.apply(p);
        let back = inv.apply(img);
        // Relative accuracy of a round trip: a few ulps times the condition
        // number of the matrix.
        let kappa = norm_m(&m) * norm_m(&inv);
        let tol = (1024.0 * f64::EPSILON * kappa).max(1e-15);
        // (Beyond 1e-3 the round trip is too ill-conditioned to say much.)
        prop_assert!(
            tol > 1e-3 || back.same_point(&p, tol),
            "{p:?} -> {img:?} -> {back:?} (tol {tol:e})"
        );
        // And the forward image agrees with the exact one.
        let e = exact_lens(&lens).apply(&exact_point(&p));
        let tol = bound(&[norm_m(&m), norm_p(&p)], &img);
        prop_assert!(near_exact(&img, &e, tol), "{img:?} vs exact {e:?}");
    }

    /// Composing matrices equals applying them in turn, both ways of
    /// writing the composition.
    #[test]
    fn composition_equals_applying_in_turn(
        a in lens_strategy(),
        b in lens_strategy(),
        (dx, dz) in (signed_decades(-3.0, 3.0), signed_decades(-3.0, 3.0)),
        p in point_strategy(),
    ) {
        let t = Transform::translation(dx, dz);
        let (ma, mb) = (a.matrix(), b.matrix());
        let in_turn = t.apply(mb.apply(ma.apply(p)));
        let composed = ma.then(mb).then(t).apply(p);
        let composed2 = t.then_after(mb.then_after(ma)).apply(p);
        let tol = bound(&[norm_m(&t), norm_m(&mb), norm_m(&ma), norm_p(&p)], &in_turn);
        prop_assert!(composed.same_point(&in_turn, tol), "{composed:?} vs {in_turn:?}");
        prop_assert!(composed2.same_point(&in_turn, tol));
        // Exactly, the composition is associative and equals applying in turn.
        let (ea, eb) = (exact_lens(&a), exact_lens(&b));
        let et = M3::translation(q(dx), q(dz));
        let ep = exact_point(&p);
        let step = et.apply(&eb.apply(&ea.apply(&ep)));
        let whole = et.mul(&eb).mul(&ea).apply(&ep);
        prop_assert_eq!(&step, &whole);
        prop_assert!(near_exact(&in_turn, &step, tol));
    }

    /// Scaling a homogeneous point by any nonzero factor changes nothing:
    /// not its image, not its Cartesian position, not its slope.
    #[test]
    fn scaling_a_point_changes_nothing(
        lens in lens_strategy(),
        p in point_strategy(),
        s in signed_decades(-6.0, 6.0).prop_filter("nonzero", |s| *s != 0.0),
        k in -30i32..30,
    ) {
        let m = lens.matrix();
        let ps = p.scaled(s);
        prop_assert!(ps.same_point(&p, 1e-15));
        let tol = bound(&[norm_m(&m), norm_p(&p)], &m.apply(p));
        prop_assert!(m.apply(ps).same_point(&m.apply(p), tol));
        let (x, z) = p.to_cartesian().expect("finite");
        let (xs, zs) = ps.to_cartesian().expect("finite");
        prop_assert!((x - xs).abs() <= 4.0 * f64::EPSILON * x.abs());
        prop_assert!((z - zs).abs() <= 4.0 * f64::EPSILON * z.abs());
        // A power of two scales exactly: everything is bit-identical.
        let two_k = 2f64.powi(k);
        let p2 = p.scaled(two_k);
        prop_assert_eq!(p2.to_cartesian(), p.to_cartesian());
        prop_assert_eq!(p2.slope(), p.slope());
        let (i1, i2) = (m.apply(p), m.apply(p2));
        prop_assert_eq!(i2.to_cartesian(), i1.to_cartesian());
        prop_assert_eq!(
            PlaneZ::from_homogeneous(i2.z, i2.w),
            PlaneZ::from_homogeneous(i1.z, i1.w)
        );
        // Directions too (the origin has none).
        if p.x != 0.0 || p.z != 0.0 {
            let d = HPoint::direction(p.x, p.z);
            prop_assert_eq!(d.scaled(two_k).slope(), d.slope());
            let tol = bound(&[norm_m(&m), norm_p(&d)], &m.apply(d));
            prop_assert!(m.apply(d.scaled(s)).same_point(&m.apply(d), tol));
        }
        // And exactly.
        let e = exact_lens(&lens);
        let ep = exact_point(&p);
        let eps = HP { x: &ep.x * q(s), z: &ep.z * q(s), w: &ep.w * q(s) };
        let (i, j) = (e.apply(&ep), e.apply(&eps));
        prop_assert_eq!(i.plane_z(), j.plane_z());
        if !i.at_infinity() {
            prop_assert_eq!(i.on_plane(), j.on_plane());
        }
    }
}

// ---------------------------------------------------------------------------
// Random cameras.

/// Every f64 that is not a typed infinity must be finite.
fn assert_finite_plain(ctx: &str, c: &VirtualCamera) {
    for (k, v) in camera_fields(c) {
        if !k.starts_with("dof.") {
            assert!(v.is_finite(), "{ctx}: {k} = {v}");
        }
    }
}

fn exercise(spec: &CameraSpec, extra: u64) -> Option<Eca> {
    let camera = spec.validate().ok()?;
    let eca = Eca::new(&camera);
    let ctx = format!("{spec:?}");
    assert!(!eca.is_empty());
    assert_no_nan(&ctx, &plane_fields(&eca.planes()));
    assert_no_nan(&ctx, &dof_fields(&eca.depth_of_field()));
    let (dp, ds) = eca.pitches();
    assert!(!dp.is_nan() && !ds.is_nan(), "{ctx}: pitches");
    for i in indices(eca.len(), extra) {
        for method in [Method::ClosedForm, Method::Matrix] {
            let c = eca
                .camera_with(i, method)
                .unwrap_or_else(|| panic!("{ctx}: camera {i} missing"));
            let cctx = format!("{ctx} cam {i} {method:?}");
            assert_no_nan(&cctx, &camera_fields(&c));
            assert_finite_plain(&cctx, &c);
            assert!(c.angle_of_view >= 0.0, "{cctx}: negative angle of view");
            assert!(c.sensor.min <= c.sensor.max, "{cctx}: sensor min > max");
        }
        for (t, v) in eca.camera_elements(i).take(3) {
            let el = eca.element_of(t, v);
            for p in [
                el.dmu_centre,
                el.pixel_centre,
                el.dmu_edges[0],
                el.pixel_edges[1],
            ] {
                assert!(
                    !p.x.is_nan() && !p.z.is_nan() && !p.w.is_nan(),
                    "{ctx}: element"
                );
            }
        }
    }
    assert!(eca.camera(eca.len()).is_none());
    Some(eca)
}

/// How far (relatively) a configuration is from each singularity, in f64.
fn distance_to_singularities(eca: &Eca) -> f64 {
    let c = eca.camera_spec();
    let Some(m) = c.main_lens() else { return 1.0 };
    let (f, h) = (m.focal_length, m.position);
    let (b, fp, ds, dp) = (
        c.sensor_distance(),
        c.mla_focal_length(),
        c.pixel_pitch(),
        c.mla_pitch(),
    );
    let g = h - f;
    let e = b - fp;
    let wq = g * e - b * fp;
    let mut d = (g / f).abs();
    if e != 0.0 {
        d = d.min((e / fp).abs());
        d = d.min(wq.abs() / (g * e).abs().max(b * fp));
    }
    let (a, p) = match eca.kind() {
        EcaKind::AfocalQw => (f * ds / fp, f * dp / g.abs()),
        _ => (f * dp / g.abs(), f * fp * ds / wq.abs()),
    };
    d.min((a - p).abs() / (a + p))
}

/// Cancellation factor of the matrix path's pixel-image weight: the
/// composed `L_main · L_t` is applied to `(x, -b, 1)`, so `ŵ` is a sum of
/// terms of size `b f_p`, `b |g|` and `f_p |g|` whose exact value is `w_Q`.
fn matrix_weight_condition(eca: &Eca) -> f64 {
    let c = eca.camera_spec();
    let Some(m) = c.main_lens() else { return 1.0 };
    let g = (m.position - m.focal_length).abs();
    let (b, fp) = (c.sensor_distance(), c.mla_focal_length());
    let wq = (m.position - m.focal_length) * (b - fp) - b * fp;
    (b * fp + b * g + fp * g) / wq.abs()
}

/// Compares two cameras from the two methods with scale-aware tolerances.
///
/// The matrix path is plain `f64`: differences of far-off-axis positions
/// lose digits in proportion to the largest coordinate involved, and lines
/// between the centre and the sensor (angles, the depth of field's `L`) in
/// proportion to `(|z_c| + |z_s| + |x_c| + |x_s|) / |z_c - z_s|`. The
/// tolerances carry those factors.
fn methods_agree(
    ctx: &str,
    cf: &VirtualCamera,
    mx: &VirtualCamera,
    tol: f64,
) -> Result<(), TestCaseError> {
    let close = |name: &str, a: f64, b: f64, floor: f64| -> Result<(), TestCaseError> {
        let scale = a.abs().max(b.abs()).max(floor);
        prop_assert!(
            a == b || (a - b).abs() <= tol * scale,
            "{}: {}: closed form {:e}, matrix {:e} (scale {:e})",
            ctx,
            name,
            a,
            b,
            scale
        );
        Ok(())
    };
    prop_assert_eq!(cf.index, mx.index);
    prop_assert_eq!(cf.aperture, mx.aperture);
    prop_assert_eq!(cf.centre_nature, mx.centre_nature, "{}", ctx);
    prop_assert_eq!(cf.sensor.nature, mx.sensor.nature, "{}", ctx);
    prop_assert_eq!(cf.sensor.pixels, mx.sensor.pixels);
    prop_assert_eq!(cf.sensor.first_element, mx.sensor.first_element);
    prop_assert_eq!(
        cf.depth_of_field.status,
        mx.depth_of_field.status,
        "{}: dof status",
        ctx
    );
    let ap = cf.aperture_pitch.abs();
    let centre_scale = cf.centre.on_plane().abs().max(ap);
    match (cf.centre, mx.centre) {
        (Position::Finite { x: a, z: za }, Position::Finite { x: b, z: zb }) => {
            close("centre.x", a, b, centre_scale)?;
            close("centre.z", za, zb, 0.0)?;
        }
        (Position::AtInfinity { slope: a }, Position::AtInfinity { slope: b }) => {
            close("centre.slope", a, b, centre_scale)?
        }
        (a, b) => prop_assert!(false, "{}: centre {:?} vs {:?}", ctx, a, b),
    }
    close(
        "aperture_pitch",
        cf.aperture_pitch,
        mx.aperture_pitch,
        centre_scale,
    )?;
    let s = &cf.sensor;
    let sensor_scale = s.min.abs().max(s.max.abs());
    match (s.plane, mx.sensor.plane) {
        (PlaneZ::Finite(a), PlaneZ::Finite(b)) => close("sensor.z", a, b, 0.0)?,
        (PlaneZ::Infinity, PlaneZ::Infinity) => {}
        (a, b) => prop_assert!(false, "{}: sensor plane {:?} vs {:?}", ctx, a, b),
    }
    close("sensor.min", s.min, mx.sensor.min, sensor_scale)?;
    close("sensor.max", s.max, mx.sensor.max, sensor_scale)?;
    close("sensor.centre", s.centre, mx.sensor.centre, sensor_scale)?;
    close(
        "sensor.pixel_pitch",
        s.pixel_pitch,
        mx.sensor.pixel_pitch,
        sensor_scale / s.pixels as f64,
    )?;
    // Conditioning of the lines from the centre to the sensor.
    let (kz, kx) = match (cf.centre, s.plane) {
        (Position::Finite { x, z: zc }, PlaneZ::Finite(zs)) => {
            let dz = (zc - zs).abs();
            ((zc.abs() + zs.abs()) / dz, (x.abs() + sensor_scale) / dz)
        }
        _ => (0.0, 0.0),
    };
    // Angles: absolute, on the scale of a radian.
    let angle_floor = 1.0 + kz + kx;
    close(
        "view_direction",
        cf.view_direction,
        mx.view_direction,
        angle_floor,
    )?;
    close(
        "angle_of_view",
        cf.angle_of_view,
        mx.angle_of_view,
        angle_floor,
    )?;
    let (d1, d2) = (&cf.depth_of_field, &mx.depth_of_field);
    let zs = [
        cf.centre.plane().finite().unwrap_or(0.0),
        s.plane.finite().unwrap_or(0.0),
    ];
    let dof_scale = zs[0].abs().max(zs[1].abs());
    for (name, a, b, floor) in [
        ("dof.near", d1.near, d2.near, dof_scale),
        ("dof.far", d1.far, d2.far, dof_scale),
        (
            "dof.total",
            d1.total,
            d2.total,
            d1.total.finite().unwrap_or(0.0).abs() * (1.0 + kz),
        ),
    ] {
        match (a.finite(), b.finite()) {
            (Some(a), Some(b)) => close(name, a, b, floor)?,
            (None, None) => prop_assert_eq!(a, b, "{}: {}", ctx, name),
            _ => prop_assert!(false, "{}: {}: {:?} vs {:?}", ctx, name, a, b),
        }
    }
    Ok(())
}

/// Runs `test` on `cases` random inputs of `strategy` and fails unless at
/// least `floor` of them were actually checked (`test` returns whether it
/// checked its input, or skipped it as out of scope): a property test that
/// skips everything proves nothing.
fn run_counted<S: Strategy>(
    name: &str,
    cases: u32,
    floor: usize,
    strategy: S,
    test: impl Fn(S::Value) -> Result<bool, TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let checked = std::cell::Cell::new(0usize);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases,
        ..ProptestConfig::default()
    });
    runner
        .run(&strategy, |v| {
            if test(v)? {
                checked.set(checked.get() + 1);
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let n = checked.get();
    assert!(
        n >= floor,
        "{name}: only {n} of {cases} random cases were checked (floor {floor})"
    );
    println!("{name}: {n} of {cases} random cases checked");
}

/// Random valid cameras, singular placements included: no NaN, no panic, no
/// untyped infinity, in any field of any camera, the depth of field or the
/// plane report; and moving the main lens keeps it so. At least 300 of the
/// 384 random descriptions must be valid cameras (about 383 are; the rest
/// exercise the validation only).
#[test]
fn random_cameras_never_nan_or_panic() {
    run_counted(
        "random_cameras_never_nan_or_panic",
        384,
        300,
        (spec_strategy(), any::<u64>(), decades(-1.0, 1.0)),
        |(spec, extra, move_to)| {
            let Some(eca) = exercise(&spec, extra) else {
                return Ok(false);
            };
            let f = spec.main_lens.as_ref().map_or(1.0, |m| m.focal_length);
            if let Ok(moved) = eca.with_main_lens_position(f * move_to) {
                let ctx = format!("{spec:?} moved to {}", f * move_to);
                assert_no_nan(&ctx, &plane_fields(&moved.planes()));
                for i in indices(moved.len(), extra) {
                    let c = moved.camera(i).expect("camera");
                    assert_no_nan(&ctx, &camera_fields(&c));
                    assert_finite_plain(&ctx, &c);
                }
            }
            let mut bare = spec.clone();
            bare.main_lens = None;
            exercise(&bare, extra);
            Ok(true)
        },
    );
}

/// Away from every singularity (1e-3 relative), the closed form and the
/// plain-f64 matrix path agree to a relative tolerance of 1e-11 times the
/// matrix path's cancellation factor (and the geometric conditioning
/// factors of `methods_agree`). At least 160 of the 384 random cases must
/// be compared (about 260 are; the others are invalid or near a
/// singularity, where `stress` bounds the matrix path).
#[test]
fn closed_form_equals_matrix_path() {
    run_counted(
        "closed_form_equals_matrix_path",
        384,
        160,
        (spec_strategy(), any::<u64>()),
        |(spec, extra)| {
            let Ok(camera) = spec.validate() else {
                return Ok(false);
            };
            let eca = Eca::new(&camera);
            let tol = 1e-11 * (1.0 + matrix_weight_condition(&eca));
            if distance_to_singularities(&eca) <= 1e-3 || tol >= 1e-4 {
                return Ok(false);
            }
            for i in indices(eca.len(), extra) {
                let cf = eca.camera_with(i, Method::ClosedForm).expect("camera");
                let mx = eca.camera_with(i, Method::Matrix).expect("camera");
                methods_agree(&format!("{spec:?} cam {i}"), &cf, &mx, tol)?;
            }
            Ok(true)
        },
    );
}

/// The exact-geometry helpers agree with the core on a known value.
#[test]
fn exact_lens_matches_core_lens() {
    let l = Lens::thick(80.0, 100.0, 5.0);
    let p = HPoint::from_cartesian(0.3, -0.42);
    let e = exact_lens(&l).apply(&exact_point(&p));
    assert!(near_exact(&l.matrix().apply(p), &e, 1e-15));
    let det: Q = exact_lens(&l).det();
    assert_eq!(det, q(80.0) * q(80.0) * q(80.0));
}

/// What holds of the real and theoretical baselines (docs/model.md, "Real
/// and theoretical baselines"): where every camera's pixel block is its
/// lens cell (an integer number of pixels per lens, pixel edges on the cell
/// edges, as the Table I cameras), the real baseline never exceeds the
/// theoretical one, at any depth. (Where blocks are wider than cells — a
/// non-integer number of pixels per lens — it can: the wider blocks see
/// more; the docs give the measured excess.)
#[test]
fn real_baseline_never_exceeds_the_theoretical_one_where_blocks_are_cells() {
    use eca_core::ExtReal;
    use eca_core::field::{Field, ObjectPoint, Quantities};
    let mut pw = CameraSpec::table_i_afocal();
    pw.eca.afocal_centre = AfocalCentre::Pw;
    for spec in [
        CameraSpec::table_i_focused(),
        CameraSpec::table_i_afocal(),
        pw,
    ] {
        let eca = Eca::new(&spec.validate().expect("valid"));
        let field = Field::new(&eca);
        let mut compared = 0;
        for k in 0..4000 {
            // Depths from 150 mm to 20 m, log-spaced, on and off the axis.
            let z = 150.0 * (20_000.0f64 / 150.0).powf(k as f64 / 3999.0);
            for x in [0.0, 5.0] {
                let p = field.query(ObjectPoint::Finite { x, z }, Quantities::ALL);
                if let (Some(ExtReal::Finite(real)), Some(ExtReal::Finite(theory))) =
                    (p.baseline, p.baseline_theory)
                {
                    assert!(
                        real <= theory * (1.0 + 1e-12) + 1e-9,
                        "{}: z = {z}, x = {x}: real {real} > theoretical {theory}",
                        spec.name
                    );
                    compared += 1;
                }
            }
        }
        assert!(
            compared > 4000,
            "{}: only {compared} points compared",
            spec.name
        );
    }
}

/// The gap of an infinite depth of field is reported in increasing z on
/// both sides of the position where the virtual sensor goes to infinity,
/// and there (docs/model.md, "Depth of field"): before, its two limits
/// swapped when the sensor was at infinity.
#[test]
fn infinite_dof_gaps_are_ordered_by_z_on_both_sides_of_a_sensor_at_infinity() {
    use eca_core::{DofStatus, ExtReal};
    let base = CameraSpec::table_i_focused();
    let hq = to_f64(&eca_tests::stress_set::q_infinity_position(&base));
    let mut infinite = 0;
    for k in -200..=200 {
        let h = hq * (1.0 + k as f64 * 1e-4);
        let Ok(c) = eca_tests::stress_set::at_h(&base, h).validate() else {
            continue;
        };
        let eca = Eca::new(&c);
        let d = eca.depth_of_field();
        if d.status == DofStatus::Infinite {
            let (ExtReal::Finite(near), ExtReal::Finite(far)) = (d.near, d.far) else {
                panic!("H_z = {h}: an infinite depth of field with limits {d:?}");
            };
            assert!(near < far, "H_z = {h}: near {near} >= far {far}");
            infinite += 1;
        }
    }
    assert!(
        infinite > 50,
        "only {infinite} positions with an infinite depth of field"
    );
}
