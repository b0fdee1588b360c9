//! Per-camera properties of the ECA (paper Sec. III-B and V-D; definitions
//! of docs/model.md): the virtual camera's centre, virtual sensor, pitches,
//! view direction, angle of view and depth of field.
//!
//! All positions follow one rule: on a finite plane a transversal value is an
//! `x` in mm; on a plane at infinity it is a slope `dx/dz` (and a pitch is a
//! slope pitch). Angles are radians from +z, positive toward +x.

use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Sub};

use crate::float::Float;
use crate::homogeneous::{ExtReal, HPoint, Nature, PlaneZ, Position};
use crate::numeric::Dd;
use crate::optics::nature_after;

/// Which shared aperture defines a virtual camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CameraAperture {
    /// The image of micro-lens `t` (0-based) on P_W: focused cameras and the
    /// P_W-centred afocal ECA. The virtual pixels are pixel images on Q_W.
    MicroLens(u32),
    /// The common image on Q_W of every pixel at relative offset `j` behind
    /// its micro-lens (afocal, Q_W-centred). `j` is the pixel index minus
    /// `m·t` with `m` pixels per lens; the virtual pixels are micro-lens
    /// images on P_W.
    PixelOffset(i64),
}

/// Which per-camera properties to compute ([`crate::Eca::camera_selected`],
/// [`crate::AnyEca::camera_selected`]): a set, combined with `|`.
///
/// A camera's index, aperture, plane positions and natures, pitches, pixel
/// count and depth of field are always filled in (they cost nothing per
/// camera). The properties named here are the ones with a per-camera cost;
/// those not asked for are left as NaN, so that a front end computes only
/// what its columns show (the `eca` columns map to this set in one place,
/// `eca_io::tables::CameraColumn::properties`).
///
/// ```
/// use eca_core::properties::Properties;
/// let p = Properties::CENTRE | Properties::VIEW_DIRECTION;
/// assert!(p.contains(Properties::CENTRE));
/// assert!(!p.contains(Properties::SENSOR));
/// assert!(Properties::ALL.contains(p));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Properties(u8);

impl Properties {
    /// Nothing with a per-camera cost: index, aperture, planes, pitches,
    /// pixel count, depth of field.
    pub const NONE: Properties = Properties(0);
    /// The camera centre's transversal position (`centre`'s x or slope).
    pub const CENTRE: Properties = Properties(1);
    /// The virtual sensor's extent (`sensor.centre`, `min`, `max`).
    pub const SENSOR: Properties = Properties(2);
    /// The view direction.
    pub const VIEW_DIRECTION: Properties = Properties(4);
    /// The angle of view.
    pub const ANGLE_OF_VIEW: Properties = Properties(8);
    /// Every property.
    pub const ALL: Properties = Properties(15);

    /// Whether every property of `other` is in `self`.
    pub const fn contains(self, other: Properties) -> bool {
        self.0 & other.0 == other.0
    }

    /// Both sets.
    pub const fn union(self, other: Properties) -> Properties {
        Properties(self.0 | other.0)
    }
}

impl core::ops::BitOr for Properties {
    type Output = Properties;
    fn bitor(self, other: Properties) -> Properties {
        self.union(other)
    }
}

impl core::ops::BitOrAssign for Properties {
    fn bitor_assign(&mut self, other: Properties) {
        *self = self.union(other);
    }
}

/// The virtual sensor of a camera: the images of its virtual pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VirtualSensor {
    /// Plane of the virtual sensor (Q_W for micro-lens-centred cameras, P_W
    /// for pixel-offset cameras).
    pub plane: PlaneZ,
    /// Real, virtual or at infinity.
    pub nature: Nature,
    /// Centre of the extent (x in mm, or a slope when at infinity).
    pub centre: f64,
    /// Smaller edge of the extent (outer edge of the first or last pixel).
    pub min: f64,
    /// Larger edge of the extent.
    pub max: f64,
    /// Signed pitch of the virtual pixels per +1 step of the index of the
    /// element they image (pixel index for Q_W pixels: `D_s`; lens index for
    /// P_W pixels: `D_p`). Negative: the image is inverted.
    pub pixel_pitch: f64,
    /// Number of virtual pixels.
    pub pixels: u32,
    /// Index of the first element imaged (pixel `v` or lens `t`).
    pub first_element: u32,
}

/// The status of a depth of field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum DofStatus {
    /// Both limits finite.
    Finite,
    /// The far limit is at infinity (aperture image exactly one virtual
    /// pixel wide).
    Hyperfocal,
    /// Sharp everywhere except a gap around the camera centre; `near` and
    /// `far` are then the edges of that gap.
    Infinite,
}

impl DofStatus {
    /// Lower-case name (`finite`, `hyperfocal`, `infinite`).
    pub fn as_str(self) -> &'static str {
        match self {
            DofStatus::Finite => "finite",
            DofStatus::Hyperfocal => "hyperfocal",
            DofStatus::Infinite => "infinite",
        }
    }
}

/// Depth of field of a virtual camera (docs/model.md): a point is sharp when
/// the shadow of the camera aperture cast from it onto the virtual-sensor
/// plane is at most one virtual pixel wide (limits included).
///
/// * `Finite`: sharp between `near` (on the camera side of the sensor plane)
///   and `far` (beyond it); `total = |far - near|`.
/// * `Hyperfocal`: `far` is `±∞` (away from the camera); `total = ∞`.
/// * `Infinite`: sharp everywhere except the open gap between `near` and
///   `far`, which contains the camera centre; `total = ∞`.
///
/// When the camera centre or the sensor is at infinity, the limit toward
/// smaller z is reported as `near`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DepthOfField {
    /// Near limit (z, mm): for the finite and hyperfocal status the limit
    /// between the virtual sensor and the camera centre; for the infinite
    /// status the lower z of the gap of unsharpness around the centre
    /// (`near < far`, whether the virtual sensor is finite or at infinity).
    pub near: ExtReal,
    /// Far limit (z, mm), `±∞` when hyperfocal; for the infinite status the
    /// upper z of the gap.
    pub far: ExtReal,
    /// Total extent (mm), `+∞` unless finite.
    pub total: ExtReal,
    /// Finite, hyperfocal or infinite.
    pub status: DofStatus,
}

impl DepthOfField {
    /// Whether points at infinity are in the depth of field.
    pub fn contains_infinity(&self) -> bool {
        match self.status {
            DofStatus::Finite => false,
            DofStatus::Hyperfocal | DofStatus::Infinite => true,
        }
    }
}

impl DepthOfField {
    /// The out-of-focus gap `(near, far)` when the status is infinite.
    pub fn gap(&self) -> Option<(f64, f64)> {
        match (self.status, self.near, self.far) {
            (DofStatus::Infinite, ExtReal::Finite(a), ExtReal::Finite(b)) => Some((a, b)),
            _ => None,
        }
    }

    /// Whether the axial depth `z` is inside the depth of field (limits
    /// included). `None` for `z` undefined.
    pub fn contains(&self, z: f64) -> bool {
        let (a, b) = (self.near.to_f64(), self.far.to_f64());
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        match self.status {
            DofStatus::Finite | DofStatus::Hyperfocal => lo <= z && z <= hi,
            DofStatus::Infinite => !(lo < z && z < hi),
        }
    }
}

/// Where a camera's aperture and pixels lie, as the depth-of-field
/// computation needs them. Widths are lengths on finite planes and slope
/// widths on planes at infinity.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DofInput {
    /// z of the camera centre plane, `None` at infinity.
    pub centre_z: Option<Dd>,
    /// Aperture width `A` (> 0).
    pub aperture: Dd,
    /// z of the virtual-sensor plane, `None` at infinity.
    pub sensor_z: Option<Dd>,
    /// Virtual pixel width `p` (> 0).
    pub pixel: Dd,
    /// Exact sign of `A - p` when both planes are finite.
    pub a_minus_p: Ordering,
}

/// The depth of field from its geometric input (docs/model.md).
///
/// With `L = z_c - z_s` and `d = z - z_s`, the shadow condition
/// `A |d| ≤ p |d - L|` has boundaries `d = pL/(A+p)` (near) and
/// `d = -pL/(A-p)` (far); `A = p` is the hyperfocal case and `A < p` the
/// infinite one. A camera at infinity with angular aperture `a` gives
/// `|d| ≤ p/a`; a sensor at infinity with angular pixel `p_s` gives the gap
/// `|z - z_c| < A/p_s`.
pub(crate) fn depth_of_field(inp: DofInput) -> DepthOfField {
    let two = Dd::from_f64(2.0);
    match (inp.centre_z, inp.sensor_z) {
        (Some(zc), Some(zs)) => {
            let l = zc.sub(zs);
            let p = inp.pixel;
            let a = inp.aperture;
            let near = zs.add(p.mul(l).div(a.add(p)));
            match inp.a_minus_p {
                Ordering::Greater => {
                    let amp = a.sub(p);
                    let far = zs.sub(p.mul(l).div(amp));
                    // |far - near| = 2 A p |L| / ((A - p)(A + p)), no cancellation.
                    let total = two
                        .mul(a)
                        .mul(p)
                        .mul(l.abs())
                        .div(amp.mul(a.add(p)))
                        .to_f64();
                    DepthOfField {
                        near: ExtReal::Finite(near.to_f64()),
                        far: ExtReal::Finite(far.to_f64()),
                        total: ExtReal::Finite(total),
                        status: DofStatus::Finite,
                    }
                }
                Ordering::Equal => DepthOfField {
                    near: ExtReal::Finite(zs.add(l.mul_f64(0.5)).to_f64()),
                    far: ExtReal::infinity_toward(-l.hi),
                    total: ExtReal::PosInfinity,
                    status: DofStatus::Hyperfocal,
                },
                Ordering::Less => {
                    // The gap of unsharpness around the centre, lower z
                    // first: the same order as with the sensor at infinity,
                    // which has no side to order by.
                    let far = zs.add(p.mul(l).div(p.sub(a)));
                    let (n, f) = (near.to_f64(), far.to_f64());
                    let (lo, hi) = if f < n { (f, n) } else { (n, f) };
                    DepthOfField {
                        near: ExtReal::Finite(lo),
                        far: ExtReal::Finite(hi),
                        total: ExtReal::PosInfinity,
                        status: DofStatus::Infinite,
                    }
                }
            }
        }
        (None, Some(zs)) => {
            let half = inp.pixel.div(inp.aperture);
            DepthOfField {
                near: ExtReal::Finite(zs.sub(half).to_f64()),
                far: ExtReal::Finite(zs.add(half).to_f64()),
                total: ExtReal::Finite(half.mul(two).to_f64()),
                status: DofStatus::Finite,
            }
        }
        (Some(zc), None) => {
            let half = inp.aperture.div(inp.pixel);
            DepthOfField {
                near: ExtReal::Finite(zc.sub(half).to_f64()),
                far: ExtReal::Finite(zc.add(half).to_f64()),
                total: ExtReal::PosInfinity,
                status: DofStatus::Infinite,
            }
        }
        // Both planes at infinity cannot happen for an imaging main lens
        // (the two planes are images of distinct planes); report the only
        // consistent answer, sharp everywhere.
        (None, None) => DepthOfField {
            near: ExtReal::NegInfinity,
            far: ExtReal::PosInfinity,
            total: ExtReal::PosInfinity,
            status: DofStatus::Infinite,
        },
    }
}

/// One virtual camera of the ECA with its per-camera properties.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct VirtualCamera {
    /// Index in the ECA (focused: by micro-lens; afocal Q_W: by ascending
    /// pixel offset).
    pub index: u32,
    /// The shared aperture that defines the camera.
    pub aperture: CameraAperture,
    /// Camera centre, or its direction when at infinity.
    pub centre: Position,
    /// Nature of the centre plane.
    pub centre_nature: Nature,
    /// Signed pitch of the aperture images that serve as camera apertures,
    /// per +1 step of the element index (`D_p` for micro-lens cameras, `D_s`
    /// for pixel-offset cameras); its magnitude is the aperture width.
    pub aperture_pitch: f64,
    /// The virtual sensor.
    pub sensor: VirtualSensor,
    /// View direction (rad): angle of the line from the centre to the centre
    /// of the virtual-sensor extent.
    pub view_direction: f64,
    /// Angle of view (rad, ≥ 0): angle at the centre subtended by the outer
    /// edges of the first and last virtual pixel; 0 for a camera at infinity.
    pub angle_of_view: f64,
    /// Depth of field.
    pub depth_of_field: DepthOfField,
}

/// A real camera that samples the same rays as a virtual camera (paper
/// Sec. VII-A): the ECA fixes each camera's centre, aperture and object-side
/// pixel footprint, not its focal length. Given a focal length `f`, a thin
/// lens of that focal length at the camera centre, with the aperture of the
/// virtual camera, images the virtual-sensor plane onto a sensor at
/// `sensor_distance` behind it, whose pixels are `pixel_pitch` apart.
///
/// With `D = z_sensor − z_centre` (the virtual-sensor plane's signed distance
/// from the centre): `s = f D / (D − f)` and pitch `−s d / D` for a virtual
/// pixel pitch `d` (`s = f` and `−f d` for a slope pitch when the virtual
/// sensor is at infinity). The camera is realisable when `s > 0` (finite):
/// with `0 < D ≤ f` the sensor would have to be virtual or at infinity.
///
/// ```
/// use eca_core::{CameraSpec, Eca};
/// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
/// let phys = eca.camera(0).unwrap().physical(10.0).expect("a finite centre");
/// assert!(phys.realisable);
/// # Ok::<(), eca_core::SpecError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PhysicalCamera {
    /// The chosen focal length (mm).
    pub focal_length: f64,
    /// Lens (camera centre) x and z (mm).
    pub centre: (f64, f64),
    /// Aperture (lens) diameter: the virtual camera's aperture width (mm).
    pub aperture: f64,
    /// f-number `f / aperture`.
    pub f_number: f64,
    /// Sensor distance behind the lens (mm); infinite when `D = f`,
    /// negative (not realisable) when `0 < D < f`.
    pub sensor_distance: ExtReal,
    /// Signed pixel pitch on that sensor (mm per +1 virtual pixel index);
    /// infinite when the sensor distance is.
    pub pixel_pitch: ExtReal,
    /// Whether the camera can be built (`sensor_distance` finite and > 0).
    pub realisable: bool,
}

impl VirtualCamera {
    /// The same camera with the properties outside `props` set to NaN (what
    /// [`crate::Eca::camera_selected`] returns, whichever evaluation ran).
    ///
    /// ```
    /// use eca_core::{CameraSpec, Eca, properties::Properties};
    /// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
    /// let c = eca.camera(3).unwrap().keep(Properties::CENTRE);
    /// assert!(c.view_direction.is_nan() && c.sensor.centre.is_nan());
    /// assert_eq!(c.centre, eca.camera(3).unwrap().centre);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn keep(mut self, props: Properties) -> VirtualCamera {
        if !props.contains(Properties::CENTRE) {
            self.centre = match self.centre {
                Position::Finite { z, .. } => Position::Finite { x: f64::NAN, z },
                Position::AtInfinity { .. } => Position::AtInfinity { slope: f64::NAN },
            };
        }
        if !props.contains(Properties::SENSOR) {
            self.sensor.centre = f64::NAN;
            self.sensor.min = f64::NAN;
            self.sensor.max = f64::NAN;
        }
        if !props.contains(Properties::VIEW_DIRECTION) {
            self.view_direction = f64::NAN;
        }
        if !props.contains(Properties::ANGLE_OF_VIEW) {
            self.angle_of_view = f64::NAN;
        }
        self
    }

    /// The equivalent physical camera of focal length `focal_length` (mm,
    /// finite and nonzero), or `None` for a camera whose centre is at
    /// infinity (it has no lens position) or an invalid focal length.
    pub fn physical(&self, focal_length: f64) -> Option<PhysicalCamera> {
        let f = focal_length;
        if !f.is_finite() || f == 0.0 {
            return None;
        }
        let Position::Finite { x, z } = self.centre else {
            return None;
        };
        let d = self.sensor.pixel_pitch;
        let (s, pitch) = match self.sensor.plane {
            PlaneZ::Infinity => (ExtReal::Finite(f), ExtReal::Finite(-f * d)),
            PlaneZ::Finite(zs) => {
                let dist = zs - z;
                let den = dist - f;
                if den == 0.0 {
                    (
                        ExtReal::infinity_toward(f * dist),
                        ExtReal::infinity_toward(-d * dist),
                    )
                } else {
                    // −s d / D = −f d / (D − f).
                    (
                        ExtReal::Finite(f * dist / den),
                        ExtReal::Finite(-f * d / den),
                    )
                }
            }
        };
        let aperture = self.aperture_pitch.abs();
        Some(PhysicalCamera {
            focal_length: f,
            centre: (x, z),
            aperture,
            f_number: f / aperture,
            sensor_distance: s,
            pixel_pitch: pitch,
            realisable: matches!(s, ExtReal::Finite(v) if v > 0.0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_camera_images_its_sensor_onto_the_virtual_pixels() {
        use crate::homogeneous::HPoint;
        use crate::optics::Lens;
        use crate::spec::CameraSpec;
        let mut afocal = CameraSpec::table_i_afocal();
        afocal.main_lens.as_mut().unwrap().position = 90.0;
        for spec in [CameraSpec::table_i_focused(), afocal] {
            let eca = crate::Eca::new(&spec.validate().unwrap());
            for i in [0, eca.len() / 2, eca.len() - 1] {
                let cam = eca.camera(i).unwrap();
                let PlaneZ::Finite(zs) = cam.sensor.plane else {
                    panic!("finite sensor plane expected");
                };
                for f in [2.0, 10.0, 50.0] {
                    let p = cam.physical(f).unwrap();
                    let (ExtReal::Finite(s), ExtReal::Finite(pitch)) =
                        (p.sensor_distance, p.pixel_pitch)
                    else {
                        panic!("finite sensor expected");
                    };
                    // Pixel k of the physical sensor, through the lens at the
                    // centre, lands on virtual pixel k.
                    let (xc, zc) = p.centre;
                    let lens = Lens {
                        axis_x: xc,
                        ..Lens::thin(f, zc)
                    }
                    .matrix();
                    for k in [0.0, 1.0, 7.0] {
                        // The physical pixel of the virtual point x_v.
                        let x_v = cam.sensor.centre + k * cam.sensor.pixel_pitch;
                        let x_p = xc - s * (x_v - xc) / (zs - zc);
                        let img = lens.apply(HPoint::from_cartesian(x_p, zc - s));
                        let (xi, zi) = img.to_cartesian().unwrap();
                        assert!((zi - zs).abs() <= 1e-9 * zs.abs().max(1.0), "{zi} vs {zs}");
                        assert!(
                            (xi - x_v).abs() <= 1e-9 * x_v.abs().max(1.0),
                            "{xi} vs {x_v}"
                        );
                        // Neighbouring physical pixels are `pitch` apart.
                        let x_v1 = x_v + cam.sensor.pixel_pitch;
                        let x_p1 = xc - s * (x_v1 - xc) / (zs - zc);
                        assert!(((x_p1 - x_p) - pitch).abs() <= 1e-9 * pitch.abs());
                    }
                    assert_eq!(p.realisable, s > 0.0);
                    assert_eq!(p.f_number, f / cam.aperture_pitch.abs());
                }
            }
        }
    }

    #[test]
    fn physical_camera_edge_cases() {
        use crate::spec::CameraSpec;
        let eca = crate::Eca::new(&CameraSpec::table_i_focused().validate().unwrap());
        let cam = eca.camera(0).unwrap();
        assert!(cam.physical(0.0).is_none());
        assert!(cam.physical(f64::NAN).is_none());
        // D = f: the sensor is at infinity, not realisable, never NaN.
        let Position::Finite { z, .. } = cam.centre else {
            panic!()
        };
        let PlaneZ::Finite(zs) = cam.sensor.plane else {
            panic!()
        };
        let p = cam.physical(zs - z).unwrap();
        assert!(p.sensor_distance.is_infinite() && !p.realisable);
        // A camera at infinity (H_z = f_H) has no physical lens position.
        let at_inf = eca.with_main_lens_position(80.0).unwrap();
        assert!(at_inf.camera(0).unwrap().physical(10.0).is_none());
    }

    fn inp(zc: Option<f64>, a: f64, zs: Option<f64>, p: f64) -> DofInput {
        DofInput {
            centre_z: zc.map(Dd::from_f64),
            aperture: Dd::from_f64(a),
            sensor_z: zs.map(Dd::from_f64),
            pixel: Dd::from_f64(p),
            a_minus_p: a.partial_cmp(&p).unwrap_or(Ordering::Equal),
        }
    }

    #[test]
    fn finite_dof_brackets_the_sensor() {
        // Camera at z = 0, aperture 2, sensor at z = 10, pixel 1.
        let d = depth_of_field(inp(Some(0.0), 2.0, Some(10.0), 1.0));
        assert_eq!(d.status, DofStatus::Finite);
        // near: d = pL/(A+p) = -10/3; far: d = -pL/(A-p) = 10.
        // Values are correctly rounded: 20/3 and 40/3.
        assert_eq!(d.near, ExtReal::Finite(6.666666666666667));
        assert_eq!(d.far, ExtReal::Finite(20.0));
        assert_eq!(d.total, ExtReal::Finite(13.333333333333334));
        assert!(d.contains(10.0) && !d.contains(21.0));
    }

    #[test]
    fn hyperfocal_and_infinite() {
        let d = depth_of_field(inp(Some(0.0), 1.0, Some(10.0), 1.0));
        assert_eq!(d.status, DofStatus::Hyperfocal);
        assert_eq!(d.near, ExtReal::Finite(5.0));
        assert_eq!(d.far, ExtReal::PosInfinity);
        let d = depth_of_field(inp(Some(0.0), 1.0, Some(10.0), 2.0));
        assert_eq!(d.status, DofStatus::Infinite);
        // gap between d = pL/(A+p) = -20/3 and d = pL/(p-A) = -20, lower z
        // first (the sensor is on the far side of the centre here).
        assert_eq!(d.gap(), Some((-10.0, 3.3333333333333335)));
        assert!(d.contains(1e9) && !d.contains(0.0));
    }

    #[test]
    fn planes_at_infinity() {
        let d = depth_of_field(inp(None, 0.5, Some(10.0), 1.0));
        assert_eq!(d.status, DofStatus::Finite);
        assert_eq!(d.total, ExtReal::Finite(4.0));
        let d = depth_of_field(inp(Some(3.0), 1.0, None, 0.5));
        assert_eq!(d.gap(), Some((1.0, 5.0)));
    }
}

// ---------------------------------------------------------------------------
// A virtual camera from its points (the one assembly both engines use).

/// The transversal value of a point on its plane: `x` when finite, the slope
/// when at infinity.
#[inline]
pub(crate) fn on_plane(p: HPoint) -> f64 {
    if p.w == 0.0 {
        if p.z == 0.0 { 0.0 } else { p.x / p.z }
    } else {
        p.x / p.w
    }
}

/// The plane `z = const` a homogeneous point lies on.
#[inline]
pub(crate) fn plane_of(p: HPoint) -> PlaneZ {
    PlaneZ::from_homogeneous(p.z, p.w)
}

/// A homogeneous point as a position (finite, or a direction).
#[inline]
pub(crate) fn position(p: HPoint) -> Position {
    match p.to_cartesian() {
        Some((x, z)) => Position::Finite { x, z },
        None => Position::AtInfinity { slope: on_plane(p) },
    }
}

/// Slope `dx/dz` of the line through two homogeneous points (either may be
/// at infinity): the direction is `c.w · s.xz - s.w · c.xz`.
#[inline]
pub(crate) fn line_slope(c: HPoint, s: HPoint) -> f64 {
    let dx = c.w * s.x - s.w * c.x;
    let dz = c.w * s.z - s.w * c.z;
    if dz == 0.0 {
        // A line perpendicular to the axis; report the largest slope that
        // keeps atan at ±π/2 without producing an infinity.
        if dx >= 0.0 { f64::MAX } else { -f64::MAX }
    } else {
        dx / dz
    }
}

/// The angle between two lines of slopes `s0`, `s1` through one point, given
/// their slope difference `ds = s1 - s0` computed without cancellation:
/// `atan2(|ds|, 1 + s0 s1)`, in `[0, π)` (`crate::arctan`).
pub(crate) use crate::arctan::angle_between;

/// The depth of field of a camera from its centre's plane, aperture, sensor
/// plane and pixel (plain `f64` inputs, exact comparisons).
pub(crate) fn dof_from(centre: PlaneZ, aperture: f64, sensor: PlaneZ, pixel: f64) -> DepthOfField {
    let a = aperture.abs_();
    let p = pixel.abs_();
    depth_of_field(DofInput {
        centre_z: centre.finite().map(Dd::from_f64),
        aperture: Dd::from_f64(a),
        sensor_z: sensor.finite().map(Dd::from_f64),
        pixel: Dd::from_f64(p),
        a_minus_p: a.partial_cmp(&p).unwrap_or(Ordering::Equal),
    })
}

/// The object-space points that define a virtual camera: its centre, the
/// edges of its aperture, and the outer edges and middle of its virtual
/// sensor (the images of the first and last paired pixels' outer edges).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CameraPoints {
    /// Camera index in the ECA.
    pub index: u32,
    /// Which aperture defines it.
    pub aperture: CameraAperture,
    /// Centre of perspective.
    pub centre: HPoint,
    /// Edges of the aperture (images of the element's edges).
    pub aperture_edges: [HPoint; 2],
    /// Outer edges of the virtual sensor.
    pub sensor_edges: [HPoint; 2],
    /// Middle of the virtual sensor.
    pub sensor_mid: HPoint,
    /// Number of virtual pixels.
    pub pixels: u32,
    /// First element (pixel or lens) of the virtual sensor.
    pub first_element: u32,
    /// Plane of the last optic's exit (decides real or virtual).
    pub exit_z: f64,
}

impl VirtualCamera {
    /// Assembles a virtual camera from its points: pitches, sensor extent,
    /// view direction, angle of view and depth of field.
    pub(crate) fn from_points(p: CameraPoints) -> VirtualCamera {
        let e_lo = on_plane(p.sensor_edges[0]);
        let e_hi = on_plane(p.sensor_edges[1]);
        let pixel_pitch = (e_hi - e_lo) / p.pixels as f64;
        let aperture_pitch = on_plane(p.aperture_edges[1]) - on_plane(p.aperture_edges[0]);
        let s_lo = line_slope(p.centre, p.sensor_edges[0]);
        let s_hi = line_slope(p.centre, p.sensor_edges[1]);
        let centre_plane = plane_of(p.centre);
        let sensor_plane = plane_of(p.sensor_mid);
        VirtualCamera {
            index: p.index,
            aperture: p.aperture,
            centre: position(p.centre),
            centre_nature: nature_after(centre_plane, p.exit_z),
            aperture_pitch,
            sensor: VirtualSensor {
                plane: sensor_plane,
                nature: nature_after(sensor_plane, p.exit_z),
                centre: on_plane(p.sensor_mid),
                min: e_lo.min(e_hi),
                max: e_lo.max(e_hi),
                pixel_pitch,
                pixels: p.pixels,
                first_element: p.first_element,
            },
            view_direction: crate::arctan::atan(line_slope(p.centre, p.sensor_mid)),
            angle_of_view: angle_between(s_hi - s_lo, s_lo, s_hi),
            depth_of_field: dof_from(centre_plane, aperture_pitch, sensor_plane, pixel_pitch),
        }
    }
}
