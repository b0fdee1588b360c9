//! The cameras of an ECA as columns: each property of a run of cameras
//! written into a slice of its own (structure of arrays), for front ends that
//! keep arrays — the Python package's tables and sweeps, a plot of one
//! property over every camera.
//!
//! [`Eca::fill_columns`] gives exactly the numbers [`Eca::camera_selected`]
//! gives, bit for bit, camera by camera; it is only faster. The focused
//! cameras' filtered evaluation (`docs/accuracy.md`) runs over blocks of
//! cameras lane by lane without a branch, so that the compiler can use the
//! vector unit, and a block in which a value is not certified recomputes just
//! those cameras by the compensated evaluation, as the per-camera path does.
//! Other cameras (afocal, without a main lens, or outside the filter) are
//! computed one at a time.
//!
//! ```
//! use eca_core::eca::columns::CameraColumns;
//! use eca_core::{CameraSpec, Eca};
//!
//! let eca = Eca::new(&CameraSpec::table_i_focused().validate()?);
//! let mut x = vec![0.0; eca.len()];
//! let mut view = vec![0.0; eca.len()];
//! let written = eca.fill_columns(
//!     0,
//!     &mut CameraColumns {
//!         centre_x: Some(&mut x),
//!         view_direction: Some(&mut view),
//!         degrees: true,
//!         ..CameraColumns::default()
//!     },
//! );
//! assert_eq!(written, 273);
//! let c = eca.camera(100).unwrap();
//! assert_eq!(x[100], c.centre.on_plane());
//! assert_eq!(view[100], c.view_direction.to_degrees());
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use crate::eca::Eca;
use crate::homogeneous::Position;
use crate::properties::{Properties, VirtualCamera};

/// Where [`Eca::fill_columns`] writes each property: one slice per property
/// asked for (`None`: not computed), element `i` for camera `first + i`.
///
/// The properties are those of [`VirtualCamera`], as numbers. A slot whose
/// value does not exist for a camera gets NaN (the centre's x when the
/// centre is at infinity, its slope when it is not); a plane at infinity has
/// `z = +∞`.
#[derive(Debug, Default)]
pub struct CameraColumns<'a> {
    /// Centre x (mm); NaN when the centre is at infinity.
    pub centre_x: Option<&'a mut [f64]>,
    /// Centre direction as a slope when the centre is at infinity; NaN when
    /// it is finite.
    pub centre_slope: Option<&'a mut [f64]>,
    /// z of the centre's plane (mm; `+∞` at infinity).
    pub centre_z: Option<&'a mut [f64]>,
    /// z of the virtual-sensor plane (mm; `+∞` at infinity).
    pub sensor_z: Option<&'a mut [f64]>,
    /// Centre of the virtual-sensor extent (mm, a slope at infinity).
    pub sensor_centre: Option<&'a mut [f64]>,
    /// Lower edge of the virtual-sensor extent.
    pub sensor_min: Option<&'a mut [f64]>,
    /// Upper edge of the virtual-sensor extent.
    pub sensor_max: Option<&'a mut [f64]>,
    /// Signed pitch of the camera apertures ([`VirtualCamera::aperture_pitch`]).
    pub aperture_pitch: Option<&'a mut [f64]>,
    /// Signed virtual pixel pitch.
    pub pixel_pitch: Option<&'a mut [f64]>,
    /// Number of virtual pixels, as a float (exact).
    pub pixels: Option<&'a mut [f64]>,
    /// View direction (radians, or degrees with `degrees`).
    pub view_direction: Option<&'a mut [f64]>,
    /// Angle of view (radians, or degrees with `degrees`).
    pub angle_of_view: Option<&'a mut [f64]>,
    /// Angles in degrees (`x.to_degrees()` of the radians) instead of
    /// radians.
    pub degrees: bool,
}

impl CameraColumns<'_> {
    /// The properties the given slots need computed per camera.
    pub fn properties(&self) -> Properties {
        let mut p = Properties::NONE;
        if self.centre_x.is_some() || self.centre_slope.is_some() {
            p |= Properties::CENTRE;
        }
        if self.sensor_centre.is_some() || self.sensor_min.is_some() || self.sensor_max.is_some() {
            p |= Properties::SENSOR;
        }
        if self.view_direction.is_some() {
            p |= Properties::VIEW_DIRECTION;
        }
        if self.angle_of_view.is_some() {
            p |= Properties::ANGLE_OF_VIEW;
        }
        p
    }

    /// The length of the shortest slot (`None` without one).
    fn shortest(&self) -> Option<usize> {
        [
            &self.centre_x,
            &self.centre_slope,
            &self.centre_z,
            &self.sensor_z,
            &self.sensor_centre,
            &self.sensor_min,
            &self.sensor_max,
            &self.aperture_pitch,
            &self.pixel_pitch,
            &self.pixels,
            &self.view_direction,
            &self.angle_of_view,
        ]
        .into_iter()
        .flatten()
        .map(|s| s.len())
        .min()
    }

    /// An angle `rad` (radians) in degrees when `degrees`: the one
    /// conversion of the slots' angles.
    #[inline(always)]
    pub(crate) fn in_unit(degrees: bool, rad: f64) -> f64 {
        if degrees { rad.to_degrees() } else { rad }
    }

    /// Writes camera `cam`'s properties into element `i` of every slot.
    pub(crate) fn put(&mut self, i: usize, cam: &VirtualCamera) {
        let (x, slope) = match cam.centre {
            Position::Finite { x, .. } => (x, f64::NAN),
            Position::AtInfinity { slope } => (f64::NAN, slope),
        };
        let vd = Self::in_unit(self.degrees, cam.view_direction);
        let aov = Self::in_unit(self.degrees, cam.angle_of_view);
        let values = [
            (&mut self.centre_x, x),
            (&mut self.centre_slope, slope),
            (&mut self.centre_z, cam.centre.plane().to_f64()),
            (&mut self.sensor_z, cam.sensor.plane.to_f64()),
            (&mut self.sensor_centre, cam.sensor.centre),
            (&mut self.sensor_min, cam.sensor.min),
            (&mut self.sensor_max, cam.sensor.max),
            (&mut self.aperture_pitch, cam.aperture_pitch),
            (&mut self.pixel_pitch, cam.sensor.pixel_pitch),
            (&mut self.pixels, f64::from(cam.sensor.pixels)),
            (&mut self.view_direction, vd),
            (&mut self.angle_of_view, aov),
        ];
        for (slot, v) in values {
            if let Some(s) = slot {
                s[i] = v;
            }
        }
    }
}

impl Eca {
    /// Writes the properties of cameras `first, first + 1, …` into the slots
    /// of `out` (element `i` for camera `first + i`), as many as the
    /// shortest slot holds and the ECA has; returns how many (every slot
    /// holds them all). The numbers are
    /// those of [`Eca::camera_selected`] with the properties the slots need,
    /// bit for bit (module docs); only the per-camera values asked for are
    /// computed.
    ///
    /// ```
    /// use eca_core::eca::columns::CameraColumns;
    /// use eca_core::{CameraSpec, Eca};
    /// let eca = Eca::new(&CameraSpec::table_i_afocal().validate()?);
    /// let mut lo = [0.0; 4];
    /// let n = eca.fill_columns(12, &mut CameraColumns { sensor_min: Some(&mut lo), ..Default::default() });
    /// assert_eq!(n, 3); // cameras 12, 13, 14 of 15
    /// assert_eq!(lo[2], eca.camera(14).unwrap().sensor.min);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn fill_columns(&self, first: usize, out: &mut CameraColumns<'_>) -> usize {
        let Some(n) = out.shortest() else {
            return 0;
        };
        let n = n.min(self.len().saturating_sub(first));
        let props = out.properties();
        let mut done = 0;
        if let Some(terms) = &self.main.terms {
            done = terms.fill_focused(self, first, n, props, out, None);
        }
        for i in done..n {
            match self.camera_selected(first + i, props) {
                Some(cam) => out.put(i, &cam),
                // Not expected for an index below `len`: what was written.
                None => return i,
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CameraSpec;
    use alloc::vec;
    use alloc::vec::Vec;

    /// Every slot, each `n` long.
    struct Buffers(Vec<Vec<f64>>);

    impl Buffers {
        fn new(n: usize) -> Buffers {
            Buffers(vec![vec![-7.0; n]; 12])
        }

        fn columns(&mut self, mask: u16, degrees: bool) -> CameraColumns<'_> {
            let mut it = self
                .0
                .iter_mut()
                .enumerate()
                .map(|(k, v)| (mask & (1 << k) != 0).then_some(v.as_mut_slice()));
            let mut next = || it.next().flatten();
            CameraColumns {
                centre_x: next(),
                centre_slope: next(),
                centre_z: next(),
                sensor_z: next(),
                sensor_centre: next(),
                sensor_min: next(),
                sensor_max: next(),
                aperture_pitch: next(),
                pixel_pitch: next(),
                pixels: next(),
                view_direction: next(),
                angle_of_view: next(),
                degrees,
            }
        }
    }

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// The ECAs of the stress set: the Table I cameras, both afocal
    /// centrings, and the focused camera at and next to its singular
    /// positions (where cameras leave the filter), with and without a
    /// sweep's layout table.
    fn stress() -> Vec<Eca> {
        let focused = Eca::new(&CameraSpec::table_i_focused().validate().unwrap());
        // A sweep's base keeps the inputs of the filtered evaluation.
        let kept = focused.sweep_base();
        assert!(kept.sensor.lens_inputs.is_some());
        let mut out = vec![
            Eca::new(&CameraSpec::table_i_afocal().validate().unwrap()),
            {
                let mut s = CameraSpec::table_i_afocal();
                s.eca.afocal_centre = crate::spec::AfocalCentre::Pw;
                Eca::new(&s.validate().unwrap())
            },
            {
                let mut s = CameraSpec::table_i_focused();
                s.main_lens = None;
                Eca::new(&s.validate().unwrap())
            },
        ];
        let h_p: f64 = 80.0;
        let h_q: f64 = 80.0 + 2.1;
        for centre in [h_p, h_q, 100.0_f64] {
            let mut h = centre;
            for _ in 0..3 {
                h = f64::from_bits(h.to_bits() - 1);
            }
            for _ in 0..7 {
                out.push(focused.with_main_lens_position(h).unwrap());
                out.push(kept.with_main_lens_position(h).unwrap());
                h = f64::from_bits(h.to_bits() + 1);
            }
        }
        out
    }

    #[test]
    fn columns_are_the_cameras_bit_for_bit() {
        let mut compensated = 0;
        for eca in stress() {
            let n = eca.len();
            // Every slot; the centre alone; the sensor and the angles;
            // the view direction alone.
            for (mask, degrees) in [
                (0xfff, false),
                (0xfff, true),
                (0x3, false),
                (0xc70, true),
                (0x400, false),
            ] {
                let mut bufs = Buffers::new(n + 3);
                let mut cols = bufs.columns(mask, degrees);
                let props = cols.properties();
                // In two runs, the second starting inside a block.
                let a = eca.fill_columns(0, &mut cols);
                assert_eq!(a, n);
                let mut reference = Buffers::new(n + 3);
                let mut refcols = reference.columns(mask, degrees);
                for i in 0..n {
                    refcols.put(i, &eca.camera_selected(i, props).unwrap());
                    if eca.kind() == crate::EcaKind::Focused
                        && eca.main.terms.is_some()
                        && eca.is_filtered(i) == Some(false)
                    {
                        compensated += 1;
                    }
                }
                for (k, (got, want)) in bufs.0.iter().zip(&reference.0).enumerate() {
                    for i in 0..n + 3 {
                        assert!(
                            same(got[i], want[i]),
                            "slot {k} camera {i}: {} {}",
                            got[i],
                            want[i]
                        );
                    }
                }
                let mut tail = bufs.columns(mask, degrees);
                let b = eca.fill_columns(n / 3, &mut tail);
                assert_eq!(b, n - n / 3);
                for (k, (got, want)) in bufs.0.iter().zip(&reference.0).enumerate() {
                    if mask & (1 << k) == 0 {
                        continue;
                    }
                    for i in 0..b {
                        assert!(
                            same(got[i], want[n / 3 + i]),
                            "slot {k} camera {}",
                            n / 3 + i
                        );
                    }
                }
            }
        }
        // The stress set reaches the fall-back.
        assert!(compensated > 1000, "{compensated}");
    }

    #[test]
    fn the_cameras_by_blocks_are_the_cameras_one_by_one() {
        use alloc::format;
        let subsets = [
            Properties::ALL,
            Properties::NONE,
            Properties::CENTRE,
            Properties::SENSOR | Properties::ANGLE_OF_VIEW,
            Properties::VIEW_DIRECTION,
        ];
        for eca in stress() {
            let by_blocks: Vec<_> = eca.cameras().map(|c| format!("{c:?}")).collect();
            let one_by_one: Vec<_> = (0..eca.len())
                .map(|i| format!("{:?}", eca.camera(i).unwrap()))
                .collect();
            assert_eq!(by_blocks, one_by_one);
            for p in subsets {
                let by_blocks: Vec<_> = eca.cameras_selected(p).map(|c| format!("{c:?}")).collect();
                let one_by_one: Vec<_> = (0..eca.len())
                    .map(|i| format!("{:?}", eca.camera_selected(i, p).unwrap()))
                    .collect();
                assert_eq!(by_blocks, one_by_one);
            }
        }
    }

    #[test]
    fn no_slot_writes_nothing() {
        let eca = Eca::new(&CameraSpec::table_i_focused().validate().unwrap());
        assert_eq!(eca.fill_columns(0, &mut CameraColumns::default()), 0);
        let mut x = [1.0; 4];
        let mut cols = CameraColumns {
            centre_x: Some(&mut x),
            ..CameraColumns::default()
        };
        assert_eq!(eca.fill_columns(273, &mut cols), 0);
        assert_eq!(eca.fill_columns(usize::MAX, &mut cols), 0);
        assert_eq!(eca.fill_columns(271, &mut cols), 2);
    }
}
