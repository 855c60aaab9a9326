"""Acceptance: gains the sampled loop cannot bear are refused; the examples pass."""

import math

import numpy as np
import pytest
from helpers import design_of

from dcarc_gen.design import design
from dcarc_gen.design.linear import sampled_loop
from dcarc_gen.design.report import fastest_pole_T
from dcarc_gen.errors import SpecError
from dcarc_gen.spec import load_spec


def motor(v_s: float, **ctrl):
    c = {"sample_time": 1e-4, "poles": [-40.0], "k_xi": 40.0, "epsilon": 0.01,
         "gamma": 10.0}
    c.update(ctrl)
    return {"name": "motor", "plant": {
        "states": ["x1", "x2"],
        "parameters": {"b": {"min": 0.5, "max": 2.0}, "fc": {"min": 0.1, "max": 1.0},
                       "d": {"min": -1.0, "max": 1.0}},
        "dynamics": f"-b*x2 - fc*tanh(x2/{v_s}) - d", "delta": 0.2},
        "reference": "0.1*sin(t)", "domain": {"x1": [-0.2, 0.2], "x2": [-1, 1]},
        "controller": c}


def test_sharp_friction_is_refused_with_numbers_and_hint():
    with pytest.raises(SpecError) as err:
        design_of(motor(0.0002))
    msg = str(err.value)
    assert "controller.sample_time" in msg
    assert "diverges" in msg and "× T" in msg
    assert "smoother model" in msg and "shorter sample time" in msg
    # the numbers: δ_φ,2 = 2 + 1/0.0002 = 5002, δ_x = 40·5002; with the balanced
    # Q_ξ, k_s1 = k_ξ + δ_ξ + δ_x·√‖B_ξᵀP_1‖ = 40 + 5002 + 200080/√80
    k = float(msg.split("k_s1 up to ")[1].split(",")[0])
    assert k == pytest.approx(40 + 5002 + 200080 / math.sqrt(80), rel=1e-3)


def test_unit_q_makes_the_same_plant_unbearable():
    """Theory §6: with Q_ξ = I, k_0 = ½ a tanh(v/0.01) friction asks for a huge k_s1."""
    d = design_of(motor(0.01))  # the balanced default Q_ξ copes
    assert d.gains.gain_T < 0.5
    with pytest.raises(SpecError) as err:
        design_of(motor(0.01, Q_xi=1.0, k0=0.5))
    k = float(str(err.value).split("k_s1 up to ")[1].split(",")[0])
    assert k == pytest.approx(40 + 102 + (40 * 102) ** 2 / (2 * 0.5), rel=1e-3)


def test_smooth_friction_passes():
    d = design_of(motor(0.5))
    assert d.certified
    assert d.gains.gain_T < 0.5


def test_constant_gain_checked_against_34():
    low = design_of(motor(0.5, k_s1=30.0))
    assert not low.certified
    assert any("NOT certified" in line for line in low.certificate)
    high = design_of(motor(0.5, k_s1=100.0))
    assert high.certified
    need = high.gains.required[1]
    # [34] by hand: δ_φ = [0, 2 + 1/0.5] = [0, 4]; δ_ξ = 4; δ_x = 4·‖l‖ = 160
    q = high.lin.Q_xi[0, 0]
    assert need == pytest.approx(40 + 4 + 160 ** 2 / (2 * high.lin.k0), rel=1e-9)
    assert high.lin.k0 == pytest.approx(q / 2)


def test_explicit_gain_too_large_for_sampling_is_refused():
    with pytest.raises(SpecError) as err:
        design_of(motor(0.5, k_s1=3.0e4))
    assert "controller.k_s1" in str(err.value)


def test_spectral_radius_matches_simulation():
    """The sampled-loop matrix predicts the growth of a simulated linear error loop."""
    d = design_of(motor(0.5))
    T = d.sample_time
    for gain in (100.0, 19000.0, 21000.0):
        M = sampled_loop(d.lin, T).matrix(gain)
        rho = sampled_loop(d.lin, T).spectral_radius(gain)
        # simulate the continuous chain with ZOH by fine RK4 and compare one sample
        z = np.array([1e-3, -2e-3])
        lin = d.lin
        w = -(gain * lin.L_xi + np.concatenate([[0.0], lin.l]) +
              np.concatenate([(lin.B_xi.T @ lin.P_xi).ravel(), [0.0]])) @ z
        e = z.copy()
        h = T / 200
        for _ in range(200):
            f = lambda v, w=w: np.array([v[1], w])
            k1 = f(e)
            k2 = f(e + h / 2 * k1)
            k3 = f(e + h / 2 * k2)
            k4 = f(e + h * k3)
            e = e + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        assert np.allclose(M @ z, e, rtol=1e-9, atol=1e-15)
        assert (rho < 1) == (gain < d.gains.gain_bearable)


def test_examples_pass_with_margin(example_path):
    d = design(load_spec(example_path))
    g = d.gains
    # the normal-form examples are certified; the backstepping ones honestly are not ([55])
    assert d.certified == (d.backstepping is None)
    assert g.gain_T < 0.25, g.gain_T
    assert g.rho_at_max < 1 and g.rho_at_min < 1
    assert math.isfinite(g.gain_bearable) and g.gain_bearable > 4 * g.gain_total[1]
    assert fastest_pole_T(d) < d.spec.controller.limits.warn_pole_T
    if d.backstepping is not None:
        r = d.backstepping.gains
        assert r.gain_T < 0.25, r.gain_T
        assert r.rho_at_max < 1
