"""The README's first commands as a newcomer pipes them (a CI log, `| less`): 80 columns unless
COLUMNS says otherwise, no line longer, and each ends as the README says it does."""

from __future__ import annotations

import os
import re
import shlex
import subprocess

import pytest
from conftest import ROOT, run_in_process, run_sehb

EXPENSIVE = ("tune", "design")


def first_commands() -> list[list[str]]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## First commands", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```sh\n(.*?)```", section, flags=re.S)
    assert block is not None
    return [shlex.split(line, comments=True)[1:] for line in block.group(1).splitlines() if line.strip()]


def params() -> list:
    return [
        pytest.param(
            args,
            id=" ".join(args),
            # the gate over configs/ runs in CI after the suite anyway (.ci/run); its width: test_terminal
            marks=[pytest.mark.slow]
            if args[0] in EXPENSIVE or args[:2] == ["check", "configs/"]
            else [pytest.mark.xdist_group("prototype-stability")]  # the prototype checked once (conftest)
            if args == ["check-stability"]
            else [pytest.mark.xdist_group("minimal-stability")]  # as the test below, on its worker
            if args == ["check", "examples/metro-car-minimal.toml"]
            else [pytest.mark.heavy(4)]  # a fit of its own
            if args[0] == "fit"
            else [],
        )
        for args in first_commands()
    ]


def piped(
    args: list[str], tmp_path, columns: str | None = None, process: bool = False
) -> subprocess.CompletedProcess:
    """``sehb ARGS`` from the repository root with stdout and stderr piped; outputs into tmp_path.
    In this process through the command group (its stdout is a pipe there too), or with
    ``process`` as a shell runs it."""
    args = [str(tmp_path / a) if i and args[i - 1] in ("-o", "--output") else a for i, a in enumerate(args)]
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    if columns is not None:
        env["COLUMNS"] = columns
    if process:
        return run_sehb(args, cwd=ROOT, env=env, timeout=1800)
    saved = dict(os.environ)
    os.environ.clear()
    os.environ.update(env)
    try:
        run = run_in_process(args, ROOT)
    finally:
        os.environ.clear()
        os.environ.update(saved)
    return subprocess.CompletedProcess(args, run.code, run.out, run.err)


def test_the_first_commands_are_the_readme_s():
    names = [args[0] for args in first_commands()]
    assert names[:3] == ["size", "check", "simulate"] and "tune" in names and "design" in names


@pytest.mark.parametrize("args", params())
def test_no_line_of_a_first_command_is_over_80_columns(args, tmp_path):
    run = piped(args, tmp_path)
    assert run.returncode in (0, 1), run.stderr
    streams = [run.stderr] if "--json" in args else [run.stdout, run.stderr]  # JSON is not wrapped
    for text in streams:
        long = [line for line in text.splitlines() if len(line) > 80]
        assert not long, "\n".join(long)


def test_columns_widens_a_pipe(tmp_path):
    wide = piped(["size", "examples/metro-car-minimal.toml"], tmp_path, columns="140", process=True)
    assert max(len(line) for line in wide.stdout.splitlines()) > 80


@pytest.mark.xdist_group("minimal-stability")  # the example checked once (conftest)
def test_the_minimal_example_passes_the_gate_and_the_readme_says_what_simulate_does(tmp_path):
    """The README's finding, as the commands give it: the minimal example passes `sehb check`; the
    README says whether the prototype's step at the paper's gain exits 1 (its sentence is
    regenerated from the tool, docs/regenerate.py)."""
    assert piped(["check", "examples/metro-car-minimal.toml"], tmp_path).returncode == 0
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    finding = readme.split("<!-- generated: prototype-finding -->", 1)[1].split("<!-- end generated -->")[0]
    simulate = piped(["simulate", "--step", "5000N"], tmp_path)
    said = " ".join(finding.split())
    assert ("`sehb simulate --step 5000N` exits 1" in said) == (simulate.returncode == 1)
    assert ("and exits 0" in said) == (simulate.returncode == 0)
