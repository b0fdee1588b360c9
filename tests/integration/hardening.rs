//! Regression tests of the hardening campaign: what `eca` does with odd
//! output targets, closed streams and signals (docs/reliability.md lists
//! each promise with the test that checks it).

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};

use super::cli::{eca, eca_bin, ok};

#[cfg(unix)]
fn mkfifo(path: &Path) {
    let st = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(st.success());
}

#[cfg(unix)]
fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(path)
        .map(|m| m.file_type().is_fifo())
        .unwrap_or(false)
}

/// `-o FIFO`: written in place (the reader gets the table), the FIFO stays.
#[cfg(unix)]
#[test]
fn output_to_a_fifo_is_written_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut s = String::new();
            std::fs::File::open(&fifo)
                .unwrap()
                .read_to_string(&mut s)
                .unwrap();
            s
        })
    };
    let o = eca(&[
        "cameras",
        "--preset",
        "bishop-afocal",
        "-o",
        fifo.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    let got = reader.join().unwrap();
    assert_eq!(got, ok(&["cameras", "--preset", "bishop-afocal"]));
    assert!(is_fifo(&fifo), "the FIFO was replaced");
    // Nothing else was left in the directory.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// `-o LINK`: the link is followed, the file it names replaced, the link
/// stays a link; a dangling link creates the file it names.
#[cfg(unix)]
#[test]
fn output_through_a_symlink_replaces_the_file_it_names() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let target = sub.join("cams.csv");
    std::fs::write(&target, "old\n").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("sub/cams.csv", &link).unwrap();
    // A chain: link2 -> link.csv -> sub/cams.csv.
    let link2 = dir.path().join("link2.csv");
    std::os::unix::fs::symlink(&link, &link2).unwrap();
    let want = ok(&["cameras", "--preset", "bishop-afocal"]);
    let o = eca(&[
        "cameras",
        "--preset",
        "bishop-afocal",
        "-o",
        link2.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    for l in [&link, &link2] {
        assert!(
            std::fs::symlink_metadata(l)
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), want);
    // The temporary file was made beside the target, and is gone.
    assert_eq!(std::fs::read_dir(&sub).unwrap().count(), 1);

    let dangling = dir.path().join("dangling.csv");
    std::os::unix::fs::symlink("sub/new.csv", &dangling).unwrap();
    let o = eca(&[
        "cameras",
        "--preset",
        "bishop-afocal",
        "-o",
        dangling.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    assert_eq!(std::fs::read_to_string(sub.join("new.csv")).unwrap(), want);
    assert!(
        std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink()
    );

    // A loop of links is bad input naming the option.
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    std::os::unix::fs::symlink(&b, &a).unwrap();
    std::os::unix::fs::symlink(&a, &b).unwrap();
    super::cli::fails(
        &[
            "cameras",
            "--preset",
            "bishop-afocal",
            "-o",
            a.to_str().unwrap(),
        ],
        2,
        &["-o", "symbolic links"],
    );
}

/// Devices are written in place: through a link in a scratch directory (so
/// that a regression replaces the link, never the system's device),
/// `/dev/null` takes the output with exit 0 and `/dev/full` is a write
/// error, exit 1; both devices stay devices.
#[cfg(target_os = "linux")]
#[test]
fn output_to_devices_is_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    for (dev, code) in [("/dev/null", 0), ("/dev/full", 1)] {
        if !Path::new(dev).exists() {
            continue;
        }
        let link = dir.path().join(dev.trim_start_matches("/dev/"));
        std::os::unix::fs::symlink(dev, &link).unwrap();
        let o = eca(&[
            "cameras",
            "--preset",
            "bishop-focused",
            "-o",
            link.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(code), "{dev}: {err}");
        if code == 1 {
            assert_eq!(err.lines().count(), 1, "{err}");
            assert!(err.starts_with("eca: error: writing"), "{err}");
            assert!(err.contains("No space left on device"), "{err}");
        } else {
            assert_eq!(err, "");
        }
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink(),
            "{dev}: the link was replaced"
        );
        assert!(std::fs::metadata(dev).unwrap().file_type().is_char_device());
    }
    // Only the two links: no temporary file anywhere near.
    assert!(std::fs::read_dir(dir.path()).unwrap().count() <= 2);
}

/// `-o FILE` over an existing file keeps that file's permissions.
#[cfg(unix)]
#[test]
fn output_file_keeps_its_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("cams.csv");
    std::fs::write(&f, "old").unwrap();
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o640)).unwrap();
    ok(&[
        "cameras",
        "--preset",
        "bishop-afocal",
        "-o",
        f.to_str().unwrap(),
    ]);
    let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}

/// A warning written to a closed stderr does not end the command: the
/// table is complete and the exit code 0 (before: a panic, exit 101).
#[test]
fn warnings_to_a_closed_stderr_are_dropped() {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(eca_bin())
        .args([
            "cameras",
            "--preset",
            "bishop-afocal",
            "--set",
            "eca.pairing=micro-image-centre",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(writer)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.lines().count() > 2, "{out}");
    // The same command does warn when stderr is open.
    let o = eca(&[
        "cameras",
        "--preset",
        "bishop-afocal",
        "--set",
        "eca.pairing=micro-image-centre",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).starts_with("warning: "));
}

/// SIGINT and SIGTERM while a long sweep writes to `-o FILE`: the temporary
/// file is removed, the destination never appears, and the process ends as
/// killed by that signal.
#[cfg(unix)]
#[test]
fn signals_leave_no_temporary_file() {
    use std::os::unix::process::ExitStatusExt;
    for (sig, num) in [("TERM", 15), ("INT", 2)] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sweep.csv");
        let mut child = Command::new(eca_bin())
            .args([
                "sweep",
                "--preset",
                "bishop-focused",
                "--vary",
                "main_lens.position=81:200:10000000",
                "-o",
                out.to_str().unwrap(),
            ])
            .stdin(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Wait until the temporary file exists (the sweep is under way).
        let started = std::time::Instant::now();
        while std::fs::read_dir(dir.path()).unwrap().count() == 0 {
            assert!(
                started.elapsed().as_secs() < 60,
                "no temporary file appeared"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
        let st = Command::new("kill")
            .args([format!("-{sig}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(num), "SIG{sig}: {status:?}");
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(left.is_empty(), "SIG{sig} left {left:?}");
    }
}

/// A negative value after a space is the option's value, not a flag:
/// valid ones work, invalid ones are bad input naming the option and what
/// is allowed (before: "unexpected argument '-5' found").
#[test]
fn negative_values_after_a_space_are_values() {
    use super::cli::fails;
    let out = ok(&[
        "axis",
        "--preset",
        "bishop-focused",
        "--x",
        "-1",
        "--from",
        "-5",
        "--to",
        "10",
        "--steps",
        "3",
    ]);
    assert_eq!(out.lines().count(), 4, "{out}");
    assert!(out.lines().nth(1).unwrap().starts_with("-5.0,"), "{out}");
    let cases: &[(&[&str], &[&str])] = &[
        (
            &[
                "phase-space",
                "--preset",
                "bishop-focused",
                "--plane-z",
                "-inf",
            ],
            &["--plane-z -inf", "allowed"],
        ),
        (
            &[
                "map",
                "--preset",
                "bishop-focused",
                "--x-range",
                "-1:1",
                "--z-range",
                "100:200",
                "--nx",
                "-1",
            ],
            &["--nx", "-1", "allowed"],
        ),
        (
            &[
                "simulate-rays",
                "--preset",
                "lytro-f01",
                "--displacements",
                "0:1:2",
                "--tilt",
                "-inf",
            ],
            &["--tilt -inf", "allowed"],
        ),
        (
            &[
                "axis",
                "--preset",
                "bishop-focused",
                "--from",
                "1",
                "--to",
                "2",
                "--steps",
                "-3",
            ],
            &["--steps", "allowed"],
        ),
    ];
    for (args, needles) in cases {
        fails(args, 2, needles);
    }
}

/// Bad input is exit 2 with one line naming the file, key or option: a
/// missing `--at-file`, TOML and JSON duplicate keys, an integer beyond 64
/// bits, JSON `NaN` and `null`, `--set KEY=nan`, a config beyond the size
/// limit, and `eca` without a command.
#[test]
fn bad_input_names_the_key() {
    use super::cli::fails;
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    fails(
        &[
            "axis",
            "--preset",
            "bishop-focused",
            "--at-file",
            "/nonexistent/depths",
        ],
        2,
        &["--at-file /nonexistent/depths", "cannot read"],
    );
    let cases = [
        (
            "dup.toml",
            "[sensor]\npixel_pitch = 0.01\npixel_pitch = 0.02\n",
            "sensor.pixel_pitch",
        ),
        (
            "big.toml",
            "[sensor]\npixels = 99999999999999999999999\n",
            "sensor.pixels",
        ),
        (
            "dup.json",
            r#"{"sensor": {"pixels": 3, "pixels": 4}}"#,
            "sensor.pixels",
        ),
        (
            "nan.json",
            r#"{"sensor": {"pixel_pitch": NaN}}"#,
            "sensor.pixel_pitch",
        ),
        (
            "null.json",
            r#"{"sensor": {"pixel_pitch": null}}"#,
            "sensor.pixel_pitch",
        ),
    ];
    for (name, text, key) in cases {
        let p = file(name, text);
        fails(&["validate", "--config", &p], 2, &[key]);
    }
    fails(
        &[
            "cameras",
            "--preset",
            "bishop-focused",
            "--set",
            "mla.shift_y=nan",
        ],
        2,
        &["mla.shift_y", "not a number", "allowed"],
    );
    let big = file("huge.toml", &"# padding\n".repeat(1_800_000));
    fails(
        &["validate", "--config", &big],
        2,
        &["--config", "at most 16 MiB"],
    );
    let o = eca(&[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("no command given; allowed: cameras"), "{err}");
}

/// Ranges whose width overflows f64 are sampled without NaN (before: an
/// internal error, exit 1, and a PNG of NaN points with exit 0).
#[test]
fn overflowing_ranges_give_finite_samples() {
    let out = ok(&[
        "axis",
        "--preset",
        "bishop-focused",
        "--from",
        "-1.7e308",
        "--to",
        "1.7e308",
        "--steps",
        "3",
        "--columns",
        "z_mm",
    ]);
    let z: Vec<f64> = out.lines().skip(1).map(|l| l.parse().unwrap()).collect();
    assert_eq!(z, [-1.7e308, 0.0, 1.7e308]);
    let out = ok(&[
        "map",
        "--preset",
        "bishop-focused",
        "--x-range",
        "-1e308:1e308",
        "--z-range",
        "100:200",
        "--nx",
        "3",
        "--nz",
        "2",
        "--columns",
        "x_mm,z_mm",
    ]);
    assert_eq!(out.lines().nth(2), Some("0.0,100.0"), "{out}");
    // A sweep over such a range is bad input naming its first bad step.
    super::cli::fails(
        &[
            "sweep",
            "--preset",
            "bishop-focused",
            "--vary",
            "mla.shift=-1.7e308:1.7e308:3",
            "--summary",
        ],
        2,
        &["--vary mla.shift: step 1 of 3", "allowed"],
    );
}

/// Impossible sizes are refused up front with the parameter named: a DMU of
/// a billion elements (before: a minute and gigabytes for three cameras),
/// the general path's element budget in sweeps, `validate` and `matching`
/// (before: skipped), a PNG map beyond 4096 × 4096 (before: 6 GB asked up
/// front).
#[test]
fn impossible_sizes_are_refused_up_front() {
    use super::cli::fails;
    fails(
        &[
            "cameras",
            "--preset",
            "camera-array",
            "--set",
            "dmu.count=1000000000",
        ],
        2,
        &["dmu.count = 1000000000", "allowed: at most 1000000"],
    );
    fails(
        &[
            "cameras",
            "--preset",
            "camera-array",
            "--set",
            "dmu.count_y=1000000000",
        ],
        2,
        &["dmu.count_y", "allowed: at most 1000000"],
    );
    for cmd in ["validate", "matching"] {
        fails(
            &[
                cmd,
                "--preset",
                "programmable-aperture",
                "--set",
                "sensor.pixels=900000000",
            ],
            2,
            &[
                "sensor.pixels",
                "two-aperture elements",
                "allowed: at most 16000000",
            ],
        );
    }
    fails(
        &[
            "sweep",
            "--preset",
            "programmable-aperture",
            "--vary",
            "sensor.pixels=100:900000000:2",
            "--summary",
        ],
        2,
        &["sensor.pixels", "allowed: at most 16000000"],
    );
    fails(
        &[
            "map",
            "--preset",
            "bishop-focused",
            "--x-range",
            "-1:1",
            "--z-range",
            "100:200",
            "--nx",
            "20000",
            "--nz",
            "20000",
            "--format",
            "png",
        ],
        2,
        &["--nx 20000 --nz 20000", "allowed: at most 16777216"],
    );
}

/// A Q_W-centred afocal camera whose micro-lens spans 10¹¹ pixels answers
/// with its three cameras (before: a loop over every pixel offset that
/// never finished).
#[test]
fn huge_pitch_ratios_answer_in_proportion_to_the_output() {
    let out = ok(&[
        "cameras",
        "--preset",
        "bishop-afocal",
        "--set",
        "mla.pitch=900000000",
        "--set",
        "mla.lenses=3",
        "--set",
        "sensor.pixels=3",
        "--columns",
        "camera,center_x_mm",
    ]);
    assert_eq!(out.lines().count(), 4, "{out}");
}

/// A grid whose sections' centres lie on different planes (x Q_W-centred,
/// y falling back to P_W-centred) says why, exit 2, instead of printing a
/// header alone with exit 0; the P_W-centred grid of the same camera works.
#[test]
fn a_grid_without_a_common_centre_plane_says_why() {
    let base = [
        "grid",
        "--preset",
        "bishop-afocal",
        "--set",
        "sensor.pixels_y=100",
        "--set",
        "mla.lenses_y=7",
        "--set",
        "mla.pitch_y=0.13",
    ];
    super::cli::fails(
        &base,
        2,
        &[
            "no two-dimensional camera",
            "z = 180 mm",
            "z = 500 mm",
            "eca.afocal_centre",
        ],
    );
    let mut pw = base.to_vec();
    pw.extend(["--set", "eca.afocal_centre=pw"]);
    let out = ok(&pw);
    assert!(out.lines().count() > 1, "{out}");
}
