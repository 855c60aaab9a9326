"""The DCARC design as a pipeline: from a spec to a typed :class:`Design`.

1. the symbolic model (φ, f_0, δ, y_d and, with input dynamics, φ_u, δ_u);
2. the linear part: poles → L_ξ, C_c [26], the compensator realisation, A_ξ,
   B_ξ, C_ξ [29], C_e [31], Q_ξ, k_0 and P_ξ [30]; the loop sampled at T;
3. δ_φ [23] and δ_ξ, δ_x [32];
4. the law stages: ξ (normal form [33], theory §3) and, with input dynamics,
   z_u (backstepping [46], theory §4), each a :class:`LawStage`;
5. for every stage: gains over the domain, the sampled-loop check, the
   certificate, warnings, refusal (:mod:`dcarc_gen.design.sampled_check`);
6. Theorem 3 [38] (or Theorem 4 [56]): λ_V, ε_V, the final bound on V and on e_1.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Generic, TypeVar, cast

import casadi as ca
import numpy as np

from dcarc_gen.design import anti_windup, domain_checks, linear, linear_spec, sampled_check
from dcarc_gen.design import inertia as unknown_inertia
from dcarc_gen.design.adaptation import Adaptation
from dcarc_gen.design.adaptation_check import AdaptationRate, adaptation_rate, check_adaptation_rate
from dcarc_gen.design.backstepping import backstepping_stage, check_input_domain, check_smooth
from dcarc_gen.design.bounds import AutoBound
from dcarc_gen.design.envelope import (
    certificate_lines,
    envelope_box,
    reference_function,
    within_envelope_feedforward,
)
from dcarc_gen.design.fixed_part import FixedPart, fixed_key
from dcarc_gen.design.model import SymbolicModel, build_model
from dcarc_gen.design.normal_form import RegressorBounds, normal_form_stage, regressor_bounds
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.design.stage import GainReport, LawStage
from dcarc_gen.design.types import ComplexArray, FloatArray
from dcarc_gen.spec.schema import Spec, source_map

LAMBDA_V_WARN_RATIO = 1e-2   # warn when λ_V from x_ξ is below this × k_ξ

T = TypeVar("T")


class Forward(Generic[T]):
    """A read-only attribute forwarded to ``obj.<path>`` (``Forward("loop.Ad")``)."""

    def __init__(self, path: str) -> None:
        self._get = operator.attrgetter(path)
        self.__doc__ = f"The design's {path}."

    def __get__(self, obj: object, owner: type | None = None) -> T:
        return cast(T, self._get(obj))


@dataclass(frozen=True)
class AntiWindup:
    """|x_c,i| ≤ box_i (the clamp in the generated step), the |ξ| it implies while the
    state is in the domain, and a proved bound of |u| over the domain × box × Ω_θ ×
    window: the largest command even after the axis was jammed."""

    box: FloatArray
    xi_bound: float
    u_bound: float


@dataclass
class Design:
    """Everything the code generator and the verifier need (plain numbers + CasADi).

    Matrices are numpy arrays; ``functions["control"]`` is the CasADi Function
    of the last stage, ``(t, x, xc, theta_hat, yd) -> (u, ...)``, the outputs named
    (``f.name_out()``: ``tau``, ``theta_next``, ``xc_next``, ``xi``, ...).
    """

    spec: Spec
    model: SymbolicModel
    lin: linear.SlidingDesign
    loop: linear.SampledLoop
    adaptation: Adaptation
    bounds: RegressorBounds
    stages: list[LawStage]
    law: str
    realisation: str
    requested_poles: ComplexArray
    functions: dict[str, ca.Function]
    lambda_V: float
    epsilon_V: float
    certified: bool
    certificate: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    adaptation_rate: AdaptationRate = field(default_factory=lambda: AdaptationRate(0, 0, None))
    """ω_a = max √(φ_dᵀΓφ_d) and ω_a·T: how fast θ̂ moves, sampled (theory §6)."""
    anti_windup: AntiWindup | None = None
    """The x_c box of the anti-wind-up clamp and what it bounds (theory §7)."""
    reference_peaks: FloatArray = field(default_factory=lambda: np.zeros(0))
    sensor_steps: FloatArray = field(default_factory=lambda: np.zeros(0))
    """The largest plausible change of each measured state in one sample (0: not
    checked): the generated step's rate plausibility (theory §8)."""
    """Proved upper bounds of max |y_d^(k)| over the time window, k = 0, 1, …
    (interval branch and bound: the plausibility limits of the generated C)."""

    # -- read-only views of the parts ---------------------------------------
    n = Forward[int]("spec.n")
    n_c = Forward[int]("lin.n_c")
    name = Forward[str]("spec.name")
    sample_time = Forward[float]("spec.controller.sample_time")

    @property
    def n_p(self) -> int:
        """Estimated parameters: θ, or ϑ = [θ_0; θ] with an unknown inertia (theory §10)."""
        return len(self.adaptation.names)

    @property
    def param_names(self) -> list[str]:
        """Names of the entries of theta_hat (the inertia first, theory §10)."""
        return list(self.adaptation.names)

    @property
    def inertia(self) -> unknown_inertia.InertiaTerms | None:
        """θ_0's numbers (theory §10), or None for the unit input gain of [22]."""
        terms: unknown_inertia.InertiaTerms | None = self.stages[0].info.get("inertia")
        return terms

    @property
    def nx(self) -> int:
        """Measured inputs of the controller: x (and u with input dynamics)."""
        return self.n + (1 if self.backstepping is not None else 0)

    @property
    def nyd(self) -> int:
        """Reference derivatives the controller needs: y_d .. y_d^(n) (^(n+1))."""
        return self.n + 1 + (1 if self.backstepping is not None else 0)

    # Ω_θ and θ̂(0) of theory §0
    theta_min = Forward[FloatArray]("adaptation.theta_min")
    theta_max = Forward[FloatArray]("adaptation.theta_max")
    theta0 = Forward[FloatArray]("adaptation.theta0")

    # -- stages --------------------------------------------------------------
    @property
    def gains(self) -> GainReport:
        """The ξ stage's gain report."""
        assert self.stages[0].gains is not None
        return self.stages[0].gains

    @property
    def backstepping(self) -> LawStage | None:
        """The z_u stage (input dynamics), or None."""
        return self.stages[1] if len(self.stages) > 1 else None

    @property
    def final_bound(self) -> float:
        """ε_V/λ_V: the bound V tends to [38]/[56]."""
        return self.epsilon_V / self.lambda_V

    @property
    def e1_final_bound(self) -> float:
        """Guaranteed final |e_1| from the V bound (theory §6; with θ_0, theory §10)."""
        inertia = self.inertia
        weight = 1.0 if inertia is None else inertia.minimum   # ½θ_0ξ² ≥ ½θ_0,min ξ²
        return math.sqrt(2.0 * self.final_bound * self.lin.e1_gain_with(weight))

    def control(self, t: float, x: FloatArray | Sequence[float], xc: FloatArray | Sequence[float],
                theta_hat: FloatArray | Sequence[float],
                yd: FloatArray | Sequence[float]) -> dict[str, FloatArray]:
        """Evaluate the control law numerically (dict of numpy arrays)."""
        f = self.functions["control"]
        # one DM per output (the casadi stubs type a call as returning a single DM)
        out = cast("tuple[ca.DM, ...]", f(t, x, xc, theta_hat, yd))
        return {k: np.array(v, dtype=float).ravel() for k, v in zip(f.name_out(), out)}

    def xc0(self, x0: FloatArray | Sequence[float],
            yd0: FloatArray | Sequence[float]) -> FloatArray:
        """Initial compensator state of [27] (minimum norm, ξ(0) = 0)."""
        return np.array(self.functions["xc0"](x0, yd0), dtype=float).ravel()


@dataclass(frozen=True)
class LinearChoice:
    """The linear part as chosen from the spec: the realised compensator [24], the gains
    l, the requested poles, and the regressor bounds that depend on them [32]."""

    A_c: FloatArray
    B_c: FloatArray
    C_c: FloatArray
    l: FloatArray
    scaling: FloatArray
    realisation: str
    requested_poles: ComplexArray
    bounds: RegressorBounds
    inertia: unknown_inertia.InertiaTerms | None = None


def linear_part(spec: Spec, model: SymbolicModel, law: str,
                known_auto: list[AutoBound] | None = None) -> LinearChoice:
    """Poles or l → K = [C_c, l] [26], the compensator realisation, and δ_φ with [32]
    (``known_auto``: the automatic δ_φ when already computed, :mod:`.fixed_part`)."""
    smap = source_map(spec)
    n = spec.n
    A_c, B_c, C_given, realisation = linear_spec.compensator_from_spec(spec)
    nc = A_c.shape[0]
    m = nc + n - 1
    K, req_poles = linear_spec.gains_from_spec(spec, n, A_c, B_c, C_given)
    C_c, l = K[:nc].reshape(1, nc), K[nc:]
    if nc and not linear.is_observable(A_c, C_c):
        raise smap.error(("controller", "compensator"), "(A_c, C_c) is not observable (a "
                         "requested pole cancels a compensator pole?); [24] needs a "
                         "controllable and observable compensator")
    scaling = np.ones(nc)
    if nc and realisation == "auto":
        scaling = linear.best_scaling(n, A_c, B_c, C_c, l)
        A_c, B_c, C_c = linear.rescale(A_c, B_c, C_c, scaling)
    K_norm = float(np.linalg.norm(np.concatenate([C_c.ravel(), l])))
    bounds = regressor_bounds(spec, model, law, K_norm, m, known_auto)
    terms = unknown_inertia.inertia_terms(spec, law, A_c, B_c, C_c, l)
    bounds = unknown_inertia.augment_bounds(bounds, terms)   # [32] with θ_0's mismatch
    return LinearChoice(A_c, B_c, C_c, l, scaling, realisation, req_poles, bounds, terms)


def lyapunov_part(spec: Spec, model: SymbolicModel, choice: LinearChoice,
                  options: DesignOptions, warnings: list[str]) -> linear.SlidingDesign:
    """Q_ξ (given or auto), k_0 and the assembled :class:`SlidingDesign` with P_ξ [30]."""
    smap = source_map(spec)
    c = spec.controller
    A_c, B_c, C_c, l = choice.A_c, choice.B_c, choice.C_c, choice.l
    n, nc = spec.n, A_c.shape[0]
    m = nc + n - 1
    Q = linear_spec.q_from_spec(spec, m)
    if m == 0:
        Q, k0 = np.zeros((0, 0)), 0.0
        if c.Q_xi != "auto" or c.k0 != "auto":
            warnings.append("n = 1 without a compensator has no x_ξ: Q_xi and k0 are unused")
    else:
        if Q is None:
            dx = sampled_check.max_over_domain(choice.bounds.delta_x, model, spec,
                                               options.grid_xi)
            Q = options.q_scale * linear_spec.auto_q(n, A_c, B_c, C_c, l, dx, spec)
        lam_q = float(np.linalg.eigvalsh(Q).min())
        if c.k0 == "auto":
            k0 = 0.5 * lam_q
        else:
            k0 = float(c.k0)
            if not 0 < k0 < lam_q:
                raise smap.error(("controller", "k0"), f"k_0 = {k0:g} must satisfy "
                                 f"0 < k_0 < λ_min(Q_ξ) = {lam_q:.6g} [34]")
    lin = linear.assemble(n, A_c, B_c, C_c, l, Q, k0, choice.scaling)
    if m and not np.all(lin.poles.real < 0):
        raise smap.error(("controller", "l" if c.l is not None else "poles"),
                         "A_ξ is not Hurwitz (eigenvalues "
                         f"{', '.join(f'{z:.4g}' for z in lin.poles)}): G_ξ is unstable")
    if m:
        lam_p = np.linalg.eigvalsh(lin.P_xi) if np.all(np.isfinite(lin.P_xi)) else None
        if lam_p is None or not lam_p.min() > 0 or not np.isfinite(lam_p.max()):
            what = ("not finite" if lam_p is None else
                    f"not positive definite (eigenvalues {lam_p.min():.4g} … {lam_p.max():.4g})")
            linear_spec.refuse_ill_conditioned_p(spec, Q, what)
    return lin


def linear_warnings(spec: Spec, lin: linear.SlidingDesign) -> list[str]:
    """Warnings about the linear part: a long sample time for the fastest pole, a small λ_V."""
    c = spec.controller
    out: list[str] = []
    fast = sampled_check.fastest_rate(spec, lin)
    if fast * c.sample_time > c.limits.warn_pole_T:
        out.append(f"the sample time is long for the fastest pole / k_ξ: |p|·T = "
                   f"{fast * c.sample_time:.3g} > {c.limits.warn_pole_T:g} (the guarantees are "
                   "for continuous time)")
    if lin.m and lin.lambda_V_x < LAMBDA_V_WARN_RATIO * c.k_xi:
        hint = ("Q_ξ = I already maximises λ_min(Q)/λ_max(P) in these coordinates; the "
                "spread of the companion-form A_ξ (n ≥ 3) is what limits it: slower or "
                "closer poles raise it" if (c.Q_xi == "auto" and (spec.n >= 3 or not lin.n_c
                                                                  or lin.scaling[0] != 1))
                else "try realisation: auto or Q_xi: auto")
        out.append(f"λ_V is limited by (λ_min(Q_ξ) − k_0)/λ_max(P_ξ) = {lin.lambda_V_x:.3g}, "
                   f"far below 2k_ξ = {2 * c.k_xi:g}: the transient bound of [38] decays "
                   f"slowly; {hint}")
    return out


def regressor_certificate(law: str, bounds: RegressorBounds) -> str:
    """How δ_φ [23] was obtained (the first line of the certificate)."""
    if law == "arc":
        return "ARC (paper §2): the regressor uses the measured state; no δ_φ is needed."
    if bounds.auto is not None:
        return "δ_φ [23]: sound interval bound over the domain × Ω_θ (auto)."
    return "δ_φ [23]: given explicitly; the guarantee assumes it is a valid bound."


def certificate(law: str, bounds: RegressorBounds, stages: list[LawStage]
                ) -> tuple[bool, list[str]]:
    """Whether the theorem of the design is certified, with one line per reason:
    δ_φ, each stage's gain condition, and what the continuous-time guarantee covers."""
    ok, lines = True, [regressor_certificate(law, bounds)]
    for i, stage in enumerate(stages):
        stage_ok, text = sampled_check.certify(stage)
        ok = ok and stage_ok
        lines += text
        if i == 0:
            lines.append(CONTINUOUS_TIME_NOTE)
    return ok, lines


def design_warnings(spec: Spec, lin: linear.SlidingDesign, stages: list[LawStage]
                    ) -> list[str]:
    """The ξ stage's warnings, the linear part's, then the later stages'."""
    out = sampled_check.warnings_for(stages[0], spec, lin) + linear_warnings(spec, lin)
    for stage in stages[1:]:
        out += sampled_check.warnings_for(stage, spec, lin)
    return out


CONTINUOUS_TIME_NOTE = ("The guarantee is for continuous time and holds while the state stays "
                        "in the operating domain; the sampled loop is checked separately.")


def design(spec: Spec, options: DesignOptions | None = None,
           fixed: FixedPart | None = None) -> Design:
    """Compute the DCARC (or ARC/DRC) design of a spec.

    Parameters
    ----------
    spec : Spec
        A validated spec (:func:`dcarc_gen.spec.load_spec`).
    options : DesignOptions, optional
        Grid sizes and search limits (default :class:`DesignOptions`).
    fixed : FixedPart, optional
        The knob-independent part computed before for a spec with the same plant,
        reference, domain and sample time (:func:`.fixed_part.fixed_part`; a search
        shares it between candidates). Refused when it belongs to another spec.

    Returns
    -------
    Design

    Raises
    ------
    SpecError
        For any inconsistency, with the field path and line.
    """
    options = options or DesignOptions()
    c = spec.controller
    law = c.law
    warnings: list[str] = []
    if fixed is not None and fixed.key != fixed_key(spec):
        raise ValueError("design: the fixed part was computed for another plant, reference, "
                         "domain or sample time")
    if fixed is None:
        model = build_model(spec)
        # expressions undefined or leaving the domain are reported at their own fields,
        # before the bounds built on them fail at another one
        unproved = domain_checks.check_reference_in_domain(spec, model,
                                                           options.reference_samples)
        unproved += domain_checks.check_plant_values(spec, model, options.grid_xi)
        domain_checks.check_input_dynamics_values(spec, model, options.grid_xi)
    else:
        model, unproved = fixed.model, list(fixed.unproved)
    adapt = Adaptation.from_spec(spec, law)

    choice = linear_part(spec, model, law, fixed.auto_phi if fixed is not None else None)
    bounds = choice.bounds
    if bounds.auto is None and law != "arc":  # before Q_ξ and the gains are built on it
        unproved += domain_checks.check_explicit_delta_phi(spec, model, bounds.delta_phi,
                                                           options.grid_xi)
    lin = lyapunov_part(spec, model, choice, options, warnings)
    loop = linear.sampled_loop(lin, c.sample_time)

    stages = [normal_form_stage(spec, model, lin, adapt, bounds, loop, options,
                                choice.inertia)]
    if spec.has_input_dynamics:
        check_smooth(spec, model)
        stages.append(backstepping_stage(spec, model, lin, adapt, stages[0], bounds, loop,
                                         options))
    last = stages[-1]
    reference = reference_function(model)  # None over an envelope (theory §9)
    functions = {**last.functions, **({"reference": reference} if reference else {})}
    if len(stages) > 1:
        functions["normal_control"] = stages[0].functions["control"]

    if len(stages) > 1:
        check_input_domain(spec, model, adapt, options.feedforward_samples)
    for stage in stages:
        stage.gains = sampled_check.gain_report(stage, spec, options.proof_boxes)
    certified, lines = certificate(law, bounds, stages)
    if choice.inertia is not None:
        lines.insert(1, unknown_inertia.certificate_line(choice.inertia, stages[0].lambda_V,
                                                         lin.lambda_V_x, c.k_xi))
    lines += certificate_lines(model)
    if unproved:
        certified = False
        lines += [f"NOT CERTIFIED: {reason}." for reason in unproved]
    warnings += design_warnings(spec, lin, stages)
    # the stage that drives the plant input decides whether the loop is bearable
    unbearable = sampled_check.refuse_if_unbearable(last, spec)
    if unbearable:
        warnings.append(unbearable)
        certified = False
    if fixed is None:
        rate = adaptation_rate(spec, model, adapt, law)
    else:                       # ω_a depends on Γ alone: shared between candidates
        g_key = tuple(float(g) for g in adapt.gamma)
        if g_key not in fixed.adaptation_rates:
            fixed.adaptation_rates[g_key] = adaptation_rate(spec, model, adapt, law)
        rate = fixed.adaptation_rates[g_key]
    slow = check_adaptation_rate(spec, rate)
    if slow:
        warnings.append(slow)
    if c.u_limit is not None:
        lines.append(f"output saturated at ±{c.u_limit:g}: the guarantees assume the "
                     "limit is never reached")
        lo, hi = (within_envelope_feedforward(model, adapt, spec.time_window())
                  if model.envelope is not None else
                  sampled_check.feedforward_range(spec, model, adapt,
                                                  options.feedforward_samples))
        peak = max(abs(lo), abs(hi))
        if peak > c.u_limit:
            warnings.append(f"u_limit = {c.u_limit:g} is below the feed-forward the reference "
                            f"needs (|α_a| up to {peak:.4g} for θ̂ in Ω_θ): the limit will be "
                            "reached and the guarantee does not apply")

    if fixed is None:
        peaks = domain_checks.reference_peaks(spec, model)
        steps = domain_checks.sensor_steps(spec, model)
    else:
        peaks, steps = fixed.peaks.copy(), fixed.steps.copy()
    if choice.inertia is not None:   # ẋ_n = (f + u)/θ_0: fastest at θ_0,min
        steps[spec.n - 1] /= choice.inertia.minimum
    d = Design(spec=spec, model=model, lin=lin, loop=loop, adaptation=adapt, bounds=bounds,
                  stages=stages, law=law, realisation=choice.realisation,
                  requested_poles=choice.requested_poles,
                  functions=functions, lambda_V=last.lambda_V, epsilon_V=last.epsilon_V,
                  certified=certified, certificate=lines, warnings=warnings,
                  reference_peaks=peaks, adaptation_rate=rate, sensor_steps=steps)
    box = stages[0].info.get("xc_box")
    if box is not None:
        d.anti_windup = AntiWindup(
            box=box, xi_bound=anti_windup.xi_bound(spec, lin, box),
            u_bound=anti_windup.command_bound(spec, functions["control"], reference,
                                              adapt.theta_min, adapt.theta_max, box,
                                              list(adapt.names),
                                              envelope_box(model),
                                              max_boxes=options.proof_boxes or 300))
    vacuous = vacuous_guarantee(d)
    if vacuous:
        d.certificate.append(vacuous)
        d.warnings.append(vacuous)
    return d


def vacuous_guarantee(d: Design) -> str | None:
    """A note when the guaranteed final |e_1| does not fit in the domain of the output:
    the theorem then holds but says nothing useful."""
    first = d.model.state_names[0]
    lo, hi = d.spec.domain[first]
    half = 0.5 * (hi - lo)
    if d.e1_final_bound <= half:
        return None
    return (f"VACUOUS: the guaranteed final |e_1| ≤ {d.e1_final_bound:.4g} is larger than half "
            f"the domain of {first} ({half:.4g}): the guarantee holds but bounds nothing the "
            "domain allows; lower ε (or ε_u), raise k_ξ, or run `dcarc-gen tune`")
