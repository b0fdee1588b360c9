//! The main-lens animation panel.

use egui::SliderClamping;

use super::*;

impl ExplorerApp {
    pub(super) fn animation_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Main-lens animation")
            .default_open(true)
            .show(ui, |ui| {
                let has_lens = self.state.spec.main_lens.is_some();
                let a = &mut self.state.animation;
                ui.horizontal(|ui| {
                    let label = if a.playing { "pause" } else { "play" };
                    if ui.add_enabled(has_lens, egui::Button::new(label)).clicked() {
                        a.playing = !a.playing;
                    }
                    egui::ComboBox::from_label("at the ends")
                        .selected_text(a.mode.label())
                        .show_ui(ui, |ui| {
                            for m in LoopMode::ALL {
                                ui.selectable_value(&mut a.mode, m, m.label());
                            }
                        });
                });
                let f = a.to.abs().max(a.from.abs()).max(1.0);
                ui.add(
                    egui::Slider::new(&mut a.speed, 0.0..=f)
                        .text("speed")
                        .suffix(" mm/s")
                        .clamping(SliderClamping::Never),
                );
                ui.horizontal(|ui| {
                    ui.add(
                        egui::DragValue::new(&mut a.from)
                            .prefix("from ")
                            .suffix(" mm")
                            .speed(0.5),
                    );
                    ui.add(
                        egui::DragValue::new(&mut a.to)
                            .prefix("to ")
                            .suffix(" mm")
                            .speed(0.5),
                    );
                });
            });
    }
}
