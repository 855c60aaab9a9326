"""Gain tuning for a stated accuracy: certified by the theorem, stable when sampled.

``dcarc-gen tune SPEC --accuracy E`` searches the poles of G_ξ (a magnitude ω
and a spread r: distinct real poles −ω, −ωr, −ωr², …), k_ξ and ε with scipy's
differential evolution (seeded, deterministic; with ``scheduler`` each generation's
candidates are designed on a Dask cluster, the same steps) over a
bounded log-space box, for a design that meets all at once:

* ``accuracy``: the guaranteed final |e_1| of Theorem 3 (Theorem 4 with input
  dynamics), √(2 (ε_V/λ_V) cᵀW⁻¹c) with W = blkdiag(P_ξ, 1) and c the e_1 row
  of C_e, i.e. the tight bound through P_ξ⁻¹, at most E;
* ``rate``: λ_V ≥ R (when given);
* ``gain_T``: (total gain on ξ)·T ≤ 0.5 (and on z_u with input dynamics; divided by
  θ_0,min with an unknown inertia, whose box tune keeps as given: theory §10);
* ``sampled``: the linearised loop sampled at T (ZOH, the generated C's update
  rules) decays at least half as fast as designed (−ln ρ / T ≥ ½·min rate);
* ``u_max``: |α_a| along the reference for every θ̂ in Ω_θ at most U (when given).

[34] (and [55] with ``k_su: auto``) hold by construction of k_s1. The search
maximises the smallest margin (each a log-ratio, ≥ 0 when met).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import differential_evolution

from dcarc_gen.design import sampled_check as sampled
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.design.pipeline import design as make_design
from dcarc_gen.errors import DcarcError, SpecError
from dcarc_gen.spec.schema import Spec, source_map

FAIL = -20.0  # margin of a design that cannot be built
GAIN_T_LIMIT = 0.5     # the searched designs keep (total gain)·T at most this
POLE_T_LIMIT = 0.1     # and the fastest pole (and k_ξ) at most this / T
SAMPLED_DECAY = 0.5    # the sampled loop decays at least this × the designed rate
T_SAFETY = 0.9         # the longest workable sample time is reported with this margin
SEARCH_OPTIONS = DesignOptions.coarse()  # candidates are designed on coarse grids


@dataclass
class Candidate:
    x: np.ndarray
    margins: dict
    e1: float
    gain: float          # max loop gain (ξ, and z_u with input dynamics; ÷ θ_0,min)
    lambda_V: float

    @property
    def worst(self) -> float:
        return min(self.margins.values())

    @property
    def binding(self) -> str:
        return min(self.margins, key=self.margins.get)


@dataclass
class TuneResult:
    """What ``tune`` found (``feasible``) or why nothing exists."""

    feasible: bool
    best: Candidate
    spec: Spec
    design: object = None
    binding: str = ""
    best_accuracy: float = math.nan
    longest_sample_time: float = math.nan
    tradeoff: list = field(default_factory=list)
    evaluations: int = 0


def _m(spec: Spec) -> int:
    comp = spec.controller.compensator
    if comp == "none":
        nc = 0
    elif comp == "integral":
        nc = 1
    else:
        nc = 1 if comp.type == "integral" else len(np.atleast_2d(np.array(comp.A_c, float)))
    return spec.n - 1 + nc


def bounds(spec: Spec) -> list:
    """The search box (log10 for ω, k_ξ, ε)."""
    T = spec.controller.sample_time
    b = []
    if _m(spec):
        b.append((math.log10(0.5), math.log10(POLE_T_LIMIT / T)))  # ω: |p|·T ≤ 0.1
        if _m(spec) > 1:
            b.append((1.1, 2.5))                              # pole spread r
    b.append((math.log10(0.5), math.log10(POLE_T_LIMIT / T)))  # k_ξ
    b.append((-9.0, 2.0))                                     # ε
    return b


def candidate_spec(spec: Spec, x) -> Spec:
    x = list(x)
    c = spec.controller
    upd = {}
    m = _m(spec)
    if m:
        w = 10 ** x.pop(0)
        r = x.pop(0) if m > 1 else 1.0
        upd["poles"] = [float(-w * r ** i) for i in range(m)]
        upd["l"] = None
    upd["k_xi"] = float(10 ** x.pop(0))
    upd["epsilon"] = float(10 ** x.pop(0))
    if isinstance(c.compensator, str) or c.compensator.type == "integral":
        comp = c.compensator
        if not isinstance(comp, str):
            comp = comp.model_copy(update={"k_I": None})
        upd["compensator"] = comp
    upd["limits"] = c.limits.model_copy(update={"enforce": False})
    ctrl = c.model_copy(update=upd)
    new = spec.model_copy(update={"controller": ctrl})
    new._source_map = source_map(spec)
    return new


def evaluate(spec: Spec, x, accuracy, rate, u_max,
             options: DesignOptions = SEARCH_OPTIONS) -> Candidate:
    try:
        d = make_design(candidate_spec(spec, x), options)
    except DcarcError:
        return Candidate(np.array(x), {"design": FAIL}, math.inf, math.inf, 0.0)
    T = spec.controller.sample_time
    gain = d.gains.gain_total[1] * d.stages[0].gain_scale   # ÷ θ_0,min (theory §10)
    rho = d.gains.rho_at_max
    gT = d.gains.gain_T
    for stage in d.stages[1:]:
        assert stage.gains is not None
        gain = max(gain, stage.gains.gain_total[1] * stage.gain_scale)
        gT = max(gT, stage.gains.gain_T)
        rho = max(rho, stage.gains.rho_at_max)
    margins = {"accuracy": math.log(accuracy / d.e1_final_bound),
               "gain_T": math.log(GAIN_T_LIMIT / max(gT, 1e-300))}
    slow = sampled.slowest_rate(d.spec, d.lin)
    dec = sampled.decay_rate(rho, T)
    margins["sampled"] = math.log(max(dec, 1e-300) / (SAMPLED_DECAY * slow)) if rho < 1 \
        else FAIL
    if rate is not None:
        margins["rate"] = math.log(d.lambda_V / rate)
    if u_max is not None:
        lo, hi = sampled.feedforward_range(d.spec, d.model, d.adaptation,
                                           DesignOptions().feedforward_samples)
        margins["u_max"] = math.log(u_max / max(abs(lo), abs(hi), 1e-300))
    return Candidate(np.array(x), margins, d.e1_final_bound, gain, d.lambda_V)


def _search(spec, objective, seed, maxiter, popsize, progress, label, workers=1):
    history: list = []

    def f(x):
        c = objective(x)
        history.append(c[1])
        return c[0]

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=maxiter, desc=label, unit="gen", leave=False)

    def cb(xk, convergence=0.0):
        if bar is not None:
            bar.update(1)
        return False

    res = differential_evolution(f, bounds(spec), seed=seed, maxiter=maxiter, popsize=popsize,
                                 tol=1e-6, polish=False, init="sobol", updating="deferred",
                                 workers=workers, callback=cb)
    if bar is not None:
        bar.close()
    return res, history


def tune(spec: Spec, accuracy: float, rate: float | None = None, u_max: float | None = None,
         seed: int = 0, maxiter: int = 25, popsize: int = 8, progress: bool = False,
         scheduler: str | None = None) -> TuneResult:
    """Search for a design meeting every constraint with the largest smallest margin.

    Parameters
    ----------
    spec : Spec
    accuracy : float
        E, the wanted guaranteed final |e_1|.
    rate, u_max : float, optional
        R (minimum λ_V) and U (limit on |u| along the reference).
    seed : int
        Seed of the (deterministic) search.
    scheduler : str, optional
        A Dask scheduler address: each generation's candidates are designed on that
        cluster (:class:`dcarc_gen.verify.cluster.TuneMap`), the search itself runs here
        and takes the same steps as without it.

    Returns
    -------
    TuneResult
    """
    if not (accuracy > 0 and math.isfinite(accuracy)):
        raise ValueError(f"accuracy must be a positive finite number, got {accuracy!r}")
    cache: dict = {}
    workers = None
    if scheduler is not None:
        from dcarc_gen.verify.cluster import TuneMap

        workers = TuneMap(scheduler, _Evaluate(spec, accuracy, rate, u_max), _key, cache)
    try:
        return _tune(spec, accuracy, rate, u_max, seed, maxiter, popsize, progress, cache,
                     workers or 1)
    finally:
        if workers is not None:
            workers.close()


def _key(x) -> tuple:
    """The cache key of a candidate point."""
    return tuple(np.round(np.asarray(x, float), 12))


@dataclass(frozen=True)
class _Evaluate:
    """``evaluate`` with the search's fixed arguments: a picklable one-argument function."""

    spec: Spec
    accuracy: float
    rate: float | None
    u_max: float | None

    def __call__(self, x) -> Candidate:
        return evaluate(self.spec, x, self.accuracy, self.rate, self.u_max)


def _tune(spec, accuracy, rate, u_max, seed, maxiter, popsize, progress, cache, workers
          ) -> TuneResult:
    def ev(x):
        key = _key(x)
        if key not in cache:
            cache[key] = evaluate(spec, x, accuracy, rate, u_max)
        return cache[key]

    res, hist = _search(spec, lambda x: (-ev(x).worst, ev(x)), seed, maxiter, popsize,
                        progress, "tune", workers)
    best = ev(res.x)
    out = TuneResult(feasible=best.worst >= 0, best=best, spec=candidate_spec(spec, res.x),
                     evaluations=len(cache))
    out.tradeoff = _tradeoff(list(cache.values()), spec.controller.sample_time, accuracy)
    if not out.feasible:
        out.binding = best.binding

        def others_ok(c, skip):
            return all(v >= 0 for k, v in c.margins.items() if k not in skip)

        # the best accuracy reachable at this sample time: minimise e_1 subject to the rest
        def acc_obj(x):
            c = ev(x)
            pen = sum(min(v, 0.0) for k, v in c.margins.items() if k != "accuracy")
            return (math.log(c.e1) if math.isfinite(c.e1) else 50.0) - 10 * pen, c

        r2, _ = _search(spec, acc_obj, seed + 1, maxiter, popsize, progress, "accuracy",
                        workers)
        c2 = ev(r2.x)
        out.best_accuracy = c2.e1 if others_ok(c2, {"accuracy"}) else math.nan

        # the longest T at which E is reachable: the smallest total gain meeting E
        def gain_obj(x):
            c = ev(x)
            pen = sum(min(v, 0.0) for k, v in c.margins.items()
                      if k not in ("gain_T", "sampled"))
            return (math.log(c.gain) if math.isfinite(c.gain) else 50.0) - 10 * pen, c

        r3, _ = _search(spec, gain_obj, seed + 2, maxiter, popsize, progress, "sample time",
                        workers)
        c3 = ev(r3.x)
        if others_ok(c3, {"gain_T", "sampled"}) and math.isfinite(c3.gain):
            out.longest_sample_time = GAIN_T_LIMIT / c3.gain * T_SAFETY
    if out.feasible:
        final = candidate_spec(spec, res.x)
        final_ctrl = final.controller.model_copy(update={"limits": spec.controller.limits})
        final = final.model_copy(update={"controller": final_ctrl})
        final._source_map = source_map(spec)
        out.spec = final
        out.design = make_design(final)
    return out


def _tradeoff(cands, T, accuracy) -> list:
    """Best certified accuracy among the evaluated designs at several sample times."""
    rows = []
    for f in (0.25, 0.5, 1.0, 2.0, 4.0):
        Ti = T * f
        ok = [c.e1 for c in cands if math.isfinite(c.gain) and c.gain * Ti <= GAIN_T_LIMIT
              and all(v >= 0 for k, v in c.margins.items()
                      if k not in ("accuracy", "gain_T", "sampled"))]
        rows.append((Ti, min(ok) if ok else math.nan))
    return rows


def tuned_yaml(original_text: str, result: TuneResult) -> str:
    """The input spec with the tuned values filled in (comments kept by ruamel)."""
    from ruamel.yaml import YAML

    y = YAML(typ="rt")
    y.preserve_quotes = True
    doc = y.load(original_text)
    c = result.spec.controller
    ctrl = doc["controller"]
    if c.poles is not None:
        ctrl["poles"] = [round(float(p), 6) for p in c.poles]
        if "l" in ctrl:
            del ctrl["l"]
    ctrl["k_xi"] = round(float(c.k_xi), 6)
    ctrl["epsilon"] = float(f"{c.epsilon:.6g}")
    comp = ctrl.get("compensator")
    if isinstance(comp, dict) and "k_I" in comp:
        del comp["k_I"]
    buf = io.StringIO()
    y.dump(doc, buf)
    return buf.getvalue()


def report_text(result: TuneResult, accuracy, rate, u_max) -> str:
    b = result.best
    lines = [f"tune: target guaranteed |e_1| ≤ {accuracy:g}" +
             (f", λ_V ≥ {rate:g}" if rate else "") + (f", |u| ≤ {u_max:g}" if u_max else ""),
             f"  {result.evaluations} designs evaluated", "  constraints (margin = log ratio, "
             "≥ 0 when met):"]
    for k, v in sorted(b.margins.items(), key=lambda kv: kv[1]):
        lines.append(f"    {k:10s} {v:+.3f}{'   <- binding' if k == b.binding else ''}")
    c = result.spec.controller
    lines.append(f"  poles {', '.join(f'{p:.4g}' for p in (c.poles or []))}; k_ξ = "
                 f"{c.k_xi:.4g}; ε = {c.epsilon:.4g}; guaranteed |e_1| ≤ {b.e1:.4g}; "
                 f"λ_V = {b.lambda_V:.4g}; total gain{_per_min(result.spec)} {b.gain:.4g}")
    if not result.feasible:
        lines.append(f"  NO DESIGN: the binding constraint is '{result.binding}'")
        lines.append(f"  best guaranteed accuracy at T = {result.spec.controller.sample_time:g}"
                     f" s: {result.best_accuracy:.4g}")
        lines.append(f"  E = {accuracy:g} becomes reachable at sample times up to "
                     f"{result.longest_sample_time:.4g} s")
    lines.append("  trade-off (sample time → best certified accuracy found): " + ", ".join(
        f"{T:.3g} s → {e:.3g}" for T, e in result.tradeoff))
    return "\n".join(lines) + "\n"


def _per_min(spec: Spec) -> str:
    """`` / M_min`` when the gains are divided by the smallest inertia (theory §10)."""
    inertia = spec.plant.inertia
    return "" if inertia is None else f" / {inertia.name}_min"


def tradeoff_plot(result: TuneResult, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    T = [t for t, e in result.tradeoff if math.isfinite(e)]
    E = [e for t, e in result.tradeoff if math.isfinite(e)]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(T, E, "o-")
    ax.set_xlabel("sample time T [s]")
    ax.set_ylabel("best certified |e₁| found")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("accuracy vs sample time")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


__all__ = ["tune", "TuneResult", "tuned_yaml", "report_text", "SpecError"]
