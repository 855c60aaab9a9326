"""One candidate of the search: its design and its margins (each a log-ratio, ≥ 0 when met).

The knob-independent part of the design (model, automatic δ_φ, domain checks, reference
peaks: :mod:`dcarc_gen.design.fixed_part`) and the range of α_a over Ω_θ are computed
once per spec (:class:`Context`); each candidate then costs one coarse design, whose
gain maxima are proved with a small interval budget (sound, looser), the winners are
re-designed with the full budget (:func:`dcarc_gen.tune.search.tune`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import cast

import casadi as ca
import numpy as np

from dcarc_gen.design import sampled_check as sampled
from dcarc_gen.design.adaptation import Adaptation
from dcarc_gen.design.envelope import within_envelope_feedforward
from dcarc_gen.design.fixed_part import FixedPart, fixed_part
from dcarc_gen.design.options import DesignOptions
from dcarc_gen.design.pipeline import Design
from dcarc_gen.design.pipeline import design as make_design
from dcarc_gen.errors import DcarcError
from dcarc_gen.spec.schema import Spec
from dcarc_gen.tune import knobs

FAIL = -20.0  # margin of a design that cannot be built
GAIN_T_LIMIT = 0.5     # the searched designs keep (total gain)·T at most this
SAMPLED_DECAY = 0.5    # the sampled loop decays at least this × the designed rate
ADAPT_FRACTION = 1.0   # γ·D/gain ≥ this: θ̂ removes ≈ 1 − e^−1 ≈ 63 % of its error in D
SEARCH_OPTIONS = DesignOptions.coarse()  # candidates are designed on coarse grids


@dataclass
class Candidate:
    """A point of the search, its margins and the numbers the report shows."""

    x: np.ndarray
    margins: dict[str, float]
    e1: float
    gain: float          # max loop gain (ξ, and z_u with input dynamics; ÷ θ_0,min)
    lambda_V: float
    notes: list = field(default_factory=list)

    @property
    def worst(self) -> float:
        return min(self.margins.values())

    @property
    def binding(self) -> str:
        return min(self.margins, key=self.margins.__getitem__)


@dataclass
class Context:
    """What every candidate of one spec shares."""

    spec: Spec
    space: knobs.Space
    fixed: FixedPart
    feedforward: tuple[float, float]
    duration: float          # the longest verification run [s] (adaptation estimate)
    initial_error: float = 0.0          # e_1(0) of the worst-case runs
    room: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """Per state: the smallest distance of x_d,i(t) to the domain's edges over the window."""


def verification_duration(spec: Spec) -> float:
    """The longest scenario of the spec (2 s, the default nominal run, without any)."""
    return max([sc.duration for sc in spec.scenarios or []] or [2.0])


def reference_room(spec: Spec, fx: FixedPart, samples: int = 2001) -> tuple[np.ndarray, float]:
    """(room_i, x_d,1(0)): the smallest distance of x_d,i to the domain edges over the
    window (over an envelope: of its bounds), and where x_1's reference starts."""
    n = spec.n
    names = list(fx.model.state_names)
    if fx.model.envelope is not None or spec.reference_envelope is not None:
        # fx.model.envelope is set from spec.reference_envelope: both or neither
        env = cast("list[tuple[float, float]]", spec.reference_envelope)
        lo_d = np.array([env[i][0] for i in range(n)], float)
        hi_d = np.array([env[i][1] for i in range(n)], float)
        x10 = 0.5 * (lo_d[0] + hi_d[0])
    else:
        f = ca.Function("xd", [fx.model.t], [ca.vertcat(*fx.model.yd[:n])])
        ts = np.linspace(*spec.time_window(), samples)
        xd = np.array(f.map(ts.size)(ca.DM(ts).T), float).reshape(n, ts.size)
        lo_d, hi_d, x10 = xd.min(axis=1), xd.max(axis=1), float(xd[0, 0])
    lo = np.array([spec.domain[s][0] for s in names[:n]], float)
    hi = np.array([spec.domain[s][1] for s in names[:n]], float)
    return np.maximum(np.minimum(hi - hi_d, lo_d - lo), 0.0), x10


def initial_error_of(spec: Spec, room1: float, x10: float, requested: float | None) -> float:
    """The worst-case e_1(0) (:func:`dcarc_gen.tune.verify.worst_initial_error`)."""
    lo, hi = (float(v) for v in spec.domain[cast("list[str]", spec.plant.states)[0]])
    e0 = requested if requested is not None else max(
        [0.02 * (hi - lo)] + [sc.initial_error for sc in spec.scenarios or []])
    return float(min(e0, max(0.5 * min(hi - x10, x10 - lo), 0.0)))


def context(spec: Spec, options: DesignOptions = SEARCH_OPTIONS,
            initial_error: float | None = None) -> Context:
    """Compute the shared part of ``spec``'s candidates (raises as the design does)."""
    fx = fixed_part(spec, options)
    adapt = Adaptation.from_spec(spec, spec.controller.law)
    if fx.model.envelope is not None:
        ff = within_envelope_feedforward(fx.model, adapt, spec.time_window())
    else:
        ff = sampled.feedforward_range(spec, fx.model, adapt,
                                       DesignOptions().feedforward_samples)
    room, x10 = reference_room(spec, fx)
    return Context(spec, knobs.space(spec, fx), fx, (float(ff[0]), float(ff[1])),
                   verification_duration(spec),
                   initial_error_of(spec, float(room[0]), x10, initial_error), room)


TRANSIENT_POINTS = 400   # time points of the linear transient (closed form, expm steps)


def _expm(A: np.ndarray) -> np.ndarray:
    """e^A by scaling and squaring of a degree-12 Taylor series (small A: cheaper than
    scipy's Padé for the few-state loops here, to double precision)."""
    norm = float(np.max(np.sum(np.abs(A), axis=1))) if A.size else 0.0
    s = max(0, int(math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0)
    B = A / 2.0 ** s
    E = np.eye(A.shape[0])
    term = np.eye(A.shape[0])
    for k in range(1, 13):
        term = term @ B / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def linear_transient(d: Design, gain: float, e0: float) -> tuple[np.ndarray, float]:
    """Peaks of |e_i| and of |ė_n| (the feedback part of u) after e_1(0) = e0, in the
    linear loop of theory §3: ẋ_ξ = A_ξ x_ξ + B_ξ ξ, ξ̇ = −g ξ, e = C_e [x_ξ; ξ], with
    x_c(0) of [27] (ξ(0) = 0 with a compensator) and the largest loop gain g."""
    lin = d.lin
    n, m = d.n, lin.m
    M = np.zeros((m + 1, m + 1))
    if m:
        M[:m, :m], M[:m, m] = lin.A_xi, lin.B_xi.ravel()
    M[m, m] = -gain
    e_init = np.zeros(n)
    e_init[0] = e0
    xc0 = np.zeros(lin.n_c)
    if lin.n_c:
        Cc = lin.C_c.ravel()
        xc0 = -Cc / float(Cc @ Cc) * float(lin.L_xi @ e_init)
    xi0 = float(lin.L_xi @ e_init) + (float(lin.C_c.ravel() @ xc0) if lin.n_c else 0.0)
    z = np.concatenate([xc0, e_init[: n - 1], [xi0]])
    slow = max(min(gain, sampled.slowest_rate(d.spec, lin)), 1e-9)
    horizon = min(8.0 / slow, d.spec.time_window()[1] - d.spec.time_window()[0])
    step = _expm(M * horizon / TRANSIENT_POINTS)
    Z = np.empty((TRANSIENT_POINTS + 1, m + 1))
    Z[0] = z
    for k in range(TRANSIENT_POINTS):
        Z[k + 1] = step @ Z[k]
    E = Z @ lin.C_e.T
    dE = (Z @ M.T) @ lin.C_e[n - 1]
    return np.max(np.abs(E), axis=0), float(np.max(np.abs(dE)))


def loop_numbers(d: Design) -> tuple[float, float, float, float]:
    """(max loop gain ÷ θ_0,min, max gain·T, worst ρ at the largest gain, min gain) over
    every stage."""
    gain = d.gains.gain_total[1] * d.stages[0].gain_scale
    low = d.gains.gain_total[0] * d.stages[0].gain_scale
    rho, gT = d.gains.rho_at_max, d.gains.gain_T
    for stage in d.stages[1:]:
        assert stage.gains is not None
        gain = max(gain, stage.gains.gain_total[1] * stage.gain_scale)
        low = max(low, stage.gains.gain_total[0] * stage.gain_scale)
        gT = max(gT, stage.gains.gain_T)
        rho = max(rho, stage.gains.rho_at_max)
    return gain, gT, rho, low


def margins_of(d: Design, ctx: Context, x, accuracy: float, rate: float | None,
               u_max: float | None) -> tuple[dict, list[str]]:
    """The margins of a design and notes (e.g. an adaptation too slow to matter)."""
    T = ctx.spec.controller.sample_time
    gain, gT, rho, _ = loop_numbers(d)
    margins = {"accuracy": math.log(accuracy / d.e1_final_bound),
               "gain_T": math.log(GAIN_T_LIMIT / max(gT, 1e-300))}
    slow = sampled.slowest_rate(d.spec, d.lin)
    dec = sampled.decay_rate(rho, T)
    margins["sampled"] = math.log(max(dec, 1e-300) / (SAMPLED_DECAY * slow)) if rho < 1 \
        else FAIL
    if rate is not None:
        margins["rate"] = math.log(d.lambda_V / rate)
    peaks, du = linear_transient(d, gain, ctx.initial_error) if ctx.initial_error > 0 else (
        np.zeros(d.n), 0.0)
    if ctx.initial_error > 0:   # the worst-case start must stay inside the domain
        ratios = [r / p for r, p in zip(ctx.room, peaks) if p > 0]
        margins["domain"] = math.log(max(min(ratios), 1e-300)) if ratios else 0.0
    if u_max is not None:
        if d.spec.controller.robust_term == "tanh":   # |α_s2| ≤ h: only k_s1 acts linearly
            du = du * d.gains.gain[1] / max(gain, 1e-300) + d.gains.h[1]
        lo, hi = ctx.feedforward
        margins["u_max"] = math.log(u_max / max(max(abs(lo), abs(hi)) + du, 1e-300))
    for stage in d.stages:              # a constant k_s1/k_su must dominate [34]/[55]
        if stage.gain_given is not None and stage.gains is not None:
            # on the grid: the coarse proof budget is too loose to decide; the finalists'
            # full design proves it (or is rejected as not CERTIFIED)
            need = stage.gains.required[1]
            margins[stage.gain_name] = (math.log(stage.gain_given / need)
                                        if 0 < need < math.inf else FAIL)
    notes = []
    v = ctx.space.values(x)
    if "gamma" in v:
        # θ̃' ≈ −Γφφᵀθ̃/gain with ξ ≈ −φᵀθ̃/gain: a rate γ/gain for every parameter
        need = ADAPT_FRACTION * gain / ctx.duration   # at the largest gain: conservative
        reach = 10.0 ** ctx.space.axes[ctx.space.names.index("gamma")].hi
        if reach >= need:
            margins["adaptation"] = math.log(v["gamma"] / need)
        else:
            notes.append(f"adaptation too slow to matter: θ̂ would need γ ≥ {need:.3g} to "
                         f"move within {ctx.duration:g} s against a loop gain of "
                         f"{gain:.3g}, but ω_a·T ≤ "
                         f"{knobs.ADAPT_T:g} allows γ ≤ {reach:.3g}; the robust term does "
                         "the work (a longer run, a shorter T or a larger ε lets it act)")
    return margins, notes


def evaluate_in(ctx: Context, x, accuracy: float, rate: float | None, u_max: float | None,
                options: DesignOptions = SEARCH_OPTIONS) -> Candidate:
    """Design point ``x`` (coarse, shared fixed part) and compute its margins."""
    try:
        cand, q_scale = knobs.candidate(ctx.spec, ctx.space, x)
        d = make_design(cand, _with_q(options, q_scale), ctx.fixed)
    except DcarcError:
        return Candidate(np.array(x), {"design": FAIL}, math.inf, math.inf, 0.0)
    margins, notes = margins_of(d, ctx, x, accuracy, rate, u_max)
    return Candidate(np.array(x), margins, d.e1_final_bound, loop_numbers(d)[0], d.lambda_V,
                     notes)


def _with_q(options: DesignOptions, q_scale: float) -> DesignOptions:
    from dataclasses import replace

    return options if q_scale == 1.0 else replace(options, q_scale=q_scale)


@dataclass(frozen=True)
class _Evaluate:
    """``evaluate`` with the search's fixed arguments: a picklable one-argument function
    (a cluster worker builds the spec's :class:`Context` once, on its first call)."""

    spec: Spec
    accuracy: float
    rate: float | None
    u_max: float | None
    initial_error: float | None = None

    def __call__(self, x) -> Candidate:
        ctx = self.__dict__.get("_ctx")
        if ctx is None:
            ctx = context(self.spec, initial_error=self.initial_error)
            object.__setattr__(self, "_ctx", ctx)
        return evaluate_in(ctx, x, self.accuracy, self.rate, self.u_max)

    def __getstate__(self) -> dict:
        """Pickled without the context (CasADi expressions): a worker builds its own."""
        return {k: v for k, v in self.__dict__.items() if k != "_ctx"}

    def __setstate__(self, state: dict) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)


def evaluate(spec: Spec, x, accuracy, rate, u_max,
             options: DesignOptions = SEARCH_OPTIONS) -> Candidate:
    """One candidate of ``spec`` (builds the shared part: prefer :func:`evaluate_in`)."""
    return evaluate_in(context(spec), x, accuracy, rate, u_max, options)
