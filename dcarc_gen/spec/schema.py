"""The plant spec: a pydantic v2 description of what the user wrote in YAML.

This module only checks the *shape* of the spec (types, ranges, names, sizes).
Expressions stay strings here; :mod:`dcarc_gen.design.model` parses them with
the whitelist of :mod:`dcarc_gen.spec.expressions`. Every error becomes a
:class:`~dcarc_gen.errors.SpecError` that names the field path and YAML line.

The format is documented in ``docs/spec-format.md``; ``dcarc-gen schema``
prints the JSON Schema generated from these models.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Any, Literal, Optional, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Tag,
    ValidationError,
    field_serializer,
    field_validator,
    model_validator,
)

from dcarc_gen.spec.envelope import envelope_problem
from dcarc_gen.spec.expressions import (
    CONSTANTS,
    FUNCTIONS,
    ExpressionError,
    misplaced,
    parse_expression,
    to_casadi,
)
from dcarc_gen.spec.inertia import Inertia
from dcarc_gen.spec.names import spec_name_problem, symbol_problem
from dcarc_gen.spec.scenario import Scenario, ScenarioContext, scenario_problem
from dcarc_gen.spec.validation import PathError, did_you_mean, first_error
from dcarc_gen.spec.yaml_source import SourceMap, load_yaml_file, load_yaml_text

MAX_ORDER = 8
MAX_PARAMETERS = 16
MAX_COMPENSATOR_STATES = 4
MAX_DOMAIN_MAGNITUDE = 1e9   # an operating domain is a bounded box

RESERVED = frozenset({"t"}) | frozenset(CONSTANTS) | frozenset(FUNCTIONS)
#: above this sample time a hint says that the unit is seconds (docs/spec-format.md)
PLAUSIBLE_SAMPLE_TIME = 1.0
#: a reference period must be a whole number N of samples, to within this share of N
PERIOD_SAMPLES_TOLERANCE = 1e-9
#: samples of one period on which y_d(t + P) = y_d(t) is checked (and its derivatives)
PERIOD_CHECK_SAMPLES = 4001
#: y_d^(k)(t + P) may differ from y_d^(k)(t) by this share of max |y_d^(k)| (rounding)
PERIOD_CHECK_RTOL = 1e-9

ExprText = Annotated[Union[str, float], Field(description="expression string, e.g. "
                                                "'-b*x2 - fc*tanh(x2/0.5)', or a number")]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True,
                              validate_default=True)


def _symbol_name(value: str, what: str, path: tuple | None = None) -> str:
    problem = symbol_problem(value, what, RESERVED)
    if problem is not None:
        raise PathError(path, problem) if path is not None else ValueError(problem)
    return value


class Parameter(_Model):
    """One unknown parameter θ_i with its box Ω_θ [2]."""

    min: float = Field(description="lower bound θ_min,i")
    max: float = Field(description="upper bound θ_max,i")
    initial: Optional[float] = Field(None, description="initial estimate θ̂_i(0) "
                                     "(default: middle of the box)")
    regressor: Optional[ExprText] = Field(None, description="φ_i(x, t), only when the "
                                          "dynamics are given per parameter")

    @model_validator(mode="after")
    def _box(self):
        if not self.min < self.max:
            raise ValueError(f"min ({self.min:g}) must be smaller than max ({self.max:g})")
        if self.initial is not None and not self.min <= self.initial <= self.max:
            raise ValueError(f"initial estimate {self.initial:g} lies outside "
                             f"[{self.min:g}, {self.max:g}]")
        return self

    @property
    def theta0(self) -> float:
        return self.initial if self.initial is not None else 0.5 * (self.min + self.max)


class InputDynamics(_Model):
    """First-order input dynamics [42]: u̇ = f_u0(x,u,t) + φ_u(x,u,t)ᵀθ + Δ_u + v.

    Paper §5, theory §4.
    """

    input: str = Field("v", description="name of the new input v (u becomes a measured state)")
    regressor: dict[str, ExprText] = Field(default_factory=dict, description="φ_u per "
                                           "parameter (expressions of x, u, t); missing ones are 0")
    known: ExprText = Field(0.0, description="f_u0(x, u, t), a known term (cancelled exactly)")
    delta: ExprText = Field(0.0, description="δ_u(x, u, t) ≥ |Δ_u| [43]")

    @field_validator("input")
    @classmethod
    def _v(cls, v):
        return _symbol_name(v, "input name", ("plant", "input_dynamics", "input"))


class Plant(_Model):
    """Normal-form plant [22]: ẋ_i = x_{i+1}, ẋ_n = f_0(x,t) + φ(x,t)ᵀθ + Δ(x,t) + u."""

    order: Optional[int] = Field(None, ge=1, le=MAX_ORDER, description="n; optional when "
                                 "states are listed")
    states: Optional[list[str]] = Field(None, description="state names x1..xn "
                                        "(x_{i+1} is the derivative of x_i); default x1..xn")
    input: str = Field("u", description="name of the control input")
    parameters: dict[str, Parameter] = Field(description="unknown parameters θ, in order")
    dynamics: Optional[ExprText] = Field(None, description="f(x, θ, t), the right-hand side "
                                         "of ẋ_n without Δ and u; must be linear in θ")
    known: Optional[ExprText] = Field(None, description="f_0(x, t), the θ-free known term, "
                                      "with per-parameter regressors only")
    delta: ExprText = Field(0.0, description="δ(x, t) ≥ |Δ(x, t)| [2]")
    input_dynamics: Optional[InputDynamics] = Field(None, description="first-order input "
                                                    "dynamics [42]: DCARC backstepping (theory §4)")
    inertia: Optional[Inertia] = Field(None, description="unknown inertia θ_0 of θ_0·ẋ_n = "
                                       "u + dynamics + Δ (theory §10)")

    @field_validator("states")
    @classmethod
    def _states(cls, v):
        if v is None:
            return v
        if not 1 <= len(v) <= MAX_ORDER:
            raise ValueError(f"expected 1 to {MAX_ORDER} state names, got {len(v)}")
        for i, s in enumerate(v):
            _symbol_name(s, "state name", ("plant", "states", i))
        if len(set(v)) != len(v):
            raise ValueError("state names must be distinct")
        return v

    @field_validator("input")
    @classmethod
    def _input(cls, v):
        return _symbol_name(v, "input name", ("plant", "input"))

    @field_validator("parameters")
    @classmethod
    def _params(cls, v):
        if not v:
            raise ValueError("at least one parameter is needed (the θ of [2])")
        if len(v) > MAX_PARAMETERS:
            raise ValueError(f"at most {MAX_PARAMETERS} parameters, got {len(v)}")
        for name in v:
            _symbol_name(name, "parameter name", ("plant", "parameters", name))
        return v

    @model_validator(mode="after")
    def _consistent(self):
        given = set(self.model_fields_set)  # before the defaults below are filled in
        if self.states is None and self.order is None:
            raise ValueError("give the plant order n or the list of state names")
        if self.states is None:
            self.states = [f"x{i + 1}" for i in range(self.order)]
        if self.order is None:
            self.order = len(self.states)
        if self.order != len(self.states):
            raise ValueError(f"order is {self.order} but {len(self.states)} state names "
                             "are listed")
        named = [(x, "a state", ("plant", "states", i)) for i, x in enumerate(self.states)]
        named += [(self.input, "the input", ("plant", "input"))]
        named += [(q, "a parameter", ("plant", "parameters", q)) for q in self.parameters]
        if self.inertia is not None:
            _check_inertia(self)
            named.append((self.inertia.name, "the inertia", ("plant", "inertia", "name")))
        if self.input_dynamics is not None:
            named.append((self.input_dynamics.input, "the new input",
                          ("plant", "input_dynamics", "input")))
            extra = [k for k in self.input_dynamics.regressor if k not in self.parameters]
            if extra:
                raise PathError(("plant", "input_dynamics", "regressor", extra[0]),
                                f"not a parameter (parameters: {', '.join(self.parameters)})"
                                + did_you_mean(extra[0], self.parameters))
        # a name the user did not write (input u, states x1..xn) is the first use:
        # the duplicate is reported where it is written
        named.sort(key=lambda item: item[2][1] in given)
        first: dict[str, str] = {}
        for name, kind, path in named:
            if name in first:
                raise PathError(path, f"name '{name}' is used twice: as {first[name]} and "
                                f"as {kind} (states, inputs and parameters need distinct "
                                "names)")
            first[name] = kind
        per_param = [p.regressor is not None for p in self.parameters.values()]
        if self.dynamics is not None and any(per_param):
            raise ValueError("give either 'dynamics' or a 'regressor' per parameter, not both")
        if self.dynamics is None:
            if not all(per_param):
                missing = [n for n, p in self.parameters.items() if p.regressor is None]
                raise ValueError("no 'dynamics' expression: then every parameter needs a "
                                 f"'regressor' (missing for {', '.join(missing)})")
        elif self.known is not None:
            raise ValueError("'known' goes with per-parameter regressors; with 'dynamics' "
                             "the θ-free part is extracted automatically")
        return self


Interval = Annotated[list[float], Field(min_length=2, max_length=2,
                                        description="[low, high]")]


class Compensator(_Model):
    """Dynamic compensator [24]: ẋ_c = A_c x_c + B_c e_1, y_c = C_c x_c."""

    type: Literal["integral", "explicit"] = "explicit"
    k_I: Optional[float] = Field(None, gt=0, description="integral gain (type integral, "
                                 "with explicit sliding gains l)")
    A_c: Optional[Any] = Field(None, description="n_c×n_c matrix (list of rows) or a number")
    B_c: Optional[Any] = Field(None, description="n_c column (list) or a number")
    C_c: Optional[Any] = Field(None, description="n_c row (list) or a number; computed from "
                               "the poles when omitted")
    realisation: Literal["auto", "as_given"] = Field(
        "auto", description="auto: rescale the compensator state to maximise λ_V and "
        "reduce the gain of [34] (same G_c(s)); as_given: use the matrices as written")


class Backstepping(_Model):
    """Design values of the DCARC backstepping step (theory §4, [51]–[55])."""

    epsilon_u: Optional[float] = Field(None, gt=0, description="ε_u of [51] (default ε)")
    g_u: Optional[float] = Field(None, gt=0, description="g_u > 0 of [55] (default k_ξ)")
    d2: Optional[float] = Field(None, gt=0, description="d_2 of [55], 0 < 2d_2 < λ_min(Q_ξ) − "
                                "k_0 (default a quarter of λ_min(Q_ξ) − k_0)")
    d_xi: Optional[float] = Field(None, gt=0, description="d_ξ of [55], 0 < d_ξ < k_ξ "
                                  "(default k_ξ/2)")
    delta_phi_u: Union[Literal["auto"], list[ExprText]] = Field(
        "auto", description="[δ_φu1, δ_φu2] of [44] (expressions of x, u, t) or auto (interval "
        "bounds over the domain, which must then include the input)")
    k_su: Union[Literal["auto"], float] = Field(
        "auto", description="auto: the gain of [55]; a number: a constant gain (then the "
        "Theorem 4 guarantee is checked, usually not certified)")
    robust_term: Optional[Literal["quadratic", "tanh"]] = Field(
        None, description="v_s2 form (default: the controller's robust_term)")


class Limits(_Model):
    """Thresholds of the sampled-data check on (total gain on ξ)·T."""

    warn_gain_T: float = Field(0.5, gt=0)
    max_gain_T: float = Field(2.0, gt=0)
    warn_pole_T: float = Field(0.1, gt=0, description="warn when |fastest pole|·T exceeds it")
    sensor_margin: float = Field(10.0, gt=0, description="the generated step refuses "
                                 "(status 5) measurements beyond the domain widened by this "
                                 "many widths, and references beyond this many times their "
                                 "largest value: sensor faults that would poison x_c and θ̂")
    sensor_rate_margin: Optional[float] = Field(
        10.0, gt=0, description="the generated step also refuses (status 5) a measurement "
        "that moved further since the last accepted one than this many times what the plant "
        "can move in that time (the domain's rates; null: no rate check)")
    enforce: bool = Field(True, description="refuse a design the sampled loop cannot bear "
                          "(false: emit it anyway, with a warning, e.g. to study it)")


class Controller(_Model):
    """Controller design choices (theory §1–§3)."""

    law: Literal["dcarc", "arc", "drc"] = Field("dcarc", description="dcarc: desired "
                                                "compensation [33]; arc: regressor of the "
                                                "measured state (theory §1); drc: Γ = 0")
    sample_time: float = Field(gt=0, description="controller sample time T in seconds")
    poles: Optional[list[Union[float, str, list[float]]]] = Field(
        None, description="poles of G_ξ [26], n−1+n_c of them: numbers, 'a+bj' strings "
        "(a conjugate pair is implied by 'a±bj') or [re, im] pairs")
    l: Optional[list[float]] = Field(None, description="explicit l_1..l_{n−1} of [25] "
                                     "instead of poles")
    compensator: Union[Literal["none", "integral"], Compensator] = Field(
        "none", description="none, integral, or {type, k_I, A_c, B_c, C_c, realisation}")
    Q_xi: Union[Literal["auto"], float, list[float], list[list[float]]] = Field(
        "auto", description="Q_ξ of [30]: auto, a number (×I), a diagonal or a matrix")
    k0: Union[Literal["auto"], float] = Field("auto", description="k_0 of [34], "
                                              "0 < k_0 < λ_min(Q_ξ); auto: λ_min(Q_ξ)/2")
    k_xi: float = Field(gt=0, description="k_ξ > 0 of [34]: the guaranteed decay rate of ξ")
    epsilon: float = Field(gt=0, description="ε of [35]: the robust term's accuracy knob")
    robust_term: Literal["quadratic", "tanh"] = Field("quadratic", description="α_s2 form: "
                                                      "quadratic [36] or tanh [15]")
    gamma: Union[float, list[float], dict[str, float]] = Field(
        description="adaptation rates Γ (diagonal): one number, a list or a map by parameter")
    k_s1: Union[Literal["auto"], float] = Field("auto", description="auto: the nonlinear gain "
                                                "of [34]; a number: a constant gain checked "
                                                "against [34] over the domain")
    delta_phi: Union[Literal["auto"], list[ExprText]] = Field(
        "auto", description="δ_φ of [23] (n entries, expressions of x and t), or auto: "
        "interval bound of |∂(φᵀθ)/∂x_i| over the domain and θ box")
    known_term: Literal["measured", "desired"] = Field(
        "measured", description="compensate f_0 with the measured state (exact) or with "
        "f_0(x_d) (desired compensation; the difference is covered by δ_φ)")
    h_smoothing: Optional[float] = Field(None, ge=0, description="η ≥ 0 in h = Σ θ_M,i √(φ_d,i²+η²)"
                                         " + δ (default 0; 1e-3 with input dynamics, where α_s "
                                         "must be C¹)")
    backstepping: Backstepping = Field(default_factory=Backstepping)
    u_limit: Optional[float] = Field(None, gt=0, description="saturate the controller output "
                                     "to ±u_limit (u, or v with input dynamics); the "
                                     "guarantees assume the limit is never reached")
    safe_u: Union[float, Literal["hold"]] = Field(
        0.0, description="the output of the generated init/step on any error: a number, or "
        "hold (the command of the last OK step; 0 before the first one)")
    xc_limit: Union[Literal["auto", "none"], list[float]] = Field(
        "auto", description="anti-wind-up box |x_c,i| ≤ limit_i on the compensator state: "
        "auto (derived from the operating domain and P_ξ, theory §7; none with input "
        "dynamics), none, or one positive number per compensator state")
    limits: Limits = Field(default_factory=Limits)

    @field_validator("xc_limit")
    @classmethod
    def _xc_limit(cls, v):
        if isinstance(v, list) and not all(math.isfinite(x) and x > 0 for x in v):
            raise ValueError("every x_c limit must be a finite number > 0")
        return v

    @model_validator(mode="after")
    def _safe_u(self):
        if (isinstance(self.safe_u, float) and self.u_limit is not None
                and abs(self.safe_u) > self.u_limit):
            raise PathError(("controller", "safe_u"), f"the safe output {self.safe_u:g} lies "
                            f"outside ±u_limit = ±{self.u_limit:g}")
        return self

    @field_validator("poles")
    @classmethod
    def _poles(cls, v):
        if v is not None and not v:
            raise ValueError("the pole list is empty")
        return v

    @field_validator("gamma")
    @classmethod
    def _gamma(cls, v):
        vals = v.values() if isinstance(v, dict) else (v if isinstance(v, list) else [v])
        for g in vals:
            if isinstance(g, bool) or not g >= 0 or not math.isfinite(g):
                raise ValueError(f"adaptation rates must be finite and ≥ 0, got {g!r}")
        return v


TUNE_KNOBS = ("poles", "k_xi", "epsilon", "Q_xi", "gamma", "epsilon_u", "g_u", "k_su")
"""The knobs ``dcarc-gen tune`` can search (docs/tuning.md: which it searches by default)."""


class TuneSection(_Model):
    """What ``dcarc-gen tune`` may change (the design itself ignores this section).

    By default tune searches poles, k_ξ and ε (the spec's values are where a user
    starts), the scale of Q_ξ when it is ``auto``, and ε_u and g_u of the input dynamics
    when the spec does not give them; everything the spec gives otherwise is kept
    (Γ, an explicit Q_ξ, ε_u, g_u). ``free`` adds knobs the spec gives, ``fixed`` keeps
    default-searched ones as written.
    """

    free: list[str] = Field(default_factory=list, description="knobs tune searches although "
                            "the spec gives them: gamma, Q_xi, epsilon_u, g_u, and k_su (a "
                            "constant replaced by auto, the gain of [55]); poles, k_xi, "
                            "epsilon are searched anyway")
    fixed: list[str] = Field(default_factory=list, description="knobs tune keeps as the spec "
                             "gives them")

    @field_validator("free", "fixed")
    @classmethod
    def _knobs(cls, v):
        for k in v:
            if k not in TUNE_KNOBS:
                raise ValueError(f"unknown knob '{k}': tune searches "
                                 f"{', '.join(TUNE_KNOBS)}" + did_you_mean(k, TUNE_KNOBS))
        return v

    @model_validator(mode="after")
    def _disjoint(self):
        both = [k for k in self.free if k in self.fixed]
        if both:
            raise PathError(("tune", "fixed"), f"'{both[0]}' is both free and fixed")
        return self


class Reference(_Model):
    """The reference with its period: ``reference: {expr: ..., period: P}``."""

    expr: ExprText = Field(description="y_d(t), an expression of t")
    period: Optional[float] = Field(None, gt=0, description="P in seconds with y_d(t + P) = "
                                    "y_d(t) for every t (checked on one period), a whole "
                                    "number of samples: step_k then reduces the phase k mod "
                                    "P/T with integer arithmetic, exact for ever")


class ReferenceEnvelope(_Model):
    """A trajectory envelope: ``reference: {envelope: [[low, high], ...]}`` (theory §9)."""

    envelope: list[Interval] = Field(description="[low, high] of y_d, y_d', .., y_d^(n) (n+1 "
                                     "intervals, n the plant order): the controller follows "
                                     "any trajectory that stays inside, over the time window "
                                     "domain.t; the generated step takes y_d and its "
                                     "derivatives as inputs")


def _reference_form(value: Any) -> str:
    """Which form of ``reference`` a value is (errors are then reported for that form)."""
    if isinstance(value, ReferenceEnvelope) or (isinstance(value, dict) and "envelope" in value):
        return "with-envelope"
    if isinstance(value, (dict, Reference)):
        return "with-period"
    return "text"


class Spec(_Model):
    """A whole dcarc-gen spec."""

    name: str = Field(description="C identifier; prefixes every generated symbol and file")
    description: Optional[str] = None
    plant: Plant
    if TYPE_CHECKING:  # what the stages read: the expression (the period is reference_period)
        reference: str | float
    else:
        reference: Annotated[
            Union[Annotated[ExprText, Tag("text")], Annotated[Reference, Tag("with-period")],
                  Annotated[ReferenceEnvelope, Tag("with-envelope")]],
            Discriminator(_reference_form)] = Field(
            description="y_d(t), an expression of t, or {expr, period}, or {envelope: "
            "[[low, high], ..]}: bounds of y_d .. y_d^(n) for a caller-supplied trajectory")
    domain: dict[str, Interval] = Field(description="operating domain: [low, high] for "
                                        "every state, optionally t")
    controller: Controller
    scenarios: Optional[list[Scenario]] = Field(None, description="closed-loop runs for "
                                                "`dcarc-gen simulate` / `compare`")
    tune: Optional[TuneSection] = Field(None, description="which knobs `dcarc-gen tune` "
                                        "searches or keeps (docs/tuning.md)")
    _source_map: Optional[SourceMap] = PrivateAttr(None)
    _reference_period: Optional[float] = PrivateAttr(None)
    _reference_mapping: bool = PrivateAttr(False)  # written as {expr, period}
    _reference_envelope: Optional[list[tuple[float, float]]] = PrivateAttr(None)

    @field_serializer("reference")
    def _dump_reference(self, value: Any) -> Any:
        """The form the user wrote: the period goes back beside the expression."""
        if self._reference_envelope is not None:
            return {"envelope": [list(b) for b in self._reference_envelope]}
        if self._reference_period is None:
            return value
        return {"expr": value, "period": self._reference_period}

    @property
    def reference_period(self) -> float | None:
        """The period P of the reference (``reference: {expr, period}``), or None."""
        return self._reference_period

    @property
    def reference_envelope(self) -> list[tuple[float, float]] | None:
        """[low, high] of y_d, y_d', .., y_d^(n) (``reference: {envelope: ..}``), or None
        for an expression reference."""
        return self._reference_envelope

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        problem = spec_name_problem(v)
        if problem is not None:
            raise ValueError(problem)
        return v

    @model_validator(mode="after")
    def _consistent(self):
        ref = self.__dict__["reference"]
        if isinstance(ref, Reference):  # the stages read the expression; the period aside
            self._reference_period = ref.period
            self._reference_mapping = True
            self.__dict__["reference"] = ref.expr
        if isinstance(ref, ReferenceEnvelope):  # no expression: the stages read the bounds
            self._reference_envelope = [(float(lo), float(hi)) for lo, hi in ref.envelope]
        self._check_domain()
        self._check_envelope()
        for path, text, allowed in self._expressions(plant_side=True):
            _check_expression(self, path, text, allowed)
        self._check_controller()
        self._check_period()
        for path, text, allowed in self._expressions(plant_side=False):
            _check_expression(self, path, text, allowed)
        if self.scenarios:
            problem = scenario_problem(self.scenarios, ScenarioContext.of(self))
            if problem is not None:
                raise PathError(("scenarios",) + problem[0], problem[1])
        return self

    def _check_domain(self) -> None:
        states = self.plant.states
        allowed = set(states) | {"t"}
        if self.plant.input_dynamics is not None:
            allowed.add(self.plant.input)
        for key, (lo, hi) in self.domain.items():
            if key not in allowed:
                raise PathError(("domain", key), f"'{key}' is not a state "
                                f"(states: {', '.join(sorted(allowed - {'t'}))})"
                                + did_you_mean(key, allowed))
            if not lo < hi:
                raise PathError(("domain", key), f"low ({lo:g}) must be below high ({hi:g}): "
                                "the box would be empty")
            if max(abs(lo), abs(hi)) > MAX_DOMAIN_MAGNITUDE:
                raise PathError(("domain", key), f"the domain must be a bounded box: |bound| "
                                f"≤ {MAX_DOMAIN_MAGNITUDE:g}, got [{lo:g}, {hi:g}]")
        extra_names = []
        if self.plant.input_dynamics is not None:
            extra_names.append(self.plant.input)
        missing = [s for s in states + extra_names if s not in self.domain]
        if missing:
            raise PathError(("domain",), f"no interval for state(s) {', '.join(missing)}; "
                            "the operating domain needs a box for every state (and for the "
                            "input u with input dynamics)")

    def _check_envelope(self) -> None:
        """An envelope: n+1 ordered intervals, x_d inside the domain, no input dynamics."""
        if self._reference_envelope is None:
            return
        problem = envelope_problem(self._reference_envelope, self.n, self.domain,
                                   list(self.plant.states or []), self.has_input_dynamics,
                                   MAX_DOMAIN_MAGNITUDE)
        if problem is not None:
            raise PathError(("reference", "envelope") + problem[0], problem[1])

    def _check_controller(self) -> None:
        c = self.controller
        params = self.adapted_names()
        if isinstance(c.gamma, dict):
            extra = [k for k in c.gamma if k not in params]
            if extra:
                raise PathError(("controller", "gamma", extra[0]), "not a parameter "
                                f"(parameters: {', '.join(params)})"
                                + did_you_mean(extra[0], params))
            absent = [k for k in params if k not in c.gamma]
            if absent:
                raise PathError(("controller", "gamma"), "no adaptation rate for "
                                f"{', '.join(absent)}")
        if isinstance(c.gamma, list) and len(c.gamma) != len(params):
            order = (f" ({', '.join(params)}: the inertia first)"
                     if self.plant.inertia is not None else "")
            raise PathError(("controller", "gamma"), f"{len(c.gamma)} rates for "
                            f"{len(params)} parameters{order}")
        n = self.plant.order
        if isinstance(c.delta_phi, list) and len(c.delta_phi) != n:
            raise PathError(("controller", "delta_phi"), f"expected {n} entries (one per "
                            f"state), got {len(c.delta_phi)}")

    def _check_period(self) -> None:
        """A declared period: a whole number of samples, inside the time window, and a
        period of y_d and of the derivatives the law uses (checked on one period)."""
        P = self._reference_period
        if P is None:
            return
        path = ("reference", "period")
        T = self.controller.sample_time
        ratio = P / T
        N = round(ratio)
        if N < 1 or abs(ratio - N) > PERIOD_SAMPLES_TOLERANCE * max(N, 1):
            raise PathError(path, f"the period must be a whole number of samples: period / "
                            f"sample_time = {P:g} / {T:g} = {ratio:.12g} (step_k reduces the "
                            "sample count modulo this number)")
        t0, t1 = self.time_window()
        if t1 - t0 < P * (1.0 - PERIOD_SAMPLES_TOLERANCE):
            raise PathError(path, f"the period {P:g} s is longer than the time window "
                            f"[{t0:g}, {t1:g}] on which the design checks the reference: "
                            "widen domain.t to at least one period")
        problem = _periodicity_problem(self.reference, P, t0,
                                       self.n + (2 if self.has_input_dynamics else 1))
        if problem is not None:
            raise PathError(path, problem)

    def _expressions(self, plant_side: bool):
        """(path, text, allowed symbols) of every expression the spec writes.

        The same symbol sets as the model (:mod:`dcarc_gen.design.model`): an
        expression error is reported here, at the field that holds it, before any
        cross-field check can blame another field for it.
        """
        plant = self.plant
        xt = frozenset(plant.states) | {"t"}
        xut = xt | {plant.input}
        if plant_side:
            if plant.dynamics is not None:
                yield ("plant", "dynamics"), plant.dynamics, xt | set(plant.parameters)
            for q, par in plant.parameters.items():
                if par.regressor is not None:
                    yield ("plant", "parameters", q, "regressor"), par.regressor, xt
            if plant.known is not None:
                yield ("plant", "known"), plant.known, xt
            yield ("plant", "delta"), plant.delta, xt
            indyn = plant.input_dynamics
            if indyn is not None:
                base = ("plant", "input_dynamics")
                for q, txt in indyn.regressor.items():
                    yield base + ("regressor", q), txt, xut
                yield base + ("known",), indyn.known, xut
                yield base + ("delta",), indyn.delta, xut
            if self._reference_envelope is None:
                path = ("reference", "expr") if self._reference_mapping else ("reference",)
                yield path, self.reference, frozenset({"t"})
            return
        c = self.controller
        if isinstance(c.delta_phi, list):
            for i, txt in enumerate(c.delta_phi):
                yield ("controller", "delta_phi", i), txt, xt
        if isinstance(c.backstepping.delta_phi_u, list):
            for i, txt in enumerate(c.backstepping.delta_phi_u):
                yield ("controller", "backstepping", "delta_phi_u", i), txt, xut

    @property
    def n(self) -> int:
        return self.plant.order

    @property
    def has_input_dynamics(self) -> bool:
        return self.plant.input_dynamics is not None

    def adapted_names(self) -> list[str]:
        """The estimated parameters in order: the inertia θ_0 first (theory §10), then θ."""
        inertia = self.plant.inertia
        return ([inertia.name] if inertia is not None else []) + list(self.plant.parameters)

    def gamma_vector(self) -> list[float]:
        """Γ as a list in the order of :meth:`adapted_names`."""
        g = self.controller.gamma
        names = self.adapted_names()
        if isinstance(g, dict):
            return [float(g[k]) for k in names]
        if isinstance(g, list):
            return [float(x) for x in g]
        return [float(g)] * len(names)

    def time_window(self) -> tuple[float, float]:
        t = self.domain.get("t")
        return (float(t[0]), float(t[1])) if t else (0.0, 10.0)


def _check_inertia(plant: Plant) -> None:
    """The inertia's name; no input dynamics with it (theory §10)."""
    assert plant.inertia is not None
    _symbol_name(plant.inertia.name, "inertia name", ("plant", "inertia", "name"))
    if plant.input_dynamics is not None:
        raise PathError(("plant", "inertia"), "an unknown inertia with input dynamics is not "
                        "supported: the backstepping design of [42]-[55] assumes ẋ_n = f + u; "
                        "remove 'inertia' (divide the dynamics by a nominal mass) or the "
                        "input dynamics")


def _periodicity_problem(text, P: float, t0: float, count: int) -> str | None:
    """Why ``text`` is not P-periodic (y_d and its first count-1 derivatives compared at t
    and t + P on one period from t0), or None."""
    import casadi as ca
    import numpy as np

    t = ca.SX.sym("t")
    y = [ca.densify(ca.SX(to_casadi(parse_expression(text, {"t"}), {"t": t})))]
    for _ in range(count - 1):
        y.append(ca.densify(ca.jacobian(y[-1], t)))
    f = ca.Function("yd", [t], [ca.vertcat(*y)])
    ts = t0 + P * np.linspace(0.0, 1.0, PERIOD_CHECK_SAMPLES)
    with np.errstate(all="ignore"):
        a = np.array(f.map(ts.size)(ca.DM(ts).T), dtype=float)
        b = np.array(f.map(ts.size)(ca.DM(ts + P).T), dtype=float)
    for k in range(count):
        scale = float(np.max(np.abs(np.r_[a[k], b[k]])))
        diff = np.abs(a[k] - b[k])
        if not (np.all(np.isfinite(diff)) and np.max(diff) <= PERIOD_CHECK_RTOL * scale):
            worst = int(np.nanargmax(np.where(np.isfinite(diff), diff, np.inf)))
            what = "y_d" if k == 0 else f"y_d^({k})"
            return (f"the reference is not periodic with period {P:g}: {what}(t + P) differs "
                    f"from {what}(t) by {diff[worst]:.3g} at t = {ts[worst]:.6g} (checked on "
                    f"{PERIOD_CHECK_SAMPLES} samples of one period)")
    return None


def _check_expression(spec: Spec, path: tuple, text, allowed) -> None:
    """Parse one expression of the spec; a :class:`PathError` at ``path`` if it is bad."""
    try:
        parse_expression(text, allowed)
    except ExpressionError as exc:
        sym = exc.symbol
        plant = spec.plant
        if sym is not None and plant.inertia is not None and sym == plant.inertia.name:
            raise PathError(path, f"the inertia '{sym}' cannot appear in this expression: "
                            f"it multiplies ẋ_n ({sym}·ẋ_n = u + dynamics + Δ, "
                            "theory §10)") from None
        if sym is not None and sym == plant.input and path == ("plant", "dynamics"):
            raise PathError(path, f"the input '{sym}' must not appear: the plant is ẋ_n = "
                            "f(x, θ, t) + Δ + u with u added by the form [22]") from None
        raise PathError(path, misplaced(exc, allowed, ScenarioContext.of(spec).kinds)) \
            from None


def sample_time_hint(spec: Spec) -> str | None:
    """A note when the sample time is implausibly long for its unit (seconds).

    Not a refusal: slow processes exist; the CLI prints it as a warning, or adds it
    to a refusal of the sample time.
    """
    T = spec.controller.sample_time
    if T <= PLAUSIBLE_SAMPLE_TIME:
        return None
    return f"sample_time is in seconds: T = {T:g} s ({T:g} ms would be {T * 1e-3:g})"


# ------------------------------------------------------------------ loading

def spec_from_data(data: dict, smap: SourceMap | None = None) -> Spec:
    """Validate plain data into a :class:`Spec`.

    Raises
    ------
    SpecError
        The first problem found, with path and line.
    """
    smap = smap or SourceMap()
    try:
        spec = Spec.model_validate(data)
    except ValidationError as exc:
        raise first_error(exc, smap, data, Spec) from None
    spec._source_map = smap  # type: ignore[attr-defined]
    return spec


def load_spec(path) -> Spec:
    """Load and validate a spec file; the source map is kept on the spec."""
    data, smap = load_yaml_file(path)
    return spec_from_data(data, smap)


def load_spec_text(text: str, source: str = "spec") -> Spec:
    """Load and validate spec text (used by tests and tools)."""
    data, smap = load_yaml_text(text, source)
    return spec_from_data(data, smap)


def source_map(spec: Spec) -> SourceMap:
    """The :class:`SourceMap` a spec was loaded with (empty if built in code)."""
    return getattr(spec, "_source_map", None) or SourceMap()


def json_schema() -> dict:
    """The JSON Schema of the spec format (for editors)."""
    schema = Spec.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "dcarc-gen plant spec"
    return schema
