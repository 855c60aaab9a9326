"""The design over a trajectory envelope (theory §9).

With ``reference: {envelope: ...}`` the model's y_d^(k) are free symbols
(:class:`~dcarc_gen.design.model.SymbolicModel`), each ranging over its interval
of the envelope. The bounds of the design (δ_φ [23], h [14], k_s1 [34], the gain
ranges, ω_a, the |u| bound, the plausibility limits) are then taken over the
state domain × Ω_θ × the envelope box: a box that contains (x_d(t), y_d^(n)(t))
of every trajectory inside the envelope, so each bound holds along any of them.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca

from dcarc_gen.design import proofs
from dcarc_gen.design.adaptation import Adaptation
from dcarc_gen.design.intervals import Box
from dcarc_gen.design.model import SymbolicModel
from dcarc_gen.design.sampled_check import feedforward_terms
from dcarc_gen.spec.envelope import axis_names

FEEDFORWARD_RTOL = 0.05   # the α_a range is enclosed to 5 % (a warning, not a certificate)
FEEDFORWARD_BOXES = 200


def used_axes(model: SymbolicModel, exprs: Sequence[ca.SX]) -> list[int]:
    """The orders k of the reference derivatives that ``exprs`` depend on (envelope only)."""
    if model.envelope is None:
        return []
    e = ca.vertcat(*[ca.SX(v) for v in exprs])
    return [k for k, y in enumerate(model.yd) if ca.depends_on(e, y)]


def gain_axes(model: SymbolicModel, x: ca.SX, exprs: Sequence[ca.SX]
              ) -> tuple[ca.SX, tuple[str, ...]]:
    """The grid input of a stage's gains and its axis names: x, then (over an envelope)
    the reference derivatives the gains depend on."""
    ks = used_axes(model, exprs)
    names = axis_names(len(model.yd))
    z = ca.vertcat(x, *[model.yd[k] for k in ks]) if ks else x
    return z, tuple(model.state_names) + tuple(names[k] for k in ks)


def envelope_box(model: SymbolicModel) -> tuple[list[tuple[str, ca.SX]], Box]:
    """(axis name, symbol) and the box of the envelope's reference derivatives."""
    syms = model.envelope_symbols()
    box: Box = {name: (float(lo), float(hi))
                for (name, _), (lo, hi) in zip(syms, model.envelope or [])}
    return syms, box


def within_envelope_feedforward(model: SymbolicModel, adaptation: Adaptation,
                      window: tuple[float, float]) -> tuple[float, float]:
    """Proved enclosure of α_a = y_d^(n) − φ_dᵀθ̂ − f_0(x_d) over the envelope × Ω_θ (the
    envelope counterpart of :func:`dcarc_gen.design.sampled_check.feedforward_range`); with
    an unknown inertia α_a = θ̂_0 y_d^(n) − φ_dᵀθ̂ − f_0 over ϑ̂ ∈ Ω_ϑ (theory §10)."""
    th = ca.SX.sym("theta_hat", len(adaptation.names))
    base, psi_d = feedforward_terms(model, adaptation)
    a = base - ca.dot(psi_d, th)
    syms, box = envelope_box(model)
    names = [f"theta_hat.{q}" for q in adaptation.names]
    syms = syms + [("t", model.t)] + [(q, th[j]) for j, q in enumerate(names)]
    box["t"] = window
    box.update({q: (float(lo), float(hi)) for q, lo, hi in
                zip(names, adaptation.theta_min, adaptation.theta_max)})
    hi = proofs.maximum(a, syms, box, rtol=FEEDFORWARD_RTOL, max_boxes=FEEDFORWARD_BOXES)
    lo = proofs.minimum(a, syms, box, rtol=FEEDFORWARD_RTOL, max_boxes=FEEDFORWARD_BOXES)
    return float(lo.upper), float(hi.upper)


def reference_function(model: SymbolicModel) -> ca.Function | None:
    """``t -> (y_d, …, y_d^(k))`` of an expression reference; None over an envelope (the
    caller brings the trajectory)."""
    if model.envelope is not None:
        return None
    return ca.Function("reference", [model.t], [ca.vertcat(*model.yd)], ["t"], ["yd"])


def certificate_lines(model: SymbolicModel) -> list[str]:
    """What the certificate covers over an envelope (nothing to add for an expression)."""
    if model.envelope is None:
        return []
    text = ", ".join(f"{name} in [{lo:g}, {hi:g}]" for name, (lo, hi) in
                     zip(axis_names(len(model.envelope)), model.envelope))
    plant = ca.vertcat(model.phi, model.f0, model.delta)
    when = ("over the time window" if ca.depends_on(plant, model.t) else
            "at every t (the plant does not depend on t)")
    return [f"Reference: an envelope ({text}); every bound is taken over it, so the "
            f"guarantee holds for any trajectory that stays inside it {when}."]
