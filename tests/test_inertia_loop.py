"""Acceptance (issue 18): an unknown inertia downstream of the design (theory §10).

A known inertia (min = max = 1) reproduces the unit-gain design (report numbers,
and the generated C bit for bit up to the extra entry of theta_hat); the
sampled-loop check divides the loop gain by θ_0,min, and a light load is the
critical case in closed loop; closed-loop runs of the bundled example keep V
(with the true θ_0) below the Theorem 3 bound at both ends of the mass box; with
Δ = 0 θ̂_0 converges to the true mass and e_1 to 0; both simulation backends,
the off-line table, Monte Carlo and tune handle θ_0.
"""

import copy

import numpy as np
import pytest
from helpers import ROOT, base_spec, design_of, generate_into, import_wrapper, to_yaml

from dcarc_gen.design.report import design_json
from dcarc_gen.errors import SpecError
from dcarc_gen.spec import load_spec, load_spec_text
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import simulate
from dcarc_gen.verify.harness import run_one
from dcarc_gen.verify.scenarios import resolve

EXAMPLE = ROOT / "examples" / "linear_motor_mass.yaml"
TRUE = {"B": 0.2, "Asc": 0.12, "Ars": 0.01, "Arc": -0.01, "d": 0.05}
# what only the parameter vector changes: its length, names, box, rates, and the
# certificate's line on the inertia
ONLY_PARAMETERS = {"n_p", "parameters", "theta_min", "theta_max", "theta0", "gamma",
                   "certificate", "inertia"}
UNIT_VARIANTS = [(2, "integral", "dcarc"), (3, "none", "arc"), (1, "integral", "drc"),
                 (2, "none", "dcarc")]


def _unit_pair(n, comp, law):
    plain = base_spec(n, comp, law=law)
    unit = copy.deepcopy(plain)
    unit["plant"]["inertia"] = {"min": 1.0, "max": 1.0}
    return plain, unit


@pytest.fixture(scope="module")
def example():
    from dcarc_gen.design import design
    return design(load_spec(EXAMPLE))


@pytest.mark.parametrize("variant", UNIT_VARIANTS, ids=["-".join(map(str, v))
                                                        for v in UNIT_VARIANTS])
def test_unit_inertia_reproduces_report(variant):
    plain, unit = (design_of(s) for s in _unit_pair(*variant))
    a, b = design_json(plain), design_json(unit)
    assert set(a) | {"inertia"} == set(b)
    different = {k for k in a if a[k] != b[k]}
    assert different <= ONLY_PARAMETERS, different
    assert b["parameters"] == ["M"] + a["parameters"]
    assert b["theta_min"][1:] == a["theta_min"] and b["theta_min"][0] == 1.0
    assert [x for x in b["certificate"] if not x.startswith("unknown inertia")] == \
        a["certificate"]
    assert plain.e1_final_bound == unit.e1_final_bound
    assert plain.gains == unit.gains


@pytest.mark.parametrize("variant", [UNIT_VARIANTS[0],
                                     pytest.param(UNIT_VARIANTS[1], marks=pytest.mark.slow)],
                         ids=["-".join(map(str, v)) for v in UNIT_VARIANTS[:2]])
def test_unit_inertia_reproduces_c(variant, tmp_path):
    """The compiled controllers give the same u and θ̂ to the last bit."""
    ctl = []
    for k, data in enumerate(_unit_pair(*variant)):
        path = tmp_path / f"s{k}.yaml"
        path.write_text(to_yaml(data))
        d, folder = generate_into(path, tmp_path / f"out{k}")
        mod = import_wrapper(folder)
        ctl.append((d, mod.Controller()))
    (da, a), (db, b) = ctl
    assert db.n_p == da.n_p + 1
    assert b.init(np.zeros(db.n), b.reference(0.0)) == a.init(np.zeros(da.n), a.reference(0.0))
    assert b.theta_hat[0] == 1.0
    rng = np.random.default_rng(18)
    for _ in range(300):
        t, x = rng.uniform(0, 10), rng.uniform(-1, 1, da.n)
        yd = rng.uniform(-1, 1, da.n + 1)
        th, xc = rng.uniform(da.theta_min, da.theta_max), rng.uniform(-0.5, 0.5, da.n_c)
        a.theta_hat, a.xc = th, xc
        b.theta_hat, b.xc = np.r_[1.0, th], xc
        ua, ub = a.step(t, x, yd), b.step(t, x, yd)
        assert ua == ub
        assert np.array_equal(b.theta_hat[1:], a.theta_hat) and b.theta_hat[0] == 1.0
        assert np.array_equal(b.xc, a.xc)


def test_loop_gain_is_divided_by_the_smallest_inertia():
    data = base_spec(2, "integral")
    data["plant"]["inertia"] = {"min": 0.5, "max": 2.0}
    d = design_of(data)
    T = d.sample_time
    assert d.gains.gain_T == pytest.approx(d.gains.gain_total[1] * T / 0.5, rel=1e-15)
    assert d.gains.gain_T_upper == pytest.approx(d.gains.gain_total_upper * T / 0.5, rel=1e-15)
    # the loop of the design at θ_0 = 1 is the unit-gain loop; a lighter one is faster
    from dcarc_gen.design import inertia
    unit = inertia.sampled_loop(d.lin, T, 1.0, 1.0)
    assert np.allclose(unit.M0, d.loop.M0, rtol=0, atol=1e-15)
    assert np.allclose(unit.M1, d.loop.M1, rtol=0, atol=1e-15)


def _hot_spec(enforce: bool) -> str:
    """The example with an explicit k_s1 = 150 N·s/m: (total gain)·T / M_min ≈ 3.1 but
    (total gain)·T / M_max ≈ 0.9 at 2 kHz."""
    text = EXAMPLE.read_text()
    assert "  k_s1: auto" in text
    text = text.replace("  k_s1: auto", "  k_s1: 150")
    if not enforce:
        text = text.replace("controller:\n", "controller:\n  limits: {enforce: false}\n", 1)
    return text


def test_light_load_is_refused():
    with pytest.raises(SpecError) as exc:
        from dcarc_gen.design import design
        design(load_spec_text(_hot_spec(True), "hot.yaml"))
    text = str(exc.value)
    assert "× T / M_min = " in text
    gT = float(text.split("× T / M_min = ")[1].split()[0])
    assert gT > 2 and gT * 0.025 / 0.085 < 1   # light: refused; heavy: would be bearable


def test_light_load_is_the_critical_case():
    """The refused design diverges with the lightest mass and is fine with the heaviest."""
    from dcarc_gen.design import design
    d = design(load_spec_text(_hot_spec(False), "hot.yaml"))
    assert not d.certified
    runs = {}
    for M in (0.025, 0.085):
        sc = Scenario(name="hot", theta={"M": M, **TRUE}, duration=0.5, substeps=4)
        _, log, _ = run_one(d, sc)
        e1 = log.x[-200:, 0] - 0.1 * (1 - np.cos(4 * np.pi * log.t[-200:]))
        runs[M] = np.max(np.abs(e1))
    assert runs[0.085] < 1e-3
    assert not runs[0.025] < 1e-1   # diverged (or NaN)


@pytest.mark.parametrize("M", [0.025, 0.085])
def test_V_below_theorem_3_bound_at_box_ends(example, M):
    sc = Scenario(name="ends", theta={"M": M, **TRUE}, delta="random", duration=2.0,
                  initial_error=0.005, seed=3, substeps=4)
    rs, log, r = run_one(example, sc)
    assert rs.theta[0] == M
    assert r.metrics["error_codes"] == 0
    assert 0 < r.metrics["V_over_bound_max"] <= 1.0
    assert r.metrics["max_Delta_over_delta"] > 0.3   # the run did have a Δ


@pytest.mark.parametrize("M", [0.0, -0.05])
def test_a_true_mass_outside_the_box_is_an_invalid_scenario(example, M):
    """M = 0 (no Lyapunov weight at all) or M < 0 is reported as an invalid scenario,
    not an internal error."""
    sc = Scenario(name="bad-mass", theta={"M": M, **TRUE}, duration=0.01)
    rs, log, r = run_one(example, sc)
    assert not r.valid_scenario
    assert any("outside Ω_θ" in v for v in r.violations), r.violations


def test_mass_estimate_converges(example):
    """Δ = 0 and the reference's acceleration (persistent for θ_0): θ̂_0 within 5 % of the
    true mass after 2 s (4 periods; ~2 % after 1 s in this run) and e_1 → 0."""
    M = 0.03
    sc = Scenario(name="pe", theta={"M": M, **TRUE}, delta=0.0, duration=3.0,
                  initial_error=0.005, substeps=4)
    rs, log, r = run_one(example, sc)
    assert abs(log.theta_hat[0, 0] - M) / M > 0.5           # started far away (0.055)
    later = log.t >= 2.0
    assert np.max(np.abs(log.theta_hat[later, 0] - M)) / M < 0.05
    e1 = np.abs(log.x[:, 0] - 0.1 * (1 - np.cos(4 * np.pi * log.t)))
    assert np.max(e1[log.t >= 2.5]) < 0.02 * np.max(e1)
    assert r.passed, r.checks


def test_backends_agree(example):
    sc = Scenario(name="b", theta={"M": 0.04, **TRUE}, delta="random", duration=0.2,
                  noise={"x2": 1e-3}, initial_error=0.002, substeps=4)
    rs = resolve(sc, example)
    c, py = simulate.run(example, rs, "c"), simulate.run(example, rs, "python")
    assert np.allclose(c.x, py.x, rtol=1e-9, atol=1e-12)
    assert np.allclose(c.theta_hat, py.theta_hat, rtol=1e-9, atol=1e-12)
    assert np.ptp(c.theta_hat[:, 0]) > 0   # θ̂_0 moved


def test_true_plant_divides_by_the_true_mass(example):
    f = simulate.plant_function(example, 0.0)
    x, u = np.array([0.01, 0.3]), 0.7
    theta = np.array([0.04, 0.2, 0.12, 0.01, -0.01, 0.05])
    xdot = np.array(f(0.0, x, u, theta, np.zeros(simulate.N_PD))[0]).ravel()
    force = (u - 0.2 * 0.3 - 0.12 * np.tanh(0.3 / 0.1) + 0.01 * np.sin(2 * np.pi * 0.01 / 0.06)
             - 0.01 * np.cos(2 * np.pi * 0.01 / 0.06) + 0.05)
    assert xdot == pytest.approx([0.3, force / 0.04], rel=1e-12)


def test_table_law_matches_online(example):
    """--table: the table row holds ψ_d = [−y_d^(n); φ_d] and step_k from it equals step."""
    from dcarc_gen.codegen.render import table_values
    table = table_values(example, 0.5)
    assert table.shape[1] == example.nyd + example.n_p
    yd = np.array(example.functions["reference"](0.1)).ravel()
    k = round(0.1 / example.sample_time)
    assert table[k, example.nyd] == pytest.approx(-yd[example.n], rel=1e-12)
    on = simulate.PythonController(example)
    tab = simulate.PythonController(example, table_end=0.5)
    x0 = np.array([0.0, 0.0])
    for ctl in (on, tab):
        assert ctl.init(x0, on.reference(0.0)) == 0
    for k in range(1, 400, 7):
        x = np.array([0.05 * np.sin(k), 0.3 * np.cos(k)])
        c1, u1 = on.step_k(k, x)
        c2, u2 = tab.step_k(k, x)
        assert c1 == c2 == 0 and u1 == pytest.approx(u2, rel=1e-12, abs=1e-12)
        assert np.allclose(on.theta_hat, tab.theta_hat, rtol=1e-12, atol=1e-15)


def test_monte_carlo_samples_the_mass(example):
    thetas = [resolve(Scenario(name="mc", theta="random"), example, i).theta[0]
              for i in range(40)]
    assert min(thetas) >= 0.025 and max(thetas) <= 0.085
    assert np.ptp(thetas) > 0.03
    from dcarc_gen.verify.harness import monte_carlo
    out = monte_carlo(example, runs=3, duration=0.3, jobs=1, progress=False)
    assert all(r.passed for r in out.results), out.text


@pytest.mark.slow
def test_tune_keeps_the_mass_box(tmp_path):
    from dcarc_gen.tune import tune
    spec = load_spec(EXAMPLE)
    res = tune(spec, accuracy=0.05, maxiter=1, popsize=3, progress=False)
    assert res.spec.plant.inertia == spec.plant.inertia
    assert res.best.margins and np.isfinite(res.best.gain)
