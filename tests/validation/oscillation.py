"""Measuring a sampled free oscillation: shared by the vehicle-mode validation tests."""
from __future__ import annotations

import numpy as np


def up_crossings(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Upward zero crossings of ``y`` (zero-mean) against ``x`` (time [s] or distance [m]).

    Returns the sample indices ``i`` with ``y[i] < 0 <= y[i + 1]`` and the crossing abscissae,
    linearly interpolated between those samples (same unit as ``x``).
    """
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    return i, x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i])


def cycle_amplitudes(y: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Largest |y| of each full cycle between consecutive up-crossing indices ``up``."""
    return np.array([np.abs(y[i:j]).max() for i, j in zip(up[:-1], up[1:])])
