//! Loads a camera description from TOML text through `eca-io` (the same
//! loader, schema check and messages as `eca --config`), builds its ECA and
//! queries the field properties on the optical axis.
//!
//! Run: `cargo run -p eca-io --example axis_from_toml`

use eca_core::ElementBudget;
use eca_core::field::{ObjectPoint, Quantities};

const CAMERA: &str = r#"
name = "example"
[sensor]
pixel_pitch = 0.009
pixels = 450
[mla]
pitch = 0.135
focal_length = 0.5
lenses = 30
sensor_distance = 0.6
[main_lens]
focal_length = 80.0
diameter = 40.0
principal_plane_separation = 0.0
position = 100.0
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A bad file is an `eca_io::Error` naming the key, e.g. "missing
    // parameter `main_lens.diameter`; required: a number (lengths in mm)".
    let desc = eca_io::config::parse_toml(CAMERA)?;
    let eca = desc.validate()?.build(ElementBudget::DEFAULT)?;
    let field = eca.field()?;
    println!("{} cameras; along the axis:", eca.len());
    println!("z_mm  cameras_seeing  baseline_mm");
    for z in [200.0, 400.0, 800.0, 1600.0] {
        let p = field.query(ObjectPoint::Finite { x: 0.0, z }, Quantities::ALL);
        let b = p
            .baseline
            .map_or("".to_string(), |b| format!("{:.3}", b.to_f64()));
        println!("{z:>6}  {:>14}  {b:>11}", p.cameras_seeing);
    }
    Ok(())
}
