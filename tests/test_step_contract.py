"""One step semantics: the compiled C controller and the Python backend's step agree
call by call, on faulty inputs too (status code, u, theta_hat, x_c, steps).

The expected status codes are written down here from the documented contract
(README / header: 2 for NaN or Inf in t, x, yd; 5 beyond the plausibility
limits; 3 for a non-finite result; 4 for k outside the table; 1 for NULL), and
the plausibility limits are recomputed from the spec (domain widened by
sensor_margin widths), not read from the generated code.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from helpers import ROOT, design_for, generate_into, import_wrapper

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
        return self.c.theta_hat, self.c.xc, self.c.steps

    def set_state(self, theta, xc):
        self.c.theta_hat, self.c.xc = theta, xc


class _Py:
    def __init__(self, d, table_end):
        self.p = simulate.PythonController(d, table_end)

    def init(self, x0, yd0):
        return self.p.init(x0, yd0)

    def step(self, t, x, yd):
        return self.p.step(t, x, yd)

    def step_k(self, k, x):
        return self.p.step_k(k, x)

    def step_null(self, t, x, yd, which):
        return self.p.step(t, None if which == "x" else x, None if which == "yd" else yd)

    def state(self):
        return self.p.theta_hat, self.p.xc, self.p.steps

    def set_state(self, theta, xc):
        self.p.theta_hat, self.p.xc = np.array(theta, float), np.array(xc, float)


def _limits(d):
    """Plausibility box of x, from the spec: the domain widened by sensor_margin widths."""
    names = list(d.spec.plant.states) + ([d.spec.plant.input] if d.backstepping else [])
    dom = np.array([d.spec.domain[s] for s in names], dtype=float)
    m = d.spec.controller.limits.sensor_margin
    w = dom[:, 1] - dom[:, 0]
    return dom, dom[:, 0] - m * w, dom[:, 1] + m * w


def _sequence(d, table):
    """(call, args, expected status or None when it depends on the law) of one session."""
    dom, lo, hi = _limits(d)
    T = d.sample_time
    ref = d.functions["reference"]

    def yd(t):
        return np.array(ref(t), dtype=float).ravel()

    x0 = np.clip(np.r_[yd(0.0)[: d.n], np.zeros(d.nx - d.n)], dom[:, 0], dom[:, 1])
    mid = 0.5 * (dom[:, 0] + dom[:, 1])
    seq = [("init", (np.full(d.nx, np.nan), yd(0.0)), status.ERR_INPUT),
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
    far = x0.copy()
    far[-1] = hi[-1] + 1e6 * (hi[-1] - lo[-1])  # far outside the domain: a sensor fault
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
    seq.append(("nan_state", (12 * T, x0, yd(12 * T)), status.ERR_NUMERIC))
    seq += normal[1:]
    if table is not None:
        rows = int(np.floor(table / T + 1e-9)) + 1
        seq += [("step_k", (-1, x0), status.ERR_RANGE), ("step_k", (rows, x0), status.ERR_RANGE),
                ("step_k", (2, bad_x), status.ERR_INPUT),
                ("step_k", (3, far), status.ERR_IMPLAUSIBLE),
                ("step_k", (4, x0), status.OK), ("step_k", (rows - 1, x0), status.OK)]
    seq.append(("step", (20 * T, x0, yd(20 * T)), status.OK))
    return seq


@pytest.mark.parametrize("stem", IDS)
def test_faulty_sequence_same_in_c_and_python(stem, tmp_path):
    spec = ROOT / "examples" / f"{stem}.yaml"
    d = design_for(str(spec))
    table = TABLE_END if d.backstepping is None else None
    _, folder = generate_into(spec, tmp_path, "double", table_end=table)
    sides = {"c": _C(import_wrapper(folder)), "python": _Py(d, table)}
    seen = set()
    for call, args, want in _sequence(d, table):
        before = {k: s.state() for k, s in sides.items()}
        if call == "nan_state":
            theta, xc, _ = before["c"]
            for s in sides.values():
                s.set_state(np.full_like(theta, np.nan), xc)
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
        th_c, xc_c, n_c = after["c"]
        th_p, xc_p, n_p = after["python"]
        assert _close(th_c, th_p) and _close(xc_c, xc_p) and n_c == n_p, where
        if code_c != status.OK and call != "nan_state":
            b_th, b_xc, b_n = before["c"]
            assert np.array_equal(th_c, b_th) and np.array_equal(xc_c, b_xc) and n_c == b_n, \
                where  # state unchanged on error
    wanted = {status.OK, status.ERR_NULL, status.ERR_INPUT, status.ERR_NUMERIC,
              status.ERR_IMPLAUSIBLE} | ({status.ERR_RANGE} if table is not None else set())
    assert wanted <= seen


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


@pytest.mark.parametrize("stem", IDS)
def test_closed_loop_backends_identical_with_sensor_faults(stem):
    """run_c and run_python: the same codes at the same samples, and the same signals
    (one RK4, one step): equal to 1e-12 over a run with NaN, Inf and 1e300 readings."""
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    rs = resolve(Scenario(name="faults", theta="random", delta="random", duration=0.25,
                          noise={d.model.state_names[-1]: 1e-4}, seed=8), d)
    N = round(rs.duration / d.sample_time)
    rng = np.random.default_rng(4)
    noise = rng.standard_normal((N + 1, d.nx)) * 1e-4
    faults = {300: np.nan, 900: np.inf, 1500: -np.inf, 2100: 1e300}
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
