#!/usr/bin/env python3
"""Plot the grid study of `hrisk validate --sweep-dx`: P(F<=m region), DTMC vs Monte Carlo.

Usage: plot_grid_study.py STUDY.csv OUT.png|OUT.svg
The CSV has the columns dx,dtmc,dtmc_upper,mc,mc_low,mc_high,... (one row per cell size).
Left: the DTMC interval [p, p + eps] per dx and the Monte Carlo estimate with its 99 % interval.
Right: |DTMC - MC| against dx (log-log), the discretisation error. Needs matplotlib.
"""
import csv
import sys

import plot_save  # beside this script

# Exit codes hrisk tells apart (cli/scripts.cpp, draw_plot): 3 matplotlib cannot be imported,
# 4 the plot cannot be written, 5 no plot format for the output's extension.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError as e:
    print(f"plot_grid_study.py: matplotlib cannot be imported: {e}", file=sys.stderr)
    sys.exit(3)


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(sys.argv[1], newline="") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    if not rows:
        print("plot_grid_study.py: no rows", file=sys.stderr)
        return 1
    rows.sort(key=lambda r: r["dx"])
    dx = [100 * r["dx"] for r in rows]  # cm
    lo = [r["dtmc"] for r in rows]
    hi = [r["dtmc_upper"] for r in rows]
    mc, mc_lo, mc_hi = rows[0]["mc"], rows[0]["mc_low"], rows[0]["mc_high"]

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.axhspan(mc_lo, mc_hi, color="tab:orange", alpha=0.25, label="Monte Carlo 99% interval")
    a.axhline(mc, color="tab:orange", label="Monte Carlo")
    a.errorbar(dx, lo, yerr=[[0] * len(lo), [h - l for l, h in zip(lo, hi)]], fmt="o-",
               color="tab:blue", capsize=4, label="DTMC [p, p + eps]")
    a.set_xscale("log")
    a.set_xticks(dx, [f"{d:g}" for d in dx])
    a.minorticks_off()
    a.set_xlabel("cell size dx (cm)")
    a.set_ylabel("P(enter region within m steps)")
    a.set_title("Grid study")
    a.legend(fontsize=8)

    err = [max(abs(l - mc), 1e-12) for l in lo]
    b.loglog(dx, err, "o-", color="tab:blue", label="|DTMC - MC|")
    b.axhline(mc_hi - mc, color="tab:orange", ls="--", label="MC 99% half-width")
    b.set_xticks(dx, [f"{d:g}" for d in dx])
    b.minorticks_off()
    b.set_xlabel("cell size dx (cm)")
    b.set_ylabel("absolute difference")
    b.set_title("Discretisation error")
    b.legend(fontsize=8)
    fig.tight_layout()
    return plot_save.save(fig, sys.argv[2], 120, "plot_grid_study.py")


if __name__ == "__main__":
    sys.exit(main())
