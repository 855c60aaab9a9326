"""Claims proved over the whole box: interval branch and bound with a budget.

A grid can find a counter-example but never prove a bound between its points,
so everything the certificate relies on (the reference inside the domain, f, φ,
δ finite and δ ≥ 0, an explicit δ_φ ≥ 0, the gain condition [34]/[55]) and every
maximum the report states is settled here: **proved** (the interval enclosure
over every remaining box satisfies the claim), **refuted** (a point where the
claim fails, found while splitting) or **undecided** (the budget ran out; the
design then says NOT CERTIFIED and why).
"""

from __future__ import annotations

import heapq
import itertools
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import casadi as ca

from dcarc_gen.design.intervals import Box, IntervalProgram, Symbols

PROOF_BOXES = 2000     # budget of one claim (boxes evaluated)
REPORT_BOXES = 32      # budget of one reported maximum (a proved bound, maybe loose)
REPORT_RTOL = 0.05     # a reported maximum stops splitting within 5 % of the sampled one
FINITE = sys.float_info.max

Status = Literal["proved", "refuted", "undecided"]


@dataclass(frozen=True)
class Maximum:
    """Enclosure of the maximum of g over a box: ``sampled ≤ max g ≤ upper``.

    ``at`` is where ``sampled`` was found (a counter-example when a claim is
    refuted), or the centre of the worst remaining box when undecided.
    """

    upper: float
    sampled: float
    at: dict[str, float]
    boxes: int
    status: Status


def _split(box: Box, names: Sequence[str], widths: Mapping[str, float]) -> tuple[Box, Box]:
    s = max(names, key=lambda q: (box[q][1] - box[q][0]) / widths[q])
    lo, hi = box[s]
    mid = 0.5 * (lo + hi)
    return {**box, s: (lo, mid)}, {**box, s: (mid, hi)}


def _centre(box: Box) -> dict[str, float]:
    return {k: 0.5 * (lo + hi) for k, (lo, hi) in box.items()}


def _upper(prog: IntervalProgram, box: Mapping[str, tuple[float, float]]) -> float:
    val = prog.evaluate_all(box)[0]
    if val is None:
        return math.inf
    return math.inf if math.isnan(val[1]) else val[1]


def _point_lower(prog: IntervalProgram, point: Mapping[str, float]) -> float:
    """A lower bound of g at ``point`` (inf where g is undefined there)."""
    val = prog.evaluate_all({k: (v, v) for k, v in point.items()})[0]
    if val is None:
        return math.inf
    return math.inf if math.isnan(val[0]) else val[0]


def maximum(expr: ca.SX | IntervalProgram, symbols: Symbols, box: Box,
            limit: float | None = None, rtol: float = REPORT_RTOL,
            max_boxes: int = PROOF_BOXES) -> Maximum:
    """Branch and bound on max g over ``box``.

    With ``limit``: decide g ≤ limit (stops as soon as it is proved or refuted).
    Without: enclose the maximum until ``upper − sampled ≤ rtol·|sampled|``.
    A point where g is undefined counts as +inf (it refutes any limit).

    Parameters
    ----------
    expr : casadi.SX or IntervalProgram
        Scalar expression of the named ``symbols``.
    symbols : sequence of (str, casadi.SX)
    box : dict
        name -> (low, high), for every symbol the expression reads.
    """
    prog = expr if isinstance(expr, IntervalProgram) else IntervalProgram(expr, symbols)
    names = [s for s in prog.depends if s in box]
    root: Box = {s: box[s] for s in names}
    widths = {s: (root[s][1] - root[s][0]) or 1.0 for s in names}
    at = _centre(root)
    best = _point_lower(prog, at)
    counter = itertools.count()
    heap: list[tuple[float, int, Box]] = [(-_upper(prog, root), next(counter), root)]
    n = 1

    def result(status: Status) -> Maximum:
        upper = -heap[0][0] if heap else best
        worst = at if status != "undecided" or not heap else _centre(heap[0][2])
        return Maximum(max(upper, best), best, worst, n, status)

    while True:
        upper = -heap[0][0]
        if limit is not None:
            if best > limit:
                return result("refuted")
            if upper <= limit:
                return result("proved")
        elif upper - best <= rtol * max(abs(best), 1e-300):
            return result("proved")
        if n >= max_boxes or not names:
            return result("undecided")
        _, _, b = heapq.heappop(heap)
        for child in _split(b, names, widths):
            p = _centre(child)
            v = _point_lower(prog, p)
            if v > best:
                best, at = v, p
            heapq.heappush(heap, (-_upper(prog, child), next(counter), child))
            n += 1


def minimum(expr: ca.SX, symbols: Symbols, box: Box, limit: float | None = None,
            rtol: float = REPORT_RTOL, max_boxes: int = PROOF_BOXES) -> Maximum:
    """:func:`maximum` of −g, returned for g: ``upper`` is a proved lower bound of
    min g, ``sampled`` an upper one; with ``limit``, decides g ≥ limit."""
    m = maximum(-ca.SX(expr), symbols, box, None if limit is None else -limit, rtol,
                max_boxes)
    return Maximum(-m.upper, -m.sampled, m.at, m.boxes, m.status)


def finite(expr: ca.SX, symbols: Symbols, box: Box, max_boxes: int = PROOF_BOXES) -> Maximum:
    """Decide that g is defined and bounded on the box (|g| ≤ the largest double)."""
    return maximum(ca.fabs(ca.SX(expr)), symbols, box, FINITE, max_boxes=max_boxes)


def describe(point: Mapping[str, float]) -> str:
    """``x1 = 0.01, t = 2`` for messages."""
    return ", ".join(f"{k} = {v:.6g}" for k, v in sorted(point.items()))


@dataclass(frozen=True)
class Maxima:
    """Proved upper bounds and sampled maxima of several outputs over one box."""

    upper: tuple[float, ...]
    sampled: tuple[float, ...]
    boxes: int


def maxima(prog: IntervalProgram, box: Box, rtol: float = REPORT_RTOL,
           max_boxes: int = REPORT_BOXES) -> Maxima:
    """Branch and bound on every output of ``prog`` at once (one evaluation per box).

    Splits the box whose worst output exceeds its best sampled value the most
    (relative), until every output's gap is within ``rtol`` or the budget is used.
    Each ``upper`` is a proved bound of that output's maximum (inf when unbounded
    or undefined somewhere).
    """
    names = [s for s in prog.depends if s in box]
    root: Box = {s: box[s] for s in names}
    widths = {s: (root[s][1] - root[s][0]) or 1.0 for s in names}
    k = prog.n_out

    def uppers(b: Box) -> list[float]:
        vals = prog.evaluate_all(b)
        return [math.inf if v is None or math.isnan(v[1]) else v[1] for v in vals]

    def lowers(p: Mapping[str, float]) -> list[float]:
        # sampled values only decide when to stop splitting: a float evaluation will do
        return [math.inf if math.isnan(v) else v for v in prog.value_at(p)]

    best = lowers(_centre(root))
    leaves: list[tuple[list[float], Box]] = [(uppers(root), root)]
    n = 1

    def gap(u: list[float]) -> float:
        return max((u[j] - best[j]) / max(abs(best[j]), 1e-300) for j in range(k))

    while n < max_boxes and names:
        i = max(range(len(leaves)), key=lambda m: gap(leaves[m][0]))
        if gap(leaves[i][0]) <= rtol:
            break
        _, b = leaves.pop(i)
        for child in _split(b, names, widths):
            best = [max(a, c) for a, c in zip(best, lowers(_centre(child)))]
            leaves.append((uppers(child), child))
            n += 1
    top = [max(max(u[j] for u, _ in leaves), best[j]) for j in range(k)]
    return Maxima(tuple(top), tuple(best), n)


@dataclass(frozen=True)
class SupBound:
    """Result of :func:`sup_abs`: ``lower ≤ sup|g| ≤ upper``."""

    upper: float
    lower: float
    boxes: int


def sup_abs(expr: ca.SX, symbols: Symbols, box: Box, max_boxes: int = 400,
            rtol: float = 0.01) -> SupBound:
    """Branch-and-bound enclosure of sup |expr| over a box (:func:`maximum` of |expr|,
    until the gap to the best sampled value is below ``rtol`` or the budget is used)."""
    m = maximum(ca.fabs(ca.SX(expr)), symbols, box, rtol=rtol, max_boxes=max_boxes)
    return SupBound(m.upper, m.sampled, m.boxes)
