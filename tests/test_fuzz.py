"""Property-based fuzzing of the loader, the expression parser and the design.

The only outcomes allowed are a valid result or the tool's own error type
(:class:`dcarc_gen.errors.DcarcError`, or ExpressionError from the parser).
Each property runs twice: a fast test with ``DCARC_FUZZ_FAST_EXAMPLES`` (100)
examples and the full count (``DCARC_FUZZ_EXAMPLES``, 2000), marked ``slow``.
"""

from __future__ import annotations

import copy
import io
import math
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml import YAML

from dcarc_gen.design import design
from dcarc_gen.errors import DcarcError
from dcarc_gen.spec import load_spec_text, spec_from_data
from dcarc_gen.spec.expressions import (
    ExpressionError,
    parse_expression,
    theta_degree,
    to_casadi,
    to_sympy,
)

EXAMPLES = int(os.environ.get("DCARC_FUZZ_EXAMPLES", "2000"))
DESIGN_EXAMPLES = int(os.environ.get("DCARC_FUZZ_DESIGN_EXAMPLES", "2000"))
DERANDOMIZE = os.environ.get("DCARC_FUZZ_RANDOM") != "1"
FAST_EXAMPLES = int(os.environ.get("DCARC_FUZZ_FAST_EXAMPLES", "100"))


def tiers(body, full: int, **strategies):
    """A fast test of the property ``body`` and the full-count one, marked slow."""
    def make(count):
        return settings(max_examples=count, deadline=None, derandomize=DERANDOMIZE,
                        suppress_health_check=list(HealthCheck))(given(**strategies)(body))
    return make(min(FAST_EXAMPLES, full)), pytest.mark.slow(make(full))

BASE = {
    "name": "motor",
    "plant": {"states": ["x1", "x2"], "input": "u",
              "parameters": {"b": {"min": 0.5, "max": 2.0, "initial": 1.0},
                             "fc": {"min": 0.1, "max": 1.0}},
              "dynamics": "-b*x2 - fc*tanh(x2/0.5)", "delta": 0.2},
    "reference": "0.1*sin(t)",
    "domain": {"x1": [-0.5, 0.5], "x2": [-1.0, 1.0]},
    "controller": {"law": "dcarc", "sample_time": 1e-4, "poles": [-40], "k_xi": 40,
                   "epsilon": 0.01, "gamma": {"b": 10, "fc": 10}},
}

TOKENS = ["x1", "x2", "t", "b", "fc", "pi", "u", "sin", "cos", "tanh", "exp", "log", "sqrt",
          "abs", "sign", "min", "max", "atan", "tan", "(", ")", "+", "-", "*", "/", "**", ",",
          "0", "1", "2.5", "1e308", "1e-320", "0.0", "10", "__import__", ".", "lambda", ":",
          "[", "]", "'", '"', "^", "=", "if", "else", "j", "%", "@", "~", " ", "\\n", "#"]
expressions = st.one_of(
    st.lists(st.sampled_from(TOKENS), max_size=30).map("".join),
    st.lists(st.sampled_from(TOKENS), max_size=30).map(" ".join),
    st.text(max_size=60),
)

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=20),
                    expressions)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=10)


def _yaml(data) -> str:
    y = YAML()
    buf = io.StringIO()
    y.dump(data, buf)
    return buf.getvalue()


YAML_PIECES = ["name: a\n", "plant:\n", "  states: [x1]\n", "- 1\n", "{", "}", ": ", "&a ",
               "*a ", "!!python/object:os.system ", "? ", "---\n", "\t", "controller: {}\n",
               "'", "\"", "%YAML 1.2\n", "x: .nan\n", "y: 1e999\n"]
yaml_texts = st.one_of(st.text(max_size=400),
                       st.lists(st.sampled_from(YAML_PIECES), max_size=20).map("".join))


def random_yaml_text(text):
    try:
        load_spec_text(text)
    except DcarcError:
        pass


test_random_yaml_text, test_random_yaml_text_full = tiers(random_yaml_text, EXAMPLES,
                                                          text=yaml_texts)


def random_documents(data):
    try:
        spec_from_data(data if isinstance(data, dict) else {"x": data})
    except DcarcError:
        pass


test_random_documents, test_random_documents_full = tiers(random_documents, EXAMPLES,
                                                          data=values)


def random_expressions(text):
    allowed = {"x1", "x2", "t", "b", "fc"}
    try:
        e = parse_expression(text, allowed)
    except ExpressionError:
        return
    import casadi as ca
    import sympy as sp

    syms = {n: ca.SX.sym(n) for n in allowed}
    to_casadi(e, syms)
    to_sympy(e, {n: sp.Symbol(n, real=True) for n in allowed})
    assert theta_degree(e, {"b", "fc"}) in (0, 1, 2)
    assert len(e.text) <= 4000


test_random_expressions, test_random_expressions_full = tiers(random_expressions, EXAMPLES,
                                                              text=expressions)


LEAVES = [("name",), ("plant", "dynamics"), ("plant", "delta"), ("plant", "states"),
          ("plant", "parameters", "b", "min"), ("plant", "parameters", "fc", "max"),
          ("plant", "parameters", "b", "initial"), ("plant", "order"), ("reference",),
          ("domain", "x1"), ("domain", "x2", 1), ("controller", "poles"),
          ("controller", "poles", 0), ("controller", "k_xi"), ("controller", "epsilon"),
          ("controller", "sample_time"), ("controller", "gamma"), ("controller", "Q_xi"),
          ("controller", "k0"), ("controller", "compensator"), ("controller", "k_s1"),
          ("controller", "delta_phi"), ("controller", "robust_term"), ("controller", "law"),
          ("controller", "l"), ("controller", "u_limit"), ("controller", "known_term")]

replacements = st.one_of(
    values,
    expressions,
    st.floats(min_value=-1e3, max_value=1e3, allow_nan=False),
    st.sampled_from(["integral", "none", "auto", "tanh", "desired", [-30, -40], [-40.0],
                     ["-20±5j"], [[1.0]], {"type": "integral", "k_I": 50.0},
                     {"type": "explicit", "A_c": [[0.0]], "B_c": [1.0]}, [0.5, 0.5],
                     "x2**2", "sin(b*x2)", "0.1*t", "sqrt(x1)", "log(x2)", "1/x2"]),
)


def _set(doc, path, value):
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def random_specs_through_the_design(edits):
    doc = copy.deepcopy(BASE)
    for path, value in edits:
        try:
            _set(doc, path, value)
        except (KeyError, IndexError, TypeError):
            pass
    try:
        text = _yaml(doc)
    except Exception:  # ruamel cannot represent the value: not our input
        return
    try:
        d = design(load_spec_text(text))
    except DcarcError:
        return
    assert math.isfinite(d.lambda_V) and d.lambda_V > 0
    assert d.gains.gain_T <= d.spec.controller.limits.max_gain_T


test_random_specs_through_the_design, test_random_specs_through_the_design_full = tiers(
    random_specs_through_the_design, DESIGN_EXAMPLES,
    edits=st.lists(st.tuples(st.sampled_from(LEAVES), replacements), min_size=1, max_size=3))
