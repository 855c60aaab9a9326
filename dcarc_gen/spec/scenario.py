"""Verification scenarios: the true plant a controller is simulated against.

A scenario fixes the true θ (inside Ω_θ, or ``random``), the uncertain
nonlinearity Δ(x, t) (an expression, 0, or ``random``: a member of the family
Δ = δ(x,t)·Σ a_i sin(ω_i t + φ_i) with Σ|a_i| ≤ 1, so |Δ| ≤ δ), measurement
noise, the initial state and the duration. Scenarios live in the spec under
``scenarios:`` or in a separate YAML file holding a ``scenarios:`` list.
"""

from __future__ import annotations

from typing import Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from dcarc_gen.spec.yaml_source import SourceMap, load_yaml_file

ExprText = Union[str, float]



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
