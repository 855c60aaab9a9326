"""Stage 2, the design: symbolic model, linear part, bounds, adaptation, the law
stages (normal form, backstepping), the sampled-data check and the report."""

from dcarc_gen.design.pipeline import Design, design

__all__ = ["Design", "design"]
