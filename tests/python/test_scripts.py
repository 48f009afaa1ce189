"""scripts/plot_replay.py on a recording of hrisk simulate --record: a picture of one tick, an
animation, and the errors it names."""
import os
import shutil
import subprocess
import sys

import pytest

from conftest import EXAMPLES, SOURCE, run_hrisk

SCRIPT = SOURCE / "scripts" / "plot_replay.py"


def replay(*args):
    env = dict(os.environ)
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True,
                          text=True, env=env)


@pytest.fixture(scope="module")
def recording(tmp_path_factory, shoe_hra):
    """Three minutes of a working day at θ = 0.05 (0.5 s), with busy operators."""
    root = tmp_path_factory.mktemp("sim")
    run_hrisk("simulate", "--scenario", EXAMPLES / "shoe-cell.yaml", "--abstraction", shoe_hra,
              "--hours", "0.05", "--days", "1", "--thresholds", "0.05", "--seed", "5",
              "--arrivals-per-hour", "240", "--fast-share", "0.4", "--trajectories",
              EXAMPLES / "trajectories.csv", "--no-plot", "--out", root / "out", "--record",
              root / "rec")
    return root / "rec" / "hrisk@0.05"


def test_one_tick_as_a_picture(recording, tmp_path):
    r = replay(recording, "--frame", "26.4", "--out", tmp_path / "tick.png")
    assert r.returncode == 0, r.stderr
    png = (tmp_path / "tick.png").read_bytes()
    assert png[1:4] == b"PNG" and len(png) > 20000


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed")
def test_an_animation(recording, tmp_path):
    r = replay(recording, "--start", "25.5", "--end", "26.5", "--out", tmp_path / "replay.mp4")
    assert r.returncode == 0, r.stderr
    frames = int(r.stdout.split("(")[1].split()[0])
    assert r.stdout.startswith(f"wrote {tmp_path / 'replay.mp4'}") and frames == 3
    assert (tmp_path / "replay.mp4").stat().st_size > 5000


def test_what_it_cannot_draw_is_named(recording, tmp_path):
    r = replay(tmp_path, "--frame", "1", "--out", tmp_path / "x.png")
    assert r.returncode == 1 and "replay.txt: cannot read the recording's command" in r.stderr
    r = replay(recording, "--out", tmp_path / "x.png")
    assert r.returncode == 1 and "an animation is .mp4 or .gif" in r.stderr
    r = replay(recording, "--start", "1e6", "--out", tmp_path / "x.gif")
    assert r.returncode == 1 and "no tick between" in r.stderr
    r = replay(recording, "--frame", "1", "--scenario", tmp_path / "none.yaml",
               "--out", tmp_path / "x.png")
    assert r.returncode == 1 and "give --scenario PATH" in r.stderr
    broken = tmp_path / "broken"
    shutil.copytree(recording, broken)
    with open(broken / "decisions.jsonl", "a") as f:
        f.write("{not json\n")
    r = replay(broken, "--frame", "1", "--out", tmp_path / "x.png")
    assert r.returncode == 1 and "decisions.jsonl:" in r.stderr and "not a JSON line" in r.stderr
