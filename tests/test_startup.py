"""What the start-up of a short command leaves out, and that leaving it out changes nothing.

The speed itself is measured in tests/benchmarks/test_bench_startup.py; these tests hold the
structure it rests on: a spec section's own validator is built only when a section is validated
on its own (a spec validates through :class:`sehb_cli.spec.Spec`, which holds every section's
schema), and such a section validates, converts and refuses exactly as inside a spec.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from pydantic import ValidationError

from sehb_cli import spec as spec_module
from sehb_cli.io import load_spec

ROOT = Path(__file__).resolve().parents[1]


def test_loading_a_spec_builds_no_section_validator_and_no_toml_writer():
    """In a fresh interpreter, ``sehb size --json`` on the prototype: the spec is validated (the
    report is printed), yet no section's own validator was built and tomli_w was not imported."""
    code = (
        "import sys\n"
        "sys.argv = ['sehb', 'size', '--json']\n"
        "from sehb_cli.cli import main\n"
        "try:\n    main()\nexcept SystemExit as exc:\n    assert exc.code in (0, 1), exc.code\n"
        "from sehb_cli import spec\n"
        "built = [n for n, c in spec.SECTIONS.items() if c.__pydantic_complete__]\n"
        "print(built, 'tomli_w' in sys.modules, file=sys.stderr)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert '"passed"' in run.stdout
    assert run.stderr.strip().splitlines()[-1] == "[] False", run.stderr


def test_a_section_validated_alone_converts_units_as_in_a_spec():
    whole = load_spec().spec
    alone = spec_module.Wheel.model_validate({"diameter_new": "920 mm", "diameter_worn": "0.84 m"})
    assert alone.diameter_new == pytest.approx(0.92, rel=1e-15)
    assert alone.diameter_worn == pytest.approx(0.84, rel=1e-15)
    # the prototype's own section, validated again alone, is equal to the one inside the spec
    again = spec_module.Wheel.model_validate(whole.wheel.model_dump())
    assert again == whole.wheel


def test_a_section_validated_alone_refuses_as_in_a_spec():
    with pytest.raises(ValidationError) as refused:
        spec_module.Wheel.model_validate({"diameter_new": 0.8, "diameter_worn": 0.9})
    assert "diameter_worn 0.9 m is larger than diameter_new 0.8 m; a worn wheel is smaller" in str(
        refused.value
    )
    with pytest.raises(ValidationError) as out_of_range:
        spec_module.Vehicle.model_validate(
            {"mass": "1 g", "max_speed": 30, "discs": 8, "rotary_inertia_factor": 1.1, "travel": "both"}
        )
    (error,) = out_of_range.value.errors()
    assert error["loc"] == ("mass",) and error["type"] == "greater_than_equal"
    with pytest.raises(ValidationError) as unknown:
        spec_module.Pads.model_validate({"area": 0.02, "thickness": 0.02, "lining_modulus": 1e9, "colour": 1})
    assert [e["type"] for e in unknown.value.errors()] == ["extra_forbidden"]


def test_a_section_is_frozen_whether_validated_alone_or_in_a_spec():
    whole = load_spec().spec
    alone = spec_module.Wheel.model_validate(whole.wheel.model_dump())
    for section in (whole.wheel, alone):
        with pytest.raises(ValidationError):
            section.diameter_new = 1.0  # type: ignore[misc]
