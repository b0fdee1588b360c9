"""The paper's Figs. 8-12 from the `eca` package, as PNG files.

Mignard-Debise, Restrepo, Ihrke (IEEE TCI 2017), Sec. V-D and IV-B: the view
direction (Fig. 8), angle of view (Fig. 9) and depth of field (Fig. 10) of
every virtual camera of the Table I cameras (focused on the left, afocal on
the right) as the main lens moves, and the baseline (Fig. 11) and the
transversal and longitudinal accuracy (Fig. 12) along the optical axis with
the main lens at 100 mm. Every number comes from the package; matplotlib
(an optional dependency) draws them.

    python paper_figures.py [OUT_DIR] [--only fig08,fig11]

writes fig08_view_direction.png ... fig12_accuracy.png into OUT_DIR
(default: the current directory).
"""

import argparse
import pathlib

import numpy as np

import eca

PRESETS = {"focused": "bishop-focused", "afocal": "bishop-afocal"}
# Main-lens positions H_z (mm) of the sweeps: just beyond the focal length
# (80 mm), where the planes run to infinity, out to 200 mm.
POSITIONS = np.linspace(81.0, 200.0, 477)
# The main-lens position of Figs. 11 and 12, and the depths along the axis.
H_AXIS = 100.0
DEPTHS = np.linspace(100.0, 1500.0, 2801)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, title, path):
    """Titles `fig`, writes it to `path` and closes it."""
    fig.suptitle(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _sweeps(columns):
    """The sweep of each Table I camera over `POSITIONS`."""
    out = {}
    for kind, preset in PRESETS.items():
        m = eca.Description.from_preset(preset).build()
        out[kind] = m.sweep("main_lens.position", POSITIONS, columns=columns)
    return out


def _focal_length():
    return eca.Description.from_preset(PRESETS["focused"]).get("main_lens.focal_length")


def _per_camera(out, column, ylabel, title, name):
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    f_h = _focal_length()
    for ax, (kind, sweep) in zip(axes, _sweeps([column]).items()):
        values = sweep[column]  # (positions, cameras)
        colours = plt.cm.viridis(np.linspace(0, 1, values.shape[1]))
        for k in range(values.shape[1]):
            ax.plot(POSITIONS, values[:, k], color=colours[k], lw=0.6)
        ax.axvline(f_h, color="0.5", ls="--", lw=1, label="focal length $f_H$")
        ax.set_title(f"{kind}: {values.shape[1]} cameras")
        ax.set_xlabel("main-lens position $H_z$ (mm)")
        ax.set_ylabel(ylabel)
        ax.legend(loc="best", fontsize=8)
        sm = plt.cm.ScalarMappable(cmap="viridis", norm=plt.Normalize(0, values.shape[1] - 1))
        fig.colorbar(sm, ax=ax, label="camera index")
    return _save(plt, fig, title, out / name)


def fig08(out):
    """View direction of every camera against the main-lens position."""
    return _per_camera(
        out, "view_direction_deg", "view direction (deg)",
        "Fig. 8: view direction of each virtual camera", "fig08_view_direction.png",
    )


def fig09(out):
    """Angle of view of every camera against the main-lens position."""
    return _per_camera(
        out, "angle_of_view_deg", "angle of view (deg)",
        "Fig. 9: angle of view of each virtual camera", "fig09_angle_of_view.png",
    )


def fig10(out):
    """The depth of field's limits from the virtual-sensor plane (common to
    every camera, so camera 0's), with the range where it is infinite."""
    plt = _pyplot()
    cols = ["sensor_z_mm", "dof_near_z_mm", "dof_far_z_mm", "dof_mm"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for ax, (kind, s) in zip(axes, _sweeps(cols).items()):
        sensor = s["sensor_z_mm"][:, 0]
        near = s["dof_near_z_mm"][:, 0] - sensor
        far = s["dof_far_z_mm"][:, 0] - sensor
        infinite = np.isinf(s["dof_mm"][:, 0])
        ax.plot(POSITIONS, np.where(infinite, np.nan, near), color="tab:blue", label="near limit")
        ax.plot(POSITIONS, np.where(infinite, np.nan, far), color="tab:red", label="far limit")
        if infinite.any():
            lo, hi = POSITIONS[infinite].min(), POSITIONS[infinite].max()
            ax.axvspan(lo, hi, facecolor="none", edgecolor="0.5", hatch="//", label="infinite depth of field")
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_title(kind)
        ax.set_xlabel("main-lens position $H_z$ (mm)")
        ax.set_ylabel("distance from the virtual sensor plane (mm)")
        ax.legend(loc="best", fontsize=8)
    return _save(plt, fig, "Fig. 10: depth of field", out / "fig10_depth_of_field.png")


def _axis_figure(out, rows, title, name):
    """Field properties along the axis at H_z = 100 mm with the planes of
    interest; `rows`: (ylabel, real column, theory column) per panel row."""
    plt = _pyplot()
    fig, axes = plt.subplots(
        len(rows), 2, figsize=(11, 3.8 * len(rows)), squeeze=False, constrained_layout=True
    )
    for col, (kind, preset) in enumerate(PRESETS.items()):
        m = eca.Description.from_preset(preset).with_values({"main_lens.position": H_AXIS}).build()
        a = m.axis(DEPTHS)
        cam = m.camera(0)
        planes = [
            ("main lens", H_AXIS, "0.5"),
            ("front focal plane", m.planes()["front_focal_plane_z_mm"], "tab:green"),
            ("camera centres", cam["center_z_mm"], "tab:red"),
            ("virtual sensors", cam["sensor_z_mm"], "tab:blue"),
            ("depth of field", cam["dof_near_z_mm"], "k"),
            (None, cam["dof_far_z_mm"], "k"),
        ]
        for r, (ylabel, real, theory) in enumerate(rows):
            ax = axes[r][col]
            ax.step(DEPTHS, a[real], where="mid", color="k", lw=1, label="real (cameras)")
            if theory:
                ax.plot(DEPTHS, a[theory], color="tab:green", lw=1, label="theoretical")
            for label, z, colour in planes:
                if np.isfinite(z) and DEPTHS[0] <= z <= DEPTHS[-1]:
                    ax.axvline(z, color=colour, ls=":", lw=1, label=label)
            ax.set_title(f"{kind}, $H_z$ = {H_AXIS:g} mm")
            ax.set_xlabel("depth z on the axis (mm)")
            ax.set_ylabel(ylabel)
            ax.legend(loc="best", fontsize=7)
    return _save(plt, fig, title, out / name)


def fig11(out):
    """Baseline on the optical axis: the cameras' and the theoretical one."""
    return _axis_figure(
        out, [("baseline (mm)", "baseline_mm", "baseline_theory_mm")],
        "Fig. 11: baseline on the optical axis", "fig11_baseline.png",
    )


def fig12(out):
    """Transversal and longitudinal accuracy on the optical axis."""
    return _axis_figure(
        out,
        [
            ("transversal accuracy (mm)", "trans_accuracy_mm", "trans_accuracy_theory_mm"),
            ("longitudinal accuracy (mm)", "long_accuracy_mm", "long_accuracy_theory_mm"),
        ],
        "Fig. 12: accuracy on the optical axis", "fig12_accuracy.png",
    )


FIGURES = {"fig08": fig08, "fig09": fig09, "fig10": fig10, "fig11": fig11, "fig12": fig12}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", nargs="?", default=".", help="directory of the PNG files")
    p.add_argument("--only", help="comma-separated figures (fig08 ... fig12)")
    args = p.parse_args(argv)
    names = args.only.split(",") if args.only else list(FIGURES)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        p.error(f"--only: unknown {', '.join(unknown)}; allowed: {', '.join(FIGURES)}")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for n in names:
        print(FIGURES[n](out))


if __name__ == "__main__":
    main()
