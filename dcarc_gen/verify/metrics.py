"""Metrics and theorem checks of a closed-loop run (theory §3, Theorem 3 [38]).

From a :class:`~dcarc_gen.verify.simulate.RunLog`: the tracking error e_1, the
switching function ξ [25], V_ξ = ½x_ξᵀP_ξx_ξ + ½ξ² [37] against the bound
e^(−λ_V t)V(0) + (ε/λ_V)(1 − e^(−λ_V t)) [38], control effort and chatter,
parameter-estimate error, and whether the scenario kept to the spec (θ in
Ω_θ, |Δ| ≤ δ, x in the domain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from dcarc_gen.design.pipeline import Design
from dcarc_gen.verify.scenarios import ResolvedScenario, spec_violations
from dcarc_gen.verify.simulate import RunLog

V_TOLERANCE = 1.05      # V may exceed the continuous-time bound by 5 % (sampling)
ASYMPTOTIC_FACTOR = 1e-3


@dataclass
class RunResult:
    """Numbers and verdicts of one run."""

    name: str
    law: str
    metrics: dict
    checks: dict            # name -> (passed: bool or None if not applicable, detail)
    violations: list        # how the scenario broke the spec's assumptions
    signals: dict = field(repr=False, default_factory=dict)

    @property
    def valid_scenario(self) -> bool:
        return not self.violations

    @property
    def passed(self) -> bool:
        return self.valid_scenario and all(ok is not False for ok, _ in self.checks.values())


def reference_table(design: Design, t: np.ndarray) -> np.ndarray:
    """y_d … y_d^(n) at the times t (rows)."""
    ref = design.functions["reference"]
    return np.array(ref.map(t.size)(ca.DM(t).T), dtype=float).T


def lyapunov_signals(design: Design, log: RunLog) -> dict:
    """e, ξ, V_ξ and its bound [38] along a run (true state, controller's x_c)."""
    lin = design.lin
    n, nc = design.n, design.n_c
    yd = reference_table(design, log.t)
    e = log.x[:, :n] - yd[:, :n]
    xi = e @ lin.L_xi + (log.xc @ lin.C_c.ravel() if nc else 0.0)
    parts = [log.xc] if nc else []
    if n > 1:
        parts.append(e[:, : n - 1])
    V = 0.5 * xi ** 2
    if lin.m:
        x_xi = np.hstack(parts)
        V = V + 0.5 * np.einsum("ki,ij,kj->k", x_xi, lin.P_xi, x_xi)
    z_u = None
    if design.backstepping is not None:  # V_su = V_ξ + ½ z_u² [49]
        alpha = design.functions["alpha"].map(log.t.size)
        a = np.array(alpha(ca.DM(log.t).T, ca.DM(log.x[:, :n].T), ca.DM(log.xc.T),
                           ca.DM(log.theta_hat.T), ca.DM(yd[:, :n + 1].T)), dtype=float).ravel()
        z_u = log.x[:, n] - a
        V = V + 0.5 * z_u ** 2
    lam, eps = design.lambda_V, design.epsilon_V
    decay = np.exp(-lam * (log.t - log.t[0]))
    bound = decay * V[0] + (eps / lam) * (1.0 - decay)
    return {"e": e, "xi": xi, "V": V, "bound": bound,
            "e1_bound": np.sqrt(2 * bound * lin.e1_gain),
            "yd": yd, "z_u": z_u}


def evaluate(design: Design, rs: ResolvedScenario, log: RunLog) -> RunResult:
    """All metrics and checks of one run."""
    sig = lyapunov_signals(design, log)
    e1 = sig["e"][:, 0]
    t = log.t
    after = t >= rs.transient
    first_second = t <= 1.0
    du = np.diff(log.u) if log.u.size > 1 else np.zeros(1)
    th_err = np.linalg.norm(log.theta_hat - rs.theta, axis=1)
    ratio = sig["V"] / np.maximum(sig["bound"], 1e-300)
    ratio[(sig["V"] == 0) & (sig["bound"] == 0)] = 0.0
    m = {
        "max_abs_e1": float(np.max(np.abs(e1))),
        "max_abs_e1_after_transient": float(np.max(np.abs(e1[after]))) if after.any() else
        float("nan"),
        "transient_s": rs.transient,
        "max_abs_e1_first_second": float(np.max(np.abs(e1[first_second]))),
        "iae_e1_first_second": float(np.sum(np.abs(e1[first_second][:-1])) * design.sample_time)
        if first_second.sum() > 1 else 0.0,
        "rms_e1": float(np.sqrt(np.mean(e1 ** 2))),
        "rms_e1_after_transient": float(np.sqrt(np.mean(e1[after] ** 2))) if after.any() else
        float("nan"),
        "final_abs_e1": float(abs(e1[-1])),
        "initial_abs_e1": float(abs(e1[0])),
        "max_abs_u": float(np.max(np.abs(log.u))) if log.u.size else 0.0,
        "rms_du": float(np.sqrt(np.mean(du ** 2))),
        "theta_error_final": float(th_err[-1]),
        "theta_error_rms": float(np.sqrt(np.mean(th_err ** 2))),
        "V_over_bound_max": float(np.max(ratio)),
        "V_final": float(sig["V"][-1]),
        "guaranteed_final_abs_e1": design.e1_final_bound,
        "error_codes": int(np.count_nonzero(log.codes)),
        "max_Delta_over_delta": float(np.max(np.abs(log.Delta) / np.maximum(log.delta, 1e-300)))
        if np.any(log.Delta != 0) else 0.0,
    }
    lo, hi = design.theta_min, design.theta_max
    in_box = bool(np.all(log.theta_hat >= lo) and np.all(log.theta_hat <= hi))
    violations = spec_violations(rs, design)
    excess = np.abs(log.Delta) - log.delta
    if np.any(excess > 1e-12 * np.maximum(1.0, log.delta)):
        k = int(np.argmax(excess))
        violations.append(f"|Δ| = {abs(log.Delta[k]):.4g} exceeds δ = {log.delta[k]:.4g} at "
                          f"t = {t[k]:.4g} s (A1: |Δ| ≤ δ)")
    names = list(design.model.state_names)
    if design.backstepping is not None:
        names.append(design.spec.plant.input)
    dom = np.array([design.spec.domain[s] for s in names])
    outside = np.any((log.x < dom[:, 0]) | (log.x > dom[:, 1]), axis=1)
    if outside.any():
        k = int(np.argmax(outside))
        violations.append(f"the state left the operating domain at t = {t[k]:.4g} s (the "
                          "bounds δ_φ and the gains hold only inside it)")
    noisy = rs.noisy
    checks = {
        "theta_hat_in_box": (in_box, "θ̂ stays in [θ_min, θ_max] (P1)"),
        "no_error_codes": (m["error_codes"] == 0, f"{m['error_codes']} steps returned an "
                           "error code"),
        "finite": (bool(np.all(np.isfinite(log.x)) and np.all(np.isfinite(log.u))),
                   "all signals finite"),
    }
    if noisy:
        checks["V_bound"] = (None, "not applicable: measurement noise is outside Theorem 3")
    else:
        checks["V_bound"] = (m["V_over_bound_max"] <= V_TOLERANCE,
                             f"max V/bound = {m['V_over_bound_max']:.4g} (≤ {V_TOLERANCE})")
    parts = rs.delta_expr if isinstance(rs.delta_expr, tuple) else (rs.delta_expr,)
    zero_delta = all(p in (0, 0.0, "0") for p in parts) and not np.any(rs.delta_modes)
    if zero_delta and not noisy and design.law != "drc":
        target = max(ASYMPTOTIC_FACTOR * m["initial_abs_e1"], 1e-12) if m["initial_abs_e1"] \
            else ASYMPTOTIC_FACTOR * design.e1_final_bound
        target = max(target, min(ASYMPTOTIC_FACTOR * m["max_abs_e1"], design.e1_final_bound))
        checks["asymptotic_tracking"] = (m["final_abs_e1"] <= target,
                                         f"Δ ≡ 0: final |e_1| = {m['final_abs_e1']:.3g} "
                                         f"(target ≤ {target:.3g})")
    return RunResult(name=rs.name, law=design.law, metrics=m, checks=checks,
                     violations=violations, signals=sig)


def finite_metrics(result: RunResult) -> bool:
    return all(math.isfinite(v) for v in result.metrics.values()
               if isinstance(v, float) and not math.isnan(v))
