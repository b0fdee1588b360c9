//! The parameter keys of both description formats (one list each, the
//! source of truth for `set`/`get`, the config schema and the docs) and the
//! closest-key suggestion for misspelt keys.

use alloc::vec::Vec;

/// Every numeric parameter, as `section.key`, in config order. These are the
/// keys [`crate::CameraSpec::set`] and [`crate::CameraSpec::get`] accept (and that a sweep
/// can vary).
pub const NUMERIC_KEYS: &[&str] = &[
    "sensor.pixel_pitch",
    "sensor.pixels",
    "mla.pitch",
    "mla.focal_length",
    "mla.lenses",
    "mla.sensor_distance",
    "mla.shift",
    "main_lens.focal_length",
    "main_lens.diameter",
    "main_lens.principal_plane_separation",
    "main_lens.position",
    "sensor.pixel_pitch_y",
    "sensor.pixels_y",
    "mla.pitch_y",
    "mla.lenses_y",
    "mla.shift_y",
    "main_lens.exit_pupil_position",
    "mla.row_pitch",
    "mla.rotation",
    "mla.aperture_diameter",
];

/// The numeric keys of each further lens type of a multi-focus array,
/// addressed as `mla.types.N.KEY` with `N ≥ 1` the type number (type 0 is
/// the `[mla]` lens itself).
pub const LENS_TYPE_KEYS: &[&str] = &["focal_length", "aperture_diameter"];

/// The type number and key of `mla.types.N.KEY`, if `key` has that form.
pub fn lens_type_key(key: &str) -> Option<(usize, &str)> {
    let rest = key.strip_prefix("mla.types.")?;
    let (n, k) = rest.split_once('.')?;
    let n: usize = n.parse().ok()?;
    (n >= 1 && LENS_TYPE_KEYS.contains(&k)).then_some((n, k))
}

/// Levenshtein distance, for "did you mean" suggestions.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = alloc::vec![0usize; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cost = usize::from(ca != cb);
            cur[j + 1] = (prev[j + 1] + 1).min(cur[j] + 1).min(prev[j] + cost);
        }
        core::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate closest to `key` (by edit distance), if it is close enough
/// to be a plausible misspelling (at most a third of its length away).
pub fn closest_key<'a>(key: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let (best, d) = candidates
        .iter()
        .map(|c| (*c, edit_distance(key, c)))
        .min_by_key(|&(_, d)| d)?;
    if d <= key.len().max(3) / 3 + 1 {
        Some(best)
    } else {
        None
    }
}

/// Every scalar key of a design that [`crate::design::DesignSpec::set`] and
/// [`crate::design::DesignSpec::get`] accept; optics are addressed as `relay.N.key` and
/// `main.N.key` (N from 0).
pub const DESIGN_KEYS: &[&str] = &[
    "sensor.pixel_pitch",
    "sensor.pixels",
    "sensor.distance",
    "sensor.pixel_pitch_y",
    "sensor.pixels_y",
    "dmu.pitch",
    "dmu.count",
    "dmu.aperture",
    "dmu.focal_length",
    "dmu.shift",
    "dmu.pitch_y",
    "dmu.count_y",
    "dmu.shift_y",
    "dmu.deviation",
    "eca.pupil_position",
    "eca.pupil_diameter",
];

/// The numeric keys of each optic of a design's `[[relay]]` and `[[main]]`
/// lists, addressed as `relay.N.KEY` and `main.N.KEY`.
pub const OPTIC_KEYS: &[&str] = &[
    "focal_length",
    "position",
    "principal_plane_separation",
    "diameter",
];
