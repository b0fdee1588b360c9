//! One way in: a camera description of either format, validated, built into
//! one ECA type.
//!
//! ```text
//! Description ──validate()──▶ Validated ──build(budget)──▶ AnyEca
//!  MicroLens(CameraSpec)       MicroLens(Camera)            MicroLens(Eca)
//!  Design(DesignSpec)          Design(Design)               Design(DesignEca)
//! ```
//!
//! The **routing rule** lives here and nowhere else: a micro-lens camera is
//! built by the lazy micro-lens [`Eca`] (the paper's model: straight-behind
//! pairing, no vignetting) unless it asks for another pairing rule or for
//! vignetting ([`Camera::needs_general_path`]); then, like every general
//! design, it goes through [`DesignEca`] (matrices applied in turn, one
//! camera per DMU element). The **element budget** is checked here too
//! ([`ElementBudget`]): the general path materialises every two-aperture
//! element, the micro-lens path none.
//!
//! Front ends match on the engine only where the engines really differ
//! (the Q_W-centred afocal grouping, the main-lens sweep fast path).
//!
//! ```
//! use eca_core::model::{AnyEca, Description, ElementBudget};
//! use eca_core::CameraSpec;
//!
//! let desc = Description::MicroLens(CameraSpec::table_i_focused());
//! let eca = desc.validate()?.build(ElementBudget::DEFAULT)?;
//! assert_eq!(eca.len(), 273);
//! assert!(matches!(eca, AnyEca::MicroLens(_)));
//! assert!(eca.existence().exact);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use alloc::boxed::Box;
use alloc::format;
use alloc::string::String;

use crate::Eca;
use crate::PlaneZ;
use crate::design::{Design, DesignEca, DesignSpec, Existence, Pairing};
use crate::field::Field;
use crate::lattice_eca::LatticeEca;
use crate::phase_space::{Cell as PhaseCell, cell as phase_cell};
use crate::properties::{Properties, VirtualCamera};
use crate::spec::{AfocalCentre, Camera, CameraSpec, SpecError};

/// A camera description of either format.
///
/// With the `serde` feature it serialises as the description it holds (the
/// same tree as a config file); parsing goes through a loader that checks
/// the schema and tells the formats apart (`eca-io`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize), serde(untagged))]
pub enum Description {
    /// A micro-lens camera (`[sensor]`, `[mla]`, `[main_lens]`, `[eca]`).
    MicroLens(CameraSpec),
    /// A general design (`[sensor]`, `[[relay]]`, `[dmu]`, `[[main]]`,
    /// `[eca]`).
    Design(DesignSpec),
}

impl Description {
    /// The `name` field.
    pub fn name(&self) -> &str {
        match self {
            Description::MicroLens(s) => &s.name,
            Description::Design(d) => &d.name,
        }
    }
    /// The `description` field.
    pub fn description(&self) -> &str {
        match self {
            Description::MicroLens(s) => &s.description,
            Description::Design(d) => &d.description,
        }
    }
    /// The `source` field.
    pub fn source(&self) -> &str {
        match self {
            Description::MicroLens(s) => &s.source,
            Description::Design(d) => &d.source,
        }
    }
    /// The `assumed` keys.
    pub fn assumed(&self) -> &[String] {
        match self {
            Description::MicroLens(s) => &s.assumed,
            Description::Design(d) => &d.assumed,
        }
    }

    /// The micro-lens camera, if this is one.
    pub fn as_micro_lens(&self) -> Option<&CameraSpec> {
        match self {
            Description::MicroLens(s) => Some(s),
            Description::Design(_) => None,
        }
    }

    /// The general design, if this is one.
    pub fn as_design(&self) -> Option<&DesignSpec> {
        match self {
            Description::Design(d) => Some(d),
            Description::MicroLens(_) => None,
        }
    }

    /// The general form: a micro-lens camera through
    /// [`DesignSpec::from_camera`], a design as it is.
    pub fn to_design(&self) -> DesignSpec {
        match self {
            Description::MicroLens(s) => DesignSpec::from_camera(s),
            Description::Design(d) => d.clone(),
        }
    }

    /// Sets a numeric parameter by its key (`mla.pitch`, `main.0.position`,
    /// …), as the description's own `set` does.
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), SpecError> {
        match self {
            Description::MicroLens(s) => s.set(key, value),
            Description::Design(d) => d.set(key, value),
        }
    }

    /// Validates the description and decides which engine builds its ECA
    /// (the routing rule of this module).
    pub fn validate(&self) -> Result<Validated, SpecError> {
        match self {
            Description::MicroLens(spec) => {
                let camera = spec.validate()?;
                if camera.needs_general_path() {
                    Ok(Validated::Design(DesignSpec::from_camera(spec).validate()?))
                } else {
                    Ok(Validated::MicroLens(camera))
                }
            }
            Description::Design(d) => Ok(Validated::Design(d.validate()?)),
        }
    }

    /// What a user should know about the routing of this description, if
    /// anything: an afocal micro-lens camera that asks for its sub-aperture
    /// (Q_W-centred) ECA but also for another pairing rule or vignetting is
    /// built by the general path, which groups the elements by pixel offset
    /// from the micro-image centres; under a pupil rule those cameras are
    /// centred on the entrance pupil, not on Q_W.
    pub fn routing_note(&self) -> Option<String> {
        let Description::MicroLens(spec) = self else {
            return None;
        };
        let general = spec.eca.pairing != Pairing::StraightBehind || spec.eca.vignetting;
        let afocal = spec.mla.sensor_distance == spec.mla.focal_length;
        if !(general && afocal && spec.eca.afocal_centre == AfocalCentre::Qw) || spec.uses_lattice()
        {
            return None;
        }
        let centred = if spec.eca.pairing == Pairing::StraightBehind {
            "Q_W"
        } else {
            "the entrance pupil (the image of the exit pupil)"
        };
        Some(format!(
            "with eca.pairing = \"{}\"{} the general path builds the sub-aperture cameras: one \
             per pixel offset from the micro-image centres, centred on {centred}",
            spec.eca.pairing.as_str(),
            if spec.eca.vignetting {
                " and vignetting"
            } else {
                ""
            }
        ))
    }
}

/// How many two-aperture elements a build may materialise.
///
/// The micro-lens ECA is lazy (a camera costs O(1), nothing is stored per
/// pixel) and has no limit; the general path stores one record per
/// two-aperture element (about 32 bytes each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ElementBudget {
    /// Most two-aperture elements.
    pub max_elements: u64,
}

impl ElementBudget {
    /// The default of every front end: 16 M elements (about 0.5 GB).
    pub const DEFAULT: ElementBudget = ElementBudget {
        max_elements: 16_000_000,
    };
}

impl ElementBudget {
    /// The two-aperture elements the general path materialises for
    /// `design`: pixels × elements a pixel is paired with.
    pub fn elements_of(design: &Design) -> u64 {
        let x = design.x();
        let per_pixel = match design.pairing() {
            Pairing::All => x.elements.len().max(1) as u64,
            _ => 1,
        };
        u64::from(x.pixels).saturating_mul(per_pixel)
    }

    /// Checks the general path's build of `design` against this budget; the
    /// error names `sensor.pixels` and the limit.
    pub fn check(self, design: &Design) -> Result<(), SpecError> {
        let work = Self::elements_of(design);
        if work <= self.max_elements {
            return Ok(());
        }
        Err(SpecError::TooLarge {
            parameter: "sensor.pixels",
            value: f64::from(design.x().pixels),
            size: work,
            what: "two-aperture elements through the general path",
            limit: self.max_elements,
            hint: "fewer pixels or DMU elements; micro-lens cameras under the paper's rule have \
                   no such limit",
        })
    }
}

impl Default for ElementBudget {
    fn default() -> Self {
        ElementBudget::DEFAULT
    }
}

/// A validated description of either format, with its engine decided.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one per description
pub enum Validated {
    /// A micro-lens camera that the paper's model covers: the lazy [`Eca`].
    MicroLens(Camera),
    /// A general design, or a micro-lens camera with another pairing rule
    /// or vignetting in its general form: [`DesignEca`].
    Design(Design),
}

impl Validated {
    /// The two-aperture elements the build materialises: 0 for the lazy
    /// micro-lens ECA; pixels × elements a pixel is paired with for the
    /// general path.
    pub fn materialised_elements(&self) -> u64 {
        match self {
            Validated::MicroLens(_) => 0,
            Validated::Design(d) => ElementBudget::elements_of(d),
        }
    }

    /// Checks the build against `budget`; the error names `sensor.pixels`
    /// and the limit.
    pub fn check_budget(&self, budget: ElementBudget) -> Result<(), SpecError> {
        match self {
            Validated::MicroLens(_) => Ok(()),
            Validated::Design(d) => budget.check(d),
        }
    }

    /// Builds the ECA, after checking `budget`.
    pub fn build(&self, budget: ElementBudget) -> Result<AnyEca, SpecError> {
        self.check_budget(budget)?;
        Ok(match self {
            Validated::MicroLens(c) if c.lattice().is_some() => {
                AnyEca::Lattice(LatticeEca::new(c)?)
            }
            Validated::MicroLens(c) => AnyEca::MicroLens(Eca::new(c)),
            Validated::Design(d) => AnyEca::Design(DesignEca::new(d)),
        })
    }
}

/// Why the field properties of an ECA cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum FieldError {
    /// No pixel is paired with a DMU element: there is no camera.
    NoCamera,
    /// The cameras' centres do not lie on one plane.
    NotCoplanar,
    /// A two-dimensional lattice: its field is queried per camera pair
    /// (disparity and depth), not through the section's field.
    Lattice,
}

impl core::fmt::Display for FieldError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            FieldError::NoCamera => {
                "the design has no camera: no pixel is paired with a DMU element"
            }
            FieldError::NotCoplanar => {
                "the design's cameras lie on different planes, which the field properties do \
                 not support"
            }
            FieldError::Lattice => {
                "the section field (a point (x, z) of the section) is not defined for \
                 two-dimensional lattices: their field is in 3D (`eca see`, `eca map --plane`, \
                 `eca_core::field::lattice_point`), disparity and depth between two cameras in \
                 `eca depth`"
            }
        })
    }
}

#[cfg(feature = "std")]
impl std::error::Error for FieldError {}

/// The Equivalent Camera Array of a description, whichever engine built it.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one per description
pub enum AnyEca {
    /// The lazy micro-lens ECA (the paper's model).
    MicroLens(Eca),
    /// The general path's ECA (x section).
    Design(DesignEca),
    /// A two-dimensional lattice (hexagonal, rotated or multi-focus): its
    /// cameras' x views through the common surface, the full cameras
    /// through [`AnyEca::as_lattice`].
    Lattice(LatticeEca),
}

impl AnyEca {
    /// Number of virtual cameras.
    pub fn len(&self) -> usize {
        match self {
            AnyEca::MicroLens(e) => e.len(),
            AnyEca::Design(d) => d.cameras().len(),
            AnyEca::Lattice(l) => l.len(),
        }
    }

    /// Whether there is no camera.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Camera `index` (O(1) for the micro-lens ECA).
    pub fn camera(&self, index: usize) -> Option<VirtualCamera> {
        match self {
            AnyEca::MicroLens(e) => e.camera(index),
            AnyEca::Design(d) => d.cameras().get(index).map(|c| c.camera),
            AnyEca::Lattice(l) => l.camera(index).map(|c| c.x),
        }
    }

    /// Camera `index` with the properties `props` computed and the others
    /// NaN ([`Properties`]; only the micro-lens ECA's default path skips
    /// work, the others compute the whole camera).
    pub fn camera_selected(&self, index: usize, props: Properties) -> Option<VirtualCamera> {
        match self {
            AnyEca::MicroLens(e) => e.camera_selected(index, props),
            other => other.camera(index).map(|c| c.keep(props)),
        }
    }

    /// Every camera, in index order (computed one at a time for the
    /// micro-lens ECA).
    pub fn cameras(&self) -> Box<dyn Iterator<Item = VirtualCamera> + '_> {
        match self {
            AnyEca::MicroLens(e) => Box::new(e.cameras()),
            AnyEca::Design(d) => Box::new(d.cameras().iter().map(|c| c.camera)),
            AnyEca::Lattice(l) => Box::new(l.cameras().map(|c| c.x)),
        }
    }

    /// Whether an exact ECA exists (O(1) for an exact micro-lens ECA).
    pub fn is_exact(&self) -> bool {
        match self {
            AnyEca::MicroLens(e) => e.is_exact() || e.existence().exact,
            AnyEca::Design(d) => d.existence().exact,
            AnyEca::Lattice(l) => l.existence().exact,
        }
    }

    /// Whether an exact ECA exists, and why not.
    pub fn existence(&self) -> Existence {
        match self {
            AnyEca::MicroLens(e) => e.existence(),
            AnyEca::Design(d) => d.existence().clone(),
            AnyEca::Lattice(l) => l.existence(),
        }
    }

    /// The field properties (cameras seeing a point, baselines,
    /// accuracies).
    pub fn field(&self) -> Result<Field, FieldError> {
        match self {
            AnyEca::MicroLens(e) => Ok(Field::new(e)),
            AnyEca::Design(d) => {
                let cams: alloc::vec::Vec<VirtualCamera> =
                    d.cameras().iter().map(|c| c.camera).collect();
                let dof = cams
                    .first()
                    .map(|c| c.depth_of_field)
                    .ok_or(FieldError::NoCamera)?;
                Field::from_cameras(&cams, dof).ok_or(FieldError::NotCoplanar)
            }
            AnyEca::Lattice(_) => Err(FieldError::Lattice),
        }
    }

    /// The section's planes of the camera centres and of the virtual
    /// sensors, `(P_W, Q_W)`: those of the micro-lens ECA (Table II), or of
    /// a general design's first camera (every camera of an exact ECA shares
    /// them). These are the phase-space evaluation planes `pw` and `qw`.
    /// `None` for a lattice (its sections are not element tables) and for a
    /// design without cameras.
    ///
    /// ```
    /// use eca_core::model::{Description, ElementBudget};
    /// use eca_core::{CameraSpec, PlaneZ};
    ///
    /// let eca = Description::MicroLens(CameraSpec::table_i_focused())
    ///     .validate()?
    ///     .build(ElementBudget::DEFAULT)?;
    /// let (p_w, q_w) = eca.section_planes().unwrap();
    /// assert!(matches!(p_w, PlaneZ::Finite(_)) && matches!(q_w, PlaneZ::Finite(_)));
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn section_planes(&self) -> Option<(PlaneZ, PlaneZ)> {
        match self {
            AnyEca::MicroLens(e) => Some((e.planes().p_w.z, e.planes().q_w.z)),
            AnyEca::Design(d) => d
                .cameras()
                .first()
                .map(|c| (c.camera.centre.plane(), c.camera.sensor.plane)),
            AnyEca::Lattice(_) => None,
        }
    }

    /// The phase-space cells of every two-aperture element (paper Sec. V-B,
    /// Fig. 7), camera by camera: `(camera, element within the camera,
    /// cell at z = plane)`, elements in ascending virtual pixel. With
    /// `plane = None` only the indices are produced (the cell is `None`),
    /// as when a table asks for no corner. `None` for a lattice.
    ///
    /// ```
    /// use eca_core::model::{Description, ElementBudget};
    /// use eca_core::CameraSpec;
    ///
    /// let eca = Description::MicroLens(CameraSpec::table_i_focused())
    ///     .validate()?
    ///     .build(ElementBudget::DEFAULT)?;
    /// let z = eca.section_planes().unwrap().0.finite().unwrap();
    /// let (camera, element, cell) = eca.phase_space_cells(Some(z)).unwrap().next().unwrap();
    /// assert_eq!((camera, element), (0, 0));
    /// assert!(cell.is_some());
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    #[allow(clippy::type_complexity)]
    pub fn phase_space_cells(
        &self,
        plane: Option<f64>,
    ) -> Option<Box<dyn Iterator<Item = (usize, usize, Option<PhaseCell>)> + '_>> {
        match self {
            AnyEca::MicroLens(eca) => Some(Box::new((0..eca.len()).flat_map(move |i| {
                eca.camera_elements(i).enumerate().map(move |(k, (t, v))| {
                    (
                        i,
                        k,
                        plane.and_then(|z| phase_cell(&eca.element_of(t, v), z)),
                    )
                })
            }))),
            AnyEca::Design(d) => Some(Box::new(d.cameras().iter().enumerate().flat_map(
                move |(i, cam)| {
                    d.elements()[cam.elements.0..cam.elements.1]
                        .iter()
                        .enumerate()
                        .map(move |(k, e)| {
                            (
                                i,
                                k,
                                plane.and_then(|z| phase_cell(&d.element_geometry(e), z)),
                            )
                        })
                },
            ))),
            AnyEca::Lattice(_) => None,
        }
    }

    /// The micro-lens ECA, if this is one.
    pub fn as_micro_lens(&self) -> Option<&Eca> {
        match self {
            AnyEca::MicroLens(e) => Some(e),
            _ => None,
        }
    }

    /// The general path's ECA, if this is one.
    pub fn as_design(&self) -> Option<&DesignEca> {
        match self {
            AnyEca::Design(d) => Some(d),
            _ => None,
        }
    }

    /// The two-dimensional lattice ECA, if this is one.
    pub fn as_lattice(&self) -> Option<&LatticeEca> {
        match self {
            AnyEca::Lattice(l) => Some(l),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn routing_rule() {
        let mut spec = CameraSpec::table_i_focused();
        let v = Description::MicroLens(spec.clone()).validate().unwrap();
        assert!(matches!(v, Validated::MicroLens(_)));
        assert_eq!(v.materialised_elements(), 0);
        spec.eca.vignetting = true;
        let v = Description::MicroLens(spec).validate().unwrap();
        assert!(matches!(v, Validated::Design(_)));
        assert!(v.materialised_elements() > 0);
    }

    #[test]
    fn budget_names_the_parameter_and_the_limit() {
        let mut spec = CameraSpec::table_i_focused();
        spec.eca.vignetting = true;
        let v = Description::MicroLens(spec).validate().unwrap();
        let n = v.materialised_elements();
        assert!(v.build(ElementBudget { max_elements: n }).is_ok());
        let e = v
            .build(ElementBudget {
                max_elements: n - 1,
            })
            .unwrap_err();
        let msg = alloc::string::ToString::to_string(&e);
        assert_eq!(e.parameter(), "sensor.pixels");
        assert!(msg.contains(&format!("at most {}", n - 1)), "{msg}");
    }

    #[test]
    fn both_engines_agree_on_a_micro_lens_camera() {
        let spec = CameraSpec::table_i_focused();
        let lens = Description::MicroLens(spec.clone())
            .validate()
            .unwrap()
            .build(ElementBudget::DEFAULT)
            .unwrap();
        let general = Validated::Design(DesignSpec::from_camera(&spec).validate().unwrap())
            .build(ElementBudget::DEFAULT)
            .unwrap();
        assert_eq!(lens.len(), general.len());
        let (a, b) = (lens.camera(7).unwrap(), general.camera(7).unwrap());
        assert!((a.view_direction - b.view_direction).abs() < 1e-12);
        assert_eq!(lens.cameras().count(), lens.len());
        assert!(lens.field().is_ok() && general.field().is_ok());
    }
}
