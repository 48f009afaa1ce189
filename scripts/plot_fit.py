#!/usr/bin/env python3
"""Draw the data pmf and both fitted pdfs for the most populated bins of a motion model.

The paper's Fig. 3. Usage: plot_fit.py MODEL.json OUT.png|OUT.svg [--pdfs N] [--log]
Run by `hrisk fit --plot`; needs matplotlib (Debian: python3-matplotlib).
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
except ImportError as e:
    print(f"plot_fit.py: matplotlib cannot be imported: {e}", file=sys.stderr)
    sys.exit(3)


def kernel_pdf(kernels, lower, upper, xs):
    """The truncated, normalised kernel sum f(x) = sum_i W_i exp(-((x - m_i) / c_i)^2)."""

    def cdf(z):
        return 0.5 * math.erfc(-z / math.sqrt(2))

    mass = 0.0
    for k in kernels:
        s = k["width"] / math.sqrt(2)
        mass += k["weight"] * (cdf((upper - k["centre"]) / s) - cdf((lower - k["centre"]) / s))
    ys = []
    for x in xs:
        f = 0.0
        for k in kernels:
            z = (x - k["centre"]) / k["width"]
            f += k["weight"] * math.exp(-z * z) / (k["width"] * math.sqrt(math.pi))
        ys.append(f / mass)
    return ys


def fmt(x):
    return "-" if x is None else f"{x:.3f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model")
    ap.add_argument("out")
    ap.add_argument("--pdfs", type=int, default=4, help="number of bins (rows)")
    ap.add_argument("--log", action="store_true", help="logarithmic density axis")
    a = ap.parse_args()
    with open(a.model) as f:
        m = json.load(f)
    lower, upper = m["support"]
    pdfs = sorted(m["pdfs"], key=lambda p: p["samples"], reverse=True)[: max(a.pdfs, 1)]
    n = len(pdfs)
    # Per bin: each component on a linear axis (the paper's Fig. 3) and on a log axis, where
    # the tails (and a Gaussian's failure to follow them) are visible.
    fig, axes = plt.subplots(n, 4, figsize=(17, 2.7 * n + 0.7), squeeze=False)
    xs = [lower + (upper - lower) * i / 800 for i in range(801)]
    for row, p in enumerate(pdfs):
        for col, comp in enumerate(["a_par", "a_perp"]):
            c = p[comp]
            pmf = c["pmf"]
            total = sum(pmf["counts"]) or 1.0
            w = pmf["width"]
            lefts = [pmf["lower"] + i * w for i in range(len(pmf["counts"]))]
            dens = [k / (total * w) for k in pmf["counts"]]
            sym = r"$a_\parallel(k+1)$" if comp == "a_par" else r"$a_\perp(k+1)$"
            for log in (False, True):
                ax = axes[row][2 * col + (1 if log else 0)]
                ax.bar(lefts, dens, width=w, align="edge", color="0.82", edgecolor="0.55",
                       linewidth=0.4, label=f"data pmf (n = {int(total)})")
                for key, name, style in [("gaussian", "Gaussian", "C0--"),
                                         ("three_kernels", "3 kernels", "C3-")]:
                    met = c[key]["metrics"]
                    label = (f"{name}: KS {fmt(met['ks_binned'])}, KL {fmt(met['kl'])}, "
                             f"LL$_{{ho}}$ {fmt(met['heldout_loglik'])}")
                    if c["selected"] == key:
                        label += " *"
                    ax.plot(xs, kernel_pdf(c[key]["kernels"], lower, upper, xs), style,
                            linewidth=1.3, label=label)
                ax.set_xlim(max(lower, -1.5), min(upper, 1.5))
                ax.set_xlabel(sym + r" [m/s$^2$]")
                if log:
                    ax.set_yscale("log")
                    positive = [d for d in dens if d > 0]
                    if positive:
                        ax.set_ylim(0.5 * min(positive), 3 * max(positive))
                    ax.set_title(f"{p['id']}: {sym}, log scale", fontsize=9)
                else:
                    ax.set_ylabel("density [s$^2$/m]")
                    ax.set_title(f"bin {p['id']}: {sym}", fontsize=9)
                    ax.legend(fontsize=6.5, loc="upper left", framealpha=0.85)
    fig.suptitle(f"Next body-frame acceleration, data pmf and fits (dt = {m['dt']} s; "
                 "KS at histogram edges, * = selected by held-out likelihood)", fontsize=10)
    fig.tight_layout()
    return plot_save.save(fig, a.out, 110, "plot_fit.py")


if __name__ == "__main__":
    sys.exit(main())
