"""The backstepping stage: DCARC with first-order input dynamics (theory §4, paper §5).

The normal-form design gives α = α_a(θ̂,t) + α_s(x_e,t) [33]; here u is a
measured state with u̇ = f_u0 + φ_uᵀθ + Δ_u + v [42], and the new input v
makes z_u = u − α converge [46]–[55]. Everything is derived automatically
with CasADi, for any order n and any compensator:

* α_s is rewritten as a function of x_e = [x_c, e_1..e_{n−1}, ξ] [31] and t,
  with x = x_d(t) + C_e x_e; ∂α_s/∂x_ξ and ∂α_s/∂ξ are its Jacobian, and
  ∂α_s/∂t is the partial at fixed x_e, i.e. ∂/∂t + Σ_i ∂/∂y_d^(i) · y_d^(i+1)
  (the time derivative along the reference, which needs y_d^(n+1));
* v_a, v_s1, v_s2, v_s3 of [46], [52], [54], φ_α of [48], τ of [53] and the
  gain k_su of [55].
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, cast

import casadi as ca
import numpy as np

from dcarc_gen.design.adaptation import alpha_a, saturate
from dcarc_gen.design.bounds import AutoBound, gradient_sup, interval_box
from dcarc_gen.design.normal_form import compensator_update
from dcarc_gen.design.robust import regressor_bound, robust_term
from dcarc_gen.design.sampled_check import feedforward_range
from dcarc_gen.design.stage import LawStage, LoopCheck
from dcarc_gen.design.types import FloatArray, SpecPath
from dcarc_gen.spec.expressions import NONSMOOTH, ExpressionError, parse_expression, to_casadi
from dcarc_gen.spec.schema import source_map

if TYPE_CHECKING:
    from dcarc_gen.design.adaptation import Adaptation
    from dcarc_gen.design.linear import SampledLoop, SlidingDesign
    from dcarc_gen.design.model import SymbolicModel
    from dcarc_gen.design.normal_form import RegressorBounds
    from dcarc_gen.design.options import DesignOptions
    from dcarc_gen.spec.schema import Spec

# The input-dynamics members of SymbolicModel (u, phi_u, fu0, delta_u) are
# Optional; build_model sets them whenever there are input dynamics, the only case in
# which this module is used, so they are cast to their set types here.


def _dt(expr: ca.SX, t: ca.SX, yd: ca.SX, nyd_used: int) -> ca.SX:
    """Time derivative along the reference at fixed x_e: ∂/∂t + Σ ∂/∂y_d^(i) · y_d^(i+1)."""
    d = ca.jacobian(expr, t)
    d += ca.mtimes(ca.jacobian(expr, yd[:nyd_used]), yd[1:nyd_used + 1])
    return d


def design_values(spec: Spec, lin: SlidingDesign) -> tuple[float, float, float, float]:
    """ε_u, g_u, d_2, d_ξ with defaults and the checks of [55]."""
    smap = source_map(spec)
    c = spec.controller
    b = c.backstepping
    eps_u = b.epsilon_u if b.epsilon_u is not None else c.epsilon
    g_u = b.g_u if b.g_u is not None else c.k_xi
    d_xi = b.d_xi if b.d_xi is not None else 0.5 * c.k_xi
    if not 0 < d_xi < c.k_xi:
        raise smap.error(("controller", "backstepping", "d_xi"), f"d_ξ = {d_xi:g} must satisfy "
                         f"0 < d_ξ < k_ξ = {c.k_xi:g} [55]")
    if lin.m:
        room = lin.lambda_min_Q - lin.k0
        d2 = b.d2 if b.d2 is not None else 0.25 * room
        if not 0 < 2 * d2 < room:
            raise smap.error(("controller", "backstepping", "d2"), f"d_2 = {d2:g} must satisfy "
                             f"0 < 2d_2 < λ_min(Q_ξ) − k_0 = {room:.6g} [55]")
    else:
        d2 = b.d2 if b.d2 is not None else 0.0
    return float(eps_u), float(g_u), float(d2), float(d_xi)


def _phi_u_field(spec: Spec) -> SpecPath:
    """The input-dynamics regressor entry an automatic δ_φu is computed from (the first
    that uses an operation that can be unbounded or undefined, else the regressor)."""
    indyn = spec.plant.input_dynamics
    base: SpecPath = ("plant", "input_dynamics", "regressor")
    if indyn is None or not indyn.regressor:
        return ("plant", "input_dynamics")
    risky = ("/", "**", "sqrt", "log", "tan", "abs", "sign", "min", "max")
    for q, text in indyn.regressor.items():
        if isinstance(text, str) and any(r in text for r in risky):
            return base + (q,)
    return base


def auto_delta_phi_u(model: SymbolicModel, spec: Spec) -> list[AutoBound]:
    """δ_φu1 ≥ sup‖∇_x(φ_uᵀθ)‖, δ_φu2 ≥ sup|∂(φ_uᵀθ)/∂u| over domain × Ω_θ [44]."""
    g = ca.dot(model.theta, cast(ca.SX, model.phi_u))
    box = interval_box(model, spec, u=True)
    sq = 0.0
    samp = 0.0
    boxes = 0
    for i, name in enumerate(model.state_names):
        r = gradient_sup(g, model.x[i], name, model, box, "φ_u", "delta_phi_u", "φ_uᵀθ")
        if r is not None:
            sq += r.upper ** 2
            samp += r.lower ** 2
            boxes += r.boxes
    r2 = gradient_sup(g, cast(ca.SX, model.u), spec.plant.input, model, box, "φ_u",
                      "delta_phi_u", "φ_uᵀθ")
    return [AutoBound("x", math.sqrt(sq), math.sqrt(samp), boxes),
            AutoBound(spec.plant.input, r2.upper if r2 else 0.0, r2.lower if r2 else 0.0,
                      r2.boxes if r2 else 0)]


def backstepping_stage(spec: Spec, model: SymbolicModel, lin: SlidingDesign, adapt: Adaptation,
                       xi_stage: LawStage, bounds: RegressorBounds, loop: SampledLoop,
                       options: DesignOptions) -> LawStage:
    """The z_u stage: CasADi functions of the law [46]–[54], its gain [55] and Theorem 4."""
    smap = source_map(spec)
    c = spec.controller
    if c.law == "arc":
        raise smap.error(("controller", "law"), "input dynamics need the DCARC backstepping of "
                         "paper §5 (law dcarc or drc): ARC's α_a depends on the measured state")
    eps_u, g_u, d2, d_xi = design_values(spec, lin)
    n, nc, p, m = spec.n, lin.n_c, model.p, lin.m
    T = c.sample_time
    t = ca.SX.sym("t")
    xf = ca.SX.sym("x", n + 1)
    x, u = xf[:n], xf[n]
    xc = ca.SX.sym("xc", nc)
    th = ca.SX.sym("theta_hat", p)
    yd = ca.SX.sym("yd", n + 2)
    normal = xi_stage.functions["control"]
    nf = normal.call({"t": t, "x": x, "xc": xc, "theta_hat": th, "yd": yd[:n + 1]})
    xi, x_xi, k_s1 = nf["xi"], nf["x_xi"], nf["k_s1"]
    alpha_s2, phi_d = nf["alpha_s2"], nf["phi_d"]

    xd = yd[:n]
    f0_d = model.at(model.f0, xd, t)
    a_a = alpha_a(yd[n], phi_d, th, f0_d)
    alpha_s = nf["alpha_s1"] + alpha_s2
    if c.known_term == "measured":
        alpha_s = alpha_s - (model.at(model.f0, x, t) - f0_d)
    alpha = a_a + alpha_s

    # α_s in the coordinates x_e = [x_c, e_1..e_{n−1}, ξ] (x = x_d + C_e x_e)
    xe = ca.SX.sym("xe", m + 1)
    x_of = xd + ca.mtimes(ca.DM(lin.C_e), xe)
    alpha_s_e = ca.substitute(alpha_s, ca.vertcat(x, xc),
                              ca.vertcat(x_of, xe[:nc] if nc else ca.SX(0, 1)))
    J = ca.jacobian(alpha_s_e, xe)
    dts_e = _dt(alpha_s_e, t, yd, n)
    xe_meas = ca.vertcat(x_xi, xi)
    back: Callable[[ca.SX], ca.SX] = lambda e: ca.substitute(e, xe, xe_meas)
    da_dxxi = back(J[:, :m]) if m else ca.SX(1, 0)
    da_dxi = back(J[:, m])
    da_dt = back(dts_e)
    dta = _dt(a_a, t, yd, n + 1)   # ∂α_a/∂t needs y_d^(n+1)

    z_u = u - alpha
    A_xi, B_xi = ca.DM(lin.A_xi), ca.DM(lin.B_xi)
    cross = ca.mtimes(ca.DM(lin.BtP), x_xi) if m else 0
    xi_known = z_u - k_s1 * xi - cross + alpha_s2
    move = ca.mtimes(da_dxxi, ca.mtimes(A_xi, x_xi) + B_xi * xi) if m else 0

    phi_ud = model.at(cast(ca.SX, model.phi_u), xd, t, a_a)   # φ_u at x_d and u_d = α_a [44]
    phi_alpha = phi_ud - da_dxi * phi_d          # [48]
    delta = model.at(model.delta, x, t)
    h_u = regressor_bound(adapt.theta_M, phi_alpha) + \
        model.at(cast(ca.SX, model.delta_u), x, t, u) + \
        ca.fabs(da_dxi) * delta                  # h_u of [52]
    robust = c.backstepping.robust_term or c.robust_term

    k_req, dphiu_auto = _k_su_required(spec, model, lin, model.at(bounds.delta_x, x, t),
                                       model.at(bounds.delta_xi, x, t), da_dxi, k_s1,
                                       nf["gain_total"] - k_s1, g_u, d2, d_xi, x, u, t)
    k_su = k_req if c.backstepping.k_su == "auto" else ca.SX(float(c.backstepping.k_su))
    v_s2, g_rob = robust_term(h_u, z_u, eps_u, robust)
    v_s1 = -k_su * z_u - xi + da_dt + move + da_dxi * xi_known
    tau = phi_d * xi + phi_alpha * z_u           # [53]
    theta_next = adapt.update(th, tau, T)
    v_s3 = -ca.dot(phi_d, theta_next - th) / T   # [54] with the sampled update
    # the gain on z_u that v_s3 adds through θ̂̇ = Γτ, τ ∋ φ_α z_u (theory §6)
    g_adapt = ca.fabs(ca.dot(phi_d, ca.DM(adapt.gamma) * phi_alpha))
    v_a = dta - ca.dot(phi_ud, th) - model.at(cast(ca.SX, model.fu0), x, t, u)
    v = saturate(v_a + v_s1 + v_s2 + v_s3, c.u_limit)
    xc_next = compensator_update(loop, xc, x[0] - yd[0], xi_stage.info.get("xc_box"))
    total = k_su + g_rob + g_adapt

    out = {"u": v, "theta_next": theta_next, "xc_next": xc_next, "tau": tau, "xi": xi,
           "x_xi": x_xi, "z_u": z_u, "alpha": alpha, "alpha_a": a_a, "alpha_s": alpha_s,
           "alpha_s2": alpha_s2, "k_s1": k_s1, "k_su": k_su, "k_su_required": k_req,
           "h_u": h_u, "gain_total_u": total, "dalpha_dxi": da_dxi,
           "dalpha_dxxi": da_dxxi, "dalpha_dt": da_dt, "v_a": v_a, "v_s1": v_s1, "v_s2": v_s2,
           "v_s3": v_s3, "phi_alpha": phi_alpha, "phi_d": phi_d, "phi_ud": phi_ud}
    names_in = ["t", "x", "xc", "theta_hat", "yd"]
    control = ca.Function("control", [t, xf, xc, th, yd], list(out.values()), names_in,
                          list(out))
    alpha_f = ca.Function("alpha", [t, x, xc, th, yd[:n + 1]], [alpha], names_in, ["alpha"])
    x0 = ca.SX.sym("x0", n + 1)
    yd0 = ca.SX.sym("yd0", n + 2)
    xc0 = xi_stage.functions["xc0"](x0[:n], yd0[:n + 1])
    xc0_f = ca.Function("xc0", [x0, yd0], [xc0], ["x0", "yd0"], ["xc0"])
    nodes = {"v (control law)": int(control.n_instructions()),
             "alpha": int(alpha_f.n_instructions()),
             "normal-form law": int(normal.n_instructions())}
    lam_parts = [2 * (c.k_xi - d_xi), 2 * g_u]
    if m:
        lam_parts.append((lin.lambda_min_Q - lin.k0 - 2 * d2) / lin.lambda_max_P)
    lam = float(min(lam_parts))
    if not lam > 0:
        raise smap.error(("controller", "backstepping"), f"λ_V of Theorem 4 is {lam:.4g} ≤ 0")

    # the gains on the reference at x_c = 0, θ̂ = θ̂(0), over (t, x, u)
    ref = ca.substitute(ca.vertcat(*model.yd), model.t, t)
    fixed = [ca.substitute(ca.substitute(ca.substitute(e, yd, ref), xc, ca.DM.zeros(nc)),
                           th, ca.DM(adapt.theta0))
             for e in (k_su, k_req, h_u, total, g_rob, g_adapt)]
    grid_function = ca.Function("gains_zu", [t, xf], fixed)
    given = None if c.backstepping.k_su == "auto" else float(c.backstepping.k_su)
    return LawStage(
        error="z_u", gain_name="k_su", condition="[55]", theorem="Theorem 4",
        auto_rule="the right-hand side of [55]", gain_path=("controller", "backstepping", "k_su"),
        gain_given=given, functions={"control": control, "alpha": alpha_f, "xc0": xc0_f},
        grid_function=grid_function,
        grid_axes=tuple(model.state_names) + (spec.plant.input,),
        terms=(("k_su", "backstepping.k_su"),
               ({"quadratic": "robust term h_u²/(4ε_u)", "tanh": "robust term κh_u²/ε_u"}[robust],
                "backstepping.epsilon_u"),
               ("adaptation feedback φ_dᵀΓφ_α (through v_s3)", "gamma")),
        lambda_V=lam, epsilon_V=float(c.epsilon + eps_u),
        loop_check=lambda g_lo, g_hi: frozen_time_check(spec, model, control, adapt.theta0,
                                                        loop, options.frozen_time_points),
        hint_auto="give an explicit k_su that the sampled loop bears (Theorem 4 is then not "
                  "certified), a shorter sample time, or a smaller domain",
        hint_given="lower k_su or shorten the sample time", show_required=True,
        grid=options.grid_zu,
        info={"epsilon_u": eps_u, "g_u": g_u, "d2": d2, "d_xi": d_xi,
              "delta_phi_u_auto": dphiu_auto, "nodes": nodes})


def _k_su_required(spec: Spec, model: SymbolicModel, lin: SlidingDesign, delta_x_sx: ca.SX,
                   delta_xi_sx: ca.SX, da_dxi: ca.SX, k_s1: ca.SX, g_robust: ca.SX,
                   g_u: float, d2: float, d_xi: float, x: ca.SX, u: ca.SX,
                   t: ca.SX) -> tuple[ca.SX, list[AutoBound] | None]:
    """The right-hand side of [55] as an SX expression of the measured state, and the
    auto bounds δ_φu of [44] it used (None when they were given)."""
    smap = source_map(spec)
    b = spec.controller.backstepping
    nc, m = lin.n_c, lin.m
    auto: list[AutoBound] | None = None
    if b.delta_phi_u == "auto":
        try:
            auto = auto_delta_phi_u(model, spec)
        except ValueError as exc:
            # δ_φu is not written: the bound fails on φ_u, where the user wrote it
            raise smap.error(_phi_u_field(spec), str(exc)) from None
        d1, d2u = ca.SX(auto[0].upper), ca.SX(auto[1].upper)
    else:
        if len(b.delta_phi_u) != 2:
            raise smap.error(("controller", "backstepping", "delta_phi_u"),
                             f"expected [δ_φu1, δ_φu2], got {len(b.delta_phi_u)} entries")
        names = set(model.state_names) | {"t", spec.plant.input}
        syms = {"t": t, **{s: x[i] for i, s in enumerate(model.state_names)},
                spec.plant.input: u}
        vals = []
        for i, txt in enumerate(b.delta_phi_u):
            try:
                e = parse_expression(txt, names)
            except ExpressionError as exc:
                raise smap.error(("controller", "backstepping", "delta_phi_u", i),
                                 str(exc)) from None
            vals.append(to_casadi(e, syms))
        d1, d2u = vals
    # |α_s| ≤ c ‖x_e‖: the coefficients of the linear part of α_s1 in x_e (k_s1 at the
    # current state; α_s1 + k_s1 ξ = −F_e e − F_c x_c with e = C_e x_e), the slope of α_s2
    # and, with measured f_0, its Lipschitz bound
    Ce = lin.C_e
    F_e, F_c = lin.feedback_row
    a0 = -(F_e @ Ce)
    a0[:nc] -= F_c
    a_sq = ca.SX(float(np.sum(a0[:m] ** 2))) + (a0[m] - k_s1) ** 2
    c_bound = ca.sqrt(a_sq) + g_robust
    if spec.controller.known_term == "measured":
        lf0 = _f0_lipschitz(model, spec)
        c_bound = c_bound + lf0 * float(np.linalg.norm(Ce, 2))
    ce_norm = float(np.linalg.norm(Ce, 2))
    d3 = d1 * ce_norm + d2u * c_bound
    d4 = d2u
    k = g_u + d4 + (d3 + ca.fabs(da_dxi) * delta_xi_sx) ** 2 / (4 * d_xi)
    if m:
        k = k + (d3 + ca.fabs(da_dxi) * delta_x_sx) ** 2 / (4 * d2)
    return k, auto


def _f0_lipschitz(model: SymbolicModel, spec: Spec) -> float:
    box = interval_box(model, spec, theta=False)
    sq = 0.0
    for i, name in enumerate(model.state_names):
        r = gradient_sup(model.f0, model.x[i], name, model, box, "f_0", "delta_phi", "f_0")
        if r is not None:
            sq += r.upper ** 2
    return math.sqrt(sq)


def check_smooth(spec: Spec, model: SymbolicModel) -> None:
    """α_s is differentiated, so it must be C¹: no abs/sign/min/max in what enters it,
    and a smoothed h (η > 0: √(φ² + η²) instead of |φ|)."""
    smap = source_map(spec)
    if spec.controller.h_smoothing == 0:
        raise smap.error(("controller", "h_smoothing"), "must be > 0 with input dynamics: "
                         "α_s is differentiated (backstepping, Theorem 4), and with η = 0 "
                         "h has |φ_i|, which is not differentiable where φ_i = 0; leave it "
                         "unset for the default")
    where: dict[str, SpecPath] = {"dynamics": ("plant", "dynamics"),
                                  "known": ("plant", "known"), "delta": ("plant", "delta")}
    for key, e in model.exprs.items():
        path = where.get(key)
        if key.startswith("regressor."):
            path = ("plant", "parameters", key.split(".", 1)[1], "regressor")
        if path is None:
            continue
        rough = e.functions & NONSMOOTH
        if rough:
            raise smap.error(path, f"uses {', '.join(sorted(rough))}: with input dynamics "
                             "α_s is differentiated (backstepping), so it must be C¹; use "
                             "smooth functions (tanh for sign, sqrt(x**2 + η**2) for abs)")
    dphi = spec.controller.delta_phi
    if isinstance(dphi, list):
        for i, txt in enumerate(dphi):
            if isinstance(txt, str) and any(f + "(" in txt.replace(" ", "") for f in NONSMOOTH):
                raise smap.error(("controller", "delta_phi", i), "must be smooth with input "
                                 "dynamics (k_s1 is differentiated)")


def frozen_time_check(spec: Spec, model: SymbolicModel, control: ca.Function,
                      theta0: FloatArray, loop: SampledLoop, points: int) -> LoopCheck:
    """Largest spectral radius of the frozen-time linearised loop sampled at T.

    At times t_j along the window: x = x_d(t_j), u = u_d, x_c = 0, θ̂ = θ̂(0); the
    plant (with u as a state) and the law v are linearised there (CasADi Jacobians),
    the plant is discretised with zero-order hold on v (its Jacobian changes with
    t_j, so this is one matrix exponential per time), x_c by its exact ZOH.
    """
    from dcarc_gen.design.linear import expm

    n, nc = spec.n, loop.Ad.shape[0]
    T = spec.controller.sample_time
    t = control.sx_in(0)
    xf = control.sx_in(1)
    xcs = control.sx_in(2)
    out = control.call([t, xf, xcs, control.sx_in(3), control.sx_in(4)])
    names = control.name_out()
    v = out[names.index("u")]
    jac = ca.Function("jv", control.sx_in(), [ca.jacobian(v, xf), ca.jacobian(v, xcs),
                                              out[names.index("alpha")]])
    f_last = model.f0 + ca.dot(model.phi, ca.DM(theta0))
    f_u = cast(ca.SX, model.fu0) + ca.dot(cast(ca.SX, model.phi_u), ca.DM(theta0))
    xu = ca.vertcat(model.x, cast(ca.SX, model.u))
    plant_jac = ca.Function("jp", [model.t, xu], [ca.jacobian(f_last, xu), ca.jacobian(f_u, xu)])
    t0, t1 = spec.time_window()
    yd_f = ca.Function("yd", [model.t], [ca.vertcat(*model.yd)])
    N = n + 1
    worst = 0.0
    for tj in np.linspace(t0, t1, points):
        ydv = np.array(yd_f(tj), dtype=float).ravel()
        x0 = ydv[:n]
        # u_d = α_a(θ̂(0), t): the law's α at x_e = 0 (α does not depend on u)
        ud = float(jac(tj, np.concatenate([x0, [0.0]]), np.zeros(nc), theta0, ydv)[2])
        xfull = np.concatenate([x0, [ud]])
        Kx, Kc, _ = (np.array(m_, dtype=float) for m_ in jac(tj, xfull, np.zeros(nc), theta0,
                                                            ydv))
        Jl, Ju = (np.array(m_, dtype=float) for m_ in plant_jac(tj, xfull))
        M = np.zeros((N + 1, N + 1))
        for i in range(n - 1):
            M[i, i + 1] = 1.0
        M[n - 1, :N] = Jl.ravel()
        M[n - 1, n] += 1.0
        M[n, :N] = Ju.ravel()
        M[n, N] = 1.0
        E = expm(M * T)
        Phi, Gam = E[:N, :N], E[:N, N:]
        C = np.zeros((N + nc, N + nc))
        C[:N, :N] = Phi + Gam @ Kx.reshape(1, -1)
        if nc:
            C[:N, N:] = Gam @ Kc.reshape(1, -1)
            C[N:, 0] = loop.Bd.ravel()
            C[N:, N:] = loop.Ad
        worst = max(worst, float(np.max(np.abs(np.linalg.eigvals(C)))))
    return LoopCheck(rho_at_min=float("nan"), rho_at_max=worst, rho_worst=worst)


def check_input_domain(spec: Spec, model: SymbolicModel, adapt: Adaptation,
                       samples: int) -> None:
    """u_d = α_a(θ̂, t) must stay in the input's domain for every θ̂ in Ω_θ ([44] relies on it)."""
    smap = source_map(spec)
    ud_lo, ud_hi = feedforward_range(spec, model, adapt, samples)
    lo, hi = spec.domain[spec.plant.input]
    if ud_lo < lo or ud_hi > hi:
        raise smap.error(("domain", spec.plant.input), f"the desired input u_d = α_a(θ̂, t) "
                         f"ranges over [{ud_lo:.4g}, {ud_hi:.4g}] for θ̂ in Ω_θ, outside the "
                         f"domain [{lo:g}, {hi:g}]; widen the input's domain")
