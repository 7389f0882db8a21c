"""Benchmark: the start-up of the short commands, as a user's shell sees it, in one run.

    python -m pytest tests/benchmarks/test_bench_startup.py -m benchmark -s -n 0

Each command a whole process: ``sehb size --json`` on the built-in prototype and on
``configs/metro-car.toml``, and ``sehb --help``, against the floor of any command written with
these tools, ``python -c "import numpy, pydantic, typer, rich.console"``. All are measured in the
same run, interleaved (the floor, then each command, 15 rounds), so that the load of a shared
machine falls on both sides of each ratio alike; the ratio is of the medians of the wall times.
Target: ``size --json`` on either spec at most 1.5 times the floor. The processes' CPU times
(user + system) are printed beside, a second view less moved by other processes.

Also printed, not held to a target, is what the floor leaves out: ``import pydantic`` and
``import typer`` load little until they are used, and every command uses both. The line "tools
at work" is the floor plus one pydantic model validated and one typer parameter adapter built
(typer's own coercion of each command-line parameter, from typer 0.2x on). What a command costs
beyond that line is sehb's own start-up.

The processes run with a bytecode cache (a fresh ``PYTHONPYCACHEPREFIX``, filled by the warm-up
round), as an installed package runs, also where the environment sets
``PYTHONDONTWRITEBYTECODE``: compiling sehb's sources at every start is not a cost a user's
install pays. The ``sehb`` console script beside this interpreter is run when it exists (what a
user types); otherwise ``python -m sehb_cli``.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.benchmark

ROOT = Path(__file__).resolve().parents[2]
_SCRIPT = Path(sys.executable).with_name("sehb")
SEHB = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "sehb_cli"]
_FLOOR = "import numpy, pydantic, typer, rich.console\n"
_AT_WORK = (
    "from pydantic import BaseModel, Field, TypeAdapter\n"
    "class A(BaseModel):\n"
    "    x: float = Field(ge=0)\n"
    "A(x=1)\n"
    "try:\n"
    "    import typer._adapters  # typer's coercion of parameters (private; absent before 0.2x)\n"
    "except ImportError:\n"
    "    pass\n"
    "TypeAdapter(int)\n"
)
FLOOR = [sys.executable, "-c", _FLOOR]
REFERENCES = {
    "tools at work (floor + a pydantic model + a typer adapter)": [sys.executable, "-c", _FLOOR + _AT_WORK]
}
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


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run(argv: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall and CPU time [s] of one whole process."""
    cpu = _children_cpu()
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, env=env)
    wall = time.perf_counter() - start
    # 1 is a design check that fails (the prototype's report says which): a full answer all the same.
    assert done.returncode in (0, 1), done.stderr.decode()
    return wall, _children_cpu() - cpu


def test_short_commands_start_near_the_floor():
    with tempfile.TemporaryDirectory(prefix="sehb-pycache-") as cache:
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["PYTHONPYCACHEPREFIX"] = cache
        measured = {"floor": FLOOR, **REFERENCES, **COMMANDS}
        wall: dict[str, list[float]] = {name: [] for name in measured}
        cpu: dict[str, list[float]] = {name: [] for name in measured}
        for argv in measured.values():  # warm the file cache and fill the bytecode cache
            _run(argv, env)
        for _ in range(ROUNDS):
            for name, argv in measured.items():
                w, c = _run(argv, env)
                wall[name].append(w)
                cpu[name].append(c)
    floor, floor_cpu = statistics.median(wall["floor"]), statistics.median(cpu["floor"])
    print(f"\n{ROUNDS} rounds, medians; load average {os.getloadavg()[0]:.2f}")
    ratios = {}
    for name in measured:
        w, c = statistics.median(wall[name]), statistics.median(cpu[name])
        ratios[name] = w / floor
        print(
            f"{name}: wall {w:.3f} s ({ratios[name]:.2f} times the floor), "
            f"cpu {c:.3f} s ({c / floor_cpu:.2f})"
        )
    for name in TARGETED:
        assert ratios[name] <= TARGET, f"{name} takes {ratios[name]:.2f} times the floor (target {TARGET})"
