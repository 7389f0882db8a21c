"""Benchmark: `sehb fit` of four parameters on a 0.6 s step, started two times off (the target: under
30 s on 2 cores), and the values it gives back against the known ones.

    python -m pytest tests/benchmarks/test_bench_fit.py -m benchmark -s -n 0

Synthetic data: the prototype's step with four values changed, support_force and p_bore sampled
every 2 ms with 1 % Gaussian noise of their range, declared point samples (`lag = 0 ms`: a record
of 2 ms is not passed until its anti-alias lags are declared). The fit runs as `sehb fit` runs a CSV: the step
time fitted on the data's clock (``auto_step``, the CLI's default), each signal's noise estimated,
the continuation, the profiles of each value; it starts from twice the known values and takes 3
starts (the start, then the best of a 32-point screen). Like with like: the time of one model run
of the same step is reported beside it, so the fit's cost reads as model runs; the process's CPU
time beside the wall time (the machine may be shared).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from sehb_cli.fit import FitData, Sensor, Series, fit
from sehb_cli.fitdata import parse_parameter
from sehb_cli.io import load_spec
from sehb_cli.model.brake import INDEX
from sehb_cli.simulate import StepOptions, step_response
from sehb_cli.sweep import _spec_with

pytestmark = pytest.mark.benchmark

KNOWN = {
    "stiffness.calliper_and_disc": 6.0e6,
    "valve.nominal_flow": 5.5 / 6e4,
    "accumulators.high_pressure_precharge": 5.0e5,
    "accumulators.high_pressure_initial": 12.0e5,
}


def test_four_parameters_from_two_times_off():
    spec = load_spec().spec
    truth = step_response(_spec_with(spec, list(KNOWN), list(KNOWN.values())), StepOptions(step=5000.0))
    rng = np.random.default_rng(7)
    series = []
    for name in ("support_force", "p_bore"):
        values = truth.signals[name] if name in truth.signals else truth.states[:, INDEX[name]]
        t, v = truth.t[::20], values[::20]
        series.append(Series(name, t, v + 0.01 * np.ptp(v) * rng.standard_normal(len(v))))
    points = tuple(Sensor(s.signal, known_lag=0.0) for s in series)
    data = FitData(5000.0, 0.6, series=tuple(series), auto_step=True, sensors=points)
    start = _spec_with(spec, list(KNOWN), [2.0 * v for v in KNOWN.values()])
    params = [parse_parameter(n, start) for n in KNOWN]
    began, cpu = time.perf_counter(), time.process_time()
    result = fit(start, params, data, starts=3)
    elapsed, cpu = time.perf_counter() - began, time.process_time() - cpu
    one = time.perf_counter()
    step_response(start, StepOptions(step=5000.0))
    single = time.perf_counter() - one
    print(
        f"\nfit of 4 parameters and the step time: {elapsed:.1f} s ({cpu:.1f} s CPU), "
        f"{result.evaluations} model runs ({single * 1e3:.0f} ms one run)"
    )
    known = {**KNOWN, "step_at": 0.0}
    for p in result.parameters:
        print(f"  {p.name}: {p.value:.4g} in [{p.ci95[0]:.4g}, {p.ci95[1]:.4g}], known {known[p.name]:.4g}")
    assert cpu < 60.0
    assert result.explained
    for p in result.parameters:
        assert p.ci95[0] <= known[p.name] <= p.ci95[1] or not result.passed, p.name
