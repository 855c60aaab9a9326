"""The API's :class:`Design`: the numbers of the design report as attributes.

It wraps the pipeline's design (:class:`dcarc_gen.design.Design`, ``.core``), which the
code generator and the verifier consume, and keeps the text of the spec it came from (the
generated folder holds a copy with its SHA-256).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import control

    from dcarc_gen.design.pipeline import Design as CoreDesign
    from dcarc_gen.spec.schema import Spec


@dataclass(frozen=True, eq=False)
class Design:
    """A DCARC (or ARC/DRC) design: what ``dcarc-gen check`` reports, as attributes.

    Made by :func:`dcarc_gen.design`; the names follow the keys of ``check --json``
    (``docs/design-report.md``), matrices and vectors as numpy arrays. Bracketed
    numbers are the paper's equation numbers.

    Attributes
    ----------
    name, law : str
        The spec's name; ``"dcarc"``, ``"arc"`` or ``"drc"``.
    n, n_c, n_p, nx, nyd : int
        Plant order, compensator order, parameters; the controller's measured inputs
        (x, and u with input dynamics) and reference derivatives (y_d … y_d^(n), one
        more with input dynamics).
    parameters, states : tuple of str
        Parameter and state names, in the order of θ and x.
    sample_time : float
        T [s].
    theta_min, theta_max, theta0, gamma : ndarray
        Ω_θ, θ̂(0) and the diagonal of Γ.
    L_xi, A_c, B_c, C_c, A_xi, B_xi, C_xi, C_e, Q_xi, P_xi : ndarray
        The linear part: [25], [24], [29], [31], [30].
    poles : ndarray of complex
        The achieved poles of G_ξ [26] (eigenvalues of A_ξ), sorted.
    k0, k_xi, epsilon : float
        k_0 and k_ξ of [34], ε of [35].
    lambda_V, epsilon_V, final_bound, e1_final_bound : float
        Theorem 3 [38] (Theorem 4 [56] with input dynamics): the rate, ε_V, the bound
        V tends to (ε_V/λ_V) and the guaranteed final |e_1|.
    k_s1, k_s1_required : tuple of float
        (min, max) over the domain of the gain used and of the one [34] requires.
    total_gain_T : float
        (total gain on ξ)·T at its largest on the grid (the sampled-loop check).
    total_gain_T_proved : float
        Its proved upper bound over the whole domain.
    certified : bool
        Whether the theorem is proved for the whole domain (interval branch and bound).
    certificate, warnings, notes : tuple of str
        Why it is (not) certified; the report's warnings; notes on the spec that are
        not the design's (e.g. a sample time that looks like milliseconds).
    inertia, reference_envelope, ... : JSON data
        Every other key of ``check --json`` (e.g. the unknown inertia's block, the
        envelope's bounds; None where the spec has none), as the JSON holds it.
    spec : Spec
        The validated spec.
    core : dcarc_gen.design.Design
        The pipeline's design (for :mod:`dcarc_gen.codegen` and :mod:`dcarc_gen.verify`).

    Examples
    --------
    >>> import dcarc_gen
    >>> d = dcarc_gen.design("third_order_integral")   # n = 3 with integral action
    >>> d.n, d.n_c, d.A_xi.shape
    (3, 1, (3, 3))
    >>> bool(abs(d.final_bound - d.epsilon_V / d.lambda_V) < 1e-12)   # V → ε_V/λ_V [38]
    True
    >>> d.k_s1[0] == d.k_s1[1]                 # k_s1 of [34]: one number over the domain
    True
    """

    core: CoreDesign = field(repr=False)
    spec_text: bytes = field(repr=False)
    notes: tuple[str, ...] = ()

    @property
    def spec(self) -> Spec:
        return self.core.spec

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON-ready data: exactly what ``dcarc-gen check --json`` prints."""
        from dcarc_gen.design.report import design_json

        return design_json(self.core)

    def report(self) -> str:
        """The readable report: exactly what ``dcarc-gen check`` prints."""
        from dcarc_gen.design.report import design_text

        return design_text(self.core)

    def sliding_tf(self) -> control.TransferFunction:
        """G_ξ(s) of [26], e_1(s) = G_ξ(s) ξ(s), as a python-control transfer function.

        Needs the ``control`` extra (``pip install 'dcarc-gen[control]'``).
        """
        from dcarc_gen.api.interop import sliding_tf

        return sliding_tf(self)

    def __getattr__(self, name: str) -> Any:
        if name in _FROM_CORE:
            return _FROM_CORE[name](self.core)
        if not name.startswith("_") and name not in ("core", "spec_text", "notes"):
            data = self.to_dict()
            if name in data:   # every other key of check --json, as JSON data
                return data[name]
        raise AttributeError(f"'Design' object has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(_FROM_CORE) | set(self.to_dict()))

    def __repr__(self) -> str:
        verdict = "CERTIFIED" if self.certified else "NOT CERTIFIED"
        return (f"<Design {self.name}: {self.law}, n = {self.n}, T = {self.sample_time:g} s, "
                f"|e_1(∞)| ≤ {self.e1_final_bound:.4g}, {verdict}>")


def _array(value: Any) -> np.ndarray:
    return np.array(value, dtype=float)


def _sorted_poles(d: CoreDesign) -> np.ndarray:
    return np.array(sorted((complex(z) for z in d.lin.poles), key=lambda z: (z.real, z.imag)),
                    dtype=complex)


def _lin_array(k: str) -> Callable[[Any], np.ndarray]:
    """The matrix ``k`` of a design's linear part, as an array."""
    return lambda d: _array(getattr(d.lin, k))


_FROM_CORE: dict[str, Callable[[Any], Any]] = {
    "name": lambda d: d.name, "law": lambda d: d.law, "n": lambda d: d.n,
    "n_c": lambda d: d.n_c, "n_p": lambda d: d.n_p, "nx": lambda d: d.nx,
    "nyd": lambda d: d.nyd,
    "parameters": lambda d: tuple(d.param_names),
    "states": lambda d: tuple(d.model.state_names),
    "sample_time": lambda d: float(d.sample_time),
    "theta_min": lambda d: _array(d.theta_min), "theta_max": lambda d: _array(d.theta_max),
    "theta0": lambda d: _array(d.theta0), "gamma": lambda d: _array(d.adaptation.gamma),
    **{k: _lin_array(k) for k in
       ("L_xi", "A_c", "B_c", "C_c", "A_xi", "B_xi", "C_xi", "C_e", "Q_xi", "P_xi")},
    "poles": _sorted_poles,
    "k0": lambda d: float(d.lin.k0), "k_xi": lambda d: float(d.spec.controller.k_xi),
    "epsilon": lambda d: float(d.spec.controller.epsilon),
    "lambda_V": lambda d: float(d.lambda_V), "epsilon_V": lambda d: float(d.epsilon_V),
    "final_bound": lambda d: float(d.final_bound),
    "e1_final_bound": lambda d: float(d.e1_final_bound),
    "k_s1": lambda d: tuple(float(v) for v in d.gains.gain),
    "k_s1_required": lambda d: tuple(float(v) for v in d.gains.required),
    "total_gain_T": lambda d: float(d.gains.gain_T),
    "total_gain_T_proved": lambda d: float(d.gains.gain_T_upper),
    "certified": lambda d: bool(d.certified),
    "certificate": lambda d: tuple(d.certificate), "warnings": lambda d: tuple(d.warnings),
}
