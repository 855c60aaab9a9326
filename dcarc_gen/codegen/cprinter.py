"""A small C printer over CasADi's SX instruction list.

CasADi's own code generator only changes a typedef for single precision
(literals stay double, ``sin`` instead of ``sinf``), exports helper symbols
under the function's bare name and does not compile under ``-Wall -Wextra
-Werror`` (codegen notes 1, 2, 5). This printer walks the instruction list of
an SX :class:`casadi.Function` after CasADi's common-subexpression
elimination and prints one C99 function with

* typed, prefixed, explicit pointer arguments (one per input and output);
* literals and math functions of the chosen precision (``1.5f``, ``sinf``);
* ``(void)`` casts for inputs a function does not read.

CasADi's generator is still used in the tests, as an independent oracle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class CPrecision:
    """Literal and function spelling for one floating-point type."""

    name: str           # "double" or "single"
    ctype: str          # "double" or "float"
    suffix: str         # "" or "f"

    def literal(self, value: float) -> str:
        if not math.isfinite(value):
            raise ValueError(f"non-finite constant {value!r} in the control law")
        if self.name == "single":
            text = str(np.float32(value))  # shortest digits that round-trip in float32
        else:
            text = repr(float(value))  # shortest digits that round-trip in float64
        if "e" not in text and "." not in text:
            text += ".0"
        if "inf" in text or "nan" in text:
            raise ValueError(f"constant {value!r} overflows {self.ctype}")
        return text + self.suffix

    def fn(self, name: str) -> str:
        return name + self.suffix


DOUBLE = CPrecision("double", "double", "")
SINGLE = CPrecision("single", "float", "f")


def precision(name: str) -> CPrecision:
    return {"double": DOUBLE, "single": SINGLE}[name]


_UNARY = {ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan", ca.OP_EXP: "exp",
          ca.OP_LOG: "log", ca.OP_SQRT: "sqrt", ca.OP_TANH: "tanh", ca.OP_ATAN: "atan",
          ca.OP_FABS: "fabs", ca.OP_ASIN: "asin", ca.OP_ACOS: "acos", ca.OP_SINH: "sinh",
          ca.OP_COSH: "cosh", ca.OP_FLOOR: "floor", ca.OP_CEIL: "ceil", ca.OP_ERF: "erf",
          ca.OP_EXPM1: "expm1", ca.OP_LOG1P: "log1p", ca.OP_ASINH: "asinh",
          ca.OP_ACOSH: "acosh", ca.OP_ATANH: "atanh"}
_BINARY_FN = {ca.OP_POW: "pow", ca.OP_CONSTPOW: "pow", ca.OP_FMIN: "fmin", ca.OP_FMAX: "fmax",
              ca.OP_ATAN2: "atan2", ca.OP_HYPOT: "hypot", ca.OP_FMOD: "fmod",
              ca.OP_COPYSIGN: "copysign"}
_BINARY_OP = {ca.OP_ADD: "+", ca.OP_SUB: "-", ca.OP_MUL: "*", ca.OP_DIV: "/"}
_COMPARE = {ca.OP_LT: "<", ca.OP_LE: "<=", ca.OP_EQ: "==", ca.OP_NE: "!=",
            ca.OP_AND: "&&", ca.OP_OR: "||"}


@dataclass
class CFunction:
    """A printed C function: its signature and body lines."""

    name: str
    inputs: list        # (name, size)
    outputs: list       # (name, size)
    body: list          # lines, without indentation
    n_instructions: int
    used_math: set      # math functions called (for documentation/tests)

    def signature(self, real: str) -> str:
        args = [f"const {real} *{n}" for n, _ in self.inputs]
        args += [f"{real} *{n}" for n, _ in self.outputs]
        return f"void {self.name}({', '.join(args) or 'void'})"


def print_function(f: ca.Function, cname: str, prec: CPrecision) -> CFunction:
    """Print an SX Function with dense inputs and outputs as one C function.

    Parameters
    ----------
    f : casadi.Function
        An SX function; outputs are densified, CSE is applied.
    cname : str
        The C name of the printed function (carry the controller's prefix).
    prec : CPrecision
        Spelling of literals and math functions.

    Returns
    -------
    CFunction
    """
    sx_in = [f.sx_in(i) for i in range(f.n_in())]
    sx_out = [ca.densify(v) for v in f.call(sx_in)]
    g = ca.Function(cname, sx_in, sx_out, f.name_in(), f.name_out(), {"cse": True})
    in_names = [_c_name(n) for n in g.name_in()]
    out_names = [_c_name(n) for n in g.name_out()]
    in_sizes = [g.nnz_in(i) for i in range(g.n_in())]
    out_sizes = [g.nnz_out(i) for i in range(g.n_out())]
    real = prec.ctype
    body: list = []
    used_inputs: set = set()
    used_math: set = set()
    nwork = 0
    lines: list = []
    for k in range(g.n_instructions()):
        op = g.instruction_id(k)
        o = g.instruction_output(k)
        i = g.instruction_input(k)
        if op == ca.OP_OUTPUT:
            lines.append(f"{out_names[o[0]]}[{o[1]}] = w{i[0]};")
            continue
        dst = f"w{o[0]}"
        nwork = max(nwork, o[0] + 1)
        a = [f"w{j}" for j in i]
        if op == ca.OP_INPUT:
            used_inputs.add(i[0])
            rhs = f"{in_names[i[0]]}[{i[1]}]"
        elif op == ca.OP_CONST:
            rhs = prec.literal(float(g.instruction_constant(k)))
        elif op in _BINARY_OP:
            rhs = f"{a[0]} {_BINARY_OP[op]} {a[1]}"
        elif op == ca.OP_NEG:
            rhs = f"-{a[0]}"
        elif op == ca.OP_SQ:
            rhs = f"{a[0]} * {a[0]}"
        elif op == ca.OP_TWICE:
            rhs = f"{a[0]} + {a[0]}"
        elif op == ca.OP_INV:
            rhs = f"{prec.literal(1.0)} / {a[0]}"
        elif op == ca.OP_ASSIGN:
            rhs = a[0]
        elif op == ca.OP_SIGN:
            one, zero = prec.literal(1.0), prec.literal(0.0)
            rhs = f"({a[0]} < {zero} ? -{one} : ({a[0]} > {zero} ? {one} : {a[0]}))"
        elif op in _UNARY:
            fn = prec.fn(_UNARY[op])
            used_math.add(fn)
            rhs = f"{fn}({a[0]})"
        elif op in _BINARY_FN:
            fn = prec.fn(_BINARY_FN[op])
            used_math.add(fn)
            rhs = f"{fn}({a[0]}, {a[1]})"
        elif op in _COMPARE:
            rhs = f"({real})({a[0]} {_COMPARE[op]} {a[1]})"
        elif op == ca.OP_NOT:
            rhs = f"({real})(!{a[0]})"
        elif op == ca.OP_IF_ELSE_ZERO:
            rhs = f"({a[0]} ? {a[1]} : {prec.literal(0.0)})"
        else:
            raise NotImplementedError(f"CasADi operation {op} is not supported by the C "
                                      "printer")
        lines.append(f"{dst} = {rhs};")
    if nwork:
        decl = ", ".join(f"w{j}" for j in range(nwork))
        body.append(f"{real} {decl};")
    for j, (nm, size) in enumerate(zip(in_names, in_sizes)):
        if j not in used_inputs:
            body.append(f"(void){nm};")
    for nm, size in zip(out_names, out_sizes):
        if size == 0:
            body.append(f"(void){nm};")
    body.extend(lines)
    return CFunction(name=cname, inputs=list(zip(in_names, in_sizes)),
                     outputs=list(zip(out_names, out_sizes)), body=body,
                     n_instructions=g.n_instructions(), used_math=used_math)


def _c_name(name: str) -> str:
    safe = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in name)
    return safe if not safe[0].isdigit() else "a" + safe
