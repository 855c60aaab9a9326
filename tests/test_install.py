"""The main job works from any folder after a plain, non-editable ``pip install .``."""

import json
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("install")
    src = base / "src"
    # build from a copy so that nothing in the checkout (e.g. a stale build/) helps
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".git", "__pycache__", "build",
                                                             "dist", "*.egg-info", ".pytest*"))
    env_dir = base / "venv"
    venv.create(env_dir, with_pip=True, system_site_packages=True)
    py = env_dir / "bin" / "python"
    cmd = [str(py), "-m", "pip", "install", "--no-deps", "--quiet", str(src)]
    try:
        import hatchling  # noqa: F401
        cmd.insert(5, "--no-build-isolation")
    except ImportError:
        pass
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    shutil.rmtree(src)  # the install must not depend on the source folder
    return env_dir


def _run(env_dir, *args, cwd):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run([str(env_dir / "bin" / "dcarc-gen"), *args], capture_output=True,
                          text=True, cwd=cwd, env=env)


@pytest.mark.slow
def test_check_every_bundled_example_from_elsewhere(installed, tmp_path):
    names = [p.stem for p in (ROOT / "examples").glob("*.yaml")]
    out = _run(installed, "examples", cwd=tmp_path)
    assert out.returncode == 0
    for name in names:
        assert name in out.stdout
        res = _run(installed, "check", name, cwd=tmp_path)
        assert res.returncode == 0, res.stderr
        assert "Guarantee: " in res.stdout
        res = _run(installed, "check", "--json", name, cwd=tmp_path)
        assert res.returncode == 0, res.stderr
        assert json.loads(res.stdout)["name"] == name


@pytest.mark.slow
def test_installed_package_is_not_the_checkout(installed, tmp_path):
    py = installed / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    res = subprocess.run([str(py), "-c", "import dcarc_gen, dcarc_gen.resources as r; "
                          "print(dcarc_gen.__file__); print(r.resource_dir('examples'))"],
                         capture_output=True, text=True, cwd=tmp_path, env=env)
    assert res.returncode == 0, res.stderr
    pkg_file, examples = res.stdout.split()
    assert str(ROOT) not in pkg_file
    assert Path(examples).parent == Path(pkg_file).parent
    res = _run(installed, "check", str(ROOT / "examples" / "linear_motor.yaml"), cwd=tmp_path)
    assert res.returncode == 0


def test_wheel_built_from_the_sdist_ships_templates_and_examples(tmp_path):
    """A release is built sdist → wheel: the wheel must still hold every template and example."""
    import tarfile
    import zipfile

    pytest.importorskip("hatchling")
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".git", "__pycache__", "build",
                                                             "dist", "*.egg-info", ".pytest*"))
    run = lambda *a, cwd: subprocess.run(
        [sys.executable, "-m", "hatchling", "build", *a], cwd=cwd, capture_output=True,
        text=True)
    res = run("-t", "sdist", "-d", str(tmp_path / "sdist"), cwd=src)
    assert res.returncode == 0, res.stderr
    (sdist,) = (tmp_path / "sdist").glob("*.tar.gz")
    with tarfile.open(sdist) as tf:
        tf.extractall(tmp_path / "unpacked", filter="data")
    (unpacked,) = (tmp_path / "unpacked").iterdir()
    res = run("-t", "wheel", "-d", str(tmp_path / "wheel"), cwd=unpacked)
    assert res.returncode == 0, res.stderr
    (wheel,) = (tmp_path / "wheel").glob("*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    templates = sorted(p.name for p in (ROOT / "templates").glob("*.j2"))
    examples = sorted(p.name for p in (ROOT / "examples").glob("*.yaml"))
    assert templates and examples
    for t in templates:
        assert f"dcarc_gen/templates/{t}" in names, t
    for e in examples:
        assert f"dcarc_gen/examples/{e}" in names, e


def test_readme_first_command_runs_the_demo_from_elsewhere(installed, tmp_path):
    """The README's first command after a plain install: `dcarc-gen demo` generates,
    compiles, simulates and reports from any folder."""
    readme = (ROOT / "README.md").read_text()
    assert "pip install . && dcarc-gen demo" in readme
    res = _run(installed, "demo", cwd=tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr
    assert (tmp_path / "dcarc-demo" / "report" / "report.md").is_file()
    assert (tmp_path / "dcarc-demo" / "linear_motor" / "dcarc_linear_motor.c").is_file()
