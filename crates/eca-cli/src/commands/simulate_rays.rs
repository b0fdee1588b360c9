//! `eca simulate-rays`: the world ray of every pixel for each main-lens
//! displacement, from the first-order model (see
//! [`crate::validation::rays`] for the CSV columns).

use super::{load, write_table};
use crate::args::SimulateRaysArgs;
use crate::error::{CliError, Result};
use crate::validation::rays::{self, SimulateOptions};

/// Largest number of displacements.
const MAX_STEPS: usize = 100_000;

/// Parses `FROM:TO:N`.
pub(crate) fn displacements(s: &str) -> Result<Vec<f64>> {
    let bad = || {
        CliError::input(format!(
            "--displacements {s}: not a range; allowed: FROM:TO:N with finite FROM, TO (mm) and N from 1 to {MAX_STEPS}"
        ))
    };
    let parts: Vec<&str> = s.split(':').map(str::trim).collect();
    let [a, b, n] = parts.as_slice() else {
        return Err(bad());
    };
    let a: f64 = a.parse().map_err(|_| bad())?;
    let b: f64 = b.parse().map_err(|_| bad())?;
    let n: usize = n.parse().map_err(|_| bad())?;
    if !a.is_finite() || !b.is_finite() || !(1..=MAX_STEPS).contains(&n) {
        return Err(bad());
    }
    Ok(rays::linspace(a, b, n))
}

fn sigma(v: f64, what: &str) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(CliError::input(format!(
            "{what} {v}: out of range; allowed: a finite value >= 0"
        )))
    }
}

pub(super) fn run(args: SimulateRaysArgs) -> Result<()> {
    let displacements = displacements(&args.displacements)?;
    let noise = sigma(args.noise, "--noise")?;
    let direction_noise = match args.noise_angle {
        Some(d) => sigma(d, "--noise-angle")?.to_radians(),
        None => noise,
    };
    if !(args.tilt.is_finite() && args.tilt.abs() < 45.0) {
        return Err(CliError::input(format!(
            "--tilt {}: out of range; allowed: a finite angle in degrees between -45 and 45",
            args.tilt
        )));
    }
    let loaded = load(&args.source)?;
    let camera = loaded.validate_camera()?;
    let opts = SimulateOptions {
        displacements,
        position_noise: noise,
        direction_noise,
        seed: args.seed,
        tilt: args.tilt.to_radians(),
    };
    let rays = rays::simulate(&camera, &opts)?;
    write_table(&args.output, |out, _| rays::write_csv(out, &rays))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_ranges() {
        assert_eq!(displacements("-1:1:3").unwrap(), vec![-1.0, 0.0, 1.0]);
        for bad in ["1:2", "a:1:2", "0:1:0", "0:inf:2", "0:1:2:3"] {
            let e = displacements(bad).unwrap_err();
            assert!(e.message().starts_with("--displacements"), "{bad}: {e}");
        }
    }
}
