"""``python -m dcarc_gen`` runs the CLI."""

from dcarc_gen.cli import run

run()
