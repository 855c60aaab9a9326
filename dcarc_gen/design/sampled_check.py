"""Theory meets the sampled loop: gain ranges over the domain and their check.

The Theorem 3 conditions are continuous-time and sufficient; the generated
controller runs at sample time T with zero-order hold. This module

* evaluates k_s1 [34], h [14] and the total feedback gain on ξ,
  G = k_s1 + h²/(4ε) (quadratic [36]) or k_s1 + κh²/ε (slope of tanh [15]),
  over a grid of the operating domain and time window;
* checks G·T (warn above ``warn_gain_T``, refuse above ``max_gain_T``), and
  the spectral radius of the linearised sampled error loop (chain of
  integrators with ZOH, compensator by exact ZOH) over the whole gain range,
  and finds the largest total gain that loop bears;
* says whether the Theorem 3 guarantee is certified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.linalg as sla

from dcarc_gen.spec.schema import source_map

GRID_POINTS = 4096   # state-grid size (all states together)
TIME_POINTS = 64


@dataclass
class GainReport:
    """Ranges over the domain and the sampled-data numbers."""

    k_s1: tuple
    k_required: tuple
    h: tuple
    gain_total: tuple
    cross_gain: float          # ‖B_ξᵀ P_ξ‖, the gain on x_ξ in α_s1
    gain_T: float              # max total gain × T
    rho_at_max: float          # spectral radius of the sampled linear loop at max gain
    rho_at_min: float
    gain_bearable: float       # largest total gain with ρ < 1 (nan if none)
    fastest_pole_T: float      # max |eig A_ξ| × T (or k_ξ T for n = 1 w/o compensator)
    samples: int


def _grid(spec, model, time_dependent: bool):
    n = model.n
    per = int(min(41, max(3, round(GRID_POINTS ** (1.0 / n)))))
    axes = [np.linspace(*spec.domain[s], per) for s in model.state_names]
    mesh = np.meshgrid(*axes, indexing="ij")
    X = np.vstack([g.ravel() for g in mesh])
    t0, t1 = spec.time_window()
    T = np.linspace(t0, t1, TIME_POINTS if time_dependent else 1)
    tt = np.repeat(T, X.shape[1])
    XX = np.tile(X, (1, T.size))
    return tt, XX


def _eval_on_grid(exprs, t_sym, x_sym, spec, model):
    f = ca.Function("g", [t_sym, x_sym], exprs)
    time_dep = any(ca.depends_on(e, t_sym) for e in exprs)
    tt, XX = _grid(spec, model, time_dep)
    N = tt.size
    fm = f.map(N, "serial")
    out = fm(ca.DM(tt).T, ca.DM(XX))
    if not isinstance(out, (list, tuple)):
        out = [out]
    return [np.array(o, dtype=float).ravel() for o in out], N


def max_over_domain(expr, model, spec) -> float:
    """Max of |expr(x, t)| over the domain grid (expr in the model's x and t)."""
    if not isinstance(expr, ca.SX):
        expr = ca.SX(expr)
    (vals,), _ = _eval_on_grid([expr], model.t, model.x, spec, model)
    return float(np.max(np.abs(vals)))


def check_reference_in_domain(spec, model) -> None:
    """x_d(t) must stay in the domain box: the δ_φ bound [23] relies on it."""
    smap = source_map(spec)
    t0, t1 = spec.time_window()
    ts = np.linspace(t0, t1, 4001)
    ref = ca.Function("r", [model.t], [ca.vertcat(*model.yd[: model.n])])
    vals = np.array(ref.map(ts.size)(ca.DM(ts).T), dtype=float)
    for i, name in enumerate(model.state_names):
        lo, hi = spec.domain[name]
        row = vals[i]
        if not np.all(np.isfinite(row)):
            raise smap.error(("reference",), f"y_d^({i}) is not finite on the time window "
                             f"[{t0:g}, {t1:g}]")
        k = int(np.argmax(np.maximum(row - hi, lo - row)))
        if row[k] < lo or row[k] > hi:
            raise smap.error(("domain", name), f"the reference leaves the domain: the desired "
                             f"{name} is {row[k]:.4g} at t = {ts[k]:.4g} s, outside "
                             f"[{lo:g}, {hi:g}]; widen the domain or slow the reference")


def _plant_values_check(spec, model) -> None:
    smap = source_map(spec)
    exprs = [model.delta, model.f0] + [model.phi[i] for i in range(model.p)]
    vals, _ = _eval_on_grid(exprs, model.t, model.x, spec, model)
    names = [("plant", "delta"), ("plant", "dynamics" if spec.plant.dynamics is not None
                                  else "known")] + \
        [("plant", "dynamics") if spec.plant.dynamics is not None else
         ("plant", "parameters", q, "regressor") for q in model.param_names]
    for v, path in zip(vals, names):
        if not np.all(np.isfinite(v)):
            raise smap.error(path, "the expression is not finite somewhere in the operating "
                             "domain (division by zero, log or sqrt of a negative value?)")
    if np.min(vals[0]) < 0:
        raise smap.error(("plant", "delta"), f"δ(x, t) must be ≥ 0 (it bounds |Δ|); it is "
                         f"{np.min(vals[0]):.4g} somewhere in the domain")


def sampled_loop_matrix(lin, n: int, gain: float, T: float) -> np.ndarray:
    """Closed-loop matrix of the linear error loop sampled at T (ZOH on u).

    State z = [e_1..e_n, x_c]; w = ė_n-input = −G ξ − C_c(A_c x_c + B_c e_1)
    − lᵀ[e_2..e_n] − B_ξᵀP_ξ x_ξ, i.e. the linear part of α_s1 + α_s2 with the
    total gain G on ξ; x_c is updated by its exact ZOH discretisation.
    """
    nc = lin.n_c
    F_e = gain * lin.L_xi.copy()
    F_c = gain * lin.C_c.ravel().copy() if nc else np.zeros(0)
    if nc:
        F_c += (lin.C_c @ lin.A_c).ravel()
        F_e[0] += float((lin.C_c @ lin.B_c).item())
    if n >= 2:
        F_e[1:] += lin.l
    if lin.m:
        r = (lin.B_xi.T @ lin.P_xi).ravel()
        F_c += r[:nc]
        F_e[: n - 1] += r[nc:]
    S = np.zeros((n + 1, n + 1))
    for i in range(n - 1):
        S[i, i + 1] = 1.0
    S[n - 1, n] = 1.0
    E = sla.expm(S * T)
    Phi, Gam = E[:n, :n], E[:n, n:]
    M = np.zeros((n + nc, n + nc))
    M[:n, :n] = Phi - Gam @ F_e.reshape(1, -1)
    if nc:
        from dcarc_gen.design.linear import zoh

        Ad, Bd = zoh(lin.A_c, lin.B_c, T)
        M[:n, n:] = -Gam @ F_c.reshape(1, -1)
        M[n:, 0] = Bd.ravel()
        M[n:, n:] = Ad
    return M


def spectral_radius(lin, n, gain, T) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(sampled_loop_matrix(lin, n, gain, T)))))


def _bearable(lin, n, g_lo, T) -> float:
    """Largest total gain ≥ g_lo for which the sampled linear loop is stable."""
    g = max(g_lo, 1e-9)
    if spectral_radius(lin, n, g, T) >= 1:
        return float("nan")
    hi = g
    for _ in range(200):
        hi *= 1.5
        if spectral_radius(lin, n, hi, T) >= 1:
            break
    else:
        return float("inf")
    lo = hi / 1.5
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if spectral_radius(lin, n, mid, T) < 1:
            lo = mid
        else:
            hi = mid
    return lo


def gain_report(spec, model, lin, parts, funcs) -> GainReport:
    """Gain ranges over the domain and the sampled-data numbers."""
    _plant_values_check(spec, model)
    t, x = parts["t"], parts["x"]
    ref_t = ca.substitute(ca.vertcat(*model.yd[: model.n + 1]), model.t, t)
    exprs = [ca.substitute(parts[k], parts["yd"], ref_t) for k in ("k_s1", "k_req", "h")]
    total = exprs[0] + ca.substitute(parts["g_robust"], parts["yd"], ref_t)
    (ks, kr, hh, gt), N = _eval_on_grid(exprs + [total], t, x, spec, model)
    T = spec.controller.sample_time
    n = spec.n
    rng = lambda v: (float(np.min(v)), float(np.max(v)))  # noqa: E731
    g_lo, g_hi = rng(gt)
    if not (math.isfinite(g_lo) and math.isfinite(g_hi)):
        raise source_map(spec).error(("controller",), "the feedback gain is not finite "
                                     "somewhere in the domain")
    cross = float(np.linalg.norm(lin.B_xi.T @ lin.P_xi)) if lin.m else 0.0
    fast = float(np.max(np.abs(lin.poles))) if lin.m else 0.0
    fast = max(fast, spec.controller.k_xi)
    rhos = [spectral_radius(lin, n, g, T) for g in np.geomspace(max(g_lo, 1e-9),
                                                                  max(g_hi, 1e-9), 25)]
    return GainReport(k_s1=rng(ks), k_required=rng(kr), h=rng(hh), gain_total=(g_lo, g_hi),
                      cross_gain=cross, gain_T=g_hi * T, rho_at_max=rhos[-1],
                      rho_at_min=rhos[0] if rhos else float("nan"),
                      gain_bearable=_bearable(lin, n, g_lo if max(rhos) < 1 else 1e-9, T),
                      fastest_pole_T=fast * T, samples=N)


def certify(spec, law, rep: GainReport, delta_phi_auto) -> tuple[bool, list]:
    """Whether the Theorem 3 (or 1/2) guarantee is certified, with the reasons."""
    c = spec.controller
    lines = []
    ok = True
    if law == "arc":
        lines.append("ARC (§1): the regressor uses the measured state; no δ_φ is needed.")
    elif delta_phi_auto is not None:
        lines.append("δ_φ [23]: sound interval bound over the domain × Ω_θ (auto).")
    else:
        lines.append("δ_φ [23]: given explicitly; the guarantee assumes it is a valid bound.")
    if c.k_s1 == "auto":
        lines.append("k_s1 = k_ξ + δ_ξ + δ_x²/(2k_0): [34] holds by construction.")
    else:
        need = rep.k_required[1]
        if float(c.k_s1) >= need:
            lines.append(f"k_s1 = {float(c.k_s1):g} ≥ max required {need:.6g} over the "
                         "domain grid: [34] holds.")
        else:
            ok = False
            lines.append(f"k_s1 = {float(c.k_s1):g} is below the {need:.6g} that [34] "
                         "requires over the domain: NOT certified.")
    lines.append("The guarantee is for continuous time and holds while the state stays in "
                 "the operating domain; the sampled loop is checked separately.")
    return ok, lines


def warnings_for(spec, lin, rep: GainReport, req_poles) -> list:
    c = spec.controller
    out = []
    lim = c.limits
    if rep.gain_T > lim.warn_gain_T:
        out.append(f"total gain × T = {rep.gain_T:.3g} exceeds {lim.warn_gain_T:g}: the "
                   "continuous-time guarantee may not carry over to the sampled loop")
    if rep.fastest_pole_T > lim.warn_pole_T:
        out.append(f"the sample time is long for the fastest pole / k_ξ: |p|·T = "
                   f"{rep.fastest_pole_T:.3g} > {lim.warn_pole_T:g} (the guarantees are for "
                   "continuous time)")
    slow = slowest_rate(spec, lin)
    if rep.rho_at_max < 1 and decay_rate(rep.rho_at_max, c.sample_time) < 0.25 * slow:
        out.append(f"the sampled linear loop is close to instability at the largest gain "
                   f"(spectral radius {rep.rho_at_max:.6f}: it decays at "
                   f"{decay_rate(rep.rho_at_max, c.sample_time):.3g}/s against the designed "
                   f"{slow:.3g}/s)")
    if lin.m and lin.lambda_V_x < 1e-2 * c.k_xi:
        hint = ("Q_ξ = I already maximises λ_min(Q)/λ_max(P) in these coordinates; the "
                "spread of the companion-form A_ξ (n ≥ 3) is what limits it: slower or "
                "closer poles raise it" if (c.Q_xi == "auto" and (spec.n >= 3 or not lin.n_c
                                                                  or lin.scaling[0] != 1))
                else "try realisation: auto or Q_xi: auto")
        out.append(f"λ_V is limited by (λ_min(Q_ξ) − k_0)/λ_max(P_ξ) = {lin.lambda_V_x:.3g}, "
                   f"far below 2k_ξ = {2 * c.k_xi:g}: the transient bound of [38] decays "
                   f"slowly; {hint}")
    return out


def feedforward_range(spec, model, theta_min, theta_max) -> tuple[float, float]:
    """Range of α_a = y_d^(n) − φ_dᵀθ̂ − f_0(x_d) over the time window and θ̂ ∈ Ω_θ."""
    n = model.n
    t0, t1 = spec.time_window()
    ts = np.linspace(t0, t1, 801)
    yd = ca.vertcat(*model.yd)
    phi_d = ca.substitute(model.phi, model.x, yd[:n])
    base = yd[n] - ca.substitute(model.f0, model.x, yd[:n])
    f = ca.Function("ud", [model.t], [base, phi_d])
    b, P = (np.array(v, dtype=float) for v in f.map(ts.size)(ca.DM(ts).T))
    b = b.ravel()
    P = P.reshape(model.p, ts.size)
    lo_t = -np.maximum(P * theta_max[:, None], P * theta_min[:, None]).sum(axis=0)
    hi_t = -np.minimum(P * theta_max[:, None], P * theta_min[:, None]).sum(axis=0)
    return float(np.min(b + lo_t)), float(np.max(b + hi_t))


def decay_rate(rho: float, T: float) -> float:
    """The continuous-time decay rate −ln(ρ)/T equivalent to a spectral radius ρ."""
    return -math.log(rho) / T if 0 < rho < 1 else (math.inf if rho == 0 else 0.0)


def slowest_rate(spec, lin) -> float:
    """The slowest designed decay rate: min(|Re p| of A_ξ, k_ξ)."""
    rates = [spec.controller.k_xi]
    if lin.m:
        rates.append(float(np.min(np.abs(lin.poles.real))))
    return min(rates)


def refuse_if_unbearable(spec, rep: GainReport):
    """Raise a SpecError with the numbers and a hint when the sampled loop fails.

    With ``limits.enforce: false`` return the problem as a warning line instead.
    """
    c = spec.controller
    hint = ("use a smoother model (e.g. a wider tanh), a smaller domain, a shorter sample "
            "time, or an explicit gain k_s1")
    bear = rep.gain_bearable
    bear_txt = f"{bear:.4g}" if math.isfinite(bear) else "none"
    problem = None
    if rep.gain_T > c.limits.max_gain_T:
        problem = (f"total feedback gain on ξ reaches {rep.gain_total[1]:.4g} (k_s1 up to "
                   f"{rep.k_s1[1]:.4g}, h up to {rep.h[1]:.4g}); × T = {rep.gain_T:.3g} "
                   f"> {c.limits.max_gain_T:g}")
    elif rep.rho_at_max >= 1 or rep.rho_at_min >= 1:
        problem = (f"the sampled linear error loop is unstable over the gain range "
                   f"{rep.gain_total[0]:.4g}..{rep.gain_total[1]:.4g} (spectral radius "
                   f"{max(rep.rho_at_max, rep.rho_at_min):.4f})")
    if problem:
        path = ("controller", "k_s1") if c.k_s1 != "auto" else ("controller", "sample_time")
        if not c.limits.enforce:
            return f"NOT BEARABLE (limits.enforce is false): {problem}"
        raise source_map(spec).error(path, f"{problem}: the loop sampled at T = "
                                     f"{c.sample_time:g} s diverges (largest bearable total "
                                     f"gain {bear_txt}); {hint}")
