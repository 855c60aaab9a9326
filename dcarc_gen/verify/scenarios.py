"""Scenario resolution: every random choice of a scenario made, checked against the spec.

The scenario schema lives in :mod:`dcarc_gen.spec.scenario`; here a
:class:`~dcarc_gen.spec.scenario.Scenario` meets a design: the true θ, the
member of the Δ family (Δ = δ(x,t)·Σ a_i sin(ω_i t + φ_i), Σ|a_i| ≤ 1), the
initial state and the noise are fixed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dcarc_gen.spec.scenario import MAX_SIM_STEPS, SUBSTEPS_DEFAULT, Scenario
from dcarc_gen.verify.trajectory import envelope_violations, scenario_error

N_DELTA_MODES = 3  # sinusoids in the random Δ family
MODE_PARAMETERS = 3  # each mode is (a_i, ω_i, φ_i)
DELTA_AMPLITUDE = (0.5, 1.0)   # Σ|a_i| of a random member: up to the bound δ
DELTA_OMEGA = (0.5, 20.0)      # rad/s range of its frequencies


@dataclass
class ResolvedScenario:
    """A scenario with every random choice made: what the simulators consume."""

    name: str
    theta: np.ndarray
    delta_expr: object          # ExprText or None
    delta_modes: np.ndarray     # a (3), ω (3), φ (3)
    x0: np.ndarray
    duration: float
    noise_sigma: np.ndarray
    seed: int
    substeps: int
    transient: float
    notes: list = field(default_factory=list)

    @property
    def noisy(self) -> bool:
        return bool(np.any(self.noise_sigma > 0))


def resolve(sc: Scenario, design, index: int = 0) -> ResolvedScenario:
    """Make the random choices of a scenario (seeded) and fill in defaults."""
    spec = design.spec
    rng = np.random.default_rng([sc.seed, index])
    names = design.param_names
    lo, hi = design.theta_min, design.theta_max
    if sc.theta == "random":
        theta = rng.uniform(lo, hi)
    elif sc.theta == "initial":
        theta = design.theta0.copy()
    else:
        unknown = [k for k in sc.theta if k not in names]
        if unknown:
            raise scenario_error(design, sc, ("theta", unknown[0]),
                                 f"not a parameter (parameters: {', '.join(names)})")
        missing = [k for k in names if k not in sc.theta]
        if missing:
            raise scenario_error(design, sc, ("theta",),
                                 f"no true value for {', '.join(missing)}")
        theta = np.array([float(sc.theta[k]) for k in names])
    def family(kind):
        if kind != "random":
            return np.zeros(MODE_PARAMETERS * N_DELTA_MODES), kind
        a = rng.uniform(-1, 1, N_DELTA_MODES)
        a *= rng.uniform(*DELTA_AMPLITUDE) / max(np.sum(np.abs(a)), 1e-12)
        omega = rng.uniform(*DELTA_OMEGA, N_DELTA_MODES)
        phase = rng.uniform(0, 2 * np.pi, N_DELTA_MODES)
        return np.concatenate([a, omega, phase]), None

    modes, delta_expr = family(sc.delta)
    modes_u, delta_u_expr = family(sc.delta_u)
    modes = np.concatenate([modes, modes_u])
    bs = design.backstepping is not None
    if bs:
        delta_expr = (delta_expr, delta_u_expr)
    n = design.nx
    yd0 = np.array(design.functions["reference"](0.0), dtype=float).ravel()
    if sc.x0 is not None:
        if len(sc.x0) != n:
            raise scenario_error(design, sc, ("x0",), f"expected {n} values, got "
                                 f"{len(sc.x0)}")
        x0 = np.array(sc.x0, dtype=float)
    else:
        x0 = yd0[:design.n].copy()
        x0[0] += sc.initial_error
        if bs:  # start the input at its desired value u_d = α (ξ = 0, z_u = 0)
            alpha = design.functions["alpha"]
            xc0 = design.xc0(np.concatenate([x0, [0.0]]), yd0)
            x0 = np.concatenate([x0, [float(alpha(0.0, x0, xc0, design.theta0,
                                                  yd0[:design.n + 1]))]])
    sigma = np.zeros(n)
    for k, v in (sc.noise or {}).items():
        names = list(design.model.state_names) + ([design.spec.plant.input] if bs else [])
        if k not in names:
            raise scenario_error(design, sc, ("noise", k), "not a measured state "
                                 f"(states: {', '.join(names)})")
        if not (math.isfinite(v) and v >= 0):
            raise scenario_error(design, sc, ("noise", k),
                                 "σ must be a finite number ≥ 0")
        sigma[names.index(k)] = v
    steps = int(round(sc.duration / design.sample_time))
    if steps < 1:
        raise scenario_error(design, sc, ("duration",), f"{sc.duration:g} s is shorter "
                             f"than one sample (T = {design.sample_time:g} s)")
    substeps = sc.substeps or SUBSTEPS_DEFAULT
    if steps * substeps > MAX_SIM_STEPS * 10 or steps > MAX_SIM_STEPS:
        raise scenario_error(design, sc, ("duration",), f"{steps} samples × {substeps} "
                             "substeps is more than this tool simulates "
                             f"({MAX_SIM_STEPS} samples)")
    transient = sc.transient if sc.transient is not None else sc.duration / 5
    if sc.substeps is None:  # the fewest the integration budget allows
        from dcarc_gen.verify.integration import auto_substeps

        exprs = delta_expr if isinstance(delta_expr, tuple) else (delta_expr,)
        user_delta = any(e is not None and not isinstance(e, (int, float)) for e in exprs)
        substeps = auto_substeps(design, modes, user_delta, SUBSTEPS_DEFAULT)
    del spec
    return ResolvedScenario(name=sc.name if index == 0 else f"{sc.name}-{index}", theta=theta,
                            delta_expr=delta_expr, delta_modes=modes, x0=x0,
                            duration=float(sc.duration), noise_sigma=sigma, seed=sc.seed,
                            substeps=substeps, transient=float(transient))


def spec_violations(rs: ResolvedScenario, design) -> list[str]:
    """What in the scenario itself contradicts the spec's assumptions (before running)."""
    out = []
    for name, v, lo, hi in zip(design.param_names, rs.theta, design.theta_min,
                               design.theta_max):
        if not lo <= v <= hi:
            out.append(f"true θ_{name} = {v:g} lies outside Ω_θ = [{lo:g}, {hi:g}] (A1)")
    names = list(design.model.state_names)
    if design.backstepping is not None:
        names.append(design.spec.plant.input)
    for name, v in zip(names, rs.x0):
        lo, hi = design.spec.domain[name]
        if not lo <= v <= hi:
            out.append(f"initial {name} = {v:g} lies outside the operating domain "
                       f"[{lo:g}, {hi:g}]")
    return out + envelope_violations(design, rs.duration)
