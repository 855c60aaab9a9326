"""The tool never loses a file: regeneration, interrupts, concurrent runs, ``examples --copy``.

``write_folder`` owns only the files its manifest lists; everything else in
``OUT/<name>/`` survives a regeneration. Interrupts are simulated by killing a
forked child that runs ``write_folder`` before each of its file-system calls in
turn, and at random moments with SIGKILL; the next run must clean up after it.
"""

from __future__ import annotations

import hashlib
import os
import random
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from helpers import ROOT

from dcarc_gen.cli import main
from dcarc_gen.codegen import CodegenError, write_folder
from dcarc_gen.codegen import folder as folder_mod
from dcarc_gen.codegen.folder import MANIFEST

NAME = "plant"
OLD = {"dcarc_plant.c": b"int old;\n", "dcarc_plant.h": b"/* old */\n",
       "dcarc_plant__table.c": b"/* old table */\n", "spec.yaml": b"name: plant\n",
       "spec.sha256": b"0  spec.yaml\n"}
NEW = {"dcarc_plant.c": b"int new_version;\n", "dcarc_plant.h": b"/* new */\n",
       "README.md": b"# new\n", "spec.yaml": b"name: plant\n# v2\n",
       "spec.sha256": b"1  spec.yaml\n"}
USER = {"main.c": b"int main(void) { return 0; }\n", "build/main.o": b"\x7fELF-object",
        "build/deep/libx.a": b"!<arch>\n", "notes.txt": b"mine\n"}
# the file-system calls of write_folder (and of shutil.rmtree under it) a crash may precede
MUTATING = ("mkdir", "open", "write", "fsync", "link", "symlink", "rename", "replace",
            "unlink", "rmdir", "chmod", "utime")


def snapshot(folder: Path) -> dict[str, object]:
    """Every entry under ``folder``: file bytes, link targets, folders (None if missing)."""
    if not folder.is_dir():
        return {}
    out: dict[str, object] = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = Path(root, name)
            rel = str(p.relative_to(folder))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = "dir"
            else:
                out[rel] = p.read_bytes()
    return out


def expected(files: dict[str, bytes], user: bool) -> dict[str, object]:
    """The snapshot of a complete folder: ``files``, their manifest, the user's files."""
    want: dict[str, object] = dict(files)
    want[MANIFEST] = "".join(f"{hashlib.sha256(d).hexdigest()}  {n}\n"
                             for n, d in sorted(files.items()))
    if user:
        want.update(USER)
        want["build"] = want["build/deep"] = "dir"
        want["link-to-main"] = ("link", "main.c")
        want["dangling"] = ("link", "/nonexistent/target")
    return want


def normalised(snap: dict[str, object]) -> dict[str, object]:
    """The manifest without its comment line, so snapshots compare with :func:`expected`."""
    out = dict(snap)
    if isinstance(out.get(MANIFEST), bytes):
        out[MANIFEST] = "".join(line + "\n" for line in out[MANIFEST].decode().splitlines()
                                if not line.startswith("#"))
    return out


def add_user_files(folder: Path) -> None:
    for rel, data in USER.items():
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_bytes(data)
    os.symlink("main.c", folder / "link-to-main")
    os.symlink("/nonexistent/target", folder / "dangling")


def old_folder(out: Path) -> Path:
    target = out / NAME
    write_folder(OLD, target)
    add_user_files(target)
    return target


def test_regeneration_keeps_the_users_files(tmp_path):
    target = old_folder(tmp_path)
    inode = os.stat(target / "build" / "main.o").st_ino
    write_folder(NEW, target)
    assert normalised(snapshot(target)) == expected(NEW, user=True)
    assert not (target / "dcarc_plant__table.c").exists()  # no longer generated: removed
    assert os.stat(target / "build" / "main.o").st_ino == inode  # moved, not copied
    assert os.listdir(tmp_path) == [NAME]  # no temporary folder, no lock file left


def test_manifest_lists_exactly_the_generated_files(tmp_path):
    target = write_folder(NEW, tmp_path / NAME)
    lines = [ln for ln in (target / MANIFEST).read_text().splitlines() if ln[:1] != "#"]
    listed = dict(reversed(ln.split("  ")) for ln in lines)
    assert listed == {n: hashlib.sha256(d).hexdigest() for n, d in NEW.items()}
    assert "sha256sum -c" in (target / MANIFEST).read_text()
    first = (target / MANIFEST).read_bytes()
    write_folder(NEW, target)
    assert (target / MANIFEST).read_bytes() == first  # deterministic: no time stamps


def test_edited_generated_file_is_refused_unless_forced(tmp_path):
    target = old_folder(tmp_path)
    (target / "dcarc_plant.c").write_bytes(b"int old; /* my fix */\n")
    with pytest.raises(CodegenError) as err:
        write_folder(NEW, target)
    assert str(target / "dcarc_plant.c") in str(err.value) and "--force" in str(err.value)
    assert (target / "dcarc_plant.c").read_bytes() == b"int old; /* my fix */\n"
    write_folder(NEW, target, force=True)
    assert normalised(snapshot(target)) == expected(NEW, user=True)


def test_a_users_file_with_a_generated_name_is_refused_unless_forced(tmp_path):
    target = old_folder(tmp_path)
    (target / "README.md").write_bytes(b"my readme\n")  # NEW generates a README.md
    with pytest.raises(CodegenError, match="README.md"):
        write_folder(NEW, target)
    assert (target / "README.md").read_bytes() == b"my readme\n"
    (target / "README.md").unlink()
    (target / "README.md").mkdir()
    with pytest.raises(CodegenError, match="a folder where dcarc-gen writes a file"):
        write_folder(NEW, target, force=True)  # never dropped, not even with --force


def test_foreign_folder_is_refused_and_forced_keeps_its_files(tmp_path):
    target = tmp_path / NAME
    target.mkdir()
    (target / "notes.txt").write_text("mine")
    with pytest.raises(CodegenError, match="was not generated by dcarc-gen.*--force"):
        write_folder(NEW, target)
    assert os.listdir(target) == ["notes.txt"]
    write_folder(NEW, target, force=True)
    assert (target / "notes.txt").read_text() == "mine"
    assert (target / "dcarc_plant.c").read_bytes() == NEW["dcarc_plant.c"]


def test_folder_of_an_older_version_is_regenerated_keeping_other_files(tmp_path):
    """Before the manifest, folders carried only spec.sha256; they own the generated names."""
    target = tmp_path / NAME
    target.mkdir()
    for rel, data in OLD.items():
        (target / rel).write_bytes(data)
    (target / "main.c").write_bytes(USER["main.c"])
    write_folder(NEW, target)
    assert (target / "main.c").read_bytes() == USER["main.c"]
    assert (target / "dcarc_plant.c").read_bytes() == NEW["dcarc_plant.c"]
    assert (target / MANIFEST).is_file()


def test_never_writes_through_a_symbolic_link(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    write_folder(OLD, elsewhere)
    before = snapshot(elsewhere)
    out = tmp_path / "out"
    out.mkdir()
    os.symlink(elsewhere, out / NAME)
    with pytest.raises(CodegenError, match="symbolic link"):
        write_folder(NEW, out / NAME)
    assert snapshot(elsewhere) == before


def test_symlinks_inside_are_kept_as_links_not_followed(tmp_path):
    target = old_folder(tmp_path)
    outside = tmp_path / "outside.txt"
    outside.write_text("outside")
    os.symlink(outside, target / "to-outside")
    write_folder(NEW, target)
    assert os.readlink(target / "to-outside") == str(outside)
    assert outside.read_text() == "outside"


@pytest.mark.parametrize("umask, dirs, files", [(0o022, 0o755, 0o644), (0o027, 0o750, 0o640),
                                                (0o077, 0o700, 0o600)])
def test_folders_honour_the_umask(tmp_path, umask, dirs, files):
    old = os.umask(umask)
    try:
        target = write_folder(NEW, tmp_path / "out" / NAME)
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(target).st_mode) == dirs
    assert stat.S_IMODE(os.stat(target.parent).st_mode) == dirs
    assert stat.S_IMODE(os.stat(target / "dcarc_plant.c").st_mode) == files


def test_regeneration_keeps_the_folders_permissions(tmp_path):
    target = old_folder(tmp_path)
    os.chmod(target, 0o750)
    os.chmod(target / "build", 0o711)
    write_folder(NEW, target)
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o750
    assert stat.S_IMODE(os.stat(target / "build").st_mode) == 0o711


def test_an_error_leaves_the_old_folder_and_no_leftovers(tmp_path, monkeypatch):
    target = old_folder(tmp_path)
    before = snapshot(target)
    real = folder_mod._keep

    def broken(src, dst):
        if src.endswith("libx.a"):
            raise OSError(28, "No space left on device", dst)
        real(src, dst)

    monkeypatch.setattr(folder_mod, "_keep", broken)
    with pytest.raises(OSError, match="No space"):
        write_folder(NEW, target)
    assert snapshot(target) == before
    assert os.listdir(tmp_path) == [NAME]


# -- interrupts ---------------------------------------------------------------------------


CRASHED = 17


def _crash_before_call(k: int, exchange: bool, files: dict[str, bytes], target: Path) -> int:
    """Fork a child that runs write_folder and dies (os._exit, as SIGKILL) before its k-th
    file-system call; returns how many calls it made (all of them when k is larger)."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        code = 1
        try:
            os.close(r)
            count = [0]
            real = {name: getattr(os, name) for name in MUTATING}

            def counted(fn):
                def call(*args, **kwargs):
                    count[0] += 1
                    if count[0] == k:
                        os._exit(CRASHED)
                    return fn(*args, **kwargs)
                return call

            for name, fn in real.items():
                setattr(os, name, counted(fn))
            folder_mod._exchange = counted(folder_mod._exchange) if exchange else None
            write_folder(files, target)
            for name, fn in real.items():
                setattr(os, name, fn)
            os.write(w, str(count[0]).encode())
            code = 0
        finally:
            os._exit(code)
    os.close(w)
    with os.fdopen(r) as f:
        made = f.read()
    status = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
    assert status in (0, CRASHED), f"write_folder failed in the child (crash before call {k})"
    return int(made) if status == 0 else k


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
@pytest.mark.parametrize("exchange", [True, False], ids=["exchange", "two-renames"])
@pytest.mark.parametrize("first", [True, False], ids=["first-run", "regeneration"])
def test_a_crash_at_any_step_loses_nothing(tmp_path, exchange, first):
    """A crash before each file-system call in turn; then the next run tidies up.

    With the one-call exchange ``OUT/<name>`` is always the complete old or the
    complete new folder; with two renames it may be missing for one step, and
    the next run puts the old folder back before regenerating.
    """
    if exchange and folder_mod._exchange is None:
        pytest.skip("no renameat2/renamex_np here")
    old_want = {} if first else expected(OLD, user=True)
    new_want = expected(NEW, user=not first)
    crashes = 0
    k = 1
    while True:
        out = tmp_path / f"k{k}"
        target = out / NAME
        out.mkdir()
        if not first:
            old_folder(out)
        made = _crash_before_call(k, exchange, NEW, target)
        if made < k:  # ran to the end without reaching call k
            assert normalised(snapshot(target)) == new_want
            break
        crashes += 1
        state = normalised(snapshot(target))
        if exchange or state:
            assert state in (old_want, new_want), f"crash before call {k}: {sorted(state)}"
        write_folder(NEW, target)  # the next run
        assert normalised(snapshot(target)) == new_want, f"after a crash before call {k}"
        assert os.listdir(out) == [NAME], f"leftovers after a crash before call {k}"
        k += 1
    assert crashes >= 25  # every step of a real run was interrupted once


@pytest.mark.parametrize("exchange", [True, False], ids=["exchange", "two-renames"])
def test_ctrl_c_at_any_step_cleans_up_at_once(tmp_path, monkeypatch, exchange):
    """KeyboardInterrupt before each file-system call in turn (the run's own clean-up
    runs, and may itself be cut short); the folder stays whole, the next run tidies up."""
    if exchange and folder_mod._exchange is None:
        pytest.skip("no renameat2/renamex_np here")
    real = {name: getattr(os, name) for name in MUTATING}
    count = [0, 0]  # calls made, call to interrupt

    def counted(fn):
        def call(*args, **kwargs):
            count[0] += 1
            if count[0] == count[1]:
                raise KeyboardInterrupt
            return fn(*args, **kwargs)
        return call

    k = 1
    while True:
        out = tmp_path / f"k{k}"
        out.mkdir()
        target = old_folder(out)
        count[:] = [0, k]
        for name, fn in real.items():
            monkeypatch.setattr(os, name, counted(fn))
        monkeypatch.setattr(folder_mod, "_exchange",
                            counted(real_exchange) if exchange else None)
        try:
            write_folder(NEW, target)
            interrupted = False
        except KeyboardInterrupt:
            interrupted = True
        finally:
            monkeypatch.undo()
        state = normalised(snapshot(target))
        assert state in (expected(OLD, user=True), expected(NEW, user=True)), f"call {k}"
        if not interrupted:
            break
        write_folder(NEW, target)
        assert normalised(snapshot(target)) == expected(NEW, user=True), f"call {k}"
        assert os.listdir(out) == [NAME], f"leftovers after an interrupt before call {k}"
        k += 1
    assert k > 40


real_exchange = folder_mod._exchange


@pytest.mark.slow   # the kill before every file-system call (fast, above) covers each step
@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_sigkill_at_random_moments(tmp_path):
    """SIGKILL of a child running write_folder, 120 times at random moments of the run."""
    out = tmp_path / "out"
    out.mkdir()
    target = old_folder(out)

    def run(files: dict[str, bytes]) -> int:
        pid = os.fork()
        if pid == 0:
            try:
                write_folder(files, target)
            finally:
                os._exit(0)
        return pid

    t0 = time.perf_counter()
    os.waitpid(run(NEW), 0)
    duration = time.perf_counter() - t0  # from the fork to the end of the child
    rng = random.Random(14)
    versions = [OLD, NEW]
    seen = set()
    for i in range(120):
        files = versions[i % 2]
        pid = run(files)
        time.sleep(rng.uniform(0, 1.5 * duration))
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        state = normalised(snapshot(target))
        assert state in (expected(OLD, user=True), expected(NEW, user=True)), f"kill {i}"
        seen.add(state == expected(files, user=True))
    write_folder(NEW, target)
    assert normalised(snapshot(target)) == expected(NEW, user=True)
    assert os.listdir(out) == [NAME]
    assert seen == {True, False}  # some kills came before the swap, some after


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_concurrent_runs_are_serialised(tmp_path):
    target = old_folder(tmp_path)
    pids = []
    for j in range(3):
        pid = os.fork()
        if pid == 0:
            code = 1
            try:
                for i in range(15):
                    write_folder([OLD, NEW][(i + j) % 2], target)
                code = 0
            finally:
                os._exit(code)
        pids.append(pid)
    codes = [os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) for pid in pids]
    assert codes == [0, 0, 0]
    assert normalised(snapshot(target)) in (expected(OLD, user=True), expected(NEW, user=True))
    assert os.listdir(tmp_path) == [NAME]


def test_a_held_lock_fails_with_a_clear_message(tmp_path, monkeypatch):
    import fcntl

    target = old_folder(tmp_path)
    monkeypatch.setattr(folder_mod, "LOCK_TIMEOUT", 0.1)
    lock = tmp_path / f".{NAME}.lock"
    with open(lock, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        with pytest.raises(CodegenError) as err:
            write_folder(NEW, target)
    assert str(lock) in str(err.value) and "another dcarc-gen run" in str(err.value)
    assert normalised(snapshot(target)) == expected(OLD, user=True)


# -- the command line ---------------------------------------------------------------------

SPEC = ROOT / "examples" / "first_order.yaml"


def _manifest_ok(folder: Path) -> None:
    """The folder is complete: each listed file is there with its recorded hash."""
    lines = [ln for ln in (folder / MANIFEST).read_text().splitlines() if ln[:1] != "#"]
    assert len(lines) >= 8
    for line in lines:
        digest, name = line.split("  ")
        assert hashlib.sha256((folder / name).read_bytes()).hexdigest() == digest, name


def test_generate_keeps_main_c_and_build(tmp_path):
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["generate", str(SPEC), "-o", str(out)])
    assert res.exit_code == 0, res.output
    folder = out / "first_order"
    (folder / "main.c").write_text("int main(void) { return 0; }\n")
    (folder / "build" / "CMakeFiles").mkdir(parents=True)
    (folder / "build" / "CMakeFiles" / "x.o").write_bytes(b"object")
    table = folder / "dcarc_first_order__table.c"
    res = CliRunner().invoke(main, ["generate", str(SPEC), "-o", str(out), "--table", "0.01"])
    assert res.exit_code == 0, res.output
    assert table.is_file()
    res = CliRunner().invoke(main, ["generate", str(SPEC), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert not table.exists()
    assert (folder / "main.c").read_text() == "int main(void) { return 0; }\n"
    assert (folder / "build" / "CMakeFiles" / "x.o").read_bytes() == b"object"
    _manifest_ok(folder)
    # an edited generated file: exit 2, one line naming it; --force overwrites it
    kernel = folder / "dcarc_first_order__kernel.h"
    kernel.write_text("/* mine */\n")
    res = CliRunner().invoke(main, ["generate", str(SPEC), "-o", str(out)])
    assert res.exit_code == 2
    assert str(kernel) in res.output and "--force" in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert kernel.read_text() == "/* mine */\n"
    res = CliRunner().invoke(main, ["generate", str(SPEC), "-o", str(out), "--force"])
    assert res.exit_code == 0, res.output
    _manifest_ok(folder)
    assert (folder / "main.c").is_file()
    assert sorted(os.listdir(out)) == ["first_order"]


def test_generate_fails_with_exit_2_while_another_run_holds_the_folder(tmp_path, monkeypatch):
    import fcntl

    out = tmp_path / "out"
    out.mkdir()
    monkeypatch.setattr(folder_mod, "LOCK_TIMEOUT", 0.1)
    with open(out / ".first_order.lock", "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        res = CliRunner().invoke(main, ["generate", str(SPEC), "-o", str(out)])
    assert res.exit_code == 2, res.output
    assert "another dcarc-gen run is writing" in res.output and "internal" not in res.output


def test_two_concurrent_generate_commands(tmp_path):
    """Two processes to one folder (started while a third holds its lock): both succeed."""
    import fcntl

    out = tmp_path / "out"
    out.mkdir()
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "dcarc_gen", "generate", str(SPEC), "-o", str(out)]
    with open(out / ".first_order.lock", "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
                 for _ in range(2)]
        time.sleep(2.0)  # both have designed and wait for the lock
    results = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], results
    _manifest_ok(out / "first_order")
    assert os.listdir(out) == ["first_order"]


def test_examples_copy_refuses_to_overwrite(tmp_path):
    dest = tmp_path / "specs"
    res = CliRunner().invoke(main, ["examples", "--copy", str(dest)])
    assert res.exit_code == 0, res.output
    mine = dest / "linear_motor.yaml"
    mine.write_text("# my edits\n")
    res = CliRunner().invoke(main, ["examples", "--copy", str(dest)])
    assert res.exit_code == 2
    assert "--force" in res.output and str(dest) in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert mine.read_text() == "# my edits\n"
    res = CliRunner().invoke(main, ["examples", "--copy", str(dest), "--force"])
    assert res.exit_code == 0, res.output
    assert mine.read_bytes() == (ROOT / "examples" / "linear_motor.yaml").read_bytes()
    assert not [p for p in os.listdir(dest) if p.startswith(".")]  # no temporary files


@pytest.mark.parametrize("force", [False, True])
@pytest.mark.parametrize("dangling", [False, True])
def test_examples_copy_never_follows_a_symlink(tmp_path, force, dangling):
    dest = tmp_path / "specs"
    dest.mkdir()
    victim = tmp_path / "outside" / "victim.txt"
    victim.parent.mkdir()
    if not dangling:
        victim.write_text("precious")
    os.symlink(victim, dest / "first_order.yaml")
    res = CliRunner().invoke(main, ["examples", "--copy", str(dest)] + (["--force"] * force))
    assert res.exit_code == 2
    assert str(dest / "first_order.yaml") in res.output and "symbolic link" in res.output
    if dangling:
        assert not victim.exists()
    else:
        assert victim.read_text() == "precious"
    assert os.listdir(dest) == ["first_order.yaml"]  # nothing written before the refusal
