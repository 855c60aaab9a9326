"""The regressor φ_i = ∂f/∂θ_i and f_0 of [22] as readable text, from the checked tree.

For a dynamics expression f that is syntactically of degree ≤ 1 in θ (the case
:func:`dcarc_gen.spec.expressions.theta_degree` proves), f = f_0 + Σ θ_i φ_i is
split on the tree itself: no sympy (its import costs more than a design).
Trees use the node tuples of :class:`dcarc_gen.spec.expressions.Expr`.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

Node = tuple[Any, ...]

_ZERO: Node = ("num", 0.0)
_ONE: Node = ("num", 1.0)
_PREC = {"+": 1, "-": 1, "*": 2, "/": 2, "**": 4}


def _is(node: Node, v: float) -> bool:
    return bool(node[0] == "num" and node[1] == v)


def _neg(a: Node) -> Node:
    if a[0] == "num":
        return ("num", -a[1])
    if a[0] == "neg":
        inner: Node = a[1]
        return inner
    return ("neg", a)


def _add(a: Node, b: Node, op: str = "+") -> Node:
    if _is(b, 0.0):
        return a
    if _is(a, 0.0):
        return b if op == "+" else _neg(b)
    return ("bin", op, a, b)


def _mul(a: Node, b: Node, op: str = "*") -> Node:
    if _is(a, 0.0) or (_is(b, 0.0) and op == "*"):
        return _ZERO
    if _is(b, 1.0):
        return a
    if op == "*":
        if _is(a, 1.0):
            return b
        if _is(a, -1.0):
            return _neg(b)
        if _is(b, -1.0):
            return _neg(a)
    if a[0] == "neg":
        return _neg(_mul(a[1], b, op))
    return ("bin", op, a, b)


def split_linear(node: Node, params: Iterable[str]) -> tuple[Node, dict[str, Node]]:
    """(f_0, {θ_i: φ_i}) of a tree of degree ≤ 1 in ``params``.

    Raises
    ------
    ValueError
        When a parameter sits where the tree is not linear in it (under a function,
        in a denominator, an exponent, or a product of two parameter terms).
    """
    ps = frozenset(params)

    def go(n: Node) -> tuple[Node, dict[str, Node]]:
        kind = n[0]
        if kind == "num":
            return n, {}
        if kind == "sym":
            return (_ZERO, {n[1]: _ONE}) if n[1] in ps else (n, {})
        if kind == "neg":
            a0, ac = go(n[1])
            return _neg(a0), {k: _neg(v) for k, v in ac.items()}
        if kind == "call":
            if any(go(a)[1] for a in n[2]):
                raise ValueError("parameter under a function")
            return n, {}
        op, a, b = n[1], n[2], n[3]
        (a0, ac), (b0, bc) = go(a), go(b)
        if op in "+-":
            keys = sorted(set(ac) | set(bc))
            return _add(a0, b0, op), {k: _add(ac.get(k, _ZERO), bc.get(k, _ZERO), op)
                                      for k in keys}
        if op == "*" and not (ac and bc):
            if ac:
                return _mul(a0, b), {k: _mul(v, b) for k, v in ac.items()}
            return _mul(a, b0), {k: _mul(a, v) for k, v in bc.items()}
        if op == "/" and not bc:
            return _mul(a0, b, "/"), {k: _mul(v, b, "/") for k, v in ac.items()}
        if not ac and not bc:
            return n, {}
        raise ValueError("not linear in the parameters")

    return go(node)


def _num(v: float) -> str:
    return f"{int(v)}" if v == int(v) and abs(v) < 1e15 else f"{v:.6g}"


def to_text(node: Node, parent: int = 0) -> str:
    """Infix text with the parentheses the precedence needs."""
    kind = node[0]
    if kind == "num":
        text = _num(node[1])
        return f"({text})" if node[1] < 0 and parent > 1 else text
    if kind == "sym":
        return str(node[1])
    if kind == "neg":
        inner = to_text(node[1], 3)
        return f"(-{inner})" if parent > 1 else f"-{inner}"
    if kind == "call":
        return f"{node[1]}({', '.join(to_text(a) for a in node[2])})"
    op = node[1]
    prec = _PREC[op]
    right = prec + (0 if op in "+*" else 1)
    if op == "**":
        text = f"{to_text(node[2], prec + 1)}**{to_text(node[3], prec)}"
    else:
        sep = f" {op} " if prec == 1 else op
        text = f"{to_text(node[2], prec)}{sep}{to_text(node[3], right)}"
    return f"({text})" if prec < parent else text
