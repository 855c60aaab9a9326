"""Metrics and theorem checks of a closed-loop run (theory §2–§4, Theorems 2–4).

From a :class:`~dcarc_gen.verify.simulate.RunLog`: the tracking error e_1, the
switching function ξ [25], V_ξ = ½x_ξᵀP_ξx_ξ + ½ξ² [37] (V_su = V_ξ + ½z_u² [49]
with input dynamics) against the bound e^(−λ_V t)V(0) + (ε_V/λ_V)(1 − e^(−λ_V t))
of the theorem that applies ([9], [38] or [56], see :func:`theorem_of`), control
effort and chatter, the parameter-estimate error normalised by the box widths,
and whether the scenario kept to the spec (θ in Ω_θ, |Δ| ≤ δ, x in the domain).

Rules of the checks (docs/verification.md):

* V/bound is judged over t > 0: at t = 0 the bound equals V(0), so the ratio is 1
  there by construction; V(0) is reported separately.
* Asymptotic tracking (part B of the theorems: Δ ≡ 0 gives e → 0) cannot be
  seen in a finite run; the check asks that max |e_1| over the last
  :data:`ASYMPTOTIC_WINDOW` of the run be at most :data:`ASYMPTOTIC_FRACTION` of
  the guaranteed final bound of |e_1| (``Design.e1_final_bound``, which holds for
  every admissible Δ). The target depends on the design only, not on the
  initial error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from dcarc_gen.design.pipeline import Design
from dcarc_gen.spec.expressions import ExpressionError, parse_expression, to_casadi
from dcarc_gen.verify.scenarios import ResolvedScenario, spec_violations
from dcarc_gen.verify.simulate import RunLog

V_TOLERANCE = 1.05      # V may exceed the continuous-time bound by 5 % (sampling)
#: with Δ ≡ 0, max |e_1| over the last part of the run must stay below this fraction
#: of the guaranteed final bound of |e_1| (the accuracy promised for any |Δ| ≤ δ)
ASYMPTOTIC_FRACTION = 0.05
ASYMPTOTIC_WINDOW = 0.2  # the last fifth of the run


@dataclass(frozen=True)
class Theorem:
    """The theorem whose bound a design's runs are checked against.

    Attributes
    ----------
    name : str
        ``"Theorem 2"`` (n = 1 without compensator), ``"Theorem 3"`` (normal form)
        or ``"Theorem 4"`` (backstepping with input dynamics).
    tag : str
        The equation of its bound on V: ``"[9]"``, ``"[38]"`` or ``"[56]"``.
    V : str
        The name of its Lyapunov function (``"V_ξ"`` or ``"V_su"``).
    """

    name: str
    tag: str
    V: str

    @property
    def label(self) -> str:
        """``"Theorem 3 [38]"``."""
        return f"{self.name} {self.tag}"


def theorem_of(design: Design) -> Theorem:
    """The theorem that applies to a design, chosen as the design report does.

    Parameters
    ----------
    design : Design

    Returns
    -------
    Theorem
        Theorem 4 [56] with input dynamics (backstepping), Theorem 3 [38] for the
        normal form with n > 1 or a compensator, Theorem 2 [9] for n = 1 without one.
    """
    if design.backstepping is not None:
        return Theorem("Theorem 4", "[56]", "V_su")
    if design.n > 1 or design.n_c:
        return Theorem("Theorem 3", "[38]", "V_ξ")
    return Theorem("Theorem 2", "[9]", "V_ξ")


def command_name(design: Design) -> str:
    """The spec's name of the signal the controller outputs: the plant input u, or the
    input v of the input dynamics (then u is a measured state)."""
    dyn = design.spec.plant.input_dynamics
    return dyn.input if dyn is not None else design.spec.plant.input


def normalised_theta_error(design: Design, theta_hat: np.ndarray,
                           theta: np.ndarray) -> np.ndarray:
    """RMS over the parameters of the estimate error in units of the box width.

    Parameters
    ----------
    design : Design
        Gives Ω_θ = [θ_min, θ_max].
    theta_hat : ndarray, shape (N, p)
        The estimates along a run.
    theta : ndarray, shape (p,)
        The true parameters.

    Returns
    -------
    ndarray, shape (N,)
        √(mean_i ((θ̂_i − θ_i)/(θ_max,i − θ_min,i))²): parameters of different units
        count alike, and the value lies in [0, 1] while θ̂ and θ are in Ω_θ.
    """
    width = np.asarray(design.theta_max, float) - np.asarray(design.theta_min, float)
    width = np.where(width > 0, width, 1.0)   # a known inertia (min = max): error 0
    err = (np.asarray(theta_hat, float) - np.asarray(theta, float)) / width
    return np.sqrt(np.mean(err ** 2, axis=1))


def delta_vanishes(design: Design, rs: ResolvedScenario, log: RunLog) -> tuple[bool, str]:
    """Whether the scenario's Δ (and Δ_u) is identically zero, and why (or why not).

    The expressions are lowered to CasADi and simplified (``0*x1`` and ``x1 - x1``
    are zero, whatever the text); a random member of the δ-bounded family is never
    zero. The Δ the plant saw along the run (``log.Delta``) must be zero as well.

    Parameters
    ----------
    design : Design
    rs : ResolvedScenario
    log : RunLog

    Returns
    -------
    (bool, str)
        True with "Δ ≡ 0", or False with what is not zero.
    """
    if np.any(rs.delta_modes):
        return False, "Δ is a random member of the δ-bounded family"
    m = design.model
    syms = {"t": m.t, **{s: m.x[i] for i, s in enumerate(m.state_names)}}
    if m.u is not None:
        syms[design.spec.plant.input] = m.u
    parts = rs.delta_expr if isinstance(rs.delta_expr, tuple) else (rs.delta_expr,)
    for what, expr in zip(("Δ", "Δ_u"), parts):
        if expr is None:
            continue
        try:
            e = to_casadi(parse_expression(expr, set(syms)), syms)
        except ExpressionError:
            return False, f"{what} = {expr} could not be read"
        if not ca.simplify(ca.SX(e)).is_zero():
            return False, f"{what} = {expr} is not identically zero"
    if np.any(log.Delta != 0):
        return False, "the plant saw Δ ≠ 0 along the run"
    return True, "Δ ≡ 0"


@dataclass
class RunResult:
    """Numbers and verdicts of one run."""

    name: str
    law: str
    metrics: dict
    checks: dict            # name -> (passed: bool or None if not applicable, detail)
    violations: list        # how the scenario broke the spec's assumptions
    signals: dict = field(repr=False, default_factory=dict)
    theorem: str = ""       # the theorem the run is checked against ("Theorem 3 [38]")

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


def lyapunov_signals(design: Design, log: RunLog, theta: np.ndarray | None = None) -> dict:
    """e, ξ, V (V_ξ, or V_su with input dynamics) and its bound along a run.

    The bound is that of the theorem of :func:`theorem_of`, from V(0) at the first
    sample; it uses the true state and the controller's x_c. With an unknown inertia
    V = ½x_ξᵀP_ξx_ξ + ½θ_0ξ² with the true θ_0 = ``theta[0]`` (theory §10).
    """
    lin = design.lin
    n, nc = design.n, design.n_c
    yd = reference_table(design, log.t)
    e = log.x[:, :n] - yd[:, :n]
    xi = e @ lin.L_xi + (log.xc @ lin.C_c.ravel() if nc else 0.0)
    parts = [log.xc] if nc else []
    if n > 1:
        parts.append(e[:, : n - 1])
    theta0 = 1.0
    if design.inertia is not None:
        theta0 = float(theta[0]) if theta is not None else design.inertia.minimum
    V = 0.5 * theta0 * xi ** 2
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
    gain = lin.e1_gain_with(theta0)   # the weight of ½θ_0ξ² in V (1 without an inertia)
    # an infinite gain (a true θ_0 ≤ 0: an invalid scenario) bounds nothing
    e1_bound = np.sqrt(2 * bound * gain) if np.isfinite(gain) else np.full_like(bound, np.inf)
    return {"e": e, "xi": xi, "V": V, "bound": bound,
            "e1_bound": e1_bound,
            "yd": yd, "z_u": z_u}


def v_ratio(V: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """V/bound sample by sample (0 where both vanish)."""
    ratio = V / np.maximum(bound, 1e-300)
    ratio[(V == 0) & (bound == 0)] = 0.0
    return ratio


def asymptotic_window(t: np.ndarray) -> np.ndarray:
    """The samples of the last :data:`ASYMPTOTIC_WINDOW` of a run (at least the last)."""
    start = t[0] + (1.0 - ASYMPTOTIC_WINDOW) * (t[-1] - t[0])
    sel = t >= start
    sel[-1] = True
    return sel


def evaluate(design: Design, rs: ResolvedScenario, log: RunLog) -> RunResult:
    """All metrics and checks of one run.

    Parameters
    ----------
    design : Design
    rs : ResolvedScenario
    log : RunLog

    Returns
    -------
    RunResult
        ``V_over_bound_max`` is the maximum over t > 0 (the ratio is 1 at t = 0 by
        construction) and ``V_0`` is V at t = 0; ``theta_error_*`` are normalised by
        the box widths (:func:`normalised_theta_error`).
    """
    thm = theorem_of(design)
    sig = lyapunov_signals(design, log, rs.theta)
    e1 = sig["e"][:, 0]
    t = log.t
    after = t >= rs.transient
    first_second = t <= 1.0
    last = asymptotic_window(t)
    du = np.diff(log.u) if log.u.size > 1 else np.zeros(1)
    th_err = normalised_theta_error(design, log.theta_hat, rs.theta)
    ratio = v_ratio(sig["V"], sig["bound"])
    ratio_pos = ratio[1:] if ratio.size > 1 else ratio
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
        "max_abs_e1_last_fifth": float(np.max(np.abs(e1[last]))),
        "initial_abs_e1": float(abs(e1[0])),
        "max_abs_u": float(np.max(np.abs(log.u))) if log.u.size else 0.0,
        "rms_du": float(np.sqrt(np.mean(du ** 2))),
        "theta_error_final": float(th_err[-1]),
        "theta_error_rms": float(np.sqrt(np.mean(th_err ** 2))),
        "V_0": float(sig["V"][0]),
        "V_over_bound_max": float(np.max(ratio_pos)),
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
    checks: dict[str, tuple[bool | None, str]] = {
        "theta_hat_in_box": (in_box, "θ̂ stays in [θ_min, θ_max] (P1)"),
        "no_error_codes": (m["error_codes"] == 0, f"{m['error_codes']} steps returned an "
                           "error code"),
        "finite": (bool(np.all(np.isfinite(log.x)) and np.all(np.isfinite(log.u))),
                   "all signals finite"),
    }
    v0 = f"{thm.V}(0) = {m['V_0']:.4g}"
    if noisy:
        checks["V_bound"] = (None, f"not applicable: measurement noise is outside {thm.name}"
                             f" ({v0})")
    else:
        checks["V_bound"] = (m["V_over_bound_max"] <= V_TOLERANCE,
                             f"max {thm.V}/bound {thm.tag} over t > 0 = "
                             f"{m['V_over_bound_max']:.4g} (≤ {V_TOLERANCE}); {v0}")
    zero, why = delta_vanishes(design, rs, log)
    target = ASYMPTOTIC_FRACTION * design.e1_final_bound
    m["asymptotic_target"] = target
    if not zero:
        checks["asymptotic_tracking"] = (None, f"not applicable: {why} ({thm.name} B needs "
                                         "Δ ≡ 0)")
    elif noisy:
        checks["asymptotic_tracking"] = (None, "not applicable: measurement noise")
    elif design.law == "drc":
        checks["asymptotic_tracking"] = (None, "not applicable: DRC (Γ = 0) does not adapt")
    else:
        window = (1.0 - ASYMPTOTIC_WINDOW) * (t[-1] - t[0]) + t[0]
        checks["asymptotic_tracking"] = (
            m["max_abs_e1_last_fifth"] <= target,
            f"{why}: max |e_1| over t ≥ {window:.4g} s = {m['max_abs_e1_last_fifth']:.3g} "
            f"(target ≤ {ASYMPTOTIC_FRACTION:g} × guaranteed final |e_1| "
            f"{design.e1_final_bound:.3g} = {target:.3g})")
    return RunResult(name=rs.name, law=design.law, metrics=m, checks=checks,
                     violations=violations, signals=sig, theorem=thm.label)


def finite_metrics(result: RunResult) -> bool:
    return all(math.isfinite(v) for v in result.metrics.values()
               if isinstance(v, float) and not math.isnan(v))
