//! `eca validate`: checks a camera description and prints a readable
//! summary (not CSV): the ECA kind, camera count, planes, depth of field,
//! the ranges of view direction and angle of view, and warnings (assumed
//! values, unpaired pixels, overlapping micro-images, planes at infinity).
//!
//! An invalid description is an error (exit code 2) like in every other
//! command; warnings do not change the exit code.

use std::io::{BufWriter, Write};

use eca_core::eca::PlaneInfo;
use eca_core::{ExtReal, Nature};

use crate::args::ValidateArgs;
use crate::csvout::Sink;
use crate::error::{CliError, Result};

/// A number for people: 6 significant digits, trailing zeros removed,
/// `inf`/`-inf` for infinities.
pub(crate) fn human(v: f64) -> String {
    if v.is_nan() {
        return "undefined".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-4..1e7).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        };
        if s == "-0" { "0".into() } else { s }
    } else {
        let s = format!("{v:.5e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

fn ext(v: ExtReal) -> String {
    human(v.to_f64())
}

fn plane(p: &PlaneInfo) -> String {
    match p.z.finite() {
        Some(z) => format!(
            "z = {} mm, {} (Table II: {})",
            human(z),
            p.nature.as_str(),
            p.table_ii_letter()
        ),
        None => format!("at infinity (Table II: {})", p.table_ii_letter()),
    }
}

fn write_report(
    args: &ValidateArgs,
    origin: &crate::config::Origin,
    lines: &[(String, String)],
    warnings: &[String],
) -> Result<()> {
    let mut sink = Sink::open(args.output.output.as_deref())?;
    {
        let mut w = BufWriter::new(sink.writer());
        let io = |e: std::io::Error| CliError::io("writing the output", &e);
        writeln!(w, "valid: {origin}").map_err(io)?;
        let width = lines.iter().map(|(k, _)| k.len()).max().unwrap_or(0) + 1;
        for (k, v) in lines {
            writeln!(w, "  {:<width$} {v}", format!("{k}:")).map_err(io)?;
        }
        if warnings.is_empty() {
            writeln!(w, "warnings: none").map_err(io)?;
        } else {
            writeln!(w, "warnings: {}", warnings.len()).map_err(io)?;
            for x in warnings {
                writeln!(w, "  - {x}").map_err(io)?;
            }
        }
        w.flush().map_err(io)?;
    }
    sink.commit()
}

/// The summary of a general design (or a micro-lens camera on the general
/// path).
fn run_design(
    args: &ValidateArgs,
    loaded: &crate::config::Loaded,
    design: &eca_core::design::Design,
) -> Result<()> {
    let d = &loaded.desc;
    eca_core::ElementBudget::DEFAULT
        .check(design)
        .map_err(|e| crate::error::CliError::input(e.to_string()))?;
    let eca = eca_core::design::DesignEca::new(design);
    let mut lines: Vec<(String, String)> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let mut add = |k: &str, v: String| lines.push((k.to_owned(), v));
    for (k, v) in [
        ("name", d.name()),
        ("description", d.description()),
        ("source", d.source()),
    ] {
        if !v.is_empty() {
            add(k, v.to_owned());
        }
    }
    let x = design.x();
    add(
        "sensor",
        format!(
            "{} pixels, pitch {} mm, at z = {} mm{}",
            x.pixels,
            human(x.pixel_pitch),
            human(design.sensor_z()),
            design
                .y()
                .map_or(String::new(), |y| format!("; {} pixels along y", y.pixels))
        ),
    );
    for (name, optics) in [("relay", design.relay()), ("main optics", design.main())] {
        if optics.is_empty() {
            add(name, "none".into());
        } else {
            let list: Vec<String> = optics
                .iter()
                .map(|o| {
                    format!(
                        "f = {} mm at z = {} mm{}",
                        human(o.lens.focal_length),
                        human(o.lens.principal_plane_z),
                        o.diameter
                            .map_or(String::new(), |dia| format!(", diameter {} mm", human(dia)))
                    )
                })
                .collect();
            add(name, list.join("; "));
        }
    }
    add(
        "DMU",
        format!(
            "{}, {} elements, aperture {} mm",
            design.dmu_kind().as_str(),
            x.elements.len(),
            human(x.elements[0].aperture)
        ),
    );
    add(
        "pairing",
        format!(
            "{}{}",
            design.pairing().as_str(),
            if design.vignetting() {
                ", vignetting"
            } else {
                ""
            }
        ),
    );
    if design.grouping() == eca_core::options::Grouping::PixelOffset {
        let worst = eca.cameras().iter().fold((0.0f64, 0.0f64), |(c, d), k| {
            (c.max(k.centre_spread), d.max(k.direction_spread))
        });
        add(
            "grouping",
            format!(
                "one camera per pixel offset from the micro-image centres (spread: centre {} mm, \
                 direction {} rad)",
                human(worst.0),
                human(worst.1)
            ),
        );
    }
    let ex = eca.existence();
    add(
        "ECA",
        format!(
            "{} virtual cameras, {} two-aperture elements, {} of {} pixels unpaired, {}",
            eca.cameras().len(),
            eca.elements().len(),
            ex.unpaired_pixels,
            x.pixels,
            if ex.exact { "exact" } else { "NOT exact" }
        ),
    );
    if !ex.exact {
        warnings.push(ex.reason().clone());
    }
    if ex.unpaired_pixels > 0 {
        warnings.push(format!(
            "{} of {} pixels are paired with no DMU element and are not used",
            ex.unpaired_pixels, x.pixels
        ));
    }
    if let Some(m) = eca.matching() {
        add(
            "f-number matching",
            format!(
                "micro-image {} mm over pitch {} mm = {} ({})",
                human(m.micro_image),
                human(m.micro_image_pitch),
                human(m.ratio),
                m.status()
            ),
        );
    }
    if let Some(c) = eca.cameras().first() {
        let pl = |p: eca_core::PlaneZ| match p.finite() {
            Some(z) => format!("z = {} mm", human(z)),
            None => "at infinity".into(),
        };
        add(
            "camera centres",
            format!(
                "{}, {}",
                pl(c.camera.centre.plane()),
                c.camera.centre_nature.as_str()
            ),
        );
        add(
            "virtual sensors",
            format!(
                "{}, {}",
                pl(c.camera.sensor.plane),
                c.camera.sensor.nature.as_str()
            ),
        );
        let dof = c.camera.depth_of_field;
        add(
            "depth of field (camera 0)",
            format!(
                "{}: near z = {} mm, far z = {} mm, total {} mm",
                dof.status.as_str(),
                ext(dof.near),
                ext(dof.far),
                ext(dof.total)
            ),
        );
    }
    if !d.assumed().is_empty() {
        add("assumed values", d.assumed().join(", "));
    }
    write_report(args, &loaded.origin, &lines, &warnings)
}

pub(super) fn run(args: ValidateArgs) -> Result<()> {
    let any = crate::config::load(
        args.source.preset.as_deref(),
        args.source.config.as_deref(),
        &args.source.sets,
    )?;
    let camera = match any.validate()? {
        crate::config::Validated::Design(d) => return run_design(&args, &any, &d),
        crate::config::Validated::MicroLens(c) => c,
    };
    let crate::config::Description::MicroLens(spec) = &any.desc else {
        return Err(CliError::failure(
            "internal error: not a micro-lens description",
        ));
    };
    let loaded = &any;
    let eca = eca_core::Eca::new(&camera);
    let report = eca.planes();
    let dof = eca.depth_of_field();
    let mut lines: Vec<(String, String)> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let mut add = |k: &str, v: String| lines.push((k.to_owned(), v));

    if !spec.name.is_empty() {
        add("name", spec.name.clone());
    }
    if !spec.description.is_empty() {
        add("description", spec.description.clone());
    }
    if !spec.source.is_empty() {
        add("source", spec.source.clone());
    }
    add(
        "sensor",
        format!(
            "{} pixels, pitch {} mm",
            camera.pixels(),
            human(camera.pixel_pitch())
        ),
    );
    add(
        "micro-lenses",
        format!(
            "{} lenses, pitch {} mm ({} pixels), f_p = {} mm, b = {} mm, shift {} mm",
            camera.lenses(),
            human(camera.mla_pitch()),
            human(camera.mla_pitch() / camera.pixel_pitch()),
            human(camera.mla_focal_length()),
            human(camera.sensor_distance()),
            human(camera.shift())
        ),
    );
    match camera.main_lens() {
        Some(m) => {
            add(
                "main lens",
                format!(
                    "f_H = {} mm, diameter {} mm (f/{}), L_H = {} mm, H_z = {} mm",
                    human(m.focal_length),
                    human(m.diameter),
                    human(m.focal_length / m.diameter),
                    human(m.principal_plane_separation),
                    human(m.position)
                ),
            );
            if let (Some(a), Some(p)) = (m.anchor, camera.prescription()) {
                add(
                    "prescription",
                    format!(
                        "{} surfaces, {} vertex at z = {} mm, exit pupil at z = {} mm",
                        p.surfaces().len(),
                        eca_core::options::Choice::as_str(a.vertex),
                        human(a.vertex_position),
                        human(m.exit_pupil_position.unwrap_or(m.position))
                    ),
                );
            }
            let w = m.diameter * camera.sensor_distance() / m.position;
            add(
                "micro-image",
                format!(
                    "D·b/H_z = {} mm = {} × mla.pitch",
                    human(w),
                    human(w / camera.mla_pitch())
                ),
            );
            if w > camera.mla_pitch() * (1.0 + 1e-9) {
                warnings.push(format!(
                    "micro-images overlap: the main-lens aperture images to D·b/H_z = {} mm \
                     behind each micro-lens, wider than mla.pitch = {} mm (f-number matching; \
                     aperture stop at the back principal plane assumed)",
                    human(w),
                    human(camera.mla_pitch())
                ));
            }
        }
        None => {
            add("main lens", "none (bare micro-lens array)".into());
        }
    }
    add(
        "configuration",
        format!(
            "{} (b {} f_p)",
            camera.configuration().as_str(),
            match camera.configuration() {
                eca_core::spec::Configuration::Galilean => "<",
                eca_core::spec::Configuration::Afocal => "=",
                eca_core::spec::Configuration::Keplerian => ">",
            }
        ),
    );
    let lattice = camera.lattice().is_some();
    if let Some((l, types)) = camera.lattice() {
        let (na, nr) = l.lenses();
        add(
            "lattice",
            format!(
                "{}, rows along {}, {} × {} lenses, pitch {} mm, row pitch {} mm, rotation {} \
                 rad, aperture {}",
                l.kind().as_str(),
                l.rows().as_str(),
                na,
                nr,
                human(l.pitch()),
                human(l.row_pitch()),
                human(l.rotation()),
                match l.aperture() {
                    eca_core::options::ApertureShape::Cell => "the cell".to_owned(),
                    eca_core::options::ApertureShape::Circle =>
                        format!("a circle of {} mm", human(l.aperture_widths().0)),
                }
            ),
        );
        add(
            "lens types",
            types
                .types()
                .iter()
                .enumerate()
                .map(|(t, ty)| format!("{t}: f_p = {} mm", human(ty.focal_length)))
                .collect::<Vec<_>>()
                .join("; "),
        );
        let l2 = eca_core::lattice_eca::LatticeEca::new(&camera)
            .map_err(|e| CliError::input(e.to_string()))?;
        let count = l2.cameras().count();
        add(
            "2D ECA",
            format!(
                "{}, {} virtual cameras",
                match l2.mode() {
                    eca_core::lattice_eca::LatticeMode::PerLens => "one camera per lens",
                    eca_core::lattice_eca::LatticeMode::SubAperture =>
                        "sub-aperture cameras (one per pixel offset)",
                },
                count
            ),
        );
        if let Some(sp) = l2.spread() {
            add(
                "grouping spread",
                format!(
                    "offsets up to ({}, {}) mm, centres up to ({}, {}) mm, view directions up \
                     to ({}°, {}°)",
                    human(sp.offset.0),
                    human(sp.offset.1),
                    human(sp.centre.0),
                    human(sp.centre.1),
                    human(sp.view_direction.0.to_degrees()),
                    human(sp.view_direction.1.to_degrees())
                ),
            );
            if !sp.exact {
                warnings.push(l2.existence().reason());
            }
        }
    }
    let paired: u64 = (0..eca.len())
        .map(|i| eca.camera_elements(i).size_hint().0 as u64)
        .sum();
    add(
        if lattice { "ECA (x section)" } else { "ECA" },
        format!(
            "{}, {} virtual cameras, {} of {} pixels paired",
            eca.kind().as_str(),
            eca.len(),
            paired,
            camera.pixels()
        ),
    );
    if !lattice && paired < u64::from(camera.pixels()) {
        warnings.push(format!(
            "{} of {} pixels are paired with no micro-lens and are not used",
            u64::from(camera.pixels()) - paired,
            camera.pixels()
        ));
    }
    if let Some((lo, hi)) = camera.paired_lens_range().filter(|_| !lattice) {
        let used = hi - lo + 1;
        if used < camera.lenses() {
            warnings.push(format!(
                "{} of {} micro-lenses have no pixel behind them",
                camera.lenses() - used,
                camera.lenses()
            ));
        }
    }
    add("P_W", plane(&report.p_w));
    add("Q_W", plane(&report.q_w));
    add(
        "front focal plane",
        report
            .front_focal_plane
            .map_or("none (no main lens)".into(), |z| {
                format!("z = {} mm", human(z))
            }),
    );
    add("lens position", report.lens_position.as_str().to_owned());
    for (name, p) in [("P_W", &report.p_w), ("Q_W", &report.q_w)] {
        if p.nature == Nature::AtInfinity {
            warnings.push(format!(
                "{name} is at infinity: positions on it are slopes dx/dz (center_slope, sensor \
                 columns)"
            ));
        }
    }
    add(
        "depth of field",
        format!(
            "{}: near z = {} mm, far z = {} mm, total {} mm",
            dof.status.as_str(),
            ext(dof.near),
            ext(dof.far),
            ext(dof.total)
        ),
    );
    let mut vd = (f64::INFINITY, f64::NEG_INFINITY);
    let mut aov = (f64::INFINITY, f64::NEG_INFINITY);
    for c in eca.cameras() {
        vd = (vd.0.min(c.view_direction), vd.1.max(c.view_direction));
        aov = (aov.0.min(c.angle_of_view), aov.1.max(c.angle_of_view));
    }
    if vd.0 <= vd.1 {
        add(
            "view direction",
            format!(
                "{} to {} deg",
                human(vd.0.to_degrees()),
                human(vd.1.to_degrees())
            ),
        );
        add(
            "angle of view",
            format!(
                "{} to {} deg",
                human(aov.0.to_degrees()),
                human(aov.1.to_degrees())
            ),
        );
    }
    if !loaded.overrides.is_empty() {
        let o: Vec<String> = loaded
            .overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        add("overrides", o.join(", "));
    }
    if spec.assumed.is_empty() {
        add("assumed values", "none".into());
    } else {
        add("assumed values", spec.assumed.join(", "));
        for key in &spec.assumed {
            let value = spec.get(key).ok().flatten().map_or("(unset)".into(), human);
            warnings.push(format!("{key} = {value} is assumed, not published"));
        }
    }

    // A lattice camera's existence is its 2D ECA's (reported above).
    let ex = eca.existence();
    if !ex.exact && !lattice {
        warnings.push(ex.reason());
    }
    write_report(&args, &loaded.origin, &lines, &warnings)
}

#[cfg(test)]
mod tests {
    use super::human;

    #[test]
    fn human_numbers() {
        assert_eq!(human(100.0), "100");
        assert_eq!(human(0.135), "0.135");
        assert_eq!(human(12.925553192), "12.9256");
        assert_eq!(human(-0.0), "0");
        assert_eq!(human(1.5e-7), "1.5e-7");
        assert_eq!(human(f64::INFINITY), "inf");
        assert_eq!(human(399.99999999999994), "400");
    }
}
