"""The package's layout shows the pipeline: spec → design → codegen → verify → tune →
(api, cli).

No module imports a later stage (walked over every ``import`` statement, also
the ones inside functions), and every stage is a subpackage. The one exception: the
package root re-exports the API (``dcarc_gen.load_spec`` …), imported inside a function
on first use, never at import time.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "dcarc_gen"
STAGES = {"errors": 0, "resources": 0, "spec": 1, "design": 2, "codegen": 3, "verify": 4,
          "tune": 5, "api": 6, "cli": 6, "__main__": 6}
ROOT_LAZY = {"dcarc_gen.api"}  # what the package root may import inside functions


def stage_of(module: str) -> int:
    """Pipeline stage of ``dcarc_gen.<first>...`` (the package itself is the base)."""
    parts = module.split(".")
    assert parts[0] == "dcarc_gen", module
    if len(parts) == 1 or parts[1] == "__init__":
        return 0
    return STAGES[parts[1]]


def module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def is_module(dotted: str) -> bool:
    """Whether ``dcarc_gen.a.b`` names a module or package of the source tree."""
    rel = PKG.parent.joinpath(*dotted.split("."))
    return rel.with_suffix(".py").is_file() or (rel / "__init__.py").is_file()


def imported_modules(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module) of every dcarc_gen import in a file, also inside functions.

    ``from dcarc_gen.design import linear`` counts as an import of
    ``dcarc_gen.design.linear``; ``from dcarc_gen.design import design`` of the package.
    """
    me = module_name(path)
    package = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("dcarc_gen")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("dcarc_gen"):
                continue
            for a in node.names:
                sub = f"{mod}.{a.name}"
                out.append((node.lineno, sub if is_module(sub) else mod))
    return out


MODULES = sorted(PKG.rglob("*.py"))


def test_every_module_has_a_stage():
    for path in MODULES:
        stage_of(module_name(path))


def test_stages_are_subpackages():
    for name in ("spec", "design", "codegen", "verify"):
        assert (PKG / name / "__init__.py").is_file(), name
    assert len([p for p in PKG.glob("*.py")]) <= 7, "flat modules belong in a stage package"


@pytest.mark.parametrize("path", MODULES, ids=[module_name(p) for p in MODULES])
def test_no_module_imports_a_later_stage(path):
    mine = stage_of(module_name(path))
    for line, mod in imported_modules(path):
        if path == PKG / "__init__.py" and mod in ROOT_LAZY:
            continue  # checked by test_the_root_imports_the_api_lazily
        theirs = stage_of(mod)
        assert theirs <= mine, (f"{path.relative_to(PKG.parent)}:{line} imports {mod} "
                                f"(stage {theirs}) from stage {mine}")


def test_the_walk_sees_imports(tmp_path):
    """The walker finds absolute, relative and function-level imports."""
    f = PKG / "verify" / "simulate.py"
    mods = {m for _, m in imported_modules(f)}
    assert any(m.startswith("dcarc_gen.codegen") for m in mods)
    assert stage_of("dcarc_gen.codegen.render") > stage_of("dcarc_gen.design.pipeline")


def test_the_root_imports_the_api_lazily():
    """``import dcarc_gen`` loads no stage and no API: its imports of the API are inside
    functions, and importing it pulls in neither numpy nor CasADi."""
    import subprocess
    import sys

    tree = ast.parse((PKG / "__init__.py").read_text(encoding="utf-8"))
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    for node in top:
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
        assert not any(n and n.startswith("dcarc_gen.api") for n in names), ast.dump(node)
    lazy = {m for _, m in imported_modules(PKG / "__init__.py")} - {"dcarc_gen.errors"}
    assert lazy == ROOT_LAZY
    code = ("import sys, dcarc_gen; print(sorted(m for m in sys.modules if m in "
            "('numpy', 'casadi', 'dcarc_gen.api', 'dcarc_gen.design')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=PKG.parent, check=True)
    assert res.stdout.strip() == "[]"
