"""Running pad-force extrema per (rail, pad slot) (vtihomolog.track.flexible.coupling).

Reference: a plain Python loop over the values (max and min of every value that falls in a
cell), for windows with one pad per slot and with two pads in one slot.
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.track.flexible.coupling import slots_unique, update_extrema


def loop_reference(maximum, minimum, rail, slot, values):
    mx, mn = maximum.copy(), minimum.copy()
    for r, s, v in zip(rail, slot, values):
        mx[r, s] = max(mx[r, s], v)
        mn[r, s] = min(mn[r, s], v)
    return mx, mn


@pytest.mark.parametrize("repeat", [False, True])
def test_extrema_match_the_loop(repeat):
    rng = np.random.default_rng(3)
    rail = np.repeat([0, 1], 6)
    slot = np.tile(np.arange(2, 8), 2)
    if repeat:
        slot[3] = slot[2]          # two pads of rail 0 in one slot
    assert slots_unique(rail, slot) is (not repeat)
    maximum = rng.normal(0.0, 1e3, (2, 10))
    minimum = maximum - 5e3
    for _ in range(4):             # several passages of the window
        values = rng.normal(0.0, 1e4, rail.size)
        ref = loop_reference(maximum, minimum, rail, slot, values)
        update_extrema(maximum, minimum, rail, slot, values, slots_unique(rail, slot))
        np.testing.assert_array_equal(maximum, ref[0])
        np.testing.assert_array_equal(minimum, ref[1])


def test_plain_indexing_with_a_repeated_slot_would_lose_a_value():
    # why the repeated case needs ufunc.at: fancy assignment keeps only one of the two values
    rail = np.array([0, 0])
    slot = np.array([4, 4])
    values = np.array([7.0, 3.0])
    mx, mn = np.zeros((2, 6)), np.full((2, 6), 10.0)
    update_extrema(mx, mn, rail, slot, values, unique=True)
    assert not (mx[0, 4] == 7.0 and mn[0, 4] == 3.0)
    mx, mn = np.zeros((2, 6)), np.full((2, 6), 10.0)
    update_extrema(mx, mn, rail, slot, values, unique=False)
    assert mx[0, 4] == 7.0 and mn[0, 4] == 3.0
