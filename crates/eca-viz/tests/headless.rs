//! The headless renderer and `eca-viz --screenshot`: pixels inside known
//! shapes — phase-space cells drawn by the custom wgpu pipeline, and the
//! sensor of the layout view — are checked on the rendered images.

use std::process::Command;

use eca_viz::headless::Headless;
use eca_viz::views::{camera_color, layout, phase_space};
use eca_viz::{ExplorerApp, State, View};

fn state(preset: &str, view: View) -> State {
    let (spec, _) = (
        eca_io::config::load_preset(preset)
            .expect("preset")
            .0
            .as_micro_lens()
            .cloned()
            .expect("a micro-lens preset"),
        (),
    );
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

/// The column with the most pixels of the current-state marker colour in
/// the top-left plot (view direction against H_z) of a plots screenshot.
fn marker_column(img: &image::RgbaImage) -> Option<(u32, u32)> {
    let m = eca_viz::views::MARKER_COLOR;
    let (w, h) = img.dimensions();
    let mut best: Option<(u32, u32)> = None;
    // The first row of plots is the upper third of the image; the view
    // direction plot is its left one (the side panel is left of it).
    for x in 0..w * 13 / 20 {
        let n = (0..h / 3)
            .filter(|&y| close(rgb(img.get_pixel(x, y)), [m.r(), m.g(), m.b()]))
            .count() as u32;
        if n > best.map_or(0, |b| b.1) {
            best = Some((x, n));
        }
    }
    best
}

#[test]
fn the_plots_screenshot_follows_config_and_set() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("focused.toml");
    let text = toml::to_string(&eca_core::CameraSpec::table_i_focused()).expect("TOML");
    std::fs::write(&config, text).expect("write");
    let shot = |pos: f64| {
        let out = dir.path().join(format!("plots-{pos}.png"));
        let set = format!("main_lens.position={pos}");
        let r = screenshot_cli(
            &[
                "--config",
                config.to_str().expect("utf-8 path"),
                "--set",
                &set,
                "--view",
                "plots",
                "--size",
                "1000x700",
            ],
            &out,
        );
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let img = image::open(&out).expect("a PNG").to_rgba8();
        assert_eq!(img.dimensions(), (1000, 700));
        img
    };
    // The vertical current-H_z marker: a long orange line in the top plots.
    let (x1, n1) = marker_column(&shot(70.0)).expect("a marker");
    let (x2, n2) = marker_column(&shot(150.0)).expect("a marker");
    assert!(n1 > 60 && n2 > 60, "marker lines of {n1} and {n2} pixels");
    assert!(
        x2 > x1 + 20,
        "the marker moves right with H_z: {x1} -> {x2}"
    );
}

#[test]
fn the_benchmark_measures_the_window_renderer() {
    let r = Command::new(env!("CARGO_BIN_EXE_eca-viz"))
        .args([
            "--benchmark",
            "3",
            "--preset",
            "bishop-focused",
            "--view",
            "phase-space",
            "--size",
            "160x100",
        ])
        .output()
        .expect("eca-viz runs");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let out = String::from_utf8_lossy(&r.stdout);
    // The window's renderer options (hardware texture filtering, dithering),
    // not the snapshots' predictable ones.
    assert!(out.contains("renderer=window"), "{out}");
    let field = |k: &str| -> f64 {
        out.split_whitespace()
            .find_map(|w| w.strip_prefix(k))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {k} in {out}"))
    };
    assert!(field("mean_ms=") > 0.0 && field("p99_ms=") >= field("mean_ms="));
    // The lens moved every frame: one rebuild per frame after the first.
    assert!(field("model_rebuilds=") >= 13.0, "{out}");
}

#[test]
fn views_shade_each_pixel_about_once() {
    // A software rasteriser pays per covered pixel: the views draw no
    // background of their own over the panels', and the plots none under
    // their curves. Before, the layout covered 1.9 screens per frame, the
    // phase space 2.3 and the plots 1.8 (with 99k triangles).
    let mut hl = Headless::with_options(1280, 800, Headless::window_options()).expect("adapter");
    for (view, max_cov, max_tris) in [
        (View::Layout, 1.4, 20_000),
        (View::PhaseSpace, 1.3, 20_000),
        (View::Plots, 1.5, 75_000),
    ] {
        let mut app = ExplorerApp::new(state("bishop-focused", view), Some(&hl.render_state));
        let mut f = hl.frame(&mut app, 1.0 / 60.0).expect("frame");
        for _ in 0..2 {
            f = hl.frame(&mut app, 1.0 / 60.0).expect("frame");
        }
        assert!(
            f.coverage <= max_cov && f.triangles <= max_tris,
            "{view:?}: coverage {:.2}, {} triangles",
            f.coverage,
            f.triangles
        );
    }
}

/// Pixels of the lower right part of `img` (the plots of the fit view,
/// right of the side panel, below the fitted values) that have one of the
/// sub-views' colours.
fn series_pixels(img: &image::RgbaImage) -> usize {
    let (w, h) = img.dimensions();
    let palette: Vec<[u8; 3]> = (0..10)
        .map(|i| {
            let c = camera_color(i);
            [c.r(), c.g(), c.b()]
        })
        .collect();
    let mut n = 0;
    for y in h / 4..h {
        for x in w * 7 / 20..w {
            let p = rgb(img.get_pixel(x, y));
            if palette.iter().any(|&c| close(p, c)) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn the_fit_screenshot_draws_measured_and_fitted_properties() {
    use eca_fit::rays;
    let dir = tempfile::tempdir().expect("temp dir");
    let (truth, _) = (
        eca_io::config::load_preset("lytro-f01")
            .expect("preset")
            .0
            .as_micro_lens()
            .cloned()
            .expect("a micro-lens preset"),
        (),
    );
    let opts = rays::SimulateOptions {
        displacements: rays::linspace(0.0, 10.0, 6),
        ..Default::default()
    };
    let r = rays::simulate(&truth.validate().expect("valid"), &opts).expect("rays");
    let mut bytes = Vec::new();
    {
        let mut out = eca_io::csv::CsvOut::new(Box::new(&mut bytes));
        rays::write_csv(&mut out, &r).expect("CSV");
        out.finish().expect("CSV");
    }
    let csv = dir.path().join("rays.csv");
    std::fs::write(&csv, bytes).expect("write");

    let out = dir.path().join("fit.png");
    let csv_arg = csv.to_str().expect("utf-8 path");
    let run = screenshot_cli(
        &[
            "--preset",
            "lytro-f01",
            "--rays",
            csv_arg,
            "--size",
            "1000x700",
        ],
        &out,
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        !String::from_utf8_lossy(&run.stderr).contains("cannot fit"),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let img = image::open(&out).expect("a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (1000, 700));
    let with_fit = series_pixels(&img);

    // The same view without a rays file: no sub-view colours.
    let empty = dir.path().join("empty.png");
    let run = screenshot_cli(
        &[
            "--preset",
            "lytro-f01",
            "--view",
            "fit",
            "--size",
            "1000x700",
        ],
        &empty,
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let without = series_pixels(&image::open(&empty).expect("a PNG").to_rgba8());
    assert!(
        with_fit > 500 && without < 20,
        "sub-view coloured pixels: {with_fit} with the fit, {without} without"
    );

    // A bad file: still a picture, and the error on stderr.
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "not a rays file\n").expect("write");
    let run = screenshot_cli(
        &[
            "--preset",
            "lytro-f01",
            "--rays",
            bad.to_str().expect("utf-8"),
            "--size",
            "400x300",
        ],
        &dir.path().join("bad.png"),
    );
    assert!(run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("cannot fit"));
}

/// The four general designs of the paper's Fig. 3.
const FIG_3: [&str; 4] = [
    "camera-array",
    "programmable-aperture",
    "external-lens-array",
    "kaleidocamera",
];

fn design_state(preset: &str, view: View) -> State {
    let (d, _) = eca_io::config::load_preset(preset).expect("preset");
    let mut s = State::for_description(d, preset);
    s.view = view;
    s
}

/// Pixels of `rect` that differ clearly from its most common colour (the
/// background).
fn drawn_pixels(img: &image::RgbaImage, rect: egui::Rect) -> usize {
    let (w, h) = img.dimensions();
    let xs = (rect.left().max(0.0) as u32)..(rect.right().min(w as f32) as u32);
    let ys = (rect.top().max(0.0) as u32)..(rect.bottom().min(h as f32) as u32);
    let mut counts = std::collections::HashMap::new();
    for y in ys.clone() {
        for x in xs.clone() {
            *counts.entry(rgb(img.get_pixel(x, y))).or_insert(0usize) += 1;
        }
    }
    let bg = counts
        .iter()
        .max_by_key(|(_, n)| **n)
        .map(|(c, _)| *c)
        .unwrap_or([0, 0, 0]);
    counts
        .iter()
        .filter(|(c, _)| c.iter().zip(bg).any(|(a, b)| a.abs_diff(b) > 24))
        .map(|(_, n)| n)
        .sum()
}

#[test]
fn the_fig_3_designs_render_their_layout() {
    let mut hl = Headless::new(900, 600).expect("a software adapter (see HEADLESS.md)");
    for name in FIG_3 {
        let mut app = ExplorerApp::new(design_state(name, View::Layout), Some(&hl.render_state));
        let img = hl.screenshot(&mut app, 4).expect("rendered");
        assert_eq!(img.dimensions(), (900, 600));
        assert!(
            app.derived.error.is_none(),
            "{name}: {:?}",
            app.derived.error
        );
        let g = app.general().expect("a design model");
        assert!(!g.is_empty(), "{name}: cameras");
        let rect = app.view_rect().expect("drawn");
        // The scene, above the read-out and scale bars at the bottom.
        let scene =
            egui::Rect::from_min_max(rect.min, egui::pos2(rect.right(), rect.bottom() - 100.0));
        let area = (scene.width() * scene.height()) as usize;
        let drawn = drawn_pixels(&img, scene);
        assert!(
            drawn > area / 100,
            "{name}: only {drawn} of {area} view pixels are drawn"
        );
        // The sensor: dark pixels along it, at z = sensor_z.
        let t = layout::Xform::new(rect, &app.state.layout);
        let zs = g.design.sensor_z();
        let half = 0.5 * g.design.x().pixel_pitch * g.design.x().pixels as f64;
        let dark = [-0.6, -0.3, 0.3, 0.6]
            .iter()
            .filter(|&&f| {
                let (sx, sy) = t.screen(zs, f * half);
                let p = rgb(img.get_pixel(sx.round() as u32, sy.round() as u32));
                p.iter().all(|&c| c < 110)
            })
            .count();
        assert!(dark >= 2, "{name}: the sensor is not drawn at z = {zs}");
    }
}

#[test]
fn the_screenshot_command_renders_a_design() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("kaleido.png");
    let r = screenshot_cli(
        &[
            "--preset",
            "kaleidocamera",
            "--view",
            "layout",
            "--size",
            "900x600",
        ],
        &out,
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let img = image::open(&out).expect("a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (900, 600));
    let full = egui::Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(900.0, 600.0));
    assert!(drawn_pixels(&img, full) > 5000);
    // The other views of a design render too (a note where a quantity has
    // no meaning for it).
    for view in ["phase-space", "plots", "fit"] {
        let out = dir.path().join(format!("{view}.png"));
        let r = screenshot_cli(
            &[
                "--preset",
                "camera-array",
                "--view",
                view,
                "--size",
                "900x600",
            ],
            &out,
        );
        assert!(
            r.status.success(),
            "{view}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        assert!(out.exists(), "{view}");
    }
}

/// A camera whose main lens is a prescription: the layout view draws the
/// selected camera's real rays (docs/validity.md) in their colour, and not
/// when the overlay is off.
#[test]
fn the_layout_overlays_real_rays_through_a_prescription() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (d, _) = eca_io::config::load_file(&root.join("assets/cameras/achromat-focused.toml"))
        .expect("the example camera");
    let spec = d.as_micro_lens().cloned().expect("a micro-lens camera");
    let mut hl = Headless::new(900, 600).expect("a software adapter (see HEADLESS.md)");
    let near = |p: &image::Rgba<u8>| {
        let c = layout::REAL_RAY_COLOR;
        [c.r(), c.g(), c.b()]
            .iter()
            .zip(rgb(p))
            .all(|(a, b)| a.abs_diff(b) < 40)
    };
    let mut count = |on: bool| {
        let mut s = State::for_spec(spec.clone(), "achromat-focused");
        s.view = View::Layout;
        s.selected_camera = Some(100);
        s.layout.show_real_rays = on;
        let mut app = ExplorerApp::new(s, Some(&hl.render_state));
        let img = hl.screenshot(&mut app, 4).expect("rendered");
        assert!(app.derived.error.is_none(), "{:?}", app.derived.error);
        img.pixels().filter(|p| near(p)).count()
    };
    let (on, off) = (count(true), count(false));
    assert!(
        on > 200 && off < 20,
        "real-ray pixels: {on} with the overlay, {off} without"
    );
}

/// The 3D view's projection of a camera centre lands where the model puts
/// it: seen from behind the sensor (orthographic), the selected camera's
/// centre on P_W is nearer the eye than every other camera's field of view,
/// and the pixels the wgpu line pipeline draws there have the selection's
/// colour.
#[test]
fn the_3d_view_draws_a_camera_centre_where_the_model_puts_it() {
    let mut hl = Headless::new(1100, 720).expect("a software adapter");
    let mut s = state("raytrix-multifocus", View::Space);
    let lens = 30 * 180 + 30;
    s.lattice.selected = Some(lens);
    s.space.yaw = -90.0;
    s.space.pitch = 0.0;
    s.space.orthographic = true;
    s.space.show_point = false;
    s.space.show_dof = false;
    let mut app = ExplorerApp::new(s, Some(&hl.render_state));
    let img = hl.screenshot(&mut app, 4).expect("rendered");
    assert!(app.space_frame.gpu, "drawn by the wgpu pipeline");
    let pose = app.space_frame.pose.expect("a pose");
    let lattice = app
        .model()
        .and_then(|m| m.lattice.clone())
        .expect("a two-dimensional ECA");
    let cam = lattice
        .camera(lens as usize)
        .expect("camera of lens (30, 30)");
    let ((x, y), plane) = cam.centre();
    let z = plane.finite().expect("a focused camera's centre is finite");
    let p = pose.screen([x, y, z]).expect("in front of the eye");
    let rect = app.view_rect().expect("drawn");
    assert!(rect.contains(p), "{p:?} outside {rect:?}");
    assert!(
        (p - rect.center()).length() > 60.0,
        "an off-axis camera, away from the axis"
    );
    let want = eca_viz::views::MARKER_COLOR;
    let want = [want.r(), want.g(), want.b()];
    let near = |dx: i32, dy: i32| {
        let (px, py) = (p.x.round() as i32 + dx, p.y.round() as i32 + dy);
        close(rgb(img.get_pixel(px as u32, py as u32)), want)
    };
    let hits = (-2..=2)
        .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
        .filter(|&(dx, dy)| near(dx, dy))
        .count();
    assert!(hits >= 5, "{hits} marker pixels around {p:?}");
    // Elsewhere on P_W (half-way to the next drawn camera) it is not.
    let q = lattice
        .camera((30 * 180 + 37) as usize)
        .expect("another lens");
    let ((x2, y2), _) = q.centre();
    let m = pose
        .screen([0.5 * (x + x2), 0.5 * (y + y2), z])
        .expect("in front");
    let far = close(
        rgb(img.get_pixel(m.x.round() as u32, m.y.round() as u32)),
        want,
    );
    assert!(!far, "the marker colour is local to the centre");
}
