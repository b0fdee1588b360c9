//! The lattice view: the sensor seen from the front (object side; x to
//! the right, y up) with the micro-lens cells over it, coloured by lens
//! type, and, for the lens under the pointer, its paired pixels and its
//! micro-image (the exit pupil seen through the lens).
//!
//! Level of detail: only the lenses in the window are visited
//! ([`Lattice::lens_window_of`]); cells are drawn one by one only while
//! each spans a few screen points and there are at most [`MAX_CELLS`] of
//! them, and otherwise the array is drawn as one band of its lens types'
//! mean colour. Pixels are drawn only where one spans a few points, and
//! only those of one lens. A frame thus costs O(what the screen can show),
//! whatever the size of the array (an Illum-sized array has 230 000
//! lenses and 41 M pixels).

use std::sync::Arc;

use eca_core::lattice::{Lattice, LensId};
use eca_core::lattice_eca::{LatticeEca, LatticeMode, Section};
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, pos2, vec2};

use super::{camera_color, fmt_len, fmt_len_at};
use crate::state::LatticeSettings;

/// Most cells drawn one by one in a frame; beyond it the array is a band.
pub const MAX_CELLS: usize = 30_000;
/// Smallest cell (screen points across) drawn one by one.
pub const MIN_CELL_POINTS: f64 = 7.0;
/// Smallest cell (screen points across) whose micro-image is drawn for every
/// visible lens.
pub const MICRO_IMAGE_POINTS: f64 = 24.0;
/// Smallest pixel (screen points across) whose grid is drawn.
const MIN_PIXEL_POINTS: f64 = 5.0;

/// Maps sensor-plane `(x, y)` (mm) to the screen and back.
#[derive(Clone, Copy, Debug)]
pub struct Window {
    /// The view's rectangle.
    pub rect: Rect,
    /// `(x, y)` at the rectangle's centre (mm).
    pub centre: [f64; 2],
    /// Points per mm.
    pub scale: f64,
}

impl Window {
    /// The window of `s` over `rect`.
    pub fn new(rect: Rect, s: &LatticeSettings) -> Window {
        Window {
            rect,
            centre: s.centre,
            scale: s.scale,
        }
    }
    /// The screen point of `(x, y)`.
    pub fn pos(&self, x: f64, y: f64) -> Pos2 {
        let c = self.rect.center();
        pos2(
            (c.x as f64 + (x - self.centre[0]) * self.scale) as f32,
            (c.y as f64 - (y - self.centre[1]) * self.scale) as f32,
        )
    }
    /// The sensor-plane point under screen point `p`.
    pub fn world(&self, p: Pos2) -> (f64, f64) {
        let c = self.rect.center();
        (
            self.centre[0] + (p.x - c.x) as f64 / self.scale,
            self.centre[1] - (p.y - c.y) as f64 / self.scale,
        )
    }
    /// The sensor-plane rectangle the view shows: `(x0, x1), (y0, y1)`.
    pub fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let (a, b) = (
            self.world(self.rect.left_top()),
            self.world(self.rect.right_bottom()),
        );
        ((a.0, b.0), (b.1, a.1))
    }
}

/// Half the sensor's extent along x and y (mm).
pub(crate) fn sensor_half(l: &Lattice) -> (f64, f64) {
    let s = l.sensor();
    (
        s.pitch.0 * s.pixels.0 as f64 * 0.5,
        s.pitch.1 * s.pixels.1 as f64 * 0.5,
    )
}

/// Fits the window to the sensor and the lens array.
pub fn fit(eca: &LatticeEca, rect: Rect, s: &mut LatticeSettings) {
    let (hx, hy) = sensor_half(eca.lattice());
    let sx = (rect.width() as f64 - 80.0).max(10.0) / (2.0 * hx);
    let sy = (rect.height() as f64 - 110.0).max(10.0) / (2.0 * hy);
    s.scale = sx.min(sy) * s.fit_zoom.take().unwrap_or(1.0);
    s.centre = [0.0, 0.0];
    s.needs_fit = false;
}

/// The lens whose cell holds `(x, y)`: the nearest lens centre (cells are
/// the Voronoi cells of the centres), if it is a lens of the array.
pub fn lens_at(l: &Lattice, x: f64, y: f64) -> Option<LensId> {
    let ((i0, i1), (j0, j1)) = l.lens_window_of((x, x), (y, y));
    let mut best: Option<(f64, LensId)> = None;
    for j in j0..=j1 {
        for i in i0..=i1 {
            let id = l.lens_id(i, j);
            let c = l.lens_centre(id);
            let d = (c.0 - x).powi(2) + (c.1 - y).powi(2);
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, id));
            }
        }
    }
    let (_, id) = best?;
    // The nearest centre's cell holds the point inside the array; at its
    // edge, test the outer cell's outline.
    let c = l.lens_centre(id);
    inside_convex(l.cell_outline(), (x - c.0, y - c.1)).then_some(id)
}

/// Whether `p` lies in the convex polygon `v` (either orientation; edges
/// included).
fn inside_convex(v: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut sign = 0.0f64;
    for k in 0..v.len() {
        let (a, b) = (v[k], v[(k + 1) % v.len()]);
        let cross = (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
        if cross != 0.0 {
            if sign != 0.0 && cross.signum() != sign {
                return false;
            }
            sign = cross.signum();
        }
    }
    true
}

/// The pixel `(a, b)` under `(x, y)`, if on the sensor.
pub fn pixel_at(l: &Lattice, x: f64, y: f64) -> Option<(u32, u32)> {
    let s = l.sensor();
    let a = (x / s.pitch.0 + s.pixels.0 as f64 * 0.5).floor();
    let b = (y / s.pitch.1 + s.pixels.1 as f64 * 0.5).floor();
    ((0.0..s.pixels.0 as f64).contains(&a) && (0.0..s.pixels.1 as f64).contains(&b))
        .then_some((a as u32, b as u32))
}

/// The colour of lens type `t`.
pub fn type_color(t: u8) -> Color32 {
    camera_color(u32::from(t))
}

/// `c` with opacity `alpha`.
pub(crate) fn tint(c: Color32, alpha: u8) -> Color32 {
    Color32::from_rgba_unmultiplied(c.r(), c.g(), c.b(), alpha)
}

/// The cells' mesh of the last frame, reused while the lattice and the
/// window stay (the main lens' animation does not change them).
#[derive(Default)]
pub struct CellCache {
    key: Option<(Lattice, eca_core::lattice::LensTypes, [u64; 7])>,
    mesh: Arc<egui::Mesh>,
    cells: usize,
}

impl CellCache {
    /// The window's bits: what the mesh depends on besides the lattice.
    fn window_bits(w: &Window) -> [u64; 7] {
        [
            w.centre[0].to_bits(),
            w.centre[1].to_bits(),
            w.scale.to_bits(),
            u64::from(w.rect.min.x.to_bits()),
            u64::from(w.rect.min.y.to_bits()),
            u64::from(w.rect.max.x.to_bits()),
            u64::from(w.rect.max.y.to_bits()),
        ]
    }

    /// Whether the mesh is that of `eca`'s lattice in window `w` (compared
    /// in place; cloned only when the mesh is rebuilt).
    fn holds(&self, eca: &LatticeEca, w: &Window) -> bool {
        self.key.as_ref().is_some_and(|(l, t, bits)| {
            l == eca.lattice() && t == eca.types() && *bits == Self::window_bits(w)
        })
    }
}

/// What is under the pointer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeHover {
    /// The sensor-plane point (mm).
    pub world: (f64, f64),
    /// The lens whose cell holds it.
    pub lens: Option<LensId>,
    /// The pixel under it.
    pub pixel: Option<(u32, u32)>,
    /// The camera of that pixel (or lens).
    pub camera: Option<u64>,
}

/// Why a frame drew no cells one by one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Band {
    /// No lens is in the window.
    #[default]
    None,
    /// Cells span fewer than [`MIN_CELL_POINTS`].
    Small,
    /// More than [`MAX_CELLS`] cells are in the window.
    Many,
}

/// What one frame drew, for the read-out and the tests.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LatticeFrame {
    /// Cells drawn one by one (0: the band, or no lens in view).
    pub cells: usize,
    /// Why the cells were not drawn one by one.
    pub band: Band,
    /// Whether the pixel grid was drawn.
    pub pixel_grid: bool,
    /// Micro-images drawn (0: cells too small, or turned off).
    pub micro_images: usize,
    /// The view's rectangle.
    pub rect: Option<Rect>,
    /// The read-out lines.
    pub lines: Vec<String>,
}

/// Draws the lattice of `eca` and handles pan, zoom, hover and click (a
/// click picks the camera under the pointer).
pub fn ui(
    ui: &mut egui::Ui,
    eca: &LatticeEca,
    s: &mut LatticeSettings,
    cache: &mut CellCache,
) -> LatticeFrame {
    ui.horizontal(|ui| {
        if ui.button("fit").clicked() {
            s.needs_fit = true;
        }
        ui.checkbox(&mut s.show_micro_images, "micro-images")
            .on_hover_text(
                "the exit pupil seen through each lens, where the cells are large enough",
            );
        if ui.button("clear pick").clicked() {
            s.selected = None;
        }
        ui.separator();
        // The section the layout and phase-space views show: through the
        // picked camera.
        ui.label("section of the pick:");
        let through = s
            .selected
            .and_then(|k| eca.camera(k as usize))
            .map(|c| eca.sections_of(&c));
        for (k, name) in [(0, "row"), (1, "column")] {
            let pick = through.map(|(r, c)| if k == 0 { r } else { c });
            let on = pick.is_some() && s.section == pick;
            if ui
                .add_enabled(pick.is_some(), egui::Button::selectable(on, name))
                .on_hover_text(
                    "the layout and phase-space views show this row or column of the ECA",
                )
                .on_disabled_hover_text("pick a camera first (click a lens)")
                .clicked()
            {
                s.section = if on { None } else { pick };
            }
        }
        // A cut: the lattice line through the pick along the step [m, n].
        let cut = s
            .selected
            .and_then(|k| eca.camera(k as usize))
            .and_then(|c| eca.cut_through(&c, (s.cut_step[0], s.cut_step[1])).ok());
        let on = cut.is_some() && s.section == cut;
        if ui
            .add_enabled(cut.is_some(), egui::Button::selectable(on, "cut"))
            .on_hover_text(
                "the layout and phase-space views show the lattice line through the pick \
                 along the step [m, n] (m a₁ + n a₂; [1, 0] is a row, [1, 1] a diagonal), \
                 its cameras seen along it",
            )
            .on_disabled_hover_text("pick a camera first (click a lens); the step is not [0, 0]")
            .clicked()
        {
            s.section = if on { None } else { cut };
        }
        let mut changed = false;
        for (v, name) in s.cut_step.iter_mut().zip(["m ", "n "]) {
            changed |= ui
                .add(
                    egui::DragValue::new(v)
                        .range(-64..=64)
                        .speed(0.05)
                        .prefix(name),
                )
                .on_hover_text("the cut's step [m, n] in lattice vectors")
                .changed();
        }
        // A new step moves a shown cut with it.
        if changed && matches!(s.section, Some(Section::Cut(_))) {
            s.section = s
                .selected
                .and_then(|k| eca.camera(k as usize))
                .and_then(|c| eca.cut_through(&c, (s.cut_step[0], s.cut_step[1])).ok())
                .or(s.section);
        }
        if ui
            .add_enabled(s.section.is_some(), egui::Button::new("x section"))
            .on_hover_text("the layout and phase-space views show the x section again")
            .clicked()
        {
            s.section = None;
        }
    });
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    if s.needs_fit || !(s.scale.is_finite() && s.scale > 0.0) || response.double_clicked() {
        fit(eca, rect, s);
    }
    if response.dragged() {
        let d = response.drag_delta();
        s.centre[0] -= d.x as f64 / s.scale;
        s.centre[1] += d.y as f64 / s.scale;
    }
    if let Some(hp) = response.hover_pos() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta, i.zoom_delta()));
        let f = (scroll.y as f64 * 0.0025).exp() * zoom as f64;
        if f != 1.0 {
            let w = Window::new(rect, s);
            let before = w.world(hp);
            // From the whole sensor in a point to a pixel four views across.
            let px = eca
                .lattice()
                .sensor()
                .pitch
                .0
                .min(eca.lattice().sensor().pitch.1);
            s.scale = (s.scale * f).clamp(1e-6, 4.0 * rect.width() as f64 / px);
            let after = Window::new(rect, s).world(hp);
            s.centre[0] += before.0 - after.0;
            s.centre[1] += before.1 - after.1;
        }
    }
    let w = Window::new(rect, s);
    let hover = response.hover_pos().map(|p| hover_at(eca, &w, p));
    // The second click of a double-click (fit) picks nothing.
    if response.clicked()
        && !response.double_clicked()
        && let Some(p) = response.interact_pointer_pos()
    {
        s.selected = hover_at(eca, &w, p).camera;
    }
    let painter = ui.painter_at(rect);
    let mut frame = draw(&painter, eca, &w, s, hover.as_ref(), cache);
    frame.lines = readout_lines(eca, &w, hover.as_ref(), s.selected, s.section, &frame);
    frame.rect = Some(rect);
    super::layout::readout_panel(&painter, rect, &frame.lines);
    frame
}

/// What is under screen point `p`.
pub fn hover_at(eca: &LatticeEca, w: &Window, p: Pos2) -> LatticeHover {
    let (x, y) = w.world(p);
    let l = eca.lattice();
    let pixel = pixel_at(l, x, y);
    let lens = lens_at(l, x, y);
    let camera = match eca.mode() {
        LatticeMode::PerLens => pixel
            .and_then(|(a, b)| eca.camera_of_pixel(a, b))
            .or_else(|| lens.and_then(|id| l.index_of(id))),
        LatticeMode::SubAperture => pixel.and_then(|(a, b)| eca.camera_of_pixel(a, b)),
    };
    LatticeHover {
        world: (x, y),
        lens,
        pixel,
        camera,
    }
}

/// Paints the lattice (no interaction).
pub fn draw(
    painter: &egui::Painter,
    eca: &LatticeEca,
    w: &Window,
    s: &LatticeSettings,
    hover: Option<&LatticeHover>,
    cache: &mut CellCache,
) -> LatticeFrame {
    let l = eca.lattice();
    let mut frame = LatticeFrame::default();
    let (hx, hy) = sensor_half(l);
    let sensor = Rect::from_two_pos(w.pos(-hx, -hy), w.pos(hx, hy));
    painter.rect_filled(sensor, 0.0, Color32::from_gray(228));

    // The lenses in the window.
    let ((x0, x1), (y0, y1)) = w.extent();
    let ((i0, i1), (j0, j1)) = l.lens_window_of((x0, x1), (y0, y1));
    let visible = if i1 >= i0 && j1 >= j0 {
        ((i1 - i0 + 1) * (j1 - j0 + 1)) as usize
    } else {
        0
    };
    let cell_points = l.pitch().min(l.row_pitch()) * w.scale;
    let types = eca.types();
    if visible > 0 && visible <= MAX_CELLS && cell_points >= MIN_CELL_POINTS {
        if !cache.holds(eca, w) {
            let (mesh, n) = cells(eca, w, ((i0, i1), (j0, j1)), cell_points);
            cache.mesh = Arc::new(mesh);
            cache.cells = n;
            cache.key = Some((
                eca.lattice().clone(),
                eca.types().clone(),
                CellCache::window_bits(w),
            ));
        }
        painter.add(Shape::mesh(cache.mesh.clone()));
        if cell_points >= 14.0 {
            centres(painter, l, w, ((i0, i1), (j0, j1)));
        }
        frame.cells = cache.cells;
    } else if visible > 0 {
        band(painter, eca, w, types.len());
        frame.band = if cell_points < MIN_CELL_POINTS {
            Band::Small
        } else {
            Band::Many
        };
    }

    // The pixel grid where one pixel spans a few points.
    let sp = l.sensor().pitch;
    if sp.0.min(sp.1) * w.scale >= MIN_PIXEL_POINTS {
        pixel_grid(painter, l, w, sensor);
        frame.pixel_grid = true;
    }
    painter.rect_stroke(
        sensor,
        0.0,
        Stroke::new(1.5, Color32::from_gray(60)),
        egui::StrokeKind::Middle,
    );

    // The section the layout and phase-space views show.
    if let Some(section) = s.section {
        section_line(painter, eca, w, section);
    }
    // The selected camera: its lens (per lens) or its pixel under each
    // visible lens (sub-aperture).
    if let Some(k) = s.selected {
        selected(painter, eca, w, k, ((i0, i1), (j0, j1)), visible);
    }
    // Every visible lens's micro-image, where the cells are large enough.
    if s.show_micro_images && frame.cells > 0 && cell_points >= MICRO_IMAGE_POINTS {
        frame.micro_images = micro_images(painter, eca, w, ((i0, i1), (j0, j1)));
    }
    // The lens under the pointer: cell, pixels and micro-image.
    if let Some(id) = hover.and_then(|h| h.lens) {
        lens_detail(painter, eca, w, id, s.show_micro_images);
    }
    axes(painter, w);
    frame
}

/// The colour of the chosen section in the lattice view.
pub const SECTION_COLOR: Color32 = Color32::from_rgb(0, 110, 140);

/// The chosen section: per lens, a line through the centres of its lenses
/// (the core's [`LatticeEca::section_slots`]; the painter clips what is off
/// screen); sub-aperture (a row or column of pixel offsets), nothing here
/// (the read-out names it).
fn section_line(painter: &egui::Painter, eca: &LatticeEca, w: &Window, section: Section) {
    if eca.mode() != LatticeMode::PerLens {
        return;
    }
    let l = eca.lattice();
    let points: Vec<Pos2> = eca
        .section_slots(section)
        .into_iter()
        .filter_map(|k| l.lens(k))
        .map(|id| {
            let c = l.lens_centre(id);
            w.pos(c.0, c.1)
        })
        .collect();
    if points.len() >= 2 {
        painter.add(egui::Shape::line(
            points,
            Stroke::new(3.0, tint(SECTION_COLOR, 200)),
        ));
    }
}

/// The mesh of the cells of the lenses in the window, filled in their
/// type's colour with a gap that draws their outline, and how many.
fn cells(
    eca: &LatticeEca,
    w: &Window,
    ((i0, i1), (j0, j1)): ((i64, i64), (i64, i64)),
    cell_points: f64,
) -> (egui::Mesh, usize) {
    let l = eca.lattice();
    let kind = l.kind();
    let outline = l.cell_outline();
    // The gap between cells (a point) draws their outlines.
    let shrink = 1.0 - 1.2 / cell_points;
    let alpha = 150;
    let mut mesh = egui::Mesh::default();
    let mut n = 0;
    for j in j0..=j1 {
        for i in i0..=i1 {
            let id = l.lens_id(i, j);
            let c = l.lens_centre(id);
            let col = tint(type_color(eca.types().type_of(kind, id)), alpha);
            let base = mesh.vertices.len() as u32;
            for &(dx, dy) in outline {
                mesh.colored_vertex(w.pos(c.0 + dx * shrink, c.1 + dy * shrink), col);
            }
            // A fan from the first vertex (the cell is convex).
            let m = outline.len() as u32;
            for k in 1..m - 1 {
                mesh.add_triangle(base, base + k, base + k + 1);
            }
            n += 1;
        }
    }
    (mesh, n)
}

/// The micro-images of the lenses in the window: the exit pupil projected
/// through each lens centre onto the sensor; returns how many.
fn micro_images(
    painter: &egui::Painter,
    eca: &LatticeEca,
    w: &Window,
    ((i0, i1), (j0, j1)): ((i64, i64), (i64, i64)),
) -> usize {
    let l = eca.lattice();
    let stroke = Stroke::new(1.0, tint(super::MARKER_COLOR, 170));
    let mut n = 0;
    for j in j0..=j1 {
        for i in i0..=i1 {
            let ((mx, my), d) = eca.micro_image(l.lens_id(i, j));
            let r = (0.5 * d * w.scale) as f32;
            if r.is_finite() && r > 1.0 {
                painter.circle_stroke(w.pos(mx, my), r, stroke);
                n += 1;
            }
        }
    }
    n
}

/// The lens centres, once there is room for them.
fn centres(
    painter: &egui::Painter,
    l: &Lattice,
    w: &Window,
    ((i0, i1), (j0, j1)): ((i64, i64), (i64, i64)),
) {
    let col = Color32::from_gray(70);
    for j in j0..=j1 {
        for i in i0..=i1 {
            let c = l.lens_centre(l.lens_id(i, j));
            painter.circle_filled(w.pos(c.0, c.1), 1.2, col);
        }
    }
}

/// The centres of the array's four corner lenses, around the array.
pub(crate) fn corner_centres(l: &Lattice) -> [(f64, f64); 4] {
    let (na, nr) = l.lenses();
    let (i1, j1) = (i64::from(na) - 1, i64::from(nr) - 1);
    [(0, 0), (i1, 0), (i1, j1), (0, j1)].map(|(i, j)| l.lens_centre(l.lens_id(i, j)))
}

/// The whole array as one band: its footprint in the mean colour of its
/// lens types (each type's share of the lenses is equal up to the edges).
fn band(painter: &egui::Painter, eca: &LatticeEca, w: &Window, types: usize) {
    let l = eca.lattice();
    // The centres of the corner lenses, pushed out by half a cell.
    let cs = corner_centres(l);
    let mid = (
        cs.iter().map(|c| c.0).sum::<f64>() / 4.0,
        cs.iter().map(|c| c.1).sum::<f64>() / 4.0,
    );
    let half = 0.5 * l.pitch().max(l.row_pitch());
    let pts: Vec<Pos2> = cs
        .iter()
        .map(|c| {
            let (dx, dy) = (c.0 - mid.0, c.1 - mid.1);
            let n = dx.hypot(dy).max(1e-300);
            w.pos(c.0 + dx / n * half, c.1 + dy / n * half)
        })
        .collect();
    let (mut r, mut g, mut b) = (0u32, 0u32, 0u32);
    for t in 0..types.max(1) {
        let c = type_color(t as u8);
        r += u32::from(c.r());
        g += u32::from(c.g());
        b += u32::from(c.b());
    }
    let k = types.max(1) as u32;
    let col = Color32::from_rgba_unmultiplied((r / k) as u8, (g / k) as u8, (b / k) as u8, 90);
    painter.add(Shape::convex_polygon(
        pts,
        col,
        Stroke::new(1.0, Color32::from_gray(90)),
    ));
}

/// The pixel grid over the part of the sensor in the window.
fn pixel_grid(painter: &egui::Painter, l: &Lattice, w: &Window, sensor: Rect) {
    let s = l.sensor();
    let clip = sensor.intersect(w.rect);
    if clip.width() <= 0.0 || clip.height() <= 0.0 {
        return;
    }
    let stroke = Stroke::new(0.5, Color32::from_rgba_unmultiplied(0, 0, 0, 60));
    let (wx0, wy1) = w.world(clip.left_top());
    let (wx1, wy0) = w.world(clip.right_bottom());
    let (hx, hy) = sensor_half(l);
    let a0 = ((wx0 + hx) / s.pitch.0).floor().max(0.0) as i64;
    let a1 = ((wx1 + hx) / s.pitch.0).ceil().min(s.pixels.0 as f64) as i64;
    for a in a0..=a1 {
        let x = w.pos(-hx + a as f64 * s.pitch.0, 0.0).x;
        painter.line_segment([pos2(x, clip.top()), pos2(x, clip.bottom())], stroke);
    }
    let b0 = ((wy0 + hy) / s.pitch.1).floor().max(0.0) as i64;
    let b1 = ((wy1 + hy) / s.pitch.1).ceil().min(s.pixels.1 as f64) as i64;
    for b in b0..=b1 {
        let y = w.pos(0.0, -hy + b as f64 * s.pitch.1).y;
        painter.line_segment([pos2(clip.left(), y), pos2(clip.right(), y)], stroke);
    }
}

/// The screen rectangle of pixels `a0..=a1` of row `b`.
fn pixel_run(l: &Lattice, w: &Window, b: i64, a0: i64, a1: i64) -> Rect {
    let s = l.sensor();
    let (hx, hy) = sensor_half(l);
    Rect::from_two_pos(
        w.pos(-hx + a0 as f64 * s.pitch.0, -hy + b as f64 * s.pitch.1),
        w.pos(
            -hx + (a1 + 1) as f64 * s.pitch.0,
            -hy + (b + 1) as f64 * s.pitch.1,
        ),
    )
}

/// The outline of lens `id`'s cell.
fn cell_outline(l: &Lattice, w: &Window, id: LensId) -> Vec<Pos2> {
    let c = l.lens_centre(id);
    l.cell_outline()
        .iter()
        .map(|&(dx, dy)| w.pos(c.0 + dx, c.1 + dy))
        .collect()
}

/// The lens under the pointer: its paired pixels, cell and micro-image.
fn lens_detail(painter: &egui::Painter, eca: &LatticeEca, w: &Window, id: LensId, micro: bool) {
    let l = eca.lattice();
    let t = eca.types().type_of(l.kind(), id);
    let col = type_color(t);
    eca.for_each_paired_row(id, |b, a0, a1| {
        painter.rect_filled(pixel_run(l, w, b, a0, a1), 0.0, tint(col, 120));
    });
    painter.add(Shape::closed_line(
        cell_outline(l, w, id),
        Stroke::new(2.0, Color32::from_gray(20)),
    ));
    if micro {
        let ((mx, my), d) = eca.micro_image(id);
        let r = (0.5 * d * w.scale) as f32;
        if r.is_finite() && r > 1.0 {
            painter.circle_stroke(w.pos(mx, my), r, Stroke::new(1.5, super::MARKER_COLOR));
        }
    }
}

/// The selected camera's lens, or its pixel under each visible lens.
fn selected(
    painter: &egui::Painter,
    eca: &LatticeEca,
    w: &Window,
    k: u64,
    ((i0, i1), (j0, j1)): ((i64, i64), (i64, i64)),
    visible: usize,
) {
    let l = eca.lattice();
    let stroke = Stroke::new(2.5, super::MARKER_COLOR);
    match eca.mode() {
        LatticeMode::PerLens => {
            if let Some(id) = l.lens(k) {
                painter.add(Shape::closed_line(cell_outline(l, w, id), stroke));
            }
        }
        LatticeMode::SubAperture => {
            let sp = l.sensor().pitch;
            if visible == 0 || visible > MAX_CELLS || sp.0.min(sp.1) * w.scale < 0.5 {
                return;
            }
            let mut mesh = egui::Mesh::default();
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let id = l.lens_id(i, j);
                    if let Some((a, b)) = eca.pixel_of_offset(k, id)
                        && eca.camera_of_pixel(a as u32, b as u32) == Some(k)
                    {
                        let r = pixel_run(l, w, b, a, a);
                        // At least a point across, so that it shows.
                        let r = Rect::from_center_size(r.center(), r.size().max(vec2(1.5, 1.5)));
                        mesh.add_colored_rect(r, super::MARKER_COLOR);
                    }
                }
            }
            painter.add(Shape::mesh(mesh));
        }
    }
}

/// Tick marks and labels along the bottom (x) and left (y) edges, in mm.
fn axes(painter: &egui::Painter, w: &Window) {
    let r = w.rect;
    let col = Color32::from_gray(40);
    let font = FontId::proportional(11.0);
    // Margins under the labels, so that they read over the cells.
    let veil = Color32::from_white_alpha(215);
    painter.rect_filled(
        Rect::from_min_max(r.left_top(), pos2(r.right(), r.top() + 38.0)),
        0.0,
        veil,
    );
    painter.rect_filled(
        Rect::from_min_max(
            pos2(r.left(), r.top() + 38.0),
            pos2(r.left() + 54.0, r.bottom()),
        ),
        0.0,
        veil,
    );
    let step = super::layout::nice(90.0 / w.scale);
    let ((x0, x1), (y0, y1)) = w.extent();
    let stroke = Stroke::new(1.0, col);
    // Integer tick indices (a float accumulator stops advancing far from
    // the origin), at most a few hundred.
    let ticks = |lo: f64, hi: f64| {
        let (k0, k1) = ((lo / step).ceil(), (hi / step).floor());
        let n = if k1 >= k0 {
            (k1 - k0).min(400.0) as i64
        } else {
            -1
        };
        (0..=n).map(move |k| (k0 + k as f64) * step)
    };
    for x in ticks(x0, x1) {
        let p = w.pos(x, 0.0).x;
        painter.line_segment([pos2(p, r.top()), pos2(p, r.top() + 6.0)], stroke);
        painter.text(
            pos2(p, r.top() + 7.0),
            Align2::CENTER_TOP,
            fmt_len(if x.abs() < step * 1e-9 { 0.0 } else { x }),
            font.clone(),
            col,
        );
    }
    for y in ticks(y0, y1) {
        let p = w.pos(0.0, y).y;
        painter.line_segment([pos2(r.left(), p), pos2(r.left() + 6.0, p)], stroke);
        painter.text(
            pos2(r.left() + 8.0, p),
            Align2::LEFT_CENTER,
            fmt_len(if y.abs() < step * 1e-9 { 0.0 } else { y }),
            font.clone(),
            col,
        );
    }
    painter.text(
        pos2(r.right() - 6.0, r.top() + 24.0),
        Align2::RIGHT_TOP,
        "x to the right, y up: the sensor seen from the front",
        font,
        col,
    );
}

/// The read-out: the point, pixel, lens and camera under the pointer, the
/// selected camera, a summary and the controls.
pub fn readout_lines(
    eca: &LatticeEca,
    w: &Window,
    hover: Option<&LatticeHover>,
    selected: Option<u64>,
    section: Option<Section>,
    frame: &LatticeFrame,
) -> Vec<String> {
    let l = eca.lattice();
    let res = 1.0 / w.scale;
    let mut lines = Vec::new();
    if let Some(h) = hover {
        let mut t = format!(
            "x = {}, y = {}",
            fmt_len_at(h.world.0, res),
            fmt_len_at(h.world.1, res)
        );
        if let Some((a, b)) = h.pixel {
            t.push_str(&format!("  ·  pixel ({a}, {b})"));
        }
        lines.push(t);
        if let Some(id) = h.lens {
            let ty = eca.types().type_of(l.kind(), id);
            let mut t = format!("lens ({}, {}) · type {ty}", id.i, id.j);
            match eca.paired_block(id) {
                Some(((a0, b0), (a1, b1), n)) => {
                    t.push_str(&format!(" · pixels {a0}–{a1} × {b0}–{b1} ({n} paired)"));
                }
                None => t.push_str(" · no paired pixel"),
            }
            let ((mx, my), d) = eca.micro_image(id);
            t.push_str(&format!(
                " · micro-image at ({}, {}), diameter {}",
                fmt_len(mx),
                fmt_len(my),
                fmt_len(d)
            ));
            lines.push(t);
        }
        if let Some(c) = h.camera.and_then(|k| eca.camera(k as usize)) {
            lines.push(camera_line("camera", &c));
        }
    }
    if let Some(c) = selected.and_then(|k| eca.camera(k as usize)) {
        lines.push(camera_line("selected", &c));
    }
    let (na, nr) = l.lenses();
    lines.push(format!(
        "{} lattice · {na} × {nr} lenses · {} lens type(s) · {}",
        l.kind().as_str(),
        eca.types().len(),
        match eca.mode() {
            LatticeMode::PerLens => format!("one camera per lens ({} slots)", eca.len()),
            LatticeMode::SubAperture =>
                format!("one camera per pixel offset ({} slots)", eca.len()),
        },
    ));
    let mut shown = match frame.band {
        _ if frame.cells > 0 => format!("{} cells drawn", frame.cells),
        Band::None => "no lens in view: double-click to fit".to_owned(),
        Band::Small => "cells too small to draw (the array as a band): zoom in".to_owned(),
        Band::Many => format!("more than {MAX_CELLS} cells in view (the array as a band): zoom in"),
    };
    if frame.pixel_grid {
        shown.push_str(" · pixel grid");
    }
    lines.push(shown);
    if let Some(section) = section {
        lines.push(format!(
            "section: {} (seen along {}) in the layout and phase-space views",
            section.label(),
            crate::model::direction_name(eca.section_direction(section))
        ));
    }
    lines.push("drag: pan · wheel: zoom · double-click: fit · click: pick the camera".into());
    lines
}

/// One camera of the 2D ECA in a line.
pub fn camera_line(what: &str, c: &eca_core::lattice_eca::LatticeCamera) -> String {
    let who = match (c.lens, c.offset) {
        (Some(id), _) => format!("lens ({}, {})", id.i, id.j),
        (_, Some((u, v))) => format!("offset ({u}, {v})"),
        _ => String::new(),
    };
    let ((x, y), plane) = c.centre();
    let centre = match plane {
        eca_core::PlaneZ::Finite(z) => {
            format!("centre ({}, {}, {})", fmt_len(x), fmt_len(y), fmt_len(z))
        }
        eca_core::PlaneZ::Infinity => format!(
            "centre at infinity (slopes {}, {})",
            super::fmt_num(x),
            super::fmt_num(y)
        ),
    };
    format!(
        "{what}: camera {} · {who} · type {} · {centre} · view {}° from the axis · {} px",
        c.index,
        c.lens_type,
        super::fmt_num(c.angle_from_axis().to_degrees()),
        c.pixels
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raytrix() -> LatticeEca {
        let (d, _) = eca_io::config::load_preset("raytrix-multifocus").expect("preset");
        let spec = d.as_micro_lens().cloned().expect("a micro-lens camera");
        LatticeEca::new(&spec.validate().expect("valid")).expect("a lattice")
    }

    #[test]
    fn the_lens_under_a_point_is_the_cell_that_holds_it() {
        let eca = raytrix();
        let l = eca.lattice();
        // The first lens of the first row: its cell, and just outside it.
        let id = l.lens_id(0, 0);
        let c = l.lens_centre(id);
        let p = l.pitch();
        assert_eq!(lens_at(l, c.0, c.1), Some(id));
        assert_eq!(lens_at(l, c.0 - 0.4 * p, c.1), Some(id));
        assert_eq!(
            lens_at(l, c.0 - 0.6 * p, c.1),
            None,
            "beyond the outer cell"
        );
        assert_eq!(lens_at(l, c.0, c.1 - 0.7 * p), None, "below the first row");
        // Between two lenses of a row: the nearer one.
        let n = l.lens_centre(l.lens_id(1, 0));
        let q = (0.45 * c.0 + 0.55 * n.0, c.1);
        assert_eq!(lens_at(l, q.0, q.1), Some(l.lens_id(1, 0)));
    }

    #[test]
    fn pixels_outside_the_sensor_have_no_index() {
        let eca = raytrix();
        let l = eca.lattice();
        let s = l.sensor();
        let (hx, hy) = sensor_half(l);
        assert_eq!(
            pixel_at(l, -hx + 0.5 * s.pitch.0, -hy + 0.5 * s.pitch.1),
            Some((0, 0))
        );
        assert_eq!(
            pixel_at(l, hx - 0.5 * s.pitch.0, hy - 0.5 * s.pitch.1),
            Some((s.pixels.0 - 1, s.pixels.1 - 1))
        );
        assert_eq!(pixel_at(l, hx + 1e-6, 0.0), None);
        assert_eq!(pixel_at(l, 0.0, -hy - 1e-6), None);
    }
}
