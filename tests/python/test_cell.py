"""hrisk.load_cell, Cell.decide, the monitor and the trace: the same decisions as the C++ rule
and the command line, fail-safe HALTs as data, and every error as an exception."""
import json
import math
import re
import subprocess
import sys
import threading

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
    with pytest.raises(hrisk.LoadError, match="cannot reach a fast share of 1"):
        hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, fast_share=1.0)
    with pytest.raises(hrisk.LoadError, match="missing.json"):
        hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, calibration=tmp_path / "missing.json")


def test_the_monitor_replays_like_hrisk_monitor(shoe_cell, shoe_hra):
    lines = ["0,1,0.3,2.8", "0.33,1,0.3,2.8", "0.66,1,0.3,2.8", "0.99,1,1.2,2.2",
             '{"t": 1.32, "id": 1, "x": 1.25, "y": 2.2}']
    # Off the wall clock: no tick timer, no deadline, no watchdog (as the command line below).
    m = shoe_cell.monitor(tick_timeout=-1, deadline_ms=1e6, max_age=1e6)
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
                        "--tick-timeout", "-1", "--deadline-ms", "1000000", "--max-age", "1000000"],
                       input="\n".join(lines) + "\n", capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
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
    # To the horizon, not stopped early: hrisk predict --no-early-exit's numbers.
    cli = json.loads(run_hrisk("predict", "--scenario", EXAMPLES / "shoe-cell.yaml",
                               "--abstraction", shoe_cell.abstraction, "--state", "0.6,1.0,0.5,0.3",
                               "--time", "3", "--json", "--no-early-exit").stdout)
    p = t["prediction"]
    assert p.status == "ok" and not p.stopped_early and p.steps_run == cli["steps_run"]
    assert p.bad == pytest.approx(cli["bad"], rel=0, abs=1e-12)
    assert p.upper == pytest.approx(cli["probability"][1], rel=0, abs=1e-12)
    assert t["step"].dtype == np.int64 and t["mass"].dtype == np.float64
    assert all(c.dtype == np.int64 and c.ndim == 2 and c.shape[1] == 2 for c in t["robot_cells"])
    arm = shoe_cell.arm(3.0)
    assert arm["base"] == (2.0, 1.5) and arm["rho"] == pytest.approx(1.2)
    assert t["poses"][0][0] == pytest.approx(arm["theta"])


TRACE_KEYS = {"step", "i", "j", "mass", "bad", "robot_cells", "poses", "dx", "prediction"}


def test_a_state_the_predictor_cannot_represent_traces_empty(shoe_cell):
    t = shoe_cell.trace((1, 1, 20, 0), 1)  # beyond the abstraction's velocity range
    assert set(t) == TRACE_KEYS and t["prediction"].status == "outside the velocity range"
    for key in ("step", "i", "j"):
        assert t[key].dtype == np.int64 and t[key].shape == (0,), key
    for key in ("mass", "bad"):
        assert t[key].dtype == np.float64 and t[key].shape == (0,), key
    assert t["poses"].dtype == np.float64 and t["poses"].shape == (0, 2)
    assert all(c.shape[1:] == (2,) for c in t["robot_cells"])


def test_the_trace_refuses_what_hrisk_predict_refuses(shoe_cell):
    with pytest.raises(ValueError, match=r"outside the workspace \[-3, 7\] x \[-3.5, 6.5\]"):
        shoe_cell.trace((50, 50, 0, 0), 1)
    with pytest.raises(ValueError, match="finite"):
        shoe_cell.trace((1, 1, float("nan"), 0), 1)
    with pytest.raises(ValueError, match="robot: plan time 1000000000 s outside the plan"):
        shoe_cell.trace((1, 1, 0, 0), 1e9)
    with pytest.raises(ValueError, match=r"robot: the robot's rate 2 is outside \[0, 1\]"):
        shoe_cell.trace((1, 1, 0, 0), hrisk.RobotState(1, rate=2))
    with pytest.raises(ValueError, match="robot: the robot's plan time or rate is not a finite"):
        shoe_cell.trace((1, 1, 0, 0), float("inf"))
    with pytest.raises(ValueError, match="robot: a held robot is at rest"):
        shoe_cell.trace((1, 1, 0, 0), hrisk.RobotState(1, mode="held", rate=1))
    with pytest.raises(TypeError, match="robot"):
        shoe_cell.trace((1, 1, 0, 0), True)
    with pytest.raises(TypeError):
        shoe_cell.trace((1, 1, 0, 0))  # the robot is required


def test_the_robot_is_required_and_a_real_number(shoe_cell):
    people = [(0.3, 2.8, 0, 0)]
    with pytest.raises(TypeError):
        shoe_cell.decide(people)
    for bad in (True, False, np.bool_(True), None, 1j, "3", [3.0]):
        with pytest.raises(TypeError, match="robot: expected a hrisk.RobotState or a plan time"):
            shoe_cell.decide(people, bad)
    with pytest.raises(TypeError, match="plan_time: expected a real number, got bool"):
        hrisk.RobotState(True)
    by_float = shoe_cell.decide(people, 3.0)
    for t in (3, np.int64(3), np.float64(3), np.float32(3), np.int8(3)):
        d = shoe_cell.decide(people, t)
        assert (d.halt, d.upper, d.lower) == (by_float.halt, by_float.upper, by_float.lower), t
    assert hrisk.RobotState(np.float32(0.1)).plan_time == float(np.float32(0.1))


def test_people_of_the_wrong_type_are_type_errors(shoe_cell):
    for bad in ("0.3,2.8,0,0", b"abcd", {"a": (0.3, 2.8, 0, 0)}, 42, None):
        with pytest.raises(TypeError, match="people: expected a sequence"):
            shoe_cell.decide(bad, 1)
    with pytest.raises(TypeError, match=r"people\[0\]\[1\]: expected a real number, got str"):
        shoe_cell.decide([(0.3, "2.8", 0, 0)], 1)
    with pytest.raises(TypeError, match=r"people\[1\]: expected \(x, y, vx, vy"):
        shoe_cell.decide([(0.3, 2.8, 0, 0), "abcd"], 1)
    with pytest.raises(TypeError, match=r"people\[0\]\[0\]: expected a real number, got bool"):
        shoe_cell.decide([(True, 2.8, 0, 0)], 1)
    with pytest.raises(TypeError, match=r"people\[0\]\[2\]: expected a real number, got complex"):
        shoe_cell.decide([(0.3, 2.8, 1j, 0)], 1)
    for dtype in (complex, bool, "U4", object):
        with pytest.raises(TypeError, match="people: expected an array of real numbers"):
            shoe_cell.decide(np.zeros((1, 4), dtype=dtype), 1)
    if np.dtype(np.longdouble).itemsize > 8:  # it would round to float64
        with pytest.raises(TypeError, match="people: expected an array of real numbers .* got "
                                            "dtype float(96|128)"):
            shoe_cell.decide(np.zeros((1, 4), dtype=np.longdouble), 1)
    with pytest.raises(TypeError, match=r"people\[0\]: expected an array of real numbers"):
        shoe_cell.decide([np.zeros(4, dtype=complex)], 1)
    with pytest.raises(ValueError, match=r"people\[0\]: expected a 1-D array, got 2 dimensions"):
        shoe_cell.decide([np.zeros((2, 2))], 1)
    with pytest.raises(TypeError, match="state"):
        hrisk.Person("abcd")
    with pytest.raises(TypeError, match="person"):
        shoe_cell.trace({"x": 1}, 1)


def test_integer_and_float32_people_decide_as_their_float64_values(shoe_cell):
    near = (1.29, 2.21, 0.1, -0.2)
    exact = shoe_cell.decide(np.array([near], dtype=np.float32).astype(np.float64), 3.5)
    f32 = shoe_cell.decide(np.array([near], dtype=np.float32), 3.5)
    assert (f32.upper, f32.lower, f32.halt) == (exact.upper, exact.lower, exact.halt)
    as_tuple = shoe_cell.decide([tuple(np.array(near, dtype=np.float32))], 3.5)
    assert (as_tuple.upper, as_tuple.lower) == (exact.upper, exact.lower)
    ints = shoe_cell.decide(np.array([(1, 2, 0, 0)], dtype=np.int32), 3.5)
    floats = shoe_cell.decide([(1.0, 2.0, 0.0, 0.0)], 3.5)
    assert (ints.upper, ints.lower) == (floats.upper, floats.lower)
    row = shoe_cell.decide([np.array(near)], 3.5)
    assert row.upper == shoe_cell.decide([near], 3.5).upper


MONITOR_RANGES = {
    # hrisk monitor's --threshold, --max-age, ... ranges (cli/cmd_monitor.cpp).
    "threshold": (0, 1), "max_age": (0, 1e6), "deadline_ms": (0, 1e6),
    "tick_timeout": (-1, 1e6), "tracker_sigma": (0, 1), "forget_after": (0, 1e6),
    "forget_inside": (0, 1e6), "border": (0, 1e3),
}


@pytest.mark.parametrize("name", sorted(MONITOR_RANGES))
def test_the_monitor_refuses_what_hrisk_monitor_refuses(shoe_cell, name):
    lo, hi = MONITOR_RANGES[name]
    for bad in (lo - 0.5, hi * 2 + 1, math.inf, -math.inf, math.nan):
        with pytest.raises(ValueError, match="^" + re.escape(
                f"{name}: expected a finite number in [{lo:g}, {hi:g}], got")):
            shoe_cell.monitor(**{name: bad})
        # The command line refuses the same value (before it reads any input).
        flag = "--" + name.replace("_", "-")
        r = subprocess.run([BINARY, "monitor", "--scenario", str(EXAMPLES / "shoe-cell.yaml"),
                            "--abstraction", shoe_cell.abstraction, flag, repr(bad)],
                           input="", capture_output=True, text=True)
        assert r.returncode != 0 and flag in r.stderr and r.stdout == "", (flag, bad, r.stderr)
    for good in (lo, hi):
        shoe_cell.monitor(**{name: good})


@pytest.fixture(scope="module")
def calibration(shoe_hra, tmp_path_factory):
    """A calibration table of the shoe abstraction for an ideal tracker (0.8 s of simulation)."""
    out = tmp_path_factory.mktemp("calibration")
    run_hrisk("simulate", "--scenario", EXAMPLES / "shoe-cell.yaml", "--abstraction", shoe_hra,
              "--hours", "0.05", "--days", "1", "--thresholds", "0.05", "--seed", "3",
              "--arrivals-per-hour", "120", "--model", EXAMPLES / "motion-model.json",
              "--no-plot", "--threads", "1", "--out", out / "sim",
              "--write-calibration", out / "cal.json")
    return out / "cal.json"


def test_the_monitor_checks_the_calibration_s_tracker_noise(shoe_hra, calibration):
    cell = hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, calibration=calibration)
    cell.monitor(tracker_sigma=0)
    with pytest.raises(hrisk.LoadError, match="made for a tracker noise of 0 m and this run "
                                              "assumes 0.05 m"):
        cell.monitor(tracker_sigma=0.05)
    r = subprocess.run([BINARY, "monitor", "--scenario", str(EXAMPLES / "shoe-cell.yaml"),
                        "--abstraction", str(shoe_hra), "--calibration", str(calibration),
                        "--tracker-sigma", "0.05"], input="", capture_output=True, text=True)
    assert r.returncode == 1 and "made for a tracker noise of 0 m" in r.stderr


def test_load_cell_refuses_what_hrisk_monitor_refuses(shoe_hra):
    for bad in (math.nan, -1, 0, 0.5, math.inf, 2e9):
        with pytest.raises(ValueError, match=r"^plan_duration: expected a finite number in \[1, 1e\+09\]"):
            hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, plan_duration=bad)
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match=r"^fast_share: expected a finite number in \[0, 1\]"):
            hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, fast_share=bad)
    with pytest.raises(ValueError, match="memory_limit"):
        hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, memory_limit=math.nan)
    with pytest.raises(ValueError, match="threads"):
        hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra, threads=5000)


def test_long_calls_release_the_gil():
    """An abstraction's build runs in C++ without the GIL: a Python thread runs meanwhile.

    With no forced switches (a switch interval far longer than the test), the main thread only
    gives up the GIL when it blocks or a call releases it: the counter can advance between the
    two reads below only while the build runs without the GIL."""
    count = 0
    started, done = threading.Event(), threading.Event()

    def counter():
        nonlocal count
        started.set()
        while not done.is_set():
            count += 1
            done.wait(1e-5)  # blocks without the GIL: the main thread takes it when it wants

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    thread = threading.Thread(target=counter)
    try:
        thread.start()
        started.wait()
        before = count
        # 5 cm on one thread: about a second of work on any machine.
        hrisk.abstract(EXAMPLES / "motion-model-0.33.json", dx=0.05, dt=0.33, threads=1)
        after = count
    finally:
        done.set()
        thread.join()
        sys.setswitchinterval(interval)
    assert after > before, (before, after)


def test_decide_from_two_threads_gives_the_serial_results(shoe_cell):
    cases = [([(0.3, 2.8, 0, 0), (1.29, 2.21, 0, 0)], 3.5), ([README_PERSON], 3.0),
             ([(1.0, 1.0, 0.2, -0.1)], 2.0), ([(2.5, 3.0, -0.4, 0.0)], 10.0)] * 5

    def key(d):
        return (d.halt, d.reason, d.lower, d.upper,
                [(p.id, p.halt, p.lower, p.upper) for p in d.people])

    serial = [key(shoe_cell.decide(people, t)) for people, t in cases]
    results = [None, None]
    barrier = threading.Barrier(2)

    def run(k):
        barrier.wait()
        results[k] = [key(shoe_cell.decide(people, t)) for people, t in cases]

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == serial and results[1] == serial
