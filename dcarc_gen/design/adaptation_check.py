"""The adaptation loop sampled at T (issue: a huge Γ is certified without a word).

θ̂ moves by T Γ τ per sample [3]–[4]; with τ = φ ξ, the loop of ξ and θ̃ at a
frozen regressor φ is ξ' = −k ξ − φᵀθ̃, θ̃' = Γ φ ξ, whose eigenvalues have
modulus up to max(k, ω_a) with ω_a² = φᵀ Γ φ (theory §6). Sampled at T, the
adaptation is as fast as a feedback gain ω_a: its ω_a·T is checked against
the same limits as (total gain)·T. ω_a is bounded from above over the time
window (φ = φ_d(t) for DCARC, over the domain as well for ARC's φ(x)) by
interval branch and bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from dcarc_gen.design import proofs
from dcarc_gen.design.bounds import interval_box
from dcarc_gen.design.intervals import IntervalProgram
from dcarc_gen.spec.schema import source_map

if TYPE_CHECKING:
    from dcarc_gen.design.adaptation import Adaptation
    from dcarc_gen.design.model import SymbolicModel
    from dcarc_gen.spec.schema import Spec


@dataclass(frozen=True)
class AdaptationRate:
    """ω_a (proved upper bound over the window) and ω_a·T, with the parameter whose
    Γ_i φ_i² contributes most where ω_a is largest."""

    omega: float
    omega_T: float
    dominant: str | None


def adaptation_rate(spec: Spec, model: SymbolicModel, adapt: Adaptation,
                    law: str) -> AdaptationRate:
    """ω_a = max √(φᵀΓφ) over the time window (and the domain for ARC) and ω_a·T."""
    T = spec.controller.sample_time
    if not np.any(adapt.gamma > 0):
        return AdaptationRate(0.0, 0.0, None)
    n = model.n
    yd = ca.vertcat(*model.yd)
    phi = model.phi if law == "arc" else ca.substitute(model.phi, model.x, yd[:n])
    if adapt.inertia:   # ψ = [−y_d^(n); φ] (ARC's −a_r taken at e = 0); θ_0 ξ̇ = … − ψᵀϑ̃
        phi = ca.vertcat(-yd[n], phi) / ca.sqrt(float(adapt.theta_min[0]))
    moving = adapt.theta_M > 0    # a point box (a known inertia) does not adapt
    parts = [float(g) * phi[i] ** 2 for i, g in enumerate(adapt.gamma * moving)]
    w2 = sum(parts[1:], parts[0])
    symbols = model.named_symbols(theta=False)
    box = interval_box(model, spec, theta=False)
    m = proofs.maximum(w2, symbols, box, rtol=0.05, max_boxes=64)
    omega = math.sqrt(max(m.upper, 0.0))
    # each parameter's Γ_i φ_i² where ω_a is largest
    shares = IntervalProgram(ca.vertcat(*parts), symbols).value_at(m.at)
    dominant = adapt.names[int(np.nanargmax(shares))]
    return AdaptationRate(omega, omega * T, dominant)


def check_adaptation_rate(spec: Spec, rate: AdaptationRate) -> str | None:
    """Warn (returned text) or refuse (SpecError at ``controller.gamma``) when ω_a·T
    exceeds the gain·T limits; with ``limits.enforce: false`` a refusal is a warning."""
    c = spec.controller
    if rate.omega_T <= c.limits.warn_gain_T:
        return None
    text = (f"the adaptation is as fast as a gain ω_a = √(φ_dᵀΓφ_d) up to {rate.omega:.4g} "
            f"1/s: ω_a·T = {rate.omega_T:.3g}")
    if rate.omega_T <= c.limits.max_gain_T:
        return (f"{text} exceeds {c.limits.warn_gain_T:g}: θ̂ may jump between the box corners "
                f"in the sampled loop; lower gamma (mostly {rate.dominant})")
    if not c.limits.enforce:
        return f"NOT BEARABLE (limits.enforce is false): {text} > {c.limits.max_gain_T:g}"
    raise source_map(spec).error(("controller", "gamma"), f"{text} > {c.limits.max_gain_T:g}: "
                                 f"sampled at T = {c.sample_time:g} s the adaptation loop "
                                 f"diverges or bangs between the box corners; scale gamma "
                                 f"(mostly {rate.dominant}) down by about "
                                 f"{(rate.omega_T / c.limits.warn_gain_T) ** 2:.3g}, or run "
                                 "`dcarc-gen tune`")
