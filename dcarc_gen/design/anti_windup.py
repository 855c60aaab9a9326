"""Anti-wind-up: a box on the compensator state x_c, and the command it bounds (theory §7).

The compensator [24] integrates e_1 (A_c may be singular, as for the integral
compensator), so with the axis jammed x_c grows without bound and the command
on release with it. The theorem says more: while the state stays in the
operating domain, V = ½ξ² + ½x_ξᵀP_ξx_ξ ≤ max(V(0), ε/λ_V) [38], and
½x_ξᵀP_ξx_ξ ≤ V gives |x_c,i| ≤ √(2V (P_ξ⁻¹)_ii). With x_c(0) of [27] (ξ(0) = 0)
and |e_i(0)| up to the width of the domain of x_i, V(0) is at most the largest
value of a quadratic form over a box (at a vertex). The automatic box is that
bound times :data:`XC_LIMIT_MARGIN`, so the clamp never acts on a trajectory
the theorem covers, and it bounds x_c, ξ and the command when the plant leaves it.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from dcarc_gen.design.types import FloatArray
from dcarc_gen.spec.schema import source_map

if TYPE_CHECKING:
    from dcarc_gen.design.linear import SlidingDesign
    from dcarc_gen.spec.schema import Spec

XC_LIMIT_MARGIN = 2.0     # the automatic x_c box is this × the bound the theorem gives
MAX_VERTICES_DIM = 12     # up to this n the box's vertices are enumerated


def _error_widths(spec: Spec) -> FloatArray:
    states = list(spec.plant.states or [])
    return np.array([spec.domain[s][1] - spec.domain[s][0] for s in states[: spec.n]], float)


def _initial_map(lin: SlidingDesign, n: int) -> FloatArray:
    """x_ξ(0) = M e(0): x_c(0) of [27], then e_1 … e_{n−1}."""
    Ccn = lin.C_c.ravel()
    rows = [np.outer(-Ccn / float(Ccn @ Ccn), lin.L_xi)]
    if n > 1:
        rows.append(np.eye(n)[: n - 1])
    return np.vstack(rows)


def max_quadratic_on_box(Q: FloatArray, w: FloatArray) -> float:
    """max of eᵀQe over |e_i| ≤ w_i for positive semidefinite Q (at a vertex)."""
    if len(w) <= MAX_VERTICES_DIM:
        return max(float(v @ Q @ v) for v in
                   (np.array(s) * w for s in itertools.product((-1.0, 1.0), repeat=len(w))))
    return float(np.abs(Q).dot(w).dot(w))


def xc_box(spec: Spec, lin: SlidingDesign, lambda_V: float) -> FloatArray | None:
    """The x_c box of ``controller.xc_limit`` (None: no clamp).

    ``auto`` is the bound of the module docstring (none with input dynamics, whose
    V_su also holds z_u); a list is taken as given.
    """
    c = spec.controller
    nc = lin.n_c
    if nc == 0 or c.xc_limit == "none":
        return None
    if isinstance(c.xc_limit, list):
        if len(c.xc_limit) != nc:
            raise source_map(spec).error(("controller", "xc_limit"), f"needs {nc} number(s), "
                                         f"one per compensator state, got {len(c.xc_limit)}")
        return np.array(c.xc_limit, dtype=float)
    if spec.has_input_dynamics:
        return None
    M = _initial_map(lin, spec.n)
    V0 = 0.5 * max_quadratic_on_box(M.T @ lin.P_xi @ M, _error_widths(spec))
    V = max(V0, c.epsilon / lambda_V)
    Pinv_diag = np.diag(np.linalg.inv(lin.P_xi))[:nc]
    box: FloatArray = XC_LIMIT_MARGIN * np.sqrt(2.0 * V * Pinv_diag)
    return box


def xi_bound(spec: Spec, lin: SlidingDesign, box: FloatArray) -> float:
    """|ξ| ≤ Σ|L_ξ,i| w_i + Σ|C_c,i| c_i while the state is in the domain and x_c in its box."""
    w = _error_widths(spec)
    return float(np.abs(lin.L_xi) @ w + np.abs(lin.C_c.ravel()) @ box)


def clamp(xc_next: ca.SX, box: FloatArray | None) -> ca.SX:
    """x_c[k+1] clamped to ±box (unchanged without a box)."""
    if box is None or xc_next.numel() == 0:
        return xc_next
    b = ca.DM(box)
    return ca.fmin(ca.fmax(xc_next, -b), b)


def command_bound(spec: Spec, control: ca.Function, reference: ca.Function | None,
                  theta_min: FloatArray, theta_max: FloatArray, box: FloatArray,
                  param_names: list[str],
                  envelope: tuple[list[tuple[str, ca.SX]], dict[str, tuple[float, float]]]
                  = ([], {}), max_boxes: int = 300) -> float:
    """A proved bound of |u| over x in the domain, x_c in its box, θ̂ in Ω_θ and t in the
    window (and y_d .. y_d^(n) in the envelope, without a reference function): the
    largest command even with the axis jammed anywhere in the domain (branch and bound
    with at most ``max_boxes`` boxes: fewer give a looser, still proved, bound)."""
    from dcarc_gen.design import proofs

    t, x, xc, th = (control.sx_in(i) for i in range(4))
    yd = reference(t) if reference is not None else ca.vertcat(*[y for _, y in envelope[0]])
    u = control.call([t, x, xc, th, yd])[control.name_out().index("u")]
    states = list(spec.plant.states or [])[: spec.n]
    symbols = [("t", t)] + [(s, x[i]) for i, s in enumerate(states)] + \
        [(f"xc{j}", xc[j]) for j in range(xc.numel())] + \
        [(f"theta_hat.{q}", th[j]) for j, q in enumerate(param_names)]
    bx: dict[str, tuple[float, float]] = {
        "t": spec.time_window(),
        **{s: (float(spec.domain[s][0]), float(spec.domain[s][1])) for s in states},
          **{f"xc{j}": (-float(b), float(b)) for j, b in enumerate(box)},
          **{f"theta_hat.{q}": (float(lo), float(hi))
             for q, lo, hi in zip(param_names, theta_min, theta_max)}, **envelope[1]}
    symbols += envelope[0]
    m = proofs.maximum(ca.fabs(u), symbols, bx, rtol=0.1, max_boxes=max_boxes)
    return m.upper if math.isfinite(m.upper) else math.inf
