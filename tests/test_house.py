"""The structure the code keeps: a thin command line, short functions, a design resolved once.

Each test reads the package (or runs a command in-process) and fails when the structure it
holds is broken: a command module that grows engine work past the limits, a function past 120
lines, an engine that resolves the spec again instead of taking the design it was handed.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sehb_cli.cli import app

PACKAGE = Path(__file__).resolve().parent.parent / "sehb_cli"
FUNCTION_LIMIT = 120
"""Lines a function of the package may take (its decorators and docstring included)."""


def _functions() -> list[tuple[int, str]]:
    out = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                out.append((lines, f"{path.relative_to(PACKAGE)}::{node.name}"))
    return out


def test_the_command_line_is_thin():
    """cli.py holds the group and its error contract (under 600 lines); a command's module holds
    its options, one engine call and its view, and imports no numerics at its top."""
    assert len((PACKAGE / "cli.py").read_text(encoding="utf-8").splitlines()) < 600
    for path in sorted((PACKAGE / "commands").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        top = {
            alias.name.split(".")[0] if isinstance(node, ast.Import) else (node.module or "").split(".")[0]
            for node in tree.body
            if isinstance(node, (ast.Import, ast.ImportFrom))
            for alias in node.names
        }
        assert not top & {"numpy", "scipy", "numba", "pint", "pydantic"}, (path.name, top)


def test_no_function_is_over_the_limit():
    long = [f"{name} ({lines} lines)" for lines, name in _functions() if lines > FUNCTION_LIMIT]
    assert not long, long


def test_the_function_count_is_read():
    """The reader above sees the package (a test of the test: it cannot pass on an empty walk)."""
    names = {name for _, name in _functions()}
    assert "cli.py::main" in names and "resolved.py::of" in names


def _resolves(monkeypatch, *args: str) -> tuple[int, object]:
    """Run ``sehb ARGS`` in-process and count the calls of sizing.resolve."""
    from sehb_cli import sizing

    calls = []
    original = sizing.resolve

    def counting(spec):
        calls.append(spec)
        return original(spec)

    monkeypatch.setattr(sizing, "resolve", counting)
    result = CliRunner().invoke(app, list(args))
    return len(calls), result


@pytest.mark.parametrize(
    "args",
    [
        ("size", "--json"),
        ("simulate", "--t-end", "0.1 s", "--json"),
        ("stop", "--no-compare", "--speed", "30 km/h", "--json"),
        ("sweep", "--vary", "mu=values(0.3, 0.4)", "--t-end", "0.1 s", "--jobs", "1", "--json"),
        ("sweep", "--vary", "vehicle.mass=values(30 t, 40 t)", "--t-end", "0.1 s", "--jobs", "1", "--json"),
    ],
    ids=lambda a: a[0] if len(a) < 5 or "mu" in a[2] else "sweep-mass",
)
def test_a_command_resolves_the_spec_once(monkeypatch, args):
    """The edge makes one Design of the spec and every engine takes it: the cylinders are chosen
    once per command (a swept spec field is a variant of that design, not resolved again)."""
    count, result = _resolves(monkeypatch, *args)
    assert result.exit_code in (0, 1), result.stderr
    assert count == 1, (args, count)


@pytest.mark.slow
@pytest.mark.parametrize(
    "args",
    [
        ("check-stability", "--json"),
        ("check", "configs/metro-car.toml", "--json"),
        ("tune", "--json"),
        ("fit", "--data", "examples/fig10-events.toml", "--json"),
        ("duty", "examples/metro-car-duty.toml", "--stops", "2", "--json"),
    ],
    ids=lambda a: a[0],
)
def test_a_slow_command_resolves_the_spec_once(monkeypatch, args):
    root = PACKAGE.parent
    count, result = _resolves(monkeypatch, *(str(root / a) if "/" in a else a for a in args))
    assert result.exit_code in (0, 1), result.stderr
    assert count == 1, (args, count)


def test_a_command_reports_only_what_it_compiled(sehb):
    """The compile watch is process-wide (numba's events); a command says "compiled in" only for
    what it compiled itself. In one process, after a command that integrates installed the watch
    and something else compiled, ``size`` (which compiles nothing) said "compiled in 0.0 s"."""
    import numba

    from sehb_cli.commands import frame

    frame.watch_compiles()
    numba.njit(lambda x: x + 1)(1)  # compiled outside any command (not cached: a fresh lambda)
    assert any(w.compiled for w in frame._COMPILE_WATCH)
    run = sehb("size", "--json")
    assert "compiled in" not in run.err and "compiling" not in run.err, run.err


@pytest.mark.slow
def test_the_no_core_modules_run_no_compiled_code(tmp_path):
    """conftest.NO_CORE schedules these modules as one unit because they never run the compiled
    core: run alone with an empty numba cache, they leave it empty."""
    import os
    import subprocess
    import sys

    from conftest import NO_CORE, ROOT

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    paths = [str(ROOT / "tests" / name) for name in sorted(NO_CORE)]
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-n", "0", "-p", "no:cacheprovider", *paths],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stdout[-2000:]
    assert not list(tmp_path.rglob("*.nbi")), sorted(p.name for p in tmp_path.rglob("*.nbi"))[:5]
