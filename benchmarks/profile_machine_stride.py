"""Where the compiled machine stride spends its time, by function: runs strides from the default
robot's machine orbit (3 % legs) after writing perf's map of numba's JIT code (/tmp/perf-PID.map:
each compiled function's address from the JIT engine's defined symbols), so that a sampling
profiler names them. perf's software clock needs no hardware counters:

    perf record -e cpu-clock -F 10000 -o /tmp/perf.data \\
        .venv/bin/python benchmarks/profile_machine_stride.py [STRIDES] [TOL]
    perf report -i /tmp/perf.data --sort sym

(LLVM's inlining decides which helpers keep a symbol of their own; the start-up's Python shows
in the report too: read the kernels' shares among themselves.)
"""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from numba.core.registry import CPUDispatcher  # noqa: E402

from quadbound.robot import _hybrid, _impact, _stride  # noqa: E402
from quadbound.robot import _multibody as mb  # noqa: E402
from quadbound.robot import dynamics as dyn  # noqa: E402
from quadbound.robot.gait import machine_gait  # noqa: E402
from tests.robot._robot import description, template_gait  # noqa: E402


def jit_symbols(modules) -> dict[int, str]:
    """{address: symbol} of every compiled function of the dispatchers in ``modules``."""
    found = {}
    for module in modules:
        for name in dir(module):
            dispatcher = getattr(module, name)
            if not isinstance(dispatcher, CPUDispatcher):
                continue
            for compiled in dispatcher.overloads.values():
                engine = compiled.library._codegen._engine
                for symbol in list(engine._defined_symbols):
                    address = engine.get_function_address(symbol)
                    if address:
                        found[address] = symbol
    return found


def write_perf_map(symbols: dict[int, str]) -> Path:
    """perf's map of the JIT code (each symbol up to the next one's address)."""
    path = Path(f"/tmp/perf-{os.getpid()}.map")
    addresses = sorted(symbols)
    with path.open("w") as out:
        for here, after in zip(addresses, [*addresses[1:], addresses[-1] + 4096], strict=True):
            out.write(f"{here:x} {min(after - here, 1 << 20):x} {symbols[here][:120]}\n")
    return path


def main(strides: int = 1000, tol: float = 1e-7) -> None:
    desc = description(0.03)
    fp = template_gait()[0]
    gait = machine_gait(desc, fp, linearise=False)
    p = dyn.parameters(desc, fp.stride_time)
    dyn.machine_stride(p, gait.state, gait.inputs, tol)  # compile (or load the cache)
    path = write_perf_map(jit_symbols((mb, _stride, _hybrid, _impact)))
    print(f"{path}: the JIT code's symbols; {strides} strides at tol {tol:g}")
    for _ in range(strides):
        dyn.machine_stride(p, gait.state, gait.inputs, tol)


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args[0]) if args else 1000, float(args[1]) if len(args) > 1 else 1e-7)
