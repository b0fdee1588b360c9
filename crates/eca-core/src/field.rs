//! Field properties: what several virtual cameras see together (paper
//! Sec. IV-B and V-D, Figs. 5, 11, 12; definitions of DESIGN.md §3).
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

/// The continuous camera family: camera `τ` has centre value `c0 + τ dc` and
/// ideal sensor `[l0 + τ de, h0 + τ de]`; `pixel` is the ideal virtual
/// pixel width. Values are positions on their planes (x, or slopes at
/// infinity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Family {
    /// Centre value at `τ = 0`.
    pub c0: f64,
    /// Centre step per unit `τ`.
    pub dc: f64,
    /// Lower sensor edge at `τ = 0`.
    pub l0: f64,
    /// Upper sensor edge at `τ = 0`.
    pub h0: f64,
    /// Sensor edge step per unit `τ`.
    pub de: f64,
    /// Ideal virtual pixel width (> 0).
    pub pixel: f64,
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
        Field {
            centre_z,
            sensor_z,
            cams,
            family,
            jitter,
            dof: eca.depth_of_field(),
            kind: eca.kind(),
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
                let lambda = (zs - zc) / (z - zc);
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
                let k = 1.0 / (z - zc);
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
    fn candidates(&self, proj: Proj) -> (usize, usize) {
        let n = self.cams.len();
        if n == 0 {
            return (1, 0);
        }
        let f = &self.family;
        // Camera τ sees the point iff l0 + τ de - J ≤ a + b (c0 + τ dc) ≤ h0 + τ de + J,
        // i.e. l0 - J - a - b c0 ≤ τ κ ≤ h0 + J - a - b c0 with κ = b dc - de.
        let kappa = proj.b * f.dc - f.de;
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
            Some(p) => self.candidates(p),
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
            self.projection(point).map(|p| self.theory_ends(p))
        } else {
            None
        };
        if want.baseline_theory {
            out.baseline_theory = match theory {
                // On the centre plane only the family camera through the
                // point sees it.
                None if self.on_centre_plane(point) => Some(ExtReal::Finite(0.0)),
                Some(TheoryEnds::Bounded(ta, tb)) => Some(self.family_distance(ta, tb)),
                Some(TheoryEnds::All) => Some(ExtReal::PosInfinity),
                Some(TheoryEnds::None) | None => None,
            };
        }
        if want.accuracy {
            if let (Some((a, b)), true) = (extreme, count >= 2) {
                let (t, l) = self.real_accuracy(point, a as usize, b as usize);
                out.trans_accuracy = Some(t);
                out.long_accuracy = Some(l);
            }
        }
        if want.accuracy_theory {
            match theory {
                Some(TheoryEnds::Bounded(ta, tb)) if ta != tb => {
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
            EcaKind::AfocalQw => (cb.c - ca.c).abs_(),
            _ => ((cb.tau - ca.tau) * self.family.dc).abs_(),
        };
        ExtReal::Finite(d)
    }

    fn family_distance(&self, ta: f64, tb: f64) -> ExtReal {
        if self.centre_z.is_at_infinity() {
            return if ta == tb {
                ExtReal::Finite(0.0)
            } else {
                ExtReal::PosInfinity
            };
        }
        ExtReal::Finite(((tb - ta) * self.family.dc).abs_())
    }

    fn theory_ends(&self, proj: Proj) -> TheoryEnds {
        let f = &self.family;
        let kappa = proj.b * f.dc - f.de;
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
        if ta <= tb {
            TheoryEnds::Bounded(ta, tb)
        } else {
            TheoryEnds::Bounded(tb, ta)
        }
    }

    /// Width at the point's depth of one ideal pixel's cone.
    fn footprint(&self, point: ObjectPoint) -> Option<ExtReal> {
        let ObjectPoint::Finite { z, .. } = point else {
            return Some(ExtReal::PosInfinity);
        };
        let w = match (self.centre_z, self.sensor_z) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => {
                self.family.pixel * ((z - zc) / (zs - zc)).abs_()
            }
            (PlaneZ::Infinity, _) => self.family.pixel,
            (PlaneZ::Finite(zc), PlaneZ::Infinity) => self.family.pixel * (z - zc).abs_(),
        };
        Some(ExtReal::Finite(w))
    }

    fn centre_point(&self, c: f64) -> Pt {
        match self.centre_z {
            PlaneZ::Finite(z) => Pt::Point(c, z),
            PlaneZ::Infinity => Pt::Dir(c),
        }
    }

    fn sensor_point(&self, e: f64) -> Pt {
        match self.sensor_z {
            PlaneZ::Finite(z) => Pt::Point(e, z),
            PlaneZ::Infinity => Pt::Dir(e),
        }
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
            wedges[k] = self.wedge(cam.c, e0, e1, (x, z), proj);
        }
        region_extent(&wedges, (x, z))
    }

    fn theory_accuracy(&self, point: ObjectPoint, ta: f64, tb: f64) -> (ExtReal, ExtReal) {
        let ObjectPoint::Finite { x, z } = point else {
            return (ExtReal::PosInfinity, ExtReal::PosInfinity);
        };
        let Some(proj) = self.projection(point) else {
            return (ExtReal::PosInfinity, ExtReal::PosInfinity);
        };
        let f = self.family;
        let mut wedges = [Wedge::EMPTY; 2];
        for (k, &t) in [ta, tb].iter().enumerate() {
            let c = f.c0 + t * f.dc;
            let p = proj.a + proj.b * c;
            wedges[k] = self.wedge(c, p - 0.5 * f.pixel, p + 0.5 * f.pixel, (x, z), proj);
        }
        region_extent(&wedges, (x, z))
    }

    /// The pixel cone of centre `c` over sensor values `[e0, e1]`, as the two
    /// half-planes that contain the nappe on the point's side.
    fn wedge(&self, c: f64, e0: f64, e1: f64, x: (f64, f64), proj: Proj) -> Wedge {
        let centre = self.centre_point(c);
        // Interior reference: the point at the query depth that projects onto
        // the pixel centre (p = a + b c is affine in x at fixed depth).
        let pm = 0.5 * (e0 + e1);
        let p_here = proj.a + proj.b * c;
        let dpdx = self.dp_dx(x.1);
        let inside = if dpdx != 0.0 {
            (x.0 + (pm - p_here) / dpdx, x.1)
        } else {
            x
        };
        let mut lines = [Line::ZERO; 2];
        for (k, e) in [e0, e1].into_iter().enumerate() {
            lines[k] = Line::through(centre, self.sensor_point(e)).oriented(inside);
        }
        Wedge { lines }
    }

    /// `∂p/∂x` at depth `z` (the factor `λ` of the projection).
    fn dp_dx(&self, z: f64) -> f64 {
        match (self.centre_z, self.sensor_z) {
            (PlaneZ::Finite(zc), PlaneZ::Finite(zs)) => (zs - zc) / (z - zc),
            (PlaneZ::Infinity, _) => 1.0,
            (PlaneZ::Finite(zc), PlaneZ::Infinity) => 1.0 / (z - zc),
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
        let step = |a: f64, b: f64, n: usize, i: usize| {
            if n <= 1 {
                a
            } else {
                a + (b - a) * (i as f64 / (n - 1) as f64)
            }
        };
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

enum TheoryEnds {
    Bounded(f64, f64),
    All,
    None,
}

impl DepthOfField {
    /// Whether points at infinity are in the depth of field.
    pub fn contains_infinity(&self) -> bool {
        use crate::properties::DofStatus;
        match self.status {
            DofStatus::Finite => false,
            DofStatus::Hyperfocal | DofStatus::Infinite => true,
        }
    }
}

/// A finite point or a direction (slope) at infinity.
#[derive(Clone, Copy, Debug)]
enum Pt {
    Point(f64, f64),
    Dir(f64),
}

/// A line `n · (q - p0) = 0`, oriented so that `n · (q - p0) ≥ 0` is the
/// kept side.
#[derive(Clone, Copy, Debug)]
struct Line {
    p0: (f64, f64),
    d: (f64, f64),
    n: (f64, f64),
}

impl Line {
    const ZERO: Line = Line {
        p0: (0.0, 0.0),
        d: (0.0, 1.0),
        n: (1.0, 0.0),
    };

    fn through(a: Pt, b: Pt) -> Line {
        let (p0, d) = match (a, b) {
            (Pt::Point(xa, za), Pt::Point(xb, zb)) => ((xa, za), (xb - xa, zb - za)),
            (Pt::Point(xa, za), Pt::Dir(s)) => ((xa, za), (s, 1.0)),
            (Pt::Dir(s), Pt::Point(xb, zb)) => ((xb, zb), (s, 1.0)),
            (Pt::Dir(_), Pt::Dir(s)) => ((0.0, 0.0), (s, 1.0)),
        };
        Line {
            p0,
            d,
            n: (-d.1, d.0),
        }
    }

    fn oriented(mut self, inside: (f64, f64)) -> Line {
        if self.eval(inside) < 0.0 {
            self.n = (-self.n.0, -self.n.1);
        }
        self
    }

    fn eval(&self, q: (f64, f64)) -> f64 {
        self.n.0 * (q.0 - self.p0.0) + self.n.1 * (q.1 - self.p0.1)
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

/// x- and z-extent of the intersection of two wedges (a convex region, the
/// cell of Fig. 5), infinite when unbounded.
fn region_extent(w: &[Wedge; 2], x: (f64, f64)) -> (ExtReal, ExtReal) {
    let lines = [w[0].lines[0], w[0].lines[1], w[1].lines[0], w[1].lines[1]];
    let scale = lines
        .iter()
        .map(|l| l.p0.0.abs_().max(l.p0.1.abs_()))
        .fold(x.0.abs_().max(x.1.abs_()), f64::max)
        .max(1.0);
    let tol = 1e-9 * scale;
    // Recession directions: d with n_k · d ≥ 0 for all k. The cone's edges
    // are among the lines' directions.
    let mut rec: [(f64, f64); 8] = [(0.0, 0.0); 8];
    let mut nrec = 0;
    for l in &lines {
        let len = (l.d.0 * l.d.0 + l.d.1 * l.d.1).sqrt_();
        if len == 0.0 {
            continue;
        }
        for s in [1.0, -1.0] {
            let d = (s * l.d.0 / len, s * l.d.1 / len);
            if lines.iter().all(|m| {
                let nl = (m.n.0 * m.n.0 + m.n.1 * m.n.1).sqrt_();
                m.n.0 * d.0 + m.n.1 * d.1 >= -1e-12 * nl
            }) {
                rec[nrec] = d;
                nrec += 1;
            }
        }
    }
    let mut x_inf = false;
    let mut z_inf = false;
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
    let (mut xmin, mut xmax, mut zmin, mut zmax) = (x.0, x.0, x.1, x.1);
    for i in 0..4 {
        for j in i + 1..4 {
            let (a, b) = (&lines[i], &lines[j]);
            let det = a.d.0 * (-b.d.1) - a.d.1 * (-b.d.0);
            if det == 0.0 {
                continue;
            }
            // a.p0 + s a.d = b.p0 + t b.d.
            let rx = b.p0.0 - a.p0.0;
            let rz = b.p0.1 - a.p0.1;
            let s = (rx * (-b.d.1) - rz * (-b.d.0)) / det;
            let v = (a.p0.0 + s * a.d.0, a.p0.1 + s * a.d.1);
            if lines.iter().all(|l| {
                let nl = (l.n.0 * l.n.0 + l.n.1 * l.n.1).sqrt_();
                l.eval(v) >= -tol * nl
            }) {
                xmin = xmin.min(v.0);
                xmax = xmax.max(v.0);
                zmin = zmin.min(v.1);
                zmax = zmax.max(v.1);
            }
        }
    }
    let t = if x_inf {
        ExtReal::PosInfinity
    } else {
        ExtReal::Finite(xmax - xmin)
    };
    let l = if z_inf {
        ExtReal::PosInfinity
    } else {
        ExtReal::Finite(zmax - zmin)
    };
    (t, l)
}

impl Eca {
    /// The continuous, unclamped camera family (see [`Family`]).
    pub fn family(&self) -> Family {
        let m = self.sensor.afocal.as_ref().map_or(1, |g| g.m);
        match &self.main.terms {
            Some(t) => t.family(self.kind(), m),
            None => crate::eca::matrix::family(self, m),
        }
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
