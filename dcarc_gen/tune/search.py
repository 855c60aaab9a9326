"""The search: differential evolution over the knobs, then the finalists proved and simulated.

1. every candidate is a coarse design sharing the knob-independent part
   (:mod:`dcarc_gen.tune.evaluate`); scipy's differential evolution (Sobol start, fixed
   seed, generation-wise updating: deterministic, on a cluster too) maximises the
   smallest margin and stops when the best margin has not improved by
   :data:`STALL_TOL` for :data:`PATIENCE` generations;
2. the most distinct feasible candidates, best first, are re-designed with the full
   grids and interval budget (the design the tuned spec gives) and must still meet every
   margin and be CERTIFIED;
3. with ``--cpu``, the controller's emulated cycles per step must fit 50 % of T (once:
   the count depends on the law's structure, not on the gains);
4. each is simulated in closed loop (:mod:`dcarc_gen.tune.verify`); the first that
   passes wins, the next that passes is the runner-up, a failing one is reported and
   the next tried.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import cast

import numpy as np
from scipy.optimize import differential_evolution

from dcarc_gen.design.fixed_part import fixed_part
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.design.pipeline import Design
from dcarc_gen.design.pipeline import design as make_design
from dcarc_gen.errors import DcarcError
from dcarc_gen.spec.schema import Spec, source_map
from dcarc_gen.tune import knobs
from dcarc_gen.tune import verify as closed_loop
from dcarc_gen.tune.cpu import CpuBudget
from dcarc_gen.tune.cpu import budget as cpu_budget
from dcarc_gen.tune.evaluate import (
    GAIN_T_LIMIT,
    Candidate,
    Context,
    _Evaluate,
    context,
    evaluate_in,
    margins_of,
)

T_SAFETY = 0.9         # the longest workable sample time is reported with this margin
PATIENCE = 4           # generations without improvement before the search stops
STALL_TOL = 5e-3       # an improvement of the best margin smaller than this is none
DISTINCT = 0.05        # finalists differ by at least this (box-normalised distance)
PENALTY = 100.0        # weight of the unmet margins in the accuracy and sample-time searches


@dataclass
class TuneResult:
    """What ``tune`` found (``feasible``) or why nothing exists.

    ``best_accuracy`` and ``longest_sample_time`` are nan when none exists; then
    ``best_accuracy_reason`` and ``sample_time_reason`` say why (the report prints
    the sentence, never nan).
    """

    feasible: bool
    best: Candidate
    spec: Spec
    design: object = None
    binding: str = ""
    best_accuracy: float = math.nan
    longest_sample_time: float = math.nan
    tradeoff: list = field(default_factory=list)
    evaluations: int = 0
    best_accuracy_reason: str = ""
    sample_time_reason: str = ""
    runner_up: Candidate | None = None
    runner_up_spec: Spec | None = None
    sim: closed_loop.SimCheck | None = None
    runner_up_sim: closed_loop.SimCheck | None = None
    rejected: list = field(default_factory=list)     # (values, reason) of finalists
    cpu: CpuBudget | None = None
    searched: tuple = ()
    kept: tuple = ()
    notes: list = field(default_factory=list)
    generations: int = 0
    seconds: float = 0.0
    search_best: Candidate | None = None
    """The search's best point as the coarse search evaluated it (``best`` holds the
    margins of the full design once a finalist was proved)."""


def _key(x) -> tuple:
    """The cache key of a candidate point."""
    return tuple(np.round(np.asarray(x, float), 12))


def _search(ctx: Context, objective, seed, maxiter, popsize, progress, label, workers=1):
    history: list = []
    best = [math.inf, math.inf]          # best objective: now, at the last improvement
    stall = [0]

    def f(x):
        c = objective(x)
        history.append(c[1])
        best[0] = min(best[0], c[0])
        return c[0]

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=maxiter, desc=label, unit="gen", leave=False)

    def cb(xk, convergence=0.0):
        if bar is not None:
            bar.update(1)
            bar.set_postfix(margin=f"{-best[0]:+.3f}")
        if best[1] - best[0] > STALL_TOL:
            best[1], stall[0] = best[0], 0
        else:
            stall[0] += 1
        return stall[0] >= PATIENCE

    res = differential_evolution(f, ctx.space.bounds(), seed=seed, maxiter=maxiter,
                                 popsize=popsize, tol=1e-6, polish=False, init="sobol",
                                 updating="deferred", workers=workers, callback=cb)
    if bar is not None:
        bar.close()
    return res, history


def tune(spec: Spec, accuracy: float, rate: float | None = None, u_max: float | None = None,
         seed: int = 0, maxiter: int = 25, popsize: int = 8, progress: bool = False,
         scheduler: str | None = None, verify: bool = True,
         initial_error: float | None = None, cpu: str | None = None,
         clock: float | None = None, finalists: int = 4) -> TuneResult:
    """Search for a design meeting every constraint with the largest smallest margin.

    Parameters
    ----------
    spec : Spec
    accuracy : float
        E, the wanted guaranteed final |e_1|.
    rate, u_max : float, optional
        R (minimum λ_V) and U (limit on |α_a| along the reference, and on the simulated
        |u| of the finalists).
    seed : int
        Seed of the (deterministic) search.
    maxiter, popsize : int
        Generations (at most; the search stops earlier when the margin stalls) and the
        population per searched knob of the differential evolution.
    progress : bool
        A tqdm progress bar per search pass.
    scheduler : str, optional
        A Dask scheduler address: each generation's candidates are designed on that
        cluster (:class:`dcarc_gen.verify.cluster.TuneMap`), the search itself runs here
        and takes the same steps as without it.
    verify : bool
        Simulate the finalists in closed loop (:mod:`dcarc_gen.tune.verify`).
    initial_error : float, optional
        The worst-case initial error on x_1 of the corner runs.
    cpu, clock : str and float, optional
        ``cortex-m4`` or ``cortex-m0plus`` and its clock [Hz]: the step's emulated cycles
        must fit 50 % of the sample time.
    finalists : int
        Distinct feasible candidates proved and simulated at most.

    Returns
    -------
    TuneResult
    """
    if not (accuracy > 0 and math.isfinite(accuracy)):
        raise ValueError(f"accuracy must be a positive finite number, got {accuracy!r}")
    if (cpu is None) != (clock is None):
        raise ValueError("cpu and clock go together")
    start = time.perf_counter()
    ctx = context(spec, initial_error=initial_error)
    cache: dict = {}
    workers = None
    if scheduler is not None:
        from dcarc_gen.verify.cluster import TuneMap

        workers = TuneMap(scheduler, _Evaluate(spec, accuracy, rate, u_max, initial_error),
                          _key, cache)
    try:
        out = _tune(ctx, accuracy, rate, u_max, seed, maxiter, popsize, progress, cache,
                    workers or 1, verify, initial_error, cpu, clock, finalists)
    finally:
        if workers is not None:
            workers.close()
    out.seconds = time.perf_counter() - start
    return out


def _tune(ctx, accuracy, rate, u_max, seed, maxiter, popsize, progress, cache, workers,
          verify, initial_error, cpu, clock, finalists) -> TuneResult:
    spec = ctx.spec

    def ev(x):
        key = _key(x)
        if key not in cache:
            cache[key] = evaluate_in(ctx, x, accuracy, rate, u_max)
        return cache[key]

    res, hist = _search(ctx, lambda x: (-ev(x).worst, ev(x)), seed, maxiter, popsize,
                        progress, "tune", workers)
    best = ev(res.x)
    out = TuneResult(feasible=False, best=best, spec=knobs.candidate(spec, ctx.space,
                                                                     res.x)[0],
                     searched=tuple(ctx.space.names), kept=ctx.space.kept,
                     generations=int(res.nit), search_best=best)
    out.notes = list(best.notes)
    if best.worst >= 0:
        _finish(ctx, out, list(cache.values()), accuracy, rate, u_max, verify, initial_error,
                cpu, clock, finalists)
    out.evaluations = len(cache)
    out.tradeoff = _tradeoff(list(cache.values()), spec.controller.sample_time)
    if not out.feasible:
        if not out.binding:
            out.binding = best.binding
        if out.binding not in ("cpu", "simulation"):
            _why_not(ctx, out, ev, cache, seed, maxiter, popsize, progress, workers, accuracy)
    return out


def final_design(ctx: Context, x, full) -> tuple[Spec, Design]:
    """The tuned spec of ``x`` (limits as given, Q_ξ written out when scaled) and its full
    design."""
    spec, q_scale = knobs.candidate(ctx.spec, ctx.space, x, enforce=True)
    if q_scale != 1.0:
        d = make_design(spec, replace(DesignOptions(), q_scale=q_scale), full)
        ctrl = spec.controller.model_copy(update={"Q_xi": float(d.lin.Q_xi[0, 0])})
        spec = spec.model_copy(update={"controller": ctrl})
        spec._source_map = source_map(ctx.spec)
    return spec, make_design(spec, None, full)


def _distinct(ctx: Context, cands: list[Candidate], k: int) -> list[Candidate]:
    """The best feasible candidates, each at least DISTINCT from the ones before."""
    lo = np.array([a.lo for a in ctx.space.axes])
    width = np.maximum(np.array([a.hi - a.lo for a in ctx.space.axes]), 1e-12)
    chosen: list[Candidate] = []
    for c in sorted((c for c in cands if c.worst >= 0), key=lambda c: -c.worst):
        z = (c.x - lo) / width
        if all(np.linalg.norm(z - (o.x - lo) / width) >= DISTINCT for o in chosen):
            chosen.append(c)
            if len(chosen) == k:
                break
    return chosen


def _finish(ctx, out: TuneResult, cands, accuracy, rate, u_max, verify, initial_error,
            cpu, clock, finalists) -> None:
    """Prove, budget and simulate the finalists (module docstring, steps 2–4)."""
    full = fixed_part(ctx.spec, DesignOptions())
    for c in _distinct(ctx, cands, finalists):
        values = ctx.space.values(c.x)
        try:
            spec, d = final_design(ctx, c.x, full)
        except DcarcError as exc:
            out.rejected.append((values, f"full design refused: {exc}"))
            continue
        margins, notes = margins_of(d, ctx, c.x, accuracy, rate, u_max)
        proved = Candidate(c.x, margins, d.e1_final_bound, c.gain, d.lambda_V, notes)
        if proved.worst < 0 or not d.certified:
            bad = [ln for ln in d.certificate if "NOT" in ln]
            why = f"margin '{proved.binding}' {proved.margins[proved.binding]:+.3f}" \
                if proved.worst < 0 else "not CERTIFIED" + (f" ({bad[0]})" if bad else "")
            out.rejected.append((values, f"full design: {why}"))
            continue
        if cpu is not None and out.cpu is None:
            out.cpu = cpu_budget(d, cpu, clock)
            if not out.cpu.fits:
                out.binding = "cpu"
                out.best, out.spec = proved, spec
                out.sample_time_reason = (
                    f"the step needs ≈ {out.cpu.cycles:.0f} cycles on the {cpu}: at "
                    f"{clock / 1e6:g} MHz with a 50 % budget the sample time must be at "
                    f"least {1.0 / cast(float, out.cpu.fastest_rate):.3g} s")
                return
        sim = closed_loop.check(d, u_max, initial_error) if verify else None
        if sim is not None and not sim.passed:
            out.rejected.append((values, f"closed loop: {sim.reason}"))
            if not out.feasible and out.sim is None:
                out.sim = sim
            continue
        if not out.feasible:
            out.feasible, out.best, out.spec, out.design = True, proved, spec, d
            out.sim, out.notes = sim, notes
            continue
        out.runner_up, out.runner_up_spec, out.runner_up_sim = proved, spec, sim
        return
    if not out.feasible and out.rejected:
        out.binding = "simulation" if any(r.startswith("closed loop") for _, r in
                                          out.rejected) else "full design"
        out.best_accuracy_reason = out.sample_time_reason = (
            "every certified finalist was rejected (" + out.rejected[0][1] + ")")


def _why_not(ctx, out: TuneResult, ev, cache, seed, maxiter, popsize, progress, workers,
             accuracy) -> None:
    """The best accuracy at this T and the longest T that reaches E, or why none exists."""
    T = ctx.spec.controller.sample_time

    def others_ok(c, skip):
        return all(v >= 0 for k, v in c.margins.items() if k not in skip)

    def acc_obj(x):
        c = ev(x)
        pen = sum(min(v, 0.0) for k, v in c.margins.items() if k != "accuracy")
        return (math.log(c.e1) if math.isfinite(c.e1) else 50.0) - PENALTY * pen, c

    r2, _ = _search(ctx, acc_obj, seed + 1, maxiter, popsize, progress, "accuracy", workers)
    c2 = ev(r2.x)
    ok2 = [c for c in cache.values() if others_ok(c, {"accuracy"}) and math.isfinite(c.e1)]
    if ok2:
        out.best_accuracy = min(c.e1 for c in ok2)
    else:
        rest = {k: v for k, v in c2.margins.items() if k != "accuracy"} or c2.margins
        worst = min(rest, key=rest.__getitem__)
        out.best_accuracy_reason = (
            f"no searched design meets the other constraints at T = {T:g} s (closest: "
            f"'{worst}' at margin {rest[worst]:+.3f})")

    def gain_obj(x):
        c = ev(x)
        pen = sum(min(v, 0.0) for k, v in c.margins.items()
                  if k not in ("gain_T", "sampled"))
        return (math.log(c.gain) if math.isfinite(c.gain) else 50.0) - PENALTY * pen, c

    r3, _ = _search(ctx, gain_obj, seed + 2, maxiter, popsize, progress, "sample time",
                    workers)
    c3 = ev(r3.x)
    ok3 = [c for c in cache.values() if others_ok(c, {"gain_T", "sampled"})
           and math.isfinite(c.gain) and c.gain > 0]
    if ok3:
        out.longest_sample_time = GAIN_T_LIMIT / min(c.gain for c in ok3) * T_SAFETY
    else:
        skip = {"gain_T", "sampled"}
        bad = min((k for k in c3.margins if k not in skip), key=c3.margins.get,
                  default="design")
        out.sample_time_reason = (
            f"no searched design reaches |e_1| ≤ {accuracy:g} at any sample time: even "
            f"without the sampled-loop limits '{bad}' stays unmet (margin "
            f"{c3.margins.get(bad, math.nan):+.3f}): " + _limited_by(ctx.spec, ctx.space))


def _limited_by(spec: Spec, sp: knobs.Space) -> str:
    """What holds the guaranteed bound when a shorter T does not help."""
    held = [k for k in sp.kept if k not in ("gamma", "k_su")]
    c = spec.controller
    if "k_su" in sp.kept:
        held.append(f"k_su = {c.backstepping.k_su:g} (a constant; tune: {{free: [k_su]}} "
                    "uses auto, the gain of [55])")
    if held:
        return ("the bound is held by what the spec keeps as given: " + ", ".join(held) +
                " (list them under tune: free to search them)")
    return ("the bound ε/λ_V is limited by the plant's uncertainty (δ, the θ box) and the "
            "domain, not by T")


def _tradeoff(cands, T) -> list:
    """Best certified accuracy among the evaluated designs at several sample times."""
    rows = []
    for f in (0.25, 0.5, 1.0, 2.0, 4.0):
        Ti = T * f
        ok = [c.e1 for c in cands if math.isfinite(c.gain) and c.gain * Ti <= GAIN_T_LIMIT
              and all(v >= 0 for k, v in c.margins.items()
                      if k not in ("accuracy", "gain_T", "sampled"))]
        rows.append((Ti, min(ok) if ok else math.nan))
    return rows
