"""Instruction counts of a generated controller on an emulated Cortex-M (issue 15).

The generated folder is cross-compiled with ``arm-none-eabi-gcc`` together with a tiny
bare-metal harness (no start-up code: the ELF's loadable segments are copied into the
emulator's memory, ``.bss`` is zero because fresh memory is), loaded with pyelftools into
unicorn (Thumb, M-class, Cortex-M4 model, FPU enabled through CPACR/FPEXC) and each API
call is run as its own ``emu_start``. A code hook counts every instruction executed
inside the controller (the harness wrapper's own instructions are excluded) and capstone
classifies them, which gives instructions per step and an instruction mix.

The estimated cycle count (:func:`estimate_cycles`) multiplies that mix by a per-class
Cortex-M4 table taken from the ARM *Cortex-M4 Technical Reference Manual*, chapter
"Programmers Model", section "Instruction set summary" (the table of cycle counts of the
Cortex-M4 instructions: data processing 1, multiply 1, divide 2-12, single load/store 2
with neighbouring ones pipelining to 1, multiple load/store 1+N, branches 1+P with P the
pipeline refill of 1 to 3 cycles) and chapter "Floating Point Unit", section "FPU
instruction set" (most single-precision operations 1 cycle, multiply-accumulate 3,
VDIV/VSQRT 14, VLDR/VSTR 2, VLDM/VSTM/VPUSH/VPOP 1+N). Taken branches are told apart
from not-taken ones by watching the next executed address.

Error range: the estimate brackets the core's own cycles between ``cycles_low`` (every
load pipelined, P = 1, divides 2) and ``cycles_high`` (no pipelining, P = 3, divides 12);
``cycles`` is the middle guess (loads 2, P = 2, divides 7). It ignores flash wait states
and caches (a part at 168 MHz with 5 wait states and no ART accelerator can be well over
``cycles_high``), bus contention, interrupts and the FPU's lazy stacking. On zero-wait
memory a measured DWT cycle count should lie between the low and high figures; this has
not been checked against hardware here (no Cortex-M board on this machine).
"""

from __future__ import annotations

import math
import shutil
import statistics
import struct
import subprocess
import tempfile
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dcarc_gen.codegen.build import require_tool
from dcarc_gen.codegen.folder import CodegenError

CORTEX_M4F = ("-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-O2")
CORTEX_M0PLUS = ("-mcpu=cortex-m0plus", "-mthumb", "-mfloat-abi=soft", "-O2")
TARGETS = {"m4f": CORTEX_M4F, "m0plus": CORTEX_M0PLUS}
ARM_HINT = ("install it (Debian/Ubuntu: apt-get install gcc-arm-none-eabi "
            "libnewlib-arm-none-eabi)")

STACK_TOP = 0x7000_0000
STACK_SIZE = 0x10000
RETURN = 0x6F00_0000  # the wrappers return here (LR); a page of nothing but this marker

CLASSES = ("alu", "mul", "div", "load", "store", "load_store_multiple", "branch", "call",
           "fpu", "fpu_mac", "fpu_div_sqrt", "fpu_load_store", "other")

HARNESS = """\
#include "dcarc_{n}.h"
dcarc_{n}_state emu_state;
dcarc_real emu_x[{nx}];
dcarc_real emu_yd[{nyd}];
dcarc_real emu_t;
dcarc_real emu_u;
uint64_t emu_k;
int emu_rc;
void emu_init(void) {{ emu_rc = dcarc_{n}_init(&emu_state, emu_x, emu_yd); }}
void emu_step(void) {{ emu_rc = dcarc_{n}_step(&emu_state, emu_t, emu_x, emu_yd, &emu_u); }}
void emu_step_k(void) {{ emu_rc = dcarc_{n}_step_k(&emu_state, emu_k, emu_x, &emu_u); }}
void emu_reference(void) {{ dcarc_{n}_reference(emu_t, emu_yd); }}
void _start(void) {{ for (;;) {{ }} }}
"""


def arm_available() -> bool:
    """Whether ``arm-none-eabi-gcc`` is on PATH."""
    return shutil.which("arm-none-eabi-gcc") is not None


def _define(header: str, macro: str) -> int:
    for line in header.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] == "#define" and parts[1] == macro:
            return int(parts[2])
    raise ValueError(f"{macro} not found in the generated header")


def build_elf(folder: Path, out: Path, target: str = "m4f",
              defines: Sequence[str] = ()) -> Path:
    """Cross-compile a generated folder and the harness into ``out/<name>.elf``.

    Parameters
    ----------
    folder : Path
        A generated controller folder (``dcarc_<name>.c`` and its kernel header).
    out : Path
        Build directory (created).
    target : str
        ``"m4f"`` (Cortex-M4F, hard float) or ``"m0plus"`` (Cortex-M0+, soft float).
    defines : sequence of str
        Extra ``-D`` flags (e.g. ``DCARC_<NAME>_NOINLINE``, to tell the law's instructions
        from the API function's).

    Returns
    -------
    Path
        The linked ELF.
    """
    require_tool("arm-none-eabi-gcc", ARM_HINT, "the Cortex-M emulation")
    name = folder.name
    header = (folder / f"dcarc_{name}.h").read_text()
    if f"dcarc_{name}_reference(" not in header:
        raise CodegenError("the emulation harness drives the controller along its reference: "
                           "a reference-envelope controller has none (its caller brings yd)")
    out.mkdir(parents=True, exist_ok=True)
    harness = out / "emu_harness.c"
    harness.write_text(HARNESS.format(n=name, nx=_define(header, f"DCARC_{name.upper()}_NX"),
                                      nyd=_define(header, f"DCARC_{name.upper()}_NYD")))
    elf = out / f"{name}.elf"
    sources = sorted(str(p) for p in folder.glob("*.c"))
    subprocess.run(["arm-none-eabi-gcc", *TARGETS[target], "-std=c99", "-I", str(folder),
                    *(f"-D{v}" for v in defines), "-nostartfiles", "-specs=nosys.specs",
                    "-Wl,-e,_start",
                    str(harness), *sources, "-lm", "-o", str(elf)],
                   check=True, capture_output=True, text=True)
    return elf


@dataclass
class CallCount:
    """What one emulated API call executed."""

    rc: int
    u: float
    instructions: int
    mix: Counter[str] = field(default_factory=Counter)


class Emulator:
    """A linked controller ELF in unicorn; each API call runs as one ``emu_start``.

    Parameters
    ----------
    elf : Path
        From :func:`build_elf`.
    precision : str
        ``"single"`` or ``"double"`` (the size of ``dcarc_real``).
    target : str
        ``"m4f"`` or ``"m0plus"``: the CPU model unicorn emulates (the M0+ build is
        ARMv6-M Thumb, which the Cortex-M0 model runs; no FPU is used).
    """

    def __init__(self, elf: Path, precision: str = "single", target: str = "m4f") -> None:
        import capstone
        import unicorn
        import unicorn.arm_const as arm

        mod: Any = unicorn  # unicorn's bindings are untyped
        from elftools.elf.elffile import ELFFile

        self._fmt = "<f" if precision == "single" else "<d"
        uc: Any = mod.Uc(mod.UC_ARCH_ARM, mod.UC_MODE_THUMB | mod.UC_MODE_MCLASS)
        self._uc: Any = uc
        uc.ctl_set_cpu_model(arm.UC_CPU_ARM_CORTEX_M4 if target == "m4f"
                             else arm.UC_CPU_ARM_CORTEX_M0)
        self._sym: dict[str, tuple[int, int]] = {}
        with open(elf, "rb") as fh:
            ef = ELFFile(fh)
            mapped: set[int] = set()
            for seg in ef.iter_segments():
                if seg["p_type"] != "PT_LOAD" or seg["p_memsz"] == 0:
                    continue
                lo = seg["p_vaddr"] & ~0xFFF
                hi = (seg["p_vaddr"] + seg["p_memsz"] + 0xFFF) & ~0xFFF
                for page in range(lo, hi, 0x1000):
                    if page not in mapped:
                        uc.mem_map(page, 0x1000)
                        mapped.add(page)
                uc.mem_write(seg["p_vaddr"], seg.data())
            symtab: Any = ef.get_section_by_name(".symtab")
            for s in symtab.iter_symbols():
                if s.name:
                    self._sym[s.name] = (s["st_value"] & ~1, s["st_size"])
        uc.mem_map(STACK_TOP - STACK_SIZE, STACK_SIZE)
        uc.mem_map(RETURN, 0x1000)
        uc.mem_write(RETURN, b"\x00\xbf" * 8)  # nop; emu_start stops before it runs
        if target == "m4f":
            uc.reg_write(arm.UC_ARM_REG_C1_C0_2,
                         uc.reg_read(arm.UC_ARM_REG_C1_C0_2) | (0xF << 20))
            uc.reg_write(arm.UC_ARM_REG_FPEXC, 0x4000_0000)
        self._arm = arm
        self._cs = capstone.Cs(capstone.CS_ARCH_ARM,
                               capstone.CS_MODE_THUMB | capstone.CS_MODE_MCLASS)
        self._cs.detail = True
        self._class: dict[int, str] = {}
        self._units: dict[int, int] = {}
        self._counts: Counter[int] = Counter()
        self._taken: Counter[int] = Counter()
        self._last = (0, 0)
        self._skip: list[tuple[int, int]] = [self._sym[w] for w in
                                             ("emu_init", "emu_step", "emu_step_k",
                                              "emu_reference")]
        uc.hook_add(mod.UC_HOOK_CODE, self._hook)

    # ---------------------------------------------------------------- emulation

    def _hook(self, uc: Any, address: int, size: int, user: Any) -> None:
        last, last_size = self._last
        if last and address != last + last_size:
            self._taken[last] += 1
        self._last = (address, size)
        for lo, n in self._skip:
            if lo <= address < lo + n:
                self._last = (0, 0)
                return
        self._counts[address] += 1

    def _classify(self, address: int) -> tuple[str, int]:
        code = bytes(self._uc.mem_read(address, 4))
        insn = next(self._cs.disasm(code, address, 1))
        m = insn.mnemonic.split(".")[0]
        n_ops = len(insn.operands)
        if m in ("vdiv", "vsqrt"):
            return "fpu_div_sqrt", 1
        if m in ("vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"):
            return "fpu_mac", 1
        if m in ("vldr", "vstr"):
            return "fpu_load_store", 1
        if m in ("vpush", "vpop", "vldmia", "vldmdb", "vstmia", "vstmdb", "vldm", "vstm"):
            return "fpu_load_store", n_ops - (0 if m in ("vpush", "vpop") else 1)
        if m.startswith("v"):
            return "fpu", 1
        if m in ("bl", "blx"):
            return "call", 1
        if m in ("push", "pop", "ldm", "stm", "ldmia", "stmia", "ldmdb", "stmdb"):
            return "load_store_multiple", n_ops - (0 if m in ("push", "pop") else 1)
        if m in ("b", "bx", "cbz", "cbnz", "tbb", "tbh") or (
                len(m) == 3 and m[0] == "b" and m not in ("bic", "bfi", "bfc")):
            return "branch", 1
        if m.startswith("ldr") or m.startswith("ldrex"):
            return "load", 1
        if m.startswith("str"):
            return "store", 1
        if m in ("udiv", "sdiv"):
            return "div", 1
        if m in ("mul", "mla", "mls", "umull", "smull", "umlal", "smlal", "muls"):
            return "mul", 1
        if m in ("nop", "bkpt", "svc", "wfi", "wfe", "dmb", "dsb", "isb"):
            return "other", 1
        return "alu", 1

    def _write(self, symbol: str, values: Iterable[float], fmt: str | None = None) -> None:
        f = fmt or self._fmt
        data = b"".join(struct.pack(f, v) for v in values)
        self._uc.mem_write(self._sym[symbol][0], data)

    def _read(self, symbol: str, fmt: str) -> Any:
        addr = self._sym[symbol][0]
        return struct.unpack(fmt, bytes(self._uc.mem_read(addr, struct.calcsize(fmt))))[0]

    def _call(self, wrapper: str) -> CallCount:
        arm = self._arm
        self._counts.clear()
        self._taken.clear()
        self._last = (0, 0)
        self._uc.reg_write(arm.UC_ARM_REG_SP, STACK_TOP - 64)
        self._uc.reg_write(arm.UC_ARM_REG_LR, RETURN | 1)
        self._uc.emu_start(self._sym[wrapper][0] | 1, RETURN, count=10_000_000)
        mix: Counter[str] = Counter()
        for address, n in self._counts.items():
            if address not in self._class:
                cls, units = self._classify(address)
                self._class[address] = cls
                self._units[address] = units
            cls = self._class[address]
            mix[cls] += n
            mix[cls + "_units"] += n * self._units[address]
            if cls in ("branch", "call", "load_store_multiple"):
                mix[cls + "_taken"] += self._taken[address]
        return CallCount(rc=self._read("emu_rc", "<i"), u=float(self._read("emu_u", self._fmt)),
                         instructions=sum(self._counts.values()), mix=mix)

    def reals(self, symbol: str, n: int) -> list[float]:
        """The first ``n`` ``dcarc_real`` values at a harness symbol (``emu_state`` starts
        with ``theta_hat``)."""
        size = struct.calcsize(self._fmt)
        raw = bytes(self._uc.mem_read(self._sym[symbol][0], n * size))
        return [float(struct.unpack_from(self._fmt, raw, i * size)[0]) for i in range(n)]

    def reference(self, t: float, nyd: int) -> list[float]:
        """``dcarc_<name>_reference(t, yd)``: the ``nyd`` reference derivatives at ``t``."""
        self._write("emu_t", [t])
        self._call("emu_reference")
        return self.reals("emu_yd", nyd)

    def init(self, x0: Sequence[float], yd0: Sequence[float]) -> CallCount:
        """``dcarc_<name>_init(&state, x0, yd0)``."""
        self._write("emu_x", x0)
        self._write("emu_yd", yd0)
        return self._call("emu_init")

    def step(self, t: float, x: Sequence[float], yd: Sequence[float]) -> CallCount:
        """``dcarc_<name>_step(&state, t, x, yd, &u)``."""
        self._write("emu_t", [t])
        self._write("emu_x", x)
        self._write("emu_yd", yd)
        return self._call("emu_step")

    def step_k(self, k: int, x: Sequence[float]) -> CallCount:
        """``dcarc_<name>_step_k(&state, k, x, &u)``."""
        self._uc.mem_write(self._sym["emu_k"][0], struct.pack("<Q", k))
        self._write("emu_x", x)
        return self._call("emu_step_k")


# -------------------------------------------------------------------- cycles

def estimate_cycles(mix: Counter[str] | dict[str, int]) -> dict[str, int]:
    """Cortex-M4 cycle estimate of an instruction mix (see the module docstring).

    Parameters
    ----------
    mix : Counter
        A :attr:`CallCount.mix` (or the sum of several).

    Returns
    -------
    dict
        ``cycles`` (the middle guess), ``cycles_low`` and ``cycles_high``.
    """
    def g(key: str) -> int:
        return int(mix.get(key, 0))

    out = {}
    for label, load, p, div in (("cycles_low", 1, 1, 2), ("cycles", 2, 2, 7),
                                ("cycles_high", 2, 3, 12)):
        c = (g("alu") + g("mul") + g("other") + g("fpu") + div * g("div")
             + load * (g("load") + g("store"))
             + g("load_store_multiple") + g("load_store_multiple_units")
             + p * g("load_store_multiple_taken")  # pop {.., pc}
             + g("branch") + p * g("branch_taken") + g("call") + p * g("call_taken")
             + 3 * g("fpu_mac") + 14 * g("fpu_div_sqrt")
             + load * g("fpu_load_store")
             + (g("fpu_load_store_units") - g("fpu_load_store")))
        out[label] = c
    return out


def estimate_cycles_m0plus(mix: Counter[str] | dict[str, int]) -> dict[str, int]:
    """Cortex-M0+ cycle estimate of an instruction mix (soft float: no FPU classes occur).

    From the ARM *Cortex-M0+ Technical Reference Manual*, "Instruction set summary":
    data processing 1, single load/store 2, LDM/STM/PUSH/POP 1+N (POP with PC 3+N),
    branches 1 not taken and 2 taken (a two-stage pipeline: P = 1), BL 3, BX/BLX 2, and
    MULS 1 with the single-cycle multiplier or 32 with the small one (an implementation
    option). No divide instruction exists (the library's division routines are counted
    instruction by instruction). ``cycles_low`` and ``cycles`` assume the fast multiplier,
    ``cycles_high`` the small one and every branch and call taken; none includes flash
    wait states (zero-wait memory, as the M4 figures).
    """
    def g(key: str) -> int:
        return int(mix.get(key, 0))

    base = (g("alu") + g("other") + 2 * (g("load") + g("store")) + g("load_store_multiple")
            + g("load_store_multiple_units") + 2 * g("load_store_multiple_taken"))
    low = base + g("mul") + g("branch") + g("branch_taken") + g("call") + g("call_taken") * 2
    high = base + 32 * g("mul") + 2 * g("branch") + 3 * g("call") + 2 * g("div")
    return {"cycles_low": low, "cycles": low, "cycles_high": high}


def mix_summary(mix: Counter[str]) -> dict[str, int]:
    """Instruction counts per class (without the bookkeeping ``*_units``/``*_taken``)."""
    return {c: int(mix[c]) for c in CLASSES if mix.get(c)}


def reference_samples(folder: Path, precision: str, n_steps: int, offset: float = 0.01,
                      target: str = "m4f") -> dict[str, Any]:
    """The reference trajectory of :func:`reference_inputs` with its time stamps and yd.

    Returns
    -------
    dict
        ``x0``, ``yd0`` (for init), and per step k = 1 … n_steps: ``t`` (k T), ``x``
        (x_d(k T) + offset) and ``yd`` (the reference at k T, what ``step`` takes).
    """
    name = folder.name
    header = (folder / f"dcarc_{name}.h").read_text()
    nx = _define(header, f"DCARC_{name.upper()}_NX")
    nyd = _define(header, f"DCARC_{name.upper()}_NYD")
    ts = float(next(ln.split()[2].rstrip("fFlL") for ln in header.splitlines()
                    if ln.startswith(f"#define DCARC_{name.upper()}_SAMPLE_TIME ")))
    with tempfile.TemporaryDirectory() as tmp:
        emu = Emulator(build_elf(folder, Path(tmp), target), precision, target)
        yd0 = emu.reference(0.0, nyd)
        times, xs, yds = [], [], []
        for k in range(1, n_steps + 1):
            yd = emu.reference(k * ts, nyd)
            times.append(k * ts)
            yds.append(yd)
            xs.append([(yd[i] if i < nyd else 0.0) + offset for i in range(nx)])
    x0 = [(yd0[i] if i < nyd else 0.0) + offset for i in range(nx)]
    return {"x0": x0, "yd0": yd0, "t": times, "x": xs, "yd": yds}


def reference_inputs(folder: Path, precision: str, n_steps: int, offset: float = 0.01,
                     target: str = "m4f") -> tuple[list[float], list[float],
                                                  list[list[float]]]:
    """(x0, yd0, xs): the reference trajectory ``x = x_d(k T) + offset`` (a constant
    tracking error, so the rate plausibility check sees only the reference's own
    motion), from the emulated ``dcarc_<name>_reference`` (x_d leads yd)."""
    r = reference_samples(folder, precision, n_steps, offset, target)
    return r["x0"], r["yd0"], r["x"]


def profile(folder: Path, precision: str, x0: Sequence[float], yd0: Sequence[float],
            xs: Sequence[Sequence[float]], target: str = "m4f",
            k0: int = 1, ts: Sequence[float] | None = None,
            yds: Sequence[Sequence[float]] | None = None) -> dict[str, Any]:
    """Build, init and run ``step_k(k0 + i, xs[i])``: instructions and cycles per step.

    With ``ts`` and ``yds`` (from :func:`reference_samples`) it runs
    ``step(ts[i], xs[i], yds[i])`` instead: the law without the reference's evaluation.

    Parameters
    ----------
    folder : Path
        A generated folder of ``precision``.
    precision : str
        ``"single"`` or ``"double"``.
    x0, yd0 : sequence of float
        The arguments of init.
    xs : sequence of sequence of float
        One measured state per step.
    target : str
        See :func:`build_elf`.
    k0 : int
        The sample index of the first step.
    ts, yds : sequence, optional
        Time stamps and references: run ``step`` instead of ``step_k``.

    Returns
    -------
    dict
        ``instructions`` (min/median/max per step), ``cycles`` (min/median/max of the
        middle estimate, and the low/high bounds of the median step), ``mix`` (classes
        summed over all steps), ``init_instructions``, ``u`` and ``rc`` per step.
    """
    with tempfile.TemporaryDirectory() as tmp:
        elf = build_elf(folder, Path(tmp), target)
        emu = Emulator(elf, precision, target)
        init = emu.init(x0, yd0)
        if yds is None:
            steps = [emu.step_k(k0 + i, x) for i, x in enumerate(xs)]
        else:
            if ts is None or len(ts) != len(xs) or len(yds) != len(xs):
                raise ValueError("profile: ts, xs and yds must have one entry per step")
            steps = [emu.step(t, x, yd) for t, x, yd in zip(ts, xs, yds)]
    counts = [s.instructions for s in steps]
    table = estimate_cycles_m0plus if target == "m0plus" else estimate_cycles
    cycles = [table(s.mix) for s in steps]
    mid = [c["cycles"] for c in cycles]
    total: Counter[str] = Counter()
    for s in steps:
        total.update(s.mix)
    med = sorted(range(len(steps)), key=lambda i: counts[i])[len(steps) // 2]
    return {"steps": len(steps),
            "init_instructions": init.instructions, "init_rc": init.rc,
            "instructions": {"min": min(counts), "median": statistics.median(counts),
                             "max": max(counts)},
            "cycles": {"min": min(mid), "median": statistics.median(mid), "max": max(mid),
                       "median_step_low": cycles[med]["cycles_low"],
                       "median_step_high": cycles[med]["cycles_high"],
                       "max_high": max(c["cycles_high"] for c in cycles)},
            "mix": mix_summary(total),
            "u": [s.u for s in steps], "rc": [s.rc for s in steps]}


DEFAULT_CLOCK = 168e6
CPU_BUDGET = 0.5


def largest_rate(cycles_per_step: float, clock: float = DEFAULT_CLOCK,
                 budget: float = CPU_BUDGET) -> float:
    """The largest sample rate [Hz] at which a step of ``cycles_per_step`` cycles uses at
    most ``budget`` of a core clocked at ``clock`` Hz.

    Parameters
    ----------
    cycles_per_step : float
        Cycles of one step (give the high estimate for a safe figure).
    clock : float
        Core clock [Hz] (default 168 MHz).
    budget : float
        Share of the CPU the controller may use (default 0.5).

    Returns
    -------
    float
        ``budget · clock / cycles_per_step``.
    """
    if not (0 < clock < math.inf and 0 < budget <= 1 and 0 < cycles_per_step < math.inf):
        raise ValueError(f"clock = {clock:g} Hz, budget = {budget:g} and cycles_per_step = "
                         f"{cycles_per_step:g} must be positive (budget ≤ 1)")
    return budget * clock / cycles_per_step
