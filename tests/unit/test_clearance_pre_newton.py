"""Clearance forces written by the engine's pre-Newton callback
(:attr:`vtihomolog.engine.connector_uf.ForceEvaluation.PRE_NEWTON`) instead of Exudyn's call of
the item's force user function.

Reference: the force user function itself (:meth:`_Group.force`, the slice law of Eqs. (2), (3),
(5), (6) of Magalhaes, Ambrosio, Pombo (2016), Proc IMechE K 230(3), seed 003, through the
compiled kernel). The compiled one-call evaluation performs the same floating-point operations
on the same numbers, so the tolerance is zero: forces and whole trajectories must agree bit for
bit.
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.definitions import load_vehicle
from vtihomolog.engine import EngineOptions, build_vehicle_model
from vtihomolog.engine.connector_uf import (ForceEvaluation, JacobianMode, UserFunctionLayout,
                                            add_clearance_user_functions)
from vtihomolog.errors import ModelBuildError
from guide_push import AxleboxGuidePush  # noqa: E402


@pytest.fixture(scope="module")
def lrv():
    return load_vehicle("lrv_magalhaes2016", variant="detailed")


_Push = AxleboxGuidePush


class _Recorder:
    """No loads; keeps every body position and velocity every 1 ms."""

    bodies = np.zeros(0, int)

    def __init__(self):
        self.samples = []

    def compute(self, t, state):
        if abs(t * 1e3 - round(t * 1e3)) < 1e-6:
            self.samples.append(np.concatenate([state.position.ravel(), state.velocity.ravel()]))
        return np.zeros_like(state.position), np.zeros_like(state.position)


def _run(lrv, evaluation, duration=0.06):
    model = build_vehicle_model(lrv, speed=10.0, options=EngineOptions(clearance_joints=False))
    h = add_clearance_user_functions(model, lrv, UserFunctionLayout.VECTORISED,
                                     jacobian=JacobianMode.COMPILED, evaluation=evaluation)
    model.add_force_provider(_Push(model))
    rec = _Recorder()
    model.add_force_provider(rec)
    res = model.simulate(duration, 1e-4)
    return model, h, res, np.array(rec.samples)


def test_system_force_equals_the_force_user_function(lrv):
    """In a state with guides in contact (30 ms of pushing), the one-call evaluation from the
    system vectors equals the force user function on the item's coordinate lists, bit for bit,
    and is not zero (the slice law acts)."""
    model, h, _, _ = _run(lrv, ForceEvaluation.USER_FUNCTION, duration=0.03)
    (g,) = h.groups
    sd = model._mbs.systemData
    q = np.array(sd.GetODE2Coordinates())
    v = np.array(sd.GetODE2Coordinates_t())
    ref = g.force(None, 0.0, 0, list(q[g.global_ltg]), list(v[g.global_ltg])).copy()
    assert np.abs(ref).max() > 100.0                       # guides in contact: forces of kN
    out = g.system_force(q, v)
    assert np.array_equal(out, ref)


def test_runs_are_identical_with_both_evaluations(lrv):
    """0.06 s pushed into the guides: every body position and velocity (sampled every 1 ms),
    the Newton iterations and Jacobian updates are identical with the pre-Newton evaluation and
    with Exudyn's call of the force user function; the run moved the axleboxes, evaluated the
    forces once per residual and restored the user function afterwards."""
    _, h_uf, r_uf, s_uf = _run(lrv, ForceEvaluation.USER_FUNCTION)
    model, h_pn, r_pn, s_pn = _run(lrv, ForceEvaluation.PRE_NEWTON)
    assert s_uf.shape == s_pn.shape and len(s_uf) >= 59
    nb = len(model.body_names)
    assert np.abs(s_uf[:, :3 * nb] - s_uf[0, :3 * nb]).max() > 1e-5
    assert np.array_equal(s_pn, s_uf)
    assert (r_pn.newton_iterations, r_pn.jacobian_updates, r_pn.steps) == \
        (r_uf.newton_iterations, r_uf.jacobian_updates, r_uf.steps)
    # one evaluation per residual: the initial residual of each step plus one per iteration
    # (steps retried after a failed Newton add theirs to both counts alike)
    assert h_pn.calls == h_uf.calls
    assert h_pn.calls >= r_pn.newton_iterations + r_pn.steps
    (g,) = h_pn.groups
    uf = model._mbs.GetObjectParameter(g.item, "forceUserFunction")
    assert uf != 0 and not np.asarray(model._mbs.GetObjectParameter(g.item, "forceVector")).any()


def test_pre_newton_needs_the_compiled_jacobian(lrv):
    model = build_vehicle_model(lrv, speed=10.0, options=EngineOptions(clearance_joints=False))
    with pytest.raises(ModelBuildError, match="COMPILED"):
        add_clearance_user_functions(model, lrv, UserFunctionLayout.VECTORISED,
                                     jacobian=JacobianMode.NUMERICAL,
                                     evaluation=ForceEvaluation.PRE_NEWTON)
