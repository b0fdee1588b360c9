//! TOML descriptions of either format: parse (schema check, closest-key
//! suggestions), validate, build.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match eca_io::config::parse_toml(text) {
        Ok(d) => common::check_description(&d),
        Err(e) => common::check_error(&e, text),
    }
});
