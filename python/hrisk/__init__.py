"""hrisk: a probabilistic model checker for DTMCs and a real-time human-robot collision
predictor, from Python (docs/python.md).

    import hrisk
    die = hrisk.load_model("examples/die.tra")
    r = hrisk.check(die, 'P=? [ F "six" ]')
    r.value, r.values          # 1/6, a NumPy array of the 13 states' values

    cell = hrisk.load_cell("examples/shoe-cell.yaml", "shoe-5cm.hra")
    d = cell.decide([(0.6, 1.0, 0.5, 0.3)], hrisk.RobotState(plan_time=3))
    d.halt, d.reason, d.lower, d.upper

Errors are raised as hrisk.Error subclasses (LoadError, PropertyError, CheckError) carrying
the library's located messages (str(e), e.errors, e.diagnostics).
"""

from ._hrisk import (  # noqa: F401
    Abstraction,
    Cell,
    CheckError,
    Decision,
    Diagnostic,
    Error,
    LoadError,
    Model,
    Monitor,
    MotionModel,
    Person,
    PersonDecision,
    Prediction,
    Property,
    PropertyError,
    Result,
    RobotState,
    TickDecision,
    TrackDecision,
    Trajectory,
    __version__,
    abstract,
    check,
    check_all,
    fit,
    load_abstraction,
    load_cell,
    load_model,
    load_motion_model,
    parse_properties,
)

__all__ = [
    "Abstraction", "Cell", "CheckError", "Decision", "Diagnostic", "Error", "LoadError",
    "Model", "Monitor", "MotionModel", "Person", "PersonDecision", "Prediction", "Property",
    "PropertyError", "Result", "RobotState", "TickDecision", "TrackDecision", "Trajectory",
    "__version__", "abstract", "check", "check_all", "fit", "load_abstraction", "load_cell",
    "load_model", "load_motion_model", "parse_properties",
]
