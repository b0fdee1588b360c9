//! The Python package of the ECA toolkit (import name `eca`): the same
//! descriptions, models and tables as the `eca` command, reached through
//! `eca-core` and `eca-io`. The Python layer (`python/eca/__init__.py`)
//! adds keyword defaults, broadcasting and `to_pandas`; every number comes
//! from here.
//!
//! Arrays follow the CLI's columns: a column of `eca cameras` is a 1-D
//! float64 array of the same name (a name column, `dof_status`, is a list of
//! strings); an empty CSV cell (undefined) is NaN; infinities are `±inf`.

use std::path::PathBuf;

mod validation;

use eca_core::model::{AnyEca, Description as CoreDescription, ElementBudget};
use eca_core::properties::Properties;
use eca_io::columns::Column;
use eca_io::config;
use eca_io::tables::{CameraColumn, Cell, DesignColumn, FieldColumn, LatticeColumn, SightColumn};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _eca,
    ConfigError,
    PyValueError,
    "An invalid camera description or value: the message is the `eca` command's; `key`, \
     `value`, `allowed` and `closest` say what it is about (None where unknown)."
);

/// A `ConfigError` from an `eca-io` error, with its details as attributes.
fn config_error(py: Python<'_>, e: &eca_io::Error) -> PyErr {
    let err = ConfigError::new_err(e.message().to_owned());
    let d = e.detail().cloned().unwrap_or_default();
    let v = err.value(py);
    for (name, value) in [
        ("key", d.key),
        ("value", d.value),
        ("allowed", d.allowed),
        ("closest", d.closest),
    ] {
        // Setting attributes on a fresh exception instance cannot fail.
        let _ = v.setattr(name, value);
    }
    err
}

/// A `ConfigError` from a core validation error under `origin`.
fn spec_error(py: Python<'_>, origin: &str, e: &eca_core::SpecError) -> PyErr {
    let io = eca_io::Error::input(format!("{origin}: {e}")).with_detail(config::spec_detail(e));
    config_error(py, &io)
}

/// A validated camera description of either format (a micro-lens camera or
/// a general design). Immutable: `with_values` returns a new one.
#[pyclass(name = "Description", module = "eca", frozen)]
#[derive(Clone)]
struct Description {
    desc: CoreDescription,
    origin: String,
}

impl Description {
    fn checked(py: Python<'_>, desc: CoreDescription, origin: String) -> PyResult<Description> {
        desc.validate().map_err(|e| spec_error(py, &origin, &e))?;
        Ok(Description { desc, origin })
    }
}

#[pymethods]
impl Description {
    /// The description of the preset `name` (see `eca.presets()`).
    #[staticmethod]
    fn from_preset(py: Python<'_>, name: &str) -> PyResult<Description> {
        let (desc, origin) = config::load_preset(name).map_err(|e| config_error(py, &e))?;
        Description::checked(py, desc, origin.to_string())
    }

    /// The description in a TOML or JSON file (by its extension).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Description> {
        let (desc, origin) = config::load_file(&path).map_err(|e| config_error(py, &e))?;
        Description::checked(py, desc, origin.to_string())
    }

    /// The description from a dict with the config file's structure
    /// (sections as nested dicts), checked as a JSON config is.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<Description> {
        let json = py.import("json")?;
        let text: String = json.call_method1("dumps", (d,))?.extract()?;
        let desc = config::parse_json(&text).map_err(|e| config_error(py, &e))?;
        Description::checked(py, desc, "dict".to_owned())
    }

    /// The description as a dict that `from_dict` reads back.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = match &self.desc {
            CoreDescription::MicroLens(s) => serde_json::to_string(s),
            CoreDescription::Design(d) => serde_json::to_string(d),
        }
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// A new, validated description with the values of `mapping` (key →
    /// number, or a name / bool for `eca.pairing`, `eca.afocal_centre`,
    /// `eca.vignetting`, `eca.grouping`), applied as `eca --set` does.
    fn with_values(&self, py: Python<'_>, mapping: &Bound<'_, PyDict>) -> PyResult<Description> {
        let mut desc = self.desc.clone();
        let mut origin = self.origin.clone();
        for (k, v) in mapping.iter() {
            let key: String = k.extract()?;
            let is_int = v.is_instance_of::<pyo3::types::PyInt>();
            let text = if let Ok(b) = v.extract::<bool>() {
                b.to_string()
            } else if let (true, Ok(i)) = (is_int, v.extract::<i64>()) {
                i.to_string()
            } else if let Ok(x) = v.extract::<f64>() {
                if x.is_nan() {
                    "NaN".to_owned()
                } else {
                    format!("{x:?}")
                }
            } else {
                v.extract::<String>()?
            };
            let arg = format!("{key}={text}");
            config::apply_set(&mut desc, &arg).map_err(|e| config_error(py, &e))?;
            origin = format!("--set {arg}");
        }
        // Name the override in the error, as the command does.
        desc.validate().map_err(|e| {
            let param = e.parameter();
            let origin = mapping
                .iter()
                .find_map(|(k, v)| {
                    let k: String = k.extract().ok()?;
                    (k == param).then(|| format!("--set {k}={v}"))
                })
                .unwrap_or(origin.clone());
            spec_error(py, &origin, &e)
        })?;
        Ok(Description {
            desc,
            origin: self.origin.clone(),
        })
    }

    /// The value of the numeric key `key` (None when it is unset).
    fn get(&self, py: Python<'_>, key: &str) -> PyResult<Option<f64>> {
        let r = match &self.desc {
            CoreDescription::MicroLens(s) => s.get(key),
            CoreDescription::Design(d) => d.get(key),
        };
        r.map_err(|e| spec_error(py, &self.origin, &e))
    }

    /// Builds the ECA (the element budget of the command: 16 M two-aperture
    /// elements for the general path).
    fn build(&self, py: Python<'_>) -> PyResult<Eca> {
        let validated = self
            .desc
            .validate()
            .map_err(|e| spec_error(py, &self.origin, &e))?;
        let model = py
            .detach(|| validated.build(ElementBudget::DEFAULT))
            .map_err(|e| spec_error(py, &self.origin, &e))?;
        Ok(Eca {
            model,
            desc: self.desc.clone(),
            origin: self.origin.clone(),
            count: std::sync::OnceLock::new(),
        })
    }

    /// The name of the preset or config.
    #[getter]
    fn name(&self) -> String {
        self.desc.name().to_owned()
    }

    /// What the camera is, in words.
    #[getter]
    fn description(&self) -> String {
        self.desc.description().to_owned()
    }

    /// Where its values come from.
    #[getter]
    fn source(&self) -> String {
        self.desc.source().to_owned()
    }

    /// `"micro-lens"` or `"design"`.
    #[getter]
    fn format(&self) -> &'static str {
        match self.desc {
            CoreDescription::MicroLens(_) => "micro-lens",
            CoreDescription::Design(_) => "design",
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "<eca.Description {} ({}, from {})>",
            self.desc.name(),
            self.format(),
            self.origin
        )
    }
}

/// The arrays broadcast together: their common shape and each, flattened,
/// as float64 values.
fn broadcast_flat<'py>(
    py: Python<'py>,
    arrays: &[&Bound<'py, PyAny>],
) -> PyResult<(Bound<'py, PyAny>, Vec<Vec<f64>>)> {
    let np = py.import("numpy")?;
    let as_f64: Vec<Bound<'py, PyAny>> = arrays
        .iter()
        .map(|a| np.call_method1("asarray", (a, "float64")))
        .collect::<PyResult<_>>()?;
    let all = np.call_method1("broadcast_arrays", pyo3::types::PyTuple::new(py, as_f64)?)?;
    let shape = all.get_item(0)?.getattr("shape")?;
    let flat = (0..arrays.len())
        .map(|k| {
            let a = np.call_method1(
                "ascontiguousarray",
                (all.get_item(k)?.call_method0("ravel")?,),
            )?;
            Ok(a.extract::<PyReadonlyArray1<'py, f64>>()?
                .as_array()
                .to_vec())
        })
        .collect::<PyResult<_>>()?;
    Ok((shape, flat))
}

/// The columns of a table: `columns` by name, or every column.
fn select<C: Column>(what: &str, columns: Option<Vec<String>>) -> PyResult<Vec<C>> {
    pick(what, C::ALL, C::name, columns)
}

/// The entries of `all` named by `columns` (every one for `None`), with
/// the CLI's message for an unknown name.
fn pick<T: Copy>(
    what: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
    columns: Option<Vec<String>>,
) -> PyResult<Vec<T>> {
    let Some(names) = columns else {
        return Ok(all.to_vec());
    };
    names
        .iter()
        .map(|n| {
            all.iter().copied().find(|&c| name(c) == n).ok_or_else(|| {
                let known: Vec<&str> = all.iter().map(|&c| name(c)).collect();
                let hint = eca_core::spec::closest_key(n, &known)
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                PyValueError::new_err(format!(
                    "{what}: unknown column `{n}`{hint}; allowed: {}",
                    known.join(", ")
                ))
            })
        })
        .collect()
}

/// The widest name a name column holds (`dof_status`: `hyperfocal`).
const NAME_WIDTH: usize = 10;

/// A name column as a NumPy unicode array (`<U10`) of `shape` (the empty
/// string where a cell has no name).
fn names_array<'py>(
    py: Python<'py>,
    names: &[Option<&'static str>],
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    use numpy::PyFixedUnicode;
    let mut made: Vec<(&'static str, PyFixedUnicode<NAME_WIDTH>)> = Vec::new();
    let mut code = |name: &'static str| -> PyResult<PyFixedUnicode<NAME_WIDTH>> {
        if let Some((_, c)) = made.iter().find(|(n, _)| *n == name) {
            return Ok(*c);
        }
        let c = fixed_name(name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "the name {name:?} is longer than {NAME_WIDTH} characters"
            ))
        })?;
        made.push((name, c));
        Ok(c)
    };
    let cells = names
        .iter()
        .map(|n| match n {
            Some(n) => code(n),
            None => Ok(PyFixedUnicode([0; NAME_WIDTH])),
        })
        .collect::<PyResult<Vec<_>>>()?;
    let arr = PyArray1::from_vec(py, cells);
    Ok(numpy::PyArrayMethods::reshape(&arr, shape)?.into_any())
}

/// Cells by column: a float64 array, or a unicode array for a name
/// column.
fn columns_to_dict<'py>(
    py: Python<'py>,
    names: &[&'static str],
    cells: Vec<Vec<Cell>>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (name, col) in names.iter().zip(cells) {
        if col.iter().any(|c| matches!(c, Cell::Text(_))) {
            let texts: Vec<Option<&'static str>> = col
                .iter()
                .map(|c| match c {
                    Cell::Text(t) => Some(*t),
                    _ => None,
                })
                .collect();
            out.set_item(name, names_array(py, &texts, &[texts.len()])?)?;
        } else if !col.is_empty()
            && col
                .iter()
                .all(|c| matches!(c, Cell::Count(_) | Cell::Int(_)))
        {
            // Counts and indices, every one defined: an integer array.
            let ints: Vec<i64> = col
                .iter()
                .map(|c| match *c {
                    Cell::Count(v) => i64::try_from(v).unwrap_or(i64::MAX),
                    Cell::Int(v) => v,
                    _ => 0,
                })
                .collect();
            out.set_item(name, PyArray1::from_vec(py, ints))?;
        } else if !col.is_empty() && col.iter().all(|c| matches!(c, Cell::Bool(_))) {
            let flags: Vec<bool> = col.iter().map(|c| matches!(c, Cell::Bool(true))).collect();
            out.set_item(name, PyArray1::from_vec(py, flags))?;
        } else {
            let v: Vec<f64> = col.iter().map(|c| c.as_f64().unwrap_or(f64::NAN)).collect();
            out.set_item(name, PyArray1::from_vec(py, v))?;
        }
    }
    Ok(out)
}

/// A column of the camera table: the section table's, a general design's
/// extras, or a lattice's.
#[derive(Clone, Copy)]
enum Col {
    Cam(CameraColumn),
    Design(DesignColumn),
    Lattice(LatticeColumn),
}

impl Col {
    fn name(self) -> &'static str {
        match self {
            Col::Cam(c) => c.name(),
            Col::Design(c) => c.name(),
            Col::Lattice(c) => c.name(),
        }
    }
}

/// Every column of `model`'s camera table, in the CLI's order.
fn all_columns(model: &AnyEca) -> Vec<Col> {
    match model {
        AnyEca::Lattice(_) => LatticeColumn::ALL
            .iter()
            .map(|&c| Col::Lattice(c))
            .collect(),
        AnyEca::Design(_) => CameraColumn::ALL
            .iter()
            .map(|&c| Col::Cam(c))
            .chain(DesignColumn::ALL.iter().map(|&c| Col::Design(c)))
            .collect(),
        _ => CameraColumn::ALL.iter().map(|&c| Col::Cam(c)).collect(),
    }
}

/// The camera table of a model: its columns and, per column, the cells of
/// every camera (computed without the GIL).
struct Table {
    cols: Vec<Col>,
}

impl Table {
    fn of(model: &AnyEca, columns: Option<Vec<String>>) -> PyResult<Table> {
        let cols = pick("cameras", &all_columns(model), Col::name, columns)?;
        Ok(Table { cols })
    }

    fn names(&self) -> Vec<&'static str> {
        self.cols.iter().map(|c| c.name()).collect()
    }

    /// What the core computes per camera for these columns.
    fn properties(&self) -> Properties {
        self.cols.iter().fold(Properties::NONE, |p, c| match c {
            Col::Cam(c) => p | c.property(),
            _ => p,
        })
    }

    /// Cells by column for every camera of `model`.
    fn cells(&self, model: &AnyEca) -> Vec<Vec<Cell>> {
        let mut out = vec![Vec::with_capacity(model.len()); self.cols.len()];
        self.fill(model, |_, k, cell| out[k].push(cell));
        out
    }

    /// Calls `put(row, column, cell)` for every camera of `model` (rows in
    /// camera order) and every column of the table.
    fn fill(&self, model: &AnyEca, mut put: impl FnMut(usize, usize, Cell)) {
        let mut row = |r: usize, cells: &mut dyn FnMut(Col) -> Cell| {
            for (k, &c) in self.cols.iter().enumerate() {
                put(r, k, cells(c));
            }
        };
        match model {
            AnyEca::Lattice(l) => {
                for (r, cam) in l.cameras().enumerate() {
                    row(r, &mut |c| match c {
                        Col::Lattice(c) => eca_io::tables::lattice_value(c, &cam),
                        _ => Cell::Empty,
                    });
                }
            }
            AnyEca::Design(d) => {
                for (i, dc) in d.cameras().iter().enumerate() {
                    row(i, &mut |c| match c {
                        Col::Cam(c) => eca_io::tables::camera_value(
                            c,
                            i,
                            Some(&dc.camera),
                            &dc.camera.depth_of_field,
                        ),
                        Col::Design(c) => eca_io::tables::design_value(c, dc),
                        Col::Lattice(_) => Cell::Empty,
                    });
                }
            }
            m => {
                let props = self.properties();
                // A micro-lens ECA's cameras come a block at a time.
                let cams: Box<dyn Iterator<Item = eca_core::VirtualCamera>> = match m {
                    AnyEca::MicroLens(e) => Box::new(e.cameras_selected(props)),
                    m => Box::new((0..m.len()).filter_map(|i| m.camera_selected(i, props))),
                };
                for (i, cam) in cams.enumerate() {
                    row(i, &mut |c| match c {
                        Col::Cam(c) => {
                            eca_io::tables::camera_value(c, i, Some(&cam), &cam.depth_of_field)
                        }
                        _ => Cell::Empty,
                    });
                }
            }
        }
    }
}

/// The ECA of a camera: its virtual cameras, planes, existence, field and
/// sweeps.
#[pyclass(name = "Eca", module = "eca", frozen)]
struct Eca {
    model: AnyEca,
    desc: CoreDescription,
    origin: String,
    /// The number of cameras, counted once (a lattice's slots may be empty).
    count: std::sync::OnceLock<usize>,
}

#[pymethods]
impl Eca {
    /// The number of virtual cameras (the rows of `cameras()`).
    fn __len__(&self, py: Python<'_>) -> usize {
        *self.count.get_or_init(|| match &self.model {
            AnyEca::Lattice(l) => py.detach(|| l.cameras().count()),
            m => m.len(),
        })
    }

    /// `"micro-lens"` (the paper's lazy model), `"design"` (the general
    /// path) or `"lattice"` (a two-dimensional lattice).
    #[getter]
    fn engine(&self) -> &'static str {
        match self.model {
            AnyEca::MicroLens(_) => "micro-lens",
            AnyEca::Design(_) => "design",
            AnyEca::Lattice(_) => "lattice",
        }
    }

    /// The ECA kind of a micro-lens camera (`focused`, `afocal-qw`,
    /// `afocal-pw`), None otherwise.
    #[getter]
    fn kind(&self) -> Option<&'static str> {
        self.model.as_micro_lens().map(|e| e.kind().as_str())
    }

    /// The column names of `cameras()` for this ECA.
    #[getter]
    fn columns(&self) -> Vec<&'static str> {
        all_columns(&self.model).iter().map(|c| c.name()).collect()
    }

    /// Every camera as a dict of arrays keyed by the `eca cameras` column
    /// names (`columns`: a list of names, default all): centre (mm, or a
    /// slope at infinity), virtual sensor (mm), aperture and pixel pitch
    /// (mm), view direction and angle of view (degrees) and depth of field
    /// (mm) — the paper's Sec. V-D, Figs. 8–10, App. c–e and j–l.
    #[pyo3(signature = (columns=None))]
    fn cameras<'py>(
        &self,
        py: Python<'py>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let table = Table::of(&self.model, columns)?;
        let names = table.names();
        let cells = py.detach(|| table.cells(&self.model));
        columns_to_dict(py, &names, cells)
    }

    /// Row `index` of `cameras()` (negative from the end) as a dict of
    /// numbers (NaN undefined) and names.
    fn camera<'py>(&self, py: Python<'py>, index: i64) -> PyResult<Bound<'py, PyDict>> {
        let n = self.__len__(py) as i64;
        let i = if index < 0 { index + n } else { index };
        let out = PyDict::new(py);
        let bad = || PyIndexError::new_err(format!("camera {index} out of range: {n} cameras"));
        if !(0..n).contains(&i) {
            return Err(bad());
        }
        let table = Table {
            cols: all_columns(&self.model),
        };
        let cells: Vec<(&'static str, Cell)> = match &self.model {
            AnyEca::Lattice(l) => {
                let cam = l.cameras().nth(i as usize).ok_or_else(bad)?;
                table
                    .cols
                    .iter()
                    .map(|&c| match c {
                        Col::Lattice(c) => (c.name(), eca_io::tables::lattice_value(c, &cam)),
                        c => (c.name(), Cell::Empty),
                    })
                    .collect()
            }
            AnyEca::Design(d) => {
                let dc = d.cameras().get(i as usize).ok_or_else(bad)?;
                table
                    .cols
                    .iter()
                    .map(|&c| match c {
                        Col::Cam(k) => (
                            k.name(),
                            eca_io::tables::camera_value(
                                k,
                                i as usize,
                                Some(&dc.camera),
                                &dc.camera.depth_of_field,
                            ),
                        ),
                        Col::Design(k) => (k.name(), eca_io::tables::design_value(k, dc)),
                        c => (c.name(), Cell::Empty),
                    })
                    .collect()
            }
            m => {
                let cam = m.camera(i as usize).ok_or_else(bad)?;
                CameraColumn::ALL
                    .iter()
                    .map(|&c| {
                        (
                            c.name(),
                            eca_io::tables::camera_value(
                                c,
                                i as usize,
                                Some(&cam),
                                &cam.depth_of_field,
                            ),
                        )
                    })
                    .collect()
            }
        };
        for (name, cell) in cells {
            match cell {
                Cell::Text(t) => out.set_item(name, t)?,
                Cell::Bool(b) => out.set_item(name, b)?,
                Cell::Count(c) => out.set_item(name, c)?,
                Cell::Int(v) => out.set_item(name, v)?,
                c => out.set_item(name, c.as_f64().unwrap_or(f64::NAN))?,
            }
        }
        Ok(out)
    }

    /// Whether an exact ECA exists (the paper's Sec. IV-C: every pixel
    /// paired with one micro-lens and the f-numbers matched), as a dict:
    /// `exact`, `conflicting_pixels`,
    /// `unpaired_pixels`, `reason` (empty when exact).
    fn existence<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self.model.existence();
        let out = PyDict::new(py);
        out.set_item("exact", e.exact)?;
        out.set_item("conflicting_pixels", e.conflicting_pixels)?;
        out.set_item("unpaired_pixels", e.unpaired_pixels)?;
        out.set_item("reason", e.reason())?;
        Ok(out)
    }

    /// The planes of a micro-lens ECA (Table II): a dict with `p_w_z_mm`,
    /// `p_w_nature`, `q_w_z_mm`, `q_w_nature`, `front_focal_plane_z_mm`
    /// (`inf` for a plane at infinity) and `lens_position`. None for the
    /// other engines.
    fn planes<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(e) = self.model.as_micro_lens() else {
            return Ok(None);
        };
        let r = e.planes();
        let out = PyDict::new(py);
        out.set_item("p_w_z_mm", r.p_w.z.to_f64())?;
        out.set_item("p_w_nature", r.p_w.nature.as_str())?;
        out.set_item("q_w_z_mm", r.q_w.z.to_f64())?;
        out.set_item("q_w_nature", r.q_w.nature.as_str())?;
        out.set_item(
            "front_focal_plane_z_mm",
            r.front_focal_plane.unwrap_or(f64::NAN),
        )?;
        out.set_item("lens_position", r.lens_position.as_str())?;
        Ok(Some(out))
    }

    /// The cameras at each value of `key` (`values`: a 1-D float array), as
    /// a dict of 2-D arrays `(len(values), cameras)` keyed by column name
    /// (NaN where a step has fewer cameras). Main-lens positions of a
    /// micro-lens camera keep the sensor side and redo only the main lens;
    /// any other key rebuilds the ECA per value. Computed without the GIL.
    #[pyo3(signature = (key, values, columns=None))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        values: &Bound<'py, PyAny>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let values: Vec<f64> = broadcast_flat(py, &[values])?.1.pop().unwrap_or_default();
        let table = Table::of(&self.model, columns)?;
        let names = table.names();
        if let Some(out) = self.sweep_into_arrays(py, &table, key, &values)? {
            return Ok(out);
        }
        let steps = py
            .detach(|| self.sweep_columns(&table, key, &values))
            .map_err(|(i, e)| {
                spec_error(
                    py,
                    &format!("{}: sweep step {i} ({key} = {})", self.origin, values[i]),
                    &e,
                )
            })?;
        let out = PyDict::new(py);
        let rows = values.len();
        for (name, col) in names.iter().zip(steps.cols) {
            match col {
                SweepColumn::Numbers(v) => {
                    let arr = numpy::ndarray::Array2::from_shape_vec((rows, steps.width), v)
                        .map_err(|e| PyValueError::new_err(e.to_string()))?;
                    out.set_item(name, PyArray2::from_owned_array(py, arr))?;
                }
                SweepColumn::Texts(v) => {
                    out.set_item(name, names_array(py, &v, &[rows, steps.width])?)?;
                }
            }
        }
        Ok(out)
    }

    /// The field (the paper's Sec. IV-B and V-C, Figs. 5, 11, 12: cameras
    /// seeing a point, real and theoretical baselines in mm, transversal
    /// and longitudinal accuracies in mm, in the depth of field) at the
    /// points `(x[i], z[i])` (mm; `z = inf` for the point
    /// at infinity along the direction of slope `x`), as a dict of arrays
    /// keyed by the `eca axis` column names (`columns`: default all).
    /// Only the quantities the columns need are computed.
    #[pyo3(signature = (x, z, columns=None))]
    fn query<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (shape, mut flat) = broadcast_flat(py, &[x, z])?;
        let (fz, fx) = (
            flat.pop().unwrap_or_default(),
            flat.pop().unwrap_or_default(),
        );
        let out = self.query_flat(py, fx, fz, columns)?;
        for (k, v) in out.iter() {
            out.set_item(k, v.call_method1("reshape", (&shape,))?)?;
        }
        Ok(out)
    }

    /// The field along the line of constant `x` (default the axis) at the
    /// depths `z` (mm; `inf` allowed): `query(x, z)` with `x` broadcast.
    #[pyo3(signature = (z, x=None, columns=None))]
    fn axis<'py>(
        &self,
        py: Python<'py>,
        z: &Bound<'py, PyAny>,
        x: Option<&Bound<'py, PyAny>>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        self.query(py, x.unwrap_or(&zero), z, columns)
    }

    /// The field of a two-dimensional lattice camera at the 3D points
    /// `(x, y, z)` (mm, broadcast together), over every camera or one
    /// `lens_type`: a dict keyed by `eca see`'s columns (default all but
    /// `camera_list`, which is a list of index arrays when asked for).
    #[pyo3(signature = (x, y, z, lens_type=None, columns=None))]
    fn see<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
        lens_type: Option<u8>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let AnyEca::Lattice(l) = &self.model else {
            return Err(PyValueError::new_err(
                "see: needs a two-dimensional lattice camera; a section model has query and axis",
            ));
        };
        if let Some(t) = lens_type
            && usize::from(t) >= l.types().len()
        {
            return Err(PyValueError::new_err(format!(
                "lens_type {t} is out of range: this array has lens types 0 to {}",
                l.types().len() - 1
            )));
        }
        let cols: Vec<SightColumn> = match columns {
            Some(c) => select("see", Some(c))?,
            None => SightColumn::ALL
                .iter()
                .copied()
                .filter(|c| *c != SightColumn::CameraList)
                .collect(),
        };
        let (shape, flat) = broadcast_flat(py, &[x, y, z])?;
        let [xs, ys, zs]: [Vec<f64>; 3] = flat
            .try_into()
            .map_err(|_| PyValueError::new_err("see: three coordinates"))?;
        if let Some(bad) = xs.iter().chain(&ys).chain(&zs).find(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "see: {bad} is not a coordinate; allowed: finite numbers (mm)"
            )));
        }
        let rows: Vec<eca_io::tables::SightRow> = py.detach(|| {
            use rayon::prelude::*;
            (0..xs.len())
                .into_par_iter()
                .map(|i| eca_io::tables::SightRow::new(l, (xs[i], ys[i], zs[i]), lens_type, &cols))
                .collect()
        });
        let out = PyDict::new(py);
        for &c in &cols {
            if c == SightColumn::CameraList {
                let lists: Vec<Bound<'py, PyArray1<u64>>> = rows
                    .iter()
                    .map(|r| PyArray1::from_slice(py, r.cameras()))
                    .collect();
                out.set_item(c.name(), lists)?;
                continue;
            }
            let cells: Vec<Cell> = rows.iter().filter_map(|r| r.cell(c)).collect();
            let one = columns_to_dict(py, &[c.name()], vec![cells])?;
            let arr = one
                .get_item(c.name())?
                .ok_or_else(|| PyValueError::new_err("column"))?;
            out.set_item(c.name(), arr.call_method1("reshape", (&shape,))?)?;
        }
        Ok(out)
    }

    /// The field over the grid `x_range × z_range` (mm, inclusive ends,
    /// `nx × nz` samples; paper Sec. V-C's map of the object space), as
    /// `eca map` computes it: a dict of 2-D arrays `(nz, nx)` keyed by
    /// `x_mm` and the `eca axis` column names (`columns`: default all).
    /// Section models; a lattice camera's field is `see` over a grid.
    #[pyo3(signature = (x_range, z_range, nx=101, nz=101, columns=None))]
    fn map<'py>(
        &self,
        py: Python<'py>,
        x_range: (f64, f64),
        z_range: (f64, f64),
        nx: usize,
        nz: usize,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        for (name, (a, b)) in [("x_range", x_range), ("z_range", z_range)] {
            if !(a.is_finite() && b.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "map: {name} = ({a}, {b}); allowed: finite ends (mm)"
                )));
            }
        }
        for (name, n) in [("nx", nx), ("nz", nz)] {
            if !(1..=20_000).contains(&n) {
                return Err(PyValueError::new_err(format!(
                    "map: {name} = {n} is out of range; allowed: 1 to 20000"
                )));
            }
        }
        let cols: Vec<FieldColumn> = select("map", columns)?;
        let field = self.model.field().map_err(|e| {
            PyValueError::new_err(format!("map: {e}; a lattice camera has see(x, y, z)"))
        })?;
        let want = eca_io::tables::field_quantities(&cols);
        let (xs, cells) = py.detach(|| {
            let mut xs = Vec::with_capacity(nx * nz);
            let mut out = vec![Vec::with_capacity(nx * nz); cols.len()];
            field.map(x_range, z_range, nx, nz, want, |_, _, x, z, p| {
                xs.push(x);
                for (k, &c) in cols.iter().enumerate() {
                    out[k].push(eca_io::tables::field_value(c, Some(z), p));
                }
            });
            (xs, out)
        });
        let mut names = vec!["x_mm"];
        names.extend(cols.iter().map(|c| c.name()));
        let mut all = vec![xs.into_iter().map(Cell::Number).collect::<Vec<_>>()];
        all.extend(cells);
        let out = columns_to_dict(py, &names, all)?;
        for (k, v) in out.iter() {
            out.set_item(k, v.call_method1("reshape", ((nz, nx),))?)?;
        }
        Ok(out)
    }

    /// The phase-space cells of every two-aperture element at the plane
    /// `plane` (`"pw"`, the default, `"qw"` or a finite z in mm; paper
    /// Sec. V-B, Fig. 7),
    /// as `eca phase-space` writes them: a dict of 1-D arrays keyed by its
    /// columns, one entry per element (`camera`, `element`, then the four
    /// corner rays `u0_mm, s0, …, u3_mm, s3`; NaN for a corner ray
    /// perpendicular to the axis). Section models.
    #[pyo3(signature = (plane=None, columns=None))]
    fn phase_space<'py>(
        &self,
        py: Python<'py>,
        plane: Option<&Bound<'py, PyAny>>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        use eca_io::tables::CellColumn;
        let pw = "pw".into_pyobject(py)?.into_any();
        let plane = plane.unwrap_or(&pw);
        let cols: Vec<CellColumn> = select("phase_space", columns)?;
        let (p_w, q_w) = self.model.section_planes().ok_or_else(|| {
            PyValueError::new_err(
                "phase_space: needs a section model (a micro-lens camera or a general design \
                 with cameras); a two-dimensional lattice has none",
            )
        })?;
        let z = if let Ok(name) = plane.extract::<String>() {
            let p = match name.as_str() {
                "pw" => p_w,
                "qw" => q_w,
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "phase_space: plane = {name:?}; allowed: \"pw\", \"qw\" or a finite z (mm)"
                    )));
                }
            };
            p.finite().ok_or_else(|| {
                PyValueError::new_err(format!(
                    "phase_space: plane {name} is at infinity for this camera (the main lens \
                     images it to infinity); allowed: the other plane or a finite z (mm)"
                ))
            })?
        } else {
            let z: f64 = plane.extract()?;
            if !z.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "phase_space: plane = {z}; allowed: a finite z (mm), \"pw\" or \"qw\""
                )));
            }
            z
        };
        let need = cols
            .iter()
            .any(|c| !matches!(c, CellColumn::Camera | CellColumn::Element));
        let names: Vec<&'static str> = cols.iter().map(|c| c.name()).collect();
        let cells = py.detach(|| {
            let mut out: Vec<Vec<Cell>> = vec![Vec::new(); cols.len()];
            if let Some(rows) = self.model.phase_space_cells(need.then_some(z)) {
                for (i, k, cell) in rows {
                    for (n, &c) in cols.iter().enumerate() {
                        out[n].push(eca_io::tables::cell_value(c, i, k, cell.as_ref()));
                    }
                }
            }
            out
        });
        columns_to_dict(py, &names, cells)
    }

    /// How far the first-order model holds for a real main lens (a
    /// description whose `main_lens` is a prescription; docs/validity.md),
    /// as `eca validity` computes it: per virtual camera, `rays` chief rays
    /// traced through the lens's surfaces (exact sphere intersections,
    /// Snell's law, clear apertures). A dict of 1-D arrays keyed by its
    /// columns: the first-order and the real centre (mm), the rays traced,
    /// `center_deviation_mm`, `ray_spread_mm` (root mean square distance of
    /// the real rays from the first-order centre), view directions and
    /// angles of view (degrees); NaN where undefined (a centre at infinity).
    /// Section micro-lens cameras.
    #[pyo3(signature = (rays=101, columns=None))]
    fn validity<'py>(
        &self,
        py: Python<'py>,
        rays: u32,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        use eca_io::tables::ValidityColumn;
        let cols: Vec<ValidityColumn> = select("validity", columns)?;
        if !(2..=100_000).contains(&rays) {
            return Err(PyValueError::new_err(format!(
                "validity: rays = {rays} is out of range: allowed 2 to 100000"
            )));
        }
        let eca = self.model.as_micro_lens().ok_or_else(|| {
            PyValueError::new_err(
                "validity: works on micro-lens cameras of the section model (not on \
                 two-dimensional lattices or general designs yet)",
            )
        })?;
        if eca.camera_spec().prescription().is_none() {
            return Err(PyValueError::new_err(
                "validity: needs a real main lens: give main_lens a prescription",
            ));
        }
        let names: Vec<&'static str> = cols.iter().map(|c| c.name()).collect();
        let cells = py.detach(|| {
            let mut out: Vec<Vec<Cell>> = vec![Vec::new(); cols.len()];
            for i in 0..eca.len() {
                let (Some(first), Some(v)) =
                    (eca.camera(i), eca_core::validity::camera(eca, i, rays))
                else {
                    continue;
                };
                for (n, &c) in cols.iter().enumerate() {
                    out[n].push(eca_io::tables::validity_value(c, i, &first, &v));
                }
            }
            out
        });
        columns_to_dict(py, &names, cells)
    }

    /// Depth from disparity between the cameras `cameras = (i, j)` of a
    /// two-dimensional lattice camera, as `eca depth` computes it: with
    /// `disparity` (measured `u_i − u_j` in virtual pixels: an array of dx,
    /// or of shape `(n, 2)` for (dx, dy)) the depth `z_mm` of each and its
    /// standard uncertainty `sigma_z_mm` from `sigma` (virtual pixels); with
    /// `z` (depths, mm) the forward disparity of the on-axis point at each.
    /// A dict of 1-D arrays keyed by `eca depth`'s columns
    /// (`depth_per_px_mm`: the depth change per pixel of disparity).
    #[pyo3(signature = (cameras, *, disparity=None, z=None, sigma=0.0, columns=None))]
    fn depth<'py>(
        &self,
        py: Python<'py>,
        cameras: (usize, usize),
        disparity: Option<&Bound<'py, PyAny>>,
        z: Option<&Bound<'py, PyAny>>,
        sigma: f64,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        use eca_io::tables::{DepthColumn, DepthRow};
        let cols: Vec<DepthColumn> = select("depth", columns)?;
        let l = self.lattice("depth")?;
        let (i, j) = cameras;
        if let Some(why) = eca_io::tables::missing_lattice_camera(l, (i, j)) {
            return Err(PyIndexError::new_err(format!("depth: {why}")));
        }
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "depth: sigma = {sigma}; allowed: a finite uncertainty >= 0 virtual pixels"
            )));
        }
        let np = py.import("numpy")?;
        let rows: Vec<DepthRow> = match (disparity, z) {
            (Some(d), None) => {
                let a = np.call_method1("asarray", (d, "float64"))?;
                let a = match a.getattr("ndim")?.extract::<usize>()? {
                    0 | 1 => {
                        let dx = np.call_method1("atleast_1d", (a,))?;
                        let dy = np.call_method1("zeros_like", (&dx,))?;
                        np.call_method1("stack", ((dx, dy), -1))?
                    }
                    _ => a,
                };
                let shape: Vec<usize> = a.getattr("shape")?.extract()?;
                if shape.len() != 2 || shape[1] != 2 {
                    return Err(PyValueError::new_err(format!(
                        "depth: disparity of shape {shape:?}; allowed: dx values, or (dx, dy) \
                         pairs of shape (n, 2), in virtual pixels"
                    )));
                }
                let flat = np.call_method1("ascontiguousarray", (a.call_method0("ravel")?,))?;
                let v = flat
                    .extract::<PyReadonlyArray1<'py, f64>>()?
                    .as_array()
                    .to_vec();
                let pairs: Vec<(f64, f64)> = v.chunks(2).map(|p| (p[0], p[1])).collect();
                if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                    return Err(PyValueError::new_err(format!(
                        "depth: disparity {bad}; allowed: finite values (virtual pixels)"
                    )));
                }
                pairs
                    .into_iter()
                    .map(|d| {
                        DepthRow::from_disparity(l, (i, j), d, sigma).ok_or_else(|| {
                            PyValueError::new_err(format!(
                                "depth: cameras ({i}, {j}) give no depth from disparity: they \
                                 share a centre, or a centre or sensor plane is at infinity"
                            ))
                        })
                    })
                    .collect::<PyResult<_>>()?
            }
            (None, Some(z)) => {
                let a =
                    np.call_method1("atleast_1d", (np.call_method1("asarray", (z, "float64"))?,))?;
                let flat = np.call_method1("ascontiguousarray", (a.call_method0("ravel")?,))?;
                let zs = flat
                    .extract::<PyReadonlyArray1<'py, f64>>()?
                    .as_array()
                    .to_vec();
                if let Some(bad) = zs.iter().find(|x| !x.is_finite()) {
                    return Err(PyValueError::new_err(format!(
                        "depth: z = {bad}; allowed: finite depths (mm)"
                    )));
                }
                zs.iter()
                    .map(|&z| DepthRow::at_depth(l, (i, j), z, sigma))
                    .collect()
            }
            _ => {
                return Err(PyValueError::new_err(
                    "depth: give disparity= (measured, virtual pixels) or z= (depths, mm), not \
                     both",
                ));
            }
        };
        let names: Vec<&'static str> = cols.iter().map(|c| c.name()).collect();
        let cells = cols
            .iter()
            .map(|&c| rows.iter().map(|r| r.cell(c)).collect())
            .collect();
        columns_to_dict(py, &names, cells)
    }

    /// The disparity of the points `(x, z)` (mm; `z = inf` for the point at
    /// infinity of slope `x`) between the cameras `cameras = (i, j)`, in
    /// virtual pixels: `u_i − u_j`, `u` the projection's offset from the
    /// sensor centre in pixel pitches (docs/model.md, "Depth from
    /// disparity"), broadcast over the arrays. A section model gives
    /// `disparity_px`; a two-dimensional lattice camera, at the points
    /// `(x, y, z)` (`y` default 0), `disparity_x_px` and `disparity_y_px`.
    /// NaN where a point has no projection (on the centre plane).
    #[pyo3(signature = (cameras, x, z, y=None))]
    fn disparity<'py>(
        &self,
        py: Python<'py>,
        cameras: (usize, usize),
        x: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
        y: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (i, j) = cameras;
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        let (shape, flat) = broadcast_flat(py, &[x, y.unwrap_or(&zero), z])?;
        let (xs, ys, zs) = (&flat[0], &flat[1], &flat[2]);
        if let Some(bad) = xs.iter().chain(ys).chain(zs).find(|v| v.is_nan()) {
            return Err(PyValueError::new_err(format!(
                "disparity: {bad} is not a coordinate; allowed: finite numbers (mm), or z = inf"
            )));
        }
        let out = PyDict::new(py);
        let array = |v: Vec<f64>| -> PyResult<Bound<'py, PyAny>> {
            PyArray1::from_vec(py, v).call_method1("reshape", (&shape,))
        };
        if let AnyEca::Lattice(l) = &self.model {
            if let Some(why) = eca_io::tables::missing_lattice_camera(l, (i, j)) {
                return Err(PyIndexError::new_err(format!("disparity: {why}")));
            }
            if let Some(bad) = zs.iter().find(|v| !v.is_finite()) {
                return Err(PyValueError::new_err(format!(
                    "disparity: z = {bad}; allowed: finite depths (mm) for a lattice camera"
                )));
            }
            let d: Vec<Option<(f64, f64)>> = py.detach(|| {
                (0..xs.len())
                    .map(|k| l.disparity(i, j, (xs[k], ys[k], zs[k])))
                    .collect()
            });
            out.set_item(
                "disparity_x_px",
                array(d.iter().map(|d| d.map_or(f64::NAN, |d| d.0)).collect())?,
            )?;
            out.set_item(
                "disparity_y_px",
                array(d.iter().map(|d| d.map_or(f64::NAN, |d| d.1)).collect())?,
            )?;
            return Ok(out);
        }
        let n = self.model.len();
        if let Some(k) = [i, j].into_iter().find(|&k| k >= n) {
            return Err(PyIndexError::new_err(format!(
                "disparity: camera {k} out of range: {n} cameras"
            )));
        }
        let field = self
            .model
            .field()
            .map_err(|e| PyValueError::new_err(format!("disparity: {e}")))?;
        let d: Vec<f64> = py.detach(|| {
            (0..xs.len())
                .map(|k| {
                    let point = if zs[k] == f64::INFINITY {
                        eca_core::field::ObjectPoint::AtInfinity { slope: xs[k] }
                    } else {
                        eca_core::field::ObjectPoint::Finite { x: xs[k], z: zs[k] }
                    };
                    field.disparity(i, j, point).unwrap_or(f64::NAN)
                })
                .collect()
        });
        out.set_item("disparity_px", array(d)?)?;
        Ok(out)
    }

    /// `cameras(columns)` as a pandas DataFrame (pandas is an optional
    /// dependency).
    #[pyo3(signature = (columns=None))]
    fn to_pandas<'py>(
        &self,
        py: Python<'py>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err(
                "to_pandas needs pandas: pip install pandas (or eca[pandas])",
            )
        })?;
        pandas.call_method1("DataFrame", (self.cameras(py, columns)?,))
    }
}

/// One column of a sweep: `rows × width` values, row-major (NaN, or None
/// for a name, where a step has fewer cameras).
enum SweepColumn {
    Numbers(Vec<f64>),
    Texts(Vec<Option<&'static str>>),
}

/// One step's row of one sweep column.
enum Slot<'a> {
    Num(&'a mut [f64]),
    Text(&'a mut [Option<&'static str>]),
}

/// One step's row of one column of a sweep written by the core's columns:
/// a float64 array's row, or a name array's (`<U10`).
enum FastSlot<'a> {
    Num(&'a mut [f64]),
    Text(&'a mut [numpy::PyFixedUnicode<NAME_WIDTH>]),
}

/// A name as a `<U10` cell, or `None` when it is longer.
fn fixed_name(name: &str) -> Option<numpy::PyFixedUnicode<NAME_WIDTH>> {
    let mut c = [0u32; NAME_WIDTH];
    let mut chars = name.chars();
    for slot in c.iter_mut() {
        match chars.next() {
            Some(ch) => *slot = u32::from(ch),
            None => break,
        }
    }
    chars.next().is_none().then_some(numpy::PyFixedUnicode(c))
}

/// Whether a sweep of these columns can be written by the core's columns:
/// camera-table columns only, each once.
fn fast_columns(cols: &[Col]) -> bool {
    let mut seen = 0u64;
    cols.iter().all(|c| {
        let Col::Cam(c) = c else { return false };
        let bit = 1u64 << (*c as u32);
        let fresh = seen & bit == 0;
        seen |= bit;
        fresh
    })
}

/// The data of freshly made arrays as mutable slices.
fn contiguous<'a, T: numpy::Element>(
    guards: &'a mut [numpy::PyReadwriteArray2<'_, T>],
) -> PyResult<Vec<&'a mut [T]>> {
    guards
        .iter_mut()
        .map(|g| {
            g.as_slice_mut()
                .map_err(|e| PyValueError::new_err(e.to_string()))
        })
        .collect()
}

/// Writes one step of a micro-lens sweep into its row of every column
/// (`cols`: camera-table columns, [`fast_columns`]): the per-camera
/// properties by the core (`Eca::fill_columns`, by blocks of cameras), the
/// columns every camera shares as one cell throughout. Whether every camera
/// was written (the step has the row's number of cameras).
///
/// `index_row` is the `camera` column's row (the same at every step).
fn fill_step(e: &eca_core::Eca, cols: &[Col], index_row: &[f64], row: &mut [FastSlot<'_>]) -> bool {
    use CameraColumn as C;
    use eca_core::eca::columns::CameraColumns;
    let width = row.first().map_or(0, |s| match s {
        FastSlot::Num(s) => s.len(),
        FastSlot::Text(s) => s.len(),
    });
    if e.len() != width {
        return false;
    }
    let dof = e.depth_of_field();
    let mut out = CameraColumns {
        degrees: true,
        ..CameraColumns::default()
    };
    for (c, slot) in cols.iter().zip(row.iter_mut()) {
        let Col::Cam(c) = *c else { return false };
        if !c.needs_camera() {
            // The columns that do not read a camera's properties (the
            // index, the depth of field every camera shares): their cells
            // are the camera table's (`value_of`).
            let value = eca_io::tables::value_of(c);
            match slot {
                FastSlot::Num(s) if c == C::Camera => {
                    if s.len() != index_row.len() {
                        return false;
                    }
                    s.copy_from_slice(index_row);
                }
                FastSlot::Num(s) => s.fill(value(0, None, &dof).as_f64().unwrap_or(f64::NAN)),
                FastSlot::Text(s) => match value(0, None, &dof) {
                    Cell::Text(t) => match fixed_name(t) {
                        Some(code) => s.fill(code),
                        None => return false,
                    },
                    _ => s.fill(numpy::PyFixedUnicode([0; NAME_WIDTH])),
                },
            }
            continue;
        }
        let target = match c {
            C::CenterX => &mut out.centre_x,
            C::CenterSlope => &mut out.centre_slope,
            C::CenterZ => &mut out.centre_z,
            C::SensorZ => &mut out.sensor_z,
            C::SensorCenterX => &mut out.sensor_centre,
            C::SensorMinX => &mut out.sensor_min,
            C::SensorMaxX => &mut out.sensor_max,
            C::AperturePitch => &mut out.aperture_pitch,
            C::PixelPitch => &mut out.pixel_pitch,
            C::Pixels => &mut out.pixels,
            C::ViewDirection => &mut out.view_direction,
            C::AngleOfView => &mut out.angle_of_view,
            // Handled above.
            C::Camera | C::DofNear | C::DofFar | C::Dof | C::DofStatus => return false,
        };
        match slot {
            FastSlot::Num(s) => *target = Some(&mut s[..]),
            FastSlot::Text(_) => return false,
        }
    }
    // Without a slot the core writes nothing (`0`).
    let n = e.fill_columns(0, &mut out);
    n == width || n == 0
}

/// The columns of a sweep and its width (the most cameras of a step).
struct SweepColumns {
    cols: Vec<SweepColumn>,
    width: usize,
}

type StepError = (usize, eca_core::SpecError);

impl Eca {
    /// The lattice ECA, or an error naming `what` for a section model.
    fn lattice(&self, what: &str) -> PyResult<&eca_core::lattice_eca::LatticeEca> {
        self.model.as_lattice().ok_or_else(|| {
            PyValueError::new_err(format!(
                "{what}: needs a two-dimensional lattice camera; a section model has query and \
                 axis"
            ))
        })
    }

    /// A main-lens sweep of a micro-lens camera with camera-table columns,
    /// written by the core straight into NumPy's arrays (allocated here,
    /// filled without the GIL, rows in parallel): the dict, or `None` when
    /// the sweep is not one (the general assembly then makes it).
    fn sweep_into_arrays<'py>(
        &self,
        py: Python<'py>,
        table: &Table,
        key: &str,
        values: &[f64],
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        use numpy::{PyArrayMethods, PyFixedUnicode};
        use rayon::prelude::*;
        let Some(base) = self.model.as_micro_lens() else {
            return Ok(None);
        };
        let width = base.len();
        if key != "main_lens.position" || width == 0 || !fast_columns(&table.cols) {
            return Ok(None);
        }
        let rows = values.len();
        // A name column is one whose cell is a name (`dof_status`).
        let dof = base.depth_of_field();
        let text = |c: &Col| match c {
            Col::Cam(c) => matches!(eca_io::tables::value_of(*c)(0, None, &dof), Cell::Text(_)),
            _ => false,
        };
        let nums: Vec<Bound<'py, PyArray2<f64>>> = table
            .cols
            .iter()
            .filter(|c| !text(c))
            .map(|_| PyArray2::<f64>::zeros(py, [rows, width], false))
            .collect();
        let names: Vec<Bound<'py, PyArray2<PyFixedUnicode<NAME_WIDTH>>>> = table
            .cols
            .iter()
            .filter(|c| text(c))
            .map(|_| PyArray2::zeros(py, [rows, width], false))
            .collect();
        let mut num_guards: Vec<_> = nums.iter().map(|a| a.readwrite()).collect();
        let mut name_guards: Vec<_> = names.iter().map(|a| a.readwrite()).collect();
        let num_slices = contiguous(&mut num_guards)?;
        let name_slices = contiguous(&mut name_guards)?;
        // Each step's row of every column, in the table's order.
        let mut slots: Vec<Vec<FastSlot<'_>>> = (0..rows).map(|_| Vec::new()).collect();
        let (mut num_it, mut name_it) = (num_slices.into_iter(), name_slices.into_iter());
        for c in &table.cols {
            if text(c) {
                let Some(v) = name_it.next() else {
                    return Ok(None);
                };
                for (r, ch) in v.chunks_mut(width).enumerate() {
                    slots[r].push(FastSlot::Text(ch));
                }
            } else {
                let Some(v) = num_it.next() else {
                    return Ok(None);
                };
                for (r, ch) in v.chunks_mut(width).enumerate() {
                    slots[r].push(FastSlot::Num(ch));
                }
            }
        }
        let base = base.sweep_base();
        let cols = &table.cols;
        let index_of = eca_io::tables::value_of(CameraColumn::Camera);
        let index_row: Vec<f64> = (0..width)
            .map(|i| index_of(i, None, &dof).as_f64().unwrap_or(f64::NAN))
            .collect();
        let index_row = &index_row;
        let written = py.detach(|| {
            slots
                .into_par_iter()
                .zip(values.par_iter())
                .enumerate()
                .map(|(i, (mut row, &v))| {
                    let e = base.with_main_lens_position(v).map_err(|e| (i, e))?;
                    Ok::<bool, StepError>(fill_step(&e, cols, index_row, &mut row))
                })
                .try_reduce(|| true, |a, b| Ok(a && b))
        });
        let written = written.map_err(|(i, e)| {
            spec_error(
                py,
                &format!("{}: sweep step {i} ({key} = {})", self.origin, values[i]),
                &e,
            )
        })?;
        drop(num_guards);
        drop(name_guards);
        if !written {
            return Ok(None);
        }
        let out = PyDict::new(py);
        let (mut num_it, mut name_it) = (nums.into_iter(), names.into_iter());
        for c in &table.cols {
            let arr = if text(c) {
                name_it.next().map(Bound::into_any)
            } else {
                num_it.next().map(Bound::into_any)
            };
            if let Some(arr) = arr {
                out.set_item(c.name(), arr)?;
            }
        }
        Ok(Some(out))
    }

    /// The ECA at step `i` of a sweep of `key` (`fast`: a main-lens
    /// position of a micro-lens camera, which keeps the sensor side).
    fn step_model(&self, key: &str, i: usize, v: f64, fast: bool) -> Result<AnyEca, StepError> {
        if fast && let Some(base) = self.model.as_micro_lens() {
            return base
                .with_main_lens_position(v)
                .map(AnyEca::MicroLens)
                .map_err(|e| (i, e));
        }
        let mut d = self.desc.clone();
        d.set(key, v).map_err(|e| (i, e))?;
        d.validate()
            .and_then(|v| v.build(ElementBudget::DEFAULT))
            .map_err(|e| (i, e))
    }

    /// Every step's cells in the columns (steps in parallel on rayon's
    /// pool; results in step order).
    fn sweep_columns(
        &self,
        table: &Table,
        key: &str,
        values: &[f64],
    ) -> Result<SweepColumns, StepError> {
        use rayon::prelude::*;
        let fast = key == "main_lens.position" && self.model.as_micro_lens().is_some();
        if fast && let Some(out) = self.sweep_main_lens(table, key, values)? {
            return Ok(out);
        }
        let per_step: Vec<Vec<Vec<Cell>>> = values
            .par_iter()
            .enumerate()
            .map(|(i, &v)| self.step_model(key, i, v, fast).map(|m| table.cells(&m)))
            .collect::<Result<_, _>>()?;
        let width = per_step
            .iter()
            .map(|s| s.first().map_or(0, Vec::len))
            .max()
            .unwrap_or(0);
        let rows = values.len();
        let cols = (0..table.cols.len())
            .map(|k| {
                let text = per_step
                    .iter()
                    .any(|s| s[k].iter().any(|c| matches!(c, Cell::Text(_))));
                if text {
                    let mut v = vec![None; rows * width];
                    for (r, s) in per_step.iter().enumerate() {
                        for (c, cell) in s[k].iter().enumerate() {
                            if let Cell::Text(t) = cell {
                                v[r * width + c] = Some(*t);
                            }
                        }
                    }
                    SweepColumn::Texts(v)
                } else {
                    let mut v = vec![f64::NAN; rows * width];
                    for (r, s) in per_step.iter().enumerate() {
                        for (c, cell) in s[k].iter().enumerate() {
                            v[r * width + c] = cell.as_f64().unwrap_or(f64::NAN);
                        }
                    }
                    SweepColumn::Numbers(v)
                }
            })
            .collect();
        Ok(SweepColumns { cols, width })
    }

    /// A main-lens sweep of a micro-lens camera: every step has the base's
    /// cameras (the sensor side does not move), so each step writes its
    /// cells straight into its rows of the final columns. `None` for an
    /// ECA without cameras (the general assembly handles it).
    fn sweep_main_lens(
        &self,
        table: &Table,
        key: &str,
        values: &[f64],
    ) -> Result<Option<SweepColumns>, StepError> {
        use rayon::prelude::*;
        let width = self.model.len();
        if width == 0 {
            return Ok(None);
        }
        // Which columns hold names, from the base model.
        let text: Vec<bool> = table
            .cells(&self.model)
            .iter()
            .map(|col| col.iter().any(|c| matches!(c, Cell::Text(_))))
            .collect();
        let rows = values.len();
        // The steps pair once: the layout table of the base.
        let base = self.model.as_micro_lens().map(|e| e.sweep_base());
        // Moving the lens of a micro-lens ECA writes every cell of every
        // step (or leaves this path), so its columns start as zeroed pages,
        // not a pass of NaN over them.
        let blank = if base.is_some() { 0.0 } else { f64::NAN };
        let mut cols: Vec<SweepColumn> = text
            .iter()
            .map(|&t| {
                if t {
                    SweepColumn::Texts(vec![None; rows * width])
                } else {
                    SweepColumn::Numbers(vec![blank; rows * width])
                }
            })
            .collect();
        let mut slots: Vec<Vec<Slot<'_>>> = (0..rows).map(|_| Vec::new()).collect();
        for col in cols.iter_mut() {
            match col {
                SweepColumn::Numbers(v) => {
                    for (r, ch) in v.chunks_mut(width).enumerate() {
                        slots[r].push(Slot::Num(ch));
                    }
                }
                SweepColumn::Texts(v) => {
                    for (r, ch) in v.chunks_mut(width).enumerate() {
                        slots[r].push(Slot::Text(ch));
                    }
                }
            }
        }
        // A step with another number of cameras (not expected: the sensor
        // side fixes it) sends the sweep to the general assembly.
        let other_width = std::sync::atomic::AtomicBool::new(false);
        let props = table.properties();
        slots
            .into_par_iter()
            .zip(values.par_iter())
            .enumerate()
            .try_for_each(|(i, (mut row, &v))| {
                let m = match &base {
                    Some(b) => b
                        .with_main_lens_position(v)
                        .map(AnyEca::MicroLens)
                        .map_err(|e| (i, e))?,
                    None => self.step_model(key, i, v, true)?,
                };
                if m.len() != width {
                    other_width.store(true, std::sync::atomic::Ordering::Relaxed);
                    return Ok(());
                }
                // A micro-lens ECA: each column's value function resolved
                // once per step, then one camera at a time into every column
                // (the cells the CLI writes, as numbers).
                if let AnyEca::MicroLens(e) = &m
                    && let Some(fns) = table
                        .cols
                        .iter()
                        .map(|c| match c {
                            Col::Cam(c) => Some(eca_io::tables::value_of(*c)),
                            _ => None,
                        })
                        .collect::<Option<Vec<_>>>()
                {
                    for i in 0..width {
                        let Some(cam) = e.camera_selected(i, props) else {
                            other_width.store(true, std::sync::atomic::Ordering::Relaxed);
                            return Ok(());
                        };
                        for (slot, f) in row.iter_mut().zip(&fns) {
                            let cell = f(i, Some(&cam), &cam.depth_of_field);
                            match slot {
                                Slot::Num(s) => s[i] = cell.as_f64().unwrap_or(f64::NAN),
                                Slot::Text(s) => {
                                    if let Cell::Text(t) = cell {
                                        s[i] = Some(t);
                                    }
                                }
                            }
                        }
                    }
                    return Ok(());
                }
                table.fill(&m, |c, k, cell| match &mut row[k] {
                    Slot::Num(s) => {
                        if let Some(x) = s.get_mut(c) {
                            *x = cell.as_f64().unwrap_or(f64::NAN);
                        }
                    }
                    Slot::Text(s) => {
                        if let (Some(x), Cell::Text(t)) = (s.get_mut(c), cell) {
                            *x = Some(t);
                        }
                    }
                });
                Ok::<(), StepError>(())
            })?;
        if other_width.into_inner() {
            return Ok(None);
        }
        Ok(Some(SweepColumns { cols, width }))
    }

    fn query_flat<'py>(
        &self,
        py: Python<'py>,
        x: Vec<f64>,
        z: Vec<f64>,
        columns: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let cols: Vec<FieldColumn> = select("query", columns)?;
        let names: Vec<&'static str> = cols.iter().map(|c| c.name()).collect();
        let field = self
            .model
            .field()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        if let Some(bad) = x.iter().chain(&z).find(|v| v.is_nan()) {
            return Err(PyValueError::new_err(format!(
                "query: {bad} is not a coordinate; allowed: finite numbers (mm), or z = inf"
            )));
        }
        let want = eca_io::tables::field_quantities(&cols);
        let cells = py.detach(|| {
            let mut out = vec![Vec::with_capacity(x.len()); cols.len()];
            for (&xi, &zi) in x.iter().zip(&z) {
                let point = if zi == f64::INFINITY {
                    eca_core::field::ObjectPoint::AtInfinity { slope: xi }
                } else {
                    eca_core::field::ObjectPoint::Finite { x: xi, z: zi }
                };
                let p = field.query(point, want);
                let depth = (zi != f64::INFINITY).then_some(zi);
                for (k, &c) in cols.iter().enumerate() {
                    out[k].push(eca_io::tables::field_value(c, depth, &p));
                }
            }
            out
        });
        columns_to_dict(py, &names, cells)
    }
}

/// The first-order data of a lens prescription (a Zemax `.zmx` file or
/// the toolkit's TOML form; docs/model.md, "Lens prescriptions"), as
/// `eca lens --prescription` prints them: a dict of floats keyed by its
/// columns (mm; positions along the light, front ones from the first
/// vertex, back ones from the last; `inf` for an afocal lens's points).
#[pyfunction]
#[pyo3(signature = (prescription, columns=None))]
fn lens<'py>(
    py: Python<'py>,
    prescription: PathBuf,
    columns: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    use eca_io::tables::LensColumn;
    let cols: Vec<LensColumn> = select("lens", columns)?;
    let lens = eca_io::prescription::load(&prescription, "prescription")
        .map_err(|e| config_error(py, &e))?;
    let d = lens.first_order();
    let out = PyDict::new(py);
    for c in cols {
        let v = eca_io::tables::lens_value(c, &d)
            .as_f64()
            .unwrap_or(f64::NAN);
        out.set_item(c.name(), v)?;
    }
    Ok(out)
}

/// The names of the presets.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    config::preset_names()
}

/// The keys `with_values` and `sweep` accept for micro-lens cameras.
#[pyfunction]
fn keys() -> Vec<&'static str> {
    config::set_keys()
}

#[pymodule]
fn _eca(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Description>()?;
    m.add_class::<Eca>()?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(keys, m)?)?;
    m.add_function(wrap_pyfunction!(validation::simulate_rays, m)?)?;
    m.add_function(wrap_pyfunction!(validation::fit, m)?)?;
    m.add_function(wrap_pyfunction!(lens, m)?)?;
    m.add("ConfigError", m.py().get_type::<ConfigError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
