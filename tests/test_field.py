"""The generated controller in the field: init validated like step, a state init never
accepted refused, time from the sample count (a week at 10 kHz in single precision), the
fast-math guard, the out-of-domain flag, the configurable safe output, the driver's
checks and the DCARC_DIAG diagnostics.

Expected values come from the documented contract (status 5 for implausible, 6 for a state
init never accepted, flag bit 1 outside the domain, 2 past the time window, 4 saturated),
from the spec (domain, plausibility box recomputed here) and from the design's CasADi
functions, never from the generated code under test.
"""

from __future__ import annotations

import copy
import ctypes
import dataclasses
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest
from helpers import ROOT, design_for, design_of, generate_into, import_wrapper, to_yaml
from ruamel.yaml import YAML

from dcarc_gen.codegen import CConfig, build, generate, render
from dcarc_gen.codegen.render import float_t_stall
from dcarc_gen.errors import SpecError
from dcarc_gen.spec import load_spec_text
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import simulate
from dcarc_gen.verify.scenarios import resolve

SERVO = ROOT / "examples" / "firmware" / "servo.yaml"
WEEK = 6_048_000_000          # samples in one week at 10 kHz
ERR_INPUT, ERR_RANGE, ERR_IMPLAUSIBLE, ERR_UNINIT = 2, 4, 5, 6
FLAG_DOMAIN, FLAG_TIME, FLAG_SATURATED = 1, 2, 4
PRECISIONS = ["double", "single"]


def _state_bytes(c):
    return bytes(ctypes.string_at(ctypes.addressof(c.state), ctypes.sizeof(c.state)))


def _yaml_data(path):
    return YAML(typ="safe").load(path.read_text())


def _variant(tmp_path, base, edit, name):
    """A spec file derived from ``base`` by ``edit(data)``: (design, spec path)."""
    data = _yaml_data(base)
    data["controller"].setdefault("limits", {})["sensor_rate_margin"] = None  # unrelated inputs
    edit(data)
    data["name"] = name
    path = tmp_path / f"{name}.yaml"
    path.write_text(to_yaml(data))
    return design_of(data), path


def _gen(d, path, out, prec="double", table=None):
    folder = generate(d, path.read_bytes(), out, CConfig(precision=prec, table_end=table))
    return import_wrapper(folder)


def _ref(d, t):
    return np.array(d.functions["reference"](t), dtype=float).ravel()


# ---------------------------------------------------------------------- item 1: init, misuse

@pytest.mark.parametrize("prec", PRECISIONS)
def test_implausible_init_is_refused_and_leaves_the_state(prec, tmp_path):
    """third_order_integral: x0[0] = 1e30 was accepted and gave u ~ 1.9e36 for ever."""
    spec = ROOT / "examples" / "third_order_integral.yaml"
    d, folder = generate_into(spec, tmp_path, prec)
    mod = import_wrapper(folder)
    c = mod.Controller()
    yd0 = c.reference(0.0)
    fresh = _state_bytes(c)
    bad = np.zeros(d.nx)
    bad[0] = 1e30
    with pytest.raises(mod.DcarcError) as err:
        c.init(bad, yd0)
    assert err.value.code == ERR_IMPLAUSIBLE and _state_bytes(c) == fresh
    with pytest.raises(mod.DcarcError) as err:  # still not initialised: step refuses
        c.step(0.0, np.zeros(d.nx), yd0)
    assert err.value.code == ERR_UNINIT and _state_bytes(c) == fresh
    # a valid state survives a refused re-init bit for bit
    c.init(np.zeros(d.nx), yd0)
    c.step(0.0, np.full(d.nx, 0.01), yd0)
    good = _state_bytes(c)
    # the plausibility box recomputed from the spec: the domain widened by 10 widths
    lo, hi = d.spec.domain["x1"]
    for x1 in (hi + 10.0 * (hi - lo) * 1.001, lo - 10.0 * (hi - lo) * 1.001, 1e30, -1e30):
        x = np.zeros(d.nx)
        x[0] = x1
        with pytest.raises(mod.DcarcError) as err:
            c.init(x, yd0)
        assert err.value.code == ERR_IMPLAUSIBLE and _state_bytes(c) == good
    huge = yd0.copy()
    huge[0] = 1e30
    with pytest.raises(mod.DcarcError) as err:
        c.init(np.zeros(d.nx), huge)
    assert err.value.code == ERR_IMPLAUSIBLE and _state_bytes(c) == good
    for v in (np.nan, np.inf):
        with pytest.raises(mod.DcarcError) as err:
            c.init(np.full(d.nx, v), yd0)
        assert err.value.code == ERR_INPUT and _state_bytes(c) == good
    # just inside the box: accepted
    x = np.zeros(d.nx)
    x[0] = hi + 10.0 * (hi - lo) * 0.999
    c.init(x, yd0)
    assert c.initialised


@pytest.mark.parametrize("prec", PRECISIONS)
def test_zero_filled_state_is_refused_by_step_and_step_k(prec, tmp_path):
    spec = ROOT / "examples" / "linear_motor.yaml"
    d, folder = generate_into(spec, tmp_path, prec)
    mod = import_wrapper(folder)
    c = mod.Controller()
    real = mod._REAL
    state = mod.State()  # zero-filled, through the raw C functions
    assert bytes(state) == bytes(ctypes.sizeof(state))
    x = np.zeros(d.nx, dtype=mod._DTYPE)
    yd = np.asarray(c.reference(0.0), dtype=mod._DTYPE)
    u = real(123.0)
    code = c._step(ctypes.byref(state), real(0.0), mod._ptr(x), mod._ptr(yd), ctypes.byref(u))
    assert code == ERR_UNINIT and u.value == 0.0
    u.value = 123.0
    code = c._step_k(ctypes.byref(state), ctypes.c_uint64(0), mod._ptr(x), ctypes.byref(u))
    assert code == ERR_UNINIT and u.value == 0.0
    assert bytes(state) == bytes(ctypes.sizeof(state))  # nothing written
    assert c._out_of_domain(ctypes.byref(state)) == 0
    # the driver: step before init raises, and so does step_k
    with pytest.raises(mod.DcarcError) as err:
        c.step(0.0, x, yd)
    assert err.value.code == ERR_UNINIT and err.value.status == "ERR_UNINIT"
    with pytest.raises(mod.DcarcError) as err:
        c.step_k(0, x)
    assert err.value.code == ERR_UNINIT
    assert not c.initialised
    c.init(x, yd)
    assert c.initialised and np.isfinite(c.step(0.0, x, yd))


def test_a_state_of_another_controller_is_not_valid(tmp_path):
    """The magic comes from the spec hash: a struct init'ed by another version is refused."""
    d, path = _variant(tmp_path, ROOT / "examples" / "linear_motor.yaml",
                       lambda data: data["controller"].update(k_xi=41), "linear_motor")
    a = _gen(d, path, tmp_path / "a")
    b_folder = generate_into(ROOT / "examples" / "linear_motor.yaml", tmp_path / "b")[1]
    b = import_wrapper(b_folder)
    ca_, cb = a.Controller(), b.Controller()
    ca_.init([0.0, 0.0], ca_.reference(0.0))
    ctypes.memmove(ctypes.addressof(cb.state), ctypes.addressof(ca_.state),
                   ctypes.sizeof(cb.state))
    with pytest.raises(b.DcarcError) as err:
        cb.step(0.0, [0.0, 0.0], cb.reference(0.0))
    assert err.value.code == ERR_UNINIT


def test_driver_refuses_bad_theta_hat_and_xc(tmp_path):
    spec = ROOT / "examples" / "third_order_integral.yaml"
    d, folder = generate_into(spec, tmp_path)
    mod = import_wrapper(folder)
    c = mod.Controller()
    c.init(np.zeros(d.nx), c.reference(0.0))
    before = _state_bytes(c)
    lo, hi = d.theta_min, d.theta_max
    bad = [np.full(d.n_p, np.nan), np.r_[np.inf, lo[1:]], hi + 1e-6, lo - 1.0,
           np.r_[lo[:-1], hi[-1] * 2 + 1]]
    for th in bad:
        with pytest.raises(ValueError):
            c.theta_hat = th
        assert _state_bytes(c) == before
    with pytest.raises(ValueError):
        c.xc = np.full(d.n_c, np.nan)
    assert _state_bytes(c) == before
    c.theta_hat = hi  # the box itself is allowed
    assert np.array_equal(c.theta_hat, hi)
    with pytest.raises(ValueError):
        c.step_k(-1, np.zeros(d.nx))


# ---------------------------------------------------------------------- item 2: time

def test_float_time_stall_is_where_float32_stops():
    """The header's number: the first float32 t with t + T == t while t + T advanced
    just below it (checked with numpy float32, independently of the formula)."""
    for T in (1e-4, 1e-3, 2.5e-5, 0.01):
        stall = float_t_stall(T)
        t, dt = np.float32(stall), np.float32(T)
        assert t + dt == t
        below = np.nextafter(t, np.float32(0))
        assert below + dt != below
        assert 2 ** 24 * T < stall <= 2 ** 25 * T * 1.0001
    assert float_t_stall(1e-4) == 2048.0


def test_header_tells_what_float_t_does(tmp_path):
    for prec, week_ulp, stall in (("single", "0.0625", "2048"), ("double", "1.16e-10", "")):
        _, folder = generate_into(ROOT / "examples" / "linear_motor.yaml", tmp_path / prec, prec)
        text = " ".join((folder / "dcarc_linear_motor.h").read_text().replace("*", " ").split())
        assert f"{week_ulp} s after one week" in text, prec
        if stall:
            assert f"stops advancing at t = {stall} s" in text
        assert "step_k with the sample count" in text


def test_periodic_reference_spec_checks():
    base = _yaml_data(SERVO)

    def load(edit):
        data = copy.deepcopy(base)
        edit(data)
        return load_spec_text(to_yaml(data), "s.yaml")

    spec = load(lambda data: None)
    assert spec.reference == "0.05*(1 - cos(2*pi*t))" and spec.reference_period == 1.0
    cases = [  # (edit, the words the refusal must hold)
        (lambda data: data["reference"].update(period=0.5), "not periodic with period 0.5"),
        (lambda data: data["reference"].update(expr="0.05*(1 - cos(2*pi*t)) + 1e-6*t"),
         "not periodic"),
        (lambda data: data["reference"].update(period=1.00005), "whole number of samples"),
        (lambda data: data["domain"].update(t=[0, 0.5]), "longer than the time window"),
        (lambda data: data["reference"].update(period=-1.0), "greater than 0"),
    ]
    for edit, words in cases:
        with pytest.raises(SpecError) as err:
            load(edit)
        assert "reference.period" in str(err.value) and words in str(err.value), str(err.value)
        assert err.value.line is not None
    # a plain string keeps working; a period that is two periods is still a period
    plain = load(lambda data: data.update(reference="0.05*(1 - cos(2*pi*t))"))
    assert plain.reference_period is None
    assert load(lambda data: data["reference"].update(period=2.0)).reference_period == 2.0
    # the dump keeps the period (worker processes revalidate the spec from it)
    again = type(spec).model_validate_json(spec.model_dump_json())
    assert again.reference_period == 1.0 and again.reference == spec.reference


@pytest.mark.parametrize("prec", PRECISIONS)
def test_step_k_phase_is_exact_for_ever(prec, tmp_path):
    """With the period, step_k at k and at k + m*N (m up to ~3e14) gives the same u and
    state bit for bit, in both precisions; its u equals step at the exact t (double)."""
    d, folder = generate_into(SERVO, tmp_path, prec)
    mod = import_wrapper(folder)
    N = round(d.spec.reference_period / d.sample_time)
    assert N == 10000 and mod.PERIOD_SAMPLES == N
    rng = np.random.default_rng(1)
    xs = rng.uniform(-0.05, 0.1, (20, 2))
    runs = []
    for k0 in (0, WEEK, 2 ** 62 - (2 ** 62 % N), 2 ** 64 - N - (2 ** 64 - N) % N):
        assert k0 % N == 0
        c = mod.Controller()
        c.init(xs[0], c.reference(0.0))
        us = [c.step_k(k0 + 137 + j, x) for j, x in enumerate(xs)]
        assert c.state.k_last == k0 + 137 + len(xs) - 1
        c.state.k_last = 0   # the only field that records k itself
        runs.append((us, _state_bytes(c)))
    assert all(r == runs[0] for r in runs[1:])
    if prec == "double":  # step_k(k) is step(t = k*T) with the reference at t
        c = mod.Controller()
        c.init(xs[0], c.reference(0.0))
        for j, x in enumerate(xs):
            t = (137 + j) * d.sample_time
            assert runs[0][0][j] == c.step(t, x, c.reference(t))


def _week_scenario(d, k0):
    rs = resolve(Scenario(name="week", theta="random", delta="random", duration=3.0, seed=5),
                 d)
    yd = _ref(d, k0 * d.sample_time)
    return dataclasses.replace(rs, x0=yd[: d.nx].copy())


def _e1(d, log):
    ref = np.array(d.functions["reference"].map(log.t.size)(ca.DM(log.t).T))[0]
    return np.abs(log.x[:, 0] - ref)


def test_a_week_at_10_khz_in_single_precision_keeps_the_guarantee(shared_sim_cache):
    """Closed loop (plant in double, controller in float) from k = 6.048e9, one week
    after init: with step_k, max|e1| after the first second stays within e1_final_bound and
    matches the double-precision run; a float time stamp passed to step does not."""
    d = design_for(str(SERVO))
    bound = d.e1_final_bound
    rs = _week_scenario(d, WEEK)
    tail = {}
    for prec in PRECISIONS:
        lib = simulate.build_simulator(d, rs.delta_expr, prec)
        for use_step_k in (True, False):
            log = simulate.run_c(d, rs, lib, k0=WEEK, use_step_k=use_step_k)
            assert log.t[0] == pytest.approx(WEEK * d.sample_time)
            assert np.all(log.codes == 0)
            e = _e1(d, log)
            tail[prec, use_step_k] = float(np.max(e[e.size // 3:]))
    assert tail["single", True] <= bound
    assert tail["double", True] <= bound
    assert abs(tail["single", True] - tail["double", True]) <= 0.1 * tail["double", True]
    # the float time stamp: y_d(t) at a 0.0625 s resolution breaks the guarantee
    assert tail["single", False] > bound
    assert tail["double", False] <= bound


def test_step_k_week_u_single_matches_double(tmp_path):
    """Open loop: at k = 6.048e9 + j the single-precision u equals the double one to
    float rounding (the phase is exact), while step with a float t is far off."""
    d = design_for(str(SERVO))
    mods = {p: import_wrapper(generate_into(SERVO, tmp_path / p, p)[1]) for p in PRECISIONS}
    rng = np.random.default_rng(2)
    worst, worst_t = 0.0, 0.0
    cs = {p: m.Controller() for p, m in mods.items()}
    cf = mods["single"].Controller()
    x0 = _ref(d, WEEK * d.sample_time)[:2]
    for c in (*cs.values(), cf):
        c.init(x0, c.reference(0.0))
    for j in range(300):
        k = WEEK + 17 * j
        x = (_ref(d, k * d.sample_time)[:2] + rng.uniform(-2e-3, 2e-3, 2)).astype(np.float32)
        u = {p: c.step_k(k, x) for p, c in cs.items()}
        t32 = np.float32(k * d.sample_time)
        uf = cf.step(float(t32), x, cf.reference(float(t32)))
        scale = max(1.0, abs(u["double"]))
        worst = max(worst, abs(u["single"] - u["double"]) / scale)
        worst_t = max(worst_t, abs(uf - u["double"]) / scale)
    assert worst < 1e-3, worst
    assert worst_t > 10 * worst, (worst_t, worst)


def test_step_k_without_period_covers_the_time_window_only(tmp_path):
    d, folder = generate_into(ROOT / "examples" / "linear_motor.yaml", tmp_path, "single")
    mod = import_wrapper(folder)
    c = mod.Controller()
    c.init([0.0, 0.0], c.reference(0.0))
    t1 = d.spec.time_window()[1]
    k_last = round(t1 / d.sample_time)
    assert (0, k_last) == mod.K_RANGE
    c.step_k(k_last, [0.0, 0.0])
    before = _state_bytes(c)
    for k in (k_last + 1, WEEK):
        with pytest.raises(mod.DcarcError) as err:
            c.step_k(k, [0.0, 0.0])
        assert err.value.code == ERR_RANGE and _state_bytes(c) == before
    # step with the caller's t past the window: OK, with the time flag
    c.step(t1 + 1.0, [0.0, 0.0], c.reference(t1 + 1.0))
    assert c.flags == FLAG_TIME and c.out_of_domain


# ---------------------------------------------------------------------- item 5: fast math

@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_fast_math_build_stops_with_error(cc, tmp_path):
    if shutil.which(cc) is None:
        pytest.fail(f"{cc} is not installed (.ci/run installs it)")
    _, folder = generate_into(ROOT / "examples" / "linear_motor.yaml", tmp_path)
    src = folder / "dcarc_linear_motor.c"
    for flags in (["-ffast-math"], ["-ffinite-math-only"], ["-O2", "-ffast-math"]):
        res = subprocess.run([cc, "-std=c99", *flags, "-c", str(src), "-o",
                              str(tmp_path / "x.o")], capture_output=True, text=True)
        assert res.returncode != 0, flags
        assert "#error" in res.stderr or "error:" in res.stderr
        assert "fast math removes the NaN/Inf checks" in res.stderr, res.stderr
    res = subprocess.run([cc, "-std=c99", "-ffast-math", "-DDCARC_ALLOW_FAST_MATH", "-c",
                          str(src), "-o", str(tmp_path / "x.o")], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    build.compile_objects(folder, tmp_path / "plain", cc=cc)  # and without: no error


# ---------------------------------------------------------------------- item 8: field diagnostics

@pytest.mark.parametrize("prec", PRECISIONS)
def test_out_of_domain_flag_rises_and_status_stays_ok(prec, tmp_path):
    spec = ROOT / "examples" / "pendulum_actuator.yaml"
    d, folder = generate_into(spec, tmp_path, prec)
    mod = import_wrapper(folder)
    c = mod.Controller()
    names = c.STATES
    dom = np.array([d.spec.domain[s] for s in names])
    x_in = 0.5 * (dom[:, 0] + dom[:, 1])
    yd = c.reference(0.0)
    c.init(x_in, yd)
    assert c.flags == 0 and not c.out_of_domain
    c.step(0.0, x_in, yd)
    assert c.flags == 0 and not c.out_of_domain
    x_out = x_in.copy()
    x_out[0] = dom[0, 1] + 2.0 * (dom[0, 1] - dom[0, 0])  # q beyond the domain, plausible
    u = c.step(0.0, x_out, yd)  # returns normally: status OK
    assert np.isfinite(u)
    assert c.flags & FLAG_DOMAIN and c.out_of_domain
    c.step(0.0, x_in, yd)
    assert c.flags == 0 and not c.out_of_domain and c.flags_seen & FLAG_DOMAIN
    c.init(x_out, yd)  # init reports it too
    assert c.out_of_domain and c.flags_seen == FLAG_DOMAIN
    # the twin says the same
    p = simulate.PythonController(d)
    assert p.init(x_in, yd) == 0
    assert p.step(0.0, x_out, yd)[0] == 0 and p.out_of_domain


@pytest.mark.parametrize("prec", PRECISIONS)
def test_safe_u_hold_returns_the_last_good_command(prec, tmp_path):
    d, path = _variant(tmp_path, ROOT / "examples" / "linear_motor.yaml",
                       lambda data: data["controller"].update(safe_u="hold"), "lm_hold")
    mod = _gen(d, path, tmp_path / "gen", prec)
    assert mod.SAFE_U_HOLD is True
    c = mod.Controller()
    yd = c.reference(0.1)
    with pytest.raises(mod.DcarcError):  # before init: the numeric safe value
        c.step(0.1, [0.01, 0.0], yd)
    assert c._u.value == 0.0
    c.init([0.0, 0.0], c.reference(0.0))
    u1 = c.step(0.1, [0.01, 0.0], yd)
    assert u1 != 0.0
    before = _state_bytes(c)
    for bad in ([np.nan, 0.0], [1e6, 0.0]):
        with pytest.raises(mod.DcarcError):
            c.step(0.2, bad, yd)
        assert c._u.value == u1 and _state_bytes(c) == before
    with pytest.raises(mod.DcarcError):
        c.step_k(2 ** 40, [0.0, 0.0])  # past the time window
    assert c._u.value == u1
    u2 = c.step(0.3, [0.02, 0.0], yd)
    with pytest.raises(mod.DcarcError):
        c.step(0.4, [np.inf, 0.0], yd)
    assert c._u.value == u2 != u1
    header = (mod._HERE / "dcarc_lm_hold.h").read_text()
    assert "#define DCARC_LM_HOLD_SAFE_U_HOLD 1" in header


def test_safe_u_number_and_checks(tmp_path):
    d, path = _variant(tmp_path, ROOT / "examples" / "linear_motor.yaml",
                       lambda data: data["controller"].update(safe_u=-0.75), "lm_safe")
    mod = _gen(d, path, tmp_path / "gen")
    c = mod.Controller()
    c.init([0.0, 0.0], c.reference(0.0))
    with pytest.raises(mod.DcarcError):
        c.step(0.0, [np.nan, 0.0], c.reference(0.0))
    assert c._u.value == -0.75 and mod.SAFE_U == -0.75
    p = simulate.PythonController(d)
    p.init([0.0, 0.0], p.reference(0.0))
    assert p.step(0.0, [np.nan, 0.0], p.reference(0.0)) == (ERR_INPUT, -0.75)
    data = _yaml_data(ROOT / "examples" / "linear_motor.yaml")
    data["controller"].update(safe_u=3.0, u_limit=2.0)
    with pytest.raises(SpecError) as err:
        load_spec_text(to_yaml(data), "s.yaml")
    assert "controller.safe_u" in str(err.value) and "u_limit" in str(err.value)


def test_saturation_flag(tmp_path):
    d, path = _variant(tmp_path, ROOT / "examples" / "linear_motor.yaml",
                       lambda data: data["controller"].update(u_limit=2.0), "lm_sat")
    mod = _gen(d, path, tmp_path / "gen", "single")
    c = mod.Controller()
    c.init([0.0, 0.0], c.reference(0.0))
    u = c.step(0.5, [0.15, -0.8], c.reference(0.5))  # a large error: at the limit
    assert abs(u) == 2.0 and c.flags & FLAG_SATURATED and not c.out_of_domain
    u = c.step(0.5, c.reference(0.5)[:2], c.reference(0.5))  # on the reference: inside
    assert abs(u) < 2.0 and not c.flags & FLAG_SATURATED and c.flags_seen & FLAG_SATURATED


@pytest.mark.parametrize("prec", PRECISIONS)
def test_diag_struct_holds_what_the_law_computed(prec, tmp_path):
    for stem in ("third_order_integral", "linear_motor_force"):
        d, folder = generate_into(ROOT / "examples" / f"{stem}.yaml", tmp_path / stem, prec)
        mod = import_wrapper(folder)
        plain, diag = mod.Controller(), mod.Controller(diag=True)
        f = d.functions["control"]
        want_names = [n for i, n in enumerate(f.name_out())
                      if n not in ("u", "theta_next", "xc_next") and f.size1_out(i) > 0]
        assert [n for n, _ in mod.DIAG_FIELDS] == want_names
        dom = np.array([d.spec.domain[s] for s in plain.STATES])
        rng = np.random.default_rng(3)
        x0 = 0.5 * (dom[:, 0] + dom[:, 1])
        for c in (plain, diag):
            c.init(x0, c.reference(0.0))
        twin = simulate.PythonController(d)
        assert twin.diag == {} and twin.init(x0, plain.reference(0.0)) == 0
        for j in range(20):
            t = 0.01 * j
            x = rng.uniform(dom[:, 0], dom[:, 1]).astype(mod._DTYPE)
            yd = plain.reference(t)
            th, xc = diag.theta_hat.astype(float), diag.xc.astype(float)
            u = plain.step(t, x, yd)
            assert diag.step(t, x, yd) == u  # the same u, bit for bit
            if prec == "double":  # the twin's diag: the same numbers
                assert twin.step(t, x, yd)[0] == 0
                for name, value in twin.diag.items():
                    assert np.allclose(value, np.atleast_1d(diag.diag[name]), rtol=1e-12,
                                       atol=1e-12), name
            ref = d.control(float(np.asarray(t, mod._DTYPE)), x.astype(float), xc, th,
                            yd.astype(float))
            tol = 1e-9 if prec == "double" else 2e-3
            for name, value in diag.diag.items():
                want = np.asarray(ref[name], float).ravel()
                got = np.atleast_1d(value).astype(float)
                assert np.allclose(got, want, rtol=tol, atol=tol * (1 + np.max(np.abs(want)))), \
                    (stem, name, got, want)
        # a refused step leaves diag (part of the state) unchanged
        before = _state_bytes(diag)
        with pytest.raises(mod.DcarcError):
            diag.step(0.5, np.full(d.nx, np.nan), plain.reference(0.5))
        assert _state_bytes(diag) == before
        with pytest.raises(RuntimeError):
            _ = plain.diag


def test_diag_off_by_default_costs_nothing(tmp_path):
    """The law is inlined (no kernel symbol at -O2); kept out of line with
    -DDCARC_LINEAR_MOTOR_NOINLINE, the diagnostic law exists only in a DCARC_DIAG build."""
    _, folder = generate_into(ROOT / "examples" / "linear_motor.yaml", tmp_path)

    def nm(name, *flags):
        objs = build.compile_objects(folder, tmp_path / name, extra=("-O2", *flags))
        return subprocess.run(["nm", *map(str, objs)], capture_output=True, text=True,
                              check=True).stdout

    assert "__k_" not in nm("inlined") and "memset" not in nm("inlined")
    apart = "-DDCARC_LINEAR_MOTOR_NOINLINE"
    plain = nm("plain", apart)
    assert "dcarc_linear_motor__k_control" in plain
    assert "control_diag" not in plain and "memset" not in plain
    assert "dcarc_linear_motor__k_control_diag" in nm("diag", apart, "-DDCARC_DIAG")


def test_new_paths_clean_under_sanitizers(tmp_path):
    """uninitialised states, step_k with and without a period, hold, diag: ASan/UBSan."""
    main = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "dcarc_NAME.h"
int main(void) {
    dcarc_NAME_state s;
    dcarc_real x[DCARC_UNAME_NX] = {0}, yd[DCARC_UNAME_NYD], u = 0;
    unsigned long long k;
    int rc = 0;
    memset(&s, 0, sizeof s);
    dcarc_NAME_reference(0, yd);
    if (dcarc_NAME_step(&s, 0, x, yd, &u) != DCARC_UNAME_ERR_UNINIT) rc |= 1;
    if (dcarc_NAME_step_k(&s, 0, x, &u) != DCARC_UNAME_ERR_UNINIT) rc |= 2;
    if (dcarc_NAME_out_of_domain(NULL) != 0) rc |= 4;
    x[0] = 1e30f;
    if (dcarc_NAME_init(&s, x, yd) != DCARC_UNAME_ERR_IMPLAUSIBLE) rc |= 8;
    x[0] = 0;
    if (dcarc_NAME_init(&s, x, yd) != DCARC_UNAME_OK) rc |= 16;
    for (k = 0; k < 3000; ++k) {
        x[0] = (dcarc_real)(0.001 * (double)(k % 7));
        rc |= dcarc_NAME_step_k(&s, 18446744073709550000ULL - k * 3, x, &u) == 0 ? 0 : 32;
        rc |= dcarc_NAME_step(&s, (dcarc_real)(1e-4 * (double)k), x, yd, &u) == 0 ? 0 : 64;
    }
    x[1] = (dcarc_real)NAN;
    if (dcarc_NAME_step_k(&s, 5, x, &u) != DCARC_UNAME_ERR_INPUT) rc |= 128;
    printf("%d %g\n", rc, (double)u);
    return rc;
}
"""
    d, folder = generate_into(SERVO, tmp_path / "gen", "single")
    src = tmp_path / "main.c"
    src.write_text(main.replace("UNAME", "SERVO").replace("NAME", "servo"))
    for extra in ([], ["-DDCARC_DIAG"]):
        exe = tmp_path / f"san{len(extra)}"
        build.run(["gcc", "-std=c99", "-g", "-O1", "-fsanitize=address,undefined",
                   "-fno-sanitize-recover=all", *extra, f"-I{folder}", src,
                   *build.sources(folder), "-lm", "-o", exe])
        res = subprocess.run([str(exe)], capture_output=True, text=True)
        assert res.returncode == 0 and res.stderr == "", res.stdout + res.stderr
    if shutil.which("cppcheck") is None:
        pytest.fail("cppcheck is not installed (.ci/run installs it)")
    for extra in ([], ["-DDCARC_DIAG"]):
        res = subprocess.run(["cppcheck", "--enable=warning,portability", "--error-exitcode=1",
                              "--std=c99", "--quiet", *extra, f"-I{folder}",
                              *map(str, sorted(folder.glob("*.c")))],
                             capture_output=True, text=True)
        assert res.returncode == 0, res.stdout + res.stderr


def test_servo_generation_is_deterministic():
    d = design_for(str(SERVO))
    a = render(d, SERVO.read_bytes(), CConfig("single"))
    b = render(d, SERVO.read_bytes(), CConfig("single"))
    assert a == b
    header = a["dcarc_servo.h"].decode()
    assert "#define DCARC_SERVO_PERIOD_SAMPLES UINT64_C(10000)" in header
    assert "#define DCARC_SERVO_SAFE_U_HOLD 1" in header


@pytest.mark.parametrize("prec", PRECISIONS)
def test_readme_state_size_is_the_struct_size(prec, tmp_path):
    import re

    examples = ROOT / "examples"
    for spec in (examples / "first_order.yaml", examples / "linear_motor_force.yaml", SERVO):
        _, folder = generate_into(spec, tmp_path / spec.stem, prec)
        mod = import_wrapper(folder)
        readme = (folder / "README.md").read_text()
        size = int(re.search(r"\((\d+) bytes on a 64-bit host\)", readme).group(1))
        c = mod.Controller()
        assert size == ctypes.sizeof(c.state) == ctypes.sizeof(mod.State)


@pytest.mark.parametrize("prec", PRECISIONS)
def test_new_variants_compile_strict(prec, tmp_path):
    """Period + hold (servo), u_limit, a table, each with and without DCARC_DIAG, under
    -Wall -Wextra -Werror -pedantic (and the float warnings in single precision)."""
    extra = ("-Wdouble-promotion", "-Wconversion", "-Wshadow") if prec == "single" else ()
    d_sat, p_sat = _variant(tmp_path, SERVO,
                            lambda data: data["controller"].update(u_limit=3.0), "servo_sat")
    cases = [(design_for(str(SERVO)), SERVO, None), (d_sat, p_sat, None), (d_sat, p_sat, 0.01)]
    for i, (d, path, table) in enumerate(cases):
        folder = generate(d, path.read_bytes(), tmp_path / f"g{i}",
                          CConfig(precision=prec, table_end=table))
        for cc in ("gcc", "clang"):
            if shutil.which(cc) is None:
                pytest.fail(f"{cc} is not installed (.ci/run installs it)")
            for diag in ((), ("-DDCARC_DIAG",)):
                build.compile_objects(folder, tmp_path / f"o{i}{cc}{len(diag)}", cc=cc,
                                      flags=build.STRICT_FLAGS + extra + diag)


def test_explicit_time_law_keeps_the_window_despite_a_period(tmp_path):
    """f_0 of t: the certificate covers the time window only, so step_k refuses k*T past
    it although the reference declares a period (C and the Python twin alike)."""
    from helpers import base_spec

    data = base_spec(2)
    data["plant"]["dynamics"] = "-a*x2 - b*sin(x1) - c + 0.2*sin(2*pi*t)"
    data["reference"] = {"expr": "0.1*sin(pi*t)", "period": 2.0}
    d = design_of(data)
    path = tmp_path / "plant2.yaml"
    path.write_text(to_yaml(data))
    mod = _gen(d, path, tmp_path / "gen")
    header = " ".join((mod._HERE / "dcarc_plant2.h").read_text().replace("*", " ").split())
    assert "the law depends on t explicitly" in header
    k_last = round(d.spec.time_window()[1] / d.sample_time)
    c, p = mod.Controller(), simulate.PythonController(d)
    c.init([0.0, 0.0], c.reference(0.0))
    assert p.init([0.0, 0.0], p.reference(0.0)) == 0
    assert c.step_k(k_last, [0.0, 0.0]) == pytest.approx(p.step_k(k_last, [0.0, 0.0])[1],
                                                         rel=1e-12, abs=1e-12)
    with pytest.raises(mod.DcarcError) as err:
        c.step_k(k_last + 1, [0.0, 0.0])
    assert err.value.code == ERR_RANGE
    assert p.step_k(k_last + 1, [0.0, 0.0]) == (ERR_RANGE, 0.0)
