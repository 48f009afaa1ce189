"""hrisk.fit and hrisk.abstract: the same motion model and abstraction as hrisk fit and hrisk
abstract, and their errors."""
import json
import math
import re

import pytest

import hrisk
from conftest import EXAMPLES, run_hrisk

TRAJECTORIES = EXAMPLES / "trajectories.csv"


def without_generator(text):
    j = json.loads(text)
    j.pop("generator", None)
    return j


def test_fit_gives_hrisk_fit_s_model(tmp_path):
    m = hrisk.fit([TRAJECTORIES])
    assert m.dt == pytest.approx(0.4) and m.num_pdfs >= 1 and m.transitions > 1000
    run_hrisk("fit", TRAJECTORIES, "--out", tmp_path / "cli.json")
    assert without_generator(m.json()) == \
        without_generator((tmp_path / "cli.json").read_text())
    m.save(tmp_path / "py.json")
    again = hrisk.load_motion_model(tmp_path / "py.json")
    assert again.json() == m.json()
    # Resampled, as the shoe cell's model is.
    r = hrisk.fit(str(TRAJECTORIES), resample=0.8)
    assert r.dt == pytest.approx(0.8)


def test_abstract_gives_hrisk_abstract_s_file(tmp_path):
    model = EXAMPLES / "motion-model-0.33.json"
    a = hrisk.abstract(model, dx=0.1, dt=0.33)
    assert (a.dx, a.dt) == (0.1, 0.33) and a.velocity_radius > 0
    a.save(tmp_path / "py.hra")
    run_hrisk("abstract", model, "--dx", "0.1", "--dt", "0.33", "--out", tmp_path / "cli.hra")
    assert (tmp_path / "py.hra").read_bytes() == (tmp_path / "cli.hra").read_bytes()
    assert hrisk.load_abstraction(tmp_path / "py.hra").motion_model_checksum == \
        a.motion_model_checksum
    # From a MotionModel object: the same kernels.
    b = hrisk.abstract(hrisk.load_motion_model(model), dx=0.1, dt=0.33)
    b.save(tmp_path / "obj.hra")
    assert (tmp_path / "obj.hra").read_bytes() == (tmp_path / "py.hra").read_bytes()


def test_fit_errors(tmp_path):
    with pytest.raises(ValueError, match="no file"):
        hrisk.fit([])
    with pytest.raises(ValueError, match="format"):
        hrisk.fit([TRAJECTORIES], format="xml")
    with pytest.raises(ValueError, match="resample"):
        hrisk.fit([TRAJECTORIES], resample=0)
    with pytest.raises(ValueError, match="holdout"):
        hrisk.fit([TRAJECTORIES], holdout=1)
    with pytest.raises(ValueError, match="support"):
        hrisk.fit([TRAJECTORIES], support=(1, -1))
    bad = tmp_path / "bad.csv"
    bad.write_text("t,id,x,y\n0,1,0,0\n0.4,1,nan,0\n")
    with pytest.raises(hrisk.LoadError) as e:
        hrisk.fit([bad])
    assert str(e.value) == f"{bad}:3: error: field 3 (x) is not finite: 'nan'"
    assert e.value.diagnostics[0].line == 3 and e.value.diagnostics[0].file == str(bad)
    short = tmp_path / "short.csv"
    short.write_text("t,id,x,y\n0,1,0,0\n0.4,1,0.1,0\n0.8,1,0.2,0\n")
    with pytest.raises(hrisk.Error, match="no transitions: every track has fewer than 4"):
        hrisk.fit([short])
    with pytest.raises(hrisk.Error, match="the limit is 10 \\(max_bins\\)"):
        hrisk.fit([TRAJECTORIES], max_bins=10)
    with pytest.raises(hrisk.Error, match="no transition has its acceleration inside the support"):
        hrisk.fit([TRAJECTORIES], support=(50, 51))
    (tmp_path / "file").write_text("")
    with pytest.raises(hrisk.Error, match="cannot"):
        hrisk.fit([TRAJECTORIES]).save(tmp_path / "file" / "m.json")


def test_model_and_abstraction_errors(tmp_path):
    bad = tmp_path / "m.json"
    bad.write_text('{"format": "hrisk-motion-model"')
    with pytest.raises(hrisk.LoadError) as e:
        hrisk.load_motion_model(bad)
    assert str(e.value).startswith(str(bad)) and e.value.diagnostics[0].file == str(bad)
    with pytest.raises(hrisk.LoadError):
        hrisk.abstract(tmp_path / "none.json")
    with pytest.raises(ValueError, match="pdf"):
        hrisk.abstract(EXAMPLES / "motion-model-0.33.json", pdf="laplace")
    with pytest.raises(hrisk.Error, match="but 1 KiB are allowed"):
        hrisk.abstract(EXAMPLES / "motion-model-0.33.json", memory_limit=1024)
    garbage = tmp_path / "x.hra"
    garbage.write_bytes(b"not an abstraction")
    with pytest.raises(hrisk.LoadError) as e:
        hrisk.load_abstraction(garbage)
    assert str(e.value).startswith(f"{garbage}: error:")
    a = hrisk.abstract(EXAMPLES / "motion-model-0.33.json", dx=0.2, dt=0.33)
    (tmp_path / "file").write_text("")
    with pytest.raises(hrisk.Error, match="cannot"):
        a.save(tmp_path / "file" / "a.hra")


def refused(function, name, value, message):
    with pytest.raises(ValueError, match="^" + re.escape(f"{name}: expected {message}, got")):
        function(**{name: value})


def test_fit_refuses_what_hrisk_fit_refuses():
    # hrisk fit's ranges (cli/cmd_fit.cpp), checked before any file is read.
    def fit(**kw):
        return hrisk.fit([TRAJECTORIES], **kw)
    for value in (-1, 101, math.nan, math.inf):
        refused(fit, "standing_speed", value, "a finite number in [0, 100]")
    for name in ("histogram_width", "min_width"):
        for value in (-1, 1e-9, 1001, math.nan, math.inf):
            refused(fit, name, value, "0 or a finite number in [1e-06, 1000]")
    for name in ("dt", "resample"):
        for value in (0, -1, 1e-4, 3601, math.nan):
            refused(fit, name, value, "a finite number in [0.001, 3600]")
    for value in (-0.1, 1, math.nan):
        refused(fit, "holdout", value, "a finite number in [0, 1)")
    for value in (0.5, math.nan, math.inf):
        refused(fit, "max_bins", value, "a finite number in [1, 1e+09]")
    refused(fit, "support", (-2000, 1), "a finite number in [-1000, 1000]")
    refused(fit, "support", (-1, math.nan), "a finite number in [-1000, 1000]")
    with pytest.raises(ValueError, match="min_samples"):
        fit(min_samples=0)
    # The command line refuses the same.
    for flag, value in (("--standing-speed", "-1"), ("--hist-width", "nan"), ("--min-width", "nan")):
        r = run_hrisk("fit", TRAJECTORIES, flag, value, "--out", "/nonexistent/m.json", check=False)
        assert r.returncode != 0 and flag in r.stderr, (flag, r.stderr)


def test_abstract_refuses_what_hrisk_abstract_refuses():
    model = EXAMPLES / "motion-model-0.33.json"

    def abstract(**kw):
        return hrisk.abstract(model, **kw)
    for value in (-1, math.nan, 1, math.inf):
        refused(abstract, "cut", value, "a finite number in [0, 1)")
    for value in (1e-6, -1, 1001, math.nan):
        refused(abstract, "max_accel", value, "0 or a finite number in [0.001, 1000]")
    for value in (-1, 101, math.nan):
        refused(abstract, "max_speed", value, "a finite number in [0, 100]")
    for value in (-1, math.nan, math.inf):
        refused(abstract, "memory_limit", value, "a finite number in [0, 1e+18]")
    for name in ("dv_factor", "da_factor"):
        for value in (0, 65):
            refused(abstract, name, value, "an integer in [1, 64]")
    refused(abstract, "threads", 5000, "an integer in [0, 1024] (0: all cores)")
    for flag, value in (("--cut", "-1"), ("--cut", "nan"), ("--max-accel", "1e-6")):
        r = run_hrisk("abstract", model, flag, value, "--out", "/nonexistent/a.hra", check=False)
        assert r.returncode != 0 and flag in r.stderr, (flag, r.stderr)
