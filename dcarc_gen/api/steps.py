"""The steps of the tool as Python functions: load, design, generate, simulate, compare, tune.

Each step is what the command of the same name does (``dcarc-gen check`` is
:func:`design` and its report); the command line (:mod:`dcarc_gen.cli`) parses options,
calls these and prints. The stages are imported inside the functions, so that
``import dcarc_gen`` and loading a spec stay cheap.
"""

from __future__ import annotations

import math
import operator
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from dcarc_gen.api.design import Design
from dcarc_gen.api.results import Comparison, Run, Simulation, Tuning
from dcarc_gen.errors import DcarcError, abbreviate

if TYPE_CHECKING:
    from dcarc_gen.spec.scenario import Scenario
    from dcarc_gen.spec.schema import Spec

PathLike = str | os.PathLike[str]
MAX_GAMMA_SCALE = 1e6  # a larger scale of Γ only overflows the adaptation step
MAX_RUNS = 100000  # Monte Carlo runs of one campaign (``simulate --runs``)
MAX_COMPARE_RUNS = 1000  # paired runs per law, Γ and noise setting (``compare --runs``)
SPEC_TYPES = "a Spec, a Design, a spec file or the name of a bundled example"


class ArgumentError(DcarcError, ValueError):
    """A bad value of an API argument: ``str(err)`` is ``argument: what is wrong``.

    ``argument`` names it, ``problem`` is the rest (the command line prints that after
    the option's name).
    """

    def __init__(self, argument: str, problem: str):
        self.argument = argument
        self.problem = problem
        super().__init__(f"{argument}: {problem}")


class ArgumentTypeError(DcarcError, TypeError):
    """An API argument of a type the function does not take (``argument: expected ...``)."""

    def __init__(self, argument: str, problem: str):
        self.argument = argument
        self.problem = problem
        super().__init__(f"{argument}: {problem}")


def count(value: Any, argument: str, low: int = 1, high: int | None = None) -> int:
    """``value`` as an int in [low, high] (ArgumentError / ArgumentTypeError naming
    ``argument`` otherwise)."""
    if isinstance(value, bool):
        raise ArgumentTypeError(argument, f"expected an integer, got {value!r}")
    try:
        n = operator.index(value)
    except TypeError:
        raise ArgumentTypeError(argument, f"expected an integer, got "
                                f"{abbreviate(repr(value))}") from None
    if n < low or (high is not None and n > high):
        where = f"≥ {low}" if high is None else f"in [{low}, {high}]"
        raise ArgumentError(argument, f"must be an integer {where}, got {n}")
    return n


def positive(value: Any, argument: str) -> float:
    """``value`` as a finite float > 0 (ArgumentError / ArgumentTypeError naming
    ``argument`` otherwise)."""
    if isinstance(value, (bool, str, bytes)) or value is None:
        raise ArgumentTypeError(argument, f"expected a number, got {abbreviate(repr(value))}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ArgumentTypeError(argument, f"expected a number, got "
                                f"{abbreviate(repr(value))}") from None
    if not (math.isfinite(v) and v > 0):
        raise ArgumentError(argument, f"must be a finite number > 0, got {v:g}")
    return v


def _short_path(path: Any) -> str:
    """A path for a one-line message: each over-long component abbreviated."""
    text = os.fsdecode(path) if isinstance(path, (bytes, os.PathLike)) else str(path)
    return "/".join(abbreviate(part) for part in text.split("/"))


def writable_folder(path: PathLike, hint: str) -> None:
    """Refuse an output folder that cannot be created or written, before any work is
    done (DcarcError naming the path and ``hint``, the argument or option).

    A simulation must not run only to fail at its first file.
    """
    target = Path(os.path.abspath(path))
    probe = target
    while not os.path.exists(probe) and probe != probe.parent:
        probe = probe.parent  # the nearest existing ancestor
    where = _short_path(path)
    try:
        name_max = os.pathconf(probe if probe.is_dir() else probe.parent, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    for part in target.relative_to(probe).parts:
        if len(os.fsencode(part)) > name_max:
            raise DcarcError(f"{where}: a name in this path is longer than {name_max} "
                             f"bytes ({hint})")
    inside = "" if probe == target else f"{_short_path(probe)} "
    if not probe.is_dir():
        raise DcarcError(f"{where}: {inside or 'it '}is not a folder ({hint})")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise DcarcError(f"{where}: {inside or 'it '}is not writable ({hint})")


def _is_spec(value: Any) -> bool:
    from dcarc_gen.spec.schema import Spec

    return isinstance(value, Spec)


def as_spec(value: Any, argument: str = "spec") -> Spec:
    """A Spec from a Spec, a Design (its spec), a spec file or a bundled example's name
    (ArgumentTypeError naming ``argument`` for anything else)."""
    if isinstance(value, Design):
        return value.spec
    if _is_spec(value):
        return value
    if isinstance(value, (str, os.PathLike)):
        return load_spec(value)
    raise ArgumentTypeError(argument, f"expected {SPEC_TYPES}, got {type(value).__name__}")


def as_design(value: Any, argument: str = "design") -> Design:
    """A Design as given, or designed from what :func:`as_spec` takes (ArgumentTypeError
    naming ``argument`` for anything else)."""
    if isinstance(value, Design):
        return value
    return design(as_spec(value, argument))


def spec_path(path_or_name: PathLike) -> Path:
    """A spec file, or the file of the bundled example of that name (``linear_motor``).

    Raises
    ------
    FileNotFoundError
        Neither a file nor a bundled example; the message lists the examples.
    """
    from dcarc_gen.resources import example_names, example_path

    if not isinstance(path_or_name, (str, os.PathLike)):
        raise ArgumentTypeError("path_or_name", "expected a spec file or the name of a "
                                f"bundled example, got {type(path_or_name).__name__}")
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
    scenarios = cast("list[Scenario]", given)  # all Scenario (checked above)
    problem = scenario_problem(scenarios, context)
    if problem is not None:
        raise SpecError(("scenarios",) + tuple(problem[0]), problem[1])
    return scenarios


def design(spec: Spec | PathLike) -> Design:
    """Design the controller: everything ``dcarc-gen check`` reports.

    Parameters
    ----------
    spec : Spec, Design, str or path
        A loaded spec (a Design: its spec), or what :func:`load_spec` takes.

    Returns
    -------
    Design
        The report's numbers as attributes (``lambda_V``, ``e1_final_bound``,
        ``certified``, ``P_xi``, ...); ``report()`` is the text of ``check``.

    Raises
    ------
    SpecError
        An inconsistent spec, or gains the sampled loop cannot bear (field and line).
    TypeError
        ``spec`` is none of those (an :class:`ArgumentTypeError` naming it).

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

    spec = as_spec(spec)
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


def generate(design: Design | Spec | PathLike, out: PathLike, precision: str = "double",
             table: float | None = None, footprint: bool = False, clock: float = 168e6,
             fmu: bool = False, misra: bool = False, force: bool = False) -> Path:
    """Write the C controller, its build files, README and Python driver to ``out/<name>/``.

    Parameters
    ----------
    design : Design, Spec, str or path
        A design, or what :func:`design` takes (designed here).
    out : str or path
        The folder; the controller goes to ``out/<name>/`` (a DcarcError when it is not a
        folder or cannot be written).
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
    ['dcarc_linear_motor.c', 'dcarc_linear_motor.h', 'dcarc_linear_motor__kernel.h']
    """
    from dcarc_gen.codegen.render import CConfig
    from dcarc_gen.codegen.render import generate as gen

    if precision not in ("double", "single"):
        raise ArgumentError("precision", f"must be 'double' or 'single', got {precision!r}")
    if not isinstance(out, (str, os.PathLike)):
        raise ArgumentTypeError("out", f"expected a folder path, got {type(out).__name__}")
    writable_folder(out, "out")
    clock = positive(clock, "clock")  # checked whether or not footprint uses it
    design = as_design(design)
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


def simulate(design: Design | Spec | PathLike, scenarios: Any = None, backend: str = "c",
             out: PathLike | None = None, *, runs: int | None = None, duration: float = 2.0,
             jobs: int | None = None, seed: int = 0, progress: bool = False,
             scheduler: str | None = None) -> Simulation:
    """Closed-loop runs of the controller against the true plant, checked against the theorem.

    Parameters
    ----------
    design : Design, Spec, str or path
        A design, or what :func:`design` takes (designed here).
    scenarios : list or path, optional
        :class:`~dcarc_gen.spec.scenario.Scenario` objects or mappings (the keys of a
        spec's ``scenarios:``), or a YAML file with a ``scenarios:`` list; default the
        spec's scenarios, else a nominal run and a Δ ≡ 0 run.
    backend : {"c", "python"}
        ``c``: the compiled generated controller; ``python``: the CasADi reference.
    out : str or path, optional
        Write signals (NPZ), plots (PNG), results.json and report.md here.
    runs : int, optional
        Monte Carlo: this many random plants of the uncertainty set instead (1 … 100000,
        C backend; ``duration`` each, ``jobs`` processes, ``seed``); the runs keep no
        signals.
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
        raise ArgumentError("scheduler", "runs a Monte Carlo campaign: give runs=N")
    if scheduler is not None and jobs is not None:
        raise ArgumentError("jobs", "sets the local pool's processes; with scheduler= the "
                            "cluster's workers run the campaign (start them with as many "
                            "threads or processes as wanted)")
    if runs is not None:
        runs = count(runs, "runs", 1, MAX_RUNS)
        duration = positive(duration, "duration")
        if backend != "c":
            raise ArgumentError("backend", "Monte Carlo (runs=...) runs the compiled C "
                                "controller; backend='python' is for scenario runs")
    design = as_design(design)
    if runs is not None:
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
    """σ per measured state, checked (ArgumentError naming ``noise`` and the entry)."""
    if not isinstance(noise, Mapping):
        raise ArgumentTypeError("noise", "expected a mapping of measured state to σ such as "
                                f"{{'x2': 0.004}}, got {type(noise).__name__}")
    states = list(cast("list[str]", spec.plant.states))  # a validated spec lists them
    if spec.has_input_dynamics:
        states.append(spec.plant.input)
    out = {}
    for key, sigma in noise.items():
        if key not in states:
            raise ArgumentError("noise", f"{key!r} is not a measured state (states: "
                                f"{', '.join(states)})")
        if not (isinstance(sigma, (int, float)) and not isinstance(sigma, bool)
                and math.isfinite(sigma) and sigma >= 0):
            shown = f"{sigma:g}" if isinstance(sigma, (int, float)) else repr(sigma)
            raise ArgumentError("noise", f"σ must be a finite number ≥ 0, got "
                                f"'{key}={abbreviate(shown)}'")
        out[key] = float(sigma)
    return out


def gamma_scales(values: Any) -> tuple[float, ...]:
    """Scale factors on Γ: at least one, each a finite number in [0, 1e6] (ArgumentError
    naming ``gammas`` otherwise; a ValueError of ``float`` passes through)."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise ArgumentTypeError("gammas", "expected a sequence of numbers, got "
                                f"{type(values).__name__}")
    scales = tuple(float(g) for g in values)
    if not scales:
        raise ArgumentError("gammas", "give at least one scale factor on Γ")
    bad = [g for g in scales if not (math.isfinite(g) and 0 <= g <= MAX_GAMMA_SCALE)]
    if bad:
        raise ArgumentError("gammas", f"each scale must be a finite number in "
                            f"[0, {MAX_GAMMA_SCALE:g}], got {bad[0]:g}")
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
        Paired runs per law, Γ and noise setting (1 … 1000; seeds 3, 4, …); a verdict
        needs 2.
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

    scales = gamma_scales(gammas)
    runs = count(runs, "runs", 1, MAX_COMPARE_RUNS)
    duration = positive(duration, "duration")
    spec = as_spec(spec)
    checked = (noise_setting(spec, noise) or None) if noise is not None else None
    width = spec.domain[cast("list[str]", spec.plant.states)[0]]
    # ignore[call-arg]: Scenario's defaults are Field(default, ..) positionally, which
    # mypy does not read as defaults without the pydantic plugin
    base = Scenario(  # type: ignore[call-arg]
        name="compare", theta="random", delta="random", duration=duration,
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
    spec : Spec, Design, str or path
    accuracy : float
        E, the wanted guaranteed final |e_1| (Theorem 3/4); finite, > 0.
    rate : float, optional
        A minimum λ_V (finite, > 0).
    u_max : float, optional
        A limit on |u| along the reference for every θ in the box, and on the simulated
        command of the finalists (finite, > 0).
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

    accuracy = positive(accuracy, "accuracy")
    rate = None if rate is None else positive(rate, "rate")
    u_max = None if u_max is None else positive(u_max, "u_max")
    spec = as_spec(spec)
    result = run_tune(spec, accuracy, rate, u_max, seed=seed, maxiter=maxiter,
                      popsize=popsize, progress=progress, scheduler=scheduler, verify=verify,
                      initial_error=initial_error, cpu=cpu, clock=clock)
    return Tuning(feasible=bool(result.feasible), spec=result.spec, binding=result.binding,
                  margins=dict(result.best.margins), best_accuracy=result.best_accuracy,
                  longest_sample_time=result.longest_sample_time,
                  text=report_text(result, accuracy, rate, u_max), result=result,
                  spec_text=source_map(spec).text)
