"""Files shipped with the package: the bundled examples and the Jinja2 templates.

In a wheel they live inside the package (``dcarc_gen/examples``,
``dcarc_gen/templates``); in a source checkout they are the top-level
``examples/`` and ``templates/`` folders.
"""

from __future__ import annotations

from pathlib import Path

_PKG = Path(__file__).resolve().parent


def resource_dir(name: str) -> Path:
    """The folder ``name`` (examples, templates) inside the package or the checkout."""
    inside = _PKG / name
    if inside.is_dir():
        return inside
    beside = _PKG.parent / name
    if beside.is_dir():
        return beside
    raise FileNotFoundError(f"dcarc-gen data folder '{name}' is missing from the install")


def example_names() -> list[str]:
    """Names of the bundled examples (file stems)."""
    return sorted(p.stem for p in resource_dir("examples").glob("*.yaml"))


def example_path(name: str) -> Path:
    """Path of a bundled example by name (``linear_motor``) or file name."""
    stem = name[:-5] if name.endswith(".yaml") else name
    p = resource_dir("examples") / f"{stem}.yaml"
    if not p.is_file():
        raise KeyError(stem)
    return p
