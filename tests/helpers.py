"""Plain helpers for the tests: build specs in code, design them, find the examples,
generate, build and import generated controllers."""

from __future__ import annotations

import copy
import importlib.util
import io
import sys
from functools import cache
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from ruamel.yaml import YAML

from dcarc_gen.codegen import CConfig, generate
from dcarc_gen.design import Design, design
from dcarc_gen.spec import load_spec, load_spec_text
from dcarc_gen.verify import trajectory

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
IDS = [p.stem for p in EXAMPLES]


def base_spec(n: int = 2, compensator="none", poles=None, **controller) -> dict:
    """A small valid spec of order n: ẋ_n = -a*x_n - b*sin(x_1) - c + u."""
    states = [f"x{i + 1}" for i in range(n)]
    last = states[-1]
    dyn = f"-a*{last} - b*sin({states[0]}) - c"
    if isinstance(compensator, dict):
        nc = len(compensator["A_c"]) if "A_c" in compensator else 1
    else:
        nc = {"none": 0, "integral": 1}[compensator]
    m = n - 1 + nc
    if poles is None:
        poles = [-10.0 - 3.0 * i for i in range(m)]
    ctrl = {"sample_time": 1e-4, "k_xi": 10.0, "epsilon": 0.01, "gamma": 10.0}
    if m:
        ctrl["poles"] = poles
    if compensator != "none":
        ctrl["compensator"] = compensator
    ctrl.update(controller)
    return {
        "name": f"plant{n}",
        "plant": {
            "states": states,
            "parameters": {"a": {"min": 0.5, "max": 2.0, "initial": 1.0},
                           "b": {"min": -1.0, "max": 1.0},
                           "c": {"min": -0.5, "max": 0.5, "initial": 0.1}},
            "dynamics": dyn,
            "delta": 0.1,
        },
        "reference": "0.3*sin(t)",
        "domain": {**{s: [-1.0, 1.0] for s in states}, "t": [0, 10]},
        "controller": ctrl,
    }


def to_yaml(data: dict) -> str:
    y = YAML()
    y.default_flow_style = None
    buf = io.StringIO()
    y.dump(copy.deepcopy(data), buf)
    return buf.getvalue()


def design_of(data: dict):
    return design(load_spec_text(to_yaml(data), "test.yaml"))


@cache
def design_for(spec_path: str) -> Design:
    """The design of a spec file, computed once per test session (over an envelope: with
    its first scenario's trajectory as the reference, see :func:`with_trajectory`)."""
    return with_trajectory(design(load_spec(spec_path)))


def with_trajectory(d: Design) -> Design:
    """An envelope design runs a trajectory of the caller: the example-wide tests give it
    the spec's first scenario's, as ``functions["reference"]`` (the design otherwise)."""
    if d.model.envelope is None or not d.spec.scenarios:
        return d
    return trajectory.for_scenario(d, d.spec.scenarios[0])


def trajectory_of(d: Design):
    """The trajectory an envelope design's test scenarios bring (its spec's first
    scenario's), None for an expression reference: ``Scenario(..., reference=...)``."""
    if d.model.envelope is None or not d.spec.scenarios:
        return None
    return d.spec.scenarios[0].reference


def api_functions(d: Design) -> tuple[str, ...]:
    """The documented C API (suffixes of dcarc_<name>_): no ``reference`` over an envelope."""
    ref = ("reference",) if d.model.envelope is None else ()
    return ("init", "step", "step_k", *ref, "out_of_domain", "state_size")


def table_end_for(d: Design, end: float) -> float | None:
    """``end`` for ``--table``, None where there is no table (input dynamics, envelope)."""
    return None if d.backstepping is not None or d.model.envelope is not None else end


def generate_into(spec_path, out_dir, precision="double", table_end=None, rate_check=False):
    """Generate a spec's controller into ``out_dir``: (design, folder).

    Without ``rate_check`` the spec's ``limits.sensor_rate_margin`` is set to null: most
    tests feed the generated step unrelated inputs one after the other (random states,
    repeated times), which the rate plausibility check rightly refuses; it has its own
    tests (``rate_check=True``, as shipped)."""
    if rate_check:
        d = design_for(str(spec_path))
        data = Path(spec_path).read_bytes()
    else:
        d, data = _without_rate_check(str(spec_path))
    folder = generate(d, data, out_dir, CConfig(precision=precision, table_end=table_end))
    return d, folder


@cache
def _without_rate_check(spec_path: str):
    data = YAML(typ="safe").load(Path(spec_path).read_text())
    data["controller"].setdefault("limits", {})["sensor_rate_margin"] = None
    text = to_yaml(data)
    return with_trajectory(design(load_spec_text(text, Path(spec_path).name))), text.encode()


def import_wrapper(folder: Path):
    """Import the generated <name>.py under a unique module name."""
    name = folder.name
    mod_name = f"gen_{name}_{abs(hash(str(folder)))}"
    spec = importlib.util.spec_from_file_location(mod_name, folder / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = mod
    spec.loader.exec_module(mod)
    if not hasattr(mod.Controller, "reference"):
        _follow_first_scenario(mod, folder)
    return mod


def _follow_first_scenario(mod, folder: Path) -> None:
    """An envelope controller's driver has no ``reference``: give its Controller one, the
    first scenario's trajectory (as the planner of a firmware would), and let ``step_k``
    take that trajectory's yd at k·T when the test passes none. Every call still goes
    through the C signature with yd."""
    data = YAML(typ="safe").load((folder / "spec.yaml").read_text())
    f = trajectory.trajectory_function(SimpleNamespace(nyd=mod.NYD),
                                       data["scenarios"][0]["reference"])
    base = mod.Controller

    class Controller(base):
        def reference(self, t):
            return np.array(f(float(t)), dtype=float).ravel().astype(mod._DTYPE)

        def step_k(self, k, x, yd=None):
            if yd is None and not isinstance(k, bool) and int(k) == k and 0 <= k < 2 ** 64:
                yd = self.reference(int(k) * mod.SAMPLE_TIME)
            return base.step_k(self, k, x, yd)

    mod.Controller = Controller
