"""What the certificate assumes of the spec, proved over the whole box (theory §7).

* x_d(t) = (y_d, …, y_d^(n−1)) stays in the domain over the time window (the
  δ_φ bound [23] and the mean-value argument behind it rely on it);
* δ, f_0 and φ are finite on the domain × window, and δ ≥ 0 (it bounds |Δ|, [2]);
* an explicit δ_φ of [23] is finite and ≥ 0.

Each claim is first sampled (a fast counter-example with a readable point),
then decided by interval branch and bound (:mod:`dcarc_gen.design.proofs`).
A refuted claim or an expression that is not finite is a refusal naming the
field and a point; a claim the budget could not decide is returned as a reason
and makes the design NOT CERTIFIED.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from dcarc_gen.design import proofs
from dcarc_gen.design.bounds import interval_box
from dcarc_gen.design.intervals import Unsupported
from dcarc_gen.design.options import GridOptions
from dcarc_gen.design.sampled_check import eval_on_grid
from dcarc_gen.design.types import FloatArray, SpecPath
from dcarc_gen.spec import envelope
from dcarc_gen.spec.schema import source_map

PEAK_RTOL = 0.01      # a reference peak is enclosed to 1 % (a proved upper bound)
PEAK_BOXES = 400      # interval boxes per reference derivative

if TYPE_CHECKING:
    from dcarc_gen.design.model import SymbolicModel
    from dcarc_gen.spec.schema import Spec


def _function(exprs: Sequence[ca.SX], model: SymbolicModel) -> ca.Function:
    return ca.Function("g", [model.t, model.x], [ca.SX(e) for e in exprs])


def check_reference_in_domain(spec: Spec, model: SymbolicModel, samples: int) -> list[str]:
    """x_d(t) must stay in the domain box over the time window; returns what could not
    be proved (each a reason for NOT CERTIFIED). An envelope inside the domain was checked
    with the spec (:mod:`dcarc_gen.spec.envelope`): nothing is left to prove."""
    if model.envelope is not None:
        return []
    smap = source_map(spec)
    t0, t1 = spec.time_window()
    ts = np.linspace(t0, t1, samples)
    ref = ca.Function("r", [model.t], [ca.vertcat(*model.yd[: model.n])])
    vals = np.array(ref.map(ts.size)(ca.DM(ts).T), dtype=float)

    def leaves(name: str, value: float, t: float) -> None:
        lo, hi = spec.domain[name]
        raise smap.error(("domain", name), f"the reference leaves the domain: the desired "
                         f"{name} is {value:.4g} at t = {t:.4g} s, outside [{lo:g}, {hi:g}]; "
                         "widen the domain or slow the reference")

    for i, name in enumerate(model.state_names):
        lo, hi = spec.domain[name]
        row = vals[i]
        if not np.all(np.isfinite(row)):
            raise smap.error(("reference",), f"y_d^({i}) is not finite on the time window "
                             f"[{t0:g}, {t1:g}]")
        k = int(np.argmax(np.maximum(row - hi, lo - row)))
        if row[k] < lo or row[k] > hi:
            leaves(name, float(row[k]), float(ts[k]))
    unproved: list[str] = []
    syms = [("t", model.t)]
    box = {"t": (t0, t1)}
    for i, name in enumerate(model.state_names):
        lo, hi = spec.domain[name]
        what = "y_d" if i == 0 else f"y_d^({i})"
        for m, bound in ((proofs.maximum(model.yd[i], syms, box, limit=hi), hi),
                         (proofs.minimum(model.yd[i], syms, box, limit=lo), lo)):
            if m.status == "refuted":
                t = m.at.get("t", t0)
                leaves(name, float(ref(t)[i]), t)
            if m.status == "undecided":
                unproved.append(f"could not prove that {what} stays within {bound:g} (the "
                                f"domain of {name}) over t in [{t0:g}, {t1:g}] "
                                f"({m.boxes} interval boxes)")
    return unproved


def _paths(spec: Spec, model: SymbolicModel) -> list[SpecPath]:
    dyn = spec.plant.dynamics is not None
    return [("plant", "delta"), ("plant", "dynamics" if dyn else "known")] + \
        [("plant", "dynamics") if dyn else ("plant", "parameters", q, "regressor")
         for q in model.param_names]


def _prove_finite(spec: Spec, model: SymbolicModel, expr: ca.SX, path: SpecPath,
                  what: str, u: bool = False) -> None:
    """Refuse (at ``path``) unless ``expr`` is proved finite on the domain × window."""
    expr = ca.SX(expr)
    symbols = model.named_symbols(theta=False)
    try:
        m = proofs.finite(expr, symbols, interval_box(model, spec, theta=False, u=u))
    except Unsupported as exc:
        raise source_map(spec).error(path, f"{what}: cannot be bounded ({exc})") from None
    if m.status != "proved":
        near = proofs.describe(m.at) or "everywhere"
        raise source_map(spec).error(path, f"{what} is not finite on the operating domain: "
                                     f"it is undefined or unbounded near {near} (division by "
                                     "zero, log or sqrt of a negative value?); shrink the "
                                     "domain or change the expression")


def check_plant_values(spec: Spec, model: SymbolicModel, grid: GridOptions) -> list[str]:
    """δ, f_0 and φ must be finite on the domain, and δ ≥ 0 [2]; returns what could not
    be proved."""
    smap = source_map(spec)
    exprs = [model.delta, model.f0] + [model.phi[i] for i in range(model.p)]
    names = ["δ", "f_0"] + [f"φ_{q}" for q in model.param_names]
    paths = _paths(spec, model)
    vals, _ = eval_on_grid(_function(exprs, model), spec, model.state_names, grid)
    for v, path in zip(vals, paths):
        if not np.all(np.isfinite(v)):
            raise smap.error(path, "the expression is not finite somewhere in the operating "
                             "domain (overflow, division by zero, log or sqrt of a negative "
                             "value?)")
    if np.min(vals[0]) < 0:
        raise smap.error(("plant", "delta"), f"δ(x, t) must be ≥ 0 (it bounds |Δ|); it is "
                         f"{np.min(vals[0]):.4g} somewhere in the domain")
    for e, path, what in zip(exprs, paths, names):
        _prove_finite(spec, model, e, path, what)
    return _prove_nonnegative(spec, model, model.delta, ("plant", "delta"), "δ(x, t)",
                              "it bounds |Δ|")


def _prove_nonnegative(spec: Spec, model: SymbolicModel, expr: ca.SX, path: SpecPath,
                       what: str, why: str) -> list[str]:
    expr = ca.SX(expr)
    m = proofs.minimum(expr, model.named_symbols(theta=False),
                       interval_box(model, spec, theta=False), limit=0.0)
    if m.status == "refuted":
        f = ca.Function("v", [model.t, model.x], [expr])
        x = [m.at.get(s, 0.5 * sum(spec.domain[s])) for s in model.state_names]
        value = float(f(m.at.get("t", spec.time_window()[0]), x))
        raise source_map(spec).error(path, f"{what} must be ≥ 0 ({why}); it is {value:.4g} "
                                     f"at {proofs.describe(m.at)}")
    if m.status == "undecided":
        return [f"could not prove {what} ≥ 0 over the whole domain ({m.boxes} interval "
                f"boxes; lowest bound {m.upper:.4g})"]
    return []


def check_explicit_delta_phi(spec: Spec, model: SymbolicModel, delta_phi: list[ca.SX],
                             grid: GridOptions) -> list[str]:
    """An explicit δ_φ of [23] bounds an absolute value: finite and ≥ 0 over the domain;
    returns what could not be proved."""
    smap = source_map(spec)
    vals, _ = eval_on_grid(_function(list(delta_phi), model), spec, model.state_names, grid)
    unproved: list[str] = []
    for i, v in enumerate(vals):
        path = ("controller", "delta_phi", i)
        if not np.all(np.isfinite(v)):
            raise smap.error(path, "δ_φ is not finite somewhere in the operating domain")
        if np.min(v) < 0:
            raise smap.error(path, f"δ_φ bounds |φ̃ᵀθ| [23] and must be ≥ 0; it is "
                             f"{np.min(v):.4g} somewhere in the domain")
        _prove_finite(spec, model, delta_phi[i], path, "δ_φ")
        unproved += _prove_nonnegative(spec, model, delta_phi[i], path,
                                       f"δ_φ,{model.state_names[i]}", "it bounds |φ̃ᵀθ| [23]")
    return unproved


def check_input_dynamics_values(spec: Spec, model: SymbolicModel, grid: GridOptions) -> None:
    """φ_u, f_u0, δ_u of [42]–[43] and an explicit δ_φu of [44] must be finite on the
    domain (x and u): an expression that overflows or is undefined there is reported at
    its own field, before the backstepping gains are built on it."""
    from dcarc_gen.spec.expressions import parse_expression, to_casadi

    indyn = spec.plant.input_dynamics
    if indyn is None or model.u is None or model.phi_u is None or model.fu0 is None \
            or model.delta_u is None:
        return
    smap = source_map(spec)
    z = ca.vertcat(model.x, model.u)
    base: SpecPath = ("plant", "input_dynamics")
    exprs = [model.phi_u[j] for j in range(model.p)] + [model.fu0, model.delta_u]
    paths: list[SpecPath] = [base + ("regressor", q) for q in model.param_names] + \
        [base + ("known",), base + ("delta",)]
    dphi_u = spec.controller.backstepping.delta_phi_u
    if isinstance(dphi_u, list):
        names = set(model.state_names) | {"t", spec.plant.input}
        syms = {"t": model.t, **{s: model.x[i] for i, s in enumerate(model.state_names)},
                spec.plant.input: model.u}
        for i, txt in enumerate(dphi_u):  # parsed and checked by the schema already
            exprs.append(to_casadi(parse_expression(txt, names), syms))
            paths.append(("controller", "backstepping", "delta_phi_u", i))
    f = ca.Function("g", [model.t, z], [ca.SX(e) for e in exprs])
    vals, _ = eval_on_grid(f, spec, list(model.state_names) + [spec.plant.input], grid)
    for v, path in zip(vals, paths):
        if not np.all(np.isfinite(v)):
            raise smap.error(path, "the expression is not finite somewhere in the operating "
                             "domain (overflow, division by zero, log or sqrt of a negative "
                             "value?)")
    for e, path in zip(exprs, paths):
        _prove_finite(spec, model, e, path, "the expression", u=True)


def reference_peaks(spec: Spec, model: SymbolicModel) -> FloatArray:
    """Proved upper bounds of max |y_d^(k)| over the time window for every derivative
    the design uses (the generated C's plausibility limits must dominate the true
    maxima, not a sample of them); over an envelope, its bounds."""
    if model.envelope is not None:
        return np.array(envelope.peaks(model.envelope), dtype=float)
    syms = [("t", model.t)]
    box = {"t": spec.time_window()}
    out = [proofs.maximum(ca.fabs(e), syms, box, rtol=PEAK_RTOL, max_boxes=PEAK_BOXES).upper
           for e in model.yd]
    return np.array(out, dtype=float)


def sensor_steps(spec: Spec, model: SymbolicModel) -> FloatArray:
    """The largest plausible change of each measured state in one sample (0: unchecked).

    margin·T·max|ẋ_i| with ẋ_i = x_{i+1} (its domain) for i < n, and for x_n the proved
    max of |f_0 + φᵀθ| + δ over domain × Ω_θ × window plus the largest |u| (the input's
    domain with input dynamics, else u_limit; unchecked without either). With input
    dynamics the input itself is checked only with u_limit (its rate is v).
    """
    c = spec.controller
    margin = c.limits.sensor_rate_margin
    states = list(model.state_names)
    n = model.n
    names = states + ([spec.plant.input] if spec.has_input_dynamics else [])
    out = np.zeros(len(names))
    if margin is None:
        return out
    T = c.sample_time
    for i in range(n - 1):
        lo, hi = spec.domain[states[i + 1]]
        out[i] = margin * T * max(abs(lo), abs(hi))
    u_max = None
    if spec.has_input_dynamics:
        lo, hi = spec.domain[spec.plant.input]
        u_max = max(abs(lo), abs(hi))
    elif c.u_limit is not None:
        u_max = c.u_limit
    symbols = model.named_symbols()
    box = interval_box(model, spec, u=spec.has_input_dynamics)
    if u_max is not None:
        f = proofs.maximum(ca.fabs(model.f0 + ca.dot(model.theta, model.phi)) + model.delta,
                           symbols, box, rtol=0.1, max_boxes=100).upper
        if math.isfinite(f):
            out[n - 1] = margin * T * (f + u_max)
    if spec.has_input_dynamics and c.u_limit is not None and model.phi_u is not None \
            and model.fu0 is not None and model.delta_u is not None:
        g = proofs.maximum(ca.fabs(model.fu0 + ca.dot(model.theta, model.phi_u)) +
                           model.delta_u, symbols, box, rtol=0.1, max_boxes=100).upper
        if math.isfinite(g):
            out[n] = margin * T * (g + c.u_limit)
    return out
