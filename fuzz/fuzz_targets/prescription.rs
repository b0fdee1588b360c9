//! Lens prescriptions (`eca lens --prescription`): Zemax files (the first
//! byte even) and the TOML form (odd); what parses has first-order data
//! without NaN.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let input = String::from_utf8_lossy(rest);
    let parsed = if mode % 2 == 0 {
        eca_io::prescription::parse_zmx_bytes(rest, "fuzz.zmx")
    } else {
        eca_io::prescription::parse_toml(&input, "fuzz.toml")
    };
    match parsed {
        Ok(lens) => {
            let d = lens.first_order();
            for v in d.values() {
                assert!(!v.to_f64().is_nan(), "NaN in the first-order data: {d:?}");
            }
        }
        Err(e) => common::check_error(&e, &input),
    }
});
