"""Parameter adaptation shared by every law stage (theory §0).

The box Ω_θ = {θ_min ≤ θ ≤ θ_max} [2], the adaptation rate Γ (zero for DRC,
which freezes θ̂ at its initial value), the projected update [3]–[4] in its
sampled form, and the model compensation α_a of [33].
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Adaptation:
    """Ω_θ, θ̂(0) and Γ of a design (numpy arrays in parameter order)."""

    names: tuple[str, ...]
    theta_min: np.ndarray
    theta_max: np.ndarray
    theta0: np.ndarray
    gamma: np.ndarray

    @classmethod
    def from_spec(cls, spec, law: str) -> "Adaptation":
        """The box and rates of ``spec``; ``law == "drc"`` means Γ = 0 (no adaptation)."""
        pars = spec.plant.parameters
        gamma = np.zeros(len(pars)) if law == "drc" else np.array(spec.gamma_vector(), float)
        return cls(names=tuple(pars), theta_min=np.array([p.min for p in pars.values()]),
                   theta_max=np.array([p.max for p in pars.values()]),
                   theta0=np.array([p.theta0 for p in pars.values()]), gamma=gamma)

    @property
    def theta_M(self) -> np.ndarray:
        """θ_M = θ_max − θ_min, the largest possible |θ̃_i| [14]."""
        return self.theta_max - self.theta_min

    def update(self, theta_hat, tau, T: float):
        """θ̂[k+1] = clamp(θ̂[k] + T Γ τ[k], θ_min, θ_max): the projection [3]–[4]
        sampled (Euler step, then the Euclidean = Γ⁻¹-weighted projection onto the box
        for diagonal Γ, so θ̂ never leaves Ω_θ; theory §0)."""
        lo, hi = ca.DM(self.theta_min), ca.DM(self.theta_max)
        return ca.fmin(ca.fmax(theta_hat + T * ca.DM(self.gamma) * tau, lo), hi)


def alpha_a(yd_n, phi_d, theta_hat, f0_d):
    """Model compensation α_a = y_d^(n) − φ_dᵀθ̂ − f_0 [33] (φ_d = φ(x_d, t) for DCARC)."""
    return yd_n - ca.dot(phi_d, theta_hat) - f0_d


def saturate(u, limit):
    """The output limit ±u_limit (None: no limit); the adaptation still uses ξ."""
    if limit is None:
        return u
    return ca.fmin(ca.fmax(u, -limit), limit)
