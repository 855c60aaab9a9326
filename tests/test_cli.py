"""The check / schema / examples commands on the bundled examples."""

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from dcarc_gen.cli import main

JSON_KEYS = ["name", "n", "n_c", "n_p", "parameters", "theta_min", "theta_max", "theta0",
             "gamma", "L_xi", "A_c", "B_c", "C_c", "A_xi", "B_xi", "C_xi", "C_e", "Q_xi",
             "P_xi", "lambda_min_Q", "lambda_max_P", "k0", "k_xi", "epsilon", "lambda_V",
             "final_bound", "poles", "sample_time"]


def test_check_text(example_path):
    res = CliRunner().invoke(main, ["check", str(example_path)])
    assert res.exit_code == 0, res.output
    for word in ("design report", "λ_V", "Sampled loop", "Guarantee: "):
        assert word in res.output
    if "input_dynamics" in example_path.read_text():
        # [55] is impractical: the examples use a gain the loop bears, and say so
        assert "Guarantee: NOT CERTIFIED" in res.output and "[55] requires" in res.output
    else:
        assert "Guarantee: CERTIFIED" in res.output


def test_check_json(example_path):
    res = CliRunner().invoke(main, ["check", "--json", str(example_path)])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    for key in JSON_KEYS:
        assert key in d, key
    n, nc = d["n"], d["n_c"]
    m = n - 1 + nc
    assert np.array(d["A_xi"]).reshape(m, m).shape == (m, m)
    assert len(d["L_xi"]) == n
    assert len(d["theta0"]) == d["n_p"] == len(d["parameters"])
    # consistency that a reader can re-check from the JSON alone
    if m:
        A, P, Q = (np.array(d[k], dtype=float) for k in ("A_xi", "P_xi", "Q_xi"))
        assert np.linalg.norm(A.T @ P + P @ A + Q) < 1e-9 * np.linalg.norm(Q)
        eig = np.sort_complex(np.linalg.eigvals(A))
        poles = np.sort_complex(np.array([complex(*p) for p in d["poles"]]))
        assert np.allclose(eig, poles)
        # with an unknown inertia the ξ term is 2k_ξ/θ_0,max (theory §10)
        top = d["inertia"]["max"] if d["inertia"] else 1.0
        lam = min((d["lambda_min_Q"] - d["k0"]) / d["lambda_max_P"], 2 * d["k_xi"] / top)
        if d["backstepping"]:
            b = d["backstepping"]
            lam = min((d["lambda_min_Q"] - d["k0"] - 2 * b["d2"]) / d["lambda_max_P"],
                      2 * (d["k_xi"] - b["d_xi"]), 2 * b["g_u"])
    else:
        assert d["lambda_min_Q"] is None
        lam = 2 * d["k_xi"] / (d["inertia"]["max"] if d["inertia"] else 1.0)
    assert d["lambda_V"] == pytest.approx(lam)
    assert d["final_bound"] == pytest.approx(d["epsilon_V"] / lam)


def test_check_is_deterministic(example_path):
    a = CliRunner().invoke(main, ["check", "--json", str(example_path)]).output
    b = CliRunner().invoke(main, ["check", "--json", str(example_path)]).output
    assert a == b


def test_example_by_name_and_listing(tmp_path):
    res = CliRunner().invoke(main, ["examples"])
    assert res.exit_code == 0
    assert "linear_motor" in res.output
    res = CliRunner().invoke(main, ["check", "linear_motor"])
    assert res.exit_code == 0
    res = CliRunner().invoke(main, ["examples", "--copy", str(tmp_path)])
    assert (tmp_path / "linear_motor.yaml").is_file()
    res = CliRunner().invoke(main, ["check", "no_such_example"])
    assert res.exit_code == 2
    assert "no such file" in res.output


def test_schema_describes_the_spec():
    res = CliRunner().invoke(main, ["schema"])
    assert res.exit_code == 0
    schema = json.loads(res.output)
    assert set(schema["required"]) >= {"name", "plant", "reference", "domain", "controller"}
    ctrl = schema["$defs"]["Controller"]["properties"]
    for key in ("law", "sample_time", "poles", "compensator", "Q_xi", "k0", "k_xi",
                "epsilon", "robust_term", "gamma", "k_s1", "delta_phi"):
        assert key in ctrl and ctrl[key].get("description"), key


def test_schema_accepts_the_examples(example_path):
    """The examples validate against the printed JSON Schema (if jsonschema is present)."""
    jsonschema = pytest.importorskip("jsonschema")
    from dcarc_gen.spec import json_schema
    from dcarc_gen.spec.yaml_source import load_yaml_file

    data, _ = load_yaml_file(example_path)
    jsonschema.validate(data, json_schema())


@pytest.mark.parametrize("name", ["linear_motor", "linear_motor_force"])
def test_design_report_doc_lists_every_json_key(name):
    """docs/design-report.md names every key `check --json` prints (top level, gains, stage)."""
    res = CliRunner().invoke(main, ["check", "--json", name])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    doc = (Path(__file__).resolve().parent.parent / "docs" / "design-report.md").read_text()
    keys = set(data) | set(data["gains"]) | set(data["backstepping"] or {})
    missing = sorted(k for k in keys if f"`{k}`" not in doc)
    assert not missing, missing


def test_demo_generates_compiles_simulates_and_reports(tmp_path):
    """`dcarc-gen demo`: the C, the report with plots, and a summary whose tracking error
    is within the design's guarantee (checked against the report's own results.json);
    a second run into the same folder works (regeneration keeps the folder)."""
    import re

    out = tmp_path / "demo"
    for _ in range(2):
        res = CliRunner().invoke(main, ["demo", "--out", str(out)])
        assert res.exit_code == 0, res.output
    assert (out / "linear_motor" / "dcarc_linear_motor.h").is_file()
    assert any(p.suffix == ".png" for p in (out / "report").iterdir())
    results = json.loads((out / "report" / "results.json").read_text())
    guarantee = float(re.search(r"guaranteed final \|e_1\| <= ([0-9.e+-]+)", res.output)[1])
    assert guarantee == pytest.approx(results["guaranteed_final_abs_e1"], rel=1e-2)
    printed = [float(v) for v in re.findall(r"after the transient ([0-9.e+-]+)", res.output)]
    assert len(printed) == len(results["runs"]) >= 1
    assert all(v <= guarantee for v in printed)
    assert "PASS" in res.output and "report.md" in res.output
