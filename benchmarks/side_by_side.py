"""Issue 15: the generated step against a hand-written law of the same maths, side by side.

Two figures per law, both from one run of ``benchmarks/run.py``:

- x86-64 (gcc -O2, double): ns per call of the generated ``step`` and of the hand-written
  ``hm_step`` over the same 2048 inputs along the reference (x = x_d + 0.01, the time going
  forth and back so that every step is one sample from the last: the rate check passes),
  timed in the same process, the two alternating in blocks of 2048 steps (a change of the
  clock or of the machine's load between them then weighs on both alike);
- emulated Cortex-M4F (arm-none-eabi-gcc -O2, single precision): instructions of the
  generated ``step`` and of the hand-written float law on the same inputs
  (``dcarc_gen.codegen.emulate``; deterministic).

The hand-written laws (``hand_linear_motor.c``, ``hand_expensive.c``, ``hand_law.h``) are
what an expert writes for these plants: the same maths with no input, plausibility or
output checks, the projection clamped by plain comparisons. Both are checked to give the
generated u first.
"""

from __future__ import annotations

import statistics
import subprocess
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

# label -> (spec, hand-written law)
LAWS = {"linear_motor": (ROOT / "examples" / "linear_motor.yaml", HERE / "hand_linear_motor.c"),
        "expensive (trig)": (HERE / "expensive_regressor.yaml", HERE / "hand_expensive.c")}
TARGET_X86 = 1.15
TARGET_M4 = 1.3

MAIN = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "dcarc_NAME.h"
#include "hand_law.h"
#define M 1025
#define L 2048
static dcarc_real X[M][DCARC_UNAME_NX], YD[M][DCARC_UNAME_NYD], TT[M];
static int P[L];
static const hm_real TH0[HM_NP] = { HM_TH0S };
static double now(void) { struct timespec ts; clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec; }
int main(int argc, char **argv) {
  long N = atol(argv[1]), k; int R = atoi(argv[2]), r, i, j, bad = 0;
  dcarc_NAME_state s; hm_state hs; dcarc_real u = 0; double acc = 0;
  for (j = 0; j < M; ++j) {
    TT[j] = (dcarc_real)j * DCARC_UNAME_SAMPLE_TIME;
    dcarc_NAME_reference(TT[j], YD[j]);
    for (i = 0; i < DCARC_UNAME_NX; ++i) X[j][i] = YD[j][i] + (dcarc_real)0.01;
  }
  for (k = 0; k < L; ++k) P[k] = k < M ? (int)k : 2 * (M - 1) - (int)k;
  if (argc > 3 && argv[3][0] != 'c') {  /* gen / hand: N steps of one law (callgrind) */
    if (argv[3][0] == 'g') {
      dcarc_NAME_init(&s, X[0], YD[0]);
      for (k = 1; k <= N; ++k) { j = P[k & (L - 1)];
        bad += dcarc_NAME_step(&s, TT[j], X[j], YD[j], &u) != 0; acc += u; }
    } else {
      for (i = 0; i < HM_NP; ++i) hs.theta_hat[i] = TH0[i];
      for (k = 1; k <= N; ++k) { j = P[k & (L - 1)]; acc += hm_step(&hs, X[j], YD[j]); }
    }
    fprintf(stderr, "%g\n", acc);
    return bad != 0;
  }
  if (argc > 3) {  /* check mode: u of both along the inputs */
    dcarc_NAME_init(&s, X[0], YD[0]);
    for (i = 0; i < HM_NP; ++i) hs.theta_hat[i] = TH0[i];
    for (k = 1; k < L; ++k) {
      j = P[k];
      bad += dcarc_NAME_step(&s, TT[j], X[j], YD[j], &u) != 0;
      printf("%.17g %.17g\n", (double)u, (double)hm_step(&hs, X[j], YD[j]));
    }
    return bad;
  }
  for (r = 0; r < R; ++r) {  /* the two laws alternate in blocks of L steps */
    double t0, tg = 0, th = 0;
    long done;
    dcarc_NAME_init(&s, X[0], YD[0]);
    for (i = 0; i < HM_NP; ++i) hs.theta_hat[i] = TH0[i];
    for (done = 0; done < N; done += L) {
      t0 = now();
      for (k = done + 1; k <= done + L; ++k) {
        j = P[k & (L - 1)];
        bad += dcarc_NAME_step(&s, TT[j], X[j], YD[j], &u) != 0;
        acc += u;
      }
      tg += now() - t0;
      t0 = now();
      for (k = done + 1; k <= done + L; ++k) {
        j = P[k & (L - 1)];
        acc += hm_step(&hs, X[j], YD[j]);
      }
      th += now() - t0;
    }
    printf("gen %.4f\n", 1e9 * tg / (double)done);
    printf("hand %.4f\n", 1e9 * th / (double)done);
  }
  fprintf(stderr, "%g %d\n", acc, bad);
  return bad != 0;
}
"""

EMU_HARNESS = r"""
#include "hand_law.h"
hm_state emu_state;
hm_real emu_x[2];
hm_real emu_yd[3];
hm_real emu_t;
hm_real emu_u;
unsigned long long emu_k;
int emu_rc;
static const hm_real th0[HM_NP] = { HM_TH0S };
void emu_init(void) { int i; for (i = 0; i < HM_NP; ++i) emu_state.theta_hat[i] = th0[i];
  emu_rc = 0; }
void emu_step(void) { emu_u = hm_step(&emu_state, emu_x, emu_yd); emu_rc = 0; }
void emu_step_k(void) { }
void emu_reference(void) { }
void _start(void) { for (;;) { } }
"""


def hand_defines(d) -> list[str]:
    """The design constants of a hand-written law as -D flags (from the design report)."""
    lin, c = d.lin, d.spec.controller
    vals = {"HM_NP": d.n_p, "HM_L1": lin.l[0], "HM_KS1": d.gains.gain[1],
            "HM_BTP": (lin.B_xi.T @ lin.P_xi).item(), "HM_DELTA": float(d.spec.plant.delta),
            "HM_EPS": c.epsilon}
    for i in range(d.n_p):
        vals[f"HM_TM{i}"] = d.theta_max[i] - d.theta_min[i]
        vals[f"HM_TG{i}"] = c.sample_time * d.adaptation.gamma[i]
        vals[f"HM_LO{i}"] = d.theta_min[i]
        vals[f"HM_HI{i}"] = d.theta_max[i]
    out = [f"-D{k}={v}" if k == "HM_NP" else f"-D{k}={float(v)!r}" for k, v in vals.items()]
    th0 = ",".join(repr(float(v)) for v in d.theta0)
    return out + [f"-DHM_TH0S={th0}"]


def _stats(values) -> dict:
    v = sorted(float(x) for x in values)
    return {"median": statistics.median(v), "min": v[0], "max": v[-1], "n": len(v)}


def x86(d, folder: Path, hand: Path, work: Path, N: int, R: int) -> dict:
    """ns per step of the generated step and of the hand law, interleaved in one process."""
    from dcarc_gen.codegen import build

    name = d.name
    main = work / f"sbs_{name}.c"
    main.write_text(MAIN.replace("UNAME", name.upper()).replace("NAME", name))
    exe = work / f"sbs_{name}"
    build.run(["gcc", "-O2", "-std=c99", f"-I{folder}", f"-I{HERE}", *hand_defines(d), main,
               hand, *build.sources(folder), "-lm", "-o", exe])
    check = subprocess.run([str(exe), "1", "1", "check"], capture_output=True, text=True)
    if check.returncode != 0:
        raise RuntimeError(f"{name}: the generated step failed on the benchmark inputs")
    for line in check.stdout.split("\n"):
        if line:
            g, h = (float(v) for v in line.split())
            if abs(g - h) > 1e-9 * max(1.0, abs(g)):
                raise RuntimeError(f"{name}: the hand-written law gives u = {h!r}, the "
                                   f"generated {g!r}")
    out = subprocess.run([str(exe), str(N), str(R)], capture_output=True, text=True,
                         check=True).stdout.split("\n")
    gen = [float(ln.split()[1]) for ln in out if ln.startswith("gen ")]
    hnd = [float(ln.split()[1]) for ln in out if ln.startswith("hand ")]
    ratios = [g / h for g, h in zip(gen, hnd)]
    out = {"generated_ns": _stats(gen), "hand_ns": _stats(hnd), "ratio": _stats(ratios),
           "ratio_of_medians": statistics.median(gen) / statistics.median(hnd)}
    out.update(_callgrind(exe, work))
    return out


def _callgrind(exe: Path, work: Path) -> dict:
    """x86-64 instructions per step of each law (valgrind callgrind, deterministic): the
    difference of a 4000- and a 2000-step run over 2000."""
    import re
    import shutil

    if shutil.which("valgrind") is None:
        return {}
    out = {}
    for law in ("gen", "hand"):
        counts = []
        for n in (2000, 4000):
            cg = work / f"cg.{exe.name}.{law}.{n}"
            subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}",
                            str(exe), str(n), "1", law], capture_output=True, check=True)
            m = re.search(r"^(?:summary|totals):\s*(\d+)", cg.read_text(), re.M)
            assert m is not None
            counts.append(int(m.group(1)))
        out[f"{'generated' if law == 'gen' else 'hand'}_instructions"] = \
            (counts[1] - counts[0]) / 2000
    out["instruction_ratio"] = out["generated_instructions"] / out["hand_instructions"]
    return out


def _split(emu, name: str) -> dict:
    """Instructions of the emulator's last call by where they ran: the controller's API
    file (dcarc_<name>.c: step and its helpers), its kernel (dcarc_<name>__k_*), libm and
    the rest (the hand-written law)."""
    spans = sorted((a, a + n, sym) for sym, (a, n) in emu._sym.items() if n)
    out = {"api": 0, "kernel": 0, "libm": 0, "hand_law": 0}
    starts = [a for a, _, _ in spans]
    import bisect

    for addr, count in emu._counts.items():
        i = bisect.bisect_right(starts, addr) - 1
        sym = spans[i][2] if i >= 0 and addr < spans[i][1] else ""
        if sym.startswith(f"dcarc_{name}__k_"):
            out["kernel"] += count
        elif sym.startswith("dcarc_") or sym in ("dcarc_finite", "dcarc_input_status"):
            out["api"] += count
        elif sym == "hm_step":
            out["hand_law"] += count
        else:
            out["libm"] += count
    return out


def m4_single(d, spec_bytes: bytes, hand: Path, work: Path, n_steps: int) -> dict:
    """Instructions per step on the emulated Cortex-M4F, single precision, both laws."""
    from dcarc_gen.codegen import CConfig, generate
    from dcarc_gen.codegen.emulate import TARGETS, Emulator, build_elf, profile, reference_samples

    folder = generate(d, spec_bytes, work / f"sbs-m4-{d.name}", CConfig(precision="single"),
                      force=True)
    ref = reference_samples(folder, "single", n_steps)
    gen = profile(folder, "single", ref["x0"], ref["yd0"], ref["x"], ts=ref["t"],
                  yds=ref["yd"])
    if gen["init_rc"] != 0 or any(rc != 0 for rc in gen["rc"]):
        raise RuntimeError(f"{d.name}: the emulated generated step failed")
    # the same run, split by function: built with the law kept out of line (it is inlined
    # into step otherwise), which costs the call and the copies the inlined build saves
    with tempfile.TemporaryDirectory() as tmp:
        emu = Emulator(build_elf(folder, Path(tmp), defines=[f"DCARC_{d.name.upper()}_NOINLINE"]),
                       "single", "m4f")
        emu.init(ref["x0"], ref["yd0"])
        split = []
        for t, x, yd in zip(ref["t"], ref["x"], ref["yd"]):
            total = emu.step(t, x, yd).instructions
            split.append((total, _split(emu, d.name)))
    split.sort(key=lambda item: item[0])
    by_function = dict(split[len(split) // 2][1])
    with tempfile.TemporaryDirectory() as tmp:
        harness = Path(tmp) / "hand_harness.c"
        harness.write_text(EMU_HARNESS)
        elf = Path(tmp) / "hand.elf"
        subprocess.run(["arm-none-eabi-gcc", *TARGETS["m4f"], "-std=c99", f"-I{HERE}",
                        "-DHM_SINGLE", *hand_defines(d), "-nostartfiles",
                        "-specs=nosys.specs", "-Wl,-e,_start", str(harness), str(hand),
                        "-lm", "-o", str(elf)], check=True, capture_output=True, text=True)
        emu = Emulator(elf, "single", "m4f")
        emu.init(ref["x0"], ref["yd0"])
        steps, hand_split = [], []
        for t, x, yd in zip(ref["t"], ref["x"], ref["yd"]):
            steps.append(emu.step(t, x, yd))
            hs = _split(emu, d.name)
            hand_split.append((steps[-1].instructions, hs["hand_law"], hs["libm"]))
    hand_split.sort()
    by_function["hand_law"], by_function["hand_libm"] = hand_split[len(hand_split) // 2][1:]
    for k, (g, h) in enumerate(zip(gen["u"], (s.u for s in steps))):
        if abs(g - h) > 1e-3 * max(1.0, abs(g)):
            raise RuntimeError(f"{d.name}: emulated hand law u = {h!r} at step {k}, "
                               f"generated {g!r}")
    counts = [s.instructions for s in steps]
    hand_i = {"min": min(counts), "median": statistics.median(counts), "max": max(counts)}
    return {"steps": len(counts), "generated": gen["instructions"], "hand": hand_i,
            "generated_mix": gen["mix"], "by_function": by_function,
            "ratio": gen["instructions"]["median"] / hand_i["median"]}


def run(work: Path, N: int, R: int, n_steps: int, arm: bool) -> dict:
    """Both figures for every law of :data:`LAWS`."""
    from dcarc_gen.codegen import CConfig, generate
    from dcarc_gen.design import design
    from dcarc_gen.spec import load_spec

    out = {}
    for label, (spec, hand) in LAWS.items():
        d = design(load_spec(spec))
        folder = generate(d, spec.read_bytes(), work / f"sbs-x86-{d.name}", CConfig(),
                          force=True)
        row = {"x86": x86(d, folder, hand, work, N, R), "target_x86": TARGET_X86,
               "target_m4": TARGET_M4}
        if arm:
            row["m4_single"] = m4_single(d, spec.read_bytes(), hand, work, n_steps)
        out[label] = row
    return out


if __name__ == "__main__":
    import json
    import sys

    sys.path.insert(0, str(ROOT))
    with tempfile.TemporaryDirectory() as tmp:
        res = run(Path(tmp), int(sys.argv[1]) if len(sys.argv) > 1 else 200_000, 5, 100, True)
    for k, v in res.items():
        m4 = v.get("m4_single", {})
        print(f"{k}: x86 {v['x86']['generated_ns']['median']:.2f} / "
              f"{v['x86']['hand_ns']['median']:.2f} ns = {v['x86']['ratio']['median']:.3f}  "
              f"M4 {m4.get('generated', {}).get('median')} / {m4.get('hand', {}).get('median')}"
              f" = {m4.get('ratio', 0):.3f}")
    if "-v" in sys.argv:
        print(json.dumps(res, indent=1, default=str))
