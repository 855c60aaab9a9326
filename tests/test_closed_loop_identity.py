"""Acceptance: the closed-loop identity [39] and the Lyapunov inequality behind [38].

ξ̇ is computed here by the chain rule from the plant [22] and the definitions
of ξ [25] and x_c [24], with the plant written out again in numpy (not taken
from the tool), and compared with the right-hand side of [39].
"""

import numpy as np
import pytest
from helpers import base_spec, design_of

COMP = {"none": "none", "integral": "integral",
        "resonant": {"type": "explicit", "A_c": [[0.0, 1.0], [-4.0, 0.0]], "B_c": [0.0, 1.0]}}


def plant_phi(x):
    """φ(x) of base_spec: ẋ_n = −a x_n − b sin(x_1) − c (+ f_0)."""
    return np.array([-x[-1], -np.sin(x[0]), -1.0])


def f0_of(x, with_known):
    return 0.5 * x[0] ** 2 if with_known else 0.0


VARIANTS = []
for n in (1, 2, 3):
    for comp in ("none", "integral", "resonant"):
        VARIANTS.append((n, comp, "dcarc", "quadratic", None))
VARIANTS += [(2, "integral", "arc", "quadratic", None), (3, "none", "drc", "tanh", None),
             (2, "none", "dcarc", "tanh", "desired"), (3, "integral", "dcarc", "quadratic",
                                                        "measured"),
             (1, "none", "dcarc", "quadratic", "desired")]


def _spec(n, comp, law, robust, known):
    data = base_spec(n, COMP[comp], law=law, robust_term=robust)
    if known:
        data["plant"]["dynamics"] += " + 0.5*x1**2"
        data["controller"]["known_term"] = known
    return data


def _points(d, rng, count):
    """Random (t, x, x_c, θ̂, θ, Δ, y_d) inside the domain and boxes."""
    n, nc = d.n, d.n_c
    lo, hi = d.theta_min, d.theta_max
    for _ in range(count):
        x = rng.uniform(-1, 1, n)
        yd = np.concatenate([rng.uniform(-1, 1, n), rng.uniform(-3, 3, 1)])
        yield dict(t=rng.uniform(0, 10), x=x, xc=rng.uniform(-1, 1, nc),
                   th_hat=rng.uniform(lo, hi), theta=rng.uniform(lo, hi),
                   Delta=rng.uniform(-0.1, 0.1), yd=yd)


def _xi_dot_chain(d, pt, u, known):
    n, lin = d.n, d.lin
    x, yd = pt["x"], pt["yd"]
    f = f0_of(x, known) + plant_phi(x) @ pt["theta"] + pt["Delta"] + u
    xdot = np.concatenate([x[1:], [f]])
    e_dot = xdot - yd[1:n + 1]
    xi_dot = lin.L_xi @ e_dot
    if lin.n_c:
        e1 = x[0] - yd[0]
        xc_dot = lin.A_c @ pt["xc"] + lin.B_c.ravel() * e1
        xi_dot += (lin.C_c @ xc_dot).item()
    return xi_dot, xdot


@pytest.mark.parametrize("variant", VARIANTS, ids=["-".join(map(str, v)) for v in VARIANTS])
def test_identity_39(variant):
    n, comp, law, robust, known = variant
    d = design_of(_spec(*variant))
    lin = d.lin
    rng = np.random.default_rng(39)
    worst = 0.0
    for pt in _points(d, rng, 250):
        out = d.control(pt["t"], pt["x"], pt["xc"], pt["th_hat"], pt["yd"])
        u, xi = out["u"].item(), out["xi"].item()
        lhs, _ = _xi_dot_chain(d, pt, u, known)
        x, xd = pt["x"], pt["yd"][:n]
        phi_d = plant_phi(xd)
        phi_r = plant_phi(x) if law == "arc" else phi_d
        # φ̃ᵀθ (+ the known-term mismatch under desired compensation)
        phi_tilde = (plant_phi(x) - phi_r) @ pt["theta"]
        if known == "desired" and law != "arc":
            phi_tilde += f0_of(x, True) - f0_of(xd, True)
        x_xi = out["x_xi"]
        cross = (lin.B_xi.T @ lin.P_xi @ x_xi).item() if lin.m else 0.0
        rhs = (-out["k_s1"].item() * xi - cross + phi_tilde
               - phi_r @ (pt["th_hat"] - pt["theta"]) + pt["Delta"] + out["alpha_s2"].item())
        scale = max(1.0, abs(lhs), abs(rhs), abs(u))
        worst = max(worst, abs(lhs - rhs) / scale)
    assert worst < 1e-9


@pytest.mark.parametrize("variant", VARIANTS[:9] + VARIANTS[-3:],
                         ids=["-".join(map(str, v)) for v in VARIANTS[:9] + VARIANTS[-3:]])
def test_lyapunov_inequality(variant):
    """V̇_ξ ≤ −λ_V V_ξ + ε at random points of the domain (the differential form of [38])."""
    n, comp, law, robust, known = variant
    d = design_of(_spec(*variant))
    lin = d.lin
    rng = np.random.default_rng(40)
    for pt in _points(d, rng, 400):
        out = d.control(pt["t"], pt["x"], pt["xc"], pt["th_hat"], pt["yd"])
        u, xi = out["u"].item(), out["xi"].item()
        xi_dot, _ = _xi_dot_chain(d, pt, u, known)
        x_xi = out["x_xi"]
        V = 0.5 * xi ** 2
        Vdot = xi * xi_dot
        if lin.m:
            V += 0.5 * x_xi @ lin.P_xi @ x_xi
            Vdot += x_xi @ lin.P_xi @ (lin.A_xi @ x_xi + lin.B_xi.ravel() * xi)
        assert Vdot <= -d.lambda_V * V + d.spec.controller.epsilon + 1e-9 * max(1.0, abs(Vdot))
        # robust-term conditions [35] (ii)
        assert xi * out["alpha_s2"].item() <= 1e-15


def test_lyapunov_inequality_can_fail():
    """Negative control: with a gain far below [34] the inequality is violated somewhere."""
    data = _spec(2, "none", "dcarc", "tanh", None)
    data["plant"]["dynamics"] = "-a*x2 - b*sin(3*x1) - c"
    data["controller"]["k_s1"] = 0.01
    data["controller"]["epsilon"] = 5.0  # a weak robust term, so k_s1 matters
    d = design_of(data)
    assert not d.certified
    rng = np.random.default_rng(41)
    violated = 0
    for pt in _points(d, rng, 400):
        out = d.control(pt["t"], pt["x"], pt["xc"], pt["th_hat"], pt["yd"])
        u, xi = out["u"].item(), out["xi"].item()
        x, yd = pt["x"], pt["yd"]
        phi = np.array([-x[1], -np.sin(3 * x[0]), -1.0])
        f = phi @ pt["theta"] + pt["Delta"] + u
        xi_dot = d.lin.L_xi @ (np.array([x[1], f]) - yd[1:3])
        x_xi = out["x_xi"]
        V = 0.5 * xi ** 2 + 0.5 * x_xi @ d.lin.P_xi @ x_xi
        Vdot = xi * xi_dot + x_xi @ d.lin.P_xi @ (d.lin.A_xi @ x_xi + d.lin.B_xi.ravel() * xi)
        violated += Vdot > -d.lambda_V * V + d.spec.controller.epsilon
    assert violated > 0
