#!/usr/bin/env python3
"""Draw the working-day figures from the output directory of `hrisk simulate`.

fig_pareto: halted time against moving-robot impacts per day, every policy's sweep as a curve
with 95 % bootstrap intervals as bars, one panel per share of fast motion.
fig5_halted_ratio: the paper's Fig. 5 both ways against the reference proximity range —
predictor / sensor and sensor / predictor halted time against θ.
fig_matched: predictor / baseline halted time at equal impacts (matched.csv) against θ.
fig_calibration: the predictor's GO decisions binned by their upper bound P against the observed
frequency of a moving-robot impact within the horizon (Wilson intervals), with the diagonal.
fig_severity: the robot's speed at each moving-robot impact, per policy setting.
fig4_prediction_time: CDF of the prediction time per threshold (day 0).
fig6_trajectory: top view of one operator's path with the stops of each policy.
Usage: plot_simulate.py DIR [--format png|svg]. Needs matplotlib (python3-matplotlib).
The file formats are in docs/simulate-output.md.
"""
import argparse
import csv
import json
import math
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FAMILY_STYLE = {"none": ("black", "s"), "proximity": ("tab:red", "o"),
                "iso_ssm": ("tab:purple", "^"), "iso_ssm_measured": ("tab:pink", "v"),
                "hrisk": ("tab:blue", "D")}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fnum(s):
    return float(s) if s not in ("", None) else math.nan


def err(mid, lo, hi):
    """Matplotlib's asymmetric error bar lengths (0 where undefined)."""
    low = [m - l if math.isfinite(m) and math.isfinite(l) else 0 for m, l in zip(mid, lo)]
    high = [h - m if math.isfinite(m) and math.isfinite(h) else 0 for m, h in zip(mid, hi)]
    return [low, high]


def shares_of(rows):
    return sorted({float(r["fast_share"]) for r in rows})


def panels(n, width=5.0, height=4.0):
    fig, axes = plt.subplots(1, n, figsize=(width * n, height), squeeze=False)
    return fig, axes[0]


def save(fig, out):
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def fig_pareto(d, out):
    rows = read_csv(os.path.join(d, "summary.csv"))
    shares = shares_of(rows)
    fig, axes = panels(len(shares))
    for ax, share in zip(axes, shares):
        by_family = defaultdict(list)
        for r in rows:
            if float(r["fast_share"]) == share:
                by_family[r["policy"]].append(r)
        for family, rs in by_family.items():
            rs.sort(key=lambda r: fnum(r["knob"]) if r["knob"] else 0)
            x = [fnum(r["impacts_per_day"]) for r in rs]
            y = [100 * fnum(r["halted_fraction"]) for r in rs]
            xe = err(x, [fnum(r["impacts_per_day_ci95_low"]) for r in rs],
                     [fnum(r["impacts_per_day_ci95_high"]) for r in rs])
            ye = err(y, [100 * fnum(r["halted_fraction_ci95_low"]) for r in rs],
                     [100 * fnum(r["halted_fraction_ci95_high"]) for r in rs])
            colour, marker = FAMILY_STYLE.get(family, ("grey", "x"))
            ax.errorbar(x, y, xerr=xe, yerr=ye, color=colour, marker=marker, ms=4, lw=1,
                        capsize=2, ls="-" if len(rs) > 1 else "none", label=family)
            for r, xi, yi in zip(rs, x, y):
                if r["knob"]:
                    ax.annotate(f"{float(r['knob']):.3g}", (xi, yi), fontsize=6, color=colour,
                                xytext=(3, 3), textcoords="offset points")
        days = rows[0]["days"] if rows else "?"
        ax.set_title(f"fast share {share:g} ({days} paired days, 95 % bootstrap)", fontsize=9)
        ax.set_xlabel("impacts with the robot moving, per day")
        ax.set_ylabel("halted time (% of the day)")
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Pareto: each policy's knob swept (θ, range m, assumed human speed m/s)",
                 fontsize=10)
    save(fig, out)


def ratio_panel(ax, rows, key, title, ylabel, claim):
    drawn = False
    for share in shares_of(rows):
        rs = sorted((r for r in rows if float(r["fast_share"]) == share),
                    key=lambda r: float(r["threshold"]))
        x = [float(r["threshold"]) for r in rs]
        y = [fnum(r[key]) for r in rs]
        if not any(math.isfinite(v) for v in y):
            continue  # no matched value at this share (outside the baseline's sweep)
        e = err(y, [fnum(r[key + "_ci95_low"]) for r in rs], [fnum(r[key + "_ci95_high"]) for r in rs])
        ax.errorbar(x, y, yerr=e, marker="o", capsize=3, label=f"fast share {share:g}")
        drawn = True
    thresholds = [float(r["threshold"]) for r in rows]
    if not drawn:
        # Nothing to draw: say so (a log axis over no data cannot be drawn at all).
        ax.text(0.5, 0.5, "no matched value: the predictor's impact rate\nis outside this "
                "baseline's sweep at every θ", transform=ax.transAxes, ha="center", va="center",
                fontsize=9, color="grey")
        if thresholds:
            ax.set_xlim(min(thresholds) / 2, max(thresholds) * 2)
        ax.set_ylim(0, 1)
    if claim is not None:
        ax.axhline(claim, color="grey", ls=":", lw=1)
        ax.text(min((float(r["threshold"]) for r in rows), default=1), claim,
                "paper: ≥ 80 % less", fontsize=8, color="grey", va="bottom")
    ax.set_xscale("log")
    ax.set_xlabel("halt threshold θ")
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(title, fontsize=9)
    if drawn:
        ax.legend(fontsize=8)


def fig5(d, out):
    rows = read_csv(os.path.join(d, "ratios.csv"))
    meta = json.load(open(os.path.join(d, "outcomes.json")))
    rng = meta["proximity"]["range_m"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4))
    ratio_panel(ax, rows, "hrisk_over_proximity",
                f"predictor / proximity sensor ({rng:.2f} m): lower is better",
                "halted time, hrisk / sensor", 0.2)
    ratio_panel(bx, rows, "proximity_over_hrisk",
                f"proximity sensor ({rng:.2f} m) / predictor (the paper's Fig. 5): higher is "
                "better", "halted time, sensor / hrisk", 5.0)
    save(fig, out)


def fig_matched(d, out):
    rows = read_csv(os.path.join(d, "matched.csv"))
    baselines = sorted({r["baseline"] for r in rows})
    fig, axes = panels(len(baselines), 5.5)
    for ax, b in zip(axes, baselines):
        rs = [r for r in rows if r["baseline"] == b]
        ratio_panel(ax, rs, "ratio",
                    f"predictor / {b} halted time at equal moving impacts per day\n"
                    "(missing: the predictor's rate is outside the sweep)",
                    f"halted time, hrisk / {b}", 0.2)
    save(fig, out)


def fig_calibration(d, out):
    rows = read_csv(os.path.join(d, "calibration.csv"))
    shares = shares_of(rows)
    fig, axes = panels(len(shares))
    for ax, share in zip(axes, shares):
        for theta in sorted({float(r["threshold"]) for r in rows}):
            rs = [r for r in rows if float(r["fast_share"]) == share
                  and float(r["threshold"]) == theta and int(r["decisions"]) > 0]
            x = [max(fnum(r["mean_upper"]), 1e-9) for r in rs]
            y = [fnum(r["observed_frequency"]) for r in rs]
            lo = [fnum(r["observed_ci95_low"]) for r in rs]
            hi = [fnum(r["observed_ci95_high"]) for r in rs]
            line = ax.errorbar([xi for xi, yi in zip(x, y) if yi > 0],
                               [yi for yi in y if yi > 0],
                               yerr=err([yi for yi in y if yi > 0],
                                        [l for l, yi in zip(lo, y) if yi > 0],
                                        [h for h, yi in zip(hi, y) if yi > 0]),
                               marker="o", ls="none", capsize=2, label=f"θ = {theta:g}")
            # No impact observed: the Wilson upper bound as an upper limit.
            ax.plot([xi for xi, yi in zip(x, y) if yi == 0], [h for h, yi in zip(hi, y) if yi == 0],
                    "v", color=line[0].get_color(), alpha=0.6)
        ax.plot([1e-9, 1], [1e-9, 1], color="grey", ls="--", lw=1, label="observed = predicted")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(1e-9, 1.5)
        ax.set_ylim(1e-5, 1.5)
        ax.set_xlabel("predicted upper bound of P(impact), bin mean (GO decisions)")
        ax.set_ylabel("observed moving-robot impact frequency")
        ax.set_title(f"Calibration, fast share {share:g} (▼: none seen, Wilson upper bound)",
                     fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    save(fig, out)


def featured_settings(labels, meta):
    """The settings worth a curve: none, the reference range, SSM at 1.6 m/s, the predictor."""
    rng = meta["proximity"]["range_m"]
    keep = []
    for s in meta["settings"]:
        p, k = s["policy"], s["knob"]
        if (p in ("none", "hrisk", "iso_ssm_measured") or (p == "proximity" and abs(k - rng) < 1e-9)
                or (p == "iso_ssm" and abs(k - 1.6) < 1e-9)):
            keep.append(s["setting"])
    return [l for l in labels if l in keep]


def fig_severity(d, out):
    rows = read_csv(os.path.join(d, "impacts.csv"))
    meta = json.load(open(os.path.join(d, "outcomes.json")))
    shares = [float(s) for s in meta["fast_shares"]]
    labels = featured_settings([s["setting"] for s in meta["settings"]], meta)
    fig, axes = panels(len(shares))
    moving = [r for r in rows if r["moving"] == "1"]
    top = max([float(r["robot_speed"]) for r in moving] + [0.5])
    bins = [top * i / 20 for i in range(21)]
    for ax, share in zip(axes, shares):
        for label in labels:
            mine = [r for r in rows if float(r["fast_share"]) == share and r["setting"] == label]
            v = [float(r["robot_speed"]) for r in mine if r["moving"] == "1"]
            if v:
                ax.hist(v, bins=bins, histtype="step", lw=1.2,
                        label=f"{label} ({len(v)} of {len(mine)} impacts)")
        ax.axvline(meta.get("robot_speed_threshold", 0.25), color="grey", ls=":", lw=1)
        ax.set_xlabel("robot speed at the impact (m/s, link point nearest the person)")
        ax.set_ylabel(f"moving-robot impacts over {meta['days']} days")
        ax.set_title(f"Severity of the moving-robot impacts, fast share {share:g} (dotted: the "
                     "moving threshold)", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    save(fig, out)


def fig4(d, out):
    times = defaultdict(list)
    first_share = None
    for row in read_csv(os.path.join(d, "prediction_times.csv")):
        share = float(row["fast_share"])
        if first_share is None:
            first_share = share
        if share == first_share:
            times[float(row["threshold"])].append(float(row["latency_us"]))
    fig, ax = plt.subplots(figsize=(6, 4))
    for theta in sorted(times):
        xs = sorted(times[theta])
        n = len(xs)
        ax.step([x / 1000 for x in xs], [(i + 1) / n for i in range(n)], where="post",
                label=f"θ = {theta:g} ({n} predictions)")
    ax.set_xscale("log")
    ax.set_xlabel("prediction time (ms, one core)")
    ax.set_ylabel("fraction of predictions")
    ax.set_ylim(0, 1.01)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"CDF of the prediction time (fast share {first_share}, day 0)")
    ax.legend(loc="lower right", fontsize=8)
    save(fig, out)


def fig6(d, out):
    meta = json.load(open(os.path.join(d, "outcomes.json")))
    trace = read_csv(os.path.join(d, "trace.csv"))
    cell = meta["cell"]
    x0, x1, y0, y1 = cell["workspace"]
    bx, by = cell["base"]
    fig, ax = plt.subplots(figsize=(9.5, 4.8))
    ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, color="black", lw=1))
    reach = cell["reach"][1] + cell["inflation_m"]
    ax.add_patch(plt.Circle((bx, by), reach, fill=True, color="tab:orange", alpha=0.08))
    ax.add_patch(plt.Circle((bx, by), reach, fill=False, color="tab:orange", ls="--", lw=1))
    rng = meta["proximity"]["range_m"]
    ax.add_patch(plt.Circle((bx, by), reach + rng, fill=False, color="tab:red", ls=":", lw=1))
    for st in cell["stations"]:
        tx, ty = st["tip"]
        ax.plot([bx, tx], [by, ty], color="tab:orange", lw=3, alpha=0.6)
        ax.annotate(st["name"], (tx, ty), fontsize=7, color="tab:orange")
    ax.plot([bx], [by], "ks")
    if trace:
        xs = [float(r["x"]) for r in trace]
        ys = [float(r["y"]) for r in trace]
        ax.plot(xs, ys, "-", color="black", lw=1)
        ax.plot(xs[0], ys[0], "k>", ms=6)
        labels = featured_settings([k[7:] for k in trace[0] if k.startswith("halted:")], meta)
        labels = [l for l in labels if l != "none"]
        markers = "osD^vP*Xh"
        n = len(labels)
        for i, label in enumerate(labels):
            off = 0.035 * (i - (n - 1) / 2)
            pts = [(float(r["x"]) + off, float(r["y"]) + off) for r in trace
                   if r["halted:" + label] == "1"]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], markers[i % len(markers)], ms=4,
                    label=f"{label}: {len(pts)} of {len(trace)} steps halted", alpha=0.8)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    op = meta.get("featured_operator") or {}
    ax.set_title(f"Operator {op.get('id', '')} ({os.path.basename(str(op.get('source', '')))}),"
                 f" day 0, stops of each policy", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(x0 - 0.3, x1 + 0.3)
    ax.set_ylim(y0 - 0.3, y1 + 0.3)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    save(fig, out)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dir")
    p.add_argument("--format", default="png", choices=["png", "svg"])
    a = p.parse_args()
    for name, draw in (("fig_pareto", fig_pareto), ("fig5_halted_ratio", fig5),
                       ("fig_matched", fig_matched), ("fig_calibration", fig_calibration),
                       ("fig_severity", fig_severity), ("fig4_prediction_time", fig4),
                       ("fig6_trajectory", fig6)):
        draw(a.dir, os.path.join(a.dir, f"{name}.{a.format}"))


if __name__ == "__main__":
    main()
