"""dcarc-gen: Desired Compensation Adaptive Robust Control (B. Yao) code generator.

Pipeline, one subpackage a stage: spec (:mod:`dcarc_gen.spec`) -> design
(:mod:`dcarc_gen.design`) -> code generation (:mod:`dcarc_gen.codegen`) ->
verification (:mod:`dcarc_gen.verify`); then :mod:`dcarc_gen.tune`, and on top the
Python API (:mod:`dcarc_gen.api`, ``docs/api.md``) and the command line
:mod:`dcarc_gen.cli`. The theory is in ``docs/theory.md``.

The API's names are attributes of this package, imported on first use (``import
dcarc_gen`` itself loads neither CasADi nor numpy)::

    import dcarc_gen
    d = dcarc_gen.design("linear_motor")

``dcarc_gen.design`` and ``dcarc_gen.tune`` are also the stage modules of those names;
calling them calls :func:`dcarc_gen.api.design` and :func:`dcarc_gen.api.tune`.
"""

import sys
import types

__version__ = "0.1.0"

from dcarc_gen.errors import DcarcError, SpecError

API_NAMES = ("Comparison", "Design", "Run", "Simulation", "Tuning", "compare", "design",
             "generate", "initial_state", "load_driver", "load_scenarios", "load_spec",
             "plant_iosystem", "simulate", "tune")
STAGE_AND_API = ("design", "tune")  # a stage module and an API function of the same name

__all__ = ["__version__", "DcarcError", "SpecError", *API_NAMES]


def _api():
    from dcarc_gen import api  # the top layer, on first use only

    return api


class _CallableStage(types.ModuleType):
    """A stage module whose name is also an API function: calling it calls the function."""

    def __call__(self, *args, **kwargs):
        return getattr(_api(), self.__name__.rpartition(".")[2])(*args, **kwargs)


class _Package(types.ModuleType):
    """This package: a stage module named like an API function becomes callable when it is
    imported (the import system sets it as an attribute here)."""

    def __setattr__(self, name, value):
        if name in STAGE_AND_API and type(value) is types.ModuleType:
            value.__class__ = _CallableStage
        super().__setattr__(name, value)


def __getattr__(name):
    if name in STAGE_AND_API:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    if name in API_NAMES:
        return getattr(_api(), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(API_NAMES))


sys.modules[__name__].__class__ = _Package
