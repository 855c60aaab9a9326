"""Acceptance of `dcarc-gen tune` (issue 17): certified, sampled-stable designs for a stated
accuracy that pass their own closed-loop runs, meet --u-max on the simulated command,
adapt when Γ is left to tune, explain a backstepping result, and respect a CPU budget.

The fast tests use small budgets (maxiter/popsize) on cheap specs; the full searches on
the bundled examples are marked slow (their times are in BENCHMARKS.md)."""

import math
import shutil

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import ROOT

from dcarc_gen.cli import main
from dcarc_gen.design import design
from dcarc_gen.design.fixed_part import fixed_part
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.spec import load_spec, load_spec_text
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.tune import knobs, report_text, tune, tuned_yaml
from dcarc_gen.tune import search as tune_search
from dcarc_gen.verify import run_one

MOTOR = ROOT / "examples" / "linear_motor.yaml"
FIRST = ROOT / "examples" / "first_order.yaml"
PENDULUM = ROOT / "examples" / "pendulum_actuator.yaml"

pytestmark = [pytest.mark.usefixtures("shared_sim_cache")]

# a regressor scaled by g = 981 (cm/s²): with one Γ for all, θ̂_fc would barely move
GRAVITY = """\
name: gravity_arm
description: A first-order axis whose load regressor is scaled by g = 981 cm/s^2.
plant:
  order: 1
  input: u
  parameters:
    fc: {min: 0.0, max: 0.06, initial: 0.03}
    b: {min: 0.5, max: 1.5, initial: 1.0}
  dynamics: "-b*x1 - fc*981*sin(x1)"
  delta: 0.02
reference: "0.5 + 0.3*sin(2*t)"
domain:
  x1: [0.0, 1.2]
  t: [0, 10]
controller:
  law: dcarc
  sample_time: 1.0e-3
  k_xi: 10
  epsilon: 1.0
  gamma: 0.01
scenarios:
  - {name: run, theta: {fc: 0.06, b: 1.5}, delta: 0.0, duration: 2.0, seed: 1}
"""


def _motion(d, sc):
    """max |θ̂ − θ̂(0)| / box width of one run, per parameter (from the simulated log)."""
    _, log, r = run_one(d, sc)
    width = d.theta_max - d.theta_min
    return np.max(np.abs(log.theta_hat - log.theta_hat[0]), axis=0) / width, r


# ------------------------------------------------------------- fast acceptance tests

def test_tuned_design_passes_its_own_verification():
    spec = load_spec(FIRST)
    target = 0.5 * design(spec).e1_final_bound
    res = tune(spec, target, maxiter=4, popsize=4)
    assert res.feasible, report_text(res, target, None, None)
    assert res.sim is not None and res.sim.passed and res.sim.runs >= 2 + 8  # 3 params
    # the tuned YAML gives the same design, and it passes a fresh run of its own
    text = tuned_yaml(FIRST.read_text(), res)
    d = design(load_spec_text(text, "tuned.yaml"))
    assert d.certified and d.e1_final_bound <= target
    assert math.isclose(d.e1_final_bound, res.design.e1_final_bound, rel_tol=1e-5)  # 6 digits
    _, _, r = run_one(d, Scenario(name="fresh", theta="random", delta="random",
                                  duration=1.0, initial_error=0.02, seed=11))
    assert r.passed, r.checks
    assert r.metrics["max_abs_e1_after_transient"] <= d.e1_final_bound
    # the report puts the simulated figures beside the guarantee
    out = report_text(res, target, None, None)
    assert "peak |u|" in out and "max |e_1| after trans." in out and "nan" not in out


def test_u_max_is_met_by_the_simulated_command():
    spec = load_spec(FIRST)
    target = 0.5 * design(spec).e1_final_bound
    free = tune(spec, target, maxiter=4, popsize=4)
    assert free.feasible
    u_max = 0.8 * free.sim.peak_u          # below what the unconstrained winner commands
    res = tune(spec, target, u_max=u_max, maxiter=4, popsize=4)
    assert res.feasible, report_text(res, target, None, u_max)
    assert res.sim.peak_u <= u_max
    # independently: the corner run with the worst initial error, re-simulated
    d = res.design
    e0 = res.sim.initial_error
    for th in ({"a": 0.2, "c": 0.0, "d": -0.5}, {"a": 1.0, "c": 0.5, "d": 0.5}):
        _, _, r = run_one(d, Scenario(name="corner", theta=th, delta="random",
                                      duration=1.0, initial_error=e0, seed=3))
        assert r.metrics["max_abs_u"] <= u_max and r.passed


def test_simulation_rejects_a_finalist_that_exceeds_u_max(monkeypatch):
    """A finalist whose simulated |u| is above U is rejected and the next one tried."""
    spec = load_spec(FIRST)
    target = 0.5 * design(spec).e1_final_bound
    calls = []
    real = tune_search.closed_loop.check

    def strict_first(d, u_max, e0):
        sim = real(d, u_max, e0)
        calls.append(sim.peak_u)
        if len(calls) == 1:                    # pretend the first one commanded too much
            sim.passed, sim.reason = False, "simulated |u| reaches 1e9 > --u-max 1"
        return sim

    monkeypatch.setattr(tune_search.closed_loop, "check", strict_first)
    res = tune(spec, target, maxiter=4, popsize=4)
    assert len(calls) >= 2 and res.rejected and "closed loop" in res.rejected[0][1]
    assert res.feasible and res.sim.passed


def test_gamma_left_to_tune_moves_the_estimates():
    spec = load_spec_text(GRAVITY + "tune:\n  free: [gamma]\n", "gravity.yaml")
    assert "gamma" in knobs.free_knobs(spec)
    target = design(spec).e1_final_bound
    res = tune(spec, target)
    assert res.feasible, report_text(res, target, None, None)
    d = res.design
    g = dict(zip(d.param_names, d.adaptation.gamma))
    assert g["fc"] < g["b"]                  # scaled by the regressor's magnitude
    moved, r = _motion(d, spec.scenarios[0])   # the spec's own scenario
    assert np.all(moved >= 0.1), moved
    assert r.passed
    # the tuned YAML carries Γ by parameter (and the tune: section)
    again = load_spec_text(tuned_yaml(GRAVITY + "tune:\n  free: [gamma]\n", res), "t.yaml")
    assert np.allclose(again.gamma_vector(), d.adaptation.gamma, rtol=1e-5)
    assert again.tune is not None and again.tune.free == ["gamma"]
    # kept as given, the tiny Γ barely moves θ̂ and the report says how to free it
    kept = load_spec_text(GRAVITY, "gravity.yaml")
    res2 = tune(kept, target)
    assert res2.feasible and "gamma" in res2.kept
    moved2, _ = _motion(res2.design, kept.scenarios[0])
    assert moved2.min() < 0.1        # one Γ for regressors 981 and 1 apart: b barely moves
    assert "tune: {free: [gamma]}" in report_text(res2, target, None, None)


def test_adaptation_too_slow_to_matter_is_reported():
    """At T = 20 ms a 0.2 s run is too short for any γ the sampled loop allows."""
    text = (GRAVITY.replace("sample_time: 1.0e-3", "sample_time: 2.0e-2")
            .replace("duration: 2.0", "duration: 0.2") + "tune:\n  free: [gamma]\n")
    spec = load_spec_text(text, "slow.yaml")
    res = tune(spec, 0.3, maxiter=2, popsize=3, verify=False)
    assert any("adaptation too slow to matter" in n for n in res.notes)
    assert "adaptation" not in res.best.margins       # not a constraint it could meet
    assert "note: adaptation too slow to matter" in report_text(res, 0.3, None, None)


def test_backstepping_spec_gets_a_tuned_or_explained_result():
    spec = load_spec(PENDULUM)
    target = 0.5 * design(spec).e1_final_bound
    res = tune(spec, target, maxiter=2, popsize=2)
    assert {"g_u"} <= set(res.searched)            # the backstepping knob is searched
    text = report_text(res, target, None, None)
    assert "nan" not in text
    if not res.feasible:
        assert "NO DESIGN: the binding constraint is" in text
        assert "epsilon_u" in text or "k_su" in text   # what holds the bound is named


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="no arm-none-eabi-gcc")
def test_cpu_refuses_an_impossible_budget_naming_the_binding_constraint(monkeypatch):
    pytest.importorskip("unicorn")
    counted = []
    real = tune_search.cpu_budget

    def once(*a, **k):
        counted.append(1)
        return real(*a, **k)

    monkeypatch.setattr(tune_search, "cpu_budget", once)
    res = CliRunner().invoke(main, ["tune", str(FIRST), "--accuracy", "0.01", "--quiet",
                                    "--maxiter", "3", "--cpu", "cortex-m0plus",
                                    "--clock", "1e6"])
    assert res.exit_code == 1, res.output
    assert "NO DESIGN: the binding constraint is 'cpu'" in res.output
    assert "does NOT fit" in res.output and "nan" not in res.output
    assert "the sample time must be at least" in res.output
    assert counted == [1]                           # emulated once, not per candidate


def test_unreachable_target_names_finite_numbers_or_a_reason():
    spec = load_spec(FIRST)
    res = tune(spec, 1e-7, maxiter=3, popsize=3, verify=False)
    assert not res.feasible and res.binding in res.best.margins
    text = report_text(res, 1e-7, None, None)
    assert "nan" not in text
    assert math.isfinite(res.best_accuracy) or res.best_accuracy_reason
    assert math.isfinite(res.longest_sample_time) or res.sample_time_reason


def test_fixed_knobs_stay_as_written():
    text = FIRST.read_text() + "tune:\n  fixed: [k_xi]\n"
    spec = load_spec_text(text, "fixed.yaml")
    res = tune(spec, 0.5 * design(spec).e1_final_bound, maxiter=2, popsize=3, verify=False)
    assert res.spec.controller.k_xi == spec.controller.k_xi == 20
    assert "k_xi" in res.kept and "k_xi" not in res.searched
    assert "k_xi: 20 " in tuned_yaml(text, res)


def test_the_shared_fixed_part_gives_the_same_design():
    spec = load_spec(MOTOR)
    fx = fixed_part(spec, DesignOptions())
    a, b = design(spec), design(spec, None, fx)
    assert a.e1_final_bound == b.e1_final_bound and a.certificate == b.certificate
    assert np.array_equal(a.reference_peaks, b.reference_peaks)
    other = load_spec(FIRST)
    with pytest.raises(ValueError, match="another plant"):
        design(other, None, fx)


def test_tuning_is_deterministic():
    spec = load_spec(FIRST)
    a = tune(spec, 0.01, maxiter=3, popsize=3, seed=7, verify=False)
    b = tune(spec, 0.01, maxiter=3, popsize=3, seed=7, verify=False)
    text = FIRST.read_text()
    assert tuned_yaml(text, a) == tuned_yaml(text, b)
    assert np.array_equal(a.best.x, b.best.x)


# ------------------------------------------------------------- long searches

@pytest.mark.slow
def test_tighter_target_gives_a_certified_design_that_tracks(tmp_path):
    bundled = design(load_spec(MOTOR))
    target = 0.25 * bundled.e1_final_bound          # tighter than the bundled design
    out = tmp_path / "tuned.yaml"
    res = CliRunner().invoke(main, ["tune", str(MOTOR), "--accuracy", str(target),
                                    "--u-max", "400", "-o", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    assert "binding" in res.output and "peak |u|" in res.output
    assert (tmp_path / "tuned.png").stat().st_size > 0
    text = out.read_text()
    assert "# Linear motor" in text          # comments kept
    chk = CliRunner().invoke(main, ["check", str(out)])
    assert chk.exit_code == 0 and "Guarantee: CERTIFIED" in chk.output
    d = design(load_spec(out))
    assert d.e1_final_bound <= target
    assert d.gains.gain_T <= 0.5
    sc = Scenario(name="tuned", theta="random", delta="random", duration=2.0, seed=5)
    _, log, r = run_one(d, sc)
    assert r.passed, r.checks
    assert r.metrics["max_abs_e1_after_transient"] <= d.e1_final_bound
    assert r.metrics["max_abs_u"] <= 400


@pytest.mark.slow
def test_unreachable_target_is_refused_then_reachable_at_the_suggested_T():
    spec = load_spec(MOTOR)
    target = 2e-5
    res = tune(spec, target, verify=False)
    assert not res.feasible
    assert res.binding in res.best.margins
    assert math.isfinite(res.best_accuracy) and res.best_accuracy > target
    T_new = res.longest_sample_time
    assert math.isfinite(T_new) and T_new < spec.controller.sample_time
    cli = CliRunner().invoke(main, ["tune", str(MOTOR), "--accuracy", str(target), "--quiet",
                                    "--maxiter", "6"])
    assert cli.exit_code == 1
    assert "NO DESIGN: the binding constraint is" in cli.output
    assert "best guaranteed accuracy" in cli.output and "nan" not in cli.output
    text = MOTOR.read_text().replace("sample_time: 1.0e-4", f"sample_time: {T_new:.6g}")
    res2 = tune(load_spec_text(text, "fast.yaml"), target, verify=False)
    assert res2.feasible, res2.best.margins
    assert res2.design.certified and res2.design.e1_final_bound <= target


@pytest.mark.slow
def test_backstepping_full_search_is_tuned_or_explained():
    spec = load_spec(PENDULUM)
    text = PENDULUM.read_text() + "tune:\n  free: [epsilon_u]\n"
    spec = load_spec_text(text, "pendulum.yaml")
    target = 0.5 * design(spec).e1_final_bound
    res = tune(spec, target)
    assert "epsilon_u" in res.searched
    out = report_text(res, target, None, None)
    assert "nan" not in out
    assert res.feasible or "NO DESIGN: the binding constraint is" in out


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="no arm-none-eabi-gcc")
def test_cpu_budget_that_fits_reports_the_fastest_rate():
    pytest.importorskip("unicorn")
    spec = load_spec(FIRST)
    res = tune(spec, 0.01, maxiter=3, popsize=3, verify=False, cpu="cortex-m4", clock=168e6)
    assert res.feasible and res.cpu is not None and res.cpu.fits
    T = spec.controller.sample_time
    # the fastest rate is budget × clock / cycles, and the spec's rate is below it
    assert res.cpu.fastest_rate == pytest.approx(0.5 * 168e6 / res.cpu.cycles)
    assert res.cpu.fastest_rate >= 1.0 / T
    assert "fastest rate that fits" in report_text(res, 0.01, None, None)
