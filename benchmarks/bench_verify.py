"""Benchmark: `quadbound verify DIR` of 30 strides on the default 10 kg design, warm.

The design folder is tests/machine/design10.json (the `quadbound design` defaults' sheet) in a
temporary folder, robot.xml written from it. One untimed run warms numba's cache (the gait
solve); then timed runs of the whole command in this process (gait and stride law, the two
first-stride checks, the 30-stride run, figures and verify.json), each reporting wall and CPU
time, MuJoCo steps and steps/s, and the stage timings. The machine is shared: the CPU time
(process_time) is the one-core figure; the wall time includes waiting for a core.

With the calibrated law (the default, ``--law``) the first timed run is "cold": the cache
DIR/verify_calibration.json removed, the law calibrated on ~30 MuJoCo strides; the ``--repeat``
runs after it are "warm" (the calibration read from the cache, as a second `quadbound verify`
of an unchanged design).

Target (issue 16): verify of 30 strides < 10 s warm on one core.

Run: uv run python benchmarks/bench_verify.py [--strides 30] [--repeat 3] [--timestep S]
                                             [--law calibrated|template] [--swing profile|hold]
                                             [--no-figures] [--design DIR] [--control-from DIR]

Without quadbound.control the open-loop stand-in is used; the default design then falls in its
first strides and the run is short: pass --control-from (or run after the merge) to time 30.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "tests" / "machine" / "design10.json"


def _load_control(folder: Path) -> None:
    import importlib.util
    import sys

    import quadbound  # noqa: F401  (the parent package first)

    spec = importlib.util.spec_from_file_location(
        "quadbound.control", folder / "__init__.py", submodule_search_locations=[str(folder)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["quadbound.control"] = module
    spec.loader.exec_module(module)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strides", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--timestep", type=float, default=None)
    ap.add_argument("--no-figures", action="store_true")
    ap.add_argument("--law", default="calibrated", choices=("calibrated", "template"))
    ap.add_argument("--swing", default="profile", choices=("profile", "hold"))
    ap.add_argument("--design", type=Path, default=None, help="a design folder to copy")
    ap.add_argument("--control-from", type=Path, default=None,
                    help="load quadbound.control from this folder (a checkout's "
                    "src/quadbound/control) before it is merged")  # fmt: skip
    args = ap.parse_args()
    if args.control_from is not None:
        _load_control(args.control_from)

    from quadbound.machine.verify import verify

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "design"
        if args.design is not None:
            shutil.copytree(args.design, folder)
        else:
            folder.mkdir()
            shutil.copy(DESIGN, folder / "design.json")
        figures = not args.no_figures
        options = dict(timestep=args.timestep, law_kind=args.law, swing=args.swing)
        warm_up = {**options, "law_kind": "template"}  # numba cache (the gait solve)
        verify(folder, 1, figures=False, cache=False, **warm_up)
        cache = folder / "verify_calibration.json"
        rows = []
        for k in range(args.repeat + 1):
            kind = "warm"
            if k == 0:
                cache.unlink(missing_ok=True)
                kind = "cold" if args.law == "calibrated" else "warm"
            w0, c0 = time.perf_counter(), time.process_time()
            r = verify(folder, args.strides, figures=figures, **options)
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            if kind == "warm":
                rows.append((wall, cpu, r))
            else:
                cold = (wall, cpu, r)
            print(f"verify {args.strides} strides ({kind}): wall {wall:.2f} s, cpu {cpu:.2f} s; "
                  f"{r.strides_completed} strides, fell {r.fell}; dt {r.timestep:.3g} s, "
                  f"{r.steps} steps, {r.steps_per_second:.0f} steps/s in the run "
                  f"({r.steps_per_cpu_second:.0f} per CPU second); "
                  + ", ".join(f"{k} {v:.2f}" for k, v in r.timings.items()))  # fmt: skip
        best = min(rows, key=lambda x: x[1])
        summary = {
            "strides": args.strides,
            "wall_s": best[0],
            "cpu_s": best[1],
            "timestep_s": best[2]["timestep"],
            "steps": best[2]["steps"],
            "steps_per_second": best[2]["steps_per_second"],
            "steps_per_cpu_second": best[2]["steps_per_cpu_second"],
            "timings": best[2]["timings"],
            "controller": best[2]["controller"],
            "target_s": 10.0,
            "meets_target_cpu": best[1] < 10.0,
            "law": args.law,
            "swing": args.swing,
        }
        if args.law == "calibrated":
            summary["cold_wall_s"], summary["cold_cpu_s"] = cold[0], cold[1]
            summary["calibration_strides"] = cold[2]["calibration"]["strides"]
        print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
