//! Validation against ray data (paper Sec. VI): `simulate_rays` and `fit`,
//! the `eca simulate-rays` and `eca fit` commands on the same `eca-fit`
//! functions.

use eca_core::model::Description as CoreDescription;
use eca_fit::rays::{self, Ray, SimulateOptions};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{Description, config_error};

/// An `eca-fit` error: bad input as a `ConfigError`, anything else (a
/// solver that does not converge) as a `RuntimeError`.
fn fit_error(py: Python<'_>, e: &eca_io::Error) -> PyErr {
    match e.kind() {
        eca_io::ErrorKind::Input => config_error(py, e),
        _ => PyRuntimeError::new_err(e.message().to_owned()),
    }
}

/// The micro-lens camera of a description (simulation and fit are defined
/// on the paper's model).
fn camera_spec<'a>(d: &'a Description, what: &str) -> PyResult<&'a eca_core::CameraSpec> {
    match &d.desc {
        CoreDescription::MicroLens(s) => Ok(s),
        CoreDescription::Design(_) => Err(PyValueError::new_err(format!(
            "{what}: needs a micro-lens camera ([sensor], [mla], [main_lens]); this is a general \
             design"
        ))),
    }
}

fn sigma(v: f64, what: &str) -> PyResult<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!(
            "{what} = {v} is out of range; allowed: a finite value >= 0"
        )))
    }
}

/// The world ray of every pixel of the first-order model at each main-lens
/// displacement (mm, added to `main_lens.position`), as a dict of arrays
/// keyed by the rays CSV columns of `eca simulate-rays`: `dz_mm`,
/// `subview`, `pixel`, `sensor_pixel`, `x_mm`, `z_mm`, `dir_x`, `dir_z`.
/// Gaussian noise of `noise` mm on the points and `noise_angle_deg` on the
/// directions (default: `noise` read as radians, as the command does), from
/// a seeded generator; `tilt_deg` tilts the main lens about its back
/// principal point (paper Sec. VI-A).
#[pyfunction]
#[pyo3(signature = (description, displacements, *, noise=0.0, noise_angle_deg=None, seed=0, tilt_deg=0.0))]
pub(crate) fn simulate_rays<'py>(
    py: Python<'py>,
    description: &Description,
    displacements: &Bound<'py, PyAny>,
    noise: f64,
    noise_angle_deg: Option<f64>,
    seed: u64,
    tilt_deg: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let displacements = crate::broadcast_flat(py, &[displacements])?
        .1
        .pop()
        .unwrap_or_default();
    if displacements.is_empty() || displacements.len() > 100_000 {
        return Err(PyValueError::new_err(format!(
            "displacements: {} values; allowed: 1 to 100000 finite values (mm)",
            displacements.len()
        )));
    }
    if let Some(bad) = displacements.iter().find(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "displacements: {bad} is not allowed; allowed: finite values (mm)"
        )));
    }
    let position_noise = sigma(noise, "noise")?;
    let direction_noise = match noise_angle_deg {
        Some(d) => sigma(d, "noise_angle_deg")?.to_radians(),
        None => position_noise,
    };
    if !(tilt_deg.is_finite() && tilt_deg.abs() < 45.0) {
        return Err(PyValueError::new_err(format!(
            "tilt_deg = {tilt_deg} is out of range; allowed: a finite angle between -45 and 45"
        )));
    }
    let spec = camera_spec(description, "simulate_rays")?;
    let camera = spec
        .validate()
        .map_err(|e| crate::spec_error(py, &description.origin, &e))?;
    let opts = SimulateOptions {
        displacements,
        position_noise,
        direction_noise,
        seed,
        tilt: tilt_deg.to_radians(),
    };
    let rays = py
        .detach(|| rays::simulate(&camera, &opts))
        .map_err(|e| fit_error(py, &e))?;
    rays_to_dict(py, &rays)
}

/// Rays as the dict of arrays `simulate_rays` returns.
fn rays_to_dict<'py>(py: Python<'py>, rays: &[Ray]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let f = |g: &dyn Fn(&Ray) -> f64| rays.iter().map(g).collect::<Vec<f64>>();
    let i = |g: &dyn Fn(&Ray) -> i64| rays.iter().map(g).collect::<Vec<i64>>();
    out.set_item("dz_mm", PyArray1::from_vec(py, f(&|r| r.dz)))?;
    out.set_item(
        "subview",
        PyArray1::from_vec(py, i(&|r| i64::from(r.subview))),
    )?;
    out.set_item("pixel", PyArray1::from_vec(py, i(&|r| i64::from(r.pixel))))?;
    if rays.iter().all(|r| r.sensor_pixel.is_some()) {
        let v = i(&|r| r.sensor_pixel.map_or(0, i64::from));
        out.set_item("sensor_pixel", PyArray1::from_vec(py, v))?;
    } else {
        let v = f(&|r| r.sensor_pixel.map_or(f64::NAN, f64::from));
        out.set_item("sensor_pixel", PyArray1::from_vec(py, v))?;
    }
    out.set_item("x_mm", PyArray1::from_vec(py, f(&|r| r.point[0])))?;
    out.set_item("z_mm", PyArray1::from_vec(py, f(&|r| r.point[1])))?;
    out.set_item("dir_x", PyArray1::from_vec(py, f(&|r| r.dir[0])))?;
    out.set_item("dir_z", PyArray1::from_vec(py, f(&|r| r.dir[1])))?;
    Ok(out)
}

/// Rays from a path to a rays CSV file or from a dict of arrays with its
/// columns (`sensor_pixel` optional, NaN where unknown), read by the same
/// reader as `eca fit --rays`, so that the same checks and messages apply.
fn read_rays(py: Python<'_>, rays: &Bound<'_, PyAny>) -> PyResult<Vec<Ray>> {
    if let Ok(path) = rays.extract::<std::path::PathBuf>() {
        let what = format!("rays {}", path.display());
        let file = std::fs::File::open(&path).map_err(|e| {
            fit_error(
                py,
                &eca_io::Error::input(format!("{what}: cannot open: {e}")),
            )
        })?;
        return rays::read_csv(file, &what).map_err(|e| fit_error(py, &e));
    }
    let d = rays.cast::<PyDict>().map_err(|_| {
        PyValueError::new_err(
            "rays: allowed a path to a rays CSV file or a dict of arrays (simulate_rays' output)",
        )
    })?;
    let np = py.import("numpy")?;
    let mut names: Vec<&str> = rays::REQUIRED_COLUMNS.to_vec();
    if d.contains("sensor_pixel")? {
        names.push("sensor_pixel");
    }
    let mut cols: Vec<Vec<f64>> = Vec::with_capacity(names.len());
    for name in &names {
        let a = d.get_item(name)?.ok_or_else(|| {
            PyValueError::new_err(format!(
                "rays: missing column `{name}`; required columns: {}",
                rays::REQUIRED_COLUMNS.join(", ")
            ))
        })?;
        let a = np.call_method1("ascontiguousarray", (a, "float64"))?;
        let a = a.call_method0("ravel")?;
        cols.push(
            a.extract::<PyReadonlyArray1<'_, f64>>()?
                .as_array()
                .to_vec(),
        );
    }
    let n = cols[0].len();
    if let Some(k) = cols.iter().position(|c| c.len() != n) {
        return Err(PyValueError::new_err(format!(
            "rays: column `{}` has {} values, `{}` {n}; allowed: columns of one length",
            names[k],
            cols[k].len(),
            names[0]
        )));
    }
    // The columns as CSV text, through the file reader.
    let text = py.detach(|| {
        use std::fmt::Write;
        let mut s = names.join(",");
        s.push('\n');
        for r in 0..n {
            for (k, c) in cols.iter().enumerate() {
                if k > 0 {
                    s.push(',');
                }
                let v = c[r];
                if !(names[k] == "sensor_pixel" && v.is_nan()) {
                    let _ = write!(s, "{v}");
                }
            }
            s.push('\n');
        }
        s
    });
    rays::read_csv(text.as_bytes(), "rays").map_err(|e| fit_error(py, &e))
}

/// The paper's global fit (Sec. VI-B) of the main lens of `description`
/// (its values are the start) to ray data: the four parameters with their
/// standard uncertainties, the optical axis, the residuals per property and
/// every datum. `rays`: a rays CSV path or `simulate_rays`' dict;
/// `exclude`: sub-views left out at each end of the index range.
///
/// Returns a dict: `values` and `uncertainties` (key → mm), `axis_deg` and
/// `axis_uncertainty_deg`, `residuals` (property → dict of `count`, `rms`,
/// `max`, `sigma` in the property's unit), `data` (dict of arrays
/// `property`, `dz_mm`, `subview` (-1 for the best-focus plane),
/// `measured`, `fitted`, in output units: mm and degrees),
/// `residual_variance`, `degrees_of_freedom`, `evaluations` and
/// `description`, the fitted camera as a `Description`.
#[pyfunction]
#[pyo3(signature = (description, rays, *, exclude=0))]
pub(crate) fn fit<'py>(
    py: Python<'py>,
    description: &Description,
    rays: &Bound<'py, PyAny>,
    exclude: u32,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = camera_spec(description, "fit")?;
    spec.validate()
        .map_err(|e| crate::spec_error(py, &description.origin, &e))?;
    let rays = read_rays(py, rays)?;
    let report = py
        .detach(|| {
            let props = eca_fit::extract::extract(
                &rays,
                eca_fit::extract::ExtractOptions {
                    exclude,
                    axis: None,
                },
            )?;
            eca_fit::fit::fit(spec, &props)
        })
        .map_err(|e| fit_error(py, &e))?;
    let out = PyDict::new(py);
    let values = PyDict::new(py);
    let sigmas = PyDict::new(py);
    for e in &report.estimates {
        values.set_item(e.key, e.value)?;
        sigmas.set_item(e.key, e.uncertainty)?;
    }
    out.set_item("values", values)?;
    out.set_item("uncertainties", sigmas)?;
    out.set_item("axis_deg", report.axis.value.to_degrees())?;
    out.set_item("axis_uncertainty_deg", report.axis.uncertainty.to_degrees())?;
    let residuals = PyDict::new(py);
    for r in &report.residuals {
        let d = PyDict::new(py);
        d.set_item("count", r.count)?;
        d.set_item("rms", r.rms)?;
        d.set_item("max", r.max_abs)?;
        d.set_item("sigma", r.sigma)?;
        residuals.set_item(r.property.name(), d)?;
    }
    out.set_item("residuals", residuals)?;
    let data = PyDict::new(py);
    let names: Vec<&str> = report.data.iter().map(|d| d.property.name()).collect();
    data.set_item("property", names)?;
    let col =
        |g: &dyn Fn(&eca_fit::fit::Datum) -> f64| report.data.iter().map(g).collect::<Vec<f64>>();
    data.set_item("dz_mm", PyArray1::from_vec(py, col(&|d| d.dz)))?;
    let subviews: Vec<i64> = report
        .data
        .iter()
        .map(|d| d.subview.map_or(-1, i64::from))
        .collect();
    data.set_item("subview", PyArray1::from_vec(py, subviews))?;
    data.set_item(
        "measured",
        PyArray1::from_vec(py, col(&|d| d.measured * d.property.output_scale())),
    )?;
    data.set_item(
        "fitted",
        PyArray1::from_vec(py, col(&|d| d.fitted * d.property.output_scale())),
    )?;
    out.set_item("data", data)?;
    out.set_item("residual_variance", report.residual_variance)?;
    out.set_item("degrees_of_freedom", report.degrees_of_freedom)?;
    out.set_item("evaluations", report.evaluations)?;
    let fitted = Description {
        desc: CoreDescription::MicroLens(report.camera.clone()),
        origin: format!("fit of {}", description.origin),
    };
    out.set_item("description", fitted)?;
    Ok(out)
}
