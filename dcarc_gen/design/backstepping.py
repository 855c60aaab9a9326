"""DCARC backstepping for plants with first-order input dynamics (math page §4, paper §5).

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
from dataclasses import dataclass

import casadi as ca
import numpy as np

from dcarc_gen.design.bounds import AutoBound, interval_box
from dcarc_gen.spec.expressions import ExpressionError, parse_expression, to_casadi
from dcarc_gen.design.intervals import NotLipschitz, Unsupported, sup_abs
from dcarc_gen.design.robust import regressor_bound, robust_term
from dcarc_gen.spec.schema import source_map


@dataclass
class BacksteppingInfo:
    """Numbers of the backstepping step (Theorem 4 [56], gain [55])."""

    epsilon_u: float
    g_u: float
    d2: float
    d_xi: float
    lambda_V: float
    epsilon_V: float
    delta_phi_u_auto: list | None
    k_su: tuple = (0.0, 0.0)
    k_su_required: tuple = (0.0, 0.0)
    h_u: tuple = (0.0, 0.0)
    gain_total: tuple = (0.0, 0.0)
    gain_T: float = 0.0
    rho_max: float = float("nan")
    nodes: dict = None
    certified: bool = False
    report: dict = None


def _dt(expr, t, yd, nyd_used):
    """Time derivative along the reference at fixed x_e: ∂/∂t + Σ ∂/∂y_d^(i) · y_d^(i+1)."""
    d = ca.jacobian(expr, t)
    d += ca.mtimes(ca.jacobian(expr, yd[:nyd_used]), yd[1:nyd_used + 1])
    return d


def design_values(spec, lin):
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


def auto_delta_phi_u(model, spec) -> list[AutoBound]:
    """δ_φu1 ≥ sup‖∇_x(φ_uᵀθ)‖, δ_φu2 ≥ sup|∂(φ_uᵀθ)/∂u| over domain × Ω_θ [44]."""
    import sympy as sp

    g = sum((th * ph for th, ph in zip(model.sym_theta, model.sym_phi_u)), sp.Integer(0))
    box = interval_box(model, spec, u=True)
    sq = 0.0
    samp = 0.0
    boxes = 0
    for xs in model.sym_x:
        grad = sp.diff(g, xs)
        if grad != 0:
            r = _sup(grad, box, xs)
            sq += r.upper ** 2
            samp += r.lower ** 2
            boxes += r.boxes
    du = sp.diff(g, model.sym_u)
    r2 = _sup(du, box, model.sym_u) if du != 0 else None
    return [AutoBound("x", math.sqrt(sq), math.sqrt(samp), boxes),
            AutoBound(spec.plant.input, r2.upper if r2 else 0.0, r2.lower if r2 else 0.0,
                      r2.boxes if r2 else 0)]


def _sup(expr, box, wrt):
    try:
        res = sup_abs(expr, box)
    except NotLipschitz:
        raise ValueError(f"φ_u is not Lipschitz in {wrt}; use a smooth model or give "
                         "delta_phi_u explicitly") from None
    except Unsupported as exc:
        raise ValueError(f"cannot bound ∂(φ_uᵀθ)/∂{wrt} automatically ({exc}); give "
                         "delta_phi_u explicitly") from None
    if not math.isfinite(res.upper):
        raise ValueError(f"∂(φ_uᵀθ)/∂{wrt} is unbounded over the domain")
    return res


def build(spec, model, lin, funcs, delta_x_sx, delta_xi_sx):
    """CasADi functions of the backstepping law and the Theorem 4 numbers."""
    smap = source_map(spec)
    c = spec.controller
    law = c.law
    if law == "arc":
        raise smap.error(("controller", "law"), "input dynamics need the DCARC backstepping of "
                         "§5 (law dcarc or drc): ARC's α_a depends on the measured state")
    eps_u, g_u, d2, d_xi = design_values(spec, lin)
    n, nc, p, m = spec.n, lin.n_c, model.p, lin.m
    T = c.sample_time
    t = ca.SX.sym("t")
    xf = ca.SX.sym("x", n + 1)
    x, u = xf[:n], xf[n]
    xc = ca.SX.sym("xc", nc)
    th = ca.SX.sym("theta_hat", p)
    yd = ca.SX.sym("yd", n + 2)
    nf = funcs["control"].call({"t": t, "x": x, "xc": xc, "theta_hat": th, "yd": yd[:n + 1]})
    xi, x_xi, k_s1 = nf["xi"], nf["x_xi"], nf["k_s1"]
    alpha_s2, phi_d = nf["alpha_s2"], nf["phi_d"]

    def at(expr, xv, uv=None):
        out = ca.substitute(ca.substitute(expr, model.x, xv), model.t, t)
        if uv is not None and model.u is not None:
            out = ca.substitute(out, model.u, uv)
        return out

    xd = yd[:n]
    f0_d = at(model.f0, xd)
    alpha_a = yd[n] - ca.dot(phi_d, th) - f0_d
    alpha_s = nf["alpha_s1"] + alpha_s2
    if c.known_term == "measured":
        alpha_s = alpha_s - (at(model.f0, x) - f0_d)
    alpha = alpha_a + alpha_s

    # α_s in the coordinates x_e = [x_c, e_1..e_{n−1}, ξ] (x = x_d + C_e x_e)
    xe = ca.SX.sym("xe", m + 1)
    x_of = xd + ca.mtimes(ca.DM(lin.C_e), xe)
    alpha_s_e = ca.substitute(alpha_s, ca.vertcat(x, xc),
                              ca.vertcat(x_of, xe[:nc] if nc else ca.SX(0, 1)))
    J = ca.jacobian(alpha_s_e, xe)
    dts_e = _dt(alpha_s_e, t, yd, n)
    xe_meas = ca.vertcat(x_xi, xi)
    back = lambda e: ca.substitute(e, xe, xe_meas)  # noqa: E731
    da_dxxi = back(J[:, :m]) if m else ca.SX(1, 0)
    da_dxi = back(J[:, m])
    da_dt = back(dts_e)
    dta = _dt(alpha_a, t, yd, n + 1)   # ∂α_a/∂t needs y_d^(n+1)

    z_u = u - alpha
    A_xi, B_xi = ca.DM(lin.A_xi), ca.DM(lin.B_xi)
    cross = ca.mtimes(ca.DM(lin.B_xi.T @ lin.P_xi), x_xi) if m else 0
    xi_known = z_u - k_s1 * xi - cross + alpha_s2
    move = ca.mtimes(da_dxxi, ca.mtimes(A_xi, x_xi) + B_xi * xi) if m else 0

    u_d = alpha_a
    phi_ud = at(model.phi_u, xd, u_d)
    phi_alpha = phi_ud - da_dxi * phi_d
    theta_M = np.array([q.max - q.min for q in spec.plant.parameters.values()])
    delta = at(model.delta, x)
    h_u = regressor_bound(theta_M, phi_alpha) + at(model.delta_u, x, u) + \
        ca.fabs(da_dxi) * delta
    robust = c.backstepping.robust_term or c.robust_term

    # k_su of [55]
    k_req, dphiu_auto = _k_su_required(spec, model, lin, at(delta_x_sx, x), at(delta_xi_sx, x),
                           da_dxi, k_s1, nf["gain_total"] - k_s1, g_u, d2, d_xi, x, u, t)
    k_su = k_req if c.backstepping.k_su == "auto" else ca.SX(float(c.backstepping.k_su))
    v_s2, g_rob = robust_term(h_u, z_u, eps_u, robust)
    v_s1 = -k_su * z_u - xi + da_dt + move + da_dxi * xi_known
    tau = phi_d * xi + phi_alpha * z_u
    gamma = np.zeros(p) if law == "drc" else np.array(spec.gamma_vector())
    lo = ca.DM([q.min for q in spec.plant.parameters.values()])
    hi = ca.DM([q.max for q in spec.plant.parameters.values()])
    theta_next = ca.fmin(ca.fmax(th + T * ca.DM(gamma) * tau, lo), hi)
    v_s3 = -ca.dot(phi_d, theta_next - th) / T          # [54] with the sampled update
    # the gain on z_u that v_s3 adds through θ̂̇ = Γτ, τ ∋ φ_α z_u (math page §6)
    g_adapt = ca.fabs(ca.dot(phi_d, ca.DM(gamma) * phi_alpha))
    v_a = dta - ca.dot(phi_ud, th) - at(model.fu0, x, u)
    v = v_a + v_s1 + v_s2 + v_s3
    if c.u_limit is not None:
        v = ca.fmin(ca.fmax(v, -c.u_limit), c.u_limit)
    from dcarc_gen.design.linear import zoh

    Ad, Bd = zoh(lin.A_c, lin.B_c, T)
    xc_next = ca.mtimes(ca.DM(Ad), xc) + ca.DM(Bd) * (x[0] - yd[0]) if nc else ca.SX(0, 1)

    names_in = ["t", "x", "xc", "theta_hat", "yd"]
    out = {"u": v, "theta_next": theta_next, "xc_next": xc_next, "tau": tau, "xi": xi,
           "x_xi": x_xi, "z_u": z_u, "alpha": alpha, "alpha_a": alpha_a, "alpha_s": alpha_s,
           "alpha_s2": alpha_s2, "k_s1": k_s1, "k_su": k_su, "k_su_required": k_req,
           "h_u": h_u, "gain_total_u": k_su + g_rob + g_adapt, "dalpha_dxi": da_dxi,
           "dalpha_dxxi": da_dxxi, "dalpha_dt": da_dt, "v_a": v_a, "v_s1": v_s1, "v_s2": v_s2,
           "v_s3": v_s3, "phi_alpha": phi_alpha, "phi_d": phi_d, "phi_ud": phi_ud}
    control = ca.Function("control", [t, xf, xc, th, yd], list(out.values()), names_in,
                          list(out))
    alpha_f = ca.Function("alpha", [t, x, xc, th, yd[:n + 1]], [alpha],
                          ["t", "x", "xc", "theta_hat", "yd"], ["alpha"])
    x0 = ca.SX.sym("x0", n + 1)
    yd0 = ca.SX.sym("yd0", n + 2)
    xc0 = funcs["xc0"](x0[:n], yd0[:n + 1])
    xc0_f = ca.Function("xc0", [x0, yd0], [xc0], ["x0", "yd0"], ["xc0"])
    nodes = {"v (control law)": int(control.n_instructions()),
             "alpha": int(alpha_f.n_instructions()),
             "normal-form law": int(funcs["control"].n_instructions())}
    lam_parts = [2 * (c.k_xi - d_xi), 2 * g_u]
    if m:
        lam_parts.append((lin.lambda_min_Q - lin.k0 - 2 * d2) / lin.lambda_max_P)
    info = BacksteppingInfo(epsilon_u=eps_u, g_u=g_u, d2=d2, d_xi=d_xi,
                            lambda_V=float(min(lam_parts)), epsilon_V=c.epsilon + eps_u,
                            delta_phi_u_auto=dphiu_auto, nodes=nodes)
    gains = {"k_su": k_su, "k_req": k_req, "h_u": h_u, "total": k_su + g_rob + g_adapt}
    return {"control": control, "alpha": alpha_f, "xc0": xc0_f}, info, gains, \
        (t, xf, xc, th, yd)


def _k_su_required(spec, model, lin, delta_x_sx, delta_xi_sx, da_dxi, k_s1, g_robust,
                   g_u, d2, d_xi, x, u, t):
    """The right-hand side of [55] as an SX expression of the measured state, and the
    auto bounds δ_φu of [44] it used (None when they were given)."""
    smap = source_map(spec)
    b = spec.controller.backstepping
    n, nc, m = spec.n, lin.n_c, lin.m
    auto = None
    if b.delta_phi_u == "auto":
        try:
            auto = auto_delta_phi_u(model, spec)
        except ValueError as exc:
            raise smap.error(("controller", "backstepping", "delta_phi_u"), str(exc)) from None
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
    # current state), the slope of α_s2 and, with measured f_0, its Lipschitz bound
    Ce = lin.C_e
    a0 = np.zeros(m + 1)
    if nc:
        a0[:nc] -= (lin.C_c @ lin.A_c).ravel()
        a0 -= (lin.C_c @ lin.B_c).item() * Ce[0]
    if n >= 2:
        a0 -= lin.l @ Ce[1:n]
    if m:
        a0[:m] -= (lin.B_xi.T @ lin.P_xi).ravel()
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


def _f0_lipschitz(model, spec) -> float:
    import sympy as sp

    box = interval_box(model, spec, theta=False)
    sq = 0.0
    for xs in model.sym_x:
        g = sp.diff(model.sym_f0, xs)
        if g != 0:
            sq += sup_abs(g, box).upper ** 2
    return math.sqrt(sq)


def check_smooth(spec, model) -> None:
    """α_s is differentiated, so it must be C¹: no abs/sign/min/max in what enters it."""
    from dcarc_gen.spec.expressions import NONSMOOTH

    smap = source_map(spec)
    where = {"dynamics": ("plant", "dynamics"), "known": ("plant", "known"),
             "delta": ("plant", "delta")}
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


def gain_report(spec, model, lin, design_funcs, gains, syms, theta0) -> dict:
    """k_su, h_u and the total gain on z_u over the domain, and the sampled-loop check."""
    t, xf, xc, th, yd = syms
    nc = lin.n_c
    ref = ca.substitute(ca.vertcat(*model.yd), model.t, t)
    fixed = lambda e: ca.substitute(ca.substitute(ca.substitute(  # noqa: E731
        e, yd, ref), xc, ca.DM.zeros(nc)), th, ca.DM(theta0))
    exprs = [fixed(gains[k]) for k in ("k_su", "k_req", "h_u", "total")]
    f = ca.Function("gu", [t, xf], exprs)
    tt, XX = _grid_with_u(spec, model)
    vals = [np.array(v, dtype=float).ravel() for v in f.map(tt.size)(ca.DM(tt).T, ca.DM(XX))]
    rng = lambda v: (float(np.min(v)), float(np.max(v)))  # noqa: E731
    T = spec.controller.sample_time
    rho = sampled_rho(spec, model, lin, design_funcs["control"], theta0)
    return {"k_su": rng(vals[0]), "k_su_required": rng(vals[1]), "h_u": rng(vals[2]),
            "gain_total": rng(vals[3]), "gain_T": float(np.max(vals[3])) * T, "rho_max": rho,
            "samples": int(tt.size)}


def _grid_with_u(spec, model):
    states = list(model.state_names) + [spec.plant.input]
    per = int(min(25, max(3, round(4096 ** (1.0 / len(states))))))
    axes = [np.linspace(*spec.domain[s], per) for s in states]
    mesh = np.meshgrid(*axes, indexing="ij")
    X = np.vstack([g.ravel() for g in mesh])
    t0, t1 = spec.time_window()
    Ts = np.linspace(t0, t1, 16)
    return np.repeat(Ts, X.shape[1]), np.tile(X, (1, Ts.size))


def sampled_rho(spec, model, lin, control, theta0, points: int = 9) -> float:
    """Largest spectral radius of the frozen-time linearised loop sampled at T.

    At times t_j along the window: x = x_d(t_j), u = u_d, x_c = 0, θ̂ = θ̂(0); the
    plant (with u as a state) and the law v are linearised there (CasADi Jacobians),
    the plant is discretised with zero-order hold on v, x_c by its exact ZOH.
    """
    import scipy.linalg as sla

    from dcarc_gen.design.linear import zoh

    n, nc = spec.n, lin.n_c
    T = spec.controller.sample_time
    t = control.sx_in(0)
    xf = control.sx_in(1)
    xcs = control.sx_in(2)
    out = control.call([t, xf, xcs, control.sx_in(3), control.sx_in(4)])
    v = out[control.name_out().index("u")]
    jac = ca.Function("jv", control.sx_in(), [ca.jacobian(v, xf), ca.jacobian(v, xcs)])
    f_last = model.f0 + ca.dot(model.phi, ca.DM(theta0))
    f_u = model.fu0 + ca.dot(model.phi_u, ca.DM(theta0))
    xu = ca.vertcat(model.x, model.u)
    plant_jac = ca.Function("jp", [model.t, xu], [ca.jacobian(f_last, xu), ca.jacobian(f_u, xu)])
    t0, t1 = spec.time_window()
    yd_f = ca.Function("yd", [model.t], [ca.vertcat(*model.yd)])
    Ad, Bd = zoh(lin.A_c, lin.B_c, T)
    worst = 0.0
    for tj in np.linspace(t0, t1, points):
        ydv = np.array(yd_f(tj), dtype=float).ravel()
        x0 = ydv[:n]
        # u_d = α_a(θ̂(0), t): evaluate the law's α at x_e = 0
        ud = float(_alpha_at(control, tj, x0, nc, theta0, ydv))
        xfull = np.concatenate([x0, [ud]])
        Kx, Kc = (np.array(m_, dtype=float) for m_ in jac(tj, xfull, np.zeros(nc), theta0, ydv))
        Jl, Ju = (np.array(m_, dtype=float) for m_ in plant_jac(tj, xfull))
        N = n + 1
        A = np.zeros((N, N))
        for i in range(n - 1):
            A[i, i + 1] = 1.0
        A[n - 1] = Jl.ravel()
        A[n - 1, n] += 1.0
        A[n] = Ju.ravel()
        M = np.zeros((N + 1, N + 1))
        M[:N, :N] = A
        M[n, N] = 1.0
        E = sla.expm(M * T)
        Phi, Gam = E[:N, :N], E[:N, N:]
        C = np.zeros((N + nc, N + nc))
        C[:N, :N] = Phi + Gam @ Kx.reshape(1, -1)
        if nc:
            C[:N, N:] = Gam @ Kc.reshape(1, -1)
            C[N:, 0] = Bd.ravel()
            C[N:, N:] = Ad
        worst = max(worst, float(np.max(np.abs(np.linalg.eigvals(C)))))
    return worst


def _alpha_at(control, t, x, nc, theta, yd):
    names = control.name_out()
    xf = np.concatenate([x, [0.0]])
    out = control(t, xf, np.zeros(nc), theta, yd)
    return float(out[names.index("alpha")])


def check_input_domain(spec, model, funcs, theta_min, theta_max) -> None:
    """u_d = α_a(θ̂, t) must stay in the input's domain for every θ̂ in Ω_θ ([44] relies on it)."""
    from dcarc_gen.design.sampled_check import feedforward_range

    smap = source_map(spec)
    ud_lo, ud_hi = feedforward_range(spec, model, theta_min, theta_max)
    lo, hi = spec.domain[spec.plant.input]
    if ud_lo < lo or ud_hi > hi:
        raise smap.error(("domain", spec.plant.input), f"the desired input u_d = α_a(θ̂, t) "
                         f"ranges over [{ud_lo:.4g}, {ud_hi:.4g}] for θ̂ in Ω_θ, outside the "
                         f"domain [{lo:g}, {hi:g}]; widen the input's domain")


def certify(spec, bs) -> tuple[bool, list]:
    r = bs.report
    if spec.controller.backstepping.k_su == "auto":
        return True, ["k_su = the right-hand side of [55]: Theorem 4 holds by construction."]
    k = float(spec.controller.backstepping.k_su)
    need = r["k_su_required"][1]
    if k >= need:
        return True, [f"k_su = {k:g} ≥ max required {need:.6g} over the domain grid: [55] "
                      "holds."]
    return False, [f"k_su = {k:g} is below the {need:.6g} that [55] requires over the domain "
                   f"(range {r['k_su_required'][0]:.4g} .. {need:.4g}): Theorem 4 is NOT "
                   "certified."]


def warnings_for(spec, lin, bs) -> list:
    from dcarc_gen.design.sampled_check import decay_rate, slowest_rate

    lim = spec.controller.limits
    T = spec.controller.sample_time
    r = bs.report
    out = []
    if r["gain_T"] > lim.warn_gain_T:
        out.append(f"total gain on z_u × T = {r['gain_T']:.3g} exceeds {lim.warn_gain_T:g}")
    slow = slowest_rate(spec, lin)
    if r["rho_max"] < 1 and decay_rate(r["rho_max"], T) < 0.25 * slow:
        out.append(f"the linearised sampled loop is close to instability (spectral radius "
                   f"{r['rho_max']:.6f}: decay {decay_rate(r['rho_max'], T):.3g}/s against "
                   f"the designed {slow:.3g}/s)")
    return out


def refuse_if_unbearable(spec, bs):
    r = bs.report
    lim = spec.controller.limits
    problem = None
    if r["gain_T"] > lim.max_gain_T:
        problem = (f"the total gain on z_u reaches {r['gain_total'][1]:.4g} (k_su up to "
                   f"{r['k_su'][1]:.4g}, [55] asks for {r['k_su_required'][0]:.4g} .. "
                   f"{r['k_su_required'][1]:.4g}); × T = {r['gain_T']:.3g} > "
                   f"{lim.max_gain_T:g}")
    elif r["rho_max"] >= 1:
        problem = (f"the linearised loop sampled at T is unstable (spectral radius "
                   f"{r['rho_max']:.4f})")
    if problem:
        if not lim.enforce:
            return f"NOT BEARABLE (limits.enforce is false): {problem}"
        auto = spec.controller.backstepping.k_su == "auto"
        path = ("controller", "backstepping", "k_su") if not auto else \
            ("controller", "sample_time")
        hint = ("give an explicit k_su that the sampled loop bears (Theorem 4 is then not "
                "certified), a shorter sample time, or a smaller domain" if auto else
                "lower k_su or shorten the sample time")
        raise source_map(spec).error(path, f"{problem}: the loop sampled at T = "
                                     f"{spec.controller.sample_time:g} s cannot work; {hint}")
