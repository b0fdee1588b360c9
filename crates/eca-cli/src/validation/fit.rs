//! The global weighted least-squares fit of the main lens (paper Sec. VI-B,
//! eq. 11): find the parameters `p` = (f_H, L_H, H_z at ΔZ = 0, t_p) that
//! minimise `Σ_i α_i g_i(p)²`, `g_i = Data_i − Model_i(p)`, over the
//! extracted properties of every included sub-view and displacement: the
//! centre of perspective (x and z), the view direction, and the z of the
//! best-focus plane. `Model_i(p)` is the ECA of the camera with these
//! main-lens parameters ([`eca_core::Eca`], the analytic closed forms).
//!
//! **Weights** `α_i`: one per property kind, the inverse of that kind's
//! residual variance, found by iteration (a first pass weighs each kind by
//! the inverse spread of its data). With these weights the residuals are
//! standardised, which is what the uncertainties below assume.
//!
//! **Uncertainties**: the standard uncertainty of each parameter is the
//! square root of the diagonal of `s² (Jᵀ W J)⁻¹` at the solution, `J` the
//! Jacobian of the model (central differences), `W = diag(α)`, and
//! `s² = Σ α g² / (m − 4)` the residual variance (m residuals).
//!
//! **Solver**: Levenberg–Marquardt (the `levenberg-marquardt` crate, MINPACK's
//! algorithm), started from the camera description given.
//!
//! The fit needs an afocal camera with a Q_W-centred ECA (`b = f_p`), like
//! the paper's Lytro: its sub-views are the ECA cameras and the best-focus
//! plane is P_W.

use eca_core::{CameraSpec, Eca, EcaKind};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use super::extract::Extracted;
use crate::error::{CliError, Result};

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
    /// The σ of the weight, `α = 1/σ²`.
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

/// The model's properties of one sub-view for the camera `cam` (the main
/// lens already at its place): `[centre x, centre z, view direction]` and
/// the best-focus z (P_W), through the general optical-train path of the
/// core ([`Eca::element_of`]). `None` when a point is at infinity.
fn predict(eca: &Eca, e: &SubviewElements) -> Option<([f64; 3], f64)> {
    let a = eca.element_of(e.first.0, e.first.1);
    let b = eca.element_of(e.last.0, e.last.1);
    let (cx, cz) = a.pixel_centre.to_cartesian()?;
    let (ax, az) = a.dmu_centre.to_cartesian()?;
    let (bx, _) = b.dmu_centre.to_cartesian()?;
    // The line from the centre to the centre of the virtual-sensor extent
    // on P_W (DESIGN.md §3, view direction).
    let vd = ((0.5 * (ax + bx) - cx) / (az - cz)).atan();
    let out = ([cx, cz, vd], az);
    (out.0.iter().all(|v| v.is_finite()) && az.is_finite()).then_some(out)
}

/// The model: the ECA of `base` with the main lens and shift of `p`.
struct Model<'a> {
    base: &'a CameraSpec,
    /// (property, dz, index into `elements` or `None` for best focus) per residual.
    slots: Vec<(Property, f64, Option<usize>)>,
    elements: Vec<SubviewElements>,
    /// Displacements in order, each with the range of its slots.
    blocks: Vec<(f64, std::ops::Range<usize>)>,
}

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
    fn eval(&self, p: &[f64]) -> Option<Vec<f64>> {
        let spec = self.spec(p)?;
        let camera = spec.validate().ok()?;
        let mut out = vec![0.0; self.slots.len()];
        for (dz, range) in &self.blocks {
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
                                let (v, z) = predict(&eca, &self.elements[s])?;
                                cache = Some((s, v, z));
                                (v, z)
                            }
                        };
                        pw = Some(z);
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
    steps: [f64; 4],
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
fn jacobian(model: &Model<'_>, p: &[f64], steps: &[f64; 4]) -> Option<DMatrix<f64>> {
    let m = model.slots.len();
    let centre = model.eval(p);
    let mut j = DMatrix::zeros(m, 4);
    for k in 0..4 {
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
/// use eca_cli::validation::{extract::{extract, ExtractOptions}, fit::fit, rays::{simulate, SimulateOptions}};
/// let truth = eca_cli::config::load(Some("lytro-f01"), None, &[])?.spec;
/// let opts = SimulateOptions { displacements: vec![0.0, 2.0, 4.0], ..Default::default() };
/// let rays = simulate(&truth.validate().unwrap(), &opts)?;
/// let props = extract(&rays, ExtractOptions::default())?;
/// let mut start = truth.clone();
/// start.set("main_lens.focal_length", 23.0).unwrap();
/// let report = fit(&start, &props)?;
/// let f = report.get("main_lens.focal_length").unwrap();
/// assert!((f.value - 25.21).abs() < 1e-6 * 25.21);
/// # Ok::<(), eca_cli::error::CliError>(())
/// ```
pub fn fit(start: &CameraSpec, data: &Extracted) -> Result<FitReport> {
    let camera = start.validate().map_err(|e| {
        CliError::input(format!(
            "fit: start camera: {}",
            crate::config::spec_error_message(&e)
        ))
    })?;
    let main = camera.main_lens().ok_or_else(|| {
        CliError::input(
            "fit: the camera has no [main_lens] section; allowed: a camera with a main lens",
        )
    })?;
    let eca = Eca::new(&camera);
    if eca.kind() != EcaKind::AfocalQw {
        return Err(CliError::input(format!(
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
            return Err(CliError::input(format!(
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
                CliError::input(format!(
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
        blocks.push((d.dz, start_slot..slots.len()));
    }
    let m = slots.len();
    if m <= PARAMETERS.len() {
        return Err(CliError::input(format!(
            "--rays: {m} extracted properties are too few to fit {} parameters; allowed: more sub-views or displacements",
            PARAMETERS.len()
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
    ];
    let steps = [
        1e-6 * main.focal_length.abs(),
        1e-6 * main
            .principal_plane_separation
            .abs()
            .max(main.focal_length.abs()),
        1e-6 * main.position.abs().max(main.focal_length.abs()),
        1e-6 * camera.mla_pitch(),
    ];
    if model.eval(&p0).is_none() {
        return Err(CliError::input(
            "fit: the start camera gives no finite centres or best-focus plane at these displacements; allowed: start values of a camera whose ECA centres are finite",
        ));
    }

    // First-pass weights: the inverse spread of each kind's data.
    let kind_values = |k: Property| {
        model
            .slots
            .iter()
            .zip(&values)
            .filter(move |(s, _)| s.0 == k)
            .map(|(_, v)| *v)
    };
    let mut sigma = [1.0f64; 4];
    let mut floor = [0.0f64; 4];
    for k in Property::ALL {
        let (r, n) = rms(kind_values(k));
        let mean = kind_values(k).sum::<f64>() / n.max(1) as f64;
        let (spread, _) = rms(kind_values(k).map(|v| v - mean));
        floor[k.index()] = 1e-13 * r.max(1e-300);
        sigma[k.index()] = spread.max(1e-6 * r).max(floor[k.index()]).max(1e-300);
    }

    let mut p = DVector::from_row_slice(&p0);
    let mut evaluations = 0;
    for _pass in 0..4 {
        let sqrt_w: Vec<f64> = model
            .slots
            .iter()
            .map(|s| 1.0 / sigma[s.0.index()])
            .collect();
        let problem = Problem {
            model: &model,
            data: &values,
            sqrt_w,
            steps,
            p: p.clone(),
        };
        let (solved, report) = LevenbergMarquardt::new()
            .with_patience(200)
            .minimize(problem);
        evaluations = report.number_of_evaluations;
        let ok = report.termination.was_successful()
            || matches!(
                report.termination,
                TerminationReason::NoImprovementPossible(_)
            );
        if !ok {
            return Err(CliError::failure(format!(
                "fit: the solver did not converge ({:?} after {} evaluations); allowed: start values nearer the camera (--set main_lens.focal_length=…) or data that fit the model",
                report.termination, report.number_of_evaluations
            )));
        }
        p = solved.p;
        // New weights: each kind's residual variance.
        let fitted = model.eval(p.as_slice()).ok_or_else(|| {
            CliError::failure(
                "fit: the solution is not a valid camera; allowed: start values nearer the camera",
            )
        })?;
        for k in Property::ALL {
            let (r, _) = rms(model
                .slots
                .iter()
                .zip(fitted.iter().zip(&values))
                .filter(|(s, _)| s.0 == k)
                .map(|(_, (f, v))| f - v));
            sigma[k.index()] = r.max(floor[k.index()]).max(1e-300);
        }
    }

    // Uncertainties at the solution.
    let fitted = model
        .eval(p.as_slice())
        .ok_or_else(|| CliError::failure("fit: the solution is not a valid camera"))?;
    let j = jacobian(&model, p.as_slice(), &steps)
        .ok_or_else(|| CliError::failure("fit: no Jacobian at the solution"))?;
    let w: Vec<f64> = model
        .slots
        .iter()
        .map(|s| sigma[s.0.index()].powi(-2))
        .collect();
    let mut jw = j.clone();
    for (mut row, w) in jw.row_iter_mut().zip(&w) {
        row *= w.sqrt();
    }
    let normal = jw.transpose() * &jw;
    let scale: Vec<f64> = (0..4).map(|k| normal[(k, k)].sqrt()).collect();
    for (k, s) in scale.iter().enumerate() {
        if !s.is_finite() || *s <= 0.0 {
            return Err(CliError::input(format!(
                "--rays: degenerate data: {} does not change the model at these data; allowed: data that determine all of {}",
                PARAMETERS[k],
                PARAMETERS.join(", ")
            )));
        }
    }
    let corr = DMatrix::from_fn(4, 4, |a, b| normal[(a, b)] / (scale[a] * scale[b]));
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
        let worst = (0..4)
            .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
            .unwrap_or(0);
        return Err(CliError::input(format!(
            "--rays: degenerate data: {} cannot be told apart from the other parameters (smallest normalised eigenvalue {lmin:.1e}); allowed: data that determine all of {} (e.g. several displacements and sub-views)",
            PARAMETERS[worst],
            PARAMETERS.join(", ")
        )));
    }
    let cov_corr = corr
        .try_inverse()
        .ok_or_else(|| CliError::input("--rays: degenerate data: the normal matrix is singular"))?;
    let ssr: f64 = fitted
        .iter()
        .zip(&values)
        .zip(&w)
        .map(|((f, v), w)| w * (f - v).powi(2))
        .sum();
    let dof = m - PARAMETERS.len();
    let s2 = ssr / dof as f64;
    let mut estimates = [Estimate {
        key: "",
        value: 0.0,
        uncertainty: 0.0,
    }; 4];
    for k in 0..4 {
        estimates[k] = Estimate {
            key: PARAMETERS[k],
            value: p[k],
            uncertainty: (s2 * cov_corr[(k, k)]).sqrt() / scale[k],
        };
    }
    let residuals = Property::ALL
        .iter()
        .map(|&k| {
            let sc = k.output_scale();
            let r: Vec<f64> = model
                .slots
                .iter()
                .zip(fitted.iter().zip(&values))
                .filter(|(s, _)| s.0 == k)
                .map(|(_, (f, v))| (v - f) * sc)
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
        .spec(p.as_slice())
        .ok_or_else(|| CliError::failure("fit: the solution is not a valid camera"))?;
    Ok(FitReport {
        estimates,
        residuals,
        data: data_out,
        elements: model.elements.clone(),
        camera,
        residual_variance: s2,
        degrees_of_freedom: dof,
        evaluations,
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
                let (v, pw) = predict(&Eca::new(&cam), e?)?;
                Some(match property {
                    Property::BestFocusZ => pw,
                    p => v[p.index()],
                })
            })
            .collect()
    }
}
