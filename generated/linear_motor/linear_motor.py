# generated from templates/wrapper.py.j2 by dcarc-gen 0.1.0, spec sha256 50a4d039eda8dd8ed74c6f69fff78ad2fab1d718d003552502ab84b7592aa7f8; do not edit
"""Python driver of the generated C controller ``dcarc_linear_motor`` (ctypes).

Builds ``libdcarc_linear_motor.so`` from the C sources beside this file with the system
C compiler (``$CC``, default ``cc``) when it is missing or older than the
sources, then loads it with explicit argtypes. numpy in, numpy out.

    from linear_motor import Controller
    c = Controller()
    c.init(x0, c.reference(0.0))
    u = c.step(t, x, c.reference(t))
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

NAME = "linear_motor"
NX = 2
NYD = 3
NP = 3
NC = 0
SAMPLE_TIME = 0.0001
PRECISION = "double"
STATES = ['x1', 'x2']
PARAMETERS = ['b', 'fc', 'd']
SPEC_SHA256 = "50a4d039eda8dd8ed74c6f69fff78ad2fab1d718d003552502ab84b7592aa7f8"
TABLE_ROWS = 0
SOURCES = ['dcarc_linear_motor.c', 'dcarc_linear_motor__kernel.c']
STATUS = {0: "OK", 1: "ERR_NULL", 2: "ERR_INPUT", 3: "ERR_NUMERIC", 4: "ERR_RANGE",
          5: "ERR_IMPLAUSIBLE"}
SAFE_U = 0.0  # what u holds after any error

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


class State(ctypes.Structure):
    """Mirror of ``dcarc_linear_motor_state``."""

    _fields_ = [("theta_hat", _REAL * NP), ("xc", _REAL * 1),
                ("steps", ctypes.c_ulong)]


def _sources_digest() -> str:
    h = hashlib.sha256()
    for name in SOURCES + ["dcarc_linear_motor.h", "dcarc_linear_motor__kernel.h"]:
        h.update((_HERE / name).read_bytes())
    return h.hexdigest()[:16]


def build(out_dir=None, cc=None, cflags=("-O2",)) -> Path:
    """Compile the shared library; return its path.

    Parameters
    ----------
    out_dir : path, optional
        Where to put it (default: beside this file, or a cache folder when that is
        not writable).
    cc : str, optional
        C compiler (default ``$CC`` or ``cc``).
    """
    cc = cc or os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise RuntimeError(f"C compiler '{cc}' not found on PATH: install one (Debian/Ubuntu: "
                           "apt-get install gcc) or set $CC to the C99 compiler to use")
    if out_dir is None:
        out_dir = _HERE if os.access(_HERE, os.W_OK) else \
            Path(tempfile.gettempdir()) / f"dcarc-{NAME}-{_sources_digest()}"
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lib = out_dir / "libdcarc_linear_motor.so"
    tmp = out_dir / f".libdcarc_linear_motor.{os.getpid()}.so"
    cmd = [cc, "-std=c99", *cflags, "-fPIC", "-shared", "-o", str(tmp),
           *[str(_HERE / s) for s in SOURCES], "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"building libdcarc_linear_motor.so failed:\n{' '.join(cmd)}\n{proc.stderr}")
    os.replace(tmp, lib)
    return lib


def _library_path(build_if_needed: bool) -> Path:
    lib = _HERE / "libdcarc_linear_motor.so"
    srcs = [_HERE / s for s in SOURCES]
    fresh = lib.exists() and all(lib.stat().st_mtime >= s.stat().st_mtime for s in srcs)
    if fresh or not build_if_needed:
        return lib
    return build()


def _array(values, size: int, what: str) -> np.ndarray:
    arr = np.ascontiguousarray(np.asarray(values, dtype=_DTYPE).ravel())
    if arr.size != size:
        raise ValueError(f"{what}: expected {size} values, got {arr.size}")
    return arr


def _ptr(arr: np.ndarray):
    return arr.ctypes.data_as(_PREAL)


class Controller:
    """One instance of the controller (its own state struct).

    Parameters
    ----------
    lib_path : path, optional
        A prebuilt shared library; by default it is built beside this file.
    """

    NX, NYD, NP, NC, SAMPLE_TIME = NX, NYD, NP, NC, SAMPLE_TIME
    STATES, PARAMETERS, PRECISION, TABLE_ROWS = STATES, PARAMETERS, PRECISION, TABLE_ROWS

    def __init__(self, lib_path=None, build_if_needed: bool = True):
        path = Path(lib_path) if lib_path else _library_path(build_if_needed)
        self.lib = lib = ctypes.CDLL(str(path))
        p = f"dcarc_{NAME}_"
        self._init = getattr(lib, p + "init")
        self._init.argtypes = [ctypes.POINTER(State), _PREAL, _PREAL]
        self._init.restype = ctypes.c_int
        self._step = getattr(lib, p + "step")
        self._step.argtypes = [ctypes.POINTER(State), _REAL, _PREAL, _PREAL, _PREAL]
        self._step.restype = ctypes.c_int
        self._reference = getattr(lib, p + "reference")
        self._reference.argtypes = [_REAL, _PREAL]
        self._reference.restype = None
        size = getattr(lib, p + "state_size")
        size.argtypes = []
        size.restype = ctypes.c_size_t
        if size() != ctypes.sizeof(State):
            raise RuntimeError("state struct layout mismatch between C and Python")
        if TABLE_ROWS:
            self._step_k = getattr(lib, p + "step_k")
            self._step_k.argtypes = [ctypes.POINTER(State), ctypes.c_long, _PREAL, _PREAL]
            self._step_k.restype = ctypes.c_int
        self.state = State()
        self._u = _REAL(0)

    def init(self, x0, yd0) -> None:
        """θ̂ ← initial estimate, x_c ← x_c(0) of [27]."""
        x0 = _array(x0, NX, "x0")
        yd0 = _array(yd0, NYD, "yd0")
        code = self._init(ctypes.byref(self.state), _ptr(x0), _ptr(yd0))
        if code:
            raise DcarcError(code, "init")

    def step(self, t, x, yd) -> float:
        """One sample: returns u and advances θ̂ and x_c."""
        x = _array(x, NX, "x")
        yd = _array(yd, NYD, "yd")
        code = self._step(ctypes.byref(self.state), _REAL(float(t)), _ptr(x), _ptr(yd),
                          ctypes.byref(self._u))
        if code:
            raise DcarcError(code, "step")
        return float(self._u.value)

    def step_k(self, k: int, x) -> float:
        """One sample at t = k·T with the reference read from the off-line table."""
        if not TABLE_ROWS:
            raise RuntimeError("generated without --table: no step_k")
        x = _array(x, NX, "x")
        code = self._step_k(ctypes.byref(self.state), ctypes.c_long(int(k)), _ptr(x),
                            ctypes.byref(self._u))
        if code:
            raise DcarcError(code, "step_k")
        return float(self._u.value)

    def reference(self, t) -> np.ndarray:
        """y_d(t), y_d'(t), … (NYD values)."""
        out = np.zeros(NYD, dtype=_DTYPE)
        self._reference(_REAL(float(t)), _ptr(out))
        return out

    @property
    def theta_hat(self) -> np.ndarray:
        return np.array(self.state.theta_hat[:], dtype=_DTYPE)

    @theta_hat.setter
    def theta_hat(self, values) -> None:
        self.state.theta_hat[:] = _array(values, NP, "theta_hat").tolist()

    @property
    def xc(self) -> np.ndarray:
        return np.array(self.state.xc[:NC], dtype=_DTYPE)

    @xc.setter
    def xc(self, values) -> None:
        self.state.xc[:NC] = _array(values, NC, "xc").tolist()

    @property
    def steps(self) -> int:
        return int(self.state.steps)
