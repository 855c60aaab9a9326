"""How many RK4 substeps per sample the closed-loop simulation needs (issue 15).

Within one sample u is held (zero-order hold), so each substep integrates the plant
[22] (or [42]) alone. Classical RK4 of step h on a system whose rate of change is ρ has
a relative local error of about (hρ)⁵/120: the harness takes the fewest substeps with
``h·ρ ≤`` :data:`RK4_H_RHO` (0.02: about 3·10⁻¹¹ per substep), at most the scenario's
default (10), with

    ρ = max(L, ω_max),  L = sup ‖∂ẋ/∂x‖_∞ over domain × Ω_θ × time window,

L bounding how fast the plant's own dynamics move (on the plant the simulators
integrate, the Δ family included for every amplitude, frequency and phase a random
member can take) and ω_max the largest frequency of the run's
Δ family (its time variation). L is a sound interval bound
(:mod:`dcarc_gen.design.intervals`), never a sample. Where no such bound exists (an
explicit time dependence of f or φ, a scenario's own Δ expression, an operation the
interval arithmetic does not bound) the scenario's substeps stay as they are. A
scenario that sets ``substeps`` gets exactly that number.

``tests/test_integration_substeps.py`` checks the budget against a run with 20
substeps per sample: the states differ by less than 10⁻⁶ of the domain's width.
"""

from __future__ import annotations

import math
import weakref
from typing import Any

import casadi as ca
import numpy as np

RK4_H_RHO = 0.02          # h·ρ per substep at most
FAMILY_MODES = 3          # sinusoids of a random Δ family (scenarios.N_DELTA_MODES)

_L_CACHE: dict[int, tuple[Any, float | None]] = {}  # id(design) -> (weak ref, L)


def plant_lipschitz(design: Any) -> float | None:
    """Sound sup over domain × Ω_θ × time window of the row-sum norm of ∂ẋ/∂x of the true
    plant with any member of the Δ family (None when it cannot be bounded); computed once
    per design."""
    hit = _L_CACHE.get(id(design))
    if hit is not None and hit[0]() is design:
        return hit[1]
    value = _lipschitz(design)
    try:
        _L_CACHE[id(design)] = (weakref.ref(design), value)
    except TypeError:  # not weakly referenceable: computed again next time
        pass
    return value


def _lipschitz(design: Any) -> float | None:
    """The bound of :func:`plant_lipschitz`, on the true plant the simulators integrate
    (:func:`dcarc_gen.verify.simulate.plant_function`, so that a change of the plant model
    reaches it): its Jacobian in x, with θ over Ω_θ and the Δ families' amplitudes,
    frequencies and phases over every value a random member can take."""
    from dcarc_gen.design.bounds import interval_box
    from dcarc_gen.design.intervals import IntervalProgram, Unsupported, bound_abs
    from dcarc_gen.verify import scenarios, simulate

    m = design.model
    if m.uses_time():  # an explicit t in f or φ: its rate is not bounded here
        return None
    plant = simulate.plant_function(design, None, None)
    xs = ca.SX.sym("x", plant.size1_in(1))
    w = ca.SX.sym("w")
    pd = ca.SX.sym("pd", plant.size1_in(4))
    theta = ca.SX.sym("theta", plant.size1_in(3))  # with an unknown inertia θ_0 first
    xdot = plant(m.t, xs, w, theta, pd)[0]
    jac = ca.jacobian(xdot, xs)
    names = list(m.state_names) + ([design.spec.plant.input] if m.u is not None else [])
    symbols = [(n, xs[i]) for i, n in enumerate(names)]
    symbols += [(f"theta{j}", theta[j]) for j in range(theta.numel())]
    symbols += [("t", m.t), ("w", w)] + [(f"pd{i}", pd[i]) for i in range(pd.numel())]
    box = dict(interval_box(m, design.spec, u=m.u is not None))
    for j in range(theta.numel()):  # Ω_θ of the design (the inertia's range included)
        box[f"theta{j}"] = (float(design.theta_min[j]), float(design.theta_max[j]))
    k = scenarios.N_DELTA_MODES
    for i in range(pd.numel()):
        kind = (i % (3 * k)) // k  # amplitude, frequency, phase of a family
        box[f"pd{i}"] = ((-1.0, 1.0), scenarios.DELTA_OMEGA, (0.0, 2 * math.pi))[kind]
    worst = 0.0
    for i in range(jac.size1()):
        row = 0.0
        for j in range(jac.size2()):
            entry = jac[i, j]
            if entry.is_zero():
                continue
            try:
                row += bound_abs(IntervalProgram(entry, symbols), box)
            except (Unsupported, ValueError):
                return None  # e.g. the input w in the Jacobian: no interval for it
        worst = max(worst, row)
    return worst if math.isfinite(worst) else None


def family_omega(delta_modes: np.ndarray) -> float:
    """The largest |ω_i| of the run's Δ (and Δ_u) families with a non-zero amplitude."""
    modes = np.asarray(delta_modes, dtype=float).reshape(-1, 3 * FAMILY_MODES)
    out = 0.0
    for fam in modes:
        a, w = fam[:FAMILY_MODES], fam[FAMILY_MODES:2 * FAMILY_MODES]
        if np.any(a != 0):
            out = max(out, float(np.max(np.abs(w[a != 0]))))
    return out


def auto_substeps(design: Any, delta_modes: np.ndarray, has_user_delta: bool,
                  most: int) -> int:
    """The fewest RK4 substeps per sample with h·ρ ≤ :data:`RK4_H_RHO`, at most ``most``.

    Parameters
    ----------
    design : Design
    delta_modes : ndarray
        The run's Δ families (amplitudes, frequencies, phases).
    has_user_delta : bool
        The scenario gives its own Δ expression (not bounded here: ``most``).
    most : int
        The scenario's default substeps (the answer when ρ cannot be bounded).
    """
    if has_user_delta:
        return most
    lip = plant_lipschitz(design)
    if lip is None:
        return most
    rho = max(lip, family_omega(delta_modes))
    need = max(1, math.ceil(design.sample_time * rho / RK4_H_RHO))
    return min(need, most)
