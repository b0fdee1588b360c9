//! The central view: what `state.view` selects, for either engine.

use egui::{Color32, RichText};

use super::*;

/// The section the layout and phase-space views draw, if any.
fn scene_section(d: &crate::derived::Derived) -> Option<&crate::model::SectionInfo> {
    d.section_or_model().and_then(|m| m.section.as_ref())
}

/// The two-dimensional cameras of a section, in order (cloned: the views
/// borrow the model while the pick is written back).
fn section_indices(si: Option<&crate::model::SectionInfo>) -> Option<Vec<u64>> {
    si.map(|si| si.indices.clone())
}

/// The position in a section (cameras `indices`) of the lattice view's
/// camera `selected`.
fn section_position(indices: &[u64], selected: Option<u64>) -> Option<u32> {
    let k = selected?;
    u32::try_from(indices.iter().position(|&i| i == k)?).ok()
}

/// Why the lattice view has nothing to show.
const NO_LATTICE: &str = "This camera is a section (one row of lenses over one row of pixels) \
     or a separable rectangular grid (its x section is in the other views). Give it a \
     two-dimensional lattice to see the lattice and its two-dimensional ECA: mla.lattice = \
     \"hexagonal\", mla.rows, mla.rotation or lens types (with sensor.pixels_y and \
     mla.lenses_y); the preset bishop-focused-2d is the Table I camera in two dimensions.";

impl ExplorerApp {
    pub(super) fn central(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            for v in View::ALL {
                if ui
                    .selectable_label(self.state.view == v, v.title())
                    .clicked()
                {
                    self.state.view = v;
                }
            }
            ui.separator();
            if let Some(g) = self.general() {
                let y = g
                    .y_cameras
                    .map(|n| format!(" (x section; {n} along y)"))
                    .unwrap_or_default();
                ui.add(
                    egui::Label::new(format!(
                        "{} · {} DMU · {} pairing{} · {} cameras{y}",
                        if g.from_micro_lens {
                            "micro-lens camera (general path)"
                        } else {
                            "general design"
                        },
                        g.design.dmu_kind().as_str(),
                        g.design.pairing().as_str(),
                        if g.design.vignetting() {
                            ", vignetting"
                        } else {
                            ""
                        },
                        g.len()
                    ))
                    .truncate(),
                );
            } else if let Some(m) = self.model() {
                let pl = m.planes;
                // Truncated, so that a narrow window does not widen the view.
                ui.add(
                    egui::Label::new(format!(
                        "{} · {} · P_W {} · Q_W {} · DOF {}",
                        pl.configuration.as_str(),
                        m.eca.kind().as_str(),
                        plane_text(pl.p_w),
                        plane_text(pl.q_w),
                        m.dof.status.as_str()
                    ))
                    .truncate(),
                );
            }
        });
        // Before the labels below, which name what the view shows.
        self.derived.update_view(&self.state);
        if let Some(e) = &self.derived.error {
            ui.colored_label(
                Color32::from_rgb(200, 30, 30),
                format!("invalid design: {e} — showing the last valid one"),
            );
        }
        let section = self
            .derived
            .section_or_model()
            .and_then(|m| m.section.as_ref().map(|si| (si.clone(), m.len())));
        if let Some((si, n)) = section
            .as_ref()
            .filter(|_| matches!(self.state.view, View::Layout | View::PhaseSpace))
        {
            ui.colored_label(
                Color32::from_rgb(0, 110, 140),
                format!(
                    "section: {} of the lattice ECA · {n} cameras seen along {}{} · chosen in the \
                     Lattice view",
                    si.section.label(),
                    si.seen_along(),
                    if si.type_count > 1 {
                        format!(" · planes and DOF of lens type 0 of {}", si.type_count)
                    } else {
                        String::new()
                    }
                ),
            );
        } else if let Some(m) = self.model()
            && let Some((l, t)) = m.eca.camera_spec().lattice()
            && !matches!(self.state.view, View::Lattice | View::Space)
        {
            ui.colored_label(
                Color32::from_rgb(170, 100, 0),
                format!(
                    "{} lattice ({} × {} lenses, {} lens type(s)): the Layout, Phase space and \
                     Plots views show its x section (lens type 0; pick a camera in the Lattice \
                     view for its row or column); the Lattice and 3D views, and `eca cameras`, \
                     its two-dimensional cameras",
                    l.kind().as_str(),
                    l.lenses().0,
                    l.lenses().1,
                    t.len()
                ),
            );
        }
        if let Some(g) = self.derived.general() {
            if let Some(w) = g.existence_warning() {
                ui.colored_label(Color32::from_rgb(190, 40, 0), format!("warning: {w}"));
            }
            if let (Some(t), Some(m)) = (g.matching_text(), g.matching()) {
                let c = if m.status() == "matched" {
                    Color32::from_rgb(30, 130, 30)
                } else {
                    Color32::from_rgb(170, 100, 0)
                };
                ui.colored_label(c, t);
            }
        }
        self.view_rect = Some(ui.available_rect_before_wrap());
        let scene: &dyn views::layout::Scene = match &self.derived.shown {
            Some(Shown::MicroLens(m)) => self.derived.section_or_model().unwrap_or(m),
            Some(Shown::Design(g)) => g,
            None => {
                ui.label("no valid design yet");
                return;
            }
        };
        match self.state.view {
            View::Layout => {
                // A section's pick is the lattice view's (a camera of the
                // two-dimensional ECA), at its position in the section.
                let indices = section_indices(scene_section(&self.derived));
                let mut pick = match &indices {
                    Some(ix) => section_position(ix, self.state.lattice.selected),
                    None => self.state.selected_camera,
                };
                let before = pick;
                self.layout_readout =
                    views::layout::ui(ui, scene, &mut self.state.layout, &mut pick);
                self.take_pick(indices.as_deref(), before, pick);
            }
            View::PhaseSpace => self.phase_space(ui),
            View::Lattice => match self.model().and_then(|m| m.lattice.clone()) {
                Some(l) => {
                    let before = self.state.lattice.section;
                    self.lattice_frame = views::lattice::ui(
                        ui,
                        &l,
                        &mut self.state.lattice,
                        &mut self.lattice_cache,
                    );
                    if self.state.lattice.section != before {
                        self.section_chosen();
                    }
                }
                None => match self.model().and_then(|m| m.lattice_error.clone()) {
                    Some(e) => {
                        ui.colored_label(
                            Color32::from_rgb(170, 100, 0),
                            format!("no two-dimensional ECA: {e}"),
                        );
                    }
                    None => {
                        ui.label(NO_LATTICE);
                    }
                },
            },
            View::Space => self.space(ui),
            View::Plots => self.plots(ui),
            View::Fit => match self.derived.shown {
                Some(Shown::MicroLens(_)) => {
                    views::fit::ui(ui, self.fit.as_ref(), &self.state.spec);
                }
                _ => {
                    ui.label(
                        "The fit to ray data (paper Sec. VI) is not available for general \
                         designs: it fits the main lens of a micro-lens camera.",
                    );
                }
            },
        }
    }

    /// A section was chosen (or cleared) in the lattice view: the section
    /// views fit it.
    pub(crate) fn section_chosen(&mut self) {
        self.state.layout.needs_fit = true;
        self.state.phase.zoom = 1.0;
        self.state.phase.pan = [0.0, 0.0];
    }

    /// After a section view ran with `pick` (a position in the section whose
    /// cameras are `indices`, or an x-section index without a section):
    /// a changed pick becomes the lattice view's camera, or the x section's.
    fn take_pick(&mut self, indices: Option<&[u64]>, before: Option<u32>, pick: Option<u32>) {
        match indices {
            Some(ix) if pick != before => {
                self.state.lattice.selected = pick.and_then(|p| ix.get(p as usize).copied());
            }
            Some(_) => {}
            None => self.state.selected_camera = pick,
        }
    }

    /// The 3D view of the micro-lens model.
    fn space(&mut self, ui: &mut egui::Ui) {
        let Some(Shown::MicroLens(model)) = &self.derived.shown else {
            ui.label(
                "The 3D view draws micro-lens cameras (the paper's model and the \
                 two-dimensional lattices); general designs are shown in section by the \
                 Layout view.",
            );
            return;
        };
        // The 3D view of a two-dimensional camera picks the lattice view's
        // camera (a section view's pick is one of those too); of a section
        // camera, the x section's.
        let mut selected = match model.lattice {
            Some(_) => self.state.lattice.selected,
            None => self.state.selected_camera.map(u64::from),
        };
        self.space_frame = views::space::ui(
            ui,
            model,
            &mut self.state.space,
            &mut selected,
            self.state.lattice.section,
            self.state.animation.playing,
            &mut self.space_cache,
            self.gpu_ready,
        );
        match model.lattice {
            Some(_) => self.state.lattice.selected = selected,
            None => self.state.selected_camera = selected.and_then(|k| u32::try_from(k).ok()),
        }
    }

    /// The phase-space view of either engine's cells.
    fn phase_space(&mut self, ui: &mut egui::Ui) {
        let info = match &self.derived.shown {
            Some(Shown::MicroLens(m)) => views::phase_space::PhaseInfo::of_model(
                self.derived.section_or_model().unwrap_or(m),
            ),
            Some(Shown::Design(g)) => views::phase_space::PhaseInfo::of_design(g),
            None => return,
        };
        if let Some(Err(e)) = &self.derived.z_e {
            ui.colored_label(Color32::from_rgb(200, 30, 30), e);
        }
        let indices = section_indices(scene_section(&self.derived));
        let mut pick = match &indices {
            Some(ix) => section_position(ix, self.state.lattice.selected),
            None => self.state.selected_camera,
        };
        let before = pick;
        if let Some(((_, zbits), cells)) = &self.derived.cells {
            self.phase_readout = views::phase_space::ui(
                ui,
                &info,
                cells,
                self.derived.cells_serial,
                f64::from_bits(*zbits),
                &mut self.state.phase,
                &mut pick,
                &mut self.derived.instances,
                self.gpu_ready,
            );
        }
        self.take_pick(indices.as_deref(), before, pick);
    }

    /// The plots: against the main-lens position and along the axis for the
    /// micro-lens model; along the axis only for the general path.
    fn plots(&mut self, ui: &mut egui::Ui) {
        let key = self.plot_fit_key();
        let refit = self.plots_fitted != Some(key);
        match &self.derived.shown {
            Some(Shown::MicroLens(model)) => {
                let inp = views::plots::PlotInputs {
                    model,
                    sweep: self.derived.sweep.as_ref().map(|s| &s.1),
                    axis: self.derived.axis.as_ref().map(|a| &a.1),
                    selected: self.state.selected_camera,
                    refit,
                };
                views::plots::ui(ui, &inp);
            }
            Some(Shown::Design(_)) => {
                ui.label(
                    RichText::new(
                        "Properties against the main-lens position (Figs. 8–10) are not \
                         available for general designs (nor for micro-lens cameras on the \
                         general path: eca.pairing, eca.vignetting): the sweeps follow the \
                         paper's micro-lens model. Shown: the field along the optical axis \
                         (Figs. 11–12).",
                    )
                    .color(Color32::from_rgb(120, 70, 0)),
                );
                views::plots::axis_only_ui(ui, self.derived.axis.as_ref().map(|a| &a.1), refit);
            }
            None => return,
        }
        self.plots_fitted = Some(key);
    }
}
