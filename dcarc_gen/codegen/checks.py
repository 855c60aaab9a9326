"""The happy-path checks of ``step`` and ``step_k`` as C conditions (issue 15).

One range comparison per input, written so that it is false for NaN, ±Inf and an
out-of-range value alike: ``(lo <= v) && (v <= hi)``, or ``fabs(v) <= hi`` when the
limits are symmetric (the same values: a NaN fails every comparison). Only when the
conjunction fails does the generated code classify the failure (ERR_INPUT for a
non-finite input, else ERR_IMPLAUSIBLE); the status codes are those of the slower
check-everything-in-order code they replace.

The rate plausibility check gets the same treatment: ``|x_i - x_last_i| <= dx_max_i``
(one sample's allowance) accepts, and only when it fails is the elapsed number of
samples computed (a division) for the full check; since that number is at least 1, the
fast test never accepts what the full one refuses. States that are not rate-checked
(dx_max = 0) are left out of the C altogether.

The outputs: θ̂ after the projection [4] is a clamp to [θ_min, θ_max] by plain comparisons
(:mod:`dcarc_gen.codegen.cprinter`), finite whatever the law computed, so its finiteness
check is left out when the printer proves every entry clamped. The command u is checked
unless it is proved finite (:func:`u_proofs`): in double precision, when sound interval
arithmetic gives every value the printed law computes on its way to u a finite enclosure
over the inputs a successful call can have (x and y_d within the checks above, θ̂ in its
box, t and x_c any finite number). A law that may divide by zero or overflow there keeps
the check.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from typing import Any

import casadi as ca
import numpy as np

from dcarc_gen.codegen.cprinter import CFunction, CPrecision, prepare
from dcarc_gen.design.intervals import IntervalProgram, Unsupported

FINITE = (-sys.float_info.max, sys.float_info.max)  # any finite double


def range_terms(var: str, lo: Iterable[float], hi: Iterable[float], prec: CPrecision
                ) -> list[str]:
    """``(lo_i <= var[i]) && (var[i] <= hi_i)`` per entry (``fabs(var[i]) <= hi_i`` when
    lo_i = -hi_i): each term is false for NaN and ±Inf."""
    out = []
    for i, (a, b) in enumerate(zip(list(lo), list(hi))):
        v = f"{var}[{i}]"
        if float(a) == -float(b):
            out.append(f"({prec.fn('fabs')}({v}) <= {prec.literal(float(b))})")
        else:
            la = prec.literal(float(a))
            la = f"({la})" if la.startswith("-") else la
            out.append(f"(({la} <= {v}) && ({v} <= {prec.literal(float(b))}))")
    return out


def _inside(inner_lo: Iterable[float], inner_hi: Iterable[float], outer_lo: Iterable[float],
            outer_hi: Iterable[float], prec: CPrecision) -> bool:
    """Whether the box [inner_lo, inner_hi] lies in [outer_lo, outer_hi] as printed in
    ``prec`` (then a value inside the inner box needs no outer check)."""
    cast = np.float32 if prec.name == "single" else np.float64
    def arr(v: Iterable[float]) -> Any:
        return cast(np.asarray(list(v), dtype=float))

    return bool(np.all(arr(outer_lo) <= arr(inner_lo)) and np.all(arr(inner_hi) <= arr(outer_hi)))


def check_context(d: Any, prec: CPrecision, lim: Any, kernels: list[CFunction],
                  dom_lo: Iterable[float], dom_hi: Iterable[float]) -> dict[str, Any]:
    """Template values: the fast input conditions of step / step_k, the domain and
    envelope conditions, the rate-checked states, whether θ̂_next needs its check."""
    fabs = prec.fn("fabs")
    x_terms = range_terms("x", lim.x_lo, lim.x_hi, prec)
    yd_abs = np.asarray(lim.yd_abs, dtype=float)
    yd_terms = range_terms("yd", -yd_abs, yd_abs, prec)
    env = d.model.envelope
    steps = np.asarray(d.sensor_steps, dtype=float)
    rate = [f"({fabs}(x[{i}] - s->x_last[{i}]) <= {prec.literal(float(v))})"
            for i, v in enumerate(steps) if v > 0]
    control = [k for k in kernels if k.label in ("control", "control_tab")]
    theta_checked = not all(
        all(("theta_next", e) in k.finite_outputs for e in range(d.n_p)) for k in control)
    env_lo = [lo for lo, _ in env or []]
    env_hi = [hi for _, hi in env or []]
    return {
        # x: inside the operating domain (no flag) it is plausible too, when the domain
        # lies inside the plausibility limits (it does unless a limit is capped)
        "x_box": {"inner": range_terms("x", dom_lo, dom_hi, prec), "outer": x_terms,
                  "nested": _inside(dom_lo, dom_hi, lim.x_lo, lim.x_hi, prec)},
        # yd: the plausibility limits; over an envelope, inside the envelope first
        "yd_box": {"inner": range_terms("yd", env_lo, env_hi, prec) if env else [],
                   "outer": yd_terms,
                   "nested": env is not None and _inside(env_lo, env_hi, -yd_abs, yd_abs,
                                                         prec)},
        "rate_fast": rate,
        "theta_checked": theta_checked,
    }


def _program(f: ca.Function, output: str) -> IntervalProgram:
    """The interval program of ``output`` over the instruction list of ``prepare(f)`` (the
    operations the printed C computes, in its order); its symbols are ``<input>_<k>``."""
    return IntervalProgram.of_function(prepare(f), output)


def law_finite(f: ca.Function, boxes: dict[str, list[tuple[float, float]]]) -> bool:
    """Whether u of the law ``f`` is proved finite when each input element ranges over
    ``boxes[input][k]`` (inputs not named there: any finite value).

    Parameters
    ----------
    f : casadi.Function
        A control law with an output ``u`` (control, control_tab or control_diag).
    boxes : dict
        Input name -> one (low, high) per element.

    Returns
    -------
    bool
        True when every value on the way to u has a finite enclosure (no infinity, no NaN
        for any input in the box); False when that is not proved.
    """
    try:
        prog = _program(f, "u")
    except Unsupported:
        return False
    box = {}
    for n in prog.names:
        inp, k = n.rsplit("_", 1)
        box[n] = boxes[inp][int(k)] if inp in boxes else FINITE
    try:
        return prog.finite_everywhere(box)
    except Unsupported:
        return False


REFERENCE_PIECES = 256  # the time window is cut into this many boxes (tighter enclosures)


def reference_within(f: ca.Function, t_box: tuple[float, float], yd_abs: np.ndarray) -> bool:
    """Whether the reference ``f`` (t -> yd) proves |yd_k| <= yd_abs_k for t in ``t_box``
    (then step_k's y_d, computed by the controller, lies where step's checked one does),
    over :data:`REFERENCE_PIECES` pieces of the window."""
    lim = np.asarray(yd_abs, dtype=float)
    edges = np.linspace(t_box[0], t_box[1], REFERENCE_PIECES + 1)
    try:
        prog = _program(f, "yd")
        for lo, hi in zip(edges[:-1], edges[1:]):
            box = {"t_0": (float(lo), float(hi))}
            if not prog.finite_everywhere(box):
                return False
            if not all(e is not None and -a <= e[0] and e[1] <= a
                       for e, a in zip(prog.evaluate_all(box), lim)):
                return False
    except Unsupported:
        return False
    return True


def u_proofs(d: Any, prec: CPrecision, lim: Any, laws: dict[str, ca.Function],
             theta_clamped: bool, t_box: tuple[float, float], table: np.ndarray | None
             ) -> dict[str, bool]:
    """Whether u needs no finiteness check in ``step`` and in ``step_k`` (see the module
    docstring). Double precision only: the enclosures hold doubles' rounding, not floats'.

    Parameters
    ----------
    d : Design
    prec : CPrecision
    lim : Limits
        The plausibility limits the happy path checks.
    laws : dict
        The CasADi functions the kernel prints: ``control``, ``control_diag`` (the
        DCARC_DIAG build), ``reference`` and ``control_tab`` when there are.
    theta_clamped : bool
        Whether the projection clamps every θ̂ entry (then θ̂ stays in its box).
    t_box : (float, float)
        The times step_k computes the reference at.
    table : ndarray or None
        The off-line table (rows of y_d and φ_d) when step_k reads it.
    """
    if prec.name != "double":
        return {"step": False, "step_k": False}
    boxes: dict[str, list[tuple[float, float]]] = {
        "x": [(float(lo), float(hi)) for lo, hi in zip(lim.x_lo, lim.x_hi)],
        "yd": [(-float(a), float(a)) for a in lim.yd_abs]}
    if theta_clamped:
        boxes["theta_hat"] = [(float(lo), float(hi)) for lo, hi in zip(d.theta_min, d.theta_max)]
    step = all(law_finite(laws[k], boxes) for k in ("control", "control_diag"))
    if d.model.envelope is not None:          # step_k checks the caller's y_d like step
        return {"step": step, "step_k": step}
    if table is not None:                     # y_d and φ_d from the table's rows
        nyd = d.nyd
        cols = [(float(lo), float(hi)) for lo, hi in zip(table.min(axis=0), table.max(axis=0))]
        tab = dict(boxes, yd=cols[:nyd], phi_d=cols[nyd:])
        return {"step": step, "step_k": law_finite(laws["control_tab"], tab)}
    return {"step": step,
            "step_k": step and reference_within(laws["reference"], t_box, lim.yd_abs)}
