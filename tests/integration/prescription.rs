//! Lens prescriptions: first-order data against an exact-rational
//! reference from the same binary inputs, the thick-lens formulas, the
//! Zemax reader against the TOML form, and `eca lens`.

use eca_core::prescription::{FirstOrder, Prescription, Surface, SystemAperture};
use num_traits::{Signed, Zero};

use crate::cli::eca;
use crate::exact::rational::{Q, q, qi, to_f64, ulps};

/// The exact first-order data: the paraxial matrices in rationals, by the
/// textbook derivation (not the core's code path): ray trace of the axial
/// ray from infinity and its reverse, and the chief ray from the stop's
/// centre.
struct ExactLens {
    efl: Q,
    ffd: Q,
    bfd: Q,
    front_pp: Q,
    back_pp: Q,
    separation: Q,
    ep: Q,
    ep_diameter: Q,
    xp: Q,
    xp_diameter: Q,
    f_number: Q,
}

/// Traces `(y, n u)` from the vertex plane of surface `from` (before its
/// refraction) through surfaces `from..to` and the gaps after each but the
/// last; returns the ray just after surface `to - 1`.
fn trace(s: &[Surface], from: usize, to: usize, mut y: Q, mut w: Q) -> (Q, Q) {
    for k in from..to {
        let n_before = if k == 0 { qi(1) } else { q(s[k - 1].index) };
        let c = if s[k].radius.is_infinite() {
            Q::zero()
        } else {
            qi(1) / q(s[k].radius)
        };
        w -= &y * (q(s[k].index) - n_before) * c;
        if k + 1 < to {
            y += &w * q(s[k].thickness) / q(s[k].index);
        }
    }
    (y, w)
}

fn exact(lens: &Prescription) -> ExactLens {
    let s = lens.surfaces();
    let n = s.len();
    let n_out = q(s[n - 1].index);
    let length: Q = s[..n - 1].iter().map(|x| q(x.thickness)).sum();
    // Axial ray from infinity at height 1.
    let (y1, w1) = trace(s, 0, n, qi(1), Q::zero());
    let efl = -&n_out / &w1;
    let bfd = -&y1 * &n_out / &w1;
    let back_pp = &bfd - &efl;
    // The reverse: a ray leaving parallel at height 1 came from the front
    // focal point; find it by linearity from two traced rays.
    let (_, wb) = trace(s, 0, n, Q::zero(), qi(1));
    // α (1, 0) + β (0, 1) in → ω_out = 0: α w1 + β wb = 0.
    let (alpha, beta) = (wb, -w1.clone());
    // Input ray (α, β): crosses the axis at -α/β (air).
    let ffd = -&alpha / &beta;
    let efl_front = qi(1) / -&w1; // = f in air on the object side
    let front_pp = &ffd + &efl_front;
    let separation = &length + &back_pp - &front_pp;
    // Stop.
    let k = lens.stop();
    let stop_plane_ray = |y0: Q, w0: Q| -> (Q, Q) {
        if k == 0 {
            return (y0, w0);
        }
        let (y, w) = trace(s, 0, k, y0, w0);
        let prev = &s[k - 1];
        (&y + &w * q(prev.thickness) / q(prev.index), w)
    };
    // Entrance pupil: the object-space point whose ray reaches the stop at
    // its centre. Rays (1, 0) and (0, 1) at the first vertex reach the stop
    // at heights a and b; the ray (−e, 1) from axial point e arrives at
    // −e a + b = 0.
    let (a_st, _) = stop_plane_ray(qi(1), Q::zero());
    let (b_st, _) = stop_plane_ray(Q::zero(), qi(1));
    let ep = &b_st / &a_st;
    let stop_semi = match lens.aperture() {
        None => q(s[k].semi_diameter),
        Some(SystemAperture::EntrancePupilDiameter(d)) => (&a_st * q(d) / qi(2)).abs(),
        Some(SystemAperture::FNumber(nf)) => (&a_st * (&efl / (&n_out * q(nf))) / qi(2)).abs(),
    };
    let ep_diameter = qi(2) * &stop_semi / a_st.abs();
    // Exit pupil: the chief ray from the stop's centre, traced on.
    let (yc, wc) = trace(s, k, n, Q::zero(), qi(1));
    let xp = -&yc * &n_out / &wc;
    // A ray from the stop's edge parallel to the chief ray's start … the
    // pupil height: trace (r, 1) and evaluate at the exit pupil plane.
    let (ye, we) = trace(s, k, n, stop_semi.clone(), qi(1));
    let xp_semi = (&ye + &we * &xp / &n_out).abs();
    let xp_diameter = qi(2) * xp_semi;
    let f_number = (&efl / (&n_out * &ep_diameter)).abs();
    ExactLens {
        efl,
        ffd,
        bfd,
        front_pp,
        back_pp,
        separation,
        ep,
        ep_diameter,
        xp,
        xp_diameter,
        f_number,
    }
}

fn pairs(d: &FirstOrder, e: &ExactLens) -> Vec<(&'static str, f64, f64)> {
    vec![
        ("efl", d.efl.to_f64(), to_f64(&e.efl)),
        ("ffd", d.ffd.to_f64(), to_f64(&e.ffd)),
        ("bfd", d.bfd.to_f64(), to_f64(&e.bfd)),
        (
            "front_pp",
            d.front_principal_plane.to_f64(),
            to_f64(&e.front_pp),
        ),
        (
            "back_pp",
            d.back_principal_plane.to_f64(),
            to_f64(&e.back_pp),
        ),
        (
            "separation",
            d.principal_plane_separation.to_f64(),
            to_f64(&e.separation),
        ),
        ("ep", d.entrance_pupil.to_f64(), to_f64(&e.ep)),
        (
            "ep_diameter",
            d.entrance_pupil_diameter.to_f64(),
            to_f64(&e.ep_diameter),
        ),
        ("xp", d.exit_pupil.to_f64(), to_f64(&e.xp)),
        (
            "xp_diameter",
            d.exit_pupil_diameter.to_f64(),
            to_f64(&e.xp_diameter),
        ),
        ("f_number", d.f_number.to_f64(), to_f64(&e.f_number)),
    ]
}

fn surface(radius: f64, thickness: f64, index: f64, semi: f64, stop: bool) -> Surface {
    Surface {
        radius,
        thickness,
        index,
        semi_diameter: semi,
        stop,
    }
}

/// Lenses with the stop in front, inside and behind, each aperture kind.
fn lenses() -> Vec<Prescription> {
    let inf = f64::INFINITY;
    vec![
        // The achromat of assets/lenses.
        Prescription::new(
            vec![
                surface(33.34, 9.0, 1.56883, 12.7, true),
                surface(-22.28, 2.5, 1.72825, 12.7, false),
                surface(-291.07, 0.0, 1.0, 12.7, false),
            ],
            Some(SystemAperture::EntrancePupilDiameter(12.5)),
        )
        .unwrap(),
        // A triplet-like lens with an internal stop on a flat surface.
        Prescription::new(
            vec![
                surface(21.48, 2.0, 1.6204, 6.0, false),
                surface(-124.1, 5.26, 1.0, 6.0, false),
                surface(-19.1, 1.25, 1.6034, 4.5, false),
                surface(inf, 0.5, 1.0, 3.9, true),
                surface(22.0, 4.695, 1.0, 4.5, false),
                surface(328.9, 2.25, 1.6204, 5.5, false),
                surface(-16.7, 0.0, 1.0, 5.5, false),
            ],
            Some(SystemAperture::FNumber(4.5)),
        )
        .unwrap(),
        // A meniscus with the stop behind it, sized by its semi-diameter.
        Prescription::new(
            vec![
                surface(-40.0, 4.0, 1.5, 9.0, false),
                surface(-25.0, 7.0, 1.0, 9.0, false),
                surface(inf, 0.0, 1.0, 3.0, true),
            ],
            None,
        )
        .unwrap(),
    ]
}

/// Every first-order quantity within 1 ulp of the exact value from the same
/// binary inputs (the core computes in double-double; measured: 0 ulps).
#[test]
fn first_order_data_equal_the_exact_reference() {
    let mut worst = 0u64;
    for (i, lens) in lenses().iter().enumerate() {
        let d = lens.first_order();
        let e = exact(lens);
        for (name, got, want) in pairs(&d, &e) {
            assert!(got.is_finite(), "lens {i} {name}: {got}");
            let u = ulps(got, want);
            worst = worst.max(u);
            assert!(u <= 1, "lens {i} {name}: {got} vs exact {want} ({u} ulps)");
        }
    }
    eprintln!("prescription first-order data: worst error {worst} ulps");
}

/// The thick-lens formulas: `1/f = (n−1)(1/R₁ − 1/R₂ + (n−1) d/(n R₁ R₂))`,
/// principal planes at `−f (n−1) d/(n R₂)` from the first vertex and
/// `−f (n−1) d/(n R₁)` from the last.
#[test]
fn a_singlet_follows_the_thick_lens_formulas() {
    for (r1, r2, d, n) in [
        (50.0, -50.0, 6.0, 1.5),
        (30.0, 120.0, 4.0, 1.7),
        (-80.0, -20.0, 3.0, 1.6),
    ] {
        let lens = Prescription::new(
            vec![
                surface(r1, d, n, 10.0, true),
                surface(r2, 0.0, 1.0, 10.0, false),
            ],
            None,
        )
        .unwrap();
        let f = 1.0 / ((n - 1.0) * (1.0 / r1 - 1.0 / r2 + (n - 1.0) * d / (n * r1 * r2)));
        let got = lens.first_order();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        assert!(
            close(got.efl.to_f64(), f),
            "{r1} {r2}: {:?} vs {f}",
            got.efl
        );
        let h1 = -f * (n - 1.0) * d / (n * r2);
        let h2 = -f * (n - 1.0) * d / (n * r1);
        assert!(close(got.front_principal_plane.to_f64(), h1));
        assert!(close(got.back_principal_plane.to_f64(), h2));
        assert!(close(got.principal_plane_separation.to_f64(), d + h2 - h1));
        assert!(close(got.ffd.to_f64(), h1 - f) && close(got.bfd.to_f64(), f + h2));
        // The stop is the first surface: the entrance pupil is on it.
        assert_eq!(got.entrance_pupil.to_f64(), 0.0);
        assert_eq!(got.entrance_pupil_diameter.to_f64(), 20.0);
    }
}

/// An afocal lens: a glass ball-like singlet (n = 2, R = ±8 mm) whose
/// thickness (32 mm) makes the powers cancel exactly — focal points and
/// principal planes at infinity, never NaN.
#[test]
fn an_afocal_lens_reports_infinities() {
    // φ₁ = φ₂ = 1/8, reduced gap 16: C = −(φ₁ + φ₂ − φ₁ φ₂ · 16) = 0.
    let afocal = Prescription::new(
        vec![
            surface(8.0, 32.0, 2.0, 5.0, true),
            surface(-8.0, 0.0, 1.0, 5.0, false),
        ],
        None,
    )
    .unwrap();
    let d = afocal.first_order();
    for v in [
        d.efl,
        d.ffd,
        d.bfd,
        d.front_principal_plane,
        d.back_principal_plane,
    ] {
        assert!(v.to_f64().is_infinite(), "{v:?}");
    }
    assert!(!d.principal_plane_separation.to_f64().is_nan());
    assert!(!d.f_number.to_f64().is_nan());
    // Its exit pupil is finite: the stop imaged by the second surface.
    assert!(d.exit_pupil.to_f64().is_finite());
    let e = Prescription::new(
        afocal.surfaces().to_vec(),
        Some(SystemAperture::FNumber(2.0)),
    )
    .unwrap_err();
    assert!(e.to_string().contains("afocal"), "{e}");
}

/// The Zemax file and the TOML form of the achromat give the same data
/// (the file has curvatures, the TOML radii: equal to a few ulps).
#[test]
fn zemax_and_toml_prescriptions_agree() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/lenses");
    let zmx = eca_io::prescription::load(&root.join("achromat.zmx"), "--prescription").unwrap();
    let toml = eca_io::prescription::load(&root.join("achromat.toml"), "--prescription").unwrap();
    assert_eq!(zmx.surfaces().len(), 3);
    assert_eq!(zmx.stop(), 0);
    assert_eq!(zmx.surfaces()[1].index, 1.72825);
    let (a, b) = (zmx.first_order(), toml.first_order());
    let e = exact(&toml);
    for ((name, x, _), (_, y, want)) in pairs(&a, &e).into_iter().zip(pairs(&b, &e)) {
        assert!(
            (x - y).abs() <= 1e-12 * y.abs().max(1.0),
            "{name}: {x} vs {y}"
        );
        assert!((y - want).abs() <= 1e-13 * want.abs().max(1.0), "{name}");
    }
}

#[test]
fn eca_lens_prints_the_first_order_row() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/lenses");
    let path = root.join("achromat.toml");
    let out = eca(&["lens", "--prescription", path.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "efl_mm,ffd_mm,bfd_mm,front_principal_plane_mm,back_principal_plane_mm,\
         principal_plane_separation_mm,entrance_pupil_mm,entrance_pupil_diameter_mm,\
         exit_pupil_mm,exit_pupil_diameter_mm,f_number"
    );
    let row: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let lens = eca_io::prescription::load(&path, "--prescription").unwrap();
    let d = lens.first_order();
    assert_eq!(row[0], d.efl.to_f64());
    assert_eq!(row[5], d.principal_plane_separation.to_f64());
    assert_eq!(row[10], d.f_number.to_f64());
    // Errors name the file, the line and what is allowed; nothing on stdout.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.zmx");
    std::fs::write(&bad, "SURF 0\nSURF 1\n  TYPE TOROIDAL\nSURF 2\n").unwrap();
    let out = eca(&["lens", "--prescription", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.zmx: line 3: surface type `TOROIDAL` is not supported"),
        "{err}"
    );
    let out = eca(&["lens", "--prescription", "lens.txt"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn bad_prescriptions_name_the_surface_and_the_field() {
    let ok = || surface(20.0, 3.0, 1.5, 5.0, true);
    let cases: Vec<(Vec<Surface>, &str)> = vec![
        (vec![], "none given"),
        (
            vec![Surface {
                radius: 0.0,
                ..ok()
            }],
            "surface 0: radius = 0",
        ),
        (
            vec![
                ok(),
                Surface {
                    index: 0.5,
                    stop: false,
                    ..ok()
                },
            ],
            "surface 1: index = 0.5",
        ),
        (
            vec![
                Surface {
                    thickness: -1.0,
                    ..ok()
                },
                ok(),
            ],
            "surface 0: thickness = -1",
        ),
        (
            vec![Surface {
                semi_diameter: f64::NAN,
                ..ok()
            }],
            "semi_diameter = NaN",
        ),
        (vec![ok(), ok()], "surface 1: stop: a second aperture stop"),
        (
            vec![Surface {
                stop: false,
                ..ok()
            }],
            "no surface is the aperture stop",
        ),
    ];
    for (surfaces, want) in cases {
        let e = Prescription::new(surfaces, None).unwrap_err();
        assert!(e.to_string().contains(want), "{e} (wanted {want})");
    }
    let e = Prescription::new(vec![ok()], Some(SystemAperture::FNumber(-2.0))).unwrap_err();
    assert!(
        e.to_string().starts_with("f_number = -2 is not allowed"),
        "{e}"
    );
}

/// A prescription as the main lens (docs/model.md, "A prescription as the
/// main lens"): its first-order data placed at the named vertex give the
/// same ECA, bit for bit, as the thick lens written with those numbers; the
/// first vertex places the lens `length` further; moving the lens moves its
/// principal planes and exit pupil with it; the description round-trips.
#[test]
fn a_prescription_main_lens_is_its_first_order_thick_lens() {
    use eca_core::options::LensVertex;
    use eca_core::prescription::PrescriptionSpec;
    use eca_core::spec::{CameraSpec, MainLensSpec};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/lenses/achromat.zmx");
    let lens = eca_io::prescription::load(&path, "lens").unwrap();
    let fo = lens.first_order();
    let mut spec = CameraSpec::table_i_focused();
    let mut m = MainLensSpec::thick(0.0, 0.0, 0.0, 100.0);
    m.prescription = Some(PrescriptionSpec::of(&lens));
    spec.main_lens = Some(m);
    let cam = spec.validate().unwrap();
    let ml = *cam.main_lens().unwrap();
    let f = |e: eca_core::ExtReal| e.finite().unwrap();
    assert_eq!(ml.focal_length, f(fo.efl));
    assert_eq!(
        ml.principal_plane_separation,
        f(fo.principal_plane_separation)
    );
    assert_eq!(ml.position, 100.0 - f(fo.back_principal_plane));
    assert_eq!(ml.exit_pupil_position, Some(100.0 - f(fo.exit_pupil)));
    assert_eq!(ml.diameter, f(fo.exit_pupil_diameter));
    // The thick lens with the same numbers: the same cameras, bit for bit.
    let mut thick = CameraSpec::table_i_focused();
    let mut t = MainLensSpec::thick(
        ml.focal_length,
        ml.diameter,
        ml.principal_plane_separation,
        ml.position,
    );
    t.exit_pupil_position = ml.exit_pupil_position;
    thick.main_lens = Some(t);
    let (a, b) = (
        eca_core::Eca::new(&cam),
        eca_core::Eca::new(&thick.validate().unwrap()),
    );
    assert_eq!(a.len(), b.len());
    for i in 0..a.len() {
        assert_eq!(a.camera(i), b.camera(i), "camera {i}");
    }
    // The first vertex is `length` in front of the last.
    let mut first = spec.clone();
    let fm = first.main_lens.as_mut().unwrap();
    fm.vertex = LensVertex::First;
    fm.position = 100.0 + fo.length;
    let c1 = first.validate().unwrap();
    assert_eq!(
        c1.main_lens().unwrap().position,
        (100.0 + fo.length - fo.length) - f(fo.back_principal_plane)
    );
    // Moving the lens is placing it there: equal to validating at the new
    // position, exit pupil included.
    for v in [60.0, 100.5, 250.0] {
        let moved = cam.with_main_lens_position(v).unwrap();
        let mut s2 = spec.clone();
        s2.main_lens.as_mut().unwrap().position = v;
        assert_eq!(moved, s2.validate().unwrap(), "position {v}");
        let d = moved.main_lens().unwrap();
        assert_eq!(d.exit_pupil_position, Some(v - f(fo.exit_pupil)));
    }
    // Round trip through the description.
    assert_eq!(cam.to_spec().validate().unwrap(), cam);
    assert_eq!(cam.to_spec().main_lens, spec.main_lens);
    // Refusals: thick-lens keys with a prescription, a lens behind the MLA.
    let mut bad = spec.clone();
    bad.main_lens.as_mut().unwrap().focal_length = 80.0;
    let e = bad.validate().unwrap_err().to_string();
    assert!(
        e.contains("main_lens.focal_length") && e.contains("prescription"),
        "{e}"
    );
    let mut bad = spec.clone();
    bad.main_lens.as_mut().unwrap().exit_pupil_position = Some(50.0);
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("main_lens.exit_pupil_position")
    );
    let e = cam.with_main_lens_position(-1.0).unwrap_err().to_string();
    assert!(
        e.contains("main_lens.position") && e.contains("in front of the MLA"),
        "{e}"
    );
}

/// The example camera names its lens file relative to itself; the CLI runs
/// it like any camera, sweeps move the vertex, and file and inline forms
/// agree.
#[test]
fn a_camera_with_a_lens_file_runs_from_the_cli() {
    use crate::cli::{column, fails, ok, parse_csv};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = root.join("assets/cameras/achromat-focused.toml");
    let c = config.to_str().unwrap();
    let cams = parse_csv(&ok(&["cameras", "--config", c]));
    assert_eq!(cams.1.len(), 273);
    let report = ok(&["validate", "--config", c]);
    assert!(
        report.contains("prescription:      3 surfaces, last vertex at z = 100 mm"),
        "{report}"
    );
    let planes = parse_csv(&ok(&["planes", "--config", c]));
    assert!(!column(&planes, "z_mm").is_empty());
    let sweep = parse_csv(&ok(&[
        "sweep",
        "--config",
        c,
        "--vary",
        "main_lens.position=90:110:3",
        "--columns",
        "main_lens.position,camera,center_x_mm",
    ]));
    assert_eq!(sweep.1.len(), 3 * 273);
    // Inline, from the loaded description (what a saved description holds).
    let (d, _) = eca_io::config::load_file(&config).unwrap();
    let eca_io::config::Description::MicroLens(spec) = d else {
        panic!("micro-lens")
    };
    let text = toml::to_string(&spec).unwrap();
    assert!(
        text.contains("[[main_lens.prescription.surface]]"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let inline = dir.path().join("inline.toml");
    std::fs::write(&inline, &text).unwrap();
    assert_eq!(
        ok(&["cameras", "--config", inline.to_str().unwrap()]),
        ok(&["cameras", "--config", c])
    );
    // Errors name the key.
    let broken = dir.path().join("broken.toml");
    std::fs::write(
        &broken,
        std::fs::read_to_string(&config)
            .unwrap()
            .replace("../lenses/achromat.zmx", "missing.zmx"),
    )
    .unwrap();
    fails(
        &["cameras", "--config", broken.to_str().unwrap()],
        2,
        &["main_lens.prescription"],
    );
    let thick = dir.path().join("thick.toml");
    std::fs::write(
        &thick,
        text.replace("[main_lens]\n", "[main_lens]\nfocal_length = 80.0\n"),
    )
    .unwrap();
    fails(
        &["cameras", "--config", thick.to_str().unwrap()],
        2,
        &["main_lens.focal_length", "prescription"],
    );
    let none = dir.path().join("none.toml");
    std::fs::write(&none, "[sensor]\npixel_pitch = 0.01\npixels = 4095\n[mla]\npitch = 0.15\nfocal_length = 0.35\nlenses = 273\nsensor_distance = 0.42\n[main_lens]\nposition = 100.0\ndiameter = 40.0\n").unwrap();
    fails(
        &["cameras", "--config", none.to_str().unwrap()],
        2,
        &["missing parameter `main_lens.focal_length`"],
    );
}

/// A general design's `[[main]]` prescription: the same cameras as the
/// thick optic with its first-order data and the exit pupil as the pupil;
/// `main.0.position` moves the vertex; a file reference works.
#[test]
fn a_design_takes_a_prescription_main_optic() {
    use eca_core::model::{AnyEca, Description, ElementBudget};
    use eca_core::prescription::PrescriptionSpec;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let lens =
        eca_io::prescription::load(&root.join("assets/lenses/achromat.zmx"), "lens").unwrap();
    let fo = lens.first_order();
    let f = |e: eca_core::ExtReal| e.finite().unwrap();
    let (Description::Design(base), _) =
        eca_io::config::load_preset("programmable-aperture").unwrap()
    else {
        panic!("a design")
    };
    let mut real = base.clone();
    real.main[0].focal_length = 0.0;
    real.main[0].principal_plane_separation = 0.0;
    real.main[0].diameter = None;
    real.main[0].position = 5.0;
    real.main[0].prescription = Some(PrescriptionSpec::of(&lens));
    let mut thick = base.clone();
    thick.main[0].focal_length = f(fo.efl);
    thick.main[0].principal_plane_separation = f(fo.principal_plane_separation);
    thick.main[0].position = 5.0 - f(fo.back_principal_plane);
    thick.main[0].diameter = None;
    thick.eca.pupil_position = Some(5.0 - f(fo.exit_pupil));
    thick.eca.pupil_diameter = Some(f(fo.exit_pupil_diameter));
    let build = |d: &eca_core::design::DesignSpec| match Description::Design(d.clone())
        .validate()
        .unwrap()
        .build(ElementBudget::DEFAULT)
        .unwrap()
    {
        AnyEca::Design(e) => e,
        _ => panic!("a design ECA"),
    };
    let (a, b) = (build(&real), build(&thick));
    assert!(!a.cameras().is_empty());
    assert_eq!(a.cameras(), b.cameras());
    let v = real.validate().unwrap();
    assert_eq!(v.pupil().unwrap().z, 5.0 - f(fo.exit_pupil));
    // Refusals and the missing focal length.
    let mut bad = real.clone();
    bad.main[0].focal_length = 50.0;
    let e = bad.validate().unwrap_err().to_string();
    assert!(
        e.contains("main.focal_length") && e.contains("prescription"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let text = toml::to_string(&base).unwrap();
    let file = dir.path().join("design.toml");
    let lens_path = root.join("assets/lenses/achromat.zmx");
    let with_file = text.replacen(
        "focal_length = 50.0",
        &format!("prescription = {:?}", lens_path.to_str().unwrap()),
        1,
    );
    assert_ne!(with_file, text);
    std::fs::write(&file, &with_file).unwrap();
    let (Description::Design(loaded), _) = eca_io::config::load_file(&file).unwrap() else {
        panic!("a design")
    };
    assert_eq!(
        loaded.main[0].prescription,
        Some(PrescriptionSpec::of(&lens))
    );
    std::fs::write(&file, text.replacen("focal_length = 50.0\n", "", 1)).unwrap();
    let e = eca_io::config::load_file(&file).unwrap_err().to_string();
    assert!(e.contains("missing parameter `main.0.focal_length`"), "{e}");
}

/// Real rays against the first-order cameras (docs/validity.md): the axial
/// camera's rays stay symmetric; mirror cameras mirror; and as the cameras'
/// ray fans shrink (pixels and lenses scaled down together, so the rays
/// meet the main lens nearer its axis) the real centre converges to the
/// first-order one quadratically, as the third-order (spherical)
/// aberration does: halving the fan divides the deviation by about 4.
#[test]
fn real_rays_converge_to_the_first_order_cameras() {
    use eca_core::prescription::PrescriptionSpec;
    use eca_core::spec::{CameraSpec, MainLensSpec};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let lens =
        eca_io::prescription::load(&root.join("assets/lenses/achromat.zmx"), "lens").unwrap();
    let at = |scale: f64| {
        let mut spec = CameraSpec::table_i_focused();
        spec.sensor.pixel_pitch = 0.01 * scale;
        spec.mla.pitch = 0.15 * scale;
        let mut m = MainLensSpec::thick(0.0, 0.0, 0.0, 100.0);
        m.prescription = Some(PrescriptionSpec::of(&lens));
        spec.main_lens = Some(m);
        eca_core::Eca::new(&spec.validate().unwrap())
    };
    let mut last: Option<f64> = None;
    for scale in [0.2, 0.1, 0.05, 0.025] {
        let eca = at(scale);
        let v = eca_core::validity::camera(&eca, 136, 201).unwrap();
        assert_eq!(
            v.traced, 201,
            "scale {scale}: nothing vignetted near the axis"
        );
        assert_eq!(v.real_view_direction, Some(0.0));
        let d = v.centre_deviation.unwrap();
        if let Some(prev) = last {
            let ratio = prev / d;
            assert!(
                (3.5..4.5).contains(&ratio),
                "scale {scale}: deviation {d}, ratio {ratio}"
            );
        }
        last = Some(d);
        // Mirror cameras mirror.
        let (a, b) = (
            eca_core::validity::camera(&eca, 10, 51).unwrap(),
            eca_core::validity::camera(&eca, 262, 51).unwrap(),
        );
        let (ra, rb) = (a.real_centre.unwrap(), b.real_centre.unwrap());
        assert!(
            (ra.x / ra.w + rb.x / rb.w).abs() < 1e-9 && (ra.z / ra.w - rb.z / rb.w).abs() < 1e-9
        );
    }
    assert!(last.unwrap() < 0.05, "{last:?}");
    // The full-size camera: the main lens vignettes the outer rays.
    let eca = at(1.0);
    let v = eca_core::validity::camera(&eca, 136, 101).unwrap();
    assert!(v.traced < v.rays && v.traced > 10);
}

/// `eca validity` end to end: one row per camera, no NaN, refusals.
#[test]
fn validity_from_the_cli() {
    use crate::cli::{column, fails, ok, parse_csv};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = root.join("assets/cameras/achromat-focused.toml");
    let out = ok(&[
        "validity",
        "--config",
        config.to_str().unwrap(),
        "--rays",
        "21",
    ]);
    assert!(!out.to_lowercase().contains("nan"));
    let t = parse_csv(&out);
    assert_eq!(t.1.len(), 273);
    assert!(column(&t, "rays").iter().all(|r| *r == "21"));
    fails(
        &["validity", "--preset", "bishop-focused"],
        2,
        &["needs a real main lens"],
    );
    fails(
        &["validity", "--preset", "raytrix-multifocus"],
        2,
        &["section model"],
    );
    fails(
        &[
            "validity",
            "--config",
            config.to_str().unwrap(),
            "--rays",
            "1",
        ],
        2,
        &["--rays", "2 to 100000"],
    );
}

/// The presets with published lenses carry, inline, exactly the surfaces of
/// their lens files in `assets/lenses/` (the files keep the sources' Abbe
/// numbers; the presets cannot name a file), and their lenses have the
/// first-order data the files' headers quote.
#[test]
fn presets_with_published_lenses_match_their_lens_files() {
    use eca_core::model::Description;
    use eca_core::prescription::PrescriptionSpec;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/lenses");
    // (preset, lens file, efl, bfd, f-number) as the headers quote them.
    let cases = [
        (
            "double-gauss-focused",
            "double-gauss-50mm.toml",
            50.36,
            36.11,
            2.03,
        ),
        (
            "double-gauss-lytro",
            "double-gauss-50mm.toml",
            50.36,
            36.11,
            2.03,
        ),
        ("tessar-focused", "tessar-100mm.toml", 99.25, 90.71, 5.5),
    ];
    for (preset, file, efl, bfd, n) in cases {
        let lens = eca_io::prescription::load(&root.join(file), "lens").unwrap();
        let (Description::MicroLens(spec), _) = eca_io::config::load_preset(preset).unwrap() else {
            panic!("{preset}: a micro-lens camera")
        };
        let main = spec.main_lens.as_ref().unwrap();
        assert_eq!(
            main.prescription.as_ref(),
            Some(&PrescriptionSpec::of(&lens)),
            "{preset}: the surfaces of {file}"
        );
        let fo = lens.first_order();
        let near = |x: eca_core::ExtReal, want: f64| (x.finite().unwrap() - want).abs() < 0.005;
        assert!(near(fo.efl, efl), "{file}: efl {:?}", fo.efl);
        assert!(near(fo.bfd, bfd), "{file}: bfd {:?}", fo.bfd);
        assert!(near(fo.f_number, n), "{file}: f-number {:?}", fo.f_number);
    }
}
