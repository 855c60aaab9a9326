"""The unknown inertia θ_0 of ``θ_0 ẋ_n = u + f_0 + φᵀθ + Δ`` (theory §10).

``plant.inertia: {name, min, max, initial, nominal}``: the leading coefficient of
the last equation (the moving mass of a drive, u then a force), unknown in a box
with a positive lower end. It is estimated as the first entry of the stacked
parameter vector ϑ = [θ_0; θ]; ``nominal`` is the fixed θ_0,n of α_s1.
"""

from __future__ import annotations

from typing import Optional

from pydantic import BaseModel, ConfigDict, Field, model_validator


class Inertia(BaseModel):
    """θ_0 ∈ [θ_0,min, θ_0,max], θ_0,min > 0 (theory §10)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True,
                              validate_default=True)

    name: str = Field("M", description="symbol of θ_0 (estimated as theta_hat[0])")
    min: float = Field(description="θ_0,min > 0")
    max: float = Field(description="θ_0,max ≥ θ_0,min (equal: a known inertia)")
    initial: Optional[float] = Field(None, description="initial estimate θ̂_0(0) (default: "
                                     "middle of the box)")
    nominal: Optional[float] = Field(None, description="θ_0,n of α_s1 (default: middle of "
                                     "the box, which minimises max |θ_0 − θ_0,n|)")

    @model_validator(mode="after")
    def _box(self):
        if not self.min > 0:
            raise ValueError(f"min ({self.min:g}) must be > 0: the inertia multiplies ẋ_n "
                             "and must stay positive")
        if not self.min <= self.max:
            raise ValueError(f"min ({self.min:g}) must not exceed max ({self.max:g})")
        for what, v in (("initial estimate", self.initial), ("nominal value", self.nominal)):
            if v is not None and not self.min <= v <= self.max:
                raise ValueError(f"{what} {v:g} lies outside [{self.min:g}, {self.max:g}]")
        return self

    @property
    def theta0(self) -> float:
        """θ̂_0(0)."""
        return self.initial if self.initial is not None else 0.5 * (self.min + self.max)

    @property
    def nominal_value(self) -> float:
        """θ_0,n (the box midpoint unless given)."""
        return self.nominal if self.nominal is not None else 0.5 * (self.min + self.max)

    @property
    def mismatch(self) -> float:
        """Δθ_0 = max over the box of |θ_0 − θ_0,n|."""
        n = self.nominal_value
        return max(n - self.min, self.max - n)
