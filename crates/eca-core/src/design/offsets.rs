//! Sub-aperture cameras of a general design: the two-aperture elements
//! grouped by their pixel's offset from the micro-image centre of its DMU
//! element ([`Grouping::PixelOffset`](super::Grouping::PixelOffset)).
//!
//! The micro-image centre of an element is where its *grouping ray* meets
//! the sensor's image in DMU space: the ray through the element centre
//! along the axis under straight-behind pairing, the ray from the pupil
//! centre through the element centre under the pupil rules. A pixel's
//! offset is its index minus the nearest pixel to that point (ties to the
//! higher pixel). For an afocal array the chief rays of one offset then
//! meet, when the offsets are equal, at one point of the *grouping plane*:
//! at infinity (so the camera is centred on Q_W, the main optics' front
//! focal plane) for straight-behind pairing, on the pupil plane (so on the
//! entrance pupil) for the pupil rules. Where the offsets differ (a
//! micro-image pitch that is not a whole number of pixels), the camera's
//! centre is the mean of its chief rays' crossings with the grouping plane,
//! and each camera reports the spread of its elements about it.
//!
//! The depth of field is the elements' own: the pixel's image through its
//! element as the aperture and the element's image as the pixel, which the
//! grouping does not change.

use alloc::collections::BTreeMap;
use alloc::vec::Vec;

use super::{
    Design, DesignCamera, DesignElement, DmuElement, Pairing, Section, cross_x, full_chain,
    mirror_matrix, pixel_x, through,
};
use crate::float::Float;
use crate::homogeneous::HPoint;
use crate::optics::Transform;
use crate::properties::{
    CameraAperture, CameraPoints, VirtualCamera, dof_from, line_slope, on_plane, plane_of,
};

/// The cameras of the pixel-offset grouping.
pub(super) struct Grouped {
    pub cameras: Vec<DesignCamera>,
    pub elements: Vec<DesignElement>,
    /// The largest deviation of an element's offset from its camera's
    /// (mean) offset, mm in the sensor's image in DMU space.
    pub spread: f64,
    /// The spread below which offsets count as equal (rounding of the
    /// micro-image centres' positions): 1e-9 pixel per pixel of the sensor.
    pub tolerance: f64,
}

/// One element with its offset's fractional deviation (pixels).
struct Member {
    element: DesignElement,
    deviation: f64,
}

/// The grouping plane: `None` at infinity (straight-behind), else the
/// pupil plane's z.
fn grouping_plane(d: &Design) -> Option<f64> {
    match d.pairing {
        Pairing::StraightBehind => None,
        _ => d.pupil.map(|p| p.z).filter(|z| *z != 0.0),
    }
}

/// Where the grouping ray of element `e` meets the plane `z` (DMU space).
fn micro_image_centre(e: &DmuElement, plane: Option<f64>, z: f64) -> Option<f64> {
    match plane {
        None => Some(e.centre),
        Some(pz) => cross_x(
            HPoint::from_cartesian(0.0, pz),
            HPoint::from_cartesian(e.centre, 0.0),
            z,
        ),
    }
}

/// The point of the chief ray through `c` and `q` on the grouping plane (a
/// direction when the plane is at infinity).
fn on_grouping_plane(c: HPoint, q: HPoint, plane: Option<f64>) -> Option<HPoint> {
    match plane {
        None => Some(HPoint {
            x: line_slope(c, q),
            z: 1.0,
            w: 0.0,
        }),
        Some(pz) => cross_x(c, q, pz).map(|x| HPoint::from_cartesian(x, pz)),
    }
}

/// Groups the paired elements (`per_element[i]`: element `i`'s elements,
/// ascending by pixel) by pixel offset. `None` when the sensor's image in
/// DMU space is at infinity (no offsets).
pub(super) fn group(
    d: &Design,
    sec: &Section,
    relay: &[Transform],
    main: &[Transform],
    per_element: &[Vec<DesignElement>],
) -> Option<Grouped> {
    let plane = grouping_plane(d);
    let p0 = through(relay, HPoint::from_cartesian(pixel_x(sec, 0.0), d.sensor_z));
    let p1 = through(relay, HPoint::from_cartesian(pixel_x(sec, 1.0), d.sensor_z));
    let mut groups: BTreeMap<i64, Vec<Member>> = BTreeMap::new();
    let mut pitch = 0.0f64;
    for (i, list) in per_element.iter().enumerate() {
        if list.is_empty() {
            continue;
        }
        let e = &sec.elements[i];
        let m = mirror_matrix(e);
        let (x0, z) = m.apply(p0).to_cartesian()?;
        let (x1, _) = m.apply(p1).to_cartesian()?;
        let step = x1 - x0;
        if step == 0.0 || !step.is_finite() {
            return None;
        }
        pitch = step.abs_();
        let a = (micro_image_centre(e, plane, z)? - x0) / step;
        if !a.is_finite() {
            return None;
        }
        let anchor = (a + 0.5).floor_();
        for el in list {
            let u = el.pixel as i64 - anchor as i64;
            groups.entry(u).or_default().push(Member {
                element: *el,
                deviation: anchor - a,
            });
        }
    }
    let mut cameras = Vec::with_capacity(groups.len());
    let mut elements = Vec::new();
    let mut spread = 0.0f64;
    for (u, members) in groups {
        let mean = members.iter().map(|m| m.deviation).sum::<f64>() / members.len() as f64;
        let dev = members
            .iter()
            .fold(0.0f64, |s, m| s.max((m.deviation - mean).abs_()));
        spread = spread.max(dev * pitch);
        let start = elements.len();
        elements.extend(members.iter().map(|m| m.element));
        let index = cameras.len() as u32;
        cameras.push(camera(
            d,
            sec,
            relay,
            main,
            plane,
            u,
            index,
            &elements[start..],
            (start, elements.len()),
        )?);
    }
    Some(Grouped {
        cameras,
        elements,
        spread,
        tolerance: crate::numeric::tol::PITCH_RATIO * sec.pixels as f64 * pitch,
    })
}

/// The camera of offset `u` from its elements (ascending by DMU element).
#[allow(clippy::too_many_arguments)]
fn camera(
    d: &Design,
    sec: &Section,
    relay: &[Transform],
    main: &[Transform],
    plane: Option<f64>,
    u: i64,
    index: u32,
    list: &[DesignElement],
    range: (usize, usize),
) -> Option<DesignCamera> {
    let z = d.sensor_z;
    let ds = sec.pixel_pitch;
    let lens = |i: u32| HPoint::from_cartesian(sec.elements[i as usize].centre, 0.0);
    // Each element's chief ray in DMU space: its lens centre and its
    // pixel's image through the element.
    let dmu_chain = |e: &DmuElement| full_chain(relay, &[], e);
    let pixel_image = |el: &DesignElement, dv: f64| {
        let e = &sec.elements[el.element as usize];
        through(
            &dmu_chain(e),
            HPoint::from_cartesian(pixel_x(sec, el.pixel as f64 + dv), z),
        )
    };
    let mut own = Vec::with_capacity(list.len());
    for el in list {
        own.push(on_grouping_plane(
            lens(el.element),
            pixel_image(el, 0.0),
            plane,
        )?);
    }
    // The camera centre: the mean crossing (mean slope at infinity).
    let n = own.len() as f64;
    let centre_dmu = match plane {
        None => HPoint {
            x: own.iter().map(|p| p.x).sum::<f64>() / n,
            z: 1.0,
            w: 0.0,
        },
        Some(pz) => HPoint::from_cartesian(own.iter().map(|p| p.x / p.w).sum::<f64>() / n, pz),
    };
    let centre = through(main, centre_dmu);
    let first = list.iter().map(|e| e.element).min().unwrap_or(0);
    let last = list.iter().map(|e| e.element).max().unwrap_or(0);
    let (ef, el) = (&sec.elements[first as usize], &sec.elements[last as usize]);
    let dmu = |x: f64| through(main, HPoint::from_cartesian(x, 0.0));
    // The aperture: the reference (middle) element's pixel window on the
    // grouping plane.
    let mid = &list[list.len() / 2];
    let window = |dv: f64| {
        on_grouping_plane(lens(mid.element), pixel_image(mid, dv), plane).map(|p| through(main, p))
    };
    let (w_lo, w_hi) = (window(-0.5)?, window(0.5)?);
    let mut cam = VirtualCamera::from_points(CameraPoints {
        index,
        aperture: CameraAperture::PixelOffset(u),
        centre,
        aperture_edges: [w_lo, w_hi],
        sensor_edges: [
            dmu(ef.centre - 0.5 * ef.cell),
            dmu(el.centre + 0.5 * el.cell),
        ],
        sensor_mid: dmu(0.5 * (ef.centre + el.centre)),
        pixels: last - first + 1,
        first_element: first,
        exit_z: d.exit_z(),
    });
    // The elements' own depth of field: their pixel's image (through the
    // element and the main optics) as the aperture, the element's image as
    // the pixel.
    let e_mid = &sec.elements[mid.element as usize];
    let chain = full_chain(relay, main, e_mid);
    let x_v = pixel_x(sec, mid.pixel as f64);
    let px = |x: f64| through(&chain, HPoint::from_cartesian(x, z));
    let (q_lo, q_hi) = (px(x_v - 0.5 * ds), px(x_v + 0.5 * ds));
    cam.depth_of_field = dof_from(
        plane_of(px(x_v)),
        on_plane(q_hi) - on_plane(q_lo),
        cam.sensor.plane,
        cam.sensor.pixel_pitch,
    );
    // Spreads, in object space.
    let c_on = on_plane(centre);
    let mut centre_spread = 0.0f64;
    let mut direction_spread = 0.0f64;
    for (el, p) in list.iter().zip(&own) {
        centre_spread = centre_spread.max((on_plane(through(main, *p)) - c_on).abs_());
        let l = dmu(sec.elements[el.element as usize].centre);
        let q = through(main, pixel_image(el, 0.0));
        let chief = line_slope(l, q).atan_();
        let from_centre = line_slope(centre, l).atan_();
        direction_spread = direction_spread.max((chief - from_centre).abs_());
    }
    let v_lo = list.iter().map(|x| x.pixel).min().unwrap_or(0);
    let v_hi = list.iter().map(|x| x.pixel).max().unwrap_or(0);
    Some(DesignCamera {
        camera: cam,
        element: first,
        label: u,
        pixels: (v_lo, v_hi),
        paired: list.len() as u32,
        fraction_min: list.iter().map(|x| x.fraction).fold(f64::MAX, f64::min),
        fraction_max: list.iter().map(|x| x.fraction).fold(0.0, f64::max),
        effective_aperture: cam.aperture_pitch.abs_(),
        elements: range,
        offset: Some(u),
        centre_spread,
        direction_spread,
    })
}
