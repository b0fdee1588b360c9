"""Tests of the Python package: every entry point, against the CLI's tables."""

import csv
import io
import math
import os
import pathlib
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest

import eca

ROOT = pathlib.Path(__file__).resolve().parents[3]
GOLDEN = ROOT / "tests" / "golden"


def eca_binary():
    """The `eca` command built by the workspace (ECA_BIN overrides); in CI
    it must exist."""
    path = os.environ.get("ECA_BIN") or str(ROOT / "target" / "debug" / "eca")
    if os.path.exists(path):
        return path
    found = shutil.which("eca")
    if found:
        return found
    if os.environ.get("CI"):
        pytest.fail(f"the eca binary is missing at {path} (build the workspace first)")
    pytest.skip("the eca binary is not built")


def read_csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], rows[1:]


def assert_table_equals_csv(table, header, rows, what):
    """Every column of the CSV equals the array: numbers exactly (the CSV
    has the shortest round-trip text), empty cells are NaN, names equal."""
    assert list(table) == header, what
    for k, name in enumerate(header):
        got = table[name]
        assert len(got) == len(rows), f"{what}: {name}"
        for i, row in enumerate(rows):
            cell = row[k]
            value = got[i]
            if got.dtype.kind == "U":
                assert value == cell, f"{what}: {name}[{i}]"
            elif cell == "":
                assert math.isnan(value), f"{what}: {name}[{i}] is {value}, the CSV is empty"
            elif cell in ("true", "false"):
                assert bool(value) == (cell == "true"), f"{what}: {name}[{i}]"
            else:
                assert float(value) == float(cell), f"{what}: {name}[{i}]: {value} vs {cell}"
                assert not math.isnan(float(value))


# --- descriptions ------------------------------------------------------------


def test_every_preset_builds_and_round_trips_through_a_dict():
    names = eca.presets()
    assert "bishop-focused" in names and "raytrix-multifocus" in names
    for name in names:
        d = eca.Description.from_preset(name)
        assert d.name == name
        assert d.format in ("micro-lens", "design")
        back = eca.Description.from_dict(d.to_dict())
        assert back.to_dict() == d.to_dict(), name
        cams = back.build().cameras(columns=["camera"])
        assert len(cams["camera"]) == len(d.build()), name


def test_from_file_reads_toml_and_json(tmp_path):
    d = eca.Description.from_preset("bishop-focused")
    import json

    p = tmp_path / "cam.json"
    p.write_text(json.dumps(d.to_dict()))
    assert eca.Description.from_file(p).to_dict() == d.to_dict()
    t = tmp_path / "cam.toml"
    t.write_text((ROOT / "assets" / "presets" / "bishop-focused.toml").read_text())
    assert len(eca.Description.from_file(str(t)).build()) == 273


def test_a_prescription_main_lens_from_a_file(tmp_path):
    import json

    d = eca.Description.from_file(ROOT / "assets" / "cameras" / "achromat-focused.toml")
    m = d.build()
    assert len(m) == 273
    ml = d.to_dict()["main_lens"]
    # The file reference is read once: the description holds the surfaces.
    assert len(ml["prescription"]["surface"]) == 3 and "focal_length" not in ml
    assert d.get("main_lens.position") == 100.0
    back = eca.Description.from_dict(d.to_dict())
    np.testing.assert_array_equal(
        back.build().cameras()["center_x_mm"], m.cameras()["center_x_mm"]
    )
    p = tmp_path / "cam.json"
    p.write_text(json.dumps(d.to_dict()))
    assert eca.Description.from_file(p).to_dict() == d.to_dict()
    # Sweeps move the vertex: equal to placing the lens at each position.
    values = [90.0, 100.0, 130.0]
    s = m.sweep("main_lens.position", values, columns=["center_x_mm", "dof_mm"])
    for i, v in enumerate(values):
        one = d.with_values({"main_lens.position": v}).build().cameras(columns=["center_x_mm"])
        np.testing.assert_array_equal(s["center_x_mm"][i], one["center_x_mm"])
    with pytest.raises(eca.ConfigError, match="main_lens.focal_length"):
        d.with_values({"main_lens.focal_length": 80.0})


def test_validity_equals_the_cli():
    path = ROOT / "assets" / "cameras" / "achromat-focused.toml"
    m = eca.Description.from_file(path).build()
    v = m.validity(rays=21)
    header, rows = cli_csv("validity", "--config", str(path), "--rays", "21")
    assert len(v["camera"]) == 273
    assert_table_equals_csv(v, header, rows, "validity")
    with pytest.raises(ValueError, match="needs a real main lens"):
        eca.Description.from_preset("bishop-focused").build().validity()


def test_with_values_returns_a_new_validated_description():
    d = eca.Description.from_preset("bishop-focused")
    e = d.with_values({"main_lens.position": 150, "eca.pairing": "micro-image-centre"})
    assert e.get("main_lens.position") == 150.0
    assert d.get("main_lens.position") == 100.0
    assert e.to_dict()["eca"]["pairing"] == "micro-image-centre"
    assert e.build().engine == "design"


# --- errors ------------------------------------------------------------------


def test_errors_name_the_key_the_value_and_what_is_allowed():
    d = eca.Description.from_preset("bishop-focused")
    with pytest.raises(eca.ConfigError) as err:
        d.with_values({"mla.pitch": -1})
    e = err.value
    assert isinstance(e, ValueError)
    assert e.key == "mla.pitch" and e.value == "-1"
    assert "allowed" in str(e) and e.allowed and e.allowed in str(e)
    # The CLI's text.
    out = subprocess.run(
        [eca_binary(), "cameras", "--preset", "bishop-focused", "--set", "mla.pitch=-1"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2
    assert str(e) in out.stderr
    with pytest.raises(eca.ConfigError) as err:
        d.with_values({"mla.pich": 1})
    assert err.value.closest == "mla.pitch" and "did you mean" in str(err.value)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), "abc", None])
def test_bad_values_are_config_errors(bad):
    d = eca.Description.from_preset("bishop-focused")
    with pytest.raises((eca.ConfigError, TypeError)) as err:
        d.with_values({"mla.pitch": bad})
    if isinstance(err.value, eca.ConfigError):
        assert err.value.key == "mla.pitch"


def test_wrong_types_and_unknown_keys_in_a_dict():
    base = eca.Description.from_preset("bishop-focused").to_dict()
    wrong = dict(base, mla=dict(base["mla"], pitch="thin"))
    with pytest.raises(eca.ConfigError) as err:
        eca.Description.from_dict(wrong)
    assert err.value.key == "mla.pitch" and err.value.value == '"thin"'
    unknown = dict(base, mla=dict(base["mla"], pitchh=0.1))
    with pytest.raises(eca.ConfigError) as err:
        eca.Description.from_dict(unknown)
    assert err.value.closest == "mla.pitch"
    with pytest.raises(eca.ConfigError):
        eca.Description.from_preset("no-such-camera")


# --- cameras -----------------------------------------------------------------


@pytest.mark.parametrize("name", ["bishop-focused", "bishop-afocal"])
def test_cameras_equal_the_golden_csv(name):
    header, rows = read_csv((GOLDEN / f"cameras-{name}.csv").read_text())
    table = eca.Description.from_preset(name).build().cameras()
    assert_table_equals_csv(table, header, rows, name)


def test_cameras_equal_the_cli_for_every_preset():
    binary = eca_binary()
    for name in eca.presets():
        out = subprocess.run(
            [binary, "cameras", "--preset", name], capture_output=True, text=True, check=True
        )
        header, rows = read_csv(out.stdout)
        table = eca.Description.from_preset(name).build().cameras()
        assert_table_equals_csv(table, header, rows, name)


def test_columns_camera_and_lattices():
    m = eca.Description.from_preset("bishop-focused").build()
    some = m.cameras(columns=["view_direction_deg", "camera"])
    assert list(some) == ["view_direction_deg", "camera"]
    assert some["camera"].dtype == np.int64
    one = m.camera(5)
    assert one["view_direction_deg"] == some["view_direction_deg"][5]
    assert m.camera(-1)["camera"] == len(m) - 1
    with pytest.raises(IndexError):
        m.camera(len(m))
    with pytest.raises(ValueError, match="did you mean `center_x_mm`"):
        m.cameras(columns=["center_xmm"])
    lat = eca.Description.from_preset("raytrix-multifocus").build()
    assert lat.engine == "lattice"
    t = lat.cameras(columns=["camera", "lens_type", "center_y_mm", "solid_angle_sr"])
    assert set(np.unique(t["lens_type"])) == {0, 1, 2}
    assert np.all(np.isfinite(t["center_y_mm"]))


def test_existence_and_planes():
    m = eca.Description.from_preset("bishop-focused").build()
    assert m.existence() == {
        "exact": True,
        "conflicting_pixels": 0,
        "unpaired_pixels": 0,
        "reason": "",
    }
    p = m.planes()
    assert p["p_w_z_mm"] == 500.0 and p["front_focal_plane_z_mm"] == 180.0
    at_focus = eca.Description.from_preset("bishop-focused").with_values(
        {"main_lens.position": 80}
    )
    assert at_focus.build().planes()["p_w_z_mm"] == math.inf
    illum = eca.Description.from_preset("lytro-illum").build()
    assert illum.existence()["exact"] is False
    assert "micro-image centres" in illum.existence()["reason"]


# --- sweeps ------------------------------------------------------------------


def test_sweeps_equal_per_position_calls():
    d = eca.Description.from_preset("bishop-focused")
    m = d.build()
    values = np.array([81.0, 100.0, 150.0, 400.0])
    cols = ["center_x_mm", "view_direction_deg", "dof_mm", "dof_status"]
    s = m.sweep("main_lens.position", values, columns=cols)
    assert s["center_x_mm"].shape == (4, 273)
    for i, v in enumerate(values):
        one = d.with_values({"main_lens.position": v}).build().cameras(columns=cols)
        for c in cols[:3]:
            np.testing.assert_array_equal(s[c][i], one[c])
        np.testing.assert_array_equal(s["dof_status"][i], one["dof_status"])
    # Every column of both Table I cameras, the afocal one included.
    for name in ("bishop-focused", "bishop-afocal"):
        d2 = eca.Description.from_preset(name)
        s2 = d2.build().sweep("main_lens.position", [82.1, 120.0])
        for i, v in enumerate([82.1, 120.0]):
            one = d2.with_values({"main_lens.position": v}).build().cameras()
            for c, col in one.items():
                np.testing.assert_array_equal(s2[c][i], col, err_msg=f"{name} {c}")
    # Any other key rebuilds; camera counts may change (NaN padding).
    p = m.sweep("sensor.pixels", np.array([2000.0, 4095.0]), columns=["camera"])
    assert p["camera"].shape[0] == 2
    assert np.isnan(p["camera"][0, -1]) and not np.isnan(p["camera"][1, -1])
    with pytest.raises(eca.ConfigError, match="sweep step 1"):
        m.sweep("main_lens.position", np.array([100.0, -5.0]))


def test_a_long_sweep_releases_the_gil():
    m = eca.Description.from_preset("bishop-focused").build()
    values = np.linspace(81.0, 2000.0, 4000)
    done = {}

    def work():
        t0 = time.perf_counter()
        done["shape"] = m.sweep("main_lens.position", values)["center_x_mm"].shape
        done["seconds"] = time.perf_counter() - t0

    t = threading.Thread(target=work)
    ticks = 0
    t.start()
    while t.is_alive():
        ticks += 1
        time.sleep(0)
    t.join()
    assert done["shape"] == (4000, 273)
    # Holding the GIL would stop this thread for the whole sweep (a few
    # ticks at most, around its start and end); released, it ticks
    # thousands of times in the sweep's 0.1-0.5 s.
    assert ticks > 100, (ticks, done["seconds"])


# --- field -------------------------------------------------------------------


def test_query_broadcasts_and_axis_equals_the_cli():
    m = eca.Description.from_preset("bishop-focused").build()
    q = m.query(np.array([[0.0], [2.0]]), np.array([500.0, 1000.0, 2000.0]))
    assert q["cameras_seeing"].shape == (2, 3)
    a = m.axis([500.0, 1000.0, 2000.0])
    np.testing.assert_array_equal(q["baseline_mm"][0], a["baseline_mm"])
    out = subprocess.run(
        [eca_binary(), "axis", "--preset", "bishop-focused", "--at", "500,1000,2000,inf"],
        capture_output=True,
        text=True,
        check=True,
    )
    header, rows = read_csv(out.stdout)
    table = m.axis([500.0, 1000.0, 2000.0, math.inf])
    assert_table_equals_csv(table, header, rows, "axis")
    with pytest.raises(ValueError, match="not a coordinate"):
        m.axis([float("nan")])
    with pytest.raises(ValueError, match="two-dimensional lattices"):
        eca.Description.from_preset("raytrix-multifocus").build().axis([1000.0])


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    f = eca.Description.from_preset("bishop-afocal").build().to_pandas(
        columns=["camera", "center_x_mm"]
    )
    assert isinstance(f, pd.DataFrame) and f.shape == (15, 2)


def test_see_equals_the_cli_on_a_lattice():
    m = eca.Description.from_preset("raytrix-multifocus").build()
    xs, ys, zs = [0.0, 1.0, -2.0], [0.0, -0.5, 1.5], [800.0, 1100.0, 3000.0]
    got = m.see(xs, ys, zs)
    out = subprocess.run(
        [
            eca_binary(),
            "see",
            "--preset",
            "raytrix-multifocus",
            "--at",
            ";".join(f"{x},{y},{z}" for x, y, z in zip(xs, ys, zs)),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    header, rows = read_csv(out.stdout)
    listed = m.see(xs, ys, zs, columns=["camera_list"])["camera_list"]
    assert [";".join(map(str, a)) for a in listed] == [r[header.index("camera_list")] for r in rows]
    k = header.index("camera_list")
    header = header[:k] + header[k + 1 :]
    rows = [r[:k] + r[k + 1 :] for r in rows]
    assert_table_equals_csv(got, header, rows, "see")
    grid = m.see(np.zeros((2, 1)), 0.0, np.array([800.0, 1100.0]), lens_type=1)
    assert grid["cameras_seeing"].shape == (2, 2)
    with pytest.raises(ValueError, match="lens_type 3"):
        m.see(0.0, 0.0, 800.0, lens_type=3)
    with pytest.raises(ValueError, match="lattice"):
        eca.Description.from_preset("bishop-focused").build().see(0.0, 0.0, 800.0)


def cli_csv(*args):
    out = subprocess.run([eca_binary(), *args], capture_output=True, text=True, check=True)
    return read_csv(out.stdout)


# --- maps, phase space, disparity --------------------------------------------


def test_map_equals_the_cli():
    m = eca.Description.from_preset("bishop-afocal").build()
    cols = ["z_mm", "cameras_seeing", "baseline_mm", "trans_accuracy_mm", "in_dof"]
    got = m.map((-40.0, 40.0), (150.0, 2000.0), nx=7, nz=5, columns=cols)
    assert all(v.shape == (5, 7) for v in got.values())
    header, rows = cli_csv(
        "map", "--preset", "bishop-afocal", "--x-range", "-40:40", "--z-range", "150:2000",
        "--nx", "7", "--nz", "5", "--columns", ",".join(["x_mm", *cols]),
    )
    flat = {k: v.ravel() for k, v in got.items()}
    assert_table_equals_csv(flat, header, rows, "map")
    with pytest.raises(ValueError, match="nx = 0"):
        m.map((0.0, 1.0), (100.0, 200.0), nx=0)
    with pytest.raises(ValueError, match="see"):
        eca.Description.from_preset("lytro-illum").build().map((0.0, 1.0), (100.0, 200.0))


@pytest.mark.parametrize("plane", ["pw", "qw", "612.5"])
def test_phase_space_equals_the_cli(plane):
    m = eca.Description.from_preset("bishop-focused").build()
    got = m.phase_space(plane=float(plane) if plane[0].isdigit() else plane)
    flag = ["--plane-z", plane] if plane[0].isdigit() else ["--plane", plane]
    header, rows = cli_csv("phase-space", "--preset", "bishop-focused", *flag)
    assert_table_equals_csv(got, header, rows, f"phase-space {plane}")
    # Cells tile the phase space of a camera: consecutive elements of one
    # camera share an edge (corner 1 of element k is corner 0 of k + 1 on Q_W).
    q = m.phase_space(plane="qw")
    same = q["camera"][1:] == q["camera"][:-1]
    np.testing.assert_allclose(q["s1"][:-1][same], q["s0"][1:][same], rtol=1e-12, atol=1e-15)
    ids = m.phase_space(columns=["camera", "element"])
    assert list(ids) == ["camera", "element"] and ids["camera"].dtype == np.int64


def test_section_disparity_vanishes_on_the_zero_disparity_plane():
    # The paper (Sec. V-C): in the focused case the zero-disparity plane is
    # the main lens' front focal plane.
    m = eca.Description.from_preset("bishop-focused").build()
    z0 = m.planes()["front_focal_plane_z_mm"]
    d = m.disparity((0, 272), x=[0.0, 5.0, -5.0], z=z0)["disparity_px"]
    np.testing.assert_allclose(d, 0.0, atol=1e-9)
    far = m.disparity((0, 272), x=0.0, z=[2 * z0, math.inf])["disparity_px"]
    assert np.all(np.isfinite(far)) and np.all(far != 0.0)
    with pytest.raises(IndexError, match="camera 273"):
        m.disparity((0, 273), x=0.0, z=z0)


def test_depth_equals_the_cli_and_inverts_the_disparity():
    m = eca.Description.from_preset("lytro-illum").build()
    ids = m.cameras(columns=["camera"])["camera"]
    i, j = int(ids[0]), int(ids[5])
    header, rows = cli_csv(
        "depth", "--preset", "lytro-illum", "--cameras", f"{i},{j}", "--from", "200",
        "--to", "5000", "--steps", "6", "--sigma", "0.25",
    )
    zs = np.array([float(r[header.index("z_mm")]) for r in rows])
    fwd = m.depth((i, j), z=zs, sigma=0.25)
    assert_table_equals_csv(fwd, header, rows, "depth --from")
    d = np.stack([fwd["disparity_x_px"], fwd["disparity_y_px"]], -1)
    back = m.depth((i, j), disparity=d, sigma=0.25)
    np.testing.assert_allclose(back["z_mm"], zs, rtol=1e-12)
    np.testing.assert_allclose(back["sigma_z_mm"], fwd["sigma_z_mm"], rtol=1e-9)
    lat = m.disparity((i, j), x=0.0, y=0.0, z=zs)
    np.testing.assert_array_equal(lat["disparity_x_px"], fwd["disparity_x_px"])
    text = ";".join(f"{float(a)!r},{float(b)!r}" for a, b in d[:3])
    header, rows = cli_csv(
        "depth", "--preset", "lytro-illum", "--cameras", f"{i},{j}", "--disparity", text,
        "--sigma", "0.25",
    )
    assert_table_equals_csv(
        {k: v[:3] for k, v in back.items()}, header, rows, "depth --disparity"
    )
    with pytest.raises(IndexError, match="does not exist"):
        m.depth((0, j), z=[500.0])
    with pytest.raises(ValueError, match="not both"):
        m.depth((i, j))
    with pytest.raises(ValueError, match="lattice"):
        eca.Description.from_preset("bishop-focused").build().depth((0, 1), z=[500.0])


# --- validation: simulated rays and the fit ----------------------------------


def test_simulate_rays_equals_the_cli():
    d = eca.Description.from_preset("lytro-f01")
    got = eca.simulate_rays(d, np.linspace(0.0, 4.0, 3), noise=1e-3, seed=7)
    header, rows = cli_csv(
        "simulate-rays", "--preset", "lytro-f01", "--displacements", "0:4:3",
        "--noise", "0.001", "--seed", "7",
    )
    assert_table_equals_csv(got, header, rows, "simulate-rays")
    with pytest.raises(ValueError, match="tilt_deg"):
        eca.simulate_rays(d, [0.0], tilt_deg=50.0)
    with pytest.raises(ValueError, match="micro-lens camera"):
        eca.simulate_rays(eca.Description.from_preset("camera-array"), [0.0])


def test_fit_recovers_the_camera_from_its_rays(tmp_path):
    truth = eca.Description.from_preset("lytro-f01")
    rays = eca.simulate_rays(truth, [0.0, 2.0, 4.0])
    start = truth.with_values({"main_lens.focal_length": 23.0})
    res = eca.fit(start, rays)
    for key, value in res["values"].items():
        assert value == pytest.approx(truth.get(key), rel=1e-9, abs=1e-12), key
        assert res["uncertainties"][key] >= 0.0
    fitted = res["description"]
    assert fitted.get("main_lens.focal_length") == res["values"]["main_lens.focal_length"]
    assert set(res["residuals"]) == {
        "centre_x_mm", "centre_z_mm", "view_direction_deg", "best_focus_z_mm"
    }
    data = res["data"]
    assert len(data["measured"]) == len(data["fitted"]) == len(data["property"])
    # The same fit through the command, from the same rays as a CSV file.
    path = tmp_path / "rays.csv"
    subprocess.run(
        [eca_binary(), "simulate-rays", "--preset", "lytro-f01", "--displacements", "0:4:3",
         "-o", str(path)],
        check=True,
    )
    from_file = eca.fit(start, path)
    assert from_file["values"] == res["values"]
    out = subprocess.run(
        [eca_binary(), "fit", "--preset", "lytro-f01", "--set", "main_lens.focal_length=23",
         "--rays", str(path)],
        capture_output=True, text=True, check=True,
    ).stdout
    for line in out.splitlines():
        if not line.startswith("#") and "=" in line:
            key, rest = line.split("=", 1)
            assert float(rest.split("#")[0]) == res["values"][key.strip()], key
    bad = dict(rays)
    bad["x_mm"] = bad["x_mm"].copy()
    bad["x_mm"][3] = np.nan
    with pytest.raises(eca.ConfigError, match="row 4, column x_mm"):
        eca.fit(start, bad)
    with pytest.raises(eca.ConfigError, match="cannot open"):
        eca.fit(start, tmp_path / "missing.csv")


# --- the examples --------------------------------------------------------------


def test_the_paper_figure_examples_write_their_pngs(tmp_path):
    pytest.importorskip("matplotlib")
    import importlib.util

    path = ROOT / "crates" / "eca-py" / "examples" / "paper_figures.py"
    spec = importlib.util.spec_from_file_location("paper_figures", path)
    figures = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figures)
    figures.main([str(tmp_path)])
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == [
        "fig08_view_direction.png",
        "fig09_angle_of_view.png",
        "fig10_depth_of_field.png",
        "fig11_baseline.png",
        "fig12_accuracy.png",
    ]
    for p in tmp_path.glob("*.png"):
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000, p.name
    with pytest.raises(SystemExit):
        figures.main([str(tmp_path), "--only", "fig13"])


# --- lens prescriptions --------------------------------------------------------


def test_lens_equals_the_cli():
    path = ROOT / "assets" / "lenses" / "achromat.zmx"
    got = eca.lens(path)
    header, rows = cli_csv("lens", "--prescription", str(path))
    assert list(got) == header
    for name, cell in zip(header, rows[0]):
        assert got[name] == float(cell), name
    toml = eca.lens(ROOT / "assets" / "lenses" / "achromat.toml", columns=["efl_mm"])
    assert toml["efl_mm"] == pytest.approx(got["efl_mm"], rel=1e-12)
    with pytest.raises(eca.ConfigError, match="unknown kind of file"):
        eca.lens("lens.txt")
