"""The public API, read as a user reads it: every public function and class of a public module
has a docstring; every result type (a dataclass a public function returns) is frozen and
converts to a dict or an xarray object."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import typing

import pytest

import quadbound


def _public_modules():
    for info in pkgutil.walk_packages(quadbound.__path__, "quadbound."):
        parts = info.name.split(".")[1:]
        if any(p.startswith("_") for p in parts) or "cli" in parts:  # private, or command lines
            continue
        yield importlib.import_module(info.name)


MODULES = [quadbound, *_public_modules()]


def _public_objects(module):
    """The module's public functions and classes: its ``__all__`` (what it exports, wherever
    defined), else its public names defined in it."""
    exported = getattr(module, "__all__", None)
    names = exported or [n for n in vars(module) if not n.startswith("_")]
    for name in names:
        obj = getattr(module, name, None)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        if exported or obj.__module__ == module.__name__:
            yield name, obj


def test_every_public_function_and_class_is_documented():
    missing = [
        f"{m.__name__}.{name}"
        for m in MODULES
        for name, obj in _public_objects(m)
        if not (obj.__doc__ or "").strip()
    ]
    assert not missing, f"no docstring: {missing}"


def _quadbound_classes():
    """Every class defined in quadbound, by name (for names imported only for type checking)."""
    import sys

    return {
        name: obj
        for module_name, module in list(sys.modules.items())
        if module_name.startswith("quadbound")
        for name, obj in vars(module).items()
        if inspect.isclass(obj) and obj.__module__.startswith("quadbound")
    }


UNRESOLVED = []  # (function, annotation, error) of return annotations that did not resolve


def _result_types():
    """Dataclasses of quadbound that a public function is annotated to return. A postponed
    annotation resolves in the function's module, then among quadbound's classes by name (a name
    imported only under TYPE_CHECKING); one that resolves in neither is recorded in UNRESOLVED
    (and fails test_every_return_annotation_resolves), never silently dropped."""
    found = {}
    classes = None
    for m in MODULES:
        for _, fn in _public_objects(m):
            if not inspect.isfunction(fn):
                continue
            ret = fn.__annotations__.get("return")
            if isinstance(ret, str):  # postponed annotations: resolve in the function's module
                try:
                    ret = eval(ret, vars(inspect.getmodule(fn)))
                except NameError:
                    classes = classes or _quadbound_classes()
                    try:
                        ret = eval(ret, {**classes, **vars(inspect.getmodule(fn))})
                    except Exception as exc:
                        UNRESOLVED.append((f"{fn.__module__}.{fn.__qualname__}", ret, repr(exc)))
                        continue
            for t in (ret, *typing.get_args(ret)):  # X, or the parts of X | None
                if dataclasses.is_dataclass(t) and t.__module__.startswith("quadbound"):
                    found[f"{t.__module__}.{t.__qualname__}"] = t
    return found


# returned by public functions, but specifications and parts of the machinery, not results
NOT_RESULTS = {
    "quadbound.study.grid.Grid",  # a checked grid (an input of the sweep)
    "quadbound.study.grid.Chunk",  # a block of it
    "quadbound.study.figures.StudyFigure",  # a figure's definition
}
RESULTS = {k: t for k, t in _result_types().items() if k not in NOT_RESULTS}


def test_every_return_annotation_resolves():
    assert UNRESOLVED == [], "return annotations that name no class (fix the annotation)"


def test_the_result_types_are_found():
    """The discovery sees the pipeline's main results (a check that the test can fail)."""
    names = {t.__name__ for t in RESULTS.values()}
    assert {"FixedPoint", "Energetics", "Design", "SweepOutcome", "Sizing"} <= names, names


@pytest.mark.parametrize("name", sorted(RESULTS))
def test_result_types_are_frozen_and_convert(name):
    t = RESULTS[name]
    assert t.__dataclass_params__.frozen, f"{name} is not frozen"
    assert hasattr(t, "to_dict") or hasattr(t, "to_xarray"), f"{name} has no to_dict/to_xarray"


def test_the_package_exports_the_current_family_api_not_the_former():
    """quadbound's top level gives trace_family / GaitCurve (arclength, through folds); the
    natural-parameter continue_gait / GaitFamily, documented as the former API, stay in
    quadbound.gait only; nothing it exports comes from a module that calls itself former."""
    exported = set(quadbound.__all__)
    assert {"trace_family", "GaitCurve", "find_gait", "find_gaits"} <= exported
    assert not {"continue_gait", "GaitFamily"} & exported
    assert quadbound.trace_family is quadbound.gait.trace_family
    assert quadbound.GaitCurve is quadbound.gait.GaitCurve
    for name in exported - {"__version__"}:
        module = inspect.getmodule(getattr(quadbound, name))
        assert "the former API" not in (module.__doc__ or ""), name


def test_design_docstring_gives_the_default_grid():
    import re

    import numpy as np

    from quadbound.design import design
    from quadbound.design.search import DEFAULT_GRID

    doc = " ".join(design.__doc__.split())
    stated = re.search(r"default r (\S+)-(\S+) \((\d+)\), p (\S+)-(\S+) \((\d+)\)", doc)
    assert stated, "design() states no default grid"
    for name, (lo, hi, n) in zip("rp", (stated.groups()[:3], stated.groups()[3:]), strict=True):
        grid = DEFAULT_GRID[name]
        np.testing.assert_allclose([grid[0], grid[-1]], [float(lo), float(hi)], rtol=1e-12)
        assert len(grid) == int(n) and np.allclose(np.diff(grid), np.diff(grid)[0]), name
