"""One step semantics: the compiled C controller and the Python backend's step agree
call by call, on faulty inputs too (status code, u, theta_hat, x_c, steps).

The expected status codes are written down here from the documented contract
(README / header: 2 for NaN or Inf in t, x, yd; 5 beyond the plausibility
limits, in init too; 3 for a non-finite result; 4 for k outside the table or
the time window; 6 for a state init never accepted; 1 for NULL), the flags from
the documented bits (1: x outside the domain), and the plausibility limits and
the time window are recomputed from the spec (domain widened by sensor_margin
widths; domain.t), not read from the generated code.
"""

from __future__ import annotations

import ctypes

import casadi as ca
import numpy as np
import pytest
from helpers import ROOT, design_for, generate_into, import_wrapper, table_end_for

from dcarc_gen.codegen import status
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import simulate
from dcarc_gen.verify.scenarios import resolve

EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
IDS = [p.stem for p in EXAMPLES]
TABLE_END = 0.002
TOL = 1e-12


def _close(a, b) -> bool:
    a, b = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(b, float))
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= TOL * np.maximum(1.0, np.abs(a))))


class _C:
    """The generated ctypes driver, with status codes instead of exceptions."""

    def __init__(self, mod):
        self.mod = mod
        self.c = mod.Controller()

    def _call(self, fn, *args):
        try:
            return 0, fn(*args)
        except self.mod.DcarcError as err:
            return err.code, float(self.c._u.value)

    def init(self, x0, yd0):
        return self._call(self.c.init, x0, yd0)[0]

    def step(self, t, x, yd):
        return self._call(self.c.step, t, x, yd)

    def step_k(self, k, x):
        return self._call(self.c.step_k, k, x)

    def poison(self, theta):
        """theta_hat written into the struct directly (the driver's setter refuses NaN)."""
        self.c.state.theta_hat[:] = list(theta)

    def step_k_yd(self, k, x, yd):
        """step_k of an envelope controller with the caller's yd (None: a NULL pointer),
        through the raw C function."""
        mod, c = self.mod, self.c
        xs = np.ascontiguousarray(x, dtype=mod._DTYPE)
        ys = None if yd is None else np.ascontiguousarray(yd, dtype=mod._DTYPE)
        code = c._step_k(ctypes.byref(c.state), ctypes.c_uint64(k), xs.ctypes.data_as(mod._PREAL),
                         None if ys is None else ys.ctypes.data_as(mod._PREAL),
                         ctypes.byref(c._u))
        return code, float(c._u.value)

    def raw(self):
        """The state struct's bytes (bit-for-bit comparisons)."""
        return bytes(memoryview(self.c.state))

    def step_null(self, t, x, yd, which):
        """step with one NULL pointer (x, yd or u) through the raw C function."""
        mod, c = self.mod, self.c
        arrs = {k: np.ascontiguousarray(v, dtype=np.float64) for k, v in (("x", x), ("yd", yd))}
        ptr = {k: (None if which == k else a.ctypes.data_as(mod._PREAL))
               for k, a in arrs.items()}
        u = None if which == "u" else ctypes.byref(c._u)
        c._u.value = 12345.0  # a sentinel: step must overwrite it when u is not NULL
        code = c._step(ctypes.byref(c.state), mod._REAL(t), ptr["x"], ptr["yd"], u)
        return code, float(c._u.value)

    def state(self):
        c = self.c
        return c.theta_hat, c.xc, (c.steps, c.u_last, c.flags, c.flags_seen, c.out_of_domain)

    def set_state(self, theta, xc):
        self.c.theta_hat, self.c.xc = theta, xc


class _Py:
    def __init__(self, d, table_end):
        self.p = simulate.PythonController(d, table_end)
        self.envelope = d.model.envelope is not None

    def init(self, x0, yd0):
        return self.p.init(x0, yd0)

    def step(self, t, x, yd):
        return self.p.step(t, x, yd)

    def step_k(self, k, x):
        # over an envelope the caller brings yd: the trajectory at k·T, as the C side's driver
        yd = [self.p.reference(k * self.p.sample_time)] if self.envelope else []
        return self.p.step_k(k, x, *yd)

    def step_k_yd(self, k, x, yd):
        return self.p.step_k(k, x, yd)

    def step_null(self, t, x, yd, which):
        return self.p.step(t, None if which == "x" else x, None if which == "yd" else yd)

    def poison(self, theta):
        self.p.theta_hat = np.array(theta, float)

    def state(self):
        p = self.p
        return p.theta_hat, p.xc, (p.steps, p.u_last, p.flags, p.flags_seen, p.out_of_domain)

    def set_state(self, theta, xc):
        self.p.theta_hat, self.p.xc = np.array(theta, float), np.array(xc, float)


def _limits(d):
    """Plausibility box of x, from the spec: the domain widened by sensor_margin widths."""
    names = list(d.spec.plant.states) + ([d.spec.plant.input] if d.backstepping else [])
    dom = np.array([d.spec.domain[s] for s in names], dtype=float)
    m = d.spec.controller.limits.sensor_margin
    w = dom[:, 1] - dom[:, 0]
    return dom, dom[:, 0] - m * w, dom[:, 1] + m * w


def _sequence(d, table, u_checked=True):
    """(call, args, expected status or None when it depends on the law) of one session;
    ``u_checked``: whether step checks u's finiteness (else it is proved finite for every
    state the contract allows, and a poisoned theta_hat is outside that premise)."""
    dom, lo, hi = _limits(d)
    T = d.sample_time
    ref = d.functions["reference"]

    def yd(t):
        return np.array(ref(t), dtype=float).ravel()

    x0 = np.clip(np.r_[yd(0.0)[: d.n], np.zeros(d.nx - d.n)], dom[:, 0], dom[:, 1])
    mid = 0.5 * (dom[:, 0] + dom[:, 1])
    far = x0.copy()
    far[-1] = hi[-1] + 1e6 * (hi[-1] - lo[-1])  # far outside the domain: a sensor fault
    # before init: the zero-filled state is refused
    seq = [("step", (0.0, x0, yd(0.0)), status.ERR_UNINIT),
           ("step_k", (0, x0), status.ERR_UNINIT),
           ("init", (np.full(d.nx, np.nan), yd(0.0)), status.ERR_INPUT),
           ("init", (far, yd(0.0)), status.ERR_IMPLAUSIBLE),
           ("step", (0.0, x0, yd(0.0)), status.ERR_UNINIT),
           ("init", (x0, yd(0.0)), status.OK)]
    normal = [("step", (k * T, x0 + 0.01 * k * (dom[:, 1] - mid), yd(k * T)), status.OK)
              for k in range(1, 4)]
    seq += normal[:1]
    bad_x = x0.copy()
    bad_x[0] = np.nan
    seq.append(("step", (4 * T, bad_x, yd(4 * T)), status.ERR_INPUT))
    bad_yd = yd(5 * T)
    bad_yd[-1] = np.inf
    seq.append(("step", (5 * T, x0, bad_yd), status.ERR_INPUT))
    seq.append(("step", (np.inf, x0, yd(6 * T)), status.ERR_INPUT))
    seq.append(("step", (7 * T, far, yd(7 * T)), status.ERR_IMPLAUSIBLE))
    just_out = x0.copy()
    just_out[0] = hi[0] + 1e-9 * (hi[0] - lo[0])
    seq.append(("step", (8 * T, just_out, yd(8 * T)), status.ERR_IMPLAUSIBLE))
    just_in = x0.copy()
    just_in[0] = lo[0] + 1e-9 * (hi[0] - lo[0])
    seq.append(("step", (9 * T, just_in, yd(9 * T)), None))  # the law decides, both alike
    huge_yd = yd(10 * T)
    huge_yd[0] = 1e300
    seq.append(("step", (10 * T, x0, huge_yd), status.ERR_IMPLAUSIBLE))
    for which in ("x", "yd"):
        seq.append(("step_null", (11 * T, x0, yd(11 * T), which), status.ERR_NULL))
    # a poisoned theta_hat (set on both sides, then restored): u is NaN
    if u_checked:
        seq.append(("nan_state", (12 * T, x0, yd(12 * T)), status.ERR_NUMERIC))
    # outside the operating domain but plausible: OK, with the flag (checked below)
    outside = x0.copy()
    outside[0] = dom[0, 1] + 0.5 * (dom[0, 1] - dom[0, 0])
    seq.append(("step", (13 * T, outside, yd(13 * T)), None))
    seq += normal[1:]
    t0, t1 = d.spec.time_window()
    seq.append(("step", (t1 + 1.0, x0, yd(t1 + 1.0)), status.OK))  # OK, flag 2: past t1
    if table is not None:
        rows = int(np.floor(table / T + 1e-9)) + 1
        seq += [("step_k", (rows, x0), status.ERR_RANGE),
                ("step_k", (2 ** 64 - 1, x0), status.ERR_RANGE)]
        last = rows - 1
    else:  # no table and no period (the examples): k*T in the time window [t0, t1]
        k_last = int(np.floor(t1 / T + 1e-9))
        past = status.OK if _every_t(d) else status.ERR_RANGE  # a time-invariant envelope
        seq += [("step_k", (k_last + 1, x0), past),
                ("step_k", (2 ** 64 - 1, x0), past)]
        last = k_last
    seq += [("step_k", (2, bad_x), status.ERR_INPUT),
            ("step_k", (3, far), status.ERR_IMPLAUSIBLE),
            ("step_k", (4, x0), status.OK), ("step_k", (last, x0), status.OK),
            ("step_k", (5, outside), None)]
    seq.append(("step", (20 * T, x0, yd(20 * T)), status.OK))
    if d.model.envelope is not None:  # step_k takes the caller's yd: its own checks
        env = np.array(d.model.envelope)
        nan_yd, huge, out_env = yd(21 * T), yd(22 * T), yd(23 * T)
        nan_yd[0] = np.nan
        huge[-1] = 100.0 * np.abs(env).max() + 1e6
        out_env[-1] = env[-1, 1] + 0.01 * (env[-1, 1] - env[-1, 0])  # in the limits
        seq += [("step_k_yd", (21, x0, None), status.ERR_NULL),
                ("step_k_yd", (21, x0, nan_yd), status.ERR_INPUT),
                ("step_k_yd", (22, x0, huge), status.ERR_IMPLAUSIBLE),
                ("step_k_yd", (23, x0, out_env), status.OK),  # flag 8: outside the envelope
                ("step", (24 * T, x0, out_env), status.OK),
                ("step_k_yd", (25, x0, yd(25 * T)), status.OK)]
    return seq


def _every_t(d) -> bool:
    """The documented time contract of an envelope whose plant (φ, f_0, δ) does not depend
    on t: every t is covered (no ERR_RANGE past the window, no FLAG_OUT_OF_TIME)."""
    m = d.model
    return m.envelope is not None and not ca.depends_on(ca.vertcat(m.phi, m.f0, m.delta), m.t)


def _outside_envelope(d, call, args) -> bool:
    """Whether the yd of an accepted call lies outside the design's envelope."""
    if d.model.envelope is None or call not in ("step", "step_k_yd"):
        return False
    env = np.array(d.model.envelope)
    yd = np.asarray(args[2], dtype=float)
    return bool(np.any(yd < env[:, 0]) or np.any(yd > env[:, 1]))


def _tables(stem):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    return [None] if table_end_for(d, TABLE_END) is None else [None, TABLE_END]


@pytest.mark.parametrize("stem,table", [(s, t) for s in IDS for t in _tables(s)])
def test_faulty_sequence_same_in_c_and_python(stem, table, tmp_path):
    # the plausibility window and the other checks; the rate check (jumps since the last
    # accepted sample) is off here and has its own sequence below
    d, folder = generate_into(ROOT / "examples" / f"{stem}.yaml", tmp_path, "double",
                              table_end=table)
    sides = {"c": _C(import_wrapper(folder)), "python": _Py(d, table)}
    dom = _limits(d)[0]
    t1 = d.spec.time_window()[1]
    seen = set()
    text = (folder / f"dcarc_{d.name}.c").read_text()
    step_body = text.split(f"int dcarc_{d.name}_step(", 1)[1].split("\n}\n", 1)[0]
    u_checked = "isfinite(u_new)" in step_body
    for call, args, want in _sequence(d, table, u_checked):
        before = {k: s.state() for k, s in sides.items()}
        raw_before = sides["c"].raw()
        if call == "nan_state":
            theta, xc, _ = before["c"]
            for s in sides.values():
                s.poison(np.full_like(theta, np.nan))
            got = {k: s.step(*args) for k, s in sides.items()}
            for s in sides.values():
                s.set_state(theta, xc)
            before = {k: s.state() for k, s in sides.items()}
        elif call == "init":
            got = {k: (s.init(*args), None) for k, s in sides.items()}
        else:
            got = {k: getattr(s, call)(*args) for k, s in sides.items()}
        (code_c, u_c), (code_p, u_p) = got["c"], got["python"]
        where = f"{call}{tuple(np.round(a, 3) if isinstance(a, np.ndarray) else a for a in args)}"
        assert code_c == code_p, (where, code_c, code_p)
        if want is not None:
            assert code_c == want, (where, code_c, want)
        seen.add(code_c)
        if call != "init":
            assert _close(u_c, u_p), (where, u_c, u_p)
            if code_c != status.OK:
                assert u_c == 0.0, where  # the documented safe u
        after = {k: s.state() for k, s in sides.items()}
        th_c, xc_c, rest_c = after["c"]
        th_p, xc_p, rest_p = after["python"]
        assert _close(th_c, th_p) and _close(xc_c, xc_p), where
        assert rest_c[0] == rest_p[0] and _close(rest_c[1], rest_p[1]), where
        assert rest_c[2:] == rest_p[2:], (where, rest_c, rest_p)  # flags alike
        if code_c != status.OK and call != "nan_state":
            b_th, b_xc, b_rest = before["c"]
            assert np.array_equal(th_c, b_th) and np.array_equal(xc_c, b_xc) and \
                rest_c == b_rest, where  # state unchanged on error
            assert sides["c"].raw() == raw_before, where  # bit for bit
        if code_c == status.OK and call != "init":
            x = args[1] if call in ("step", "step_k", "step_k_yd") else None
            outside = bool(np.any(x < dom[:, 0]) or np.any(x > dom[:, 1]))
            late = call == "step" and args[0] > t1 + d.sample_time and not _every_t(d)
            off = _outside_envelope(d, call, args)
            assert rest_c[2] & 1 == outside and bool(rest_c[2] & 2) == late, (where, rest_c)
            assert bool(rest_c[2] & status.FLAG_OUT_OF_ENVELOPE) == off, (where, rest_c)
            assert rest_c[4] == (outside or late or off), where
    wanted = {status.OK, status.ERR_NULL, status.ERR_INPUT, status.ERR_NUMERIC,
              status.ERR_IMPLAUSIBLE, status.ERR_RANGE, status.ERR_UNINIT}
    if _every_t(d):  # no k is out of range (test_envelope has a windowed one)
        wanted.discard(status.ERR_RANGE)
    if not u_checked:  # u is proved finite: no input of the contract overflows the law
        wanted.discard(status.ERR_NUMERIC)
    assert wanted <= seen
    if d.model.envelope is not None:  # flags_seen collected the envelope's flag too
        assert after["c"][2][3] & status.FLAG_OUT_OF_ENVELOPE
    # flags_seen collected both flags (no time flag where every t is covered)
    assert after["c"][2][3] & 3 == (1 if _every_t(d) else 3)
    # k outside the uint64_t of step_k: refused before the C is called, on both sides
    for s in sides.values():
        for k in (-1, 2 ** 64, 1.5):
            with pytest.raises(ValueError):
                (s.c if isinstance(s, _C) else s.p).step_k(k, np.zeros(d.nx))


def test_null_u_pointer_is_err_null(tmp_path):
    spec = ROOT / "examples" / "linear_motor.yaml"
    d = design_for(str(spec))
    _, folder = generate_into(spec, tmp_path)
    c = _C(import_wrapper(folder))
    yd = np.array(d.functions["reference"](0.0), dtype=float).ravel()
    c.init(np.zeros(d.nx), yd)
    code, u = c.step_null(0.0, np.zeros(d.nx), yd, "u")
    assert code == status.ERR_NULL and u == 12345.0  # nothing written through NULL
    code, u = c.step_null(0.0, np.zeros(d.nx), yd, "x")
    assert code == status.ERR_NULL and u == 0.0  # but *u is the safe value when it exists


FAST_FAULT_STEMS = ("linear_motor",)   # the rest: slow (CI runs all)


@pytest.mark.parametrize("stem", [s if s in FAST_FAULT_STEMS else
                                  pytest.param(s, marks=pytest.mark.slow) for s in IDS])
def test_closed_loop_backends_identical_with_sensor_faults(stem):
    """run_c and run_python: the same codes at the same samples, and the same signals
    (one RK4, one step): equal to 1e-12 over a run with NaN, Inf and 1e300 readings."""
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    rs = resolve(Scenario(name="faults", theta="random", delta="random", duration=0.25,
                          noise={d.model.state_names[-1]: 1e-4}, seed=8), d)
    N = round(rs.duration / d.sample_time)
    rng = np.random.default_rng(4)
    noise = rng.standard_normal((N + 1, d.nx)) * 1e-4
    scale = 1e-4 / d.sample_time   # at 0.03, 0.09, 0.15, 0.21 s
    faults = {int(k * scale): v for k, v in ((300, np.nan), (900, np.inf), (1500, -np.inf),
                                              (2100, 1e300))}
    for k, v in faults.items():
        noise[k, k % d.nx] = v
    a = simulate.run_c(d, rs, noise=noise)
    b = simulate.run_python(d, rs, noise=noise)
    want = np.zeros(N, dtype=int)
    for k, v in faults.items():
        want[k] = status.ERR_INPUT if not np.isfinite(v) else status.ERR_IMPLAUSIBLE
    assert np.array_equal(a.codes, want) and np.array_equal(b.codes, want)
    assert np.all(a.u[list(faults)] == 0.0) and np.all(b.u[list(faults)] == 0.0)
    for key in ("x", "u", "theta_hat", "xc", "Delta", "delta"):
        A, B = getattr(a, key), getattr(b, key)
        assert A.shape == B.shape, key
        assert _close(A, B), (key, float(np.max(np.abs(A - B))) if A.size else 0.0)


@pytest.mark.parametrize("k0", [pytest.param(None, marks=pytest.mark.slow), 6_048_000_000])
def test_closed_loop_backends_identical_through_step_k(k0):
    """The firmware servo (period, safe_u: hold) run by run_c and run_python from sample k0
    through step_k (or step from 0): the same codes, u (the held command on faults) and
    signals, to 1e-12."""
    d = design_for(str(ROOT / "examples" / "firmware" / "servo.yaml"))
    rs = resolve(Scenario(name="k", theta="random", delta="random", duration=0.2, seed=2), d)
    N = round(rs.duration / d.sample_time)
    noise = np.zeros((N + 1, d.nx))
    faults = {150: np.nan, 700: 1e300, 1200: -np.inf}
    for k, v in faults.items():
        noise[k, k % d.nx] = v
    a = simulate.run_c(d, rs, noise=noise, k0=k0)
    b = simulate.run_python(d, rs, noise=noise, k0=k0)
    assert np.array_equal(a.codes, b.codes) and set(np.flatnonzero(a.codes)) == set(faults)
    for k in faults:
        assert a.u[k] == a.u[k - 1] != 0.0  # hold: the last good command
    for key in ("t", "x", "u", "theta_hat", "xc"):
        A, B = getattr(a, key), getattr(b, key)
        assert A.shape == B.shape and _close(A, B), key


def test_status_table_drives_header_driver_and_readme(tmp_path):
    """Every status of the table is in the header (value and description), in the
    ctypes driver and in the README; nothing else is."""
    import re

    spec = ROOT / "examples" / "linear_motor.yaml"
    _, folder = generate_into(spec, tmp_path, table_end=TABLE_END)
    header = (folder / "dcarc_linear_motor.h").read_text()
    defined = dict(re.findall(r"#define DCARC_LINEAR_MOTOR_((?:OK|ERR_\w+)) (\d+)", header))
    assert defined == {s.name: str(s.value) for s in status.STATUSES}
    for s in status.STATUSES:
        assert s.description in header
    mod = import_wrapper(folder)
    assert {s.value: s.name for s in status.STATUSES} == mod.STATUS
    assert mod.SAFE_U == status.SAFE_U == 0.0
    readme = (folder / "README.md").read_text()
    rows = re.findall(r"^\| (\d+) `DCARC_LINEAR_MOTOR_(\w+)` \| (.+) \|$", readme, re.MULTILINE)
    assert [(int(v), n, t) for v, n, t in rows] == \
        [(s.value, s.name, s.description) for s in status.STATUSES]
    assert len({s.value for s in status.STATUSES}) == len(status.STATUSES)


def test_periodic_hold_saturation_same_in_c_and_python(tmp_path):
    """The firmware servo (a reference period, safe_u: hold) with an output limit: step_k at
    huge k (the phase k mod N), the last good command on faults, the flags; C and Python
    alike, call by call."""
    from helpers import design_of, to_yaml
    from ruamel.yaml import YAML

    from dcarc_gen.codegen import CConfig, generate

    data = YAML(typ="safe").load((ROOT / "examples" / "firmware" / "servo.yaml").read_text())
    data["controller"]["u_limit"] = 3.0
    # random readings far apart: the rate check (its own test above) is off here
    data["controller"].setdefault("limits", {})["sensor_rate_margin"] = None
    d = design_of(data)
    spec = tmp_path / "servo.yaml"
    spec.write_text(to_yaml(data))
    folder = generate(d, spec.read_bytes(), tmp_path / "gen", CConfig())
    sides = {"c": _C(import_wrapper(folder)), "python": _Py(d, None)}
    N = 10000  # period 1 s / T 1e-4 s, from the spec
    assert d.spec.reference_period / d.sample_time == pytest.approx(N)
    week = 6_048_000_000
    ok_u = None
    rng = np.random.default_rng(11)
    calls = [("step_k", (week, [0.0, 0.0]), status.ERR_UNINIT, 0.0),
             ("init", ([0.0, 0.0], d.functions["reference"](0.0)), status.OK, None)]
    for j in range(40):
        k = week + 123 * j
        x = rng.uniform(-0.05, 0.12, 2)
        if j % 9 == 4:
            x[j % 2] = np.nan
        if j % 13 == 6:
            x[0] = 0.5  # outside the domain [-0.2, 0.2], inside the plausibility box
        calls.append(("step_k", (k, x), None, "hold"))
    calls.append(("step_k", (2 ** 64 - 1, [0.01, 0.0]), None, "hold"))  # the largest k
    calls.append(("step", (1e6, [0.19, -0.9], d.functions["reference"](1e6)), None, "hold"))
    for call, args, want, expect_u in calls:
        if call == "init":
            got = {k: (s.init(*args), None) for k, s in sides.items()}
        else:
            got = {k: getattr(s, call)(*args) for k, s in sides.items()}
        (code_c, u_c), (code_p, u_p) = got["c"], got["python"]
        assert code_c == code_p, (call, args, code_c, code_p)
        if want is not None:
            assert code_c == want
        st_c, st_p = sides["c"].state(), sides["python"].state()
        assert _close(st_c[0], st_p[0]) and st_c[2][2:] == st_p[2][2:], (call, args)
        if call == "init":
            continue
        assert _close(u_c, u_p), (call, args, u_c, u_p)
        if code_c == status.OK:
            ok_u = u_c
            outside = bool(np.any(np.abs(np.asarray(args[1], float)[:1]) > 0.2))
            assert bool(st_c[2][2] & 1) == outside
            assert bool(st_c[2][2] & 4) == (abs(u_c) >= 3.0)
        elif expect_u == "hold" and ok_u is not None:
            assert u_c == ok_u  # the last good command
        elif expect_u == 0.0:
            assert u_c == 0.0
    assert sides["c"].c.flags_seen & 1 and ok_u is not None


@pytest.mark.parametrize("api", ["step", "step_k"])
def test_rate_glitch_and_resync_same_in_c_and_python(api, tmp_path):
    """third_order_integral: a 4 m glitch of x1 for one sample is refused (state unchanged),
    the next sample is accepted; a real 0.5 m step of the sensor is refused until the
    allowance samples·dx (dx = margin·T·max|x2| over the domain = 10·1e-4·1.5, computed
    here from the spec) covers it, then accepted. Both backends alike."""
    spec = ROOT / "examples" / "third_order_integral.yaml"
    d = design_for(str(spec))
    _, folder = generate_into(spec, tmp_path, rate_check=True)
    sides = {"c": _C(import_wrapper(folder)), "python": _Py(d, None)}
    T = d.sample_time
    margin = d.spec.controller.limits.sensor_rate_margin
    # ẋ1 = x2, ẋ2 = x3: the largest |x_{i+1}| over the domain; x3 (ẋ3 has u): unchecked
    dx = np.array([margin * T * max(abs(v) for v in d.spec.domain[s]) for s in ("x2", "x3")]
                  + [0.0])

    def x_at(k, offset=0.0):
        x = np.array(d.functions["reference"](k * T), dtype=float).ravel()[: d.nx]
        x[0] += offset
        return x

    def call(side, k, x):
        if api == "step":
            yd = np.array(d.functions["reference"](k * T), dtype=float).ravel()
            return side.step(k * T, x, yd)
        return side.step_k(k, x)

    x_last, k_last = x_at(0), None
    for s in sides.values():
        assert s.init(x_last, np.array(d.functions["reference"](0.0)).ravel()) == 0
    need = int(np.ceil(0.5 / dx[0]))           # about the samples a 0.5 m step must wait
    schedule = [(1, 0.0), (2, 4.0), (3, 0.0)] + [(3 + j, 0.5) for j in range(1, 2 * need)]
    seen = set()
    for k, off in schedule:
        x = x_at(k, off)
        if k_last is None:
            want = status.OK                    # the first step after init: nothing to compare
        else:
            allowed = max(1, k - k_last) * dx
            jumped = (np.abs(x - x_last) > allowed) & (dx > 0)
            want = status.ERR_IMPLAUSIBLE if jumped.any() else status.OK
        before = {n: s.state() for n, s in sides.items()}
        got = {n: call(s, k, x) for n, s in sides.items()}
        assert got["c"][0] == got["python"][0] == want, (k, off, got)
        seen.add((off, want))
        if want == status.OK:
            x_last, k_last = x, k
        else:
            for n, s in sides.items():
                assert all(np.array_equal(a, b) for a, b in zip(s.state(), before[n])), n
    # the glitch was refused, the sample after it accepted, the real step refused, then taken
    assert {(4.0, status.ERR_IMPLAUSIBLE), (0.0, status.OK), (0.5, status.ERR_IMPLAUSIBLE),
            (0.5, status.OK)} <= seen


def test_glitch_inside_the_window_keeps_the_guarantee():
    """One sample of x1 read 4 m off (inside the ±4.2 m plausibility window of
    third_order_integral) is refused by the rate check, and e1 stays within the
    guaranteed final bound (C closed loop)."""
    d = design_for(str(ROOT / "examples" / "third_order_integral.yaml"))
    rs = resolve(Scenario(name="glitch", theta="initial", delta=0.0, duration=1.0), d)
    N = round(rs.duration / d.sample_time)
    noise = np.zeros((N + 1, d.nx))
    noise[5000, 0] = 4.0
    log = simulate.run_c(d, rs, noise=noise)
    assert log.codes[5000] == status.ERR_IMPLAUSIBLE
    assert np.count_nonzero(log.codes) == 1
    yd = np.array(d.functions["reference"].map(log.t.size)(log.t[None, :]), dtype=float)
    e1 = log.x[:, 0] - yd[0]
    assert np.max(np.abs(e1)) <= d.e1_final_bound
