//! Sub-aperture cameras grouped by offset from the micro-image centres
//! (docs/model.md, "Sub-aperture cameras"): against an exact-rational
//! reference built from the matrices alone, in one dimension (the general
//! path's pixel-offset grouping) and two (the lattice's closed forms), and
//! the spread where the offsets differ.

use eca_core::design::DesignEca;
use eca_core::existence::ExistenceIssue;
use eca_core::lattice_eca::{LatticeEca, LatticeMode};
use eca_core::model::{AnyEca, Description, ElementBudget};
use eca_core::options::{AfocalCentre, Pairing, RowAxis};
use eca_core::spec::CameraSpec;
use eca_core::{Position, VirtualCamera};
use eca_tests::exact::geometry::{HP, M3, line_slope};
use eca_tests::exact::rational::{Q, q, qi, to_f64, ulps};
use num_traits::{One, Zero};

/// An afocal camera whose micro-image pitch is exactly 13 pixels: pitch
/// 1/8 mm, b = f_p = 1/2 mm, exit pupil 32 mm in front of the array, so
/// `(E + b)/E = 65/64` and the micro-image pitch is `65/512 = 13 · 5/512`.
/// Every micro-image centre is a pixel centre.
fn exact_pitch(two_d: bool) -> CameraSpec {
    let mut s = CameraSpec::table_i_afocal();
    s.sensor.pixel_pitch = 5.0 / 512.0;
    s.sensor.pixels = 117;
    s.mla.pitch = 0.125;
    s.mla.lenses = 9;
    s.mla.focal_length = 0.5;
    s.mla.sensor_distance = 0.5;
    let m = s.main_lens.as_mut().unwrap();
    m.focal_length = 50.0;
    m.position = 80.0;
    m.principal_plane_separation = 3.0;
    m.exit_pupil_position = Some(32.0);
    m.diameter = 20.0;
    s.eca.pairing = Pairing::MicroImageCentre;
    s.eca.afocal_centre = AfocalCentre::Qw;
    if two_d {
        s.sensor.pixels_y = Some(117);
        s.mla.lenses_y = Some(9);
        // A lattice without anything beyond a rectangular grid but its row
        // axis: the two-dimensional engine.
        s.mla.rows = Some(RowAxis::X);
    }
    s
}

fn build(spec: CameraSpec) -> AnyEca {
    Description::MicroLens(spec)
        .validate()
        .expect("valid")
        .build(ElementBudget::DEFAULT)
        .expect("built")
}

/// Where the line through `a` and `b` crosses `z = z0` (exact).
fn cross_x(a: &HP, b: &HP, z0: &Q) -> Q {
    let alpha = &b.z - z0 * &b.w;
    let beta = -(&a.z - z0 * &a.w);
    (&alpha * &a.x + &beta * &b.x) / (&alpha * &a.w + &beta * &b.w)
}

/// The exact sub-aperture camera of offset `u` of one section.
struct Exact {
    centre: HP,
    view: Q,
    edges: (Q, Q),
    sensor: (Q, Q),
}

fn exact_camera(s: &CameraSpec, u: i64) -> Exact {
    let m = s.main_lens.as_ref().unwrap();
    let (f, h, l, e) = (
        q(m.focal_length),
        q(m.position),
        q(m.principal_plane_separation),
        q(m.exit_pupil_position.unwrap()),
    );
    let (ds, p, fp, b) = (
        q(s.sensor.pixel_pitch),
        q(s.mla.pitch),
        q(s.mla.focal_length),
        q(s.mla.sensor_distance),
    );
    let main = M3::lens(&f, &Q::zero(), &h, &l);
    let n_p = s.mla.lenses;
    let c_p = qi(n_p - 1) / qi(2);
    let lens_x = |k: i64| &p * (qi(k) - &c_p);
    // Every lens's chief ray at offset u crosses the exit-pupil plane at
    // one point.
    let mut crossing: Option<Q> = None;
    for k in 0..n_p {
        let x_t = lens_x(k);
        // Micro-image centre x_t (E + b)/E, in pixels from the sensor centre.
        let mic = &x_t * (&e + &b) / &e / &ds;
        assert!(mic.is_integer(), "micro-image centre on a pixel centre");
        let x_v = &ds * (mic + qi(u));
        let beam = M3::lens(&fp, &x_t, &Q::zero(), &Q::zero()).apply(&HP::at(x_v, -b.clone()));
        let x = cross_x(&HP::at(x_t.clone(), Q::zero()), &beam, &e);
        if let Some(c) = &crossing {
            assert_eq!(
                &x, c,
                "lens {k}: chief rays of one offset meet on the exit pupil"
            );
        }
        crossing = Some(x);
    }
    let centre = main.apply(&HP::at(crossing.unwrap(), e));
    let half = &p / qi(2);
    let at = |x: Q| main.apply(&HP::at(x, Q::zero()));
    let (lo, hi) = (at(lens_x(0) - &half), at(lens_x(n_p - 1) + &half));
    let mid = at((lens_x(0) + lens_x(n_p - 1)) / qi(2));
    Exact {
        view: line_slope(&centre, &mid).unwrap(),
        edges: (
            line_slope(&centre, &lo).unwrap(),
            line_slope(&centre, &hi).unwrap(),
        ),
        sensor: (lo.on_plane(), hi.on_plane()),
        centre,
    }
}

/// `atan2(|s1 - s0|, 1 + s0 s1)` of exact slopes, rounded once at the end.
fn angle(s: &(Q, Q)) -> f64 {
    let d = to_f64(&(&s.1 - &s.0)).abs();
    d.atan2(to_f64(&(Q::one() + &s.0 * &s.1)))
}

/// Relative error against an exact value (absolute below 1).
fn err(got: f64, exact: &Q) -> f64 {
    let e = to_f64(exact);
    (got - e).abs() / e.abs().max(1.0)
}

/// Checks one section view against the exact camera; returns the worst
/// relative error.
fn check(cam: &VirtualCamera, x: &Exact, what: &str) -> f64 {
    let (cx, cz) = match cam.centre {
        Position::Finite { x, z } => (x, z),
        Position::AtInfinity { .. } => panic!("{what}: centre at infinity"),
    };
    let errs = [
        err(cx, &x.centre.on_plane()),
        err(cz, &x.centre.plane_z().unwrap()),
        (cam.view_direction - to_f64(&x.view).atan()).abs(),
        (cam.angle_of_view - angle(&x.edges)).abs(),
        err(cam.sensor.min, &x.sensor.0.clone().min(x.sensor.1.clone())),
        err(cam.sensor.max, &x.sensor.0.clone().max(x.sensor.1.clone())),
    ];
    errs.into_iter().fold(0.0, f64::max)
}

/// The entrance pupil: the main lens's image of the exit-pupil centre.
fn entrance_pupil_z(s: &CameraSpec) -> Q {
    let m = s.main_lens.as_ref().unwrap();
    M3::lens(
        &q(m.focal_length),
        &Q::zero(),
        &q(m.position),
        &q(m.principal_plane_separation),
    )
    .apply(&HP::at(Q::zero(), q(m.exit_pupil_position.unwrap())))
    .plane_z()
    .unwrap()
}

#[test]
fn one_dimension_general_path_equals_the_exact_cameras() {
    let spec = exact_pitch(false);
    let AnyEca::Design(d) = build(spec.clone()) else {
        panic!("a pupil rule goes through the general path");
    };
    let d: DesignEca = d;
    assert!(d.existence().exact, "{:?}", d.existence());
    // 13 offsets, each seen through all 9 lenses.
    assert_eq!(d.cameras().len(), 13);
    let pupil = to_f64(&entrance_pupil_z(&spec));
    let mut worst = 0.0f64;
    for (k, dc) in d.cameras().iter().enumerate() {
        let u = k as i64 - 6;
        assert_eq!(dc.offset, Some(u));
        assert_eq!(dc.paired, 9);
        let x = exact_camera(&spec, u);
        worst = worst.max(check(&dc.camera, &x, &format!("offset {u}")));
        // On the entrance pupil, not on the front focal plane.
        let z = dc.camera.centre.plane().finite().unwrap();
        assert!((z - pupil).abs() <= 1e-12 * pupil.abs(), "{z} vs {pupil}");
        assert!(dc.centre_spread <= 1e-12 && dc.direction_spread <= 1e-12);
    }
    eprintln!("pixel-offset grouping, 1D general path: worst relative error {worst:e}");
    // Plain f64 matrices: a few ulps of the largest value involved.
    assert!(worst <= 1e-15, "worst relative error {worst:e}");
}

#[test]
fn two_dimensions_closed_forms_equal_the_exact_cameras() {
    let spec = exact_pitch(true);
    let AnyEca::Lattice(l) = build(spec.clone()) else {
        panic!("a lattice");
    };
    let l: LatticeEca = l;
    assert_eq!(l.mode(), LatticeMode::SubAperture);
    assert!(l.existence().exact, "{:?}", l.existence());
    let mut seen = 0;
    let mut worst_ulps = 0u64;
    for cam in l.cameras() {
        let (u, v) = cam.offset.unwrap();
        for (view, o) in [(&cam.x, u), (&cam.y, v)] {
            let x = exact_camera(&spec, o);
            let Position::Finite { x: cx, z: cz } = view.centre else {
                panic!("finite centre");
            };
            worst_ulps = worst_ulps
                .max(ulps(cx, to_f64(&x.centre.on_plane())))
                .max(ulps(cz, to_f64(&x.centre.plane_z().unwrap())))
                .max(ulps(view.view_direction, to_f64(&x.view).atan()))
                .max(ulps(
                    view.sensor.min,
                    to_f64(&x.sensor.0.clone().min(x.sensor.1.clone())),
                ))
                .max(ulps(
                    view.sensor.max,
                    to_f64(&x.sensor.0.clone().max(x.sensor.1.clone())),
                ));
            assert!(
                (view.angle_of_view - angle(&x.edges)).abs() <= 4.0 * f64::EPSILON,
                "offset ({u}, {v})"
            );
        }
        seen += 1;
    }
    // The micro-image cell of 13 × 13 pixels.
    assert_eq!(seen, 169);
    eprintln!("micro-image-centre sub-apertures, 2D closed forms: worst {worst_ulps} ulps");
    assert!(worst_ulps <= 2, "worst {worst_ulps} ulps");
}

/// A micro-image pitch that is not a whole number of pixels: the offsets
/// differ from lens to lens; both engines group by nearest offset and say
/// so, with a spread of at most half a pixel.
#[test]
fn unequal_offsets_are_reported_with_their_spread() {
    for two_d in [false, true] {
        let mut spec = exact_pitch(two_d);
        spec.sensor.pixel_pitch = 0.0097;
        let ds = spec.sensor.pixel_pitch;
        let pupil = to_f64(&entrance_pupil_z(&spec));
        match build(spec) {
            AnyEca::Design(d) => {
                let e = d.existence();
                assert!(!e.exact);
                let Some(ExistenceIssue::UnequalOffsets { spread }) = e.issue else {
                    panic!("{e:?}");
                };
                assert!(spread > 0.0 && spread <= ds, "{spread}");
                assert!(d.cameras().iter().any(|c| c.centre_spread > 0.0));
                for c in d.cameras() {
                    let z = c.camera.centre.plane().finite().unwrap();
                    assert!((z - pupil).abs() <= 1e-12 * pupil.abs());
                }
            }
            AnyEca::Lattice(l) => {
                assert!(!l.existence().exact);
                let s = l.spread().unwrap();
                assert!(!s.exact && s.offset.0 > 0.0 && s.offset.0 <= 0.5 * ds + 1e-15);
                for c in l.cameras() {
                    let z = c.x.centre.plane().finite().unwrap();
                    assert!((z - pupil).abs() <= 1e-12 * pupil.abs());
                }
            }
            _ => panic!("unexpected engine"),
        }
    }
}
