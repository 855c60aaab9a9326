#!/usr/bin/env python3
"""dcarc-gen benchmarks: one command for every number in BENCHMARKS.md.

    python benchmarks/run.py            # full run; rewrites BENCHMARKS.md
    python benchmarks/run.py --smoke    # small counts (CI), results only

Writes ``results.json``, ``results.md`` and PNG plots into ``--out``
(default ``benchmarks/results``). Timings are medians with min/max over
repeated runs; comparisons are ratios from the same run.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

from dcarc_gen.codegen import CConfig, build, generate, render  # noqa: E402
from dcarc_gen.design import design  # noqa: E402
from dcarc_gen.spec import load_spec, load_spec_text  # noqa: E402
from dcarc_gen.spec.scenario import Scenario  # noqa: E402
from dcarc_gen.verify import monte_carlo, simulate  # noqa: E402
from dcarc_gen.verify.scenarios import resolve  # noqa: E402

# the examples with a reference of their own: an envelope controller's caller brings yd
# (linear_motor_envelope runs the law of linear_motor, at the same cost)
EXAMPLES = [p for p in sorted((ROOT / "examples").glob("*.yaml"))
            if load_spec(p).reference_envelope is None]

BENCH_MAIN = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "dcarc_NAME.h"
static double now(void) { struct timespec ts; clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec; }
int main(int argc, char **argv) {
  long N = atol(argv[1]), k; int R = atoi(argv[2]), r, i, mode = argc > 3 ? atoi(argv[3]) : 0;
  dcarc_NAME_state s; dcarc_real x[DCARC_UNAME_NX], yd[DCARC_UNAME_NYD], u = 0; double acc = 0;
  dcarc_NAME_reference(0.0, yd);
  for (i = 0; i < DCARC_UNAME_NX; ++i) x[i] = 0.0;
  for (i = 0; i < DCARC_UNAME_NX && i < DCARC_UNAME_NYD; ++i) x[i] = yd[i];
  for (r = 0; r < R; ++r) {
    double t0;
    dcarc_NAME_init(&s, x, yd);
    t0 = now();
    for (k = 0; k < N; ++k) {
      x[0] = yd[0] + 1e-6 * (double)(k & 1023);
      STEPCALL
      acc += u;
    }
    printf("%.3f\n", 1e9 * (now() - t0) / (double)N);
  }
  fprintf(stderr, "%g\n", acc);
  (void)mode;
  return 0;
}
"""

def stats(values) -> dict:
    v = sorted(float(x) for x in values)
    return {"median": statistics.median(v), "min": v[0], "max": v[-1], "n": len(v)}


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=True, **kw)


def machine() -> dict:
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    gcc = run(["gcc", "--version"]).stdout.splitlines()[0]
    return {"cpu": cpu or platform.processor(), "cores": os.cpu_count(),
            "python": platform.python_version(), "platform": platform.platform(), "gcc": gcc,
            "date": datetime.date.today().isoformat()}


# ------------------------------------------------------------------ 1. step cost

def c_step_ns(d, folder, work, N, R, step_k=False) -> dict:
    name = d.name
    call = ("dcarc_NAME_step_k(&s, k % DCARC_UNAME_TABLE_ROWS, x, &u);" if step_k else
            "dcarc_NAME_step(&s, (dcarc_real)k * (dcarc_real)1e-4, x, yd, &u);")
    src = BENCH_MAIN.replace("STEPCALL", call).replace("UNAME", name.upper()).replace("NAME", name)
    main = work / f"bench_{name}{'_k' if step_k else ''}.c"
    main.write_text(src)
    exe = main.with_suffix("")
    build.run(["gcc", "-O2", "-std=c99", f"-I{folder}", main, *build.sources(folder), "-lm",
               "-o", exe])
    out = run([exe, N, R]).stdout.split()
    return stats(out)


def python_call_us(fn, args, N, R) -> dict:
    times = []
    for _ in range(R):
        t0 = time.perf_counter()
        for _ in range(N):
            fn(*args)
        times.append(1e6 * (time.perf_counter() - t0) / N)
    return stats(times)


def bench_step_cost(work, N, R, NP) -> dict:
    from numpy_law import NumpyLaw

    out = {}
    for p in EXAMPLES:
        d = design(load_spec(p))
        folder = generate(d, p.read_bytes(), work / "gen", CConfig())
        row = {"c_ns": c_step_ns(d, folder, work, N, R)}
        f = d.functions["control"]
        rng = np.random.default_rng(0)
        x = np.array(d.functions["reference"](0.3)).ravel()[: d.nx] if d.nx == d.n else \
            np.r_[np.array(d.functions["reference"](0.3)).ravel()[: d.n], 0.0]
        args = (0.3, x + 1e-3, np.zeros(d.n_c), d.theta0, np.array(
            d.functions["reference"](0.3)).ravel())
        row["casadi_python_us"] = python_call_us(f, args, NP, R)
        try:
            law = NumpyLaw(d)
            u_np = law.step(*args)[0]
            u_ca = float(f(*args)[0])
            assert abs(u_np - u_ca) <= 1e-9 * max(1.0, abs(u_ca)), (p.stem, u_np, u_ca)
            row["numpy_us"] = python_call_us(law.step, args, NP, R)
        except ValueError as exc:
            row["numpy_us"] = None
            row["numpy_note"] = str(exc)
        del rng
        row["ratio_casadi_over_c"] = row["casadi_python_us"]["median"] * 1e3 / row["c_ns"]["median"]
        if row["numpy_us"]:
            row["ratio_numpy_over_c"] = row["numpy_us"]["median"] * 1e3 / row["c_ns"]["median"]
        out[p.stem] = row
    return out


def _wrapper(folder):
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"bench_{folder.name}",
                                                  folder / f"{folder.name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# ------------------------------------------------------------------ 2. callgrind

def bench_callgrind(work, N) -> dict:
    if shutil.which("valgrind") is None:
        return {"skipped": "valgrind not installed"}
    base = (HERE / "expensive_regressor.yaml").read_text()
    out = {}
    for label, law, table in (("ARC", "arc", None), ("DCARC", "dcarc", None),
                              ("DCARC + table (step_k)", "dcarc", 1.0)):
        text = base.replace("law: dcarc", f"law: {law}")
        d = design(load_spec_text(text))
        folder = generate(d, text.encode(), work / f"cg_{law}_{bool(table)}",
                          CConfig(table_end=table))
        counts = []
        for steps in (N, 2 * N):
            call = ("dcarc_NAME_step_k(&s, k % DCARC_UNAME_TABLE_ROWS, x, &u);" if table else
                    "dcarc_NAME_step(&s, (dcarc_real)k * (dcarc_real)1e-4, x, yd, &u);")
            src = BENCH_MAIN.replace("STEPCALL", call).replace("UNAME", d.name.upper()).replace(
                "NAME", d.name)
            main = folder.parent / f"bench_{steps}.c"
            main.write_text(src)
            exe = folder.parent / f"bench_{steps}"
            build.run(["gcc", "-O2", "-g", "-std=c99", f"-I{folder}", main,
                       *build.sources(folder), "-lm", "-o", exe])
            cgout = folder.parent / f"cg.{steps}"
            run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cgout}", exe, steps, 1])
            m = re.search(r"^(?:summary|totals):\s*(\d+)", cgout.read_text(), re.M)
            counts.append(int(m.group(1)))
        out[label] = {"instructions_per_step": (counts[1] - counts[0]) / N}
    ref = out["DCARC"]["instructions_per_step"]
    for v in out.values():
        v["relative_to_dcarc"] = v["instructions_per_step"] / ref
    return out


# ------------------------------------------------------------------ 3. scaling

def chain_spec(n: int, backstepping: bool) -> str:
    states = [f"x{i + 1}" for i in range(n)]
    poles = ", ".join(str(-10.0 - 3.0 * i) for i in range(n - 1))
    text = f"""name: chain{n}
plant:
  states: [{', '.join(states)}]
  parameters:
    a: {{min: 0.5, max: 2.0}}
    b: {{min: -1.0, max: 1.0}}
    c: {{min: -0.5, max: 0.5}}
"""
    if backstepping:
        text += "    r: {min: 5.0, max: 15.0}\n"
    text += f"""  dynamics: "-a*{states[-1]} - b*sin(x1) - c"
  delta: 0.1
"""
    if backstepping:
        text += """  input_dynamics: {input: v, regressor: {r: "-u"}, delta: 0.05}
"""
    text += "reference: \"0.3*sin(t)\"\ndomain:\n"
    for s in states:
        text += f"  {s}: [-1.0, 1.0]\n"
    if backstepping:
        text += "  u: [-1000.0, 1000.0]\n"
    text += f"""controller:
  sample_time: {1e-6 if backstepping else 1e-4}
  {'poles: [' + poles + ']' if n > 1 else ''}
  k_xi: 10
  epsilon: 0.01
  gamma: 0.1
  limits: {{enforce: false}}
"""
    if backstepping:
        text += "  backstepping: {k_su: 100.0}\n"
    return text


def bench_scaling(orders, bs_orders, R) -> dict:
    out = {"normal_form": {}, "backstepping": {}}
    for key, ords, bs in (("normal_form", orders, False), ("backstepping", bs_orders, True)):
        for n in ords:
            text = chain_spec(n, bs)
            times = []
            files = None
            for _ in range(R):
                t0 = time.perf_counter()
                d = design(load_spec_text(text))
                files = render(d, text.encode(), CConfig())
                times.append(time.perf_counter() - t0)
            kernel = files[f"dcarc_chain{n}__kernel.h"].decode()
            out[key][n] = {"generate_s": stats(times),
                           "sx_instructions": int(d.functions["control"].n_instructions()),
                           "kernel_c_lines": kernel.count("\n")}
    for key in ("normal_form", "backstepping"):
        ns = sorted(out[key])
        if len(ns) >= 2:
            y = np.log([out[key][n]["sx_instructions"] for n in ns])
            slope_exp = float(np.polyfit(ns, y, 1)[0])
            slope_pow = float(np.polyfit(np.log(ns), y, 1)[0])
            lin = np.polyfit(ns, [out[key][n]["sx_instructions"] for n in ns], 1)
            out[key + "_growth"] = {"per_order_factor": float(np.exp(slope_exp)),
                                    "power_law_exponent": slope_pow,
                                    "instructions_per_order": float(lin[0])}
    return out


# ------------------------------------------------------------------ 4. harness

def bench_harness(c_duration, py_duration, mc_runs, R) -> dict:
    d = design(load_spec(ROOT / "examples" / "linear_motor.yaml"))
    lib = simulate.build_simulator(d, None)
    sc = Scenario(name="bench", theta="random", delta="random", duration=c_duration, seed=1)
    rs = resolve(sc, d)
    c_rates = []
    for _ in range(R):
        t0 = time.perf_counter()
        simulate.run_c(d, rs, lib)
        c_rates.append(rs.duration / d.sample_time / (time.perf_counter() - t0))
    rs_py = resolve(sc.model_copy(update={"duration": py_duration}), d)
    py_rates = []
    for _ in range(max(1, R // 2)):
        t0 = time.perf_counter()
        simulate.run_python(d, rs_py)
        py_rates.append(rs_py.duration / d.sample_time / (time.perf_counter() - t0))
    t0 = time.perf_counter()
    monte_carlo(d, mc_runs, duration=1.0, jobs=os.cpu_count(), progress=False)
    mc = mc_runs / (time.perf_counter() - t0)
    # what one run of `simulate --runs` costs a worker (one core, the default 2 s runs:
    # scenario, closed loop through the compiled C, checks): the unit of a cluster campaign
    serial = max(2, mc_runs // 4)
    monte_carlo(d, 1, duration=2.0, jobs=1, progress=False)  # warm: design caches, library
    t0 = time.perf_counter()
    monte_carlo(d, serial, duration=2.0, jobs=1, progress=False)
    per_run = (time.perf_counter() - t0) / serial
    # the same run with the 10 substeps every sample took before the integration budget
    rs10 = resolve(sc.model_copy(update={"substeps": 10}), d)
    c10 = []
    for _ in range(R):
        t0 = time.perf_counter()
        simulate.run_c(d, rs10, lib)
        c10.append(rs10.duration / d.sample_time / (time.perf_counter() - t0))
    return {"c_steps_per_s": stats(c_rates), "substeps": rs.substeps,
            "c_steps_per_s_10_substeps": stats(c10),
            "python_steps_per_s": stats(py_rates),
            "ratio_c_over_python": statistics.median(c_rates) / statistics.median(py_rates),
            "monte_carlo_runs_per_s_1s_runs": mc, "cores": os.cpu_count(),
            "monte_carlo_s_per_run_2s_1core": per_run}


def bench_driver(work, N, R) -> dict:
    """µs per call of the generated Python driver (ctypes), and ns per step of its batch
    call, on linear_motor (double) along the reference."""
    d = design(load_spec(ROOT / "examples" / "linear_motor.yaml"))
    folder = generate(d, (ROOT / "examples" / "linear_motor.yaml").read_bytes(),
                      work / "driver", CConfig(), force=True)
    mod = _wrapper(folder)
    c = mod.Controller()
    T = d.sample_time
    ks = np.arange(1, N + 1)
    yds = np.array([c.reference(k * T) for k in ks])
    xs = yds[:, : d.nx] + 0.01
    x0 = np.array(c.reference(0.0))
    out = {}
    # the inputs as the caller has them (Python floats, lists or numpy rows), made before
    # the timing: what is timed is the call
    tl = (ks * T).tolist()
    for label, xl, ydl in (("step_list", xs.tolist(), yds.tolist()),
                           ("step_numpy", list(xs), list(yds))):
        times = []
        for _ in range(R):
            c.init(x0[: d.nx] + 0.01, x0)
            t0 = time.perf_counter()
            for i in range(N):
                c.step(tl[i], xl[i], ydl[i])
            times.append(1e6 * (time.perf_counter() - t0) / N)
        out[label + "_us"] = stats(times)
    times = []
    xl = xs.tolist()
    kl = ks.tolist()
    for _ in range(R):
        c.init(x0[: d.nx] + 0.01, x0)
        t0 = time.perf_counter()
        for i in range(N):
            c.step_k(kl[i], xl[i])
        times.append(1e6 * (time.perf_counter() - t0) / N)
    out["step_k_list_us"] = stats(times)
    times = []  # the loop itself, for scale
    for _ in range(R):
        t0 = time.perf_counter()
        for i in range(N):
            (tl[i], xl[i], ydl[i])
        times.append(1e6 * (time.perf_counter() - t0) / N)
    out["empty_loop_us"] = stats(times)
    for label, call in (("step_batch", lambda: c.step_batch(ks * T, xs, yds)),
                        ("step_k_batch", lambda: c.step_k_batch(ks, xs))):
        times = []
        for _ in range(R):
            c.init(x0[: d.nx] + 0.01, x0)
            t0 = time.perf_counter()
            u = call()
            times.append(1e9 * (time.perf_counter() - t0) / N)
        out[label + "_ns_per_step"] = stats(times)
    # the batch computes what the calls do
    c.init(x0[: d.nx] + 0.01, x0)
    u1 = c.step_batch(ks * T, xs, yds)
    c.init(x0[: d.nx] + 0.01, x0)
    u2 = np.array([c.step(ks[i] * T, xs[i], yds[i]) for i in range(N)])
    assert np.array_equal(u1, u2)
    del u
    return out


def bench_side_by_side(work, N, R, n_steps) -> dict:
    """Issue 15: the generated step against hand-written laws (benchmarks/side_by_side.py)."""
    import side_by_side

    return side_by_side.run(work, N, R, n_steps, shutil.which("arm-none-eabi-gcc") is not None)


def bench_x86_step_k(work, N, R) -> dict:
    """ns per step_k (double, gcc -O2) of every example with a reference: the x86 figure
    beside the emulated instruction counts."""
    out = {}
    for p, d in designed_examples():
        folder = generate(d, p.read_bytes(), work / "x86k", CConfig(), force=True)
        name = d.name
        src = BENCH_MAIN.replace(
            "STEPCALL", "dcarc_NAME_step_k(&s, (uint64_t)(k % 1000) + 1u, x, &u);").replace(
            "UNAME", name.upper()).replace("NAME", name)
        main = work / f"x86k_{name}.c"
        main.write_text(src)
        exe = main.with_suffix("")
        build.run(["gcc", "-O2", "-std=c99", f"-I{folder}", main, *build.sources(folder), "-lm",
                   "-o", exe])
        out[p.stem] = stats(run([exe, N, R]).stdout.split())
    return out


# ------------------------------------------------------------------ 5. footprint

M4 = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os", "-std=c99",
      "-fstack-usage"]


def designed_examples():
    """(spec path, design) of every bundled example."""
    for p in EXAMPLES:
        yield p, design(load_spec(p))


ARM_MISSING = {"skipped": "arm-none-eabi-gcc not installed"}


def bench_footprint(work) -> dict:
    """Cortex-M4 text/data/bss, stack of step and soft-double calls (render.measure_footprint)."""
    if shutil.which("arm-none-eabi-gcc") is None:
        return ARM_MISSING
    from dcarc_gen.codegen.render import measure_footprint

    out = {}
    for p, d in designed_examples():
        for prec in ("double", "single"):
            fp = measure_footprint(render(d, p.read_bytes(), CConfig(precision=prec)), d.name)
            out[f"{p.stem}/{prec}"] = {"text": fp["text"], "data": fp["data"], "bss": fp["bss"],
                                       "stack_step_bytes": fp["stack"],
                                       "double_helpers_used": fp["soft_double"]}
    return out


def bench_float_printer(work) -> dict:
    """Issue 7: CasADi's casadi_real=float vs dcarc-gen's float printer on Cortex-M4."""
    if shutil.which("arm-none-eabi-gcc") is None:
        return ARM_MISSING
    import casadi as ca

    from dcarc_gen.codegen.cprinter import SINGLE
    from dcarc_gen.codegen.render import kernel_functions

    out = {}
    for p, d in designed_examples():
        f = d.functions["control"]
        sym = [f.sx_in(i) for i in range(f.n_in())]
        outs = dict(zip(f.name_out(), f.call(sym)))
        g = ca.Function("ctrl", sym, [outs["u"], outs["theta_next"], outs["xc_next"]])
        folder = work / f"float_{p.stem}"
        folder.mkdir(parents=True, exist_ok=True)
        cg = ca.CodeGenerator("casadi_float.c", {"casadi_real": "float", "with_header": False})
        cg.add(g)
        cg.generate(str(folder) + "/")
        k = kernel_functions(d, SINGLE, False)[0]
        (folder / "ours.c").write_text("#include <math.h>\n" + k.signature("float") + "\n{\n"
                                       + "\n".join("    " + ln for ln in k.body) + "\n}\n")
        row = {}
        for label, src in (("casadi_float_typedef", "casadi_float.c"),
                           ("dcarc_gen_single", "ours.c")):
            obj = folder / (src + ".o")
            run(["arm-none-eabi-gcc", *M4[:5], "-std=c99", "-c", folder / src, "-o", obj])
            text = int(run(["arm-none-eabi-size", obj]).stdout.splitlines()[-1].split()[0])
            und = run(["arm-none-eabi-nm", "-u", obj]).stdout.split()
            row[label] = {"text": text, "soft_double_helpers": sorted(
                {u for u in und if u.startswith("__aeabi_d") or u == "__aeabi_f2d"}),
                "double_libm": sorted({u for u in und if u in
                                       ("sin", "cos", "tanh", "exp", "sqrt", "atan", "log",
                                        "tan", "fabs", "fmin", "fmax", "pow")})}
        out[p.stem] = row
    return out


EMULATED_TARGETS = (("m4f", "single"), ("m4f", "double"), ("m0plus", "single"))
M0PLUS_CLOCK = 48e6  # a typical Cortex-M0+ part (the M4F's: emulate.DEFAULT_CLOCK, 168 MHz)


def bench_emulated(work, n_steps, examples=None) -> dict:
    """Issue 15: instructions per step_k (min/median/max) on an emulated Cortex-M4F (single
    and double precision) and Cortex-M0+ (single, soft float), along the reference
    (dcarc_gen.codegen.emulate), the estimated cycles (each core's own per-class table) and
    the largest sample rate with a 50 % CPU budget at a typical clock of each core
    (emulate.DEFAULT_CLOCK for the M4F, :data:`M0PLUS_CLOCK`)."""
    if shutil.which("arm-none-eabi-gcc") is None:
        return ARM_MISSING
    from dcarc_gen.codegen.emulate import DEFAULT_CLOCK, largest_rate, profile, reference_inputs

    clocks = {"m4f": DEFAULT_CLOCK, "m0plus": M0PLUS_CLOCK}
    out = {}
    for p, d in designed_examples():
        if examples is not None and p.stem not in examples:
            continue
        for target, precision in EMULATED_TARGETS:
            folder = generate(d, p.read_bytes(), work / f"emu-{target}-{precision}",
                              CConfig(precision=precision), force=True)
            x0, yd0, xs = reference_inputs(folder, precision, n_steps, target=target)
            r = profile(folder, precision, x0, yd0, xs, target=target)
            bad = sum(1 for rc in r["rc"] if rc != 0)
            if r["init_rc"] != 0 or bad:
                raise RuntimeError(f"{p.stem} {target} {precision}: emulated init rc "
                                   f"{r['init_rc']}, {bad} failed steps")
            row = {k: r[k] for k in ("steps", "init_instructions", "instructions", "mix",
                                     "cycles")}
            row["clock_hz"] = clocks[target]
            row["rate_hz"] = largest_rate(r["cycles"]["max_high"], row["clock_hz"])
            out[f"{p.stem}/{target}/{precision}"] = row
    return out


# ------------------------------------------------------------------ output

TUNE_EXTRA = [HERE / "servo_arm.yaml"]   # a new normal-form spec beside the examples
ENVELOPES = [p for p in sorted((ROOT / "examples").glob("*.yaml"))
             if load_spec(p).reference_envelope is not None]
TUNE_START = "<!-- tune-times:start -->"
TUNE_END = "<!-- tune-times:end -->"
TUNE_HEADING = "## Tuning time per example (`dcarc-gen tune`, issue 17)"


def bench_tune(smoke: bool, examples=None) -> dict:
    """Wall time of ``tune(spec, E)`` with the defaults (search, full proof of the
    finalists, closed-loop runs of the generated C) for every example and
    benchmarks/servo_arm.yaml; E = half the bundled design's guaranteed |e_1| (the
    servo: 1e-2), with a cold simulator cache. Smoke: first_order only, 2 generations of 2
    per knob."""
    from dcarc_gen.tune import tune

    out = {}
    cache = Path(tempfile.mkdtemp(prefix="dcarc-tune-cache-"))
    old_cache = os.environ.get("DCARC_GEN_CACHE")
    os.environ["DCARC_GEN_CACHE"] = str(cache)  # cold: every simulator compiled in the run
    for p in list(EXAMPLES) + TUNE_EXTRA + ENVELOPES:
        if smoke and p.stem != "first_order":
            continue
        if examples is not None and p.stem not in examples:
            continue
        spec = load_spec(p)
        target = 1e-2 if p.stem == "servo_arm" else 0.5 * design(spec).e1_final_bound
        kw = {"maxiter": 2, "popsize": 2} if smoke else {}
        t0 = time.perf_counter()
        r = tune(spec, target, **kw)
        wall = time.perf_counter() - t0
        sim = r.sim
        out[p.stem] = {
            "seconds": wall, "law": "backstepping" if spec.has_input_dynamics else
            "normal form", "target": target, "feasible": bool(r.feasible),
            "binding": r.binding or r.best.binding, "evaluations": r.evaluations,
            "generations": r.generations, "searched": list(r.searched),
            "guaranteed_e1": r.best.e1,
            "simulated": None if sim is None else {"passed": sim.passed, "runs": sim.runs,
                                                   "peak_u": sim.peak_u,
                                                   "max_e1_after": sim.max_e1_after}}
        print(f"  tune {p.stem}: {wall:.1f} s", flush=True)
    if old_cache is None:
        os.environ.pop("DCARC_GEN_CACHE", None)
    else:
        os.environ["DCARC_GEN_CACHE"] = old_cache
    shutil.rmtree(cache, ignore_errors=True)
    return out


def tune_markdown(res: dict) -> str:
    m = res["machine"]
    L = [f"Machine: {m['cpu']}, {m['cores']} cores (shared with other jobs while measured), "
         f"{m['date']}; mode {res['mode']}. Targets: < 60 s normal form, < 3 min "
         "backstepping. E = half the bundled design's guaranteed |e₁| (servo_arm: 0.01); "
         "the time includes the search, the full proof of the finalists and their "
         "closed-loop runs through the generated C (compiled once per design, cold cache). "
         "The two backstepping examples keep a constant k_su and ε_u, which hold their "
         "bound: tune says so (`tune: {free: [epsilon_u, k_su]}` searches them).", "",
          "| spec | law | searched | E | time [s] | designs | generations | result | "
          "simulated (runs, peak \\|u\\|) |",
          "|---|---|---|---|---|---|---|---|---|"]
    for k, v in res["tune"].items():
        sim = v["simulated"]
        simtxt = "—" if sim is None else (f"{'PASS' if sim['passed'] else 'FAIL'} "
                                          f"({sim['runs']}, {sim['peak_u']:.4g})")
        result = (f"tuned, \\|e₁\\| ≤ {v['guaranteed_e1']:.3g}" if v["feasible"] else
                  f"no design (binding: {v['binding']})")
        L.append(f"| {k} | {v['law']} | {', '.join(v['searched'])} | {v['target']:.3g} | "
                 f"{v['seconds']:.1f} | {v['evaluations']} | {v['generations']} | {result} | "
                 f"{simtxt} |")
    return "\n".join(L) + "\n"


def update_tune_section(md: str) -> None:
    """Insert or replace the tuning-time block of BENCHMARKS.md (the rest is left alone)."""
    path = ROOT / "BENCHMARKS.md"
    text = path.read_text() if path.is_file() else EXPLAIN
    block = f"{TUNE_START}\n{md}{TUNE_END}"
    if TUNE_START in text and TUNE_END in text:
        text = text[: text.index(TUNE_START)] + block + text[text.index(TUNE_END) +
                                                             len(TUNE_END):]
    else:
        text = text.rstrip("\n") + f"\n\n{TUNE_HEADING}\n\n{block}\n"
    path.write_text(text)


def markdown(res: dict) -> str:
    m = res["machine"]
    L = [f"Machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, {m['gcc']}; "
         f"{m['date']}; mode {res['mode']}."
         + (f" Load average {m['load_before']:.2f} before, {m['load_after']:.2f} after the "
            "run: the cores were shared with other work, so timings are noisy (medians, "
            "with min–max); instruction counts are deterministic."
            if "load_before" in m else ""), ""]
    L += ["### Controller step cost", "",
          "| example | generated C [ns] | CasADi from Python [µs] | numpy [µs] | hand C [ns] | "
          "CasADi/C | numpy/C | generated/hand |", "|---|---|---|---|---|---|---|---|"]
    for k, r in res["step_cost"].items():
        f = lambda s, unit="": (f"{s['median']:.4g} ({s['min']:.4g}–{s['max']:.4g})"
                                if s else "n/a")
        rn = r.get("ratio_numpy_over_c")
        rh = r.get("ratio_generated_over_hand")
        L.append(f"| {k} | {f(r['c_ns'])} | {f(r['casadi_python_us'])} | {f(r['numpy_us'])} | "
                 f"{f(r.get('hand_c_ns'))} | {r['ratio_casadi_over_c']:.0f}× | "
                 f"{f'{rn:.0f}×' if rn else 'n/a'} | {f'{rh:.2f}' if rh else 'n/a'} |")
    L += side_by_side_md(res.get("side_by_side", {}))
    cg = res["callgrind"]
    L += ["", "### Instructions per step (callgrind), expensive regressor", ""]
    if "skipped" in cg:
        L.append(cg["skipped"])
    else:
        L += ["| law | instructions/step | relative to DCARC |", "|---|---|---|"]
        for k, v in cg.items():
            L.append(f"| {k} | {v['instructions_per_step']:.0f} | {v['relative_to_dcarc']:.2f} |")
    sc = res["scaling"]
    L += ["", "### Tool scaling", "",
          "| design | n | design + render [s], median (min–max) | SX instructions | "
          "kernel C lines |", "|---|---|---|---|---|"]
    for key in ("normal_form", "backstepping"):
        for n, v in sc[key].items():
            g = v["generate_s"]
            L.append(f"| {key} | {n} | {g['median']:.3g} ({g['min']:.3g}–{g['max']:.3g}) | "
                     f"{v['sx_instructions']} | {v['kernel_c_lines']} |")
    for key in ("normal_form_growth", "backstepping_growth"):
        if key in sc:
            g = sc[key]
            L.append(f"\n{key.replace('_growth', '')}: the control law grows by about "
                     f"{g['instructions_per_order']:.0f} SX instructions per order, i.e. linearly "
                     f"in n (×{g['per_order_factor']:.2f} per order over this range).")
    h = res["harness"]
    L += ["", "### Harness throughput", "",
          f"- closed loop, C backend: {h['c_steps_per_s']['median']:.3g} steps/s "
          f"(min {h['c_steps_per_s']['min']:.3g}, max {h['c_steps_per_s']['max']:.3g}) on "
          f"one core, {h.get('substeps', '?')} RK4 substep(s) per sample by the integration "
          "budget (target ≥ 1e6)"
          + (f"; with the former fixed 10 substeps "
             f"{h['c_steps_per_s_10_substeps']['median']:.3g} steps/s"
             if "c_steps_per_s_10_substeps" in h else ""),
          f"- plain Python loop calling the CasADi law: {h['python_steps_per_s']['median']:.3g} "
          f"steps/s; ratio {h['ratio_c_over_python']:.0f}×",
          f"- Monte Carlo: {h['monte_carlo_runs_per_s_1s_runs']:.3g} runs/s (1 s runs, "
          f"{h['cores']} cores)"]
    if "monte_carlo_s_per_run_2s_1core" in h:
        L.append(f"- one Monte Carlo run (2 s of plant time at T = 0.1 ms, checks "
                 f"included) costs {1e3 * h['monte_carlo_s_per_run_2s_1core']:.3g} ms of one "
                 "core: a 10⁵-run campaign is that × 10⁵ / (cores of the cluster)")
    dr = res.get("driver")
    if dr:
        g = lambda key: f"{dr[key]['median']:.3g} ({dr[key]['min']:.3g}–{dr[key]['max']:.3g})"
        L += ["", "### Python driver (ctypes), linear_motor, double", "",
              "| call | cost, median (min–max) | target |", "|---|---|---|",
              f"| `step(t, x, yd)`, lists | {g('step_list_us')} µs | ≤ 2 µs |",
              f"| `step(t, x, yd)`, numpy rows | {g('step_numpy_us')} µs | ≤ 2 µs |",
              f"| `step_k(k, x)`, list | {g('step_k_list_us')} µs | ≤ 2 µs |",
              f"| `step_batch(t, x, yd)` | {g('step_batch_ns_per_step')} ns per step | — |",
              f"| `step_k_batch(k, x)` | {g('step_k_batch_ns_per_step')} ns per step | — |",
              "", f"(The Python loop around the calls, indexing the inputs: "
              f"{dr['empty_loop_us']['median']:.2g} µs per iteration, included above.)"]
    fp = res["footprint"]
    L += ["", "### Footprint on Cortex-M4 (-Os, hard float)", ""]
    if "skipped" in fp:
        L.append(fp["skipped"])
    else:
        L += ["| controller | text | data | bss | stack of step [B] | soft-double helpers |",
              "|---|---|---|---|---|---|"]
        for k, v in fp.items():
            L.append(f"| {k} | {v['text']} | {v['data']} | {v['bss']} | {v['stack_step_bytes']} | "
                     f"{', '.join(v['double_helpers_used']) or 'none'} |")
    fpp = res.get("float_printer", {})
    L += ["", "### Single precision: CasADi's float typedef vs dcarc-gen's printer (Cortex-M4)",
          ""]
    if "skipped" in fpp:
        L.append(fpp["skipped"])
    elif fpp:
        L += ["| example | CasADi text [B] | soft-double calls | dcarc-gen text [B] | "
              "soft-double calls |", "|---|---|---|---|---|"]
        for k, v in fpp.items():
            a, b = v["casadi_float_typedef"], v["dcarc_gen_single"]
            fa = ", ".join(a["soft_double_helpers"] + a["double_libm"]) or "none"
            fb = ", ".join(b["soft_double_helpers"] + b["double_libm"]) or "none"
            L.append(f"| {k} | {a['text']} | {fa} | {b['text']} | {fb} |")
    em = res.get("emulated", {})
    L += ["", "### Instructions per step on emulated Cortex-M (unicorn, -O2)", "",
          "M4F: hard single-precision FPU (double runs in software); M0+: soft float. Cycles "
          "are estimated from each core's per-class table of its Technical Reference Manual "
          "(zero-wait memory; the M0+'s low figure with the single-cycle multiplier, its high "
          "one with the 32-cycle one); the rate is the largest sample rate with a 50 % CPU "
          "budget from the slowest step's high estimate, at 168 MHz (M4F) or 48 MHz (M0+).",
          ""]
    if "skipped" in em:
        L.append(em["skipped"])
    elif em:
        x86 = res.get("x86_step_k", {})
        L += ["| controller | steps | instructions min / median / max | est. cycles median "
              "(low–high) | largest rate, 50 % of the clock | x86-64 step_k [ns], double |",
              "|---|---|---|---|---|---|"]
        for k, v in em.items():
            xs_ = x86.get(k.split("/")[0])
            x86_txt = f"{xs_['median']:.3g} ({xs_['min']:.3g}–{xs_['max']:.3g})" if xs_ else "n/a"
            i, c = v["instructions"], v.get("cycles")
            cyc = (f"{c['median']:g} ({c['median_step_low']}–{c['median_step_high']})"
                   if c else "n/a")
            rate = (f"{v['rate_hz'] / 1e3:.4g} kHz at {v['clock_hz'] / 1e6:g} MHz"
                    if "rate_hz" in v else "n/a")
            L.append(f"| {k} | {v['steps']} | {i['min']} / {i['median']:g} / {i['max']} | "
                     f"{cyc} | {rate} | {x86_txt} |")
    return "\n".join(L) + "\n"


def side_by_side_md(sbs: dict) -> list:
    """The table of benchmarks/side_by_side.py: generated step vs hand-written law."""
    if not sbs:
        return []
    L = ["", "### Generated step vs hand-written law (same maths, no checks)", "",
         "x86-64: ns per call (gcc -O2, double), the two alternating in blocks of 2048 "
         "steps in one process, "
         "median (min–max) over the repetitions; the ratio is the median of the per-"
         "repetition ratios. Cortex-M4F: instructions per `step` (emulated, gcc -O2, single "
         "precision), median over the steps along the reference (deterministic).", "",
         "| law | x86 generated [ns] | x86 hand [ns] | x86 ratio (target) | x86 instructions "
         "generated / hand (callgrind) | M4F generated [instr] | M4F hand [instr] | M4F ratio "
         "(target) |", "|---|---|---|---|---|---|---|---|"]
    for k, v in sbs.items():
        x = v["x86"]
        f = lambda s: f"{s['median']:.3g} ({s['min']:.3g}–{s['max']:.3g})"
        ok = lambda r, t: f"{r:.2f} (≤ {t}: {'met' if r <= t else 'NOT met'})"
        m4 = v.get("m4_single")
        m4_txt = (f"{m4['generated']['median']:g} | {m4['hand']['median']:g} | "
                  f"{ok(m4['ratio'], v['target_m4'])}" if m4 else "n/a | n/a | n/a")
        cg = (f"{x['generated_instructions']:.0f} / {x['hand_instructions']:.0f} = "
              f"{x['instruction_ratio']:.2f}" if "instruction_ratio" in x else "n/a")
        L.append(f"| {k} | {f(x['generated_ns'])} | {f(x['hand_ns'])} | "
                 f"{ok(x['ratio']['median'], v['target_x86'])} | {cg} | {m4_txt} |")
    parts = [(k, v["m4_single"]["by_function"]) for k, v in sbs.items()
             if "by_function" in v.get("m4_single", {})]
    if parts:
        L += ["", "Where the generated step's M4F instructions go (median step), counted on a "
              "build that keeps the law out of line (`-DDCARC_<NAME>_NOINLINE`) so that its "
              "instructions can be told apart; the shipped build inlines it, which saves the "
              "call, its eight pointer arguments and the copies of its results:", "",
              "| law | API function (checks, state) | kernel (the law) | libm | hand law "
              "(law + libm) |", "|---|---|---|---|---|"]
        for k, bf in parts:
            L.append(f"| {k} | {bf['api']:g} | {bf['kernel']:g} | {bf['libm']:g} | "
                     f"{bf['hand_law']:g} + {bf['hand_libm']:g} |")
        L += ["", "The kernel does the law's maths in fewer instructions than the "
              "hand-written law (libm alike); the rest is the API function: NULL pointers, "
              "the state's magic, one range comparison per input (x against the domain, yd "
              "against its plausibility limits, t against the time window), the rate check, "
              "u finite (left out in double precision where interval arithmetic proves it), "
              "and the state update of the contract (θ̂, the last x, t, the flags, the step "
              "count), about the same number of instructions whatever the law."]
    for k, v in sbs.items():
        m4, x = v.get("m4_single"), v["x86"]
        if m4 and m4["ratio"] > v["target_m4"]:
            L.append(f"{k}: the M4F ratio {m4['ratio']:.2f} misses ×{v['target_m4']}.")
        if x["ratio"]["median"] > v["target_x86"]:
            L.append(f"{k}: the x86-64 ratio {x['ratio']['median']:.2f} misses "
                     f"×{v['target_x86']} (timed on a machine shared with other work: see the "
                     "load average above; callgrind's instruction ratio is deterministic).")
    if all(v["x86"]["ratio"]["median"] <= v["target_x86"] and
           v.get("m4_single", {}).get("ratio", 0) <= v["target_m4"] for v in sbs.values()):
        L.append("Both laws meet both targets. The timed x86-64 ratio is below the "
                 "instruction ratio: the checks and the state update run beside the law's "
                 "chain of dependent operations (tanh, then the products), not after "
                 "it.")
    return L


def plots(res: dict, out: Path) -> list:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    fig, ax = plt.subplots(figsize=(8, 4))
    names = list(res["step_cost"])
    c = [res["step_cost"][k]["c_ns"]["median"] for k in names]
    ca_ = [res["step_cost"][k]["casadi_python_us"]["median"] * 1e3 for k in names]
    xs = np.arange(len(names))
    ax.bar(xs - 0.2, c, 0.4, label="generated C")
    ax.bar(xs + 0.2, ca_, 0.4, label="CasADi from Python")
    ax.set_yscale("log")
    ax.set_xticks(xs, names, rotation=20, fontsize=8)
    ax.set_ylabel("ns per step")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "step_cost.png", dpi=100)
    plt.close(fig)
    files.append(out / "step_cost.png")
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for key in ("normal_form", "backstepping"):
        ns = sorted(res["scaling"][key])
        ax.plot(ns, [res["scaling"][key][n]["sx_instructions"] for n in ns], "o-", label=key)
        ax2.plot(ns, [res["scaling"][key][n]["generate_s"]["median"] for n in ns], "o-",
                 label=key)
    for a, lab in ((ax, "SX instructions of the control law"), (ax2, "design + render [s]")):
        a.set_yscale("log")
        a.set_xlabel("order n")
        a.set_ylabel(lab)
        a.legend()
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "scaling.png", dpi=100)
    plt.close(fig)
    files.append(out / "scaling.png")
    return files


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="small counts (CI)")
    ap.add_argument("--out", type=Path, default=HERE / "results")
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite results.md and BENCHMARKS.md from OUT/results.json")
    ap.add_argument("--only", choices=["tune"], default=None,
                    help="run one section only (tune: the tuning times), merge it into "
                         "OUT/results.json and update its block of BENCHMARKS.md")
    a = ap.parse_args(argv)
    if a.only == "tune":
        a.out.mkdir(parents=True, exist_ok=True)
        path = a.out / "results.json"
        res = json.loads(path.read_text()) if path.is_file() else {}
        res["tune_machine"] = machine()
        res["tune_mode"] = "smoke" if a.smoke else "full"
        res["tune"] = bench_tune(a.smoke)
        if not a.smoke:
            path.write_text(json.dumps(res, indent=2, default=str))
        md = tune_markdown({"machine": res["tune_machine"], "mode": res["tune_mode"],
                            "tune": res["tune"]})
        (a.out / ("tune.md" if not a.smoke else "tune-smoke.md")).write_text(md)
        if not a.smoke:
            update_tune_section(md)
        print(md)
        return 0
    if a.report_only:
        res = json.loads((a.out / "results.json").read_text())
        md = markdown(res)
        (a.out / "results.md").write_text(md)
        if res["mode"] == "full":
            write_benchmarks_md(md)
        print(md)
        return 0
    smoke = a.smoke
    out = a.out
    out.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("DCARC_GEN_CACHE", str(out / "cache"))
    work = Path(tempfile.mkdtemp(prefix="dcarc-bench-"))
    res = {"mode": "smoke" if smoke else "full", "machine": machine()}
    res["machine"]["load_before"] = os.getloadavg()[0]
    print("step cost ...", flush=True)
    res["step_cost"] = bench_step_cost(work, 20_000 if smoke else 1_000_000, 3 if smoke else 7,
                                       200 if smoke else 3000)
    print("generated vs hand-written, side by side ...", flush=True)
    res["side_by_side"] = bench_side_by_side(work, 20_000 if smoke else 1_000_000,
                                             3 if smoke else 9, 20 if smoke else 500)
    sbs = res["side_by_side"]["linear_motor"]["x86"]
    res["step_cost"]["linear_motor"]["hand_c_ns"] = sbs["hand_ns"]
    res["step_cost"]["linear_motor"]["ratio_generated_over_hand"] = sbs["ratio"]["median"]
    print("callgrind ...", flush=True)
    res["callgrind"] = bench_callgrind(work, 200 if smoke else 5000)
    print("scaling ...", flush=True)
    res["scaling"] = bench_scaling(range(1, 4) if smoke else range(1, 9),
                                   range(2, 4) if smoke else range(2, 6), 1 if smoke else 3)
    print("harness ...", flush=True)
    res["harness"] = bench_harness(0.2 if smoke else 5.0, 0.01 if smoke else 0.2,
                                   2 if smoke else 20, 2 if smoke else 5)
    print("driver ...", flush=True)
    res["driver"] = bench_driver(work, 2_000 if smoke else 20_000, 3 if smoke else 7)
    print("footprint ...", flush=True)
    res["footprint"] = bench_footprint(work)
    res["float_printer"] = bench_float_printer(work)
    print("emulated Cortex-M ...", flush=True)
    res["emulated"] = bench_emulated(work, 20 if smoke else 500,
                                     ["linear_motor"] if smoke else None)
    res["x86_step_k"] = bench_x86_step_k(work, 20_000 if smoke else 1_000_000,
                                         3 if smoke else 7)
    print("tune ...", flush=True)
    res["tune"] = bench_tune(smoke)
    res["machine"]["load_after"] = os.getloadavg()[0]
    (out / "results.json").write_text(json.dumps(res, indent=2, default=str))
    md = markdown(res)
    (out / "results.md").write_text(md)
    plots(res, out)
    if not smoke:
        write_benchmarks_md(md)
        update_tune_section(tune_markdown(res))
    print(md)
    shutil.rmtree(work, ignore_errors=True)
    return 0


EXPLAIN = """# Benchmarks

Regenerate everything with `python benchmarks/run.py` (after `pip install '.[test]'`;
valgrind and arm-none-eabi-gcc for the instruction counts and the footprint).
CI runs `python benchmarks/run.py --smoke` (small counts) through the test suite so
the script cannot rot; no number here is asserted by a test.

What each figure means:

- **Controller step cost**: median ns per `step` over 10⁶ calls in a C loop
  (`-O2`), with min–max over 7 repetitions, against the same law called as a
  CasADi `Function` from Python and a straightforward numpy implementation
  (`benchmarks/numpy_law.py`, checked against the generated code first). The
  "hand C" column of the linear motor is the side-by-side figure below.
- **Generated step vs hand-written law** (issue 15, `benchmarks/side_by_side.py`):
  hand-written C laws of the same maths (`benchmarks/hand_linear_motor.c`, and
  `benchmarks/hand_expensive.c` for the trigonometric law of
  `benchmarks/expensive_regressor.yaml`; `hand_law.h`: double, or float with
  `-DHM_SINGLE`), with none of the generated step's checks (NULL, state magic,
  NaN/Inf, plausibility, rate, time window, output finiteness) and none of its
  bookkeeping (flags, last sample, step count), checked to give the generated u
  first. x86-64: ns per call over the same 2048 inputs along the reference, the
  two alternating in blocks of 2048 steps in one process (the ratio is the median of
  the per-repetition ratios); Cortex-M4F: instructions per `step` in the emulator,
  single precision, and, on a build with the law kept out of line, split by where they
  run (the API function with its checks, the kernel, libm).
  Targets: ×1.15 on x86-64, ×1.3 on the M4F.
- **Python driver**: µs per call of the generated ctypes driver (`step`,
  `step_k`: preallocated argument buffers, no argtypes conversion) and ns per
  step of its batch calls (`step_batch`, `step_k_batch`: one C loop over N rows,
  compiled into the driver's library only). Target: ≤ 2 µs per call.
- **Instructions per step** (valgrind callgrind, deterministic): ARC vs DCARC
  vs DCARC with the off-line table (`step_k`) on a plant with trigonometric
  and exponential regressor terms (`benchmarks/expensive_regressor.yaml`):
  the paper's claim that desired compensation reduces on-line computation.
- **Tool scaling**: wall time of design + rendering, and the size of the
  control law (CasADi SX instructions, lines of the printed kernel) for
  normal-form chains of order n and for the backstepping design.
- **Harness throughput**: closed-loop controller steps per second on one core
  with the C backend (RK4 substeps per sample by the integration budget of
  docs/verification.md, and with the former fixed 10) against a plain Python
  loop calling the same CasADi law, and Monte Carlo runs per second on all
  cores. Target: ≥ 10⁶ steps/s.
- **Single precision**: the control law printed by CasADi with `casadi_real=float`
  against dcarc-gen's own printer, compiled for Cortex-M4: CasADi keeps double
  literals and double maths (software double on an M4's single-precision FPU);
  the printer does not (CASADI text also holds its API helpers).
- **Emulated Cortex-M**: instructions per `step_k` of every example on a Cortex-M4F
  (single and double precision) and a Cortex-M0+ (soft float), built with
  arm-none-eabi-gcc -O2 and run in the unicorn CPU emulator along the reference
  (`dcarc_gen.codegen.emulate`), with estimated cycles from each core's Technical
  Reference Manual per-class timings and the largest sample rate with half the CPU
  at 168 MHz (M4F) or 48 MHz (M0+), and beside them ns per `step_k` of the same
  controller on x86-64 (double, -O2). No hardware DWT counts: this machine has no
  Cortex-M board.
- **Footprint**: text/data/bss of each generated controller for Cortex-M4
  (`-Os`, hard float), double and single precision, the stack of `step`
  (its frame, the law inlined into it, plus the largest frame of what it calls,
  from `-fstack-usage`), and any soft-double helpers the object needs.

## Latest results

"""


KEPT_SECTION = "\n## Design speed: before and after the law-pipeline redesign\n"


def write_benchmarks_md(md: str) -> None:
    """Rewrite BENCHMARKS.md, keeping the section that ``design_speed.py`` maintains."""
    path = ROOT / "BENCHMARKS.md"
    old = path.read_text() if path.is_file() else ""
    kept = old[old.index(KEPT_SECTION):] if KEPT_SECTION in old else ""
    path.write_text(EXPLAIN + md.rstrip("\n") + "\n" + kept)


if __name__ == "__main__":
    sys.exit(main())
