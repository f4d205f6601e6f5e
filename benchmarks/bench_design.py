"""Benchmark: `quadbound design` with defaults from a fresh clone, the JIT compile included.

Clones the repository's HEAD into a temporary folder (so numba's cache, kept in __pycache__
beside the sources, starts empty), runs `uv sync --frozen` there (a warm uv package cache makes
this a link step) and then `uv run quadbound design --out DIR`, timing each step. The design's
own stage timings (gaits, drives, optimum, report) come from its design.json; the difference
to the wall time is Python start-up, imports and the numba compile. A second run in the same
clone (warm numba cache) is the reference: the ratio cold / warm is the compile's share.

Target (issue 6): the cold `quadbound design` under 60 s wall on the 2-core machine.

``--against REV`` also clones REV (e.g. the commit before a change) and times its warm design
beside HEAD's, alternating runs, so the ratio HEAD / REV is measured in one run on one machine
(issue 13: the machine checks keep the warm design within 1.2x of the design before them;
issue 22: the machine model on every shape within 2x of the design before it, a0cb7f0).
``--args '--leg-mass 0'`` gives every run of it those options (the template's massless legs:
the paper's method, as the house's changes are measured against the design before them).

Run: uv run python benchmarks/bench_design.py [--keep] [--against REV] [--repeats N]
     [--args OPTIONS]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _timed(cmd: list[str], cwd: Path, env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, env=env, check=True, capture_output=True, text=True)
    return time.perf_counter() - t0


def fresh_clone(tmp: Path, rev: str = "HEAD", name: str = "quadbound") -> tuple[Path, dict, float]:
    """``rev`` cloned into tmp and synced as `make setup` does: (clone, environment, sync s)."""
    clone = tmp / name
    env = {k: v for k, v in os.environ.items() if not k.startswith(("VIRTUAL_ENV", "NUMBA_"))}
    env["UV_PROJECT_ENVIRONMENT"] = str(clone / ".venv")
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "-C", str(clone), "checkout", "-q", rev], check=True)
    sync = _timed(["uv", "sync", "--frozen", "-q", "--compile-bytecode"], clone, env)
    return clone, env, sync


def _design(clone: Path, env: dict, out: Path, extra: tuple[str, ...] = ()) -> float:
    cmd = ["uv", "run", "--frozen", "quadbound", "design", "--out", str(out), *extra]
    return _timed(cmd, clone, env)


def against(
    tmp: Path, rev: str, repeats: int, head_args: list[str], both: tuple[str, ...] = ()
) -> None:
    """Warm `quadbound design` of HEAD (also with each of ``head_args``, e.g. REV's grid) and of
    ``rev``, alternating, best of ``repeats``; ``both``: options of every run (e.g. the massless
    legs, ``--leg-mass 0``)."""
    head, base = fresh_clone(tmp, "HEAD", "head"), fresh_clone(tmp, rev, "base")
    runs = {"HEAD": (head, both), rev: (base, both)}
    runs.update({f"HEAD {a}": (head, (*both, *a.split())) for a in head_args})
    for label, ((clone, env, _), extra) in runs.items():  # compile: fills the numba caches
        _design(clone, env, tmp / f"warmup-{len(label)}", extra)
    best = {label: float("inf") for label in runs}
    for k in range(repeats):
        for n, (label, ((clone, env, _), extra)) in enumerate(runs.items()):
            best[label] = min(best[label], _design(clone, env, tmp / f"run{n}-{k}", extra))
    for label, seconds in best.items():
        print(f"quadbound design at {label}, warm numba cache: {seconds:.1f} s (best of {repeats})")
    for label in runs:
        if label != rev:
            print(f"{label} / {rev}: {best[label] / best[rev]:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keep", action="store_true", help="keep the clone (its path is printed)")
    ap.add_argument("--against", help="a revision to time beside HEAD (warm runs only)")
    ap.add_argument("--repeats", type=int, default=3, help="warm runs each with --against")
    ap.add_argument("--head-args", action="append", default=[],
                    help="design options for a further HEAD run with --against (repeatable), "
                    "e.g. '--p 0.25:1:16' for an older default grid")  # fmt: skip
    ap.add_argument("--args", default="", help="design options of every run with --against, "
                    "e.g. '--leg-mass 0' (the template's massless legs)")  # fmt: skip
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="quadbound-bench-design-"))
    if args.against:
        try:
            against(tmp, args.against, args.repeats, args.head_args, tuple(args.args.split()))
        finally:
            if not args.keep:
                shutil.rmtree(tmp, ignore_errors=True)
        return
    try:
        clone, env, sync = fresh_clone(tmp)
        runs = []
        for label in ("cold", "warm"):
            out = tmp / f"design-{label}"
            cmd = ["uv", "run", "--frozen", "quadbound", "design", "--out", str(out)]
            wall = _timed(cmd, clone, env)
            stages = json.loads((out / "design.json").read_text()).get("timings", {})
            runs.append((label, wall, stages))
        print(f"uv sync (warm package cache): {sync:.1f} s")
        for label, wall, stages in runs:
            parts = ", ".join(f"{k} {v:.1f} s" for k, v in _flat(stages).items())
            print(f"quadbound design, {label} numba cache: {wall:.1f} s wall ({parts})")
        cold, warm = runs[0][1], runs[1][1]
        print(f"cold / warm: {cold / warm:.2f}; fresh clone total (sync + cold): "
              f"{sync + cold:.1f} s against the 60 s target")  # fmt: skip
    finally:
        if args.keep:
            print(f"clone kept in {clone}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)


def _flat(d: dict, prefix: str = "") -> dict[str, float]:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        elif isinstance(v, int | float):
            out[f"{prefix}{k}"] = float(v)
    return out


if __name__ == "__main__":
    main()
