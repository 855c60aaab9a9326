"""Safe expressions: a whitelist parser from spec strings to CasADi SX and sympy.

A spec is untrusted input. Expression strings are parsed with Python's ``ast``
module in ``eval`` mode *only to obtain a syntax tree*; the tree is walked and
every node checked against a whitelist (numbers, declared names, ``+ - * / **``,
unary minus, parentheses and a fixed set of functions). Nothing is ever
evaluated by Python: the checked tree is lowered to CasADi SX (for the design
and code generation) and to sympy (for proofs such as linearity in θ, interval
bounds and LaTeX).
"""

from __future__ import annotations

import ast
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from dcarc_gen.errors import abbreviate, quoted

MAX_EXPR_CHARS = 4000
MAX_EXPR_NODES = 2000
MAX_EXPR_DEPTH = 60
MAX_CONST_EXPONENT = 64.0
#: a flat chain ``a + b - c + …`` (or ``a * b / c …``) of more operands than this is
#: lowered as a balanced tree: a long sum is not deep nesting, and the tree stays shallow
BALANCE_CHAIN = 16
MAX_SHOWN_EXPR = 80  # longer expression texts are abbreviated in messages

#: name -> number of arguments
FUNCTIONS: dict[str, int] = {
    "sin": 1, "cos": 1, "tan": 1, "exp": 1, "log": 1, "sqrt": 1,
    "tanh": 1, "atan": 1, "abs": 1, "sign": 1, "min": 2, "max": 2,
}
#: functions that are not continuously differentiable everywhere
NONSMOOTH = frozenset({"abs", "sign", "min", "max"})
CONSTANTS = {"pi": math.pi}

_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_CHAINS = ({ast.Add, ast.Sub}, {ast.Mult, ast.Div})


class ExpressionError(ValueError):
    """An expression string that is not allowed; the message says why.

    ``symbol`` is the offending name when the error is an unknown symbol.
    """

    def __init__(self, message: str, symbol: str | None = None):
        super().__init__(message)
        self.symbol = symbol


def misplaced(exc: ExpressionError, allowed, kinds: Mapping[str, str]) -> str:
    """The message of ``exc``, or, when its unknown symbol is a name the spec declares
    (``kinds`` maps it to "the parameter", "the state", …), that it is not allowed here."""
    sym = exc.symbol
    if sym is not None and sym in kinds:
        names = ", ".join(sorted(allowed) + ["pi"])
        return f"{kinds[sym]} '{sym}' cannot appear in this expression (allowed: {names})"
    return str(exc)


def shown(src: str) -> str:
    """An expression text quoted for a message, abbreviated when it is long."""
    return quoted(src, MAX_SHOWN_EXPR)


@dataclass(frozen=True)
class Expr:
    """A checked expression tree.

    Nodes are tuples: ``("num", value)``, ``("sym", name)``,
    ``("bin", op, a, b)``, ``("neg", a)``, ``("call", fname, (args...))``.
    """

    text: str
    tree: tuple

    @property
    def symbols(self) -> frozenset:
        """Names of the symbols the expression uses."""
        out: set = set()
        _walk(self.tree, lambda n: out.add(n[1]) if n[0] == "sym" else None)
        return frozenset(out)

    @property
    def functions(self) -> frozenset:
        """Names of the functions the expression calls."""
        out: set = set()
        _walk(self.tree, lambda n: out.add(n[1]) if n[0] == "call" else None)
        return frozenset(out)


def theta_degree(expr: Expr, params) -> int:
    """Polynomial degree of ``expr`` in the symbols ``params``, capped at 2.

    A syntactic bound: 2 means "possibly nonlinear" (a parameter under a
    function, in a denominator, a power, or a product of two parameter terms).
    Degree ≤ 1 proves ∂²f/∂θ_i∂θ_j ≡ 0 for all i, j.
    """
    params = frozenset(params)

    def deg(node) -> int:
        kind = node[0]
        if kind == "num":
            return 0
        if kind == "sym":
            return 1 if node[1] in params else 0
        if kind == "neg":
            return deg(node[1])
        if kind == "call":
            return 0 if all(deg(a) == 0 for a in node[2]) else 2
        op, a, b = node[1], deg(node[2]), deg(node[3])
        if op in ("+", "-"):
            return max(a, b)
        if op == "*":
            return min(a + b, 2)
        if op == "/":
            return a if b == 0 else 2
        # power: constant exponent 1 keeps the degree, 0 removes it
        if b == 0 and node[3][0] == "num" and node[3][1] in (0.0, 1.0):
            return 0 if node[3][1] == 0.0 else a
        return 0 if (a == 0 and b == 0) else 2

    return deg(expr.tree)


def _walk(node, visit: Callable) -> None:
    visit(node)
    kind = node[0]
    if kind == "bin":
        _walk(node[2], visit)
        _walk(node[3], visit)
    elif kind == "neg":
        _walk(node[1], visit)
    elif kind == "call":
        for arg in node[2]:
            _walk(arg, visit)


def _pre(what: str) -> str:
    return f"{what}: " if what else ""


def parse_expression(text, allowed: set | frozenset, what: str = "") -> Expr:
    """Parse ``text`` into a checked :class:`Expr`.

    Parameters
    ----------
    text : str or int or float
        The expression; a bare number is accepted as a constant.
    allowed : set of str
        Symbol names the expression may use (besides ``pi``).
    what : str
        How to name the expression in error messages (empty: the caller's
        error already names the field).

    Returns
    -------
    Expr

    Raises
    ------
    ExpressionError
        On anything outside the whitelist, with the reason.
    """
    if isinstance(text, bool):
        raise ExpressionError(_pre(what) + "expected an expression string or a number, "
                              f"got {text!r}")
    if isinstance(text, (int, float)):
        if not math.isfinite(float(text)):
            raise ExpressionError(_pre(what) + f"the number {text!r} is not finite")
        return Expr(repr(text), ("num", float(text)))
    if not isinstance(text, str):
        raise ExpressionError(_pre(what) + "expected an expression string, "
                              f"got {type(text).__name__}")
    src = text.strip()
    if not src:
        raise ExpressionError(_pre(what) + "the expression is empty")
    if len(src) > MAX_EXPR_CHARS:
        raise ExpressionError(_pre(what) + f"expression is {len(src)} characters long, "
                              f"the limit is {MAX_EXPR_CHARS}")
    if "^" in src:
        raise ExpressionError(_pre(what) + "'^' is not a power operator here; write x**2")
    depth = 0
    for ch in src:  # guard the Python parser itself against deep nesting
        depth += ch == "("
        depth -= ch == ")"
        if depth > MAX_EXPR_DEPTH:
            raise ExpressionError(_pre(what) + f"parentheses nested deeper than {MAX_EXPR_DEPTH}")
    try:
        with warnings.catch_warnings():  # e.g. "invalid decimal literal": ours to report
            warnings.simplefilter("ignore")
            tree = ast.parse(src, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(_pre(what) + f"syntax error in {shown(src)} at column "
                              f"{exc.offset or '?'}") from None
    except (RecursionError, MemoryError, ValueError):
        raise ExpressionError(_pre(what) + "expression too complex to parse") from None
    counter = [0]
    try:
        node = _convert(tree.body, frozenset(allowed), what, src, counter, 0)
    except RecursionError:
        raise ExpressionError(_pre(what) + "expression nested too deeply") from None
    return Expr(src, node)


def _convert(node, allowed, what, src, counter, depth):
    counter[0] += 1
    if counter[0] > MAX_EXPR_NODES:
        raise ExpressionError(_pre(what) + f"expression has more than {MAX_EXPR_NODES} parts "
                              "(numbers, names and operations)")
    if depth > MAX_EXPR_DEPTH:
        raise ExpressionError(_pre(what) + f"operations nested deeper than {MAX_EXPR_DEPTH} "
                              "levels (an operation inside an operation inside …)")
    rec = lambda n: _convert(n, allowed, what, src, counter, depth + 1)
    chain = next((c for c in _CHAINS if isinstance(node, ast.BinOp) and type(node.op) in c),
                 None)
    if chain is not None:
        return _convert_chain(node, chain, allowed, what, src, counter, depth)
    if isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ExpressionError(_pre(what) + f"only numbers are allowed as constants, "
                                  f"got {value!r}")
        if isinstance(value, int) and abs(value) > 10**300:
            raise ExpressionError(_pre(what) + f"the number {abbreviate(str(value))} is too "
                                  "large")
        if not math.isfinite(float(value)):
            raise ExpressionError(_pre(what) + f"the number in {shown(src)} is not finite")
        return ("num", float(value))
    if isinstance(node, ast.Name):
        if node.id in CONSTANTS:
            return ("num", CONSTANTS[node.id])
        if node.id in allowed:
            return ("sym", node.id)
        if node.id in FUNCTIONS:
            raise ExpressionError(_pre(what) + f"'{node.id}' is a function; call it as "
                                  f"{node.id}(...)")
        names = ", ".join(sorted(allowed) + ["pi"])
        raise ExpressionError(_pre(what) + f"unknown symbol '{abbreviate(node.id)}' in "
                              f"{shown(src)} (allowed: {names})", symbol=node.id)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        op = _BINOPS[type(node.op)]
        left, right = rec(node.left), rec(node.right)
        if op == "**" and right[0] == "num" and abs(right[1]) > MAX_CONST_EXPONENT:
            raise ExpressionError(_pre(what) + f"exponent {right[1]:g} is too large "
                                  f"(limit {MAX_CONST_EXPONENT:g})")
        if left[0] == "num" and right[0] == "num":
            return ("num", _fold(op, left[1], right[1], what, src))
        return ("bin", op, left, right)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        inner = rec(node.operand)
        if isinstance(node.op, ast.UAdd):
            return inner
        if inner[0] == "num":
            return ("num", -inner[1])
        return ("neg", inner)
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name):
            raise ExpressionError(_pre(what) + f"only plain function calls like sin(x) are "
                                  f"allowed in {shown(src)}")
        fname = node.func.id
        if fname not in FUNCTIONS:
            raise ExpressionError(_pre(what) + f"function '{fname}' is not supported "
                                  f"(allowed: {', '.join(sorted(FUNCTIONS))})")
        if node.keywords:
            raise ExpressionError(_pre(what) + f"keyword arguments are not allowed in {fname}()")
        if any(isinstance(a, ast.Starred) for a in node.args):
            raise ExpressionError(_pre(what) + f"star arguments are not allowed in {fname}()")
        if len(node.args) != FUNCTIONS[fname]:
            raise ExpressionError(_pre(what) + f"{fname}() takes {FUNCTIONS[fname]} argument(s), "
                                  f"got {len(node.args)}")
        return ("call", fname, tuple(rec(a) for a in node.args))
    kind = {ast.Attribute: "attribute access", ast.Lambda: "lambda",
            ast.Subscript: "indexing", ast.ListComp: "comprehension",
            ast.GeneratorExp: "comprehension", ast.Compare: "comparison",
            ast.BoolOp: "boolean operator", ast.IfExp: "conditional expression",
            ast.JoinedStr: "string", ast.Tuple: "tuple", ast.List: "list",
            ast.Dict: "dict", ast.NamedExpr: "assignment"}.get(type(node), type(node).__name__)
    raise ExpressionError(_pre(what) + f"{kind} is not allowed in {shown(src)}")


def _convert_chain(node, chain, allowed, what, src, counter, depth):
    """A left-associated chain ``a ± b ± c …`` (or of ``*`` and ``/``), walked without
    recursion along the chain.

    Up to :data:`BALANCE_CHAIN` operands it is lowered as written (left to right);
    a longer chain becomes a balanced tree of the same value, so that a flat sum of
    many terms is neither "deep" nor a deep recursion for the lowering passes.
    """
    links = []
    while isinstance(node, ast.BinOp) and type(node.op) in chain:
        counter[0] += 1
        links.append((_BINOPS[type(node.op)], node.right))
        node = node.left
    links.reverse()
    if counter[0] > MAX_EXPR_NODES:
        raise ExpressionError(_pre(what) + f"expression has more than {MAX_EXPR_NODES} parts "
                              "(numbers, names and operations)")
    count = len(links) + 1
    balanced = count > BALANCE_CHAIN

    def rec(n, j: int):  # operand j sits this deep below the chain's root
        below = math.ceil(math.log2(count)) if balanced else count - max(j, 1)
        return _convert(n, allowed, what, src, counter, depth + below)

    first = rec(node, 0)
    operands = [(op, rec(operand, j + 1)) for j, (op, operand) in enumerate(links)]
    if not balanced:
        acc = first
        for op, right in operands:
            acc = _binop(op, acc, right, what, src)
        return acc
    plus, minus = ("+", "-") if operands[0][0] in "+-" else ("*", "/")
    terms = [(True, first)] + [(op == plus, operand) for op, operand in operands]

    def build(lo: int, hi: int):  # (positive?, tree) of terms[lo:hi]
        if hi - lo == 1:
            return terms[lo]
        mid = (lo + hi) // 2
        (pa, a), (pb, b) = build(lo, mid), build(mid, hi)
        if pa:
            return True, _binop(plus if pb else minus, a, b, what, src)
        return (True, _binop(minus, b, a, what, src)) if pb else \
            (False, _binop(plus, a, b, what, src))

    positive, tree = build(0, len(terms))
    if positive:
        return tree
    return _neg(tree) if plus == "+" else _binop("/", ("num", 1.0), tree, what, src)


def _binop(op: str, left, right, what: str, src: str):
    if left[0] == "num" and right[0] == "num":
        return ("num", _fold(op, left[1], right[1], what, src))
    return ("bin", op, left, right)


def _neg(inner):
    return ("num", -inner[1]) if inner[0] == "num" else ("neg", inner)


def _fold(op: str, a: float, b: float, what: str, src: str) -> float:
    """Fold a constant sub-expression with float arithmetic, refusing overflow."""
    try:
        value = {"+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b,
                 "/": lambda: a / b, "**": lambda: math.pow(a, b)}[op]()
    except ZeroDivisionError:
        raise ExpressionError(_pre(what) + f"division by zero in {shown(src)}") from None
    except (OverflowError, ValueError):
        raise ExpressionError(_pre(what) + f"a constant in {shown(src)} overflows or is "
                              "undefined") from None
    if not math.isfinite(value):
        raise ExpressionError(_pre(what) + f"a constant in {shown(src)} is not finite")
    return value


# ---------------------------------------------------------------- lowering

def to_casadi(expr: Expr, symbols: Mapping):
    """Lower to a CasADi SX expression; ``symbols`` maps names to SX."""
    import casadi as ca

    funcs = {"sin": ca.sin, "cos": ca.cos, "tan": ca.tan, "exp": ca.exp, "log": ca.log,
             "sqrt": ca.sqrt, "tanh": ca.tanh, "atan": ca.atan, "abs": ca.fabs,
             "sign": ca.sign, "min": ca.fmin, "max": ca.fmax}
    return _lower(expr.tree, symbols, funcs, lambda v: ca.SX(v))


def to_sympy(expr: Expr, symbols: Mapping):
    """Lower to a sympy expression; ``symbols`` maps names to sympy Symbols."""
    import sympy as sp

    funcs = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "log": sp.log,
             "sqrt": sp.sqrt, "tanh": sp.tanh, "atan": sp.atan, "abs": sp.Abs,
             "sign": sp.sign, "min": sp.Min, "max": sp.Max}
    return _lower(expr.tree, symbols, funcs, _sympy_number)


def _sympy_number(v: float):
    import sympy as sp

    if v == math.pi:
        return sp.pi
    if float(v).is_integer() and abs(v) < 2**53:
        return sp.Integer(int(v))
    return sp.Float(v)


def _lower(node, symbols, funcs, number):
    kind = node[0]
    if kind == "num":
        return number(node[1])
    if kind == "sym":
        return symbols[node[1]]
    if kind == "neg":
        return -_lower(node[1], symbols, funcs, number)
    if kind == "bin":
        a = _lower(node[2], symbols, funcs, number)
        b = _lower(node[3], symbols, funcs, number)
        op = node[1]
        if op == "+":
            return a + b
        if op == "-":
            return a - b
        if op == "*":
            return a * b
        if op == "/":
            return a / b
        return a ** b
    if kind == "call":
        return funcs[node[1]](*[_lower(a, symbols, funcs, number) for a in node[2]])
    raise AssertionError(node)


def evaluate_numpy(expr: Expr, env: Mapping):
    """Evaluate a checked tree with numpy (values or arrays in ``env``); no Python eval."""
    import numpy as np

    funcs = {"sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log,
             "sqrt": np.sqrt, "tanh": np.tanh, "atan": np.arctan, "abs": np.abs,
             "sign": np.sign, "min": np.minimum, "max": np.maximum}
    return _lower(expr.tree, env, funcs, float)
