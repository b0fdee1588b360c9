//! The explorer application: a side panel of controls and a central view.
//!
//! [`ExplorerApp::ui_root`] draws one frame into any `egui::Ui`; the window
//! (eframe), the headless renderer ([`crate::headless`]) and the tests call
//! the same function, so they all draw the same thing.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use eca_core::CameraSpec;
use eca_core::design::DesignSpec;
use eca_io::config::Description;

pub use crate::derived::{Derived, Shown};
use crate::design_model::DesignModel;
use crate::model::{Model, sample_indices};
use crate::state::{LoopMode, PlaneChoice, State, View};
use crate::views;

mod animation;
mod central;
mod controls;
mod files;
mod fit;
mod parameters;
mod phase;
mod physical;
mod widgets;

use controls::plane_text;
pub use phase::snap_plane;
pub use physical::physical_text;
use widgets::{count, length, signed};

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
    /// What the lattice view drew in the last frame.
    pub lattice_frame: views::lattice::LatticeFrame,
    /// What the 3D view drew in the last frame.
    pub space_frame: views::space::SpaceFrame,
    /// The 3D view's scene and GPU segments.
    space_cache: views::space::SpaceCache,
    /// The lattice view's cells.
    lattice_cache: views::lattice::CellCache,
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
            lattice_frame: Default::default(),
            space_frame: Default::default(),
            space_cache: Default::default(),
            lattice_cache: Default::default(),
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
        self.derived.general()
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
        self.derived.model()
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
