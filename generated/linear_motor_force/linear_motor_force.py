# generated from templates/wrapper.py.j2 by dcarc-gen 0.1.0, spec sha256 10a61a30e81c113746c6b5e1e2893b7ae275d9cdf815b09f1e58f8d97a0a769b; do not edit
"""Python driver of the generated C controller ``dcarc_linear_motor_force`` (ctypes).

Builds ``libdcarc_linear_motor_force.so`` from the C sources beside this file with the system
C compiler (``$CC``, default ``cc``) once per content (sources, compiler, flags),
then loads it with explicit argtypes. numpy in, numpy out. The library goes
beside this file; when this folder is not writable, into a private cache
(``$XDG_CACHE_HOME/dcarc-gen``, default ``~/.cache/dcarc-gen``: created 0700,
refused unless it is yours and only yours). Its SHA-256, recorded at build time
in ``<library>.build``, is checked before every load.

    from linear_motor_force import Controller
    c = Controller()
    c.init(x0, c.reference(0.0))
    u = c.step(t, x, c.reference(t))   # or u = c.step_k(k, x) at t = k*T

``Controller(diag=True)`` builds the library with ``-DDCARC_DIAG`` and exposes what the
law computed in the last OK step as ``c.diag``. After ``init``, ``c.to_iosystem()`` is the
compiled controller as a discrete-time python-control ``NonlinearIOSystem`` (dt = T).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import stat
import subprocess
from pathlib import Path

import numpy as np

NAME = "linear_motor_force"
NX = 3
NYD = 4
NP = 4
NC = 0
SAMPLE_TIME = 0.0001
PRECISION = "double"
STATES = ['x1', 'x2', 'u']
COMMAND = "v"  # the name of u, the output (the input of the plant)
PARAMETERS = ['b', 'fc', 'd', 'r']
SPEC_SHA256 = "10a61a30e81c113746c6b5e1e2893b7ae275d9cdf815b09f1e58f8d97a0a769b"
TABLE_ROWS = 0
SOURCES = ['dcarc_linear_motor_force.c']
STATUS = {0: "OK", 1: "ERR_NULL", 2: "ERR_INPUT", 3: "ERR_NUMERIC", 4: "ERR_RANGE",
          5: "ERR_IMPLAUSIBLE", 6: "ERR_UNINIT"}
FLAGS = {"OUT_OF_DOMAIN": 1, "OUT_OF_TIME": 2, "SATURATED": 4}
SAFE_U = 0.0  # what u holds after an error
SAFE_U_HOLD = False  # True: after an error u holds the last OK command
THETA_MIN = [0.5, 0.1, -0.5, 50.0]
THETA_MAX = [2.0, 1.0, 0.5, 70.0]
DOMAIN = [[-0.2, 0.2], [-1.0, 1.0], [-40.0, 40.0]]  # the operating domain of x, [low, high] per entry
U_LIMIT = None
PERIOD_SAMPLES = 0
K_RANGE = (0, 100000)
DIAG_FIELDS = [('tau', 4), ('xi', 1), ('x_xi', 1), ('z_u', 1), ('alpha', 1), ('alpha_a', 1), ('alpha_s', 1), ('alpha_s2', 1), ('k_s1', 1), ('k_su', 1), ('k_su_required', 1), ('h_u', 1), ('gain_total_u', 1), ('dalpha_dxi', 1), ('dalpha_dxxi', 1), ('dalpha_dt', 1), ('v_a', 1), ('v_s1', 1), ('v_s2', 1), ('v_s3', 1), ('phi_alpha', 4), ('phi_d', 4), ('phi_ud', 4)]
_MAGIC = 0x10A61A30
_K_MAX = 2 ** 64 - 1  # step_k takes a uint64_t

_HERE = Path(__file__).resolve().parent
_REAL = ctypes.c_double
_DTYPE = np.float64
_PREAL = ctypes.POINTER(_REAL)


class DcarcError(RuntimeError):
    """A non-zero status code from the C controller (``code``, ``status``)."""

    def __init__(self, code: int, where: str):
        self.code = code
        self.status = STATUS.get(code, "UNKNOWN")
        super().__init__(f"dcarc_{NAME}_{where} returned {code} ({self.status})")


_STATE_FIELDS = [("theta_hat", _REAL * NP), ("xc", _REAL * 1), ("u_last", _REAL),
                 ("x_last", _REAL * NX), ("t_last", _REAL),
                 ("steps", ctypes.c_ulong), ("k_last", ctypes.c_uint64),
                 ("magic", ctypes.c_uint32), ("flags", ctypes.c_uint32),
                 ("flags_seen", ctypes.c_uint32), ("last_api", ctypes.c_uint32)]


class State(ctypes.Structure):
    """Mirror of ``dcarc_linear_motor_force_state``."""

    _fields_ = _STATE_FIELDS


class Diag(ctypes.Structure):
    """Mirror of ``dcarc_linear_motor_force_diag`` (builds with ``-DDCARC_DIAG``)."""

    _fields_ = [(n, _REAL * k if k > 1 else _REAL) for n, k in DIAG_FIELDS]


class DiagState(ctypes.Structure):
    """Mirror of ``dcarc_linear_motor_force_state`` when built with ``-DDCARC_DIAG``."""

    _fields_ = _STATE_FIELDS + [("diag", Diag)]


_LIB = "libdcarc_linear_motor_force.so"
_LIB_DIAG = "libdcarc_linear_motor_force_diag.so"
_HEADERS = ["dcarc_linear_motor_force.h", "dcarc_linear_motor_force__kernel.h"]
_CFLAGS = ("-O2",)
_DIAG_FLAG = "-DDCARC_DIAG"
ENVELOPE = False  # step_k takes yd (a reference envelope)

# The batch calls of this driver (step_batch, step_k_batch): N steps over arrays in one C
# call. Compiled into the driver's library only, beside the controller's sources; not part
# of the controller's C API (the firmware does not need it).
_BATCH_C = """\
/* Batch calls of the Python driver of dcarc_@N@: not part of the controller's API. */
#include "dcarc_@N@.h"
long dcarc_@N@__batch_step(dcarc_@N@_state *s, long n, const dcarc_real *t,
                           const dcarc_real *x, const dcarc_real *yd, dcarc_real *u,
                           int *codes, int stop);
long dcarc_@N@__batch_step_k(dcarc_@N@_state *s, long n, const uint64_t *k,
                             const dcarc_real *x, const dcarc_real *yd, dcarc_real *u,
                             int *codes, int stop);
long dcarc_@N@__batch_step(dcarc_@N@_state *s, long n, const dcarc_real *t,
                           const dcarc_real *x, const dcarc_real *yd, dcarc_real *u,
                           int *codes, int stop)
{
    long i;
    for (i = 0; i < n; ++i) {
        codes[i] = dcarc_@N@_step(s, t[i], &x[i * @NX@], &yd[i * @NYD@], &u[i]);
        if ((stop != 0) && (codes[i] != 0)) {
            return i;
        }
    }
    return n;
}
long dcarc_@N@__batch_step_k(dcarc_@N@_state *s, long n, const uint64_t *k,
                             const dcarc_real *x, const dcarc_real *yd, dcarc_real *u,
                             int *codes, int stop)
{
    long i;
    (void)yd;
    for (i = 0; i < n; ++i) {
        codes[i] = dcarc_@N@_step_k(s, k[i], &x[i * @NX@], @YD@&u[i]);
        if ((stop != 0) && (codes[i] != 0)) {
            return i;
        }
    }
    return n;
}
""".replace("@N@", NAME).replace("@NX@", str(NX)).replace("@NYD@", str(NYD)).replace(
    "@YD@", f"&yd[i * {NYD}], " if ENVELOPE else "")
_BATCH_FILE = f"dcarc_{NAME}__driver_batch.c"


def _build_key(cc: str, cflags) -> str:
    """SHA-256 of what the library is built from: sources, compiler and flags."""
    h = hashlib.sha256()
    for name in SOURCES + _HEADERS:
        h.update(name.encode() + b"\0" + (_HERE / name).read_bytes() + b"\0")
    h.update(_BATCH_FILE.encode() + b"\0" + _BATCH_C.encode() + b"\0")
    h.update("\0".join([cc, *cflags]).encode())
    return h.hexdigest()


def _file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _stamp(lib: Path) -> Path:
    """The file beside ``lib`` that records its build key and SHA-256."""
    return lib.with_name(lib.name + ".build")


def _verified(lib: Path, key: str) -> bool:
    """Whether ``lib`` is, byte for byte, the build of ``key`` its stamp records."""
    try:
        lines = _stamp(lib).read_text().splitlines()
        fields = dict(line.split(" ", 1) for line in lines if " " in line)
        return fields.get("key") == key and fields.get("sha256") == _file_sha256(lib)
    except (OSError, UnicodeDecodeError):
        return False


def _private(folder: Path) -> Path:
    """``folder`` as a folder only you can use: created 0700, else checked first."""
    try:
        os.mkdir(folder, 0o700)
    except FileExistsError:
        pass
    st = os.lstat(folder)
    if not stat.S_ISDIR(st.st_mode):
        raise RuntimeError(f"{folder} is not a folder (a symbolic link?): remove it, and the "
                           "driver creates its private cache there")
    if st.st_uid != os.getuid():
        raise RuntimeError(f"{folder} belongs to uid {st.st_uid}, not to you: remove it, or "
                           "set $XDG_CACHE_HOME to a folder of yours")
    if st.st_mode & 0o022:
        raise RuntimeError(f"{folder} is writable by others (mode {stat.S_IMODE(st.st_mode):o}"
                           f"); check what is in it, then remove it or chmod 700 {folder}")
    if st.st_mode & 0o077:  # yours, readable by others: made private
        os.chmod(folder, 0o700)
    return folder


def cache_dir() -> Path:
    """The private build cache: ``$XDG_CACHE_HOME/dcarc-gen`` or ``~/.cache/dcarc-gen``."""
    base = os.environ.get("XDG_CACHE_HOME", "")
    if not os.path.isabs(base):
        base = os.path.join(os.path.expanduser("~"), ".cache")
    os.makedirs(base, mode=0o700, exist_ok=True)
    return _private(Path(base) / "dcarc-gen")


def _writable(folder: Path) -> bool:
    return os.access(folder, os.W_OK)


def _lib_name(diag: bool) -> str:
    return _LIB_DIAG if diag else _LIB


def _default_library(key: str, diag: bool = False) -> Path:
    """Beside this file when its folder is writable, else in the private cache."""
    if _writable(_HERE):
        return _HERE / _lib_name(diag)
    return cache_dir() / f"libdcarc_linear_motor_force{'_diag' if diag else ''}-{key[:16]}.so"


def build(out_dir=None, cc=None, cflags=_CFLAGS, diag: bool = False) -> Path:
    """Compile the shared library and record its hash; return its path.

    Parameters
    ----------
    out_dir : path, optional
        Where to put it (default: beside this file, or the private cache when that
        is not writable).
    cc : str, optional
        C compiler (default ``$CC`` or ``cc``).
    cflags : sequence of str, optional
        Compiler flags (default ``-O2``).
    diag : bool
        Build the ``DCARC_DIAG`` variant (``libdcarc_linear_motor_force_diag.so``, adds ``-DDCARC_DIAG``).
    """
    cc = cc or os.environ.get("CC", "cc")
    if diag and _DIAG_FLAG not in cflags:
        cflags = (*cflags, _DIAG_FLAG)
    if shutil.which(cc) is None:
        raise RuntimeError(f"C compiler '{cc}' not found on PATH: install one (Debian/Ubuntu: "
                           "apt-get install gcc) or set $CC to the C99 compiler to use")
    key = _build_key(cc, tuple(cflags))
    if out_dir is None:
        lib = _default_library(key, diag)
    else:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        lib = Path(out_dir) / _lib_name(diag)
    tmp = lib.with_name(f".{lib.name}.{os.getpid()}.tmp")
    stamp_tmp = tmp.with_name(tmp.name + ".build")
    batch = tmp.with_name(f".{_BATCH_FILE}.{os.getpid()}.c")
    cmd = [cc, "-std=c99", *cflags, "-fPIC", "-shared", "-o", str(tmp), "-I", str(_HERE),
           *[str(_HERE / s) for s in SOURCES], str(batch), "-lm"]
    try:
        batch.write_text(_BATCH_C)
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"building {_LIB} failed:\n{' '.join(cmd)}\n{proc.stderr}")
        stamp_tmp.write_text(f"key {key}\nsha256 {_file_sha256(tmp)}\n")
        os.replace(tmp, lib)
        os.replace(stamp_tmp, _stamp(lib))
    finally:
        for leftover in (tmp, stamp_tmp, batch):
            if os.path.lexists(leftover):
                os.unlink(leftover)
    return lib


def _library_path(build_if_needed: bool, diag: bool = False) -> Path:
    """The verified library of the current sources, built when missing or stale."""
    flags = (*_CFLAGS, _DIAG_FLAG) if diag else _CFLAGS
    key = _build_key(os.environ.get("CC", "cc"), flags)
    lib = _default_library(key, diag)
    if _verified(lib, key):
        return lib
    if not build_if_needed:
        raise RuntimeError(f"no verified build of the current sources at {lib}: call build(), "
                           "or pass lib_path to load a library you built")
    return build(diag=diag)


def _array(values, size: int, what: str) -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(values, dtype=_DTYPE).ravel())
    if arr.size != size:
        raise ValueError(f"{what}: expected {size} values, got {arr.size}")
    return arr


def _rows(values, n: int, width: int, what: str) -> np.ndarray:
    """``values`` as a contiguous n × width array of dcarc_real (ValueError otherwise)."""
    arr = np.ascontiguousarray(np.asarray(values, dtype=_DTYPE))
    if arr.size != n * width or (arr.ndim == 2 and arr.shape[1] != width) or arr.ndim > 2:
        raise ValueError(f"{what}: expected {n} rows of {width} values, got shape "
                         f"{arr.shape}")
    return arr.reshape(n, width)


def _ptr(arr: np.ndarray):
    return arr.ctypes.data_as(_PREAL)


class Controller:
    """One instance of the controller (its own state struct).

    Parameters
    ----------
    lib_path : path, optional
        A prebuilt shared library, loaded as it is; by default the verified build
        of the sources beside this file (built once, see :func:`build`).
    build_if_needed : bool
        Build that library when it is missing or stale (else an error).
    diag : bool
        Use the ``DCARC_DIAG`` build: :attr:`diag` holds the law's internals.
    """

    NX, NYD, NP, NC, SAMPLE_TIME = NX, NYD, NP, NC, SAMPLE_TIME
    STATES, PARAMETERS, PRECISION, TABLE_ROWS = STATES, PARAMETERS, PRECISION, TABLE_ROWS

    def __init__(self, lib_path=None, build_if_needed: bool = True, diag: bool = False):
        path = Path(lib_path) if lib_path else _library_path(build_if_needed, diag)
        self.lib = lib = ctypes.CDLL(str(path))
        self._diag = diag
        state_type = DiagState if diag else State
        p = f"dcarc_{NAME}_"
        self._init = getattr(lib, p + "init")
        self._init.argtypes = [ctypes.POINTER(state_type), _PREAL, _PREAL]
        self._init.restype = ctypes.c_int
        self._step = getattr(lib, p + "step")
        self._step.argtypes = [ctypes.POINTER(state_type), _REAL, _PREAL, _PREAL, _PREAL]
        self._step.restype = ctypes.c_int
        self._step_k = getattr(lib, p + "step_k")
        self._step_k.argtypes = [ctypes.POINTER(state_type), ctypes.c_uint64, _PREAL, _PREAL]
        self._step_k.restype = ctypes.c_int
        self._reference = getattr(lib, p + "reference")
        self._reference.argtypes = [_REAL, _PREAL]
        self._reference.restype = None
        self._out_of_domain = getattr(lib, p + "out_of_domain")
        self._out_of_domain.argtypes = [ctypes.POINTER(state_type)]
        self._out_of_domain.restype = ctypes.c_int
        size = getattr(lib, p + "state_size")
        size.argtypes = []
        size.restype = ctypes.c_size_t
        if size() != ctypes.sizeof(state_type):
            raise RuntimeError("state struct layout mismatch between C and Python (a library "
                               "built with -DDCARC_DIAG needs Controller(diag=True), and the "
                               "other way round)")
        self._u = _REAL(0)
        self.state = state_type()  # zero-filled: step refuses it until init
        # the per-call fast path of step and step_k: argument buffers and references made
        # once, the C functions called without ctypes' argtypes conversion (each argument
        # is built here as the ctypes object of the C parameter's type)
        self._xb, self._ydb = (_REAL * NX)(), (_REAL * NYD)()
        self._uref = ctypes.byref(self._u)
        self._step_fast = lib[p + "step"]
        self._step_fast.restype = ctypes.c_int
        self._step_k_fast = lib[p + "step_k"]
        self._step_k_fast.restype = ctypes.c_int
        self._batch = {}
        for api, first in (("step", _PREAL), ("step_k", ctypes.POINTER(ctypes.c_uint64))):
            try:
                fn = lib[p + "_batch_" + api]
            except AttributeError:  # a library built without the driver's batch source
                continue
            fn.argtypes = [ctypes.POINTER(state_type), ctypes.c_long, first, _PREAL, _PREAL,
                           _PREAL, ctypes.POINTER(ctypes.c_int), ctypes.c_int]
            fn.restype = ctypes.c_long
            self._batch[api] = fn

    @property
    def state(self):
        """The C state struct (a ctypes mirror of ``dcarc_linear_motor_force_state``)."""
        return self._state

    @state.setter
    def state(self, value) -> None:
        self._state = value
        self._sref = ctypes.byref(value)

    def _fill(self, buf, values, size: int, what: str):
        """``values`` into the ctypes buffer ``buf`` (numpy's checks when it is not a flat
        sequence of ``size`` numbers)."""
        try:
            buf[:] = values
        except (TypeError, ValueError):
            buf[:] = _array(values, size, what).tolist()
        return buf

    def init(self, x0, yd0) -> None:
        """θ̂ ← initial estimate, x_c ← x_c(0) of [27]; x0 and yd0 are checked like step's."""
        x0 = _array(x0, NX, "x0")
        yd0 = _array(yd0, NYD, "yd0")
        code = self._init(ctypes.byref(self.state), _ptr(x0), _ptr(yd0))
        if code:
            raise DcarcError(code, "init")

    def step(self, t, x, yd) -> float:
        """One sample: returns u and advances θ̂ and x_c (DcarcError before init)."""
        code = self._step_fast(self._sref, _REAL(float(t)), self._fill(self._xb, x, NX, "x"),
                               self._fill(self._ydb, yd, NYD, "yd"), self._uref)
        if code:
            raise DcarcError(code, "step")
        return float(self._u.value)

    def step_k(self, k: int, x) -> float:
        """One sample at t = k·T (k the sample count, 0 ≤ k < 2⁶⁴): the reference from the
        off-line table, or evaluated at k·T (the phase k mod N with a period)."""
        if isinstance(k, bool) or int(k) != k or not 0 <= int(k) <= _K_MAX:
            raise ValueError(f"step_k: k must be an integer in [0, 2**64), got {k!r}")
        code = self._step_k_fast(self._sref, ctypes.c_uint64(int(k)),
                                 self._fill(self._xb, x, NX, "x"), self._uref)
        if code:
            raise DcarcError(code, "step_k")
        return float(self._u.value)

    def step_batch(self, t, x, yd, stop_on_error: bool = True):
        """``len(t)`` samples of :meth:`step` in one C call: t (N), x (N × NX), yd (N × NYD).

        The same as calling ``step`` row after row (state, flags and statuses alike), at
        the cost of the C loop. With ``stop_on_error`` (default) it stops at the first
        error and raises :class:`DcarcError` (``index``: that row; the rows before it are
        done, ``u_done`` holds their u), else runs every row and returns ``(u, codes)``
        (u the safe value where ``codes`` is not 0); without an error it returns u.
        """
        tt = np.ascontiguousarray(np.asarray(t, dtype=_DTYPE).ravel())
        n = tt.size
        xs = _rows(x, n, NX, "x")
        yds = _rows(yd, n, NYD, "yd")
        return self._run_batch("step", tt, xs, yds, stop_on_error)

    def step_k_batch(self, k, x, yd=None, stop_on_error: bool = True):
        """``len(k)`` samples of :meth:`step_k` in one C call: k (N integers in [0, 2⁶⁴)),
        x (N × NX); see :meth:`step_batch`."""
        ka = np.asarray(k)
        if ka.dtype.kind not in "iu" or (ka.size and ka.dtype.kind == "i" and ka.min() < 0):
            raise ValueError("step_k_batch: k must be integers in [0, 2**64)")
        ka = np.ascontiguousarray(ka.astype(np.uint64).ravel())
        n = ka.size
        xs = _rows(x, n, NX, "x")
        if ENVELOPE:
            if yd is None:
                raise ValueError("step_k_batch: yd (N × NYD) is required over an envelope")
            yds = _rows(yd, n, NYD, "yd")
        else:
            yds = np.zeros((n, NYD), dtype=_DTYPE)  # not read: the reference is built in
        return self._run_batch("step_k", ka, xs, yds, stop_on_error)

    def _run_batch(self, api: str, first, xs, yds, stop_on_error: bool):
        n = first.size
        u = np.zeros(n, dtype=_DTYPE)
        codes = np.zeros(n, dtype=np.intc)
        fn = self._batch.get(api)
        if fn is None:  # a library without the batch source: the same, call by call
            done = n
            for i in range(n):
                args = (first[i], xs[i]) + ((yds[i],) if api == "step" or ENVELOPE else ())
                try:
                    u[i] = getattr(self, api)(*(int(a) if isinstance(a, np.integer) else a
                                                for a in args))
                except DcarcError as exc:
                    codes[i], u[i] = exc.code, self._u.value
                    if stop_on_error:
                        done = i
                        break
        else:
            ptype = _PREAL if api == "step" else ctypes.POINTER(ctypes.c_uint64)
            done = fn(self._sref, n, first.ctypes.data_as(ptype), _ptr(xs), _ptr(yds),
                      _ptr(u), codes.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
                      1 if stop_on_error else 0)
        if stop_on_error:
            if done < n:
                err = DcarcError(int(codes[done]), f"{api} (batch row {done})")
                err.index, err.u_done = int(done), u[:done].copy()
                raise err
            return u
        return u, codes

    def resync(self) -> None:
        """Forget the last accepted measurement: the next step is not rate-checked (after a
        known jump of the sensor, or between unrelated test inputs; in C: s.last_api = 0)."""
        self.state.last_api = 0

    def reference(self, t) -> np.ndarray:
        """y_d(t), y_d'(t), … (NYD values)."""
        out = np.zeros(NYD, dtype=_DTYPE)
        self._reference(_REAL(float(t)), _ptr(out))
        return out

    @property
    def iostate(self) -> np.ndarray:
        """θ̂ then x_c: the state of :meth:`to_iosystem` (its initial state after init)."""
        return np.concatenate([self.theta_hat, self.xc]).astype(float)

    def to_iosystem(self, name: str = "controller"):
        """This controller as a discrete-time python-control ``NonlinearIOSystem``.

        dt = SAMPLE_TIME; states θ̂ (``theta_hat[i]``, NP) then x_c (``xc[i]``, NC); inputs
        the measured x (named as in STATES) then y_d, y_d', … (``yd[0]`` … ``yd[NYD-1]``);
        output u, named COMMAND (the plant's input; with input dynamics the actuator's). Each sample runs the compiled C ``step`` at the system's time on a copy
        of this controller's state with θ̂ and x_c set to the system's state (call
        :meth:`init` first; :attr:`iostate` is then the initial state). The copy forgets
        the last measurement before each call (no rate check: python-control evaluates the
        outputs of an interconnection more than once a sample, from a first guess of the
        inputs). For inputs the C step refuses the output is NaN and the state update
        raises :class:`DcarcError` with the status. Needs python-control
        (``pip install control``).
        """
        try:
            import control
        except ImportError as exc:
            raise ImportError("Controller.to_iosystem needs python-control: pip install "
                              "'dcarc-gen[control]' (or pip install control)") from exc
        if not self.initialised:
            raise RuntimeError("call init(x0, yd0) before to_iosystem(): the C step refuses "
                               "a state init never accepted")
        template = type(self.state).from_buffer_copy(self.state)
        scratch = type(self.state)()
        u = _REAL(0)
        last: dict = {}

        def evaluate(t, z, inputs) -> dict:
            z = np.asarray(z, dtype=float).ravel()
            inputs = np.asarray(inputs, dtype=float).ravel()
            key = (float(t), z.tobytes(), inputs.tobytes())
            if last.get("key") != key:
                ctypes.pointer(scratch)[0] = template
                scratch.theta_hat[:] = z[:NP].tolist()
                scratch.xc[:NC] = z[NP:].tolist()
                scratch.last_api = 0
                x = _array(inputs[:NX], NX, "x")
                yd = _array(inputs[NX:], NYD, "yd")
                code = self._step(ctypes.byref(scratch), _REAL(float(t)), _ptr(x), _ptr(yd),
                                  ctypes.byref(u))
                nxt = np.array(scratch.theta_hat[:] + scratch.xc[:NC], dtype=float)
                last.update(key=key, code=code, u=float(u.value) if code == 0 else np.nan,
                            next=nxt)
            return last

        def update(t, z, inputs, params=None):
            result = evaluate(t, z, inputs)
            if result["code"]:
                raise DcarcError(result["code"], "step")
            return result["next"]

        def output(t, z, inputs, params=None):
            return np.array([evaluate(t, z, inputs)["u"]])

        return control.nlsys(
            update, output, name=name, dt=SAMPLE_TIME, outputs=[COMMAND],
            inputs=[*STATES, *(f"yd[{i}]" for i in range(NYD))],
            states=[*(f"theta_hat[{i}]" for i in range(NP)), *(f"xc[{i}]" for i in range(NC))])

    @property
    def initialised(self) -> bool:
        """Whether init has accepted this state (step refuses it otherwise)."""
        return int(self.state.magic) == _MAGIC

    @property
    def theta_hat(self) -> np.ndarray:
        return np.array(self.state.theta_hat[:], dtype=_DTYPE)

    @theta_hat.setter
    def theta_hat(self, values) -> None:
        """Set θ̂ (finite and inside [THETA_MIN, THETA_MAX], else ValueError)."""
        arr = _array(values, NP, "theta_hat")
        given = np.asarray(values, dtype=float).ravel()
        if not np.all(np.isfinite(given)):
            raise ValueError(f"theta_hat must be finite, got {given.tolist()}")
        lo, hi = np.array(THETA_MIN), np.array(THETA_MAX)
        # the box as the C clamps to it: its bounds rounded to dcarc_real
        lo, hi = np.minimum(lo, lo.astype(_DTYPE)), np.maximum(hi, hi.astype(_DTYPE))
        if np.any(given < lo) or np.any(given > hi):
            raise ValueError(f"theta_hat {given.tolist()} lies outside the box "
                             f"[{THETA_MIN}, {THETA_MAX}] (the projection keeps it inside)")
        self.state.theta_hat[:] = arr.tolist()

    @property
    def xc(self) -> np.ndarray:
        return np.array(self.state.xc[:NC], dtype=_DTYPE)

    @xc.setter
    def xc(self, values) -> None:
        """Set x_c (finite, else ValueError)."""
        arr = _array(values, NC, "xc")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"xc must be finite, got {arr.tolist()}")
        self.state.xc[:NC] = arr.tolist()

    @property
    def steps(self) -> int:
        return int(self.state.steps)

    @property
    def u_last(self) -> float:
        """The command of the last OK step (SAFE_U after init)."""
        return float(self.state.u_last)

    @property
    def flags(self) -> int:
        """FLAGS bits of the last accepted call (they do not change the status)."""
        return int(self.state.flags)

    @property
    def flags_seen(self) -> int:
        """Every FLAGS bit raised since init."""
        return int(self.state.flags_seen)

    @property
    def out_of_domain(self) -> bool:
        """``dcarc_linear_motor_force_out_of_domain``: the last accepted x (or step's t) lay outside
        what the guarantee covers."""
        return bool(self._out_of_domain(ctypes.byref(self.state)))

    @property
    def diag(self) -> dict:
        """What the law computed in the last OK step (name -> value), ``diag=True`` only."""
        if not self._diag:
            raise RuntimeError("Controller(diag=True) builds the DCARC_DIAG variant")
        d = self.state.diag
        return {n: (np.array(getattr(d, n)[:], dtype=_DTYPE) if k > 1 else
                    float(getattr(d, n))) for n, k in DIAG_FIELDS}
