"""dcarc-gen: Desired Compensation Adaptive Robust Control (B. Yao) code generator.

Pipeline: spec (:mod:`dcarc_gen.spec`) -> symbolic model (:mod:`dcarc_gen.model`)
-> design (:mod:`dcarc_gen.design`) -> report (:mod:`dcarc_gen.report`).
"""

__version__ = "0.1.0"

from dcarc_gen.errors import DcarcError, SpecError

__all__ = ["__version__", "DcarcError", "SpecError"]
