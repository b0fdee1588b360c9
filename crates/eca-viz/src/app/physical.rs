//! The physical camera array panel: the ECA's cameras as real cameras of a given focal length.

use egui::RichText;

use super::*;

impl ExplorerApp {
    /// The physical camera array (paper Sec. VII-A): for a chosen focal
    /// length, the sensor distance and pixel pitch of the physical camera
    /// equivalent to the selected virtual camera (or to a sample of all).
    pub(super) fn physical_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Physical camera array")
            .default_open(false)
            .show(ui, |ui| {
                ui.label(
                    RichText::new(
                        "each virtual camera as a real camera of this focal length \
                         (paper Sec. VII-A)",
                    )
                    .small(),
                );
                ui.add(
                    egui::DragValue::new(&mut self.state.physical_focal_length)
                        .prefix("focal length ")
                        .suffix(" mm")
                        .speed(0.5),
                );
                let f = self.state.physical_focal_length;
                let n = self.camera_count();
                let rows: Vec<usize> = match self.state.selected_camera {
                    Some(i) if (i as usize) < n => vec![i as usize],
                    _ => sample_indices(n, 16, None),
                };
                if self.state.selected_camera.is_none() && n > rows.len() {
                    ui.label(
                        RichText::new(format!(
                            "{} of {n} cameras; select one in the layout",
                            rows.len()
                        ))
                        .small(),
                    );
                }
                egui::Grid::new("physical-cameras")
                    .striped(true)
                    .show(ui, |ui| {
                        ui.label("camera");
                        ui.label("sensor distance");
                        ui.label("pixel pitch");
                        ui.label("f-number");
                        ui.end_row();
                        for i in rows {
                            let Some(c) = self.camera(i) else { continue };
                            ui.label(format!("{i}"));
                            let (d, p, n) = physical_text(&c, f);
                            ui.label(d);
                            ui.label(p);
                            ui.label(n);
                            ui.end_row();
                        }
                    });
            });
    }
}

/// The physical camera of focal length `f` equivalent to `c`, as three
/// texts: sensor distance, pixel pitch, f-number ("at infinity" and "not
/// realisable" said as such).
pub fn physical_text(c: &eca_core::VirtualCamera, f: f64) -> (String, String, String) {
    let ext = |v: eca_core::ExtReal| match v {
        eca_core::ExtReal::Finite(x) => views::fmt_len(x),
        _ => "at infinity".into(),
    };
    match c.physical(f) {
        None => (
            "none: centre at infinity or bad focal length".into(),
            String::new(),
            String::new(),
        ),
        Some(p) => {
            let mut d = ext(p.sensor_distance);
            if !p.realisable {
                d = format!("{d} (not realisable)");
            }
            (d, ext(p.pixel_pitch), views::fmt_num(p.f_number))
        }
    }
}
