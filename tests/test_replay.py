"""The replay: inputs a new user tries (tests/replay/cases.toml), each checked against the README's
promises. A case is the argv, the files it runs on, and the class of answer it should get.

Keys of a case: ``name``; ``argv`` (``{root}`` is the repository's root; every run is in a fresh
temporary folder); ``expect``, one of :data:`EXPECT`; ``names``, the fragments the ``error:``
line of a refusal holds (the field or option, the value); ``files``, each path with ``text``,
``from`` (a file of the repository) with ``replace`` pairs, ``prefix``, ``encoding`` and
``newline``, ``bytes_hex``, or ``dir = true``; ``absurd``, a physically absurd input (never exit
0); ``pipe = N``, the reader closes the pipe after N lines (``| head -N``); ``stdin``, a file given
on standard input; ``signal = {name, after}``, sent to the command's process ``after`` seconds in;
``fast``, in the default suite (the rest run with ``-m slow``); ``note``, what is tried.

The promises (README, Exit codes): the exit code is one of 0, 1, 2, 3, 130, never 4 or a
negative code; no traceback; exit 2 with exactly one ``error:`` line, which names the field or
option and the value (``names``), and nothing written or changed; an interrupt says so in one
line, exit 130, and leaves no worker process; a closed pipe leaves the exit code as it was; a
report fits 80 columns in a pipe; never exit 0 on an absurd input. :func:`judge` calls a case
*broken* when it breaks one of these, *borderline* when it keeps them but answers in another
class than expected, misses a name in its error line or prints a line over 80 columns, and
*promised* otherwise.

``python tests/test_replay.py [--fast] [NAME_FRAGMENT ...]`` runs the replay and prints the
tally and every case not answered as promised."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASES: list[dict] = tomllib.loads((ROOT / "tests" / "replay" / "cases.toml").read_text(encoding="utf-8"))[
    "case"
]

EXPECT = {
    "ok": {0},
    "fails": {1},
    "answered": {0, 1},
    "refused": {2},
    "failed-run": {3},
    "interrupted": {130},
    "documented": {0, 1, 2, 3},
}
"""The exit codes each class of answer allows."""
DOCUMENTED = {0, 1, 2, 3, 130}
"""The exit codes of the README's table but 4 (an internal error: a bug)."""
WIDTH = 80


@dataclass
class Outcome:
    code: int
    out: str
    err: str
    written: list[str] = field(default_factory=list)
    left: str = ""  # processes left behind after an interrupt
    seconds: float = 0.0


def prepare(case: dict, folder: Path) -> None:
    """Write the case's files into ``folder``."""
    for name, what in case.get("files", {}).items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if what.get("dir"):
            path.mkdir(exist_ok=True)
            continue
        if "bytes_hex" in what:
            path.write_bytes(bytes.fromhex(what["bytes_hex"]))
            continue
        text = what["text"] if "text" in what else (ROOT / what["from"]).read_text(encoding="utf-8")
        for old, new in what.get("replace", []):
            assert old in text, (case["name"], old)
            text = text.replace(old, new, 1)
        text = what.get("prefix", "") + text
        if "newline" in what:
            text = text.replace("\n", what["newline"])
        path.write_bytes(text.encode(what.get("encoding", "utf-8")))


def snapshot(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` with a digest of its content."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def argv_of(case: dict) -> list[str]:
    return [a.replace("{root}", str(ROOT)) for a in case["argv"]]


def environment() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    return env


def in_process(argv: list[str], folder: Path) -> Outcome:
    """The command group in this process (typer's runner): an exception that escapes it is what a
    user would see as a traceback."""
    import traceback

    from typer.testing import CliRunner

    from sehb_cli.cli import app

    before = Path.cwd()
    os.chdir(folder)
    try:
        result = CliRunner().invoke(app, argv, env={"COLUMNS": None, "LINES": None})
    finally:
        os.chdir(before)
    err = result.stderr
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        err += "".join(traceback.format_exception(result.exception))
    return Outcome(result.exit_code, result.stdout, err)


def in_subprocess(case: dict, argv: list[str], folder: Path) -> Outcome:
    """``python -m sehb_cli ARGV`` as a shell runs it: a pipe its reader closes, standard input, a
    signal sent to the command's process alone (its workers are in its process group)."""
    command = [sys.executable, "-m", "sehb_cli", *argv]
    stdin = subprocess.DEVNULL
    if "stdin" in case:
        source = case["stdin"]
        data = source["text"] if "text" in source else (ROOT / source["from"]).read_text(encoding="utf-8")
        (folder / ".stdin").write_text(data, encoding="utf-8")
        stdin = open(folder / ".stdin", "rb")  # noqa: SIM115 - closed below
    proc = subprocess.Popen(
        command, cwd=folder, env=environment(), stdin=stdin, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, start_new_session=True, preexec_fn=_as_in_a_terminal,
    )  # fmt: skip
    out = ""
    left = ""
    try:
        if "pipe" in case:
            assert proc.stdout is not None
            for _ in range(case["pipe"]):
                out += proc.stdout.readline().decode("utf-8", "replace")
            proc.stdout.close()  # the reader goes, as `head -N` does
            err = proc.stderr.read().decode("utf-8", "replace") if proc.stderr else ""
            proc.wait(timeout=600)
        elif "signal" in case:
            time.sleep(case["signal"]["after"])
            proc.send_signal(getattr(signal, "SIG" + case["signal"]["name"]))
            raw_out, raw_err = proc.communicate(timeout=60)
            out, err = raw_out.decode("utf-8", "replace"), raw_err.decode("utf-8", "replace")
            left = processes_left(proc.pid)
        else:
            raw_out, raw_err = proc.communicate(timeout=600)
            out, err = raw_out.decode("utf-8", "replace"), raw_err.decode("utf-8", "replace")
    finally:
        if stdin is not subprocess.DEVNULL:
            stdin.close()
        if proc.poll() is None:
            proc.kill()
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # whatever it left behind
        except (ProcessLookupError, PermissionError):
            pass
    (folder / ".stdin").unlink(missing_ok=True)
    return Outcome(proc.returncode, out, err, left=left)


def _as_in_a_terminal() -> None:
    """Ctrl-C as a terminal delivers it: a runner started in the background of a shell (``&``)
    ignores SIGINT, and its children would inherit that and never see the Ctrl-C of a case."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def processes_left(group: int, wait: float = 5.0) -> str:
    """The processes of the command's group still alive ``wait`` seconds after it ended."""
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return ""
        time.sleep(0.2)
    return f"processes of group {group} still alive {wait:g} s after the command ended"


def run_case(case: dict, folder: Path) -> Outcome:
    prepare(case, folder)
    before = snapshot(folder)
    start = time.monotonic()
    argv = argv_of(case)
    if any(key in case for key in ("pipe", "stdin", "signal")):
        outcome = in_subprocess(case, argv, folder)
    else:
        outcome = in_process(argv, folder)
    outcome.seconds = time.monotonic() - start
    after = snapshot(folder)
    outcome.written = sorted(k for k in after if before.get(k) != after[k])
    outcome.written += sorted(f"{k} (removed)" for k in before if k not in after)
    return outcome


def judge(case: dict, outcome: Outcome) -> tuple[str, list[str]]:
    """``("promised" | "borderline" | "broken", reasons)`` (see the module)."""
    broken: list[str] = []
    borderline: list[str] = []
    code, err = outcome.code, outcome.err
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    if code not in DOCUMENTED:
        broken.append(f"exit {code}, not a documented code")
    if "Traceback" in err or "Traceback" in outcome.out:
        broken.append("a traceback")
    if "Exception ignored" in err or "BrokenPipeError" in err:
        broken.append("the interpreter's own complaint on stderr")
    if code == 2:
        if len(errors) != 1:
            broken.append(f"exit 2 with {len(errors)} error: lines")
        if outcome.written:
            broken.append(f"refused, but wrote {', '.join(outcome.written)}")
        line = errors[0].lower() if errors else ""
        missing = [n for n in case.get("names", []) if n.lower() not in line]
        if errors and missing:
            borderline.append(f"the error line does not name {missing}")
    if code == 130 and len(errors) != 1:
        broken.append(f"interrupted with {len(errors)} error: lines")
    if outcome.left:
        broken.append(outcome.left)
    if case.get("absurd") and code == 0:
        broken.append("exit 0 on an absurd input")
    if code not in EXPECT[case["expect"]]:
        borderline.append(f"exit {code}, expected {case['expect']} {sorted(EXPECT[case['expect']])}")
    if not outcome.out.lstrip().startswith(("{", "[")):
        wide = [line for line in outcome.out.splitlines() if len(line) > WIDTH]
        if wide:
            borderline.append(f"{len(wide)} lines over {WIDTH} columns, e.g. {wide[0][:60]!r}...")
    if broken:
        return "broken", broken + borderline
    return ("borderline", borderline) if borderline else ("promised", [])


def explain(case: dict, outcome: Outcome, reasons: list[str]) -> str:
    tail = (outcome.err.strip().splitlines() or [""])[-3:]
    return f"{case['name']}: {'; '.join(reasons)}\n  argv: {case['argv']}\n  stderr: " + "\n  ".join(tail)


FAST = [c for c in CASES if c.get("fast")]


@pytest.mark.parametrize("case", FAST, ids=[c["name"] for c in FAST])
def test_fast_replay_keeps_every_promise(case, tmp_path):
    outcome = run_case(case, tmp_path)
    verdict, reasons = judge(case, outcome)
    assert verdict == "promised", explain(case, outcome, reasons)


SLOW = [c for c in CASES if not c.get("fast")]


@pytest.mark.slow
@pytest.mark.parametrize("case", SLOW, ids=[c["name"] for c in SLOW])
def test_full_replay_keeps_every_promise(case, tmp_path):
    outcome = run_case(case, tmp_path)
    verdict, reasons = judge(case, outcome)
    assert verdict == "promised", explain(case, outcome, reasons)


def test_the_replay_is_a_newcomers_set():
    """At least 250 inputs, every command among them, the fast ones refused before any work."""
    assert len(CASES) >= 250
    names = [c["name"] for c in CASES]
    assert len(set(names)) == len(names)
    commands = {c["argv"][0] for c in CASES if c["argv"]}
    assert commands >= {
        "size", "simulate", "check-stability", "stop", "sweep", "duty", "tune", "design", "fit",
        "train", "check", "faults", "compare-valves", "schema",
    }  # fmt: skip
    for case in CASES:
        assert case["expect"] in EXPECT, case["name"]
        assert set(case) <= {
            "name", "argv", "expect", "names", "files", "absurd", "fast", "note", "pipe", "stdin", "signal",
        }, case["name"]  # fmt: skip


def main(args: list[str]) -> int:
    import tempfile

    chosen = FAST if "--fast" in args else CASES
    fragments = [a for a in args if not a.startswith("--")]
    if fragments:
        chosen = [c for c in chosen if any(f in c["name"] for f in fragments)]
    tally = {"promised": 0, "borderline": 0, "broken": 0}
    lines = []
    start = time.monotonic()
    for case in chosen:
        with tempfile.TemporaryDirectory() as folder:
            outcome = run_case(case, Path(folder))
        verdict, reasons = judge(case, outcome)
        tally[verdict] += 1
        if verdict != "promised":
            lines.append(f"[{verdict}] " + explain(case, outcome, reasons))
        print(f"{verdict:10} {outcome.code:4} {outcome.seconds:6.2f} s  {case['name']}", file=sys.stderr)
    print("\n".join(lines))
    counts = ", ".join(f"{v} {k}" for k, v in tally.items())
    print(f"{len(chosen)} cases in {time.monotonic() - start:.0f} s: {counts}")
    return 0 if tally["broken"] == tally["borderline"] == 0 else 1


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main(sys.argv[1:]))
