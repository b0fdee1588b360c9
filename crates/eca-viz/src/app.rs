//! The explorer application: a side panel of controls and a central view.
//!
//! [`ExplorerApp::ui_root`] draws one frame into any `egui::Ui`; the window
//! (eframe), the headless renderer ([`crate::headless`]) and the tests call
//! the same function, so they all draw the same thing.

use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use eca_core::CameraSpec;
use eca_core::design::DesignSpec;
use eca_core::spec::{AfocalCentre, MainLensSpec};
use eca_io::config::{Description, Validated};
use egui::{Color32, RichText, SliderClamping};

use crate::design_model::DesignModel;
use crate::model::{
    AxisCurves, AxisKey, CellSet, Model, SweepCurves, SweepKey, evaluation_plane, sample_indices,
};
use crate::state::{LoopMode, PlaneChoice, State, View};
use crate::views;

/// Everything derived from the [`State`]: the last valid model, the current
/// error, and the per-view products with the keys they were computed for.
#[derive(Default)]
pub struct Derived {
    /// The model of the last valid micro-lens camera (kept while the
    /// design is invalid); `None` while a general design is shown.
    pub model: Option<Model>,
    /// The model of the last valid general design, or of a micro-lens
    /// camera that needs the general path (`eca.pairing`, `eca.vignetting`);
    /// `None` while a micro-lens camera is shown by [`Self::model`].
    pub general: Option<DesignModel>,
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
}

impl Derived {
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
                    self.general = Some(m);
                    self.model = None;
                    self.error = None;
                    self.rebuilds += 1;
                    self.design += 1;
                }
                Err(e) => self.error = Some(e),
            }
            return;
        }
        match Model::build(&state.spec, self.model.as_ref(), self.generation) {
            Ok(m) => {
                let moved_only = self
                    .model
                    .as_ref()
                    .is_some_and(|old| crate::model::only_position_differs(&old.spec, &m.spec));
                if !moved_only {
                    self.design += 1;
                }
                self.model = Some(m);
                self.general = None;
                self.error = None;
                self.rebuilds += 1;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Computes what `state.view` shows, and nothing else.
    pub fn update_view(&mut self, state: &State) {
        if let Some(g) = &self.general {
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
                View::Layout | View::Fit => {}
            }
            return;
        }
        let Some(model) = &self.model else { return };
        match state.view {
            View::Layout | View::Fit => {}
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

/// The explorer.
pub struct ExplorerApp {
    /// The saved state (persisted).
    pub state: State,
    /// The derived model.
    pub derived: Derived,
    /// Whether the phase-space pipeline is registered (a wgpu renderer exists).
    pub gpu_ready: bool,
    /// The last message of a load, save or export.
    pub status: Option<(bool, String)>,
    /// The lines of the layout view's read-out in the last frame.
    pub layout_readout: Vec<String>,
    /// The phase-space read-out under the pointer in the last frame.
    pub phase_readout: Option<String>,
    /// Messages from asynchronous work (window screenshots).
    pending: Arc<Mutex<Vec<(bool, String)>>>,
    /// The design the slider ranges are centred on (last preset or file).
    reference: CameraSpec,
    /// The general design the slider ranges are centred on.
    reference_design: Option<DesignSpec>,
    /// Rect of the central view in the last frame (for PNG export).
    view_rect: Option<egui::Rect>,
    /// A screenshot to take of the window, then close (smoke tests).
    auto: Option<AutoShot>,
    /// What the plots' ranges were last fitted to (see [`Self::plot_fit_key`]).
    plots_fitted: Option<PlotFitKey>,
    /// The file browser, while it is open.
    pub browser: Option<crate::browser::FileBrowser>,
    /// The last fit to a rays file (run on load or on "run fit", not per
    /// frame).
    pub fit: Option<views::fit::FitOutcome>,
}

/// The inputs that refit the plots' ranges when they change: the design
/// (not the main-lens position, which the animation moves), the animation
/// range (the sweep's x range) and the axis range.
type PlotFitKey = (u64, [u64; 4]);

/// A screenshot of the whole window after some frames, then close.
struct AutoShot {
    path: PathBuf,
    after: u32,
    frames: u32,
    requested: bool,
    done: Arc<std::sync::atomic::AtomicBool>,
}

impl ExplorerApp {
    /// An app with `state`; registers the GPU pipeline when `render_state`
    /// is given.
    pub fn new(state: State, render_state: Option<&eframe::egui_wgpu::RenderState>) -> Self {
        let gpu_ready = match render_state {
            Some(rs) => {
                crate::gpu::register(rs);
                true
            }
            None => false,
        };
        let mut app = ExplorerApp {
            reference: state.spec.clone(),
            reference_design: state.design.clone(),
            state,
            derived: Derived::default(),
            gpu_ready,
            status: None,
            layout_readout: Vec::new(),
            phase_readout: None,
            pending: Arc::new(Mutex::new(Vec::new())),
            view_rect: None,
            auto: None,
            plots_fitted: None,
            browser: None,
            fit: None,
        };
        app.derived.update_model(&app.state);
        app.derived.update_view(&app.state);
        app
    }

    /// The app for eframe: the state from `initial` when given (command
    /// line), else the persisted one, else the default.
    pub fn from_creation_context(cc: &eframe::CreationContext<'_>, initial: Option<State>) -> Self {
        let state = initial
            .or_else(|| {
                cc.storage
                    .and_then(|s| eframe::get_value::<State>(s, eframe::APP_KEY))
            })
            .unwrap_or_default();
        ExplorerApp::new(state, cc.wgpu_render_state.as_ref())
    }

    /// What the plots' ranges depend on: when it changes, the plots drop a
    /// range the user zoomed or panned to (or one persisted from an earlier
    /// run) and fit the new data.
    pub fn plot_fit_key(&self) -> PlotFitKey {
        let a = &self.state.animation;
        let p = &self.state.plots;
        (
            self.derived.design,
            [
                a.from.to_bits(),
                a.to.to_bits(),
                p.axis_from.to_bits(),
                p.axis_to.to_bits(),
            ],
        )
    }

    /// The rect of the central view in the last frame (below the tabs).
    pub fn view_rect(&self) -> Option<egui::Rect> {
        self.view_rect
    }

    /// The state to persist: the current one, except that an invalid design
    /// is replaced by the last valid one, so that the next run starts with
    /// a picture.
    pub fn persisted_state(&self) -> State {
        let mut s = self.state.clone();
        if self.derived.error.is_some() {
            if let Some(m) = self.model() {
                s.spec = m.spec.clone();
                s.design = None;
            } else if let Some(g) = self.general() {
                if g.from_micro_lens {
                    s.design = None;
                } else {
                    s.design = Some(g.spec.clone());
                }
            }
        }
        s
    }

    /// The current general-design model (a design, or a micro-lens camera
    /// that needs the general path), if that is what is shown.
    pub fn general(&self) -> Option<&DesignModel> {
        self.derived.general.as_ref()
    }

    /// The virtual cameras of whatever is shown (micro-lens or design):
    /// their number and camera `i`.
    pub fn camera_count(&self) -> usize {
        match (self.general(), self.model()) {
            (Some(g), _) => g.len(),
            (None, Some(m)) => m.len(),
            (None, None) => 0,
        }
    }

    /// Virtual camera `i` of whatever is shown.
    pub fn camera(&self, i: usize) -> Option<eca_core::VirtualCamera> {
        match (self.general(), self.model()) {
            (Some(g), _) => g.camera(i),
            (None, Some(m)) => m.camera(i),
            (None, None) => None,
        }
    }

    /// The current model, if any design was ever valid.
    pub fn model(&self) -> Option<&Model> {
        self.derived.model.as_ref()
    }

    /// Loads a preset by name (resetting the view settings).
    pub fn load_preset(&mut self, name: &str) {
        match eca_io::config::load_preset(name) {
            Ok((d, _)) => {
                self.set_description(d, name);
                self.status = Some((true, format!("loaded preset {name}")));
            }
            Err(e) => self.status = Some((false, e.message().to_owned())),
        }
    }

    /// Loads a TOML or JSON config file.
    pub fn load_file(&mut self, path: &Path) {
        match eca_io::config::load_file(path) {
            Ok((d, _)) => {
                self.set_description(d, "");
                self.state.config_path = path.display().to_string();
                self.status = Some((true, format!("loaded {}", path.display())));
            }
            Err(e) => self.status = Some((false, e.message().to_owned())),
        }
    }

    /// Reads a rays CSV and fits the current design's main lens to it (as
    /// `eca fit`), then shows the fit view. The result, or its error, is
    /// kept until the next fit.
    pub fn load_rays(&mut self, path: &Path) {
        self.state.rays_path = path.display().to_string();
        if self.state.is_design() {
            self.status = Some((
                false,
                "the fit to ray data is for micro-lens cameras, not general designs".into(),
            ));
            self.fit = None;
            self.state.view = View::Fit;
            return;
        }
        let outcome = views::fit::run(&self.state.spec, path);
        self.status = Some(match &outcome.result {
            Ok(_) => (true, format!("fitted {}", path.display())),
            Err(_) => (false, "the fit failed (see the Fit view)".into()),
        });
        self.fit = Some(outcome);
        self.state.view = View::Fit;
    }

    /// Shows a description of either format (a preset's or a file's).
    pub fn set_description(&mut self, d: Description, preset: &str) {
        match d {
            Description::MicroLens(spec) => self.set_design(spec, preset),
            Description::Design(d) => {
                self.reference_design = Some(d.clone());
                self.state.design = Some(d);
                self.state.preset = preset.into();
                self.state.animation.playing = false;
                self.state.reset_for_spec();
                self.derived.update_model(&self.state);
            }
        }
    }

    fn set_design(&mut self, spec: CameraSpec, preset: &str) {
        self.reference = spec.clone();
        self.state.spec = spec;
        self.state.design = None;
        self.state.preset = preset.into();
        self.state.reset_for_spec();
        self.derived.update_model(&self.state);
    }

    /// Saves the current design as TOML (or JSON for a `.json` path),
    /// through a temporary file so that no partial file is left behind.
    pub fn save_file(&mut self, path: &Path) {
        let json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let text = match (&self.state.design, json) {
            (Some(d), true) => serde_json::to_string_pretty(d).map_err(|e| e.to_string()),
            (Some(d), false) => toml::to_string(d).map_err(|e| e.to_string()),
            (None, true) => {
                serde_json::to_string_pretty(&self.state.spec).map_err(|e| e.to_string())
            }
            (None, false) => toml::to_string(&self.state.spec).map_err(|e| e.to_string()),
        };
        let result = text.and_then(|t| write_atomic(path, t.as_bytes()));
        self.status = Some(match result {
            Ok(()) => (true, format!("saved {}", path.display())),
            Err(e) => (false, format!("cannot save {}: {e}", path.display())),
        });
    }

    /// Writes the data of the current view as CSV to `stem.csv` (the plots
    /// also write `stem-sweep.csv`).
    pub fn export_csv(&mut self, stem: &str) {
        let result = crate::export::write_view_csv(self, stem);
        self.status = Some(match result {
            Ok(files) => (true, format!("wrote {}", files.join(", "))),
            Err(e) => (false, format!("CSV export failed: {e}")),
        });
    }

    /// Advances the main-lens animation by `dt` seconds.
    pub fn step_animation(&mut self, dt: f64) {
        if !self.state.animation.playing {
            return;
        }
        if self.state.is_design() {
            self.state.animation.playing = false;
            return;
        }
        let Some(m) = self.state.spec.main_lens.as_mut() else {
            self.state.animation.playing = false;
            return;
        };
        if let Some(p) = self.state.animation.step(m.position, dt) {
            m.position = p;
        }
    }

    /// Takes a screenshot of the whole window after `frames` frames, saves it
    /// to `path` and closes the window (the real-window smoke test).
    pub fn auto_screenshot(&mut self, path: PathBuf, frames: u32) {
        self.auto = Some(AutoShot {
            path,
            after: frames.max(1),
            frames: 0,
            requested: false,
            done: Arc::new(std::sync::atomic::AtomicBool::new(false)),
        });
    }

    fn run_auto_screenshot(&mut self, ctx: &egui::Context) {
        let Some(a) = self.auto.as_mut() else { return };
        a.frames += 1;
        ctx.request_repaint();
        if a.done.load(std::sync::atomic::Ordering::SeqCst) {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else if a.frames >= a.after && !a.requested {
            a.requested = true;
            let path = a.path.clone();
            let done = a.done.clone();
            ctx.request_screenshot(move |img| {
                if let Err(e) = crate::export::save_color_image(&img, None, &path) {
                    crate::cli::stderr_line(format_args!(
                        "eca-viz: cannot save the window screenshot: {e}"
                    ));
                }
                done.store(true, std::sync::atomic::Ordering::SeqCst);
            });
        }
    }

    /// Draws one frame: the side panel and the selected view.
    pub fn ui_root(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        // The figures follow the paper: dark ink on a light background.
        if ctx.theme() != egui::Theme::Light {
            ctx.set_theme(egui::Theme::Light);
        }
        self.run_auto_screenshot(&ctx);
        // Files dropped on the window.
        let dropped: Vec<PathBuf> = ui.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        if let Some(p) = dropped.first() {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            if name.is_some_and(|n| crate::browser::is_rays(&n)) {
                self.load_rays(p);
            } else {
                self.load_file(p);
            }
        }
        if let Ok(mut p) = self.pending.lock() {
            if let Some(m) = p.pop() {
                self.status = Some(m);
            }
            p.clear();
        }
        let dt = ui.input(|i| i.stable_dt) as f64;
        self.step_animation(dt);
        if self.state.animation.playing {
            ui.ctx().request_repaint();
        }

        egui::Panel::left("controls")
            .default_size(300.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        self.derived.update_model(&self.state);
        self.derived.update_view(&self.state);
        egui::CentralPanel::default().show(ui, |ui| self.central(ui));
        self.browser_window(&ctx);
    }

    fn central(&mut self, ui: &mut egui::Ui) {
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
        if let Some(e) = &self.derived.error {
            ui.colored_label(
                Color32::from_rgb(200, 30, 30),
                format!("invalid design: {e} — showing the last valid one"),
            );
        }
        if let Some(g) = self.derived.general.as_ref() {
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
        self.derived.update_view(&self.state);
        self.view_rect = Some(ui.available_rect_before_wrap());
        if self.derived.general.is_some() {
            self.central_design(ui);
            return;
        }
        let Some(model) = self.derived.model.as_ref() else {
            ui.label("no valid design yet");
            return;
        };
        match self.state.view {
            View::Layout => {
                self.layout_readout = views::layout::ui(
                    ui,
                    model,
                    &mut self.state.layout,
                    &mut self.state.selected_camera,
                );
            }
            View::PhaseSpace => {
                if let Some(Err(e)) = &self.derived.z_e {
                    ui.colored_label(Color32::from_rgb(200, 30, 30), e);
                }
                if let Some(((_, zbits), cells)) = &self.derived.cells {
                    self.phase_readout = views::phase_space::ui(
                        ui,
                        &views::phase_space::PhaseInfo::of_model(model),
                        cells,
                        self.derived.cells_serial,
                        f64::from_bits(*zbits),
                        &mut self.state.phase,
                        &mut self.state.selected_camera,
                        &mut self.derived.instances,
                        self.gpu_ready,
                    );
                }
            }
            View::Plots => {
                let key = self.plot_fit_key();
                let inp = views::plots::PlotInputs {
                    model,
                    sweep: self.derived.sweep.as_ref().map(|s| &s.1),
                    axis: self.derived.axis.as_ref().map(|a| &a.1),
                    selected: self.state.selected_camera,
                    refit: self.plots_fitted != Some(key),
                };
                views::plots::ui(ui, &inp);
                self.plots_fitted = Some(key);
            }
            View::Fit => views::fit::ui(ui, self.fit.as_ref(), &self.state.spec),
        }
    }

    /// The central view of a general design.
    fn central_design(&mut self, ui: &mut egui::Ui) {
        let Some(g) = self.derived.general.as_ref() else {
            return;
        };
        match self.state.view {
            View::Layout => {
                self.layout_readout = views::design_layout::ui(
                    ui,
                    g,
                    &mut self.state.layout,
                    &mut self.state.selected_camera,
                );
            }
            View::PhaseSpace => {
                if let Some(Err(e)) = &self.derived.z_e {
                    ui.colored_label(Color32::from_rgb(200, 30, 30), e);
                }
                if let Some(((_, zbits), cells)) = &self.derived.cells {
                    self.phase_readout = views::phase_space::ui(
                        ui,
                        &views::phase_space::PhaseInfo::of_design(g),
                        cells,
                        self.derived.cells_serial,
                        f64::from_bits(*zbits),
                        &mut self.state.phase,
                        &mut self.state.selected_camera,
                        &mut self.derived.instances,
                        self.gpu_ready,
                    );
                }
            }
            View::Plots => {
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
                let refit = self.plots_fitted != Some(self.plot_fit_key());
                views::plots::axis_only_ui(ui, self.derived.axis.as_ref().map(|a| &a.1), refit);
                self.plots_fitted = Some(self.plot_fit_key());
            }
            View::Fit => {
                ui.label(
                    "The fit to ray data (paper Sec. VI) is not available for general \
                     designs: it fits the main lens of a micro-lens camera.",
                );
            }
        }
    }

    /// The physical camera array (paper Sec. VII-A): for a chosen focal
    /// length, the sensor distance and pixel pitch of the physical camera
    /// equivalent to the selected virtual camera (or to a sample of all).
    fn physical_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Physical camera array")
            .default_open(false)
            .show(ui, |ui| {
                ui.label(
                    RichText::new(
                        "each virtual camera as a real camera of this focal length \
                         (paper Sec. VII-A)",
                    )
                    .small(),
                );
                ui.add(
                    egui::DragValue::new(&mut self.state.physical_focal_length)
                        .prefix("focal length ")
                        .suffix(" mm")
                        .speed(0.5),
                );
                let f = self.state.physical_focal_length;
                let n = self.camera_count();
                let rows: Vec<usize> = match self.state.selected_camera {
                    Some(i) if (i as usize) < n => vec![i as usize],
                    _ => sample_indices(n, 16, None),
                };
                if self.state.selected_camera.is_none() && n > rows.len() {
                    ui.label(
                        RichText::new(format!(
                            "{} of {n} cameras; select one in the layout",
                            rows.len()
                        ))
                        .small(),
                    );
                }
                egui::Grid::new("physical-cameras")
                    .striped(true)
                    .show(ui, |ui| {
                        ui.label("camera");
                        ui.label("sensor distance");
                        ui.label("pixel pitch");
                        ui.label("f-number");
                        ui.end_row();
                        for i in rows {
                            let Some(c) = self.camera(i) else { continue };
                            ui.label(format!("{i}"));
                            let (d, p, n) = physical_text(&c, f);
                            ui.label(d);
                            ui.label(p);
                            ui.label(n);
                            ui.end_row();
                        }
                    });
            });
    }

    /// The parameters of a general design: sensor distance, each relay and
    /// main optic (focal length, position, diameter), the DMU's pitch,
    /// aperture, focal length and shift, and the ECA rule; slider ranges
    /// are centred on the loaded design.
    fn design_parameters(&mut self, ui: &mut egui::Ui) {
        let Some(r) = self
            .reference_design
            .clone()
            .or_else(|| self.state.design.clone())
        else {
            return;
        };
        let Some(d) = self.state.design.as_mut() else {
            return;
        };
        egui::CollapsingHeader::new("Design")
            .default_open(true)
            .show(ui, |ui| {
                ui.label(format!(
                    "sensor: {} pixels of {}",
                    d.sensor.pixels,
                    views::fmt_len(d.sensor.pixel_pitch)
                ));
                length(
                    ui,
                    "sensor distance",
                    &mut d.sensor.distance,
                    r.sensor.distance,
                );
                for (list, optics, refs) in [
                    ("relay", &mut d.relay, &r.relay),
                    ("main", &mut d.main, &r.main),
                ] {
                    for (i, o) in optics.iter_mut().enumerate() {
                        let name = if o.name.is_empty() {
                            format!("{list} {i}")
                        } else {
                            o.name.clone()
                        };
                        let ro = refs.get(i).cloned().unwrap_or_else(|| o.clone());
                        let f = ro.focal_length.abs().max(1e-9);
                        let fr = if ro.focal_length < 0.0 {
                            (-3.0 * f)..=(-f / 3.0)
                        } else {
                            (f / 3.0)..=(3.0 * f)
                        };
                        signed(ui, &format!("{name} f"), &mut o.focal_length, fr);
                        let span = ro.position.abs().max(f).max(1.0);
                        signed(
                            ui,
                            &format!("{name} z"),
                            &mut o.position,
                            (ro.position - span)..=(ro.position + span),
                        );
                        if let (Some(dia), Some(rd)) = (o.diameter.as_mut(), ro.diameter) {
                            length(ui, &format!("{name} diameter"), dia, rd);
                        }
                    }
                }
                let m = &mut d.dmu;
                let rm = &r.dmu;
                let mut t = format!("DMU: {}", m.kind.as_str());
                if let Some(n) = m.count {
                    t.push_str(&format!(", {n} elements"));
                }
                if !m.centres.is_empty() {
                    t.push_str(&format!(", {} apertures", m.centres.len()));
                }
                ui.label(t);
                if let (Some(p), Some(rp)) = (m.pitch.as_mut(), rm.pitch) {
                    length(ui, "DMU pitch", p, rp);
                }
                if let (Some(a), Some(ra)) = (m.aperture.as_mut(), rm.aperture) {
                    length(ui, "DMU aperture", a, ra);
                }
                if let (Some(f), Some(rf)) = (m.focal_length.as_mut(), rm.focal_length) {
                    let fa = rf.abs().max(1e-9);
                    let range = if rf < 0.0 {
                        (-3.0 * fa)..=(-fa / 3.0)
                    } else {
                        (fa / 3.0)..=(3.0 * fa)
                    };
                    signed(ui, "DMU f", f, range);
                }
                let span = rm.pitch.or(rm.aperture).unwrap_or(1.0).abs().max(1e-9);
                signed(ui, "DMU shift", &mut m.shift, -span..=span);
                pairing_controls(ui, &mut d.eca.pairing, &mut d.eca.vignetting);
                if !d.source.is_empty() {
                    ui.label(RichText::new(format!("source: {}", d.source)).small());
                }
            });
    }

    fn controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("ECA explorer");
        ui.spacing_mut().slider_width = 130.0;
        // Preset picker.
        let current = if self.state.preset.is_empty() {
            "(custom)".to_owned()
        } else {
            self.state.preset.clone()
        };
        let mut pick = None;
        egui::ComboBox::from_label("preset")
            .selected_text(current)
            .show_ui(ui, |ui| {
                for name in eca_io::config::preset_names() {
                    if ui
                        .selectable_label(self.state.preset == name, name)
                        .clicked()
                    {
                        pick = Some(name);
                    }
                }
            });
        if let Some(name) = pick {
            self.load_preset(name);
        }
        if !self.state.description_text().is_empty() {
            ui.label(RichText::new(self.state.description_text()).small());
        }
        if self.state.is_design() {
            self.design_parameters(ui);
        } else {
            self.parameters(ui);
            self.animation_controls(ui);
        }
        self.phase_controls(ui);
        self.physical_controls(ui);
        egui::CollapsingHeader::new("Plots")
            .default_open(false)
            .show(ui, |ui| {
                let p = &mut self.state.plots;
                ui.add(
                    egui::DragValue::new(&mut p.axis_from)
                        .prefix("axis from ")
                        .suffix(" mm"),
                );
                ui.add(
                    egui::DragValue::new(&mut p.axis_to)
                        .prefix("axis to ")
                        .suffix(" mm"),
                );
                ui.label(RichText::new("(from the main lens' front principal plane)").small());
                ui.add(egui::Slider::new(&mut p.axis_samples, 20..=4000).text("axis samples"));
                ui.add(egui::Slider::new(&mut p.sweep_samples, 20..=2000).text("sweep samples"));
                ui.add(egui::Slider::new(&mut p.max_curves, 2..=300).text("camera curves"));
            });
        self.files(ui);
        if !self.state.is_design() {
            self.fit_controls(ui);
        }
        ui.separator();
        if let Some(e) = &self.derived.error {
            ui.colored_label(Color32::from_rgb(200, 30, 30), format!("invalid: {e}"));
        }
        if let Some((ok, msg)) = &self.status {
            let c = if *ok {
                Color32::from_rgb(30, 130, 30)
            } else {
                Color32::from_rgb(200, 30, 30)
            };
            ui.colored_label(c, msg);
        }
    }

    fn parameters(&mut self, ui: &mut egui::Ui) {
        let r = self.reference.clone();
        let s = &mut self.state.spec;
        egui::CollapsingHeader::new("Sensor")
            .default_open(true)
            .show(ui, |ui| {
                length(
                    ui,
                    "pixel pitch d_s",
                    &mut s.sensor.pixel_pitch,
                    r.sensor.pixel_pitch,
                );
                count(ui, "pixels n_s", &mut s.sensor.pixels, r.sensor.pixels);
            });
        egui::CollapsingHeader::new("Micro-lens array")
            .default_open(true)
            .show(ui, |ui| {
                length(ui, "lens pitch d_p", &mut s.mla.pitch, r.mla.pitch);
                length(
                    ui,
                    "focal length f_p",
                    &mut s.mla.focal_length,
                    r.mla.focal_length,
                );
                count(ui, "lenses n_p", &mut s.mla.lenses, r.mla.lenses);
                length(
                    ui,
                    "sensor distance b",
                    &mut s.mla.sensor_distance,
                    r.mla.sensor_distance,
                );
                let span = 5.0 * r.mla.pitch.abs().max(1e-9);
                signed(ui, "shift t_p", &mut s.mla.shift, -span..=span);
                ui.horizontal(|ui| {
                    ui.label("afocal ECA:");
                    ui.radio_value(&mut s.eca.afocal_centre, AfocalCentre::Qw, "Q_W-centred");
                    ui.radio_value(&mut s.eca.afocal_centre, AfocalCentre::Pw, "P_W-centred");
                });
                if ui.small_button("make afocal (b = f_p)").clicked() {
                    s.mla.sensor_distance = s.mla.focal_length;
                }
                pairing_controls(ui, &mut s.eca.pairing, &mut s.eca.vignetting);
            });
        egui::CollapsingHeader::new("Main lens")
            .default_open(true)
            .show(ui, |ui| {
                let mut present = s.main_lens.is_some();
                if ui.checkbox(&mut present, "main lens").changed() {
                    s.main_lens = if present {
                        r.main_lens.clone().or(Some(MainLensSpec {
                            focal_length: 80.0,
                            diameter: 40.0,
                            principal_plane_separation: 0.0,
                            position: 100.0,
                            exit_pupil_position: None,
                        }))
                    } else {
                        None
                    };
                }
                let rm = r.main_lens.clone().unwrap_or(MainLensSpec {
                    focal_length: 80.0,
                    diameter: 40.0,
                    principal_plane_separation: 0.0,
                    position: 100.0,
                    exit_pupil_position: None,
                });
                if let Some(m) = s.main_lens.as_mut() {
                    length(ui, "focal length f_H", &mut m.focal_length, rm.focal_length);
                    length(ui, "diameter", &mut m.diameter, rm.diameter);
                    let f = rm.focal_length.abs().max(1e-9);
                    signed(
                        ui,
                        "principal planes L_H",
                        &mut m.principal_plane_separation,
                        -f..=f,
                    );
                    ui.add(
                        egui::Slider::new(&mut m.position, (0.1 * f)..=(5.0 * f))
                            .text("main-lens position H_z")
                            .suffix(" mm")
                            .clamping(SliderClamping::Never),
                    );
                }
            });
    }

    fn animation_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Main-lens animation")
            .default_open(true)
            .show(ui, |ui| {
                let has_lens = self.state.spec.main_lens.is_some();
                let a = &mut self.state.animation;
                ui.horizontal(|ui| {
                    let label = if a.playing { "pause" } else { "play" };
                    if ui.add_enabled(has_lens, egui::Button::new(label)).clicked() {
                        a.playing = !a.playing;
                    }
                    egui::ComboBox::from_label("at the ends")
                        .selected_text(a.mode.label())
                        .show_ui(ui, |ui| {
                            for m in LoopMode::ALL {
                                ui.selectable_value(&mut a.mode, m, m.label());
                            }
                        });
                });
                let f = a.to.abs().max(a.from.abs()).max(1.0);
                ui.add(
                    egui::Slider::new(&mut a.speed, 0.0..=f)
                        .text("speed")
                        .suffix(" mm/s")
                        .clamping(SliderClamping::Never),
                );
                ui.horizontal(|ui| {
                    ui.add(
                        egui::DragValue::new(&mut a.from)
                            .prefix("from ")
                            .suffix(" mm")
                            .speed(0.5),
                    );
                    ui.add(
                        egui::DragValue::new(&mut a.to)
                            .prefix("to ")
                            .suffix(" mm")
                            .speed(0.5),
                    );
                });
            });
    }

    fn phase_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Evaluation plane (phase space)")
            .default_open(true)
            .show(ui, |ui| {
                let (pw, qw, extra) = if let Some(g) = self.derived.general.as_ref() {
                    (
                        g.centre_plane(),
                        g.sensor_plane(),
                        [Some(0.0), Some(g.design.sensor_z())],
                    )
                } else if let Some(model) = self.derived.model.as_ref() {
                    (
                        model.planes.p_w.z.finite(),
                        model.planes.q_w.z.finite(),
                        [
                            Some(model.front_principal_plane()),
                            Some(-model.spec.mla.sensor_distance),
                        ],
                    )
                } else {
                    return;
                };
                let (p_name, q_name) = if self.derived.general.is_some() {
                    ("DMU image", "pixel image")
                } else {
                    ("P_W", "Q_W")
                };
                let ph = &mut self.state.phase;
                ui.horizontal(|ui| {
                    ui.label("plane");
                    ui.radio_value(&mut ph.plane, PlaneChoice::Pw, p_name);
                    ui.radio_value(&mut ph.plane, PlaneChoice::Qw, q_name);
                    ui.radio_value(&mut ph.plane, PlaneChoice::Custom, "custom");
                });
                // The slider shows the plane in use; moving it snaps to P_W / Q_W.
                let mut z = match ph.plane {
                    PlaneChoice::Pw => pw.unwrap_or(ph.z),
                    PlaneChoice::Qw => qw.unwrap_or(ph.z),
                    PlaneChoice::Custom => ph.z,
                };
                let pts: Vec<f64> = [pw, qw, extra[0], extra[1]]
                    .into_iter()
                    .flatten()
                    .filter(|v| v.is_finite())
                    .collect();
                let lo = pts.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = pts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let pad = (hi - lo).abs().max(1.0) * 0.5;
                let range = (lo - pad)..=(hi + pad);
                let resp = ui.add(
                    egui::Slider::new(&mut z, range)
                        .text("evaluation plane z")
                        .suffix(" mm")
                        .clamping(SliderClamping::Never),
                );
                if resp.changed() {
                    let snap = 0.01 * (hi - lo + 2.0 * pad);
                    ph.plane = snap_plane(z, pw, qw, snap);
                    ph.z = z;
                }
                ui.checkbox(&mut ph.auto_fit, "refit on change");
                if ph.auto_fit && resp.changed() {
                    ph.zoom = 1.0;
                    ph.pan = [0.0, 0.0];
                }
                if ui.small_button("reset zoom").clicked() {
                    ph.zoom = 1.0;
                    ph.pan = [0.0, 0.0];
                }
            });
    }

    fn files(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Files")
            .default_open(true)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    let l = ui.label("config");
                    ui.text_edit_singleline(&mut self.state.config_path)
                        .labelled_by(l.id);
                });
                ui.horizontal(|ui| {
                    if ui.button("browse…").clicked() {
                        let p = PathBuf::from(self.state.config_path.clone());
                        self.browser = Some(crate::browser::FileBrowser::open(&p));
                    }
                    if ui.button("load").clicked() {
                        let p = PathBuf::from(self.state.config_path.clone());
                        self.load_file(&p);
                    }
                    if ui.button("save").clicked() {
                        let p = PathBuf::from(self.state.config_path.clone());
                        self.save_file(&p);
                    }
                });
                ui.label(RichText::new("or drop a .toml / .json file on the window").small());
                ui.horizontal(|ui| {
                    let l = ui.label("export");
                    ui.text_edit_singleline(&mut self.state.export_path)
                        .labelled_by(l.id);
                });
                ui.horizontal(|ui| {
                    if ui.button("export PNG").clicked() {
                        self.export_png(ui.ctx());
                    }
                    if ui.button("export CSV").clicked() {
                        let stem = self.state.export_path.clone();
                        self.export_csv(&stem);
                    }
                });
            });
    }

    fn fit_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Fit to ray data")
            .default_open(true)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    let l = ui.label("rays");
                    ui.text_edit_singleline(&mut self.state.rays_path)
                        .labelled_by(l.id);
                });
                ui.horizontal(|ui| {
                    if ui.button("browse rays…").clicked() {
                        let p = PathBuf::from(self.state.rays_path.clone());
                        self.browser = Some(crate::browser::FileBrowser::open_for(
                            &p,
                            crate::browser::Kind::Rays,
                        ));
                    }
                    if ui.button("run fit").clicked() {
                        let p = PathBuf::from(self.state.rays_path.clone());
                        self.load_rays(&p);
                    }
                });
                ui.label(
                    RichText::new(
                        "fits the main lens of this (afocal) design to a rays CSV, \
                         as `eca fit`; or drop a .csv file on the window",
                    )
                    .small(),
                );
            });
    }

    /// The file browser's window: a picked file is loaded (and its path put
    /// in the path field, for a later save); a picked rays file is fitted.
    fn browser_window(&mut self, ctx: &egui::Context) {
        let Some(b) = self.browser.as_mut() else {
            return;
        };
        match b.show(ctx) {
            crate::browser::Action::None => {}
            crate::browser::Action::Close => self.browser = None,
            crate::browser::Action::Pick(p) => {
                let kind = b.kind;
                self.browser = None;
                match kind {
                    crate::browser::Kind::Config => self.load_file(&p),
                    crate::browser::Kind::Rays => self.load_rays(&p),
                }
            }
        }
    }

    /// Asks the integration for a screenshot and saves the view's part of
    /// it as `stem.png` when it arrives.
    pub fn export_png(&mut self, ctx: &egui::Context) {
        let path = PathBuf::from(format!("{}.png", self.state.export_path));
        let ppp = ctx.pixels_per_point();
        let rect = self.view_rect.map(|r| r * ppp);
        let pending = self.pending.clone();
        ctx.request_screenshot(move |img| {
            let msg = crate::export::save_color_image(&img, rect, &path)
                .map(|()| (true, format!("wrote {}", path.display())))
                .unwrap_or_else(|e| (false, format!("PNG export failed: {e}")));
            if let Ok(mut p) = pending.lock() {
                p.push(msg);
            }
        });
        self.status = Some((true, "taking a screenshot…".into()));
    }
}

/// The pairing rule (a combo box) and the vignetting switch: any rule but
/// straight-behind, or vignetting, takes a micro-lens camera through the
/// general path.
fn pairing_controls(ui: &mut egui::Ui, pairing: &mut eca_core::design::Pairing, vig: &mut bool) {
    use eca_core::design::Pairing;
    ui.horizontal(|ui| {
        egui::ComboBox::from_label("pairing")
            .selected_text(pairing.as_str())
            .show_ui(ui, |ui| {
                for p in [
                    Pairing::StraightBehind,
                    Pairing::MicroImageCentre,
                    Pairing::PupilProjection,
                    Pairing::All,
                ] {
                    ui.selectable_value(pairing, p, p.as_str());
                }
            });
        ui.checkbox(vig, "vignetting");
    });
}

/// The physical camera of focal length `f` equivalent to `c`, as three
/// texts: sensor distance, pixel pitch, f-number ("at infinity" and "not
/// realisable" said as such).
pub fn physical_text(c: &eca_core::VirtualCamera, f: f64) -> (String, String, String) {
    let ext = |v: eca_core::ExtReal| match v {
        eca_core::ExtReal::Finite(x) => views::fmt_len(x),
        _ => "at infinity".into(),
    };
    match c.physical(f) {
        None => (
            "none: centre at infinity or bad focal length".into(),
            String::new(),
            String::new(),
        ),
        Some(p) => {
            let mut d = ext(p.sensor_distance);
            if !p.realisable {
                d = format!("{d} (not realisable)");
            }
            (d, ext(p.pixel_pitch), views::fmt_num(p.f_number))
        }
    }
}

fn plane_text(p: eca_core::eca::PlaneInfo) -> String {
    match p.z {
        eca_core::PlaneZ::Finite(z) => format!("{} ({})", views::fmt_len(z), p.class_str()),
        eca_core::PlaneZ::Infinity => "at ∞".into(),
    }
}

/// The plane choice for a slider value `z`: P_W or Q_W when within `snap`.
pub fn snap_plane(z: f64, pw: Option<f64>, qw: Option<f64>, snap: f64) -> PlaneChoice {
    let near = |p: Option<f64>| p.is_some_and(|p| (z - p).abs() <= snap);
    if near(pw) {
        PlaneChoice::Pw
    } else if near(qw) {
        PlaneChoice::Qw
    } else {
        PlaneChoice::Custom
    }
}

/// A positive length: logarithmic slider over two decades around the
/// reference value, and a numeric field that takes any value.
fn length(ui: &mut egui::Ui, label: &str, v: &mut f64, reference: f64) {
    let r = if reference.is_finite() && reference > 0.0 {
        reference
    } else {
        1.0
    };
    ui.add(
        egui::Slider::new(v, (r / 20.0)..=(r * 20.0))
            .logarithmic(true)
            .text(label)
            .suffix(" mm")
            .clamping(SliderClamping::Never),
    );
}

fn signed(ui: &mut egui::Ui, label: &str, v: &mut f64, range: RangeInclusive<f64>) {
    ui.add(
        egui::Slider::new(v, range)
            .text(label)
            .suffix(" mm")
            .clamping(SliderClamping::Never),
    );
}

fn count(ui: &mut egui::Ui, label: &str, v: &mut i64, reference: i64) {
    let hi = (reference.max(1) * 4).max(16);
    ui.add(
        egui::Slider::new(v, 1..=hi)
            .logarithmic(true)
            .text(label)
            .clamping(SliderClamping::Never),
    );
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| e.to_string())?;
    std::io::Write::write_all(&mut tmp, bytes).map_err(|e| e.to_string())?;
    tmp.persist(path).map_err(|e| e.to_string())?;
    Ok(())
}

impl eframe::App for ExplorerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.ui_root(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.persisted_state());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapping() {
        assert_eq!(
            snap_plane(99.5, Some(100.0), Some(300.0), 1.0),
            PlaneChoice::Pw
        );
        assert_eq!(
            snap_plane(299.5, Some(100.0), None, 1.0),
            PlaneChoice::Custom
        );
        assert_eq!(
            snap_plane(299.5, Some(100.0), Some(300.0), 1.0),
            PlaneChoice::Qw
        );
    }

    #[test]
    fn physical_cameras_say_at_infinity_and_not_realisable() {
        let app = ExplorerApp::new(State::default(), None);
        let c = app.camera(136).expect("camera 136");
        let (eca_core::Position::Finite { z, .. }, Some(zs)) = (c.centre, c.sensor.plane.finite())
        else {
            panic!("finite centre and sensor")
        };
        let d = (zs - z).abs();
        // f = D: the sensor is at infinity.
        let (text, pitch, _) = physical_text(&c, d);
        assert!(text.starts_with("at infinity"), "{text}");
        assert!(pitch.starts_with("at infinity"), "{pitch}");
        // f > D: a virtual image, no real sensor.
        let (text, _, _) = physical_text(&c, 2.0 * d);
        assert!(text.ends_with("(not realisable)"), "{text}");
        // f < D: a real sensor behind the lens.
        let (text, _, _) = physical_text(&c, 0.5 * d);
        assert!(!text.contains("not") && text.ends_with("mm"), "{text}");
        assert!(physical_text(&c, 0.0).0.starts_with("none"));
    }

    #[test]
    fn a_micro_lens_camera_with_another_pairing_takes_the_general_path() {
        let mut state = State::default();
        state.spec.eca.vignetting = true;
        let app = ExplorerApp::new(state, None);
        let g = app.general().expect("the general path");
        assert!(g.from_micro_lens && app.model().is_none());
        assert!(app.camera_count() > 0);
        // Back to the paper's rule: the micro-lens model again.
        let mut app = app;
        app.state.spec.eca.vignetting = false;
        app.derived.update_model(&app.state);
        assert!(app.general().is_none());
        assert_eq!(app.model().map(|m| m.len()), Some(273));
    }

    #[test]
    fn an_invalid_design_keeps_the_last_model() {
        let mut app = ExplorerApp::new(State::default(), None);
        assert!(app.model().is_some());
        app.state.spec.mla.lenses = 0;
        app.derived.update_model(&app.state);
        assert!(
            app.derived
                .error
                .as_deref()
                .is_some_and(|e| e.contains("mla.lenses"))
        );
        assert_eq!(app.model().map(|m| m.len()), Some(273));
        app.state.spec.mla.lenses = 273;
        app.derived.update_model(&app.state);
        assert!(app.derived.error.is_none());
    }

    #[test]
    fn the_animation_moves_the_main_lens_and_reuses_the_model() {
        let mut app = ExplorerApp::new(State::default(), None);
        app.state.animation.playing = true;
        let before = app.state.spec.main_lens.as_ref().map(|m| m.position);
        app.step_animation(0.1);
        app.derived.update_model(&app.state);
        let after = app.model().and_then(|m| m.main_lens_position());
        assert_ne!(before, after);
        assert_eq!(app.derived.rebuilds, 2);
    }
}
