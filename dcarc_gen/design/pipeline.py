"""The DCARC design (math page §1–§3): from a spec to a typed :class:`Design`.

Steps, with the paper's equation numbers:

1. sliding dynamics G_ξ [26]: L_ξ and C_c from the requested poles, the
   compensator realisation, A_ξ, B_ξ, C_ξ [29], C_e [31], P_ξ [30];
2. δ_φ [23] (auto or explicit) and δ_x, δ_ξ [32];
3. the control law [33] (``dcarc``), §1 [6]/[8] (``arc``) or Γ = 0 (``drc``)
   as CasADi SX: α_a, α_s1, α_s2 [36]/[15], u, τ, k_s1 [34], h [14];
4. Theorem 3 [38]: λ_V and the final bound ε/λ_V;
5. the sampled-data check (:mod:`dcarc_gen.sampled`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from dcarc_gen.design import backstepping
from dcarc_gen.design import sampled_check as sampled
from dcarc_gen.design import linear as sliding
from dcarc_gen.design.bounds import auto_delta_phi, transformed
from dcarc_gen.spec.expressions import ExpressionError, parse_expression, to_casadi
from dcarc_gen.design.model import SymbolicModel, build_model
from dcarc_gen.design.robust import KAPPA, regressor_bound, robust_term  # noqa: F401  (KAPPA re-exported)
from dcarc_gen.spec.schema import Compensator, Spec, source_map



@dataclass
class Design:
    """Everything the code generator and the verifier need (plain numbers + SX).

    Matrices are numpy arrays; ``functions["control"]`` is a CasADi Function
    ``(t, x, xc, theta_hat, yd) -> (u, tau, theta_next, xc_next, xi, ...)``.
    """

    spec: Spec
    model: SymbolicModel
    lin: sliding.SlidingDesign
    law: str
    n: int
    n_c: int
    n_p: int
    theta_min: np.ndarray
    theta_max: np.ndarray
    theta0: np.ndarray
    gamma: np.ndarray
    k_xi: float
    epsilon: float
    sample_time: float
    requested_poles: np.ndarray
    delta_phi_auto: list | None
    delta_phi_const: np.ndarray | None
    realisation: str
    Ad: np.ndarray
    Bd: np.ndarray
    lambda_V: float
    final_bound: float
    e1_final_bound: float
    functions: dict
    gains: "sampled.GainReport"
    certified: bool
    certificate: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    epsilon_V: float = 0.0
    backstepping: "object | None" = None

    @property
    def nx(self) -> int:
        """Measured inputs of the controller: x (and u with input dynamics)."""
        return self.n + (1 if self.backstepping is not None else 0)

    @property
    def nyd(self) -> int:
        """Reference derivatives the controller needs: y_d .. y_d^(n) (^(n+1))."""
        return self.n + 1 + (1 if self.backstepping is not None else 0)

    @property
    def name(self) -> str:
        return self.spec.name

    def control(self, t, x, xc, theta_hat, yd) -> dict:
        """Evaluate the control law numerically (dict of numpy arrays)."""
        f = self.functions["control"]
        out = f(t, x, xc, theta_hat, yd)
        return {k: np.array(v, dtype=float).ravel() for k, v in zip(f.name_out(), out)}

    def xc0(self, x0, yd0) -> np.ndarray:
        """Initial compensator state of [27] (minimum norm, ξ(0) = 0)."""
        return np.array(self.functions["xc0"](x0, yd0), dtype=float).ravel()


# ----------------------------------------------------------------- parsing

def parse_pole(value):
    """One spec pole entry -> list of complex poles (a complex one brings its conjugate)."""
    if isinstance(value, list):
        if len(value) != 2:
            raise ValueError(f"a pole as a list must be [re, im], got {value!r}")
        z = complex(float(value[0]), float(value[1]))
    elif isinstance(value, str):
        txt = value.replace(" ", "").replace("i", "j")
        if "±" in txt or "+-" in txt:
            txt = txt.replace("+-", "±")
            re_s, im_s = txt.split("±", 1)
            try:
                z = complex(float(re_s or 0), float(im_s.rstrip("j") or 1))
            except ValueError:
                raise ValueError(f"cannot read the pole {value!r}; write e.g. '-20±10j'") \
                    from None
        else:
            try:
                z = complex(txt)
            except ValueError:
                raise ValueError(f"cannot read the pole {value!r}; write e.g. -40, "
                                 "'-20+10j' or [-20, 10]") from None
    else:
        z = complex(float(value), 0.0)
    if not (math.isfinite(z.real) and math.isfinite(z.imag)):
        raise ValueError(f"pole {value!r} is not finite")
    if z.imag == 0:
        return [complex(z.real, 0.0)]
    return [complex(z.real, abs(z.imag)), complex(z.real, -abs(z.imag))]


def _matrix(smap, path, value, shape, what):
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise smap.error(path, f"{what} must be a number or a list of numbers") from None
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    if shape[1] == 1 and arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    if shape[0] == 1 and arr.ndim == 1 and shape[1] != 1:
        arr = arr.reshape(1, -1)
    if arr.ndim == 1 and shape == (1, 1) and arr.size == 1:
        arr = arr.reshape(1, 1)
    want_rows = shape[0] if shape[0] is not None else arr.shape[0]
    want_cols = shape[1] if shape[1] is not None else (arr.shape[1] if arr.ndim == 2 else 1)
    if arr.ndim != 2 or arr.shape != (want_rows, want_cols):
        raise smap.error(path, f"{what} must be {want_rows}×{want_cols}, got shape "
                         f"{'×'.join(map(str, arr.shape))}")
    if not np.all(np.isfinite(arr)):
        raise smap.error(path, f"{what} has a non-finite entry")
    return arr


def _compensator(spec: Spec):
    """(A_c, B_c, C_c or None, realisation) from the spec's compensator field."""
    smap = source_map(spec)
    comp = spec.controller.compensator
    path = ("controller", "compensator")
    if comp == "none":
        return np.zeros((0, 0)), np.zeros((0, 1)), None, "as_given"
    if comp == "integral":
        comp = Compensator(type="integral")
    if comp.type == "integral":
        for key in ("A_c", "B_c", "C_c"):
            if getattr(comp, key) is not None:
                raise smap.error(path + (key,), "an integral compensator has A_c = 0, "
                                 f"B_c = 1; do not give {key} (use type: explicit)")
        C = None if comp.k_I is None else np.array([[comp.k_I]])
        realisation = comp.realisation if "realisation" in comp.model_fields_set else "auto"
        return np.zeros((1, 1)), np.ones((1, 1)), C, realisation
    if comp.k_I is not None:
        raise smap.error(path + ("k_I",), "k_I belongs to type: integral")
    if comp.A_c is None or comp.B_c is None:
        raise smap.error(path, "an explicit compensator needs A_c and B_c")
    A = _matrix(smap, path + ("A_c",), comp.A_c, (None, None), "A_c")
    nc = A.shape[0]
    if A.shape != (nc, nc):
        raise smap.error(path + ("A_c",), f"A_c must be square, got {A.shape[0]}×{A.shape[1]}")
    if nc > 4:
        raise smap.error(path + ("A_c",), f"at most 4 compensator states, got {nc}")
    B = _matrix(smap, path + ("B_c",), comp.B_c, (nc, 1), "B_c")
    C = None if comp.C_c is None else _matrix(smap, path + ("C_c",), comp.C_c, (1, nc), "C_c")
    if sliding.ctrb_rank(A, B) < nc:
        raise smap.error(path, "(A_c, B_c) is not controllable; [24] needs a controllable "
                         "and observable compensator")
    default = "as_given" if C is not None else "auto"
    realisation = comp.realisation if "realisation" in comp.model_fields_set else default
    return A, B, C, realisation


def _gains_K(spec: Spec, n: int, A_c, B_c, C_c):
    """K = [C_c, l] from the poles or the explicit l (with the checks of [26])."""
    smap = source_map(spec)
    c = spec.controller
    nc = A_c.shape[0]
    m = nc + n - 1
    if c.poles is not None and c.l is not None:
        raise smap.error(("controller", "l"), "give either poles or l, not both")
    if c.poles is not None:
        if C_c is not None:
            raise smap.error(("controller", "compensator"), "C_c (or k_I) is computed from "
                             "the poles; remove it, or give l instead of poles")
        poles = []
        for i, entry in enumerate(c.poles):
            try:
                poles += parse_pole(entry)
            except ValueError as exc:
                raise smap.error(("controller", "poles", i), str(exc)) from None
        if len(poles) != m:
            raise smap.error(("controller", "poles"), f"G_ξ has n − 1 + n_c = {m} poles "
                             f"(n = {n}, n_c = {nc}) but {len(poles)} are given "
                             "(a complex pole brings its conjugate)")
        for i, z in enumerate(poles):
            if not z.real < 0:
                shown = f"{z.real:g}" if z.imag == 0 else f"{z:g}"
                raise smap.error(("controller", "poles"), f"pole {shown} is not in the open "
                                 "left half-plane: G_ξ must be stable (A_ξ Hurwitz)")
        if m == 0:
            return np.zeros(0), np.zeros(0, dtype=complex)
        try:
            K = sliding.place(n, A_c, B_c, poles)
        except sliding.SlidingError as exc:
            raise smap.error(("controller", exc.field), str(exc)) from None
        return K, np.array(poles)
    if c.l is None and m > 0:
        raise smap.error(("controller",), f"give the poles of G_ξ ({m} of them) or the "
                         "sliding gains l")
    l = np.array(c.l or [], dtype=float)
    if l.size != n - 1:
        raise smap.error(("controller", "l"), f"expected n − 1 = {n - 1} gains l_1..l_{n-1}, "
                         f"got {l.size}")
    if nc and C_c is None:
        raise smap.error(("controller", "compensator"), "with explicit l the compensator "
                         "needs C_c (or k_I for type integral)")
    K = np.concatenate([np.ravel(C_c) if nc else np.zeros(0), l])
    return K, np.zeros(0, dtype=complex)


def _q_matrix(spec: Spec, m: int):
    smap = source_map(spec)
    q = spec.controller.Q_xi
    path = ("controller", "Q_xi")
    if isinstance(q, str):
        return None
    arr = np.array(q, dtype=float)
    if arr.ndim == 0:
        Q = float(arr) * np.eye(m)
    elif arr.ndim == 1:
        if arr.size != m:
            raise smap.error(path, f"a diagonal Q_ξ needs {m} entries (dimension of x_ξ), "
                             f"got {arr.size}")
        Q = np.diag(arr)
    else:
        if arr.shape != (m, m):
            raise smap.error(path, f"Q_ξ must be {m}×{m} (dimension of x_ξ = n_c + n − 1), "
                             f"got {arr.shape[0]}×{arr.shape[1]}")
        Q = arr
    if m and (not np.allclose(Q, Q.T, rtol=0, atol=1e-12 * max(1, np.abs(Q).max()))
              or np.linalg.eigvalsh(0.5 * (Q + Q.T)).min() <= 0):
        raise smap.error(path, "Q_ξ must be symmetric positive definite (its smallest "
                         f"eigenvalue is {np.linalg.eigvalsh(0.5 * (Q + Q.T)).min():.3g})")
    return 0.5 * (Q + Q.T)


# ------------------------------------------------------------------ design

def design(spec: Spec) -> Design:
    """Compute the DCARC (or ARC/DRC) design of a spec.

    Parameters
    ----------
    spec : Spec
        A validated spec (:func:`dcarc_gen.spec.load_spec`).

    Returns
    -------
    Design

    Raises
    ------
    SpecError
        For any inconsistency, with the field path and line.
    """
    smap = source_map(spec)
    c = spec.controller
    n = spec.n
    model = build_model(spec)
    law = c.law
    warnings: list = []

    # -- 1. linear part ---------------------------------------------------
    A_c, B_c, C_given, realisation = _compensator(spec)
    nc = A_c.shape[0]
    m = nc + n - 1
    K, req_poles = _gains_K(spec, n, A_c, B_c, C_given)
    C_c, l = K[:nc].reshape(1, nc), K[nc:]
    if nc and not sliding.is_observable(A_c, C_c):
        raise smap.error(("controller", "compensator"), "(A_c, C_c) is not observable (a "
                         "requested pole cancels a compensator pole?); [24] needs a "
                         "controllable and observable compensator")
    scaling = np.ones(nc)
    if nc and realisation == "auto":
        scaling = sliding.best_scaling(n, A_c, B_c, C_c, l)
        A_c, B_c, C_c = sliding.rescale(A_c, B_c, C_c, scaling)
    K_norm = float(np.linalg.norm(np.concatenate([C_c.ravel(), l])))

    # -- 2. δ_φ and [32] --------------------------------------------------
    xt_names = set(model.state_names) | {"t"}
    delta_phi_auto = None
    delta_phi_const = None
    if law == "arc":
        delta_phi_sx = [ca.SX(0)] * n
        delta_phi_const = np.zeros(n)
    elif c.delta_phi == "auto":
        try:
            delta_phi_auto = auto_delta_phi(model, spec, c.known_term == "desired")
        except ValueError as exc:
            raise smap.error(("controller", "delta_phi"), str(exc)) from None
        delta_phi_const = np.array([b.upper for b in delta_phi_auto])
        delta_phi_sx = [ca.SX(v) for v in delta_phi_const]
    else:
        delta_phi_sx = []
        cas = {"t": model.t, **{s: model.x[i] for i, s in enumerate(model.state_names)}}
        for i, txt in enumerate(c.delta_phi):
            try:
                e = parse_expression(txt, xt_names)
            except ExpressionError as exc:
                raise smap.error(("controller", "delta_phi", i), str(exc)) from None
            delta_phi_sx.append(to_casadi(e, cas))
    delta_xi_sx, delta_x_sx = transformed(delta_phi_sx, K_norm)
    if m == 0:
        delta_x_sx = ca.SX(0)

    # -- Q_ξ, k_0 -----------------------------------------------------------
    Q = _q_matrix(spec, m)
    if m == 0:
        Q, k0 = np.zeros((0, 0)), 0.0
        if c.Q_xi != "auto" or c.k0 != "auto":
            warnings.append("n = 1 without a compensator has no x_ξ: Q_xi and k0 are unused")
    else:
        if Q is None:
            Q = _auto_q(n, A_c, B_c, C_c, l, delta_x_sx, model, spec, c)
        lam_q = float(np.linalg.eigvalsh(Q).min())
        if c.k0 == "auto":
            k0 = 0.5 * lam_q
        else:
            k0 = float(c.k0)
            if not 0 < k0 < lam_q:
                raise smap.error(("controller", "k0"), f"k_0 = {k0:g} must satisfy "
                                 f"0 < k_0 < λ_min(Q_ξ) = {lam_q:.6g} [34]")
    lin = sliding.assemble(n, A_c, B_c, C_c, l, Q, k0, scaling)
    if m:
        eig = lin.poles
        if not np.all(eig.real < 0):
            raise smap.error(("controller", "l" if c.l is not None else "poles"),
                             "A_ξ is not Hurwitz (eigenvalues "
                             f"{', '.join(f'{z:.4g}' for z in eig)}): G_ξ is unstable")

    # -- 3. the control law as SX -----------------------------------------
    funcs, parts = _control_law(spec, model, lin, law, delta_phi_sx, delta_xi_sx,
                                delta_x_sx)

    # -- 3b. backstepping with input dynamics (§5) ---------------------------
    bs = None
    theta0_vec = np.array([p.theta0 for p in spec.plant.parameters.values()])
    if spec.has_input_dynamics:
        backstepping.check_smooth(spec, model)
        bs_funcs, bs, bs_gains, bs_syms = backstepping.build(spec, model, lin, funcs,
                                                            delta_x_sx, delta_xi_sx)
        funcs = {"normal_control": funcs["control"], "reference": funcs["reference"],
                 **bs_funcs}

    # -- 4. Theorem 3 (Theorem 4 [56] with input dynamics) ---------------------
    lam_V = min(lin.lambda_V_x, 2.0 * c.k_xi) if bs is None else bs.lambda_V
    eps_V = c.epsilon if bs is None else bs.epsilon_V
    if not lam_V > 0:
        raise smap.error(("controller", "backstepping"), f"λ_V of Theorem 4 is {lam_V:.4g} ≤ 0")
    final_bound = eps_V / lam_V
    W = np.zeros((m + 1, m + 1))
    W[:m, :m] = lin.P_xi
    W[m, m] = 1.0
    row = lin.C_e[0]
    e1_final = math.sqrt(2.0 * final_bound * float(row @ np.linalg.solve(W, row)))

    theta_min = np.array([p.min for p in spec.plant.parameters.values()])
    theta_max = np.array([p.max for p in spec.plant.parameters.values()])
    theta0 = theta0_vec
    gamma = np.zeros(model.p) if law == "drc" else np.array(spec.gamma_vector())
    Ad, Bd = sliding.zoh(lin.A_c, lin.B_c, c.sample_time)

    # -- 5. domain checks, gain ranges, sampled data -------------------------
    sampled.check_reference_in_domain(spec, model)
    report = sampled.gain_report(spec, model, lin, parts, funcs)
    certified, certificate = sampled.certify(spec, law, report, delta_phi_auto)
    warnings += sampled.warnings_for(spec, lin, report, req_poles)
    if bs is None:
        unbearable = sampled.refuse_if_unbearable(spec, report)
    else:
        backstepping.check_input_domain(spec, model, funcs, theta_min, theta_max)
        bs.report = backstepping.gain_report(spec, model, lin, funcs, bs_gains, bs_syms,
                                             theta0_vec)
        ok_bs, lines_bs = backstepping.certify(spec, bs)
        certified = certified and ok_bs
        certificate += lines_bs
        warnings += backstepping.warnings_for(spec, lin, bs)
        unbearable = backstepping.refuse_if_unbearable(spec, bs)
    if unbearable:
        warnings.append(unbearable)
        certified = False
    if c.u_limit is not None:
        need = sampled.feedforward_range(spec, model, theta_min, theta_max)
        peak = max(abs(need[0]), abs(need[1]))
        certificate.append(f"output saturated at ±{c.u_limit:g}: the guarantees assume the "
                           "limit is never reached")
        if peak > c.u_limit:
            warnings.append(f"u_limit = {c.u_limit:g} is below the feed-forward the reference "
                            f"needs (|α_a| up to {peak:.4g} for θ̂ in Ω_θ): the limit will be "
                            "reached and the guarantee does not apply")

    return Design(
        spec=spec, model=model, lin=lin, law=law, n=n, n_c=nc, n_p=model.p,
        theta_min=theta_min, theta_max=theta_max, theta0=theta0, gamma=gamma,
        k_xi=float(c.k_xi), epsilon=float(c.epsilon), sample_time=float(c.sample_time),
        requested_poles=req_poles, delta_phi_auto=delta_phi_auto,
        delta_phi_const=delta_phi_const, realisation=realisation, Ad=Ad, Bd=Bd,
        lambda_V=lam_V, final_bound=final_bound, e1_final_bound=e1_final, functions=funcs,
        gains=report, certified=certified, certificate=certificate, warnings=warnings,
        epsilon_V=eps_V, backstepping=bs)


def _auto_q(n, A_c, B_c, C_c, l, delta_x_sx, model, spec, c):
    """Q_ξ = q·I with q minimising δ_x²/(2k_0) + ‖B_ξᵀP_ξ‖ (k_0 = q/2).

    Both terms are gains the controller applies; P_ξ scales with q, so the sum
    δ_x²/q + q‖B_ξᵀP_1‖ is smallest at q = δ_x/√‖B_ξᵀP_1‖. With δ_x = 0 the
    cross gain is set equal to k_ξ. λ_V does not depend on q.
    """
    m = A_c.shape[0] + n - 1
    base = sliding.assemble(n, A_c, B_c, C_c, l, np.eye(m), 0.5)
    cross = float(np.linalg.norm(base.B_xi.T @ base.P_xi))
    dx = sampled.max_over_domain(delta_x_sx, model, spec)
    if c.k0 != "auto":
        floor = 2.0 * float(c.k0)
    else:
        floor = 0.0
    q = dx / math.sqrt(cross) if dx > 0 else c.k_xi / cross
    return max(q, floor * 1.0000001) * np.eye(m)


def _control_law(spec, model, lin, law, delta_phi_sx, delta_xi_sx, delta_x_sx):
    """CasADi functions of the control law [33] (or §1 for arc)."""
    c = spec.controller
    n, nc, p = spec.n, lin.n_c, model.p
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", n)
    xc = ca.SX.sym("xc", nc)
    th = ca.SX.sym("theta_hat", p)
    yd = ca.SX.sym("yd", n + 1)
    xd = yd[:n]
    e = x - xd
    e1 = e[0]

    def at(expr, xv):
        return ca.substitute(ca.substitute(expr, model.x, xv), model.t, t)

    phi_x = at(model.phi, x)
    phi_d_expr = ca.densify(at(model.phi, xd))
    pd = ca.SX.sym("phi_d", p)
    phi_d = pd
    phi_r = phi_x if law == "arc" else phi_d
    f0_term = at(model.f0, xd) if (c.known_term == "desired" and law != "arc") else \
        at(model.f0, x)
    delta = at(model.delta, x)
    Cc = ca.DM(lin.C_c)
    xi = ca.dot(ca.DM(lin.L_xi), e) + (ca.mtimes(Cc, xc) if nc else 0)
    x_xi = ca.vertcat(xc, e[: n - 1]) if n > 1 else xc
    theta_M = np.array([q.max - q.min for q in spec.plant.parameters.values()])

    k_req = c.k_xi + delta_xi_sx + (delta_x_sx ** 2 / (2 * lin.k0) if lin.m else 0)
    k_req = at(k_req, x)
    k_s1 = k_req if c.k_s1 == "auto" else ca.SX(float(c.k_s1))
    eta = c.h_smoothing if c.h_smoothing is not None else (
        1e-3 if spec.has_input_dynamics else 0.0)
    h = regressor_bound(theta_M, phi_r, eta) + delta  # h of [14]/[36]

    alpha_a = yd[n] - ca.dot(phi_r, th) - f0_term
    alpha_s1 = -k_s1 * xi
    if nc:
        alpha_s1 -= ca.mtimes(Cc, ca.mtimes(ca.DM(lin.A_c), xc) + ca.DM(lin.B_c) * e1)
    if n >= 2:
        alpha_s1 -= ca.dot(ca.DM(lin.l), e[1:n])
    if lin.m:
        alpha_s1 -= ca.mtimes(ca.DM(lin.B_xi.T @ lin.P_xi), x_xi)
    alpha_s2, g_robust = robust_term(h, xi, c.epsilon, c.robust_term)
    u = alpha_a + alpha_s1 + alpha_s2
    if c.u_limit is not None:  # output saturation; the adaptation still uses ξ
        u = ca.fmin(ca.fmax(u, -c.u_limit), c.u_limit)
    tau = phi_r * xi
    gamma = np.zeros(p) if law == "drc" else np.array(spec.gamma_vector())
    lo = ca.DM([q.min for q in spec.plant.parameters.values()])
    hi = ca.DM([q.max for q in spec.plant.parameters.values()])
    theta_next = ca.fmin(ca.fmax(th + c.sample_time * ca.DM(gamma) * tau, lo), hi)
    Ad, Bd = sliding.zoh(lin.A_c, lin.B_c, c.sample_time)
    xc_next = ca.mtimes(ca.DM(Ad), xc) + ca.DM(Bd) * e1 if nc else ca.SX(0, 1)

    names_in = ["t", "x", "xc", "theta_hat", "yd"]
    out = {"u": u, "tau": tau, "theta_next": theta_next, "xc_next": xc_next, "xi": xi,
           "x_xi": x_xi, "alpha_a": alpha_a, "alpha_s1": alpha_s1, "alpha_s2": alpha_s2,
           "k_s1": k_s1, "k_s1_required": k_req, "h": h, "gain_total": k_s1 + g_robust,
           "phi_d": phi_d, "phi_x": phi_x}
    # everything above uses the symbol pd for φ_d; the on-line law substitutes
    # φ_d = φ(x_d, t), the table law (Remark 2) takes φ_d as an input
    online = [ca.substitute(v, pd, phi_d_expr) for v in out.values()]
    control = ca.Function("control", [t, x, xc, th, yd], online, names_in, list(out))
    table_outs = ["u", "theta_next", "xc_next"]
    control_tab = ca.Function("control_tab", [t, x, xc, th, yd, pd],
                              [out[k] for k in table_outs], names_in + ["phi_d"], table_outs)
    # [27]: x_c(0) = −C_cᵀ(C_c C_cᵀ)⁻¹ L_ξᵀ e(0) (minimum norm, ξ(0) = 0)
    x0 = ca.SX.sym("x0", n)
    yd0 = ca.SX.sym("yd0", n + 1)
    if nc:
        Ccn = lin.C_c.ravel()
        gain = -Ccn / float(Ccn @ Ccn)
        xc0 = ca.DM(gain) * ca.dot(ca.DM(lin.L_xi), x0 - yd0[:n])
    else:
        xc0 = ca.SX(0, 1)
    xc0_f = ca.Function("xc0", [x0, yd0], [xc0], ["x0", "yd0"], ["xc0"])
    ref = ca.Function("reference", [model.t], [ca.vertcat(*model.yd)], ["t"], ["yd"])
    parts = {"k_s1": k_s1, "k_req": k_req, "h": h, "g_robust": g_robust, "t": t, "x": x,
             "yd": yd, "delta_x": at(delta_x_sx, x), "delta_xi": at(delta_xi_sx, x)}
    parts = {k: ca.substitute(v, pd, phi_d_expr) if isinstance(v, ca.SX) else v
             for k, v in parts.items()}
    return {"control": control, "control_tab": control_tab, "xc0": xc0_f,
            "reference": ref}, parts
