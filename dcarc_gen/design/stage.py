"""The typed shape every stage of the law has (theory §3 and theory §4).

A DCARC design is a chain of stages: the normal-form stage drives ξ [25] to
zero with the gain k_s1 of [34]; with input dynamics a backstepping stage
drives z_u = u − α [46] to zero with k_su of [55]. Each stage is a
:class:`LawStage`: the CasADi functions of the controller up to it, the
expressions of its gains over the domain, λ_V and ε_V of its theorem, and a
sampled-loop check. The gain report, certificate, warnings and refusal of
:mod:`dcarc_gen.design.sampled_check` are written once and applied to any
stage.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import casadi as ca

from dcarc_gen.design.options import GridOptions


@dataclass(frozen=True)
class LoopCheck:
    """Spectral radii of the sampled loop over the stage's gain range.

    ``gain_bearable`` is the largest total gain the sampled linear loop bears
    (nan when the check does not sweep the gain, as the frozen-time
    linearisation of the backstepping stage does not).
    """

    rho_at_min: float
    rho_at_max: float
    rho_worst: float
    gain_bearable: float = float("nan")
    swept: bool = False


@dataclass(frozen=True)
class GainReport:
    """Ranges over the domain grid of one stage's gains, and the sampled-loop numbers.

    Attributes
    ----------
    gain, required : (min, max)
        The gain the law uses (k_s1 or k_su) and the right-hand side of its
        condition ([34] or [55]).
    h : (min, max)
        The robust bound (h of [14]/[36] or h_u of [52]).
    gain_total : (min, max)
        Total feedback gain on the stage's error: gain + slope of the robust term
        (+ the adaptation's gain through v_s3 for z_u).
    gain_T : float
        max gain_total × T (× the stage's ``gain_scale``).
    samples : int
        Grid points the ranges were taken over.
    grid : str
        The grid, for labels (``41×41 states × 64 times``).
    rho_at_min, rho_at_max, rho_worst, gain_bearable, swept
        The stage's :class:`LoopCheck`.
    required_upper, h_upper, gain_total_upper, gain_T_upper : float
        Proved upper bounds of the maxima over the whole domain × time window
        (interval branch and bound; ≥ the sampled maxima, inf when unbounded).
    condition : str
        How the condition ([34] or [55]) was settled: ``by construction`` (automatic
        gain), ``proved``, ``refuted`` or ``undecided`` (interval branch and bound).
    condition_at : dict
        Where the condition fails (refuted) or could not be decided.
    proof_boxes : int
        Interval boxes the bounds and the proof used.
    breakdown : tuple of (label, knob, value)
        The total gain split into its terms where it is largest on the grid.
    """

    gain: tuple[float, float]
    required: tuple[float, float]
    h: tuple[float, float]
    gain_total: tuple[float, float]
    gain_T: float
    samples: int
    rho_at_min: float
    rho_at_max: float
    rho_worst: float
    gain_bearable: float
    swept: bool
    grid: str = ""
    required_upper: float = float("nan")
    h_upper: float = float("nan")
    gain_total_upper: float = float("nan")
    gain_T_upper: float = float("nan")
    condition: str = "by construction"
    condition_at: dict[str, float] = field(default_factory=dict)
    proof_boxes: int = 0
    breakdown: tuple[tuple[str, str, float], ...] = ()

    @property
    def dominant(self) -> tuple[str, str, float]:
        """The term of ``breakdown`` with the largest share: (label, knob, share)."""
        total = sum(v for _, _, v in self.breakdown) or 1.0
        label, knob, v = max(self.breakdown, key=lambda b: b[2])
        return label, knob, v / total

    def breakdown_text(self) -> str:
        """``61.9 k_s1 (20 %) + 251 robust term h²/(4ε) (80 %)``."""
        total = sum(v for _, _, v in self.breakdown) or 1.0
        return " + ".join(f"{v:.4g} {label} ({100 * v / total:.0f} %)"
                          for label, _, v in self.breakdown)


@dataclass
class LawStage:
    """One stage of the law (the ξ stage of [33] or the z_u stage of [46]).

    Attributes
    ----------
    error : str
        The error this stage drives to zero: ``"ξ"`` or ``"z_u"``.
    gain_name, condition, theorem : str
        ``"k_s1", "[34]", "Theorem 3"`` or ``"k_su", "[55]", "Theorem 4"``.
    auto_rule : str
        What an automatic gain is set to (the right-hand side of the condition).
    gain_path : tuple
        Spec field of an explicit gain.
    gain_given : float or None
        The explicit gain, None when ``auto``.
    functions : dict of casadi.Function
        ``control`` (the controller up to this stage), ``xc0`` and the
        stage's extras (``control_tab`` for ξ, ``alpha`` for z_u).
    grid_function : casadi.Function
        ``(t, z) -> (gain, required, h, gain_total, term_2, …)`` on the reference, z
        the measured state (x, or x and u); the terms after ``gain_total`` are the
        parts of the total gain other than ``gain`` itself.
    terms : tuple of (label, knob)
        The parts of the total gain (the gain first), with the spec field that
        scales each (named in refusals and the report).
    grid_axes : tuple of str
        Domain names of the entries of z.
    lambda_V, epsilon_V : float
        Decay rate and ε of the stage's theorem ([38] or [56]).
    loop_check : callable
        ``(g_lo, g_hi) -> LoopCheck`` for the sampled loop.
    grid : GridOptions
        The domain grid the stage's gains are evaluated on.
    hint_auto, hint_given : str
        What a refusal suggests with an automatic or an explicit gain.
    show_required : bool
        Name the condition's range in a refusal even for an automatic gain (the
        right-hand side of [55] is what makes a backstepping design impractical).
    info : dict
        Stage-specific numbers for the report (ε_u, g_u, d_2, d_ξ, δ_φu, nodes).
    gain_scale, gain_scale_text : float, str
        The loop gain is the total gain times ``gain_scale`` (1/θ_0,min with an unknown
        inertia, theory §10), named ``gain_scale_text`` (``" / M_min"``) in messages.
    gains : GainReport or None
        Filled in by :func:`dcarc_gen.design.sampled_check.gain_report`.
    """

    error: str
    gain_name: str
    condition: str
    theorem: str
    auto_rule: str
    gain_path: tuple[str, ...]
    gain_given: float | None
    functions: dict[str, ca.Function]
    grid_function: ca.Function
    grid_axes: tuple[str, ...]
    lambda_V: float
    epsilon_V: float
    loop_check: Callable[[float, float], LoopCheck]
    hint_auto: str
    hint_given: str
    grid: GridOptions = field(default_factory=GridOptions)
    terms: tuple[tuple[str, str], ...] = ()
    show_required: bool = False
    info: dict[str, Any] = field(default_factory=dict)
    gain_scale: float = 1.0
    gain_scale_text: str = ""
    gains: GainReport | None = None
