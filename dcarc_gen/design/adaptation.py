"""Parameter adaptation shared by every law stage (theory §0).

The box Ω_θ = {θ_min ≤ θ ≤ θ_max} [2], the adaptation rate Γ (zero for DRC,
which freezes θ̂ at its initial value), the projected update [3]–[4] in its
sampled form, and the model compensation α_a of [33].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from dcarc_gen.design.types import FloatArray

if TYPE_CHECKING:
    from dcarc_gen.spec.schema import Spec


@dataclass(frozen=True)
class Adaptation:
    """Ω_θ, θ̂(0) and Γ of a design (numpy arrays in parameter order).

    With an unknown inertia (``inertia``) the vector is ϑ = [θ_0; θ] (theory §10):
    entry 0 is θ_0, whose box keeps θ̂_0 ≥ θ_0,min > 0.
    """

    names: tuple[str, ...]
    theta_min: FloatArray
    theta_max: FloatArray
    theta0: FloatArray
    gamma: FloatArray
    inertia: bool = False

    @classmethod
    def from_spec(cls, spec: Spec, law: str) -> Adaptation:
        """The box and rates of ``spec``; ``law == "drc"`` means Γ = 0 (no adaptation)."""
        pars = list(spec.plant.parameters.values())
        box = [(p.min, p.max, p.theta0) for p in pars]
        inertia = spec.plant.inertia
        if inertia is not None:
            box.insert(0, (inertia.min, inertia.max, inertia.theta0))
        names = spec.adapted_names()
        gamma = np.zeros(len(names)) if law == "drc" else np.array(spec.gamma_vector(), float)
        lo, hi, th0 = (np.array(v, dtype=float) for v in zip(*box))
        return cls(names=tuple(names), theta_min=lo, theta_max=hi, theta0=th0, gamma=gamma,
                   inertia=inertia is not None)

    @property
    def theta_M(self) -> FloatArray:
        """θ_M = θ_max − θ_min, the largest possible |θ̃_i| [14]."""
        return self.theta_max - self.theta_min

    def update(self, theta_hat: ca.SX, tau: ca.SX, T: float) -> ca.SX:
        """θ̂[k+1] = clamp(θ̂[k] + T Γ τ[k], θ_min, θ_max): the projection [3]–[4]
        sampled (Euler step, then the Euclidean = Γ⁻¹-weighted projection onto the box
        for diagonal Γ, so θ̂ never leaves Ω_θ; theory §0)."""
        lo, hi = ca.DM(self.theta_min), ca.DM(self.theta_max)
        return ca.fmin(ca.fmax(theta_hat + T * ca.DM(self.gamma) * tau, lo), hi)


def alpha_a(yd_n: ca.SX, phi_d: ca.SX, theta_hat: ca.SX, f0_d: ca.SX) -> ca.SX:
    """Model compensation α_a = y_d^(n) − φ_dᵀθ̂ − f_0 [33] (φ_d = φ(x_d, t) for DCARC)."""
    return yd_n - ca.dot(phi_d, theta_hat) - f0_d


def saturate(u: ca.SX, limit: float | None) -> ca.SX:
    """The output limit ±u_limit (None: no limit); the adaptation still uses ξ."""
    if limit is None:
        return u
    return ca.fmin(ca.fmax(u, -limit), limit)
