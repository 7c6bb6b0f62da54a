"""The end-of-step predictor (:class:`vtihomolog.simulate.StepPredictor`) on retried and halved
engine steps, with the run's step clock.

Reference: closed form. For a motion of constant acceleration and constant angular
acceleration about a fixed axis, ``x(t) = x0 + v0 t + a t^2 / 2`` and ``R(t) = Rz(w0 t +
alpha t^2 / 2)``, the predictor's formulas (backward difference of the velocities over the last
accepted step, Taylor to ``t_n + H``) are exact for any step sizes, so the predicted state of a
call must equal the exact state at the END of the attempted step, ``start + h``. The call
sequence is that of a detailed-LRV run (engine step halved three times, retried each time,
see tests/unit/test_retry_step_clock.py). Tolerances: 1e-12 m, 1e-11 m/s, 1e-12 (rotation
matrix entries), 1e-11 rad/s: round-off. Without the clock (the former fixed-dt predictor) the prediction of
a halved step lands half a step too far: checked to be off by more than 1e-6 m, so this test
fails if the step size is not used.
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.engine.state import BodyState, StepClock
from vtihomolog.simulate import StepPredictor

DT = 1e-3
CALLS = [1, 2, 3, 2.5, 3, 2.75, 3, 2.875, 3, 3.125, 3.25]   # end times of the attempts [dt]
A = np.array([1.0, -2.0, 0.5])       # [m/s^2]
V0 = np.array([3.0, 0.2, -0.1])      # [m/s]
W0, ALPHA = 40.0, 900.0              # spin [rad/s] and its rate [rad/s^2] about z


def _rz(th):
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _state(t):
    P = np.zeros((2, 3))
    V = np.zeros((2, 3))
    R = np.repeat(np.eye(3)[None], 2, 0)
    W = np.zeros((2, 3))
    P[1] = V0 * t + 0.5 * A * t * t
    V[1] = V0 + A * t
    R[1] = _rz(W0 * t + 0.5 * ALPHA * t * t)
    W[1] = [0.0, 0.0, W0 + ALPHA * t]
    return BodyState(t, P, R, V, W)


class _Probe:
    bodies = np.array([1])

    def __init__(self):
        self.seen = []

    def compute(self, t, state):
        self.seen.append((state.position[1].copy(), state.velocity[1].copy(),
                          state.rotation[1].copy(), state.angular_velocity[1].copy()))
        z = np.zeros((state.position.shape[0], 3))
        return z, z


def _run(use_numba: bool, with_clock: bool):
    clock = StepClock(DT)
    probe = _Probe()
    pred = StepPredictor(probe, DT, fraction=1.0, clock=clock if with_clock else None)
    pred.use_numba = use_numba
    targets = []
    for c in CALLS:
        t = c * DT
        clock.advance(t)
        # the engine gives the state at the start of the attempt (for a retry: the same state)
        pred.compute(t if with_clock else clock.start, _state(clock.start))
        targets.append(clock.start + clock.step_size)
    return probe.seen, targets


@pytest.mark.parametrize("use_numba", [True, False])
def test_prediction_reaches_the_end_of_the_attempted_step(use_numba):
    seen, targets = _run(use_numba, with_clock=True)
    for k, ((x, v, R, w), t_end) in enumerate(zip(seen, targets)):
        if k == 0:
            continue              # first call: no previous velocity, zero acceleration assumed
        ex = _state(t_end)
        np.testing.assert_allclose(x, ex.position[1], atol=1e-12, err_msg=f"call {k}")
        np.testing.assert_allclose(v, ex.velocity[1], atol=1e-11, err_msg=f"call {k}")
        np.testing.assert_allclose(R, ex.rotation[1], atol=1e-12, err_msg=f"call {k}")
        np.testing.assert_allclose(w, ex.angular_velocity[1], atol=1e-11, err_msg=f"call {k}")


def test_without_the_clock_a_halved_step_is_predicted_a_full_step_ahead():
    """The former behaviour (fixed dt, each call a new step): wrong for the halved steps."""
    seen, targets = _run(True, with_clock=False)
    err = [np.abs(x - _state(t_end).position[1]).max() for (x, _, _, _), t_end in zip(seen, targets)]
    assert max(err[1:3]) < 1e-12            # plain steps of dt: right
    assert max(err[3:]) > 1e-6              # retried / halved steps: wrong
