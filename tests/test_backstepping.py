"""Acceptance of DCARC backstepping with input dynamics (paper §5, theory §4).

ż_u is computed here by the chain rule from the plant [42] (written again in
numpy) and the definition z_u = u − α(x, x_c, θ̂, y_d) (α differentiated by
CasADi as a black box in the original coordinates), and compared with the
right-hand side of [47], which the tool builds from its own partial
derivatives in the coordinates x_e.
"""

import casadi as ca
import numpy as np
import pytest
from click.testing import CliRunner
from helpers import base_spec, design_of

from dcarc_gen.cli import main


def bs_spec(n, comp="none", known=None, robust="quadratic", **ctrl):
    data = base_spec(n, comp, robust_term=robust, **ctrl)
    data["plant"]["parameters"]["r"] = {"min": 5.0, "max": 15.0, "initial": 10.0}
    data["plant"]["input_dynamics"] = {"input": "v", "regressor": {"r": "-u", "c": "0.5*x1"},
                                       "known": "0.1*sin(u)", "delta": "0.05 + 0.01*x1**2"}
    if known:
        data["plant"]["dynamics"] += " + 0.5*x1**2"
        data["controller"]["known_term"] = known
    data["domain"]["u"] = [-1000.0, 1000.0]
    data["controller"]["sample_time"] = 1e-6
    data["controller"]["backstepping"] = {"k_su": 1000.0, "epsilon_u": 0.05}
    data["controller"]["gamma"] = 0.1
    # a math test: keep designs the sampled-loop check would refuse
    data["controller"]["limits"] = {"enforce": False}
    return data


def phi(x):
    return np.array([-x[-1], -np.sin(x[0]), -1.0, 0.0])


def phi_u(x, u):
    return np.array([0.0, 0.0, 0.5 * x[0], -u])


CASES = [(1, "none", None, "quadratic"), (1, "integral", None, "tanh"),
         (2, "none", None, "quadratic"), (2, "integral", "measured", "quadratic"),
         (3, "none", "desired", "tanh"), (3, "integral", None, "quadratic"),
         (4, "none", None, "quadratic"), (4, "integral", "measured", "tanh")]


@pytest.mark.parametrize("case", CASES, ids=["-".join(map(str, c)) for c in CASES])
def test_identity_47(case):
    n, comp, known, robust = case
    d = design_of(bs_spec(n, comp, known, robust))
    assert d.backstepping is not None and d.nx == n + 1 and d.nyd == n + 2
    ctrl = d.functions["control"]
    alpha_f = d.functions["alpha"]
    # Jacobians of α in the original coordinates (independent of the x_e route)
    syms = [alpha_f.sx_in(i) for i in range(5)]
    a = alpha_f.call(syms)[0]
    jac = ca.Function("ja", syms, [ca.jacobian(a, s) for s in syms])
    lin = d.lin
    T = d.sample_time
    rng = np.random.default_rng(47)
    worst = 0.0
    for _ in range(250):
        t = rng.uniform(0, 10)
        x = rng.uniform(-1, 1, n)
        yd = np.concatenate([rng.uniform(-1, 1, n), rng.uniform(-2, 2, 2)])
        xc = rng.uniform(-0.2, 0.2, d.n_c)
        # interior θ̂ so that the clamp is not active
        th = d.theta_min + (d.theta_max - d.theta_min) * rng.uniform(0.3, 0.7, d.n_p)
        theta = rng.uniform(d.theta_min, d.theta_max)
        Delta, Delta_u = rng.uniform(-0.05, 0.05, 2)
        alpha0 = float(alpha_f(t, x, xc, th, yd[:n + 1]))
        u = alpha0 + rng.uniform(-0.5, 0.5)
        out = dict(zip(ctrl.name_out(), ctrl(t, np.r_[x, u], xc, th, yd)))
        g = {k: np.array(v, dtype=float).ravel() for k, v in out.items()}
        v = g["u"].item()
        f0 = 0.5 * x[0] ** 2 if known else 0.0
        xdot = np.r_[x[1:], f0 + phi(x) @ theta + Delta + u]
        udot = 0.1 * np.sin(u) + phi_u(x, u) @ theta + Delta_u + v
        xcdot = lin.A_c @ xc + lin.B_c.ravel() * (x[0] - yd[0]) if d.n_c else np.zeros(0)
        thdot = (g["theta_next"] - th) / T
        J = [np.array(j, dtype=float) for j in jac(t, x, xc, th, yd[:n + 1])]
        alpha_dot = (J[0].item() + J[1] @ xdot + (J[2] @ xcdot if d.n_c else 0.0)
                     + J[3] @ thdot + J[4] @ yd[1:n + 2])
        lhs = udot - alpha_dot.item()
        z_u = g["z_u"].item()
        assert z_u == pytest.approx(u - alpha0, abs=1e-12)
        phi_d = g["phi_d"]
        phi_tilde = (phi(x) - phi_d) @ theta
        if known == "desired":
            phi_tilde += 0.5 * x[0] ** 2 - 0.5 * yd[0] ** 2
        phiu_tilde = (phi_u(x, u) - g["phi_ud"]) @ theta
        das = g["dalpha_dxi"].item()
        rhs = (-g["k_su"].item() * z_u - g["xi"].item() + g["v_s2"].item()
               - g["phi_alpha"] @ (th - theta) + phiu_tilde - das * (phi_tilde + Delta) + Delta_u)
        scale = max(1.0, abs(lhs), abs(rhs), abs(v), abs(alpha_dot.item()))
        worst = max(worst, abs(lhs - rhs) / scale)
    assert worst < 1e-9


@pytest.mark.parametrize("n", [2, 3, 4])
def test_orders_2_to_4_design_and_generate(n, tmp_path):
    from dcarc_gen.codegen import CConfig, build, generate

    data = bs_spec(n, "integral")
    d = design_of(data)
    nodes = d.backstepping.info["nodes"]
    assert nodes["v (control law)"] > nodes["normal-form law"] > 0
    folder = generate(d, b"spec", tmp_path, CConfig())
    build.compile_objects(folder, tmp_path / "obj")
    res = CliRunner().invoke(main, ["check", "--json", str(_write(tmp_path, data))])
    assert res.exit_code == 0, res.output
    import json

    js = json.loads(res.output)
    assert js["backstepping"]["expression_nodes"]["v (control law)"] == nodes["v (control law)"]
    text = CliRunner().invoke(main, ["check", str(_write(tmp_path, data))]).output
    assert "CasADi instructions" in text and "Theorem 4" in text


def _write(tmp_path, data):
    from helpers import to_yaml

    p = tmp_path / "bs.yaml"
    p.write_text(to_yaml(data))
    return p


def test_theorem4_numbers():
    d = design_of(bs_spec(2, "integral"))
    b, lin, c = d.backstepping.info, d.lin, d.spec.controller
    lam = min((lin.lambda_min_Q - lin.k0 - 2 * b["d2"]) / lin.lambda_max_P,
              2 * (c.k_xi - b["d_xi"]), 2 * b["g_u"])
    assert d.lambda_V == pytest.approx(lam)
    assert d.epsilon_V == pytest.approx(c.epsilon + b["epsilon_u"])
    assert d.final_bound == pytest.approx(d.epsilon_V / lam)
    # defaults satisfy the conditions of [55]
    assert 0 < 2 * b["d2"] < lin.lambda_min_Q - lin.k0
    assert 0 < b["d_xi"] < c.k_xi


def test_auto_k_su_is_refused_by_the_sampled_loop():
    data = bs_spec(2, "integral")
    data["controller"]["backstepping"] = {"epsilon_u": 0.05}     # k_su: auto
    data["controller"]["sample_time"] = 1e-4
    data["controller"]["limits"] = {}
    from dcarc_gen.errors import SpecError

    with pytest.raises(SpecError) as err:
        design_of(data)
    msg = str(err.value)
    assert "controller.sample_time" in msg and "[55] asks for" in msg
    assert "explicit k_su" in msg


@pytest.mark.parametrize("field,value,fragment", [
    ("d_xi", 20.0, "0 < d_ξ < k_ξ"), ("d2", 1e9, "0 < 2d_2 < λ_min(Q_ξ) − k_0")])
def test_design_value_checks(field, value, fragment):
    from dcarc_gen.errors import SpecError

    data = bs_spec(2)
    data["controller"]["backstepping"][field] = value
    with pytest.raises(SpecError) as err:
        design_of(data)
    assert f"controller.backstepping.{field}" in str(err.value) and fragment in str(err.value)


def test_nonsmooth_model_is_refused():
    from dcarc_gen.errors import SpecError

    data = bs_spec(2)
    data["plant"]["dynamics"] = "-a*abs(x2) - b*sin(x1) - c"
    with pytest.raises(SpecError) as err:
        design_of(data)
    assert "plant.dynamics" in str(err.value) and "C¹" in str(err.value)
