"""Stage 4, verification: scenario resolution, closed-loop simulation (C and
Python backends), metrics and theorem checks, the harness and its plots."""

from dcarc_gen.verify.harness import compare, monte_carlo, run_one, simulate_scenarios

__all__ = ["compare", "monte_carlo", "run_one", "simulate_scenarios"]
