"""Sound interval arithmetic over CasADi expressions (mpmath's ``iv`` context).

An expression is compiled once into the instruction list of a CasADi
``Function`` and evaluated over boxes with outward rounding (mpmath ``iv``),
so an upper bound of |g| over a box is never below the true supremum.
Functions missing from ``iv`` are built from monotone pieces or widened
endpoint values. Used for the ``auto`` regressor-error bound δ_φ of [10]/[23]
and the other suprema the design needs (no sympy on this path: it is the
slowest import of the tool).
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, SupportsFloat, TypeAlias

import casadi as ca
import mpmath
from mpmath import iv

IvValue: TypeAlias = Any
"""An ``mpmath.iv.mpf`` interval (mpmath has no type information)."""

Box: TypeAlias = dict[str, tuple[float, float]]
"""Symbol name -> (low, high)."""

Symbols: TypeAlias = Sequence[tuple[str, ca.SX]]
"""(name, scalar CasADi symbol) pairs an expression may depend on."""


class NotLipschitz(ValueError):
    """The derivative has an impulse (a ``sign`` of the variable): no finite bound."""


class Unsupported(ValueError):
    """An operation (or a free symbol) this evaluator does not know."""


class Undefined(ValueError):
    """The expression may be undefined in the box (log or sqrt of a negative part,
    a non-integer power of a negative base): no real enclosure exists."""


_UNDEF: Any = object()   # marks a work value that may be undefined; it propagates


_WHOLE = iv.mpf(["-inf", "inf"])
_UNIT = iv.mpf([0, 1])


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


def _log(a: IvValue) -> IvValue:
    return iv.log(a) if a.a > 0 else _UNDEF


def _sqrt(a: IvValue) -> IvValue:
    return iv.sqrt(a) if a.a >= 0 else _UNDEF


def _pow_const(a: IvValue, c: float) -> IvValue:
    if c == int(c) and abs(c) <= 64:
        return a ** int(c)
    if c == 0.5:
        return _sqrt(a)
    if c == -0.5:
        r = _sqrt(a)
        return _UNDEF if r is _UNDEF else 1 / r
    r = _log(a)
    return _UNDEF if r is _UNDEF else iv.exp(c * r)


def _pow(a: IvValue, b: IvValue) -> IvValue:
    if b.a == b.b:
        return _pow_const(a, float(b.a))
    r = _log(a)
    return _UNDEF if r is _UNDEF else iv.exp(b * r)


def _compare(a: IvValue, b: IvValue, strict: bool) -> IvValue:
    """a < b (``strict``) or a <= b as an interval of truth values."""
    if (a.b < b.a) or (not strict and a.b <= b.a):
        return iv.mpf(1)
    if (b.b < a.a) or (strict and b.b <= a.a):
        return iv.mpf(0)
    return _UNIT


def _if_else_zero(c: IvValue, x: IvValue) -> IvValue:
    if c.a > 0 or c.b < 0:
        return x
    if c.a == 0 and c.b == 0:
        return iv.mpf(0)
    lo, hi = _lo_hi(x)
    return iv.mpf([min(lo, 0.0), max(hi, 0.0)])


def _min_max(a: IvValue, b: IvValue, pick: Callable[..., float]) -> IvValue:
    return iv.mpf([pick(float(a.a), float(b.a)), pick(float(a.b), float(b.b))])


_UNARY: dict[int, Callable[[IvValue], IvValue]] = {
    ca.OP_ASSIGN: lambda a: a, ca.OP_NEG: lambda a: -a, ca.OP_SQ: lambda a: a ** 2,
    ca.OP_TWICE: lambda a: 2 * a, ca.OP_INV: lambda a: 1 / a, ca.OP_SQRT: _sqrt,
    ca.OP_EXP: iv.exp, ca.OP_LOG: _log, ca.OP_SIN: iv.sin, ca.OP_COS: iv.cos,
    ca.OP_TAN: iv.tan, ca.OP_TANH: _tanh, ca.OP_ATAN: _atan, ca.OP_FABS: abs,
    ca.OP_SIGN: _sign,
    ca.OP_NOT: lambda a: (iv.mpf(1) if a.a == 0 and a.b == 0 else
                          iv.mpf(0) if a.a > 0 or a.b < 0 else _UNIT),
}
_BINARY: dict[int, Callable[[IvValue, IvValue], IvValue]] = {
    ca.OP_ADD: lambda a, b: a + b, ca.OP_SUB: lambda a, b: a - b,
    ca.OP_MUL: lambda a, b: a * b, ca.OP_DIV: lambda a, b: a / b,
    ca.OP_POW: lambda a, b: _pow(a, b), ca.OP_CONSTPOW: lambda a, b: _pow(a, b),
    ca.OP_FMIN: lambda a, b: _min_max(a, b, min), ca.OP_FMAX: lambda a, b: _min_max(a, b, max),
    ca.OP_LT: lambda a, b: _compare(a, b, True), ca.OP_LE: lambda a, b: _compare(a, b, False),
    ca.OP_IF_ELSE_ZERO: _if_else_zero,
}
_OP_NAMES = {getattr(ca, k): k[3:].lower() for k in dir(ca) if k.startswith("OP_")}


@dataclass(frozen=True)
class _Instr:
    op: int
    out: int
    a: int
    b: int
    const: float
    pair: bool   # an ADD of the two comparisons (p <= q) + (q <= p): always in [1, 2]


class IntervalProgram:
    """A CasADi expression (scalar or column) compiled for repeated interval evaluation.

    Parameters
    ----------
    expr : casadi.SX
        Scalar or column expression.
    symbols : sequence of (str, casadi.SX)
        The named scalar symbols it may depend on.

    Raises
    ------
    Unsupported
        When ``expr`` depends on a symbol not listed.
    """

    def __init__(self, expr: ca.SX, symbols: Symbols) -> None:
        expr = ca.densify(ca.SX(expr))
        syms = [s for _, s in symbols]
        try:
            f = ca.Function("iv", [ca.vertcat(*syms) if syms else ca.SX(0, 1)], [expr])
        except RuntimeError as exc:
            raise Unsupported(f"free symbol ({str(exc).splitlines()[0][:80]})") from None
        names = [n for n, _ in symbols]
        self._n_work = f.sz_w()
        self.n_out = int(f.nnz_out(0))
        """Number of (scalar) outputs."""
        prog: list[_Instr] = []
        deps: dict[int, int] = {}          # work slot -> bit mask of the symbols it uses
        cmp_of: dict[int, tuple[int, int, int]] = {}
        jumps = 0                          # symbols that feed a sign (a jump)
        used = 0
        for k in range(f.n_instructions()):
            op = f.instruction_id(k)
            ins = list(f.instruction_input(k))
            out = list(f.instruction_output(k))
            if op == ca.OP_INPUT:
                prog.append(_Instr(op, out[0], ins[1], -1, 0.0, False))
                deps[out[0]] = 1 << ins[1]
                used |= 1 << ins[1]
                cmp_of.pop(out[0], None)
                continue
            if op == ca.OP_OUTPUT:
                prog.append(_Instr(op, out[1], ins[0], -1, 0.0, False))
                continue
            if op == ca.OP_CONST:
                prog.append(_Instr(op, out[0], -1, -1, float(f.instruction_constant(k)), False))
                deps[out[0]] = 0
                cmp_of.pop(out[0], None)
                continue
            if op not in _UNARY and op not in _BINARY:
                raise Unsupported(f"operation '{_OP_NAMES.get(op, op)}'")
            a = ins[0]
            b = ins[1] if len(ins) > 1 and op in _BINARY else -1
            mask = deps.get(a, 0) | (deps.get(b, 0) if b >= 0 else 0)
            if op == ca.OP_SIGN:
                jumps |= deps.get(a, 0)
            pair = False
            if op == ca.OP_ADD and a in cmp_of and b in cmp_of:
                (_, p1, q1), (_, p2, q2) = cmp_of[a], cmp_of[b]
                pair = cmp_of[a][0] == cmp_of[b][0] == ca.OP_LE and (p1, q1) == (q2, p2)
            prog.append(_Instr(op, out[0], a, b, 0.0, pair))
            deps[out[0]] = mask
            if op == ca.OP_LE:
                cmp_of[out[0]] = (op, a, b)
            else:
                cmp_of.pop(out[0], None)
        self._prog = prog
        self._names = names
        self.depends = tuple(sorted(n for i, n in enumerate(names) if used >> i & 1))
        """Names of the symbols the expression reads (sorted)."""
        self.jumps = frozenset(n for i, n in enumerate(names) if jumps >> i & 1)
        """Names of the symbols that reach a ``sign``: its derivative in them has an impulse."""

    def evaluate(self, box: Mapping[str, tuple[float, float]]) -> IvValue:
        """Interval value (of the first output) with each symbol ranging over ``box[name]``.

        Returns
        -------
        mpmath.iv.mpf

        Raises
        ------
        Undefined
            When the expression may be undefined somewhere in the box.
        """
        result = self.evaluate_all(box)[0]
        if result is None:
            raise Undefined("the expression may be undefined in the box")
        return result

    def evaluate_all(self, box: Mapping[str, tuple[float, float]]) -> list[IvValue | None]:
        """Interval value of every output over the box; None where an output may be
        undefined (log or sqrt of a negative part, ...)."""
        vals = [iv.mpf([float(box[n][0]), float(box[n][1])]) if n in box else None
                for n in self._names]
        w: list[IvValue] = [None] * self._n_work
        results: list[IvValue | None] = [iv.mpf(0)] * self.n_out
        for ins in self._prog:
            op = ins.op
            if op == ca.OP_INPUT:
                v = vals[ins.a]
                if v is None:
                    raise Unsupported(f"symbol {self._names[ins.a]} has no interval")
                w[ins.out] = v
            elif op == ca.OP_CONST:
                if not math.isfinite(ins.const):
                    w[ins.out] = _WHOLE
                else:
                    w[ins.out] = iv.mpf(ins.const)
            elif op == ca.OP_OUTPUT:
                results[ins.out] = None if w[ins.a] is _UNDEF else w[ins.a]
            elif ins.b >= 0:
                a, b = w[ins.a], w[ins.b]
                if a is _UNDEF or b is _UNDEF:
                    w[ins.out] = _UNDEF
                    continue
                r = _BINARY[op](a, b)
                if ins.pair:   # (p <= q) + (q <= p) is 1 or 2 for real p, q
                    r = iv.mpf([max(1.0, float(r.a)), min(2.0, float(r.b))])
                w[ins.out] = r
            else:
                a = w[ins.a]
                w[ins.out] = _UNDEF if a is _UNDEF else _UNARY[op](a)
        return results


def bound_abs(prog: IntervalProgram, box: Mapping[str, tuple[float, float]]) -> float:
    """Upper bound of |expr| over the box (float, ≥ the true sup; inf when unbounded)."""
    try:
        val = prog.evaluate(box)
    except (ZeroDivisionError, ValueError, OverflowError) as exc:
        if isinstance(exc, Unsupported):
            raise
        return math.inf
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


def sup_abs(expr: ca.SX | IntervalProgram, symbols: Symbols, box: Box,
            max_boxes: int = 400, rtol: float = 0.01) -> SupBound:
    """Branch-and-bound enclosure of sup |expr| over a box.

    Bisects the box where the interval upper bound is largest until the gap to
    the best sampled value is below ``rtol`` or ``max_boxes`` is reached. The
    upper bound stays sound throughout.

    Parameters
    ----------
    expr : casadi.SX or IntervalProgram
    symbols : sequence of (str, casadi.SX)
        The named symbols ``expr`` may depend on.
    box : dict
        name -> (low, high) for every symbol ``expr`` depends on.
    """
    prog = expr if isinstance(expr, IntervalProgram) else IntervalProgram(expr, symbols)
    syms = [s for s in prog.depends if s in box]
    if not syms:
        v = bound_abs(prog, box)
        return SupBound(v, v, 1)
    base: Box = {s: box[s] for s in syms}
    widths = {s: (box[s][1] - box[s][0]) or 1.0 for s in syms}
    counter = itertools.count()

    def point_value(b: Box) -> float:
        mid = {s: (0.5 * (lo + hi),) * 2 for s, (lo, hi) in b.items()}
        return bound_abs(prog, mid)

    best = point_value(base)
    heap: list[tuple[float, int, Box]] = [(-bound_abs(prog, base), next(counter), base)]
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
            heapq.heappush(heap, (-bound_abs(prog, child), next(counter), child))
            n += 1
    return SupBound(-heap[0][0], best, n)
