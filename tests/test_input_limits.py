"""Issue 14, items 4, 5, 7, 8: the spec cannot be turned against its user.

YAML alias expansion is bounded (time and memory measured in a subprocess);
names from data are checked before they become file names, C identifiers or a
Python module; errors point at the field that holds the mistake; user and
environment errors exit with status 2 in one short line, status 3 is left to
bugs. The bad-spec corpus (tests/bad_specs/) holds one file per refused input;
this file tests what a corpus file cannot: measurements, the CLI's other
options, programmatic inputs and the accepted side of each rule.
"""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from helpers import ROOT

from dcarc_gen.cli import main
from dcarc_gen.errors import SpecError, abbreviate, quoted
from dcarc_gen.spec import load_spec_text
from dcarc_gen.spec.expressions import (
    BALANCE_CHAIN,
    ExpressionError,
    evaluate_numpy,
    parse_expression,
)
from dcarc_gen.spec.names import (
    C_KEYWORDS,
    scenario_name_problem,
    spec_name_problem,
    symbol_problem,
)
from dcarc_gen.spec.schema import RESERVED, Spec
from dcarc_gen.spec.validation import fields_at
from dcarc_gen.spec.yaml_source import MAX_SPEC_VALUES, load_yaml_text

BASE = (ROOT / "tests" / "bad_specs" / "unknown-symbol.yaml").read_text().split("\n", 1)[1] \
    .replace("-b*x3", "-b*x2")
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _spec(tmp_path, text, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _bomb(levels: int, width: int = 9) -> str:
    lines = ['lol: &a0 [' + ", ".join(['"lol"'] * width) + ']']
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


def _one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    return lines[0]


# ------------------------------------------------------------- 4. YAML limits

def test_base_spec_is_valid(tmp_path):
    res = CliRunner().invoke(main, ["check", str(_spec(tmp_path, BASE))])
    assert res.exit_code == 0, res.output


MEASURE = """
import resource, subprocess, sys, time
t0 = time.perf_counter()
proc = subprocess.run([sys.executable, "-m", "dcarc_gen", "check", sys.argv[1]],
                      capture_output=True, text=True)
wall = time.perf_counter() - t0
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
rss_mb = rss / 2**20 if sys.platform == "darwin" else rss / 2**10
print(proc.returncode, wall, rss_mb)
sys.stderr.write(proc.stderr)
"""


def _measure(path: Path) -> tuple[int, float, float, str]:
    """Run ``dcarc-gen check`` in a fresh process; its status, wall time and peak RSS."""
    proc = subprocess.run([sys.executable, "-c", MEASURE, str(path)], capture_output=True,
                          text=True, env=ENV, timeout=600)
    code, wall, rss = proc.stdout.split()
    return int(code), float(wall), float(rss), proc.stderr


def test_alias_bomb_is_refused_in_under_a_second_and_100_mb(tmp_path):
    """The 9-level bomb (9^10 values once expanded) of the issue: exit 2, one line."""
    bomb = _spec(tmp_path, _bomb(9), "bomb.yaml")
    assert bomb.stat().st_size < 3000
    # the rejection itself, in this process
    t0 = time.perf_counter()
    with pytest.raises(SpecError) as err:
        load_yaml_text(bomb.read_text(), str(bomb))
    assert time.perf_counter() - t0 < 1.0
    assert f"expands to more than {MAX_SPEC_VALUES} values" in err.value.message
    # the whole command in a fresh process: the bomb costs well under a second over a
    # refusal that reads nothing (interpreter start-up is not the bomb's), and < 100 MB
    code, wall, rss_mb, stderr = _measure(bomb)
    assert code == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {bomb}:"), stderr
    assert "expands to more than" in lines[0]
    assert rss_mb < 100, rss_mb
    _, base_wall, _, _ = _measure(_spec(tmp_path, "- not a mapping\n", "tiny.yaml"))
    assert wall - base_wall < 1.0, (wall, base_wall)
    assert wall < 10.0  # a sanity bound for a loaded machine


@pytest.mark.parametrize("text", [
    _bomb(12),                                   # deeper
    _bomb(3, width=200),                         # wider
    "a: &a {k0: 1, k1: 2}\n" + "".join(         # merge keys and mappings
        f"b{i}: &b{i} {{x: [*{'a' if i == 0 else f'b{i - 1}'}, "
        f"*{'a' if i == 0 else f'b{i - 1}'}, *{'a' if i == 0 else f'b{i - 1}'}]}}\n"
        for i in range(40)),
    "a: &a [1, *a]\n",                           # an alias inside its own anchor
], ids=["deep", "wide", "mappings", "self-reference"])
def test_other_alias_shapes_are_refused_quickly(tmp_path, text):
    p = _spec(tmp_path, text)
    t0 = time.perf_counter()
    res = CliRunner().invoke(main, ["check", str(p)])
    assert time.perf_counter() - t0 < 5.0
    assert res.exit_code == 2, res.output
    line = _one_error_line(res)
    assert line.startswith(f"error: {p}")


def test_aliases_within_the_limit_still_work():
    text = BASE.replace("  x1: [-0.5, 0.5]\n  x2: [-1.0, 1.0]\n",
                        "  x1: &box [-0.5, 0.5]\n  x2: *box\n")
    assert "*box" in text
    assert load_spec_text(text, "s.yaml").domain["x2"] == [-0.5, 0.5]


# ------------------------------------------------------------ 5. names from data

@pytest.mark.parametrize("name", ["motor_", "my__motor", "lm\n", "motor\n", "class", "def",
                                  "ctypes", "sys", "os", "numpy", "imp", "while", "main",
                                  "a" * 41, "Motor", "my-motor", "x/../y", "", "1motor"])
def test_spec_names_refused(name):
    assert spec_name_problem(name) is not None


@pytest.mark.parametrize("name", ["motor", "linear_motor", "m2", "match", "type", "x_1_y"])
def test_spec_names_accepted(name):
    assert spec_name_problem(name) is None


def test_every_standard_library_module_is_refused_as_spec_name():
    names = [m for m in getattr(sys, "stdlib_module_names", ()) if m.isidentifier()
             and m == m.lower() and not m.startswith("_")]
    assert names or sys.version_info < (3, 10)
    for m in names:
        assert spec_name_problem(m) is not None, m


@pytest.mark.parametrize("name", ["x2\n", "a__b", "b_", "t", "pi", "sin", "int", "lambda",
                                  "_Bool", "for", "x.y", "x/y", "q" * 33])
def test_symbol_names_refused(name):
    assert symbol_problem(name, "state name", RESERVED) is not None


def test_every_c_keyword_is_refused_as_a_symbol():
    for kw in C_KEYWORDS:
        assert symbol_problem(kw, "state name", RESERVED) is not None, kw


@pytest.mark.parametrize("name", ["x/../../../escaped", "a/b", "..", "a..b", ".hidden",
                                  "a\\b", "a\n", "s" * 65, "", "a b"])
def test_scenario_names_refused(name):
    assert scenario_name_problem(name) is not None


@pytest.mark.parametrize("name", ["nominal", "no-delta", "dcarc-g0.1-noise", "dcarc-g1e+06",
                                  "Run_2"])
def test_scenario_names_accepted(name):
    assert scenario_name_problem(name) is None


def test_accepted_edge_names_build_and_import_beside_user_code(tmp_path):
    """A soft keyword as module name, keyword-like symbols: the generated C builds and the
    driver imports the way a user imports it (from its folder, by its own name)."""
    text = (BASE.replace("name: motor", "name: match")
            .replace("states: [x1, x2]", "states: [pos, type]")
            .replace("x1: [-0.5, 0.5]", "pos: [-0.5, 0.5]").replace("x2: [-1.0", "type: [-1.0")
            .replace("x2", "type").replace("fc", "print"))
    p = _spec(tmp_path, text)
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["generate", str(p), "-o", str(out)])
    assert res.exit_code == 0, res.output
    folder = out / "match"
    code = ("import numpy as np, match\n"
            "c = match.Controller()\n"
            "c.init(np.zeros(2), c.reference(0.0))\n"
            "u = c.step(1e-4, np.zeros(2), c.reference(1e-4))\n"
            "assert np.isfinite(u) and match.STATES == ['pos', 'type'], u\n"
            "print('ok', match.PARAMETERS)\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=folder, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("ok ['b', 'print']")


def test_scenario_name_escape_writes_nothing_outside_out(tmp_path):
    text = BASE + "scenarios:\n  - name: \"x/../../../escaped\"\n    duration: 0.01\n"
    work = tmp_path / "a" / "b" / "c"
    work.mkdir(parents=True)
    p = _spec(work, text)
    res = CliRunner().invoke(main, ["simulate", str(p), "--backend", "python",
                                    "--out", str(work / "out")])
    assert res.exit_code == 2, res.output
    assert "scenarios[0].name" in _one_error_line(res)
    assert sorted(x.name for x in tmp_path.rglob("*")) == ["a", "b", "c", "spec.yaml"]


def test_programmatic_scenario_names_are_refused_before_any_run(monkeypatch):
    from dcarc_gen.spec.scenario import Scenario
    from dcarc_gen.verify import harness

    def no_run(*args, **kwargs):
        raise AssertionError("a scenario ran before its name was checked")

    monkeypatch.setattr(harness, "run_one", no_run)
    base = Scenario(name="ok")
    bad = base.model_copy(update={"name": "../../x"})  # model_copy skips validation
    with pytest.raises(SpecError) as err:
        harness.simulate_scenarios(None, [base, bad], "python", Path("unused"))
    assert err.value.path == ("scenarios", 1, "name")
    with pytest.raises(SpecError, match="used twice"):
        harness.simulate_scenarios(None, [base, base.model_copy(update={"name": "OK"})])


# ------------------------------------------------------- 7. errors at the right place

def _check(tmp_path, text, *args):
    p = _spec(tmp_path, text)
    res = CliRunner().invoke(main, ["check", str(p), *args])
    return p, res


def _line_of(text: str, marker: str) -> int:
    return next(i + 1 for i, ln in enumerate(text.splitlines()) if marker in ln)


def test_scenario_file_typo_gets_did_you_mean_and_line(tmp_path):
    spec = _spec(tmp_path, BASE)
    sc_text = "scenarios:\n  - name: one\n  - name: two\n    initial_eror: 0.1\n"
    sc = _spec(tmp_path, sc_text, "runs.yaml")
    res = CliRunner().invoke(main, ["simulate", str(spec), "--scenarios", str(sc)])
    assert res.exit_code == 2, res.output
    line = _one_error_line(res)
    assert line == (f"error: {sc}:4: scenarios[1].initial_eror: unknown field "
                    "'initial_eror'; did you mean 'initial_error'?")
    assert "Extra inputs are not permitted" not in res.output


@pytest.mark.parametrize("body, path, fragment, marker", [
    ("  - name: one\n    theta: {b: 1.0}\n", "scenarios[0].theta", "no true value for fc",
     "theta:"),
    ("  - name: one\n    noise: {x2: 0.1, x9: 0.1}\n", "scenarios[0].noise.x9",
     "not a measured state", "noise:"),
    ("  - name: one\n  - name: a/b\n", "scenarios[1].name", "becomes part of file names",
     "a/b"),
    ("  - name: one\n    delta: \"b*x1\"\n", "scenarios[0].delta",
     "the parameter 'b' cannot appear", "delta:"),
])
def test_scenario_file_checked_against_the_spec_with_lines(tmp_path, body, path, fragment,
                                                          marker):
    spec = _spec(tmp_path, BASE)
    sc_text = "scenarios:\n" + body
    sc = _spec(tmp_path, sc_text, "runs.yaml")
    t0 = time.perf_counter()
    res = CliRunner().invoke(main, ["simulate", str(spec), "--scenarios", str(sc),
                                    "--backend", "python"])
    assert res.exit_code == 2, res.output
    line = _one_error_line(res)
    assert line.startswith(f"error: {sc}:{_line_of(sc_text, marker)}: {path}: "), line
    assert fragment in line
    assert time.perf_counter() - t0 < 20  # refused before any simulation


def test_fields_at_any_depth():
    assert "initial" in fields_at(Spec, ("plant", "parameters", "b"))
    assert "warn_gain_T" in fields_at(Spec, ("controller", "limits"))
    assert "epsilon_u" in fields_at(Spec, ("controller", "backstepping"))
    assert "k_I" in fields_at(Spec, ("controller", "compensator"))
    assert "duration" in fields_at(Spec, ("scenarios", 3))
    assert "regressor" in fields_at(Spec, ("plant", "input_dynamics"))
    assert fields_at(Spec, ("domain",)) == []  # a map of names, not of fields


def test_sample_time_over_a_second_refused_with_unit_hint(tmp_path):
    text = BASE.replace("sample_time: 1.0e-4", "sample_time: 200")
    p, res = _check(tmp_path, text)
    assert res.exit_code == 2
    line = _one_error_line(res)
    assert line.startswith(f"error: {p}:{_line_of(text, 'sample_time:')}: "
                           "controller.sample_time: ")
    assert line.endswith("; note: sample_time is in seconds: T = 200 s "
                         "(200 ms would be 0.2)"), line


SLOW = """\
name: slow
plant:
  order: 1
  parameters:
    a: {min: 0.001, max: 0.002}
  dynamics: "-a*x1"
reference: "1 + 0.1*sin(0.01*t)"
domain:
  x1: [0.0, 2.0]
controller:
  sample_time: 1.5
  k_xi: 0.01
  epsilon: 100
  gamma: 0.01
"""


def test_sample_time_over_a_second_accepted_with_a_warning(tmp_path):
    p, res = _check(tmp_path, SLOW)
    assert res.exit_code == 0, res.output
    assert _one_error_line(res) == (f"warning: {p}:11: controller.sample_time: "
                                    "sample_time is in seconds: T = 1.5 s (1.5 ms would be "
                                    "0.0015)")
    p, res = _check(tmp_path, SLOW.replace("sample_time: 1.5", "sample_time: 0.5"))
    assert res.exit_code == 0 and res.stderr == ""


# ------------------------------------------------------------ expressions

def test_flat_sum_of_many_terms_is_not_deep_nesting(tmp_path):
    terms = [f"0.001*sin({i % 4 + 1}*t + {i})" for i in range(62)]
    text = BASE.replace('"0.1*sin(t)"', '"' + " + ".join(terms) + '"')
    _, res = _check(tmp_path, text)
    assert res.exit_code == 0, res.output


def _depth(node) -> int:
    kids = {"bin": node[2:4], "neg": node[1:2], "call": node[2] if node[0] == "call" else ()}
    return 1 + max((_depth(k) for k in kids.get(node[0], ())), default=0)


@pytest.mark.parametrize("ops", ["+-", "*/"])
def test_long_chains_keep_their_value_and_stay_shallow(ops):
    rng = random.Random(14)
    for _ in range(60):
        k = rng.randint(2, 300)
        names = [f"v{i}" for i in range(k)]
        signs = [rng.choice(ops) for _ in range(k - 1)]
        text = names[0] + "".join(f" {s} {n}" for s, n in zip(signs, names[1:]))
        env = {n: round(rng.uniform(0.5, 2.0), 3) for n in names}
        want = env[names[0]]
        for s, n in zip(signs, names[1:]):  # Python's own left-to-right meaning
            want = {"+": want + env[n], "-": want - env[n], "*": want * env[n],
                    "/": want / env[n]}[s]
        e = parse_expression(text, set(names))
        assert evaluate_numpy(e, env) == pytest.approx(want, rel=1e-9, abs=1e-9), text
        assert _depth(e.tree) <= max(k, 2) if k <= BALANCE_CHAIN else \
            _depth(e.tree) <= math.ceil(math.log2(k)) + 2
        numbers = f"{env[names[0]]!r}" + "".join(f" {s} {env[n]!r}"
                                                  for s, n in zip(signs, names[1:]))
        const = parse_expression(numbers, set())  # folded to one number, the same value
        assert const.tree[0] == "num" and const.tree[1] == pytest.approx(want, rel=1e-9)


def test_short_chains_are_lowered_as_written():
    """Up to BALANCE_CHAIN operands the tree is the left-to-right one (generated code of
    existing specs does not change)."""
    e = parse_expression("a - b + c - d", {"a", "b", "c", "d"})
    assert e.tree == ("bin", "-", ("bin", "+", ("bin", "-", ("sym", "a"), ("sym", "b")),
                                   ("sym", "c")), ("sym", "d"))


def test_deep_nesting_and_size_limits_say_what_they_count():
    with pytest.raises(ExpressionError, match="operations nested deeper than 60 levels"):
        parse_expression("-" * 70 + "t", {"t"})
    with pytest.raises(ExpressionError, match="more than 2000 parts"):
        parse_expression("-".join(["t"] * 1300), {"t"})


def test_unknown_symbol_lists_only_allowed_symbols():
    with pytest.raises(ExpressionError) as err:
        parse_expression("q + x1", {"x1", "t"})
    assert str(err.value).endswith("(allowed: t, x1, pi)")
    assert err.value.symbol == "q"


# ------------------------------------------------------------ 8. exit codes

def test_long_literal_abbreviated():
    msg = SpecError(("reference",), f"the number {abbreviate('9' * 4000)} is too large", 3,
                    "s.yaml").one_line()
    assert "9" * 21 not in msg and "(4000 characters)" in msg and len(msg) < 120
    assert quoted("x" * 10) == "'xxxxxxxxxx'"
    assert quoted("x" * 100) == "'xxxxxxxxxxxxxxxxxxxx'…(100 characters)"
    # any over-long token of a design message is abbreviated too
    assert "(300 characters)" in SpecError((), "radius " + "6" * 300).one_line()


def test_a_numerical_failure_without_extreme_numbers_is_a_bug(tmp_path, monkeypatch):
    import dcarc_gen.design as design_pkg

    def broken(spec, options=None):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(design_pkg, "design", broken)
    _, res = _check(tmp_path, BASE)
    assert res.exit_code == 3
    assert "internal error (ZeroDivisionError)" in res.stderr and "report" in res.stderr


def test_a_singular_matrix_from_an_extreme_number_names_that_field(tmp_path, monkeypatch):
    import numpy as np

    import dcarc_gen.design as design_pkg

    def singular(spec, options=None):
        raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.setattr(design_pkg, "design", singular)
    text = BASE.replace("epsilon: 0.01", "epsilon: 1.0e-12")
    p, res = _check(tmp_path, text)
    assert res.exit_code == 2, res.output
    assert _one_error_line(res) == (
        f"error: {p}:{_line_of(text, 'epsilon:')}: controller.epsilon: the computation meets "
        "a singular or ill-conditioned matrix with this value (1e-12); check the number and "
        "its unit")


def test_extreme_number_inside_an_expression_is_named(tmp_path, monkeypatch):
    import dcarc_gen.design as design_pkg

    def overflow(spec, options=None):
        raise OverflowError("(34, 'Numerical result out of range')")

    monkeypatch.setattr(design_pkg, "design", overflow)
    text = BASE.replace('delta: 0.2', 'delta: "0.2 + 1e-300*x1"')
    p, res = _check(tmp_path, text)
    assert res.exit_code == 2
    assert f"{p}:{_line_of(text, 'delta:')}: plant.delta: the computation overflows" in \
        _one_error_line(res)


def _generate(tmp_path, out) -> tuple[int, str]:
    res = CliRunner().invoke(main, ["generate", str(_spec(tmp_path, BASE)), "-o", str(out)])
    return res.exit_code, res.stderr


def test_output_under_a_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    code, err = _generate(tmp_path, f)
    assert code == 2 and err.strip() == f"error: {f}: it is not a folder (-o/--out)"
    code, err = _generate(tmp_path, f / "sub")
    assert code == 2 and err.strip() == f"error: {f / 'sub'}: {f} is not a folder (-o/--out)"
    assert f.read_text() == "x"


def test_output_with_an_over_long_name(tmp_path):
    out = tmp_path / ("a" * 300) / "x"
    code, err = _generate(tmp_path, out)
    assert code == 2, err
    assert err.strip() == (f"error: {tmp_path}/{'a' * 20}…(300 characters)/x: a name in this "
                           "path is longer than 255 bytes (-o/--out)")


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="needs a POSIX user whom file permissions bind (not root)")
def test_output_in_a_read_only_folder(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        code, err = _generate(tmp_path, ro / "out")
    finally:
        ro.chmod(0o755)
    assert code == 2 and err.strip() == f"error: {ro / 'out'}: {ro} is not writable (-o/--out)"


def test_output_in_a_read_only_folder_any_user(tmp_path, monkeypatch):
    """The same refusal with the permission check answering as for a normal user."""
    real = os.access
    ro = tmp_path / "ro"
    ro.mkdir()
    monkeypatch.setattr(os, "access", lambda p, mode: False if Path(p) == ro else real(p, mode))
    code, err = _generate(tmp_path, ro / "out")
    assert code == 2 and err.strip() == f"error: {ro / 'out'}: {ro} is not writable (-o/--out)"
    assert list(ro.iterdir()) == []


def test_a_write_that_fails_anyway_is_exit_2_naming_the_path(tmp_path, monkeypatch):
    """The folder passed the checks but the file system refuses (full, read-only mount)."""
    from dcarc_gen.codegen import folder

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(tmp_path / "out" / ".x"))

    monkeypatch.setattr(folder, "_mkdir_unique", refuse)
    code, err = _generate(tmp_path, tmp_path / "out")
    assert code == 2
    assert err.strip() == f"error: {tmp_path / 'out' / '.x'}: Permission denied"


def test_simulate_out_under_a_file_refused_before_simulating(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    t0 = time.perf_counter()
    res = CliRunner().invoke(main, ["simulate", str(_spec(tmp_path, BASE)), "--backend",
                                    "python", "--out", str(f / "runs")])
    assert res.exit_code == 2
    assert _one_error_line(res) == f"error: {f / 'runs'}: {f} is not a folder (--out)"
    assert time.perf_counter() - t0 < 20


def test_tune_output_that_is_a_folder(tmp_path):
    res = CliRunner().invoke(main, ["tune", str(_spec(tmp_path, BASE)), "--accuracy", "0.1",
                                    "-o", str(tmp_path)])
    assert res.exit_code == 2
    assert _one_error_line(res) == (f"error: {tmp_path}: is a folder; -o/--out names the "
                                    "file to write")


def test_json_check_of_a_spec_with_scenarios(tmp_path):
    text = BASE + "scenarios:\n  - name: step\n    theta: {b: 1.0, fc: 0.5}\n"
    _, res = _check(tmp_path, text, "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["name"] == "motor"
