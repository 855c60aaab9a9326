"""Rules for the names a spec gives: they become file names, C identifiers and
Python module names, so they are checked before any of that happens.

Three kinds of name, three rules (documented in ``docs/spec-format.md``):

* the spec ``name`` prefixes every C symbol (``dcarc_<name>_…``), names the
  output folder and the Python driver ``<name>.py``, which must be importable
  and must not shadow a module it (or the user) imports;
* symbol names (states, parameters, inputs) are used in expressions, the
  symbolic model (sympy, CasADi), LaTeX and comments of the generated code;
* scenario names become parts of file names (``signals_<name>.npz``, plots).

Each check returns the problem as a message, or None. Patterns are matched with
``fullmatch``: ``re.match(r"…$")`` would accept a trailing newline.
"""

from __future__ import annotations

import keyword
import re
import sys

from dcarc_gen.errors import quoted

#: C99 and C11 keywords (C11's _Alignas … cannot be a spec name, listed for completeness);
#: ``main`` is not a keyword but a symbol of that name clashes with the program's entry
C_KEYWORDS = frozenset("""
    auto break case char const continue default do double else enum extern float for
    goto if inline int long register restrict return short signed sizeof static struct
    switch typedef union unsigned void volatile while _Bool _Complex _Imaginary
    _Alignas _Alignof _Atomic _Generic _Noreturn _Static_assert _Thread_local main
""".split())  # noqa: SIM905
#: Python keywords: the driver ``<name>.py`` could not be imported under such a name.
#: Soft keywords (``match``, ``case``, ``type``, ``_``) are valid module and variable
#: names and are not refused.
PY_KEYWORDS = frozenset(keyword.kwlist)
#: modules removed from the standard library since Python 3.12: a spec must mean the
#: same on every supported Python, so their names stay refused
_REMOVED_STDLIB = frozenset("""
    aifc asynchat asyncore audioop cgi cgitb chunk crypt distutils imghdr imp lib2to3
    mailcap msilib nis nntplib ossaudiodev pipes smtpd sndhdr spwd sunau telnetlib uu
    xdrlib
""".split())  # noqa: SIM905
#: the driver ``<name>.py`` sits beside the user's code: a standard-library name (or
#: numpy, which the driver imports) would shadow that module for them and for the driver
SHADOWED_MODULES = frozenset(getattr(sys, "stdlib_module_names", ())) | _REMOVED_STDLIB | \
    frozenset({"numpy"})

SPEC_NAME = re.compile(r"[a-z][a-z0-9_]*")
SYMBOL = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
SCENARIO_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")
MAX_SPEC_NAME = 40
MAX_SYMBOL = 32
MAX_SCENARIO_NAME = 64


def _q(value: str) -> str:
    return quoted(value, 48)


def _underscores(value: str) -> bool:
    return "__" in value or value.endswith("_")


def spec_name_problem(value: str) -> str | None:
    """Why ``value`` cannot be the spec's ``name`` (None when it can)."""
    if len(value) > MAX_SPEC_NAME:
        return f"name {_q(value)} is longer than {MAX_SPEC_NAME} characters"
    if not SPEC_NAME.fullmatch(value):
        return (f"name {_q(value)} must be a lower-case C identifier "
                "(a-z, then a-z, 0-9, _)")
    if value in C_KEYWORDS:
        return f"name {_q(value)} is a C keyword"
    if _underscores(value):
        return (f"name {_q(value)} must not contain '__' or end in '_': the generated "
                "code uses dcarc_<name>__* for its internal files and symbols")
    if value in PY_KEYWORDS:
        return (f"name {_q(value)} is a Python keyword: the generated driver "
                f"{value}.py could not be imported")
    if value in SHADOWED_MODULES:
        return (f"name {_q(value)} is the name of a Python module (standard library or "
                f"numpy): the generated driver {value}.py would shadow it")
    return None


def symbol_problem(value: str, what: str, reserved: frozenset) -> str | None:
    """Why ``value`` cannot name a state, parameter or input (None when it can)."""
    if len(value) > MAX_SYMBOL:
        return f"{what} {_q(value)} is longer than {MAX_SYMBOL} characters"
    if not SYMBOL.fullmatch(value):
        return (f"{what} {_q(value)} must be a name: a letter, then letters, digits or "
                "underscores")
    if value in reserved or value in C_KEYWORDS or value in PY_KEYWORDS:
        return (f"{what} {_q(value)} is reserved (t, pi, function names, C and Python "
                "keywords)")
    if _underscores(value):
        return (f"{what} {_q(value)} must not contain '__' or end in '_' (a__b reads as "
                "a superscript in the report's formulas; generated names use '__')")
    return None


def scenario_name_problem(value: str) -> str | None:
    """Why ``value`` cannot name a scenario (its files are ``signals_<name>.npz``, …)."""
    if len(value) > MAX_SCENARIO_NAME:
        return f"scenario name {_q(value)} is longer than {MAX_SCENARIO_NAME} characters"
    if not SCENARIO_NAME.fullmatch(value) or ".." in value:
        return (f"scenario name {_q(value)} becomes part of file names: use letters, "
                "digits, '_', '-', '+' and '.' (first a letter or digit, no '..')")
    return None
