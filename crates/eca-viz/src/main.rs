//! `eca-viz`: the desktop explorer (not built yet; see issue 5).

fn main() {
    eprintln!("eca-viz: the explorer is not built yet; use the `eca` command");
    std::process::exit(1);
}
