//! The property plots (paper Figs. 8–12), drawn with egui_plot: view
//! direction, angle of view and depth-of-field limits against the main-lens
//! position for the cameras, and baseline and accuracies (real step curves
//! and theoretical) along the optical axis at the current position — with
//! the vertical markers of the paper's figures and a marker at the current
//! state that follows the animation.

use egui::Color32;
use egui_plot::{HLine, Legend, Line, LineStyle, Plot, PlotPoints, Points, Span, VLine};

use super::{FOCAL_COLOR, MARKER_COLOR, PW_COLOR, QW_COLOR, camera_color};
use crate::model::{AxisCurves, Curve, Model, SweepCurves};

/// Splits a curve into runs of defined values, mapped through `f` (a value
/// for which `f` gives `None` breaks the line too).
pub fn segments(curve: &Curve, f: impl Fn(f64) -> Option<f64>) -> Vec<Vec<[f64; 2]>> {
    let mut out = Vec::new();
    let mut cur: Vec<[f64; 2]> = Vec::new();
    for &(x, y) in curve {
        match y.and_then(&f).filter(|v| v.is_finite()) {
            Some(v) => cur.push([x, v]),
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Drops the points of `seg` that lie on the straight line between their
/// neighbours (to `1e-9` of the values' magnitude, so nothing changes on
/// screen at any zoom): a constant or linear run becomes one segment. The
/// view-direction curves are constant, and every point costs a software
/// rasteriser a few triangles per frame.
pub fn simplify(seg: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    if seg.len() < 3 {
        return seg;
    }
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(seg.len());
    out.push(seg[0]);
    for k in 1..seg.len() - 1 {
        let (a, b, c) = (out[out.len() - 1], seg[k], seg[k + 1]);
        let dx = c[0] - a[0];
        let on_line = dx != 0.0 && {
            let y = a[1] + (c[1] - a[1]) * (b[0] - a[0]) / dx;
            let scale = a[1].abs().max(b[1].abs()).max(c[1].abs());
            (b[1] - y).abs() <= 1e-9 * scale
        };
        if !on_line {
            out.push(b);
        }
    }
    out.push(seg[seg.len() - 1]);
    out
}

fn add_curve(
    plot: &mut egui_plot::PlotUi<'_>,
    name: &str,
    curve: &Curve,
    color: Color32,
    width: f32,
    f: impl Fn(f64) -> Option<f64>,
) {
    add_segments(plot, name, segments(curve, f), color, width);
}

/// Like [`add_curve`], for the smooth curves against the main-lens position
/// (view direction, angle of view): their straight runs are drawn as one
/// segment ([`simplify`]). Not for the step curves along the axis.
fn add_smooth_curve(
    plot: &mut egui_plot::PlotUi<'_>,
    name: &str,
    curve: &Curve,
    color: Color32,
    width: f32,
) {
    let segs = segments(curve, Some).into_iter().map(simplify).collect();
    add_segments(plot, name, segs, color, width);
}

fn add_segments(
    plot: &mut egui_plot::PlotUi<'_>,
    name: &str,
    segs: Vec<Vec<[f64; 2]>>,
    color: Color32,
    width: f32,
) {
    for (k, seg) in segs.into_iter().enumerate() {
        // One legend entry per curve: later segments have no name.
        let n = if k == 0 { name } else { "" };
        plot.line(Line::new(n, PlotPoints::new(seg)).color(color).width(width));
    }
}

/// A y range that shows the bulk of the curves: from the smallest value to
/// a high quantile of the magnitudes, so that poles (the curves go to
/// infinity at the hyperfocal positions and at the front focal plane) do not
/// flatten everything else.
pub fn robust_range(curves: &[&Curve], include_zero: bool) -> Option<(f64, f64)> {
    let mut v: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.iter().filter_map(|p| p.1))
        .filter(|v| v.is_finite())
        .collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
    let (mut lo, mut hi) = (q(0.05), q(0.9));
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let pad = (hi - lo).abs().max(hi.abs() * 0.1).max(1e-12) * 0.25;
    Some((lo - pad, hi + pad))
}

fn log10(v: f64) -> Option<f64> {
    (v > 0.0).then(|| v.log10())
}

/// What the plots need besides the curves.
pub struct PlotInputs<'a> {
    /// The current model.
    pub model: &'a Model,
    /// Curves against the main-lens position (None: not computed).
    pub sweep: Option<&'a SweepCurves>,
    /// Curves along the axis.
    pub axis: Option<&'a AxisCurves>,
    /// The highlighted camera.
    pub selected: Option<u32>,
    /// Drop the ranges in the plots' memory (zoomed, panned or persisted)
    /// and fit the data: the design changed.
    pub refit: bool,
}

/// A plot's title, cut to the plot's width (a long title must not push the
/// plot beside it out of the view).
fn title_label(ui: &mut egui::Ui, title: &str, w: f32) {
    ui.set_max_width(w);
    ui.add(egui::Label::new(title).truncate());
}

/// The plots' legend: small and see-through, so that it hides little of
/// the curves under it.
fn legend() -> Legend {
    Legend::default()
        .position(egui_plot::Corner::RightTop)
        .text_style(egui::TextStyle::Small)
        .background_alpha(0.55)
}

/// The egui id of plot `name` (`vd`, `aov`, `dof`, `baseline`, `trans`,
/// `long`), for tests that read its memory.
pub fn plot_id(name: &str) -> egui::Id {
    egui::Id::unique(("eca-viz plot", name))
}

/// A plot with the view's common settings.
fn plot(name: &str, refit: bool) -> Plot<'static> {
    // No background fill: the plots sit on the panel's fill, so that a
    // software rasteriser does not shade their pixels twice.
    let p = Plot::new(name)
        .id(plot_id(name))
        .allow_scroll(false)
        .show_background(false);
    if refit { p.reset() } else { p }
}

/// Draws the six plots in a 2 × 3 grid filling the available space.
pub fn ui(ui: &mut egui::Ui, inp: &PlotInputs<'_>) {
    let avail = ui.available_size();
    let gap = 6.0;
    // Two plots, the gap and the spacing around each: all inside the view.
    let sp = ui.spacing().item_spacing.x;
    let w = ((avail.x - gap - 3.0 * sp) / 2.0).max(120.0);
    let h = ((avail.y - 3.0 * 22.0 - 2.0 * gap) / 3.0).max(80.0);
    let model = inp.model;
    let hz = model.main_lens_position();
    let empty = SweepCurves::default();
    let sw = inp.sweep.unwrap_or(&empty);
    let empty_axis = AxisCurves::default();
    let ax = inp.axis.unwrap_or(&empty_axis);

    let sweep_plot = |ui: &mut egui::Ui, id: &str, title: &str, which: usize| {
        ui.vertical(|ui| {
            title_label(ui, title, w);
            plot(id, inp.refit)
                .width(w)
                .height(h)
                .legend(legend())
                .x_axis_label("main-lens position H_z (mm)")
                .show(ui, |p| {
                    let curves = if which == 0 {
                        &sw.view_direction
                    } else {
                        &sw.angle_of_view
                    };
                    let n_all = model.len();
                    for (j, (&i, curve)) in sw.cameras.iter().zip(curves).enumerate() {
                        let name = if j == 0 {
                            format!("cameras ({} of {n_all})", sw.cameras.len())
                        } else {
                            String::new()
                        };
                        let sel = inp.selected == Some(i as u32);
                        let col = if sel {
                            Color32::BLACK
                        } else {
                            camera_color(i as u32)
                        };
                        add_smooth_curve(p, &name, curve, col, if sel { 2.5 } else { 1.2 });
                    }
                    if sw.focal_length > 0.0 {
                        p.vline(
                            VLine::new("H_z = f_H", sw.focal_length)
                                .color(Color32::GRAY)
                                .style(LineStyle::dashed_loose()),
                        );
                    }
                    if let Some(h) = hz {
                        p.vline(VLine::new("current H_z", h).color(MARKER_COLOR).width(2.0));
                        let pts: Vec<[f64; 2]> = sw
                            .cameras
                            .iter()
                            .filter_map(|&i| model.camera(i))
                            .map(|c| {
                                let v = if which == 0 {
                                    c.view_direction
                                } else {
                                    c.angle_of_view
                                };
                                [h, v.to_degrees()]
                            })
                            .filter(|p| p[1].is_finite())
                            .collect();
                        p.points(
                            Points::new("", PlotPoints::new(pts))
                                .color(MARKER_COLOR)
                                .radius(2.5),
                        );
                    }
                });
        });
    };

    ui.horizontal(|ui| {
        sweep_plot(ui, "vd", "View direction (deg) — Fig. 8", 0);
        ui.add_space(gap);
        sweep_plot(ui, "aov", "Angle of view (deg) — Fig. 9", 1);
    });
    ui.add_space(gap);
    ui.horizontal(|ui| {
        ui.vertical(|ui| {
            title_label(
                ui,
                "DOF limits from the virtual-sensor plane (mm) — Fig. 10",
                w,
            );
            let (lo, hi) = robust_range(&[&sw.dof_near, &sw.dof_far], true).unwrap_or((-1.0, 1.0));
            plot("dof", inp.refit)
                .default_y_bounds(lo, hi)
                .width(w)
                .height(h)
                .legend(legend())
                .x_axis_label("main-lens position H_z (mm)")
                .show(ui, |p| {
                    for &(a, b) in &sw.infinite_ranges {
                        p.span(
                            Span::new("infinite DOF", a..=b)
                                .fill(Color32::from_rgba_unmultiplied(120, 120, 120, 40)),
                        );
                    }
                    add_curve(p, "near limit", &sw.dof_near, QW_COLOR, 1.5, Some);
                    add_curve(p, "far limit", &sw.dof_far, PW_COLOR, 1.5, Some);
                    for (k, &x) in sw.hyperfocal.iter().enumerate() {
                        let c = if k % 2 == 0 { QW_COLOR } else { PW_COLOR };
                        p.vline(
                            VLine::new("hyperfocal", x)
                                .color(c)
                                .style(LineStyle::dashed_loose()),
                        );
                    }
                    if let Some(h) = hz {
                        p.vline(VLine::new("current H_z", h).color(MARKER_COLOR).width(2.0));
                    }
                });
        });
        ui.add_space(gap);
        let hi = robust_range(&[&ax.baseline, &ax.baseline_theory], true).map_or(1.0, |r| r.1);
        let hi = hi.max(ax.baseline_at_infinity.unwrap_or(0.0) * 1.2);
        axis_plot(
            ui,
            "baseline",
            "Baseline on the axis (mm) — Fig. 11",
            w,
            h,
            Some((0.0, hi)),
            model,
            inp.refit,
            |p| {
                add_curve(p, "real", &ax.baseline, Color32::BLACK, 1.5, Some);
                add_curve(
                    p,
                    "theoretical",
                    &ax.baseline_theory,
                    FOCAL_COLOR,
                    1.5,
                    Some,
                );
                if let Some(b) = ax.baseline_at_infinity {
                    p.hline(
                        HLine::new("theory at ∞", b)
                            .color(Color32::GRAY)
                            .style(LineStyle::dashed_loose()),
                    );
                }
            },
        );
    });
    ui.add_space(gap);
    ui.horizontal(|ui| {
        axis_plot(
            ui,
            "trans",
            "Transversal accuracy, log10 (mm) — Fig. 12 top",
            w,
            h,
            None,
            model,
            inp.refit,
            |p| {
                add_curve(p, "real", &ax.trans, Color32::BLACK, 1.5, log10);
                add_curve(p, "theoretical", &ax.trans_theory, FOCAL_COLOR, 1.5, log10);
            },
        );
        ui.add_space(gap);
        axis_plot(
            ui,
            "long",
            "Longitudinal accuracy, log10 (mm) — Fig. 12 bottom",
            w,
            h,
            None,
            model,
            inp.refit,
            |p| {
                add_curve(p, "real", &ax.long, Color32::BLACK, 1.5, log10);
                add_curve(p, "theoretical", &ax.long_theory, FOCAL_COLOR, 1.5, log10);
            },
        );
    });
}

/// The plots of a general design: the field along the optical axis only
/// (baseline and accuracies, Figs. 11–12); the sweeps against a main-lens
/// position have no meaning there. `axis` is `None` (or empty) when the
/// design's cameras give no field model, which is said.
pub fn axis_only_ui(ui: &mut egui::Ui, axis: Option<&AxisCurves>, refit: bool) {
    let empty = AxisCurves::default();
    let ax = axis.unwrap_or(&empty);
    if ax.baseline.is_empty() {
        ui.label("no field model for these cameras: baseline and accuracies are not available");
        return;
    }
    let avail = ui.available_size();
    let gap = 6.0;
    let sp = ui.spacing().item_spacing.x;
    let w = ((avail.x - gap - 3.0 * sp) / 2.0).max(120.0);
    let h = ((avail.y - 2.0 * 22.0 - gap) / 2.0).max(80.0);
    let simple =
        |ui: &mut egui::Ui, id: &str, title: &str, add: &dyn Fn(&mut egui_plot::PlotUi<'_>)| {
            ui.vertical(|ui| {
                title_label(ui, title, w);
                plot(id, refit)
                    .width(w)
                    .height(h)
                    .legend(legend())
                    .x_axis_label("z on the optical axis (mm)")
                    .show(ui, |p| add(p));
            });
        };
    ui.horizontal(|ui| {
        simple(
            ui,
            "baseline",
            "Baseline on the axis (mm) — Fig. 11",
            &|p| {
                add_curve(p, "real", &ax.baseline, Color32::BLACK, 1.5, Some);
                add_curve(
                    p,
                    "theoretical",
                    &ax.baseline_theory,
                    FOCAL_COLOR,
                    1.5,
                    Some,
                );
            },
        );
        ui.add_space(gap);
        simple(ui, "seeing", "Cameras seeing each depth", &|p| {
            let pts: Vec<[f64; 2]> = ax.seeing.iter().map(|&(z, n)| [z, n as f64]).collect();
            p.line(Line::new("cameras", PlotPoints::from(pts)).color(QW_COLOR));
        });
    });
    ui.add_space(gap);
    ui.horizontal(|ui| {
        simple(
            ui,
            "trans",
            "Transversal accuracy, log10 (mm) — Fig. 12 top",
            &|p| {
                add_curve(p, "real", &ax.trans, Color32::BLACK, 1.5, log10);
                add_curve(p, "theoretical", &ax.trans_theory, FOCAL_COLOR, 1.5, log10);
            },
        );
        ui.add_space(gap);
        simple(
            ui,
            "long",
            "Longitudinal accuracy, log10 (mm) — Fig. 12 bottom",
            &|p| {
                add_curve(p, "real", &ax.long, Color32::BLACK, 1.5, log10);
                add_curve(p, "theoretical", &ax.long_theory, FOCAL_COLOR, 1.5, log10);
            },
        );
    });
}

/// A plot along the axis with the vertical markers of Figs. 11–12.
#[allow(clippy::too_many_arguments)]
fn axis_plot(
    ui: &mut egui::Ui,
    id: &str,
    title: &str,
    w: f32,
    h: f32,
    y_bounds: Option<(f64, f64)>,
    model: &Model,
    refit: bool,
    add: impl FnOnce(&mut egui_plot::PlotUi<'_>),
) {
    ui.vertical(|ui| {
        title_label(ui, title, w);
        let mut p = plot(id, refit);
        if let Some((lo, hi)) = y_bounds {
            p = p.default_y_bounds(lo, hi);
        }
        p.width(w)
            .height(h)
            .legend(legend())
            .x_axis_label("z on the optical axis (mm)")
            .show(ui, |p| {
                add(p);
                let pl = &model.planes;
                if model.spec.main_lens.is_some() {
                    p.vline(
                        VLine::new("main lens", model.front_principal_plane()).color(Color32::GRAY),
                    );
                }
                if let Some(z) = pl.front_focal_plane {
                    p.vline(VLine::new("front focal plane", z).color(FOCAL_COLOR));
                }
                if let Some(z) = pl.p_w.z.finite() {
                    p.vline(VLine::new("P_W", z).color(PW_COLOR));
                }
                if let Some(z) = pl.q_w.z.finite() {
                    p.vline(VLine::new("Q_W", z).color(QW_COLOR));
                }
                for v in [model.dof.near, model.dof.far] {
                    if let Some(z) = v.finite() {
                        p.vline(
                            VLine::new("DOF limits", z)
                                .color(Color32::BLACK)
                                .style(LineStyle::dashed_dense()),
                        );
                    }
                }
            });
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_break_at_undefined_values() {
        let c: Curve = vec![
            (0.0, Some(1.0)),
            (1.0, None),
            (2.0, Some(2.0)),
            (3.0, Some(0.0)),
        ];
        let s = segments(&c, Some);
        assert_eq!(s, vec![vec![[0.0, 1.0]], vec![[2.0, 2.0], [3.0, 0.0]]]);
        let s = segments(&c, log10);
        assert_eq!(s.len(), 2);
        assert_eq!(s[1], vec![[2.0, 2f64.log10()]]);
    }

    #[test]
    fn straight_runs_become_one_segment() {
        let flat: Vec<[f64; 2]> = (0..240).map(|k| [k as f64, 7.5]).collect();
        assert_eq!(simplify(flat), vec![[0.0, 7.5], [239.0, 7.5]]);
        let v: Vec<[f64; 2]> = (0..=10)
            .map(|k| [k as f64, (k as f64 - 4.0).abs()])
            .collect();
        assert_eq!(simplify(v), vec![[0.0, 4.0], [4.0, 0.0], [10.0, 6.0]]);
        // A curve keeps its points.
        let c: Vec<[f64; 2]> = (0..50).map(|k| [k as f64, (k as f64).sqrt()]).collect();
        assert_eq!(simplify(c.clone()), c);
    }
}
