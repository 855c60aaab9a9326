"""generate --misra: cppcheck's MISRA C:2012 addon over the generated C of every example
finds nothing mandatory or required, and every advisory finding is a documented deviation."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from helpers import EXAMPLES, IDS, ROOT, design_for

from dcarc_gen.cli import main
from dcarc_gen.codegen import CConfig, misra
from dcarc_gen.codegen.folder import CodegenError
from dcarc_gen.codegen.render import render

MOTOR = ROOT / "examples" / "linear_motor.yaml"


def _addon() -> Path:
    if shutil.which("cppcheck") is None:
        pytest.skip("cppcheck is not installed (.ci/run installs it)")
    try:
        return misra.addon_path()
    except CodegenError:
        pytest.skip("this cppcheck has no MISRA addon")


def _assert_clean(report: misra.MisraReport) -> None:
    assert report.count(misra.M) == 0, report.findings
    assert report.count(misra.R) == 0, report.findings
    assert report.undeviated == [], report.undeviated
    assert report.compliant


@pytest.mark.parametrize("path", EXAMPLES, ids=IDS)
def test_every_example_has_no_mandatory_or_required_finding(path):
    _addon()
    d = design_for(str(path))
    files = render(d, path.read_bytes(), CConfig())
    report = misra.check(files)
    assert f"dcarc_{d.name}.c" in report.files
    _assert_clean(report)


def test_the_kernel_header_is_in_scope():
    """The law lives in dcarc_<name>__kernel.h (static inline functions): a violation put
    there is found, so the clean result above covers the kernel."""
    _addon()
    d = design_for(str(MOTOR))
    files = render(d, MOTOR.read_bytes(), CConfig())
    kernel = f"dcarc_{d.name}__kernel.h"
    text = files[kernel].decode()
    guard_end = text.rindex("#endif")
    files[kernel] = (text[:guard_end] + "static unsigned int dcarc_bad(void) "
                     "{ return 0x80000000; }\n" + text[guard_end:]).encode()
    found = {(f.file, f.rule) for f in misra.check(files).findings}
    assert (kernel, "7.2") in found, found


@pytest.mark.slow
@pytest.mark.parametrize("path", EXAMPLES, ids=IDS)
def test_single_precision_and_the_table_are_clean_too(path):
    _addon()
    d = design_for(str(path))
    configs = [CConfig(precision="single")]
    if d.backstepping is None and d.model.envelope is None:  # no table for those
        configs.append(CConfig(table_end=0.01))  # 100 rows: the same code as any length
    for cfg in configs:
        _assert_clean(misra.check(render(d, path.read_bytes(), cfg)))


def test_the_check_finds_violations_and_sorts_them_by_category(tmp_path):
    _addon()
    bad = (b"#include <string.h>\n"
           b"unsigned int big = 0x80000000;\n"          # 7.2 (required): no u suffix
           b"static int f(int a, int b) { if (a == 0 || b == 0) { return 1; } return 0; }\n"
           b"int g(char *p) { (void)f(1, 2); memset(p, 0, 4); return 0; }\n")  # 17.7 req.
    report = misra.check({"bad.c": bad})
    rules = {f.rule for f in report.findings}
    assert {"7.2", "17.7", "12.1", "15.5"} <= rules, rules
    assert report.count(misra.R) >= 2 and not report.compliant
    assert {f.rule for f in report.undeviated} >= {"7.2", "17.7", "12.1"}
    assert "15.5" not in {f.rule for f in report.undeviated}   # the documented deviation


def test_every_rule_the_addon_checks_has_a_category():
    addon = _addon().read_text()
    implemented = {m.replace("_", ".") for m in re.findall(r"def misra_(\d+_\d+)\(", addon)}
    assert len(implemented) > 100
    assert implemented <= set(misra.CATEGORY), sorted(implemented - set(misra.CATEGORY))
    assert set(misra.CATEGORY.values()) == {misra.M, misra.R, misra.A}
    for rule in misra.DEVIATIONS:
        assert misra.CATEGORY[rule] == misra.A  # only advisory rules may be deviated


def test_parse_reads_the_addon_lines():
    text = ("[a.c:12] (style) misra violation (use --rule-texts=<file> to get proper output) "
            "(Undefined) [misra-c2012-15.5]\nChecking a.c.dump...\n"
            "[sub/b.h:3] (style) misra violation [misra-c2012-dir-4.9]\n")
    assert misra.parse(text) == [misra.Finding("a.c", 12, "15.5"),
                                 misra.Finding("b.h", 3, "dir-4.9")]
    assert misra.Finding("b.h", 3, "dir-4.9").category == misra.A


def test_generate_misra_writes_the_report_into_the_readme(tmp_path):
    _addon()
    res = CliRunner().invoke(main, ["generate", str(MOTOR), "-o", str(tmp_path), "--misra"])
    assert res.exit_code == 0, res.output
    assert "0 mandatory, 0 required" in res.output
    readme = (tmp_path / "linear_motor" / "README.md").read_text()
    section = readme.split("## MISRA C:2012", 1)[1].split("\n## ", 1)[0]
    assert "0 mandatory, 0 required" in section
    assert "| 15.5 | advisory |" in section and "NONE" not in section


def test_docs_list_every_deviation():
    text = (ROOT / "docs" / "misra.md").read_text()
    for rule in misra.DEVIATIONS:
        assert f"Rule {rule}" in text
