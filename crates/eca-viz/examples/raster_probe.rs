//! Where a software rasteriser spends a frame: times headless egui frames
//! of simple scenes (nothing, full-screen rectangles, many small
//! triangles) with the window's renderer options, and prints the wall time,
//! the wait for the rasteriser and the CPU time of the whole process per
//! frame. See "Explorer frame time" in `docs/benchmarks.md`.
//!
//! `cargo run -p eca-viz --example raster_probe -- [WIDTH HEIGHT]`

use eca_viz::headless::{Headless, process_cpu_ms};
use egui::{Color32, Painter, Pos2, Rect, Stroke, pos2, vec2};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let w: u32 = args.next().map_or(Ok(1280), |v| v.parse())?;
    let h: u32 = args.next().map_or(Ok(800), |v| v.parse())?;
    let mut hl = Headless::with_options(w, h, Headless::window_options())?;
    println!("{w}x{h} on {}", hl.adapter_info());
    let full = Rect::from_min_size(Pos2::ZERO, vec2(w as f32, h as f32));
    type Scene = Box<dyn Fn(&Painter)>;
    let scenes: Vec<(&str, Scene)> = vec![
        ("clear only", Box::new(|_| {})),
        (
            "1 opaque full-screen rect",
            Box::new(move |p| {
                p.rect_filled(full, 0.0, Color32::WHITE);
            }),
        ),
        (
            "4 opaque full-screen rects",
            Box::new(move |p| {
                for _ in 0..4 {
                    p.rect_filled(full, 0.0, Color32::WHITE);
                }
            }),
        ),
        (
            "4 translucent full-screen rects",
            Box::new(move |p| {
                for _ in 0..4 {
                    p.rect_filled(full, 0.0, Color32::from_rgba_unmultiplied(200, 100, 0, 40));
                }
            }),
        ),
        (
            "5000 short lines",
            Box::new(|p| {
                for i in 0..5000 {
                    let (x, y) = ((i % 100) as f32 * 10.0, (i / 100) as f32 * 10.0);
                    p.line_segment(
                        [pos2(x, y), pos2(x + 5.0, y + 3.0)],
                        Stroke::new(1.0, Color32::BLACK),
                    );
                }
            }),
        ),
    ];
    for (name, scene) in &scenes {
        let (warmup, frames) = (5, 20);
        let (mut wall, mut wait) = (0.0, 0.0);
        let mut last = None;
        let mut cpu0 = None;
        for k in 0..warmup + frames {
            if k == warmup {
                cpu0 = process_cpu_ms();
            }
            let t = std::time::Instant::now();
            let f = hl.frame_with(1.0 / 60.0, |ui| scene(ui.painter()))?;
            if k >= warmup {
                wall += t.elapsed().as_secs_f64() * 1e3;
                wait += f.gpu_ms;
            }
            last = Some(f);
        }
        let n = frames as f64;
        let cpu = cpu0
            .zip(process_cpu_ms())
            .map_or("n/a".to_owned(), |(a, b)| format!("{:.1}", (b - a) / n));
        let (tris, cov) = last.map_or((0, 0.0), |f| (f.triangles, f.coverage));
        println!(
            "{name:32} wall {:7.2} ms  wait {:7.2} ms  process CPU {cpu:>6} ms  \
             triangles {tris:6}  coverage {cov:.2}",
            wall / n,
            wait / n
        );
    }
    Ok(())
}
