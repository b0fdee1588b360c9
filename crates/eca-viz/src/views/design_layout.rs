//! The layout view of a general design (paper Fig. 3): the sensor, the
//! relay optics, the directional multiplexing unit — lens symbols, pinholes
//! or apertures; a light pipe's real pickup lens solid and its mirrored
//! copies dashed, with the pipe walls — the main optics and, in object
//! space, the virtual cameras (centres, virtual sensors, fields of view),
//! as the micro-lens layout draws them.
//!
//! The same world → screen map, pan, zoom and read-out as
//! [`super::layout`].

use eca_core::design::{DmuKind, Optic};
use eca_core::homogeneous::{PlaneZ, Position};
use eca_core::{ExtReal, VirtualCamera};
use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke, pos2, vec2};

use super::layout::{
    Hover, MAX_FOV, SCALE_RANGE, Scene, Xform, camera_summary, centres_at_infinity_note,
    fields_of_view, line_distance, optical_axis,
};
use super::{MARKER_COLOR, PW_COLOR, QW_COLOR, arrow, dashed, fmt_len, fmt_len_at, fmt_num};
use crate::design_model::DesignModel;
use crate::model::sample_indices;
use crate::state::LayoutSettings;

/// Colour of the DMU elements.
const DMU_COLOR: Color32 = Color32::from_rgb(0, 120, 120);
/// Colour of the relay and main optics.
const OPTIC_COLOR: Color32 = Color32::from_rgb(60, 60, 60);

/// Half the sensor's width (mm).
fn sensor_half(m: &DesignModel) -> f64 {
    let x = m.design.x();
    0.5 * x.pixel_pitch * x.pixels as f64
}

/// Lowest and highest x of the DMU elements' cells (mm).
fn dmu_extent(m: &DesignModel) -> (f64, f64) {
    let els = &m.design.x().elements;
    let lo = els
        .iter()
        .map(|e| e.centre - 0.5 * e.cell.max(e.aperture))
        .fold(f64::INFINITY, f64::min);
    let hi = els
        .iter()
        .map(|e| e.centre + 0.5 * e.cell.max(e.aperture))
        .fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (-1.0, 1.0)
    }
}

/// The half height an optic is drawn with: half its diameter, or — for an
/// unlimited optic — a default that covers the sensor and the DMU.
fn optic_half(m: &DesignModel, o: &Optic) -> f64 {
    match o.diameter {
        Some(d) if d.is_finite() && d > 0.0 => 0.5 * d,
        _ => {
            let (lo, hi) = dmu_extent(m);
            sensor_half(m).max(lo.abs()).max(hi.abs()).max(1e-6) * 1.2
        }
    }
}

/// z where a light pipe ends: the first main optic, else its width × 10.
fn pipe_end(m: &DesignModel) -> f64 {
    m.design
        .main()
        .first()
        .map(|o| o.lens.principal_plane_z)
        .filter(|z| z.is_finite() && *z > 0.0)
        .unwrap_or_else(|| 10.0 * m.design.x().elements.first().map_or(1.0, |e| e.cell))
}

/// Fits the view to the design in `rect`.
pub fn fit(m: &DesignModel, rect: Rect, s: &mut LayoutSettings) {
    let d = &m.design;
    let optics = || d.relay().iter().chain(d.main());
    let mut zmin = d.sensor_z().min(0.0);
    let mut zmax = 0.0f64;
    for o in optics() {
        let z = o.lens.principal_plane_z;
        zmin = zmin.min(z);
        zmax = zmax.max(z).max(z + o.lens.principal_plane_separation);
    }
    let span0 = (zmax - zmin).max(d.sensor_z().abs()).max(1e-6);
    // Room in object space beyond the last element, for the cameras'
    // fields of view.
    zmax += 0.6 * span0;
    let cap = 6.0 * span0;
    for z in [m.centre_plane(), m.sensor_plane()].into_iter().flatten() {
        if (z - zmax).abs() <= cap {
            zmax = zmax.max(z);
            zmin = zmin.min(z);
        }
    }
    let (lo, hi) = dmu_extent(m);
    let mut xhalf = sensor_half(m).max(lo.abs()).max(hi.abs());
    for o in optics() {
        xhalf = xhalf.max(optic_half(m, o));
    }
    // Camera centres and virtual sensors inside that z range, within reason.
    let xcap = 3.0 * xhalf.max(1e-9);
    let inside = |z: f64| z >= zmin && z <= zmax;
    for c in [m.camera(0), m.camera(m.len().saturating_sub(1))]
        .into_iter()
        .flatten()
    {
        if let Position::Finite { x, z } = c.centre
            && inside(z)
        {
            xhalf = xhalf.max(x.abs().min(xcap));
        }
        if c.sensor.plane.finite().is_some_and(inside) {
            xhalf = xhalf
                .max(c.sensor.min.abs().min(xcap))
                .max(c.sensor.max.abs().min(xcap));
        }
    }
    let xhalf = xhalf.max(1e-9) * 1.4;
    let span = (zmax - zmin).max(1e-9) * 1.3;
    s.centre_z = 0.5 * (zmax + zmin);
    s.centre_x = 0.0;
    s.scale_z = (rect.width() as f64 / span).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    s.scale_x = (rect.height() as f64 / (2.0 * xhalf)).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    s.needs_fit = false;
}

/// Index of the camera nearest `p` on screen within `radius` points (by its
/// centre, or by its field's axis for a camera at infinity).
pub fn camera_at(m: &DesignModel, t: &Xform, p: Pos2, radius: f32) -> Option<u32> {
    let (px, py) = (p.x as f64, p.y as f64);
    let mut best: Option<(f64, u32)> = None;
    for (i, c) in m.cameras.iter().enumerate() {
        let d = match (c.centre, c.sensor.plane) {
            (Position::Finite { x, z }, _) => {
                let (sx, sy) = t.screen(z, x);
                (sx - px).hypot(sy - py)
            }
            (Position::AtInfinity { slope }, PlaneZ::Finite(zs)) => {
                let a = t.screen(zs, c.sensor.centre);
                line_distance((px, py), a, t.dir(1.0, slope))
            }
            (Position::AtInfinity { .. }, PlaneZ::Infinity) => continue,
        };
        if d <= radius as f64 && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, i as u32));
        }
    }
    best.map(|(_, i)| i)
}

impl Scene for DesignModel {
    fn fit(&self, rect: Rect, s: &mut LayoutSettings) {
        fit(self, rect, s);
    }
    fn camera_at(&self, t: &Xform, p: Pos2, radius: f32) -> Option<u32> {
        camera_at(self, t, p, radius)
    }
    fn draw(&self, painter: &egui::Painter, t: &Xform, s: &LayoutSettings, selected: Option<u32>) {
        draw(painter, self, t, s, selected);
    }
    fn field(&self) -> Option<&eca_core::field::Field> {
        self.field.as_ref()
    }
    fn readout_lines(&self, hover: Option<&Hover>, selected: Option<u32>) -> Vec<String> {
        readout_lines(self, hover, selected)
    }
}

/// One line about what the general path adds to camera `i`.
pub fn design_camera_summary(m: &DesignModel, i: usize) -> Option<String> {
    let dc = m.design_camera(i)?;
    let copy = if let Some(u) = dc.offset {
        format!(
            "pixel offset {u} (centre spread {}, direction spread {} rad)",
            fmt_len(dc.centre_spread),
            fmt_num(dc.direction_spread)
        )
    } else if m.design.dmu_kind() == DmuKind::LightPipe {
        if dc.label == 0 {
            "pickup lens".to_owned()
        } else {
            format!("mirror copy {}", dc.label)
        }
    } else {
        format!("element {}", dc.element)
    };
    Some(format!(
        "  {copy}, pixels {}–{} ({} paired), aperture fraction {}–{}, effective aperture {}",
        dc.pixels.0,
        dc.pixels.1,
        dc.paired,
        fmt_num(dc.fraction_min),
        fmt_num(dc.fraction_max),
        fmt_len(dc.effective_aperture)
    ))
}

/// The read-out lines: the point under the pointer, the camera under it,
/// the selected camera, a summary and the controls.
pub fn readout_lines(m: &DesignModel, hover: Option<&Hover>, selected: Option<u32>) -> Vec<String> {
    let mut lines = Vec::new();
    if let Some(h) = hover {
        if let Some((z, x)) = h.world {
            let (rz, rx) = h.resolution;
            let mut l = format!("z = {}, x = {}", fmt_len_at(z, rz), fmt_len_at(x, rx));
            if let Some(n) = h.seeing {
                l.push_str(&format!(
                    "  ·  seen by {n} camera{}",
                    if n == 1 { "" } else { "s" }
                ));
            }
            lines.push(l);
        }
        if let Some(c) = h.camera.and_then(|i| m.camera(i as usize)) {
            lines.push(camera_summary(&c));
        }
    }
    if let Some(i) = selected.filter(|&i| (i as usize) < m.len()) {
        if let Some(c) = m.camera(i as usize) {
            lines.push(format!("selected: {}", camera_summary(&c)));
        }
        if let Some(l) = design_camera_summary(m, i as usize) {
            lines.push(l);
        }
    }
    lines.push(format!(
        "{} cameras ({} DMU, {} pairing), {} two-aperture elements",
        m.len(),
        m.design.dmu_kind().as_str(),
        m.design.pairing().as_str(),
        m.eca.elements().len()
    ));
    lines.push("drag: pan · wheel: zoom · shift+wheel: zoom x · double-click: fit".into());
    lines
}

/// A lens symbol: a vertical line at `z` from `-half..half` around `x0`
/// with outward arrows for a converging lens (inward for a diverging one);
/// dashed for a light pipe's mirror copy.
#[allow(clippy::too_many_arguments)]
fn lens_symbol(
    painter: &egui::Painter,
    t: &Xform,
    z: f64,
    x0: f64,
    half: f64,
    f: f64,
    stroke: Stroke,
    dash: bool,
) {
    let a = t.pos(z, x0 - half);
    let b = t.pos(z, x0 + half);
    if dash {
        dashed(painter, a, b, stroke);
    } else {
        painter.line_segment([a, b], stroke);
    }
    let len = (b.y - a.y).abs().min(24.0) * 0.5;
    if len >= 3.0 {
        if f > 0.0 {
            arrow(painter, b + vec2(0.0, len), b, stroke.color);
            arrow(painter, a - vec2(0.0, len), a, stroke.color);
        } else {
            arrow(painter, b, b + vec2(0.0, len), stroke.color);
            arrow(painter, a, a - vec2(0.0, len), stroke.color);
        }
    }
}

/// Draws the relay or main optics.
fn optics(painter: &egui::Painter, m: &DesignModel, t: &Xform, list: &str, font: &FontId) {
    let v = if list == "relay" {
        m.design.relay()
    } else {
        m.design.main()
    };
    for (i, o) in v.iter().enumerate() {
        let half = optic_half(m, o);
        let z = o.lens.principal_plane_z;
        let stroke = Stroke::new(2.0, OPTIC_COLOR);
        lens_symbol(painter, t, z, 0.0, half, o.lens.focal_length, stroke, false);
        let sep = o.lens.principal_plane_separation;
        if sep != 0.0 {
            lens_symbol(
                painter,
                t,
                z + sep,
                0.0,
                half,
                o.lens.focal_length,
                stroke,
                false,
            );
        }
        let name = m.optic_name(list, i);
        let name = if name.is_empty() {
            format!("{list} {i}")
        } else {
            name.to_owned()
        };
        let unlimited = if o.diameter.is_none() {
            ", unlimited"
        } else {
            ""
        };
        painter.text(
            t.pos(z, half) + vec2(4.0, -4.0),
            Align2::LEFT_BOTTOM,
            format!("{name} f = {}{unlimited}", fmt_len(o.lens.focal_length)),
            font.clone(),
            OPTIC_COLOR,
        );
    }
}

/// Draws the DMU: lens symbols, pinholes or apertures; a light pipe's
/// mirrored copies dashed and faded, and the pipe's walls.
fn dmu(painter: &egui::Painter, m: &DesignModel, t: &Xform, selected: Option<u32>) {
    let kind = m.design.dmu_kind();
    let sel_element = selected
        .and_then(|i| m.design_camera(i as usize))
        .map(|c| c.element as usize);
    for (k, e) in m.design.x().elements.iter().enumerate() {
        let copy = kind == DmuKind::LightPipe && e.label != 0;
        let col = if copy {
            DMU_COLOR.gamma_multiply(0.45)
        } else {
            DMU_COLOR
        };
        let col = if sel_element == Some(k) {
            MARKER_COLOR
        } else {
            col
        };
        let half = 0.5 * e.aperture;
        match e.focal_length {
            Some(f) => {
                lens_symbol(
                    painter,
                    t,
                    0.0,
                    e.centre,
                    half,
                    f,
                    Stroke::new(1.6, col),
                    copy,
                );
            }
            None => {
                // An opening of the aperture's width in an opaque stop that
                // fills the rest of the cell.
                let cell = 0.5 * e.cell.max(e.aperture);
                let stroke = Stroke::new(3.0, col);
                for (a, b) in [
                    (e.centre - cell, e.centre - half),
                    (e.centre + half, e.centre + cell),
                ] {
                    let (pa, pb) = (t.pos(0.0, a), t.pos(0.0, b));
                    if (pa.y - pb.y).abs() >= 0.5 {
                        painter.line_segment([pa, pb], stroke);
                    }
                }
                let c = t.pos(0.0, e.centre);
                painter.line_segment(
                    [c - vec2(3.0, 0.0), c + vec2(3.0, 0.0)],
                    Stroke::new(1.0, col),
                );
                if kind == DmuKind::Apertures || e.cell > e.aperture {
                    // Edges of the opening.
                    for x in [e.centre - half, e.centre + half] {
                        let p = t.pos(0.0, x);
                        painter.line_segment(
                            [p - vec2(4.0, 0.0), p + vec2(4.0, 0.0)],
                            Stroke::new(1.0, col),
                        );
                    }
                }
            }
        }
    }
    let font = FontId::proportional(12.0);
    let (lo, hi) = dmu_extent(m);
    if kind == DmuKind::LightPipe {
        // The pipe's walls: the real cell's edges, from the DMU to the
        // first main optic.
        let real = m.design.x().elements.iter().find(|e| e.label == 0);
        if let Some(e) = real {
            let w = 0.5 * e.cell;
            let z1 = pipe_end(m);
            let wall = Stroke::new(2.0, Color32::from_gray(110));
            for x in [e.mirror.1 - w, e.mirror.1 + w] {
                painter.line_segment([t.pos(0.0, x), t.pos(z1, x)], wall);
            }
            painter.text(
                t.pos(0.5 * z1, e.mirror.1 - w) + vec2(0.0, 3.0),
                Align2::CENTER_TOP,
                "light pipe (mirror walls)",
                font.clone(),
                Color32::from_gray(80),
            );
        }
        painter.text(
            t.pos(0.0, lo) + vec2(4.0, 20.0),
            Align2::LEFT_TOP,
            "pickup lens (solid) and its mirror copies (dashed)",
            font,
            DMU_COLOR,
        );
    } else {
        // Below the DMU when a main optic's label is above it (same plane).
        let shared = m
            .design
            .main()
            .iter()
            .any(|o| o.lens.principal_plane_z.abs() <= 1e-9);
        let (at, align, off) = if shared {
            (lo, Align2::LEFT_TOP, vec2(4.0, 4.0))
        } else {
            (hi, Align2::LEFT_BOTTOM, vec2(4.0, -4.0))
        };
        painter.text(
            t.pos(0.0, at) + off,
            align,
            format!("DMU: {}", kind.as_str()),
            font,
            DMU_COLOR,
        );
    }
}

/// The virtual sensor plane's depth-of-field band (of the middle camera).
fn dof_band(painter: &egui::Painter, m: &DesignModel, t: &Xform) {
    let Some(d) = m.dof else { return };
    let r = t.rect;
    let zs = |v: ExtReal| match v {
        ExtReal::Finite(z) => t.screen(z, 0.0).0,
        ExtReal::PosInfinity => r.right() as f64 + 10.0,
        ExtReal::NegInfinity => r.left() as f64 - 10.0,
    };
    let (a, b) = (zs(d.near), zs(d.far));
    let (a, b) = (
        a.min(b).max(r.left() as f64 - 5.0),
        a.max(b).min(r.right() as f64 + 5.0),
    );
    if a < b && d.status != eca_core::DofStatus::Infinite {
        painter.rect_filled(
            Rect::from_x_y_ranges(a as f32..=b as f32, r.y_range()),
            0.0,
            Color32::from_rgba_unmultiplied(90, 160, 255, 40),
        );
        painter.text(
            pos2(
                ((a + b) * 0.5).clamp(r.left() as f64 + 60.0, r.right() as f64 - 60.0) as f32,
                r.top() + 4.0,
            ),
            Align2::CENTER_TOP,
            "depth of field (middle camera)",
            FontId::proportional(12.0),
            Color32::from_rgb(40, 90, 170),
        );
    }
}

/// Paints the design (no interaction).
pub fn draw(
    painter: &egui::Painter,
    m: &DesignModel,
    t: &Xform,
    s: &LayoutSettings,
    selected: Option<u32>,
) {
    let (z0, z1, x0, x1) = t.window();
    let font = FontId::proportional(12.0);
    if s.show_dof {
        dof_band(painter, m, t);
    }
    optical_axis(painter, t);
    let n = m.len();
    let sel = selected.filter(|&i| (i as usize) < n);
    let camera = |i: usize| m.camera(i);
    fields_of_view(
        painter,
        t,
        s.show_fov,
        sample_indices(n, MAX_FOV, None),
        &camera,
        sel,
    );

    // Sensor.
    let zs = m.design.sensor_z();
    let half = sensor_half(m);
    let dark = Color32::from_gray(40);
    painter.line_segment([t.pos(zs, -half), t.pos(zs, half)], Stroke::new(3.0, dark));
    painter.text(
        t.pos(zs, -half) + vec2(-4.0, 4.0),
        Align2::RIGHT_TOP,
        "sensor",
        font.clone(),
        Color32::from_gray(30),
    );
    if let Some(dc) = sel.and_then(|i| m.design_camera(i as usize)) {
        let ds = m.design.x().pixel_pitch;
        let px = |v: u32| ds * (v as f64 - (m.design.x().pixels as f64 - 1.0) * 0.5);
        painter.line_segment(
            [
                t.pos(zs, px(dc.pixels.0) - 0.5 * ds),
                t.pos(zs, px(dc.pixels.1) + 0.5 * ds),
            ],
            Stroke::new(5.0, MARKER_COLOR.gamma_multiply(0.8)),
        );
    }
    optics(painter, m, t, "relay", &font);
    optics(painter, m, t, "main", &font);
    // On top of a main optic in the same plane (a programmable aperture).
    dmu(painter, m, t, sel);

    // Virtual sensors and camera centres.
    // At most a few thousand (evenly sampled, the selection included).
    for i in sample_indices(n, 4000, sel.map(|i| i as usize)) {
        if let Some(c) = m.cameras.get(i) {
            draw_camera(painter, t, c, i, (z0, z1, x0, x1));
        }
    }
    if let Some(c) = sel.and_then(|i| m.camera(i as usize)) {
        if let PlaneZ::Finite(z) = c.sensor.plane {
            painter.line_segment(
                [t.pos(z, c.sensor.min), t.pos(z, c.sensor.max)],
                Stroke::new(4.0, MARKER_COLOR),
            );
        }
        if let Position::Finite { x, z } = c.centre {
            painter.circle(
                t.pos(z, x),
                5.0,
                MARKER_COLOR,
                Stroke::new(1.5, Color32::BLACK),
            );
        }
    }
    centres_at_infinity_note(painter, t, m.camera(0).as_ref());
}

fn draw_camera(
    painter: &egui::Painter,
    t: &Xform,
    c: &VirtualCamera,
    i: usize,
    (z0, z1, x0, x1): (f64, f64, f64, f64),
) {
    if let PlaneZ::Finite(zs) = c.sensor.plane {
        let visible = zs >= z0 - 1.0 / t.scale.0
            && zs <= z1 + 1.0 / t.scale.0
            && c.sensor.max >= x0
            && c.sensor.min <= x1;
        if visible {
            let col = if i.is_multiple_of(2) {
                QW_COLOR
            } else {
                Color32::from_rgb(90, 140, 255)
            };
            let off = if i.is_multiple_of(2) { -1.5 } else { 1.5 };
            painter.line_segment(
                [
                    t.pos(zs, c.sensor.min) + vec2(off, 0.0),
                    t.pos(zs, c.sensor.max) + vec2(off, 0.0),
                ],
                Stroke::new(2.0, col.gamma_multiply(0.7)),
            );
        }
    }
    if let Position::Finite { x, z } = c.centre
        && z >= z0
        && z <= z1
        && x >= x0
        && x <= x1
    {
        painter.circle_filled(t.pos(z, x), 3.0, PW_COLOR);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_shows_the_sensor_and_every_optic() {
        for name in ["camera-array", "kaleidocamera", "external-lens-array"] {
            let (d, _) = eca_io::config::load_preset(name).unwrap();
            let m = DesignModel::build(&d.to_design(), false, 1).unwrap();
            let rect = Rect::from_min_size(pos2(0.0, 0.0), vec2(800.0, 500.0));
            let mut s = LayoutSettings::default();
            fit(&m, rect, &mut s);
            let t = Xform::new(rect, &s);
            let (z0, z1, x0, x1) = t.window();
            let zs = m.design.sensor_z();
            assert!(z0 <= zs && zs <= z1, "{name}: sensor at {zs} in {z0}..{z1}");
            for o in m.design.main().iter().chain(m.design.relay()) {
                let z = o.lens.principal_plane_z;
                assert!(z0 <= z && z <= z1, "{name}: optic at {z}");
            }
            assert!(x0 <= -sensor_half(&m) && sensor_half(&m) <= x1, "{name}");
        }
    }
}
