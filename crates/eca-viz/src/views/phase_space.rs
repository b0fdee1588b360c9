//! The phase-space view (paper Fig. 7): every two-aperture element as a
//! parallelogram cell in `(u, s)` — ray height at the evaluation plane and
//! slope — coloured by virtual camera. The cells are drawn by the instanced
//! wgpu pipeline of [`crate::gpu`]; axes and labels by egui on top.
//!
//! Only cells inside the visible window are sent to the GPU. When the cells
//! are so many that they average less than a couple of pixels each, each
//! camera is drawn as one parallelogram — the union of its cells — instead
//! (level of detail).

use std::sync::Arc;

use eframe::egui_wgpu;
use egui::{Align2, Color32, FontId, Rect, Sense, Stroke, pos2, vec2};

use super::{PW_COLOR, QW_COLOR, camera_color, fmt_len, fmt_len_at, fmt_num, fmt_num_at};
use crate::design_model::DesignModel;
use crate::gpu::{CellInstance, CellsCallback, Transform};
use crate::model::{CellRec, CellSet, Model};
use crate::state::PhaseSettings;

/// The visible window of the phase space: `(u_min, u_max, s_min, s_max)`.
pub fn window(cells: &CellSet, s: &PhaseSettings) -> (f64, f64, f64, f64) {
    let (u0, u1, s0, s1) = cells.bbox;
    let (du, ds) = ((u1 - u0).max(1e-12) * 1.08, (s1 - s0).max(1e-15) * 1.08);
    let zoom = if s.zoom.is_finite() && s.zoom > 0.0 {
        s.zoom
    } else {
        1.0
    };
    let cu = 0.5 * (u0 + u1) + s.pan[0] * du;
    let cs = 0.5 * (s0 + s1) + s.pan[1] * ds;
    let (hu, hs) = (0.5 * du / zoom, 0.5 * ds / zoom);
    (cu - hu, cu + hu, cs - hs, cs + hs)
}

/// The rectangle the cells are drawn in, inside the view's `full` rect
/// (room for the axes on the left and at the bottom).
pub fn plot_rect(full: Rect) -> Rect {
    Rect::from_min_max(full.min + vec2(70.0, 8.0), full.max - vec2(12.0, 36.0))
}

/// Screen position of the phase-space point `(u, s)` for `rect` and `win`.
pub fn to_screen(rect: Rect, win: (f64, f64, f64, f64), u: f64, s: f64) -> egui::Pos2 {
    let (u0, u1, s0, s1) = win;
    pos2(
        rect.left() + ((u - u0) / (u1 - u0)) as f32 * rect.width(),
        rect.bottom() - ((s - s0) / (s1 - s0)) as f32 * rect.height(),
    )
}

/// The instances of the visible cells, and whether the per-camera level of
/// detail was used.
pub fn instances(
    cells: &CellSet,
    win: (f64, f64, f64, f64),
    rect: Rect,
    selected: Option<u32>,
) -> (Vec<CellInstance>, bool) {
    let (u0, u1, s0, s1) = win;
    let visible = |c: &CellRec| {
        let (mut a, mut b, mut p, mut q) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(u, s) in &c.corners {
            a = a.min(u);
            b = b.max(u);
            p = p.min(s);
            q = q.max(s);
        }
        b >= u0 && a <= u1 && q >= s0 && p <= s1
    };
    let n_visible = cells.cells.iter().filter(|c| visible(c)).count();
    let area = (rect.width() * rect.height()).max(1.0) as f64;
    // Level of detail: fewer than ~3 square points per visible cell.
    let lod = cells.per_camera || (n_visible as f64) * 3.0 > area;
    let src: &[CellRec] = if lod { &cells.outlines } else { &cells.cells };
    let (cu, cs) = (0.5 * (u0 + u1), 0.5 * (s0 + s1));
    let mut out = Vec::with_capacity(if lod { src.len() } else { n_visible });
    for c in src.iter().filter(|c| visible(c)) {
        let base = camera_color(c.camera);
        let mut col = if !lod && c.element % 2 == 1 {
            base.gamma_multiply(0.72)
        } else {
            base
        };
        col = Color32::from_rgb(col.r(), col.g(), col.b());
        if let Some(sel) = selected
            && sel != c.camera
        {
            col = col.gamma_multiply(0.25);
        }
        let [r, g, b, a] = col.to_normalized_gamma_f32();
        out.push(CellInstance {
            corners: c.corners.map(|(u, s)| [(u - cu) as f32, (s - cs) as f32]),
            color: [r, g, b, a],
        });
    }
    (out, lod)
}

/// What the instances depend on: cells serial, window bits, rect size,
/// selection.
type InstanceKey = (u64, [u64; 4], [u32; 2], Option<u32>);

/// Per-frame cache of the instances (rebuilt only when their inputs change).
#[derive(Default)]
pub struct InstanceCache {
    key: Option<InstanceKey>,
    /// The instances of the last key.
    pub instances: Arc<Vec<CellInstance>>,
    /// Whether the level of detail was used.
    pub lod: bool,
    /// Identifies `instances` for the GPU upload ([`crate::gpu::upload_key`]).
    pub serial: u64,
}

/// What the phase-space title says about the model: its two named planes
/// and its size.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseInfo {
    /// The first named plane (P_W, or a design's DMU image plane) and its
    /// name.
    pub p: (Option<f64>, &'static str),
    /// The second named plane (Q_W, or a design's pixel image plane).
    pub q: (Option<f64>, &'static str),
    /// The kind of ECA (or of DMU).
    pub kind: String,
    /// Number of cameras.
    pub cameras: usize,
    /// Number of two-aperture elements.
    pub elements: usize,
}

impl PhaseInfo {
    /// For a micro-lens model.
    pub fn of_model(model: &Model) -> PhaseInfo {
        PhaseInfo {
            p: (model.planes.p_w.z.finite(), "P_W"),
            q: (model.planes.q_w.z.finite(), "Q_W"),
            kind: match &model.section {
                Some(si) => format!("{} of the lattice", si.section.label()),
                None => model.eca.kind().as_str().to_owned(),
            },
            cameras: model.len(),
            elements: match model.section {
                Some(_) => model.cameras.iter().map(|c| c.sensor.pixels as usize).sum(),
                None => model.spec.sensor.pixels.max(0) as usize,
            },
        }
    }

    /// For a general design.
    pub fn of_design(model: &DesignModel) -> PhaseInfo {
        PhaseInfo {
            p: (model.centre_plane(), "DMU image"),
            q: (model.sensor_plane(), "pixel image"),
            kind: format!("{} design", model.design.dmu_kind().as_str()),
            cameras: model.len(),
            elements: model.eca.elements().len(),
        }
    }
}

/// Draws the phase space and handles pan (drag), zoom (wheel) and click;
/// returns the read-out line under the pointer, if it is over the cells.
#[allow(clippy::too_many_arguments)]
pub fn ui(
    ui: &mut egui::Ui,
    model: &PhaseInfo,
    cells: &CellSet,
    cells_key: u64,
    z_e: f64,
    s: &mut PhaseSettings,
    selected: &mut Option<u32>,
    cache: &mut InstanceCache,
    gpu: bool,
) -> Option<String> {
    let full = ui.available_rect_before_wrap();
    let rect = plot_rect(full);
    let response = ui.allocate_rect(full, Sense::click_and_drag());
    let win0 = window(cells, s);
    let du = (win0.1 - win0.0) / rect.width().max(1.0) as f64;
    let dsl = (win0.3 - win0.2) / rect.height().max(1.0) as f64;
    let (bu, bs) = (
        (cells.bbox.1 - cells.bbox.0).max(1e-12) * 1.08,
        (cells.bbox.3 - cells.bbox.2).max(1e-15) * 1.08,
    );
    if response.dragged() {
        let d = response.drag_delta();
        s.pan[0] -= d.x as f64 * du / bu;
        s.pan[1] += d.y as f64 * dsl / bs;
    }
    if response.double_clicked() {
        s.zoom = 1.0;
        s.pan = [0.0, 0.0];
    }
    if let Some(hp) = response.hover_pos() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let f = (scroll as f64 * 0.0025).exp() * zoom as f64;
        if f != 1.0 && rect.contains(hp) {
            // Keep the point under the pointer fixed.
            let fu = (hp.x - rect.center().x) as f64 / rect.width() as f64;
            let fs = (rect.center().y - hp.y) as f64 / rect.height() as f64;
            let new_zoom = (s.zoom * f).clamp(1e-3, 1e9);
            let k = 1.0 / s.zoom - 1.0 / new_zoom;
            s.pan[0] += fu * k;
            s.pan[1] += fs * k;
            s.zoom = new_zoom;
        }
    }
    let win = window(cells, s);
    let (u0, u1, s0, s1) = win;

    let painter = ui.painter_at(full);
    // No background fill of our own: the cells sit on the central panel's
    // fill (a second fill would double the pixels a software rasteriser
    // shades every frame).

    let key = (
        cells_key,
        [u0.to_bits(), u1.to_bits(), s0.to_bits(), s1.to_bits()],
        [rect.width() as u32, rect.height() as u32],
        *selected,
    );
    if cache.key != Some(key) {
        let (inst, lod) = instances(cells, win, rect, *selected);
        cache.instances = Arc::new(inst);
        cache.lod = lod;
        cache.serial = crate::gpu::upload_key();
        cache.key = Some(key);
    }
    if gpu {
        let transform = Transform {
            scale: [(2.0 / (u1 - u0)) as f32, (2.0 / (s1 - s0)) as f32],
            offset: [0.0, 0.0],
        };
        painter.add(egui_wgpu::Callback::new_paint_callback(
            rect,
            CellsCallback {
                instances: cache.instances.clone(),
                key: cache.serial,
                transform,
            },
        ));
    } else {
        painter.text(
            rect.center(),
            Align2::CENTER_CENTER,
            "no GPU renderer: phase-space cells are drawn by wgpu",
            FontId::proportional(14.0),
            Color32::DARK_RED,
        );
    }

    // Axes.
    let to_x = |u: f64| rect.left() + ((u - u0) / (u1 - u0)) as f32 * rect.width();
    let to_y = |sl: f64| rect.bottom() - ((sl - s0) / (s1 - s0)) as f32 * rect.height();
    let axis_col = Color32::from_gray(60);
    let font = FontId::proportional(11.0);
    painter.rect_stroke(
        rect,
        0.0,
        Stroke::new(1.0, axis_col),
        egui::StrokeKind::Outside,
    );
    for v in ticks(u0, u1, 8) {
        let x = to_x(v);
        painter.line_segment(
            [pos2(x, rect.bottom()), pos2(x, rect.bottom() + 4.0)],
            Stroke::new(1.0, axis_col),
        );
        painter.text(
            pos2(x, rect.bottom() + 5.0),
            Align2::CENTER_TOP,
            fmt_num(v),
            font.clone(),
            axis_col,
        );
    }
    for v in ticks(s0, s1, 6) {
        let y = to_y(v);
        painter.line_segment(
            [pos2(rect.left() - 4.0, y), pos2(rect.left(), y)],
            Stroke::new(1.0, axis_col),
        );
        painter.text(
            pos2(rect.left() - 6.0, y),
            Align2::RIGHT_CENTER,
            fmt_num(v),
            font.clone(),
            axis_col,
        );
    }
    painter.text(
        pos2(rect.center().x, full.bottom() - 2.0),
        Align2::CENTER_BOTTOM,
        "u: ray height at the evaluation plane (mm)",
        font.clone(),
        axis_col,
    );
    painter.text(
        pos2(full.left() + 2.0, rect.top()),
        Align2::LEFT_TOP,
        "s = dx/dz",
        font.clone(),
        axis_col,
    );

    // Which plane, and what is drawn.
    let at = |z: Option<f64>| z.is_some_and(|z| (z - z_e).abs() <= 1e-9 * z.abs().max(1.0));
    let (on_p, on_q) = (at(model.p.0), at(model.q.0));
    let plane_name = if on_p {
        format!(" = {}", model.p.1)
    } else if on_q {
        format!(" = {}", model.q.1)
    } else {
        String::new()
    };
    let title = format!(
        "evaluation plane z = {}{plane_name}  ·  {} ECA, {} cameras, {} cells{}",
        fmt_len(z_e),
        model.kind,
        model.cameras,
        if cells.per_camera {
            model.elements
        } else {
            cells.cells.len()
        },
        if cache.lod {
            " (drawn per camera: level of detail)".to_owned()
        } else if cells.element_stride > 1 {
            format!(
                " (1 element in {} drawn: level of detail)",
                cells.element_stride
            )
        } else {
            String::new()
        },
    );
    let color = if on_p {
        PW_COLOR
    } else if on_q {
        QW_COLOR
    } else {
        Color32::from_gray(20)
    };
    painter.text(
        rect.left_top() + vec2(6.0, 4.0),
        Align2::LEFT_TOP,
        title,
        FontId::proportional(12.0),
        color,
    );

    // Hover and click: the camera of the cell under the pointer.
    let pointer = response.hover_pos().filter(|p| rect.contains(*p));
    if let Some(p) = pointer {
        let u = u0 + ((p.x - rect.left()) / rect.width()) as f64 * (u1 - u0);
        let sl = s0 + ((rect.bottom() - p.y) / rect.height()) as f64 * (s1 - s0);
        let cam = cell_at(cells, u, sl);
        // Printed to the zoom's resolution: one screen point in u and s.
        let (ru, rs) = (
            (u1 - u0) / rect.width().max(1.0) as f64,
            (s1 - s0) / rect.height().max(1.0) as f64,
        );
        let mut l = format!("u = {}, s = {}", fmt_len_at(u, ru), fmt_num_at(sl, rs));
        if let Some((c, e)) = cam {
            l.push_str(&format!("  ·  camera {c}, element {e}"));
        }
        painter.text(
            rect.left_bottom() + vec2(6.0, -4.0),
            Align2::LEFT_BOTTOM,
            &l,
            FontId::monospace(12.0),
            Color32::BLACK,
        );
        if response.clicked() {
            *selected = cam.map(|(c, _)| c);
        }
        return Some(l);
    }
    None
}

/// The cell (camera, element) containing `(u, s)`, if any.
pub fn cell_at(cells: &CellSet, u: f64, s: f64) -> Option<(u32, u32)> {
    let inside = |c: &CellRec| {
        let mut sign = 0.0f64;
        for k in 0..4 {
            let (a, b) = (c.corners[k], c.corners[(k + 1) % 4]);
            let cross = (b.0 - a.0) * (s - a.1) - (b.1 - a.1) * (u - a.0);
            if cross != 0.0 {
                if sign != 0.0 && cross.signum() != sign {
                    return false;
                }
                sign = cross.signum();
            }
        }
        true
    };
    cells
        .cells
        .iter()
        .find(|c| inside(c))
        .map(|c| (c.camera, c.element))
}

/// About `n` round tick values in `[a, b]`.
pub fn ticks(a: f64, b: f64, n: usize) -> Vec<f64> {
    if !(a.is_finite() && b.is_finite() && b > a) {
        return Vec::new();
    }
    let raw = (b - a) / n.max(1) as f64;
    let e = raw.log10().floor();
    let base = 10f64.powf(e);
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * base)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * base);
    let mut v = (a / step).ceil() * step;
    let mut out = Vec::new();
    while v <= b && out.len() < 50 {
        out.push(if v.abs() < step * 1e-9 { 0.0 } else { v });
        v += step;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use eca_core::CameraSpec;

    #[test]
    fn culling_and_level_of_detail() {
        let m = Model::build(&CameraSpec::table_i_focused(), None, 1).unwrap();
        let z = m.planes.p_w.z.finite().unwrap();
        let cells = CellSet::compute(&m, z);
        let s = PhaseSettings::default();
        let big = Rect::from_min_size(pos2(0.0, 0.0), vec2(4000.0, 4000.0));
        let (inst, lod) = instances(&cells, window(&cells, &s), big, None);
        assert!(!lod);
        assert_eq!(inst.len(), 4095);
        let small = Rect::from_min_size(pos2(0.0, 0.0), vec2(60.0, 40.0));
        let (inst, lod) = instances(&cells, window(&cells, &s), small, None);
        assert!(lod);
        assert_eq!(inst.len(), 273);
        let zoomed = PhaseSettings {
            zoom: 50.0,
            ..PhaseSettings::default()
        };
        let (inst, _) = instances(&cells, window(&cells, &zoomed), big, None);
        assert!(inst.len() < 400, "{}", inst.len());
    }

    #[test]
    fn ticks_are_round() {
        assert_eq!(ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert!(ticks(1.0, f64::NAN, 5).is_empty());
    }
}
