//! The derived model: everything computed from the saved state — the ECA,
//! its cameras and field, phase-space cells, plot curves. It is recomputed
//! only when the state it depends on changes, and only the parts the visible
//! view needs (each part has its own cache key).
//!
//! Moving only the main lens reuses the sensor-side imaging
//! ([`Eca::with_main_lens_position`]). Very large cameras (up to 2³⁰ pixels
//! pass validation) are handled by never materialising more than
//! [`MAX_CACHED_CAMERAS`] cameras or [`MAX_CELLS`] cells: beyond that the
//! views sample.

use eca_core::eca::{PlaneReport, TwoApertureElement};
use eca_core::field::{Field, ObjectPoint, Quantities};
use eca_core::lattice_eca::{LatticeEca, Section};
use eca_core::phase_space::{Cell, cell};
use eca_core::properties::{CameraAperture, Properties};
use eca_core::{CameraSpec, DepthOfField, DofStatus, Eca, ExtReal, PlaneZ, VirtualCamera};

/// Cameras kept in memory (and the most a [`Field`] is built for).
pub const MAX_CACHED_CAMERAS: usize = 100_000;
/// Phase-space cells computed at most; beyond it one cell per camera (its
/// outline) is drawn, and beyond that cameras are sampled.
pub const MAX_CELLS: usize = 200_000;

/// The ECA of one valid design, with what every view needs cheaply.
#[derive(Clone, Debug)]
pub struct Model {
    /// The validated description this model was built from.
    pub spec: CameraSpec,
    /// The Equivalent Camera Array.
    pub eca: Eca,
    /// All cameras, when there are at most [`MAX_CACHED_CAMERAS`].
    pub cameras: Vec<VirtualCamera>,
    /// The field model (who sees what), for at most
    /// [`MAX_CACHED_CAMERAS`] cameras.
    pub field: Option<Field>,
    /// P_W, Q_W and the front focal plane (Table II).
    pub planes: PlaneReport,
    /// The depth of field shared by all cameras.
    pub dof: DepthOfField,
    /// Increases with every rebuild; the caches below key on it.
    pub generation: u64,
    /// The two-dimensional ECA, for a camera with a lattice (hexagonal,
    /// rotated, `mla.rows`, circular apertures or several lens types; not a
    /// separable rectangular grid): the lattice and 3D views draw it; the
    /// section views draw `eca`, its x section.
    pub lattice: Option<std::sync::Arc<LatticeEca>>,
    /// Why a camera with a lattice has no two-dimensional ECA (e.g. no main
    /// lens); its section views still work.
    pub lattice_error: Option<String>,
    /// When this model is a section of the two-dimensional ECA (a row or a
    /// column chosen in the lattice view): which one. `cameras` then holds
    /// the section's cameras in their views along its axis, and `spec` the
    /// sensor and array along that axis.
    pub section: Option<SectionInfo>,
}

/// What a section model is a section of.
#[derive(Clone, Debug)]
pub struct SectionInfo {
    /// The row, column or cut.
    pub section: Section,
    /// The axis nearest the direction its cameras are seen along (0: x,
    /// 1: y).
    pub axis: usize,
    /// The unit direction its cameras are seen along.
    pub direction: (f64, f64),
    /// Each camera's index in the two-dimensional ECA.
    pub indices: Vec<u64>,
    /// Each camera's lens type.
    pub types: Vec<u8>,
    /// The number of lens types.
    pub type_count: usize,
    /// Its sensor side, reused while only the main lens moves.
    pub layout: eca_core::lattice_eca::SectionLayout,
    /// The two-dimensional ECA it is a section of.
    pub source: std::sync::Arc<LatticeEca>,
    /// Its cameras (the model's `cameras` are their views).
    pub cameras: Vec<eca_core::lattice_eca::SectionCamera>,
}

impl SectionInfo {
    /// The direction its cameras are seen along, in words: `x`, `y`, or
    /// the cut's angle from x.
    pub fn seen_along(&self) -> String {
        direction_name(self.direction)
    }
}

/// A unit direction of the sensor plane in words: `x`, `y`, or its angle
/// from x.
pub fn direction_name(d: (f64, f64)) -> String {
    match d {
        (x, y) if y == 0.0 && x > 0.0 => "x".to_owned(),
        (x, y) if x == 0.0 && y > 0.0 => "y".to_owned(),
        (x, y) => format!("{:.2}° from x", y.atan2(x).to_degrees()),
    }
}

/// Whether `a` and `b` differ at most in `main_lens.position`.
pub fn only_position_differs(a: &CameraSpec, b: &CameraSpec) -> bool {
    match (&a.main_lens, &b.main_lens) {
        (Some(ma), Some(_)) => {
            let mut b2 = b.clone();
            if let Some(m) = b2.main_lens.as_mut() {
                m.position = ma.position;
            }
            *a == b2
        }
        _ => false,
    }
}

impl Model {
    /// Validates `spec` and builds its model; reuses the sensor side of
    /// `previous` when only the main lens moved. The error is the one-line
    /// validation message.
    pub fn build(
        spec: &CameraSpec,
        previous: Option<&Model>,
        generation: u64,
    ) -> Result<Model, String> {
        let camera = spec.validate().map_err(|e| e.to_string())?;
        let eca = match previous {
            Some(p) if only_position_differs(&p.spec, spec) => {
                let pos = spec.main_lens.as_ref().map_or(0.0, |m| m.position);
                p.eca
                    .with_main_lens_position(pos)
                    .map_err(|e| e.to_string())?
            }
            // The layout table: the animation and the sweeps move the lens
            // of this ECA without pairing again.
            _ => Eca::new(&camera).sweep_base(),
        };
        let small = eca.len() <= MAX_CACHED_CAMERAS;
        let cameras: Vec<VirtualCamera> = if small {
            eca.cameras().collect()
        } else {
            Vec::new()
        };
        let field = small.then(|| Field::new(&eca));
        // Cheap (the per-type section terms); its cameras are computed on
        // demand by the views.
        let (lattice, lattice_error) = match camera.lattice().map(|_| LatticeEca::new(&camera)) {
            Some(Ok(l)) => (Some(std::sync::Arc::new(l)), None),
            Some(Err(e)) => (None, Some(e.to_string())),
            None => (None, None),
        };
        Ok(Model {
            lattice,
            lattice_error,
            section: None,
            spec: spec.clone(),
            planes: eca.planes(),
            dof: eca.depth_of_field(),
            eca,
            cameras,
            field,
            generation,
        })
    }

    /// The model of `section` of the two-dimensional ECA: its cameras in
    /// their views along the section's axis, the sensor and the array
    /// along that axis, lens type 0's planes (the section's other types
    /// have their own; the cameras show them), and no field (the 3D view
    /// counts who sees a point). `None` without a two-dimensional ECA.
    /// `previous`: the last section model, whose sensor side (its lenses'
    /// paired pixels) is reused when it is the same section and the core
    /// finds the same pairing.
    pub fn section(&self, section: Section, previous: Option<&Model>) -> Option<Model> {
        let lattice = self.lattice.as_ref()?;
        let axis = lattice.section_axis(section);
        // The previous layout while it holds this ECA's sensor side (the
        // pairing can follow the main lens, as the micro-image centres'
        // does).
        let layout = match previous.and_then(|m| m.section.as_ref()) {
            Some(si) if si.section == section && lattice.layout_fits(&si.layout) => {
                si.layout.clone()
            }
            _ => lattice.section_layout(section),
        };
        let cams = lattice.section_cameras(&layout);
        // The sensor and the lenses along the section's direction, as the
        // core projects them; the layout draws them as a section camera's
        // (a cut's direction is named in the read-out, not drawn).
        let g = lattice.section_grids(section);
        let mut spec = self.spec.clone();
        spec.sensor.pixel_pitch = g.pixel_pitch;
        spec.sensor.pixels = i64::from(g.pixels);
        spec.mla.lenses = i64::from(g.lenses);
        spec.mla.pitch = g.lens_pitch;
        spec.mla.shift = g.centre;
        Some(Model {
            spec,
            eca: self.eca.clone(),
            cameras: cams.iter().map(|c| c.view).collect(),
            field: None,
            planes: lattice.planes(0).unwrap_or(self.planes),
            // The depth of field along the section's direction (of lens
            // type 0).
            dof: cams
                .iter()
                .find(|c| c.camera.lens_type == 0)
                .map_or(self.dof, |c| c.view.depth_of_field),
            generation: self.generation,
            lattice: None,
            lattice_error: None,
            section: Some(SectionInfo {
                section,
                axis,
                direction: g.direction,
                indices: cams.iter().map(|c| c.camera.index).collect(),
                types: cams.iter().map(|c| c.camera.lens_type).collect(),
                type_count: lattice.types().len(),
                layout,
                source: lattice.clone(),
                cameras: cams,
            }),
        })
    }

    /// Number of virtual cameras.
    pub fn len(&self) -> usize {
        match self.section {
            Some(_) => self.cameras.len(),
            None => self.eca.len(),
        }
    }

    /// Whether there are no cameras (never for a valid design; a section
    /// past the array has none).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Camera `i` (cached, or computed on demand for huge arrays).
    pub fn camera(&self, i: usize) -> Option<VirtualCamera> {
        match self.cameras.get(i) {
            Some(c) => Some(*c),
            None if self.cameras.is_empty() && self.section.is_none() => self.eca.camera(i),
            None => None,
        }
    }

    /// The first and last element `(lens, pixel)` of camera `i`, in O(1)
    /// (a camera may own up to 2³⁰ elements); `None` in a section (its
    /// cameras' elements are in two dimensions).
    pub fn element_range(&self, i: usize) -> Option<((u32, u32), (u32, u32))> {
        if self.section.is_some() {
            return None;
        }
        let c = self.camera(i)?;
        let k0 = c.sensor.first_element;
        let k1 = k0.checked_add(c.sensor.pixels.checked_sub(1)?)?;
        match c.aperture {
            CameraAperture::MicroLens(t) => Some(((t, k0), (t, k1))),
            CameraAperture::PixelOffset(j) => {
                let m = self.pixels_per_lens();
                let v = |k: u32| u32::try_from(m * k as i64 + j).ok();
                Some(((k0, v(k0)?), (k1, v(k1)?)))
            }
        }
    }

    /// Pixels per micro-lens pitch, rounded (the afocal grouping grid).
    pub fn pixels_per_lens(&self) -> i64 {
        let r = self.spec.mla.pitch / self.spec.sensor.pixel_pitch;
        if r.is_finite() {
            (r.round() as i64).max(1)
        } else {
            1
        }
    }

    /// `H_z`, if there is a main lens.
    pub fn main_lens_position(&self) -> Option<f64> {
        self.spec.main_lens.as_ref().map(|m| m.position)
    }

    /// z of the main lens' front principal plane (`H_z + L_H`), or 0.
    pub fn front_principal_plane(&self) -> f64 {
        self.eca
            .camera_spec()
            .main_lens()
            .map_or(0.0, |m| m.position + m.principal_plane_separation)
    }
}

/// Up to `max` camera indices of `0..n`, evenly spaced, both ends included,
/// plus `extra` (the selected camera) when given; sorted, unique.
pub fn sample_indices(n: usize, max: usize, extra: Option<usize>) -> Vec<usize> {
    let mut v: Vec<usize> = if n == 0 {
        Vec::new()
    } else if n <= max.max(2) {
        (0..n).collect()
    } else {
        let k = max.max(2);
        (0..k)
            .map(|i| ((i as f64) * (n - 1) as f64 / (k - 1) as f64).round() as usize)
            .collect()
    };
    if let Some(e) = extra.filter(|&e| e < n) {
        v.push(e);
    }
    v.sort_unstable();
    v.dedup();
    v
}

/// One drawable phase-space cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellRec {
    /// Camera the cell belongs to.
    pub camera: u32,
    /// Position of the element inside its camera (for alternating shades).
    pub element: u32,
    /// Corners `(u mm, s)` in order around the parallelogram.
    pub corners: [(f64, f64); 4],
}

/// The phase space at one evaluation plane.
#[derive(Clone, Debug, Default)]
pub struct CellSet {
    /// Every cell (or one outline per camera when `per_camera`).
    pub cells: Vec<CellRec>,
    /// The union of each camera's cells, one per camera (sampled beyond
    /// [`MAX_CELLS`] cameras).
    pub outlines: Vec<CellRec>,
    /// Whether `cells` holds the per-camera outlines only.
    pub per_camera: bool,
    /// Bounding box `(u_min, u_max, s_min, s_max)` of all cells.
    pub bbox: (f64, f64, f64, f64),
    /// Cameras skipped by sampling (0 unless huge).
    pub camera_stride: usize,
    /// One element in this many is drawn (a cut beyond [`MAX_CUT_CELLS`]
    /// elements; 1 otherwise).
    pub element_stride: usize,
}

/// Most cells a cut's phase space draws one by one (beyond, every k-th
/// element of each camera, with its outline).
pub const MAX_CUT_CELLS: usize = 12_000;

pub(crate) fn outline_of(
    first: &TwoApertureElement,
    last: &TwoApertureElement,
) -> TwoApertureElement {
    TwoApertureElement {
        lens: first.lens,
        pixel: first.pixel,
        dmu_centre: first.dmu_centre,
        dmu_edges: [first.dmu_edges[0], last.dmu_edges[1]],
        pixel_centre: first.pixel_centre,
        pixel_edges: [first.pixel_edges[0], last.pixel_edges[1]],
    }
}

pub(crate) fn finite_corners(c: &Cell) -> bool {
    c.corners
        .iter()
        .all(|(u, s)| u.is_finite() && s.is_finite())
}

impl CellSet {
    /// An empty set to fill with [`CellSet::add_cell`] and
    /// [`CellSet::add_outline`], then [`CellSet::finish`].
    pub(crate) fn empty(per_camera: bool, camera_stride: usize) -> CellSet {
        CellSet {
            per_camera,
            camera_stride,
            element_stride: 1,
            bbox: (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            ..CellSet::default()
        }
    }

    /// Widens the bounding box to `corners`.
    pub(crate) fn grow(&mut self, corners: &[(f64, f64); 4]) {
        for &(u, s) in corners {
            self.bbox.0 = self.bbox.0.min(u);
            self.bbox.1 = self.bbox.1.max(u);
            self.bbox.2 = self.bbox.2.min(s);
            self.bbox.3 = self.bbox.3.max(s);
        }
    }

    /// Adds the cell of element `element` of camera `camera` at `z_e`
    /// (skipped when a corner is not finite) and returns its corners.
    pub(crate) fn add_cell(
        &mut self,
        camera: usize,
        element: usize,
        e: &TwoApertureElement,
        z_e: f64,
    ) -> Option<[(f64, f64); 4]> {
        let c = cell(e, z_e).filter(finite_corners)?;
        self.cells.push(CellRec {
            camera: camera as u32,
            element: element as u32,
            corners: c.corners,
        });
        Some(c.corners)
    }

    /// Adds camera `camera`'s outline (the union of its elements `first`
    /// to `last`) at `z_e`, which the bounding box covers.
    pub(crate) fn add_outline(
        &mut self,
        camera: usize,
        first: &TwoApertureElement,
        last: &TwoApertureElement,
        z_e: f64,
    ) {
        if let Some(c) = cell(&outline_of(first, last), z_e).filter(finite_corners) {
            self.grow(&c.corners);
            self.outlines.push(CellRec {
                camera: camera as u32,
                element: 0,
                corners: c.corners,
            });
        }
    }

    /// The finished set: the outlines as the cells when `per_camera`, and
    /// a unit box when nothing finite was added.
    pub(crate) fn finish(mut self) -> CellSet {
        if self.per_camera {
            self.cells = self.outlines.clone();
        }
        if !(self.bbox.0.is_finite() && self.bbox.1.is_finite()) || self.bbox.0 > self.bbox.1 {
            self.bbox = (-1.0, 1.0, -1.0, 1.0);
        }
        self
    }

    /// The cells of `model` at the plane `z_e`.
    pub fn compute(model: &Model, z_e: f64) -> CellSet {
        match &model.section {
            Some(si) if matches!(si.section, Section::Cut(_)) => {
                return CellSet::of_cut(si, z_e);
            }
            Some(_) => return CellSet::of_views(&model.cameras, z_e),
            None => {}
        }
        let eca = &model.eca;
        let n = eca.len();
        let pixels = model.spec.sensor.pixels.max(0) as usize;
        let stride = n.div_ceil(MAX_CELLS).max(1);
        let mut out = CellSet::empty(pixels > MAX_CELLS || stride > 1, stride);
        for i in (0..n).step_by(stride) {
            let Some(((t0, v0), (t1, v1))) = model.element_range(i) else {
                continue;
            };
            if !out.per_camera {
                for (k, (t, v)) in eca.camera_elements(i).enumerate() {
                    out.add_cell(i, k, &eca.element_of(t, v), z_e);
                }
            }
            out.add_outline(i, &eca.element_of(t0, v0), &eca.element_of(t1, v1), z_e);
        }
        out.finish()
    }

    /// The cells of a cut's cameras at the plane `z_e`: each camera's
    /// elements as the core projects them
    /// ([`LatticeEca::section_elements`]); one outline per camera (its
    /// first and last elements' union) beyond [`MAX_CELLS`] elements.
    fn of_cut(si: &SectionInfo, z_e: f64) -> CellSet {
        // Level of detail: a cut's elements overlap (a diagonal's pixels
        // project a fraction of a pixel apart), so beyond the budget the
        // core gives every k-th (and images only those), with each camera's
        // last; the outline spans the first to the last.
        let es = si
            .source
            .section_elements(&si.layout, &si.cameras, MAX_CUT_CELLS);
        let mut out = CellSet::empty(false, 1);
        out.element_stride = es.stride;
        for (i, kept) in es.cameras.iter().enumerate() {
            let (Some(first), Some(last)) = (kept.first(), kept.last()) else {
                continue;
            };
            for (k, e) in kept.iter().enumerate() {
                out.add_cell(i, es.index_of(i, k), e, z_e);
            }
            out.add_outline(i, first, last, z_e);
        }
        out.finish()
    }

    /// The cells of the cameras `views` (a section's) at the plane `z_e`:
    /// each camera's two-aperture elements from its view
    /// ([`eca_core::elements::camera_elements`]); one outline per camera
    /// beyond [`MAX_CELLS`] elements.
    pub fn of_views(views: &[VirtualCamera], z_e: f64) -> CellSet {
        let total: u64 = views.iter().map(|v| u64::from(v.sensor.pixels)).sum();
        let mut out = CellSet::empty(total > MAX_CELLS as u64, 1);
        for (i, v) in views.iter().enumerate() {
            let mut elements = eca_core::elements::camera_elements(v);
            let Some(first) = elements.next() else {
                continue;
            };
            let mut last = first;
            if !out.per_camera {
                out.add_cell(i, 0, &first, z_e);
            }
            for (k, e) in elements.enumerate() {
                if !out.per_camera {
                    out.add_cell(i, k + 1, &e, z_e);
                }
                last = e;
            }
            out.add_outline(i, &first, &last, z_e);
        }
        out.finish()
    }
}

/// Where the phase space is evaluated, given the choice and the model; an
/// error when the chosen plane is at infinity.
pub fn evaluation_plane(
    model: &Model,
    choice: crate::state::PlaneChoice,
    custom: f64,
) -> Result<f64, String> {
    use crate::state::PlaneChoice;
    let (name, plane) = match choice {
        PlaneChoice::Pw => ("P_W", model.planes.p_w.z),
        PlaneChoice::Qw => ("Q_W", model.planes.q_w.z),
        PlaneChoice::Custom => {
            return if custom.is_finite() {
                Ok(custom)
            } else {
                Err(format!(
                    "evaluation plane z = {custom} is not a finite number"
                ))
            };
        }
    };
    match plane {
        PlaneZ::Finite(z) => Ok(z),
        PlaneZ::Infinity => Err(format!(
            "{name} is at infinity at this main-lens position: choose another plane"
        )),
    }
}

/// One sampled curve; `None` where the value is undefined or infinite (the
/// line breaks there).
pub type Curve = Vec<(f64, Option<f64>)>;

/// Per-camera properties against the main-lens position (Figs. 8–10).
#[derive(Clone, Debug, Default)]
pub struct SweepCurves {
    /// Camera indices the curves are for.
    pub cameras: Vec<usize>,
    /// View direction (deg), one curve per camera.
    pub view_direction: Vec<Curve>,
    /// Angle of view (deg), one curve per camera.
    pub angle_of_view: Vec<Curve>,
    /// Near DOF limit minus the virtual-sensor plane (mm).
    pub dof_near: Curve,
    /// Far DOF limit minus the virtual-sensor plane (mm).
    pub dof_far: Curve,
    /// Positions where the DOF changes status (hyperfocal positions).
    pub hyperfocal: Vec<f64>,
    /// Ranges of `H_z` where the DOF is infinite.
    pub infinite_ranges: Vec<(f64, f64)>,
    /// The main lens' focal length (vertical marker of Figs. 8–9).
    pub focal_length: f64,
}

/// The key a [`SweepCurves`] depends on: the design without its position,
/// the range, the samples and the cameras.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepKey {
    spec: CameraSpec,
    from: f64,
    to: f64,
    samples: usize,
    cameras: Vec<usize>,
}

impl SweepKey {
    /// The key for `model` and these settings.
    pub fn new(model: &Model, from: f64, to: f64, samples: usize, cameras: Vec<usize>) -> SweepKey {
        let mut spec = model.spec.clone();
        if let Some(m) = spec.main_lens.as_mut() {
            m.position = 0.0;
        }
        SweepKey {
            spec,
            from,
            to,
            samples,
            cameras,
        }
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn dof_relative(eca: &Eca) -> (Option<f64>, Option<f64>, DofStatus) {
    let d = eca.depth_of_field();
    let zs = eca.camera(0).and_then(|c| c.sensor.plane.finite());
    let rel = |v: ExtReal| match (v, zs) {
        (ExtReal::Finite(z), Some(s)) => finite(z - s),
        _ => None,
    };
    (rel(d.near), rel(d.far), d.status)
}

impl SweepCurves {
    /// Samples the main-lens range `[from, to]` (reusing the sensor side).
    pub fn compute(model: &Model, key: &SweepKey) -> SweepCurves {
        let mut out = SweepCurves {
            cameras: key.cameras.clone(),
            view_direction: vec![Vec::new(); key.cameras.len()],
            angle_of_view: vec![Vec::new(); key.cameras.len()],
            focal_length: model
                .eca
                .camera_spec()
                .main_lens()
                .map_or(0.0, |m| m.focal_length),
            ..SweepCurves::default()
        };
        let (lo, hi) = (key.from.min(key.to), key.from.max(key.to));
        if model.spec.main_lens.is_none() || !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return out;
        }
        let n = key.samples.clamp(2, 5000);
        let mut prev: Option<(f64, DofStatus)> = None;
        let mut infinite_start: Option<f64> = None;
        for k in 0..n {
            let h = lo + (hi - lo) * k as f64 / (n - 1) as f64;
            let Ok(eca) = model.eca.with_main_lens_position(h) else {
                continue;
            };
            for (j, &i) in key.cameras.iter().enumerate() {
                // The curves show the angles only: nothing else is computed.
                let c =
                    eca.camera_selected(i, Properties::VIEW_DIRECTION | Properties::ANGLE_OF_VIEW);
                out.view_direction[j]
                    .push((h, c.and_then(|c| finite(c.view_direction.to_degrees()))));
                out.angle_of_view[j]
                    .push((h, c.and_then(|c| finite(c.angle_of_view.to_degrees()))));
            }
            let (near, far, status) = dof_relative(&eca);
            out.dof_near.push((h, near));
            out.dof_far.push((h, far));
            if let Some((ph, ps)) = prev
                && ps != status
            {
                out.hyperfocal.push(refine_transition(model, ph, h, ps));
            }
            match (status, infinite_start) {
                (DofStatus::Infinite, None) => infinite_start = Some(h),
                (DofStatus::Infinite, Some(_)) => {}
                (_, Some(s)) => {
                    out.infinite_ranges.push((s, h));
                    infinite_start = None;
                }
                _ => {}
            }
            prev = Some((h, status));
        }
        if let Some(s) = infinite_start {
            out.infinite_ranges.push((s, hi));
        }
        out
    }
}

/// Bisects the main-lens position where the DOF status leaves `status`.
fn refine_transition(model: &Model, mut a: f64, mut b: f64, status: DofStatus) -> f64 {
    for _ in 0..48 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        match model.eca.with_main_lens_position(m) {
            Ok(e) if e.depth_of_field().status == status => a = m,
            _ => b = m,
        }
    }
    0.5 * (a + b)
}

/// Field properties along the optical axis (Figs. 11–12).
#[derive(Clone, Debug, Default)]
pub struct AxisCurves {
    /// Real baseline (mm).
    pub baseline: Curve,
    /// Theoretical baseline (mm).
    pub baseline_theory: Curve,
    /// Real transversal accuracy (mm).
    pub trans: Curve,
    /// Theoretical transversal accuracy (mm).
    pub trans_theory: Curve,
    /// Real longitudinal accuracy (mm).
    pub long: Curve,
    /// Theoretical longitudinal accuracy (mm).
    pub long_theory: Curve,
    /// Cameras seeing each depth.
    pub seeing: Vec<(f64, u32)>,
    /// Theoretical baseline for a point at infinity (horizontal marker).
    pub baseline_at_infinity: Option<f64>,
}

/// The key an [`AxisCurves`] depends on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisKey {
    /// Model generation.
    pub generation: u64,
    /// First depth (mm).
    pub from: f64,
    /// Last depth (mm).
    pub to: f64,
    /// Samples.
    pub samples: usize,
}

fn ext(v: Option<ExtReal>) -> Option<f64> {
    v.and_then(ExtReal::finite)
}

impl AxisCurves {
    /// Samples the axis `z ∈ [from, to]` of `model`.
    pub fn compute(model: &Model, key: &AxisKey) -> AxisCurves {
        match &model.field {
            Some(field) => AxisCurves::from_field(field, key),
            None => AxisCurves::default(),
        }
    }

    /// Samples the axis `z ∈ [from, to]` of any field model (a general
    /// design's too).
    pub fn from_field(field: &Field, key: &AxisKey) -> AxisCurves {
        let mut out = AxisCurves::default();
        let (lo, hi) = (key.from.min(key.to), key.from.max(key.to));
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return out;
        }
        let n = key.samples.clamp(2, 20_000);
        for k in 0..n {
            let z = lo + (hi - lo) * k as f64 / (n - 1) as f64;
            let p = field.query(ObjectPoint::Finite { x: 0.0, z }, Quantities::ALL);
            out.baseline.push((z, ext(p.baseline)));
            out.baseline_theory.push((z, ext(p.baseline_theory)));
            out.trans.push((z, ext(p.trans_accuracy)));
            out.trans_theory.push((z, ext(p.trans_accuracy_theory)));
            out.long.push((z, ext(p.long_accuracy)));
            out.long_theory.push((z, ext(p.long_accuracy_theory)));
            out.seeing.push((z, p.cameras_seeing));
        }
        let inf = field.query(ObjectPoint::AtInfinity { slope: 0.0 }, Quantities::ALL);
        out.baseline_at_infinity = ext(inf.baseline_theory);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(spec: CameraSpec) -> Model {
        Model::build(&spec, None, 1).unwrap()
    }

    #[test]
    fn moving_the_main_lens_reuses_the_sensor_side() {
        let m = model(CameraSpec::table_i_focused());
        let mut s = m.spec.clone();
        s.main_lens.as_mut().unwrap().position = 130.0;
        assert!(only_position_differs(&m.spec, &s));
        let m2 = Model::build(&s, Some(&m), 2).unwrap();
        let fresh = model(s);
        assert_eq!(m2.cameras, fresh.cameras);
    }

    #[test]
    fn invalid_designs_give_the_message() {
        let mut s = CameraSpec::table_i_focused();
        s.mla.pitch = -1.0;
        let e = Model::build(&s, None, 1).unwrap_err();
        assert!(e.starts_with("mla.pitch = -1"), "{e}");
    }

    #[test]
    fn cells_cover_every_element_of_table_i() {
        let m = model(CameraSpec::table_i_focused());
        let z = m.planes.p_w.z.finite().unwrap();
        let cs = CellSet::compute(&m, z);
        assert_eq!(cs.cells.len(), 4095);
        assert_eq!(cs.outlines.len(), 273);
        assert!(!cs.per_camera);
        let a = model(CameraSpec::table_i_afocal());
        let z = a.planes.q_w.z.finite().unwrap();
        let cs = CellSet::compute(&a, z);
        assert_eq!(cs.cells.len(), 4095);
        assert_eq!(cs.outlines.len(), 15);
    }

    #[test]
    fn element_ranges_match_the_elements() {
        for spec in [CameraSpec::table_i_focused(), CameraSpec::table_i_afocal()] {
            let m = model(spec);
            for i in [0, 3, m.len() - 1] {
                let all: Vec<(u32, u32)> = m.eca.camera_elements(i).collect();
                let r = m.element_range(i).unwrap();
                assert_eq!(r, (all[0], all[all.len() - 1]), "camera {i}");
            }
        }
    }

    #[test]
    fn huge_sensors_are_sampled() {
        let mut s = CameraSpec::table_i_focused();
        s.sensor.pixels = 1 << 28;
        s.mla.lenses = 1 << 24;
        let m = model(s);
        assert!(m.cameras.is_empty() && m.field.is_none());
        let cs = CellSet::compute(&m, 500.0);
        assert!(cs.per_camera && cs.cells.len() <= MAX_CELLS + 1);
    }

    #[test]
    fn sweep_finds_the_hyperfocal_positions() {
        let m = model(CameraSpec::table_i_focused());
        let cams = sample_indices(m.len(), 5, None);
        assert_eq!(cams, vec![0, 68, 136, 204, 272]);
        let key = SweepKey::new(&m, 48.0, 200.0, 100, cams);
        let s = SweepCurves::compute(&m, &key);
        assert_eq!(s.view_direction.len(), 5);
        assert_eq!(s.view_direction[0].len(), 100);
        assert!(!s.hyperfocal.is_empty());
        let axis = AxisCurves::compute(
            &m,
            &AxisKey {
                generation: 1,
                from: 101.0,
                to: 1000.0,
                samples: 50,
            },
        );
        assert_eq!(axis.baseline.len(), 50);
        assert!(axis.baseline.iter().any(|(_, b)| b.is_some()));
    }
}
