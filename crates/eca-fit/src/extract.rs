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
use crate::{Error, Result};

/// How to extract properties.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExtractOptions {
    /// Number of sub-views excluded at each end of the index range.
    pub exclude: u32,
    /// The frame: the optical axis' angle from +z (rad) when it is known;
    /// `None` (the paper's way) estimates it from the centres. The fit
    /// corrects the axis either way ([`super::fit`]).
    pub axis: Option<f64>,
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
    /// z of the best-focus plane (mm), in the axis frame: the mean z of the
    /// intersection points of corresponding rays.
    pub best_focus_z: f64,
    /// The mean x of these points (mm).
    pub best_focus_x: f64,
    /// Number of intersection points behind `best_focus_z`.
    pub best_focus_points: usize,
    /// Covariance of the properties, row-major, in the order centre x,
    /// centre z, view direction of each sub-view, then the best-focus z
    /// (`3 n + 1` rows for `n` sub-views): first order, from the rays'
    /// scatter (see the module documentation).
    pub covariance: Vec<f64>,
}

/// All extracted properties.
#[derive(Clone, Debug, PartialEq)]
pub struct Extracted {
    /// Angle (rad) of the common optical axis from +z, positive toward +x.
    pub axis_angle: f64,
    /// Its standard uncertainty (rad): the scatter of the centres about
    /// their displacement's line over their spread along it.
    pub axis_uncertainty: f64,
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

/// A sub-view in the axis frame: index, centre, `(pixel, line)` per ray.
type FrameSubview = (u32, [f64; 2], Vec<(u32, Line)>);

/// A sub-view before the axis is known: index, raw centre, rays by pixel.
type RawSubview<'a> = (u32, [f64; 2], Vec<&'a Ray>);

/// The inverse of the normal matrix `Σ n nᵀ` of lines with unit normals
/// `n`: the sensitivity of their least-squares intersection to a
/// perpendicular shift `e` of line i is `A⁻¹ n_i e`.
fn normal_inverse(dirs: impl Iterator<Item = [f64; 2]>) -> [[f64; 2]; 2] {
    let (mut a11, mut a12, mut a22) = (0.0, 0.0, 0.0);
    for [dx, dz] in dirs {
        a11 += 1.0 - dx * dx;
        a12 -= dx * dz;
        a22 += 1.0 - dz * dz;
    }
    let det = a11 * a22 - a12 * a12;
    [[a22 / det, -a12 / det], [-a12 / det, a11 / det]]
}

/// `1/(1 − h)` for a line's leverage `h = nᵀ A⁻¹ n` on an intersection:
/// residuals of a fit are smaller than the errors (`E[r²] = (1 − h) σ²`).
/// Capped at 9 (h ≤ 8/9): two lines meet exactly (h = 1) and their zero
/// residuals say nothing about the errors.
fn inv_one_minus_leverage(ainv: &[[f64; 2]; 2], n: [f64; 2]) -> f64 {
    let h = n[0] * (ainv[0][0] * n[0] + ainv[0][1] * n[1])
        + n[1] * (ainv[1][0] * n[0] + ainv[1][1] * n[1]);
    1.0 / (1.0 - h).max(1.0 / 9.0)
}

fn mul(a: &[[f64; 2]; 2], v: [f64; 2]) -> [f64; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

/// The properties at one displacement, in the axis frame, with their
/// covariance.
///
/// **Covariance** (first order, from the rays themselves): each ray's
/// deviation is measured by its perpendicular offsets from its sub-view's
/// centre (`e_c`) and from its best-focus point (`e_q`); their 2×2
/// covariance `S_k` is pooled over the rays of each sub-view k from the
/// residuals, corrected for the leverage `h` of each ray on each point
/// (`E[r_c r_q] = (1 − h_c)(1 − h_q) σ_cq`, `E[r²] = (1 − h) σ²`). Every
/// property is a smooth function of the rays; its changes per unit offset of
/// ray i, `G_i` (the centre moves by `A⁻¹ n e_c`, the best-focus point by
/// `A⁻¹ n e_q`, a footprint end by `e_q / u_z`, and the view directions
/// follow), give the covariance `Σ_i G_i S_k G_iᵀ`, which keeps the
/// correlations between the properties (a ray serves its centre, its
/// best-focus point and the view directions). Pooling matters: a view
/// direction rests on two rays, whose own residuals would give a variance
/// estimate with two degrees of freedom.
fn properties_at(
    dz: f64,
    raw: &[RawSubview<'_>],
    sn: f64,
    cs: f64,
) -> Result<DisplacementProperties> {
    // Rotated rays per sub-view.
    let subs: Vec<FrameSubview> = raw
        .iter()
        .map(|(s, c, list)| {
            let lines = list
                .iter()
                .map(|r| {
                    (
                        r.pixel,
                        (rotate(r.point, sn, cs), rotate(unit(r.dir), sn, cs)),
                    )
                })
                .collect();
            (*s, rotate(*c, sn, cs), lines)
        })
        .collect();
    // Best focus: corresponding rays (same pixel) across sub-views.
    let mut by_pixel: BTreeMap<u32, Vec<(usize, usize)>> = BTreeMap::new();
    for (k, (_, _, lines)) in subs.iter().enumerate() {
        for (i, (pixel, _)) in lines.iter().enumerate() {
            by_pixel.entry(*pixel).or_default().push((k, i));
        }
    }
    // Per ray: (group point, group A⁻¹, group size) when its group is used.
    let mut group_of: Vec<Vec<Option<usize>>> =
        subs.iter().map(|(_, _, l)| vec![None; l.len()]).collect();
    let mut groups: Vec<([f64; 2], [[f64; 2]; 2], usize)> = Vec::new();
    for members in by_pixel.values() {
        if members.len() < 2 {
            continue;
        }
        let line = |&(k, i): &(usize, usize)| subs[k].2[i].1;
        if let Some(q) = intersect(members.iter().map(line)) {
            let ainv = normal_inverse(members.iter().map(|m| line(m).1));
            for &(k, i) in members {
                group_of[k][i] = Some(groups.len());
            }
            groups.push((q, ainv, members.len()));
        }
    }
    if groups.is_empty() {
        return Err(Error::input(format!(
            "ΔZ = {dz}: no corresponding rays (same `pixel` in two sub-views) meet; allowed: at least one pixel seen by two sub-views"
        )));
    }
    let ng = groups.len() as f64;
    let best_focus_z = groups.iter().map(|g| g.0[1]).sum::<f64>() / ng;
    let best_focus_x = groups.iter().map(|g| g.0[0]).sum::<f64>() / ng;

    let hit = |l: &Line| l.0[0] + (best_focus_z - l.0[1]) * l.1[0] / l.1[1];
    let mut subviews = Vec::new();
    // Per sub-view: Δx, Δz of its view direction and its A⁻¹.
    let mut geo = Vec::new();
    for (s, c, lines) in &subs {
        let (first, last) = (&lines[0].1, &lines[lines.len() - 1].1);
        let mid = 0.5 * (hit(first) + hit(last));
        let (dx, depth) = (mid - c[0], best_focus_z - c[1]);
        let vd = (dx / depth).atan();
        if !vd.is_finite() || depth == 0.0 {
            return Err(Error::input(format!(
                "sub-view {s} at ΔZ = {dz}: its centre lies on the best-focus plane (degenerate: no view direction)"
            )));
        }
        geo.push((dx, depth, normal_inverse(lines.iter().map(|l| l.1.1))));
        subviews.push(SubviewProperties {
            subview: *s,
            centre_x: c[0],
            centre_z: c[1],
            view_direction: vd,
            rays: lines.len(),
            pixels: [lines[0].0, lines[lines.len() - 1].0],
            sensor_pixels: [None, None],
        });
    }
    for ((sv, r), _) in subviews.iter_mut().zip(raw).zip(&subs) {
        let list = &r.2;
        sv.sensor_pixels = [list[0].sensor_pixel, list[list.len() - 1].sensor_pixel];
    }

    // Covariance. Each ray's error is seen as its perpendicular offsets
    // from its centre (e_c) and from its best-focus point (e_q); a ray
    // without a best-focus point uses e_c for both.
    let ns = subs.len();
    let kdim = 3 * ns + 1;
    // Per ray: its residual offsets (r_c, r_q), their factors 1/(1 − h) for
    // the leverages h on the two points, and its best-focus point.
    let offsets = |k: usize, i: usize| -> (f64, f64, f64, f64, Option<usize>) {
        let (_, c, lines) = &subs[k];
        let (p, u) = lines[i].1;
        let n = [u[1], -u[0]];
        let rc = n[0] * (p[0] - c[0]) + n[1] * (p[1] - c[1]);
        let fc = inv_one_minus_leverage(&geo[k].2, n);
        match group_of[k][i] {
            Some(gi) => {
                let (q, ainv, _) = &groups[gi];
                let rq = n[0] * (p[0] - q[0]) + n[1] * (p[1] - q[1]);
                (rc, rq, fc, inv_one_minus_leverage(ainv, n), Some(gi))
            }
            None => (rc, rc, fc, fc, None),
        }
    };
    // The 2×2 covariance of (e_c, e_q), pooled over each sub-view's rays: a
    // view direction rests on two rays (the ends of its footprint), whose
    // own residuals would give a very noisy variance.
    let pooled: Vec<[f64; 3]> = (0..ns)
        .map(|k| {
            let m = subs[k].2.len() as f64;
            let mut acc = [0.0; 3];
            for i in 0..subs[k].2.len() {
                // E[r_c²] = (1 − h_c) σ_c², E[r_q²] = (1 − h_q) σ_q² and
                // E[r_c r_q] = (1 − h_c)(1 − h_q) σ_cq (the two fits share
                // only this ray).
                let (rc, rq, fc, fq, _) = offsets(k, i);
                acc[0] += rc * rc * fc / m;
                acc[1] += rc * rq * fc * fq / m;
                acc[2] += rq * rq * fq / m;
            }
            acc
        })
        .collect();
    let mut cov = vec![0.0; kdim * kdim];
    // The change of every property per unit e_c (gc) and per unit e_q (gq)
    // of one ray.
    let mut gc = vec![0.0; kdim];
    let mut gq = vec![0.0; kdim];
    for (k, (_, _, lines)) in subs.iter().enumerate() {
        for (i, (_, (_, u))) in lines.iter().enumerate() {
            let n = [u[1], -u[0]];
            let (_, _, _, _, group) = offsets(k, i);
            for (g, (ec, eq)) in [(&mut gc, (1.0, 0.0)), (&mut gq, (0.0, 1.0))] {
                g.iter_mut().for_each(|v| *v = 0.0);
                let dc = mul(&geo[k].2, [n[0] * ec, n[1] * ec]);
                // Without a best-focus point the footprint end moves with e_c.
                let (eq, dbf) = match group {
                    Some(gi) => (eq, mul(&groups[gi].1, [n[0] * eq, n[1] * eq])[1] / ng),
                    None => (ec, 0.0),
                };
                g[3 * k] = dc[0];
                g[3 * k + 1] = dc[1];
                g[kdim - 1] = dbf;
                for (kk, (_, _, ll)) in subs.iter().enumerate() {
                    let (dx, depth, _) = geo[kk];
                    let (f, l) = (&ll[0].1, &ll[ll.len() - 1].1);
                    let mut dmid = 0.5 * dbf * (f.1[0] / f.1[1] + l.1[0] / l.1[1]);
                    if kk == k && (i == 0 || i == ll.len() - 1) {
                        dmid += 0.5 * eq / u[1];
                    }
                    let (dcx, dcz) = if kk == k { (dc[0], dc[1]) } else { (0.0, 0.0) };
                    let (ddx, ddz) = (dmid - dcx, dbf - dcz);
                    g[3 * kk + 2] = (depth * ddx - dx * ddz) / (dx * dx + depth * depth);
                }
            }
            let [scc, scq, sqq] = pooled[k];
            for a in 0..kdim {
                if gc[a] == 0.0 && gq[a] == 0.0 {
                    continue;
                }
                for b in 0..kdim {
                    cov[a * kdim + b] += scc * gc[a] * gc[b]
                        + scq * (gc[a] * gq[b] + gq[a] * gc[b])
                        + sqq * gq[a] * gq[b];
                }
            }
        }
    }
    Ok(DisplacementProperties {
        dz,
        subviews,
        best_focus_z,
        best_focus_x,
        best_focus_points: groups.len(),
        covariance: cov,
    })
}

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
/// use eca_fit::{extract::{extract, ExtractOptions}, rays::{simulate, SimulateOptions}};
/// let camera = eca_io::config::load(Some("lytro-f01"), None, &[])?.camera_spec()?.clone().validate().unwrap();
/// let rays = simulate(&camera, &SimulateOptions::default())?;
/// let props = extract(&rays, ExtractOptions::default())?;
/// let s0 = &props.displacements[0].subviews[0];
/// // Sub-view 0 of the Lytro preset is centred on Q_W, the main lens' front focal plane.
/// assert!((s0.centre_z - (26.4 - 58.3 + 25.21)).abs() < 1e-9);
/// # Ok::<(), eca_fit::Error>(())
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
            return Err(Error::input("no rays; allowed: at least two sub-views"));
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
    if all.len() < 2 {
        return Err(Error::input(format!(
            "{} sub-view ({lo}); allowed: at least 2 sub-views",
            all.len()
        )));
    }
    if included.len() < 2 {
        return Err(Error::input(format!(
            "--exclude {}: leaves {} of the {} sub-views ({lo} to {hi}); allowed: at least 2 sub-views after excluding",
            opts.exclude,
            included.len(),
            all.len()
        )));
    }

    // Raw centres (world frame).
    struct Raw<'a> {
        dz: f64,
        subviews: Vec<RawSubview<'a>>,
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
                return Err(Error::input(format!(
                    "sub-view {s} at ΔZ = {dz} has {} ray; allowed: at least 2 rays per sub-view",
                    list.len()
                )));
            }
            let c = intersect(list.iter().map(|r| (r.point, unit(r.dir)))).ok_or_else(|| {
                Error::input(format!(
                    "sub-view {s} at ΔZ = {dz}: its rays are parallel (degenerate: no centre of perspective); allowed: rays that meet"
                ))
            })?;
            subviews.push((s, c, list.clone()));
        }
        if subviews.len() < 2 {
            return Err(Error::input(format!(
                "ΔZ = {dz} has {} included sub-view; allowed: at least 2 per displacement",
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
    let undetermined = spread.is_nan() || spread <= 0.0 || aniso.is_nan() || aniso <= 1e-6 * spread;
    if opts.axis.is_none() && undetermined {
        return Err(Error::input(
            "the centres of perspective do not lie along a line (degenerate geometry: no optical axis); allowed: sub-views whose centres are spread across the axis",
        ));
    }
    // Major direction (cos α, sin α) in (x, z); the normal's angle from +z is −α.
    let alpha = 0.5 * (2.0 * sxz).atan2(sxx - szz);
    let axis_angle = opts.axis.unwrap_or(-alpha);
    // Scatter across the fitted lines (the smaller eigenvalue) over the
    // spread along them (the larger): the uncertainty of the direction.
    let along = 0.5 * (spread + aniso);
    let across = (0.5 * (spread - aniso)).max(0.0);
    let n_centres: usize = raw.iter().map(|d| d.subviews.len()).sum();
    let dof = n_centres.saturating_sub(raw.len() + 1).max(1) as f64;
    let axis_uncertainty = if opts.axis.is_some() {
        0.0
    } else {
        (across / dof / along).sqrt()
    };
    let (sn, cs) = axis_angle.sin_cos();

    let mut displacements = Vec::new();
    for d in &raw {
        displacements.push(properties_at(d.dz, &d.subviews, sn, cs)?);
    }
    Ok(Extracted {
        axis_angle,
        axis_uncertainty,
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
