//! The 3D view: the camera and its ECA in object space — sensor, micro-lens
//! array, main lens, the virtual cameras as frusta (centre, virtual sensor,
//! the field of view out to a chosen depth), the planes P_W and Q_W of each
//! lens type, the depth-of-field slabs, and a chosen point with the cameras
//! that see it. Drawn by the depth-tested line pipeline of
//! [`crate::gpu::space`]; without a wgpu renderer, by egui's painter (no
//! depth test).
//!
//! The optical axis spans metres where the sensor spans millimetres, so z
//! is drawn compressed by [`SpaceSettings::z_scale`] (fitted to the scene,
//! shown in the read-out). Level of detail: at most [`MAX_FRUSTA`] cameras
//! get a frustum ([`MAX_FRUSTA_PLAYING`] while the main lens moves), spread
//! evenly over the lattice; the others are summed up by the band their
//! centres span on P_W. A two-dimensional camera's cameras are computed
//! only for the frusta drawn.

use std::sync::Arc;

use eca_core::lattice_eca::{LatticeEca, LatticeMode, Section};
use eca_core::{PlaneZ, Position, VirtualCamera};
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, pos2, vec2};

use super::lattice::{corner_centres, sensor_half, tint, type_color};
use super::{FOCAL_COLOR, MARKER_COLOR, PW_COLOR, QW_COLOR, fmt_len, fmt_num};
use crate::gpu::space::{Segment, SpaceCallback, SpaceUniforms};
use crate::model::{Model, sample_indices};
use crate::state::SpaceSettings;

/// Most frusta drawn while the view is still.
pub const MAX_FRUSTA: usize = 256;
/// Most frusta drawn while the main lens moves.
pub const MAX_FRUSTA_PLAYING: usize = 64;
/// Frusta of the chosen section (the lattice view's row or column) drawn at
/// most, in its colour, out of the budget above (at most half of it).
pub const MAX_SECTION_FRUSTA: usize = 64;
/// Most lines from the chosen point to the cameras that see it.
const MAX_SIGHT_LINES: usize = 64;

/// A point in model coordinates (mm).
pub type P3 = [f64; 3];

/// One segment of the scene, in model coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seg3 {
    /// Endpoints (mm).
    pub a: P3,
    /// Second endpoint (mm).
    pub b: P3,
    /// Colour.
    pub color: Color32,
    /// Width (points).
    pub width: f32,
}

/// An axis-aligned box (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub lo: P3,
    /// Largest corner.
    pub hi: P3,
}

impl Bounds {
    fn empty() -> Bounds {
        Bounds {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
        }
    }
    fn add(&mut self, p: P3) {
        if p.iter().all(|v| v.is_finite()) {
            for (k, v) in p.into_iter().enumerate() {
                self.lo[k] = self.lo[k].min(v);
                self.hi[k] = self.hi[k].max(v);
            }
        }
    }
    fn is_empty(&self) -> bool {
        (0..3).any(|k| self.lo[k] > self.hi[k])
    }
    fn centre(&self) -> P3 {
        [
            0.5 * (self.lo[0] + self.hi[0]),
            0.5 * (self.lo[1] + self.hi[1]),
            0.5 * (self.lo[2] + self.hi[2]),
        ]
    }
}

/// A virtual camera in 3D: the x view and, for a two-dimensional camera,
/// the y view (a section camera lies in the plane `y = 0`).
#[derive(Clone, Copy, Debug)]
pub struct Cam3 {
    /// Index in its ECA.
    pub index: u64,
    /// Lens type (0 for single-type arrays).
    pub lens_type: u8,
    /// The x view.
    pub x: VirtualCamera,
    /// The y view.
    pub y: Option<VirtualCamera>,
}

impl Cam3 {
    /// The centre `(x, y, z)`, when finite.
    pub fn centre(&self) -> Option<P3> {
        let Position::Finite { x, z } = self.x.centre else {
            return None;
        };
        let y = match self.y.map(|v| v.centre) {
            Some(Position::Finite { x: y, .. }) => y,
            Some(Position::AtInfinity { .. }) => return None,
            None => 0.0,
        };
        Some([x, y, z])
    }
    fn y_range(&self) -> (f64, f64) {
        self.y.map_or((0.0, 0.0), |v| (v.sensor.min, v.sensor.max))
    }
    /// The four corners of the field of view's cross-section at depth `z`
    /// (or two, for a section camera), when the camera is defined there.
    pub fn section_at(&self, z: f64) -> Option<[P3; 4]> {
        let (y0, y1) = self.y_range();
        let (x0, x1) = (self.x.sensor.min, self.x.sensor.max);
        let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
        let at = |(sx, sy): (f64, f64)| -> Option<P3> {
            match (self.x.centre, self.x.sensor.plane) {
                (Position::Finite { x: cx, z: cz }, PlaneZ::Finite(zs)) => {
                    if zs == cz {
                        return None;
                    }
                    let cy = self.centre().map_or(0.0, |c| c[1]);
                    let t = (z - cz) / (zs - cz);
                    Some([cx + (sx - cx) * t, cy + (sy - cy) * t, z])
                }
                (Position::Finite { x: cx, z: cz }, PlaneZ::Infinity) => {
                    let cy = self.centre().map_or(0.0, |c| c[1]);
                    Some([cx + sx * (z - cz), cy + sy * (z - cz), z])
                }
                (Position::AtInfinity { slope }, PlaneZ::Finite(zs)) => {
                    let slope_y = match self.y.map(|v| v.centre) {
                        Some(Position::AtInfinity { slope }) => slope,
                        _ => 0.0,
                    };
                    Some([sx + slope * (z - zs), sy + slope_y * (z - zs), z])
                }
                (Position::AtInfinity { .. }, PlaneZ::Infinity) => None,
            }
        };
        Some([
            at(corners[0])?,
            at(corners[1])?,
            at(corners[2])?,
            at(corners[3])?,
        ])
    }
}

/// The cameras a model offers the 3D view.
pub enum Cameras<'a> {
    /// A two-dimensional lattice ECA.
    Lattice(&'a LatticeEca),
    /// A section ECA (cameras in the plane `y = 0`).
    Section(&'a Model),
}

impl Cameras<'_> {
    /// Camera slots.
    pub fn len(&self) -> usize {
        match self {
            Cameras::Lattice(l) => l.len(),
            Cameras::Section(m) => m.len(),
        }
    }
    /// Whether there is no slot.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Camera `i`.
    pub fn camera(&self, i: u64) -> Option<Cam3> {
        match self {
            Cameras::Lattice(l) => l.camera(i as usize).map(|c| Cam3 {
                index: c.index,
                lens_type: c.lens_type,
                x: c.x,
                y: Some(c.y),
            }),
            Cameras::Section(m) => m.camera(i as usize).map(|c| Cam3 {
                index: i,
                lens_type: 0,
                x: c,
                y: None,
            }),
        }
    }
    /// At most `max` camera slots spread evenly over the array (over the
    /// lattice's rows and columns, per lens), with `extra` among them.
    pub fn sample(&self, max: usize, extra: Option<u64>) -> Vec<u64> {
        match self {
            Cameras::Lattice(l) if l.mode() == LatticeMode::PerLens => {
                let (na, nr) = l.lattice().lenses();
                let (na, nr) = (u64::from(na), u64::from(nr));
                let side = (max as f64).sqrt().max(1.0);
                let si = ((na as f64) / side).ceil().max(1.0) as u64;
                let sj = ((nr as f64) / side).ceil().max(1.0) as u64;
                let mut out = Vec::new();
                // Centred strides, so that the middle lens is drawn.
                let (i0, j0) = ((na / 2) % si, (nr / 2) % sj);
                let mut j = j0;
                while j < nr {
                    let mut i = i0;
                    while i < na {
                        out.push(j * na + i);
                        i += si;
                    }
                    j += sj;
                }
                if let Some(e) = extra
                    && e < na * nr
                    && !out.contains(&e)
                {
                    out.push(e);
                }
                out
            }
            _ => sample_indices(self.len(), max, extra.map(|e| e as usize))
                .into_iter()
                .map(|i| i as u64)
                .collect(),
        }
    }
}

/// The scene of one frame, in model coordinates.
#[derive(Clone, Debug, Default)]
pub struct Scene3 {
    /// The segments.
    pub segments: Vec<Seg3>,
    /// What a fit should show.
    pub bounds: Option<Bounds>,
    /// Labels: text at a point.
    pub labels: Vec<(P3, String, Color32)>,
    /// Cameras with a frustum, of how many slots.
    pub frusta: (usize, usize),
    /// The chosen section and how many of its cameras have a frustum.
    pub section: Option<(Section, usize)>,
    /// How many cameras see the chosen point (`None`: no point, or not
    /// counted).
    pub seeing: Option<usize>,
    /// The far end of the frusta (mm).
    pub z_far: f64,
    /// Centres of the drawn cameras (index, centre), for picking and tests.
    pub centres: Vec<(u64, P3)>,
}

fn seg(scene: &mut Scene3, a: P3, b: P3, color: Color32, width: f32) {
    if a.iter().chain(b.iter()).all(|v| v.is_finite()) {
        scene.segments.push(Seg3 { a, b, color, width });
    }
}

fn rect_at(
    scene: &mut Scene3,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    z: f64,
    c: Color32,
    w: f32,
) {
    let p = [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]];
    for k in 0..4 {
        seg(scene, p[k], p[(k + 1) % 4], c, w);
    }
}

fn circle_at(scene: &mut Scene3, r: f64, z: f64, c: Color32, w: f32) {
    let n = 64;
    for k in 0..n {
        let (a, b) = (
            k as f64 / n as f64 * std::f64::consts::TAU,
            (k + 1) as f64 / n as f64 * std::f64::consts::TAU,
        );
        seg(
            scene,
            [r * a.cos(), r * a.sin(), z],
            [r * b.cos(), r * b.sin(), z],
            c,
            w,
        );
    }
}

/// Builds the scene of `model` (the two-dimensional ECA where it has one).
pub fn build(
    model: &Model,
    s: &SpaceSettings,
    selected: Option<u64>,
    playing: bool,
    sight: Option<&Sight>,
    section: Option<Section>,
) -> Scene3 {
    let cams = match &model.lattice {
        Some(l) => Cameras::Lattice(l),
        None => Cameras::Section(model),
    };
    let mut scene = Scene3::default();
    let mut bounds = Bounds::empty();
    let spec = &model.spec;
    let b = model.eca.camera_spec().sensor_distance();
    // The sensor and the micro-lens array.
    let (hx, hy) = match &model.lattice {
        Some(l) => sensor_half(l.lattice()),
        None => (
            spec.sensor.pixel_pitch * spec.sensor.pixels as f64 * 0.5,
            0.0,
        ),
    };
    let dark = Color32::from_gray(40);
    rect_at(&mut scene, (-hx, hx), (-hy, hy), -b, dark, 2.0);
    let mla = Color32::from_rgb(90, 90, 160);
    match &model.lattice {
        Some(l) => {
            let c = corner_centres(l.lattice()).map(|p| [p.0, p.1, 0.0]);
            for k in 0..4 {
                seg(&mut scene, c[k], c[(k + 1) % 4], mla, 2.0);
            }
        }
        None => {
            let half = spec.mla.pitch * spec.mla.lenses as f64 * 0.5;
            seg(&mut scene, [-half, 0.0, 0.0], [half, 0.0, 0.0], mla, 2.5);
        }
    }
    bounds.add([-hx, -hy, -2.0 * b]);
    bounds.add([hx, hy, 0.0]);
    // The main lens: its principal planes' rims.
    let lens = model.eca.camera_spec().main_lens();
    if let Some(m) = lens {
        let r = 0.5 * m.diameter;
        let lens_col = Color32::from_rgb(30, 110, 170);
        circle_at(&mut scene, r, m.position, lens_col, 2.0);
        if m.principal_plane_separation != 0.0 {
            circle_at(
                &mut scene,
                r,
                m.position + m.principal_plane_separation,
                tint(lens_col, 140),
                1.0,
            );
        }
        bounds.add([-r, -r, m.position]);
        bounds.add([r, r, m.position + m.principal_plane_separation]);
        scene
            .labels
            .push(([0.0, r, m.position], "main lens".into(), lens_col));
    }
    // How far the frusta reach.
    let front = lens.map_or(0.0, |m| m.position + m.principal_plane_separation);
    let z_far = if s.depth > 0.0 {
        front + s.depth
    } else if s.show_point && s.point[2].is_finite() && s.point[2] > front {
        s.point[2] * 1.15
    } else {
        front + 12.0 * lens.map_or(100.0, |m| m.focal_length.abs())
    };
    scene.z_far = z_far;
    // The optical axis.
    seg(
        &mut scene,
        [0.0, 0.0, -2.0 * b],
        [0.0, 0.0, z_far],
        Color32::from_gray(150),
        1.0,
    );

    // The cameras with a frustum.
    let max = if playing {
        MAX_FRUSTA_PLAYING
    } else {
        MAX_FRUSTA
    };
    // The chosen section's cameras (sampled along it), in its colour,
    // within the same budget: up to half of it, the rest for the lattice.
    let in_section: Vec<u64> = match (section, &cams) {
        (Some(sec), Cameras::Lattice(l)) => {
            let slots = l.section_slots(sec);
            crate::model::sample_indices(slots.len(), MAX_SECTION_FRUSTA.min(max / 2), None)
                .into_iter()
                .map(|i| slots[i])
                .collect()
        }
        _ => Vec::new(),
    };
    let mut picked = cams.sample(max - in_section.len(), selected);
    for &k in &in_section {
        if !picked.contains(&k) {
            picked.push(k);
        }
    }
    let mut centre_bounds: Vec<Bounds> = Vec::new();
    let mut sensor_bounds: Vec<Bounds> = Vec::new();
    let mut near_far: Vec<Bounds> = Vec::new();
    let types = model.lattice.as_ref().map_or(1, |l| l.types().len());
    centre_bounds.resize(types, Bounds::empty());
    sensor_bounds.resize(types, Bounds::empty());
    near_far.resize(types, Bounds::empty());
    let mut drawn = 0;
    let mut section_drawn = 0;
    for &k in &picked {
        let Some(c) = cams.camera(k) else { continue };
        drawn += 1;
        section_drawn += usize::from(in_section.contains(&c.index));
        let t = usize::from(c.lens_type).min(types - 1);
        let sel = selected == Some(c.index);
        let col = if sel {
            MARKER_COLOR
        } else if in_section.contains(&c.index) {
            super::lattice::SECTION_COLOR
        } else {
            type_color(c.lens_type)
        };
        let on_section = !sel && in_section.contains(&c.index);
        let width = if sel {
            2.5
        } else if on_section {
            2.0
        } else {
            1.0
        };
        let fov_col = if sel {
            MARKER_COLOR
        } else if on_section {
            tint(col, 200)
        } else {
            tint(col, 110)
        };
        if let Some(p) = c.centre() {
            scene.centres.push((c.index, p));
            centre_bounds[t].add(p);
            bounds.add(p);
            let d = 0.02 * hx.max(hy).max(1e-3);
            seg(
                &mut scene,
                [p[0] - d, p[1], p[2]],
                [p[0] + d, p[1], p[2]],
                col,
                2.0,
            );
            seg(
                &mut scene,
                [p[0], p[1] - d, p[2]],
                [p[0], p[1] + d, p[2]],
                col,
                2.0,
            );
            seg(
                &mut scene,
                [p[0], p[1], p[2] - d],
                [p[0], p[1], p[2] + d],
                col,
                2.0,
            );
        }
        // The virtual sensor.
        if let PlaneZ::Finite(zs) = c.x.sensor.plane
            && (zs.abs() <= 4.0 * z_far.abs())
        {
            let (y0, y1) = c.y_range();
            rect_at(
                &mut scene,
                (c.x.sensor.min, c.x.sensor.max),
                (y0, y1),
                zs,
                col,
                width,
            );
            sensor_bounds[t].add([c.x.sensor.min, y0, zs]);
            sensor_bounds[t].add([c.x.sensor.max, y1, zs]);
            bounds.add([c.x.sensor.min, y0, zs]);
            bounds.add([c.x.sensor.max, y1, zs]);
        }
        // The field of view, from the centre (or the sensor of an
        // orthographic camera) to z_far.
        let start = match (c.centre(), c.x.sensor.plane) {
            (Some(p), _) => Some(p[2]),
            (None, PlaneZ::Finite(zs)) => Some(zs.min(front)),
            (None, PlaneZ::Infinity) => None,
        };
        if let (Some(z0), Some(far)) = (start, c.section_at(z_far))
            && z0 < z_far
        {
            let near = c.section_at(z0);
            for k in 0..4 {
                let a = match (c.centre(), near) {
                    (Some(p), _) => p,
                    (None, Some(n)) => n[k],
                    (None, None) => continue,
                };
                seg(&mut scene, a, far[k], fov_col, width);
                seg(&mut scene, far[k], far[(k + 1) % 4], fov_col, width);
            }
            bounds.add(far[0]);
            bounds.add(far[2]);
            // The depth-of-field slab's cross-sections.
            let dof = match &model.lattice {
                Some(l) => l.depth_of_field(c.lens_type),
                None => Some(model.dof),
            };
            if let Some(d) = dof {
                for z in [d.near, d.far] {
                    let z = z.to_f64().clamp(z0, z_far);
                    if let Some(q) = c.section_at(z) {
                        for p in q {
                            near_far[t].add(p);
                        }
                    }
                }
            }
        }
    }
    scene.frusta = (drawn, cams.len());
    scene.section = section
        .filter(|_| matches!(cams, Cameras::Lattice(_)))
        .map(|sec| (sec, section_drawn));
    // Planes P_W and Q_W per lens type, over the band the drawn cameras
    // span, and the depth-of-field slabs.
    for t in 0..types {
        let planes = match &model.lattice {
            Some(l) => l.planes(t as u8),
            None => Some(model.planes),
        };
        let Some(pl) = planes else { continue };
        let tag = if types > 1 {
            format!(" (type {t})")
        } else {
            String::new()
        };
        let pad = |b: &Bounds| {
            let e = 0.08 * (b.hi[0] - b.lo[0]).max(b.hi[1] - b.lo[1]).max(hx * 0.05);
            ((b.lo[0] - e, b.hi[0] + e), (b.lo[1] - e, b.hi[1] + e))
        };
        // Each plane over the band of what lies on it: the centres of a
        // focused ECA lie on P_W and their virtual sensors on Q_W; an afocal
        // ECA's the other way round.
        let on = |z: f64| -> Option<&Bounds> {
            let near = |b: &Bounds| !b.is_empty() && (b.lo[2] - z).abs() <= 1e-9 * z.abs().max(1.0);
            [&centre_bounds[t], &sensor_bounds[t]]
                .into_iter()
                .find(|b| near(b))
        };
        for (plane, name, col) in [
            (pl.p_w, "P_W", PW_COLOR),
            (
                pl.q_w,
                "Q_W",
                if pl.q_w.front_focal {
                    FOCAL_COLOR
                } else {
                    QW_COLOR
                },
            ),
        ] {
            if let PlaneZ::Finite(z) = plane.z
                && z.abs() <= 4.0 * z_far.abs()
                && let Some(b) = on(z)
            {
                let (xr, yr) = pad(b);
                rect_at(&mut scene, xr, yr, z, col, 1.5);
                scene
                    .labels
                    .push(([xr.1, yr.1, z], format!("{name}{tag}"), col));
            }
        }
        if s.show_dof && !near_far[t].is_empty() {
            let nf = near_far[t];
            let col = tint(type_color(t as u8), 170);
            let (x0, x1, y0, y1) = (nf.lo[0], nf.hi[0], nf.lo[1], nf.hi[1]);
            for z in [nf.lo[2], nf.hi[2]] {
                rect_at(&mut scene, (x0, x1), (y0, y1), z, col, 1.0);
            }
            for (x, y) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] {
                seg(&mut scene, [x, y, nf.lo[2]], [x, y, nf.hi[2]], col, 1.0);
            }
        }
    }
    // The chosen point and the cameras that see it.
    if let Some(sight) = sight.filter(|_| s.show_point && s.point.iter().all(|v| v.is_finite())) {
        let p = s.point;
        let empty = Vec::new();
        let seeing = sight.cameras.as_ref().unwrap_or(&empty);
        let d = 0.04 * hx.max(hy).max(1e-3);
        for k in 0..3 {
            let (mut a, mut b2) = (p, p);
            a[k] -= if k == 2 { d * 10.0 } else { d * 3.0 };
            b2[k] += if k == 2 { d * 10.0 } else { d * 3.0 };
            seg(&mut scene, a, b2, Color32::BLACK, 2.5);
        }
        let step = seeing.len().div_ceil(MAX_SIGHT_LINES).max(1);
        for &k in seeing.iter().step_by(step) {
            if let Some(c) = cams.camera(k).and_then(|c| c.centre()) {
                seg(
                    &mut scene,
                    p,
                    c,
                    Color32::from_rgba_unmultiplied(20, 20, 20, 120),
                    1.0,
                );
            }
        }
        let label = match &sight.cameras {
            Some(c) => format!(
                "point: seen by {}{}",
                c.len(),
                if sight.stale {
                    " (counted earlier)"
                } else {
                    ""
                }
            ),
            None => "point: not counted (no field model above 100 000 cameras)".to_owned(),
        };
        scene.labels.push((p, label, Color32::BLACK));
        scene.seeing = sight.cameras.as_ref().map(Vec::len);
        bounds.add(p);
    }
    bounds.add([0.0, 0.0, z_far.min(bounds.hi[2].max(0.0))]);
    scene.bounds = (!bounds.is_empty()).then_some(bounds);
    scene
}

/// The view's projection: model coordinates to clip space and the screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Screen rectangle.
    pub rect: Rect,
    target: P3,
    z_scale: f64,
    right: P3,
    up: P3,
    forward: P3,
    distance: f64,
    orthographic: bool,
    tan_half: f64,
    aspect: f64,
    near: f64,
    far: f64,
}

fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: P3, b: P3) -> P3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: P3) -> P3 {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

impl Pose {
    /// The pose of `s` over `rect`, with the depth range fitted to `bounds`.
    /// The vertical screen axis is +x (as in the layout view, where the
    /// optical axis runs left to right); yaw turns about it, pitch tilts
    /// toward it.
    pub fn new(s: &SpaceSettings, rect: Rect, bounds: Option<Bounds>) -> Pose {
        let (yaw, pitch) = (s.yaw.to_radians(), s.pitch.clamp(-89.0, 89.0).to_radians());
        // From the target to the eye.
        let back = [
            pitch.sin(),
            pitch.cos() * yaw.cos(),
            pitch.cos() * yaw.sin(),
        ];
        let forward = [-back[0], -back[1], -back[2]];
        let right = normalize(cross(forward, [1.0, 0.0, 0.0]));
        let up = cross(right, forward);
        let distance = if s.distance.is_finite() && s.distance > 0.0 {
            s.distance
        } else {
            1.0
        };
        let mut pose = Pose {
            rect,
            target: s.target,
            z_scale: if s.z_scale.is_finite() && s.z_scale > 0.0 {
                s.z_scale
            } else {
                1.0
            },
            right,
            up,
            forward,
            distance,
            orthographic: s.orthographic,
            tan_half: (s.fov.clamp(5.0, 120.0).to_radians() * 0.5).tan(),
            aspect: (rect.width() / rect.height().max(1.0)) as f64,
            near: distance * 1e-3,
            far: distance * 10.0,
        };
        if let Some(b) = bounds {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..8 {
                let p = [
                    if k & 1 == 0 { b.lo[0] } else { b.hi[0] },
                    if k & 2 == 0 { b.lo[1] } else { b.hi[1] },
                    if k & 4 == 0 { b.lo[2] } else { b.hi[2] },
                ];
                let d = pose.depth(pose.rel(p));
                lo = lo.min(d);
                hi = hi.max(d);
            }
            let far = (hi * 1.5).max(distance * 2.0);
            pose.far = far;
            pose.near = if pose.orthographic {
                lo.min(0.0) - 0.5 * (hi - lo).abs() - distance
            } else {
                // In front of the target whatever the zoom: at most half the
                // distance to it, and no nearer than the scene needs.
                let n = if lo > 0.0 { lo * 0.5 } else { 0.01 * distance };
                n.min(0.5 * distance).max(far * 1e-9)
            };
        }
        pose
    }

    /// `p` relative to the target, z compressed.
    pub fn rel(&self, p: P3) -> P3 {
        [
            p[0] - self.target[0],
            p[1] - self.target[1],
            (p[2] - self.target[2]) * self.z_scale,
        ]
    }

    fn depth(&self, r: P3) -> f64 {
        dot(r, self.forward) + self.distance
    }

    /// The clip-space matrix of relative coordinates, rows then the
    /// constant column: `clip[i] = m[i] · r + m[i][3]`.
    pub fn rows(&self) -> [[f64; 4]; 4] {
        let row = |v: P3, k: f64, c: f64| [v[0] * k, v[1] * k, v[2] * k, c];
        if self.orthographic {
            let hh = self.distance * self.tan_half;
            let span = self.far - self.near;
            [
                row(self.right, 1.0 / (hh * self.aspect), 0.0),
                row(self.up, 1.0 / hh, 0.0),
                row(self.forward, 1.0 / span, (self.distance - self.near) / span),
                [0.0, 0.0, 0.0, 1.0],
            ]
        } else {
            let a = self.far / (self.far - self.near);
            let b = -self.far * self.near / (self.far - self.near);
            [
                row(self.right, 1.0 / (self.tan_half * self.aspect), 0.0),
                row(self.up, 1.0 / self.tan_half, 0.0),
                row(self.forward, a, a * self.distance + b),
                row(self.forward, 1.0, self.distance),
            ]
        }
    }

    /// The GPU uniforms (column-major matrix, near plane).
    pub fn uniforms(&self) -> SpaceUniforms {
        let r = self.rows();
        let mut m = [[0.0f32; 4]; 4];
        for (i, row) in r.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                m[j][i] = *v as f32;
            }
        }
        SpaceUniforms {
            matrix: m,
            size: [1.0, 1.0],
            origin: [0.0, 0.0],
            near_w: if self.orthographic {
                f32::MIN
            } else {
                self.near as f32
            },
            pad: [0.0; 3],
        }
    }

    /// Clip coordinates of `p`.
    pub fn clip(&self, p: P3) -> [f64; 4] {
        let r = self.rel(p);
        let m = self.rows();
        let mut c = [0.0; 4];
        for i in 0..4 {
            c[i] = m[i][0] * r[0] + m[i][1] * r[1] + m[i][2] * r[2] + m[i][3];
        }
        c
    }

    fn screen_of(&self, c: [f64; 4]) -> Pos2 {
        let (nx, ny) = (c[0] / c[3], c[1] / c[3]);
        pos2(
            self.rect.left() + ((nx + 1.0) * 0.5) as f32 * self.rect.width(),
            self.rect.top() + ((1.0 - ny) * 0.5) as f32 * self.rect.height(),
        )
    }

    /// Where `p` lands on the screen, if it is in front of the near plane.
    pub fn screen(&self, p: P3) -> Option<Pos2> {
        let c = self.clip(p);
        (self.orthographic || c[3] >= self.near).then(|| self.screen_of(c))
    }

    /// The segment `a`–`b` on the screen, cut at the near plane.
    pub fn screen_segment(&self, a: P3, b: P3) -> Option<[Pos2; 2]> {
        let (mut c0, mut c1) = (self.clip(a), self.clip(b));
        if !self.orthographic {
            let n = self.near;
            if c0[3] < n && c1[3] < n {
                return None;
            }
            let lerp = |p: [f64; 4], q: [f64; 4], t: f64| {
                [
                    p[0] + (q[0] - p[0]) * t,
                    p[1] + (q[1] - p[1]) * t,
                    p[2] + (q[2] - p[2]) * t,
                    p[3] + (q[3] - p[3]) * t,
                ]
            };
            if c0[3] < n {
                c0 = lerp(c0, c1, (n - c0[3]) / (c1[3] - c0[3]));
            } else if c1[3] < n {
                c1 = lerp(c1, c0, (n - c1[3]) / (c0[3] - c1[3]));
            }
        }
        Some([self.screen_of(c0), self.screen_of(c1)])
    }

    /// A screen direction of the model axis `k` (for the axis triad).
    fn axis_dir(&self, k: usize) -> egui::Vec2 {
        let mut v = [0.0; 3];
        v[k] = 1.0;
        vec2(dot(v, self.right) as f32, -dot(v, self.up) as f32)
    }
}

/// Fits the pose to `bounds`: the target at their centre, z compressed so
/// that the axis spans about twice the lateral extent, and the distance
/// that shows them whole.
pub fn fit(s: &mut SpaceSettings, bounds: Option<Bounds>) {
    s.needs_fit = false;
    let Some(b) = bounds else { return };
    let lateral = (b.hi[0] - b.lo[0]).max(b.hi[1] - b.lo[1]).max(1e-6);
    let axial = (b.hi[2] - b.lo[2]).max(1e-6);
    s.z_scale = (2.0 * lateral / axial).min(1.0);
    s.target = b.centre();
    let half = [
        0.5 * (b.hi[0] - b.lo[0]),
        0.5 * (b.hi[1] - b.lo[1]),
        0.5 * (b.hi[2] - b.lo[2]) * s.z_scale,
    ];
    let radius = dot(half, half).sqrt().max(1e-6);
    s.distance = radius / (s.fov.clamp(5.0, 120.0).to_radians() * 0.5).sin() * 1.05
        / s.fit_zoom.take().unwrap_or(1.0);
}

/// How near (screen points) the pointer must be to a camera centre to pick
/// it.
pub const PICK_RADIUS: f32 = 10.0;

/// The drawn camera whose centre is nearest screen point `p`, within
/// `radius` points.
pub fn camera_at(scene: &Scene3, pose: &Pose, p: Pos2, radius: f32) -> Option<u64> {
    let mut best: Option<(f32, u64)> = None;
    for &(k, c) in &scene.centres {
        if let Some(q) = pose.screen(c) {
            let d = q.distance(p);
            if d <= radius && best.is_none_or(|b| d < b.0) {
                best = Some((d, k));
            }
        }
    }
    best.map(|b| b.1)
}

/// What the 3D view drew in the last frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpaceFrame {
    /// Segments drawn.
    pub segments: usize,
    /// Cameras with a frustum, of how many slots.
    pub frusta: (usize, usize),
    /// The cameras that see the chosen point.
    pub seeing: Option<usize>,
    /// The read-out lines.
    pub lines: Vec<String>,
    /// The pose it was drawn with.
    pub pose: Option<Pose>,
    /// Whether the wgpu pipeline drew it (else egui's painter).
    pub gpu: bool,
}

/// The segments of `scene` for the GPU, relative to the pose's target.
pub fn gpu_segments(scene: &Scene3, pose: &Pose, pixels_per_point: f32) -> Vec<Segment> {
    scene
        .segments
        .iter()
        .map(|s| {
            let (a, b) = (pose.rel(s.a), pose.rel(s.b));
            // Premultiplied, gamma space: what egui's own shader writes to
            // the target.
            let c = s.color.to_array().map(|v| f32::from(v) / 255.0);
            Segment {
                a: [a[0] as f32, a[1] as f32, a[2] as f32],
                width: s.width * pixels_per_point,
                b: [b[0] as f32, b[1] as f32, b[2] as f32],
                pad: 0.0,
                color: c,
            }
        })
        .collect()
}

/// The cameras that see the chosen point, and what counting them cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Sight {
    /// The cameras, in index order; `None` where they are not counted (a
    /// section ECA of more than [`crate::model::MAX_CACHED_CAMERAS`]
    /// cameras has no field model).
    pub cameras: Option<Vec<u64>>,
    /// Whether the model or the point has changed since (a count too slow to
    /// redo every frame of the animation or of a drag is redone when it
    /// stops).
    pub stale: bool,
    /// How long the count took (ms).
    pub cost_ms: f64,
}

/// Longest count of the cameras that see the point that is redone every
/// frame while the main lens moves (ms).
pub const SIGHT_BUDGET_MS: f64 = 3.0;

/// Counts the cameras of `model` that see `p` (the two-dimensional ECA's
/// where it has one; a section's by the point's x and z).
pub fn sight(model: &Model, p: P3) -> Sight {
    let t = std::time::Instant::now();
    let cameras = match &model.lattice {
        Some(l) => Some(l.sight((p[0], p[1], p[2]), None).cameras),
        None => model.field.as_ref().map(|f| {
            f.cameras_seeing(eca_core::field::ObjectPoint::Finite { x: p[0], z: p[2] })
                .map(|i| i as u64)
                .collect()
        }),
    };
    Sight {
        cameras,
        stale: false,
        cost_ms: t.elapsed().as_secs_f64() * 1e3,
    }
}

/// The scene cache: rebuilt when the model, the settings that shape it or
/// the selection change.
#[derive(Default)]
pub struct SpaceCache {
    key: Option<(u64, u64, [u64; 6], Option<Section>)>,
    scene: Arc<Scene3>,
    gpu_key: Option<(u64, [u64; 4], u32)>,
    segments: Arc<Vec<Segment>>,
    serial: u64,
    gpu_serial: u64,
    sight: Option<(SightKey, Sight)>,
}

/// What a count of the cameras that see the point was made for: the model's
/// generation, the main-lens position's and the point's bits.
type SightKey = (u64, u64, [u64; 3]);

/// Draws the 3D view of `model` and handles orbit (drag), pan
/// (secondary or shift drag), zoom (wheel) and fit (double click).
#[allow(clippy::too_many_arguments)]
pub fn ui(
    ui: &mut egui::Ui,
    model: &Model,
    s: &mut SpaceSettings,
    selected_slot: &mut Option<u64>,
    section: Option<Section>,
    playing: bool,
    cache: &mut SpaceCache,
    gpu: bool,
) -> SpaceFrame {
    let selected = *selected_slot;
    controls(ui, s);
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let pos = model.main_lens_position().unwrap_or(0.0);
    let key = (
        model.generation,
        pos.to_bits(),
        [
            s.point[0].to_bits(),
            s.point[1].to_bits(),
            s.point[2].to_bits(),
            s.depth.to_bits(),
            u64::from(s.show_point) | u64::from(s.show_dof) << 1 | u64::from(playing) << 2,
            selected.map_or(u64::MAX, |k| k),
        ],
        section,
    );
    let dragging = ui.input(|i| i.pointer.any_down());
    if cache.key.as_ref() != Some(&key)
        || (!dragging && cache.sight.as_ref().is_some_and(|s| s.1.stale))
    {
        let skey = (model.generation, pos.to_bits(), s.point.map(f64::to_bits));
        let redo = match &cache.sight {
            None => true,
            Some((k, _)) if *k == skey => false,
            // Too slow to redo every frame of the animation or of a drag (of
            // the point's fields, a slider): redone when it stops.
            Some((_, old)) => !((playing || dragging) && old.cost_ms > SIGHT_BUDGET_MS),
        };
        if s.show_point && redo {
            cache.sight = Some((skey, sight(model, s.point)));
        } else if let Some((k, old)) = &mut cache.sight {
            old.stale = *k != skey;
        }
        let shown = cache.sight.as_ref().map(|(_, v)| v);
        cache.scene = Arc::new(build(model, s, selected, playing, shown, section));
        cache.key = Some(key);
        cache.serial += 1;
    }
    let scene = cache.scene.clone();
    if s.needs_fit || response.double_clicked() {
        fit(s, scene.bounds);
    }
    navigate(ui, &response, rect, s);
    let pose = Pose::new(s, rect, scene.bounds);
    // Picking: the drawn camera whose centre is nearest the pointer.
    let hovered = response
        .hover_pos()
        .and_then(|p| camera_at(&scene, &pose, p, PICK_RADIUS));
    // The second click of a double-click (fit) picks nothing.
    if response.clicked()
        && !response.double_clicked()
        && let Some(p) = response.interact_pointer_pos()
    {
        *selected_slot = camera_at(&scene, &pose, p, PICK_RADIUS);
    }
    let painter = ui.painter_at(rect);
    let ppp = ui.ctx().pixels_per_point();
    if gpu {
        let gk = (
            cache.serial,
            [
                pose.target[0].to_bits(),
                pose.target[1].to_bits(),
                pose.target[2].to_bits(),
                pose.z_scale.to_bits(),
            ],
            ppp.to_bits(),
        );
        if cache.gpu_key != Some(gk) {
            cache.segments = Arc::new(gpu_segments(&scene, &pose, ppp));
            cache.gpu_key = Some(gk);
            cache.gpu_serial = crate::gpu::upload_key();
        }
        painter.add(eframe::egui_wgpu::Callback::new_paint_callback(
            rect,
            SpaceCallback {
                segments: cache.segments.clone(),
                key: cache.gpu_serial,
                uniforms: pose.uniforms(),
                rect,
            },
        ));
    } else {
        for sg in &scene.segments {
            if let Some(p) = pose.screen_segment(sg.a, sg.b) {
                painter.line_segment(p, Stroke::new(sg.width, sg.color));
            }
        }
    }
    let font = FontId::proportional(12.0);
    for (p, text, col) in &scene.labels {
        if let Some(q) = pose.screen(*p)
            && rect.contains(q)
        {
            painter.text(
                q + vec2(4.0, -2.0),
                Align2::LEFT_BOTTOM,
                text,
                font.clone(),
                *col,
            );
        }
    }
    triad(&painter, &pose);
    let lines = readout_lines(model, s, &scene, hovered, selected);
    super::layout::readout_panel(&painter, rect, &lines);
    SpaceFrame {
        segments: scene.segments.len(),
        frusta: scene.frusta,
        seeing: scene.seeing,
        lines,
        pose: Some(pose),
        gpu,
    }
}

fn controls(ui: &mut egui::Ui, s: &mut SpaceSettings) {
    ui.horizontal(|ui| {
        if ui.button("fit").clicked() {
            s.needs_fit = true;
        }
        ui.selectable_value(&mut s.orthographic, false, "perspective");
        ui.selectable_value(&mut s.orthographic, true, "orthographic");
        ui.checkbox(&mut s.show_dof, "depth of field");
        ui.checkbox(&mut s.show_point, "point");
        ui.label("at");
        for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
            ui.add(
                egui::DragValue::new(&mut s.point[k])
                    .speed(if k == 2 { 5.0 } else { 0.1 })
                    .prefix(format!("{name} "))
                    .suffix(" mm"),
            );
        }
        let label = ui.label("frusta to");
        ui.add(
            egui::DragValue::new(&mut s.depth)
                .speed(5.0)
                .range(0.0..=1e7)
                .custom_formatter(|v, _| {
                    if v == 0.0 {
                        "auto".into()
                    } else {
                        format!("{} past the lens", fmt_len(v))
                    }
                }),
        )
        .labelled_by(label.id);
    });
}

fn navigate(ui: &egui::Ui, response: &egui::Response, rect: Rect, s: &mut SpaceSettings) {
    let pan =
        ui.input(|i| i.modifiers.shift) || response.dragged_by(egui::PointerButton::Secondary);
    if response.dragged() {
        let d = response.drag_delta();
        if pan {
            // One point at the target's depth, in model units.
            let per_point =
                2.0 * s.distance * (s.fov.to_radians() * 0.5).tan() / rect.height() as f64;
            let pose = Pose::new(s, rect, None);
            for k in 0..3 {
                let scale = if k == 2 { 1.0 / s.z_scale } else { 1.0 };
                s.target[k] -=
                    (pose.right[k] * d.x as f64 - pose.up[k] * d.y as f64) * per_point * scale;
            }
        } else {
            s.yaw -= d.x as f64 * 0.4;
            s.pitch = (s.pitch + d.y as f64 * 0.4).clamp(-89.0, 89.0);
        }
    }
    if response.hover_pos().is_some() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta, i.zoom_delta()));
        let f = (-(scroll.y as f64) * 0.0025).exp() / zoom as f64;
        if f != 1.0 && f.is_finite() {
            s.distance = (s.distance * f).clamp(1e-6, 1e9);
        }
    }
}

/// The model axes' directions at the bottom right.
fn triad(painter: &egui::Painter, pose: &Pose) {
    let o = pose.rect.right_bottom() - vec2(50.0, 60.0);
    for (k, (name, col)) in [
        ("x", Color32::from_rgb(200, 40, 40)),
        ("y", Color32::from_rgb(40, 150, 40)),
        ("z", Color32::from_rgb(40, 60, 200)),
    ]
    .into_iter()
    .enumerate()
    {
        let d = pose.axis_dir(k) * 30.0;
        painter.line_segment([o, o + d], Stroke::new(2.0, col));
        painter.text(
            o + d * 1.2,
            Align2::CENTER_CENTER,
            name,
            FontId::proportional(12.0),
            col,
        );
    }
}

fn readout_lines(
    model: &Model,
    s: &SpaceSettings,
    scene: &Scene3,
    hovered: Option<u64>,
    selected: Option<u64>,
) -> Vec<String> {
    let mut lines = Vec::new();
    for (what, k) in [("camera", hovered), ("selected", selected)] {
        let Some(k) = k else { continue };
        match &model.lattice {
            Some(l) => {
                if let Some(c) = l.camera(k as usize) {
                    lines.push(super::lattice::camera_line(what, &c));
                }
            }
            None => {
                if let Some(c) = model.camera(k as usize) {
                    let summary = super::layout::camera_summary(&c);
                    lines.push(if what == "selected" {
                        format!("selected: {summary}")
                    } else {
                        summary
                    });
                }
            }
        }
    }
    if let Some(n) = scene.seeing {
        lines.push(format!(
            "point ({}, {}, {}) seen by {n} camera{}",
            fmt_len(s.point[0]),
            fmt_len(s.point[1]),
            fmt_len(s.point[2]),
            if n == 1 { "" } else { "s" }
        ));
    }
    lines.push(format!(
        "frusta of {} of {} cameras{} · to z = {} · z drawn ×{}",
        scene.frusta.0,
        scene.frusta.1,
        if model.lattice.is_some() {
            ""
        } else {
            " (a section: y = 0)"
        },
        fmt_len(scene.z_far),
        fmt_num(s.z_scale)
    ));
    if let Some((sec, n)) = scene.section {
        lines.push(format!(
            "section: {} of the lattice ECA, {n} of its cameras drawn (blue-green)",
            sec.label()
        ));
    }
    lines.push(
        "drag: orbit · shift/right drag: pan · wheel: zoom · double-click: fit · click a centre: pick its camera"
            .into(),
    );
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(yaw: f64, pitch: f64, ortho: bool) -> SpaceSettings {
        SpaceSettings {
            yaw,
            pitch,
            orthographic: ortho,
            distance: 100.0,
            target: [0.0, 0.0, 50.0],
            z_scale: 0.5,
            ..SpaceSettings::default()
        }
    }

    #[test]
    fn the_side_view_puts_z_to_the_right_and_x_up() {
        let rect = Rect::from_min_size(Pos2::ZERO, vec2(800.0, 600.0));
        for ortho in [false, true] {
            let pose = Pose::new(&settings(0.0, 0.0, ortho), rect, None);
            let c = pose.screen([0.0, 0.0, 50.0]).unwrap();
            assert!((c - rect.center()).length() < 1e-3, "{c:?}");
            let right = pose.screen([0.0, 0.0, 60.0]).unwrap();
            let up = pose.screen([5.0, 0.0, 50.0]).unwrap();
            assert!(right.x > c.x + 1.0 && (right.y - c.y).abs() < 1e-3);
            assert!(up.y < c.y - 1.0 && (up.x - c.x).abs() < 1e-3);
            // z compressed by z_scale: 10 mm of z draw as 5 mm of x.
            let dz = right.x - c.x;
            let dx = c.y - up.y;
            assert!((dz - dx).abs() < 1e-3 * dz, "{dz} {dx}");
        }
    }

    #[test]
    fn the_gpu_matrix_is_the_cpu_projection() {
        let rect = Rect::from_min_size(pos2(10.0, 20.0), vec2(640.0, 480.0));
        for ortho in [false, true] {
            let pose = Pose::new(&settings(35.0, 20.0, ortho), rect, None);
            let u = pose.uniforms();
            for p in [[1.0, 2.0, 30.0], [-3.0, 0.5, 80.0], [0.0, 0.0, 50.0]] {
                let r = pose.rel(p);
                let mut c = [0.0f64; 4];
                for (i, ci) in c.iter_mut().enumerate() {
                    *ci = (0..3).map(|j| u.matrix[j][i] as f64 * r[j]).sum::<f64>()
                        + u.matrix[3][i] as f64;
                }
                let want = pose.clip(p);
                for i in 0..4 {
                    assert!((c[i] - want[i]).abs() <= 1e-5 * want[i].abs().max(1.0));
                }
            }
        }
    }

    #[test]
    fn segments_through_the_eye_are_cut_at_the_near_plane() {
        let rect = Rect::from_min_size(Pos2::ZERO, vec2(800.0, 600.0));
        let s = settings(0.0, 0.0, false);
        let pose = Pose::new(&s, rect, None);
        // The eye is at y = +100 from the target; a segment from behind it.
        let seg = pose.screen_segment([0.0, 300.0, 50.0], [0.0, -10.0, 50.0]);
        let [a, b] = seg.expect("partly in front");
        assert!(a.x.is_finite() && b.x.is_finite());
        assert!(
            pose.screen_segment([0.0, 300.0, 50.0], [0.0, 200.0, 50.0])
                .is_none()
        );
    }
}
