"""The main job works from any folder after a plain, non-editable ``pip install .``."""

import json
import os
import shutil
import site
import subprocess
import sys
import tarfile
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


IGNORE = shutil.ignore_patterns(".git", "__pycache__", "build", "dist", "*.egg-info", ".pytest*")


def _release(src: Path, out: Path) -> tuple[Path, Path]:
    """(sdist, wheel) as a release is built: the sdist first, then the wheel from the sdist.

    ``python -m build`` does exactly that when the ``build`` package is there (a test
    extra); without it the same two steps with hatchling directly. Both use the
    interpreter running the tests (no build isolation: no network needed).
    """
    try:
        import build  # noqa: F401

        cmd = [sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out), str(src)]
        res = subprocess.run(cmd, capture_output=True, text=True)
        assert res.returncode == 0, res.stdout + res.stderr
    except ImportError:
        pytest.importorskip("hatchling")
        hatch = lambda *a, cwd: subprocess.run([sys.executable, "-m", "hatchling", "build", *a],
                                               cwd=cwd, capture_output=True, text=True)
        res = hatch("-t", "sdist", "-d", str(out), cwd=src)
        assert res.returncode == 0, res.stderr
        (sdist,) = out.glob("*.tar.gz")
        with tarfile.open(sdist) as tf:
            tf.extractall(out / "unpacked", filter="data")
        (unpacked,) = (out / "unpacked").iterdir()
        res = hatch("-t", "wheel", "-d", str(out), cwd=unpacked)
        assert res.returncode == 0, res.stderr
    (sdist,) = out.glob("*.tar.gz")
    (wheel,) = out.glob("*.whl")
    return sdist, wheel


def _nested_venv(env_dir: Path, with_pip: bool = True) -> Path:
    """A venv that sees the packages of the interpreter running the tests.

    ``system_site_packages=True`` alone shows the *base* interpreter's packages: run
    from a virtual environment (the normal way to install a Python tool), the nested
    venv would not see the outer venv's casadi, numpy, ... A ``.pth`` file adds the
    running interpreter's site-packages after the nested venv's own (plain path entries:
    the ``.pth`` files inside them, such as an editable install of the checkout, are not
    run, so the nested venv imports what was installed into it).
    """
    venv.create(env_dir, with_pip=with_pip, system_site_packages=True)
    py = env_dir / "bin" / "python"
    res = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                         capture_output=True, text=True, check=True)
    outer = [p for p in site.getsitepackages() if Path(p).is_dir()]
    Path(res.stdout.strip(), "_dcarc_outer_site.pth").write_text("\n".join(outer) + "\n")
    return py


@pytest.fixture(scope="module")
def release(tmp_path_factory):
    """The sdist and the wheel built from it, from a copy of the checkout."""
    base = tmp_path_factory.mktemp("release")
    src = base / "src"
    # build from a copy so that nothing in the checkout (e.g. a stale build/) helps
    shutil.copytree(ROOT, src, ignore=IGNORE)
    sdist, wheel = _release(src, base / "dist")
    shutil.rmtree(src)  # the install must not depend on the source folder
    return sdist, wheel


@pytest.fixture(scope="module")
def installed(release, tmp_path_factory):
    """A venv with the wheel built from the sdist installed (dependencies: the running
    interpreter's)."""
    env_dir = tmp_path_factory.mktemp("install") / "venv"
    py = _nested_venv(env_dir)
    # --ignore-installed: a dcarc-gen installed in the outer environment (which the
    # nested venv sees) must not count as already there
    cmd = [str(py), "-m", "pip", "install", "--no-deps", "--no-index", "--ignore-installed",
           "--quiet", str(release[1])]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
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


def test_wheel_built_from_the_sdist_ships_templates_and_examples(release):
    """A release is built sdist → wheel: the sdist holds everything the wheel needs, and
    the wheel still holds every template and example."""
    sdist, wheel = release
    with tarfile.open(sdist) as tf:
        in_sdist = {n.split("/", 1)[1] for n in tf.getnames() if "/" in n}
    shipped = [p.relative_to(ROOT).as_posix() for p in
               [*(ROOT / "dcarc_gen").rglob("*.py"), *(ROOT / "templates").glob("*.j2"),
                *(ROOT / "examples").glob("*.yaml")]]
    for name in [*shipped, "pyproject.toml", "README.md"]:
        assert name in in_sdist, name
    names = set(zipfile.ZipFile(wheel).namelist())
    templates = sorted(p.name for p in (ROOT / "templates").glob("*.j2"))
    examples = sorted(p.name for p in (ROOT / "examples").glob("*.yaml"))
    assert templates and examples
    for t in templates:
        assert f"dcarc_gen/templates/{t}" in names, t
    for e in examples:
        assert f"dcarc_gen/examples/{e}" in names, e
    for p in (ROOT / "dcarc_gen").rglob("*.py"):
        assert p.relative_to(ROOT).as_posix() in names, p


def test_nested_venv_sees_the_running_interpreter(tmp_path):
    """The install tests' venv imports what the interpreter running the tests has (also
    when that is itself a venv), so the README's test command passes inside a venv."""
    py = _nested_venv(tmp_path / "venv", with_pip=False)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    res = subprocess.run([str(py), "-c", "import casadi, numpy, click, jinja2; "
                          "print(casadi.__file__)"], capture_output=True, text=True, env=env,
                         cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    import casadi

    assert Path(res.stdout.strip()) == Path(casadi.__file__)


@pytest.mark.slow  # test_cli runs the demo in the fast subset
def test_readme_first_command_runs_the_demo_from_elsewhere(installed, tmp_path):
    """The README's first command after a plain install: `dcarc-gen demo` generates,
    compiles, simulates and reports from any folder."""
    readme = (ROOT / "README.md").read_text()
    assert "pip install . && dcarc-gen demo" in readme
    res = _run(installed, "demo", cwd=tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr
    assert (tmp_path / "dcarc-demo" / "report" / "report.md").is_file()
    assert (tmp_path / "dcarc-demo" / "linear_motor" / "dcarc_linear_motor.c").is_file()
