"""Closed-loop simulation: the true plant [22] against the controller.

Two backends run the same loop with the same step semantics:

* ``c`` (default) compiles the generated C controller with a generated
  simulation loop and runs a whole run per call (theory §8: a Python call per
  sample costs ~1000x the law itself);
* ``python`` evaluates, sample by sample, the very CasADi functions the C
  kernel is printed from (:class:`PythonController`), with the C contract of
  ``init`` / ``step`` / ``step_k``: every status code of
  :mod:`dcarc_gen.codegen.status` (a state ``init`` never accepted included),
  the same plausibility limits, the safe u of the spec (a number or ``hold``),
  the field flags, ``step_k``'s time (phase k mod N with a period, the time
  window without), the state unchanged on error.

The plant is integrated by fixed-step RK4 with ``substeps`` steps per sample
and zero-order hold on u. There is one RK4: the CasADi function of
:func:`rk4_function`, printed into the C loop and evaluated by the Python one.
Measurement noise is drawn once in Python (seeded) and fed to both backends.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import casadi as ca
import numpy as np

from dcarc_gen.codegen import build
from dcarc_gen.codegen.cprinter import DOUBLE, prepare, print_function
from dcarc_gen.codegen.render import (
    CConfig,
    banner,
    diag_source,
    environment,
    kernel_sources,
    measured_names,
    plausibility_limits,
    render,
    table_values,
    time_model,
)
from dcarc_gen.codegen.status import (
    ERR_IMPLAUSIBLE,
    ERR_INPUT,
    ERR_NULL,
    ERR_NUMERIC,
    ERR_RANGE,
    ERR_UNINIT,
    FLAG_OUT_OF_DOMAIN,
    FLAG_OUT_OF_ENVELOPE,
    FLAG_OUT_OF_TIME,
    FLAG_SATURATED,
    OK,
    SAFE_U,
    name_of,
    safe_u_setting,
)
from dcarc_gen.design.pipeline import Design
from dcarc_gen.errors import SpecError
from dcarc_gen.spec.expressions import ExpressionError, parse_expression, to_casadi
from dcarc_gen.verify.scenarios import MODE_PARAMETERS, N_DELTA_MODES, ResolvedScenario

K_MAX = 2 ** 64 - 1             # step_k takes a uint64_t
FAMILY_SIZE = MODE_PARAMETERS * N_DELTA_MODES  # amplitudes, frequencies, phases of a family
N_PD = 2 * FAMILY_SIZE           # the Δ family, then the Δ_u family
RATIO_FLOOR = 1e-300             # |Δ|/δ with δ = 0 stays finite
NOISE_STREAM = 7919              # second seed word of the measurement noise


@dataclass
class RunLog:
    """Signals of one run, sampled at the controller's sample times.

    ``x``, ``theta_hat``, ``xc``, ``Delta``, ``delta`` have N+1 rows (t_0 … t_N, the
    state before each step and the final one); ``u`` and ``codes`` have N rows.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    theta_hat: np.ndarray
    xc: np.ndarray
    Delta: np.ndarray
    delta: np.ndarray
    codes: np.ndarray
    noise: np.ndarray
    backend: str


def _user_delta(expr: Any, syms: dict[str, ca.SX], what: str) -> ca.SX:
    if expr is None:
        return ca.SX(0)
    try:
        e = parse_expression(expr, set(syms))
    except ExpressionError as exc:
        raise SpecError(("scenarios", what), str(exc)) from None
    return to_casadi(e, syms)


def _family(pd: ca.SX, t: ca.SX) -> ca.SX:
    a, w = pd[:N_DELTA_MODES], pd[N_DELTA_MODES:2 * N_DELTA_MODES]
    ph = pd[2 * N_DELTA_MODES:]
    return sum((a[i] * ca.sin(w[i] * t + ph[i]) for i in range(N_DELTA_MODES)), ca.SX(0))


def plant_function(design: Design, delta_expr: Any, delta_u_expr: Any = None) -> ca.Function:
    """(t, x, w, θ, pd) -> (ẋ, Δ, δ) of the true plant [22] (or [42]: x ∋ u, w = v).

    With an unknown inertia θ is ϑ = [θ_0; θ] and θ_0 ẋ_n = u + f_0 + φᵀθ + Δ: the
    true plant divides by the true θ_0 (theory §10).
    Δ = Δ_user + δ·Σ a_i sin(ω_i t + φ_i) (and likewise Δ_u with δ_u); the
    reported Δ/δ pair is the one with the larger ratio |Δ|/δ.
    """
    m = design.model
    t = m.t
    u = m.u
    bs = u is not None
    xs = ca.vertcat(m.x, u) if u is not None else m.x
    w = ca.SX.sym("w")
    inertia = design.inertia is not None
    theta = ca.SX.sym("theta", design.n_p)
    th = theta[1:] if inertia else theta
    pd = ca.SX.sym("pd", N_PD)
    syms = {"t": t, **{s: m.x[i] for i, s in enumerate(m.state_names)}}
    if u is not None:
        syms[design.spec.plant.input] = u
    Delta = _user_delta(delta_expr, syms, "delta") + m.delta * _family(pd[:FAMILY_SIZE], t)
    f = m.f0 + ca.dot(m.phi, th) + Delta + (u if u is not None else w)
    if inertia:
        f = f / theta[0]
    xdot = ca.vertcat(m.x[1:], f) if m.n > 1 else f
    D_out, d_out = Delta, m.delta
    if bs:
        # the model sets φ_u, f_u0 and δ_u together with u (input dynamics)
        delta_u = cast(ca.SX, m.delta_u)
        Du = (_user_delta(delta_u_expr, syms, "delta_u")
              + delta_u * _family(pd[FAMILY_SIZE:], t))
        fu = cast(ca.SX, m.fu0) + ca.dot(cast(ca.SX, m.phi_u), theta) + Du + w
        xdot = ca.vertcat(xdot, fu)
        # report whichever uncertainty is closer to its bound
        r1 = ca.fabs(Delta) / ca.fmax(m.delta, RATIO_FLOOR)
        r2 = ca.fabs(Du) / ca.fmax(delta_u, RATIO_FLOOR)
        pick = r2 > r1
        D_out = ca.if_else(pick, Du, Delta)
        d_out = ca.if_else(pick, delta_u, m.delta)
    return ca.Function("plant", [t, xs, w, theta, pd], [xdot, D_out, d_out],
                       ["t", "x", "u", "theta", "pd"], ["xdot", "Delta", "delta"])


def rk4_function(plant: ca.Function) -> ca.Function:
    """(t, x, u, θ, pd, h) -> x after one classical RK4 step of length h, u held.

    The only plant integrator: printed into the C simulation loop, evaluated by
    the Python backend (both after :func:`~dcarc_gen.codegen.cprinter.prepare`).
    """
    t, u, h = ca.SX.sym("t"), ca.SX.sym("u"), ca.SX.sym("h")
    x = ca.SX.sym("x", plant.size1_in(1))
    th = ca.SX.sym("theta", plant.size1_in(3))
    pd = ca.SX.sym("pd", plant.size1_in(4))
    k1 = plant(t, x, u, th, pd)[0]
    k2 = plant(t + 0.5 * h, x + 0.5 * h * k1, u, th, pd)[0]
    k3 = plant(t + 0.5 * h, x + 0.5 * h * k2, u, th, pd)[0]
    k4 = plant(t + h, x + h * k3, u, th, pd)[0]
    x_next = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return ca.Function("rk4", [t, x, u, th, pd, h], [x_next],
                       ["t", "x", "u", "theta", "pd", "h"], ["x_next"])


def _noise(rs: ResolvedScenario, steps: int, n: int) -> np.ndarray:
    rng = np.random.default_rng([rs.seed, NOISE_STREAM])
    return rng.standard_normal((steps + 1, n)) * rs.noise_sigma


def _cache_root() -> Path:
    root = os.environ.get("DCARC_GEN_CACHE")
    if root:
        return Path(root)
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "dcarc-gen"


def _delta_pair(delta_expr: Any) -> tuple[Any, Any]:
    """A scenario's Δ (and Δ_u) expressions: one value, or a (Δ, Δ_u) pair."""
    if isinstance(delta_expr, tuple):
        return delta_expr
    return delta_expr, None


def simulator_sources(design: Design, delta_expr: Any = None, precision: str = "double"
                      ) -> dict[str, bytes]:
    """The C sources of controller (in ``precision``) + simulation loop (double)."""
    files = render(design, design.spec.model_dump_json().encode(), CConfig(precision))
    plant_f = plant_function(design, *_delta_pair(delta_expr))
    prefix = f"dcarc_{design.name}_sim_"
    plant = print_function(plant_f, prefix + "plant", DOUBLE,
                           scalars=frozenset({"t", "u", "Delta", "delta"}))
    rk4 = print_function(rk4_function(plant_f), prefix + "rk4", DOUBLE,
                         scalars=frozenset({"t", "u", "h"}))
    traj = None  # over an envelope, the scenario's trajectory (the C has no reference)
    if design.model.envelope is not None:
        traj = print_function(design.functions["reference"], prefix + "trajectory", DOUBLE,
                              scalars=frozenset({"t"}))
    step_k_args = ["&s", "k0 + (uint64_t)k", "xm", *(["yd"] if traj else []), "&ur"]
    sim = environment().get_template("sim.c.j2").render(
        banner=banner("sim.c.j2", "-", "c"), name=design.name, NAME=design.name.upper(),
        n=design.nx, nyd=design.nyd, np=design.n_p, nc=design.n_c,
        nc_alloc=max(design.n_c, 1), plant=plant, rk4=rk4, traj=traj,
        step_k_args=step_k_args)
    files[f"dcarc_{design.name}_sim.c"] = sim.encode()
    return {k: v for k, v in files.items() if k.endswith((".c", ".h"))}


def build_simulator(design: Design, delta_expr: Any = None, precision: str = "double") -> Path:
    """Compile controller + simulation loop into a shared library (cached by content)."""
    files = simulator_sources(design, delta_expr, precision)
    digest = hashlib.sha256()
    for k in sorted(files):
        digest.update(k.encode() + b"\0" + files[k] + b"\0")
    folder = _cache_root() / f"sim-{design.name}-{digest.hexdigest()[:20]}"
    lib = folder / "libsim.so"
    if lib.is_file():
        return lib
    folder.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=folder))
    for k, v in files.items():
        (tmp / k).write_bytes(v)
    out = tmp / "libsim.so"
    try:
        build.compile_shared(tmp, out)
        os.replace(out, lib)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return lib


def _steps(design: Design, rs: ResolvedScenario) -> int:
    return round(rs.duration / design.sample_time)


def _scenario_noise(design: Design, rs: ResolvedScenario, noise: np.ndarray | None
                    ) -> np.ndarray:
    N = _steps(design, rs)
    out = _noise(rs, N, design.nx) if noise is None else np.asarray(noise, dtype=float)
    if out.shape != (N + 1, design.nx):
        raise ValueError(f"noise must be {(N + 1, design.nx)}, got {out.shape}")
    return out


def _init_refused(rs: ResolvedScenario, code: int) -> SpecError:
    """The controller's init refused the scenario's first measurement: the scenario's fault."""
    return SpecError(("scenarios", rs.name), f"the controller's init refused the initial "
                     f"measurement (status {code}, {name_of(code)}): the initial state or its "
                     "noise is not finite or lies outside the plausibility limits")


def run_c(design: Design, rs: ResolvedScenario, lib_path: Path | None = None,
          noise: np.ndarray | None = None, *, k0: int | None = None,
          use_step_k: bool = True) -> RunLog:
    """One run through the compiled C controller (the code that runs on the target).

    ``noise`` overrides the scenario's measurement noise ((N+1) × NX, added to the
    x the controller sees; NaN/Inf entries model sensor faults). With ``k0`` the run
    starts at sample k0 (t = k0·T: init with the reference there, the plant at
    t = (k0 + k)·T) and calls ``step_k`` with the sample count, or, with
    ``use_step_k=False``, ``step`` with a dcarc_real time stamp (as naive firmware).
    """
    lib_path = lib_path or build_simulator(design, rs.delta_expr)
    lib = ctypes.CDLL(str(lib_path))
    P = ctypes.POINTER(ctypes.c_double)
    n, p, nc = design.nx, design.n_p, design.n_c
    N = _steps(design, rs)
    nz = np.ascontiguousarray(_scenario_noise(design, rs, noise), dtype=float)
    logs = {"x": np.zeros((N + 1, n)), "u": np.zeros(N), "th": np.zeros((N + 1, p)),
            "xc": np.zeros((N + 1, max(nc, 1))), "D": np.zeros(N + 1), "d": np.zeros(N + 1)}
    codes = np.zeros(N, dtype=np.intc)

    def ptr(a: Any) -> Any:
        return np.ascontiguousarray(a, dtype=float).ctypes.data_as(P)

    out = [*(logs[k].ctypes.data_as(P) for k in ("x", "u", "th", "xc", "D", "d")),
           codes.ctypes.data_as(ctypes.POINTER(ctypes.c_int))]
    if k0 is None:
        fn = getattr(lib, f"dcarc_{design.name}_sim_run")
        fn.argtypes = [P, P, P, ctypes.c_long, ctypes.c_int, P, P, P, P, P, P, P,
                       ctypes.POINTER(ctypes.c_int)]
        fn.restype = ctypes.c_int
        rc = fn(ptr(rs.theta), ptr(rs.delta_modes), ptr(rs.x0), N, rs.substeps, ptr(nz), *out)
        start = 0
    else:
        if not 0 <= k0 <= K_MAX - N:
            raise ValueError(f"k0 must be an integer in [0, 2**64 - N], got {k0!r}")
        fn = getattr(lib, f"dcarc_{design.name}_sim_run_k")
        fn.argtypes = [P, P, P, P, ctypes.c_uint64, ctypes.c_long, ctypes.c_int, P,
                       ctypes.c_int, P, P, P, P, P, P, ctypes.POINTER(ctypes.c_int)]
        fn.restype = ctypes.c_int
        yd0 = _dm(design.functions["reference"](float(k0) * design.sample_time))
        rc = fn(ptr(rs.theta), ptr(rs.delta_modes), ptr(rs.x0), ptr(yd0), k0, N, rs.substeps,
                ptr(nz), int(use_step_k), *out)
        start = int(k0)
    if rc != OK:
        raise _init_refused(rs, rc)
    t = (start + np.arange(N + 1)) * design.sample_time
    return RunLog(t=t, x=logs["x"], u=logs["u"], theta_hat=logs["th"], xc=logs["xc"][:, :nc],
                  Delta=logs["D"], delta=logs["d"], codes=codes, noise=nz, backend="c")


def _vector(values: Any) -> np.ndarray:
    return np.asarray(values, dtype=float).ravel()


def _dm(value: Any) -> np.ndarray:
    return np.array(value, dtype=float).ravel()


class PythonController:
    """The generated controller's C contract, in Python (double precision).

    ``init``, ``step`` and ``step_k`` return the status codes of
    :mod:`dcarc_gen.codegen.status` in the order the C checks them (NULL, a state
    ``init`` never accepted, range, non-finite input, plausibility, non-finite
    result); on any error the state (``theta_hat``, ``xc``, ``steps``, ``u_last``,
    ``flags``, ``flags_seen``) is unchanged and u is the spec's safe value (the
    last OK command with ``safe_u: hold``). The law is the prepared CasADi
    function the C kernel is printed from, and the plausibility limits, the
    domain, the time window and the table are the values printed into the C.
    ``None`` stands for a NULL pointer. A new instance is the zero-filled C
    struct: ``step`` refuses it until ``init``.

    Parameters
    ----------
    design : Design
    table_end : float, optional
        As ``--table``: ``step_k`` reads the same off-line table (without it,
        ``step_k`` evaluates the reference at k·T, as the C does).
    """

    def __init__(self, design: Design, table_end: float | None = None):
        with_table = table_end is not None
        self._law = {k.suffix: prepare(k.function) for k in kernel_sources(design, with_table)}
        env = design.model.envelope
        self._envelope = None if env is None else np.array(env, dtype=float)
        if "reference" not in self._law and "reference" in design.functions:
            # an envelope design run with a scenario's trajectory: the caller's reference
            self._law["reference"] = prepare(design.functions["reference"])
        self._diag_law = prepare(diag_source(design).function)
        lim = plausibility_limits(design)
        self._x_lo, self._x_hi, self._yd_abs = lim.x_lo, lim.x_hi, lim.yd_abs
        names = measured_names(design)
        self._dom_lo = np.array([design.spec.domain[s][0] for s in names], dtype=float)
        self._dom_hi = np.array([design.spec.domain[s][1] for s in names], dtype=float)
        self._table = table_values(design, table_end) if table_end is not None else None
        self._theta0 = np.asarray(design.theta0, dtype=float).copy()
        self._time = time_model(design)
        self._safe_u, self._hold = safe_u_setting(design.spec.controller.safe_u)
        self._u_limit = design.spec.controller.u_limit
        self._dx = np.asarray(design.sensor_steps, dtype=float)
        self.nx, self.nyd = design.nx, design.nyd
        self.sample_time = T = design.sample_time
        self._t_first = self._time.k_first * T - 0.5 * T
        self._t_last = self._time.k_last * T + 0.5 * T
        # before init: the zeros of a zero-initialised C state struct
        self.theta_hat = np.zeros(design.n_p)
        self.xc = np.zeros(design.n_c)
        self.steps = 0
        self.u_last = 0.0
        self.flags = 0
        self.flags_seen = 0
        self.x_last = np.zeros(design.nx)
        self.t_last, self.k_last, self.last_api = 0.0, 0, 0
        self.initialised = False
        self._diag_args: tuple[Any, ...] | None = None  # the inputs of the last OK law call

    @property
    def table_rows(self) -> int:
        return 0 if self._table is None else int(self._table.shape[0])

    @property
    def diag(self) -> dict[str, np.ndarray]:
        """What the law computed in the last OK ``step`` (or ``step_k`` without a table), as
        the C's DCARC_DIAG struct: output name -> values; empty before (evaluated on access)."""
        if self._diag_args is None:
            return {}
        f = self._diag_law
        vals = f(*self._diag_args)
        return {f.name_out(i): _dm(vals[i]) for i in range(3, f.n_out())}

    @property
    def out_of_domain(self) -> bool:
        """As ``dcarc_<name>_out_of_domain``."""
        mask = FLAG_OUT_OF_DOMAIN | FLAG_OUT_OF_TIME | FLAG_OUT_OF_ENVELOPE
        return self.initialised and bool(self.flags & mask)

    def reference(self, t: float) -> np.ndarray:
        """y_d(t), y_d'(t), … as ``dcarc_<name>_reference``."""
        return _dm(self._law["reference"](t))

    def _domain_flags(self, x: np.ndarray, yd: np.ndarray | None = None) -> int:
        """FLAG_OUT_OF_DOMAIN for x, and over an envelope FLAG_OUT_OF_ENVELOPE for yd."""
        outside = np.any(x < self._dom_lo) or np.any(x > self._dom_hi)
        flags = FLAG_OUT_OF_DOMAIN if outside else 0
        env = self._envelope
        if env is not None and yd is not None and (np.any(yd < env[:, 0]) or
                                                   np.any(yd > env[:, 1])):
            flags |= FLAG_OUT_OF_ENVELOPE
        return flags

    def _error_u(self) -> float:
        return self.u_last if (self._hold and self.initialised) else self._safe_u

    def init(self, x0: Any, yd0: Any) -> int:
        """θ̂ ← θ̂(0), x_c ← x_c(0) of [27], after step's input checks; the status code."""
        if x0 is None or yd0 is None:
            return ERR_NULL
        x0, yd0 = _vector(x0), _vector(yd0)
        if not (np.all(np.isfinite(x0)) and np.all(np.isfinite(yd0))):
            return ERR_INPUT
        if not self._plausible(x0, yd0):
            return ERR_IMPLAUSIBLE
        xc0 = _dm(self._law["xc0"](x0, yd0))
        if not np.all(np.isfinite(xc0)):
            return ERR_NUMERIC
        self.theta_hat, self.xc, self.steps = self._theta0.copy(), xc0, 0
        self.u_last = self._safe_u
        self.x_last, self.t_last, self.k_last, self.last_api = x0.copy(), 0.0, 0, 0
        self.flags = self.flags_seen = self._domain_flags(x0, yd0)
        self._diag_args = None
        self.initialised = True
        return OK

    def _plausible(self, x: np.ndarray, yd: np.ndarray | None) -> bool:
        if np.any(x < self._x_lo) or np.any(x > self._x_hi):
            return False
        return yd is None or not np.any(np.abs(yd) > self._yd_abs)

    def resync(self) -> None:
        """As the driver's ``resync``: the next step is not rate-checked."""
        self.last_api = 0

    def _rate_ok(self, x: np.ndarray, samples: float) -> bool:
        """As dcarc_rate_ok: x moved at most max(1, samples)·dx_max since the last OK x."""
        samples = samples if samples >= 1.0 else 1.0
        moved = np.abs(x - self.x_last) > samples * self._dx
        return not np.any(moved & (self._dx > 0))

    def _commit(self, out: Any, flags: int, diag_args: tuple[Any, ...] | None,
                last: tuple[np.ndarray, float, int, int]) -> tuple[int, float]:
        u, th, xc = float(out[0]), _dm(out[1]), _dm(out[2])
        if not (np.isfinite(u) and np.all(np.isfinite(th)) and np.all(np.isfinite(xc))):
            return ERR_NUMERIC, self._error_u()
        if self._u_limit is not None and abs(u) >= self._u_limit:
            flags |= FLAG_SATURATED
        self.theta_hat, self.xc, self.steps = th, xc, self.steps + 1
        self.x_last, self.t_last, self.k_last, self.last_api = last[0].copy(), *last[1:]
        self.u_last, self.flags = u, flags
        self.flags_seen |= flags
        if diag_args is not None:
            self._diag_args = diag_args
        return OK, u

    def step(self, t: Any, x: Any, yd: Any) -> tuple[int, float]:
        """One sample at time t: (status, u)."""
        if t is None or x is None or yd is None:
            return ERR_NULL, self._error_u()
        if not self.initialised:
            return ERR_UNINIT, self._error_u()
        t, x, yd = float(t), _vector(x), _vector(yd)
        if not (np.isfinite(t) and np.all(np.isfinite(x)) and np.all(np.isfinite(yd))):
            return ERR_INPUT, self._error_u()
        if not self._plausible(x, yd) or (
                self.last_api == 1 and
                not self._rate_ok(x, abs(t - self.t_last) / self.sample_time)):
            return ERR_IMPLAUSIBLE, self._error_u()
        flags = self._domain_flags(x, yd)
        if not self._time.all_time and (t < self._t_first or t > self._t_last):
            flags |= FLAG_OUT_OF_TIME
        args = (t, x, self.xc, self.theta_hat, yd)
        return self._commit(self._law["control"](*args), flags, args, (x, t, 0, 1))

    def step_k(self, k: int, x: Any, yd: Any = None) -> tuple[int, float]:
        """One sample at t = k·T (k the sample count): the reference from the off-line
        table, or at the phase (k mod N)·T with a period, or at k·T inside the time window
        (ERR_RANGE outside it), or over an envelope the caller's ``yd``: (status, u)."""
        if isinstance(k, bool) or int(k) != k or not 0 <= int(k) <= K_MAX:
            raise ValueError(f"step_k: k must be an integer in [0, 2**64), got {k!r}")
        k = int(k)
        env = self._envelope is not None
        if x is None or (env and yd is None):
            return ERR_NULL, self._error_u()
        if not self.initialised:
            return ERR_UNINIT, self._error_u()
        tm = self._time
        if self._table is not None:
            if k >= self.table_rows:
                return ERR_RANGE, self._error_u()
        elif not tm.all_time and not tm.k_first <= k <= tm.k_last:
            return ERR_RANGE, self._error_u()
        x = _vector(x)
        yd = _vector(yd) if env else None
        if not np.all(np.isfinite(x)) or (yd is not None and not np.all(np.isfinite(yd))):
            return ERR_INPUT, self._error_u()
        if not self._plausible(x, yd) or (
                self.last_api == 2 and not self._rate_ok(x, float(abs(k - self.k_last)))):
            return ERR_IMPLAUSIBLE, self._error_u()
        flags = self._domain_flags(x, yd)
        if self._table is not None:
            row = self._table[k]
            t = float(k) * self.sample_time
            return self._commit(self._law["control_tab"](t, x, self.xc, self.theta_hat,
                                                         row[: self.nyd], row[self.nyd:]),
                                flags, None, (x, t, k, 2))
        t = float(k % tm.period_samples if tm.periodic else k) * self.sample_time
        args = (t, x, self.xc, self.theta_hat, self.reference(t) if yd is None else yd)
        return self._commit(self._law["control"](*args), flags, args, (x, t, k, 2))


def run_python(design: Design, rs: ResolvedScenario, noise: np.ndarray | None = None,
               *, k0: int | None = None) -> RunLog:
    """The same run as :func:`run_c`, with :class:`PythonController` (reference backend);
    with ``k0``, from sample k0 on through ``step_k``, as :func:`run_c` with ``k0``."""
    plant_f = plant_function(design, *_delta_pair(rs.delta_expr))
    plant, rk4 = prepare(plant_f), prepare(rk4_function(plant_f))
    ctl = PythonController(design)
    envelope = design.model.envelope is not None  # step_k takes the trajectory's yd
    n, p, nc = design.nx, design.n_p, design.n_c
    N = _steps(design, rs)
    nz = _scenario_noise(design, rs, noise)
    T = design.sample_time
    h = T / rs.substeps
    start = 0 if k0 is None else int(k0)
    x = np.asarray(rs.x0, dtype=float).copy()
    yd0 = ctl.reference(0.0) if k0 is None else _dm(design.functions["reference"](start * T))
    code = ctl.init(x + nz[0], yd0)
    if code != OK:
        raise _init_refused(rs, code)
    X, U = np.zeros((N + 1, n)), np.zeros(N)
    TH, XC = np.zeros((N + 1, p)), np.zeros((N + 1, nc))
    D, d = np.zeros(N + 1), np.zeros(N + 1)
    codes = np.zeros(N, dtype=np.intc)
    u = SAFE_U
    for k in range(N + 1):
        t = (start + k) * T
        _, Dk, dk = plant(t, x, u, rs.theta, rs.delta_modes)
        X[k], TH[k], XC[k] = x, ctl.theta_hat, ctl.xc
        D[k], d[k] = float(Dk), float(dk)
        if k == N:
            break
        if k0 is None:
            codes[k], u = ctl.step(t, x + nz[k], ctl.reference(t))
        else:
            codes[k], u = ctl.step_k(start + k, x + nz[k],
                                     *([ctl.reference(t)] if envelope else []))
        U[k] = u
        for j in range(rs.substeps):
            x = _dm(rk4(t + j * h, x, u, rs.theta, rs.delta_modes, h))
    return RunLog(t=(start + np.arange(N + 1)) * T, x=X, u=U, theta_hat=TH, xc=XC, Delta=D,
                  delta=d, codes=codes, noise=nz, backend="python")


def run(design: Design, rs: ResolvedScenario, backend: str = "c",
        lib_path: Path | None = None) -> RunLog:
    """Simulate one resolved scenario with the chosen backend (``c`` or ``python``)."""
    if backend == "c":
        return run_c(design, rs, lib_path)
    if backend == "python":
        return run_python(design, rs)
    raise ValueError(f"backend must be 'c' or 'python', got {backend!r}")
