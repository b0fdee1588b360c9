//! General optical trains (issue 7): the design path against an independent
//! exact-rational reference (matrices over BigRational), the paper's
//! micro-lens ECA, and the facts each Fig. 3 design implies.

use eca_core::design::{DesignEca, DesignSpec, Pairing};
use eca_core::{CameraSpec, Eca};
use num_traits::{One, Signed, Zero};

use crate::exact::geometry::{HP, M3, line_slope};
use crate::exact::rational::{Q, q, qi, qr, to_f64};

fn preset(name: &str) -> DesignSpec {
    let path = format!(
        "{}/../assets/presets/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / (1.0 + a.abs().max(b.abs()))
}

/// The exact element list of the spec's x section: (centre, cell, focal,
/// mirror sign, mirror offset), independent of the core's construction.
fn exact_elements(s: &DesignSpec) -> Vec<(Q, Q, Option<Q>, Q, Q, Q)> {
    let d = &s.dmu;
    let f = d.focal_length.map(q);
    match d.kind {
        eca_core::design::DmuKind::Apertures => d
            .centres
            .iter()
            .map(|&c| {
                (
                    q(c),
                    q(d.aperture.unwrap()),
                    None,
                    Q::one(),
                    Q::zero(),
                    Q::zero(),
                )
            })
            .collect(),
        eca_core::design::DmuKind::LightPipe => {
            let w = q(d.pitch.unwrap());
            let half = d.count.unwrap() / 2;
            (-half..=half)
                .map(|k| {
                    let sign = if k.rem_euclid(2) == 0 {
                        Q::one()
                    } else {
                        -Q::one()
                    };
                    let off = qi(k) * &w;
                    (
                        &off + &sign * q(d.shift),
                        w.clone(),
                        f.clone(),
                        sign,
                        off,
                        Q::zero(),
                    )
                })
                .collect()
        }
        _ => {
            let n = d.count.unwrap();
            let p = q(d.pitch.unwrap());
            (0..n)
                .map(|t| {
                    let k = qi(t) - qr(n - 1, 2);
                    // A thin prism adds the slope -k·deviation (the core
                    // rounds that product once; exact here).
                    let dev = -(&k * q(d.deviation));
                    (
                        &p * k + q(d.shift),
                        p.clone(),
                        f.clone(),
                        Q::one(),
                        Q::zero(),
                        dev,
                    )
                })
                .collect()
        }
    }
}

fn optics(list: &[eca_core::design::OpticSpec]) -> Vec<M3> {
    list.iter()
        .map(|o| {
            M3::lens(
                &q(o.focal_length),
                &Q::zero(),
                &q(o.position),
                &q(o.principal_plane_separation),
            )
        })
        .collect()
}

fn through(ms: &[M3], p: &HP) -> HP {
    ms.iter().fold(p.clone(), |p, m| m.apply(&p))
}

/// x where the line through `a` and `b` crosses `z = z0`.
fn cross(a: &HP, b: &HP, z0: &Q) -> Option<Q> {
    let alpha = &b.z - z0 * &b.w;
    let beta = -(&a.z - z0 * &a.w);
    let w = &alpha * &a.w + &beta * &b.w;
    (!w.is_zero()).then(|| (&alpha * &a.x + &beta * &b.x) / w)
}

/// Checks the core's design ECA against the exact reference: pairing of
/// every pixel, every camera centre, virtual-sensor extent and view slope.
fn check_exact(spec: &DesignSpec, stride: usize) {
    let design = spec.validate().unwrap();
    let eca = DesignEca::new(&design);
    let els = exact_elements(spec);
    let relay = optics(&spec.relay);
    let main = optics(&spec.main);
    let zs = -q(spec.sensor.distance);
    let ds = q(spec.sensor.pixel_pitch);
    let n_s = spec.sensor.pixels;
    let px = |v: &Q| &ds * (v - qr(n_s - 1, 2));
    let mirror = |e: &(Q, Q, Option<Q>, Q, Q, Q)| {
        M3::rows([
            [e.3.clone(), Q::zero(), e.4.clone()],
            [Q::zero(), Q::one(), Q::zero()],
            [Q::zero(), Q::zero(), Q::one()],
        ])
    };
    // The element's lens, then its thin prism (a shear adding the slope
    // deviation e.5).
    let lens = |e: &(Q, Q, Option<Q>, Q, Q, Q)| {
        let l = match &e.2 {
            Some(f) => M3::lens(f, &e.0, &Q::zero(), &Q::zero()),
            None => M3::identity(),
        };
        M3::rows([
            [Q::one(), e.5.clone(), Q::zero()],
            [Q::zero(), Q::one(), Q::zero()],
            [Q::zero(), Q::zero(), Q::one()],
        ])
        .mul(&l)
    };
    let pupil = design.pupil();
    // Pairing, pixel by pixel, in exact arithmetic.
    let mut owner: Vec<Vec<u32>> = vec![Vec::new(); n_s as usize];
    for e in eca.elements() {
        owner[e.pixel as usize].push(e.element);
    }
    let half = qr(1, 2);
    for v in (0..n_s).step_by(stride) {
        let p = through(&relay, &HP::at(px(&qi(v)), zs.clone()));
        let mut cands: Vec<(Q, u32)> = Vec::new();
        for (i, e) in els.iter().enumerate() {
            let pm = mirror(e).apply(&p);
            let lo = &e.0 - &e.1 * &half;
            let hi = &e.0 + &e.1 * &half;
            let hit = match spec.eca.pairing {
                Pairing::All => Some(Q::zero()),
                Pairing::StraightBehind => {
                    let x = &pm.x / &pm.w;
                    (x >= lo && x < hi).then(|| (&x - &e.0).abs())
                }
                Pairing::MicroImageCentre => {
                    let c = HP::at(Q::zero(), q(pupil.unwrap().z));
                    cross(&pm, &c, &Q::zero())
                        .filter(|x| *x >= lo && *x < hi)
                        .map(|x| (&x - &e.0).abs())
                }
                Pairing::PupilProjection => {
                    let pu = pupil.unwrap();
                    let r = q(pu.diameter.unwrap()) * &half;
                    cross(&pm, &HP::at(e.0.clone(), Q::zero()), &q(pu.z))
                        .filter(|x| x.abs() <= r)
                        .map(|x| x.abs())
                }
            };
            if let Some(m) = hit {
                cands.push((m, i as u32));
            }
        }
        let expect: Vec<u32> = match spec.eca.pairing {
            Pairing::All => cands.iter().map(|c| c.1).collect(),
            _ => cands
                .iter()
                .min_by(|a, b| a.0.cmp(&b.0))
                .map(|c| c.1)
                .into_iter()
                .collect(),
        };
        assert_eq!(owner[v as usize], expect, "{}: pixel {v}", spec.name);
    }
    // Cameras.
    for c in eca.cameras() {
        let e = &els[c.element as usize];
        let centre = through(&main, &HP::at(e.0.clone(), Q::zero()));
        let mut full = relay.clone();
        full.push(mirror(e));
        full.push(lens(e));
        full.extend(main.iter().cloned());
        let (lo, hi) = (qi(c.pixels.0 as i64) - &half, qi(c.pixels.1 as i64) + &half);
        let mid = (qi(c.pixels.0 as i64) + qi(c.pixels.1 as i64)) * &half;
        let s_lo = through(&full, &HP::at(px(&lo), zs.clone()));
        let s_hi = through(&full, &HP::at(px(&hi), zs.clone()));
        let s_mid = through(&full, &HP::at(px(&mid), zs.clone()));
        let cam = &c.camera;
        assert!(
            rel(cam.centre.on_plane(), to_f64(&centre.on_plane())) < 1e-13,
            "{}",
            spec.name
        );
        let cz = centre
            .plane_z()
            .map(|z| to_f64(&z))
            .unwrap_or(f64::INFINITY);
        assert!(
            rel(cam.centre.plane().to_f64(), cz) < 1e-13,
            "{}",
            spec.name
        );
        let (a, b) = (to_f64(&s_lo.on_plane()), to_f64(&s_hi.on_plane()));
        assert!(
            rel(cam.sensor.min, a.min(b)) < 1e-12,
            "{} sensor min",
            spec.name
        );
        assert!(
            rel(cam.sensor.max, a.max(b)) < 1e-12,
            "{} sensor max",
            spec.name
        );
        let slope = to_f64(&line_slope(&centre, &s_mid).unwrap());
        assert!(
            rel(cam.view_direction.tan(), slope) < 1e-12,
            "{}: view slope {} vs {slope}",
            spec.name,
            cam.view_direction.tan()
        );
    }
}

#[test]
fn fig3_presets_match_the_exact_reference() {
    for name in [
        "camera-array",
        "programmable-aperture",
        "external-lens-array",
        "kaleidocamera",
    ] {
        check_exact(&preset(name), 1);
    }
}

#[test]
fn micro_lens_rules_match_the_exact_reference() {
    for pairing in [
        Pairing::StraightBehind,
        Pairing::MicroImageCentre,
        Pairing::PupilProjection,
    ] {
        let mut s = CameraSpec::table_i_focused();
        s.eca.pairing = pairing;
        s.main_lens.as_mut().unwrap().exit_pupil_position = Some(93.0);
        // Every 13th pixel (all 273 lenses each): BigRational is slow.
        check_exact(&DesignSpec::from_camera(&s), 13);
    }
}

/// The general path is the paper's ECA for micro-lens cameras (focused,
/// afocal P_W-centred, no main lens).
#[test]
fn micro_lens_cameras_through_the_general_path() {
    let mut afocal = CameraSpec::table_i_afocal();
    afocal.eca.afocal_centre = eca_core::spec::AfocalCentre::Pw;
    let mut bare = CameraSpec::table_i_focused();
    bare.main_lens = None;
    for spec in [CameraSpec::table_i_focused(), afocal, bare] {
        let core = Eca::new(&spec.validate().unwrap());
        let d = DesignEca::new(&DesignSpec::from_camera(&spec).validate().unwrap());
        assert_eq!(d.cameras().len(), core.len());
        for (a, b) in d.cameras().iter().zip(core.cameras()) {
            assert_eq!(a.camera.sensor.pixels, b.sensor.pixels);
            assert!(rel(a.camera.view_direction, b.view_direction) < 1e-11);
            assert!(rel(a.camera.angle_of_view, b.angle_of_view) < 1e-11);
        }
    }
}

/// Vignetting against an independent closed form: a ray from pixel x_v
/// through micro-lens point u (lens at x_t, focal f_p, sensor b behind)
/// reaches the exit pupil z = E at x = u + E((u - x_v)/b - (u - x_t)/f_p);
/// the transmitted part of the lens is where |x| <= D/2.
#[test]
fn vignetting_matches_the_closed_form() {
    let mut s = CameraSpec::table_i_focused();
    s.eca.vignetting = true;
    s.main_lens.as_mut().unwrap().diameter = 8.0;
    s.main_lens.as_mut().unwrap().exit_pupil_position = Some(90.0);
    let d = DesignEca::new(&DesignSpec::from_camera(&s).validate().unwrap());
    let (ds, dp, fp, b, e, r) = (q(0.009), q(0.135), q(0.35), q(0.42), q(90.0), q(4.0));
    let mut checked = 0;
    for el in d.elements().iter().step_by(11) {
        let xv = &ds * (qi(el.pixel as i64) - qr(4094, 2));
        let xt = &dp * (qi(el.element as i64) - qr(272, 2));
        let at = |u: &Q| u + &e * ((u - &xv) / &b - (u - &xt) / &fp);
        let (u0, u1) = (&xt - &dp / qi(2), &xt + &dp / qi(2));
        let (h0, h1) = (at(&u0), at(&u1));
        let dh = &h1 - &h0;
        let (mut t0, mut t1) = ((-&r - &h0) / &dh, (&r - &h0) / &dh);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        let t0 = t0.max(Q::zero());
        let t1 = t1.min(Q::one());
        let frac = to_f64(&(&t1 - &t0));
        assert!(
            (el.fraction - frac).abs() < 1e-12,
            "{} vs {frac}",
            el.fraction
        );
        checked += 1;
    }
    assert!(checked > 100);
    // Fully vignetted elements are gone: fewer elements than pixels.
    assert!((d.elements().len() as i64) < 4095);
}

/// No exact ECA: over-filled micro-images, and a Q_W-centred afocal camera
/// with a non-integer number of pixels per lens — reported, with the
/// per-element results still there.
#[test]
fn existence_is_reported() {
    let mut s = CameraSpec::table_i_focused();
    s.eca.pairing = Pairing::PupilProjection;
    let d = DesignEca::new(&DesignSpec::from_camera(&s).validate().unwrap());
    assert!(!d.existence().exact);
    assert!(d.existence().reason().contains("more than one DMU element"));
    assert_eq!(d.elements().len(), 4095);
    let mut a = CameraSpec::table_i_afocal();
    a.mla.pitch = 0.1377;
    let eca = Eca::new(&a.validate().unwrap());
    assert!(!eca.existence().exact);
    assert_eq!(eca.kind(), eca_core::EcaKind::AfocalPw);
    assert!(eca.len() > 200);
}

/// Two-dimensional grids: the y section is an ECA of its own with the same
/// planes; the grid has n_x × n_y cameras.
#[test]
fn two_dimensional_grids() {
    let d = preset("kaleidocamera").validate().unwrap();
    let x = DesignEca::new(&d);
    let y = DesignEca::new_y(&d).unwrap();
    let xs: Vec<_> = x.cameras().iter().map(|c| c.camera).collect();
    let ys: Vec<_> = y.cameras().iter().map(|c| c.camera).collect();
    let g: Vec<_> = eca_core::grid::grid(&xs, &ys).collect();
    assert_eq!(g.len(), 9);
    assert!(g.iter().all(|c| c.centre_z == xs[0].centre.plane()));
    let mut s = CameraSpec::table_i_focused();
    s.sensor.pixels_y = Some(1365);
    s.mla.lenses_y = Some(91);
    let c = s.validate().unwrap();
    let ex = Eca::new(&c);
    let ey = Eca::new(&c.y_camera().unwrap());
    assert_eq!((ex.len(), ey.len()), (273, 91));
    // Same optics: the y cameras are the x cameras of the smaller array.
    let mut small = CameraSpec::table_i_focused();
    small.sensor.pixels = 1365;
    small.mla.lenses = 91;
    let es = Eca::new(&small.validate().unwrap());
    for (a, b) in ey.cameras().zip(es.cameras()) {
        assert_eq!(a, b);
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 64,
        failure_persistence: None,
        .. proptest::prelude::ProptestConfig::default()
    })]

    /// Random micro-lens cameras (four decades of scale, both sides of every
    /// singular position, integer and non-integer pixels per lens): the
    /// general path pairs exactly like the micro-lens ECA (straight-behind is
    /// decided exactly on the inputs in both) and agrees on every property.
    #[test]
    fn general_path_is_the_micro_lens_eca_on_random_cameras(
        spec in eca_tests::stress_set::random_spec_strategy(
            &[
                eca_tests::stress_set::Kind::Keplerian,
                eca_tests::stress_set::Kind::Galilean,
                eca_tests::stress_set::Kind::AfocalPw,
            ],
            (0.2..0.95, 1.05..5.0),
        ),
    ) {
        proptest::prop_assume!(spec.validate().is_ok());
        let core = Eca::new(&spec.validate().unwrap());
        let d = DesignEca::new(&DesignSpec::from_camera(&spec).validate().unwrap());
        proptest::prop_assert_eq!(d.cameras().len(), core.len());
        proptest::prop_assert!(d.existence().exact);
        for (a, b) in d.cameras().iter().zip(core.cameras()) {
            let a = a.camera;
            proptest::prop_assert_eq!(a.sensor.first_element, b.sensor.first_element);
            proptest::prop_assert_eq!(a.sensor.pixels, b.sensor.pixels);
            proptest::prop_assert!(rel(a.view_direction, b.view_direction) < 1e-9);
            proptest::prop_assert!(rel(a.angle_of_view, b.angle_of_view) < 1e-9);
            proptest::prop_assert!(rel(a.centre.on_plane(), b.centre.on_plane()) < 1e-9,
                "centre {} vs {}", a.centre.on_plane(), b.centre.on_plane());
        }
    }
}

/// A pixel centre exactly on a lens edge goes to the lens on its right, in
/// the general path as in the micro-lens ECA (dyadic values: the tie is
/// exact in binary).
#[test]
fn exact_ties_follow_the_half_open_rule() {
    let mut s = CameraSpec::table_i_focused();
    s.sensor.pixel_pitch = 0.25;
    s.sensor.pixels = 16;
    s.mla.pitch = 1.0;
    s.mla.lenses = 4;
    s.mla.shift = 0.125; // lens edges at -1.875, -0.875, ...: pixel centres
    let core = Eca::new(&s.validate().unwrap());
    let d = DesignEca::new(&DesignSpec::from_camera(&s).validate().unwrap());
    for (a, b) in d.cameras().iter().zip(core.cameras()) {
        assert_eq!(a.pixels.0, b.sensor.first_element);
        assert_eq!(a.camera.sensor.pixels, b.sensor.pixels);
    }
    // Pixel 1 (x = -1.625)... pixel 0 at -1.875 is on the first lens' lower
    // edge: it belongs to lens 0.
    assert_eq!(d.cameras()[0].pixels.0, 0);
}
