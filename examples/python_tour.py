#!/usr/bin/env python3
# %% [markdown]
# # hrisk from Python: fit, abstract, check, decide, and a calibration curve
#
# A notebook-style tour (cells marked `# %%`, as Jupyter, VS Code and jupytext read them) of
# docs/python.md. Run it from the project root after the build:
#
#     PYTHONPATH=build/python /usr/bin/python3 examples/python_tour.py [--out out/tour] [--quick]
#
# It fits a human motion model on the bundled trajectories, builds the abstraction of the shoe
# cell from it, checks a property on Knuth & Yao's die, decides for a person beside the arm,
# then simulates working days (`hrisk simulate`, the C++ binary) and plots the predictor's
# calibration curve: the bound it predicted against how often an impact followed.

# %%
import argparse
import csv
import pathlib
import subprocess
import sys

import numpy as np

import hrisk

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
ap = argparse.ArgumentParser(description="the hrisk Python tour")
ap.add_argument("--out", default="out/tour", help="folder for the files it writes")
ap.add_argument("--hrisk", default=str(ROOT / "build" / "cli" / "hrisk"), help="the hrisk binary")
ap.add_argument("--quick", action="store_true", help="a short simulation (a smoke test)")
args = ap.parse_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
print(f"hrisk {hrisk.__version__}")

# %% [markdown]
# ## 1. Fit the motion model and build the abstraction
# The bundled trajectories (`t,id,x,y`, 0.4 s) resampled to the cell's 0.33 s, as
# `hrisk fit --resample 0.33`; then the abstraction at 5 cm, as `hrisk abstract`.

# %%
model = hrisk.fit([EXAMPLES / "trajectories.csv"], resample=0.33)
model.save(out / "motion-model.json")
print(model)
abstraction = hrisk.abstract(model, dx=0.05, dt=0.33)
abstraction.save(out / "shoe-5cm.hra")
print(abstraction)

# %% [markdown]
# ## 2. Check a property
# Errors are exceptions carrying the located message (`hrisk.PropertyError`, ...).

# %%
die = hrisk.load_model(EXAMPLES / "die.tra")
six = hrisk.check(die, 'P=? [ F "six" ]')
print(f'P=? [ F "six" ] = {six.value} ({six.method}); per state: {np.round(six.values, 4)}')
try:
    hrisk.check(die, 'P=? [ F "sixx" ]')
except hrisk.PropertyError as e:
    print(e)

# %% [markdown]
# ## 3. Decide for a person beside the arm

# %%
cell = hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", out / "shoe-5cm.hra")
d = cell.decide([(0.6, 1.0, 0.5, 0.3)], hrisk.RobotState(plan_time=3))
print(f"{'HALT' if d.halt else 'GO'} ({d.reason}): P(impact) in [{d.lower:.4g}, {d.upper:.4g}]")

# %% [markdown]
# ## 4. A calibration curve from a simulation
# `hrisk simulate` runs working days with operators walking the trajectories around the robot,
# the predictor deciding every tick; `calibration.csv` bins its GO decisions by the predicted
# bound and counts the impacts that followed (docs/simulate-output.md). A calibrated predictor
# has each bin's observed frequency at or below its predicted bound.

# %%
hours, days = ("0.1", "2") if args.quick else ("1", "8")
subprocess.run([args.hrisk, "simulate", "--scenario", str(EXAMPLES / "shoe-cell.yaml"),
                "--abstraction", str(out / "shoe-5cm.hra"), "--trajectories",
                str(EXAMPLES / "trajectories.csv"), "--hours", hours, "--days", days,
                "--thresholds", "0.05", "--arrivals-per-hour", "120", "--fast-share", "0.4",
                "--no-plot", "--out", str(out / "simulation")],
               check=True, stdout=subprocess.DEVNULL)
with open(out / "simulation" / "calibration.csv") as f:
    rows = [r for r in csv.DictReader(f) if int(r["decisions"]) > 0]
predicted = np.array([float(r["mean_upper"]) for r in rows])
observed = np.array([float(r["observed_frequency"]) for r in rows])
ci_low = np.array([float(r["observed_ci95_low"]) for r in rows])
ci_high = np.array([float(r["observed_ci95_high"]) for r in rows])
decisions = np.array([int(r["decisions"]) for r in rows])
for r in rows:
    print(f"bound in [{r['bin_low']}, {r['bin_high']}): {r['decisions']} GO decisions, "
          f"{r['impacts']} impacts")

# %%
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit("the plot needs matplotlib (Debian: python3-matplotlib; run with /usr/bin/python3)")
floor = 1e-7
fig, ax = plt.subplots(figsize=(6, 5))
ax.plot([floor, 1], [floor, 1], "k--", lw=1, label="calibrated: observed = predicted")
ax.errorbar(np.maximum(predicted, floor), np.maximum(observed, floor),
            yerr=[np.maximum(observed, floor) - np.maximum(ci_low, floor),
                  np.maximum(ci_high, floor) - np.maximum(observed, floor)],
            fmt="o", color="#1d3557", ecolor="#8ecae6", capsize=3,
            label="GO decisions per bin (95 % Clopper-Pearson)")
for x, y, n in zip(predicted, observed, decisions):
    ax.annotate(f"n={n}", (max(x, floor), max(y, floor)), xytext=(4, 8),
                textcoords="offset points", fontsize=7)
if not observed.any():
    ax.text(0.03, 0.80, "no impact followed a GO: the points sit on the floor,\nthe bars reach "
            "the 95 % upper limit of the frequency", transform=ax.transAxes, ha="left", va="top",
            fontsize=7.5)
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlim(floor, 1.5)
ax.set_ylim(floor, 1.5)
ax.set_xlabel("predicted impact probability (mean upper bound of the bin)")
ax.set_ylabel(f"observed impact frequency (floor {floor:g})")
ax.set_title(f"Calibration of the predictor's GO decisions\n(shoe cell, θ = 0.05, {days} "
             f"simulated days of {hours} h)", fontsize=10)
ax.legend(fontsize=8, loc="upper left")
fig.tight_layout()
fig.savefig(out / "calibration.png", dpi=110)
print(f"wrote {out / 'calibration.png'}")
