"""Type stubs of the hrisk module (python/module.cpp, python/cell.cpp; docs/python.md)."""

import os
from typing import Any, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike[str]]

class Error(Exception):
    """An error of hrisk: str(e) is the library's formatted message (file:line:col: error: ...)."""
    errors: list[str]
    diagnostics: list[Diagnostic]

class LoadError(Error):
    """A model, scenario, abstraction, motion model, trajectory or property file that cannot be read."""

class PropertyError(Error):
    """Property text that does not parse or does not resolve against the model."""

class CheckError(Error):
    """A property that cannot be checked on the model."""

class Diagnostic:
    """One located error or warning."""
    @property
    def severity(self) -> str: ...  # "error", "warning", "note"
    @property
    def message(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def line(self) -> int: ...  # 1-based; 0: the whole file
    @property
    def column(self) -> int: ...  # 1-based, code points; 0: none
    @property
    def source_line(self) -> str: ...
    @property
    def state(self) -> Optional[int]: ...
    @property
    def suggestion(self) -> str: ...
    @property
    def notes(self) -> list[Diagnostic]: ...

# ---- DTMCs and properties

class Model:
    """A DTMC (immutable)."""
    @property
    def num_states(self) -> int: ...
    @property
    def num_transitions(self) -> int: ...
    @property
    def initial_states(self) -> list[int]: ...
    @property
    def labels(self) -> list[str]: ...
    def label(self, name: str) -> npt.NDArray[np.bool_]:
        """The states of a label; KeyError (with "did you mean") for an unknown one."""
    @property
    def variables(self) -> dict[str, npt.NDArray[np.float64]]: ...
    @property
    def path(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    def export(self, path: PathLike) -> None:
        """PRISM explicit dir/stem.{tra,lab,sta}, or Storm DRN for a .drn path."""

def load_model(path: PathLike) -> Model:
    """PRISM explicit (.tra with .lab/.sta beside it) or Storm DRN (.drn); raises LoadError."""

class Property:
    @property
    def name(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def time_varying(self) -> bool: ...

def parse_properties(model: Model, properties: Union[str, os.PathLike[str]],
                     constants: str = "") -> list[Property]:
    """Property text, or the file a path names; raises PropertyError."""

class Result:
    @property
    def value(self) -> Union[float, bool]: ...
    @property
    def values(self) -> npt.NDArray[np.float64]:
        """Per-state values, a read-only view (no copy); empty for the forward path and filters."""
    @property
    def error_bound(self) -> Optional[float]: ...
    @property
    def probability(self) -> Optional[float]: ...
    @property
    def range(self) -> Optional[tuple[float, float]]: ...
    @property
    def boolean(self) -> bool: ...
    @property
    def method(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def stopped_early(self) -> bool: ...
    @property
    def verdict_unproved(self) -> bool: ...
    @property
    def printed(self) -> list[tuple[int, float]]: ...
    @property
    def name(self) -> str: ...
    @property
    def property(self) -> str: ...

PropertiesArg = Union[str, os.PathLike[str], Property, Sequence[Property]]

@overload
def check(model: Model, properties: Union[Property, str, os.PathLike[str]], *, constants: str = "",
          method: str = "auto", epsilon: float = 1e-10,
          forward: bool = True) -> Union[Result, list[Result]]: ...
@overload
def check(model: Model, properties: Sequence[Property], *, constants: str = "",
          method: str = "auto", epsilon: float = 1e-10, forward: bool = True) -> list[Result]: ...
def check_all(model: Model, properties: PropertiesArg, *, constants: str = "",
              method: str = "auto", epsilon: float = 1e-10, forward: bool = True) -> list[Result]:
    """check(), always a list."""

# ---- motion models and abstractions

class MotionModel:
    @property
    def dt(self) -> float: ...
    @property
    def standing_speed(self) -> float: ...
    @property
    def num_pdfs(self) -> int: ...
    @property
    def transitions(self) -> int: ...
    @property
    def support(self) -> tuple[float, float]: ...
    def json(self) -> str: ...
    def save(self, path: PathLike) -> None: ...

def load_motion_model(path: PathLike) -> MotionModel: ...
def fit(trajectories: Union[PathLike, Sequence[PathLike]], *, format: str = "auto",
        dt: Optional[float] = None, resample: Optional[float] = None,
        standing_speed: float = 0.1, min_samples: int = 200, holdout: float = 0.2,
        histogram_width: float = 0.0, min_width: float = 0.0,
        max_bins: float = 1e6,
        support: Optional[tuple[float, float]] = None) -> MotionModel:
    """As hrisk fit; ValueError for an option outside hrisk fit's range, LoadError for
    unreadable files, Error otherwise."""

class Abstraction:
    @property
    def dx(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def dv(self) -> float: ...
    @property
    def da(self) -> float: ...
    @property
    def velocity_radius(self) -> int: ...
    @property
    def motion_model_checksum(self) -> str: ...
    def save(self, path: PathLike) -> None: ...

def load_abstraction(path: PathLike) -> Abstraction: ...
def abstract(model: Union[MotionModel, PathLike], *, dx: float = 0.05, dt: float = 0.33,
             max_speed: float = 2.5, max_accel: float = 0.0, dv_factor: int = 1,
             da_factor: int = 1, cut: float = 1e-12, pdf: str = "selected", threads: int = 0,
             memory_limit: float = 0.0) -> Abstraction:
    """As hrisk abstract; ValueError for an option outside hrisk abstract's range (cut in
    [0, 1), max_accel 0 or in [1e-3, 1e3], ...), Error otherwise."""

# ---- the robot cell

class Trajectory:
    def __init__(self, dt: float, q: Sequence[tuple[float, float]]) -> None: ...
    @property
    def dt(self) -> float: ...
    @property
    def q(self) -> list[tuple[float, float]]: ...
    @property
    def duration(self) -> float: ...

RealNumber = Union[int, float, np.integer[Any], np.floating[Any]]  # not bool

class RobotState:
    def __init__(self, plan_time: RealNumber = 0.0, mode: str = "running",
                 rate: Optional[float] = None,
                 joint_speeds: Optional[tuple[float, float]] = None,
                 trajectory: Optional[Trajectory] = None) -> None: ...
    @property
    def mode(self) -> str: ...
    @property
    def plan_time(self) -> float: ...
    @property
    def rate(self) -> float: ...
    @property
    def joint_speeds(self) -> Optional[tuple[float, float]]: ...
    @property
    def trajectory(self) -> Optional[Trajectory]: ...

class Person:
    def __init__(self, state: Union[Sequence[RealNumber], npt.NDArray[Any]], id: str = "", samples: int = 3, age: float = 0.0,
                 problem: str = "") -> None: ...
    @property
    def id(self) -> str: ...
    @property
    def state(self) -> list[float]: ...  # x, y, vx, vy, ax, ay
    @property
    def samples(self) -> int: ...
    @property
    def age(self) -> float: ...
    @property
    def problem(self) -> str: ...

class Prediction:
    bad: float
    safe: float
    truncation: float
    undecided: float
    dropped: float
    @property
    def upper(self) -> float: ...
    halt: bool
    @property
    def status(self) -> str: ...
    decided_by: str
    steps_run: int
    states_touched: int
    stopped_early: bool
    refined: bool

class PersonDecision:
    id: str
    halt: bool
    @property
    def reason(self) -> str: ...
    detail: str
    lower: Optional[float]
    upper: Optional[float]
    model_upper: Optional[float]
    prediction: Optional[Prediction]
    latency_ms: float

class Decision:
    halt: bool
    @property
    def reason(self) -> str: ...  # "clear", "held", "impact_bound", ...
    @property
    def fail_safe(self) -> bool: ...
    message: str
    lower: float
    upper: float
    people: list[PersonDecision]
    latency_ms: float

class TrackDecision:
    id: str
    halt: bool
    @property
    def reason(self) -> str: ...
    @property
    def message(self) -> str: ...
    probability: Optional[list[float]]  # [lower, upper]
    model_upper: Optional[float]
    latency_ms: Optional[float]

class TickDecision:
    t: float
    halt: bool
    @property
    def reason(self) -> str: ...
    @property
    def message(self) -> str: ...
    lower: float
    upper: float
    tracks: list[TrackDecision]
    plan_time: Optional[float]
    @property
    def robot_mode(self) -> Optional[str]: ...
    latency_ms: float
    def json(self) -> str: ...

class Monitor:
    def feed(self, line: str, now: Optional[float] = None) -> list[TickDecision]: ...
    def poll(self, now: Optional[float] = None) -> list[TickDecision]: ...
    def finish(self) -> Optional[TickDecision]: ...
    def refuse(self, reason: str) -> TickDecision: ...
    @property
    def next_deadline(self) -> float: ...
    @staticmethod
    def clock() -> float: ...

PeopleArg = Union[Sequence[Union[Person, Sequence[RealNumber], npt.NDArray[Any]]],
                  npt.NDArray[Any]]  # an N x 4 or N x 6 integer or floating array
RobotArg = Union[RobotState, RealNumber]  # a plan time in s: a running robot

class Cell:
    def decide(self, people: PeopleArg, robot: RobotArg) -> Decision: ...
    def watchdog(self, silence: float) -> Decision: ...
    def monitor(self, *, threshold: float = 0.0, max_age: float = 0.0, deadline_ms: float = 0.0,
                tick_timeout: float = 0.0, tracker_sigma: float = 0.0, forget_after: float = 0.0,
                forget_inside: float = 2.0, border: float = 0.5) -> Monitor:
        """hrisk monitor's options and ranges: ValueError outside them; LoadError when the
        cell's calibration was made for another tracker_sigma."""
    def trace(self, person: Union[Sequence[RealNumber], npt.NDArray[Any]],
              robot: RobotArg) -> dict[str, Any]:
        """Keys step, i, j (int64), mass, bad (float64), robot_cells (list of M x 2 int64),
        poses (K x 2 float64), dx, prediction. Not a decision; ValueError for a state that is
        not finite or outside the workspace, or a robot state the rule cannot judge."""
    def arm(self, plan_time: float) -> dict[str, Any]: ...
    @property
    def dt(self) -> float: ...
    @property
    def dx(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def threshold(self) -> float: ...
    @property
    def max_age(self) -> float: ...
    @property
    def plan_duration(self) -> float: ...
    @property
    def workspace(self) -> list[float]: ...  # x_min, x_max, y_min, y_max
    @property
    def scenario(self) -> str: ...
    @property
    def abstraction(self) -> str: ...

def load_cell(scenario: PathLike, abstraction: PathLike, *, seed: int = 1,
              plan_duration: float = 28800.0, fast_share: Optional[float] = None,
              calibration: Optional[PathLike] = None, memory_limit: float = 0.0,
              threads: int = 0) -> Cell:
    """ValueError for plan_duration outside [1, 1e9] or fast_share outside [0, 1] (as hrisk
    monitor); LoadError with the located diagnostics."""
