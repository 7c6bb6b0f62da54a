"""Time-weighted output window means with retried and halved engine steps
(:class:`vtihomolog.simulate.OutputWindowMean`).

Reference: hand-computed means of a piecewise-constant signal over the windows
``[t_k - T/2, t_k + T/2)`` (the mean value of a step function over an interval: the sum of
value x overlap length divided by the window length covered). Tolerance 1e-12 (round-off).
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.errors import DefinitionError
from vtihomolog.simulate import OutputWindowMean


def _m(w, k):
    return w.means()[k][0][0]


def test_retried_attempt_is_dropped_and_steps_weigh_their_length():
    """dt = 1 s, T = 4 s, t_0 = 0: windows [-2, 2), [2, 6), [6, 10).

    Steps (start, length, value): (0, 1, 1); the attempt (1, 1, 100) is rejected; (1, 0.5, 2);
    (1.5, 1, 5) crosses the edge at 2 (0.5 s in each window); (2.5, 1, 6), (3.5, 1, 7),
    (4.5, 1, 8); (5.5, 1, 9) crosses the edge at 6; (6.5, 1, 10) is still open.

    Window 0: (1 x 1 + 0.5 x 2 + 0.5 x 5) / 2 = 2.25.
    Window 1: (0.5 x 5 + 6 + 7 + 8 + 0.5 x 9) / 4 = 7.0.
    Window 2, open: (0.5 x 9 + 1 x 10) / 1.5 = 9.6667; with the last attempt retracted: 9.
    An unweighted mean of every call would give window 0 (1 + 100 + 2 + 5) / 4 = 27.
    """
    w = OutputWindowMean(t_start=0.0, period=4.0, dt=1.0)
    w.add(0.0, np.array([1.0]))                       # step length defaults to dt
    w.add(1.0, np.array([100.0]), step=1.0)
    w.retract()                                       # that attempt was rejected
    w.add(1.0, np.array([2.0]), step=0.5)
    for start, value in ((1.5, 5.0), (2.5, 6.0), (3.5, 7.0), (4.5, 8.0), (5.5, 9.0), (6.5, 10.0)):
        w.add(start, np.array([value]), step=1.0)
    assert _m(w, 0) == pytest.approx(2.25, abs=1e-12)
    assert _m(w, 1) == pytest.approx(7.0, abs=1e-12)
    assert _m(w, 2) == pytest.approx(14.5 / 1.5, abs=1e-12)
    # means() does not commit the last value: a later retract still drops it
    w.retract()
    assert _m(w, 2) == pytest.approx(9.0, abs=1e-12)
    assert w.retracted == 2


def test_on_the_grid_every_step_weighs_the_same():
    """Steps of dt on the grid: the weighted mean is the plain mean of the steps whose middle
    lies in the window (window 0 of t_0 = 1, T = 0.01, dt = 0.001: steps 995..1004, mean 999.5),
    also when a retried attempt and its two halves sit inside it: the halves (start 1.000,
    0.0005 each, values 1000 and 3000) weigh one step of their mean 2000."""
    w = OutputWindowMean(t_start=1.0, period=0.01, dt=0.001)
    for i in range(990, 1000):
        w.add(i * 0.001, np.array([float(i)]))
    w.add(1.0, np.array([-7.0e6]))
    w.retract()
    w.add(1.0, np.array([1000.0]), step=0.0005)
    w.add(1.0005, np.array([3000.0]), step=0.0005)
    for i in range(1001, 1010):
        w.add(i * 0.001, np.array([float(i)]))
    expected = (sum(range(995, 1000)) + 2000.0 + sum(range(1001, 1005))) / 10
    assert _m(w, 0) == pytest.approx(expected, abs=1e-9)


def test_several_arrays_keep_their_shapes():
    """T = 2 s, t_0 = 0: window 0 is [-1, 1). Steps (-0.5, 0.5 s) and (0, 1.5 s), the second
    with 1 s in window 0 and 0.5 s in window 1: window 0 = (0.5 x 1 + 1 x 3) / 1.5 for the
    first array, (0.5 x 3 + 1 x 5) / 1.5 for the second; window 1 = the second step's values."""
    w = OutputWindowMean(0.0, 2.0, 1.0)
    w.add(-0.5, np.ones((2, 2)), np.array([3.0]), step=0.5)
    w.add(0.0, 3 * np.ones((2, 2)), np.array([5.0]), step=1.5)
    a, b = w.means()[0]
    assert a.shape == (2, 2) and b.shape == (1,)
    np.testing.assert_allclose(a, (0.5 * 1 + 1.0 * 3) / 1.5, rtol=1e-12)
    np.testing.assert_allclose(b, (0.5 * 3 + 1.0 * 5) / 1.5, rtol=1e-12)
    a1, b1 = w.means()[1]
    np.testing.assert_allclose(a1, 3.0, rtol=1e-12)
    np.testing.assert_allclose(b1, 5.0, rtol=1e-12)


def test_bad_step_length_is_refused():
    w = OutputWindowMean(0.0, 5e-3, 1e-4)
    with pytest.raises(DefinitionError):
        w.add(0.0, np.array([1.0]), step=0.0)
    with pytest.raises(DefinitionError):
        w.add(0.0, np.array([1.0]), step=-1e-4)
