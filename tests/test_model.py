"""Regressor extraction, linearity proof, the reference derivatives."""

import casadi as ca
import numpy as np
import pytest
from helpers import base_spec, to_yaml

from dcarc_gen.design import design
from dcarc_gen.design.model import build_model
from dcarc_gen.spec import load_spec_text
from dcarc_gen.spec.expressions import ExpressionError, parse_expression, to_casadi


def _model(data):
    return build_model(load_spec_text(to_yaml(data)))


def test_regressor_matches_finite_differences_in_theta():
    data = base_spec(3)
    data["plant"]["dynamics"] = "-a*x3*cos(x1) - b*x2**2 + c*exp(-t) + 0.3*tanh(x1) - 2"
    m = _model(data)
    f = ca.Function("f", [m.t, m.x, m.theta], [m.f0 + ca.dot(m.phi, m.theta)])
    rng = np.random.default_rng(1)
    for _ in range(50):
        t, x, th = rng.uniform(0, 5), rng.uniform(-1, 1, 3), rng.uniform(-2, 2, 3)
        direct = (-th[0] * x[2] * np.cos(x[0]) - th[1] * x[1] ** 2 + th[2] * np.exp(-t)
                  + 0.3 * np.tanh(x[0]) - 2)
        assert float(f(t, x, th)) == pytest.approx(direct, rel=1e-12, abs=1e-12)
        phi = np.array(ca.Function("p", [m.t, m.x], [m.phi])(t, x)).ravel()
        for j in range(3):
            dth = np.zeros(3)
            dth[j] = 1e-6
            fd = (float(f(t, x, th + dth)) - float(f(t, x, th - dth))) / 2e-6
            assert phi[j] == pytest.approx(fd, rel=1e-6, abs=1e-8)
    f0 = float(ca.Function("f0", [m.t, m.x], [m.f0])(0.0, [0.5, 0, 0]))
    assert f0 == pytest.approx(0.3 * np.tanh(0.5) - 2)


def test_regressor_form_gives_the_same_design():
    a = base_spec(2, "integral")
    b = base_spec(2, "integral")
    del b["plant"]["dynamics"]
    b["plant"]["parameters"]["a"]["regressor"] = "-x2"
    b["plant"]["parameters"]["b"]["regressor"] = "-sin(x1)"
    b["plant"]["parameters"]["c"]["regressor"] = -1
    da = design(load_spec_text(to_yaml(a)))
    db = design(load_spec_text(to_yaml(b)))
    rng = np.random.default_rng(2)
    for _ in range(20):
        args = (rng.uniform(0, 3), rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 1),
                rng.uniform(-0.5, 0.5, 3), rng.uniform(-1, 1, 3))
        assert da.control(*args)["u"] == pytest.approx(db.control(*args)["u"], rel=1e-12)


def test_linearity_is_proved_not_guessed():
    # θ appears inside a nonlinear function but cancels: still linear
    data = base_spec(2)
    data["plant"]["dynamics"] = "-a*x2 + b*(x1 + 1)**2 - b*x1**2 - b - c"
    m = _model(data)
    phi = np.array(ca.Function("p", [m.t, m.x], [m.phi])(0, [0.7, 0.1])).ravel()
    assert phi == pytest.approx([-0.1, 2 * 0.7, -1.0])
    data["plant"]["dynamics"] = "-a*x2 - c*sin(b*x1)"
    with pytest.raises(Exception) as err:
        _model(data)
    assert "not linear in parameter 'b'" in str(err.value)


def test_reference_derivatives_are_symbolic():
    data = base_spec(3)
    data["reference"] = "0.3*sin(2*t) + t**3"
    m = _model(data)
    ref = ca.Function("r", [m.t], [ca.vertcat(*m.yd)])
    t = 0.7
    got = np.array(ref(t)).ravel()
    want = [0.3 * np.sin(2 * t) + t ** 3, 0.6 * np.cos(2 * t) + 3 * t ** 2,
            -1.2 * np.sin(2 * t) + 6 * t, -2.4 * np.cos(2 * t) + 6]
    assert got == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("text", ["x + 1", "sin(x)**2 + cos(x)**2", "max(x, 0) - min(x, 1)",
                                  "sqrt(abs(x)) * sign(x) + atan(x) + tanh(x) + tan(x)",
                                  "exp(-x**2) / (1 + log(2 + x))", "-(-x) + +x - pi"])
def test_whitelisted_expressions_evaluate_like_numpy(text):
    e = parse_expression(text, {"x"})
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [to_casadi(e, {"x": x})])
    ns = {"x": 0.37, "sin": np.sin, "cos": np.cos, "max": max, "min": min, "sqrt": np.sqrt,
          "abs": abs, "sign": np.sign, "atan": np.arctan, "tanh": np.tanh, "tan": np.tan,
          "exp": np.exp, "log": np.log, "pi": np.pi}
    # the test itself computes the expected value by substituting into a numpy lambda
    expected = {
        "x + 1": lambda: ns["x"] + 1,
        "sin(x)**2 + cos(x)**2": lambda: 1.0,
        "max(x, 0) - min(x, 1)": lambda: 0.37 - 0.37,
        "sqrt(abs(x)) * sign(x) + atan(x) + tanh(x) + tan(x)":
            lambda: np.sqrt(0.37) + np.arctan(0.37) + np.tanh(0.37) + np.tan(0.37),
        "exp(-x**2) / (1 + log(2 + x))": lambda: np.exp(-0.37 ** 2) / (1 + np.log(2.37)),
        "-(-x) + +x - pi": lambda: 0.74 - np.pi,
    }[text]()
    assert float(f(0.37)) == pytest.approx(expected, rel=1e-14, abs=1e-15)


@pytest.mark.parametrize("text", [
    "__import__('os')", "x.__class__", "(lambda: 1)", "[x for x in y]", "x if x else 1",
    "'a'", "b'a'", "x[0]", "x == 1", "x and y", "open('f')", "eval('1')", "{1: 2}", "(x, 1)",
    "x := 1", "f'{x}'", "1j", "True", "x @ x", "x // 2", "x % 2", "~x", "not x",
    "sin(x, y=1)", "sin(*x)", "9" * 400, "(" * 70 + "x" + ")" * 70, "x" + "+x" * 3000,
    "2**100", "1e999", "getattr(x, 'y')", "globals()", "",
])
def test_rejected_expressions(text):
    with pytest.raises(ExpressionError):
        parse_expression(text, {"x"})


def test_no_eval_in_package():
    """Spec text is never evaluated: the package contains no eval/exec/sympify/parse_expr."""
    import pathlib
    import re

    pkg = pathlib.Path(__file__).resolve().parent.parent / "dcarc_gen"
    pat = re.compile(r"\b(eval|exec|sympify|parse_expr)\s*\(")
    hits = [f"{p.name}:{i}" for p in pkg.rglob("*.py")
            for i, line in enumerate(p.read_text().splitlines(), 1) if pat.search(line)]
    assert hits == []
