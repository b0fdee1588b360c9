//! Properties of the sub-views from ray data (paper Sec. VI-B): centres of
//! perspective, view directions, the best-focus plane and a common optical
//! axis.
//!
//! * **Optical axis**: the normal of the least-squares line (the paper's
//!   plane, in our 2D meridional model) through the raw centres of all
//!   displacements. Each displacement keeps its own offset along the normal
//!   (its centres lie on its own plane Q_W), so the fit is the principal
//!   direction of the centres taken relative to their displacement's mean;
//!   the normal is oriented toward +z. All properties are then expressed in
//!   the frame rotated about the origin (the MLA centre) so that this axis
//!   is +z.
//! * **Centre of perspective** of a sub-view: the point nearest, in least
//!   squares, to all its rays.
//! * **Best-focus plane**: corresponding rays (same `pixel`) of the
//!   sub-views meet at one point each, in least squares; the plane's z is the
//!   mean z of these points (P_W of an afocal camera).
//! * **View direction** of a sub-view: the angle from the axis of its central
//!   ray, the line from its centre to the middle of its footprint on the
//!   best-focus plane (the middle between its first and last ray there; the
//!   middle pixel's ray for an odd count). This is the ECA's definition: the
//!   line from the centre to the centre of the virtual-sensor extent.
//!
//! Outer sub-views can be excluded (the paper ignores the outer-most centres
//! for their low contrast): `exclude` sub-views at each end of the range of
//! sub-view indices present.

use std::collections::BTreeMap;

use super::rays::{Ray, order_key};
use crate::error::{CliError, Result};

/// How to extract properties.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExtractOptions {
    /// Number of sub-views excluded at each end of the index range.
    pub exclude: u32,
}

/// The properties of one sub-view at one displacement, in the axis frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubviewProperties {
    /// Sub-view (ECA camera) index.
    pub subview: u32,
    /// Centre of perspective, transversal coordinate (mm).
    pub centre_x: f64,
    /// Centre of perspective, axial coordinate (mm).
    pub centre_z: f64,
    /// View direction (rad), from the axis, positive toward +x.
    pub view_direction: f64,
    /// Number of rays of the sub-view.
    pub rays: usize,
    /// Its first and last `pixel` (the ends of its footprint).
    pub pixels: [u32; 2],
    /// The `sensor_pixel` of its first and last ray, when the data has them.
    pub sensor_pixels: [Option<u32>; 2],
}

/// The properties extracted at one main-lens displacement.
#[derive(Clone, Debug, PartialEq)]
pub struct DisplacementProperties {
    /// Main-lens displacement ΔZ (mm).
    pub dz: f64,
    /// The included sub-views, by index.
    pub subviews: Vec<SubviewProperties>,
    /// z of the best-focus plane (mm), in the axis frame.
    pub best_focus_z: f64,
    /// Number of intersection points behind `best_focus_z`.
    pub best_focus_points: usize,
}

/// All extracted properties.
#[derive(Clone, Debug, PartialEq)]
pub struct Extracted {
    /// Angle (rad) of the common optical axis from +z, positive toward +x.
    pub axis_angle: f64,
    /// One entry per displacement, ascending ΔZ.
    pub displacements: Vec<DisplacementProperties>,
    /// The included sub-view indices (ascending).
    pub included: Vec<u32>,
}

/// The least-squares intersection of lines `(point, unit direction)`: the
/// point minimising the sum of squared distances. `None` when the lines are
/// (nearly) parallel, i.e. the point is at infinity or undetermined.
pub fn intersect<'a>(
    lines: impl IntoIterator<Item = ([f64; 2], [f64; 2])> + 'a,
) -> Option<[f64; 2]> {
    // Σ (I − d dᵀ) c = Σ (I − d dᵀ) p, in point-relative coordinates.
    let lines: Vec<_> = lines.into_iter().collect();
    let first = lines.first()?.0;
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for ([px, pz], [dx, dz]) in &lines {
        let (px, pz) = (px - first[0], pz - first[1]);
        let (m11, m12, m22) = (1.0 - dx * dx, -dx * dz, 1.0 - dz * dz);
        a11 += m11;
        a12 += m12;
        a22 += m22;
        b1 += m11 * px + m12 * pz;
        b2 += m12 * px + m22 * pz;
    }
    let det = a11 * a22 - a12 * a12;
    let trace = a11 + a22;
    // The smaller eigenvalue over the trace measures how far from parallel
    // the lines are; below ~1e-14 the intersection is noise.
    if det.is_nan() || det <= 1e-14 * trace * trace {
        return None;
    }
    let x = (a22 * b1 - a12 * b2) / det;
    let z = (a11 * b2 - a12 * b1) / det;
    Some([x + first[0], z + first[1]])
}

/// A line: a point and a unit direction.
type Line = ([f64; 2], [f64; 2]);

fn unit(d: [f64; 2]) -> [f64; 2] {
    let n = d[0].hypot(d[1]);
    [d[0] / n, d[1] / n]
}

fn rotate(p: [f64; 2], sn: f64, cs: f64) -> [f64; 2] {
    // Into the frame whose +z is the axis at angle φ: x' = x cos φ − z sin φ,
    // z' = x sin φ + z cos φ.
    [p[0] * cs - p[1] * sn, p[0] * sn + p[1] * cs]
}

/// Extracts the sub-view properties from ray data (measured or simulated).
///
/// Errors (bad input): too few sub-views or displacements, a sub-view with
/// fewer than two rays or parallel rays (its centre at infinity), centres
/// that do not define an axis, no corresponding rays that meet.
///
/// ```
/// use eca_cli::validation::{extract::{extract, ExtractOptions}, rays::{simulate, SimulateOptions}};
/// let camera = eca_cli::config::load(Some("lytro-f01"), None, &[])?.spec.validate().unwrap();
/// let rays = simulate(&camera, &SimulateOptions::default())?;
/// let props = extract(&rays, ExtractOptions::default())?;
/// let s0 = &props.displacements[0].subviews[0];
/// // Sub-view 0 of the Lytro preset is centred on Q_W, the main lens' front focal plane.
/// assert!((s0.centre_z - (26.4 - 58.3 + 25.21)).abs() < 1e-9);
/// # Ok::<(), eca_cli::error::CliError>(())
/// ```
pub fn extract(rays: &[Ray], opts: ExtractOptions) -> Result<Extracted> {
    // Group: displacement → sub-view → rays (sorted by pixel).
    let mut groups: BTreeMap<u64, BTreeMap<u32, Vec<&Ray>>> = BTreeMap::new();
    for r in rays {
        groups
            .entry(order_key(r.dz))
            .or_default()
            .entry(r.subview)
            .or_default()
            .push(r);
    }
    let all: std::collections::BTreeSet<u32> =
        groups.values().flat_map(|g| g.keys().copied()).collect();
    let (lo, hi) = match (all.first(), all.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => {
            return Err(CliError::input(
                "rays: no rays; allowed: at least two sub-views",
            ));
        }
    };
    let (keep_lo, keep_hi) = (
        lo.saturating_add(opts.exclude),
        hi.saturating_sub(opts.exclude),
    );
    let included: Vec<u32> = all
        .iter()
        .copied()
        .filter(|&s| s >= keep_lo && s <= keep_hi)
        .collect();
    if included.len() < 2 {
        return Err(CliError::input(format!(
            "--exclude {}: leaves {} of the {} sub-views ({lo} to {hi}); allowed: at least 2 sub-views after excluding",
            opts.exclude,
            included.len(),
            all.len()
        )));
    }

    // Raw centres (world frame).
    struct Raw<'a> {
        dz: f64,
        subviews: Vec<(u32, [f64; 2], Vec<&'a Ray>)>,
    }
    let mut raw = Vec::new();
    for g in groups.values_mut() {
        let mut subviews = Vec::new();
        let mut dz = 0.0;
        for (&s, list) in g.iter_mut() {
            dz = list[0].dz;
            if s < keep_lo || s > keep_hi {
                continue;
            }
            list.sort_by_key(|r| r.pixel);
            if list.len() < 2 {
                return Err(CliError::input(format!(
                    "rays: sub-view {s} at ΔZ = {dz} has {} ray; allowed: at least 2 rays per sub-view",
                    list.len()
                )));
            }
            let c = intersect(list.iter().map(|r| (r.point, unit(r.dir)))).ok_or_else(|| {
                CliError::input(format!(
                    "rays: sub-view {s} at ΔZ = {dz}: its rays are parallel (degenerate: no centre of perspective); allowed: rays that meet"
                ))
            })?;
            subviews.push((s, c, list.clone()));
        }
        if subviews.len() < 2 {
            return Err(CliError::input(format!(
                "rays: ΔZ = {dz} has {} included sub-view; allowed: at least 2 per displacement",
                subviews.len()
            )));
        }
        raw.push(Raw { dz, subviews });
    }

    // The common axis: principal direction of the centres relative to the
    // mean of their displacement.
    let (mut sxx, mut sxz, mut szz) = (0.0, 0.0, 0.0);
    for d in &raw {
        let n = d.subviews.len() as f64;
        let mx = d.subviews.iter().map(|s| s.1[0]).sum::<f64>() / n;
        let mz = d.subviews.iter().map(|s| s.1[1]).sum::<f64>() / n;
        for (_, c, _) in &d.subviews {
            let (x, z) = (c[0] - mx, c[1] - mz);
            sxx += x * x;
            sxz += x * z;
            szz += z * z;
        }
    }
    let spread = sxx + szz;
    let aniso = ((sxx - szz).powi(2) + 4.0 * sxz * sxz).sqrt();
    if spread.is_nan() || spread <= 0.0 || aniso.is_nan() || aniso <= 1e-6 * spread {
        return Err(CliError::input(
            "rays: the centres of perspective do not lie along a line (degenerate geometry: no optical axis); allowed: sub-views whose centres are spread across the axis",
        ));
    }
    // Major direction (cos α, sin α) in (x, z); the normal's angle from +z is −α.
    let alpha = 0.5 * (2.0 * sxz).atan2(sxx - szz);
    let axis_angle = -alpha;
    let (sn, cs) = axis_angle.sin_cos();

    let mut displacements = Vec::new();
    for d in &raw {
        // Best focus: corresponding rays (same pixel) across sub-views.
        let mut by_pixel: BTreeMap<u32, Vec<Line>> = BTreeMap::new();
        for (_, _, list) in &d.subviews {
            for r in list {
                by_pixel
                    .entry(r.pixel)
                    .or_default()
                    .push((rotate(r.point, sn, cs), rotate(unit(r.dir), sn, cs)));
            }
        }
        let mut zsum = 0.0;
        let mut count = 0usize;
        for lines in by_pixel.values() {
            if lines.len() < 2 {
                continue;
            }
            if let Some(p) = intersect(lines.iter().copied()) {
                zsum += p[1];
                count += 1;
            }
        }
        if count == 0 {
            return Err(CliError::input(format!(
                "rays: ΔZ = {}: no corresponding rays (same `pixel` in two sub-views) meet; allowed: at least one pixel seen by two sub-views",
                d.dz
            )));
        }
        let best_focus_z = zsum / count as f64;
        let mut subviews = Vec::new();
        for (s, c, list) in &d.subviews {
            let c = rotate(*c, sn, cs);
            let hit = |r: &Ray| {
                let p = rotate(r.point, sn, cs);
                let u = rotate(r.dir, sn, cs);
                p[0] + (best_focus_z - p[1]) * u[0] / u[1]
            };
            let (first, last) = (list[0], list[list.len() - 1]);
            let mid = 0.5 * (hit(first) + hit(last));
            let depth = best_focus_z - c[1];
            let vd = ((mid - c[0]) / depth).atan();
            if !vd.is_finite() || depth == 0.0 {
                return Err(CliError::input(format!(
                    "rays: sub-view {s} at ΔZ = {}: its centre lies on the best-focus plane (degenerate: no view direction)",
                    d.dz
                )));
            }
            subviews.push(SubviewProperties {
                subview: *s,
                centre_x: c[0],
                centre_z: c[1],
                view_direction: vd,
                rays: list.len(),
                pixels: [first.pixel, last.pixel],
                sensor_pixels: [first.sensor_pixel, last.sensor_pixel],
            });
        }
        displacements.push(DisplacementProperties {
            dz: d.dz,
            subviews,
            best_focus_z,
            best_focus_points: count,
        });
    }
    Ok(Extracted {
        axis_angle,
        displacements,
        included,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_meet_at_their_point() {
        let p = [1.0, 2.0];
        let lines = [[1.0, 0.0], [0.6, 0.8], [0.0, 1.0]]
            .map(|d| ([p[0] - 3.0 * d[0], p[1] - 3.0 * d[1]], d));
        let c = intersect(lines).unwrap();
        assert!((c[0] - 1.0).abs() < 1e-14 && (c[1] - 2.0).abs() < 1e-14);
        assert_eq!(
            intersect([([0.0, 0.0], [0.0, 1.0]), ([1.0, 0.0], [0.0, 1.0])]),
            None
        );
    }
}
