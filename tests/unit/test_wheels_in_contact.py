"""Wheels in contact and the count of lost contacts per track step
(vtihomolog.track.flexible._coupled_kernel.wheels_in_contact, used by
FlexibleTrackContact._count_separations).

Reference: the numpy expression the coupling used before (flags of a wheel's contact points
summed, > 0.5; lost = previously in contact and not now), on random flag patterns.
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.contact.wheel_rail import PT_COLUMNS
from vtihomolog.track.flexible._coupled_kernel import wheels_in_contact

COL = PT_COLUMNS.index("in_contact")


def numpy_reference(pt, previous):
    now = pt[..., COL].sum(axis=2) > 0.5
    return now, int(np.count_nonzero(previous & ~now))


@pytest.mark.parametrize("seed", range(5))
def test_matches_the_numpy_expression(seed):
    rng = np.random.default_rng(seed)
    pt = rng.normal(size=(4, 2, 2, len(PT_COLUMNS)))
    pt[..., COL] = rng.integers(0, 2, size=(4, 2, 2))      # flags 0 / 1 per contact point
    previous = rng.integers(0, 2, size=(4, 2)).astype(bool)
    out = np.empty((4, 2), bool)
    lost = wheels_in_contact(pt, COL, previous, out)
    now, lost_ref = numpy_reference(pt, previous)
    np.testing.assert_array_equal(out, now)
    assert lost == lost_ref


def test_a_wheel_that_keeps_one_point_is_in_contact():
    pt = np.zeros((1, 2, 2, len(PT_COLUMNS)))
    pt[0, 0, 1, COL] = 1.0                   # left wheel: flange point only
    previous = np.array([[True, True]])
    out = np.empty((1, 2), bool)
    assert wheels_in_contact(pt, COL, previous, out) == 1    # the right wheel lost it
    np.testing.assert_array_equal(out, [[True, False]])
