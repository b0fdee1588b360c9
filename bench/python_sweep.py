#!/usr/bin/env python3
"""The Python package against vectorised numpy (docs/benchmarks.md, "Python package").

    python3 bench/python_sweep.py            # timings and differences
    python3 bench/python_sweep.py --repeat 25

It also times the package's sweep with a few column subsets (only what is
asked is computed). Every variant runs in turn in each round (interleaved),
and each keeps its best time.

In one process: the Table I focused camera (preset bishop-focused), 1000
main-lens positions H_z from 81 to 200 mm, the 16 per-camera columns of
`eca cameras` for all 273 cameras, as arrays of shape (1000, 273):

* `eca`: `Eca.sweep("main_lens.position", h, columns=...)` (the core's
  closed forms with their certified filter, in Rust, without the GIL);
* numpy: `bench/numpy_sweep.py`'s `sweep(h)`, the same closed forms in plain
  float64 with numpy, without its CSV writing.

It prints the best wall time of each over `--repeat` runs, the largest
relative difference between the two over the sweep, and then each one's
error against an exact-rational reference (Python's `fractions`, from the
binary inputs) at positions within a few ulps of the two singular positions:
H_z = f_H (P_W at infinity) and H_z = f_H + b f_p / (b - f_p) (Q_W at
infinity), where the plain formulas cancel.
"""

import argparse
import math
import pathlib
import sys
import time
from fractions import Fraction as Q

import numpy as np

import eca

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import numpy_sweep as ref  # noqa: E402

COLUMNS = [c for c in ref.FULL if c not in ("main_lens.position",)]


def exact_planes(h):
    """Exact z of Q_W and the virtual pixel pitch D_s at position h (floats
    correctly rounded from the rationals)."""
    f, b, fp, ds, L = (Q(v) for v in (ref.F_H, ref.B, ref.F_P, ref.D_S, ref.L_H))
    H = Q(h)
    g, e = H - f, b - fp
    w_q = g * e - b * fp
    z_q = H + L + f * (H * e - b * fp) / w_q
    d_s = f * fp * ds / w_q
    return float(z_q), float(d_s)


def ulps(a, b):
    if a == b:
        return 0.0
    return abs(a - b) / math.ulp(b)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    h = np.linspace(81.0, 200.0, 1000)
    model = eca.Description.from_preset("bishop-focused").build()
    # Every variant is timed in turn, round after round, so that a slow
    # spell of the machine hits all of them alike; each keeps its best.
    subsets = [
        ["camera"],
        ["center_x_mm"],
        ["view_direction_deg"],
        ["center_x_mm", "sensor_center_x_mm", "sensor_min_x_mm", "sensor_max_x_mm"],
        [c for c in COLUMNS if c != "dof_status"],
        ["dof_status"],
    ]
    runs = [("eca", lambda: model.sweep("main_lens.position", h, columns=COLUMNS)),
            ("numpy", lambda: ref.sweep(h))]
    runs += [(tuple(cols), (lambda cols=cols: model.sweep("main_lens.position", h, columns=cols)))
             for cols in subsets]
    best = {name: math.inf for name, _ in runs}
    outs = {}
    for _ in range(args.repeat):
        for name, f in runs:
            t0 = time.perf_counter()
            outs[name] = f()
            best[name] = min(best[name], time.perf_counter() - t0)
    ours, theirs = outs["eca"], outs["numpy"]
    t_eca, t_np = best["eca"], best["numpy"]
    print(f"sweep 1000 positions x 273 cameras x {len(COLUMNS)} columns, best of {args.repeat} "
          "(all variants interleaved):")
    print(f"  eca package   {t_eca * 1e3:8.1f} ms")
    print(f"  numpy         {t_np * 1e3:8.1f} ms   (eca is {t_np / t_eca:.2f}x as fast)")
    # Only what is asked: the package's sweep with fewer columns.
    for cols in subsets:
        label = cols if len(cols) < 6 else f"{len(cols)} columns without dof_status"
        print(f"  eca package, columns={label}: {best[tuple(cols)] * 1e3:.1f} ms")
    worst = {}
    status = {"finite": 0.0, "hyperfocal": 1.0, "infinite": 2.0}
    for c in COLUMNS:
        a = ours[c]
        b = np.asarray(theirs[c], dtype=float)
        if c == "dof_status":
            a = np.vectorize(status.get, otypes=[float])(a)
            assert np.array_equal(a, b), c
            continue
        a = np.asarray(a, dtype=float)
        same_inf = np.isinf(a) & np.isinf(b) & (np.sign(a) == np.sign(b))
        rel = np.where(same_inf, 0.0, np.abs(a - b) / np.maximum(np.abs(b), 1e-300))
        worst[c] = float(np.max(np.where(b == 0, np.abs(a), rel)))
    top = sorted(worst.items(), key=lambda kv: -kv[1])[:4]
    print("  largest relative differences eca vs numpy: "
          + ", ".join(f"{k} {v:.1e}" for k, v in top))

    # Near the singular positions: the exact reference against both.
    f, b, fp = ref.F_H, ref.B, ref.F_P
    h_q = f + b * fp / (b - fp)
    near = []
    for centre in (h_q,):
        x = centre
        for _ in range(3):
            x = math.nextafter(x, -math.inf)
        for _ in range(7):
            near.append(x)
            x = math.nextafter(x, math.inf)
    hs = np.array(near)
    ours = model.sweep("main_lens.position", hs, columns=["sensor_z_mm", "pixel_pitch_mm"])
    theirs = ref.sweep(hs)
    print(f"within 3 ulps of H_z = {h_q!r} (Q_W at infinity), error in ulps of the exact value:")
    print("  H_z                     sensor_z_mm: eca  numpy      pixel_pitch_mm: eca  numpy")
    for i, hv in enumerate(hs):
        zq, dsx = exact_planes(hv)
        print(f"  {hv!r:<22} {ulps(ours['sensor_z_mm'][i, 0], zq):>16.0f} {ulps(theirs['sensor_z_mm'][i, 0], zq):>6.3g}"
              f" {ulps(ours['pixel_pitch_mm'][i, 0], dsx):>21.0f} {ulps(theirs['pixel_pitch_mm'][i, 0], dsx):>6.3g}")


if __name__ == "__main__":
    main()
