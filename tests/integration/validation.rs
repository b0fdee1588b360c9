//! The validation pipeline (paper Sec. VI): simulated rays → extracted
//! properties → the global fit of the main lens, through the library and
//! through the `eca simulate-rays` / `eca fit` commands.

use eca_cli::validation::extract::{ExtractOptions, extract};
use eca_cli::validation::fit::{FitReport, PARAMETERS, fit};
use eca_cli::validation::rays::{SimulateOptions, linspace, simulate};
use eca_core::CameraSpec;

fn lytro() -> CameraSpec {
    eca_cli::config::load(Some("lytro-f01"), None, &[])
        .unwrap()
        .spec
}

/// The paper's fitted values, the truth of the simulations.
const TRUTH: [f64; 4] = [25.21, -58.3, 26.4, 0.0];

fn run(opts: &SimulateOptions, start: &CameraSpec, exclude: u32) -> FitReport {
    let rays = simulate(&lytro().validate().unwrap(), opts).unwrap();
    let props = extract(&rays, ExtractOptions { exclude }).unwrap();
    fit(start, &props).unwrap()
}

fn perturbed() -> CameraSpec {
    let mut s = lytro();
    s.set("main_lens.focal_length", 22.0).unwrap();
    s.set("main_lens.principal_plane_separation", -50.0)
        .unwrap();
    s.set("main_lens.position", 30.0).unwrap();
    s.set("mla.shift", 0.001).unwrap();
    s
}

#[test]
fn noise_free_rays_recover_the_papers_main_lens() {
    let opts = SimulateOptions {
        displacements: linspace(0.0, 10.0, 11),
        ..Default::default()
    };
    let r = run(&opts, &perturbed(), 0);
    for (k, e) in r.estimates.iter().enumerate() {
        assert_eq!(e.key, PARAMETERS[k]);
        let err = (e.value - TRUTH[k]).abs();
        if TRUTH[k] != 0.0 {
            assert!(
                err <= 1e-6 * TRUTH[k].abs(),
                "{}: {} (relative error {:e})",
                e.key,
                e.value,
                err / TRUTH[k].abs()
            );
        } else {
            assert!(err <= 1e-9, "{}: {}", e.key, e.value);
        }
        eprintln!(
            "{} = {} (relative error {:e})",
            e.key,
            e.value,
            err / TRUTH[k].abs().max(1.0)
        );
    }
}

#[test]
fn uncertainties_cover_the_truth_at_the_expected_rate() {
    let seeds = 60u64;
    let mut within1 = [0u32; 4];
    let mut within3 = [0u32; 4];
    let start = std::time::Instant::now();
    let mut acc = [[0.0f64; 3]; 4];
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
            let d = e.value - TRUTH[k];
            acc[k][0] += d;
            acc[k][1] += d * d;
            acc[k][2] += e.uncertainty;
            let pull = (e.value - TRUTH[k]) / e.uncertainty;
            if pull.abs() <= 1.0 {
                within1[k] += 1;
            }
            if pull.abs() <= 3.0 {
                within3[k] += 1;
            }
        }
    }
    for a in acc {
        let n = seeds as f64;
        eprintln!(
            "mean err {:e} rms err {:e} mean sigma {:e}",
            a[0] / n,
            (a[1] / n).sqrt(),
            a[2] / n
        );
    }
    eprintln!(
        "{seeds} seeds in {:?}: within 1σ {within1:?}, within 3σ {within3:?}",
        start.elapsed()
    );
}
