#!/usr/bin/env python3
"""Baseline for the CLI sweep benchmark (docs/benchmarks.md, "CLI sweep (issue 4)").

A straightforward vectorised numpy version of

    eca sweep --preset bishop-focused --vary main_lens.position=81:200:1000

for the Table I focused camera: the per-camera columns of `eca cameras` for
all 273 virtual cameras at each of 1000 main-lens positions H_z (273 000
rows), from the closed forms of docs/appendix-errata.md (dimensional form,
as in crates/eca-core/src/closed_form.rs), written with numpy.savetxt.

    python3 bench/numpy_sweep.py OUT.csv            # 16 columns (see FULL)
    python3 bench/numpy_sweep.py --eight OUT.csv    # the 8 columns of the CLI 8-column run
    python3 bench/numpy_sweep.py --timing OUT.csv   # also print compute / write times to stderr
    python3 bench/numpy_sweep.py --check ECA.csv    # compare with an `eca sweep` CSV

Columns: the varied value first, then those of `eca cameras`, except that
`center_slope` is left out (always empty here: P_W is at infinity only at
H_z = f_H = 80, outside the range) and `dof_status` is a number
(0 finite, 1 hyperfocal, 2 infinite) instead of a word. Floats use
fmt='%.17g', so that every value round-trips like the CLI's shortest
round-trip format (the text differs: numpy writes 17 significant digits,
e.g. 81 and 0.13500000000000001, the CLI writes 81.0 and 0.135).

Checked against the CLI (`--check`, 2026-12-14, release builds of commits
f729461 and 26dcd64): every 97th row plus the last of
`eca sweep --preset bishop-focused --vary main_lens.position=81:200:1000`
(2 816 rows; both DOF statuses that occur, finite and infinite), all 16
shared columns: the same numbers, largest relative differences 8.7e-14
(dof_mm), 6.2e-14 (dof_far_z_mm), 4.0e-14 (view_direction_deg), 1.6e-14
(angle_of_view_deg), below 1e-14 for the rest; infinities and status
codes identical. The CLI computes in double-double,
this script in plain float64 (and np.linspace differs from the CLI's
START + (STOP - START) i / (N - 1) by at most 1 ulp in the first column).
"""

import sys
import time

import numpy as np

# Table I, focused (preset bishop-focused): lengths in mm.
D_S, N_S = 0.009, 4095        # pixel pitch, pixels
D_P, F_P, N_P = 0.135, 0.35, 273  # micro-lens pitch, focal length, lenses
B = 0.42                      # MLA-sensor distance
F_H, L_H, T_P = 80.0, 0.0, 0.0  # main-lens focal length, principal-plane separation, MLA shift
K = 15                        # pixels per micro-lens (d_p / d_s); lens t has pixels 15t..15t+14

FULL = ["main_lens.position", "camera", "center_x_mm", "center_z_mm", "sensor_z_mm",
        "sensor_center_x_mm", "sensor_min_x_mm", "sensor_max_x_mm", "aperture_pitch_mm",
        "pixel_pitch_mm", "pixels", "view_direction_deg", "angle_of_view_deg",
        "dof_near_z_mm", "dof_far_z_mm", "dof_mm", "dof_status"]
EIGHT = ["main_lens.position", "camera", "center_x_mm", "center_z_mm", "sensor_z_mm",
         "view_direction_deg", "angle_of_view_deg", "dof_near_z_mm", "dof_far_z_mm"]


def sweep(h):
    """All columns, as a dict of arrays of shape (len(h), N_P)."""
    f, b, fp, L = F_H, B, F_P, L_H
    H = h[:, None]                                 # (steps, 1)
    t = np.arange(N_P, dtype=float)[None, :]       # (1, lenses), 0-based lens index
    x_t = T_P + D_P * (t - (N_P - 1) / 2)          # micro-lens centres
    c_s = (N_S - 1) / 2
    # Pixel-plane x of the block's edges and centre (pixels K t .. K t + K - 1).
    x_lo = D_S * (K * t - c_s - 0.5)
    x_hi = D_S * (K * t + K - 1 - c_s + 0.5)
    x_mid = D_S * (K * t + (K - 1) / 2 - c_s)

    g = H - f
    e = b - fp
    w_q = g * e - b * fp
    z_p = (H * (H + L) - f * L) / g                # P_W plane
    z_q = H + L + f * (H * e - b * fp) / w_q       # Q_W plane
    d_p = -f * D_P / g                             # aperture pitch D_p
    d_s = f * fp * D_S / w_q                       # virtual pixel pitch D_s

    def q_x(x):                                    # Q_W image of pixel-plane x behind lens x_t
        return f * (fp * x - b * x_t) / w_q

    def slope(x):                                  # chief ray through lens x_t and pixel-plane x
        return -(g * (x_t - x) + b * x_t) / (b * f)

    q_lo, q_hi = q_x(x_lo), q_x(x_hi)
    s_lo, s_hi = slope(x_lo), slope(x_hi)

    # Depth of field (the same for every camera of a position).
    A, p = np.abs(d_p), np.abs(d_s)
    Ld = z_p - z_q
    near = z_q + p * Ld / (A + p)
    with np.errstate(divide="ignore", invalid="ignore"):
        far_fin = z_q - p * Ld / (A - p)
        far_inf = z_q + p * Ld / (p - A)
        total_fin = 2 * A * p * np.abs(Ld) / (A * A - p * p)
    status = np.where(A > p, 0, np.where(A == p, 1, 2))
    hyper = status == 1
    near = np.where(hyper, z_q + Ld / 2, near)
    far = np.where(status == 0, far_fin,
                   np.where(hyper, np.copysign(np.inf, -Ld), far_inf))
    total = np.where(status == 0, total_fin, np.inf)

    shape = (h.size, N_P)
    full = lambda a: np.broadcast_to(a, shape)
    return {
        "main_lens.position": full(H),
        "camera": full(t),
        "center_x_mm": full(-f * x_t / g),
        "center_z_mm": full(z_p),
        "sensor_z_mm": full(z_q),
        "sensor_center_x_mm": q_x(x_mid),
        "sensor_min_x_mm": np.minimum(q_lo, q_hi),
        "sensor_max_x_mm": np.maximum(q_lo, q_hi),
        "aperture_pitch_mm": full(d_p),
        "pixel_pitch_mm": full(d_s),
        "pixels": full(np.float64(K)),
        "view_direction_deg": np.degrees(np.arctan(slope(x_mid))),
        "angle_of_view_deg": np.degrees(np.abs(np.arctan(s_hi) - np.arctan(s_lo))),
        "dof_near_z_mm": full(near),
        "dof_far_z_mm": full(far),
        "dof_mm": full(total),
        "dof_status": full(status.astype(float)),
    }


def table(cols, names):
    """The rows: one per (position, camera), positions outermost, cameras in index order."""
    return np.column_stack([cols[n].reshape(-1) for n in names])


def check(path):
    """Compares a sample of rows of an `eca sweep` CSV with this script's values."""
    import csv
    h = np.linspace(81.0, 200.0, 1000)
    cols = sweep(h)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], rows[1:]
    assert len(body) == h.size * N_P, len(body)
    status_code = {"finite": 0.0, "hyperfocal": 1.0, "infinite": 2.0}
    worst, statuses = 0.0, set()
    sample = sorted(set(range(0, len(body), 97)) | {len(body) - 1})
    for r in sample:
        i, t = divmod(r, N_P)
        for n in FULL:
            text = body[r][head.index(n)]
            ours = cols[n][i, t]
            if n == "dof_status":
                statuses.add(text)
                assert status_code[text] == ours, (r, n, text, ours)
                continue
            theirs = float(text)
            if np.isinf(theirs) or np.isinf(ours):
                assert theirs == ours, (r, n, theirs, ours)
                continue
            rel = abs(theirs - ours) / max(abs(theirs), 1e-300)
            worst = max(worst, rel)
            assert rel < 1e-12, (r, n, theirs, ours, rel)
    print(f"{len(sample)} rows checked, statuses {sorted(statuses)}, "
          f"largest relative difference {worst:.2g}")


def main(argv):
    if argv[:1] == ["--check"]:
        check(argv[1])
        return
    timing = "--timing" in argv
    names = EIGHT if "--eight" in argv else FULL
    out = [a for a in argv if not a.startswith("--")][0]
    t0 = time.perf_counter()
    h = np.linspace(81.0, 200.0, 1000)
    data = table(sweep(h), names)
    t1 = time.perf_counter()
    np.savetxt(out, data, fmt="%.17g", delimiter=",", header=",".join(names), comments="")
    t2 = time.perf_counter()
    if timing:
        print(f"compute {t1 - t0:.3f} s, savetxt {t2 - t1:.3f} s, {data.shape[0]} rows",
              file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
