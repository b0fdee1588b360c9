//! Facts the paper states about the Table I cameras (Sec. V, Table II,
//! Figs. 8–11), checked on the ECA the core builds.

use eca_core::eca::LensPosition;
use eca_core::{CameraSpec, Eca, EcaKind, Nature, PlaneZ};

fn eca(spec: &CameraSpec) -> Eca {
    Eca::new(&spec.validate().expect("valid spec"))
}

fn at(spec: &CameraSpec, h: f64) -> Eca {
    eca(spec)
        .with_main_lens_position(h)
        .expect("valid position")
}

#[test]
fn table_i_camera_counts() {
    // Fig. 8: 273 focused cameras (one per micro-lens), 15 afocal ones (one
    // per pixel behind a micro-lens).
    let focused = eca(&CameraSpec::table_i_focused());
    assert_eq!(focused.kind(), EcaKind::Focused);
    assert_eq!(focused.len(), 273);
    let afocal = eca(&CameraSpec::table_i_afocal());
    assert_eq!(afocal.kind(), EcaKind::AfocalQw);
    assert_eq!(afocal.len(), 15);
    for cam in afocal.cameras() {
        assert_eq!(cam.sensor.pixels, 273);
    }
    for cam in focused.cameras() {
        assert_eq!(cam.sensor.pixels, 15);
    }
}

#[test]
fn focused_view_direction_does_not_depend_on_the_main_lens() {
    // With d_p exactly 15 d_s (dyadic values) the pixel block is centred on
    // each lens and the view direction is -atan(x_t / f_H), bit for bit.
    let mut spec = CameraSpec::table_i_focused();
    spec.sensor.pixel_pitch = 1.0 / 128.0;
    spec.mla.pitch = 15.0 / 128.0;
    let base = at(&spec, 100.0);
    for h in [81.0, 90.0, 120.0, 160.0, 200.0, 60.0] {
        let e = at(&spec, h);
        for i in [0, 1, 136, 271, 272] {
            let a = base.camera(i).unwrap().view_direction;
            let b = e.camera(i).unwrap().view_direction;
            assert_eq!(a, b, "camera {i} at H_z = {h}");
            let x_t = e.camera_spec().lens_centre(i as u32);
            assert_eq!(b, (-x_t / 80.0).atan());
        }
    }
    // With the decimal Table I values (0.135 is not exactly 15 × 0.009 in
    // binary) it holds to the rounding of the inputs.
    let spec = CameraSpec::table_i_focused();
    let base = at(&spec, 100.0);
    for h in [81.0, 150.0, 200.0] {
        let e = at(&spec, h);
        for i in [0, 136, 272] {
            let a = base.camera(i).unwrap().view_direction;
            let b = e.camera(i).unwrap().view_direction;
            assert!((a - b).abs() <= 1e-13 * a.abs().max(1e-3), "camera {i}");
        }
    }
}

#[test]
fn afocal_view_direction_changes_with_the_main_lens() {
    let spec = CameraSpec::table_i_afocal();
    let a = at(&spec, 100.0).camera(0).unwrap().view_direction;
    let b = at(&spec, 150.0).camera(0).unwrap().view_direction;
    assert!((a - b).abs() > 1e-4);
}

#[test]
fn afocal_q_w_is_the_front_focal_plane_whatever_h_z() {
    let spec = CameraSpec::table_i_afocal();
    for h in [60.0, 80.0, 81.0, 100.0, 200.0] {
        let e = at(&spec, h);
        let planes = e.planes();
        assert!(planes.q_w.front_focal);
        assert_eq!(planes.q_w.table_ii_letter(), "F");
        assert_eq!(planes.q_w.z, PlaneZ::Finite(h + 80.0));
        for cam in e.cameras() {
            assert_eq!(cam.centre.plane(), PlaneZ::Finite(h + 80.0));
        }
    }
}

#[test]
fn d_p_is_minus_d_p_over_gamma_minus_one() {
    let spec = CameraSpec::table_i_focused();
    for h in [81.0, 90.0, 100.0, 120.0, 200.0, 40.0] {
        let (d_p, _) = at(&spec, h).pitches();
        let gamma = h / 80.0;
        let expected = -0.135 / (gamma - 1.0);
        assert!(
            (d_p - expected).abs() <= 1e-14 * expected.abs(),
            "H_z = {h}: {d_p} vs {expected}"
        );
    }
}

#[test]
fn table_ii_plane_classification() {
    // Rows Galilean (b < f_p), Afocal, Keplerian (b > f_p); columns: main
    // lens imaging P (H_z = f_H), imaging Q' (Q_W at infinity), neither.
    let mut galilean = CameraSpec::table_i_focused();
    galilean.mla.sensor_distance = 0.3;
    let keplerian = CameraSpec::table_i_focused();
    let afocal = CameraSpec::table_i_afocal();
    // Q' of the Galilean camera is at b f_p / (b - f_p) = -2.1 mm; of the
    // Keplerian one at +2.1 mm. Dyadic-free values: compare letters.
    let letters = |e: &Eca| {
        let p = e.planes();
        (
            p.lens_position,
            p.p_w.table_ii_letter(),
            p.q_w.table_ii_letter(),
        )
    };
    assert_eq!(
        letters(&at(&galilean, 80.0)),
        (LensPosition::ImagesMla, "∞", "R")
    );
    assert_eq!(
        letters(&at(&keplerian, 80.0)),
        (LensPosition::ImagesMla, "∞", "V")
    );
    assert_eq!(
        letters(&at(&afocal, 80.0)),
        (LensPosition::ImagesMla, "∞", "F")
    );
    // Q_W at infinity needs H_z - z_Q' = f_H exactly; 82.1 and 77.9 are not
    // exact in binary, so use a dyadic camera: b = 0.5, f_p = 0.25 (z_Q' =
    // 0.5) and f_H = 64: H_z = 64.5 images Q'.
    let mut dyadic = CameraSpec::table_i_focused();
    dyadic.sensor.pixel_pitch = 1.0 / 64.0;
    dyadic.mla.pitch = 0.25;
    dyadic.mla.focal_length = 0.25;
    dyadic.mla.sensor_distance = 0.5;
    if let Some(m) = dyadic.main_lens.as_mut() {
        m.focal_length = 64.0;
    }
    let e = at(&dyadic, 64.5);
    assert_eq!(letters(&e), (LensPosition::ImagesPixelImage, "R", "∞"));
    // Keplerian: Q' real in front of the MLA, the main lens images it: P_W
    // real. Galilean: Q' virtual behind the MLA (dyadic: b = 0.125,
    // f_p = 0.25 gives z_Q' = -0.25), P_W virtual.
    let mut gal = dyadic.clone();
    gal.mla.sensor_distance = 0.125;
    let e = at(&gal, 63.75);
    assert_eq!(letters(&e), (LensPosition::ImagesPixelImage, "V", "∞"));
    // Neither: both planes finite, real or virtual.
    for (s, h) in [(&galilean, 100.0), (&keplerian, 100.0), (&afocal, 100.0)] {
        let p = at(s, h).planes();
        assert_eq!(p.lens_position, LensPosition::Neither);
        assert_ne!(p.p_w.nature, Nature::AtInfinity);
        assert_ne!(p.q_w.nature, Nature::AtInfinity);
    }
}
