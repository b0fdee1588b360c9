//! The ECA of a two-dimensional micro-lens camera: a hexagonal, rotated or
//! multi-focus lattice over a 2D sensor (docs/model.md, "Two-dimensional
//! cameras").
//!
//! The main lens is rotationally symmetric, so the first-order imaging of
//! a point `(x, y, z)` acts on `(x, z)` and `(y, z)` through the same
//! matrices: every 2D camera is a pair of section cameras (its x and y
//! views, [`LatticeCamera::x`] and [`LatticeCamera::y`]) on common planes,
//! each computed by the compensated closed forms of the section model with
//! the lens's own centre and pixel block.
//!
//! * **Per lens** (focused cameras, and afocal cameras asking for the
//!   P_W-centred ECA or having several lens types): one camera per lens with
//!   paired pixels. Its virtual sensor is the image of the paired pixels:
//!   their bounding box per axis, and the solid angle of their union.
//! * **Sub-aperture** (afocal, one lens type, the Q_W-centred ECA under the
//!   straight-behind rule): one camera per pixel offset `(u, v)` from the
//!   pixel under each lens centre. Where the lattice makes that offset
//!   differ from lens to lens (hexagonal, rotated, non-integer pixels per
//!   lens) the element offsets are grouped by nearest offset, as a
//!   light-field decoder does; [`LatticeEca::spread`] reports how far the
//!   grouped elements' centres and view directions are from the camera's,
//!   and [`LatticeEca::existence`] says whether the grouping is exact.
//!
//! ```
//! use eca_core::model::{AnyEca, Description, ElementBudget};
//! use eca_core::CameraSpec;
//! use eca_core::options::LatticeKind;
//! let mut spec = CameraSpec::table_i_focused();
//! spec.sensor.pixels_y = Some(1365);
//! spec.mla.lenses_y = Some(105);
//! spec.mla.lattice = LatticeKind::Hexagonal;
//! let eca = Description::MicroLens(spec).validate()?.build(ElementBudget::DEFAULT)?;
//! let AnyEca::Lattice(lattice) = &eca else { unreachable!() };
//! let cam = lattice.camera(lattice.len() / 2).expect("a central lens");
//! assert!(cam.solid_angle > 0.0);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use alloc::vec::Vec;

use crate::eca::EcaKind;
use crate::eca::closed_form::Terms;
use crate::existence::Existence;
use crate::float::Float;
use crate::homogeneous::{ExtReal, PlaneZ, Position};
use crate::lattice::{Lattice, LensId, LensTypes};
use crate::numeric::Dd;
use alloc::vec;
use core::ops::{Add, Div, Mul, Sub};

use crate::PlaneReport;
use crate::options::{AfocalCentre, Pairing};
use crate::properties::{DepthOfField, VirtualCamera};
use crate::spec::{Camera, MainLens, SpecError};

/// How the cameras of a lattice ECA are formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LatticeMode {
    /// One camera per micro-lens.
    PerLens,
    /// One camera per pixel offset within the micro-images.
    SubAperture,
}

/// A line of a two-dimensional ECA's cameras, seen along one direction of
/// the sensor plane: the section the layout and phase-space views draw. Per
/// lens, a lattice row `Row(j)` (the lenses `(i, j)`, along the rows' axis)
/// or a column `Column(i)` (the lenses `(i, j)` across the rows); for
/// sub-aperture cameras, a row `Row(v)` of pixel offsets `(u, v)` (along x)
/// or a column `Column(u)` (along y). A [`Cut`] is a straight line of the
/// lattice in any lattice direction. Each camera of the section is seen in
/// its view along the section's direction
/// ([`LatticeEca::section_direction`]): the projection of the camera onto
/// that direction, which the rotationally symmetric paraxial optics make
/// exact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Section {
    /// A row: lens row `j`, or offset row `v`.
    Row(i64),
    /// A column: lens column `i`, or offset column `u`.
    Column(i64),
    /// A straight line of lenses (or offsets) in a lattice direction.
    Cut(Cut),
}

impl Section {
    /// `row J`, `column I` or `cut [M, N] through (I, J)`.
    pub fn label(self) -> alloc::string::String {
        match self {
            Section::Row(j) => alloc::format!("row {j}"),
            Section::Column(i) => alloc::format!("column {i}"),
            Section::Cut(c) => alloc::format!(
                "cut [{}, {}] through ({}, {})",
                c.step.0,
                c.step.1,
                c.through.0,
                c.through.1
            ),
        }
    }
}

/// A straight line through the lattice: per lens, the lenses whose lattice
/// coordinates ([`Lattice::lattice_coordinates`]) are those of lens
/// `through = (i, j)` plus `k (m, n)` for every integer `k`, the step
/// `(m, n)` being the lattice vector `m a₁ + n a₂`
/// ([`Lattice::lattice_vector`]); for sub-aperture cameras, the pixel
/// offsets `through + k (m, n)`. `[1, 0]` is a row; `[0, 1]` a column of a
/// rectangular lattice, and the 60° line of a hexagonal one; `[1, 1]` a
/// diagonal. The step is kept reduced (its two integers coprime, the first
/// non-zero one positive), so one line has one `Cut` for each lens on it.
///
/// ```
/// use eca_core::lattice_eca::Cut;
/// let c = Cut::new((10, 20), (-2, -2))?;
/// assert_eq!(c.step(), (1, 1));
/// assert!(Cut::new((0, 0), (0, 0)).is_err());
/// # Ok::<(), eca_core::SpecError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "CutParts", into = "CutParts"))]
pub struct Cut {
    through: (i64, i64),
    step: (i64, i64),
}

/// A [`Cut`] as stored: read back through [`Cut::new`], so that a stored
/// cut is checked and reduced as a new one is.
#[cfg(feature = "serde")]
#[derive(Clone, Copy, serde::Serialize, serde::Deserialize)]
struct CutParts {
    through: (i64, i64),
    step: (i64, i64),
}

#[cfg(feature = "serde")]
impl TryFrom<CutParts> for Cut {
    type Error = SpecError;
    fn try_from(p: CutParts) -> Result<Cut, SpecError> {
        Cut::new(p.through, p.step)
    }
}

#[cfg(feature = "serde")]
impl From<Cut> for CutParts {
    fn from(c: Cut) -> CutParts {
        CutParts {
            through: c.through,
            step: c.step,
        }
    }
}

/// The largest step component and the largest `|through|` component a
/// [`Cut`] takes (larger lines hold at most one lens of any array).
const MAX_CUT_STEP: i64 = 1 << 20;
const MAX_CUT_THROUGH: i64 = 1 << 32;

impl Cut {
    /// The line through `through` with step `step`, reduced. Errors name
    /// the parameter: a step of `(0, 0)` or with a component beyond
    /// ±2²⁰, or a point beyond ±2³².
    pub fn new(through: (i64, i64), step: (i64, i64)) -> Result<Cut, SpecError> {
        let (m, n) = step;
        let (am, an) = (m.unsigned_abs(), n.unsigned_abs());
        let big = MAX_CUT_STEP as u64;
        if (am, an) == (0, 0) || am > big || an > big {
            return Err(SpecError::OutOfRange {
                parameter: "section.step",
                value: am.max(an) as f64,
                allowed: "two integers, not both 0, each within ±1048576",
            });
        }
        let (at, bt) = (through.0.unsigned_abs(), through.1.unsigned_abs());
        if at.max(bt) > MAX_CUT_THROUGH as u64 {
            return Err(SpecError::OutOfRange {
                parameter: "section.through",
                value: at.max(bt) as f64,
                allowed: "two integers within ±4294967296",
            });
        }
        let g = gcd(m.unsigned_abs(), n.unsigned_abs()) as i64;
        let sign = if m < 0 || (m == 0 && n < 0) { -1 } else { 1 };
        Ok(Cut {
            through,
            step: (sign * m / g, sign * n / g),
        })
    }
    /// The lens `(i, j)` (or offset `(u, v)`) the line goes through.
    pub fn through(&self) -> (i64, i64) {
        self.through
    }
    /// The reduced step `(m, n)`.
    pub fn step(&self) -> (i64, i64) {
        self.step
    }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The integers `k` with `x0 + k m` in `[lo, hi]`, as an inclusive range;
/// `None` when there is none (every `k` when `m = 0` and `x0` is in it).
fn k_range(x0: i64, m: i64, lo: i64, hi: i64) -> Option<(i64, i64)> {
    if m == 0 {
        return (lo..=hi).contains(&x0).then_some((i64::MIN, i64::MAX));
    }
    if m < 0 {
        return k_range(-x0, -m, -hi, -lo);
    }
    let k0 = -((x0 - lo).div_euclid(m));
    let k1 = (hi - x0).div_euclid(m);
    (k0 <= k1).then_some((k0, k1))
}

/// The intersection of two ranges of [`k_range`].
fn both(a: Option<(i64, i64)>, b: Option<(i64, i64)>) -> Option<(i64, i64)> {
    let ((a0, a1), (b0, b1)) = (a?, b?);
    let (k0, k1) = (a0.max(b0), a1.min(b1));
    (k0 <= k1).then_some((k0, k1))
}

/// How many projected pixels a sensor projection of `span` of them is
/// drawn with: the nearest count, at least one.
fn projected_pixels_of(span: f64) -> u32 {
    ((span + 0.5).floor_() as u32).max(1)
}

/// `d` scaled to unit length; exactly an axis's unit vector when `d` lies
/// on that axis.
fn unit(d: (f64, f64)) -> (f64, f64) {
    if d.1 == 0.0 {
        return (if d.0 < 0.0 { -1.0 } else { 1.0 }, 0.0);
    }
    if d.0 == 0.0 {
        return (0.0, if d.1 < 0.0 { -1.0 } else { 1.0 });
    }
    let n = (d.0 * d.0 + d.1 * d.1).sqrt_();
    (d.0 / n, d.1 / n)
}

/// A camera of a section ([`LatticeEca::section_cameras`]): the
/// two-dimensional camera and its view along the section's direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionCamera {
    /// The camera of the two-dimensional ECA.
    pub camera: LatticeCamera,
    /// Its view along the section's direction: its x or y view for a row or
    /// column, the projection onto the cut's direction for a [`Cut`].
    pub view: VirtualCamera,
    /// Its slot in the section's layout.
    slot: u32,
}

/// The two-aperture elements of section cameras
/// ([`LatticeEca::section_elements`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SectionElements {
    /// Per camera, the kept elements: every `stride`-th and the last.
    pub cameras: Vec<Vec<crate::elements::TwoApertureElement>>,
    /// Per camera, how many elements it has in all.
    pub counts: Vec<usize>,
    /// The stride the budget asked for (1: every element).
    pub stride: usize,
}

impl SectionElements {
    /// The index, among all of its camera's elements, of the `k`-th kept
    /// element of camera `camera`.
    pub fn index_of(&self, camera: usize, k: usize) -> usize {
        let n = self.counts[camera];
        if k + 1 == self.cameras[camera].len() {
            n.saturating_sub(1)
        } else {
            k * self.stride
        }
    }
}

/// The grids a section's layout shows along its direction
/// ([`LatticeEca::section_grids`]): the sensor's pixels and the lenses, as
/// a one-dimensional camera's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionGrids {
    /// The unit direction the section is seen along (sensor axes).
    pub direction: (f64, f64),
    /// The width of a pixel's projection onto the direction (mm).
    pub pixel_pitch: f64,
    /// How many such widths the sensor's projection spans.
    pub pixels: u32,
    /// The lenses along the direction: per lens, those of the section's
    /// line (their number and centre spacing); sub-aperture, the lens
    /// spacing across the whole array.
    pub lenses: u32,
    /// Their spacing (mm).
    pub lens_pitch: f64,
    /// Where the middle of those lenses projects onto the direction (mm).
    pub centre: f64,
}

/// The sensor side of a [`Section`] ([`LatticeEca::section_layout`]): which
/// lenses and pixels (per lens) or offsets (sub-aperture) it holds, kept
/// while only the main lens moves.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionLayout {
    section: Section,
    mode: LatticeMode,
    /// The pairing lattice it was made with (checked on reuse).
    pairing: Lattice,
    /// Per camera slot, in order along the section.
    slots: Vec<Slot>,
}

/// A camera slot of a [`SectionLayout`].
#[derive(Clone, Debug, PartialEq)]
struct Slot {
    /// The camera's index.
    index: u64,
    /// Per lens, its place along the section's line (from the line's first
    /// lens in the array); sub-aperture, the offset's coordinate along it.
    along: i64,
    /// Per lens, the lens and its paired rows.
    lens: Option<PairedLens>,
    /// A cut per lens: its paired pixels' distinct projections onto the
    /// cut's direction (projected pixels, increasing), each with the linear
    /// index of the first pixel there.
    projected: Vec<(Dd, u32)>,
}

/// A lens and its paired pixels: `(row, first column, last column)` per
/// sensor row, in increasing rows.
type PairedLens = (LensId, Vec<(i64, i64, i64)>);

impl SectionLayout {
    /// The section.
    pub fn section(&self) -> Section {
        self.section
    }
}

/// The section terms of one lens type.
#[derive(Clone, Debug)]
struct TypeTerms {
    x: Terms,
    y: Terms,
    dof_x: DepthOfField,
    dof_y: DepthOfField,
    /// Whether the y section is the stricter (larger aperture/pixel ratio).
    y_stricter: bool,
    planes: PlaneReport,
    /// Aperture and pixel widths in object space for the blur ratio.
    aperture: f64,
    pixel: f64,
    focal_length: f64,
}

/// The terms along a cut's direction ([`LatticeEca::cut_terms`]).
struct CutTerms {
    /// The unit direction.
    u: (f64, f64),
    /// A pixel's steps in projected pixels.
    steps: CutSteps,
    /// Half the exact projected pixel width in units of `w` (the cut's
    /// pixels are projected squares, not pixels of the rounded width).
    half: Dd,
    /// Half the sensor's projection, in projected pixels.
    half_sensor: f64,
    /// The lens spacing projected (mm).
    spacing: f64,
    /// Per lens type: the terms and the depth of field along the direction.
    types: Vec<(Terms, DepthOfField)>,
}

/// A pixel's steps along a unit direction `u`: `(u_x d_x / w, u_y d_y / w)`
/// in projected pixels of width `w = |u_x| d_x + |u_y| d_y`, in
/// double-double.
struct CutSteps {
    u: (f64, f64),
    k: (Dd, Dd),
}

/// A camera view's aperture as an element's edges and centre.
struct ViewAperture {
    lens: u32,
    centre: crate::homogeneous::HPoint,
    edges: [crate::homogeneous::HPoint; 2],
}

fn on_plane(plane: PlaneZ, u: f64) -> crate::homogeneous::HPoint {
    use crate::homogeneous::HPoint;
    match plane {
        PlaneZ::Finite(z) => HPoint::from_cartesian(u, z),
        PlaneZ::Infinity => HPoint::direction(u, 1.0),
    }
}

fn view_aperture(v: &VirtualCamera) -> ViewAperture {
    let half = 0.5 * v.aperture_pitch;
    let (c, plane) = (v.centre.on_plane(), v.centre.plane());
    ViewAperture {
        lens: match v.aperture {
            crate::properties::CameraAperture::MicroLens(t) => t,
            crate::properties::CameraAperture::PixelOffset(_) => u32::MAX,
        },
        centre: on_plane(plane, c),
        edges: [on_plane(plane, c - half), on_plane(plane, c + half)],
    }
}

/// The ECA of a two-dimensional lattice camera.
#[derive(Clone, Debug)]
pub struct LatticeEca {
    camera: Camera,
    main: MainLens,
    /// The lattice the pixels are paired by (the micro-lens lattice, or the
    /// lattice of micro-image centres).
    pairing: Lattice,
    lattice: Lattice,
    types: LensTypes,
    terms: Vec<TypeTerms>,
    mode: LatticeMode,
    /// Sub-aperture: the offset range `|u| ≤ ru`, `|v| ≤ rv`, the reference
    /// lens and its residual (lens centre − anchor pixel centre, mm).
    ru: i64,
    rv: i64,
    reference: LensId,
    residual: (Dd, Dd),
    /// Sub-aperture cameras grouped by offset from the micro-image centres
    /// (micro-image-centre pairing): the exit pupil's distance in front of
    /// the lens plane (mm). `None`: offsets from the lens centres.
    exit_pupil: Option<f64>,
    /// The paired array's lens-plane extent per axis (mm).
    extent: [(f64, f64); 2],
}

/// Ranges of lens indices `(i0, i1), (j0, j1)`, inclusive.
type LensWindow = ((i64, i64), (i64, i64));

/// One camera of a lattice ECA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeCamera {
    /// Index in the ECA (per lens: the lens index `j·n_along + i`;
    /// sub-aperture: the offset index).
    pub index: u64,
    /// The lens (per lens).
    pub lens: Option<LensId>,
    /// The pixel offset `(u, v)` (sub-aperture).
    pub offset: Option<(i64, i64)>,
    /// The lens type (0 for single-type arrays).
    pub lens_type: u8,
    /// The x view: centre x, virtual sensor along x, view direction and
    /// angle of view in the xz plane.
    pub x: VirtualCamera,
    /// The y view (the same in the yz plane).
    pub y: VirtualCamera,
    /// Paired pixels (per lens) or lenses in the array's extent
    /// (sub-aperture).
    pub pixels: u64,
    /// Solid angle of the field of view (sr): the virtual sensor's paired
    /// pixels (per lens) or the array's extent (sub-aperture) seen from
    /// the centre; 0 for a centre at infinity.
    pub solid_angle: f64,
    /// The depth of field (the stricter of the two sections: in focus where
    /// the blur is within a virtual pixel along both axes).
    pub depth_of_field: DepthOfField,
}

impl LatticeCamera {
    /// The view along `axis` (0: [`LatticeCamera::x`], else
    /// [`LatticeCamera::y`]).
    pub fn view(&self, axis: usize) -> &VirtualCamera {
        if axis == 0 { &self.x } else { &self.y }
    }
    /// Unit view direction `(x, y, z)` from the two view angles.
    pub fn direction(&self) -> [f64; 3] {
        let (tx, ty) = (self.x.view_direction.tan_(), self.y.view_direction.tan_());
        let n = (tx * tx + ty * ty + 1.0).sqrt_();
        [tx / n, ty / n, 1.0 / n]
    }
    /// Angle of the view direction from the optical axis (rad).
    pub fn angle_from_axis(&self) -> f64 {
        let (tx, ty) = (self.x.view_direction.tan_(), self.y.view_direction.tan_());
        (tx * tx + ty * ty).sqrt_().atan_()
    }
    /// The centre `(x, y)` on its plane (mm), or the direction slopes
    /// `(dx/dz, dy/dz)` when the plane is at infinity, and the plane.
    pub fn centre(&self) -> ((f64, f64), PlaneZ) {
        (
            (self.x.centre.on_plane(), self.y.centre.on_plane()),
            self.x.centre.plane(),
        )
    }
}

/// How far the elements grouped into a sub-aperture camera are from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// Largest element-offset deviation per axis (mm on the sensor).
    pub offset: (f64, f64),
    /// Largest centre deviation per axis (mm on the centre plane).
    pub centre: (f64, f64),
    /// Largest view-direction deviation per axis (rad).
    pub view_direction: (f64, f64),
    /// Whether every element's offset equals its camera's exactly.
    pub exact: bool,
}

/// What a lens type does with a point at depth z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TypeFocus {
    /// The type.
    pub lens_type: u8,
    /// Blur of the point on the type's virtual sensor, in virtual pixels
    /// (≤ 1: in focus).
    pub blur: ExtReal,
    /// Whether `z` is in the type's depth of field.
    pub in_focus: bool,
}

/// The focus of a multi-focus array at depth z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Focus {
    /// The depth (mm).
    pub z: f64,
    /// The lens type with the least blur.
    pub best_type: u8,
    /// Its blur in virtual pixels.
    pub best_blur: ExtReal,
    /// Bit `t` set when type `t` is in focus.
    pub in_focus: u32,
    /// Virtual depth `v = a / B` (Perwass & Wietzke): the main lens' image
    /// of the point at `a` mm in front of the MLA, over the sensor distance
    /// `B = b`; positive in front of the MLA.
    pub virtual_depth: ExtReal,
    /// Effective resolution ratio (linear): `min(1, 1/|v|) / max(1, blur)`.
    pub resolution_ratio: f64,
}

/// Depth from a disparity between two cameras.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthEstimate {
    /// The depth (mm), or infinity.
    pub z: ExtReal,
    /// Its standard uncertainty from the disparity's (mm; infinite where
    /// the depth is).
    pub sigma: f64,
}

fn main_of(c: &Camera) -> Result<MainLens, SpecError> {
    c.main_lens().copied().ok_or(SpecError::Inconsistent {
        parameter: "mla.lattice",
        value: f64::NAN,
        reason: "a two-dimensional lattice needs a [main_lens] section".into(),
    })
}

/// Solid angle of the rectangle `[x0, x1] × [y0, y1]` on the plane at unit
/// distance.
fn rect_solid_angle(x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
    let f = |x: f64, y: f64| (x * y).atan2_((1.0 + x * x + y * y).sqrt_());
    (f(x1, y1) - f(x0, y1) - f(x1, y0) + f(x0, y0)).abs_()
}

/// What the cameras of a lattice ECA see of a point in 3D.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSight {
    /// The cameras whose field of view holds the point, in index order.
    pub cameras: Vec<u64>,
    /// The real baseline: the largest distance between the centres of
    /// those cameras (mm on their plane; `None` for fewer than one, 0 for
    /// one; `PosInfinity` for centres at infinity).
    pub baseline: Option<ExtReal>,
    /// The extent of those centres along x and y (mm).
    pub extent: Option<(f64, f64)>,
}

/// The (real-valued) pixel index along one axis of the projection of the
/// transversal value `x` at depth `z` through a per-lens section view: the
/// pixel `k` covers `[k - 1/2, k + 1/2)`. `None` when a plane is at infinity
/// or the point is on the centre plane.
fn pixel_index(v: &VirtualCamera, x: f64, z: f64) -> Option<f64> {
    let (Position::Finite { x: c, z: zc }, PlaneZ::Finite(zs)) = (v.centre, v.sensor.plane) else {
        return None;
    };
    if z == zc || v.sensor.pixel_pitch == 0.0 {
        return None;
    }
    let q = c + (x - c) * (zs - zc) / (z - zc);
    // The lower edge of the first pixel is the sensor's min for a positive
    // pitch, its max for a negative one.
    let edge = if v.sensor.pixel_pitch > 0.0 {
        v.sensor.min
    } else {
        v.sensor.max
    };
    Some(f64::from(v.sensor.first_element) - 0.5 + (q - edge) / v.sensor.pixel_pitch)
}

/// Whether the section view `v` sees the transversal value `x` at depth
/// `z` (`margin`: widening of the sensor extent, in its units).
fn view_sees(v: &VirtualCamera, x: f64, z: f64, margin: f64) -> bool {
    let (lo, hi) = (v.sensor.min - margin, v.sensor.max + margin);
    let at = match (v.centre, v.sensor.plane) {
        (Position::Finite { x: c, z: zc }, PlaneZ::Finite(zs)) => {
            if z == zc {
                return x == c;
            }
            c + (x - c) * (zs - zc) / (z - zc)
        }
        // Orthographic camera: the line of slope `slope` through the point.
        (Position::AtInfinity { slope }, PlaneZ::Finite(zs)) => x + slope * (zs - z),
        // Sensor at infinity: the direction from the centre to the point.
        (Position::Finite { x: c, z: zc }, PlaneZ::Infinity) => {
            if z == zc {
                return false;
            }
            (x - c) / (z - zc)
        }
        (Position::AtInfinity { .. }, PlaneZ::Infinity) => return false,
    };
    lo <= at && at <= hi
}

/// The largest distance between two of `pts` (convex hull, then pairs).
fn diameter(pts: &mut [(f64, f64)]) -> f64 {
    pts.sort_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(pts.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: alloc::boxed::Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            alloc::boxed::Box::new(pts.iter())
        } else {
            alloc::boxed::Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    if hull.is_empty() {
        hull.extend(pts.first().copied());
    }
    let mut best = 0.0f64;
    for (k, a) in hull.iter().enumerate() {
        for b in &hull[k + 1..] {
            best = best.max(((a.0 - b.0) * (a.0 - b.0) + (a.1 - b.1) * (a.1 - b.1)).sqrt_());
        }
    }
    best
}

impl LatticeEca {
    /// The ECA of `camera`, which must have a lattice
    /// ([`Camera::lattice`]) and a main lens.
    pub fn new(camera: &Camera) -> Result<LatticeEca, SpecError> {
        let (lattice, types) = camera.lattice().ok_or(SpecError::Inconsistent {
            parameter: "mla.lattice",
            value: f64::NAN,
            reason: "the camera has no two-dimensional lattice".into(),
        })?;
        let main = main_of(camera)?;
        let (lattice, types) = (lattice.clone(), types.clone());
        let b = camera.sensor_distance();
        let exit = main.exit_pupil_position.unwrap_or(main.position);
        let mic = camera.pairing() == Pairing::MicroImageCentre;
        let pairing = if mic {
            lattice.scaled((exit + b) / exit)
        } else {
            lattice.clone()
        };
        let sensor = *lattice.sensor();
        let (sx, sy) = lattice.spacing();
        let mut terms = Vec::with_capacity(types.len());
        for t in types.types() {
            let (ax, ay) = match t.aperture_diameter {
                Some(d) => (d, d),
                None => lattice.aperture_widths(),
            };
            let cx = camera.section(
                sensor.pitch.0,
                sensor.pixels.0,
                sx,
                1,
                lattice.offset().0,
                t.focal_length,
            );
            let cy = camera.section(
                sensor.pitch.1,
                sensor.pixels.1,
                sy,
                1,
                lattice.offset().1,
                t.focal_length,
            );
            let x = Terms::new(&cx, &main).with_aperture(ax);
            let y = Terms::new(&cy, &main).with_aperture(ay);
            let kind = if b == t.focal_length {
                EcaKind::AfocalPw
            } else {
                EcaKind::Focused
            };
            let (dof_x, dof_y) = (x.depth_of_field(kind), y.depth_of_field(kind));
            let y_stricter = ay * sensor.pitch.0 > ax * sensor.pitch.1;
            let planes = x.plane_report(&cx);
            let (ap, px) = if y_stricter {
                (y.aperture_width(), y.d_s().abs_())
            } else {
                (x.aperture_width(), x.d_s().abs_())
            };
            terms.push(TypeTerms {
                x,
                y,
                dof_x,
                dof_y,
                y_stricter,
                planes,
                aperture: ap,
                pixel: px,
                focal_length: t.focal_length,
            });
        }
        let afocal = types.len() == 1 && b == types.types()[0].focal_length;
        let mode = if afocal
            && camera.afocal_centre() == AfocalCentre::Qw
            && matches!(
                camera.pairing(),
                Pairing::StraightBehind | Pairing::MicroImageCentre
            ) {
            LatticeMode::SubAperture
        } else {
            LatticeMode::PerLens
        };
        let (na, nr) = lattice.lenses();
        let reference = LensId {
            i: i64::from(na) / 2,
            j: i64::from(nr) / 2,
        };
        let mut eca = LatticeEca {
            camera: camera.clone(),
            main,
            pairing,
            lattice,
            types,
            terms,
            mode,
            ru: 0,
            rv: 0,
            reference,
            residual: (Dd::from_f64(0.0), Dd::from_f64(0.0)),
            exit_pupil: (mic && mode == LatticeMode::SubAperture).then_some(exit),
            extent: [(0.0, 0.0); 2],
        };
        eca.extent = eca.paired_extent();
        if mode == LatticeMode::SubAperture {
            let (wx, wy) = eca.pairing.aperture_widths();
            let cell = eca.pairing.cell_outline();
            let ex = cell.iter().fold(wx * 0.5, |m, v| m.max(v.0.abs_()));
            let ey = cell.iter().fold(wy * 0.5, |m, v| m.max(v.1.abs_()));
            eca.ru = (ex / sensor.pitch.0).floor_() as i64 + 1;
            eca.rv = (ey / sensor.pitch.1).floor_() as i64 + 1;
            eca.residual = eca.residual_of(reference);
        }
        Ok(eca)
    }

    /// The camera description.
    pub fn camera_spec(&self) -> &Camera {
        &self.camera
    }
    /// The micro-lens lattice.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
    /// The lens types.
    pub fn types(&self) -> &LensTypes {
        &self.types
    }
    /// How the cameras are formed.
    pub fn mode(&self) -> LatticeMode {
        self.mode
    }

    /// Calls `f(row, first column, last column)` for each sensor row that
    /// holds pixels paired with lens `id`, in increasing rows (O(rows of its
    /// cell)); nothing for a lens without paired pixels.
    ///
    /// ```
    /// # use eca_core::model::{AnyEca, Description, ElementBudget};
    /// # use eca_core::options::LatticeKind;
    /// let mut spec = eca_core::CameraSpec::table_i_focused();
    /// spec.sensor.pixels_y = Some(1365);
    /// spec.mla.lenses_y = Some(105);
    /// spec.mla.lattice = LatticeKind::Hexagonal;
    /// let eca = Description::MicroLens(spec).validate()?.build(ElementBudget::DEFAULT)?;
    /// let AnyEca::Lattice(l) = &eca else { unreachable!() };
    /// let id = l.lattice().lens(l.len() as u64 / 2).expect("a lens");
    /// let mut n = 0;
    /// l.for_each_paired_row(id, |_, lo, hi| n += hi - lo + 1);
    /// assert_eq!(n as u64, l.paired_block(id).map_or(0, |b| b.2));
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn for_each_paired_row(&self, id: LensId, f: impl FnMut(i64, i64, i64)) {
        self.pairing.for_each_row(id, f);
    }

    /// The bounding box of the pixels paired with lens `id` and their number
    /// ([`Lattice::pixel_block`] of the lattice the pixels are paired by);
    /// `None` when it has none.
    pub fn paired_block(&self, id: LensId) -> Option<crate::lattice::PixelBlock> {
        self.pairing.pixel_block(id)
    }

    /// The main lens' exit pupil as the micro-lenses see it: its `z` (mm
    /// from the MLA; the back principal plane unless
    /// `main_lens.exit_pupil_position` says otherwise) and its diameter
    /// (mm, the main lens' clear aperture).
    pub fn exit_pupil(&self) -> (f64, f64) {
        (
            self.main.exit_pupil_position.unwrap_or(self.main.position),
            self.main.diameter,
        )
    }

    /// The micro-image of lens `id` on the sensor: the projection of the exit
    /// pupil through the lens centre, as its centre `(x, y)` and diameter
    /// (mm). Its centre is `c (E + b) / E` for a lens centre `c`, an exit
    /// pupil at `E` and the sensor at `−b`; its diameter `D b / E`.
    pub fn micro_image(&self, id: LensId) -> ((f64, f64), f64) {
        let (e, d) = self.exit_pupil();
        let b = self.camera.sensor_distance();
        let c = self.lattice.lens_centre(id);
        let k = (e + b) / e;
        ((c.0 * k, c.1 * k), (d * b / e).abs_())
    }

    /// The camera of the pixel `(a, b)`: per lens, the camera of its paired
    /// lens; sub-aperture, the camera of its offset from its lens's anchor
    /// pixel. `None` for an unpaired pixel, one outside the sensor, or (sub-
    /// aperture) an offset that is no camera's: one outside the reference
    /// lens's cell, as [`LatticeEca::camera`] decides.
    pub fn camera_of_pixel(&self, a: u32, b: u32) -> Option<u64> {
        let s = self.lattice.sensor();
        if a >= s.pixels.0 || b >= s.pixels.1 {
            return None;
        }
        let id = self.pairing.lens_of_pixel(a, b)?;
        match self.mode {
            LatticeMode::PerLens => self.lattice.index_of(id),
            LatticeMode::SubAperture => {
                let (a0, b0) = self.anchor(id);
                let (u, v) = (i64::from(a) - a0, i64::from(b) - b0);
                if u.abs() > self.ru || v.abs() > self.rv || !self.offset_exists(u, v) {
                    return None;
                }
                Some(((v + self.rv) * (2 * self.ru + 1) + u + self.ru) as u64)
            }
        }
    }

    /// The pixel offset `(u, v)` of sub-aperture slot `k`, within the range.
    fn offset_of(&self, k: u64) -> Option<(i64, i64)> {
        let w = (2 * self.ru + 1) as u64;
        (k < w * (2 * self.rv + 1) as u64)
            .then(|| ((k % w) as i64 - self.ru, (k / w) as i64 - self.rv))
    }

    /// Whether offset `(u, v)` is a camera: where the reference lens's pixel
    /// at `(u, v)` from its anchor lies in its cell (decided on the ideal
    /// lattice, not per lens).
    fn offset_exists(&self, u: i64, v: i64) -> bool {
        let (a0, b0) = self.anchor(self.reference);
        self.pairing.in_cell(a0 + u, b0 + v, self.reference)
    }

    /// The pixel of sub-aperture camera `index` under lens `id` (its offset
    /// from the lens's anchor pixel); `None` per lens or past the range.
    pub fn pixel_of_offset(&self, index: u64, id: LensId) -> Option<(i64, i64)> {
        if self.mode != LatticeMode::SubAperture {
            return None;
        }
        let (u, v) = self.offset_of(index)?;
        let (a0, b0) = self.anchor(id);
        Some((a0 + u, b0 + v))
    }

    /// Camera slots: lenses (per lens) or offsets in the range
    /// (sub-aperture); a slot without paired pixels has no camera.
    pub fn len(&self) -> usize {
        match self.mode {
            LatticeMode::PerLens => self.lattice.len() as usize,
            LatticeMode::SubAperture => ((2 * self.ru + 1) * (2 * self.rv + 1)) as usize,
        }
    }
    /// Whether there is no slot (never).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The lens-plane extent of the lenses over the sensor, per axis.
    fn paired_extent(&self) -> [(f64, f64); 2] {
        let s = self.lattice.sensor();
        let half = (
            s.pitch.0 * s.pixels.0 as f64 * 0.5,
            s.pitch.1 * s.pixels.1 as f64 * 0.5,
        );
        let (na, nr) = self.lattice.lenses();
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (-f64::INFINITY, -f64::INFINITY),
        );
        for id in [
            LensId { i: 0, j: 0 },
            LensId {
                i: i64::from(na) - 1,
                j: 0,
            },
            LensId {
                i: 0,
                j: i64::from(nr) - 1,
            },
            LensId {
                i: i64::from(na) - 1,
                j: i64::from(nr) - 1,
            },
            LensId {
                i: 0,
                j: (i64::from(nr) - 1).min(1),
            },
            LensId {
                i: i64::from(na) - 1,
                j: (i64::from(nr) - 1).min(1),
            },
        ] {
            let c = self.lattice.lens_centre(id);
            for v in self.lattice.cell_outline() {
                lo = (lo.0.min(c.0 + v.0), lo.1.min(c.1 + v.1));
                hi = (hi.0.max(c.0 + v.0), hi.1.max(c.1 + v.1));
            }
        }
        [
            (lo.0.max(-half.0), hi.0.min(half.0)),
            (lo.1.max(-half.1), hi.1.min(half.1)),
        ]
    }

    /// The lens centre per axis in double-double (exact products where
    /// the lattice is not rotated).
    fn centre_dd(&self, id: LensId) -> (Dd, Dd) {
        let c = self.lattice.lens_centre(id);
        if !self.lattice.is_exact() {
            return (Dd::from_f64(c.0), Dd::from_f64(c.1));
        }
        let [(ox, px, kx), (oy, py, ky)] = self.lattice.exact_axes(id);
        (Dd::prod(px, kx).add_f64(ox), Dd::prod(py, ky).add_f64(oy))
    }

    /// The point the sub-aperture offsets of lens `id` count from, per
    /// axis: its centre (straight-behind), or its micro-image centre, the
    /// projection of the exit-pupil centre through it, `c (E + b) / E`.
    fn micro_image_centre_dd(&self, id: LensId) -> (Dd, Dd) {
        let (cx, cy) = self.centre_dd(id);
        match self.exit_pupil {
            None => (cx, cy),
            Some(e) => {
                let k = Dd::sum(e, self.camera.sensor_distance()).div(Dd::from_f64(e));
                (cx.mul(k), cy.mul(k))
            }
        }
    }

    /// Micro-image centre (the lens centre under straight-behind pairing)
    /// minus the centre of the pixel under it (the pixel whose cell of the
    /// pixel grid holds it), per axis (mm).
    fn residual_of(&self, id: LensId) -> (Dd, Dd) {
        let (a, b) = self.anchor(id);
        let (cx, cy) = self.micro_image_centre_dd(id);
        let s = self.lattice.sensor();
        let qa = a as f64 - (s.pixels.0 as f64 - 1.0) * 0.5;
        let qb = b as f64 - (s.pixels.1 as f64 - 1.0) * 0.5;
        (
            cx.sub(Dd::prod(s.pitch.0, qa)),
            cy.sub(Dd::prod(s.pitch.1, qb)),
        )
    }

    /// The pixel under lens `id`'s micro-image centre (its centre under
    /// straight-behind pairing; ties to the later pixel).
    fn anchor(&self, id: LensId) -> (i64, i64) {
        self.pairing.pixel_under(id)
    }

    /// The axis (0: x, 1: y) along which the cameras of `section` are
    /// seen: a lattice row's axis per lens (`mla.rows`), x for a row of
    /// pixel offsets; the other axis for a column; for a [`Cut`], the axis
    /// nearer its direction ([`LatticeEca::section_direction`]).
    pub fn section_axis(&self, section: Section) -> usize {
        let row_axis = match self.mode {
            LatticeMode::PerLens => match self.lattice.rows() {
                crate::options::RowAxis::X => 0,
                crate::options::RowAxis::Y => 1,
            },
            LatticeMode::SubAperture => 0,
        };
        match section {
            Section::Row(_) => row_axis,
            Section::Column(_) => 1 - row_axis,
            Section::Cut(_) => {
                let u = self.section_direction(section);
                usize::from(u.1.abs_() > u.0.abs_())
            }
        }
    }

    /// The unit direction `(x, y)` the cameras of `section` are seen along:
    /// its axis for a row or a column; for a [`Cut`], its step as a lattice
    /// vector per lens ([`Lattice::lattice_vector`]), or as pixel offsets
    /// (`(m d_x, n d_y)`, the pixel pitches) for sub-aperture cameras.
    /// Exactly `(1, 0)` or `(0, 1)` along an axis.
    ///
    /// ```
    /// use eca_core::lattice_eca::{Cut, Section};
    /// # use eca_core::model::{AnyEca, Description, ElementBudget};
    /// # use eca_core::options::LatticeKind;
    /// let mut spec = eca_core::CameraSpec::table_i_focused();
    /// spec.sensor.pixels_y = Some(1365);
    /// spec.mla.lenses_y = Some(105);
    /// spec.mla.lattice = LatticeKind::Hexagonal;
    /// let eca = Description::MicroLens(spec).validate()?.build(ElementBudget::DEFAULT)?;
    /// let AnyEca::Lattice(l) = &eca else { unreachable!() };
    /// let sixty = Section::Cut(Cut::new((100, 52), (0, 1))?);
    /// let (x, y) = l.section_direction(sixty);
    /// assert!((y.atan2(x).to_degrees() - 60.0).abs() < 1e-9);
    /// assert_eq!(l.section_direction(Section::Row(52)), (1.0, 0.0));
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn section_direction(&self, section: Section) -> (f64, f64) {
        match section {
            Section::Cut(c) => {
                let (m, n) = c.step;
                unit(match self.mode {
                    LatticeMode::PerLens => self.lattice.lattice_vector(m, n),
                    LatticeMode::SubAperture => {
                        let s = self.lattice.sensor();
                        (m as f64 * s.pitch.0, n as f64 * s.pitch.1)
                    }
                })
            }
            _ if self.section_axis(section) == 0 => (1.0, 0.0),
            _ => (0.0, 1.0),
        }
    }

    /// The sections through camera `cam`: its row and its column.
    pub fn sections_of(&self, cam: &LatticeCamera) -> (Section, Section) {
        match (cam.lens, cam.offset) {
            (Some(id), _) => (Section::Row(id.j), Section::Column(id.i)),
            (None, Some((u, v))) => (Section::Row(v), Section::Column(u)),
            (None, None) => (Section::Row(0), Section::Column(0)),
        }
    }

    /// The cut through camera `cam` (its lens, or its offset) with step
    /// `step` ([`Cut::new`]'s errors).
    pub fn cut_through(&self, cam: &LatticeCamera, step: (i64, i64)) -> Result<Section, SpecError> {
        let through = match (cam.lens, cam.offset) {
            (Some(id), _) => (id.i, id.j),
            (None, Some(o)) => o,
            (None, None) => (0, 0),
        };
        Ok(Section::Cut(Cut::new(through, step)?))
    }

    /// The sensor side of `section`: its lenses and their paired pixels
    /// (per lens), or its offsets (sub-aperture), which moving the main
    /// lens keeps. [`LatticeEca::section_cameras`] computes the cameras
    /// from it without pairing again.
    pub fn section_layout(&self, section: Section) -> SectionLayout {
        let steps = matches!(section, Section::Cut(_))
            .then(|| self.cut_steps(self.section_direction(section)));
        let slots = match self.mode {
            LatticeMode::PerLens => self
                .section_lenses(section)
                .into_iter()
                .filter_map(|(id, along)| {
                    let index = self.lattice.index_of(id)?;
                    let mut rows = Vec::new();
                    self.pairing
                        .for_each_row(id, |b, lo, hi| rows.push((b, lo, hi)));
                    let projected = steps
                        .as_ref()
                        .map_or_else(Vec::new, |k| self.projected_pixels(k, &rows));
                    (!rows.is_empty()).then_some(Slot {
                        index,
                        along,
                        lens: Some((id, rows)),
                        projected,
                    })
                })
                .collect(),
            LatticeMode::SubAperture => self
                .section_offsets(section)
                .into_iter()
                .map(|(index, along)| Slot {
                    index,
                    along,
                    lens: None,
                    projected: Vec::new(),
                })
                .collect(),
        };
        SectionLayout {
            section,
            mode: self.mode,
            pairing: self.pairing.clone(),
            slots,
        }
    }

    /// The cameras of the section `layout` holds, from the current main
    /// lens: [`LatticeEca::section`] without the pairing, when `layout` was
    /// made by an ECA with the same sensor side (the same pairing lattice;
    /// else the section is paired again).
    pub fn section_cameras(&self, layout: &SectionLayout) -> Vec<SectionCamera> {
        if !self.layout_fits(layout) {
            return self.section(layout.section);
        }
        self.cameras_of_layout(layout)
    }

    /// The cameras of `layout`, which holds this ECA's sensor side.
    fn cameras_of_layout(&self, layout: &SectionLayout) -> Vec<SectionCamera> {
        let cut = self.cut_terms(layout.section);
        let axis = self.section_axis(layout.section);
        layout
            .slots
            .iter()
            .enumerate()
            .filter_map(|(n, slot)| {
                let camera = match &slot.lens {
                    Some((id, rows)) => self.lens_camera_of_rows(slot.index, *id, rows)?,
                    None => self.offset_camera(slot.index)?,
                };
                let view = match (&cut, &slot.lens) {
                    (None, _) => *camera.view(axis),
                    (Some(ct), Some((id, rows))) => {
                        self.cut_lens_view(ct, &camera, slot.along, *id, rows)?
                    }
                    (Some(ct), None) => self.cut_offset_view(ct, &camera, slot.along)?,
                };
                Some(SectionCamera {
                    camera,
                    view,
                    slot: n as u32,
                })
            })
            .collect()
    }

    /// The camera slots of `section`, in order, without computing its
    /// cameras (a slot may have none: [`LatticeEca::camera`] says).
    pub fn section_slots(&self, section: Section) -> Vec<u64> {
        match self.mode {
            LatticeMode::PerLens => self
                .section_lenses(section)
                .into_iter()
                .filter_map(|(id, _)| self.lattice.index_of(id))
                .collect(),
            LatticeMode::SubAperture => self
                .section_offsets(section)
                .into_iter()
                .map(|(k, _)| k)
                .collect(),
        }
    }

    /// The lenses of `section` whose cells can reach the sensor, in order,
    /// each with its place along the section's line.
    fn section_lenses(&self, section: Section) -> Vec<(LensId, i64)> {
        let ((i0, i1), (j0, j1)) = self.lattice.lens_window();
        match section {
            Section::Row(j) if (j0..=j1).contains(&j) => {
                (i0..=i1).map(|i| (LensId { i, j }, i)).collect()
            }
            Section::Column(i) if (i0..=i1).contains(&i) => {
                (j0..=j1).map(|j| (LensId { i, j }, j)).collect()
            }
            Section::Cut(c) => self
                .cut_line(c)
                .filter(|(id, _)| (i0..=i1).contains(&id.i) && (j0..=j1).contains(&id.j))
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The lenses of cut `c` in the array, in order along it, each with its
    /// place from the first (O(lenses of a row or a column)).
    fn cut_line(&self, c: Cut) -> impl Iterator<Item = (LensId, i64)> + '_ {
        let l = &self.lattice;
        let (na, nr) = l.lenses();
        let (na, nr) = (i64::from(na), i64::from(nr));
        let (a0, b0) = l.lattice_coordinates(l.lens_id(c.through.0, c.through.1));
        let (m, n) = c.step;
        // The rows bound k when the line crosses them; a line along a row
        // is bounded by its lens indices.
        let range = if n != 0 {
            k_range(b0, n, 0, nr - 1)
        } else {
            let i_first = l.lens_at(a0, b0).i;
            both(k_range(i_first, m, 0, na - 1), k_range(b0, 0, 0, nr - 1))
        };
        let (k0, k1) = range.unwrap_or((1, 0));
        let mut first = None;
        (k0..=k1).filter_map(move |k| {
            let id = l.lens_at(a0 + k * m, b0 + k * n);
            if !l.contains(id) {
                return None;
            }
            let f = *first.get_or_insert(k);
            Some((id, k - f))
        })
    }

    /// The offset slots of `section` (sub-aperture), in order, each with
    /// its coordinate along the section (`u` along a row, `v` along a
    /// column, `m u + n v` along a cut `[m, n]`).
    fn section_offsets(&self, section: Section) -> Vec<(u64, i64)> {
        let w = 2 * self.ru + 1;
        let slot = |u: i64, v: i64| ((v + self.rv) * w + (u + self.ru)) as u64;
        match section {
            Section::Row(v) if (-self.rv..=self.rv).contains(&v) => {
                (-self.ru..=self.ru).map(|u| (slot(u, v), u)).collect()
            }
            Section::Column(u) if (-self.ru..=self.ru).contains(&u) => {
                (-self.rv..=self.rv).map(|v| (slot(u, v), v)).collect()
            }
            Section::Cut(c) => {
                let ((u0, v0), (m, n)) = (c.through, c.step);
                match both(
                    k_range(u0, m, -self.ru, self.ru),
                    k_range(v0, n, -self.rv, self.rv),
                ) {
                    Some((k0, k1)) => (k0..=k1)
                        .map(|k| {
                            let (u, v) = (u0 + k * m, v0 + k * n);
                            (slot(u, v), m * u + n * v)
                        })
                        .collect(),
                    None => Vec::new(),
                }
            }
            _ => Vec::new(),
        }
    }

    /// The cameras of `section`, in order along it (increasing `i` or `j`,
    /// `u` or `v`, or along a cut's step); empty past the array. Per lens
    /// only the lenses whose cells reach the sensor are visited
    /// (O(cameras · rows of a cell)).
    ///
    /// ```
    /// use eca_core::lattice_eca::{Cut, Section};
    /// # use eca_core::model::{AnyEca, Description, ElementBudget};
    /// # use eca_core::options::LatticeKind;
    /// let mut spec = eca_core::CameraSpec::table_i_focused();
    /// spec.sensor.pixels_y = Some(1365);
    /// spec.mla.lenses_y = Some(105);
    /// spec.mla.lattice = LatticeKind::Hexagonal;
    /// let eca = Description::MicroLens(spec).validate()?.build(ElementBudget::DEFAULT)?;
    /// let AnyEca::Lattice(l) = &eca else { unreachable!() };
    /// let row = l.section(Section::Row(52));
    /// assert!(row.iter().all(|c| c.camera.lens.unwrap().j == 52));
    /// assert_eq!(l.section_axis(Section::Row(52)), 0); // rows along x
    /// // Each camera is seen in its x view; the main lens inverts the row.
    /// assert!(row.len() > 200);
    /// assert!(row.windows(2).all(|w| w[0].view.centre.on_plane() > w[1].view.centre.on_plane()));
    /// // The 60° line through the same lens: its cameras seen along it.
    /// let cut = l.section(Section::Cut(Cut::new((136, 52), (0, 1))?));
    /// assert!(cut.len() > 50 && cut.len() < 106);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn section(&self, section: Section) -> Vec<SectionCamera> {
        self.cameras_of_layout(&self.section_layout(section))
    }

    /// The grids the layout of `section` shows along its direction: the
    /// sensor's projected pixels, and the lenses (per lens, those on the
    /// section's line; sub-aperture, the whole array's spacing).
    pub fn section_grids(&self, section: Section) -> SectionGrids {
        let u = self.section_direction(section);
        let l = &self.lattice;
        let (pixel_pitch, span) = self.projected_sensor(u);
        let (na, nr) = l.lenses();
        let along = |c: (f64, f64)| u.0 * c.0 + u.1 * c.1;
        let line = match (self.mode, section) {
            (LatticeMode::PerLens, Section::Row(j)) => {
                Some((na, l.pitch(), along(l.lens_centre(l.lens_id(0, j)))))
            }
            (LatticeMode::PerLens, Section::Column(i)) => {
                Some((nr, l.row_pitch(), along(l.lens_centre(l.lens_id(i, 0)))))
            }
            (LatticeMode::PerLens, Section::Cut(c)) => {
                let v = l.lattice_vector(c.step.0, c.step.1);
                let mut line = self.cut_line(c);
                line.next().map(|(first, _)| {
                    let n = 1 + line.count() as u32;
                    (
                        n,
                        (v.0 * v.0 + v.1 * v.1).sqrt_(),
                        along(l.lens_centre(first)),
                    )
                })
            }
            _ => None,
        };
        let (lenses, lens_pitch, centre) = match line {
            Some((n, p, first)) => (n, p, first + 0.5 * (f64::from(n) - 1.0) * p),
            None => {
                let (sx, sy) = l.spacing();
                let p = u.0.abs_() * sx + u.1.abs_() * sy;
                let [(x0, x1), (y0, y1)] = self.extent;
                let width = u.0.abs_() * (x1 - x0) + u.1.abs_() * (y1 - y0);
                let n = if u.1 == 0.0 {
                    na
                } else if u.0 == 0.0 {
                    nr
                } else {
                    ((width / p).floor_() as u32).max(1)
                };
                (n, p, along(l.offset()))
            }
        };
        SectionGrids {
            direction: u,
            pixel_pitch,
            pixels: projected_pixels_of(span),
            lenses,
            lens_pitch,
            centre,
        }
    }

    /// A pixel's projection onto the unit direction `u` (its width `w`,
    /// mm) and the sensor's projection in such widths.
    fn projected_sensor(&self, u: (f64, f64)) -> (f64, f64) {
        let s = self.lattice.sensor();
        let w = u.0.abs_() * s.pitch.0 + u.1.abs_() * s.pitch.1;
        let span = u.0.abs_() * (s.pitch.0 / w) * s.pixels.0 as f64
            + u.1.abs_() * (s.pitch.1 / w) * s.pixels.1 as f64;
        (w, span)
    }

    /// The two-aperture elements of the section cameras `cams` (of
    /// `layout`, [`LatticeEca::section_cameras`]) in their views, within
    /// `budget` elements in all: every `stride`-th element of each camera
    /// and its last, `stride` the least that fits (1 when all do; a level of
    /// detail for a view that cannot show them all; `usize::MAX`: all).
    ///
    /// * a row or a column: [`crate::elements::camera_elements`] of the view;
    /// * a cut, per lens: one element per distinct projection of its paired
    ///   pixels onto the cut's direction, in increasing order, each a
    ///   projected pixel wide, with the lens's projected aperture. Projected,
    ///   the pixels' squares overlap, so the elements do (the phase space of
    ///   a cut is the projection of the four-dimensional one); `pixel` is the
    ///   linear index `b · pixels_x + a` of the first pixel projecting there;
    /// * a cut, sub-aperture: one element spanning the camera's aperture and
    ///   its whole virtual sensor (every lens of the array projects onto the
    ///   cut, at as many distinct places as lenses).
    ///
    /// The projections are the layout's (the sensor side); only their
    /// images follow the main lens, and only the kept ones are imaged.
    pub fn section_elements(
        &self,
        layout: &SectionLayout,
        cams: &[SectionCamera],
        budget: usize,
    ) -> SectionElements {
        use crate::elements::{TwoApertureElement, camera_elements};
        let mut fresh = None;
        let layout = self.layout_of(layout, &mut fresh);
        let ct = self.cut_terms(layout.section);
        let projected = |cam: &SectionCamera| {
            layout
                .slots
                .get(cam.slot as usize)
                .and_then(|s| s.lens.as_ref().map(|(id, _)| (*id, &s.projected)))
        };
        let count = |cam: &SectionCamera| match (&ct, projected(cam)) {
            (None, _) => cam.view.sensor.pixels as usize,
            (Some(_), Some((_, p))) => p.len(),
            (Some(_), None) => 1,
        };
        let counts: Vec<usize> = cams.iter().map(count).collect();
        let total: usize = counts.iter().sum();
        let stride = total.div_ceil(budget.max(1)).max(1);
        // Every stride-th index and the last of `n`.
        let keep = |k: usize, n: usize| k.is_multiple_of(stride) || k + 1 == n;
        let cameras = cams
            .iter()
            .zip(&counts)
            .map(|(cam, &n)| {
                let view = &cam.view;
                let Some(ct) = &ct else {
                    return camera_elements(view)
                        .enumerate()
                        .filter(|&(k, _)| keep(k, n))
                        .map(|(_, e)| e)
                        .collect();
                };
                let aperture = view_aperture(view);
                let on = |u: f64| on_plane(view.sensor.plane, u);
                match projected(cam) {
                    Some((id, projected)) => {
                        let (terms, _) = &ct.types[usize::from(cam.camera.lens_type)];
                        let c_u = self.projected_centre(ct, id);
                        projected
                            .iter()
                            .enumerate()
                            .filter(|&(k, _)| keep(k, n))
                            .map(|(_, &(x, pixel))| TwoApertureElement {
                                lens: aperture.lens,
                                pixel,
                                dmu_centre: aperture.centre,
                                dmu_edges: aperture.edges,
                                pixel_centre: on(terms.lens_image(c_u, x)),
                                pixel_edges: [
                                    on(terms.lens_image(c_u, x.sub(ct.half))),
                                    on(terms.lens_image(c_u, x.add(ct.half))),
                                ],
                            })
                            .collect()
                    }
                    None => {
                        let s = &view.sensor;
                        let (lo, hi) = if s.pixel_pitch >= 0.0 {
                            (s.min, s.max)
                        } else {
                            (s.max, s.min)
                        };
                        vec![TwoApertureElement {
                            lens: s.first_element,
                            pixel: u32::MAX,
                            dmu_centre: on(s.centre),
                            dmu_edges: [on(lo), on(hi)],
                            pixel_centre: aperture.centre,
                            pixel_edges: aperture.edges,
                        }]
                    }
                }
            })
            .collect();
        SectionElements {
            cameras,
            counts,
            stride,
        }
    }

    /// Whether `layout` holds this ECA's sensor side (its pairing lattice):
    /// [`LatticeEca::section_cameras`] then reuses it; else it pairs the
    /// section again, and a front end keeping layouts should make a new one.
    pub fn layout_fits(&self, layout: &SectionLayout) -> bool {
        layout.mode == self.mode && layout.pairing == self.pairing
    }

    /// `layout`, or (made into `fresh`) the section's layout of this ECA's
    /// sensor side when `layout` holds another: `section_cameras` paired the
    /// section again, and a camera's slot is in that layout.
    fn layout_of<'a>(
        &self,
        layout: &'a SectionLayout,
        fresh: &'a mut Option<SectionLayout>,
    ) -> &'a SectionLayout {
        if self.layout_fits(layout) {
            layout
        } else {
            fresh.insert(self.section_layout(layout.section))
        }
    }

    /// The terms of each lens type along the direction of cut `section`
    /// (`None` for a row or a column): the section camera whose pixel is
    /// a pixel's projection onto the direction, whose lens spacing and
    /// aperture are projected the same way, with the array's offset
    /// projected. Along an axis these are the axis's own terms, bit for
    /// bit.
    fn cut_terms(&self, section: Section) -> Option<CutTerms> {
        if !matches!(section, Section::Cut(_)) {
            return None;
        }
        let u = self.section_direction(section);
        let (w, span) = self.projected_sensor(u);
        let s = *self.lattice.sensor();
        let (sx, sy) = self.lattice.spacing();
        let spacing = u.0.abs_() * sx + u.1.abs_() * sy;
        let off = self.lattice.offset();
        let shift = u.0 * off.0 + u.1 * off.1;
        let b = self.camera.sensor_distance();
        let types = self
            .types
            .types()
            .iter()
            .map(|t| {
                let ap = t
                    .aperture_diameter
                    .unwrap_or_else(|| self.lattice.aperture_width_along(u));
                let c = self.camera.section(
                    w,
                    projected_pixels_of(span),
                    spacing,
                    1,
                    shift,
                    t.focal_length,
                );
                let terms = Terms::new(&c, &self.main).with_aperture(ap);
                let kind = match self.mode {
                    LatticeMode::SubAperture => EcaKind::AfocalQw,
                    LatticeMode::PerLens if b == t.focal_length => EcaKind::AfocalPw,
                    LatticeMode::PerLens => EcaKind::Focused,
                };
                let dof = terms.depth_of_field(kind);
                (terms, dof)
            })
            .collect();
        // |u_x| d_x + |u_y| d_y, exact before it is rounded to `w`.
        let half = if u.0 == 0.0 || u.1 == 0.0 {
            Dd::from_f64(0.5)
        } else {
            Dd::prod(u.0.abs_(), s.pitch.0)
                .add(Dd::prod(u.1.abs_(), s.pitch.1))
                .mul_f64(0.5)
                .div(Dd::from_f64(w))
        };
        Some(CutTerms {
            u,
            steps: self.cut_steps(u),
            half,
            half_sensor: 0.5 * span,
            spacing,
            types,
        })
    }

    /// Lens `id`'s centre projected onto the cut's direction (mm, in
    /// double-double: exact along an axis).
    fn projected_centre(&self, ct: &CutTerms, id: LensId) -> Dd {
        let (x, y) = self.centre_dd(id);
        x.mul_f64(ct.u.0) + y.mul_f64(ct.u.1)
    }

    /// A pixel's steps along x and y in projected pixels along the unit
    /// direction `u` ([`CutSteps`]).
    fn cut_steps(&self, u: (f64, f64)) -> CutSteps {
        let s = self.lattice.sensor();
        let w = Dd::from_f64(u.0.abs_() * s.pitch.0 + u.1.abs_() * s.pitch.1);
        CutSteps {
            u,
            k: (
                Dd::prod(u.0, s.pitch.0).div(w),
                Dd::prod(u.1, s.pitch.1).div(w),
            ),
        }
    }

    /// The paired pixels' distinct projections onto the cut's direction,
    /// increasing, each with the linear index of the first pixel there.
    fn projected_pixels(&self, k: &CutSteps, rows: &[(i64, i64, i64)]) -> Vec<(Dd, u32)> {
        let nx = i64::from(self.lattice.sensor().pixels.0);
        let mut out = Vec::new();
        for &(b, lo, hi) in rows {
            for a in lo..=hi {
                let index = u32::try_from(b * nx + a).unwrap_or(u32::MAX);
                out.push((self.projected_pixel(k, a, b), index));
            }
        }
        // Normalised double-doubles order as their (hi, lo) pairs.
        out.sort_by(|a, b| a.0.hi.total_cmp(&b.0.hi).then(a.0.lo.total_cmp(&b.0.lo)));
        // Equal projections (the same `u_x d_x a + u_y d_y b`) come out
        // equal to about 2⁻¹⁰⁴ of their terms; distinct ones of a lens's
        // pixels differ by far more than 2⁻⁸⁰ of them.
        let scale = (k.k.0.hi.abs_() + k.k.1.hi.abs_())
            * (self
                .lattice
                .sensor()
                .pixels
                .0
                .max(self.lattice.sensor().pixels.1) as f64);
        let tol = scale * f64::from_bits(0x3af0_0000_0000_0000); // 2⁻⁸⁰
        out.dedup_by(|a, b| a.0.sub(b.0).to_f64().abs_() <= tol);
        out
    }

    /// Pixel `(a, b)`'s centre projected onto the cut's direction, in
    /// projected pixels from the sensor's centre, in double-double (the
    /// lens's chief rays cancel against it): exactly `±(a − c_x)` along x
    /// and `±(b − c_y)` along y.
    #[inline]
    fn projected_pixel(&self, k: &CutSteps, a: i64, b: i64) -> Dd {
        let s = self.lattice.sensor();
        let (x, y) = (
            a as f64 - (s.pixels.0 as f64 - 1.0) * 0.5,
            b as f64 - (s.pixels.1 as f64 - 1.0) * 0.5,
        );
        let (ux, uy) = k.u;
        if uy == 0.0 {
            return Dd::from_f64(ux * x);
        }
        if ux == 0.0 {
            return Dd::from_f64(uy * y);
        }
        // (u_x d_x x + u_y d_y y) / w, to about 2⁻¹⁰⁴ of each term.
        k.k.0.mul_f64(x).add(k.k.1.mul_f64(y))
    }

    /// The view along a cut of the camera of lens `id`, whose paired pixels
    /// are `rows`: the section camera of the cut's terms with the lens's
    /// projected centre and the extent of its pixels' projections.
    fn cut_lens_view(
        &self,
        ct: &CutTerms,
        cam: &LatticeCamera,
        along: i64,
        id: LensId,
        rows: &[(i64, i64, i64)],
    ) -> Option<VirtualCamera> {
        let less = |a: Dd, b: Dd| a.sub(b).signum_ordering() == core::cmp::Ordering::Less;
        let mut ends: Option<(Dd, Dd)> = None;
        for &(b, a0, a1) in rows {
            for p in [
                self.projected_pixel(&ct.steps, a0, b),
                self.projected_pixel(&ct.steps, a1, b),
            ] {
                ends = Some(match ends {
                    None => (p, p),
                    Some((lo, hi)) => (
                        if less(p, lo) { p } else { lo },
                        if less(hi, p) { p } else { hi },
                    ),
                });
            }
        }
        // Outer edges: half a projected pixel beyond the extreme centres.
        let (lo, hi) = ends?;
        let (lo, hi) = (lo.sub(ct.half), hi.add(ct.half));
        let mid = lo.add(hi).mul_f64(0.5);
        let n = ((hi.sub(lo).to_f64() + 0.5).floor_() as u32).max(1);
        let first = (lo.to_f64() + ct.half_sensor + 0.5).floor_().max(0.0) as u32;
        let (terms, dof) = &ct.types[usize::from(cam.lens_type)];
        let (view, _, _) = terms.lens_camera_dd(
            *dof,
            cam.index as u32,
            u32::try_from(along).ok()?,
            self.projected_centre(ct, id),
            [lo, hi, mid],
            n,
            first,
        );
        Some(view)
    }

    /// The view along a cut of sub-aperture camera `cam`: the offset's
    /// projection, and the array's extent projected.
    fn cut_offset_view(
        &self,
        ct: &CutTerms,
        cam: &LatticeCamera,
        along: i64,
    ) -> Option<VirtualCamera> {
        let (u, v) = cam.offset?;
        let s = *self.lattice.sensor();
        let o = (
            self.residual.0.sub(Dd::prod(s.pitch.0, u as f64)),
            self.residual.1.sub(Dd::prod(s.pitch.1, v as f64)),
        );
        let (ux, uy) = ct.u;
        let o_u = o.0.mul_f64(ux) + o.1.mul_f64(uy);
        let [(x0, x1), (y0, y1)] = self.extent;
        let pick = |w: f64, a: f64, b: f64| if w >= 0.0 { (a, b) } else { (b, a) };
        let ((xl, xh), (yl, yh)) = (pick(ux, x0, x1), pick(uy, y0, y1));
        let (lo, hi) = (ux * xl + uy * yl, ux * xh + uy * yh);
        let n = ((hi - lo) / ct.spacing).floor_().max(1.0) as u32;
        let (terms, dof) = &ct.types[0];
        let (view, _, _) = self.offset_view(terms, *dof, cam.index, along, o_u, lo, hi, n);
        Some(view)
    }

    /// The view of sub-aperture camera `k` along one direction: element
    /// offset `o` (mm), the lenses spanning `[lo, hi]` (mm), `n` of them.
    #[allow(clippy::too_many_arguments)]
    fn offset_view(
        &self,
        terms: &Terms,
        dof: DepthOfField,
        k: u64,
        j: i64,
        o: Dd,
        lo: f64,
        hi: f64,
        n: u32,
    ) -> (VirtualCamera, f64, f64) {
        let span = [
            Dd::from_f64(lo),
            Dd::from_f64(hi),
            Dd::from_f64(0.5 * (lo + hi)),
        ];
        match self.exit_pupil {
            None => terms.offset_camera(dof, k as u32, j, o, span, Dd::diff(hi, lo), n, 0),
            Some(e) => terms.pupil_camera(dof, k as u32, j, o, e, span, Dd::diff(hi, lo), n, 0),
        }
    }

    /// Camera `index`, or `None` for an empty slot (O(rows of a cell)).
    pub fn camera(&self, index: usize) -> Option<LatticeCamera> {
        match self.mode {
            LatticeMode::PerLens => self.lens_camera(index as u64),
            LatticeMode::SubAperture => self.offset_camera(index as u64),
        }
    }

    /// Every camera, in index order (computed one at a time; per lens, only
    /// the lenses whose cells reach the sensor are visited).
    pub fn cameras(&self) -> alloc::boxed::Box<dyn Iterator<Item = LatticeCamera> + '_> {
        match self.mode {
            LatticeMode::PerLens => alloc::boxed::Box::new(
                self.lattice
                    .window_lenses()
                    .filter_map(|k| self.lens_camera(k)),
            ),
            LatticeMode::SubAperture => {
                alloc::boxed::Box::new((0..self.len()).filter_map(|i| self.camera(i)))
            }
        }
    }

    fn lens_camera(&self, k: u64) -> Option<LatticeCamera> {
        let id = self.lattice.lens(k)?;
        let mut rows = Vec::new();
        self.pairing
            .for_each_row(id, |b, lo, hi| rows.push((b, lo, hi)));
        self.lens_camera_of_rows(k, id, &rows)
    }

    /// The camera of lens `id` (index `k`) whose paired pixels are `rows`
    /// (`(row, first column, last column)`, increasing rows): the sensor
    /// side, which moving the main lens keeps.
    fn lens_camera_of_rows(
        &self,
        k: u64,
        id: LensId,
        rows: &[(i64, i64, i64)],
    ) -> Option<LatticeCamera> {
        let s = *self.lattice.sensor();
        let (csx, csy) = (
            (s.pixels.0 as f64 - 1.0) * 0.5,
            (s.pixels.1 as f64 - 1.0) * 0.5,
        );
        let lens_type = self.types.type_of(self.lattice.kind(), id);
        let t = &self.terms[usize::from(lens_type)];
        let (x_t, y_t) = self.centre_dd(id);
        let (mut a_lo, mut a_hi, mut b_lo, mut b_hi, mut n) =
            (i64::MAX, i64::MIN, i64::MAX, 0, 0u64);
        let mut omega = 0.0;
        for &(b, lo, hi) in rows {
            a_lo = a_lo.min(lo);
            a_hi = a_hi.max(hi);
            b_lo = b_lo.min(b);
            b_hi = b;
            n += (hi - lo + 1) as u64;
            let sx0 = t.x.lens_slope(x_t, lo as f64 - csx - 0.5);
            let sx1 = t.x.lens_slope(x_t, hi as f64 - csx + 0.5);
            let sy0 = t.y.lens_slope(y_t, b as f64 - csy - 0.5);
            let sy1 = t.y.lens_slope(y_t, b as f64 - csy + 0.5);
            omega += rect_solid_angle(sx0, sx1, sy0, sy1);
        }
        if n == 0 {
            return None;
        }
        let ax = [
            a_lo as f64 - csx - 0.5,
            a_hi as f64 - csx + 0.5,
            (a_lo as f64 + a_hi as f64) * 0.5 - csx,
        ];
        let ay = [
            b_lo as f64 - csy - 0.5,
            b_hi as f64 - csy + 0.5,
            (b_lo as f64 + b_hi as f64) * 0.5 - csy,
        ];
        // Each view's lens index counts the lenses along its own axis.
        let (tx, ty) = match self.lattice.rows() {
            crate::options::RowAxis::X => (id.i, id.j),
            crate::options::RowAxis::Y => (id.j, id.i),
        };
        let (cx, _, _) = t.x.lens_camera(
            t.dof_x,
            k as u32,
            tx as u32,
            x_t,
            ax,
            (a_hi - a_lo + 1) as u32,
            a_lo as u32,
        );
        let (cy, _, _) = t.y.lens_camera(
            t.dof_y,
            k as u32,
            ty as u32,
            y_t,
            ay,
            (b_hi - b_lo + 1) as u32,
            b_lo as u32,
        );
        let at_infinity = matches!(cx.centre, Position::AtInfinity { .. });
        Some(LatticeCamera {
            index: k,
            lens: Some(id),
            offset: None,
            lens_type,
            x: cx,
            y: cy,
            pixels: n,
            solid_angle: if at_infinity { 0.0 } else { omega },
            depth_of_field: if t.y_stricter { t.dof_y } else { t.dof_x },
        })
    }

    fn offset_camera(&self, k: u64) -> Option<LatticeCamera> {
        let (u, v) = self.offset_of(k)?;
        if !self.offset_exists(u, v) {
            return None;
        }
        let s = *self.lattice.sensor();
        let t = &self.terms[0];
        let o = (
            self.residual.0.sub(Dd::prod(s.pitch.0, u as f64)),
            self.residual.1.sub(Dd::prod(s.pitch.1, v as f64)),
        );
        let dof = t.x.depth_of_field(EcaKind::AfocalQw);
        let dof_y = t.y.depth_of_field(EcaKind::AfocalQw);
        let [(x0, x1), (y0, y1)] = self.extent;
        let (sx, sy) = self.lattice.spacing();
        let nx = ((x1 - x0) / sx).floor_().max(1.0) as u32;
        let ny = ((y1 - y0) / sy).floor_().max(1.0) as u32;
        let (cx, sx0, sx1) = self.offset_view(&t.x, dof, k, u, o.0, x0, x1, nx);
        let (cy, sy0, sy1) = self.offset_view(&t.y, dof_y, k, v, o.1, y0, y1, ny);
        let y_stricter = t.y_stricter;
        Some(LatticeCamera {
            index: k,
            lens: None,
            offset: Some((u, v)),
            lens_type: 0,
            x: cx,
            y: cy,
            pixels: u64::from(nx) * u64::from(ny),
            solid_angle: rect_solid_angle(sx0, sx1, sy0, sy1),
            depth_of_field: if y_stricter { dof_y } else { dof },
        })
    }

    /// The spread of the sub-aperture grouping over every lens of the
    /// array (O(lenses); `None` per lens). The offsets count as equal, and
    /// the grouping as exact, where every lens's deviation is within the
    /// section model's tolerance on the pitch ratio
    /// (`PITCH_RATIO`, 1e-9 relative to the offset's
    /// pixel distance from the reference lens).
    pub fn spread(&self) -> Option<Spread> {
        if self.mode != LatticeMode::SubAperture {
            return None;
        }
        let s = *self.lattice.sensor();
        let tol = crate::numeric::tol::PITCH_RATIO;
        let (ra, rb) = self.anchor(self.reference);
        let ref_axes = self.lattice.exact_axes(self.reference);
        let (mut dx, mut dy) = (0.0f64, 0.0f64);
        let mut exact = true;
        for k in self.lattice.window_lenses() {
            let id = self.lattice.lens(k)?;
            // Lenses whose centre is off the sensor have no micro-image
            // centre there (their pixels, if any, are at the border).
            let (a, b) = self.anchor(id);
            if !(0..i64::from(s.pixels.0)).contains(&a) || !(0..i64::from(s.pixels.1)).contains(&b)
            {
                continue;
            }
            let dev = if self.exit_pupil.is_none() && self.lattice.is_exact() {
                // p (k − k_ref) − d_s (a − a_ref), per axis, in double-double.
                let axes = self.lattice.exact_axes(id);
                let d = |axis: usize, da: i64| {
                    let (_, p, kk) = axes[axis];
                    Dd::prod(p, kk - ref_axes[axis].2)
                        .sub(Dd::prod(s.pitch_of(axis), da as f64))
                        .to_f64()
                };
                (d(0, a - ra), d(1, b - rb))
            } else {
                let r = self.residual_of(id);
                (
                    r.0.sub(self.residual.0).to_f64(),
                    r.1.sub(self.residual.1).to_f64(),
                )
            };
            dx = dx.max(dev.0.abs_());
            dy = dy.max(dev.1.abs_());
            if exact {
                let lim_x = tol * (s.pitch.0 * (a - ra) as f64).abs_();
                let lim_y = tol * (s.pitch.1 * (b - rb) as f64).abs_();
                exact = dev.0.abs_() <= lim_x && dev.1.abs_() <= lim_y;
            }
        }
        let f = self.main.focal_length;
        let fp = self.types.types()[0].focal_length;
        let g = (self.main.position - f).abs_();
        // The centre moves by f/f_p per mm of offset on Q_W, by
        // f E / (b |g_E|) on the entrance pupil (a slope E / (b f) at
        // infinity), g_E = H - E - f.
        let k = match self.exit_pupil {
            None => f / fp,
            Some(e) => {
                let b = self.camera.sensor_distance();
                let g_e = Dd::diff(self.main.position, e)
                    .sub(Dd::from_f64(f))
                    .to_f64();
                if g_e == 0.0 {
                    e / (b * f)
                } else {
                    f * e / (b * g_e.abs_())
                }
            }
        };
        Some(Spread {
            offset: (dx, dy),
            centre: (k * dx, k * dy),
            view_direction: ((g * dx / (fp * f)).atan_(), (g * dy / (fp * f)).atan_()),
            exact,
        })
    }

    /// Whether an exact ECA exists: always per lens; for sub-aperture
    /// cameras, when every lens's element offsets equal its cameras'
    /// (O(lenses)).
    pub fn existence(&self) -> Existence {
        match self.spread() {
            Some(s) if !s.exact => Existence {
                exact: false,
                conflicting_pixels: 0,
                unpaired_pixels: 0,
                issue: Some(crate::existence::ExistenceIssue::UnequalOffsets {
                    spread: s.offset.0.max(s.offset.1),
                }),
            },
            _ => Existence {
                exact: true,
                conflicting_pixels: 0,
                unpaired_pixels: 0,
                issue: None,
            },
        }
    }

    /// The plane report (Table II) of lens type `t`.
    pub fn planes(&self, t: u8) -> Option<PlaneReport> {
        self.terms.get(usize::from(t)).map(|t| t.planes)
    }

    /// The depth of field of lens type `t` (the stricter section).
    pub fn depth_of_field(&self, t: u8) -> Option<DepthOfField> {
        self.terms
            .get(usize::from(t))
            .map(|t| if t.y_stricter { t.dof_y } else { t.dof_x })
    }

    /// The blur of a point at depth `z` on type `t`'s virtual sensor, in
    /// virtual pixels: `A |z − z_s| / (P |z − z_c|)` with the aperture `A`
    /// on the centre plane `z_c` and the pixel `P` on the sensor plane
    /// `z_s` (slope widths where a plane is at infinity).
    pub fn blur(&self, t: u8, z: f64) -> Option<ExtReal> {
        let tt = self.terms.get(usize::from(t))?;
        let zc = tt.planes.p_w.z;
        let zs = tt.planes.q_w.z;
        let (a, p) = (tt.aperture, tt.pixel);
        let ratio = |num: f64, den: f64| {
            if den == 0.0 {
                if num == 0.0 {
                    ExtReal::Finite(0.0)
                } else {
                    ExtReal::PosInfinity
                }
            } else {
                ExtReal::Finite(num / den)
            }
        };
        Some(match (zc, zs) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => {
                ratio(a * (z - zs).abs_(), p * (z - zc).abs_())
            }
            (PlaneZ::Infinity, PlaneZ::Finite(zs)) => ratio(a * (z - zs).abs_(), p),
            (PlaneZ::Finite(zc), PlaneZ::Infinity) => ratio(a, p * (z - zc).abs_()),
            (PlaneZ::Infinity, PlaneZ::Infinity) => ratio(a, p),
        })
    }

    /// The virtual depth of a point at depth `z`: where the main lens images
    /// it, `a` mm in front of the MLA, over `B = b`.
    pub fn virtual_depth(&self, z: f64) -> ExtReal {
        let m = self.main;
        // Object distance from the front principal plane, image distance
        // behind the back one: 1/s_i = 1/f − 1/s_o.
        let s_o = Dd::diff(z, m.position + m.principal_plane_separation);
        let den = s_o.sub(Dd::from_f64(m.focal_length));
        let b = self.camera.sensor_distance();
        if den.hi == 0.0 {
            return ExtReal::infinity_toward(-s_o.to_f64());
        }
        let s_i = s_o.mul_f64(m.focal_length).div(den);
        ExtReal::Finite(Dd::from_f64(m.position).sub(s_i).to_f64() / b)
    }

    /// The focus of the array at depth `z` (mm): the best lens type, the
    /// types in focus, the virtual depth and the effective resolution
    /// ratio.
    pub fn focus(&self, z: f64) -> Focus {
        let mut best = (0u8, ExtReal::PosInfinity);
        let mut mask = 0u32;
        for t in 0..self.terms.len() as u8 {
            let b = self.blur(t, z).unwrap_or(ExtReal::PosInfinity);
            if b.to_f64() < best.1.to_f64() || t == 0 {
                best = (t, b);
            }
            if self.depth_of_field(t).is_some_and(|d| d.contains(z)) {
                mask |= 1 << t;
            }
        }
        let v = self.virtual_depth(z);
        let lin = match v {
            ExtReal::Finite(v) if v.abs_() > 1.0 => 1.0 / v.abs_(),
            ExtReal::Finite(_) => 1.0,
            _ => 0.0,
        };
        let blur = best.1.to_f64().max(1.0);
        Focus {
            z,
            best_type: best.0,
            best_blur: best.1,
            in_focus: mask,
            virtual_depth: v,
            resolution_ratio: if blur.is_finite() { lin / blur } else { 0.0 },
        }
    }

    /// Whether camera `cam` sees the point `p = (x, y, z)`: the line from
    /// its centre through the point meets its virtual sensor (a closed
    /// double cone, as the section model's). A per-lens camera's sensor is
    /// the union of its paired pixels' images, a polygon: the projection
    /// must fall in a paired pixel (edges within 1e-9 pixel count). A
    /// sub-aperture camera's, and any camera's with a plane at infinity, is
    /// its bounding rectangle.
    pub fn sees(&self, cam: &LatticeCamera, p: (f64, f64, f64)) -> bool {
        if !(view_sees(&cam.x, p.0, p.2, 0.0) && view_sees(&cam.y, p.1, p.2, 0.0)) {
            return false;
        }
        let Some(id) = cam.lens else {
            // Sub-aperture cameras: the array's extent is their sensor.
            return true;
        };
        // Per lens: the polygonal cone of the paired pixels. The point's
        // projection on the virtual sensor, in pixel indices, must fall in
        // a pixel paired with the lens (closed: within 1e-9 pixel of a
        // paired pixel's edge counts).
        let (Some(fa), Some(fb)) = (pixel_index(&cam.x, p.0, p.2), pixel_index(&cam.y, p.1, p.2))
        else {
            // A plane at infinity, or the point on the centre plane: the
            // bounding rectangle decides.
            return true;
        };
        const TOL: f64 = 1e-9;
        let near = |f: f64| {
            let r = (f + 0.5).floor_();
            let t = f + 0.5 - r;
            let other = if t < TOL {
                r - 1.0
            } else if t > 1.0 - TOL {
                r + 1.0
            } else {
                r
            };
            [r, other]
        };
        let s = self.lattice.sensor();
        let (nx, ny) = (f64::from(s.pixels.0), f64::from(s.pixels.1));
        for a in near(fa) {
            for b in near(fb) {
                if (0.0..nx).contains(&a)
                    && (0.0..ny).contains(&b)
                    && self.pairing.lens_of_pixel(a as u32, b as u32) == Some(id)
                {
                    return true;
                }
            }
        }
        false
    }

    /// The theoretical baseline at the point `p = (x, y, z)` (mm): the
    /// diameter of the centres of the continuous, unclamped camera family
    /// that see it (docs/model.md, "Fields in three dimensions").
    ///
    /// * Per lens: every lens position of the plane with its full pairing
    ///   cell. The point's image `P'` is seen through the lens at `c` when
    ///   `c α − P'_xy/P'_z` lies in the cell over `b` (`α = 1/P'_z − 1/E`,
    ///   `E = ∞` for straight-behind pairing), a copy of the cell scaled by
    ///   `1/(b |α|)`: the baseline is `|f_H/g| · diam(cell) / (b |α|)`. It is
    ///   `inf` where `α = 0` (the front focal plane, or the plane imaged to
    ///   the exit pupil) and for centres at infinity, 0 on the centre plane.
    /// * Sub-aperture: every pixel offset, each camera seeing the array's
    ///   extent `w` per axis: the seeing centres span `w |z − z_c| /
    ///   |z − z_s|` per axis (`inf` on the sensor plane P_W), and the
    ///   baseline is the diagonal of that rectangle.
    ///
    /// The same for every lens type (the family does not depend on the
    /// focal lengths).
    pub fn baseline_theory(&self, p: (f64, f64, f64)) -> Option<ExtReal> {
        match self.mode {
            LatticeMode::PerLens => {
                let m = &self.main;
                let (f, h) = (m.focal_length, m.position);
                if h == f {
                    return Some(ExtReal::PosInfinity);
                }
                let d_o = p.2 - (h + m.principal_plane_separation);
                let inv_pz = if d_o == f {
                    0.0
                } else {
                    let d_i = f * d_o / (d_o - f);
                    let pz = h - d_i;
                    if pz == 0.0 {
                        return Some(ExtReal::Finite(0.0));
                    }
                    1.0 / pz
                };
                let inv_e = if self.camera.pairing() == Pairing::MicroImageCentre {
                    1.0 / m.exit_pupil_position.unwrap_or(h)
                } else {
                    0.0
                };
                let alpha = inv_pz - inv_e;
                if alpha == 0.0 {
                    return Some(ExtReal::PosInfinity);
                }
                let cell = self.pairing.cell_outline();
                let mut diam = 0.0f64;
                for (k, a) in cell.iter().enumerate() {
                    for q in &cell[k + 1..] {
                        diam = diam
                            .max(((a.0 - q.0) * (a.0 - q.0) + (a.1 - q.1) * (a.1 - q.1)).sqrt_());
                    }
                }
                let b = self.camera.sensor_distance();
                let w = (f / (h - f)).abs_() * diam / (b * alpha.abs_());
                Some(if w.is_finite() {
                    ExtReal::Finite(w)
                } else {
                    ExtReal::PosInfinity
                })
            }
            LatticeMode::SubAperture => {
                let cam = self.cameras().next()?;
                let width = |v: &VirtualCamera| -> Option<f64> {
                    let w = v.sensor.max - v.sensor.min;
                    match (v.centre, v.sensor.plane) {
                        (Position::AtInfinity { .. }, _) => None,
                        (Position::Finite { z: zc, .. }, PlaneZ::Finite(zs)) => {
                            if p.2 == zs {
                                None
                            } else {
                                Some(w * ((p.2 - zc) / (p.2 - zs)).abs_())
                            }
                        }
                        (Position::Finite { z: zc, .. }, PlaneZ::Infinity) => {
                            Some(w * (p.2 - zc).abs_())
                        }
                    }
                };
                Some(match (width(&cam.x), width(&cam.y)) {
                    (Some(wx), Some(wy)) if (wx * wx + wy * wy).is_finite() => {
                        ExtReal::Finite((wx * wx + wy * wy).sqrt_())
                    }
                    _ => ExtReal::PosInfinity,
                })
            }
        }
    }

    /// The lenses that can see the object point `p` (per-lens cameras):
    /// those whose centre lies in a disk of the lens plane. The point's
    /// image `P'` through the main lens is seen by the lens at `c` when the
    /// chief ray from `P'` through `c` meets the sensor (`z = -b`) within
    /// the paired pixels, so within `R + √2 d_s` of the pairing cell's
    /// centre `c (1 + b/E)` (`R` the cell's circumradius; `E = ∞` for
    /// straight-behind pairing): `|c α − P'/P'_z| ≤ (R + √2 d_s)/b` with
    /// `α = 1/P'_z − 1/E`. Every lens over the sensor when the disk is
    /// undefined (`P'` at infinity, on the lens plane, or `α = 0`).
    fn candidate_window(&self, p: (f64, f64, f64)) -> (LensWindow, Option<(f64, f64, f64)>) {
        let all = (self.lattice.lens_window(), None);
        let m = &self.main;
        let (f, h) = (m.focal_length, m.position);
        let d_o = p.2 - (h + m.principal_plane_separation);
        if d_o == f || d_o == 0.0 {
            return all;
        }
        let d_i = f * d_o / (d_o - f);
        let (mx, my) = (-d_i / d_o * p.0, -d_i / d_o * p.1);
        let pz = h - d_i;
        let inv_e = if self.camera.pairing() == Pairing::MicroImageCentre {
            1.0 / m.exit_pupil_position.unwrap_or(h)
        } else {
            0.0
        };
        let alpha = 1.0 / pz - inv_e;
        if pz == 0.0 || alpha == 0.0 || !alpha.is_finite() || !d_i.is_finite() {
            return all;
        }
        let s = self.lattice.sensor();
        let r = self
            .pairing
            .cell_outline()
            .iter()
            .fold(0.0f64, |a, v| a.max((v.0 * v.0 + v.1 * v.1).sqrt_()));
        let b = self.camera.sensor_distance();
        let rho = (r + 2.0 * s.pitch.0.max(s.pitch.1)) / (b * alpha.abs_()) * (1.0 + 1e-9);
        let (dx, dy) = (mx / (pz * alpha), my / (pz * alpha));
        if !(dx.is_finite() && dy.is_finite() && rho.is_finite()) {
            return all;
        }
        let ((i0, i1), (j0, j1)) = self
            .lattice
            .lens_window_of((dx - rho, dx + rho), (dy - rho, dy + rho));
        let ((a0, a1), (b0, b1)) = all.0;
        (
            ((i0.max(a0), i1.min(a1)), (j0.max(b0), j1.min(b1))),
            Some((dx, dy, rho)),
        )
    }

    /// The ideal camera of a lens of type `t` centred at `(x, y)` (mm): a
    /// pixel block of the cell's extent centred under the lens (or its
    /// micro-image centre), for pruning.
    fn ideal_views(&self, t: &TypeTerms, c: (f64, f64)) -> (VirtualCamera, VirtualCamera) {
        let s = *self.lattice.sensor();
        let scale = self.pairing.pitch() / self.lattice.pitch();
        let cell = self.lattice.cell_outline();
        let ex = cell.iter().fold(0.0f64, |m, v| m.max(v.0.abs_())) * scale;
        let ey = cell.iter().fold(0.0f64, |m, v| m.max(v.1.abs_())) * scale;
        let view = |terms: &Terms, x: f64, e: f64, ds: f64, dof: DepthOfField| {
            let a = x * scale / ds;
            let r = e / ds;
            terms
                .lens_camera(dof, 0, 0, Dd::from_f64(x), [a - r, a + r, a], 1, 0)
                .0
        };
        (
            view(&t.x, c.0, ex, s.pitch.0, t.dof_x),
            view(&t.y, c.1, ey, s.pitch.1, t.dof_y),
        )
    }

    /// The cameras that see the point `p = (x, y, z)` (mm), optionally of
    /// lens type `lens_type` only, and their real baseline. Per-lens
    /// cameras are pruned by the ideal camera of each lens (widened by two
    /// virtual pixels), then tested exactly: O(lenses) cheap tests and one
    /// camera per candidate.
    pub fn sight(&self, p: (f64, f64, f64), lens_type: Option<u8>) -> PointSight {
        self.sight_with_cameras(p, lens_type).0
    }

    /// [`LatticeEca::sight`] with, of the seeing cameras, those with the
    /// extreme x and y centres per lens type (the first minimum and the last
    /// maximum in index order), in index order: what the accuracies need,
    /// in memory O(types).
    pub fn sight_with_cameras(
        &self,
        p: (f64, f64, f64),
        lens_type: Option<u8>,
    ) -> (PointSight, Vec<LatticeCamera>) {
        let mut cams = Vec::new();
        // Per lens type, the seeing cameras with the extreme x and y centres
        // (the first minimum and the last maximum in index order): memory
        // O(types), whatever the number of seeing cameras.
        let mut extremes: Vec<[Option<LatticeCamera>; 4]> =
            alloc::vec![[None; 4]; self.types.len()];
        let mut centres = Vec::new();
        let mut at_infinity = false;
        let mut keep = |cam: LatticeCamera| {
            if lens_type.is_some_and(|t| t != cam.lens_type) || !self.sees(&cam, p) {
                return;
            }
            cams.push(cam.index);
            match (cam.x.centre, cam.y.centre) {
                (Position::Finite { x, .. }, Position::Finite { x: y, .. }) => centres.push((x, y)),
                _ => at_infinity = true,
            }
            if let Some(e) = extremes.get_mut(usize::from(cam.lens_type)) {
                let (cx, cy) = (cam.x.centre.on_plane(), cam.y.centre.on_plane());
                let key = |c: &LatticeCamera, axis: usize| {
                    if axis == 0 {
                        c.x.centre.on_plane()
                    } else {
                        c.y.centre.on_plane()
                    }
                };
                for (slot, (axis, v)) in
                    [(0, cx), (0, cx), (1, cy), (1, cy)].into_iter().enumerate()
                {
                    let better = match &e[slot] {
                        None => true,
                        Some(old) if slot % 2 == 0 => v < key(old, axis),
                        Some(old) => v >= key(old, axis),
                    };
                    if better {
                        e[slot] = Some(cam);
                    }
                }
            }
        };
        match self.mode {
            LatticeMode::SubAperture => {
                for cam in self.cameras() {
                    keep(cam);
                }
            }
            LatticeMode::PerLens => {
                let (((i0, i1), (j0, j1)), disk) = self.candidate_window(p);
                let n = u64::from(self.lattice.lenses().0);
                for j in j0..=j1 {
                    for i in i0..=i1 {
                        let k = j as u64 * n + i as u64;
                        let Some(id) = self.lattice.lens(k) else {
                            continue;
                        };
                        let ty = self.types.type_of(self.lattice.kind(), id);
                        if lens_type.is_some_and(|t| t != ty) {
                            continue;
                        }
                        let c = self.lattice.lens_centre(id);
                        if let Some((dx, dy, rho)) = disk
                            && (c.0 - dx) * (c.0 - dx) + (c.1 - dy) * (c.1 - dy) > rho * rho
                        {
                            continue;
                        }
                        let t = &self.terms[usize::from(ty)];
                        let (vx, vy) = self.ideal_views(t, c);
                        let mx = 2.0 * vx.sensor.pixel_pitch.abs_();
                        let my = 2.0 * vy.sensor.pixel_pitch.abs_();
                        if !(view_sees(&vx, p.0, p.2, mx) && view_sees(&vy, p.1, p.2, my)) {
                            continue;
                        }
                        if let Some(cam) = self.lens_camera(k) {
                            keep(cam);
                        }
                    }
                }
            }
        }
        let (baseline, extent) = if cams.is_empty() {
            (None, None)
        } else if at_infinity {
            (Some(ExtReal::PosInfinity), None)
        } else {
            let (mut x0, mut x1, mut y0, mut y1) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for &(x, y) in &centres {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            (
                Some(ExtReal::Finite(diameter(&mut centres))),
                Some((x1 - x0, y1 - y0)),
            )
        };
        (
            PointSight {
                cameras: cams,
                baseline,
                extent,
            },
            {
                let mut seen: Vec<LatticeCamera> =
                    extremes.into_iter().flatten().flatten().collect();
                seen.sort_by_key(|c| c.index);
                seen.dedup_by_key(|c| c.index);
                seen
            },
        )
    }

    /// The types' focal lengths (mm).
    pub fn type_focal_length(&self, t: u8) -> Option<f64> {
        self.terms.get(usize::from(t)).map(|t| t.focal_length)
    }

    /// Disparity of the point `(x, y, z)` between cameras `i` and `j`, in
    /// virtual pixels per axis: `u_i − u_j` with `u` the projection's offset
    /// from the camera's virtual-sensor centre over its pixel pitch (the
    /// section model's definition). `None` for an empty slot, a plane at
    /// infinity or a point on the centre plane.
    pub fn disparity(&self, i: usize, j: usize, p: (f64, f64, f64)) -> Option<(f64, f64)> {
        let (ci, cj) = (self.camera(i)?, self.camera(j)?);
        let u = |c: &VirtualCamera, x: f64| -> Option<f64> {
            let (cx, zc) = c.centre.cartesian()?;
            let zs = c.sensor.plane.finite()?;
            // A point on the centre plane has no projection.
            if p.2 == zc {
                return None;
            }
            let m = (zs - zc) / (p.2 - zc);
            Some((cx + (x - cx) * m - c.sensor.centre) / c.sensor.pixel_pitch)
        };
        Some((
            u(&ci.x, p.0)? - u(&cj.x, p.0)?,
            u(&ci.y, p.1)? - u(&cj.y, p.1)?,
        ))
    }

    /// The depth resolution at depth `z` between cameras `i` and `j`: the
    /// depth change per virtual pixel of disparity along the baseline (mm),
    /// `(z − z_c)² / (|z_s − z_c| · |(B_x/P_x, B_y/P_y)|)`. `None` for an
    /// empty slot, a plane at infinity or a zero baseline.
    pub fn depth_resolution(&self, i: usize, j: usize, z: f64) -> Option<f64> {
        let (ci, cj) = (self.camera(i)?, self.camera(j)?);
        let (xi, zc) = ci.x.centre.cartesian()?;
        let (xj, _) = cj.x.centre.cartesian()?;
        let (yi, _) = ci.y.centre.cartesian()?;
        let (yj, _) = cj.y.centre.cartesian()?;
        let zs = ci.x.sensor.plane.finite()?;
        let bx = (xi - xj) / ci.x.sensor.pixel_pitch;
        let by = (yi - yj) / ci.y.sensor.pixel_pitch;
        let k = (bx * bx + by * by).sqrt_();
        if k == 0.0 || zs == zc {
            return None;
        }
        Some((z - zc) * (z - zc) / ((zs - zc).abs_() * k))
    }

    /// The depth of a point from its disparity `(dx, dy)` between cameras
    /// `i` and `j` (virtual pixels, as [`LatticeEca::disparity`]) with
    /// standard uncertainty `sigma` (virtual pixels, per axis,
    /// independent): the inverse of the projection by least squares over
    /// the two axes in pixel units (the maximum-likelihood estimate for
    /// that noise, so that its uncertainty is `sigma` times
    /// [`LatticeEca::depth_resolution`] at the depth found), propagated to
    /// first order. `None` for an empty slot, a plane at infinity, or a zero
    /// baseline.
    pub fn depth_from_disparity(
        &self,
        i: usize,
        j: usize,
        d: (f64, f64),
        sigma: f64,
    ) -> Option<DepthEstimate> {
        let (ci, cj) = (self.camera(i)?, self.camera(j)?);
        // u_i − u_j = [(C_i − C_j)(1 − m) − (S_i − S_j)] / P per axis, with
        // m = (z_s − z_c)/(z − z_c), the same on both axes.
        let axis = |a: &VirtualCamera, b: &VirtualCamera| -> Option<(f64, f64)> {
            let (ca, _) = a.centre.cartesian()?;
            let (cb, _) = b.centre.cartesian()?;
            let p = a.sensor.pixel_pitch;
            // The baseline and the sensor offset in pixels.
            Some(((ca - cb) / p, (a.sensor.centre - b.sensor.centre) / p))
        };
        let (kx, sx) = axis(&ci.x, &cj.x)?;
        let (ky, sy) = axis(&ci.y, &cj.y)?;
        let zc = ci.x.centre.cartesian()?.1;
        let zs = ci.x.sensor.plane.finite()?;
        let den = kx * kx + ky * ky;
        if den == 0.0 {
            return None;
        }
        // (1 − m) K = d + ΔS/P per axis → 1 − m by least squares.
        let one_minus_m = ((d.0 + sx) * kx + (d.1 + sy) * ky) / den;
        let m = 1.0 - one_minus_m;
        let dm = sigma / den.sqrt_();
        if m == 0.0 {
            return Some(DepthEstimate {
                z: ExtReal::infinity_toward(zs - zc),
                sigma: f64::INFINITY,
            });
        }
        let z = zc + (zs - zc) / m;
        Some(DepthEstimate {
            z: ExtReal::Finite(z),
            sigma: ((zs - zc) / (m * m)).abs_() * dm,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_are_reduced_and_bounded() {
        let c = Cut::new((3, -4), (-6, 9)).unwrap();
        assert_eq!(c.step(), (2, -3));
        assert_eq!(Cut::new((0, 0), (0, -5)).unwrap().step(), (0, 1));
        assert_eq!(Cut::new((0, 0), (7, 0)).unwrap().step(), (1, 0));
        for (through, step) in [
            ((0, 0), (0, 0)),
            ((0, 0), (MAX_CUT_STEP + 1, 1)),
            ((MAX_CUT_THROUGH + 1, 0), (1, 0)),
            ((0, i64::MIN), (1, 1)),
            ((0, 0), (i64::MIN, 1)),
        ] {
            let e = Cut::new(through, step).unwrap_err().to_string();
            assert!(e.contains("section."), "{e}");
        }
    }

    #[test]
    fn k_ranges_are_exact() {
        // x0 + k m in [lo, hi], brute force against the closed form.
        for x0 in -7..=7 {
            for m in -3..=3 {
                for (lo, hi) in [(-2, 2), (0, 0), (3, 9), (5, 4)] {
                    let want: Vec<i64> = (-40..=40)
                        .filter(|k| (lo..=hi).contains(&(x0 + k * m)))
                        .collect();
                    match k_range(x0, m, lo, hi) {
                        None => assert!(want.is_empty(), "{x0} {m} {lo} {hi}"),
                        Some((a, b)) if m == 0 => {
                            assert_eq!((a, b), (i64::MIN, i64::MAX));
                            assert_eq!(want.len(), 81);
                        }
                        Some((a, b)) => assert_eq!(want, (a..=b).collect::<Vec<_>>()),
                    }
                }
            }
        }
    }

    #[test]
    fn units_are_exact_on_the_axes() {
        assert_eq!(unit((0.3, 0.0)), (1.0, 0.0));
        assert_eq!(unit((-0.3, 0.0)), (-1.0, 0.0));
        assert_eq!(unit((0.0, 2.5)), (0.0, 1.0));
        let (x, y) = unit((3.0, 4.0));
        assert_eq!((x, y), (0.6, 0.8));
    }
}
