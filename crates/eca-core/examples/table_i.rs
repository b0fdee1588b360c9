//! Builds the ECA of the focused Table I camera (Bishop-like plenoptic 2.0)
//! through the core's front type and prints the first cameras as a table.
//!
//! Run: `cargo run -p eca-core --example table_i`

use eca_core::{CameraSpec, Description, ElementBudget, Position};

fn main() -> Result<(), eca_core::SpecError> {
    let desc = Description::MicroLens(CameraSpec::table_i_focused());
    let eca = desc.validate()?.build(ElementBudget::DEFAULT)?;
    println!("{} virtual cameras (exact: {})", eca.len(), eca.is_exact());
    println!("camera  centre_x_mm  centre_z_mm  view_deg  aov_deg");
    for cam in eca.cameras().take(5) {
        let (x, z) = match cam.centre {
            Position::Finite { x, z } => (x, z),
            // A centre at infinity is a direction; print its slope.
            Position::AtInfinity { slope } => (slope, f64::INFINITY),
        };
        println!(
            "{:>6}  {x:>11.4}  {z:>11.4}  {:>8.4}  {:>7.4}",
            cam.index,
            cam.view_direction.to_degrees(),
            cam.angle_of_view.to_degrees()
        );
    }
    Ok(())
}
