//! Two-dimensional lattices (docs/model.md, "Two-dimensional cameras"):
//! pairing and cameras against the exact reference ([`eca_tests::exact::lattice`]),
//! the separable case equal to today's grids, invariants, depth from
//! disparity, and the presets end to end.

use eca_core::lattice::LensId;
use eca_core::lattice_eca::{LatticeEca, LatticeMode};
use eca_core::model::{AnyEca, Description, ElementBudget};
use eca_core::options::{ApertureShape, LatticeKind, RowAxis};
use eca_core::spec::{CameraSpec, LensTypeSpec};
use eca_core::{Eca, Position};
use eca_tests::exact::lattice::{ExactLattice, lens_view};
use eca_tests::exact::rational::{Q, q, qi, qr, to_f64, ulps};

use super::exact_vs_core::CF_MAX_ULPS;

fn build(spec: CameraSpec) -> LatticeEca {
    match Description::MicroLens(spec)
        .validate()
        .expect("valid")
        .build(ElementBudget::DEFAULT)
        .expect("built")
    {
        AnyEca::Lattice(l) => l,
        _ => panic!("not a lattice ECA"),
    }
}

/// A small two-dimensional Table I camera.
fn table_i_2d(nx: i64, ny: i64, lx: i64, ly: i64) -> CameraSpec {
    let mut s = CameraSpec::table_i_focused();
    s.sensor.pixels = nx;
    s.sensor.pixels_y = Some(ny);
    s.mla.lenses = lx;
    s.mla.lenses_y = Some(ly);
    s
}

/// Dyadic hexagonal lattices, rows along x and along y, with pixel centres
/// exactly on cell edges and vertices: the core's pairing equals the exact
/// nearest-centre rule with its tie rule, pixel by pixel.
#[test]
fn hexagonal_pairing_equals_the_exact_rule() {
    for (rows, row_pitch, shift) in [
        (RowAxis::X, Some(0.21875), (0.0, 0.0)),
        (RowAxis::Y, Some(0.21875), (1.0 / 64.0, -1.0 / 32.0)),
        (RowAxis::X, Some(0.25), (1.0 / 128.0, 0.0)),
        (RowAxis::X, None, (0.0, 0.0)),
    ] {
        let mut s = table_i_2d(96, 80, 20, 20);
        s.sensor.pixel_pitch = 1.0 / 64.0;
        s.mla.pitch = 0.25;
        s.mla.lattice = LatticeKind::Hexagonal;
        s.mla.rows = Some(rows);
        s.mla.row_pitch = row_pitch;
        s.mla.shift = shift.0;
        s.mla.shift_y = shift.1;
        let eca = build(s);
        let l = eca.lattice();
        let exact = ExactLattice::of(l);
        let mut ties = 0;
        for b in 0..80i64 {
            for a in 0..96i64 {
                let want = exact.lens_of_pixel(a, b);
                assert_eq!(
                    l.lens_of_pixel(a as u32, b as u32),
                    want,
                    "pixel ({a}, {b}), rows {rows:?}, row pitch {row_pitch:?}"
                );
                // Count pixels whose cell is decided by a tie.
                if let Some(id) = want {
                    let (cx, cy) = exact.lens_centre(id.i, id.j);
                    let (px, py) = exact.pixel_centre(a, b);
                    let d = (&px - &cx) * (&px - &cx) + (&py - &cy) * (&py - &cy);
                    for (di, dj) in [
                        (1, 0),
                        (-1, 0),
                        (0, 1),
                        (0, -1),
                        (1, 1),
                        (-1, -1),
                        (1, -1),
                        (-1, 1),
                    ] {
                        let (nx, ny) = exact.lens_centre(id.i + di, id.j + dj);
                        let dn = (&px - &nx) * (&px - &nx) + (&py - &ny) * (&py - &ny);
                        if dn == d {
                            ties += 1;
                        }
                    }
                }
            }
        }
        if row_pitch == Some(0.25) {
            assert!(
                ties > 0,
                "the dyadic lattice has pixel centres on cell edges"
            );
        }
        // Row spans cover exactly the pixels of each lens.
        for k in 0..l.len() {
            let id = l.lens(k).unwrap();
            l.for_each_row(id, |b, lo, hi| {
                for a in lo..=hi {
                    assert_eq!(exact.lens_of_pixel(a, b), Some(id));
                }
            });
        }
    }
}

fn assert_ulps(what: &str, got: f64, exact: f64) {
    let u = ulps(got, exact);
    assert!(u <= CF_MAX_ULPS, "{what}: {got} vs exact {exact}: {u} ulps");
}

/// One section view of a lattice camera against its exact reference:
/// centre, virtual sensor, view direction and angle of view, each within
/// the closed forms' ulp bound.
fn assert_view(
    what: &str,
    view: &eca_core::VirtualCamera,
    e: &eca_tests::exact::lattice::ExactView,
) {
    let Position::Finite { x, z } = view.centre else {
        panic!("{what}: a finite centre")
    };
    assert_ulps(&format!("{what} centre"), x, to_f64(&e.centre.on_plane()));
    assert_ulps(
        &format!("{what} centre z"),
        z,
        to_f64(&e.centre.plane_z().unwrap()),
    );
    let (smin, smax) = if e.sensor.0 < e.sensor.1 {
        (&e.sensor.0, &e.sensor.1)
    } else {
        (&e.sensor.1, &e.sensor.0)
    };
    assert_ulps(&format!("{what} sensor min"), view.sensor.min, to_f64(smin));
    assert_ulps(&format!("{what} sensor max"), view.sensor.max, to_f64(smax));
    let vd = to_f64(e.view_slope.as_ref().unwrap()).atan();
    assert_ulps(&format!("{what} view direction"), view.view_direction, vd);
    let (s0, s1) = &e.edge_slopes;
    let aov = to_f64(&eca_tests::exact::rational::abs(&(s1 - s0)))
        .atan2(to_f64(&(Q::from_integer(1.into()) + s0 * s1)));
    assert_ulps(&format!("{what} angle of view"), view.angle_of_view, aov);
}

/// The cameras of a hexagonal multi-focus lattice against the exact
/// reference: centre, virtual sensor, view direction and angle of view in
/// both sections, within the closed forms' ulp bound; the centre is the
/// main-lens image of the lens centre.
#[test]
fn hexagonal_multi_focus_cameras_equal_the_exact_reference() {
    let mut s = table_i_2d(600, 520, 40, 40);
    s.mla.lattice = LatticeKind::Hexagonal;
    s.mla.shift = 0.004;
    s.mla.shift_y = -0.0025;
    s.mla.types = vec![
        LensTypeSpec {
            focal_length: 0.33,
            aperture_diameter: None,
        },
        LensTypeSpec {
            focal_length: 0.31,
            aperture_diameter: None,
        },
    ];
    let spec = s.clone();
    let eca = build(s);
    let l = eca.lattice();
    let exact = ExactLattice::of(l);
    let m = spec.main_lens.as_ref().unwrap();
    let main = (
        q(m.focal_length),
        q(m.position),
        q(m.principal_plane_separation),
    );
    let b = q(spec.mla.sensor_distance);
    let ds = q(spec.sensor.pixel_pitch);
    let mut checked = 0;
    let mut types_seen = [false; 3];
    for k in (0..l.len()).step_by(97).chain([820, 821, 822]) {
        let Some(cam) = eca.camera(k as usize) else {
            continue;
        };
        let id = cam.lens.unwrap();
        types_seen[usize::from(cam.lens_type)] = true;
        let fp = q(eca.type_focal_length(cam.lens_type).unwrap());
        // The exact pixel block of this lens.
        let (mut a0, mut a1, mut b0, mut b1) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
        let mut n = 0u64;
        // Only pixels within a pitch of the lens centre can be its own.
        let c = l.lens_centre(id);
        let reach = spec.mla.pitch / spec.sensor.pixel_pitch + 2.0;
        let (ca, cb) = (
            c.0 / spec.sensor.pixel_pitch + 299.5,
            c.1 / spec.sensor.pixel_pitch + 259.5,
        );
        let (pa0, pa1) = (((ca - reach) as i64).max(0), ((ca + reach) as i64).min(599));
        let (pb0, pb1) = (((cb - reach) as i64).max(0), ((cb + reach) as i64).min(519));
        for pb in pb0..=pb1 {
            for pa in pa0..=pa1 {
                if exact.lens_of_pixel(pa, pb) == Some(id) {
                    a0 = a0.min(pa);
                    a1 = a1.max(pa);
                    b0 = b0.min(pb);
                    b1 = b1.max(pb);
                    n += 1;
                }
            }
        }
        assert_eq!(cam.pixels, n, "lens {id:?}");
        let (cx, cy) = exact.lens_centre(id.i, id.j);
        let half = &ds / qi(2);
        let edge = |v: i64, ns: i64| &ds * qr(2 * v - ns + 1, 2);
        for (axis, view, c, lo, hi) in [
            (
                "x",
                &cam.x,
                &cx,
                edge(a0, 600) - &half,
                edge(a1, 600) + &half,
            ),
            (
                "y",
                &cam.y,
                &cy,
                edge(b0, 520) - &half,
                edge(b1, 520) + &half,
            ),
        ] {
            let e = lens_view(&main, &fp, &b, c, &lo, &hi);
            assert_view(&format!("{axis} of {id:?}"), view, &e);
        }
        checked += 1;
    }
    assert!(checked > 15, "{checked} cameras checked");
    assert_eq!(types_seen, [true; 3], "every lens type appears");
}

/// A rectangular, unrotated lattice through the lattice engine gives, bit
/// for bit, the cameras of today's separable grid (the x- and y-section
/// ECAs).
#[test]
fn rectangular_lattice_is_the_separable_grid() {
    for spec in [table_i_2d(4095, 2730, 273, 182), {
        let mut s = table_i_2d(1000, 700, 80, 60);
        s.mla.shift = 0.0123;
        s.mla.shift_y = -0.021;
        s.mla.pitch_y = Some(0.117);
        s.sensor.pixel_pitch_y = Some(0.0081);
        s
    }] {
        let camera = spec.validate().unwrap();
        let ex = Eca::new(&camera);
        let ey = Eca::new(&camera.y_camera().unwrap());
        // A one-type tile makes it a lattice without changing the model.
        let mut lat = spec.clone();
        lat.mla.type_tile = vec![vec![0]];
        let eca = build(lat);
        assert_eq!(eca.mode(), LatticeMode::PerLens);
        let (nx, _) = eca.lattice().lenses();
        let fx = camera.paired_lens_range().unwrap().0 as i64;
        let fy = camera.y_camera().unwrap().paired_lens_range().unwrap().0 as i64;
        let mut n = 0;
        for cam in eca.cameras() {
            let id = cam.lens.unwrap();
            let mut gx = ex.camera((id.i - fx) as usize).expect("x camera");
            let mut gy = ey.camera((id.j - fy) as usize).expect("y camera");
            gx.index = cam.x.index;
            gy.index = cam.y.index;
            assert_eq!(cam.x, gx, "x view of lens {id:?}");
            assert_eq!(cam.y, gy, "y view of lens {id:?}");
            assert_eq!(cam.index, id.j as u64 * u64::from(nx) + id.i as u64);
            n += 1;
        }
        assert_eq!(n, ex.len() * ey.len());
    }
}

/// Rotating the lattice about the axis rotates the cameras' centres: the
/// centre of each lens is the main-lens image of its (rotated) centre.
#[test]
fn a_rotated_lattice_rotates_the_camera_centres() {
    let theta: f64 = 0.05;
    let mut s = table_i_2d(1200, 1200, 60, 60);
    s.mla.lattice = LatticeKind::Hexagonal;
    let flat = build(s.clone());
    s.mla.rotation = theta;
    let rot = build(s);
    let (c, sn) = (theta.cos(), theta.sin());
    let mut checked = 0;
    for k in [1830u64, 1711, 1945, 1650, 2010] {
        let (Some(a), Some(b)) = (flat.camera(k as usize), rot.camera(k as usize)) else {
            continue;
        };
        let ((ax, ay), za) = a.centre();
        let ((bx, by), zb) = b.centre();
        assert_eq!(za, zb);
        let (rx, ry) = (c * ax - sn * ay, sn * ax + c * ay);
        assert!((rx - bx).abs() < 1e-9 && (ry - by).abs() < 1e-9, "lens {k}");
        checked += 1;
    }
    assert!(checked >= 3);
}

/// A rotated hexagonal multi-focus lattice against the exact reference. A
/// rotated lattice is the exact rotation by the binary cosine and sine the
/// model rounds once; its lens centres are that rotation rounded to `f64`,
/// and its pairing is decided in floating point (docs/model.md). The test
/// holds each part to what the model promises:
///
/// * every lens centre is within `4ε` of the scale `|c·x₀| + |s·y₀| + |offset|`
///   of the exact rotated centre;
/// * every pixel is paired with the exact nearest centre (ties to the later
///   row, then lens), except where the two nearest centres' squared
///   distances differ by less than the floating-point bound (counted: none
///   on these lattices);
/// * each camera, from the model's own lens centre and its exact pixel
///   block, equals the exact reference within the closed forms' ulp bound.
#[test]
fn rotated_multi_focus_cameras_equal_the_exact_reference() {
    use num_traits::Zero;
    for (rotation, rows) in [(0.05, RowAxis::X), (-0.3, RowAxis::Y), (0.0017, RowAxis::X)] {
        let (nx, ny) = (240i64, 200i64);
        let mut s = table_i_2d(nx, ny, 20, 20);
        s.mla.lattice = LatticeKind::Hexagonal;
        s.mla.rows = Some(rows);
        s.mla.rotation = rotation;
        s.mla.shift = 0.0035;
        s.mla.shift_y = -0.002;
        s.mla.types = vec![
            LensTypeSpec {
                focal_length: 0.33,
                aperture_diameter: None,
            },
            LensTypeSpec {
                focal_length: 0.31,
                aperture_diameter: None,
            },
        ];
        let spec = s.clone();
        let eca = build(s);
        let l = eca.lattice();
        let exact = ExactLattice::of(l);
        let eps = q(f64::EPSILON);
        // Lens centres.
        for k in 0..l.len() {
            let id = l.lens(k).unwrap();
            let got = l.lens_centre(id);
            let (ex, ey) = exact.lens_centre(id.i, id.j);
            let (sx, sy) = exact.centre_scale(id.i, id.j);
            for (g, e, sc) in [(got.0, ex, sx), (got.1, ey, sy)] {
                let err = eca_tests::exact::rational::abs(&(q(g) - e));
                assert!(
                    err <= qi(4) * &eps * sc,
                    "rotation {rotation}: lens {id:?} centre {g}"
                );
            }
        }
        // Pairing, pixel by pixel: the model's lens is nearer than each of
        // its eight neighbours (so the nearest centre: cells are Voronoi
        // cells), ties going to the later row, then lens.
        let pitch = q(spec.mla.pitch);
        let bound = q(1e-12) * &pitch * &pitch;
        let mut near = 0;
        let mut blocks = std::collections::HashMap::new();
        // Every value is a dyadic rational (binary inputs, their products
        // and halves): scaled by 2^240 they are integers, which keeps the
        // pixel-by-pixel comparison fast. Centres are computed once per lens.
        let scale = num_bigint::BigInt::from(1) << 240usize;
        let int = |v: Q| {
            let s = v * Q::from_integer(scale.clone());
            assert!(s.is_integer(), "a dyadic value");
            s.to_integer()
        };
        let mut centres = std::collections::HashMap::new();
        let mut pixels = std::collections::HashMap::new();
        let mut dist = |a: i64, b: i64, i: i64, j: i64| {
            let (cx, cy) = centres
                .entry((i, j))
                .or_insert_with(|| {
                    let (x, y) = exact.lens_centre(i, j);
                    (int(x), int(y))
                })
                .clone();
            let (px, py) = pixels
                .entry((a, b))
                .or_insert_with(|| {
                    let (x, y) = exact.pixel_centre(a, b);
                    (int(x), int(y))
                })
                .clone();
            let (dx, dy) = (px - cx, py - cy);
            &dx * &dx + &dy * &dy
        };
        for b in 0..ny {
            for a in 0..nx {
                let got = l.cell_of_pixel(a, b);
                let d = dist(a, b, got.i, got.j);
                for (di, dj) in [
                    (1, 0),
                    (-1, 0),
                    (0, 1),
                    (0, -1),
                    (1, 1),
                    (-1, -1),
                    (1, -1),
                    (-1, 1),
                ] {
                    let (i, j) = (got.i + di, got.j + dj);
                    let margin = dist(a, b, i, j) - &d;
                    let wins = margin.sign() == num_bigint::Sign::Plus
                        || (margin.is_zero() && (got.j, got.i) > (j, i));
                    if !wins {
                        let margin = Q::from_integer(margin) / Q::from_integer(&scale * &scale);
                        assert!(
                            eca_tests::exact::rational::abs(&margin) <= bound,
                            "rotation {rotation}: pixel ({a}, {b}) paired with {got:?}, \
                             lens ({i}, {j}) is nearer"
                        );
                        near += 1;
                    }
                }
                if let Some(id) = l.lens_of_pixel(a as u32, b as u32) {
                    let e = blocks.entry(id).or_insert((a, a, b, b, 0u64));
                    *e = (e.0.min(a), e.1.max(a), e.2.min(b), e.3.max(b), e.4 + 1);
                }
            }
        }
        assert_eq!(
            near, 0,
            "rotation {rotation}: pixels within the float bound"
        );
        // Cameras.
        let m = spec.main_lens.as_ref().unwrap();
        let main = (
            q(m.focal_length),
            q(m.position),
            q(m.principal_plane_separation),
        );
        let bd = q(spec.mla.sensor_distance);
        let ds = q(spec.sensor.pixel_pitch);
        let half = &ds / qi(2);
        let edge = |v: i64, n: i64| &ds * qr(2 * v - n + 1, 2);
        let mut checked = 0;
        let mut types_seen = [false; 3];
        for k in (0..l.len()).step_by(13) {
            let Some(cam) = eca.camera(k as usize) else {
                assert!(!blocks.contains_key(&l.lens(k).unwrap()));
                continue;
            };
            let id = cam.lens.unwrap();
            types_seen[usize::from(cam.lens_type)] = true;
            let (a0, a1, b0, b1, n) = blocks[&id];
            assert_eq!(cam.pixels, n, "rotation {rotation}: lens {id:?}");
            let fp = q(eca.type_focal_length(cam.lens_type).unwrap());
            let c = l.lens_centre(id);
            for (axis, view, c, lo, hi) in [
                (
                    "x",
                    &cam.x,
                    q(c.0),
                    edge(a0, nx) - &half,
                    edge(a1, nx) + &half,
                ),
                (
                    "y",
                    &cam.y,
                    q(c.1),
                    edge(b0, ny) - &half,
                    edge(b1, ny) + &half,
                ),
            ] {
                let e = lens_view(&main, &fp, &bd, &c, &lo, &hi);
                assert_view(&format!("rotation {rotation}: {axis} of {id:?}"), view, &e);
            }
            checked += 1;
        }
        assert!(
            checked > 15,
            "rotation {rotation}: {checked} cameras checked"
        );
        assert_eq!(types_seen, [true; 3], "every lens type appears");
    }
}

/// Depth from disparity inverts the forward disparity, for cameras in a
/// row and across rows.
#[test]
fn depth_from_disparity_round_trips() {
    let mut s = table_i_2d(1200, 1040, 80, 80);
    s.mla.lattice = LatticeKind::Hexagonal;
    let eca = build(s);
    let (i, j, k) = (40 * 80 + 40, 40 * 80 + 43, 42 * 80 + 41);
    for other in [j, k] {
        for z in [300.0, 450.0, 1000.0, 5000.0] {
            let d = eca.disparity(i, other, (1.5, -2.0, z)).unwrap();
            let e = eca.depth_from_disparity(i, other, d, 0.0).unwrap();
            let got = e.z.finite().unwrap();
            assert!((got - z).abs() <= 1e-9 * z, "z {z}: {got}");
            // The propagated uncertainty is the depth step per pixel (the
            // row pitch differs from the column pitch on a hexagonal
            // lattice, so the weighting matters).
            let e = eca.depth_from_disparity(i, other, d, 1.0).unwrap();
            let r = eca.depth_resolution(i, other, z).unwrap();
            assert!(
                r > 0.0 && (e.sigma - r).abs() <= 1e-9 * r,
                "z {z}: {} vs {r}",
                e.sigma
            );
        }
    }
}

/// The sub-aperture cameras of an afocal lattice: exact when every lens
/// sits at the same offset from the pixel grid (a rectangular lattice with
/// an integer number of pixels per lens), grouped by nearest offset with a
/// reported spread otherwise.
#[test]
fn sub_aperture_grouping_and_its_spread() {
    let mut s = CameraSpec::table_i_afocal();
    s.sensor.pixels = 1500;
    s.sensor.pixels_y = Some(1500);
    s.mla.lenses = 100;
    s.mla.lenses_y = Some(100);
    s.mla.aperture = ApertureShape::Circle;
    s.mla.aperture_diameter = Some(0.13);
    let eca = build(s.clone());
    assert_eq!(eca.mode(), LatticeMode::SubAperture);
    assert!(eca.existence().exact);
    let spread = eca.spread().unwrap();
    // 0.135 / 0.009 is 15 up to the inputs' binary rounding.
    assert!(
        spread.offset.0 < 1e-15 && spread.offset.1 < 1e-15,
        "{spread:?}"
    );
    assert_eq!(eca.cameras().count(), 15 * 15);
    // The centres lie on the front focal plane, (f/f_p) × offset apart.
    let cams: Vec<_> = eca.cameras().collect();
    let Position::Finite { z, .. } = cams[0].x.centre else {
        panic!()
    };
    assert_eq!(z, 100.0 + 80.0);
    s.mla.lattice = LatticeKind::Hexagonal;
    s.mla.aperture = ApertureShape::Cell;
    s.mla.aperture_diameter = None;
    let hex = build(s);
    let ex = hex.existence();
    assert!(!ex.exact, "a hexagonal lattice's rows sit at other offsets");
    let sp = hex.spread().unwrap();
    assert!(
        sp.offset.0 <= 0.009 && sp.offset.1 <= 0.009 && sp.offset.1 > 0.0,
        "{sp:?}"
    );
    assert!(ex.reason().contains("nearest offset"));
}

/// Micro-image-centre pairing in 2D: the pixels of a lens are those nearest
/// its micro-image centre (the lattice scaled by `(E + b)/E` about the axis).
#[test]
fn micro_image_centre_pairing_follows_the_scaled_lattice() {
    let mut s = table_i_2d(900, 900, 60, 60);
    s.mla.lattice = LatticeKind::Hexagonal;
    s.eca.pairing = eca_core::design::Pairing::MicroImageCentre;
    let spec = s.clone();
    let eca = build(s);
    let e = spec.main_lens.as_ref().unwrap().position;
    let scale = (e + spec.mla.sensor_distance) / e;
    let sensor = eca.lattice().sensor();
    for k in [1830u64, 1000, 2500] {
        let cam = eca.camera(k as usize).unwrap();
        let id = cam.lens.unwrap();
        let (cx, cy) = eca.lattice().lens_centre(id);
        let (ix, iy) = (cx * scale, cy * scale);
        // The bounding box of the paired pixels is centred on the
        // micro-image centre to within a pixel.
        let mid = |v: &eca_core::VirtualCamera, ds: f64, n: u32| {
            let a0 = v.sensor.first_element as f64;
            let a1 = a0 + v.sensor.pixels as f64 - 1.0;
            ds * ((a0 + a1) * 0.5 - (n as f64 - 1.0) * 0.5)
        };
        assert!((mid(&cam.x, sensor.pitch.0, sensor.pixels.0) - ix).abs() <= sensor.pitch.0);
        assert!((mid(&cam.y, sensor.pitch.1, sensor.pixels.1) - iy).abs() <= sensor.pitch.1);
    }
}

/// Multi-focus: the interleaved layout, per-type planes, and the best type
/// at a depth is the one with the least blur.
#[test]
fn multi_focus_types_and_focus() {
    let eca = match eca_io::config::load(Some("raytrix-multifocus"), None, &[])
        .unwrap()
        .validate()
        .unwrap()
        .build(ElementBudget::DEFAULT)
        .unwrap()
    {
        AnyEca::Lattice(l) => l,
        _ => panic!(),
    };
    assert_eq!(eca.types().len(), 3);
    let l = eca.lattice();
    let id = LensId { i: 10, j: 10 };
    let t = eca.types().type_of(l.kind(), id);
    for n in [
        LensId { i: 11, j: 10 },
        LensId { i: 9, j: 10 },
        LensId { i: 10, j: 11 },
    ] {
        assert_ne!(eca.types().type_of(l.kind(), n), t);
    }
    let qs: Vec<f64> = (0..3)
        .map(|t| eca.planes(t).unwrap().q_w.z.to_f64())
        .collect();
    assert!(qs[0] < qs[1] && qs[1] < qs[2], "{qs:?}");
    for z in [1000.0, 1090.0, 1130.0, 1170.0, 1250.0] {
        let f = eca.focus(z);
        for t in 0..3 {
            assert!(eca.blur(t, z).unwrap().to_f64() >= f.best_blur.to_f64());
            let in_dof = eca.depth_of_field(t).unwrap().contains(z);
            assert_eq!(f.in_focus & (1 << t) != 0, in_dof);
        }
        // In focus exactly where the blur is at most a pixel.
        let b = f.best_blur.to_f64();
        assert_eq!(f.in_focus != 0, b <= 1.0 + 1e-9, "z {z}: blur {b}");
        assert!(f.resolution_ratio > 0.0 && f.resolution_ratio <= 1.0);
    }
    // Q_W of each type is where its blur vanishes.
    for (t, qz) in qs.iter().enumerate() {
        assert!(eca.blur(t as u8, *qz).unwrap().to_f64() < 1e-9);
    }
}

mod cli {
    use crate::cli::{column, eca, fails, num, ok, parse_csv};

    /// `eca map` of a lattice camera in its three planes: the rows are
    /// `eca see`'s at the same points, the PNG is a figure, and the
    /// arguments each plane needs are checked.
    #[test]
    fn lattice_maps_in_every_plane() {
        let base = ["map", "--preset", "raytrix-multifocus"];
        let with = |extra: &[&str]| -> Vec<String> {
            base.iter().chain(extra).map(|s| s.to_string()).collect()
        };
        let run = |extra: &[&str]| {
            let a = with(extra);
            parse_csv(&ok(&a.iter().map(String::as_str).collect::<Vec<_>>()))
        };
        let xy = run(&[
            "--plane",
            "xy",
            "--at",
            "800",
            "--x-range",
            "-3:3",
            "--y-range",
            "-2:2",
            "--nx",
            "3",
            "--ny",
            "2",
        ]);
        assert_eq!(xy.1.len(), 6);
        assert_eq!(column(&xy, "z_mm"), vec!["800.0"; 6]);
        let yz = run(&[
            "--plane",
            "yz",
            "--at",
            "1.5",
            "--y-range",
            "-2:2",
            "--z-range",
            "500:900",
            "--ny",
            "2",
            "--nz",
            "2",
        ]);
        assert_eq!(column(&yz, "x_mm"), vec!["1.5"; 4]);
        let xz = run(&[
            "--x-range",
            "-3:3",
            "--z-range",
            "800:800",
            "--nx",
            "3",
            "--nz",
            "1",
            "--lens-type",
            "1",
        ]);
        assert_eq!(column(&xz, "y_mm"), vec!["0.0"; 3]);
        // Row by row equal to `eca see` at the same points.
        let points: Vec<String> = (0..xy.1.len())
            .map(|i| {
                format!(
                    "{},{},{}",
                    column(&xy, "x_mm")[i],
                    column(&xy, "y_mm")[i],
                    column(&xy, "z_mm")[i]
                )
            })
            .collect();
        let see = parse_csv(&ok(&[
            "see",
            "--preset",
            "raytrix-multifocus",
            "--at",
            &points.join(";"),
        ]));
        for name in [
            "cameras_seeing",
            "baseline_mm",
            "trans_accuracy_x_mm",
            "long_accuracy_mm",
            "in_dof",
        ] {
            assert_eq!(column(&xy, name), column(&see, name), "{name}");
        }
        assert!(column(&xy, "cameras_seeing").iter().all(|n| num(n) >= 2.0));
        assert!(column(&xy, "long_accuracy_mm").iter().all(|v| num(v) > 0.0));
        // A PNG figure.
        let dir = std::env::temp_dir().join(format!("eca-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("xy.png");
        ok(&with(&[
            "--plane",
            "xy",
            "--at",
            "800",
            "--x-range",
            "-3:3",
            "--y-range",
            "-2:2",
            "--nx",
            "4",
            "--ny",
            "3",
            "--quantity",
            "long_accuracy_mm",
            "-o",
            png.to_str().unwrap(),
        ])
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>());
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::remove_dir_all(&dir).unwrap();
        // What each plane needs, and what sections refuse.
        fails(
            &[
                "map",
                "--preset",
                "raytrix-multifocus",
                "--plane",
                "xy",
                "--x-range",
                "0:1",
                "--y-range",
                "0:1",
            ],
            2,
            &["--at is required", "depth"],
        );
        fails(
            &[
                "map",
                "--preset",
                "raytrix-multifocus",
                "--plane",
                "yz",
                "--z-range",
                "500:900",
            ],
            2,
            &["--y-range is required"],
        );
        fails(
            &[
                "map",
                "--preset",
                "raytrix-multifocus",
                "--plane",
                "xy",
                "--at",
                "800",
                "--x-range",
                "0:1",
                "--y-range",
                "0:1",
                "--z-range",
                "1:2",
            ],
            2,
            &["--z-range does not apply"],
        );
        fails(
            &[
                "map",
                "--preset",
                "raytrix-multifocus",
                "--x-range",
                "0:1",
                "--z-range",
                "500:900",
                "--lens-type",
                "3",
            ],
            2,
            &["--lens-type 3", "0 to 2"],
        );
        fails(
            &[
                "map",
                "--preset",
                "raytrix-multifocus",
                "--x-range",
                "0:1",
                "--z-range",
                "500:900",
                "--quantity",
                "trans_accuracy_mm",
                "-o",
                "x.png",
            ],
            2,
            &["--quantity", "allowed"],
        );
        fails(
            &[
                "map",
                "--preset",
                "bishop-focused",
                "--plane",
                "yz",
                "--y-range",
                "0:1",
                "--z-range",
                "500:900",
            ],
            2,
            &["two-dimensional lattice"],
        );
        fails(
            &[
                "map",
                "--preset",
                "bishop-focused",
                "--x-range",
                "0:1",
                "--z-range",
                "500:900",
                "--at",
                "1",
            ],
            2,
            &["--at needs a two-dimensional lattice"],
        );
        fails(
            &["map", "--preset", "bishop-focused", "--z-range", "500:900"],
            2,
            &["--x-range is required"],
        );
    }

    /// Both presets end to end: cameras, the type filter, focus, depth.
    #[test]
    fn the_lattice_presets_run_from_the_cli() {
        let o = eca(&["cameras", "--preset", "lytro-illum"]);
        assert!(o.status.success());
        let t = parse_csv(&String::from_utf8(o.stdout).unwrap());
        assert_eq!(
            t.1.len(),
            176,
            "sub-aperture cameras of the Illum-like preset"
        );
        assert!(column(&t, "lens_i").iter().all(|v| v.is_empty()));
        assert!(column(&t, "offset_u").iter().all(|v| !v.is_empty()));
        assert!(column(&t, "solid_angle_sr").iter().all(|v| num(v) > 0.0));
        let err = String::from_utf8(o.stderr).unwrap();
        assert!(err.contains("grouped by nearest offset"), "{err}");

        let all = parse_csv(&ok(&[
            "cameras",
            "--preset",
            "raytrix-multifocus",
            "--columns",
            "camera,lens_type",
        ]));
        let one = parse_csv(&ok(&[
            "cameras",
            "--preset",
            "raytrix-multifocus",
            "--lens-type",
            "1",
            "--columns",
            "camera,lens_type,center_y_mm",
        ]));
        assert!(column(&one, "lens_type").iter().all(|v| *v == "1"));
        let n = one.1.len() as f64;
        assert!(
            (n - all.1.len() as f64 / 3.0).abs() < 200.0,
            "{n} of {}",
            all.1.len()
        );
        fails(
            &[
                "cameras",
                "--preset",
                "raytrix-multifocus",
                "--lens-type",
                "3",
            ],
            2,
            &["--lens-type 3", "0 to 2"],
        );
        fails(
            &["cameras", "--preset", "bishop-focused", "--lens-type", "1"],
            2,
            &["one lens type"],
        );

        let types = parse_csv(&ok(&["focus", "--preset", "raytrix-multifocus", "--types"]));
        assert_eq!(types.1.len(), 3);
        let f = parse_csv(&ok(&[
            "focus",
            "--preset",
            "raytrix-multifocus",
            "--at",
            "1080,1120,1160",
        ]));
        assert_eq!(column(&f, "best_type"), ["0", "1", "2"]);
        fails(
            &["focus", "--preset", "bishop-focused", "--at", "500"],
            2,
            &["two-dimensional lattice"],
        );

        // Depth from the forward disparity round-trips through the CLI.
        let fwd = parse_csv(&ok(&[
            "depth",
            "--preset",
            "raytrix-multifocus",
            "--cameras",
            "12600,12603",
            "--from",
            "1100",
            "--to",
            "1100",
            "--steps",
            "1",
        ]));
        let d = column(&fwd, "disparity_x_px")[0].to_owned();
        let back = parse_csv(&ok(&[
            "depth",
            "--preset",
            "raytrix-multifocus",
            "--cameras",
            "12600,12603",
            "--disparity",
            &d,
        ]));
        let z = num(column(&back, "z_mm")[0]);
        assert!((z - 1100.0).abs() < 1e-6, "{z}");
        fails(
            &[
                "depth",
                "--preset",
                "raytrix-multifocus",
                "--cameras",
                "0,99999999",
                "--disparity",
                "1",
            ],
            2,
            &["camera 99999999"],
        );
        // The depth table through the centre plane: undefined disparity
        // there (empty cells), never NaN.
        let planes = parse_csv(&ok(&["planes", "--preset", "raytrix-multifocus"]));
        let zc = column(&planes, "z_mm")[0].to_owned();
        let t = parse_csv(&ok(&[
            "depth",
            "--preset",
            "raytrix-multifocus",
            "--cameras",
            "12600,12603",
            "--from",
            &zc,
            "--to",
            &zc,
            "--steps",
            "1",
        ]));
        assert_eq!(column(&t, "disparity_x_px"), [""]);
    }

    /// Lattice keys: errors name the key, `--set` reaches the lens types,
    /// and section-only commands refuse a lattice with a message.
    #[test]
    fn lattice_keys_and_refusals() {
        fails(
            &[
                "cameras",
                "--preset",
                "bishop-focused",
                "--set",
                "mla.rotation=0.1",
            ],
            2,
            &["mla.lattice", "two-dimensional"],
        );
        fails(
            &[
                "cameras",
                "--preset",
                "lytro-illum",
                "--set",
                "mla.rotation=1",
            ],
            2,
            &["mla.rotation", "π/4"],
        );
        fails(
            &[
                "cameras",
                "--preset",
                "raytrix-multifocus",
                "--set",
                "mla.types.3.focal_length=0.4",
            ],
            2,
            &["no lens type 3"],
        );
        let a = parse_csv(&ok(&[
            "focus",
            "--preset",
            "raytrix-multifocus",
            "--types",
            "--set",
            "mla.types.2.focal_length=0.45",
        ]));
        assert_eq!(column(&a, "focal_length_mm")[2], "0.45");
        // The axis of a lattice camera is `eca see` along a line (x, y, z).
        let line = ok(&[
            "axis",
            "--preset",
            "raytrix-multifocus",
            "--at",
            "1100,1200",
            "--x",
            "0.5",
            "--y=-0.25",
            "--lens-type",
            "1",
        ]);
        let points = ok(&[
            "see",
            "--preset",
            "raytrix-multifocus",
            "--at",
            "0.5,-0.25,1100;0.5,-0.25,1200",
            "--lens-type",
            "1",
        ]);
        let (line, points) = (parse_csv(&line), parse_csv(&points));
        assert_eq!(line.1.len(), 2);
        for name in &line.0 {
            assert_eq!(column(&line, name), column(&points, name), "{name}");
        }
        assert!(!line.0.iter().any(|c| c == "camera_list"));
        assert!(num(column(&line, "cameras_seeing")[0]) > 0.0);
        fails(
            &["axis", "--preset", "raytrix-multifocus", "--at", "1000,inf"],
            2,
            &["--at inf", "finite depths"],
        );
        fails(
            &[
                "axis",
                "--preset",
                "bishop-focused",
                "--at",
                "1000",
                "--y",
                "1",
            ],
            2,
            &["--y and --lens-type need a two-dimensional lattice"],
        );
        fails(
            &["elements", "--preset", "raytrix-multifocus"],
            2,
            &["two-dimensional lattice"],
        );
        let seen = parse_csv(&ok(&[
            "see",
            "--preset",
            "raytrix-multifocus",
            "--at",
            "0,0,1100;0,0,1200",
            "--columns",
            "z_mm,cameras_seeing,baseline_mm,camera_list",
        ]));
        let n: Vec<f64> = column(&seen, "cameras_seeing")
            .iter()
            .map(|v| num(v))
            .collect();
        assert!(n[0] > 1.0 && n[1] > n[0], "{n:?}");
        let listed = column(&seen, "camera_list")[0].split(';').count();
        assert_eq!(listed as f64, n[0]);
        fails(
            &["see", "--preset", "bishop-focused", "--at", "0,0,500"],
            2,
            &["two-dimensional"],
        );
        fails(
            &["see", "--preset", "raytrix-multifocus", "--at", "0,0"],
            2,
            &["X,Y,Z"],
        );
        let p = parse_csv(&ok(&["planes", "--preset", "raytrix-multifocus"]));
        assert_eq!(column(&p, "plane")[..3], ["pw:0", "qw:0", "front_focal:0"]);
    }
}

/// The cameras seeing a 3D point: the pruned search equals the brute-force
/// test of every camera; the baseline is the largest distance between
/// their centres; a point on the axis far away is seen by many lenses.
#[test]
fn cameras_seeing_a_point_in_3d() {
    let mut base = table_i_2d(900, 780, 60, 60);
    base.mla.lattice = LatticeKind::Hexagonal;
    base.mla.rotation = 0.02;
    base.mla.types = vec![LensTypeSpec {
        focal_length: 0.32,
        aperture_diameter: None,
    }];
    let mut mic = base.clone();
    mic.eca.pairing = eca_core::options::Pairing::MicroImageCentre;
    mic.main_lens.as_mut().unwrap().exit_pupil_position = Some(60.0);
    for s in [base, mic] {
        let eca = build(s);
        let cams: Vec<_> = eca.cameras().collect();
        // Points in front of and beyond the front focal plane (z = 180), at
        // it, inside the focal length (a virtual image) and off the axis.
        for p in [
            (0.0, 0.0, 1000.0),
            (3.0, -2.0, 700.0),
            (10.0, 5.0, 2000.0),
            (0.0, 0.0, 540.0),
            (-1.0, 0.5, 180.0),
            (0.3, -0.2, 179.0),
            (0.3, 0.4, 181.0),
            (0.1, 0.1, 150.0),
            (25.0, -20.0, 5000.0),
        ] {
            for t in [None, Some(1u8)] {
                let got = eca.sight(p, t);
                let want: Vec<u64> = cams
                    .iter()
                    .filter(|c| t.is_none_or(|t| t == c.lens_type) && eca.sees(c, p))
                    .map(|c| c.index)
                    .collect();
                assert_eq!(got.cameras, want, "point {p:?}, type {t:?}");
                if want.len() >= 2 {
                    let cs: Vec<(f64, f64)> = cams
                        .iter()
                        .filter(|c| want.contains(&c.index))
                        .map(|c| c.centre().0)
                        .collect();
                    let mut best = 0.0f64;
                    for a in &cs {
                        for b in &cs {
                            best = best.max(((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt());
                        }
                    }
                    let b = got.baseline.unwrap().finite().unwrap();
                    assert!((b - best).abs() <= 1e-9 * best, "{b} vs {best}");
                }
            }
        }
        assert!(eca.sight((0.0, 0.0, 1000.0), None).cameras.len() > 10);
    }
}

/// A per-lens camera of a hexagonal lattice sees a point exactly when the
/// point's projection falls in one of its paired pixels' exact images: the
/// field of view is the polygonal cone of the paired pixels, not their
/// bounding box. Points are spread over (and a little beyond) each
/// camera's bounding box at three depths, so that the box's corners (which
/// a hexagonal cell leaves out) are covered.
#[test]
fn per_lens_field_of_view_is_the_paired_pixels_polygon() {
    let mut s = table_i_2d(240, 200, 16, 16);
    s.mla.lattice = LatticeKind::Hexagonal;
    s.mla.shift = 0.004;
    let spec = s.clone();
    let eca = build(s);
    let l = eca.lattice();
    let exact = ExactLattice::of(l);
    let m = spec.main_lens.as_ref().unwrap();
    let main = (
        q(m.focal_length),
        q(m.position),
        q(m.principal_plane_separation),
    );
    let (b, fp, ds) = (
        q(spec.mla.sensor_distance),
        q(spec.mla.focal_length),
        q(spec.sensor.pixel_pitch),
    );
    let half = &ds / qi(2);
    let edge = |v: i64, ns: i64| &ds * qr(2 * v - ns + 1, 2);
    let (mut inside, mut outside_box, mut cut_corners) = (0, 0, 0);
    for k in [73u64, 136, 200] {
        let Some(cam) = eca.camera(k as usize) else {
            continue;
        };
        let id = cam.lens.unwrap();
        let (cx, cy) = exact.lens_centre(id.i, id.j);
        // The exact images of every paired pixel: (x range, y range) on Q_W.
        // Only pixels within a pitch of the lens centre can be its own.
        let c = l.lens_centre(id);
        let reach = spec.mla.pitch / spec.sensor.pixel_pitch + 2.0;
        let (ca, cb) = (
            c.0 / spec.sensor.pixel_pitch + 119.5,
            c.1 / spec.sensor.pixel_pitch + 99.5,
        );
        let mut squares = Vec::new();
        for pb in ((cb - reach) as i64).max(0)..=((cb + reach) as i64).min(199) {
            for pa in ((ca - reach) as i64).max(0)..=((ca + reach) as i64).min(239) {
                if exact.lens_of_pixel(pa, pb) != Some(id) {
                    continue;
                }
                let vx = lens_view(
                    &main,
                    &fp,
                    &b,
                    &cx,
                    &(edge(pa, 240) - &half),
                    &(edge(pa, 240) + &half),
                );
                let vy = lens_view(
                    &main,
                    &fp,
                    &b,
                    &cy,
                    &(edge(pb, 200) - &half),
                    &(edge(pb, 200) + &half),
                );
                squares.push((vx, vy));
            }
        }
        assert_eq!(squares.len() as u64, cam.pixels);
        let (ex, ey) = (&squares[0].0, &squares[0].1);
        let (czx, czs) = (ex.centre.plane_z().unwrap(), ex.sensor_z.clone().unwrap());
        for z in [450.0, 2500.0] {
            let zq = q(z);
            // Back-project sensor values at depth z through the centre.
            let back = |c: &Q, v: f64| -> f64 {
                let t = (&zq - &czx) / (&czs - &czx);
                to_f64(&(c + (q(v) - c) * t))
            };
            let (ox, oy) = (ex.centre.on_plane(), ey.centre.on_plane());
            let n = 23;
            for i in 0..n {
                for j in 0..n {
                    let fx = -0.1 + 1.2 * (i as f64 + 0.37) / n as f64;
                    let fy = -0.1 + 1.2 * (j as f64 + 0.61) / n as f64;
                    let sx = cam.x.sensor.min + fx * (cam.x.sensor.max - cam.x.sensor.min);
                    let sy = cam.y.sensor.min + fy * (cam.y.sensor.max - cam.y.sensor.min);
                    let p = (back(&ox, sx), back(&oy, sy), z);
                    // Exact projection of the (rounded) point.
                    let t = (&czs - &czx) / (q(p.2) - &czx);
                    let px = &ox + (q(p.0) - &ox) * &t;
                    let py = &oy + (q(p.1) - &oy) * &t;
                    let within = |r: &(Q, Q), v: &Q| {
                        let (lo, hi) = if r.0 < r.1 {
                            (&r.0, &r.1)
                        } else {
                            (&r.1, &r.0)
                        };
                        lo <= v && v <= hi
                    };
                    let want = squares
                        .iter()
                        .any(|(vx, vy)| within(&vx.sensor, &px) && within(&vy.sensor, &py));
                    assert_eq!(eca.sees(&cam, p), want, "lens {id:?}, point {p:?}");
                    let in_box = (0.0..=1.0).contains(&fx) && (0.0..=1.0).contains(&fy);
                    match (want, in_box) {
                        (true, _) => inside += 1,
                        (false, true) => cut_corners += 1,
                        (false, false) => outside_box += 1,
                    }
                }
            }
        }
    }
    // The polygon, not the box: points inside the box but outside every
    // paired pixel exist and are refused.
    assert!(
        inside > 500 && cut_corners > 50 && outside_box > 50,
        "{inside} {cut_corners} {outside_box}"
    );
}

/// On a rectangular, unrotated lattice the 3D field is the separable one:
/// the cameras that see `(x, y, z)` are the x-section cameras that see
/// `(x, z)` times the y-section ones that see `(y, z)`, the transversal
/// accuracy along each axis is that section's, and the longitudinal one the
/// better of the two sections'.
#[test]
fn lattice_field_is_the_sections_field_on_a_separable_grid() {
    use eca_core::field::{Field, ObjectPoint, Quantities, lattice_point};
    let mut spec = table_i_2d(600, 450, 40, 30);
    spec.mla.shift = 0.0123;
    spec.sensor.pixel_pitch_y = Some(0.0081);
    spec.mla.pitch_y = Some(0.117);
    let camera = spec.validate().unwrap();
    let (ex, ey) = (Eca::new(&camera), Eca::new(&camera.y_camera().unwrap()));
    let (fx, fy) = (Field::new(&ex), Field::new(&ey));
    let mut lat = spec.clone();
    lat.mla.type_tile = vec![vec![0]];
    let eca = build(lat);
    let close = |a: Option<eca_core::ExtReal>, b: Option<eca_core::ExtReal>| match (a, b) {
        (Some(a), Some(b)) => {
            let (a, b) = (a.to_f64(), b.to_f64());
            a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
        }
        (a, b) => a == b,
    };
    let mut compared = 0;
    for z in [420.0, 600.0, 900.0, 3000.0] {
        for (x, y) in [(0.0, 0.0), (1.3, -0.7), (-4.0, 2.5), (7.5, 6.0)] {
            let p = lattice_point(&eca, (x, y, z), None);
            let sx = fx.query(ObjectPoint::Finite { x, z }, Quantities::ALL);
            let sy = fy.query(ObjectPoint::Finite { x: y, z }, Quantities::ALL);
            assert_eq!(
                p.cameras_seeing,
                (sx.cameras_seeing * sy.cameras_seeing) as usize,
                "({x}, {y}, {z})"
            );
            if p.cameras_seeing < 2 || sx.cameras_seeing < 2 || sy.cameras_seeing < 2 {
                continue;
            }
            assert!(
                close(p.trans_accuracy_x, sx.trans_accuracy),
                "({x}, {y}, {z}) x"
            );
            assert!(
                close(p.trans_accuracy_y, sy.trans_accuracy),
                "({x}, {y}, {z}) y"
            );
            let best = if sx.long_accuracy.unwrap().to_f64() <= sy.long_accuracy.unwrap().to_f64() {
                sx.long_accuracy
            } else {
                sy.long_accuracy
            };
            assert!(close(p.long_accuracy, best), "({x}, {y}, {z}) long");
            assert_eq!(p.in_dof, sx.in_dof);
            assert!(
                close(
                    p.baseline_theory,
                    diagonal(sx.baseline_theory, sy.baseline_theory)
                ),
                "({x}, {y}, {z}) theoretical baseline {:?} vs {:?}, {:?}",
                p.baseline_theory,
                sx.baseline_theory,
                sy.baseline_theory
            );
            compared += 1;
        }
    }
    assert!(compared >= 8, "{compared}");
    // The afocal sub-aperture cameras' family too, and the planes where
    // the theoretical baseline is 0 and infinite.
    // Lens array and sensor of one extent (the section family spans the
    // whole array, the lattice's the lenses over the sensor), integer
    // pixels per lens on both axes.
    let mut afo = spec.clone();
    afo.mla.sensor_distance = afo.mla.focal_length;
    afo.mla.shift = 0.0;
    afo.sensor.pixel_pitch_y = None;
    afo.mla.pitch_y = None;
    let camera = afo.validate().unwrap();
    let (ex, ey) = (Eca::new(&camera), Eca::new(&camera.y_camera().unwrap()));
    assert_eq!(ex.kind(), eca_core::EcaKind::AfocalQw);
    let (fx, fy) = (Field::new(&ex), Field::new(&ey));
    afo.mla.type_tile = vec![vec![0]];
    let lat = build(afo);
    assert_eq!(lat.mode(), LatticeMode::SubAperture);
    for z in [300.0, 700.0, 2500.0] {
        let p = lattice_point(&lat, (1.0, -2.0, z), None);
        let sx = fx.query(ObjectPoint::Finite { x: 1.0, z }, Quantities::ALL);
        let sy = fy.query(ObjectPoint::Finite { x: -2.0, z }, Quantities::ALL);
        assert!(
            close(
                p.baseline_theory,
                diagonal(sx.baseline_theory, sy.baseline_theory)
            ),
            "afocal z = {z}: {:?} vs {:?}, {:?}",
            p.baseline_theory,
            sx.baseline_theory,
            sy.baseline_theory
        );
    }
    let focused = lattice_point(&eca, (0.0, 0.0, 180.0), None);
    assert_eq!(
        focused.baseline_theory,
        Some(eca_core::ExtReal::PosInfinity)
    );
}

/// `√(a² + b²)` of two section baselines (infinite if either is).
fn diagonal(
    a: Option<eca_core::ExtReal>,
    b: Option<eca_core::ExtReal>,
) -> Option<eca_core::ExtReal> {
    let (a, b) = (a?.to_f64(), b?.to_f64());
    let d = a.hypot(b);
    Some(if d.is_finite() {
        eca_core::ExtReal::Finite(d)
    } else {
        eca_core::ExtReal::PosInfinity
    })
}

/// The pruned search on the multi-focus preset (a Keplerian array whose
/// cameras' fields barely overlap near the main lens's image of the array)
/// finds exactly the cameras that testing every camera finds.
#[test]
fn pruned_sight_on_the_multi_focus_preset() {
    let (d, _) = eca_io::config::load_preset("raytrix-multifocus").expect("preset");
    let eca = match d
        .validate()
        .expect("valid")
        .build(ElementBudget::DEFAULT)
        .expect("built")
    {
        AnyEca::Lattice(l) => l,
        _ => panic!("a lattice"),
    };
    let cams: Vec<_> = eca.cameras().collect();
    for p in [
        (0.0, 0.0, 950.0),
        (0.0, 0.0, 1000.0),
        (0.4, -0.3, 1100.0),
        (1.0, 2.0, 3000.0),
        (-3.0, 1.0, 800.0),
    ] {
        let want: Vec<u64> = cams
            .iter()
            .filter(|c| eca.sees(c, p))
            .map(|c| c.index)
            .collect();
        assert_eq!(eca.sight(p, None).cameras, want, "{p:?}");
    }
}

/// Every paired pixel maps to the camera that owns it: per lens, the lens's
/// camera; sub-aperture, the offset camera whose pixel under that lens it is
/// (the explorer's lattice view picks cameras this way).
#[test]
fn each_pixel_maps_to_the_camera_that_owns_it() {
    for name in ["raytrix-multifocus", "lytro-illum"] {
        let (desc, _) = eca_io::config::load_preset(name).expect("preset");
        let eca_io::config::Description::MicroLens(spec) = desc else {
            panic!("{name}: a micro-lens camera");
        };
        let eca = build(spec);
        let lat = eca.lattice();
        let (na, nr) = lat.lenses();
        let (mut checked, mut unowned) = (0, 0);
        for (i, j) in [
            (0, 0),
            (na as i64 / 2, nr as i64 / 2),
            (7, 3),
            (na as i64 - 1, nr as i64 - 2),
        ] {
            let id = LensId { i, j };
            let mut rows = 0;
            eca.for_each_paired_row(id, |b, lo, hi| {
                rows += 1;
                for a in lo..=hi {
                    let k = eca.camera_of_pixel(a as u32, b as u32);
                    match eca.mode() {
                        LatticeMode::PerLens => assert_eq!(k, lat.index_of(id), "{name}"),
                        LatticeMode::SubAperture => match k {
                            Some(k) => {
                                assert!(eca.camera(k as usize).is_some(), "{name}: slot {k}");
                                assert_eq!(eca.pixel_of_offset(k, id), Some((a, b)), "{name}");
                                checked += 1;
                            }
                            // An offset outside the reference lens's cell.
                            None => unowned += 1,
                        },
                    }
                    if eca.mode() == LatticeMode::PerLens {
                        checked += 1;
                    }
                }
            });
            // The micro-image of a lens lies near it (the exit pupil is far
            // in front of the array compared with b).
            let ((mx, my), d) = eca.micro_image(id);
            let c = lat.lens_centre(id);
            assert!((mx - c.0).abs() < lat.pitch() && (my - c.1).abs() < lat.pitch());
            assert!(
                d > 0.0 && d < 2.0 * lat.pitch(),
                "{name}: micro-image {d} mm"
            );
            assert!(rows > 0 || i == 0, "{name}: lens {i},{j} has pixels");
        }
        assert!(checked > 100, "{name}: {checked} pixels");
        // Few paired pixels lie at offsets the reference lens does not have.
        assert!(unowned * 10 < checked, "{name}: {unowned} of {checked}");
        let s = lat.sensor();
        assert_eq!(eca.camera_of_pixel(s.pixels.0, 0), None);
    }
}

/// Sections: a row of `bishop-focused-2d` (the Table I camera on a
/// rectangular lattice, rows along x) seen in its x views is the Table I
/// section ECA, camera by camera, and so are its phase-space elements; a
/// column of it seen in its y views is the same again (the square pixels and
/// lattice). Rows of hexagonal and multi-focus lattices hold their lenses in
/// order, each with its own type; a row of sub-aperture offsets holds the
/// offsets of that row.
#[test]
fn sections_are_rows_and_columns_in_their_views() {
    use eca_core::lattice_eca::Section;
    let load = |name: &str| {
        let (desc, _) = eca_io::config::load_preset(name).expect("preset");
        let eca_io::config::Description::MicroLens(spec) = desc else {
            panic!("{name}: a micro-lens camera");
        };
        spec
    };
    let two_d = build(load("bishop-focused-2d"));
    let one_d = Eca::new(&load("bishop-focused").validate().unwrap());
    for section in [Section::Row(0), Section::Row(136), Section::Column(200)] {
        let axis = two_d.section_axis(section);
        assert_eq!(axis, usize::from(matches!(section, Section::Column(_))));
        let cams = two_d.section(section);
        assert_eq!(cams.len(), one_d.len(), "{section:?}");
        for (k, c) in cams.iter().enumerate() {
            assert_eq!(c.view, *c.camera.view(axis), "{section:?} {k}");
            let (view, want) = (&c.view, one_d.camera(k).unwrap());
            let close = |a: f64, b: f64| a == b || ulps(a, b) <= 4;
            assert!(
                close(view.centre.on_plane(), want.centre.on_plane()),
                "{section:?} {k}"
            );
            assert_eq!(view.centre.plane(), want.centre.plane(), "{section:?} {k}");
            assert!(close(view.sensor.min, want.sensor.min), "{section:?} {k}");
            assert!(close(view.sensor.max, want.sensor.max), "{section:?} {k}");
            assert_eq!(view.sensor.pixels, want.sensor.pixels, "{section:?} {k}");
            assert!(
                close(view.view_direction, want.view_direction),
                "{section:?} {k}"
            );
            let mine: Vec<_> = eca_core::elements::camera_elements(view).collect();
            let theirs: Vec<_> = one_d
                .camera_elements(k)
                .map(|(t, v)| one_d.element_of(t, v))
                .collect();
            assert_eq!(mine.len(), theirs.len());
            for (a, b) in mine.iter().zip(&theirs) {
                assert!(a.pixel_edges[0].same_point(&b.pixel_edges[0], 1e-12));
                assert!(a.dmu_edges[1].same_point(&b.dmu_edges[1], 1e-12));
            }
        }
    }
    // A multi-focus hexagonal row: its lenses in order, types interleaved.
    let raytrix = build(load("raytrix-multifocus"));
    let row = raytrix.section(Section::Row(40));
    assert!(row.len() > 50);
    assert!(row.iter().all(|c| c.camera.lens.unwrap().j == 40));
    assert!(
        row.windows(2)
            .all(|w| w[0].camera.lens.unwrap().i < w[1].camera.lens.unwrap().i)
    );
    let types: std::collections::BTreeSet<u8> = row.iter().map(|c| c.camera.lens_type).collect();
    assert_eq!(
        types.len(),
        3,
        "a row of the multi-focus array holds all three types"
    );
    let (r, c) = raytrix.sections_of(&row[3].camera);
    assert_eq!(r, Section::Row(40));
    assert_eq!(c, Section::Column(row[3].camera.lens.unwrap().i));
    // Moving the main lens keeps the section's sensor side: its cameras
    // from the layout are those of the section, bit for bit.
    let mut moved = load("raytrix-multifocus");
    moved.main_lens.as_mut().unwrap().position += 7.5;
    let moved = build(moved);
    let layout = raytrix.section_layout(Section::Row(40));
    assert_eq!(
        moved.section_cameras(&layout),
        moved.section(Section::Row(40))
    );
    assert_ne!(moved.section_cameras(&layout), row);
    // A layout of another sensor side is paired again.
    let mut other = load("raytrix-multifocus");
    other.mla.pitch *= 1.01;
    let other = build(other);
    assert_eq!(
        other.section_cameras(&layout),
        other.section(Section::Row(40))
    );
    // Sub-aperture: a row of offsets.
    let illum = build(load("lytro-illum"));
    assert_eq!(illum.mode(), LatticeMode::SubAperture);
    let offsets = illum.section(Section::Row(0));
    assert!(offsets.len() >= 10);
    assert!(offsets.iter().all(|c| c.camera.offset.unwrap().1 == 0));
    assert!(illum.section(Section::Row(10_000)).is_empty());
}

/// A cut's cameras are the projections of the two-dimensional cameras onto
/// its direction: against the exact projection by the binary direction
/// `(u_x, u_y)` the core reports (the lens centre `u·c` and the extent of
/// the paired pixels' projected squares, imaged in rational arithmetic),
/// each view's centre, virtual sensor, view direction and angle of view on
/// hexagonal multi-focus and rotated rectangular lattices, along a
/// diagonal, the 60° line and a steep step.
#[test]
fn cuts_are_exact_projections_of_the_cameras() {
    use eca_core::lattice_eca::{Cut, Section};
    use eca_tests::exact::rational::abs;
    let mut hex = table_i_2d(600, 520, 40, 40);
    hex.mla.lattice = LatticeKind::Hexagonal;
    hex.mla.shift = 0.004;
    hex.mla.shift_y = -0.0025;
    hex.mla.types = vec![
        LensTypeSpec {
            focal_length: 0.33,
            aperture_diameter: None,
        },
        LensTypeSpec {
            focal_length: 0.31,
            aperture_diameter: None,
        },
    ];
    let mut rotated = table_i_2d(600, 520, 40, 36);
    rotated.mla.rotation = 0.01;
    rotated.sensor.pixel_pitch_y = Some(0.0081);
    let mut worst = 0u64;
    let mut checked = 0;
    for spec in [hex, rotated] {
        let eca = build(spec.clone());
        let l = eca.lattice();
        let exact = ExactLattice::of(l);
        let m = spec.main_lens.as_ref().unwrap();
        let main = (
            q(m.focal_length),
            q(m.position),
            q(m.principal_plane_separation),
        );
        let b = q(spec.mla.sensor_distance);
        let (dx, dy) = (
            q(spec.sensor.pixel_pitch),
            q(spec.sensor.pixel_pitch_y.unwrap_or(spec.sensor.pixel_pitch)),
        );
        let (nx, ny) = (spec.sensor.pixels, spec.sensor.pixels_y.unwrap());
        for step in [(1, 1), (0, 1), (1, -3)] {
            let section = Section::Cut(Cut::new((20, 19), step).unwrap());
            let (ux, uy) = eca.section_direction(section);
            assert!(((ux * ux + uy * uy) - 1.0).abs() < 1e-15);
            let (qx, qy) = (q(ux), q(uy));
            let half = (abs(&qx) * &dx + abs(&qy) * &dy) / qi(2);
            let cams = eca.section(section);
            assert!(cams.len() >= 8, "{step:?}: {} cameras", cams.len());
            for c in &cams {
                let id = c.camera.lens.unwrap();
                let fp = q(eca.type_focal_length(c.camera.lens_type).unwrap());
                // A rotated lattice's centres are the rotation rounded to
                // f64 (`Lattice::rotation_cos_sin`).
                let (cx, cy) = if l.is_exact() {
                    exact.lens_centre(id.i, id.j)
                } else {
                    let c = l.lens_centre(id);
                    (q(c.0), q(c.1))
                };
                let x_t = &qx * &cx + &qy * &cy;
                // The paired pixels' squares projected onto the direction.
                let (mut lo, mut hi): (Option<Q>, Option<Q>) = (None, None);
                eca.for_each_paired_row(id, |pb, a0, a1| {
                    for pa in [a0, a1] {
                        let px = &dx * qr(2 * pa - nx + 1, 2);
                        let py = &dy * qr(2 * pb - ny + 1, 2);
                        let p = &qx * px + &qy * py;
                        let (l0, h0) = (&p - &half, &p + &half);
                        lo = Some(lo.take().map_or(l0.clone(), |v| v.min(l0)));
                        hi = Some(hi.take().map_or(h0.clone(), |v| v.max(h0)));
                    }
                });
                let e = lens_view(&main, &fp, &b, &x_t, &lo.unwrap(), &hi.unwrap());
                let what = format!("{step:?} {id:?}");
                let v = &c.view;
                let (smin, smax) = if e.sensor.0 < e.sensor.1 {
                    (&e.sensor.0, &e.sensor.1)
                } else {
                    (&e.sensor.1, &e.sensor.0)
                };
                let (s0, s1) = &e.edge_slopes;
                let aov =
                    to_f64(&abs(&(s1 - s0))).atan2(to_f64(&(Q::from_integer(1.into()) + s0 * s1)));
                for (name, got, want) in [
                    ("centre", v.centre.on_plane(), to_f64(&e.centre.on_plane())),
                    ("sensor min", v.sensor.min, to_f64(smin)),
                    ("sensor max", v.sensor.max, to_f64(smax)),
                    (
                        "view direction",
                        v.view_direction,
                        to_f64(e.view_slope.as_ref().unwrap()).atan(),
                    ),
                    ("angle of view", v.angle_of_view, aov),
                ] {
                    let u = ulps(got, want);
                    worst = worst.max(u);
                    assert!(u <= CF_MAX_ULPS, "{what} {name}: {got} vs {want}: {u} ulps");
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 60, "{checked} cameras checked");
    eprintln!("cut views: at most {worst} ulps from the exact projection");
}

/// A cut along a row is that row, and along a column of a rectangular
/// lattice that column, bit for bit (cameras, views and elements), per lens
/// and for sub-aperture offsets; a cut's lenses are the lattice line's, in
/// order, one lattice vector apart; its elements are its paired pixels'
/// distinct projections, inside its virtual sensor.
#[test]
fn cuts_along_the_axes_are_the_rows_and_columns() {
    use eca_core::lattice_eca::{Cut, Section};
    let load = |name: &str| {
        let (desc, _) = eca_io::config::load_preset(name).expect("preset");
        let eca_io::config::Description::MicroLens(spec) = desc else {
            panic!("{name}: a micro-lens camera");
        };
        build(spec)
    };
    let cut = |through, step| Section::Cut(Cut::new(through, step).unwrap());
    // A point's value on its plane (x, or the slope at infinity).
    let on_plane = |p: &eca_core::HPoint| {
        p.to_cartesian()
            .map_or_else(|| p.slope().expect("a point or a direction"), |c| c.0)
    };
    let rect = load("bishop-focused-2d");
    let raytrix = load("raytrix-multifocus");
    let illum = load("lytro-illum");
    // Rows along y: a row is seen along y, a column along x.
    let mut s = table_i_2d(480, 400, 40, 40);
    s.mla.rows = Some(RowAxis::Y);
    s.mla.lattice = LatticeKind::Hexagonal;
    let rows_y = build(s);
    for (eca, along, across) in [
        (&rows_y, cut((5, 20), (1, 0)), Section::Row(20)),
        (&rect, cut((17, 136), (1, 0)), Section::Row(136)),
        (&rect, cut((200, 5), (0, 1)), Section::Column(200)),
        (&raytrix, cut((3, 40), (1, 0)), Section::Row(40)),
        (&illum, cut((2, -1), (1, 0)), Section::Row(-1)),
        (&illum, cut((3, 4), (0, 1)), Section::Column(3)),
    ] {
        let (a, b) = (eca.section(along), eca.section(across));
        assert!(a.len() > 5, "{along:?}");
        assert_eq!(a.len(), b.len(), "{along:?}");
        assert_eq!(eca.section_direction(along), eca.section_direction(across));
        assert_eq!(eca.section_grids(along), eca.section_grids(across));
        let (la, lb) = (eca.section_layout(along), eca.section_layout(across));
        for (p, q) in a.iter().zip(&b) {
            assert_eq!(p.camera, q.camera, "{along:?}");
            assert_eq!(p.view, q.view, "{along:?} camera {}", p.camera.index);
            let one = |layout, c: &eca_core::lattice_eca::SectionCamera| {
                eca.section_elements(layout, std::slice::from_ref(c), usize::MAX)
                    .cameras
                    .remove(0)
            };
            let (ea, eb) = (one(&la, p), one(&lb, q));
            if eca.mode() == LatticeMode::PerLens {
                assert_eq!(ea.len(), eb.len(), "{along:?}");
                for (x, y) in ea.iter().zip(&eb) {
                    for (u, v) in x
                        .pixel_edges
                        .iter()
                        .chain(&x.dmu_edges)
                        .zip(y.pixel_edges.iter().chain(&y.dmu_edges))
                    {
                        assert!(u.same_point(v, 1e-12), "{along:?}: {u:?} vs {v:?}");
                    }
                }
            } else {
                // One element spanning the sub-aperture camera's view.
                assert_eq!(ea.len(), 1);
            }
        }
    }
    // A diagonal of the rectangular lattice and the 60° line of the
    // hexagonal one: the lattice line's lenses, one lattice vector apart.
    for (eca, through, step) in [
        (&rect, (100, 90), (1, 1)),
        (&raytrix, (30, 40), (0, 1)),
        (&raytrix, (30, 40), (1, -2)),
    ] {
        let section = cut(through, step);
        let l = eca.lattice();
        let cams = eca.section(section);
        assert!(cams.len() > 20, "{step:?}: {}", cams.len());
        let (a0, b0) = l.lattice_coordinates(l.lens_id(through.0, through.1));
        let v = l.lattice_vector(step.0, step.1);
        let u = eca.section_direction(section);
        for w in cams.windows(2) {
            let (p, q) = (w[0].camera.lens.unwrap(), w[1].camera.lens.unwrap());
            let (pa, pb) = l.lattice_coordinates(p);
            assert_eq!(
                ((pa - a0) * step.1 - (pb - b0) * step.0),
                0,
                "{p:?} is on the line"
            );
            let (cp, cq) = (l.lens_centre(p), l.lens_centre(q));
            let d = (cq.0 - cp.0, cq.1 - cp.1);
            assert!(
                (d.0 - v.0).abs() < 1e-12 && (d.1 - v.1).abs() < 1e-12,
                "{p:?} → {q:?}"
            );
            assert!(d.0 * u.0 + d.1 * u.1 > 0.0, "in order along the direction");
        }
        let layout = eca.section_layout(section);
        for c in cams.iter().step_by(7) {
            let id = c.camera.lens.unwrap();
            let mut pixels = Vec::new();
            eca.for_each_paired_row(id, |b, lo, hi| {
                for a in lo..=hi {
                    pixels.push((a, b));
                }
            });
            let all = eca.section_elements(&layout, std::slice::from_ref(c), usize::MAX);
            let elements = all.cameras[0].clone();
            assert_eq!(all.counts, vec![elements.len()]);
            // On the square lattice's diagonal, pixels with the same a + b
            // project to one place: one element each.
            if step == (1, 1) && eca.lattice().kind() == LatticeKind::Rectangular {
                let sums: std::collections::BTreeSet<i64> =
                    pixels.iter().map(|(a, b)| a + b).collect();
                assert_eq!(elements.len(), sums.len(), "{id:?}");
            }
            // Within a budget: every k-th element and the last.
            let n = elements.len();
            let budget = n.div_ceil(5);
            let some = eca.section_elements(&layout, std::slice::from_ref(c), budget);
            let stride = some.stride;
            assert_eq!(stride, n.div_ceil(budget));
            assert!(stride > 1, "{n} elements");
            let want: Vec<_> = elements
                .iter()
                .enumerate()
                .filter(|&(k, _)| k % stride == 0 || k + 1 == n)
                .map(|(_, e)| *e)
                .collect();
            assert_eq!(some.cameras[0], want);
            assert_eq!(some.index_of(0, want.len() - 1), n - 1);
            assert!(!elements.is_empty() && elements.len() <= pixels.len());
            let s = &c.view.sensor;
            let slack = 1e-9 * (s.max - s.min).abs();
            for e in &elements {
                for p in &e.pixel_edges {
                    let x = on_plane(p);
                    assert!(
                        x >= s.min - slack && x <= s.max + slack,
                        "{x} in [{}, {}]",
                        s.min,
                        s.max
                    );
                }
            }
            // The extreme elements reach the sensor's ends.
            let ends: Vec<f64> = elements
                .iter()
                .flat_map(|e| e.pixel_edges.iter().map(on_plane))
                .collect();
            let lo = ends.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = ends.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!((lo - s.min).abs() <= slack && (hi - s.max).abs() <= slack);
        }
    }
    // Past the array, and a sub-aperture diagonal.
    assert!(rect.section(cut((10_000, 0), (1, 1))).is_empty());
    assert_eq!(rect.section(cut((10_000, 10_000), (1, 1))).len(), 273);
    let diag = illum.section(cut((0, 0), (1, 1)));
    assert!(diag.len() >= 5);
    assert!(diag.iter().all(|c| {
        let (u, v) = c.camera.offset.unwrap();
        u == v
    }));
}
