"""FMI 2.0 co-simulation FMU of a generated controller, with C sources (``generate --fmu``).

The FMU holds ``modelDescription.xml`` and ``sources/``: the controller's C (the same
files as the folder), the FMI wrapper ``dcarc_<name>_fmi2.c`` (``templates/fmi2.c.j2``)
and the FMI 2.0 headers (BSD-2-Clause, ``templates/fmi2/``, their licence in
``documentation/licenses/``). No binary: the importing tool compiles the sources.

Variables: the measured states x (by their names) and the reference derivatives
``yd.0``, ``yd.1``, … as inputs (yd is read only with the parameter
``dcarc.internal_reference = false``), u, ``theta_hat.<p>``, ``dcarc.status`` and
``dcarc.flags`` as outputs: the tool's own names have a dot, which no state, input or
parameter name (an identifier) has, so they cannot clash. One communication step is one
sample T. The zip is deterministic: sorted entries, fixed timestamps and permissions.
"""

from __future__ import annotations

import io
import uuid
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import escape

import numpy as np

from dcarc_gen.codegen.folder import CodegenError
from dcarc_gen.codegen.status import STATUSES
from dcarc_gen.design.pipeline import Design
from dcarc_gen.resources import resource_dir

FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
ZIP_TIME = (1980, 1, 1, 0, 0, 0)

# What each status code of init/step/step_k becomes in FMI (doStep's return; reading an
# output of a refused sample returns fmi2Warning, and the Integer output status holds the
# code): a refused sample leaves the controller's state unchanged and u at the safe value,
# so the simulation can go on (fmi2Warning); past the time window step_k refuses every
# later sample, so doStep ends the simulation (fmi2Discard with fmi2Terminated = true);
# the rest cannot happen through this wrapper (fmi2Error).
FMI_STATUS: dict[str, tuple[str, str]] = {
    "OK": ("fmi2OK", ""),
    "ERR_NULL": ("fmi2Error", "cannot happen through the wrapper"),
    "ERR_INPUT": ("fmi2Warning", "sample refused, u = safe value"),
    "ERR_NUMERIC": ("fmi2Warning", "sample refused, u = safe value"),
    "ERR_RANGE": ("fmi2Discard", "past the time window: terminated"),
    "ERR_IMPLAUSIBLE": ("fmi2Warning", "sample refused, u = safe value"),
    "ERR_UNINIT": ("fmi2Error", "cannot happen through the wrapper"),
}


@dataclass(frozen=True)
class StatusMap:
    """One row of the status mapping (the wrapper's switch and its comment)."""

    name: str
    value: int
    fmi: str
    why: str


@dataclass(frozen=True)
class Variable:
    """One ScalarVariable of modelDescription.xml."""

    name: str
    vr: int
    type: str
    causality: str
    variability: str
    initial: str | None
    start: str | None
    description: str


def status_map() -> list[StatusMap]:
    """The mapping of every status code to its FMI status (a code without one is an error)."""
    missing = [s.name for s in STATUSES if s.name not in FMI_STATUS]
    if missing:
        raise CodegenError(f"no FMI status for the status code(s) {', '.join(missing)}")
    return [StatusMap(s.name, s.value, *FMI_STATUS[s.name]) for s in STATUSES]


def guid(sha: str) -> str:
    """The FMU's GUID, from the spec's SHA-256 (the same spec gives the same GUID)."""
    return "{" + str(uuid.UUID(sha[:32])) + "}"


def variables(d: Design, names_x: list[str], output: str, yd0: list[float],
              x0: list[float]) -> list[Variable]:
    """The model variables in order: u, x, yd, theta_hat, status, flags, internal_reference."""
    out = [Variable(output, 0, "Real", "output", "discrete", "calculated", None,
                    "the command, held over the sample (safe value on a refused sample)")]
    for i, s in enumerate(names_x):
        out.append(Variable(s, 1 + i, "Real", "input", "continuous", None, repr(x0[i]),
                            f"measured {s}"))
    for j in range(d.nyd):
        out.append(Variable(f"yd.{j}", 1 + d.nx + j, "Real", "input", "continuous", None,
                            repr(yd0[j]), f"y_d derivative {j} (read with "
                            "dcarc.internal_reference = false)"))
    for p, name in enumerate(d.param_names):
        out.append(Variable(f"theta_hat.{name}", 1 + d.nx + d.nyd + p, "Real", "output",
                            "discrete", "calculated", None,
                            f"the estimate of {name} the current sample uses"))
    out.append(Variable("dcarc.status", 0, "Integer", "output", "discrete", "calculated", None,
                        "status code of the current sample (0 = OK)"))
    out.append(Variable("dcarc.flags", 1, "Integer", "output", "discrete", "calculated", None,
                        "FLAG_* bits of the current sample"))
    out.append(Variable("dcarc.internal_reference", 0, "Boolean", "parameter", "fixed", "exact",
                        "true", "true: step_k with the compiled reference; false: step "
                        "with the yd inputs"))
    names = [v.name for v in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise CodegenError(f"--fmu: the variable name(s) {', '.join(dup)} would appear twice "
                           "in modelDescription.xml; rename the state or parameter")
    return out


def fmu_files(d: Design, files: dict[str, bytes], ctx: dict[str, Any], env: Any,
              banner: Callable[[str, str], str], names_x: list[str], x0: list[float]
              ) -> dict[str, bytes]:
    """The FMU's entries (path inside the zip to contents), from the rendered folder.

    ``ctx`` is the folder's template context, ``banner(template, style)`` the first lines
    of a generated file, ``names_x`` the measured states and ``x0`` their start values.
    """
    name = d.name
    ref = d.functions["reference"]
    yd0 = [float(v) for v in np.asarray(ref(0.0), dtype=float).ravel()][: d.nyd]
    wrapper = f"dcarc_{name}_fmi2.c"
    c_files = [*ctx["sources"], wrapper]
    headers = sorted(k for k in files if k.endswith(".h"))
    var = variables(d, names_x, ctx["output_name"], yd0, x0)
    outputs = [i + 1 for i, v in enumerate(var) if v.causality == "output"]
    fctx = {**ctx, "guid": guid(ctx["spec_sha256"]), "status_map": status_map(),
            "x_start": [repr(v) for v in x0], "yd_start": [repr(v) for v in yd0],
            "fmu_sources": c_files, "outputs": outputs,
            "variables": [Variable(v.name, v.vr, v.type, v.causality, v.variability,
                                   v.initial, v.start, escape(v.description, {'"': "&quot;"}))
                          for v in var],
            "description": escape(ctx["description"] or f"DCARC controller {name}",
                                  {'"': "&quot;", "\n": " "}),
            "stop_time": repr(float(d.spec.time_window()[1]))}
    out: dict[str, bytes] = {}
    out["modelDescription.xml"] = env.get_template("modelDescription.xml.j2").render(
        banner=banner("modelDescription.xml.j2", "md"), **fctx).encode("utf-8")
    out[f"sources/{wrapper}"] = env.get_template("fmi2.c.j2").render(
        banner=banner("fmi2.c.j2", "c"), **fctx).encode("utf-8")
    for k in ctx["sources"] + headers:
        out[f"sources/{k}"] = files[k]
    folder = resource_dir("templates") / "fmi2"
    for h in FMI_HEADERS:
        out[f"sources/{h}"] = (folder / h).read_bytes()
    out["documentation/licenses/fmi2-headers.txt"] = (folder / "LICENSE.txt").read_bytes()
    return out


def zip_bytes(entries: dict[str, bytes]) -> bytes:
    """A deterministic zip: sorted entries, fixed time stamps and permissions, deflated."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for path in sorted(entries):
            info = zipfile.ZipInfo(path, date_time=ZIP_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o100644 << 16
            info.create_system = 3  # unix: the permissions above are read
            zf.writestr(info, entries[path], compresslevel=9)
    return buf.getvalue()
