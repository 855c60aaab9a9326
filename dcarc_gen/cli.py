"""The ``dcarc-gen`` command line.

Every error the user can cause (a bad spec, a design the sampled loop cannot
bear) prints one line naming the file, line and field, and exits with
status 2; nothing prints a traceback unless ``--debug`` is given.
"""

from __future__ import annotations

import json
import sys
import traceback
from pathlib import Path

import click

from . import __version__
from .errors import DcarcError

EXIT_USER_ERROR = 2
EXIT_INTERNAL = 3


def _resolve_spec(spec: str) -> Path:
    """A spec path, or the name of a bundled example (``linear_motor``)."""
    from .resources import example_names, example_path

    p = Path(spec)
    if p.is_file():
        return p
    try:
        return example_path(spec)
    except (KeyError, FileNotFoundError):
        pass
    raise click.BadParameter(f"no such file '{spec}' (bundled examples: "
                             f"{', '.join(example_names())})", param_hint="SPEC")


class _Group(click.Group):
    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except DcarcError as exc:
            click.echo(f"error: {exc}", err=True)
            ctx.exit(EXIT_USER_ERROR)
        except (click.exceptions.Exit, click.ClickException, click.Abort):
            raise
        except Exception as exc:  # an internal bug: say so, briefly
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
    from .design import design
    from .report import design_json, design_text
    from .spec import load_spec

    d = design(load_spec(_resolve_spec(spec)))
    if as_json:
        click.echo(json.dumps(design_json(d), indent=2, allow_nan=False))
    else:
        click.echo(design_text(d), nl=False)


@main.command()
@click.argument("spec")
@click.option("-o", "--out", "out_dir", required=True,
              type=click.Path(file_okay=False, path_type=Path),
              help="Output folder; the controller goes to OUT/<name>/.")
@click.option("--precision", type=click.Choice(["double", "single"]), default="double",
              show_default=True, help="dcarc_real type, literals and math functions.")
@click.option("--table", "table_end", type=float, default=None, metavar="T_END",
              help="Also emit an off-line table of y_d and φ_d for t = 0..T_END and step_k().")
def generate(spec: str, out_dir: Path, precision: str, table_end: float | None) -> None:
    """Generate embedded C (and a Python driver) for SPEC into OUT/<name>/."""
    from .codegen import CConfig, generate as gen
    from .design import design
    from .spec import load_spec

    path = _resolve_spec(spec)
    d = design(load_spec(path))
    for line in d.warnings:
        click.echo(f"warning: {line}", err=True)
    folder = gen(d, path.read_bytes(), out_dir, CConfig(precision=precision,
                                                         table_end=table_end))
    click.echo(str(folder))


@main.command()
def schema() -> None:
    """Print the JSON Schema of the spec format (for editor completion)."""
    from .spec import json_schema

    click.echo(json.dumps(json_schema(), indent=2, sort_keys=True))


@main.command()
@click.option("--copy", "dest", type=click.Path(file_okay=False, path_type=Path),
              help="Copy the bundled examples into this folder.")
def examples(dest: Path | None) -> None:
    """List the bundled example specs (or copy them with --copy DIR)."""
    from .resources import example_names, example_path

    for name in example_names():
        if dest is not None:
            dest.mkdir(parents=True, exist_ok=True)
            target = dest / f"{name}.yaml"
            target.write_bytes(example_path(name).read_bytes())
            click.echo(str(target))
        else:
            click.echo(f"{name:20s} {example_path(name)}")


def run() -> None:  # pragma: no cover - console-script entry
    main(prog_name="dcarc-gen")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(run())
