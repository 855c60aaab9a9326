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

from dcarc_gen.design import proofs
from dcarc_gen.design.intervals import Box, IntervalProgram
from dcarc_gen.design.linear import SampledLoop
from dcarc_gen.design.options import GridOptions
from dcarc_gen.design.proofs import describe
from dcarc_gen.design.stage import GainReport, LawStage, LoopCheck
from dcarc_gen.design.types import FloatArray
from dcarc_gen.design.vector_eval import evaluate_columns
from dcarc_gen.spec.envelope import axis_bounds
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
MAP_CHUNK = 4096           # columns per CasADi map call in the grid evaluations
NEAR_INSTABILITY = 0.25    # warn when the sampled loop decays slower than this × designed


def domain_grid(spec: Spec, axes: Sequence[str], grid: GridOptions,
                time_dependent: bool) -> tuple[FloatArray, FloatArray]:
    """Points (t, z) of the grid over ``axes`` (domain names) × the time window."""
    per = grid.per_axis(len(axes))
    lines = [np.linspace(*axis_bounds(spec, s), per) for s in axes]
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
    return map_in_chunks(f, tt[None, :], XX), tt.size


def map_in_chunks(f: ca.Function, *columns: FloatArray) -> list[FloatArray]:
    """Every (scalar) output of ``f`` evaluated at each column of the inputs.

    One ``map`` of at most :data:`MAP_CHUNK` columns, called chunk by chunk through
    CasADi's numpy buffers: building a map over all columns at once, or converting
    DM results element by element, costs more than the evaluation itself.
    """
    total = columns[0].shape[1]
    size = min(total, MAP_CHUNK)
    if any(f.size1_out(i) * f.size2_out(i) != 1 for i in range(f.n_out())):
        raise ValueError("map_in_chunks: every output must be scalar")
    fast = evaluate_columns(f, *columns)   # numpy over all columns at once, when it can
    if fast is not None:
        return fast
    buf, run = f.map(size, "serial").buffer()
    results = [np.empty(total) for _ in range(f.n_out())]
    out = [np.empty(size) for _ in range(f.n_out())]
    # the stubs say set_res(i, buffer, size); CasADi's Python form is set_res(i, memoryview)
    for i, o in enumerate(out):
        buf.set_res(i, o.data)  # type: ignore[call-arg]
    for k in range(0, total, size):
        short = min(size, total - k)
        # column-major chunks, padded with the last column; kept alive until run()
        chunk = [np.pad(c[:, k:k + short], ((0, 0), (0, size - short)), mode="edge")
                 .ravel(order="F") for c in columns]
        views = [c.data for c in chunk]
        for i, v in enumerate(views):
            buf.set_arg(i, v)  # type: ignore[call-arg]
        run()
        for r, o in zip(results, out):
            r[k:k + short] = o[:short]
    return results


def _model_function(exprs: Sequence[ca.SX], model: SymbolicModel) -> ca.Function:
    return ca.Function("g", [model.t, model.x], [ca.SX(e) for e in exprs])


def max_over_domain(expr: ca.SX, model: SymbolicModel, spec: Spec,
                    grid: GridOptions) -> float:
    """Max of |expr(x, t)| over the domain grid (expr in the model's x and t)."""
    (vals,), _ = eval_on_grid(_model_function([expr], model), spec, model.state_names, grid)
    return float(np.max(np.abs(vals)))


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


def linear_loop_check(loop: SampledLoop, sweep: int,
                      bearable: bool = True) -> Callable[[float, float], LoopCheck]:
    """The ξ stage's check: ρ of the sampled linear loop over ``sweep`` gains, and the
    largest bearable gain (nan without ``bearable``: a search does not need it)."""

    def check(g_lo: float, g_hi: float) -> LoopCheck:
        gains = np.geomspace(max(g_lo, MIN_GAIN), max(g_hi, MIN_GAIN), sweep)
        rhos = [loop.spectral_radius(g) for g in gains]
        start = g_lo if max(rhos) < 1 else MIN_GAIN
        return LoopCheck(rho_at_min=rhos[0], rho_at_max=rhos[-1], rho_worst=max(rhos),
                         gain_bearable=bearable_gain(loop, start) if bearable else math.nan,
                         swept=True)

    return check


def _range(v: FloatArray) -> tuple[float, float]:
    return float(np.min(v)), float(np.max(v))


def stage_box(stage: LawStage, spec: Spec) -> tuple[list[tuple[str, ca.SX]], Box, list[ca.SX]]:
    """Symbols, box (the stage's axes × time window) and gain expressions (gain, required,
    h, total) of the stage's grid function, for interval proofs."""
    f = stage.grid_function
    t, z = f.sx_in(0), f.sx_in(1)
    outs = f.call([t, z])
    symbols = [("t", t)] + [(a, z[i]) for i, a in enumerate(stage.grid_axes)]
    box: Box = {a: axis_bounds(spec, a) for a in stage.grid_axes}
    box["t"] = spec.time_window()
    return symbols, box, outs


def grid_label(stage: LawStage, time_dependent: bool) -> str:
    """``41×41 states × 64 times``: what the sampled ranges were taken over."""
    per = stage.grid.per_axis(len(stage.grid_axes))
    times = stage.grid.time_points if time_dependent else 1
    return "×".join([str(per)] * len(stage.grid_axes)) + f" states × {times} times"


def gain_report(stage: LawStage, spec: Spec, max_boxes: int | None = None) -> GainReport:
    """The stage's gains over the domain grid, proved bounds of their maxima over the whole
    domain × window (with at most ``max_boxes`` interval boxes each; None: the default
    budgets), the condition ([34] or [55]) decided, and the sampled-loop check."""
    vals, count = eval_on_grid(stage.grid_function, spec, stage.grid_axes, stage.grid)
    gain, req, h, total = vals[:4]
    g_lo, g_hi = _range(total)
    if not (math.isfinite(g_lo) and math.isfinite(g_hi)):
        smap = source_map(spec)
        found = smap.extreme_number()   # the likely culprit, if the spec has one
        if found is not None:
            raise smap.error(found[0], f"the feedback gain is not finite somewhere in the "
                             f"domain with this value ({found[1]:g}); check the number and "
                             "its unit")
        raise smap.error(("controller",), "the feedback gain is not finite "
                         "somewhere in the domain")
    T = spec.controller.sample_time
    symbols, box, outs = stage_box(stage, spec)
    prog = IntervalProgram(ca.vertcat(outs[1], outs[2], outs[3]), symbols)
    budget = {} if max_boxes is None else {"max_boxes": max_boxes}
    bounds = proofs.maxima(prog, box, **budget)
    boxes = bounds.boxes
    condition, at = "by construction", {}
    if stage.gain_given is not None:
        claim = proofs.maximum(outs[1], symbols, box, limit=stage.gain_given, **budget)
        condition, at, boxes = claim.status, claim.at, boxes + claim.boxes
    req_up, h_up, tot_up = (max(u, s) for u, s in zip(bounds.upper, (req.max(), h.max(),
                                                                     total.max())))
    time_dep = "t" in prog.depends
    k = int(np.argmax(total))
    parts = [float(gain[k])] + [float(v[k]) for v in vals[4:]]
    breakdown = tuple((label, knob, v) for (label, knob), v in zip(stage.terms, parts))
    T = T * stage.gain_scale  # the loop gain (÷ θ_0,min with an unknown inertia)
    return GainReport(gain=_range(gain), required=_range(req), h=_range(h),
                      gain_total=(g_lo, g_hi), gain_T=g_hi * T, samples=count,
                      grid=grid_label(stage, time_dep), required_upper=req_up, h_upper=h_up,
                      gain_total_upper=tot_up, gain_T_upper=tot_up * T, condition=condition,
                      condition_at=at, proof_boxes=boxes, breakdown=breakdown,
                      **dataclasses.asdict(stage.loop_check(g_lo, g_hi)))


def certify(stage: LawStage) -> tuple[bool, list[str]]:
    """Whether the stage's gain condition holds over the whole domain, with the reason."""
    r = stage.gains
    assert r is not None
    name, cond = stage.gain_name, stage.condition
    if stage.gain_given is None:
        return True, [f"{name} = {stage.auto_rule}: {cond} holds by construction."]
    k = stage.gain_given
    if r.condition == "proved":
        return True, [f"{name} = {k:g} ≥ the right side of {cond} over the whole domain "
                      f"(proved by interval branch and bound; max ≤ {r.required_upper:.6g}, "
                      f"sampled max {r.required[1]:.6g}): {cond} holds."]
    if r.condition == "refuted":
        need = max(r.required[1], k)
        where = describe(r.condition_at)
        return False, [f"{name} = {k:g} is below the {need:.6g} that {cond} requires over the "
                       f"domain (range {r.required[0]:.4g} .. {r.required[1]:.4g}" +
                       (f"; fails at {where}" if where else "") +
                       f"): {stage.theorem} is NOT certified."]
    return False, [f"{name} = {k:g} could not be proved ≥ the right side of {cond} over the "
                   f"whole domain (sampled max {r.required[1]:.6g}, proved bound "
                   f"{r.required_upper:.6g} after {r.proof_boxes} interval boxes; hardest near "
                   f"{describe(r.condition_at)}): {stage.theorem} is NOT certified; raise "
                   f"{name} above {r.required_upper:.6g} or use {name}: auto."]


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
        out.append(f"total gain on {stage.error} × T{stage.gain_scale_text} = "
                   f"{r.gain_T:.3g} exceeds {c.limits.warn_gain_T:g}: the continuous-time "
                   "guarantee may not carry over to the sampled loop")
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
                   f"× T{stage.gain_scale_text} = {r.gain_T:.3g} > {c.limits.max_gain_T:g}")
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
    light = "" if stage.gain_scale == 1.0 else (
        f"; the loop gain is the total gain{stage.gain_scale_text} (a light load is the "
        "critical case, theory §10): check plant.inertia.min")
    raise source_map(spec).error(path, f"{problem}: the loop sampled at T = "
                                 f"{c.sample_time:g} s diverges{bear_txt}; "
                                 f"{_knob_hint(r, hint)}{light}")


def _knob_hint(r: GainReport, hint: str) -> str:
    """The total gain by term, the knob that dominates it, the stage's hint and tune."""
    if not r.breakdown:
        return hint
    label, knob, share = r.dominant
    return (f"by term the total gain is {r.breakdown_text()}, so {knob} is the knob: {hint}; "
            "or run `dcarc-gen tune`")


def feedforward_terms(model: SymbolicModel, adaptation: Adaptation) -> tuple[ca.SX, ca.SX]:
    """(b, ψ_d) with α_a = b − ψ_dᵀθ̂ [33], in the reference's symbols: b = y_d^(n) −
    f_0(x_d), ψ_d = φ_d; with an unknown inertia b = −f_0(x_d), ψ_d = [−y_d^(n); φ_d] and θ̂
    the stacked ϑ̂ (theory §10)."""
    n = model.n
    yd = ca.vertcat(*model.yd)
    phi_d = ca.substitute(model.phi, model.x, yd[:n])
    base = yd[n] - ca.substitute(model.f0, model.x, yd[:n])
    if adaptation.inertia:
        phi_d, base = ca.vertcat(-yd[n], phi_d), base - yd[n]
    return base, phi_d


def feedforward_range(spec: Spec, model: SymbolicModel, adaptation: Adaptation,
                      samples: int) -> tuple[float, float]:
    """Range of α_a = y_d^(n) − φ_dᵀθ̂ − f_0(x_d) over the time window and θ̂ ∈ Ω_θ
    (with an unknown inertia α_a = −f_0 − ψ_dᵀϑ̂, ψ_d = [−y_d^(n); φ_d], theory §10)."""
    t0, t1 = spec.time_window()
    ts = np.linspace(t0, t1, samples)
    base, phi_d = feedforward_terms(model, adaptation)
    f = ca.Function("ud", [model.t], [base, phi_d])
    b, P = (np.array(v, dtype=float) for v in f.map(ts.size)(ca.DM(ts).T))
    b = b.ravel()
    P = P.reshape(len(adaptation.names), ts.size)
    lo_th, hi_th = adaptation.theta_min[:, None], adaptation.theta_max[:, None]
    lo_t = -np.maximum(P * hi_th, P * lo_th).sum(axis=0)
    hi_t = -np.minimum(P * hi_th, P * lo_th).sum(axis=0)
    return float(np.min(b + lo_t)), float(np.max(b + hi_t))
