"""Symbolic model: the spec's expressions as CasADi SX objects.

Builds the plant [22] ``ẋ_n = f_0(x,t) + φ(x,t)ᵀθ + Δ(x,t) + u``: from one
dynamics expression f(x, θ, t) it extracts the regressor φ = ∂f/∂θ, proves
linearity in θ (a syntactic degree bound, else every ∂²f/∂θ_i∂θ_j simplifies to
0 in sympy, imported only then) and keeps the θ-free remainder f_0 = f(x, 0, t).
It also differentiates the reference y_d(t) symbolically as often as the design
needs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeAlias, cast

import casadi as ca

from dcarc_gen.design.types import FloatArray, SpecPath
from dcarc_gen.spec.envelope import axis_names
from dcarc_gen.spec.expressions import (
    NONSMOOTH,
    Expr,
    ExpressionError,
    parse_expression,
    to_casadi,
)
from dcarc_gen.spec.schema import InputDynamics, Spec, source_map

if TYPE_CHECKING:
    import sympy as sp

    from dcarc_gen.errors import SpecError
    from dcarc_gen.spec.yaml_source import SourceMap

Sample: TypeAlias = tuple[float, FloatArray, FloatArray]
"""One point (t, x, θ) of :func:`_sample_points`."""


@dataclass
class SymbolicModel:
    """The plant and reference as symbolic expressions.

    Attributes
    ----------
    n, p : int
        Order and number of parameters.
    t, x, theta : casadi.SX
        Symbols: time, state (n×1), parameters (p×1).
    phi, f0, delta : casadi.SX
        Regressor φ(x,t) (p×1), known term f_0(x,t), bound δ(x,t).
    yd : list of casadi.SX
        y_d, y_d', …, y_d^(n_derivs) as expressions of t, or, for an envelope
        reference, free symbols ranging over the envelope (``envelope``).
    exprs : dict
        The checked spec expressions by role (for the report and the checks).
    """

    n: int
    p: int
    state_names: list[str]
    param_names: list[str]
    t: ca.SX
    x: ca.SX
    theta: ca.SX
    phi: ca.SX
    f0: ca.SX
    delta: ca.SX
    yd: list[ca.SX]
    exprs: dict[str, Expr] = field(default_factory=dict)
    u: ca.SX | None = None          # the input as a state (input dynamics only)
    phi_u: ca.SX | None = None      # φ_u(x, u, t) of [42] (p×1)
    fu0: ca.SX | None = None        # f_u0(x, u, t)
    delta_u: ca.SX | None = None    # δ_u(x, u, t) [43]
    input_name: str = "u"
    envelope: list[tuple[float, float]] | None = None  # bounds of yd[k] (theory §9)

    def envelope_symbols(self) -> list[tuple[str, ca.SX]]:
        """(axis name, symbol) of the reference derivatives of an envelope (else [])."""
        if self.envelope is None:
            return []
        return list(zip(axis_names(len(self.yd)), self.yd))

    def named_symbols(self, theta: bool = True) -> list[tuple[str, ca.SX]]:
        """(spec name, scalar symbol) of x, (θ,) t and, with input dynamics, u: what
        the interval bounds range over."""
        out = [(name, self.x[i]) for i, name in enumerate(self.state_names)]
        if theta:
            out += [(name, self.theta[j]) for j, name in enumerate(self.param_names)]
        out.append(("t", self.t))
        if self.u is not None:
            out.append((self.input_name, self.u))
        return out + self.envelope_symbols()

    def at(self, expr: ca.SX, x: ca.SX, t: ca.SX, u: ca.SX | None = None) -> ca.SX:
        """``expr`` (in the model's x, t and u) with x, t (and u) replaced."""
        out = ca.substitute(ca.substitute(expr, self.x, x), self.t, t)
        if u is not None and self.u is not None:
            out = ca.substitute(out, self.u, u)
        return out

    def uses_time(self) -> bool:
        """True when φ or f_0 depends on t explicitly."""
        return bool(ca.depends_on(ca.vertcat(self.phi, self.f0), self.t))


def _parse(spec: Spec, path: SpecPath, text: str | float, allowed: set[str],
           what: str) -> Expr:
    try:
        return parse_expression(text, allowed)
    except ExpressionError as exc:
        raise source_map(spec).error(path, str(exc)) from None


def build_model(spec: Spec, n_derivs: int | None = None) -> SymbolicModel:
    """Turn the spec's expressions into a :class:`SymbolicModel`.

    Parameters
    ----------
    spec : Spec
        A validated spec.
    n_derivs : int, optional
        Highest derivative of y_d needed (default n, for [33]).

    Returns
    -------
    SymbolicModel

    Raises
    ------
    SpecError
        Unknown symbols, non-linearity in θ, a reference that is not smooth.
    """
    smap = source_map(spec)
    plant = spec.plant
    n = spec.n
    states = list(cast("list[str]", plant.states))  # filled in by the schema's validator
    pnames = list(plant.parameters)
    indyn = plant.input_dynamics
    if n_derivs is None:
        n_derivs = n + 1 if indyn is not None else n

    t = ca.SX.sym("t")
    x = ca.SX.sym("x", n)
    theta = ca.SX.sym("theta", len(pnames))
    cas = {"t": t, **{s: x[i] for i, s in enumerate(states)},
           **{q: theta[j] for j, q in enumerate(pnames)}}
    xt_names = set(states) | {"t"}

    if plant.dynamics is not None:
        path: SpecPath = ("plant", "dynamics")
        e = _parse(spec, path, plant.dynamics, xt_names | set(pnames) | {plant.input},
                   "dynamics")
        if plant.input in e.symbols:
            raise smap.error(path, f"the input '{plant.input}' must not appear: the plant "
                             "is ẋ_n = f(x, θ, t) + Δ + u with u added by the form [22]")
        f_cas = to_casadi(e, cas)
        samples = _sample_points(spec, 64)
        _prove_linear(smap, path, e, f_cas, states, pnames, t, x, theta, samples)
        if not any(q in e.symbols for q in pnames):
            raise smap.error(path, "the dynamics do not contain any parameter: the regressor "
                             "would be empty")
        in_u = set(indyn.regressor) if indyn is not None else set()
        jac = ca.jacobian(f_cas, theta)
        zeros = ca.DM.zeros(len(pnames))
        phi = ca.substitute(jac.T, theta, zeros)
        for j, q in enumerate(pnames):
            if q in in_u:
                continue
            if q not in e.symbols or (_numerically_zero(phi[j], t, x, theta, samples)
                                      and _sympy_zero(e, states, pnames, q)):
                raise smap.error(path, f"parameter '{q}' does not appear in the dynamics "
                                 "(its regressor is zero)")
        f0 = ca.substitute(f_cas, theta, zeros)
        exprs: dict[str, Expr] = {"dynamics": e}
    else:
        phis: list[ca.SX] = []
        exprs = {}
        for q, par in plant.parameters.items():
            path = ("plant", "parameters", q, "regressor")
            # every parameter has a regressor when there are no dynamics (schema)
            text = cast("str | float", par.regressor)
            e = _parse(spec, path, text, xt_names, f"regressor of {q}")
            phis.append(to_casadi(e, cas))
            exprs[f"regressor.{q}"] = e
        phi = ca.vertcat(*phis)
        samples = _sample_points(spec, 64)
        if all(_numerically_zero(p_, t, x, theta, samples)
               and _sympy_zero(exprs[f"regressor.{q}"], states, pnames, None)
               for p_, q in zip(phis, pnames)):
            raise smap.error(("plant", "parameters"), "every regressor is zero: nothing to adapt")
        known = plant.known if plant.known is not None else 0.0
        e0 = _parse(spec, ("plant", "known"), known, xt_names, "known term")
        f0 = to_casadi(e0, cas)
        exprs["known"] = e0

    extra: dict[str, Any] = {}
    if indyn is not None:
        extra = _input_dynamics(spec, indyn, cas, xt_names, pnames, exprs)

    ed = _parse(spec, ("plant", "delta"), plant.delta, xt_names, "delta")
    delta = ca.densify(ca.SX(to_casadi(ed, cas)))
    exprs["delta"] = ed

    if spec.reference_envelope is not None:  # interval variables, not functions of t
        yd = [ca.SX.sym(f"yd_{k}") for k in range(n_derivs + 1)]
        return SymbolicModel(
            n=n, p=len(pnames), state_names=states, param_names=pnames, t=t, x=x,
            theta=theta, phi=ca.densify(ca.reshape(phi, len(pnames), 1)),
            f0=ca.densify(ca.SX(f0)), delta=delta, yd=yd, exprs=exprs, input_name=plant.input,
            envelope=list(spec.reference_envelope), **extra)
    er = _parse(spec, ("reference",), spec.reference, {"t"}, "reference")
    rough = er.functions & NONSMOOTH
    if rough and n_derivs >= 1:
        raise smap.error(("reference",), f"the reference uses {', '.join(sorted(rough))}, "
                         f"which is not smooth, but the design needs y_d up to derivative "
                         f"{n_derivs}; use smooth functions (e.g. tanh instead of sign)")
    yd = [ca.densify(ca.SX(to_casadi(er, {"t": t})))]
    for _ in range(n_derivs):
        yd.append(ca.densify(ca.jacobian(yd[-1], t)))
    exprs["reference"] = er

    return SymbolicModel(
        n=n, p=len(pnames), state_names=states, param_names=pnames, t=t, x=x, theta=theta,
        phi=ca.densify(ca.reshape(phi, len(pnames), 1)), f0=ca.densify(ca.SX(f0)),
        delta=delta, yd=yd, exprs=exprs, input_name=plant.input, **extra)


def _input_dynamics(spec: Spec, indyn: InputDynamics, cas: dict[str, ca.SX],
                    xt_names: set[str], pnames: list[str],
                    exprs: dict[str, Expr]) -> dict[str, Any]:
    """φ_u, f_u0, δ_u of [42]–[43] as SX in (x, u, t)."""
    uname = spec.plant.input
    u = ca.SX.sym(uname)
    cas_u = {**{k: v for k, v in cas.items() if k not in pnames}, uname: u}
    allowed = xt_names | {uname}
    phis: list[ca.SX] = []
    base: SpecPath = ("plant", "input_dynamics")
    for q in pnames:
        txt = indyn.regressor.get(q, 0.0)
        e = _parse(spec, base + ("regressor", q), txt, allowed, f"φ_u of {q}")
        exprs[f"regressor_u.{q}"] = e
        phis.append(to_casadi(e, cas_u))
    e0 = _parse(spec, base + ("known",), indyn.known, allowed, "known term")
    ed = _parse(spec, base + ("delta",), indyn.delta, allowed, "delta_u")
    exprs["known_u"], exprs["delta_u"] = e0, ed
    return {"u": u, "phi_u": ca.densify(ca.vertcat(*phis)),
            "fu0": ca.densify(ca.SX(to_casadi(e0, cas_u))),
            "delta_u": ca.densify(ca.SX(to_casadi(ed, cas_u)))}


def _sample_points(spec: Spec, count: int) -> list[Sample]:
    """Deterministic pseudo-random (t, x, θ) points in the domain, window and Ω_θ."""
    import numpy as np

    rng = np.random.default_rng(20240601)
    states = cast("list[str]", spec.plant.states)  # filled in by the schema's validator
    lo = np.array([spec.domain[s][0] for s in states])
    hi = np.array([spec.domain[s][1] for s in states])
    plo = np.array([p.min for p in spec.plant.parameters.values()])
    phi_ = np.array([p.max for p in spec.plant.parameters.values()])
    t0, t1 = spec.time_window()
    return [(rng.uniform(t0, t1), rng.uniform(lo, hi), rng.uniform(plo, phi_))
            for _ in range(count)]


def _numerically_zero(expr: ca.SX, t: ca.SX, x: ca.SX, theta: ca.SX,
                      samples: list[Sample]) -> bool:
    f = ca.Function("z", [t, x, theta], [ca.densify(ca.SX(expr))])
    for tk, xk, thk in samples:
        v = float(f(tk, xk, thk))
        if not (abs(v) <= 1e-12):  # NaN counts as non-zero
            return False
    return True


def _sympy_of(states: list[str], pnames: list[str]) -> tuple[dict[str, sp.Symbol],
                                                            Callable[[Expr], sp.Expr]]:
    """Real sympy symbols for t, x and θ, and the lowering of a checked expression."""
    import sympy as sp

    from dcarc_gen.spec.expressions import to_sympy

    sym = {name: sp.Symbol(name, real=True) for name in ["t", *states, *pnames]}
    return sym, lambda e: to_sympy(e, sym)


def _sympy_zero(e: Expr, states: list[str], pnames: list[str], param: str | None) -> bool:
    """True when sympy expands ``e`` (or its ∂/∂``param``) to 0: the slow, exact check
    behind a numerical zero (sympy is imported only here)."""
    import sympy as sp

    sym, to_sym = _sympy_of(states, pnames)
    f = to_sym(e)
    if param is not None:
        f = sp.diff(f, sym[param])
    return bool(sp.expand(f) == 0)


def _prove_linear(smap: SourceMap, path: SpecPath, e: Expr, f_cas: ca.SX, states: list[str],
                  pnames: list[str], t: ca.SX, x: ca.SX, theta: ca.SX,
                  samples: list[Sample]) -> None:
    """Prove ∂²f/∂θ_i∂θ_j ≡ 0, or raise naming the parameter(s).

    First a syntactic degree bound on the expression tree (a proof when ≤ 1),
    then, for the suspicious pairs, the CasADi Hessian at sample points (a
    counter-example), and only when that finds nothing, a sympy expansion.
    """
    from dcarc_gen.spec.expressions import theta_degree

    if theta_degree(e, pnames) <= 1:
        return
    H = ca.hessian(f_cas, theta)[0]
    hf = ca.Function("h", [t, x, theta], [ca.densify(H)])
    p = len(pnames)
    for tk, xk, thk in samples:
        Hk = hf(tk, xk, thk).full()
        for i in range(p):
            for j in range(i, p):
                if abs(Hk[i, j]) > 1e-9 * max(1.0, abs(Hk).max()):
                    raise _nonlinear(smap, path, e, states, pnames, i, j, Hk[i, j])
    import sympy as sp

    sym, to_sym = _sympy_of(states, pnames)
    f_sym = to_sym(e)
    for i, a in enumerate(pnames):
        for j in range(i, p):
            if sp.expand(sp.diff(f_sym, sym[a], sym[pnames[j]])) != 0:
                raise _nonlinear(smap, path, e, states, pnames, i, j, None)


def _nonlinear(smap: SourceMap, path: SpecPath, e: Expr, states: list[str], pnames: list[str],
               i: int, j: int, value: float | None) -> SpecError:
    import sympy as sp

    a, b = pnames[i], pnames[j]
    sym, to_sym = _sympy_of(states, pnames)
    which = f"∂²f/∂{a}²" if a == b else f"∂²f/∂{a}∂{b}"
    who = f"parameter '{a}'" if a == b else f"parameters '{a}' and '{b}'"
    text = sp.sstr(sp.diff(to_sym(e), sym[a], sym[b]))
    if len(text) > 80:
        text = text[:77] + "..."
    where = f" (= {value:.4g} at a point of the domain)" if value is not None else ""
    return smap.error(path, f"the dynamics are not linear in {who}: {which} = {text} ≠ 0"
                      f"{where}; write f as f_0(x,t) + Σ θ_i φ_i(x,t) (reparametrise "
                      "products of parameters)")
