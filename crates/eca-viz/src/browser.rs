//! A small file browser inside the explorer (no native dialog: that would
//! need a desktop portal or a GUI toolkit the explorer does not otherwise
//! use): it lists the folders and the `.toml` / `.json` files (or, for the
//! fit, the `.csv` rays files) of one folder; clicking a folder opens it,
//! clicking a file picks it.

use std::path::{Path, PathBuf};

/// One row of the listing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// File or folder name.
    pub name: String,
    /// Whether it is a folder.
    pub is_dir: bool,
}

/// What the user did in the browser this frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Action {
    /// Nothing yet.
    None,
    /// A config file was picked.
    Pick(PathBuf),
    /// The browser was closed.
    Close,
}

/// What the browser looks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Kind {
    /// Config files (`.toml`, `.json`).
    #[default]
    Config,
    /// Rays files (`.csv`).
    Rays,
}

impl Kind {
    /// Whether `name` is a file of this kind.
    pub fn accepts(self, name: &str) -> bool {
        match self {
            Kind::Config => is_config(name),
            Kind::Rays => is_rays(name),
        }
    }

    fn title(self) -> &'static str {
        match self {
            Kind::Config => "Open a config",
            Kind::Rays => "Open a rays file",
        }
    }

    fn what(self) -> &'static str {
        match self {
            Kind::Config => ".toml / .json",
            Kind::Rays => ".csv",
        }
    }
}

/// The browser's folder and its listing.
#[derive(Clone, Debug)]
pub struct FileBrowser {
    /// What it lists and picks.
    pub kind: Kind,
    /// The folder shown.
    pub dir: PathBuf,
    /// Its folders, then its config files, each sorted by name.
    pub entries: Vec<Entry>,
    /// Why the folder could not be read, if it could not.
    pub error: Option<String>,
}

/// Whether `name` looks like a config file the explorer loads.
pub fn is_config(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    n.ends_with(".toml") || n.ends_with(".json")
}

/// Whether `name` looks like a rays file (CSV).
pub fn is_rays(name: &str) -> bool {
    name.to_ascii_lowercase().ends_with(".csv")
}

impl FileBrowser {
    /// A browser on the folder of `path` (the folder itself when `path` is
    /// one; the current folder when `path` is empty or has no folder).
    pub fn open(path: &Path) -> FileBrowser {
        FileBrowser::open_for(path, Kind::Config)
    }

    /// A browser for files of `kind`, on the folder of `path` (as
    /// [`FileBrowser::open`]).
    pub fn open_for(path: &Path, kind: Kind) -> FileBrowser {
        let dir = if path.is_dir() {
            path.to_path_buf()
        } else {
            path.parent()
                .filter(|p| !p.as_os_str().is_empty() && p.is_dir())
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
        };
        let mut b = FileBrowser {
            kind,
            dir: std::fs::canonicalize(&dir).unwrap_or(dir),
            entries: Vec::new(),
            error: None,
        };
        b.refresh();
        b
    }

    /// Reads the folder again.
    pub fn refresh(&mut self) {
        self.entries.clear();
        self.error = None;
        let rd = match std::fs::read_dir(&self.dir) {
            Ok(rd) => rd,
            Err(e) => {
                self.error = Some(format!("cannot read {}: {e}", self.dir.display()));
                return;
            }
        };
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                continue;
            }
            let is_dir = e.path().is_dir();
            if is_dir || self.kind.accepts(&name) {
                self.entries.push(Entry { name, is_dir });
            }
        }
        self.entries
            .sort_by(|a, b| b.is_dir.cmp(&a.is_dir).then_with(|| a.name.cmp(&b.name)));
    }

    /// Opens `dir` (a sub-folder or the parent).
    fn enter(&mut self, dir: PathBuf) {
        self.dir = dir;
        self.refresh();
    }

    /// Draws the browser as a window; returns what the user did.
    pub fn show(&mut self, ctx: &egui::Context) -> Action {
        let mut open = true;
        let mut action = Action::None;
        let mut go: Option<PathBuf> = None;
        egui::Window::new(self.kind.title())
            .open(&mut open)
            .default_size([360.0, 320.0])
            .collapsible(false)
            .show(ctx, |ui| {
                ui.label(egui::RichText::new(self.dir.display().to_string()).monospace());
                ui.horizontal(|ui| {
                    if let Some(parent) = self.dir.parent()
                        && ui.button("up one folder").clicked()
                    {
                        go = Some(parent.to_path_buf());
                    }
                    if ui.button("refresh").clicked() {
                        go = Some(self.dir.clone());
                    }
                });
                ui.separator();
                if let Some(e) = &self.error {
                    ui.colored_label(egui::Color32::from_rgb(200, 30, 30), e);
                }
                egui::ScrollArea::vertical().show(ui, |ui| {
                    if self.entries.is_empty() && self.error.is_none() {
                        ui.label(format!("no folders or {} files here", self.kind.what()));
                    }
                    for e in &self.entries {
                        let label = if e.is_dir {
                            format!("{}/", e.name)
                        } else {
                            e.name.clone()
                        };
                        if ui.selectable_label(false, label).clicked() {
                            let p = self.dir.join(&e.name);
                            if e.is_dir {
                                go = Some(p);
                            } else {
                                action = Action::Pick(p);
                            }
                        }
                    }
                });
            });
        if let Some(d) = go {
            self.enter(d);
        }
        if !open {
            action = Action::Close;
        }
        action
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_folders_then_configs() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        for f in ["b.toml", "a.JSON", "notes.txt", ".hidden.toml"] {
            std::fs::write(dir.path().join(f), "").unwrap();
        }
        let b = FileBrowser::open(&dir.path().join("missing.toml"));
        let names: Vec<&str> = b.entries.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["sub", "a.JSON", "b.toml"]);
        assert!(b.entries[0].is_dir);
        let gone = FileBrowser::open(Path::new("/nonexistent/dir/x.toml"));
        assert!(gone.error.is_none(), "falls back to the current folder");
        let mut bad = FileBrowser::open(dir.path());
        bad.enter(dir.path().join("nope"));
        assert!(bad.error.is_some());
    }
}
