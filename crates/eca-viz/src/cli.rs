//! The command line of `eca-viz`: arguments → initial state → window,
//! headless screenshot or frame-time benchmark.

use std::path::PathBuf;

use clap::Parser;
use eca_core::Description;

use crate::app::ExplorerApp;
use crate::headless::Headless;
use crate::state::{State, View};

/// `eca-viz`: the desktop explorer of Equivalent Camera Arrays.
#[derive(Clone, Debug, Parser)]
#[command(name = "eca-viz", version, about)]
pub struct Args {
    /// Start from an embedded preset (e.g. bishop-focused).
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// Start from a TOML or JSON config file.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override a parameter, `section.key=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// The view to show: layout, phase-space, plots, fit, lattice or 3d.
    #[arg(long, value_parser = parse_view)]
    pub view: Option<View>,
    /// Render the view offscreen to this PNG and exit (no window).
    #[arg(long, value_name = "PNG")]
    pub screenshot: Option<PathBuf>,
    /// Image size for --screenshot and --benchmark, `WxH` (default 1280x800).
    #[arg(long, value_parser = parse_size, value_name = "WxH")]
    pub size: Option<(u32, u32)>,
    /// Fit the design's main lens to this rays CSV (as `eca fit --rays`)
    /// and show the fit view (unless --view says otherwise).
    #[arg(long, value_name = "FILE")]
    pub rays: Option<PathBuf>,
    /// Highlight this virtual camera (in the Lattice and 3D views of a
    /// two-dimensional camera, the camera of its two-dimensional ECA).
    #[arg(long, value_name = "INDEX")]
    pub select: Option<u32>,
    /// The 3D view's camera pose: `YAW,PITCH` in degrees, optionally
    /// followed by `,ortho` for the orthographic projection (e.g. `35,20` or
    /// `0,0,ortho`, the side view); the distance is fitted to the scene.
    #[arg(long, value_parser = parse_pose, value_name = "YAW,PITCH[,ortho]")]
    pub pose: Option<(f64, f64, bool)>,
    /// Magnify the Lattice and 3D views' first fit by this factor (about the
    /// sensor's centre and the scene's centre; 1 to 10⁶).
    #[arg(long, value_parser = parse_zoom, value_name = "FACTOR")]
    pub zoom: Option<f64>,
    /// Show this row, column or cut of a two-dimensional camera's ECA in
    /// the Layout and Phase space views instead of its x section: `row:J`,
    /// `column:I`, or `cut:I,J:M,N`, the lattice line through (I, J) along
    /// the step [M, N] (lens indices per lens; pixel offsets, 0 at the
    /// centre, for sub-aperture cameras), as the Lattice view chooses it.
    #[arg(long, value_parser = parse_section, value_name = "row:J|column:I|cut:I,J:M,N")]
    pub section: Option<eca_core::lattice_eca::Section>,
    /// Start with the main-lens animation playing.
    #[arg(long)]
    pub play: bool,
    /// Measure N headless frames with the main lens animating and print the
    /// mean and 99th-percentile frame time.
    #[arg(long, value_name = "FRAMES")]
    pub benchmark: Option<usize>,
    /// Benchmark with the snapshots' predictable renderer options (texture
    /// filtering in the shader) instead of the window's.
    #[arg(long, hide = true)]
    pub predictable: bool,
    /// Window mode: save a screenshot of the real window after --frames
    /// frames, then close (smoke test under Xvfb).
    #[arg(long, value_name = "PNG", hide = true)]
    pub window_screenshot: Option<PathBuf>,
    /// Frames before --window-screenshot.
    #[arg(long, default_value_t = 5, hide = true)]
    pub frames: u32,
}

fn parse_view(s: &str) -> Result<View, String> {
    View::parse(s).ok_or_else(|| {
        let names: Vec<&str> = View::ALL.iter().map(|v| v.as_str()).collect();
        format!("unknown view `{s}`; allowed: {}", names.join(", "))
    })
}

fn parse_pose(s: &str) -> Result<(f64, f64, bool), String> {
    let bad = || {
        format!(
            "pose `{s}` is not YAW,PITCH[,ortho] (degrees; pitch in -89..=89), e.g. 35,20 or 0,0,ortho"
        )
    };
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let (yaw, pitch, ortho) = match parts.as_slice() {
        [y, p] => (y, p, false),
        [y, p, "ortho"] => (y, p, true),
        [y, p, "perspective"] => (y, p, false),
        _ => return Err(bad()),
    };
    let yaw: f64 = yaw.parse().map_err(|_| bad())?;
    let pitch: f64 = pitch.parse().map_err(|_| bad())?;
    if !yaw.is_finite() || !(-89.0..=89.0).contains(&pitch) {
        return Err(bad());
    }
    Ok((yaw, pitch, ortho))
}

fn parse_section(s: &str) -> Result<eca_core::lattice_eca::Section, String> {
    use eca_core::lattice_eca::{Cut, Section};
    let bad = || {
        format!(
            "section `{s}` is not row:J, column:I or cut:I,J:M,N (integers: a cut through \
             lens or offset (I, J) along the lattice step [M, N])"
        )
    };
    let (kind, rest) = s.split_once(':').ok_or_else(bad)?;
    let int = |t: &str| t.trim().parse::<i64>().map_err(|_| bad());
    let pair = |t: &str| {
        let (a, b) = t.split_once(',').ok_or_else(bad)?;
        Ok::<_, String>((int(a)?, int(b)?))
    };
    match kind.trim() {
        "row" => Ok(Section::Row(int(rest)?)),
        "column" => Ok(Section::Column(int(rest)?)),
        "cut" => {
            let (through, step) = rest.split_once(':').ok_or_else(bad)?;
            Cut::new(pair(through)?, pair(step)?)
                .map(Section::Cut)
                .map_err(|e| format!("section `{s}`: {e}"))
        }
        _ => Err(bad()),
    }
}

fn parse_zoom(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if (1.0..=1e6).contains(&v) => Ok(v),
        _ => Err(format!("zoom `{s}` is out of range: allowed 1 to 1e6")),
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("size `{s}` is not WxH (e.g. 1280x800)");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(format!(
            "size `{s}` is out of range: allowed 16..=8192 on each side"
        ));
    }
    Ok((w, h))
}

/// Applies the arguments to `base`: a new design (preset or file, then the
/// overrides), the view, the selection, the animation.
pub fn apply(args: &Args, mut base: State) -> Result<State, String> {
    let source = match (&args.preset, &args.config) {
        (Some(p), _) => Some(eca_io::config::load_preset(p).map(|(d, _)| (d, p.clone()))),
        (None, Some(f)) => Some(eca_io::config::load_file(f).map(|(d, _)| (d, String::new()))),
        (None, None) => None,
    };
    if let Some(r) = source {
        let (desc, preset) = r.map_err(|e| e.message().to_owned())?;
        let keep = base.clone();
        base = State::for_description(desc, &preset);
        base.physical_focal_length = keep.physical_focal_length;
        base.view = keep.view;
        base.config_path = keep.config_path;
        base.export_path = keep.export_path;
        if let Some(f) = &args.config {
            base.config_path = f.display().to_string();
        }
    }
    if !args.sets.is_empty() {
        let mut desc = match &base.design {
            Some(d) => Description::Design(d.clone()),
            None => Description::MicroLens(base.spec.clone()),
        };
        for s in &args.sets {
            eca_io::config::apply_set(&mut desc, s).map_err(|e| e.message().to_owned())?;
        }
        match desc {
            Description::Design(d) => base.design = Some(d),
            Description::MicroLens(spec) => base.spec = spec,
        }
    }
    if !args.sets.is_empty() {
        base.layout.needs_fit = true;
    }
    if let Some(r) = &args.rays {
        base.rays_path = r.display().to_string();
        base.view = View::Fit;
    }
    if let Some(v) = args.view {
        base.view = v;
    }
    if let Some(i) = args.select {
        base.selected_camera = Some(i);
        base.lattice.selected = Some(u64::from(i));
    }
    if let Some((yaw, pitch, ortho)) = args.pose {
        base.space.yaw = yaw;
        base.space.pitch = pitch;
        base.space.orthographic = ortho;
        base.space.needs_fit = true;
    }
    if let Some(z) = args.zoom {
        base.lattice.fit_zoom = Some(z);
        base.lattice.needs_fit = true;
        base.space.fit_zoom = Some(z);
        base.space.needs_fit = true;
    }
    if let Some(section) = args.section {
        base.lattice.section = Some(section);
    }
    if args.play {
        base.animation.playing = true;
    }
    Ok(base)
}

/// Runs the fit of `--rays` (once, before the first frame), keeping the
/// view the arguments chose.
fn fit_rays(args: &Args, app: &mut ExplorerApp) {
    if let Some(r) = &args.rays {
        let view = app.state.view;
        app.load_rays(r);
        app.state.view = view;
    }
}

fn size(args: &Args) -> (u32, u32) {
    args.size.unwrap_or((1280, 800))
}

/// Writes one line on stderr, ignoring a closed or full stderr (a message
/// nobody can read never ends the program; `eprintln!` would panic).
pub fn stderr_line(message: impl std::fmt::Display) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{message}");
}

/// Renders the screenshot of `args` offscreen.
pub fn screenshot(args: &Args, path: &std::path::Path) -> anyhow::Result<()> {
    let state = apply(args, State::default()).map_err(anyhow::Error::msg)?;
    let (w, h) = size(args);
    let mut hl = Headless::new(w, h)?;
    let mut app = ExplorerApp::new(state, Some(&hl.render_state));
    fit_rays(args, &mut app);
    let img = hl.screenshot(&mut app, 4)?;
    if let Some(e) = &app.derived.error {
        stderr_line(format_args!("eca-viz: warning: invalid design: {e}"));
    }
    if let Some(Err(e)) = app.fit.as_ref().map(|f| &f.result) {
        stderr_line(format_args!("eca-viz: warning: cannot fit: {e}"));
    }
    img.save(path)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    Ok(())
}

/// Runs the frame-time benchmark and prints the result.
pub fn benchmark(args: &Args, frames: usize) -> anyhow::Result<()> {
    let mut state = apply(args, State::default()).map_err(anyhow::Error::msg)?;
    state.animation.playing = true;
    let (w, h) = size(args);
    // The window's renderer options, not the snapshots' predictable ones
    // (unless asked for, to compare).
    let options = if args.predictable {
        eframe::egui_wgpu::RendererOptions::PREDICTABLE
    } else {
        Headless::window_options()
    };
    let mut hl = Headless::with_options(w, h, options)?;
    let mut app = ExplorerApp::new(state, Some(&hl.render_state));
    let b = hl.benchmark(&mut app, 10, frames.max(1))?;
    use std::io::Write;
    // A closed stdout loses the line, nothing else.
    let _ = writeln!(
        std::io::stdout().lock(),
        "view={} size={w}x{h} frames={} mean_ms={:.2} p99_ms={:.2} max_ms={:.2} \
         cpu_mean_ms={:.2} cpu_p99_ms={:.2} gpu_wait_mean_ms={:.2} blank_frame_mean_ms={:.2} triangles={:.0} coverage={:.2} process_cpu_ms={} \
         model_rebuilds={} renderer={} adapter={}",
        app.state.view.as_str(),
        b.total.frames,
        b.total.mean,
        b.total.p99,
        b.total.max,
        b.cpu.mean,
        b.cpu.p99,
        b.gpu_mean,
        b.blank.mean,
        b.triangles_mean,
        b.coverage_mean,
        b.process_cpu
            .map_or("n/a".to_owned(), |v| format!("{v:.1}")),
        app.derived.rebuilds,
        if args.predictable {
            "predictable"
        } else {
            "window"
        },
        hl.adapter_info()
    );
    Ok(())
}

/// The window's first state: the persisted one (design, view, settings of
/// the last run) with the arguments applied on top, or `fallback` (the
/// arguments on the default state) when nothing was persisted.
pub fn initial_state(args: &Args, persisted: Option<State>, fallback: State) -> State {
    match persisted {
        Some(p) => apply(args, p).unwrap_or(fallback),
        None => fallback,
    }
}

/// Opens the window.
pub fn window(args: &Args) -> anyhow::Result<()> {
    // Check the arguments before opening anything.
    let fallback = apply(args, State::default()).map_err(anyhow::Error::msg)?;
    let (w, h) = size(args);
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("ECA explorer")
            .with_inner_size([w as f32, h as f32])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    let args2 = args.clone();
    eframe::run_native(
        "eca-viz",
        options,
        Box::new(move |cc| {
            let persisted = cc
                .storage
                .and_then(|s| eframe::get_value::<State>(s, eframe::APP_KEY));
            let state = initial_state(&args2, persisted, fallback);
            let mut app = ExplorerApp::from_creation_context(cc, Some(state));
            fit_rays(&args2, &mut app);
            if let Some(p) = &args2.window_screenshot {
                app.auto_screenshot(p.clone(), args2.frames);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

/// Runs the command line.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(n) = args.benchmark {
        return benchmark(&args, n);
    }
    if let Some(p) = args.screenshot.clone() {
        return screenshot(&args, &p);
    }
    window(&args)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(v: &[&str]) -> Args {
        Args::parse_from(std::iter::once("eca-viz").chain(v.iter().copied()))
    }

    #[test]
    fn arguments_build_the_state() {
        let s = apply(
            &args(&[
                "--preset",
                "bishop-afocal",
                "--view",
                "plots",
                "--set",
                "main_lens.position=120",
            ]),
            State::default(),
        )
        .unwrap();
        assert_eq!(s.view, View::Plots);
        assert_eq!(s.preset, "bishop-afocal");
        assert_eq!(s.spec.main_lens.as_ref().map(|m| m.position), Some(120.0));
        let e = apply(&args(&["--preset", "bishop-focussed"]), State::default()).unwrap_err();
        assert!(e.contains("bishop-focused"), "{e}");
        assert!(Args::try_parse_from(["eca-viz", "--size", "10x10"]).is_err());
        assert!(Args::try_parse_from(["eca-viz", "--view", "map"]).is_err());
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        // --rays shows the fit view unless --view says otherwise.
        let s = apply(&args(&["--rays", "r.csv"]), State::default()).unwrap();
        assert_eq!((s.view, s.rays_path.as_str()), (View::Fit, "r.csv"));
        let s = apply(
            &args(&["--rays", "r.csv", "--view", "plots"]),
            State::default(),
        )
        .unwrap();
        assert_eq!(s.view, View::Plots);
        assert_eq!(View::parse("fit"), Some(View::Fit));
        assert_eq!(View::parse("3d"), Some(View::Space));
        assert_eq!(View::parse("lattice"), Some(View::Lattice));
        let s = apply(
            &args(&["--view", "3d", "--pose", "0,0,ortho"]),
            State::default(),
        )
        .unwrap();
        assert_eq!(
            (s.space.yaw, s.space.pitch, s.space.orthographic),
            (0.0, 0.0, true)
        );
        assert!(Args::try_parse_from(["eca-viz", "--pose", "0,90"]).is_err());
        assert!(Args::try_parse_from(["eca-viz", "--pose", "x,1"]).is_err());
        let s = apply(&args(&["--zoom", "4"]), State::default()).unwrap();
        assert_eq!(
            (s.lattice.fit_zoom, s.space.fit_zoom),
            (Some(4.0), Some(4.0))
        );
        assert!(Args::try_parse_from(["eca-viz", "--zoom", "0.5"]).is_err());
        let s = apply(&args(&["--section", "column:12"]), State::default()).unwrap();
        assert_eq!(
            s.lattice.section,
            Some(eca_core::lattice_eca::Section::Column(12))
        );
        let s = apply(&args(&["--section", "cut:136,40:-2,-2"]), State::default()).unwrap();
        let cut = eca_core::lattice_eca::Cut::new((136, 40), (1, 1)).unwrap();
        assert_eq!(
            s.lattice.section,
            Some(eca_core::lattice_eca::Section::Cut(cut))
        );
        for bad in [
            "row",
            "row:x",
            "diagonal:3",
            "row:1.5",
            "cut:1,2",
            "cut:1,2:0,0",
            "cut:1:1,1",
            "cut:1,2:1,x",
        ] {
            assert!(
                Args::try_parse_from(["eca-viz", "--section", bad]).is_err(),
                "{bad}"
            );
        }
    }

    #[test]
    fn design_presets_and_their_overrides_build_the_state() {
        let s = apply(
            &args(&["--preset", "kaleidocamera", "--set", "main.1.position=220"]),
            State::default(),
        )
        .unwrap();
        let d = s.design.as_ref().expect("a design");
        assert_eq!(d.main[1].position, 220.0);
        assert_eq!(s.preset, "kaleidocamera");
        // A micro-lens preset after a design clears it.
        let s = apply(&args(&["--preset", "bishop-focused"]), s).unwrap();
        assert!(s.design.is_none());
        let e = apply(
            &args(&["--preset", "camera-array", "--set", "mla.pitch=1"]),
            State::default(),
        )
        .unwrap_err();
        assert!(e.contains("mla.pitch"), "{e}");
    }

    #[test]
    fn the_window_starts_from_the_persisted_state() {
        let mut saved = State::for_spec(eca_core::CameraSpec::table_i_afocal(), "bishop-afocal");
        saved.view = View::PhaseSpace;
        let none = args(&[]);
        let fallback = apply(&none, State::default()).unwrap();
        let s = initial_state(&none, Some(saved.clone()), fallback.clone());
        assert_eq!(s, saved);
        // A preset on the command line replaces the design, keeps the view.
        let a = args(&["--preset", "bishop-focused"]);
        let s = initial_state(&a, Some(saved), fallback.clone());
        assert_eq!(s.preset, "bishop-focused");
        assert_eq!(s.spec, eca_core::CameraSpec::table_i_focused());
        assert_eq!(s.view, View::PhaseSpace);
        assert_eq!(initial_state(&none, None, fallback.clone()), fallback);
    }
}
