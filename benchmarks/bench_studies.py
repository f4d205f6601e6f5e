"""Benchmark: the paper's seven studies (Figs. 3-9) at 41 x 41 from a fresh clone, cold JIT.

Clones HEAD (numba's cache, kept in __pycache__ beside the sources, starts empty), syncs it as
`make setup` does, and times `quadbound study findings --count 41` (the seven sweeps, gaits
with energetics, and the Findings check) on the machine's cores; then again in the same
clone with a warm numba cache and empty stores, the reference: the difference is the compile.

Target (issue 7): all seven studies at 41 x 41 from a cold start in under 60 s.

Run: uv run python benchmarks/bench_studies.py [--count N]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from bench_design import _timed, fresh_clone


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=41, help="points along each axis")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="quadbound-bench-studies-"))
    try:
        clone, env, sync = fresh_clone(tmp)
        print(f"uv sync (warm package cache, bytecode compiled): {sync:.1f} s")
        walls = {}
        for label in ("cold", "warm"):
            out = tmp / f"studies-{label}"
            cmd = ["uv", "run", "--frozen", "quadbound", "study", "findings",
                   "--count", str(args.count), "--out", str(out)]  # fmt: skip
            walls[label] = _timed(cmd, clone, env)
            print(f"quadbound study findings --count {args.count}, {label} numba cache: "
                  f"{walls[label]:.1f} s wall")  # fmt: skip
        print(f"compile share: {walls['cold'] - walls['warm']:.1f} s; cold {walls['cold']:.1f} s "
              "against the 60 s target")  # fmt: skip
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
