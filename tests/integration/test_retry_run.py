"""Runs with retried and halved engine steps: the recorded force window means are the
time-weighted means of the accepted steps, and the run's metadata counts the retries.

The detailed LRV (clearance joints) placed on the rails and started at 50 km/h has engine steps
whose Newton iteration fails in its start transient (tangent_500m from s = 60 m: one step halved
three times at t = 8.7 ms; curve_r300 from s = 200 m: one retry at 14.7 ms; Exudyn 1.13.6 with
the engine of this repository, dt = 1e-4 s): Exudyn retries them from the same state with half
the step and runs on with the smaller steps for a while, so the step times leave the n dt grid.
The outputs start at t = 0 (no settling phase), so the retries fall into recorded windows. A
logging force provider, registered between the contact and the recorder, stores the time of
every call, the state it received and the contact's wheel loads of that attempt.

Reference, independent of the run's step clock: an attempt was REJECTED when the next call got
bitwise the same state (the engine restored the start of the step), else ACCEPTED; an accepted
attempt spans from the end time of the previous accepted attempt to its own time. The mean of
a wheel load over the output window ``[t_k - T/2, t_k + T/2)`` is then ``sum overlap_i Q_i /
sum overlap_i`` over the accepted attempts (the mean value of the piecewise-constant load, the
definition of the anti-aliasing window mean, vtihomolog.simulate.OutputWindowMean). Tolerance:
1e-6 N (round-off on ~23 kN). The equal-weight mean of every call (the former recorder, which
added a retried step twice and counted halved steps as full ones) must differ from it by more
than 100 times that in some window, else the runs had no retries in their windows and the test
would prove nothing (it then fails: a change of the engine that removes these retries needs new
run conditions here).
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.contact.wheel_rail import WheelRailContact
from vtihomolog.definitions import load_vehicle
from vtihomolog.simulate import contact_wheelset_order, run_case

DT = 1e-4
SETTLE = 0.0
DURATION = 0.05
RATE = 200.0


class _Log:
    """Force provider without force: what every call received and the contact's loads."""

    def __init__(self, holder):
        self.bodies = np.zeros(0, int)
        self.holder = holder
        self.t, self.v, self.q = [], [], []

    def compute(self, t, state):
        c = self.holder[0]
        self.t.append(float(t))
        self.v.append(state.velocity.copy())
        self.q.append(WheelRailContact.wheel_forces(*c.force_buffers())[0].copy())
        z = np.zeros((state.position.shape[0], 3))
        return z, z


#: (track, start [m]) of the runs; the outputs start at t = 0
RUNS = [("tangent_500m", 60.0), ("curve_r300", 200.0)]


def _run(vehicle, track, start):
    holder = []
    original = WheelRailContact.for_vehicle

    def capture(*args, **kwargs):
        holder.append(original(*args, **kwargs))
        return holder[-1]

    log = _Log(holder)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(WheelRailContact, "for_vehicle", staticmethod(capture))
        res = run_case(vehicle, track, 50 / 3.6, start=start, duration=DURATION,
                       settle_time=SETTLE, output_rate=RATE, dt=DT, extra_providers=[log],
                       checkpoint_interval=0.0, static_loads={})
    assert res.success, res.message
    t = np.asarray(log.t)
    V = np.asarray(log.v)
    accepted = np.ones(t.size, bool)
    accepted[:-1] = [not np.array_equal(V[i + 1], V[i]) for i in range(t.size - 1)]
    start_t = np.empty(t.size)
    last_end = 0.0
    for i in range(t.size):
        start_t[i] = last_end
        if accepted[i]:
            last_end = t[i]
    return res, t, start_t, accepted, np.asarray(log.q)


@pytest.fixture(scope="module")
def retried_runs():
    vehicle = load_vehicle("lrv_magalhaes2016", "detailed")
    return vehicle, [_run(vehicle, track, start) for track, start in RUNS]


def test_the_runs_had_retries_and_their_metadata_counts_them(retried_runs):
    _, runs = retried_runs
    total = 0
    for res, t, start, accepted, _ in runs:
        rejected = ~accepted
        total += int(rejected.sum())
        h = t - start
        steps = res.run.metadata["step_control"]
        assert steps["attempts [-]"] == t.size
        assert steps["retried_steps [-]"] == int(rejected.sum())
        assert steps["accepted_steps [-]"] == int(accepted.sum())
        assert res.solver["steps"] == int(accepted.sum())      # the engine's own count
        assert steps["halved_steps [-]"] == int(np.sum(accepted & (h < DT * (1 - 1e-6))))
        assert steps["smallest_step [s]"] == pytest.approx(h[accepted].min(), rel=1e-9)
        assert res.solver["retried_steps"] == steps["retried_steps [-]"]
        assert res.solver["halved_steps"] == steps["halved_steps [-]"]
    assert total > 0, "no retried step: the test proves nothing"
    # halved steps left the engine's times off the n dt grid for part of a run
    assert any(np.any(np.abs(t - np.rint(t / DT) * DT) > 1e-3 * DT) for _, t, _, _, _ in runs)


def test_window_means_are_time_weighted_means_of_the_accepted_steps(retried_runs):
    vehicle, runs = retried_runs
    T = 1.0 / RATE
    order = contact_wheelset_order(vehicle)
    cols = [f"w{i + 1}{lr}.Q [N]" for i in range(len(order)) for lr in "lr"]
    sensitivity = 0.0
    for res, t, start, accepted, q in runs:
        sig = res.to_pandas()
        tk = sig.index.to_numpy(float)
        # uniform time stamps although the engine's step times went off the grid
        np.testing.assert_allclose(np.diff(tk), T, atol=1e-9)
        recorded = sig[cols].to_numpy()
        qa = q[accepted][:, order].reshape(int(accepted.sum()), -1)   # w1l, w1r, w2l, ...
        sa, ea = start[accepted], t[accepted]
        ref = np.empty_like(recorded)
        naive = np.empty_like(recorded)
        for k, tc in enumerate(tk):
            lo, hi = tc - T / 2, tc + T / 2
            ov = np.clip(np.minimum(ea, hi) - np.maximum(sa, lo), 0.0, None)
            ref[k] = ov @ qa / ov.sum()
            # the former recorder: every call, equal weight, by the middle of a nominal dt step
            mid = start + 0.5 * DT
            m = (mid >= lo) & (mid < hi)
            naive[k] = q[m][:, order].reshape(int(m.sum()), -1).mean(axis=0)
        np.testing.assert_allclose(recorded, ref, rtol=0, atol=1e-6)
        sensitivity = max(sensitivity, float(np.abs(naive - ref).max()))
    assert sensitivity > 1e-4, "the equal-weight mean agrees: no retries in a window"
