//! What every target asserts: an error is bad input (or a failure) with a
//! one-line message, never a panic; a description that parses validates and
//! builds within the element budget without panicking, and its cameras hold
//! no NaN.

use eca_core::{Description, ElementBudget};

/// Checks an error's promises for `input`: a message, on one line, and no
/// `NaN` of the toolkit's own (a message may quote the input, which can).
#[allow(dead_code)]
pub fn check_error(e: &eca_io::Error, input: &str) {
    let m = e.message();
    assert!(!m.is_empty(), "an empty error message");
    assert!(!m.contains('\n'), "a multi-line error message: {m}");
    if !input.contains("NaN") {
        assert!(!m.contains("NaN"), "NaN in an error message: {m}");
    }
}

/// Validates and builds a parsed description, checking a few cameras.
#[allow(dead_code)]
pub fn check_description(d: &Description) {
    let Ok(v) = d.validate() else { return };
    // Keep each run short: a small budget (the promises are the same).
    let Ok(eca) = v.build(ElementBudget { max_elements: 200_000 }) else {
        return;
    };
    let n = eca.len();
    for i in [0, n / 2, n.saturating_sub(1)] {
        if let Some(c) = eca.camera(i) {
            assert!(!c.view_direction.is_nan(), "NaN view direction");
            assert!(!c.angle_of_view.is_nan(), "NaN angle of view");
            assert!(!c.aperture_pitch.is_nan(), "NaN aperture pitch");
            assert!(!c.sensor.min.is_nan() && !c.sensor.max.is_nan(), "NaN sensor");
        }
    }
    let _ = eca.existence();
}
