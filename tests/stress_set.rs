//! The stress set of the accuracy tests and report (issue 6): random valid
//! configurations and the exact singular main-lens positions.

use eca_core::CameraSpec;
use eca_core::spec::{AfocalCentre, MainLensSpec};
use num_traits::Zero;

use crate::exact::rational::{Q, abs, qi};
use crate::exact::reference as exact;

/// `spec` with its main lens changed by `f`.
pub fn with_main(spec: &CameraSpec, f: impl FnOnce(&mut MainLensSpec)) -> CameraSpec {
    let mut s = spec.clone();
    if let Some(m) = s.main_lens.as_mut() {
        f(m);
    }
    s
}

/// `spec` with the main lens at `H_z = h`.
pub fn at_h(spec: &CameraSpec, h: f64) -> CameraSpec {
    with_main(spec, |m| m.position = h)
}

/// The exact main-lens positions at which the focused camera is
/// hyperfocal: `d_p |w_Q| = f_p d_s |H_z - f_H|`, `w_Q = g e - b f_p`.
pub fn focused_hyperfocal_positions(spec: &CameraSpec) -> Vec<Q> {
    let i = exact::Inputs::of(spec);
    let (f, _, _) = i.main.clone().expect("main lens");
    let e = &i.b - &i.fp;
    let bfp = &i.b * &i.fp;
    let mut out = Vec::new();
    for s in [1i64, -1] {
        // d_p (g e - b f_p) = s f_p d_s g  ⇒  g = d_p b f_p / (d_p e - s f_p d_s)
        let den = &i.dp * &e - qi(s) * &i.fp * &i.ds;
        if den.is_zero() {
            continue;
        }
        let g = &i.dp * &bfp / den;
        let wq = &g * &e - &bfp;
        let lhs = &i.dp * abs(&wq);
        let rhs = &i.fp * &i.ds * abs(&g);
        let h = &f + &g;
        if lhs == rhs && h > Q::zero() {
            out.push(h);
        }
    }
    out.sort();
    out
}

/// Exact `H_z` putting Q_W at infinity: `(H_z - f_H)(b - f_p) = b f_p`.
pub fn q_infinity_position(spec: &CameraSpec) -> Q {
    let i = exact::Inputs::of(spec);
    let (f, _, _) = i.main.clone().expect("main lens");
    &f + &i.b * &i.fp / (&i.b - &i.fp)
}

/// Exact afocal hyperfocal positions: `d_s |g| = f_p d_p`.
pub fn afocal_hyperfocal_positions(spec: &CameraSpec) -> Vec<Q> {
    let i = exact::Inputs::of(spec);
    let (f, _, _) = i.main.clone().expect("main lens");
    let g = &i.fp * &i.dp / &i.ds;
    vec![&f - &g, &f + &g]
        .into_iter()
        .filter(|h| *h > Q::zero())
        .collect()
}

/// Kind of a random camera.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// `b > f_p`.
    Keplerian,
    /// `b < f_p`.
    Galilean,
    /// `b = f_p`, Q_W-centred.
    AfocalQw,
    /// `b = f_p`, P_W-centred.
    AfocalPw,
}

/// A focused-or-not micro-lens camera from its numbers: `(d_s, n_s)` the
/// pixels, `(d_p, n_p)` the micro-lenses, `(f_p, b)` their focal length
/// and distance to the sensor, `t_p` the shift, and the main lens if any —
/// the one builder the test suites share (the rest of the description is
/// the Table I camera's).
pub fn micro_lens(
    (ds, ns): (f64, i64),
    (dp, np): (f64, i64),
    (fp, b): (f64, f64),
    shift: f64,
    main: Option<MainLensSpec>,
) -> CameraSpec {
    let mut s = CameraSpec::table_i_focused();
    s.sensor.pixel_pitch = ds;
    s.sensor.pixels = ns;
    s.mla.pitch = dp;
    s.mla.lenses = np;
    s.mla.focal_length = fp;
    s.mla.sensor_distance = b;
    s.mla.shift = shift;
    s.main_lens = main;
    s
}

/// A thin or thick main lens: focal length, diameter, `L_H`, position.
pub fn main_lens(focal_length: f64, diameter: f64, l_h: f64, position: f64) -> MainLensSpec {
    MainLensSpec::thick(focal_length, diameter, l_h, position)
}

/// Random cameras of the given kinds for property tests: every length over
/// several decades, both signs of `L_H` and `t_p`, the main lens in front of
/// and behind its focal point (the arguments of [`random_spec`]). Some are
/// invalid (filter with `validate`).
pub fn random_spec_strategy(
    kinds: &'static [Kind],
    gamma: (std::ops::Range<f64>, std::ops::Range<f64>),
) -> impl proptest::strategy::Strategy<Value = CameraSpec> {
    use proptest::prelude::*;
    (
        proptest::sample::select(kinds),
        -2.0f64..2.0,
        0.3f64..3.0,
        1.0f64..40.0,
        2i64..30,
        3i64..60,
        0.3f64..3.0,
        1.01f64..3.0,
        0.3f64..3.0,
        prop_oneof![gamma.0, gamma.1],
        -0.5f64..0.5,
        -0.5f64..0.5,
    )
        .prop_map(
            |(kind, scale, pixel, ratio, m, lenses, fp, b_over_fp, f_main, gamma, l_h, shift)| {
                random_spec(
                    kind, scale, pixel, ratio, m, lenses, fp, b_over_fp, f_main, gamma, l_h, shift,
                )
            },
        )
}

/// A random valid camera: every length of the Table I camera scaled by a
/// common factor `10^scale` and by independent factors of up to a decade
/// each, both signs of `L_H` and `t_p`, the main lens at `γ = H_z / f_H`
/// anywhere in `[0.2, 5]` (both sides of 1).
#[allow(clippy::too_many_arguments)]
pub fn random_spec(
    kind: Kind,
    scale: f64,
    pixel: f64,
    ratio: f64,
    m: i64,
    lenses: i64,
    fp: f64,
    b_over_fp: f64,
    f_main: f64,
    gamma: f64,
    l_h: f64,
    shift: f64,
) -> CameraSpec {
    let s = 10f64.powf(scale);
    let mut spec = match kind {
        Kind::AfocalQw | Kind::AfocalPw => CameraSpec::table_i_afocal(),
        _ => CameraSpec::table_i_focused(),
    };
    let ds = 0.009 * s * pixel;
    spec.sensor.pixel_pitch = ds;
    let per_lens = match kind {
        Kind::AfocalQw | Kind::AfocalPw => m as f64,
        _ => ratio,
    };
    let dp = ds * per_lens;
    spec.mla.pitch = dp;
    spec.mla.lenses = lenses;
    spec.sensor.pixels = ((lenses as f64) * per_lens).ceil() as i64 + 1;
    let fpv = 0.35 * s * fp;
    spec.mla.focal_length = fpv;
    spec.mla.sensor_distance = match kind {
        Kind::AfocalQw | Kind::AfocalPw => fpv,
        Kind::Keplerian => fpv * b_over_fp,
        Kind::Galilean => fpv / b_over_fp,
    };
    spec.mla.shift = shift * dp;
    if let Kind::AfocalPw = kind {
        spec.eca.afocal_centre = AfocalCentre::Pw;
    }
    let f = 80.0 * s * f_main;
    with_main(&spec, |ml| {
        ml.focal_length = f;
        ml.diameter = f / 2.0;
        ml.position = f * gamma;
        ml.principal_plane_separation = l_h * f;
    })
}
