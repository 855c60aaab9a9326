"""The Python API: the tool's steps as functions, their results as objects (``docs/api.md``).

>>> import dcarc_gen
>>> d = dcarc_gen.design("linear_motor")          # or dcarc_gen.load_spec(path) first
>>> d.certified, round(d.lambda_V, 3)
(True, 40.0)

Every name here is also an attribute of :mod:`dcarc_gen` (imported on first use, so
``import dcarc_gen`` stays cheap). The API sits on top of the pipeline, beside the command
line: spec → design → codegen → verify → tune → (api, cli).
"""

from dcarc_gen.api.design import Design
from dcarc_gen.api.interop import initial_state, plant_iosystem
from dcarc_gen.api.results import Comparison, Run, Simulation, Tuning
from dcarc_gen.api.steps import (
    compare,
    design,
    generate,
    load_driver,
    load_scenarios,
    load_spec,
    simulate,
    spec_path,
    tune,
)

__all__ = ["Comparison", "Design", "Run", "Simulation", "Tuning", "compare", "design", "generate",
           "initial_state", "load_driver", "load_scenarios", "load_spec", "plant_iosystem",
           "simulate", "spec_path", "tune"]
