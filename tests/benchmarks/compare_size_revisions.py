"""Before and after: every output of ``sehb size`` from another revision against this tree.

    python tests/benchmarks/compare_size_revisions.py 515ec13

Exports the revision with ``git archive`` into a temporary folder and runs ``sehb size`` in each
tree, as a whole process, on the built-in prototype, on every spec in configs/, examples/ and
tests/data/ (those it refuses as not a spec, train files and fit data, are compared by their
error), and on variants of the prototype that reach the branches the files do not: resolution of
open bores and rods and the errors where none fits, one direction of travel, a double rod, failing
checks with their hints, notices, a friction model without a finite value. Each case runs three
ways: ``--json``, the text report at 120 columns, and ``-o`` (the TOML written). Exit code, stdout,
stderr and the written file must be identical byte for byte; the JSON is byte-identical only if
its keys, their order and every float are. Exit 0 when all are.
"""

from __future__ import annotations

import difflib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROTOTYPE = ROOT / "configs" / "ifas-prototype.toml"

# name: [(old, new), ...] text replacements in the prototype's TOML
VARIANTS: dict[str, list[tuple[str, str]]] = {
    "forward-annulus": [('travel = "both"', 'travel = "forward"')],
    "forward-bore": [
        ('travel = "both"', 'travel = "forward"'),
        ('forward_side = "annulus"', 'forward_side = "bore"'),
    ],
    "double-rod": [('rod_ends = "single"', 'rod_ends = "double"')],
    "open-cylinders": [
        ('bore = "40 mm"', "# bore"),
        ('rod = "25 mm"', "# rod"),
        ('bore = "80 mm"', "# bore"),
        ('rod = "50 mm"', "# rod"),
        ("# adhesion_limit and max_pressure", 'max_pressure = "100 bar"\n#'),
    ],
    "open-rods": [
        ('rod = "25 mm"', "# rod"),
        ('rod = "50 mm"', "# rod"),
    ],
    "failing-limits": [
        ("# adhesion_limit and max_pressure", 'max_pressure = "20 bar"\nadhesion_limit = 0.12\n#'),
        ('spring_force = "1612 N"', 'spring_force = "900 N"'),
        ('stroke = "70 mm"', 'stroke = "3 mm"'),
        ('piston_position = "35 mm"', 'piston_position = "1.5 mm"'),
        ('chamber_volume = "38 ml"', 'chamber_volume = "10 ml"'),
        ("gear_ratio = 1.8", "gear_ratio = 5.0"),
    ],
    "open-support-without-limit": [('bore = "40 mm"', "# bore")],
    "open-support-out-of-series": [
        ('bore = "40 mm"', "# bore"),
        ("# adhesion_limit and max_pressure", 'max_pressure = "1 bar"\n#'),
        ('mass = "13.6 t"', 'mass = "100 t"'),
    ],
    "open-actuator-out-of-series": [('bore = "80 mm"', "# bore"), ('bore = "40 mm"', 'bore = "320 mm"')],
    "rod-as-large-as-bore": [('rod = "25 mm"', 'rod = "40 mm"')],
    "adhesion-below-slope": [("# adhesion_limit and max_pressure", "adhesion_limit = 0.03\n#")],
    "mu-min-above-model": [("mu_min = 0.30 ", "mu_min = 0.40 ")],
    "pads-out-of-range": [('area = "350 cm^2"', 'area = "100 cm^2"')],
    "friction-not-finite": [("intercept_coefficient = -0.428", "intercept_coefficient = 400.0")],
    "no-deceleration": [('deceleration = "1.2 m/s^2"', "# deceleration")],
}


def cases(work: Path) -> list[tuple[str, list[str]]]:
    """(name, spec arguments) of every case: files as they are, variants written into ``work``."""
    files = [
        *sorted((ROOT / "configs").glob("*.toml")),
        *sorted((ROOT / "examples").glob("*.toml")),
        *sorted((ROOT / "tests" / "data").rglob("*.toml")),
    ]
    out: list[tuple[str, list[str]]] = [("(built-in prototype)", [])]
    out += [(str(f.relative_to(ROOT)), [str(f)]) for f in files]
    text = PROTOTYPE.read_text()
    for name, edits in VARIANTS.items():
        edited = text
        for old, new in edits:
            if old not in edited:
                raise SystemExit(f"variant {name}: {old!r} not in {PROTOTYPE.name}")
            edited = edited.replace(old, new)
        path = work / f"variant-{name}.toml"
        path.write_text(edited)
        out.append((f"variant {name}", [str(path)]))
    return out


def run(tree: Path, args: list[str], cwd: Path) -> tuple[int, str, str, str]:
    """(exit code, stdout, stderr, -o file) of ``sehb size ARGS`` run from ``tree``."""
    env = {**os.environ, "PYTHONPATH": str(tree), "COLUMNS": "120", "NO_COLOR": "1"}
    written = cwd / "written.toml"
    written.unlink(missing_ok=True)
    done = subprocess.run(
        [sys.executable, "-m", "sehb_cli", "size", *args], cwd=cwd, env=env, capture_output=True, text=True
    )
    stdout = done.stdout.replace(str(cwd), "<tmp>")
    stderr = done.stderr.replace(str(cwd), "<tmp>")
    return done.returncode, stdout, stderr, written.read_text() if written.exists() else ""


def main(revision: str) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        tmpdir = Path(tmp)
        old = tmpdir / "old"
        old.mkdir()
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", revision, "sehb_cli"], check=True, capture_output=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(old)], input=archive, check=True)
        work = tmpdir / "work"
        work.mkdir()
        compared = refused = differ = 0
        for name, spec in cases(work):
            runs = {
                "--json": [*spec, "--json"],
                "text": spec,
                "-o": [*spec, "-o", str(work / "written.toml")],
            }
            outcomes = {}
            for how, args in runs.items():
                before, after = run(old, args, work), run(ROOT, args, work)
                outcomes[how] = before
                if before != after:
                    differ += 1
                    print(f"DIFFERENT: {name} ({how})")
                    for label, a, b in zip(
                        ("exit", "stdout", "stderr", "-o file"), before, after, strict=True
                    ):
                        if a != b:
                            diff = difflib.unified_diff(
                                str(a).splitlines(), str(b).splitlines(), revision, "tree", lineterm=""
                            )
                            print(f"  {label}:", *list(diff)[:40], sep="\n    ")
            if all(code == 2 for code, *_ in outcomes.values()):
                refused += 1
                print(f"refused with exit 2 (outputs compared): {name}")
            else:
                compared += 1
                codes = sorted({code for code, *_ in outcomes.values()})
                print(f"compared: {name} (exit {codes})")
        print(
            f"{compared} specs sized and {refused} refused, each run three ways: {differ} outputs different"
        )
        return 1 if differ else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    sys.exit(main(sys.argv[1]))
