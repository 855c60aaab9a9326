"""MISRA C:2012 check of the generated C with cppcheck's MISRA addon (``generate --misra``).

cppcheck writes a dump of each C file (every preprocessor configuration it finds,
``DCARC_DIAG`` included); the addon ``misra.py`` that Debian's cppcheck ships reads the
dumps. Without the licensed rule texts the addon reports rule numbers only, so the
category of each rule (mandatory, required, advisory) comes from :data:`CATEGORY`, the
published MISRA C:2012 guideline list (with Amendments 1 and 2).

Scope: the controller's own C (``dcarc_<name>.c``, the table, and the headers they
include: the kernel header, which defines the law). The kernel is printed by dcarc-gen's own printer
(:mod:`dcarc_gen.codegen.cprinter`), not by CasADi's code generator, so it is in scope.
The FMU's FMI wrapper is not (a simulation host's file, not firmware).

:data:`DEVIATIONS` holds the advisory rules the templates deviate from on purpose, each
with its rationale (``docs/misra.md`` gives them in full). A clean result is zero
mandatory and zero required findings and no advisory finding outside the deviations.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from dcarc_gen.codegen.build import require_tool
from dcarc_gen.codegen.folder import CodegenError

CPPCHECK_HINT = "install it (Debian/Ubuntu: apt-get install cppcheck)"
ADDON_PLACES = ("/usr/share/cppcheck/addons", "/usr/lib/x86_64-linux-gnu/cppcheck/addons",
                "/usr/lib/aarch64-linux-gnu/cppcheck/addons", "/usr/lib/cppcheck/addons",
                "/usr/local/share/cppcheck/addons")
TIMEOUT = 600.0

M, R, A = "mandatory", "required", "advisory"


def _rules(category: str, *ids: str) -> dict[str, str]:
    return dict.fromkeys(ids, category)


# MISRA C:2012 (third edition with Amendments 1 and 2): the category of every rule and
# directive. Rules not listed (none the addon knows) count as required.
CATEGORY: dict[str, str] = {
    **_rules(R, "dir-1.1", "dir-2.1", "dir-3.1", "dir-4.1", "dir-4.3", "dir-4.7", "dir-4.10",
             "dir-4.11", "dir-4.12", "dir-4.14"),
    **_rules(A, "dir-4.2", "dir-4.4", "dir-4.5", "dir-4.6", "dir-4.8", "dir-4.9", "dir-4.13"),
    **_rules(R, "1.1", "1.3", "1.4", "2.1", "2.2", "3.1", "3.2", "4.1", "5.1", "5.2", "5.3",
             "5.4", "5.5", "5.6", "5.7", "5.8", "6.1", "6.2", "7.1", "7.2", "7.3", "7.4",
             "8.1", "8.2", "8.3", "8.4", "8.5", "8.6", "8.8", "8.10", "8.12", "8.14", "9.2",
             "9.3", "9.4", "9.5", "10.1", "10.2", "10.3", "10.4", "10.6", "10.7", "10.8",
             "11.1", "11.2", "11.3", "11.6", "11.7", "11.8", "11.9", "12.2", "12.5", "13.1",
             "13.2", "13.5", "14.1", "14.2", "14.3", "14.4", "15.2", "15.3", "15.6", "15.7",
             "16.1", "16.2", "16.3", "16.4", "16.5", "16.6", "16.7", "17.1", "17.2", "17.7",
             "18.1", "18.2", "18.3", "18.6", "18.7", "18.8", "20.2", "20.3", "20.4", "20.6",
             "20.7", "20.8", "20.9", "20.11", "20.12", "20.13", "20.14", "21.1", "21.2",
             "21.3", "21.4", "21.5", "21.6", "21.7", "21.8", "21.9", "21.10", "21.11", "21.14",
             "21.15", "21.16", "21.19", "21.20", "21.21", "22.1", "22.3", "22.7", "22.8",
             "22.9", "22.10"),
    **_rules(M, "9.1", "12.5", "13.6", "17.3", "17.4", "17.6", "19.1", "21.13", "21.17",
             "21.18", "22.2", "22.4", "22.5", "22.6"),
    **_rules(A, "1.2", "2.3", "2.4", "2.5", "2.6", "2.7", "4.2", "5.9", "8.7", "8.9", "8.11",
             "8.13", "10.5", "11.4", "11.5", "12.1", "12.3", "12.4", "13.3", "13.4", "15.1",
             "15.4", "15.5", "17.5", "17.8", "18.4", "18.5", "19.2", "20.1", "20.5", "20.10",
             "21.12"),
}

# Advisory rules the generated C deviates from, with the rationale (docs/misra.md).
DEVIATIONS: dict[str, str] = {
    "15.5": "single point of exit: init, step and step_k check their inputs in order and "
            "return the status of the first check that fails, before any write to the state; "
            "each early return is a guard that leaves the state unchanged, which one exit at "
            "the end (a status variable threaded through nested ifs) would make harder to "
            "review",
}

_LINE = re.compile(r"^\[(?P<file>[^\]]+?):(?P<line>\d+)\].*\[misra-c2012-(?P<rule>[^\]]+)\]$")


@dataclass(frozen=True, order=True)
class Finding:
    """One finding of the addon (deduplicated over cppcheck's configurations)."""

    file: str
    line: int
    rule: str

    @property
    def category(self) -> str:
        return CATEGORY.get(self.rule, R)


@dataclass(frozen=True)
class MisraReport:
    """The addon's findings over the checked files."""

    tool: str                      # "Cppcheck 2.10"
    files: tuple[str, ...]         # the C files checked (with the headers they include)
    findings: tuple[Finding, ...]

    def count(self, category: str) -> int:
        return sum(1 for f in self.findings if f.category == category)

    def rules(self) -> list[tuple[str, str, int, str | None]]:
        """(rule, category, findings, deviation rationale or None), by rule number."""
        out: dict[str, int] = {}
        for f in self.findings:
            out[f.rule] = out.get(f.rule, 0) + 1

        def key(rule: str) -> tuple[int, ...]:
            return tuple(int(p) for p in re.findall(r"\d+", rule))

        return [(r, CATEGORY.get(r, R), n, DEVIATIONS.get(r)) for r, n in
                sorted(out.items(), key=lambda kv: key(kv[0]))]

    @property
    def undeviated(self) -> list[Finding]:
        """Findings that are neither deviated advisory rules: must be empty."""
        return [f for f in self.findings
                if f.category != A or f.rule not in DEVIATIONS]

    @property
    def compliant(self) -> bool:
        return not self.undeviated

    def summary(self) -> str:
        """One paragraph for the README: counts by category and what each rule is."""
        n = len(self.findings)
        head = (f"{self.tool} MISRA C:2012 addon over {', '.join(self.files)} (every "
                f"preprocessor configuration, DCARC_DIAG included): {n} finding(s), "
                f"{self.count(M)} mandatory, {self.count(R)} required, "
                f"{self.count(A)} advisory.")
        if self.compliant:
            head += (" Every advisory finding is a documented deviation (docs/misra.md of "
                     "dcarc-gen).")
        else:
            head += " NOT COMPLIANT: findings outside the documented deviations."
        return head


def addon_path() -> Path:
    """The addon ``misra.py`` of the installed cppcheck."""
    exe = require_tool("cppcheck", CPPCHECK_HINT, "--misra")
    places = [Path(p) for p in ADDON_PLACES]
    places.append(Path(exe).resolve().parent.parent / "share" / "cppcheck" / "addons")
    for folder in places:
        if (folder / "misra.py").is_file():
            return folder / "misra.py"
    raise CodegenError("--misra: cppcheck's MISRA addon (addons/misra.py) was not found; "
                       "Debian/Ubuntu's cppcheck package ships it")


def parse(text: str) -> list[Finding]:
    """The findings in the addon's output (lines ``[file:line] ... [misra-c2012-R]``)."""
    out = []
    for line in text.splitlines():
        m = _LINE.match(line.strip())
        if m:
            out.append(Finding(Path(m["file"]).name, int(m["line"]), m["rule"]))
    return out


def check(files: dict[str, bytes]) -> MisraReport:
    """Run cppcheck and its MISRA addon over the C files of a rendered controller.

    Parameters
    ----------
    files : dict
        File name to contents, as :func:`dcarc_gen.codegen.render.render` returns; its
        ``.c`` files are checked, with the ``.h`` files they include.
    """
    addon = addon_path()
    exe = shutil.which("cppcheck") or "cppcheck"
    version = subprocess.run([exe, "--version"], capture_output=True, text=True,
                             check=True).stdout.strip()
    sources = sorted(k for k in files if k.endswith(".c"))
    found: set[Finding] = set()
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        for k, v in files.items():
            if k.endswith((".c", ".h")):
                (tmp / k).write_bytes(v)
        dump = subprocess.run([exe, "--dump", "-q", "--std=c99", "--language=c", *sources],
                              cwd=tmp, capture_output=True, text=True, timeout=TIMEOUT)
        if dump.returncode != 0:
            raise CodegenError(f"--misra: cppcheck failed: {dump.stderr.strip()[-500:]}")
        for src in sources:
            res = subprocess.run([sys.executable, str(addon), "-q", "--no-summary",
                                  f"{src}.dump"], cwd=tmp, capture_output=True, text=True,
                                 timeout=TIMEOUT)
            if res.returncode not in (0, 1) or "Traceback" in res.stderr:
                raise CodegenError(f"--misra: the MISRA addon failed on {src}: "
                                   f"{res.stderr.strip()[-500:]}")
            found.update(parse(res.stdout + "\n" + res.stderr))
    return MisraReport(version, tuple(sources), tuple(sorted(found)))


def report_line(folder: Path) -> str:
    """``misra: <summary>`` from the MISRA section of a generated folder's README."""
    text = (folder / "README.md").read_text(encoding="utf-8")
    head = "## MISRA C:2012\n\n"
    if head not in text:
        return "misra: no report in the README"
    return "misra: " + text.split(head, 1)[1].split("\n\n", 1)[0].replace("\n", " ")
