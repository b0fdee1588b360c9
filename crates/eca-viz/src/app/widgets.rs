//! Shared widgets: a slider with a numeric field for lengths, signed values and counts.

use std::ops::RangeInclusive;

use egui::SliderClamping;

/// A positive length: logarithmic slider over two decades around the
/// reference value, and a numeric field that takes any value.
pub(super) fn length(ui: &mut egui::Ui, label: &str, v: &mut f64, reference: f64) {
    let r = if reference.is_finite() && reference > 0.0 {
        reference
    } else {
        1.0
    };
    ui.add(
        egui::Slider::new(v, (r / 20.0)..=(r * 20.0))
            .logarithmic(true)
            .text(label)
            .suffix(" mm")
            .clamping(SliderClamping::Never),
    );
}

pub(super) fn signed(ui: &mut egui::Ui, label: &str, v: &mut f64, range: RangeInclusive<f64>) {
    ui.add(
        egui::Slider::new(v, range)
            .text(label)
            .suffix(" mm")
            .clamping(SliderClamping::Never),
    );
}

pub(super) fn count(ui: &mut egui::Ui, label: &str, v: &mut i64, reference: i64) {
    let hi = (reference.max(1) * 4).max(16);
    ui.add(
        egui::Slider::new(v, 1..=hi)
            .logarithmic(true)
            .text(label)
            .clamping(SliderClamping::Never),
    );
}
