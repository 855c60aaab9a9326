"""Acceptance: malformed specs give one line with the field path and line, exit 2.

Each case edits a valid spec text; the expected line is found in the edited
text by a marker, so the test checks the line number the tool reports.
"""

import subprocess
import sys

import pytest
from click.testing import CliRunner

from dcarc_gen.cli import main

BASE = """\
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    fc: {min: 0.1, max: 1.0}
  dynamics: "-b*x2 - fc*tanh(x2/0.5)"
  delta: 0.2
reference: "0.1*sin(t)"
domain:
  x1: [-0.5, 0.5]
  x2: [-1.0, 1.0]
controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  gamma: {b: 10, fc: 10}
"""

# (id, old text, new text, expected path, message fragment, marker of the expected line)
CASES = [
    ("missing-field", "  epsilon: 0.01\n", "", "controller.epsilon", "required field is missing",
     "controller:"),
    ("wrong-type", "k_xi: 40", "k_xi: fast", "controller.k_xi", "valid number", "k_xi:"),
    ("min-above-max", "b:  {min: 0.5, max: 2.0, initial: 1.0}", "b:  {min: 3.0, max: 2.0}",
     "plant.parameters.b", "min (3) must be smaller than max (2)", "b:  {min"),
    ("initial-outside-box", "initial: 1.0}", "initial: 5.0}", "plant.parameters.b",
     "outside [0.5, 2]", "b:  {min"),
    ("unknown-symbol", '"-b*x2 - fc*tanh(x2/0.5)"', '"-b*x3 - fc*tanh(x2/0.5)"',
     "plant.dynamics", "unknown symbol 'x3'", "dynamics:"),
    ("import-injection", '"-b*x2 - fc*tanh(x2/0.5)"', "\"__import__('os').system('ls')\"",
     "plant.dynamics", "only plain function calls like sin(x) are allowed", "dynamics:"),
    ("call-injection", '"-b*x2 - fc*tanh(x2/0.5)"', "\"__import__('os')\"",
     "plant.dynamics", "function '__import__' is not supported", "dynamics:"),
    ("attribute-access", '"-b*x2 - fc*tanh(x2/0.5)"', '"-b*x2.real - fc"', "plant.dynamics",
     "attribute access is not allowed", "dynamics:"),
    ("lambda", '"0.1*sin(t)"', '"lambda: t"', "reference", "lambda is not allowed",
     "reference:"),
    ("comprehension", '"0.1*sin(t)"', '"[t for t in t]"', "reference",
     "comprehension is not allowed", "reference:"),
    ("order-mismatch", "  states: [x1, x2]\n", "  order: 3\n  states: [x1, x2]\n", "plant",
     "order is 3 but 2 state names", "plant:"),
    ("unstable-pole", "poles: [-40]", "poles: [40]", "controller.poles",
     "not in the open left half-plane", "poles:"),
    ("pole-count", "poles: [-40]", "poles: [-40, -50]", "controller.poles",
     "G_ξ has n − 1 + n_c = 1 poles", "poles:"),
    ("k0-too-large", "  k_xi: 40\n", "  k_xi: 40\n  Q_xi: 1.0\n  k0: 2.0\n", "controller.k0",
     "0 < k_0 < λ_min(Q_ξ)", "k0:"),
    ("Q-not-spd", "  k_xi: 40\n", "  k_xi: 40\n  Q_xi: -1.0\n", "controller.Q_xi",
     "positive definite", "Q_xi:"),
    ("not-linear", '"-b*x2 - fc*tanh(x2/0.5)"', '"-b*b*x2 - fc*tanh(x2/0.5)"',
     "plant.dynamics", "not linear in parameter 'b'", "dynamics:"),
    ("not-linear-cross", '"-b*x2 - fc*tanh(x2/0.5)"', '"-b*fc*x2"', "plant.dynamics",
     "not linear in parameters 'b' and 'fc'", "dynamics:"),
    ("duplicate-key", "  k_xi: 40\n", "  k_xi: 40\n  k_xi: 50\n", "<spec>", "duplicate key",
     "k_xi: 50"),
    ("yaml-syntax", "  poles: [-40]\n", "  poles: [-40\n", "<spec>", "YAML error", None),
    ("nan-number", "epsilon: 0.01", "epsilon: .nan", "controller.epsilon", "finite",
     "epsilon:"),
    ("unknown-field", "  k_xi: 40\n", "  k_xi: 40\n  k_zi: 4\n", "controller.k_zi",
     "unknown field 'k_zi'", "k_zi:"),
    ("sample-time-zero", "sample_time: 1.0e-4", "sample_time: 0", "controller.sample_time",
     "greater than 0", "sample_time:"),
    ("bad-name", "name: motor", "name: Linear Motor", "name", "lower-case C identifier",
     "name:"),
    ("c-keyword-name", "name: motor", "name: static", "name", "C keyword", "name:"),
    ("reference-leaves-domain", "x1: [-0.5, 0.5]", "x1: [-0.05, 0.05]", "domain.x1",
     "the reference leaves the domain", "x1: [-0.05"),
    ("reference-not-smooth", '"0.1*sin(t)"', '"0.1*abs(sin(t))"', "reference",
     "not smooth", "reference:"),
    ("gamma-unknown-parameter", "gamma: {b: 10, fc: 10}", "gamma: {b: 10, fx: 10}",
     "controller.gamma.fx", "not a parameter", "gamma:"),
    ("law-unknown", "law: dcarc", "law: lqr", "controller.law", "'dcarc', 'arc' or 'drc'",
     "law:"),
    ("domain-missing-state", "  x2: [-1.0, 1.0]\n", "", "domain", "no interval for state(s) x2",
     "domain:"),
    ("huge-exponent", '"0.1*sin(t)"', '"t**10**10"', "reference", "exponent", "reference:"),
    ("state-is-keyword", "states: [x1, x2]", "states: [x1, int]", "plant.states[1]",
     "reserved", "states:"),
    ("empty-parameters", "  parameters:\n    b:  {min: 0.5, max: 2.0, initial: 1.0}\n"
     "    fc: {min: 0.1, max: 1.0}\n", "  parameters: {}\n", "plant.parameters",
     "at least one parameter", "parameters:"),
    ("parameter-absent", '"-b*x2 - fc*tanh(x2/0.5)"', '"-b*x2"', "plant.dynamics",
     "parameter 'fc' does not appear", "dynamics:"),
    ("string-constant", '"0.1*sin(t)"', "\"'abc'\"", "reference", "only numbers", "reference:"),
]


def _run(tmp_path, text):
    p = tmp_path / "spec.yaml"
    p.write_text(text)
    res = CliRunner().invoke(main, ["check", str(p)])
    return p, res


def test_base_spec_is_valid(tmp_path):
    _, res = _run(tmp_path, BASE)
    assert res.exit_code == 0, res.output


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_spec(tmp_path, case):
    _, old, new, path, fragment, marker = case
    assert old in BASE, "test case does not apply to the base spec"
    text = BASE.replace(old, new, 1)
    p, res = _run(tmp_path, text)
    assert res.exit_code == 2, res.output
    err = res.stderr if hasattr(res, "stderr") else res.output
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    line = lines[0]
    assert "Traceback" not in err
    assert f": {path}: " in line, line
    assert fragment in line, line
    if marker is not None:
        want = next(i + 1 for i, ln in enumerate(text.splitlines()) if marker in ln)
        assert line.startswith(f"error: {p}:{want}: "), (line, want)
    else:
        assert line.startswith(f"error: {p}:"), line


def test_process_exit_status_and_no_traceback(tmp_path):
    """The real console process: status 2, one line on stderr."""
    p = tmp_path / "bad.yaml"
    p.write_text(BASE.replace("poles: [-40]", "poles: [40]"))
    proc = subprocess.run([sys.executable, "-m", "dcarc_gen", "check", str(p)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr
    assert f"{p}:17: controller.poles:" in proc.stderr
