//! A bounded fuzz test of the `eca` command through the built binary:
//! valid and mutated configurations (both formats) and arguments, each run
//! checked against the promises of docs/reliability.md — exit code 0, 1 or
//! 2 and never a signal; on failure one `eca: error:` line (after any
//! `warning:` lines), nothing on stdout and no file left behind; on success
//! no `NaN` anywhere and a CSV table whose rows all have the header's width.
//!
//! Deterministic (a fixed proptest seed); `ECA_FUZZ_CASES` sets the number
//! of runs (default 160; `.ci/run` uses more). The long campaigns are the
//! `cargo fuzz` targets in `fuzz/`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRng, TestRunner};

use super::cli::eca_bin;

const PRESETS: &[&str] = &[
    "bishop-focused",
    "bishop-afocal",
    "lytro-f01",
    "lumsdaine-focused-2009",
    "camera-array",
    "programmable-aperture",
    "external-lens-array",
    "kaleidocamera",
    "lytro-illum",
    "raytrix-multifocus",
];

/// Commands whose output is a CSV table, with arguments they need.
const COMMANDS: &[&[&str]] = &[
    &["cameras"],
    &["planes"],
    &["elements"],
    &["matching"],
    &["physical", "--focal-length", "20"],
    &["axis", "--at", "150,300,1000,inf"],
    &["phase-space"],
    &["sweep", "--vary", "sensor.pixels=100:400:3", "--summary"],
    &["validate"],
    &["focus", "--types"],
    &["see", "--at", "0,0,1000;1,-1,500"],
    &[
        "map",
        "--x-range",
        "-2:2",
        "--z-range",
        "200:2000",
        "--nx",
        "3",
        "--nz",
        "3",
    ],
];

const KEYS: &[&str] = &[
    "sensor.pixels",
    "sensor.pixel_pitch",
    "mla.pitch",
    "mla.lenses",
    "mla.focal_length",
    "mla.sensor_distance",
    "mla.shift",
    "main_lens.position",
    "main_lens.focal_length",
    "main_lens.principal_plane_separation",
    "eca.pairing",
    "eca.grouping",
    "eca.vignetting",
    "mla.rotation",
    "mla.row_pitch",
    "mla.lenses_y",
    "sensor.pixels_y",
    "dmu.count",
    "dmu.pitch",
    "dmu.aperture",
    "main.0.position",
    "relay.0.focal_length",
    "sensor.distance",
    "mla.pich",
    "nonsense",
];

const VALUES: &[&str] = &[
    "0",
    "1",
    "-1",
    "0.5",
    "3",
    "100",
    "1e-300",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "abc",
    "",
    "1e9",
    "2147483648",
    "all",
    "true",
    "maybe",
    "micro-image-centre",
];

/// One mutation of a preset's TOML text.
#[derive(Clone, Debug)]
enum Mutation {
    None,
    DeleteLine(usize),
    DuplicateLine(usize),
    ReplaceNumber(usize, &'static str),
    Truncate(usize),
    Json,
}

fn mutate(text: &str, m: &Mutation) -> (String, &'static str) {
    let lines: Vec<&str> = text.lines().collect();
    let pick = |i: usize| i % lines.len().max(1);
    let out = match m {
        Mutation::None | Mutation::Json => text.to_owned(),
        Mutation::DeleteLine(i) => {
            let k = pick(*i);
            lines
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
        }
        Mutation::DuplicateLine(i) => {
            let k = pick(*i);
            let mut v = lines.clone();
            v.insert(k, lines[k]);
            v.join("\n")
        }
        Mutation::ReplaceNumber(i, value) => {
            let k = pick(*i);
            lines
                .iter()
                .enumerate()
                .map(|(j, l)| match (j == k, l.split_once('=')) {
                    (true, Some((key, _))) => format!("{key}= {value}"),
                    _ => (*l).to_owned(),
                })
                .collect::<Vec<_>>()
                .join("\n")
        }
        Mutation::Truncate(i) => {
            let mut end = i % text.len().max(1);
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            text[..end].to_owned()
        }
    };
    let ext = if matches!(m, Mutation::Json) {
        "json"
    } else {
        "toml"
    };
    (out, ext)
}

/// A TOML preset as JSON (same tree), through the toml and serde_json crates.
fn toml_to_json(text: &str) -> String {
    let v: toml::Value = toml::from_str(text).expect("a preset parses");
    serde_json::to_string(&v).expect("JSON")
}

fn strategy() -> impl Strategy<Value = (usize, usize, Mutation, Vec<(usize, usize)>, bool)> {
    let mutation = prop_oneof![
        3 => Just(Mutation::None),
        1 => Just(Mutation::Json),
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        2 => (any::<usize>(), proptest::sample::select(VALUES))
            .prop_map(|(i, v)| Mutation::ReplaceNumber(i, v)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
    ];
    (
        0..PRESETS.len(),
        0..COMMANDS.len(),
        mutation,
        proptest::collection::vec((0..KEYS.len(), 0..VALUES.len()), 0..3),
        any::<bool>(),
    )
}

/// Runs `eca` with a hang guard (a run that does not end in two minutes
/// is a failure: nothing here is that large). Output is read while it runs.
fn run(args: &[String]) -> std::process::Output {
    let child = Command::new(eca_bin())
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("running eca");
    let pid = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(Duration::from_secs(120)) {
        Ok(out) => out.expect("output"),
        Err(_) => {
            let _ = Command::new("kill").args(["-9", &pid.to_string()]).status();
            panic!("eca {args:?} did not finish");
        }
    }
}

fn check(args: &[String], out_file: Option<&Path>, dir: &Path) -> Result<bool, TestCaseError> {
    let o = run(args);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let code = o.status.code();
    prop_assert!(
        matches!(code, Some(0..=2)),
        "eca {args:?}: status {:?}\n{stderr}",
        o.status
    );
    let lines: Vec<&str> = stderr.lines().collect();
    if code == Some(0) {
        prop_assert!(
            lines.iter().all(|l| l.starts_with("warning: ")),
            "eca {args:?}: stderr on success: {stderr}"
        );
        let text = match out_file {
            Some(p) => std::fs::read_to_string(p).unwrap_or_default(),
            None => stdout.to_string(),
        };
        prop_assert!(!text.contains("NaN"), "eca {args:?}: NaN in\n{text}");
        if args[0] != "validate" {
            let mut rows = text.lines();
            let width = rows.next().map_or(0, |h| h.split(',').count());
            prop_assert!(width > 0, "eca {args:?}: no header");
            for r in rows {
                prop_assert_eq!(r.split(',').count(), width, "eca {:?}: row {}", args, r);
            }
        }
    } else {
        let last = lines.last().copied().unwrap_or("");
        prop_assert!(
            last.starts_with("eca: error: ") && !last.contains("panicked"),
            "eca {args:?}: {stderr}"
        );
        prop_assert!(
            lines[..lines.len() - 1]
                .iter()
                .all(|l| l.starts_with("warning: ")),
            "eca {args:?}: more than one error line: {stderr}"
        );
        prop_assert!(stdout.is_empty(), "eca {args:?}: output on failure");
        if let Some(p) = out_file {
            prop_assert!(!p.exists(), "eca {args:?}: left {}", p.display());
        }
    }
    // Never a temporary file left beside the output.
    let stray: Vec<_> = std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".eca-"))
        .collect();
    prop_assert!(stray.is_empty(), "eca {args:?}: left {stray:?}");
    Ok(code == Some(0))
}

#[test]
fn mutated_configs_and_arguments_keep_the_promises() {
    let cases: u32 = std::env::var("ECA_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(160);
    let dir = tempfile::tempdir().expect("tempdir");
    let checked = std::cell::Cell::new(0u32);
    let failures_seen = std::cell::Cell::new(0u32);
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    runner
        .run(&strategy(), |(preset, command, mutation, sets, to_file)| {
            let text = eca_io::config::find_preset(PRESETS[preset])
                .expect("preset")
                .text;
            let (body, ext) = mutate(text, &mutation);
            let body = if ext == "json" {
                toml_to_json(&body)
            } else {
                body
            };
            let config = dir.path().join(format!("camera.{ext}"));
            std::fs::write(&config, body).expect("write config");
            let mut args: Vec<String> = COMMANDS[command].iter().map(|s| s.to_string()).collect();
            args.push("--config".into());
            args.push(config.display().to_string());
            for (k, v) in sets {
                args.push("--set".into());
                args.push(format!("{}={}", KEYS[k], VALUES[v]));
            }
            let out = dir.path().join("out.csv");
            let _ = std::fs::remove_file(&out);
            if to_file {
                args.push("-o".into());
                args.push(out.display().to_string());
            }
            let success = check(&args, to_file.then_some(out.as_path()), dir.path())?;
            checked.set(checked.get() + 1);
            if !success {
                failures_seen.set(failures_seen.get() + 1);
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    // Both sides were exercised: valid runs and refused ones.
    let (n, f) = (checked.get(), failures_seen.get());
    println!("{n} runs checked, {f} of them refused");
    assert_eq!(n, cases);
    assert!(
        f >= cases / 10 && f <= cases - cases / 10,
        "{f} of {n} refused"
    );
}
