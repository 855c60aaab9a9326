"""Shared helpers: build specs in code, run the CLI, locate the examples."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from ruamel.yaml import YAML

from dcarc_gen.design import design
from dcarc_gen.spec import load_spec_text

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))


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
    import io

    y = YAML()
    y.default_flow_style = None
    buf = io.StringIO()
    y.dump(copy.deepcopy(data), buf)
    return buf.getvalue()


def design_of(data: dict):
    return design(load_spec_text(to_yaml(data), "test.yaml"))


@pytest.fixture(params=EXAMPLES, ids=[p.stem for p in EXAMPLES])
def example_path(request):
    return request.param


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite generated/ from the examples instead of comparing")
