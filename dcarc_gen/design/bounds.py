"""Regressor-error bound δ_φ of [10]/[23] and its transformed form [32].

``auto``: by the mean-value theorem, for x and x_d in the (convex) domain box
and θ in Ω_θ, |φ(x)ᵀθ − φ(x_d)ᵀθ| ≤ Σ_i sup|∂(φᵀθ)/∂x_i| · |e_i|, so
δ_φ,i = sup over box × Ω_θ (× time window) of |∂(φᵀθ)/∂x_i|, enclosed from
above by interval branch-and-bound (:mod:`dcarc_gen.design.proofs`). With
desired compensation of the known term, ∂f_0/∂x_i is added.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import casadi as ca

from dcarc_gen.design.intervals import Box, NotLipschitz, Unsupported
from dcarc_gen.design.model import SymbolicModel
from dcarc_gen.design.proofs import SupBound, sup_abs
from dcarc_gen.spec.envelope import axis_names

if TYPE_CHECKING:
    from dcarc_gen.spec.schema import Spec


@dataclass
class AutoBound:
    """δ_φ,i with the numbers behind it."""

    state: str
    upper: float      # the bound used (sound)
    sampled: float    # best value found at sample points (≤ true sup)
    boxes: int


def interval_box(model: SymbolicModel, spec: Spec, theta: bool = True,
                 u: bool = False) -> Box:
    """The box the interval bounds range over: states (and u) in the domain, θ in Ω_θ
    (when ``theta``), t in the time window (symbol name -> (low, high))."""
    # every domain entry is a validated [low, high] pair
    box: Box = {name: cast("tuple[float, float]", tuple(spec.domain[name]))
                for name in model.state_names}
    if u:
        box[spec.plant.input] = cast("tuple[float, float]", tuple(spec.domain[spec.plant.input]))
    if theta:
        box.update({name: (par.min, par.max) for name, par in spec.plant.parameters.items()})
    box["t"] = spec.time_window()
    if model.envelope is not None:  # the reference derivatives range over the envelope
        box.update(dict(zip(axis_names(len(model.envelope)), model.envelope)))
    return box


def gradient_sup(g: ca.SX, wrt: ca.SX, wrt_name: str, model: SymbolicModel, box: Box,
                 what: str, field: str, symbol: str = "φᵀθ") -> SupBound | None:
    """Sound sup over ``box`` of |∂g/∂wrt| (None when the derivative is identically 0).

    ``what`` names g in messages (``symbol`` is its formula), ``field`` the spec field
    that can replace the bound.

    Raises
    ------
    ValueError
        When ``g`` jumps in ``wrt`` (a ``sign`` of it: the derivative is an impulse),
        cannot be bounded, or is unbounded over the box.
    """
    from dcarc_gen.design.intervals import IntervalProgram

    symbols = model.named_symbols()
    grad = ca.densify(ca.jacobian(g, wrt))
    if grad.is_zero():
        return None
    try:
        if wrt_name in IntervalProgram(g, symbols).jumps:
            raise NotLipschitz(wrt_name)
        res: SupBound = sup_abs(grad, symbols, box)
    except NotLipschitz:
        raise ValueError(f"{what} is not Lipschitz in {wrt_name} (it has a sign() of "
                         f"{wrt_name}: its derivative is an impulse); DCARC needs a bound "
                         "δ_φ of [23]: use a smooth model (e.g. tanh(v/v_s) for sign(v)) or "
                         f"give {field} explicitly") from None
    except Unsupported as exc:
        raise ValueError(f"cannot bound ∂({symbol})/∂{wrt_name} automatically ({exc}); give "
                         f"{field} explicitly") from None
    if res.upper != res.upper or res.upper == float("inf"):
        raise ValueError(f"∂({symbol})/∂{wrt_name} is unbounded over the domain (division by "
                         "zero or a log/sqrt of a non-positive value?); shrink the "
                         f"domain or give {field} explicitly")
    return res


def auto_delta_phi(model: SymbolicModel, spec: Spec, include_f0: bool) -> list[AutoBound]:
    """Sound constant bounds δ_φ,i for each state (see module docstring).

    Raises
    ------
    ValueError
        When the regressor is not Lipschitz in some state (e.g. ``sign``),
        with the state named, or when a function cannot be bounded.
    """
    g_total = ca.dot(model.theta, model.phi)
    if include_f0:
        g_total = g_total + model.f0
    box = interval_box(model, spec)
    out: list[AutoBound] = []
    for i, name in enumerate(model.state_names):
        res = gradient_sup(g_total, model.x[i], name, model, box, "the regressor",
                           "delta_phi")
        if res is None:
            out.append(AutoBound(name, 0.0, 0.0, 0))
        else:
            out.append(AutoBound(name, res.upper, res.lower, res.boxes))
    return out


def transformed(delta_phi: Sequence[ca.SX | float],
                K_norm: float) -> tuple[ca.SX | float, ca.SX | float]:
    """δ_ξ and δ_x of [32] from δ_φ (works on numbers or CasADi SX).

    δ_ξ = δ_φ,n,  δ_x = ‖δ_φ,1:n−1‖ + δ_φ,n ‖[C_c, L_{ξ,n−1}ᵀ]‖.
    """
    import casadi as ca

    head = delta_phi[:-1]
    norm_head = ca.sqrt(sum((d * d for d in head), ca.SX(0))) if head else 0.0
    delta_xi = delta_phi[-1]
    delta_x = norm_head + delta_phi[-1] * K_norm
    return delta_xi, delta_x
