//! Everything the explorer derives from its [`State`]: the model of the
//! last valid description and the products of the visible view, each with
//! the key it was computed for. No egui here: unit-testable on its own.

use eca_core::CameraSpec;
use eca_core::design::DesignSpec;
use eca_io::config::{Description, Validated};

use crate::design_model::DesignModel;
use crate::model::{
    AxisCurves, AxisKey, CellSet, Model, SweepCurves, SweepKey, evaluation_plane, sample_indices,
};
use crate::state::{State, View};
use crate::views;

/// Everything derived from the [`State`]: the last valid model, the current
/// error, and the per-view products with the keys they were computed for.
#[derive(Default)]
pub struct Derived {
    /// The model of the last valid description (kept while the current one
    /// is invalid), whichever engine built it.
    pub shown: Option<Shown>,
    /// Why the current design is invalid, if it is.
    pub error: Option<String>,
    attempted: Option<(CameraSpec, Option<DesignSpec>)>,
    generation: u64,
    /// Phase-space cells and the key `(generation, z_e bits)` they are for.
    pub cells: Option<((u64, u64), CellSet)>,
    /// Serial of `cells` (for the instance cache).
    pub cells_serial: u64,
    /// The evaluation plane, or why there is none.
    pub z_e: Option<Result<f64, String>>,
    /// Curves against the main-lens position.
    pub sweep: Option<(SweepKey, SweepCurves)>,
    /// Curves along the axis.
    pub axis: Option<(AxisKey, AxisCurves)>,
    /// GPU instances of the phase-space view.
    pub instances: views::phase_space::InstanceCache,
    /// How many times the model was rebuilt (for tests and the benchmark).
    pub rebuilds: u64,
    /// Increases when the design changes in more than the main-lens
    /// position (the plots then refit their ranges to the new data).
    pub design: u64,
    /// The section of the two-dimensional ECA chosen in the lattice view
    /// (`state.lattice.section`), as a model of its own, keyed by the main
    /// model's generation and the section; the layout and phase-space
    /// views draw it instead of the x section.
    section: Option<((u64, eca_core::lattice_eca::Section), Model)>,
}

/// The derived model of a valid description: the micro-lens ECA of the
/// paper's model (with its main-lens sweeps), or the general path's (a
/// design, or a micro-lens camera with another pairing rule or vignetting),
/// as the core's routing rule decides.
#[allow(clippy::large_enum_variant)] // one per explorer
pub enum Shown {
    /// A micro-lens camera under the paper's model.
    MicroLens(Model),
    /// A general design, or a micro-lens camera on the general path.
    Design(DesignModel),
}

impl Derived {
    /// The micro-lens model, when one is shown.
    pub fn model(&self) -> Option<&Model> {
        match &self.shown {
            Some(Shown::MicroLens(m)) => Some(m),
            _ => None,
        }
    }

    /// The model the layout and phase-space views draw: the chosen section
    /// of the two-dimensional ECA when there is one, else the micro-lens
    /// model.
    pub fn section_or_model(&self) -> Option<&Model> {
        match &self.section {
            Some((_, m)) => Some(m),
            None => self.model(),
        }
    }

    /// Brings the section model up to date with `state.lattice.section`.
    fn update_section(&mut self, state: &State) {
        let key = match (self.model(), state.lattice.section) {
            (Some(m), Some(s)) if m.lattice.is_some() => Some((m.generation, s)),
            _ => None,
        };
        let Some(key) = key else {
            self.section = None;
            return;
        };
        if self.section.as_ref().map(|s| s.0) == Some(key) {
            return;
        }
        // Its own generation, from the same sequence, keys its cells.
        self.generation += 1;
        let generation = self.generation;
        let previous = self.section.take().map(|(_, m)| m);
        self.section = self
            .model()
            .and_then(|m| m.section(key.1, previous.as_ref()))
            .map(|mut m| {
                m.generation = generation;
                (key, m)
            });
    }

    /// The general-path model, when one is shown.
    pub fn general(&self) -> Option<&DesignModel> {
        match &self.shown {
            Some(Shown::Design(g)) => Some(g),
            _ => None,
        }
    }

    /// Brings the model up to date with `state.spec` / `state.design` (only
    /// when they changed). A general design, or a micro-lens camera whose
    /// ECA needs the general path, builds a [`DesignModel`].
    pub fn update_model(&mut self, state: &State) {
        let key = (state.spec.clone(), state.design.clone());
        if self.attempted.as_ref() == Some(&key) {
            return;
        }
        self.attempted = Some(key);
        self.generation += 1;
        // The core's routing rule decides which engine builds the ECA.
        let general = match &state.design {
            Some(d) => Some((d.clone(), false)),
            None => match Description::MicroLens(state.spec.clone()).validate() {
                Ok(Validated::Design(_)) => Some((DesignSpec::from_camera(&state.spec), true)),
                _ => None,
            },
        };
        if let Some((d, from_micro_lens)) = general {
            match DesignModel::build(&d, from_micro_lens, self.generation) {
                Ok(m) => {
                    self.shown = Some(Shown::Design(m));
                    self.error = None;
                    self.rebuilds += 1;
                    self.design += 1;
                }
                Err(e) => self.error = Some(e),
            }
            return;
        }
        match Model::build(&state.spec, self.model(), self.generation) {
            Ok(m) => {
                let moved_only = self
                    .model()
                    .is_some_and(|old| crate::model::only_position_differs(&old.spec, &m.spec));
                if !moved_only {
                    self.design += 1;
                }
                self.shown = Some(Shown::MicroLens(m));
                self.error = None;
                self.rebuilds += 1;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Computes what `state.view` shows, and nothing else.
    pub fn update_view(&mut self, state: &State) {
        if matches!(state.view, View::Layout | View::PhaseSpace) {
            self.update_section(state);
        }
        if let Some(Shown::Design(g)) = &self.shown {
            match state.view {
                View::PhaseSpace => {
                    let z = g.evaluation_plane(state.phase.plane, state.phase.z);
                    if let Ok(z) = z {
                        let key = (g.generation, z.to_bits());
                        if self.cells.as_ref().map(|c| c.0) != Some(key) {
                            self.cells = Some((key, g.cells(z)));
                            self.cells_serial += 1;
                        }
                    }
                    self.z_e = Some(z);
                }
                View::Plots => {
                    let zf = g
                        .design
                        .main()
                        .last()
                        .map_or(0.0, |o| o.lens.exit_plane_z());
                    let key = AxisKey {
                        generation: g.generation,
                        from: zf + state.plots.axis_from,
                        to: zf + state.plots.axis_to,
                        samples: state.plots.axis_samples,
                    };
                    if self.axis.as_ref().map(|a| a.0) != Some(key) {
                        let curves = match &g.field {
                            Some(f) => AxisCurves::from_field(f, &key),
                            None => AxisCurves::default(),
                        };
                        self.axis = Some((key, curves));
                    }
                }
                View::Layout | View::Fit | View::Lattice | View::Space => {}
            }
            return;
        }
        let Some(Shown::MicroLens(main)) = &self.shown else {
            return;
        };
        let model = match (&self.section, state.view) {
            (Some((_, m)), View::PhaseSpace) => m,
            _ => main,
        };
        match state.view {
            View::Layout | View::Fit | View::Lattice | View::Space => {}
            View::PhaseSpace => {
                let z = evaluation_plane(model, state.phase.plane, state.phase.z);
                if let Ok(z) = z {
                    let key = (model.generation, z.to_bits());
                    if self.cells.as_ref().map(|c| c.0) != Some(key) {
                        self.cells = Some((key, CellSet::compute(model, z)));
                        self.cells_serial += 1;
                    }
                }
                self.z_e = Some(z);
            }
            View::Plots => {
                let cams = sample_indices(
                    model.len(),
                    state.plots.max_curves,
                    state.selected_camera.map(|i| i as usize),
                );
                let key = SweepKey::new(
                    model,
                    state.animation.from,
                    state.animation.to,
                    state.plots.sweep_samples,
                    cams,
                );
                if self.sweep.as_ref().map(|s| &s.0) != Some(&key) {
                    let curves = SweepCurves::compute(model, &key);
                    self.sweep = Some((key, curves));
                }
                let zf = model.front_principal_plane();
                let samples = if state.animation.playing {
                    state.plots.axis_samples.min(300)
                } else {
                    state.plots.axis_samples
                };
                let key = AxisKey {
                    generation: model.generation,
                    from: zf + state.plots.axis_from,
                    to: zf + state.plots.axis_to,
                    samples,
                };
                if self.axis.as_ref().map(|a| a.0) != Some(key) {
                    self.axis = Some((key, AxisCurves::compute(model, &key)));
                }
            }
        }
    }
}
