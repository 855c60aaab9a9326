"""python-control interop: G_ξ as a transfer function, the compiled controller and the
sampled plant as discrete-time systems whose interconnection is the tool's closed loop."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from helpers import ROOT

import dcarc_gen
from dcarc_gen.api.interop import resolved
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import plots

ct = pytest.importorskip("control")

EXAMPLES = sorted(p.stem for p in (ROOT / "examples").glob("*.yaml"))


def paper_g_xi(d, s: complex) -> complex:
    """G_ξ(s) = 1 / (s^(n−1) + l_{n−1} s^(n−2) + … + l_1 + C_c (sI − A_c)⁻¹ B_c) [26],
    from the report's L_ξ = [l_1 … l_{n−1}, 1] and compensator."""
    poly = sum(c * s ** i for i, c in enumerate(d.L_xi))
    gc = 0.0
    if d.n_c:
        gc = (d.C_c @ np.linalg.solve(s * np.eye(d.n_c) - d.A_c, d.B_c)).item()
    return 1.0 / (poly + gc)


@pytest.mark.parametrize("name", EXAMPLES)
def test_sliding_tf_is_g_xi_of_26(name):
    d = dcarc_gen.design(name)
    G = d.sliding_tf()
    assert isinstance(G, ct.TransferFunction) and G.isctime()
    assert G.input_labels == ["xi"] and G.output_labels == ["e1"]
    # its poles are the design's (eig A_ξ), and it is the state-space form of [29] too
    assert np.allclose(np.sort_complex(G.poles()), np.sort_complex(d.poles))
    D = 1.0 if d.n == 1 else 0.0  # n = 1: e_1 = ξ − C_c x_c
    for w in (0.1, 3.0, 40.0, 700.0):
        s = 1j * w
        want = paper_g_xi(d, s)
        assert complex(G(s)) == pytest.approx(want, rel=1e-9)
        if d.A_xi.size:
            ss = (d.C_xi @ np.linalg.solve(s * np.eye(len(d.A_xi)) - d.A_xi, d.B_xi)).item()
        else:
            ss = 0.0
        assert ss + D == pytest.approx(want, rel=1e-9)
        assert complex(plots.sliding_response(d.core, [w])[0]) == pytest.approx(want, rel=1e-9)


def test_the_report_has_a_bode_plot_of_g_xi(tmp_path):
    d = dcarc_gen.design("third_order_integral")
    path = plots.sliding_bode(d.core, tmp_path / "bode.png")
    from PIL import Image

    meta = Image.open(path).text
    assert "G_ξ(s) [26]" in meta["Title"] and "magnitude [dB]" in meta["Description"]
    # the magnitude it plots is python-control's
    w = np.array([1.0, 10.0, 100.0])
    mag = ct.frequency_response(d.sliding_tf(), w).magnitude.ravel()
    assert np.allclose(np.abs(plots.sliding_response(d.core, w)), mag, rtol=1e-9)


def c_reference(c, t):
    return c.reference(t)


def _closed_loop(d, driver, sc, steps):
    """The interconnection of the compiled controller and the sampled plant, run by
    python-control over ``steps`` samples."""
    x0 = dcarc_gen.initial_state(d, sc)
    core, _ = resolved(d, sc)  # over an envelope the scenario brings the trajectory
    reference = (c_reference if d.core.model.envelope is None else
                 lambda c, t: np.array(core.functions["reference"](t), dtype=float).ravel())
    c = driver.Controller()
    c.init(x0, reference(c, 0.0))
    ctrl, plant = c.to_iosystem(), dcarc_gen.plant_iosystem(d, sc)
    assert ctrl.isdtime(strict=True) and ctrl.dt == d.sample_time == plant.dt
    assert ctrl.nstates == d.n_p + d.n_c and ctrl.ninputs == d.nx + d.nyd
    assert ctrl.output_labels == plant.input_labels == [driver.COMMAND]
    states = ["plant." + s for s in plant.output_labels]
    loop = ct.interconnect([plant, ctrl], inplist=[f"controller.yd[{i}]" for i in range(d.nyd)],
                           outlist=[*states, f"controller.{driver.COMMAND}"])
    T = np.arange(steps + 1) * d.sample_time
    yd = np.array([reference(c, t) for t in T]).T
    resp = ct.input_output_response(loop, T, yd, X0=np.concatenate([x0, c.iostate]))
    n = len(states)
    return resp.outputs[:n].T, resp.outputs[n][:steps], resp.states[n:n + d.n_p].T


@pytest.mark.parametrize("name", ["linear_motor",
                                  pytest.param("third_order_integral", marks=pytest.mark.slow),
                                  pytest.param("linear_motor_force", marks=pytest.mark.slow),
                                  pytest.param("linear_motor_mass", marks=pytest.mark.slow),
                                  pytest.param("linear_motor_envelope", marks=pytest.mark.slow)])
def test_interconnection_is_the_tools_closed_loop(name, tmp_path):
    """control.interconnect(plant_iosystem, Controller.to_iosystem()) reproduces
    `simulate`'s C run (true θ, random Δ, the same RK4) to 1e-9 (linear_motor_force:
    with input dynamics, the actuator state measured; linear_motor_mass: an unknown
    inertia; linear_motor_envelope: a scenario's trajectory inside an envelope)."""
    d = dcarc_gen.design(name)
    driver = dcarc_gen.load_driver(dcarc_gen.generate(d, tmp_path))
    sc = Scenario(name="loop", theta="random", delta="random", duration=0.1,
                  initial_error=0.01, seed=4)
    if d.core.model.envelope is not None:  # the example's own trajectory inside the envelope
        sc = sc.model_copy(update={"reference": d.spec.scenarios[0].reference})
    run = dcarc_gen.simulate(d, [sc])["loop"]
    assert np.all(run.codes == 0)
    x, u, th = _closed_loop(d, driver, sc, run.u.size)
    assert np.max(np.abs(x - run.x)) <= 1e-9 * max(1.0, np.max(np.abs(run.x)))
    assert np.max(np.abs(u - run.u)) <= 1e-9 * max(1.0, np.max(np.abs(run.u)))
    assert np.max(np.abs(th - run.theta_hat)) <= 1e-9
    assert np.max(np.abs(run.e[:, 0])) > 1e-4  # the loop did something to match


def test_to_iosystem_needs_init_and_reports_status(tmp_path):
    d = dcarc_gen.design("first_order")
    driver = dcarc_gen.load_driver(dcarc_gen.generate(d, tmp_path))
    c = driver.Controller()
    with pytest.raises(RuntimeError, match="init"):
        c.to_iosystem()
    c.init([0.0], c.reference(0.0))
    sys_ = c.to_iosystem()
    z = c.iostate
    yd = c.reference(0.0)
    u = sys_.output(0.0, z, np.concatenate([[0.01], yd]))
    assert u.shape == (1,) and u[0] == pytest.approx(c.step(0.0, [0.01], yd))
    assert np.allclose(sys_.dynamics(0.0, z, np.concatenate([[0.01], yd])), c.iostate)
    bad = np.concatenate([[np.nan], yd])
    assert np.isnan(sys_.output(0.0, z, bad)[0])  # a first guess python-control may try
    with pytest.raises(driver.DcarcError) as err:
        sys_.dynamics(0.0, z, bad)
    assert err.value.status == "ERR_INPUT"


def test_core_works_without_python_control_and_names_the_extra(tmp_path):
    """With `control` not importable: design, generate and simulate work; the interop
    raises an ImportError that names the extra."""
    code = f"""
import sys
sys.modules["control"] = None  # import control fails
import dcarc_gen
d = dcarc_gen.design("first_order")
folder = dcarc_gen.generate(d, {str(tmp_path)!r})
assert dcarc_gen.simulate(d, [{{"name": "a", "duration": 0.05}}]).passed
for f in (d.sliding_tf, lambda: dcarc_gen.plant_iosystem(d),
          lambda: _driver(folder).to_iosystem()):
    try:
        f()
    except ImportError as exc:
        assert "dcarc-gen[control]" in str(exc), exc
    else:
        raise AssertionError("no ImportError")
print("ok")
"""
    code = code.replace("_driver(folder)", "(lambda c: (c.init([0.0], c.reference(0.0)), c)[1])("
                        "dcarc_gen.load_driver(folder).Controller())")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "ok"


def test_one_sample_is_the_simulations_substeps():
    """plant_iosystem's one call a sample is the loop of RK4 substeps the Python backend
    takes, number for number."""
    from dcarc_gen.api.interop import sample_function
    from dcarc_gen.codegen.cprinter import prepare
    from dcarc_gen.verify.simulate import plant_function, rk4_function

    d = dcarc_gen.design("pendulum_actuator")
    rk4 = rk4_function(plant_function(d.core, "0.01*sin(3*t)"))
    step, sample = prepare(rk4), prepare(sample_function(rk4, d.sample_time, 7))
    rng = np.random.default_rng(1)
    h = d.sample_time / 7
    for _ in range(20):
        t, u = rng.uniform(0, 5), rng.uniform(-1, 1)
        x = rng.uniform(-0.1, 0.1, d.nx)
        th = rng.uniform(d.theta_min, d.theta_max)
        pd = rng.uniform(0, 1, rk4.size1_in(4))
        want = x
        for j in range(7):
            want = np.array(step(t + j * h, want, u, th, pd, h)).ravel()
        assert np.array_equal(np.array(sample(t, x, u, th, pd)).ravel(), want)
