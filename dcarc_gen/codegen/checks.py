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
check is left out when the printer proves every entry clamped.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from dcarc_gen.codegen.cprinter import CFunction, CPrecision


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
