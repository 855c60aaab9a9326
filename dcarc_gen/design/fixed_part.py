"""What a design computes from the plant, the reference and the domain alone.

No gain, pole, ε or Γ enters these: the symbolic model, the checks that the reference
and the plant's expressions stay valid on the domain, the automatic δ_φ of [23]
(interval bounds over the domain × Ω_θ), the proved reference peaks and the sensor
steps. A search over the controller's knobs (``dcarc-gen tune``) computes them once
and hands them to every candidate's :func:`dcarc_gen.design.pipeline.design`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from dcarc_gen.design import domain_checks
from dcarc_gen.design.adaptation_check import AdaptationRate
from dcarc_gen.design.bounds import AutoBound, auto_delta_phi
from dcarc_gen.design.model import SymbolicModel, build_model
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.design.types import FloatArray
from dcarc_gen.spec.schema import Spec


@dataclass(frozen=True)
class FixedPart:
    """The knob-independent part of a design (see the module docstring).

    ``auto_phi`` is the automatic δ_φ (None when δ_φ is explicit, or for ARC).
    ``key`` is what it was computed from: a spec whose plant, reference, domain,
    sample time, law, known term or δ_φ differ must not use it.
    """

    key: str
    model: SymbolicModel
    unproved: tuple[str, ...]
    auto_phi: list[AutoBound] | None
    peaks: FloatArray
    steps: FloatArray
    adaptation_rates: dict[tuple[float, ...], AdaptationRate] = field(default_factory=dict,
                                                                    compare=False)
    """ω_a of theory §6 by Γ (it depends on Γ alone): filled as candidates are designed."""


def fixed_key(spec: Spec) -> str:
    """The fields the fixed part depends on, as one string."""
    c = spec.controller
    return spec.model_dump_json(include={"plant", "reference", "domain"}) + repr(
        (c.sample_time, c.law, c.known_term, c.delta_phi, c.limits.sensor_margin,
         c.limits.sensor_rate_margin, spec._reference_period, spec._reference_envelope))


def fixed_part(spec: Spec, options: DesignOptions) -> FixedPart:
    """Compute the knob-independent part of ``spec``'s design (raises as the design does)."""
    c = spec.controller
    model = build_model(spec)
    unproved = domain_checks.check_reference_in_domain(spec, model, options.reference_samples)
    unproved += domain_checks.check_plant_values(spec, model, options.grid_xi)
    domain_checks.check_input_dynamics_values(spec, model, options.grid_xi)
    auto = None
    if c.law != "arc" and c.delta_phi == "auto":
        try:
            auto = auto_delta_phi(model, spec, c.known_term == "desired")
        except ValueError:
            auto = None   # the design reports it at its field
    return FixedPart(fixed_key(spec), model, tuple(unproved), auto,
                     domain_checks.reference_peaks(spec, model),
                     domain_checks.sensor_steps(spec, model))
