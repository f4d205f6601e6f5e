"""quadbound: design of electrically driven bounding quadrupeds by parametric analysis.

The pipeline: model (the dimensionless template), gait (stride map, passive periodic gaits),
energetics, drive (motors, gearheads, sizing), study (parameter sweeps), design, report.
"""

import os as _os
from importlib.metadata import version as _version

# MuJoCo picks its OpenGL backend when it is first imported: without a screen, EGL (headless;
# machine/render.py says what happens where it is missing too)
if "DISPLAY" not in _os.environ:
    _os.environ.setdefault("MUJOCO_GL", "egl")

from .energetics import (
    ActiveGait,
    ActiveStatus,
    Energetics,
    EnergeticsError,
    EnergeticsStatus,
    Losses,
    active_gait,
    energetics,
)
from .errors import NoSolution, ParameterError, ParameterRangeWarning
from .gait import (
    FixedPoint,
    GaitCurve,
    GaitStatus,
    StrideResult,
    StrideStatus,
    Trajectory,
    find_gait,
    find_gaits,
    simulate,
    stride_map,
    trace_family,
)
from .model import Robot, Shape

__version__ = _version("quadbound")

__all__ = [
    "ActiveGait",
    "ActiveStatus",
    "Energetics",
    "EnergeticsError",
    "EnergeticsStatus",
    "FixedPoint",
    "GaitCurve",
    "GaitStatus",
    "Losses",
    "NoSolution",
    "ParameterError",
    "ParameterRangeWarning",
    "Robot",
    "Shape",
    "StrideResult",
    "StrideStatus",
    "Trajectory",
    "__version__",
    "active_gait",
    "energetics",
    "find_gait",
    "find_gaits",
    "simulate",
    "stride_map",
    "trace_family",
]
