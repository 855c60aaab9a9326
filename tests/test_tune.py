"""Acceptance of `dcarc-gen tune`: certified, sampled-stable designs for a stated accuracy."""

import math

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import ROOT

from dcarc_gen.cli import main
from dcarc_gen.design import design
from dcarc_gen.spec import load_spec, load_spec_text
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.tune import tune, tuned_yaml
from dcarc_gen.verify import run_one

MOTOR = ROOT / "examples" / "linear_motor.yaml"


# every test here runs a tuning search (minutes on 2 cores)
pytestmark = [pytest.mark.usefixtures("shared_sim_cache"), pytest.mark.slow]


def test_tighter_target_gives_a_certified_design_that_tracks(tmp_path):
    bundled = design(load_spec(MOTOR))
    target = 0.25 * bundled.e1_final_bound          # tighter than the bundled design
    out = tmp_path / "tuned.yaml"
    res = CliRunner().invoke(main, ["tune", str(MOTOR), "--accuracy", str(target),
                                    "--u-max", "20", "-o", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    assert "binding" in res.output
    assert (tmp_path / "tuned.png").stat().st_size > 0
    text = out.read_text()
    assert "# Linear motor" in text          # comments kept
    chk = CliRunner().invoke(main, ["check", str(out)])
    assert chk.exit_code == 0 and "Guarantee: CERTIFIED" in chk.output
    d = design(load_spec(out))
    assert d.e1_final_bound <= target
    assert d.gains.gain_T <= 0.5
    # closed loop through the generated C: within the guaranteed figure, under U
    sc = Scenario(name="tuned", theta="random", delta="random", duration=2.0, seed=5)
    _, log, r = run_one(d, sc)
    assert r.passed, r.checks
    assert r.metrics["max_abs_e1_after_transient"] <= d.e1_final_bound
    assert r.metrics["max_abs_u"] <= 20


def test_unreachable_target_is_refused_then_reachable_at_the_suggested_T(tmp_path):
    spec = load_spec(MOTOR)
    target = 2e-5
    res = tune(spec, target)
    assert not res.feasible
    assert res.binding in res.best.margins
    assert math.isfinite(res.best_accuracy) and res.best_accuracy > target
    T_new = res.longest_sample_time
    assert math.isfinite(T_new) and T_new < spec.controller.sample_time
    # the CLI says the same, with exit status 1
    cli = CliRunner().invoke(main, ["tune", str(MOTOR), "--accuracy", str(target), "--quiet",
                                    "--maxiter", "6"])
    assert cli.exit_code == 1
    assert "NO DESIGN: the binding constraint is" in cli.output
    assert "best guaranteed accuracy" in cli.output and "reachable at sample times up to" \
        in cli.output
    # at the suggested sample time the same target is reached
    text = MOTOR.read_text().replace("sample_time: 1.0e-4", f"sample_time: {T_new:.6g}")
    spec2 = load_spec_text(text, "fast.yaml")
    res2 = tune(spec2, target)
    assert res2.feasible, res2.best.margins
    assert res2.design.certified and res2.design.e1_final_bound <= target


def test_tuning_is_deterministic():
    spec = load_spec(MOTOR)
    a = tune(spec, 2e-3, maxiter=4, seed=7)
    b = tune(spec, 2e-3, maxiter=4, seed=7)
    text = MOTOR.read_text()
    assert tuned_yaml(text, a) == tuned_yaml(text, b)
    assert np.array_equal(a.best.x, b.best.x)
