use super::*;
use crate::Eca;
use crate::spec::{AfocalCentre, CameraSpec};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// The general path reproduces the micro-lens ECA camera by camera.
#[test]
fn micro_lens_cameras_are_one_instance() {
    for spec in [CameraSpec::table_i_focused(), {
        let mut s = CameraSpec::table_i_afocal();
        s.eca.afocal_centre = AfocalCentre::Pw;
        s
    }] {
        let core = Eca::new(&spec.validate().unwrap());
        let d = DesignEca::new(&DesignSpec::from_camera(&spec).validate().unwrap());
        assert_eq!(d.cameras().len(), core.len());
        assert!(d.existence().exact);
        assert_eq!(d.existence().unpaired_pixels, 0);
        for (a, b) in d.cameras().iter().zip(core.cameras()) {
            let a = a.camera;
            assert_eq!(a.sensor.pixels, b.sensor.pixels);
            assert_eq!(a.sensor.first_element, b.sensor.first_element);
            assert!(close(a.view_direction, b.view_direction, 1e-11));
            assert!(close(a.angle_of_view, b.angle_of_view, 1e-11));
            assert!(close(a.centre.on_plane(), b.centre.on_plane(), 1e-11));
            assert_eq!(
                a.centre.plane().is_at_infinity(),
                b.centre.plane().is_at_infinity()
            );
            assert!(close(a.sensor.min, b.sensor.min, 1e-10));
            assert!(close(a.sensor.max, b.sensor.max, 1e-10));
        }
    }
}

#[test]
fn micro_image_centre_pairing_shifts_outer_blocks() {
    let mut spec = CameraSpec::table_i_focused();
    spec.eca.pairing = Pairing::MicroImageCentre;
    let d = DesignEca::new(&DesignSpec::from_camera(&spec).validate().unwrap());
    let straight = DesignEca::new(
        &DesignSpec::from_camera(&CameraSpec::table_i_focused())
            .validate()
            .unwrap(),
    );
    // Central lens: the same block; outer lenses: the micro-images sit
    // further out (projection from the pupil at H_z = 100 through b = 0.42).
    let mid = d.cameras().len() / 2;
    assert_eq!(d.cameras()[mid].pixels, straight.cameras()[mid].pixels);
    let last = d.cameras().last().unwrap();
    let last_s = straight.cameras().last().unwrap();
    assert!(last.pixels.0 > last_s.pixels.0);
    // Every pixel has exactly one lens.
    assert!(d.existence().exact);
}

#[test]
fn over_filled_micro_images_break_existence() {
    let mut spec = CameraSpec::table_i_focused();
    spec.eca.pairing = Pairing::PupilProjection;
    // Micro-image width D b / H_z = 40 * 0.42 / 100 = 0.168 > pitch 0.1356:
    // over-filled.
    let d = DesignEca::new(&DesignSpec::from_camera(&spec).validate().unwrap());
    let m = d.matching().unwrap();
    assert_eq!(m.status(), "over-filled");
    assert!(close(m.micro_image, 40.0 * 0.42 / 100.0, 1e-12));
    assert!(close(m.micro_image_pitch, 0.135 * 100.42 / 100.0, 1e-12));
    assert!(!d.existence().exact);
    assert!(d.existence().conflicting_pixels > 0);
    // An f/8-ish aperture under-fills: gaps, but every paired pixel unique.
    let mut small = spec.clone();
    small.main_lens.as_mut().unwrap().diameter = 20.0;
    let d = DesignEca::new(&DesignSpec::from_camera(&small).validate().unwrap());
    assert_eq!(d.matching().unwrap().status(), "under-filled");
    assert!(d.existence().exact);
    assert!(d.existence().unpaired_pixels > 0);
}

#[test]
fn vignetting_crops_outer_elements() {
    let mut spec = CameraSpec::table_i_focused();
    spec.eca.vignetting = true;
    spec.main_lens.as_mut().unwrap().diameter = 10.0;
    let d = DesignEca::new(&DesignSpec::from_camera(&spec).validate().unwrap());
    let full = DesignEca::new(
        &DesignSpec::from_camera(&CameraSpec::table_i_focused())
            .validate()
            .unwrap(),
    );
    assert!(d.elements().len() < full.elements().len());
    let mid = &d.cameras()[d.cameras().len() / 2];
    assert!(mid.fraction_max > 0.99 && mid.fraction_min < 1.0);
    assert!(mid.effective_aperture < mid.camera.aperture_pitch.abs());
    for e in d.elements() {
        assert!(e.fraction > 0.0 && e.fraction <= 1.0);
        assert!(e.effective.0 <= e.effective.1);
    }
}

#[test]
fn non_integer_pixels_per_lens_reports_no_exact_qw_eca() {
    let mut spec = CameraSpec::table_i_afocal();
    spec.mla.pitch = 0.1377;
    let eca = Eca::new(&spec.validate().unwrap());
    let ex = eca.existence();
    assert!(!ex.exact);
    assert!(ex.reason().contains("15.3"), "{}", ex.reason());
    assert_eq!(eca.kind(), crate::EcaKind::AfocalPw);
    let ok = Eca::new(&CameraSpec::table_i_afocal().validate().unwrap());
    assert!(ok.existence().exact);
}

#[test]
fn validation_names_parameters() {
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    s.dmu.focal_length = None;
    assert_eq!(s.validate().unwrap_err().parameter(), "dmu.focal_length");
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    s.dmu.aperture = Some(1.0);
    assert_eq!(s.validate().unwrap_err().parameter(), "dmu.aperture");
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    s.main[0].position = -1.0;
    assert_eq!(s.validate().unwrap_err().parameter(), "main.position");
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    s.dmu.kind = DmuKind::LightPipe;
    s.dmu.count = Some(4);
    assert_eq!(s.validate().unwrap_err().parameter(), "dmu.count");
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    s.dmu.kind = DmuKind::LightPipe;
    s.dmu.count = Some(3);
    s.dmu.deviation = 0.1;
    assert_eq!(s.validate().unwrap_err().parameter(), "dmu.deviation");
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    s.dmu.deviation = f64::NAN;
    assert_eq!(s.validate().unwrap_err().parameter(), "dmu.deviation");
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    s.main.clear();
    s.eca.pairing = Pairing::MicroImageCentre;
    assert_eq!(s.validate().unwrap_err().parameter(), "eca.pairing");
    let mut s = DesignSpec::from_camera(&CameraSpec::table_i_focused());
    assert!(s.set("main.0.position", 120.0).is_ok());
    assert_eq!(s.get("main.0.position").unwrap(), Some(120.0));
    assert!(s.set("main.3.position", 1.0).is_err());
    assert_eq!(
        s.set("dmu.pich", 1.0).unwrap_err(),
        SpecError::UnknownDesignKey {
            key: "dmu.pich".into(),
            suggestion: Some("dmu.pitch".into())
        }
    );
    assert_eq!(
        s.get("main.0.postion").unwrap_err().to_string(),
        "unknown parameter `main.0.postion` (did you mean `main.0.position`?)"
    );
}

use crate::spec::SpecError;

#[cfg(feature = "serde")]
fn preset(name: &str) -> DesignSpec {
    let path = alloc::format!(
        "{}/../../assets/presets/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    toml::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The Fig. 3 presets build the ECAs their geometry implies.
#[cfg(feature = "serde")]
#[test]
fn fig3_presets_build() {
    let build = |name: &str| {
        let d = preset(name)
            .validate()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let x = DesignEca::new(&d);
        let y = DesignEca::new_y(&d).unwrap();
        assert!(x.existence().exact && y.existence().exact, "{name}");
        (x, y)
    };
    // Camera array: one camera per lens, its own 1000-pixel block, the
    // virtual sensor at the lens' conjugate b f / (b - f) = 402 mm.
    let (x, y) = build("camera-array");
    assert_eq!((x.cameras().len(), y.cameras().len()), (4, 4));
    for c in x.cameras() {
        assert_eq!(c.paired, 1000);
        assert!(close(c.camera.sensor.plane.to_f64(), 402.0, 1e-12));
        assert_eq!(
            c.camera.centre.plane(),
            crate::homogeneous::PlaneZ::Finite(0.0)
        );
    }
    // Programmable aperture: every sub-aperture sees the whole sensor.
    let (x, _) = build("programmable-aperture");
    assert_eq!(x.cameras().len(), 5);
    for (c, xc) in x.cameras().iter().zip([-12.0, -6.0, 0.0, 6.0, 12.0]) {
        assert_eq!(c.paired, 3008);
        assert_eq!(c.camera.centre.on_plane(), xc);
    }
    // External lens array: disjoint pixel blocks, one per array lens.
    let (x, _) = build("external-lens-array");
    assert_eq!(x.cameras().len(), 5);
    let total: u32 = x.cameras().iter().map(|c| c.paired).sum();
    assert_eq!(total + x.existence().unpaired_pixels, 3000);
    // KaleidoCamera: three copies, mirrored blocks of 500 pixels, centres on
    // the main lens (z = 200) at -k W, micro-images exactly matched.
    let (x, y) = build("kaleidocamera");
    assert_eq!((x.cameras().len(), y.cameras().len()), (3, 3));
    let m = x.matching().unwrap();
    assert!(close(m.ratio, 1.0, 1e-12), "{m:?}");
    for c in x.cameras() {
        assert_eq!(c.paired, 500);
        let (cx, cz) = c.camera.centre.cartesian().unwrap();
        assert!(close(cz, 200.0, 1e-12));
        assert!(close(cx, -10.0 * c.label as f64, 1e-12));
        assert!(close(c.camera.sensor.plane.to_f64(), 600.0, 1e-12));
    }
}

/// A thin prism adds its deviation to every slope leaving the element: the
/// camera centre stays, the view direction of camera k turns by
/// atan(tan(vd) − k·deviation).
#[test]
fn prisms_turn_the_views() {
    let mut c = CameraSpec::table_i_focused();
    c.main_lens = None;
    let plain = DesignEca::new(&DesignSpec::from_camera(&c).validate().unwrap());
    let mut s = DesignSpec::from_camera(&c);
    s.dmu.deviation = 0.01;
    let tilted = DesignEca::new(&s.validate().unwrap());
    for (a, b) in plain.cameras().iter().zip(tilted.cameras()) {
        assert_eq!(a.camera.centre, b.camera.centre);
        let k = a.element as f64 - 136.0;
        let want = (a.camera.view_direction.tan() - k * 0.01).atan();
        assert!((b.camera.view_direction - want).abs() < 1e-12, "{k}");
    }
}

/// Grouped by pixel offset under straight-behind pairing, the general path
/// reproduces the Q_W-centred afocal ECA camera by camera.
#[test]
fn pixel_offset_cameras_are_the_qw_cameras() {
    let spec = CameraSpec::table_i_afocal();
    let core = Eca::new(&spec.validate().unwrap());
    let ds = DesignSpec::from_camera(&spec);
    assert_eq!(ds.eca.grouping, Grouping::PixelOffset);
    let d = DesignEca::new(&ds.validate().unwrap());
    assert!(d.existence().exact, "{:?}", d.existence());
    assert_eq!(d.cameras().len(), core.len());
    // The section labels offsets from the lens's first pixel, the general
    // path from the pixel nearest the micro-image centre: a constant shift.
    let label = |c: &VirtualCamera| match c.aperture {
        CameraAperture::PixelOffset(j) => j,
        _ => panic!("not a pixel-offset camera"),
    };
    let shift = label(&d.cameras()[0].camera) - label(&core.camera(0).unwrap());
    for (a, b) in d.cameras().iter().zip(core.cameras()) {
        let a = a.camera;
        assert_eq!(label(&a) - label(&b), shift);
        assert_eq!(a.sensor.pixels, b.sensor.pixels, "{}", a.index);
        assert_eq!(a.sensor.first_element, b.sensor.first_element);
        assert!(close(a.view_direction, b.view_direction, 1e-11));
        assert!(close(a.angle_of_view, b.angle_of_view, 1e-11));
        assert!(close(a.centre.on_plane(), b.centre.on_plane(), 1e-11));
        assert!(close(
            a.centre.plane().finite().unwrap(),
            b.centre.plane().finite().unwrap(),
            1e-12
        ));
        assert!(close(a.sensor.min, b.sensor.min, 1e-10));
        assert!(close(a.sensor.max, b.sensor.max, 1e-10));
        assert_eq!(a.depth_of_field.status, b.depth_of_field.status);
        assert!(close(
            a.depth_of_field.near.finite().unwrap(),
            b.depth_of_field.near.finite().unwrap(),
            1e-10
        ));
    }
}
