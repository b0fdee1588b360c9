//! Measured against fitted properties per main-lens displacement (the
//! paper's Figs. 15 and 16): the data for any plotting front end
//! ([`plot_data`], used by the explorer) and a PNG ([`render_png`], used by
//! `eca fit --plot`).
//!
//! The PNG has four panels, in the order of [`Property::ALL`]: centre x
//! (top left), centre z (top right), view direction (bottom left), best-focus
//! z (bottom right), each against ΔZ; measured values are squares, the fitted
//! model a line, one colour per sub-view.

use std::io::Write;

use image::ImageEncoder;
use image::codecs::png::PngEncoder;

use super::fit::{FitReport, Property};
use crate::{Error, Result};

/// One sub-view's (or the best-focus plane's) points of a panel, in output
/// units (mm, degrees) against ΔZ (mm).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The sub-view (`None` for the best-focus plane).
    pub subview: Option<u32>,
    /// Extracted values `[ΔZ, value]`.
    pub measured: Vec<[f64; 2]>,
    /// The fitted model sampled over the ΔZ range `[ΔZ, value]`.
    pub fitted: Vec<[f64; 2]>,
}

/// One panel: a kind of property.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The property.
    pub property: Property,
    /// Axis label of the values, with the unit.
    pub label: &'static str,
    /// One series per sub-view (one for the best-focus plane).
    pub series: Vec<Series>,
}

/// The plot data of a fit: one panel per kind of property, the fitted
/// curves sampled at `samples` displacements across the measured range.
pub fn plot_data(report: &FitReport, samples: usize) -> Vec<Panel> {
    let (lo, hi) = report
        .data
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), d| {
            (a.min(d.dz), b.max(d.dz))
        });
    let grid = if lo < hi {
        super::rays::linspace(lo, hi, samples.max(2))
    } else {
        vec![lo]
    };
    Property::ALL
        .iter()
        .map(|&property| {
            let sc = property.output_scale();
            let mut subs: Vec<Option<u32>> = report
                .data
                .iter()
                .filter(|d| d.property == property)
                .map(|d| d.subview)
                .collect();
            subs.sort();
            subs.dedup();
            let series = subs
                .into_iter()
                .map(|subview| Series {
                    subview,
                    measured: report
                        .data
                        .iter()
                        .filter(|d| d.property == property && d.subview == subview)
                        .map(|d| [d.dz, d.measured * sc])
                        .collect(),
                    fitted: grid
                        .iter()
                        .zip(report.model_curve(property, subview, &grid))
                        .filter_map(|(&z, v)| v.map(|v| [z, v * sc]))
                        .collect(),
                })
                .collect();
            let label = match property {
                Property::CentreX => "centre x (mm)",
                Property::CentreZ => "centre z (mm)",
                Property::ViewDirection => "view direction (deg)",
                Property::BestFocusZ => "best-focus z (mm)",
            };
            Panel {
                property,
                label,
                series,
            }
        })
        .collect()
}

const PANEL_W: u32 = 520;
const PANEL_H: u32 = 340;
const LEFT: u32 = 86;
const RIGHT: u32 = 14;
const TOP: u32 = 30;
const BOTTOM: u32 = 46;
const PALETTE: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// A 5×7 bitmap font for the labels (rows top to bottom, bit 4 = left).
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [31, 2, 4, 2, 1, 17, 14],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        '+' => [0, 4, 4, 31, 4, 4, 0],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        'a' => [0, 0, 14, 1, 15, 17, 15],
        'b' => [16, 16, 22, 25, 17, 17, 30],
        'c' => [0, 0, 14, 16, 16, 17, 14],
        'd' => [1, 1, 13, 19, 17, 17, 15],
        'e' => [0, 0, 14, 17, 31, 16, 14],
        'f' => [6, 9, 8, 28, 8, 8, 8],
        'g' => [0, 15, 17, 17, 15, 1, 14],
        'h' => [16, 16, 22, 25, 17, 17, 17],
        'i' => [4, 0, 12, 4, 4, 4, 14],
        'l' => [12, 4, 4, 4, 4, 4, 14],
        'm' => [0, 0, 26, 21, 21, 17, 17],
        'n' => [0, 0, 22, 25, 17, 17, 17],
        'o' => [0, 0, 14, 17, 17, 17, 14],
        'p' => [0, 0, 30, 17, 30, 16, 16],
        'r' => [0, 0, 22, 25, 16, 16, 16],
        's' => [0, 0, 14, 16, 14, 1, 30],
        't' => [8, 8, 28, 8, 8, 9, 6],
        'u' => [0, 0, 17, 17, 17, 19, 13],
        'v' => [0, 0, 17, 17, 17, 10, 4],
        'w' => [0, 0, 17, 17, 21, 21, 10],
        'x' => [0, 0, 17, 10, 4, 10, 17],
        'z' => [0, 0, 31, 2, 4, 8, 31],
        'Z' => [31, 1, 2, 4, 8, 16, 31],
        'D' => [28, 18, 17, 17, 17, 18, 28],
        _ => [0; 7],
    }
}

struct Canvas {
    w: u32,
    h: u32,
    px: Vec<u8>,
}

impl Canvas {
    fn new(w: u32, h: u32) -> Canvas {
        Canvas {
            w,
            h,
            px: vec![255; (w * h * 3) as usize],
        }
    }

    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u32) < self.w && (y as u32) < self.h {
            let at = ((y as u32 * self.w + x as u32) * 3) as usize;
            self.px[at..at + 3].copy_from_slice(&c);
        }
    }

    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3]) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as i64).clamp(1, 10_000);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            self.set(
                (a.0 + (b.0 - a.0) * t).round() as i64,
                (a.1 + (b.1 - a.1) * t).round() as i64,
                c,
            );
        }
    }

    fn square(&mut self, x: f64, y: f64, r: i64, c: [u8; 3]) {
        let (x, y) = (x.round() as i64, y.round() as i64);
        for dy in -r..=r {
            for dx in -r..=r {
                let edge = dx.abs() == r || dy.abs() == r;
                self.set(x + dx, y + dy, if edge { [0, 0, 0] } else { c });
            }
        }
    }

    /// Text with its top-left corner at (x, y); returns the width.
    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) -> i64 {
        for (i, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (16 >> col) != 0 {
                        self.set(x + i as i64 * 6 + col, y + row as i64, c);
                    }
                }
            }
        }
        s.chars().count() as i64 * 6
    }
}

/// Nice tick values covering `[lo, hi]` (about five).
fn ticks(lo: f64, hi: f64) -> (Vec<f64>, f64) {
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (
        (first..=last).take(50).map(|k| k as f64 * step).collect(),
        step,
    )
}

fn tick_label(v: f64, step: f64) -> String {
    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
    if step >= 1e-4 && v.abs() < 1e6 {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.1e}")
    }
}

fn draw_panel(cv: &mut Canvas, ox: i64, oy: i64, panel: &Panel) {
    let all = panel
        .series
        .iter()
        .flat_map(|s| s.measured.iter().chain(&s.fitted))
        .filter(|p| p[0].is_finite() && p[1].is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in all {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    if !(x0 <= x1 && y0 <= y1) {
        return;
    }
    let pad = |a: f64, b: f64| {
        let m = ((b - a) * 0.06).max(1e-9 * (a.abs() + b.abs()).max(1e-12));
        (a - m, b + m)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    let (pw, ph) = (
        (PANEL_W - LEFT - RIGHT) as f64,
        (PANEL_H - TOP - BOTTOM) as f64,
    );
    let (left, top) = (ox as f64 + LEFT as f64, oy as f64 + TOP as f64);
    let map = |p: [f64; 2]| {
        (
            left + (p[0] - x0) / (x1 - x0) * pw,
            top + ph - (p[1] - y0) / (y1 - y0) * ph,
        )
    };
    let grey = [200, 200, 200];
    let black = [0, 0, 0];
    // Ticks, labels and grid.
    let (xt, xs) = ticks(x0, x1);
    for t in xt {
        let (x, _) = map([t, y0]);
        cv.line((x, top), (x, top + ph), grey);
        let s = tick_label(t, xs);
        cv.text(
            x as i64 - s.len() as i64 * 3,
            (top + ph) as i64 + 6,
            &s,
            black,
        );
    }
    let (yt, ys) = ticks(y0, y1);
    for t in yt {
        let (_, y) = map([x0, t]);
        cv.line((left, y), (left + pw, y), grey);
        let s = tick_label(t, ys);
        cv.text(
            left as i64 - 6 - s.len() as i64 * 6,
            y as i64 - 3,
            &s,
            black,
        );
    }
    // Frame.
    cv.line((left, top), (left + pw, top), black);
    cv.line((left, top + ph), (left + pw, top + ph), black);
    cv.line((left, top), (left, top + ph), black);
    cv.line((left + pw, top), (left + pw, top + ph), black);
    // Labels.
    cv.text(left as i64, oy + 10, panel.label, black);
    cv.text(
        (left + pw) as i64 - 42,
        (top + ph) as i64 + 22,
        "DZ (mm)",
        black,
    );
    // Fitted lines, then the measured points.
    for (i, s) in panel.series.iter().enumerate() {
        let c = PALETTE[s.subview.unwrap_or(i as u32) as usize % PALETTE.len()];
        for w in s.fitted.windows(2) {
            cv.line(map(w[0]), map(w[1]), c);
        }
    }
    for (i, s) in panel.series.iter().enumerate() {
        let c = PALETTE[s.subview.unwrap_or(i as u32) as usize % PALETTE.len()];
        for &p in &s.measured {
            let (x, y) = map(p);
            cv.square(x, y, 3, c);
        }
    }
}

/// Renders the panels (two per row) as an RGB image: `(width, height, pixels)`.
pub fn render(panels: &[Panel]) -> (u32, u32, Vec<u8>) {
    let cols = 2u32;
    let rows = (panels.len() as u32).div_ceil(cols).max(1);
    let mut cv = Canvas::new(cols * PANEL_W, rows * PANEL_H);
    for (i, p) in panels.iter().enumerate() {
        let (c, r) = (i as u32 % cols, i as u32 / cols);
        draw_panel(&mut cv, (c * PANEL_W) as i64, (r * PANEL_H) as i64, p);
    }
    (cv.w, cv.h, cv.px)
}

/// Writes the panels as a PNG.
pub fn render_png(out: &mut dyn Write, panels: &[Panel]) -> Result<()> {
    let (w, h, px) = render(panels);
    PngEncoder::new(out)
        .write_image(&px, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::failure(format!("writing the PNG plot: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice() {
        let (t, s) = ticks(0.0, 10.0);
        assert_eq!(s, 2.0);
        assert_eq!(t, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(tick_label(-0.5, 0.1), "-0.5");
    }
}
