//! `eca`: the command-line face of the ECA toolkit.

fn main() {
    let camera = match eca_core::CameraSpec::table_i_focused().validate() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("eca: {e}");
            std::process::exit(2);
        }
    };
    let eca = eca_core::Eca::new(&camera);
    println!("{} virtual cameras", eca.len());
}
