"""Benchmark: numba's compile work per command and per compiled entry, from an empty cache.

Each command runs in a fresh process with NUMBA_CACHE_DIR set to a new, empty folder, under a
listener on numba's "numba:compile" events (numba.core.event) that records, per compiled
function and signature, the thread CPU seconds of its compile: inclusive (with the callees it
compiled) and exclusive (its own typing and lowering). Forked children (the design's warm-up
child, sweep workers) inherit the listener and log under their own pid. CPU seconds, not wall:
the machine's cores are shared, and a compile is single-threaded CPU work.

Per command the table gives the process tree's CPU seconds (getrusage of the children), the
compile CPU seconds summed over the top-level compiles (the entries Python called), their
number, and per entry its inclusive seconds; with forked children, the compile seconds per
process (the command's own first: on an idle machine with a core per process, its wall time is
about the largest); ``--functions N`` lists the N largest exclusive compiles over all commands.

Run: uv run python benchmarks/bench_compile.py [--commands design,gait,sweep,verify]
     [--functions 25] [--json FILE]
     (one command alone: --commands gait; ``--cache DIR`` reuses a cache folder instead of an
     empty one, to see what a warm process still compiles)
"""

from __future__ import annotations

import argparse
import atexit
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOG_ENV = "BENCH_COMPILE_LOG"


def install_listener(log: str) -> None:
    """Log every numba compile of this process (and of processes forked from it) to ``log``,
    one JSON line per compiled function and signature, written when its compile ends."""
    from numba.core import event

    local = threading.local()

    class _Listener(event.Listener):
        def on_start(self, ev):
            stack = getattr(local, "stack", None)
            if stack is None:
                stack = local.stack = []
            py = ev.data["dispatcher"].py_func
            stack.append([time.thread_time(), 0.0, f"{py.__module__}.{py.__qualname__}"])

        def on_end(self, ev):
            t0, inner, _ = local.stack.pop()
            incl = time.thread_time() - t0
            if local.stack:
                local.stack[-1][1] += incl
            disp = ev.data["dispatcher"]
            py = disp.py_func
            rec = {
                "pid": os.getpid(),
                "name": f"{py.__module__}.{py.__qualname__}",
                "sig": str(tuple(ev.data["args"])),
                "incl": incl,
                "excl": incl - inner,
                "depth": len(local.stack),
                "parent": local.stack[-1][2] if local.stack else None,
            }
            cres = disp.overloads.get(tuple(ev.data["args"]))
            times = getattr(cres, "metadata", None) or {}
            for pipeline in (times.get("pipeline_times") or {}).values():
                for pname, t in pipeline.items():
                    key = pname.split("_", 1)[-1]
                    rec[f"pass:{key}"] = rec.get(f"pass:{key}", 0.0) + t.run
            with open(log, "a") as fh:
                fh.write(json.dumps(rec) + "\n")

    event.register("numba:compile", _Listener())

    def _cache_loads():  # the entries this process loaded from the cache instead of compiling
        from numba.core.dispatcher import Dispatcher

        seen = {}
        for mod in list(sys.modules.values()):
            if getattr(mod, "__name__", "").startswith("quadbound"):
                for obj in list(vars(mod).values()):
                    if isinstance(obj, Dispatcher):
                        seen[id(obj)] = obj
        with open(log, "a") as fh:
            for disp in seen.values():
                for sig, hits in disp._cache_hits.items():
                    py = disp.py_func
                    rec = {
                        "pid": os.getpid(),
                        "name": f"{py.__module__}.{py.__qualname__}",
                        "sig": str(tuple(sig)),
                        "hits": hits,
                        "depth": -1,  # not a compile: summarise() skips it
                        "incl": 0.0,
                        "excl": 0.0,
                    }
                    fh.write(json.dumps(rec) + "\n")

    atexit.register(_cache_loads)


def _child(log: str, argv: list[str]) -> None:
    with open(log, "a") as fh:  # which pid is the command's own (summarise; not a compile)
        fh.write(json.dumps({"pid": os.getpid(), "name": "(main)", "depth": -2, "excl": 0.0}))
        fh.write("\n")
    install_listener(log)
    from quadbound.cli import app

    sys.argv = ["quadbound", *argv]
    try:
        app(argv)
    except SystemExit as e:
        if e.code not in (0, 1, None):
            raise


COMMANDS = {
    "design": lambda out: ["design", "--out", str(out / "design")],
    "gait": lambda out: ["gait"],
    "sweep": lambda out: [
        "sweep",
        "--vary",
        "r=15:25:4",
        "--vary",
        "p=0.4:0.8:3",
        "--out",
        str(out / "sweep.zarr"),
        "--no-progress",
    ],
    "verify": lambda out: ["verify", str(out / "design")],
}


def run_command(name: str, out: Path, cache: Path | None) -> dict:
    """One command in a fresh process; its compile records, CPU and wall seconds."""
    log = out / f"{name}.jsonl"
    log.unlink(missing_ok=True)
    tmp_cache = cache is None
    cache = Path(tempfile.mkdtemp(prefix=f"numba-{name}-")) if cache is None else cache
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["NUMBA_CACHE_DIR"] = str(cache)
    cmd = [sys.executable, __file__, "--child", str(log), "--", *COMMANDS[name](out)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if tmp_cache:
        shutil.rmtree(cache, ignore_errors=True)
    if proc.returncode not in (0, 1):
        sys.exit(f"{name} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    records = [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []
    return {"name": name, "wall": wall, "cpu": cpu, "records": records}


def summarise(result: dict) -> dict:
    recs = result["records"]
    top = [r for r in recs if r["depth"] == 0]
    main = next((r["pid"] for r in recs if r["depth"] == -2), top[0]["pid"] if top else None)
    entries: dict[str, float] = defaultdict(float)
    for r in top:
        entries[f"{r['name']}{'' if r['pid'] == main else ' [fork]'}"] += r["incl"]
    per_process: dict[int, float] = defaultdict(float)
    for r in top:
        per_process[r["pid"]] += r["incl"]
    return {
        "compile": sum(r["incl"] for r in top),
        "per_process": [per_process[p] for p in sorted(per_process, key=lambda p: p != main)],
        "n_top": len(top),
        "n_all": len(recs),
        "pids": len({r["pid"] for r in recs}),
        "entries": dict(sorted(entries.items(), key=lambda kv: -kv[1])),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commands", default="design,gait,sweep,verify")
    ap.add_argument("--functions", type=int, default=25, help="largest exclusive compiles shown")
    ap.add_argument("--json", help="write the records and summaries here")
    ap.add_argument("--cache", help="a numba cache folder to use (default: a new, empty one)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("argv", nargs="*", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child, args.argv)
        return
    names = args.commands.split(",")
    if "verify" in names and "design" not in names:
        names.insert(names.index("verify"), "design")
    out = Path(tempfile.mkdtemp(prefix="bench-compile-"))
    cache = Path(args.cache) if args.cache else None
    results = {}
    for name in names:
        res = run_command(name, out, cache)
        res["summary"] = summarise(res)
        results[name] = res
        s = res["summary"]
        print(
            f"\n{name}: process-tree CPU {res['cpu']:.1f} s, wall {res['wall']:.1f} s; "
            f"numba compile CPU {s['compile']:.1f} s in {s['n_top']} entries "
            f"({s['n_all']} functions compiled, {s['pids']} process(es))"
        )
        if len(s["per_process"]) > 1:
            print(
                "  per process (this one, then the forked): "
                + ", ".join(f"{sec:.1f}" for sec in s["per_process"])
                + " s"
            )
        for entry, sec in s["entries"].items():
            print(f"  {sec:7.2f} s  {entry}")
    if args.functions:
        excl: dict[tuple[str, str], list[float]] = defaultdict(list)
        for name, res in results.items():
            for r in res["records"]:
                excl[(r["name"], name)].append(r["excl"])
        print("\nlargest exclusive compiles (CPU s; function, command: specialisations):")
        rows = sorted(excl.items(), key=lambda kv: -sum(kv[1]))[: args.functions]
        for (fn, name), secs in rows:
            print(f"  {sum(secs):7.2f} s  {fn}  [{name}: {len(secs)}]")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
