"""The tool's own error types.

Every error a user can cause carries the field path in the spec and, when the
spec came from a YAML file, the line of that field, so that the CLI can print
one line such as ``motor.yaml:12: plant.parameters.m.min: expected a number``.
"""

from __future__ import annotations

from collections.abc import Sequence

Path = tuple  # a field path: tuple of str keys and int indices


def format_path(path: Sequence) -> str:
    """Render a field path as ``a.b[2].c`` (empty path -> ``<spec>``)."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "<spec>"


class DcarcError(Exception):
    """Base class of every error the tool raises on purpose (exit status 2)."""


class SpecError(DcarcError):
    """A problem with the spec: names the field path and, when known, the line.

    Parameters
    ----------
    path : tuple
        Field path inside the spec, e.g. ``("plant", "parameters", "m", "min")``.
    message : str
        What is wrong and what was expected.
    line : int, optional
        1-based line number in the YAML file; filled in by the loader.
    source : str, optional
        File name the spec came from.
    """

    def __init__(self, path: Sequence, message: str, line: int | None = None,
                 source: str | None = None):
        self.path = tuple(path)
        self.message = message
        self.line = line
        self.source = source
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """The error as a single line: ``file:line: path: message``."""
        where = self.source or "spec"
        if self.line is not None:
            where += f":{self.line}"
        msg = " ".join(self.message.split())
        return f"{where}: {format_path(self.path)}: {msg}"

    def __str__(self) -> str:
        return self.one_line()
