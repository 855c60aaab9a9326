"""Sound interval arithmetic over sympy expressions (mpmath's ``iv`` context).

Used for the ``auto`` regressor-error bound δ_φ of [10]/[23]: an upper bound
of |g| over a box is never below the true supremum, because every operation
rounds outward (mpmath ``iv``) and functions missing from ``iv`` are built
from monotone pieces or widened endpoint values.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, SupportsFloat, TypeAlias

import mpmath
import sympy as sp
from mpmath import iv

IvValue: TypeAlias = Any
"""An ``mpmath.iv.mpf`` interval (mpmath has no type information)."""

Box: TypeAlias = dict[sp.Symbol, tuple[float, float]]
"""sympy Symbol -> (low, high)."""


class NotLipschitz(ValueError):
    """The expression has an impulse (DiracDelta): no finite bound exists."""


class Unsupported(ValueError):
    """A sympy node this evaluator does not know."""


def _widen(lo: SupportsFloat, hi: SupportsFloat) -> IvValue:
    """Outward widening of endpoint values computed in floating point."""
    lo, hi = float(lo), float(hi)
    eps = 4 * 2.0 ** -52
    return iv.mpf([lo - abs(lo) * eps - 1e-300, hi + abs(hi) * eps + 1e-300])


def _lo_hi(a: IvValue) -> tuple[float, float]:
    return float(a.a), float(a.b)


def _tanh(a: IvValue) -> IvValue:
    # tanh(x) = 1 - 2/(exp(2x) + 1): a composition of monotone iv operations
    return 1 - 2 / (iv.exp(2 * a) + 1)


def _atan(a: IvValue) -> IvValue:
    lo, hi = _lo_hi(a)
    with mpmath.workprec(80):
        return _widen(mpmath.atan(lo), mpmath.atan(hi))


def _sign(a: IvValue) -> IvValue:
    lo, hi = _lo_hi(a)
    if lo > 0:
        return iv.mpf(1)
    if hi < 0:
        return iv.mpf(-1)
    return iv.mpf([-1 if lo < 0 else 0, 1 if hi > 0 else 0])


def _heaviside(a: IvValue) -> IvValue:
    lo, hi = _lo_hi(a)
    if lo > 0:
        return iv.mpf(1)
    if hi < 0:
        return iv.mpf(0)
    return iv.mpf([0, 1])


def _pow(base: IvValue, expo: sp.Expr) -> IvValue:
    if isinstance(expo, sp.Integer) or (isinstance(expo, sp.Rational) and expo.q == 1):
        return base ** int(expo)
    if expo == sp.Rational(1, 2):
        return iv.sqrt(base)
    if expo == sp.Rational(-1, 2):
        return 1 / iv.sqrt(base)
    raise Unsupported("real exponent")


def evaluate(expr: sp.Expr, box: Box) -> IvValue:
    """Interval value of ``expr`` with each symbol ranging over ``box[symbol]``.

    Parameters
    ----------
    expr : sympy.Expr
    box : dict
        sympy Symbol -> (low, high).

    Returns
    -------
    mpmath.iv.mpf
    """
    cache: dict[sp.Expr, IvValue] = {}
    ivbox = {s: iv.mpf([float(lo), float(hi)]) for s, (lo, hi) in box.items()}
    return _ev(expr, ivbox, cache)


def _ev(e: sp.Expr, box: dict[sp.Symbol, IvValue],
        cache: dict[sp.Expr, IvValue]) -> IvValue:
    if e in cache:
        return cache[e]
    out = _ev_node(e, box, cache)
    cache[e] = out
    return out


def _ev_node(e: sp.Expr, box: dict[sp.Symbol, IvValue],
             cache: dict[sp.Expr, IvValue]) -> IvValue:
    if e.is_Symbol:
        if e not in box:
            raise Unsupported(f"symbol {e} has no interval")
        return box[e]
    if e.is_Number or e.is_NumberSymbol:
        if e.is_Rational:
            return iv.mpf(e.p) / iv.mpf(e.q)
        if e == sp.pi:
            return iv.pi
        if e == sp.E:
            return iv.e
        v = float(e)
        if not math.isfinite(v):
            raise NotLipschitz("infinite constant")
        return iv.mpf(v) if e.is_Float else _widen(v, v)
    args = e.args
    if e.is_Add:
        return sum((_ev(a, box, cache) for a in args[1:]), _ev(args[0], box, cache))
    if e.is_Mul:
        out = _ev(args[0], box, cache)
        for a in args[1:]:
            out = out * _ev(a, box, cache)
        return out
    if e.is_Pow:
        b, x = args
        if x.is_Number:
            return _pow(_ev(b, box, cache), x)
        # general power b**x = exp(x log b)
        return iv.exp(_ev(x, box, cache) * iv.log(_ev(b, box, cache)))
    f = e.func
    if f is sp.DiracDelta:
        raise NotLipschitz(str(e))
    simple: dict[Any, Callable[[IvValue], IvValue]] = {
        sp.sin: iv.sin, sp.cos: iv.cos, sp.tan: iv.tan, sp.exp: iv.exp,
        sp.log: iv.log, sp.tanh: _tanh, sp.atan: _atan, sp.Abs: abs,
        sp.sign: _sign, sp.Heaviside: _heaviside}
    if f in simple:
        return simple[f](_ev(args[0], box, cache))
    if f in (sp.Min, sp.Max):
        vals = [_lo_hi(_ev(a, box, cache)) for a in args]
        pick = min if f is sp.Min else max
        return iv.mpf([pick(v[0] for v in vals), pick(v[1] for v in vals)])
    raise Unsupported(f"{f.__name__}")


def bound_abs(expr: sp.Expr, box: Box) -> float:
    """Upper bound of |expr| over the box (float, ≥ the true sup)."""
    val = evaluate(expr, box)
    lo, hi = _lo_hi(val)
    if math.isnan(lo) or math.isnan(hi):
        return math.inf
    return max(abs(lo), abs(hi))


@dataclass
class SupBound:
    """Result of :func:`sup_abs`: ``lower ≤ sup|g| ≤ upper``."""

    upper: float
    lower: float
    boxes: int


def sup_abs(expr: sp.Expr, box: Box, max_boxes: int = 400, rtol: float = 0.01) -> SupBound:
    """Branch-and-bound enclosure of sup |expr| over a box.

    Bisects the box where the interval upper bound is largest until the gap to
    the best sampled value is below ``rtol`` or ``max_boxes`` is reached. The
    upper bound stays sound throughout.
    """
    syms = sorted((s for s in box if s in expr.free_symbols), key=str)
    if not syms:
        v = bound_abs(expr, {})
        return SupBound(v, v, 1)
    base = {s: box[s] for s in syms}
    widths = {s: (box[s][1] - box[s][0]) or 1.0 for s in syms}
    counter = itertools.count()

    def point_value(b: Box) -> float:
        mid = {s: (0.5 * (lo + hi),) * 2 for s, (lo, hi) in b.items()}
        return bound_abs(expr, mid)

    best = point_value(base)
    heap: list[tuple[float, int, Box]] = [(-bound_abs(expr, base), next(counter), base)]
    n = 1
    while n < max_boxes:
        neg_ub, _, b = heap[0]
        ub = -neg_ub
        if not math.isfinite(ub) and n > 64:
            break
        if ub - best <= rtol * max(best, 1e-12):
            break
        heapq.heappop(heap)
        s = max(syms, key=lambda q: (b[q][1] - b[q][0]) / widths[q])
        lo, hi = b[s]
        mid = 0.5 * (lo + hi)
        for part in ((lo, mid), (mid, hi)):
            child = dict(b)
            child[s] = part
            best = max(best, point_value(child))
            heapq.heappush(heap, (-bound_abs(expr, child), next(counter), child))
            n += 1
    return SupBound(-heap[0][0], best, n)
