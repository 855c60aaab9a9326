"""Verification scenarios: the true plant a controller is simulated against.

A scenario fixes the true θ (inside Ω_θ, or ``random``), the uncertain
nonlinearity Δ(x, t) (an expression, 0, or ``random``: a member of the family
Δ = δ(x,t)·Σ a_i sin(ω_i t + φ_i) with Σ|a_i| ≤ 1, so |Δ| ≤ δ), measurement
noise, the initial state and the duration. Scenarios live in the spec under
``scenarios:`` or in a separate YAML file holding a ``scenarios:`` list; either
way they are checked against the spec (names, θ, noise, x0, duration, Δ) when
the spec is checked, before anything is simulated or written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from dcarc_gen.spec.expressions import ExpressionError, misplaced, parse_expression
from dcarc_gen.spec.names import scenario_name_problem
from dcarc_gen.spec.validation import did_you_mean, first_error
from dcarc_gen.spec.yaml_source import SourceMap, load_yaml_file

ExprText = Union[str, float]
MAX_SIM_STEPS = 5_000_000  # samples of one run (and ten times that in RK4 substeps)
SUBSTEPS_DEFAULT = 10      # RK4 substeps per sample at most when a scenario sets none


class Scenario(BaseModel):
    """One closed-loop run (YAML)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)

    name: str = Field("run", description="names the run's files (signals_<name>.npz, "
                      "plots): letters, digits, _ - + . (no '..')")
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
    substeps: Optional[int] = Field(
        None, ge=1, le=200, description="RK4 steps per sample (default: the fewest the "
        "harness's integration budget allows, at most 10)")
    transient: Optional[float] = Field(None, ge=0, description="metrics 'after the transient' "
                                       "start here (default: a fifth of the duration)")
    reference: Optional[ExprText] = Field(None, description="the trajectory y_d(t) of this run "
                                          "(an expression of t): required when the spec's "
                                          "reference is an envelope, and checked to stay "
                                          "inside it")

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        problem = scenario_name_problem(v)
        if problem is not None:
            raise ValueError(problem)
        return v


@dataclass(frozen=True)
class ScenarioContext:
    """What a scenario is checked against: the names and sample time of a spec."""

    states: tuple[str, ...]
    parameters: tuple[str, ...]
    input: str
    new_input: str | None  # v of the input dynamics, None without them
    sample_time: float
    envelope: bool = False  # the spec's reference is an envelope: runs bring trajectories

    @classmethod
    def of(cls, spec) -> ScenarioContext:
        """The context of a validated :class:`~dcarc_gen.spec.schema.Spec`."""
        indyn = spec.plant.input_dynamics
        return cls(tuple(spec.plant.states), tuple(spec.adapted_names()), spec.plant.input,
                   None if indyn is None else indyn.input, spec.controller.sample_time,
                   spec.reference_envelope is not None)

    @property
    def input_dynamics(self) -> bool:
        return self.new_input is not None

    @property
    def kinds(self) -> dict[str, str]:
        """What each declared name is, for "cannot appear here" messages."""
        out = {q: "the parameter" for q in self.parameters}
        out.update({x: "the state" for x in self.states})
        out[self.input] = "the input"
        if self.new_input is not None:
            out[self.new_input] = "the input"
        return out

    @property
    def measured(self) -> tuple[str, ...]:
        return self.states + ((self.input,) if self.input_dynamics else ())


def scenario_problem(scenarios: list[Scenario], ctx: ScenarioContext):
    """The first problem of ``scenarios`` against a spec: ``((index, field, …), message)``
    or None. The same rules the simulation applies, checked before it starts."""
    seen: dict[str, int] = {}
    for i, sc in enumerate(scenarios):
        key = sc.name.lower()  # case-insensitive file systems would merge the files
        if key in seen:
            return (i, "name"), (f"scenario name '{sc.name}' is used twice (also "
                                 f"scenarios[{seen[key]}]): its files would overwrite "
                                 "the other's")
        seen[key] = i
        problem = _one_problem(sc, ctx)
        if problem is not None:
            return (i,) + problem[0], problem[1]
    return None


def _one_problem(sc: Scenario, ctx: ScenarioContext):
    params = ctx.parameters
    if isinstance(sc.theta, dict):
        unknown = [k for k in sc.theta if k not in params]
        if unknown:
            return ("theta", unknown[0]), (f"not a parameter (parameters: "
                                           f"{', '.join(params)})"
                                           + did_you_mean(unknown[0], params))
        missing = [k for k in params if k not in sc.theta]
        if missing:
            return ("theta",), (f"no true value for {', '.join(missing)} (give every "
                                "parameter, or theta: random / initial)")
    measured = ctx.measured
    for k, v in (sc.noise or {}).items():
        if k not in measured:
            return ("noise", k), (f"not a measured state (states: {', '.join(measured)})"
                                  + did_you_mean(k, measured))
        if not (math.isfinite(v) and v >= 0):
            return ("noise", k), "σ must be a finite number ≥ 0"
    if sc.x0 is not None and len(sc.x0) != len(measured):
        return ("x0",), (f"expected {len(measured)} values ({', '.join(measured)}), got "
                         f"{len(sc.x0)}")
    T = ctx.sample_time
    steps = int(round(sc.duration / T))
    if steps < 1:
        return ("duration",), (f"{sc.duration:g} s is shorter than one sample "
                               f"(T = {T:g} s)")
    substeps = sc.substeps or SUBSTEPS_DEFAULT
    if steps > MAX_SIM_STEPS or steps * substeps > MAX_SIM_STEPS * 10:
        return ("duration",), (f"{steps} samples × {substeps} substeps is more than "
                               f"this tool simulates ({MAX_SIM_STEPS} samples)")
    if ctx.envelope and sc.reference is None:
        return ("reference",), ("the spec's reference is an envelope: every scenario brings "
                                "its own trajectory, reference: <expression of t> (inside the "
                                "envelope)")
    if sc.reference is not None:
        if not ctx.envelope:
            return ("reference",), ("only a spec whose reference is an envelope takes a "
                                    "trajectory per scenario (this spec's reference is an "
                                    "expression: the design is for that one)")
        try:
            parse_expression(sc.reference, frozenset({"t"}))
        except ExpressionError as exc:
            return ("reference",), misplaced(exc, frozenset({"t"}), ctx.kinds)
    allowed = frozenset(measured) | {"t"}
    fields = [("delta", sc.delta)] + ([("delta_u", sc.delta_u)] if ctx.input_dynamics else [])
    for field, text in fields:
        if text == "random":
            continue
        try:
            parse_expression(text, allowed)
        except ExpressionError as exc:
            return (field,), misplaced(exc, allowed, ctx.kinds)
    return None


def load_scenarios(data: list, smap: SourceMap | None = None, base=("scenarios",),
                   context: ScenarioContext | None = None):
    """Validate a list of scenario mappings (and, given a context, against the spec)."""
    smap = smap or SourceMap()
    if not isinstance(data, list):
        raise smap.error(base, "expected a list of scenarios")
    out = []
    for i, item in enumerate(data):
        try:
            out.append(Scenario.model_validate(item))
        except ValidationError as exc:
            raise first_error(exc, smap, item, Scenario, tuple(base) + (i,)) from None
    if context is not None:
        problem = scenario_problem(out, context)
        if problem is not None:
            raise smap.error(tuple(base) + problem[0], problem[1])
    return out


def scenarios_from_file(path, spec=None) -> list[Scenario]:
    """Scenarios from a YAML file with a top-level ``scenarios:`` list, checked against
    ``spec`` when it is given."""
    data, smap = load_yaml_file(path)
    if "scenarios" not in data:
        raise smap.error((), "expected a 'scenarios:' list")
    context = ScenarioContext.of(spec) if spec is not None else None
    return load_scenarios(data["scenarios"], smap, context=context)
