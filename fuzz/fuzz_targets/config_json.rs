//! JSON descriptions of either format: parse (duplicate keys, the key near a
//! syntax error), validate, build.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match eca_io::config::parse_json(text) {
        Ok(d) => common::check_description(&d),
        Err(e) => common::check_error(&e, text),
    }
});
