# Everyday commands. `make run` and `make test` set everything up first, so a fresh machine
# with only Python, pip and make needs nothing else.
.PHONY: setup run test test-all lint typecheck bench

# `pip install --user uv` puts uv in ~/.local/bin, which is often not on PATH
export PATH := $(HOME)/.local/bin:$(PATH)

# --compile-bytecode writes the .pyc files at install: where PYTHONDONTWRITEBYTECODE is set (as
# on this kind of machine) every process would otherwise compile xarray, dask, ... again (~1 s)
setup:
	@command -v uv >/dev/null 2>&1 || { \
		echo "uv is not on PATH: installing it with pip"; \
		python3 -m pip install --user uv \
		|| pip install uv \
		|| python3 -m pip install --user --break-system-packages uv; \
	}
	@command -v uv >/dev/null 2>&1 || { echo "uv was installed but is not on PATH"; exit 1; }
	uv sync --compile-bytecode

# design the default robot (out/design), then run it in MuJoCo for 30 strides (verify.json and the
# report's verdict); a design that fails in MuJoCo fails `make run` (exit 1, the reason printed)
run: setup
	uv run quadbound design
	uv run quadbound verify out/design

# the tests but those marked slow (pyproject's pytest markers); `make test-all` (CI's .ci/run)
# runs every test. Over the machine's cores (pytest-xdist's workers share numba's cache)
test: setup
	uv run pytest -m "not slow" -n auto

test-all: setup
	uv run pytest -n auto

lint: typecheck
	uv run ruff check src tests benchmarks
	uv run ruff format --check src tests benchmarks

# mypy over src (pyproject's [tool.mypy]; CI's .ci/run runs it before the tests)
typecheck: setup
	uv run mypy

bench:
	uv run python benchmarks/bench_stride_map.py
	uv run python benchmarks/bench_find_gait.py
	uv run python benchmarks/bench_energetics.py
	uv run python benchmarks/bench_sweep.py --sleep 0 --evaluator quadbound.study.evaluate:gait_evaluate_chunk
	uv run python benchmarks/bench_design.py
	uv run python benchmarks/bench_design_loop.py
	uv run python benchmarks/bench_verify.py
	uv run python benchmarks/bench_studies.py
