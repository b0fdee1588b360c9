//! The derived model of a general design (paper Sec. IV-A, Fig. 3): a
//! sensor, relay optics, a directional multiplexing unit (lens or pinhole
//! array, apertures, light-pipe copies) and main optics, reduced to its ECA
//! by [`DesignEca`] — and of a micro-lens camera whose ECA needs that path
//! (another pairing rule, or vignetting).
//!
//! Kept apart from [`crate::model::Model`], which is the fast micro-lens
//! path with main-lens sweeps: a design has no single main-lens position to
//! sweep, so the views that need one say so instead.

use eca_core::design::{Design, DesignCamera, DesignEca, DesignSpec, Matching};
use eca_core::field::Field;
use eca_core::{DepthOfField, PlaneZ, Position, VirtualCamera};

use crate::model::{CellSet, MAX_CACHED_CAMERAS, MAX_CELLS};

/// The ECA of one valid general design, with what the views need.
#[derive(Clone, Debug)]
pub struct DesignModel {
    /// The description this model was built from (for a micro-lens camera:
    /// its general form, [`DesignSpec::from_camera`]).
    pub spec: DesignSpec,
    /// The validated design.
    pub design: Design,
    /// Its Equivalent Camera Array.
    pub eca: DesignEca,
    /// The virtual cameras (the same struct as the micro-lens ECA's).
    pub cameras: Vec<VirtualCamera>,
    /// The field model, when [`Field::from_cameras`] could build one (and
    /// there are at most [`MAX_CACHED_CAMERAS`] cameras).
    pub field: Option<Field>,
    /// The depth of field of the central camera, if there is one.
    pub dof: Option<DepthOfField>,
    /// Cameras of the y section of a two-dimensional design (the views
    /// show the x section), if it has one.
    pub y_cameras: Option<usize>,
    /// Whether this is a micro-lens camera taken through the general path
    /// (`eca.pairing` or `eca.vignetting` set).
    pub from_micro_lens: bool,
    /// Increases with every rebuild; caches key on it.
    pub generation: u64,
}

impl DesignModel {
    /// Validates `spec` and builds its ECA, cameras and field; the error is
    /// the one-line validation message.
    pub fn build(
        spec: &DesignSpec,
        from_micro_lens: bool,
        generation: u64,
    ) -> Result<DesignModel, String> {
        let design = spec.validate().map_err(|e| e.to_string())?;
        // The general path materialises every two-aperture element: the
        // core's budget, the same as the command line's.
        eca_core::ElementBudget::DEFAULT
            .check(&design)
            .map_err(|e| e.to_string())?;
        let eca = DesignEca::new(&design);
        let cameras: Vec<VirtualCamera> = eca.cameras().iter().map(|c| c.camera).collect();
        let dof = cameras.get(cameras.len() / 2).map(|c| c.depth_of_field);
        let field = match (cameras.first(), cameras.len() <= MAX_CACHED_CAMERAS) {
            (Some(c), true) => Field::from_cameras(&cameras, c.depth_of_field),
            _ => None,
        };
        let y_cameras = DesignEca::new_y(&design).map(|e| e.cameras().len());
        Ok(DesignModel {
            y_cameras,
            spec: spec.clone(),
            design,
            eca,
            cameras,
            field,
            dof,
            from_micro_lens,
            generation,
        })
    }

    /// Number of virtual cameras.
    pub fn len(&self) -> usize {
        self.cameras.len()
    }

    /// Whether the design has no virtual camera (every pixel unpaired).
    pub fn is_empty(&self) -> bool {
        self.cameras.is_empty()
    }

    /// Camera `i`.
    pub fn camera(&self, i: usize) -> Option<VirtualCamera> {
        self.cameras.get(i).copied()
    }

    /// What the general path adds to camera `i`.
    pub fn design_camera(&self, i: usize) -> Option<&DesignCamera> {
        self.eca.cameras().get(i)
    }

    /// The warning to show when no exact ECA exists: the core's reason.
    pub fn existence_warning(&self) -> Option<String> {
        let e = self.eca.existence();
        if e.exact {
            None
        } else if e.issue.is_none() {
            Some("no exact ECA exists for this design".into())
        } else {
            Some(format!("no exact ECA: {}", e.reason()))
        }
    }

    /// The f-number matching check (Sec. IV-C), when the design has a pupil.
    pub fn matching(&self) -> Option<Matching> {
        self.eca.matching()
    }

    /// One line about the f-number matching, when there is a check.
    pub fn matching_text(&self) -> Option<String> {
        self.matching().map(|m| {
            format!(
                "f-number matching: micro-image {} / pitch {} = {:.3} ({})",
                crate::views::fmt_len(m.micro_image),
                crate::views::fmt_len(m.micro_image_pitch),
                m.ratio,
                m.status()
            )
        })
    }

    /// The name of relay optic `i` (`list = "relay"`) or main optic `i`, or
    /// empty.
    pub fn optic_name(&self, list: &str, i: usize) -> &str {
        let v = if list == "relay" {
            &self.spec.relay
        } else {
            &self.spec.main
        };
        v.get(i).map_or("", |o| o.name.as_str())
    }

    /// The camera in the middle of the array (the reference of the planes).
    fn middle(&self) -> Option<&VirtualCamera> {
        self.cameras.get(self.cameras.len() / 2)
    }

    /// z of the middle camera's centre (the DMU image plane, the design's
    /// analogue of P_W), when finite.
    pub fn centre_plane(&self) -> Option<f64> {
        match self.middle()?.centre {
            Position::Finite { z, .. } => Some(z),
            Position::AtInfinity { .. } => None,
        }
    }

    /// z of the middle camera's virtual sensor (the pixel image plane, the
    /// analogue of Q_W), when finite.
    pub fn sensor_plane(&self) -> Option<f64> {
        match self.middle()?.sensor.plane {
            PlaneZ::Finite(z) => Some(z),
            PlaneZ::Infinity => None,
        }
    }

    /// The phase-space cells of every two-aperture element at the plane
    /// `z_e` (through [`DesignEca::element_geometry`]); beyond
    /// [`MAX_CELLS`] elements only the per-camera outlines.
    pub fn cells(&self, z_e: f64) -> CellSet {
        let elements = self.eca.elements();
        let per_camera = elements.len() > MAX_CELLS;
        let stride = self.len().div_ceil(MAX_CELLS).max(1);
        let mut out = CellSet::empty(per_camera, stride);
        for (i, dc) in self.eca.cameras().iter().enumerate().step_by(stride) {
            let (a, b) = dc.elements;
            if a >= b || b > elements.len() {
                continue;
            }
            if !per_camera {
                for (k, e) in elements[a..b].iter().enumerate() {
                    let g = self.eca.element_geometry(e);
                    // A design's elements need not run in order: the box
                    // covers every cell, not only the outline.
                    if let Some(c) = out.add_cell(i, k, &g, z_e) {
                        out.grow(&c);
                    }
                }
            }
            let first = self.eca.element_geometry(&elements[a]);
            let last = self.eca.element_geometry(&elements[b - 1]);
            out.add_outline(i, &first, &last, z_e);
        }
        out.finish()
    }

    /// Where the phase space is evaluated: the DMU image plane
    /// ([`PlaneChoice::Pw`](crate::state::PlaneChoice)), the pixel image
    /// plane (`Qw`) of the middle camera, or the custom `z`.
    pub fn evaluation_plane(
        &self,
        choice: crate::state::PlaneChoice,
        custom: f64,
    ) -> Result<f64, String> {
        use crate::state::PlaneChoice;
        let (name, z) = match choice {
            PlaneChoice::Pw => ("the DMU image plane", self.centre_plane()),
            PlaneChoice::Qw => ("the pixel image plane", self.sensor_plane()),
            PlaneChoice::Custom => ("the custom plane", custom.is_finite().then_some(custom)),
        };
        z.ok_or_else(|| format!("{name} is at infinity: choose another plane"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn preset(name: &str) -> DesignModel {
        let (d, _) = eca_io::config::load_preset(name).unwrap();
        let spec = d.to_design();
        DesignModel::build(&spec, false, 1).unwrap()
    }

    #[test]
    fn the_fig_3_presets_build() {
        for name in [
            "camera-array",
            "programmable-aperture",
            "external-lens-array",
            "kaleidocamera",
        ] {
            let m = preset(name);
            assert!(!m.is_empty(), "{name}");
            let z = m
                .evaluation_plane(crate::state::PlaneChoice::Pw, 0.0)
                .or_else(|_| m.evaluation_plane(crate::state::PlaneChoice::Custom, 100.0))
                .unwrap();
            let cs = m.cells(z);
            assert_eq!(cs.cells.len(), m.eca.elements().len(), "{name}");
            assert_eq!(cs.outlines.len(), m.len(), "{name}");
        }
        let k = preset("kaleidocamera");
        assert_eq!((k.len(), k.y_cameras), (3, Some(3)));
    }

    #[test]
    fn huge_general_designs_are_refused_with_a_message() {
        let mut c = eca_core::CameraSpec::table_i_focused();
        c.sensor.pixels = 1 << 26;
        c.mla.lenses = 1 << 22;
        let spec = DesignSpec::from_camera(&c);
        let e = DesignModel::build(&spec, true, 1).unwrap_err();
        assert!(e.contains("at most"), "{e}");
    }

    #[test]
    fn a_micro_lens_camera_matches_its_general_form() {
        let spec = DesignSpec::from_camera(&eca_core::CameraSpec::table_i_focused());
        let m = DesignModel::build(&spec, true, 1).unwrap();
        assert_eq!(m.len(), 273);
        assert!(m.existence_warning().is_none());
        assert!(m.field.is_some());
    }
}
