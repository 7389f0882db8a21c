"""Benchmark: the first run's compile time, as a new installation sees it, and what each command compiles.

    python -m pytest tests/benchmarks/test_bench_compile.py -m benchmark -s -n 0

From an empty numba cache (``NUMBA_CACHE_DIR`` a fresh folder), whole processes one after the
other: ``sehb simulate``, ``sehb check-stability``, ``sehb stop`` on the metro car, ``sehb simulate``
again. Each prints ``compiled in ... s`` when it compiled (numba's own compile events). Target:
the first ``simulate`` compiles in at most 20 s on 2 cores; ``check-stability`` after it compiles
nothing (the same parts), ``stop`` only its own (its callbacks, the vehicle and the disc), and the
second ``simulate`` nothing. The load average is printed beside each run: the machine is shared.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.benchmark

ROOT = Path(__file__).resolve().parents[2]
TARGET = 20.0
"""Compile time of the first ``sehb simulate`` on 2 cores, [s]."""


def _run(args: list[str], cache: Path) -> tuple[float, float | None, float]:
    """(wall [s], compiled [s] or None, load average at the start) of ``sehb ARGS``."""
    load = os.getloadavg()[0]
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "sehb_cli", *args], cwd=ROOT, env=env, capture_output=True, text=True
    )
    wall = time.perf_counter() - start
    assert proc.returncode in (0, 1), proc.stderr
    found = re.search(r"compiled in ([0-9.]+) s", proc.stderr)
    return wall, float(found.group(1)) if found else None, load


def _cached(cache: Path) -> set[str]:
    """The functions in the cache: module.qualname of each index file."""
    return {re.sub(r"-\d+\.py\d+\.nbi$", "", p.name) for p in cache.rglob("*.nbi")}


def test_first_run_compiles_only_what_it_runs(tmp_path):
    cache = tmp_path / "numba"
    rows = []
    wall, first, load = _run(["simulate", "--json"], cache)
    rows.append(("simulate (empty cache)", wall, first, load))
    after_simulate = _cached(cache)
    wall, stability, load = _run(["check-stability", "--json"], cache)
    rows.append(("check-stability", wall, stability, load))
    wall, stop, load = _run(["stop", "configs/metro-car.toml", "--json", "--no-compare"], cache)
    rows.append(("stop", wall, stop, load))
    after_stop = _cached(cache)
    wall, again, load = _run(["simulate", "--json"], cache)
    rows.append(("simulate again", wall, again, load))
    print("\nFirst runs from an empty cache, in this order")
    for name, wall, compiled, load in rows:
        said = f"compiled {compiled:5.1f} s" if compiled is not None else "nothing compiled"
        print(f"  {name:24s} {said:18s} wall {wall:5.1f} s  load {load:4.1f}")
    assert first is not None and first <= TARGET
    assert stability is None and again is None
    assert {"core.brake_rhs", "core.step_events"} <= after_simulate
    assert not {"core.stop_rhs", "core.stop_events", "core.duty_rhs", "core.stop_rates"} & after_simulate
    assert {"core.stop_rhs", "core.stop_events"} <= after_stop and "core.duty_rhs" not in after_stop
