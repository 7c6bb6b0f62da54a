"""The run recorder (``vtihomolog.simulate._Recorder``) on a retried engine step, with fakes for
the engine and the contact (no simulation).

Reference: a hand-made call sequence (dt = 1 ms, output period T = 5 ms, first sample at
t_0 = 10 ms). The attempt 10 -> 11 ms (call 11), at whose start sample 0 is due, is rejected;
the engine attempts 10 -> 10.5 ms (call 12, accepted), 10.5 -> 11 and 11 -> 11.5 ms, then goes
on with 1 ms steps from 11.5 ms, off the 1 ms grid. The fake contact's outputs on every wheel
equal the number of the call (1, 2, ...). By hand: sample 0 is stamped 10 ms and holds the
outputs of the retry (call 12), not of the rejected attempt; sample 1 is stamped 15 ms and
taken at the first call starting at or after 15 ms (call 19, start 15.5 ms); the window means
of Q are the overlap-weighted means of the accepted steps (table in the test; window 0,
[7.5, 12.5) ms: (0.5 x 8 + 9 + 10 + 0.5 x 12 + 0.5 x 13 + 0.5 x 14 + 15) / 5 = 11.5).
Tolerance 1e-12 (round-off). The former recorder (equal weights, no retraction) gives a
different window mean, checked in the test.
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.contact.wheel_rail import WheelRailContact
from vtihomolog.definitions import load_vehicle
from vtihomolog.engine.state import BodyState, StepClock
from vtihomolog.simulate import _Recorder
from vtihomolog.track.track_loader import load_track

DT = 1e-3
T = 5e-3
T0 = 10e-3


class _Engine:
    def __init__(self, vehicle):
        self.names = [b.name for b in vehicle.bodies]
        self.stops = []

    def body_index(self, name):
        return self.names.index(name)

    def request_stop(self, info):  # pragma: no cover - no stop here
        self.stops.append(info)


class _Contact:
    """Per-wheel outputs all equal to ``value``; Q = value on every wheel."""

    wheel_forces = staticmethod(WheelRailContact.wheel_forces)

    def __init__(self, n_ws):
        self.W = n_ws
        self.value = 0.0
        self._f = np.zeros((n_ws, 2, 2, 3))
        self._n = np.zeros((n_ws, 2, 2))

    def set(self, value):
        self.value = float(value)
        self._f[...] = 0.0
        self._f[:, :, 0, 2] = -self.value      # Q = -sum of the rail-force z over the points
        self._n[...] = self.value

    def force_buffers(self):
        return self._f, self._n

    def outputs(self):
        W, v = self.W, self.value
        per = np.full((W, 2), v)
        pt = np.full((W, 2, 2), v)
        ws = np.full(W, v)
        return {"Q [N]": per, "Y [N]": per, "N [N]": pt, "n_contacts [-]": per,
                "rail_lateral [m]": pt, "contact_angle [rad]": pt, "xi_x [-]": pt,
                "xi_y [-]": pt, "spin [1/m]": pt, "y_ws [m]": ws, "yaw_ws [rad]": ws,
                "z_ws [m]": ws, "roll_ws [rad]": ws}


def test_sample_is_retaken_at_the_retry_and_the_window_drops_the_rejected_attempt():
    vehicle = load_vehicle("lrv_magalhaes2016", "simple")
    track = load_track("tangent_500m")
    B = len(vehicle.bodies)
    contact = _Contact(len(vehicle.wheelsets))
    clock = StepClock(DT)
    rec = _Recorder(_Engine(vehicle), contact, vehicle, track, 10.0, T0, T, 50.0, np.zeros(3),
                    np.eye(3), dt=DT, clock=clock)
    # calls: end times [ms]; the engine's sequence with one rejected attempt (11 from 10)
    ends = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 10.5, 11, 11.5, 12.5, 13.5, 14.5, 15.5, 16.5]
    ref = vehicle.bodies.index(next(b for b in vehicle.bodies if b.kind.value == "carbody"))
    for n, e in enumerate(ends, start=1):
        t = e * DT
        clock.advance(t)
        contact.set(n)
        pos = np.zeros((B, 3))
        pos[ref, 0] = 50.0 + 10.0 * clock.start
        st = BodyState(clock.start, pos, np.repeat(np.eye(3)[None], B, 0), np.zeros((B, 3)),
                       np.zeros((B, 3)))
        rec.compute(t, st)
    rec.finish(True)
    t_rec = np.asarray(rec.rows["t"])
    # stamps 10 ms and 15 ms (uniform grid) although the steps from 11.5 ms are off the grid
    np.testing.assert_allclose(t_rec, [10e-3, 15e-3], atol=1e-15)
    rows = rec.output_rows()
    cols = rec.contact_columns
    xi = rows[:, cols.index("w1l.xi_x [-]")]
    # sample 0 was first taken at call 11 (start 10 ms, rejected), then again at its retry,
    # call 12 (start 10 ms): it holds call 12's outputs; sample 1 (15 ms) is taken at the first
    # call starting at or after 15 ms: call 19 (15.5 -> 16.5 ms)
    assert xi.tolist() == [12.0, 19.0]
    # accepted steps (start, length) [ms] -> Q = call number: 0-1:1, ..., 9-10:10,
    # (10-11: call 11 rejected), 10-10.5:12, 10.5-11:13, 11-11.5:14, 11.5-12.5:15,
    # 12.5-13.5:16, 13.5-14.5:17, 14.5-15.5:18, 15.5-16.5:19
    steps = [(i, 1.0, i + 1) for i in range(10)] + [(10, 0.5, 12), (10.5, 0.5, 13),
                                                     (11.0, 0.5, 14), (11.5, 1.0, 15),
                                                     (12.5, 1.0, 16), (13.5, 1.0, 17),
                                                     (14.5, 1.0, 18), (15.5, 1.0, 19)]

    def window_mean(lo, hi):
        num = den = 0.0
        for s, h, q in steps:
            ov = max(0.0, min(s + h, hi) - max(s, lo))
            num += ov * q
            den += ov
        return num / den

    q = rows[:, cols.index("w1l.Q [N]")]
    expected = [window_mean(7.5, 12.5), window_mean(12.5, 17.5)]
    # window 0: (0.5 x 8 + 9 + 10 + 0.5 x 12 + 0.5 x 13 + 0.5 x 14 + 15) / 5 = 11.5
    assert expected[0] == pytest.approx(11.5, abs=1e-12)
    np.testing.assert_allclose(q, expected, rtol=1e-12)
    # the former recorder: every call with equal weight (the rejected call 11 included), a
    # call's step taken as [start, start + dt): window 0 = calls 8..14 -> 11.0, not 11.5
    former0 = np.mean([8, 9, 10, 11, 12, 13, 14])
    assert abs(former0 - expected[0]) > 0.1
