"""Generated C under the microscope: sanitizers, valgrind, cppcheck, gcc -fanalyzer,
and sensor / numeric faults at run time."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from helpers import ROOT, design_for, generate_into, import_wrapper, table_end_for

from dcarc_gen.codegen import build
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import simulate
from dcarc_gen.verify.scenarios import resolve

EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
IDS = [p.stem for p in EXAMPLES]

DRIVER = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "dcarc_NAME.h"
int dcarc_NAME_sim_run(const double *theta, const double *pd, const double *x0, long nsteps,
                       int substeps, const double *noise, double *log_x, double *log_u,
                       double *log_th, double *log_xc, double *log_D, double *log_d,
                       int *codes);
int main(void) {
    const long N = STEPS;
    const int nx = DCARC_UNAME_NX, np = DCARC_UNAME_NP, nca = NCA;
    double theta[DCARC_UNAME_NP] = {THETA};
    double pd[18] = {0.3, -0.2, 0.1, 3.0, 7.0, 11.0, 0.0, 1.0, 2.0,
                     0.2, 0.2, -0.3, 2.0, 5.0, 13.0, 0.5, 0.0, 1.5};
    double x0[DCARC_UNAME_NX] = {X0};
    double *noise = calloc((size_t)(N + 1) * nx, sizeof(double));
    double *lx = calloc((size_t)(N + 1) * nx, sizeof(double));
    double *lu = calloc((size_t)N, sizeof(double));
    double *lth = calloc((size_t)(N + 1) * np, sizeof(double));
    double *lxc = calloc((size_t)(N + 1) * nca, sizeof(double));
    double *lD = calloc((size_t)(N + 1), sizeof(double));
    double *ld = calloc((size_t)(N + 1), sizeof(double));
    int *codes = calloc((size_t)N, sizeof(int));
    long k, bad = 0;
    double sum = 0.0;
    dcarc_NAME_state s;
    dcarc_real u = 0, x[DCARC_UNAME_NX], yd[DCARC_UNAME_NYD];
    int rc, i;
    /* intermittent sensor faults: NaN, +-Inf and a huge reading */
    for (k = 100; k < N; k += 250) {
        noise[k * nx + (k / 250) % nx] = (k % 1000 == 100) ? NAN : (k % 1000 == 350) ? INFINITY
            : (k % 1000 == 600) ? -INFINITY : 1e300;
    }
    rc = dcarc_NAME_sim_run(theta, pd, x0, N, 4, noise, lx, lu, lth, lxc, lD, ld, codes);
    for (k = 0; k < N; ++k) { bad += codes[k] != 0; sum += lu[k]; }
    /* direct calls with faulty inputs and NULL pointers */
    for (i = 0; i < nx; ++i) x[i] = x0[i];
    REFERENCE0
    rc |= dcarc_NAME_init(&s, x, yd);
    STEP_K_CHECKS
    yd[0] = NAN;
    if (dcarc_NAME_step(&s, 0.0, x, yd, &u) != DCARC_UNAME_ERR_INPUT) rc |= 64;
    if (dcarc_NAME_step(NULL, 0.0, x, yd, &u) != DCARC_UNAME_ERR_NULL) rc |= 128;
    if (dcarc_NAME_step(&s, 0.0, x, yd, NULL) != DCARC_UNAME_ERR_NULL) rc |= 256;
    x[0] = 1e-310; /* a denormal */
    REFERENCE0
    if (dcarc_NAME_step(&s, 0.0, x, yd, &u) != DCARC_UNAME_OK) rc |= 512;
    printf("%d %ld %.6e\n", rc, bad, sum);
    free(noise); free(lx); free(lu); free(lth); free(lxc); free(lD); free(ld); free(codes);
    return rc;
}
"""


def _driver_folder(stem, tmp_path):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    folder = tmp_path / stem
    folder.mkdir()
    for name, data in simulate.simulator_sources(d, (None, None) if d.backstepping else None
                                                 ).items():
        (folder / name).write_bytes(data)
    x0 = np.zeros(d.nx)
    x0[: d.n] = np.array(d.functions["reference"](0.0)).ravel()[: d.n]
    if d.backstepping is not None:
        x0[d.n] = float(d.functions["alpha"](0.0, x0[: d.n], np.zeros(d.n_c), d.theta0,
                                             np.array(d.functions["reference"](0.0)).ravel()
                                             [: d.n + 1]))
    src = (DRIVER.replace("REFERENCE0", _reference0(d)).replace("STEP_K_CHECKS", _step_k_checks(d))
           .replace("UNAME", stem.upper()).replace("NAME", stem).replace("STEPS", "2000")
           .replace("NCA", str(max(d.n_c, 1)))
           .replace("THETA", ", ".join(repr(float(v)) for v in 0.5 * (d.theta_min + d.theta_max)))
           .replace("X0", ", ".join(repr(float(v)) for v in x0)))
    (folder / "main.c").write_text(src)
    return d, folder


def _reference0(d):
    """C that fills yd at t = 0: the reference function, or over an envelope (no reference in
    the C) the trajectory of the run, written out."""
    if d.model.envelope is None:
        return "dcarc_NAME_reference(0.0, yd);"
    yd0 = np.array(d.functions["reference"](0.0), dtype=float).ravel()
    return " ".join(f"yd[{i}] = {float(v)!r};" for i, v in enumerate(yd0))


def _step_k_checks(d):
    """Over an envelope step_k takes yd: NULL, NaN and implausible yd are refused, a yd
    outside the envelope is accepted with FLAG_OUT_OF_ENVELOPE (rc bits 1024..8192)."""
    if d.model.envelope is None:
        return ""
    far = 100.0 * max(abs(lo) for lo, _ in d.model.envelope) + 1e6
    return f"""
    if (dcarc_NAME_step_k(&s, 1, x, NULL, &u) != DCARC_UNAME_ERR_NULL) rc |= 1024;
    yd[0] = NAN;
    if (dcarc_NAME_step_k(&s, 1, x, yd, &u) != DCARC_UNAME_ERR_INPUT) rc |= 2048;
    yd[0] = {far!r};
    if (dcarc_NAME_step_k(&s, 1, x, yd, &u) != DCARC_UNAME_ERR_IMPLAUSIBLE) rc |= 4096;
    REFERENCE0
    yd[DCARC_UNAME_NYD - 1] = {1.01 * d.model.envelope[-1][1]!r};
    if (dcarc_NAME_step_k(&s, 1, x, yd, &u) != DCARC_UNAME_OK ||
        !(s.flags & DCARC_UNAME_FLAG_OUT_OF_ENVELOPE)) rc |= 8192;
    REFERENCE0""".replace("REFERENCE0", _reference0(d))


def _run(cmd, env=None):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env)


@pytest.mark.parametrize("stem", IDS)
def test_sanitizers_clean_closed_loop(stem, tmp_path):
    d, folder = _driver_folder(stem, tmp_path)
    exe = folder / "sim_asan"
    build.run(["gcc", "-std=c99", "-g", "-O1", "-fno-omit-frame-pointer",
               "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
               *sorted(folder.glob("*.c")), "-lm", "-o", exe])
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0",
               UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    res = _run([exe], env)
    assert res.returncode == 0, res.stdout + res.stderr
    assert res.stderr == ""
    rc, bad, total = res.stdout.split()
    assert rc == "0" and int(bad) >= 7  # every injected fault was reported
    assert np.isfinite(float(total))


@pytest.mark.parametrize("stem", IDS)
def test_valgrind_clean(stem, tmp_path):
    if shutil.which("valgrind") is None:
        pytest.fail("valgrind is not installed (.ci/run installs it)")
    d, folder = _driver_folder(stem, tmp_path)
    exe = folder / "sim"
    build.run(["gcc", "-std=c99", "-g", "-O1", *sorted(folder.glob("*.c")), "-lm", "-o", exe])
    res = _run(["valgrind", "--error-exitcode=1", "--leak-check=full", "--quiet", exe])
    assert res.returncode == 0, res.stderr
    assert "ERROR SUMMARY" not in res.stderr or "0 errors" in res.stderr


@pytest.mark.parametrize("prec", ["double", "single"])
@pytest.mark.parametrize("stem", IDS)
def test_cppcheck_and_fanalyzer_clean(stem, prec, tmp_path):
    if shutil.which("cppcheck") is None:
        pytest.fail("cppcheck is not installed (.ci/run installs it)")
    spec = ROOT / "examples" / f"{stem}.yaml"
    table = table_end_for(design_for(str(spec)), 0.01)
    _, folder = generate_into(spec, tmp_path, prec, table_end=table)
    res = _run(["cppcheck", "--enable=warning,portability", "--error-exitcode=1", "--std=c99",
                "--quiet", "--inline-suppr", f"-I{folder}", *sorted(folder.glob("*.c"))])
    assert res.returncode == 0, res.stdout + res.stderr
    objs = tmp_path / "obj"
    build.compile_objects(folder, objs, cc="gcc",
                          flags=build.STRICT_FLAGS + ("-fanalyzer",), extra=("-O1",))


@pytest.mark.parametrize("stem", IDS)
def test_intermittent_sensor_faults_then_recovery(stem):
    """NaN/±Inf/1e300 readings: status codes, θ̂ and x_c stay finite and in the box,
    and tracking returns to the fault-free level once good data returns."""
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    sc = Scenario(name="faults", theta="random", delta="random", duration=2.0, seed=21)
    rs = resolve(sc, d)
    N = int(round(rs.duration / d.sample_time))
    clean = simulate.run_c(d, rs, noise=np.zeros((N + 1, d.nx)))
    noise = np.zeros((N + 1, d.nx))
    # faults between 0.2 s and 0.6 s (samples 2000..6000 at 10 kHz)
    scale = 1e-4 / d.sample_time
    fault_steps = sorted({int(k * scale) for k in range(2000, 6000, 397)})
    kinds = [np.nan, np.inf, -np.inf, 1e300, -1e300]
    for j, k in enumerate(fault_steps):
        noise[k, j % d.nx] = kinds[j % len(kinds)]
    faulty = simulate.run_c(d, rs, noise=noise)
    codes = faulty.codes
    assert set(np.flatnonzero(codes)) == set(fault_steps)
    for j, k in enumerate(fault_steps):
        want = 2 if not np.isfinite(kinds[j % len(kinds)]) else 5
        assert codes[k] == want
        assert faulty.u[k] == 0.0  # the documented safe value
    assert np.all(np.isfinite(faulty.theta_hat)) and np.all(np.isfinite(faulty.xc))
    assert np.all(faulty.theta_hat >= d.theta_min) and np.all(faulty.theta_hat <= d.theta_max)
    # after the last fault, tracking is back near the fault-free run
    tail = slice(int(0.75 * N), N + 1)
    e_clean = np.abs(clean.x[tail, 0] - _ref(d, clean.t[tail]))
    e_fault = np.abs(faulty.x[tail, 0] - _ref(d, faulty.t[tail]))
    assert e_fault.max() <= 3 * e_clean.max() + 1e-6


def _ref(d, t):
    import casadi as ca

    return np.array(d.functions["reference"].map(t.size)(ca.DM(t).T))[0]


@pytest.mark.parametrize("stem", IDS)
def test_single_precision_faults_and_denormals(stem, tmp_path):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    spec = ROOT / "examples" / f"{stem}.yaml"
    _, folder = generate_into(spec, tmp_path, "single")
    mod = import_wrapper(folder)
    c = mod.Controller()
    x0 = np.zeros(d.nx)
    yd = c.reference(0.0)
    x0[: d.n] = yd[: d.n]
    c.init(x0, yd)
    for k in range(50):
        t = k * d.sample_time
        yd = c.reference(t)
        x = x0.copy()
        x[0] += np.float32(1e-40) * (k % 3)   # float32 denormals
        if k % 10 == 5:
            x[-1] = np.float32(np.inf)
            with pytest.raises(mod.DcarcError) as err:
                c.step(t, x, yd)
            assert err.value.code == 2
            continue
        u = c.step(t, x, yd)
        assert np.isfinite(u)
    assert np.all(np.isfinite(c.theta_hat)) and np.all(np.isfinite(c.xc))
    assert np.all(c.theta_hat >= d.theta_min.astype(np.float32) - 1e-6)
    assert np.all(c.theta_hat <= d.theta_max.astype(np.float32) + 1e-6)


def test_output_independent_of_working_directory(tmp_path):
    outs = []
    for cwd in (tmp_path / "a", tmp_path / "b" / "deeper"):
        cwd.mkdir(parents=True)
        res = subprocess.run([sys.executable, "-m", "dcarc_gen", "generate",
                              str(ROOT / "examples" / "linear_motor.yaml"), "-o", "out"],
                             cwd=cwd, capture_output=True, text=True,
                             env=dict(os.environ, PYTHONPATH=str(ROOT)))
        assert res.returncode == 0, res.stderr
        folder = cwd / "out" / "linear_motor"
        outs.append({p.name: p.read_bytes() for p in sorted(folder.iterdir())})
    assert outs[0] == outs[1]


def test_u_limit_saturates_and_is_reported(tmp_path):
    import json

    from click.testing import CliRunner

    from dcarc_gen.cli import main
    from dcarc_gen.codegen import CConfig, generate
    from dcarc_gen.design import design
    from dcarc_gen.spec import load_spec_text

    text = (ROOT / "examples" / "linear_motor.yaml").read_text()
    text = text.replace("  k_xi: 40", "  u_limit: 2.0\n  limits: {sensor_rate_margin: null}\n"
                        "  k_xi: 40", 1)   # unrelated inputs below: no rate check
    assert "u_limit" in text
    spec_file = tmp_path / "lim.yaml"
    spec_file.write_text(text)
    d = design(load_spec_text(text))
    js = json.loads(CliRunner().invoke(main, ["check", "--json", str(spec_file)]).output)
    assert js["u_limit"] == 2.0
    assert any("saturated at ±2" in line for line in js["certificate"])
    # the reference needs more than 2 at times: the report warns
    assert any("u_limit = 2 is below the feed-forward" in w for w in js["warnings"])
    folder = generate(d, text.encode(), tmp_path / "gen", CConfig())
    mod = import_wrapper(folder)
    c = mod.Controller()
    c.init([0.0, 0.0], c.reference(0.0))
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(200):
        x = rng.uniform([-0.2, -1.0], [0.2, 1.0])
        u = c.step(0.5, x, c.reference(0.5))
        assert -2.0 <= u <= 2.0
        seen.add(round(abs(u), 12))
    assert 2.0 in seen  # the limit is actually reached by large errors
