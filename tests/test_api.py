"""The Python API (docs/api.md): its examples run as doctests, its results are the CLI's."""

from __future__ import annotations

import doctest
import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import dcarc_gen
from dcarc_gen import api
from dcarc_gen.cli import main

ROOT = Path(__file__).resolve().parent.parent
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def doc_examples(path: Path) -> doctest.DocTest:
    """The ``>>>`` examples of a Markdown file's ```python blocks, as one doctest (shared
    names, in order; the text outside the blocks blanked, so failures name file lines)."""
    text = path.read_text(encoding="utf-8")
    lines = [""] * (text.count("\n") + 1)
    for m in FENCE.finditer(text):
        start = text.count("\n", 0, m.start(1))
        for i, line in enumerate(m.group(1).split("\n")):
            lines[start + i] = line
    return doctest.DocTestParser().get_doctest("\n".join(lines), {}, path.name, str(path), 0)


def run_doctest(test: doctest.DocTest) -> None:
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_docs_api_examples_run(tmp_path, monkeypatch):
    pytest.importorskip("control")
    monkeypatch.chdir(tmp_path)
    test = doc_examples(ROOT / "docs" / "api.md")
    assert len(test.examples) > 30
    run_doctest(test)


@pytest.mark.parametrize("module", ["dcarc_gen.api", "dcarc_gen.api.steps",
                                    "dcarc_gen.api.interop", "dcarc_gen.api.design"])
def test_docstring_examples_run(module, tmp_path, monkeypatch):
    import importlib

    monkeypatch.chdir(tmp_path)
    mod = importlib.import_module(module)
    finder = doctest.DocTestFinder()
    tests = [t for t in finder.find(mod) if t.examples]
    assert tests, f"{module} has no examples"
    for t in tests:
        run_doctest(t)


def test_every_api_function_has_a_numpydoc_docstring():
    for name in api.__all__:
        obj = getattr(api, name)
        doc = obj.__doc__ or ""
        assert doc.strip(), name
        if callable(obj) and not isinstance(obj, type) and name not in ("spec_path",):
            assert "Parameters\n    ----------" in doc or "Examples\n    --------" in doc, name


def test_the_package_exports_the_api():
    assert set(dcarc_gen.API_NAMES) == set(api.__all__) - {"spec_path"}
    for name in dcarc_gen.API_NAMES:
        assert name in dir(dcarc_gen)
    assert dcarc_gen.load_spec is api.load_spec
    # design and tune are stage modules too: calling them calls the API
    import importlib

    importlib.import_module("dcarc_gen.design.pipeline")
    importlib.import_module("dcarc_gen.tune")
    assert callable(dcarc_gen.design) and callable(dcarc_gen.tune)
    assert dcarc_gen.design.pipeline.design is dcarc_gen.design.design
    with pytest.raises(AttributeError):
        dcarc_gen.no_such_name  # noqa: B018


def test_design_attributes_are_the_report_numbers():
    """Every number of the API's Design is the one `check --json` prints."""
    d = dcarc_gen.design("linear_motor_force")
    js = json.loads(CliRunner().invoke(main, ["check", "--json", "linear_motor_force"]).output)
    for key in ("name", "law", "n", "n_c", "n_p", "nx", "nyd", "sample_time", "k0", "k_xi",
                "epsilon", "lambda_V", "epsilon_V", "final_bound", "e1_final_bound",
                "certified", "certificate", "warnings"):
        value = getattr(d, key)
        want = js[key]
        if isinstance(value, tuple):
            value = list(value)
        assert value == pytest.approx(want) if isinstance(want, float) else value == want, key
    for key in ("theta_min", "theta_max", "theta0", "gamma", "L_xi", "A_xi", "B_xi", "C_xi",
                "C_e", "Q_xi", "P_xi"):
        assert np.allclose(getattr(d, key), np.array(js[key], dtype=float)), key
    assert d.parameters == tuple(js["parameters"]) and d.states == tuple(js["states"])
    assert np.allclose([[z.real, z.imag] for z in d.poles], js["poles"])
    assert list(d.k_s1) == pytest.approx(js["gains"]["k_s1"])
    assert d.total_gain_T == pytest.approx(js["gains"]["total_gain_times_T"])
    assert d.total_gain_T_proved == pytest.approx(
        js["gains"]["proved_max"]["total_gain_times_T"])
    # V → ε_V/λ_V [38]/[56], recomputed
    assert d.final_bound == pytest.approx(d.epsilon_V / d.lambda_V)
    assert d.report() == CliRunner().invoke(main, ["check", "linear_motor_force"]).output


def test_parameters_line_up_with_their_numbers_with_an_unknown_inertia():
    """The inertia is theta_hat[0]: the names and every per-parameter array have its entry,
    as in `check --json`, and the JSON-only blocks are attributes too."""
    d = dcarc_gen.design("linear_motor_mass")
    js = json.loads(CliRunner().invoke(main, ["check", "--json", "linear_motor_mass"]).output)
    assert d.parameters == tuple(js["parameters"]) and d.parameters[0] == "M"
    assert len(d.parameters) == d.n_p == len(d.theta_min) == len(d.gamma) == len(d.theta0)
    assert d.inertia == js["inertia"] and d.inertia["min"] == 0.025
    assert dcarc_gen.design("linear_motor_envelope").reference_envelope[2] == [-15.0, 15.0]
    with pytest.raises(AttributeError):
        _ = d.no_such_number


def test_generate_is_the_cli_generate(tmp_path):
    """Same bytes from the API and from `dcarc-gen generate`, the spec copy included."""
    spec = ROOT / "examples" / "third_order_integral.yaml"
    folder = dcarc_gen.generate(dcarc_gen.design(spec), tmp_path / "api", precision="single",
                                table=0.5)
    res = CliRunner().invoke(main, ["generate", str(spec), "-o", str(tmp_path / "cli"),
                                    "--precision", "single", "--table", "0.5"])
    assert res.exit_code == 0, res.output
    cli = tmp_path / "cli" / folder.name
    files = sorted(p.name for p in folder.iterdir())
    assert files == sorted(p.name for p in cli.iterdir())
    for name in files:
        assert (folder / name).read_bytes() == (cli / name).read_bytes(), name
    assert (folder / "spec.yaml").read_bytes() == spec.read_bytes()
    with pytest.raises(ValueError, match="precision"):
        dcarc_gen.generate(dcarc_gen.design(spec), tmp_path / "x", precision="half")


def test_simulate_signals_are_the_runs(tmp_path):
    """The arrays of a Run are the run's own: e = x − x_d from the reference, u from the
    controller, and the files of `simulate --out` are written."""
    d = dcarc_gen.design("first_order")
    sim = dcarc_gen.simulate(d, [{"name": "a", "theta": "initial", "duration": 0.3,
                                  "initial_error": 0.05},
                                 {"name": "b", "theta": "random", "delta": "random",
                                  "duration": 0.3, "seed": 2}], out=tmp_path)
    assert [r.name for r in sim.runs] == ["a", "b"] and sim.passed
    a = sim["a"]
    ref = np.array([np.array(d.core.functions["reference"](t)).ravel() for t in a.t])
    assert np.allclose(a.e[:, 0], a.x[:, 0] - ref[:, 0])
    assert a.x[0, 0] == pytest.approx(ref[0, 0] + 0.05)
    assert np.all(a.codes == 0) and np.all(np.isfinite(a.u))
    assert a.metrics["max_abs_u"] == pytest.approx(np.max(np.abs(a.u)))
    for f in ("report.md", "results.json", "signals_a.npz", "a_error.png", "sliding_bode.png"):
        assert (tmp_path / f).is_file(), f
    saved = np.load(tmp_path / "signals_b.npz")
    assert np.array_equal(saved["u"], sim["b"].u)
    with pytest.raises(KeyError):
        sim["c"]


def test_simulate_scenarios_are_checked_against_the_spec():
    d = dcarc_gen.design("first_order")
    with pytest.raises(dcarc_gen.SpecError, match="not a measured state"):
        dcarc_gen.simulate(d, [{"name": "a", "noise": {"nope": 0.1}}])
    with pytest.raises(ValueError, match="compiled C"):
        dcarc_gen.simulate(d, runs=2, backend="python")


def test_monte_carlo_through_the_api():
    d = dcarc_gen.design("first_order")
    sim = dcarc_gen.simulate(d, runs=3, duration=0.2, jobs=1, seed=5)
    assert len(sim) == 3 and sim.runs[0].x is None
    e = sim.metric("max_abs_e1_after_transient")
    assert e.shape == (3,) and np.all(np.isfinite(e))
    assert "Monte Carlo: first_order, 3 runs" in sim.text


def test_compare_validates_its_options():
    d = dcarc_gen.design("first_order")
    with pytest.raises(ValueError, match="scale"):
        dcarc_gen.compare(d, gammas=[-1.0])
    with pytest.raises(ValueError, match="not a measured state"):
        dcarc_gen.compare(d, noise={"x9": 0.1})
    with pytest.raises(ValueError, match="σ must be"):
        dcarc_gen.compare(d, noise={"x1": -0.1})


def test_sample_time_note_is_a_design_note(tmp_path):
    """A sample time that looks like milliseconds: a note of the design (the CLI prints it
    as a warning)."""
    text = (ROOT / "examples" / "first_order.yaml").read_text()
    T = re.search(r"sample_time: *([0-9.e-]+)", text)[1]
    p = tmp_path / "ms.yaml"
    p.write_text(text.replace(f"sample_time: {T}", "sample_time: 2", 1))
    try:
        d = dcarc_gen.design(p)
    except dcarc_gen.SpecError as err:  # the design refuses it: the note is in the error
        assert "sample_time is in seconds" in str(err)
    else:
        assert any("sample_time is in seconds" in n for n in d.notes)


def test_missing_spec_names_the_examples():
    with pytest.raises(FileNotFoundError, match="bundled examples: .*linear_motor"):
        dcarc_gen.load_spec("no_such_spec")
