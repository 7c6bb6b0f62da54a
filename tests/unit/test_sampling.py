"""Time step against the output period (vtihomolog.definitions.sampling).

Reference: arithmetic. The recorder takes one sample per output period on the time-step grid
(vtihomolog.simulate, module docstring "Outputs"), so the period must be a whole number of steps
for evenly spaced samples, which the EN 14363 filters of vtihomolog.assess.filters require.
"""
from __future__ import annotations

import pytest

from vtihomolog.definitions.sampling import DEFAULT_OUTPUT_RATE, steps_per_output
from vtihomolog.errors import DefinitionError


@pytest.mark.parametrize("dt, rate, n", [
    (1e-4, 200.0, 50), (2e-4, 200.0, 25), (2.5e-4, 200.0, 20), (5e-5, 200.0, 100),
    (1.25e-5, 200.0, 400), (5e-3, 200.0, 1), (1e-4, 1000.0, 10), (2.5e-4, 400.0, 10),
])
def test_whole_steps_per_sample(dt, rate, n):
    assert steps_per_output(dt, rate) == n


@pytest.mark.parametrize("dt, rate, suggestions", [
    (3e-4, 200.0, ("0.000294118", "0.0003125")),     # 5 ms = 16.67 steps: 17 or 16 steps
    (4e-4, 200.0, ("0.000384615", "0.000416667")),   # 12.5 steps: 13 or 12 steps
])
def test_fractional_steps_are_refused_with_the_nearest_steps(dt, rate, suggestions):
    with pytest.raises(DefinitionError, match="not a whole number") as err:
        steps_per_output(dt, rate)
    for text in suggestions:
        assert text in str(err.value)


def test_period_shorter_than_the_step_is_refused():
    with pytest.raises(DefinitionError, match="shorter than the time step"):
        steps_per_output(1e-2, 200.0)


@pytest.mark.parametrize("dt, rate", [(0.0, 200.0), (-1e-4, 200.0), (1e-4, 0.0),
                                      (float("nan"), 200.0), (1e-4, float("inf"))])
def test_impossible_values_are_refused(dt, rate):
    with pytest.raises(DefinitionError, match="finite and > 0"):
        steps_per_output(dt, rate)


def test_default_output_rate_is_the_en14363_minimum():
    # EN 14363:2005 asks for at least 200 Hz sampling of the assessed signals
    assert DEFAULT_OUTPUT_RATE == 200.0
