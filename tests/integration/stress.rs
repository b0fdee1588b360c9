//! Numerical stress tests (issue 6): the default (closed-form) path against
//! the exact-rational reference on
//!
//! * random valid configurations (proptest) spanning several decades of
//!   every length, both signs of `L_H` and `t_p`, Keplerian, Galilean and
//!   afocal (Q_W- and P_W-centred) cameras, main lens in front of and behind
//!   its focal point (`γ < 1` and `γ > 1`);
//! * sequences approaching each singularity, `x (1 ± ε)` for
//!   `ε = 1e-1, 1e-2, …, 1e-15`: main lens one focal length from the MLA
//!   (P_W at infinity), Q_W at infinity, `b → f_p`, both hyperfocal
//!   positions (focused and afocal), and `γ < 1` (Galilean Q_W at infinity).
//!
//! Each configuration goes through the harness of [`super::exact_vs_core`]:
//! every quantity within [`super::exact_vs_core::CF_MAX_ULPS`] ulps of the
//! exact value of the exact binary inputs, every classification (plane at
//! infinity exactly when its exact weight is zero, natures, depth-of-field
//! status, pairing) identical, and no NaN.

use eca_core::CameraSpec;
use eca_core::spec::AfocalCentre;
use proptest::prelude::*;

use eca_tests::stress_set::{
    Kind, afocal_hyperfocal_positions, at_h, focused_hyperfocal_positions, q_infinity_position,
    random_spec_strategy,
};

use super::exact_vs_core::{Class, Config, Placement, rel, run};
use crate::exact::rational::{Q, q, to_f64};

/// `ε = 1e-1 … 1e-15`.
const EPS: [f64; 15] = [
    1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13, 1e-14, 1e-15,
];

/// The harness class of a configuration `ε` (relative) from a singularity:
/// it only sets the tolerance of the (unrounded) matrix path, which is
/// reported beside the closed form; the closed form is held to the same
/// ulp bound everywhere.
fn class_of(eps: f64) -> Placement {
    let class = if eps > 1e-2 {
        Class::Regular
    } else if eps >= 1e-9 {
        Class::Near
    } else {
        Class::VeryNear
    };
    class.at(eps)
}

/// `x (1 ± ε)` for every ε, with names.
fn approach(name: &str, x: &Q) -> Vec<(String, f64, Placement)> {
    let n = to_f64(x);
    let mut out = Vec::new();
    for eps in EPS {
        for s in [-1.0, 1.0] {
            out.push((
                format!("{name}(1{:+e})", s * eps),
                rel(n, s * eps),
                class_of(eps),
            ));
        }
    }
    out
}

#[test]
fn approach_p_w_at_infinity() {
    // H_z → f_H from both sides, for focused (Keplerian), Galilean and
    // afocal cameras: γ − 1 → 0.
    let mut configs = Vec::new();
    let mut galilean = CameraSpec::table_i_focused();
    galilean.mla.sensor_distance = 0.28;
    let mut pw = CameraSpec::table_i_afocal();
    pw.eca.afocal_centre = AfocalCentre::Pw;
    for (kind, base) in [
        ("focused", CameraSpec::table_i_focused()),
        ("galilean", galilean),
        ("afocal", CameraSpec::table_i_afocal()),
        ("afocal-pw", pw),
    ] {
        for (n, h, class) in approach("H_z=f_H", &q(80.0)) {
            configs.push(Config::new(format!("{kind} {n}"), at_h(&base, h), class));
        }
    }
    run("approaching P_W at infinity (H_z → f_H)", &configs);
}

#[test]
fn approach_q_w_at_infinity() {
    let mut configs = Vec::new();
    let base = CameraSpec::table_i_focused();
    for (n, h, class) in approach("H_z=H_Q", &q_infinity_position(&base)) {
        configs.push(Config::new(format!("focused {n}"), at_h(&base, h), class));
    }
    // γ < 1: a Galilean camera has Q_W at infinity with the main lens inside
    // its focal length (H_z < f_H).
    let mut galilean = CameraSpec::table_i_focused();
    galilean.mla.sensor_distance = 0.28;
    let hq = q_infinity_position(&galilean);
    assert!(to_f64(&hq) < 80.0, "Galilean Q_W at infinity needs γ < 1");
    for (n, h, class) in approach("H_z=H_Q", &hq) {
        configs.push(Config::new(
            format!("galilean γ<1 {n}"),
            at_h(&galilean, h),
            class,
        ));
    }
    run("approaching Q_W at infinity", &configs);
}

#[test]
fn approach_afocal_sensor_distance() {
    // b → f_p: the focused camera becomes afocal.
    let base = CameraSpec::table_i_focused();
    let mut configs = Vec::new();
    for (n, b, class) in approach("b=f_p", &q(0.35)) {
        let mut s = base.clone();
        s.mla.sensor_distance = b;
        configs.push(Config::new(format!("focused {n}"), s.clone(), class));
        let s = at_h(&s, 81.0);
        configs.push(Config::new(format!("focused H_z=81 {n}"), s, class));
    }
    run("approaching b = f_p", &configs);
}

#[test]
fn approach_hyperfocal_positions() {
    let mut configs = Vec::new();
    let base = CameraSpec::table_i_focused();
    for hz in focused_hyperfocal_positions(&base) {
        for (n, h, class) in approach("H_z=hyperfocal", &hz) {
            configs.push(Config::new(
                format!("focused {:.4} {n}", to_f64(&hz)),
                at_h(&base, h),
                class,
            ));
        }
    }
    let afocal = CameraSpec::table_i_afocal();
    let positions = afocal_hyperfocal_positions(&afocal);
    assert!(!positions.is_empty());
    for hz in positions {
        for (n, h, class) in approach("H_z=hyperfocal", &hz) {
            configs.push(Config::new(
                format!("afocal {:.4} {n}", to_f64(&hz)),
                at_h(&afocal, h),
                class,
            ));
        }
    }
    run("approaching the hyperfocal positions", &configs);
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn random_configurations_against_exact(
        spec in random_spec_strategy(
            &[Kind::Keplerian, Kind::Galilean, Kind::AfocalQw, Kind::AfocalPw],
            (0.2..0.99, 1.01..5.0),
        ),
    ) {
        let name = format!(
            "{:?} d_s={} d_p={} f_p={} b={} f_H={:?}",
            spec.eca.afocal_centre,
            spec.sensor.pixel_pitch, spec.mla.pitch, spec.mla.focal_length,
            spec.mla.sensor_distance, spec.main_lens.as_ref().map(|m| (m.focal_length, m.position, m.principal_plane_separation))
        );
        prop_assume!(spec.validate().is_ok());
        // Near: random configurations may lie close to a singularity, so the
        // unrounded matrix path gets its near tolerance; the closed form is
        // held to ulps whatever the class.
        run("random configuration", &[Config::new(name, spec, Class::Near)]);
    }
}
