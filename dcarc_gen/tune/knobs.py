"""The knobs ``tune`` searches, their bounded box, and the candidate spec of a point.

Which knobs are searched (docs/tuning.md):

* poles (magnitude ω and spread r: −ω, −ωr, −ωr², …), k_ξ and ε: always, unless the
  spec's ``tune: {fixed: [...]}`` names them (the spec's values are the user's start);
* the scale of Q_ξ: when ``Q_xi: auto`` (the design's q·I of [30] times 10^s), or an
  explicit Q_ξ that ``tune.free`` names (the given matrix times 10^s);
* ε_u and g_u of the backstepping step [51], [55]: with input dynamics, when the spec
  does not give them or ``tune.free`` names them. k_su stays as given: ``auto`` is the
  gain of [55] (by construction; g_u is its knob), a constant is the user's unless
  ``tune.free`` names ``k_su``: then the candidates use ``auto``;
* Γ: only when ``tune.free`` names ``gamma`` (it does not enter the guarantee).
  Γ_i = γ/φ̄_i² with φ̄_i the largest |φ_i| over the domain (÷ √θ_0,min with an
  unknown inertia, whose regressor is y_d^(n)), so that every parameter adapts alike
  and ω_a² = φᵀΓφ ≤ p γ; γ is searched up to ω_a·T ≤ :data:`ADAPT_T`.

An unknown inertia's box (``plant.inertia``) is part of the plant and never changes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dcarc_gen.design import sampled_check
from dcarc_gen.design.fixed_part import FixedPart
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.spec.schema import Spec, source_map

POLE_T_LIMIT = 0.1     # the fastest pole (and k_ξ, g_u) at most this / T
ADAPT_T = 0.1          # the fastest searched adaptation: ω_a·T at most this
GAMMA_DECADES = 6.0    # γ is searched over this many decades below that
Q_DECADES = 1.5        # Q_ξ scale: 10^±this around the automatic (or given) Q_ξ


@dataclass(frozen=True)
class Axis:
    """One searched coordinate: its name and log10 (or plain) bounds."""

    name: str
    lo: float
    hi: float


@dataclass(frozen=True)
class Space:
    """The searched knobs of a spec and the fixed numbers a candidate is built from."""

    axes: tuple[Axis, ...]
    m: int                          # dimension of x_ξ (n − 1 + n_c): number of poles
    gamma_weights: tuple[float, ...] = ()   # 1/φ̄_i² (0: the parameter keeps its Γ_i)
    auto_k_su: bool = False                 # a constant k_su replaced by auto ([55])
    kept: tuple[str, ...] = field(default_factory=tuple)   # knobs kept as the spec gives

    @property
    def names(self) -> list[str]:
        return [a.name for a in self.axes]

    def bounds(self) -> list[tuple[float, float]]:
        return [(a.lo, a.hi) for a in self.axes]

    def values(self, x) -> dict[str, float]:
        """The point's knob values (10^ of the log axes; the spread r as it is)."""
        out = {}
        for a, v in zip(self.axes, x):
            out[a.name] = float(v) if a.name == "spread" else float(10.0 ** v)
        return out


def n_xi(spec: Spec) -> int:
    """m = n − 1 + n_c: the poles of G_ξ [26]."""
    comp = spec.controller.compensator
    if comp == "none":
        nc = 0
    elif comp == "integral":
        nc = 1
    else:
        nc = 1 if comp.type == "integral" else len(np.atleast_2d(np.array(comp.A_c, float)))
    return spec.n - 1 + nc


def free_knobs(spec: Spec) -> set[str]:
    """The knobs searched for ``spec`` (see the module docstring)."""
    c = spec.controller
    sec = spec.tune
    free = set(sec.free) if sec is not None else set()
    fixed = set(sec.fixed) if sec is not None else set()
    out = {"poles", "k_xi", "epsilon"}
    if c.Q_xi == "auto":
        out.add("Q_xi")
    if spec.has_input_dynamics:
        b = c.backstepping
        if b.epsilon_u is None:
            out.add("epsilon_u")
        if b.g_u is None:
            out.add("g_u")
    out |= free
    if not spec.has_input_dynamics:
        out -= {"epsilon_u", "g_u", "k_su"}
    elif c.backstepping.k_su == "auto":
        out.discard("k_su")
    if c.law == "drc":
        out.discard("gamma")
    if n_xi(spec) == 0:
        out -= {"poles", "Q_xi"}
    return out - fixed


def regressor_scales(spec: Spec, fixed: FixedPart) -> np.ndarray:
    """φ̄_i: the largest |φ_i| over the domain for each estimated parameter (the inertia's
    regressor y_d^(n) by its proved peak), ÷ √θ_0,min with an unknown inertia."""
    model = fixed.model
    grid = DesignOptions.coarse().grid_xi
    scales = [sampled_check.max_over_domain(model.phi[i], model, spec, grid)
              for i in range(model.phi.numel())]
    inertia = spec.plant.inertia
    if inertia is not None:
        peak = float(fixed.peaks[spec.n]) if fixed.peaks.size > spec.n else 0.0
        scales = [peak] + scales
        scales = [s / math.sqrt(inertia.min) for s in scales]
    return np.array(scales, float)


def space(spec: Spec, fixed: FixedPart) -> Space:
    """The search box of ``spec``: log10 for ω, k_ξ, ε, the Q_ξ scale, γ, ε_u and g_u."""
    T = spec.controller.sample_time
    fast = math.log10(POLE_T_LIMIT / T)
    free = free_knobs(spec)
    m = n_xi(spec)
    axes = []
    if "poles" in free:
        axes.append(Axis("omega", math.log10(0.5), fast))     # |p|·T ≤ 0.1
        if m > 1:
            axes.append(Axis("spread", 1.1, 2.5))
    if "k_xi" in free:
        axes.append(Axis("k_xi", math.log10(0.5), fast))
    if "epsilon" in free:
        axes.append(Axis("epsilon", -9.0, 2.0))
    if "Q_xi" in free:
        axes.append(Axis("q_scale", -Q_DECADES, Q_DECADES))
    weights: tuple[float, ...] = ()
    if "gamma" in free:
        phi = regressor_scales(spec, fixed)
        active = phi > 0
        if active.any():
            weights = tuple(float(1.0 / s ** 2) if s > 0 else 0.0 for s in phi)
            hi = math.log10((ADAPT_T / T) ** 2 / int(active.sum()))
            axes.append(Axis("gamma", hi - GAMMA_DECADES, hi))
    if "epsilon_u" in free:
        axes.append(Axis("epsilon_u", -9.0, 2.0))
    if "g_u" in free:
        axes.append(Axis("g_u", math.log10(0.5), fast))
    if not axes:
        raise source_map(spec).error(("tune",), "every knob is fixed: nothing to tune")
    kept = tuple(k for k in ("poles", "k_xi", "epsilon", "Q_xi", "gamma", "epsilon_u", "g_u")
                 if k not in free and _applies(spec, k))
    if spec.has_input_dynamics and spec.controller.backstepping.k_su != "auto" and \
            "k_su" not in free:
        kept += ("k_su",)
    return Space(tuple(axes), m, weights, kept=kept, auto_k_su="k_su" in free)


def _applies(spec: Spec, knob: str) -> bool:
    if knob in ("epsilon_u", "g_u"):
        return spec.has_input_dynamics
    if knob in ("poles", "Q_xi"):
        return n_xi(spec) > 0
    if knob == "gamma":
        return spec.controller.law != "drc"
    return True


def gamma_vector(spec: Spec, sp: Space, gamma: float) -> dict[str, float]:
    """Γ_i = γ/φ̄_i² by parameter name (a parameter with φ̄_i = 0 keeps its Γ_i)."""
    given = spec.gamma_vector()
    names = spec.adapted_names()
    return {q: float(gamma * w) if w > 0 else float(g)
            for q, w, g in zip(names, sp.gamma_weights, given)}


def _scaled_q(q, s: float):
    """An explicit Q_ξ (number, diagonal or matrix) times s."""
    if isinstance(q, (int, float)):
        return float(q) * s
    return (np.array(q, float) * s).tolist()


def candidate(spec: Spec, sp: Space, x, enforce: bool = False) -> tuple[Spec, float]:
    """The spec of point ``x`` and the factor on the automatic Q_ξ (``DesignOptions.q_scale``).

    ``enforce=False`` lets the sampled-loop refusal become a margin instead of an error.
    """
    v = sp.values(x)
    c = spec.controller
    upd: dict = {}
    if "omega" in v:
        w, r = v["omega"], v.get("spread", 1.0)
        upd["poles"] = [float(-w * r ** i) for i in range(sp.m)]
        upd["l"] = None
        if not isinstance(c.compensator, str) and c.compensator.type == "integral":
            upd["compensator"] = c.compensator.model_copy(update={"k_I": None})
    if "k_xi" in v:
        upd["k_xi"] = v["k_xi"]
    if "epsilon" in v:
        upd["epsilon"] = v["epsilon"]
    q_scale = 1.0
    if "q_scale" in v:
        if c.Q_xi == "auto":
            q_scale = v["q_scale"]
        else:
            upd["Q_xi"] = _scaled_q(c.Q_xi, v["q_scale"])
    if "gamma" in v:
        upd["gamma"] = gamma_vector(spec, sp, v["gamma"])
    bs: dict = {k: v[k] for k in ("epsilon_u", "g_u") if k in v}
    if sp.auto_k_su:
        bs["k_su"] = "auto"
    if bs:
        upd["backstepping"] = c.backstepping.model_copy(update=bs)
    if not enforce:
        upd["limits"] = c.limits.model_copy(update={"enforce": False})
    new = spec.model_copy(update={"controller": c.model_copy(update=upd)})
    new._source_map = source_map(spec)
    return new, q_scale
