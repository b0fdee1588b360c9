//! General optical trains (paper Sec. IV-A, Figs. 3–4): any light-field
//! camera made of a sensor, optional relay optics, a directional
//! multiplexing unit (DMU) and optional main optics, reduced to its ECA.
//!
//! Every pixel/DMU-element pair that the pairing rule admits is a
//! two-aperture element: its pixel image
//! `L_main · L_DMU(e) · M(e) · L_relay · pixel` (with `M(e)` the mirror map of
//! a light-pipe copy) and its DMU image `L_main · element`. Elements that
//! share one DMU element's aperture form a virtual camera (one camera per
//! element, centred on the element's image). Everything is computed through
//! the homogeneous matrices of [`crate::optics`], applied in turn.
//!
//! Beyond the paper:
//! * **Existence** ([`Existence`]): pixels claimed by more than one element
//!   (over-filled micro-images) break the grouping; the ECA is then reported
//!   with each pixel kept by its nearest element and flagged as not exact.
//! * **Vignetting**: with `eca.vignetting` each element's DMU aperture is
//!   cropped to the rays from the pixel centre that pass every stop (optic
//!   diameters and the pupil); elements no ray gets through are dropped.
//!   Per-camera effective apertures are reported.
//! * **f-number matching** (Sec. IV-C, [`Matching`]): the micro-image width
//!   (the pupil projected through an element centre onto the sensor) over
//!   the micro-image pitch; above 1 the micro-images overlap, below 1 they
//!   leave gaps.
//!
//! ```
//! use eca_core::design::{DesignEca, DesignSpec};
//! let spec = DesignSpec::from_camera(&eca_core::CameraSpec::table_i_focused());
//! let eca = DesignEca::new(&spec.validate()?);
//! assert!(eca.existence().exact);
//! let core = eca_core::Eca::new(&eca_core::CameraSpec::table_i_focused().validate()?);
//! let (a, b) = (eca.cameras()[0].camera, core.camera(0).unwrap());
//! assert!((a.view_direction - b.view_direction).abs() < 1e-12);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

mod offsets;
mod spec;

pub use spec::{
    DESIGN_KEYS, Design, DesignEcaSpec, DesignSensorSpec, DesignSpec, DmuElement, DmuKind, DmuSpec,
    Grouping, Optic, OpticSpec, Pairing, Pupil, Section,
};

use alloc::vec::Vec;

pub use crate::existence::{Existence, ExistenceIssue};
use crate::float::Float;
use crate::homogeneous::HPoint;
use crate::optics::Transform;
use crate::properties::{CameraAperture, CameraPoints, VirtualCamera, on_plane};

/// One two-aperture element of a design.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DesignElement {
    /// Pixel index (0-based).
    pub pixel: u32,
    /// DMU element index (0-based, ascending centre).
    pub element: u32,
    /// Fraction of the element's aperture that rays from the pixel centre
    /// get through (1 without vignetting).
    pub fraction: f64,
    /// The effective DMU aperture `[lo, hi]` on the DMU plane (mm).
    pub effective: (f64, f64),
}

/// One virtual camera of a design with what the general path adds.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DesignCamera {
    /// The camera's properties (its `aperture` is
    /// [`CameraAperture::MicroLens`] of the DMU element index).
    pub camera: VirtualCamera,
    /// DMU element index.
    pub element: u32,
    /// Light-pipe copy number (0 for the real pickup lens), or the element
    /// index.
    pub label: i64,
    /// First and last paired pixel.
    pub pixels: (u32, u32),
    /// Number of paired pixels (elements) in the camera.
    pub paired: u32,
    /// Smallest and largest aperture fraction of its elements.
    pub fraction_min: f64,
    /// See `fraction_min`.
    pub fraction_max: f64,
    /// Object-side width of the aperture all its elements share after
    /// vignetting (mm, or a slope width at infinity); the nominal width
    /// without vignetting, 0 when they share nothing.
    pub effective_aperture: f64,
    /// Range of this camera's elements in [`DesignEca::elements`].
    pub elements: (usize, usize),
    /// The pixel offset from the micro-image centres of a pixel-offset
    /// camera ([`Grouping::PixelOffset`]); `None` for one camera per element.
    pub offset: Option<i64>,
    /// Pixel-offset cameras: the largest distance, on the camera's centre
    /// plane, between the centre and one element's own centre (where its
    /// chief ray crosses the grouping plane); mm, or a slope when that plane
    /// is at infinity. 0 for one camera per element.
    pub centre_spread: f64,
    /// Pixel-offset cameras: the largest angle between an element's chief
    /// ray and the ray from the camera centre to the element's lens (rad).
    /// 0 for one camera per element.
    pub direction_spread: f64,
}

/// The f-number matching check of Sec. IV-C.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Matching {
    /// Micro-image width on the sensor (the pupil projected through an
    /// element centre), mm.
    pub micro_image: f64,
    /// Micro-image pitch on the sensor, mm.
    pub micro_image_pitch: f64,
    /// `micro_image / micro_image_pitch`: 1 matched, > 1 over-filled
    /// (overlapping micro-images), < 1 under-filled (gaps).
    pub ratio: f64,
}

impl Matching {
    /// `matched` (within 1e-9), `over-filled` or `under-filled`.
    pub fn status(&self) -> &'static str {
        if (self.ratio - 1.0).abs_() <= 1e-9 {
            "matched"
        } else if self.ratio > 1.0 {
            "over-filled"
        } else {
            "under-filled"
        }
    }
}

/// The ECA of a general design.
#[derive(Clone, Debug)]
pub struct DesignEca {
    design: Design,
    /// The relay and main optics' matrices, computed once.
    relay: Vec<Transform>,
    main: Vec<Transform>,
    cameras: Vec<DesignCamera>,
    elements: Vec<DesignElement>,
    existence: Existence,
}

/// Points applied through a list of matrices in turn.
fn through(ms: &[Transform], mut p: HPoint) -> HPoint {
    for m in ms {
        p = m.apply(p);
    }
    p
}

fn mirror_matrix(e: &DmuElement) -> Transform {
    let (s, o) = e.mirror;
    Transform::from_rows([[s, 0.0, o], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
}

/// The element's map: its lens (if any), then its thin prism (if any), a
/// shear `x̂' = x̂ + δ ẑ` that adds `δ` to every slope and leaves the DMU
/// plane `z = 0` in place.
fn element_matrix(e: &DmuElement) -> Transform {
    let lens = match e.focal_length {
        Some(f) => {
            let mut l = crate::optics::Lens::thin(f, 0.0);
            l.axis_x = e.centre;
            l.matrix()
        }
        None => Transform::IDENTITY,
    };
    if e.deviation == 0.0 {
        lens
    } else {
        let prism =
            Transform::from_rows([[1.0, e.deviation, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        prism.then_after(lens)
    }
}

/// Where the line through `a` and `b` crosses the plane `z = z0`: its x, or
/// `None` when it is parallel to the plane (or the points coincide).
fn cross_x(a: HPoint, b: HPoint, z0: f64) -> Option<f64> {
    let alpha = b.z - z0 * b.w;
    let beta = -(a.z - z0 * a.w);
    let w = alpha * a.w + beta * b.w;
    let x = alpha * a.x + beta * b.x;
    if w == 0.0 || !(x / w).is_finite() {
        None
    } else {
        Some(x / w)
    }
}

/// The sub-interval `[t0, t1] ⊂ [0, 1]` where `|h0 + t (h1 - h0)| ≤ r`.
fn pass_interval(h0: Option<f64>, h1: Option<f64>, r: f64) -> Option<(f64, f64)> {
    let (h0, h1) = (h0?, h1?);
    let dh = h1 - h0;
    if dh == 0.0 {
        return (h0.abs_() <= r).then_some((0.0, 1.0));
    }
    let ta = (-r - h0) / dh;
    let tb = (r - h0) / dh;
    let (lo, hi) = if ta <= tb { (ta, tb) } else { (tb, ta) };
    let (lo, hi) = (lo.max(0.0), hi.min(1.0));
    (lo <= hi).then_some((lo, hi))
}

impl DesignEca {
    /// Pairs, crops and groups the elements of `design` into virtual cameras.
    ///
    /// Every two-aperture element is materialised (32 bytes each): memory
    /// and time are O(pixels × elements per pixel) — one per pixel for the
    /// cell and pupil rules, every element for [`Pairing::All`]. Callers
    /// facing untrusted sizes should bound `x().pixels` first (the `eca`
    /// command refuses more than 16 M elements).
    pub fn new(design: &Design) -> DesignEca {
        build(design, &design.x)
    }

    /// The ECA of the y section of a two-dimensional design.
    pub fn new_y(design: &Design) -> Option<DesignEca> {
        design.y_design().map(|d| DesignEca::new(&d))
    }

    /// The design.
    pub fn design(&self) -> &Design {
        &self.design
    }
    /// The virtual cameras, ascending by DMU element (or by pixel offset,
    /// for [`Grouping::PixelOffset`]).
    pub fn cameras(&self) -> &[DesignCamera] {
        &self.cameras
    }
    /// The two-aperture elements, grouped by camera, ascending by pixel.
    pub fn elements(&self) -> &[DesignElement] {
        &self.elements
    }
    /// Whether the ECA is exact.
    pub fn existence(&self) -> &Existence {
        &self.existence
    }

    /// The two-aperture element geometry: pixel image centre and edges, DMU
    /// image centre and edges (of the effective aperture with vignetting).
    pub fn element_geometry(&self, e: &DesignElement) -> crate::elements::TwoApertureElement {
        let d = &self.design;
        let el = &d.x.elements[e.element as usize];
        let main = &self.main;
        let full = full_chain(&self.relay, main, el);
        let x_v = pixel_x(&d.x, e.pixel as f64);
        let ds = d.x.pixel_pitch;
        let z = d.sensor_z;
        crate::elements::TwoApertureElement {
            lens: e.element,
            pixel: e.pixel,
            dmu_centre: through(main, HPoint::from_cartesian(el.centre, 0.0)),
            dmu_edges: [
                through(main, HPoint::from_cartesian(e.effective.0, 0.0)),
                through(main, HPoint::from_cartesian(e.effective.1, 0.0)),
            ],
            pixel_centre: through(&full, HPoint::from_cartesian(x_v, z)),
            pixel_edges: [
                through(&full, HPoint::from_cartesian(x_v - 0.5 * ds, z)),
                through(&full, HPoint::from_cartesian(x_v + 0.5 * ds, z)),
            ],
        }
    }

    /// The f-number matching check (Sec. IV-C) at the central element: the
    /// pupil projected through the element centre onto the sensor (its
    /// micro-image) against the spacing of neighbouring micro-image centres,
    /// both in the sensor's own coordinates (mirror copies folded back).
    /// `None` without a pupil diameter, for a pupil that is not on the object
    /// side of the DMU (`z > 0`), or for a degenerate sensor image.
    pub fn matching(&self) -> Option<Matching> {
        let d = &self.design;
        let pupil = d.pupil?;
        let dia = pupil.diameter?;
        if pupil.z <= 0.0 {
            return None;
        }
        let els = &d.x.elements;
        let mid = els.len() / 2;
        // Sensor plane in DMU space (after the relay); micro-images there.
        let s0 = through(&self.relay, HPoint::from_cartesian(0.0, d.sensor_z));
        let s1 = through(&self.relay, HPoint::from_cartesian(1.0, d.sensor_z));
        let zs = s0.to_cartesian()?.1;
        let mag = (on_plane(s1) - on_plane(s0)).abs_();
        // Projection of pupil point `px` through element `e`'s centre onto the
        // sensor image, folded back into the real sensor's coordinates.
        let proj = |px: f64, e: &DmuElement| -> Option<f64> {
            let x = cross_x(
                HPoint::from_cartesian(px, pupil.z),
                HPoint::from_cartesian(e.centre, 0.0),
                zs,
            )?;
            let (sign, offset) = e.mirror;
            Some((x - offset) * sign)
        };
        let e = &els[mid];
        let w = (proj(0.5 * dia, e)? - proj(-0.5 * dia, e)?).abs_();
        let pitch = if els.len() > 1 {
            let n = if mid + 1 < els.len() {
                mid + 1
            } else {
                mid - 1
            };
            (proj(0.0, &els[n])? - proj(0.0, e)?).abs_()
        } else {
            let mut a = *e;
            a.centre -= 0.5 * e.cell;
            let mut b = *e;
            b.centre += 0.5 * e.cell;
            (proj(0.0, &b)? - proj(0.0, &a)?).abs_()
        };
        if mag == 0.0 || pitch == 0.0 {
            return None;
        }
        Some(Matching {
            micro_image: w / mag,
            micro_image_pitch: pitch / mag,
            ratio: w / pitch,
        })
    }
}

fn pixel_x(s: &Section, v: f64) -> f64 {
    s.pixel_pitch * (v - (s.pixels as f64 - 1.0) * 0.5)
}

/// The matrices from the sensor to object space through element `e`.
fn full_chain(relay: &[Transform], main: &[Transform], e: &DmuElement) -> Vec<Transform> {
    let mut ms = Vec::with_capacity(relay.len() + main.len() + 2);
    ms.extend_from_slice(relay);
    ms.push(mirror_matrix(e));
    ms.push(element_matrix(e));
    ms.extend_from_slice(main);
    ms
}

struct Candidate {
    element: u32,
    /// Distance of the chief ray from the pupil centre (tie-break).
    miss: f64,
}

fn build(design: &Design, sec: &Section) -> DesignEca {
    let d = design;
    let relay: Vec<Transform> = d.relay.iter().map(|o| o.lens.matrix()).collect();
    let relay_inv: Vec<Option<Transform>> = relay.iter().map(Transform::try_inverse).collect();
    let main: Vec<Transform> = d.main.iter().map(|o| o.lens.matrix()).collect();
    let els = &sec.elements;
    let n_e = els.len();
    let mirrored = els.iter().any(|e| e.mirror != (1.0, 0.0));
    // Per pixel: its image in DMU space (after relay), before mirrors.
    let mut per_element: Vec<Vec<DesignElement>> = (0..n_e).map(|_| Vec::new()).collect();
    let mut conflicting = 0u32;
    let mut unpaired = 0u32;
    let mut cands: Vec<Candidate> = Vec::new();
    // Without relay optics a pixel's position on the DMU plane is the exact
    // product d_s·(v − c): straight-behind is then decided exactly.
    let exact_pixels = d.relay.is_empty();
    for v in 0..sec.pixels {
        let x_v = pixel_x(sec, v as f64);
        let p_relay = through(&relay, HPoint::from_cartesian(x_v, d.sensor_z));
        cands.clear();
        let consider = |i: usize, cands: &mut Vec<Candidate>| {
            let e = &els[i];
            let p = mirror_matrix(e).apply(p_relay);
            let hit = match d.pairing {
                Pairing::All => Some(0.0),
                Pairing::StraightBehind if exact_pixels => {
                    straight_behind_exact(sec, v, e).then(|| ((p.x / p.w) - e.centre).abs_())
                }
                Pairing::StraightBehind => {
                    let x = if p.w == 0.0 { None } else { Some(p.x / p.w) };
                    x.filter(|x| {
                        let lo = e.centre - 0.5 * e.cell;
                        lo <= *x && *x < lo + e.cell
                    })
                    .map(|x| (x - e.centre).abs_())
                }
                Pairing::MicroImageCentre => {
                    let pz = d.pupil.map_or(0.0, |p| p.z);
                    cross_x(p, HPoint::from_cartesian(0.0, pz), 0.0)
                        .filter(|x| {
                            let lo = e.centre - 0.5 * e.cell;
                            lo <= *x && *x < lo + e.cell
                        })
                        .map(|x| (x - e.centre).abs_())
                }
                Pairing::PupilProjection => {
                    let pu = d.pupil.unwrap_or(Pupil {
                        z: 0.0,
                        diameter: None,
                    });
                    let r = 0.5 * pu.diameter.unwrap_or(0.0);
                    cross_x(p, HPoint::from_cartesian(e.centre, 0.0), pu.z)
                        .filter(|x| x.abs_() <= r)
                        .map(|x| x.abs_())
                }
            };
            if let Some(miss) = hit {
                cands.push(Candidate {
                    element: i as u32,
                    miss,
                });
            }
        };
        match (d.regular, d.pairing, mirrored) {
            // Regular arrays under a cell rule: the candidate cell follows
            // from the crossing point; test it and its neighbours.
            (Some((c0, pitch)), Pairing::StraightBehind | Pairing::MicroImageCentre, false) => {
                let x = match d.pairing {
                    Pairing::StraightBehind => (p_relay.w != 0.0).then(|| p_relay.x / p_relay.w),
                    _ => cross_x(
                        p_relay,
                        HPoint::from_cartesian(0.0, d.pupil.map_or(0.0, |p| p.z)),
                        0.0,
                    ),
                };
                if let Some(x) = x {
                    let k = ((x - c0) / pitch + 0.5).floor_();
                    for dk in [-1.0, 0.0, 1.0] {
                        let i = k + dk;
                        if i >= 0.0 && i < n_e as f64 {
                            consider(i as usize, &mut cands);
                        }
                    }
                }
            }
            // Regular arrays under the pupil rule: the chief ray's height on
            // the pupil plane is affine in the element index, so the
            // candidates are a contiguous index range.
            (Some((c0, pitch)), Pairing::PupilProjection, false) => {
                let pu = d.pupil.unwrap_or(Pupil {
                    z: 0.0,
                    diameter: None,
                });
                let r = 0.5 * pu.diameter.unwrap_or(0.0);
                let h0 = cross_x(p_relay, HPoint::from_cartesian(c0, 0.0), pu.z);
                let h1 = cross_x(p_relay, HPoint::from_cartesian(c0 + pitch, 0.0), pu.z);
                match (h0, h1) {
                    (Some(h0), Some(h1)) if h1 != h0 => {
                        let ka = (-r - h0) / (h1 - h0);
                        let kb = (r - h0) / (h1 - h0);
                        let (lo, hi) = if ka <= kb { (ka, kb) } else { (kb, ka) };
                        let lo = (lo.floor_() - 1.0).max(0.0);
                        let hi = (hi.floor_() + 2.0).min(n_e as f64 - 1.0);
                        let mut i = lo;
                        while i <= hi {
                            consider(i as usize, &mut cands);
                            i += 1.0;
                        }
                    }
                    _ => {
                        for i in 0..n_e {
                            consider(i, &mut cands);
                        }
                    }
                }
            }
            _ => {
                for i in 0..n_e {
                    consider(i, &mut cands);
                }
            }
        }
        let chosen: Vec<u32> = match d.pairing {
            Pairing::All => cands.iter().map(|c| c.element).collect(),
            _ => {
                if cands.len() > 1 {
                    conflicting += 1;
                }
                cands
                    .iter()
                    .min_by(|a, b| a.miss.total_cmp(&b.miss))
                    .map(|c| c.element)
                    .into_iter()
                    .collect()
            }
        };
        let mut any = false;
        for i in chosen {
            let e = &els[i as usize];
            let (fraction, effective) = if d.vignetting {
                vignette(d, &relay_inv, &main, e, p_relay)
            } else {
                (
                    1.0,
                    (e.centre - 0.5 * e.aperture, e.centre + 0.5 * e.aperture),
                )
            };
            if fraction > 0.0 {
                any = true;
                per_element[i as usize].push(DesignElement {
                    pixel: v,
                    element: i,
                    fraction,
                    effective,
                });
            }
        }
        if !any {
            unpaired += 1;
        }
    }
    let mut existence = Existence {
        exact: conflicting == 0,
        conflicting_pixels: conflicting,
        unpaired_pixels: unpaired,
        issue: (conflicting > 0)
            .then_some(ExistenceIssue::ConflictingPixels { count: conflicting }),
    };
    if d.grouping == Grouping::PixelOffset {
        match offsets::group(d, sec, &relay, &main, &per_element) {
            Some(g) => {
                if g.spread > g.tolerance && existence.issue.is_none() {
                    existence.exact = false;
                    existence.issue = Some(ExistenceIssue::UnequalOffsets { spread: g.spread });
                }
                return DesignEca {
                    design: d.clone(),
                    relay,
                    main,
                    cameras: g.cameras,
                    elements: g.elements,
                    existence,
                };
            }
            None => {
                existence.exact = false;
                existence.issue = Some(ExistenceIssue::OffsetsUndefined);
            }
        }
    }
    let mut cameras = Vec::new();
    let mut elements = Vec::new();
    for (i, list) in per_element.into_iter().enumerate() {
        if list.is_empty() {
            continue;
        }
        let start = elements.len();
        elements.extend_from_slice(&list);
        let end = elements.len();
        cameras.push(camera(
            d,
            sec,
            &relay,
            &main,
            i as u32,
            cameras.len() as u32,
            &elements[start..end],
            (start, end),
        ));
    }
    DesignEca {
        design: d.clone(),
        relay,
        main,
        cameras,
        elements,
        existence,
    }
}

/// Straight-behind, decided exactly on the binary inputs: the mirrored pixel
/// relative to the element centre, `sign·(x_v − L)` with `x_v = d_s·(v − c)`
/// and `L = p·q + r`, lies in `[−cell/2, cell/2)` (half-open toward +x in
/// the unfolded frame).
fn straight_behind_exact(sec: &Section, v: u32, e: &DmuElement) -> bool {
    use crate::numeric::{TermList, push_prod};
    use core::cmp::Ordering;
    let a = v as f64 - (sec.pixels as f64 - 1.0) * 0.5;
    let (p, q, r) = e.local_centre;
    let sign_of = |half: f64| {
        let mut t = TermList::new();
        push_prod(&mut t, sec.pixel_pitch, a);
        push_prod(&mut t, -p, q);
        t.push(-r);
        t.push(half);
        t.sign()
    };
    // d = x_v − L; s·d ∈ [−h, h) with h = cell/2.
    let h = 0.5 * e.cell;
    if e.mirror.0 > 0.0 {
        sign_of(h) != Ordering::Less && sign_of(-h) == Ordering::Less
    } else {
        // −d ∈ [−h, h) ⇔ d ∈ (−h, h].
        sign_of(h) == Ordering::Greater && sign_of(-h) != Ordering::Greater
    }
}

/// The part of element `e`'s aperture that rays from the pixel (at
/// `p_relay` in DMU space, before the mirror map) get through every stop.
fn vignette(
    d: &Design,
    relay_inv: &[Option<Transform>],
    main: &[Transform],
    e: &DmuElement,
    p_relay: HPoint,
) -> (f64, (f64, f64)) {
    let u0 = e.centre - 0.5 * e.aperture;
    let u1 = e.centre + 0.5 * e.aperture;
    let mirror = mirror_matrix(e);
    let p = mirror.apply(p_relay);
    let ends = [
        HPoint::from_cartesian(u0, 0.0),
        HPoint::from_cartesian(u1, 0.0),
    ];
    let mut t = (0.0f64, 1.0f64);
    let clip = |iv: Option<(f64, f64)>, t: &mut (f64, f64)| match iv {
        Some((a, b)) => {
            t.0 = t.0.max(a);
            t.1 = t.1.min(b);
        }
        None => *t = (1.0, 0.0),
    };
    // Relay stops: carry the ray back through the mirror and the relay
    // optics after each stop.
    for (k, o) in d.relay.iter().enumerate().rev() {
        let Some(r) = o.diameter else { continue };
        let mut pts = [p, ends[0], ends[1]];
        let mut ok = true;
        for mi in
            core::iter::once(mirror.try_inverse()).chain(relay_inv[k + 1..].iter().rev().copied())
        {
            match mi {
                Some(mi) => {
                    for q in pts.iter_mut() {
                        *q = mi.apply(*q);
                    }
                }
                None => ok = false,
            }
        }
        let z0 = o.lens.exit_plane_z();
        let iv = if ok {
            pass_interval(
                cross_x(pts[0], pts[1], z0),
                cross_x(pts[0], pts[2], z0),
                0.5 * r,
            )
        } else {
            None
        };
        clip(iv, &mut t);
    }
    // After the element: the pupil, then each main optic.
    let lm = element_matrix(e);
    let mut pts = [lm.apply(p), ends[0], ends[1]];
    if let Some(Pupil {
        z,
        diameter: Some(r),
    }) = d.pupil
    {
        // A pupil given apart from the optics (an exit pupil).
        let at_optic = d.main.iter().any(|o| o.lens.principal_plane_z == z)
            || d.relay.iter().any(|o| o.lens.principal_plane_z == z);
        if !at_optic && z > 0.0 {
            let iv = pass_interval(
                cross_x(pts[0], pts[1], z),
                cross_x(pts[0], pts[2], z),
                0.5 * r,
            );
            clip(iv, &mut t);
        }
    }
    for (o, m) in d.main.iter().zip(main) {
        if let Some(r) = o.diameter {
            let z0 = o.lens.principal_plane_z;
            let iv = pass_interval(
                cross_x(pts[0], pts[1], z0),
                cross_x(pts[0], pts[2], z0),
                0.5 * r,
            );
            clip(iv, &mut t);
        }
        for q in pts.iter_mut() {
            *q = m.apply(*q);
        }
    }
    if t.0 >= t.1 {
        return (0.0, (e.centre, e.centre));
    }
    let lo = u0 + t.0 * (u1 - u0);
    let hi = u0 + t.1 * (u1 - u0);
    (t.1 - t.0, (lo, hi))
}

#[allow(clippy::too_many_arguments)]
fn camera(
    d: &Design,
    sec: &Section,
    relay: &[Transform],
    main: &[Transform],
    element: u32,
    index: u32,
    list: &[DesignElement],
    range: (usize, usize),
) -> DesignCamera {
    let e = &sec.elements[element as usize];
    let full = full_chain(relay, main, e);
    let v_lo = list.iter().map(|x| x.pixel).min().unwrap_or(0);
    let v_hi = list.iter().map(|x| x.pixel).max().unwrap_or(0);
    let z = d.sensor_z;
    let pix = |v: f64| through(&full, HPoint::from_cartesian(pixel_x(sec, v), z));
    let dmu = |x: f64| through(main, HPoint::from_cartesian(x, 0.0));
    let cam = VirtualCamera::from_points(CameraPoints {
        index,
        aperture: CameraAperture::MicroLens(element),
        centre: dmu(e.centre),
        aperture_edges: [
            dmu(e.centre - 0.5 * e.aperture),
            dmu(e.centre + 0.5 * e.aperture),
        ],
        sensor_edges: [pix(v_lo as f64 - 0.5), pix(v_hi as f64 + 0.5)],
        sensor_mid: pix((v_lo as f64 + v_hi as f64) * 0.5),
        pixels: v_hi - v_lo + 1,
        first_element: v_lo,
        exit_z: d.exit_z(),
    });
    let fraction_min = list.iter().map(|x| x.fraction).fold(f64::MAX, f64::min);
    let fraction_max = list.iter().map(|x| x.fraction).fold(0.0, f64::max);
    let common_lo = list.iter().map(|x| x.effective.0).fold(f64::MIN, f64::max);
    let common_hi = list.iter().map(|x| x.effective.1).fold(f64::MAX, f64::min);
    let effective_aperture = if common_lo < common_hi {
        (on_plane(dmu(common_hi)) - on_plane(dmu(common_lo))).abs_()
    } else {
        0.0
    };
    DesignCamera {
        camera: cam,
        element,
        label: e.label,
        pixels: (v_lo, v_hi),
        paired: list.len() as u32,
        fraction_min,
        fraction_max,
        effective_aperture,
        elements: range,
        offset: None,
        centre_spread: 0.0,
        direction_spread: 0.0,
    }
}

#[cfg(test)]
mod tests;
