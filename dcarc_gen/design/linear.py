"""Linear part of the design: sliding dynamics G_ξ, compensator, A_ξ, P_ξ (§3).

With K = [C_c, l_1 … l_{n−1}] the state matrix of [29] is A_ξ = A_0 − B_ξ K,
where A_0 and B_ξ depend only on n and (A_c, B_c): so placing the poles of
G_ξ [26] is a single-input pole placement for K (the characteristic-
polynomial identity of the math page, solved by Ackermann's formula in
python-control). For n = 1 the same holds with x_ξ = x_c, A_0 = A_c, B_ξ = B_c.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.optimize import minimize_scalar, minimize


class SlidingError(ValueError):
    """A linear-design problem; ``field`` names the controller field at fault."""

    def __init__(self, field: str, message: str):
        super().__init__(message)
        self.field = field


def structure(n: int, A_c: np.ndarray, B_c: np.ndarray):
    """A_0 and B_ξ with A_ξ = A_0 − B_ξ K, K = [C_c, l] (math page [29]).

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


def ctrb_rank(A: np.ndarray, B: np.ndarray) -> int:
    m = A.shape[0]
    cols = [B]
    for _ in range(m - 1):
        cols.append(A @ cols[-1])
    W = np.hstack(cols)
    return int(np.linalg.matrix_rank(W, tol=1e-9 * max(1.0, np.abs(W).max())))


def place(n: int, A_c: np.ndarray, B_c: np.ndarray, poles) -> np.ndarray:
    """K = [C_c, l] placing eig(A_ξ) at ``poles`` (Ackermann, python-control)."""
    import control

    A0, B = structure(n, A_c, B_c)
    if A0.shape[0] == 0:
        return np.zeros(0)
    if ctrb_rank(A0, B) < A0.shape[0]:
        raise SlidingError("compensator", "the compensator (A_c, B_c) is not controllable "
                           "from e_1, so the poles of G_ξ cannot be placed")
    K = np.asarray(control.acker(A0, B, np.asarray(poles)), dtype=float).ravel()
    if np.iscomplexobj(K):
        K = K.real
    return K


@dataclass
class SlidingDesign:
    """The linear matrices of §3 (numpy arrays; empty where n_c = 0 or n = 1)."""

    n: int
    n_c: int
    A_c: np.ndarray
    B_c: np.ndarray
    C_c: np.ndarray
    l: np.ndarray
    L_xi: np.ndarray
    A_xi: np.ndarray
    B_xi: np.ndarray
    C_xi: np.ndarray
    C_e: np.ndarray
    Q_xi: np.ndarray
    P_xi: np.ndarray
    k0: float
    scaling: np.ndarray

    @property
    def m(self) -> int:
        """Dimension of x_ξ (n_c + n − 1)."""
        return self.A_xi.shape[0]

    @property
    def K(self) -> np.ndarray:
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
    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A_xi) if self.m else np.zeros(0, dtype=complex)


def lyapunov(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """P with AᵀP + PA = −Q [30] (scipy), symmetrised."""
    P = sla.solve_continuous_lyapunov(A.T, -Q)
    return 0.5 * (P + P.T)


def assemble(n, A_c, B_c, C_c, l, Q, k0, scaling=None) -> SlidingDesign:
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


def rescale(A_c, B_c, C_c, s):
    """The same G_c(s) realised in x_c' = diag(s) x_c."""
    T = np.diag(s)
    Ti = np.diag(1.0 / s)
    return T @ A_c @ Ti, T @ B_c.reshape(-1, 1), np.ravel(C_c).reshape(1, -1) @ Ti


def best_scaling(n, A_c, B_c, C_c, l) -> np.ndarray:
    """Diagonal state scaling of the compensator that maximises λ_V (Q = I, k_0 = ½).

    Math page §6: the realisation of the same G_c(s) changes P_ξ, hence λ_V
    and the gain [34] asks for, by orders of magnitude. The search is in
    log-space, deterministic (a grid, then a bounded refinement).
    """
    nc = A_c.shape[0]
    if nc == 0:
        return np.ones(0)
    m = nc + n - 1
    Q = np.eye(m)

    def cost(logs):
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
    return 10.0 ** (center + np.asarray(best))


def zoh(A_c: np.ndarray, B_c: np.ndarray, T: float):
    """Exact zero-order-hold discretisation of ẋ_c = A_c x_c + B_c e_1 [24]."""
    nc = A_c.shape[0]
    M = np.zeros((nc + 1, nc + 1))
    M[:nc, :nc] = A_c
    M[:nc, nc:] = B_c.reshape(nc, 1)
    E = sla.expm(M * T)
    return E[:nc, :nc], E[:nc, nc:]


def is_observable(A: np.ndarray, C: np.ndarray) -> bool:
    return ctrb_rank(A.T, C.reshape(1, -1).T) == A.shape[0]
