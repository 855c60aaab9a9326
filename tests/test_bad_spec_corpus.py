"""The bad-spec corpus: every file in tests/bad_specs/ must be refused with its exact message.

Each file starts with ``# expect: LINE: field.path: message`` (``-`` when no line
applies). The CLI must exit with status 2, print exactly that one line, no
traceback, and write nothing into the output folder. docs/rejected-inputs.md
lists every case (kept in sync by a test).
"""

from pathlib import Path

import pytest
from click.testing import CliRunner

from dcarc_gen.cli import main

CORPUS = sorted((Path(__file__).parent / "bad_specs").glob("*.yaml"))
DOC = Path(__file__).resolve().parent.parent / "docs" / "rejected-inputs.md"


def expected(path: Path) -> tuple[str, str]:
    head = path.read_text().splitlines()[0]
    assert head.startswith("# expect: "), path
    line, msg = head[len("# expect: "):].split(":", 1)
    return line.strip(), msg.strip()


def test_corpus_is_large_enough():
    assert len(CORPUS) >= 40


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_refused_with_exact_message(path, tmp_path):
    line, msg = expected(path)
    res = CliRunner().invoke(main, ["check", str(path)])
    assert res.exit_code == 2, res.output
    err = res.stderr
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    # the expected line counts the "# expect" header the corpus file starts with
    where = f"{path}:{int(line) + 1}" if line != "-" else f"{path}"
    assert lines[0] == f"error: {where}: {msg}"
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["generate", str(path), "-o", str(out)])
    assert res.exit_code == 2
    assert not out.exists() or not any(out.iterdir())


COMMANDS = {
    "check": lambda spec, out: ["check", spec],
    "check-json": lambda spec, out: ["check", "--json", spec],
    "generate": lambda spec, out: ["generate", spec, "-o", out],
    "simulate": lambda spec, out: ["simulate", spec, "--backend", "python", "--out", out],
    "compare": lambda spec, out: ["compare", spec, "--duration", "0.01", "--out", out],
}


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_no_case_is_an_internal_error(path, tmp_path):
    """Exit status 3 ("internal error, please report it") is for bugs: no input of the
    corpus reaches it, whichever command reads it; each is a user error (status 2) in
    one line, and nothing is written."""
    for name, args in COMMANDS.items():
        out = tmp_path / name
        res = CliRunner().invoke(main, args(str(path), str(out)))
        assert res.exit_code == 2, (name, res.exit_code, res.output)
        assert "internal error" not in res.stderr and "please report" not in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1, (name, res.stderr)
        assert not out.exists() or not any(out.iterdir()), name


def test_docs_table_lists_every_case():
    text = DOC.read_text()
    for path in CORPUS:
        _, msg = expected(path)
        assert f"`{path.stem}`" in text, path.stem
        assert msg.split(": ", 1)[1][:40].replace("|", "\\|") in text, path.stem
