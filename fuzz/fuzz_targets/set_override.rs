//! `--set KEY=VALUE` overrides on each preset, then validation and build.
#![no_main]

mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else { return };
    let Ok(arg) = std::str::from_utf8(rest) else { return };
    let names = eca_io::config::preset_names();
    let name = names[usize::from(which) % names.len()];
    let Ok((mut desc, _)) = eca_io::config::load_preset(name) else {
        panic!("preset {name} does not load");
    };
    // Several overrides in one input, separated by newlines.
    for line in arg.lines().take(8) {
        if let Err(e) = eca_io::config::apply_set(&mut desc, line) {
            common::check_error(&e, arg);
            return;
        }
    }
    common::check_description(&desc);
});
