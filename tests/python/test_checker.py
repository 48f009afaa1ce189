"""hrisk.load_model and hrisk.check: the die's answers, NumPy values without a copy, and every
error as a hrisk.Error subclass carrying the library's located message."""
import json
import math

import numpy as np
import pytest

import hrisk
from conftest import EXAMPLES, run_hrisk


def test_the_die_throws_a_six_with_probability_one_sixth(die):
    r = hrisk.check(die, 'P=? [ F "six" ]')
    assert isinstance(r, hrisk.Result)
    assert r.value == pytest.approx(1 / 6, abs=1e-15)
    assert isinstance(r.values, np.ndarray)
    assert r.values.shape == (13,) and r.values.dtype == np.float64
    # A view of the result's own vector: no copy, read-only.
    assert not r.values.flags.owndata and not r.values.flags.writeable
    with pytest.raises(ValueError):
        r.values[0] = 1
    assert r.values[0] == r.value
    # Knuth & Yao: from s = 2 a six is 1/3 away, from s = 6 2/3; the six itself is 1.
    assert r.values[2] == pytest.approx(1 / 3) and r.values[6] == pytest.approx(2 / 3)
    assert np.all(r.values[die.label("six")] == 1)
    assert r.error_bound is not None and r.error_bound <= 1e-10
    assert r.method and r.property == 'P=? [ F "six" ]'


def test_a_property_file_gives_the_cli_s_results(die):
    results = hrisk.check(die, EXAMPLES / "die.pctl")
    cli = json.loads(run_hrisk("check", EXAMPLES / "die.tra", "--props", EXAMPLES / "die.pctl",
                               "--json").stdout)
    assert len(results) == len(cli["results"]) == 7
    for r, c in zip(results, cli["results"]):
        assert r.property == c["property"]
        assert r.value == c["value"], r.property
        assert r.method == c["method"] and r.error_bound == c.get("error_bound")
    assert results[4].name == "at_least_one_eighth"
    assert results[4].value is True and results[4].boolean
    assert results[4].probability == pytest.approx(0.125)
    assert results[6].value == 3.5 and results[6].values.size == 0  # a filter
    # A str naming the file, and check_all, are the same.
    assert [r.value for r in hrisk.check(die, str(EXAMPLES / "die.pctl"))] == \
        [r.value for r in results]
    assert len(hrisk.check_all(die, 'P=? [ F "six" ]')) == 1


def test_parsed_properties_and_constants(die):
    props = hrisk.parse_properties(die, 'const int k; P=? [ F<=k "six" ]', constants="k=3")
    assert [p.text for p in props] == ['P=? [ F<=k "six" ]']
    rs = hrisk.check(die, props)
    assert isinstance(rs, list) and rs[0].value == pytest.approx(0.125)
    assert hrisk.check(die, props[0]).value == pytest.approx(0.125)


def test_the_model(die, tmp_path):
    assert (die.num_states, die.num_transitions) == (13, 20)
    assert die.initial_states == [0]
    assert "six" in die.labels and "done" in die.labels
    six = die.label("six")
    assert six.dtype == np.bool_ and six.sum() == 1
    with pytest.raises(KeyError, match="did you mean 'six'"):
        die.label("sxi")
    assert set(die.variables) == {"s", "d"}
    assert die.variables["d"].max() == 6 and die.variables["d"].shape == (13,)
    die.export(tmp_path / "copy")
    again = hrisk.load_model(tmp_path / "copy.tra")
    assert (again.num_states, again.num_transitions) == (13, 20)
    assert hrisk.check(again, 'P=? [ F "six" ]').value == pytest.approx(1 / 6, abs=1e-15)
    (tmp_path / "file").write_text("")
    with pytest.raises(hrisk.Error, match="cannot create directory .*: Not a directory"):
        die.export(tmp_path / "file" / "x")


def test_errors_are_hrisk_errors_with_located_diagnostics(die, tmp_path):
    assert issubclass(hrisk.LoadError, hrisk.Error) and issubclass(hrisk.Error, Exception)
    assert issubclass(hrisk.PropertyError, hrisk.Error)
    assert issubclass(hrisk.CheckError, hrisk.Error)
    with pytest.raises(hrisk.PropertyError) as e:
        hrisk.check(die, 'P=? [ F "sxi" ]')
    assert str(e.value) == ('<properties>:1:9: error: unknown label "sxi"; did you mean "six"?\n'
                            '  P=? [ F "sxi" ]\n'
                            '          ^~~~~')
    d = e.value.diagnostics[0]
    assert (d.file, d.line, d.column, d.severity) == ("<properties>", 1, 9, "error")
    assert d.source_line == 'P=? [ F "sxi" ]'
    assert e.value.errors == [str(e.value)]
    # In a file: the file's name and the line.
    f = tmp_path / "bad.pctl"
    f.write_text('P=? [ F "six" ]\nP=? [ F "six" \n')
    with pytest.raises(hrisk.PropertyError) as e:
        hrisk.check(die, f)
    assert e.value.diagnostics[0].file == str(f)
    assert e.value.diagnostics[0].line == 2
    assert str(e.value).startswith(f"{f}:2:")
    with pytest.raises(hrisk.PropertyError, match="--const"):
        hrisk.parse_properties(die, 'const int k; P=? [ F<=k "six" ]', constants="q=3")
    with pytest.raises(hrisk.PropertyError, match="no property"):
        hrisk.check(die, "// nothing here\n")
    with pytest.raises(hrisk.LoadError, match="cannot read the property file"):
        hrisk.check(die, tmp_path / "missing.pctl")


def test_a_property_that_cannot_be_checked_is_a_located_check_error(die):
    text = 'P=? [ F "six" ];\nfilter(avg, P=? [ F "six" ], "six" & !"six")'
    with pytest.raises(hrisk.CheckError) as e:
        hrisk.check(die, text)
    assert str(e.value).startswith(
        '<properties>:2:1: error: cannot check filter(avg, P=? [ F "six" ], "six" & !"six"): '
        "the filter's state formula holds in no state")
    assert e.value.diagnostics[0].line == 2 and e.value.diagnostics[0].column == 1
    props = hrisk.parse_properties(die, text)
    with pytest.raises(hrisk.CheckError, match="holds in no state"):
        hrisk.check(die, props)


def test_bad_arguments(die):
    with pytest.raises(TypeError):
        hrisk.check(die, 42)
    with pytest.raises(TypeError, match="hrisk.Property"):
        hrisk.check(die, ["P=? [ F \"six\" ]"])
    with pytest.raises(ValueError, match="method"):
        hrisk.check(die, 'P=? [ F "six" ]', method="lu")
    with pytest.raises(ValueError, match="epsilon"):
        hrisk.check(die, 'P=? [ F "six" ]', epsilon=0)
    r = hrisk.check(die, 'P=? [ F "six" ]', method="gauss-seidel", epsilon=1e-12)
    assert abs(r.value - 1 / 6) <= r.error_bound + 1e-15 and "gauss-seidel" in r.method


def test_models_that_cannot_be_loaded(tmp_path):
    with pytest.raises(hrisk.LoadError) as e:
        hrisk.load_model(tmp_path / "nope.tra")
    assert str(e.value) == f"{tmp_path / 'nope.tra'}: error: cannot open: no such file"
    bad = tmp_path / "bad.tra"
    bad.write_text("2 2\n0 1 0.5\n0 1 x\n")
    with pytest.raises(hrisk.LoadError) as e:
        hrisk.load_model(bad)
    d = e.value.diagnostics[0]
    assert d.file == str(bad) and d.line == 3, str(e.value)
    # The .tra reader locates by line only (column 0: none), in hrisk check's words.
    assert str(e.value) == f"{bad}:3: error: expected a probability (a number in [0, 1]), found 'x'"
    assert d.column == 0 and d.severity == "error"
    cli = run_hrisk("check", bad, "--props", EXAMPLES / "die.pctl", check=False)
    assert cli.returncode != 0 and str(e.value) in cli.stderr


def test_the_type_stubs_name_every_public_member():
    import ast
    import pathlib
    stub = pathlib.Path(hrisk.__file__).with_name("__init__.pyi")
    tree = ast.parse(stub.read_text())
    top = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    top |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)}
    assert sorted(set(hrisk.__all__) - top) == []
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        obj = getattr(hrisk, cls.name)
        if issubclass(obj, BaseException):
            continue
        members = {m for m in dir(obj) if not m.startswith("_")}
        stubbed = {b.name for b in cls.body if isinstance(b, ast.FunctionDef)}
        stubbed |= {b.target.id for b in cls.body if isinstance(b, ast.AnnAssign)}
        assert members == stubbed - {"__init__"}, cls.name
