"""docs/tutorial.md runs as written: its files are written and its commands run, in order,
in an empty folder; each command's exit status and output are checked against the page.

Blocks: ```yaml NAME / ```c NAME write the file NAME; ```console blocks hold commands
(``$ `` lines, ``# exit N`` when the status is not 0) each followed by its expected output,
where ``...`` stands for any text (as doctest's ELLIPSIS).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TUTORIAL = ROOT / "docs" / "tutorial.md"
FENCE = re.compile(r"^```(\w+)(?: +(\S+))?\n(.*?)^```\n", re.S | re.M)
EXIT = re.compile(r"#\s*exit\s+(\d+)\s*$")
SLOW_COMMANDS = ("dcarc-gen tune",)  # the search: the fast test uses the spec as it is


@dataclass
class Step:
    line: int
    file: str | None = None     # write this file ...
    text: str = ""              # ... with this text, or run this command
    command: str | None = None
    status: int = 0
    expected: str = ""


def steps(path: Path = TUTORIAL) -> list[Step]:
    text = path.read_text(encoding="utf-8")
    out: list[Step] = []
    for m in FENCE.finditer(text):
        kind, name, body = m.groups()
        line = text.count("\n", 0, m.start()) + 1
        if name is not None:
            out.append(Step(line, file=name, text=body))
            continue
        if kind != "console":
            continue
        current: Step | None = None
        for i, row in enumerate(body.splitlines()):
            if row.startswith("$ "):
                command = row[2:]
                status = EXIT.search(command)
                current = Step(line + 1 + i, command=command,
                               status=int(status[1]) if status else 0)
                out.append(current)
            else:
                assert current is not None, f"{path.name}:{line + 1 + i}: output before a $ line"
                current.expected += row + "\n"
    return out


def matches(expected: str, output: str) -> bool:
    """Whether ``output`` is ``expected`` with each ``...`` standing for any text."""
    pattern = ".*?".join(re.escape(part) for part in expected.strip().split("..."))
    lines = "\n".join(ln.rstrip() for ln in output.strip().splitlines())
    return re.fullmatch(pattern, lines, re.S) is not None


def run_tutorial(folder: Path, fast: bool) -> list[str]:
    """Write the files and run the commands of the tutorial in ``folder``; the commands run."""
    bin_dir = folder / ".bin"
    bin_dir.mkdir()
    shim = bin_dir / "dcarc-gen"  # the installed command, from this checkout
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m dcarc_gen "$@"\n')
    shim.chmod(0o755)
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
               PYTHONPATH=str(ROOT), PYTHONUNBUFFERED="1", LC_ALL="C", COLUMNS="100")
    ran = []
    for step in steps():
        where = f"{TUTORIAL.name}:{step.line}"
        if step.file is not None:
            (folder / step.file).write_text(step.text)
            continue
        assert step.command is not None
        command = step.command
        check_output = True
        if fast and command.startswith(SLOW_COMMANDS):
            out = re.search(r"-o +(\S+)", command)
            assert out, where
            command = f"cp mass_spring.yaml {out[1]}"  # the untuned spec stands in
            check_output = False
        res = subprocess.run(["bash", "-c", command], cwd=folder, env=env, text=True,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        ran.append(command)
        assert res.returncode == step.status, (f"{where}: `{command}` exited "
                                               f"{res.returncode}:\n{res.stdout}")
        if check_output and step.expected.strip():
            assert matches(step.expected, res.stdout), (
                f"{where}: `{command}` printed\n{res.stdout}\nexpected\n{step.expected}")
    return ran


def test_the_tutorial_parses_into_every_step():
    """The page holds the whole path: a blank spec to a running C program."""
    found = steps()
    files = {s.file for s in found if s.file}
    assert files == {"mass_spring.yaml", "main.c"}
    commands = " ; ".join(s.command for s in found if s.command)
    for part in ("dcarc-gen check", "sed -i", "dcarc-gen simulate", "dcarc-gen compare",
                 "dcarc-gen tune", "dcarc-gen generate", "make", "cc ", "./servo"):
        assert part in commands, part
    first = next(s for s in found if s.command)
    assert first.status == 2 and "error:" in first.expected  # the first error, reported
    assert matches("a ... c\n...\nz", "a b c\nx\ny\nz")
    assert not matches("a ... c", "a b d")


@pytest.mark.skipif(shutil.which("cc") is None or shutil.which("make") is None,
                    reason="needs cc and make")
def test_tutorial_runs_without_the_tuning_search(tmp_path):
    """Every command but the tuning search (the untuned spec stands in for its output)."""
    ran = run_tutorial(tmp_path, fast=True)
    assert "./servo" in ran
    assert (tmp_path / "firmware" / "mass_spring" / "libdcarc_mass_spring.a").is_file()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("cc") is None or shutil.which("make") is None,
                    reason="needs cc and make")
def test_tutorial_runs_as_written(tmp_path):
    """Every command exactly as the page shows it, the tuning search included."""
    ran = run_tutorial(tmp_path, fast=False)
    assert any(c.startswith("dcarc-gen tune") for c in ran)
    tuned = (tmp_path / "tuned.yaml").read_text()
    assert "k_xi: 20\n" not in tuned  # the search changed the gains
