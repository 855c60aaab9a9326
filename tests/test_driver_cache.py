"""The generated Python driver builds once per content and loads only verified libraries.

The compiler is a wrapper script that counts its runs. A read-only folder sends
the build to the private cache ``$XDG_CACHE_HOME/dcarc-gen``; a cache folder
planted by someone else, writable by others or a link, is refused, and a
library whose recorded hash does not match is rebuilt, never loaded (the planted
library would create a marker file as soon as it were loaded).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import subprocess

import numpy as np
import pytest
from helpers import ROOT, generate_into, import_wrapper

SPEC = ROOT / "examples" / "first_order.yaml"
EVIL_C = """#include <stdio.h>
__attribute__((constructor)) static void planted(void) {
    FILE *f = fopen("%s", "w");
    if (f) { fputs("loaded", f); fclose(f); }
}
"""
OTHER_UID = 65534  # nobody


@pytest.fixture
def setup(tmp_path, monkeypatch):
    """A generated folder, a counting $CC, a fresh $XDG_CACHE_HOME and $TMPDIR."""
    if shutil.which("cc") is None:
        pytest.skip("no C compiler")
    _, folder = generate_into(SPEC, tmp_path / "out")
    count = tmp_path / "cc-runs"
    cc = tmp_path / "counting-cc"
    cc.write_text(f'#!/bin/sh\necho run >> "{count}"\nexec cc "$@"\n')
    cc.chmod(0o755)
    monkeypatch.setenv("CC", str(cc))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()

    def runs() -> int:
        return len(count.read_text().splitlines()) if count.exists() else 0

    return folder, runs, tmp_path


def _works(mod) -> None:
    c = mod.Controller()
    c.init(np.zeros(c.NX), c.reference(0.0))
    assert np.isfinite(c.step(0.0, np.zeros(c.NX), c.reference(0.0)))


def _read_only(mod, monkeypatch) -> None:
    """The driver's folder as not writable (also for root, whom chmod does not stop)."""
    os.chmod(mod._HERE, 0o555)
    monkeypatch.setattr(mod, "_writable", lambda folder: False)


def _plant(tmp_path, lib):
    """A library at ``lib`` that leaves a marker file when it is loaded; the marker."""
    marker = tmp_path / "planted-library-was-loaded"
    src = tmp_path / "evil.c"
    src.write_text(EVIL_C % marker)
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(lib), str(src)], check=True)
    return marker


def _stamp(lib, key, digest):
    """The build record beside ``lib``, as the driver writes it."""
    (lib.parent / (lib.name + ".build")).write_text(f"key {key}\nsha256 {digest}\n")


def test_two_controllers_compile_once(setup):
    folder, runs, _ = setup
    mod = import_wrapper(folder)
    _works(mod)
    _works(mod)
    assert runs() == 1
    _works(import_wrapper(folder))  # another process/module instance reuses it too
    assert runs() == 1
    assert (folder / "libdcarc_first_order.so").is_file()
    with open(folder / "dcarc_first_order.c", "a") as f:
        f.write("/* changed */\n")
    _works(import_wrapper(folder))  # new sources: built again
    assert runs() == 2


def test_a_library_that_does_not_match_its_hash_is_rebuilt_not_loaded(setup):
    folder, runs, tmp_path = setup
    mod = import_wrapper(folder)
    _works(mod)
    lib = folder / "libdcarc_first_order.so"
    stamp = (folder / "libdcarc_first_order.so.build").read_text()
    marker = _plant(tmp_path, lib)  # replaced after the build; the stamp is the old one
    (folder / "libdcarc_first_order.so.build").write_text(stamp)
    _works(import_wrapper(folder))
    assert not marker.exists()
    assert runs() == 2


def test_read_only_folder_builds_once_into_the_private_cache(setup, monkeypatch):
    folder, runs, tmp_path = setup
    mod = import_wrapper(folder)
    _read_only(mod, monkeypatch)
    try:
        _works(mod)
        _works(mod)
    finally:
        os.chmod(folder, 0o755)
    assert runs() == 1
    cache = tmp_path / "xdg" / "dcarc-gen"
    st = os.lstat(cache)
    assert stat.S_IMODE(st.st_mode) == 0o700 and st.st_uid == os.getuid()
    libs = [p for p in os.listdir(cache) if p.endswith(".so")]
    assert len(libs) == 1 and libs[0].startswith("libdcarc_first_order-")
    assert not (folder / "libdcarc_first_order.so").exists()
    assert os.listdir(tmp_path / "tmp") == []  # nothing in the shared temporary folder


def test_default_cache_is_under_home(setup, monkeypatch):
    folder, runs, tmp_path = setup
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    mod = import_wrapper(folder)
    _read_only(mod, monkeypatch)
    try:
        _works(mod)
    finally:
        os.chmod(folder, 0o755)
    cache = tmp_path / "home" / ".cache" / "dcarc-gen"
    assert stat.S_IMODE(os.lstat(cache).st_mode) == 0o700
    assert any(p.endswith(".so") for p in os.listdir(cache))


def _attack(setup, monkeypatch, prepare):
    """Pre-create the cache folder with a planted library under the name the driver uses."""
    folder, runs, tmp_path = setup
    mod = import_wrapper(folder)
    _read_only(mod, monkeypatch)
    cache = tmp_path / "xdg" / "dcarc-gen"
    planted = tmp_path / "attacker"
    planted.mkdir(parents=True)
    key = mod._build_key(os.environ["CC"], mod._CFLAGS)
    lib = planted / f"libdcarc_first_order-{key[:16]}.so"
    marker = _plant(tmp_path, lib)
    _stamp(lib, key, hashlib.sha256(lib.read_bytes()).hexdigest())  # a matching record
    cache.parent.mkdir(parents=True, exist_ok=True)
    prepare(planted, cache)
    try:
        with pytest.raises(RuntimeError) as err:
            mod.Controller()
    finally:
        os.chmod(folder, 0o755)
    assert str(cache) in str(err.value)
    assert not marker.exists(), "the planted library was loaded"
    assert runs() == 0
    return str(err.value)


def test_cache_folder_of_another_user_is_refused(setup, monkeypatch):
    def prepare(planted, cache):
        planted.rename(cache)
        if os.getuid() == 0:
            os.chown(cache, OTHER_UID, OTHER_UID)
        else:  # not root: the driver sees a uid that is not the folder's
            monkeypatch.setattr(os, "getuid", lambda: os.stat(cache).st_uid + 1)
        os.chmod(cache, 0o700)

    assert "not to you" in _attack(setup, monkeypatch, prepare)


def test_cache_folder_writable_by_others_is_refused(setup, monkeypatch):
    def prepare(planted, cache):
        planted.rename(cache)
        os.chmod(cache, 0o777)

    assert "writable by others" in _attack(setup, monkeypatch, prepare)


def test_cache_folder_that_is_a_link_is_refused(setup, monkeypatch):
    def prepare(planted, cache):
        os.chmod(planted, 0o700)
        os.symlink(planted, cache)

    assert "not a folder" in _attack(setup, monkeypatch, prepare)


def test_planted_library_in_your_cache_without_its_hash_is_not_loaded(setup, monkeypatch):
    folder, runs, tmp_path = setup
    mod = import_wrapper(folder)
    _read_only(mod, monkeypatch)
    cache = tmp_path / "xdg" / "dcarc-gen"
    cache.mkdir(parents=True, mode=0o700)
    key = mod._build_key(os.environ["CC"], mod._CFLAGS)
    lib = cache / f"libdcarc_first_order-{key[:16]}.so"
    marker = _plant(tmp_path, lib)
    _stamp(lib, key, "0" * 64)  # a record whose hash is not the library's
    try:
        _works(mod)
    finally:
        os.chmod(folder, 0o755)
    assert not marker.exists()
    assert runs() == 1


def test_your_cache_readable_by_others_is_made_private(setup, monkeypatch):
    folder, runs, tmp_path = setup
    cache = tmp_path / "xdg" / "dcarc-gen"
    cache.mkdir(parents=True)
    os.chmod(cache, 0o755)  # as a plain mkdir under umask 022 leaves it
    mod = import_wrapper(folder)
    _read_only(mod, monkeypatch)
    try:
        _works(mod)
    finally:
        os.chmod(folder, 0o755)
    assert stat.S_IMODE(os.lstat(cache).st_mode) == 0o700
    assert runs() == 1


def test_no_verified_build_without_build_if_needed(setup):
    folder, runs, _ = setup
    mod = import_wrapper(folder)
    with pytest.raises(RuntimeError, match="no verified build"):
        mod.Controller(build_if_needed=False)
    mod.build()
    mod.Controller(build_if_needed=False)
    assert runs() == 1
