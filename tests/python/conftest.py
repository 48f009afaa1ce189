"""The fixtures of the Python module's tests: the bundled examples, loaded once per session."""
import os
import pathlib
import subprocess

import pytest

import hrisk

SOURCE = pathlib.Path(os.environ.get("HRISK_SOURCE_DIR",
                                     pathlib.Path(__file__).resolve().parents[2]))
EXAMPLES = SOURCE / "examples"
BINARY = os.environ.get("HRISK_BINARY", str(SOURCE / "build" / "cli" / "hrisk"))


def run_hrisk(*args, check=True):
    """Runs the hrisk binary; its CompletedProcess (text)."""
    r = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"hrisk {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
    return r


@pytest.fixture(scope="session")
def die():
    return hrisk.load_model(EXAMPLES / "die.tra")


@pytest.fixture(scope="session")
def shoe_hra(tmp_path_factory):
    """The README's shoe-5cm.hra: the abstraction of examples/motion-model-0.33.json at 5 cm,
    built once per session (0.7 s)."""
    path = tmp_path_factory.mktemp("abstraction") / "shoe-5cm.hra"
    hrisk.abstract(EXAMPLES / "motion-model-0.33.json", dx=0.05, dt=0.33).save(path)
    return path


@pytest.fixture(scope="session")
def shoe_cell(shoe_hra):
    """The bundled shoe cell at 5 cm (as tests/api/cell_test.cpp's shoe_cell())."""
    return hrisk.load_cell(EXAMPLES / "shoe-cell.yaml", shoe_hra)
