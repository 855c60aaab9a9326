"""Acceptance (issue 18): the closed loop with an unknown inertia θ_0 (theory §10).

The plant θ_0 ẋ_n = u + f_0 + φᵀθ + Δ is written out again here in numpy; ξ̇ comes
from the chain rule through ξ [25] and x_c [24], and m from its definition
(−C_c(A_c x_c + B_c e_1) − lᵀ[e_2..e_n]), not from the tool. Checked against

    θ_0 ξ̇ = −k_s1 ξ − B_ξᵀP_ξ x_ξ − (θ_0 − θ_0,n) m + φ̃ᵀθ − ψ_dᵀϑ̃ + Δ + α_s2

(ARC: ψ = [−a_r; φ(x)], no mismatch), and the Lyapunov inequality with
V = ½x_ξᵀP_ξx_ξ + ½θ_0ξ² and the λ_V the design reports.
"""

import copy

import numpy as np
import pytest
from helpers import base_spec, design_of

COMP = {"none": "none", "integral": "integral",
        "resonant": {"type": "explicit", "A_c": [[0.0, 1.0], [-4.0, 0.0]], "B_c": [0.0, 1.0]}}
BOX = (0.5, 2.0)


def plant_phi(x):
    """φ(x) of base_spec: θ_0 ẋ_n = u − a x_n − b sin(x_1) − c."""
    return np.array([-x[-1], -np.sin(x[0]), -1.0])


def inertia_spec(n, comp, law="dcarc", robust="quadratic", box=BOX, nominal=None):
    # the algebra, not the sampled loop, is under test here (n = 3 with a resonant
    # compensator and a 1:4 mass box asks for a gain the 10 kHz loop cannot bear)
    data = base_spec(n, COMP[comp], law=law, robust_term=robust, limits={"enforce": False})
    data["plant"]["inertia"] = {"min": box[0], "max": box[1]}
    if nominal is not None:
        data["plant"]["inertia"]["nominal"] = nominal
    return data


VARIANTS = [(n, comp, "dcarc", "quadratic") for n in (1, 2, 3)
            for comp in ("none", "integral", "resonant")]
VARIANTS += [(2, "integral", "arc", "quadratic"), (3, "none", "arc", "tanh"),
             (1, "integral", "arc", "quadratic"), (2, "none", "drc", "tanh"),
             (3, "integral", "drc", "quadratic")]
IDS = ["-".join(v) if isinstance(v[0], str) else f"n{v[0]}-{v[1]}-{v[2]}-{v[3]}"
       for v in VARIANTS]


def _points(d, rng, count):
    """Random (t, x, x_c, ϑ̂, ϑ, Δ, y_d); θ_0 often at an end of its box."""
    n, nc = d.n, d.n_c
    lo, hi = d.theta_min, d.theta_max
    for k in range(count):
        theta = rng.uniform(lo, hi)
        if k % 3:
            theta[0] = (lo[0], hi[0])[k % 3 - 1]
        yield dict(t=rng.uniform(0, 10), x=rng.uniform(-1, 1, n), xc=rng.uniform(-1, 1, nc),
                   th_hat=rng.uniform(lo, hi), theta=theta, Delta=rng.uniform(-0.1, 0.1),
                   yd=np.concatenate([rng.uniform(-1, 1, n), rng.uniform(-3, 3, 1)]))


def _chain(d, pt, u):
    """(ξ̇, m) by the chain rule from the plant written out here."""
    n, lin = d.n, d.lin
    x, yd, theta = pt["x"], pt["yd"], pt["theta"]
    xn_dot = (u + plant_phi(x) @ theta[1:] + pt["Delta"]) / theta[0]
    xdot = np.concatenate([x[1:], [xn_dot]])
    e = x - yd[:n]
    xi_dot = lin.L_xi @ (xdot - yd[1:n + 1])
    m = -lin.l @ e[1:] if n > 1 else 0.0
    if lin.n_c:
        xc_dot = lin.A_c @ pt["xc"] + lin.B_c.ravel() * e[0]
        xi_dot += (lin.C_c @ xc_dot).item()
        m -= (lin.C_c @ xc_dot).item()
    return xi_dot, m


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_identity_with_inertia(variant):
    n, comp, law, robust = variant
    d = design_of(inertia_spec(n, comp, law, robust))
    terms = d.inertia
    assert terms is not None and d.param_names[0] == "M" and d.n_p == 4
    lin = d.lin
    rng = np.random.default_rng(18)
    worst = 0.0
    for pt in _points(d, rng, 250):
        out = d.control(pt["t"], pt["x"], pt["xc"], pt["th_hat"], pt["yd"])
        u, xi = out["u"].item(), out["xi"].item()
        xi_dot, m = _chain(d, pt, u)
        x, yd, theta, th_hat = pt["x"], pt["yd"], pt["theta"], pt["th_hat"]
        x_xi = out["x_xi"]
        # m = K_x x_ξ + K_ξ ξ with the gains the design reports
        m_K = (terms.K_x.ravel() @ x_xi if lin.m else 0.0) + terms.K_xi * xi
        assert abs(m_K - m) <= 1e-9 * max(1.0, abs(m))
        phi_d = plant_phi(yd[:n])
        if law == "arc":
            psi = np.concatenate([[-(yd[n] + m)], plant_phi(x)])
            mismatch = 0.0
        else:
            psi = np.concatenate([[-yd[n]], phi_d])
            mismatch = (theta[0] - terms.nominal) * m
        phi_tilde = (plant_phi(x) - psi[1:]) @ theta[1:]
        cross = (lin.B_xi.T @ lin.P_xi @ x_xi).item() if lin.m else 0.0
        lhs = theta[0] * xi_dot
        rhs = (-out["k_s1"].item() * xi - cross - mismatch + phi_tilde
               - psi @ (th_hat - theta) + pt["Delta"] + out["alpha_s2"].item())
        scale = max(1.0, abs(lhs), abs(rhs), abs(u))
        worst = max(worst, abs(lhs - rhs) / scale)
    assert worst < 1e-9


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_lyapunov_inequality_with_inertia(variant):
    """V̇ ≤ −λ_V V + ε, V = ½x_ξᵀP_ξx_ξ + ½θ_0ξ², at random points of the domain."""
    n, comp, law, robust = variant
    d = design_of(inertia_spec(n, comp, law, robust))
    lin, eps = d.lin, d.spec.controller.epsilon
    assert d.lambda_V == pytest.approx(min(lin.lambda_V_x, 2 * d.spec.controller.k_xi / BOX[1]))
    rng = np.random.default_rng(19)
    for pt in _points(d, rng, 300):
        out = d.control(pt["t"], pt["x"], pt["xc"], pt["th_hat"], pt["yd"])
        u, xi = out["u"].item(), out["xi"].item()
        xi_dot, _ = _chain(d, pt, u)
        x_xi = out["x_xi"]
        th0 = pt["theta"][0]
        V, Vdot = 0.5 * th0 * xi ** 2, th0 * xi * xi_dot
        if lin.m:
            V += 0.5 * x_xi @ lin.P_xi @ x_xi
            Vdot += x_xi @ lin.P_xi @ (lin.A_xi @ x_xi + lin.B_xi.ravel() * xi)
        assert Vdot <= -d.lambda_V * V + eps + 1e-9 * max(1.0, abs(Vdot))
        assert xi * out["alpha_s2"].item() <= 1e-15   # [35] (ii)


def test_lyapunov_inequality_needs_the_mismatch_term():
    """Negative control: without Δθ_0 in δ_x, δ_ξ (k_s1 of the unit-gain design, a weak
    robust term) V̇ ≤ −λ_V V + ε fails somewhere for a θ_0 at an end of the box."""
    data = inertia_spec(2, "integral", robust="tanh", box=(0.2, 5.0))
    data["controller"]["epsilon"] = 5.0
    plain = copy.deepcopy(data)
    del plain["plant"]["inertia"]
    plain["controller"]["gamma"] = 10.0
    data["controller"]["k_s1"] = design_of(plain).gains.gain[1]
    d = design_of(data)
    assert not d.certified
    rng = np.random.default_rng(20)
    violated = 0
    for pt in _points(d, rng, 400):
        out = d.control(pt["t"], pt["x"], pt["xc"], pt["th_hat"], pt["yd"])
        u, xi = out["u"].item(), out["xi"].item()
        xi_dot, _ = _chain(d, pt, u)
        x_xi, th0 = out["x_xi"], pt["theta"][0]
        V = 0.5 * th0 * xi ** 2 + 0.5 * x_xi @ d.lin.P_xi @ x_xi
        Vdot = th0 * xi * xi_dot + x_xi @ d.lin.P_xi @ (d.lin.A_xi @ x_xi
                                                         + d.lin.B_xi.ravel() * xi)
        violated += Vdot > -d.lambda_V * V + d.spec.controller.epsilon
    assert violated > 0


def test_mismatch_gains_by_hand():
    """n = 2, n_c = 1: K_x = [l_1 C_c − C_c A_c, l_1² − C_c B_c], K_ξ = −l_1 (theory §10),
    Δθ_0 = half the box with the midpoint nominal, and a given nominal moves it."""
    d = design_of(inertia_spec(2, "integral"))
    lin, terms = d.lin, d.inertia
    l1, Cc, Ac, Bc = lin.l[0], lin.C_c.item(), lin.A_c.item(), lin.B_c.item()
    assert np.allclose(terms.K_x.ravel(), [l1 * Cc - Cc * Ac, l1 ** 2 - Cc * Bc], rtol=1e-12)
    assert terms.K_xi == pytest.approx(-l1)
    assert terms.nominal == 1.25 and terms.mismatch == 0.75
    assert terms.extra_delta_x == pytest.approx(0.75 * np.hypot(*terms.K_x.ravel()))
    low = design_of(inertia_spec(2, "integral", nominal=0.5)).inertia
    assert low.nominal == 0.5 and low.mismatch == 1.5


def test_mismatch_enters_k_s1():
    """k_s1 = k_ξ + δ_ξ' + δ_x'²/(2k_0) [34] with δ' = δ + Δθ_0·(‖K_x‖, |K_ξ|)."""
    d = design_of(inertia_spec(2, "none"))
    c, terms, lin = d.spec.controller, d.inertia, d.lin
    dphi = np.array([b.upper for b in d.bounds.auto])
    d_xi = dphi[1] + terms.extra_delta_xi
    d_x = dphi[0] + dphi[1] * np.linalg.norm(lin.K) + terms.extra_delta_x
    assert d.gains.gain[1] == pytest.approx(c.k_xi + d_xi + d_x ** 2 / (2 * lin.k0), rel=1e-12)


def test_spec_defaults_and_schema():
    from helpers import to_yaml

    from dcarc_gen.spec import load_spec_text
    from dcarc_gen.spec.schema import json_schema
    data = inertia_spec(2, "none")
    data["plant"]["inertia"]["initial"] = 0.6
    data["controller"]["gamma"] = [1.0, 2.0, 3.0, 4.0]
    spec = load_spec_text(to_yaml(data), "s.yaml")
    assert spec.adapted_names() == ["M", "a", "b", "c"]
    assert spec.gamma_vector() == [1.0, 2.0, 3.0, 4.0]
    inertia = spec.plant.inertia
    assert (inertia.theta0, inertia.nominal_value, inertia.mismatch) == (0.6, 1.25, 0.75)
    d = design_of(data)
    assert list(d.theta0) == [0.6, 1.0, 0.0, 0.1] and d.adaptation.gamma[0] == 1.0
    schema = json_schema()
    assert "inertia" in schema["$defs"]["Plant"]["properties"]
    assert set(schema["$defs"]["Inertia"]["properties"]) == {"name", "min", "max", "initial",
                                                             "nominal"}


def test_n1_report_has_no_infinite_x_xi_term():
    """n = 1 without a compensator has no x_ξ: the report gives λ_V = 2k_ξ/M_max alone
    (it printed "(λ_min(Q_ξ) − k_0)/λ_max(P_ξ) = inf")."""
    from dcarc_gen.design.report import design_text

    d = design_of(inertia_spec(1, "none", "dcarc", "quadratic"))
    text = design_text(d) + "\n".join(d.certificate)
    assert "= inf" not in text and "{inf," not in text
    k_xi, inertia = d.spec.controller.k_xi, d.spec.plant.inertia
    assert f"λ_V = 2k_ξ/{inertia.name}_max = {2 * k_xi / inertia.max:.6g}" in text
    assert d.lambda_V == pytest.approx(2 * k_xi / inertia.max)
