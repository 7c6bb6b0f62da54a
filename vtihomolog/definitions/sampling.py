"""Time step and output sampling of a run: the output period must be a whole number of steps.

The run records its signals on the time-step grid, one sample per output period (the contact
forces as their mean over the period). When the period is not a whole number of steps the
samples fall on the grid with a jitter of up to one step, the time axis is not uniform, and the
EN 14363 filters refuse it after the whole run has been simulated. :func:`steps_per_output`
refuses such a pair before anything is simulated.
"""
from __future__ import annotations

import math

from vtihomolog.errors import DefinitionError

#: output sampling rate of a run when none is given [Hz] (EN 14363: at least 200 Hz)
DEFAULT_OUTPUT_RATE = 200.0
#: relative tolerance on "a whole number of steps" (round-off of decimal inputs such as 2.5e-4)
WHOLE_STEPS_TOLERANCE = 1e-6


def steps_per_output(dt: float, output_rate: float) -> int:
    """Number of time steps in one output period.

    Parameters
    ----------
    dt : float
        Time step [s], > 0.
    output_rate : float
        Output sampling rate [Hz], > 0.

    Returns
    -------
    int
        ``n = 1 / (output_rate dt)``, >= 1.

    Raises
    ------
    DefinitionError
        If the output period is shorter than dt or not a whole number of steps (within
        :data:`WHOLE_STEPS_TOLERANCE`); the message names the nearest time steps that fit.
    """
    dt = float(dt)
    rate = float(output_rate)
    if not (dt > 0 and math.isfinite(dt) and rate > 0 and math.isfinite(rate)):
        raise DefinitionError(f"time step and output rate must be finite and > 0, got dt = {dt!r} s "
                              f"and {rate!r} Hz")
    period = 1.0 / rate
    n = period / dt
    if n < 1.0 - WHOLE_STEPS_TOLERANCE:
        raise DefinitionError(f"output period 1/{rate:g} Hz = {period:g} s is shorter than the time "
                              f"step dt = {dt:g} s")
    k = round(n)
    if abs(n - k) > WHOLE_STEPS_TOLERANCE * n:
        lo, hi = period / math.ceil(n), period / math.floor(n)
        raise DefinitionError(
            f"the output period 1/{rate:g} Hz = {period:g} s is {n:.4g} time steps of dt = {dt:g} s, "
            f"not a whole number: the samples would not be evenly spaced and the assessment's "
            f"filters would refuse them after the run; use a time step that divides the period, "
            f"e.g. {lo:.6g} s or {hi:.6g} s")
    return int(k)
