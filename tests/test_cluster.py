"""Monte Carlo and tune on a Dask distributed cluster (--scheduler): the same results, bit for
bit, as the local runs of the same seed; without dask, an error naming the extra."""

from __future__ import annotations

import math
import pickle
import sys

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import ROOT, design_for

from dcarc_gen.cli import main
from dcarc_gen.spec import load_spec
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.tune import _Evaluate, tune
from dcarc_gen.verify import cluster
from dcarc_gen.verify.harness import monte_carlo, run_one

distributed = pytest.importorskip("distributed")

FIRST = ROOT / "examples" / "first_order.yaml"
MOTOR = ROOT / "examples" / "linear_motor.yaml"

pytestmark = pytest.mark.usefixtures("shared_sim_cache")


@pytest.fixture(scope="module")
def scheduler():
    """A small in-process cluster (one worker, two threads): its scheduler's address."""
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as lc:
        yield lc.scheduler_address


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b


def _runs_equal(xs, ys) -> None:
    assert len(xs) == len(ys)
    for i, (r, q) in enumerate(zip(xs, ys)):
        assert r.metrics.keys() == q.metrics.keys()
        for k in r.metrics:
            a, b = np.asarray(r.metrics[k], float), np.asarray(q.metrics[k], float)
            assert a.shape == b.shape, (i, k)
            assert all(_same(u, v) for u, v in zip(a.ravel(), b.ravel())), (i, k, a, b)
        assert r.checks == q.checks and r.passed == q.passed, i


def test_monte_carlo_on_a_cluster_is_bit_identical_to_the_local_run(scheduler, monkeypatch):
    d = design_for(str(MOTOR))
    monkeypatch.setattr(cluster, "CHUNK", 2)  # several tasks, completing in any order
    local = monte_carlo(d, 5, duration=0.2, jobs=1, seed=3, progress=False)
    remote = monte_carlo(d, 5, duration=0.2, seed=3, progress=False, scheduler=scheduler)
    _runs_equal(local.results, remote.results)
    assert local.text == remote.text
    # a different seed gives different runs (the comparison can fail)
    other = monte_carlo(d, 5, duration=0.2, jobs=1, seed=4, progress=False)
    assert other.results[0].metrics["V_0"] != local.results[0].metrics["V_0"]


@pytest.mark.slow
def test_process_workers_give_the_same_runs_and_candidates():
    """Workers in their own processes: everything they get is pickled, they design the
    spec themselves (and would compile the simulator where the client's path is absent)."""
    d = design_for(str(MOTOR))
    spec = load_spec(FIRST)
    acc = 0.5 * design_for(str(FIRST)).e1_final_bound
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as lc:
        remote = monte_carlo(d, 3, duration=0.2, seed=8, progress=False,
                             scheduler=lc.scheduler_address)
        b = tune(spec, acc, maxiter=1, popsize=2, seed=2, scheduler=lc.scheduler_address)
    local = monte_carlo(d, 3, duration=0.2, jobs=1, seed=8, progress=False)
    _runs_equal(local.results, remote.results)
    a = tune(spec, acc, maxiter=1, popsize=2, seed=2)
    assert np.array_equal(a.best.x, b.best.x) and a.best.margins == b.best.margins


def test_a_worker_without_the_clients_library_builds_its_own(tmp_path):
    d = design_for(str(MOTOR))
    tasks = [(Scenario(name="mc", theta="random", delta="random", duration=0.1,
                       initial_error=0.0, seed=6).model_dump_json(), i) for i in range(2)]
    lib = tmp_path / "elsewhere" / "libsim.so"          # not on this "worker"
    out = cluster.run_chunk(tasks, d.spec.model_dump_json(), str(lib))
    assert [i for i, _ in out] == [0, 1]
    assert cluster._LIBS[(d.spec.model_dump_json(), str(lib))].is_file()
    # the same scenario through the client's library gives the same run
    _, _, r = run_one(d, Scenario.model_validate_json(tasks[1][0]), 1)
    _runs_equal([out[1][1]], [r])


def test_simulate_cli_runs_on_the_scheduler(scheduler, tmp_path):
    res = CliRunner().invoke(main, ["simulate", str(MOTOR), "--runs", "2", "--duration", "0.2",
                                    "--scheduler", scheduler, "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "Monte Carlo: linear_motor, 2 runs" in res.output
    assert (tmp_path / "monte_carlo.csv").read_text().count("\n") == 3


@pytest.mark.slow  # the Monte Carlo cluster tests stay in the fast subset
def test_tune_on_a_cluster_takes_the_same_steps(scheduler):
    spec = load_spec(FIRST)
    acc = 0.5 * design_for(str(FIRST)).e1_final_bound
    a = tune(spec, acc, maxiter=2, popsize=2, seed=5)
    b = tune(spec, acc, maxiter=2, popsize=2, seed=5, scheduler=scheduler)
    assert a.evaluations == b.evaluations > 0
    assert np.array_equal(a.best.x, b.best.x)
    assert a.best.margins == b.best.margins
    assert a.feasible == b.feasible and a.tradeoff == b.tradeoff
    assert _same(a.best_accuracy, b.best_accuracy)
    assert _same(a.longest_sample_time, b.longest_sample_time)
    # what a process worker receives: the pickled evaluation gives the same candidate
    f = _Evaluate(spec, acc, None, None)
    x = a.search_best.x
    assert pickle.loads(pickle.dumps(f))(x).margins == f(x).margins == a.search_best.margins


def test_scheduler_needs_runs():
    res = CliRunner().invoke(main, ["simulate", str(MOTOR), "--scheduler", "tcp://x:1"])
    assert res.exit_code == 2 and "--scheduler runs a Monte Carlo campaign" in res.output


def test_without_dask_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    with pytest.raises(cluster.ClusterError, match=r"dcarc-gen\[cluster\]"):
        cluster.require()
    res = CliRunner().invoke(main, ["simulate", str(MOTOR), "--runs", "2",
                                    "--scheduler", "tcp://127.0.0.1:1"])
    assert res.exit_code == 2
    assert "pip install 'dcarc-gen[cluster]'" in res.output


def test_an_unreachable_scheduler_is_an_error(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 1.0)
    with pytest.raises(cluster.ClusterError, match="cannot reach a Dask scheduler"):
        cluster.client("tcp://127.0.0.1:9")
