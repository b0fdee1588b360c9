//! The validation pipeline (paper Sec. VI): simulated rays → extracted
//! properties → the global fit of the main lens, through the library and
//! through the `eca simulate-rays` / `eca fit` commands.

use std::path::Path;

use eca_core::CameraSpec;
use eca_fit::extract::{ExtractOptions, extract};
use eca_fit::fit::{FitReport, PARAMETERS, fit};
use eca_fit::rays::{SimulateOptions, linspace, simulate};

use crate::cli::{eca, fails, ok};

fn lytro() -> CameraSpec {
    eca_io::config::load(Some("lytro-f01"), None, &[])
        .unwrap()
        .camera_spec()
        .unwrap()
        .clone()
}

/// The paper's fitted values (Sec. VI), the truth of the simulations:
/// f_H, L_H, H_z at ΔZ = 0, t_p.
const TRUTH: [f64; 4] = [25.21, -58.3, 26.4, 0.0];

fn run(opts: &SimulateOptions, start: &CameraSpec, exclude: u32) -> FitReport {
    let rays = simulate(&lytro().validate().unwrap(), opts).unwrap();
    let props = extract(
        &rays,
        ExtractOptions {
            exclude,
            axis: None,
        },
    )
    .unwrap();
    fit(start, &props).unwrap()
}

/// A start far from the truth.
fn perturbed() -> CameraSpec {
    let mut s = lytro();
    s.set("main_lens.focal_length", 22.0).unwrap();
    s.set("main_lens.principal_plane_separation", -50.0)
        .unwrap();
    s.set("main_lens.position", 30.0).unwrap();
    s.set("mla.shift", 0.001).unwrap();
    s
}

fn assert_recovers(r: &FitReport, rel: f64) {
    for (k, e) in r.estimates.iter().enumerate() {
        assert_eq!(e.key, PARAMETERS[k]);
        let err = (e.value - TRUTH[k]).abs();
        let tol = if TRUTH[k] == 0.0 {
            1e-12
        } else {
            rel * TRUTH[k].abs()
        };
        assert!(err <= tol, "{} = {} (error {err:e})", e.key, e.value);
    }
}

#[test]
fn noise_free_rays_recover_the_papers_main_lens() {
    let opts = SimulateOptions {
        displacements: linspace(0.0, 10.0, 11),
        ..Default::default()
    };
    assert_recovers(&run(&opts, &perturbed(), 0), 1e-6);
    // Excluding the outer sub-views changes nothing on exact data.
    assert_recovers(&run(&opts, &lytro(), 2), 1e-6);
}

#[test]
fn a_turned_camera_is_fitted_exactly() {
    // All rays turned by 0.1 mrad about the origin (the MLA centre): the
    // extracted axis follows and the parameters stay exact.
    let opts = SimulateOptions {
        displacements: linspace(0.0, 10.0, 6),
        ..Default::default()
    };
    let (sn, cs) = 1e-4f64.sin_cos();
    let turn = |p: [f64; 2]| [p[0] * cs + p[1] * sn, -p[0] * sn + p[1] * cs];
    let rays: Vec<_> = simulate(&lytro().validate().unwrap(), &opts)
        .unwrap()
        .into_iter()
        .map(|mut r| {
            r.point = turn(r.point);
            r.dir = turn(r.dir);
            r
        })
        .collect();
    let props = extract(
        &rays,
        ExtractOptions {
            exclude: 1,
            axis: None,
        },
    )
    .unwrap();
    assert!(
        (props.axis_angle - 1e-4).abs() < 1e-12,
        "{}",
        props.axis_angle
    );
    let r = fit(&perturbed(), &props).unwrap();
    assert_recovers(&r, 1e-9);
    assert!((r.axis.value - 1e-4).abs() < 1e-12, "axis {}", r.axis.value);
}

/// Over many seeds, the truth lies within the reported standard uncertainty
/// about 68 % of the time and within three nearly always.
#[test]
fn uncertainties_cover_the_truth_at_the_expected_rate() {
    let seeds = 100u64;
    let mut within1 = [0u32; 4];
    let mut within3 = [0u32; 4];
    for seed in 0..seeds {
        let opts = SimulateOptions {
            displacements: linspace(0.0, 10.0, 6),
            position_noise: 1e-5,
            direction_noise: 1e-5,
            seed,
            tilt: 0.0,
        };
        let r = run(&opts, &lytro(), 1);
        for (k, e) in r.estimates.iter().enumerate() {
            let pull = ((e.value - TRUTH[k]) / e.uncertainty).abs();
            within1[k] += u32::from(pull <= 1.0);
            within3[k] += u32::from(pull <= 3.0);
        }
    }
    eprintln!("{seeds} seeds: within 1σ {within1:?}, within 3σ {within3:?}");
    // Binomial: 68.3 ± 4.7 of 100; allow 3.5 standard deviations.
    for k in 0..4 {
        assert!(
            (52..=85).contains(&within1[k]),
            "{}: {} of {seeds} within 1σ",
            PARAMETERS[k],
            within1[k]
        );
        assert!(
            within3[k] >= 95,
            "{}: {} within 3σ",
            PARAMETERS[k],
            within3[k]
        );
    }
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn path(dir: &Path, name: &str) -> String {
    dir.join(name).to_str().unwrap().to_owned()
}

/// The value of `key = value # …` in the fit's output.
fn fitted(out: &str, key: &str) -> (f64, f64) {
    let line = out
        .lines()
        .find(|l| l.starts_with(&format!("{key} = ")))
        .unwrap_or_else(|| panic!("no {key} in {out}"));
    let (v, rest) = line[key.len() + 3..].split_once(" # ± ").unwrap();
    let u = rest.split_whitespace().next().unwrap();
    (v.trim().parse().unwrap(), u.parse().unwrap())
}

#[test]
fn cli_simulates_and_fits() {
    let dir = tmp();
    let rays = path(dir.path(), "rays.csv");
    let png = path(dir.path(), "fit.png");
    ok(&[
        "simulate-rays",
        "--preset",
        "lytro-f01",
        "--displacements",
        "0:10:6",
        "-o",
        &rays,
    ]);
    let text = std::fs::read_to_string(&rays).unwrap();
    assert!(text.starts_with("dz_mm,subview,pixel,sensor_pixel,x_mm,z_mm,dir_x,dir_z\n"));
    assert_eq!(text.lines().count(), 1 + 6 * 3280);
    let out = ok(&[
        "fit",
        "--preset",
        "lytro-f01",
        "--set",
        "main_lens.focal_length=20",
        "--rays",
        &rays,
        "--exclude",
        "1",
        "--plot",
        &png,
    ]);
    for (k, key) in PARAMETERS.iter().enumerate() {
        let (v, u) = fitted(&out, key);
        let tol = if TRUTH[k] == 0.0 {
            1e-12
        } else {
            1e-6 * TRUTH[k].abs()
        };
        assert!((v - TRUTH[k]).abs() <= tol, "{key} = {v}");
        assert!(u >= 0.0);
    }
    for p in [
        "centre_x_mm",
        "centre_z_mm",
        "view_direction_deg",
        "best_focus_z_mm",
    ] {
        assert!(out.contains(&format!("# residual {p}: count = ")), "{out}");
    }
    let png = std::fs::read(&png).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn cli_noise_is_seeded() {
    let args = |seed: &'static str| {
        vec![
            "simulate-rays",
            "--preset",
            "lytro-f01",
            "--displacements",
            "0:1:2",
            "--noise",
            "1e-4",
            "--seed",
            seed,
        ]
    };
    let a = ok(&args("3"));
    assert_eq!(a, ok(&args("3")));
    assert_ne!(a, ok(&args("4")));
    let tilted = ok(&[
        "simulate-rays",
        "--preset",
        "lytro-f01",
        "--displacements",
        "0:0:1",
        "--tilt",
        "1",
    ]);
    let level = ok(&[
        "simulate-rays",
        "--preset",
        "lytro-f01",
        "--displacements",
        "0:0:1",
    ]);
    assert_ne!(tilted, level);
}

#[test]
fn cli_fit_finds_a_tilt_in_the_centres_plane() {
    let dir = tmp();
    let rays = path(dir.path(), "rays.csv");
    ok(&[
        "simulate-rays",
        "--preset",
        "lytro-f01",
        "--displacements",
        "0:10:6",
        "--tilt",
        "0.5",
        "--noise",
        "1e-5",
        "-o",
        &rays,
    ]);
    let out = ok(&[
        "fit",
        "--preset",
        "lytro-f01",
        "--rays",
        &rays,
        "--exclude",
        "1",
    ]);
    let line = out
        .lines()
        .find(|l| l.starts_with("# optical axis"))
        .unwrap();
    // "... the centres' least-squares plane gives X deg)": the paper's axis
    // is the tilted lens' axis (Q_W is its front focal plane).
    let plane: f64 = line
        .rsplit("gives ")
        .next()
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((plane - 0.5).abs() < 0.02, "{line}");
    // The model has no tilt: the fitted axis moves off the plane's by many
    // uncertainties, which flags the misalignment.
    let fitted: f64 = line.split_whitespace().nth(3).unwrap().parse().unwrap();
    let u: f64 = line
        .split("± ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((fitted - plane).abs() > 5.0 * u, "{line}");
}

/// Writes a rays file: the simulated one with `edit` applied to its text.
fn edited(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> String {
    let rays = path(dir, name);
    let text = ok(&[
        "simulate-rays",
        "--preset",
        "lytro-f01",
        "--displacements",
        "0:4:3",
    ]);
    std::fs::write(&rays, edit(text)).unwrap();
    rays
}

#[test]
fn cli_bad_input_is_one_line_exit_2() {
    let dir = tmp();
    let d = dir.path();
    let fit = |rays: &str, extra: &[&str], needles: &[&str]| {
        let mut a = vec!["fit", "--preset", "lytro-f01", "--rays", rays];
        a.extend_from_slice(extra);
        fails(&a, 2, needles);
    };
    let missing = edited(d, "missing.csv", |t| t.replacen(",dir_z\n", ",dir_w\n", 1));
    fit(
        &missing,
        &[],
        &["missing column `dir_z`", "required columns"],
    );
    let nan = edited(d, "nan.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(str::to_owned).collect();
        lines[5] = lines[5].replacen(",-31.9,", ",NaN,", 1);
        lines.join("\n") + "\n"
    });
    fit(&nan, &[], &["row 5, column z_mm", "`NaN`", "finite"]);
    let text = edited(d, "text.csv", |t| {
        t.replacen("\n0.0,0,0,0,", "\n0.0,0,zero,0,", 1)
    });
    fit(&text, &[], &["row 1, column pixel", "`zero`", "integer"]);
    let good = edited(d, "good.csv", |t| t);
    fit(
        &good,
        &["--exclude", "5"],
        &["--exclude 5", "at least 2 sub-views"],
    );
    // Parallel rays: no centre of perspective.
    let parallel = path(d, "parallel.csv");
    std::fs::write(
        &parallel,
        "dz_mm,subview,pixel,x_mm,z_mm,dir_x,dir_z\n0,0,0,0,0,0,1\n0,0,1,1,0,0,1\n0,1,0,0,0,0.1,1\n0,1,1,1,0,0.1,1\n",
    )
    .unwrap();
    fit(&parallel, &[], &["sub-view 0", "parallel", "degenerate"]);
    // Two sub-views with one centre: no optical axis.
    let same = path(d, "same.csv");
    std::fs::write(
        &same,
        "dz_mm,subview,pixel,x_mm,z_mm,dir_x,dir_z\n0,0,0,0,0,0,1\n0,0,1,0,0,0.1,1\n0,1,0,0,0,0.2,1\n0,1,1,0,0,-0.1,1\n",
    )
    .unwrap();
    fit(&same, &[], &["centres", "degenerate", "no optical axis"]);
    // One sub-view only.
    let one = edited(d, "one.csv", |t| {
        t.lines()
            .filter(|l| l.starts_with("dz") || l.split(',').nth(1) == Some("3"))
            .collect::<Vec<_>>()
            .join("\n")
            + "\n"
    });
    fit(&one, &[], &["at least 2 sub-views"]);
    let empty = path(d, "empty.csv");
    std::fs::write(&empty, "dz_mm,subview,pixel,x_mm,z_mm,dir_x,dir_z\n").unwrap();
    fit(&empty, &[], &["no rays"]);
    fit(&path(d, "absent.csv"), &[], &["--rays", "cannot open"]);
    fails(
        &["fit", "--preset", "bishop-focused", "--rays", &good],
        2,
        &["afocal", "mla.sensor_distance"],
    );
    fails(
        &[
            "simulate-rays",
            "--preset",
            "lytro-f01",
            "--displacements",
            "0:1",
        ],
        2,
        &["--displacements 0:1", "FROM:TO:N"],
    );
    fails(
        &[
            "simulate-rays",
            "--preset",
            "lytro-f01",
            "--displacements",
            "0:1:2",
            "--noise",
            "-1",
        ],
        2,
        &["--noise", "allowed"],
    );
    fails(
        &[
            "simulate-rays",
            "--preset",
            "lytro-f01",
            "--displacements",
            "-30:0:2",
        ],
        2,
        &["--displacements", "main_lens.position"],
    );
    // No partial output on failure.
    let out = path(d, "out.txt");
    let png = path(d, "plot.png");
    let o = eca(&[
        "fit",
        "--preset",
        "lytro-f01",
        "--rays",
        &missing,
        "-o",
        &out,
        "--plot",
        &png,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!Path::new(&out).exists() && !Path::new(&png).exists());
}
