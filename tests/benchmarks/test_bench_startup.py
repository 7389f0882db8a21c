"""Benchmark: the start-up of the short commands, as a user's shell sees it, in one run.

    python -m pytest tests/benchmarks/test_bench_startup.py -m benchmark -s -n 0

Each command a whole process: ``sehb size --json`` on the built-in prototype and on
``configs/metro-car.toml``, and ``sehb --help``, against the floor of any command written with
these tools, ``python -c "import numpy, pydantic, typer, rich.console"``. All are measured in the
same run, interleaved (floor, then each command, 15 rounds), so that the load of a shared machine
falls on both sides of each ratio alike; the ratio is of the medians. Target: ``size --json`` on
either spec at most 1.5 times the floor.

The ``sehb`` console script beside this interpreter is run when it exists (what a user types);
otherwise ``python -m sehb_cli``.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.benchmark

ROOT = Path(__file__).resolve().parents[2]
_SCRIPT = Path(sys.executable).with_name("sehb")
SEHB = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "sehb_cli"]
FLOOR = [sys.executable, "-c", "import numpy, pydantic, typer, rich.console"]
COMMANDS = {
    "sehb size --json": [*SEHB, "size", "--json"],
    "sehb size metro-car.toml --json": [
        *SEHB,
        "size",
        str(ROOT / "configs" / "metro-car.toml"),
        "--json",
    ],
    "sehb --help": [*SEHB, "--help"],
}
TARGETED = ("sehb size --json", "sehb size metro-car.toml --json")
ROUNDS = 15
TARGET = 1.5


def _wall(argv: list[str]) -> float:
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True)
    elapsed = time.perf_counter() - start
    # 1 is a design check that fails (the prototype's report says which): a full answer all the same.
    assert done.returncode in (0, 1), done.stderr.decode()
    return elapsed


def test_short_commands_start_near_the_floor():
    runs: dict[str, list[float]] = {"floor": [], **{name: [] for name in COMMANDS}}
    for argv in (FLOOR, *COMMANDS.values()):  # warm the file cache and the bytecode
        _wall(argv)
    for _ in range(ROUNDS):
        runs["floor"].append(_wall(FLOOR))
        for name, argv in COMMANDS.items():
            runs[name].append(_wall(argv))
    floor = statistics.median(runs["floor"])
    print(
        f"\nfloor (import numpy, pydantic, typer, rich.console): median {floor:.3f} s, "
        f"min {min(runs['floor']):.3f} s, {ROUNDS} rounds"
    )
    ratios = {}
    for name in COMMANDS:
        median = statistics.median(runs[name])
        ratios[name] = median / floor
        print(
            f"{name}: median {median:.3f} s, min {min(runs[name]):.3f} s, {ratios[name]:.2f} times the floor"
        )
    for name in TARGETED:
        assert ratios[name] <= TARGET, f"{name} takes {ratios[name]:.2f} times the floor (target {TARGET})"
