"""hrisk.load_cell, Cell.decide, the monitor and the trace: the same decisions as the C++ rule
and the command line, fail-safe HALTs as data, and every error as an exception."""
import json
import subprocess
import threading
import time

import numpy as np
import pytest

import hrisk
from conftest import BINARY, EXAMPLES, run_hrisk

# The README's person: (0.6, 1.0) m walking at (0.5, 0.3) m/s, the robot at plan time 3 s.
README_PERSON = (0.6, 1.0, 0.5, 0.3)


def test_decide_gives_exactly_the_bounds_hrisk_predict_prints(shoe_cell, shoe_hra):
    d = shoe_cell.decide([README_PERSON], hrisk.RobotState(plan_time=3))
    cli = json.loads(run_hrisk("predict", "--scenario", EXAMPLES / "shoe-cell.yaml",
                               "--abstraction", shoe_hra, "--state", "0.6,1.0,0.5,0.3", "--time", "3", "--json").stdout)
    lower, upper = cli["probability"]
    assert d.halt == (cli["verdict"] == "HALT") and d.halt
    assert d.reason == "impact_bound" and not d.fail_safe
    (p,) = d.people
    assert p.prediction.bad == lower and p.prediction.upper == upper  # bit for bit
    assert p.lower == lower and p.upper == min(1.0, upper)
    # The union bound of one person is that person's, at most 1.
    assert d.lower == lower and d.upper == min(1.0, upper)
    assert p.prediction.decided_by == cli["decided_by"]
    assert p.prediction.steps_run == cli["steps_run"]
    assert d.message.startswith("person 0: impact probability may reach 0.05")


def test_people_as_tuples_arrays_and_persons_decide_alike(shoe_cell):
    far, near = (0.3, 2.8, 0.0, 0.0), (1.29, 2.21, 0.0, 0.0)
    by_tuples = shoe_cell.decide([far, near], 3.5)
    by_array = shoe_cell.decide(np.array([far, near]), hrisk.RobotState(3.5))
    by_array6 = shoe_cell.decide(np.array([far + (0, 0), near + (0, 0)]), 3.5)
    by_persons = shoe_cell.decide([hrisk.Person(far, id="a"), hrisk.Person(near, id="b")], 3.5)
    for d in (by_tuples, by_array, by_array6, by_persons):
        assert d.halt and d.reason == "impact_bound"
        assert [p.upper for p in d.people] == [p.upper for p in by_tuples.people]
        assert d.upper == by_tuples.upper and d.lower == by_tuples.lower
    assert [p.id for p in by_tuples.people] == ["0", "1"]
    assert [p.id for p in by_persons.people] == ["a", "b"]
    assert by_tuples.people[0].upper < 0.05 and not by_tuples.people[0].halt
    assert by_tuples.message.startswith("person 1: impact probability may reach 0.05")
    go = shoe_cell.decide([far], 0.0)
    assert not go.halt and go.reason == "clear" and go.message == "" and go.upper < 0.05
    assert not shoe_cell.decide([], 3.5).halt  # nobody seen


def test_what_cannot_be_judged_is_a_halt_with_its_reason(shoe_cell):
    outside = shoe_cell.decide([(50, 50, 0, 0)], 1)
    assert outside.halt and outside.reason == "outside_workspace" and outside.fail_safe
    assert outside.message == "person 0: outside the workspace at (50, 50)"
    jump = shoe_cell.decide([(1, 1, 20, 0)], 1)
    assert jump.halt and jump.reason == "cannot_predict" and jump.upper == 1
    assert "beyond the abstraction's range" in jump.message
    assert jump.people[0].prediction.status == "outside the velocity range"
    nan = shoe_cell.decide([(1, 1, float("nan"), 0)], 1)
    assert nan.halt and "not a finite number" in nan.message
    late = shoe_cell.decide([(0.3, 2.8, 0, 0)], 1e9)
    assert late.halt and "outside the plan" in late.message
    problem = shoe_cell.decide([hrisk.Person((0.3, 2.8, 0, 0), id="7", problem="two samples")], 1)
    assert problem.halt and problem.reason == "bad_track" and "two samples" in problem.message
    first = shoe_cell.decide([hrisk.Person((1.29, 2.21, 0, 0), samples=1)], 3.5)
    assert first.halt and first.reason == "unknown_velocity"


def test_the_robots_state_decides(shoe_cell):
    near = [hrisk.Person((1.29, 2.21, 0, 0), id="7")]
    assert shoe_cell.decide(near, hrisk.RobotState(3.5)).halt
    held = shoe_cell.decide(near, hrisk.RobotState(3.5, mode="held"))
    assert not held.halt and held.reason == "held" and held.upper == 0
    assert hrisk.RobotState(3.5, mode="held").rate == 0
    moving = shoe_cell.decide(near, hrisk.RobotState(3.5, mode="held", joint_speeds=(0.5, 0)))
    assert moving.halt and moving.reason == "robot_state"
    # A committed trajectory that does not cover what a prediction reads (0.93 s).
    short = hrisk.Trajectory(0.01, [(3.1416, 1.2), (3.1416, 1.2)])
    assert short.duration == pytest.approx(0.01)
    d = shoe_cell.decide(near, hrisk.RobotState(trajectory=short))
    assert d.halt and d.reason == "robot_state"
    assert repr(hrisk.RobotState(2.0, mode="braking", rate=0.5)) == \
        "hrisk.RobotState(plan_time=2, mode='braking', rate=0.5)"


def test_bad_arguments_are_python_errors(shoe_cell):
    with pytest.raises(ValueError, match="got 3 numbers"):
        shoe_cell.decide([(1, 2, 3)], 1)
    with pytest.raises(ValueError, match="N x 4"):
        shoe_cell.decide(np.zeros((2, 5)), 1)
    with pytest.raises(ValueError, match="N x 4"):
        shoe_cell.decide(np.zeros(4), 1)
    with pytest.raises(TypeError, match="RobotState"):
        shoe_cell.decide([(1, 1, 0, 0)], "now")
    with pytest.raises(ValueError, match="mode: expected"):
        hrisk.RobotState(1, mode="flying")
    with pytest.raises(ValueError, match="outside the plan"):
        shoe_cell.arm(-1)
    with pytest.raises(ValueError, match="trajectory"):
        shoe_cell.trace(README_PERSON, hrisk.RobotState(trajectory=hrisk.Trajectory(0.1, [(0, 1)] * 20)))


def test_cells_that_cannot_be_loaded(tmp_path, shoe_hra):
    with pytest.raises(hrisk.LoadError) as e:
        hrisk.load_cell(tmp_path / "none.yaml", EXAMPLES / "motion-model-0.33.json")
    assert str(tmp_path / "none.yaml") in str(e.value)
    bad = tmp_path / "bad.yaml"
    bad.write_text((EXAMPLES / "shoe-cell.yaml").read_text().replace("dt: 0.33", "dt: -1", 1))
    with pytest.raises(hrisk.LoadError) as e:
        hrisk.load_cell(bad, shoe_hra)
    d = e.value.diagnostics[0]
    assert d.file == str(bad) and d.line > 0, str(e.value)
    assert str(e.value).startswith(f"{bad}:{d.line}:")
    coarse = tmp_path / "coarse.hra"
    hrisk.abstract(EXAMPLES / "motion-model-0.33.json", dx=0.1, dt=0.33).save(coarse)
    with pytest.raises(hrisk.LoadError, match="rebuild it with hrisk abstract --dx 0.05 --dt 0.33"):
        hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", coarse)
    with pytest.raises(hrisk.LoadError, match="cannot reach a fast share of 1.5"):
        hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, fast_share=1.5)
    with pytest.raises(hrisk.LoadError, match="missing.json"):
        hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, calibration=tmp_path / "missing.json")


def test_the_monitor_replays_like_hrisk_monitor(shoe_cell, shoe_hra):
    lines = ["0,1,0.3,2.8", "0.33,1,0.3,2.8", "0.66,1,0.3,2.8", "0.99,1,1.2,2.2",
             '{"t": 1.32, "id": 1, "x": 1.25, "y": 2.2}']
    m = shoe_cell.monitor(tick_timeout=-1)
    out = []
    for line in lines:
        out += m.feed(line, now=0.0)
    last = m.finish()
    out.append(last)
    assert m.finish() is None

    def without_latency(j):
        j = json.loads(j)
        j.pop("latency_ms", None)
        for t in j["tracks"]:
            t.pop("latency_ms", None)
        return j

    r = subprocess.run([BINARY, "monitor", "--scenario", str(EXAMPLES / "shoe-cell.yaml"),
                        "--abstraction", str(shoe_hra),
                        "--tick-timeout", "-1"], input="\n".join(lines) + "\n",
                       capture_output=True, text=True)
    expected = [without_latency(x) for x in r.stdout.splitlines()]
    assert [without_latency(d.json()) for d in out] == expected
    assert [d.halt for d in out] == [e["decision"] == "HALT" for e in expected]
    # A first sighting is judged by its reach, without a prediction.
    assert out[0].reason == "clear" and out[0].tracks[0].latency_ms is None
    assert out[2].tracks[0].probability is not None and out[2].plan_time == pytest.approx(0.66)


def test_the_monitor_halts_on_bad_input_and_silence(shoe_cell):
    m = shoe_cell.monitor()
    (d,) = m.feed("not a line", now=0.0)
    assert d.halt and d.reason == "bad_input" and "line 1" in d.message
    m.feed("0,1,0.3,2.8", now=0.0)
    m.feed('{"t": 0, "end": true}', now=0.0)
    assert m.next_deadline > 0
    (w,) = m.poll(now=10.0)
    assert w.halt and w.reason == "watchdog"
    r = m.refuse("read error")
    assert r.halt and r.message == "read error"
    assert shoe_cell.watchdog(2.0).reason == "watchdog"
    assert hrisk.Monitor.clock() > 0


def test_the_trace_adds_up_to_the_prediction(shoe_cell):
    t = shoe_cell.trace(README_PERSON, 3.0)
    steps = shoe_cell.steps
    assert len(t["robot_cells"]) == steps + 1 and t["poses"].shape == (steps + 1, 2)
    assert t["mass"][t["step"] == 0].sum() == pytest.approx(1.0)
    assert t["bad"].sum() == pytest.approx(t["prediction"].bad, abs=1e-12)
    d = shoe_cell.decide([README_PERSON], 3.0)
    assert t["prediction"].bad >= d.lower - 1e-12  # to the horizon, not stopped early
    arm = shoe_cell.arm(3.0)
    assert arm["base"] == (2.0, 1.5) and arm["rho"] == pytest.approx(1.2)
    assert t["poses"][0][0] == pytest.approx(arm["theta"])


def test_long_calls_release_the_gil():
    """An abstraction's build runs in C++ without the GIL: Python threads run meanwhile."""
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.monotonic()
    hrisk.abstract(EXAMPLES / "motion-model-0.33.json", dx=0.1, dt=0.33, threads=1)
    elapsed = time.monotonic() - start
    done.set()
    counter.join()
    # With the GIL held the counter would not advance during the call.
    assert elapsed > 0.05 and ticks >= 10, (ticks, elapsed)
