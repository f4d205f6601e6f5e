"""Benchmark: `quadbound verify DIR --model 3d` of 30 strides on the default 10 kg design, warm,
against the planar `quadbound verify DIR` of the same strides in the same run (the reference).

The design folder is tests/machine/design10.json in a temporary folder. Untimed first: a planar
verify (numba's cache for the gait solve, the calibration on MuJoCo's stride map, cached in the
folder as a second `quadbound verify` finds it); then a 3-D verify of one stride, timed apart
("cold 3-D"): the law calibrated again on the 3-D robot's map, cached. Then ``--repeat`` rounds,
each the planar and the 3-D verify alternating (the machine is shared: alternating spreads its
load over both), each reporting wall and CPU time, strides completed, MuJoCo steps and steps per
CPU second. Should the 3-D robot fall before 30 strides, the time per stride is the comparable
figure, and the 30-stride time is extrapolated from it.

Target (issue 24): the 3-D verify of 30 strides < 30 s on this machine (CPU, one core).

Run: uv run python benchmarks/bench_verify3d.py [--strides 30] [--repeat 3] [--figures]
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
TARGET_S = 30.0


def _timed(verify, folder, strides, figures, model):
    w0, c0 = time.perf_counter(), time.process_time()
    r = verify(folder, strides, figures=figures, model=model)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    done = max(r.strides_completed, 1)
    row = {"model": model, "wall_s": wall, "cpu_s": cpu, "strides": r.strides_completed,
           "fell": r.fell, "steps": r.steps,
           "steps_per_cpu_second": r.steps_per_cpu_second, "run_s": r.run_time,
           "cpu_s_per_stride": cpu / done,
           "cpu_s_for_requested_strides": cpu / done * strides}  # fmt: skip
    print(f"{model:6s}: wall {wall:6.2f} s, cpu {cpu:6.2f} s, {r.strides_completed} strides "
          f"(fell {r.fell}), {r.steps} steps, {r.steps_per_cpu_second:.0f} steps per "
          f"CPU second in the run ({r.run_time:.2f} s)")  # fmt: skip
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strides", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--figures", action="store_true", help="figures too (rendering included)")
    args = ap.parse_args()

    from quadbound.machine.verify import verify

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "design"
        folder.mkdir()
        shutil.copy(DESIGN, folder / "design.json")
        verify(folder, 1, figures=False)  # numba's cache and the calibration (cached)
        c0 = time.process_time()
        verify(folder, 1, figures=False, model="3d")  # the 3-D calibration (cached)
        cold_3d = time.process_time() - c0
        print(f"cold 3-D (its calibration and one stride): cpu {cold_3d:.2f} s")
        rows = {"planar": [], "3d": []}
        for _ in range(args.repeat):
            for model in ("planar", "3d"):
                rows[model].append(_timed(verify, folder, args.strides, args.figures, model))
        best = {m: min(r, key=lambda x: x["cpu_s"]) for m, r in rows.items()}
        three, flat = best["3d"], best["planar"]
        summary = {
            "strides": args.strides,
            "figures": args.figures,
            "planar": flat,
            "3d": three,
            "ratio_cpu_3d_over_planar": three["cpu_s"] / flat["cpu_s"],
            "ratio_per_stride_3d_over_planar": (three["cpu_s_per_stride"]
                                                / flat["cpu_s_per_stride"]),  # fmt: skip
            "ratio_steps_per_cpu_second_planar_over_3d": (flat["steps_per_cpu_second"]
                                                          / three["steps_per_cpu_second"]),
            "cold_3d_cpu_s": cold_3d,
            "target_s": TARGET_S,
            "meets_target_cpu": three["cpu_s_for_requested_strides"] < TARGET_S,
            "meets_target_cpu_cold": three["cpu_s_for_requested_strides"] + cold_3d < TARGET_S,
        }  # fmt: skip
        print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
