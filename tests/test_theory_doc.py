"""docs/theory.md against the rest of the repository.

(a) every paper equation number cited as ``[N]`` in the package, the templates,
    the docs, the examples and the README is defined in docs/theory.md by a
    display equation tagged ``\\tag{N}`` (the one convention used there);
(b) no file of the repository points at material outside it (the patterns are
    assembled from pieces so that this file does not match itself);
(c) docs/theory.md cites the paper, conference and journal versions, with
    BibTeX entries for both;
(d) every "theory §N" cited in the repository is a numbered section of
    docs/theory.md, every "paper §N" a section of the paper, and theory.md
    itself has no bare "§".

A citation ``[N]`` is told apart from code by its context: in Python only
comments and string literals are read (``x[0]`` and ``counter = [0]`` are
code), and everywhere an index (``poles[0]``, ``f(x)[1]``) or a value
(``= [0]``, ``: [40]``) is not a citation.
"""

from __future__ import annotations

import io
import os
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
THEORY = ROOT / "docs" / "theory.md"

# [N] with 1–2 digits, not an index (after a name, a closing bracket or a quote),
# not a value (after '=' or ':'), not a Markdown link label ([1](url)).
CITATION = re.compile(r"(?<![\w)\]}'\"`])(?<![=:])(?<![=:] )\[(\d{1,2})\](?!\()")
TAG = re.compile(r"\\tag\{(\d+)\}")
THEORY_REF = re.compile(r"theory\s+§\s*(\d+)", re.IGNORECASE)
PAPER_REF = re.compile(r"paper\s+§\s*(\d+)", re.IGNORECASE)
PAPER_SECTIONS = range(1, 7)  # paper §1 introduction … paper §6 conclusions

_STRING_TOKENS = {tokenize.STRING, tokenize.COMMENT}
if hasattr(tokenize, "FSTRING_MIDDLE"):  # Python ≥ 3.12 splits f-strings
    _STRING_TOKENS.add(tokenize.FSTRING_MIDDLE)


# ----------------------------------------------------------------- collecting

def python_prose(source: str) -> str:
    """The comments and string literals of a Python source (all of it if it does
    not tokenize, e.g. mid-edit: the citation filter still skips indexing)."""
    try:
        toks = [t.string for t in tokenize.generate_tokens(io.StringIO(source).readline)
                if t.type in _STRING_TOKENS]
    except (tokenize.TokenError, IndentationError, SyntaxError):
        return source
    return "\n".join(toks)


def citations_in(text: str) -> set[int]:
    return {int(m.group(1)) for m in CITATION.finditer(text)}


def cited_files() -> list[Path]:
    """The files whose [N] citations theory.md must define."""
    files = sorted((ROOT / "dcarc_gen").rglob("*.py"))
    files += sorted(p for p in (ROOT / "templates").glob("*") if p.is_file())
    files += sorted(p for p in (ROOT / "docs").glob("*.md") if p.resolve() != THEORY.resolve())
    files += sorted((ROOT / "examples").glob("*.yaml"))
    files.append(ROOT / "README.md")
    return [p for p in files if p.is_file()]


def prose_of(path: Path) -> str:
    text = path.read_text(encoding="utf-8")
    return python_prose(text) if path.suffix == ".py" else text


def collect_citations() -> dict[int, list[str]]:
    """N -> the files (relative paths) citing [N]."""
    found: dict[int, list[str]] = {}
    for path in cited_files():
        for n in citations_in(prose_of(path)):
            found.setdefault(n, []).append(str(path.relative_to(ROOT)))
    return found


def strip_code_fences(markdown: str) -> str:
    return re.sub(r"^```.*?^```[^\n]*$", "", markdown, flags=re.S | re.M)


def display_blocks(markdown: str) -> list[str]:
    """The $$ … $$ display-math blocks (outside fenced code)."""
    parts = strip_code_fences(markdown).split("$$")
    assert len(parts) % 2 == 1, "unbalanced $$ in docs/theory.md"
    return parts[1::2]


def defined_tags(markdown: str) -> list[int]:
    return [int(t) for block in display_blocks(markdown) for t in TAG.findall(block)]


def missing_tags(cited: dict[int, list[str]], tags) -> dict[int, list[str]]:
    have = set(tags)
    return {n: where for n, where in sorted(cited.items()) if n not in have}


@pytest.fixture(scope="module")
def theory() -> str:
    assert THEORY.is_file(), "docs/theory.md is missing"
    return THEORY.read_text(encoding="utf-8")


# ------------------------------------------------------ (a) equation numbers

def test_collector_tells_citations_from_code():
    text = "x[0] of [34]; counter = [0]; poles: [40]; f(x)[1]; see [2] and [55]."
    assert citations_in(text) == {2, 34, 55}
    src = 'a = b[1]  # gain of [33]\ns = "bound [23]"\nc = [7]\nd = f"{x[0]} [36]"\n'
    assert citations_in(python_prose(src)) == {23, 33, 36}


def test_every_cited_equation_number_is_tagged(theory):
    files = cited_files()
    assert any(p.suffix == ".py" for p in files) and (ROOT / "README.md") in files
    cited = collect_citations()
    missing = missing_tags(cited, defined_tags(theory))
    assert not missing, "cited [N] without a \\tag{N} in docs/theory.md: " + "; ".join(
        f"[{n}] in {', '.join(sorted(set(w)))}" for n, w in missing.items())


def test_missing_tag_is_reported():
    doc = "$$\na=b \\tag{33}\n$$\ntext $x$ \\tag{34} outside display math\n"
    assert defined_tags(doc) == [33]
    assert missing_tags({33: ["x.py"], 34: ["y.md"]}, defined_tags(doc)) == {34: ["y.md"]}


def test_tags_are_unique_and_in_display_math(theory):
    tags = defined_tags(theory)
    dupes = sorted({t for t in tags if tags.count(t) > 1})
    assert not dupes, f"equation numbers tagged more than once: {dupes}"
    outside = TAG.findall("".join(strip_code_fences(theory).split("$$")[0::2]))
    assert not outside, f"\\tag outside $$ … $$ display math: {outside}"
    for block in display_blocks(theory):
        assert len(TAG.findall(block)) <= 1, "one \\tag per display equation: " + block[:80]


# ------------------------------------------- (b) nothing outside the repository

FORBIDDEN = re.compile("|".join(re.escape(p) for p in (
    "math" + " page", "codegen" + " note", ".." + "/shared", "shared" + "/dcarc")).encode(),
    re.I)
SKIP_DIRS = {".git", "__pycache__", "build", "dist", ".pytest_cache", ".hypothesis",
             ".mypy_cache", ".ruff_cache", ".tox", ".nox", ".venv", "venv", "node_modules"}
SKIP_PATHS = {"out", "benchmarks/results/cache"}  # tool output and caches (.gitignore)
SKIP_SUFFIXES = {".pyc", ".pyo", ".so", ".o", ".a", ".dylib", ".dll", ".exe"}


def repository_files():
    for top, dirs, files in os.walk(ROOT):
        rel = Path(top).relative_to(ROOT)
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.endswith(".egg-info")
                         and (rel / d).as_posix() not in SKIP_PATHS)
        for name in sorted(files):
            path = Path(top) / name
            if path.suffix not in SKIP_SUFFIXES and path.is_file():
                yield path


def test_forbidden_pattern_is_found():
    assert FORBIDDEN.search(("see the " + "Math" + " Page" + " section").encode())
    assert FORBIDDEN.search(("../" + "shared/x.md").encode())
    assert not FORBIDDEN.search(b"see theory \xc2\xa73 and paper \xc2\xa75")


def test_no_file_points_outside_the_repository():
    hits = []
    for path in repository_files():
        data = path.read_bytes()
        for m in FORBIDDEN.finditer(data):
            line = data.count(b"\n", 0, m.start()) + 1
            hits.append(f"{path.relative_to(ROOT)}:{line}: {m.group().decode(errors='replace')}")
    assert not hits, f"{len(hits)} references to material outside the repository:\n" + \
        "\n".join(hits)


# ----------------------------------------------------------------- (c) citation

def bibtex_entries(text: str, kind: str) -> list[dict]:
    """Fields of every @kind{…} entry (brace-delimited values, braces removed)."""
    entries = []
    for m in re.finditer(r"@" + kind + r"\s*\{", text, re.I):
        depth, i = 1, m.end()
        while depth and i < len(text):
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        assert depth == 0, f"unterminated @{kind} entry"
        body = text[m.end():i - 1]
        fields = {}
        for f in re.finditer(r"(\w+)\s*=\s*(\{(?:[^{}]|\{[^{}]*\})*\}|\"[^\"]*\"|\d+)", body):
            value = re.sub(r"[{}\"]", "", f.group(2))
            fields[f.group(1).lower()] = " ".join(value.split())
        entries.append(fields)
    return entries


TITLE = "desired compensation adaptive robust control"


def test_citation_in_prose(theory):
    prose = " ".join(strip_code_fences(theory).split()).lower()
    assert TITLE in prose
    assert "imece" in prose or "1998" in prose
    assert "061001" in prose
    assert "conference" in prose and "equation numbers" in prose  # which version is used


def test_bibtex_entries(theory):
    conf = bibtex_entries(theory, "inproceedings")
    journal = bibtex_entries(theory, "article")
    assert conf and journal, "need a BibTeX @inproceedings and an @article"
    c, j = conf[0], journal[0]
    assert TITLE in c.get("title", "").lower() and TITLE in j.get("title", "").lower()
    assert "yao" in c.get("author", "").lower() and "yao" in j.get("author", "").lower()
    assert "imece" in c.get("booktitle", "").lower() or "mechanical engineering congress" in \
        c.get("booktitle", "").lower()
    assert c.get("year") == "1998" and c.get("pages", "").replace("–", "--") == "569--575"
    assert "64" in c.get("series", "") + c.get("volume", "")
    assert "dynamic systems, measurement, and control" in j.get("journal", "").lower()
    assert (j.get("volume"), j.get("number"), j.get("year")) == ("131", "6", "2009")
    assert "061001" in j.get("pages", "") + j.get("eid", "")


def test_bibtex_parser_rejects_a_wrong_entry():
    bad = "@article{k, title = {Something Else}, journal = {X}, volume = {1}, year = {2009}}"
    (entry,) = bibtex_entries(bad, "article")
    assert TITLE not in entry["title"].lower() and entry["volume"] == "1"
    assert bibtex_entries(bad, "inproceedings") == []


# ------------------------------------------------------- (d) section references

def numbered_sections(markdown: str) -> set[int]:
    return {int(n) for n in re.findall(r"^##\s+(\d+)\.\s", strip_code_fences(markdown), re.M)}


def test_theory_sections_are_numbered_0_to_8(theory):
    assert numbered_sections(theory) >= set(range(0, 9))


def test_section_references_resolve(theory):
    sections = numbered_sections(theory)
    bad = []
    for path in cited_files() + [THEORY]:
        text = path.read_text(encoding="utf-8")
        rel = path.relative_to(ROOT)
        bad += [f"{rel}: theory §{n}" for n in map(int, THEORY_REF.findall(text))
                if n not in sections]
        bad += [f"{rel}: paper §{n}" for n in map(int, PAPER_REF.findall(text))
                if n not in PAPER_SECTIONS]
    assert not bad, "references to sections that do not exist: " + ", ".join(bad)


def test_theory_has_no_bare_section_sign(theory):
    bare = [theory[max(0, m.start() - 20):m.end() + 3].replace("\n", " ")
            for m in re.finditer("§", theory)
            if not re.search(r"(paper|theory)\s+$", theory[max(0, m.start() - 8):m.start()])]
    assert not bare, f"'§' not preceded by 'paper' or 'theory': {bare}"


def test_readme_and_every_generated_readme_cite_the_paper():
    """The README, the generated READMEs and the template they come from cite the paper."""
    readmes = [ROOT / "README.md", ROOT / "templates" / "README.md.j2",
               *sorted((ROOT / "generated").glob("*/README.md"))]
    assert len(readmes) >= 5
    for path in readmes:
        text = " ".join(path.read_text(encoding="utf-8").split())
        assert "Desired Compensation Adaptive Robust Control" in text, path
        assert "IMECE 1998" in text and "061001" in text, path
        assert "docs/theory.md" in text, path


def bare_section_signs(text: str) -> list[str]:
    """Every '§' not preceded by 'paper' or 'theory' (any case) nor continuing a range (–§)."""
    out = []
    for m in re.finditer("§", text):
        before = text[max(0, m.start() - 8):m.start()]
        if not re.search(r"(paper|theory)\s+$", before, re.IGNORECASE) and \
                not before.endswith("–"):
            out.append(text[max(0, m.start() - 20):m.end() + 3].replace("\n", " "))
    return out


def test_bare_section_sign_is_found():
    found = bare_section_signs("see §3 and theory §4, Paper §5–§6")
    assert len(found) == 1 and found[0].startswith("see §3")


def test_no_bare_section_sign_anywhere():
    """A bare '§' is ambiguous (the paper's or docs/theory.md's?): none in any cited file."""
    bad = []
    for path in cited_files() + [THEORY]:
        rel = path.relative_to(ROOT)
        text = path.read_text(encoding="utf-8")
        if path.name == "test_theory_doc.py":
            continue
        bad += [f"{rel}: {b}" for b in bare_section_signs(text)]
    assert not bad, bad
