"""`sehb sweep`: distributions, statistics, batched runs against single runs, local and Dask."""

from __future__ import annotations

import csv as csv_module
import json
import math

import numpy as np
import pytest
from conftest import ROOT

from sehb_cli import simulate, stability, sweep
from sehb_cli.errors import ExitCode, SpecError
from sehb_cli.io import load_spec
from sehb_cli.sizing import resolve

METRO = ROOT / "configs" / "metro-car.toml"


@pytest.mark.parametrize(
    ("text", "kind", "args"),
    [
        ("mu=uniform(0.3, 0.45)", "uniform", (0.3, 0.45)),
        ("vehicle.mass=grid(10 t, 13.6 t, 5)", "grid", (10e3, 13.6e3, 5.0)),
        ("fluid.air_content=normal(0.01, 0.003)", "normal", (0.01, 0.003)),
        ("controller.gain=values(0.5e-3 1/N, 0.9e-3)", "values", (0.5e-3, 0.9e-3)),
        ("valve.nominal_flow=lognormal(2 l/min, 1.1)", "lognormal", (2e-3 / 60, 1.1)),
        ("mu=triangular(0.3, 0.35, 0.45)", "triangular", (0.3, 0.35, 0.45)),
    ],
)
def test_variations_are_read_in_the_fields_units(text, kind, args):
    v = sweep.parse_variation(text)
    assert v.kind == kind and v.args == pytest.approx(args)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("mu=uniform(0.3)", "expected uniform(low, high)"),
        ("mu uniform(0.3, 0.4)", "expected NAME=DIST"),
        ("mu=gauss(0.3, 0.4)", "expected one of"),
        ("mu=uniform(0.4, 0.3)", "low < high"),
        ("mu=uniform(0.3, 1.4)", "friction coefficient in (0, 1]"),
        ("vehicle.mas=uniform(1 t, 2 t)", "not a spec field"),
        ("vehicle.mass=uniform(10 m, 12 t)", "is a length"),
        ("vehicle.discs=grid(2, 4, 3)", "not a continuous quantity"),
        ("mu=grid(0.3, 0.4, 2.5)", "whole number"),
        ("mu=normal(0.35, 0)", "standard deviation"),
        ("mu=lognormal(0.35, 0.9)", "factor"),
        # low above the mode passed the check (its `not` bound only the first test) and numpy
        # refused it inside the draw: exit 4, "ValueError: left > mode"
        ("mu=triangular(0.45, 0.3, 0.4)", "expected low <= mode <= high"),
        ("mu=triangular(0.3, 0.45, 0.4)", "expected low <= mode <= high"),
    ],
)
def test_bad_variations_name_the_problem(text, message):
    with pytest.raises(SpecError, match=message.replace("(", r"\(").replace(")", r"\)").replace("]", r"\]")):
        sweep.parse_variation(text)


def test_draw_is_seeded_and_grids_are_factorial():
    mu = sweep.parse_variation("mu=uniform(0.3, 0.45)")
    air = sweep.parse_variation("fluid.air_content=normal(0.01, 0.001)")
    a, b, c = (sweep.draw([mu, air], 50, seed) for seed in (7, 7, 8))
    assert a.shape == (50, 2) and np.array_equal(a, b) and not np.array_equal(a, c)
    assert 0.3 <= a[:, 0].min() and a[:, 0].max() <= 0.45
    g1 = sweep.parse_variation("mu=grid(0.3, 0.45, 4)")
    g2 = sweep.parse_variation("controller.gain=values(0.5e-3, 0.7e-3, 0.9e-3)")
    grid = sweep.draw([g1, g2], 999, 0)
    assert grid.shape == (12, 2) and len({tuple(r) for r in grid}) == 12
    with pytest.raises(SpecError, match="combines only with grids"):
        sweep.draw([mu, g2], 10, 0)
    with pytest.raises(SpecError, match="more than once"):
        sweep.draw([mu, mu], 10, 0)


def test_quantiles_need_the_sample_to_support_them():
    assert sweep.supported_quantiles(19) == (0.5,)
    assert sweep.supported_quantiles(20) == (0.05, 0.5, 0.95)
    assert sweep.supported_quantiles(1000) == sweep.QUANTILES


def test_summary_statistics_on_a_known_sample():
    """Synthetic rows: y = 2 x (rho 1), z independent of x, one never-reached value counts as worst."""
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, 200)
    rows = [{"stopping_distance": 2 * v, "mean_deceleration": 1.0 + 0.0 * v} for v in x]
    rows[5]["stopping_distance"] = None
    values = np.column_stack([x, rng.uniform(0, 1, 200)])
    summaries = {s.metric.name: s for s in sweep.summarise(rows, "stop", ["a", "b"], values)}
    dist = summaries["stopping_distance"]
    assert dist.missing == 1 and dist.worst[0] == 5 and math.isinf(dist.maximum)
    assert dist.sensitivity[0][0] == "a" and dist.sensitivity[0][1] > 0.99
    finite = np.delete(2 * x, 5)
    assert dist.quantiles["0.5"] == pytest.approx(
        np.quantile(np.append(finite, np.inf), 0.5, method="inverted_cdf")
    )
    assert dist.mean == pytest.approx(finite.mean())
    assert math.isnan(summaries["mean_deceleration"].sensitivity[0][1])  # a constant has no ranking


def test_batched_chunk_equals_single_runs():
    spec, _ = resolve(load_spec(METRO).spec)
    options = simulate.StepOptions(step=5000.0)
    values = np.array([[0.3, 0.002], [0.45, 0.015]])
    chunk = sweep.Chunk(0, "simulate", spec, options, ("mu", "fluid.air_content"), values)
    rows = sweep.run_chunk(chunk)
    for (mu, air), row in zip(values, rows, strict=True):
        changed = sweep._spec_with(spec, ["fluid.air_content"], [air])
        single = simulate.step_response(
            changed, simulate.StepOptions(step=5000.0, mu=mu, friction="constant")
        )
        for name in ("settling_time", "rise_time_10_90", "overshoot", "final_deviation"):
            assert row[name] == pytest.approx(single.metrics[name], abs=2e-3), name


def test_stability_sweep_equals_check_stability():
    spec, _ = resolve(load_spec(METRO).spec)
    values = np.array([[0.6e-3], [0.9e-3]])
    rows = sweep.run_chunk(sweep.Chunk(0, "stability", spec, None, ("controller.gain",), values, False))
    for (gain,), row in zip(values, rows, strict=True):
        changed = sweep._spec_with(spec, ["controller.gain"], [gain])
        result = stability.check(changed, numerical=False)
        assert row["gain_margin"] == pytest.approx(min(result.margin_min, result.margin_max))


@pytest.mark.heavy(3)
def test_cli_sweep_reports_and_writes_every_sample(sehb, tmp_path):
    out = tmp_path / "samples.csv"
    args = ["sweep", METRO, "--vary", "mu=uniform(0.3, 0.45)", "--vary", "vehicle.mass=uniform(30 t, 40 t)"]
    run = sehb(*args, "--samples", "20", "--chunk-size", "10", "--step", "5000N", "--csv", out, "--json")
    assert run.code == ExitCode.OK, run.err
    doc = json.loads(run.out)
    assert doc["samples"] == 20 and len(doc["rows"]) == 20 and doc["seed"] == 0
    assert "[10/20]" in run.err and "[20/20]" in run.err  # plain progress lines
    overshoot = next(s for s in doc["summary"] if s["metric"] == "overshoot")
    assert set(overshoot["quantiles"]) == {"0.05", "0.5", "0.95"}
    # with the step fixed, the mass does nothing to a step response: mu must drive the overshoot
    assert (
        overshoot["sensitivity"][0]["parameter"] == "mu" and overshoot["sensitivity"][0]["spearman_rho"] > 0.9
    )
    with out.open() as f:
        table = list(csv_module.reader(f))
    assert table[0][:3] == ["sample [1]", "mu [1]", "vehicle.mass [kg]"] and len(table) == 21
    png = tmp_path / "sweep.png"
    text = sehb(*args, "--samples", "8", "--step", "5000N", "--t-end", "0.3 s", "--plot", png)
    assert text.code == ExitCode.OK and "Worst samples" in text.out and "Sensitivity" in text.out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sehb(*args, "--samples", "20", "--csv", out).code == ExitCode.BAD_INPUT  # exists, no --force


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--vary", "mu=uniform(0.3)"), "--vary mu"),
        (("--vary", "mu=uniform(0.3, 0.4)", "--run", "fly"), "--run"),
        ((), "nothing varies"),
        (("--vary", "vehicle.mass=normal(2 t, 10 t)", "--seed", "3"), "vehicle.mass"),
    ],
)
def test_cli_sweep_bad_input(sehb, args, message):
    run = sehb("sweep", METRO, *args, "--samples", "20", "--jobs", "1")
    assert run.code == ExitCode.BAD_INPUT, run.err
    assert message in run.err and "Traceback" not in run.err


@pytest.mark.heavy(4)
def test_dask_cluster_gives_the_local_result(sehb):
    """The same sweep on a local Dask cluster started here: the same chunks, the same numbers."""
    distributed = pytest.importorskip("distributed")
    args = ["sweep", METRO, "--vary", "mu=uniform(0.3, 0.45)", "--samples", "8", "--chunk-size", "4"]
    args += ["--t-end", "0.3 s", "--json"]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote = sehb(*args, "--scheduler", cluster.scheduler_address)
    local = sehb(*args, "--jobs", "1")
    assert remote.code == local.code == ExitCode.OK, remote.err + local.err
    a, b = json.loads(remote.out), json.loads(local.out)
    assert a["executor"].startswith("dask") and b["executor"] == "this process"
    assert a["rows"] == b["rows"] and a["summary"] == b["summary"]


@pytest.mark.slow
def test_thousand_sample_mu_sweep(sehb):
    run = sehb("sweep", "--vary", "mu=uniform(0.3, 0.45)", "--samples", "1000", "--json", timeout=900)
    assert run.code == ExitCode.OK, run.err
    doc = json.loads(run.out)
    assert doc["samples"] == 1000 and "[1000/1000]" in run.err
    settling = next(s for s in doc["summary"] if s["metric"] == "settling_time")
    assert set(settling["quantiles"]) == {f"{q:g}" for q in sweep.QUANTILES}


def test_stop_sweep_over_load_is_load_weighed(sehb):
    """The stop's reference follows each sample's mass: empty and full cars stop alike."""
    run = sehb(
        "sweep",
        METRO,
        "--run",
        "stop",
        "--speed",
        "40 km/h",
        "--vary",
        "vehicle.mass=values(30 t, 40 t)",
        "--json",
    )
    assert run.code == ExitCode.OK, run.err
    rows = json.loads(run.out)["rows"]
    assert [r["values"]["vehicle.mass"] for r in rows] == [30e3, 40e3]
    light, heavy = (r["stopping_distance"] for r in rows)
    # within 2 %: the supporting piston's seal friction, which the measured force leaves out, adds
    # relatively more to the smaller force of the lighter car (it stops 1 % shorter)
    assert light == pytest.approx(heavy, rel=0.02) and light < heavy
    assert rows[1]["energy_per_disc"] / rows[0]["energy_per_disc"] == pytest.approx(40 / 30, rel=0.01)


def test_members_of_a_batch_must_share_the_friction_model():
    """Constant and state-dependent members stack (NaN marks the model in the packed vector); a
    different friction model does not."""
    import dataclasses

    from sehb_cli.model.parameters import batch_key, stack_members
    from sehb_cli.physics.friction import FrictionModel

    spec, _ = resolve(load_spec().spec)
    state_dependent = simulate.step_parameters(spec, simulate.StepOptions(step=5000.0))
    constant = simulate.step_parameters(spec, simulate.StepOptions(step=5000.0, mu=0.3, friction="constant"))
    assert batch_key(state_dependent) != batch_key(constant)
    mixed = stack_members([state_dependent, constant])
    assert np.isnan(mixed.mu[0]) and mixed.mu[1] == 0.3
    other = dataclasses.replace(constant, friction_model=FrictionModel(mu_zero=0.35))
    with pytest.raises(ValueError, match="friction_model differs"):
        stack_members([state_dependent, other])
    stacked = stack_members(
        [constant, simulate.step_parameters(spec, simulate.StepOptions(step=4000.0, mu=0.4))]
    )
    assert (
        stacked.batch == 2 and list(stacked.reference) == [5000.0, 4000.0] and list(stacked.mu) == [0.3, 0.4]
    )


@pytest.mark.parametrize("ties", [False, True])
def test_spearman_agrees_with_scipy(ties):
    """The sensitivity's rank correlation, written with numpy (scipy.stats costs 1 s to import),
    against scipy.stats as the reference, ties included."""
    from scipy.stats import rankdata, spearmanr

    from sehb_cli.sweep import average_ranks, spearman

    rng = np.random.default_rng(7)
    for n in (2, 3, 7, 50):
        x, y = rng.normal(size=n), rng.normal(size=n)
        if ties:
            x, y = np.round(x), np.round(2 * y)
        np.testing.assert_allclose(average_ranks(x), rankdata(x))
        if np.ptp(x) > 0 and np.ptp(y) > 0:
            assert spearman(x, y) == pytest.approx(spearmanr(x, y).statistic, abs=1e-12)
    assert np.isnan(spearman(np.ones(4), np.arange(4.0)))


def test_an_abandoned_pool_leaves_nothing_for_the_exit_to_wake():
    """``abandon`` unregisters the pool's wake-up pipe, which its manager closes: the interpreter's
    exit wrote to it closed on a loaded machine (a traceback after Ctrl-C). It read the manager
    after ``shutdown``, which forgets it, and so never unregistered anything."""
    import concurrent.futures.process as cfp
    from concurrent.futures import ProcessPoolExecutor

    from sehb_cli.sweep import abandon

    pool = ProcessPoolExecutor(2)
    assert pool.submit(pow, 2, 3).result() == 8
    manager = pool._executor_manager_thread
    assert manager in cfp._threads_wakeups
    abandon(pool)
    assert manager not in cfp._threads_wakeups


def test_a_sweep_of_one_sample_reports_it_as_its_own_median(sehb):
    """One sample supports no quantile (the median needs two by the rule of the tails): the
    report's median column raised KeyError '0.5', exit 4. Now the sample itself, exit 0."""
    run = sehb("sweep", "--vary", "mu=values(0.3)", "--jobs", "1", "--t-end", "0.3 s")
    assert run.code in (0, 1) and "Traceback" not in run.err and "internal error" not in run.err
    assert "1 samples of simulate" in run.out and "median" in run.out
