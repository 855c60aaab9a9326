"""The plant spec: a pydantic v2 description of what the user wrote in YAML.

This module only checks the *shape* of the spec (types, ranges, names, sizes).
Expressions stay strings here; :mod:`dcarc_gen.design.model` parses them with
the whitelist of :mod:`dcarc_gen.spec.expressions`. Every error becomes a
:class:`~dcarc_gen.errors.SpecError` that names the field path and YAML line.

The format is documented in ``docs/spec-format.md``; ``dcarc-gen schema``
prints the JSON Schema generated from these models.
"""

from __future__ import annotations

import keyword
import math
import re
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from dcarc_gen.errors import SpecError
from dcarc_gen.spec.expressions import CONSTANTS, FUNCTIONS
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.spec.yaml_source import SourceMap, load_yaml_file, load_yaml_text

MAX_ORDER = 8
MAX_PARAMETERS = 16
MAX_COMPENSATOR_STATES = 4
MAX_DOMAIN_MAGNITUDE = 1e9   # an operating domain is a bounded box

C_KEYWORDS = frozenset("""
    auto break case char const continue default do double else enum extern float for
    goto if inline int long register restrict return short signed sizeof static struct
    switch typedef union unsigned void volatile while _Bool _Complex _Imaginary main
""".split())  # noqa: SIM905
RESERVED = frozenset({"t"}) | frozenset(CONSTANTS) | frozenset(FUNCTIONS)
IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")

ExprText = Annotated[Union[str, float], Field(description="expression string, e.g. "
                                                "'-b*x2 - fc*tanh(x2/0.5)', or a number")]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True,
                              validate_default=True)


def _symbol_name(value: str, what: str) -> str:
    if not IDENT.match(value):
        raise ValueError(f"{what} {value!r} must be a name: a letter, then letters, "
                         "digits or underscores")
    if value in RESERVED or value in C_KEYWORDS or keyword.iskeyword(value):
        raise ValueError(f"{what} {value!r} is reserved (t, pi, function names, C and "
                         "Python keywords)")
    if len(value) > 32:
        raise ValueError(f"{what} {value!r} is longer than 32 characters")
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
        return _symbol_name(v, "input name")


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

    @field_validator("states")
    @classmethod
    def _states(cls, v):
        if v is None:
            return v
        if not 1 <= len(v) <= MAX_ORDER:
            raise ValueError(f"expected 1 to {MAX_ORDER} state names, got {len(v)}")
        for s in v:
            _symbol_name(s, "state name")
        if len(set(v)) != len(v):
            raise ValueError("state names must be distinct")
        return v

    @field_validator("input")
    @classmethod
    def _input(cls, v):
        return _symbol_name(v, "input name")

    @field_validator("parameters")
    @classmethod
    def _params(cls, v):
        if not v:
            raise ValueError("at least one parameter is needed (the θ of [2])")
        if len(v) > MAX_PARAMETERS:
            raise ValueError(f"at most {MAX_PARAMETERS} parameters, got {len(v)}")
        for name in v:
            _symbol_name(name, "parameter name")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        if self.states is None and self.order is None:
            raise ValueError("give the plant order n or the list of state names")
        if self.states is None:
            self.states = [f"x{i + 1}" for i in range(self.order)]
        if self.order is None:
            self.order = len(self.states)
        if self.order != len(self.states):
            raise ValueError(f"order is {self.order} but {len(self.states)} state names "
                             "are listed")
        names = list(self.states) + [self.input] + list(self.parameters)
        if self.input_dynamics is not None:
            names.append(self.input_dynamics.input)
            extra = [k for k in self.input_dynamics.regressor if k not in self.parameters]
            if extra:
                raise _PathError(("plant", "input_dynamics", "regressor", extra[0]),
                                 f"not a parameter (parameters: {', '.join(self.parameters)})")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"name(s) {', '.join(dup)} used twice among states, input "
                             "and parameters")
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
                                     "to ±u_limit (u, or v with input dynamics)")
    limits: Limits = Field(default_factory=Limits)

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


class Spec(_Model):
    """A whole dcarc-gen spec."""

    name: str = Field(description="C identifier; prefixes every generated symbol and file")
    description: Optional[str] = None
    plant: Plant
    reference: ExprText = Field(description="y_d(t), an expression of t")
    domain: dict[str, Interval] = Field(description="operating domain: [low, high] for "
                                        "every state, optionally t")
    controller: Controller
    scenarios: Optional[list[Scenario]] = Field(None, description="closed-loop runs for "
                                                "`dcarc-gen simulate` / `compare`")
    _source_map: Optional[SourceMap] = PrivateAttr(None)

    @field_validator("name")
    @classmethod
    def _name(cls, v):
        if not re.match(r"^[a-z][a-z0-9_]*$", v):
            raise ValueError(f"name {v!r} must be a lower-case C identifier "
                             "(a-z, then a-z, 0-9, _)")
        if v in C_KEYWORDS:
            raise ValueError(f"name {v!r} is a C keyword")
        if "__" in v or v.endswith("_"):
            raise ValueError(f"name {v!r} must not contain '__' or end in '_': the generated "
                             "code uses dcarc_<name>__* for its internal files and symbols")
        if len(v) > 40:
            raise ValueError(f"name {v!r} is longer than 40 characters")
        return v

    @model_validator(mode="after")
    def _domain(self):
        states = self.plant.states
        allowed = set(states) | {"t"}
        if self.plant.input_dynamics is not None:
            allowed.add(self.plant.input)
        for key, (lo, hi) in self.domain.items():
            if key not in allowed:
                raise _PathError(("domain", key), f"'{key}' is not a state "
                                 f"(states: {', '.join(sorted(allowed - {'t'}))})")
            if not lo < hi:
                raise _PathError(("domain", key), f"low ({lo:g}) must be below high ({hi:g}): "
                                 "the box would be empty")
            if max(abs(lo), abs(hi)) > MAX_DOMAIN_MAGNITUDE:
                raise _PathError(("domain", key), f"the domain must be a bounded box: |bound| "
                                 f"≤ {MAX_DOMAIN_MAGNITUDE:g}, got [{lo:g}, {hi:g}]")
        extra_names = []
        if self.plant.input_dynamics is not None:
            extra_names.append(self.plant.input)
        missing = [s for s in states + extra_names if s not in self.domain]
        if missing:
            raise _PathError(("domain",), f"no interval for state(s) {', '.join(missing)}; "
                             "the operating domain needs a box for every state (and for the "
                             "input u with input dynamics)")
        c = self.controller
        if isinstance(c.gamma, dict):
            extra = [k for k in c.gamma if k not in self.plant.parameters]
            if extra:
                raise _PathError(("controller", "gamma", extra[0]), "not a parameter "
                                 f"(parameters: {', '.join(self.plant.parameters)})")
            absent = [k for k in self.plant.parameters if k not in c.gamma]
            if absent:
                raise _PathError(("controller", "gamma"), "no adaptation rate for "
                                 f"{', '.join(absent)}")
        if isinstance(c.gamma, list) and len(c.gamma) != len(self.plant.parameters):
            raise _PathError(("controller", "gamma"), f"{len(c.gamma)} rates for "
                             f"{len(self.plant.parameters)} parameters")
        n = self.plant.order
        if isinstance(c.delta_phi, list) and len(c.delta_phi) != n:
            raise _PathError(("controller", "delta_phi"), f"expected {n} entries (one per "
                             f"state), got {len(c.delta_phi)}")
        return self

    @property
    def n(self) -> int:
        return self.plant.order

    @property
    def has_input_dynamics(self) -> bool:
        return self.plant.input_dynamics is not None

    def gamma_vector(self) -> list[float]:
        """Γ as a list in parameter order."""
        g = self.controller.gamma
        names = list(self.plant.parameters)
        if isinstance(g, dict):
            return [float(g[k]) for k in names]
        if isinstance(g, list):
            return [float(x) for x in g]
        return [float(g)] * len(names)

    def time_window(self) -> tuple[float, float]:
        t = self.domain.get("t")
        return (float(t[0]), float(t[1])) if t else (0.0, 10.0)


class _PathError(ValueError):
    """A ValueError raised in a validator that knows its exact field path."""

    def __init__(self, path, message):
        super().__init__(message)
        self.path = tuple(path)
        self.message = message


# ------------------------------------------------------------------ loading

def _clean_loc(loc, data, typ: str = "") -> tuple:
    """The field path of a pydantic error location, with union-member tags removed.

    Walks the validated data: a part is kept when it is a key or index that exists
    there (or, for a missing/unknown field, the last key); anything else is a tag
    pydantic adds for union members (``float``, ``literal['auto']``, …).
    """
    out = []
    node = data
    parts = list(loc)
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        in_dict = isinstance(node, dict) and isinstance(part, str) and part in node
        in_list = isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node)
        if in_dict or in_list:
            out.append(part)
            node = node[part]
        elif last and typ == "missing" and isinstance(node, dict) and isinstance(part, str):
            out.append(part)
    return tuple(out)


def _describe(err: dict, data) -> tuple[tuple, str]:
    typ = err.get("type", "")
    loc = _clean_loc(err.get("loc", ()), data, typ)
    ctx = err.get("ctx") or {}
    exc = ctx.get("error")
    if isinstance(exc, _PathError):
        return exc.path, exc.message
    msg = err.get("msg", "invalid value")
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if typ == "extra_forbidden":
        return loc, f"unknown field '{loc[-1]}'" if loc else "unknown field"
    if typ == "missing":
        return loc, "required field is missing"
    inp = err.get("input")
    if typ in ("dict_type", "model_type", "model_attributes_type"):
        return loc, f"expected a mapping (key: value lines); got {type(inp).__name__}"
    if typ.endswith("_type") or typ in ("literal_error", "finite_number"):
        shown = repr(inp) if not isinstance(inp, (dict, list)) else type(inp).__name__
        return loc, f"{msg}; got {shown}"
    return loc, msg


def _first_error(exc: ValidationError, smap: SourceMap, data) -> SpecError:
    errors = exc.errors(include_url=False)
    extra = [e for e in errors if e.get("type") == "extra_forbidden"]
    if extra:  # a typo explains the "missing field" errors that come with it
        loc = _clean_loc(extra[0]["loc"], data)
        hint = _did_you_mean(errors, loc, data)
        name = loc[-1] if loc else "?"
        return smap.error(loc, f"unknown field '{name}'" + hint)
    # prefer the error with the deepest path (the most specific one in a union)
    described = [_describe(e, data) for e in errors]
    known = [d for d in described if smap.line_of(d[0]) is not None] or described
    path, msg = max(known, key=lambda d: len(d[0]))
    if len(errors) > 1 and all(e.get("type", "").endswith(("_type", "literal_error"))
                               for e in errors):
        # a union mismatch: say what each alternative wanted, once
        wants = sorted({_describe(e, data)[1].split(";")[0] for e in errors})
        inp = errors[0].get("input")
        shown = repr(inp) if not isinstance(inp, (dict, list)) else type(inp).__name__
        path = _clean_loc(errors[0]["loc"], data)
        msg = "expected one of: " + " | ".join(wants) + f"; got {shown}"
    return smap.error(path, msg)


def _did_you_mean(errors, loc, data) -> str:
    import difflib

    missing = [_clean_loc(e["loc"], data, "missing") for e in errors
               if e.get("type") == "missing"]
    same_parent = [m[-1] for m in missing if m and m[:-1] == loc[:-1]]
    if not loc:
        return ""
    close = difflib.get_close_matches(str(loc[-1]), [str(m) for m in same_parent], n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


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
        raise _first_error(exc, smap, data) from None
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
