"""dcarc-gen: Desired Compensation Adaptive Robust Control (B. Yao) code generator.

Pipeline, one subpackage a stage: spec (:mod:`dcarc_gen.spec`) -> design
(:mod:`dcarc_gen.design`) -> code generation (:mod:`dcarc_gen.codegen`) ->
verification (:mod:`dcarc_gen.verify`); then :mod:`dcarc_gen.tune` and the
command line :mod:`dcarc_gen.cli`. The theory is in ``docs/theory.md``.
"""

__version__ = "0.1.0"

from dcarc_gen.errors import DcarcError, SpecError

__all__ = ["__version__", "DcarcError", "SpecError"]
