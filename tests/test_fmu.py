"""generate --fmu: an FMI 2.0 co-simulation FMU with C sources, validated, compiled and
simulated with fmpy, and the same controller as the ctypes driver in closed loop."""

from __future__ import annotations

import io
import math
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from helpers import EXAMPLES, IDS, ROOT, design_for, import_wrapper

from dcarc_gen.cli import main
from dcarc_gen.codegen import CConfig, CodegenError
from dcarc_gen.codegen.fmu import FMI_STATUS
from dcarc_gen.codegen.render import render
from dcarc_gen.codegen.status import STATUSES

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2Discard, fmi2Terminated  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

MOTOR = ROOT / "examples" / "linear_motor.yaml"
THETA = {"b": 1.4, "fc": 0.3, "d": 0.35}   # the true plant, inside the box


def _needs_build_tools():
    if shutil.which("cmake") is None or shutil.which("gcc") is None:
        pytest.skip("building an FMU from sources needs cmake and gcc")


@pytest.fixture(scope="module")
def motor(tmp_path_factory):
    """linear_motor generated with --fmu; the FMU extracted and compiled by fmpy's build."""
    _needs_build_tools()
    from fmpy.build import build_platform_binary

    out = tmp_path_factory.mktemp("fmu")
    res = CliRunner().invoke(main, ["generate", str(MOTOR), "-o", str(out), "--fmu"])
    assert res.exit_code == 0, res.output
    folder = out / "linear_motor"
    fmu = folder / "linear_motor.fmu"
    unzipped = out / "unzipped"
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(unzipped)
    build = out / "build"
    build.mkdir()
    build_platform_binary(str(unzipped), str(build))
    return folder, fmu, unzipped


def _slave(unzipped: Path, start: float = 0.0, internal: bool = True):
    md = read_model_description(str(unzipped))
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="dcarc")
    s.instantiate()
    s.setupExperiment(startTime=start)
    if not internal:
        s.setBoolean([0], [False])
    s.enterInitializationMode()
    s.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return s, vr, md


def _plant(x, u):
    b, fc, d = THETA["b"], THETA["fc"], THETA["d"]
    return np.array([x[1], -b * x[1] - fc * math.tanh(x[1] / 0.5) - d + u])


def _rk4(x, u, h, substeps=4):
    dt = h / substeps
    for _ in range(substeps):
        k1 = _plant(x, u)
        k2 = _plant(x + 0.5 * dt * k1, u)
        k3 = _plant(x + 0.5 * dt * k2, u)
        k4 = _plant(x + dt * k3, u)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def _closed_loop(controller, x0, steps, T):
    """x_k, u_k of the sampled loop: u_k = controller(k, x_k) held over [kT, (k+1)T)."""
    xs, us = [], []
    x = np.array(x0, dtype=float)
    for k in range(steps):
        u = controller(k, x)
        xs.append(x)
        us.append(u)
        x = _rk4(x, u, T)
    return np.array(xs), np.array(us)


def test_the_fmu_is_valid_and_deterministic(motor):
    folder, fmu, _ = motor
    assert validate_fmu(str(fmu)) == []
    with zipfile.ZipFile(fmu) as zf:
        infos = zf.infolist()
    names = [i.filename for i in infos]
    assert names == sorted(names)
    assert {i.date_time for i in infos} == {(1980, 1, 1, 0, 0, 0)}
    assert "modelDescription.xml" in names and "documentation/licenses/fmi2-headers.txt" in names
    assert {"sources/fmi2Functions.h", "sources/fmi2FunctionTypes.h",
            "sources/fmi2TypesPlatform.h", "sources/dcarc_linear_motor.c",
            "sources/dcarc_linear_motor_fmi2.c"} <= set(names)
    assert not [n for n in names if n.startswith("binaries/")]  # sources only
    # the same spec gives the same bytes; the manifest lists the FMU
    d = design_for(str(MOTOR))
    again = render(d, MOTOR.read_bytes(), CConfig(fmu=True))["linear_motor.fmu"]
    assert again == fmu.read_bytes()
    assert "linear_motor.fmu" in (folder / "dcarc-manifest.sha256").read_text()
    md = read_model_description(str(fmu))
    assert md.defaultExperiment.stepSize == str(d.sample_time) or \
        float(md.defaultExperiment.stepSize) == d.sample_time
    kinds = {v.name: (v.causality, v.type) for v in md.modelVariables}
    assert kinds["x1"] == kinds["x2"] == ("input", "Real")
    assert kinds["yd.0"] == kinds["yd.2"] == ("input", "Real")
    assert kinds["u"] == ("output", "Real") and kinds["dcarc.status"] == ("output", "Integer")
    assert kinds["dcarc.internal_reference"] == ("parameter", "Boolean")


@pytest.mark.parametrize("path", EXAMPLES, ids=IDS)
def test_every_example_gives_a_valid_fmu(path, tmp_path):
    d = design_for(str(path))
    if d.model.envelope is not None:  # the FMU needs the compiled reference: refused
        with pytest.raises(CodegenError, match="--fmu is not available with a reference "
                           "envelope"):
            render(d, path.read_bytes(), CConfig(fmu=True))
        return
    data = render(d, path.read_bytes(), CConfig(fmu=True))[f"{d.name}.fmu"]
    target = tmp_path / f"{d.name}.fmu"
    target.write_bytes(data)
    assert validate_fmu(str(target)) == []
    md = read_model_description(str(target))
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert len(inputs) == d.nx + d.nyd
    # one output per entry of theta_hat, in its order (an unknown inertia is theta_hat[0])
    estimates = [v for v in md.modelVariables if v.name.startswith("theta_hat.")]
    assert [v.name for v in estimates] == [f"theta_hat.{q}" for q in d.param_names]
    assert len(estimates) == len(d.adaptation.theta_min)
    if d.spec.plant.inertia is not None:
        assert estimates[0].name == f"theta_hat.{d.spec.plant.inertia.name}"


@pytest.mark.parametrize("example, precision", [("linear_motor", "double"),
                                               ("pendulum_actuator", "single")])
def test_the_sources_compile_without_warnings(example, precision, tmp_path):
    """The FMU's sources alone (its own FMI headers) build a shared library exporting the
    FMI 2.0 co-simulation functions, warning-free under strict flags."""
    import subprocess

    if shutil.which("gcc") is None:
        pytest.skip("needs gcc")
    path = ROOT / "examples" / f"{example}.yaml"
    d = design_for(str(path))
    data = render(d, path.read_bytes(), CConfig(precision=precision, fmu=True))
    with zipfile.ZipFile(io.BytesIO(data[f"{d.name}.fmu"])) as zf:
        zf.extractall(tmp_path)
    src = sorted(str(p) for p in (tmp_path / "sources").glob("*.c"))
    lib = tmp_path / "fmu.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion",
                    "-Wshadow", "-Werror", "-shared", "-fPIC", "-I", str(tmp_path / "sources"),
                    *src, "-lm", "-o", str(lib)], check=True, capture_output=True)
    syms = subprocess.run(["nm", "-D", "--defined-only", str(lib)], check=True,
                          capture_output=True, text=True).stdout
    for fn in ("fmi2Instantiate", "fmi2DoStep", "fmi2GetReal", "fmi2SetReal",
               "fmi2GetBooleanStatus", "fmi2FreeInstance"):
        assert f" {fn}\n" in syms, fn


def test_every_status_code_has_an_fmi_status():
    assert {s.name for s in STATUSES} == set(FMI_STATUS)
    assert FMI_STATUS["OK"][0] == "fmi2OK"


@pytest.mark.parametrize("internal", [True, False], ids=["step_k", "step"])
def test_closed_loop_matches_the_ctypes_driver(motor, internal):
    folder, _, unzipped = motor
    d = design_for(str(MOTOR))
    T = d.sample_time
    steps = 3000                         # 0.3 s
    x0 = [0.01, 0.0]
    mod = import_wrapper(folder)
    c = mod.Controller()

    def driver(k, x):
        if k == 0:
            c.init(x, c.reference(0.0))
        return c.step_k(k, x) if internal else c.step(k * T, x, c.reference(k * T))

    xs_c, us_c = _closed_loop(driver, x0, steps, T)
    s, vr, _ = _slave(unzipped, internal=internal)
    xvr = [vr["x1"], vr["x2"]]
    ydvr = [vr[f"yd.{j}"] for j in range(d.nyd)]

    def fmu_ctrl(k, x):
        s.setReal(xvr, list(x))
        if not internal:
            s.setReal(ydvr, list(c.reference(k * T)))
        u = s.getReal([vr["u"]])[0]
        s.doStep(currentCommunicationPoint=k * T, communicationStepSize=T)
        return u

    xs_f, us_f = _closed_loop(fmu_ctrl, x0, steps, T)
    theta_f = s.getReal([vr[f"theta_hat.{p}"] for p in ("b", "fc", "d")])
    s.terminate()
    s.freeInstance()
    assert np.max(np.abs(us_f - us_c)) <= 1e-12
    assert np.max(np.abs(xs_f - xs_c)) <= 1e-12
    assert np.allclose(theta_f, c.theta_hat, rtol=0, atol=1e-12)
    # the loop did something: the controller tracked and adapted
    assert np.max(np.abs(us_c)) > 0.1
    assert not np.allclose(c.theta_hat, [1.0, 0.5, 0.0])


def test_fmpy_simulates_it(motor):
    """fmpy's own master (inputs at their start values) against the ctypes driver."""
    folder, _, unzipped = motor
    d = design_for(str(MOTOR))
    res = fmpy.simulate_fmu(str(unzipped), stop_time=0.05, output=["u", "dcarc.status"])
    c = import_wrapper(folder).Controller()
    x0 = [0.0, 0.0]                         # the start values: the domain's midpoints
    c.init(x0, c.reference(0.0))
    want = [c.step_k(k, x0) for k in range(len(res))]
    assert np.allclose(res["time"], np.arange(len(res)) * d.sample_time, atol=1e-12)
    assert np.max(np.abs(res["u"] - np.array(want))) <= 1e-12
    assert set(res["dcarc.status"]) == {0}


@pytest.mark.slow
def test_input_dynamics_in_single_precision(tmp_path):
    """pendulum_actuator (backstepping, the plant input measured), float: fmpy's master
    against the ctypes driver of the same folder."""
    _needs_build_tools()
    from fmpy.build import build_platform_binary

    path = ROOT / "examples" / "pendulum_actuator.yaml"
    d = design_for(str(path))
    res = CliRunner().invoke(main, ["generate", str(path), "-o", str(tmp_path), "--fmu",
                                    "--precision", "single"])
    assert res.exit_code == 0, res.output
    folder = tmp_path / d.name
    unzipped = tmp_path / "unzipped"
    with zipfile.ZipFile(folder / f"{d.name}.fmu") as zf:
        zf.extractall(unzipped)
    (tmp_path / "build").mkdir()
    build_platform_binary(str(unzipped), str(tmp_path / "build"))
    md = read_model_description(str(unzipped))
    inputs = {v.name: float(v.start) for v in md.modelVariables if v.causality == "input"}
    x0 = [inputs[s] for s in import_wrapper(folder).STATES]
    out = fmpy.simulate_fmu(str(unzipped), stop_time=0.02, output=["v", "dcarc.status"])
    c = import_wrapper(folder).Controller()
    c.init(x0, c.reference(0.0))
    want = [c.step_k(k, x0) for k in range(len(out))]
    assert np.max(np.abs(out["v"] - np.array(want))) <= 1e-12
    assert set(out["dcarc.status"]) == {0}


def test_status_codes_become_fmi_statuses(motor):
    _, _, unzipped = motor
    d = design_for(str(MOTOR))
    T = d.sample_time
    s, vr, _ = _slave(unzipped)
    s.setReal([vr["x1"], vr["x2"]], [0.0, 0.0])
    s.doStep(0.0, T)
    # a NaN sensor: the sample is refused (fmi2Warning), u is the safe value, time goes on
    s.setReal([vr["x1"]], [math.nan])
    assert s.getInteger([0])[0] == 2                            # ERR_INPUT
    assert s.getReal([vr["u"]])[0] == 0.0
    assert s.dll.fmi2DoStep(s.component, T, T, 0) == 1              # fmi2Warning
    s.setReal([vr["x1"]], [0.0])
    assert s.getInteger([0])[0] == 0                            # accepted again
    # a step size other than T is refused
    assert s.dll.fmi2DoStep(s.component, 2 * T, 2 * T, 0) == 3      # fmi2Error
    s.freeInstance()
    # past the time window step_k refuses every sample: doStep discards and terminates
    k_last = 100000
    s, vr, _ = _slave(unzipped, start=k_last * T)
    s.setReal([vr["x1"], vr["x2"]], [0.0, 0.0])
    assert s.dll.fmi2DoStep(s.component, k_last * T, T, 0) == 0      # the last covered sample
    assert s.getInteger([0])[0] == 4                            # ERR_RANGE at k_last + 1
    assert s.dll.fmi2DoStep(s.component, (k_last + 1) * T, T, 0) == fmi2Discard
    assert s.getBooleanStatus(fmi2Terminated)
    s.freeInstance()


def test_the_fmu_names_cannot_clash_with_the_specs():
    from dcarc_gen.codegen.fmu import variables
    from dcarc_gen.errors import DcarcError

    d = design_for(str(MOTOR))
    # a state called like the FMU's own variables without their dot: no clash
    names = [v.name for v in variables(d, ["status", "yd0"], "flags", [0.0] * d.nyd,
                                       [0.0, 0.0])]
    assert len(set(names)) == len(names)
    assert "dcarc.status" in names and "yd.0" in names
    # the check behind it (only a name with a dot, which no spec name has, could clash)
    with pytest.raises(DcarcError, match="yd.0"):
        variables(d, ["x1", "yd.0"], "u", [0.0] * d.nyd, [0.0, 0.0])


def test_zip_is_independent_of_entry_order():
    from dcarc_gen.codegen.fmu import zip_bytes

    a = zip_bytes({"b": b"2", "a": b"1"})
    b = zip_bytes({"a": b"1", "b": b"2"})
    assert a == b
    assert zipfile.ZipFile(io.BytesIO(a)).namelist() == ["a", "b"]
