"""Generate, build and import generated controllers for the tests."""

from __future__ import annotations

import importlib.util
import sys
from functools import cache
from pathlib import Path

from dcarc_gen.codegen import CConfig, generate
from dcarc_gen.design import design
from dcarc_gen.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent


@cache
def design_for(spec_path: str):
    return design(load_spec(spec_path))


def generate_into(spec_path, out_dir, precision="double", table_end=None):
    d = design_for(str(spec_path))
    folder = generate(d, Path(spec_path).read_bytes(), out_dir,
                      CConfig(precision=precision, table_end=table_end))
    return d, folder


def import_wrapper(folder: Path):
    """Import the generated <name>.py under a unique module name."""
    name = folder.name
    mod_name = f"gen_{name}_{abs(hash(str(folder)))}"
    spec = importlib.util.spec_from_file_location(mod_name, folder / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = mod
    spec.loader.exec_module(mod)
    return mod
