"""Acceptance: pole placement, Lyapunov matrix, x_c(0) of [27] for n = 1, 2, 3."""

import numpy as np
import pytest
import sympy as sp
from helpers import base_spec, design_of

RESONANT = {"type": "explicit", "A_c": [[0.0, 1.0], [-4.0, 0.0]], "B_c": [0.0, 1.0]}
CASES = [
    (1, "none"), (1, "integral"), (1, RESONANT),
    (2, "none"), (2, "integral"), (2, RESONANT),
    (3, "none"), (3, "integral"), (3, RESONANT),
]


def _ids(case):
    n, comp = case
    return f"n{n}-{comp if isinstance(comp, str) else 'resonant'}"


@pytest.mark.parametrize("case", CASES, ids=[_ids(c) for c in CASES])
def test_poles_lyapunov_and_initial_state(case):
    n, comp = case
    data = base_spec(n, comp)
    d = design_of(data)
    lin = d.lin
    requested = np.array(data["controller"].get("poles", []), dtype=float)
    assert lin.m == len(requested)
    if lin.m:
        achieved = np.sort_complex(np.linalg.eigvals(lin.A_xi))
        assert np.max(np.abs(achieved - np.sort_complex(requested.astype(complex)))) < 1e-9
        # P_ξ s.p.d. and the Lyapunov residual [30]
        P, A, Q = lin.P_xi, lin.A_xi, lin.Q_xi
        assert np.allclose(P, P.T, atol=0)
        assert np.linalg.eigvalsh(P).min() > 0
        resid = np.linalg.norm(A.T @ P + P @ A + Q)
        assert resid < 1e-9 * np.linalg.norm(Q)
    else:
        assert d.lambda_V == pytest.approx(2 * d.spec.controller.k_xi)
    # ξ(0) = 0 after x_c(0) of [27] (when there is a compensator), from the definition [25]
    rng = np.random.default_rng(n)
    for _ in range(20):
        x0 = rng.uniform(-1, 1, n)
        yd0 = rng.uniform(-1, 1, n + 1)
        xc0 = d.xc0(x0, yd0)
        xi = float(lin.L_xi @ (x0 - yd0[:n]) + (lin.C_c @ xc0).sum())
        if lin.n_c:
            assert abs(xi) < 1e-12 * max(1.0, np.abs(x0).max())
        else:
            assert xc0.size == 0


@pytest.mark.parametrize("case", CASES, ids=[_ids(c) for c in CASES])
def test_characteristic_polynomial_identity(case):
    """(s^(n−1) + l_{n−1}s^(n−2) + … + l_1)·det(sI − A_c) + C_c adj(sI − A_c) B_c = ∏(s − p)."""
    n, comp = case
    data = base_spec(n, comp)
    d = design_of(data)
    lin = d.lin
    if not lin.m:
        pytest.skip("no sliding poles for n = 1 without compensator")
    s = sp.Symbol("s")
    Ac = sp.Matrix(lin.A_c.tolist()) if lin.n_c else sp.zeros(0, 0)
    lpoly = s ** (n - 1) + sum(lin.l[i] * s ** i for i in range(n - 1))
    if lin.n_c:
        M = s * sp.eye(lin.n_c) - Ac
        lhs = lpoly * M.det() + (sp.Matrix(lin.C_c.tolist()) * M.adjugate() *
                                 sp.Matrix(lin.B_c.tolist()))[0, 0]
    else:
        lhs = lpoly
    want = sp.prod([s - p for p in data["controller"]["poles"]])
    lc = sp.Poly(sp.expand(lhs), s).all_coeffs()
    wc = sp.Poly(sp.expand(want), s).all_coeffs()
    assert len(lc) == len(wc)
    for a, b in zip(lc, wc):
        assert abs(float(a) - float(b)) <= 1e-8 * max(1.0, abs(float(b)))


def test_complex_and_repeated_poles():
    d = design_of(base_spec(3, "none", poles=["-20±10j"]))
    eig = np.sort_complex(np.linalg.eigvals(d.lin.A_xi))
    assert np.allclose(eig, np.sort_complex(np.array([-20 - 10j, -20 + 10j])), atol=1e-9)
    # a repeated pole: compare characteristic polynomials (eigenvalues of a Jordan
    # block are ill-conditioned, so the polynomial is the meaningful check)
    d = design_of(base_spec(3, "integral", poles=[-15, -15, -15]))
    coeffs = np.poly(d.lin.A_xi)
    assert np.allclose(coeffs, [1, 45, 675, 3375], rtol=1e-9)


def test_integral_realisation_raises_lambda_V():
    """Theory §6: the auto realisation of the same G_c(s) gives a much larger λ_V."""
    auto = design_of(base_spec(2, "integral", poles=[-20, -25]))
    given = design_of(base_spec(2, {"type": "integral", "realisation": "as_given"},
                                poles=[-20, -25]))
    # same transfer function G_c(s) = C_c B_c / s
    gc_auto = (auto.lin.C_c @ auto.lin.B_c).item()
    gc_given = (given.lin.C_c @ given.lin.B_c).item()
    assert gc_auto == pytest.approx(gc_given, rel=1e-9)
    assert given.lin.B_c.item() == 1.0
    assert auto.lin.lambda_V_x > 20 * given.lin.lambda_V_x
    # and nothing else near the chosen scaling does better (a local optimum)
    from dcarc_gen.design import linear as sliding

    lin = auto.lin
    for f in (0.8, 1.25):
        A, B, C = sliding.rescale(lin.A_c, lin.B_c, lin.C_c, np.array([f]))
        other = sliding.assemble(2, A, B, C, lin.l, np.eye(2), 0.5)
        ref = sliding.assemble(2, lin.A_c, lin.B_c, lin.C_c, lin.l, np.eye(2), 0.5)
        assert other.lambda_V_x <= ref.lambda_V_x * (1 + 1e-6)


def test_compensator_zoh_matches_integration():
    from scipy.integrate import solve_ivp

    d = design_of(base_spec(2, RESONANT))
    T = d.sample_time * 50
    from dcarc_gen.design.linear import zoh

    Ad, Bd = zoh(d.lin.A_c, d.lin.B_c, T)
    xc = np.array([0.3, -0.2])
    e1 = 0.7
    sol = solve_ivp(lambda t, z: d.lin.A_c @ z + d.lin.B_c.ravel() * e1, (0, T), xc,
                    rtol=1e-12, atol=1e-14)
    assert np.allclose(Ad @ xc + Bd.ravel() * e1, sol.y[:, -1], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_ackermann_matches_python_control(seed):
    """The own Ackermann formula against python-control's ``acker`` (an independent oracle)."""
    import control

    from dcarc_gen.design.linear import place, structure

    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 5))
    nc = int(rng.integers(0, 3))
    A_c = rng.normal(size=(nc, nc))
    B_c = rng.normal(size=(nc, 1))
    m = nc + n - 1
    poles = -np.sort(rng.uniform(1.0, 30.0, m))
    K = place(n, A_c, B_c, poles)
    A0, B = structure(n, A_c, B_c)
    want = np.asarray(control.acker(A0, B, poles), dtype=float).ravel()
    assert np.allclose(K, want, rtol=1e-8, atol=1e-10)
    got = np.sort(np.linalg.eigvals(A0 - B @ K.reshape(1, -1)).real)
    assert np.allclose(got, np.sort(poles), rtol=1e-6)


def test_integrator_chain_zoh_is_the_matrix_exponential():
    """The closed-form (Φ, Γ) of the sampled integrator chain is expm of the augmented matrix."""
    import scipy.linalg as sla

    from dcarc_gen.design.linear import integrator_chain_zoh

    for n in range(1, 7):
        T = 0.37
        S = np.zeros((n + 1, n + 1))
        for i in range(n):
            S[i, i + 1] = 1.0
        E = sla.expm(S * T)
        Phi, Gam = integrator_chain_zoh(n, T)
        assert np.allclose(Phi, E[:n, :n], rtol=1e-13, atol=1e-15)
        assert np.allclose(Gam, E[:n, n:], rtol=1e-13, atol=1e-15)
