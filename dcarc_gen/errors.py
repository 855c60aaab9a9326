"""The tool's own error types.

Every error a user can cause carries the field path in the spec and, when the
spec came from a YAML file, the line of that field, so that the CLI can print
one line such as ``motor.yaml:12: plant.parameters.m.min: expected a number``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

Path = tuple  # a field path: tuple of str keys and int indices

#: a literal longer than this is shown abbreviated in messages
MAX_SHOWN = 60
_SHOWN_HEAD = 20
_LONG_TOKEN = re.compile(rf"\S{{{MAX_SHOWN + 1},}}")


def abbreviate(text: str, limit: int = MAX_SHOWN) -> str:
    """``text``, or its first 20 characters, ``…`` and its length when it is longer
    than ``limit`` (a 4000-digit number must not fill the one-line error)."""
    text = str(text)
    if len(text) <= limit:
        return text
    return f"{text[:_SHOWN_HEAD]}…({len(text)} characters)"


def quoted(text: str, limit: int = MAX_SHOWN) -> str:
    """``repr(text)``, or the repr of its first 20 characters, ``…`` and its length."""
    text = str(text)
    if len(repr(text)) <= limit:
        return repr(text)
    return f"{text[:_SHOWN_HEAD]!r}…({len(text)} characters)"


def abbreviate_tokens(text: str) -> str:
    """Every run of more than :data:`MAX_SHOWN` non-blank characters abbreviated."""
    return _LONG_TOKEN.sub(lambda m: abbreviate(m.group(0)), text)


def format_path(path: Sequence) -> str:
    """Render a field path as ``a.b[2].c`` (empty path -> ``<spec>``)."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            text = str(part)
            shown = text if text.isprintable() and text.strip() == text and text else repr(text)
            out += ("." if out else "") + abbreviate(shown, 40)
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
        msg = abbreviate_tokens(" ".join(self.message.split()))
        return f"{where}: {format_path(self.path)}: {msg}"

    def __str__(self) -> str:
        return self.one_line()
