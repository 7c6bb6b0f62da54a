"""The simple driver starts on its constraint on a gradient.

The driver prescribes the spin coordinate of a motor wheelset (Rxyz node, seed 003 Eqs. 7-10).
On a gradient the wheelset is pitched with the track at the start, and its spin coordinate
holds that pitch (-0.025 rad on 25 permille). Prescribing ``omega t`` from 0 violated the
constraint at t = 0: the engine snapped the driven wheelsets round by the pitch in the first
step, and with no settling phase their wheel loads jumped to ~436 kN (20 Q0) and then to 0
(found by the placement work of session 3). The driver now prescribes ``spin0 + omega t``.
Reference: static equilibrium, sum of the wheel loads = weight, each wheel load near its static
value Q0 (22-23 kN; irregularities and the placement residual: within +-50 %). Case:
mountain_3km at s = 1505 m (R 150 m curve on the 25 permille climb), simple LRV, 50 km/h,
settle_time 0.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from vtihomolog.engine.model import EngineModel
from vtihomolog.simulate import run_case
from vtihomolog.track.track_loader import load_track


def _first_loads(monkeypatch=None):
    tr = dataclasses.replace(load_track("mountain_3km"), structure=None)
    res = run_case("lrv_magalhaes2016", tr, 50 / 3.6, "simple", None, dt=1e-4, start=1505.0,
                   distance=0.3, settle_time=0.0)
    df = res.to_pandas()
    q = df[[c for c in df.columns if c.endswith(".Q [N]")]].to_numpy()
    return res, q[: 5]                       # the first 20 ms (200 Hz outputs)


def test_driven_wheelsets_start_on_their_constraint():
    res, q = _first_loads()
    assert res.success, res.message
    q0 = 22.5e3
    assert q.max() < 1.5 * q0 and q.min() > 0.5 * q0, q


def test_without_the_initial_spin_the_driven_wheelsets_are_snapped(monkeypatch):
    """The physics of the fix: clearing the initial spin brings the jolt back."""
    orig = EngineModel.set_initial_state

    def no_spin0(self, *a, **k):
        orig(self, *a, **k)
        self._spin0.clear()

    monkeypatch.setattr(EngineModel, "set_initial_state", no_spin0)
    res, q = _first_loads()
    assert not res.success or np.abs(q).max() > 3 * 22.5e3
