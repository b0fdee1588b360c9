//! Real main lenses: a sequential lens prescription (surfaces from the
//! object side to the image side) and its first-order data from the
//! surfaces' paraxial matrices — focal length, focal and principal points,
//! pupils, f-number — in the form the ECA model's thick main lens takes
//! (docs/model.md, "Lens prescriptions").
//!
//! Positions along the axis are signed distances in the direction light
//! travels in the prescription (object to image): the front quantities from
//! the first surface's vertex, the back quantities from the last surface's.
//! Paraxial rays are `(y, ω)`, height and reduced angle `ω = n u`; a
//! surface of curvature `c` between indices `n` and `n'` refracts
//! `ω' = ω − y (n' − n) c`, and a gap of thickness `t` in index `n'`
//! transfers `y' = y + ω t / n'`. The system matrix `[[A, B], [C, D]]` from
//! the first vertex to the last has determinant 1; its power is `−C`.
//!
//! ```
//! use eca_core::prescription::{Prescription, Surface};
//!
//! // A biconvex singlet: R = ±50 mm, 6 mm of glass of index 1.5.
//! let lens = Prescription::new(
//!     vec![
//!         Surface { radius: 50.0, thickness: 6.0, index: 1.5, semi_diameter: 10.0, stop: true },
//!         Surface { radius: -50.0, thickness: 0.0, index: 1.0, semi_diameter: 10.0, stop: false },
//!     ],
//!     None,
//! )?;
//! let d = lens.first_order();
//! // Lensmaker: 1/f = (n − 1)(2/R − (n − 1) t / (n R²)).
//! let f = 1.0 / (0.5 * (2.0 / 50.0 - 0.5 * 6.0 / (1.5 * 2500.0)));
//! assert!((d.efl.to_f64() - f).abs() < 1e-12 * f);
//! assert_eq!(d.entrance_pupil.to_f64(), 0.0); // the stop is the first surface
//! # Ok::<(), eca_core::prescription::PrescriptionError>(())
//! ```

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

use crate::ExtReal;
use crate::numeric::Dd;

/// Refractive indices a prescription accepts: those of real media (a
/// mirror, index −1 by convention, is not a refracting surface).
const INDEX_RANGE: (f64, f64) = (1.0, 4.0);

/// Magnitudes of a radius of curvature (mm) a surface accepts, besides
/// `inf` (flat).
const RADIUS_RANGE: (f64, f64) = (1e-6, 1e15);

/// Longest thickness, semi-diameter or pupil diameter (mm).
const MAX_LENGTH: f64 = 1e9;

/// Most surfaces of a prescription.
const MAX_SURFACES: usize = 10_000;

/// One refracting surface of a sequential prescription.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Radius of curvature (mm): positive when the centre of curvature is
    /// after the vertex (toward the image), `±inf` for a flat surface.
    pub radius: f64,
    /// Axial distance to the next surface's vertex (mm); the last
    /// surface's is not part of the lens (it is ignored).
    pub thickness: f64,
    /// Refractive index of the medium after the surface, at the design
    /// wavelength (1 for air).
    pub index: f64,
    /// Clear semi-diameter (mm): the aperture of the surface for real rays,
    /// and the stop's size when the prescription sets no system aperture.
    pub semi_diameter: f64,
    /// Whether this surface is the aperture stop.
    pub stop: bool,
}

/// What sets the size of the pupils.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SystemAperture {
    /// The entrance pupil's diameter (mm).
    EntrancePupilDiameter(f64),
    /// The f-number for an object at infinity, `f / D_EP` (air on both sides).
    FNumber(f64),
}

/// An invalid prescription: which surface (0 = the first), which field, the
/// value and what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct PrescriptionError {
    /// The surface, counted from 0; `None` for the whole lens.
    pub surface: Option<usize>,
    /// The field (`radius`, `thickness`, `index`, `semi_diameter`, `stop`,
    /// `f_number`, `entrance_pupil_diameter`).
    pub field: &'static str,
    /// The rejected value, where there is one.
    pub value: Option<f64>,
    /// What is allowed, in words.
    pub allowed: String,
}

impl fmt::Display for PrescriptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(s) = self.surface {
            write!(f, "surface {s}: ")?;
        }
        match self.value {
            None => write!(f, "{}: {}", self.field, self.allowed),
            Some(v) => write!(
                f,
                "{} = {v} is not allowed; allowed: {}",
                self.field, self.allowed
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for PrescriptionError {}

/// A validated sequential lens: at least one surface, exactly one stop, in
/// air on the object side.
#[derive(Clone, Debug, PartialEq)]
pub struct Prescription {
    surfaces: Vec<Surface>,
    aperture: Option<SystemAperture>,
    stop: usize,
}

/// A prescription as a camera description writes it inline
/// (`[main_lens.prescription]`: `[main_lens.prescription.aperture]` and the
/// `[[main_lens.prescription.surface]]` list), the form
/// [`Prescription::new`] checks.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PrescriptionSpec {
    /// The system aperture (absent: the stop's semi-diameter).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub aperture: Option<ApertureSpec>,
    /// The surfaces, object side first.
    #[cfg_attr(feature = "serde", serde(rename = "surface"))]
    pub surfaces: Vec<SurfaceSpec>,
}

/// `[aperture]` of a prescription: one of the two.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ApertureSpec {
    /// The f-number for an object at infinity.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub f_number: Option<f64>,
    /// The entrance pupil's diameter (mm).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub entrance_pupil_diameter: Option<f64>,
}

/// One surface as a description writes it ([`Surface`] with defaults: flat,
/// no thickness, air after it, not the stop).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SurfaceSpec {
    /// Radius of curvature (mm); absent: flat.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub radius: Option<f64>,
    /// Axial distance to the next vertex (mm).
    #[cfg_attr(feature = "serde", serde(default))]
    pub thickness: f64,
    /// Refractive index after the surface (default 1, air).
    #[cfg_attr(feature = "serde", serde(default = "air"))]
    pub index: f64,
    /// Clear semi-diameter (mm).
    pub semi_diameter: f64,
    /// Whether this surface is the aperture stop.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "is_false"))]
    pub stop: bool,
}

#[cfg(feature = "serde")]
fn air() -> f64 {
    1.0
}

#[cfg(feature = "serde")]
fn is_false(b: &bool) -> bool {
    !*b
}

impl PrescriptionSpec {
    /// Checks it ([`Prescription::new`]); both aperture values given is an
    /// error.
    pub fn build(&self) -> Result<Prescription, PrescriptionError> {
        let aperture = match self.aperture {
            None => None,
            Some(a) => match (a.f_number, a.entrance_pupil_diameter) {
                (Some(_), Some(_)) => {
                    return Err(PrescriptionError {
                        surface: None,
                        field: "aperture",
                        value: None,
                        allowed: "one of f_number and entrance_pupil_diameter, not both".into(),
                    });
                }
                (Some(n), None) => Some(SystemAperture::FNumber(n)),
                (None, Some(d)) => Some(SystemAperture::EntrancePupilDiameter(d)),
                (None, None) => None,
            },
        };
        let surfaces = self
            .surfaces
            .iter()
            .map(|s| Surface {
                radius: s.radius.unwrap_or(f64::INFINITY),
                thickness: s.thickness,
                index: s.index,
                semi_diameter: s.semi_diameter,
                stop: s.stop,
            })
            .collect();
        Prescription::new(surfaces, aperture)
    }

    /// The description of a validated prescription (flat surfaces without
    /// a radius): [`PrescriptionSpec::build`] gives it back.
    pub fn of(p: &Prescription) -> PrescriptionSpec {
        PrescriptionSpec {
            aperture: p.aperture().map(|a| match a {
                SystemAperture::FNumber(n) => ApertureSpec {
                    f_number: Some(n),
                    entrance_pupil_diameter: None,
                },
                SystemAperture::EntrancePupilDiameter(d) => ApertureSpec {
                    f_number: None,
                    entrance_pupil_diameter: Some(d),
                },
            }),
            surfaces: p
                .surfaces()
                .iter()
                .map(|s| SurfaceSpec {
                    radius: s.radius.is_finite().then_some(s.radius),
                    thickness: s.thickness,
                    index: s.index,
                    semi_diameter: s.semi_diameter,
                    stop: s.stop,
                })
                .collect(),
        }
    }
}

/// The first-order data of a prescription (mm; positions as in the module
/// documentation; `±inf` where a point is at infinity, an afocal lens).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstOrder {
    /// Effective focal length `n' / Φ` (image side).
    pub efl: ExtReal,
    /// Front focal point, from the first vertex.
    pub ffd: ExtReal,
    /// Back focal point, from the last vertex.
    pub bfd: ExtReal,
    /// Front principal plane, from the first vertex.
    pub front_principal_plane: ExtReal,
    /// Back principal plane, from the last vertex.
    pub back_principal_plane: ExtReal,
    /// From the front principal plane to the back one along the light:
    /// the model's `L_H` (negative: crossed principal planes).
    pub principal_plane_separation: ExtReal,
    /// Entrance pupil (the stop imaged by the surfaces before it), from the
    /// first vertex.
    pub entrance_pupil: ExtReal,
    /// Its diameter.
    pub entrance_pupil_diameter: ExtReal,
    /// Exit pupil (the stop imaged by the surfaces from it on), from the
    /// last vertex.
    pub exit_pupil: ExtReal,
    /// Its diameter.
    pub exit_pupil_diameter: ExtReal,
    /// Working f-number for an object at infinity, `1 / (2 n' |u'|)` of the
    /// marginal ray: `f / (n' D_EP)`.
    pub f_number: ExtReal,
    /// Sum of the thicknesses from the first vertex to the last.
    pub length: f64,
}

impl FirstOrder {
    /// The eleven quantities in the order of `eca lens`'s columns: focal
    /// length, front and back focal distances, front and back principal
    /// planes, their separation, entrance pupil and its diameter, exit pupil
    /// and its diameter, f-number.
    pub fn values(&self) -> [ExtReal; 11] {
        [
            self.efl,
            self.ffd,
            self.bfd,
            self.front_principal_plane,
            self.back_principal_plane,
            self.principal_plane_separation,
            self.entrance_pupil,
            self.entrance_pupil_diameter,
            self.exit_pupil,
            self.exit_pupil_diameter,
            self.f_number,
        ]
    }
}

/// A 2 × 2 paraxial matrix `[[a, b], [c, d]]` on `(y, ω)`, in
/// double-double arithmetic (about 106 bits), so that the first-order data
/// are correctly rounded but for rare cancellations below that.
#[derive(Clone, Copy, Debug, PartialEq)]
struct M2 {
    a: Dd,
    b: Dd,
    c: Dd,
    d: Dd,
}

impl M2 {
    const I: M2 = M2 {
        a: Dd::from_f64(1.0),
        b: Dd::from_f64(0.0),
        c: Dd::from_f64(0.0),
        d: Dd::from_f64(1.0),
    };

    /// `self` after `m` (m applied first).
    fn then(self, m: M2) -> M2 {
        M2 {
            a: m.a * self.a + m.b * self.c,
            b: m.a * self.b + m.b * self.d,
            c: m.c * self.a + m.d * self.c,
            d: m.c * self.b + m.d * self.d,
        }
    }

    fn refraction(power: Dd) -> M2 {
        M2 { c: -power, ..M2::I }
    }

    fn transfer(reduced: Dd) -> M2 {
        M2 {
            b: reduced,
            ..M2::I
        }
    }
}

/// `num / den` as an extended real: `±inf` (the sign of `num`, `+inf` for
/// `0 / 0`) when `den` is 0. A zero denominator is a zero power (an afocal
/// lens, whose focal points and principal planes are at infinity) or a
/// pupil imaged to infinity.
fn ratio(num: Dd, den: Dd) -> ExtReal {
    if den.to_f64() == 0.0 {
        if num.to_f64() < 0.0 {
            ExtReal::NegInfinity
        } else {
            ExtReal::PosInfinity
        }
    } else {
        ExtReal::Finite((num / den).to_f64())
    }
}

impl Prescription {
    /// Checks the surfaces and the system aperture (the stop's
    /// semi-diameter sets the pupils without one).
    pub fn new(
        surfaces: Vec<Surface>,
        aperture: Option<SystemAperture>,
    ) -> Result<Prescription, PrescriptionError> {
        let err = |surface, field, value, allowed: &str| PrescriptionError {
            surface,
            field,
            value,
            allowed: allowed.into(),
        };
        if surfaces.len() > MAX_SURFACES {
            return Err(err(
                None,
                "surfaces",
                Some(surfaces.len() as f64),
                "at most 10000 surfaces",
            ));
        }
        if surfaces.is_empty() {
            return Err(err(
                None,
                "surfaces",
                None,
                "none given; allowed: one or more surfaces, object side first",
            ));
        }
        let last = surfaces.len() - 1;
        for (k, s) in surfaces.iter().enumerate() {
            let r = s.radius.abs();
            if !(r.is_infinite() || (RADIUS_RANGE.0..=RADIUS_RANGE.1).contains(&r)) {
                return Err(err(
                    Some(k),
                    "radius",
                    Some(s.radius),
                    "a radius of curvature with 1e-6 <= |R| <= 1e15 mm, or inf for a flat surface",
                ));
            }
            if k < last && !(s.thickness >= 0.0 && s.thickness <= MAX_LENGTH) {
                return Err(err(
                    Some(k),
                    "thickness",
                    Some(s.thickness),
                    "a distance in [0, 1e9] mm to the next surface",
                ));
            }
            if !(s.index >= INDEX_RANGE.0 && s.index <= INDEX_RANGE.1) {
                return Err(err(
                    Some(k),
                    "index",
                    Some(s.index),
                    "a refractive index from 1 to 4 (mirrors are not supported)",
                ));
            }
            if !(s.semi_diameter > 0.0 && s.semi_diameter <= MAX_LENGTH) {
                return Err(err(
                    Some(k),
                    "semi_diameter",
                    Some(s.semi_diameter),
                    "a clear semi-diameter in (0, 1e9] mm",
                ));
            }
        }
        let stops: Vec<usize> = (0..surfaces.len()).filter(|&k| surfaces[k].stop).collect();
        let stop = match stops.as_slice() {
            [k] => *k,
            [] => {
                return Err(err(
                    None,
                    "stop",
                    None,
                    "no surface is the aperture stop; allowed: exactly one surface with stop = true",
                ));
            }
            [_, k, ..] => {
                return Err(err(
                    Some(*k),
                    "stop",
                    None,
                    "a second aperture stop; allowed: exactly one surface with stop = true",
                ));
            }
        };
        match aperture {
            Some(SystemAperture::EntrancePupilDiameter(v)) if !(v > 0.0 && v <= MAX_LENGTH) => {
                return Err(err(
                    None,
                    "entrance_pupil_diameter",
                    Some(v),
                    "a diameter in (0, 1e9] mm",
                ));
            }
            Some(SystemAperture::FNumber(v)) if !(v > 0.0 && v <= 1e6) => {
                return Err(err(None, "f_number", Some(v), "an f-number in (0, 1e6]"));
            }
            _ => {}
        }
        let p = Prescription {
            surfaces,
            aperture,
            stop,
        };
        if matches!(aperture, Some(SystemAperture::FNumber(_))) && p.system().c.to_f64() == 0.0 {
            return Err(err(
                None,
                "f_number",
                None,
                "an afocal lens has no f-number; allowed: entrance_pupil_diameter",
            ));
        }
        // Extreme lengths and curvatures can overflow the matrices: refuse
        // them here, so that first-order data never hold NaN.
        if p.first_order().values().iter().any(|v| v.to_f64().is_nan()) {
            return Err(err(
                None,
                "surfaces",
                None,
                "the paraxial matrices overflow (extreme radii, thicknesses or apertures); \
                 allowed: lengths and curvatures of a real lens",
            ));
        }
        Ok(p)
    }

    /// The surfaces, object side first.
    pub fn surfaces(&self) -> &[Surface] {
        &self.surfaces
    }

    /// The system aperture, if the prescription sets one.
    pub fn aperture(&self) -> Option<SystemAperture> {
        self.aperture
    }

    /// Index of the aperture stop.
    pub fn stop(&self) -> usize {
        self.stop
    }

    /// The index before surface `k` (air before the first).
    fn index_before(&self, k: usize) -> f64 {
        if k == 0 {
            1.0
        } else {
            self.surfaces[k - 1].index
        }
    }

    /// The reduced thickness `t / n` after surface `k`.
    fn reduced_gap(&self, k: usize) -> Dd {
        let s = &self.surfaces[k];
        Dd::from_f64(s.thickness) / Dd::from_f64(s.index)
    }

    /// The power `(n' − n) / R` of surface `k`.
    fn power(&self, k: usize) -> Dd {
        let s = &self.surfaces[k];
        if s.radius.is_infinite() {
            return Dd::from_f64(0.0);
        }
        Dd::diff(s.index, self.index_before(k)) / Dd::from_f64(s.radius)
    }

    /// The matrix from just before surface `from`'s vertex to just after
    /// surface `to - 1`'s refraction, transfers between them included.
    fn span(&self, from: usize, to: usize) -> M2 {
        let mut m = M2::I;
        for k in from..to {
            if k > from {
                m = m.then(M2::transfer(self.reduced_gap(k - 1)));
            }
            m = m.then(M2::refraction(self.power(k)));
        }
        m
    }

    /// The matrix from the first vertex to the last.
    fn system(&self) -> M2 {
        self.span(0, self.surfaces.len())
    }

    /// The first-order data.
    pub fn first_order(&self) -> FirstOrder {
        let n = self.surfaces.len();
        let m = self.system();
        let one = Dd::from_f64(1.0);
        let n_in = one;
        let n_out = Dd::from_f64(self.surfaces[n - 1].index);
        let (a, c, d) = (m.a, m.c, m.d);
        let efl = ratio(-n_out, c);
        let bfd = ratio(-(a * n_out), c);
        let ffd = ratio(d * n_in, c);
        let back_pp = ratio(n_out * (one - a), c);
        let front_pp = ratio(n_in * (d - one), c);
        let length = self.surfaces[..n - 1]
            .iter()
            .fold(Dd::from_f64(0.0), |acc, s| acc.add_f64(s.thickness));
        // L_H: from the front principal plane to the back one, along the
        // light: length + s_H' − s_H.
        let separation = ratio(length * c + n_out * (one - a) - n_in * (d - one), c);
        // The stop: imaged backwards by the surfaces before it (and the gap
        // to it), forwards by the rest, its own refraction included.
        let before = match self.stop {
            0 => M2::I,
            k => self.span(0, k).then(M2::transfer(self.reduced_gap(k - 1))),
        };
        let after = self.span(self.stop, n);
        let entrance_pupil = ratio(before.b * n_in, before.a);
        let exit_pupil = ratio(-(after.b * n_out), after.d);
        // Pupil magnifications (stop over pupil): A of the part before the
        // stop, D of the part after it.
        let stop_semi = match self.aperture {
            None => Dd::from_f64(self.surfaces[self.stop].semi_diameter),
            Some(SystemAperture::EntrancePupilDiameter(dep)) => before.a.mul_f64(dep * 0.5),
            // D_EP = f / (n' N) = −1 / (C N).
            Some(SystemAperture::FNumber(nf)) => before.a / (c.mul_f64(nf).mul_f64(2.0)),
        }
        .abs();
        let entrance_pupil_diameter = ratio(stop_semi.mul_f64(2.0), before.a.abs());
        let exit_pupil_diameter = ratio(stop_semi.mul_f64(2.0), after.d.abs());
        // The marginal ray from infinity at height D_EP/2 leaves at
        // ω' = C D_EP / 2: N = 1 / (2 |ω'|).
        let f_number = if before.a.to_f64() == 0.0 {
            ExtReal::Finite(0.0)
        } else {
            ratio(before.a.abs(), (c * stop_semi).abs().mul_f64(2.0))
        };
        FirstOrder {
            efl,
            ffd,
            bfd,
            front_principal_plane: front_pp,
            back_principal_plane: back_pp,
            principal_plane_separation: separation,
            entrance_pupil,
            entrance_pupil_diameter,
            exit_pupil,
            exit_pupil_diameter,
            f_number,
            length: length.to_f64(),
        }
    }
}

/// A one-line summary, for messages.
impl fmt::Display for Prescription {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} surfaces, stop at surface {}",
            self.surfaces.len(),
            self.stop
        )
    }
}

/// What became of a ray traced through the real surfaces
/// ([`Prescription::trace_to_object`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Traced {
    /// It left the first surface into object space: a point on it and the
    /// unit direction `(dx, dz)`, toward the object (model coordinates).
    Object {
        /// The point where it left the first surface `(x, z)`.
        point: (f64, f64),
        /// Its unit direction `(dx, dz)`.
        direction: (f64, f64),
    },
    /// It met surface `k` beyond its clear semi-diameter (vignetted).
    Vignetted(usize),
    /// It missed the sphere of surface `k`.
    Missed(usize),
    /// It was totally reflected at surface `k`.
    TotalReflection(usize),
}

impl Prescription {
    /// Traces a meridional ray from image space back into object space
    /// through the real surfaces: exact intersections with the spheres
    /// (and planes), Snell's law at each, the clear semi-diameters as
    /// apertures. Model coordinates (z grows toward the object); the last
    /// surface's vertex is at `z = last_vertex`. The ray starts at `point`
    /// in the image space (behind the last surface) with direction
    /// `(dx, dz)`, `dz > 0` (toward the lens).
    ///
    /// ```
    /// use eca_core::prescription::{Prescription, Surface, Traced};
    /// let lens = Prescription::new(
    ///     vec![
    ///         Surface { radius: 50.0, thickness: 6.0, index: 1.5, semi_diameter: 10.0, stop: true },
    ///         Surface { radius: -50.0, thickness: 0.0, index: 1.0, semi_diameter: 10.0, stop: false },
    ///     ],
    ///     None,
    /// )?;
    /// // The ray along the axis goes straight through.
    /// let Traced::Object { point, direction } = lens.trace_to_object(0.0, (0.0, -10.0), (0.0, 1.0))
    /// else { panic!("traced") };
    /// assert_eq!((point.0, direction), (0.0, (0.0, 1.0)));
    /// // A ray beyond the clear aperture is vignetted.
    /// assert_eq!(lens.trace_to_object(0.0, (11.0, -10.0), (0.0, 1.0)), Traced::Vignetted(1));
    /// # Ok::<(), eca_core::prescription::PrescriptionError>(())
    /// ```
    pub fn trace_to_object(&self, last_vertex: f64, point: (f64, f64), dir: (f64, f64)) -> Traced {
        self.trace(last_vertex, point, dir, None)
    }

    /// [`Prescription::trace_to_object`], pushing onto `path` the point
    /// where the ray meets each surface it reaches (in the order met: the
    /// last surface first), for drawing it.
    pub fn trace_with_path(
        &self,
        last_vertex: f64,
        point: (f64, f64),
        dir: (f64, f64),
        path: &mut Vec<(f64, f64)>,
    ) -> Traced {
        self.trace(last_vertex, point, dir, Some(path))
    }

    fn trace(
        &self,
        last_vertex: f64,
        point: (f64, f64),
        dir: (f64, f64),
        mut path: Option<&mut Vec<(f64, f64)>>,
    ) -> Traced {
        use crate::float::Float;
        let norm = (dir.0 * dir.0 + dir.1 * dir.1).sqrt_();
        let (mut px, mut pz) = point;
        let (mut dx, mut dz) = (dir.0 / norm, dir.1 / norm);
        let n = self.surfaces.len();
        // Vertex z of each surface, from the last one up.
        let mut z = last_vertex;
        for k in (0..n).rev() {
            if k < n - 1 {
                z += self.surfaces[k].thickness;
            }
            let s = &self.surfaces[k];
            // Intersection with the surface (nearest the vertex for a
            // sphere), and its unit normal there.
            let (t, nx, nz) = if s.radius.is_infinite() {
                if dz == 0.0 {
                    return Traced::Missed(k);
                }
                ((z - pz) / dz, 0.0, 1.0)
            } else {
                let c = z - s.radius;
                let (mx, mz) = (px, pz - c);
                let b = mx * dx + mz * dz;
                let cc = mx * mx + mz * mz - s.radius * s.radius;
                let disc = b * b - cc;
                if disc < 0.0 {
                    return Traced::Missed(k);
                }
                // Both roots without cancellation.
                let q = if b >= 0.0 {
                    -b - disc.sqrt_()
                } else {
                    -b + disc.sqrt_()
                };
                let roots = [q, if q != 0.0 { cc / q } else { 0.0 }];
                let t = roots
                    .into_iter()
                    .min_by(|a, b| {
                        let za = (pz + a * dz - z).abs_();
                        let zb = (pz + b * dz - z).abs_();
                        za.partial_cmp(&zb).unwrap_or(core::cmp::Ordering::Equal)
                    })
                    .unwrap_or(q);
                let (x1, z1) = (px + t * dx, pz + t * dz);
                (t, x1 / s.radius, (z1 - c) / s.radius)
            };
            px += t * dx;
            pz += t * dz;
            if let Some(p) = path.as_deref_mut() {
                p.push((px, pz));
            }
            if px.abs_() > s.semi_diameter {
                return Traced::Vignetted(k);
            }
            // Snell's law, with the normal facing the incoming ray.
            let (nx, nz) = if nx * dx + nz * dz > 0.0 {
                (-nx, -nz)
            } else {
                (nx, nz)
            };
            let n1 = s.index;
            let n2 = if k == 0 {
                1.0
            } else {
                self.surfaces[k - 1].index
            };
            let eta = n1 / n2;
            let cosi = -(nx * dx + nz * dz);
            let k2 = 1.0 - eta * eta * (1.0 - cosi * cosi);
            if k2 < 0.0 {
                return Traced::TotalReflection(k);
            }
            let a = eta * cosi - k2.sqrt_();
            dx = eta * dx + a * nx;
            dz = eta * dz + a * nz;
            let m = (dx * dx + dz * dz).sqrt_();
            dx /= m;
            dz /= m;
        }
        Traced::Object {
            point: (px, pz),
            direction: (dx, dz),
        }
    }
}

#[cfg(test)]
mod trace_tests {
    use super::*;

    fn singlet() -> Prescription {
        Prescription::new(
            alloc::vec![
                Surface {
                    radius: 40.0,
                    thickness: 8.0,
                    index: 1.7,
                    semi_diameter: 15.0,
                    stop: true,
                },
                Surface {
                    radius: -60.0,
                    thickness: 0.0,
                    index: 1.0,
                    semi_diameter: 15.0,
                    stop: false,
                },
            ],
            None,
        )
        .unwrap()
    }

    /// One surface: Snell's law holds at the traced point (the sines of
    /// the angles to the normal in the ratio of the indices), and a ray
    /// through the centre of curvature is not deviated.
    #[test]
    fn one_surface_obeys_snell() {
        let l = singlet();
        // A ray aimed at the last surface's centre of curvature (z = 60 in
        // front of its vertex at 0) meets it along the normal: no bending
        // there; then check the first surface with Snell's law.
        let Traced::Object { point, direction } =
            l.trace_to_object(0.0, (6.0, -30.0), (-6.0, 90.0))
        else {
            panic!("traced")
        };
        // Back-propagate the object ray to the first surface's sphere and
        // check the invariant there.
        let (c1, r1) = (8.0 - 40.0, 40.0);
        let (nx, nz) = (point.0 / r1, (point.1 - c1) / r1);
        assert!((nx * nx + nz * nz - 1.0).abs() < 1e-12, "on the sphere");
        let inside = (-6.0f64, 90.0f64);
        let m = (inside.0 * inside.0 + inside.1 * inside.1).sqrt();
        let (ix, iz) = (inside.0 / m, inside.1 / m);
        let cross = |ax: f64, az: f64| ax * nz - az * nx;
        let sin_in = cross(ix, iz).abs();
        let sin_out = cross(direction.0, direction.1).abs();
        assert!((1.7 * sin_in - sin_out).abs() < 1e-12, "{sin_in} {sin_out}");
    }

    /// Small heights and angles follow the paraxial matrices: the traced
    /// ray's height error shrinks with the cube of the ray's size.
    #[test]
    fn paraxial_rays_follow_the_first_order_data() {
        let l = singlet();
        let fo = l.first_order();
        // A ray parallel to the axis in image space, traced backward,
        // crosses the axis at the front focal point, ffd from the first
        // vertex.
        let first = l.surfaces()[0].thickness;
        let mut last_err = f64::INFINITY;
        for h in [1.0, 0.1, 0.01] {
            let Traced::Object { point, direction } = l.trace_to_object(0.0, (h, -5.0), (0.0, 1.0))
            else {
                panic!("traced")
            };
            // Where it crosses the axis (model z), against z of F.
            let z_cross = point.1 - point.0 * direction.1 / direction.0;
            let z_f = first - fo.ffd.to_f64();
            let err = (z_cross - z_f).abs();
            assert!(
                err < last_err / 50.0 || err < 1e-9,
                "h = {h}: {err} after {last_err}"
            );
            last_err = err;
        }
        assert!(last_err < 1e-3);
    }
}
