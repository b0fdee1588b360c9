//! `eca fit`: the paper's global fit of the main lens to ray data (see
//! [`crate::validation`]).
//!
//! Output (text, valid TOML for the four keys, so it can be pasted into a
//! config): one line per fitted parameter with its standard uncertainty in
//! a comment, then the residuals per property and a summary, as comments.

use std::io::Write;

use super::load;
use crate::args::FitArgs;
use crate::csvout::Sink;
use crate::error::{CliError, Result};
use crate::validation::{extract, fit, plot, rays};

/// A value as the config files write it: shortest round trip, no `-0`.
fn show(v: f64) -> String {
    eca_core::spec::Num(if v == 0.0 { 0.0 } else { v }).to_string()
}

pub(super) fn run(args: FitArgs) -> Result<()> {
    if let Some(p) = &args.plot {
        let png = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !png {
            return Err(CliError::input(format!(
                "--plot {}: not a PNG file name; allowed: a path ending in .png",
                p.display()
            )));
        }
    }
    let loaded = load(&args.source)?;
    // The start values must make a valid camera.
    loaded.validate_camera()?;
    let rays = rays::read_file(&args.rays)?;
    let props = extract::extract(
        &rays,
        extract::ExtractOptions {
            exclude: args.exclude,
            axis: None,
        },
    )
    .map_err(|e| {
        if e.message().starts_with("--") {
            e
        } else {
            e.context(format!("--rays {}", args.rays.display()))
        }
    })?;
    let report = fit::fit(loaded.camera_spec()?, &props)?;

    // Write the plot first, then the text: both or neither.
    let plot_sink = match &args.plot {
        Some(path) => {
            let mut sink = Sink::open(Some(path))?;
            let panels = plot::plot_data(&report, 200);
            plot::render_png(&mut sink.writer(), &panels)?;
            Some(sink)
        }
        None => None,
    };
    let mut sink = Sink::open(args.output.output.as_deref())?;
    {
        let mut w = sink.writer();
        let io = |e: std::io::Error| CliError::io("writing the output", &e);
        let n_dz = props.displacements.len();
        writeln!(
            w,
            "# eca fit: {} against {} ({} rays, {} displacements, sub-views {}; {} excluded at each end)",
            loaded.origin,
            args.rays.display(),
            rays.len(),
            n_dz,
            range_text(&props.included),
            args.exclude
        )
        .map_err(io)?;
        for e in &report.estimates {
            writeln!(
                w,
                "{} = {} # ± {:.3e} mm (standard uncertainty)",
                e.key,
                show(e.value),
                e.uncertainty
            )
            .map_err(io)?;
        }
        writeln!(
            w,
            "# residuals (measured − fitted) per property; sigma: the typical standard uncertainty of the data"
        )
        .map_err(io)?;
        for r in &report.residuals {
            writeln!(
                w,
                "# residual {}: count = {}, rms = {:.3e}, max = {:.3e}, sigma = {:.3e}",
                r.property.name(),
                r.count,
                r.rms,
                r.max_abs,
                r.sigma
            )
            .map_err(io)?;
        }
        writeln!(
            w,
            "# optical axis: {} deg from +z ± {:.3e} deg (fitted; the centres' least-squares plane gives {} deg)",
            show(report.axis.value.to_degrees()),
            report.axis.uncertainty.to_degrees(),
            show(props.axis_angle.to_degrees())
        )
        .map_err(io)?;
        writeln!(
            w,
            "# residual variance s² = {:.4} ({} degrees of freedom); {} solver evaluations",
            report.residual_variance, report.degrees_of_freedom, report.evaluations
        )
        .map_err(io)?;
        w.flush().map_err(io)?;
    }
    if let Some(p) = plot_sink {
        p.commit()?;
    }
    sink.commit()
}

/// `0 to 9`, or a list when not contiguous.
fn range_text(v: &[u32]) -> String {
    match (v.first(), v.last()) {
        (Some(a), Some(b)) if (*b - *a) as usize + 1 == v.len() => format!("{a} to {b}"),
        _ => v
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(","),
    }
}
