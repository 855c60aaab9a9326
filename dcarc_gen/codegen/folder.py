"""Writing a generated folder: a manifest of what dcarc-gen owns, and a crash-safe swap.

``generate`` owns only the files it wrote. It lists them, with their SHA-256, in
``dcarc-manifest.sha256`` inside the folder (``sha256sum -c`` format, sorted, no
timestamps); on regeneration it replaces those and keeps every other file
(``main.c``, ``build/``, objects, libraries). A generated file edited by hand, a
file of the user's with a generated file's name, or a folder dcarc-gen did not
write is refused, naming the paths, unless ``force`` is given.

The scheme (chosen over replacing files one by one in place, which after an
interrupt leaves a folder mixing old and new generated files):

1. An exclusive lock on ``OUT/.<name>.lock`` (``fcntl.flock``) serialises runs to
   one folder; a run waits up to :data:`LOCK_TIMEOUT` seconds for another, then
   fails. Under the lock, leftovers of an interrupted run (``OUT/.<name>.new-*``,
   ``OUT/.<name>.old-*``) are removed, after putting an old folder that an
   interrupted two-rename swap left aside back in place.
2. The new folder is built complete in ``OUT/.<name>.new-*``: the generated files
   (flushed to disk), the manifest, and every file of the old folder dcarc-gen did
   not write, as hard links (a large ``build/`` costs no copy; symbolic links stay
   links and are never followed; a copy where hard links are impossible).
3. The two folders are exchanged in one system call (``renameat2(RENAME_EXCHANGE)``
   on Linux, ``renamex_np(RENAME_SWAP)`` on macOS), so at every instant
   ``OUT/<name>`` is the complete old or the complete new folder. Where the file
   system cannot exchange, two renames park the old folder in ``OUT/.<name>.old-*``
   for an instant; an interrupt there is undone by the next run (step 1).
4. Files the user added or replaced in the old folder while step 2 ran are moved
   over; the old folder is removed.

New folders get the permissions ``mkdir`` gives under the umask; a regenerated
folder keeps the permissions of the folder it replaces when that had a manifest.
"""

from __future__ import annotations

import ctypes
import errno
import hashlib
import os
import secrets
import shutil
import stat
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from dcarc_gen.errors import DcarcError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: runs to one folder are not serialised
    fcntl = None  # type: ignore[assignment]

MANIFEST = "dcarc-manifest.sha256"
LEGACY_MARKER = "spec.sha256"  # what folders of dcarc-gen before the manifest carry
LOCK_TIMEOUT = 60.0  # seconds a run waits for another run writing the same folder
LOCK_POLL = 0.02
MAX_NAMED = 3  # paths named in one error message
_NO_EXCHANGE = {errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV}
_NO_LINK = {errno.EPERM, errno.EACCES, errno.EXDEV, errno.EMLINK, errno.ENOTSUP,
            errno.EOPNOTSUPP, errno.ENOSYS}


class CodegenError(DcarcError):
    """A code-generation request that cannot be honoured (message says why)."""


def manifest_bytes(files: Mapping[str, bytes]) -> bytes:
    """The manifest of ``files``: a comment line, then ``sha256  name`` sorted by name."""
    lines = [f"# the files dcarc-gen wrote here (check: sha256sum -c {MANIFEST}); "
             "regenerating replaces these and keeps all others; do not edit"]
    lines += [f"{hashlib.sha256(files[rel]).hexdigest()}  {rel}" for rel in sorted(files)]
    return ("\n".join(lines) + "\n").encode()


def read_manifest(folder: Path) -> dict[str, str] | None:
    """Name -> sha256 of the files the manifest in ``folder`` lists (None without one).

    Raises
    ------
    CodegenError
        When the manifest is not a regular file or a line is not ``sha256  name``.
    """
    path = Path(folder) / MANIFEST
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    if not stat.S_ISREG(st.st_mode):
        raise CodegenError(f"{path} is not a regular file; remove it, or pass --force")
    out = {}
    for i, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines()):
        if not line or line.startswith("#"):
            continue
        digest, _, rel = line.partition("  ")
        if len(digest) != 64 or not _is_name(rel) or rel == MANIFEST:
            raise CodegenError(f"{path}:{i + 1}: expected 'sha256  name'; restore the file, "
                               "or pass --force to treat the folder as not generated")
        out[rel] = digest
    return out


def _is_name(rel: str) -> bool:
    """A plain file name: what the manifest may list (no folders, no path tricks)."""
    return (bool(rel) and rel not in (".", "..") and "/" not in rel and "\\" not in rel
            and "\n" not in rel and "\0" not in rel)


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _listing(paths: list[Path]) -> str:
    shown = ", ".join(str(p) for p in paths[:MAX_NAMED])
    return shown + (f" and {len(paths) - MAX_NAMED} more" if len(paths) > MAX_NAMED else "")


def _plan(target: Path, files: Mapping[str, bytes], force: bool) -> tuple[set[str], int | None]:
    """What of the existing ``target`` dcarc-gen owns, and the permissions to keep.

    Returns
    -------
    owned : set of str
        Names in ``target`` that dcarc-gen wrote (replaced or removed; all other
        entries are kept).
    mode : int or None
        Permission bits of the folder to give the new one (None: the umask's).
    """
    try:
        st = os.lstat(target)
    except FileNotFoundError:
        return set(), None
    if stat.S_ISLNK(st.st_mode):
        raise CodegenError(f"{target} is a symbolic link; dcarc-gen does not write through "
                           "links: pass the folder it points to, or remove the link")
    if not stat.S_ISDIR(st.st_mode):
        raise CodegenError(f"{target} exists and is not a folder; remove it or choose another "
                           "output folder")
    try:
        manifest = read_manifest(target)
    except CodegenError:
        if not force:
            raise
        manifest = None
    mode: int | None = stat.S_IMODE(st.st_mode)
    kinds = {}
    for entry in os.scandir(target):
        kinds[entry.name] = entry.stat(follow_symlinks=False).st_mode
    if manifest is not None:
        owned = {rel for rel in manifest if stat.S_ISREG(kinds.get(rel, 0))}
        edited = [rel for rel in sorted(owned) if _sha256_file(target / rel) != manifest[rel]]
    elif LEGACY_MARKER in kinds:  # written before the manifest: owns the names it writes
        owned = {rel for rel in files if stat.S_ISREG(kinds.get(rel, 0))} | {LEGACY_MARKER}
        edited, mode = [], None
    elif force:
        owned, edited = set(), []
    else:
        raise CodegenError(f"{target} exists and was not generated by dcarc-gen (no {MANIFEST}); "
                           "choose another output folder, or pass --force to add the generated "
                           "files to it (its other files are kept)")
    folders = [target / rel for rel in sorted(files) if stat.S_ISDIR(kinds.get(rel, 0))]
    if folders:
        raise CodegenError(f"{_listing(folders)}: a folder where dcarc-gen writes a file; "
                           "move it away")
    foreign = [rel for rel in sorted(files) if rel in kinds and rel not in owned]
    if (edited or foreign) and not force:
        named = [target / rel for rel in sorted(set(edited) | set(foreign))]
        raise CodegenError(f"regenerating would overwrite or remove {_listing(named)} (edited "
                           "since dcarc-gen wrote it, or not written by dcarc-gen); move it "
                           "away, or pass --force to overwrite")
    return owned, mode


def _mkdir_unique(parent: Path, prefix: str) -> Path:
    """A new folder ``parent/<prefix><random>``, permissions from the umask."""
    for _ in range(100):
        path = parent / f"{prefix}{secrets.token_hex(4)}"
        try:
            os.mkdir(path, 0o777)
        except FileExistsError:
            continue
        return path
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(parent / prefix))


def _write(path: Path, data: bytes) -> None:
    """Create ``path`` (it must not exist) with ``data``, flushed to disk."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC,
                 0o666)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    except OSError:  # pragma: no cover - a platform without directory descriptors
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - file systems that cannot sync folders
        pass
    finally:
        os.close(fd)


def _keep(src: str, dst: str) -> None:
    """Put the non-folder entry ``src`` at ``dst`` too: a hard link, else a copy."""
    try:
        os.link(src, dst, follow_symlinks=False)
        return
    except OSError as exc:
        if exc.errno not in _NO_LINK:
            raise
        reason = exc.strerror
    mode = os.lstat(src).st_mode
    if stat.S_ISLNK(mode):
        os.symlink(os.readlink(src), dst)
    elif stat.S_ISREG(mode):
        shutil.copy2(src, dst, follow_symlinks=False)
    else:
        raise CodegenError(f"{src}: cannot keep it in the regenerated folder (no hard link: "
                           f"{reason}); move it out of the folder and retry")


def _mirror(src: str, dst: str, skip: set[str]) -> None:
    """Recreate the tree ``src`` in the existing folder ``dst`` (entries in ``skip`` left out)."""
    for entry in os.scandir(src):
        if entry.name in skip:
            continue
        d = os.path.join(dst, entry.name)
        if entry.is_dir(follow_symlinks=False):
            os.mkdir(d, 0o700)  # private until filled, then the original's permissions
            _mirror(entry.path, d, set())
            shutil.copystat(entry.path, d, follow_symlinks=False)
        else:
            _keep(entry.path, d)


def _carry_over(old: str, new: str, skip: set[str]) -> None:
    """Move what changed in ``old`` after it was mirrored into ``new`` (best effort)."""
    try:
        entries = list(os.scandir(old))
    except OSError:
        return
    for entry in entries:
        if entry.name in skip:
            continue
        d = os.path.join(new, entry.name)
        try:
            src = entry.stat(follow_symlinks=False)
            try:
                dst = os.lstat(d)
            except FileNotFoundError:
                os.rename(entry.path, d)  # added after the mirror
                continue
            if stat.S_ISDIR(src.st_mode) and stat.S_ISDIR(dst.st_mode):
                _carry_over(entry.path, d, set())
            elif not (stat.S_ISDIR(src.st_mode) or stat.S_ISDIR(dst.st_mode)) and \
                    not os.path.samestat(src, dst):
                os.replace(entry.path, d)  # replaced after the mirror, or kept as a copy
        except OSError:
            continue


def _remove(path: Path) -> None:
    """Remove a file or a tree, also one whose folders lost their write permission."""
    if not os.path.lexists(path):
        return
    if path.is_symlink() or not path.is_dir():
        os.unlink(path)
        return
    shutil.rmtree(path, ignore_errors=True)
    if os.path.lexists(path):
        for root, dirs, _ in os.walk(path):
            for d in dirs:
                p = os.path.join(root, d)
                if not os.path.islink(p):
                    os.chmod(p, 0o700)
        os.chmod(path, 0o700)
        shutil.rmtree(path, ignore_errors=True)


def _exchange_function() -> Callable[[Path, Path], bool] | None:
    """A function that swaps two paths in one system call (True: swapped), if any."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
    except OSError:  # pragma: no cover
        return None
    if sys.platform.startswith("linux") and hasattr(libc, "renameat2"):
        fn, at_fdcwd, flag = libc.renameat2, -100, 2  # AT_FDCWD, RENAME_EXCHANGE
        fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                       ctypes.c_uint]

        def call(a: bytes, b: bytes) -> int:
            return int(fn(at_fdcwd, a, at_fdcwd, b, flag))
    elif sys.platform == "darwin" and hasattr(libc, "renamex_np"):  # pragma: no cover
        fn, flag = libc.renamex_np, 2  # RENAME_SWAP
        fn.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_uint]

        def call(a: bytes, b: bytes) -> int:
            return int(fn(a, b, flag))
    else:  # pragma: no cover
        return None

    def exchange(a: Path, b: Path) -> bool:
        if call(os.fsencode(a), os.fsencode(b)) == 0:
            return True
        err = ctypes.get_errno()
        if err in _NO_EXCHANGE:
            return False
        raise OSError(err, os.strerror(err), str(b))

    return exchange


_exchange = _exchange_function()


def _swap(new: Path, target: Path, aside_prefix: str) -> tuple[Path, Path]:
    """Put ``new`` at ``target``; returns (where the old folder is now, what to remove)."""
    if _exchange is not None and _exchange(new, target):
        return new, new
    aside = _mkdir_unique(target.parent, aside_prefix)
    mode = stat.S_IMODE(os.lstat(target).st_mode)
    if mode & stat.S_IRWXU != stat.S_IRWXU:  # moving a folder to another parent writes it
        os.chmod(target, mode | stat.S_IRWXU)
    parked = aside / target.name
    try:
        os.rename(target, parked)
        os.rename(new, target)
    except BaseException:
        if os.path.lexists(parked) and not os.path.lexists(target):
            os.rename(parked, target)
        _remove(aside)
        raise
    return parked, aside


def _recover(target: Path) -> None:
    """Undo an interrupted run: the old folder back if it is missing, leftovers removed."""
    parent, name = target.parent, target.name
    leftovers = sorted(p for p in parent.iterdir()
                       if p.name.startswith((f".{name}.new-", f".{name}.old-")))
    if not os.path.lexists(target):
        for p in leftovers:
            parked = p / name
            if p.name.startswith(f".{name}.old-") and parked.is_dir() \
                    and not parked.is_symlink():
                os.rename(parked, target)
                break
    for p in leftovers:
        _remove(p)


@contextmanager
def _locked(target: Path) -> Iterator[None]:
    """Hold ``OUT/.<name>.lock`` (waiting up to :data:`LOCK_TIMEOUT` s for another run)."""
    if fcntl is None:  # pragma: no cover
        yield
        return
    path = target.parent / f".{target.name}.lock"
    deadline = time.monotonic() + LOCK_TIMEOUT
    fd, held = -1, False
    try:
        while not held:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    if time.monotonic() > deadline:
                        raise CodegenError(
                            f"another dcarc-gen run is writing {target} (it holds {path}); "
                            "wait for it to finish and retry") from None
                    time.sleep(LOCK_POLL)
            try:  # the previous holder removes the file: lock the one at the path
                held = os.path.samestat(os.fstat(fd), os.lstat(path))
            except FileNotFoundError:
                pass
            if not held:
                os.close(fd)
                fd = -1
        yield
    finally:
        try:
            if held:
                os.unlink(path)
        except FileNotFoundError:
            pass
        finally:  # also when interrupted: an open descriptor would keep the lock
            if fd >= 0:
                os.close(fd)


def write_folder(files: Mapping[str, bytes], target: str | os.PathLike[str],
                 force: bool = False) -> Path:
    """Write ``files`` and their manifest as the folder ``target``, crash-safe.

    Files in an existing ``target`` that dcarc-gen did not write are kept; at every
    instant ``target`` is the complete old or the complete new folder (see the
    module docstring for the scheme).

    Parameters
    ----------
    files : mapping
        File name -> content (plain names, no folders).
    target : path
        The folder, ``OUT/<name>``.
    force : bool
        Overwrite generated files edited by hand and files of the same names that
        dcarc-gen did not write, and write into a folder it did not generate.

    Returns
    -------
    Path
        ``target``.

    Raises
    ------
    CodegenError
        When ``target`` is not a folder dcarc-gen may write (message names the paths),
        or another run holds the folder's lock for :data:`LOCK_TIMEOUT` seconds.
    """
    target = Path(target)
    bad = [rel for rel in files if not _is_name(rel) or rel == MANIFEST]
    if bad:
        raise ValueError(f"not plain file names: {bad}")
    target.parent.mkdir(parents=True, exist_ok=True)
    with _locked(target):
        _recover(target)
        owned, mode = _plan(target, files, force)
        skip = owned | set(files) | {MANIFEST}
        new: Path | None = _mkdir_unique(target.parent, f".{target.name}.new-")
        remove: Path | None = None
        try:
            assert new is not None
            for rel, data in files.items():
                _write(new / rel, data)
            _write(new / MANIFEST, manifest_bytes(files))
            existed = os.path.lexists(target)
            if existed:
                _mirror(str(target), str(new), skip)
            if mode is not None:
                os.chmod(new, mode | stat.S_IRWXU)
            _fsync_dir(new)
            if not existed:
                os.rename(new, target)
                new = None
            else:
                old, remove = _swap(new, target, f".{target.name}.old-")
                new = None
                _carry_over(str(old), str(target), skip)
                if mode is not None and mode & stat.S_IRWXU != stat.S_IRWXU:
                    os.chmod(target, mode)
            _fsync_dir(target.parent)
        finally:
            for leftover in (new, remove):
                if leftover is not None:
                    _remove(leftover)
    return target
