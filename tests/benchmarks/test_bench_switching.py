"""Benchmark: the cost of the four seat valves' events against the 4/3 valve, like with like in
one run: the prototype's 5000 N step and its stop from 120 km/h, each kind run twice (the second
timed, the compiled core loaded), and the switching runs' steps split by segment: the short
segments at the events (50 ms or less) against the long holds between them (docs/valves.md, The
cost of the events).

    python -m pytest tests/benchmarks/test_bench_switching.py -m benchmark -s -n 0
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from conftest import ROOT

from sehb_cli import simulate, stop, switching
from sehb_cli.io import load_spec
from sehb_cli.ode import compiled

pytestmark = pytest.mark.benchmark

HOLD = 0.05
"""A segment longer than this is a hold between events, [s]."""


def _specs(tmp_path):
    text = (ROOT / "configs" / "ifas-prototype.toml").read_text(encoding="utf-8")
    path = tmp_path / "switching.toml"
    path.write_text(text.replace("[valve]\n", '[valve]\nkind = "2/2 switching"\n', 1), encoding="utf-8")
    return load_spec().spec, load_spec(path).spec


def _timed(run, spec):
    run(spec)  # the compiled parts loaded
    start = time.perf_counter()
    result = run(spec)
    return result, time.perf_counter() - start


def test_the_switching_events_cost_in_the_holds_not_at_the_restarts(tmp_path, monkeypatch):
    spool, seats = _specs(tmp_path)
    segments: list[tuple[float, int, int]] = []
    solve = compiled.solve

    def recorded(problem, span, *args, **kwargs):
        r = solve(problem, span, *args, **kwargs)
        segments.append((float(r.t_end) - span[0], int(r.nsteps), int(r.nrejected)))
        return r

    monkeypatch.setattr(switching.compiled, "solve", recorded)
    runs = {
        "step to 5000 N": lambda spec: (
            simulate.step_response(spec, simulate.StepOptions(step=5000.0)).integrator
        ),
        "stop from 120 km/h": lambda spec: stop.stop(spec, stop.StopOptions(compare=False)).run.integrator,
    }
    for name, run in runs.items():
        a, wall_a = _timed(run, spool)
        segments.clear()
        b, wall_b = _timed(run, seats)
        seg = np.array(segments[len(segments) // 2 :])  # the timed run's segments
        hold = seg[:, 0] > HOLD
        steps_hold, rejected_hold = seg[hold, 1].sum(), seg[hold, 2].sum()
        print(
            f"\n{name}: 4/3 {a['steps']} steps ({a['rejected']} rejected) {wall_a:.2f} s; "
            f"2/2 {b['steps']} steps ({b['rejected']} rejected) {wall_b:.2f} s, "
            f"ratio {b['steps'] / a['steps']:.1f}; {int(hold.sum())} holds of {len(seg)} segments take "
            f"{steps_hold / seg[:, 1].sum():.0%} of the steps, {rejected_hold / seg[:, 2].sum():.0%} "
            "of the rejections"
        )
        assert steps_hold > 0.6 * seg[:, 1].sum()  # the holds, not the restarts, take the steps
        assert wall_b < 10.0
