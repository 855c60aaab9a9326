"""Sound interval arithmetic over CasADi expressions, in floating point rounded outward.

An expression is compiled once into the instruction list of a CasADi
``Function`` and evaluated over boxes, so an upper bound of |g| over a box is
never below the true supremum. Intervals are pairs of floats:

* ``+ − × ÷`` and ``sqrt`` are correctly rounded in IEEE 754, so widening each
  computed endpoint by one ulp outward (``math.nextafter``) encloses the exact
  result; a sum is widened only on the side its exact rounding error (Knuth's
  TwoSum) says, and products with a zero factor are exact, so that an exact 0
  stays 0 (``sqrt(x + 0.5)`` at x = −0.5 is defined);
* ``exp log sin cos tan tanh atan`` and ``x**c`` come from the C library, whose
  error is below 1 ulp on the platforms Python supports (glibc documents its
  bounds); endpoints are widened by :data:`LIBM_ULPS` ulps. Monotone functions
  are evaluated at the endpoints; sin and cos add ±1 when the interval may
  contain an extremum, tan is unbounded when it may contain a pole (both tests
  are conservative).

Used for the ``auto`` regressor-error bound δ_φ of [10]/[23] and the proofs of
:mod:`dcarc_gen.design.proofs`. Neither sympy nor mpmath is on this path (their
imports cost more than a design); the tests check the enclosures against dense
sampling and against mpmath's interval arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import TypeAlias

import casadi as ca
import numpy as np

Interval: TypeAlias = tuple[float, float]
"""(low, high), low ≤ high; ±inf allowed."""

Box: TypeAlias = dict[str, tuple[float, float]]
"""Symbol name -> (low, high)."""

Symbols: TypeAlias = Sequence[tuple[str, ca.SX]]
"""(name, scalar CasADi symbol) pairs an expression may depend on."""

LIBM_ULPS = 3   # widening of C-library function values, in ulps


class NotLipschitz(ValueError):
    """The derivative has an impulse (a ``sign`` of the variable): no finite bound."""


class Unsupported(ValueError):
    """An operation (or a free symbol) this evaluator does not know."""


class Undefined(ValueError):
    """The expression may be undefined in the box (log or sqrt of a negative part,
    a non-integer power of a negative base): no real enclosure exists."""


INF = math.inf
WHOLE: Interval = (-INF, INF)
_UNIT: Interval = (0.0, 1.0)
_PI = math.pi
_nextafter = math.nextafter


def _dn(x: float) -> float:
    return _nextafter(x, -INF)


def _up(x: float) -> float:
    return _nextafter(x, INF)


def _dn_k(x: float) -> float:
    for _ in range(LIBM_ULPS):
        x = _nextafter(x, -INF)
    return x


def _up_k(x: float) -> float:
    for _ in range(LIBM_ULPS):
        x = _nextafter(x, INF)
    return x


def _clean(lo: float, hi: float) -> Interval:
    return (-INF if lo != lo else lo, INF if hi != hi else hi)


def _sum_lo(x: float, y: float) -> float:
    """A float ≤ x + y: the rounded sum, lowered by one ulp unless it is exact or above
    (the rounding error comes from Knuth's TwoSum, which is exact)."""
    s = x + y
    if not math.isfinite(s):
        return s
    yy = s - x
    err = (x - (s - yy)) + (y - yy)
    return s if err >= 0.0 else _dn(s)


def _sum_hi(x: float, y: float) -> float:
    """A float ≥ x + y (see :func:`_sum_lo`)."""
    s = x + y
    if not math.isfinite(s):
        return s
    yy = s - x
    err = (x - (s - yy)) + (y - yy)
    return s if err <= 0.0 else _up(s)


def _add(a: Interval, b: Interval) -> Interval:
    return _clean(_sum_lo(a[0], b[0]), _sum_hi(a[1], b[1]))


def _sub(a: Interval, b: Interval) -> Interval:
    return _clean(_sum_lo(a[0], -b[1]), _sum_hi(a[1], -b[0]))


def _plo(x: float, y: float) -> float:
    """A float ≤ x·y (exact when a factor is 0, also for 0 × inf = 0 of intervals)."""
    return 0.0 if x == 0.0 or y == 0.0 else _dn(x * y)


def _phi(x: float, y: float) -> float:
    """A float ≥ x·y (see :func:`_plo`)."""
    return 0.0 if x == 0.0 or y == 0.0 else _up(x * y)


def _mul(a: Interval, b: Interval) -> Interval:
    """The interval product by the signs of the endpoints (two products but in one case)."""
    a0, a1 = a
    b0, b1 = b
    if a0 >= 0.0:
        if b0 >= 0.0:
            return (_plo(a0, b0), _phi(a1, b1))
        if b1 <= 0.0:
            return (_plo(a1, b0), _phi(a0, b1))
        return (_plo(a1, b0), _phi(a1, b1))
    if a1 <= 0.0:
        if b0 >= 0.0:
            return (_plo(a0, b1), _phi(a1, b0))
        if b1 <= 0.0:
            return (_plo(a1, b1), _phi(a0, b0))
        return (_plo(a0, b1), _phi(a0, b0))
    if b0 >= 0.0:
        return (_plo(a0, b1), _phi(a1, b1))
    if b1 <= 0.0:
        return (_plo(a1, b0), _phi(a0, b0))
    return (min(_plo(a0, b1), _plo(a1, b0)), max(_phi(a0, b0), _phi(a1, b1)))


def _div(a: Interval, b: Interval) -> Interval | None:
    if a[0] == 0.0 and a[1] == 0.0 and not (b[0] <= 0.0 <= b[1]):
        return (0.0, 0.0)
    if b[0] <= 0.0 <= b[1]:
        if b[0] == 0.0 and b[1] == 0.0:
            return None
        return WHOLE
    q = (a[0] / b[0], a[0] / b[1], a[1] / b[0], a[1] / b[1])
    return _clean(_dn(min(q)), _up(max(q)))


def _neg(a: Interval) -> Interval:
    return (-a[1], -a[0])


def _sq(a: Interval) -> Interval:
    lo, hi = a
    if lo >= 0.0:
        return (max(0.0, _dn(lo * lo)) if lo else 0.0, _up(hi * hi))
    if hi <= 0.0:
        return (max(0.0, _dn(hi * hi)) if hi else 0.0, _up(lo * lo))
    return (0.0, _up(max(lo * lo, hi * hi)))


def _monotone(f: Callable[[float], float], a: Interval, lo_cap: float = -INF,
              hi_cap: float = INF) -> Interval:
    def ev(x: float) -> float:
        try:
            return f(x)
        except OverflowError:
            return INF
    return (max(lo_cap, _dn_k(ev(a[0]))), min(hi_cap, _up_k(ev(a[1]))))


def _exp(a: Interval) -> Interval:
    return _monotone(math.exp, a, 0.0)


def _log(a: Interval) -> Interval | None:
    if not a[0] > 0.0:
        return None
    return _monotone(math.log, a)


def _sqrt(a: Interval) -> Interval | None:
    if not a[0] >= 0.0:
        return None
    return (max(0.0, _dn(math.sqrt(a[0]))), _up(math.sqrt(a[1])) if a[1] < INF else INF)


def _contains_point(a: Interval, phase: float, period: float) -> bool:
    """Whether [a] may contain phase + k·period for an integer k (conservative)."""
    slack = 1e-9 * max(1.0, abs(a[0]), abs(a[1]))
    k_lo = math.ceil((a[0] - slack - phase) / period)
    return k_lo * period + phase <= a[1] + slack


def _trig(f: Callable[[float], float], a: Interval, top: float, bottom: float) -> Interval:
    """sin or cos over [a]: endpoint values, ±1 where the maximum (minimum) at
    ``top`` (``bottom``) + 2kπ may lie inside."""
    if not (math.isfinite(a[0]) and math.isfinite(a[1])) or a[1] - a[0] >= 2 * _PI:
        return (-1.0, 1.0)
    v0, v1 = f(a[0]), f(a[1])
    lo = max(-1.0, _dn_k(min(v0, v1)))
    hi = min(1.0, _up_k(max(v0, v1)))
    if _contains_point(a, top, 2 * _PI):
        hi = 1.0
    if _contains_point(a, bottom, 2 * _PI):
        lo = -1.0
    return (lo, hi)


def _sin(a: Interval) -> Interval:
    return _trig(math.sin, a, 0.5 * _PI, -0.5 * _PI)


def _cos(a: Interval) -> Interval:
    return _trig(math.cos, a, 0.0, _PI)


def _tan(a: Interval) -> Interval:
    if not (math.isfinite(a[0]) and math.isfinite(a[1])) or a[1] - a[0] >= _PI \
            or _contains_point(a, 0.5 * _PI, _PI):
        return WHOLE
    return _monotone(math.tan, a)


def _tanh(a: Interval) -> Interval:
    return _monotone(math.tanh, a, -1.0, 1.0)


def _atan(a: Interval) -> Interval:
    return _monotone(math.atan, a, -_up(0.5 * _PI), _up(0.5 * _PI))


def _abs(a: Interval) -> Interval:
    lo, hi = a
    if lo >= 0.0:
        return a
    if hi <= 0.0:
        return (-hi, -lo)
    return (0.0, max(-lo, hi))


def _sign(a: Interval) -> Interval:
    lo, hi = a
    if lo > 0:
        return (1.0, 1.0)
    if hi < 0:
        return (-1.0, -1.0)
    return (-1.0 if lo < 0 else 0.0, 1.0 if hi > 0 else 0.0)


def _ipow(a: Interval, n: int) -> Interval | None:
    """a**n for an integer n (even powers through |a|, negative through 1/a**|n|)."""
    if n == 0:
        return (1.0, 1.0)
    if n < 0:
        p = _ipow(a, -n)
        return None if p is None else _div((1.0, 1.0), p)
    if n == 1:
        return a
    if n == 2:
        return _sq(a)
    base = _abs(a) if n % 2 == 0 else a

    def pw(x: float) -> float:
        return float(x ** n)
    return _monotone(pw, base)


def _pow_const(a: Interval, c: float) -> Interval | None:
    if c == int(c) and abs(c) <= 64:
        return _ipow(a, int(c))
    if c == 0.5:
        return _sqrt(a)
    r = _log(a)
    return None if r is None else _exp(_mul((c, c), r))


def _pow(a: Interval, b: Interval) -> Interval | None:
    if b[0] == b[1]:
        return _pow_const(a, b[0])
    r = _log(a)
    return None if r is None else _exp(_mul(b, r))


def _compare(a: Interval, b: Interval, strict: bool) -> Interval:
    """a < b (``strict``) or a <= b as an interval of truth values."""
    if (a[1] < b[0]) or (not strict and a[1] <= b[0]):
        return (1.0, 1.0)
    if (b[1] < a[0]) or (strict and b[1] <= a[0]):
        return (0.0, 0.0)
    return _UNIT


def _if_else_zero(c: Interval, x: Interval) -> Interval:
    if c[0] > 0 or c[1] < 0:
        return x
    if c[0] == 0 and c[1] == 0:
        return (0.0, 0.0)
    return (min(x[0], 0.0), max(x[1], 0.0))


def _not(a: Interval) -> Interval:
    if a[0] == 0 and a[1] == 0:
        return (1.0, 1.0)
    if a[0] > 0 or a[1] < 0:
        return (0.0, 0.0)
    return _UNIT


_UNARY: dict[int, Callable[[Interval], Interval | None]] = {
    ca.OP_ASSIGN: lambda a: a, ca.OP_NEG: _neg, ca.OP_SQ: _sq,
    ca.OP_TWICE: lambda a: (2.0 * a[0], 2.0 * a[1]),
    ca.OP_INV: lambda a: _div((1.0, 1.0), a), ca.OP_SQRT: _sqrt,
    ca.OP_EXP: _exp, ca.OP_LOG: _log, ca.OP_SIN: _sin, ca.OP_COS: _cos,
    ca.OP_TAN: _tan, ca.OP_TANH: _tanh, ca.OP_ATAN: _atan, ca.OP_FABS: _abs,
    ca.OP_SIGN: _sign, ca.OP_NOT: _not,
}
_BINARY: dict[int, Callable[[Interval, Interval], Interval | None]] = {
    ca.OP_ADD: _add, ca.OP_SUB: _sub, ca.OP_MUL: _mul, ca.OP_DIV: _div,
    ca.OP_POW: _pow, ca.OP_CONSTPOW: _pow,
    ca.OP_FMIN: lambda a, b: (min(a[0], b[0]), min(a[1], b[1])),
    ca.OP_FMAX: lambda a, b: (max(a[0], b[0]), max(a[1], b[1])),
    ca.OP_LT: lambda a, b: _compare(a, b, True), ca.OP_LE: lambda a, b: _compare(a, b, False),
    ca.OP_IF_ELSE_ZERO: _if_else_zero,
}
_OP_NAMES = {getattr(ca, k): k[3:].lower() for k in dir(ca) if k.startswith("OP_")}


_INPUT, _OUTPUT, _CONST = ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST
_Instr: TypeAlias = tuple[int, int, int, int, float, bool]
"""(op, out, a, b, const, pair): ``pair`` marks an ADD of the two comparisons
(p <= q) + (q <= p), always in [1, 2]."""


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
        self._function = f
        self._compile(f, [n for n, _ in symbols], 0)

    @classmethod
    def of_function(cls, f: ca.Function, output: str) -> IntervalProgram:
        """The program of output ``output`` of the SX function ``f``, over ``f``'s own
        instruction list (the operations of ``f`` that output needs, as ``f`` orders them:
        what a printer of that list computes). Its symbols are named ``<input>_<k>``.

        Parameters
        ----------
        f : casadi.Function
            An SX function.
        output : str
            The name of one of its outputs.
        """
        self = cls.__new__(cls)
        names = [f"{f.name_in(i)}_{k}" for i in range(f.n_in()) for k in range(int(f.nnz_in(i)))]
        v = ca.SX.sym("v", len(names))
        parts, at = [], 0
        for i in range(f.n_in()):
            n = int(f.nnz_in(i))
            sp = f.sparsity_in(i)
            parts.append(ca.reshape(v[at:at + n], sp) if n else ca.SX(sp))
            at += n
        j = f.name_out().index(output)
        self._function = ca.Function("iv", [v], [ca.densify(f.call(parts)[j])])  # value_at
        self._compile(f, names, j)
        return self

    def _compile(self, f: ca.Function, names: list[str], output: int) -> None:
        """The interval program of output ``output`` of ``f``: the instructions it needs."""
        offset = [0]
        for i in range(f.n_in()):
            offset.append(offset[-1] + int(f.nnz_in(i)))
        keep = [False] * f.n_instructions()   # a backward slice: what the output needs
        needed: set[int] = set()
        for k in range(f.n_instructions() - 1, -1, -1):
            op = f.instruction_id(k)
            if op == ca.OP_OUTPUT:
                if f.instruction_output(k)[0] == output:
                    keep[k] = True
                    needed.add(f.instruction_input(k)[0])
                continue
            o = f.instruction_output(k)[0]
            if o in needed:
                keep[k] = True
                needed.discard(o)
                if op not in (ca.OP_INPUT, ca.OP_CONST):
                    ins = f.instruction_input(k)
                    needed.update(ins[:2] if op in _BINARY else ins[:1])
        self._n_work = f.sz_w()
        self.n_out = int(f.nnz_out(output))
        """Number of (scalar) outputs."""
        prog: list[_Instr] = []
        deps: dict[int, int] = {}          # work slot -> bit mask of the symbols it uses
        # slot -> (op, p, q) of the comparison (p <= q) it holds, p and q naming the values
        # compared as (slot, version): a slot's version counts the writes to it, so that a
        # pair is recognised by the values it compares, whatever the slots hold later
        cmp_of: dict[int, tuple[int, tuple[int, int], tuple[int, int]]] = {}
        version: dict[int, int] = {}

        def written(slot: int) -> None:
            cmp_of.pop(slot, None)
            version[slot] = version.get(slot, 0) + 1

        jumps = 0                          # symbols that feed a sign (a jump)
        used = 0
        for k in range(f.n_instructions()):
            if not keep[k]:
                continue
            op = f.instruction_id(k)
            ins = list(f.instruction_input(k))
            out = list(f.instruction_output(k))
            if op == ca.OP_INPUT:
                flat = offset[ins[0]] + ins[1]
                prog.append((op, out[0], flat, -1, 0.0, False))
                deps[out[0]] = 1 << flat
                used |= 1 << flat
                written(out[0])
                continue
            if op == ca.OP_OUTPUT:
                prog.append((op, out[1], ins[0], -1, 0.0, False))
                continue
            if op == ca.OP_CONST:
                prog.append((op, out[0], -1, -1, float(f.instruction_constant(k)), False))
                deps[out[0]] = 0
                written(out[0])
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
            prog.append((op, out[0], a, b, 0.0, pair))
            deps[out[0]] = mask
            read = (a, version.get(a, 0)), (b, version.get(b, 0))  # before the write below
            written(out[0])
            if op == ca.OP_LE:
                cmp_of[out[0]] = (op, *read)
        self._prog = prog
        self._names = names
        self.names = tuple(names)
        """Names of its symbols, in the order of the function's inputs."""
        self.depends = tuple(sorted(n for i, n in enumerate(names) if used >> i & 1))
        """Names of the symbols the expression reads (sorted)."""
        self.jumps = frozenset(n for i, n in enumerate(names) if jumps >> i & 1)
        """Names of the symbols that reach a ``sign``: its derivative in them has an impulse."""

    def evaluate(self, box: Mapping[str, tuple[float, float]]) -> Interval:
        """Interval value (of the first output) with each symbol ranging over ``box[name]``.

        Returns
        -------
        (float, float)

        Raises
        ------
        Undefined
            When the expression may be undefined somewhere in the box.
        """
        result = self.evaluate_all(box)[0]
        if result is None:
            raise Undefined("the expression may be undefined in the box")
        return result

    def value_at(self, point: Mapping[str, float]) -> list[float]:
        """Every output at a point in plain floating point (CasADi): an estimate, not an
        enclosure (NaN where undefined)."""
        x = [float(point.get(n, 0.0)) for n in self._names]
        out = self._function(x) if x else self._function(ca.DM(0, 1))
        return [float(v) for v in np.array(out, dtype=float).ravel()]

    def finite_everywhere(self, box: Mapping[str, tuple[float, float]]) -> bool:
        """Whether every intermediate value and output has a finite enclosure over the box.

        Each enclosure holds the value a program of the same operations computes in double
        precision (every endpoint is rounded outward by at least the rounding of the
        operation, libm values by :data:`LIBM_ULPS`), so True proves that such a program,
        run on inputs in the box, computes no infinity and no NaN anywhere."""
        try:
            return self._run(box, finite_only=True) is not None
        except (ZeroDivisionError, ValueError, OverflowError) as exc:
            if isinstance(exc, Unsupported):
                raise
            return False

    def evaluate_all(self, box: Mapping[str, tuple[float, float]]) -> list[Interval | None]:
        """Interval value of every output over the box; None where an output may be
        undefined (log or sqrt of a negative part, ...)."""
        out = self._run(box, finite_only=False)
        assert out is not None
        return out

    def _run(self, box: Mapping[str, tuple[float, float]], finite_only: bool
             ) -> list[Interval | None] | None:
        """The outputs over the box; with ``finite_only``, None as soon as one value's
        enclosure is undefined or not finite."""
        isfinite = math.isfinite
        vals = [(float(box[n][0]), float(box[n][1])) if n in box else None
                for n in self._names]
        w: list[Interval | None] = [None] * self._n_work
        results: list[Interval | None] = [(0.0, 0.0)] * self.n_out
        unary, binary = _UNARY, _BINARY
        for op, out, ia, ib, const, pair in self._prog:
            if op == _INPUT:
                v = vals[ia]
                if v is None:
                    raise Unsupported(f"symbol {self._names[ia]} has no interval")
                w[out] = v
            elif op == _CONST:
                w[out] = (const, const) if math.isfinite(const) else WHOLE
            elif op == _OUTPUT:
                results[out] = w[ia]
            elif ib >= 0:
                a, b = w[ia], w[ib]
                r = None if a is None or b is None else binary[op](a, b)
                if pair and r is not None:   # (p <= q) + (q <= p) is 1 or 2 for real p, q
                    r = (max(1.0, r[0]), min(2.0, r[1]))
                w[out] = r
            else:
                a = w[ia]
                w[out] = None if a is None else unary[op](a)
            if finite_only and op != _OUTPUT:
                r = w[out]
                if r is None or not (isfinite(r[0]) and isfinite(r[1])):
                    return None
        return results


def bound_abs(prog: IntervalProgram, box: Mapping[str, tuple[float, float]]) -> float:
    """Upper bound of |expr| over the box (float, ≥ the true sup; inf when unbounded)."""
    try:
        val = prog.evaluate(box)
    except (ZeroDivisionError, ValueError, OverflowError) as exc:
        if isinstance(exc, Unsupported):
            raise
        return math.inf
    lo, hi = val
    if math.isnan(lo) or math.isnan(hi):
        return math.inf
    return max(abs(lo), abs(hi))
