//! The side panel: presets, the panels in order, warnings.

use egui::{Color32, RichText};

use super::*;

impl ExplorerApp {
    pub(super) fn controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("ECA explorer");
        ui.spacing_mut().slider_width = 130.0;
        // Preset picker.
        let current = if self.state.preset.is_empty() {
            "(custom)".to_owned()
        } else {
            self.state.preset.clone()
        };
        let mut pick = None;
        egui::ComboBox::from_label("preset")
            .selected_text(current)
            .show_ui(ui, |ui| {
                for name in eca_io::config::preset_names() {
                    if ui
                        .selectable_label(self.state.preset == name, name)
                        .clicked()
                    {
                        pick = Some(name);
                    }
                }
            });
        if let Some(name) = pick {
            self.load_preset(name);
        }
        if !self.state.description_text().is_empty() {
            ui.label(RichText::new(self.state.description_text()).small());
        }
        if self.state.is_design() {
            self.design_parameters(ui);
        } else {
            self.parameters(ui);
            self.animation_controls(ui);
        }
        self.phase_controls(ui);
        self.physical_controls(ui);
        egui::CollapsingHeader::new("Plots")
            .default_open(false)
            .show(ui, |ui| {
                let p = &mut self.state.plots;
                ui.add(
                    egui::DragValue::new(&mut p.axis_from)
                        .prefix("axis from ")
                        .suffix(" mm"),
                );
                ui.add(
                    egui::DragValue::new(&mut p.axis_to)
                        .prefix("axis to ")
                        .suffix(" mm"),
                );
                ui.label(RichText::new("(from the main lens' front principal plane)").small());
                ui.add(egui::Slider::new(&mut p.axis_samples, 20..=4000).text("axis samples"));
                ui.add(egui::Slider::new(&mut p.sweep_samples, 20..=2000).text("sweep samples"));
                ui.add(egui::Slider::new(&mut p.max_curves, 2..=300).text("camera curves"));
            });
        self.files(ui);
        if !self.state.is_design() {
            self.fit_controls(ui);
        }
        ui.separator();
        if let Some(e) = &self.derived.error {
            ui.colored_label(Color32::from_rgb(200, 30, 30), format!("invalid: {e}"));
        }
        if let Some((ok, msg)) = &self.status {
            let c = if *ok {
                Color32::from_rgb(30, 130, 30)
            } else {
                Color32::from_rgb(200, 30, 30)
            };
            ui.colored_label(c, msg);
        }
    }
}

pub(super) fn plane_text(p: eca_core::eca::PlaneInfo) -> String {
    match p.z {
        eca_core::PlaneZ::Finite(z) => format!("{} ({})", views::fmt_len(z), p.class_str()),
        eca_core::PlaneZ::Infinity => "at ∞".into(),
    }
}
