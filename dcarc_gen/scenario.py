"""Verification scenarios: the true plant a controller is simulated against.

A scenario fixes the true θ (inside Ω_θ, or ``random``), the uncertain
nonlinearity Δ(x, t) (an expression, 0, or ``random``: a member of the family
Δ = δ(x,t)·Σ a_i sin(ω_i t + φ_i) with Σ|a_i| ≤ 1, so |Δ| ≤ δ), measurement
noise, the initial state and the duration. Scenarios live in the spec under
``scenarios:`` or in a separate YAML file holding a ``scenarios:`` list.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Optional, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import SpecError
from .yaml_source import SourceMap, load_yaml_file

ExprText = Union[str, float]

N_DELTA_MODES = 3  # sinusoids in the random Δ family
MAX_SIM_STEPS = 5_000_000


class Scenario(BaseModel):
    """One closed-loop run (YAML)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)

    name: str = "run"
    theta: Union[Literal["random", "initial"], dict[str, float]] = Field(
        "random", description="true θ by parameter name, 'random' (uniform in Ω_θ) or "
        "'initial' (= θ̂(0): no parametric error)")
    delta: Union[Literal["random"], ExprText] = Field(
        0.0, description="true Δ(x, t): an expression of the states and t, or 'random'")
    delta_u: Union[Literal["random"], ExprText] = Field(
        0.0, description="true Δ_u(x, u, t) of the input dynamics [42] (expression or random)")
    x0: Optional[list[float]] = Field(None, description="initial state (default x_d(0); "
                                      "with input dynamics x then u, default u_d(0))")
    initial_error: float = Field(0.0, ge=0, description="with x0 unset: x0 = x_d(0) + this "
                                 "offset on x1")
    duration: float = Field(2.0, gt=0, description="seconds")
    noise: Optional[dict[str, float]] = Field(None, description="Gaussian σ per state name")
    seed: int = Field(0, ge=0)
    substeps: int = Field(10, ge=1, le=200, description="RK4 steps per sample")
    transient: Optional[float] = Field(None, ge=0, description="metrics 'after the transient' "
                                       "start here (default: a fifth of the duration)")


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


def load_scenarios(data: list, smap: SourceMap | None = None, base=("scenarios",)):
    """Validate a list of scenario mappings."""
    smap = smap or SourceMap()
    if not isinstance(data, list):
        raise smap.error(base, "expected a list of scenarios")
    out = []
    for i, item in enumerate(data):
        try:
            out.append(Scenario.model_validate(item))
        except ValidationError as exc:
            err = exc.errors(include_url=False)[0]
            loc = base + (i,) + tuple(p for p in err["loc"] if not str(p).startswith(
                ("literal[", "str", "float", "dict[")))
            msg = err["msg"].removeprefix("Value error, ")
            raise smap.error(loc, msg) from None
    return out


def scenarios_from_file(path) -> list[Scenario]:
    """Scenarios from a YAML file with a top-level ``scenarios:`` list."""
    data, smap = load_yaml_file(path)
    if "scenarios" not in data:
        raise smap.error((), "expected a 'scenarios:' list")
    return load_scenarios(data["scenarios"], smap)


def resolve(sc: Scenario, design, index: int = 0) -> ResolvedScenario:
    """Make the random choices of a scenario (seeded) and fill in defaults."""
    spec = design.spec
    rng = np.random.default_rng([sc.seed, index])
    names = design.model.param_names
    lo, hi = design.theta_min, design.theta_max
    if sc.theta == "random":
        theta = rng.uniform(lo, hi)
    elif sc.theta == "initial":
        theta = design.theta0.copy()
    else:
        unknown = [k for k in sc.theta if k not in names]
        if unknown:
            raise SpecError(("scenarios", sc.name, "theta", unknown[0]),
                            f"not a parameter (parameters: {', '.join(names)})")
        missing = [k for k in names if k not in sc.theta]
        if missing:
            raise SpecError(("scenarios", sc.name, "theta"),
                            f"no true value for {', '.join(missing)}")
        theta = np.array([float(sc.theta[k]) for k in names])
    def family(kind):
        if kind != "random":
            return np.zeros(3 * N_DELTA_MODES), kind
        a = rng.uniform(-1, 1, N_DELTA_MODES)
        a *= rng.uniform(0.5, 1.0) / max(np.sum(np.abs(a)), 1e-12)
        omega = rng.uniform(0.5, 20.0, N_DELTA_MODES)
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
            raise SpecError(("scenarios", sc.name, "x0"), f"expected {n} values, got "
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
            raise SpecError(("scenarios", sc.name, "noise", k), "not a measured state "
                            f"(states: {', '.join(names)})")
        if v < 0:
            raise SpecError(("scenarios", sc.name, "noise", k), "σ must be ≥ 0")
        sigma[names.index(k)] = v
    steps = int(round(sc.duration / design.sample_time))
    if steps * sc.substeps > MAX_SIM_STEPS * 10 or steps > MAX_SIM_STEPS:
        raise SpecError(("scenarios", sc.name, "duration"), f"{steps} samples × "
                        f"{sc.substeps} substeps is more than this tool simulates "
                        f"({MAX_SIM_STEPS} samples)")
    transient = sc.transient if sc.transient is not None else sc.duration / 5
    del spec
    return ResolvedScenario(name=sc.name if index == 0 else f"{sc.name}-{index}", theta=theta,
                            delta_expr=delta_expr, delta_modes=modes, x0=x0,
                            duration=float(sc.duration), noise_sigma=sigma, seed=sc.seed,
                            substeps=sc.substeps, transient=float(transient))


def spec_violations(rs: ResolvedScenario, design) -> list[str]:
    """What in the scenario itself contradicts the spec's assumptions (before running)."""
    out = []
    for name, v, lo, hi in zip(design.model.param_names, rs.theta, design.theta_min,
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
    return out
