//! Camera descriptions: the user-facing [`CameraSpec`] (serde, TOML/JSON,
//! docs/config.md) and the validated [`Camera`] it becomes.
//!
//! "Parse, don't validate": a [`Camera`] can only be made by
//! [`CameraSpec::validate`], which rejects every non-finite, zero or negative
//! length or count and every inconsistent combination with a [`SpecError`]
//! that names the parameter, the value and what is allowed. Everything
//! downstream may assume a valid camera.
//!
//! ```
//! use eca_core::spec::{CameraSpec, MainLensSpec, MlaSpec, SensorSpec};
//! let mut spec = CameraSpec::table_i_focused();
//! assert!(spec.validate().is_ok());
//! spec.mla.pitch = -0.135;
//! let err = spec.validate().unwrap_err();
//! assert!(err.to_string().starts_with("mla.pitch = -0.135"));
//! ```

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// Smallest length a description may hold (mm): 1 fm. Below it products of
/// lengths underflow toward subnormals.
pub const MIN_LENGTH: f64 = 1e-12;
/// Largest length a description may hold (mm): 1000 km. Above it products of
/// four lengths could overflow.
pub const MAX_LENGTH: f64 = 1e9;
/// Largest pixel or lens count.
pub const MAX_COUNT: i64 = 1 << 30;

pub mod lattice;
pub(crate) mod pairing;

pub use crate::keys::{NUMERIC_KEYS, closest_key};
pub use crate::options::AfocalCentre;
use crate::options::{ApertureShape, LatticeKind, RowAxis};
use lattice::{Lattice, LatticeGeometry, LensType, LensTypes, Sensor2d};

/// Sensor description (`[sensor]`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SensorSpec {
    /// Pixel pitch `d_s` (mm).
    pub pixel_pitch: f64,
    /// Number of pixels `n_s` along x.
    pub pixels: i64,
    /// Pixel pitch along y (mm), for a two-dimensional sensor (default: the
    /// x pitch).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub pixel_pitch_y: Option<f64>,
    /// Number of pixels along y; with `mla.lenses_y` it makes the camera
    /// two-dimensional (a rectangular grid of virtual cameras).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub pixels_y: Option<i64>,
}

/// Micro-lens array description (`[mla]`), the directional multiplexing
/// unit at `z = 0`.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MlaSpec {
    /// Micro-lens pitch `d_p` (mm); also each lens' aperture.
    pub pitch: f64,
    /// Micro-lens focal length `f_p` (mm).
    pub focal_length: f64,
    /// Number of micro-lenses `n_p`.
    pub lenses: i64,
    /// Distance `b` from the sensor to the MLA (mm); the sensor is at `z = -b`.
    pub sensor_distance: f64,
    /// Transversal shift `t_p` of the array relative to the sensor (mm).
    #[cfg_attr(feature = "serde", serde(default))]
    pub shift: f64,
    /// Micro-lens pitch along y (mm; default: the x pitch).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub pitch_y: Option<f64>,
    /// Number of micro-lenses along y (two-dimensional arrays).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub lenses_y: Option<i64>,
    /// Shift of the array along y (mm).
    #[cfg_attr(feature = "serde", serde(default))]
    pub shift_y: f64,
    /// The lattice of a two-dimensional array (default rectangular).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_default"))]
    pub lattice: crate::options::LatticeKind,
    /// The axis the rows of a hexagonal lattice run along (default x).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub rows: Option<crate::options::RowAxis>,
    /// Distance between the rows of a hexagonal lattice (mm; default
    /// `pitch·√3/2`).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub row_pitch: Option<f64>,
    /// Rotation of the array against the sensor (rad, counter-clockwise).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_default"))]
    pub rotation: f64,
    /// The lens aperture: the lattice cell (default) or a circle.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_default"))]
    pub aperture: crate::options::ApertureShape,
    /// Diameter of a circular lens aperture (mm).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub aperture_diameter: Option<f64>,
    /// Further lens types of a multi-focus array (types 1, 2, …; type 0 is
    /// the lens described by `focal_length` and the aperture above).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub types: Vec<LensTypeSpec>,
    /// The layout of the types: a tile of type numbers, one list per row,
    /// repeated over the lattice (default: the interleaved pattern, see
    /// [`crate::lattice::LensTypes`]).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub type_tile: Vec<Vec<i64>>,
}

/// A further lens type of a multi-focus micro-lens array (`[[mla.types]]`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct LensTypeSpec {
    /// Focal length `f_p` of this type (mm).
    pub focal_length: f64,
    /// Diameter of its circular aperture (mm), when it differs from the
    /// array's.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub aperture_diameter: Option<f64>,
}

#[cfg(feature = "serde")]
pub(crate) fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

#[cfg(feature = "serde")]
pub(crate) fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Main lens description (`[main_lens]`): a thick lens, or a real lens
/// (`prescription`) whose first-order data give the thick lens and its exit
/// pupil (docs/model.md, "A prescription as the main lens").
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MainLensSpec {
    /// Focal length `f_H` (mm); not given with a prescription.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_zero"))]
    pub focal_length: f64,
    /// Clear aperture diameter (mm); not given with a prescription.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_zero"))]
    pub diameter: f64,
    /// Signed distance `L_H` from the back (sensor-side) to the front
    /// (object-side) principal plane (mm).
    #[cfg_attr(feature = "serde", serde(default))]
    pub principal_plane_separation: f64,
    /// `H_z`: z of the back principal plane, i.e. its distance from the MLA
    /// (mm). With a prescription: z of the vertex named by `vertex`.
    pub position: f64,
    /// A real lens: surfaces and system aperture. Its first-order data
    /// replace `focal_length`, `diameter`, `principal_plane_separation` and
    /// `exit_pupil_position`.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub prescription: Option<crate::prescription::PrescriptionSpec>,
    /// Which vertex of the prescription `position` places (default the
    /// last, image-side one).
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_default"))]
    pub vertex: crate::options::LensVertex,
    /// z of the main lens' exit pupil (mm from the MLA), for the pupil-aware
    /// pairing and the vignetting; default the back principal plane.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub exit_pupil_position: Option<f64>,
}

impl MainLensSpec {
    /// A thick lens: focal length `f_H`, diameter, `L_H` and `H_z` (mm),
    /// the exit pupil on the back principal plane.
    pub fn thick(focal_length: f64, diameter: f64, l_h: f64, position: f64) -> MainLensSpec {
        MainLensSpec {
            focal_length,
            diameter,
            principal_plane_separation: l_h,
            position,
            exit_pupil_position: None,
            prescription: None,
            vertex: Default::default(),
        }
    }
}

/// ECA construction options (`[eca]`, optional).
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct EcaSpec {
    /// Which ECA an afocal camera gets (default `qw`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub afocal_centre: AfocalCentre,
    /// The pairing rule (default the paper's `straight-behind`). Any other
    /// rule, or vignetting, is computed by the general path
    /// ([`crate::design`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub pairing: crate::options::Pairing,
    /// Crop each element by the main-lens aperture (at the exit pupil) and
    /// drop the elements no ray gets through (general path).
    #[cfg_attr(feature = "serde", serde(default))]
    pub vignetting: bool,
}

/// A micro-lens light-field camera as written in a config file
/// (docs/config.md). Unknown keys are rejected when deserialising.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct CameraSpec {
    /// Short identifier (preset name).
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: String,
    /// One-line description.
    #[cfg_attr(feature = "serde", serde(default))]
    pub description: String,
    /// Where the values come from.
    #[cfg_attr(feature = "serde", serde(default))]
    pub source: String,
    /// Keys (`section.key`) whose values are assumed, not published.
    #[cfg_attr(feature = "serde", serde(default))]
    pub assumed: Vec<String>,
    /// The sensor.
    pub sensor: SensorSpec,
    /// The micro-lens array.
    pub mla: MlaSpec,
    /// The main lens; absent for a bare lens-array camera (Fig. 4: the
    /// main-lens matrix is then the identity).
    #[cfg_attr(feature = "serde", serde(default))]
    pub main_lens: Option<MainLensSpec>,
    /// ECA construction options.
    #[cfg_attr(feature = "serde", serde(default))]
    pub eca: EcaSpec,
}

/// Why a description was rejected. Every variant names the parameter.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SpecError {
    /// A value outside its allowed range.
    OutOfRange {
        /// Key of the parameter (`section.key`).
        parameter: &'static str,
        /// The rejected value.
        value: f64,
        /// What is allowed, in words.
        allowed: &'static str,
    },
    /// Values that are each fine but not together.
    Inconsistent {
        /// Key of the parameter reported first.
        parameter: &'static str,
        /// The rejected value of that parameter.
        value: f64,
        /// What is wrong and what is allowed, in words.
        reason: String,
    },
    /// A setting that is missing or a choice that does not fit the rest
    /// (no numeric value to report).
    Invalid {
        /// Key of the parameter.
        parameter: &'static str,
        /// What is wrong and what is allowed, in words.
        reason: String,
    },
    /// A key that does not exist in a general design (its suggestion is
    /// built from the design's own optics, `main.1.position`).
    UnknownDesignKey {
        /// The key as given.
        key: String,
        /// The closest valid key, if one is close.
        suggestion: Option<String>,
    },
    /// A size the toolkit refuses up front (a build, a table, a sweep that
    /// would need more than its documented limit).
    TooLarge {
        /// Key of the parameter that sets the size.
        parameter: &'static str,
        /// Its value.
        value: f64,
        /// The size it leads to.
        size: u64,
        /// What is counted, in words (`two-aperture elements …`).
        what: &'static str,
        /// The most allowed.
        limit: u64,
        /// How to stay within the limit, in words.
        hint: &'static str,
    },
    /// A key that does not exist.
    UnknownKey {
        /// The key as given.
        key: String,
        /// The closest valid key, if one is close.
        suggestion: Option<&'static str>,
    },
}

impl SpecError {
    /// The key of the parameter the error is about.
    pub fn parameter(&self) -> &str {
        match self {
            SpecError::OutOfRange { parameter, .. }
            | SpecError::Inconsistent { parameter, .. }
            | SpecError::Invalid { parameter, .. }
            | SpecError::TooLarge { parameter, .. } => parameter,
            SpecError::UnknownKey { key, .. } | SpecError::UnknownDesignKey { key, .. } => key,
        }
    }
}

/// A number in a message: integers plainly (`100`), others in the shortest
/// round-trip form, with an exponent when long (`1e300`, `0.135`, `NaN`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        // |v| < 1e15: an integer-valued float prints without a fraction.
        if v.is_finite()
            && crate::float::Float::abs_(v) < 1e15
            && crate::float::Float::floor_(v) == v
        {
            write!(f, "{v}")
        } else {
            write!(f, "{v:?}")
        }
    }
}

/// Values are written by [`Num`]: integers plainly, others in the shortest
/// round-trip form, which switches to exponent notation for huge or tiny
/// magnitudes (`1e300`, not 301 digits).
impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpecError::OutOfRange {
                parameter,
                value,
                allowed,
            } => write!(
                f,
                "{parameter} = {} is out of range: allowed {allowed}",
                Num(*value)
            ),
            SpecError::Inconsistent {
                parameter,
                value,
                reason,
            } => write!(f, "{parameter} = {} is inconsistent: {reason}", Num(*value)),
            SpecError::Invalid { parameter, reason } => write!(f, "{parameter}: {reason}"),
            SpecError::TooLarge {
                parameter,
                value,
                size,
                what,
                limit,
                hint,
            } => write!(
                f,
                "{parameter} = {}: {size} {what}; allowed: at most {limit} ({hint})",
                Num(*value)
            ),
            SpecError::UnknownDesignKey { key, suggestion } => {
                write!(f, "unknown parameter `{key}`")?;
                match suggestion {
                    Some(s) => write!(f, " (did you mean `{s}`?)"),
                    None => write!(
                        f,
                        "; valid parameters: {}, relay.N.KEY and main.N.KEY (N from 0; KEY one \
                         of focal_length, position, principal_plane_separation, diameter)",
                        crate::keys::DESIGN_KEYS.join(", ")
                    ),
                }
            }
            SpecError::UnknownKey { key, suggestion } => {
                write!(f, "unknown parameter `{key}`")?;
                match suggestion {
                    Some(s) => write!(f, " (did you mean `{s}`?)"),
                    None => write!(f, "; valid parameters: {}", NUMERIC_KEYS.join(", ")),
                }
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for SpecError {}

const LENGTH: &str = "a finite length in [1e-12, 1e9] mm";
const SIGNED_LENGTH: &str = "a finite signed length in [-1e9, 1e9] mm";
pub(crate) const COUNT: &str = "an integer in [1, 1073741824]";

pub(crate) fn length(parameter: &'static str, value: f64) -> Result<f64, SpecError> {
    if value.is_finite() && (MIN_LENGTH..=MAX_LENGTH).contains(&value) {
        Ok(value)
    } else {
        Err(SpecError::OutOfRange {
            parameter,
            value,
            allowed: LENGTH,
        })
    }
}

pub(crate) fn signed_length(parameter: &'static str, value: f64) -> Result<f64, SpecError> {
    if value.is_finite() && (-MAX_LENGTH..=MAX_LENGTH).contains(&value) {
        Ok(value)
    } else {
        Err(SpecError::OutOfRange {
            parameter,
            value,
            allowed: SIGNED_LENGTH,
        })
    }
}

pub(crate) fn count(parameter: &'static str, value: i64) -> Result<u32, SpecError> {
    if (1..=MAX_COUNT).contains(&value) {
        Ok(value as u32)
    } else {
        Err(SpecError::OutOfRange {
            parameter,
            value: value as f64,
            allowed: COUNT,
        })
    }
}

impl CameraSpec {
    /// The focused Table I camera of the paper (Bishop & Favaro, main lens
    /// at 100 mm, `b = 1.2 f_p`): the `bishop-focused` preset.
    pub fn table_i_focused() -> CameraSpec {
        CameraSpec {
            name: "bishop-focused".into(),
            description: "Bishop & Favaro camera of the ECA paper, Table I; sensor at 1.2 f_p"
                .into(),
            source: "ECA paper, Table I".into(),
            assumed: Vec::new(),
            sensor: SensorSpec {
                pixel_pitch: 0.009,
                pixels: 4095,
                pixel_pitch_y: None,
                pixels_y: None,
            },
            mla: MlaSpec {
                pitch: 0.135,
                focal_length: 0.35,
                lenses: 273,
                sensor_distance: 0.42,
                shift: 0.0,
                pitch_y: None,
                lenses_y: None,
                shift_y: 0.0,
                ..MlaSpec::default()
            },
            main_lens: Some(MainLensSpec::thick(80.0, 40.0, 0.0, 100.0)),
            eca: EcaSpec::default(),
        }
    }

    /// The afocal version of the Table I camera (`b = f_p`): the
    /// `bishop-afocal` preset.
    pub fn table_i_afocal() -> CameraSpec {
        let mut s = CameraSpec::table_i_focused();
        s.name = "bishop-afocal".into();
        s.description =
            "Afocal version of the Table I camera of the ECA paper; sensor at f_p".into();
        s.mla.sensor_distance = 0.35;
        s
    }

    /// Reads a numeric parameter by key (see [`NUMERIC_KEYS`]). `None` for a
    /// main-lens key when there is no main lens.
    pub fn get(&self, key: &str) -> Result<Option<f64>, SpecError> {
        if let Some((n, k)) = crate::keys::lens_type_key(key) {
            let t = self.mla.types.get(n - 1).ok_or_else(|| no_type(key, n))?;
            return Ok(match k {
                "focal_length" => Some(t.focal_length),
                _ => t.aperture_diameter,
            });
        }
        let ml = self.main_lens.as_ref();
        Ok(match key {
            "sensor.pixel_pitch" => Some(self.sensor.pixel_pitch),
            "sensor.pixels" => Some(self.sensor.pixels as f64),
            "mla.pitch" => Some(self.mla.pitch),
            "mla.focal_length" => Some(self.mla.focal_length),
            "mla.lenses" => Some(self.mla.lenses as f64),
            "mla.sensor_distance" => Some(self.mla.sensor_distance),
            "mla.shift" => Some(self.mla.shift),
            "main_lens.focal_length"
            | "main_lens.diameter"
            | "main_lens.principal_plane_separation"
                if ml.is_some_and(|m| m.prescription.is_some()) =>
            {
                None
            }
            "main_lens.focal_length" => ml.map(|m| m.focal_length),
            "main_lens.diameter" => ml.map(|m| m.diameter),
            "main_lens.principal_plane_separation" => ml.map(|m| m.principal_plane_separation),
            "main_lens.position" => ml.map(|m| m.position),
            "sensor.pixel_pitch_y" => self.sensor.pixel_pitch_y,
            "sensor.pixels_y" => self.sensor.pixels_y.map(|v| v as f64),
            "mla.pitch_y" => self.mla.pitch_y,
            "mla.lenses_y" => self.mla.lenses_y.map(|v| v as f64),
            "mla.shift_y" => Some(self.mla.shift_y),
            "main_lens.exit_pupil_position" => ml.and_then(|m| m.exit_pupil_position),
            "mla.row_pitch" => self.mla.row_pitch,
            "mla.rotation" => Some(self.mla.rotation),
            "mla.aperture_diameter" => self.mla.aperture_diameter,
            _ => return Err(unknown(key)),
        })
    }

    /// Sets a numeric parameter by key (see [`NUMERIC_KEYS`]). Counts must be
    /// integral. Setting a main-lens key when there is no main lens is an
    /// error naming the key. The spec is not validated here; call
    /// [`CameraSpec::validate`].
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), SpecError> {
        let as_count = |parameter: &'static str| -> Result<i64, SpecError> {
            if value.is_finite() && value == (value as i64) as f64 {
                Ok(value as i64)
            } else {
                Err(SpecError::OutOfRange {
                    parameter,
                    value,
                    allowed: COUNT,
                })
            }
        };
        if let Some((n, k)) = crate::keys::lens_type_key(key) {
            let t = self
                .mla
                .types
                .get_mut(n - 1)
                .ok_or_else(|| no_type(key, n))?;
            match k {
                "focal_length" => t.focal_length = value,
                _ => t.aperture_diameter = Some(value),
            }
            return Ok(());
        }
        let key_static = NUMERIC_KEYS
            .iter()
            .copied()
            .find(|k| *k == key)
            .ok_or_else(|| unknown(key))?;
        if key_static.starts_with("main_lens.") && self.main_lens.is_none() {
            return Err(SpecError::Inconsistent {
                parameter: key_static,
                value,
                reason: "this camera has no [main_lens] section".into(),
            });
        }
        match key_static {
            "sensor.pixel_pitch" => self.sensor.pixel_pitch = value,
            "sensor.pixels" => self.sensor.pixels = as_count("sensor.pixels")?,
            "mla.pitch" => self.mla.pitch = value,
            "mla.focal_length" => self.mla.focal_length = value,
            "mla.lenses" => self.mla.lenses = as_count("mla.lenses")?,
            "mla.sensor_distance" => self.mla.sensor_distance = value,
            "mla.shift" => self.mla.shift = value,
            "sensor.pixel_pitch_y" => self.sensor.pixel_pitch_y = Some(value),
            "sensor.pixels_y" => self.sensor.pixels_y = Some(as_count("sensor.pixels_y")?),
            "mla.pitch_y" => self.mla.pitch_y = Some(value),
            "mla.lenses_y" => self.mla.lenses_y = Some(as_count("mla.lenses_y")?),
            "mla.shift_y" => self.mla.shift_y = value,
            "mla.row_pitch" => self.mla.row_pitch = Some(value),
            "mla.rotation" => self.mla.rotation = value,
            "mla.aperture_diameter" => self.mla.aperture_diameter = Some(value),
            _ => {
                if let Some(m) = self.main_lens.as_mut() {
                    match key_static {
                        "main_lens.focal_length" => m.focal_length = value,
                        "main_lens.diameter" => m.diameter = value,
                        "main_lens.principal_plane_separation" => {
                            m.principal_plane_separation = value
                        }
                        "main_lens.exit_pupil_position" => m.exit_pupil_position = Some(value),
                        _ => m.position = value,
                    }
                }
            }
        }
        Ok(())
    }

    /// Checks every value and combination and returns the always-valid
    /// [`Camera`].
    ///
    /// Rules: lengths finite in `[1e-12, 1e9]` mm; shift and principal-plane
    /// separation finite in `[-1e9, 1e9]` mm; counts in `[1, 2^30]`;
    /// `mla.pitch ≥ sensor.pixel_pitch` (every lens covers a pixel centre);
    /// the main lens in front of the MLA (`main_lens.position > 0`, so neither
    /// the MLA nor the sensor is at the main lens); at least one pixel behind
    /// a micro-lens. A Q_W-centred afocal camera with a non-integer number of
    /// pixels per micro-lens is accepted: it has no exact ECA, which
    /// [`crate::Eca::existence`] reports (the P_W-centred cameras are built).
    pub fn validate(&self) -> Result<Camera, SpecError> {
        let pixel_pitch = length("sensor.pixel_pitch", self.sensor.pixel_pitch)?;
        let pixels = count("sensor.pixels", self.sensor.pixels)?;
        let pitch = length("mla.pitch", self.mla.pitch)?;
        let mla_focal = length("mla.focal_length", self.mla.focal_length)?;
        let lenses = count("mla.lenses", self.mla.lenses)?;
        let b = length("mla.sensor_distance", self.mla.sensor_distance)?;
        let shift = signed_length("mla.shift", self.mla.shift)?;
        let mut prescription = None;
        let main = match &self.main_lens {
            None => None,
            Some(m) if m.prescription.is_some() => {
                let (main, lens) = validate_prescription_lens(m)?;
                prescription = Some(alloc::boxed::Box::new(lens));
                Some(main)
            }
            Some(m) => {
                let focal_length = length("main_lens.focal_length", m.focal_length)?;
                let diameter = length("main_lens.diameter", m.diameter)?;
                let separation = signed_length(
                    "main_lens.principal_plane_separation",
                    m.principal_plane_separation,
                )?;
                let position = length("main_lens.position", m.position).map_err(|_| {
                    SpecError::OutOfRange {
                        parameter: "main_lens.position",
                        value: m.position,
                        allowed: "a finite distance in [1e-12, 1e9] mm in front of the MLA \
                                  (the MLA is at z = 0 and the sensor behind it)",
                    }
                })?;
                let exit_pupil_position = match m.exit_pupil_position {
                    Some(z) => Some(signed_length("main_lens.exit_pupil_position", z)?),
                    None => None,
                };
                Some(MainLens {
                    focal_length,
                    diameter,
                    principal_plane_separation: separation,
                    position,
                    exit_pupil_position,
                    anchor: None,
                })
            }
        };
        if pitch < pixel_pitch {
            return Err(SpecError::Inconsistent {
                parameter: "mla.pitch",
                value: pitch,
                reason: alloc::format!(
                    "a micro-lens must be at least one pixel wide \
                     (mla.pitch >= sensor.pixel_pitch = {pixel_pitch})"
                ),
            });
        }
        let y = match (self.sensor.pixels_y, self.mla.lenses_y) {
            (None, None) => {
                for (k, v) in [
                    ("sensor.pixel_pitch_y", self.sensor.pixel_pitch_y),
                    ("mla.pitch_y", self.mla.pitch_y),
                ] {
                    if let Some(v) = v {
                        return Err(SpecError::Inconsistent {
                            parameter: k,
                            value: v,
                            reason: "a y extent needs both sensor.pixels_y and mla.lenses_y".into(),
                        });
                    }
                }
                None
            }
            (Some(py), Some(ly)) => Some(YSection {
                pixel_pitch: length(
                    "sensor.pixel_pitch_y",
                    self.sensor.pixel_pitch_y.unwrap_or(pixel_pitch),
                )?,
                pixels: count("sensor.pixels_y", py)?,
                pitch: length("mla.pitch_y", self.mla.pitch_y.unwrap_or(pitch))?,
                lenses: count("mla.lenses_y", ly)?,
                shift: signed_length("mla.shift_y", self.mla.shift_y)?,
            }),
            (Some(py), None) => {
                return Err(SpecError::Inconsistent {
                    parameter: "sensor.pixels_y",
                    value: py as f64,
                    reason: "a two-dimensional sensor needs mla.lenses_y too".into(),
                });
            }
            (None, Some(ly)) => {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.lenses_y",
                    value: ly as f64,
                    reason: "a two-dimensional lens array needs sensor.pixels_y too".into(),
                });
            }
        };
        let camera = Camera {
            pixel_pitch,
            pixels,
            pitch,
            mla_focal,
            lenses,
            b,
            shift,
            main,
            prescription,
            afocal_centre: self.eca.afocal_centre,
            y,
            pairing: self.eca.pairing,
            vignetting: self.eca.vignetting,
            lattice: None,
        };
        let mut camera = camera;
        camera.lattice = self.validate_lattice(&camera)?.map(alloc::boxed::Box::new);
        if camera.lattice.is_some() {
            self.check_assumed()?;
            return Ok(camera);
        }
        if let Some(ys) = camera.y_camera() {
            if ys.paired_lens_range().is_none() {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.shift_y",
                    value: ys.shift,
                    reason: "no pixel centre lies behind any micro-lens along y".into(),
                });
            }
            if ys.pitch < ys.pixel_pitch {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.pitch_y",
                    value: ys.pitch,
                    reason: "a micro-lens must be at least one pixel wide along y".into(),
                });
            }
        }
        if camera.paired_lens_range().is_none() {
            return Err(SpecError::Inconsistent {
                parameter: "mla.shift",
                value: shift,
                reason: "no pixel centre lies behind any micro-lens: the array does not \
                         overlap the sensor"
                    .into(),
            });
        }
        self.check_assumed()?;
        Ok(camera)
    }
}

impl CameraSpec {
    /// The `assumed` keys name parameters of the format.
    fn check_assumed(&self) -> Result<(), SpecError> {
        for key in &self.assumed {
            let k = key.as_str();
            let known = NUMERIC_KEYS.contains(&k)
                || crate::keys::lens_type_key(k).is_some()
                || matches!(
                    k,
                    "mla.lattice" | "mla.rows" | "mla.aperture" | "mla.type_tile"
                );
            if !known {
                return Err(unknown(key));
            }
        }
        Ok(())
    }

    /// Whether the description uses a lattice feature beyond a product of
    /// sections.
    pub(crate) fn uses_lattice(&self) -> bool {
        let m = &self.mla;
        m.lattice != LatticeKind::Rectangular
            || m.rows.is_some()
            || m.row_pitch.is_some()
            || m.rotation != 0.0
            || m.aperture != ApertureShape::Cell
            || m.aperture_diameter.is_some()
            || !m.types.is_empty()
            || !m.type_tile.is_empty()
    }

    /// The lattice and its lens types, when the description asks for one.
    fn validate_lattice(&self, c: &Camera) -> Result<Option<(Lattice, LensTypes)>, SpecError> {
        if !self.uses_lattice() {
            return Ok(None);
        }
        let m = &self.mla;
        if c.main.is_none() {
            return Err(SpecError::Inconsistent {
                parameter: "mla.lattice",
                value: f64::NAN,
                reason: "a two-dimensional lattice needs a [main_lens] section".into(),
            });
        }
        let Some(y) = c.y else {
            return Err(SpecError::Inconsistent {
                parameter: "mla.lattice",
                value: f64::NAN,
                reason: "a lattice (hexagonal, rotated, circular apertures or lens types) needs                          a two-dimensional camera: sensor.pixels_y and mla.lenses_y"
                    .into(),
            });
        };
        if c.vignetting {
            return Err(SpecError::Inconsistent {
                parameter: "eca.vignetting",
                value: 1.0,
                reason: "vignetting is not modelled for two-dimensional lattices".into(),
            });
        }
        if !matches!(
            c.pairing,
            crate::options::Pairing::StraightBehind | crate::options::Pairing::MicroImageCentre
        ) {
            return Err(SpecError::Inconsistent {
                parameter: "eca.pairing",
                value: f64::NAN,
                reason: "a two-dimensional lattice pairs pixels straight-behind or by                          micro-image centres"
                    .into(),
            });
        }
        let hex = m.lattice == LatticeKind::Hexagonal;
        if !hex {
            if let Some(h) = m.row_pitch {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.row_pitch",
                    value: h,
                    reason: "a rectangular lattice's rows are mla.pitch_y apart".into(),
                });
            }
            if m.rows == Some(RowAxis::Y) {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.rows",
                    value: f64::NAN,
                    reason: "the row axis applies to hexagonal lattices".into(),
                });
            }
        } else if let Some(py) = m.pitch_y {
            return Err(SpecError::Inconsistent {
                parameter: "mla.pitch_y",
                value: py,
                reason: "a hexagonal lattice has one pitch; the rows are mla.row_pitch apart"
                    .into(),
            });
        }
        let rows = m.rows.unwrap_or_default();
        let (pitch, row_pitch, lenses) = match (hex, rows) {
            (false, _) => (c.pitch, Some(y.pitch), (c.lenses, y.lenses)),
            (true, RowAxis::X) => (c.pitch, m.row_pitch, (c.lenses, y.lenses)),
            (true, RowAxis::Y) => (c.pitch, m.row_pitch, (y.lenses, c.lenses)),
        };
        if let Some(h) = row_pitch {
            length("mla.row_pitch", h)?;
        }
        let lattice = Lattice::new(
            LatticeGeometry {
                kind: m.lattice,
                rows,
                pitch,
                row_pitch,
                rotation: m.rotation,
                offset: (c.shift, y.shift),
                lenses,
                aperture: m.aperture,
                aperture_diameter: m.aperture_diameter,
            },
            Sensor2d {
                pitch: (c.pixel_pitch, y.pixel_pitch),
                pixels: (c.pixels, y.pixels),
            },
        )?;
        let inscribed = lattice.inscribed_diameter();
        let mut types = alloc::vec![LensType {
            focal_length: c.mla_focal,
            aperture_diameter: None,
        }];
        for t in &m.types {
            let focal_length = length("mla.types.N.focal_length", t.focal_length)?;
            if let Some(d) = t.aperture_diameter
                && !(d.is_finite() && d > 0.0 && d <= inscribed)
            {
                return Err(SpecError::OutOfRange {
                    parameter: "mla.types.N.aperture_diameter",
                    value: d,
                    allowed: "a circle inside the lens cell (at most its inscribed diameter)",
                });
            }
            types.push(LensType {
                focal_length,
                aperture_diameter: t.aperture_diameter,
            });
        }
        let types = LensTypes::new(types, &m.type_tile)?;
        if c.pairing == crate::options::Pairing::MicroImageCentre {
            let pupil = c
                .main
                .map(|ml| ml.exit_pupil_position.unwrap_or(ml.position));
            if !pupil.is_some_and(|e| e > 0.0) {
                return Err(SpecError::Inconsistent {
                    parameter: "main_lens.exit_pupil_position",
                    value: pupil.unwrap_or(f64::NAN),
                    reason: "micro-image centres need an exit pupil in front of the MLA (> 0 mm)"
                        .into(),
                });
            }
        }
        Ok(Some((lattice, types)))
    }
}

fn no_type(key: &str, n: usize) -> SpecError {
    SpecError::Inconsistent {
        parameter: "mla.types",
        value: n as f64,
        reason: alloc::format!(
            "{key}: this array has no lens type {n} (types 1.. are the [[mla.types]] entries)"
        ),
    }
}

fn unknown(key: &str) -> SpecError {
    SpecError::UnknownKey {
        key: key.into(),
        suggestion: closest_key(key, NUMERIC_KEYS),
    }
}

/// A validated main lens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MainLens {
    /// `f_H` (mm).
    pub focal_length: f64,
    /// Clear aperture (mm).
    pub diameter: f64,
    /// `L_H` (mm).
    pub principal_plane_separation: f64,
    /// `H_z` (mm).
    pub position: f64,
    /// z of the exit pupil (mm), when given.
    pub exit_pupil_position: Option<f64>,
    /// Where a prescription's vertex sits, when the lens is one.
    pub anchor: Option<LensAnchor>,
}

/// A prescription main lens's placement: the vertex `main_lens.position`
/// places and the offsets of the back principal plane and the exit pupil
/// from it (model z, mm), which stay fixed when the lens moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensAnchor {
    /// The vertex placed.
    pub vertex: crate::options::LensVertex,
    /// Its z (mm): `main_lens.position`.
    pub vertex_position: f64,
    /// `H_z − vertex_position`.
    pub back_plane: f64,
    /// Exit pupil z `− vertex_position`.
    pub exit_pupil: f64,
    /// The prescription's first-order data (placed again as the lens
    /// moves).
    pub first_order: crate::prescription::FirstOrder,
}

/// The keys a prescription lens's errors name: its position and its
/// prescription.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LensKeys {
    pub position: &'static str,
    pub prescription: &'static str,
}

const MAIN_LENS_KEYS: LensKeys = LensKeys {
    position: "main_lens.position",
    prescription: "main_lens.prescription",
};

/// The thick lens and exit pupil of a prescription placed at `position`
/// (its vertex's z), checked: the lens converges, its image space is air,
/// its last vertex and back principal plane are in front of the MLA.
fn prescription_lens(
    fo: &crate::prescription::FirstOrder,
    vertex: crate::options::LensVertex,
    position: f64,
) -> Result<MainLens, SpecError> {
    place_prescription(fo, vertex, position, MAIN_LENS_KEYS, true)
}

/// [`prescription_lens`] for any optic: `in_front` requires the last
/// vertex and the back principal plane at `z > 0` (a micro-lens camera's
/// main lens); a design's optics only need finite positions.
pub(crate) fn place_prescription(
    fo: &crate::prescription::FirstOrder,
    vertex: crate::options::LensVertex,
    position: f64,
    keys: LensKeys,
    in_front: bool,
) -> Result<MainLens, SpecError> {
    use crate::options::LensVertex;
    let bad = |reason: String| SpecError::Inconsistent {
        parameter: keys.position,
        value: position,
        reason,
    };
    if !position.is_finite() || position.abs() > 1e9 {
        return Err(SpecError::OutOfRange {
            parameter: keys.position,
            value: position,
            allowed: "a finite vertex position in [-1e9, 1e9] mm",
        });
    }
    let f = |e: crate::ExtReal| e.finite();
    let (Some(efl), Some(bpp), Some(lh), Some(ep), Some(epd)) = (
        f(fo.efl),
        f(fo.back_principal_plane),
        f(fo.principal_plane_separation),
        f(fo.exit_pupil),
        f(fo.exit_pupil_diameter),
    ) else {
        return Err(SpecError::Invalid {
            parameter: keys.prescription,
            reason: "the lens is afocal or its exit pupil is at infinity; allowed: a focusing \
                     lens with a finite exit pupil"
                .into(),
        });
    };
    if efl <= 0.0 {
        return Err(SpecError::Invalid {
            parameter: keys.prescription,
            reason: alloc::format!(
                "its effective focal length is {efl} mm; allowed: a converging main lens \
                 (focal length > 0)"
            ),
        });
    }
    // Model z grows toward the object: the last vertex is `length` behind
    // the first, and prescription distances from the last vertex run
    // toward the MLA (−z).
    let last = match vertex {
        LensVertex::Last => position,
        LensVertex::First => position - fo.length,
    };
    if in_front && last <= 0.0 {
        return Err(bad(alloc::format!(
            "the last vertex would be at z = {last} mm; allowed: the lens in front of the MLA \
             (z > 0)"
        )));
    }
    let h = if in_front {
        length(keys.position, last - bpp).map_err(|_| {
            bad(alloc::format!(
                "the back principal plane would be at z = {} mm; allowed: in front of the MLA \
                 (z > 0)",
                last - bpp
            ))
        })?
    } else {
        signed_length(keys.position, last - bpp)?
    };
    let diameter = length(keys.prescription, epd)?;
    let exit = last - ep;
    Ok(MainLens {
        focal_length: length(keys.prescription, efl)?,
        diameter,
        principal_plane_separation: signed_length(keys.prescription, lh)?,
        position: h,
        exit_pupil_position: Some(signed_length(keys.prescription, exit)?),
        anchor: Some(LensAnchor {
            vertex,
            vertex_position: position,
            back_plane: h - position,
            exit_pupil: exit - position,
            first_order: *fo,
        }),
    })
}

/// Checks a prescription (`key` names it in errors): valid surfaces, image
/// space in air.
pub(crate) fn checked_prescription(
    spec: &crate::prescription::PrescriptionSpec,
    key: &'static str,
) -> Result<crate::prescription::Prescription, SpecError> {
    let lens = spec.build().map_err(|e| SpecError::Invalid {
        parameter: key,
        reason: alloc::format!("{e}"),
    })?;
    if lens.surfaces().last().is_some_and(|s| s.index != 1.0) {
        return Err(SpecError::Invalid {
            parameter: key,
            reason: "the last surface's index is not 1; allowed: a lens with its image space \
                     in air"
                .into(),
        });
    }
    Ok(lens)
}

/// Validates a `[main_lens]` with a prescription: the thick-lens keys are
/// not given, the surfaces are valid; the placed lens and the prescription.
fn validate_prescription_lens(
    m: &MainLensSpec,
) -> Result<(MainLens, crate::prescription::Prescription), SpecError> {
    for (k, v) in [
        ("main_lens.focal_length", m.focal_length),
        ("main_lens.diameter", m.diameter),
        (
            "main_lens.principal_plane_separation",
            m.principal_plane_separation,
        ),
    ] {
        if v != 0.0 {
            return Err(SpecError::Inconsistent {
                parameter: k,
                value: v,
                reason: "a prescription main lens takes it from its first-order data; allowed: \
                         main_lens.position and main_lens.vertex besides the prescription"
                    .into(),
            });
        }
    }
    if let Some(z) = m.exit_pupil_position {
        return Err(SpecError::Inconsistent {
            parameter: "main_lens.exit_pupil_position",
            value: z,
            reason: "a prescription main lens takes it from its first-order data (the stop \
                     imaged by the surfaces after it)"
                .into(),
        });
    }
    let spec = m.prescription.as_ref().expect("a prescription");
    let lens = checked_prescription(spec, "main_lens.prescription")?;
    Ok((
        prescription_lens(&lens.first_order(), m.vertex, m.position)?,
        lens,
    ))
}

impl MainLens {
    /// The lens for the imaging matrices.
    pub fn lens(&self) -> crate::optics::Lens {
        crate::optics::Lens::thick(
            self.focal_length,
            self.position,
            self.principal_plane_separation,
        )
    }
}

/// A validated micro-lens light-field camera. Always valid: only
/// [`CameraSpec::validate`] makes one.
///
/// Index conventions (docs/model.md, "Conventions"): micro-lens `t ∈ 0..n_p` has centre
/// `x_t = t_p + d_p (t - (n_p - 1)/2)` (paper index `t + 1`); pixel
/// `v ∈ 0..n_s` has centre `x_v = d_s (v - (n_s - 1)/2)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pixel_pitch: f64,
    pixels: u32,
    pitch: f64,
    mla_focal: f64,
    lenses: u32,
    b: f64,
    shift: f64,
    main: Option<MainLens>,
    /// The main lens's validated prescription, when it is one (its
    /// first-order data are in `main`).
    prescription: Option<alloc::boxed::Box<crate::prescription::Prescription>>,
    afocal_centre: AfocalCentre,
    y: Option<YSection>,
    pairing: crate::options::Pairing,
    vignetting: bool,
    /// The two-dimensional lattice, when the description asks for more
    /// than a product of an x and a y section.
    lattice: Option<alloc::boxed::Box<(Lattice, LensTypes)>>,
}

/// The y extent of a two-dimensional micro-lens camera.
#[derive(Clone, Copy, Debug, PartialEq)]
struct YSection {
    pixel_pitch: f64,
    pixels: u32,
    pitch: f64,
    lenses: u32,
    shift: f64,
}

impl Camera {
    /// Pixel pitch `d_s` (mm).
    #[inline]
    pub fn pixel_pitch(&self) -> f64 {
        self.pixel_pitch
    }
    /// Number of pixels `n_s`.
    #[inline]
    pub fn pixels(&self) -> u32 {
        self.pixels
    }
    /// Micro-lens pitch `d_p` (mm).
    #[inline]
    pub fn mla_pitch(&self) -> f64 {
        self.pitch
    }
    /// Micro-lens focal length `f_p` (mm).
    #[inline]
    pub fn mla_focal_length(&self) -> f64 {
        self.mla_focal
    }
    /// Number of micro-lenses `n_p`.
    #[inline]
    pub fn lenses(&self) -> u32 {
        self.lenses
    }
    /// Sensor–MLA distance `b` (mm).
    #[inline]
    pub fn sensor_distance(&self) -> f64 {
        self.b
    }
    /// MLA shift `t_p` (mm).
    #[inline]
    pub fn shift(&self) -> f64 {
        self.shift
    }
    /// The main lens, if any.
    #[inline]
    pub fn main_lens(&self) -> Option<&MainLens> {
        self.main.as_ref()
    }
    /// The main lens's prescription, validated, when it is a real lens.
    #[inline]
    pub fn prescription(&self) -> Option<&crate::prescription::Prescription> {
        self.prescription.as_deref()
    }
    /// Which ECA an afocal camera gets.
    #[inline]
    pub fn afocal_centre(&self) -> AfocalCentre {
        self.afocal_centre
    }

    /// The pairing rule asked for (the [`crate::Eca`] itself always uses
    /// the paper's straight-behind rule; see [`Camera::needs_general_path`]).
    #[inline]
    pub fn pairing(&self) -> crate::options::Pairing {
        self.pairing
    }
    /// Whether vignetting was asked for.
    #[inline]
    pub fn vignetting(&self) -> bool {
        self.vignetting
    }
    /// Whether the options ask for more than the paper's model (another
    /// pairing rule or vignetting): the ECA must then come from the general
    /// path, [`crate::design::DesignEca`] of
    /// [`crate::design::DesignSpec::from_camera`].
    #[inline]
    pub fn needs_general_path(&self) -> bool {
        self.lattice.is_none()
            && (self.pairing != crate::options::Pairing::StraightBehind || self.vignetting)
    }
    /// Whether the camera declares a y extent (a two-dimensional grid).
    #[inline]
    pub fn is_two_dimensional(&self) -> bool {
        self.y.is_some()
    }
    /// The y section as a camera of its own (same optics, the y pixel and
    /// lens grids), or `None` for a one-dimensional camera. Its ECA gives the
    /// vertical coordinates of the two-dimensional grid.
    pub fn y_camera(&self) -> Option<Camera> {
        let y = self.y?;
        let mut c = self.clone();
        c.pixel_pitch = y.pixel_pitch;
        c.pixels = y.pixels;
        c.pitch = y.pitch;
        c.lenses = y.lenses;
        c.shift = y.shift;
        c.y = None;
        Some(c)
    }

    /// Whether the camera is afocal: `b == f_p` exactly (the exact weight
    /// `f_p - b` of the pixel images through the micro-lenses is zero).
    #[inline]
    pub fn is_afocal(&self) -> bool {
        self.b == self.mla_focal
    }

    /// The Table II configuration (Galilean `b < f_p`, afocal, Keplerian).
    #[inline]
    pub fn configuration(&self) -> Configuration {
        if self.b < self.mla_focal {
            Configuration::Galilean
        } else if self.b > self.mla_focal {
            Configuration::Keplerian
        } else {
            Configuration::Afocal
        }
    }

    /// Centre `x_t` of micro-lens `t` (0-based), with one rounding.
    #[inline]
    pub fn lens_centre(&self, t: u32) -> f64 {
        use crate::float::Float;
        let k = t as f64 - (self.lenses as f64 - 1.0) * 0.5;
        self.pitch.mul_add_(k, self.shift)
    }

    /// Centre `x_v` of pixel `v` (0-based).
    #[inline]
    pub fn pixel_centre(&self, v: u32) -> f64 {
        self.pixel_pitch * (v as f64 - (self.pixels as f64 - 1.0) * 0.5)
    }

    /// The same camera with the main lens at `position` (`H_z`), validated.
    /// Fails when there is no main lens or the position is out of range.
    pub fn with_main_lens_position(&self, position: f64) -> Result<Camera, SpecError> {
        let mut c = self.clone();
        match c.main.as_mut() {
            None => Err(SpecError::Inconsistent {
                parameter: "main_lens.position",
                value: position,
                reason: "this camera has no [main_lens] section".into(),
            }),
            Some(m) => {
                match m.anchor {
                    None => m.position = length("main_lens.position", position)?,
                    Some(a) => *m = prescription_lens(&a.first_order, a.vertex, position)?,
                }
                Ok(c)
            }
        }
    }

    /// The two-dimensional lattice and its lens types, when the camera has
    /// one (a hexagonal or rotated lattice, circular apertures or several
    /// lens types): its ECA is [`crate::lattice_eca::LatticeEca`].
    pub fn lattice(&self) -> Option<(&Lattice, &LensTypes)> {
        self.lattice.as_deref().map(|(l, t)| (l, t))
    }

    /// The lattice keys of the description (defaults without a lattice).
    fn lattice_spec(&self) -> MlaSpec {
        let Some((l, t)) = self.lattice() else {
            return MlaSpec::default();
        };
        let hex = l.kind() == LatticeKind::Hexagonal;
        MlaSpec {
            lattice: l.kind(),
            rows: hex.then_some(l.rows()),
            row_pitch: hex.then_some(l.row_pitch()),
            rotation: l.rotation(),
            aperture: l.aperture(),
            aperture_diameter: (l.aperture() == ApertureShape::Circle)
                .then(|| l.aperture_widths().0),
            types: t.types()[1..]
                .iter()
                .map(|t| LensTypeSpec {
                    focal_length: t.focal_length,
                    aperture_diameter: t.aperture_diameter,
                })
                .collect(),
            type_tile: t.tile_rows(),
            pitch_y: if hex { None } else { self.y.map(|y| y.pitch) },
            ..MlaSpec::default()
        }
    }

    /// A section of this camera for the closed forms: the given pixel and
    /// lens grids along one axis, the focal length `fp`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn section(
        &self,
        pixel_pitch: f64,
        pixels: u32,
        pitch: f64,
        lenses: u32,
        shift: f64,
        fp: f64,
    ) -> Camera {
        let mut c = self.clone();
        c.pixel_pitch = pixel_pitch;
        c.pixels = pixels;
        c.pitch = pitch;
        c.lenses = lenses;
        c.shift = shift;
        c.mla_focal = fp;
        c.y = None;
        c.lattice = None;
        c.pairing = crate::options::Pairing::StraightBehind;
        c
    }

    /// The description this camera was validated from (round trip).
    pub fn to_spec(&self) -> CameraSpec {
        CameraSpec {
            name: String::new(),
            description: String::new(),
            source: String::new(),
            assumed: Vec::new(),
            sensor: SensorSpec {
                pixel_pitch: self.pixel_pitch,
                pixels: self.pixels as i64,
                pixel_pitch_y: self.y.map(|y| y.pixel_pitch),
                pixels_y: self.y.map(|y| y.pixels as i64),
            },
            mla: MlaSpec {
                pitch: self.pitch,
                focal_length: self.mla_focal,
                lenses: self.lenses as i64,
                sensor_distance: self.b,
                shift: self.shift,
                pitch_y: self.y.map(|y| y.pitch),
                lenses_y: self.y.map(|y| y.lenses as i64),
                shift_y: self.y.map_or(0.0, |y| y.shift),
                ..self.lattice_spec()
            },
            main_lens: self.main.map(|m| match (m.anchor, &self.prescription) {
                (Some(a), Some(p)) => MainLensSpec {
                    focal_length: 0.0,
                    diameter: 0.0,
                    principal_plane_separation: 0.0,
                    position: a.vertex_position,
                    exit_pupil_position: None,
                    prescription: Some(crate::prescription::PrescriptionSpec::of(p)),
                    vertex: a.vertex,
                },
                _ => MainLensSpec {
                    focal_length: m.focal_length,
                    diameter: m.diameter,
                    principal_plane_separation: m.principal_plane_separation,
                    position: m.position,
                    exit_pupil_position: m.exit_pupil_position,
                    prescription: None,
                    vertex: Default::default(),
                },
            }),
            eca: EcaSpec {
                afocal_centre: self.afocal_centre,
                pairing: self.pairing,
                vignetting: self.vignetting,
            },
        }
    }

    /// The micro-lens behind which pixel `v` lies under the straight-behind
    /// rule (docs/model.md: `x_v ∈ [x_t - d_p/2, x_t + d_p/2)`), decided on
    /// the exact values of the inputs; `None` when it lies behind no lens.
    pub fn lens_of_pixel(&self, v: u32) -> Option<u32> {
        pairing::lens_of_pixel(self, v)
    }

    /// The range of micro-lenses that have at least one paired pixel, or
    /// `None` when no pixel is paired.
    pub fn paired_lens_range(&self) -> Option<(u32, u32)> {
        pairing::paired_lens_range(self)
    }
}

/// Sensor–MLA configuration (paper Table II rows).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Configuration {
    /// `b < f_p`.
    Galilean,
    /// `b = f_p`.
    Afocal,
    /// `b > f_p`.
    Keplerian,
}

impl Configuration {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Configuration::Galilean => "galilean",
            Configuration::Afocal => "afocal",
            Configuration::Keplerian => "keplerian",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_i_validates() {
        let c = CameraSpec::table_i_focused().validate().unwrap();
        assert_eq!(c.configuration(), Configuration::Keplerian);
        assert!(CameraSpec::table_i_afocal().validate().unwrap().is_afocal());
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let mut s = CameraSpec::table_i_focused();
        s.sensor.pixel_pitch = f64::NAN;
        assert_eq!(s.validate().unwrap_err().parameter(), "sensor.pixel_pitch");
        let mut s = CameraSpec::table_i_focused();
        s.mla.lenses = 0;
        assert_eq!(s.validate().unwrap_err().parameter(), "mla.lenses");
        let mut s = CameraSpec::table_i_focused();
        s.main_lens.as_mut().unwrap().position = 0.0;
        let e = s.validate().unwrap_err();
        assert_eq!(e.parameter(), "main_lens.position");
        assert!(e.to_string().contains("in front of the MLA"));
        let mut s = CameraSpec::table_i_focused();
        s.mla.shift = 1e3;
        assert_eq!(s.validate().unwrap_err().parameter(), "mla.shift");
    }

    #[test]
    fn set_and_get_by_key() {
        let mut s = CameraSpec::table_i_focused();
        s.set("main_lens.position", 120.0).unwrap();
        assert_eq!(s.get("main_lens.position").unwrap(), Some(120.0));
        let e = s.set("main_lens.postion", 1.0).unwrap_err();
        assert_eq!(
            e,
            SpecError::UnknownKey {
                key: "main_lens.postion".into(),
                suggestion: Some("main_lens.position")
            }
        );
        assert!(s.set("sensor.pixels", 10.5).is_err());
    }

    #[cfg(feature = "serde")]
    #[test]
    fn toml_round_trip_and_unknown_keys() {
        let text = r#"
            name = "bishop-focused"
            [sensor]
            pixel_pitch = 0.009
            pixels = 4095
            [mla]
            pitch = 0.135
            focal_length = 0.35
            lenses = 273
            sensor_distance = 0.42
            [main_lens]
            focal_length = 80.0
            diameter = 40.0
            position = 100.0
        "#;
        let spec: CameraSpec = toml::from_str(text).unwrap();
        let mut expected = CameraSpec::table_i_focused();
        expected.description.clear();
        expected.source.clear();
        assert_eq!(spec, expected);
        let bad = text.replace("pitch = 0.135", "pich = 0.135");
        let err = toml::from_str::<CameraSpec>(&bad).unwrap_err().to_string();
        assert!(err.contains("pich"), "{err}");
        // Without a main lens the section is simply absent.
        let bare = &text[..text.find("[main_lens]").unwrap()];
        let spec: CameraSpec = toml::from_str(bare).unwrap();
        assert!(spec.main_lens.is_none());
        assert!(spec.validate().is_ok());
    }
}
