//! The tables the CLI and the explorer both write: the same columns, the
//! same number format ([`crate::csv::CsvOut`]).

use eca_core::properties::{Properties, VirtualCamera};
use eca_core::{DepthOfField, PlaneZ, Position};

use crate::csv::CsvOut;
use crate::error::Result;

crate::columns! {
    /// The columns of the per-camera table, (`eca cameras`; docs/model.md, "CSV output").
    ///
    /// Positions on a plane at infinity are slopes `dx/dz`: a centre at
    /// infinity has `center_z_mm = inf`, an empty `center_x_mm` and its
    /// direction in `center_slope`; a finite centre has an empty `center_slope`.
    /// A virtual sensor at infinity has `sensor_z_mm = inf` and slopes in the
    /// sensor x columns (and a slope pitch in `pixel_pitch_mm`; likewise
    /// `aperture_pitch_mm` for a centre at infinity).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum CameraColumn {
        Camera => "camera",
        CenterX => "center_x_mm",
        CenterZ => "center_z_mm",
        CenterSlope => "center_slope",
        SensorZ => "sensor_z_mm",
        SensorCenterX => "sensor_center_x_mm",
        SensorMinX => "sensor_min_x_mm",
        SensorMaxX => "sensor_max_x_mm",
        AperturePitch => "aperture_pitch_mm",
        PixelPitch => "pixel_pitch_mm",
        Pixels => "pixels",
        ViewDirection => "view_direction_deg",
        AngleOfView => "angle_of_view_deg",
        DofNear => "dof_near_z_mm",
        DofFar => "dof_far_z_mm",
        Dof => "dof_mm",
        DofStatus => "dof_status",
    }
}

impl CameraColumn {
    /// The camera properties column `self` reads: what the core computes
    /// per camera for a table of these columns (the one place where columns
    /// map to [`Properties`]).
    pub fn property(self) -> Properties {
        use CameraColumn as C;
        match self {
            C::CenterX | C::CenterSlope => Properties::CENTRE,
            C::SensorCenterX | C::SensorMinX | C::SensorMaxX => Properties::SENSOR,
            C::ViewDirection => Properties::VIEW_DIRECTION,
            C::AngleOfView => Properties::ANGLE_OF_VIEW,
            C::Camera
            | C::CenterZ
            | C::SensorZ
            | C::AperturePitch
            | C::PixelPitch
            | C::Pixels
            | C::DofNear
            | C::DofFar
            | C::Dof
            | C::DofStatus => Properties::NONE,
        }
    }

    /// The properties a table of columns `cols` reads.
    ///
    /// ```
    /// use eca_core::properties::Properties;
    /// use eca_io::tables::CameraColumn;
    /// let p = CameraColumn::properties(&[CameraColumn::Camera, CameraColumn::CenterX]);
    /// assert_eq!(p, Properties::CENTRE);
    /// ```
    pub fn properties(cols: &[CameraColumn]) -> Properties {
        cols.iter().fold(Properties::NONE, |p, c| p | c.property())
    }

    /// Whether the column needs the camera's properties computed (the index
    /// and the depth of field, common to the whole ECA, do not).
    pub fn needs_camera(self) -> bool {
        !matches!(
            self,
            CameraColumn::Camera
                | CameraColumn::DofNear
                | CameraColumn::DofFar
                | CameraColumn::Dof
                | CameraColumn::DofStatus
        )
    }
}

/// One cell of a table as a value: what the CSV writes and what the Python
/// package puts in its arrays (an empty CSV cell is [`Cell::Empty`], NaN in
/// a float array).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// A number (finite or infinite).
    Number(f64),
    /// A count or an index.
    Count(u64),
    /// A signed integer.
    Int(i64),
    /// A name (`dof_status`).
    Text(&'static str),
    /// A flag (`in_dof`): `true` or `false`.
    Bool(bool),
    /// Undefined: an empty CSV cell.
    Empty,
}

impl Cell {
    fn ext(v: eca_core::ExtReal) -> Cell {
        Cell::Number(v.to_f64())
    }

    fn opt(v: Option<f64>) -> Cell {
        v.map_or(Cell::Empty, Cell::Number)
    }

    fn opt_int(v: Option<i64>) -> Cell {
        v.map_or(Cell::Empty, Cell::Int)
    }

    /// Writes the cell.
    pub fn write(self, out: &mut CsvOut<'_>) -> Result<()> {
        match self {
            Cell::Number(v) => out.f64(v),
            Cell::Count(v) => out.u64(v),
            Cell::Int(v) => out.i64(v),
            Cell::Text(t) => out.str(t),
            Cell::Bool(b) => out.str(if b { "true" } else { "false" }),
            Cell::Empty => out.empty(),
        }
    }

    /// The cell as a float: NaN when undefined, `None` for a name.
    pub fn as_f64(self) -> Option<f64> {
        match self {
            Cell::Number(v) => Some(v),
            Cell::Count(v) => Some(v as f64),
            Cell::Int(v) => Some(v as f64),
            Cell::Bool(b) => Some(if b { 1.0 } else { 0.0 }),
            Cell::Empty => Some(f64::NAN),
            Cell::Text(_) => None,
        }
    }
}

/// The value of column `c` for camera `index` (`cam`: its properties,
/// when a column needs them; `dof`: the depth of field of the ECA).
#[inline]
pub fn camera_value(
    c: CameraColumn,
    index: usize,
    cam: Option<&VirtualCamera>,
    dof: &DepthOfField,
) -> Cell {
    value_of(c)(index, cam, dof)
}

/// How one column's cell follows from a camera (its index, its
/// properties when the column needs them: empty without, the depth of
/// field): the one definition of the camera table's columns, read per cell
/// by [`camera_value`] and by array front ends that resolve a row's columns
/// once.
pub type ValueOf = fn(usize, Option<&VirtualCamera>, &DepthOfField) -> Cell;

/// The function that gives column `c`'s cell (see [`ValueOf`]): resolved
/// once per column, called per camera.
pub fn value_of(c: CameraColumn) -> ValueOf {
    use CameraColumn as C;
    /// A column read from the camera's properties: empty without them.
    macro_rules! cam {
        (|$v:ident| $e:expr) => {
            |_, cam: Option<&VirtualCamera>, _| cam.map_or(Cell::Empty, |$v| $e)
        };
    }
    match c {
        C::Camera => |i, _, _| Cell::Count(i as u64),
        C::DofNear => |_, _, d| Cell::ext(d.near),
        C::DofFar => |_, _, d| Cell::ext(d.far),
        C::Dof => |_, _, d| Cell::ext(d.total),
        C::DofStatus => |_, _, d| Cell::Text(d.status.as_str()),
        C::CenterX => cam!(|v| Cell::opt(match v.centre {
            Position::Finite { x, .. } => Some(x),
            Position::AtInfinity { .. } => None,
        })),
        C::CenterZ => cam!(|v| Cell::Number(v.centre.plane().to_f64())),
        C::CenterSlope => cam!(|v| Cell::opt(match v.centre {
            Position::Finite { .. } => None,
            Position::AtInfinity { slope } => Some(slope),
        })),
        C::SensorZ => cam!(|v| Cell::Number(match v.sensor.plane {
            PlaneZ::Finite(z) => z,
            PlaneZ::Infinity => f64::INFINITY,
        })),
        C::SensorCenterX => cam!(|v| Cell::Number(v.sensor.centre)),
        C::SensorMinX => cam!(|v| Cell::Number(v.sensor.min)),
        C::SensorMaxX => cam!(|v| Cell::Number(v.sensor.max)),
        C::AperturePitch => cam!(|v| Cell::Number(v.aperture_pitch)),
        C::PixelPitch => cam!(|v| Cell::Number(v.sensor.pixel_pitch)),
        C::Pixels => cam!(|v| Cell::Count(u64::from(v.sensor.pixels))),
        C::ViewDirection => cam!(|v| Cell::Number(v.view_direction.to_degrees())),
        C::AngleOfView => cam!(|v| Cell::Number(v.angle_of_view.to_degrees())),
    }
}

/// Writes the cell of column `c` for camera `index` (`cam`: its properties,
/// when a column needs them; `dof`: the depth of field of the ECA).
#[inline]
pub fn camera_cell(
    out: &mut CsvOut<'_>,
    c: CameraColumn,
    index: usize,
    cam: Option<&VirtualCamera>,
    dof: &DepthOfField,
) -> Result<()> {
    camera_value(c, index, cam, dof).write(out)
}

/// Writes a whole camera table (header and one row per camera) of
/// `cameras` with columns `cols`, each camera's own depth of field in the
/// DOF columns.
///
/// ```
/// use eca_core::{CameraSpec, Eca};
/// use eca_io::columns::Column;
/// use eca_io::tables::{CameraColumn, write_cameras};
/// let eca = Eca::new(&CameraSpec::table_i_afocal().validate()?);
/// let mut bytes = Vec::new();
/// let mut out = eca_io::csv::CsvOut::new(Box::new(&mut bytes));
/// write_cameras(&mut out, CameraColumn::ALL, eca.cameras())?;
/// out.finish()?;
/// let text = String::from_utf8(bytes).unwrap();
/// assert!(text.starts_with("camera,center_x_mm,"));
/// assert_eq!(text.lines().count(), 1 + eca.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_cameras(
    out: &mut CsvOut<'_>,
    cols: &[CameraColumn],
    cameras: impl IntoIterator<Item = VirtualCamera>,
) -> Result<()> {
    use crate::columns::Column;
    let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
    out.header(&names)?;
    for (i, cam) in cameras.into_iter().enumerate() {
        for &c in cols {
            camera_cell(out, c, i, Some(&cam), &cam.depth_of_field)?;
        }
        out.end_row()?;
    }
    Ok(())
}

crate::columns! {
    /// The columns of the per-camera table of a two-dimensional lattice
    /// (`eca cameras` on a hexagonal, rotated or multi-focus camera;
    /// docs/model.md, "Two-dimensional cameras").
    ///
    /// The x columns keep the names of the section table; each has its y
    /// twin. `lens_i`, `lens_j` name the lens (per-lens cameras), `offset_u`,
    /// `offset_v` the pixel offset (sub-aperture cameras); the others are
    /// empty. `view_angle_from_axis_deg` is the angle of the view direction
    /// from the axis; `solid_angle_sr` the field of view's solid angle.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum LatticeColumn {
        Camera => "camera",
        LensI => "lens_i",
        LensJ => "lens_j",
        OffsetU => "offset_u",
        OffsetV => "offset_v",
        LensType => "lens_type",
        CenterX => "center_x_mm",
        CenterY => "center_y_mm",
        CenterZ => "center_z_mm",
        CenterSlope => "center_slope",
        CenterSlopeY => "center_slope_y",
        SensorZ => "sensor_z_mm",
        SensorCenterX => "sensor_center_x_mm",
        SensorCenterY => "sensor_center_y_mm",
        SensorMinX => "sensor_min_x_mm",
        SensorMaxX => "sensor_max_x_mm",
        SensorMinY => "sensor_min_y_mm",
        SensorMaxY => "sensor_max_y_mm",
        PixelPitch => "pixel_pitch_mm",
        PixelPitchY => "pixel_pitch_y_mm",
        Pixels => "pixels",
        ViewDirection => "view_direction_deg",
        ViewDirectionY => "view_direction_y_deg",
        ViewAngleFromAxis => "view_angle_from_axis_deg",
        AngleOfView => "angle_of_view_deg",
        AngleOfViewY => "angle_of_view_y_deg",
        SolidAngle => "solid_angle_sr",
        DofNear => "dof_near_z_mm",
        DofFar => "dof_far_z_mm",
        Dof => "dof_mm",
        DofStatus => "dof_status",
    }
}

/// The value of column `c` for the lattice camera `cam`.
pub fn lattice_value(c: LatticeColumn, cam: &eca_core::lattice_eca::LatticeCamera) -> Cell {
    use LatticeColumn as C;
    let finite = |p: Position| match p {
        Position::Finite { x, .. } => Some(x),
        Position::AtInfinity { .. } => None,
    };
    let slope = |p: Position| match p {
        Position::Finite { .. } => None,
        Position::AtInfinity { slope } => Some(slope),
    };
    let (x, y) = (&cam.x, &cam.y);
    let dof = &cam.depth_of_field;
    let n = Cell::Number;
    match c {
        C::Camera => Cell::Count(cam.index),
        C::LensI => Cell::opt_int(cam.lens.map(|l| l.i)),
        C::LensJ => Cell::opt_int(cam.lens.map(|l| l.j)),
        C::OffsetU => Cell::opt_int(cam.offset.map(|o| o.0)),
        C::OffsetV => Cell::opt_int(cam.offset.map(|o| o.1)),
        C::LensType => Cell::Count(u64::from(cam.lens_type)),
        C::CenterX => Cell::opt(finite(x.centre)),
        C::CenterY => Cell::opt(finite(y.centre)),
        C::CenterZ => n(x.centre.plane().to_f64()),
        C::CenterSlope => Cell::opt(slope(x.centre)),
        C::CenterSlopeY => Cell::opt(slope(y.centre)),
        C::SensorZ => n(x.sensor.plane.to_f64()),
        C::SensorCenterX => n(x.sensor.centre),
        C::SensorCenterY => n(y.sensor.centre),
        C::SensorMinX => n(x.sensor.min),
        C::SensorMaxX => n(x.sensor.max),
        C::SensorMinY => n(y.sensor.min),
        C::SensorMaxY => n(y.sensor.max),
        C::PixelPitch => n(x.sensor.pixel_pitch),
        C::PixelPitchY => n(y.sensor.pixel_pitch),
        C::Pixels => Cell::Count(cam.pixels),
        C::ViewDirection => n(x.view_direction.to_degrees()),
        C::ViewDirectionY => n(y.view_direction.to_degrees()),
        C::ViewAngleFromAxis => n(cam.angle_from_axis().to_degrees()),
        C::AngleOfView => n(x.angle_of_view.to_degrees()),
        C::AngleOfViewY => n(y.angle_of_view.to_degrees()),
        C::SolidAngle => n(cam.solid_angle),
        C::DofNear => Cell::ext(dof.near),
        C::DofFar => Cell::ext(dof.far),
        C::Dof => Cell::ext(dof.total),
        C::DofStatus => Cell::Text(dof.status.as_str()),
    }
}

/// Writes a whole camera table of a two-dimensional ECA (header and one row
/// per camera) with columns `cols`: what `eca cameras` prints for a lattice.
///
/// ```
/// use eca_core::model::{AnyEca, Description, ElementBudget};
/// use eca_core::options::LatticeKind;
/// use eca_io::tables::{LatticeColumn, write_lattice_cameras};
/// let mut spec = eca_core::CameraSpec::table_i_focused();
/// spec.sensor.pixels_y = Some(135);
/// spec.mla.lenses_y = Some(9);
/// spec.mla.lattice = LatticeKind::Hexagonal;
/// let eca = Description::MicroLens(spec).validate()?.build(ElementBudget::DEFAULT)?;
/// let AnyEca::Lattice(l) = &eca else { unreachable!() };
/// let mut bytes = Vec::new();
/// let mut out = eca_io::csv::CsvOut::new(Box::new(&mut bytes));
/// write_lattice_cameras(&mut out, &[LatticeColumn::Camera, LatticeColumn::LensType], l.cameras())?;
/// out.finish()?;
/// let text = String::from_utf8(bytes).unwrap();
/// assert!(text.starts_with("camera,lens_type\n"));
/// assert_eq!(text.lines().count(), 1 + l.cameras().count());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_lattice_cameras(
    out: &mut CsvOut<'_>,
    cols: &[LatticeColumn],
    cameras: impl IntoIterator<Item = eca_core::lattice_eca::LatticeCamera>,
) -> Result<()> {
    use crate::columns::Column;
    let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
    out.header(&names)?;
    for cam in cameras {
        for &c in cols {
            lattice_cell(out, c, &cam)?;
        }
        out.end_row()?;
    }
    Ok(())
}

/// Writes the cell of column `c` for the lattice camera `cam`.
pub fn lattice_cell(
    out: &mut CsvOut<'_>,
    c: LatticeColumn,
    cam: &eca_core::lattice_eca::LatticeCamera,
) -> Result<()> {
    lattice_value(c, cam).write(out)
}

crate::columns! {
    /// The columns of the field at a point (`eca axis`, and `eca map` after
    /// `x_mm`; docs/model.md, "Field properties").
    ///
    /// * `cameras_seeing`: how many virtual cameras' fields of view contain the
    ///   point (closed cones).
    /// * `baseline_mm`: the real baseline, the largest distance between the
    ///   centres of the cameras that see the point (0 for one camera, empty for
    ///   none, `inf` for cameras at infinity); `baseline_theory_mm`: the same for
    ///   the continuous, unclamped camera family.
    /// * `trans_accuracy_mm`, `long_accuracy_mm`: x- and z-extent of the
    ///   intersection of the pixel cones of the two extreme cameras (empty with
    ///   fewer than two cameras, `inf` when unbounded); `_theory_` variants:
    ///   pixels centred on the point's projections in the theoretical end
    ///   cameras.
    /// * `in_dof`: `true` when the depth is inside the common depth of field.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum FieldColumn {
        Z => "z_mm",
        CamerasSeeing => "cameras_seeing",
        Baseline => "baseline_mm",
        BaselineTheory => "baseline_theory_mm",
        TransAccuracy => "trans_accuracy_mm",
        TransAccuracyTheory => "trans_accuracy_theory_mm",
        LongAccuracy => "long_accuracy_mm",
        LongAccuracyTheory => "long_accuracy_theory_mm",
        InDof => "in_dof",
    }
}

/// The quantities the columns `cols` need (nothing else is computed).
pub fn field_quantities(cols: &[FieldColumn]) -> eca_core::field::Quantities {
    let has = |c: FieldColumn| cols.contains(&c);
    eca_core::field::Quantities {
        baseline: has(FieldColumn::Baseline),
        baseline_theory: has(FieldColumn::BaselineTheory),
        accuracy: has(FieldColumn::TransAccuracy) || has(FieldColumn::LongAccuracy),
        accuracy_theory: has(FieldColumn::TransAccuracyTheory)
            || has(FieldColumn::LongAccuracyTheory),
    }
}

/// The value of column `c` at a point of depth `z` (`None`: the point at
/// infinity) with the properties `p`.
pub fn field_value(c: FieldColumn, z: Option<f64>, p: &eca_core::field::PointProperties) -> Cell {
    let ext = |v: Option<eca_core::ExtReal>| v.map_or(Cell::Empty, Cell::ext);
    match c {
        FieldColumn::Z => Cell::Number(z.unwrap_or(f64::INFINITY)),
        FieldColumn::CamerasSeeing => Cell::Count(u64::from(p.cameras_seeing)),
        FieldColumn::Baseline => ext(p.baseline),
        FieldColumn::BaselineTheory => ext(p.baseline_theory),
        FieldColumn::TransAccuracy => ext(p.trans_accuracy),
        FieldColumn::TransAccuracyTheory => ext(p.trans_accuracy_theory),
        FieldColumn::LongAccuracy => ext(p.long_accuracy),
        FieldColumn::LongAccuracyTheory => ext(p.long_accuracy_theory),
        FieldColumn::InDof => Cell::Bool(p.in_dof),
    }
}

crate::columns! {
    /// The columns only general designs have (`eca cameras` writes them
    /// after the [`CameraColumn`]s; docs/model.md, "CSV output").
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum DesignColumn {
        Element => "element",
        Label => "label",
        PairedPixels => "paired_pixels",
        FractionMin => "aperture_fraction_min",
        FractionMax => "aperture_fraction_max",
        EffectiveAperture => "effective_aperture_mm",
        Offset => "offset",
        CentreSpread => "centre_spread_mm",
        DirectionSpread => "direction_spread_rad",
    }
}

/// The value of the design column `c` for the design camera `dc`.
pub fn design_value(c: DesignColumn, dc: &eca_core::design::DesignCamera) -> Cell {
    match c {
        DesignColumn::Element => Cell::Count(u64::from(dc.element)),
        DesignColumn::Label => Cell::Int(dc.label),
        DesignColumn::PairedPixels => Cell::Count(u64::from(dc.paired)),
        DesignColumn::FractionMin => Cell::Number(dc.fraction_min),
        DesignColumn::FractionMax => Cell::Number(dc.fraction_max),
        DesignColumn::EffectiveAperture => Cell::Number(dc.effective_aperture),
        DesignColumn::Offset => Cell::opt_int(dc.offset),
        DesignColumn::CentreSpread => Cell::Number(dc.centre_spread),
        DesignColumn::DirectionSpread => Cell::Number(dc.direction_spread),
    }
}

crate::columns! {
    /// The columns of the field of a two-dimensional lattice camera at 3D points (`eca see`,
    /// and a lattice's `eca map`).
    ///
    /// * `cameras_seeing`: how many cameras' fields of view (the cones of
    ///   their virtual sensors: the paired pixels per lens, the array's
    ///   extent per sub-aperture) hold the point;
    /// * `baseline_mm`: the largest distance between their centres (0 for
    ///   one, empty for none, `inf` for centres at infinity);
    ///   `baseline_x_mm`, `baseline_y_mm`: the centres' extent along x and y;
    /// * `baseline_theory_mm`: the same for the continuous, unclamped camera
    ///   family (`inf` where its fields of view coincide);
    /// * `trans_accuracy_x_mm`, `trans_accuracy_y_mm`, `long_accuracy_mm`:
    ///   the accuracies per axis (docs/model.md, "Fields in three
    ///   dimensions"; empty for fewer than two cameras, `inf` unbounded);
    /// * `in_dof`: the depth is in a considered lens type's depth of field;
    /// * `camera_list`: their indices, `;`-separated.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum SightColumn {
        X => "x_mm",
        Y => "y_mm",
        Z => "z_mm",
        CamerasSeeing => "cameras_seeing",
        Baseline => "baseline_mm",
        BaselineX => "baseline_x_mm",
        BaselineY => "baseline_y_mm",
        BaselineTheory => "baseline_theory_mm",
        TransAccuracyX => "trans_accuracy_x_mm",
        TransAccuracyY => "trans_accuracy_y_mm",
        LongAccuracy => "long_accuracy_mm",
        InDof => "in_dof",
        CameraList => "camera_list",
    }
}

/// What the point table needs at one point: the sight always, the
/// accuracies only when a column asks for them.
pub struct SightRow {
    p: (f64, f64, f64),
    sight: eca_core::lattice_eca::PointSight,
    field: Option<eca_core::field::LatticePoint>,
}

impl SightRow {
    /// Evaluates the point `p` (mm) for the columns `cols`, over every
    /// camera or the lens type `lens_type`.
    pub fn new(
        l: &eca_core::lattice_eca::LatticeEca,
        p: (f64, f64, f64),
        lens_type: Option<u8>,
        cols: &[SightColumn],
    ) -> SightRow {
        let wants_field = cols.iter().any(|c| {
            matches!(
                c,
                SightColumn::BaselineTheory
                    | SightColumn::TransAccuracyX
                    | SightColumn::TransAccuracyY
                    | SightColumn::LongAccuracy
                    | SightColumn::InDof
            )
        });
        if wants_field {
            let (sight, cams) = l.sight_with_cameras(p, lens_type);
            let field = eca_core::field::lattice_point_of(l, p, lens_type, &sight, &cams);
            SightRow {
                p,
                sight,
                field: Some(field),
            }
        } else {
            SightRow {
                p,
                sight: l.sight(p, lens_type),
                field: None,
            }
        }
    }

    /// The cell of column `c`; `None` for `camera_list` (see
    /// [`SightRow::cameras`]).
    pub fn cell(&self, c: SightColumn) -> Option<Cell> {
        let f = self.field.as_ref();
        let ext = |v: Option<eca_core::ExtReal>| v.map_or(Cell::Empty, Cell::ext);
        Some(match c {
            SightColumn::X => Cell::Number(self.p.0),
            SightColumn::Y => Cell::Number(self.p.1),
            SightColumn::Z => Cell::Number(self.p.2),
            SightColumn::CamerasSeeing => Cell::Count(self.sight.cameras.len() as u64),
            SightColumn::Baseline => ext(self.sight.baseline),
            SightColumn::BaselineX => Cell::opt(self.sight.extent.map(|e| e.0)),
            SightColumn::BaselineY => Cell::opt(self.sight.extent.map(|e| e.1)),
            SightColumn::BaselineTheory => ext(f.and_then(|f| f.baseline_theory)),
            SightColumn::TransAccuracyX => ext(f.and_then(|f| f.trans_accuracy_x)),
            SightColumn::TransAccuracyY => ext(f.and_then(|f| f.trans_accuracy_y)),
            SightColumn::LongAccuracy => ext(f.and_then(|f| f.long_accuracy)),
            SightColumn::InDof => Cell::Bool(f.is_some_and(|f| f.in_dof)),
            SightColumn::CameraList => return None,
        })
    }

    /// The indices of the cameras that see the point.
    pub fn cameras(&self) -> &[u64] {
        &self.sight.cameras
    }
}

crate::columns! {
    /// The columns of the phase-space cell table (`eca phase-space`): the camera, the element's index within
    /// it (ascending virtual pixel), and the four corner rays `(u, s)` in order
    /// around the parallelogram (u = ray height at the plane in mm, s = slope
    /// dx/dz). Corner 0 joins edge 0 of the micro-lens image (on P_W) to edge 0
    /// of the pixel image (on Q_W), corner 1 P-edge 0 to Q-edge 1, corner 2
    /// P-edge 1 to Q-edge 1, corner 3 P-edge 1 to Q-edge 0
    /// ([`eca_core::phase_space::Cell`]). Empty cells for a corner ray
    /// perpendicular to the axis (never for a paraxial system).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum CellColumn {
        Camera => "camera",
        Element => "element",
        U0 => "u0_mm",
        S0 => "s0",
        U1 => "u1_mm",
        S1 => "s1",
        U2 => "u2_mm",
        S2 => "s2",
        U3 => "u3_mm",
        S3 => "s3",
    }
}

crate::columns! {
    /// The columns of the depth table (`eca depth`; docs/model.md, "Depth from disparity").
    ///
    /// With `--disparity`: one row per measured disparity `(dx, dy)`
    /// (virtual pixels, `u_i − u_j`), the depth `z_mm` and its standard
    /// uncertainty `sigma_z_mm`. With `--from/--to/--steps` (depths): the
    /// forward disparity at each depth and `depth_per_px_mm`, the depth
    /// change per virtual pixel of disparity along the baseline.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum DepthColumn {
        DisparityX => "disparity_x_px",
        DisparityY => "disparity_y_px",
        Z => "z_mm",
        SigmaZ => "sigma_z_mm",
        DepthPerPx => "depth_per_px_mm",
    }
}

/// The value of column `c` of the phase-space table for element `element`
/// of camera `camera` with its cell (`None`: not computed, or a corner ray
/// perpendicular to the axis — an empty cell).
pub fn cell_value(
    c: CellColumn,
    camera: usize,
    element: usize,
    cell: Option<&eca_core::phase_space::Cell>,
) -> Cell {
    let corner = |n: usize, k: usize| {
        Cell::opt(cell.map(|c| {
            let (u, s) = c.corners[n];
            if k == 0 { u } else { s }
        }))
    };
    match c {
        CellColumn::Camera => Cell::Count(camera as u64),
        CellColumn::Element => Cell::Count(element as u64),
        CellColumn::U0 => corner(0, 0),
        CellColumn::S0 => corner(0, 1),
        CellColumn::U1 => corner(1, 0),
        CellColumn::S1 => corner(1, 1),
        CellColumn::U2 => corner(2, 0),
        CellColumn::S2 => corner(2, 1),
        CellColumn::U3 => corner(3, 0),
        CellColumn::S3 => corner(3, 1),
    }
}

/// Why the camera pair `(i, j)` of a lattice camera cannot be used (for
/// depth and disparity): the first index without a camera, in words;
/// `None` when both exist.
pub fn missing_lattice_camera(
    l: &eca_core::lattice_eca::LatticeEca,
    (i, j): (usize, usize),
) -> Option<String> {
    [i, j]
        .into_iter()
        .find(|&k| l.camera(k).is_none())
        .map(|k| {
            format!(
                "camera {k} does not exist (indices 0 to {}; a lens without paired pixels has no \
             camera)",
                l.len().saturating_sub(1)
            )
        })
}

/// One row of the depth table of two lattice cameras `i`, `j`
/// ([`DepthColumn`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthRow {
    disparity: Option<(f64, f64)>,
    z: eca_core::ExtReal,
    sigma: Option<f64>,
    per_px: Option<eca_core::ExtReal>,
}

impl DepthRow {
    /// The depth of a measured disparity `d = (dx, dy)` (virtual pixels)
    /// with standard uncertainty `sigma` (virtual pixels); `None` when the
    /// cameras give no depth (they share a centre, or a centre or sensor
    /// plane is at infinity).
    pub fn from_disparity(
        l: &eca_core::lattice_eca::LatticeEca,
        (i, j): (usize, usize),
        d: (f64, f64),
        sigma: f64,
    ) -> Option<DepthRow> {
        let e = l.depth_from_disparity(i, j, d, sigma)?;
        let per_px = match e.z {
            eca_core::ExtReal::Finite(z) => {
                l.depth_resolution(i, j, z).map(eca_core::ExtReal::Finite)
            }
            _ => Some(eca_core::ExtReal::PosInfinity),
        };
        Some(DepthRow {
            disparity: Some(d),
            z: e.z,
            sigma: Some(e.sigma),
            per_px,
        })
    }

    /// The forward disparity of the on-axis point at depth `z` (mm), the
    /// depth change per pixel of disparity, and `sigma` (virtual pixels)
    /// carried to depth. Undefined (empty) on the centre plane.
    pub fn at_depth(
        l: &eca_core::lattice_eca::LatticeEca,
        (i, j): (usize, usize),
        z: f64,
        sigma: f64,
    ) -> DepthRow {
        let r = l.depth_resolution(i, j, z);
        DepthRow {
            disparity: l.disparity(i, j, (0.0, 0.0, z)),
            z: eca_core::ExtReal::Finite(z),
            sigma: r.map(|r| r * sigma),
            per_px: r.map(eca_core::ExtReal::Finite),
        }
    }

    /// The row's value in column `c`.
    pub fn cell(&self, c: DepthColumn) -> Cell {
        match c {
            DepthColumn::DisparityX => Cell::opt(self.disparity.map(|d| d.0)),
            DepthColumn::DisparityY => Cell::opt(self.disparity.map(|d| d.1)),
            DepthColumn::Z => Cell::ext(self.z),
            DepthColumn::SigmaZ => Cell::opt(self.sigma),
            DepthColumn::DepthPerPx => self.per_px.map_or(Cell::Empty, Cell::ext),
        }
    }
}

crate::columns! {
    /// The columns of the first-order table of a lens prescription (`eca
    /// lens`; docs/model.md, "Lens prescriptions"). Positions are signed
    /// distances along the light (object to image): `ffd_mm`,
    /// `front_principal_plane_mm` and `entrance_pupil_mm` from the first
    /// surface's vertex, `bfd_mm`, `back_principal_plane_mm` and
    /// `exit_pupil_mm` from the last one's; `principal_plane_separation_mm`
    /// is the model's `L_H`; `±inf` for a point at infinity (an afocal
    /// lens).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum LensColumn {
        Efl => "efl_mm",
        Ffd => "ffd_mm",
        Bfd => "bfd_mm",
        FrontPrincipalPlane => "front_principal_plane_mm",
        BackPrincipalPlane => "back_principal_plane_mm",
        PrincipalPlaneSeparation => "principal_plane_separation_mm",
        EntrancePupil => "entrance_pupil_mm",
        EntrancePupilDiameter => "entrance_pupil_diameter_mm",
        ExitPupil => "exit_pupil_mm",
        ExitPupilDiameter => "exit_pupil_diameter_mm",
        FNumber => "f_number",
    }
}

/// The value of column `c` of a lens's first-order data.
pub fn lens_value(c: LensColumn, d: &eca_core::prescription::FirstOrder) -> Cell {
    Cell::ext(match c {
        LensColumn::Efl => d.efl,
        LensColumn::Ffd => d.ffd,
        LensColumn::Bfd => d.bfd,
        LensColumn::FrontPrincipalPlane => d.front_principal_plane,
        LensColumn::BackPrincipalPlane => d.back_principal_plane,
        LensColumn::PrincipalPlaneSeparation => d.principal_plane_separation,
        LensColumn::EntrancePupil => d.entrance_pupil,
        LensColumn::EntrancePupilDiameter => d.entrance_pupil_diameter,
        LensColumn::ExitPupil => d.exit_pupil,
        LensColumn::ExitPupilDiameter => d.exit_pupil_diameter,
        LensColumn::FNumber => d.f_number,
    })
}

crate::columns! {
    /// The columns of the validity table (`eca validity`; docs/validity.md):
    /// per virtual camera of a camera whose main lens is a prescription,
    /// the first-order values and those of its chief rays traced through
    /// the real surfaces. A centre at infinity has empty `_x_mm`/`_z_mm`
    /// cells and its direction in `_slope` (`dx/dz`); distances to a centre
    /// at infinity are empty; angles in degrees.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum ValidityColumn {
        Camera => "camera",
        Rays => "rays",
        Traced => "rays_traced",
        CenterX => "center_x_mm",
        CenterZ => "center_z_mm",
        CenterSlope => "center_slope",
        RealCenterX => "real_center_x_mm",
        RealCenterZ => "real_center_z_mm",
        RealCenterSlope => "real_center_slope",
        CentreDeviation => "center_deviation_mm",
        Spread => "ray_spread_mm",
        ViewDirection => "view_direction_deg",
        RealViewDirection => "real_view_direction_deg",
        AngleOfView => "angle_of_view_deg",
        RealAngleOfView => "real_angle_of_view_deg",
    }
}

/// The value of column `c` for camera `index`: its first-order camera
/// `first` and its real rays `v`.
pub fn validity_value(
    c: ValidityColumn,
    index: usize,
    first: &eca_core::VirtualCamera,
    v: &eca_core::validity::CameraValidity,
) -> Cell {
    use eca_core::Position;
    let finite = |p: &Position| match *p {
        Position::Finite { x, z } => (Some(x), Some(z), None),
        Position::AtInfinity { slope } => (None, None, Some(slope)),
    };
    let homog = |p: Option<eca_core::homogeneous::HPoint>| match p {
        Some(h) if h.w != 0.0 => (Some(h.x / h.w), Some(h.z / h.w), None),
        Some(h) if h.z != 0.0 => (None, None, Some(h.x / h.z)),
        _ => (None, None, None),
    };
    let (fx, fz, fs) = finite(&first.centre);
    let (rx, rz, rs) = homog(v.real_centre);
    let deg = |a: Option<f64>| Cell::opt(a.map(f64::to_degrees));
    match c {
        ValidityColumn::Camera => Cell::Count(index as u64),
        ValidityColumn::Rays => Cell::Count(u64::from(v.rays)),
        ValidityColumn::Traced => Cell::Count(u64::from(v.traced)),
        ValidityColumn::CenterX => Cell::opt(fx),
        ValidityColumn::CenterZ => Cell::opt(fz),
        ValidityColumn::CenterSlope => Cell::opt(fs),
        ValidityColumn::RealCenterX => Cell::opt(rx),
        ValidityColumn::RealCenterZ => Cell::opt(rz),
        ValidityColumn::RealCenterSlope => Cell::opt(rs),
        ValidityColumn::CentreDeviation => Cell::opt(v.centre_deviation),
        ValidityColumn::Spread => Cell::opt(v.spread),
        ValidityColumn::ViewDirection => deg(Some(first.view_direction)),
        ValidityColumn::RealViewDirection => deg(v.real_view_direction),
        ValidityColumn::AngleOfView => deg(Some(first.angle_of_view)),
        ValidityColumn::RealAngleOfView => deg(v.real_angle_of_view),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::columns::Column;
    use eca_core::CameraSpec;

    /// A column resolved once (`value_of`, as the array front ends do)
    /// gives `camera_value`'s cell, for focused and afocal cameras and at
    /// the singular positions (planes at infinity: empty centre cells,
    /// infinite sensors and depths); without the camera's properties the
    /// columns that read them are empty and the others unchanged.
    #[test]
    fn value_of_gives_the_cells() {
        let focused = CameraSpec::table_i_focused();
        let mut at_pw = focused.clone();
        at_pw.main_lens.as_mut().unwrap().position = 80.0; // H_z = f_H
        let mut at_qw = focused.clone();
        at_qw.main_lens.as_mut().unwrap().position = 82.1; // Q_W at infinity
        for spec in [focused, CameraSpec::table_i_afocal(), at_pw, at_qw] {
            let eca = eca_core::Eca::new(&spec.validate().unwrap());
            let cams: Vec<VirtualCamera> = eca.cameras().collect();
            for &c in CameraColumn::ALL {
                let value = value_of(c);
                for (k, cam) in cams.iter().enumerate() {
                    let want = camera_value(c, 3 + k, Some(cam), &cam.depth_of_field);
                    let got = value(3 + k, Some(cam), &cam.depth_of_field);
                    let same = |a: Cell, b: Cell| match (a.as_f64(), b.as_f64()) {
                        (Some(x), Some(y)) => x == y || (x.is_nan() && y.is_nan()),
                        (None, None) => a == b,
                        _ => false,
                    };
                    assert!(same(got, want), "{} camera {k}", c.name());
                    let without = camera_value(c, 3 + k, None, &cam.depth_of_field);
                    let reads_camera = !matches!(
                        c,
                        CameraColumn::Camera
                            | CameraColumn::DofNear
                            | CameraColumn::DofFar
                            | CameraColumn::Dof
                            | CameraColumn::DofStatus
                    );
                    if reads_camera {
                        assert_eq!(without, Cell::Empty, "{}", c.name());
                    } else {
                        assert!(same(without, want), "{}", c.name());
                    }
                }
            }
        }
    }
}
