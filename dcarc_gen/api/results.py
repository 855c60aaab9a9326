"""What :func:`dcarc_gen.simulate`, :func:`dcarc_gen.compare` and :func:`dcarc_gen.tune`
return: verdicts, metrics and the signals as numpy arrays."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


@dataclass(frozen=True, eq=False)
class Run:
    """One closed-loop run: the checks of the theorem, the metrics and the signals.

    Attributes
    ----------
    name, theorem : str
        The scenario's name; the theorem checked (e.g. ``"Theorem 3 [38]"``).
    passed, valid_scenario : bool
        Every check passed; the scenario kept to the spec's assumptions.
    checks : dict
        name -> (passed or None for n/a, detail).
    metrics : dict
        name -> value (``max_abs_e1_after_transient``, ``max_abs_u``, ``V_over_bound_max``,
        … as in ``results.json``).
    t : ndarray, shape (N + 1,)
        Sample times k·T.
    x, theta_hat, xc : ndarray, shape (N + 1, ·)
        True plant state, θ̂ and x_c before each step (and after the last).
    u, codes : ndarray, shape (N,)
        The command of each step and its status code (0: OK).
    e, V, V_bound, e1_bound : ndarray
        Tracking errors e = x − x_d, V of the theorem and its bound, the |e_1| bound.
    Delta, delta, noise : ndarray
        The true Δ and its bound δ along the run, the measurement noise added.

    The signals are None for Monte Carlo runs (only their metrics are kept).
    """

    name: str
    theorem: str
    passed: bool
    valid_scenario: bool
    checks: dict
    metrics: dict
    violations: tuple[str, ...] = ()
    t: np.ndarray | None = field(default=None, repr=False)
    x: np.ndarray | None = field(default=None, repr=False)
    u: np.ndarray | None = field(default=None, repr=False)
    theta_hat: np.ndarray | None = field(default=None, repr=False)
    xc: np.ndarray | None = field(default=None, repr=False)
    codes: np.ndarray | None = field(default=None, repr=False)
    e: np.ndarray | None = field(default=None, repr=False)
    V: np.ndarray | None = field(default=None, repr=False)
    V_bound: np.ndarray | None = field(default=None, repr=False)
    e1_bound: np.ndarray | None = field(default=None, repr=False)
    Delta: np.ndarray | None = field(default=None, repr=False)
    delta: np.ndarray | None = field(default=None, repr=False)
    noise: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def of(cls, result: Any, log: Any = None) -> Run:
        """From the harness's :class:`~dcarc_gen.verify.metrics.RunResult` (and its log)."""
        sig = result.signals or {}
        arrays: dict[str, Any] = {}
        if log is not None:
            arrays = {k: np.asarray(getattr(log, k)) for k in
                      ("t", "x", "u", "theta_hat", "xc", "codes", "Delta", "delta", "noise")}
        if sig:
            arrays.update(e=np.asarray(sig["e"]), V=np.asarray(sig["V"]),
                          V_bound=np.asarray(sig["bound"]),
                          e1_bound=np.asarray(sig["e1_bound"]))
        return cls(name=result.name, theorem=result.theorem, passed=bool(result.passed),
                   valid_scenario=bool(result.valid_scenario), checks=dict(result.checks),
                   metrics=dict(result.metrics), violations=tuple(result.violations),
                   **arrays)


@dataclass(frozen=True, eq=False)
class Simulation:
    """The runs of :func:`dcarc_gen.simulate` and the report ``dcarc-gen simulate`` prints.

    Attributes
    ----------
    runs : list of Run
    text : str
        The report (Markdown), as printed.
    files : list of Path
        What was written (with ``out``).
    """

    runs: list[Run]
    text: str
    files: list[Path] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Every check of every run passed."""
        return all(r.passed for r in self.runs)

    def metric(self, name: str) -> np.ndarray:
        """One metric over the runs (e.g. of a Monte Carlo campaign)."""
        return np.array([r.metrics[name] for r in self.runs], dtype=float)

    def __getitem__(self, key: int | str) -> Run:
        """A run by position or by name."""
        if isinstance(key, str):
            for r in self.runs:
                if r.name == key:
                    return r
            raise KeyError(key)
        return self.runs[key]

    def __len__(self) -> int:
        return len(self.runs)


@dataclass(frozen=True, eq=False)
class Comparison:
    """DCARC vs ARC vs DRC (:func:`dcarc_gen.compare`).

    Attributes
    ----------
    rows : list of dict
        One row per run: law, gamma_scale, noise, run, seed, the summary metrics, passed.
    summary : list of dict
        Mean and standard deviation over the paired runs of each (law, Γ, noise).
    text : str
        The report with the verdicts, as ``dcarc-gen compare`` prints it.
    files : list of Path
    """

    rows: list[dict]
    summary: list[dict]
    text: str
    files: list[Path] = field(default_factory=list)

    def column(self, name: str, law: str | None = None, noise: bool | None = None
               ) -> np.ndarray:
        """A column of :attr:`rows` (optionally of one law and noise setting)."""
        return np.array([r[name] for r in self.rows if (law is None or r["law"] == law)
                         and (noise is None or r["noise"] == noise)], dtype=float)


@dataclass(frozen=True, eq=False)
class Tuning:
    """What :func:`dcarc_gen.tune` found.

    Attributes
    ----------
    feasible : bool
        A design meets every constraint.
    spec : Spec
        The tuned spec (the best candidate's when nothing is feasible).
    binding : str
        The constraint with the least margin.
    margins : dict
        Constraint -> margin (a log-ratio, ≥ 0 when met).
    best_accuracy, longest_sample_time : float
        When infeasible: the best guaranteed |e_1| at this T, the longest T reaching it.
    text : str
        The report ``dcarc-gen tune`` prints.
    result : dcarc_gen.tune.TuneResult
        Everything the search returned.
    """

    feasible: bool
    spec: Any
    binding: str
    margins: dict
    best_accuracy: float
    longest_sample_time: float
    text: str
    result: Any = field(repr=False)
    spec_text: str | None = field(default=None, repr=False)

    def save(self, path: str | Path) -> list[Path]:
        """Write the tuned spec (the original's comments kept) and the accuracy-vs-sample-time
        plot beside it (same name, ``.png``); returns both paths."""
        from dcarc_gen.tune import tradeoff_plot, tuned_yaml

        if self.spec_text is None:
            raise ValueError("the spec was not loaded from text: there is no YAML to tune")
        path = Path(path)
        path.write_text(tuned_yaml(self.spec_text, self.result))
        tradeoff_plot(self.result, path.with_suffix(".png"))
        return [path, path.with_suffix(".png")]
