"""Build step: compile a generated controller folder with the system C compiler.

Used by the tests and the verification harness; the generated ``<name>.py``
driver carries its own copy of the build command so that it works alone.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

STRICT_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")


class BuildError(RuntimeError):
    """The compiler failed; the message holds its command line and output."""


def compiler(name: str | None = None) -> str:
    """The C compiler to use: ``name``, ``$CC`` or ``cc``."""
    cc = name or os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise BuildError(f"C compiler '{cc}' not found")
    return cc


def sources(folder: Path) -> list[Path]:
    """The C sources of a generated folder (sorted)."""
    return sorted(Path(folder).glob("*.c"))


def run(cmd: list) -> None:
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"{' '.join(map(str, cmd))}\n{proc.stdout}{proc.stderr}")


def compile_objects(folder, out_dir, cc: str | None = None, flags=STRICT_FLAGS,
                    extra=("-O2",)) -> list[Path]:
    """Compile every source of ``folder`` to ``out_dir/*.o``."""
    cc = compiler(cc)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    objs = []
    for src in sources(folder):
        obj = out_dir / (src.stem + ".o")
        run([cc, *flags, *extra, "-fPIC", "-c", src, "-o", obj])
        objs.append(obj)
    return objs


def compile_shared(folder, out_path, cc: str | None = None, flags=STRICT_FLAGS,
                   extra=("-O2",)) -> Path:
    """Build the shared library of a generated folder at ``out_path``."""
    cc = compiler(cc)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    run([cc, *flags, *extra, "-fPIC", "-shared", "-o", out_path, *sources(folder), "-lm"])
    return out_path


def exported_symbols(obj_files) -> list[str]:
    """Names of the symbols the object files define with external linkage (nm)."""
    out = subprocess.run(["nm", "-g", "--defined-only", *map(str, obj_files)],
                         capture_output=True, text=True, check=True).stdout
    names = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            names.append(parts[2])
    return sorted(set(names))


def undefined_symbols(obj_files) -> list[str]:
    """Names the object files need from elsewhere (nm -u)."""
    out = subprocess.run(["nm", "-u", *map(str, obj_files)], capture_output=True, text=True,
                         check=True).stdout
    return sorted({ln.split()[-1] for ln in out.splitlines() if ln.strip() and ":" not in ln})
