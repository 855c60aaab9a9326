"""Build step: compile a generated controller folder with the system C compiler.

Used by the tests and the verification harness; the generated ``<name>.py``
driver carries its own copy of the build command so that it works alone.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterable, Sequence
from pathlib import Path

from dcarc_gen.errors import DcarcError

STRICT_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
DEFAULT_OPT = ("-O2",)
HOST_COMPILER_HINT = ("install one (Debian/Ubuntu: apt-get install gcc; Fedora: dnf install gcc) "
                      "or set $CC to the C99 compiler to use")

StrPath = str | os.PathLike[str]


class BuildError(RuntimeError):
    """The compiler failed; the message holds its command line and output."""


class ToolNotFoundError(DcarcError):
    """A program the request needs (a C compiler, binutils) is not installed.

    A problem of the user's environment, not of dcarc-gen: the message names the
    program and how to install it.
    """


def require_tool(tool: str, hint: str, needed_for: str, what: str = "the program") -> str:
    """``tool`` if it is on PATH, else :class:`ToolNotFoundError`; ``hint`` says how to
    install it ("install it (Debian: apt-get install binutils)")."""
    if shutil.which(tool) is None:
        raise ToolNotFoundError(f"{needed_for} needs {what} '{tool}', which is not on PATH: "
                                f"{hint}")
    return tool


def compiler(name: str | None = None) -> str:
    """The C compiler to use: ``name``, ``$CC`` or ``cc``."""
    cc = name or os.environ.get("CC", "cc")
    return require_tool(cc, HOST_COMPILER_HINT, "building the generated C", "the C compiler")


def sources(folder: StrPath) -> list[Path]:
    """The C sources of a generated folder (sorted)."""
    return sorted(Path(folder).glob("*.c"))


def run(cmd: Sequence[object]) -> None:
    """Run ``cmd``; :class:`BuildError` with its output when it fails."""
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise BuildError(f"{' '.join(map(str, cmd))}\n{proc.stdout}{proc.stderr}")


def compile_objects(folder: StrPath, out_dir: StrPath, cc: str | None = None,
                    flags: Sequence[str] = STRICT_FLAGS,
                    extra: Sequence[str] = DEFAULT_OPT) -> list[Path]:
    """Compile every source of ``folder`` to ``out_dir/*.o``."""
    cc = compiler(cc)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    objs = []
    for src in sources(folder):
        obj = out / (src.stem + ".o")
        run([cc, *flags, *extra, "-fPIC", "-c", src, "-o", obj])
        objs.append(obj)
    return objs


def compile_shared(folder: StrPath, out_path: StrPath, cc: str | None = None,
                   flags: Sequence[str] = STRICT_FLAGS,
                   extra: Sequence[str] = DEFAULT_OPT) -> Path:
    """Build the shared library of a generated folder at ``out_path``."""
    cc = compiler(cc)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    run([cc, *flags, *extra, "-fPIC", "-shared", "-o", out, *sources(folder), "-lm"])
    return out


def _nm(args: Sequence[str], files: Iterable[StrPath]) -> list[str]:
    nm = require_tool("nm", "install it (Debian/Ubuntu: apt-get install binutils)",
                      "listing symbols")
    return subprocess.run([nm, *args, *map(str, files)], capture_output=True, text=True,
                          check=True).stdout.splitlines()


def exported_symbols(obj_files: Iterable[StrPath]) -> list[str]:
    """Names of the symbols the object files define with external linkage (nm)."""
    names = [parts[2] for parts in map(str.split, _nm(["-g", "--defined-only"], obj_files))
             if len(parts) == 3]
    return sorted(set(names))


def dynamic_symbols(shared_lib: StrPath) -> list[str]:
    """Names a shared library exports (``nm -D --defined-only``)."""
    names = [parts[2] for parts in map(str.split, _nm(["-D", "--defined-only"], [shared_lib]))
             if len(parts) == 3]
    return sorted(set(names))


def undefined_symbols(obj_files: Iterable[StrPath]) -> list[str]:
    """Names the object files need from elsewhere (nm -u)."""
    return sorted({ln.split()[-1] for ln in _nm(["-u"], obj_files)
                   if ln.strip() and ":" not in ln})
