//! `accuracy-report`: run time against error for every method of the
//! project, on a fixed stress set, against the exact-rational reference.
//!
//! ```sh
//! cargo run --release -p eca-tests --bin accuracy-report -- --out target/accuracy
//! ```
//!
//! Methods: the exact reference itself (BigRational), the compensated
//! closed form in `f64` (the default path, `Eca::camera`), the general
//! matrix path in `f64` (`Method::Matrix`), the plain closed forms in `f64`
//! (the bare scalar loop) and in `f32` (`eca_core::plain`), and ray-traced
//! estimates (`raytrace`) with 16, 256 and 4096 rays.
//!
//! The stress set: the Table I cameras (focused, afocal Q_W and P_W,
//! Galilean) at several main-lens positions; 40 random valid configurations
//! drawn deterministically from the proptest strategy of the stress tests
//! (`eca_tests::stress_set`); and each singularity approached as
//! `x (1 ± ε)`, `ε = 1e-3, 1e-6, 1e-9, 1e-12, 1e-15`. Five cameras per
//! configuration (first, second, middle, second last, last).
//!
//! For each method and property it reports the time per camera and the
//! median and maximum error against the exact value (relative, with the
//! natural scale of the quantity as a floor, and in `f64` ulps), and how
//! often the method disagreed with the exact classification (a plane at
//! infinity, or a finite value where the exact one is infinite). Output:
//! a Markdown table on stdout and, in `--out`, `accuracy.md`,
//! `accuracy.csv` and `accuracy.png` (time per camera against error).

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use eca_core::plain::{PlainCamera, PlainTerms};
use eca_core::raytrace::{self, RayTracedCamera};
use eca_core::spec::AfocalCentre;
use eca_core::{CameraSpec, Eca, ExtReal, Method, PlaneZ, Position, VirtualCamera};
use eca_tests::exact::rational::{Q, q, to_f64, ulps};
use eca_tests::exact::reference::{self as exact, Ext};
use eca_tests::stress_set::{
    Kind, afocal_hyperfocal_positions, at_h, focused_hyperfocal_positions, q_infinity_position,
    random_spec,
};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

#[derive(Parser)]
#[command(about = "Run time against error of every ECA method, against the exact reference")]
struct Args {
    /// Directory for accuracy.md, accuracy.csv and accuracy.png (created).
    #[arg(long, default_value = "target/accuracy")]
    out: PathBuf,
    /// Number of random configurations in the stress set.
    #[arg(long, default_value_t = 40)]
    random: usize,
    /// Minimum wall time spent timing each method (ms).
    #[arg(long, default_value_t = 200)]
    min_time_ms: u64,
}

/// The properties compared.
const PROPS: [&str; 8] = [
    "centre_x",
    "centre_z",
    "sensor_z",
    "sensor_centre",
    "view_direction",
    "angle_of_view",
    "dof_near",
    "dof_far",
];

/// One value of a camera: finite, infinite/at infinity, or not computed.
#[derive(Clone, Copy, Debug, PartialEq)]
enum V {
    Fin(f64),
    Inf,
    Absent,
}

fn ext(e: ExtReal) -> V {
    match e {
        ExtReal::Finite(x) => V::Fin(x),
        _ => V::Inf,
    }
}

fn plane(z: PlaneZ) -> V {
    match z {
        PlaneZ::Finite(x) => V::Fin(x),
        PlaneZ::Infinity => V::Inf,
    }
}

/// The eight properties of a core camera.
fn of_core(c: &VirtualCamera) -> [V; 8] {
    let (cx, cz) = match c.centre {
        Position::Finite { x, z } => (V::Fin(x), V::Fin(z)),
        Position::AtInfinity { .. } => (V::Inf, V::Inf),
    };
    [
        cx,
        cz,
        plane(c.sensor.plane),
        V::Fin(c.sensor.centre),
        V::Fin(c.view_direction),
        V::Fin(c.angle_of_view),
        ext(c.depth_of_field.near),
        ext(c.depth_of_field.far),
    ]
}

fn of_plain<F: Into<f64> + Copy>(c: &PlainCamera<F>) -> [V; 8] {
    let o = |x: Option<F>| x.map_or(V::Inf, |v| V::Fin(v.into()));
    let (cx, cz) = match c.centre_z {
        Some(z) => (V::Fin(c.centre_x.into()), V::Fin(z.into())),
        None => (V::Inf, V::Inf),
    };
    [
        cx,
        cz,
        o(c.sensor_z),
        V::Fin(c.sensor_centre.into()),
        V::Fin(c.view_direction.into()),
        V::Fin(c.angle_of_view.into()),
        o(c.dof.0),
        o(c.dof.1),
    ]
}

fn of_traced(c: &RayTracedCamera) -> [V; 8] {
    let (cx, cz) = match c.centre.to_cartesian() {
        Some((x, z)) => (V::Fin(x), V::Fin(z)),
        None => (V::Inf, V::Inf),
    };
    let (sz, sx) = match c.sensor.to_cartesian() {
        Some((x, z)) => (V::Fin(z), V::Fin(x)),
        None => (V::Inf, c.sensor.slope().map_or(V::Inf, V::Fin)),
    };
    [
        cx,
        cz,
        sz,
        sx,
        V::Fin(c.view_direction),
        V::Fin(c.angle_of_view),
        V::Absent,
        V::Absent,
    ]
}

/// The exact properties (rounded once) and their error floors.
fn of_exact(e: &exact::Camera) -> ([V; 8], [f64; 8]) {
    let d = exact::depth_of_field(e);
    let ex = |x: &Ext| match x {
        Ext::Fin(v) => V::Fin(to_f64(v)),
        _ => V::Inf,
    };
    let fin = |x: &Q| V::Fin(to_f64(x));
    let (cx, cz) = match e.centre.plane_z() {
        Some(z) => (fin(&e.centre.on_plane()), fin(&z)),
        None => (V::Inf, V::Inf),
    };
    let (n, dd) = e.aov_args();
    let aov = to_f64(&n).atan2(to_f64(&dd));
    let vd = e
        .view_slope
        .as_ref()
        .map_or(std::f64::consts::FRAC_PI_2, |s| to_f64(s).atan());
    let ap = to_f64(&e.aperture_pitch).abs();
    let width = to_f64(&(&e.sensor_hi - &e.sensor_lo)).abs();
    let total = match &d.total {
        Ext::Fin(t) => to_f64(t).abs(),
        _ => 0.0,
    };
    (
        [
            cx,
            cz,
            e.sensor_z.as_ref().map_or(V::Inf, fin),
            fin(&e.sensor_centre),
            V::Fin(vd),
            V::Fin(aov),
            ex(&d.near),
            ex(&d.far),
        ],
        [ap, 0.0, 0.0, width, aov, 0.0, total, total],
    )
}

/// A configuration of the stress set.
struct Conf {
    name: String,
    spec: CameraSpec,
}

fn stress_set(random: usize) -> Vec<Conf> {
    let mut out = Vec::new();
    let mut push = |name: String, spec: CameraSpec| {
        if spec.validate().is_ok() {
            out.push(Conf { name, spec });
        }
    };
    let focused = CameraSpec::table_i_focused();
    let afocal = CameraSpec::table_i_afocal();
    let mut pw = afocal.clone();
    pw.eca.afocal_centre = AfocalCentre::Pw;
    let mut galilean = focused.clone();
    galilean.mla.sensor_distance = 0.28;
    for h in [81.0, 100.0, 160.0, 200.0] {
        push(format!("focused H_z={h}"), at_h(&focused, h));
        push(format!("afocal H_z={h}"), at_h(&afocal, h));
        push(format!("afocal-pw H_z={h}"), at_h(&pw, h));
        push(format!("galilean H_z={h}"), at_h(&galilean, h));
    }
    // Random configurations, deterministic.
    let strategy = (
        proptest::prop_oneof![
            proptest::strategy::Just(Kind::Keplerian),
            proptest::strategy::Just(Kind::Galilean),
            proptest::strategy::Just(Kind::AfocalQw),
            proptest::strategy::Just(Kind::AfocalPw)
        ],
        -2.0f64..2.0,
        0.3f64..3.0,
        1.0f64..40.0,
        2i64..30,
        3i64..60,
        0.3f64..3.0,
        1.01f64..3.0,
        0.3f64..3.0,
        proptest::prop_oneof![0.2f64..0.99, 1.01f64..5.0],
        -0.5f64..0.5,
        -0.5f64..0.5,
    );
    let mut runner = TestRunner::deterministic();
    let mut made = 0;
    let mut tries = 0;
    while made < random && tries < 20 * random {
        tries += 1;
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let (kind, scale, pixel, ratio, m, lenses, fp, bf, fm, gamma, lh, shift) = tree.current();
        let spec = random_spec(
            kind, scale, pixel, ratio, m, lenses, fp, bf, fm, gamma, lh, shift,
        );
        if spec.validate().is_ok() {
            push(format!("random {made} {kind:?}"), spec);
            made += 1;
        }
    }
    // Singularities approached as x (1 ± ε).
    let eps = [1e-3, 1e-6, 1e-9, 1e-12, 1e-15];
    let mut approach =
        |label: &str, base: &CameraSpec, x: &Q, set: &dyn Fn(&CameraSpec, f64) -> CameraSpec| {
            let n = to_f64(x);
            for e in eps {
                for s in [-1.0, 1.0] {
                    push(
                        format!("{label} (1{:+e})", s * e),
                        set(base, n * (1.0 + s * e)),
                    );
                }
            }
        };
    let set_h = |s: &CameraSpec, h: f64| at_h(s, h);
    let set_b = |s: &CameraSpec, b: f64| {
        let mut s = s.clone();
        s.mla.sensor_distance = b;
        s
    };
    approach("P_W at infinity, focused", &focused, &q(80.0), &set_h);
    approach("P_W at infinity, afocal", &afocal, &q(80.0), &set_h);
    approach(
        "Q_W at infinity, focused",
        &focused,
        &q_infinity_position(&focused),
        &set_h,
    );
    approach(
        "Q_W at infinity, Galilean γ<1",
        &galilean,
        &q_infinity_position(&galilean),
        &set_h,
    );
    approach("b = f_p", &focused, &q(0.35), &set_b);
    for h in focused_hyperfocal_positions(&focused) {
        approach(
            &format!("hyperfocal {:.3}, focused", to_f64(&h)),
            &focused,
            &h,
            &set_h,
        );
    }
    for h in afocal_hyperfocal_positions(&afocal) {
        approach(
            &format!("hyperfocal {:.3}, afocal", to_f64(&h)),
            &afocal,
            &h,
            &set_h,
        );
    }
    out
}

/// The cameras checked in an ECA of `n` cameras.
fn spread(n: usize) -> Vec<usize> {
    let mut v = vec![0, 1, n / 2, n.saturating_sub(2), n.saturating_sub(1)];
    v.retain(|&i| i < n);
    v.sort_unstable();
    v.dedup();
    v
}

/// Errors of one method on one property.
#[derive(Default)]
struct Errs {
    rel: Vec<f64>,
    ulp: Vec<f64>,
    class_mismatch: usize,
    compared: usize,
    /// The largest relative error and where it occurred.
    worst: Option<(f64, String)>,
}

type Eval = Box<dyn Fn(&Eca, &Option<PlainTerms<f64>>, &Option<PlainTerms<f32>>, usize) -> [V; 8]>;

struct MethodDef {
    name: &'static str,
    eval: Eval,
}

fn methods() -> Vec<MethodDef> {
    let mut m: Vec<MethodDef> = vec![
        MethodDef {
            name: "closed form f64 (default)",
            eval: Box::new(|e, _, _, i| e.camera(i).map_or([V::Absent; 8], |c| of_core(&c))),
        },
        MethodDef {
            name: "compensated closed form f64 (the fallback)",
            eval: Box::new(|e, _, _, i| {
                e.camera_with(i, Method::Compensated)
                    .map_or([V::Absent; 8], |c| of_core(&c))
            }),
        },
        MethodDef {
            name: "matrix path f64",
            eval: Box::new(|e, _, _, i| {
                e.camera_with(i, Method::Matrix)
                    .map_or([V::Absent; 8], |c| of_core(&c))
            }),
        },
        MethodDef {
            name: "plain closed form f64 (bare loop)",
            eval: Box::new(|e, p, _, i| {
                p.as_ref()
                    .and_then(|t| t.camera(e, i))
                    .map_or([V::Absent; 8], |c| of_plain(&c))
            }),
        },
        MethodDef {
            name: "plain closed form f32",
            eval: Box::new(|e, _, p, i| {
                p.as_ref()
                    .and_then(|t| t.camera(e, i))
                    .map_or([V::Absent; 8], |c| of_plain(&c))
            }),
        },
    ];
    for n in [16u32, 256, 4096] {
        m.push(MethodDef {
            name: match n {
                16 => "ray-traced, 16 rays",
                256 => "ray-traced, 256 rays",
                _ => "ray-traced, 4096 rays",
            },
            eval: Box::new(move |e, _, _, i| {
                raytrace::camera(e, i, n).map_or([V::Absent; 8], |c| of_traced(&c))
            }),
        });
    }
    m
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NAN, f64::max)
}

fn fmt_e(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else if x == 0.0 {
        "0".into()
    } else {
        format!("{x:.1e}")
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let set = stress_set(args.random);
    let methods = methods();
    eprintln!("stress set: {} configurations", set.len());

    // Build each configuration once; the exact reference per camera.
    struct Built {
        eca: Eca,
        p64: Option<PlainTerms<f64>>,
        p32: Option<PlainTerms<f32>>,
        name: String,
        cams: Vec<usize>,
        exact: Vec<([V; 8], [f64; 8])>,
    }
    let t0 = Instant::now();
    let mut built = Vec::new();
    let mut exact_cameras = 0usize;
    for c in &set {
        let camera = c.spec.validate()?;
        let eca = Eca::new(&camera);
        let r = exact::Eca::new(&c.spec);
        let cams = spread(eca.len().min(r.len()));
        let ex: Vec<_> = cams.iter().map(|&i| of_exact(&r.camera(i))).collect();
        exact_cameras += cams.len();
        built.push(Built {
            p64: PlainTerms::new(&eca),
            p32: PlainTerms::new(&eca),
            eca,
            name: c.name.clone(),
            cams,
            exact: ex,
        });
    }
    let exact_time = t0.elapsed().as_secs_f64() / exact_cameras as f64;
    let cameras: usize = built.iter().map(|b| b.cams.len()).sum();
    eprintln!(
        "{cameras} cameras; exact reference {:.1} µs per camera",
        exact_time * 1e6
    );

    let mut rows = Vec::new();
    for m in &methods {
        // Errors.
        let mut errs: Vec<Errs> = (0..8).map(|_| Errs::default()).collect();
        for b in &built {
            for (k, &i) in b.cams.iter().enumerate() {
                let got = (m.eval)(&b.eca, &b.p64, &b.p32, i);
                let (want, floor) = &b.exact[k];
                for p in 0..8 {
                    let e = &mut errs[p];
                    match (got[p], want[p]) {
                        (V::Absent, _) | (_, V::Absent) => {}
                        (V::Fin(g), V::Fin(w)) => {
                            e.compared += 1;
                            if g.is_nan() {
                                e.class_mismatch += 1;
                                continue;
                            }
                            let r = if g == w {
                                0.0
                            } else {
                                (g - w).abs() / w.abs().max(floor[p])
                            };
                            e.rel.push(r);
                            e.ulp.push(ulps(g, w) as f64);
                            if r > 0.0 && e.worst.as_ref().is_none_or(|(x, _)| r > *x) {
                                e.worst = Some((r, format!("{}, camera {i}", b.name)));
                            }
                        }
                        (V::Inf, V::Inf) => e.compared += 1,
                        _ => {
                            e.compared += 1;
                            e.class_mismatch += 1;
                        }
                    }
                }
            }
        }
        // Time per camera: repeat the whole set until min_time has passed.
        let start = Instant::now();
        let mut n = 0usize;
        while start.elapsed().as_millis() < u128::from(args.min_time_ms) {
            for b in &built {
                for &i in &b.cams {
                    black_box((m.eval)(black_box(&b.eca), &b.p64, &b.p32, i));
                    n += 1;
                }
            }
        }
        let per_camera = start.elapsed().as_secs_f64() / n as f64;
        rows.push((m.name, per_camera, errs));
    }

    // Tables.
    let mut md = String::new();
    writeln!(
        md,
        "Stress set: {} configurations, {} cameras. Exact reference (BigRational): {:.1} µs per camera.\n",
        set.len(),
        cameras,
        exact_time * 1e6
    )?;
    writeln!(md, "### Summary: time per camera and the worst property\n")?;
    writeln!(
        md,
        "| method | time per camera | median rel. error (worst property) | max rel. error (worst property) | max ulps (worst property) | classification mismatches |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record([
        "method",
        "property",
        "time_per_camera_s",
        "compared",
        "class_mismatches",
        "median_rel",
        "max_rel",
        "median_ulps",
        "max_ulps",
        "worst_case",
    ])?;
    let mut points = Vec::new();
    for (name, t, errs) in &mut rows {
        let mut worst_med: f64 = 0.0;
        let mut worst_max: f64 = 0.0;
        let mut worst_ulp: f64 = 0.0;
        let mut mism = 0;
        for (p, e) in errs.iter_mut().enumerate() {
            let med = median(&mut e.rel);
            let mx = max(&e.rel);
            let medu = median(&mut e.ulp);
            let mxu = max(&e.ulp);
            if !med.is_nan() {
                worst_med = worst_med.max(med);
                worst_max = worst_max.max(mx);
                worst_ulp = worst_ulp.max(mxu);
            }
            mism += e.class_mismatch;
            let cell = |x: f64| {
                if x.is_nan() {
                    String::new()
                } else {
                    format!("{x:e}")
                }
            };
            csv.write_record([
                name.to_string(),
                PROPS[p].to_string(),
                format!("{t:e}"),
                e.compared.to_string(),
                e.class_mismatch.to_string(),
                cell(med),
                cell(mx),
                cell(medu),
                cell(mxu),
                e.worst
                    .as_ref()
                    .map_or_else(String::new, |(_, w)| w.clone()),
            ])?;
        }
        points.push((*name, *t, worst_med, worst_max));
        writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {mism} |",
            fmt_time(*t),
            fmt_e(worst_med),
            fmt_e(worst_max),
            fmt_e(worst_ulp)
        )?;
    }
    writeln!(
        md,
        "| exact (BigRational) | {} | 0 | 0 | 0 | 0 |",
        fmt_time(exact_time)
    )?;
    writeln!(
        md,
        "\n### Per property: median / max relative error, max ulps\n"
    )?;
    write!(md, "| method |")?;
    for p in PROPS {
        write!(md, " {p} |")?;
    }
    writeln!(md)?;
    writeln!(md, "|---|{}", "---|".repeat(PROPS.len()))?;
    for (name, _, errs) in &mut rows {
        write!(md, "| {name} |")?;
        for e in errs.iter_mut() {
            if e.rel.is_empty() {
                write!(md, " — |")?;
            } else {
                let med = median(&mut e.rel);
                write!(
                    md,
                    " {} / {} / {} |",
                    fmt_e(med),
                    fmt_e(max(&e.rel)),
                    fmt_e(max(&e.ulp))
                )?;
            }
        }
        writeln!(md)?;
    }
    // How often the default path's filter falls back, over every camera of
    // each configuration, by kind of configuration.
    writeln!(
        md,
        "\n### Filtered default path: cameras computed by the compensated fallback\n"
    )?;
    writeln!(
        md,
        "| kind of configuration | configurations | cameras | fell back | rate |\n|---|---|---|---|---|"
    )?;
    let mut kinds: Vec<(String, usize, usize, usize)> = Vec::new();
    for b in &built {
        let kind = config_kind(&b.name);
        let n = b.eca.len();
        let back = (0..n)
            .filter(|&i| b.eca.is_filtered(i) == Some(false))
            .count();
        match kinds.iter_mut().find(|k| k.0 == kind) {
            Some(k) => {
                k.1 += 1;
                k.2 += n;
                k.3 += back;
            }
            None => kinds.push((kind, 1, n, back)),
        }
    }
    for (kind, confs, n, back) in &kinds {
        writeln!(
            md,
            "| {kind} | {confs} | {n} | {back} | {:.1} % |",
            100.0 * *back as f64 / (*n).max(1) as f64
        )?;
    }
    print!("{md}");
    std::fs::create_dir_all(&args.out)?;
    std::fs::write(args.out.join("accuracy.md"), &md)?;
    std::fs::write(args.out.join("accuracy.csv"), csv.into_inner()?)?;
    plot(&points, exact_time, &args.out.join("accuracy.png"))?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}

/// The kind of a stress-set configuration, from its name: the name without
/// its position (`H_z=…`), its `(1±ε)` and a random configuration's number.
fn config_kind(name: &str) -> String {
    let name = name.split(" (1").next().unwrap_or(name);
    let name = name.split(" H_z=").next().unwrap_or(name);
    match name.strip_prefix("random ") {
        Some(rest) => format!(
            "random {}",
            rest.split_once(' ').map_or(rest, |(_, kind)| kind)
        ),
        None => name.to_string(),
    }
}

fn fmt_time(t: f64) -> String {
    if t >= 1e-3 {
        format!("{:.2} ms", t * 1e3)
    } else if t >= 1e-6 {
        format!("{:.2} µs", t * 1e6)
    } else {
        format!("{:.0} ns", t * 1e9)
    }
}

/// Colours of the methods in the plot, in `methods()` order.
const COLOURS: [(u8, u8, u8); 7] = [
    (220, 30, 30),  // closed form f64: red
    (30, 90, 220),  // matrix: blue
    (30, 160, 60),  // plain f64: green
    (230, 140, 0),  // plain f32: orange
    (190, 90, 230), // ray-traced 16
    (130, 50, 180), // ray-traced 256
    (70, 20, 120),  // ray-traced 4096
];

/// Log-log plot of time per camera against error: per method a filled
/// circle at the median and a ring at the maximum relative error (over the
/// stress set, worst property), joined; errors of exactly 0 sit on the
/// bottom edge (1e-18). The exact reference is the black square.
fn plot(
    points: &[(&str, f64, f64, f64)],
    exact_time: f64,
    path: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| e.to_string();
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::HACK_REGULAR,
    )
    .map_err(|_| "cannot load the plot font")?;
    let root = BitMapBackend::new(path, (960, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let floor = 1e-18;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "ECA methods: time per camera against error (stress set, worst property)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d((1e-8f64..1e-1f64).log_scale(), (floor..10f64).log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("time per camera (s)")
        .y_desc("relative error against exact")
        .x_label_formatter(&|x| format!("{x:.0e}"))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    for (k, (name, t, med, mx)) in points.iter().enumerate() {
        let (r, g, b) = COLOURS[k.min(COLOURS.len() - 1)];
        let c = RGBColor(r, g, b);
        let (med, mx) = (med.max(floor), mx.max(floor));
        chart
            .draw_series(LineSeries::new([(*t, med), (*t, mx)], c.stroke_width(2)))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(Circle::new((*t, mx), 7, c.stroke_width(2))))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(Circle::new((*t, med), 7, c.filled())))
            .map_err(|e| err(&e))?
            .label(*name)
            .legend(move |(x, y)| Circle::new((x, y), 6, c.filled()));
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(exact_time / 1.3, floor), (exact_time * 1.3, floor * 3.0)],
            BLACK.filled(),
        )))
        .map_err(|e| err(&e))?
        .label("exact (BigRational)")
        .legend(|(x, y)| Rectangle::new([(x - 5, y - 5), (x + 5, y + 5)], BLACK.filled()));
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
