//! The core as firmware or a `#![no_std]` library would use it: built
//! without the standard library (`--no-default-features --features libm`),
//! fixed-size buffers, no allocation of our own, infinity handled as a
//! value. `view_directions` is what such a crate would contain; `main` only
//! prints its result.
//!
//! Run: `cargo run -p eca-core --example embedded --no-default-features --features libm`

use eca_core::{CameraSpec, Eca, PlaneZ};

/// The view directions (radians) of the first `out.len()` cameras of the
/// Table I camera with its main lens at `position` mm, and the plane of the
/// camera centres; `None` for an invalid position. Uses `core` only.
fn view_directions(position: f64, out: &mut [f64]) -> Option<(usize, PlaneZ)> {
    let camera = CameraSpec::table_i_focused().validate().ok()?;
    let eca = Eca::new(&camera).with_main_lens_position(position).ok()?;
    let n = eca.len().min(out.len());
    for (slot, i) in out.iter_mut().zip(0..n) {
        *slot = eca.camera(i)?.view_direction;
    }
    let plane = eca.camera(0)?.centre.plane();
    Some((n, plane))
}

fn main() {
    let mut buf = [0.0f64; 4];
    // 80 mm = f_H: the camera centres are at infinity, and say so.
    for position in [100.0, 80.0] {
        match view_directions(position, &mut buf) {
            Some((n, plane)) => {
                let degrees: Vec<String> = buf[..n]
                    .iter()
                    .map(|v| format!("{:.4}°", v.to_degrees()))
                    .collect();
                println!(
                    "main lens at {position} mm: centres on {plane:?}, view directions {}",
                    degrees.join(", ")
                );
            }
            None => println!("main lens at {position} mm: not a valid camera"),
        }
    }
}
