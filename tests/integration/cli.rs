//! The `eca` command end to end, through the built binary.
//!
//! The binary is built (or found up to date) once per test run with
//! escargot, which asks cargo for the `eca` target of `eca-cli` in the same
//! profile as this test binary: this works from a fresh clone with
//! `cargo test --workspace` or `cargo test -p eca-tests`, and never runs a
//! stale binary.
//!
//! Golden files (`tests/golden/*.csv`) were generated once by the binary and
//! checked by hand against facts of the paper (273 focused cameras, 15
//! afocal ones, camera 0 looking at 12.925553°, the DOF and the planes of
//! Table II); they are compared with a relative tolerance, not byte for
//! byte.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;

pub(crate) fn eca_bin() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
        let run = escargot::CargoBuild::new()
            .package("eca-cli")
            .bin("eca")
            .manifest_path(manifest)
            .current_release()
            .run()
            .expect("building the eca binary");
        run.path().to_path_buf()
    })
}

pub(crate) fn eca(args: &[&str]) -> Output {
    Command::new(eca_bin())
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("running eca")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// Runs a command that must succeed and returns its stdout.
pub(crate) fn ok(args: &[&str]) -> String {
    let o = eca(args);
    assert!(
        o.status.success(),
        "eca {args:?} failed ({:?}): {}",
        o.status,
        stderr(&o)
    );
    assert_eq!(stderr(&o), "", "eca {args:?} wrote to stderr");
    let out = stdout(&o);
    assert!(!out.contains("NaN"), "eca {args:?} wrote NaN");
    out
}

/// Runs a command that must fail with `code` and one stderr line containing
/// every one of `needles`.
pub(crate) fn fails(args: &[&str], code: i32, needles: &[&str]) -> String {
    let o = eca(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "eca {args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "eca {args:?}: not one line: {err}");
    assert!(err.starts_with("eca: error: "), "eca {args:?}: {err}");
    assert!(!err.contains("panicked"), "eca {args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "eca {args:?}: `{n}` not in: {err}");
    }
    assert_eq!(stdout(&o), "", "eca {args:?}: output on failure");
    err
}

pub(crate) type Table = (Vec<String>, Vec<Vec<String>>);

pub(crate) fn parse_csv(text: &str) -> Table {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r.headers().unwrap().iter().map(str::to_owned).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(str::to_owned).collect())
        .collect();
    (header, rows)
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("golden")
        .join(name)
}

/// Cells equal: same text, or both finite numbers within a relative
/// tolerance of 1e-9 of the larger, or of the column's largest magnitude
/// `scale` (values that are zero up to rounding, such as the middle camera's
/// x, carry noise of the column's scale); `inf`/`-inf` and empty cells must
/// match exactly.
fn same_cell(a: &str, b: &str, scale: f64) -> bool {
    if a == b {
        return true;
    }
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) if x.is_finite() && y.is_finite() => {
            (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(scale)
        }
        _ => false,
    }
}

fn assert_tables_match(what: &str, got: &Table, want: &Table) {
    assert_eq!(got.0, want.0, "{what}: header");
    assert_eq!(got.1.len(), want.1.len(), "{what}: row count");
    let scale: Vec<f64> = (0..want.0.len())
        .map(|j| {
            want.1
                .iter()
                .filter_map(|r| r.get(j)?.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .fold(0.0_f64, |m, v| m.max(v.abs()))
        })
        .collect();
    for (i, (g, w)) in got.1.iter().zip(&want.1).enumerate() {
        assert_eq!(g.len(), w.len(), "{what}: row {i} length");
        for (j, (a, b)) in g.iter().zip(w).enumerate() {
            assert!(
                same_cell(a, b, scale[j]),
                "{what}: row {i}, column {}: got {a}, golden {b}",
                got.0[j]
            );
        }
    }
}

fn check_golden(args: &[&str], file: &str) -> Table {
    let got = parse_csv(&ok(args));
    let path = golden_path(file);
    if std::env::var_os("ECA_BLESS").is_some() {
        std::fs::write(&path, ok(args)).unwrap();
    }
    let want = parse_csv(&std::fs::read_to_string(&path).unwrap());
    assert_tables_match(file, &got, &want);
    got
}

pub(crate) fn column<'t>(t: &'t Table, name: &str) -> Vec<&'t str> {
    let j = t.0.iter().position(|h| h == name).unwrap();
    t.1.iter().map(|r| r[j].as_str()).collect()
}

pub(crate) fn num(s: &str) -> f64 {
    s.parse().unwrap()
}

const CAMERA_COLUMNS: &str = "camera,center_x_mm,center_z_mm,center_slope,sensor_z_mm,\
sensor_center_x_mm,sensor_min_x_mm,sensor_max_x_mm,aperture_pitch_mm,pixel_pitch_mm,pixels,\
view_direction_deg,angle_of_view_deg,dof_near_z_mm,dof_far_z_mm,dof_mm,dof_status";

#[test]
fn golden_cameras_focused() {
    let t = check_golden(
        &["cameras", "--preset", "bishop-focused"],
        "cameras-bishop-focused.csv",
    );
    assert_eq!(t.0.join(","), CAMERA_COLUMNS);
    assert_eq!(t.1.len(), 273);
    let vd = column(&t, "view_direction_deg");
    assert!((num(vd[0]) - 12.925553).abs() < 5e-7, "{}", vd[0]);
    assert!((num(vd[272]) + 12.925553).abs() < 5e-7, "{}", vd[272]);
    // One camera per micro-lens, 15 pixels each, centres on P_W (z = 500).
    assert!(column(&t, "pixels").iter().all(|p| *p == "15"));
    assert!(column(&t, "center_z_mm").iter().all(|z| num(z) == 500.0));
    assert!(column(&t, "center_slope").iter().all(|s| s.is_empty()));
    assert!(column(&t, "dof_status").iter().all(|s| *s == "finite"));
}

#[test]
fn golden_cameras_afocal() {
    let t = check_golden(
        &["cameras", "--preset", "bishop-afocal"],
        "cameras-bishop-afocal.csv",
    );
    assert_eq!(t.1.len(), 15);
    // Centred on Q_W, the main lens' front focal plane (100 + 80 = 180 mm).
    assert!(column(&t, "center_z_mm").iter().all(|z| num(z) == 180.0));
    // Ascending pixel offsets: the centres run monotonically along x.
    let x: Vec<f64> = column(&t, "center_x_mm").iter().map(|s| num(s)).collect();
    assert!(x.windows(2).all(|w| w[0] > w[1]) || x.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn columns_are_selected_and_ordered() {
    let all = parse_csv(&ok(&["cameras", "--preset", "bishop-focused"]));
    let some = parse_csv(&ok(&[
        "cameras",
        "--preset",
        "bishop-focused",
        "--columns",
        "view_direction_deg,camera,dof_status",
    ]));
    assert_eq!(some.0, ["view_direction_deg", "camera", "dof_status"]);
    assert_eq!(
        column(&some, "view_direction_deg"),
        column(&all, "view_direction_deg")
    );
    assert_eq!(column(&some, "camera"), column(&all, "camera"));
    // Only DOF and index: no camera computed, same values.
    let dof = parse_csv(&ok(&[
        "cameras",
        "--preset",
        "bishop-focused",
        "--columns",
        "camera,dof_mm",
    ]));
    assert_eq!(column(&dof, "dof_mm"), column(&all, "dof_mm"));
}

#[test]
fn plane_at_infinity_is_a_value() {
    // H_z = f_H: the MLA is imaged to infinity, so are the camera centres.
    let t = parse_csv(&ok(&[
        "cameras",
        "--preset",
        "bishop-focused",
        "--set",
        "main_lens.position=80",
    ]));
    assert!(column(&t, "center_z_mm").iter().all(|z| *z == "inf"));
    assert!(column(&t, "center_x_mm").iter().all(|x| x.is_empty()));
    assert!(
        column(&t, "center_slope")
            .iter()
            .all(|s| num(s).is_finite())
    );
    let planes = parse_csv(&ok(&[
        "planes",
        "--preset",
        "bishop-focused",
        "--set",
        "main_lens.position=80",
    ]));
    assert_eq!(planes.1[0][..4], ["pw", "inf", "infinity", "∞"]);
    assert_eq!(column(&planes, "lens_position")[0], "images-mla");
}

#[test]
fn planes_table_ii() {
    let t = parse_csv(&ok(&["planes", "--preset", "bishop-afocal"]));
    assert_eq!(column(&t, "plane"), ["pw", "qw", "front_focal"]);
    // Afocal: Q_W is the front focal plane (F), at H_z + f_H = 180 mm.
    assert_eq!(t.1[1][1], "180.0");
    assert_eq!(column(&t, "table_ii")[1], "F");
    assert_eq!(column(&t, "configuration")[0], "afocal");
}

#[test]
fn sweep_rows_equal_single_runs() {
    let t = parse_csv(&ok(&[
        "sweep",
        "--preset",
        "bishop-focused",
        "--vary",
        "main_lens.position=81:200:5",
    ]));
    assert_eq!(t.0[0], "main_lens.position");
    assert_eq!(t.0[1..].join(","), CAMERA_COLUMNS);
    assert_eq!(t.1.len(), 5 * 273);
    let steps: Vec<&str> = t.1.iter().step_by(273).map(|r| r[0].as_str()).collect();
    assert_eq!(steps, ["81.0", "110.75", "140.5", "170.25", "200.0"]);
    // Step 2 equals `cameras` with the lens at 140.5 mm.
    let single = parse_csv(&ok(&[
        "cameras",
        "--preset",
        "bishop-focused",
        "--set",
        "main_lens.position=140.5",
    ]));
    let rows: Vec<Vec<String>> = t.1[2 * 273..3 * 273]
        .iter()
        .map(|r| r[1..].to_vec())
        .collect();
    assert_tables_match("sweep step 2", &(t.0[1..].to_vec(), rows), &single);
}

#[test]
fn parallel_position_sweep_is_the_sequential_table() {
    // 150 steps span three parallel batches (64 steps each). Every step's
    // rows must be byte for byte those of `cameras` at that position, in
    // step order.
    let text = ok(&[
        "sweep",
        "--preset",
        "bishop-afocal",
        "--vary",
        "main_lens.position=81:200:150",
        "--columns",
        "camera,center_x_mm,view_direction_deg,dof_far_z_mm",
    ]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 150 * 15);
    for step in [0usize, 63, 64, 127, 128, 149] {
        let v = 81.0 + (200.0 - 81.0) * step as f64 / 149.0;
        let v = if step == 149 { 200.0 } else { v };
        let single = ok(&[
            "cameras",
            "--preset",
            "bishop-afocal",
            "--set",
            &format!("main_lens.position={v:?}"),
            "--columns",
            "camera,center_x_mm,view_direction_deg,dof_far_z_mm",
        ]);
        let want: Vec<&str> = single.lines().skip(1).collect();
        let got: Vec<&str> = lines[1 + step * 15..1 + (step + 1) * 15]
            .iter()
            .map(|l| l.split_once(',').expect("a lead column").1)
            .collect();
        assert_eq!(got, want, "step {step} (H_z = {v})");
        let lead = lines[1 + step * 15].split_once(',').unwrap().0;
        assert_eq!(lead.parse::<f64>().unwrap(), v, "step {step}");
    }
}

#[test]
fn sweep_other_keys_and_summary() {
    // Sensor distance through b = f_p: focused, afocal, focused.
    let t = parse_csv(&ok(&[
        "sweep",
        "--preset",
        "bishop-focused",
        "--vary",
        "mla.sensor_distance=0.3:0.4:3",
        "--summary",
    ]));
    assert_eq!(t.1.len(), 3);
    assert_eq!(column(&t, "cameras"), ["273", "15", "273"]);
    assert_eq!(column(&t, "qw_table_ii")[1], "F");
    let n = parse_csv(&ok(&[
        "sweep",
        "--preset",
        "bishop-focused",
        "--vary",
        "mla.lenses=100:273:2",
        "--columns",
        "mla.lenses,camera",
    ]));
    assert_eq!(n.0, ["mla.lenses", "camera"]);
    assert_eq!(n.1.len(), 100 + 273);
    assert_eq!(n.1[0], ["100", "0"]);
    let log = parse_csv(&ok(&[
        "sweep",
        "--preset",
        "bishop-focused",
        "--vary",
        "main_lens.position=100:10000:3",
        "--log",
        "--summary",
        "--columns",
        "cameras",
    ]));
    let v: Vec<f64> = column(&log, "main_lens.position")
        .iter()
        .map(|s| num(s))
        .collect();
    assert_eq!(v[0], 100.0);
    assert!((v[1] - 1000.0).abs() < 1e-9);
    assert_eq!(v[2], 10000.0);
}

#[test]
fn phase_space_cells() {
    let t = parse_csv(&ok(&[
        "phase-space",
        "--preset",
        "bishop-focused",
        "--plane",
        "pw",
    ]));
    assert_eq!(
        t.0.join(","),
        "camera,element,u0_mm,s0,u1_mm,s1,u2_mm,s2,u3_mm,s3"
    );
    assert_eq!(t.1.len(), 4095);
    // At P_W the cells of one camera share its aperture: the u range of
    // every cell of camera 0 is the same micro-lens image.
    let u0: Vec<f64> = t.1[..15].iter().map(|r| num(&r[2])).collect();
    assert!(u0.windows(2).all(|w| (w[0] - w[1]).abs() < 1e-9), "{u0:?}");
    let z = parse_csv(&ok(&[
        "phase-space",
        "--preset",
        "bishop-afocal",
        "--plane-z",
        "-20",
        "--columns",
        "camera,element,s0",
    ]));
    assert_eq!(z.0, ["camera", "element", "s0"]);
    assert_eq!(z.1.len(), 4095);
}

#[test]
fn presets_list_and_validate() {
    let t = parse_csv(&ok(&["presets"]));
    assert_eq!(t.0, ["name", "description", "source", "assumed"]);
    let names: Vec<&str> = column(&t, "name");
    assert_eq!(names, eca_io::config::preset_names());
    assert!(names.len() >= 5);
    for name in names {
        let out = ok(&["validate", "--preset", name]);
        assert!(out.starts_with(&format!("valid: preset `{name}`")), "{out}");
        assert!(out.contains("virtual cameras"), "{out}");
        // Every preset also runs through every table command; the only
        // message is the existence warning of a preset without an exact ECA.
        for cmd in ["cameras", "planes"] {
            let o = eca(&[cmd, "--preset", name]);
            assert!(o.status.success(), "{cmd} {name}: {}", stderr(&o));
            let err = stderr(&o);
            if name == "lytro-illum" {
                assert!(err.contains("no exact sub-aperture ECA"), "{err}");
                assert_eq!(err.lines().count(), 1, "{err}");
            } else {
                assert_eq!(err, "", "{cmd} {name} wrote to stderr");
            }
        }
    }
    let lytro = ok(&["validate", "--preset", "lytro-f01"]);
    assert!(
        lytro.contains("mla.focal_length = 0.025 is assumed"),
        "{lytro}"
    );
}

#[test]
fn toml_and_json_configs_agree() {
    let dir = tempfile::tempdir().unwrap();
    let spec = eca_core::CameraSpec::table_i_afocal();
    let json = dir.path().join("afocal.json");
    std::fs::write(&json, serde_json::to_string_pretty(&spec).unwrap()).unwrap();
    let toml_path = dir.path().join("afocal.toml");
    std::fs::write(&toml_path, toml::to_string(&spec).unwrap()).unwrap();
    let from_json = ok(&["cameras", "--config", json.to_str().unwrap()]);
    let from_toml = ok(&["cameras", "--config", toml_path.to_str().unwrap()]);
    let from_preset = ok(&["cameras", "--preset", "bishop-afocal"]);
    assert_eq!(from_json, from_toml);
    assert_eq!(from_toml, from_preset);
}

#[test]
fn bad_input_is_one_line_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let preset = eca_io::config::find_preset("bishop-focused").unwrap().text;
    let misspelt = dir.path().join("misspelt.toml");
    std::fs::write(&misspelt, preset.replace("pitch = 0.135", "pich = 0.135")).unwrap();
    let wrong_type = dir.path().join("wrong.json");
    let mut json: serde_json::Value =
        serde_json::to_value(eca_core::CameraSpec::table_i_focused()).unwrap();
    json["sensor"]["pixels"] = serde_json::json!("many");
    std::fs::write(&wrong_type, json.to_string()).unwrap();
    let broken = dir.path().join("broken.toml");
    std::fs::write(&broken, "[sensor\npixels = 1\n").unwrap();
    let invalid = dir.path().join("invalid.toml");
    std::fs::write(&invalid, preset.replace("lenses = 273", "lenses = 0")).unwrap();
    let (m, w, b, i) = (
        misspelt.to_str().unwrap(),
        wrong_type.to_str().unwrap(),
        broken.to_str().unwrap(),
        invalid.to_str().unwrap(),
    );
    let cases: &[(&[&str], &[&str])] = &[
        (&["cameras"], &["no camera given", "--preset", "--config"]),
        (
            &["cameras", "--preset", "bishop-focussed"],
            &["unknown preset", "did you mean `bishop-focused`"],
        ),
        (
            &["cameras", "--config", m],
            &["unknown parameter `mla.pich`", "did you mean `mla.pitch`"],
        ),
        (
            &["cameras", "--config", w],
            &["sensor.pixels = \"many\"", "an integer"],
        ),
        (&["cameras", "--config", b], &["invalid TOML at line 1"]),
        (&["cameras", "--config", i], &["mla.lenses = 0", "allowed"]),
        (&["cameras", "--config", "camera.yaml"], &[".toml or .json"]),
        (
            &["cameras", "--config", "/nonexistent/x.toml"],
            &["cannot read"],
        ),
        (
            &[
                "cameras",
                "--preset",
                "bishop-focused",
                "--set",
                "main_lens.postion=1",
            ],
            &["main_lens.postion", "did you mean `main_lens.position`"],
        ),
        (
            &[
                "cameras",
                "--preset",
                "bishop-focused",
                "--set",
                "mla.pitch=-0.1",
            ],
            &["--set mla.pitch=-0.1", "mla.pitch = -0.1", "allowed"],
        ),
        (
            &[
                "cameras",
                "--preset",
                "bishop-focused",
                "--set",
                "sensor.pixels=ten",
            ],
            &["sensor.pixels", "`ten` is not a number"],
        ),
        (
            &[
                "cameras",
                "--preset",
                "bishop-focused",
                "--columns",
                "camera,centre_x_mm",
            ],
            &[
                "unknown column `centre_x_mm`",
                "did you mean `center_x_mm`",
                "valid columns: camera,",
            ],
        ),
        (
            &[
                "sweep",
                "--preset",
                "bishop-focused",
                "--vary",
                "main_lens.position=-10:100:12",
            ],
            &[
                "step 1 of 12",
                "main_lens.position = -10",
                "in front of the MLA",
            ],
        ),
        (
            &[
                "sweep",
                "--preset",
                "bishop-focused",
                "--vary",
                "mla.pitch=0.135:0.001:3",
            ],
            &[
                "step 3 of 3",
                "mla.pitch = 0.001",
                "mla.pitch >= sensor.pixel_pitch",
            ],
        ),
        (
            &[
                "sweep",
                "--preset",
                "bishop-focused",
                "--vary",
                "mla.pich=1:2:3",
            ],
            &["unknown parameter `mla.pich`", "did you mean `mla.pitch`"],
        ),
        (
            &[
                "sweep",
                "--preset",
                "bishop-focused",
                "--vary",
                "mla.pitch=1:2",
            ],
            &["START:STOP:N"],
        ),
        (
            &[
                "phase-space",
                "--preset",
                "bishop-focused",
                "--set",
                "main_lens.position=80",
                "--plane",
                "pw",
            ],
            &["--plane pw", "at infinity"],
        ),
        (
            &["phase-space", "--preset", "bishop-focused"],
            &["--plane-z", "--plane pw|qw"],
        ),
        (
            &["cameras", "--preset", "bishop-focused", "--colums", "x"],
            &["'--colums'", "--columns"],
        ),
        (&["frobnicate"], &["frobnicate", "allowed: cameras"]),
        (
            &[
                "cameras",
                "--preset",
                "bishop-focused",
                "-o",
                "/nonexistent/dir/out.csv",
            ],
            &["-o /nonexistent/dir/out.csv", "does not exist"],
        ),
    ];
    for (args, needles) in cases {
        fails(args, 2, needles);
    }
}

#[test]
fn closed_stdout_ends_quietly() {
    let mut child = Command::new(eca_bin())
        .args([
            "sweep",
            "--preset",
            "bishop-focused",
            "--vary",
            "main_lens.position=81:200:1000",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    for _ in 0..3 {
        lines.next().unwrap().unwrap();
    }
    drop(lines);
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}: {err}");
    assert_eq!(err, "");
}

#[test]
fn output_files_are_atomic() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cams.csv");
    let o = out.to_str().unwrap();
    // Success: the file holds what stdout would.
    assert_eq!(ok(&["cameras", "--preset", "bishop-afocal", "-o", o]), "");
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, ok(&["cameras", "--preset", "bishop-afocal"]));
    // A failing run leaves the existing file untouched and no temporary.
    fails(
        &[
            "sweep",
            "--preset",
            "bishop-focused",
            "--vary",
            "main_lens.position=1:-1:3",
            "-o",
            o,
        ],
        2,
        &["step 2 of 3"],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), written);
    // A failing run leaves no new file.
    let fresh = dir.path().join("fresh.csv");
    fails(
        &[
            "cameras",
            "--preset",
            "bishop-focused",
            "--set",
            "mla.lenses=0",
            "-o",
            fresh.to_str().unwrap(),
        ],
        2,
        &["mla.lenses = 0"],
    );
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["cams.csv"]);
}

#[test]
fn help_and_version_succeed() {
    let o = eca(&["--help"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("cameras"));
    let o = eca(&["--version"]);
    assert!(o.status.success());
    assert!(stdout(&o).starts_with("eca "));
}

#[test]
fn physical_camera_array() {
    // Every row equals the core's `VirtualCamera::physical` (issue 7,
    // item 6), cell for cell.
    let t = parse_csv(&ok(&[
        "physical",
        "--preset",
        "bishop-focused",
        "--focal-length",
        "10",
    ]));
    assert_eq!(
        t.0.join(","),
        "camera,center_x_mm,center_z_mm,aperture_mm,f_number,sensor_distance_mm,pixel_pitch_mm,realisable"
    );
    let eca = eca_core::Eca::new(&eca_core::CameraSpec::table_i_focused().validate().unwrap());
    assert_eq!(t.1.len(), eca.len());
    for i in [0usize, 136, 272] {
        let p = eca.camera(i).unwrap().physical(10.0).unwrap();
        let row = &t.1[i];
        let f = |k: usize| row[k].parse::<f64>().unwrap();
        assert_eq!(f(1), p.centre.0);
        assert_eq!(f(2), p.centre.1);
        assert_eq!(f(3), p.aperture);
        assert_eq!(f(4), p.f_number);
        assert_eq!(f(5), p.sensor_distance.to_f64());
        assert_eq!(f(6), p.pixel_pitch.to_f64());
        assert_eq!(row[7], "true");
    }
    // Centres at infinity (H_z = f_H) have no physical camera: empty cells.
    let inf = parse_csv(&ok(&[
        "physical",
        "--preset",
        "bishop-focused",
        "--focal-length",
        "10",
        "--set",
        "main_lens.position=80",
        "--columns",
        "camera,sensor_distance_mm",
    ]));
    assert!(inf.1.iter().all(|r| r[1].is_empty()));
    fails(
        &[
            "physical",
            "--preset",
            "bishop-focused",
            "--focal-length",
            "0",
        ],
        2,
        &["--focal-length", "nonzero"],
    );
    fails(
        &[
            "physical",
            "--preset",
            "bishop-focused",
            "--focal-length",
            "inf",
        ],
        2,
        &["--focal-length"],
    );
}

/// Only what is asked: each column alone (the core computing only the
/// properties it reads) equals, byte for byte, that column of the full table,
/// for cameras and for a main-lens sweep, on focused (the filtered path) and
/// afocal cameras.
#[test]
fn each_column_alone_equals_the_full_table() {
    for preset in ["bishop-focused", "bishop-afocal", "lumsdaine-focused-2009"] {
        for sweep in [false, true] {
            let mut base: Vec<&str> = if sweep {
                vec![
                    "sweep",
                    "--preset",
                    preset,
                    "--vary",
                    "main_lens.position=90:130:3",
                ]
            } else {
                vec!["cameras", "--preset", preset]
            };
            let full = parse_csv(&ok(&base));
            base.push("--columns");
            for (j, name) in full.0.iter().enumerate() {
                if sweep && j == 0 {
                    continue;
                }
                let mut args = base.clone();
                args.push(name);
                let one = parse_csv(&ok(&args));
                let k = usize::from(sweep);
                assert_eq!(one.0.len(), k + 1, "{preset} {name}");
                for (r, (a, b)) in one.1.iter().zip(&full.1).enumerate() {
                    assert_eq!(a[k], b[j], "{preset} sweep={sweep} {name} row {r}");
                }
            }
        }
    }
}
