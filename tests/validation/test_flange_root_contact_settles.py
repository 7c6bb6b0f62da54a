"""The detailed LRV's flange-root contact on the slab track does not chatter (session 7).

Case: the first 290 m of the seed-003 study's D_40 run (detailed LRV of seed 003 Tables 1-6 at
40 km/h on ``mountain_3km`` with the CRTS II slab track, Δt = 2e-4 s as the study), which ends
100 m into the R 300 m curve with the leading outer wheels in one-point contact at the flange
root (contact angle 0.4-0.6 rad).

Reference (physical, not a number of ours): a wheel whose normal force averaged over the
output period stays near its static load does not lift. A *one-step separation* is a coupled
step whose contact evaluation finds no contact at a wheel that had one the step before; one
with a window-mean wheel load above half the static load is a force chattering within the step
sequence, not a lift-off. With two fixed rail-side solves per step (the setting before session
7) these 290 m had 164 such separations at Δt = 2e-4 s and 7631 at 1e-4 s (their interval
followed the step: 1.4-2.5 ms vs 0.60 ms; docs/performance.md "Session 7",
reports/magalhaes2016/README.md); the settling iterations of the implicit rail side
(``CouplingOptions.rail_iterations_max``, ``rail_tolerance``) leave none. Tolerance: zero
separations at full load; also fewer than 0.1 Jacobian updates per step (0.63 before: the
chattering flange force shook the guides through their friction ramp).

Runtime ~2-3 min: marked long.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vtihomolog.contact.wheel_rail import _C
from vtihomolog.simulate import run_case
from vtihomolog.track.flexible import coupling
from vtihomolog.track.track_loader import load_track

#: start of the study's runs on mountain_3km [m] (reports/magalhaes2016, run metadata)
STUDY_START = 12.455555555555556


@pytest.mark.long
def test_detailed_lrv_flange_root_contact_does_not_chatter(monkeypatch):
    separations = []
    previous = {}
    original = coupling.FlexibleTrackContact.compute

    def logging_compute(self, t, state):
        out = original(self, t, state)
        pt = self.contact._pt
        n_contacts = pt[..., _C["in_contact"]].sum(axis=2)
        before = previous.get("n")
        if before is not None:
            for w, side in zip(*np.nonzero((n_contacts == 0) & (before > 0))):
                separations.append((float(t), int(w), int(side)))
        previous["n"] = n_contacts.copy()
        return out

    monkeypatch.setattr(coupling.FlexibleTrackContact, "compute", logging_compute)
    track = dataclasses.replace(load_track("mountain_3km"), structure="crts_ii")
    res = run_case("lrv_magalhaes2016", track, 40 / 3.6, "detailed", None, dt=2e-4,
                   start=STUDY_START, distance=290.0, settle_time=0.5)
    assert res.success, res.message
    sig = res.to_pandas()
    assert sig["curvature [1/m]"].abs().max() > 3e-3            # the run reached the curve
    assert sig["w1r.N_flange [N]"].max() > 20e3                 # in flange contact there
    q0 = res.metadata["static_wheel_loads [N]"]
    t = sig.index.to_numpy()
    at_full_load = []
    for ts, w, side in separations:
        name = f"w{w + 1}{'lr'[side]}"
        q_mean = np.interp(ts, t, sig[f"{name}.Q [N]"].to_numpy())
        if q_mean > 0.5 * q0[name]:
            at_full_load.append((ts, name, q_mean))
    assert at_full_load == [], at_full_load[:5]
    steps = res.solver["steps"]
    assert res.solver["jacobian_updates"] / steps < 0.1
    assert res.metadata["flexible_track"]["rail_solves_per_step"] > 2.0
