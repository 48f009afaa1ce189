#!/usr/bin/env python3
"""Draw the picture of one decision: the cell, the arm and its moving cells, the person and the
probability mass per cell at each step of the horizon, and the verdict.

Usage: plot_predict.py DATA.json OUT.png|OUT.svg|OUT.pdf
Run by `hrisk predict --plot OUT` (cli/predict_plot.cpp writes DATA.json: the prediction's
trace, CollisionPredictor::trace); needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import json
import math
import sys

import plot_save  # beside this script

# Exit codes hrisk tells apart (cli/scripts.cpp, draw_plot): 3 matplotlib cannot be imported,
# 4 the plot cannot be written, 5 no plot format for the output's extension.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    from matplotlib.colors import LogNorm, ListedColormap  # noqa: E402
    from matplotlib.lines import Line2D  # noqa: E402
    from matplotlib.patches import Patch  # noqa: E402
    import numpy as np  # noqa: E402
except ImportError as e:
    print(f"plot_predict.py: matplotlib cannot be imported: {e}", file=sys.stderr)
    sys.exit(3)

MASS_FLOOR = 1e-6  # the colour scale's lower end: lighter cells are not drawn


def num(x):
    """A probability for a title: 3 significant digits, 1 for anything that rounds to it."""
    return f"{x:.3g}"


def capsule(ax, base, tip, radius, **kw):
    """The outline of the inflated link: the segment base-tip grown by `radius`."""
    bx, by = base
    tx, ty = tip
    a = math.atan2(ty - by, tx - bx)
    ts = np.linspace(a + math.pi / 2, a + 3 * math.pi / 2, 20)
    te = np.linspace(a - math.pi / 2, a + math.pi / 2, 20)
    xs = np.concatenate([bx + radius * np.cos(ts), tx + radius * np.cos(te), [bx + radius * np.cos(ts[0])]])
    ys = np.concatenate([by + radius * np.sin(ts), ty + radius * np.sin(te), [by + radius * np.sin(ts[0])]])
    ax.plot(xs, ys, **kw)


def grid_image(cells, values, box, dx):
    """A (rows, cols) array over `box` (cell indices i0..i1, j0..j1) with values at cells."""
    i0, i1, j0, j1 = box
    img = np.full((j1 - j0 + 1, i1 - i0 + 1), np.nan)
    for (i, j), v in zip(cells, values):
        if i0 <= i <= i1 and j0 <= j <= j1:
            img[j - j0, i - i0] = v if math.isnan(img[j - j0, i - i0]) else img[j - j0, i - i0] + v
    return img


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data")
    ap.add_argument("out")
    a = ap.parse_args()
    with open(a.data) as f:
        d = json.load(f)
    dx, dt = d["dx"], d["dt"]
    base = d["robot"]["base"]
    radius = d["robot"]["inflation"]
    hx, hy, hvx, hvy = d["human"]
    trace = d["trace"]
    v = d["verdict"]
    theta = d["threshold"]
    m = len(trace) - 1

    # One box for every step panel: the mass, the robot's cells, the arm and the person.
    xs, ys = [hx, base[0]], [hy, base[1]]
    for s in trace:
        xs.append(s["tip"][0])
        ys.append(s["tip"][1])
        for i, j, *_ in s["mass"]:
            xs.append((i + 0.5) * dx)
            ys.append((j + 0.5) * dx)
        for i, j in s["robot_cells"]:
            xs.append((i + 0.5) * dx)
            ys.append((j + 0.5) * dx)
    margin = 0.25
    x0, x1 = min(xs) - margin, max(xs) + margin
    y0, y1 = min(ys) - margin, max(ys) + margin
    box = (math.floor(x0 / dx), math.floor(x1 / dx), math.floor(y0 / dx), math.floor(y1 / dx))
    extent = (box[0] * dx, (box[1] + 1) * dx, box[2] * dx, (box[3] + 1) * dx)

    panels = m + 3  # the overview, one per step, the mass's fate
    cols = 4
    rows = math.ceil(panels / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.0 * rows + 1.2), squeeze=False)
    axes = axes.ravel()
    robot_cmap = ListedColormap(["#f4a259"])
    norm = LogNorm(vmin=MASS_FLOOR, vmax=1.0)
    tip0 = trace[0]["tip"]

    def person(ax):
        ax.plot([hx], [hy], marker="*", color="#1d3557", markersize=13, zorder=6)
        if hvx or hvy:
            ax.annotate("", xy=(hx + hvx * dt * 2, hy + hvy * dt * 2), xytext=(hx, hy),
                        arrowprops=dict(arrowstyle="->", color="#1d3557", lw=1.6), zorder=6)

    def arm(ax, tip, now=False):
        style = dict(color="#6c757d", lw=1.2, ls="--") if now else dict(color="#c1121f", lw=1.4)
        ax.plot([base[0], tip[0]], [base[1], tip[1]], lw=3 if not now else 2,
                color=style["color"], ls=style["ls"] if now else "-", zorder=5,
                solid_capstyle="round")
        capsule(ax, base, tip, radius, zorder=5, **style)

    # The overview: the workspace, the arm now, every cell where a contact is bad over the
    # horizon (the moving arm's sweep), the person.
    ax = axes[0]
    w = d["workspace"]
    union = {tuple(c) for s in trace for c in s["robot_cells"]}
    if union:
        ui = [c[0] for c in union]
        uj = [c[1] for c in union]
        ubox = (min(ui), max(ui), min(uj), max(uj))
        img = grid_image(list(union), [1.0] * len(union), ubox, dx)
        ax.imshow(img, origin="lower", cmap=robot_cmap, interpolation="nearest",
                  extent=(ubox[0] * dx, (ubox[1] + 1) * dx, ubox[2] * dx, (ubox[3] + 1) * dx))
    arm(ax, tip0, now=True)
    ax.plot([base[0]], [base[1]], "ks", markersize=6, zorder=6)
    person(ax)
    ax.add_patch(plt.Rectangle((extent[0], extent[2]), extent[1] - extent[0],
                               extent[3] - extent[2], fill=False, ls=":", color="k", lw=1))
    ax.set_xlim(w[0], w[1])
    ax.set_ylim(w[2], w[3])
    ax.set_aspect("equal")
    ax.set_title(f"the cell: the arm now and where it moves\nover the horizon ({m} steps, "
                 f"{m * dt:.2f} s; dotted: the steps' view)", fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")

    # Each step: the arm at k dt, its cells where a contact at step k is bad, the mass there.
    bads, entering = [], []
    image = None
    for k, s in enumerate(trace):
        ax = axes[1 + k]
        if s["robot_cells"]:
            img = grid_image([tuple(c) for c in s["robot_cells"]], [1.0] * len(s["robot_cells"]),
                             box, dx)
            ax.imshow(img, origin="lower", cmap=robot_cmap, interpolation="nearest",
                      extent=extent, alpha=0.8)
        cells = [(c[0], c[1]) for c in s["mass"]]
        mass = [c[2] for c in s["mass"]]
        bad = [c[3] for c in s["mass"]]
        total, bad_k = sum(mass), sum(bad)
        bads.append(bad_k)
        entering.append(total)
        img = grid_image(cells, mass, box, dx)
        img[~(img >= MASS_FLOOR)] = np.nan
        image = ax.imshow(img, origin="lower", cmap="viridis", norm=norm,
                          interpolation="nearest", extent=extent, zorder=2)
        heavy = [(c, b) for c, b in zip(cells, bad) if b >= MASS_FLOOR]
        if heavy:
            ax.scatter([(c[0] + 0.5) * dx for c, _ in heavy], [(c[1] + 0.5) * dx for c, _ in heavy],
                       marker="x", s=10, color="#d62828", linewidths=0.8, zorder=4)
        if k > 0:
            arm(ax, tip0, now=True)
        arm(ax, s["tip"])
        person(ax)
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
        ax.set_aspect("equal")
        still = "" if s["robot_cells"] else " (the arm slow or at rest)"
        ax.set_title(f"step {k}: t = {k * dt:.2f} s{still}\nmass entering {num(total)}, bad "
                     f"here {num(bad_k)}", fontsize=9)
        ax.set_xlabel("x [m]")
        if k % cols == cols - 1 or k == 0:
            ax.set_ylabel("y [m]")

    # Where the mass went: per step, the part absorbed as bad and the cumulative bad mass
    # against θ.
    ax = axes[2 + m]
    ks = np.arange(len(trace))
    ax.bar(ks, entering, color="#8ecae6", label="mass entering the step")
    ax.bar(ks, bads, color="#d62828", label="absorbed as bad (impact)")
    ax.plot(ks, np.cumsum(bads), "k.-", label="bad so far")
    ax.axhline(theta, color="k", ls="--", lw=1, label=f"θ = {theta:g}")
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_ylim(0, 1.5)
    ax.set_xticks(ks)
    ax.set_xticklabels([f"{k}\n{k * dt:.2f} s" for k in ks], fontsize=8)
    ax.set_xlabel("step")
    ax.set_ylabel("probability")
    ax.set_title(f"where the mass went (run to the horizon:\nbad {num(d['traced']['bad'])}, "
                 f"upper {num(d['traced']['upper'])})", fontsize=9)
    ax.legend(fontsize=7, loc="center right", framealpha=0.9)
    for extra in axes[3 + m:]:
        extra.axis("off")

    if image is not None:
        cb = fig.colorbar(image, cax=fig.add_axes([0.925, 0.2, 0.012, 0.6]))
        cb.set_label(f"probability mass per {dx * 100:g} cm cell")
    handles = [
        Line2D([], [], color="#6c757d", ls="--", lw=2, label="arm now (inflated outline)"),
        Line2D([], [], color="#c1121f", lw=3, label="arm at the step"),
        Patch(color="#f4a259", label="cells where a contact is bad at the step "
              f"({d['impact_rule'].replace('_', ' ')} rule)"),
        Line2D([], [], color="#d62828", marker="x", ls="", label="mass absorbed as bad (in the cells, or\ncrossing the step before's)"),
        Line2D([], [], color="#1d3557", marker="*", ls="", markersize=10,
               label="person now (arrow: 2 dt of velocity)"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=8, frameon=False)
    lo, hi = v["probability"]
    calibrated = (f", calibrated upper {num(v['calibrated_upper'])}"
                  if "calibrated_upper" in v else "")
    question = ("a GO's commitment" if v.get("question") == "go_commitment" else "the plan")
    fig.suptitle(
        f"{v['verdict']}: P(impact within {m} steps = {m * dt:.2f} s) in [{num(lo)}, {num(hi)}]"
        f"{calibrated} against θ = {theta:g} ({v['decided_by']})\nperson at ({hx:g}, {hy:g}) m moving "
        f"({hvx:g}, {hvy:g}) m/s; robot at plan time {v['time']:g} s ({v['phase']}, "
        f"{'fast' if v['robot_fast'] else 'slow'}); judged: {question}",
        fontsize=11, color="#c1121f" if v["verdict"] == "HALT" else "#2a9d8f")
    fig.subplots_adjust(left=0.05, right=0.9, top=0.86, bottom=0.12, wspace=0.3, hspace=0.45)
    return plot_save.save(fig, a.out, 100, "plot_predict.py")


if __name__ == "__main__":
    sys.exit(main())
