"""Gain tuning for a stated accuracy: certified by the theorem, stable when sampled,
verified in closed loop, within a CPU budget (``dcarc-gen tune``, docs/tuning.md).

The searched knobs and what the spec keeps: :mod:`.knobs`; one candidate and its
margins: :mod:`.evaluate`; the search and the finalists: :mod:`.search`; the closed-loop
runs: :mod:`.verify`; the CPU budget: :mod:`.cpu`; report and tuned YAML: :mod:`.report`.

The constraints, each a margin log(allowed/actual) ≥ 0 when met:

* ``accuracy``: the guaranteed final |e_1| of Theorem 3 (Theorem 4 with input
  dynamics), √(2 (ε_V/λ_V) cᵀW⁻¹c), at most E;
* ``rate``: λ_V ≥ R (when given);
* ``gain_T``: (total gain on ξ)·T ≤ 0.5 (and on z_u; ÷ θ_0,min with an unknown
  inertia, whose box tune keeps as given: theory §10);
* ``sampled``: the linearised loop sampled at T decays at least half as fast as designed;
* ``u_max``: |α_a| along the reference for every θ̂ in Ω_θ at most U (and the finalists'
  simulated |u|);
* ``adaptation`` (Γ searched): γ large enough for θ̂ to move within the scenario time.
"""

from dcarc_gen.errors import SpecError
from dcarc_gen.tune.evaluate import FAIL, Candidate, _Evaluate, evaluate
from dcarc_gen.tune.knobs import candidate, space
from dcarc_gen.tune.report import report_text, tradeoff_plot, tuned_yaml
from dcarc_gen.tune.search import TuneResult, _key, tune

__all__ = ["tune", "TuneResult", "tuned_yaml", "report_text", "tradeoff_plot", "Candidate",
           "evaluate", "candidate", "space", "SpecError", "FAIL", "_Evaluate", "_key"]
