"""An envelope scenario's trajectory against the envelope (docs/spec-format.md, "A
trajectory envelope"): the bounds are closed, an excess beyond the rounding is refused
with the digits that show it, a derivative that is not finite is refused before the run,
and the errors of a spec's own scenarios name its file and line."""

from __future__ import annotations

import re

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import ROOT, to_yaml
from ruamel.yaml import YAML

from dcarc_gen.cli import main
from dcarc_gen.design import design
from dcarc_gen.errors import SpecError
from dcarc_gen.spec import load_spec
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import trajectory

SPEC = ROOT / "examples" / "linear_motor_envelope.yaml"
# the example's envelope: y_d in [-0.15, 0.15], y_d' in [-1.2, 1.2], y_d'' in [-15, 15]
Y_MAX, YDD_MAX = 0.15, 15.0


@pytest.fixture(scope="module")
def d():
    return design(load_spec(SPEC))


def _violations(d, reference: str, duration: float) -> list[str]:
    dd = trajectory.for_scenario(d, Scenario(name="s", reference=reference,
                                             duration=duration))
    return trajectory.envelope_violations(dd, duration)


def test_the_example_envelope_is_the_one_these_cases_touch(d):
    env = d.model.envelope
    assert [tuple(map(float, b)) for b in env] == [(-0.15, 0.15), (-1.2, 1.2), (-15.0, 15.0)]


@pytest.mark.parametrize("reference, duration", [
    ("0.15*sin(t)", 2.0),              # y_d reaches 0.15 at t = π/2
    ("0.0015*sin(100*t)", 0.1),        # y_d' reaches 0.15, y_d'' reaches 15 at t = π/200
    ("7.5*t**2", 0.05),                # y_d'' = 15 throughout
])
def test_a_trajectory_touching_a_bound_is_inside(d, reference, duration):
    assert _violations(d, reference, duration) == []


def test_an_excess_beyond_the_rounding_is_refused_with_its_digits(d):
    out = _violations(d, "0.1500001*sin(t)", 2.0)
    assert len(out) == 1, out
    m = re.search(r"y_d = (0\.15\d+) at t = ([0-9.]+) s, outside \[-0.15, 0.15\] by "
                  r"([0-9.e-]+), ([0-9.e-]+) of the bound", out[0])
    assert m, out[0]
    value, at, excess, rel = (float(g) for g in m.groups())
    # independent: the value is 0.1500001 sin(t) at the time shown, its excess over 0.15
    assert value == pytest.approx(0.1500001 * np.sin(at), rel=1e-6)
    assert value > Y_MAX and excess == pytest.approx(value - Y_MAX, rel=1e-2)
    assert rel == pytest.approx((value - Y_MAX) / Y_MAX, rel=1e-2)
    # below: the lower bound is closed as well, and refused beyond it
    assert _violations(d, "-0.15*sin(t)", 2.0) == []
    low = _violations(d, "-0.1500001*sin(t)", 2.0)
    assert len(low) == 1 and "by " in low[0] and "y_d = -0.15" in low[0]


def test_the_tolerance_is_a_rounding_not_a_margin():
    from dcarc_gen.verify.trajectory import envelope_tolerance

    tol = envelope_tolerance(-0.15, 0.15)
    assert 0 < tol < 1e-9 * 0.15 + 1e-15 and tol < 1e-7  # far below the refused 1e-7
    assert envelope_tolerance(-15.0, 15.0) == pytest.approx(1.5e-8, rel=1e-6)
    assert envelope_tolerance(0.0, 0.0) > 0


def test_a_derivative_that_is_not_finite_is_refused_before_the_run(d):
    # y_d' = 0.005/sqrt(t) is infinite at t = 0
    with pytest.raises(SpecError) as info:
        trajectory.for_scenario(d, Scenario(name="root", reference="sqrt(t)*0.01",
                                            duration=0.1))
    err = info.value
    assert err.path == ("scenarios", "root", "reference")
    assert "y_d^(1) is not finite at t = 0 s" in err.message
    with pytest.raises(SpecError) as info:  # its place in the spec's list, when given
        trajectory.for_scenario(d, Scenario(name="root", reference="sqrt(t)*0.01",
                                            duration=0.1), 1)
    assert info.value.path == ("scenarios", 1, "reference")


def _spec_with(tmp_path, scenarios: list[dict]):
    data = YAML(typ="safe").load(SPEC.read_text())
    data["scenarios"] = scenarios
    path = tmp_path / "env.yaml"
    path.write_text(to_yaml(data))
    return path


def _line_of(path, needle: str) -> int:
    lines = path.read_text().splitlines()
    return next(i for i, line in enumerate(lines, 1) if needle in line)


@pytest.mark.parametrize("reference, words", [
    ("abs(sin(t))*0.01", "the trajectory uses abs, which is not smooth; the law needs its "
                         "derivatives up to y_d^(2)"),
    ("sqrt(t)*0.01", "the trajectory's y_d^(1) is not finite at t = 0 s (inf); the law "
                     "needs y_d … y_d^(2) finite over the whole run [0, 0.05] s"),
])
def test_scenario_errors_at_run_time_name_the_file_and_line(tmp_path, reference, words):
    ok = {"name": "ok", "reference": "0.01*sin(t)", "theta": "initial", "delta": 0,
          "duration": 0.05}
    bad = {"name": "bad", "reference": reference, "theta": "initial", "delta": 0,
           "duration": 0.05}
    path = _spec_with(tmp_path, [ok, bad])
    res = CliRunner().invoke(main, ["simulate", str(path), "--backend", "python"])
    assert res.exit_code == 2, res.output
    line = _line_of(path, reference)
    assert res.stderr.strip() == f"error: {path}:{line}: scenarios[1].reference: {words}"
