//! The general camera description ([`DesignSpec`], config sections
//! `[sensor]`, `[[relay]]`, `[dmu]`, `[[main]]`, `[eca]`) and its validation
//! into an always-valid [`Design`].
//!
//! Coordinates follow docs/model.md, "Conventions": the DMU plane is `z = 0`, the sensor at
//! `z = -sensor.distance`, relay optics between them, main optics at
//! `z ≥ 0`, object space beyond.

use alloc::string::String;
use alloc::vec::Vec;

use crate::optics::Lens;
use crate::spec::{
    COUNT, CameraSpec, MAX_COUNT, MAX_LENGTH, MIN_LENGTH, SpecError, closest_key, count, length,
    signed_length as signed,
};

pub use crate::keys::{DESIGN_KEYS, OPTIC_KEYS};

/// Most DMU elements in one direction of a general design: they are stored
/// one by one (about 190 bytes each with their pairing state), so 1 M
/// elements cost about 0.2 GB and 0.4 s. Real designs have a few to a few
/// thousand; a regular micro-lens array of more lenses is a micro-lens
/// camera (`[mla]`), built lazily without this limit.
pub const MAX_DMU_ELEMENTS: u64 = 1_000_000;
pub use crate::options::{DmuKind, Grouping, Pairing};

/// The sensor (`[sensor]`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DesignSensorSpec {
    /// Pixel pitch along x (mm).
    pub pixel_pitch: f64,
    /// Pixels along x.
    pub pixels: i64,
    /// Distance from the sensor to the DMU plane (mm): the sensor is at
    /// `z = -distance`.
    pub distance: f64,
    /// Pixel pitch along y (mm), for a two-dimensional sensor.
    #[cfg_attr(feature = "serde", serde(default))]
    pub pixel_pitch_y: Option<f64>,
    /// Pixels along y, for a two-dimensional sensor.
    #[cfg_attr(feature = "serde", serde(default))]
    pub pixels_y: Option<i64>,
}

/// One lens of the relay or the main optics (`[[relay]]`, `[[main]]`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct OpticSpec {
    /// A label for drawings and reports (e.g. "field lens").
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: String,
    /// Focal length (mm), nonzero; negative for a diverging lens. Not
    /// given with a prescription.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "crate::spec::is_zero")
    )]
    pub focal_length: f64,
    /// z of the sensor-side principal plane (mm); with a prescription, z of
    /// the vertex `vertex` names.
    pub position: f64,
    /// Signed distance to the object-side principal plane (mm); 0 for a thin
    /// lens.
    #[cfg_attr(feature = "serde", serde(default))]
    pub principal_plane_separation: f64,
    /// Clear aperture (mm); absent = unlimited (no vignetting by this lens).
    #[cfg_attr(feature = "serde", serde(default))]
    pub diameter: Option<f64>,
    /// A real lens (main optics only): its first-order data give the thick
    /// lens, and its exit pupil the design's default pupil.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub prescription: Option<crate::prescription::PrescriptionSpec>,
    /// Which vertex of the prescription `position` places.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "crate::spec::is_default")
    )]
    pub vertex: crate::options::LensVertex,
}

impl OpticSpec {
    /// A thick lens: focal length, sensor-side principal plane `z`, `L_H`
    /// and clear aperture (mm).
    pub fn thick(
        name: &str,
        focal_length: f64,
        position: f64,
        principal_plane_separation: f64,
        diameter: Option<f64>,
    ) -> OpticSpec {
        OpticSpec {
            name: name.into(),
            focal_length,
            position,
            principal_plane_separation,
            diameter,
            prescription: None,
            vertex: Default::default(),
        }
    }
}

/// The directional multiplexing unit (`[dmu]`), at `z = 0`.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DmuSpec {
    /// What the DMU is made of.
    pub kind: DmuKind,
    /// Element spacing (mm); the light pipe's width.
    #[cfg_attr(feature = "serde", serde(default))]
    pub pitch: Option<f64>,
    /// Number of elements; the light pipe's number of copies (odd).
    #[cfg_attr(feature = "serde", serde(default))]
    pub count: Option<i64>,
    /// Aperture width of each element (mm); default the pitch.
    #[cfg_attr(feature = "serde", serde(default))]
    pub aperture: Option<f64>,
    /// Focal length of each lens (mm): lens arrays and the pickup lens.
    #[cfg_attr(feature = "serde", serde(default))]
    pub focal_length: Option<f64>,
    /// Transversal shift of the array (mm); the pickup lens' offset in the
    /// pipe.
    #[cfg_attr(feature = "serde", serde(default))]
    pub shift: f64,
    /// Aperture centres (mm, ascending) of an `apertures` DMU.
    #[cfg_attr(feature = "serde", serde(default))]
    pub centres: Vec<f64>,
    /// Element spacing along y (default: `pitch`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub pitch_y: Option<f64>,
    /// Number of elements along y (two-dimensional arrays).
    #[cfg_attr(feature = "serde", serde(default))]
    pub count_y: Option<i64>,
    /// Shift along y (mm).
    #[cfg_attr(feature = "serde", serde(default))]
    pub shift_y: f64,
    /// Aperture centres along y of an `apertures` DMU (default: `centres`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub centres_y: Vec<f64>,
    /// Thin prisms on the elements of a regular array (Georgiev et al.): the
    /// element `k` steps from the array centre deviates rays by the slope
    /// `-k · deviation` (toward the axis for `deviation > 0`, so that the
    /// views converge). Default 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub deviation: f64,
}

/// ECA construction options of a design (`[eca]`).
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DesignEcaSpec {
    /// The pairing rule.
    #[cfg_attr(feature = "serde", serde(default))]
    pub pairing: Pairing,
    /// Crop each two-aperture element by the stops (lens diameters and the
    /// pupil) and drop elements that no ray gets through.
    #[cfg_attr(feature = "serde", serde(default))]
    pub vignetting: bool,
    /// z of the pupil centre used by the pupil-aware rules and the f-number
    /// check, in the space between the DMU and the main optics (an exit
    /// pupil). Default: the first main optic's principal plane, else the last
    /// relay optic's.
    #[cfg_attr(feature = "serde", serde(default))]
    pub pupil_position: Option<f64>,
    /// Pupil diameter (mm). Default: that optic's diameter.
    #[cfg_attr(feature = "serde", serde(default))]
    pub pupil_diameter: Option<f64>,
    /// How elements are grouped into cameras: one per DMU element (the
    /// default) or one per pixel offset from the micro-image centres.
    #[cfg_attr(feature = "serde", serde(default))]
    pub grouping: Grouping,
}

/// A general light-field camera description (paper Sec. IV-A, Figs. 3–4):
/// sensor, optional relay optics, a DMU, optional main optics.
///
/// ```
/// use eca_core::design::{DesignSpec, DesignEca};
/// let spec = DesignSpec::from_camera(&eca_core::CameraSpec::table_i_focused());
/// let eca = DesignEca::new(&spec.validate()?);
/// assert_eq!(eca.cameras().len(), 273);
/// # Ok::<(), eca_core::SpecError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct DesignSpec {
    /// Short identifier (preset name).
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: String,
    /// One-line description.
    #[cfg_attr(feature = "serde", serde(default))]
    pub description: String,
    /// Where the values come from.
    #[cfg_attr(feature = "serde", serde(default))]
    pub source: String,
    /// Keys whose values are assumed, not published.
    #[cfg_attr(feature = "serde", serde(default))]
    pub assumed: Vec<String>,
    /// The sensor.
    pub sensor: DesignSensorSpec,
    /// Relay optics between the sensor and the DMU, in z order.
    #[cfg_attr(feature = "serde", serde(default))]
    pub relay: Vec<OpticSpec>,
    /// The directional multiplexing unit.
    pub dmu: DmuSpec,
    /// Main optics after the DMU, in z order.
    #[cfg_attr(feature = "serde", serde(default))]
    pub main: Vec<OpticSpec>,
    /// Construction options.
    #[cfg_attr(feature = "serde", serde(default))]
    pub eca: DesignEcaSpec,
}

/// A validated optic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Optic {
    /// Its imaging matrix parameters.
    pub lens: Lens,
    /// Clear aperture, if limited.
    pub diameter: Option<f64>,
    /// A prescription's exit pupil: z and diameter (mm).
    pub exit_pupil: Option<(f64, f64)>,
}

/// A validated DMU element, in unfolded coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DmuElement {
    /// Centre x on the DMU plane (mm).
    pub centre: f64,
    /// Aperture width (mm).
    pub aperture: f64,
    /// Pairing cell width (mm): the pitch of regular arrays, the aperture of
    /// explicit ones.
    pub cell: f64,
    /// Focal length, `None` for a pinhole or an open aperture.
    pub focal_length: Option<f64>,
    /// Mirror map applied to everything behind the element (sensor side):
    /// `x ↦ offset + sign·x` (`sign = ±1`); identity `(1, 0)` without
    /// mirrors.
    pub mirror: (f64, f64),
    /// Copy number of a light pipe (0 for the real element), the element's
    /// index otherwise.
    pub label: i64,
    /// Slope deviation of a thin prism on the element (0 without one): a ray
    /// leaving it has its slope `dx/dz` increased by this.
    pub deviation: f64,
    /// The element centre in the frame of the real sensor, exactly
    /// `p·q + r` for `(p, q, r)`: the pairing decides on it exactly (a
    /// mirrored pixel `x'` relative to the centre is `sign·(x − p·q − r)`).
    pub local_centre: (f64, f64, f64),
}

/// Where the pupil of the pupil-aware rules is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pupil {
    /// z of the pupil centre (mm).
    pub z: f64,
    /// Diameter, if known.
    pub diameter: Option<f64>,
}

/// One meridional section (x or y) of a validated design.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// Pixel pitch (mm).
    pub pixel_pitch: f64,
    /// Pixel count.
    pub pixels: u32,
    /// The DMU elements, ascending by centre.
    pub elements: Vec<DmuElement>,
}

/// A validated general design. Only [`DesignSpec::validate`] makes one.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub(crate) name: String,
    pub(crate) sensor_z: f64,
    pub(crate) x: Section,
    pub(crate) y: Option<Section>,
    pub(crate) relay: Vec<Optic>,
    pub(crate) main: Vec<Optic>,
    pub(crate) kind: DmuKind,
    pub(crate) pairing: Pairing,
    pub(crate) vignetting: bool,
    pub(crate) grouping: Grouping,
    pub(crate) pupil: Option<Pupil>,
    pub(crate) regular: Option<(f64, f64)>,
}

impl Design {
    /// The preset or config name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// z of the sensor (mm).
    pub fn sensor_z(&self) -> f64 {
        self.sensor_z
    }
    /// The x section.
    pub fn x(&self) -> &Section {
        &self.x
    }
    /// The y section, for a two-dimensional design.
    pub fn y(&self) -> Option<&Section> {
        self.y.as_ref()
    }
    /// The relay optics.
    pub fn relay(&self) -> &[Optic] {
        &self.relay
    }
    /// The main optics.
    pub fn main(&self) -> &[Optic] {
        &self.main
    }
    /// The DMU kind.
    pub fn dmu_kind(&self) -> DmuKind {
        self.kind
    }
    /// The pairing rule.
    pub fn pairing(&self) -> Pairing {
        self.pairing
    }
    /// Whether vignetting crops the elements.
    pub fn vignetting(&self) -> bool {
        self.vignetting
    }
    /// How the elements are grouped into cameras.
    pub fn grouping(&self) -> Grouping {
        self.grouping
    }
    /// The pupil of the pupil-aware rules, if one is defined.
    pub fn pupil(&self) -> Option<Pupil> {
        self.pupil
    }
    /// z of the object-side principal plane of the last optic (0, the DMU
    /// plane, without main optics): the reference for real/virtual images.
    pub fn exit_z(&self) -> f64 {
        self.main.last().map_or(0.0, |o| o.lens.exit_plane_z())
    }

    /// The same design with another pairing rule and vignetting choice (for
    /// comparisons against the paper's straight-behind rule). A pupil-aware
    /// rule needs the pupil this design has; `None` when it has none.
    pub fn with_options(&self, pairing: Pairing, vignetting: bool) -> Option<Design> {
        let needs_pupil = matches!(
            pairing,
            Pairing::MicroImageCentre | Pairing::PupilProjection
        );
        if needs_pupil && self.pupil.and_then(|p| p.diameter).is_none() {
            return None;
        }
        let mut d = self.clone();
        d.pairing = pairing;
        d.vignetting = vignetting;
        Some(d)
    }

    /// The y section as a one-dimensional design (same optics), for the
    /// vertical cameras of a two-dimensional grid.
    pub fn y_design(&self) -> Option<Design> {
        let y = self.y.clone()?;
        let mut d = self.clone();
        d.x = y;
        d.y = None;
        d.regular = d.regular.map(|_| {
            let e = &d.x.elements;
            let pitch = if e.len() > 1 {
                e[1].centre - e[0].centre
            } else {
                e[0].cell
            };
            (e[0].centre, pitch)
        });
        Some(d)
    }
}

const FOCAL: &str = "a finite nonzero length with |f| in [1e-12, 1e9] mm";

fn focal(parameter: &'static str, value: f64) -> Result<f64, SpecError> {
    if value.is_finite() && (MIN_LENGTH..=MAX_LENGTH).contains(&value.abs_()) {
        Ok(value)
    } else {
        Err(SpecError::OutOfRange {
            parameter,
            value,
            allowed: FOCAL,
        })
    }
}

fn required<T: Copy>(parameter: &'static str, v: Option<T>, kind: DmuKind) -> Result<T, SpecError> {
    v.ok_or_else(|| SpecError::Invalid {
        parameter,
        reason: alloc::format!("missing; a `{}` DMU needs it", kind.as_str()),
    })
}

fn inconsistent(parameter: &'static str, value: f64, reason: String) -> SpecError {
    SpecError::Inconsistent {
        parameter,
        value,
        reason,
    }
}

impl DesignSpec {
    /// The general description of a micro-lens camera (docs/config.md): a
    /// lens-array DMU, no relay, the main lens as the only main optic. With
    /// `main_lens.exit_pupil_position` the pupil is there, with the main
    /// lens' diameter; `eca.pairing` and `eca.vignetting` carry over.
    pub fn from_camera(c: &CameraSpec) -> DesignSpec {
        let main: Vec<OpticSpec> = c
            .main_lens
            .iter()
            .map(|m| {
                OpticSpec::thick(
                    "main lens",
                    m.focal_length,
                    m.position,
                    m.principal_plane_separation,
                    // With an exit pupil given, the pupil is the stop.
                    m.exit_pupil_position.is_none().then_some(m.diameter),
                )
            })
            .collect();
        let (pupil_position, pupil_diameter) = match &c.main_lens {
            Some(m) => (
                m.exit_pupil_position,
                m.exit_pupil_position.map(|_| m.diameter),
            ),
            None => (None, None),
        };
        DesignSpec {
            name: c.name.clone(),
            description: c.description.clone(),
            source: c.source.clone(),
            assumed: Vec::new(),
            sensor: DesignSensorSpec {
                pixel_pitch: c.sensor.pixel_pitch,
                pixels: c.sensor.pixels,
                distance: c.mla.sensor_distance,
                pixel_pitch_y: c.sensor.pixel_pitch_y,
                pixels_y: c.sensor.pixels_y,
            },
            relay: Vec::new(),
            dmu: DmuSpec {
                kind: DmuKind::LensArray,
                pitch: Some(c.mla.pitch),
                count: Some(c.mla.lenses),
                aperture: None,
                focal_length: Some(c.mla.focal_length),
                shift: c.mla.shift,
                centres: Vec::new(),
                pitch_y: c.mla.pitch_y,
                count_y: c.mla.lenses_y,
                shift_y: c.mla.shift_y,
                centres_y: Vec::new(),
                deviation: 0.0,
            },
            main,
            eca: DesignEcaSpec {
                pairing: c.eca.pairing,
                vignetting: c.eca.vignetting,
                pupil_position,
                pupil_diameter,
                grouping: if c.mla.sensor_distance == c.mla.focal_length
                    && c.eca.afocal_centre == crate::options::AfocalCentre::Qw
                {
                    Grouping::PixelOffset
                } else {
                    Grouping::Element
                },
            },
        }
    }

    /// Reads a numeric parameter (see [`DESIGN_KEYS`], `relay.N.key`,
    /// `main.N.key`); `None` when it is unset.
    pub fn get(&self, key: &str) -> Result<Option<f64>, SpecError> {
        if let Some((list, i, k)) = optic_key(key) {
            let optics = if list == "relay" {
                &self.relay
            } else {
                &self.main
            };
            let o = optics
                .get(i)
                .ok_or_else(|| no_optic(key, list, optics.len()))?;
            return Ok(match k {
                "focal_length" | "principal_plane_separation" if o.prescription.is_some() => None,
                "focal_length" => Some(o.focal_length),
                "position" => Some(o.position),
                "principal_plane_separation" => Some(o.principal_plane_separation),
                _ => o.diameter,
            });
        }
        let d = &self.dmu;
        Ok(match key {
            "sensor.pixel_pitch" => Some(self.sensor.pixel_pitch),
            "sensor.pixels" => Some(self.sensor.pixels as f64),
            "sensor.distance" => Some(self.sensor.distance),
            "sensor.pixel_pitch_y" => self.sensor.pixel_pitch_y,
            "sensor.pixels_y" => self.sensor.pixels_y.map(|v| v as f64),
            "dmu.pitch" => d.pitch,
            "dmu.count" => d.count.map(|v| v as f64),
            "dmu.aperture" => d.aperture,
            "dmu.focal_length" => d.focal_length,
            "dmu.shift" => Some(d.shift),
            "dmu.pitch_y" => d.pitch_y,
            "dmu.count_y" => d.count_y.map(|v| v as f64),
            "dmu.shift_y" => Some(d.shift_y),
            "dmu.deviation" => Some(d.deviation),
            "eca.pupil_position" => self.eca.pupil_position,
            "eca.pupil_diameter" => self.eca.pupil_diameter,
            _ => return Err(self.unknown(key)),
        })
    }

    /// Sets a numeric parameter (see [`DesignSpec::get`]). Not validated
    /// here; call [`DesignSpec::validate`].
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
        if let Some((list, i, k)) = optic_key(key) {
            let optics = if list == "relay" {
                &mut self.relay
            } else {
                &mut self.main
            };
            let n = optics.len();
            let o = optics.get_mut(i).ok_or_else(|| no_optic(key, list, n))?;
            match k {
                "focal_length" => o.focal_length = value,
                "position" => o.position = value,
                "principal_plane_separation" => o.principal_plane_separation = value,
                _ => o.diameter = Some(value),
            }
            return Ok(());
        }
        let d = &mut self.dmu;
        match key {
            "sensor.pixel_pitch" => self.sensor.pixel_pitch = value,
            "sensor.pixels" => self.sensor.pixels = as_count("sensor.pixels")?,
            "sensor.distance" => self.sensor.distance = value,
            "sensor.pixel_pitch_y" => self.sensor.pixel_pitch_y = Some(value),
            "sensor.pixels_y" => self.sensor.pixels_y = Some(as_count("sensor.pixels_y")?),
            "dmu.pitch" => d.pitch = Some(value),
            "dmu.count" => d.count = Some(as_count("dmu.count")?),
            "dmu.aperture" => d.aperture = Some(value),
            "dmu.focal_length" => d.focal_length = Some(value),
            "dmu.shift" => d.shift = value,
            "dmu.pitch_y" => d.pitch_y = Some(value),
            "dmu.count_y" => d.count_y = Some(as_count("dmu.count_y")?),
            "dmu.shift_y" => d.shift_y = value,
            "dmu.deviation" => d.deviation = value,
            "eca.pupil_position" => self.eca.pupil_position = Some(value),
            "eca.pupil_diameter" => self.eca.pupil_diameter = Some(value),
            _ => return Err(self.unknown(key)),
        }
        Ok(())
    }

    /// The error for an unknown key, suggesting the closest key of this
    /// design (its optics included).
    fn unknown(&self, key: &str) -> SpecError {
        let mut keys: Vec<String> = DESIGN_KEYS.iter().map(|k| String::from(*k)).collect();
        for (list, n) in [("relay", self.relay.len()), ("main", self.main.len())] {
            for i in 0..n {
                for k in OPTIC_KEYS {
                    keys.push(alloc::format!("{list}.{i}.{k}"));
                }
            }
        }
        let refs: Vec<&str> = keys.iter().map(String::as_str).collect();
        SpecError::UnknownDesignKey {
            key: key.into(),
            suggestion: closest_key(key, &refs).map(String::from),
        }
    }

    /// Checks every value and combination and returns the always-valid
    /// [`Design`].
    ///
    /// Rules: lengths finite in `[1e-12, 1e9]` mm, positions and shifts in
    /// `[-1e9, 1e9]` mm, focal lengths nonzero; relay optics strictly
    /// between the sensor and the DMU plane and main optics at `z ≥ 0`, each
    /// in z order of their sensor-side principal planes; DMU keys as its kind needs them
    /// (apertures no wider than the pitch, ascending centres, an odd number
    /// of light-pipe copies, a pickup lens inside the pipe); a y extent only
    /// with both `sensor.pixels_y` and a y count; a pupil wherever the pairing
    /// rule needs one.
    pub fn validate(&self) -> Result<Design, SpecError> {
        let s = &self.sensor;
        let pixel_pitch = length("sensor.pixel_pitch", s.pixel_pitch)?;
        let pixels = count("sensor.pixels", s.pixels)?;
        let distance = length("sensor.distance", s.distance)?;
        let sensor_z = -distance;
        let relay = optics(&self.relay, "relay", sensor_z, false)?;
        let main = optics(&self.main, "main", 0.0, true)?;
        if let Some(last) = relay.last()
            && last.lens.principal_plane_z > 0.0
        {
            return Err(inconsistent(
                "relay.position",
                last.lens.principal_plane_z,
                "relay optics must lie between the sensor and the DMU plane (z <= 0)".into(),
            ));
        }
        let d = &self.dmu;
        let kind = d.kind;
        let x_elements = elements(d, kind, Axis::X)?;
        let regular = match kind {
            DmuKind::LensArray | DmuKind::PinholeArray => {
                Some((x_elements[0].centre, d.pitch.unwrap_or(1.0)))
            }
            _ => None,
        };
        let x = Section {
            pixel_pitch,
            pixels,
            elements: x_elements,
        };
        let y = match (
            s.pixels_y,
            d.count_y.or(if d.centres_y.is_empty() {
                None
            } else {
                Some(d.centres_y.len() as i64)
            }),
        ) {
            (None, None) => {
                if s.pixel_pitch_y.is_some() {
                    return Err(inconsistent(
                        "sensor.pixel_pitch_y",
                        s.pixel_pitch_y.unwrap_or(0.0),
                        "a y pitch needs sensor.pixels_y too".into(),
                    ));
                }
                None
            }
            (Some(py), Some(_)) => Some(Section {
                pixel_pitch: length(
                    "sensor.pixel_pitch_y",
                    s.pixel_pitch_y.unwrap_or(pixel_pitch),
                )?,
                pixels: count("sensor.pixels_y", py)?,
                elements: elements(d, kind, Axis::Y)?,
            }),
            (Some(py), None) => {
                return Err(inconsistent(
                    "sensor.pixels_y",
                    py as f64,
                    alloc::format!(
                        "a two-dimensional sensor needs a two-dimensional DMU ({})",
                        if kind == DmuKind::Apertures {
                            "dmu.centres_y"
                        } else {
                            "dmu.count_y"
                        }
                    ),
                ));
            }
            (None, Some(n)) => {
                return Err(inconsistent(
                    "dmu.count_y",
                    n as f64,
                    "a two-dimensional DMU needs sensor.pixels_y".into(),
                ));
            }
        };
        let pupil = match (self.eca.pupil_position, main.first(), relay.last()) {
            (Some(z), ..) => Some(Pupil {
                z: signed("eca.pupil_position", z)?,
                diameter: match self.eca.pupil_diameter {
                    Some(v) => Some(length("eca.pupil_diameter", v)?),
                    None => main
                        .first()
                        .and_then(|o| o.exit_pupil.map(|e| e.1).or(o.diameter)),
                },
            }),
            // A prescription's pupil is its exit pupil.
            (None, Some(o), _) | (None, None, Some(o)) => Some(Pupil {
                z: o.exit_pupil.map_or(o.lens.principal_plane_z, |e| e.0),
                diameter: match self.eca.pupil_diameter {
                    Some(v) => Some(length("eca.pupil_diameter", v)?),
                    None => o.exit_pupil.map(|e| e.1).or(o.diameter),
                },
            }),
            (None, None, None) => None,
        };
        let pairing = self.eca.pairing;
        match pairing {
            Pairing::MicroImageCentre if pupil.is_none() => {
                return Err(SpecError::Invalid {
                    parameter: "eca.pairing",
                    reason: "\"micro-image-centre\" needs a pupil: set eca.pupil_position (or \
                     main_lens.exit_pupil_position), or add main or relay optics"
                        .into(),
                });
            }
            Pairing::PupilProjection if pupil.and_then(|p| p.diameter).is_none() => {
                return Err(SpecError::Invalid {
                    parameter: "eca.pairing",
                    reason: "\"pupil-projection\" needs a pupil with a diameter: set \
                     eca.pupil_position and eca.pupil_diameter, or give the first main \
                     optic a diameter"
                        .into(),
                });
            }
            _ => {}
        }
        if let Some(p) = pupil
            && p.z == 0.0
            && pairing == Pairing::MicroImageCentre
        {
            return Err(inconsistent(
                "eca.pupil_position",
                0.0,
                "the pupil of the micro-image-centre rule must not lie on the DMU plane".into(),
            ));
        }
        for key in &self.assumed {
            if !is_design_key(key) && !is_descriptive_key(key) {
                return Err(unknown_design_key(key));
            }
        }
        Ok(Design {
            name: self.name.clone(),
            sensor_z,
            x,
            y,
            relay,
            main,
            kind,
            pairing,
            vignetting: self.eca.vignetting,
            grouping: self.eca.grouping,
            pupil,
            regular,
        })
    }
}

/// Keys an `assumed` list may name besides the numeric ones (choices and
/// whole sections).
fn is_descriptive_key(key: &str) -> bool {
    matches!(
        key,
        "dmu.kind" | "dmu.centres" | "dmu.centres_y" | "eca.pairing" | "eca.grouping"
    ) || key.starts_with("relay.")
        || key.starts_with("main.")
}

fn is_design_key(key: &str) -> bool {
    DESIGN_KEYS.contains(&key) || optic_key(key).is_some()
}

fn optic_key(key: &str) -> Option<(&str, usize, &str)> {
    let mut parts = key.splitn(3, '.');
    let list = parts.next()?;
    if list != "relay" && list != "main" {
        return None;
    }
    let i: usize = parts.next()?.parse().ok()?;
    let k = parts.next()?;
    OPTIC_KEYS.contains(&k).then_some((list, i, k))
}

fn no_optic(key: &str, list: &str, n: usize) -> SpecError {
    SpecError::UnknownKey {
        key: alloc::format!("{key} (there are {n} {list} optics, numbered from 0)"),
        suggestion: None,
    }
}

fn unknown_design_key(key: &str) -> SpecError {
    SpecError::UnknownKey {
        key: key.into(),
        suggestion: closest_key(key, DESIGN_KEYS),
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Axis {
    X,
    Y,
}

fn optics(
    list: &[OpticSpec],
    section: &'static str,
    after: f64,
    inclusive: bool,
) -> Result<Vec<Optic>, SpecError> {
    let (pf, pp, ps, pd) = if section == "relay" {
        (
            "relay.focal_length",
            "relay.position",
            "relay.principal_plane_separation",
            "relay.diameter",
        )
    } else {
        (
            "main.focal_length",
            "main.position",
            "main.principal_plane_separation",
            "main.diameter",
        )
    };
    let mut out = Vec::with_capacity(list.len());
    let mut prev = after;
    for (i, o) in list.iter().enumerate() {
        let (f, z, sep, diameter, exit_pupil) = match &o.prescription {
            None => (
                focal(pf, o.focal_length)?,
                signed(pp, o.position)?,
                signed(ps, o.principal_plane_separation)?,
                match o.diameter {
                    Some(v) => Some(length(pd, v)?),
                    None => None,
                },
                None,
            ),
            Some(p) => {
                if section == "relay" {
                    return Err(SpecError::Invalid {
                        parameter: "relay.prescription",
                        reason: "relay optics are thick lenses; allowed: a prescription in \
                                 [[main]]"
                            .into(),
                    });
                }
                for (k, v) in [(pf, o.focal_length), (ps, o.principal_plane_separation)] {
                    if v != 0.0 {
                        return Err(inconsistent(
                            k,
                            v,
                            "a prescription optic takes it from its first-order data; \
                             allowed: position, vertex and diameter besides the prescription"
                                .into(),
                        ));
                    }
                }
                let fo = crate::spec::checked_prescription(p, "main.prescription")?.first_order();
                let keys = crate::spec::LensKeys {
                    position: pp,
                    prescription: "main.prescription",
                };
                let m = crate::spec::place_prescription(&fo, o.vertex, o.position, keys, false)?;
                let exit = (m.exit_pupil_position.unwrap_or(m.position), m.diameter);
                (
                    m.focal_length,
                    m.position,
                    m.principal_plane_separation,
                    match o.diameter {
                        Some(v) => Some(length(pd, v)?),
                        None => None,
                    },
                    Some(exit),
                )
            }
        };
        let ok = if i == 0 && inclusive {
            z >= prev
        } else {
            z > prev
        };
        // Sensor-side principal planes in z order; a thick lens' output
        // plane may lie anywhere (crossed principal planes, L_H < 0).
        if !ok {
            return Err(inconsistent(
                pp,
                z,
                alloc::format!(
                    "{section} optic {i} must come after z = {prev} (optics in z order, \
                     {})",
                    if section == "relay" {
                        "strictly between the sensor and the DMU"
                    } else {
                        "at or after the DMU plane z = 0"
                    }
                ),
            ));
        }
        prev = z;
        out.push(Optic {
            lens: Lens::thick(f, z, sep),
            diameter,
            exit_pupil,
        });
    }
    Ok(out)
}

fn elements(d: &DmuSpec, kind: DmuKind, axis: Axis) -> Result<Vec<DmuElement>, SpecError> {
    let y = axis == Axis::Y;
    let (k_pitch, k_count, k_shift) = if y {
        ("dmu.pitch_y", "dmu.count_y", "dmu.shift_y")
    } else {
        ("dmu.pitch", "dmu.count", "dmu.shift")
    };
    let shift = signed(k_shift, if y { d.shift_y } else { d.shift })?;
    let focal_length = match (kind, d.focal_length) {
        (DmuKind::LensArray | DmuKind::LightPipe, f) => Some(focal(
            "dmu.focal_length",
            required("dmu.focal_length", f, kind)?,
        )?),
        (_, Some(f)) => {
            return Err(inconsistent(
                "dmu.focal_length",
                f,
                alloc::format!(
                    "a `{}` DMU does not refract; remove dmu.focal_length or use kind = \
                     \"lens-array\"",
                    kind.as_str()
                ),
            ));
        }
        (_, None) => None,
    };
    let deviation = if d.deviation == 0.0 {
        0.0
    } else {
        if !matches!(kind, DmuKind::LensArray | DmuKind::PinholeArray) {
            return Err(inconsistent(
                "dmu.deviation",
                d.deviation,
                alloc::format!(
                    "prisms are modelled on regular arrays (lens-array, pinhole-array), not on \
                     a `{}` DMU",
                    kind.as_str()
                ),
            ));
        }
        if !(d.deviation.is_finite() && d.deviation.abs_() <= 10.0) {
            return Err(SpecError::OutOfRange {
                parameter: "dmu.deviation",
                value: d.deviation,
                allowed: "a finite slope deviation per element in [-10, 10]",
            });
        }
        d.deviation
    };
    let mut out = Vec::new();
    match kind {
        DmuKind::Apertures => {
            let centres = if y && !d.centres_y.is_empty() {
                &d.centres_y
            } else {
                &d.centres
            };
            let key = if y { "dmu.centres_y" } else { "dmu.centres" };
            if centres.is_empty() || centres.len() as u64 > MAX_DMU_ELEMENTS.min(MAX_COUNT as u64) {
                return Err(inconsistent(
                    key,
                    centres.len() as f64,
                    alloc::format!(
                        "an `apertures` DMU needs a non-empty list of at most \
                         {MAX_DMU_ELEMENTS} aperture centres"
                    ),
                ));
            }
            let a = length("dmu.aperture", required("dmu.aperture", d.aperture, kind)?)?;
            for (i, &c) in centres.iter().enumerate() {
                let c = signed(key, c)?;
                if i > 0 && c < centres[i - 1] + a {
                    return Err(inconsistent(
                        key,
                        c,
                        alloc::format!(
                            "aperture centres must ascend by at least the aperture width \
                             dmu.aperture = {a} (apertures may not overlap)"
                        ),
                    ));
                }
                out.push(DmuElement {
                    centre: c,
                    aperture: a,
                    cell: a,
                    focal_length: None,
                    mirror: (1.0, 0.0),
                    label: i as i64,
                    deviation: 0.0,
                    local_centre: (0.0, 0.0, c),
                });
            }
        }
        DmuKind::LensArray | DmuKind::PinholeArray | DmuKind::LightPipe => {
            let pitch_v = if y { d.pitch_y.or(d.pitch) } else { d.pitch };
            let pitch = length(k_pitch, required(k_pitch, pitch_v, kind)?)?;
            let n_v = if y { d.count_y } else { d.count };
            let n = count(k_count, required(k_count, n_v, kind)?)?;
            if u64::from(n) > MAX_DMU_ELEMENTS {
                return Err(SpecError::TooLarge {
                    parameter: k_count,
                    value: f64::from(n),
                    size: u64::from(n),
                    what: "DMU elements, each stored by the general path",
                    limit: MAX_DMU_ELEMENTS,
                    hint: "a regular micro-lens array of more lenses is a micro-lens camera \
                           ([mla]), built lazily without this limit",
                });
            }
            let a = match (kind, d.aperture) {
                (DmuKind::PinholeArray, a) => {
                    length("dmu.aperture", required("dmu.aperture", a, kind)?)?
                }
                (_, Some(a)) => length("dmu.aperture", a)?,
                (_, None) => pitch,
            };
            if a > pitch {
                return Err(inconsistent(
                    "dmu.aperture",
                    a,
                    alloc::format!(
                        "an element's aperture must fit its pitch ({k_pitch} = {pitch})"
                    ),
                ));
            }
            if kind == DmuKind::LightPipe {
                if n % 2 == 0 {
                    return Err(inconsistent(
                        k_count,
                        n as f64,
                        "a light pipe makes an odd number of copies (the lens and k \
                         reflections on each side)"
                            .into(),
                    ));
                }
                if shift.abs_() + 0.5 * a > 0.5 * pitch {
                    return Err(inconsistent(
                        k_shift,
                        shift,
                        alloc::format!(
                            "the pickup lens must lie inside the pipe: |shift| + aperture/2 \
                             <= pitch/2 = {}",
                            0.5 * pitch
                        ),
                    ));
                }
                let half = (n / 2) as i64;
                for k in -half..=half {
                    let sign = if k.rem_euclid(2) == 0 { 1.0 } else { -1.0 };
                    let offset = k as f64 * pitch;
                    out.push(DmuElement {
                        centre: offset + sign * shift,
                        aperture: a,
                        cell: pitch,
                        focal_length,
                        mirror: (sign, offset),
                        label: k,
                        deviation: 0.0,
                        local_centre: (0.0, 0.0, shift),
                    });
                }
            } else {
                let c = (n as f64 - 1.0) * 0.5;
                for t in 0..n {
                    out.push(DmuElement {
                        centre: pitch.mul_add_(t as f64 - c, shift),
                        aperture: a,
                        cell: pitch,
                        focal_length,
                        mirror: (1.0, 0.0),
                        label: t as i64,
                        deviation: -(t as f64 - c) * deviation,
                        local_centre: (pitch, t as f64 - c, shift),
                    });
                }
            }
        }
    }
    Ok(out)
}

use crate::float::Float;
