"""The CPU budget of a tuned controller: estimated cycles per step on a Cortex-M.

The generated C (single precision) is cross-compiled and its ``step_k`` run along the
reference in the emulator (:mod:`dcarc_gen.codegen.emulate`); the cycle estimate is the
high one of the slowest step (Cortex-M4: the M4 Technical Reference Manual's table;
Cortex-M0+: :func:`~dcarc_gen.codegen.emulate.estimate_cycles_m0plus`, the small
multiplier and every branch taken). The step must fit ``CPU_BUDGET`` (50 %) of the
sample time at the given clock. The count depends on the law's structure (order,
compensator, robust term, input dynamics, the expressions), hardly on the gains, so
``tune`` emulates once per search, not per candidate.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from dcarc_gen.codegen import emulate
from dcarc_gen.codegen.render import CConfig, render
from dcarc_gen.design.pipeline import Design

CPUS = {"cortex-m4": "m4f", "cortex-m0plus": "m0plus"}
EMULATED_STEPS = 50
PRECISION = "single"


@dataclass(frozen=True)
class CpuBudget:
    """Cycles per step (high estimate), the rate they allow and whether T fits."""

    cpu: str
    clock: float
    cycles: float | None = None
    fastest_rate: float | None = None     # Hz: budget·clock/cycles
    fits: bool = True
    missing: str = ""                     # why nothing could be measured

    def text(self, sample_time: float) -> str:
        if self.missing:
            return f"CPU budget ({self.cpu}): not measured: {self.missing}"
        assert self.cycles is not None and self.fastest_rate is not None
        verdict = "fits" if self.fits else "does NOT fit"
        return (f"CPU budget ({self.cpu} at {self.clock / 1e6:g} MHz, "
                f"{100 * emulate.CPU_BUDGET:.0f} %): ≤ {self.cycles:.0f} cycles a step "
                f"(emulated, high estimate) → fastest rate that fits {self.fastest_rate:.4g} Hz "
                f"(T ≥ {1.0 / self.fastest_rate:.3g} s); the spec's {1.0 / sample_time:.4g} "
                f"Hz {verdict}")


def missing_tools() -> str:
    """Why the emulation cannot run here, or ``""``."""
    if shutil.which("arm-none-eabi-gcc") is None:
        return "arm-none-eabi-gcc is not installed (" + emulate.ARM_HINT + ")"
    try:
        import capstone  # noqa: F401
        import elftools  # noqa: F401
        import unicorn  # noqa: F401
    except ImportError:
        return "the emulator is not installed (pip install 'dcarc-gen[emulate]')"
    return ""


def budget(d: Design, cpu: str, clock: float, spec_bytes: bytes = b"") -> CpuBudget:
    """Emulate ``d``'s step on ``cpu`` and compare the cycles with the sample time."""
    if cpu not in CPUS:
        raise ValueError(f"cpu must be one of {', '.join(CPUS)}, got {cpu!r}")
    if not clock > 0:
        raise ValueError(f"the clock must be positive, got {clock!r}")
    why = missing_tools()
    if not why and "reference" not in d.functions:
        why = "a reference-envelope controller has no reference to step along"
    if why:
        return CpuBudget(cpu, clock, missing=why)
    target = CPUS[cpu]
    files = render(d, spec_bytes or d.spec.name.encode(), CConfig(precision=PRECISION))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / d.spec.name
        folder.mkdir()
        for k, v in files.items():
            if k.endswith((".c", ".h")):
                (folder / k).write_bytes(v)
        x0, yd0, xs = emulate.reference_inputs(folder, PRECISION, EMULATED_STEPS,
                                               target=target)
        r = emulate.profile(folder, PRECISION, x0, yd0, xs, target=target)
    cycles = float(r["cycles"]["max_high"])
    rate = emulate.largest_rate(cycles, clock)
    return CpuBudget(cpu, clock, cycles, rate, rate * d.sample_time >= 1.0)
