"""Trajectory envelopes (reference: {envelope: ...}, theory §9): the design's bounds over the
envelope against hand derivations, the generated C taking yd in step_k, and the acceptance
of issue 13: a trajectory three times faster than the expression sibling's reference is
tracked within the guaranteed bound by the compiled C; one outside the envelope is flagged
by the scenario check and by the C (FLAG_OUT_OF_ENVELOPE, and ERR_IMPLAUSIBLE beyond the
plausibility limits, the state then unchanged bit for bit)."""

from __future__ import annotations

import ctypes
import json
import math

import casadi as ca
import numpy as np
import pytest
from click.testing import CliRunner
from helpers import ROOT, design_for, generate_into, import_wrapper, to_yaml
from ruamel.yaml import YAML

from dcarc_gen.cli import main
from dcarc_gen.codegen import status
from dcarc_gen.codegen.folder import CodegenError
from dcarc_gen.codegen.render import CConfig, render
from dcarc_gen.design import design
from dcarc_gen.design.report import design_json
from dcarc_gen.errors import SpecError
from dcarc_gen.spec import load_spec, load_spec_text
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.spec.schema import json_schema
from dcarc_gen.verify import simulate, trajectory
from dcarc_gen.verify.harness import run_one

SPEC = ROOT / "examples" / "linear_motor_envelope.yaml"
SIBLING = ROOT / "examples" / "linear_motor.yaml"
# the sibling's reference 0.1 sin(πt)(1 − exp(−4t²)) three times faster, and five times
FAST = "0.1*sin(2*pi*1.5*t)*(1 - exp(-36*t**2))"
TOO_FAST = "0.1*sin(2*pi*2.5*t)*(1 - exp(-100*t**2))"
# y_d'' = -0.1 (14π)² sin(14πt) ≈ 193 > the plausibility limit 10·15 + 1 = 151
IMPLAUSIBLE = "0.1*sin(2*pi*7*t)"


def _data():
    return YAML(typ="safe").load(SPEC.read_text())


def _peaks(f: ca.Function, t1: float) -> np.ndarray:
    ts = np.linspace(0.0, t1, 20001)
    return np.abs(np.array(f.map(ts.size)(ca.DM(ts).T), dtype=float)).max(axis=1)


@pytest.fixture(scope="module")
def d():
    return design(load_spec(SPEC))


# ------------------------------------------------------------------ the spec


def test_envelope_round_trips_and_is_in_the_json_schema(d):
    spec = d.spec
    assert spec.reference_envelope == [(-0.15, 0.15), (-1.2, 1.2), (-15.0, 15.0)]
    assert spec.model_dump()["reference"] == {"envelope": [[-0.15, 0.15], [-1.2, 1.2],
                                                           [-15.0, 15.0]]}
    again = load_spec_text(to_yaml(json.loads(spec.model_dump_json())), "again.yaml")
    assert again.reference_envelope == spec.reference_envelope
    text = json.dumps(json_schema())
    assert "ReferenceEnvelope" in text and "envelope" in json_schema()["$defs"][
        "ReferenceEnvelope"]["properties"]


@pytest.mark.parametrize("envelope,where,words", [
    ([[-0.1, 0.1], [0.5, -0.5], [-5, 5]], "reference.envelope[1]", "must not exceed"),
    ([[-0.1, 0.1], [-0.5, 0.5]], "reference.envelope", "missing y_d^(2)"),
    ([[-0.1, 0.1], [-2.0, 2.0], [-5, 5]], "reference.envelope[1]", "leaves the domain of x2"),
])
def test_bad_envelopes_name_the_field_and_line(envelope, where, words):
    data = _data()
    data["reference"] = {"envelope": envelope}
    with pytest.raises(SpecError) as err:
        load_spec_text(to_yaml(data), "env.yaml")
    text = str(err.value)
    assert where in text and words in text
    assert "env.yaml:" in text  # with its line


def test_scenarios_must_bring_trajectories(tmp_path):
    data = _data()
    del data["scenarios"][0]["reference"]
    with pytest.raises(SpecError, match=r"scenarios\[0\]\.reference.*own trajectory"):
        load_spec_text(to_yaml(data), "env.yaml")
    # no scenarios at all: the spec is fine, simulating it says what is missing
    data = _data()
    del data["scenarios"]
    path = tmp_path / "env.yaml"
    path.write_text(to_yaml(data))
    res = CliRunner().invoke(main, ["simulate", str(path), "--backend", "python"])
    assert res.exit_code == 2
    assert "needs scenarios that bring their own trajectories" in res.stderr
    res = CliRunner().invoke(main, ["simulate", str(path), "--runs", "2"])
    assert res.exit_code == 2 and "own trajectories" in res.stderr


# ------------------------------------------------------------------ the design


def test_bounds_are_taken_over_the_envelope(d):
    """h [14] and ω_a over the envelope, by hand: φ_d = (−y_d', −tanh(y_d'/0.5), −1) is
    largest at |y_d'| = 1.2, so h = θ_M·(1.2, tanh(2.4), 1) + δ and
    ω_a² = Γ_b 1.2² + Γ_fc tanh(2.4)² + Γ_d."""
    theta_M = np.array([1.5, 0.9, 2.0])
    h_hand = float(theta_M @ [1.2, math.tanh(2.4), 1.0]) + 0.2
    assert h_hand <= d.gains.h_upper <= h_hand * 1.06
    assert d.gains.h[1] == pytest.approx(h_hand, rel=1e-9)  # the grid has y_d' = ±1.2
    w_hand = math.sqrt(500 * 1.2 ** 2 + 500 * math.tanh(2.4) ** 2 + 2000)
    assert w_hand <= d.adaptation_rate.omega <= w_hand * 1.06
    np.testing.assert_array_equal(d.reference_peaks, [0.15, 1.2, 15.0])
    assert d.certified
    assert any("envelope" in line for line in d.certificate)
    assert design_json(d)["reference_envelope"] == [[-0.15, 0.15], [-1.2, 1.2], [-15.0, 15.0]]
    # the expression sibling's bounds are smaller: its reference is slower
    sib = design_for(str(SIBLING))
    assert sib.gains.h_upper < d.gains.h_upper
    assert d.gains.gain_T_upper < d.spec.controller.limits.warn_gain_T  # with margin


def test_the_fast_trajectory_is_three_times_faster_than_the_sibling(d):
    sib = design_for(str(SIBLING))
    fast = trajectory.trajectory_function(d, FAST)
    p_fast, p_sib = _peaks(fast, 10.0), _peaks(sib.functions["reference"], 10.0)
    assert p_fast[1] >= 3 * p_sib[1] * 0.999 and p_fast[2] >= 3 * p_sib[2]
    assert np.all(p_fast <= [0.15, 1.2, 15.0])  # and inside the envelope


# ------------------------------------------------------------------ generated C


def test_c_api_takes_yd_and_has_no_reference(d):
    files = render(d, SPEC.read_bytes())
    header = files["dcarc_linear_motor_envelope.h"].decode()
    assert "dcarc_linear_motor_envelope_reference" not in header
    assert "uint64_t k,\n                                       const dcarc_real x[], " \
           "const dcarc_real yd[], dcarc_real *u);" in header
    assert "#define DCARC_LINEAR_MOTOR_ENVELOPE_FLAG_OUT_OF_ENVELOPE 8u" in header
    source = files["dcarc_linear_motor_envelope.c"].decode()
    assert "dcarc_env_hi[DCARC_LINEAR_MOTOR_ENVELOPE_NYD] = { 0.15, 1.2, 15.0 };" in source
    # the plausibility limits: sensor_margin times the envelope's bounds, plus 1
    assert "dcarc_yd_abs[DCARC_LINEAR_MOTOR_ENVELOPE_NYD] = { 2.5, 13.0, 151.0 };" in source
    with pytest.raises(CodegenError, match="--table is not available with a reference "
                       "envelope"):
        render(d, SPEC.read_bytes(), CConfig(table_end=0.01))
    # an expression controller keeps its reference and its step_k(k, x, u)
    sib = render(design_for(str(SIBLING)), SIBLING.read_bytes())["dcarc_linear_motor.h"]
    assert b"void dcarc_linear_motor_reference(" in sib and b"OUT_OF_ENVELOPE" not in sib


def _c_controller(tmp_path, prec="double"):
    _, folder = generate_into(SPEC, tmp_path, prec, rate_check=True)
    mod = import_wrapper(folder)
    return mod, mod.Controller()


@pytest.mark.parametrize("prec", ["double", "single"])
def test_outside_the_envelope_is_flagged_by_the_c(d, tmp_path, prec):
    """Along the five-times-faster trajectory step_k raises FLAG_OUT_OF_ENVELOPE exactly
    where yd leaves the envelope; along the fast one never."""
    mod, c = _c_controller(tmp_path, prec)
    env = np.array(d.model.envelope)
    T = d.sample_time
    for text, some_out in ((FAST, False), (TOO_FAST, True)):
        f = trajectory.trajectory_function(d, text)
        yd0 = np.array(f(0.0), dtype=float).ravel()
        c.init(yd0[:2], yd0)
        seen = []
        for k in range(0, 4000, 7):
            yd = np.array(f(k * T), dtype=float).ravel()
            c.resync()  # the states jump along the trajectory here (7 samples apart)
            c.step_k(k, yd[:2], yd)
            want = bool(np.any(yd < env[:, 0]) or np.any(yd > env[:, 1]))
            got = bool(c.flags & status.FLAG_OUT_OF_ENVELOPE)
            edge = np.min(np.abs(yd[:, None] - env)) <= 1e-5 * np.abs(env).max()
            if not edge:  # (a float yd that close to a bound may round across it)
                assert got == want, (k, yd)
            assert c.out_of_domain == got
            seen.append(got)
        assert any(seen) == some_out


def test_implausible_trajectory_is_refused_and_the_state_kept_bit_for_bit(d, tmp_path):
    mod, c = _c_controller(tmp_path)
    f = trajectory.trajectory_function(d, IMPLAUSIBLE)
    T = d.sample_time
    yd0 = np.array(f(0.0), dtype=float).ravel()
    c.init(yd0[:2], yd0)
    refused = 0
    for k in range(1, 400):
        yd = np.array(f(k * T), dtype=float).ravel()
        for call, arg in ((c.step_k, k), (c.step, k * T)):
            c.state.last_api = 0
            before = bytes(memoryview(c.state))
            if abs(yd[2]) > 151.0:
                with pytest.raises(mod.DcarcError) as err:
                    call(arg, yd[:2], yd)
                assert err.value.code == status.ERR_IMPLAUSIBLE
                assert bytes(memoryview(c.state)) == before
                refused += 1
            else:
                call(arg, yd[:2], yd)
    assert refused > 50
    # NULL yd into step_k: ERR_NULL, the safe u written, the state untouched
    before = bytes(memoryview(c.state))
    u = mod._REAL(123.0)
    x = np.zeros(2, dtype=mod._DTYPE)
    code = c._step_k(ctypes.byref(c.state), ctypes.c_uint64(5), x.ctypes.data_as(mod._PREAL),
                     None, ctypes.byref(u))
    assert code == status.ERR_NULL and u.value == 0.0
    assert bytes(memoryview(c.state)) == before


def test_time_invariant_envelope_covers_every_t_and_a_windowed_one_its_window(d, tmp_path):
    """The example's plant does not depend on t: step_k accepts every k and step raises no
    FLAG_OUT_OF_TIME. With δ(t) the guarantee covers the window only: ERR_RANGE past it."""
    mod, c = _c_controller(tmp_path / "a")
    assert mod.K_RANGE is None
    yd = np.array(trajectory.trajectory_function(d, FAST)(0.0), dtype=float).ravel()
    c.init(yd[:2], yd)
    c.resync()
    c.step_k(2 ** 63, yd[:2], yd)
    c.resync()
    c.step(1.0e6, yd[:2], yd)
    assert c.flags == 0 and not c.out_of_domain
    data = _data()
    data["plant"]["delta"] = "0.2 + 0.01*sin(t)"
    path = tmp_path / "windowed.yaml"
    path.write_text(to_yaml(data))
    dw = design(load_spec(path))
    assert any("over the time window" in line for line in dw.certificate)
    _, folder = generate_into(path, tmp_path / "b", rate_check=True)
    mod = import_wrapper(folder)
    c = mod.Controller()
    c.init(yd[:2], yd)
    k_last = round(d.spec.time_window()[1] / d.sample_time)
    assert (0, k_last) == mod.K_RANGE
    c.resync()
    c.step_k(k_last, yd[:2], yd)
    with pytest.raises(mod.DcarcError) as err:
        c.step_k(k_last + 1, yd[:2], yd)
    assert err.value.code == status.ERR_RANGE
    c.resync()
    c.step(11.0, yd[:2], yd)
    assert c.flags & status.FLAG_OUT_OF_TIME


# ------------------------------------------------------------------ closed loop


def test_three_times_faster_trajectory_tracked_within_the_bound(d):
    """The acceptance run: the compiled C (step with the trajectory's yd) against the true
    plant, a random θ and Δ: V stays below the Theorem 3 bound, and after the transient
    |e_1| is within the guaranteed final bound; the scenario is inside the envelope."""
    sc = Scenario(name="fast", reference=FAST, theta="random", delta="random",
                  initial_error=0.004, duration=2.0, seed=5)
    rs, log, r = run_one(d, sc)
    assert r.valid_scenario, r.violations
    assert r.passed and not np.any(log.codes)
    assert r.metrics["V_over_bound_max"] <= 1.05
    assert r.metrics["max_abs_e1_after_transient"] <= d.e1_final_bound
    # the run followed the fast trajectory, not something slower
    assert np.abs(np.diff(log.x[:, 0])).max() / d.sample_time > 0.9


def test_trajectory_outside_the_envelope_is_flagged_by_the_scenario_check(d):
    sc = Scenario(name="too-fast", reference=TOO_FAST, theta="initial", delta=0.0,
                  duration=1.0, seed=1)
    rs, log, r = run_one(d, sc)
    assert not r.valid_scenario and not r.passed
    lines = [v for v in r.violations if "envelope" in v]
    assert any("y_d^(1) = 1.57" in v and "at t = " in v for v in lines), lines
    assert any("y_d^(2)" in v for v in lines), lines


def test_envelope_violation_is_proved_between_samples(d):
    """A narrow spike between the check's samples: the interval proof finds it."""
    spike = "0.1*sin(2*pi*1.5*t) + 1.0e-3*exp(-((t - 0.50025)/1e-4)**2)"
    dd = trajectory.for_scenario(d, Scenario(reference=spike, duration=1.0))
    out = trajectory.envelope_violations(dd, 1.0)
    assert out and "y_d^(1)" in out[0] and "t = 0.50" in out[0]
    dd = trajectory.for_scenario(d, Scenario(reference=FAST, duration=2.0))
    assert trajectory.envelope_violations(dd, 2.0) == []


def test_c_and_python_backends_identical_through_step_k_with_yd(d):
    """run_c and run_python from sample k0 through step_k with the trajectory's yd: the same
    codes and signals to 1e-12, sensor faults included."""
    dd = trajectory.for_scenario(d, Scenario(reference=FAST, duration=0.2))
    from dcarc_gen.verify.scenarios import resolve

    rs = resolve(Scenario(name="k", reference=FAST, theta="random", delta="random",
                          duration=0.2, seed=3), dd)
    N = round(rs.duration / d.sample_time)
    noise = np.zeros((N + 1, d.nx))
    for k, v in {150: np.nan, 700: 1e300}.items():
        noise[k, k % d.nx] = v
    a = simulate.run_c(dd, rs, noise=noise, k0=1000)
    b = simulate.run_python(dd, rs, noise=noise, k0=1000)
    assert np.array_equal(a.codes, b.codes) and set(np.flatnonzero(a.codes)) == {150, 700}
    for key in ("x", "u", "theta_hat"):
        A, B = getattr(a, key), getattr(b, key)
        assert np.allclose(A, B, rtol=1e-12, atol=1e-12), key


def test_footprint_of_an_envelope_controller_says_why_steps_are_not_emulated(d):
    import shutil

    if shutil.which("arm-none-eabi-gcc") is None:
        pytest.skip("arm-none-eabi-gcc not installed")
    files = render(d, SPEC.read_bytes(), CConfig(precision="single", footprint=True))
    readme = files["README.md"].decode()
    assert "not counted: the emulated steps follow the controller's reference" in readme
    assert "text" in readme  # the footprint itself is measured


def test_feedforward_over_the_envelope_with_an_unknown_inertia():
    """With M·ẋ_2 = u + …, α_a = M̂ y_d'' + b̂ y_d' + f̂_c tanh(y_d'/0.5) + d̂ (theory §10);
    by hand its peak over the envelope × Ω_ϑ is 4·15 + 2·1.2 + 1·tanh(2.4) + 1, and a
    u_limit below it is reported with that number."""
    data = _data()
    data["plant"]["inertia"] = {"name": "M", "min": 2.0, "max": 4.0}
    data["controller"]["gamma"] = {"M": 50, **data["controller"]["gamma"]}
    data["controller"]["u_limit"] = 40
    spec = load_spec_text(to_yaml(data))
    hand = 4 * 15 + 2 * 1.2 + math.tanh(1.2 / 0.5) + 1
    from dcarc_gen.design.envelope import within_envelope_feedforward

    dd = design(spec)
    lo, hi = within_envelope_feedforward(dd.model, dd.adaptation, spec.time_window())
    assert hand <= hi <= hand * (1 + 1e-3) and -hi <= lo <= -hand * (1 - 1e-3) + 0.0
    (warning,) = [w for w in dd.warnings if w.startswith("u_limit = 40")]
    assert f"{hand:.4g}" in warning


@pytest.mark.parametrize("path", sorted((ROOT / "examples").glob("*.yaml")),
                         ids=lambda p: p.stem)
def test_bundled_scenarios_stay_inside_their_envelope(path):
    """Every scenario a bundled envelope example ships is a valid run of it (proved)."""
    d = design(load_spec(path))
    if d.model.envelope is None:
        return
    assert d.spec.scenarios, "an envelope example brings scenarios with trajectories"
    for i, sc in enumerate(d.spec.scenarios):
        dd = trajectory.for_scenario(d, sc, i)
        assert trajectory.envelope_violations(dd, sc.duration) == [], sc.name
