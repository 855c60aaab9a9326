"""A scenario's own trajectory for a reference-envelope design (theory §9).

An envelope controller has no reference of its own: each scenario brings y_d(t)
(``scenarios[].reference``), differentiated symbolically as often as the law
needs, and the run uses a copy of the design whose ``functions["reference"]``
is that trajectory (what the simulators and the metrics read). Before the run
the trajectory is checked against the envelope over the scenario's duration:
first sampled (a readable counter-example), then decided by interval branch and
bound; a derivative that leaves, or cannot be proved to stay, is a violation of
the scenario (the run is flagged, with the time and the derivative).
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from dcarc_gen.design import proofs
from dcarc_gen.design.pipeline import Design
from dcarc_gen.errors import SpecError
from dcarc_gen.spec.envelope import axis_name
from dcarc_gen.spec.expressions import NONSMOOTH, ExpressionError, parse_expression, to_casadi
from dcarc_gen.spec.scenario import Scenario

CHECK_SAMPLES = 2001   # samples of the duration before the interval proof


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
    scenario's trajectory; the design itself otherwise."""
    if design.model.envelope is None:
        return design
    where = ("scenarios",) + ((index,) if index is not None else (sc.name,))
    if sc.reference is None:
        raise SpecError(where + ("reference",), "the spec's reference is an envelope: every "
                        "scenario must bring its own trajectory (reference: <expression of "
                        "t>, inside the envelope)")
    f = trajectory_function(design, sc.reference, where)
    return dataclasses.replace(design, functions={**design.functions, "reference": f})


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
        j = int(np.argmax(np.maximum(row - hi, lo - row)))
        if not np.isfinite(row[j]) or row[j] < lo or row[j] > hi:
            out.append(f"the trajectory leaves the envelope: {name} = {row[j]:.4g} at t = "
                       f"{ts[j]:.4g} s, outside [{lo:g}, {hi:g}]")
            continue
        box = {"t": (0.0, float(duration))}
        for m, side in ((proofs.maximum(yd[k], [("t", t)], box, limit=hi), f"≤ {hi:g}"),
                        (proofs.minimum(yd[k], [("t", t)], box, limit=lo), f"≥ {lo:g}")):
            if m.status == "refuted":
                at = float(m.at.get("t", 0.0))
                out.append(f"the trajectory leaves the envelope: {name} = "
                           f"{float(f(at)[k]):.4g} at t = {at:.4g} s, outside [{lo:g}, {hi:g}]")
                break
            if m.status == "undecided":
                out.append(f"could not prove that the trajectory's {name} stays {side} "
                           f"over t in [0, {duration:g}] ({m.boxes} interval boxes)")
                break
    return out
