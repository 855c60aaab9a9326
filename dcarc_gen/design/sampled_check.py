"""Theory meets the sampled loop: gain ranges over the domain and their check (theory §6).

The Theorem 3/4 conditions are continuous-time and sufficient; the generated
controller runs at sample time T with zero-order hold. For any law stage
(:class:`~dcarc_gen.design.stage.LawStage`) this module

* evaluates the stage's gain, the right-hand side of its condition, its
  robust bound h and the total feedback gain on its error over a grid of the
  operating domain and the time window;
* checks total gain × T (warn above ``limits.warn_gain_T``, refuse above
  ``limits.max_gain_T``) and the spectral radius of the sampled loop the
  stage supplies;
* says whether the stage's theorem is certified, warns, and refuses a
  design the sampled loop cannot bear.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from dcarc_gen.design.linear import SampledLoop
from dcarc_gen.design.options import GridOptions
from dcarc_gen.design.stage import GainReport, LawStage, LoopCheck
from dcarc_gen.design.types import FloatArray, SpecPath
from dcarc_gen.spec.schema import source_map

if TYPE_CHECKING:
    from dcarc_gen.design.adaptation import Adaptation
    from dcarc_gen.design.linear import SlidingDesign
    from dcarc_gen.design.model import SymbolicModel
    from dcarc_gen.spec.schema import Spec

MIN_GAIN = 1e-9            # floor of a gain sweep (a zero gain has no log-spacing)
GAIN_GROWTH = 1.5          # bracketing factor of the bearable-gain search
MAX_GROWTH_STEPS = 200     # 1.5^200 ≈ 1e35: beyond that the loop bears any gain
BISECTION_STEPS = 60       # halvings of the bracket (relative width 2^-60)
NEAR_INSTABILITY = 0.25    # warn when the sampled loop decays slower than this × designed


def domain_grid(spec: Spec, axes: Sequence[str], grid: GridOptions,
                time_dependent: bool) -> tuple[FloatArray, FloatArray]:
    """Points (t, z) of the grid over ``axes`` (domain names) × the time window."""
    per = grid.per_axis(len(axes))
    lines = [np.linspace(spec.domain[s][0], spec.domain[s][1], per) for s in axes]
    mesh = np.meshgrid(*lines, indexing="ij")
    X = np.vstack([g.ravel() for g in mesh])
    t0, t1 = spec.time_window()
    T = np.linspace(t0, t1, grid.time_points if time_dependent else 1)
    return np.repeat(T, X.shape[1]), np.tile(X, (1, T.size))


def eval_on_grid(f: ca.Function, spec: Spec, axes: Sequence[str],
                 grid: GridOptions) -> tuple[list[FloatArray], int]:
    """Values of every output of ``f(t, z)`` on the grid (numpy vectors) and the count."""
    t_sym = f.sx_in(0)
    time_dep = any(ca.depends_on(e, t_sym) for e in f.call([t_sym, f.sx_in(1)]))
    tt, XX = domain_grid(spec, axes, grid, time_dep)
    # a tuple when f has several outputs (the casadi stubs say DM)
    out: ca.DM | list[ca.DM] | tuple[ca.DM, ...] = f.map(tt.size, "serial")(ca.DM(tt).T, ca.DM(XX))
    if not isinstance(out, (list, tuple)):
        out = [out]
    return [np.array(o, dtype=float).ravel() for o in out], tt.size


def _model_function(exprs: Sequence[ca.SX], model: SymbolicModel) -> ca.Function:
    return ca.Function("g", [model.t, model.x], [ca.SX(e) for e in exprs])


def max_over_domain(expr: ca.SX, model: SymbolicModel, spec: Spec,
                    grid: GridOptions) -> float:
    """Max of |expr(x, t)| over the domain grid (expr in the model's x and t)."""
    (vals,), _ = eval_on_grid(_model_function([expr], model), spec, model.state_names, grid)
    return float(np.max(np.abs(vals)))


def check_reference_in_domain(spec: Spec, model: SymbolicModel, samples: int) -> None:
    """x_d(t) must stay in the domain box: the δ_φ bound [23] relies on it."""
    smap = source_map(spec)
    t0, t1 = spec.time_window()
    ts = np.linspace(t0, t1, samples)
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


def check_plant_values(spec: Spec, model: SymbolicModel, grid: GridOptions) -> None:
    """δ, f_0 and φ must be finite on the domain, and δ ≥ 0 [2]."""
    smap = source_map(spec)
    exprs = [model.delta, model.f0] + [model.phi[i] for i in range(model.p)]
    vals, _ = eval_on_grid(_model_function(exprs, model), spec, model.state_names, grid)
    dyn = spec.plant.dynamics is not None
    names: list[SpecPath] = [("plant", "delta"), ("plant", "dynamics" if dyn else "known")] + \
        [("plant", "dynamics") if dyn else ("plant", "parameters", q, "regressor")
         for q in model.param_names]
    for v, path in zip(vals, names):
        if not np.all(np.isfinite(v)):
            raise smap.error(path, "the expression is not finite somewhere in the operating "
                             "domain (overflow, division by zero, log or sqrt of a negative "
                             "value?)")
    if np.min(vals[0]) < 0:
        raise smap.error(("plant", "delta"), f"δ(x, t) must be ≥ 0 (it bounds |Δ|); it is "
                         f"{np.min(vals[0]):.4g} somewhere in the domain")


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


def check_explicit_delta_phi(spec: Spec, model: SymbolicModel, delta_phi: list[ca.SX],
                             grid: GridOptions) -> None:
    """An explicit δ_φ of [23] bounds an absolute value: it must be finite and ≥ 0.

    Checked on the domain grid: a negative value found there is refused (a grid
    cannot prove the bound valid between its points; the certificate says the
    guarantee assumes it).
    """
    smap = source_map(spec)
    vals, _ = eval_on_grid(_model_function(list(delta_phi), model), spec, model.state_names,
                           grid)
    for i, v in enumerate(vals):
        path = ("controller", "delta_phi", i)
        if not np.all(np.isfinite(v)):
            raise smap.error(path, "δ_φ is not finite somewhere in the operating domain")
        if np.min(v) < 0:
            raise smap.error(path, f"δ_φ bounds |φ̃ᵀθ| [23] and must be ≥ 0; it is "
                             f"{np.min(v):.4g} somewhere in the domain")


def bearable_gain(loop: SampledLoop, g_lo: float) -> float:
    """Largest total gain ≥ g_lo for which the sampled linear loop is stable."""
    g = max(g_lo, MIN_GAIN)
    if loop.spectral_radius(g) >= 1:
        return float("nan")
    hi = g
    for _ in range(MAX_GROWTH_STEPS):
        hi *= GAIN_GROWTH
        if loop.spectral_radius(hi) >= 1:
            break
    else:
        return float("inf")
    lo = hi / GAIN_GROWTH
    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        if loop.spectral_radius(mid) < 1:
            lo = mid
        else:
            hi = mid
    return lo


def linear_loop_check(loop: SampledLoop, sweep: int) -> Callable[[float, float], LoopCheck]:
    """The ξ stage's check: ρ of the sampled linear loop over ``sweep`` gains, and the
    largest bearable gain."""

    def check(g_lo: float, g_hi: float) -> LoopCheck:
        gains = np.geomspace(max(g_lo, MIN_GAIN), max(g_hi, MIN_GAIN), sweep)
        rhos = [loop.spectral_radius(g) for g in gains]
        start = g_lo if max(rhos) < 1 else MIN_GAIN
        return LoopCheck(rho_at_min=rhos[0], rho_at_max=rhos[-1], rho_worst=max(rhos),
                         gain_bearable=bearable_gain(loop, start), swept=True)

    return check


def _range(v: FloatArray) -> tuple[float, float]:
    return float(np.min(v)), float(np.max(v))


def gain_report(stage: LawStage, spec: Spec) -> GainReport:
    """The stage's gains over the domain grid and its sampled-loop check."""
    (gain, req, h, total), count = eval_on_grid(stage.grid_function, spec, stage.grid_axes,
                                                stage.grid)
    g_lo, g_hi = _range(total)
    if not (math.isfinite(g_lo) and math.isfinite(g_hi)):
        raise source_map(spec).error(("controller",), "the feedback gain is not finite "
                                     "somewhere in the domain")
    T = spec.controller.sample_time
    return GainReport(gain=_range(gain), required=_range(req), h=_range(h),
                      gain_total=(g_lo, g_hi), gain_T=g_hi * T, samples=count,
                      **dataclasses.asdict(stage.loop_check(g_lo, g_hi)))


def certify(stage: LawStage) -> tuple[bool, list[str]]:
    """Whether the stage's gain condition holds, with the reason."""
    r = stage.gains
    assert r is not None
    name, cond = stage.gain_name, stage.condition
    if stage.gain_given is None:
        return True, [f"{name} = {stage.auto_rule}: {cond} holds by construction."]
    k = stage.gain_given
    need = r.required[1]
    if k >= need:
        return True, [f"{name} = {k:g} ≥ max required {need:.6g} over the domain grid: "
                      f"{cond} holds."]
    return False, [f"{name} = {k:g} is below the {need:.6g} that {cond} requires over the "
                   f"domain (range {r.required[0]:.4g} .. {need:.4g}): {stage.theorem} is "
                   "NOT certified."]


def decay_rate(rho: float, T: float) -> float:
    """The continuous-time decay rate −ln(ρ)/T equivalent to a spectral radius ρ."""
    return -math.log(rho) / T if 0 < rho < 1 else (math.inf if rho == 0 else 0.0)


def fastest_rate(spec: Spec, lin: SlidingDesign) -> float:
    """The fastest designed rate: max(|p| of A_ξ, k_ξ) (its product with T should be small)."""
    fast = float(np.max(np.abs(lin.poles))) if lin.m else 0.0
    return max(fast, spec.controller.k_xi)


def slowest_rate(spec: Spec, lin: SlidingDesign) -> float:
    """The slowest designed decay rate: min(|Re p| of A_ξ, k_ξ)."""
    rates = [spec.controller.k_xi]
    if lin.m:
        rates.append(float(np.min(np.abs(lin.poles.real))))
    return min(rates)


def warnings_for(stage: LawStage, spec: Spec, lin: SlidingDesign) -> list[str]:
    """Gain·T above the warning level, a sampled loop close to instability."""
    c = spec.controller
    r = stage.gains
    assert r is not None
    out: list[str] = []
    if r.gain_T > c.limits.warn_gain_T:
        out.append(f"total gain on {stage.error} × T = {r.gain_T:.3g} exceeds "
                   f"{c.limits.warn_gain_T:g}: the continuous-time guarantee may not carry "
                   "over to the sampled loop")
    slow = slowest_rate(spec, lin)
    rate = decay_rate(r.rho_at_max, c.sample_time)
    if r.rho_at_max < 1 and rate < NEAR_INSTABILITY * slow:
        out.append(f"the sampled loop is close to instability at the largest gain on "
                   f"{stage.error} (spectral radius {r.rho_at_max:.6f}: it decays at "
                   f"{rate:.3g}/s against the designed {slow:.3g}/s)")
    return out


def refuse_if_unbearable(stage: LawStage, spec: Spec) -> str | None:
    """Raise a SpecError with the numbers and a hint when the sampled loop fails.

    With ``limits.enforce: false`` return the problem as a warning line instead.
    """
    c = spec.controller
    r = stage.gains
    assert r is not None
    problem: str | None = None
    if r.gain_T > c.limits.max_gain_T:
        asks = "" if stage.gain_given is None and not stage.show_required else \
            f", {stage.condition} asks for {r.required[0]:.4g} .. {r.required[1]:.4g}"
        problem = (f"total feedback gain on {stage.error} reaches {r.gain_total[1]:.4g} "
                   f"({stage.gain_name} up to {r.gain[1]:.4g}{asks}, h up to {r.h[1]:.4g}); "
                   f"× T = {r.gain_T:.3g} > {c.limits.max_gain_T:g}")
    elif r.rho_worst >= 1:
        problem = (f"the sampled loop is unstable over the gain range "
                   f"{r.gain_total[0]:.4g}..{r.gain_total[1]:.4g} on {stage.error} (spectral "
                   f"radius up to {r.rho_worst:.4f})")
    if problem is None:
        return None
    if not c.limits.enforce:
        return f"NOT BEARABLE (limits.enforce is false): {problem}"
    bear = r.gain_bearable
    bear_txt = "" if not r.swept else " (largest bearable total gain " + \
        (f"{bear:.4g})" if math.isfinite(bear) else "none)")
    auto = stage.gain_given is None
    path = ("controller", "sample_time") if auto else stage.gain_path
    hint = stage.hint_auto if auto else stage.hint_given
    raise source_map(spec).error(path, f"{problem}: the loop sampled at T = "
                                 f"{c.sample_time:g} s diverges{bear_txt}; {hint}")


def feedforward_range(spec: Spec, model: SymbolicModel, adaptation: Adaptation,
                      samples: int) -> tuple[float, float]:
    """Range of α_a = y_d^(n) − φ_dᵀθ̂ − f_0(x_d) over the time window and θ̂ ∈ Ω_θ."""
    n = model.n
    t0, t1 = spec.time_window()
    ts = np.linspace(t0, t1, samples)
    yd = ca.vertcat(*model.yd)
    phi_d = ca.substitute(model.phi, model.x, yd[:n])
    base = yd[n] - ca.substitute(model.f0, model.x, yd[:n])
    f = ca.Function("ud", [model.t], [base, phi_d])
    b, P = (np.array(v, dtype=float) for v in f.map(ts.size)(ca.DM(ts).T))
    b = b.ravel()
    P = P.reshape(model.p, ts.size)
    lo_th, hi_th = adaptation.theta_min[:, None], adaptation.theta_max[:, None]
    lo_t = -np.maximum(P * hi_th, P * lo_th).sum(axis=0)
    hi_t = -np.minimum(P * hi_th, P * lo_th).sum(axis=0)
    return float(np.min(b + lo_t)), float(np.max(b + hi_t))
