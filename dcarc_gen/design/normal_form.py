"""The normal-form stage: DCARC law [33] for plants [22] (theory §3; ARC of theory §1
with ``law: arc``, DRC with Γ = 0).

α = α_a + α_s1 + α_s2 with
α_a = y_d^(n) − φ_dᵀθ̂ − f_0,
α_s1 = −k_s1 ξ − C_c(A_c x_c + B_c e_1) − lᵀ[e_2..e_n] − B_ξᵀP_ξ x_ξ,
α_s2 the robust term of [36] (or the tanh form [15]) with the bound h of [14],
τ = φ_d ξ, and the gain k_s1 of [34].
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from dcarc_gen.design import inertia as unknown_inertia
from dcarc_gen.design.adaptation import Adaptation, alpha_a, saturate
from dcarc_gen.design.anti_windup import clamp, xc_box
from dcarc_gen.design.bounds import AutoBound, auto_delta_phi, transformed
from dcarc_gen.design.envelope import gain_axes
from dcarc_gen.design.linear import SampledLoop, SlidingDesign
from dcarc_gen.design.model import SymbolicModel
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.design.robust import regressor_bound, robust_term
from dcarc_gen.design.sampled_check import linear_loop_check
from dcarc_gen.design.stage import LawStage
from dcarc_gen.design.types import FloatArray, SpecPath
from dcarc_gen.spec.expressions import ExpressionError, parse_expression, to_casadi
from dcarc_gen.spec.schema import Spec, source_map

H_SMOOTHING_INPUT_DYNAMICS = 1e-3  # η of the smooth h when α_s is differentiated (theory §4)

OUTPUTS = ("u", "tau", "theta_next", "xc_next", "xi", "x_xi", "alpha_a", "alpha_s1",
           "alpha_s2", "k_s1", "k_s1_required", "h", "gain_total", "phi_d", "phi_x")
INPUTS = ("t", "x", "xc", "theta_hat", "yd")


@dataclass(frozen=True)
class RegressorBounds:
    """δ_φ of [23] and its transformed form δ_ξ, δ_x of [32] (SX in the model's x, t).

    ``auto`` holds the interval bounds when δ_φ is ``auto``; ``const`` the
    numbers when δ_φ is constant (auto, or ARC's zero).
    """

    delta_phi: list[ca.SX]
    delta_xi: ca.SX
    delta_x: ca.SX
    auto: list[AutoBound] | None
    const: FloatArray | None


ROBUST_LABEL = {"quadratic": "robust term h²/(4ε)", "tanh": "robust term κh²/ε"}


def regressor_bounds(spec: Spec, model: SymbolicModel, law: str, K_norm: float,
                     m: int, known_auto: list[AutoBound] | None = None) -> RegressorBounds:
    """δ_φ [23] (auto by interval bounds, explicit, or 0 for ARC) and [32]; ``known_auto``
    is an automatic δ_φ already computed for this spec (it does not depend on K)."""
    smap = source_map(spec)
    c = spec.controller
    n = spec.n
    auto: list[AutoBound] | None = None
    const: FloatArray | None = None
    if law == "arc":
        dphi: list[ca.SX] = [ca.SX(0)] * n
        const = np.zeros(n)
    elif c.delta_phi == "auto":
        try:
            auto = known_auto if known_auto is not None else auto_delta_phi(
                model, spec, c.known_term == "desired")
        except ValueError as exc:
            # δ_φ is not written: the bound fails on what φ (and f_0) are made of
            raise smap.error(_phi_field(spec, c.known_term == "desired"),
                             _auto_failure(exc)) from None
        const = np.array([b.upper for b in auto])
        dphi = [ca.SX(v) for v in const]
    else:
        names = set(model.state_names) | {"t"}
        cas = {"t": model.t, **{s: model.x[i] for i, s in enumerate(model.state_names)}}
        dphi = []
        for i, txt in enumerate(c.delta_phi):
            try:
                e = parse_expression(txt, names)
            except ExpressionError as exc:
                raise smap.error(("controller", "delta_phi", i), str(exc)) from None
            dphi.append(to_casadi(e, cas))
        if all(ca.SX(v).is_constant() for v in dphi):   # explicit numbers
            const = np.array([float(ca.evalf(ca.SX(v))) for v in dphi])
    d_xi, d_x = transformed(dphi, K_norm)
    if m == 0:
        d_x = ca.SX(0)
    return RegressorBounds(dphi, ca.SX(d_xi), ca.SX(d_x), auto, const)


def _phi_field(spec: Spec, include_f0: bool) -> SpecPath:
    """The spec field that holds the regressor an automatic δ_φ is computed from: the
    dynamics, or the first per-parameter regressor (or known term) that uses a function
    or an operation that can be unbounded or undefined."""
    if spec.plant.dynamics is not None:
        return ("plant", "dynamics")
    fields: list[tuple[SpecPath, str | float | None]] = [
        (("plant", "parameters", q, "regressor"), p.regressor)
        for q, p in spec.plant.parameters.items()]
    if include_f0 and spec.plant.known is not None:
        fields.append((("plant", "known"), spec.plant.known))
    risky = ("/", "**", "sqrt", "log", "tan", "abs", "sign", "min", "max")
    for path, text in fields:
        if isinstance(text, str) and any(r in text for r in risky):
            return path
    return ("plant", "parameters")


def _auto_failure(exc: ValueError) -> str:
    """Our own messages as they are; a failure inside the interval arithmetic said so."""
    if type(exc) is ValueError:
        return str(exc)
    return (f"δ_φ (auto) cannot be bounded over the domain: {exc}; is the expression "
            "defined on the whole domain? Shrink the domain or give delta_phi explicitly")


def _xc0_function(lin: SlidingDesign, n: int) -> ca.Function:
    """[27]: x_c(0) = −C_cᵀ(C_c C_cᵀ)⁻¹ L_ξᵀ e(0) (minimum norm, ξ(0) = 0)."""
    x0 = ca.SX.sym("x0", n)
    yd0 = ca.SX.sym("yd0", n + 1)
    if lin.n_c:
        Ccn = lin.C_c.ravel()
        gain = -Ccn / float(Ccn @ Ccn)
        xc0 = ca.DM(gain) * ca.dot(ca.DM(lin.L_xi), x0 - yd0[:n])
    else:
        xc0 = ca.SX(0, 1)
    return ca.Function("xc0", [x0, yd0], [xc0], ["x0", "yd0"], ["xc0"])


def compensator_update(loop: SampledLoop, xc: ca.SX, e1: ca.SX,
                       box: FloatArray | None = None) -> ca.SX:
    """x_c[k+1] = A_d x_c[k] + B_d e_1[k], the exact ZOH of [24], clamped to ±box
    (anti-wind-up, :mod:`dcarc_gen.design.anti_windup`)."""
    if loop.Ad.shape[0] == 0:
        return ca.SX(0, 1)
    return clamp(ca.mtimes(ca.DM(loop.Ad), xc) + ca.DM(loop.Bd) * e1, box)


def normal_form_stage(spec: Spec, model: SymbolicModel, lin: SlidingDesign,
                      adapt: Adaptation, bounds: RegressorBounds, loop: SampledLoop,
                      options: DesignOptions,
                      inertia: unknown_inertia.InertiaTerms | None = None) -> LawStage:
    """The ξ stage: CasADi functions of [33] (or ARC), its gains and Theorem 3 [38].

    With ``inertia`` (theory §10) θ̂ is ϑ̂ = [θ̂_0; θ̂], the regressor ψ = [−y_d^(n); φ_d]
    (ARC: [−a_r; φ(x)]), α_a = θ̂_0 y_d^(n) − φ_dᵀθ̂ − f_0 and the m part of α_s1 is
    weighted by θ_0,n (ARC: moved into α_a as θ̂_0 m).
    """
    c = spec.controller
    law = c.law
    n, nc, p = spec.n, lin.n_c, len(adapt.names)
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", n)
    xc = ca.SX.sym("xc", nc)
    th = ca.SX.sym("theta_hat", p)
    yd = ca.SX.sym("yd", n + 1)
    xd = yd[:n]
    e = x - xd
    e1 = e[0]

    phi_x = model.at(model.phi, x, t)
    phi_d_expr = ca.densify(model.at(model.phi, xd, t))
    m_part = unknown_inertia.m_expression(lin, e, xc)   # a_r = y_d^(n) + m (theory §10)
    if inertia is not None:   # ψ_d = [−y_d^(n); φ_d], ψ = [−a_r; φ(x)] (theory §10)
        phi_d_expr = ca.vertcat(-yd[n], phi_d_expr)
        phi_x_r = ca.vertcat(-(yd[n] + m_part), phi_x)
    else:
        phi_x_r = phi_x
    pd = ca.SX.sym("phi_d", p)
    phi_r = phi_x_r if law == "arc" else pd
    f0 = model.at(model.f0, xd if (c.known_term == "desired" and law != "arc") else x, t)
    delta = model.at(model.delta, x, t)
    Cc = ca.DM(lin.C_c)
    xi = ca.dot(ca.DM(lin.L_xi), e) + (ca.mtimes(Cc, xc) if nc else 0)
    x_xi = ca.vertcat(xc, e[: n - 1]) if n > 1 else xc

    k_req = c.k_xi + bounds.delta_xi + (bounds.delta_x ** 2 / (2 * lin.k0) if lin.m else 0)
    k_req = model.at(k_req, x, t)
    k_s1 = k_req if c.k_s1 == "auto" else ca.SX(float(c.k_s1))
    eta = c.h_smoothing if c.h_smoothing is not None else (
        H_SMOOTHING_INPUT_DYNAMICS if spec.has_input_dynamics else 0.0)
    h = _h(adapt, phi_r, eta, inertia) + delta  # h of [14]/[36]

    if inertia is None:
        a_a = alpha_a(yd[n], phi_r, th, f0)
    else:                # θ̂_0 y_d^(n) − φ_dᵀθ̂ − f_0 = −f_0 − ψ_dᵀϑ̂ (ARC: φ(x))
        a_a = alpha_a(th[0] * yd[n], phi_r[1:], th[1:], f0)
    # the m part of a_r: weight 1 (unit gain), θ_0,n (DCARC/DRC), θ̂_0 (ARC: the rest of
    # θ̂_0 a_r, kept beside α_s1 = −k_s1 ξ − B_ξᵀP_ξx_ξ so that θ̂_0 = 1 rounds as [33])
    w_m: float | ca.SX = 1.0 if inertia is None else (th[0] if law == "arc"
                                                         else inertia.nominal)
    alpha_s1 = -k_s1 * xi
    if nc:
        alpha_s1 -= w_m * ca.mtimes(Cc, ca.mtimes(ca.DM(lin.A_c), xc) + ca.DM(lin.B_c) * e1)
    if n >= 2:
        alpha_s1 -= w_m * ca.dot(ca.DM(lin.l), e[1:n])
    if lin.m:
        alpha_s1 -= ca.mtimes(ca.DM(lin.BtP), x_xi)
    alpha_s2, g_robust = robust_term(h, xi, c.epsilon, c.robust_term)
    u = saturate(a_a + alpha_s1 + alpha_s2, c.u_limit)
    tau = phi_r * xi
    theta_next = adapt.update(th, tau, c.sample_time)
    lambda_V = unknown_inertia.lambda_V(lin.lambda_V_x, c.k_xi, inertia)   # Theorem 3 [38]
    box = xc_box(spec, lin, lambda_V)
    xc_next = compensator_update(loop, xc, e1, box)

    out = {"u": u, "tau": tau, "theta_next": theta_next, "xc_next": xc_next, "xi": xi,
           "x_xi": x_xi, "alpha_a": a_a, "alpha_s1": alpha_s1, "alpha_s2": alpha_s2,
           "k_s1": k_s1, "k_s1_required": k_req, "h": h, "gain_total": k_s1 + g_robust,
           "phi_d": pd, "phi_x": phi_x}
    # everything above uses the symbol pd for φ_d; the on-line law substitutes
    # φ_d = φ(x_d, t), the table law (Remark 2) takes φ_d as an input
    online = [ca.substitute(out[k], pd, phi_d_expr) for k in OUTPUTS]
    control = ca.Function("control", [t, x, xc, th, yd], online, list(INPUTS), list(OUTPUTS))
    table_outs = ["u", "theta_next", "xc_next"]
    control_tab = ca.Function("control_tab", [t, x, xc, th, yd, pd],
                              [out[k] for k in table_outs], list(INPUTS) + ["phi_d"],
                              table_outs)

    # the gains on the reference, over (t, x)
    ref_t = ca.substitute(ca.vertcat(*model.yd[: n + 1]), model.t, t)
    on_ref = [ca.substitute(ca.substitute(v, pd, phi_d_expr), yd, ref_t)
              for v in (k_s1, k_req, h, k_s1 + g_robust, g_robust)]
    if nc and inertia is not None and law == "arc":  # h holds a_r, hence x_c: take x_c = 0
        on_ref = [ca.substitute(v, xc, ca.DM.zeros(nc)) for v in on_ref]
    # over an envelope the reference derivatives the gains use are grid axes too
    z, axes = gain_axes(model, x, on_ref)
    grid_function = ca.Function("gains_xi", [t, z], on_ref)
    given = None if c.k_s1 == "auto" else float(c.k_s1)
    check = linear_loop_check(loop, options.gain_sweep, options.bearable_gain)
    info: dict[str, object] = {"xc_box": box}
    scale, scale_text = 1.0, ""
    if inertia is not None:
        check = unknown_inertia.loop_check(lin, c.sample_time, inertia,
                                           lambda lp: linear_loop_check(lp, options.gain_sweep,
                                                                             options.bearable_gain))
        info["inertia"] = inertia
        scale, scale_text = 1.0 / inertia.minimum, f" / {inertia.name}_min"
    return LawStage(
        error="ξ", gain_name="k_s1", condition="[34]", theorem="Theorem 3",
        auto_rule="k_ξ + δ_ξ + δ_x²/(2k_0)", gain_path=("controller", "k_s1"),
        gain_given=given,
        functions={"control": control, "control_tab": control_tab,
                   "xc0": _xc0_function(lin, n)},
        grid_function=grid_function, grid_axes=axes,
        terms=(("k_s1", "k_s1 (auto: k_ξ, δ_φ, i.e. the model's smoothness and the domain)"),
               (ROBUST_LABEL[c.robust_term], "epsilon")),
        lambda_V=lambda_V, epsilon_V=float(c.epsilon),
        loop_check=check, grid=options.grid_xi, gain_scale=scale, gain_scale_text=scale_text,
        hint_auto="use a smoother model (e.g. a wider tanh), a smaller domain, a shorter "
                  "sample time, or an explicit gain k_s1",
        hint_given="lower the explicit k_s1 (the certificate then says whether [34] still "
                   "holds), use a smoother model, a smaller domain or a shorter sample time",
        info=info)


def _h(adapt: Adaptation, psi: ca.SX, eta: float,
       inertia: unknown_inertia.InertiaTerms | None) -> ca.SX:
    """The regressor part of h [14]/[36]: Σ θ_M,i |ψ_i| (with an unknown inertia the term
    θ_0,M |ψ_0| is added; a known one, θ_0,M = 0, adds nothing: theory §10)."""
    if inertia is None or adapt.theta_M[0] > 0:
        return regressor_bound(adapt.theta_M, psi, eta)
    return regressor_bound(adapt.theta_M[1:], psi[1:], eta)
