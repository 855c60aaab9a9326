"""Numerical options of the design: grid sizes and search limits, as plain data.

Every number the design samples with is here, so that a caller (``tune``, a
test, a script) chooses them explicitly instead of changing module globals.
The defaults are what ``dcarc-gen check`` and ``generate`` use.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class GridOptions:
    """A grid over the operating domain × the time window.

    Parameters
    ----------
    points : int
        Target number of state points (all axes together); each axis gets
        ``points ** (1/dim)`` rounded, clipped to [3, ``max_per_axis``].
    max_per_axis : int
        Largest number of points on one state axis.
    time_points : int
        Points on the time axis when the expressions depend on t.
    """

    points: int = 4096
    max_per_axis: int = 41
    time_points: int = 64

    def per_axis(self, dim: int) -> int:
        """Points on each of ``dim`` state axes."""
        return int(min(self.max_per_axis, max(3, round(self.points ** (1.0 / dim)))))


@dataclass(frozen=True)
class DesignOptions:
    """Sampling and search settings of :func:`dcarc_gen.design.design`.

    Parameters
    ----------
    grid_xi, grid_zu : GridOptions
        Grids on which the gain of the ξ stage (theory §3) and of the z_u stage
        (theory §4, over x and u) are evaluated.
    reference_samples : int
        Time samples of the check that x_d(t) stays in the domain.
    feedforward_samples : int
        Time samples of the range of α_a over Ω_θ.
    gain_sweep : int
        Gains (log-spaced over the domain's range) at which the sampled
        linear loop's spectral radius is computed.
    frozen_time_points : int
        Times of the frozen-time linearisation of the backstepping loop.
    proof_boxes : int or None
        Interval boxes of each proved gain maximum (None: the full budget of
        :mod:`dcarc_gen.design.proofs`). A smaller budget gives a looser, still sound,
        bound: ``tune`` searches with it and proves its winners with the full one.
    bearable_gain : bool
        Search the largest total gain the sampled linear loop bears (for the refusal's
        message; a search does without it).
    q_scale : float
        Factor on the automatic Q_ξ (``Q_xi: auto``; a searched knob of ``tune``, which
        writes the resulting Q_ξ into the tuned spec).
    """

    grid_xi: GridOptions = field(default_factory=GridOptions)
    grid_zu: GridOptions = field(default_factory=lambda: GridOptions(4096, 25, 16))
    reference_samples: int = 4001
    feedforward_samples: int = 801
    gain_sweep: int = 25
    frozen_time_points: int = 9
    proof_boxes: int | None = None
    bearable_gain: bool = True
    q_scale: float = 1.0

    @classmethod
    def coarse(cls) -> DesignOptions:
        """A cheaper design for searches (``tune``): grids of 256 points × 16 times, gain
        maxima proved with 2 interval boxes."""
        return cls(grid_xi=GridOptions(256, 41, 16), grid_zu=GridOptions(256, 25, 8),
                   gain_sweep=5, proof_boxes=2, bearable_gain=False)
