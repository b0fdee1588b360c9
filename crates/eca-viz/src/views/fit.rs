//! The fit view: measured against fitted properties per main-lens
//! displacement (the paper's Figs. 15 and 16) for a rays CSV, fitted to the
//! current design the way `eca fit` fits a preset — the same library
//! functions (`eca_fit`), run once when a file is loaded or the
//! user presses "fit", and cached here.

use std::path::{Path, PathBuf};

use eca_core::CameraSpec;
use eca_fit::fit::{FitReport, Property};
use eca_fit::plot::{Panel, plot_data};
use eca_fit::{extract, fit, rays};
use egui::Color32;
use egui_plot::{Legend, Line, MarkerShape, Plot, PlotPoints, Points};

use super::camera_color;

/// Samples of each fitted curve across the measured ΔZ range (as `eca fit
/// --plot`).
pub const CURVE_SAMPLES: usize = 200;

/// A successful fit and what the view draws of it.
#[derive(Clone, Debug)]
pub struct FitData {
    /// The fit.
    pub report: FitReport,
    /// Measured and fitted points per property.
    pub panels: Vec<Panel>,
    /// Rays read from the file.
    pub rays: usize,
    /// Main-lens displacements in the file.
    pub displacements: usize,
}

/// The last fit run: its inputs and its result (or why it failed, in one
/// line).
#[derive(Clone, Debug)]
pub struct FitOutcome {
    /// The rays file.
    pub path: PathBuf,
    /// The design the fit started from.
    pub start: CameraSpec,
    /// The fit, or its error.
    pub result: Result<FitData, String>,
}

impl FitOutcome {
    /// The fitted value of `key` (e.g. `main_lens.focal_length`).
    pub fn value(&self, key: &str) -> Option<f64> {
        self.result
            .as_ref()
            .ok()
            .and_then(|d| d.report.get(key))
            .map(|e| e.value)
    }
}

/// Reads `path`, extracts the properties (no sub-views excluded) and fits
/// the main lens of `start` to them, as `eca fit --rays` does.
pub fn run(start: &CameraSpec, path: &Path) -> FitOutcome {
    let result = (|| -> Result<FitData, String> {
        let rays = rays::read_file(path).map_err(|e| e.message().to_owned())?;
        let props = extract::extract(&rays, extract::ExtractOptions::default())
            .map_err(|e| format!("{}: {}", path.display(), e.message()))?;
        let report = fit::fit(start, &props).map_err(|e| e.message().to_owned())?;
        let panels = plot_data(&report, CURVE_SAMPLES);
        Ok(FitData {
            report,
            panels,
            rays: rays.len(),
            displacements: props.displacements.len(),
        })
    })();
    FitOutcome {
        path: path.to_path_buf(),
        start: start.clone(),
        result: result.map_err(|e| e.lines().next().unwrap_or("").to_owned()),
    }
}

/// The lines `eca fit` prints for the fitted parameters:
/// `key = value # ± u mm (standard uncertainty)`.
pub fn estimate_lines(report: &FitReport) -> Vec<String> {
    report
        .estimates
        .iter()
        .map(|e| {
            let v = if e.value == 0.0 { 0.0 } else { e.value };
            format!(
                "{} = {} # ± {:.3e} mm (standard uncertainty)",
                e.key,
                eca_core::spec::Num(v),
                e.uncertainty
            )
        })
        .collect()
}

/// The egui id of the plot of `property`, for tests.
pub fn plot_id(property: Property) -> egui::Id {
    egui::Id::unique(("eca-viz fit plot", property.name()))
}

fn series_name(subview: Option<u32>) -> String {
    match subview {
        Some(s) => format!("sub-view {s}"),
        None => "best focus".into(),
    }
}

fn series_color(subview: Option<u32>) -> Color32 {
    subview.map_or(Color32::from_rgb(40, 40, 40), camera_color)
}

/// Draws the fit view: the fitted values, then the four panels in a 2 × 2
/// grid. `current` is the design now shown, to say when it differs from
/// the one fitted.
pub fn ui(ui: &mut egui::Ui, outcome: Option<&FitOutcome>, current: &CameraSpec) {
    let Some(o) = outcome else {
        ui.label(
            "No fit yet: enter a rays CSV (columns of `eca simulate-rays`) under \
             \"Fit to ray data\" and press fit, or drop a .csv file on the window.",
        );
        return;
    };
    let data = match &o.result {
        Ok(d) => d,
        Err(e) => {
            ui.colored_label(Color32::from_rgb(200, 30, 30), format!("cannot fit: {e}"));
            return;
        }
    };
    ui.label(format!(
        "{}: {} rays, {} displacements; residual variance s² = {:.4} ({} degrees of freedom)",
        o.path.display(),
        data.rays,
        data.displacements,
        data.report.residual_variance,
        data.report.degrees_of_freedom
    ));
    if o.start != *current {
        ui.label(
            egui::RichText::new("the design changed since this fit: press fit to refit")
                .small()
                .color(Color32::from_rgb(180, 100, 0)),
        );
    }
    for line in estimate_lines(&data.report) {
        ui.label(egui::RichText::new(line).monospace());
    }
    let avail = ui.available_size();
    let sp = ui.spacing().item_spacing;
    let w = ((avail.x - 3.0 * sp.x) / 2.0).max(120.0);
    let h = ((avail.y - 2.0 * 22.0 - 3.0 * sp.y) / 2.0).max(80.0);
    for row in data.panels.chunks(2) {
        ui.horizontal(|ui| {
            for panel in row {
                ui.vertical(|ui| {
                    ui.set_max_width(w);
                    ui.add(egui::Label::new(panel.label).truncate());
                    panel_plot(ui, panel, w, h);
                });
            }
        });
    }
}

fn panel_plot(ui: &mut egui::Ui, panel: &Panel, w: f32, h: f32) {
    let legend = Legend::default()
        .position(egui_plot::Corner::RightTop)
        .text_style(egui::TextStyle::Small)
        .background_alpha(0.55);
    Plot::new(panel.property.name())
        .id(plot_id(panel.property))
        .allow_scroll(false)
        .show_background(false)
        .width(w)
        .height(h)
        .legend(legend)
        .x_axis_label("main-lens displacement ΔZ (mm)")
        .show(ui, |p| {
            for s in &panel.series {
                let name = series_name(s.subview);
                let color = series_color(s.subview);
                p.line(
                    Line::new(name.clone(), PlotPoints::new(s.fitted.clone()))
                        .color(color)
                        .width(1.5),
                );
                p.points(
                    Points::new(name, PlotPoints::new(s.measured.clone()))
                        .color(color)
                        .shape(MarkerShape::Square)
                        .filled(true)
                        .radius(3.0),
                );
            }
        });
}
