//! Two-dimensional micro-lens lattices and the pairing of a 2D sensor's
//! pixels with their lenses (docs/model.md, "Two-dimensional cameras").
//!
//! A lattice has rows of lenses `pitch` apart, rows `row_pitch` apart. In
//! lattice coordinates `(u, w)` (u along the rows) lens `i` of row `j` sits
//! at
//!
//! ```text
//! u = pitch · (i + s_j − (n_along − 1)/2),   w = row_pitch · (j − (n_rows − 1)/2)
//! ```
//!
//! with `s_j = 0` for a rectangular lattice and `s_j = (j mod 2)/2` for a
//! hexagonal one. The rows run along x (`(x, y) = (u, w)`) or along y
//! (`(x, y) = (w, u)`); then the array is rotated by `rotation` (rad,
//! counter-clockwise) and moved by `offset`. Lens `(i, j)` has the linear
//! index `k = j · n_along + i`.
//!
//! **Straight-behind pairing**: a pixel belongs to the lens whose cell (the
//! region nearer its centre than any other lens centre: a rectangle or a
//! hexagon) contains the pixel's centre. A pixel centre equidistant from two
//! lens centres goes to the lens of the later row, and within a row to the
//! later lens — for rows along x and a rectangular lattice that is the
//! section's half-open rule `[x_t − d_p/2, x_t + d_p/2)` on both axes. Where
//! the lattice is not rotated the decision is exact on the binary inputs
//! (each comparison is the sign of a sum of products of inputs, evaluated
//! with an error bound and, near zero, an exact expansion). A rotated
//! lattice's centres are irrational: its comparisons are made in floating
//! point, with the same tie rule on the rounded values.
//!
//! ```
//! use eca_core::lattice::{Lattice, LatticeGeometry, Sensor2d};
//! use eca_core::options::{ApertureShape, LatticeKind, RowAxis};
//! let lattice = Lattice::new(LatticeGeometry {
//!     kind: LatticeKind::Hexagonal,
//!     rows: RowAxis::X,
//!     pitch: 0.02,
//!     row_pitch: None,
//!     rotation: 0.0,
//!     offset: (0.0, 0.0),
//!     lenses: (40, 30),
//!     aperture: ApertureShape::Cell,
//!     aperture_diameter: None,
//! }, Sensor2d { pitch: (0.002, 0.002), pixels: (400, 260) })?;
//! let (lo, hi, count) = lattice.pixel_block(lattice.lens_id(15, 14)).expect("pixels");
//! assert!(count > 0 && lo.0 <= hi.0 && lo.1 <= hi.1);
//! # Ok::<(), eca_core::SpecError>(())
//! ```

use core::cmp::Ordering;

use crate::float::Float;
use crate::numeric::{TermList, push_prod, two_prod};
use crate::options::{ApertureShape, LatticeKind, RowAxis};
use crate::spec::SpecError;

/// A two-dimensional sensor: `pixels.0 × pixels.1` pixels `pitch` apart,
/// centred on the axis (pixel `(a, b)` at `(d_x (a − (n_x−1)/2), d_y (b −
/// (n_y−1)/2))`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensor2d {
    /// Pixel pitch along x and y (mm).
    pub pitch: (f64, f64),
    /// Pixels along x and y.
    pub pixels: (u32, u32),
}

impl Sensor2d {
    /// Centre of pixel `(a, b)` (mm).
    pub fn pixel_centre(&self, a: i64, b: i64) -> (f64, f64) {
        (
            self.pitch.0 * (a as f64 - (self.pixels.0 as f64 - 1.0) * 0.5),
            self.pitch.1 * (b as f64 - (self.pixels.1 as f64 - 1.0) * 0.5),
        )
    }
    /// The pixel coordinate `a − (n − 1)/2` of column `a` (x) or row `b`
    /// (y): a half-integer or integer, exact in `f64`.
    #[inline]
    fn coord(&self, axis: usize, a: i64) -> f64 {
        let n = if axis == 0 {
            self.pixels.0
        } else {
            self.pixels.1
        };
        a as f64 - (n as f64 - 1.0) * 0.5
    }
    /// Pixel pitch along axis 0 (x) or 1 (y).
    #[inline]
    pub fn pitch_of(&self, axis: usize) -> f64 {
        if axis == 0 {
            self.pitch.0
        } else {
            self.pitch.1
        }
    }
}

/// The geometry of a lattice as described (the values of `[mla]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeGeometry {
    /// Rectangular or hexagonal.
    pub kind: LatticeKind,
    /// The axis the rows run along (hexagonal; rectangular lattices have
    /// rows along x).
    pub rows: RowAxis,
    /// Lens pitch along a row (mm).
    pub pitch: f64,
    /// Distance between rows (mm); default `pitch` (rectangular) or
    /// `pitch·√3/2` rounded once to `f64` (hexagonal).
    pub row_pitch: Option<f64>,
    /// Rotation of the array against the sensor (rad, counter-clockwise).
    pub rotation: f64,
    /// Position of the array's centre on the sensor (mm).
    pub offset: (f64, f64),
    /// Lenses along a row and number of rows.
    pub lenses: (u32, u32),
    /// The lens aperture.
    pub aperture: ApertureShape,
    /// The circle's diameter (mm), for [`ApertureShape::Circle`].
    pub aperture_diameter: Option<f64>,
}

/// The pixels of a lens: the bounding box's first `(column, row)`, last
/// `(column, row)` (inclusive), and how many pixels.
pub type PixelBlock = ((i64, i64), (i64, i64), u64);

/// A lens of a lattice: `i` along its row, `j` the row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LensId {
    /// Index along the row.
    pub i: i64,
    /// The row.
    pub j: i64,
}

/// Most pixels across a lens cell along either axis (a camera costs
/// O(rows of its cell); the sub-aperture ECA has that many offsets per
/// axis, and a 3D query visits each of its up to 512² cameras).
pub const MAX_PIXELS_PER_LENS: u64 = 512;

/// A validated micro-lens lattice over a 2D sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct Lattice {
    kind: LatticeKind,
    rows: RowAxis,
    pitch: f64,
    row_pitch: f64,
    rotation: f64,
    cos: f64,
    sin: f64,
    offset: (f64, f64),
    n_along: u32,
    n_rows: u32,
    aperture: ApertureShape,
    aperture_diameter: f64,
    sensor: Sensor2d,
    /// The cell's vertices relative to its lens centre, in sensor
    /// coordinates (4 or 6).
    cell: [(f64, f64); 6],
    cell_len: usize,
    /// Decide in floating point even when unrotated (a derived lattice,
    /// such as the micro-image centres', whose values are not inputs).
    float_only: bool,
}

/// Offsets `(Δi, Δj)` of a lens's Voronoi neighbours: the rows `j` even and
/// odd differ on a hexagonal lattice (odd rows are shifted by +1/2).
fn neighbours(kind: LatticeKind, j: i64) -> &'static [(i64, i64)] {
    match kind {
        LatticeKind::Rectangular => &[(1, 0), (-1, 0), (0, 1), (0, -1)],
        LatticeKind::Hexagonal => {
            if j.rem_euclid(2) == 0 {
                &[(1, 0), (-1, 0), (0, 1), (-1, 1), (0, -1), (-1, -1)]
            } else {
                &[(1, 0), (-1, 0), (0, 1), (1, 1), (0, -1), (1, -1)]
            }
        }
    }
}

impl Lattice {
    /// Validates `g` on `sensor`; errors name the `mla.` key.
    pub fn new(g: LatticeGeometry, sensor: Sensor2d) -> Result<Lattice, SpecError> {
        let bad = |parameter: &'static str, value: f64, allowed: &'static str| {
            Err(SpecError::OutOfRange {
                parameter,
                value,
                allowed,
            })
        };
        if !(g.pitch.is_finite() && g.pitch > 0.0) {
            return bad("mla.pitch", g.pitch, "a finite length > 0 mm");
        }
        let row_pitch = match (g.row_pitch, g.kind) {
            (Some(h), _) => h,
            (None, LatticeKind::Rectangular) => g.pitch,
            (None, LatticeKind::Hexagonal) => g.pitch * (3.0f64.sqrt_() * 0.5),
        };
        if !(row_pitch.is_finite() && row_pitch >= 0.5 * g.pitch && row_pitch <= 1e9) {
            return bad(
                "mla.row_pitch",
                row_pitch,
                "a finite length of at least half of mla.pitch (mm)",
            );
        }
        if !(g.rotation.is_finite() && g.rotation.abs() <= core::f64::consts::FRAC_PI_4) {
            return bad(
                "mla.rotation",
                g.rotation,
                "a finite angle in [-π/4, π/4] rad",
            );
        }
        for (k, v) in [("mla.shift", g.offset.0), ("mla.shift_y", g.offset.1)] {
            if !(v.is_finite() && v.abs() <= 1e9) {
                return bad(k, v, "a finite length in [-1e9, 1e9] mm");
            }
        }
        let (cos, sin) = if g.rotation == 0.0 {
            (1.0, 0.0)
        } else {
            (g.rotation.cos_(), g.rotation.sin_())
        };
        let mut l = Lattice {
            kind: g.kind,
            rows: g.rows,
            pitch: g.pitch,
            row_pitch,
            rotation: g.rotation,
            cos,
            sin,
            offset: g.offset,
            n_along: g.lenses.0,
            n_rows: g.lenses.1,
            aperture: g.aperture,
            aperture_diameter: 0.0,
            sensor,
            cell: [(0.0, 0.0); 6],
            cell_len: 0,
            float_only: false,
        };
        l.cell_len = l.compute_cell();
        if l.len() > u64::from(u32::MAX) {
            return Err(SpecError::TooLarge {
                parameter: "mla.lenses",
                value: f64::from(g.lenses.0),
                size: l.len(),
                what: "lenses in the two-dimensional array",
                limit: u64::from(u32::MAX),
                hint: "fewer lenses along x or y",
            });
        }
        for (axis, key) in [(0usize, "mla.pitch"), (1, "mla.row_pitch")] {
            let ext = l.cell_outline().iter().fold(0.0f64, |m, v| {
                m.max(if axis == 0 { v.0 } else { v.1 }.abs_())
            });
            let per_lens = 2.0 * ext / sensor.pitch_of(axis);
            if per_lens > MAX_PIXELS_PER_LENS as f64 {
                return Err(SpecError::TooLarge {
                    parameter: key,
                    value: if axis == 0 { l.pitch } else { l.row_pitch },
                    size: per_lens as u64,
                    what: "pixels across a lens cell",
                    limit: MAX_PIXELS_PER_LENS,
                    hint: "a smaller lens pitch or larger pixels",
                });
            }
        }
        let inscribed = l.inscribed_diameter();
        l.aperture_diameter = match (g.aperture, g.aperture_diameter) {
            (ApertureShape::Cell, None) => 0.0,
            (ApertureShape::Cell, Some(d)) => {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.aperture_diameter",
                    value: d,
                    reason: "a diameter needs mla.aperture = \"circle\"".into(),
                });
            }
            (ApertureShape::Circle, None) => {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.aperture_diameter",
                    value: f64::NAN,
                    reason: "mla.aperture = \"circle\" needs mla.aperture_diameter".into(),
                });
            }
            (ApertureShape::Circle, Some(d)) => {
                if !(d.is_finite() && d > 0.0 && d <= inscribed) {
                    return Err(SpecError::Inconsistent {
                        parameter: "mla.aperture_diameter",
                        value: d,
                        reason: alloc::format!(
                            "a circle inside the lens cell: in (0, {inscribed}] mm"
                        ),
                    });
                }
                d
            }
        };
        if l.paired_rows().is_none() {
            return Err(SpecError::Inconsistent {
                parameter: "mla.shift",
                value: g.offset.0,
                reason: "no pixel centre lies behind any micro-lens: the array does not \
                         overlap the sensor"
                    .into(),
            });
        }
        Ok(l)
    }

    /// Rectangular or hexagonal.
    pub fn kind(&self) -> LatticeKind {
        self.kind
    }
    /// The axis the rows run along.
    pub fn rows(&self) -> RowAxis {
        self.rows
    }
    /// Lens pitch along a row (mm).
    pub fn pitch(&self) -> f64 {
        self.pitch
    }
    /// Distance between rows (mm).
    pub fn row_pitch(&self) -> f64 {
        self.row_pitch
    }
    /// Rotation against the sensor (rad).
    pub fn rotation(&self) -> f64 {
        self.rotation
    }
    /// The rotation's cosine and sine as the lattice applies them: the
    /// binary values `rotation.cos()` and `rotation.sin()` (`(1, 0)`
    /// unrotated). A rotated lattice is the exact rotation by these two
    /// numbers; its lens centres are that rotation rounded to `f64`.
    pub fn rotation_cos_sin(&self) -> (f64, f64) {
        (self.cos, self.sin)
    }
    /// The array's offset (mm).
    pub fn offset(&self) -> (f64, f64) {
        self.offset
    }
    /// Lenses along a row, and rows.
    pub fn lenses(&self) -> (u32, u32) {
        (self.n_along, self.n_rows)
    }
    /// Number of lenses.
    pub fn len(&self) -> u64 {
        u64::from(self.n_along) * u64::from(self.n_rows)
    }
    /// Whether the lattice has no lens (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The sensor.
    pub fn sensor(&self) -> &Sensor2d {
        &self.sensor
    }
    /// The aperture shape.
    pub fn aperture(&self) -> ApertureShape {
        self.aperture
    }
    /// Whether decisions are exact on the inputs (the lattice is not
    /// rotated).
    pub fn is_exact(&self) -> bool {
        self.rotation == 0.0 && !self.float_only
    }

    /// The lattice scaled by `s` about the optical axis (pitches and offset
    /// times `s`): the lattice of the micro-image centres for a pupil at
    /// `E`, `s = (E + b)/E`. Its decisions are made in floating point.
    pub fn scaled(&self, s: f64) -> Lattice {
        let mut l = self.clone();
        l.pitch *= s;
        l.row_pitch *= s;
        l.offset = (l.offset.0 * s, l.offset.1 * s);
        l.float_only = true;
        l.cell_len = l.compute_cell();
        l
    }

    /// The lenses whose cells can reach the sensor: ranges of `i` and `j`
    /// (inclusive, conservative: a lens outside has no paired pixel).
    pub fn lens_window(&self) -> ((i64, i64), (i64, i64)) {
        let s = &self.sensor;
        let (hx, hy) = (
            s.pitch.0 * s.pixels.0 as f64 * 0.5,
            s.pitch.1 * s.pixels.1 as f64 * 0.5,
        );
        self.lens_window_of((-hx, hx), (-hy, hy))
    }

    /// The lenses whose centres can lie in the lens-plane rectangle
    /// `[x0, x1] × [y0, y1]` (mm): ranges of `i` and `j` (inclusive,
    /// conservative by two lenses; empty ranges have `lo > hi`).
    pub fn lens_window_of(
        &self,
        (x_lo, x_hi): (f64, f64),
        (y_lo, y_hi): (f64, f64),
    ) -> ((i64, i64), (i64, i64)) {
        // The rectangle's corners in lattice coordinates.
        let (mut u0, mut u1, mut w0, mut w1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in [(x_lo, y_lo), (x_hi, y_lo), (x_lo, y_hi), (x_hi, y_hi)] {
            let (dx, dy) = (x - self.offset.0, y - self.offset.1);
            let (x0, y0) = (
                self.cos * dx + self.sin * dy,
                -self.sin * dx + self.cos * dy,
            );
            let (u, w) = match self.rows {
                RowAxis::X => (x0, y0),
                RowAxis::Y => (y0, x0),
            };
            u0 = u0.min(u);
            u1 = u1.max(u);
            w0 = w0.min(w);
            w1 = w1.max(w);
        }
        let ci = (self.n_along as f64 - 1.0) * 0.5;
        let cj = (self.n_rows as f64 - 1.0) * 0.5;
        let clamp = |v: f64, n: u32| v.max(-1.0).min(n as f64) as i64;
        let i0 = clamp((u0 / self.pitch + ci).floor_() - 2.0, self.n_along);
        let i1 = clamp((u1 / self.pitch + ci).floor_() + 2.0, self.n_along);
        let j0 = clamp((w0 / self.row_pitch + cj).floor_() - 2.0, self.n_rows);
        let j1 = clamp((w1 / self.row_pitch + cj).floor_() + 2.0, self.n_rows);
        (
            (i0.max(0), i1.min(i64::from(self.n_along) - 1)),
            (j0.max(0), j1.min(i64::from(self.n_rows) - 1)),
        )
    }

    /// The lenses of [`Lattice::lens_window`], by linear index in order.
    pub fn window_lenses(&self) -> impl Iterator<Item = u64> + '_ {
        let ((i0, i1), (j0, j1)) = self.lens_window();
        let n = u64::from(self.n_along);
        (j0..=j1).flat_map(move |j| (i0..=i1).map(move |i| j as u64 * n + i as u64))
    }

    /// The lens of linear index `k` (`None` past the end).
    pub fn lens(&self, k: u64) -> Option<LensId> {
        (k < self.len()).then(|| LensId {
            i: (k % u64::from(self.n_along)) as i64,
            j: (k / u64::from(self.n_along)) as i64,
        })
    }
    /// The lens `(i, j)` (not checked against the array's size).
    pub fn lens_id(&self, i: i64, j: i64) -> LensId {
        LensId { i, j }
    }
    /// The linear index of `id`, if it is in the array.
    pub fn index_of(&self, id: LensId) -> Option<u64> {
        self.contains(id)
            .then(|| id.j as u64 * u64::from(self.n_along) + id.i as u64)
    }
    /// Whether `id` is a lens of the array.
    pub fn contains(&self, id: LensId) -> bool {
        (0..i64::from(self.n_along)).contains(&id.i) && (0..i64::from(self.n_rows)).contains(&id.j)
    }

    /// Lattice coordinates of lens `id` in units of the pitches (`u / pitch`,
    /// `w / row_pitch`): quarter-integers, exact.
    #[inline]
    fn k_of(&self, id: LensId) -> (f64, f64) {
        let s = match self.kind {
            LatticeKind::Rectangular => 0.0,
            LatticeKind::Hexagonal => 0.5 * id.j.rem_euclid(2) as f64,
        };
        (
            id.i as f64 + s - (self.n_along as f64 - 1.0) * 0.5,
            id.j as f64 - (self.n_rows as f64 - 1.0) * 0.5,
        )
    }

    /// Maps lattice-local `(u, w)` (mm, relative to the array's centre) to
    /// sensor coordinates relative to the offset.
    #[inline]
    fn local_to_sensor(&self, u: f64, w: f64) -> (f64, f64) {
        let (x0, y0) = match self.rows {
            RowAxis::X => (u, w),
            RowAxis::Y => (w, u),
        };
        if self.rotation == 0.0 {
            (x0, y0)
        } else {
            (self.cos * x0 - self.sin * y0, self.sin * x0 + self.cos * y0)
        }
    }

    /// Lattice coordinates `(A, B)` of lens `id`: its centre is the array's
    /// first centre plus `A a₁ + B a₂` ([`Lattice::lattice_vector`]). On a
    /// rectangular lattice they are `(i, j)`; on a hexagonal one, whose odd
    /// rows are shifted by half a pitch, `(i − ⌊j/2⌋, j)`.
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
    /// let l = l.lattice();
    /// let id = l.lens_id(10, 3);
    /// let (a, b) = l.lattice_coordinates(id);
    /// assert_eq!((a, b), (9, 3));
    /// assert_eq!(l.lens_at(a, b), id);
    /// # Ok::<(), eca_core::SpecError>(())
    /// ```
    pub fn lattice_coordinates(&self, id: LensId) -> (i64, i64) {
        match self.kind {
            LatticeKind::Rectangular => (id.i, id.j),
            LatticeKind::Hexagonal => (id.i - id.j.div_euclid(2), id.j),
        }
    }

    /// The lens of lattice coordinates `(a, b)`
    /// ([`Lattice::lattice_coordinates`]; not checked against the array).
    pub fn lens_at(&self, a: i64, b: i64) -> LensId {
        match self.kind {
            LatticeKind::Rectangular => LensId { i: a, j: b },
            LatticeKind::Hexagonal => LensId {
                i: a + b.div_euclid(2),
                j: b,
            },
        }
    }

    /// The lattice vector `m a₁ + n a₂` in sensor axes (mm): `a₁` is one
    /// pitch along a row, `a₂` one row pitch across (and half a pitch along,
    /// on a hexagonal lattice), rotated as the lattice is.
    pub fn lattice_vector(&self, m: i64, n: i64) -> (f64, f64) {
        let along = match self.kind {
            LatticeKind::Rectangular => m as f64 * self.pitch,
            LatticeKind::Hexagonal => (m as f64 + 0.5 * n as f64) * self.pitch,
        };
        self.local_to_sensor(along, n as f64 * self.row_pitch)
    }

    /// Width of the lens aperture along the unit direction `u` (mm): the
    /// circle's diameter, or the extent of the cell's projection onto `u`;
    /// along x or y exactly [`Lattice::aperture_widths`].
    pub fn aperture_width_along(&self, u: (f64, f64)) -> f64 {
        let (wx, wy) = self.aperture_widths();
        // A circle's widths are both its diameter.
        if self.aperture == ApertureShape::Circle || u.1 == 0.0 {
            return wx;
        }
        if u.0 == 0.0 {
            return wy;
        }
        self.cell_outline()
            .iter()
            .fold(0.0f64, |w, v| w.max(2.0 * (u.0 * v.0 + u.1 * v.1).abs_()))
    }

    /// Centre of lens `id` on the array plane (mm).
    pub fn lens_centre(&self, id: LensId) -> (f64, f64) {
        let (ku, kw) = self.k_of(id);
        let (x, y) = self.local_to_sensor(self.pitch * ku, self.row_pitch * kw);
        (self.offset.0 + x, self.offset.1 + y)
    }

    /// The lens centre as sums of exact products, per sensor axis, for an
    /// unrotated lattice: `(offset, pitch, k)` with `x = offset + pitch·k`.
    #[inline]
    pub(crate) fn exact_axes(&self, id: LensId) -> [(f64, f64, f64); 2] {
        let (ku, kw) = self.k_of(id);
        match self.rows {
            RowAxis::X => [
                (self.offset.0, self.pitch, ku),
                (self.offset.1, self.row_pitch, kw),
            ],
            RowAxis::Y => [
                (self.offset.0, self.row_pitch, kw),
                (self.offset.1, self.pitch, ku),
            ],
        }
    }

    /// The type-free cell polygon relative to the lens centre.
    fn compute_cell(&mut self) -> usize {
        let (p, h) = (self.pitch, self.row_pitch);
        let local: [(f64, f64); 6];
        let n = match self.kind {
            LatticeKind::Rectangular => {
                local = [
                    (0.5 * p, 0.5 * h),
                    (-0.5 * p, 0.5 * h),
                    (-0.5 * p, -0.5 * h),
                    (0.5 * p, -0.5 * h),
                    (0.0, 0.0),
                    (0.0, 0.0),
                ];
                4
            }
            LatticeKind::Hexagonal => {
                // Top vertex equidistant from (0,0), (±p/2, h).
                let top = (0.25 * p * p + h * h) / (2.0 * h);
                let side = h - top;
                local = [
                    (0.0, top),
                    (-0.5 * p, side),
                    (-0.5 * p, -side),
                    (0.0, -top),
                    (0.5 * p, -side),
                    (0.5 * p, side),
                ];
                6
            }
        };
        for (k, &(u, w)) in local.iter().enumerate().take(n) {
            self.cell[k] = self.local_to_sensor(u, w);
        }
        n
    }

    /// The cell's vertices relative to its lens centre (mm, sensor axes).
    pub fn cell_outline(&self) -> &[(f64, f64)] {
        &self.cell[..self.cell_len]
    }

    /// Width of the lens aperture along x and y (mm): the circle's
    /// diameter, or the cell's extent along each axis.
    pub fn aperture_widths(&self) -> (f64, f64) {
        if self.aperture == ApertureShape::Circle {
            return (self.aperture_diameter, self.aperture_diameter);
        }
        if self.rotation == 0.0 && self.kind == LatticeKind::Rectangular {
            return match self.rows {
                RowAxis::X => (self.pitch, self.row_pitch),
                RowAxis::Y => (self.row_pitch, self.pitch),
            };
        }
        let (mut wx, mut wy) = (0.0f64, 0.0f64);
        for &(x, y) in self.cell_outline() {
            wx = wx.max(2.0 * x.abs_());
            wy = wy.max(2.0 * y.abs_());
        }
        (wx, wy)
    }

    /// Diameter of the circle inscribed in the cell (mm).
    pub fn inscribed_diameter(&self) -> f64 {
        match self.kind {
            LatticeKind::Rectangular => self.pitch.min(self.row_pitch),
            LatticeKind::Hexagonal => {
                // Distance to the diagonal neighbours' bisector, and to the
                // along-row ones.
                let diag =
                    (0.25 * self.pitch * self.pitch + self.row_pitch * self.row_pitch).sqrt_();
                self.pitch.min(diag)
            }
        }
    }

    /// Lens-centre spacing along x and y (mm): the pitch of the micro-lens
    /// images in each sensor direction, for the afocal cameras' pixels.
    pub fn spacing(&self) -> (f64, f64) {
        match (self.kind, self.rows) {
            (LatticeKind::Rectangular, RowAxis::X) | (LatticeKind::Hexagonal, RowAxis::X) => {
                (self.pitch, self.row_pitch)
            }
            (_, RowAxis::Y) => (self.row_pitch, self.pitch),
        }
    }

    /// The pixel whose square holds lens `id`'s centre (half-open: a centre
    /// on a pixel edge goes to the later pixel), decided exactly where the
    /// lattice is unrotated: its micro-image's central pixel under the
    /// straight-behind rule.
    pub fn pixel_under(&self, id: LensId) -> (i64, i64) {
        let c = self.lens_centre(id);
        let axes = self.exact_axes(id);
        let mut out = [0i64; 2];
        for axis in 0..2 {
            let ds = self.sensor.pitch_of(axis);
            let n = if axis == 0 {
                self.sensor.pixels.0
            } else {
                self.sensor.pixels.1
            };
            let cs = (n as f64 - 1.0) * 0.5;
            let cv = if axis == 0 { c.0 } else { c.1 };
            let mut a = (cv / ds + cs + 0.5).floor_() as i64;
            if self.is_exact() {
                let (o, p, k) = axes[axis];
                // Sign of c − ds (a − cs + s/2), exactly.
                let edge = |a: i64, s: f64| {
                    let mut t = TermList::new();
                    t.push(o);
                    push_prod(&mut t, p, k);
                    push_prod(&mut t, -ds, a as f64 - cs + 0.5 * s);
                    t.sign()
                };
                for _ in 0..4 {
                    if edge(a, -1.0) == Ordering::Less {
                        a -= 1;
                    } else if edge(a, 1.0) != Ordering::Less {
                        a += 1;
                    } else {
                        break;
                    }
                }
            }
            out[axis] = a;
        }
        (out[0], out[1])
    }

    /// Sign of `|q − c_a|² − |q − c_n|²` for pixel `(pa, pb)` and lenses `a`,
    /// `n` of an unrotated lattice, exactly (filter, then an expansion).
    fn exact_distance_sign(&self, pa: i64, pb: i64, a: LensId, n: LensId) -> Ordering {
        let ea = self.exact_axes(a);
        let en = self.exact_axes(n);
        // Per axis: Δ = pitch·(k_n − k_a) (exact: a multiple of 1/2 of the
        // pitch) times (2 q − 2 offset − pitch (k_a + k_n)), with
        // 2 q = d_s · q2 (q2 an integer).
        let axes = [0usize, 1].map(|axis| {
            let (o, p, ka) = ea[axis];
            let kn = en[axis].2;
            let q2 = 2.0 * self.sensor.coord(axis, if axis == 0 { pa } else { pb });
            (p * (kn - ka), self.sensor.pitch_of(axis), q2, o, p, ka + kn)
        });
        let mut approx = 0.0f64;
        let mut bound = 0.0f64;
        for &(delta, ds, q2, o, p, ks) in &axes {
            let (t1, t2) = (ds * q2, p * ks);
            approx += delta * (t1 - 2.0 * o - t2);
            bound += delta.abs_() * (t1.abs_() + 2.0 * o.abs_() + t2.abs_());
        }
        if approx.abs_() > 8.0 * f64::EPSILON * bound {
            return approx.partial_cmp(&0.0).unwrap_or(Ordering::Equal);
        }
        let mut terms = TermList::new();
        for &(delta, ds, q2, o, p, ks) in axes.iter().filter(|a| a.0 != 0.0) {
            let (h1, l1) = two_prod(ds, q2);
            push_prod(&mut terms, delta, h1);
            push_prod(&mut terms, delta, l1);
            push_prod(&mut terms, delta, -2.0 * o);
            let (h2, l2) = two_prod(p, ks);
            push_prod(&mut terms, -delta, h2);
            push_prod(&mut terms, -delta, l2);
        }
        terms.sign()
    }

    /// The same sign in floating point (rotated lattices).
    fn float_distance_sign(&self, pa: i64, pb: i64, a: LensId, n: LensId) -> Ordering {
        let q = self.sensor.pixel_centre(pa, pb);
        let ca = self.lens_centre(a);
        let cn = self.lens_centre(n);
        let d = (cn.0 - ca.0, cn.1 - ca.1);
        let v = d.0 * (2.0 * (q.0 - ca.0) - d.0) + d.1 * (2.0 * (q.1 - ca.1) - d.1);
        // |q - c_a|² - |q - c_n|² = 2 d·(q - c_a) - |d|².
        v.partial_cmp(&0.0).unwrap_or(Ordering::Equal)
    }

    /// Whether the centre of pixel `(pa, pb)` lies in the cell of lens `a`
    /// (of the unbounded lattice), with the tie rule.
    pub fn in_cell(&self, pa: i64, pb: i64, a: LensId) -> bool {
        for &(di, dj) in neighbours(self.kind, a.j) {
            let n = LensId {
                i: a.i + di,
                j: a.j + dj,
            };
            let s = if self.is_exact() {
                self.exact_distance_sign(pa, pb, a, n)
            } else {
                self.float_distance_sign(pa, pb, a, n)
            };
            match s {
                Ordering::Less => {}
                Ordering::Greater => return false,
                // Ties go to the later row, then the later lens.
                Ordering::Equal => {
                    if (n.j, n.i) > (a.j, a.i) {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// The lens (of the unbounded lattice) whose cell contains pixel
    /// `(pa, pb)`'s centre.
    pub fn cell_of_pixel(&self, pa: i64, pb: i64) -> LensId {
        let (x, y) = self.sensor.pixel_centre(pa, pb);
        let (dx, dy) = (x - self.offset.0, y - self.offset.1);
        let (x0, y0) = if self.rotation == 0.0 {
            (dx, dy)
        } else {
            (
                self.cos * dx + self.sin * dy,
                -self.sin * dx + self.cos * dy,
            )
        };
        let (u, w) = match self.rows {
            RowAxis::X => (x0, y0),
            RowAxis::Y => (y0, x0),
        };
        let j0 = (w / self.row_pitch + (self.n_rows as f64 - 1.0) * 0.5 + 0.5).floor_() as i64;
        let mut best = None;
        for j in [j0, j0 - 1, j0 + 1] {
            let s = match self.kind {
                LatticeKind::Rectangular => 0.0,
                LatticeKind::Hexagonal => 0.5 * j.rem_euclid(2) as f64,
            };
            let i0 = (u / self.pitch + (self.n_along as f64 - 1.0) * 0.5 - s + 0.5).floor_() as i64;
            for i in [i0, i0 - 1, i0 + 1] {
                let id = LensId { i, j };
                if self.in_cell(pa, pb, id) {
                    return id;
                }
                best.get_or_insert(id);
            }
        }
        // Unreachable for a valid lattice (the nine candidates cover the
        // nearest centre); fall back to the estimate.
        best.unwrap_or(LensId { i: 0, j: 0 })
    }

    /// The lens paired with pixel `(pa, pb)`, or `None` when its cell's
    /// lens is not part of the array.
    pub fn lens_of_pixel(&self, pa: u32, pb: u32) -> Option<LensId> {
        let id = self.cell_of_pixel(i64::from(pa), i64::from(pb));
        self.contains(id).then_some(id)
    }

    /// Pixel columns of row `pb` that lie in the cell of `id`, as an
    /// inclusive range clamped to the sensor.
    pub fn row_span(&self, id: LensId, pb: i64) -> Option<(i64, i64)> {
        let c = self.lens_centre(id);
        let y = self.sensor.pixel_centre(0, pb).1 - c.1;
        // The cell at height y: the convex polygon's x range.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let v = self.cell_outline();
        for k in 0..v.len() {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            let (ylo, yhi) = if a.1 <= b.1 { (a.1, b.1) } else { (b.1, a.1) };
            if y < ylo || y > yhi {
                continue;
            }
            let x = if a.1 == b.1 {
                lo = lo.min(a.0.min(b.0));
                hi = hi.max(a.0.max(b.0));
                continue;
            } else {
                a.0 + (b.0 - a.0) * (y - a.1) / (b.1 - a.1)
            };
            lo = lo.min(x);
            hi = hi.max(x);
        }
        let ds = self.sensor.pitch.0;
        let cs = (self.sensor.pixels.0 as f64 - 1.0) * 0.5;
        // A margin of one pixel each side, then exact shrinking: the cell's
        // row is contiguous (the cell is convex).
        let (mut a_lo, mut a_hi) = if lo <= hi {
            (
                ((c.0 + lo) / ds + cs).floor_() as i64 - 1,
                ((c.0 + hi) / ds + cs).floor_() as i64 + 2,
            )
        } else {
            let m = (c.0 / ds + cs).floor_() as i64;
            (m - 1, m + 2)
        };
        a_lo = a_lo.max(0);
        a_hi = a_hi.min(i64::from(self.sensor.pixels.0) - 1);
        while a_lo <= a_hi && !self.in_cell(a_lo, pb, id) {
            a_lo += 1;
        }
        while a_hi >= a_lo && !self.in_cell(a_hi, pb, id) {
            a_hi -= 1;
        }
        (a_lo <= a_hi).then_some((a_lo, a_hi))
    }

    /// The pixel rows that can hold pixels of lens `id` (conservative).
    pub fn candidate_rows(&self, id: LensId) -> (i64, i64) {
        let c = self.lens_centre(id);
        let ext = self
            .cell_outline()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.1.abs_()));
        let ds = self.sensor.pitch.1;
        let cs = (self.sensor.pixels.1 as f64 - 1.0) * 0.5;
        let lo = (((c.1 - ext) / ds + cs).floor_() as i64 - 1).max(0);
        let hi =
            (((c.1 + ext) / ds + cs).floor_() as i64 + 2).min(i64::from(self.sensor.pixels.1) - 1);
        (lo, hi)
    }

    /// The bounding box of the pixels paired with lens `id` (`(a_lo, b_lo)`,
    /// `(a_hi, b_hi)`, inclusive) and their number; `None` when it has none.
    /// Costs O(rows of the cell).
    pub fn pixel_block(&self, id: LensId) -> Option<PixelBlock> {
        let mut out: Option<PixelBlock> = None;
        self.for_each_row(id, |b, a_lo, a_hi| {
            let n = (a_hi - a_lo + 1) as u64;
            out = Some(match out {
                None => ((a_lo, b), (a_hi, b), n),
                Some((lo, hi, c)) => ((lo.0.min(a_lo), lo.1), (hi.0.max(a_hi), b), c + n),
            });
        });
        out
    }

    /// Calls `f(row, a_lo, a_hi)` for each pixel row of lens `id`'s cell
    /// that holds paired pixels, in increasing rows.
    pub fn for_each_row(&self, id: LensId, mut f: impl FnMut(i64, i64, i64)) {
        let (r0, r1) = self.candidate_rows(id);
        for b in r0..=r1 {
            if let Some((a_lo, a_hi)) = self.row_span(id, b) {
                f(b, a_lo, a_hi);
            }
        }
    }

    /// The range of rows `j` that have at least one lens with a paired
    /// pixel, found from the sensor's corners and edges (`None`: none).
    fn paired_rows(&self) -> Option<(i64, i64)> {
        let (nx, ny) = (
            i64::from(self.sensor.pixels.0),
            i64::from(self.sensor.pixels.1),
        );
        // A pixel row/column scan would be O(pixels); the lenses under the
        // sensor's four corners and centre bound the question well enough
        // for validation: is any pixel paired at all?
        let probes = [
            (0, 0),
            (nx - 1, 0),
            (0, ny - 1),
            (nx - 1, ny - 1),
            (nx / 2, ny / 2),
        ];
        let mut found: Option<(i64, i64)> = None;
        for (a, b) in probes {
            let id = self.cell_of_pixel(a, b);
            if self.contains(id) {
                found = Some(match found {
                    None => (id.j, id.j),
                    Some((lo, hi)) => (lo.min(id.j), hi.max(id.j)),
                });
            }
        }
        if found.is_some() {
            return found;
        }
        // The array may sit inside the sensor without covering a corner:
        // its centre lens then has pixels.
        let mid = LensId {
            i: i64::from(self.n_along) / 2,
            j: i64::from(self.n_rows) / 2,
        };
        self.pixel_block(mid).map(|_| (mid.j, mid.j))
    }
}

/// One lens type of a multi-focus array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensType {
    /// Focal length `f_p` (mm).
    pub focal_length: f64,
    /// Diameter of its circular aperture (mm), or `None`: the array's
    /// aperture.
    pub aperture_diameter: Option<f64>,
}

/// The lens types of an array and how they are laid out.
///
/// Lens `(i, j)` has type `tile[j mod rows][i mod len]` when a tile is
/// given. Otherwise, with `n` types, the interleaved pattern: on a
/// hexagonal lattice type `(q − j) mod n` with the axial coordinate
/// `q = i − ⌊j/2⌋` (for three types every lens's six neighbours are of the
/// two other types, as in Raytrix arrays), on a rectangular lattice
/// `(i + j) mod n`.
#[derive(Clone, Debug, PartialEq)]
pub struct LensTypes {
    types: alloc::vec::Vec<LensType>,
    tile: alloc::vec::Vec<alloc::vec::Vec<u8>>,
}

/// Most lens types of one array.
pub const MAX_LENS_TYPES: usize = 16;

impl LensTypes {
    /// Types with a tile (empty: the interleaved pattern). Checked: at most
    /// [`MAX_LENS_TYPES`] types, tile entries name types, no empty row.
    pub fn new(
        types: alloc::vec::Vec<LensType>,
        tile: &[alloc::vec::Vec<i64>],
    ) -> Result<LensTypes, SpecError> {
        if types.is_empty() || types.len() > MAX_LENS_TYPES {
            return Err(SpecError::Inconsistent {
                parameter: "mla.types",
                value: types.len() as f64,
                reason: alloc::format!("1 to {MAX_LENS_TYPES} lens types"),
            });
        }
        let mut t = alloc::vec::Vec::with_capacity(tile.len());
        for row in tile {
            if row.is_empty() {
                return Err(SpecError::Inconsistent {
                    parameter: "mla.type_tile",
                    value: 0.0,
                    reason: "every row of the tile names at least one type".into(),
                });
            }
            let mut r = alloc::vec::Vec::with_capacity(row.len());
            for &v in row {
                if !(0..types.len() as i64).contains(&v) {
                    return Err(SpecError::Inconsistent {
                        parameter: "mla.type_tile",
                        value: v as f64,
                        reason: alloc::format!(
                            "a type number in 0..={} (type 0 is the [mla] lens)",
                            types.len() - 1
                        ),
                    });
                }
                r.push(v as u8);
            }
            t.push(r);
        }
        Ok(LensTypes { types, tile: t })
    }
    /// The tile as written (empty: the interleaved pattern).
    pub fn tile_rows(&self) -> alloc::vec::Vec<alloc::vec::Vec<i64>> {
        self.tile
            .iter()
            .map(|r| r.iter().map(|&v| i64::from(v)).collect())
            .collect()
    }
    /// The types (type 0 first).
    pub fn types(&self) -> &[LensType] {
        &self.types
    }
    /// Number of types.
    pub fn len(&self) -> usize {
        self.types.len()
    }
    /// Whether there is no type (never).
    pub fn is_empty(&self) -> bool {
        self.types.is_empty()
    }
    /// The type of lens `id` on a lattice of `kind`.
    pub fn type_of(&self, kind: LatticeKind, id: LensId) -> u8 {
        let n = self.types.len() as i64;
        if n == 1 {
            return 0;
        }
        if !self.tile.is_empty() {
            let row = &self.tile[id.j.rem_euclid(self.tile.len() as i64) as usize];
            return row[id.i.rem_euclid(row.len() as i64) as usize];
        }
        let v = match kind {
            LatticeKind::Hexagonal => id.i - id.j.div_euclid(2) - id.j,
            LatticeKind::Rectangular => id.i + id.j,
        };
        v.rem_euclid(n) as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(rotation: f64) -> Lattice {
        Lattice::new(
            LatticeGeometry {
                kind: LatticeKind::Hexagonal,
                rows: RowAxis::X,
                pitch: 0.02,
                row_pitch: None,
                rotation,
                offset: (0.0, 0.0),
                lenses: (30, 30),
                aperture: ApertureShape::Cell,
                aperture_diameter: None,
            },
            Sensor2d {
                pitch: (0.002, 0.002),
                pixels: (300, 260),
            },
        )
        .unwrap()
    }

    /// The row spans agree with the per-pixel nearest-lens rule, and every
    /// pixel belongs to exactly one cell.
    #[test]
    fn spans_partition_the_sensor() {
        for l in [hex(0.0), hex(0.01)] {
            let (nx, ny) = (300i64, 260i64);
            let mut owner = alloc::vec![None; (nx * ny) as usize];
            for k in 0..l.len() {
                let id = l.lens(k).unwrap();
                l.for_each_row(id, |b, lo, hi| {
                    for a in lo..=hi {
                        let slot = &mut owner[(b * nx + a) as usize];
                        assert!(slot.is_none(), "pixel ({a},{b}) paired twice");
                        *slot = Some(id);
                    }
                });
            }
            for b in 0..ny {
                for a in 0..nx {
                    let got = owner[(b * nx + a) as usize];
                    assert_eq!(got, l.lens_of_pixel(a as u32, b as u32), "pixel ({a},{b})");
                }
            }
        }
    }

    /// Three interleaved types: no lens has a neighbour of its own type.
    #[test]
    fn interleaved_types_have_no_equal_neighbours() {
        let t = LensType {
            focal_length: 1.0,
            aperture_diameter: None,
        };
        let types = LensTypes::new(alloc::vec![t, t, t], &[]).unwrap();
        for j in -3..5 {
            for i in -3..5 {
                let a = LensId { i, j };
                for &(di, dj) in neighbours(LatticeKind::Hexagonal, j) {
                    let n = LensId {
                        i: i + di,
                        j: j + dj,
                    };
                    assert_ne!(
                        types.type_of(LatticeKind::Hexagonal, a),
                        types.type_of(LatticeKind::Hexagonal, n),
                        "{a:?} {n:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn ties_go_to_the_later_row_and_lens() {
        // Dyadic rectangular lattice: pitch 1, pixels 0.5 apart; pixel
        // centres fall on cell edges.
        let l = Lattice::new(
            LatticeGeometry {
                kind: LatticeKind::Rectangular,
                rows: RowAxis::X,
                pitch: 1.0,
                row_pitch: None,
                rotation: 0.0,
                offset: (0.0, 0.0),
                lenses: (2, 2),
                aperture: ApertureShape::Cell,
                aperture_diameter: None,
            },
            Sensor2d {
                pitch: (0.5, 0.5),
                pixels: (5, 5),
            },
        )
        .unwrap();
        // Pixel (2, 2) is at (0, 0), the corner of all four cells: lens (1, 1).
        assert_eq!(l.lens_of_pixel(2, 2), Some(LensId { i: 1, j: 1 }));
        assert_eq!(l.lens_of_pixel(1, 1), Some(LensId { i: 0, j: 0 }));
        // Pixel (4, *) at x = 1: the edge x_t + d_p/2 of lens 1, outside.
        assert_eq!(l.lens_of_pixel(4, 2), None);
    }
}
