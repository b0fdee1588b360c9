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
    let (spec, _) = eca_cli::config::load_preset(preset).expect("preset");
    let mut state = State::for_spec(spec, preset);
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
