//! The views. Each is a function of the derived model and its own
//! view settings; it returns what the user did (pan, zoom, selection) by
//! writing the settings it was given.

pub mod design_layout;
pub mod fit;
pub mod lattice;
pub mod layout;
pub mod phase_space;
pub mod plots;
pub mod space;

use egui::{Color32, Pos2, Stroke};

/// A length with a unit that suits its size (nm, µm, mm, m, km).
pub fn fmt_len(mm: f64) -> String {
    if !mm.is_finite() {
        return if mm > 0.0 {
            "∞".into()
        } else if mm < 0.0 {
            "-∞".into()
        } else {
            "undefined".into()
        };
    }
    let a = mm.abs();
    // Below a femtometre a length is rounding noise of a zero.
    let (v, unit) = if a < 1e-12 {
        (0.0, "mm")
    } else if a < 1e-3 {
        (mm * 1e6, "nm")
    } else if a < 1.0 {
        (mm * 1e3, "µm")
    } else if a < 1e3 {
        (mm, "mm")
    } else if a < 1e6 {
        (mm * 1e-3, "m")
    } else {
        (mm * 1e-6, "km")
    };
    format!("{} {unit}", fmt_num(v))
}

/// A length read off the screen, where one screen point spans `res` mm:
/// [`fmt_len`] when its four significant digits resolve `res`, else in mm
/// with as many decimals as `res` needs — zoomed onto a pixel far from the
/// origin, `z = 500.001234 mm` rather than `z = 500 mm` for every point.
pub fn fmt_len_at(mm: f64, res: f64) -> String {
    if !(mm.is_finite() && res.is_finite() && res > 0.0) {
        return fmt_len(mm);
    }
    // The step of fmt_len's last digit: its unit times its decimals.
    let a = mm.abs();
    let (unit, v) = if a < 1e-3 {
        (1e-6, a * 1e6)
    } else if a < 1.0 {
        (1e-3, a * 1e3)
    } else if a < 1e3 {
        (1.0, a)
    } else if a < 1e6 {
        (1e3, a * 1e-3)
    } else {
        (1e6, a * 1e-6)
    };
    let decimals = if v >= 100.0 {
        1
    } else if v >= 1.0 {
        3
    } else {
        4
    };
    if res >= unit * 10f64.powi(-decimals) {
        return fmt_len(mm);
    }
    let decimals = (-res.log10()).ceil().clamp(0.0, 15.0) as usize;
    format!("{mm:.decimals$} mm")
}

/// A number read off the screen, where one screen point spans `res`:
/// [`fmt_num`] when its digits resolve `res`, else with as many decimals as
/// `res` needs.
pub fn fmt_num_at(v: f64, res: f64) -> String {
    if !(v.is_finite() && res.is_finite() && res > 0.0) {
        return fmt_num(v);
    }
    let a = v.abs();
    let step = if a != 0.0 && !(1e-3..1e6).contains(&a) {
        a * 1e-3
    } else if a >= 100.0 {
        0.1
    } else if a >= 1.0 {
        1e-3
    } else {
        1e-4
    };
    if res >= step {
        return fmt_num(v);
    }
    let decimals = (-res.log10()).ceil().clamp(0.0, 17.0) as usize;
    format!("{v:.decimals$}")
}

/// A number with four significant digits, without trailing noise.
pub fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{v:.3e}")
    } else {
        let digits = if a >= 100.0 {
            1
        } else if a >= 1.0 {
            3
        } else {
            4
        };
        let s = format!("{v:.digits$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        };
        if s == "-0" { "0".into() } else { s }
    }
}

/// The colour of camera `i` (a repeating palette of distinct hues).
pub fn camera_color(i: u32) -> Color32 {
    const PALETTE: [Color32; 10] = [
        Color32::from_rgb(31, 119, 180),
        Color32::from_rgb(255, 127, 14),
        Color32::from_rgb(44, 160, 44),
        Color32::from_rgb(214, 39, 40),
        Color32::from_rgb(148, 103, 189),
        Color32::from_rgb(140, 86, 75),
        Color32::from_rgb(227, 119, 194),
        Color32::from_rgb(127, 127, 127),
        Color32::from_rgb(188, 189, 34),
        Color32::from_rgb(23, 190, 207),
    ];
    PALETTE[(i as usize) % PALETTE.len()]
}

/// Colour of P_W (camera-centre plane of focused ECAs) in every view.
pub const PW_COLOR: Color32 = Color32::from_rgb(200, 30, 30);
/// Colour of Q_W (virtual-sensor plane of focused ECAs).
pub const QW_COLOR: Color32 = Color32::from_rgb(30, 60, 210);
/// Colour of the front focal plane.
pub const FOCAL_COLOR: Color32 = Color32::from_rgb(20, 150, 40);
/// Colour of the current-state markers.
pub const MARKER_COLOR: Color32 = Color32::from_rgb(255, 140, 0);

/// A dashed line segment.
pub fn dashed(painter: &egui::Painter, a: Pos2, b: Pos2, stroke: Stroke) {
    let len = a.distance(b);
    if len > 20_000.0 {
        painter.line_segment([a, b], stroke);
        return;
    }
    painter.extend(egui::Shape::dashed_line(&[a, b], stroke, 6.0, 4.0));
}

/// An arrow from `a` to `b` with a filled head.
pub fn arrow(painter: &egui::Painter, a: Pos2, b: Pos2, color: Color32) {
    painter.line_segment([a, b], Stroke::new(1.5, color));
    let d = (b - a).normalized();
    let n = egui::vec2(-d.y, d.x);
    let head = [b, b - d * 9.0 + n * 4.5, b - d * 9.0 - n * 4.5];
    painter.add(egui::Shape::convex_polygon(
        head.to_vec(),
        color,
        Stroke::NONE,
    ));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_pick_their_unit() {
        assert_eq!(fmt_len(0.009), "9 µm");
        assert_eq!(fmt_len(100.0), "100 mm");
        assert_eq!(fmt_len(2500.0), "2.5 m");
        assert_eq!(fmt_len(2e-6), "2 nm");
        assert_eq!(fmt_len(f64::INFINITY), "∞");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_len(-5.9e-13), "0 mm");
    }

    #[test]
    fn read_out_lengths_resolve_the_zoom() {
        assert_eq!(fmt_len_at(500.001234, 1.0), "500 mm");
        assert_eq!(fmt_len_at(500.001234, 1e-6), "500.001234 mm");
        assert_ne!(fmt_len_at(500.000001, 1e-7), fmt_len_at(500.000002, 1e-7));
        assert_eq!(fmt_len_at(0.0045, 1e-6), "4.5 µm");
        assert_eq!(fmt_len_at(f64::INFINITY, 1e-6), "∞");
        assert_eq!(fmt_num_at(0.0021, 1e-3), "0.0021");
        assert_eq!(fmt_num_at(0.00213456, 1e-7), "0.0021346");
    }
}
