"""Embedded builds: Cortex-M cross-compilation, true single precision, another CPU (qemu)."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from helpers import ROOT, design_for, generate_into, table_end_for

from dcarc_gen.codegen import build
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.verify import metrics, simulate
from dcarc_gen.verify.scenarios import resolve

EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
IDS = [p.stem for p in EXAMPLES]
M4 = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"]
M0 = ["-mcpu=cortex-m0plus", "-mthumb", "-mfloat-abi=soft"]
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Os"]
SINGLE_WARN = ["-Wdouble-promotion", "-Wfloat-conversion"]
DOUBLE_LIBM = {"sin", "cos", "tan", "exp", "log", "sqrt", "tanh", "atan", "fabs", "pow", "fmin",
               "fmax", "asin", "acos", "sinh", "cosh", "floor", "ceil", "atan2", "hypot"}


def _need(tool):
    if shutil.which(tool) is None:
        pytest.fail(f"{tool} is not installed (.ci/run installs it)")


def _generated(stem, tmp_path, prec):
    spec = ROOT / "examples" / f"{stem}.yaml"
    table = table_end_for(design_for(str(spec)), 0.01)
    return generate_into(spec, tmp_path / prec, prec, table_end=table)


def _cross_objects(folder, out, cc, flags):
    out.mkdir(parents=True, exist_ok=True)
    objs = []
    for src in build.sources(folder):
        obj = out / (src.stem + ".o")
        build.run([cc, *flags, "-c", src, "-o", obj])
        objs.append(obj)
    return objs


@pytest.mark.parametrize("prec", ["double", "single"])
@pytest.mark.parametrize("stem", IDS)
def test_cortex_m_builds_strict(stem, prec, tmp_path):
    _need("arm-none-eabi-gcc")
    _, folder = _generated(stem, tmp_path, prec)
    extra = SINGLE_WARN if prec == "single" else []
    objs = _cross_objects(folder, tmp_path / "m4", "arm-none-eabi-gcc", M4 + STRICT + extra)
    _cross_objects(folder, tmp_path / "m0", "arm-none-eabi-gcc", M0 + STRICT + extra)
    if prec == "single":
        und = subprocess.run(["arm-none-eabi-nm", "-u", *map(str, objs)], capture_output=True,
                             text=True, check=True).stdout.split()
        bad = [s for s in und if s.startswith("__aeabi_d") or s in DOUBLE_LIBM
               or s in ("__aeabi_f2d", "__aeabi_d2f")]
        assert bad == [], bad
        assert any(s.endswith("f") for s in und if s not in ("__aeabi_f",))  # float libm used


def test_casadi_float_typedef_falls_back_to_double(tmp_path):
    """The reason for the printer: CasADi's casadi_real=float still calls double maths."""
    _need("arm-none-eabi-gcc")
    import casadi as ca

    d = design_for(str(ROOT / "examples" / "linear_motor.yaml"))
    f = d.functions["control"]
    sym = [f.sx_in(i) for i in range(f.n_in())]
    g = ca.Function("ctrl", sym, [f.call(sym)[0]])
    cg = ca.CodeGenerator("casadi_float.c", {"casadi_real": "float", "with_header": False})
    cg.add(g)
    cg.generate(str(tmp_path) + "/")
    obj = tmp_path / "casadi_float.o"
    build.run(["arm-none-eabi-gcc", *M4, "-Os", "-std=c99", "-c", tmp_path / "casadi_float.c",
               "-o", obj])
    und = subprocess.run(["arm-none-eabi-nm", "-u", str(obj)], capture_output=True, text=True,
                         check=True).stdout.split()
    assert any(s.startswith("__aeabi_d") or s == "__aeabi_f2d" for s in und) or \
        any(s in DOUBLE_LIBM for s in und)


def test_cmake_with_toolchain_file_cross_builds(tmp_path):
    _need("arm-none-eabi-gcc")
    _need("cmake")
    _, folder = _generated("linear_motor", tmp_path, "single")
    toolchain = ROOT / "examples" / "firmware" / "arm-none-eabi.cmake"
    res = subprocess.run(["cmake", "-S", str(folder), "-B", str(tmp_path / "b"),
                          f"-DCMAKE_TOOLCHAIN_FILE={toolchain}",
                          "-DDCARC_LINEAR_MOTOR_SHARED=OFF", "-DCMAKE_C_FLAGS=-Werror"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    res = subprocess.run(["cmake", "--build", str(tmp_path / "b")], capture_output=True,
                         text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    lib = tmp_path / "b" / "libdcarc_linear_motor.a"
    assert lib.is_file()
    arch = subprocess.run(["arm-none-eabi-objdump", "-f", str(lib)], capture_output=True,
                          text=True).stdout
    assert "arm" in arch


def test_firmware_example_links_for_cortex_m4(tmp_path):
    _need("arm-none-eabi-gcc")
    _, folder = generate_into(ROOT / "examples" / "firmware" / "servo.yaml", tmp_path, "single")
    elf = tmp_path / "firmware.elf"
    build.run(["arm-none-eabi-gcc", *M4, *STRICT, *SINGLE_WARN, f"-I{folder}",
               ROOT / "examples" / "firmware" / "main.c", *build.sources(folder), "-lm",
               "--specs=nosys.specs",
               "-o", elf])
    syms = subprocess.run(["arm-none-eabi-nm", str(elf)], capture_output=True, text=True,
                          check=True).stdout
    assert "SysTick_Handler" in syms and "dcarc_servo_step_k" in syms
    # single precision all the way: no software double on the hard-float M4
    assert "__aeabi_d" not in syms and "__aeabi_f2d" not in syms


VECTOR_MAIN = r"""
#include <stdio.h>
#include <stdlib.h>
#include "dcarc_NAME.h"
/* reads records (t, x[NX], xc[NC], theta[NP], yd[NYD]) of doubles from argv[1],
 * writes (status, u, theta_next[NP], xc_next[NC]) as doubles to argv[2] */
int main(int argc, char **argv) {
    FILE *in = fopen(argv[1], "rb"), *out = fopen(argv[2], "wb");
    enum { NX = DCARC_UNAME_NX, NC = DCARC_UNAME_NC, NP = DCARC_UNAME_NP, NYD = DCARC_UNAME_NYD };
    double rec[1 + NX + NC + NP + NYD];
    dcarc_NAME_state s;
    const size_t nrec = sizeof(rec) / sizeof(double);
    (void)argc;
    if (!in || !out) return 2;
    while (fread(rec, sizeof(double), nrec, in) == nrec) {
        dcarc_real u = 0;
        double res[2 + NP + (NC > 0 ? NC : 1)];
        int i, k = 0, code;
        /* a valid state (step refuses one init never accepted), then the record's values */
        if (dcarc_NAME_init(&s, &rec[1], &rec[1 + NX + NC + NP]) != 0) return 3;
        for (i = 0; i < NC; ++i) s.xc[i] = rec[1 + NX + i];
        for (i = 0; i < NP; ++i) s.theta_hat[i] = rec[1 + NX + NC + i];
        s.steps = 0;
        code = dcarc_NAME_step(&s, rec[0], &rec[1], &rec[1 + NX + NC + NP], &u);
        res[k++] = code; res[k++] = u;
        for (i = 0; i < NP; ++i) res[k++] = s.theta_hat[i];
        for (i = 0; i < NC; ++i) res[k++] = s.xc[i];
        fwrite(res, sizeof(double), (size_t)k, out);
    }
    fclose(in); fclose(out);
    return 0;
}
"""


@pytest.mark.parametrize("stem", IDS)
def test_qemu_arm_matches_x86(stem, tmp_path):
    _need("arm-linux-gnueabihf-gcc")
    _need("qemu-arm")
    d, folder = _generated(stem, tmp_path, "double")
    src = tmp_path / "vectors.c"
    src.write_text(VECTOR_MAIN.replace("UNAME", stem.upper()).replace("NAME", stem))
    rng = np.random.default_rng(77)
    names = list(d.model.state_names) + ([d.spec.plant.input] if d.backstepping else [])
    dom = np.array([d.spec.domain[s] for s in names])
    recs = []
    for _ in range(500):
        x = rng.uniform(dom[:, 0], dom[:, 1])
        yd = np.r_[rng.uniform(dom[: d.n, 0], dom[: d.n, 1]) * 0.5, rng.uniform(-1, 1,
                                                                                 d.nyd - d.n)]
        recs.append(np.r_[rng.uniform(0, 10), x, rng.uniform(-0.01, 0.01, d.n_c),
                          rng.uniform(d.theta_min, d.theta_max), yd])
    vec = tmp_path / "in.bin"
    vec.write_bytes(np.ascontiguousarray(recs, dtype="<f8").tobytes())
    outs = {}
    for cc, runner in (("gcc", []), ("arm-linux-gnueabihf-gcc",
                                     ["qemu-arm", "-L", "/usr/arm-linux-gnueabihf"])):
        exe = tmp_path / f"vec_{cc}"
        build.run([cc, "-std=c99", "-O2", f"-I{folder}", src, *build.sources(folder), "-lm",
                   "-o", exe])
        out = tmp_path / f"out_{cc}.bin"
        res = subprocess.run([*runner, str(exe), str(vec), str(out)], capture_output=True,
                             text=True)
        assert res.returncode == 0, res.stderr
        outs[cc] = np.frombuffer(out.read_bytes(), dtype="<f8")
    a, b = outs["gcc"], outs["arm-linux-gnueabihf-gcc"]
    assert a.size == b.size > 0
    assert np.all(np.abs(a - b) <= 1e-12 * np.maximum(1.0, np.abs(a)))
    assert np.count_nonzero(a[0::len(a) // 500] == 0) > 0  # status column present


@pytest.mark.parametrize("stem", IDS)
def test_single_precision_closed_loop(stem):
    d = design_for(str(ROOT / "examples" / f"{stem}.yaml"))
    rs = resolve(Scenario(name="sp", theta="random", delta="random", duration=2.0, seed=3), d)
    res = {}
    for prec in ("double", "single"):
        lib = simulate.build_simulator(d, rs.delta_expr, prec)
        res[prec] = metrics.evaluate(d, rs, simulate.run_c(d, rs, lib))
    a = res["double"].metrics["max_abs_e1_after_transient"]
    b = res["single"].metrics["max_abs_e1_after_transient"]
    ratio = b / a
    assert 1 / 3 < ratio < 3, ratio  # the same order of error
    assert res["single"].checks["theta_hat_in_box"][0]
    assert res["single"].metrics["error_codes"] == 0


def test_footprint_in_generated_readme(tmp_path):
    _need("arm-none-eabi-gcc")
    from click.testing import CliRunner

    from dcarc_gen.cli import main

    res = CliRunner().invoke(main, ["generate", "linear_motor", "-o", str(tmp_path),
                                    "--precision", "single", "--footprint"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "linear_motor" / "README.md").read_text()
    assert "| text | data | bss | stack of `step` (bytes)" in text
    row = text.split("| text | data | bss |")[1].splitlines()[2]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert int(cells[0]) > 0 and int(cells[3]) > 0 and cells[4] == "none"
    assert "float32: a float32 time stamp" in text
    assert "arm-none-eabi.cmake" in text or "CMAKE_TOOLCHAIN_FILE" in text
    _check_emulated_section(text, 168e6, 1e4)


def _check_emulated_section(text, clock, design_rate):
    """The README's emulated figures are consistent: instructions min ≤ median ≤ max, the
    cycle bounds bracket the median, and the rate is 50 % of the clock over the slowest
    step's high cycle estimate, compared with the design's rate."""
    import re

    pytest.importorskip("unicorn")
    row = text.split("| instructions per step (min / median / max)")[1].splitlines()[2]
    cells = [c.strip() for c in row.strip("|").split("|")]
    i_min, i_med, i_max = (float(v) for v in cells[0].split(" / "))
    assert 50 < i_min <= i_med <= i_max < 10_000
    mid, low, high = (float(v) for v in re.match(r"(\S+) \((\S+)–(\S+)\)", cells[1]).groups())
    assert i_med <= low <= mid <= high
    worst = float(cells[2])
    assert worst >= high
    rate_khz = float(re.search(r"largest sample rate is \*\*(\S+) kHz", text).group(1))
    assert rate_khz == pytest.approx(0.5 * clock / worst / 1e3, rel=1e-3)
    fits = "it fits" in text
    assert fits == (rate_khz * 1e3 >= design_rate)
    assert fits != ("it does NOT fit" in text)


def test_footprint_rate_at_a_slow_clock_does_not_fit(tmp_path):
    """At 1 MHz no controller of this size fits 10 kHz: the README says so."""
    _need("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    from click.testing import CliRunner

    from dcarc_gen.cli import main

    res = CliRunner().invoke(main, ["generate", "linear_motor", "-o", str(tmp_path),
                                    "--precision", "single", "--footprint", "--clock", "1e6"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "linear_motor" / "README.md").read_text()
    assert "**it does NOT fit**" in text
    _check_emulated_section(text, 1e6, 1e4)
    for clock in ("0", "nan", "inf", "-1e6"):
        bad = CliRunner().invoke(main, ["generate", "linear_motor", "-o", str(tmp_path / "b"),
                                        "--footprint", "--clock", clock])
        assert bad.exit_code == 2 and "--clock" in bad.output, (clock, bad.output)
    alone = CliRunner().invoke(main, ["generate", "linear_motor", "-o", str(tmp_path / "c"),
                                      "--clock", "72e6"])
    assert alone.exit_code == 2 and "give --footprint too" in alone.output
    from dcarc_gen.codegen.emulate import largest_rate

    with pytest.raises(ValueError, match="clock"):
        largest_rate(1000.0, float("inf"))
