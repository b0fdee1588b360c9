//! Lens prescriptions from files: the toolkit's TOML form and Zemax `.zmx`
//! sequential files (docs/config.md, "Lens prescriptions"), into
//! [`eca_core::prescription::Prescription`].
//!
//! ```
//! let text = r#"
//! [aperture]
//! f_number = 4.0
//!
//! [[surface]]
//! radius = 50.0
//! thickness = 6.0
//! index = 1.5
//! semi_diameter = 10.0
//! stop = true
//!
//! [[surface]]
//! radius = -50.0
//! semi_diameter = 10.0
//! "#;
//! let lens = eca_io::prescription::parse_toml(text, "lens.toml")?;
//! let d = lens.first_order();
//! assert!((d.f_number.to_f64() - 4.0).abs() < 1e-12);
//! # Ok::<(), eca_io::Error>(())
//! ```

use std::path::Path;

use eca_core::prescription::{Prescription, Surface, SystemAperture};
use serde::Deserialize;

use crate::{Error, Result};

/// The TOML form: `[aperture]` (optional) and the `[[surface]]` list;
/// `name` and `description` are accepted for the reader and not used.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlLens {
    #[serde(default, rename = "name")]
    _name: Option<String>,
    #[serde(default, rename = "description")]
    _description: Option<String>,
    #[serde(default)]
    aperture: Option<TomlAperture>,
    surface: Vec<TomlSurface>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlAperture {
    #[serde(default)]
    f_number: Option<f64>,
    #[serde(default)]
    entrance_pupil_diameter: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlSurface {
    /// Absent: flat.
    #[serde(default)]
    radius: Option<f64>,
    #[serde(default)]
    thickness: f64,
    /// The index after the surface; or `nd` (and `vd`, kept for dispersion).
    #[serde(default)]
    index: Option<f64>,
    #[serde(default)]
    nd: Option<f64>,
    #[serde(default)]
    vd: Option<f64>,
    semi_diameter: f64,
    #[serde(default)]
    stop: bool,
}

fn invalid(origin: &str, e: &eca_core::prescription::PrescriptionError) -> Error {
    Error::input(format!("{origin}: {e}"))
}

/// A prescription from the toolkit's TOML form; `origin` names it in
/// errors.
pub fn parse_toml(text: &str, origin: &str) -> Result<Prescription> {
    let lens: TomlLens = toml::from_str(text).map_err(|e| {
        let msg = e.message().to_owned();
        let at = e
            .span()
            .map(|s| format!(" (line {})", text[..s.start].matches('\n').count() + 1))
            .unwrap_or_default();
        Error::input(format!("{origin}{at}: {msg}"))
    })?;
    let mut surfaces = Vec::with_capacity(lens.surface.len());
    for (k, s) in lens.surface.iter().enumerate() {
        let index = match (s.index, s.nd) {
            (Some(_), Some(_)) => {
                return Err(Error::input(format!(
                    "{origin}: surface {k}: both index and nd given; allowed: one of them"
                )));
            }
            (Some(n), None) | (None, Some(n)) => n,
            (None, None) => 1.0,
        };
        if let Some(v) = s.vd
            && !(v.is_finite() && v > 0.0)
        {
            return Err(Error::input(format!(
                "{origin}: surface {k}: vd = {v} is not allowed; allowed: an Abbe number > 0"
            )));
        }
        surfaces.push(Surface {
            radius: s.radius.unwrap_or(f64::INFINITY),
            thickness: s.thickness,
            index,
            semi_diameter: s.semi_diameter,
            stop: s.stop,
        });
    }
    let aperture = match &lens.aperture {
        None => None,
        Some(a) => match (a.f_number, a.entrance_pupil_diameter) {
            (Some(_), Some(_)) => {
                return Err(Error::input(format!(
                    "{origin}: [aperture]: both f_number and entrance_pupil_diameter given; \
                     allowed: one of them"
                )));
            }
            (Some(n), None) => Some(SystemAperture::FNumber(n)),
            (None, Some(d)) => Some(SystemAperture::EntrancePupilDiameter(d)),
            (None, None) => None,
        },
    };
    Prescription::new(surfaces, aperture).map_err(|e| invalid(origin, &e))
}

/// Text of a Zemax file: UTF-16 (with its byte-order mark, as Zemax
/// writes), UTF-8, or else Latin-1.
fn decode(bytes: &[u8]) -> String {
    let utf16 = |le: bool| {
        let units: Vec<u16> = bytes[2..]
            .chunks_exact(2)
            .map(|c| {
                if le {
                    u16::from_le_bytes([c[0], c[1]])
                } else {
                    u16::from_be_bytes([c[0], c[1]])
                }
            })
            .collect();
        String::from_utf16_lossy(&units)
    };
    match bytes {
        [0xFF, 0xFE, ..] => utf16(true),
        [0xFE, 0xFF, ..] => utf16(false),
        [0xEF, 0xBB, 0xBF, rest @ ..] => String::from_utf8_lossy(rest).into_owned(),
        _ => match std::str::from_utf8(bytes) {
            Ok(s) => s.to_owned(),
            Err(_) => bytes.iter().map(|&b| char::from(b)).collect(),
        },
    }
}

/// One surface as the file gives it.
#[derive(Clone, Debug)]
struct ZmxSurface {
    line: usize,
    curvature: f64,
    thickness: f64,
    index: Option<f64>,
    semi_diameter: Option<f64>,
    stop: bool,
}

/// A prescription from a Zemax sequential lens file (`.zmx`): the surfaces
/// between the object (`SURF 0`) and the image (the last `SURF`), with
/// `CURV`, `DISZ`, `GLAS` (its `n_d`; `V_d` is read and kept out of the
/// first-order model), `DIAM` and `STOP`, and the system aperture `ENPD`
/// or `FNUM`. Only `TYPE STANDARD` surfaces with `CONI 0` in millimetres
/// are accepted: anything else is an error naming the line.
///
/// ```
/// let zmx = "UNIT MM X W X CM MR CPMM\nENPD 10\nSURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.02\n  DISZ 5\n  GLAS N-BK7 0 0 1.5168 64.17\n  DIAM 8\nSURF 2\n  CURV -0.02\n  DISZ 40\n  DIAM 8\nSURF 3\n";
/// let lens = eca_io::prescription::parse_zmx(zmx, "singlet.zmx")?;
/// assert_eq!(lens.surfaces().len(), 2);
/// assert_eq!(lens.surfaces()[0].index, 1.5168);
/// assert_eq!(lens.first_order().entrance_pupil_diameter.to_f64(), 10.0);
/// # Ok::<(), eca_io::Error>(())
/// ```
pub fn parse_zmx(text: &str, origin: &str) -> Result<Prescription> {
    let err = |line: usize, msg: String| Error::input(format!("{origin}: line {line}: {msg}"));
    let number = |line: usize, key: &str, s: Option<&str>| -> Result<f64> {
        let s = s.ok_or_else(|| err(line, format!("{key} without a value; allowed: a number")))?;
        if key == "DISZ" && s.eq_ignore_ascii_case("INFINITY") {
            return Ok(f64::INFINITY);
        }
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                err(
                    line,
                    format!("{key} `{s}` is not a number; allowed: a finite number"),
                )
            })
    };
    let mut surfaces: Vec<ZmxSurface> = Vec::new();
    let mut aperture: Option<SystemAperture> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut words = raw.split_whitespace();
        let Some(key) = words.next() else { continue };
        let first = words.next();
        let in_surface = !surfaces.is_empty();
        match key {
            "UNIT" if !first.is_some_and(|u| u.eq_ignore_ascii_case("MM")) => {
                return Err(err(
                    line,
                    format!(
                        "lens units `{}` are not supported; allowed: UNIT MM",
                        first.unwrap_or("")
                    ),
                ));
            }
            "ENPD" => {
                aperture = Some(SystemAperture::EntrancePupilDiameter(number(
                    line, key, first,
                )?))
            }
            "FNUM" => aperture = Some(SystemAperture::FNumber(number(line, key, first)?)),
            "SURF" => surfaces.push(ZmxSurface {
                line,
                curvature: 0.0,
                thickness: 0.0,
                index: None,
                semi_diameter: None,
                stop: false,
            }),
            "TYPE" if in_surface && first != Some("STANDARD") => {
                return Err(err(
                    line,
                    format!(
                        "surface type `{}` is not supported; allowed: TYPE STANDARD \
                             (spherical and flat surfaces)",
                        first.unwrap_or("")
                    ),
                ));
            }
            "CURV" if in_surface => {
                let v = number(line, key, first)?;
                if let Some(s) = surfaces.last_mut() {
                    s.curvature = v;
                }
            }
            "DISZ" if in_surface => {
                let v = number(line, key, first)?;
                if let Some(s) = surfaces.last_mut() {
                    s.thickness = v;
                }
            }
            "DIAM" if in_surface => {
                let v = number(line, key, first)?;
                if let Some(s) = surfaces.last_mut() {
                    s.semi_diameter = Some(v);
                }
            }
            "STOP" if in_surface => {
                if let Some(s) = surfaces.last_mut() {
                    s.stop = true;
                }
            }
            "CONI" if in_surface => {
                let v = number(line, key, first)?;
                if v != 0.0 {
                    return Err(err(
                        line,
                        format!(
                            "conic constant {v}: aspheric surfaces are not supported; allowed: \
                             CONI 0 (spheres)"
                        ),
                    ));
                }
            }
            "GLAS" if in_surface => {
                let name = first.unwrap_or("");
                if name.eq_ignore_ascii_case("MIRROR") {
                    return Err(err(
                        line,
                        "GLAS MIRROR: mirrors are not supported; allowed: refracting surfaces"
                            .into(),
                    ));
                }
                // GLAS name code pickup n_d V_d …: the model glass fields.
                let fields: Vec<&str> = words.collect();
                let nd = fields.get(2).and_then(|s| s.parse::<f64>().ok());
                let vd = fields.get(3).and_then(|s| s.parse::<f64>().ok());
                match (nd, vd) {
                    (Some(nd), Some(vd)) if nd > 1.0 && nd.is_finite() && vd.is_finite() => {
                        if let Some(s) = surfaces.last_mut() {
                            s.index = Some(nd);
                        }
                    }
                    _ => {
                        return Err(err(
                            line,
                            format!(
                                "glass `{name}` has no n_d and V_d in the file (catalogue glasses \
                                 are not looked up); allowed: GLAS NAME CODE PICKUP ND VD with \
                                 ND > 1"
                            ),
                        ));
                    }
                }
            }
            "PARM" if in_surface => {
                // `PARM n value`: a standard surface's are all 0.
                let v = words.next().and_then(|v| v.parse::<f64>().ok());
                if v.is_some_and(|v| v != 0.0) {
                    return Err(err(
                        line,
                        "a non-zero surface parameter; allowed: standard surfaces without \
                         parameters"
                            .into(),
                    ));
                }
            }
            "SQAP" | "ELAP" | "OBSC" | "UDAP" if in_surface => {
                return Err(err(
                    line,
                    format!(
                        "`{key}`: rectangular, elliptical, obscured and user apertures are not \
                         supported; allowed: the circular clear aperture DIAM"
                    ),
                ));
            }
            _ => {}
        }
    }
    if surfaces.len() < 3 {
        return Err(Error::input(format!(
            "{origin}: {} SURF entries; allowed: the object surface, at least one lens surface \
             and the image surface",
            surfaces.len()
        )));
    }
    // The lens: between the object surface and the image surface.
    let lens = &surfaces[1..surfaces.len() - 1];
    let mut out = Vec::with_capacity(lens.len());
    for s in lens {
        let semi = s.semi_diameter.ok_or_else(|| {
            err(
                s.line,
                "surface without DIAM; allowed: a clear semi-diameter on every lens surface".into(),
            )
        })?;
        out.push(Surface {
            radius: if s.curvature == 0.0 {
                f64::INFINITY
            } else {
                1.0 / s.curvature
            },
            thickness: s.thickness,
            index: s.index.unwrap_or(1.0),
            semi_diameter: semi,
            stop: s.stop,
        });
    }
    if surfaces[0].stop || surfaces[surfaces.len() - 1].stop {
        return Err(Error::input(format!(
            "{origin}: the stop is the object or the image surface; allowed: a lens surface"
        )));
    }
    if let Some(s) = lens.iter().find(|s| s.thickness.is_infinite()) {
        return Err(err(
            s.line,
            "DISZ INFINITY inside the lens; allowed: finite thicknesses".into(),
        ));
    }
    Prescription::new(out, aperture).map_err(|e| {
        let line = e
            .surface
            .map(|k| format!(" (SURF {}, line {})", k + 1, lens[k].line))
            .unwrap_or_default();
        Error::input(format!("{origin}{line}: {e}"))
    })
}

/// [`parse_zmx`] on a file's bytes: UTF-16 with its byte-order mark (as
/// Zemax writes), UTF-8, or else Latin-1.
pub fn parse_zmx_bytes(bytes: &[u8], origin: &str) -> Result<Prescription> {
    parse_zmx(&decode(bytes), origin)
}

/// A prescription from a file: Zemax (`.zmx`) or the toolkit's TOML
/// (`.toml`), by its extension; `option` names the argument in errors.
pub fn load(path: &Path, option: &str) -> Result<Prescription> {
    let origin = format!("{option} {}", path.display());
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("zmx") => parse_zmx_bytes(&crate::read_file_bytes(path, option)?, &origin),
        Some("toml") => parse_toml(&crate::read_text_file(path, option)?, &origin),
        _ => Err(Error::input(format!(
            "{origin}: unknown kind of file; allowed: a Zemax sequential file (.zmx) or a TOML \
             prescription (.toml)"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_files_decode() {
        let text = "SURF 0\n";
        let mut le = vec![0xFF, 0xFE];
        for u in text.encode_utf16() {
            le.extend_from_slice(&u.to_le_bytes());
        }
        assert_eq!(decode(&le), text);
        assert_eq!(decode(&[b'S', 0xE9]), "S\u{e9}");
    }

    #[test]
    fn unsupported_surfaces_name_the_line() {
        let zmx = "SURF 0\nSURF 1\n  TYPE EVENASPH\n  DIAM 5\nSURF 2\n";
        let e = parse_zmx(zmx, "a.zmx").unwrap_err();
        assert!(
            e.message()
                .starts_with("a.zmx: line 3: surface type `EVENASPH`"),
            "{e}"
        );
        let zmx = "SURF 0\nSURF 1\n  GLAS N-BK7 0 0\n  DIAM 5\nSURF 2\n";
        let e = parse_zmx(zmx, "a.zmx").unwrap_err();
        assert!(
            e.message().contains("line 3: glass `N-BK7` has no n_d"),
            "{e}"
        );
        let zmx = "SURF 0\nSURF 1\n  STOP\n  CURV 0.1\nSURF 2\n";
        let e = parse_zmx(zmx, "a.zmx").unwrap_err();
        assert!(e.message().contains("line 2: surface without DIAM"), "{e}");
        let zmx = "SURF 0\nSURF 1\n  CURV 0.1\n  DIAM 3\nSURF 2\n";
        let e = parse_zmx(zmx, "a.zmx").unwrap_err();
        assert!(
            e.message().contains("no surface is the aperture stop"),
            "{e}"
        );
    }

    #[test]
    fn toml_errors_name_the_surface() {
        let e = parse_toml(
            "[[surface]]\nradius = 0.0\nsemi_diameter = 1.0\nstop = true\n",
            "l",
        )
        .unwrap_err();
        assert_eq!(
            e.message(),
            "l: surface 0: radius = 0 is not allowed; allowed: a radius of curvature with \
             1e-6 <= |R| <= 1e15 mm, or inf for a flat surface"
        );
        let e = parse_toml("[[surface]]\nradius = 1.0\nsemi_diametre = 1.0\n", "l").unwrap_err();
        assert!(e.message().contains("semi_diametre"), "{e}");
    }
}
