//! PNG heat maps of field properties (`eca map -o map.png`): a figure with
//! a title naming the camera and the quantity, axes in mm and a colour bar
//! with the quantity's name and unit.
//!
//! Layout: z runs left to right, x bottom to top (the orientation of the
//! paper's figures). Colour: a perceptually ordered ramp from dark blue
//! through teal and green to yellow over the finite values (linear, or
//! logarithmic with `--log`); infinite values are white, undefined ones dark
//! grey (said under the colour bar).

use std::io::Write;

use eca_core::ExtReal;
use image::ImageEncoder;
use image::codecs::png::PngEncoder;

use crate::error::{CliError, Result};

const UNDEFINED: [u8; 4] = [48, 48, 48, 255];
const INFINITE: [u8; 4] = [255, 255, 255, 255];

/// Anchors of the colour ramp (t = 0, 0.25, 0.5, 0.75, 1).
const RAMP: [[f64; 3]; 5] = [
    [30.0, 20.0, 90.0],
    [40.0, 90.0, 160.0],
    [30.0, 150.0, 140.0],
    [120.0, 200.0, 70.0],
    [250.0, 230.0, 40.0],
];

fn ramp(t: f64) -> [u8; 4] {
    let t = t.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let i = (t.floor() as usize).min(RAMP.len() - 2);
    let f = t - i as f64;
    let c = |k: usize| (RAMP[i][k] + (RAMP[i + 1][k] - RAMP[i][k]) * f).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// RGBA pixels of a map: `values[iz * nx + ix]` row by row in z, as
/// [`eca_core::field::Field::map`] produces them.
pub fn render(values: &[Option<ExtReal>], nx: usize, nz: usize, log: bool) -> Vec<u8> {
    let scale = |v: f64| if log { v.ln() } else { v };
    let usable = |v: f64| !log || v > 0.0;
    let finite = values
        .iter()
        .filter_map(|v| v.and_then(ExtReal::finite))
        .filter(|&v| usable(v))
        .map(scale);
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let mut img = vec![0u8; nx * nz * 4];
    for iz in 0..nz {
        for ix in 0..nx {
            let colour = match values.get(iz * nx + ix).copied().flatten() {
                None => UNDEFINED,
                Some(ExtReal::Finite(v)) if usable(v) => ramp((scale(v) - lo) / span),
                Some(ExtReal::Finite(_)) => UNDEFINED,
                Some(_) => INFINITE,
            };
            let row = nx - 1 - ix;
            let at = (row * nz + iz) * 4;
            img[at..at + 4].copy_from_slice(&colour);
        }
    }
    img
}

/// What a figure shows.
pub struct Figure<'a> {
    /// The title (the camera and the quantity).
    pub title: &'a str,
    /// The colour bar's label, with the unit.
    pub label: &'a str,
    /// Range of the vertical axis (mm; x of an x–z map).
    pub x: (f64, f64),
    /// Range of the horizontal axis (mm; z of an x–z map).
    pub z: (f64, f64),
    /// The axes' names with their unit: `(horizontal, vertical)`, e.g.
    /// `("z (mm)", "x (mm)")`.
    pub axes: (&'a str, &'a str),
    /// Logarithmic colours.
    pub log: bool,
}

/// The finite range of the values on the colour scale (`ln` with `log`).
fn value_range(values: &[Option<ExtReal>], log: bool) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter_map(|v| v.and_then(ExtReal::finite))
        .filter(|&v| !log || v > 0.0)
        .map(|v| if log { v.ln() } else { v })
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        (0.0, 1.0)
    } else if lo == hi {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// Renders the map `values` (`nx × nz`, as [`render`]) into an RGB figure:
/// the heat map on axes, a colour bar, a title. Returns the pixels and the
/// figure's width and height.
pub fn figure(
    values: &[Option<ExtReal>],
    nx: usize,
    nz: usize,
    fig: &Figure<'_>,
) -> Result<(Vec<u8>, u32, u32)> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| CliError::failure(format!("drawing the PNG map: {e}"));
    // The map keeps at least one figure pixel per sample.
    let pw = nz.clamp(480, 4096) as u32;
    let ph = nx.clamp(320, 4096) as u32;
    let (w, h) = (pw + 90 + 150, ph + 50 + 60);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let (lo, hi) = value_range(values, fig.log);
    let areas = {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::HACK_REGULAR,
        );
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (left, right) = root.split_horizontally(w - 150);
        let mut chart = ChartBuilder::on(&left)
            .caption(fig.title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(42)
            .y_label_area_size(72)
            .build_cartesian_2d(fig.z.0..fig.z.1, fig.x.0..fig.x.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(fig.axes.0)
            .y_desc(fig.axes.1)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(&e))?;
        let plot = chart.plotting_area().get_pixel_range();
        let log = fig.log;
        let mut bar = ChartBuilder::on(&right)
            .margin_top(36)
            .margin_bottom(50)
            .margin_left(8)
            .margin_right(8)
            .right_y_label_area_size(96)
            .build_cartesian_2d(0f64..1f64, lo..hi)
            .map_err(|e| err(&e))?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(fig.label)
            .y_label_formatter(&|v| short(if log { v.exp() } else { *v }))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(&e))?;
        let bar_px = bar.plotting_area().get_pixel_range();
        right
            .draw(&Text::new(
                "white: infinite",
                (4, h as i32 - 36),
                ("sans-serif", 12),
            ))
            .map_err(|e| err(&e))?;
        right
            .draw(&Text::new(
                "grey: undefined",
                (4, h as i32 - 20),
                ("sans-serif", 12),
            ))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
        (plot, bar_px)
    };
    let rgba = render(values, nx, nz, fig.log);
    let (px, py) = areas.0;
    let (pw, ph) = ((px.end - px.start).max(1), (py.end - py.start).max(1));
    for y in py.clone() {
        for x in px.clone() {
            // Nearest sample: image column = z index, row = x index from the top.
            let iz = ((x - px.start) as usize * nz / pw as usize).min(nz - 1);
            let row = ((y - py.start) as usize * nx / ph as usize).min(nx - 1);
            let src = (row * nz + iz) * 4;
            let dst = ((y as u32 * w + x as u32) * 3) as usize;
            buf[dst..dst + 3].copy_from_slice(&rgba[src..src + 3]);
        }
    }
    let (bx, by) = areas.1;
    let bh = (by.end - by.start).max(1);
    for y in by.clone() {
        let t = 1.0 - (y - by.start) as f64 / bh as f64;
        let c = ramp(t);
        for x in bx.clone() {
            let dst = ((y as u32 * w + x as u32) * 3) as usize;
            buf[dst..dst + 3].copy_from_slice(&c[..3]);
        }
    }
    Ok((buf, w, h))
}

/// A tick label: four significant digits, no trailing zeros.
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e5).contains(&v.abs()) {
        return format!("{v:.2e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.into()
    }
}

/// Encodes an RGB figure into `out`.
pub fn write_figure_png(out: &mut dyn Write, rgb: &[u8], w: u32, h: u32) -> Result<()> {
    PngEncoder::new(out)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| CliError::failure(format!("writing the PNG map: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figure_has_the_map_and_the_colour_bar() {
        let v: Vec<_> = (0..40 * 60)
            .map(|k| Some(ExtReal::Finite(k as f64)))
            .collect();
        let fig = Figure {
            title: "baseline (mm) — test",
            label: "baseline (mm)",
            x: (-1.0, 1.0),
            z: (0.0, 10.0),
            axes: ("z (mm)", "x (mm)"),
            log: false,
        };
        let (rgb, w, h) = figure(&v, 40, 60, &fig).unwrap();
        assert_eq!(rgb.len(), (w * h * 3) as usize);
        assert!(w > 480 && h > 320);
        // Both ends of the ramp appear (map and bar), and text/axes in black.
        let has = |c: [u8; 4]| rgb.chunks(3).any(|p| p == &c[..3]);
        assert!(has(ramp(0.0)) && has(ramp(1.0)));
        assert!(rgb.chunks(3).any(|p| p[0] < 40 && p[1] < 40 && p[2] < 40));
    }

    #[test]
    fn colours_follow_the_values() {
        let v = [
            Some(ExtReal::Finite(0.0)),
            Some(ExtReal::Finite(1.0)),
            None,
            Some(ExtReal::PosInfinity),
        ];
        // nx = 2, nz = 2: (iz 0: ix 0, 1), (iz 1: ix 0, 1).
        let img = render(&v, 2, 2, false);
        // Row 1 (bottom) holds ix = 0: iz 0 → value 0 (ramp start), iz 1 → undefined.
        assert_eq!(&img[8..12], &ramp(0.0));
        assert_eq!(&img[12..16], &UNDEFINED);
        // Row 0 (top) holds ix = 1: iz 0 → 1 (ramp end), iz 1 → infinite.
        assert_eq!(&img[0..4], &ramp(1.0));
        assert_eq!(&img[4..8], &INFINITE);
    }
}
