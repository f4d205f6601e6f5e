"""The design of section 10: the performance index over shapes and catalogue drives gives the
optimal robot for a target mass (Table 4), with its trade-offs and sensitivities.

The names are loaded on first use, so that the command line starts without importing xarray.
"""

from importlib import import_module

_NAMES = {
    "pareto_mask": ".index",
    "performance_index": ".index",
    "REASONS": ".reasons",
    "Design": ".result",
    "DesignInputs": ".result",
    "CostMeasure": ".checks",
    "design": ".search",
    "design_point": ".point",
    "design_sheet": ".point",
    "drive_classes": ".drives",
    "DesignSheet": ".sheet",
    "build_sheet": ".sheet",
}


def __getattr__(name: str):
    if name in _NAMES:
        return getattr(import_module(_NAMES[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = sorted(_NAMES)
