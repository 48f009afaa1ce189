#!/usr/bin/env python3
"""Markdown tables of a `hrisk simulate` output directory (docs/evaluation.md).

Usage: summarize_simulate.py DIR. Prints three tables: every policy setting over the paired
days (means per day with 95 % bootstrap intervals, summary.csv), the predictor at matched safety
against each baseline's sweep (matched.csv), and the predictor against the reference proximity
range (ratios.csv, the paper's Fig. 5 both ways). The file formats are in
docs/simulate-output.md.
"""
import csv
import json
import math
import os
import sys


def rows(d, name):
    with open(os.path.join(d, name), newline="") as f:
        return list(csv.DictReader(f))


def fnum(s):
    return float(s) if s not in ("", None) else math.nan


def ci(r, key, scale=1.0, fmt="{:.2f}"):
    """'mean [low, high]' of a column and its _ci95_low / _ci95_high columns."""
    vals = [fnum(r[key]), fnum(r[key + "_ci95_low"]), fnum(r[key + "_ci95_high"])]
    text = [fmt.format(v * scale) if math.isfinite(v) else "–" for v in vals]
    return f"{text[0]} [{text[1]}, {text[2]}]"


def settings_table(d):
    print("| fast share | setting | halted (% of the day) | impacts with the robot moving, per day |")
    print("|---|---|---|---|")
    for r in rows(d, "summary.csv"):
        print(f"| {float(r['fast_share']):g} | {r['setting']} | "
              f"{ci(r, 'halted_fraction', 100)} | {ci(r, 'impacts_per_day')} |")


def matched_table(d):
    print("| fast share | baseline | θ | hrisk impacts/day | hrisk halted % | baseline halted % at "
          "equal impacts | hrisk / baseline halted | note |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows(d, "matched.csv"):
        base = fnum(r["baseline_halted_fraction"])
        note = f"outside the sweep ({r['out_of_range']})" if r["out_of_range"] else ""
        share = fnum(r["replicates_out_of_range"])
        if not note and share > 0:
            note = f"{100 * share:.0f} % of the replicates outside the sweep"
        base_text = f"{100 * base:.2f}" if math.isfinite(base) else "–"
        print(f"| {float(r['fast_share']):g} | {r['baseline']} | {float(r['threshold']):g} | "
              f"{ci(r, 'impacts_per_day')} | {ci(r, 'halted_fraction', 100)} | {base_text} |",
              end="")
        print(f" {ci(r, 'ratio', 1, '{:.3f}')} | {note} |")


def ratios_table(d):
    meta = json.load(open(os.path.join(d, "outcomes.json")))
    rng = meta["proximity"]["range_m"]
    print(f"| fast share | θ | hrisk / proximity ({rng:.2f} m) halted | proximity / hrisk |")
    print("|---|---|---|---|")
    for r in rows(d, "ratios.csv"):
        print(f"| {float(r['fast_share']):g} | {float(r['threshold']):g} | "
              f"{ci(r, 'hrisk_over_proximity', 1, '{:.3f}')} | "
              f"{ci(r, 'proximity_over_hrisk', 1, '{:.2f}')} |")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    meta = json.load(open(os.path.join(d, "outcomes.json")))
    prov = meta.get("provenance", {})
    print(f"{meta['days']} paired days of {meta['hours']} h, seed {meta['seed']}; operators held "
          f"out from the predictor's model: {prov.get('held_out')} ({prov.get('held_out_reason')})"
          "\n")
    settings_table(d)
    print()
    matched_table(d)
    print()
    ratios_table(d)
    print("\n(means per day over the paired days; [95 % percentile bootstrap interval over days])")


if __name__ == "__main__":
    main()
