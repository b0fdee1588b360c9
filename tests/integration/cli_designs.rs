//! The general-design commands through the built binary (issue 7).

use super::cli::{eca, fails, ok};

fn rows(csv: &str) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_reader(csv.as_bytes());
    let mut out = vec![r.headers().unwrap().iter().map(str::to_owned).collect()];
    for rec in r.records() {
        out.push(rec.unwrap().iter().map(str::to_owned).collect());
    }
    out
}

fn col(t: &[Vec<String>], name: &str) -> usize {
    t[0].iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

const FIG3: [&str; 4] = [
    "camera-array",
    "programmable-aperture",
    "external-lens-array",
    "kaleidocamera",
];

#[test]
fn every_fig3_preset_builds_from_the_cli() {
    let expect = [(4, 4), (5, 5), (5, 5), (3, 3)];
    for (name, (nx, ny)) in FIG3.iter().zip(expect) {
        let t = rows(&ok(&["cameras", "--preset", name]));
        assert_eq!(t.len() - 1, nx, "{name}");
        let g = rows(&ok(&["grid", "--preset", name]));
        assert_eq!(g.len() - 1, nx * ny, "{name}");
        let out = ok(&["validate", "--preset", name]);
        assert!(out.starts_with(&format!("valid: preset `{name}`")), "{out}");
        assert!(out.contains("exact"), "{out}");
        ok(&["axis", "--preset", name, "--at", "500,1000,inf"]);
        ok(&["phase-space", "--preset", name, "--plane", "qw"]);
        ok(&["physical", "--preset", name, "--focal-length", "10"]);
        let e = rows(&ok(&["elements", "--preset", name]));
        let paired: usize = t[1..]
            .iter()
            .map(|r| r[col(&t, "paired_pixels")].parse::<usize>().unwrap())
            .sum();
        assert_eq!(e.len() - 1, paired, "{name}");
    }
}

#[test]
fn kaleidocamera_copies_and_matching() {
    let t = rows(&ok(&[
        "cameras",
        "--preset",
        "kaleidocamera",
        "--columns",
        "label,center_x_mm,center_z_mm,paired_pixels",
    ]));
    assert_eq!(
        t[0],
        ["label", "center_x_mm", "center_z_mm", "paired_pixels"]
    );
    for r in &t[1..] {
        let k: f64 = r[0].parse().unwrap();
        let x: f64 = r[1].parse().unwrap();
        assert!((x + 10.0 * k).abs() < 1e-12, "{r:?}");
        assert_eq!(r[2], "200.0");
        assert_eq!(r[3], "500");
    }
    let m = rows(&ok(&["matching", "--preset", "kaleidocamera"]));
    assert_eq!(m[1][col(&m, "fnumber_status")], "matched");
    assert_eq!(m[1][col(&m, "exact")], "true");
}

#[test]
fn pairing_and_vignetting_are_selectable_for_micro_lens_cameras() {
    let base = rows(&ok(&["matching", "--preset", "bishop-focused"]));
    assert_eq!(base[1][col(&base, "pairing")], "straight-behind");
    let mic = rows(&ok(&[
        "matching",
        "--preset",
        "bishop-focused",
        "--set",
        "eca.pairing=micro-image-centre",
    ]));
    assert_eq!(mic[1][col(&mic, "pairing")], "micro-image-centre");
    assert_eq!(mic[1][col(&mic, "exact")], "true");
    // Over-filled micro-images: a warning and the per-element results still.
    let o = eca(&[
        "cameras",
        "--preset",
        "bishop-focused",
        "--set",
        "eca.pairing=pupil-projection",
    ]);
    assert!(o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(
        err.starts_with("warning: ") && err.contains("more than one DMU element"),
        "{err}"
    );
    let v = rows(&ok(&[
        "matching",
        "--preset",
        "bishop-focused",
        "--set",
        "eca.vignetting=true",
        "--set",
        "main_lens.diameter=10",
        "--set",
        "main_lens.exit_pupil_position=95",
    ]));
    let el: u64 = v[1][col(&v, "elements")].parse().unwrap();
    let paper: u64 = v[1][col(&v, "elements_paper")].parse().unwrap();
    assert!(el < paper, "vignetting drops elements: {el} vs {paper}");
    let f: f64 = v[1][col(&v, "mean_aperture_fraction")].parse().unwrap();
    assert!(f > 0.0 && f < 1.0);
    let c = rows(&ok(&[
        "cameras",
        "--preset",
        "bishop-focused",
        "--set",
        "eca.vignetting=true",
        "--set",
        "main_lens.diameter=10",
        "--columns",
        "camera,aperture_fraction_min,effective_aperture_mm",
    ]));
    assert_eq!(
        c[0],
        ["camera", "aperture_fraction_min", "effective_aperture_mm"]
    );
}

#[test]
fn non_integer_afocal_warns() {
    let o = eca(&[
        "cameras",
        "--preset",
        "bishop-afocal",
        "--set",
        "mla.pitch=0.1377",
    ]);
    assert!(o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("no exact Q_W-centred ECA"), "{err}");
    let out = ok(&["validate", "--preset", "bishop-afocal"]);
    assert!(!out.contains("no exact"));
}

#[test]
fn design_errors_name_the_parameter() {
    fails(
        &[
            "sweep",
            "--preset",
            "kaleidocamera",
            "--vary",
            "main_lens.position=80:90:2",
        ],
        2,
        &["main_lens.position", "main.0.position"],
    );
    fails(
        &[
            "sweep",
            "--preset",
            "kaleidocamera",
            "--vary",
            "main.1.position=90:100:2",
        ],
        2,
        &["step 0", "main.position"],
    );
    fails(
        &[
            "simulate-rays",
            "--preset",
            "kaleidocamera",
            "--displacements",
            "0:1:2",
        ],
        2,
        &["general design"],
    );
    fails(
        &[
            "cameras",
            "--preset",
            "kaleidocamera",
            "--set",
            "dmu.count=4",
        ],
        2,
        &["dmu.count", "odd"],
    );
    fails(
        &[
            "cameras",
            "--preset",
            "kaleidocamera",
            "--set",
            "dmu.pich=4",
        ],
        2,
        &["dmu.pich", "dmu.pitch"],
    );
    fails(
        &[
            "cameras",
            "--preset",
            "kaleidocamera",
            "--set",
            "main.5.position=4",
        ],
        2,
        &["main.5.position"],
    );
    fails(
        &[
            "cameras",
            "--preset",
            "bishop-focused",
            "--set",
            "eca.pairing=nearest",
        ],
        2,
        &["eca.pairing", "micro-image-centre"],
    );
    fails(&["grid", "--preset", "bishop-focused"], 2, &["no y extent"]);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "[sensor]\npixel_pitch = 0.01\npixels = 10\ndistance = 1.0\n[dmu]\nkind = \"lens-array\"\npich = 1.0\n").unwrap();
    fails(
        &["cameras", "--config", p.to_str().unwrap()],
        2,
        &["dmu.pich", "dmu.pitch"],
    );
    // Missing settings and pupil-less rules name the parameter, with no NaN.
    let p2 = dir.path().join("nof.toml");
    std::fs::write(&p2, "[sensor]\npixel_pitch = 0.01\npixels = 10\ndistance = 1.0\n[dmu]\nkind = \"lens-array\"\npitch = 0.1\ncount = 3\n").unwrap();
    let cfg = p2.to_str().unwrap();
    let e = fails(
        &["cameras", "--config", cfg],
        2,
        &["dmu.focal_length", "missing"],
    );
    assert!(!e.contains("NaN"), "{e}");
    let e = fails(
        &[
            "cameras",
            "--config",
            cfg,
            "--set",
            "dmu.focal_length=0.5",
            "--set",
            "eca.pairing=pupil-projection",
        ],
        2,
        &["eca.pairing", "pupil"],
    );
    assert!(!e.contains("NaN"), "{e}");
}

#[test]
fn compare_covers_every_preset() {
    let t = rows(&ok(&["compare"]));
    assert_eq!(t.len() - 1, eca_io::config::preset_names().len());
    let k = t.iter().position(|r| r[0] == "kaleidocamera").unwrap();
    assert_eq!(t[k][col(&t, "cameras_x")], "3");
    assert_eq!(t[k][col(&t, "baseline_mm")], "20.0");
    fails(&["compare", "--distance", "-1"], 2, &["--distance"]);
}

/// docs/designs.md shows what `eca compare` computes (4 significant digits).
#[test]
fn designs_doc_table_is_current() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/designs.md"))
        .unwrap();
    let t = rows(&ok(&["compare"]));
    let fmt = |x: &str| -> String {
        match x.parse::<f64>() {
            Ok(v) if v.is_finite() && v == v.trunc() && v.abs() < 1e6 => format!("{}", v as i64),
            Ok(v) if v.is_finite() => {
                let s = format!("{:.*e}", 3, v);
                let back: f64 = s.parse().unwrap();
                format!("{back}")
            }
            _ => x.to_owned(),
        }
    };
    for r in &t[1..] {
        let line = doc
            .lines()
            .find(|l| l.starts_with(&format!("| {} |", r[0])) && l.matches('|').count() > 10)
            .unwrap_or_else(|| panic!("{} not in docs/designs.md", r[0]));
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        for name in ["cameras_x", "baseline_mm", "cameras_seeing"] {
            let want = fmt(&r[col(&t, name)]);
            let k = [
                "preset",
                "design",
                "cameras_x",
                "cameras_y",
                "baseline_mm",
                "angle_of_view_deg",
                "view_spread_deg",
                "dof_mm",
                "point_z_mm",
                "cameras_seeing",
            ]
            .iter()
            .position(|c| *c == name)
            .unwrap();
            if want.is_empty() {
                assert_eq!(cells[k], "—", "{} {name}: undefined", r[0]);
                continue;
            }
            let got: f64 = cells[k].parse().unwrap();
            let want: f64 = want.parse().unwrap();
            assert!(
                (got - want).abs() <= 1e-3 * want.abs().max(1.0),
                "{} {name}: doc {got}, eca {want}",
                r[0]
            );
        }
    }
}

/// Sweeps of design keys, and of micro-lens cameras on the general path,
/// step by step equal to `eca cameras` at each value.
#[test]
fn design_sweeps_are_the_per_step_tables() {
    let t = rows(&ok(&[
        "sweep",
        "--preset",
        "kaleidocamera",
        "--vary",
        "main.1.position=190:210:3",
    ]));
    assert_eq!(t[0][0], "main.1.position");
    assert_eq!(t.len() - 1, 9);
    for (step, v) in ["190", "200", "210"].iter().enumerate() {
        let c = rows(&ok(&[
            "cameras",
            "--preset",
            "kaleidocamera",
            "--set",
            &format!("main.1.position={v}"),
        ]));
        for i in 0..3 {
            assert_eq!(
                t[1 + 3 * step + i][1..],
                c[1 + i][..t[0].len() - 1],
                "step {step} camera {i}"
            );
        }
    }
    let s = rows(&ok(&[
        "sweep",
        "--preset",
        "bishop-focused",
        "--set",
        "eca.pairing=micro-image-centre",
        "--vary",
        "main_lens.position=90:110:3",
        "--summary",
        "--columns",
        "cameras,pw_z_mm",
    ]));
    assert_eq!(s[0], ["main_lens.position", "cameras", "pw_z_mm"]);
    assert_eq!(s.len() - 1, 3);
}
