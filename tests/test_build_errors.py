"""A missing compiler or binutils is the user's environment, not an internal error:
a DcarcError naming the program and how to install it (CLI exit status 2)."""

from __future__ import annotations

import pytest
from click.testing import CliRunner
from helpers import ROOT, design_for, generate_into, import_wrapper

from dcarc_gen.cli import main
from dcarc_gen.codegen import CConfig, build, render
from dcarc_gen.codegen.render import measure_footprint
from dcarc_gen.errors import DcarcError

MISSING = "no-such-cc-for-dcarc"


def test_missing_compiler_is_a_user_environment_error(tmp_path):
    with pytest.raises(build.ToolNotFoundError) as err:
        build.compile_shared(tmp_path, tmp_path / "x.so", cc=MISSING)
    assert isinstance(err.value, DcarcError)
    text = str(err.value)
    assert f"'{MISSING}'" in text and "apt-get install gcc" in text and "$CC" in text


def test_cli_reports_a_missing_compiler_without_internal_error(tmp_path):
    res = CliRunner().invoke(main, ["simulate", "first_order"],
                             env={"CC": MISSING, "DCARC_GEN_CACHE": str(tmp_path)})
    assert res.exit_code == 2, res.output
    assert f"error: building the generated C needs the C compiler '{MISSING}'" in res.output
    assert "internal error" not in res.output and "please report" not in res.output


def test_footprint_without_the_arm_toolchain(tmp_path, monkeypatch):
    d = design_for(str(ROOT / "examples" / "first_order.yaml"))
    files = render(d, b"spec", CConfig())
    monkeypatch.setenv("PATH", str(tmp_path))  # nothing to be found
    with pytest.raises(build.ToolNotFoundError) as err:
        measure_footprint(files, d.name)
    assert "'arm-none-eabi-gcc'" in str(err.value)
    assert "gcc-arm-none-eabi" in str(err.value)


def test_generated_driver_names_a_missing_compiler(tmp_path):
    _, folder = generate_into(ROOT / "examples" / "first_order.yaml", tmp_path)
    mod = import_wrapper(folder)
    with pytest.raises(RuntimeError, match=f"C compiler '{MISSING}' not found"):
        mod.build(out_dir=tmp_path / "lib", cc=MISSING)
