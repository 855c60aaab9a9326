"""Read a YAML spec into plain Python data plus a map from field path to line.

ruamel.yaml (YAML 1.2, round-trip loader) keeps the line of every key and item
and rejects duplicate keys; nothing in the document is ever executed.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from ruamel.yaml import YAML
from ruamel.yaml.error import MarkedYAMLError, YAMLError

from dcarc_gen.errors import SpecError

MAX_SPEC_BYTES = 256_000  # a spec is a small hand-written file (the examples: 2-5 kB)
#: values (mappings, lists, scalars) of the document once its aliases are expanded: the
#: examples have 30-60; an alias bomb (each level repeating the one before nine times)
#: has billions, and is refused after this many, in a fraction of a second
MAX_SPEC_VALUES = 20_000
EXTREME_DECADES = 8.0  # see SourceMap.extreme_number
_LABELS = frozenset({"name", "description"})  # text, not quantities
_COUNTERS = frozenset({"name", "seed", "substeps"})  # of a scenario
_NUMBER = re.compile(r"(?<![A-Za-z_0-9.])(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_STD_TAGS = {"tag:yaml.org,2002:map", "tag:yaml.org,2002:seq", "tag:yaml.org,2002:omap"}


@dataclass
class SourceMap:
    """Where each field of a spec stands in its file (1-based lines)."""

    source: str = "spec"
    lines: dict = field(default_factory=dict)
    numbers: dict = field(default_factory=dict)  # path -> number the user wrote there
    text: str | None = None  # the text the spec was read from (copied into generated folders)

    def line_of(self, path) -> int | None:
        """Line of ``path`` or of its nearest ancestor that has one."""
        path = tuple(path)
        while True:
            if path in self.lines:
                return self.lines[path]
            if not path:
                return None
            path = path[:-1]

    def error(self, path, message: str) -> SpecError:
        """A :class:`SpecError` for ``path`` with the line filled in."""
        return SpecError(path, message, self.line_of(path), self.source)

    def extreme_number(self, decades: float = EXTREME_DECADES):
        """``(path, value)`` of the number the user wrote that lies farthest from 1 in
        orders of magnitude, if it is at least ``decades`` of them away (|x| ≥ 1e8 or
        |x| ≤ 1e-8 by default); None otherwise. Numbers inside expression strings
        count. Used to name the likely culprit of a numerical failure."""
        best = None
        for path, value in self.numbers.items():
            if value == 0 or not math.isfinite(value):
                continue
            size = abs(math.log10(abs(value)))
            if size >= decades and (best is None or size > best[0]):
                best = (size, path, value)
        return None if best is None else (best[1], best[2])


def _plain(node, path, lines, src, budget=None):
    """Convert ruamel's round-trip objects to dict/list/str/int/float/bool/None.

    ``budget`` counts the values produced: an alias is expanded each time it is
    used, so the count (not the text size) bounds the work and memory.
    """
    from ruamel.yaml.comments import CommentedMap, CommentedSeq

    if budget is None:
        budget = [MAX_SPEC_VALUES]
    budget[0] -= 1
    if budget[0] < 0:
        top = path[:1]
        raise SpecError(top, f"the YAML document expands to more than {MAX_SPEC_VALUES} "
                        "values (aliases '*name' repeat what they refer to); a spec has "
                        "about a hundred", lines.get(top), src)
    tag = getattr(getattr(node, "tag", None), "value", None)
    if isinstance(node, (CommentedMap, CommentedSeq)) and tag and tag not in _STD_TAGS:
        raise SpecError(path, f"YAML tag {tag} is not allowed (plain data only)",
                        lines.get(path), src)
    if isinstance(node, CommentedMap):
        out = {}
        for key in node:
            if not isinstance(key, (str, int)) or isinstance(key, bool):
                raise SpecError(path, f"mapping keys must be plain names, got {key!r}",
                                node.lc.key(key)[0] + 1 if hasattr(node, "lc") else None, src)
            skey = str(key)
            try:
                kline, _ = node.lc.key(key)
                vline, _ = node.lc.value(key)
                lines[path + (skey,)] = kline + 1
                del vline
            except (KeyError, TypeError, AttributeError):
                pass
            out[skey] = _plain(node[key], path + (skey,), lines, src, budget)
        return out
    if isinstance(node, CommentedSeq):
        out = []
        for i, item in enumerate(node):
            with contextlib.suppress(KeyError, TypeError, AttributeError, IndexError):
                lines[path + (i,)] = node.lc.item(i)[0] + 1
            out.append(_plain(item, path + (i,), lines, src, budget))
        return out
    if node is None or isinstance(node, bool):
        return node
    if isinstance(node, int):
        return int(node)
    if isinstance(node, float):
        return float(node)
    if isinstance(node, str):
        return str(node)
    if isinstance(node, (datetime.date, datetime.datetime)):
        raise SpecError(path, "a date/time value is not allowed here (quote it if it is text)",
                        lines.get(path), src)
    raise SpecError(path, f"unsupported YAML value of type {type(node).__name__} "
                    "(tags and custom objects are not allowed)", lines.get(path), src)


def load_yaml_text(text: str, source: str = "spec") -> tuple[dict, SourceMap]:
    """Parse YAML text into plain data and a :class:`SourceMap`.

    Parameters
    ----------
    text : str
        The YAML document.
    source : str
        Name used in error messages (usually the file name).

    Returns
    -------
    data : dict
        The document as plain Python data.
    smap : SourceMap
        Lines of every key and sequence item.

    Raises
    ------
    SpecError
        Syntax errors, duplicate keys, a document that is not a mapping.
    """
    if len(text.encode("utf-8", "replace")) > MAX_SPEC_BYTES:
        raise SpecError((), f"spec is larger than {MAX_SPEC_BYTES} bytes", None, source)
    yaml = YAML(typ="rt", pure=True)
    yaml.allow_duplicate_keys = False
    try:
        with warnings.catch_warnings():  # ruamel warns on reused anchors: not the user's concern
            warnings.simplefilter("ignore")
            doc = yaml.load(io.StringIO(text))
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = " ".join(str(exc.problem or exc).split())
        if "duplicate key" in str(exc).lower():
            problem = "duplicate key: " + problem
        raise SpecError((), f"YAML error: {problem}", line, source) from None
    except YAMLError as exc:
        raise SpecError((), f"YAML error: {' '.join(str(exc).split())}", None, source) from None
    except RecursionError:
        raise SpecError((), "YAML document is nested too deeply", None, source) from None
    except Exception as exc:  # the parser choked on an exotic construct (e.g. a mapping key)
        raise SpecError((), f"YAML error: unsupported construct ({type(exc).__name__}: "
                        f"{' '.join(str(exc).split())[:120]})", None, source) from None
    smap = SourceMap(source=source, text=text)
    if doc is None:
        raise SpecError((), "the spec is empty; expected a mapping with name, plant, "
                        "reference and controller", None, source)
    try:
        data = _plain(doc, (), smap.lines, source)
    except RecursionError:
        raise SpecError((), "YAML document is nested too deeply", None, source) from None
    _record_numbers(data, smap.numbers)
    if not isinstance(data, dict):
        lc = getattr(doc, "lc", None)
        line = (lc.line + 1) if lc is not None and lc.line is not None else None
        raise SpecError((), "the spec must be a YAML mapping (key: value lines), "
                        f"got {type(data).__name__}", line, source)
    return data, smap


def _record_numbers(data, out: dict) -> None:
    """Every number of ``data`` by path; for a string, its largest-magnitude literal."""
    todo = [((), data)]
    while todo:
        path, node = todo.pop()
        if (len(path) == 1 and path[0] in _LABELS) or \
                (len(path) == 3 and path[0] == "scenarios" and path[2] in _COUNTERS):
            continue  # labels and counters, not physical numbers
        if isinstance(node, dict):
            todo += [(path + (k,), v) for k, v in node.items()]
        elif isinstance(node, list):
            todo += [(path + (i,), v) for i, v in enumerate(node)]
        elif isinstance(node, (int, float)) and not isinstance(node, bool):
            with contextlib.suppress(OverflowError):
                out[path] = float(node)
        elif isinstance(node, str) and len(node) <= 10_000:
            vals = []
            for lit in _NUMBER.findall(node):
                with contextlib.suppress(ValueError, OverflowError):
                    vals.append(float(lit))
            vals = [v for v in vals if v != 0 and math.isfinite(v)]
            if vals:
                out[path] = max(vals, key=lambda v: abs(math.log10(abs(v))))


def load_yaml_file(path) -> tuple[dict, SourceMap]:
    """Read and parse a YAML file; see :func:`load_yaml_text`."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise SpecError((), f"cannot read spec file: {exc.strerror}", None, str(path)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError((), "spec file is not valid UTF-8 text", None, str(path)) from None
    return load_yaml_text(text, source=str(path))
