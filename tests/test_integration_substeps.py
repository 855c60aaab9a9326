"""The integration budget of the closed-loop harness (dcarc_gen/verify/integration.py):
the fewest RK4 substeps with h·ρ ≤ 0.02, checked against a run with 20 substeps."""

from __future__ import annotations

import numpy as np
import pytest

from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import integration, simulate
from dcarc_gen.verify.scenarios import resolve
from tests.helpers import IDS, ROOT, design_for, trajectory_of

FINE = 20          # substeps per sample of the reference run
BUDGET = 1e-6      # of the domain's width, per state


def _scenario(d, **kw) -> Scenario:
    return Scenario(name="budget", theta="random", delta="random", seed=3, duration=0.5,
                    reference=trajectory_of(d), **kw)


def test_linear_motor_rate_bound_is_the_hand_derivation():
    # x2' = -b x2 - fc tanh(x2/0.5) - d + δ s: the rows of ∂ẋ/∂x are (0, 1) and
    # (0, -b - 2 fc sech²(x2/0.5)), so L = max(1, b_max + 2 fc_max) = 2 + 2·1 = 4
    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    assert integration.plant_lipschitz(d) == pytest.approx(4.0, rel=1e-12)


def test_rate_bound_is_an_upper_bound_of_sampled_jacobians():
    import casadi as ca

    d = design_for(str(ROOT / "examples" / "pendulum_actuator.yaml"))
    lip = integration.plant_lipschitz(d)
    m = d.model
    rs = resolve(_scenario(d), d)
    f = simulate.plant_function(d, *((rs.delta_expr,) if not isinstance(rs.delta_expr, tuple)
                                     else rs.delta_expr))
    x = ca.SX.sym("x", f.size1_in(1))
    jac = ca.Function("j", [x], [ca.jacobian(f(0.3, x, 0.0, rs.theta, rs.delta_modes)[0], x)])
    names = list(m.state_names) + [d.spec.plant.input]
    lo = np.array([d.spec.domain[n][0] for n in names])
    hi = np.array([d.spec.domain[n][1] for n in names])
    rng = np.random.default_rng(0)
    worst = max(np.abs(np.array(jac(lo + (hi - lo) * rng.random(len(names))))).sum(1).max()
                for _ in range(200))
    assert 0 < worst <= lip


def test_explicit_substeps_and_user_delta_keep_their_number(monkeypatch):
    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    assert resolve(_scenario(d), d).substeps == 1
    assert resolve(_scenario(d, substeps=7), d).substeps == 7
    assert resolve(_scenario(d).model_copy(update={"delta": "0.1*sin(50*t)"}), d).substeps == 10
    # a faster plant needs more: h·ρ ≤ 0.02 with T = 1e-4 s and ρ = 1000 /s is 5 substeps
    monkeypatch.setattr(integration, "plant_lipschitz", lambda design: 1000.0)
    assert resolve(_scenario(d), d).substeps == 5
    monkeypatch.setattr(integration, "plant_lipschitz", lambda design: 1e6)
    assert resolve(_scenario(d), d).substeps == 10   # never more than the old default
    monkeypatch.setattr(integration, "plant_lipschitz", lambda design: None)
    assert resolve(_scenario(d), d).substeps == 10   # no bound: the old default


FAST = ["linear_motor", "pendulum_actuator", "third_order_integral"]


@pytest.mark.parametrize("stem", [s if s in FAST else pytest.param(s, marks=pytest.mark.slow)
                                  for s in IDS])
def test_auto_substeps_within_budget_of_a_finer_run(stem, shared_sim_cache):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    auto = resolve(_scenario(d), d)
    fine = resolve(_scenario(d, substeps=FINE), d)
    assert auto.substeps < FINE
    a = simulate.run_c(d, auto)
    b = simulate.run_c(d, fine)
    assert np.array_equal(a.codes, b.codes)
    names = list(d.model.state_names) + ([d.spec.plant.input] if d.model.u is not None else [])
    width = np.array([d.spec.domain[n][1] - d.spec.domain[n][0] for n in names])
    err = np.max(np.abs(a.x - b.x), axis=0) / width
    assert np.all(err < BUDGET), (stem, auto.substeps, err)
    assert np.any(err > 0)  # two different integrations, not one run twice
