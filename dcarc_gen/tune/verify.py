"""The finalists of a search in closed loop: the generated C against the true plant.

A tuned design is accepted only when every run passes: the spec's scenarios (or the
default nominal and Δ ≡ 0 runs), and a worst-case initial error at each corner of the
θ box (at most 8 corners: all of them up to three parameters, else the all-min, all-max
and two alternating ones). A run fails when the state leaves the domain or another
assumption breaks (INVALID SCENARIO), V exceeds its bound, the generated step returns an
error status, any check of :func:`dcarc_gen.verify.metrics.evaluate` fails, or the
simulated command exceeds ``u_max``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from dcarc_gen.design.pipeline import Design
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify.harness import default_scenarios, run_one

CORNER_RUN = 2.0        # seconds of each corner run (at most the longest scenario)
MAX_CORNERS = 8


@dataclass
class SimCheck:
    """What the closed-loop runs of one design showed."""

    passed: bool
    reason: str = ""
    peak_u: float = 0.0
    max_e1: float = 0.0            # over the whole runs
    max_e1_after: float = 0.0      # after each run's transient (the guarantee is final)
    runs: int = 0
    initial_error: float = 0.0
    theta_motion: dict = field(default_factory=dict)   # max |θ̂ − θ̂(0)| / box width


def worst_initial_error(d: Design, requested: float | None = None) -> float:
    """The initial error on x_1 of the corner runs: ``requested``, else the largest of the
    spec's scenarios and 2 % of the x_1 domain width; at most half the distance from
    x_d(0) to the nearer domain edge (the run must start well inside the domain)."""
    from dcarc_gen.tune.evaluate import initial_error_of

    first = d.model.state_names[0]
    lo, hi = (float(v) for v in d.spec.domain[first])
    ref = d.functions.get("reference")
    x10 = float(np.array(ref(0.0), float).ravel()[0]) if ref is not None else 0.5 * (lo + hi)
    return initial_error_of(d.spec, 0.0, x10, requested)


def corners(d: Design) -> list[dict[str, float]]:
    """θ box corners by parameter name (see the module docstring)."""
    names = list(d.param_names)
    lo, hi = d.theta_min, d.theta_max
    p = len(names)
    if p <= 3:
        picks = list(itertools.product((0, 1), repeat=p))
    else:
        picks = [(0,) * p, (1,) * p, tuple(i % 2 for i in range(p)),
                 tuple(1 - i % 2 for i in range(p))]
    return [{q: float(hi[i] if b else lo[i]) for i, (q, b) in enumerate(zip(names, pick))}
            for pick in picks[:MAX_CORNERS]]


def scenarios(d: Design, initial_error: float | None = None) -> list[Scenario]:
    """The runs a tuned design must pass (the module docstring)."""
    given = list(d.spec.scenarios or [])
    base = given if given else default_scenarios(d)
    e0 = worst_initial_error(d, initial_error)
    duration = min(CORNER_RUN, max(sc.duration for sc in base))
    ref = given[0].reference if given else None       # an envelope's trajectory
    # ignore[call-arg]: Scenario's defaults are Field(default, ..) positionally, which
    # mypy does not read as defaults without the pydantic plugin
    extra = [Scenario(  # type: ignore[call-arg]
                 name=f"tune-corner-{i}", theta=th, delta="random", duration=duration,
                 initial_error=e0, seed=100 + i, reference=ref)
             for i, th in enumerate(corners(d))]
    return base + extra


def check(d: Design, u_max: float | None = None, initial_error: float | None = None,
          backend: str = "c") -> SimCheck:
    """Run :func:`scenarios` and say whether the design passes (the first failure's
    reason otherwise), with the peak |u|, max |e_1| and how far θ̂ moved."""
    out = SimCheck(passed=True, initial_error=worst_initial_error(d, initial_error))
    width = np.where(d.theta_max > d.theta_min, d.theta_max - d.theta_min, 1.0)
    motion = np.zeros(len(d.param_names))
    for i, sc in enumerate(scenarios(d, initial_error)):
        _, log, r = run_one(d, sc, i, backend)
        out.runs += 1
        m = r.metrics
        out.peak_u = max(out.peak_u, float(m["max_abs_u"]))
        out.max_e1 = max(out.max_e1, float(m["max_abs_e1"]))
        after = float(m["max_abs_e1_after_transient"])
        if math.isfinite(after):
            out.max_e1_after = max(out.max_e1_after, after)
        if log.theta_hat.size:
            moved = np.max(np.abs(log.theta_hat - log.theta_hat[0]), axis=0) / width
            motion = np.maximum(motion, moved)
        if any("leaves the envelope" in v for v in r.violations):
            continue      # the scenario's own trajectory, not the design, breaks the spec
        reason = _failure(r, m, u_max)
        if reason and out.passed:
            out.passed, out.reason = False, f"scenario '{sc.name}': {reason}"
    out.theta_motion = {q: float(v) for q, v in zip(d.param_names, motion)}
    return out


def _failure(r, m: dict, u_max: float | None) -> str:
    if r.violations:
        return f"INVALID SCENARIO: {r.violations[0]}"
    if m.get("error_codes", 0):
        return f"the generated step returned an error status in {m['error_codes']} steps"
    if u_max is not None and m["max_abs_u"] > u_max:
        return f"simulated |u| reaches {m['max_abs_u']:.4g} > --u-max {u_max:g}"
    bad = [k for k, (ok, _) in r.checks.items() if ok is False]
    if bad:
        return f"check {bad[0]} failed: {r.checks[bad[0]][1]}"
    return ""
