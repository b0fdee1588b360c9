//! Construction of the Equivalent Camera Array (paper Sec. IV–V).
//!
//! Every paired pixel/micro-lens gives a **two-aperture element** (Fig. 2):
//! its pixel image on Q_W, `L_main · L_DMU · L_relay · pixel`, and its
//! micro-lens image on P_W, `L_main · DMU` (Fig. 4; relay optics are the
//! identity for micro-lens cameras, and a missing main lens is the identity
//! too). A **virtual camera** is the set of elements sharing one aperture:
//!
//! * focused (`b ≠ f_p`, Keplerian or Galilean): one camera per micro-lens,
//!   centred on P_W, whose virtual pixels are its pixels' images on Q_W;
//! * afocal (`b = f_p`), Q_W-centred (default, Fig. 7 right): one camera per
//!   relative pixel offset, centred on Q_W (the main lens' front focal plane),
//!   whose virtual pixels are micro-lens images on P_W;
//! * afocal, P_W-centred (Fig. 7 middle, `eca.afocal_centre = "pw"`): one
//!   camera per micro-lens, as in the focused case.
//!
//! Work is lazy: [`Eca::camera`] computes one camera from its index in O(1)
//! without building the others. The sensor-side part ([`SensorSide`]:
//! pairing, grouping) does not depend on the main lens; moving the main lens
//! ([`Eca::with_main_lens_position`]) redoes only the main-lens part.
//!
//! ```
//! use eca_core::eca::Eca;
//! use eca_core::spec::CameraSpec;
//! let camera = CameraSpec::table_i_focused().validate()?;
//! let eca = Eca::new(&camera);
//! assert_eq!(eca.len(), 273);
//! let afocal = Eca::new(&CameraSpec::table_i_afocal().validate()?);
//! assert_eq!(afocal.len(), 15);
//! # Ok::<(), eca_core::spec::SpecError>(())
//! ```

pub(crate) mod closed_form;
pub mod columns;
pub(crate) mod matrix;
mod sweep;
pub use sweep::LAYOUT_TABLE_MAX;

use alloc::sync::Arc;
use alloc::vec::Vec;

use crate::eca::closed_form::Terms;
pub use crate::elements::TwoApertureElement;
use crate::existence::{Existence, ExistenceIssue};
pub use crate::family::Family;
use crate::homogeneous::{Nature, PlaneZ};
use crate::optics::{Lens, Transform};
use crate::properties::{DepthOfField, Properties, VirtualCamera};
use crate::spec::pairing;
use crate::spec::{AfocalCentre, Camera, Configuration, SpecError};

/// Which ECA the camera has (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum EcaKind {
    /// One camera per micro-lens, centred on P_W (`b ≠ f_p`).
    Focused,
    /// Afocal, one camera per pixel offset, centred on Q_W.
    AfocalQw,
    /// Afocal, one camera per micro-lens, centred on P_W.
    AfocalPw,
}

impl EcaKind {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            EcaKind::Focused => "focused",
            EcaKind::AfocalQw => "afocal-qw",
            EcaKind::AfocalPw => "afocal-pw",
        }
    }
}

/// How a property is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// The corrected closed forms of the Appendix (the default where it
    /// applies: a main lens is present): focused cameras by the filtered
    /// `f64` evaluation with its certified error bound, the rest, and every
    /// camera whose bound could exceed 2 ulps, by the compensated evaluation.
    ClosedForm,
    /// The closed forms by the compensated evaluation alone (exact
    /// differences, double-double coefficients) for every camera: what the
    /// default falls back to.
    Compensated,
    /// The general optical-train path: homogeneous matrices in plain `f64`.
    Matrix,
}

/// The afocal grouping grid: `m` pixels per lens, and the offsets `j` (pixel
/// index minus `m·t`) that have at least one element, ascending.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct AfocalGrid {
    /// Pixels per lens.
    pub m: i64,
    /// First offset of a full lens cell: lens `t` owns pixels
    /// `m t + base ..= m t + base + m - 1`.
    pub base: i64,
    /// Offsets present on the sensor, ascending.
    pub offsets: Vec<i64>,
}

/// The sensor-side part of the ECA: pairing and grouping, independent of the
/// main lens. Cheap to clone (shared).
#[derive(Clone, Debug)]
pub struct SensorSide {
    pub(crate) camera: Camera,
    pub(crate) kind: EcaKind,
    pub(crate) lens_range: (u32, u32),
    pub(crate) afocal: Option<Arc<AfocalGrid>>,
    /// Pixels per lens of a Q_W-centred afocal camera that has no exact
    /// ECA (a non-integer ratio): the P_W-centred cameras are built instead.
    pub(crate) no_qw: Option<f64>,
    /// Every camera's layout, when kept ([`Eca::with_layout_table`]).
    pub(crate) layouts: Option<Arc<[Layout]>>,
    /// With the layout table of micro-lens cameras: each camera's inputs
    /// of the filtered evaluation, as columns (`Eca::fill_columns`).
    pub(crate) lens_inputs: Option<Arc<closed_form::LensInputs>>,
}

impl SensorSide {
    /// Pairs pixels with lenses and groups the elements into cameras.
    pub fn new(camera: &Camera) -> SensorSide {
        let ratio = camera.mla_pitch() / camera.pixel_pitch();
        let integral = {
            let m = (ratio + 0.5) as u64 as f64;
            (ratio - m).abs() <= crate::numeric::tol::PITCH_RATIO * m
        };
        let mut no_qw = None;
        let kind = if camera.is_afocal() {
            match camera.afocal_centre() {
                AfocalCentre::Qw if integral => EcaKind::AfocalQw,
                AfocalCentre::Qw => {
                    no_qw = Some(ratio);
                    EcaKind::AfocalPw
                }
                AfocalCentre::Pw => EcaKind::AfocalPw,
            }
        } else {
            EcaKind::Focused
        };
        // Validation guarantees a paired lens.
        let lens_range = camera.paired_lens_range().unwrap_or((0, 0));
        let afocal = (kind == EcaKind::AfocalQw).then(|| Arc::new(afocal_grid(camera, lens_range)));
        SensorSide {
            camera: camera.clone(),
            kind,
            lens_range,
            afocal,
            no_qw,
            layouts: None,
            lens_inputs: None,
        }
    }

    /// The camera description.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Which ECA this is.
    pub fn kind(&self) -> EcaKind {
        self.kind
    }

    /// Number of virtual cameras.
    pub fn len(&self) -> usize {
        match &self.afocal {
            Some(g) => g.offsets.len(),
            None => (self.lens_range.1 - self.lens_range.0 + 1) as usize,
        }
    }

    /// Whether there are no cameras (never, for a validated camera).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The pixels `(first, last)` paired with lens `t`, or `None`.
    pub fn pixels_of_lens(&self, t: u32) -> Option<(u32, u32)> {
        if t >= self.camera.lenses() {
            return None;
        }
        match &self.afocal {
            // The afocal grid is the straight-behind pairing snapped to m
            // pixels per lens, so that offsets are common to all lenses.
            Some(g) => {
                let lo = (g.m * t as i64 + g.base).max(0);
                let hi = (g.m * t as i64 + g.base + g.m - 1).min(self.camera.pixels() as i64 - 1);
                (lo <= hi).then_some((lo as u32, hi as u32))
            }
            None => pairing::pixel_range_of_lens(&self.camera, t),
        }
    }

    /// For a pixel-offset camera `j`: its lenses `(first, last)`.
    pub(crate) fn lenses_of_offset(&self, j: i64) -> Option<(u32, u32)> {
        let g = self.afocal.as_ref()?;
        let n_s = self.camera.pixels() as i64;
        let n_p = self.camera.lenses() as i64;
        // 0 <= m t + j <= n_s - 1 and 0 <= t <= n_p - 1.
        let lo = div_ceil(-j, g.m).max(0);
        let hi = (n_s - 1 - j).div_euclid(g.m).min(n_p - 1);
        (lo <= hi).then_some((lo as u32, hi as u32))
    }
}

fn div_ceil(a: i64, b: i64) -> i64 {
    -((-a).div_euclid(b))
}

fn afocal_grid(camera: &Camera, lens_range: (u32, u32)) -> AfocalGrid {
    let m = (camera.mla_pitch() / camera.pixel_pitch() + 0.5) as i64;
    let m = m.max(1);
    // Reference lens: the paired lens nearest the middle of the array; its
    // exact straight-behind pixels fix the offsets of the whole grid.
    let mid = (camera.lenses() / 2).clamp(lens_range.0, lens_range.1);
    let base = {
        let t = mid as i64;
        // First pixel of the reference lens' cell, unclamped to the sensor.
        let v0 = first_pixel_of_cell(camera, t);
        v0 - m * t
    };
    let n_s = camera.pixels() as i64;
    let n_p = camera.lenses() as i64;
    // Offset j has cameras when some lens t puts a pixel j + m t on the
    // sensor. Work is O(min(m, n_s)): with more pixels per lens than pixels
    // (a huge pitch ratio), the candidates are the offsets of the pixels.
    let has_pixels = |j: i64| {
        let lo = div_ceil(-j, m).max(0);
        let hi = (n_s - 1 - j).div_euclid(m).min(n_p - 1);
        lo <= hi
    };
    let mut offsets: Vec<i64> = if m <= n_s {
        (base..base + m).filter(|&j| has_pixels(j)).collect()
    } else {
        (0..n_s)
            .map(|v| base + (v - base).rem_euclid(m))
            .filter(|&j| has_pixels(j))
            .collect()
    };
    offsets.sort_unstable();
    offsets.dedup();
    AfocalGrid { m, base, offsets }
}

/// First pixel (any integer index) whose centre is at or after the lower edge
/// of lens `t`'s cell.
fn first_pixel_of_cell(camera: &Camera, t: i64) -> i64 {
    let lower = camera.lens_centre_i(t) - 0.5 * camera.mla_pitch();
    let c_s = (camera.pixels() as f64 - 1.0) * 0.5;
    let mut v = {
        use crate::float::Float;
        (lower / camera.pixel_pitch() + c_s).floor_() as i64
    };
    for _ in 0..4 {
        if pairing::cell_of_pixel(camera, v) < t {
            v += 1;
        } else if pairing::cell_of_pixel(camera, v - 1) >= t {
            v -= 1;
        } else {
            break;
        }
    }
    v
}

/// The main-lens part of the ECA: everything that changes when the main lens
/// moves.
#[derive(Clone, Debug)]
pub(crate) struct MainSide {
    /// Closed-form terms (only with a main lens).
    pub terms: Option<Terms>,
    /// The main-optics matrix (identity without a main lens).
    pub matrix: Transform,
    /// z of the exit principal plane of the main optics (0 without one: the
    /// DMU plane), the reference for real/virtual.
    pub exit_z: f64,
    /// The depth of field shared by all cameras.
    pub dof: DepthOfField,
    /// Plane report (Table II).
    pub planes: PlaneReport,
}

/// Where the main lens is relative to the planes it could image to infinity
/// (the columns of the paper's Table II).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum LensPosition {
    /// One focal length from the MLA plane P (`H_z = f_H`): P_W at infinity.
    ImagesMla,
    /// One focal length from the pixel-image plane Q': Q_W at infinity.
    ImagesPixelImage,
    /// Neither.
    Neither,
    /// There is no main lens.
    NoMainLens,
}

impl LensPosition {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            LensPosition::ImagesMla => "images-mla",
            LensPosition::ImagesPixelImage => "images-pixel-image",
            LensPosition::Neither => "neither",
            LensPosition::NoMainLens => "no-main-lens",
        }
    }
}

/// One image plane in the plane report.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlaneInfo {
    /// Where it lies.
    pub z: PlaneZ,
    /// Real, virtual or at infinity.
    pub nature: Nature,
    /// Whether it is the main lens' front focal plane (Q_W of an afocal
    /// camera, whatever `H_z`).
    pub front_focal: bool,
}

impl PlaneInfo {
    /// The letter of the paper's Table II: `R`, `V`, `F` or `∞`.
    pub fn table_ii_letter(&self) -> &'static str {
        if self.front_focal {
            "F"
        } else {
            match self.nature {
                Nature::Real => "R",
                Nature::Virtual => "V",
                Nature::AtInfinity => "∞",
            }
        }
    }

    /// `front-focal`, `real`, `virtual` or `infinity`.
    pub fn class_str(&self) -> &'static str {
        if self.front_focal {
            "front-focal"
        } else {
            self.nature.as_str()
        }
    }
}

/// The plane classification of the paper's Table II for one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlaneReport {
    /// Galilean, afocal or Keplerian.
    pub configuration: Configuration,
    /// Which plane the main lens images to infinity, if any.
    pub lens_position: LensPosition,
    /// The micro-lens image plane.
    pub p_w: PlaneInfo,
    /// The pixel image plane.
    pub q_w: PlaneInfo,
    /// z of the main lens' front (object-side) focal plane.
    pub front_focal_plane: Option<f64>,
}

/// The Equivalent Camera Array of a micro-lens camera.
#[derive(Clone, Debug)]
pub struct Eca {
    pub(crate) sensor: SensorSide,
    pub(crate) main: MainSide,
}

impl Eca {
    /// Builds the ECA of a validated camera.
    pub fn new(camera: &Camera) -> Eca {
        Eca::from_sensor_side(SensorSide::new(camera))
    }

    /// Builds the ECA from a sensor side already paired and grouped.
    pub fn from_sensor_side(sensor: SensorSide) -> Eca {
        let main = main_side(&sensor);
        Eca { sensor, main }
    }

    /// The same ECA with the main lens at `position`; reuses the sensor side.
    pub fn with_main_lens_position(&self, position: f64) -> Result<Eca, SpecError> {
        let camera = self.sensor.camera.with_main_lens_position(position)?;
        let sensor = SensorSide {
            camera,
            kind: self.sensor.kind,
            lens_range: self.sensor.lens_range,
            afocal: self.sensor.afocal.clone(),
            no_qw: self.sensor.no_qw,
            layouts: self.sensor.layouts.clone(),
            lens_inputs: self.sensor.lens_inputs.clone(),
        };
        Ok(Eca::from_sensor_side(sensor))
    }

    /// The same ECA with the layout of every camera (its lens and pixels, or
    /// its pixel offset and lenses: the pairing, which does not depend on the
    /// main lens) computed once and kept, `O(cameras)` memory. ECAs made from
    /// it by [`Eca::with_main_lens_position`] share the table, so a sweep
    /// pairs once instead of at every position ([`Eca::sweep`] does this).
    /// The cameras are the same, bit for bit.
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// let kept = eca.with_layout_table().with_main_lens_position(90.0)?;
    /// let fresh = eca.with_main_lens_position(90.0)?;
    /// assert!(kept.cameras().eq(fresh.cameras()));
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn with_layout_table(&self) -> Eca {
        let mut eca = self.clone();
        if eca.sensor.layouts.is_none() {
            let table: Vec<Layout> = (0..self.len()).filter_map(|i| self.layout(i)).collect();
            // Every index has a layout for a validated camera; keep the
            // table only when that holds, so that indices stay aligned.
            if table.len() == self.len() {
                eca.sensor.lens_inputs =
                    closed_form::LensInputs::new(&self.sensor.camera, &table).map(Arc::new);
                eca.sensor.layouts = Some(table.into());
            }
        }
        eca
    }

    /// Whether an exact ECA exists, in O(1) (see [`Eca::existence`] for the
    /// report, which counts the unpaired pixels in O(n_p)).
    pub fn is_exact(&self) -> bool {
        self.sensor.no_qw.is_none()
    }

    /// Whether an exact ECA exists (paper Sec. VII-A). A Q_W-centred afocal
    /// camera with a non-integer number of pixels per micro-lens has none:
    /// the pixels at one offset behind different lenses image to different
    /// apertures on Q_W. Its P_W-centred cameras (exact, one per micro-lens)
    /// are built instead and this says so.
    ///
    /// ```
    /// let mut spec = eca_core::CameraSpec::table_i_afocal();
    /// spec.mla.pitch = 0.1377; // 15.3 pixels per lens
    /// let eca = eca_core::Eca::new(&spec.validate()?);
    /// assert!(!eca.existence().exact);
    /// assert_eq!(eca.kind(), eca_core::EcaKind::AfocalPw);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn existence(&self) -> Existence {
        let c = &self.sensor.camera;
        let paired: u64 = (self.sensor.lens_range.0..=self.sensor.lens_range.1)
            .filter_map(|t| pairing::pixel_range_of_lens(c, t))
            .map(|(a, b)| (b - a + 1) as u64)
            .sum();
        let unpaired_pixels = (c.pixels() as u64).saturating_sub(paired) as u32;
        match self.sensor.no_qw {
            None => Existence {
                exact: true,
                conflicting_pixels: 0,
                unpaired_pixels,
                issue: None,
            },
            Some(ratio) => Existence {
                exact: false,
                conflicting_pixels: 0,
                unpaired_pixels,
                issue: Some(ExistenceIssue::NonIntegerPitchRatio { ratio }),
            },
        }
    }

    /// The camera description.
    pub fn camera_spec(&self) -> &Camera {
        &self.sensor.camera
    }

    /// The sensor side (pairing and grouping).
    pub fn sensor_side(&self) -> &SensorSide {
        &self.sensor
    }

    /// Which ECA this is.
    pub fn kind(&self) -> EcaKind {
        self.sensor.kind
    }

    /// Number of virtual cameras.
    pub fn len(&self) -> usize {
        self.sensor.len()
    }

    /// Whether there are no virtual cameras (never for a validated camera).
    pub fn is_empty(&self) -> bool {
        self.sensor.is_empty()
    }

    /// Virtual camera `index` with all its properties, or `None` past the
    /// end. Uses the closed form when a main lens is present (proven equal to
    /// the matrix path by the test suite), the matrix path otherwise.
    pub fn camera(&self, index: usize) -> Option<VirtualCamera> {
        self.camera_selected(index, Properties::ALL)
    }

    /// Virtual camera `index` computed by the given method. The closed form
    /// falls back to the matrix path when it does not apply (no main lens).
    pub fn camera_with(&self, index: usize, method: Method) -> Option<VirtualCamera> {
        if index >= self.len() {
            return None;
        }
        let layout = self.layout(index)?;
        match (method, &self.main.terms) {
            (Method::ClosedForm, Some(terms)) => {
                Some(terms.camera(self, index as u32, layout, Properties::ALL))
            }
            (Method::Compensated, Some(terms)) => {
                Some(terms.camera_compensated(self, index as u32, layout, Properties::ALL))
            }
            _ => Some(matrix::camera(self, index as u32, layout)),
        }
    }

    /// Virtual camera `index` with the properties `props` computed and the
    /// others NaN ([`Properties`]), or `None` past the end: what a front end
    /// asks for when it shows only some columns. The default path skips the
    /// values it is not asked for (no arc tangent without an angle); the
    /// matrix path computes the whole camera.
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca, properties::Properties};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// let c = eca.camera_selected(10, Properties::CENTRE).unwrap();
    /// assert_eq!(c.centre, eca.camera(10).unwrap().centre);
    /// assert!(c.angle_of_view.is_nan());
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn camera_selected(&self, index: usize, props: Properties) -> Option<VirtualCamera> {
        if index >= self.len() {
            return None;
        }
        let layout = self.layout(index)?;
        Some(match &self.main.terms {
            Some(terms) => terms.camera(self, index as u32, layout, props),
            None => matrix::camera(self, index as u32, layout).keep(props),
        })
    }

    /// Whether the default path computes camera `index` by the filtered
    /// `f64` evaluation with its certified error bound (`true`), or falls
    /// back to the compensated evaluation (`false`: the bound could exceed
    /// 2 ulps, or the camera is not a focused closed-form camera); `None`
    /// past the end. A diagnostic: the accuracy report counts it.
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// assert!((0..eca.len()).all(|i| eca.is_filtered(i) == Some(true)));
    /// // Afocal cameras are computed by the compensated evaluation.
    /// let afocal = Eca::new(&CameraSpec::table_i_afocal().validate()?);
    /// assert_eq!(afocal.is_filtered(0), Some(false));
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn is_filtered(&self, index: usize) -> Option<bool> {
        if index >= self.len() {
            return None;
        }
        let layout = self.layout(index)?;
        Some(
            self.main
                .terms
                .as_ref()
                .is_some_and(|t| t.is_filtered(layout)),
        )
    }

    /// All virtual cameras with every property, in index order: computed
    /// lazily, a block of cameras at a time (the focused cameras' filtered
    /// evaluation over the block, as [`Eca::fill_columns`] does); each is
    /// [`Eca::camera`]'s, bit for bit.
    pub fn cameras(&self) -> impl Iterator<Item = VirtualCamera> + '_ {
        self.cameras_selected(Properties::ALL)
    }

    /// All virtual cameras with the properties `props` computed and the
    /// others NaN, in index order, a block at a time as [`Eca::cameras`]:
    /// each is [`Eca::camera_selected`]'s, bit for bit.
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca, properties::Properties};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// let centres: Vec<f64> = eca
    ///     .cameras_selected(Properties::CENTRE)
    ///     .map(|c| c.centre.on_plane())
    ///     .collect();
    /// assert_eq!(centres[7], eca.camera(7).unwrap().centre.on_plane());
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn cameras_selected(&self, props: Properties) -> impl Iterator<Item = VirtualCamera> + '_ {
        let mut block: Vec<VirtualCamera> = Vec::with_capacity(closed_form::BLOCK);
        let mut at = 0;
        let mut next = 0;
        // Blocks are tried while they take cameras: not for the pixel-offset
        // cameras of a Q_W-centred afocal ECA, nor after a block took none.
        let mut blocks = self.sensor.afocal.is_none();
        core::iter::from_fn(move || {
            while at == block.len() {
                if next >= self.len() {
                    return None;
                }
                block.clear();
                at = 0;
                let want = (self.len() - next).min(closed_form::BLOCK);
                let done = match &self.main.terms {
                    Some(t) if blocks => t.cameras_block(self, next, want, props, &mut block),
                    _ => 0,
                };
                if done == 0 {
                    blocks = false;
                    // Not a block of focused cameras: this one alone.
                    block.extend(self.camera_selected(next, props));
                    next += 1;
                } else {
                    next += done;
                }
            }
            at += 1;
            Some(block[at - 1])
        })
    }

    /// The depth of field, common to all cameras of the ECA (paper Sec. V-D).
    pub fn depth_of_field(&self) -> DepthOfField {
        self.main.dof
    }

    /// The plane classification (paper Table II).
    pub fn planes(&self) -> PlaneReport {
        self.main.planes
    }

    /// The main-optics matrix `L_main` (identity without a main lens).
    pub fn main_matrix(&self) -> Transform {
        self.main.matrix
    }

    /// The matrix `L_DMU` of micro-lens `t` (a thin lens centred on `x_t`).
    pub fn dmu_matrix(&self, t: u32) -> Transform {
        let c = &self.sensor.camera;
        Lens {
            focal_length: c.mla_focal_length(),
            axis_x: c.lens_centre(t),
            principal_plane_z: 0.0,
            principal_plane_separation: 0.0,
        }
        .matrix()
    }

    /// The two-aperture element of pixel `v` and its lens, through the
    /// general optical-train path; `None` for an unpaired pixel.
    pub fn element(&self, v: u32) -> Option<TwoApertureElement> {
        let c = &self.sensor.camera;
        if v >= c.pixels() {
            return None;
        }
        let t = match &self.sensor.afocal {
            // Lens t owns pixels m t + base ..= m t + base + m - 1.
            Some(g) => {
                let t = (v as i64 - g.base).div_euclid(g.m);
                u32::try_from(t).ok().filter(|&t| t < c.lenses())?
            }
            None => c.lens_of_pixel(v)?,
        };
        Some(matrix::element(self, t, v))
    }

    /// The two-aperture elements `(lens, pixel)` of camera `index`, in
    /// ascending order of its virtual pixels (empty past the end).
    pub fn camera_elements(&self, index: usize) -> impl Iterator<Item = (u32, u32)> + '_ {
        let layout = if index < self.len() {
            self.layout(index)
        } else {
            None
        };
        let (a, b) = match layout {
            Some(Layout::MicroLens { v_lo, v_hi, .. }) => (v_lo, v_hi + 1),
            Some(Layout::PixelOffset { t_lo, t_hi, .. }) => (t_lo, t_hi + 1),
            None => (0, 0),
        };
        (a..b).map(move |k| match layout {
            Some(Layout::MicroLens { t, .. }) => (t, k),
            Some(Layout::PixelOffset { j, m, .. }) => (k, (m * k as i64 + j) as u32),
            None => (0, 0),
        })
    }

    /// The two-aperture element of lens `t` and pixel `v` (whether or not
    /// they are paired), through the general optical-train path.
    pub fn element_of(&self, t: u32, v: u32) -> TwoApertureElement {
        matrix::element(self, t, v)
    }

    /// The signed object-space pitches `(D_p, D_s)`: micro-lens images per +1
    /// lens index on P_W and pixel images per +1 pixel index on Q_W (slope
    /// pitches on a plane at infinity).
    pub fn pitches(&self) -> (f64, f64) {
        match &self.main.terms {
            Some(t) => (t.d_p(), t.d_s()),
            None => matrix::pitches(self),
        }
    }

    #[inline]
    pub(crate) fn layout(&self, index: usize) -> Option<Layout> {
        if let Some(table) = &self.sensor.layouts {
            return table.get(index).copied();
        }
        match &self.sensor.afocal {
            Some(g) => {
                let j = *g.offsets.get(index)?;
                let (t_lo, t_hi) = self.sensor.lenses_of_offset(j)?;
                Some(Layout::PixelOffset {
                    j,
                    m: g.m,
                    t_lo,
                    t_hi,
                })
            }
            None => {
                let t = self.sensor.lens_range.0 + index as u32;
                let (v_lo, v_hi) = self.sensor.pixels_of_lens(t)?;
                Some(Layout::MicroLens { t, v_lo, v_hi })
            }
        }
    }
}

/// What a camera is made of, independent of the main lens.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Layout {
    /// Camera of micro-lens `t` with pixels `v_lo..=v_hi`.
    MicroLens { t: u32, v_lo: u32, v_hi: u32 },
    /// Camera of pixel offset `j` (pixels `m t + j`) over lenses
    /// `t_lo..=t_hi`.
    PixelOffset {
        j: i64,
        m: i64,
        t_lo: u32,
        t_hi: u32,
    },
}

fn main_side(sensor: &SensorSide) -> MainSide {
    let c = &sensor.camera;
    match c.main_lens() {
        Some(m) => {
            let lens = m.lens();
            let terms = Terms::new(c, m);
            let dof = terms.depth_of_field(sensor.kind);
            let planes = terms.plane_report(c);
            MainSide {
                terms: Some(terms),
                matrix: lens.matrix(),
                exit_z: lens.exit_plane_z(),
                dof,
                planes,
            }
        }
        None => {
            let (dof, planes) = matrix::no_main_lens_config(c, sensor.kind);
            MainSide {
                terms: None,
                matrix: Transform::IDENTITY,
                exit_z: 0.0,
                dof,
                planes,
            }
        }
    }
}

impl Eca {
    /// The continuous, unclamped camera family (see [`Family`]).
    pub fn family(&self) -> Family {
        let m = self.sensor.afocal.as_ref().map_or(1, |g| g.m);
        match &self.main.terms {
            Some(t) => t.family(self.kind(), m),
            None => matrix::family(self, m),
        }
    }

    /// Rounding residual of the camera-centre plane's z (0 when unknown).
    pub(crate) fn centre_plane_residual(&self) -> f64 {
        self.main
            .terms
            .as_ref()
            .map_or(0.0, |t| t.centre_residual(self.kind()))
    }

    /// The family parameter `τ` of camera `index` (lens index for micro-lens
    /// cameras, pixel offset for afocal Q_W cameras).
    pub fn family_tau(&self, index: usize) -> f64 {
        match &self.sensor.afocal {
            Some(g) => g.offsets.get(index).copied().unwrap_or(0) as f64,
            None => (self.sensor.lens_range.0 as usize + index) as f64,
        }
    }
}

#[cfg(test)]
mod tests {

    /// The afocal offsets from the pixels (when a lens spans more pixels
    /// than the sensor has) equal a scan of every offset.
    #[test]
    fn afocal_offsets_from_the_pixels_equal_a_full_scan() {
        for (ratio, pixels, lenses, shift) in
            [(50, 20, 3, 0.0), (7, 5, 9, 0.013), (64, 63, 2, -0.2)]
        {
            let mut s = CameraSpec::table_i_afocal();
            s.mla.pitch = s.sensor.pixel_pitch * ratio as f64;
            s.sensor.pixels = pixels;
            s.mla.lenses = lenses;
            s.mla.shift = shift;
            let Ok(c) = s.validate() else { continue };
            let g = afocal_grid(&c, c.paired_lens_range().unwrap());
            let (n_s, n_p, m) = (c.pixels() as i64, c.lenses() as i64, g.m);
            let scan: Vec<i64> = (g.base..g.base + m)
                .filter(|&j| div_ceil(-j, m).max(0) <= (n_s - 1 - j).div_euclid(m).min(n_p - 1))
                .collect();
            assert_eq!(
                g.offsets, scan,
                "ratio {ratio}, {pixels} pixels, {lenses} lenses"
            );
            assert!(!scan.is_empty());
        }
    }
    use super::*;
    use crate::homogeneous::Position;
    use crate::spec::CameraSpec;

    fn no_nan(c: &VirtualCamera) -> bool {
        let vals = [
            c.centre.on_plane(),
            c.aperture_pitch,
            c.sensor.centre,
            c.sensor.min,
            c.sensor.max,
            c.sensor.pixel_pitch,
            c.view_direction,
            c.angle_of_view,
            c.depth_of_field.near.to_f64(),
            c.depth_of_field.far.to_f64(),
            c.depth_of_field.total.to_f64(),
        ];
        vals.iter().all(|v| !v.is_nan())
    }

    #[test]
    fn without_a_main_lens_the_mla_is_the_camera_array() {
        let mut spec = CameraSpec::table_i_focused();
        spec.main_lens = None;
        let eca = Eca::new(&spec.validate().unwrap());
        assert_eq!(eca.len(), 273);
        let c = eca.camera(0).unwrap();
        assert!(no_nan(&c));
        let Position::Finite { x, z } = c.centre else {
            panic!("finite centre expected")
        };
        assert_eq!(z, 0.0);
        assert_eq!(x, eca.camera_spec().lens_centre(0));
        // Keplerian: the pixel images are real, b f_p / (b - f_p) = 2.1 mm.
        let zq = c.sensor.plane.finite().unwrap();
        assert!((zq - 2.1).abs() < 1e-12);
        assert_eq!(eca.planes().lens_position, LensPosition::NoMainLens);

        let mut afocal = CameraSpec::table_i_afocal();
        afocal.main_lens = None;
        let eca = Eca::new(&afocal.validate().unwrap());
        assert_eq!(eca.len(), 15);
        for c in eca.cameras() {
            assert!(no_nan(&c));
            assert!(matches!(c.centre, Position::AtInfinity { .. }));
            assert_eq!(c.angle_of_view, 0.0);
        }
    }

    #[test]
    fn selected_properties_equal_the_whole_camera() {
        // Every subset of the properties, every camera, focused (the
        // filtered path), afocal and P_W-centred afocal (the compensated
        // one) and a camera without a main lens (the matrix path), at
        // positions that include P_W at infinity: the asked fields are the
        // whole camera's, bit for bit; the others are NaN.
        let mut pw = CameraSpec::table_i_afocal();
        pw.eca.afocal_centre = AfocalCentre::Pw;
        let mut no_main = CameraSpec::table_i_focused();
        no_main.main_lens = None;
        let props = [
            Properties::CENTRE,
            Properties::SENSOR,
            Properties::VIEW_DIRECTION,
            Properties::ANGLE_OF_VIEW,
        ];
        for spec in [
            CameraSpec::table_i_focused(),
            CameraSpec::table_i_afocal(),
            pw,
            no_main,
        ] {
            let base = Eca::new(&spec.validate().unwrap());
            let positions: &[f64] = if base.main.terms.is_some() {
                &[80.0, 100.0, 150.0]
            } else {
                &[]
            };
            let ecas: Vec<Eca> = core::iter::once(base.clone())
                .chain(
                    positions
                        .iter()
                        .map(|&h| base.with_main_lens_position(h).unwrap()),
                )
                .collect();
            for eca in &ecas {
                for mask in 0..16u8 {
                    let p = props
                        .iter()
                        .enumerate()
                        .filter(|(k, _)| mask & (1 << k) != 0)
                        .fold(Properties::NONE, |a, (_, &b)| a | b);
                    for i in 0..eca.len() {
                        let all = eca.camera(i).unwrap();
                        let got = eca.camera_selected(i, p).unwrap();
                        let same = |a: f64, b: f64, asked: bool| {
                            if asked {
                                a.to_bits() == b.to_bits()
                            } else {
                                b.is_nan()
                            }
                        };
                        let (ca, cg) = (all.centre.on_plane(), got.centre.on_plane());
                        assert!(same(ca, cg, p.contains(Properties::CENTRE)), "{i} {mask}");
                        assert_eq!(all.centre.plane(), got.centre.plane());
                        for (a, b) in [
                            (all.sensor.centre, got.sensor.centre),
                            (all.sensor.min, got.sensor.min),
                            (all.sensor.max, got.sensor.max),
                        ] {
                            assert!(same(a, b, p.contains(Properties::SENSOR)), "{i} {mask}");
                        }
                        assert!(same(
                            all.view_direction,
                            got.view_direction,
                            p.contains(Properties::VIEW_DIRECTION)
                        ));
                        assert!(same(
                            all.angle_of_view,
                            got.angle_of_view,
                            p.contains(Properties::ANGLE_OF_VIEW)
                        ));
                        assert_eq!(
                            (
                                all.index,
                                all.aperture,
                                all.aperture_pitch,
                                all.depth_of_field
                            ),
                            (
                                got.index,
                                got.aperture,
                                got.aperture_pitch,
                                got.depth_of_field
                            )
                        );
                        assert_eq!(
                            (all.sensor.plane, all.sensor.pixels, all.sensor.pixel_pitch),
                            (got.sensor.plane, got.sensor.pixels, got.sensor.pixel_pitch)
                        );
                        if mask == 15 {
                            assert_eq!(got, all);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_filtered_and_compensated_paths_agree_within_four_ulps() {
        // On the Table I focused camera over a sweep: every camera the
        // filter certifies is within 4 ulps of the compensated evaluation
        // in every property (each within 2 ulps of exact, which the stress
        // tests check against the exact reference); the others are the
        // compensated camera itself.
        fn ulps(a: f64, b: f64) -> u64 {
            let o = |x: f64| {
                let i = x.to_bits() as i64;
                if i < 0 { i64::MIN - i } else { i }
            };
            (o(a) as i128 - o(b) as i128).unsigned_abs() as u64
        }
        let base = Eca::new(&CameraSpec::table_i_focused().validate().unwrap()).sweep_base();
        let mut filtered = 0;
        for k in 0..200 {
            let eca = base.with_main_lens_position(81.0 + 0.6 * k as f64).unwrap();
            for i in 0..eca.len() {
                let a = eca.camera(i).unwrap();
                let b = eca.camera_with(i, Method::Compensated).unwrap();
                if eca.is_filtered(i) != Some(true) {
                    assert_eq!(a, b);
                    continue;
                }
                filtered += 1;
                for (x, y) in [
                    (a.centre.on_plane(), b.centre.on_plane()),
                    (a.sensor.centre, b.sensor.centre),
                    (a.sensor.min, b.sensor.min),
                    (a.sensor.max, b.sensor.max),
                    (a.view_direction, b.view_direction),
                    (a.angle_of_view, b.angle_of_view),
                ] {
                    assert!(ulps(x, y) <= 4, "H {k} camera {i}: {x:e} vs {y:e}");
                }
            }
        }
        assert!(filtered > 200 * 270, "{filtered}");
    }

    #[test]
    fn closed_form_matches_matrix_path_on_table_i() {
        for spec in [CameraSpec::table_i_focused(), CameraSpec::table_i_afocal()] {
            let eca = Eca::new(&spec.validate().unwrap());
            for i in 0..eca.len() {
                let a = eca.camera_with(i, Method::ClosedForm).unwrap();
                let b = eca.camera_with(i, Method::Matrix).unwrap();
                let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-10;
                assert!(
                    close(a.centre.on_plane(), b.centre.on_plane()),
                    "{i}: {:?} vs {:?}",
                    a.centre,
                    b.centre
                );
                assert!(close(a.sensor.min, b.sensor.min));
                assert!(close(a.sensor.max, b.sensor.max));
                assert!(close(a.sensor.pixel_pitch, b.sensor.pixel_pitch));
                assert!(close(a.aperture_pitch, b.aperture_pitch));
                assert!(close(a.view_direction, b.view_direction));
                assert!(close(a.angle_of_view, b.angle_of_view));
                assert_eq!(a.depth_of_field.status, b.depth_of_field.status);
                assert!(close(
                    a.depth_of_field.near.to_f64(),
                    b.depth_of_field.near.to_f64()
                ));
                assert_eq!(a.sensor.pixels, b.sensor.pixels);
            }
        }
    }

    #[test]
    fn elements_of_cameras_are_consistent() {
        let eca = Eca::new(&CameraSpec::table_i_afocal().validate().unwrap());
        let mut seen = 0;
        for i in 0..eca.len() {
            for (t, v) in eca.camera_elements(i) {
                let e = eca.element(v).unwrap();
                assert_eq!((e.lens, e.pixel), (t, v));
                seen += 1;
            }
        }
        assert_eq!(seen, 4095);
    }
}
