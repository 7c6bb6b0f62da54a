"""Compiled Jacobian of the clearance-joint user-function item
(:func:`vtihomolog.engine.connector_uf.clearance_force_jacobian`).

References: (a) the derivative of the force user function itself, by independent central
differences in numpy over every coordinate of the item (the quantity Exudyn's numerical
Jacobian approximates); (b) the run with Exudyn's own numerical Jacobian (no
``jacobianUserFunction``): the same equations solved by the same modified Newton, so the
trajectories agree to the Newton tolerance; (c) Exudyn's numerical differentiation costs
``2 n + 1`` force calls per Jacobian update (n = item coordinates). Slice law: Eqs. (2),
(3), (5), (6) of Magalhaes, Ambrosio, Pombo (2016), Proc IMechE K 230(3) (seed 003).
"""
from __future__ import annotations

import numpy as np
import pytest

import vtihomolog.engine.connector_uf as cu
from vtihomolog.definitions import load_vehicle
from vtihomolog.engine import EngineOptions, build_vehicle_model
from vtihomolog.engine.connector_uf import (JacobianMode, UserFunctionLayout,
                                            add_clearance_user_functions)
from vtihomolog.joints._kernel import clearance_kernel, clearance_slice_load
from guide_push import AxleboxGuidePush  # noqa: E402


@pytest.fixture(scope="module")
def lrv():
    return load_vehicle("lrv_magalhaes2016", variant="detailed")


_Push = AxleboxGuidePush


class _Recorder:
    """No loads; samples all body positions every 1 ms."""

    bodies = np.zeros(0, int)

    def __init__(self):
        self.samples = []

    def compute(self, t, state):
        if abs(t * 1e3 - round(t * 1e3)) < 1e-6:
            self.samples.append(state.position.copy())
        return np.zeros_like(state.position), np.zeros_like(state.position)


@pytest.fixture(scope="module")
def contact_state(lrv):
    """Vectorised item after 30 ms of pushing: guides in contact."""
    model = build_vehicle_model(lrv, speed=10.0, options=EngineOptions(clearance_joints=False))
    h = add_clearance_user_functions(model, lrv, UserFunctionLayout.VECTORISED,
                                     jacobian=JacobianMode.COMPILED)
    model.add_force_provider(_Push(model))
    model.simulate(0.03, 1e-4)
    (g,) = h.groups
    sd = model._mbs.systemData
    q = np.array(sd.GetODE2Coordinates())[g.global_ltg]
    v = np.array(sd.GetODE2Coordinates_t())[g.global_ltg]
    return g, q, v


def _fd(g, q, v, level, h):
    J = np.zeros((g.n, g.n))
    for c in range(g.n):
        x = [q.copy(), v.copy()]
        y = [q.copy(), v.copy()]
        x[level][c] += h
        y[level][c] -= h
        J[:, c] = (g.force(None, 0.0, 0, list(x[0]), list(x[1]))
                   - g.force(None, 0.0, 0, list(y[0]), list(y[1]))) / (2.0 * h)
    return J


def _compiled_and_reference(g, q, v, scheme):
    """The compiled Jacobian's df/dq, df/dq_t and Exudyn-convention matrix (0.7, 0.3) with the
    difference ``scheme``, and the numpy central differences of the force UF (reference a)."""
    kept = g.differences
    try:
        g.differences = scheme
        Jq = g.force_jacobian(list(q), list(v), 1.0, 0.0).copy()
        Jv = g.force_jacobian(list(q), list(v), 0.0, 1.0).copy()
        K = np.array(g.jacobian(None, 0.0, 0, list(q), list(v), 0.7, 0.3).Convert2DenseMatrix())
    finally:
        g.differences = kept
    Rq = _fd(g, q, v, 0, 1e-8)
    Rv = _fd(g, q, v, 1, 1e-7)
    assert np.abs(Rq).max() > 1e7 and np.abs(Rv).max() > 1e3
    return (Jq, Jv, K), (Rq, Rv)


def test_slice_load_sums_to_kernel(contact_state):
    """Sum over the slices of clearance_slice_load = the kernel's body force and torque
    (the kernel is validated against the numpy reference in test_clearance_kernel.py);
    round-off, 1e-9 relative."""
    g, q, v = contact_state
    g.force(None, 0.0, 0, list(q), list(v))          # fills g.pos, g.rot, g.vel, g.om
    B, S = g.pos.shape[0], g.fgeo.shape[0]
    F, M, niv, diag = np.zeros((B, 3)), np.zeros((B, 3)), np.zeros(S), np.zeros((S, 13))
    iv = g.iv
    clearance_kernel(g.fgeo, g.igeo, g.pos, g.rot, g.vel, g.om, iv, F, M, niv, diag)
    F2, M2, out = np.zeros((B, 3)), np.zeros((B, 3)), np.zeros(9)
    n_contact = 0
    for k in range(S):
        i, j = g.igeo[k, 0], g.igeo[k, 1]
        hit = clearance_slice_load(k, g.fgeo, g.igeo, iv, g.pos, g.rot, g.vel, g.om, out)
        assert hit == bool(diag[k, 5])
        n_contact += hit
        F2[i] += out[:3]
        F2[j] -= out[:3]
        M2[i] += out[3:6]
        M2[j] += out[6:9]
    assert n_contact >= 4 and np.abs(F).max() > 100.0
    np.testing.assert_allclose(F2, F, rtol=0, atol=1e-9 * np.abs(F).max())
    np.testing.assert_allclose(M2, M, rtol=0, atol=1e-9 * np.abs(M).max())


def test_jacobian_equals_central_differences_of_the_force_uf(contact_state):
    """df/dq and df/dq_t of the compiled Jacobian = numpy central differences of the force
    user function over all n coordinates (steps 1e-8 in q, 1e-7 in q_t, as the compiled one:
    f is piecewise linear/quadratic in them away from contact onset and the friction kinks, so
    the O(h^2) truncation is below round-off). Tolerance 1e-6 of the largest entry (observed
    ~3e-8: round-off of the 2e-8 difference of ~20 m positions, k = 6e7 N/m); the stiffness
    entries are ~2.5e8, so a zero or a sign error fails."""
    g, q, v = contact_state
    (Jq, Jv, K), (Rq, Rv) = _compiled_and_reference(g, q, v, cu.FiniteDifference.CENTRAL)
    np.testing.assert_allclose(Jq, Rq, rtol=0, atol=1e-6 * np.abs(Rq).max())
    np.testing.assert_allclose(Jv, Rv, rtol=0, atol=1e-6 * np.abs(Rv).max())
    # Exudyn's convention: derivative of the left-hand side, scaled by fODE2, fODE2_t
    np.testing.assert_allclose(K, -(0.7 * Jq + 0.3 * Jv), rtol=0, atol=1e-9 * np.abs(K).max())


def test_forward_differences_equal_central_differences_of_the_force_uf(contact_state):
    """FiniteDifference.FORWARD (one load evaluation per coordinate against the unperturbed
    slice load): the same reference (a) as the central scheme. Its truncation error is
    h f''/2: zero for the parts of the slice law that are linear in the perturbed coordinate
    (the elastic_damped law of the guides, the friction ramp), O(h / journal radius) ~ 4e-7
    relative for the rotations; a slice whose sliding velocity sits at a kink of the friction
    correction (v0, v1) gets the one-sided derivative where the central scheme averages the two
    sides. Tolerance 1e-4 of the largest entry (observed 7e-6 in q, 3e-5 in q_t, the latter
    on 8 of 5929 entries). A zero, a missing base load (which would add f/h ~ 1e11) or a
    halved entry fails."""
    g, q, v = contact_state
    (Jq, Jv, _), (Rq, Rv) = _compiled_and_reference(g, q, v, cu.FiniteDifference.FORWARD)
    np.testing.assert_allclose(Jq, Rq, rtol=0, atol=1e-4 * np.abs(Rq).max())
    np.testing.assert_allclose(Jv, Rv, rtol=0, atol=1e-4 * np.abs(Rv).max())


def test_jacobian_is_zero_out_of_contact(lrv):
    """In the reference configuration (all clearances open) f = 0 identically near q, so
    its derivative is exactly zero."""
    model = build_vehicle_model(lrv, speed=10.0, options=EngineOptions(clearance_joints=False))
    h = add_clearance_user_functions(model, lrv, UserFunctionLayout.VECTORISED)
    (g,) = h.groups
    z = [0.0] * g.n
    assert not g.force(None, 0.0, 0, z, z).any()
    assert not g.force_jacobian(z, z, 1.0, 1.0).any()


def _run(lrv, mode, monkeypatch):
    """Default engine build (its vectorised user-function item), Jacobian per ``mode``."""
    monkeypatch.setattr(cu, "DEFAULT_JACOBIAN", mode)
    model = build_vehicle_model(lrv, speed=10.0)
    h = model._clearance_uf
    assert h.jacobian is mode
    model.add_force_provider(_Push(model))
    rec = _Recorder()
    model.add_force_provider(rec)
    res = model.simulate(0.1, 1e-4)
    return h, res, np.array(rec.samples)


def test_run_matches_numerical_jacobian_with_fewer_calls(lrv, monkeypatch):
    """0.1 s of the detailed LRV pushed into its guides, with the compiled Jacobian UF and
    with Exudyn's numerical Jacobian: (b) every body position, sampled every 1 ms, agrees
    within 1e-9 m (the Newton tolerance 1e-6 N acting on ~1e6-1e8 N/m gives < 1e-12 m per
    step; the guide deflection is ~5e-5 m), Newton iterations agree within 1 %; (c) the compiled
    item is called once per Jacobian update and Exudyn's numerical differentiation of the
    force UF (2 n + 1 calls per update) is gone."""
    h_num, r_num, s_num = _run(lrv, JacobianMode.NUMERICAL, monkeypatch)
    h_jac, r_jac, s_jac = _run(lrv, JacobianMode.COMPILED, monkeypatch)
    assert s_num.shape == s_jac.shape and len(s_num) >= 99
    moved = np.abs(s_num - s_num[0]).max()
    assert moved > 1e-5                                    # the push moved the axleboxes
    np.testing.assert_allclose(s_jac, s_num, rtol=0, atol=1e-9)
    # the same Newton method on two Jacobians equal to ~1e-8 (central vs Exudyn's one-sided
    # differences): the iteration counts agree to within 1 % (4825 / 4813 with the engine's
    # previous-step Newton start, 4860 / 4861 with Exudyn's zero start)
    assert abs(r_jac.newton_iterations - r_num.newton_iterations) <= 0.01 * r_num.newton_iterations
    assert r_num.jacobian_updates > 0
    assert h_num.jacobian_calls == 0
    assert h_jac.jacobian_calls == r_jac.jacobian_updates
    # residual calls of the numerical run = its calls minus (2 n + 1) per update; the compiled
    # run makes only residual calls (one per Newton iteration: they may differ by the
    # difference of the iteration counts)
    n = h_jac.groups[0].n
    residual_num = h_num.calls - (2 * n + 1) * r_num.jacobian_updates
    assert abs(residual_num - h_jac.calls) <= abs(r_num.newton_iterations - r_jac.newton_iterations)
    assert h_jac.calls / r_jac.steps < h_num.calls / r_num.steps
