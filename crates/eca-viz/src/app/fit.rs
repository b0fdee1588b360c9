//! The fit panel (paper Sec. VI): a rays file and the fitted main lens.

use std::path::PathBuf;

use egui::RichText;

use super::*;

impl ExplorerApp {
    pub(super) fn fit_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Fit to ray data")
            .default_open(true)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    let l = ui.label("rays");
                    ui.text_edit_singleline(&mut self.state.rays_path)
                        .labelled_by(l.id);
                });
                ui.horizontal(|ui| {
                    if ui.button("browse rays…").clicked() {
                        let p = PathBuf::from(self.state.rays_path.clone());
                        self.browser = Some(crate::browser::FileBrowser::open_for(
                            &p,
                            crate::browser::Kind::Rays,
                        ));
                    }
                    if ui.button("run fit").clicked() {
                        let p = PathBuf::from(self.state.rays_path.clone());
                        self.load_rays(&p);
                    }
                });
                ui.label(
                    RichText::new(
                        "fits the main lens of this (afocal) design to a rays CSV, \
                         as `eca fit`; or drop a .csv file on the window",
                    )
                    .small(),
                );
            });
    }
}
