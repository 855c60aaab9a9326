"""The linear part of the design read from the spec (theory §3): poles or l,
the compensator (A_c, B_c, C_c) [24] and its realisation, Q_ξ and k_0 [34].

Every check names the spec field at fault.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from dcarc_gen.design import linear
from dcarc_gen.design.types import ComplexArray, FloatArray, SpecPath
from dcarc_gen.spec.schema import Compensator, Spec, source_map

if TYPE_CHECKING:
    from dcarc_gen.spec.yaml_source import SourceMap


def parse_pole(value: float | str | list[float]) -> list[complex]:
    """One spec pole entry -> list of complex poles (a complex one brings its conjugate)."""
    if isinstance(value, list):
        if len(value) != 2:
            raise ValueError(f"a pole as a list must be [re, im], got {value!r}")
        z = complex(float(value[0]), float(value[1]))
    elif isinstance(value, str):
        txt = value.replace(" ", "").replace("i", "j")
        if "±" in txt or "+-" in txt:
            txt = txt.replace("+-", "±")
            re_s, im_s = txt.split("±", 1)
            try:
                z = complex(float(re_s or 0), float(im_s.rstrip("j") or 1))
            except ValueError:
                raise ValueError(f"cannot read the pole {value!r}; write e.g. '-20±10j'") \
                    from None
        else:
            try:
                z = complex(txt)
            except ValueError:
                raise ValueError(f"cannot read the pole {value!r}; write e.g. -40, "
                                 "'-20+10j' or [-20, 10]") from None
    else:
        z = complex(float(value), 0.0)
    if not (math.isfinite(z.real) and math.isfinite(z.imag)):
        raise ValueError(f"pole {value!r} is not finite")
    if z.imag == 0:
        return [complex(z.real, 0.0)]
    return [complex(z.real, abs(z.imag)), complex(z.real, -abs(z.imag))]


def matrix_field(smap: SourceMap, path: SpecPath, value: Any,
                 shape: tuple[int | None, int | None], what: str) -> FloatArray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise smap.error(path, f"{what} must be a number or a list of numbers") from None
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    if shape[1] == 1 and arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    if shape[0] == 1 and arr.ndim == 1 and shape[1] != 1:
        arr = arr.reshape(1, -1)
    if arr.ndim == 1 and shape == (1, 1) and arr.size == 1:
        arr = arr.reshape(1, 1)
    want_rows = shape[0] if shape[0] is not None else arr.shape[0]
    want_cols = shape[1] if shape[1] is not None else (arr.shape[1] if arr.ndim == 2 else 1)
    if arr.ndim != 2 or arr.shape != (want_rows, want_cols):
        raise smap.error(path, f"{what} must be {want_rows}×{want_cols}, got shape "
                         f"{'×'.join(map(str, arr.shape))}")
    if not np.all(np.isfinite(arr)):
        raise smap.error(path, f"{what} has a non-finite entry")
    return arr


def compensator_from_spec(
        spec: Spec) -> tuple[FloatArray, FloatArray, FloatArray | None, str]:
    """(A_c, B_c, C_c or None, realisation) from the spec's compensator field."""
    smap = source_map(spec)
    comp = spec.controller.compensator
    path: SpecPath = ("controller", "compensator")
    if comp == "none":
        return np.zeros((0, 0)), np.zeros((0, 1)), None, "as_given"
    if comp == "integral":
        # the other fields default through Field(None, ...), which mypy does not see
        # without the pydantic plugin
        comp = Compensator(type="integral")  # type: ignore[call-arg]
    if comp.type == "integral":
        for key in ("A_c", "B_c", "C_c"):
            if getattr(comp, key) is not None:
                raise smap.error(path + (key,), "an integral compensator has A_c = 0, "
                                 f"B_c = 1; do not give {key} (use type: explicit)")
        C = None if comp.k_I is None else np.array([[comp.k_I]])
        realisation: str = (comp.realisation if "realisation" in comp.model_fields_set
                            else "auto")
        return np.zeros((1, 1)), np.ones((1, 1)), C, realisation
    if comp.k_I is not None:
        raise smap.error(path + ("k_I",), "k_I belongs to type: integral")
    if comp.A_c is None or comp.B_c is None:
        raise smap.error(path, "an explicit compensator needs A_c and B_c")
    A = matrix_field(smap, path + ("A_c",), comp.A_c, (None, None), "A_c")
    nc = A.shape[0]
    if A.shape != (nc, nc):
        raise smap.error(path + ("A_c",), f"A_c must be square, got {A.shape[0]}×{A.shape[1]}")
    if nc > 4:
        raise smap.error(path + ("A_c",), f"at most 4 compensator states, got {nc}")
    B = matrix_field(smap, path + ("B_c",), comp.B_c, (nc, 1), "B_c")
    C = None if comp.C_c is None else matrix_field(smap, path + ("C_c",), comp.C_c, (1, nc), "C_c")
    if linear.ctrb_rank(A, B) < nc:
        raise smap.error(path, "(A_c, B_c) is not controllable; [24] needs a controllable "
                         "and observable compensator")
    default = "as_given" if C is not None else "auto"
    realisation = comp.realisation if "realisation" in comp.model_fields_set else default
    return A, B, C, realisation


def gains_from_spec(spec: Spec, n: int, A_c: FloatArray, B_c: FloatArray,
                    C_c: FloatArray | None) -> tuple[FloatArray, ComplexArray]:
    """K = [C_c, l] from the poles or the explicit l (with the checks of [26])."""
    smap = source_map(spec)
    c = spec.controller
    nc = A_c.shape[0]
    m = nc + n - 1
    if c.poles is not None and c.l is not None:
        raise smap.error(("controller", "l"), "give either poles or l, not both")
    if c.poles is not None:
        if C_c is not None:
            raise smap.error(("controller", "compensator"), "C_c (or k_I) is computed from "
                             "the poles; remove it, or give l instead of poles")
        poles: list[complex] = []
        for i, entry in enumerate(c.poles):
            try:
                poles += parse_pole(entry)
            except ValueError as exc:
                raise smap.error(("controller", "poles", i), str(exc)) from None
        if len(poles) != m:
            raise smap.error(("controller", "poles"), f"G_ξ has n − 1 + n_c = {m} poles "
                             f"(n = {n}, n_c = {nc}) but {len(poles)} are given "
                             "(a complex pole brings its conjugate)")
        for z in poles:
            if not z.real < 0:
                shown = f"{z.real:g}" if z.imag == 0 else f"{z:g}"
                raise smap.error(("controller", "poles"), f"pole {shown} is not in the open "
                                 "left half-plane: G_ξ must be stable (A_ξ Hurwitz)")
        if m == 0:
            return np.zeros(0), np.zeros(0, dtype=complex)
        try:
            K = linear.place(n, A_c, B_c, poles)
        except linear.SlidingError as exc:
            raise smap.error(("controller", exc.field), str(exc)) from None
        return K, np.array(poles)
    if c.l is None and m > 0:
        raise smap.error(("controller",), f"give the poles of G_ξ ({m} of them) or the "
                         "sliding gains l")
    l = np.array(c.l or [], dtype=float)
    if l.size != n - 1:
        raise smap.error(("controller", "l"), f"expected n − 1 = {n - 1} gains l_1..l_{n-1}, "
                         f"got {l.size}")
    if nc and C_c is None:
        raise smap.error(("controller", "compensator"), "with explicit l the compensator "
                         "needs C_c (or k_I for type integral)")
    # C_c is not None when nc > 0 (checked just above)
    K = np.concatenate([np.ravel(cast("FloatArray", C_c)) if nc else np.zeros(0), l])
    return K, np.zeros(0, dtype=complex)


def q_from_spec(spec: Spec, m: int) -> FloatArray | None:
    smap = source_map(spec)
    q = spec.controller.Q_xi
    path: SpecPath = ("controller", "Q_xi")
    if isinstance(q, str):
        return None
    arr = np.array(q, dtype=float)
    if arr.ndim == 0:
        Q = float(arr) * np.eye(m)
    elif arr.ndim == 1:
        if arr.size != m:
            raise smap.error(path, f"a diagonal Q_ξ needs {m} entries (dimension of x_ξ), "
                             f"got {arr.size}")
        Q = np.diag(arr)
    else:
        if arr.shape != (m, m):
            raise smap.error(path, f"Q_ξ must be {m}×{m} (dimension of x_ξ = n_c + n − 1), "
                             f"got {arr.shape[0]}×{arr.shape[1]}")
        Q = arr
    if m and (not np.allclose(Q, Q.T, rtol=0, atol=1e-12 * max(1, np.abs(Q).max()))
              or np.linalg.eigvalsh(0.5 * (Q + Q.T)).min() <= 0):
        raise smap.error(path, "Q_ξ must be symmetric positive definite (its smallest "
                         f"eigenvalue is {np.linalg.eigvalsh(0.5 * (Q + Q.T)).min():.3g})")
    symmetric: FloatArray = 0.5 * (Q + Q.T)
    return symmetric


def auto_q(n: int, A_c: FloatArray, B_c: FloatArray, C_c: FloatArray, l: FloatArray,
           delta_x_max: float, spec: Spec) -> FloatArray:
    """Q_ξ = q·I with q minimising δ_x²/(2k_0) + ‖B_ξᵀP_ξ‖ (k_0 = q/2).

    Both terms are gains the controller applies; P_ξ scales with q, so the sum
    δ_x²/q + q‖B_ξᵀP_1‖ is smallest at q = δ_x/√‖B_ξᵀP_1‖. With δ_x = 0 the
    cross gain is set equal to k_ξ. λ_V does not depend on q.
    """
    m = A_c.shape[0] + n - 1
    base = linear.assemble(n, A_c, B_c, C_c, l, np.eye(m), 0.5)
    cross = float(np.linalg.norm(base.BtP))
    c = spec.controller
    dx = delta_x_max
    if c.k0 != "auto":
        floor = 2.0 * float(c.k0)
    else:
        floor = 0.0
    if not (0 < cross < math.inf):
        refuse_ill_conditioned_p(spec, np.eye(m), f"degenerate (‖B_ξᵀP_ξ‖ = {cross:.4g} "
                                 "for Q_ξ = I)")
    q = dx / math.sqrt(cross) if dx > 0 else c.k_xi / cross
    return max(q, floor * 1.0000001) * np.eye(m)


def refuse_ill_conditioned_p(spec: Spec, Q: FloatArray, what: str) -> None:
    """Refuse a P_ξ of [30] that double precision cannot represent, naming the knob.

    The field is Q_xi when the spec gives a Q_ξ of extreme magnitude, else the poles (or l).
    """
    c = spec.controller
    q_abs = np.abs(Q[Q != 0]) if np.any(Q != 0) else np.ones(1)
    extreme_q = c.Q_xi != "auto" and not 1e-100 < q_abs.min() <= q_abs.max() < 1e100
    field = "Q_xi" if extreme_q else ("l" if c.l is not None else "poles")
    raise source_map(spec).error(("controller", field),
                                 f"P_ξ solving A_ξᵀP_ξ + P_ξA_ξ = −Q_ξ [30] is {what} in double "
                                 "precision: choose poles (or l) and Q_ξ of moderate magnitude "
                                 "and spread")
