"""python-control interop: G_ξ as a transfer function, the spec's plant as a discrete-time
system for the generated controller's ``Controller.to_iosystem()``.

python-control is optional (``pip install 'dcarc-gen[control]'``); nothing else of the
tool imports it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import control

    from dcarc_gen.api.design import Design

EXTRA_HINT = ("python-control is not installed: pip install 'dcarc-gen[control]' (or pip "
              "install control)")


def require_control() -> Any:
    """The ``control`` module, or an ImportError that names the extra to install."""
    try:
        import control
    except ImportError as exc:
        raise ImportError(EXTRA_HINT) from exc
    return control


def sliding_tf(design: Design) -> control.TransferFunction:
    """G_ξ(s) [26] of a design as a ``control.TransferFunction`` (continuous time).

    e_1(s) = G_ξ(s) ξ(s): the numerator is det(sI − A_c), the denominator
    det(sI − A_ξ) (see :func:`dcarc_gen.design.linear.sliding_polynomials`).

    Examples
    --------
    >>> import dcarc_gen
    >>> G = dcarc_gen.design("linear_motor").sliding_tf()
    >>> G.ninputs, G.noutputs, G.isctime()
    (1, 1, True)
    >>> bool(abs(G(0)) > 0)            # the DC gain of G_ξ
    True
    """
    ct = require_control()
    from dcarc_gen.design.linear import sliding_polynomials

    num, den = sliding_polynomials(design.core.lin)
    return ct.tf(num, den, inputs="xi", outputs="e1", name=f"G_xi_{design.name}")


def plant_iosystem(design: Design, scenario: Any = None, substeps: int | None = None,
                   name: str = "plant") -> control.NonlinearIOSystem:
    """The true plant of a scenario, sampled at T: a discrete-time NonlinearIOSystem.

    x[k+1] is ``substeps`` classical RK4 steps of the plant [22] ([42] with input
    dynamics) from x[k] with u held over the sample: the integrator of the tool's own
    closed-loop simulation (:func:`dcarc_gen.verify.simulate.rk4_function`), with the
    scenario's true θ and Δ. Its input is named as the spec names the plant's input
    (with input dynamics: the actuator's input, e.g. ``v``; the actuator state is then a
    state), its outputs are the whole state: the names ``Controller.to_iosystem()`` uses,
    so that ``control.interconnect`` connects them by name.

    Parameters
    ----------
    design : Design, Spec, str or path
        A design, or what :func:`dcarc_gen.design` takes (designed here).
    scenario : Scenario or mapping, optional
        Its true θ, Δ (and Δ_u) and substeps are used (default: the nominal scenario
        ``theta: initial``, Δ ≡ 0). Random choices are resolved with the scenario's
        seed, as :func:`dcarc_gen.simulate` resolves them.
    substeps : int, optional
        RK4 steps per sample (default the scenario's).

    Returns
    -------
    control.NonlinearIOSystem
        dt = T; states and outputs named after the measured states.

    The initial state of a scenario is :attr:`x0` of its resolution; the system's
    ``params`` are not used.
    """
    ct = require_control()
    from dcarc_gen.api.steps import as_design
    from dcarc_gen.codegen.cprinter import prepare
    from dcarc_gen.codegen.render import measured_names
    from dcarc_gen.verify.metrics import command_name
    from dcarc_gen.verify.simulate import plant_function, rk4_function

    design = as_design(design)
    _, rs = resolved(design, scenario)
    deltas = rs.delta_expr if isinstance(rs.delta_expr, tuple) else (rs.delta_expr, None)
    sample = prepare(sample_function(rk4_function(plant_function(design.core, *deltas)),
                                     design.sample_time, int(substeps or rs.substeps)))
    theta, modes = rs.theta, rs.delta_modes
    states = measured_names(design.core)

    def update(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        u0 = float(np.asarray(u).ravel()[0])
        return np.array(sample(t, x, u0, theta, modes), dtype=float).ravel()

    def output(t: float, x: np.ndarray, u: np.ndarray, params: Any) -> np.ndarray:
        return np.asarray(x, dtype=float)

    return ct.nlsys(update, output, inputs=[command_name(design.core)], outputs=states,
                    states=states, dt=design.sample_time, name=name)


def sample_function(rk4: Any, T: float, substeps: int) -> Any:
    """(t, x, u, θ, pd) -> x after one sample: ``substeps`` RK4 steps of length T/substeps
    from t + j·T/substeps, u held, as the simulation loop takes them (one CasADi call a
    sample instead of one a substep; the same operations, so the same numbers)."""
    import casadi as ca

    h = T / substeps
    t, u = ca.SX.sym("t"), ca.SX.sym("u")
    x = ca.SX.sym("x", rk4.size1_in(1))
    theta = ca.SX.sym("theta", rk4.size1_in(3))
    pd = ca.SX.sym("pd", rk4.size1_in(4))
    xs = x
    for j in range(substeps):
        xs = rk4(t + j * h, xs, u, theta, pd, h)
    return ca.Function("sample", [t, x, u, theta, pd], [xs], ["t", "x", "u", "theta", "pd"],
                       ["x_next"])


def scenario_of(design: Design, scenario: Any) -> Any:
    """A Scenario from a Scenario, a mapping or None (the nominal: θ = θ̂(0), Δ ≡ 0)."""
    from dcarc_gen.spec.scenario import Scenario

    if scenario is None:
        # ignore[call-arg]: Scenario's defaults are Field(default, ..) positionally, which
        # mypy does not read as defaults without the pydantic plugin
        return Scenario(name="nominal", theta="initial")  # type: ignore[call-arg]
    if isinstance(scenario, Scenario):
        return scenario
    from dcarc_gen.api.steps import load_scenarios

    return load_scenarios([scenario], design.spec)[0]


def resolved(design: Design, scenario: Any) -> tuple[Any, Any]:
    """The pipeline design a scenario runs (over an envelope: with the scenario's
    trajectory as its reference) and the scenario resolved against it, as
    :func:`dcarc_gen.simulate` resolves it."""
    from dcarc_gen.verify.scenarios import resolve
    from dcarc_gen.verify.trajectory import for_scenario

    sc = scenario_of(design, scenario)
    core = for_scenario(design.core, sc)
    return core, resolve(sc, core)


def initial_state(design: Design, scenario: Any = None) -> np.ndarray:
    """x(0) of a scenario as :func:`plant_iosystem` and :func:`dcarc_gen.simulate` use it.

    Parameters
    ----------
    design : Design, Spec, str or path
        A design, or what :func:`dcarc_gen.design` takes (designed here).
    scenario : Scenario or mapping, optional
        Default: the nominal scenario (θ = θ̂(0), Δ ≡ 0, no initial error).

    Returns
    -------
    ndarray
        The initial state (x, then u with input dynamics).

    Examples
    --------
    >>> import dcarc_gen
    >>> d = dcarc_gen.design("linear_motor")
    >>> dcarc_gen.initial_state(d, {"name": "off", "initial_error": 0.01})
    array([0.01, 0.  ])
    """
    from dcarc_gen.api.steps import as_design

    return np.asarray(resolved(as_design(design), scenario)[1].x0, dtype=float)
