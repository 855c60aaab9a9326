"""Linear part of the design: sliding dynamics G_ξ, compensator, A_ξ, P_ξ (theory §3).

With K = [C_c, l_1 … l_{n−1}] the state matrix of [29] is A_ξ = A_0 − B_ξ K,
where A_0 and B_ξ depend only on n and (A_c, B_c): so placing the poles of
G_ξ [26] is a single-input pole placement for K (the characteristic-
polynomial identity of theory §3, solved by Ackermann's formula; a test
checks it against python-control's ``acker``). For n = 1 the same holds with
x_ξ = x_c, A_0 = A_c, B_ξ = B_c.

The sampled-data check (theory §6) needs the loop sampled at T with
zero-order hold; :class:`SampledLoop` holds everything of it that does not
depend on the feedback gain, computed once per design.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from dcarc_gen.design.types import FloatArray, InexactArray

EXPM_TAYLOR_ORDER = 18   # terms of the Taylor series in expm (after scaling to norm ≤ 1/2)


class SlidingError(ValueError):
    """A linear-design problem; ``field`` names the controller field at fault."""

    def __init__(self, field: str, message: str):
        super().__init__(message)
        self.field = field


def structure(n: int, A_c: FloatArray, B_c: FloatArray) -> tuple[FloatArray, FloatArray]:
    """A_0 and B_ξ with A_ξ = A_0 − B_ξ K, K = [C_c, l] [29].

    x_ξ = [x_c, e_1, …, e_{n−1}]. For n ≥ 2: ẋ_c = A_c x_c + B_c e_1,
    ė_i = e_{i+1}, ė_{n−1} = e_n = ξ − K x_ξ. For n = 1: e_1 = ξ − C_c x_c.
    """
    nc = A_c.shape[0]
    if n == 1:
        return A_c.copy(), B_c.reshape(nc, 1).copy()
    m = nc + n - 1
    A0 = np.zeros((m, m))
    A0[:nc, :nc] = A_c
    A0[:nc, nc] = B_c.ravel()
    for i in range(n - 2):
        A0[nc + i, nc + i + 1] = 1.0
    B = np.zeros((m, 1))
    B[-1, 0] = 1.0
    return A0, B


def ctrb_rank(A: FloatArray, B: FloatArray) -> int:
    m = A.shape[0]
    cols = [B]
    for _ in range(m - 1):
        cols.append(A @ cols[-1])
    W = np.hstack(cols)
    return int(np.linalg.matrix_rank(W, tol=1e-9 * max(1.0, np.abs(W).max())))


def acker(A: FloatArray, B: FloatArray, poles: npt.ArrayLike) -> FloatArray:
    """Ackermann's formula: K with eig(A − B K) = ``poles`` (single input).

    K = e_mᵀ W⁻¹ p(A), W = [B, AB, …, A^(m−1)B], p the monic polynomial with
    roots ``poles`` (evaluated by Horner's scheme).
    """
    m = A.shape[0]
    coeffs = np.real(np.poly(np.asarray(poles, dtype=complex)))
    pA = np.zeros((m, m))
    for c in coeffs:
        pA = pA @ A + c * np.eye(m)
    cols = [B.reshape(m, 1)]
    for _ in range(m - 1):
        cols.append(A @ cols[-1])
    W = np.hstack(cols)
    e_m = np.zeros(m)
    e_m[-1] = 1.0
    return np.linalg.solve(W.T, e_m) @ pA


def place(n: int, A_c: FloatArray, B_c: FloatArray, poles: npt.ArrayLike) -> FloatArray:
    """K = [C_c, l] placing eig(A_ξ) at ``poles`` (Ackermann's formula)."""
    A0, B = structure(n, A_c, B_c)
    if A0.shape[0] == 0:
        return np.zeros(0)
    if ctrb_rank(A0, B) < A0.shape[0]:
        raise SlidingError("compensator", "the compensator (A_c, B_c) is not controllable "
                           "from e_1, so the poles of G_ξ cannot be placed")
    return acker(A0, B, poles)


@dataclass
class SlidingDesign:
    """The linear matrices of theory §3 (numpy arrays; empty where n_c = 0 or n = 1)."""

    n: int
    n_c: int
    A_c: FloatArray
    B_c: FloatArray
    C_c: FloatArray
    l: FloatArray
    L_xi: FloatArray
    A_xi: FloatArray
    B_xi: FloatArray
    C_xi: FloatArray
    C_e: FloatArray
    Q_xi: FloatArray
    P_xi: FloatArray
    k0: float
    scaling: FloatArray

    @property
    def m(self) -> int:
        """Dimension of x_ξ (n_c + n − 1)."""
        m: int = self.A_xi.shape[0]
        return m

    @property
    def K(self) -> FloatArray:
        return np.concatenate([self.C_c.ravel(), self.l])

    @property
    def lambda_min_Q(self) -> float:
        return float(np.linalg.eigvalsh(self.Q_xi).min()) if self.m else float("inf")

    @property
    def lambda_max_P(self) -> float:
        return float(np.linalg.eigvalsh(self.P_xi).max()) if self.m else 0.0

    @property
    def lambda_min_P(self) -> float:
        return float(np.linalg.eigvalsh(self.P_xi).min()) if self.m else 0.0

    @property
    def lambda_V_x(self) -> float:
        """(λ_min(Q_ξ) − k_0)/λ_max(P_ξ), the x_ξ part of λ_V [38] (∞ if no x_ξ)."""
        if not self.m:
            return float("inf")
        return (self.lambda_min_Q - self.k0) / self.lambda_max_P

    @property
    def poles(self) -> InexactArray:
        return np.linalg.eigvals(self.A_xi) if self.m else np.zeros(0, dtype=complex)

    @property
    def e1_gain(self) -> float:
        """max e_1² / (2V) over x_e: C_e,1 W⁻¹ C_e,1ᵀ with W = blkdiag(P_ξ, 1).

        V = ½ x_ξᵀP_ξ x_ξ + ½ ξ² [37] and e_1 = C_e,1 x_e [31], so
        |e_1| ≤ √(2 V · e1_gain) (Cauchy–Schwarz in the W inner product).
        """
        return self.e1_gain_with(1.0)

    def e1_gain_with(self, weight: float) -> float:
        """:attr:`e1_gain` for V = ½x_ξᵀP_ξx_ξ + ½·weight·ξ², W = blkdiag(P_ξ, weight)
        (weight θ_0 with an unknown inertia, theory §10).

        A weight ≤ 0 (a true θ_0 outside its box, which the scenario check flags) bounds
        nothing: the gain is infinite.
        """
        if not weight > 0:
            return float("inf")
        m = self.m
        W = np.zeros((m + 1, m + 1))
        W[:m, :m] = self.P_xi
        W[m, m] = weight
        row = self.C_e[0]
        return float(row @ np.linalg.solve(W, row))

    @property
    def BtP(self) -> FloatArray:
        """B_ξᵀP_ξ (1 × m), the gain on x_ξ in α_s1 [33] that cancels the cross term of [40]."""
        BtP: FloatArray = self.B_xi.T @ self.P_xi
        return BtP

    @property
    def feedback_row(self) -> tuple[FloatArray, FloatArray]:
        """(F_e, F_c): the linear part of α_s1 without k_s1 ξ, as −F_e e − F_c x_c.

        α_s1 + k_s1 ξ = −C_c(A_c x_c + B_c e_1) − lᵀ[e_2..e_n] − B_ξᵀP_ξ x_ξ [33].
        """
        n, nc = self.n, self.n_c
        F_e = np.zeros(n)
        F_c = np.zeros(nc)
        if nc:
            F_c += (self.C_c @ self.A_c).ravel()
            F_e[0] += float((self.C_c @ self.B_c).item())
        if n >= 2:
            F_e[1:] += self.l
        if self.m:
            r = self.BtP.ravel()
            F_c += r[:nc]
            F_e[: n - 1] += r[nc:]
        return F_e, F_c


def sliding_polynomials(lin: SlidingDesign) -> tuple[FloatArray, FloatArray]:
    """Numerator and denominator of G_ξ(s) [26], coefficients by falling powers of s.

    G_ξ(s) = 1 / (s^(n−1) + l_{n−1} s^(n−2) + … + l_1 + G_c(s)), G_c = C_c (sI − A_c)⁻¹ B_c,
    times det(sI − A_c) above and below: the numerator is det(sI − A_c), the
    denominator det(sI − A_ξ) (the characteristic-polynomial identity of theory §3).
    It is also C_ξ (sI − A_ξ)⁻¹ B_ξ (+ 1 for n = 1, where e_1 = ξ − C_c x_c) [29].
    """
    num: FloatArray = np.real(np.poly(lin.A_c)) if lin.n_c else np.ones(1)
    den: FloatArray = np.real(np.poly(lin.A_xi)) if lin.m else np.ones(1)
    return num, den


def lyapunov(A: FloatArray, Q: FloatArray) -> FloatArray:
    """P with AᵀP + PA = −Q [30], symmetrised.

    Solved as the linear system (I ⊗ Aᵀ + Aᵀ ⊗ I) vec P = −vec Q (A is at most
    (n−1+n_c)-square here, so the Kronecker form is small and exact enough).
    """
    m = A.shape[0]
    eye = np.eye(m)
    K = np.kron(eye, A.T) + np.kron(A.T, eye)
    P: FloatArray = np.linalg.solve(K, -Q.reshape(-1)).reshape(m, m)
    symmetric: FloatArray = 0.5 * (P + P.T)
    return symmetric


def assemble(n: int, A_c: FloatArray, B_c: FloatArray, C_c: FloatArray, l: FloatArray,
             Q: FloatArray, k0: float, scaling: FloatArray | None = None) -> SlidingDesign:
    """Build A_ξ, B_ξ, C_ξ [29], C_e [31] and P_ξ [30] for given gains."""
    nc = A_c.shape[0]
    A0, B = structure(n, A_c, B_c)
    K = np.concatenate([np.ravel(C_c), np.ravel(l)])
    A_xi = A0 - B @ K.reshape(1, -1)
    m = A_xi.shape[0]
    C_xi = np.zeros((1, m))
    if n >= 2:
        C_xi[0, nc] = 1.0
    else:
        C_xi[0, :nc] = -np.ravel(C_c)  # e_1 = ξ − C_c x_c: C_ξ x_ξ plus ξ
    C_e = np.zeros((n, m + 1))
    C_e[: n - 1, nc: nc + n - 1] = np.eye(n - 1)
    C_e[n - 1, :m] = -K
    C_e[n - 1, m] = 1.0
    P = lyapunov(A_xi, Q) if m else np.zeros((0, 0))
    return SlidingDesign(n=n, n_c=nc, A_c=A_c, B_c=B_c.reshape(nc, 1),
                         C_c=np.ravel(C_c).reshape(1, nc), l=np.ravel(l).astype(float),
                         L_xi=np.concatenate([np.ravel(l), [1.0]]), A_xi=A_xi, B_xi=B,
                         C_xi=C_xi, C_e=C_e, Q_xi=Q, P_xi=P, k0=float(k0),
                         scaling=np.ones(nc) if scaling is None else scaling)


def rescale(A_c: FloatArray, B_c: FloatArray, C_c: FloatArray,
            s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The same G_c(s) realised in x_c' = diag(s) x_c."""
    T = np.diag(s)
    Ti = np.diag(1.0 / s)
    return T @ A_c @ Ti, T @ B_c.reshape(-1, 1), np.ravel(C_c).reshape(1, -1) @ Ti


def best_scaling(n: int, A_c: FloatArray, B_c: FloatArray, C_c: FloatArray,
                 l: FloatArray) -> FloatArray:
    """Diagonal state scaling of the compensator that maximises λ_V (Q = I, k_0 = ½).

    Theory §6: the realisation of the same G_c(s) changes P_ξ, hence λ_V
    and the gain [34] asks for, by orders of magnitude. The search is in
    log-space, deterministic (a grid, then a bounded refinement).
    """
    from scipy.optimize import minimize, minimize_scalar

    nc = A_c.shape[0]
    if nc == 0:
        return np.ones(0)
    m = nc + n - 1
    Q = np.eye(m)

    def cost(logs: npt.ArrayLike) -> float:
        s = 10.0 ** (center + np.asarray(logs, dtype=float))
        Ap, Bp, Cp = rescale(A_c, B_c, C_c, s)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                d = assemble(n, Ap, Bp, Cp, l, Q, 0.5)
                lam = d.lambda_V_x
            except (ValueError, np.linalg.LinAlgError, RuntimeWarning):
                return 1e9
        return -np.log(lam) if lam > 0 and np.isfinite(lam) else 1e9

    # centre the search on the balanced scaling |B_c,i| = |C_c,i| of each state
    bn = np.abs(np.ravel(B_c))
    cn = np.abs(np.ravel(C_c))
    center = np.where((bn > 0) & (cn > 0), 0.5 * np.log10(np.where(cn > 0, cn, 1) /
                                                           np.where(bn > 0, bn, 1)), 0.0)
    grid = np.linspace(-4, 4, 33)
    if nc == 1:
        vals = [cost([g]) for g in grid]
        i = int(np.argmin(vals))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        res = minimize_scalar(lambda g: cost([g]), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-4})
        best = res.x if res.fun <= vals[i] else grid[i]
        return np.array([10.0 ** (center[0] + best)])
    x0 = np.zeros(nc)
    for k in range(nc):  # coordinate grid for a start point
        vals = []
        for g in grid:
            trial = x0.copy()
            trial[k] = g
            vals.append(cost(trial))
        x0[k] = grid[int(np.argmin(vals))]
    res = minimize(cost, x0, method="Nelder-Mead",
                   options={"xatol": 1e-4, "fatol": 1e-9, "maxiter": 2000})
    best = res.x if res.fun <= cost(x0) else x0
    scaling: FloatArray = 10.0 ** (center + np.asarray(best))
    return scaling


def zoh(A_c: FloatArray, B_c: FloatArray, T: float) -> tuple[FloatArray, FloatArray]:
    """Exact zero-order-hold discretisation of ẋ_c = A_c x_c + B_c e_1 [24]."""
    nc = A_c.shape[0]
    if nc == 0:
        return np.zeros((0, 0)), np.zeros((0, 1))
    M = np.zeros((nc + 1, nc + 1))
    M[:nc, :nc] = A_c
    M[:nc, nc:] = B_c.reshape(nc, 1)
    E = expm(M * T)
    return E[:nc, :nc], E[:nc, nc:]


def expm(M: FloatArray) -> FloatArray:
    """Matrix exponential of a small square matrix: scaling and squaring of the Taylor
    series (‖M/2^s‖₁ ≤ 1/2, terms to order 18: truncation below 1e-22 relative).

    The matrices here are small and ‖M‖·T is usually far below 1 (no squaring). Not
    scipy's Padé: importing scipy costs more than a whole design. Tested against
    ``scipy.linalg.expm``.
    """
    A = np.asarray(M, dtype=float)
    eye = np.eye(A.shape[0])
    norm = float(np.abs(A).sum(axis=0).max()) if A.size else 0.0
    s = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    A = A / 2.0 ** s
    E, term = eye.copy(), eye
    for k in range(1, EXPM_TAYLOR_ORDER + 1):
        term = term @ A / k
        E = E + term
    for _ in range(s):
        E = E @ E
    result: FloatArray = E
    return result


def is_observable(A: FloatArray, C: FloatArray) -> bool:
    m: int = A.shape[0]
    return ctrb_rank(A.T, C.reshape(1, -1).T) == m


def integrator_chain_zoh(n: int, T: float) -> tuple[FloatArray, FloatArray]:
    """(Φ, Γ) of the chain of n integrators ė_i = e_{i+1}, ė_n = w, sampled at T
    with zero-order hold on w: Φ_ij = T^(j−i)/(j−i)! (j ≥ i), Γ_i = T^(n−i)/(n−i)!
    (closed form of expm)."""
    Phi = np.zeros((n, n))
    fact = [1.0]
    for k in range(1, n + 1):
        fact.append(fact[-1] * k)
    for i in range(n):
        for j in range(i, n):
            Phi[i, j] = T ** (j - i) / fact[j - i]
    Gam = np.array([[T ** (n - i) / fact[n - i]] for i in range(n)])
    return Phi, Gam


@dataclass(frozen=True)
class SampledLoop:
    """The linear error loop sampled at T, M(G) = M_0 + G·M_1 (theory §6).

    State z = [e_1..e_n, x_c]; the input of the chain is the linear part of
    α_s1 + α_s2 with the total gain G on ξ: w = −G ξ − F_e e − F_c x_c; x_c
    advances by the exact ZOH (A_d, B_d) of [24]. Nothing here depends on G,
    so the spectral radius at any gain is one eigenvalue problem.
    """

    T: float
    Ad: FloatArray
    Bd: FloatArray
    M0: FloatArray
    M1: FloatArray

    def matrix(self, gain: float) -> FloatArray:
        """Closed-loop transition matrix at total gain G on ξ."""
        return self.M0 + gain * self.M1

    def spectral_radius(self, gain: float) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(self.matrix(gain)))))


def sampled_loop(lin: SlidingDesign, T: float) -> SampledLoop:
    """The gain-independent matrices of the loop sampled at T (computed once)."""
    n, nc = lin.n, lin.n_c
    Phi, Gam = integrator_chain_zoh(n, T)
    Ad, Bd = zoh(lin.A_c, lin.B_c, T)
    F_e, F_c = lin.feedback_row
    M0 = np.zeros((n + nc, n + nc))
    M1 = np.zeros((n + nc, n + nc))
    M0[:n, :n] = Phi - Gam @ F_e.reshape(1, -1)
    M1[:n, :n] = -Gam @ lin.L_xi.reshape(1, -1)
    if nc:
        M0[:n, n:] = -Gam @ F_c.reshape(1, -1)
        M1[:n, n:] = -Gam @ lin.C_c.reshape(1, -1)
        M0[n:, 0] = Bd.ravel()
        M0[n:, n:] = Ad
    return SampledLoop(T=float(T), Ad=Ad, Bd=Bd, M0=M0, M1=M1)
