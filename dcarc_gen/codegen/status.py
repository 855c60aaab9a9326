"""The status codes and field flags of the generated controller: one table for every consumer.

The C header (``templates/dcarc.h.j2``), the generated README, the Python ctypes
driver (``templates/wrapper.py.j2``) and the Python simulation backend
(:mod:`dcarc_gen.verify.simulate`) all read these tables; none of them spells a
code or a flag by hand. Descriptions are ASCII: they are printed into C comments.
"""

from __future__ import annotations

from typing import NamedTuple


class Status(NamedTuple):
    """One status code of ``init``, ``step`` and ``step_k``."""

    name: str         # suffix of the C macro: DCARC_<NAME>_<name>
    value: int
    description: str  # ASCII, one sentence without a final period
    functions: tuple[str, ...]  # the API functions that can return it


_ALL = ("init", "step", "step_k")
_STEPS = ("step", "step_k")
STATUSES: tuple[Status, ...] = (
    Status("OK", 0, "success", _ALL),
    Status("ERR_NULL", 1, "a NULL pointer argument", _ALL),
    Status("ERR_INPUT", 2, "NaN or +-Inf in t, x or yd", _ALL),
    Status("ERR_NUMERIC", 3, "the law produced a non-finite u, theta_hat or x_c", _ALL),
    Status("ERR_RANGE", 4, "step_k: k outside the table, or k*T outside the time window "
           "that the guarantee covers", ("step_k",)),
    Status("ERR_IMPLAUSIBLE", 5, "x or yd outside the plausibility limits of the README: "
           "a sensor fault", _ALL),
    Status("ERR_UNINIT", 6, "the state was never accepted by init (e.g. a zero-filled "
           "struct)", _STEPS),
)


class Flag(NamedTuple):
    """One bit of the state's ``flags``: a condition of an accepted call that is not an error
    (the call returns OK) but that the guarantee does not cover."""

    name: str         # suffix of the C macro: DCARC_<NAME>_FLAG_<name>
    bit: int          # the value of the bit
    description: str  # ASCII, one sentence without a final period


FLAGS: tuple[Flag, ...] = (
    Flag("OUT_OF_DOMAIN", 1, "x outside the operating domain of the spec: the certificate "
         "does not cover this state"),
    Flag("OUT_OF_TIME", 2, "step: t outside the time window that the certificate covers"),
    Flag("SATURATED", 4, "u at +-u_limit: the certificate assumes the limit is never "
         "reached"),
)
#: only in controllers of a reference envelope (theory §9): the caller's yd left it
ENVELOPE_FLAG = Flag("OUT_OF_ENVELOPE", 8, "yd outside the reference envelope of the spec: "
                     "the certificate does not cover this trajectory")
FLAG_BITS: dict[str, int] = {f.name: f.bit for f in FLAGS + (ENVELOPE_FLAG,)}
FLAG_OUT_OF_DOMAIN = FLAG_BITS["OUT_OF_DOMAIN"]
FLAG_OUT_OF_TIME = FLAG_BITS["OUT_OF_TIME"]
FLAG_SATURATED = FLAG_BITS["SATURATED"]
FLAG_OUT_OF_ENVELOPE = FLAG_BITS["OUT_OF_ENVELOPE"]

# What *u holds after any call that did not return OK (and what the simulated plant gets),
# unless the spec's controller.safe_u says otherwise (a number, or "hold").
SAFE_U = 0.0
HOLD = "hold"

CODES: dict[str, int] = {s.name: s.value for s in STATUSES}
OK = CODES["OK"]
ERR_NULL = CODES["ERR_NULL"]
ERR_INPUT = CODES["ERR_INPUT"]
ERR_NUMERIC = CODES["ERR_NUMERIC"]
ERR_RANGE = CODES["ERR_RANGE"]
ERR_IMPLAUSIBLE = CODES["ERR_IMPLAUSIBLE"]
ERR_UNINIT = CODES["ERR_UNINIT"]


def name_of(code: int) -> str:
    """The name of a status code (``"ERR_INPUT"``), ``"UNKNOWN"`` for another value."""
    for s in STATUSES:
        if s.value == code:
            return s.name
    return "UNKNOWN"


def safe_u_setting(value: float | str | None) -> tuple[float, bool]:
    """(the numeric safe u, hold?) of a spec's ``controller.safe_u``.

    With ``"hold"`` the numeric value (0) is what ``*u`` holds before the first OK step
    and for a state that ``init`` never accepted.
    """
    if value is None:
        return SAFE_U, False
    if isinstance(value, str):
        if value != HOLD:
            raise ValueError(f"safe_u must be a number or {HOLD!r}, got {value!r}")
        return SAFE_U, True
    return float(value), False
