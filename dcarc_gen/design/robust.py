"""The robust terms: quadratic [16]/[36] and tanh [15] forms, shared by both designs."""

from __future__ import annotations

import casadi as ca

from dcarc_gen.design.types import FloatArray

KAPPA = 0.2785  # tanh form [15]: 0 ≤ |η| − η tanh(η/ν) ≤ 0.2785 ν


def robust_term(h: ca.SX, s: ca.SX, eps: float, form: str) -> tuple[ca.SX, ca.SX]:
    """(value, slope) of the robust term for the bound h, the error s and accuracy ε.

    quadratic: −h² s/(4ε), slope h²/(4ε); tanh: −h tanh(κ h s/ε), slope κh²/ε.
    Both satisfy s·term ≤ 0 and s(term + |·|≤h) ≤ ε. The constants 1/(4ε) and κ/ε are
    computed here, once: the law multiplies by them (a division on every sample costs 14
    cycles on a Cortex-M4's FPU, one for a multiplication, and the same contrast on x86).
    """
    if form == "quadratic":
        inv = 1.0 / (4.0 * eps)
        return -h ** 2 * s * inv, h ** 2 * inv
    if form == "tanh":
        gain = KAPPA / eps
        return -h * ca.tanh(gain * h * s), gain * h ** 2
    raise ValueError(f"unknown robust term form {form!r}")


def regressor_bound(theta_M: FloatArray, phi: ca.SX, eta: float = 0.0) -> ca.SX:
    """Σ_i θ_M,i √(φ_i² + η²) ≥ |φᵀθ̃| for every θ̃ with |θ̃_i| ≤ θ_M,i.

    A valid h term of [14] (and of h_u in [52]) that is never larger than the
    paper's ‖θ_M‖‖φ‖ (Cauchy–Schwarz), and often much smaller; with η > 0 it is
    smooth, as backstepping needs (theory §4).
    """
    terms = [float(w) * ca.sqrt(phi[i] ** 2 + eta ** 2) for i, w in enumerate(theta_M)]
    return sum(terms[1:], terms[0])
