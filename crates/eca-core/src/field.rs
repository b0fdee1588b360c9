//! Field properties: what several virtual cameras see together (paper
//! Sec. IV-B and V-D, Figs. 5, 11, 12; definitions of docs/model.md).
//!
//! For an object point — finite `(x, z)` or a direction at infinity — a
//! [`Field`] reports which cameras see it, the real (step) and theoretical
//! (continuous-array) baselines, the real and theoretical transversal and
//! longitudinal accuracies, whether it is in the depth of field, the
//! disparity between two cameras and the zero-disparity plane.
//!
//! **Cost.** A [`Field`] stores four numbers per camera (built once per main
//! lens position, O(N)). A point query costs O(k + 1) for k cameras that
//! see the point: the cameras' centres and ideal sensors are affine in the
//! camera index, so the range of candidates follows in O(1) from the
//! continuous family, widened by the at most half-pixel jitter of the real
//! pixel blocks, and only candidates are tested; never all pairs. Only the
//! requested [`Quantities`] are computed.
//!
//! ```
//! use eca_core::{CameraSpec, Eca};
//! use eca_core::field::{Field, ObjectPoint, Quantities};
//! let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
//! let field = Field::new(&eca);
//! let p = field.query(ObjectPoint::Finite { x: 0.0, z: 700.0 }, Quantities::ALL);
//! assert!(p.cameras_seeing >= 2);
//! // The real baseline is a whole number of camera spacings, never above
//! // the theoretical one.
//! let b = p.baseline.unwrap().finite().unwrap();
//! let bt = p.baseline_theory.unwrap().finite().unwrap();
//! assert!(b <= bt);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use alloc::vec::Vec;

use crate::eca::{Eca, EcaKind};
pub use crate::family::Family;
use crate::float::Float;
use crate::homogeneous::{ExtReal, PlaneZ};
use crate::properties::DepthOfField;

/// Relative tolerance of the closed field-of-view test: a point whose
/// projection lies within this fraction of the sensor-extent scale outside an
/// edge counts as on the edge (fields of view are closed cones).
pub const FOV_EDGE_TOL: f64 = 1e-12;

/// A point of object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObjectPoint {
    /// The point `(x, z)` (mm).
    Finite {
        /// Transversal coordinate (mm).
        x: f64,
        /// Axial coordinate (mm).
        z: f64,
    },
    /// The point at infinity in the direction of slope `dx/dz`.
    AtInfinity {
        /// Slope `dx/dz`.
        slope: f64,
    },
}

/// Which quantities a query computes (the rest are left `None`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Quantities {
    /// Real baseline (needs the seeing cameras).
    pub baseline: bool,
    /// Theoretical baseline.
    pub baseline_theory: bool,
    /// Real transversal and longitudinal accuracy.
    pub accuracy: bool,
    /// Theoretical transversal and longitudinal accuracy.
    pub accuracy_theory: bool,
}

impl Quantities {
    /// Everything.
    pub const ALL: Quantities = Quantities {
        baseline: true,
        baseline_theory: true,
        accuracy: true,
        accuracy_theory: true,
    };
    /// Only the count of cameras seeing the point and `in_dof`.
    pub const NONE: Quantities = Quantities {
        baseline: false,
        baseline_theory: false,
        accuracy: false,
        accuracy_theory: false,
    };
}

/// The field properties at one point. `None` means undefined (or not
/// requested); infinite values are `Some(ExtReal::PosInfinity)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointProperties {
    /// Number of cameras whose field of view contains the point.
    pub cameras_seeing: u32,
    /// Lowest and highest index of the cameras that see the point (their
    /// centres are the extreme ones), `None` when none does.
    pub extreme_cameras: Option<(u32, u32)>,
    /// Real baseline: the largest distance between the centres of the
    /// cameras that see the point; 0 for one camera, undefined for none,
    /// infinite for cameras at infinity.
    pub baseline: Option<ExtReal>,
    /// Theoretical baseline of the continuous, unclamped camera family.
    pub baseline_theory: Option<ExtReal>,
    /// Real transversal accuracy (x-extent of the intersection of the two
    /// extreme cameras' pixel cones); undefined with fewer than two cameras.
    pub trans_accuracy: Option<ExtReal>,
    /// Real longitudinal accuracy (z-extent of the same region).
    pub long_accuracy: Option<ExtReal>,
    /// Theoretical transversal accuracy (pixels centred on the point's
    /// projections in the theoretical-baseline end cameras).
    pub trans_accuracy_theory: Option<ExtReal>,
    /// Theoretical longitudinal accuracy.
    pub long_accuracy_theory: Option<ExtReal>,
    /// Whether the point lies in the (common) depth of field.
    pub in_dof: bool,
}

#[derive(Clone, Copy, Debug)]
struct CamGeom {
    /// Centre value on its plane.
    c: f64,
    /// Sensor extent.
    lo: f64,
    hi: f64,
    /// `τ` of the camera in the family.
    tau: f64,
    /// Virtual pixel width (> 0) and count.
    pixel: f64,
    pixels: u32,
    /// Virtual-sensor centre and signed pitch (for disparity).
    s_centre: f64,
    pitch: f64,
}

/// The field model of an ECA: per-camera geometry and the continuous family.
#[derive(Clone, Debug)]
pub struct Field {
    centre_z: PlaneZ,
    sensor_z: PlaneZ,
    cams: Vec<CamGeom>,
    family: Family,
    /// Largest deviation of a real sensor edge from the family's (≤ one
    /// virtual pixel), for the candidate band.
    jitter: f64,
    dof: DepthOfField,
    kind: EcaKind,
    /// The plane where the fields of view of the whole continuous family
    /// coincide (κ = 0): the main lens' front focal plane for micro-lens-
    /// centred ECAs, the virtual-sensor plane for afocal Q_W ones.
    coincidence_z: Option<f64>,
    /// Rounding residual of the centre plane's z (exact ≈ z_c + residual):
    /// depth offsets from the centre plane keep their digits close to it.
    zc_lo: f64,
    /// Rounding residual of the coincidence plane's z.
    zstar_lo: f64,
    /// Test every camera for every point (cameras of a general design,
    /// which need not be affine in their index).
    exhaustive: bool,
}

/// Projection of a point onto the sensor plane through a camera centre of
/// value `c`: `p = a + b c` (see [`Field::projection_coefficients`]).
#[derive(Clone, Copy, Debug)]
struct Proj {
    a: f64,
    b: f64,
}

impl Field {
    /// Builds the field model of `eca` (computes every camera once).
    pub fn new(eca: &Eca) -> Field {
        let family = eca.family();
        let mut cams = Vec::with_capacity(eca.len());
        let mut centre_z = PlaneZ::Infinity;
        let mut sensor_z = PlaneZ::Infinity;
        let mut jitter = 0.0f64;
        for cam in eca.cameras() {
            centre_z = cam.centre.plane();
            sensor_z = cam.sensor.plane;
            let tau = eca.family_tau(cam.index as usize);
            let lo_f = family.l0 + tau * family.de;
            let hi_f = family.h0 + tau * family.de;
            jitter = jitter
                .max((cam.sensor.min - lo_f).abs_())
                .max((cam.sensor.max - hi_f).abs_());
            cams.push(CamGeom {
                c: cam.centre.on_plane(),
                lo: cam.sensor.min,
                hi: cam.sensor.max,
                tau,
                pixel: (cam.sensor.max - cam.sensor.min) / cam.sensor.pixels as f64,
                pixels: cam.sensor.pixels,
                s_centre: cam.sensor.centre,
                pitch: cam.sensor.pixel_pitch,
            });
        }
        let coincidence_z = match (centre_z, sensor_z) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => match eca.kind() {
                // de = 0: the family's sensors coincide on the sensor plane.
                EcaKind::AfocalQw => Some(zs),
                // Derived from the matrices: the view lines of all lens
                // cameras cross at the front focal point (docs/appendix-errata.md).
                _ => eca.planes().front_focal_plane.or_else(|| {
                    let den = family.dc - family.de;
                    (den != 0.0).then(|| zc + (zs - zc) * family.dc / den)
                }),
            },
            _ => None,
        };
        Field {
            centre_z,
            sensor_z,
            cams,
            family,
            jitter,
            dof: eca.depth_of_field(),
            kind: eca.kind(),
            coincidence_z,
            zc_lo: eca.centre_plane_residual(),
            zstar_lo: eca
                .main
                .terms
                .as_ref()
                .map_or(0.0, |t| t.coincidence_residual(eca.kind())),
            exhaustive: false,
        }
    }

    /// The field model of an explicit list of cameras that share one centre
    /// plane and one virtual-sensor plane (the cameras of a general design,
    /// [`crate::design::DesignEca`]), with their common depth of field
    /// `dof`. Every camera is tested for every point (O(N) per query); the
    /// theoretical quantities use the affine family through the first and
    /// the last camera. `None` when the list is empty or the cameras lie on
    /// different planes.
    ///
    /// ```
    /// use eca_core::design::{DesignEca, DesignSpec};
    /// use eca_core::field::{Field, ObjectPoint, Quantities};
    /// let spec = DesignSpec::from_camera(&eca_core::CameraSpec::table_i_focused());
    /// let eca = DesignEca::new(&spec.validate()?);
    /// let cams: Vec<_> = eca.cameras().iter().map(|c| c.camera).collect();
    /// let field = Field::from_cameras(&cams, cams[0].depth_of_field).unwrap();
    /// let p = field.query(ObjectPoint::Finite { x: 0.0, z: 700.0 }, Quantities::ALL);
    /// assert!(p.cameras_seeing >= 2);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn from_cameras(
        cameras: &[crate::properties::VirtualCamera],
        dof: DepthOfField,
    ) -> Option<Field> {
        let first = cameras.first()?;
        let last = cameras.last()?;
        let centre_z = first.centre.plane();
        let sensor_z = first.sensor.plane;
        let same = |a: PlaneZ, b: PlaneZ| match (a, b) {
            (PlaneZ::Infinity, PlaneZ::Infinity) => true,
            (PlaneZ::Finite(x), PlaneZ::Finite(y)) => {
                (x - y).abs_() <= 1e-9 * (1.0 + x.abs_().max(y.abs_()))
            }
            _ => false,
        };
        if !cameras
            .iter()
            .all(|c| same(c.centre.plane(), centre_z) && same(c.sensor.plane, sensor_z))
        {
            return None;
        }
        let n = cameras.len();
        let steps = (n.max(2) - 1) as f64;
        let c0 = first.centre.on_plane();
        let dc = if n > 1 {
            (last.centre.on_plane() - c0) / steps
        } else {
            0.0
        };
        let de = if n > 1 {
            (last.sensor.min - first.sensor.min) / steps
        } else {
            0.0
        };
        let family = Family {
            c0,
            dc,
            l0: first.sensor.min,
            h0: first.sensor.max,
            de,
            pixel: (first.sensor.max - first.sensor.min) / first.sensor.pixels.max(1) as f64,
        };
        let cams = cameras
            .iter()
            .enumerate()
            .map(|(i, cam)| CamGeom {
                c: cam.centre.on_plane(),
                lo: cam.sensor.min,
                hi: cam.sensor.max,
                tau: i as f64,
                pixel: (cam.sensor.max - cam.sensor.min) / cam.sensor.pixels.max(1) as f64,
                pixels: cam.sensor.pixels,
                s_centre: cam.sensor.centre,
                pitch: cam.sensor.pixel_pitch,
            })
            .collect();
        Some(Field {
            centre_z,
            sensor_z,
            cams,
            family,
            jitter: 0.0,
            dof,
            kind: EcaKind::Focused,
            coincidence_z: None,
            zc_lo: 0.0,
            zstar_lo: 0.0,
            exhaustive: true,
        })
    }

    /// `z - z_c` with the centre plane's rounding residual taken into
    /// account.
    #[inline]
    fn dz(&self, z: f64, zc: f64) -> f64 {
        (z - zc) - self.zc_lo
    }

    /// `κ = b·dc - de` for the point's projection `p = a + b c`: how fast the
    /// projection moves across the family's sensors. Between finite planes it
    /// is `(dc - de)(z - z*)/(z - z_c)` with `z*` the coincidence plane, which
    /// keeps its digits (and is exactly 0) near `z*`.
    fn kappa(&self, point: ObjectPoint, proj: Proj) -> f64 {
        let f = &self.family;
        match (point, self.centre_z, self.coincidence_z) {
            // A depth given as the reported (rounded) plane is on the plane.
            (ObjectPoint::Finite { z, .. }, PlaneZ::Finite(_), Some(zstar)) if z == zstar => 0.0,
            (ObjectPoint::Finite { z, .. }, PlaneZ::Finite(zc), Some(zstar)) if z != zc => {
                (f.dc - f.de) * (((z - zstar) - self.zstar_lo) / self.dz(z, zc))
            }
            _ => proj.b * f.dc - f.de,
        }
    }

    /// Number of cameras.
    pub fn len(&self) -> usize {
        self.cams.len()
    }

    /// Whether there are no cameras.
    pub fn is_empty(&self) -> bool {
        self.cams.is_empty()
    }

    /// The continuous camera family.
    pub fn family(&self) -> Family {
        self.family
    }

    /// `p = a + b·c`: the projection onto the sensor plane of `point`
    /// through a centre of value `c`. `None` when the point lies on the
    /// centre plane (it projects to infinity) or the projection is
    /// undefined (a point at infinity seen by cameras at infinity).
    fn projection(&self, point: ObjectPoint) -> Option<Proj> {
        match (self.centre_z, self.sensor_z, point) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs), ObjectPoint::Finite { x, z }) => {
                if z == zc {
                    return None;
                }
                let lambda = (zs - zc) / self.dz(z, zc);
                Some(Proj {
                    a: lambda * x,
                    b: 1.0 - lambda,
                })
            }
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs), ObjectPoint::AtInfinity { slope }) => {
                Some(Proj {
                    a: slope * (zs - zc),
                    b: 1.0,
                })
            }
            // Centres at infinity: orthographic cameras, p = x - c (z - z_s).
            (PlaneZ::Infinity, PlaneZ::Finite(zs), ObjectPoint::Finite { x, z }) => {
                Some(Proj { a: x, b: -(z - zs) })
            }
            (PlaneZ::Infinity, _, ObjectPoint::AtInfinity { .. }) => None,
            // Sensor at infinity: p is the slope of the line centre → point.
            (PlaneZ::Finite(zc), PlaneZ::Infinity, ObjectPoint::Finite { x, z }) => {
                if z == zc {
                    return None;
                }
                let k = 1.0 / self.dz(z, zc);
                Some(Proj { a: x * k, b: -k })
            }
            (PlaneZ::Finite(_), PlaneZ::Infinity, ObjectPoint::AtInfinity { slope }) => {
                Some(Proj { a: slope, b: 0.0 })
            }
            (PlaneZ::Infinity, PlaneZ::Infinity, ObjectPoint::Finite { .. }) => None,
        }
    }

    fn sees(&self, cam: &CamGeom, proj: Proj) -> bool {
        let p = proj.a + proj.b * cam.c;
        let scale = cam.lo.abs_().max(cam.hi.abs_()).max(cam.hi - cam.lo);
        let tol = FOV_EDGE_TOL * scale;
        cam.lo - tol <= p && p <= cam.hi + tol
    }

    /// The candidate index range `[i0, i1]` from the continuous family,
    /// widened by the jitter of the real sensors.
    fn candidates(&self, proj: Proj, kappa: f64) -> (usize, usize) {
        let n = self.cams.len();
        if n == 0 {
            return (1, 0);
        }
        if self.exhaustive {
            return (0, n - 1);
        }
        let f = &self.family;
        // Camera τ sees the point iff l0 + τ de - J ≤ a + b (c0 + τ dc) ≤ h0 + τ de + J,
        // i.e. l0 - J - a - b c0 ≤ τ κ ≤ h0 + J - a - b c0 with κ = b dc - de.
        let base = proj.a + proj.b * f.c0;
        let scale =
            f.l0.abs_()
                .max(f.h0.abs_())
                .max(f.h0 - f.l0)
                .max(base.abs_());
        let j = self.jitter + 4.0 * FOV_EDGE_TOL * scale;
        let lo = f.l0 - j - base;
        let hi = f.h0 + j - base;
        let tau0 = self.cams[0].tau;
        let kscale = (kappa.abs_() * (n as f64 + tau0.abs_())).max(f.h0 - f.l0);
        if kappa.abs_() <= 1e-13 * kscale / (n as f64 + 1.0) {
            // Every camera of the family sees the same range: test them all.
            return (0, n - 1);
        }
        let (t_a, t_b) = {
            let a = lo / kappa;
            let b = hi / kappa;
            if a <= b { (a, b) } else { (b, a) }
        };
        // Index i has τ = tau0 + i (the family parameter steps by one per
        // camera); widen by one for rounding.
        let i0 = (t_a - tau0).floor_() - 1.0;
        let i1 = (t_b - tau0).floor_() + 2.0;
        let last = (n - 1) as f64;
        if i1 < 0.0 || i0 > last {
            return (1, 0);
        }
        (i0.max(0.0) as usize, i1.min(last) as usize)
    }

    /// Indices of the cameras whose field of view contains `point`, in
    /// ascending order.
    pub fn cameras_seeing(&self, point: ObjectPoint) -> impl Iterator<Item = u32> + '_ {
        let proj = self.projection(point);
        let centre_hit = match (proj, point, self.centre_z) {
            (None, ObjectPoint::Finite { x, .. }, PlaneZ::Finite(_)) => self
                .cams
                .iter()
                .position(|c| (c.c - x).abs_() <= FOV_EDGE_TOL * c.c.abs_().max(c.hi - c.lo)),
            _ => None,
        };
        let (i0, i1) = match proj {
            Some(p) => self.candidates(p, self.kappa(point, p)),
            None => (1, 0),
        };
        let range = if i0 <= i1 { i0..i1 + 1 } else { 0..0 };
        range
            .filter(move |&i| proj.is_some_and(|p| self.sees(&self.cams[i], p)))
            .map(|i| i as u32)
            .chain(centre_hit.map(|i| i as u32))
    }

    /// All field properties at `point` that `want` asks for.
    pub fn query(&self, point: ObjectPoint, want: Quantities) -> PointProperties {
        let mut count = 0u32;
        let mut first = None;
        let mut last = None;
        for i in self.cameras_seeing(point) {
            count += 1;
            if first.is_none() {
                first = Some(i);
            }
            last = Some(i);
        }
        let extreme = first.zip(last);
        let in_dof = match point {
            ObjectPoint::Finite { z, .. } => self.dof.contains(z),
            ObjectPoint::AtInfinity { .. } => self.dof.contains_infinity(),
        };
        let mut out = PointProperties {
            cameras_seeing: count,
            extreme_cameras: extreme,
            baseline: None,
            baseline_theory: None,
            trans_accuracy: None,
            long_accuracy: None,
            trans_accuracy_theory: None,
            long_accuracy_theory: None,
            in_dof,
        };
        if want.baseline {
            out.baseline = extreme.map(|(a, b)| self.centre_distance(a, b));
        }
        let theory = if want.baseline_theory || want.accuracy_theory {
            self.projection(point).map(|p| self.theory_ends(point, p))
        } else {
            None
        };
        if want.baseline_theory {
            out.baseline_theory = match theory {
                // On the centre plane only the family camera through the
                // point sees it.
                None if self.on_centre_plane(point) => Some(ExtReal::Finite(0.0)),
                Some(TheoryEnds::Bounded(_, _, width)) => Some(self.family_width(width)),
                Some(TheoryEnds::All) => Some(ExtReal::PosInfinity),
                Some(TheoryEnds::None) | None => None,
            };
        }
        if want.accuracy
            && let (Some((a, b)), true) = (extreme, count >= 2)
        {
            let (t, l) = self.real_accuracy(point, a as usize, b as usize);
            out.trans_accuracy = Some(t);
            out.long_accuracy = Some(l);
        }
        if want.accuracy_theory {
            match theory {
                Some(TheoryEnds::Bounded(ta, tb, _))
                    if ta != tb && ta.is_finite() && tb.is_finite() =>
                {
                    let (t, l) = self.theory_accuracy(point, ta, tb);
                    out.trans_accuracy_theory = Some(t);
                    out.long_accuracy_theory = Some(l);
                }
                Some(TheoryEnds::All) => {
                    // Infinitely distant end cameras: the region tends to the
                    // pixel footprint across and to nothing along the axis.
                    if let Some(w) = self.footprint(point) {
                        out.trans_accuracy_theory = Some(w);
                        out.long_accuracy_theory = Some(ExtReal::Finite(0.0));
                    }
                }
                _ => {}
            }
        }
        out
    }

    fn on_centre_plane(&self, point: ObjectPoint) -> bool {
        matches!((point, self.centre_z), (ObjectPoint::Finite { z, .. }, PlaneZ::Finite(zc)) if z == zc)
    }

    /// Distance between the centres of cameras `a` and `b`.
    fn centre_distance(&self, a: u32, b: u32) -> ExtReal {
        if a == b {
            return ExtReal::Finite(0.0);
        }
        if self.centre_z.is_at_infinity() {
            return ExtReal::PosInfinity;
        }
        let (ca, cb) = (&self.cams[a as usize], &self.cams[b as usize]);
        // Centres are exactly affine in τ: the distance is a whole number of
        // spacings (focused) or the difference of exact offsets (afocal).
        let d = match self.kind {
            _ if self.exhaustive => (cb.c - ca.c).abs_(),
            EcaKind::AfocalQw => (cb.c - ca.c).abs_(),
            _ => ((cb.tau - ca.tau) * self.family.dc).abs_(),
        };
        ExtReal::Finite(d)
    }

    /// The distance spanned by a family interval of `width` (in τ).
    fn family_width(&self, width: f64) -> ExtReal {
        if self.centre_z.is_at_infinity() {
            return if width == 0.0 {
                ExtReal::Finite(0.0)
            } else {
                ExtReal::PosInfinity
            };
        }
        let d = (width * self.family.dc).abs_();
        if d.is_finite() {
            ExtReal::Finite(d)
        } else {
            ExtReal::PosInfinity
        }
    }

    fn theory_ends(&self, point: ObjectPoint, proj: Proj) -> TheoryEnds {
        let f = &self.family;
        let kappa = self.kappa(point, proj);
        let base = proj.a + proj.b * f.c0;
        if kappa == 0.0 {
            return if f.l0 <= base && base <= f.h0 {
                TheoryEnds::All
            } else {
                TheoryEnds::None
            };
        }
        let ta = (f.l0 - base) / kappa;
        let tb = (f.h0 - base) / kappa;
        // The interval's width directly, not as a difference of its ends
        // (which loses digits, or overflows, far from the axis).
        let width = (f.h0 - f.l0) / kappa.abs_();
        if ta <= tb {
            TheoryEnds::Bounded(ta, tb, width)
        } else {
            TheoryEnds::Bounded(tb, ta, width)
        }
    }

    /// Width at the point's depth of one ideal pixel's cone.
    fn footprint(&self, point: ObjectPoint) -> Option<ExtReal> {
        let ObjectPoint::Finite { z, .. } = point else {
            return Some(ExtReal::PosInfinity);
        };
        let w = match (self.centre_z, self.sensor_z) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => {
                self.family.pixel * (self.dz(z, zc) / (zs - zc)).abs_()
            }
            (PlaneZ::Infinity, _) => self.family.pixel,
            (PlaneZ::Finite(zc), PlaneZ::Infinity) => self.family.pixel * self.dz(z, zc).abs_(),
        };
        Some(ExtReal::Finite(w))
    }

    fn real_accuracy(&self, point: ObjectPoint, a: usize, b: usize) -> (ExtReal, ExtReal) {
        let ObjectPoint::Finite { x, z } = point else {
            return (ExtReal::PosInfinity, ExtReal::PosInfinity);
        };
        let Some(proj) = self.projection(point) else {
            return (ExtReal::PosInfinity, ExtReal::PosInfinity);
        };
        let mut wedges = [Wedge::EMPTY; 2];
        for (k, &i) in [a, b].iter().enumerate() {
            let cam = &self.cams[i];
            let p = proj.a + proj.b * cam.c;
            // The pixel containing p, half-open [lo, hi) from the low end.
            let m = ((p - cam.lo) / cam.pixel).floor_();
            let m = m.clamp(0.0, cam.pixels as f64 - 1.0);
            let e0 = cam.lo + m * cam.pixel;
            let e1 = cam.lo + (m + 1.0) * cam.pixel;
            wedges[k] = self.wedge(cam.c, x - cam.c, e0 - p, e1 - p, z);
        }
        region_extent(&wedges)
    }

    fn theory_accuracy(&self, point: ObjectPoint, ta: f64, tb: f64) -> (ExtReal, ExtReal) {
        let ObjectPoint::Finite { x, z } = point else {
            return (ExtReal::PosInfinity, ExtReal::PosInfinity);
        };
        let Some(proj) = self.projection(point) else {
            return (ExtReal::PosInfinity, ExtReal::PosInfinity);
        };
        let f = self.family;
        let kappa = self.kappa(point, proj);
        let mut wedges = [Wedge::EMPTY; 2];
        for (k, &t) in [ta, tb].iter().enumerate() {
            let c = f.c0 + t * f.dc;
            // The end cameras' offsets from the point without cancellation:
            // with τ0 the family camera centred on x, c(τ) - x is
            // dc (l(τ0) - x)/κ or dc (h(τ0) - x)/κ (from p(τ) = l(τ), h(τ)).
            let xc = match (self.centre_z, self.sensor_z, self.coincidence_z) {
                (PlaneZ::Finite(_), PlaneZ::Finite(_), Some(_)) if f.dc != 0.0 && kappa != 0.0 => {
                    let shift = f.de * ((x - f.c0) / f.dc);
                    let edge = if (k == 0) == (f.dc / kappa > 0.0) {
                        f.l0 + shift - x
                    } else {
                        f.h0 + shift - x
                    };
                    let xc = -(f.dc * (edge / kappa));
                    // Both ends, ordered: fall back to the direct form if the
                    // identity does not match the ordering (degenerate input).
                    if xc.is_finite() { xc } else { x - c }
                }
                _ => x - c,
            };
            // The pixel is centred on the projection: offsets are exact.
            wedges[k] = self.wedge(c, xc, -0.5 * f.pixel, 0.5 * f.pixel, z);
        }
        region_extent(&wedges)
    }

    /// The pixel cone of centre value `c` (at offset `xc = x - c` from the
    /// point) over the sensor values `[p + d0, p + d1]`, `p` the projection
    /// of the point through the centre, as its two boundary lines in
    /// coordinates relative to the point (anchored at the point's depth `z`,
    /// so that intersections are computed among small numbers), each oriented
    /// toward the nappe that contains the point. Offsets, not absolute
    /// values, keep the digits when the centre is far away or very close.
    fn wedge(&self, c: f64, xc: f64, d0: f64, d1: f64, z: f64) -> Wedge {
        let dpdx = self.dp_dx(z);
        // Slope of the line from the centre through sensor value p + d.
        let slope = |d: f64| match (self.centre_z, self.sensor_z) {
            // p - c = λ (x - c).
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => (dpdx * xc + d) / (zs - zc),
            (PlaneZ::Infinity, _) => c,
            // p = (x - c) / (z - z_c).
            (PlaneZ::Finite(_), PlaneZ::Infinity) => dpdx * xc + d,
        };
        // Where the line crosses the point's depth, relative to the point.
        let u_m = 0.5 * (d0 + d1) / dpdx;
        let mut lines = [Line::ZERO; 2];
        for (k, d) in [d0, d1].into_iter().enumerate() {
            let u = d / dpdx;
            lines[k] = Line {
                u,
                s: slope(d),
                sign: if u - u_m < 0.0 { -1.0 } else { 1.0 },
            };
        }
        Wedge { lines }
    }

    /// `∂p/∂x` at depth `z` (the factor `λ` of the projection).
    fn dp_dx(&self, z: f64) -> f64 {
        match (self.centre_z, self.sensor_z) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => (zs - zc) / self.dz(z, zc),
            (PlaneZ::Infinity, _) => 1.0,
            (PlaneZ::Finite(zc), PlaneZ::Infinity) => 1.0 / self.dz(z, zc),
        }
    }

    /// Disparity of `point` between cameras `i` and `j`, in virtual pixels:
    /// `u_i - u_j` with `u = (p - sensor centre) / pixel pitch`, the
    /// projection's offset from the sensor centre in pixel-index units.
    /// `None` when a camera index is out of range or the point has no
    /// projection.
    pub fn disparity(&self, i: usize, j: usize, point: ObjectPoint) -> Option<f64> {
        let proj = self.projection(point)?;
        let ci = self.cams.get(i)?;
        let cj = self.cams.get(j)?;
        let ui = (proj.a + proj.b * ci.c - ci.s_centre) / ci.pitch;
        let uj = (proj.a + proj.b * cj.c - cj.s_centre) / cj.pitch;
        Some(ui - uj)
    }

    /// The zero-disparity plane of the continuous family: where the view
    /// directions of its cameras meet (focused: the main lens' front focal
    /// plane; afocal Q_W: the virtual-sensor plane P_W).
    pub fn zero_disparity_plane(&self) -> PlaneZ {
        let f = &self.family;
        // View line of camera τ: centre c(τ) on the centre plane, sensor
        // centre s(τ) = (l0 + h0)/2 + τ de on the sensor plane. Lines τ = 0
        // and τ = 1 meet where their transversal values agree.
        match (self.centre_z, self.sensor_z) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => {
                // x(z) = c + (s - c) μ with μ = (z - zc)/(zs - zc):
                // dc + (de - dc) μ = 0.
                let den = f.de - f.dc;
                if den == 0.0 {
                    PlaneZ::Infinity
                } else {
                    let mu = -f.dc / den;
                    PlaneZ::Finite(zc + mu * (zs - zc))
                }
            }
            (PlaneZ::Infinity, PlaneZ::Finite(zs)) => {
                // Orthographic views of slope c through s: x = s + c (z - zs).
                if f.dc == 0.0 {
                    PlaneZ::Infinity
                } else {
                    PlaneZ::Finite(zs - f.de / f.dc)
                }
            }
            (PlaneZ::Finite(zc), PlaneZ::Infinity) => {
                // Lines from c with slope s: x = c + s (z - zc).
                if f.de == 0.0 {
                    PlaneZ::Infinity
                } else {
                    PlaneZ::Finite(zc - f.dc / f.de)
                }
            }
            (PlaneZ::Infinity, PlaneZ::Infinity) => PlaneZ::Infinity,
        }
    }

    /// The field properties along the axis at each depth of `zs`, reusing
    /// the model (a line query).
    pub fn axis<'a>(
        &'a self,
        zs: impl IntoIterator<Item = f64> + 'a,
        want: Quantities,
    ) -> impl Iterator<Item = (f64, PointProperties)> + 'a {
        zs.into_iter()
            .map(move |z| (z, self.query(ObjectPoint::Finite { x: 0.0, z }, want)))
    }

    /// A map over the region `x ∈ [x0, x1]`, `z ∈ [z0, z1]` sampled on an
    /// `nx × nz` grid (inclusive ends), calling `f(ix, iz, x, z, props)` row
    /// by row (constant z). Memory is O(1) beyond the model.
    #[allow(clippy::too_many_arguments)]
    pub fn map(
        &self,
        (x0, x1): (f64, f64),
        (z0, z1): (f64, f64),
        nx: usize,
        nz: usize,
        want: Quantities,
        mut f: impl FnMut(usize, usize, f64, f64, &PointProperties),
    ) {
        let step = |a: f64, b: f64, n: usize, i: usize| sample_at(a, b, n as u64, i as u64);
        for iz in 0..nz {
            let z = step(z0, z1, nz, iz);
            for ix in 0..nx {
                let x = step(x0, x1, nx, ix);
                let p = self.query(ObjectPoint::Finite { x, z }, want);
                f(ix, iz, x, z, &p);
            }
        }
    }
}

/// Sample `i` of `n` evenly spaced values from `a` to `b` inclusive (`a`
/// when `n ≤ 1`). `a + (b - a)·i/(n-1)` where the width `b - a` is finite
/// (the usual case, exact at `a`); `a·(1-t) + b·t` where it overflows
/// (`a = -1.7e308`, `b = 1.7e308`), which stays finite for finite ends.
///
/// ```
/// use eca_core::field::sample_at;
/// assert_eq!(sample_at(150.0, 1000.0, 851, 1), 151.0);
/// assert_eq!(sample_at(-1.7e308, 1.7e308, 3, 1), 0.0);
/// assert!(sample_at(-1.7e308, 1.7e308, 3, 2).is_finite());
/// ```
pub fn sample_at(a: f64, b: f64, n: u64, i: u64) -> f64 {
    if n <= 1 {
        return a;
    }
    let t = i as f64 / (n - 1) as f64;
    let w = b - a;
    if w.is_finite() {
        a + w * t
    } else {
        a * (1.0 - t) + b * t
    }
}

enum TheoryEnds {
    /// Interval ends and width (in τ).
    Bounded(f64, f64, f64),
    All,
    None,
}

/// A boundary line in coordinates relative to the query point: it crosses
/// the point's depth at transversal offset `u` with slope `s = dx/dz`. The
/// kept side is `sign · (s·z - (x - u)) ≥ 0`.
#[derive(Clone, Copy, Debug)]
struct Line {
    u: f64,
    s: f64,
    sign: f64,
}

impl Line {
    const ZERO: Line = Line {
        u: 0.0,
        s: 0.0,
        sign: 1.0,
    };

    /// Signed side value of the local point `(x, z)` and its scale.
    #[inline]
    fn side(&self, x: f64, z: f64) -> (f64, f64) {
        let sz = self.s * z;
        (
            self.sign * (sz - (x - self.u)),
            sz.abs_() + x.abs_() + self.u.abs_(),
        )
    }
}

#[derive(Clone, Copy, Debug)]
struct Wedge {
    lines: [Line; 2],
}

impl Wedge {
    const EMPTY: Wedge = Wedge {
        lines: [Line::ZERO; 2],
    };
}

/// Relative tolerance of the region's side tests.
const REGION_TOL: f64 = 1e-12;

/// x- and z-extent of the intersection of two wedges (a convex region, the
/// cell of Fig. 5), infinite when unbounded. Works in coordinates relative to
/// the query point; a value that cannot be represented is reported as
/// infinite, never NaN.
fn region_extent(w: &[Wedge; 2]) -> (ExtReal, ExtReal) {
    let lines = [w[0].lines[0], w[0].lines[1], w[1].lines[0], w[1].lines[1]];
    let feasible = |x: f64, z: f64| {
        lines.iter().all(|l| {
            let (v, scale) = l.side(x, z);
            v >= -REGION_TOL * scale
        })
    };
    // Recession directions d = (dx, dz) with every side value of d ≥ 0; the
    // cone's edges are among the lines' directions ±(s, 1).
    let mut rec: [(f64, f64); 8] = [(0.0, 0.0); 8];
    let mut nrec = 0;
    for l in &lines {
        let len = (l.s * l.s + 1.0).sqrt_();
        for sgn in [1.0, -1.0] {
            let d = (sgn * l.s / len, sgn / len);
            let ok = lines.iter().all(|m| {
                let v = m.sign * (m.s * d.1 - d.0);
                v >= -REGION_TOL * ((m.s * d.1).abs_() + d.0.abs_())
            });
            if ok {
                rec[nrec] = d;
                nrec += 1;
            }
        }
    }
    let (mut x_inf, mut z_inf) = (false, false);
    if nrec > 0 {
        let d0 = rec[0];
        let spread = rec[..nrec]
            .iter()
            .any(|d| (d.0 - d0.0).abs_() > 1e-12 || (d.1 - d0.1).abs_() > 1e-12);
        if spread {
            x_inf = true;
            z_inf = true;
        } else {
            x_inf = d0.0.abs_() > 1e-15;
            z_inf = d0.1.abs_() > 1e-15;
        }
    }
    // The point itself lies in the region (local origin).
    let (mut xmin, mut xmax, mut zmin, mut zmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..4 {
        for j in i + 1..4 {
            let (a, b) = (&lines[i], &lines[j]);
            let ds = a.s - b.s;
            if ds == 0.0 {
                continue;
            }
            // u_a + s_a z = u_b + s_b z.
            let z = (b.u - a.u) / ds;
            let x = a.u + a.s * z;
            if x.is_finite() && z.is_finite() && feasible(x, z) {
                xmin = xmin.min(x);
                xmax = xmax.max(x);
                zmin = zmin.min(z);
                zmax = zmax.max(z);
            }
        }
    }
    let finite_or_inf = |inf: bool, v: f64| {
        if inf || !v.is_finite() {
            ExtReal::PosInfinity
        } else {
            ExtReal::Finite(v)
        }
    };
    (
        finite_or_inf(x_inf, xmax - xmin),
        finite_or_inf(z_inf, zmax - zmin),
    )
}

// ---------------------------------------------------------------------------
// Two-dimensional lattices: a 3D point.

/// What the cameras of a two-dimensional lattice camera do together at a
/// 3D point (docs/model.md, "Fields in three dimensions"). `None` means
/// undefined; infinite values are `Some(ExtReal::PosInfinity)`.
#[derive(Clone, Debug, PartialEq)]
pub struct LatticePoint {
    /// Cameras whose field of view holds the point.
    pub cameras_seeing: usize,
    /// Real baseline: the largest distance between their centres (0 for
    /// one camera, undefined for none, infinite for centres at infinity).
    pub baseline: Option<ExtReal>,
    /// Theoretical baseline: the same for the continuous, unclamped camera
    /// family ([`LatticeEca::baseline_theory`](crate::lattice_eca::LatticeEca::baseline_theory)).
    pub baseline_theory: Option<ExtReal>,
    /// Transversal accuracy along x: the x-extent of the intersection of
    /// the pixel cones (x sections) of the two seeing cameras with the
    /// extreme x centres; undefined with fewer than two cameras.
    pub trans_accuracy_x: Option<ExtReal>,
    /// The same along y, from the cameras with the extreme y centres.
    pub trans_accuracy_y: Option<ExtReal>,
    /// Longitudinal accuracy: the smaller z-extent of the two axes'
    /// regions (depth is resolved by the better axis).
    pub long_accuracy: Option<ExtReal>,
    /// Whether the point's depth is in the depth of field of a lens type
    /// considered (the filtered one, or any).
    pub in_dof: bool,
}

/// The smaller of two optional extended reals (`None` is ignored).
fn best(a: Option<ExtReal>, b: Option<ExtReal>) -> Option<ExtReal> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if x.to_f64() <= y.to_f64() { x } else { y }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// The section accuracies `(transversal, longitudinal)` of the two views
/// `a`, `b` at the section point `(x, z)`.
fn pair_accuracy(
    a: &crate::properties::VirtualCamera,
    b: &crate::properties::VirtualCamera,
    x: f64,
    z: f64,
) -> (Option<ExtReal>, Option<ExtReal>) {
    let Some(field) = Field::from_cameras(&[*a, *b], a.depth_of_field) else {
        return (None, None);
    };
    let p = field.query(
        ObjectPoint::Finite { x, z },
        Quantities {
            accuracy: true,
            ..Quantities::NONE
        },
    );
    (p.trans_accuracy, p.long_accuracy)
}

/// The field of a two-dimensional lattice camera at the point
/// `p = (x, y, z)` (mm), over every camera or the lens type `lens_type`.
///
/// The accuracies are those of the section model, per axis: along x, the
/// two seeing cameras with the extreme x centres and their x views (pixel
/// cones); along y the same with y. In 3D the two cameras' region of
/// indistinguishable points is also bounded by the other axis's cones, so
/// these are upper bounds on its extents. Cameras of different lens types
/// have different pixel planes: without a type filter, each type's
/// accuracies are computed and the best (smallest) reported.
///
/// Cost: [`LatticeEca::sight`](crate::lattice_eca::LatticeEca::sight), and two section
/// queries per lens type.
///
/// ```
/// use eca_core::field::lattice_point;
/// use eca_core::lattice_eca::LatticeEca;
/// let mut spec = eca_core::CameraSpec::table_i_focused();
/// spec.sensor.pixels = 300;
/// spec.sensor.pixels_y = Some(300);
/// spec.mla.lenses = 20;
/// spec.mla.lenses_y = Some(20);
/// spec.mla.lattice = eca_core::options::LatticeKind::Hexagonal;
/// let eca = LatticeEca::new(&spec.validate()?)?;
/// let p = lattice_point(&eca, (0.0, 0.0, 700.0), None);
/// assert!(p.cameras_seeing >= 2);
/// assert!(p.long_accuracy.unwrap().finite().unwrap() > 0.0);
/// # Ok::<(), eca_core::SpecError>(())
/// ```
pub fn lattice_point(
    eca: &crate::lattice_eca::LatticeEca,
    p: (f64, f64, f64),
    lens_type: Option<u8>,
) -> LatticePoint {
    let (sight, cams) = eca.sight_with_cameras(p, lens_type);
    lattice_point_of(eca, p, lens_type, &sight, &cams)
}

/// [`lattice_point`] from a sight already computed
/// ([`LatticeEca::sight_with_cameras`](crate::lattice_eca::LatticeEca::sight_with_cameras)).
pub fn lattice_point_of(
    eca: &crate::lattice_eca::LatticeEca,
    p: (f64, f64, f64),
    lens_type: Option<u8>,
    sight: &crate::lattice_eca::PointSight,
    cams: &[crate::lattice_eca::LatticeCamera],
) -> LatticePoint {
    let n_types = eca.types().len() as u8;
    let types: Vec<u8> = match lens_type {
        Some(t) => alloc::vec![t],
        None => (0..n_types).collect(),
    };
    let (mut tx, mut ty, mut long) = (None, None, None);
    for &t in &types {
        let of_type: Vec<_> = cams.iter().filter(|c| c.lens_type == t).collect();
        if of_type.len() < 2 {
            continue;
        }
        let extreme = |key: &dyn Fn(&crate::lattice_eca::LatticeCamera) -> f64| {
            let lo = of_type
                .iter()
                .min_by(|a, b| key(a).total_cmp(&key(b)))
                .copied();
            let hi = of_type
                .iter()
                .max_by(|a, b| key(a).total_cmp(&key(b)))
                .copied();
            lo.zip(hi)
        };
        if let Some((a, b)) = extreme(&|c| c.x.centre.on_plane()) {
            let (t_x, l_x) = pair_accuracy(&a.x, &b.x, p.0, p.2);
            tx = best(tx, t_x);
            long = best(long, l_x);
        }
        if let Some((a, b)) = extreme(&|c| c.y.centre.on_plane()) {
            let (t_y, l_y) = pair_accuracy(&a.y, &b.y, p.1, p.2);
            ty = best(ty, t_y);
            long = best(long, l_y);
        }
    }
    let in_dof = types
        .iter()
        .any(|&t| eca.depth_of_field(t).is_some_and(|d| d.contains(p.2)));
    LatticePoint {
        cameras_seeing: sight.cameras.len(),
        baseline: sight.baseline,
        baseline_theory: eca.baseline_theory(p),
        trans_accuracy_x: tx,
        trans_accuracy_y: ty,
        long_accuracy: long,
        in_dof,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::CameraSpec;

    fn field(spec: CameraSpec) -> (Eca, Field) {
        let eca = Eca::new(&spec.validate().unwrap());
        let f = Field::new(&eca);
        (eca, f)
    }

    fn on_axis(f: &Field, z: f64) -> PointProperties {
        f.query(ObjectPoint::Finite { x: 0.0, z }, Quantities::ALL)
    }

    #[test]
    fn candidates_never_miss_a_camera() {
        let mut shifted = CameraSpec::table_i_focused();
        shifted.mla.shift = 0.004;
        if let Some(m) = shifted.main_lens.as_mut() {
            m.principal_plane_separation = 5.0;
            m.position = 120.0;
        }
        let mut afocal_shifted = CameraSpec::table_i_afocal();
        afocal_shifted.mla.shift = -0.02;
        for spec in [
            CameraSpec::table_i_focused(),
            CameraSpec::table_i_afocal(),
            shifted,
            afocal_shifted,
        ] {
            let (_, f) = field(spec);
            for iz in 0..60 {
                let z = 120.0 + 15.0 * iz as f64;
                for ix in -10..=10 {
                    let p = ObjectPoint::Finite {
                        x: 3.7 * ix as f64,
                        z,
                    };
                    let fast: Vec<u32> = f.cameras_seeing(p).collect();
                    let Some(proj) = f.projection(p) else {
                        continue;
                    };
                    let slow: Vec<u32> = (0..f.len())
                        .filter(|&i| f.sees(&f.cams[i], proj))
                        .map(|i| i as u32)
                        .collect();
                    assert_eq!(fast, slow, "z = {z}, x = {}", 3.7 * ix as f64);
                }
            }
        }
    }

    #[test]
    fn real_baseline_is_a_step_below_the_theory() {
        let (eca, f) = field(CameraSpec::table_i_focused());
        let spacing = eca.pitches().0.abs();
        for iz in 0..200 {
            let z = 150.0 + 4.0 * iz as f64;
            let p = on_axis(&f, z);
            let (Some(ExtReal::Finite(b)), Some(bt)) = (p.baseline, p.baseline_theory) else {
                continue;
            };
            let steps = b / spacing;
            assert!((steps - steps.round()).abs() < 1e-9, "z = {z}: {steps}");
            if let ExtReal::Finite(bt) = bt {
                assert!(b <= bt * (1.0 + 1e-12), "z = {z}: {b} > {bt}");
            }
        }
    }

    #[test]
    fn fig_11_statements() {
        // Focused: the theoretical baseline is infinite at the front focal
        // plane and the real one reaches the extreme cameras there.
        let (eca, f) = field(CameraSpec::table_i_focused());
        let zf = eca.planes().front_focal_plane.unwrap();
        let p = on_axis(&f, zf);
        assert_eq!(p.baseline_theory, Some(ExtReal::PosInfinity));
        let span = (eca.len() - 1) as f64 * eca.pitches().0.abs();
        assert_eq!(p.baseline, Some(ExtReal::Finite(span)));
        assert_eq!(f.zero_disparity_plane(), PlaneZ::Finite(zf));
        // Minimum at the virtual camera plane: the centre camera alone sees
        // its own centre.
        let zp = eca.planes().p_w.z.finite().unwrap();
        assert_eq!(on_axis(&f, zp).baseline, Some(ExtReal::Finite(0.0)));
        assert_eq!(on_axis(&f, zp).cameras_seeing, 1);

        // Afocal: largest real baseline over the whole depth of field.
        let (eca, f) = field(CameraSpec::table_i_afocal());
        let max = (eca.len() - 1) as f64;
        let dof = eca.depth_of_field();
        let (a, b) = (dof.near.to_f64(), dof.far.to_f64());
        for k in 0..=50 {
            let z = a + (b - a) * k as f64 / 50.0;
            let p = on_axis(&f, z);
            let ExtReal::Finite(bl) = p.baseline.unwrap() else {
                panic!()
            };
            let steps = bl / eca.family().dc.abs();
            assert!((steps - max).abs() < 1e-9, "z = {z}: {steps} steps");
        }
        assert_eq!(
            f.zero_disparity_plane(),
            PlaneZ::Finite(eca.planes().p_w.z.finite().unwrap())
        );
    }

    #[test]
    fn unbounded_regions_are_infinite_not_nan() {
        let (_, f) = field(CameraSpec::table_i_focused());
        let p = on_axis(&f, 5000.0);
        assert_eq!(p.trans_accuracy, Some(ExtReal::PosInfinity));
        assert_eq!(p.long_accuracy, Some(ExtReal::PosInfinity));
        let p = f.query(ObjectPoint::AtInfinity { slope: 0.0 }, Quantities::ALL);
        assert!(p.cameras_seeing > 0);
        assert!(p.baseline_theory.unwrap().finite().unwrap() > 0.0);
        // Outside every field of view: undefined.
        let p = f.query(ObjectPoint::Finite { x: 1e6, z: 300.0 }, Quantities::ALL);
        assert_eq!(p.cameras_seeing, 0);
        assert_eq!(p.baseline, None);
    }

    #[test]
    fn disparity_vanishes_on_the_zero_disparity_plane() {
        let (_, f) = field(CameraSpec::table_i_afocal());
        let PlaneZ::Finite(z0) = f.zero_disparity_plane() else {
            panic!()
        };
        let d = f
            .disparity(3, 9, ObjectPoint::Finite { x: 0.0, z: z0 })
            .unwrap();
        assert!(d.abs() < 1e-9, "{d}");
        let near = f
            .disparity(
                3,
                9,
                ObjectPoint::Finite {
                    x: 0.0,
                    z: z0 - 50.0,
                },
            )
            .unwrap();
        let far = f
            .disparity(
                3,
                9,
                ObjectPoint::Finite {
                    x: 0.0,
                    z: z0 + 50.0,
                },
            )
            .unwrap();
        assert!(near * far < 0.0);
    }
}
