//! The phase-space panel: the evaluation plane, snapping to P_W and Q_W.

use egui::SliderClamping;

use super::*;

impl ExplorerApp {
    pub(super) fn phase_controls(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Evaluation plane (phase space)")
            .default_open(true)
            .show(ui, |ui| {
                let (pw, qw, extra) = if let Some(g) = self.derived.general() {
                    (
                        g.centre_plane(),
                        g.sensor_plane(),
                        [Some(0.0), Some(g.design.sensor_z())],
                    )
                } else if let Some(model) = self.derived.model() {
                    (
                        model.planes.p_w.z.finite(),
                        model.planes.q_w.z.finite(),
                        [
                            Some(model.front_principal_plane()),
                            Some(-model.spec.mla.sensor_distance),
                        ],
                    )
                } else {
                    return;
                };
                let (p_name, q_name) = if self.derived.general().is_some() {
                    ("DMU image", "pixel image")
                } else {
                    ("P_W", "Q_W")
                };
                let ph = &mut self.state.phase;
                ui.horizontal(|ui| {
                    ui.label("plane");
                    ui.radio_value(&mut ph.plane, PlaneChoice::Pw, p_name);
                    ui.radio_value(&mut ph.plane, PlaneChoice::Qw, q_name);
                    ui.radio_value(&mut ph.plane, PlaneChoice::Custom, "custom");
                });
                // The slider shows the plane in use; moving it snaps to P_W / Q_W.
                let mut z = match ph.plane {
                    PlaneChoice::Pw => pw.unwrap_or(ph.z),
                    PlaneChoice::Qw => qw.unwrap_or(ph.z),
                    PlaneChoice::Custom => ph.z,
                };
                let pts: Vec<f64> = [pw, qw, extra[0], extra[1]]
                    .into_iter()
                    .flatten()
                    .filter(|v| v.is_finite())
                    .collect();
                let lo = pts.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = pts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let pad = (hi - lo).abs().max(1.0) * 0.5;
                let range = (lo - pad)..=(hi + pad);
                let resp = ui.add(
                    egui::Slider::new(&mut z, range)
                        .text("evaluation plane z")
                        .suffix(" mm")
                        .clamping(SliderClamping::Never),
                );
                if resp.changed() {
                    let snap = 0.01 * (hi - lo + 2.0 * pad);
                    ph.plane = snap_plane(z, pw, qw, snap);
                    ph.z = z;
                }
                ui.checkbox(&mut ph.auto_fit, "refit on change");
                if ph.auto_fit && resp.changed() {
                    ph.zoom = 1.0;
                    ph.pan = [0.0, 0.0];
                }
                if ui.small_button("reset zoom").clicked() {
                    ph.zoom = 1.0;
                    ph.pan = [0.0, 0.0];
                }
            });
    }
}

/// The plane choice for a slider value `z`: P_W or Q_W when within `snap`.
pub fn snap_plane(z: f64, pw: Option<f64>, qw: Option<f64>, snap: f64) -> PlaneChoice {
    let near = |p: Option<f64>| p.is_some_and(|p| (z - p).abs() <= snap);
    if near(pw) {
        PlaneChoice::Pw
    } else if near(qw) {
        PlaneChoice::Qw
    } else {
        PlaneChoice::Custom
    }
}
