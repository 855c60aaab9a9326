"""Code generation: a :class:`~dcarc_gen.design.Design` to a folder of C + Python.

The CasADi control law is printed by :mod:`dcarc_gen.codegen.cprinter` into
the kernel; every file is rendered from one Jinja2 template in ``templates/``
(strict environment: undefined variables are errors). Rendering happens in
memory; :func:`~dcarc_gen.codegen.folder.write_folder` then writes the folder
crash-safe, replacing only the files dcarc-gen wrote there before.
"""

from __future__ import annotations

import hashlib
import math
import os
import subprocess
import tempfile
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import jinja2
import numpy as np

from dcarc_gen import __version__
from dcarc_gen.codegen.build import require_tool
from dcarc_gen.codegen.checks import check_context, u_proofs
from dcarc_gen.codegen.cprinter import (
    INDENT,
    LINE_WIDTH,
    CFunction,
    CPrecision,
    c_comment,
    print_function,
    wrap_list,
)
from dcarc_gen.codegen.cprinter import precision as get_precision
from dcarc_gen.codegen.envelope import envelope_context, flags_of
from dcarc_gen.codegen.folder import CodegenError, write_folder
from dcarc_gen.codegen.status import STATUSES, safe_u_setting
from dcarc_gen.design.pipeline import Design
from dcarc_gen.design.report import design_json
from dcarc_gen.resources import resource_dir

MAX_TABLE_ROWS = 1_000_000
MAX_TABLE_ENTRIES = 4_000_000
ROW_ROUNDING = 1e-9        # t_end within this many samples of k*T still has row k
FLOAT32_CAP = 1e30         # plausibility limits stay finite in single precision
YD_LIMIT_FLOOR = 1.0       # |y_d^(k)| is plausible up to margin * its largest value + this
FLOAT32_EPS = 2.0 ** -23   # spacing of float32 numbers at 1
ACCURACY_SHARE = 0.01      # a float32 error is noted past this share of the guaranteed accuracy
HOST_WORD = 8              # bytes of unsigned long and of its alignment on a 64-bit host
SOFT_DOUBLE_PREFIX = "__aeabi_d"   # ARM EABI helpers that emulate double in software
STEP_HELPERS = ("dcarc_commit", "dcarc_finite", "dcarc_plausible", "dcarc_domain_flags",
                "dcarc_safe_u")  # static, in dcarc_<name>.c
FLOAT32_MANTISSA = 24      # bits of a float32 significand
DOUBLE_MANTISSA = 53       # bits of a float64 significand
SECONDS_PER_WEEK = 7 * 24 * 3600.0
# the outputs of the control law that are the step's own results (not diagnostics)
LAW_OUTPUTS = ("u", "theta_next", "xc_next")
# what the diagnostic outputs of the control law are (the DCARC_DIAG struct's comments)
DIAG_DOCS = {
    "tau": "adaptation function tau of [33]", "xi": "switching function xi of [25]",
    "x_xi": "x_xi: the filtered errors of G_xi", "alpha_a": "model compensation alpha_a [33]",
    "alpha_s1": "linear robust feedback -k_s1 xi",
    "alpha_s2": "nonlinear robust feedback alpha_s2 [36]",
    "k_s1": "the gain k_s1 used", "k_s1_required": "the gain [34] asks for at this x",
    "h": "h of [14]", "gain_total": "total gain on xi", "phi_d": "regressor phi(x_d)",
    "phi_x": "regressor phi(x)", "z_u": "z_u = u - alpha",
    "alpha": "alpha, the virtual control for u", "alpha_s": "robust part of alpha",
    "k_su": "the gain k_su used", "k_su_required": "the gain [55] asks for at this x",
    "h_u": "h_u of [55]", "gain_total_u": "total gain on z_u",
    "dalpha_dxi": "d alpha / d xi", "dalpha_dxxi": "d alpha / d x_xi",
    "dalpha_dt": "d alpha / d t (explicit)", "v_a": "model compensation v_a",
    "v_s1": "robust feedback v_s1", "v_s2": "robust feedback v_s2",
    "v_s3": "cancellation term v_s3", "phi_alpha": "regressor of alpha",
    "phi_ud": "regressor phi_u at the desired values"}
# Internal names carry a double underscore after the controller's name (dcarc_<name>__k_*
# symbols, dcarc_<name>__kernel.h files, DCARC_<NAME>__* macros); the API has one.
KERNEL_PREFIX = "__k_"

CORTEX_M4 = ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os",
             "-std=c99", "-fstack-usage")
ARM_TOOLS = ("arm-none-eabi-gcc", "arm-none-eabi-size", "arm-none-eabi-nm")
ARM_HINT = ("install it (Debian/Ubuntu: apt-get install gcc-arm-none-eabi "
            "libnewlib-arm-none-eabi)")


@dataclass(frozen=True)
class CConfig:
    """Options of the C backend.

    Attributes
    ----------
    precision : str
        ``"double"`` or ``"single"`` (float literals and float math functions).
    table_end : float or None
        Emit an off-line table of y_d and φ_d for t = 0 .. table_end (Remark 2).
    footprint : bool
        Measure text/data/bss and the stack of ``step`` for Cortex-M4 with
        arm-none-eabi-gcc, and (with unicorn installed) the instructions and estimated
        cycles per step on an emulated Cortex-M4F, and write them into the folder's README.
    clock : float
        Core clock [Hz] for the largest sample rate that fits a 50 % CPU budget.
    fmu : bool
        Also write ``<name>.fmu``, an FMI 2.0 co-simulation FMU with C sources
        (:mod:`dcarc_gen.codegen.fmu`).
    misra : bool
        Check the C with cppcheck's MISRA C:2012 addon and write the report into the
        folder's README (:mod:`dcarc_gen.codegen.misra`).
    """

    precision: str = "double"
    table_end: float | None = None
    footprint: bool = False
    clock: float = 168e6
    fmu: bool = False
    misra: bool = False


@dataclass(frozen=True)
class Limits:
    """Sensor plausibility limits of ``step``: x in [x_lo, x_hi], |yd| <= yd_abs."""

    names: tuple[str, ...]     # the measured states, in the order of x
    x_lo: np.ndarray
    x_hi: np.ndarray
    yd_abs: np.ndarray


@dataclass(frozen=True)
class TimeModel:
    """How step_k turns the sample count k into time, and what the guarantee covers.

    ``periodic``: the reference declares a period of N samples and the law has no explicit
    time dependence, so y_d is evaluated at the phase (k mod N)·T, exact for every k, and
    every t is covered. ``all_time``: every t is covered (periodic, or a reference
    envelope with a law that does not depend on t: theory §9). Otherwise the guarantee
    covers k = k_first .. k_last (the spec's time window) and step_k returns ERR_RANGE
    outside it.
    """

    periodic: bool
    period_samples: int        # N (0 without a usable period)
    explicit_time: bool        # the law depends on t besides through y_d
    k_first: int
    k_last: int
    all_time: bool = False


@dataclass(frozen=True)
class DiagField:
    """One member of the DCARC_DIAG struct: a diagnostic output of the control law."""

    name: str
    size: int
    doc: str


@dataclass(frozen=True)
class KernelSource:
    """One kernel function before printing: C suffix, CasADi function, one line of doc."""

    suffix: str
    function: ca.Function
    doc: str


SCALARS = frozenset({"t", "u"})  # the kernels' scalar arguments; the others are arrays


def environment() -> jinja2.Environment:
    """The Jinja environment of the templates (strict, with the C-formatting filters)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(resource_dir("templates"))),
        undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True, autoescape=False)
    env.filters["ccomment"] = _comment_filter
    env.filters["cwrap"] = _wrap_filter
    env.globals["cdefine"] = _define
    env.globals["cmacro"] = _macro
    env.globals["cdoc"] = _doc
    return env


def _comment_filter(text: str, indent: str = "") -> str:
    return c_comment(text, indent)


def _wrap_filter(items: list[str], head: str, tail: str) -> str:
    """``head a, b, ...tail`` wrapped below :data:`LINE_WIDTH`: argument lists, initialisers."""
    return "\n".join(wrap_list(head, list(items), tail))


def _define(name: str, value: str, comment: str) -> str:
    """``#define name value  /* comment */``, the comment above when the line would be long."""
    line = f"#define {name} {value}"
    if len(f"{line}  /* {comment} */") <= LINE_WIDTH:
        return f"{line}  /* {comment} */"
    return f"{c_comment(comment)}\n{line}"


def _macro(name: str, value: str) -> str:
    """``#define name value``, continued on a second line when it would be long."""
    line = f"#define {name} {value}"
    return line if len(line) <= LINE_WIDTH else f"#define {name} \\\n{INDENT}{value}"


def _doc(summary: str, params: list[tuple[str, str]], returns: list[str] | None = None) -> str:
    """A doc comment: the summary, one line per parameter (name, what), the status codes."""
    width = LINE_WIDTH - len(" * ") - len(" */")
    lines = textwrap.wrap(summary, width, break_on_hyphens=False)
    pad = max((len(p) for p, _ in params), default=0) + 2
    for p, what in params:
        lines += textwrap.wrap(f"  {p.ljust(pad)}{what}", width, subsequent_indent=" " * (pad + 2),
                               break_on_hyphens=False, drop_whitespace=False)
    if returns:
        lines += textwrap.wrap("Returns " + ", ".join(returns) + ".", width,
                               break_on_hyphens=False)
    text = "/* " + "\n * ".join(line.rstrip() for line in lines) + " */"
    return text


# The API of a controller: C return type and parameters of each function (the header
# declares them, the .c defines them, the README lists them).
def _api(name: str, envelope: bool = False) -> dict[str, str]:
    """The signatures; over an envelope (theory §9) step_k takes the caller's yd too and
    there is no reference function."""
    state = f"dcarc_{name}_state *s"
    yd = ["const dcarc_real yd[]"] if envelope else []
    api = {"state_size": ("size_t", ["void"]),
           "init": ("int", [state, "const dcarc_real x0[]", "const dcarc_real yd0[]"]),
           "step": ("int", [state, "dcarc_real t", "const dcarc_real x[]",
                            "const dcarc_real yd[]", "dcarc_real *u"]),
           "reference": ("void", ["dcarc_real t", "dcarc_real yd[]"]),
           "step_k": ("int", [state, "uint64_t k", "const dcarc_real x[]", *yd,
                              "dcarc_real *u"]),
           "out_of_domain": ("int", [f"const dcarc_{name}_state *s"])}
    if envelope:
        del api["reference"]
    # one column less than the width: the header adds ";"
    return {fn: "\n".join(wrap_list(f"{ret} dcarc_{name}_{fn}(", args, ")", LINE_WIDTH - 1))
            for fn, (ret, args) in api.items()}


def banner(template: str, sha: str, style: str) -> str:
    """The first lines of a generated file: template, tool version, spec hash, do not edit."""
    if style == "c":  # two lines: C lines stay below LINE_WIDTH columns
        return (f"/* generated from templates/{template} by dcarc-gen {__version__}; do not "
                f"edit\n * spec sha256 {sha} */")
    text = (f"generated from templates/{template} by dcarc-gen {__version__}, "
            f"spec sha256 {sha}; do not edit")
    if style == "md":
        return f"<!-- {text} -->"
    return f"# {text}"


def measured_names(d: Design) -> list[str]:
    """The names of x as the controller measures it (the input too, with input dynamics)."""
    names = list(d.model.state_names)
    if d.backstepping is not None:
        names.append(d.spec.plant.input)
    return names


def kernel_sources(d: Design, with_table: bool) -> list[KernelSource]:
    """The kernel's CasADi functions: control law, x_c(0), reference[, table law]."""
    f = d.functions["control"]
    sym = [f.sx_in(i) for i in range(f.n_in())]
    outs = dict(zip(f.name_out(), f.call(sym)))
    kept = ["u", "theta_next", "xc_next"]
    control = ca.Function("control", sym, [outs[k] for k in kept], f.name_in(), kept)
    law = "v of [46] (backstepping)" if d.backstepping is not None else "u of [33]"
    items = [KernelSource("control", control,
                          f"{law}, theta_hat and x_c after one sample from (t, x, x_c, "
                          "theta_hat, y_d): projection [4], ZOH of [24]"),
             KernelSource("xc0", d.functions["xc0"], "x_c(0) of [27]")]
    if d.model.envelope is None:  # over an envelope the caller brings yd
        items.append(KernelSource("reference", d.functions["reference"],
                                  "y_d(t) and its derivatives"))
    if with_table:
        items.append(KernelSource("control_tab", d.functions["control_tab"],
                                  "as control, with phi_d read from the table"))
    return items


def _diag_names(d: Design) -> list[str]:
    """The non-empty outputs of the design's control law besides u, theta_next, xc_next."""
    f = d.functions["control"]
    return [n for i, n in enumerate(f.name_out())
            if n not in LAW_OUTPUTS and int(f.size1_out(i)) * int(f.size2_out(i)) > 0]


def diag_fields(d: Design) -> list[DiagField]:
    """The members of ``dcarc_<name>_diag``: what ``control`` outputs besides its results."""
    f = d.functions["control"]
    sizes = {n: int(f.size1_out(i)) * int(f.size2_out(i)) for i, n in enumerate(f.name_out())}
    return [DiagField(n, sizes[n], DIAG_DOCS.get(n, n)) for n in _diag_names(d)]


def diag_source(d: Design) -> KernelSource:
    """The control law with its diagnostic outputs (compiled with DCARC_DIAG only)."""
    f = d.functions["control"]
    sym = [f.sx_in(i) for i in range(f.n_in())]
    outs = dict(zip(f.name_out(), f.call(sym)))
    kept = [*LAW_OUTPUTS, *_diag_names(d)]
    fn = ca.Function("control_diag", sym, [outs[k] for k in kept], f.name_in(), kept)
    return KernelSource("control_diag", fn, "as control, with the diagnostic outputs of "
                        "the law (DCARC_DIAG builds)")


def explicit_time(d: Design) -> bool:
    """Whether the control law depends on t other than through y_d (f_0, phi, delta of t)."""
    f = d.functions["control"]
    sym = [f.sx_in(i) for i in range(f.n_in())]
    t = sym[f.name_in().index("t")]
    outs = dict(zip(f.name_out(), f.call(sym)))
    return any(ca.depends_on(outs[k], t) for k in LAW_OUTPUTS if outs[k].numel() > 0)


def time_model(d: Design) -> TimeModel:
    """The :class:`TimeModel` of ``step_k`` for this design (period from the spec)."""
    T = d.sample_time
    t0, t1 = d.spec.time_window()
    P = d.spec.reference_period
    n_period = 0 if P is None else round(P / T)
    expl = explicit_time(d)
    k_first = max(0, math.ceil(t0 / T - ROW_ROUNDING))
    k_last = max(k_first, math.floor(t1 / T + ROW_ROUNDING))
    periodic = n_period > 0 and not expl
    return TimeModel(periodic=periodic, period_samples=n_period,
                     explicit_time=expl, k_first=k_first, k_last=k_last,
                     all_time=periodic or (d.model.envelope is not None and not expl))


def float_t_stall(T: float, mantissa: int = FLOAT32_MANTISSA) -> float:
    """Where ``t += T`` stops advancing in a float of ``mantissa`` bits: the first power of
    two 2^e with half its ulp, 2^(e - mantissa), above T (then t + T rounds back to t)."""
    e = math.floor(math.log2(T)) + mantissa
    while 2.0 ** (e - mantissa) <= T:
        e += 1
    while 2.0 ** (e - 1 - mantissa) > T:
        e -= 1
    return 2.0 ** e


def internal_files(name: str) -> dict[str, str]:
    """File names of the internal parts of controller ``name``: kernel_h (the law, static
    inline functions) and table_c."""
    return {"kernel_h": f"dcarc_{name}__kernel.h",
            "table_c": f"dcarc_{name}__table.c"}


def kernel_name(d: Design, suffix: str) -> str:
    """C name of an internal kernel symbol: ``dcarc_<name>__k_<suffix>``."""
    return f"dcarc_{d.name}{KERNEL_PREFIX}{suffix}"


def kernel_functions(d: Design, prec: CPrecision, with_table: bool,
                     sources: list[KernelSource] | None = None) -> list[CFunction]:
    """The kernel's C functions (control law first, then x_c(0), reference[, table law]),
    printed from ``sources`` when given (else from :func:`kernel_sources`)."""
    if sources is None:
        sources = kernel_sources(d, with_table)
    return [print_function(k.function, kernel_name(d, k.suffix), prec, k.doc, SCALARS)
            for k in sources]


def param_list(d: Design) -> str:
    """The entries of theta_hat, in order; an unknown inertia is theta_hat[0] (theory §10)."""
    names = d.param_names
    if d.inertia is not None:
        names[0] += " (the inertia theta_0, theta_hat[0]; its regressor is -y_d^(n))"
    return ", ".join(names)


def table_values(d: Design, t_end: float) -> np.ndarray:
    """The off-line table: row k holds y_d .. y_d^(n) and φ_d at t = k·T (ψ_d =
    [−y_d^(n); φ_d] with an unknown inertia, theory §10)."""
    T = d.sample_time
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end >= 0):
        raise CodegenError(f"--table: the end time must be a finite number ≥ 0, got {t_end!r}")
    rows = math.floor(t_end / T + ROW_ROUNDING) + 1
    cols = d.n + 1 + d.n_p
    if rows > MAX_TABLE_ROWS or rows * cols > MAX_TABLE_ENTRIES:
        raise CodegenError(f"--table {t_end:g}: {rows} rows × {cols} columns exceeds the limit "
                           f"of {MAX_TABLE_ROWS} rows / {MAX_TABLE_ENTRIES} entries; shorten the "
                           "table or use step() with the on-line reference")
    m = d.model
    yd = ca.vertcat(*m.yd)
    phi_d = ca.substitute(m.phi, m.x, yd[: d.n])
    if d.inertia is not None:
        phi_d = ca.vertcat(-yd[d.n], phi_d)
    row_f = ca.Function("row", [m.t], [ca.vertcat(yd, phi_d)])
    ts = np.arange(rows, dtype=float) * T
    vals: np.ndarray = np.array(row_f.map(rows)(ca.DM(ts).T), dtype=float).reshape(cols, rows).T
    if not np.all(np.isfinite(vals)):
        raise CodegenError("--table: the reference or φ_d is not finite on the table's range")
    return vals


def _reference_peaks(d: Design) -> np.ndarray:
    """max |y_d^(k)| over the spec's time window, k = 0 .. NYD-1: the design's proved
    upper bounds (interval branch and bound), never a sample."""
    return np.asarray(d.reference_peaks, dtype=float)


def float32_notes(d: Design) -> list[str]:
    """Where float32 would lose the accuracy the design asks for (math: ulp(t) ≈ t·2⁻²³)."""
    peaks = _reference_peaks(d)
    rate = float(peaks[1]) if peaks.size > 1 else 0.0
    target = d.e1_final_bound
    notes = []
    if rate > 0:
        t_lim = ACCURACY_SHARE * target / FLOAT32_EPS / rate
        how = ("compute the trajectory's yd from a 64-bit sample counter, not from a float t "
               "(the reference is an envelope: the caller brings yd)"
               if d.model.envelope is not None else
               "call step_k with a 64-bit sample counter (exact for ever with a reference "
               "period, see reference.period) instead of step with a float t")
        notes.append(f"a float32 time stamp t makes y_d(t) err by |ẏ_d|·ulp(t); that exceeds 1 % "
                     f"of the guaranteed accuracy ({target:.3g}) after t ≈ {t_lim:.4g} s: in "
                     f"firmware, {how}")
    first = measured_names(d)[0]
    res = max(abs(v) for v in d.spec.domain[first]) * FLOAT32_EPS / 2  # half an ulp
    if res > ACCURACY_SHARE * target:
        notes.append(f"float32 resolves x1 only to {res:.3g} over the domain, more than 1 % of "
                     f"the guaranteed accuracy {target:.3g}: use double precision")
    return notes


def _write_c(files: dict[str, bytes], folder: Path) -> Path:
    """The C sources and headers of rendered ``files`` written into ``folder``."""
    for k, v in files.items():
        if k.endswith((".c", ".h")):
            (folder / k).write_bytes(v)
    return folder


def measure_footprint(files: dict[str, bytes], name: str) -> dict[str, Any]:
    """text/data/bss (arm-none-eabi-size) and the stack of step (-fstack-usage), Cortex-M4."""
    for tool in ARM_TOOLS:
        require_tool(tool, ARM_HINT, "--footprint")
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = _write_c(files, Path(tmp_name))
        objs = []
        for src in sorted(tmp.glob("*.c")):
            obj = tmp / (src.stem + ".o")
            subprocess.run(["arm-none-eabi-gcc", *CORTEX_M4, "-c", src.name, "-o", obj.name],
                           cwd=tmp, check=True, capture_output=True)
            objs.append(obj.name)
        size = subprocess.run(["arm-none-eabi-size", "-t", *objs], cwd=tmp, check=True,
                              capture_output=True, text=True).stdout.splitlines()[-1].split()
        su = {}
        for f in tmp.glob("*.su"):
            for line in f.read_text().splitlines():
                parts = line.split()
                su[parts[0].split(":")[-1]] = int(parts[1])
        undefined = subprocess.run(["arm-none-eabi-nm", "-u", *objs], cwd=tmp, check=True,
                                   capture_output=True, text=True).stdout
    step = su.get(f"dcarc_{name}_step", 0)
    # the law is inlined into step at -O2; at -Os the compiler may keep it out of line (a
    # static function, perhaps with a .constprop/.isra suffix), called from step like a helper
    kernel = max([v for k, v in su.items()
                  if k.split(".")[0] == f"dcarc_{name}{KERNEL_PREFIX}control"], default=0)
    helpers = max([su.get(h, 0) for h in STEP_HELPERS])
    return {"text": int(size[0]), "data": int(size[1]), "bss": int(size[2]),
            "stack": step + max(kernel, helpers),
            "soft_double": sorted({w for w in undefined.split()
                                   if w.startswith(SOFT_DOUBLE_PREFIX)})}


EMULATED_STEPS = 200
EMULATE_HINT = "pip install unicorn capstone pyelftools (or dcarc-gen[emulate])"


def measure_emulated(files: dict[str, bytes], name: str, precision: str, clock: float,
                     sample_time: float) -> dict[str, Any]:
    """Instructions and estimated cycles per ``step_k`` on an emulated Cortex-M4F (-O2),
    along the reference with a constant 0.01 offset, and the largest sample rate that fits
    half of a core at ``clock`` (from the high cycle estimate of the slowest step).

    Returns ``{"missing": hint}`` when unicorn, capstone or pyelftools is not installed.
    """
    from dcarc_gen.codegen import emulate

    if f"dcarc_{name}_reference(".encode() not in files[f"dcarc_{name}.h"]:
        return {"missing": "the emulated steps follow the controller's reference, and a "
                "reference-envelope controller has none (its caller brings yd)"}
    try:
        import capstone  # noqa: F401
        import elftools  # noqa: F401
        import unicorn  # noqa: F401
    except ImportError:
        return {"missing": EMULATE_HINT}
    with tempfile.TemporaryDirectory() as tmp_name:
        folder = Path(tmp_name) / name
        folder.mkdir()
        _write_c(files, folder)
        x0, yd0, xs = emulate.reference_inputs(folder, precision, EMULATED_STEPS)
        r = emulate.profile(folder, precision, x0, yd0, xs)
    rate = emulate.largest_rate(r["cycles"]["max_high"], clock)
    return {"steps": r["steps"], "instructions": r["instructions"], "cycles": r["cycles"],
            "clock_mhz": clock / 1e6, "budget_percent": round(100 * emulate.CPU_BUDGET),
            "rate": rate, "design_rate": 1.0 / sample_time, "fits": rate >= 1.0 / sample_time,
            "failed_steps": sum(1 for rc in r["rc"] if rc != 0), "init_rc": r["init_rc"]}


def plausibility_limits(d: Design) -> Limits:
    """Sensor plausibility limits: the domain widened by ``sensor_margin`` widths, and
    |y_d^(k)| ≤ margin·max over the window + 1 (float-representable)."""
    margin = d.spec.controller.limits.sensor_margin
    names = measured_names(d)
    lo = np.array([d.spec.domain[s][0] for s in names], dtype=float)
    hi = np.array([d.spec.domain[s][1] for s in names], dtype=float)
    w = hi - lo
    yd_abs = margin * _reference_peaks(d) + YD_LIMIT_FLOOR
    return Limits(names=tuple(names), x_lo=np.maximum(lo - margin * w, -FLOAT32_CAP),
                  x_hi=np.minimum(hi + margin * w, FLOAT32_CAP),
                  yd_abs=np.minimum(yd_abs, FLOAT32_CAP))


def _rate_rows(d: Design, lim: Limits) -> list[tuple[str, str]]:
    """README rows of the rate check: the largest jump per sample of each measured state,
    and after how many samples a jump across the whole plausibility window is taken."""
    rows = []
    for s, dx, lo, hi in zip(lim.names, d.sensor_steps, lim.x_lo, lim.x_hi):
        if dx > 0:
            rows.append((s, f"{float(dx):.6g} per sample (a jump across the window is "
                            f"accepted after {math.ceil((hi - lo) / dx)} samples)"))
        else:
            rows.append((s, "not checked (its rate depends on the command; set u_limit)"))
    return rows


def _limit_rows(d: Design, lim: Limits) -> list[tuple[str, str]]:
    """README rows: one interval per measured state and per reference derivative (the
    double-precision limits, shortest round-trip decimal; a single-precision build
    compares against them rounded to float)."""
    rows = [(s, f"[{float(lo)!r}, {float(hi)!r}]")
            for s, lo, hi in zip(lim.names, lim.x_lo, lim.x_hi)]
    for k, a in enumerate(lim.yd_abs):
        label = "y_d" if k == 0 else f"y_d^({k})"
        rows.append((f"yd[{k}] ({label})", f"[{-float(a)!r}, {float(a)!r}]"))
    return rows


def _struct_bytes(d: Design, real_bytes: int) -> int:
    """sizeof the state struct on a 64-bit host (without DCARC_DIAG): the reals (theta_hat,
    x_c, u_last, x_last, t_last), padded, then unsigned long steps and uint64_t k_last,
    then four uint32_t (magic, flags, flags_seen, last_api), padded."""
    reals = (d.n_p + max(d.n_c, 1) + 1 + d.nx + 1) * real_bytes
    tail = 2 * HOST_WORD + 4 * 4
    return -(-reals // HOST_WORD) * HOST_WORD + -(-tail // HOST_WORD) * HOST_WORD


def state_magic(sha: str) -> int:
    """The value init writes into the state (never 0): from the spec's hash, so that a struct
    of another controller, or another version of this one, is not taken for initialised."""
    return int(sha[:8], 16) or 1


def _u_proofs(d: Design, prec: CPrecision, lim: Limits, theta_clamped: bool,
              table: np.ndarray | None, tm: TimeModel, sources: list[KernelSource],
              diag_src: KernelSource) -> dict[str, bool]:
    """Whether step and step_k may leave out u's finiteness check (checks.u_proofs), over
    the kernel functions as printed (``sources``, ``diag_src``) and the times step_k
    computes the reference at."""
    laws = {k.suffix: k.function for k in sources}
    laws["control_diag"] = diag_src.function
    T = d.sample_time
    lo, hi = ((0.0, (tm.period_samples - 1) * T) if tm.periodic
              else (tm.k_first * T, tm.k_last * T))
    pad = 1e-9 * max(1.0, abs(hi))  # t = k * T is rounded
    return u_proofs(d, prec, lim, laws, theta_clamped, (lo - pad, hi + pad), table)


def _output_checks_text(d: Design, prec: CPrecision, checks: dict[str, Any],
                        table: bool) -> str:
    """The README's paragraph on what is checked after the law (u, θ̂, x_c), wrapped."""
    proof = checks["u_proof"]
    where = ("x and y_d within their plausibility limits, θ̂ in its box"
             + ("; step_k: the table's rows" if table else
                "" if d.model.envelope is not None else
                "; step_k: the reference over the time window"))
    if proof["step"] and proof["step_k"]:
        u = ("u needs no finiteness check: interval arithmetic over the printed law proves "
             f"it finite for every input the checks accept ({where})")
    elif proof["step"]:
        u = ("u needs no finiteness check in `step` (interval arithmetic over the printed law "
             "proves it finite for every input the checks accept); `step_k` checks it (its "
             "y_d is not proved inside the plausibility limits)")
    elif prec.name == "single":
        u = ("u is checked for finiteness (`ERR_NUMERIC`): the proof that leaves the check "
             "out holds doubles' rounding, not floats'")
    else:
        u = ("u is checked for finiteness (`ERR_NUMERIC`): interval arithmetic over the law "
             "does not prove it finite for the inputs the checks accept")
    theta = "θ̂ is clamped by the projection" if not checks["theta_checked"] else "θ̂ is checked"
    text = f"After the law, {u}; {theta}" + ("; x_c is checked." if d.n_c else ".")
    return "\n".join(textwrap.wrap(text, 92, break_on_hyphens=False))


def _time_text(d: Design, prec: CPrecision, tm: TimeModel) -> dict[str, Any]:
    """What the header says about time in this precision (ulp growth, t += T stall)."""
    T = d.sample_time
    mant = FLOAT32_MANTISSA if prec.name == "single" else DOUBLE_MANTISSA
    week_ulp = 2.0 ** (math.floor(math.log2(SECONDS_PER_WEEK)) - (mant - 1))
    stall = float_t_stall(T, mant)
    t0, t1 = d.spec.time_window()
    return {"week_ulp": f"{week_ulp:.3g}", "stall": f"{stall:.6g}",
            "stall_days": f"{stall / 86400:.3g}", "mantissa": mant - 1,
            "window": f"[{t0:g}, {t1:g}]",
            "t_mid": prec.literal(0.5 * (tm.k_first + tm.k_last) * T),
            "t_half": prec.literal(0.5 * (tm.k_last - tm.k_first + 1) * T)}


def render(d: Design, spec_bytes: bytes, config: CConfig = CConfig()) -> dict[str, bytes]:
    """All files of the generated folder, in memory (name -> bytes).

    Parameters
    ----------
    d : Design
    spec_bytes : bytes
        The spec file as written (copied into the folder and hashed).
    config : CConfig

    Returns
    -------
    dict
        File name -> content, deterministic for a given spec.
    """
    if config.precision not in ("double", "single"):
        raise CodegenError(f"--precision must be double or single, got {config.precision!r}")
    prec = get_precision(config.precision)
    sha = hashlib.sha256(spec_bytes).hexdigest()
    name = d.name
    if config.table_end is not None and d.backstepping is not None:
        raise CodegenError("--table is not available with input dynamics: the backstepping law "
                           "differentiates φ_d along the reference; use step() with the on-line "
                           "reference")
    if config.fmu and d.model.envelope is not None:
        raise CodegenError("--fmu is not available with a reference envelope yet: the FMU "
                           "runs the compiled reference (dcarc.internal_reference), and an "
                           "envelope controller has none; use the C API with yd")
    if config.table_end is not None and d.model.envelope is not None:
        raise CodegenError("--table is not available with a reference envelope: there is no "
                           "reference to tabulate (the caller brings y_d to step or step_k)")
    table = table_values(d, config.table_end) if config.table_end is not None else None
    rows = 0 if table is None else table.shape[0]
    sources_k = kernel_sources(d, table is not None)
    kernels = kernel_functions(d, prec, table is not None, sources_k)
    names = internal_files(name)
    sources = [f"dcarc_{name}.c"]
    if table is not None:
        sources.append(names["table_c"])
    real_bytes = np.dtype(np.float64 if prec.ctype == "double" else np.float32).itemsize
    lim = plausibility_limits(d)
    if d.backstepping is not None:
        assert d.spec.plant.input_dynamics is not None
        output_name = d.spec.plant.input_dynamics.input
    else:
        output_name = d.spec.plant.input

    def literals(values: Any) -> list[str]:
        return [prec.literal(float(v)) for v in values]

    names_x = measured_names(d)
    dom_lo = [float(d.spec.domain[s][0]) for s in names_x]
    dom_hi = [float(d.spec.domain[s][1]) for s in names_x]
    tm = time_model(d)
    safe_value, hold = safe_u_setting(d.spec.controller.safe_u)
    u_limit = d.spec.controller.u_limit
    diag_src = diag_source(d)
    checks = check_context(d, prec, lim, kernels, dom_lo, dom_hi)
    checks["u_proof"] = _u_proofs(d, prec, lim, not checks["theta_checked"], table, tm,
                                  sources_k, diag_src)
    checks["output_checks_text"] = _output_checks_text(d, prec, checks, table is not None)
    diag = print_function(diag_src.function, kernel_name(d, "control_diag"), prec, diag_src.doc,
                          SCALARS | {f.name for f in diag_fields(d) if f.size == 1})

    ctx: dict[str, Any] = {
        "margin": f"{d.spec.controller.limits.sensor_margin:g}",
        "fsuffix": prec.suffix, "footprint": None, "emulated": None,
        "float32_notes": float32_notes(d) if config.precision == "single" else [],
        "x_lo": literals(lim.x_lo), "x_hi": literals(lim.x_hi), "yd_abs": literals(lim.yd_abs),
        "limit_rows": _limit_rows(d, lim), "rate_rows": _rate_rows(d, lim),
        "name": name, "NAME": name.upper(), "lib": f"dcarc_{name}", "version": __version__,
        "spec_sha256": sha, "precision": config.precision, "real": prec.ctype,
        "real_macro": "DOUBLE" if prec.ctype == "double" else "FLOAT",
        "other_real_macro": "FLOAT" if prec.ctype == "double" else "DOUBLE",
        "n": d.n, "nx": d.nx, "nyd": d.nyd, "np": d.n_p, "nc": d.n_c, "nc_alloc": max(d.n_c, 1),
        "sample_time": prec.literal(d.sample_time), "sample_time_py": repr(d.sample_time),
        "statuses": STATUSES, "safe_u": prec.literal(safe_value), "safe_u_py": repr(safe_value),
        "safe_u_hold": hold, "safe_u_spec": "hold" if hold else f"{safe_value:g}",
        "status_py": [f'{s.value}: "{s.name}"' for s in STATUSES],
        "flags": flags_of(d), "flags_py": [f'"{f.name}": {f.bit}' for f in flags_of(d)],
        "magic": f"0x{state_magic(sha):08X}",
        "dom_lo": literals(dom_lo), "dom_hi": literals(dom_hi),
        "dx_max": literals(np.asarray(d.sensor_steps, dtype=float)),
        "dom_rows": [(s_, f"[{lo!r}, {hi!r}]") for s_, lo, hi in zip(names_x, dom_lo, dom_hi)],
        "dom_py": repr([[lo, hi] for lo, hi in zip(dom_lo, dom_hi)]),
        "u_limit": None if u_limit is None else prec.literal(u_limit),
        "u_limit_py": repr(u_limit), "time": tm, "time_text": _time_text(d, prec, tm),
        "period": d.spec.reference_period,
        "theta_min_py": repr([float(v) for v in d.theta_min]),
        "theta_max_py": repr([float(v) for v in d.theta_max]),
        "diag": diag, "diag_fields": diag_fields(d),
        "diag_args": [f"dg.{f.name}" if f.size > 1 else f"&dg.{f.name}" for f in diag_fields(d)],
        "diag_py": repr([(f.name, f.size) for f in diag_fields(d)]),
        "api": _api(name, d.model.envelope is not None), **envelope_context(d, prec),
        **checks,
        "returns": {fn: [f"DCARC_{name.upper()}_{s.name}" for s in STATUSES if fn in s.functions]
                    for fn in ("init", "step", "step_k")},
        "zero": prec.literal(0.0), "one": prec.literal(1.0), "theta0": literals(d.theta0),
        "state_list": ", ".join(measured_names(d)), "output_name": output_name,
        "param_list": param_list(d),
        "states_py": repr(measured_names(d)), "params_py": repr(d.param_names),
        "sources": sources, "sources_py": repr(sources), "kernels": kernels,
        "kernel_prefix": f"dcarc_{name}{KERNEL_PREFIX}", **names,
        "internal_macro": f"DCARC_{name.upper()}__INTERNAL",
        "inline_macro": f"DCARC_{name.upper()}__INLINE",
        "noinline_macro": f"DCARC_{name.upper()}_NOINLINE",
        "kernel_guard": f"DCARC_{name.upper()}__KERNEL_H",
        "table": [] if table is None else [literals(row) for row in table],
        "table_rows": rows, "table_columns": ", ".join(
            [f"yd{i}" for i in range(d.n + 1)] + [f"phi_{p}" for p in d.param_names]),
        "table_bytes": rows * (d.n + 1 + d.n_p) * real_bytes,
        "state_bytes": _struct_bytes(d, real_bytes),
        "description": d.spec.description or "", "law": d.law,
        "numbers": _numbers(d, design_json(d)),
        "certificate": ("**Theorem guarantee: CERTIFIED.** " if d.certified else
                        "**Theorem guarantee: NOT CERTIFIED.** ") + " ".join(d.certificate)
        + ("\n\nWarnings: " + " ".join(d.warnings) if d.warnings else ""),
        "line_width": LINE_WIDTH,
    }
    if config.footprint:
        first = render(d, spec_bytes, CConfig(config.precision, config.table_end, False))
        ctx["footprint"] = measure_footprint(first, name)
        ctx["emulated"] = measure_emulated(first, name, config.precision, config.clock,
                                           d.spec.controller.sample_time)
    ctx["misra"] = None
    if config.misra:
        from dcarc_gen.codegen import misra

        ctx["misra"] = misra.check(render(d, spec_bytes, CConfig(config.precision,
                                                                 config.table_end)))
    env = environment()
    plan = [("dcarc.h.j2", f"dcarc_{name}.h", "c"), ("dcarc.c.j2", f"dcarc_{name}.c", "c"),
            ("kernel.h.j2", names["kernel_h"], "c"),
            ("Makefile.j2", "Makefile", "hash"), ("CMakeLists.txt.j2", "CMakeLists.txt", "hash"),
            ("README.md.j2", "README.md", "md"), ("wrapper.py.j2", f"{name}.py", "hash")]
    if table is not None:
        plan.append(("table.c.j2", names["table_c"], "c"))
    files: dict[str, bytes] = {}
    for template, target, style in plan:
        text = env.get_template(template).render(banner=banner(template, sha, style), **ctx)
        files[target] = text.encode("utf-8")
    files["spec.yaml"] = spec_bytes
    files["spec.sha256"] = f"{sha}  spec.yaml\n".encode()
    if config.fmu:
        from dcarc_gen.codegen import fmu

        entries = fmu.fmu_files(d, files, ctx, env,
                                lambda template, style: banner(template, sha, style),
                                names_x, [0.5 * (lo + hi) for lo, hi in zip(dom_lo, dom_hi)])
        files[f"{name}.fmu"] = fmu.zip_bytes(entries)
    return dict(sorted(files.items()))


def _fmt(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if v is None:
        return "∞"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _proved(sampled: Any, proved: Any) -> str:
    return f"{_fmt(sampled)} sampled; ≤ {_fmt(proved)} proved"


def _stage_rows(g: dict[str, Any], gain: str, cond: str, err: str, h: str
                ) -> list[tuple[str, str]]:
    label = {"xi": "ξ"}.get(err, err)
    """A stage's gains: sampled ranges on the named grid, with the proved maxima."""
    p = g["proved_max"]
    req = g[f"{gain}_required"]
    total = g[f"total_gain_on_{err}"]
    return [(f"grid of the sampled ranges ({gain} stage)", g["grid"]),
            (f"{gain} over the domain", _fmt(g[gain])),
            (f"{gain} required by {cond}", _proved(req, p["required"]) + f" ({g['condition']})"),
            (f"{h} over the domain", _proved(g[h], p["h"])),
            (f"total gain on {label}", _proved(total, p["total_gain"])),
            (f"(total gain on {label})·T", _proved(g["total_gain_times_T"],
                                                 p["total_gain_times_T"])),
            (f"total gain on {label} by term (where largest)", ", ".join(
                f"{_fmt(b['value'])} {b['term']}" for b in g["total_gain_by_term"]) +
             f"; knob: {g['dominant_knob']}")]


def _numbers(d: Design, js: dict[str, Any]) -> list[tuple[str, str]]:
    g = js["gains"]
    b = js["backstepping"]
    poles = ", ".join(f"{re:.6g}{im:+.6g}j" if im else f"{re:.6g}" for re, im in js["poles"])
    final = ("final bound on V_su (ε_V/λ_V)", _fmt(js["final_bound"])) if b else \
        ("final bound on V (ε/λ_V)", _fmt(js["final_bound"]))
    rows = [("law", d.law), ("sample time T", f"{d.sample_time:g} s"),
            ("poles of G_ξ", poles or "none (n = 1)"), ("L_ξ", _fmt(js["L_xi"])),
            ("C_c", _fmt(js["C_c"]) if d.n_c else "none"),
            ("k_ξ, ε", f"{d.spec.controller.k_xi:g}, {d.spec.controller.epsilon:g}"),
            ("λ_V", _fmt(js["lambda_V"])), final,
            ("guaranteed final \\|e_1\\|", _fmt(js["e1_final_bound"])),
            ("δ_φ", _fmt(js["delta_phi"]) if js["delta_phi"] is not None else "explicit")]
    rows += _stage_rows(g, "k_s1", "[34]", "xi", "h")
    rows.append(("largest total gain the sampled loop bears",
                 _fmt(g["largest_bearable_total_gain"])))
    aw = js["anti_windup"]
    if aw is not None:
        rows.append(("anti-wind-up clamp \\|x_c\\| ≤", _fmt(aw["xc_limit"])))
        rows.append(("\\|u\\| bound, even after a jam (domain × x_c box × Ω_θ)",
                     _fmt(aw["u_bound"])))
    ra = js["adaptation_rate"]
    rows.append(("adaptation as a gain ω_a = √(φ_dᵀΓφ_d), ω_a·T",
                 f"≤ {_fmt(ra['omega_a'])} 1/s, {_fmt(ra['omega_a_times_T'])}"))
    if b:
        rows.append(("ε_u, g_u, d_2, d_ξ", ", ".join(_fmt(b[k]) for k in
                                                     ("epsilon_u", "g_u", "d2", "d_xi"))))
        rows += _stage_rows(b, "k_su", "[55]", "z_u", "h_u")
    rows += [("θ_min", _fmt(js["theta_min"])), ("θ_max", _fmt(js["theta_max"])),
             ("θ̂(0)", _fmt(js["theta0"])), ("Γ", _fmt(js["gamma"]))]
    return rows


def generate(d: Design, spec_bytes: bytes, out_dir: str | os.PathLike[str],
             config: CConfig = CConfig(), force: bool = False) -> Path:
    """Render and write ``out_dir/<name>/`` (see :func:`write_folder`); returns that folder."""
    files = render(d, spec_bytes, config)
    return write_folder(files, Path(out_dir) / d.name, force)
