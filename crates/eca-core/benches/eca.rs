//! Criterion benchmarks of eca-core (docs/benchmarks.md).
//!
//! Run with `cargo bench -p eca-core --bench eca`; results and the machine
//! they were measured on are in `docs/benchmarks.md`.
//!
//! * `eca/all_cameras`: `Eca::new` and every virtual camera with all its
//!   properties, for the Table I focused (273 cameras) and afocal (15)
//!   presets.
//! * `eca/all_columns`: the same as columns (`Eca::fill_columns`, all
//!   twelve slots).
//! * `eca/new`, `eca/cameras_only`: the two halves of `eca/all_cameras`.
//! * `eca/sweep_10k`: 10 000 main-lens positions from 81 to 200 mm, each
//!   with all cameras (one iteration = one sweep).
//! * `eca/bare_f64`, `eca/plain_f32`: every camera from the plain closed
//!   forms (`eca_core::plain`) in `f64` — the bare scalar loop, the
//!   yardstick of the performance targets — and in `f32`.
//! * `eca/sweep_10k_par` (feature `rayon`): `sweep_10k` through
//!   `Eca::par_sweep`; run with `--features rayon`.
//! * `eca/sweep_10k_columns(_par)`: the same sweeps writing every property
//!   as columns (`Eca::fill_columns`) instead of `VirtualCamera`s.
//! * `eca/selected/*`, `eca/selected_blocks/*`: the 273 cameras with a
//!   subset of the properties, one at a time (`camera_selected`) and a
//!   block at a time (`cameras_selected`).
//! * `eca/camera_136`: a single camera.
//! * `eca/all_cameras_matrix`: every camera through the matrix path, for
//!   comparison with the closed form.
//! * `field/new`, `field/axis_1000`: the field model and 1000 on-axis
//!   queries from 150 to 1000 mm, with all quantities and with none.
//! * `field/map`: 200×200 and 1000×1000 maps over x ∈ [-40, 40] mm,
//!   z ∈ [150, 1000] mm.
//! * `phase_space/cells_4095`: the element and phase-space cell of every
//!   pixel.
//! * `scaling/{new,all_cameras,camera_middle}/N`: the Table I camera scaled
//!   to `N` pixels (15 per lens), up to 1.5·10⁶ pixels (10⁵ cameras).

use std::hint::black_box;
use std::time::Duration;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use eca_core::eca::columns::CameraColumns;
use eca_core::field::{Field, ObjectPoint, Quantities};
use eca_core::plain::PlainTerms;
use eca_core::properties::Properties;
use eca_core::{Camera, CameraSpec, Eca, Method, phase_space};

/// The two Table I presets, validated.
fn presets() -> [(&'static str, Camera); 2] {
    [
        (
            "focused",
            CameraSpec::table_i_focused()
                .validate()
                .expect("the Table I focused preset is valid"),
        ),
        (
            "afocal",
            CameraSpec::table_i_afocal()
                .validate()
                .expect("the Table I afocal preset is valid"),
        ),
    ]
}

/// `n` equally spaced values from `a` to `b` inclusive.
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * (i as f64 / (n - 1) as f64))
        .collect()
}

/// Computes every camera of `eca` and feeds each one to `black_box`.
fn all_cameras(eca: &Eca) {
    for cam in eca.cameras() {
        black_box(cam);
    }
}

/// Every property of every camera of `eca` as columns
/// (`Eca::fill_columns`, all twelve slots), in blocks of 512 cameras.
fn all_columns(eca: &Eca) {
    let mut buf = [[0.0f64; 512]; 12];
    let mut first = 0;
    while first < eca.len() {
        let [a, b, c, d, e, f, g, h, i, j, k, l] = &mut buf;
        let mut cols = CameraColumns {
            centre_x: Some(a),
            centre_slope: Some(b),
            centre_z: Some(c),
            sensor_z: Some(d),
            sensor_centre: Some(e),
            sensor_min: Some(f),
            sensor_max: Some(g),
            aperture_pitch: Some(h),
            pixel_pitch: Some(i),
            pixels: Some(j),
            view_direction: Some(k),
            angle_of_view: Some(l),
            degrees: false,
        };
        first += eca.fill_columns(first, &mut cols);
        black_box(&buf);
    }
}

fn bench_eca(c: &mut Criterion) {
    let mut g = c.benchmark_group("eca");
    for (name, camera) in presets() {
        let n = Eca::new(&camera).len();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(
            BenchmarkId::new("all_cameras", name),
            &camera,
            |b, camera| {
                b.iter(|| {
                    let eca = Eca::new(black_box(camera));
                    all_cameras(&eca);
                    eca
                })
            },
        );
    }

    // The same as columns (`Eca::fill_columns`, every property).
    for (name, camera) in presets() {
        let n = Eca::new(&camera).len();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(
            BenchmarkId::new("all_columns", name),
            &camera,
            |b, camera| {
                b.iter(|| {
                    let eca = Eca::new(black_box(camera));
                    all_columns(&eca);
                    eca
                })
            },
        );
    }

    // The two halves of `all_cameras`: construction alone, and the cameras
    // of an ECA built beforehand.
    for (name, camera) in presets() {
        let eca = Eca::new(&camera);
        g.throughput(Throughput::Elements(1));
        g.bench_with_input(BenchmarkId::new("new", name), &camera, |b, camera| {
            b.iter(|| Eca::new(black_box(camera)))
        });
        g.throughput(Throughput::Elements(eca.len() as u64));
        g.bench_with_input(BenchmarkId::new("cameras_only", name), &eca, |b, eca| {
            b.iter(|| all_cameras(black_box(eca)))
        });
    }

    // The bare scalar loop: the plain closed forms over every camera.
    for (name, camera) in presets() {
        let eca = Eca::new(&camera);
        g.throughput(Throughput::Elements(eca.len() as u64));
        g.bench_with_input(BenchmarkId::new("bare_f64", name), &eca, |b, eca| {
            b.iter(|| {
                let eca = black_box(eca);
                let t = PlainTerms::<f64>::new(eca).expect("a main lens");
                for i in 0..eca.len() {
                    black_box(t.camera(eca, i));
                }
            })
        });
        g.bench_with_input(BenchmarkId::new("plain_f32", name), &eca, |b, eca| {
            b.iter(|| {
                let eca = black_box(eca);
                let t = PlainTerms::<f32>::new(eca).expect("a main lens");
                for i in 0..eca.len() {
                    black_box(t.camera(eca, i));
                }
            })
        });
    }

    // Only what is asked: the 273 cameras with a subset of the properties.
    {
        let (_, focused) = &presets()[0];
        let eca = Eca::new(focused);
        g.throughput(Throughput::Elements(eca.len() as u64));
        for (name, props) in [
            ("centres", Properties::CENTRE),
            ("no_angles", Properties::CENTRE | Properties::SENSOR),
            ("all", Properties::ALL),
        ] {
            g.bench_with_input(BenchmarkId::new("selected", name), &props, |b, &props| {
                b.iter(|| {
                    for i in 0..eca.len() {
                        black_box(eca.camera_selected(i, props));
                    }
                })
            });
            g.bench_with_input(
                BenchmarkId::new("selected_blocks", name),
                &props,
                |b, &props| {
                    b.iter(|| {
                        for c in eca.cameras_selected(props) {
                            black_box(c);
                        }
                    })
                },
            );
        }
    }

    let (_, focused) = &presets()[0];
    let eca = Eca::new(focused);

    g.throughput(Throughput::Elements(1));
    g.bench_function("camera_136", |b| {
        b.iter(|| black_box(&eca).camera(black_box(136)))
    });

    g.throughput(Throughput::Elements(eca.len() as u64));
    g.bench_function(BenchmarkId::new("all_cameras_matrix", "focused"), |b| {
        b.iter(|| {
            let eca = black_box(&eca);
            for i in 0..eca.len() {
                black_box(eca.camera_with(i, Method::Matrix));
            }
        })
    });
    g.finish();

    let positions = linspace(81.0, 200.0, 10_000);
    // One sweep takes seconds: ten samples of one sweep each.
    let mut g = c.benchmark_group("eca");
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(positions.len() as u64));
    g.bench_function(BenchmarkId::new("sweep_10k", "focused"), |b| {
        b.iter(|| {
            eca.sweep(black_box(&positions), all_cameras)
                .expect("81..200 mm is a valid main-lens position")
        })
    });
    g.bench_function(BenchmarkId::new("sweep_10k_columns", "focused"), |b| {
        b.iter(|| {
            eca.sweep(black_box(&positions), all_columns)
                .expect("81..200 mm is a valid main-lens position")
        })
    });
    #[cfg(feature = "rayon")]
    g.bench_function(BenchmarkId::new("sweep_10k_par", "focused"), |b| {
        b.iter(|| {
            eca.par_sweep(black_box(&positions), all_cameras)
                .expect("81..200 mm is a valid main-lens position")
        })
    });
    #[cfg(feature = "rayon")]
    g.bench_function(BenchmarkId::new("sweep_10k_columns_par", "focused"), |b| {
        b.iter(|| {
            eca.par_sweep(black_box(&positions), all_columns)
                .expect("81..200 mm is a valid main-lens position")
        })
    });
    g.finish();
}

fn bench_field(c: &mut Criterion) {
    let depths = linspace(150.0, 1000.0, 1000);
    let mut g = c.benchmark_group("field");
    for (name, camera) in presets() {
        let eca = Eca::new(&camera);
        g.throughput(Throughput::Elements(eca.len() as u64));
        g.bench_with_input(BenchmarkId::new("new", name), &eca, |b, eca| {
            b.iter(|| Field::new(black_box(eca)))
        });

        let field = Field::new(&eca);
        g.throughput(Throughput::Elements(depths.len() as u64));
        for (qname, want) in [("all", Quantities::ALL), ("none", Quantities::NONE)] {
            g.bench_function(BenchmarkId::new(format!("axis_1000_{qname}"), name), |b| {
                b.iter(|| {
                    for &z in &depths {
                        black_box(field.query(black_box(ObjectPoint::Finite { x: 0.0, z }), want));
                    }
                })
            });
        }
    }
    g.finish();

    // A 10^6-point map takes about a second: ten samples, flat sampling.
    let mut g = c.benchmark_group("field");
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.warm_up_time(Duration::from_secs(1));
    for (name, camera) in presets() {
        let field = Field::new(&Eca::new(&camera));
        for n in [200usize, 1000] {
            g.throughput(Throughput::Elements((n * n) as u64));
            g.bench_function(BenchmarkId::new(format!("map_{n}x{n}"), name), |b| {
                b.iter(|| {
                    field.map(
                        (-40.0, 40.0),
                        (150.0, 1000.0),
                        n,
                        n,
                        Quantities::ALL,
                        |ix, iz, x, z, p| {
                            black_box((ix, iz, x, z, p));
                        },
                    )
                })
            });
        }
    }
    g.finish();
}

/// How the cost grows with the sensor: the Table I focused camera with
/// `n_s` pixels and `n_s / 15` micro-lenses (the same 15 pixels per lens),
/// from 4095 pixels (273 cameras) to 10⁶ pixels (66 666 cameras). `Eca::new`
/// stays O(1) (the pairing is evaluated per camera, on demand); all cameras
/// cost O(n_s / 15).
fn bench_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.warm_up_time(Duration::from_millis(500));
    for pixels in [4095i64, 15_000, 150_000, 1_500_000] {
        let mut spec = CameraSpec::table_i_focused();
        spec.sensor.pixels = pixels;
        spec.mla.lenses = pixels / 15;
        let camera = spec.validate().expect("a valid scaled camera");
        let eca = Eca::new(&camera);
        g.throughput(Throughput::Elements(1));
        g.bench_function(BenchmarkId::new("new", pixels), |b| {
            b.iter(|| Eca::new(black_box(&camera)))
        });
        g.throughput(Throughput::Elements(eca.len() as u64));
        g.bench_function(BenchmarkId::new("all_cameras", pixels), |b| {
            b.iter(|| all_cameras(black_box(&eca)))
        });
        g.bench_function(BenchmarkId::new("camera_middle", pixels), |b| {
            b.iter(|| black_box(&eca).camera(black_box(eca.len() / 2)))
        });
    }
    g.finish();
}

fn bench_phase_space(c: &mut Criterion) {
    let mut g = c.benchmark_group("phase_space");
    for (name, camera) in presets() {
        let eca = Eca::new(&camera);
        let pixels = camera.pixels();
        g.throughput(Throughput::Elements(u64::from(pixels)));
        g.bench_function(BenchmarkId::new("cells_4095", name), |b| {
            b.iter(|| {
                let eca = black_box(&eca);
                for v in 0..pixels {
                    if let Some(e) = eca.element(v) {
                        black_box(phase_space::cell(&e, black_box(0.0)));
                    }
                }
            })
        });
    }
    g.finish();
}

/// The general path (issue 7): building the ECA of a micro-lens camera as a
/// general design (pairing every pixel, all cameras) against the micro-lens
/// path, and with the extra rules.
fn bench_design(c: &mut Criterion) {
    use eca_core::design::{DesignEca, DesignSpec, Pairing};
    let mut g = c.benchmark_group("design");
    g.sampling_mode(SamplingMode::Flat);
    let base = CameraSpec::table_i_focused();
    g.bench_function("table_i_micro_lens_path", |b| {
        let camera = base.validate().expect("Table I is valid");
        b.iter(|| {
            let eca = Eca::new(black_box(&camera));
            let mut n = 0usize;
            for cam in eca.cameras() {
                n += cam.sensor.pixels as usize;
            }
            black_box(n)
        })
    });
    for (name, pairing, vignetting) in [
        (
            "table_i_general_straight_behind",
            Pairing::StraightBehind,
            false,
        ),
        (
            "table_i_general_micro_image_centre",
            Pairing::MicroImageCentre,
            false,
        ),
        (
            "table_i_general_pupil_projection",
            Pairing::PupilProjection,
            false,
        ),
        ("table_i_general_vignetting", Pairing::StraightBehind, true),
    ] {
        let mut s = base.clone();
        s.eca.pairing = pairing;
        s.eca.vignetting = vignetting;
        let design = DesignSpec::from_camera(&s)
            .validate()
            .expect("valid design");
        g.bench_function(name, |b| {
            b.iter(|| black_box(DesignEca::new(black_box(&design))))
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_design,
    bench_eca,
    bench_field,
    bench_phase_space,
    bench_scaling
);
criterion_main!(benches);
