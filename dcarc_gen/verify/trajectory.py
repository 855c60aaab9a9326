"""A scenario's own trajectory for a reference-envelope design (theory §9).

An envelope controller has no reference of its own: each scenario brings y_d(t)
(``scenarios[].reference``), differentiated symbolically as often as the law
needs, and the run uses a copy of the design whose ``functions["reference"]``
is that trajectory (what the simulators and the metrics read). Before the run
the trajectory is checked against the envelope over the scenario's duration:
first sampled (a readable counter-example), then decided by interval branch and
bound; a derivative that leaves, or cannot be proved to stay, is a violation of
the scenario (the run is flagged, with the time and the derivative). The bounds are
closed up to :data:`ENVELOPE_RTOL` of the axis's magnitude (plus a few ulps), so that a
trajectory touching a bound, such as ``0.15*sin(t)`` in [-0.15, 0.15], is proved inside
despite the outward rounding of the interval arithmetic. A derivative that is not finite
somewhere in the run (``sqrt(t)`` at t = 0) is refused before the run, at the
scenario's ``reference``.
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np

from dcarc_gen.design import proofs
from dcarc_gen.design.pipeline import Design
from dcarc_gen.errors import SpecError
from dcarc_gen.spec.envelope import axis_name
from dcarc_gen.spec.expressions import NONSMOOTH, ExpressionError, parse_expression, to_casadi
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.spec.schema import source_map

CHECK_SAMPLES = 2001   # samples of the duration before the interval proof
ENVELOPE_RTOL = 1e-9   # a bound is met when exceeded by less than this of the axis's size
ENVELOPE_ULPS = 4      # plus this many units in the last place of that size


def envelope_tolerance(lo: float, hi: float) -> float:
    """How far a trajectory may exceed the envelope axis [lo, hi] and still count as
    inside: ENVELOPE_RTOL·s + ENVELOPE_ULPS·ulp(s), s = max(|lo|, |hi|) (the rounding
    of the interval proof, not a margin of the design)."""
    size = max(abs(lo), abs(hi))
    return ENVELOPE_RTOL * size + ENVELOPE_ULPS * math.ulp(size)


def scenario_error(design: Design, sc: Scenario, path: tuple, message: str,
                   index: int | None = None) -> SpecError:
    """A SpecError at ``scenarios[i].<path>`` with the file and line of the spec's own
    scenario ``sc`` (found there, or at ``index`` when given); at
    ``scenarios.<name>.<path>`` for a scenario the spec does not hold (built in code, or
    from a scenario file)."""
    own = list(getattr(design.spec, "scenarios", None) or [])
    if index is None:
        index = next((i for i, s in enumerate(own) if s is sc), None)
    if index is None:
        index = next((i for i, s in enumerate(own) if s == sc), None)
    if index is None:
        return SpecError(("scenarios", sc.name) + tuple(path), message)
    return source_map(design.spec).error(("scenarios", index) + tuple(path), message)


def trajectory_function(design: Design, text, where: tuple = ("scenarios",)) -> ca.Function:
    """``t -> (y_d, …, y_d^(NYD-1))`` of a scenario's trajectory expression."""
    try:
        e = parse_expression(text, {"t"})
    except ExpressionError as exc:
        raise SpecError(where + ("reference",), str(exc)) from None
    rough = e.functions & NONSMOOTH
    if rough:
        raise SpecError(where + ("reference",), f"the trajectory uses "
                        f"{', '.join(sorted(rough))}, which is not smooth; the law needs its "
                        f"derivatives up to y_d^({design.nyd - 1})")
    t = ca.SX.sym("t")
    yd = [ca.densify(ca.SX(to_casadi(e, {"t": t})))]
    for _ in range(design.nyd - 1):
        yd.append(ca.densify(ca.jacobian(yd[-1], t)))
    return ca.Function("reference", [t], [ca.vertcat(*yd)], ["t"], ["yd"])


def for_scenario(design: Design, sc: Scenario, index: int | None = None) -> Design:
    """The design a scenario runs: over an envelope, a copy whose reference is the
    scenario's trajectory; the design itself otherwise. ``index``: its place in the
    spec's ``scenarios`` (default: looked up there).

    Raises
    ------
    SpecError
        At the scenario's ``reference`` (its file and line for the spec's own
        scenarios): none given, not a trajectory, not smooth, or a derivative the law
        needs that is not finite somewhere in [0, duration].
    """
    if design.model.envelope is None:
        return design
    if sc.reference is None:
        raise scenario_error(design, sc, ("reference",), "the spec's reference is an "
                             "envelope: every scenario must bring its own trajectory "
                             "(reference: <expression of t>, inside the envelope)", index)
    try:
        f = trajectory_function(design, sc.reference, ())
    except SpecError as exc:
        raise scenario_error(design, sc, exc.path, exc.message, index) from None
    problem = not_finite(f, sc.duration)
    if problem is not None:
        raise scenario_error(design, sc, ("reference",), problem, index)
    return dataclasses.replace(design, functions={**design.functions, "reference": f})


def not_finite(f: ca.Function, duration: float) -> str | None:
    """The first derivative of the trajectory ``f`` (the law's y_d … y_d^(NYD-1)) that
    is not finite at a sample of [0, duration], as a message; None when all are."""
    ts = np.linspace(0.0, duration, CHECK_SAMPLES)
    vals = np.array(f.map(ts.size)(ca.DM(ts).T), dtype=float)
    bad = ~np.isfinite(vals)
    if not bad.any():
        return None
    rows = np.nonzero(bad.any(axis=1))[0]
    k = int(rows[0])
    j = int(np.argmax(bad[k]))
    return (f"the trajectory's {axis_name(k)} is not finite at t = {ts[j]:.6g} s "
            f"({vals[k, j]}); the law needs y_d … {axis_name(vals.shape[0] - 1)} finite "
            f"over the whole run [0, {duration:g}] s")


def envelope_violations(design: Design, duration: float) -> list[str]:
    """Where the run's trajectory (``design.functions["reference"]``) leaves the envelope
    over t in [0, duration]: one line per derivative (time and value), or the derivative
    that could not be proved to stay inside."""
    env = design.model.envelope
    if env is None:
        return []
    f = design.functions["reference"]
    ts = np.linspace(0.0, duration, CHECK_SAMPLES)
    vals = np.array(f.map(ts.size)(ca.DM(ts).T), dtype=float)
    t = f.sx_in(0)
    yd = f.call([t])[0]
    out: list[str] = []
    for k, (lo, hi) in enumerate(env):
        name = axis_name(k)
        row = vals[k]
        tol = envelope_tolerance(lo, hi)
        j = int(np.argmax(np.maximum(row - hi, lo - row)))
        if not np.isfinite(row[j]) or row[j] < lo - tol or row[j] > hi + tol:
            out.append(_leaves(name, float(row[j]), float(ts[j]), lo, hi))
            continue
        box = {"t": (0.0, float(duration))}
        for m, side in ((proofs.maximum(yd[k], [("t", t)], box, limit=hi + tol),
                         f"≤ {hi:g}"),
                        (proofs.minimum(yd[k], [("t", t)], box, limit=lo - tol),
                         f"≥ {lo:g}")):
            if m.status == "refuted":
                at = float(m.at.get("t", 0.0))
                out.append(_leaves(name, float(f(at)[k]), at, lo, hi))
                break
            if m.status == "undecided":
                out.append(f"could not prove that the trajectory's {name} stays {side} "
                           f"over t in [0, {duration:g}] ({m.boxes} interval boxes)")
                break
    return out


def _leaves(name: str, value: float, at: float, lo: float, hi: float) -> str:
    """A refutation: the value with the digits that show the excess, and the excess
    (absolute and relative to the bound)."""
    if not math.isfinite(value):
        return (f"the trajectory leaves the envelope: {name} = {value} at t = {at:.6g} s, "
                f"outside [{lo:g}, {hi:g}]")
    bound = hi if value > hi else lo
    excess = abs(value - bound)
    rel = f", {excess / abs(bound):.3g} of the bound" if bound != 0 else ""
    return (f"the trajectory leaves the envelope: {name} = {value:.10g} at t = {at:.6g} s, "
            f"outside [{lo:g}, {hi:g}] by {excess:.3g}{rel}")
