"""The steps of the tool as Python functions: load, design, generate, simulate, compare, tune.

Each step is what the command of the same name does (``dcarc-gen check`` is
:func:`design` and its report); the command line (:mod:`dcarc_gen.cli`) parses options,
calls these and prints. The stages are imported inside the functions, so that
``import dcarc_gen`` and loading a spec stay cheap.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dcarc_gen.api.design import Design
from dcarc_gen.api.results import Comparison, Run, Simulation, Tuning

if TYPE_CHECKING:
    from dcarc_gen.spec.scenario import Scenario
    from dcarc_gen.spec.schema import Spec

PathLike = str | os.PathLike[str]
MAX_GAMMA_SCALE = 1e6  # a larger scale of Γ only overflows the adaptation step


def spec_path(path_or_name: PathLike) -> Path:
    """A spec file, or the file of the bundled example of that name (``linear_motor``).

    Raises
    ------
    FileNotFoundError
        Neither a file nor a bundled example; the message lists the examples.
    """
    from dcarc_gen.resources import example_names, example_path

    p = Path(path_or_name)
    if p.is_file():
        return p
    try:
        return example_path(os.fspath(path_or_name))
    except (KeyError, FileNotFoundError):
        pass
    raise FileNotFoundError(f"no such file '{os.fspath(path_or_name)}' (bundled examples: "
                            f"{', '.join(example_names())})")


def load_spec(path_or_name: PathLike) -> Spec:
    """Load and validate a spec.

    Parameters
    ----------
    path_or_name : str or path
        A YAML file, or the name of a bundled example (``dcarc-gen examples``).

    Returns
    -------
    Spec
        The validated spec; it keeps its text and the line of every field.

    Raises
    ------
    FileNotFoundError
        No such file or example.
    SpecError
        The first problem, with its field and line (``str(err)`` is
        ``file:line: field.path: what is wrong``).

    Examples
    --------
    >>> import dcarc_gen
    >>> spec = dcarc_gen.load_spec("linear_motor")
    >>> spec.name, spec.n, list(spec.plant.parameters)
    ('linear_motor', 2, ['b', 'fc', 'd'])
    """
    from dcarc_gen.spec.schema import load_spec as load

    return load(spec_path(path_or_name))


def load_scenarios(source: PathLike | Sequence[Scenario | Mapping[str, Any]],
                   spec: Spec) -> list[Scenario]:
    """Scenarios checked against a spec.

    Parameters
    ----------
    source : str, path or list
        A YAML file with a ``scenarios:`` list, or a list of
        :class:`~dcarc_gen.spec.scenario.Scenario` or of mappings with the same keys (those
        of a spec's ``scenarios:``, ``docs/verification.md``).
    spec : Spec

    Returns
    -------
    list of Scenario

    Raises
    ------
    SpecError
        The first problem, with its field (and line, from a file).
    """
    from dcarc_gen.errors import SpecError
    from dcarc_gen.spec.scenario import (
        Scenario,
        ScenarioContext,
        scenario_problem,
        scenarios_from_file,
    )
    from dcarc_gen.spec.scenario import load_scenarios as validate

    if isinstance(source, (str, os.PathLike)):
        return scenarios_from_file(source, spec)
    given = list(source)
    context = ScenarioContext.of(spec)
    if not all(isinstance(s, Scenario) for s in given):
        return validate([s.model_dump() if isinstance(s, Scenario) else dict(s)
                         for s in given], context=context)
    problem = scenario_problem(given, context)
    if problem is not None:
        raise SpecError(("scenarios",) + tuple(problem[0]), problem[1])
    return given


def design(spec: Spec | PathLike) -> Design:
    """Design the controller: everything ``dcarc-gen check`` reports.

    Parameters
    ----------
    spec : Spec, str or path
        A loaded spec, or what :func:`load_spec` takes.

    Returns
    -------
    Design
        The report's numbers as attributes (``lambda_V``, ``e1_final_bound``,
        ``certified``, ``P_xi``, ...); ``report()`` is the text of ``check``.

    Raises
    ------
    SpecError
        An inconsistent spec, or gains the sampled loop cannot bear (field and line).

    Examples
    --------
    >>> import dcarc_gen
    >>> d = dcarc_gen.design("linear_motor")
    >>> d.certified, d.n, d.sample_time
    (True, 2, 0.0001)
    >>> bool(d.e1_final_bound < 0.01)
    True
    >>> print(d.report().splitlines()[0])
    dcarc-gen ... design report: linear_motor
    """
    from dcarc_gen.design import design as make_design
    from dcarc_gen.errors import SpecError
    from dcarc_gen.spec.schema import sample_time_hint, source_map

    if not hasattr(spec, "controller"):
        spec = load_spec(spec)
    hint = sample_time_hint(spec)
    path = ("controller", "sample_time")
    try:
        core = make_design(spec)
    except SpecError as exc:
        if hint and exc.path == path:
            raise SpecError(exc.path, f"{exc.message}; note: {hint}", exc.line,
                            exc.source) from None
        raise
    smap = source_map(spec)
    text = smap.text.encode() if smap.text is not None else spec.model_dump_json().encode()
    notes = (str(smap.error(path, hint)),) if hint else ()
    return Design(core=core, spec_text=text, notes=notes)


def generate(design: Design, out: PathLike, precision: str = "double",
             table: float | None = None, footprint: bool = False, clock: float = 168e6,
             fmu: bool = False, misra: bool = False, force: bool = False) -> Path:
    """Write the C controller, its build files, README and Python driver to ``out/<name>/``.

    Parameters
    ----------
    design : Design
    out : str or path
        The folder; the controller goes to ``out/<name>/``.
    precision : {"double", "single"}
        The ``dcarc_real`` type, literals and maths functions.
    table : float, optional
        Also an off-line table of y_d and φ_d for t = 0 … ``table`` and ``step_k``.
    footprint : bool
        Measure the Cortex-M4 footprint (arm-none-eabi-gcc) and the instructions and
        cycles per step on an emulated Cortex-M4F (the ``emulate`` extra) into the README.
    clock : float
        With ``footprint``: the core clock [Hz] for the largest sample rate at half the CPU.
    fmu : bool
        Also write ``<name>.fmu``, an FMI 2.0 co-simulation FMU with C sources
        (``docs/fmu.md``).
    misra : bool
        Run cppcheck's MISRA C:2012 addon over the C and put the report into the folder's
        README (``docs/misra.md``).
    force : bool
        Overwrite generated files edited by hand; write into a folder dcarc-gen did not
        generate (files of other names are always kept).

    Returns
    -------
    Path
        ``out/<name>``.

    Examples
    --------
    >>> import dcarc_gen, tempfile
    >>> d = dcarc_gen.design("linear_motor")
    >>> folder = dcarc_gen.generate(d, tempfile.mkdtemp())
    >>> sorted(p.name for p in folder.glob("dcarc_linear_motor*.[ch]"))
    ['dcarc_linear_motor.c', 'dcarc_linear_motor.h', 'dcarc_linear_motor__kernel.c', \
'dcarc_linear_motor__kernel.h']
    """
    from dcarc_gen.codegen.render import CConfig
    from dcarc_gen.codegen.render import generate as gen

    if precision not in ("double", "single"):
        raise ValueError(f"precision must be 'double' or 'single', got {precision!r}")
    config = CConfig(precision=precision, table_end=table, footprint=footprint, clock=clock,
                     fmu=fmu, misra=misra)
    return gen(design.core, design.spec_text, out, config, force)


def load_driver(folder: PathLike) -> Any:
    """The Python driver of a generated folder (``<folder>/<name>.py``) as a module.

    Its ``Controller()`` builds the C library once (with ``$CC``, default ``cc``) and runs
    it through ctypes; ``Controller.to_iosystem()`` is the python-control view.

    Examples
    --------
    >>> import dcarc_gen, tempfile
    >>> folder = dcarc_gen.generate(dcarc_gen.design("linear_motor"), tempfile.mkdtemp())
    >>> driver = dcarc_gen.load_driver(folder)
    >>> c = driver.Controller()
    >>> c.init([0.0, 0.0], c.reference(0.0))
    >>> u = c.step(0.0, [0.001, 0.0], c.reference(0.0))
    >>> driver.NX, driver.NYD, c.steps
    (2, 3, 1)
    """
    import importlib.util
    import sys

    folder = Path(folder)
    path = folder / f"{folder.name}.py"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no driver here (is {folder} a folder dcarc-gen "
                                "generated?)")
    name = f"dcarc_driver_{folder.name}_{abs(hash(str(path.resolve()))):x}"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # the driver's dataclasses and ctypes types resolve by module
    spec.loader.exec_module(module)
    return module


def _runs(outcome: Any, logs: Sequence[Any] | None = None) -> list[Run]:
    logs = list(logs) if logs else [None] * len(outcome.results)
    return [Run.of(r, log) for r, log in zip(outcome.results, logs)]


def simulate(design: Design, scenarios: Any = None, backend: str = "c",
             out: PathLike | None = None, *, runs: int | None = None, duration: float = 2.0,
             jobs: int | None = None, seed: int = 0, progress: bool = False,
             scheduler: str | None = None) -> Simulation:
    """Closed-loop runs of the controller against the true plant, checked against the theorem.

    Parameters
    ----------
    design : Design
    scenarios : list or path, optional
        :class:`~dcarc_gen.spec.scenario.Scenario` objects or mappings (the keys of a
        spec's ``scenarios:``), or a YAML file with a ``scenarios:`` list; default the
        spec's scenarios, else a nominal run and a Δ ≡ 0 run.
    backend : {"c", "python"}
        ``c``: the compiled generated controller; ``python``: the CasADi reference.
    out : str or path, optional
        Write signals (NPZ), plots (PNG), results.json and report.md here.
    runs : int, optional
        Monte Carlo: this many random plants of the uncertainty set instead (C backend;
        ``duration`` each, ``jobs`` processes, ``seed``); the runs keep no signals.
    scheduler : str, optional
        With ``runs``: a Dask scheduler address to run the campaign on (the ``cluster``
        extra); the results are those of the local run with the same seed.

    Returns
    -------
    Simulation
        ``runs`` with numpy arrays (``t``, ``x``, ``u``, ``theta_hat``, ``e``, ``V``, ...),
        ``passed`` and the report ``text``.

    Examples
    --------
    >>> import dcarc_gen
    >>> d = dcarc_gen.design("linear_motor")
    >>> sim = dcarc_gen.simulate(d, [{"name": "step", "theta": "random", "duration": 0.2,
    ...                               "initial_error": 0.01}])
    >>> run = sim["step"]
    >>> run.passed, run.t.shape, run.x.shape, run.u.shape
    (True, (2001,), (2001, 2), (2000,))
    >>> bool(abs(run.e[-1, 0]) < 0.01)
    True
    """
    from dcarc_gen.verify.harness import default_scenarios, monte_carlo, simulate_scenarios

    out_dir = Path(out) if out is not None else None
    if scheduler is not None and runs is None:
        raise ValueError("scheduler= runs a Monte Carlo campaign: give runs=N")
    if runs is not None:
        if backend != "c":
            raise ValueError("Monte Carlo (runs=...) runs the compiled C controller; "
                             "backend='python' is for scenario runs")
        outcome = monte_carlo(design.core, runs, duration=duration, jobs=jobs, seed=seed,
                              progress=progress, out_dir=out_dir, scheduler=scheduler)
        return Simulation(_runs(outcome), outcome.text, list(outcome.files))
    if scenarios is None:
        chosen = list(design.spec.scenarios or default_scenarios(design.core))
    else:
        chosen = load_scenarios(scenarios, design.spec)
    outcome = simulate_scenarios(design.core, chosen, backend, out_dir)
    return Simulation(_runs(outcome, outcome.logs), outcome.text, list(outcome.files))


def noise_setting(spec: Spec, noise: Mapping[str, float]) -> dict[str, float]:
    """σ per measured state, checked (ValueError naming the entry)."""
    states = list(spec.plant.states)
    if spec.has_input_dynamics:
        states.append(spec.plant.input)
    out = {}
    for key, sigma in noise.items():
        if key not in states:
            raise ValueError(f"{key!r} is not a measured state (states: {', '.join(states)})")
        if not (isinstance(sigma, (int, float)) and math.isfinite(sigma) and sigma >= 0):
            raise ValueError(f"σ must be a finite number ≥ 0, got '{key}={sigma:g}'")
        out[key] = float(sigma)
    return out


def gamma_scales(values: Any) -> tuple[float, ...]:
    """Scale factors on Γ, each a finite number in [0, 1e6] (ValueError otherwise)."""
    scales = tuple(float(g) for g in values)
    if not all(math.isfinite(g) and 0 <= g <= MAX_GAMMA_SCALE for g in scales):
        raise ValueError(f"each scale must be a finite number in [0, {MAX_GAMMA_SCALE:g}]")
    return scales


def compare(spec: Spec | Design | PathLike, gammas: Sequence[float] = (0.1, 1.0, 10.0),
            noise: Mapping[str, float] | None = None, duration: float = 3.0, runs: int = 3,
            out: PathLike | None = None) -> Comparison:
    """DCARC vs ARC vs DRC on the same plant with identical gains (only the law and Γ
    differ), with and without measurement noise, over paired runs (theory §5).

    Parameters
    ----------
    spec : Spec, Design, str or path
    gammas : sequence of float
        Scale factors on the spec's Γ (each in [0, 1e6]).
    noise : dict, optional
        σ per measured state in the noisy runs (default 0.2 % of the last state's range).
    duration : float
        Seconds per run.
    runs : int
        Paired runs per law, Γ and noise setting (seeds 3, 4, …); a verdict needs 2.
    out : str or path, optional
        Write comparison.csv, comparison.png and report.md here.

    Returns
    -------
    Comparison
        ``rows`` (one per run), ``summary`` (means), ``text`` with the verdicts.
    """
    from dcarc_gen.spec.scenario import Scenario
    from dcarc_gen.verify.harness import compare as run_compare
    from dcarc_gen.verify.harness import summary_rows

    if isinstance(spec, Design):
        spec = spec.spec
    elif not hasattr(spec, "controller"):
        spec = load_spec(spec)
    scales = gamma_scales(gammas)
    checked = noise_setting(spec, noise) if noise else None
    width = spec.domain[spec.plant.states[0]]
    base = Scenario(name="compare", theta="random", delta="random", duration=duration,
                    initial_error=0.02 * (width[1] - width[0]), seed=3)
    outcome = run_compare(spec, base, scales, checked,
                          Path(out) if out is not None else None, runs)
    return Comparison(outcome.rows, summary_rows(outcome.rows), outcome.text,
                      list(outcome.files))


def tune(spec: Spec | PathLike, accuracy: float, rate: float | None = None,
         u_max: float | None = None, seed: int = 0, maxiter: int = 25,
         progress: bool = False, scheduler: str | None = None, *, popsize: int = 8,
         verify: bool = True, initial_error: float | None = None, cpu: str | None = None,
         clock: float | None = None) -> Tuning:
    """Search the poles, k_ξ, ε, the Q_ξ scale (and what the spec's ``tune:`` section
    frees: Γ, ε_u, g_u, k_su) for a design certified to |e_1| ≤ ``accuracy`` that the
    sampled loop bears and that passes its closed-loop runs (seeded differential
    evolution, ``docs/tuning.md``).

    Parameters
    ----------
    spec : Spec, str or path
    accuracy : float
        E, the wanted guaranteed final |e_1| (Theorem 3/4).
    rate : float, optional
        A minimum λ_V.
    u_max : float, optional
        A limit on |u| along the reference for every θ in the box, and on the simulated
        command of the finalists.
    seed, maxiter, popsize : int
        The search's seed, generations (at most) and population per knob.
    scheduler : str, optional
        A Dask scheduler address: each generation's candidates are designed on that
        cluster (the ``cluster`` extra); the result is the local run's.
    verify : bool
        Simulate the finalists in closed loop (the generated C).
    initial_error : float, optional
        The worst-case |e_1(0)| of the closed-loop check.
    cpu, clock : str and float, optional
        ``cortex-m4`` or ``cortex-m0plus`` and its clock [Hz]: the emulated cycles per
        step must fit 50 % of the sample time.

    Returns
    -------
    Tuning
        ``feasible``, the tuned ``spec``, the ``binding`` constraint, the report
        ``text``; ``save(path)`` writes the tuned YAML (comments kept) and a plot.
    """
    from dcarc_gen.spec.schema import source_map
    from dcarc_gen.tune import report_text
    from dcarc_gen.tune import tune as run_tune

    if not hasattr(spec, "controller"):
        spec = load_spec(spec)
    result = run_tune(spec, accuracy, rate, u_max, seed=seed, maxiter=maxiter,
                      popsize=popsize, progress=progress, scheduler=scheduler, verify=verify,
                      initial_error=initial_error, cpu=cpu, clock=clock)
    return Tuning(feasible=bool(result.feasible), spec=result.spec, binding=result.binding,
                  margins=dict(result.best.margins), best_accuracy=result.best_accuracy,
                  longest_sample_time=result.longest_sample_time,
                  text=report_text(result, accuracy, rate, u_max), result=result,
                  spec_text=source_map(spec).text)
