//! `eca axis` and `eca map` end to end: field properties through the binary.

use super::cli::{column, eca, fails, num, ok, parse_csv};

#[test]
fn axis_rows_follow_the_depths() {
    let t = parse_csv(&ok(&[
        "axis",
        "--preset",
        "bishop-focused",
        "--from",
        "150",
        "--to",
        "1000",
        "--steps",
        "18",
    ]));
    assert_eq!(t.1.len(), 18);
    assert_eq!(
        t.0,
        [
            "z_mm",
            "cameras_seeing",
            "baseline_mm",
            "baseline_theory_mm",
            "trans_accuracy_mm",
            "trans_accuracy_theory_mm",
            "long_accuracy_mm",
            "long_accuracy_theory_mm",
            "in_dof"
        ]
    );
    // Real baselines are whole numbers of camera spacings (0.54 mm at
    // H_z = 100) and never above the theoretical ones.
    for (b, bt) in column(&t, "baseline_mm")
        .iter()
        .zip(column(&t, "baseline_theory_mm"))
    {
        if b.is_empty() {
            continue;
        }
        let steps = num(b) / 0.54;
        assert!((steps - steps.round()).abs() < 1e-9, "{b}");
        if bt != "inf" {
            assert!(num(b) <= num(bt) * (1.0 + 1e-12), "{b} > {bt}");
        }
    }
}

#[test]
fn axis_at_lists_files_and_infinity() {
    let out = ok(&[
        "axis",
        "--preset",
        "bishop-focused",
        "--at",
        "180,500,inf",
        "--columns",
        "z_mm,cameras_seeing,baseline_mm,baseline_theory_mm,trans_accuracy_mm",
    ]);
    let t = parse_csv(&out);
    // At the front focal plane every camera sees the axis and the
    // theoretical baseline is infinite (paper Fig. 11, focused).
    assert_eq!(t.1[0], ["180.0", "273", "146.88", "inf", &t.1[0][4]]);
    // At the camera-centre plane only the centre camera sees its own centre.
    assert_eq!(t.1[1][1..4], ["1", "0.0", "0.0"]);
    assert_eq!(t.1[1][4], "");
    // The point at infinity: a finite theoretical baseline, unbounded
    // accuracy.
    assert_eq!(t.1[2][0], "inf");
    assert!(num(&t.1[2][3]) > 0.0);
    assert_eq!(t.1[2][4], "inf");

    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("depths.txt");
    std::fs::write(&file, "# depths\n180\n\n500 # centre plane\ninf\n").unwrap();
    let from_file = ok(&[
        "axis",
        "--preset",
        "bishop-focused",
        "--at-file",
        file.to_str().unwrap(),
        "--columns",
        "z_mm,cameras_seeing,baseline_mm,baseline_theory_mm,trans_accuracy_mm",
    ]);
    assert_eq!(from_file, out);
}

#[test]
fn axis_columns_compute_only_what_is_asked() {
    let t = parse_csv(&ok(&[
        "axis",
        "--preset",
        "bishop-afocal",
        "--at",
        "300,575",
        "--columns",
        "in_dof,z_mm,baseline_mm",
    ]));
    assert_eq!(t.0, ["in_dof", "z_mm", "baseline_mm"]);
    // Afocal: the real baseline is (m - 1) spacings over the depth of field.
    assert_eq!(t.1[1][0], "true");
    let spacing = 80.0 * 0.009 / 0.35;
    assert!((num(&t.1[1][2]) / spacing - 14.0).abs() < 1e-9);
}

#[test]
fn axis_and_map_bad_input() {
    fails(
        &["axis", "--preset", "bishop-focused", "--at", "100,abc"],
        2,
        &["--at", "abc", "allowed"],
    );
    fails(
        &["axis", "--preset", "bishop-focused"],
        2,
        &["--from", "--at"],
    );
    fails(
        &[
            "axis",
            "--preset",
            "bishop-focused",
            "--from",
            "1",
            "--to",
            "2",
            "--steps",
            "0",
        ],
        2,
        &["--steps", "0", "allowed"],
    );
    fails(
        &[
            "axis",
            "--preset",
            "bishop-focused",
            "--at-file",
            "/nonexistent/depths",
        ],
        // Bad input (a file the user named), like a missing --config.
        2,
        &["--at-file /nonexistent/depths", "cannot read"],
    );
    fails(
        &[
            "map",
            "--preset",
            "bishop-focused",
            "--x-range",
            "-1:1",
            "--z-range",
            "oops",
        ],
        2,
        &["--z-range", "oops", "START:STOP"],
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
            "--format",
            "png",
            "--quantity",
            "baseline_m",
            "-o",
            "/tmp/never.png",
        ],
        2,
        &["--quantity", "baseline_m", "did you mean `baseline_mm`"],
    );
    assert!(!std::path::Path::new("/tmp/never.png").exists());
}

#[test]
fn map_csv_and_png() {
    let t = parse_csv(&ok(&[
        "map",
        "--preset",
        "bishop-focused",
        "--x-range",
        "-40:40",
        "--z-range",
        "150:1000",
        "--nx",
        "5",
        "--nz",
        "4",
        "--columns",
        "x_mm,z_mm,cameras_seeing,baseline_mm",
    ]));
    assert_eq!(t.1.len(), 20);
    assert_eq!(t.1[2][..2], ["0.0", "150.0"]);
    assert_eq!(t.1[2][2], "273");
    // A map row agrees with the axis command at the same point.
    let a = parse_csv(&ok(&[
        "axis",
        "--preset",
        "bishop-focused",
        "--at",
        "150",
        "--columns",
        "cameras_seeing,baseline_mm",
    ]));
    assert_eq!(t.1[2][2..], a.1[0][..]);

    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("map.png");
    let o = eca(&[
        "map",
        "--preset",
        "bishop-afocal",
        "--x-range",
        "-60:60",
        "--z-range",
        "150:1000",
        "--nx",
        "40",
        "--nz",
        "80",
        "--quantity",
        "cameras_seeing",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // A figure: the map (at least 480 × 320 pixels) with axes, a colour bar
    // and a title around it.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert!(w > 480 + 100 && h > 320 + 50, "{w} x {h}");
}
