"""A CasADi SX function evaluated on many points at once with numpy.

The grids of the sampled-data check evaluate one function at 10⁵ points; CasADi's
SX virtual machine does that point by point. Walking the function's instruction
list once with numpy arrays (one ufunc per instruction over all points) gives the
same IEEE operations on each point, several times faster. Only the operations the
design's expressions use are mapped; anything else returns None and the caller
falls back to CasADi.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from dcarc_gen.design.types import FloatArray

_A = Any   # a numpy array or a numpy scalar (constants)


def _sign(a: _A) -> _A:
    return np.sign(a)


_UNARY: dict[int, Callable[[_A], _A]] = {
    ca.OP_ASSIGN: lambda a: a, ca.OP_NEG: np.negative, ca.OP_SQ: lambda a: a * a,
    ca.OP_TWICE: lambda a: a + a, ca.OP_INV: lambda a: 1.0 / a, ca.OP_SQRT: np.sqrt,
    ca.OP_EXP: np.exp, ca.OP_LOG: np.log, ca.OP_SIN: np.sin, ca.OP_COS: np.cos,
    ca.OP_TAN: np.tan, ca.OP_TANH: np.tanh, ca.OP_ATAN: np.arctan, ca.OP_FABS: np.abs,
    ca.OP_SIGN: _sign, ca.OP_NOT: lambda a: (a == 0).astype(float),
}
_BINARY: dict[int, Callable[[_A, _A], _A]] = {
    ca.OP_ADD: np.add, ca.OP_SUB: np.subtract, ca.OP_MUL: np.multiply,
    ca.OP_DIV: np.divide, ca.OP_POW: np.power, ca.OP_CONSTPOW: np.power,
    ca.OP_FMIN: np.fmin, ca.OP_FMAX: np.fmax,
    ca.OP_LT: lambda a, b: (a < b).astype(float), ca.OP_LE: lambda a, b: (a <= b).astype(float),
    ca.OP_IF_ELSE_ZERO: lambda c, x: np.where(c != 0, x, 0.0),
}


def evaluate_columns(f: ca.Function, *columns: FloatArray) -> list[FloatArray] | None:
    """Every scalar output of the SX function ``f`` at each column of the inputs
    (``columns[i]`` is nnz_in(i) × N), or None when ``f`` uses an operation not mapped."""
    if not f.is_a("SXFunction"):
        return None
    N = columns[0].shape[1]
    work: list[Any] = [None] * f.sz_w()
    outs = [np.zeros(N) for _ in range(f.n_out())]
    with np.errstate(all="ignore"):
        for k in range(f.n_instructions()):
            op = f.instruction_id(k)
            ins = f.instruction_input(k)
            o = f.instruction_output(k)
            if op == ca.OP_INPUT:
                work[o[0]] = columns[ins[0]][ins[1]]
            elif op == ca.OP_OUTPUT:
                outs[o[0]] = np.broadcast_to(work[ins[0]], (N,)).astype(float)
            elif op == ca.OP_CONST:
                work[o[0]] = np.float64(f.instruction_constant(k))
            elif op in _BINARY and len(ins) > 1:
                work[o[0]] = _BINARY[op](work[ins[0]], work[ins[1]])
            elif op in _UNARY:
                work[o[0]] = _UNARY[op](work[ins[0]])
            else:
                return None
    return outs
