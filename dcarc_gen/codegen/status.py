"""The status codes of the generated controller: one table for every consumer.

The C header (``templates/dcarc.h.j2``), the generated README, the Python ctypes
driver (``templates/wrapper.py.j2``) and the Python simulation backend
(:mod:`dcarc_gen.verify.simulate`) all read this table; none of them spells a
code by hand. Descriptions are ASCII: they are printed into C comments.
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
STATUSES: tuple[Status, ...] = (
    Status("OK", 0, "success", _ALL),
    Status("ERR_NULL", 1, "a NULL pointer argument", _ALL),
    Status("ERR_INPUT", 2, "NaN or +-Inf in t, x or yd", _ALL),
    Status("ERR_NUMERIC", 3, "the law produced a non-finite u, theta_hat or x_c", _ALL),
    Status("ERR_RANGE", 4, "step_k: k outside the table", ("step_k",)),
    Status("ERR_IMPLAUSIBLE", 5, "x or yd outside the plausibility limits of the README: "
           "a sensor fault", ("step", "step_k")),
)

# What *u holds after any call that did not return OK (and what the simulated plant gets).
SAFE_U = 0.0

CODES: dict[str, int] = {s.name: s.value for s in STATUSES}
OK = CODES["OK"]
ERR_NULL = CODES["ERR_NULL"]
ERR_INPUT = CODES["ERR_INPUT"]
ERR_NUMERIC = CODES["ERR_NUMERIC"]
ERR_RANGE = CODES["ERR_RANGE"]
ERR_IMPLAUSIBLE = CODES["ERR_IMPLAUSIBLE"]


def name_of(code: int) -> str:
    """The name of a status code (``"ERR_INPUT"``), ``"UNKNOWN"`` for another value."""
    for s in STATUSES:
        if s.value == code:
            return s.name
    return "UNKNOWN"
