"""Code generation: a :class:`~dcarc_gen.design.Design` to a folder of C + Python.

The CasADi control law is printed by :mod:`dcarc_gen.cprinter` into the
kernel; every file is rendered from one Jinja2 template in ``templates/``
(strict environment: undefined variables are errors). Rendering happens in
memory; the folder is then written atomically (a temporary sibling folder
renamed into place), so an error never leaves a half-written folder.
"""

from __future__ import annotations

import hashlib
import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import jinja2
import numpy as np

from dcarc_gen import __version__
from dcarc_gen.codegen.cprinter import CFunction, CPrecision, precision as get_precision, print_function
from dcarc_gen.design.pipeline import Design
from dcarc_gen.errors import DcarcError
from dcarc_gen.design.report import design_json
from dcarc_gen.resources import resource_dir

MAX_TABLE_ROWS = 1_000_000
MAX_TABLE_ENTRIES = 4_000_000
SAFE_U = 0.0


class CodegenError(DcarcError):
    """A code-generation request that cannot be honoured (message says why)."""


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
        arm-none-eabi-gcc and write them into the folder's README.
    """

    precision: str = "double"
    table_end: float | None = None
    footprint: bool = False


def _env() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(resource_dir("templates"))),
        undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True, autoescape=False)


def _banner(template: str, sha: str, style: str) -> str:
    text = (f"generated from templates/{template} by dcarc-gen {__version__}, "
            f"spec sha256 {sha}; do not edit")
    if style == "c":
        return f"/* {text} */"
    if style == "md":
        return f"<!-- {text} -->"
    return f"# {text}"


def kernel_functions(d: Design, prec: CPrecision, with_table: bool) -> list[CFunction]:
    """The kernel's C functions (control law, x_c(0), reference[, table law])."""
    name = d.name
    f = d.functions["control"]
    sym = [f.sx_in(i) for i in range(f.n_in())]
    outs = dict(zip(f.name_out(), f.call(sym)))
    control = ca.Function("control", sym, [outs["u"], outs["theta_next"], outs["xc_next"]],
                          f.name_in(), ["u", "theta_next", "xc_next"])
    law = ("v of [46] (backstepping)" if d.backstepping is not None else "u of [33]")
    items = [(control, "kernel_control", f"{law}, θ̂ and x_c after one sample from (t, x, x_c, "
              "θ̂, y_d): projection [4], ZOH of [24]"),
             (d.functions["xc0"], "kernel_xc0", "x_c(0) of [27]"),
             (d.functions["reference"], "kernel_reference", "y_d(t) and its derivatives")]
    if with_table:
        items.append((d.functions["control_tab"], "kernel_control_tab",
                      "as kernel_control, with φ_d read from the table"))
    out = []
    for fun, suffix, doc in items:
        cf = print_function(fun, f"dcarc_{name}_{suffix}", prec)
        cf.doc = doc
        out.append(cf)
    return out


def table_rows(d: Design, prec: CPrecision, t_end: float) -> tuple[list[str], int]:
    """Rows of the off-line table: y_d .. y_d^(n) and φ_d at t = k·T."""
    T = d.sample_time
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end >= 0):
        raise CodegenError(f"--table: the end time must be a finite number ≥ 0, got {t_end!r}")
    rows = int(math.floor(t_end / T + 1e-9)) + 1
    cols = d.n + 1 + d.n_p
    if rows > MAX_TABLE_ROWS or rows * cols > MAX_TABLE_ENTRIES:
        raise CodegenError(f"--table {t_end:g}: {rows} rows × {cols} columns exceeds the limit "
                           f"of {MAX_TABLE_ROWS} rows / {MAX_TABLE_ENTRIES} entries; shorten the "
                           "table or use step() with the on-line reference")
    m = d.model
    yd = ca.vertcat(*m.yd)
    phi_d = ca.substitute(m.phi, m.x, yd[: d.n])
    row_f = ca.Function("row", [m.t], [ca.vertcat(yd, phi_d)])
    ts = np.arange(rows, dtype=float) * T
    vals = np.array(row_f.map(rows)(ca.DM(ts).T), dtype=float).reshape(cols, rows)
    if not np.all(np.isfinite(vals)):
        raise CodegenError("--table: the reference or φ_d is not finite on the table's range")
    lines = [", ".join(prec.literal(v) for v in vals[:, k]) for k in range(rows)]
    return lines, rows


CORTEX_M4 = ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-Os",
             "-std=c99", "-fstack-usage")


def float32_notes(d: Design) -> list[str]:
    """Where float32 would lose the accuracy the design asks for (math: ulp(t) ≈ t·2⁻²³)."""
    t0, t1 = d.spec.time_window()
    ts = np.linspace(t0, t1, 2001)
    Y = np.abs(np.array(d.functions["reference"].map(ts.size)(ca.DM(ts).T), dtype=float))
    rate = float(np.max(Y[1])) if Y.shape[0] > 1 else 0.0
    target = d.e1_final_bound
    notes = []
    if rate > 0:
        t_lim = 0.01 * target * 2.0 ** 23 / rate
        notes.append(f"a float32 time stamp t makes y_d(t) err by |ẏ_d|·ulp(t); that exceeds 1 % "
                     f"of the guaranteed accuracy ({target:.3g}) after t ≈ {t_lim:.4g} s: in "
                     "firmware, pass a wrapped t (if the reference is periodic), or use step_k "
                     "with a step counter (--table)")
    names = list(d.model.state_names) + ([d.spec.plant.input] if d.backstepping else [])
    mag = max(max(abs(v) for v in d.spec.domain[s]) for s in names[:1])
    res = mag * 2.0 ** -24
    if res > 0.01 * target:
        notes.append(f"float32 resolves x1 only to {res:.3g} over the domain, more than 1 % of "
                     f"the guaranteed accuracy {target:.3g}: use double precision")
    return notes


def measure_footprint(files: dict, name: str) -> dict:
    """text/data/bss (arm-none-eabi-size) and the stack of step (-fstack-usage), Cortex-M4."""
    import shutil as _sh
    import subprocess

    if _sh.which("arm-none-eabi-gcc") is None:
        raise CodegenError("--footprint needs arm-none-eabi-gcc (Debian: gcc-arm-none-eabi)")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for k, v in files.items():
            if k.endswith((".c", ".h")):
                (tmp / k).write_bytes(v)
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
    kernel = su.get(f"dcarc_{name}_kernel_control", 0)
    helpers = max([v for k, v in su.items()
                   if k.endswith(("_commit", "_finite", "_plausible"))] + [0])
    return {"text": int(size[0]), "data": int(size[1]), "bss": int(size[2]),
            "stack": step + max(kernel, helpers),
            "soft_double": sorted({w for w in undefined.split() if w.startswith("__aeabi_d")})}


def plausibility_limits(d: Design):
    """Sensor plausibility limits: the domain widened by ``sensor_margin`` widths, and
    |y_d^(k)| ≤ margin·max over the window + 1 (float-representable)."""
    margin = d.spec.controller.limits.sensor_margin
    names = list(d.model.state_names)
    if d.backstepping is not None:
        names.append(d.spec.plant.input)
    lo = np.array([d.spec.domain[s][0] for s in names], dtype=float)
    hi = np.array([d.spec.domain[s][1] for s in names], dtype=float)
    w = hi - lo
    t0, t1 = d.spec.time_window()
    ts = np.linspace(t0, t1, 2001)
    ref = d.functions["reference"]
    Y = np.abs(np.array(ref.map(ts.size)(ca.DM(ts).T), dtype=float))
    yd_abs = margin * np.max(Y, axis=1) + 1.0
    cap = 1e30  # stays finite in single precision
    return (np.maximum(lo - margin * w, -cap), np.minimum(hi + margin * w, cap),
            np.minimum(yd_abs, cap))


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
    name, NAME = d.name, d.name.upper()
    with_table = config.table_end is not None
    if with_table and d.backstepping is not None:
        raise CodegenError("--table is not available with input dynamics: the backstepping law "
                           "differentiates φ_d along the reference; use step() with the on-line "
                           "reference")
    table, rows = table_rows(d, prec, config.table_end) if with_table else ([], 0)
    kernels = kernel_functions(d, prec, with_table)
    real = prec.ctype
    for k in kernels:
        k.signature = k.signature(real)  # type: ignore[assignment]
    sources = [f"dcarc_{name}.c", f"dcarc_{name}_kernel.c"]
    if with_table:
        sources.append(f"dcarc_{name}_table.c")
    nc_alloc = max(d.n_c, 1)
    rbytes = 8 if real == "double" else 4
    state_bytes = -(-(d.n_p + nc_alloc) * rbytes // 8) * 8 + 8
    js = design_json(d)
    notes32 = float32_notes(d) if config.precision == "single" else []
    x_lo, x_hi, yd_abs = plausibility_limits(d)
    margin = d.spec.controller.limits.sensor_margin
    ctx = dict(
        margin=f"{margin:g}", fsuffix=prec.suffix, float32_notes=notes32, footprint=None,
        x_lo=", ".join(prec.literal(v) for v in x_lo),
        x_hi=", ".join(prec.literal(v) for v in x_hi),
        yd_abs=", ".join(prec.literal(v) for v in yd_abs),
        name=name, NAME=NAME, lib=f"dcarc_{name}", version=__version__, spec_sha256=sha,
        precision=config.precision, real=real,
        real_macro="DOUBLE" if real == "double" else "FLOAT",
        other_real_macro="FLOAT" if real == "double" else "DOUBLE",
        n=d.n, nx=d.nx, nyd=d.nyd, np=d.n_p, nc=d.n_c, nc_alloc=nc_alloc,
        sample_time=prec.literal(d.sample_time), sample_time_py=repr(d.sample_time),
        safe_u=prec.literal(SAFE_U), zero=prec.literal(0.0),
        theta0=", ".join(prec.literal(v) for v in d.theta0),
        state_list=", ".join(list(d.model.state_names) + (
            [d.spec.plant.input] if d.backstepping is not None else [])),
        output_name=(d.spec.plant.input_dynamics.input if d.backstepping is not None
                     else d.spec.plant.input),
        param_list=", ".join(d.model.param_names),
        states_py=repr(list(d.model.state_names) + (
            [d.spec.plant.input] if d.backstepping is not None else [])), params_py=repr(list(d.model.param_names)),
        sources=sources, sources_py=repr(sources), kernels=kernels, table=table,
        table_rows=rows, table_columns=", ".join(
            [f"yd{i}" for i in range(d.n + 1)] + [f"phi_{p}" for p in d.model.param_names]),
        table_bytes=rows * (d.n + 1 + d.n_p) * rbytes, state_bytes=state_bytes,
        description=d.spec.description or "", law=d.law, numbers=_numbers(d, js),
        certificate=("**Theorem guarantee: CERTIFIED.** " if d.certified else
                     "**Theorem guarantee: NOT CERTIFIED.** ") + " ".join(d.certificate)
        + ("\n\nWarnings: " + " ".join(d.warnings) if d.warnings else ""),
    )
    if config.footprint:
        first = render(d, spec_bytes, CConfig(config.precision, config.table_end, False))
        ctx["footprint"] = measure_footprint(first, name)
    env = _env()
    plan = [("dcarc.h.j2", f"dcarc_{name}.h", "c"), ("dcarc.c.j2", f"dcarc_{name}.c", "c"),
            ("kernel.h.j2", f"dcarc_{name}_kernel.h", "c"),
            ("kernel.c.j2", f"dcarc_{name}_kernel.c", "c"),
            ("Makefile.j2", "Makefile", "hash"), ("CMakeLists.txt.j2", "CMakeLists.txt", "hash"),
            ("README.md.j2", "README.md", "md"), ("wrapper.py.j2", f"{name}.py", "hash")]
    if with_table:
        plan.append(("table.c.j2", f"dcarc_{name}_table.c", "c"))
    files: dict[str, bytes] = {}
    for template, target, style in plan:
        text = env.get_template(template).render(banner=_banner(template, sha, style), **ctx)
        files[target] = text.encode("utf-8")
    files["spec.yaml"] = spec_bytes
    files["spec.sha256"] = f"{sha}  spec.yaml\n".encode()
    return dict(sorted(files.items()))


def _numbers(d: Design, js: dict) -> list:
    g = js["gains"]

    def fmt(v):
        if isinstance(v, list):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        if v is None:
            return "∞"
        if isinstance(v, float):
            return f"{v:.6g}"
        return str(v)

    poles = ", ".join(f"{re:.6g}{im:+.6g}j" if im else f"{re:.6g}" for re, im in js["poles"])
    return [("law", d.law), ("sample time T", f"{d.sample_time:g} s"),
            ("poles of G_ξ", poles or "none (n = 1)"), ("L_ξ", fmt(js["L_xi"])),
            ("C_c", fmt(js["C_c"]) if d.n_c else "none"), ("k_ξ, ε", f"{d.k_xi:g}, {d.epsilon:g}"),
            ("λ_V", fmt(js["lambda_V"])), ("final bound on V (ε/λ_V)", fmt(js["final_bound"])),
            ("guaranteed final \\|e_1\\|", fmt(js["e1_final_bound"])),
            ("δ_φ", fmt(js["delta_phi"]) if js["delta_phi"] is not None else "explicit"),
            ("k_s1 over the domain", fmt(g["k_s1"])), ("h over the domain", fmt(g["h"])),
            ("total gain on ξ", fmt(g["total_gain_on_xi"])),
            ("(total gain)·T", fmt(g["total_gain_times_T"])),
            ("largest total gain the sampled loop bears", fmt(g["largest_bearable_total_gain"])),
            ("θ_min", fmt(js["theta_min"])), ("θ_max", fmt(js["theta_max"])),
            ("θ̂(0)", fmt(js["theta0"])), ("Γ", fmt(js["gamma"]))]


def write_folder(files: dict[str, bytes], target: Path) -> Path:
    """Write ``files`` into ``target`` atomically (replacing a generated folder).

    Raises
    ------
    CodegenError
        When ``target`` exists and was not generated by dcarc-gen.
    """
    target = Path(target)
    parent = target.parent
    if target.exists() and not (target / "spec.sha256").is_file():
        raise CodegenError(f"{target} exists and was not generated by dcarc-gen; remove it or "
                           "choose another output folder")
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.new-", dir=parent))
    try:
        for rel, data in files.items():
            (tmp / rel).write_bytes(data)
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=parent))
            os.replace(target, old / target.name)
            os.replace(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target


def generate(d: Design, spec_bytes: bytes, out_dir, config: CConfig = CConfig()) -> Path:
    """Render and write ``out_dir/<name>/``; returns that folder."""
    files = render(d, spec_bytes, config)
    return write_folder(files, Path(out_dir) / d.name)
