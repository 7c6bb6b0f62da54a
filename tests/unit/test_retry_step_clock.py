"""The run's step clock (:class:`vtihomolog.engine.state.StepClock`): start, size and retry flag
of every engine step attempt from the sequence of pre-step callback times.

Reference: the callback sequence of a detailed-LRV run on mountain_3km (Exudyn 1.13.6, dt =
1e-4 s; recorded with a logging provider, times in units of dt): ``145, 146, 147, 146.5, 147,
146.75, 147, 146.875, 147, 147.125, 147.25`` (the start states of the calls at 146.5, 146.75
and 146.875 were bitwise those of the call before: retries). The expected starts, sizes,
retry flags and counts below are worked out by hand from Exudyn's rule (the callback gets the
END time of the attempt; a rejected attempt is attempted again from the same start with half
the step). Tolerance: 1e-12 dt (round-off of the time arithmetic).
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.engine.state import BodyState, StepClock
from vtihomolog.errors import DefinitionError, ModelBuildError

DT = 1e-4
# call end times [dt] relative to the start of the integration (t0 = 0): the recorded pattern
# shifted by 144 steps
CALLS = [1, 2, 3, 2.5, 3, 2.75, 3, 2.875, 3, 3.125, 3.25]
# by hand: (start [dt], size [dt], is_retry, last accepted step [dt]) of each call
EXPECTED = [(0, 1, False, 0), (1, 1, False, 1), (2, 1, False, 1),
            (2, 0.5, True, 1),          # 2 -> 3 rejected: same start, half the step
            (2.5, 0.5, False, 0.5),     # 2 -> 2.5 accepted
            (2.5, 0.25, True, 0.5),     # 2.5 -> 3 rejected
            (2.75, 0.25, False, 0.25),
            (2.75, 0.125, True, 0.25),  # 2.75 -> 3 rejected
            (2.875, 0.125, False, 0.125),
            (3, 0.125, False, 0.125),   # now off the n dt grid's step pattern, on the grid in time
            (3.125, 0.125, False, 0.125)]


def _state():
    return BodyState(0.0, np.zeros((2, 3)), np.repeat(np.eye(3)[None], 2, 0), np.zeros((2, 3)),
                     np.zeros((2, 3)))


def test_retries_and_halved_steps_are_told_apart():
    clock = StepClock(DT)
    st = _state()
    for t, (start, size, retry, last) in zip(CALLS, EXPECTED):
        f, m = clock.compute(t * DT, st)
        assert not f.any() and not m.any() and f.shape == (2, 3)
        assert clock.start == pytest.approx(start * DT, abs=1e-12 * DT), t
        assert clock.step_size == pytest.approx(size * DT, abs=1e-12 * DT), t
        assert clock.is_retry is retry, t
        assert clock.last_step == pytest.approx(last * DT, abs=1e-12 * DT), t
        assert clock.time == t * DT
    clock.finish(True)
    s = clock.summary()
    # 11 calls; rejected: the attempts ending at 3 from 2, 2.5 and 2.75 -> 3 retried steps;
    # accepted shorter than dt: 0.5, 0.25, 0.125 x 4 -> 6 halved steps
    assert s["attempts [-]"] == 11
    assert s["retried_steps [-]"] == 3
    assert s["accepted_steps [-]"] == 8
    assert s["halved_steps [-]"] == 6
    assert s["smallest_step [s]"] == pytest.approx(0.125 * DT, abs=1e-12 * DT)
    assert s["end_time [s]"] == pytest.approx(3.25 * DT, abs=1e-12 * DT)
    clock.finish(True)                      # idempotent
    assert clock.summary() == s


def test_a_run_that_gives_up_rejects_its_last_attempt():
    clock = StepClock(DT)
    for t in (1, 2, 3):
        clock.advance(t * DT)
    assert clock.accepted == 2              # the attempt in progress is not counted yet
    clock.finish(False)
    s = clock.summary()
    assert (s["accepted_steps [-]"], s["retried_steps [-]"]) == (2, 1)
    assert s["end_time [s]"] == pytest.approx(2 * DT)
    assert s["halved_steps [-]"] == 0


def test_plain_steps_are_neither_retried_nor_halved():
    """1000 steps of dt from accumulated times (t += dt, as the engine does): no retry, no
    halved step (round-off of the accumulated time is not a halving)."""
    clock = StepClock(DT)
    t = 0.0
    for _ in range(1000):
        t += DT
        clock.advance(t)
        assert not clock.is_retry
    clock.finish(True)
    s = clock.summary()
    assert (s["accepted_steps [-]"], s["retried_steps [-]"], s["halved_steps [-]"]) == (1000, 0, 0)


def test_bad_input_is_refused():
    with pytest.raises(DefinitionError):
        StepClock(0.0)
    with pytest.raises(DefinitionError):
        StepClock(float("nan"))
    clock = StepClock(DT)
    clock.advance(DT)
    clock.advance(2 * DT)
    # a time before the start of the step it would retry (1 dt): the engine went back too far
    with pytest.raises(ModelBuildError, match="went back"):
        clock.advance(0.5 * DT)
    clock2 = StepClock(DT)
    with pytest.raises(ModelBuildError):
        clock2.advance(0.0)                 # no step at all from t0 = 0
