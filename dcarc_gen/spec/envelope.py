"""Trajectory envelopes: ``reference: {envelope: [[low, high], ...]}`` (theory §9).

Instead of one expression y_d(t), the spec bounds y_d, y_d', …, y_d^(n): the
controller then follows any trajectory of the firmware's planner that stays in
these intervals (over the time window domain.t). The design takes every bound
over the envelope: each derivative is an interval variable of the proofs, named
by :func:`axis_name` (names no state can have, so they share the domain's box).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

Bounds = tuple[float, float]


def axis_name(k: int) -> str:
    """The name of y_d^(k) as an axis of the bounds (``y_d``, ``y_d^(1)``, …)."""
    return "y_d" if k == 0 else f"y_d^({k})"


def axis_names(count: int) -> list[str]:
    """The axis names of y_d .. y_d^(count-1)."""
    return [axis_name(k) for k in range(count)]


def axis_bounds(spec, name: str) -> Bounds:
    """[low, high] of a domain entry, or of an envelope axis (:func:`axis_name`)."""
    if name in spec.domain:
        lo, hi = spec.domain[name]
        return float(lo), float(hi)
    env = spec.reference_envelope
    if env is not None:
        for k, b in enumerate(env):
            if axis_name(k) == name:
                return float(b[0]), float(b[1])
    raise KeyError(name)


def peaks(envelope: Sequence[Bounds]) -> list[float]:
    """max |y_d^(k)| over the envelope, k = 0 .. n."""
    return [max(abs(lo), abs(hi)) for lo, hi in envelope]


def envelope_problem(envelope: Sequence[Bounds], n: int, domain: Mapping[str, Sequence[float]],
                     states: list[str], input_dynamics: bool, magnitude: float):
    """The first problem of an envelope, ``((index,), message)`` or None.

    n+1 intervals with low ≤ high and bounded; y_d^(k) inside the domain of x_{k+1} for
    k < n (x_d must stay in the domain, as for an expression reference); no input
    dynamics (their backstepping law differentiates along the trajectory, y_d^(n+1)).
    """
    if input_dynamics:
        return (), ("an envelope is not available with input dynamics (their backstepping "
                    "law needs y_d^(n+1) along one trajectory); give the reference as an "
                    "expression")
    want = n + 1
    if len(envelope) < want:
        missing = ", ".join(axis_name(k) for k in range(len(envelope), want))
        return (), (f"expected {want} intervals [low, high] (y_d .. y_d^({n}) for a plant of "
                    f"order {n}), got {len(envelope)}: missing {missing}")
    if len(envelope) > want:
        return (want,), (f"expected {want} intervals (y_d .. y_d^({n}) for a plant of order "
                         f"{n}), got {len(envelope)}: the law uses no higher derivative")
    for k, (lo, hi) in enumerate(envelope):
        what = axis_name(k)
        if lo > hi:
            return (k,), f"low ({lo:g}) must not exceed high ({hi:g}) for {what}"
        if max(abs(lo), abs(hi)) > magnitude:
            return (k,), (f"the envelope must be bounded: |bound| ≤ {magnitude:g}, got "
                          f"[{lo:g}, {hi:g}] for {what}")
        if k < n and states[k] in domain:
            dlo, dhi = (float(v) for v in domain[states[k]])
            if lo < dlo or hi > dhi:
                return (k,), (f"{what} in [{lo:g}, {hi:g}] leaves the domain of {states[k]} "
                              f"[{dlo:g}, {dhi:g}]: the desired state x_d must stay in the "
                              "operating domain; narrow the envelope or widen the domain")
    return None
