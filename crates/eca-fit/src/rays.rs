//! Ray data: the world ray of every pixel, simulated from the first-order
//! model ([`simulate`]) or measured, and its CSV format ([`read_csv`],
//! [`write_csv`]).
//!
//! ## The rays file (CSV, one row per pixel and displacement)
//!
//! | column | meaning |
//! |---|---|
//! | `dz_mm` | main-lens displacement ΔZ (mm) added to its position `H_z` |
//! | `subview` | sub-view index: the ECA camera index of `eca cameras` |
//! | `pixel` | pixel of the sub-view image: rays with the same `pixel` in different sub-views correspond (afocal: the micro-lens index `t`; focused: the pixel's place in its micro-image) |
//! | `sensor_pixel` | sensor pixel index `v` (optional, not used by the extraction) |
//! | `x_mm`, `z_mm` | a point of the ray (mm); simulated rays give the point where they leave the main lens (its front principal plane) |
//! | `dir_x`, `dir_z` | the ray direction toward object space (any non-zero length; simulated rays are unit vectors) |
//!
//! Columns are found by name and may come in any order; other columns are
//! ignored. Every number must be finite.

use std::collections::BTreeSet;
use std::io::Read;
use std::path::Path;

use eca_core::{Camera, Eca, EcaKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::{Error, Result};
use eca_io::csv::CsvOut;

/// One world ray of one pixel at one main-lens displacement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Main-lens displacement ΔZ (mm).
    pub dz: f64,
    /// Sub-view (ECA camera) index.
    pub subview: u32,
    /// Pixel of the sub-view image (the correspondence key across sub-views).
    pub pixel: u32,
    /// Sensor pixel index, when known.
    pub sensor_pixel: Option<u32>,
    /// A point of the ray: `(x, z)` (mm).
    pub point: [f64; 2],
    /// Its direction `(dx, dz)` toward object space (not necessarily unit).
    pub dir: [f64; 2],
}

/// The required columns of a rays file, in the order [`write_csv`] writes
/// them (with `sensor_pixel` after `pixel`).
pub const REQUIRED_COLUMNS: [&str; 7] = [
    "dz_mm", "subview", "pixel", "x_mm", "z_mm", "dir_x", "dir_z",
];

/// How to simulate ray data.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateOptions {
    /// Main-lens displacements ΔZ (mm), added to the camera's `H_z`.
    pub displacements: Vec<f64>,
    /// Standard deviation of the Gaussian noise on the ray point's x and z (mm).
    pub position_noise: f64,
    /// Standard deviation of the Gaussian noise on the ray direction's angle (rad).
    pub direction_noise: f64,
    /// Seed of the generator (ChaCha8): the same seed gives the same rays.
    pub seed: u64,
    /// Tilt of the main lens' axis relative to the MLA normal (rad), about
    /// its back principal point: a misalignment the first-order model does
    /// not have (the paper's Scheimpflug effect, Sec. VI-A).
    pub tilt: f64,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        SimulateOptions {
            displacements: vec![0.0],
            position_noise: 0.0,
            direction_noise: 0.0,
            seed: 0,
            tilt: 0.0,
        }
    }
}

/// `n` values from `from` to `to` inclusive (one value `from` when `n = 1`).
pub fn linspace(from: f64, to: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![from],
        _ => (0..n)
            .map(|i| {
                if i == n - 1 {
                    to
                } else {
                    from + (to - from) * (i as f64 / (n - 1) as f64)
                }
            })
            .collect(),
    }
}

/// The ray of one two-aperture element: the chief ray from the pixel centre
/// `(x_v, -b)` through the micro-lens centre `(x_t, 0)` (undeviated), then
/// through the thick main lens (focal length `f`, back principal plane at
/// `hz`, front one at `hz + l_h`), whose axis is tilted by `tilt` about its
/// back principal point `(0, hz)`. Returns the point on the front principal
/// plane and the unit direction, or `None` when the ray misses the lens
/// (parallel to its principal planes).
fn trace(
    x_v: f64,
    x_t: f64,
    b: f64,
    f: f64,
    hz: f64,
    l_h: f64,
    tilt: f64,
) -> Option<([f64; 2], [f64; 2])> {
    let (sn, cs) = tilt.sin_cos();
    // World → lens frame (about the pivot): x' = x cos − z sin, z' = x sin + z cos.
    let to_lens = |x: f64, z: f64| (x * cs - z * sn, x * sn + z * cs);
    let to_world = |x: f64, z: f64| (x * cs + z * sn, -x * sn + z * cs);
    let (px, pz) = to_lens(x_t, -hz);
    let (dx, dz) = to_lens(x_t - x_v, b);
    if dz <= 0.0 {
        return None;
    }
    let s = dx / dz;
    // Height on the back principal plane (z' = 0), then the thick lens:
    // same height on the front plane, slope s − h/f (paper eq. 6–8).
    let h = px - pz * s;
    let s_out = s - h / f;
    let (ox, oz) = to_world(h, l_h);
    let (ux, uz) = to_world(s_out, 1.0);
    let n = ux.hypot(uz);
    Some(([ox, oz + hz], [ux / n, uz / n]))
}

/// Simulates the world ray of every paired pixel of `camera` for each
/// displacement, from the first-order model, with optional noise and tilt.
///
/// Rays are listed by displacement, then by sub-view (ECA camera index),
/// then by its pixels. Noise, when asked for, is drawn from one seeded
/// generator in that order, so a seed reproduces the file exactly.
///
/// ```
/// use eca_fit::rays::{simulate, SimulateOptions};
/// let camera = eca_io::config::load(Some("lytro-f01"), None, &[])?.camera_spec()?.clone().validate().unwrap();
/// let opts = SimulateOptions { displacements: vec![0.0, 1.0], ..Default::default() };
/// let rays = simulate(&camera, &opts)?;
/// assert_eq!(rays.len(), 2 * 3280);
/// # Ok::<(), eca_fit::Error>(())
/// ```
pub fn simulate(camera: &Camera, opts: &SimulateOptions) -> Result<Vec<Ray>> {
    let main = camera.main_lens().ok_or_else(|| {
        Error::input("simulate-rays: the camera has no [main_lens] section; allowed: a camera with a main lens")
    })?;
    let noise = |sigma: f64, what: &str| {
        Normal::new(0.0, sigma).map_err(|_| {
            Error::input(format!(
                "{what} = {sigma} is out of range: allowed a finite value >= 0"
            ))
        })
    };
    let pos_noise = noise(opts.position_noise, "--noise")?;
    let dir_noise = noise(opts.direction_noise, "--noise-angle")?;
    let noisy = opts.position_noise > 0.0 || opts.direction_noise > 0.0;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let b = camera.sensor_distance();
    let mut rays = Vec::new();
    for &dz in &opts.displacements {
        let hz = main.position + dz;
        let moved = camera.with_main_lens_position(hz).map_err(|e| {
            Error::input(format!(
                "--displacements: ΔZ = {dz} puts the main lens at {hz}: {}",
                e
            ))
        })?;
        let eca = Eca::new(&moved);
        // Q_W-centred afocal sub-views image the micro-lenses: their pixel
        // is the lens index. Otherwise it is the place in the micro-image.
        let afocal = eca.kind() == EcaKind::AfocalQw;
        for k in 0..eca.len() {
            let mut first_v = None;
            for (t, v) in eca.camera_elements(k) {
                let v0 = *first_v.get_or_insert(v);
                let (point, dir) = trace(
                    moved.pixel_centre(v),
                    moved.lens_centre(t),
                    b,
                    main.focal_length,
                    hz,
                    main.principal_plane_separation,
                    opts.tilt,
                )
                .ok_or_else(|| {
                    Error::input(format!(
                        "--tilt: pixel {v} at ΔZ = {dz}: its ray misses the tilted main lens; allowed: a smaller tilt"
                    ))
                })?;
                let (mut point, mut dir) = (point, dir);
                if noisy {
                    point[0] += pos_noise.sample(&mut rng);
                    point[1] += pos_noise.sample(&mut rng);
                    let (sn, cs) = dir_noise.sample(&mut rng).sin_cos();
                    dir = [dir[0] * cs + dir[1] * sn, -dir[0] * sn + dir[1] * cs];
                }
                rays.push(Ray {
                    dz,
                    subview: k as u32,
                    pixel: if afocal { t } else { v - v0 },
                    sensor_pixel: Some(v),
                    point,
                    dir,
                });
            }
        }
    }
    Ok(rays)
}

/// Writes rays as CSV (columns of the module documentation).
pub fn write_csv(out: &mut CsvOut<'_>, rays: &[Ray]) -> Result<()> {
    out.header(&[
        "dz_mm",
        "subview",
        "pixel",
        "sensor_pixel",
        "x_mm",
        "z_mm",
        "dir_x",
        "dir_z",
    ])?;
    for r in rays {
        out.f64(r.dz)?;
        out.u64(r.subview.into())?;
        out.u64(r.pixel.into())?;
        match r.sensor_pixel {
            Some(v) => out.u64(v.into())?,
            None => out.empty()?,
        }
        out.f64(r.point[0])?;
        out.f64(r.point[1])?;
        out.f64(r.dir[0])?;
        out.f64(r.dir[1])?;
        out.end_row()?;
    }
    Ok(())
}

/// Reads a rays file. Every error names the file, the row (1 = the first
/// data row), the column, the bad value and what is allowed.
pub fn read_file(path: &Path) -> Result<Vec<Ray>> {
    let file = std::fs::File::open(path)
        .map_err(|e| Error::input(format!("--rays {}: cannot open: {e}", path.display())))?;
    read_csv(file, &format!("--rays {}", path.display()))
}

/// Reads rays from CSV text; `what` names the source in errors.
///
/// ```
/// let text = "dz_mm,subview,pixel,x_mm,z_mm,dir_x,dir_z\n0,1,2,0.5,-3,0,1\n";
/// let rays = eca_fit::rays::read_csv(text.as_bytes(), "example")?;
/// assert_eq!(rays[0].subview, 1);
/// let bad = "dz_mm,subview,pixel,x_mm,z_mm,dir_x,dir_z\n0,1,2,NaN,-3,0,1\n";
/// let e = eca_fit::rays::read_csv(bad.as_bytes(), "example").unwrap_err();
/// assert!(e.message().contains("row 1, column x_mm"));
/// # Ok::<(), eca_fit::Error>(())
/// ```
pub fn read_csv<R: Read>(input: R, what: &str) -> Result<Vec<Ray>> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(false)
        .comment(Some(b'#'))
        .from_reader(input);
    let headers = rdr
        .headers()
        .map_err(|e| Error::input(format!("{what}: cannot read the header: {e}")))?
        .clone();
    let find = |name: &str| headers.iter().position(|h| h == name);
    let mut idx = [0usize; 7];
    for (i, name) in REQUIRED_COLUMNS.iter().enumerate() {
        idx[i] = find(name).ok_or_else(|| {
            Error::input(format!(
                "{what}: missing column `{name}`; required columns: {}",
                REQUIRED_COLUMNS.join(", ")
            ))
        })?;
    }
    let sensor = find("sensor_pixel");
    let mut rays = Vec::new();
    for (row, rec) in rdr.records().enumerate() {
        let row = row + 1;
        let rec = rec.map_err(|e| Error::input(format!("{what}: row {row}: {e}")))?;
        let cell = |i: usize| rec.get(i).unwrap_or("");
        let num = |c: usize| -> Result<f64> {
            let s = cell(idx[c]);
            let name = REQUIRED_COLUMNS[c];
            let v: f64 = s.parse().map_err(|_| {
                Error::input(format!(
                    "{what}: row {row}, column {name}: `{s}` is not a number; allowed: a finite number"
                ))
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(Error::input(format!(
                    "{what}: row {row}, column {name}: `{s}` is not finite; allowed: a finite number"
                )))
            }
        };
        let int = |name: &str, s: &str| -> Result<u32> {
            s.parse().map_err(|_| {
                Error::input(format!(
                    "{what}: row {row}, column {name}: `{s}` is not an index; allowed: an integer from 0 to {}",
                    u32::MAX
                ))
            })
        };
        let dir = [num(5)?, num(6)?];
        if dir[0] == 0.0 && dir[1] == 0.0 {
            return Err(Error::input(format!(
                "{what}: row {row}, columns dir_x, dir_z: (0, 0) has no direction; allowed: a non-zero vector"
            )));
        }
        let sensor_pixel = match sensor.map(cell) {
            None | Some("") => None,
            Some(s) => Some(int("sensor_pixel", s)?),
        };
        rays.push(Ray {
            dz: num(0)?,
            subview: int("subview", cell(idx[1]))?,
            pixel: int("pixel", cell(idx[2]))?,
            sensor_pixel,
            point: [num(3)?, num(4)?],
            dir,
        });
    }
    if rays.is_empty() {
        return Err(Error::input(format!(
            "{what}: no rays; allowed: a header and at least one row per pixel"
        )));
    }
    Ok(rays)
}

/// The distinct displacements of a ray set, ascending.
pub fn displacements_of(rays: &[Ray]) -> Vec<f64> {
    let set: BTreeSet<u64> = rays.iter().map(|r| order_key(r.dz)).collect();
    set.into_iter().map(from_order_key).collect()
}

/// A total-order key of a finite float (ascending numeric order).
pub(crate) fn order_key(v: f64) -> u64 {
    let b = (v + 0.0).to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

fn from_order_key(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lytro() -> Camera {
        eca_io::config::load(Some("lytro-f01"), None, &[])
            .and_then(|l| l.validate_camera())
            .expect("lytro preset")
    }

    /// The simulated ray of each element passes through the element's
    /// micro-lens image and pixel image computed by the core.
    #[test]
    fn rays_pass_through_the_element_images() {
        let cam = lytro();
        let rays = simulate(&cam, &SimulateOptions::default()).unwrap();
        let eca = Eca::new(&cam);
        let mut worst: f64 = 0.0;
        for r in rays.iter().step_by(37) {
            let v = r.sensor_pixel.unwrap();
            let e = eca.element(v).unwrap();
            for p in [e.dmu_centre, e.pixel_centre] {
                let (x, z) = p.to_cartesian().unwrap();
                // Distance from (x, z) to the ray, relative to the lever arm.
                let (dx, dz) = (x - r.point[0], z - r.point[1]);
                let d = (dx * r.dir[1] - dz * r.dir[0]).abs();
                worst = worst.max(d / (1.0 + dx.hypot(dz)));
            }
        }
        assert!(worst < 1e-12, "worst relative distance {worst}");
    }

    #[test]
    fn noise_is_reproducible() {
        let cam = lytro();
        let opts = SimulateOptions {
            position_noise: 1e-3,
            direction_noise: 1e-4,
            seed: 7,
            ..Default::default()
        };
        let a = simulate(&cam, &opts).unwrap();
        let b = simulate(&cam, &opts).unwrap();
        assert_eq!(a, b);
        let c = simulate(&cam, &SimulateOptions { seed: 8, ..opts }).unwrap();
        assert_ne!(a, c);
    }

    #[test]
    fn order_keys_sort_numerically() {
        let v = [-2.5, -0.0, 0.0, 1e-300, 3.0];
        for w in v.windows(2) {
            assert!(order_key(w[0]) <= order_key(w[1]));
        }
        for x in v {
            assert_eq!(from_order_key(order_key(x)), x + 0.0);
        }
    }

    #[test]
    fn linspace_is_inclusive() {
        assert_eq!(linspace(0.0, 1.0, 3), vec![0.0, 0.5, 1.0]);
        assert_eq!(linspace(2.0, 5.0, 1), vec![2.0]);
    }
}
