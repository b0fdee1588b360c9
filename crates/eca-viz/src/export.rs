//! Export of the current view: its data as CSV (one value per cell, units in
//! the header, `inf` for infinities, empty for undefined), and its pixels as
//! PNG.

use std::fmt::Write as _;
use std::path::Path;

use crate::app::ExplorerApp;
use crate::state::View;

/// A number for CSV, in the command line's format (`eca_io::csv`): the
/// shortest round trip, `inf`/`-inf`, and an empty cell for NaN (which the
/// core never produces).
pub fn num(v: f64) -> String {
    eca_io::csv::format_f64(v).unwrap_or_default()
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

/// The per-camera table of the layout view: the columns and number format
/// of `eca cameras` (the same writer, `eca_io::tables`).
pub fn cameras_csv(app: &ExplorerApp) -> Result<String, String> {
    use eca_io::columns::Column;
    if app.model().is_none() && app.general().is_none() {
        return Err("no valid design".into());
    }
    let n = app.camera_count().min(crate::model::MAX_CACHED_CAMERAS);
    let mut bytes = Vec::new();
    {
        let mut out = eca_io::csv::CsvOut::new(Box::new(&mut bytes));
        eca_io::tables::write_cameras(
            &mut out,
            eca_io::tables::CameraColumn::ALL,
            (0..n).filter_map(|i| app.camera(i)),
        )
        .and_then(|()| out.finish())
        .map_err(|e| e.message().to_owned())?;
    }
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// The cameras of a two-dimensional ECA, with the columns of `eca cameras`
/// (at most [`crate::model::MAX_CACHED_CAMERAS`]).
pub fn lattice_cameras_csv(l: &eca_core::lattice_eca::LatticeEca) -> Result<String, String> {
    use eca_io::columns::Column;
    use eca_io::tables::LatticeColumn;
    let mut bytes = Vec::new();
    {
        let mut out = eca_io::csv::CsvOut::new(Box::new(&mut bytes));
        eca_io::tables::write_lattice_cameras(
            &mut out,
            LatticeColumn::ALL,
            l.cameras().take(crate::model::MAX_CACHED_CAMERAS),
        )
        .and_then(|()| out.finish())
        .map_err(|e| e.message().to_owned())?;
    }
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// The phase-space cells at the current evaluation plane.
pub fn cells_csv(app: &ExplorerApp) -> Result<String, String> {
    let ((_, zbits), cells) = app
        .derived
        .cells
        .as_ref()
        .ok_or("no phase space computed")?;
    let mut s = format!(
        "# evaluation plane z = {} mm{}\ncamera,element,u0_mm,s0,u1_mm,s1,u2_mm,s2,u3_mm,s3\n",
        num(f64::from_bits(*zbits)),
        if cells.per_camera {
            " (one outline per camera)"
        } else {
            ""
        }
    );
    for c in &cells.cells {
        let _ = write!(s, "{},{}", c.camera, c.element);
        for (u, v) in c.corners {
            let _ = write!(s, ",{},{}", num(u), num(v));
        }
        s.push('\n');
    }
    Ok(s)
}

/// The on-axis table of the plots view.
pub fn axis_csv(app: &ExplorerApp) -> Result<String, String> {
    let (_, a) = app.derived.axis.as_ref().ok_or("no axis curves computed")?;
    let mut s = String::from(
        "z_mm,cameras_seeing,baseline_mm,baseline_theory_mm,trans_accuracy_mm,\
         trans_accuracy_theory_mm,long_accuracy_mm,long_accuracy_theory_mm\n",
    );
    for k in 0..a.baseline.len() {
        let z = a.baseline[k].0;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            num(z),
            a.seeing.get(k).map_or(0, |v| v.1),
            opt(a.baseline[k].1),
            opt(a.baseline_theory.get(k).and_then(|v| v.1)),
            opt(a.trans.get(k).and_then(|v| v.1)),
            opt(a.trans_theory.get(k).and_then(|v| v.1)),
            opt(a.long.get(k).and_then(|v| v.1)),
            opt(a.long_theory.get(k).and_then(|v| v.1)),
        );
    }
    Ok(s)
}

/// The main-lens sweep of the plots view (one row per position and camera).
pub fn sweep_csv(app: &ExplorerApp) -> Result<String, String> {
    let (_, w) = app.derived.sweep.as_ref().ok_or("no sweep computed")?;
    let mut s = String::from(
        "main_lens_position_mm,camera,view_direction_deg,angle_of_view_deg,\
         dof_near_from_sensor_mm,dof_far_from_sensor_mm\n",
    );
    for (j, &cam) in w.cameras.iter().enumerate() {
        for (k, &(h, vd)) in w.view_direction[j].iter().enumerate() {
            let aov = w.angle_of_view[j].get(k).and_then(|v| v.1);
            let near = w.dof_near.get(k).and_then(|v| v.1);
            let far = w.dof_far.get(k).and_then(|v| v.1);
            let _ = writeln!(
                s,
                "{},{cam},{},{},{},{}",
                num(h),
                opt(vd),
                opt(aov),
                opt(near),
                opt(far)
            );
        }
    }
    Ok(s)
}

/// The fit view's data: measured and fitted value of each property per
/// displacement and sub-view (output units: mm, degrees).
fn fit_csv(app: &ExplorerApp) -> Result<String, String> {
    let data = match app.fit.as_ref().map(|f| &f.result) {
        Some(Ok(d)) => d,
        Some(Err(e)) => return Err(format!("no fit to export: {e}")),
        None => return Err("no fit to export: load a rays file first".into()),
    };
    let mut s = String::from("property,subview,dz_mm,measured,fitted\n");
    for d in &data.report.data {
        let sc = d.property.output_scale();
        let sub = d.subview.map(|v| v.to_string()).unwrap_or_default();
        let _ = writeln!(
            s,
            "{},{sub},{},{},{}",
            d.property.name(),
            num(d.dz),
            num(d.measured * sc),
            num(d.fitted * sc)
        );
    }
    Ok(s)
}

/// Writes the current view's data; returns the files written.
pub fn write_view_csv(app: &ExplorerApp, stem: &str) -> Result<Vec<String>, String> {
    let mut files = Vec::new();
    let mut write = |path: String, text: String| -> Result<(), String> {
        std::fs::write(&path, text).map_err(|e| format!("{path}: {e}"))?;
        files.push(path);
        Ok(())
    };
    match app.state.view {
        View::Layout => write(format!("{stem}.csv"), cameras_csv(app)?)?,
        View::PhaseSpace => write(format!("{stem}.csv"), cells_csv(app)?)?,
        View::Plots => {
            write(format!("{stem}.csv"), axis_csv(app)?)?;
            // A general design has no main-lens sweep.
            if app.general().is_none() {
                write(format!("{stem}-sweep.csv"), sweep_csv(app)?)?;
            }
        }
        View::Fit => write(format!("{stem}.csv"), fit_csv(app)?)?,
        View::Lattice | View::Space => match app.model().and_then(|m| m.lattice.as_deref()) {
            Some(l) => write(format!("{stem}.csv"), lattice_cameras_csv(l)?)?,
            None => write(format!("{stem}.csv"), cameras_csv(app)?)?,
        },
    }
    Ok(files)
}

/// Saves `img` (a window screenshot) as PNG, cropped to `rect` (points)
/// when given.
pub fn save_color_image(
    img: &egui::ColorImage,
    rect: Option<egui::Rect>,
    path: &Path,
) -> Result<(), String> {
    let [w, h] = img.size;
    let mut rgba = Vec::with_capacity(w * h * 4);
    for p in &img.pixels {
        rgba.extend_from_slice(&p.to_array());
    }
    let full = image::RgbaImage::from_raw(w as u32, h as u32, rgba).ok_or("bad screenshot size")?;
    let out = match rect {
        Some(r) => {
            // The screenshot is in physical pixels; estimate the scale from
            // the image and the rect's coordinate space.
            let (x, y) = (r.left().max(0.0) as u32, r.top().max(0.0) as u32);
            let cw = (r.width().max(1.0) as u32).min((w as u32).saturating_sub(x));
            let ch = (r.height().max(1.0) as u32).min((h as u32).saturating_sub(y));
            image::imageops::crop_imm(&full, x, y, cw.max(1), ch.max(1)).to_image()
        }
        None => full,
    };
    out.save(path).map_err(|e| e.to_string())
}
