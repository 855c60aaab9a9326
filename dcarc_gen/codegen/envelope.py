"""What the C of a reference-envelope controller adds (theory §9).

The caller brings y_d, y_d', …, y_d^(n) to ``step`` and to ``step_k`` (whose
signature gains ``yd``); there is no ``reference`` function. The plausibility
limits of yd come from the envelope bounds (``sensor_margin`` times their
largest magnitude, as for an expression's proved peaks), and a yd outside the
envelope itself raises FLAG_OUT_OF_ENVELOPE: the call is OK, the certificate
does not cover it. For an expression reference every value here is what the
templates printed before envelopes existed.
"""

from __future__ import annotations

from typing import Any

from dcarc_gen.codegen.cprinter import CPrecision
from dcarc_gen.codegen.status import ENVELOPE_FLAG, FLAGS, Flag
from dcarc_gen.design.pipeline import Design


def flags_of(d: Design) -> tuple[Flag, ...]:
    """The field flags of this controller (FLAG_OUT_OF_ENVELOPE over an envelope only)."""
    return FLAGS + ((ENVELOPE_FLAG,) if d.model.envelope is not None else ())


def envelope_context(d: Design, prec: CPrecision) -> dict[str, Any]:
    """Template values: the envelope arrays, the flag expression of init/step/step_k, the
    pointers and checks of step_k, the doc of yd."""
    env = d.model.envelope
    k_ptrs = ["s", "x", "yd", "u"] if env is not None else ["s", "x", "u"]
    finite = ["!dcarc_finite(x, DCARC_{N}_NX)"]
    if env is not None:
        finite.append("!dcarc_finite(yd, DCARC_{N}_NYD)")
    N = d.name.upper()

    def flags_expr(x: str, yd: str) -> str:
        base = f"dcarc_domain_flags({x})"
        return base if env is None else f"{base} | dcarc_envelope_flags({yd})"

    rows = [(f"yd[{k}] ({'y_d' if k == 0 else f'y_d^({k})'})", f"[{lo!r}, {hi!r}]")
            for k, (lo, hi) in enumerate(env or [])]
    return {
        "envelope": env is not None, "envelope_rows": rows,
        "peak_source": "in the envelope" if env is not None else "over the time window",
        "env_lo": [prec.literal(lo) for lo, _ in env or []],
        "env_hi": [prec.literal(hi) for _, hi in env or []],
        "flags_expr": flags_expr,
        "out_mask": [f.name for f in flags_of(d) if f.name.startswith("OUT_OF_")][1:],
        "step_k_null": " || ".join(f"({p} == NULL)" for p in k_ptrs),
        "step_k_finite": [f.format(N=N) for f in finite],
        "step_k_yd": "yd" if env is not None else "NULL",
        "yd_doc": ("y_d and its derivatives at t, from the caller's trajectory (inside the "
                   "envelope of the README)" if env is not None else
                   "the reference and its derivatives at t (see reference)"),
    }
