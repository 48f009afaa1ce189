#!/usr/bin/env python3
"""Animate a recorded stream of decisions: the cell, the arm, the people and their bounds at
each tick, HALT/GO, and the union bound over time.

Usage: plot_replay.py DIR/<setting> --out replay.mp4 [--start S] [--end S] [--fps N]
       plot_replay.py DIR/<setting> --frame T --out frame.png     (one tick, as a picture)

DIR/<setting> is a folder `hrisk simulate --record DIR` wrote (stream.jsonl: the monitor's
input; decisions.jsonl: its decisions; replay.txt: the command that replays them). The arm's
pose comes from the recorded cell itself, loaded with the hrisk Python module (replay.txt names
the scenario, abstraction, seed and fast share; --scenario and --abstraction override paths
that do not resolve from here). .mp4 needs ffmpeg (Debian: ffmpeg), .gif Pillow; matplotlib
(Debian: python3-matplotlib). Run with /usr/bin/python3, PYTHONPATH=build/python.
"""
import argparse
import json
import math
import os
import shlex
import shutil
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    from matplotlib import animation  # noqa: E402
    from matplotlib.colors import LogNorm  # noqa: E402
    from matplotlib.lines import Line2D  # noqa: E402
    import numpy as np  # noqa: E402
except ImportError as e:
    print(f"plot_replay.py: matplotlib cannot be imported: {e} (Debian: python3-matplotlib; "
          "run with /usr/bin/python3)", file=sys.stderr)
    sys.exit(3)


def fail(message):
    print(f"plot_replay.py: error: {message}", file=sys.stderr)
    sys.exit(1)


def import_hrisk():
    """The hrisk module: from PYTHONPATH, else from build/python beside this script."""
    try:
        import hrisk  # noqa: F401
        return hrisk
    except ImportError:
        pass
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, os.path.join(here, "..", "build", "python"))
    try:
        import hrisk  # noqa: F401
        return hrisk
    except ImportError as e:
        fail(f"the hrisk Python module cannot be imported ({e}): build it (cmake --build build) "
             "and run with PYTHONPATH=build/python")


def replay_options(folder):
    """The options of the recorded `hrisk monitor` command (replay.txt)."""
    path = os.path.join(folder, "replay.txt")
    try:
        with open(path) as f:
            words = shlex.split(f.read().split("<")[0])
    except OSError as e:
        fail(f"{path}: cannot read the recording's command: {e.strerror} (is {folder} a folder "
             "of hrisk simulate --record?)")
    opts = {}
    for i, w in enumerate(words):
        if w.startswith("--") and i + 1 < len(words) and not words[i + 1].startswith("--"):
            opts[w[2:]] = words[i + 1]
    for key in ("scenario", "abstraction"):
        if key not in opts:
            fail(f"{path}: the command names no --{key}")
    return opts


def read_lines(path):
    out = []
    try:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                if line.strip():
                    try:
                        out.append(json.loads(line))
                    except json.JSONDecodeError as e:
                        fail(f"{path}:{n}: not a JSON line: {e.msg}")
    except OSError as e:
        fail(f"{path}: cannot read: {e.strerror}")
    return out


def ticks_of(folder):
    """Per tick (in time order): t, the robot line, the samples, and the decision."""
    stream = read_lines(os.path.join(folder, "stream.jsonl"))
    decisions = read_lines(os.path.join(folder, "decisions.jsonl"))
    ticks = {}
    for x in stream:
        tick = ticks.setdefault(x["t"], {"t": x["t"], "robot": None, "samples": [], "decision": None})
        if "robot" in x:
            tick["robot"] = x["robot"]
        elif "id" in x:
            tick["samples"].append((str(x["id"]), x["x"], x["y"]))
    for d in decisions:
        if d["t"] in ticks and "plan_time" in d:
            ticks[d["t"]]["decision"] = d
    out = [ticks[t] for t in sorted(ticks) if ticks[t]["decision"] is not None]
    if not out:
        fail(f"{folder}: no decided tick in stream.jsonl and decisions.jsonl")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="DIR/<setting> of hrisk simulate --record DIR")
    ap.add_argument("--out", required=True, help=".mp4 (ffmpeg), .gif, or with --frame .png/.svg")
    ap.add_argument("--frame", type=float, help="draw only the tick nearest this time (s)")
    ap.add_argument("--start", type=float, default=None, help="first time drawn (s)")
    ap.add_argument("--end", type=float, default=None, help="last time drawn (s)")
    ap.add_argument("--fps", type=float, default=None, help="frames per second (default: real time)")
    ap.add_argument("--scenario", help="the scenario, if replay.txt's path does not resolve here")
    ap.add_argument("--abstraction", help="the abstraction, likewise")
    ap.add_argument("--trail", type=int, default=6, help="ticks of each person's past drawn")
    a = ap.parse_args()

    ext = os.path.splitext(a.out)[1].lower()
    if a.frame is None and ext not in (".mp4", ".gif"):
        fail(f"{a.out}: an animation is .mp4 or .gif (or give --frame T for one picture)")
    if a.frame is None and ext == ".mp4" and shutil.which("ffmpeg") is None:
        fail("an .mp4 needs ffmpeg, which is not on PATH (Debian: ffmpeg); or write a .gif")
    opts = replay_options(a.folder)
    ticks = ticks_of(a.folder)
    times = np.array([k["t"] for k in ticks])
    upper = np.array([k["decision"]["bound"][1] for k in ticks])
    halt = np.array([k["decision"]["decision"] == "HALT" for k in ticks])
    if a.frame is not None:
        shown = [int(np.argmin(np.abs(times - a.frame)))]
    else:
        lo = -math.inf if a.start is None else a.start
        hi = math.inf if a.end is None else a.end
        shown = [i for i, t in enumerate(times) if lo <= t <= hi]
        if not shown:
            fail(f"no tick between {a.start} and {a.end} s (the recording spans {times[0]:g} to "
                 f"{times[-1]:g} s)")
    scenario = a.scenario or opts["scenario"]
    abstraction = a.abstraction or opts["abstraction"]
    for name, path in (("scenario", scenario), ("abstraction", abstraction)):
        if not os.path.exists(path):
            fail(f"{path}: the recording's {name} is not there from {os.getcwd()} (give "
                 f"--{name} PATH)")
    hrisk = import_hrisk()
    kw = {"seed": int(opts.get("seed", 1))}
    if "fast-share" in opts:
        kw["fast_share"] = float(opts["fast-share"])
    if "plan-duration" in opts:
        kw["plan_duration"] = float(opts["plan-duration"])
    try:
        cell = hrisk.load_cell(scenario, abstraction, **kw)
    except hrisk.Error as e:
        fail(str(e))
    theta = float(opts.get("threshold", cell.threshold))


    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 5.6), gridspec_kw={"width_ratios": [1, 1.35]})
    fig.subplots_adjust(left=0.06, right=0.97, top=0.86, bottom=0.2, wspace=0.22)
    # The view: the arm's reach around its base, within the workspace.
    arm0 = cell.arm(ticks[0]["decision"]["plan_time"])
    bxy = arm0["base"]
    reach = 2.6
    w = cell.workspace
    ax.set_xlim(max(w[0], bxy[0] - reach), min(w[1], bxy[0] + reach))
    ax.set_ylim(max(w[2], bxy[1] - reach), min(w[3], bxy[1] + reach))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    # The bound over time, HALT shaded.
    floor = 1e-6
    bx.plot(times, np.maximum(upper, floor), color="#1d3557", lw=1, label="union bound (upper)")
    bx.axhline(theta, color="k", ls="--", lw=1, label=f"θ = {theta:g}")
    bx.fill_between(times, floor, 1.5, where=halt, color="#e63946", alpha=0.18, step="mid",
                    label="HALT")
    bx.set_yscale("log")
    bx.set_ylim(floor, 1.5)
    # The animation's span, or for one picture the minute around it (or --start, --end).
    span = (times[shown[0]], times[shown[-1]])
    if a.frame is not None:
        span = (a.start if a.start is not None else times[shown[0]] - 30,
                a.end if a.end is not None else times[shown[0]] + 30)
    bx.set_xlim(span[0] - 1, span[1] + 1)
    bx.set_xlabel("time [s]")
    bx.set_ylabel(f"P(any person hit) upper bound (floor {floor:g})")
    bx.legend(loc="lower left", fontsize=8, framealpha=0.9)
    cursor = bx.axvline(times[shown[0]], color="#e76f51", lw=1.5)
    halted = 100 * halt.mean()
    bx.set_title(f"{len(times)} ticks of {times[-1] - times[0]:.0f} s: HALT {halted:.1f} % of "
                 "ticks", fontsize=10)

    link, = ax.plot([], [], color="#6c757d", lw=4, solid_capstyle="round", zorder=3)
    outline, = ax.plot([], [], color="#6c757d", lw=1, zorder=3)
    ax.plot([bxy[0]], [bxy[1]], "ks", markersize=7, zorder=4)
    norm = LogNorm(vmin=1e-4, vmax=1)
    cmap = plt.get_cmap("plasma")
    people = ax.scatter([], [], s=60, c=[], cmap=cmap, norm=norm, edgecolors="k", zorder=5)
    trails = []
    labels = []
    title = fig.suptitle("", fontsize=13)
    cb = fig.colorbar(people, ax=ax, shrink=0.8, pad=0.02)
    cb.set_label("the person's upper bound")
    fig.legend(handles=[
        Line2D([], [], color="#6c757d", lw=4, label="arm running (outline: inflated by the "
               "person's radius)"),
        Line2D([], [], color="#c1121f", lw=4, label="arm braking, held or resuming"),
        Line2D([], [], marker="o", color="w", markerfacecolor="#f0f921", markeredgecolor="k",
               label="person (colour: bound; grey: not predicted)"),
        Line2D([], [], color="#457b9d", lw=1, alpha=0.6, label=f"last {a.trail} ticks"),
    ], loc="lower left", ncol=4, fontsize=8, frameon=False)
    history = {}

    def draw(i):
        tick = ticks[i]
        d = tick["decision"]
        arm = cell.arm(min(max(d["plan_time"], 0.0), cell.plan_duration))
        (x0, y0), (x1, y1) = arm["base"], arm["tip"]
        link.set_data([x0, x1], [y0, y1])
        r = arm["inflation"]
        ang = math.atan2(y1 - y0, x1 - x0)
        ts = np.linspace(ang + math.pi / 2, ang + 3 * math.pi / 2, 16)
        te = np.linspace(ang - math.pi / 2, ang + math.pi / 2, 16)
        outline.set_data(np.concatenate([x0 + r * np.cos(ts), x1 + r * np.cos(te), [x0 + r * np.cos(ts[0])]]),
                         np.concatenate([y0 + r * np.sin(ts), y1 + r * np.sin(te), [y0 + r * np.sin(ts[0])]]))
        bounds = {t["id"]: t.get("probability") for t in d["tracks"]}
        pts, cols = [], []
        for pid, x, y in tick["samples"]:
            history.setdefault(pid, []).append((i, x, y))
            pts.append((x, y))
            b = bounds.get(pid)
            cols.append(max(b[1], 1e-4) if b else np.nan)
        people.set_offsets(np.array(pts) if pts else np.empty((0, 2)))
        people.set_array(np.array(cols))
        for t in trails + labels:
            t.remove()
        trails.clear()
        labels.clear()
        for pid, h in history.items():
            recent = [(x, y) for j, x, y in h if i - a.trail <= j <= i]
            if len(recent) > 1:
                trails.append(ax.plot(*zip(*recent), color="#457b9d", lw=1, alpha=0.6)[0])
        for (pid, x, y) in tick["samples"]:
            labels.append(ax.annotate(pid, (x, y), xytext=(5, 5), textcoords="offset points",
                                      fontsize=7))
        verdict = d["decision"]
        mode = tick["robot"]["mode"] if tick["robot"] else "running"
        title.set_text(f"t = {d['t']:.2f} s   {verdict} ({d['code']})   bound "
                       f"[{d['bound'][0]:.3g}, {d['bound'][1]:.3g}]   robot {mode}, plan time "
                       f"{d['plan_time']:.2f} s ({arm['phase']})")
        title.set_color("#c1121f" if verdict == "HALT" else "#2a9d8f")
        link.set_color("#c1121f" if mode != "running" else "#6c757d")
        cursor.set_xdata([d["t"], d["t"]])
        return [link, outline, people, cursor, title]

    if a.frame is not None:
        for j in range(max(0, shown[0] - a.trail), shown[0]):
            draw(j)
        draw(shown[0])
        try:
            fig.savefig(a.out, dpi=100)
        except (OSError, ValueError) as e:
            fail(f"{a.out}: cannot write the picture: {e}")
        return 0
    fps = a.fps or (1.0 / float(np.median(np.diff(times))) if len(times) > 1 else 3.0)
    anim = animation.FuncAnimation(fig, draw, frames=shown, blit=False)
    writer = (animation.FFMpegWriter(fps=fps, bitrate=1800) if ext == ".mp4"
              else animation.PillowWriter(fps=fps))
    try:
        anim.save(a.out, writer=writer, dpi=90)
    except (OSError, ValueError, RuntimeError) as e:
        fail(f"{a.out}: cannot write the animation: {e}")
    print(f"wrote {a.out} ({len(shown)} frames at {fps:g} fps)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
