//! The parameter panels: every value of a micro-lens camera or a general design, as sliders with numeric fields.

use eca_core::spec::{AfocalCentre, MainLensSpec};
use egui::{RichText, SliderClamping};

use super::*;

impl ExplorerApp {
    /// The parameters of a general design: sensor distance, each relay and
    /// main optic (focal length, position, diameter), the DMU's pitch,
    /// aperture, focal length and shift, and the ECA rule; slider ranges
    /// are centred on the loaded design.
    pub(super) fn design_parameters(&mut self, ui: &mut egui::Ui) {
        let Some(r) = self
            .reference_design
            .clone()
            .or_else(|| self.state.design.clone())
        else {
            return;
        };
        let Some(d) = self.state.design.as_mut() else {
            return;
        };
        egui::CollapsingHeader::new("Design")
            .default_open(true)
            .show(ui, |ui| {
                ui.label(format!(
                    "sensor: {} pixels of {}",
                    d.sensor.pixels,
                    views::fmt_len(d.sensor.pixel_pitch)
                ));
                length(
                    ui,
                    "sensor distance",
                    &mut d.sensor.distance,
                    r.sensor.distance,
                );
                for (list, optics, refs) in [
                    ("relay", &mut d.relay, &r.relay),
                    ("main", &mut d.main, &r.main),
                ] {
                    for (i, o) in optics.iter_mut().enumerate() {
                        let name = if o.name.is_empty() {
                            format!("{list} {i}")
                        } else {
                            o.name.clone()
                        };
                        let ro = refs.get(i).cloned().unwrap_or_else(|| o.clone());
                        let f = ro.focal_length.abs().max(1e-9);
                        let fr = if ro.focal_length < 0.0 {
                            (-3.0 * f)..=(-f / 3.0)
                        } else {
                            (f / 3.0)..=(3.0 * f)
                        };
                        signed(ui, &format!("{name} f"), &mut o.focal_length, fr);
                        let span = ro.position.abs().max(f).max(1.0);
                        signed(
                            ui,
                            &format!("{name} z"),
                            &mut o.position,
                            (ro.position - span)..=(ro.position + span),
                        );
                        if let (Some(dia), Some(rd)) = (o.diameter.as_mut(), ro.diameter) {
                            length(ui, &format!("{name} diameter"), dia, rd);
                        }
                    }
                }
                let m = &mut d.dmu;
                let rm = &r.dmu;
                let mut t = format!("DMU: {}", m.kind.as_str());
                if let Some(n) = m.count {
                    t.push_str(&format!(", {n} elements"));
                }
                if !m.centres.is_empty() {
                    t.push_str(&format!(", {} apertures", m.centres.len()));
                }
                ui.label(t);
                if let (Some(p), Some(rp)) = (m.pitch.as_mut(), rm.pitch) {
                    length(ui, "DMU pitch", p, rp);
                }
                if let (Some(a), Some(ra)) = (m.aperture.as_mut(), rm.aperture) {
                    length(ui, "DMU aperture", a, ra);
                }
                if let (Some(f), Some(rf)) = (m.focal_length.as_mut(), rm.focal_length) {
                    let fa = rf.abs().max(1e-9);
                    let range = if rf < 0.0 {
                        (-3.0 * fa)..=(-fa / 3.0)
                    } else {
                        (fa / 3.0)..=(3.0 * fa)
                    };
                    signed(ui, "DMU f", f, range);
                }
                let span = rm.pitch.or(rm.aperture).unwrap_or(1.0).abs().max(1e-9);
                signed(ui, "DMU shift", &mut m.shift, -span..=span);
                pairing_controls(ui, &mut d.eca.pairing, &mut d.eca.vignetting);
                if !d.source.is_empty() {
                    ui.label(RichText::new(format!("source: {}", d.source)).small());
                }
            });
    }

    pub(super) fn parameters(&mut self, ui: &mut egui::Ui) {
        let r = self.reference.clone();
        let show_rays = &mut self.state.layout.show_real_rays;
        let s = &mut self.state.spec;
        egui::CollapsingHeader::new("Sensor")
            .default_open(true)
            .show(ui, |ui| {
                length(
                    ui,
                    "pixel pitch d_s",
                    &mut s.sensor.pixel_pitch,
                    r.sensor.pixel_pitch,
                );
                count(ui, "pixels n_s", &mut s.sensor.pixels, r.sensor.pixels);
            });
        egui::CollapsingHeader::new("Micro-lens array")
            .default_open(true)
            .show(ui, |ui| {
                length(ui, "lens pitch d_p", &mut s.mla.pitch, r.mla.pitch);
                length(
                    ui,
                    "focal length f_p",
                    &mut s.mla.focal_length,
                    r.mla.focal_length,
                );
                count(ui, "lenses n_p", &mut s.mla.lenses, r.mla.lenses);
                length(
                    ui,
                    "sensor distance b",
                    &mut s.mla.sensor_distance,
                    r.mla.sensor_distance,
                );
                let span = 5.0 * r.mla.pitch.abs().max(1e-9);
                signed(ui, "shift t_p", &mut s.mla.shift, -span..=span);
                ui.horizontal(|ui| {
                    ui.label("afocal ECA:");
                    ui.radio_value(&mut s.eca.afocal_centre, AfocalCentre::Qw, "Q_W-centred");
                    ui.radio_value(&mut s.eca.afocal_centre, AfocalCentre::Pw, "P_W-centred");
                });
                if ui.small_button("make afocal (b = f_p)").clicked() {
                    s.mla.sensor_distance = s.mla.focal_length;
                }
                pairing_controls(ui, &mut s.eca.pairing, &mut s.eca.vignetting);
            });
        egui::CollapsingHeader::new("Main lens")
            .default_open(true)
            .show(ui, |ui| {
                let mut present = s.main_lens.is_some();
                if ui.checkbox(&mut present, "main lens").changed() {
                    s.main_lens = if present {
                        r.main_lens
                            .clone()
                            .or(Some(MainLensSpec::thick(80.0, 40.0, 0.0, 100.0)))
                    } else {
                        None
                    };
                }
                let rm = r
                    .main_lens
                    .clone()
                    .unwrap_or(MainLensSpec::thick(80.0, 40.0, 0.0, 100.0));
                if let Some(m) = s.main_lens.as_mut()
                    && let Some(p) = &m.prescription
                {
                    // A real lens: its first-order data are derived; only
                    // its placement is a parameter.
                    ui.label(format!(
                        "prescription: {} surfaces; position places the {} vertex",
                        p.surfaces.len(),
                        m.vertex.as_str()
                    ));
                    let z = rm.position.abs().max(1.0);
                    ui.add(
                        egui::Slider::new(&mut m.position, (0.2 * z)..=(5.0 * z))
                            .text("vertex position")
                            .suffix(" mm")
                            .clamping(SliderClamping::Never),
                    );
                    ui.checkbox(show_rays, "real rays of the selected camera (layout)");
                } else if let Some(m) = s.main_lens.as_mut() {
                    length(ui, "focal length f_H", &mut m.focal_length, rm.focal_length);
                    length(ui, "diameter", &mut m.diameter, rm.diameter);
                    let f = rm.focal_length.abs().max(1e-9);
                    signed(
                        ui,
                        "principal planes L_H",
                        &mut m.principal_plane_separation,
                        -f..=f,
                    );
                    ui.add(
                        egui::Slider::new(&mut m.position, (0.1 * f)..=(5.0 * f))
                            .text("main-lens position H_z")
                            .suffix(" mm")
                            .clamping(SliderClamping::Never),
                    );
                }
            });
    }
}

/// The pairing rule (a combo box) and the vignetting switch: any rule but
/// straight-behind, or vignetting, takes a micro-lens camera through the
/// general path.
pub(super) fn pairing_controls(
    ui: &mut egui::Ui,
    pairing: &mut eca_core::design::Pairing,
    vig: &mut bool,
) {
    use eca_core::design::Pairing;
    ui.horizontal(|ui| {
        egui::ComboBox::from_label("pairing")
            .selected_text(pairing.as_str())
            .show_ui(ui, |ui| {
                for p in [
                    Pairing::StraightBehind,
                    Pairing::MicroImageCentre,
                    Pairing::PupilProjection,
                    Pairing::All,
                ] {
                    ui.selectable_value(pairing, p, p.as_str());
                }
            });
        ui.checkbox(vig, "vignetting");
    });
}
