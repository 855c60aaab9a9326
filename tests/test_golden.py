"""generated/ holds the committed output of `generate` for every example.

The test regenerates each example in memory and requires byte-identical files
(no timestamps, no absolute paths, stable ordering). After an intended change:

    python -m pytest tests/test_golden.py --update-golden
"""

import difflib
import hashlib
import os
import subprocess
import sys

import pytest
from helpers import ROOT, design_for

from dcarc_gen.codegen import CConfig, render, write_folder
from dcarc_gen.codegen.folder import MANIFEST

GOLDEN = ROOT / "generated"
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
IGNORED_SUFFIXES = (".so", ".so.build", ".o", ".a", ".pyc")  # what the drivers and make build


def _rendered(spec):
    return render(design_for(str(spec)), spec.read_bytes(), CConfig())


@pytest.mark.parametrize("spec", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_generated_folder_is_up_to_date(spec, request):
    files = _rendered(spec)
    folder = GOLDEN / spec.stem
    if request.config.getoption("--update-golden"):
        write_folder(files, folder, force=True)  # golden files may come from a merge
        return
    assert folder.is_dir(), f"{folder} missing: run pytest {__file__} --update-golden"
    on_disk = {p.name for p in folder.iterdir()
               if p.is_file() and not p.name.endswith(IGNORED_SUFFIXES)}
    assert on_disk == set(files) | {MANIFEST}, \
        f"file sets differ: {sorted(on_disk ^ (set(files) | {MANIFEST}))}"
    listed = {}  # the manifest: 'sha256  name' for exactly the rendered files
    for line in (folder / MANIFEST).read_text().splitlines():
        if not line.startswith("#"):
            digest, name = line.split("  ")
            listed[name] = digest
    assert listed == {name: hashlib.sha256(data).hexdigest() for name, data in files.items()}
    problems = []
    for name, data in files.items():
        old = (folder / name).read_bytes()
        if old != data:
            diff = difflib.unified_diff(old.decode(errors="replace").splitlines(),
                                        data.decode(errors="replace").splitlines(),
                                        f"generated/{spec.stem}/{name}", "regenerated",
                                        lineterm="", n=2)
            problems.append("\n".join(list(diff)[:60]))
    assert not problems, ("generated/ is stale (rerun with --update-golden):\n"
                          + "\n".join(problems))


def test_no_absolute_paths_or_timestamps():
    for spec in EXAMPLES:
        for name, data in _rendered(spec).items():
            text = data.decode()
            assert str(ROOT) not in text, name
            assert "/tmp/" not in text and "/root/" not in text, name


def test_output_independent_of_hash_seed(tmp_path):
    """Two processes with different PYTHONHASHSEED write byte-identical folders."""
    outs = []
    for seed in ("0", "12345"):
        out = tmp_path / seed
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run([sys.executable, "-m", "dcarc_gen", "generate",
                        str(ROOT / "examples" / "third_order_integral.yaml"), "-o", str(out),
                        "--table", "0.01"], check=True, env=env, capture_output=True)
        folder = out / "third_order_integral"
        outs.append({p.name: p.read_bytes() for p in sorted(folder.iterdir())})
    assert outs[0] == outs[1]
