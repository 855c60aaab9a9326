"""``python -m dcarc_gen`` runs the CLI."""

from .cli import run

run()
