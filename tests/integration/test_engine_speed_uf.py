"""Clearance joints as Exudyn item user functions (vtihomolog.engine.connector_uf): the user
function returns the same generalised forces as the validated pre-step provider for the same
state, both layouts give the same run, and the impact-velocity state advances once per step.

References: the pre-step provider path (ClearanceJointProvider + the load carrier, tested in
test_engine_speed.py against per-body Exudyn loads and the virtual-power identity), and
Eq. (3) of Magalhaes, Ambrosio, Pombo (2016) for the impact-velocity capture. Tolerances are
round-off level (1e-9 relative) unless stated.
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

from conftest import REPO_ROOT
from vtihomolog.definitions import load_vehicle
from vtihomolog.definitions.vehicle import ContactLaw
from vtihomolog.engine import EngineOptions, build_vehicle_model
from vtihomolog.engine.connector_uf import UserFunctionLayout, add_clearance_user_functions
from vtihomolog.engine.providers import ClearanceJointProvider, generalized_loads
from vtihomolog.errors import ModelBuildError

sys.path.insert(0, str(REPO_ROOT / "tests" / "unit"))
from guide_push import AxleboxGuidePush  # noqa: E402


@pytest.fixture(scope="module")
def lrv():
    return load_vehicle("lrv_magalhaes2016", variant="detailed")


def _model(lrv, layout):
    model = build_vehicle_model(lrv, speed=10.0, options=EngineOptions(clearance_joints=False))
    h = add_clearance_user_functions(model, lrv, layout)
    model.add_force_provider(AxleboxGuidePush(model, ramp=0.01, oscillation=0.0))
    return model, h


def test_user_function_forces_equal_provider_forces(lrv):
    """In a state with the guides in contact, the vectorised user function's generalised
    forces equal those of the pre-step provider (kernel + generalized_loads), rel. 1e-9."""
    model, h = _model(lrv, UserFunctionLayout.VECTORISED)
    model.simulate(0.03, 1e-4)
    (g,) = h.groups
    sd = model._mbs.systemData
    q = np.array(sd.GetODE2Coordinates())
    v = np.array(sd.GetODE2Coordinates_t())
    prov = ClearanceJointProvider(lrv)
    prov.impact_velocity = np.zeros_like(g.iv) + g.iv      # same stored state
    st = model.state()
    F, M = prov.compute(0.0, st)
    assert np.abs(F).max() > 100.0                           # joints in contact
    expected = np.zeros(model._fvec.size)
    generalized_loads(F, M, sd.GetODE2Coordinates(copy=False), model._qref, model._wmap,
                      np.array(model._carrier_bodies, np.int64), expected)
    carrier_ltg = np.asarray(sd.GetObjectLTGODE2(model._carrier), int)
    full = np.zeros(q.size)
    full[carrier_ltg] = expected
    got = g.force(model._mbs, 0.0, h.items[0], list(q[g.global_ltg]), list(v[g.global_ltg]))
    np.testing.assert_allclose(got, full[g.global_ltg], rtol=0, atol=1e-9 * np.abs(full).max())


def _ln(vehicle):
    """The detailed LRV with its guides and kingpins switched to Lankarani-Nikravesh, Eq. (3)."""
    js = tuple(dataclasses.replace(j, law=ContactLaw.LANKARANI_NIKRAVESH, restitution=0.8,
                                   damping=0.0) for j in vehicle.clearance_joints)
    return dataclasses.replace(vehicle, clearance_joints=js)


def test_layouts_give_the_same_run_and_state_advances(lrv):
    """Per-joint items and one vectorised item are the same equations (1e-9 m), with the
    Lankarani-Nikravesh law; the stored impact velocities are captured (> 0, at least the
    1 mm/s floor) for the slices in contact, the same in both layouts."""
    lrv = _ln(lrv)
    m1, h1 = _model(lrv, UserFunctionLayout.PER_JOINT)
    m2, h2 = _model(lrv, UserFunctionLayout.VECTORISED)
    r1 = m1.simulate(0.02, 1e-4)
    r2 = m2.simulate(0.02, 1e-4)
    np.testing.assert_allclose(m1.state().position, m2.state().position, rtol=0, atol=1e-9)
    assert r1.newton_iterations == r2.newton_iterations
    g = h2.groups[0]
    assert (g.iv > 0).any() and h2.calls > r2.steps          # called inside the iterations
    assert len(h1.items) == len(lrv.clearance_joints)
    per_joint = np.concatenate([x.iv for x in h1.groups])
    np.testing.assert_allclose(per_joint, g.iv, rtol=1e-6, atol=1e-12)
    assert (g.iv[g.iv > 0] >= 1e-3).all()                    # floor of the stored value


def test_refuses_double_clearance(lrv):
    model = build_vehicle_model(lrv, speed=10.0)
    with pytest.raises(ModelBuildError, match="clearance_joints=False"):
        add_clearance_user_functions(model, lrv)
