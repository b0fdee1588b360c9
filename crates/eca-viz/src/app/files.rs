//! File I/O: presets, config and rays files, saving, CSV and PNG export, the in-app browser.

use std::path::{Path, PathBuf};

use egui::RichText;

use super::*;

impl ExplorerApp {
    /// Loads a preset by name (resetting the view settings).
    pub fn load_preset(&mut self, name: &str) {
        match eca_io::config::load_preset(name) {
            Ok((d, _)) => {
                self.set_description(d, name);
                self.status = Some((true, format!("loaded preset {name}")));
            }
            Err(e) => self.status = Some((false, e.message().to_owned())),
        }
    }

    /// Loads a TOML or JSON config file.
    pub fn load_file(&mut self, path: &Path) {
        match eca_io::config::load_file(path) {
            Ok((d, _)) => {
                self.set_description(d, "");
                self.state.config_path = path.display().to_string();
                self.status = Some((true, format!("loaded {}", path.display())));
            }
            Err(e) => self.status = Some((false, e.message().to_owned())),
        }
    }

    /// Reads a rays CSV and fits the current design's main lens to it (as
    /// `eca fit`), then shows the fit view. The result, or its error, is
    /// kept until the next fit.
    pub fn load_rays(&mut self, path: &Path) {
        self.state.rays_path = path.display().to_string();
        if self.state.is_design() {
            self.status = Some((
                false,
                "the fit to ray data is for micro-lens cameras, not general designs".into(),
            ));
            self.fit = None;
            self.state.view = View::Fit;
            return;
        }
        let outcome = views::fit::run(&self.state.spec, path);
        self.status = Some(match &outcome.result {
            Ok(_) => (true, format!("fitted {}", path.display())),
            Err(_) => (false, "the fit failed (see the Fit view)".into()),
        });
        self.fit = Some(outcome);
        self.state.view = View::Fit;
    }

    /// Saves the current design as TOML (or JSON for a `.json` path),
    /// through a temporary file so that no partial file is left behind.
    pub fn save_file(&mut self, path: &Path) {
        let json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let text = match (&self.state.design, json) {
            (Some(d), true) => serde_json::to_string_pretty(d).map_err(|e| e.to_string()),
            (Some(d), false) => toml::to_string(d).map_err(|e| e.to_string()),
            (None, true) => {
                serde_json::to_string_pretty(&self.state.spec).map_err(|e| e.to_string())
            }
            (None, false) => toml::to_string(&self.state.spec).map_err(|e| e.to_string()),
        };
        let result = text.and_then(|t| write_atomic(path, t.as_bytes()));
        self.status = Some(match result {
            Ok(()) => (true, format!("saved {}", path.display())),
            Err(e) => (false, format!("cannot save {}: {e}", path.display())),
        });
    }

    /// Writes the data of the current view as CSV to `stem.csv` (the plots
    /// also write `stem-sweep.csv`).
    pub fn export_csv(&mut self, stem: &str) {
        let result = crate::export::write_view_csv(self, stem);
        self.status = Some(match result {
            Ok(files) => (true, format!("wrote {}", files.join(", "))),
            Err(e) => (false, format!("CSV export failed: {e}")),
        });
    }

    pub(super) fn files(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Files")
            .default_open(true)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    let l = ui.label("config");
                    ui.text_edit_singleline(&mut self.state.config_path)
                        .labelled_by(l.id);
                });
                ui.horizontal(|ui| {
                    if ui.button("browse…").clicked() {
                        let p = PathBuf::from(self.state.config_path.clone());
                        self.browser = Some(crate::browser::FileBrowser::open(&p));
                    }
                    if ui.button("load").clicked() {
                        let p = PathBuf::from(self.state.config_path.clone());
                        self.load_file(&p);
                    }
                    if ui.button("save").clicked() {
                        let p = PathBuf::from(self.state.config_path.clone());
                        self.save_file(&p);
                    }
                });
                ui.label(RichText::new("or drop a .toml / .json file on the window").small());
                ui.horizontal(|ui| {
                    let l = ui.label("export");
                    ui.text_edit_singleline(&mut self.state.export_path)
                        .labelled_by(l.id);
                });
                ui.horizontal(|ui| {
                    if ui.button("export PNG").clicked() {
                        self.export_png(ui.ctx());
                    }
                    if ui.button("export CSV").clicked() {
                        let stem = self.state.export_path.clone();
                        self.export_csv(&stem);
                    }
                });
            });
    }

    /// The file browser's window: a picked file is loaded (and its path put
    /// in the path field, for a later save); a picked rays file is fitted.
    pub(super) fn browser_window(&mut self, ctx: &egui::Context) {
        let Some(b) = self.browser.as_mut() else {
            return;
        };
        match b.show(ctx) {
            crate::browser::Action::None => {}
            crate::browser::Action::Close => self.browser = None,
            crate::browser::Action::Pick(p) => {
                let kind = b.kind;
                self.browser = None;
                match kind {
                    crate::browser::Kind::Config => self.load_file(&p),
                    crate::browser::Kind::Rays => self.load_rays(&p),
                }
            }
        }
    }

    /// Asks the integration for a screenshot and saves the view's part of
    /// it as `stem.png` when it arrives.
    pub fn export_png(&mut self, ctx: &egui::Context) {
        let path = PathBuf::from(format!("{}.png", self.state.export_path));
        let ppp = ctx.pixels_per_point();
        let rect = self.view_rect.map(|r| r * ppp);
        let pending = self.pending.clone();
        ctx.request_screenshot(move |img| {
            let msg = crate::export::save_color_image(&img, rect, &path)
                .map(|()| (true, format!("wrote {}", path.display())))
                .unwrap_or_else(|e| (false, format!("PNG export failed: {e}")));
            if let Ok(mut p) = pending.lock() {
                p.push(msg);
            }
        });
        self.status = Some((true, "taking a screenshot…".into()));
    }
}

pub(super) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| e.to_string())?;
    std::io::Write::write_all(&mut tmp, bytes).map_err(|e| e.to_string())?;
    tmp.persist(path).map_err(|e| e.to_string())?;
    Ok(())
}
