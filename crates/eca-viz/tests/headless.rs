//! The headless renderer and `eca-viz --screenshot`: pixels inside known
//! shapes — phase-space cells drawn by the custom wgpu pipeline, and the
//! sensor of the layout view — are checked on the rendered images.

use std::process::Command;

use eca_viz::headless::Headless;
use eca_viz::views::{camera_color, layout, phase_space};
use eca_viz::{ExplorerApp, State, View};

fn state(preset: &str, view: View) -> State {
    let (spec, _) = eca_cli::config::load_preset(preset).expect("preset");
    let mut s = State::for_spec(spec, preset);
    s.view = view;
    s
}

fn rgb(p: &image::Rgba<u8>) -> [u8; 3] {
    [p[0], p[1], p[2]]
}

/// The centroid of a cell on screen, and the colour the pipeline gives it.
fn cell_probe(app: &ExplorerApp, index: usize) -> (u32, u32, [u8; 3]) {
    let full = app.view_rect().expect("the view was drawn");
    let rect = phase_space::plot_rect(full);
    let ((_, _), cells) = app.derived.cells.as_ref().expect("cells");
    let win = phase_space::window(cells, &app.state.phase);
    let c = cells.cells[index];
    let (u, s) = c
        .corners
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / 4.0, a.1 + p.1 / 4.0));
    let p = phase_space::to_screen(rect, win, u, s);
    let mut col = camera_color(c.camera);
    if c.element % 2 == 1 && !app.derived.instances.lod {
        col = col.gamma_multiply(0.72);
    }
    (
        p.x.round() as u32,
        p.y.round() as u32,
        [col.r(), col.g(), col.b()],
    )
}

fn close(a: [u8; 3], b: [u8; 3]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 3)
}

#[test]
fn phase_space_cells_are_drawn_by_the_gpu_pipeline() {
    let mut hl = Headless::new(900, 600).expect("a software adapter (see HEADLESS.md)");
    let mut app = ExplorerApp::new(
        state("bishop-afocal", View::PhaseSpace),
        Some(&hl.render_state),
    );
    let img = hl.screenshot(&mut app, 4).expect("rendered");
    assert_eq!(img.dimensions(), (900, 600));
    assert!(!app.derived.instances.lod, "4095 cells fit at this size");
    // The afocal Q_W cells are wide along s: probe a few of them.
    let mut hits = 0;
    for k in [100, 2047, 3000] {
        let (x, y, want) = cell_probe(&app, k);
        let got = rgb(img.get_pixel(x, y));
        if close(got, want) {
            hits += 1;
        }
    }
    assert!(hits >= 2, "cell colours not found at their centroids");
}

fn screenshot_cli(args: &[&str], out: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_eca-viz"))
        .args(args)
        .arg("--screenshot")
        .arg(out)
        .output()
        .expect("eca-viz runs")
}

#[test]
fn the_screenshot_command_renders_the_same_pixels() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("ps.png");
    let r = screenshot_cli(
        &[
            "--preset",
            "bishop-afocal",
            "--view",
            "phase-space",
            "--size",
            "900x600",
        ],
        &out,
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let img = image::open(&out).expect("a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (900, 600));
    let mut hl = Headless::new(900, 600).expect("adapter");
    let mut app = ExplorerApp::new(
        state("bishop-afocal", View::PhaseSpace),
        Some(&hl.render_state),
    );
    let _ = hl.screenshot(&mut app, 4).expect("rendered");
    let (x, y, want) = cell_probe(&app, 2047);
    assert!(
        close(rgb(img.get_pixel(x, y)), want),
        "cell 2047 at ({x}, {y})"
    );

    // Layout: the sensor (dark, at z = -b) and the plane of P_W.
    let out = dir.path().join("layout.png");
    let r = screenshot_cli(
        &[
            "--preset",
            "bishop-focused",
            "--view",
            "layout",
            "--size",
            "900x600",
        ],
        &out,
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let img = image::open(&out).expect("a PNG").to_rgba8();
    let mut app = ExplorerApp::new(
        state("bishop-focused", View::Layout),
        Some(&hl.render_state),
    );
    let _ = hl.screenshot(&mut app, 4).expect("rendered");
    let t = layout::Xform::new(app.view_rect().expect("drawn"), &app.state.layout);
    let b = app.state.spec.mla.sensor_distance;
    let (sx, sy) = t.screen(-b, 5.0);
    let p = rgb(img.get_pixel(sx.round() as u32, sy.round() as u32));
    assert!(p.iter().all(|&c| c < 110), "sensor pixel {p:?}");
    let zp = app
        .model()
        .and_then(|m| m.planes.p_w.z.finite())
        .expect("finite P_W");
    let (px, py) = t.screen(zp, 14.0);
    let p = rgb(img.get_pixel(px.round() as u32, py.round() as u32));
    assert!(p[0] > p[1] + 60 && p[0] > p[2] + 60, "P_W line pixel {p:?}");
}

#[test]
fn no_adapter_is_a_clear_error() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("none.png");
    let r = Command::new(env!("CARGO_BIN_EXE_eca-viz"))
        .args(["--view", "layout", "--screenshot"])
        .arg(&out)
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .expect("eca-viz runs");
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("no graphics adapter found"), "{err}");
    assert!(!out.exists());
}

#[test]
fn bad_arguments_fail_without_a_picture() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("bad.png");
    let r = screenshot_cli(
        &["--preset", "bishop-focused", "--set", "mla.lenses=0.5"],
        &out,
    );
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("mla.lenses"));
    assert!(!out.exists());
}
