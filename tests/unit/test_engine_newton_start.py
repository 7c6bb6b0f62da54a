"""Start value of the Newton iteration of a time step (``EngineOptions.newton_start``,
:func:`vtihomolog.engine.model.newton_start_previous`).

References: (a) the generalised-alpha parameters of Chung & Hulbert (1993), J. Appl. Mech. 60,
371-375, Eqs. (24)-(25), and the values Exudyn's own solver reports; (b) an independent
implementation (in this file) of the generalised-alpha scheme of Arnold & Bruls (2007),
Multibody System Dynamics 18, 185-202, Algorithm 1, the scheme Exudyn integrates with: a linear
damped oscillator with a constraint integrated by Exudyn with the shifted start must follow it
to round-off (1e-10 relative), which fails if the start value is not moved consistently along
the integration formulas; (c) the detailed LRV run with Exudyn's zero start at a tight Newton
tolerance (the same equations; positions within 1e-9 m).
"""
from __future__ import annotations

import numpy as np
import pytest

import exudyn as exu
from exudyn.itemInterface import (LoadForceVector, MarkerBodyPosition, MarkerNodeCoordinate,
                                  MarkerNodePosition, NodePoint, NodePointGround,
                                  ObjectConnectorCartesianSpringDamper, ObjectConnectorCoordinate,
                                  ObjectGround, ObjectMassPoint)

from vtihomolog.definitions import load_vehicle
from vtihomolog.engine import EngineOptions, build_vehicle_model
from vtihomolog.engine.model import NewtonStart, _PreviousStart, generalized_alpha_parameters
from vtihomolog.errors import ModelBuildError
from guide_push import AxleboxGuidePush  # noqa: E402

M, K, C, F, G = 2.0, 800.0, 3.0, 5.0, 9.81      # [kg], [N/m], [N s/m], [N], [m/s^2]
X0 = 0.01                                        # initial displacement [m]


def _oscillator(rho, start: bool, steps=400, h=1e-3):
    """Mass point on a spring-damper in x (constant force F), held at z = 0 by a coordinate
    constraint against gravity (multiplier = weight); Exudyn GA with or without the shifted
    Newton start. Returns x(t_n), the multiplier history and the start-value records."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    n = mbs.AddNode(NodePoint(referenceCoordinates=[0.0, 0.0, 0.0],
                              initialCoordinates=[X0, 0.0, 0.0]))
    body = mbs.AddObject(ObjectMassPoint(mass=M, nodeNumber=n))
    mg = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    mn = mbs.AddMarker(MarkerNodePosition(nodeNumber=n))
    mbs.AddObject(ObjectConnectorCartesianSpringDamper(markerNumbers=[mg, mn], stiffness=[K, 0, 0],
                                                       damping=[C, 0, 0]))
    mbs.AddLoad(LoadForceVector(markerNumber=mn, loadVector=[F, 0.0, -M * G]))
    mz = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=2))
    gz = mbs.AddNode(NodePointGround())
    mgz = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=gz, coordinate=0))
    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[mgz, mz]))
    mbs.Assemble()
    sd = mbs.systemData
    records = []
    if start:
        prev = _PreviousStart(sd, generalized_alpha_parameters(rho))

        def pre_newton(mbs_, t, newton_it, disc_it):
            if newton_it == 0:
                S, Cu = exu.ConfigurationType.StartOfStep, exu.ConfigurationType.Current
                before = (sd.GetODE2Coordinates(Cu), sd.GetODE2Coordinates_t(Cu),
                          sd.GetODE2Coordinates_tt(Cu))
                prev(t)
                records.append((before, (sd.GetODE2Coordinates(Cu), sd.GetODE2Coordinates_t(Cu),
                                         sd.GetODE2Coordinates_tt(Cu), sd.GetAECoordinates(Cu)),
                                (sd.GetODE2Coordinates_tt(S), sd.GetAECoordinates(S),
                                 t - sd.GetTime(S))))
        mbs.SetPreNewtonResidualUserFunction(pre_newton)
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.numberOfSteps = steps
    ss.timeIntegration.endTime = steps * h
    ss.timeIntegration.newton.absoluteTolerance = 1e-12
    ss.timeIntegration.newton.relativeTolerance = 1e-14
    ss.timeIntegration.generalizedAlpha.spectralRadius = rho
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    xs, lam = [], []

    def post(mbs_, t):
        xs.append(sd.GetODE2Coordinates()[0])
        lam.append(sd.GetAECoordinates()[0])
        return True
    mbs.SetPostStepUserFunction(post)
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    solver = mbs.sys["dynamicSolver"]
    coeff = (solver.alphaM, solver.alphaF, solver.newmarkGamma, solver.newmarkBeta)
    # the post-step function also runs for the initial state (t = 0): drop it
    return np.array(xs[1:]), np.array(lam[1:]), records, coeff, solver.it.newtonStepsCount


def _reference(rho, steps=400, h=1e-3):
    """Independent generalised-alpha (Arnold & Bruls 2007, Algorithm 1) of M a + C v + K x = F:
    the residual is satisfied at t_{n+1}; a* are the algorithmic accelerations."""
    am = (2 * rho - 1) / (rho + 1)
    af = rho / (rho + 1)
    gamma = 0.5 + af - am
    beta = 0.25 * (gamma + 0.5) ** 2
    x, v = X0, 0.0
    a = (F - C * v - K * x) / M
    aa = a
    out = []
    for _ in range(steps):
        xs = x + h * v + h * h * (0.5 - beta) * aa
        vs = v + h * (1 - gamma) * aa
        base = (af * a - am * aa) / (1 - am)          # a* without the a_{n+1} term
        fa = (1 - af) / (1 - am)                     # d a*_{n+1} / d a_{n+1}
        lhs = M + C * h * gamma * fa + K * h * h * beta * fa
        rhs = F - C * (vs + h * gamma * base) - K * (xs + h * h * beta * base)
        a_new = rhs / lhs
        aa = base + fa * a_new
        x, v, a = xs + h * h * beta * aa, vs + h * gamma * aa, a_new
        out.append(x)
    return np.array(out)


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.8, 1.0])
def test_parameters_are_chung_hulbert_and_exudyns(rho):
    """Eqs. (24)-(25) of Chung & Hulbert; the trapezoidal rule at rho = 1; Exudyn's own values
    (from its solver after a run) to 1e-15."""
    am, af, gamma, beta = generalized_alpha_parameters(rho)
    assert am == pytest.approx((2 * rho - 1) / (rho + 1), abs=1e-15)
    assert af == pytest.approx(rho / (rho + 1), abs=1e-15)
    assert gamma == pytest.approx(0.5 - am + af, abs=1e-15)
    assert beta == pytest.approx(0.25 * (1 - am + af) ** 2, abs=1e-15)
    if rho == 1.0:
        assert (am, af, gamma, beta) == pytest.approx((0.5, 0.5, 0.5, 0.25), abs=1e-15)
    *_, coeff, _ = _oscillator(rho, start=False, steps=2)
    assert coeff == pytest.approx((am, af, gamma, beta), abs=1e-15)


def test_parameters_reject_a_spectral_radius_outside_0_1():
    with pytest.raises(ModelBuildError, match="spectral radius"):
        generalized_alpha_parameters(1.2)


@pytest.mark.parametrize("rho", [0.6, 0.8])
def test_oscillator_follows_the_independent_scheme_with_the_shifted_start(rho):
    """Exudyn with the shifted start follows the independent generalised-alpha recurrence to
    1e-10 relative (as it does with its own start), the start values really are the previous
    step's accelerations and multiplier (a nonzero weight M g), moved along the integration
    formulas: q and v change by c_q a_n and c_v a_n exactly."""
    ref = _reference(rho)
    x0, l0, _, _, _ = _oscillator(rho, start=False)
    x1, l1, rec, _, _ = _oscillator(rho, start=True)
    scale = np.abs(ref).max()
    assert np.abs(ref - ref[-1]).max() > 0.1 * X0                # it oscillates
    np.testing.assert_allclose(x0, ref, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(x1, ref, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(l1, l0, rtol=1e-10)
    assert abs(l1[-1]) == pytest.approx(M * G, rel=1e-10)        # the multiplier is the weight
    am, af, gamma, beta = generalized_alpha_parameters(rho)
    assert len(rec) >= 400
    for (q0, v0, a0), (q1, v1, a1, lam1), (a_prev, lam_prev, h) in rec[1:]:
        assert not a0.any()                                      # Exudyn's start: a = 0
        np.testing.assert_array_equal(a1, a_prev)
        np.testing.assert_array_equal(lam1, lam_prev)
        assert h == pytest.approx(1e-3, rel=1e-9)
        np.testing.assert_allclose(q1 - q0, h * h * beta * (1 - af) / (1 - am) * a_prev,
                                   rtol=1e-9, atol=1e-18)
        np.testing.assert_allclose(v1 - v0, h * gamma * (1 - af) / (1 - am) * a_prev,
                                   rtol=1e-9, atol=1e-15)
    assert np.abs(rec[-1][1][3]).max() > 1.0                     # lambda was carried over


@pytest.fixture(scope="module")
def lrv():
    return load_vehicle("lrv_magalhaes2016", variant="detailed")


_Push = AxleboxGuidePush


class _Recorder:
    bodies = np.zeros(0, int)

    def __init__(self):
        self.samples = []

    def compute(self, t, state):
        if abs(t * 1e3 - round(t * 1e3)) < 1e-6:
            self.samples.append(state.position.copy())
        return np.zeros_like(state.position), np.zeros_like(state.position)


def _lrv_run(lrv, start, tol):
    model = build_vehicle_model(lrv, speed=10.0, options=EngineOptions(
        newton_start=start, newton_absolute_tolerance=tol))
    model.add_force_provider(_Push(model))
    rec = _Recorder()
    model.add_force_provider(rec)
    res = model.simulate(0.06, 1e-4)
    return res, np.array(rec.samples)


def test_lrv_same_trajectory_fewer_iterations(lrv):
    """Detailed LRV (clearance joints, spinning wheelsets, revolute joints and drivers) pushed
    into its guides for 0.06 s: at the engine's tight Newton tolerance 1e-6 N the body
    positions with the previous-step start agree with Exudyn's zero start within 1e-9 m (the
    guide deflections are ~1e-5 m); at the run tolerance of 10 N the previous-step start needs
    fewer Newton iterations."""
    r0, s0 = _lrv_run(lrv, NewtonStart.ZERO, 1e-6)
    r1, s1 = _lrv_run(lrv, NewtonStart.PREVIOUS, 1e-6)
    assert s0.shape == s1.shape and len(s0) >= 59
    assert np.abs(s0 - s0[0]).max() > 1e-5
    np.testing.assert_allclose(s1, s0, rtol=0, atol=1e-9)
    r0, _ = _lrv_run(lrv, NewtonStart.ZERO, 10.0)
    r1, _ = _lrv_run(lrv, NewtonStart.PREVIOUS, 10.0)
    assert r1.newton_iterations < 0.9 * r0.newton_iterations


def test_previous_start_is_the_default():
    assert EngineOptions().newton_start is NewtonStart.PREVIOUS
