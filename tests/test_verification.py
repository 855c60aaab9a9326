"""Acceptance of the verification harness: runs, theorem checks, backends, comparison, MC."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import IDS, ROOT, design_for, trajectory_of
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
                 "linear_motor_force": 0.008, "pendulum_actuator": 0.01,
                 "linear_motor_envelope": 0.008, "linear_motor_mass": 0.01}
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
                  initial_error=NOMINAL_ERROR[stem], seed=11, reference=trajectory_of(d))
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
                  initial_error=e0, seed=12, reference=trajectory_of(d))
    rs, log, r = run_one(d, sc)
    assert abs(r.signals["e"][0, 0]) == pytest.approx(e0)
    assert r.metrics["final_abs_e1"] < 1e-3 * e0
    assert r.checks["asymptotic_tracking"][0] is True
    # from a perfect start the same design passes the same check, against the same target
    _, log0, r0 = run_one(d, sc.model_copy(update={"initial_error": 0.0}))
    assert abs(r0.signals["e"][0, 0]) < 1e-12
    assert r0.checks["asymptotic_tracking"][0] is True
    assert r0.metrics["asymptotic_target"] == r.metrics["asymptotic_target"]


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


@pytest.mark.slow
def test_comparison_on_the_linear_motor(tmp_path):
    spec = design_for(str(ROOT / "examples" / "linear_motor.yaml")).spec
    base = Scenario(name="cmp", theta="random", delta="random", duration=1.5,
                    initial_error=0.008, seed=3)
    out = compare(spec, base, (0.1, 1.0, 10.0), {"x2": 4e-3}, tmp_path, runs=2)
    rows = out.rows
    for law in ("dcarc", "arc"):
        for noisy in (False, True):
            sel = [r for r in rows if r["law"] == law and r["noise"] == noisy]
            assert sorted(r["gamma_scale"] for r in sel) == [0.1, 0.1, 1.0, 1.0, 10.0, 10.0]
            assert sorted({r["seed"] for r in sel}) == [3, 4]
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
    assert "with noise, RMS tracking error after the transient, DCARC vs ARC:" in out.text
    assert "DCARC vs DRC:" in out.text
    for f in ("comparison.csv", "comparison.png", "report.md"):
        assert (tmp_path / f).stat().st_size > 0
    # every per-Γ verdict agrees with the rule recomputed from the CSV (one row per run)
    with open(tmp_path / "comparison.csv") as fh:
        table = list(csv.DictReader(fh))
    assert len(table) == len(rows) == 7 * 2 * 2
    for noisy in ("False", "True"):
        for key, what in (("rms_e1_after_transient", "RMS tracking error after the "
                           "transient"), ("rms_du", "control chatter (RMS Δu)")):
            for other, oscale in (("arc", None), ("drc", "0.0")):
                line = next(ln for ln in out.text.splitlines()
                            if ln.startswith(f"- {'with' if noisy == 'True' else 'without'} "
                                             f"noise, {what}, DCARC vs {other.upper()}:"))
                for g in ("0.1", "1.0", "10.0"):
                    ratio = np.log(_csv_values(table, "dcarc", g, noisy, key) /
                                   _csv_values(table, other, oscale or g, noisy, key))
                    m, sd = ratio.mean(), ratio.std(ddof=1)
                    clear = abs(m) > 2 * sd and abs(m) > np.log(1.01) and \
                        np.all(np.sign(ratio) == np.sign(m))
                    expect = ("DCARC lower" if m < 0 else f"{other.upper()} lower") if clear \
                        else "no clear winner"
                    assert f"Γ × {float(g):g}: {expect} (" in line, (line, g, m, sd)


def _csv_values(table, law, scale, noisy, key):
    """One metric of a (law, Γ, noise) group of comparison.csv, ordered by seed."""
    sel = sorted((r for r in table if r["law"] == law and r["noise"] == noisy
                  and r["gamma_scale"] == scale), key=lambda r: int(r["seed"]))
    return np.array([float(r[key]) for r in sel])


def _row(law, scale, noisy, seed, value):
    keys = ["max_abs_e1", "max_abs_e1_after_transient", "max_abs_e1_first_second",
            "iae_e1_first_second", "rms_e1_after_transient", "final_abs_e1", "max_abs_u",
            "rms_du", "theta_error_final", "theta_error_rms", "V_0", "V_over_bound_max"]
    row = {"law": law, "gamma_scale": scale, "noise": noisy, "run": seed, "seed": seed}
    row.update({k: value for k in keys})
    row["passed"] = True
    return row


def test_verdict_says_no_clear_winner_inside_the_spread():
    """A 7 % difference of the means inside a run-to-run spread of ±30 % is no win; the
    same 7 % in every paired run is; one run alone never is."""
    from dcarc_gen.verify.harness import comparison_text, paired_verdict

    a = [1.0, 2.0, 3.0]
    b_spread = [0.8, 2.9, 2.9]   # mean 2.2 vs 2.0: DCARC ~9 % lower in the mean
    b_consistent = [1.07, 2.14, 3.21]
    assert paired_verdict(a, b_spread)[0] == 0
    v, text = paired_verdict(a, b_consistent)
    assert v == -1 and text.startswith(f"{(1 / 1.07 - 1) * 100:+.3g} %")
    assert paired_verdict(a[:1], b_consistent[:1])[0] == 0
    assert paired_verdict([1.0, 1.0, 1.0], [1.005, 1.005, 1.005])[0] == 0  # below 1 %
    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    rows = []
    for i in range(3):
        for noisy in (False, True):
            rows += [_row("dcarc", 1.0, noisy, i, a[i]), _row("arc", 1.0, noisy, i,
                                                             b_spread[i]),
                     _row("drc", 0.0, noisy, i, b_consistent[i])]
    text = comparison_text(d.spec, d, rows, {"x2": 1e-3}, 3, [])
    line = next(ln for ln in text.splitlines() if ln.startswith(
        "- without noise, RMS tracking error after the transient, DCARC vs ARC:"))
    assert "no clear winner (Γ × 1: no clear winner" in line
    line = next(ln for ln in text.splitlines() if ln.startswith(
        "- without noise, RMS tracking error after the transient, DCARC vs DRC:"))
    assert "DCARC did better (Γ × 1: DCARC lower" in line
    assert "did better" not in " ".join(ln for ln in text.splitlines() if "vs ARC" in ln)


def test_compare_keeps_every_gain_identical():
    """ARC runs with DCARC's k_s1, Q_ξ, k_0, poles, k_ξ, ε: only the law and Γ differ."""
    from dcarc_gen.verify.harness import gain_differences, law_design

    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    spec = d.spec
    # ARC designed on its own gets another k_s1 and Q_ξ (it needs no δ_φ) ...
    alone, _ = law_design(spec, "arc", 1.0)
    assert alone.gains.gain[0] != pytest.approx(d.gains.gain[0])
    assert "k_s1" in gain_differences(d, alone)
    base = Scenario(name="cmp", theta="random", delta="random", duration=0.2,
                    initial_error=0.002, seed=3)
    out = compare(spec, base, (0.5, 2.0), {"x2": 1e-3}, None, runs=2)
    assert set(out.designs) == {("dcarc", 0.5), ("dcarc", 2.0), ("arc", 0.5), ("arc", 2.0),
                                ("drc", 0.0)}
    gamma = np.array(spec.gamma_vector())
    k = np.array([0.3, -0.2])  # a state where the gains are compared
    for (law, scale), dd in out.designs.items():
        assert dd.law == law
        assert np.array_equal(dd.lin.Q_xi, d.lin.Q_xi) and dd.lin.k0 == d.lin.k0
        assert np.allclose(np.sort_complex(dd.lin.poles), np.sort_complex(d.lin.poles))
        assert np.array_equal(dd.lin.L_xi, d.lin.L_xi)
        assert dd.spec.controller.k_xi == spec.controller.k_xi
        assert dd.spec.controller.epsilon == spec.controller.epsilon
        assert np.allclose(dd.adaptation.gamma, 0.0 if law == "drc" else scale * gamma)
        # the gain the law applies, evaluated by the law itself at one point
        yd = np.zeros(3)
        got = dd.control(0.1, k, [], dd.theta0, yd)["k_s1"]
        assert got == pytest.approx(d.control(0.1, k, [], d.theta0, yd)["k_s1"], rel=1e-12)
        assert gain_differences(d, dd) == []
    # ... and the ARC law adapts with the regressor of the measured state, DCARC with φ_d
    arc = out.designs[("arc", 2.0)].control(0.1, k, [], d.theta0, np.zeros(3))
    dc = out.designs[("dcarc", 2.0)].control(0.1, k, [], d.theta0, np.zeros(3))
    assert not np.allclose(arc["phi_x"], arc["phi_d"])
    assert np.allclose(arc["tau"], arc["phi_x"] * arc["xi"])
    assert np.allclose(dc["tau"], dc["phi_d"] * dc["xi"])
    assert "differs from DCARC" not in out.text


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


def _v_by_hand(d, log):
    """V_ξ = ½ x_ξᵀ P_ξ x_ξ + ½ ξ² [37] for a two-state plant without compensator
    (x_ξ = e_1, ξ = L_ξᵀ e), from the logged true state and the reference."""
    yd = np.array([np.array(d.functions["reference"](t), dtype=float).ravel()
                   for t in log.t])
    e = log.x[:, :2] - yd[:, :2]
    xi = e @ np.asarray(d.lin.L_xi, float)
    return 0.5 * float(d.lin.P_xi[0, 0]) * e[:, 0] ** 2 + 0.5 * xi ** 2


def test_v_over_bound_is_taken_over_positive_time(tmp_path):
    """With V(0) > 0 the ratio is 1 at t = 0 by construction: the report gives the maximum
    over t > 0 (below 1 where the bound holds) and V(0) separately."""
    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    sc = Scenario(name="v0", theta={"b": 1.0, "fc": 0.5, "d": 0.2}, delta="0.15*sin(5*t)",
                  duration=0.5, initial_error=0.005, seed=1)
    rs, log, r = run_one(d, sc)
    V = _v_by_hand(d, log)
    lam, eps = d.lambda_V, d.spec.controller.epsilon
    bound = np.exp(-lam * log.t) * V[0] + eps / lam * (1 - np.exp(-lam * log.t))
    assert V[0] > 0 and V[0] / bound[0] == pytest.approx(1.0)
    assert r.metrics["V_0"] == pytest.approx(V[0], rel=1e-9)
    assert r.metrics["V_over_bound_max"] == pytest.approx(np.max(V[1:] / bound[1:]), rel=1e-9)
    assert r.metrics["V_over_bound_max"] < 1.0
    ok, detail = r.checks["V_bound"]
    assert ok is True and "over t > 0" in detail and "V_ξ(0) = " in detail
    # the files say the same
    spec = tmp_path / "motor.yaml"
    spec.write_text((ROOT / "examples" / "linear_motor.yaml").read_text() + """
scenarios:
  - name: v0
    theta: {b: 1.0, fc: 0.5, d: 0.2}
    delta: "0.15*sin(5*t)"
    duration: 0.5
    initial_error: 0.005
    seed: 1
""")
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["simulate", str(spec), "--out", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads((out / "results.json").read_text())
    m = data["runs"][0]["metrics"]
    assert m["V_0"] == pytest.approx(V[0], rel=1e-9)
    assert m["V_over_bound_max"] == pytest.approx(np.max(V[1:] / bound[1:]), rel=1e-9)
    assert data["theorem"] == "Theorem 3 [38]"
    assert "| V_0 |" in (out / "report.md").read_text()
    assert f"over t > 0 = {np.max(V[1:] / bound[1:]):.4g}" in res.output


def test_theta_error_is_normalised_by_the_box(tmp_path):
    """theta_error on a hand-made log: each parameter's error in units of its box width."""
    from dcarc_gen.verify.metrics import evaluate
    from dcarc_gen.verify.scenarios import ResolvedScenario
    from dcarc_gen.verify.simulate import RunLog

    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    # the example's box: b in [0.5, 2], fc in [0.1, 1], d in [-1, 1] (widths 1.5, 0.9, 2)
    theta = np.array([1.0, 0.5, 0.0])
    hat = np.array([[1.0, 0.5, 0.0], [1.0 + 0.75, 0.5 + 0.45, 0.0 - 1.0]])
    T = d.sample_time
    t = np.array([0.0, T])
    yd = np.array([np.array(d.functions["reference"](tk), dtype=float).ravel() for tk in t])
    log = RunLog(t=t, x=yd[:, :2].copy(), u=np.zeros(1), theta_hat=hat,
                 xc=np.zeros((2, 0)), Delta=np.zeros(2), delta=np.full(2, 0.2),
                 codes=np.zeros(1, dtype=int), noise=np.zeros((2, 2)), backend="c")
    rs = ResolvedScenario(name="hand", theta=theta, delta_expr=0.0, delta_modes=np.zeros(9),
                          x0=yd[0, :2], duration=T, noise_sigma=np.zeros(2), seed=0,
                          substeps=1, transient=0.0)
    r = evaluate(d, rs, log)
    # errors of ½ box width in every parameter: RMS over the parameters = 0.5
    assert r.metrics["theta_error_final"] == pytest.approx(0.5, rel=1e-12)
    assert r.metrics["theta_error_rms"] == pytest.approx(np.sqrt((0 + 0.25) / 2), rel=1e-12)
    # the unnormalised norm would have been √(0.75² + 0.45² + 1²) = 1.33
    assert abs(r.metrics["theta_error_final"] - math.sqrt(0.75 ** 2 + 0.45 ** 2 + 1)) > 0.8


@pytest.mark.parametrize("delta,applies", [("0*x1", True), ("x1 - x1", True), (0.0, True),
                                           ("sin(t) - sin(t)", True),
                                           ("1e-3*sin(t)", False), ("random", False)])
def test_zero_delta_is_recognised_from_the_expression(delta, applies):
    d = design_for(str(ROOT / "examples" / "first_order.yaml"))
    sc = Scenario(name="z", theta="random", delta=delta, duration=2.0, initial_error=0.04,
                  seed=12)
    _, _, r = run_one(d, sc)
    ok, detail = r.checks["asymptotic_tracking"]
    if applies:
        assert ok is not None, detail
        assert detail.startswith("Δ ≡ 0")
    else:
        assert ok is None and detail.startswith("not applicable")


def test_asymptotic_target_does_not_scale_with_the_initial_error():
    """first_order from a perfect start and from 0.04: one target (from the design), both
    pass; with adaptation switched off (Γ ≈ 0) the same check fails."""
    from dcarc_gen.verify.harness import law_design
    from dcarc_gen.verify.metrics import ASYMPTOTIC_FRACTION

    d = design_for(str(ROOT / "examples" / "first_order.yaml"))
    targets = set()
    for e0 in (0.0, 0.04):
        sc = Scenario(name="nd", theta="random", delta=0.0, duration=10.0, initial_error=e0,
                      seed=12)
        _, log, r = run_one(d, sc)
        assert r.valid_scenario
        e1 = np.abs(r.signals["e"][:, 0])
        last = log.t >= 0.8 * log.t[-1]
        assert r.metrics["max_abs_e1_last_fifth"] == pytest.approx(e1[last].max())
        assert r.checks["asymptotic_tracking"][0] is True, r.checks["asymptotic_tracking"]
        assert e1[last].max() <= ASYMPTOTIC_FRACTION * d.e1_final_bound
        targets.add(r.metrics["asymptotic_target"])
    assert targets == {ASYMPTOTIC_FRACTION * d.e1_final_bound}
    frozen, _ = law_design(d.spec, "dcarc", 1e-9)
    _, _, r = run_one(frozen, sc)
    assert r.checks["asymptotic_tracking"][0] is False


def _png_texts(path):
    from PIL import Image

    with Image.open(path) as im:
        return im.info["Title"], im.info["Description"].splitlines()


@pytest.mark.parametrize("stem,theorem", [("pendulum_actuator", "Theorem 4 [56]"),
                                          ("linear_motor", "Theorem 3 [38]"),
                                          ("first_order", "Theorem 2 [9]")])
def test_plots_name_the_theorem_and_the_input(stem, theorem, tmp_path):
    from dcarc_gen.spec import load_spec

    path = ROOT / "examples" / f"{stem}.yaml"
    spec = load_spec(path)
    d = design_for(str(path))
    dyn = spec.plant.input_dynamics
    command = dyn.input if dyn is not None else spec.plant.input
    from dcarc_gen.verify import simulate_scenarios

    sc = Scenario(name="p", theta="random", delta="random", duration=0.2,
                  initial_error=0.002, seed=1)
    out = simulate_scenarios(d, [sc], "c", tmp_path)
    title, texts = _png_texts(tmp_path / "p_V.png")
    assert theorem in title and "over t > 0" in title
    others = {"Theorem 2", "Theorem 3", "Theorem 4"} - {theorem.split(" [")[0]}
    for f in ("p_V.png", "p_error.png", "p_u.png"):
        _, texts = _png_texts(tmp_path / f)
        assert not any(o in t for o in others for t in texts), (f, texts)
    _, texts = _png_texts(tmp_path / "p_error.png")
    assert any(theorem in t for t in texts)
    title, texts = _png_texts(tmp_path / "p_u.png")
    assert command in texts  # the y label of the controller's output
    assert f" {command}" in title
    if dyn is not None:
        assert command != spec.plant.input and spec.plant.input in texts  # u, a state here
        assert "Theorem 4" in title
    assert f"checked against {theorem}" in out.text


def test_compare_with_input_dynamics(tmp_path):
    """pendulum_actuator (input dynamics): DCARC against DRC with identical gains, and the
    report says that ARC has no backstepping form, instead of refusing."""
    from dcarc_gen.verify.harness import shared_gains

    out = tmp_path / "cmp"
    res = CliRunner().invoke(main, ["compare", "pendulum_actuator", "--duration", "0.3",
                                    "--gammas", "1", "--runs", "2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "ARC has no backstepping form here" in res.output
    assert "DCARC vs DRC:" in res.output and "DCARC vs ARC" not in res.output
    with open(out / "comparison.csv") as fh:
        table = list(csv.DictReader(fh))
    assert {r["law"] for r in table} == {"dcarc", "drc"}
    assert len(table) == 2 * 2 * 2
    d = design_for(str(ROOT / "examples" / "pendulum_actuator.yaml"))
    base = Scenario(name="cmp", theta="random", delta="random", duration=0.05,
                    initial_error=0.002, seed=3)
    o = compare(d.spec, base, (1.0,), None, None, runs=1)
    dc, drc = o.designs[("dcarc", 1.0)], o.designs[("drc", 0.0)]
    assert shared_gains(dc) == shared_gains(drc) == shared_gains(d)
    assert dc.backstepping.gains.gain == drc.backstepping.gains.gain
    assert np.all(drc.adaptation.gamma == 0) and np.any(dc.adaptation.gamma > 0)
    verdicts = [ln for ln in o.text.splitlines() if ln.startswith("- ") and "vs DRC" in ln]
    assert len(verdicts) == 8
    assert all("no clear winner (Γ × 1: no clear winner (" in ln and "one run" in ln
               for ln in verdicts)


def test_state_dependent_k_s1_is_said_not_hidden():
    """With δ_φ an expression of the state DCARC's k_s1 varies; a spec's k_s1 is one number,
    so ARC takes DCARC's largest, and the comparison says that the gains differ."""
    from helpers import base_spec, design_of

    from dcarc_gen.verify.harness import _constant_k_s1, gain_differences, law_design

    data = base_spec(2, delta_phi=["1 + 0.5*x1**2", "2"])
    ref = design_of(data)
    lo, hi = ref.gains.gain
    assert hi > lo  # k_s1 of [34] varies with x1
    assert _constant_k_s1(ref) is None
    assert _constant_k_s1(design_for(str(ROOT / "examples" / "linear_motor.yaml"))) == \
        pytest.approx(design_for(str(ROOT / "examples" / "linear_motor.yaml")).gains.gain[0])
    arc, notes = law_design(ref.spec, "arc", 1.0, ref)
    assert arc.spec.controller.k_s1 == pytest.approx(hi)
    assert notes and "varies over the domain" in notes[0]
    assert gain_differences(ref, arc) == ["k_s1"]
