//! Two-aperture elements: a pixel and the DMU element it is paired with, as
//! imaged into object space (paper Sec. III-A, Fig. 2). The unit of the
//! phase-space view and of `eca elements`.

use crate::homogeneous::HPoint;

/// A two-aperture element (paper Fig. 2, right): the images of a pixel and of
/// its micro-lens aperture in object space. Edges are ordered by ascending
/// element coordinate (lower edge first, before imaging).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoApertureElement {
    /// Micro-lens index `t`.
    pub lens: u32,
    /// Pixel index `v`.
    pub pixel: u32,
    /// Centre of the micro-lens image (on P_W).
    pub dmu_centre: HPoint,
    /// Edges of the micro-lens image.
    pub dmu_edges: [HPoint; 2],
    /// Centre of the pixel image (on Q_W).
    pub pixel_centre: HPoint,
    /// Edges of the pixel image.
    pub pixel_edges: [HPoint; 2],
}

/// The two-aperture elements of the ideal camera `cam`, one per element of
/// its virtual sensor: the camera's aperture (the image of its shared
/// aperture, `|aperture_pitch|` wide at the centre) with that element's
/// image. For a micro-lens camera the aperture is the lens image (P_W) and
/// the sensor elements are pixel images (Q_W); for a pixel-offset camera the
/// roles swap, and `pixel` is `u32::MAX` (the pixel at the camera's offset
/// depends on the lens; the view does not hold it). A camera's elements are exactly these when its pairing
/// groups them exactly (the section ECA of a regular array); where the
/// pairing groups approximately, as for a non-integer number of pixels per
/// lens, the existence check measures how far the true elements are.
///
/// This is how a section of a two-dimensional ECA (one row or column of its
/// cameras' x or y views) gets its phase space.
///
/// ```
/// use eca_core::{CameraSpec, Eca, elements::camera_elements};
/// let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
/// let cam = eca.camera(136).unwrap();
/// let from_view: Vec<_> = camera_elements(&cam).collect();
/// assert_eq!(from_view.len(), cam.sensor.pixels as usize);
/// let (t, v) = eca.camera_elements(136).next().unwrap();
/// let core = eca.element_of(t, v);
/// assert!(from_view[0].pixel_edges[0].same_point(&core.pixel_edges[0], 1e-12));
/// # Ok::<(), eca_core::SpecError>(())
/// ```
pub fn camera_elements(
    cam: &crate::VirtualCamera,
) -> impl Iterator<Item = TwoApertureElement> + '_ {
    use crate::homogeneous::{PlaneZ, Position};
    use crate::properties::CameraAperture;
    let on_plane = |plane: PlaneZ, u: f64| match plane {
        PlaneZ::Finite(z) => HPoint::from_cartesian(u, z),
        PlaneZ::Infinity => HPoint::direction(u, 1.0),
    };
    let half = 0.5 * cam.aperture_pitch;
    let (centre, plane) = match cam.centre {
        Position::Finite { x, z } => (x, PlaneZ::Finite(z)),
        Position::AtInfinity { slope } => (slope, PlaneZ::Infinity),
    };
    let aperture = [
        on_plane(plane, centre - half),
        on_plane(plane, centre + half),
    ];
    let aperture_centre = on_plane(plane, centre);
    let s = &cam.sensor;
    // The image of the first element's lower edge: the extent's lower end
    // for a positive pitch, its upper end for an inverted image.
    let first = if s.pixel_pitch >= 0.0 { s.min } else { s.max };
    (0..s.pixels).map(move |k| {
        let lo = first + f64::from(k) * s.pixel_pitch;
        let hi = first + f64::from(k + 1) * s.pixel_pitch;
        let mid = first + (f64::from(k) + 0.5) * s.pixel_pitch;
        let element = [on_plane(s.plane, lo), on_plane(s.plane, hi)];
        let element_centre = on_plane(s.plane, mid);
        let index = s.first_element + k;
        match cam.aperture {
            CameraAperture::MicroLens(t) => TwoApertureElement {
                lens: t,
                pixel: index,
                dmu_centre: aperture_centre,
                dmu_edges: aperture,
                pixel_centre: element_centre,
                pixel_edges: element,
            },
            CameraAperture::PixelOffset(_) => TwoApertureElement {
                lens: index,
                pixel: u32::MAX,
                dmu_centre: element_centre,
                dmu_edges: element,
                pixel_centre: aperture_centre,
                pixel_edges: aperture,
            },
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::AfocalCentre;
    use crate::{CameraSpec, Eca};

    /// The elements rebuilt from each camera's view are the ECA's own, for
    /// focused and both afocal ECAs, and where P_W or Q_W is at infinity.
    #[test]
    fn camera_elements_are_the_ecas_elements() {
        let focused = CameraSpec::table_i_focused();
        let mut at_pw = focused.clone();
        at_pw.main_lens.as_mut().unwrap().position = 80.0;
        let mut at_qw = focused.clone();
        at_qw.main_lens.as_mut().unwrap().position = 82.1;
        let afocal = CameraSpec::table_i_afocal();
        let mut afocal_pw = afocal.clone();
        afocal_pw.eca.afocal_centre = AfocalCentre::Pw;
        let mut checked = 0;
        for spec in [focused, at_pw, at_qw, afocal, afocal_pw] {
            let eca = Eca::new(&spec.validate().unwrap());
            for i in 0..eca.len() {
                let cam = eca.camera(i).unwrap();
                let mine: alloc::vec::Vec<_> = camera_elements(&cam).collect();
                let theirs: alloc::vec::Vec<_> = eca
                    .camera_elements(i)
                    .map(|(t, v)| eca.element_of(t, v))
                    .collect();
                assert_eq!(mine.len(), theirs.len(), "camera {i}");
                for (a, b) in mine.iter().zip(&theirs) {
                    assert_eq!(a.lens, b.lens, "camera {i}");
                    for (p, q) in a
                        .dmu_edges
                        .iter()
                        .chain(&a.pixel_edges)
                        .zip(b.dmu_edges.iter().chain(&b.pixel_edges))
                    {
                        // To 1e-12: the view rounds its extent and pitch
                        // once each, and an element's edge adds k pitches.
                        assert!(p.same_point(q, 1e-12), "camera {i}: {p:?} against {q:?}");
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 4000);
    }
}
