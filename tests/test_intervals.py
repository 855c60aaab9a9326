"""The CasADi interval evaluator, the tree split of f into f_0 + Σθφ, and the numpy-only
linear algebra (Lyapunov, expm), each against an independent computation."""

from __future__ import annotations

import math
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
import scipy.linalg as sla

from dcarc_gen.design.expr_text import split_linear, to_text
from dcarc_gen.design.intervals import IntervalProgram, Undefined, bound_abs
from dcarc_gen.design.linear import expm, lyapunov
from dcarc_gen.design.proofs import sup_abs
from dcarc_gen.design.sampled_check import MAP_CHUNK, map_in_chunks
from dcarc_gen.spec.expressions import parse_expression, to_casadi

X, Y, T = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
SYMS = [("x", X), ("y", Y), ("t", T)]
BOX = {"x": (-0.7, 1.3), "y": (0.2, 2.5), "t": (0.0, 3.0)}

EXPRESSIONS = [
    X * ca.sin(3 * T) - Y ** 2,
    ca.tanh(4 * X) * ca.exp(-Y) + ca.atan(X * Y),
    ca.sqrt(Y) * ca.log(Y) + ca.cos(X) / Y,
    ca.fabs(X - 0.3) + ca.fmin(X, Y) - ca.fmax(X * X, 0.5),
    ca.sign(X) * Y + X ** 3 - Y ** 1.5 + Y ** -0.5,
    ca.tan(X / 2) + 1 / (Y + 1) + Y ** X,
    ca.jacobian(ca.fmin(X, Y) * ca.fabs(X) + ca.tanh(X) * ca.sqrt(Y), X),
    ca.jacobian(ca.atan(X * Y) + ca.tan(X / 3) + Y ** 2.5, Y),
]


def _dense(expr: ca.SX, box: dict, n: int = 40) -> np.ndarray:
    """expr on an n³ grid of the box (values the enclosure must contain)."""
    f = ca.Function("f", [X, Y, T], [expr])
    g = np.meshgrid(*[np.linspace(*box[k], n) for k in ("x", "y", "t")], indexing="ij")
    cols = [c.ravel()[None, :] for c in g]
    return np.array(f.map(g[0].size)(*cols), dtype=float).ravel()


@pytest.mark.parametrize("k", range(len(EXPRESSIONS)))
def test_enclosure_contains_every_sampled_value(k):
    expr = EXPRESSIONS[k]
    prog = IntervalProgram(expr, SYMS)
    val = prog.evaluate(BOX)
    lo, hi = val
    v = _dense(expr, BOX)
    assert np.all(v >= lo) and np.all(v <= hi), (lo, hi, v.min(), v.max())
    # and branch and bound is sound and close to the sampled maximum
    res = sup_abs(expr, SYMS, BOX, max_boxes=600)
    assert res.upper >= np.abs(v).max() * (1 - 1e-12)
    assert res.lower <= res.upper


def test_min_derivative_is_bounded():
    # ∂min(x, y)/∂x = (x<=y)/((x<=y)+(y<=x)) in CasADi: the sum is in [1, 2], never 0
    g = ca.jacobian(ca.fmin(X, Y), X)
    assert 1.0 <= bound_abs(IntervalProgram(g, SYMS), BOX) <= 1.0 + 1e-12


def test_a_pair_of_comparisons_is_told_by_the_values_compared_not_the_slots():
    """(x <= y) + (y <= x - 10) is 0 at x = 1, y = 0, so 1/(it) is unbounded over the box.
    CasADi writes x - 10 into x's work slot between the two comparisons: a pair told by
    slot numbers took it for (x <= y) + (y <= x), always in [1, 2], and bounded 1/(it) by
    1 (unsound)."""
    for e in (1 / ((X <= Y) + (Y <= (X - 10))), 1 / ((X <= Y) + (Y <= X * 1.0 - 10))):
        f = ca.Function("f", [ca.vertcat(X, Y)], [e])
        slots = [list(f.instruction_output(k))[0] for k in range(f.n_instructions())]
        assert len(slots) > len(set(slots))  # a slot is written twice
        assert bound_abs(IntervalProgram(e, SYMS), {"x": (0.0, 2.0), "y": (-1.0, 1.0),
                                                    "t": (0.0, 1.0)}) == np.inf
    f_ok = 1 / ((X <= Y) + (Y <= X))                  # the real pair is still recognised
    assert bound_abs(IntervalProgram(f_ok, SYMS), BOX) <= 1.0 + 1e-12


def test_sign_is_a_jump_in_its_argument_only():
    prog = IntervalProgram(ca.sign(X * T) + Y, SYMS)
    assert prog.jumps == {"x", "t"}
    assert prog.depends == ("t", "x", "y")


def test_unbounded_or_undefined_is_infinite_not_wrong():
    for expr in (1 / X, ca.log(X), ca.sqrt(X), X ** Y, X ** 1.5, ca.sin(ca.log(X)) * Y):
        assert bound_abs(IntervalProgram(expr, SYMS), BOX) == np.inf, expr
    with pytest.raises(Undefined):
        IntervalProgram(ca.cos(ca.sqrt(X)), SYMS).evaluate(BOX)


@pytest.mark.parametrize("text", [
    "-b*x2 - fc*tanh(2*x2) - d",
    "(a + 2*b)*sin(x1)/3 - c*x2**2 + 0.5*x1 - (x2 - a)*exp(-t)",
    "-(b*x2) + 4 - b*(x1 + 1) + x2*c/7",
])
def test_split_linear_matches_casadi_jacobian(text):
    params = ["a", "b", "c", "d", "fc"]
    names = ["x1", "x2", "t"] + params
    e = parse_expression(text, set(names))
    syms = {n: ca.SX.sym(n) for n in names}
    f = to_casadi(e, syms)
    th = ca.vertcat(*[syms[p] for p in params])
    xs = ca.vertcat(syms["x1"], syms["x2"], syms["t"])
    phi = ca.Function("phi", [xs, th], [ca.jacobian(f, th)])
    f0 = ca.Function("f0", [xs, th], [ca.substitute(f, th, ca.DM.zeros(len(params)))])
    tree_f0, coeffs = split_linear(e.tree, params)
    rng = np.random.default_rng(3)
    for _ in range(20):
        pt = rng.uniform(-2, 2, 3)
        env = dict(zip(["x1", "x2", "t"], pt))
        J = np.array(phi(pt, np.zeros(len(params))), dtype=float).ravel()
        for j, p in enumerate(params):
            # the printed coefficient, parsed back, evaluates to ∂f/∂θ_j
            txt = to_text(coeffs.get(p, ("num", 0.0)))
            got = float(ca.Function("c", [xs], [to_casadi(parse_expression(txt, set(env)),
                                                          {k: syms[k] for k in env})])(pt))
            assert got == pytest.approx(J[j], rel=1e-12, abs=1e-12), (p, txt)
        txt0 = to_text(tree_f0)
        got0 = float(ca.Function("c", [xs], [to_casadi(parse_expression(txt0, set(env)),
                                                       {k: syms[k] for k in env})])(pt))
        assert got0 == pytest.approx(float(f0(pt, np.zeros(len(params)))), rel=1e-12, abs=1e-12)


def test_split_linear_refuses_nonlinear_trees():
    for text in ["a*b*x1", "sin(a*x1)", "x1/a", "x1**a"]:
        e = parse_expression(text, {"a", "b", "x1"})
        with pytest.raises(ValueError):
            split_linear(e.tree, ["a", "b"])


def test_lyapunov_and_expm_match_scipy():
    rng = np.random.default_rng(11)
    for m in (1, 2, 3, 5):
        A = rng.normal(size=(m, m)) - 3 * np.eye(m)
        Q = np.eye(m) * rng.uniform(1, 10)
        P = lyapunov(A, Q)
        assert np.abs(A.T @ P + P @ A + Q).max() <= 1e-9 * np.abs(Q).max()
        assert np.allclose(P, sla.solve_continuous_lyapunov(A.T, -Q), rtol=1e-10, atol=0)
        M = rng.normal(size=(m + 1, m + 1)) * 2
        assert np.allclose(expm(M), sla.expm(M), rtol=1e-12, atol=1e-13)


def test_map_in_chunks_equals_one_evaluation_per_column():
    """Both paths: numpy over all columns (to rounding: numpy's ufuncs may differ from the C
    library by an ulp) and, for an operation it does not map (asin), CasADi's map chunk by
    chunk (bit for bit)."""
    n = MAP_CHUNK + 37   # one full chunk and a padded one
    rng = np.random.default_rng(5)
    tt, zz = rng.uniform(0, 1, (1, n)), rng.uniform(-1, 1, (2, n))
    for exact, extra in ((False, 0), (True, ca.asin(X / 2))):
        f = ca.Function("g", [T, ca.vertcat(X, Y)], [X * ca.sin(T) + Y + extra,
                                                    ca.exp(-X * Y)])
        a, b = map_in_chunks(f, tt, zz)
        for k in (0, 1, MAP_CHUNK - 1, MAP_CHUNK, n - 1):
            ra, rb = (float(v) for v in f(tt[0, k], zz[:, k]))
            if exact:
                assert (a[k], b[k]) == (ra, rb)
            else:
                assert a[k] == pytest.approx(ra, rel=1e-15, abs=1e-15)
                assert b[k] == pytest.approx(rb, rel=1e-15)


def test_check_imports_neither_sympy_nor_scipy():
    """The design path stays off the two slowest imports (the speed of ``check``)."""
    code = ("import sys\nfrom dcarc_gen.cli import main\n"
            "try:\n    main(['check', 'pendulum_actuator'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('sympy', 'scipy') if m in sys.modules), file=sys.stderr)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stderr.strip().splitlines()[-1] == "[]", out.stderr


def _mp_value(kind: str, x):
    import mpmath as mp

    return {"sin": mp.sin, "cos": mp.cos, "tan": mp.tan, "exp": mp.exp, "log": mp.log,
            "tanh": mp.tanh, "atan": mp.atan, "sqrt": mp.sqrt, "cube": lambda v: v ** 3,
            "pow15": lambda v: v ** mp.mpf(1.5), "inv": lambda v: 1 / v}[kind](x)


@pytest.mark.parametrize("kind", ["sin", "cos", "tan", "exp", "log", "tanh", "atan", "sqrt",
                                  "cube", "pow15", "inv"])
def test_each_function_encloses_the_exact_value(kind):
    """Against mpmath at 40 digits, on narrow and wide boxes, near extrema and poles, at
    large arguments: the float enclosure (rounded outward) always contains the true value."""
    import mpmath as mp

    mp.mp.dps = 40
    f = {"sin": ca.sin(X), "cos": ca.cos(X), "tan": ca.tan(X), "exp": ca.exp(X),
         "log": ca.log(X), "tanh": ca.tanh(X), "atan": ca.atan(X), "sqrt": ca.sqrt(X),
         "cube": X ** 3, "pow15": X ** 1.5, "inv": 1 / X}[kind]
    prog = IntervalProgram(f, SYMS)
    rng = np.random.default_rng(hash(kind) % 2**32)
    positive = kind in ("log", "sqrt", "pow15", "inv")
    centres = list(rng.uniform(0.01 if positive else -30, 30, 200)) + \
        [np.pi / 2, np.pi, 1e3, 1e6 + 0.3, 709.0, 0.5]
    for c in centres:
        for w in (0.0, 1e-12, 1e-6, 0.01, 0.7, 3.0):
            lo, hi = c - w, c + w
            if positive and lo <= 0:
                continue
            if kind == "tan" and math.cos(lo) * math.cos(hi) <= 0:
                continue    # a pole inside: the enclosure is the whole line (tested below)
            val = prog.evaluate({"x": (lo, hi), "y": (1, 1), "t": (0, 0)})
            for p in (lo, hi, c, lo + 0.37 * (hi - lo)):
                exact = _mp_value(kind, mp.mpf(p))
                assert val[0] <= exact <= val[1], (kind, lo, hi, p, val, exact)
    if kind == "tan":
        assert IntervalProgram(f, SYMS).evaluate({"x": (1.5, 1.7)}) == (-math.inf, math.inf)


def test_arithmetic_encloses_exact_rational_results():
    """+ − × ÷ against exact rationals (fractions): every enclosure contains the exact
    value, and an exact zero stays exactly zero (x + 0.5 at x = −0.5)."""
    from fractions import Fraction

    rng = np.random.default_rng(17)
    vals = list(rng.normal(0, 1, 300) * 10.0 ** rng.integers(-300, 300, 300)) + \
        [0.0, 0.5, -0.5, 1e-320, -1e-320, 1.0, 3.0, 0.1]
    cases = [(X + Y, lambda a, b: a + b), (X - Y, lambda a, b: a - b),
             (X * Y, lambda a, b: a * b), (X / Y, lambda a, b: a / b)]
    progs = [(IntervalProgram(e, SYMS), f) for e, f in cases]
    for _ in range(3000):
        x, y = (float(v) for v in rng.choice(vals, 2))
        for prog, f in progs:
            if f is cases[3][1] and y == 0.0:
                continue
            lo, hi = prog.evaluate({"x": (x, x), "y": (y, y), "t": (0, 0)})
            exact = f(Fraction(x), Fraction(y))
            if math.isfinite(lo):
                assert Fraction(lo) <= exact, (x, y, lo, exact)
            if math.isfinite(hi):
                assert exact <= Fraction(hi), (x, y, hi, exact)
    assert IntervalProgram(X + 0.5, SYMS).evaluate({"x": (-0.5, 0.5)})[0] == 0.0
    assert bound_abs(IntervalProgram(ca.sqrt(X + 0.5), SYMS), {"x": (-0.5, 0.5)}) < 1.0 + 1e-9


def test_numpy_grid_evaluation_matches_casadi():
    """The numpy walk of the instruction list (the grids of the sampled check) gives CasADi's
    values to rounding on every op the design uses, and declines what it does not map."""
    from dcarc_gen.design.vector_eval import evaluate_columns

    Z = ca.SX.sym("z", 2)
    exprs = [ca.sin(Z[0]) * ca.tanh(3 * Z[1]) + ca.exp(-Z[0] ** 2) / (1 + Z[1] ** 2),
             ca.fmin(Z[0], Z[1]) - ca.fmax(ca.fabs(Z[0]), 0.2) + ca.sign(Z[1]) * ca.sqrt(
                 ca.fabs(Z[0]) + 1),
             ca.atan(Z[0] * T) + ca.log(2 + ca.cos(T)) + ca.tan(Z[1] / 3) + Z[0] ** 3,
             ca.jacobian(ca.fmin(Z[0], Z[1]) * ca.tanh(Z[0]), Z[0]),
             ca.if_else(Z[0] > 0.1, Z[1], -Z[1]), (Z[0] + 2) ** Z[1]]
    f = ca.Function("g", [T, Z], exprs)
    rng = np.random.default_rng(9)
    cols = (rng.uniform(0, 3, (1, 5000)), rng.uniform(-1.5, 1.5, (2, 5000)))
    got = evaluate_columns(f, *cols)
    want = [np.array(v, dtype=float).ravel() for v in f.map(5000)(*cols)]
    assert got is not None
    for g, w in zip(got, want):
        # libm and numpy's ufuncs may differ by an ulp; sums near 0 amplify it
        assert np.allclose(g, w, rtol=1e-13, atol=1e-14, equal_nan=True)
    assert evaluate_columns(ca.Function("h", [T, Z], [ca.asin(Z[0] / 2)]), *cols) is None
