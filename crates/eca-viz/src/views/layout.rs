//! The layout view (paper Fig. 6): the sensor, the micro-lens array, the
//! main lens and, in object space, the virtual cameras — centres, virtual
//! sensors and fields of view — with P_W, Q_W, the front focal plane and the
//! depth-of-field band.
//!
//! Coordinates: z to the right, x up, separate scales (points per mm) for
//! each, kept in `f64` until the very last step so that pan and zoom stay
//! exact from a pixel pitch to metres. Everything is culled to the visible
//! window; dense rows of cameras are drawn as one stroke when they fall
//! closer than a couple of points.

use eca_core::homogeneous::{Nature, PlaneZ, Position};
use eca_core::{DofStatus, ExtReal, VirtualCamera};
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, pos2, vec2};

use super::{
    FOCAL_COLOR, MARKER_COLOR, PW_COLOR, QW_COLOR, arrow, dashed, fmt_len, fmt_len_at, fmt_num,
};
use crate::model::{Model, sample_indices};
use crate::state::LayoutSettings;

/// Smallest and largest scale (points per mm): 1 m per point to 1 nm per
/// point, with room on both sides of the six decades from a pixel pitch to
/// metres.
pub const SCALE_RANGE: (f64, f64) = (1e-4, 1e7);

/// Most field-of-view cones drawn (evenly spaced cameras, ends included).
pub const MAX_FOV: usize = 24;

/// The world → screen map of the view.
#[derive(Clone, Copy, Debug)]
pub struct Xform {
    /// Screen rectangle.
    pub rect: Rect,
    /// World point at the centre of `rect` (z, x).
    pub centre: (f64, f64),
    /// Points per mm along z and x.
    pub scale: (f64, f64),
}

impl Xform {
    /// From the saved settings.
    pub fn new(rect: Rect, s: &LayoutSettings) -> Xform {
        Xform {
            rect,
            centre: (s.centre_z, s.centre_x),
            scale: (s.scale_z, s.scale_x),
        }
    }

    /// Screen position (f64) of a world point.
    pub fn screen(&self, z: f64, x: f64) -> (f64, f64) {
        let c = self.rect.center();
        (
            c.x as f64 + (z - self.centre.0) * self.scale.0,
            c.y as f64 - (x - self.centre.1) * self.scale.1,
        )
    }

    /// Screen direction of a world direction `(dz, dx)`.
    pub fn dir(&self, dz: f64, dx: f64) -> (f64, f64) {
        (dz * self.scale.0, -dx * self.scale.1)
    }

    /// World point under a screen position.
    pub fn world(&self, p: Pos2) -> (f64, f64) {
        let c = self.rect.center();
        (
            self.centre.0 + (p.x - c.x) as f64 / self.scale.0,
            self.centre.1 - (p.y - c.y) as f64 / self.scale.1,
        )
    }

    /// The visible world window `(z0, z1, x0, x1)`.
    pub fn window(&self) -> (f64, f64, f64, f64) {
        let (z0, x1) = self.world(self.rect.left_top());
        let (z1, x0) = self.world(self.rect.right_bottom());
        (z0, z1, x0, x1)
    }

    pub(crate) fn pos(&self, z: f64, x: f64) -> Pos2 {
        let (a, b) = self.screen(z, x);
        to_pos(a, b)
    }
}

fn to_pos(a: f64, b: f64) -> Pos2 {
    // Far-away points are clamped: the painter clips at the rect anyway.
    let c = |v: f64| v.clamp(-1e6, 1e6) as f32;
    pos2(c(a), c(b))
}

/// Fits the view to the scene of `model` in `rect`.
pub fn fit(model: &Model, rect: Rect, s: &mut LayoutSettings) {
    let spec = &model.spec;
    let b = spec.mla.sensor_distance;
    let main = model.eca.camera_spec().main_lens();
    let f = main.map_or(10.0 * b, |m| m.focal_length);
    let cap = 25.0 * f.max(b);
    let mut zmax = model.front_principal_plane().max(b);
    for z in [
        model.planes.p_w.z.finite(),
        model.planes.q_w.z.finite(),
        model.planes.front_focal_plane,
    ]
    .into_iter()
    .flatten()
    {
        if z.abs() <= cap {
            zmax = zmax.max(z);
        }
    }
    let zmin = -b;
    let mut zmin2 = zmin;
    for z in [model.planes.p_w.z.finite(), model.planes.q_w.z.finite()]
        .into_iter()
        .flatten()
    {
        if z.abs() <= cap {
            zmin2 = zmin2.min(z);
        }
    }
    let sensor_half = 0.5 * spec.sensor.pixel_pitch * spec.sensor.pixels as f64;
    let mla_half = 0.5 * spec.mla.pitch * spec.mla.lenses as f64 + spec.mla.shift.abs();
    let lens_half = main.map_or(0.0, |m| 0.5 * m.diameter);
    let mut xhalf = sensor_half.max(mla_half).max(lens_half).max(1e-9);
    // Camera centres and virtual sensors, within reason.
    let xcap = 20.0 * xhalf;
    for i in [0, model.len().saturating_sub(1)] {
        if let Some(c) = model.camera(i) {
            if let Position::Finite { x, .. } = c.centre {
                xhalf = xhalf.max(x.abs().min(xcap));
            }
            if c.sensor.plane.finite().is_some() {
                xhalf = xhalf
                    .max(c.sensor.min.abs().min(xcap))
                    .max(c.sensor.max.abs().min(xcap));
            }
        }
    }
    let xhalf = xhalf * 1.15;
    let span = (zmax - zmin2).max(1e-9) * 1.3;
    s.centre_z = 0.5 * (zmax + zmin2) + 0.05 * span;
    s.centre_x = 0.0;
    s.scale_z = (rect.width() as f64 / span).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    s.scale_x = (rect.height() as f64 / (2.0 * xhalf)).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    s.needs_fit = false;
}

/// Zooms the view by `fz` along z and `fx` along x, keeping the world point
/// under `p` where it is; scales stay within [`SCALE_RANGE`].
pub fn zoom_about(s: &mut LayoutSettings, rect: Rect, p: Pos2, fz: f64, fx: f64) {
    let before = Xform::new(rect, s).world(p);
    if fz.is_finite() && fz > 0.0 {
        s.scale_z = (s.scale_z * fz).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    }
    if fx.is_finite() && fx > 0.0 {
        s.scale_x = (s.scale_x * fx).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
    }
    let after = Xform::new(rect, s).world(p);
    s.centre_z += before.0 - after.0;
    s.centre_x += before.1 - after.1;
}

/// A line in screen space: a point and a direction.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SLine {
    p: (f64, f64),
    d: (f64, f64),
}

/// A point of the meridional plane as the layout draws it.
#[derive(Clone, Copy, Debug)]
enum Pt {
    At(f64, f64),
    /// Direction of slope dx/dz.
    Dir(f64),
}

fn centre_pt(c: &VirtualCamera) -> Pt {
    match c.centre {
        Position::Finite { x, z } => Pt::At(z, x),
        Position::AtInfinity { slope } => Pt::Dir(slope),
    }
}

fn sensor_pt(c: &VirtualCamera, v: f64) -> Pt {
    match c.sensor.plane {
        PlaneZ::Finite(z) => Pt::At(z, v),
        PlaneZ::Infinity => Pt::Dir(v),
    }
}

fn line_through(t: &Xform, a: Pt, b: Pt) -> Option<SLine> {
    let l = match (a, b) {
        (Pt::At(za, xa), Pt::At(zb, xb)) => {
            let pa = t.screen(za, xa);
            let pb = t.screen(zb, xb);
            SLine {
                p: pa,
                d: (pb.0 - pa.0, pb.1 - pa.1),
            }
        }
        (Pt::At(z, x), Pt::Dir(s)) | (Pt::Dir(s), Pt::At(z, x)) => SLine {
            p: t.screen(z, x),
            d: t.dir(1.0, s),
        },
        (Pt::Dir(_), Pt::Dir(_)) => return None,
    };
    let n = l.d.0.hypot(l.d.1);
    (n > 0.0 && n.is_finite()).then(|| SLine {
        p: l.p,
        d: (l.d.0 / n, l.d.1 / n),
    })
}

/// Clips the infinite line to `r` (expanded); returns the visible segment.
pub(crate) fn clip_line(l: SLine, r: Rect) -> Option<[Pos2; 2]> {
    let (x0, x1, y0, y1) = (
        r.left() as f64 - 2.0,
        r.right() as f64 + 2.0,
        r.top() as f64 - 2.0,
        r.bottom() as f64 + 2.0,
    );
    let mut t0 = f64::NEG_INFINITY;
    let mut t1 = f64::INFINITY;
    for (p, d, lo, hi) in [(l.p.0, l.d.0, x0, x1), (l.p.1, l.d.1, y0, y1)] {
        if d.abs() < 1e-15 {
            if p < lo || p > hi {
                return None;
            }
        } else {
            let a = (lo - p) / d;
            let b = (hi - p) / d;
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
    }
    (t0 <= t1 && t0.is_finite() && t1.is_finite()).then(|| {
        [
            to_pos(l.p.0 + t0 * l.d.0, l.p.1 + t0 * l.d.1),
            to_pos(l.p.0 + t1 * l.d.0, l.p.1 + t1 * l.d.1),
        ]
    })
}

/// Sutherland–Hodgman clip of a polygon (f64 screen coordinates) to `r`.
fn clip_polygon(poly: &[(f64, f64)], r: Rect) -> Vec<Pos2> {
    let edges: [(usize, f64, bool); 4] = [
        (0, r.left() as f64 - 1.0, true),
        (0, r.right() as f64 + 1.0, false),
        (1, r.top() as f64 - 1.0, true),
        (1, r.bottom() as f64 + 1.0, false),
    ];
    let mut pts: Vec<(f64, f64)> = poly.to_vec();
    for (axis, v, keep_greater) in edges {
        let inside = |p: &(f64, f64)| {
            let c = if axis == 0 { p.0 } else { p.1 };
            if keep_greater { c >= v } else { c <= v }
        };
        let mut out = Vec::with_capacity(pts.len() + 2);
        for i in 0..pts.len() {
            let a = pts[i];
            let b = pts[(i + 1) % pts.len()];
            let (ia, ib) = (inside(&a), inside(&b));
            if ia {
                out.push(a);
            }
            if ia != ib {
                let (ca, cb) = if axis == 0 { (a.0, b.0) } else { (a.1, b.1) };
                let t = (v - ca) / (cb - ca);
                out.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            }
        }
        pts = out;
        if pts.is_empty() {
            break;
        }
    }
    pts.into_iter().map(|(a, b)| to_pos(a, b)).collect()
}

/// The two edges of a camera's field of view as screen lines.
pub(crate) fn fov_lines(t: &Xform, c: &VirtualCamera) -> Option<[SLine; 2]> {
    let centre = centre_pt(c);
    let a = line_through(t, centre, sensor_pt(c, c.sensor.min))?;
    let b = line_through(t, centre, sensor_pt(c, c.sensor.max))?;
    Some([a, b])
}

/// The field of view of a camera as polygons (the two nappes, or a band for
/// a camera at infinity), clipped to the view.
pub(crate) fn fov_polygons(t: &Xform, c: &VirtualCamera) -> Vec<Vec<Pos2>> {
    let Some([a, b]) = fov_lines(t, c) else {
        return Vec::new();
    };
    let k = 1e7;
    let far = |l: &SLine, s: f64| (l.p.0 + s * k * l.d.0, l.p.1 + s * k * l.d.1);
    let polys: Vec<Vec<(f64, f64)>> = match centre_pt(c) {
        Pt::At(..) => {
            // Both lines start at the centre; orient both toward the sensor.
            let p = a.p;
            vec![
                vec![p, far(&a, 1.0), far(&b, 1.0)],
                vec![p, far(&a, -1.0), far(&b, -1.0)],
            ]
        }
        Pt::Dir(_) => vec![vec![
            far(&a, -1.0),
            far(&a, 1.0),
            far(&b, 1.0),
            far(&b, -1.0),
        ]],
    };
    polys
        .iter()
        .map(|p| clip_polygon(p, t.rect))
        .filter(|p| p.len() >= 3)
        .collect()
}

/// What the pointer is over.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Hover {
    /// World position (z, x), mm.
    pub world: Option<(f64, f64)>,
    /// The camera whose centre is nearest the pointer (within 12 points).
    pub camera: Option<u32>,
    /// How many cameras see the point under the pointer.
    pub seeing: Option<u32>,
    /// World length of one screen point (z, x), mm: the precision the
    /// coordinates are printed with.
    pub resolution: (f64, f64),
}

/// Index of the camera nearest `p` on screen, within `radius` points: by
/// its centre, or — for a camera whose centre is at infinity (an
/// orthographic camera, which has no point to click) — by the axis of its
/// field of view, the line of its direction through its virtual sensor's
/// centre.
pub fn camera_at(model: &Model, t: &Xform, p: Pos2, radius: f32) -> Option<u32> {
    let n = model.len();
    let mut best: Option<(f64, u32)> = None;
    let (px, py) = (p.x as f64, p.y as f64);
    let idx = sample_indices(n, 20_000, None);
    for i in idx {
        let Some(c) = model.camera(i) else { continue };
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

/// Distance from `p` to the line through `a` along `d` (screen points, in
/// `f64` so that far-off lines do not overflow).
pub(crate) fn line_distance(p: (f64, f64), a: (f64, f64), d: (f64, f64)) -> f64 {
    let len = d.0.hypot(d.1);
    if !(len > 0.0 && len.is_finite()) {
        return (p.0 - a.0).hypot(p.1 - a.1);
    }
    ((p.0 - a.0) * d.1 - (p.1 - a.1) * d.0).abs() / len
}

/// Pan (drag), fit (double click, a pending refit, or no scale yet) and
/// zoom (wheel, about the pointer; shift+wheel: x only) of a layout view,
/// shared by the micro-lens and the general-design layouts.
pub(crate) fn navigate(
    ui: &egui::Ui,
    response: &egui::Response,
    rect: Rect,
    s: &mut LayoutSettings,
    fit: impl Fn(&mut LayoutSettings),
) {
    if s.needs_fit || !(s.scale_z > 0.0 && s.scale_x > 0.0) {
        fit(s);
    }
    if response.dragged() {
        let d = response.drag_delta();
        s.centre_z -= d.x as f64 / s.scale_z;
        s.centre_x += d.y as f64 / s.scale_x;
    }
    if response.double_clicked() {
        fit(s);
    }
    if let Some(hp) = response.hover_pos() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta, i.zoom_delta()));
        let fz = (scroll.y as f64 * 0.0025).exp() * zoom as f64;
        let fx = (scroll.x as f64 * 0.0025).exp();
        if fz != 1.0 || fx != 1.0 {
            zoom_about(s, rect, hp, fz, fz * fx);
        }
    }
}

/// What the layout view needs of a model, whichever engine built it: the
/// micro-lens [`Model`] and the general path's [`crate::design_model::DesignModel`] implement
/// it, each with its own drawing of the camera's components; [`ui`] does the
/// rest (pan, zoom, selection, hover read-out, scale bar) once.
pub trait Scene {
    /// Sets the view to show the whole camera and its ECA.
    fn fit(&self, rect: Rect, s: &mut LayoutSettings);
    /// The camera whose centre (or field of view) is near screen point `p`.
    fn camera_at(&self, t: &Xform, p: Pos2, radius: f32) -> Option<u32>;
    /// Draws the scene.
    fn draw(&self, painter: &egui::Painter, t: &Xform, s: &LayoutSettings, selected: Option<u32>);
    /// The field model, for the hover read-out's count of cameras.
    fn field(&self) -> Option<&eca_core::field::Field>;
    /// The read-out lines for the hover state and selection.
    fn readout_lines(&self, hover: Option<&Hover>, selected: Option<u32>) -> Vec<String>;
}

impl Scene for Model {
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

/// Draws the layout of `scene` and handles pan, zoom, hover and click;
/// returns the read-out lines it drew.
pub fn ui(
    ui: &mut egui::Ui,
    scene: &dyn Scene,
    s: &mut LayoutSettings,
    selected: &mut Option<u32>,
) -> Vec<String> {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    navigate(ui, &response, rect, s, |s| scene.fit(rect, s));
    let t = Xform::new(rect, s);
    if response.clicked()
        && let Some(p) = response.interact_pointer_pos()
    {
        *selected = scene.camera_at(&t, p, 12.0);
    }
    let painter = ui.painter_at(rect);
    scene.draw(&painter, &t, s, *selected);

    // Hover read-out.
    let hover = response.hover_pos().map(|p| {
        let (z, x) = t.world(p);
        let seeing = scene.field().map(|f| {
            f.cameras_seeing(eca_core::field::ObjectPoint::Finite { x, z })
                .count() as u32
        });
        Hover {
            world: Some((z, x)),
            camera: scene.camera_at(&t, p, 12.0),
            seeing,
            resolution: (1.0 / t.scale.0, 1.0 / t.scale.1),
        }
    });
    let lines = scene.readout_lines(hover.as_ref(), *selected);
    readout(&painter, &t, &lines);
    // Above the read-out, whose lines can run the whole width.
    scale_bar(&painter, &t, READOUT_LINE * lines.len() as f32);
    lines
}

/// Height of one read-out line (points).
pub(crate) const READOUT_LINE: f32 = 15.0;

fn plane_label(name: &str, nature: Nature, front_focal: bool) -> String {
    let n = match nature {
        Nature::Real => "real",
        Nature::Virtual => "virtual",
        Nature::AtInfinity => "at infinity",
    };
    if front_focal {
        format!("{name} (front focal, {n})")
    } else {
        format!("{name} ({n})")
    }
}

/// Paints the scene (no interaction): the pure part of the view.
pub fn draw(
    painter: &egui::Painter,
    model: &Model,
    t: &Xform,
    s: &LayoutSettings,
    selected: Option<u32>,
) {
    // No background fill of our own: the central panel's fill is the
    // background. A second full-view fill would double the pixels that a
    // software rasteriser shades every frame.
    if s.show_dof {
        dof_band(painter, t, &model.dof);
    }
    optical_axis(painter, t);
    let n = model.len();
    let camera = |i: usize| model.camera(i);
    fields_of_view(
        painter,
        t,
        s.show_fov,
        sample_indices(n, MAX_FOV, selected.map(|i| i as usize)),
        &camera,
        selected,
    );
    planes(painter, t, &model.planes);
    sensor_and_mla(painter, t, &model.spec);
    if let Some(i) = selected.filter(|&i| (i as usize) < n) {
        selected_elements(painter, t, model, i);
    }
    if let Some(m) = model.eca.camera_spec().main_lens() {
        main_lens(painter, t, m);
    }
    // Real rays trace the x section's cameras (not a section's views).
    if s.show_real_rays
        && model.section.is_none()
        && let Some(i) = selected.filter(|&i| (i as usize) < n)
    {
        real_rays(painter, t, model, i);
    }
    virtual_cameras(painter, t, model, selected);
    centres_at_infinity_note(painter, t, model.camera(0).as_ref());
}

/// The depth-of-field band (two half-planes when the status is infinite),
/// labelled with its status.
pub(crate) fn dof_band(painter: &egui::Painter, t: &Xform, dof: &eca_core::DepthOfField) {
    let r = t.rect;
    let font = FontId::proportional(12.0);
    let fill = Color32::from_rgba_unmultiplied(90, 160, 255, 40);
    let zs = |v: ExtReal| match v {
        ExtReal::Finite(z) => t.screen(z, 0.0).0,
        ExtReal::PosInfinity => r.right() as f64 + 10.0,
        ExtReal::NegInfinity => r.left() as f64 - 10.0,
    };
    let (a, b) = (zs(dof.near), zs(dof.far));
    let (a, b) = (a.min(b), a.max(b));
    let band = |lo: f64, hi: f64| {
        let lo = lo.max(r.left() as f64 - 5.0);
        let hi = hi.min(r.right() as f64 + 5.0);
        (lo < hi).then(|| Rect::from_x_y_ranges(lo as f32..=hi as f32, r.y_range()))
    };
    let bands = match dof.status {
        DofStatus::Finite | DofStatus::Hyperfocal => vec![band(a, b)],
        DofStatus::Infinite => vec![
            band(r.left() as f64 - 10.0, a),
            band(b, r.right() as f64 + 10.0),
        ],
    };
    for br in bands.into_iter().flatten() {
        painter.rect_filled(br, 0.0, fill);
    }
    let label = match dof.status {
        DofStatus::Finite => "depth of field",
        DofStatus::Hyperfocal => "depth of field (hyperfocal: far limit at ∞)",
        DofStatus::Infinite => "depth of field (infinite, except the gap)",
    };
    let ax = ((a + b) * 0.5).clamp(r.left() as f64 + 60.0, r.right() as f64 - 60.0);
    painter.text(
        pos2(ax as f32, r.top() + 4.0),
        Align2::CENTER_TOP,
        label,
        font.clone(),
        Color32::from_rgb(40, 90, 170),
    );
}

/// The optical axis across the view.
pub(crate) fn optical_axis(painter: &egui::Painter, t: &Xform) {
    let r = t.rect;
    let ya = t.pos(0.0, 0.0).y;
    painter.line_segment(
        [pos2(r.left(), ya), pos2(r.right(), ya)],
        Stroke::new(1.0, Color32::from_gray(170)),
    );
}

/// The fields of view of the cameras `chosen` (red lines, when `show`), and
/// the selected camera's as a filled polygon.
pub(crate) fn fields_of_view(
    painter: &egui::Painter,
    t: &Xform,
    show: bool,
    chosen: Vec<usize>,
    camera: &dyn Fn(usize) -> Option<VirtualCamera>,
    selected: Option<u32>,
) {
    let r = t.rect;
    if show {
        let red = Color32::from_rgba_unmultiplied(220, 30, 30, 110);
        for &i in &chosen {
            if Some(i as u32) == selected {
                continue;
            }
            let Some(c) = camera(i) else { continue };
            if let Some(lines) = fov_lines(t, &c) {
                for l in lines {
                    if let Some(seg) = clip_line(l, r) {
                        painter.line_segment(seg, Stroke::new(0.8, red));
                    }
                }
            }
        }
    }
    if let Some(c) = selected.and_then(|i| camera(i as usize)) {
        for poly in fov_polygons(t, &c) {
            painter.add(Shape::convex_polygon(
                poly,
                Color32::from_rgba_unmultiplied(255, 120, 0, 50),
                Stroke::new(1.2, MARKER_COLOR),
            ));
        }
    }
}

/// P_W, Q_W and the front focal plane: a line (dashed when virtual) with its
/// label, an arrow at the edge when off screen or at infinity.
fn planes(painter: &egui::Painter, t: &Xform, pl: &eca_core::PlaneReport) {
    let r = t.rect;
    let (z0, z1, _, _) = t.window();
    let font = FontId::proportional(12.0);
    let mut label_y = r.top() + 24.0;
    let mut plane = |name: &str, z: PlaneZ, nature: Nature, ff: bool, color: Color32| {
        let label = plane_label(name, nature, ff);
        match z {
            PlaneZ::Finite(z) if z >= z0 && z <= z1 => {
                let x = t.pos(z, 0.0).x;
                let (a, b) = (pos2(x, r.top()), pos2(x, r.bottom()));
                let stroke = Stroke::new(1.3, color);
                if nature == Nature::Virtual {
                    dashed(painter, a, b, stroke);
                } else {
                    painter.line_segment([a, b], stroke);
                }
                let (lx, align) = if x > r.right() - 170.0 {
                    (x - 3.0, Align2::RIGHT_TOP)
                } else {
                    (x + 3.0, Align2::LEFT_TOP)
                };
                painter.text(pos2(lx, label_y), align, label, font.clone(), color);
            }
            PlaneZ::Finite(z) => {
                // Off screen: an arrow at the edge toward it.
                let right = z > z1;
                let xe = if right {
                    r.right() - 6.0
                } else {
                    r.left() + 6.0
                };
                let xs = if right { xe - 28.0 } else { xe + 28.0 };
                arrow(
                    painter,
                    pos2(xs, label_y + 7.0),
                    pos2(xe, label_y + 7.0),
                    color,
                );
                let align = if right {
                    Align2::RIGHT_TOP
                } else {
                    Align2::LEFT_TOP
                };
                let lx = if right { xs - 4.0 } else { xs + 4.0 };
                painter.text(
                    pos2(lx, label_y),
                    align,
                    format!("{label} at z = {}", fmt_len(z)),
                    font.clone(),
                    color,
                );
            }
            PlaneZ::Infinity => {
                let xe = r.right() - 6.0;
                arrow(
                    painter,
                    pos2(xe - 40.0, label_y + 7.0),
                    pos2(xe, label_y + 7.0),
                    color,
                );
                painter.text(
                    pos2(xe - 44.0, label_y),
                    Align2::RIGHT_TOP,
                    format!("{name} at ∞"),
                    font.clone(),
                    color,
                );
            }
        }
        label_y += 16.0;
    };
    plane("P_W", pl.p_w.z, pl.p_w.nature, pl.p_w.front_focal, PW_COLOR);
    plane("Q_W", pl.q_w.z, pl.q_w.nature, pl.q_w.front_focal, QW_COLOR);
    if let Some(zf) = pl.front_focal_plane
        && !(pl.q_w.front_focal || pl.p_w.front_focal)
    {
        plane("F", PlaneZ::Finite(zf), Nature::Real, true, FOCAL_COLOR);
    }
}

/// The sensor and the micro-lens array, with the pixel and lens boundaries
/// where they are far enough apart.
fn sensor_and_mla(painter: &egui::Painter, t: &Xform, spec: &eca_core::CameraSpec) {
    let (_, _, x0, x1) = t.window();
    let font = FontId::proportional(12.0);
    let text = Color32::from_gray(30);
    let b = spec.mla.sensor_distance;
    let ds = spec.sensor.pixel_pitch;
    let ns = spec.sensor.pixels.max(1) as f64;
    let sensor_half = 0.5 * ds * ns;
    let dark = Color32::from_gray(40);
    painter.line_segment(
        [t.pos(-b, -sensor_half), t.pos(-b, sensor_half)],
        Stroke::new(3.0, dark),
    );
    painter.text(
        t.pos(-b, -sensor_half) + vec2(-4.0, 4.0),
        Align2::RIGHT_TOP,
        "sensor",
        font.clone(),
        text,
    );
    let dp = spec.mla.pitch;
    let np = spec.mla.lenses.max(1) as f64;
    let tp = spec.mla.shift;
    let mla_lo = tp - 0.5 * dp * np;
    let mla_hi = tp + 0.5 * dp * np;
    painter.line_segment(
        [t.pos(0.0, mla_lo), t.pos(0.0, mla_hi)],
        Stroke::new(1.5, Color32::from_rgb(0, 120, 120)),
    );
    painter.text(
        t.pos(0.0, mla_hi) + vec2(4.0, -4.0),
        Align2::LEFT_BOTTOM,
        "MLA",
        font.clone(),
        text,
    );
    // Lens and pixel boundaries, only where they are far enough apart.
    let ticks = |pitch: f64, first: f64, count: f64, z: f64, len: f32, color: Color32| {
        if pitch * t.scale.1 < 5.0 {
            return;
        }
        let k0 = ((x0 - first) / pitch).floor().max(0.0);
        let k1 = ((x1 - first) / pitch).ceil().min(count);
        let mut k = k0;
        while k <= k1 {
            let p = t.pos(z, first + k * pitch);
            painter.line_segment(
                [p - vec2(len, 0.0), p + vec2(len, 0.0)],
                Stroke::new(1.0, color),
            );
            k += 1.0;
        }
    };
    ticks(ds, -sensor_half, ns, -b, 4.0, Color32::from_gray(90));
    ticks(dp, mla_lo, np, 0.0, 6.0, Color32::from_rgb(0, 120, 120));
}

/// The selected camera's pixels on the sensor and its lens(es) on the MLA.
fn selected_elements(painter: &egui::Painter, t: &Xform, model: &Model, i: u32) {
    let spec = &model.spec;
    let b = spec.mla.sensor_distance;
    let ds = spec.sensor.pixel_pitch;
    let dp = spec.mla.pitch;
    let orange = Stroke::new(5.0, MARKER_COLOR.gamma_multiply(0.8));
    if let (Some(((t0, v0), (t1, v1))), Ok(cam)) =
        (model.element_range(i as usize), spec.validate())
    {
        let (va, vb) = (v0.min(v1), v0.max(v1));
        if model.kind_is_pixel_offset() {
            // Pixels at one offset, spread over the lenses (sampled).
            let m = model.pixels_per_lens() as u32;
            let step = ((t1 - t0) / 400).max(1);
            let mut k = 0;
            while k <= t1 - t0 {
                let c = cam.pixel_centre(va + k * m);
                painter.line_segment([t.pos(-b, c - 0.5 * ds), t.pos(-b, c + 0.5 * ds)], orange);
                k += step;
            }
        } else {
            let lo = cam.pixel_centre(va) - 0.5 * ds;
            let hi = cam.pixel_centre(vb) + 0.5 * ds;
            painter.line_segment([t.pos(-b, lo), t.pos(-b, hi)], orange);
        }
        let (ta, tb) = (t0.min(t1), t0.max(t1));
        let la = cam.lens_centre(ta) - 0.5 * dp;
        let lb = cam.lens_centre(tb) + 0.5 * dp;
        painter.line_segment(
            [t.pos(0.0, la), t.pos(0.0, lb)],
            Stroke::new(3.0, MARKER_COLOR),
        );
    }
}

/// The colour of the real rays of a prescription main lens.
pub const REAL_RAY_COLOR: Color32 = Color32::from_rgb(200, 0, 160);

/// Chief rays of the selected camera drawn through the main lens.
const REAL_RAYS: u32 = 15;

/// The selected camera's chief rays traced through a prescription main
/// lens (docs/validity.md): from the micro-lens array through the real
/// surfaces into object space, out to twice the first-order centre's
/// distance; a ray the lens stops ends grey where it is stopped. Nothing
/// for a thick main lens.
fn real_rays(painter: &egui::Painter, t: &Xform, model: &Model, i: u32) {
    use eca_core::prescription::Traced;
    let Some(paths) = eca_core::validity::camera_rays(&model.eca, i as usize, REAL_RAYS) else {
        return;
    };
    let reach = match model.camera(i as usize).map(|c| c.centre) {
        Some(Position::Finite { z, .. }) => 2.0 * z.abs().max(1.0),
        _ => 1e4,
    };
    for p in &paths {
        let mut pts = vec![t.pos(p.start.1, p.start.0)];
        pts.extend(p.hits.iter().map(|&(x, z)| t.pos(z, x)));
        let col = match p.traced {
            Traced::Object { point, direction } => {
                let k = reach / direction.1.abs().max(1e-9);
                pts.push(t.pos(point.1 + k * direction.1, point.0 + k * direction.0));
                REAL_RAY_COLOR
            }
            _ => Color32::from_gray(150),
        };
        painter.add(Shape::line(pts, Stroke::new(1.2, col)));
    }
}

/// The main lens: its principal planes with the converging-lens arrows.
fn main_lens(painter: &egui::Painter, t: &Xform, m: &eca_core::spec::MainLens) {
    let font = FontId::proportional(12.0);
    let half = 0.5 * m.diameter;
    let col = Color32::from_rgb(60, 60, 60);
    for (zp, name) in [
        (m.position, "H"),
        (m.position + m.principal_plane_separation, "H'"),
    ] {
        let a = t.pos(zp, -half);
        let bpt = t.pos(zp, half);
        painter.line_segment([a, bpt], Stroke::new(2.0, col));
        arrow(painter, bpt + vec2(0.0, 12.0), bpt, col);
        arrow(painter, a - vec2(0.0, 12.0), a, col);
        if m.principal_plane_separation != 0.0 || name == "H" {
            painter.text(
                bpt + vec2(4.0, -2.0),
                Align2::LEFT_BOTTOM,
                name,
                font.clone(),
                col,
            );
        }
    }
    painter.text(
        t.pos(m.position, -half) + vec2(4.0, 4.0),
        Align2::LEFT_TOP,
        format!(
            "main lens{} f = {}",
            if m.anchor.is_some() {
                " (prescription)"
            } else {
                ""
            },
            fmt_len(m.focal_length)
        ),
        font.clone(),
        col,
    );
}

/// The virtual sensors (merged into their union when many share a plane)
/// and the camera centres (a line when too dense to tell apart), the
/// selected camera's virtual pixels and centre on top.
fn virtual_cameras(painter: &egui::Painter, t: &Xform, model: &Model, selected: Option<u32>) {
    let (z0, z1, x0, x1) = t.window();
    let n = model.len();
    let dense = {
        let a = model.camera(0);
        let b = model.camera(n.saturating_sub(1));
        match (a.map(|c| c.centre), b.map(|c| c.centre)) {
            (Some(Position::Finite { x: xa, z: za }), Some(Position::Finite { x: xb, z: zb })) => {
                let d = t.pos(za, xa).distance(t.pos(zb, xb));
                n > 1 && d / ((n - 1) as f32) < 2.5
            }
            _ => false,
        }
    };
    let all = sample_indices(n, 4000, selected.map(|i| i as usize));
    // Level of detail: many virtual sensors on one plane are drawn as their
    // union plus a tick at each sensor's edge, instead of overlapping strokes.
    let merge = all.len() > 40;
    let mut union: Option<(f64, f64, f64)> = None;
    for &i in &all {
        let Some(c) = model.camera(i) else { continue };
        let PlaneZ::Finite(zs) = c.sensor.plane else {
            continue;
        };
        let visible = zs >= z0 - 1.0 / t.scale.0
            && zs <= z1 + 1.0 / t.scale.0
            && c.sensor.max >= x0
            && c.sensor.min <= x1;
        if !visible {
            continue;
        }
        if merge {
            union = Some(match union {
                None => (zs, c.sensor.min, c.sensor.max),
                Some((z, a, b)) => (z, a.min(c.sensor.min), b.max(c.sensor.max)),
            });
            if i % 8 == 0 {
                let p = t.pos(zs, c.sensor.min);
                painter.line_segment(
                    [p - vec2(3.0, 0.0), p + vec2(3.0, 0.0)],
                    Stroke::new(1.0, QW_COLOR),
                );
            }
        } else {
            let col = if i % 2 == 0 {
                QW_COLOR
            } else {
                Color32::from_rgb(90, 140, 255)
            };
            let off = if i % 2 == 0 { -1.5 } else { 1.5 };
            painter.line_segment(
                [
                    t.pos(zs, c.sensor.min) + vec2(off, 0.0),
                    t.pos(zs, c.sensor.max) + vec2(off, 0.0),
                ],
                Stroke::new(2.0, col.gamma_multiply(0.7)),
            );
        }
    }
    if let Some((zs, a, b)) = union {
        painter.line_segment(
            [t.pos(zs, a), t.pos(zs, b)],
            Stroke::new(3.0, QW_COLOR.gamma_multiply(0.7)),
        );
    }
    // Selected camera's virtual pixels.
    if let Some(c) = selected.and_then(|i| model.camera(i as usize))
        && let PlaneZ::Finite(zs) = c.sensor.plane
    {
        painter.line_segment(
            [t.pos(zs, c.sensor.min), t.pos(zs, c.sensor.max)],
            Stroke::new(4.0, MARKER_COLOR),
        );
        let p = (c.sensor.max - c.sensor.min) / c.sensor.pixels.max(1) as f64;
        if p * t.scale.1 >= 4.0 {
            let k0 = ((x0 - c.sensor.min) / p).floor().max(0.0) as u64;
            let k1 = (((x1 - c.sensor.min) / p).ceil().max(0.0) as u64).min(c.sensor.pixels as u64);
            for k in k0..=k1 {
                let q = t.pos(zs, c.sensor.min + k as f64 * p);
                painter.line_segment(
                    [q - vec2(6.0, 0.0), q + vec2(6.0, 0.0)],
                    Stroke::new(1.0, Color32::BLACK),
                );
            }
        }
    }
    if dense {
        if let (Some(a), Some(bc)) = (model.camera(0), model.camera(n - 1))
            && let (Position::Finite { x: xa, z: za }, Position::Finite { x: xb, z: zb }) =
                (a.centre, bc.centre)
        {
            painter.line_segment([t.pos(za, xa), t.pos(zb, xb)], Stroke::new(4.0, PW_COLOR));
        }
    } else {
        for &i in &all {
            let Some(c) = model.camera(i) else { continue };
            if let Position::Finite { x, z } = c.centre
                && z >= z0
                && z <= z1
                && x >= x0
                && x <= x1
            {
                painter.circle_filled(t.pos(z, x), 2.5, PW_COLOR);
            }
        }
    }
    if let Some(c) = selected.and_then(|i| model.camera(i as usize))
        && let Position::Finite { x, z } = c.centre
    {
        painter.circle(
            t.pos(z, x),
            5.0,
            MARKER_COLOR,
            Stroke::new(1.5, Color32::BLACK),
        );
    }
}

/// A note when the camera centres are at infinity (orthographic cameras).
pub(crate) fn centres_at_infinity_note(
    painter: &egui::Painter,
    t: &Xform,
    first: Option<&VirtualCamera>,
) {
    if first.is_some_and(|c| matches!(c.centre, Position::AtInfinity { .. })) {
        painter.text(
            t.rect.center_bottom() - vec2(0.0, 40.0),
            Align2::CENTER_BOTTOM,
            "camera centres at infinity: orthographic cameras (parallel fields of view)",
            FontId::proportional(12.0),
            PW_COLOR,
        );
    }
}

impl Model {
    /// Whether cameras are pixel-offset cameras (afocal, Q_W-centred).
    pub fn kind_is_pixel_offset(&self) -> bool {
        self.eca.kind() == eca_core::EcaKind::AfocalQw
    }
}

/// A nice round length near `target` (1, 2 or 5 × 10^k).
pub(crate) fn nice(target: f64) -> f64 {
    if !(target.is_finite() && target > 0.0) {
        return 1.0;
    }
    let e = target.log10().floor();
    let base = 10f64.powf(e);
    let m = target / base;
    let k = if m < 2.0 {
        1.0
    } else if m < 5.0 {
        2.0
    } else {
        5.0
    };
    k * base
}

/// The scale bars at the bottom right, `lift` points above the bottom.
pub(crate) fn scale_bar(painter: &egui::Painter, t: &Xform, lift: f32) {
    let r = t.rect;
    let col = Color32::from_gray(20);
    let font = FontId::proportional(11.0);
    let lz = nice(100.0 / t.scale.0);
    let w = (lz * t.scale.0) as f32;
    let o = pos2(r.right() - 20.0 - w, r.bottom() - 22.0 - lift);
    painter.line_segment([o, o + vec2(w, 0.0)], Stroke::new(2.0, col));
    painter.text(
        o + vec2(w * 0.5, 3.0),
        Align2::CENTER_TOP,
        format!("z: {}", fmt_len(lz)),
        font.clone(),
        col,
    );
    let lx = nice(60.0 / t.scale.1);
    let h = (lx * t.scale.1) as f32;
    let o2 = pos2(r.right() - 14.0, r.bottom() - 42.0 - lift);
    painter.line_segment([o2, o2 - vec2(0.0, h)], Stroke::new(2.0, col));
    painter.text(
        o2 - vec2(4.0, h * 0.5),
        Align2::RIGHT_CENTER,
        format!("x: {}", fmt_len(lx)),
        font,
        col,
    );
}

/// The lines of the read-out: the point under the pointer (and how many
/// cameras see it), the camera under the pointer, the selected camera, and
/// a summary with the controls.
pub fn readout_lines(model: &Model, hover: Option<&Hover>, selected: Option<u32>) -> Vec<String> {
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
        if let Some(c) = h.camera.and_then(|i| model.camera(i as usize)) {
            lines.push(camera_summary(&c));
        }
    }
    if let Some(c) = selected.and_then(|i| model.camera(i as usize)) {
        lines.push(format!("selected: {}", camera_summary(&c)));
    }
    let kind = match &model.section {
        Some(si) => format!(
            "{} of the lattice ECA, seen along {}",
            si.section.label(),
            si.seen_along()
        ),
        None => model.eca.kind().as_str().to_owned(),
    };
    lines.push(format!(
        "{} cameras ({kind}), fields of view of {} shown",
        model.len(),
        sample_indices(model.len(), MAX_FOV, None).len()
    ));
    lines.push("drag: pan · wheel: zoom · shift+wheel: zoom x · double-click: fit".into());
    lines
}

pub(crate) fn readout(painter: &egui::Painter, t: &Xform, lines: &[String]) {
    readout_at(painter, t.rect, lines);
}

/// The read-out lines over a see-through white panel, for views whose
/// content fills the screen.
pub(crate) fn readout_panel(painter: &egui::Painter, r: Rect, lines: &[String]) {
    let font = FontId::monospace(12.0);
    let w = lines
        .iter()
        .map(|l| {
            painter
                .layout_no_wrap(l.clone(), font.clone(), Color32::BLACK)
                .size()
                .x
        })
        .fold(0.0f32, f32::max);
    let h = READOUT_LINE * lines.len() as f32 + 6.0;
    let panel = Rect::from_min_max(
        pos2(r.left(), r.bottom() - h),
        pos2((r.left() + w + 12.0).min(r.right()), r.bottom()),
    );
    painter.rect_filled(panel, 2.0, Color32::from_white_alpha(215));
    readout_at(painter, r, lines);
}

/// The read-out lines at the bottom left of `r`, last line lowest.
pub(crate) fn readout_at(painter: &egui::Painter, r: Rect, lines: &[String]) {
    let font = FontId::monospace(12.0);
    let col = Color32::from_gray(10);
    let mut y = r.bottom() - 4.0;
    for l in lines.iter().rev() {
        painter.text(
            pos2(r.left() + 6.0, y),
            Align2::LEFT_BOTTOM,
            l,
            font.clone(),
            col,
        );
        y -= READOUT_LINE;
    }
}

/// An angle in degrees; below a nano-degree it is rounding noise of a zero
/// (the central camera's view direction comes out as 1e-13° otherwise).
fn fmt_deg(deg: f64) -> String {
    if deg.abs() < 1e-9 {
        "0".into()
    } else {
        fmt_num(deg)
    }
}

/// One line about a camera: index, centre, view direction, angle of view.
pub fn camera_summary(c: &VirtualCamera) -> String {
    let centre = match c.centre {
        Position::Finite { x, z } => format!("centre ({}, {})", fmt_len(z), fmt_len(x)),
        Position::AtInfinity { slope } => format!("centre at infinity, slope {}", fmt_num(slope)),
    };
    format!(
        "camera {}: {centre}, view {}°, angle of view {}°, {} virtual pixels",
        c.index,
        fmt_deg(c.view_direction.to_degrees()),
        fmt_deg(c.angle_of_view.to_degrees()),
        c.sensor.pixels
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_clipped_to_the_view() {
        let r = Rect::from_min_size(pos2(0.0, 0.0), vec2(100.0, 50.0));
        let l = SLine {
            p: (-1e12, 25.0),
            d: (1.0, 0.0),
        };
        let [a, b] = clip_line(l, r).unwrap();
        assert!(a.x <= 0.0 && b.x >= 100.0 && (a.y - 25.0).abs() < 1e-3);
        assert!(
            clip_line(
                SLine {
                    p: (0.0, 500.0),
                    d: (1.0, 0.0)
                },
                r
            )
            .is_none()
        );
        let p = clip_polygon(&[(50.0, 25.0), (1e9, -1e9), (1e9, 1e9)], r);
        assert!(p.len() >= 3);
        assert!(p.iter().all(|q| q.x <= 101.5 && q.y >= -1.5 && q.y <= 51.5));
    }

    #[test]
    fn zoom_spans_six_decades_and_keeps_the_pointer_fixed() {
        let m = Model::build(&eca_core::CameraSpec::table_i_focused(), None, 1).unwrap();
        let rect = Rect::from_min_size(pos2(0.0, 0.0), vec2(800.0, 600.0));
        let mut s = LayoutSettings::default();
        fit(&m, rect, &mut s);
        // Zoom onto one pixel of the sensor: 9 µm must span many points.
        let b = m.spec.mla.sensor_distance;
        let target = (-b, 0.0045);
        let p = Xform::new(rect, &s).pos(target.0, target.1);
        let fitted = (s.scale_z, s.scale_x);
        let start = Xform::new(rect, &s).world(p);
        for _ in 0..60 {
            zoom_about(&mut s, rect, p, 1.5, 1.5);
        }
        let t = Xform::new(rect, &s);
        let w = t.world(p);
        // The point under the pointer stays put to rounding...
        let rel = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-3);
        assert!(rel(w.0, start.0) && rel(w.1, start.1), "{w:?} vs {start:?}");
        // ...and it is the pixel aimed at (up to the f32 pointer position).
        assert!((w.0 - target.0).abs() < 1e-3 && (w.1 - target.1).abs() < 1e-4);
        assert!(s.scale_x / fitted.1 > 1e6, "{} -> {}", fitted.1, s.scale_x);
        assert!(
            0.009 * s.scale_x > 100.0,
            "a pixel spans {} points",
            0.009 * s.scale_x
        );
        // And out to metres, clamped at the range.
        for _ in 0..200 {
            zoom_about(&mut s, rect, p, 0.5, 0.5);
        }
        assert_eq!((s.scale_z, s.scale_x), (SCALE_RANGE.0, SCALE_RANGE.0));
        assert!(
            rect.width() as f64 / s.scale_z > 1e6,
            "view spans more than a kilometre"
        );
    }

    #[test]
    fn a_zero_view_direction_reads_zero() {
        let m = Model::build(&eca_core::CameraSpec::table_i_afocal(), None, 1).unwrap();
        let c = m.camera(7).unwrap();
        assert!(c.view_direction.abs() < 1e-12);
        let s = camera_summary(&c);
        assert!(s.contains("view 0°"), "{s}");
    }

    #[test]
    fn fit_shows_the_whole_camera() {
        let m = Model::build(&eca_core::CameraSpec::table_i_focused(), None, 1).unwrap();
        let rect = Rect::from_min_size(pos2(0.0, 0.0), vec2(800.0, 600.0));
        let mut s = LayoutSettings::default();
        fit(&m, rect, &mut s);
        let t = Xform::new(rect, &s);
        let (z0, z1, x0, x1) = t.window();
        assert!(z0 < -0.42 && z1 > 100.0);
        assert!(x0 < -20.0 && x1 > 20.0);
        let c = m.camera(136).unwrap();
        let Position::Finite { x, z } = c.centre else {
            panic!("finite centre expected")
        };
        let hit = camera_at(&m, &t, t.pos(z, x), 3.0).unwrap();
        assert!((hit as i64 - 136).abs() <= 5, "{hit}");
    }
}
