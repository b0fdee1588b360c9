//! The global weighted least-squares fit of the main lens (paper Sec. VI-B,
//! eq. 11): find the parameters `p` = (f_H, L_H, H_z at ΔZ = 0, t_p) that
//! minimise `Σ_i α_i g_i(p)²`, `g_i = Data_i − Model_i(p)`, over the
//! extracted properties of every included sub-view and displacement: the
//! centre of perspective (x and z), the view direction, and the z of the
//! best-focus plane. `Model_i(p)` is the ECA of the camera with these
//! main-lens parameters ([`eca_core::Eca`], the analytic closed forms).
//!
//! **The axis.** The properties are extracted in the frame of the paper's
//! optical axis (the normal of the least-squares plane through the centres,
//! [`super::extract`]); that axis is itself an estimate, so the fit carries a
//! fifth parameter, the small angle δ between the model's axis and that
//! frame, and reports the corrected axis with its uncertainty. Without it the
//! noise of the extracted axis would leak, correlated, into every property.
//! The extracted axis enters as a measurement too (δ = 0 within its
//! uncertainty). A fitted axis many uncertainties away from the centres'
//! plane flags a misalignment the first-order model lacks, such as a tilt
//! of the main lens (`eca simulate-rays --tilt`, the paper's Scheimpflug
//! effect); the fitted parameters are then biased.
//!
//! **Weights** `α_i = 1/σ_i²`, with `σ_i²` the variance of each extracted
//! property propagated from the scatter of its rays
//! ([`super::extract::DisplacementProperties::covariance`]).
//!
//! **Uncertainties.** The extracted properties are correlated (a ray serves
//! its sub-view's centre, a best-focus point and the view directions), so the
//! plain `s² (Jᵀ W J)⁻¹` is too small (measured: by 1.5 to 3× on simulated
//! data). The standard uncertainties are the square roots of the diagonal of
//! the sandwich `B⁻¹ (Jᵀ W C W J) B⁻¹`, `B = Jᵀ W J`, `J` the Jacobian of the
//! model at the solution (central differences), `C` the extracted
//! covariance (block-diagonal: displacements are independent), times
//! `max(1, s²)`, `s² = Σ α g² / (m + 1 − 5)` the residual variance (the axis prior counts as a datum), so that a
//! model that fits worse than the ray noise says (aberrations, a tilt the
//! model lacks) widens them. On simulated data (`lytro-f01`, 6
//! displacements, ray noise 1e-5 mm and rad, 300 seeds) the truth lies
//! within one uncertainty 70 %, 67 %, 67 % and 66 % of the time for f_H,
//! L_H, H_z and t_p, within three 100 %, 99.3 %, 100 % and 100 %. They are
//! first-order: at larger noise (1e-4 and more) the best-focus plane, an
//! intersection of nearly parallel rays, is biased (∝ σ²), and H_z and L_H
//! with it, beyond their uncertainties.
//!
//! **Solver**: Levenberg–Marquardt (the `levenberg-marquardt` crate, MINPACK's
//! algorithm), from two starts: the camera given and one read off the data
//! with the afocal closed forms; the lower cost wins.
//!
//! The fit needs an afocal camera with a Q_W-centred ECA (`b = f_p`), like
//! the paper's Lytro: its sub-views are the ECA cameras and the best-focus
//! plane is P_W.

use eca_core::{CameraSpec, Eca, EcaKind};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::extract::Extracted;
use crate::{Error, Result};

/// The fitted parameters, as config keys.
pub const PARAMETERS: [&str; 4] = [
    "main_lens.focal_length",
    "main_lens.principal_plane_separation",
    "main_lens.position",
    "mla.shift",
];

/// A kind of extracted property.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Property {
    /// Centre of perspective, x (mm).
    CentreX,
    /// Centre of perspective, z (mm).
    CentreZ,
    /// View direction (rad in the API, degrees in outputs).
    ViewDirection,
    /// z of the best-focus plane (mm).
    BestFocusZ,
}

impl Property {
    /// All kinds, in output order.
    pub const ALL: [Property; 4] = [
        Property::CentreX,
        Property::CentreZ,
        Property::ViewDirection,
        Property::BestFocusZ,
    ];

    /// The name in outputs, with its unit.
    pub fn name(self) -> &'static str {
        match self {
            Property::CentreX => "centre_x_mm",
            Property::CentreZ => "centre_z_mm",
            Property::ViewDirection => "view_direction_deg",
            Property::BestFocusZ => "best_focus_z_mm",
        }
    }

    /// Factor from the API unit to the output unit (degrees for angles).
    pub fn output_scale(self) -> f64 {
        match self {
            Property::ViewDirection => 180.0 / std::f64::consts::PI,
            _ => 1.0,
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// One fitted parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Config key (one of [`PARAMETERS`]).
    pub key: &'static str,
    /// Estimated value (mm).
    pub value: f64,
    /// Standard uncertainty (mm).
    pub uncertainty: f64,
}

/// The residuals of one kind of property at the solution (output units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PropertyResidual {
    /// The kind.
    pub property: Property,
    /// Number of data points.
    pub count: usize,
    /// Root mean square of data − model.
    pub rms: f64,
    /// Largest |data − model|.
    pub max_abs: f64,
    /// The typical (root mean square) standard uncertainty of the data, the
    /// σ of their weights `α = 1/σ²`.
    pub sigma: f64,
}

/// One datum of the fit: which property of which sub-view at which
/// displacement, the measured value and the fitted model's value (API units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Datum {
    /// The kind.
    pub property: Property,
    /// Main-lens displacement ΔZ (mm).
    pub dz: f64,
    /// Sub-view index (`None` for the best-focus plane).
    pub subview: Option<u32>,
    /// Extracted value.
    pub measured: f64,
    /// Model value at the solution.
    pub fitted: f64,
}

/// The result of [`fit`].
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    /// The four parameters, in the order of [`PARAMETERS`].
    pub estimates: [Estimate; 4],
    /// The optical axis' angle from +z (rad), fitted with the parameters:
    /// the extracted axis ([`Extracted::axis_angle`]) plus a correction.
    pub axis: Estimate,
    /// The fitted correction δ (rad) to the extracted axis: the model's axis
    /// in the frame of the extracted properties.
    pub axis_correction: f64,
    /// Residuals per kind of property.
    pub residuals: Vec<PropertyResidual>,
    /// Every datum with its fitted value.
    pub data: Vec<Datum>,
    /// The elements behind the predictions of each sub-view.
    pub elements: Vec<SubviewElements>,
    /// The camera description with the fitted parameters.
    pub camera: CameraSpec,
    /// Residual variance `s²` of the weighted residuals.
    pub residual_variance: f64,
    /// Degrees of freedom (residuals − parameters).
    pub degrees_of_freedom: usize,
    /// Model evaluations of the solver (last pass).
    pub evaluations: usize,
}

impl FitReport {
    /// The estimate of a parameter by key.
    pub fn get(&self, key: &str) -> Option<Estimate> {
        self.estimates.iter().copied().find(|e| e.key == key)
    }
}

/// The elements `(lens t, pixel v)` that a sub-view's predictions come
/// from: the ends of its footprint (the first and last `pixel` of its rays).
/// They are the data's own (`pixel`, `sensor_pixel`) where the rays file has
/// `sensor_pixel`, else those of the start camera's pairing; either way they
/// stay fixed during the fit, so that the model is continuous in `t_p` (a
/// re-pairing would relabel the sub-views).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SubviewElements {
    /// Sub-view index.
    pub subview: u32,
    /// First element `(t, v)`.
    pub first: (u32, u32),
    /// Last element `(t, v)`.
    pub last: (u32, u32),
}

/// The model's geometry of one sub-view for the camera of `eca` (the main
/// lens already at its place), through the general optical-train path of
/// the core ([`Eca::element_of`]): its centre (the pixel image on Q_W) and
/// the two ends of its footprint on P_W (the micro-lens images of its first
/// and last element). `None` when a point is at infinity.
fn predict(eca: &Eca, e: &SubviewElements) -> Option<[[f64; 2]; 3]> {
    let a = eca.element_of(e.first.0, e.first.1);
    let b = eca.element_of(e.last.0, e.last.1);
    let (cx, cz) = a.pixel_centre.to_cartesian()?;
    let (ax, az) = a.dmu_centre.to_cartesian()?;
    let (bx, bz) = b.dmu_centre.to_cartesian()?;
    let out = [[cx, cz], [ax, az], [bx, bz]];
    out.iter().flatten().all(|v| v.is_finite()).then_some(out)
}

/// The properties of a sub-view in the data's frame, which is turned by δ
/// from the model's (`(sd, cd) = (sin δ, cos δ)`): a model point `q` is at
/// `(q_x cos δ + q_z sin δ, −q_x sin δ + q_z cos δ)`. The view direction is
/// found as the extraction finds it: the line from the centre to the middle
/// of the footprint on the plane `z = z_bf` of the data's frame, each end of
/// the footprint on the line from the centre through its micro-lens image.
/// Returns `[centre x, centre z, view direction]` and the z of P_W at the
/// footprint's middle.
fn in_frame(g: &[[f64; 2]; 3], sd: f64, cd: f64, z_bf: Option<f64>) -> Option<([f64; 3], f64)> {
    let r = |q: [f64; 2]| [q[0] * cd + q[1] * sd, -q[0] * sd + q[1] * cd];
    let (c, a, b) = (r(g[0]), r(g[1]), r(g[2]));
    let pw = 0.5 * (a[1] + b[1]);
    let z = z_bf.unwrap_or(pw);
    let hit = |p: [f64; 2]| c[0] + (z - c[1]) * (p[0] - c[0]) / (p[1] - c[1]);
    let mid = 0.5 * (hit(a) + hit(b));
    let vd = ((mid - c[0]) / (z - c[1])).atan();
    let v = [c[0], c[1], vd];
    (v.iter().all(|v| v.is_finite()) && pw.is_finite()).then_some((v, pw))
}

/// The model: the ECA of `base` with the main lens and shift of `p`.
struct Model<'a> {
    base: &'a CameraSpec,
    /// (property, dz, index into `elements` or `None` for best focus) per residual.
    slots: Vec<(Property, f64, Option<usize>)>,
    elements: Vec<SubviewElements>,
    /// Displacements in order, each with the range of its slots, the mean
    /// x and the z of its best-focus points (data).
    blocks: Vec<(f64, std::ops::Range<usize>, f64, f64)>,
}

/// Number of parameters of the solver: the four of [`PARAMETERS`] and the
/// correction δ of the optical axis.
const NP: usize = 5;

fn spec_with(base: &CameraSpec, p: &[f64]) -> Option<CameraSpec> {
    let mut s = base.clone();
    for (k, v) in PARAMETERS.iter().zip(p) {
        s.set(k, *v).ok()?;
    }
    Some(s)
}

impl Model<'_> {
    fn spec(&self, p: &[f64]) -> Option<CameraSpec> {
        spec_with(self.base, p)
    }

    /// Model values of all slots, `None` where the parameters make no valid
    /// camera (or a centre or plane is not finite).
    ///
    /// `p[4]` = δ is the angle of the model's axis in the data's frame (the
    /// frame of the extracted axis): the model's points `q` appear in it as
    /// `(q_x cos δ + q_z sin δ, −q_x sin δ + q_z cos δ)`, its view directions
    /// are found as the extraction finds them ([`in_frame`]), and its
    /// best-focus plane (perpendicular to the model's axis) at the mean z
    /// `−x̄ sin δ + z cos δ` of points with mean x `x̄` (in the model's frame,
    /// from the data's mean point).
    fn eval(&self, p: &[f64]) -> Option<Vec<f64>> {
        let spec = self.spec(&p[..4])?;
        let camera = spec.validate().ok()?;
        let (sd, cd) = p[4].sin_cos();
        // The slots, then the axis correction itself (its prior, see `fit`).
        let mut out = vec![0.0; self.slots.len() + 1];
        out[self.slots.len()] = p[4];
        for (dz, range, bf_x, bf_z) in &self.blocks {
            let cam = camera.with_main_lens_position(p[2] + dz).ok()?;
            let eca = Eca::new(&cam);
            let mut cache: Option<(usize, [f64; 3], f64)> = None;
            let mut pw = None;
            for i in range.clone() {
                let (prop, _, sub) = self.slots[i];
                out[i] = match (prop, sub) {
                    (Property::BestFocusZ, _) => pw?,
                    (_, Some(s)) => {
                        let (v, z) = match cache {
                            Some((c, v, z)) if c == s => (v, z),
                            _ => {
                                let g = predict(&eca, &self.elements[s])?;
                                let (v, _) = in_frame(&g, sd, cd, Some(*bf_z))?;
                                // P_W (perpendicular to the model's axis) in
                                // the model's frame.
                                let z = 0.5 * (g[1][1] + g[2][1]);
                                cache = Some((s, v, z));
                                (v, z)
                            }
                        };
                        // The points' mean x in the model's frame.
                        let x_model = bf_x * cd - bf_z * sd;
                        pw = Some(-x_model * sd + z * cd);
                        v[prop.index()]
                    }
                    (_, None) => return None,
                };
            }
        }
        Some(out)
    }
}

struct Problem<'a> {
    model: &'a Model<'a>,
    data: &'a [f64],
    sqrt_w: Vec<f64>,
    steps: [f64; NP],
    p: DVector<f64>,
}

impl Problem<'_> {
    /// Residuals for invalid parameters: large and finite, so that the
    /// solver rejects the step and shrinks its trust region.
    fn penalty(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.sqrt_w.len(),
            self.sqrt_w
                .iter()
                .zip(self.data)
                .map(|(w, d)| w * (1e6 * (1.0 + d.abs()))),
        )
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.p.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        match self.model.eval(self.p.as_slice()) {
            Some(m) => Some(DVector::from_iterator(
                m.len(),
                m.iter()
                    .zip(self.data)
                    .zip(&self.sqrt_w)
                    .map(|((m, d), w)| w * (m - d)),
            )),
            None => Some(self.penalty()),
        }
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let j = jacobian(self.model, self.p.as_slice(), &self.steps)?;
        let mut j = j;
        for (mut row, w) in j.row_iter_mut().zip(&self.sqrt_w) {
            row *= *w;
        }
        Some(j)
    }
}

/// The (unweighted) Jacobian of the model by central differences, one-sided
/// where one side is not a valid camera.
fn jacobian(model: &Model<'_>, p: &[f64], steps: &[f64; NP]) -> Option<DMatrix<f64>> {
    let m = model.slots.len() + 1;
    let centre = model.eval(p);
    let mut j = DMatrix::zeros(m, NP);
    for k in 0..NP {
        let mut plus = p.to_vec();
        let mut minus = p.to_vec();
        plus[k] += steps[k];
        minus[k] -= steps[k];
        let (a, b) = (model.eval(&plus), model.eval(&minus));
        let col: Vec<f64> = match (&a, &b, &centre) {
            (Some(a), Some(b), _) => a
                .iter()
                .zip(b)
                .map(|(a, b)| (a - b) / (2.0 * steps[k]))
                .collect(),
            (Some(a), None, Some(c)) => a.iter().zip(c).map(|(a, c)| (a - c) / steps[k]).collect(),
            (None, Some(b), Some(c)) => c.iter().zip(b).map(|(c, b)| (c - b) / steps[k]).collect(),
            _ => return None,
        };
        for (i, v) in col.into_iter().enumerate() {
            j[(i, k)] = v;
        }
    }
    Some(j)
}

fn rms(v: impl Iterator<Item = f64>) -> (f64, usize) {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x * x;
        n += 1;
    }
    (if n > 0 { (s / n as f64).sqrt() } else { 0.0 }, n)
}

/// Fits the main lens of `start` (its values are the starting point) to the
/// extracted properties.
///
/// Errors: a camera that is not afocal or has no main lens, or a sub-view
/// index it does not have (bad input, exit code 2); too few data; data that
/// do not determine all four parameters (degenerate); a solver that does not
/// converge (exit code 1).
///
/// ```
/// use eca_fit::{extract::{extract, ExtractOptions}, fit::fit, rays::{simulate, SimulateOptions}};
/// let truth = eca_io::config::load(Some("lytro-f01"), None, &[])?.camera_spec()?.clone();
/// let opts = SimulateOptions { displacements: vec![0.0, 2.0, 4.0], ..Default::default() };
/// let rays = simulate(&truth.validate().unwrap(), &opts)?;
/// let props = extract(&rays, ExtractOptions::default())?;
/// let mut start = truth.clone();
/// start.set("main_lens.focal_length", 23.0).unwrap();
/// let report = fit(&start, &props)?;
/// let f = report.get("main_lens.focal_length").unwrap();
/// assert!((f.value - 25.21).abs() < 1e-6 * 25.21);
/// # Ok::<(), eca_fit::Error>(())
/// ```
pub fn fit(start: &CameraSpec, data: &Extracted) -> Result<FitReport> {
    let camera = start
        .validate()
        .map_err(|e| Error::input(format!("fit: start camera: {}", e)))?;
    let main = camera.main_lens().ok_or_else(|| {
        Error::input(
            "fit: the camera has no [main_lens] section; allowed: a camera with a main lens",
        )
    })?;
    let eca = Eca::new(&camera);
    if eca.kind() != EcaKind::AfocalQw {
        return Err(Error::input(format!(
            "fit: the camera is {} (ECA {}); allowed: an afocal camera with a Q_W-centred ECA (mla.sensor_distance = mla.focal_length), like the paper's Lytro",
            camera.configuration().as_str(),
            eca.kind().as_str()
        )));
    }
    let n_sub = eca.len();

    // The elements behind each sub-view's predictions (afocal Q_W: the
    // sub-view's `pixel` is the lens index t).
    let mut elements: Vec<SubviewElements> = Vec::new();
    let mut element_of = |subview: u32,
                          pixels: [u32; 2],
                          sensor: [Option<u32>; 2]|
     -> Result<usize> {
        if subview as usize >= n_sub {
            return Err(Error::input(format!(
                "--rays: sub-view {subview} is not a camera of this ECA; allowed: sub-views 0 to {} (`eca cameras`)",
                n_sub.saturating_sub(1)
            )));
        }
        if let Some(i) = elements
            .iter()
            .position(|e| e.subview == subview && e.first.0 == pixels[0] && e.last.0 == pixels[1])
        {
            return Ok(i);
        }
        let find = |t: u32, v: Option<u32>| {
            if let Some(v) = v {
                return Ok((t, v));
            }
            eca.camera_elements(subview as usize).find(|e| e.0 == t).ok_or_else(|| {
                Error::input(format!(
                    "--rays: sub-view {subview}, pixel {t}: not a pixel of this sub-view (afocal: a micro-lens index behind which the sub-view has a pixel); allowed: the lenses of `eca cameras` camera {subview}"
                ))
            })
        };
        elements.push(SubviewElements {
            subview,
            first: find(pixels[0], sensor[0])?,
            last: find(pixels[1], sensor[1])?,
        });
        Ok(elements.len() - 1)
    };

    // The data, in slot order.
    let mut slots = Vec::new();
    let mut values = Vec::new();
    let mut blocks = Vec::new();
    for d in &data.displacements {
        let start_slot = slots.len();
        for s in &d.subviews {
            let e = element_of(s.subview, s.pixels, s.sensor_pixels)?;
            for (prop, v) in [
                (Property::CentreX, s.centre_x),
                (Property::CentreZ, s.centre_z),
                (Property::ViewDirection, s.view_direction),
            ] {
                slots.push((prop, d.dz, Some(e)));
                values.push(v);
            }
        }
        slots.push((Property::BestFocusZ, d.dz, None));
        values.push(d.best_focus_z);
        blocks.push((
            d.dz,
            start_slot..slots.len(),
            d.best_focus_x,
            d.best_focus_z,
        ));
    }
    let m = slots.len();
    if m <= NP {
        return Err(Error::input(format!(
            "--rays: {m} extracted properties are too few to fit {NP} parameters (the main lens, the MLA shift and the axis); allowed: more sub-views or displacements"
        )));
    }
    let model = Model {
        base: start,
        slots,
        elements,
        blocks,
    };
    let p0 = [
        main.focal_length,
        main.principal_plane_separation,
        main.position,
        camera.shift(),
        0.0,
    ];
    let steps = [
        1e-6 * main.focal_length.abs(),
        1e-6 * main
            .principal_plane_separation
            .abs()
            .max(main.focal_length.abs()),
        1e-6 * main.position.abs().max(main.focal_length.abs()),
        1e-6 * camera.mla_pitch(),
        1e-7,
    ];
    if model.eval(&p0).is_none() {
        return Err(Error::input(
            "fit: the start camera gives no finite centres or best-focus plane at these displacements; allowed: start values of a camera whose ECA centres are finite",
        ));
    }
    let of_kind = |k: Property, v: &[f64]| -> Vec<f64> {
        model
            .slots
            .iter()
            .zip(v)
            .filter(|(s, _)| s.0 == k)
            .map(|(_, v)| *v)
            .collect()
    };

    // Weights α_i = 1/σ_i² from the extracted properties' own covariance
    // (floored at 1e-13 of the kind's magnitude, for noise-free data).
    let mut floor = [0.0f64; 4];
    for k in Property::ALL {
        let (r, _) = rms(of_kind(k, &values).into_iter());
        floor[k.index()] = (1e-13 * r).max(1e-300);
    }
    let mut blocks_cov: Vec<(usize, Vec<f64>)> = Vec::new();
    let mut var = Vec::with_capacity(m);
    for (d, (_, range, _, _)) in data.displacements.iter().zip(&model.blocks) {
        let k = range.len();
        if d.covariance.len() != k * k {
            return Err(Error::input(format!(
                "fit: the properties at ΔZ = {} have a covariance of {} entries; allowed: {} ({k} × {k})",
                d.dz,
                d.covariance.len(),
                k * k
            )));
        }
        for (a, slot) in range.clone().enumerate() {
            let f = floor[model.slots[slot].0.index()];
            var.push(d.covariance[a * k + a].max(f * f));
        }
        blocks_cov.push((range.start, d.covariance.clone()));
    }
    // The prior of the axis correction: the extracted axis is itself a
    // measurement, δ = 0 ± its uncertainty. It keeps a misalignment the model
    // lacks (a tilt) from being absorbed by δ.
    let sigma_axis = data.axis_uncertainty.max(1e-15);
    values.push(0.0);
    var.push(sigma_axis * sigma_axis);
    blocks_cov.push((m, vec![sigma_axis * sigma_axis]));
    let w: Vec<f64> = var.iter().map(|v| 1.0 / v).collect();
    // Two starts: the camera given, and one read off the data (closed
    // forms of the afocal ECA); the solution with the smaller cost wins, so
    // that a poor guess in the config does not end in a local minimum.
    let mut starts = vec![p0];
    if let Some(q) = data_start(&camera, data, &model, &values)
        && model.eval(&q).is_some()
    {
        starts.push(q);
    }
    let mut best: Option<(DVector<f64>, f64, usize)> = None;
    let mut failure = None;
    for start in starts {
        let problem = Problem {
            model: &model,
            data: &values,
            sqrt_w: w.iter().map(|w| w.sqrt()).collect(),
            steps,
            p: DVector::from_row_slice(&start),
        };
        let (solved, report) = LevenbergMarquardt::new()
            .with_patience(200)
            .minimize(problem);
        let ok = report.termination.was_successful()
            || matches!(
                report.termination,
                TerminationReason::NoImprovementPossible(_)
            );
        if !ok || model.eval(solved.p.as_slice()).is_none() {
            failure = Some(format!(
                "{:?} after {} evaluations",
                report.termination, report.number_of_evaluations
            ));
            continue;
        }
        let cost = report.objective_function;
        if best.as_ref().is_none_or(|b| cost < b.1) {
            best = Some((solved.p, cost, report.number_of_evaluations));
        }
    }
    let Some((p, _, evaluations)) = best else {
        return Err(Error::failure(format!(
            "fit: the solver did not converge ({}); allowed: start values nearer the camera (--set main_lens.focal_length=…) or data that fit the model",
            failure.unwrap_or_default()
        )));
    };
    let a = analyse(&model, p.as_slice(), &steps, &w, &values)?;
    // Sandwich covariance: B⁻¹ (Σ_blocks Jᵀ W C W J) B⁻¹, B = Jᵀ W J, scaled
    // up by the residual variance s² when the model fits worse than the
    // propagated noise says.
    let mut meat = DMatrix::<f64>::zeros(NP, NP);
    for (start, c) in &blocks_cov {
        let k = (c.len() as f64).sqrt().round() as usize;
        let jw = DMatrix::from_fn(k, NP, |r, q| a.j[(start + r, q)] * w[start + r]);
        let cm = DMatrix::from_row_slice(k, k, c);
        meat += jw.transpose() * cm * &jw;
    }
    let cov = &a.binv * meat * &a.binv;
    let dof = m + 1 - NP;
    let s2 = a.ssr / dof as f64;
    let std = |k: usize| (s2.max(1.0) * cov[(k, k)].max(0.0)).sqrt();
    let sigma: [f64; 4] = Property::ALL.map(|k| {
        rms(model
            .slots
            .iter()
            .zip(&var)
            .filter(|(s, _)| s.0 == k)
            .map(|(_, v)| v.sqrt()))
        .0
    });
    let mut estimates = [Estimate {
        key: "",
        value: 0.0,
        uncertainty: 0.0,
    }; 4];
    for (k, e) in estimates.iter_mut().enumerate() {
        *e = Estimate {
            key: PARAMETERS[k],
            value: p[k],
            uncertainty: std(k),
        };
    }
    let axis = Estimate {
        key: "axis",
        value: data.axis_angle + p[4],
        uncertainty: std(4),
    };
    let fitted = a.fitted;
    let residuals = Property::ALL
        .iter()
        .map(|&k| {
            let sc = k.output_scale();
            let r: Vec<f64> = of_kind(k, &values)
                .iter()
                .zip(of_kind(k, &fitted))
                .map(|(v, f)| (v - f) * sc)
                .collect();
            let (rms, count) = rms(r.iter().copied());
            PropertyResidual {
                property: k,
                count,
                rms,
                max_abs: r.iter().fold(0.0, |a, b| a.max(b.abs())),
                sigma: sigma[k.index()] * sc,
            }
        })
        .collect();
    let data_out = model
        .slots
        .iter()
        .zip(fitted.iter().zip(&values))
        .map(|(&(property, dz, e), (&fitted, &measured))| Datum {
            property,
            dz,
            subview: e.map(|e| model.elements[e].subview),
            measured,
            fitted,
        })
        .collect();
    let camera = model
        .spec(&p.as_slice()[..4])
        .ok_or_else(|| Error::failure("fit: the solution is not a valid camera"))?;
    Ok(FitReport {
        estimates,
        axis,
        axis_correction: p[4],
        residuals,
        data: data_out,
        elements: model.elements.clone(),
        camera,
        residual_variance: s2,
        degrees_of_freedom: dof,
        evaluations,
    })
}

/// A start read off the data with the afocal closed forms: a sub-view's
/// centre is at `x = f_H (x_t − x_v)/b` (its parallel in-camera bundle meets
/// the front focal plane there), the centres lie on `z = H_z + L_H + f_H`, and
/// the best-focus plane P_W, the image of the MLA, lies `f_H²/(H_z − f_H)`
/// beyond them. A linear fit of the centres' x against `(x_t − x_v)/b` gives
/// f_H and t_p; the centres' z and the best-focus z give H_z and L_H.
fn data_start(
    camera: &eca_core::Camera,
    data: &Extracted,
    model: &Model<'_>,
    values: &[f64],
) -> Option<[f64; NP]> {
    let b = camera.sensor_distance();
    let (mut n, mut su, mut sx, mut suu, mut sux) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (slot, v) in model.slots.iter().zip(values) {
        if let (Property::CentreX, Some(e)) = (slot.0, slot.2) {
            let (t, px) = model.elements[e].first;
            let u = (camera.lens_centre(t) - camera.pixel_centre(px)) / b;
            n += 1.0;
            su += u;
            sx += v;
            suu += u * u;
            sux += u * v;
        }
    }
    let den = n * suu - su * su;
    if den.abs() <= 1e-300 {
        return None;
    }
    let f = (n * sux - su * sx) / den;
    let intercept = (sx - f * su) / n;
    let shift = camera.shift() + intercept * b / f;
    let (mut h0, mut l) = (0.0, 0.0);
    for d in &data.displacements {
        let cz = d.subviews.iter().map(|s| s.centre_z).sum::<f64>() / d.subviews.len() as f64;
        let h = f + f * f / (d.best_focus_z - cz);
        h0 += h - d.dz;
        l += cz - h - f;
    }
    let k = data.displacements.len() as f64;
    let q = [f, l / k, h0 / k, shift, 0.0];
    q.iter().all(|v| v.is_finite()).then_some(q)
}

/// The linearised problem at a solution.
struct Analysis {
    fitted: Vec<f64>,
    /// The model's Jacobian (unweighted).
    j: DMatrix<f64>,
    /// `(Jᵀ W J)⁻¹`.
    binv: DMatrix<f64>,
    /// `Σ α (fitted − data)²`.
    ssr: f64,
}

/// Jacobian, normal matrix and its inverse at `p`; a singular or nearly
/// singular normal matrix is degenerate data (bad input).
fn analyse(
    model: &Model<'_>,
    p: &[f64],
    steps: &[f64; NP],
    w: &[f64],
    values: &[f64],
) -> Result<Analysis> {
    let names = || {
        let mut n = PARAMETERS.to_vec();
        n.push("the optical axis");
        n
    };
    let fitted = model.eval(p).ok_or_else(|| {
        Error::failure(
            "fit: the solution is not a valid camera; allowed: start values nearer the camera",
        )
    })?;
    let j = jacobian(model, p, steps)
        .ok_or_else(|| Error::failure("fit: no Jacobian at the solution"))?;
    let mut jw = j.clone();
    for (mut row, w) in jw.row_iter_mut().zip(w) {
        row *= w.sqrt();
    }
    let normal = jw.transpose() * &jw;
    let scale: Vec<f64> = (0..NP).map(|k| normal[(k, k)].sqrt()).collect();
    for (k, s) in scale.iter().enumerate() {
        if !s.is_finite() || *s <= 0.0 {
            return Err(Error::input(format!(
                "--rays: degenerate data: {} does not change the model at these data; allowed: data that determine all of {}",
                names()[k],
                names().join(", ")
            )));
        }
    }
    let corr = DMatrix::from_fn(NP, NP, |a, b| normal[(a, b)] / (scale[a] * scale[b]));
    let eig = corr.clone().symmetric_eigen();
    let (imin, lmin) =
        eig.eigenvalues
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |acc, (i, l)| if l < acc.1 { (i, l) } else { acc },
            );
    if lmin.is_nan() || lmin <= 1e-12 {
        let v = eig.eigenvectors.column(imin);
        let worst = (0..NP)
            .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
            .unwrap_or(0);
        return Err(Error::input(format!(
            "--rays: degenerate data: {} cannot be told apart from the other parameters (smallest normalised eigenvalue {lmin:.1e}); allowed: data that determine all of {} (several displacements and sub-views)",
            names()[worst],
            names().join(", ")
        )));
    }
    let cov_corr = corr
        .try_inverse()
        .ok_or_else(|| Error::input("--rays: degenerate data: the normal matrix is singular"))?;
    let binv = DMatrix::from_fn(NP, NP, |a, b| cov_corr[(a, b)] / (scale[a] * scale[b]));
    let ssr = fitted
        .iter()
        .zip(values)
        .zip(w)
        .map(|((f, v), w)| w * (f - v).powi(2))
        .sum();
    Ok(Analysis {
        fitted,
        j,
        binv,
        ssr,
    })
}

impl FitReport {
    /// The fitted model's values of a property for one sub-view (or the
    /// best-focus plane, `subview = None`) at each displacement of `dz`
    /// (API units); `None` where undefined. Used for the fitted curves of
    /// the plot.
    pub fn model_curve(
        &self,
        property: Property,
        subview: Option<u32>,
        dz: &[f64],
    ) -> Vec<Option<f64>> {
        let camera = self.camera.validate().ok();
        let h0 = camera
            .as_ref()
            .and_then(|c| c.main_lens())
            .map(|m| m.position);
        let e = match subview {
            Some(s) => self.elements.iter().find(|e| e.subview == s),
            None => self.elements.first(),
        };
        dz.iter()
            .map(|d| {
                let cam = camera.as_ref()?.with_main_lens_position(h0? + d).ok()?;
                let g = predict(&Eca::new(&cam), e?)?;
                // In the frame of the extracted properties (see `Model::eval`;
                // the best-focus points' mean x is taken as 0 here).
                let (sd, cd) = self.axis_correction.sin_cos();
                let (v, pw) = in_frame(&g, sd, cd, None)?;
                Some(match property {
                    Property::BestFocusZ => pw,
                    p => v[p.index()],
                })
            })
            .collect()
    }
}
