"""Unknown inertia θ_0 of ``θ_0 ẋ_n = u + f_0 + φᵀθ + Δ`` in the normal form (theory §10).

With ξ of [25], ξ̇ = ẋ_n − a_r, a_r = y_d^(n) + m and
m = −C_c(A_c x_c + B_c e_1) − L_{ξ,n−1}ᵀ ė_{n−1} = −[C_c, L_{ξ,n−1}ᵀ] ẋ_ξ = K_x x_ξ + K_ξ ξ
(K_x = −K A_ξ, K_ξ = −K B_ξ with K = [C_c, L_{ξ,n−1}ᵀ] and A_ξ, B_ξ of [29]), so

    θ_0 ξ̇ = u + f_0 + φᵀθ + Δ − θ_0 y_d^(n) − θ_0 m.

The DCARC law estimates ϑ = [θ_0; θ] with the regressor ψ_d = [−y_d^(n); φ_d] and
keeps α_s1 = −k_s1 ξ + θ_0,n m − B_ξᵀP_ξ x_ξ with a fixed nominal θ_0,n; the
mismatch (θ_0 − θ_0,n) m enlarges δ_x, δ_ξ of [32] by Δθ_0‖K_x‖ and Δθ_0|K_ξ|.
ARC uses ψ = [−a_r; φ(x)] and has no mismatch. This module holds those numbers,
λ_V of Theorem 3 with V = ½x_ξᵀP_ξx_ξ + ½θ_0ξ², and the sampled loop, whose gain
on ξ is divided by the true θ_0 (light load critical).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from dcarc_gen.design import linear
from dcarc_gen.design.stage import LoopCheck
from dcarc_gen.design.types import FloatArray

if TYPE_CHECKING:
    from collections.abc import Callable

    from dcarc_gen.design.normal_form import RegressorBounds
    from dcarc_gen.spec.schema import Spec


@dataclass(frozen=True)
class InertiaTerms:
    """θ_0's box, its nominal θ_0,n, Δθ_0 = max|θ_0 − θ_0,n| and the gains of m.

    ``K_x`` (1 × m) and ``K_xi`` give m = K_x x_ξ + K_ξ ξ; ``law`` decides whether
    the mismatch term exists (not for ARC).
    """

    name: str
    minimum: float
    maximum: float
    nominal: float
    mismatch: float
    K_x: FloatArray
    K_xi: float
    law: str

    @property
    def extra_delta_x(self) -> float:
        """Δθ_0 ‖K_x‖, added to δ_x of [32] (0 for ARC)."""
        return 0.0 if self.law == "arc" else self.mismatch * float(np.linalg.norm(self.K_x))

    @property
    def extra_delta_xi(self) -> float:
        """Δθ_0 |K_ξ|, added to δ_ξ of [32] (0 for ARC)."""
        return 0.0 if self.law == "arc" else self.mismatch * abs(self.K_xi)


def m_gains(n: int, A_c: FloatArray, B_c: FloatArray, C_c: FloatArray,
            l: FloatArray) -> tuple[FloatArray, float]:
    """(K_x, K_ξ) with m = −K ẋ_ξ = K_x x_ξ + K_ξ ξ, K = [C_c, l] (A_ξ, B_ξ of [29])."""
    A0, B = linear.structure(n, A_c, B_c)
    K = np.concatenate([np.ravel(C_c), np.ravel(l)]).reshape(1, -1)
    if K.size == 0:
        return np.zeros((1, 0)), 0.0
    A_xi = A0 - B @ K
    return -K @ A_xi, float(-(K @ B).item())


def inertia_terms(spec: Spec, law: str, A_c: FloatArray, B_c: FloatArray, C_c: FloatArray,
                  l: FloatArray) -> InertiaTerms | None:
    """The numbers of theory §10 for ``spec`` (None without ``plant.inertia``)."""
    inertia = spec.plant.inertia
    if inertia is None:
        return None
    K_x, K_xi = m_gains(spec.n, A_c, B_c, C_c, l)
    return InertiaTerms(name=inertia.name, minimum=inertia.min, maximum=inertia.max,
                        nominal=inertia.nominal_value, mismatch=inertia.mismatch,
                        K_x=K_x, K_xi=K_xi, law=law)


def augment_bounds(bounds: RegressorBounds, terms: InertiaTerms | None) -> RegressorBounds:
    """δ_x' = δ_x + Δθ_0‖K_x‖, δ_ξ' = δ_ξ + Δθ_0|K_ξ| ([32] with the mismatch of θ_0)."""
    if terms is None or terms.law == "arc" or terms.mismatch == 0.0:
        return bounds
    return replace(bounds, delta_xi=bounds.delta_xi + terms.extra_delta_xi,
                   delta_x=bounds.delta_x + terms.extra_delta_x)


def lambda_V(lambda_V_x: float, k_xi: float, terms: InertiaTerms | None) -> float:
    """λ_V = min{(λ_min(Q_ξ) − k_0)/λ_max(P_ξ), 2k_ξ/θ_0,max} (Theorem 3 [38], theory §10)."""
    top = 1.0 if terms is None else terms.maximum
    return float(min(lambda_V_x, 2.0 * k_xi / top))


def m_expression(lin: linear.SlidingDesign, e: ca.SX, xc: ca.SX) -> ca.SX:
    """m = −C_c(A_c x_c + B_c e_1) − lᵀ[e_2..e_n] (the part of a_r beyond y_d^(n))."""
    n = lin.n
    m = ca.SX(0)
    if lin.n_c:
        m -= ca.mtimes(ca.DM(lin.C_c), ca.mtimes(ca.DM(lin.A_c), xc) + ca.DM(lin.B_c) * e[0])
    if n >= 2:
        m -= ca.dot(ca.DM(lin.l), e[1:n])
    return m


def _rows(lin: linear.SlidingDesign) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(F_m,e, F_m,c, F_P,e, F_P,c): −m = F_m,e e + F_m,c x_c, B_ξᵀP_ξx_ξ = F_P,e e + F_P,c x_c."""
    n, nc = lin.n, lin.n_c
    Fm_e, Fm_c = np.zeros(n), np.zeros(nc)
    FP_e, FP_c = np.zeros(n), np.zeros(nc)
    if nc:
        Fm_c += (lin.C_c @ lin.A_c).ravel()
        Fm_e[0] += float((lin.C_c @ lin.B_c).item())
    if n >= 2:
        Fm_e[1:] += lin.l
    if lin.m:
        r = lin.BtP.ravel()
        FP_c += r[:nc]
        FP_e[: n - 1] += r[nc:]
    return Fm_e, Fm_c, FP_e, FP_c


def sampled_loop(lin: linear.SlidingDesign, T: float, theta0: float,
                 m_weight: float) -> linear.SampledLoop:
    """The loop of :func:`dcarc_gen.design.linear.sampled_loop` for a true inertia θ_0:
    ẋ_n = u/θ_0 with the linear part u = −G ξ + c·m − B_ξᵀP_ξ x_ξ (c = ``m_weight``:
    θ_0,n for DCARC/DRC, θ̂_0 for ARC, whose α_a holds θ̂_0 a_r)."""
    n, nc = lin.n, lin.n_c
    Phi, Gam = linear.integrator_chain_zoh(n, T)
    Ad, Bd = linear.zoh(lin.A_c, lin.B_c, T)
    Fm_e, Fm_c, FP_e, FP_c = _rows(lin)
    F_e = (m_weight * Fm_e + FP_e) / theta0
    F_c = (m_weight * Fm_c + FP_c) / theta0
    M0 = np.zeros((n + nc, n + nc))
    M1 = np.zeros((n + nc, n + nc))
    M0[:n, :n] = Phi - Gam @ F_e.reshape(1, -1)
    M1[:n, :n] = -Gam @ lin.L_xi.reshape(1, -1) / theta0
    if nc:
        M0[:n, n:] = -Gam @ F_c.reshape(1, -1)
        M1[:n, n:] = -Gam @ lin.C_c.reshape(1, -1) / theta0
        M0[n:, 0] = Bd.ravel()
        M0[n:, n:] = Ad
    return linear.SampledLoop(T=float(T), Ad=Ad, Bd=Bd, M0=M0, M1=M1)


def corner_loops(lin: linear.SlidingDesign, T: float,
                 terms: InertiaTerms) -> list[linear.SampledLoop]:
    """The sampled loops at both ends of the θ_0 box (and, for ARC, of θ̂_0's)."""
    ends = sorted({terms.minimum, terms.maximum})
    weights = ends if terms.law == "arc" else [terms.nominal]
    return [sampled_loop(lin, T, th, c) for th in ends for c in weights]


def loop_check(lin: linear.SlidingDesign, T: float, terms: InertiaTerms,
               check_of: Callable[[linear.SampledLoop], Callable[[float, float], LoopCheck]]
               ) -> Callable[[float, float], LoopCheck]:
    """The worst :class:`LoopCheck` over :func:`corner_loops` (a grid: it can refute only)."""
    checks = [check_of(loop) for loop in corner_loops(lin, T, terms)]

    def check(g_lo: float, g_hi: float) -> LoopCheck:
        res = [c(g_lo, g_hi) for c in checks]
        bear = [r.gain_bearable for r in res]
        return LoopCheck(rho_at_min=max(r.rho_at_min for r in res),
                         rho_at_max=max(r.rho_at_max for r in res),
                         rho_worst=max(r.rho_worst for r in res),
                         # nan at one end: no gain ≥ g_lo is bearable there, so none is
                         gain_bearable=float("nan") if any(np.isnan(bear))
                         else float(min(bear)), swept=all(r.swept for r in res))

    return check


def certificate_line(terms: InertiaTerms, lam: float, lambda_V_x: float, k_xi: float) -> str:
    """What the design does with θ_0 (the certificate and the report)."""
    what = ("ARC: ψ = [−a_r; φ(x)], no mismatch term" if terms.law == "arc" else
            f"θ_0,n = {terms.nominal:g} in α_s1, mismatch Δθ_0 = {terms.mismatch:g} adds "
            f"{terms.extra_delta_x:.6g} to δ_x and {terms.extra_delta_xi:.6g} to δ_ξ [32]")
    return (f"unknown inertia {terms.name} ∈ [{terms.minimum:g}, {terms.maximum:g}] "
            f"(theory §10): " + ("held fixed in theta_hat[0] (DRC, Γ = 0)" if terms.law == "drc"
                                 else "estimated as theta_hat[0]") + f"; {what}; "
            + (f"V = ½x_ξᵀP_ξx_ξ + ½{terms.name}ξ², λ_V = min{{{lambda_V_x:.6g}, 2k_ξ/"
               f"{terms.name}_max = {2 * k_xi / terms.maximum:.6g}}} = {lam:.6g}"
               if math.isfinite(lambda_V_x) else
               f"V = ½{terms.name}ξ² (n = 1, no x_ξ), λ_V = 2k_ξ/{terms.name}_max = {lam:.6g}")
            + f"; the sampled loop's gain on ξ is divided by {terms.name}_min = "
            f"{terms.minimum:g}.")
