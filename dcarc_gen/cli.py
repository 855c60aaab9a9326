"""The ``dcarc-gen`` command line: options parsed, the Python API (:mod:`dcarc_gen.api`)
called, its results printed.

Every error the user can cause (a bad spec, a design the sampled loop cannot
bear, a path that cannot be written, a missing compiler, numbers so extreme that
the computation overflows or meets a singular matrix) prints one line naming the
file, line and field (or the path), and exits with status 2; nothing prints a
traceback unless ``--debug`` is given. Status 3 ("internal error, please report
it") is left for bugs: a numerical failure counts as the user's only when one of
the spec's numbers is extreme (see :meth:`SourceMap.extreme_number`), and that
field is named.
"""

from __future__ import annotations

import errno
import json
import os
import sys
import traceback
import warnings
from pathlib import Path

import click

from dcarc_gen import __version__, api
from dcarc_gen.errors import DcarcError, SpecError, abbreviate

SPEC_KEY = "dcarc_gen.spec"  # the loaded spec, in click's shared context meta

EXIT_USER_ERROR = 2
EXIT_INTERNAL = 3


class _FinitePositive(click.ParamType):
    """A finite number > 0 (click's FloatRange lets nan and inf through)."""

    name = "number"

    def convert(self, value, param, ctx):
        from dcarc_gen.api.steps import ArgumentError, positive

        try:
            v = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        try:
            return positive(v, param.name if param is not None else "value")
        except ArgumentError as exc:  # the API's check; click names the option
            self.fail(exc.problem, param, ctx)


POSITIVE = _FinitePositive()


def _writable_parent(path: Path, hint: str) -> None:
    """Refuse an output file whose folder cannot be written, before any work is done."""
    if path.is_dir():
        raise DcarcError(f"{_short_path(path)}: is a folder; {hint} names the file to write")
    _writable_folder(path.parent, hint)


def _writable_folder(path: Path, hint: str) -> None:
    """Refuse an output folder that cannot be created or written, before any work is
    done (the API's check, :func:`dcarc_gen.api.steps.writable_folder`)."""
    from dcarc_gen.api.steps import writable_folder

    writable_folder(path, hint)


def _resolve_spec(spec: str) -> Path:
    """A spec path, or the name of a bundled example (``linear_motor``)."""
    try:
        return api.spec_path(spec)
    except FileNotFoundError as exc:
        raise click.BadParameter(str(exc), param_hint="SPEC") from None


def _short_path(path) -> str:
    """A path for a one-line message: each over-long component abbreviated."""
    text = os.fsdecode(path) if isinstance(path, (bytes, os.PathLike)) else str(path)
    return "/".join(abbreviate(part) for part in text.split("/"))


def _load(spec: str):
    """Load SPEC (file or bundled example) and remember it for the error handler."""
    spec_obj = api.load_spec(_resolve_spec(spec))
    click.get_current_context().meta[SPEC_KEY] = spec_obj
    return spec_obj


def _design(spec_obj) -> api.Design:
    """The design of a loaded spec; its notes (the unit hint of an implausible sample
    time) printed as warnings."""
    d = api.design(spec_obj)
    for note in d.notes:
        click.echo(f"warning: {note}", err=True)
    return d


def _numeric_failure(exc: Exception, spec_obj) -> SpecError | None:
    """A numerical failure (overflow, division by zero, singular matrix, non-finite
    input to a solver) as the user's error at the spec's most extreme number, or
    None when no number of the spec is extreme (then it is treated as a bug)."""
    np = sys.modules.get("numpy")
    text = str(exc).lower()
    if isinstance(exc, OverflowError):
        what = "overflows"
    elif isinstance(exc, ZeroDivisionError):
        what = "divides by zero"
    elif isinstance(exc, FloatingPointError):
        what = "fails in floating point"
    elif np is not None and isinstance(exc, np.linalg.LinAlgError):
        what = "meets a singular or ill-conditioned matrix"
    elif isinstance(exc, ValueError) and "inf" in text and "nan" in text:
        what = "produces infinities or NaNs"
    else:
        return None
    if spec_obj is None:
        return None
    from dcarc_gen.spec.schema import source_map

    smap = source_map(spec_obj)
    found = smap.extreme_number()
    if found is None:
        return None
    path, value = found
    unit = " (seconds)" if path == ("controller", "sample_time") else ""
    return smap.error(path, f"the computation {what} with this value ({value:g}); check "
                      f"the number and its unit{unit}")


class _Group(click.Group):
    def invoke(self, ctx):
        try:
            with warnings.catch_warnings():
                if not ctx.params.get("debug"):  # numpy/scipy noise would break the one line
                    warnings.simplefilter("ignore", RuntimeWarning)
                return super().invoke(ctx)
        except DcarcError as exc:
            click.echo(f"error: {exc}", err=True)
            ctx.exit(EXIT_USER_ERROR)
        except (click.exceptions.Exit, click.ClickException, click.Abort):
            raise
        except OSError as exc:  # the user's file system: a path that cannot be written or read
            where = f"{_short_path(exc.filename)}: " if exc.filename else ""
            click.echo(f"error: {where}{exc.strerror or exc}", err=True)
            ctx.exit(EXIT_USER_ERROR)
        except Exception as exc:  # an internal bug: say so, briefly
            user = _numeric_failure(exc, ctx.meta.get(SPEC_KEY))
            if user is not None:
                if ctx.params.get("debug"):
                    traceback.print_exc()
                click.echo(f"error: {user}", err=True)
                ctx.exit(EXIT_USER_ERROR)
            if ctx.params.get("debug"):
                traceback.print_exc()
            click.echo(f"internal error ({type(exc).__name__}): {exc} -- please report it; "
                       "rerun with --debug for the traceback", err=True)
            ctx.exit(EXIT_INTERNAL)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dcarc-gen")
@click.option("--debug", is_flag=True, help="Show tracebacks of internal errors.")
def main(debug: bool) -> None:
    """Derive Desired Compensation Adaptive Robust Controllers (B. Yao) from a YAML
    plant spec, check them against the theory and the sampled loop.

    SPEC is a YAML file or the name of a bundled example (see `dcarc-gen examples`).
    """


@main.command()
@click.argument("spec")
@click.option("--json", "as_json", is_flag=True, help="Print the design as JSON.")
def check(spec: str, as_json: bool) -> None:
    """Design the controller for SPEC and print the design report.

    Exit status 0: the design is valid (warnings may be printed); 2: the spec is
    invalid or the sampled loop cannot bear the gains the theory asks for.
    """
    spec_obj = _load(spec)  # before the design's heavy imports: a bad spec is refused fast
    d = _design(spec_obj)
    if as_json:
        click.echo(json.dumps(d.to_dict(), indent=2, allow_nan=False))
    else:
        click.echo(d.report(), nl=False)


@main.command()
@click.argument("spec")
@click.option("-o", "--out", "out_dir", required=True,
              type=click.Path(path_type=Path),
              help="Output folder; the controller goes to OUT/<name>/.")
@click.option("--precision", type=click.Choice(["double", "single"]), default="double",
              show_default=True, help="dcarc_real type, literals and math functions.")
@click.option("--table", "table_end", type=float, default=None, metavar="T_END",
              help="Also emit an off-line table of y_d and φ_d for t = 0..T_END and step_k().")
@click.option("--footprint", is_flag=True,
              help="Measure Cortex-M4 text/data/bss and stack (arm-none-eabi-gcc), and the "
                   "instructions and cycles per step on an emulated Cortex-M4F (unicorn), "
                   "into the README.")
@click.option("--clock", type=POSITIVE, default=168e6,
              show_default=True, metavar="HZ",
              help="With --footprint: core clock for the largest sample rate that fits a "
                   "50 % CPU budget.")
@click.option("--force", is_flag=True,
              help="Overwrite generated files edited by hand (and your files of the same "
                   "names); write into a folder dcarc-gen did not generate.")
@click.option("--fmu", is_flag=True,
              help="Also write <name>.fmu: an FMI 2.0 co-simulation FMU with C sources.")
@click.option("--misra", is_flag=True,
              help="Check the C with cppcheck's MISRA C:2012 addon; the report goes into the "
                   "README.")
def generate(spec: str, out_dir: Path, precision: str, table_end: float | None,
             footprint: bool, clock: float, force: bool, fmu: bool = False,
             misra: bool = False) -> None:
    """Generate embedded C (and a Python driver) for SPEC into OUT/<name>/.

    Regenerating replaces only the files dcarc-gen wrote (listed in
    OUT/<name>/dcarc-manifest.sha256) and keeps every other file there.
    """
    spec_obj = _load(spec)
    _writable_folder(out_dir, "-o/--out")
    ctx = click.get_current_context()
    if not footprint and ctx.get_parameter_source("clock") != click.core.ParameterSource.DEFAULT:
        raise click.UsageError("--clock sets the clock of --footprint's sample-rate figure; "
                               "give --footprint too")
    from dcarc_gen.codegen.render import float32_notes

    d = _design(spec_obj)
    for line in d.warnings:
        click.echo(f"warning: {line}", err=True)
    if precision == "single":
        for line in float32_notes(d.core):
            click.echo(f"note: {line}", err=True)
    folder = api.generate(d, out_dir, precision=precision, table=table_end,
                          footprint=footprint, clock=clock, fmu=fmu, misra=misra, force=force)
    if misra:
        from dcarc_gen.codegen.misra import report_line

        click.echo(report_line(folder), err=True)
    click.echo(str(folder))


@main.command()
@click.argument("spec")
@click.option("--scenarios", "scenarios_file", type=click.Path(dir_okay=False, exists=True),
              help="YAML file with a 'scenarios:' list (default: the spec's scenarios).")
@click.option("--runs", type=click.IntRange(1, 100000), default=None,
              help="Monte Carlo: this many random scenarios instead.")
@click.option("--duration", type=POSITIVE, default=2.0,
              show_default=True, help="Duration of each Monte Carlo run [s] (with --runs).")
@click.option("--jobs", type=click.IntRange(1, 256), default=None,
              help="Parallel processes for --runs (default: all cores).")
@click.option("--backend", type=click.Choice(["c", "python"]), default="c", show_default=True,
              help="c: the compiled generated controller; python: the CasADi reference.")
@click.option("--out", "out_dir", type=click.Path(path_type=Path),
              default=None,
              help="Write signals (NPZ), plots (PNG), results.json and report.md here.")
@click.option("--seed", type=int, default=0, show_default=True, help="Monte Carlo seed.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="With --runs: run on the Dask distributed cluster whose scheduler is at "
                   "ADDRESS (tcp://host:8786) instead of a local pool (same results).")
def simulate(spec, scenarios_file, runs, duration, jobs, backend, out_dir, seed,
             scheduler) -> None:
    """Simulate SPEC in closed loop and check it against the theorem that applies
    (Theorem 3; Theorem 2 for n = 1 without compensator, Theorem 4 with input dynamics).

    V/bound is judged over t > 0 (V(0) is reported separately); θ̂ errors are in
    units of the box width. With --out: signals (NPZ), plots (PNG), results.json and
    report.md. Exit status 1 when any check fails or a scenario breaks the spec's
    assumptions.
    """
    if scheduler is not None and runs is None:
        raise click.UsageError("--scheduler runs a Monte Carlo campaign: give --runs N")
    if scheduler is not None and jobs is not None:
        raise click.UsageError("--jobs sets the local pool's processes; with --scheduler the "
                               "cluster's workers run the campaign")
    if runs is not None and backend != "c":
        raise click.UsageError("--runs (Monte Carlo) runs the compiled C controller; "
                               "--backend python is for scenario runs")
    spec_obj = _load(spec)
    if out_dir is not None:
        _writable_folder(out_dir, "--out")
    # a scenario file is checked against the spec before the design's work
    scenarios = api.load_scenarios(scenarios_file, spec_obj) if scenarios_file else None
    d = _design(spec_obj)
    outcome = api.simulate(d, scenarios, backend, out_dir, runs=runs, duration=duration,
                           jobs=jobs, seed=seed, progress=True, scheduler=scheduler)
    click.echo(outcome.text, nl=False)
    if not outcome.passed:
        click.echo("error: some checks failed (see above)", err=True)
        raise SystemExit(1)


@main.command()
@click.argument("spec")
@click.option("--gammas", default="0.1,1,10", show_default=True,
              help="Comma-separated scale factors applied to the spec's Γ.")
@click.option("--noise", "noise_items", multiple=True, metavar="STATE=SIGMA",
              help="Measurement noise σ per state (default: 0.2 % of the last state's range).")
@click.option("--duration", type=POSITIVE, default=3.0, show_default=True,
              help="Duration of each run [s].")
@click.option("--runs", type=click.IntRange(1, 1000), default=3, show_default=True,
              help="Paired runs (seeds: true θ, Δ and noise) per law, Γ and noise setting; "
                   "a verdict needs 2 or more.")
@click.option("--out", "out_dir", type=click.Path(path_type=Path),
              default=None, help="Write comparison.csv, comparison.png and report.md here.")
def compare(spec, gammas, noise_items, duration, runs, out_dir) -> None:
    """DCARC vs ARC vs DRC on the same plant with identical gains (theory §5, claims 3-4).

    Only the law and Γ differ. With input dynamics ARC has no backstepping form:
    DCARC is compared with DRC. A law "did better" on a metric only when the
    difference exceeds the run-to-run spread over the paired runs; else the verdict
    is "no clear winner" (docs/verification.md).
    """
    spec_obj = _load(spec)
    if out_dir is not None:
        _writable_folder(out_dir, "--out")
    from dcarc_gen.api.steps import ArgumentError, gamma_scales, noise_setting

    try:
        scales = gamma_scales(float(g) for g in gammas.split(","))
    except ArgumentError as exc:
        raise click.BadParameter(f"{exc.problem} ({gammas!r})", param_hint="--gammas") from None
    except ValueError:
        raise click.BadParameter(f"expected numbers separated by commas, got {gammas!r}",
                                 param_hint="--gammas") from None
    noise = None
    if noise_items:
        noise = {}
        for item in noise_items:
            key, _, val = item.partition("=")
            try:
                noise[key] = float(val)
            except ValueError:
                raise click.BadParameter(f"expected STATE=SIGMA, got {item!r}",
                                         param_hint="--noise") from None
        try:
            noise_setting(spec_obj, noise)
        except ArgumentError as exc:
            raise click.BadParameter(exc.problem, param_hint="--noise") from None
    outcome = api.compare(spec_obj, scales, noise, duration, runs, out_dir)
    click.echo(outcome.text, nl=False)


@main.command()
@click.argument("spec")
@click.option("--accuracy", type=POSITIVE, required=True, metavar="E",
              help="Wanted guaranteed final |e_1| (Theorem 3/4, through P_ξ).")
@click.option("--rate", type=POSITIVE, default=None, metavar="R", help="Minimum λ_V.")
@click.option("--u-max", "u_max", type=POSITIVE, default=None, metavar="U",
              help="Limit on |u| along the reference for every θ in the box, and on the "
                   "simulated command of the tuned design.")
@click.option("-o", "--out", "out", type=click.Path(path_type=Path),
              default=None, help="Write the tuned spec here (and a trade-off plot beside it).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--maxiter", type=click.IntRange(1, 1000), default=25, show_default=True,
              help="Generations of the differential evolution.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Design the candidates on the Dask distributed cluster whose scheduler is "
                   "at ADDRESS (tcp://host:8786); the search and its result are the same.")
@click.option("--cpu", type=click.Choice(["cortex-m4", "cortex-m0plus"]), default=None,
              help="With --clock: the step's emulated cycles must fit 50 % of the sample "
                   "time on this core.")
@click.option("--clock", type=POSITIVE, default=None, metavar="HZ",
              help="Core clock of --cpu [Hz].")
@click.option("--initial-error", "initial_error", type=click.FloatRange(min=0), default=None,
              metavar="E0", help="Worst-case |e_1(0)| of the closed-loop check (default: the "
                                 "scenarios' largest, at least 2 % of the x_1 domain).")
@click.option("--no-verify", "no_verify", is_flag=True,
              help="Skip the closed-loop simulation of the finalists.")
def tune(spec, accuracy, rate, u_max, out, seed, maxiter, quiet, scheduler, cpu=None,
         clock=None, initial_error=None, no_verify=False) -> None:
    """Search poles, k_ξ, ε, Q_ξ (and Γ, ε_u, g_u) for a design certified to |e_1| ≤ E that
    the sampled loop bears and that passes its closed-loop runs (docs/tuning.md).

    Exit status 1 when no design exists: the binding constraint, the best accuracy
    reachable at this sample time and the longest sample time that reaches E are printed.
    """
    spec_obj = _load(spec)
    if out is not None:
        _writable_parent(out, "-o/--out")
    if (cpu is None) != (clock is None):
        raise click.UsageError("--cpu and --clock go together")
    result = api.tune(spec_obj, accuracy, rate, u_max, seed=seed, maxiter=maxiter,
                      progress=not quiet, scheduler=scheduler, verify=not no_verify,
                      initial_error=initial_error, cpu=cpu, clock=clock)
    click.echo(result.text, nl=False)
    if not result.feasible:
        click.echo(f"error: no design reaches |e_1| ≤ {accuracy:g} at T = "
                   f"{result.spec.controller.sample_time:g} s (binding: {result.binding})",
                   err=True)
        raise SystemExit(1)
    if out is not None:
        result.save(out)
        click.echo(f"tuned spec: {out}")


@main.command()
def schema() -> None:
    """Print the JSON Schema of the spec format (for editor completion)."""
    from dcarc_gen.spec.schema import json_schema

    click.echo(json.dumps(json_schema(), indent=2, sort_keys=True))


@main.command()
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
              default=Path("dcarc-demo"), show_default=True,
              help="Folder for the generated controller and the verification report.")
@click.option("--force", is_flag=True, help="Regenerate over hand-edited generated files.")
def demo(out_dir: Path, force: bool) -> None:
    """Generate, compile, simulate and report the bundled linear-motor example.

    Writes OUT/linear_motor/ (the C and Python driver, compiled once to check that it
    builds) and OUT/report/ (plots, report.md, results.json of the closed-loop runs
    against the true plant), then prints the tracking error against the guarantee.
    """
    import tempfile

    from dcarc_gen.resources import example_path

    spec_obj = _load(str(example_path("linear_motor")))
    _writable_folder(out_dir, "--out")
    from dcarc_gen.codegen import build

    d = _design(spec_obj)
    folder = api.generate(d, out_dir, force=force)
    with tempfile.TemporaryDirectory() as tmp:
        build.compile_shared(folder, Path(tmp) / "libdemo.so")
    outcome = api.simulate(d, out=out_dir / "report")
    click.echo(f"design: {'CERTIFIED' if d.certified else 'NOT CERTIFIED'}, guaranteed final "
               f"|e_1| <= {d.e1_final_bound:.3g}; generated C in {folder} (compiled)")
    for r in outcome.runs:
        m = r.metrics
        click.echo(f"  {r.name}: {'PASS' if r.passed else 'FAIL'}, max |e_1| after the "
                   f"transient {m['max_abs_e1_after_transient']:.3g} (guaranteed "
                   f"{d.e1_final_bound:.3g}), peak |u| {m['max_abs_u']:.3g}")
    click.echo(f"report: {out_dir / 'report' / 'report.md'}")
    if not outcome.passed:
        click.echo("error: some checks failed (see the report)", err=True)
        raise SystemExit(1)


@main.command()
@click.option("--copy", "dest", type=click.Path(file_okay=False, path_type=Path),
              help="Copy the bundled examples into this folder.")
@click.option("--force", is_flag=True, help="With --copy: overwrite existing files.")
def examples(dest: Path | None, force: bool) -> None:
    """List the bundled example specs (or copy them with --copy DIR).

    --copy refuses to overwrite an existing file (unless --force) and never writes
    through a symbolic link.
    """
    from dcarc_gen.resources import example_names, example_path

    if dest is None:
        for name in example_names():
            click.echo(f"{name:20s} {example_path(name)}")
        return
    dest.mkdir(parents=True, exist_ok=True)
    targets = {dest / f"{name}.yaml": example_path(name) for name in example_names()}
    links = [t for t in targets if t.is_symlink()]
    if links:
        raise DcarcError(f"{links[0]} is a symbolic link; dcarc-gen does not write through "
                         "links: remove it, or copy into another folder")
    folders = [t for t in targets if t.is_dir()]
    if folders:
        raise DcarcError(f"{folders[0]} is a folder; move it away, or copy into another folder")
    existing = [t for t in targets if t.exists()]
    if existing and not force:
        more = f" (and {len(existing) - 1} more)" if len(existing) > 1 else ""
        raise DcarcError(f"{existing[0]}{more} exists; pass --force to overwrite, or copy "
                         "into another folder")
    for target, source in targets.items():
        _write_whole(target, source.read_bytes(), force)
        click.echo(str(target))


NO_HARD_LINKS = {errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.ENOSYS, errno.EMLINK}


def _write_whole(target: Path, data: bytes, overwrite: bool) -> None:
    """Write ``target`` whole from a temporary file beside it, never through a link.

    Without ``overwrite`` the file is linked into place, which fails if ``target``
    appeared meanwhile; with it, renamed over ``target`` (a link itself is replaced).
    """
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        if overwrite:
            os.replace(tmp, target)
        else:
            try:
                try:
                    os.link(tmp, target, follow_symlinks=False)
                except OSError as exc:  # no hard links here: create it exclusively
                    if isinstance(exc, FileExistsError) or exc.errno not in NO_HARD_LINKS:
                        raise
                    out = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW,
                                  0o666)
                    with os.fdopen(out, "wb") as f:
                        f.write(data)
            except FileExistsError:
                raise DcarcError(f"{target} exists; pass --force to overwrite, or copy into "
                                 "another folder") from None
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)


def run() -> None:  # pragma: no cover - console-script entry
    main(prog_name="dcarc-gen")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(run())
