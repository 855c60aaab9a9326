"""Type aliases shared by the design modules (annotations only, no behaviour)."""

from __future__ import annotations

from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

FloatArray: TypeAlias = NDArray[np.float64]
"""A real numpy array (vectors and matrices of the design)."""

ComplexArray: TypeAlias = NDArray[np.complex128]
"""A complex numpy array (requested poles)."""

InexactArray: TypeAlias = NDArray[np.inexact[Any]]
"""Real or complex, as ``numpy.linalg.eigvals`` returns (achieved poles)."""

SpecPath: TypeAlias = tuple[str | int, ...]
"""A field path inside the spec, e.g. ``("controller", "delta_phi", 0)``."""
