//! egui_kittest tests of the explorer: logic tests that drive the widgets
//! by their labels (no GPU), and snapshots of each view for the Table I
//! presets, rendered by egui-wgpu on the software adapter.
//!
//! Refresh the snapshots with `UPDATE_SNAPSHOTS=1 cargo test -p eca-viz
//! --test ui` (on lavapipe: `WGPU_BACKEND=vulkan
//! VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json`) and look
//! at them before committing.

use eca_viz::{ExplorerApp, State, View};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;

fn logic_harness(state: State) -> Harness<'static, ExplorerApp> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())))
}

fn slider<'a>(h: &'a Harness<'_, ExplorerApp>, label: &'a str) -> egui_kittest::Node<'a> {
    h.get_by_role_and_label(Role::Slider, label)
}

#[test]
fn moving_the_main_lens_slider_updates_the_model() {
    let mut h = logic_harness(State::default());
    h.run();
    let before = h.state().model().map(|m| m.planes.p_w.z.to_f64());
    slider(&h, "main-lens position H_z").set_value_accesskit(130.0);
    h.run();
    let m = h.state().model().expect("a model");
    assert_eq!(m.main_lens_position(), Some(130.0));
    assert_ne!(Some(m.planes.p_w.z.to_f64()), before);
    // Only the main lens moved: the model was rebuilt from the sensor side.
    assert_eq!(h.state().derived.rebuilds, 2);
}

#[test]
fn an_invalid_value_shows_its_error_and_keeps_the_picture() {
    let mut h = logic_harness(State::default());
    h.run();
    slider(&h, "sensor distance b").set_value_accesskit(-1.0);
    h.run();
    let app = h.state();
    let err = app.derived.error.clone().expect("an error");
    assert!(err.contains("mla.sensor_distance"), "{err}");
    assert_eq!(app.model().map(|m| m.len()), Some(273));
    assert!(
        h.query_by_label_contains("invalid design: mla.sensor_distance")
            .is_some()
    );
}

#[test]
fn play_animates_the_main_lens() {
    let mut h = logic_harness(State::default());
    h.run();
    h.get_by_label("play").click();
    h.run_steps(6);
    let app = h.state();
    assert!(app.state.animation.playing);
    let pos = app
        .model()
        .and_then(|m| m.main_lens_position())
        .expect("a main lens");
    assert_ne!(pos, 100.0);
    h.get_by_label("pause").click();
    h.run_steps(2);
    assert!(!h.state().state.animation.playing);
}

#[test]
fn preset_picker_and_view_tabs() {
    let mut h = logic_harness(State::default());
    h.run();
    h.get_by_role_and_label(Role::ComboBox, "preset").click();
    h.run();
    h.get_by_label("bishop-afocal").click();
    h.run();
    assert_eq!(h.state().state.preset, "bishop-afocal");
    assert_eq!(h.state().model().map(|m| m.len()), Some(15));
    h.get_by_label("Phase space").click();
    h.run();
    assert_eq!(h.state().state.view, View::PhaseSpace);
    let cells = h.state().derived.cells.as_ref().map(|c| c.1.cells.len());
    assert_eq!(cells, Some(4095));
    // Both afocal ECAs: centred on P_W, one camera per micro-lens.
    h.get_by_role_and_label(Role::RadioButton, "P_W-centred")
        .click();
    h.run();
    assert_eq!(h.state().model().map(|m| m.len()), Some(273));
}

#[test]
fn evaluation_plane_slider_snaps_to_q_w() {
    let mut state = State::for_spec(eca_core::CameraSpec::table_i_focused(), "bishop-focused");
    state.view = View::PhaseSpace;
    let mut h = logic_harness(state);
    h.run();
    let qw = h
        .state()
        .model()
        .and_then(|m| m.planes.q_w.z.finite())
        .expect("finite Q_W");
    slider(&h, "evaluation plane z").set_value_accesskit(qw + 0.1);
    h.run();
    assert_eq!(h.state().state.phase.plane, eca_viz::state::PlaneChoice::Qw);
    let z = h.state().derived.z_e.clone().and_then(Result::ok);
    assert_eq!(z, Some(qw));
}

fn snapshot(preset: &str, view: View, select: Option<u32>) {
    let (desc, _) = eca_io::config::load_preset(preset).expect("preset");
    let mut state = State::for_description(desc, preset);
    state.view = view;
    state.selected_camera = select;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1100.0, 720.0))
        .wgpu()
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())));
    assert!(
        h.state().gpu_ready,
        "kittest hands its wgpu render state to the app"
    );
    h.run();
    h.snapshot(format!("{preset}-{}", view.as_str()));
}

#[test]
fn snapshot_focused_layout() {
    snapshot("bishop-focused", View::Layout, Some(136));
}

#[test]
fn snapshot_focused_phase_space() {
    snapshot("bishop-focused", View::PhaseSpace, None);
}

#[test]
fn snapshot_focused_plots() {
    snapshot("bishop-focused", View::Plots, None);
}

#[test]
fn snapshot_afocal_layout() {
    snapshot("bishop-afocal", View::Layout, Some(7));
}

#[test]
fn snapshot_afocal_phase_space() {
    snapshot("bishop-afocal", View::PhaseSpace, None);
}

#[test]
fn snapshot_afocal_plots() {
    snapshot("bishop-afocal", View::Plots, None);
}

#[test]
fn snapshot_multifocus_lattice() {
    snapshot("raytrix-multifocus", View::Lattice, None);
}

#[test]
fn snapshot_illum_lattice() {
    snapshot("lytro-illum", View::Lattice, None);
}

/// The phase space of one lattice row of the multi-focus camera: three
/// interleaved lens types, each camera's cells from its x view.
#[test]
fn snapshot_multifocus_section_phase_space() {
    let preset = "raytrix-multifocus";
    let (desc, _) = eca_io::config::load_preset(preset).expect("preset");
    let mut state = State::for_description(desc, preset);
    state.view = View::PhaseSpace;
    state.lattice.section = Some(eca_core::lattice_eca::Section::Row(40));
    let mut h = Harness::builder()
        .with_size(egui::vec2(1100.0, 720.0))
        .wgpu()
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())));
    h.run();
    h.snapshot("raytrix-multifocus-row-40-phase-space");
}

/// A diagonal cut through the multi-focus camera in `view`: its cameras
/// seen along [1, 1], and their projected, overlapping elements.
fn snapshot_cut(view: View, name: &str) {
    let preset = "raytrix-multifocus";
    let (desc, _) = eca_io::config::load_preset(preset).expect("preset");
    let mut state = State::for_description(desc, preset);
    state.view = view;
    state.lattice.section = Some(eca_core::lattice_eca::Section::Cut(
        eca_core::lattice_eca::Cut::new((90, 70), (1, 1)).expect("a cut"),
    ));
    let mut h = Harness::builder()
        .with_size(egui::vec2(1100.0, 720.0))
        .wgpu()
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())));
    h.run();
    h.snapshot(name);
}

#[test]
fn snapshot_multifocus_cut_phase_space() {
    snapshot_cut(View::PhaseSpace, "raytrix-multifocus-cut-1-1-phase-space");
}

#[test]
fn snapshot_multifocus_cut_layout() {
    snapshot_cut(View::Layout, "raytrix-multifocus-cut-1-1-layout");
}

#[test]
fn snapshot_multifocus_3d() {
    snapshot("raytrix-multifocus", View::Space, None);
}

#[test]
fn snapshot_illum_3d() {
    snapshot("lytro-illum", View::Space, None);
}

#[test]
fn snapshot_focused_3d() {
    snapshot("bishop-focused", View::Space, Some(136));
}

#[test]
fn snapshot_kaleidocamera_layout() {
    snapshot("kaleidocamera", View::Layout, Some(1));
}

#[test]
fn snapshot_programmable_aperture_phase_space() {
    snapshot("programmable-aperture", View::PhaseSpace, None);
}

/// A harness tall enough that the whole side panel (down to the Files
/// section) is on screen.
fn tall_harness(state: State) -> Harness<'static, ExplorerApp> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 1700.0))
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())))
}

fn afocal_toml(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("afocal.toml");
    let text = toml::to_string(&eca_core::CameraSpec::table_i_afocal()).expect("TOML");
    std::fs::write(&path, text).expect("write");
    path
}

/// A file dropped on the window, as the native integration reports it.
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

fn dropped(path: &std::path::Path) -> egui::DroppedFileHandle {
    std::sync::Arc::new(Dropped(path.to_path_buf()))
}

#[test]
fn dropping_a_config_file_on_the_window_loads_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = afocal_toml(dir.path());
    let mut h = logic_harness(State::default());
    h.run();
    h.input_mut().dropped_files.push(dropped(&path));
    h.run();
    let app = h.state();
    assert_eq!(app.model().map(|m| m.len()), Some(15), "{:?}", app.status);
    assert_eq!(app.state.config_path, path.display().to_string());
    assert!(app.state.preset.is_empty());

    // A file that is not a config: its error in the panel, the picture kept.
    let junk = dir.path().join("junk.toml");
    std::fs::write(&junk, [0xff, 0x00, 0x9f, b'=', b'[']).expect("write");
    h.input_mut().dropped_files.push(dropped(&junk));
    h.run();
    let app = h.state();
    assert!(matches!(app.status, Some((false, _))), "{:?}", app.status);
    assert_eq!(app.model().map(|m| m.len()), Some(15));
    let msg = app.status.clone().map(|s| s.1).unwrap_or_default();
    assert!(
        h.query_by_label_contains(&msg[..msg.len().min(20)])
            .is_some()
    );
}

#[test]
fn the_path_field_saves_and_loads_a_config() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("saved.toml");
    let state = State {
        config_path: String::new(),
        ..State::default()
    };
    let mut h = tall_harness(state);
    h.run();
    h.get_by_role_and_label(Role::TextInput, "config").click();
    h.run();
    h.get_by_role_and_label(Role::TextInput, "config")
        .type_text(&path.display().to_string());
    h.run();
    assert_eq!(h.state().state.config_path, path.display().to_string());
    slider(&h, "lenses n_p").set_value_accesskit(101.0);
    h.run();
    h.get_by_label("save").click();
    h.run();
    let text = std::fs::read_to_string(&path).expect("the file was written");
    let saved: eca_core::CameraSpec = toml::from_str(&text).expect("valid TOML");
    assert_eq!(saved.mla.lenses, 101);
    // Change the design, then load the file back.
    slider(&h, "lenses n_p").set_value_accesskit(50.0);
    h.run();
    assert_eq!(h.state().model().map(|m| m.len()), Some(50));
    h.get_by_label("load").click();
    h.run();
    assert_eq!(h.state().model().map(|m| m.len()), Some(101));
    assert!(h.query_by_label_contains("loaded ").is_some());
}

#[test]
fn csv_export_writes_the_data_of_the_current_view() {
    let dir = tempfile::tempdir().expect("temp dir");
    let stem = dir.path().join("view");
    let state = State {
        export_path: stem.display().to_string(),
        ..State::default()
    };
    let mut h = tall_harness(state);
    h.run();
    h.get_by_label("export CSV").click();
    h.run();
    let text = std::fs::read_to_string(dir.path().join("view.csv")).expect("layout CSV");
    assert!(text.starts_with("camera,center_x_mm"), "{text:.80}");
    assert_eq!(text.lines().count(), 1 + 273);

    h.get_by_role_and_label(Role::Button, "Plots").click();
    h.run();
    h.get_by_label("export CSV").click();
    h.run();
    let axis = std::fs::read_to_string(dir.path().join("view.csv")).expect("axis CSV");
    assert!(
        axis.starts_with("z_mm,cameras_seeing,baseline_mm"),
        "{axis:.80}"
    );
    let sweep = std::fs::read_to_string(dir.path().join("view-sweep.csv")).expect("sweep CSV");
    assert!(
        sweep.starts_with("main_lens_position_mm,camera"),
        "{sweep:.80}"
    );
    assert!(h.query_by_label_contains("wrote ").is_some());
}

#[test]
fn png_export_writes_the_current_view() {
    let dir = tempfile::tempdir().expect("temp dir");
    let stem = dir.path().join("shot");
    let state = State {
        export_path: stem.display().to_string(),
        ..State::default()
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 1700.0))
        .wgpu()
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())));
    h.run();
    h.get_by_label("export PNG").click();
    h.run();
    let view = h.state().view_rect().expect("the view was drawn");
    let img = image::open(dir.path().join("shot.png"))
        .expect("the PNG was written")
        .to_rgba8();
    assert_eq!(
        img.dimensions(),
        (view.width() as u32, view.height() as u32),
        "the export is the view, without the panel"
    );
    // The layout's light background, not the panel's widgets.
    let p = img.get_pixel(img.width() / 2, 5);
    assert!(p[0] > 240 && p[1] > 240 && p[2] > 240, "{p:?}");
    assert!(h.query_by_label_contains("wrote ").is_some());
}

/// The screen position of camera `i`'s centre in the layout view.
fn centre_on_screen(app: &ExplorerApp, i: usize) -> egui::Pos2 {
    let t = eca_viz::views::layout::Xform::new(
        app.view_rect().expect("the view was drawn"),
        &app.state.layout,
    );
    let c = app.model().and_then(|m| m.camera(i)).expect("camera");
    let eca_core::homogeneous::Position::Finite { x, z } = c.centre else {
        panic!("finite centre expected")
    };
    let (sx, sy) = t.screen(z, x);
    egui::pos2(sx as f32, sy as f32)
}

fn click_at(h: &mut Harness<'_, ExplorerApp>, p: egui::Pos2) {
    h.hover_at(p);
    h.run();
    h.event(egui::Event::PointerButton {
        pos: p,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.run();
    h.event(egui::Event::PointerButton {
        pos: p,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run();
}

#[test]
fn hovering_and_clicking_a_camera_in_the_layout() {
    // The afocal Table I camera: 15 cameras, centres spread on Q_W.
    let (spec, _) = (
        eca_io::config::load_preset("bishop-afocal")
            .expect("preset")
            .0
            .as_micro_lens()
            .cloned()
            .expect("a micro-lens preset"),
        (),
    );
    let mut h = logic_harness(State::for_spec(spec, "bishop-afocal"));
    h.run();
    let p = centre_on_screen(h.state(), 3);
    h.hover_at(p);
    h.run();
    let lines = h.state().layout_readout.clone();
    assert!(lines.iter().any(|l| l.starts_with("z = ")), "{lines:?}");
    assert!(
        lines.iter().any(|l| l.starts_with("camera 3:")),
        "{lines:?}"
    );
    click_at(&mut h, p);
    assert_eq!(h.state().state.selected_camera, Some(3));
    assert!(
        h.state()
            .layout_readout
            .iter()
            .any(|l| l.starts_with("selected: camera 3:"))
    );
    // A click on empty space clears the selection.
    let r = h.state().view_rect().expect("drawn");
    click_at(&mut h, r.left_top() + egui::vec2(30.0, 60.0));
    assert_eq!(h.state().state.selected_camera, None);
}

#[test]
fn cameras_with_centres_at_infinity_are_picked_by_their_field() {
    // No main lens, afocal: orthographic cameras (centres at infinity).
    let mut spec = eca_core::CameraSpec::table_i_afocal();
    spec.main_lens = None;
    let mut h = logic_harness(State::for_spec(spec, ""));
    h.run();
    let app = h.state();
    let m = app.model().expect("model");
    let c = m.camera(12).expect("camera 12");
    let eca_core::homogeneous::Position::AtInfinity { slope } = c.centre else {
        panic!("centre at infinity expected")
    };
    let zs = c.sensor.plane.finite().expect("finite sensor plane");
    let t = eca_viz::views::layout::Xform::new(app.view_rect().expect("drawn"), &app.state.layout);
    // A point on the axis of camera 12's field, well away from the sensor.
    let rect = t.rect;
    let (_, z1, _, _) = t.window();
    let z = zs + 0.8 * (z1 - zs);
    let (sx, sy) = t.screen(z, c.sensor.centre + slope * (z - zs));
    let p = egui::pos2(sx as f32, sy as f32);
    assert!(rect.contains(p), "{p:?} outside {rect:?}");
    click_at(&mut h, p);
    assert_eq!(h.state().state.selected_camera, Some(12));
}

#[test]
fn plots_refit_their_ranges_when_the_design_changes() {
    use eca_viz::views::plots::plot_id;
    let state = State {
        view: View::Plots,
        ..State::default()
    };
    let mut h = logic_harness(state);
    h.run();
    // A range the user zoomed to (or one persisted from an earlier run).
    let ctx = h.ctx.clone();
    let silly = egui_plot::PlotBounds::from_min_max([1e6, 1e6], [1e6 + 1.0, 1e6 + 1.0]);
    let mut mem = egui_plot::PlotMemory::load(&ctx, plot_id("aov")).expect("plot memory");
    mem.auto_bounds = false.into();
    mem.set_bounds(silly);
    mem.store(&ctx, plot_id("aov"));
    h.run();
    let kept = *egui_plot::PlotMemory::load(&ctx, plot_id("aov"))
        .expect("memory")
        .bounds();
    assert_eq!(kept, silly, "nothing changed: the user's range stays");
    // The main lens moves (animation): the range stays too.
    slider(&h, "main-lens position H_z").set_value_accesskit(120.0);
    h.run();
    let kept = *egui_plot::PlotMemory::load(&ctx, plot_id("aov"))
        .expect("memory")
        .bounds();
    assert_eq!(kept, silly);
    // A new design: the plot fits its data again (angles of a few degrees).
    slider(&h, "focal length f_p").set_value_accesskit(0.5);
    h.run();
    h.run();
    let b = *egui_plot::PlotMemory::load(&ctx, plot_id("aov"))
        .expect("memory")
        .bounds();
    assert!(b.max()[1] < 1e3 && b.min()[0] < 1e3, "{b:?}");
}

/// An in-memory eframe storage (RON, as the window persists its state).
struct Mem(std::collections::HashMap<String, String>);

impl eframe::Storage for Mem {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn a_persisted_design_starts_the_next_run() {
    let mut h = logic_harness(State::default());
    h.run();
    h.get_by_role_and_label(Role::ComboBox, "preset").click();
    h.run();
    h.get_by_label("external-lens-array").click();
    h.run();
    let mut storage = Mem(Default::default());
    eframe::App::save(h.state_mut(), &mut storage);
    let back: State = eframe::get_value(&storage, eframe::APP_KEY).expect("saved");
    assert_eq!(back, h.state().state);
    assert!(back.design.is_some());
    let n = h.state().camera_count();
    let h2 = logic_harness(back);
    assert_eq!(h2.state().camera_count(), n);
    assert!(h2.state().general().is_some());
    // A state saved before designs existed still loads (no `design` key).
    let old = "(spec:(name:\"x\",sensor:(pixel_pitch:0.009,pixels:4095),mla:(pitch:0.135,\
               focal_length:0.35,lenses:273,sensor_distance:0.42),main_lens:Some((focal_length:80.0,\
               diameter:40.0,position:100.0))),view:Plots)";
    eframe::Storage::set_string(&mut storage, eframe::APP_KEY, old.to_owned());
    let back: Option<State> = eframe::get_value(&storage, eframe::APP_KEY);
    let back = back.expect("an old state loads");
    assert_eq!(back.view, View::Plots);
    assert!(back.design.is_none());
    assert_eq!(back.spec.mla.lenses, 273);
}

#[test]
fn the_pairing_rule_picked_in_the_panel_takes_the_general_path() {
    let mut h = tall_harness(State::default());
    h.run();
    assert!(h.state().general().is_none());
    h.get_by_role_and_label(Role::ComboBox, "pairing").click();
    h.run();
    h.get_by_label("pupil-projection").click();
    h.run();
    let app = h.state();
    assert_eq!(
        app.state.spec.eca.pairing,
        eca_core::design::Pairing::PupilProjection
    );
    assert!(app.general().is_some_and(|g| g.from_micro_lens));
    assert!(h.query_by_label_contains("no exact ECA").is_some());
    h.get_by_label("vignetting").click();
    h.run();
    assert!(h.state().state.spec.eca.vignetting);
}

#[test]
fn the_persisted_design_is_the_last_valid_one() {
    let mut h = logic_harness(State::default());
    h.run();
    h.get_by_label("Phase space").click();
    h.run();
    slider(&h, "lenses n_p").set_value_accesskit(99.0);
    h.run();
    let mut storage = Mem(Default::default());
    eframe::App::save(h.state_mut(), &mut storage);
    let back: State = eframe::get_value(&storage, eframe::APP_KEY).expect("saved");
    assert_eq!(back.view, View::PhaseSpace);
    assert_eq!(back.spec.mla.lenses, 99);
    // An invalid value is not persisted: the next run starts with a picture.
    slider(&h, "lenses n_p").set_value_accesskit(0.0);
    h.run();
    assert!(h.state().derived.error.is_some());
    eframe::App::save(h.state_mut(), &mut storage);
    let back: State = eframe::get_value(&storage, eframe::APP_KEY).expect("saved");
    assert_eq!(back.spec.mla.lenses, 99);
}

#[test]
fn no_parameter_value_panics_in_any_view() {
    let labels = [
        "pixel pitch d_s",
        "pixels n_s",
        "lens pitch d_p",
        "focal length f_p",
        "lenses n_p",
        "sensor distance b",
        "shift t_p",
        "focal length f_H",
        "diameter",
        "principal planes L_H",
        "main-lens position H_z",
    ];
    let mut h = logic_harness(State::default());
    h.run();
    for view in ["Layout", "Phase space", "Plots"] {
        h.get_by_role_and_label(Role::Button, view).click();
        h.run();
        for label in labels {
            let before = h.state().state.spec.clone();
            for v in [0.0, -1.0, 1e-15, 1e15, f64::INFINITY] {
                slider(&h, label).set_value_accesskit(v);
                h.run_steps(2);
                // Either a picture or its error, never nothing.
                let app = h.state();
                assert!(app.model().is_some(), "{label} = {v} in {view}");
            }
            // Back to a valid design before the next parameter.
            h.state_mut().state.spec = before;
            h.run_steps(2);
            assert!(h.state().derived.error.is_none(), "{label} in {view}");
        }
    }
}

#[test]
fn the_read_out_resolves_a_micrometre_far_from_the_origin() {
    // Zoomed so that a point is a nanometre, around P_W (z = 500 mm).
    let mut state = State::default();
    state.layout.needs_fit = false;
    state.layout.centre_z = 500.0;
    state.layout.centre_x = 0.0;
    state.layout.scale_z = 1e6;
    state.layout.scale_x = 1e6;
    let mut h = logic_harness(state);
    h.run();
    let r = h.state().view_rect().expect("drawn");
    let z_line = |h: &mut Harness<'_, ExplorerApp>, p: egui::Pos2| {
        h.hover_at(p);
        h.run();
        h.state()
            .layout_readout
            .iter()
            .find(|l| l.starts_with("z = "))
            .cloned()
            .expect("a coordinate line")
    };
    let a = z_line(&mut h, r.center());
    let b = z_line(&mut h, r.center() + egui::vec2(3.0, 0.0));
    assert_ne!(a, b, "3 nm apart must read differently");
    assert!(a.starts_with("z = 500.000000"), "{a}");
}

#[test]
fn the_phase_space_read_out_follows_the_zoom() {
    let mut state = State {
        view: View::PhaseSpace,
        ..State::default()
    };
    // Far from u = 0 and s = 0, where four significant digits are too few.
    state.phase.zoom = 1e6;
    state.phase.pan = [0.4, 0.4];
    state.phase.auto_fit = false;
    let mut h = logic_harness(state);
    h.run();
    let full = h.state().view_rect().expect("drawn");
    let rect = eca_viz::views::phase_space::plot_rect(full);
    let line = |h: &mut Harness<'_, ExplorerApp>, p: egui::Pos2| {
        h.hover_at(p);
        h.run();
        h.state().phase_readout.clone().expect("a read-out")
    };
    let a = line(&mut h, rect.center());
    let b = line(&mut h, rect.center() + egui::vec2(3.0, -3.0));
    let (ua, sa) = a.split_once(", s = ").expect("u and s");
    let (ub, sb) = b.split_once(", s = ").expect("u and s");
    assert_ne!(ua, ub, "{a} / {b}");
    assert_ne!(
        sa.split_whitespace().next(),
        sb.split_whitespace().next(),
        "{a} / {b}"
    );
}

#[test]
fn the_file_browser_opens_folders_and_loads_a_config() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir(dir.path().join("presets")).expect("mkdir");
    let sub = dir.path().join("presets");
    afocal_toml(&sub);
    std::fs::write(dir.path().join("notes.txt"), "not a config").expect("write");
    let state = State {
        config_path: dir.path().join("camera.toml").display().to_string(),
        ..State::default()
    };
    let mut h = tall_harness(state);
    h.run();
    h.get_by_label("browse…").click();
    h.run();
    assert!(h.query_by_label("notes.txt").is_none(), "only configs");
    h.get_by_label("presets/").click();
    h.run();
    h.get_by_label("afocal.toml").click();
    h.run();
    let app = h.state();
    assert!(app.browser.is_none(), "picking a file closes the browser");
    assert_eq!(app.model().map(|m| m.len()), Some(15), "{:?}", app.status);
    assert!(app.state.config_path.ends_with("afocal.toml"));
}

#[test]
fn only_the_visible_view_is_computed_and_the_shear_follows_the_lens() {
    let mut h = logic_harness(State::default());
    h.run();
    // The layout needs neither cells nor curves.
    assert!(h.state().derived.cells.is_none());
    assert!(h.state().derived.sweep.is_none() && h.state().derived.axis.is_none());
    h.get_by_role_and_label(Role::Button, "Phase space").click();
    h.run();
    let corners = |h: &Harness<'_, ExplorerApp>| {
        h.state()
            .derived
            .cells
            .as_ref()
            .map(|c| c.1.cells[100].corners)
            .expect("cells")
    };
    let before = corners(&h);
    assert!(h.state().derived.sweep.is_none(), "no plots computed");
    h.get_by_label("play").click();
    h.run_steps(5);
    let after = corners(&h);
    assert_ne!(before, after, "the cells move with the main lens");
    h.get_by_label("pause").click();
    h.run_steps(2);
}

#[test]
fn the_six_plots_fit_in_the_view() {
    use eca_viz::views::plots::plot_id;
    for size in [egui::vec2(1100.0, 720.0), egui::vec2(1280.0, 800.0)] {
        let state = State {
            view: View::Plots,
            ..State::default()
        };
        let mut h = Harness::builder()
            .with_size(size)
            .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())));
        h.run();
        let view = h.state().view_rect().expect("drawn");
        for name in ["vd", "aov", "dof", "baseline", "trans", "long"] {
            let mem = egui_plot::PlotMemory::load(&h.ctx, plot_id(name)).expect("plot memory");
            let frame = *mem.transform().frame();
            assert!(
                view.expand(1.0).contains_rect(frame),
                "{name} at {frame:?} leaves the view {view:?} ({size:?})"
            );
        }
    }
}

/// A rays CSV simulated from `lytro-f01` (ΔZ = 0 to 10 mm in 6 steps, no
/// noise), as `eca simulate-rays --preset lytro-f01 --displacements 0:10:6`.
fn lytro_rays_csv(dir: &std::path::Path) -> std::path::PathBuf {
    use eca_fit::rays;
    let (truth, _) = (
        eca_io::config::load_preset("lytro-f01")
            .expect("preset")
            .0
            .as_micro_lens()
            .cloned()
            .expect("a micro-lens preset"),
        (),
    );
    let camera = truth.validate().expect("valid camera");
    let opts = rays::SimulateOptions {
        displacements: rays::linspace(0.0, 10.0, 6),
        ..Default::default()
    };
    let r = rays::simulate(&camera, &opts).expect("simulated rays");
    let mut bytes = Vec::new();
    {
        let mut out = eca_io::csv::CsvOut::new(Box::new(&mut bytes));
        rays::write_csv(&mut out, &r).expect("CSV");
        out.finish().expect("CSV");
    }
    let path = dir.join("rays.csv");
    std::fs::write(&path, bytes).expect("write");
    path
}

/// `lytro-f01` with its main lens' focal length moved off the truth: the
/// fit's starting point.
fn lytro_start() -> State {
    let (mut spec, _) = (
        eca_io::config::load_preset("lytro-f01")
            .expect("preset")
            .0
            .as_micro_lens()
            .cloned()
            .expect("a micro-lens preset"),
        (),
    );
    spec.set("main_lens.focal_length", 23.0).expect("key");
    State::for_spec(spec, "")
}

#[test]
fn the_fit_view_fits_a_rays_file_from_the_path_field() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = lytro_rays_csv(dir.path());
    let state = State {
        rays_path: String::new(),
        ..lytro_start()
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 2000.0))
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())));
    h.run();
    h.get_by_role_and_label(Role::TextInput, "rays").click();
    h.run();
    h.get_by_role_and_label(Role::TextInput, "rays")
        .type_text(&path.display().to_string());
    h.run();
    assert_eq!(h.state().state.rays_path, path.display().to_string());
    h.get_by_label("run fit").click();
    h.run();
    let app = h.state();
    assert_eq!(app.state.view, View::Fit);
    let fit = app.fit.as_ref().expect("a fit ran");
    assert!(fit.result.is_ok(), "{:?}", fit.result.as_ref().err());
    let f = fit.value("main_lens.focal_length").expect("fitted f_H");
    assert!((f - 25.21).abs() < 1e-6, "f_H = {f}");
    // The lines of `eca fit`, one per parameter, and the four panels.
    let data = fit.result.as_ref().expect("ok");
    assert_eq!(data.panels.len(), 4);
    let lines = eca_viz::views::fit::estimate_lines(&data.report);
    for (line, key) in lines.iter().zip([
        "main_lens.focal_length = ",
        "main_lens.principal_plane_separation = ",
        "main_lens.position = ",
        "mla.shift = ",
    ]) {
        assert!(line.starts_with(key), "{line}");
        assert!(h.query_by_label(line).is_some(), "{line} is not shown");
    }
    // The fit stays cached: later frames do not run it again.
    let before = h.state().fit.as_ref().map(|f| f.path.clone());
    h.run();
    assert_eq!(h.state().fit.as_ref().map(|f| f.path.clone()), before);
}

#[test]
fn a_malformed_or_unfittable_rays_file_shows_its_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let junk = dir.path().join("junk.csv");
    std::fs::write(&junk, "dz_mm,subview\n1,x\n").expect("write");
    let mut h = logic_harness(lytro_start());
    h.run();
    // Dropped on the window, like a config.
    h.input_mut().dropped_files.push(dropped(&junk));
    h.run();
    let app = h.state();
    assert_eq!(app.state.view, View::Fit);
    assert_eq!(app.state.rays_path, junk.display().to_string());
    let err = app
        .fit
        .as_ref()
        .and_then(|f| f.result.as_ref().err())
        .cloned()
        .expect("an error");
    assert!(!err.contains('\n'), "one line: {err}");
    assert!(
        h.query_by_label(&format!("cannot fit: {err}")).is_some(),
        "{err}"
    );
    assert!(app.model().is_some(), "the design is kept");

    // Good rays, but a design that is not afocal (bishop-focused).
    let good = lytro_rays_csv(dir.path());
    let mut h = logic_harness(State::default());
    h.run();
    h.state_mut().load_rays(&good);
    h.run();
    let err = h
        .state()
        .fit
        .as_ref()
        .and_then(|f| f.result.as_ref().err())
        .cloned()
        .expect("an error");
    assert!(err.contains("afocal"), "{err}");
    assert!(
        h.query_by_label_contains("cannot fit: fit: the camera is")
            .is_some()
    );
}

#[test]
fn kaleidocamera_from_the_preset_menu_has_three_cameras() {
    let mut h = logic_harness(State::default());
    h.run();
    h.get_by_role_and_label(Role::ComboBox, "preset").click();
    h.run();
    h.get_by_label("kaleidocamera").click();
    h.run();
    let app = h.state();
    assert_eq!(app.state.preset, "kaleidocamera");
    assert!(app.state.design.is_some(), "the state holds the design");
    assert!(app.derived.error.is_none(), "{:?}", app.derived.error);
    assert_eq!(app.general().map(|g| g.len()), Some(3));
    assert_eq!(app.camera_count(), 3);
    // The design's summary replaces the micro-lens sliders.
    assert!(h.query_by_label("lens pitch d_p").is_none());
    // Every view of the design draws without panicking.
    for view in [View::PhaseSpace, View::Plots, View::Fit, View::Layout] {
        h.state_mut().state.view = view;
        h.run();
    }
    assert!(h.state().derived.cells.is_some(), "phase-space cells");
}

#[test]
fn kaleidocamera_from_a_saved_state_has_three_cameras() {
    let (d, _) = eca_io::config::load_preset("kaleidocamera").expect("preset");
    let state = State::for_description(d, "kaleidocamera");
    // Through the persisted form (RON, as eframe stores it) and back.
    let text = serde_json::to_string(&state).expect("serialises");
    let back: State = serde_json::from_str(&text).expect("deserialises");
    let mut h = logic_harness(back);
    h.run();
    assert_eq!(h.state().general().map(|g| g.len()), Some(3));
    // The fixed views say what has no meaning for a design.
    h.state_mut().state.view = View::Plots;
    h.run();
    assert!(
        h.query_by_label_contains("not available for general designs")
            .is_some()
    );
}

/// Opens the physical-camera panel and sets its focal length.
fn physical_panel(h: &mut Harness<'_, ExplorerApp>, f: f64) {
    h.get_by_label("Physical camera array").click();
    h.run();
    h.state_mut().state.physical_focal_length = f;
    h.run();
}

#[test]
fn the_physical_camera_panel_shows_a_sensor_distance() {
    let mut state = State::for_spec(eca_core::CameraSpec::table_i_focused(), "bishop-focused");
    state.selected_camera = Some(136);
    let mut h = tall_harness(state);
    h.run();
    let cam = h.state().camera(136).expect("camera 136");
    // A realisable focal length: shorter than the lens-to-sensor distance.
    let f = [1.0, 2.0, 5.0, 10.0, 20.0]
        .into_iter()
        .find(|&f| cam.physical(f).is_some_and(|p| p.realisable))
        .expect("a realisable focal length");
    physical_panel(&mut h, f);
    let (d, pitch, _) = eca_viz::app::physical_text(&cam, f);
    assert!(d.ends_with("mm") || d.ends_with("µm"), "{d}");
    assert!(!d.contains("not realisable"), "{d}");
    assert!(h.query_by_label(&d).is_some(), "sensor distance {d} shown");
    assert!(
        h.query_by_label(&pitch).is_some(),
        "pixel pitch {pitch} shown"
    );
    // Longer than that distance, the camera cannot be built: said as such.
    let bad = [30.0, 40.0, 60.0, 100.0, 400.0]
        .into_iter()
        .find(|&f| cam.physical(f).is_some_and(|p| !p.realisable))
        .expect("an unrealisable focal length");
    h.state_mut().state.physical_focal_length = bad;
    h.run();
    assert!(
        h.query_by_label_contains("not realisable").is_some(),
        "f = {bad}"
    );
}

#[test]
fn the_physical_camera_panel_works_for_a_design() {
    let (d, _) = eca_io::config::load_preset("camera-array").expect("preset");
    let mut state = State::for_description(d, "camera-array");
    state.selected_camera = Some(0);
    let mut h = tall_harness(state);
    h.run();
    let cam = h.state().camera(0).expect("camera 0");
    let f = [1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
        .into_iter()
        .find(|&f| cam.physical(f).is_some_and(|p| p.realisable))
        .expect("a realisable focal length");
    physical_panel(&mut h, f);
    let (d, _, _) = eca_viz::app::physical_text(&cam, f);
    assert!(h.query_by_label(&d).is_some(), "sensor distance {d} shown");
}

#[test]
fn an_over_filled_pairing_set_on_the_command_line_warns() {
    use clap::Parser as _;
    let args = eca_viz::cli::Args::parse_from([
        "eca-viz",
        "--preset",
        "bishop-focused",
        "--set",
        "eca.pairing=pupil-projection",
    ]);
    let state = eca_viz::cli::apply(&args, State::default()).expect("valid arguments");
    assert!(state.design.is_none(), "still a micro-lens camera");
    let mut h = logic_harness(state);
    h.run();
    let app = h.state();
    let g = app.general().expect("the general path");
    assert!(g.from_micro_lens);
    assert!(!g.eca.existence().exact, "pupil projection over-fills");
    assert!(app.model().is_none());
    let reason = g.eca.existence().reason().clone();
    assert!(!reason.is_empty());
    assert!(
        h.query_by_label_contains("no exact ECA").is_some(),
        "the warning is shown"
    );
    assert!(h.query_by_label_contains(&reason).is_some());
    // The default straight-behind pairing is exact: no warning.
    let mut h = logic_harness(State::default());
    h.run();
    assert!(h.query_by_label_contains("no exact ECA").is_none());
    assert!(h.state().general().is_none());
}

#[test]
fn a_design_file_loads_by_drop_and_saves_back() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (d, _) = eca_io::config::load_preset("programmable-aperture").expect("preset");
    let eca_io::config::Description::Design(spec) = d else {
        panic!("a design preset")
    };
    let path = dir.path().join("pa.toml");
    std::fs::write(&path, toml::to_string(&spec).expect("TOML")).expect("write");
    let mut h = logic_harness(State::default());
    h.run();
    h.input_mut().dropped_files.push(dropped(&path));
    h.run();
    let app = h.state();
    assert!(app.derived.error.is_none(), "{:?}", app.derived.error);
    assert_eq!(app.state.design.as_ref(), Some(&spec));
    assert!(app.general().is_some_and(|g| !g.is_empty()));
    // Saved as a design, it loads back the same.
    let out = dir.path().join("saved.json");
    h.state_mut().save_file(&out);
    let (back, _) = eca_io::config::load_file(&out).expect("loads");
    assert_eq!(back, eca_io::config::Description::Design(spec));
}

#[test]
fn snapshot_physical_camera_panel() {
    let (d, _) = eca_io::config::load_preset("kaleidocamera").expect("preset");
    let mut state = State::for_description(d, "kaleidocamera");
    state.physical_focal_length = 20.0;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1100.0, 900.0))
        .wgpu()
        .build_eframe(move |cc| ExplorerApp::from_creation_context(cc, Some(state.clone())));
    h.run();
    h.get_by_label("Physical camera array").click();
    h.run();
    // Every camera's row (three of them), with a sensor distance each.
    let app = h.state();
    for i in 0..3 {
        let c = app.camera(i).expect("camera");
        let (d, _, _) = eca_viz::app::physical_text(&c, 20.0);
        assert!(h.query_all_by_label(&d).count() >= 1, "camera {i}: {d}");
    }
    h.snapshot("kaleidocamera-physical");
}

#[test]
fn design_sliders_edit_the_design_and_never_panic() {
    let (d, _) = eca_io::config::load_preset("kaleidocamera").expect("preset");
    let mut h = tall_harness(State::for_description(d, "kaleidocamera"));
    h.run();
    let before = h.state().derived.rebuilds;
    slider(&h, "main lens z").set_value_accesskit(230.0);
    h.run();
    let app = h.state();
    assert_eq!(
        app.state.design.as_ref().map(|d| d.main[1].position),
        Some(230.0)
    );
    assert_eq!(
        app.general().map(|g| g.spec.main[1].position),
        Some(230.0),
        "the model follows"
    );
    assert!(app.derived.rebuilds > before);
    // An invalid value: its error, and the last valid picture kept.
    slider(&h, "DMU pitch").set_value_accesskit(-1.0);
    h.run();
    let err = h.state().derived.error.clone().expect("an error");
    assert!(err.contains("dmu.pitch"), "{err}");
    assert_eq!(h.state().general().map(|g| g.len()), Some(3));
    // Extreme values in every view.
    let labels = [
        "sensor distance",
        "field lens f",
        "field lens z",
        "main lens f",
        "DMU aperture",
        "DMU f",
        "DMU shift",
    ];
    for view in [View::Layout, View::PhaseSpace, View::Plots] {
        h.state_mut().state.view = view;
        for l in labels {
            for v in [0.0, -1e9, 1e-12, 1e12] {
                slider(&h, l).set_value_accesskit(v);
                h.run();
            }
        }
    }
}

fn preset_state(preset: &str, view: View) -> State {
    let (desc, _) = eca_io::config::load_preset(preset).expect("preset");
    let mut s = State::for_description(desc, preset);
    s.view = view;
    s
}

/// The screen point of lens `(i, j)`'s centre in the lattice view.
fn lens_on_screen(app: &ExplorerApp, i: i64, j: i64) -> egui::Pos2 {
    let l = app
        .model()
        .and_then(|m| m.lattice.clone())
        .expect("a lattice");
    let w = eca_viz::views::lattice::Window::new(
        app.lattice_frame.rect.expect("drawn"),
        &app.state.lattice,
    );
    let c = l.lattice().lens_centre(l.lattice().lens_id(i, j));
    w.pos(c.0, c.1)
}

#[test]
fn the_lattice_view_reads_out_the_lens_under_the_pointer_and_picks_its_camera() {
    let mut h = logic_harness(preset_state("raytrix-multifocus", View::Lattice));
    h.run();
    // 180 × 139 lenses fitted to the view: about 4 points each, a band.
    assert_eq!(h.state().lattice_frame.cells, 0);
    // Zoomed in twice: 8 points each, drawn one by one (those in the
    // window only).
    let fitted = h.state().state.lattice.scale;
    h.state_mut().state.lattice.scale = 2.0 * fitted;
    h.run();
    let frame = h.state().lattice_frame.clone();
    assert!(
        frame.cells > 5_000 && frame.cells < 25_020,
        "{} cells",
        frame.cells
    );
    assert!(!frame.pixel_grid, "pixels of 0.4 points are not drawn");
    let p = lens_on_screen(h.state(), 90, 70);
    h.hover_at(p);
    h.run();
    let l = h.state().model().and_then(|m| m.lattice.clone()).unwrap();
    let id = l.lattice().lens_id(90, 70);
    let t = l.types().type_of(l.lattice().kind(), id);
    let lines = h.state().lattice_frame.lines.clone();
    assert!(
        lines
            .iter()
            .any(|s| s.starts_with(&format!("lens (90, 70) · type {t} · pixels "))),
        "{lines:?}"
    );
    let k = 70 * 180 + 90;
    assert!(
        lines
            .iter()
            .any(|s| s.starts_with(&format!("camera: camera {k} · lens (90, 70)"))),
        "{lines:?}"
    );
    click_at(&mut h, p);
    assert_eq!(h.state().state.lattice.selected, Some(k));
    assert!(
        h.state()
            .lattice_frame
            .lines
            .iter()
            .any(|s| s.starts_with(&format!("selected: camera {k} ")))
    );
    // Three lens types interleave: the neighbours along the row differ.
    let t2 = l
        .types()
        .type_of(l.lattice().kind(), l.lattice().lens_id(91, 70));
    assert_ne!(t, t2);
}

#[test]
fn the_lattice_view_draws_an_illum_sized_array_by_what_the_zoom_shows() {
    let mut s = preset_state("lytro-illum", View::Lattice);
    let mut h = logic_harness(s.clone());
    h.run();
    // 541 × 434 lenses of 1.3 points: one band.
    assert_eq!(h.state().lattice_frame.cells, 0);
    assert!(
        h.state()
            .lattice_frame
            .lines
            .iter()
            .any(|l| l.contains("cells too small to draw"))
    );
    // Zoomed to 500 points per mm: cells of 8 points, only those in view.
    s.lattice.needs_fit = false;
    s.lattice.scale = 500.0;
    let mut h = logic_harness(s.clone());
    h.run();
    let f = h.state().lattice_frame.clone();
    assert!(
        f.cells > 1_000 && f.cells <= eca_viz::views::lattice::MAX_CELLS,
        "{}",
        f.cells
    );
    assert!(!f.pixel_grid);
    // 8000 points per mm: pixels of 11 points; a pixel's camera is the
    // sub-aperture camera of its offset.
    s.lattice.scale = 8000.0;
    let mut h = logic_harness(s);
    h.run();
    assert!(h.state().lattice_frame.pixel_grid);
    assert!(h.state().lattice_frame.cells < 200);
    assert!(
        h.state().lattice_frame.micro_images > 0,
        "cells of 170 points: micro-images"
    );
    let r = h.state().lattice_frame.rect.unwrap();
    let p = r.center() + egui::vec2(3.0, 2.0);
    click_at(&mut h, p);
    let l = h.state().model().and_then(|m| m.lattice.clone()).unwrap();
    let w = eca_viz::views::lattice::Window::new(r, &h.state().state.lattice);
    let (x, y) = w.world(p);
    let (a, b) = eca_viz::views::lattice::pixel_at(l.lattice(), x, y).expect("on the sensor");
    let k = l.camera_of_pixel(a, b).expect("a paired pixel");
    assert_eq!(h.state().state.lattice.selected, Some(k));
    let lines = h.state().lattice_frame.lines.clone();
    assert!(
        lines
            .iter()
            .any(|s| s.contains(&format!("pixel ({a}, {b})"))),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|s| s.starts_with(&format!("selected: camera {k} · offset ("))),
        "{lines:?}"
    );
}

#[test]
fn the_3d_view_draws_a_bounded_number_of_frusta_and_orbits() {
    let mut h = logic_harness(preset_state("raytrix-multifocus", View::Space));
    h.run();
    let f = h.state().space_frame.clone();
    assert!(
        !f.gpu,
        "the logic harness has no wgpu renderer: egui's painter draws"
    );
    assert_eq!(f.frusta.1, 25_020);
    assert!(
        f.frusta.0 > 100 && f.frusta.0 <= eca_viz::views::space::MAX_FRUSTA,
        "{:?}",
        f.frusta
    );
    assert!(
        f.seeing.is_some_and(|n| n > 0),
        "the point on the axis is seen"
    );
    let yaw = h.state().state.space.yaw;
    let r = h.state().view_rect().unwrap();
    h.drag_at(r.center());
    h.run();
    h.hover_at(r.center() + egui::vec2(60.0, 0.0));
    h.run();
    h.drop_at(r.center() + egui::vec2(60.0, 0.0));
    h.run();
    assert!(
        h.state().state.space.yaw < yaw - 10.0,
        "a drag to the right orbits"
    );
    // While the main lens moves, fewer frusta.
    h.state_mut().state.animation.playing = true;
    h.run_steps(2);
    let f = h.state().space_frame.clone();
    assert!(
        f.frusta.0 <= eca_viz::views::space::MAX_FRUSTA_PLAYING,
        "{:?}",
        f.frusta
    );
}

#[test]
fn the_3d_view_of_a_section_camera_and_the_lattice_view_without_a_lattice() {
    let mut h = logic_harness(preset_state("bishop-focused", View::Space));
    h.run();
    let f = h.state().space_frame.clone();
    assert_eq!(f.frusta.1, 273, "the cameras of a section");
    assert!(f.frusta.0 > 200 && f.frusta.0 <= eca_viz::views::space::MAX_FRUSTA);
    assert!(f.lines.iter().any(|l| l.contains("a section: y = 0")));
    h.state_mut().state.view = View::Lattice;
    h.run();
    assert!(
        h.query_by_label_contains("This camera is a section")
            .is_some()
    );
}

/// A section chosen in the lattice view: pick a camera, then its row or
/// column; the layout and phase-space views draw that section's cameras
/// (the core's `LatticeEca::section`, in their views along its axis), with
/// the picked camera selected; "x section" goes back.
#[test]
fn the_lattice_view_chooses_the_section_the_layout_and_phase_space_views_show() {
    use eca_core::lattice_eca::Section;
    let mut h = logic_harness(preset_state("raytrix-multifocus", View::Lattice));
    h.run();
    let fitted = h.state().state.lattice.scale;
    h.state_mut().state.lattice.scale = 2.0 * fitted;
    h.run();
    // Nothing picked: the row and column buttons are disabled.
    h.get_by_label("row").click();
    h.run();
    assert_eq!(h.state().state.lattice.section, None);
    let p = lens_on_screen(h.state(), 90, 70);
    click_at(&mut h, p);
    let k = 70 * 180 + 90;
    assert_eq!(h.state().state.lattice.selected, Some(k));
    h.get_by_label("column").click();
    h.run();
    assert_eq!(h.state().state.lattice.section, Some(Section::Column(90)));
    assert!(
        h.state()
            .lattice_frame
            .lines
            .iter()
            .any(|s| s == "section: column 90 (seen along y) in the layout and phase-space views"),
        "{:?}",
        h.state().lattice_frame.lines
    );
    let l = h.state().model().and_then(|m| m.lattice.clone()).unwrap();
    let column = l.section(Section::Column(90));
    let at = column.iter().position(|c| c.camera.index == k).unwrap();
    // The layout view: the column's cameras, seen along y, with the pick.
    h.state_mut().state.view = View::Layout;
    h.run();
    let shown = h.state().derived.section_or_model().unwrap();
    assert_eq!(shown.len(), column.len());
    assert_eq!(shown.camera(at), Some(column[at].camera.y));
    assert_eq!(
        shown.section.as_ref().unwrap().indices[at],
        k,
        "the section's camera at the pick's position is the picked one"
    );
    h.get_by_label_contains("section: column 90 of the lattice ECA");
    let lines = h.state().layout_readout.clone();
    assert!(
        lines.iter().any(|s| s.starts_with(&format!(
            "{} cameras (column 90 of the lattice ECA, seen along y)",
            column.len()
        ))),
        "{lines:?}"
    );
    let selected_line = |h: &Harness<'_, ExplorerApp>| {
        h.state()
            .layout_readout
            .iter()
            .find(|s| s.starts_with("selected: "))
            .cloned()
    };
    let first = selected_line(&h).expect("the pick is selected in the section");
    // The x section's selection is not the section's.
    assert_eq!(h.state().state.selected_camera, None);
    // Another lens of the same column, picked in the lattice view, is the
    // section views' selection too.
    h.state_mut().state.lattice.selected = Some(60 * 180 + 90);
    h.run();
    let second = selected_line(&h).expect("still selected");
    assert_ne!(first, second);
    // The phase space: each camera's elements from its view.
    h.state_mut().state.view = View::PhaseSpace;
    h.run();
    let ((_, _), cells) = h.state().derived.cells.as_ref().expect("cells");
    let elements: usize = column.iter().map(|c| c.view.sensor.pixels as usize).sum();
    assert_eq!(cells.cells.len(), elements);
    assert_eq!(cells.outlines.len(), column.len());
    // The 3D view draws the section's cameras (sampled along it) besides
    // its sample of the lattice.
    h.state_mut().state.view = View::Space;
    h.run();
    let frame = h.state().space_frame.clone();
    let line = frame
        .lines
        .iter()
        .find(|s| s.starts_with("section: column 90 of the lattice ECA, "))
        .unwrap_or_else(|| panic!("{:?}", frame.lines));
    let n: usize = line
        .trim_start_matches("section: column 90 of the lattice ECA, ")
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        n > 10 && n <= eca_viz::views::space::MAX_SECTION_FRUSTA,
        "{line}"
    );
    assert!(frame.frusta.0 > n, "the lattice's sample is drawn too");
    // Back to the x section.
    h.state_mut().state.view = View::Lattice;
    h.run();
    h.get_by_label("x section").click();
    h.run();
    assert_eq!(h.state().state.lattice.section, None);
    h.state_mut().state.view = View::Layout;
    h.run();
    let m = h.state().derived.section_or_model().unwrap();
    assert!(m.section.is_none());
    assert_eq!(m.len(), m.eca.len());
}

/// A cut chosen in the lattice view: pick a camera, set the step, press
/// "cut"; the layout and phase-space views draw the lattice line's cameras
/// in their views along it (the core's `LatticeEca::section`), the phase
/// space its projected elements (`LatticeEca::section_elements`), and the
/// read-outs name the direction; a new step moves the shown cut.
#[test]
fn the_lattice_view_chooses_a_cut() {
    use eca_core::lattice_eca::{Cut, Section};
    let mut h = logic_harness(preset_state("raytrix-multifocus", View::Lattice));
    h.run();
    let fitted = h.state().state.lattice.scale;
    h.state_mut().state.lattice.scale = 2.0 * fitted;
    h.run();
    // Nothing picked: the cut is disabled.
    h.get_by_label("cut").click();
    h.run();
    assert_eq!(h.state().state.lattice.section, None);
    let p = lens_on_screen(h.state(), 90, 70);
    click_at(&mut h, p);
    assert_eq!(h.state().state.lattice.selected, Some(70 * 180 + 90));
    assert_eq!(h.state().state.lattice.cut_step, [1, 1]);
    h.get_by_label("cut").click();
    h.run();
    let want = Section::Cut(Cut::new((90, 70), (1, 1)).unwrap());
    assert_eq!(h.state().state.lattice.section, Some(want));
    let l = h.state().model().and_then(|m| m.lattice.clone()).unwrap();
    let (ux, uy) = l.section_direction(want);
    let angle = format!("{:.2}° from x", uy.atan2(ux).to_degrees());
    assert!(
        h.state()
            .lattice_frame
            .lines
            .iter()
            .any(|s| s.contains("cut [1, 1] through (90, 70)") && s.contains(&angle)),
        "{:?}",
        h.state().lattice_frame.lines
    );
    let cut = l.section(want);
    assert!(cut.len() > 20);
    h.state_mut().state.view = View::Layout;
    h.run();
    let shown = h.state().derived.section_or_model().unwrap();
    assert_eq!(shown.len(), cut.len());
    let at = cut
        .iter()
        .position(|c| c.camera.index == 70 * 180 + 90)
        .unwrap();
    assert_eq!(shown.camera(at), Some(cut[at].view));
    assert!(
        h.state().layout_readout.iter().any(|s| s
            .contains("cut [1, 1] through (90, 70) of the lattice ECA, seen along")
            && s.contains(&angle)),
        "{:?}",
        h.state().layout_readout
    );
    // The phase space: the core's projected elements of each camera.
    h.state_mut().state.view = View::PhaseSpace;
    h.run();
    let layout = l.section_layout(want);
    let all = l.section_elements(&layout, &cut, usize::MAX);
    assert_eq!(all.stride, 1);
    let elements: usize = all.counts.iter().sum();
    assert!(
        elements
            > cut
                .iter()
                .map(|c| c.view.sensor.pixels as usize)
                .sum::<usize>()
                / 2
    );
    // Beyond the budget, every k-th element of each camera and its last,
    // and every camera's outline.
    let ((_, _), cells) = h.state().derived.cells.as_ref().expect("cells");
    let k = elements.div_ceil(eca_viz::model::MAX_CUT_CELLS);
    assert!(k > 1, "{elements} elements");
    assert_eq!(cells.element_stride, k);
    assert_eq!(
        cells.cells.len(),
        all.counts
            .iter()
            .map(|&n| n.div_ceil(k) + usize::from(n > 0 && (n - 1) % k != 0))
            .sum::<usize>()
    );
    assert!(cells.cells.len() <= eca_viz::model::MAX_CUT_CELLS + cut.len());
    // Each cell names its element's index among all of its camera's.
    let last = cells.cells.iter().rfind(|c| c.camera == 0).unwrap();
    assert_eq!(last.element as usize, all.counts[0] - 1);
    assert_eq!(cells.outlines.len(), cut.len());
    // Another step: "cut" shows the 60° line through the pick; pressed
    // again, the x section.
    h.state_mut().state.view = View::Lattice;
    h.run();
    h.state_mut().state.lattice.cut_step = [0, 1];
    h.run();
    h.get_by_label("cut").click();
    h.run();
    let sixty = Section::Cut(Cut::new((90, 70), (0, 1)).unwrap());
    assert_eq!(h.state().state.lattice.section, Some(sixty));
    let (ux, uy) = l.section_direction(sixty);
    assert!((uy.atan2(ux).to_degrees() - 60.0).abs() < 1e-9);
    h.get_by_label("cut").click();
    h.run();
    assert_eq!(h.state().state.lattice.section, None);
}
