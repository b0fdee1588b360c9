//! PNG heat maps of field properties (`eca map -o map.png`).
//!
//! Layout: z runs left to right, x bottom to top (the orientation of the
//! paper's figures). Colour: a perceptually ordered ramp from dark blue
//! through teal and green to yellow over the finite values (linear, or
//! logarithmic with `--log`); infinite values are white, undefined ones dark
//! grey.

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

/// Encodes RGBA pixels (`nz` wide, `nx` high) as PNG into `out`.
pub fn write_png(out: &mut dyn Write, rgba: &[u8], nx: usize, nz: usize) -> Result<()> {
    let (w, h) = (
        u32::try_from(nz).map_err(|_| CliError::input("--nz is too large for a PNG"))?,
        u32::try_from(nx).map_err(|_| CliError::input("--nx is too large for a PNG"))?,
    );
    PngEncoder::new(out)
        .write_image(rgba, w, h, image::ExtendedColorType::Rgba8)
        .map_err(|e| CliError::failure(format!("writing the PNG map: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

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
