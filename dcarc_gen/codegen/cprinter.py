"""A small C printer over CasADi's SX instruction list.

CasADi's own code generator only changes a typedef for single precision
(literals stay double, ``sin`` instead of ``sinf``), exports helper symbols
under the function's bare name and does not compile under ``-Wall -Wextra
-Werror`` (theory §8). This printer walks the instruction list of
an SX :class:`casadi.Function` after CasADi's common-subexpression
elimination (:func:`prepare`) and prints one C99 function with

* a signature comment with the array sizes, typed explicit pointer arguments;
* three sections: the inputs (``(void)`` for inputs the function does not read;
  the others are read as ``x[k]`` where they are used, so that no value loaded
  early is held across a libm call), the intermediate terms in a few reused work
  variables, and the outputs written (output arrays must not overlap the inputs);
* literals and math functions of the chosen precision (``1.5f``, ``sinf``),
  constants written in place;
* ``fmax``/``fmin`` against a constant (the projection [4]) as plain comparisons,
  ``((v >= c) ? v : c)``: the value C's ``fmax(v, c)`` gives (c for a NaN v) without the
  library call (newlib's ``fmaxf`` calls ``__fpclassifyf`` twice on a Cortex-M);
* every line shorter than :data:`LINE_WIDTH` columns, ASCII only.

The values computed are those of CasADi's own evaluation of the prepared
function, operation for operation: the Python backend of the simulator
evaluates that same prepared function. CasADi's generator is still used in the
tests, as an independent oracle.
"""

from __future__ import annotations

import heapq
import math
import textwrap
from dataclasses import dataclass

import casadi as ca
import numpy as np

LINE_WIDTH = 99    # emitted lines are shorter than 100 columns
INDENT = "    "    # one level of indentation in the emitted C


@dataclass(frozen=True)
class CPrecision:
    """Literal and function spelling for one floating-point type."""

    name: str           # "double" or "single"
    ctype: str          # "double" or "float"
    suffix: str         # "" or "f"

    def literal(self, value: float) -> str:
        """The shortest C literal that reads back as ``value`` in this precision."""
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
        """The math function ``name`` of this precision (``sin`` -> ``sinf``)."""
        return name + self.suffix


DOUBLE = CPrecision("double", "double", "")
SINGLE = CPrecision("single", "float", "f")


def precision(name: str) -> CPrecision:
    """``"double"`` or ``"single"`` -> its :class:`CPrecision`."""
    return {"double": DOUBLE, "single": SINGLE}[name]


_UNARY_FN = {ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan", ca.OP_EXP: "exp",
             ca.OP_LOG: "log", ca.OP_SQRT: "sqrt", ca.OP_TANH: "tanh", ca.OP_ATAN: "atan",
             ca.OP_FABS: "fabs", ca.OP_ASIN: "asin", ca.OP_ACOS: "acos", ca.OP_SINH: "sinh",
             ca.OP_COSH: "cosh", ca.OP_FLOOR: "floor", ca.OP_CEIL: "ceil", ca.OP_ERF: "erf",
             ca.OP_EXPM1: "expm1", ca.OP_LOG1P: "log1p", ca.OP_ASINH: "asinh",
             ca.OP_ACOSH: "acosh", ca.OP_ATANH: "atanh"}
_BINARY_FN = {ca.OP_POW: "pow", ca.OP_CONSTPOW: "pow", ca.OP_FMIN: "fmin", ca.OP_FMAX: "fmax",
              ca.OP_ATAN2: "atan2", ca.OP_HYPOT: "hypot", ca.OP_FMOD: "fmod",
              ca.OP_COPYSIGN: "copysign"}
# fmax / fmin of a value and a constant, printed as a comparison (op of _CLAMP_OPS)
_CLAMP_MAX, _CLAMP_MIN = -1, -2
_CLAMP = {_CLAMP_MAX: ">=", _CLAMP_MIN: "<="}
_BINARY_OP = {ca.OP_ADD: "+", ca.OP_SUB: "-", ca.OP_MUL: "*", ca.OP_DIV: "/"}
_COMPARE = {ca.OP_LT: "<", ca.OP_LE: "<=", ca.OP_EQ: "==", ca.OP_NE: "!=",
            ca.OP_AND: "&&", ca.OP_OR: "||"}
_UNARY_OTHER = {ca.OP_NEG, ca.OP_SQ, ca.OP_TWICE, ca.OP_INV, ca.OP_SIGN, ca.OP_NOT}
_BINARY_OTHER = {ca.OP_IF_ELSE_ZERO}


def _arity(op: int) -> int:
    if op in _CLAMP:
        return 2
    if op in _UNARY_FN or op in _UNARY_OTHER:
        return 1
    if op in _BINARY_FN or op in _BINARY_OP or op in _COMPARE or op in _BINARY_OTHER:
        return 2
    raise NotImplementedError(f"CasADi operation {op} is not supported by the C printer")


def _expression(op: int, a: list[str], prec: CPrecision, real: str) -> str:
    """C text of one operation on the operand texts ``a``."""
    if op in _BINARY_OP:
        return f"{a[0]} {_BINARY_OP[op]} {a[1]}"
    if op in _UNARY_FN:
        return f"{prec.fn(_UNARY_FN[op])}({a[0]})"
    if op in _BINARY_FN:
        return f"{prec.fn(_BINARY_FN[op])}({a[0]}, {a[1]})"
    if op in _CLAMP:  # against the constant a[1] (see _clamp_terms)
        return f"(({a[0]} {_CLAMP[op]} {a[1]}) ? {a[0]} : {a[1]})"
    if op in _COMPARE:
        return f"({real})({a[0]} {_COMPARE[op]} {a[1]})"
    one, zero = prec.literal(1.0), prec.literal(0.0)
    other = {ca.OP_NEG: f"-{a[0]}", ca.OP_SQ: f"{a[0]} * {a[0]}",
             ca.OP_TWICE: f"{a[0]} + {a[0]}", ca.OP_INV: f"{one} / {a[0]}",
             ca.OP_NOT: f"({real})(!{a[0]})",
             ca.OP_SIGN: f"({a[0]} < {zero} ? -{one} : ({a[0]} > {zero} ? {one} : {a[0]}))"}
    if op in other:
        return other[op]
    return f"({a[0]} ? {a[1]} : {zero})"  # OP_IF_ELSE_ZERO, the last one _arity admits


# An operand: the text of an input alias or of a literal (str), or an intermediate term (int).
_Operand = str | int
_REAL = "@REAL@"  # stands for the C type in the printed text until it is chosen


@dataclass(frozen=True)
class _Term:
    op: int
    args: tuple[_Operand, ...]


@dataclass(frozen=True)
class CFunction:
    """A printed C function: signature, sections of the body, sizes.

    ``signature(real)`` and ``lines(real)`` spell the floating-point type as
    ``real`` (``"dcarc_real"`` in the controller, the bare C type elsewhere);
    ``body`` is ``lines`` with the bare type of the precision it was printed in.
    """

    name: str                             # the C name
    label: str                            # the CasADi name, in the signature comment
    inputs: tuple[tuple[str, int], ...]   # (name, size)
    outputs: tuple[tuple[str, int], ...]  # (name, size)
    n_instructions: int                   # CasADi's count, after CSE
    ctype: str                            # the C type of its precision
    doc: str
    scalars: frozenset[str]               # arguments shown without a size in the comment
    nwork: int                            # work variables w0 .. w{nwork-1}
    text_inputs: tuple[str, ...]          # the sections, _REAL standing for the type
    text_terms: tuple[str, ...]
    text_outputs: tuple[str, ...]
    finite_outputs: frozenset[tuple[str, int]] = frozenset()  # finite whatever the inputs

    @property
    def n_terms(self) -> int:
        """Intermediate terms (operations) of the body."""
        return len(self.text_terms)

    def signature(self, real: str | None = None, prefix: str = "") -> str:
        """``void name(const real *in, ..., real *out, ...)``, wrapped one column short of
        the width (a declaration adds ``;``), after a line ``prefix`` when one is given."""
        real = real or self.ctype
        args = [f"const {real} *{n}" for n, _ in self.inputs]
        args += [f"{real} *{n}" for n, _ in self.outputs]
        lines = wrap_list(f"void {self.name}(", args or ["void"], ")", LINE_WIDTH - 1)
        return "\n".join([prefix, *lines] if prefix else lines)

    def comment(self) -> str:
        """``/* label: (t, x[2], ...) -> (u, theta_next[3], ...) */``, wrapped."""
        def sized(items: tuple[tuple[str, int], ...]) -> str:
            return ", ".join(n if n in self.scalars else f"{n}[{size}]" for n, size in items)

        return c_comment(f"{self.label}: ({sized(self.inputs)}) -> ({sized(self.outputs)})")

    def lines(self, real: str | None = None) -> list[str]:
        """The body, one statement a line, without the outer indentation."""
        real = real or self.ctype
        work = [f"w{r}" for r in range(self.nwork)]
        decl = [f"{real} {w};" for w in work]  # one a line (MISRA C:2012 12.3 as cppcheck reads it)
        out = [*decl, "/* inputs */", *self.text_inputs,
               f"/* intermediate terms ({self.n_terms}) */", *self.text_terms,
               "/* outputs */", *self.text_outputs]
        return [line.replace(_REAL, real) for line in out]

    @property
    def body(self) -> list[str]:
        return self.lines()


def wrap_list(head: str, items: list[str], tail: str, width: int = LINE_WIDTH) -> list[str]:
    """``head item, item, ...tail`` over as many lines as ``width`` needs.

    Continuation lines are aligned under the first item, or, when ``head`` is
    longer than half the width, indented once more than ``head`` on the lines
    below it. An item longer than the width stands alone on its line.
    """
    aligned = len(head) <= width // 2
    lead = head[: len(head) - len(head.lstrip())]
    hang = " " * len(head) if aligned else lead + INDENT
    lines: list[str] = []
    line, fresh = head, True  # fresh: nothing after head yet
    for k, item in enumerate(items):
        piece = item + ("," if k < len(items) - 1 else tail)
        candidate = line + ("" if fresh else " ") + piece
        if len(candidate) <= width or (fresh and aligned):
            line = candidate
        elif fresh:  # a long head alone, the items indented below it
            lines.append(head.rstrip())
            line = hang + piece
        else:
            lines.append(line)
            line = hang + piece
        fresh = False
    lines.append(line)
    return lines


def c_comment(text: str, indent: str = "", width: int = LINE_WIDTH) -> str:
    """``/* text */`` on one line, or a ``/* ... * ... */`` block wrapped to ``width``."""
    one = f"{indent}/* {text} */"
    if len(one) <= width:
        return one
    body = textwrap.wrap(text, width - len(indent) - len(" * ") - len(" */"),
                         break_long_words=False, break_on_hyphens=False)
    lines = [f"{indent}/* {body[0]}"] + [f"{indent} * {b}" for b in body[1:]]
    lines[-1] += " */"
    return "\n".join(lines)


def prepare(f: ca.Function) -> ca.Function:
    """The function that is printed: dense outputs, common subexpressions eliminated.

    Deterministic: preparing the same function twice gives the same instruction
    list, so a caller that evaluates ``prepare(f)`` computes what the C computes.
    """
    sx_in = [f.sx_in(i) for i in range(f.n_in())]
    sx_out = [ca.densify(v) for v in f.call(sx_in)]
    return ca.Function(f.name(), sx_in, sx_out, f.name_in(), f.name_out(), {"cse": True})


def print_function(f: ca.Function, cname: str, prec: CPrecision, doc: str = "",
                   scalars: frozenset[str] | None = None) -> CFunction:
    """Print an SX Function (after :func:`prepare`) as one C function.

    Parameters
    ----------
    f : casadi.Function
        An SX function; outputs are densified, CSE is applied.
    cname : str
        The C name of the printed function (carry the controller's prefix).
    prec : CPrecision
        Spelling of literals and math functions.
    doc : str
        One line about the function, kept with it for the templates.
    scalars : frozenset of str, optional
        The arguments that are scalars, not arrays (default: those of size 1).
    """
    g = prepare(f)
    in_names = [_c_name(n) for n in g.name_in()]
    out_names = [_c_name(n) for n in g.name_out()]
    in_sizes = [int(g.nnz_in(i)) for i in range(g.n_in())]
    out_sizes = [int(g.nnz_out(i)) for i in range(g.n_out())]
    terms, written, reads = _lower(g, prec, in_names)
    terms, bounded = _clamp_terms(terms, set(reads.values()))
    clash = (set(in_names) | set(out_names)) & set(reads.values())
    if clash:
        raise ValueError(f"{cname}: input alias {min(clash)} collides with an argument")
    used = {a for t in terms for a in t.args if isinstance(a, str)}
    used |= {a for a in written.values() if isinstance(a, str)}
    registers, nwork = _allocate(terms, written)

    # an input element is read where it is used (x[0], not a const alias at the top): a
    # load before a libm call would be held across it (spilled), since C compilers do not
    # sink loads past calls; the compiler merges repeated reads (no store comes between)
    element = {a: f"{in_names[i]}[{k}]" for (i, k), a in reads.items()}

    def text(a: _Operand) -> str:
        return f"w{registers[a]}" if isinstance(a, int) else element.get(a, a)

    text_inputs = [f"(void){nm};" for j, nm in enumerate(in_names)
                   if not any(i == j and a in used for (i, _), a in reads.items())]
    text_terms = [f"w{registers[k]} = {_expression(t.op, [text(a) for a in t.args], prec, _REAL)};"
                  for k, t in enumerate(terms)]
    text_outputs = []
    for j, (nm, size) in enumerate(zip(out_names, out_sizes)):
        if size == 0:
            text_outputs.append(f"(void){nm};")
        for e in range(size):
            value = text(written.get((j, e), prec.literal(0.0)))
            if value.startswith("(-"):  # a negative literal needs no parentheses here
                value = value[1:-1]
            text_outputs.append(f"{nm}[{e}] = {value};")
    return CFunction(name=cname, label=f.name(), inputs=tuple(zip(in_names, in_sizes)),
                     outputs=tuple(zip(out_names, out_sizes)),
                     n_instructions=int(g.n_instructions()), ctype=prec.ctype, doc=doc,
                     scalars=(frozenset(n for n, k in zip(in_names + out_names,
                                                          in_sizes + out_sizes) if k == 1)
                              if scalars is None else scalars),
                     nwork=nwork, text_inputs=tuple(text_inputs), text_terms=tuple(text_terms),
                     text_outputs=tuple(text_outputs),
                     finite_outputs=frozenset(
                         (out_names[j], e) for (j, e), a in written.items()
                         if isinstance(a, int) and bounded[a] == (True, True)))


def _clamp_terms(terms: list[_Term], aliases: set[str]
                 ) -> tuple[list[_Term], list[tuple[bool, bool]]]:
    """fmax/fmin of a term or input and a literal as a clamp (:data:`_CLAMP`), the value
    first; and for every term whether it is bounded (below, above) whatever its inputs.

    ``((v >= c) ? v : c)`` is ``fmax(v, c)`` for every v (NaN and ±Inf included: a NaN
    gives c) when c is a finite constant; a clamp to [lo, hi] of either order is
    therefore finite, which lets the caller skip the output's finiteness check.
    """
    out: list[_Term] = []
    bounded: list[tuple[bool, bool]] = []

    def lit(a: _Operand) -> bool:
        return isinstance(a, str) and a not in aliases

    def bound(a: _Operand) -> tuple[bool, bool]:
        return bounded[a] if isinstance(a, int) else (lit(a), lit(a))

    for t in terms:
        if t.op in (ca.OP_FMAX, ca.OP_FMIN) and (lit(t.args[0]) or lit(t.args[1])):
            v, c = (t.args[1], t.args[0]) if lit(t.args[0]) else t.args
            lo, hi = bound(v)
            if t.op == ca.OP_FMAX:
                out.append(_Term(_CLAMP_MAX, (v, c)))
                bounded.append((True, hi))
            else:
                out.append(_Term(_CLAMP_MIN, (v, c)))
                bounded.append((lo, True))
        else:
            out.append(t)
            bounded.append((False, False))
    return out, bounded


def _lower(g: ca.Function, prec: CPrecision, in_names: list[str]
           ) -> tuple[list[_Term], dict[tuple[int, int], _Operand], dict[tuple[int, int], str]]:
    """The instruction list as operations on operands: (terms, outputs written, inputs read).

    CasADi's work vector is resolved away: every operand names the input element
    (its alias ``name_k``), the literal or the earlier term it holds; assignments
    disappear.
    """
    slot: dict[int, _Operand] = {}
    terms: list[_Term] = []
    written: dict[tuple[int, int], _Operand] = {}
    reads: dict[tuple[int, int], str] = {}
    for k in range(g.n_instructions()):
        op = g.instruction_id(k)
        o = g.instruction_output(k)
        i = g.instruction_input(k)
        if op == ca.OP_OUTPUT:
            written[(o[0], o[1])] = slot[i[0]]
            continue
        value: _Operand
        if op == ca.OP_INPUT:
            value = reads.setdefault((i[0], i[1]), f"{in_names[i[0]]}_{i[1]}")
        elif op == ca.OP_CONST:
            lit = prec.literal(float(g.instruction_constant(k)))
            value = f"({lit})" if lit.startswith("-") else lit
        elif op == ca.OP_ASSIGN:
            value = slot[i[0]]
        else:
            terms.append(_Term(op, tuple(slot[j] for j in i[:_arity(op)])))
            value = len(terms) - 1
        slot[o[0]] = value
    return terms, written, reads


def _allocate(terms: list[_Term], written: dict[tuple[int, int], _Operand]
              ) -> tuple[list[int], int]:
    """Work variables for the terms: a term's variable is free after its last use;
    terms written to an output stay until the end (the outputs section)."""
    end = len(terms)
    last = list(range(end))  # an unused term dies where it is made
    for k, t in enumerate(terms):
        for a in t.args:
            if isinstance(a, int):
                last[a] = k
    for a in written.values():
        if isinstance(a, int):
            last[a] = end
    free: list[int] = []
    registers = [0] * end
    nwork = 0
    for k, t in enumerate(terms):
        for a in sorted({a for a in t.args if isinstance(a, int)}):
            if last[a] == k:
                heapq.heappush(free, registers[a])
        if free:
            registers[k] = heapq.heappop(free)
        else:
            registers[k] = nwork
            nwork += 1
        if last[k] == k:
            heapq.heappush(free, registers[k])
    return registers, nwork


def _c_name(name: str) -> str:
    safe = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in name)
    return safe if not safe[0].isdigit() else "a" + safe
