"""Acceptance of the verification harness: runs, theorem checks, backends, comparison, MC."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import IDS, ROOT, design_for
from scipy.integrate import solve_ivp

from dcarc_gen.cli import main
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import compare, monte_carlo, run_one, simulate
from dcarc_gen.verify.scenarios import resolve

pytestmark = pytest.mark.usefixtures("shared_sim_cache")


def _width(d):
    lo, hi = d.spec.domain[d.model.state_names[0]]
    return hi - lo


# initial position errors that keep each example inside its operating domain (a
# third-order axis turns a position error e0 into accelerations of order e0·|p|²)
INITIAL_ERROR = {"first_order": 0.04, "linear_motor": 0.008, "third_order_integral": 0.004,
                 "linear_motor_force": 0.008, "pendulum_actuator": 0.01}
# the backstepping examples use a k_su far below [55] (not certified): the Theorem 4
# bound then holds for small initial errors only (see test_uncertified_gain_can_break_bound)
NOMINAL_ERROR = {**INITIAL_ERROR, "linear_motor_force": 0.002}


@pytest.mark.parametrize("stem", IDS)
@pytest.mark.parametrize("delta", ["random", "expr"])
def test_nominal_run_stays_below_the_theorem_bound(stem, delta):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    # an explicit Δ: 80 % of δ times a sinusoid in t (|Δ| ≤ δ by construction)
    dexpr = "random" if delta == "random" else \
        f"0.8*({d.spec.plant.delta})*sin(7*t)" if isinstance(d.spec.plant.delta, str) else \
        f"0.8*{d.spec.plant.delta}*sin(7*t)"
    sc = Scenario(name="nominal", theta="random", delta=dexpr, duration=2.0,
                  initial_error=NOMINAL_ERROR[stem], seed=11)
    rs, log, r = run_one(d, sc)
    assert r.valid_scenario, r.violations
    assert np.any(log.Delta != 0)
    assert r.metrics["V_over_bound_max"] <= 1.05
    assert r.checks["V_bound"][0] is True
    assert r.passed
    # after the transient the error is within the guaranteed final accuracy
    assert r.metrics["max_abs_e1_after_transient"] <= d.e1_final_bound


@pytest.mark.parametrize("stem", IDS)
def test_zero_delta_gives_asymptotic_tracking(stem):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    e0 = INITIAL_ERROR[stem]
    sc = Scenario(name="no-delta", theta="random", delta=0.0, duration=10.0,
                  initial_error=e0, seed=12)
    rs, log, r = run_one(d, sc)
    assert abs(r.signals["e"][0, 0]) == pytest.approx(e0)
    assert r.metrics["final_abs_e1"] < 1e-3 * e0
    assert r.checks["asymptotic_tracking"][0] is True


# a whole run through the Python backend takes seconds: one example in the fast subset
BACKEND_CASES = [pytest.param(s, marks=() if s == "first_order" else pytest.mark.slow)
                 for s in IDS]


@pytest.mark.parametrize("stem", BACKEND_CASES)
def test_c_and_python_backends_agree(stem):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    sc = Scenario(name="agree", theta="random", delta="random", duration=1.0,
                  initial_error=0.002 * _width(d), noise={d.model.state_names[-1]: 1e-4}, seed=5)
    rs = resolve(sc, d)
    a = simulate.run(d, rs, "c")
    b = simulate.run(d, rs, "python")
    for key in ("x", "u", "theta_hat", "xc", "Delta", "delta"):
        A, B = getattr(a, key), getattr(b, key)
        assert A.shape == B.shape
        if A.size:
            scale = max(1.0, float(np.max(np.abs(B))))
            assert float(np.max(np.abs(A - B))) <= 1e-9 * scale, key
    assert np.array_equal(a.codes, b.codes)


def test_plant_integration_matches_scipy():
    """The simulator's RK4 + ZOH reproduces an independent ODE solution of the plant."""
    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    sc = Scenario(name="ode", theta={"b": 1.2, "fc": 0.7, "d": -0.3}, delta="0.1*sin(3*t)",
                  duration=0.2, initial_error=0.01)
    rs = resolve(sc, d)
    log = simulate.run(d, rs, "c")
    b, fc, dd = rs.theta
    T = d.sample_time
    x = rs.x0.copy()
    for k in range(0, log.u.size, 97):  # spot-check many samples
        x = log.x[k]
        u = log.u[k]
        f = lambda t, z, u=u: [z[1], -b * z[1] - fc * np.tanh(z[1] / 0.5) - dd
                               + 0.1 * np.sin(3 * t) + u]
        sol = solve_ivp(f, (k * T, (k + 1) * T), x, rtol=1e-12, atol=1e-14)
        assert np.allclose(sol.y[:, -1], log.x[k + 1], rtol=1e-10, atol=1e-13)


def test_comparison_on_the_linear_motor(tmp_path):
    spec = design_for(str(ROOT / "examples" / "linear_motor.yaml")).spec
    base = Scenario(name="cmp", theta="random", delta="random", duration=1.5,
                    initial_error=0.008, seed=3)
    out = compare(spec, base, (0.1, 1.0, 10.0), {"x2": 4e-3}, tmp_path)
    rows = out.rows
    for law in ("dcarc", "arc"):
        for noisy in (False, True):
            sel = [r for r in rows if r["law"] == law and r["noise"] == noisy]
            assert sorted(r["gamma_scale"] for r in sel) == [0.1, 1.0, 10.0]
            for r in sel:
                for key in ("rms_e1_after_transient", "rms_du", "theta_error_final",
                            "theta_error_rms", "max_abs_e1_first_second",
                            "iae_e1_first_second"):
                    assert math.isfinite(r[key]) and r[key] >= 0, (law, key)
    # noise shows up as chatter
    dn = [r for r in rows if r["law"] == "dcarc" and r["noise"]]
    dq = [r for r in rows if r["law"] == "dcarc" and not r["noise"]]
    assert min(r["rms_du"] for r in dn) > 2 * max(r["rms_du"] for r in dq)
    assert "## Verdict" in out.text
    assert "with noise, RMS tracking error after the transient:" in out.text
    assert any(w in out.text for w in ("DCARC did better", "ARC did better"))
    for f in ("comparison.csv", "comparison.png", "report.md"):
        assert (tmp_path / f).stat().st_size > 0


def test_monte_carlo_50_runs_no_violations(tmp_path):
    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    out = monte_carlo(d, 50, duration=1.0, jobs=2, progress=False, out_dir=tmp_path)
    assert len(out.results) == 50
    assert all(r is not None for r in out.results)
    assert sum(r.checks["V_bound"][0] is False for r in out.results) == 0
    assert "bound violations (V > 1.05 × [38]): 0" in out.text
    assert out.passed
    thetas = {round(r.metrics["theta_error_final"], 9) for r in out.results}
    assert len(thetas) > 40  # the runs really are different plants
    assert (tmp_path / "monte_carlo.csv").read_text().count("\n") == 51


def test_scenario_outside_the_spec_is_reported():
    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    sc = Scenario(name="bad-theta", theta={"b": 3.0, "fc": 0.5, "d": 0.0}, duration=0.2)
    _, _, r = run_one(d, sc)
    assert not r.valid_scenario and not r.passed
    assert any("θ_b = 3 lies outside" in v for v in r.violations)
    sc = Scenario(name="big-delta", theta="initial", delta="0.5*sin(10*t)", duration=0.3)
    _, _, r = run_one(d, sc)
    assert not r.passed
    assert any("exceeds δ" in v for v in r.violations)


def test_simulate_command_outputs_and_exit_status(tmp_path):
    spec = tmp_path / "motor.yaml"
    text = (ROOT / "examples" / "linear_motor.yaml").read_text()
    spec.write_text(text + """
scenarios:
  - name: good
    theta: {b: 1.0, fc: 0.5, d: 0.2}
    delta: "0.15*sin(5*t)"
    duration: 0.5
    initial_error: 0.005
  - name: too-large-delta
    theta: initial
    delta: "0.3"
    duration: 0.2
""")
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["simulate", str(spec), "--out", str(out)])
    assert res.exit_code == 1, res.output
    assert "## good: PASS" in res.output
    assert "## too-large-delta: FAIL" in res.output
    assert "INVALID SCENARIO: |Δ| = 0.3 exceeds δ = 0.2" in res.output
    for f in ("report.md", "signals_good.npz", "good_error.png", "good_u.png", "good_theta.png",
              "good_V.png"):
        assert (out / f).stat().st_size > 0, f
    data = np.load(out / "signals_good.npz")
    assert data["x"].shape == (5001, 2) and data["u"].shape == (5000,)
    report = (out / "report.md").read_text()
    assert "![good_error](good_error.png)" in report


def test_scenario_errors_name_field_and_line(tmp_path):
    spec = tmp_path / "motor.yaml"
    text = (ROOT / "examples" / "linear_motor.yaml").read_text()
    spec.write_text(text + "\nscenarios:\n  - name: x\n    duration: -1\n")
    res = CliRunner().invoke(main, ["simulate", str(spec)])
    assert res.exit_code == 2
    line = text.count("\n") + 4
    assert f"{spec}:{line}: scenarios[0].duration" in res.output


def test_noise_is_seeded():
    d = design_for(str(ROOT / "examples" / "first_order.yaml"))
    sc = Scenario(name="n", theta="random", delta="random", duration=0.2, noise={"x1": 1e-3},
                  seed=4)
    a = simulate.run(d, resolve(sc, d))
    b = simulate.run(d, resolve(sc, d))
    assert np.array_equal(a.x, b.x) and np.array_equal(a.noise, b.noise)
    assert np.std(a.noise[:, 0]) == pytest.approx(1e-3, rel=0.1)


def test_uncertified_gain_can_break_the_theorem4_bound():
    """With k_su far below [55], a larger initial error exceeds the bound: the check says so."""
    d = design_for(str(ROOT / "examples" / "linear_motor_force.yaml"))
    assert not d.certified
    sc = Scenario(name="big-error", theta="random", delta="random", duration=1.0,
                  initial_error=0.008, seed=11)
    _, _, r = run_one(d, sc)
    assert r.valid_scenario
    assert r.checks["V_bound"][0] is False
    assert r.metrics["V_over_bound_max"] > 1.05
    assert not r.passed
