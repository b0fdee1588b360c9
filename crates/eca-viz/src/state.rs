//! The saved state of the explorer: everything the user chose, and nothing
//! derived from it. It is plain serde data (`#[serde(default)]` everywhere,
//! so a state saved by an older build still loads) and is persisted between
//! runs by eframe.

use eca_core::CameraSpec;
use eca_core::design::DesignSpec;
use serde::{Deserialize, Serialize};

/// Which view the central panel shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum View {
    /// The optical layout of the camera and its ECA (paper Fig. 6).
    #[default]
    Layout,
    /// The phase space of the two-aperture elements (paper Fig. 7).
    PhaseSpace,
    /// The property plots (paper Figs. 8–12).
    Plots,
    /// Measured against fitted properties of a rays file (paper Figs. 15
    /// and 16).
    Fit,
    /// The micro-lens lattice seen from the front (x–y): cells, lens types,
    /// the pixels and micro-image of a lens.
    Lattice,
    /// The camera and its ECA in object space, in three dimensions.
    Space,
}

impl View {
    /// Every view, in tab order.
    pub const ALL: [View; 6] = [
        View::Layout,
        View::PhaseSpace,
        View::Plots,
        View::Fit,
        View::Lattice,
        View::Space,
    ];

    /// The name used on the command line (`--view`).
    pub fn as_str(self) -> &'static str {
        match self {
            View::Layout => "layout",
            View::PhaseSpace => "phase-space",
            View::Plots => "plots",
            View::Fit => "fit",
            View::Lattice => "lattice",
            View::Space => "3d",
        }
    }

    /// The title shown on the tab.
    pub fn title(self) -> &'static str {
        match self {
            View::Layout => "Layout",
            View::PhaseSpace => "Phase space",
            View::Plots => "Plots",
            View::Fit => "Fit",
            View::Lattice => "Lattice",
            View::Space => "3D",
        }
    }

    /// Parses a `--view` name.
    pub fn parse(name: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.as_str() == name)
    }
}

/// What the main-lens animation does at the end of its range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum LoopMode {
    /// Back and forth between the ends.
    #[default]
    PingPong,
    /// Jump back to the start.
    Loop,
    /// Stop at the end.
    Once,
}

impl LoopMode {
    /// Every mode.
    pub const ALL: [LoopMode; 3] = [LoopMode::PingPong, LoopMode::Loop, LoopMode::Once];

    /// Name shown in the panel.
    pub fn label(self) -> &'static str {
        match self {
            LoopMode::PingPong => "ping-pong",
            LoopMode::Loop => "loop",
            LoopMode::Once => "once",
        }
    }
}

/// The main-lens animation: `main_lens.position` (`H_z`) sweeps a range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Animation {
    /// Whether the main lens is moving.
    pub playing: bool,
    /// Speed (mm of `H_z` per second).
    pub speed: f64,
    /// Start of the range (mm).
    pub from: f64,
    /// End of the range (mm).
    pub to: f64,
    /// What happens at the ends.
    pub mode: LoopMode,
    /// Current direction (true: toward `to`).
    pub forward: bool,
}

impl Default for Animation {
    fn default() -> Self {
        Animation::for_focal_length(80.0)
    }
}

impl Animation {
    /// A range that brackets the interesting positions of a main lens of
    /// focal length `f` (both Table II columns): `[0.6 f, 2.5 f]`.
    pub fn for_focal_length(f: f64) -> Animation {
        let f = if f.is_finite() && f > 0.0 { f } else { 80.0 };
        Animation {
            playing: false,
            speed: 0.25 * f,
            from: 0.6 * f,
            to: 2.5 * f,
            mode: LoopMode::PingPong,
            forward: true,
        }
    }

    /// Advances `position` by `dt` seconds; returns the new position, or
    /// `None` when the range is unusable (not finite or empty), which stops
    /// the animation.
    pub fn step(&mut self, position: f64, dt: f64) -> Option<f64> {
        let (lo, hi) = (self.from.min(self.to), self.from.max(self.to));
        if !(lo.is_finite() && hi.is_finite() && hi > lo && self.speed.is_finite()) {
            self.playing = false;
            return None;
        }
        let dt = if dt.is_finite() {
            dt.clamp(0.0, 0.25)
        } else {
            0.0
        };
        let dir = if self.forward { 1.0 } else { -1.0 };
        let mut p = position.clamp(lo, hi) + dir * self.speed.abs() * dt;
        match self.mode {
            LoopMode::PingPong => {
                if p > hi {
                    p = hi - (p - hi).min(hi - lo);
                    self.forward = false;
                } else if p < lo {
                    p = lo + (lo - p).min(hi - lo);
                    self.forward = true;
                }
            }
            LoopMode::Loop => {
                if p > hi {
                    p = lo;
                } else if p < lo {
                    p = hi;
                }
            }
            LoopMode::Once => {
                if p >= hi || p <= lo {
                    p = p.clamp(lo, hi);
                    self.playing = false;
                }
            }
        }
        Some(p)
    }
}

/// Which plane the phase space is evaluated at.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlaneChoice {
    /// The micro-lens image plane P_W (follows the main lens).
    #[default]
    Pw,
    /// The pixel image plane Q_W (follows the main lens).
    Qw,
    /// A fixed `z` (mm).
    Custom,
}

/// Settings of the phase-space view.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PhaseSettings {
    /// Which plane.
    pub plane: PlaneChoice,
    /// The evaluation plane's `z` when [`PlaneChoice::Custom`] (mm).
    pub z: f64,
    /// Zoom factor around the fitted view (1 = all cells).
    pub zoom: f64,
    /// Centre of the view as a fraction of the fitted extent (pan).
    pub pan: [f64; 2],
    /// Whether the view refits to the cells when the model changes.
    pub auto_fit: bool,
}

impl Default for PhaseSettings {
    fn default() -> Self {
        PhaseSettings {
            plane: PlaneChoice::Pw,
            z: 500.0,
            zoom: 1.0,
            pan: [0.0, 0.0],
            auto_fit: true,
        }
    }
}

/// The window of the lattice view onto the sensor plane, seen from the
/// front (object side): x to the right, y up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LatticeSettings {
    /// `(x, y)` at the centre of the view (mm).
    pub centre: [f64; 2],
    /// Screen points per mm.
    pub scale: f64,
    /// Whether the view still has to be fitted to the sensor.
    pub needs_fit: bool,
    /// Whether to draw the micro-images (the exit pupil seen through each
    /// lens).
    pub show_micro_images: bool,
    /// The camera of the two-dimensional ECA picked in the lattice and 3D
    /// views (per lens: the lens's index; sub-aperture: the offset's).
    pub selected: Option<u64>,
    /// The row or column of the two-dimensional ECA that the layout and
    /// phase-space views show (chosen in the lattice view); `None`: its x
    /// section.
    pub section: Option<eca_core::lattice_eca::Section>,
    /// The step `[m, n]` of the cut the lattice view offers (lattice
    /// vectors `m a₁ + n a₂`).
    #[serde(default = "default_cut_step")]
    pub cut_step: [i64; 2],
    /// A magnification applied once, by the next fit (`--zoom`).
    #[serde(skip)]
    pub fit_zoom: Option<f64>,
}

fn default_cut_step() -> [i64; 2] {
    [1, 1]
}

impl Default for LatticeSettings {
    fn default() -> Self {
        LatticeSettings {
            centre: [0.0, 0.0],
            scale: 1.0,
            needs_fit: true,
            show_micro_images: true,
            selected: None,
            section: None,
            cut_step: default_cut_step(),
            fit_zoom: None,
        }
    }
}

/// The pose and contents of the 3D view. The camera orbits `target`; `z`
/// (the optical axis) is drawn compressed by `z_scale`, because the axis
/// spans metres where the sensor spans millimetres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SpaceSettings {
    /// Rotation about the vertical screen axis, +x (degrees; 0 looks along
    /// −y at the side of the camera, z to the right and x up; −90 looks
    /// along +z from behind the sensor).
    pub yaw: f64,
    /// Elevation (degrees, −89..89).
    pub pitch: f64,
    /// Distance from the target (mm, in the drawn, z-compressed space).
    pub distance: f64,
    /// The point orbited (mm, model coordinates).
    pub target: [f64; 3],
    /// Orthographic instead of perspective projection.
    pub orthographic: bool,
    /// Vertical field of view of the perspective projection (degrees).
    pub fov: f64,
    /// Drawn length of one mm along z, relative to x and y (0 < z_scale ≤ 1;
    /// fitted to the scene).
    pub z_scale: f64,
    /// How far the frusta reach in front of the main lens (mm; 0: 15 %
    /// beyond the chosen point when it is shown and in front of the lens,
    /// else twelve focal lengths of the main lens).
    pub depth: f64,
    /// A point in object space (mm) and whether to show who sees it.
    pub point: [f64; 3],
    /// Whether to show the chosen point and the cameras that see it.
    pub show_point: bool,
    /// Whether to draw the depth-of-field slabs.
    pub show_dof: bool,
    /// Whether the view still has to be fitted to the scene.
    pub needs_fit: bool,
    /// A magnification applied once, by the next fit (`--zoom`).
    #[serde(skip)]
    pub fit_zoom: Option<f64>,
}

impl Default for SpaceSettings {
    fn default() -> Self {
        SpaceSettings {
            yaw: 35.0,
            pitch: 20.0,
            distance: 1.0,
            target: [0.0, 0.0, 0.0],
            orthographic: false,
            fov: 40.0,
            z_scale: 1.0,
            depth: 0.0,
            point: [0.0, 0.0, 1000.0],
            show_point: true,
            show_dof: true,
            needs_fit: true,
            fit_zoom: None,
        }
    }
}

/// The camera of the layout view: a window onto the `(z, x)` plane.
/// Scales are independent in z and x because the optical axis spans metres
/// while the sensor spans millimetres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LayoutSettings {
    /// `z` at the centre of the view (mm).
    pub centre_z: f64,
    /// `x` at the centre of the view (mm).
    pub centre_x: f64,
    /// Screen points per mm along z.
    pub scale_z: f64,
    /// Screen points per mm along x.
    pub scale_x: f64,
    /// Whether the view still has to be fitted to the scene.
    pub needs_fit: bool,
    /// Whether to draw the fields of view.
    pub show_fov: bool,
    /// Whether to draw the depth-of-field band.
    pub show_dof: bool,
    /// Whether to draw the selected camera's chief rays through a
    /// prescription main lens (real rays).
    pub show_real_rays: bool,
}

impl Default for LayoutSettings {
    fn default() -> Self {
        LayoutSettings {
            centre_z: 0.0,
            centre_x: 0.0,
            scale_z: 1.0,
            scale_x: 1.0,
            needs_fit: true,
            show_fov: true,
            show_dof: true,
            show_real_rays: true,
        }
    }
}

/// Settings of the property plots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlotSettings {
    /// Near end of the on-axis range (mm from the front principal plane).
    pub axis_from: f64,
    /// Far end of the on-axis range (mm from the front principal plane).
    pub axis_to: f64,
    /// Samples of the main-lens sweep.
    pub sweep_samples: usize,
    /// Samples along the axis.
    pub axis_samples: usize,
    /// Most camera curves drawn per plot (evenly spaced, ends included).
    pub max_curves: usize,
}

impl Default for PlotSettings {
    fn default() -> Self {
        PlotSettings {
            axis_from: 1.0,
            axis_to: 1000.0,
            sweep_samples: 240,
            axis_samples: 600,
            max_curves: 24,
        }
    }
}

/// Everything the user chose; persisted across runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct State {
    /// The current design (possibly invalid: the panel then shows why).
    pub spec: CameraSpec,
    /// The preset the design started from (empty for a file or custom).
    pub preset: String,
    /// The view shown.
    pub view: View,
    /// The main-lens animation.
    pub animation: Animation,
    /// Phase-space settings.
    pub phase: PhaseSettings,
    /// Layout-view camera and toggles.
    pub layout: LayoutSettings,
    /// Lattice-view window and the picked 2D camera.
    pub lattice: LatticeSettings,
    /// 3D-view pose and contents.
    pub space: SpaceSettings,
    /// Plot settings.
    pub plots: PlotSettings,
    /// The path in the load/save field.
    pub config_path: String,
    /// The path in the export field (without extension).
    pub export_path: String,
    /// The path in the rays field (a rays CSV to fit the design to).
    pub rays_path: String,
    /// The highlighted virtual camera.
    pub selected_camera: Option<u32>,
    /// A general design (paper Sec. IV-A, Fig. 3: relay, DMU, main optics).
    /// When present it is the current description and `spec` is only the
    /// last micro-lens camera (kept for switching back); absent in states
    /// saved by older builds, which hold a micro-lens camera.
    pub design: Option<DesignSpec>,
    /// Focal length of the physical camera array panel (paper Sec. VII-A),
    /// mm.
    pub physical_focal_length: f64,
}

impl Default for State {
    fn default() -> Self {
        State {
            spec: CameraSpec::table_i_focused(),
            preset: "bishop-focused".into(),
            view: View::Layout,
            animation: Animation::default(),
            phase: PhaseSettings::default(),
            layout: LayoutSettings::default(),
            lattice: LatticeSettings::default(),
            space: SpaceSettings::default(),
            plots: PlotSettings::default(),
            config_path: "camera.toml".into(),
            export_path: "eca-view".into(),
            rays_path: "rays.csv".into(),
            selected_camera: None,
            design: None,
            physical_focal_length: 50.0,
        }
    }
}

impl State {
    /// A state for `spec` loaded from `preset` (empty for a file): the
    /// animation range and view settings are reset to suit the camera.
    pub fn for_spec(spec: CameraSpec, preset: &str) -> State {
        let mut s = State {
            spec,
            preset: preset.into(),
            ..State::default()
        };
        s.reset_for_spec();
        s
    }

    /// A state for the general design `design` loaded from `preset` (empty
    /// for a file).
    pub fn for_design(design: DesignSpec, preset: &str) -> State {
        let mut s = State {
            design: Some(design),
            preset: preset.into(),
            ..State::default()
        };
        s.reset_for_spec();
        s
    }

    /// A state for a description of either format.
    pub fn for_description(d: eca_io::config::Description, preset: &str) -> State {
        match d {
            eca_io::config::Description::MicroLens(spec) => State::for_spec(spec, preset),
            eca_io::config::Description::Design(d) => State::for_design(d, preset),
        }
    }

    /// Whether the current description is a general design.
    pub fn is_design(&self) -> bool {
        self.design.is_some()
    }

    /// The description's one-line text.
    pub fn description_text(&self) -> &str {
        match &self.design {
            Some(d) => &d.description,
            None => &self.spec.description,
        }
    }

    /// Resets the settings that depend on the camera's scale (animation
    /// range, plot range, layout fit) after a new design was loaded.
    pub fn reset_for_spec(&mut self) {
        let f = match &self.design {
            Some(d) => d.main.first().map(|m| m.focal_length.abs()).unwrap_or(80.0),
            // The validated lens: a prescription's focal length is derived.
            None => self
                .spec
                .validate()
                .ok()
                .and_then(|c| c.main_lens().map(|m| m.focal_length))
                .unwrap_or(80.0),
        };
        self.animation = Animation::for_focal_length(f);
        if let Some(m) = self
            .spec
            .main_lens
            .as_ref()
            .filter(|_| self.design.is_none())
        {
            // Keep the current position inside the range.
            if m.position.is_finite() {
                self.animation.from = self.animation.from.min(m.position);
                self.animation.to = self.animation.to.max(m.position);
            }
        }
        let f = if f.is_finite() && f > 0.0 { f } else { 80.0 };
        self.plots.axis_from = 0.01 * f;
        self.plots.axis_to = 12.0 * f;
        self.layout.needs_fit = true;
        self.lattice.needs_fit = true;
        self.lattice.selected = None;
        self.lattice.section = None;
        self.space.needs_fit = true;
        self.space.point = [0.0, 0.0, 12.0 * f];
        self.phase.zoom = 1.0;
        self.phase.pan = [0.0, 0.0];
        self.selected_camera = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ping_pong_turns_at_the_ends() {
        let mut a = Animation {
            playing: true,
            speed: 10.0,
            from: 0.0,
            to: 5.0,
            mode: LoopMode::PingPong,
            forward: true,
        };
        let p = a.step(4.0, 0.2).unwrap();
        assert!((p - 5.0).abs() < 1e-12 || p < 5.0);
        let p = a.step(p, 0.2).unwrap();
        assert!(!a.forward && p < 5.0);
        let mut once = Animation {
            mode: LoopMode::Once,
            ..a.clone()
        };
        once.forward = true;
        assert_eq!(once.step(4.9, 0.2), Some(5.0));
        assert!(!once.playing);
    }

    #[test]
    fn bad_ranges_stop_the_animation() {
        let mut a = Animation {
            playing: true,
            from: f64::NAN,
            ..Animation::default()
        };
        assert_eq!(a.step(1.0, 0.1), None);
        assert!(!a.playing);
    }

    #[test]
    fn state_round_trips_and_tolerates_missing_fields() {
        let s = State::default();
        let text = toml::to_string(&s).unwrap();
        let back: State = toml::from_str(&text).unwrap();
        assert_eq!(back, s);
        let partial: State = toml::from_str("view = \"Plots\"").unwrap();
        assert_eq!(partial.view, View::Plots);
        assert_eq!(partial.spec, CameraSpec::table_i_focused());
        assert!(partial.design.is_none());
    }

    #[test]
    fn a_design_state_round_trips_and_old_states_still_load() {
        for name in [
            "camera-array",
            "programmable-aperture",
            "external-lens-array",
            "kaleidocamera",
        ] {
            let (d, _) = eca_io::config::load_preset(name).unwrap();
            let s = State::for_description(d, name);
            assert!(s.is_design(), "{name}");
            let text = serde_json::to_string(&s).unwrap();
            let back: State = serde_json::from_str(&text).unwrap();
            assert_eq!(back, s, "{name}");
        }
        // A state persisted before designs existed (no `design` key).
        let mut old = serde_json::to_value(State::default()).unwrap();
        old.as_object_mut().unwrap().remove("design");
        old.as_object_mut().unwrap().remove("physical_focal_length");
        let back: State = serde_json::from_value(old).unwrap();
        assert_eq!(back, State::default());
    }
}
