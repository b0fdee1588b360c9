//! Rays CSV files (`eca fit --rays`): columns by name, every cell checked;
//! then property extraction on what parsed.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let input = String::from_utf8_lossy(data);
    match eca_fit::rays::read_csv(data, "--rays fuzz.csv") {
        Ok(rays) => {
            let opts = eca_fit::extract::ExtractOptions {
                exclude: 0,
                axis: None,
            };
            if let Err(e) = eca_fit::extract::extract(&rays, opts) {
                common::check_error(&e, &input);
            }
        }
        Err(e) => common::check_error(&e, &input),
    }
});
