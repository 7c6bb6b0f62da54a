"""The contact's normal damping on the flexible track sees the rail's vertical velocity, and no
loaded wheel loses its force for single steps.

The normal force of a point is ``N = N_H - c_n w_n`` (Hertz plus a numerical damping, ``w_n``
the approach rate of wheel and rail). With ``RailVelocity.VERTICAL`` (the default of the implicit
rail side) the contact gets the rail's vertical velocity at the wheel; with ``NONE`` the damper
acts against the undeflected rail. Case: the simple LRV (seed 003) at 40 km/h on the CRTS II
slab of mountain_3km from s = 1302 m (a 2.4 % gradient), where the seed-003 section study found
"contact loss" on the tangent with window-mean wheel loads >= 19 kN. Measured before the
session-4 contact fixes: 19 of 8600 steps had a wheel without force with NONE, 0 with VERTICAL;
after them (foot point with the 3-D tangent, damping without the spin:
tests/validation/test_contact_on_gradient.py, test_normal_damping_spin.py), 0 with both: the
lift-offs came from the spin term, the rail velocity only hid them. Checked here: no step with a
force-less wheel in either mode (reference: physical, a wheel loaded with 20-24 kN, standard
deviation < 1.1 kN, does not leave the rail), the rail velocity reaches the contact only with
VERTICAL, and its effect on the wheel loads is small here (rail velocity ~1.4 mm/s rms: means
and standard deviations within 1 %). The scheme itself (the rail's Newmark velocity linearised
in the implicit iterations) is checked against the monolithic solution in
tests/unit/test_flexible_implicit.py (9.7 / 3.5 % error without it, 0.7 / 0.9 % with it) and the
damping column of the contact stiffness against finite differences in
tests/unit/test_rail_contact_stiffness.py.
"""
from __future__ import annotations

import collections
import dataclasses

import numpy as np
import pytest

from vtihomolog.contact import wheel_rail
from vtihomolog.contact.wheel_rail import _C
from vtihomolog.simulate import run_case
import vtihomolog.track.flexible.coupling as coupling
from vtihomolog.track.flexible.coupling import ContactTime, CouplingOptions, RailVelocity
from vtihomolog.track.track_loader import load_track


def _run(monkeypatch, mode):
    """Per engine step, the contact evaluations: rail vertical velocity given to the contact and
    the number of points carrying force per wheel."""
    calls = collections.defaultdict(list)
    compute = wheel_rail.WheelRailContact.compute

    def spy(self, t, state):
        out = compute(self, t, state)
        calls[t].append((self.rail_state.vertical_velocity.copy(),
                         self._pt[..., _C["in_contact"]].sum(axis=2).copy()))
        return out

    monkeypatch.setattr(wheel_rail.WheelRailContact, "compute", spy)
    # the spy sees the evaluations of the Python chain; the single compiled call of the
    # default path gives bitwise the same results (tests/integration/test_flexible_fused_step.py)
    monkeypatch.setattr(coupling, "FUSED_IMPLICIT_STEP", False)
    tr = dataclasses.replace(load_track("mountain_3km"), structure="crts_ii")
    res = run_case("lrv_magalhaes2016", tr, 40 / 3.6, "simple", None, start=1302.0, distance=4.0,
                   settle_time=0.5,
                   track_coupling=CouplingOptions(contact_time=ContactTime.END, rail_velocity=mode))
    monkeypatch.setattr(wheel_rail.WheelRailContact, "compute", compute)
    steps = [v for t, v in calls.items() if t > 0 and len(v) == 3]   # implicit: 3 per step
    return res, steps


@pytest.fixture(scope="module")
def runs():
    mp = pytest.MonkeyPatch()
    try:
        return {mode: _run(mp, mode) for mode in (RailVelocity.VERTICAL, RailVelocity.NONE)}
    finally:
        mp.undo()


@pytest.mark.parametrize("mode", [RailVelocity.VERTICAL, RailVelocity.NONE])
def test_no_loaded_wheel_loses_its_force(runs, mode):
    res, steps = runs[mode]
    assert res.success
    assert len(steps) > 8000
    lost = sum(int((final[1] == 0).any()) for *_, final in steps)
    q = res.to_pandas()[[f"w{i}{s}.Q [N]" for i in range(1, 5) for s in "lr"]]
    assert (q.min() > 15e3).all()                     # every wheel loaded throughout
    assert lost == 0
    w_dot = np.array([final[0] for *_, final in steps])
    if mode is RailVelocity.VERTICAL:
        assert np.sqrt(np.mean(w_dot ** 2)) > 1e-4    # the rail's velocity reached the contact
    else:
        assert not w_dot.any()
    assert res.metadata["flexible_track"]["rail_velocity"] == mode.value


def test_rail_velocity_changes_the_wheel_loads_little_here(runs):
    qa = runs[RailVelocity.VERTICAL][0].to_pandas()[[f"w{i}{s}.Q [N]" for i in range(1, 5) for s in "lr"]]
    qb = runs[RailVelocity.NONE][0].to_pandas()[qa.columns]
    np.testing.assert_allclose(qa.mean(), qb.mean(), rtol=0.01)
    np.testing.assert_allclose(qa.std(), qb.std(), rtol=0.01)
