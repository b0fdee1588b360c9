//! Camera configurations: embedded presets, TOML/JSON files (docs/config.md)
//! and `--set section.key=value` overrides.
//!
//! A file is first read into a generic tree and checked against the
//! [`SCHEMA`] of the config format, so that every problem is reported in
//! one line naming the full key path (`mla.pich`), the bad value and what is
//! allowed (with the closest valid key for a misspelt one); only then is it
//! deserialised into an [`eca_core::CameraSpec`].

use std::path::{Path, PathBuf};

use eca_core::design::{DESIGN_KEYS, DesignSpec};
use eca_core::options::{
    AfocalCentre, ApertureShape, Choice, DmuKind, Grouping, LatticeKind, Pairing, RowAxis,
};
use eca_core::spec::{NUMERIC_KEYS, closest_key};
use eca_core::{CameraSpec, SpecError};

use crate::error::{Detail, Error, Result};

/// A preset embedded in the binary.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// Name used with `--preset`.
    pub name: &'static str,
    /// The TOML text (from `assets/presets/NAME.toml`).
    pub text: &'static str,
}

macro_rules! preset {
    ($name:literal) => {
        Preset {
            name: $name,
            text: include_str!(concat!("../../../assets/presets/", $name, ".toml")),
        }
    };
}

/// The presets, embedded at build time from `assets/presets/` so that
/// `--preset` works from any directory.
pub const PRESETS: &[Preset] = &[
    preset!("bishop-focused"),
    preset!("bishop-afocal"),
    preset!("lytro-f01"),
    preset!("ng-handheld-2005"),
    preset!("lumsdaine-focused-2009"),
    preset!("camera-array"),
    preset!("programmable-aperture"),
    preset!("external-lens-array"),
    preset!("kaleidocamera"),
    preset!("lytro-illum"),
    preset!("raytrix-multifocus"),
    preset!("bishop-focused-2d"),
    preset!("double-gauss-focused"),
    preset!("double-gauss-lytro"),
    preset!("tessar-focused"),
];

/// Commands that accept general designs (configs with a `[dmu]` section).
pub const DESIGN_COMMANDS: &str =
    "cameras, elements, matching, grid, axis, map, phase-space, physical";

/// Names of the presets, in listing order.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}

/// Where a camera description comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// An embedded preset.
    Preset(&'static str),
    /// A config file.
    File(PathBuf),
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::Preset(name) => write!(f, "preset `{name}`"),
            Origin::File(path) => write!(f, "config `{}`", path.display()),
        }
    }
}

/// A loaded (not yet validated) camera description of either format, where
/// it came from, and the `--set` overrides applied to it.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The description, with overrides applied.
    pub desc: Description,
    /// Where it came from.
    pub origin: Origin,
    /// The `--set` overrides applied, as `(key, value text)`.
    pub overrides: Vec<(String, String)>,
}

impl Loaded {
    /// Validates the description (the core decides the engine), naming its
    /// origin, or the `--set` that introduced the bad value, in the error.
    pub fn validate(&self) -> Result<Validated> {
        self.desc.validate().map_err(|e| self.spec_error(e))
    }

    /// The micro-lens camera description, for the commands that take only
    /// those (`simulate-rays`, `fit`); a general design is bad input.
    pub fn camera_spec(&self) -> Result<&CameraSpec> {
        match &self.desc {
            Description::MicroLens(s) => Ok(s),
            Description::Design(_) => Err(not_micro_lens().context(&self.origin)),
        }
    }

    /// The micro-lens camera description, mutable (see [`Self::camera_spec`]).
    pub fn camera_spec_mut(&mut self) -> Result<&mut CameraSpec> {
        match &mut self.desc {
            Description::MicroLens(s) => Ok(s),
            Description::Design(_) => Err(not_micro_lens().context(&self.origin)),
        }
    }

    /// The validated micro-lens camera (the paper's model, whatever its
    /// pairing rule asks for), for the commands that take only those.
    pub fn validate_camera(&self) -> Result<eca_core::Camera> {
        self.camera_spec()?
            .validate()
            .map_err(|e| self.spec_error(e))
    }

    fn spec_error(&self, e: SpecError) -> Error {
        let param = e.parameter().to_owned();
        let detail = spec_detail(&e);
        match self.overrides.iter().rev().find(|(k, _)| *k == param) {
            Some((k, v)) => Error::input(format!("--set {k}={v}: {e}")),
            None => Error::input(format!("{}: {e}", self.origin)),
        }
        .with_detail(detail)
    }
}

/// What a validation error is about: its key, value, what is allowed and
/// the closest key (for an unknown one).
pub fn spec_detail(e: &SpecError) -> Detail {
    let number = |v: f64| Some(v.to_string());
    let key = Some(e.parameter().to_owned());
    match e {
        SpecError::OutOfRange { value, allowed, .. } => Detail {
            key,
            value: number(*value),
            allowed: Some((*allowed).to_owned()),
            closest: None,
        },
        SpecError::Inconsistent { value, reason, .. } => Detail {
            key,
            value: number(*value),
            allowed: Some(reason.clone()),
            closest: None,
        },
        SpecError::Invalid { reason, .. } => Detail {
            key,
            allowed: Some(reason.clone()),
            ..Detail::default()
        },
        SpecError::UnknownDesignKey { suggestion, .. } => Detail {
            key,
            closest: suggestion.clone(),
            ..Detail::default()
        },
        SpecError::UnknownKey { suggestion, .. } => Detail {
            key,
            closest: suggestion.map(str::to_owned),
            ..Detail::default()
        },
        SpecError::TooLarge {
            value, limit, what, ..
        } => Detail {
            key,
            value: number(*value),
            allowed: Some(format!("at most {limit} {what}")),
            closest: None,
        },
        _ => Detail {
            key,
            ..Detail::default()
        },
    }
}

/// Looks up an embedded preset by name.
pub fn find_preset(name: &str) -> Result<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name).ok_or_else(|| {
        let names = preset_names();
        let hint = closest_key(name, &names)
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default();
        Error::input(format!(
            "--preset {name}: unknown preset{hint}; available: {}",
            names.join(", ")
        ))
    })
}

/// Parses an embedded preset of either format.
pub fn load_preset(name: &str) -> Result<(Description, Origin)> {
    let p = find_preset(name)?;
    let origin = Origin::Preset(p.name);
    let d = parse_toml(p.text).map_err(|e| e.context(&origin))?;
    Ok((d, origin))
}

/// Reads a config file of either format (TOML or JSON by its extension).
pub fn load_file(path: &Path) -> Result<(Description, Origin)> {
    let (text, format, origin) = read_config(path)?;
    let base = Some(path.parent().unwrap_or(Path::new("")));
    let d = match format {
        Format::Toml => parse_toml_in(&text, base),
        Format::Json => parse_json_in(&text, base),
    }
    .map_err(|e| e.context(&origin))?;
    Ok((d, origin))
}

#[derive(Clone, Copy)]
enum Format {
    Toml,
    Json,
}

/// Reads a config file; its format from the extension.
fn read_config(path: &Path) -> Result<(String, Format, Origin)> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("toml") => Format::Toml,
        Some("json") => Format::Json,
        _ => {
            return Err(Error::input(format!(
                "--config {}: unknown config format; allowed: a file ending in .toml or .json",
                path.display()
            )));
        }
    };
    let text = crate::read_text_file(path, "--config")?;
    Ok((text, format, Origin::File(path.to_path_buf())))
}

/// Loads a camera description of either format from a preset or a file and
/// applies the overrides `section.key=value` in order.
pub fn load(preset: Option<&str>, config: Option<&Path>, sets: &[String]) -> Result<Loaded> {
    let (mut desc, origin) = match (preset, config) {
        (Some(name), None) => load_preset(name)?,
        (None, Some(path)) => load_file(path)?,
        (Some(_), Some(_)) => {
            return Err(Error::input(
                "--preset and --config given together; allowed: one of them",
            ));
        }
        (None, None) => {
            return Err(Error::input(format!(
                "no camera given; allowed: --preset NAME (one of {}) or --config FILE \
                 (.toml or .json)",
                preset_names().join(", ")
            )));
        }
    };
    let mut overrides = Vec::new();
    for s in sets {
        overrides.push(apply_set(&mut desc, s)?);
    }
    Ok(Loaded {
        desc,
        origin,
        overrides,
    })
}

/// Applies one `--set key=value` to a description of either format; returns
/// the key and the value text.
pub fn apply_set(desc: &mut Description, arg: &str) -> Result<(String, String)> {
    match desc {
        Description::MicroLens(spec) => apply_set_camera(spec, arg),
        Description::Design(d) => apply_set_design(d, arg),
    }
}

/// Non-numeric keys `--set` accepts besides [`NUMERIC_KEYS`].
pub const TEXT_SET_KEYS: &[&str] = &["eca.afocal_centre", "eca.pairing", "eca.vignetting"];

/// Every key `--set` accepts.
pub fn set_keys() -> Vec<&'static str> {
    NUMERIC_KEYS.iter().chain(TEXT_SET_KEYS).copied().collect()
}

/// The number of `--set arg` (`key=value`): `NaN` is refused, whatever the
/// key (a range check may let it through on a key the camera ignores).
fn set_number(arg: &str, key: &str, value: &str) -> Result<f64> {
    value
        .parse()
        .ok()
        .filter(|v: &f64| !v.is_nan())
        .ok_or_else(|| {
            Error::input(format!(
                "--set {arg}: {key} = `{value}` is not a number; allowed: {}",
                kind_of(key).describe()
            ))
            .with_detail(Detail {
                key: Some(key.to_owned()),
                value: Some(value.to_owned()),
                allowed: Some(kind_of(key).describe()),
                closest: None,
            })
        })
}

/// Applies one `--set section.key=value` to a micro-lens camera.
fn apply_set_camera(spec: &mut CameraSpec, arg: &str) -> Result<(String, String)> {
    let Some((key, value)) = arg.split_once('=') else {
        return Err(Error::input(format!(
            "--set {arg}: expected section.key=value (e.g. main_lens.position=120)"
        )));
    };
    let (key, value) = (key.trim(), value.trim());
    if key == "eca.afocal_centre" {
        spec.eca.afocal_centre = AfocalCentre::parse(value).map_err(|e| {
            Error::input(format!(
                "--set {arg}: eca.afocal_centre = `{value}` is not allowed; allowed: {}",
                e.allowed.join(", ")
            ))
        })?;
        return Ok((key.to_owned(), value.to_owned()));
    }
    if key == "eca.pairing" {
        spec.eca.pairing = Pairing::parse(value).map_err(|_| bad_pairing(arg, value))?;
        return Ok((key.to_owned(), value.to_owned()));
    }
    if key == "eca.vignetting" {
        spec.eca.vignetting = parse_bool(arg, key, value)?;
        return Ok((key.to_owned(), value.to_owned()));
    }
    if !NUMERIC_KEYS.contains(&key) && eca_core::keys::lens_type_key(key).is_none() {
        let keys = set_keys();
        let closest = closest_key(key, &keys);
        let hint = match closest {
            Some(s) => format!(" (did you mean `{s}`?)"),
            None => format!("; allowed keys: {}", keys.join(", ")),
        };
        return Err(
            Error::input(format!("--set {arg}: unknown parameter `{key}`{hint}")).with_detail(
                Detail {
                    key: Some(key.to_owned()),
                    closest: closest.map(str::to_owned),
                    ..Detail::default()
                },
            ),
        );
    }
    let v = set_number(arg, key, value)?;
    spec.set(key, v)
        .map_err(|e| Error::input(format!("--set {arg}: {}", e)).with_detail(spec_detail(&e)))?;
    Ok((key.to_owned(), value.to_owned()))
}

/// The type of a config value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A section (table).
    Section,
    /// A length or other real number (mm).
    Number,
    /// A count.
    Integer,
    /// Free text.
    Text,
    /// A list of keys (`assumed`).
    KeyList,
    /// One of a few words.
    Choice(&'static [&'static str]),
    /// `true` or `false`.
    Bool,
    /// A list of tables (`[[relay]]`).
    SectionList,
    /// A list of numbers.
    NumberList,
    /// A list of lists of integers (`mla.type_tile`).
    IntegerGrid,
    /// A lens prescription: a file path (`.zmx` or `.toml`, relative to
    /// the config file) or an inline table (`main_lens.prescription`).
    Prescription,
}

impl Kind {
    fn describe(self) -> String {
        match self {
            Kind::Section => "a section (table) of keys".into(),
            Kind::Number => "a number (lengths in mm)".into(),
            Kind::Integer => "an integer".into(),
            Kind::Text => "a string".into(),
            Kind::KeyList => "a list of parameter keys such as [\"mla.focal_length\"]".into(),
            Kind::Choice(c) => format!("one of {}", c.join(", ")),
            Kind::Bool => "true or false".into(),
            Kind::SectionList => "a list of tables ([[section]] entries)".into(),
            Kind::NumberList => "a list of numbers such as [-6.0, 0.0, 6.0]".into(),
            Kind::IntegerGrid => "a list of rows of type numbers such as [[0, 1, 2]]".into(),
            Kind::Prescription => "a lens file (.zmx or .toml, relative to the config file) or \
                                   an inline table with [[main_lens.prescription.surface]] \
                                   entries"
                .into(),
        }
    }
}

/// One key of the config format.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    /// Full key path (`section.key`, or a top-level key).
    pub path: &'static str,
    /// Its type.
    pub kind: Kind,
    /// Whether it must be present (when its section is).
    pub required: bool,
}

const fn field(path: &'static str, kind: Kind, required: bool) -> Field {
    Field {
        path,
        kind,
        required,
    }
}

/// The config format (docs/config.md): every key, its type, and whether it is
/// required. `main_lens` and `eca` are optional sections.
pub const SCHEMA: &[Field] = &[
    field("name", Kind::Text, false),
    field("description", Kind::Text, false),
    field("source", Kind::Text, false),
    field("assumed", Kind::KeyList, false),
    field("sensor", Kind::Section, true),
    field("sensor.pixel_pitch", Kind::Number, true),
    field("sensor.pixels", Kind::Integer, true),
    field("sensor.pixel_pitch_y", Kind::Number, false),
    field("sensor.pixels_y", Kind::Integer, false),
    field("mla", Kind::Section, true),
    field("mla.pitch", Kind::Number, true),
    field("mla.focal_length", Kind::Number, true),
    field("mla.lenses", Kind::Integer, true),
    field("mla.sensor_distance", Kind::Number, true),
    field("mla.shift", Kind::Number, false),
    field("mla.pitch_y", Kind::Number, false),
    field("mla.lenses_y", Kind::Integer, false),
    field("mla.shift_y", Kind::Number, false),
    field("mla.lattice", Kind::Choice(LatticeKind::NAMES), false),
    field("mla.rows", Kind::Choice(RowAxis::NAMES), false),
    field("mla.row_pitch", Kind::Number, false),
    field("mla.rotation", Kind::Number, false),
    field("mla.aperture", Kind::Choice(ApertureShape::NAMES), false),
    field("mla.aperture_diameter", Kind::Number, false),
    field("mla.types", Kind::SectionList, false),
    field("mla.types.focal_length", Kind::Number, true),
    field("mla.types.aperture_diameter", Kind::Number, false),
    field("mla.type_tile", Kind::IntegerGrid, false),
    field("main_lens", Kind::Section, false),
    // focal_length and diameter are required unless a prescription gives
    // them (checked by `check_main_lens`).
    field("main_lens.focal_length", Kind::Number, false),
    field("main_lens.diameter", Kind::Number, false),
    field("main_lens.principal_plane_separation", Kind::Number, false),
    field("main_lens.position", Kind::Number, true),
    field("main_lens.exit_pupil_position", Kind::Number, false),
    field("main_lens.prescription", Kind::Prescription, false),
    field(
        "main_lens.vertex",
        Kind::Choice(eca_core::options::LensVertex::NAMES),
        false,
    ),
    field("eca", Kind::Section, false),
    field(
        "eca.afocal_centre",
        Kind::Choice(AfocalCentre::NAMES),
        false,
    ),
    field("eca.pairing", Kind::Choice(Pairing::NAMES), false),
    field("eca.vignetting", Kind::Bool, false),
];

/// The format of a general design (a config with `[dmu]`): sensor, optional
/// `[[relay]]` and `[[main]]` lists of optics, the DMU, options.
pub const DESIGN_SCHEMA: &[Field] = &[
    field("name", Kind::Text, false),
    field("description", Kind::Text, false),
    field("source", Kind::Text, false),
    field("assumed", Kind::KeyList, false),
    field("sensor", Kind::Section, true),
    field("sensor.pixel_pitch", Kind::Number, true),
    field("sensor.pixels", Kind::Integer, true),
    field("sensor.distance", Kind::Number, true),
    field("sensor.pixel_pitch_y", Kind::Number, false),
    field("sensor.pixels_y", Kind::Integer, false),
    field("relay", Kind::SectionList, false),
    field("relay.name", Kind::Text, false),
    field("relay.focal_length", Kind::Number, true),
    field("relay.position", Kind::Number, true),
    field("relay.principal_plane_separation", Kind::Number, false),
    field("relay.diameter", Kind::Number, false),
    field("dmu", Kind::Section, true),
    field("dmu.kind", Kind::Choice(DmuKind::NAMES), true),
    field("dmu.pitch", Kind::Number, false),
    field("dmu.count", Kind::Integer, false),
    field("dmu.aperture", Kind::Number, false),
    field("dmu.focal_length", Kind::Number, false),
    field("dmu.shift", Kind::Number, false),
    field("dmu.centres", Kind::NumberList, false),
    field("dmu.pitch_y", Kind::Number, false),
    field("dmu.count_y", Kind::Integer, false),
    field("dmu.shift_y", Kind::Number, false),
    field("dmu.centres_y", Kind::NumberList, false),
    field("dmu.deviation", Kind::Number, false),
    field("main", Kind::SectionList, false),
    field("main.name", Kind::Text, false),
    // Required unless the optic is a prescription (`check_design_main`).
    field("main.focal_length", Kind::Number, false),
    field("main.position", Kind::Number, true),
    field("main.principal_plane_separation", Kind::Number, false),
    field("main.diameter", Kind::Number, false),
    field("main.prescription", Kind::Prescription, false),
    field(
        "main.vertex",
        Kind::Choice(eca_core::options::LensVertex::NAMES),
        false,
    ),
    field("eca", Kind::Section, false),
    field("eca.pairing", Kind::Choice(Pairing::NAMES), false),
    field("eca.vignetting", Kind::Bool, false),
    field("eca.pupil_position", Kind::Number, false),
    field("eca.pupil_diameter", Kind::Number, false),
    field("eca.grouping", Kind::Choice(Grouping::NAMES), false),
];

fn kind_of(path: &str) -> Kind {
    SCHEMA
        .iter()
        .find(|f| f.path == path)
        .map_or(Kind::Number, |f| f.kind)
}

/// A config file read into a format-neutral tree, for checking.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// A table, keys in file order (TOML: sorted).
    Table(Vec<(String, Node)>),
    /// An integer.
    Int(i64),
    /// A float.
    Float(f64),
    /// A string.
    Str(String),
    /// A boolean.
    Bool(bool),
    /// An array.
    Array(Vec<Node>),
    /// JSON `null`.
    Null,
    /// Anything else (a TOML date-time), by its type name.
    Other(&'static str),
}

impl Node {
    fn from_toml(v: &toml::Value) -> Node {
        match v {
            toml::Value::String(s) => Node::Str(s.clone()),
            toml::Value::Integer(i) => Node::Int(*i),
            toml::Value::Float(f) => Node::Float(*f),
            toml::Value::Boolean(b) => Node::Bool(*b),
            toml::Value::Datetime(_) => Node::Other("a date-time"),
            toml::Value::Array(a) => Node::Array(a.iter().map(Node::from_toml).collect()),
            toml::Value::Table(t) => Node::Table(
                t.iter()
                    .map(|(k, v)| (k.clone(), Node::from_toml(v)))
                    .collect(),
            ),
        }
    }

    fn from_json(v: &serde_json::Value) -> Node {
        use serde_json::Value as J;
        match v {
            J::Null => Node::Null,
            J::Bool(b) => Node::Bool(*b),
            J::Number(n) => match n.as_i64() {
                Some(i) => Node::Int(i),
                None => Node::Float(n.as_f64().unwrap_or(f64::NAN)),
            },
            J::String(s) => Node::Str(s.clone()),
            J::Array(a) => Node::Array(a.iter().map(Node::from_json).collect()),
            J::Object(o) => Node::Table(
                o.iter()
                    .map(|(k, v)| (k.clone(), Node::from_json(v)))
                    .collect(),
            ),
        }
    }

    fn show(&self) -> String {
        match self {
            Node::Table(_) => "a table".into(),
            Node::Int(i) => i.to_string(),
            Node::Float(f) => format!("{f:?}"),
            Node::Str(s) => format!("{s:?}"),
            Node::Bool(b) => b.to_string(),
            Node::Array(_) => "an array".into(),
            Node::Null => "null".into(),
            Node::Other(t) => (*t).into(),
        }
    }
}

/// Checks a config tree against [`SCHEMA`]: unknown keys (with the closest
/// valid one), wrong types, missing required keys, unknown `assumed` keys.
pub fn check(root: &Node) -> Result<()> {
    check_with(root, SCHEMA)
}

/// Checks a config tree against `schema` ([`SCHEMA`] or [`DESIGN_SCHEMA`]).
pub fn check_with(root: &Node, schema: &'static [Field]) -> Result<()> {
    let Node::Table(top) = root else {
        return Err(Error::input(format!(
            "the config is {}; allowed: a table of keys (docs/config.md)",
            root.show()
        )));
    };
    check_table(top, "", schema)?;
    Ok(())
}

fn check_table(entries: &[(String, Node)], prefix: &str, schema: &'static [Field]) -> Result<()> {
    for (key, value) in entries {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        let Some(f) = schema.iter().find(|f| f.path == path) else {
            return Err(unknown_key(&path, key, prefix, schema));
        };
        check_value(f, value, schema)?;
    }
    // Required keys of this table (of present sections only).
    for f in schema
        .iter()
        .filter(|f| f.required && parent(f.path) == prefix)
    {
        let name = leaf(f.path);
        if !entries.iter().any(|(k, v)| k == name && *v != Node::Null) {
            let what = match f.kind {
                Kind::Section => format!("section [{}]", f.path),
                _ => format!("parameter `{}`", f.path),
            };
            return Err(Error::input(format!(
                "missing {what}; required: {}",
                f.kind.describe()
            )));
        }
    }
    Ok(())
}

/// The error for an unknown key `leaf` in section `prefix`: suggests the
/// closest key of the same section, else the same key in another section,
/// else lists the keys allowed there.
fn unknown_key(path: &str, leaf: &str, prefix: &str, schema: &'static [Field]) -> Error {
    let siblings: Vec<&'static str> = schema
        .iter()
        .filter(|f| parent(f.path) == prefix)
        .map(|f| f.path)
        .collect();
    let leaves: Vec<&'static str> = siblings.iter().map(|p| self::leaf(p)).collect();
    let closest = if let Some(s) = closest_key(leaf, &leaves) {
        Some(
            siblings
                .iter()
                .find(|p| self::leaf(p) == s)
                .copied()
                .unwrap_or(s),
        )
    } else {
        schema
            .iter()
            .find(|f| self::leaf(f.path) == leaf)
            .map(|f| f.path)
    };
    let hint = match closest {
        Some(c) => format!(" (did you mean `{c}`?)"),
        None => format!("; allowed here: {}", siblings.join(", ")),
    };
    Error::input(format!("unknown parameter `{path}`{hint}")).with_detail(Detail {
        key: Some(path.to_owned()),
        closest: closest.map(str::to_owned),
        allowed: closest.is_none().then(|| siblings.join(", ")),
        ..Detail::default()
    })
}

fn check_value(f: &Field, value: &Node, schema: &'static [Field]) -> Result<()> {
    let design = std::ptr::eq(schema, DESIGN_SCHEMA);
    let ok = match (f.kind, value) {
        (_, Node::Null) => !f.required,
        (Kind::Section, Node::Table(t)) => return check_table(t, f.path, schema),
        (Kind::SectionList, Node::Array(items)) => {
            for item in items {
                match item {
                    Node::Table(t) => check_table(t, f.path, schema)?,
                    other => {
                        return Err(Error::input(format!(
                            "{} entry {} is not allowed; allowed: a table of keys",
                            f.path,
                            other.show()
                        )));
                    }
                }
            }
            true
        }
        (Kind::NumberList, Node::Array(items)) => items
            .iter()
            .all(|i| matches!(i, Node::Int(_) | Node::Float(_))),
        (Kind::IntegerGrid, Node::Array(rows)) => rows.iter().all(|r| match r {
            Node::Array(items) => items.iter().all(|i| matches!(i, Node::Int(_))),
            _ => false,
        }),
        (Kind::Bool, Node::Bool(_)) => true,
        // The table is the core's (serde names unknown fields there).
        (Kind::Prescription, Node::Table(_)) => true,
        (Kind::Number, Node::Int(_) | Node::Float(_)) => true,
        (Kind::Integer, Node::Int(_)) => true,
        (Kind::Text, Node::Str(_)) => true,
        (Kind::Choice(c), Node::Str(s)) => c.contains(&s.as_str()),
        (Kind::KeyList, Node::Array(items)) => {
            for item in items {
                let Node::Str(k) = item else {
                    return Err(Error::input(format!(
                        "assumed: entry {} is not allowed; allowed: {}",
                        item.show(),
                        f.kind.describe()
                    )));
                };
                let known = if design {
                    DESIGN_KEYS.contains(&k.as_str())
                        || matches!(
                            k.as_str(),
                            "dmu.kind" | "dmu.centres" | "dmu.centres_y" | "eca.pairing"
                        )
                        || k.starts_with("relay.")
                        || k.starts_with("main.")
                } else {
                    NUMERIC_KEYS.contains(&k.as_str())
                        || eca_core::keys::lens_type_key(k).is_some()
                        || matches!(
                            k.as_str(),
                            "mla.lattice" | "mla.rows" | "mla.aperture" | "mla.type_tile"
                        )
                };
                if !known {
                    let keys = if design { DESIGN_KEYS } else { NUMERIC_KEYS };
                    let hint = match closest_key(k, keys) {
                        Some(s) => format!(" (did you mean `{s}`?)"),
                        None => format!("; allowed: {}", keys.join(", ")),
                    };
                    return Err(Error::input(format!(
                        "assumed: unknown parameter `{k}`{hint}"
                    )));
                }
            }
            true
        }
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(Error::input(format!(
            "{} = {} is not allowed; allowed: {}",
            f.path,
            value.show(),
            f.kind.describe()
        ))
        .with_detail(Detail {
            key: Some(f.path.to_owned()),
            value: Some(value.show()),
            allowed: Some(f.kind.describe()),
            closest: None,
        }))
    }
}

fn parent(path: &str) -> &str {
    path.rsplit_once('.').map_or("", |(p, _)| p)
}

fn leaf(path: &str) -> &str {
    path.rsplit_once('.').map_or(path, |(_, l)| l)
}

/// Line and column (1-based) of a byte offset in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Parses TOML text into a table, naming the line and column of a syntax
/// error and the key being assigned there.
fn toml_table(text: &str) -> Result<toml::Table> {
    toml::from_str(text).map_err(|e| {
        let at = e
            .span()
            .map(|s| {
                let (l, c) = line_col(text, s.start);
                let key = toml_key_at(text, s.start)
                    .map(|k| format!(" (key `{k}`)"))
                    .unwrap_or_default();
                format!(" at line {l}, column {c}{key}")
            })
            .unwrap_or_default();
        // The toml crate's wording for an integer beyond 64 bits.
        let msg = e.message();
        let msg = if msg.contains("as i128") {
            "an integer beyond 64 bits; allowed: an integer in the key's range (docs/config.md)"
                .to_owned()
        } else {
            msg.to_owned()
        };
        Error::input(format!("invalid TOML{at}: {msg}"))
    })
}

/// The dotted key assigned on the line of byte `offset` of TOML `text`: the
/// last `[table]` or `[[table]]` header above it, then the key before `=`.
fn toml_key_at(text: &str, offset: usize) -> Option<String> {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let line_start = text[..end].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[line_start..]
        .find('\n')
        .map_or(text.len(), |i| line_start + i);
    let line = &text[line_start..line_end];
    let (key, _) = line.split_once('=')?;
    let key = key.trim().trim_matches('"');
    if key.is_empty() || key.starts_with('[') || key.starts_with('#') {
        return None;
    }
    let table = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|h| h.trim_matches(|c| c == '[' || c == ']').trim().to_owned());
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{key}"),
        _ => key.to_owned(),
    })
}

/// `[main_lens]` needs `focal_length` and `diameter` unless it has a
/// prescription.
fn check_main_lens(root: &Node) -> Result<()> {
    let Node::Table(top) = root else {
        return Ok(());
    };
    let Some((_, Node::Table(m))) = top.iter().find(|(k, _)| k == "main_lens") else {
        return Ok(());
    };
    if m.iter().any(|(k, _)| k == "prescription") {
        return Ok(());
    }
    for key in ["focal_length", "diameter"] {
        if !m.iter().any(|(k, v)| k == key && *v != Node::Null) {
            return Err(Error::input(format!(
                "missing parameter `main_lens.{key}`; required: a number (lengths in mm), or a \
                 lens as main_lens.prescription"
            ))
            .with_detail(Detail {
                key: Some(format!("main_lens.{key}")),
                ..Detail::default()
            }));
        }
    }
    Ok(())
}

/// Each `[[main]]` optic needs `focal_length` unless it is a prescription.
fn check_design_main(root: &Node) -> Result<()> {
    let Node::Table(top) = root else {
        return Ok(());
    };
    let Some((_, Node::Array(list))) = top.iter().find(|(k, _)| k == "main") else {
        return Ok(());
    };
    for (i, o) in list.iter().enumerate() {
        if let Node::Table(t) = o
            && !t
                .iter()
                .any(|(k, _)| k == "prescription" || k == "focal_length")
        {
            return Err(Error::input(format!(
                "missing parameter `main.{i}.focal_length`; required: a number (lengths in mm), \
                 or a lens as main.{i}.prescription"
            ))
            .with_detail(Detail {
                key: Some(format!("main.{i}.focal_length")),
                ..Detail::default()
            }));
        }
    }
    Ok(())
}

/// The prescription file `key` (`main_lens.prescription`) names, read
/// relative to `base` (the config file's folder), as the core's inline
/// form; `None` when the value is not a file name.
fn prescription_file(
    value: Option<&str>,
    base: Option<&Path>,
    key: &str,
) -> Result<Option<eca_core::prescription::PrescriptionSpec>> {
    let Some(name) = value else {
        return Ok(None);
    };
    let Some(base) = base else {
        return Err(Error::input(format!(
            "{key} = \"{name}\": a lens file is read relative to a config file; allowed here \
             (a preset or text without a file): the inline table with [[{key}.surface]] entries"
        )));
    };
    let lens = crate::prescription::load(&base.join(name), key)?;
    Ok(Some(eca_core::prescription::PrescriptionSpec::of(&lens)))
}

/// Replaces a file name under `prescription` in TOML table `t` by the
/// inline form.
fn resolve_toml(t: &mut toml::Table, base: Option<&Path>, key: &str) -> Result<()> {
    let name = t.get("prescription").and_then(|v| v.as_str());
    if let Some(p) = prescription_file(name, base, key)? {
        let v = toml::Value::try_from(&p)
            .map_err(|e| Error::failure(format!("a prescription as TOML: {e}")))?;
        t.insert("prescription".into(), v);
    }
    Ok(())
}

/// [`resolve_toml`] for JSON.
fn resolve_json(
    t: &mut serde_json::Map<String, serde_json::Value>,
    base: Option<&Path>,
    key: &str,
) -> Result<()> {
    let name = t.get("prescription").and_then(|v| v.as_str());
    if let Some(p) = prescription_file(name, base, key)? {
        let v = serde_json::to_value(&p)
            .map_err(|e| Error::failure(format!("a prescription as JSON: {e}")))?;
        t.insert("prescription".into(), v);
    }
    Ok(())
}

fn micro_lens_toml(mut table: toml::Table, base: Option<&Path>) -> Result<CameraSpec> {
    if table.contains_key("dmu") {
        return Err(not_micro_lens());
    }
    if let Some(toml::Value::Table(m)) = table.get_mut("main_lens") {
        resolve_toml(m, base, "main_lens.prescription")?;
    }
    let value = toml::Value::Table(table);
    let node = Node::from_toml(&value);
    check(&node)?;
    check_main_lens(&node)?;
    value
        .try_into::<CameraSpec>()
        .map_err(|e| Error::input(format!("invalid config: {}", e.message())))
}

/// Parses JSON text, naming the key near a syntax error (`NaN`, a trailing
/// comma) and refusing duplicate keys (which JSON parsers otherwise resolve
/// silently, the last one winning).
fn json_value(text: &str) -> Result<serde_json::Value> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        let offset = byte_offset(text, e.line(), e.column());
        let key = json_scan(text, offset)
            .0
            .map(|k| format!(" (key `{k}`)"))
            .unwrap_or_default();
        Error::input(format!("invalid JSON{key}: {e}"))
    })?;
    if let Some(dup) = json_scan(text, text.len()).1 {
        return Err(Error::input(format!(
            "duplicate key `{dup}`; allowed: each key once"
        )));
    }
    Ok(value)
}

/// The byte offset of 1-based line `line`, column `col` of `text`.
fn byte_offset(text: &str, line: usize, col: usize) -> usize {
    let start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    (start + col.saturating_sub(1)).min(text.len())
}

/// Scans JSON `text` up to byte `upto`: the dotted key path open there, and
/// the first duplicate key (as a dotted path) of any object before it.
fn json_scan(text: &str, upto: usize) -> (Option<String>, Option<String>) {
    // One frame per open object or array: the keys seen, the current key.
    struct Frame {
        object: bool,
        keys: Vec<String>,
        key: Option<String>,
    }
    let bytes = text.as_bytes();
    let mut stack: Vec<Frame> = Vec::new();
    let mut dup = None;
    let mut i = 0;
    let path = |stack: &[Frame]| -> Option<String> {
        let parts: Vec<&str> = stack.iter().filter_map(|f| f.key.as_deref()).collect();
        (!parts.is_empty()).then(|| parts.join("."))
    };
    while i < bytes.len().min(upto) {
        match bytes[i] {
            b'{' | b'[' => stack.push(Frame {
                object: bytes[i] == b'{',
                keys: Vec::new(),
                key: None,
            }),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => {
                if let Some(f) = stack.last_mut().filter(|f| f.object) {
                    f.key = None;
                }
            }
            b'"' => {
                let start = i + 1;
                let mut j = start;
                while j < bytes.len() && bytes[j] != b'"' {
                    j += if bytes[j] == b'\\' { 2 } else { 1 };
                }
                let s = text.get(start..j.min(text.len())).unwrap_or("");
                let mut k = j + 1;
                while k < bytes.len() && bytes[k].is_ascii_whitespace() {
                    k += 1;
                }
                let is_key = k < bytes.len() && bytes[k] == b':';
                if is_key && let Some(f) = stack.last_mut().filter(|f| f.object) {
                    if f.keys.iter().any(|x| x == s) && dup.is_none() {
                        f.key = Some(s.to_owned());
                        dup = path(&stack);
                    }
                    if let Some(f) = stack.last_mut() {
                        f.keys.push(s.to_owned());
                        f.key = Some(s.to_owned());
                    }
                }
                i = j;
            }
            _ => {}
        }
        i += 1;
    }
    (path(&stack), dup)
}

fn micro_lens_json(mut value: serde_json::Value, base: Option<&Path>) -> Result<CameraSpec> {
    if value.get("dmu").is_some() {
        return Err(not_micro_lens());
    }
    if let Some(m) = value.get_mut("main_lens").and_then(|m| m.as_object_mut()) {
        resolve_json(m, base, "main_lens.prescription")?;
    }
    let node = Node::from_json(&value);
    check(&node)?;
    check_main_lens(&node)?;
    serde_json::from_value::<CameraSpec>(value)
        .map_err(|e| Error::input(format!("invalid config: {e}")))
}

fn not_micro_lens() -> Error {
    Error::input(format!(
        "this is a general design (a [dmu] section), and this command supports micro-lens \
         cameras ([mla]) only; commands for general designs: {DESIGN_COMMANDS}"
    ))
}

/// A camera description of either format (the core's front type).
pub use eca_core::model::{Description, Validated};

/// Parses a TOML config of either format.
pub fn parse_toml(text: &str) -> Result<Description> {
    parse_toml_in(text, None)
}

/// [`parse_toml`] of a file in folder `base`: files the description names
/// (`main_lens.prescription = "lens.zmx"`) are read relative to it.
pub fn parse_toml_in(text: &str, base: Option<&Path>) -> Result<Description> {
    let mut table = toml_table(text)?;
    if !table.contains_key("dmu") {
        return micro_lens_toml(table, base).map(Description::MicroLens);
    }
    if let Some(toml::Value::Array(list)) = table.get_mut("main") {
        for (i, o) in list.iter_mut().enumerate() {
            if let toml::Value::Table(t) = o {
                resolve_toml(t, base, &format!("main.{i}.prescription"))?;
            }
        }
    }
    let value = toml::Value::Table(table);
    let node = Node::from_toml(&value);
    check_with(&node, DESIGN_SCHEMA)?;
    check_design_main(&node)?;
    value
        .try_into::<DesignSpec>()
        .map(Description::Design)
        .map_err(|e| Error::input(format!("invalid config: {}", e.message())))
}

/// Parses a JSON config of either format.
pub fn parse_json(text: &str) -> Result<Description> {
    parse_json_in(text, None)
}

/// [`parse_json`] of a file in folder `base` (see [`parse_toml_in`]).
pub fn parse_json_in(text: &str, base: Option<&Path>) -> Result<Description> {
    let mut value = json_value(text)?;
    if value.get("dmu").is_none() {
        return micro_lens_json(value, base).map(Description::MicroLens);
    }
    if let Some(list) = value.get_mut("main").and_then(|m| m.as_array_mut()) {
        for (i, o) in list.iter_mut().enumerate() {
            if let Some(t) = o.as_object_mut() {
                resolve_json(t, base, &format!("main.{i}.prescription"))?;
            }
        }
    }
    let node = Node::from_json(&value);
    check_with(&node, DESIGN_SCHEMA)?;
    check_design_main(&node)?;
    serde_json::from_value::<DesignSpec>(value)
        .map(Description::Design)
        .map_err(|e| Error::input(format!("invalid config: {e}")))
}

fn parse_bool(arg: &str, key: &str, value: &str) -> Result<bool> {
    match value {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(Error::input(format!(
            "--set {arg}: {key} = `{value}` is not allowed; allowed: true, false"
        ))),
    }
}

fn bad_pairing(arg: &str, value: &str) -> Error {
    Error::input(format!(
        "--set {arg}: eca.pairing = `{value}` is not allowed; allowed: {}",
        Pairing::NAMES.join(", ")
    ))
}

/// Applies one `--set key=value` to a general design (numeric keys of
/// [`DESIGN_KEYS`], `relay.N.key`, `main.N.key`, `eca.pairing`,
/// `eca.vignetting`, `eca.grouping`).
fn apply_set_design(d: &mut DesignSpec, arg: &str) -> Result<(String, String)> {
    let Some((key, value)) = arg.split_once('=') else {
        return Err(Error::input(format!(
            "--set {arg}: expected section.key=value (e.g. main.0.position=120)"
        )));
    };
    let (key, value) = (key.trim(), value.trim());
    match key {
        "eca.pairing" => {
            d.eca.pairing = Pairing::parse(value).map_err(|_| bad_pairing(arg, value))?;
        }
        "eca.vignetting" => d.eca.vignetting = parse_bool(arg, key, value)?,
        "eca.grouping" => {
            d.eca.grouping = Grouping::parse(value).map_err(|_| {
                Error::input(format!(
                    "--set {arg}: eca.grouping = `{value}` is not allowed; allowed: {}",
                    Grouping::NAMES.join(", ")
                ))
            })?;
        }
        _ => {
            let v = set_number(arg, key, value)?;
            d.set(key, v).map_err(|e| {
                Error::input(format!("--set {arg}: {}", e)).with_detail(spec_detail(&e))
            })?;
        }
    }
    Ok((key.to_owned(), value.to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Errors carry what they are about, as the message says it.
    #[test]
    fn errors_carry_their_key_value_and_closest_key() {
        let e = parse_toml("[mla]\npitchh = 1\n").unwrap_err();
        let d = e.detail().expect("detail");
        assert_eq!(d.key.as_deref(), Some("mla.pitchh"));
        assert_eq!(d.closest.as_deref(), Some("mla.pitch"));
        assert!(e.message().contains("did you mean `mla.pitch`"));
        let l = load(Some("bishop-focused"), None, &["mla.pitch=-1".to_owned()]).unwrap();
        let e = l.validate().unwrap_err();
        let d = e.detail().expect("detail");
        assert_eq!(d.key.as_deref(), Some("mla.pitch"));
        assert_eq!(d.value.as_deref(), Some("-1"));
        assert!(
            d.allowed
                .as_deref()
                .is_some_and(|a| e.message().contains(a))
        );
        let e = load(Some("bishop-focused"), None, &["mla.pich=1".to_owned()]).unwrap_err();
        assert_eq!(e.detail().unwrap().closest.as_deref(), Some("mla.pitch"));
    }

    #[test]
    fn presets_parse_and_validate() {
        for p in PRESETS {
            let (desc, origin) = load_preset(p.name).unwrap();
            assert_eq!(desc.name(), p.name, "preset name field");
            assert!(!desc.source().is_empty(), "{} cites a source", p.name);
            let loaded = Loaded {
                desc,
                origin,
                overrides: Vec::new(),
            };
            loaded
                .validate()
                .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        }
        let e = load(Some("kaleidocamera"), None, &[])
            .unwrap()
            .camera_spec()
            .unwrap_err();
        assert!(e.message().contains("general design"), "{e}");
    }

    #[test]
    fn table_i_presets_equal_the_core() {
        assert_eq!(
            load_preset("bishop-focused").unwrap().0,
            Description::MicroLens(CameraSpec::table_i_focused())
        );
        assert_eq!(
            load_preset("bishop-afocal").unwrap().0,
            Description::MicroLens(CameraSpec::table_i_afocal())
        );
    }

    #[test]
    fn every_preset_file_is_embedded() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/presets");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".toml"))
            .collect();
        files.sort();
        let mut names: Vec<String> = PRESETS.iter().map(|p| format!("{}.toml", p.name)).collect();
        names.sort();
        assert_eq!(files, names);
    }

    /// The schema must know every key the core's serde format writes; this
    /// fails when the core grows a field the CLI does not know yet.
    #[test]
    fn schema_matches_the_core_format() {
        let mut spec = CameraSpec::table_i_focused();
        spec.assumed = vec!["mla.focal_length".into()];
        spec.sensor.pixels_y = Some(10);
        spec.sensor.pixel_pitch_y = Some(0.009);
        spec.mla.lenses_y = Some(1);
        spec.mla.pitch_y = Some(0.135);
        spec.main_lens.as_mut().unwrap().exit_pupil_position = Some(90.0);
        spec.mla.lattice = LatticeKind::Hexagonal;
        spec.mla.rows = Some(RowAxis::Y);
        spec.mla.row_pitch = Some(0.12);
        spec.mla.rotation = 0.01;
        spec.mla.aperture = ApertureShape::Circle;
        spec.mla.aperture_diameter = Some(0.1);
        spec.mla.types = vec![eca_core::spec::LensTypeSpec {
            focal_length: 0.3,
            aperture_diameter: Some(0.09),
        }];
        spec.mla.type_tile = vec![vec![0, 1]];
        if let Some(m) = spec.main_lens.as_mut() {
            m.vertex = eca_core::options::LensVertex::First;
            m.prescription = Some(eca_core::prescription::PrescriptionSpec {
                aperture: None,
                surfaces: vec![],
            });
        }
        let value = toml::Value::try_from(&spec).unwrap();
        check(&Node::from_toml(&value)).unwrap();
        let mut seen = Vec::new();
        fn walk(n: &Node, prefix: &str, seen: &mut Vec<String>) {
            if let Node::Array(items) = n {
                for item in items {
                    walk(item, prefix, seen);
                }
            }
            if let Node::Table(t) = n {
                for (k, v) in t {
                    let p = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(v, &p, seen);
                    seen.push(p);
                }
            }
        }
        walk(&Node::from_toml(&value), "", &mut seen);
        for f in SCHEMA {
            assert!(
                seen.iter().any(|s| s == f.path),
                "{} not in the core",
                f.path
            );
        }
    }

    #[test]
    fn unknown_keys_name_the_full_path_and_suggest() {
        let text = load_preset("bishop-focused")
            .map(|_| find_preset("bishop-focused").unwrap().text)
            .unwrap()
            .replace("pitch = 0.135", "pich = 0.135");
        let e = parse_toml(&text).unwrap_err();
        assert_eq!(
            e.message(),
            "unknown parameter `mla.pich` (did you mean `mla.pitch`?)"
        );
        assert_eq!(e.kind(), crate::error::ErrorKind::Input);
    }

    #[test]
    fn type_and_missing_errors() {
        let base = find_preset("bishop-focused").unwrap().text;
        let e = parse_toml(&base.replace("pixels = 4095", "pixels = 4095.5")).unwrap_err();
        assert_eq!(
            e.message(),
            "sensor.pixels = 4095.5 is not allowed; allowed: an integer"
        );
        let e = parse_toml(&base.replace("lenses = 273", "")).unwrap_err();
        assert_eq!(
            e.message(),
            "missing parameter `mla.lenses`; required: an integer"
        );
        let e = parse_toml(&base.replace("[main_lens]", "[main_lens]\nfoo = 1")).unwrap_err();
        assert!(
            e.message()
                .starts_with("unknown parameter `main_lens.foo`; allowed here: "),
            "{e}"
        );
        let e = parse_toml(&base.replace("pixels = 4095", "pitch = 1")).unwrap_err();
        assert_eq!(
            e.message(),
            "unknown parameter `sensor.pitch` (did you mean `mla.pitch`?)"
        );
        let e = parse_toml("[sensr]\npixels = 3\n").unwrap_err();
        assert_eq!(
            e.message(),
            "unknown parameter `sensr` (did you mean `sensor`?)"
        );
        let e = parse_toml("x = [").unwrap_err();
        assert!(e.message().starts_with("invalid TOML at line 1"), "{e}");
    }

    #[test]
    fn json_equals_toml() {
        let toml_spec = load_preset("bishop-afocal").unwrap().0;
        let json = serde_json::to_string(&toml_spec).unwrap();
        assert_eq!(parse_json(&json).unwrap(), toml_spec);
    }

    #[test]
    fn designs_parse_from_toml_and_json_and_check_keys() {
        let (d, _) = load_preset("kaleidocamera").unwrap();
        let Description::Design(spec) = &d else {
            panic!("kaleidocamera is a design")
        };
        let json = serde_json::to_string(spec).unwrap();
        assert_eq!(parse_json(&json).unwrap(), d);
        let text = find_preset("kaleidocamera").unwrap().text;
        let e = parse_toml(&text.replace("pitch = 10.0", "pich = 10.0")).unwrap_err();
        assert_eq!(
            e.message(),
            "unknown parameter `dmu.pich` (did you mean `dmu.pitch`?)"
        );
        let e = parse_toml(&text.replace("position = 200.0", "positon = 200.0")).unwrap_err();
        assert!(e.message().contains("main.positon"), "{e}");
        let e =
            parse_toml(&text.replace("kind = \"light-pipe\"", "kind = \"mirror\"")).unwrap_err();
        assert!(e.message().contains("light-pipe"), "{e}");
        let mut spec = spec.clone();
        apply_set_design(&mut spec, "main.1.position=210").unwrap();
        assert_eq!(spec.main[1].position, 210.0);
        apply_set_design(&mut spec, "eca.pairing=all").unwrap();
        let e = apply_set_design(&mut spec, "eca.vignetting=maybe").unwrap_err();
        assert!(e.message().contains("true, false"), "{e}");
    }

    /// The schema and the core's key lists say the same (one source of
    /// truth for the numeric keys: `eca_core::keys`).
    #[test]
    fn schema_numeric_keys_are_the_core_keys() {
        use std::collections::BTreeSet;
        let numeric = |schema: &[Field]| -> BTreeSet<String> {
            schema
                .iter()
                .filter(|f| matches!(f.kind, Kind::Number | Kind::Integer))
                .map(|f| f.path.to_owned())
                .collect()
        };
        let mut core: BTreeSet<String> = NUMERIC_KEYS.iter().map(|k| k.to_string()).collect();
        for k in eca_core::keys::LENS_TYPE_KEYS {
            core.insert(format!("mla.types.{k}"));
        }
        assert_eq!(numeric(SCHEMA), core);
        let mut design: BTreeSet<String> = DESIGN_KEYS.iter().map(|k| k.to_string()).collect();
        for list in ["relay", "main"] {
            for k in eca_core::keys::OPTIC_KEYS {
                design.insert(format!("{list}.{k}"));
            }
        }
        assert_eq!(numeric(DESIGN_SCHEMA), design);
        // The text keys --set takes are in the schema too.
        for k in TEXT_SET_KEYS {
            assert!(SCHEMA.iter().any(|f| f.path == *k), "{k}");
        }
    }

    #[test]
    fn set_overrides() {
        let mut spec = CameraSpec::table_i_focused();
        apply_set_camera(&mut spec, "main_lens.position=120").unwrap();
        assert_eq!(spec.main_lens.as_ref().unwrap().position, 120.0);
        apply_set_camera(&mut spec, "eca.afocal_centre=pw").unwrap();
        let e = apply_set_camera(&mut spec, "mla.pich=1").unwrap_err();
        assert_eq!(
            e.message(),
            "--set mla.pich=1: unknown parameter `mla.pich` (did you mean `mla.pitch`?)"
        );
        let e = apply_set_camera(&mut spec, "mla.pitch=abc").unwrap_err();
        assert!(e.message().contains("is not a number"), "{e}");
        let e = apply_set_camera(&mut spec, "mla.pitch").unwrap_err();
        assert!(e.message().contains("expected section.key=value"), "{e}");
    }
}
