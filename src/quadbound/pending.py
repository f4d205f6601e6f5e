"""The warm-up compiles in flight: the joins of the forked children compiling a command's
kernels (quadbound.jit), by the kernels they compile, each taken by this process's first use
of those kernels (it then loads what the child wrote to numba's cache). Below every layer
that computes, so that the kernels' callers await it without importing jit."""

from __future__ import annotations

from collections.abc import Callable

# "exact": the multipliers' stride with sensitivities; "machine": the machine model's stride
PENDING: dict[str, list[Callable[[], int | None]]] = {"exact": [], "machine": []}


def await_compiles(kernels: str) -> None:
    """Join the warm-up children compiling ``kernels`` (none: nothing to wait for)."""
    joins = PENDING[kernels]
    while joins:
        joins.pop()()
