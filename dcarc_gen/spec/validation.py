"""From a pydantic ValidationError to one :class:`~dcarc_gen.errors.SpecError`.

Shared by the spec (:mod:`dcarc_gen.spec.schema`) and scenario files
(:mod:`dcarc_gen.spec.scenario`): the field path of the most telling error,
its line, and a "did you mean" for an unknown field at any depth (the model
fields valid at that path) or a mistyped choice (``randm`` for ``random``).
"""

from __future__ import annotations

import difflib
import re
import types
from typing import Annotated, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError

from dcarc_gen.errors import SpecError, abbreviate, quoted
from dcarc_gen.spec.yaml_source import SourceMap


class PathError(ValueError):
    """A ValueError raised in a validator that knows its exact field path."""

    def __init__(self, path, message):
        super().__init__(message)
        self.path = tuple(path)
        self.message = message


def did_you_mean(word, choices) -> str:
    """``; did you mean 'x'?`` for the closest of ``choices``, or ``""``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def _shown(value) -> str:
    if isinstance(value, (dict, list)):
        return type(value).__name__
    return quoted(value) if isinstance(value, str) else abbreviate(repr(value))


def clean_loc(loc, data, typ: str = "") -> tuple:
    """The field path of a pydantic error location, with union-member tags removed.

    Walks the validated data: a part is kept when it is a key or index that exists
    there (or, for a missing/unknown field, the last key); anything else is a tag
    pydantic adds for union members (``float``, ``literal['auto']``, …).
    """
    out = []
    node = data
    parts = list(loc)
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        in_dict = isinstance(node, dict) and isinstance(part, str) and part in node
        in_list = isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node)
        if in_dict or in_list:
            out.append(part)
            node = node[part]
        elif last and typ == "missing" and isinstance(node, dict) and isinstance(part, str):
            out.append(part)
    return tuple(out)


def _members(annotation) -> list:
    """What a field annotation can hold: model classes, ("list", T), ("dict", T)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    origin, args = get_origin(annotation), get_args(annotation)
    if origin is Annotated:
        return _members(args[0])
    if origin is Union or origin is getattr(types, "UnionType", None):
        return [m for a in args for m in _members(a)]
    if origin is list and args:
        return [("list", args[0])]
    if origin is dict and len(args) == 2:
        return [("dict", args[1])]
    return []


def fields_at(root: type[BaseModel], path) -> list[str]:
    """The field names a mapping at ``path`` (a data path below ``root``) may have."""
    current: list = [root]
    for part in path:
        nxt: list = []
        for member in current:
            if isinstance(member, type) and issubclass(member, BaseModel):
                field = member.model_fields.get(part) if isinstance(part, str) else None
                if field is not None:
                    nxt += _members(field.annotation)
            elif isinstance(part, {"list": int, "dict": str}[member[0]]):
                nxt += _members(member[1])
        current = nxt
    names: list[str] = []
    for member in current:
        if isinstance(member, type) and issubclass(member, BaseModel):
            names += [n for n in member.model_fields if n not in names]
    return names


def _describe(err: dict, data) -> tuple[tuple, str]:
    typ = err.get("type", "")
    loc = clean_loc(err.get("loc", ()), data, typ)
    ctx = err.get("ctx") or {}
    exc = ctx.get("error")
    if isinstance(exc, PathError):
        return exc.path, exc.message
    msg = err.get("msg", "invalid value")
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if typ == "extra_forbidden":
        return loc, f"unknown field '{loc[-1]}'" if loc else "unknown field"
    if typ == "missing":
        return loc, "required field is missing"
    inp = err.get("input")
    if typ in ("dict_type", "model_type", "model_attributes_type"):
        return loc, f"expected a mapping (key: value lines); got {type(inp).__name__}"
    if typ.endswith("_type") or typ in ("literal_error", "finite_number"):
        return loc, f"{abbreviate(msg)}; got {_shown(inp)}"
    return loc, msg


def _choices(errors) -> list[str]:
    """The quoted choices of the literal errors (``'random' or 'initial'``)."""
    out: list[str] = []
    for e in errors:
        if e.get("type") == "literal_error":
            out += re.findall(r"'([^']*)'", str((e.get("ctx") or {}).get("expected", "")))
    return out


def first_error(exc: ValidationError, smap: SourceMap, data, root: type[BaseModel],
                base: tuple = ()) -> SpecError:
    """The one error to report for ``exc`` (``data`` validated as ``root`` at ``base``)."""
    errors = exc.errors(include_url=False)
    extra = [e for e in errors if e.get("type") == "extra_forbidden"]
    if extra:  # a typo explains the "missing field" errors that come with it
        loc = clean_loc(extra[0]["loc"], data)
        name = loc[-1] if loc else "?"
        missing = [clean_loc(e["loc"], data, "missing") for e in errors
                   if e.get("type") == "missing"]
        same_parent = [m[-1] for m in missing if m and m[:-1] == loc[:-1]]
        hint = did_you_mean(name, same_parent) if loc else ""
        if loc and not hint:
            known = [f for f in fields_at(root, loc[:-1]) if f not in _present(data, loc[:-1])]
            hint = did_you_mean(name, known)
        return smap.error(base + loc, f"unknown field '{abbreviate(name, 40)}'" + hint)
    # prefer the error with the deepest path (the most specific one in a union)
    described = [_describe(e, data) for e in errors]
    known_lines = [d for d in described if smap.line_of(base + d[0]) is not None] or described
    path, msg = max(known_lines, key=lambda d: len(d[0]))
    inp = errors[0].get("input")
    if len(errors) > 1 and all(e.get("type", "").endswith(("_type", "literal_error"))
                               for e in errors):
        # a union mismatch: say what each alternative wanted, once
        wants = sorted({_describe(e, data)[1].split(";")[0] for e in errors})
        path = clean_loc(errors[0]["loc"], data)
        msg = "expected one of: " + " | ".join(wants) + f"; got {_shown(inp)}"
    if isinstance(inp, str) and all(e.get("input") is inp for e in errors):
        msg += did_you_mean(inp, _choices(errors))
    return smap.error(base + tuple(path), msg)


def _present(data, path) -> set:
    node = data
    for part in path:
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            return set()
    return set(node) if isinstance(node, dict) else set()

