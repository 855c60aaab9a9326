"""Closed-loop simulation: the true plant [22] against the controller.

Two backends run the same loop: ``c`` (default) compiles the generated C
controller with a generated simulation loop and runs a whole run per call
(codegen note 4: a Python call per sample costs ~1000× the law itself), and
``python`` evaluates the design's CasADi functions sample by sample, as an
independent reference for the C. The plant is integrated by fixed-step RK4
with ``substeps`` steps per sample and zero-order hold on u; measurement
noise is drawn once in Python (seeded) and fed to both backends.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from dcarc_gen.codegen import build
from dcarc_gen.codegen.render import CConfig, _banner, _env, render
from dcarc_gen.codegen.cprinter import DOUBLE, print_function
from dcarc_gen.design.pipeline import Design
from dcarc_gen.errors import SpecError
from dcarc_gen.spec.expressions import ExpressionError, parse_expression, to_casadi
from dcarc_gen.verify.scenarios import N_DELTA_MODES, ResolvedScenario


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


N_PD = 6 * N_DELTA_MODES  # modes of the Δ family, then of the Δ_u family


def _user_delta(expr, syms, what):
    if expr is None:
        return ca.SX(0)
    try:
        e = parse_expression(expr, set(syms))
    except ExpressionError as exc:
        raise SpecError(("scenarios", what), str(exc)) from None
    return to_casadi(e, syms)


def _family(pd, t):
    a, w, ph = pd[:N_DELTA_MODES], pd[N_DELTA_MODES:2 * N_DELTA_MODES], pd[2 * N_DELTA_MODES:]
    return sum((a[i] * ca.sin(w[i] * t + ph[i]) for i in range(N_DELTA_MODES)), ca.SX(0))


def plant_function(design: Design, delta_expr, delta_u_expr=None) -> ca.Function:
    """(t, x, w, θ, pd) -> (ẋ, Δ, δ) of the true plant [22] (or [42]: x ∋ u, w = v).

    Δ = Δ_user + δ·Σ a_i sin(ω_i t + φ_i) (and likewise Δ_u with δ_u); the
    reported Δ/δ pair is the one with the larger ratio |Δ|/δ.
    """
    m = design.model
    t = m.t
    bs = m.u is not None
    xs = ca.vertcat(m.x, m.u) if bs else m.x
    w = ca.SX.sym("w")
    theta = ca.SX.sym("theta", m.p)
    pd = ca.SX.sym("pd", N_PD)
    syms = {"t": t, **{s: m.x[i] for i, s in enumerate(m.state_names)}}
    if bs:
        syms[design.spec.plant.input] = m.u
    Delta = _user_delta(delta_expr, syms, "delta") + m.delta * _family(pd[:9], t)
    f = m.f0 + ca.dot(m.phi, theta) + Delta + (m.u if bs else w)
    xdot = ca.vertcat(m.x[1:], f) if m.n > 1 else f
    D_out, d_out = Delta, m.delta
    if bs:
        Du = _user_delta(delta_u_expr, syms, "delta_u") + m.delta_u * _family(pd[9:], t)
        fu = m.fu0 + ca.dot(m.phi_u, theta) + Du + w
        xdot = ca.vertcat(xdot, fu)
        # report whichever uncertainty is closer to its bound
        r1 = ca.fabs(Delta) / ca.fmax(m.delta, 1e-300)
        r2 = ca.fabs(Du) / ca.fmax(m.delta_u, 1e-300)
        pick = r2 > r1
        D_out = ca.if_else(pick, Du, Delta)
        d_out = ca.if_else(pick, m.delta_u, m.delta)
    return ca.Function("plant", [t, xs, w, theta, pd], [xdot, D_out, d_out],
                       ["t", "x", "u", "theta", "pd"], ["xdot", "Delta", "delta"])


def _noise(rs: ResolvedScenario, steps: int, n: int) -> np.ndarray:
    rng = np.random.default_rng([rs.seed, 7919])
    return rng.standard_normal((steps + 1, n)) * rs.noise_sigma


def _cache_root() -> Path:
    root = os.environ.get("DCARC_GEN_CACHE")
    if root:
        return Path(root)
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "dcarc-gen"


def _delta_pair(delta_expr):
    """A scenario's Δ (and Δ_u) expressions: one value, or a (Δ, Δ_u) pair."""
    if isinstance(delta_expr, tuple):
        return delta_expr
    return delta_expr, None


def simulator_sources(design: Design, delta_expr=None, precision: str = "double"
                      ) -> dict[str, bytes]:
    """The C sources of controller (in ``precision``) + simulation loop (double)."""
    files = render(design, design.spec.model_dump_json().encode(), CConfig(precision))
    plant = print_function(plant_function(design, *_delta_pair(delta_expr)),
                           f"dcarc_{design.name}_sim_plant", DOUBLE)
    plant.signature = "static " + plant.signature("double")  # type: ignore[assignment]
    sim = _env().get_template("sim.c.j2").render(
        banner=_banner("sim.c.j2", "-", "c"), name=design.name, NAME=design.name.upper(),
        n=design.nx, nyd=design.nyd, np=design.n_p, nc=design.n_c,
        nc_alloc=max(design.n_c, 1), plant=plant)
    files[f"dcarc_{design.name}_sim.c"] = sim.encode()
    return {k: v for k, v in files.items() if k.endswith((".c", ".h"))}


def build_simulator(design: Design, delta_expr=None, precision: str = "double") -> Path:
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
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
    return lib


def run_c(design: Design, rs: ResolvedScenario, lib_path: Path | None = None,
          noise: np.ndarray | None = None) -> RunLog:
    """One run through the compiled C controller (the code that runs on the target).

    ``noise`` overrides the scenario's measurement noise ((N+1) × NX, added to the
    x the controller sees; NaN/Inf entries model sensor faults).
    """
    lib_path = lib_path or build_simulator(design, rs.delta_expr)
    lib = ctypes.CDLL(str(lib_path))
    fn = getattr(lib, f"dcarc_{design.name}_sim_run")
    P = ctypes.POINTER(ctypes.c_double)
    fn.argtypes = [P, P, P, ctypes.c_long, ctypes.c_int, P, P, P, P, P, P, P,
                   ctypes.POINTER(ctypes.c_int)]
    fn.restype = ctypes.c_int
    n, p, nc = design.nx, design.n_p, design.n_c
    N = int(round(rs.duration / design.sample_time))
    noise = _noise(rs, N, n) if noise is None else np.asarray(noise, dtype=float)
    if noise.shape != (N + 1, n):
        raise ValueError(f"noise must be {(N + 1, n)}, got {noise.shape}")
    logs = dict(x=np.zeros((N + 1, n)), u=np.zeros(N), th=np.zeros((N + 1, p)),
                xc=np.zeros((N + 1, max(nc, 1))), D=np.zeros(N + 1), d=np.zeros(N + 1))
    codes = np.zeros(N, dtype=np.intc)

    def ptr(a):
        return np.ascontiguousarray(a, dtype=float).ctypes.data_as(P)

    theta = np.ascontiguousarray(rs.theta, dtype=float)
    modes = np.ascontiguousarray(rs.delta_modes, dtype=float)
    x0 = np.ascontiguousarray(rs.x0, dtype=float)
    nz = np.ascontiguousarray(noise, dtype=float)
    rc = fn(ptr(theta), ptr(modes), ptr(x0), N, rs.substeps, nz.ctypes.data_as(P),
            *(logs[k].ctypes.data_as(P) for k in ("x", "u", "th", "xc", "D", "d")),
            codes.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
    if rc != 0:
        raise RuntimeError(f"simulation of {rs.name}: init failed with status {rc}")
    t = np.arange(N + 1) * design.sample_time
    return RunLog(t=t, x=logs["x"], u=logs["u"], theta_hat=logs["th"], xc=logs["xc"][:, :nc],
                  Delta=logs["D"], delta=logs["d"], codes=codes, noise=noise, backend="c")


def _rk4_function(design: Design, plant: ca.Function, substeps: int) -> ca.Function:
    m = design.model
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", design.nx)
    u = ca.SX.sym("u")
    th = ca.SX.sym("theta", m.p)
    pd = ca.SX.sym("pd", N_PD)
    h = design.sample_time / substeps
    xs = x
    for j in range(substeps):
        ts = t + j * h
        k1 = plant(ts, xs, u, th, pd)[0]
        k2 = plant(t + (j + 0.5) * h, xs + 0.5 * h * k1, u, th, pd)[0]
        k3 = plant(t + (j + 0.5) * h, xs + 0.5 * h * k2, u, th, pd)[0]
        k4 = plant(t + (j + 1.0) * h, xs + h * k3, u, th, pd)[0]
        xs = xs + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return ca.Function("rk4", [t, x, u, th, pd], [xs])


def run_python(design: Design, rs: ResolvedScenario) -> RunLog:
    """The same run evaluated with the design's CasADi functions (reference backend)."""
    plant = plant_function(design, *_delta_pair(rs.delta_expr))
    rk4 = _rk4_function(design, plant, rs.substeps)
    ctrl = design.functions["control"]
    ref = design.functions["reference"]
    names = ctrl.name_out()
    iu, ith, ixc = names.index("u"), names.index("theta_next"), names.index("xc_next")
    n, p, nc = design.nx, design.n_p, design.n_c
    N = int(round(rs.duration / design.sample_time))
    noise = _noise(rs, N, n)
    T = design.sample_time
    x = rs.x0.astype(float).copy()
    yd0 = np.array(ref(0.0), dtype=float).ravel()
    th = design.theta0.copy()
    xc = design.xc0(x + noise[0], yd0)
    X, U = np.zeros((N + 1, n)), np.zeros(N)
    TH, XC = np.zeros((N + 1, p)), np.zeros((N + 1, nc))
    D, d = np.zeros(N + 1), np.zeros(N + 1)
    codes = np.zeros(N, dtype=np.intc)
    u = 0.0
    for k in range(N + 1):
        t = k * T
        _, Dk, dk = plant(t, x, u, rs.theta, rs.delta_modes)
        X[k], TH[k], XC[k] = x, th, xc
        D[k], d[k] = float(Dk), float(dk)
        if k == N:
            break
        xm = x + noise[k]
        out = ctrl(t, xm, xc, th, np.array(ref(t), dtype=float).ravel())
        u_new = float(out[iu])
        th_new = np.array(out[ith], dtype=float).ravel()
        xc_new = np.array(out[ixc], dtype=float).ravel()
        if np.isfinite(u_new) and np.all(np.isfinite(th_new)) and np.all(np.isfinite(xc_new)):
            u, th, xc = u_new, th_new, xc_new
        else:
            u, codes[k] = 0.0, 3
        U[k] = u
        x = np.array(rk4(t, x, u, rs.theta, rs.delta_modes), dtype=float).ravel()
    return RunLog(t=np.arange(N + 1) * T, x=X, u=U, theta_hat=TH, xc=XC, Delta=D, delta=d,
                  codes=codes, noise=noise, backend="python")


def run(design: Design, rs: ResolvedScenario, backend: str = "c", lib_path=None) -> RunLog:
    """Simulate one resolved scenario with the chosen backend (``c`` or ``python``)."""
    if backend == "c":
        return run_c(design, rs, lib_path)
    if backend == "python":
        return run_python(design, rs)
    raise ValueError(f"backend must be 'c' or 'python', got {backend!r}")
