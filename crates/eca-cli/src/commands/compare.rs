//! `eca compare`: the designs side by side (docs/designs.md is made with it).

use eca_core::design::DesignEca;
use eca_core::field::{ObjectPoint, Quantities};
use eca_core::{Eca, ExtReal, VirtualCamera};

use super::write_table;
use crate::args::CompareArgs;
use crate::columns::{self, Column};
use crate::config::{self, Validated};
use crate::error::{CliError, Result};

eca_io::columns! {
    /// The columns of the comparison, one row per preset.
    ///
    /// * `cameras_x`, `cameras_y`: the grid (`cameras_y` empty for a 1D camera);
    /// * `baseline_mm`: the span of the camera centres along x (`inf` for
    ///   centres at infinity);
    /// * `angle_of_view_deg`, `dof_*`: of the central camera;
    /// * `view_spread_deg`: largest minus smallest view direction;
    /// * `point_z_mm`: the comparison point on the axis, `--distance` in front of
    ///   the camera's last optic; the field columns are at that point (empty
    ///   when fewer than two cameras see it).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    #[allow(missing_docs)]
    pub enum CompareColumn {
        Preset => "preset",
        Design => "design",
        CamerasX => "cameras_x",
        CamerasY => "cameras_y",
        Baseline => "baseline_mm",
        AngleOfView => "angle_of_view_deg",
        ViewSpread => "view_spread_deg",
        DofNear => "dof_near_z_mm",
        DofFar => "dof_far_z_mm",
        Dof => "dof_mm",
        PointZ => "point_z_mm",
        CamerasSeeing => "cameras_seeing",
        BaselineAtPoint => "baseline_at_point_mm",
        TransAccuracy => "trans_accuracy_mm",
        LongAccuracy => "long_accuracy_mm",
    }
}

struct Row {
    preset: String,
    design: String,
    nx: usize,
    ny: Option<usize>,
    baseline: ExtReal,
    central: VirtualCamera,
    spread: f64,
    z: f64,
    point: Option<eca_core::field::PointProperties>,
}

fn row(name: &str, distance: f64) -> Result<Row> {
    let loaded = config::load(Some(name), None, &[])?;
    let v = loaded.validate()?;
    let model = v
        .build(eca_core::ElementBudget::DEFAULT)
        .map_err(|e| CliError::input(format!("preset `{name}`: {e}")))?;
    let (design, ny, front) = match &v {
        Validated::MicroLens(c) if c.lattice().is_some() => {
            let (l, t) = c.lattice().expect("checked");
            let front = c
                .main_lens()
                .map_or(0.0, |m| m.position + m.principal_plane_separation);
            (
                format!(
                    "micro-lens, {} lattice, {} lens type(s)",
                    l.kind().as_str(),
                    t.len()
                ),
                None,
                front,
            )
        }
        Validated::MicroLens(c) => {
            let kind = model
                .as_micro_lens()
                .map_or("general path", |e| e.kind().as_str());
            let ny = c.y_camera().map(|y| Eca::new(&y).len());
            let front = c
                .main_lens()
                .map_or(0.0, |m| m.position + m.principal_plane_separation);
            (format!("micro-lens, {kind}"), ny, front)
        }
        Validated::Design(d) => {
            let ny = DesignEca::new_y(d).map(|y| y.cameras().len());
            (
                format!("{}, {}", d.dmu_kind().as_str(), d.pairing().as_str()),
                ny,
                d.exit_z(),
            )
        }
    };
    let cams: Vec<_> = model.cameras().collect();
    let central = *cams
        .get(cams.len() / 2)
        .ok_or_else(|| CliError::input(format!("preset `{name}` has no camera")))?;
    let baseline = if central.centre.plane().is_at_infinity() {
        ExtReal::PosInfinity
    } else {
        let (lo, hi) = cams
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
                let x = c.centre.on_plane();
                (a.min(x), b.max(x))
            });
        ExtReal::Finite(hi - lo)
    };
    let (vlo, vhi) = cams
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(c.view_direction), b.max(c.view_direction))
        });
    let z = front + distance;
    // A two-dimensional lattice has no section field (its point columns are
    // empty).
    let point = match model.as_lattice() {
        Some(_) => None,
        None => {
            Some(super::field_of(&model)?.query(ObjectPoint::Finite { x: 0.0, z }, Quantities::ALL))
        }
    };
    Ok(Row {
        preset: name.to_owned(),
        design,
        nx: cams.len(),
        ny,
        baseline,
        central,
        spread: (vhi - vlo).to_degrees(),
        z,
        point,
    })
}

pub(super) fn run(args: CompareArgs) -> Result<()> {
    let cols = columns::select::<CompareColumn>(args.columns.columns.as_deref(), "compare", &[])?;
    if !(args.distance.is_finite() && args.distance > 0.0) {
        return Err(CliError::input(format!(
            "--distance {}: not allowed; allowed: a finite distance > 0 mm",
            args.distance
        )));
    }
    let names: Vec<String> = match &args.presets {
        Some(list) => list.split(',').map(|s| s.trim().to_owned()).collect(),
        None => config::preset_names()
            .iter()
            .map(|s| (*s).to_owned())
            .collect(),
    };
    let rows: Vec<Row> = names
        .iter()
        .map(|n| row(n, args.distance))
        .collect::<Result<_>>()?;
    let opt = |out: &mut crate::csvout::CsvOut<'_>, v: Option<ExtReal>| match v {
        Some(x) => out.ext(x),
        None => out.empty(),
    };
    write_table(&args.output, |out, _| {
        let names: Vec<&str> = cols.iter().map(|c| c.name()).collect();
        out.header(&names)?;
        for r in &rows {
            let dof = r.central.depth_of_field;
            for &c in &cols {
                match c {
                    CompareColumn::Preset => out.str(&r.preset)?,
                    CompareColumn::Design => out.str(&r.design)?,
                    CompareColumn::CamerasX => out.u64(r.nx as u64)?,
                    CompareColumn::CamerasY => match r.ny {
                        Some(n) => out.u64(n as u64)?,
                        None => out.empty()?,
                    },
                    CompareColumn::Baseline => out.ext(r.baseline)?,
                    CompareColumn::AngleOfView => out.f64(r.central.angle_of_view.to_degrees())?,
                    CompareColumn::ViewSpread => out.f64(r.spread)?,
                    CompareColumn::DofNear => out.ext(dof.near)?,
                    CompareColumn::DofFar => out.ext(dof.far)?,
                    CompareColumn::Dof => out.ext(dof.total)?,
                    CompareColumn::PointZ => out.f64(r.z)?,
                    CompareColumn::CamerasSeeing => match &r.point {
                        Some(p) => out.u64(u64::from(p.cameras_seeing))?,
                        None => out.empty()?,
                    },
                    CompareColumn::BaselineAtPoint => {
                        opt(out, r.point.as_ref().and_then(|p| p.baseline))?
                    }
                    CompareColumn::TransAccuracy => {
                        opt(out, r.point.as_ref().and_then(|p| p.trans_accuracy))?
                    }
                    CompareColumn::LongAccuracy => {
                        opt(out, r.point.as_ref().and_then(|p| p.long_accuracy))?
                    }
                }
            }
            out.end_row()?;
        }
        Ok(())
    })
}
