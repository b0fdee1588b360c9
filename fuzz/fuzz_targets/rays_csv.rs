//! Rays CSV files (`eca fit --rays`): columns by name, every cell checked;
//! then property extraction on what parsed.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    match eca_fit::rays::read_csv(data, "--rays fuzz.csv") {
        Ok(rays) => {
            let opts = eca_fit::extract::ExtractOptions {
                exclude: 0,
                axis: None,
            };
            if let Err(e) = eca_fit::extract::extract(&rays, opts) {
                common::check_error(&e);
            }
        }
        Err(e) => common::check_error(&e),
    }
});
