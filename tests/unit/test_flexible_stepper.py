"""Unit tests of vtihomolog.track.flexible.stepper (Newmark, point loads, sampling)."""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vtihomolog.errors import ModelBuildError
from vtihomolog.track.flexible.assembly import PHI, RW, V, W
from vtihomolog.track.flexible.loader import load_track_structure
from vtihomolog.track.flexible.stepper import (NewmarkStepper, PointMapper, RailLoads, _factorise,
                                               newmark_spectral_radius, sample, static_solution)
from vtihomolog.track.flexible.structure import build_track_model


def test_newmark_sdof_frequency_error_closed_form():
    """Average acceleration, undamped SDOF from u0 = 1: u_n = cos(n w_bar dt) with
    tan(w_bar dt/2) = w dt/2 (exact algorithmic frequency; Hughes 1987, Sect. 9.3)."""
    k, m, dt = 4.0e6, 10.0, 2e-4
    w = np.sqrt(k / m)
    s = NewmarkStepper(sp.csc_matrix([[m]]), sp.csc_matrix([[0.0]]), sp.csc_matrix([[k]]), dt)
    s.set_state(np.array([1.0]))
    s.initial_acceleration(np.zeros(1))
    wbar = 2.0 / dt * np.arctan(w * dt / 2.0)
    for n in range(1, 301):
        s.step(np.zeros(1))
    assert s.u[0] == pytest.approx(np.cos(300 * wbar * dt), abs=1e-9)
    # and not the exact-frequency solution (the test resolves the period elongation)
    assert abs(np.cos(300 * w * dt) - s.u[0]) > 1e-3


@pytest.mark.parametrize("gamma", [0.5, 0.55, 0.6])
@pytest.mark.parametrize("omega_dt", [0.3, 1.0, 3.0])
def test_newmark_numerical_damping_closed_form(gamma, omega_dt):
    """Newmark with beta = gamma / 2 on an undamped SDOF: after the first step the displacements
    obey u_n+1 = 2 A1 u_n - A2 u_n-1 with A1 = 1 - (gamma + 1/2) W^2 / (2 D),
    A2 = 1 - (gamma - 1/2) W^2 / D, D = 1 + beta W^2, W = omega dt (the invariants of the
    amplification matrix, Hughes 1987, Sect. 9.1), so a free vibration shrinks by sqrt(A2) per
    step (newmark_spectral_radius): none at gamma = 1/2, 2 % at gamma = 0.55, W = 1. The
    recurrence is fitted to the stepper's own displacements; tolerance 1e-9."""
    beta = gamma / 2.0
    m, dt = 10.0, 2e-4
    k = m * (omega_dt / dt) ** 2
    s = NewmarkStepper(sp.csc_matrix([[m]]), sp.csc_matrix([[0.0]]), sp.csc_matrix([[k]]), dt,
                       beta=beta, gamma=gamma)
    s.set_state(np.array([1.0]))
    s.initial_acceleration(np.zeros(1))
    u = [s.u[0]]
    for _ in range(40):
        s.step(np.zeros(1))
        u.append(s.u[0])
    u = np.array(u)
    X = np.column_stack([u[2:-1], -u[1:-2]])
    (two_a1, a2), *_ = np.linalg.lstsq(X, u[3:], rcond=None)
    D = 1.0 + beta * omega_dt ** 2
    assert two_a1 == pytest.approx(2.0 - (gamma + 0.5) * omega_dt ** 2 / D, rel=1e-9, abs=1e-12)
    assert a2 == pytest.approx(1.0 - (gamma - 0.5) * omega_dt ** 2 / D, rel=1e-9, abs=1e-12)
    rho = float(newmark_spectral_radius(omega_dt, beta, gamma))
    assert rho == pytest.approx(np.sqrt(a2), rel=1e-9)
    if gamma > 0.5:
        assert rho < 1.0 - 1e-3


def test_newmark_spectral_radius_limits():
    """Average acceleration: radius 1 at every W; beta = gamma / 2 > 1/4: below 1, with the
    small-W damping ratio (gamma - 1/2) W / 2 (radius ~ exp(-xi W); Hughes 1987, Sect. 9.1)."""
    W = np.array([1e-3, 0.1, 1.0, 10.0, 1e3])
    np.testing.assert_allclose(newmark_spectral_radius(W), 1.0, rtol=0, atol=1e-12)
    r = newmark_spectral_radius(W, 0.275, 0.55)
    assert np.all(r < 1.0) and np.all(r > 0.9)
    xi = -np.log(float(newmark_spectral_radius(0.01, 0.275, 0.55))) / 0.01
    assert xi == pytest.approx(0.05 * 0.01 / 2.0, rel=1e-3)


def test_newmark_static_limit_and_damped_decay():
    """Step load on a damped SDOF settles at f/k (static limit)."""
    k, m, c, dt = 1e6, 1.0, 200.0, 1e-4
    s = NewmarkStepper(sp.csc_matrix([[m]]), sp.csc_matrix([[c]]), sp.csc_matrix([[k]]), dt)
    for _ in range(5000):
        s.step(np.array([1000.0]))
    assert s.u[0] == pytest.approx(1e-3, rel=1e-6)


def test_banded_solver_equals_splu():
    """The RCM + banded Cholesky solve equals SuperLU's on a track matrix."""
    m = build_track_model(load_track_structure("crts_ii"), 8)
    A = (m.K + 4e8 * m.M).tocsc()
    b = np.random.default_rng(1).normal(size=m.n_dofs)
    np.testing.assert_allclose(_factorise(A)(b), spla.splu(A).solve(b), rtol=1e-9, atol=1e-18)


@pytest.fixture(scope="module")
def model():
    return build_track_model(load_track_structure("ballasted"), 10, lateral=True)


def test_load_vector_resultants(model):
    """Work-equivalent loads: vertical nodal forces sum to fz, their moment about x=0 is fz x;
    torque = e fz - h fy."""
    ts = model.structure
    loads = RailLoads(np.array([0, 1]), np.array([2.33, 4.71]), np.array([0.01, -0.02]),
                      np.array([3e3, -2e3]), np.array([-7e4, -6e4]))
    f = PointMapper(model).load_vector(loads)
    for r, (x, e, fy, fz) in enumerate(zip(loads.x, loads.lateral_offset, loads.fy, loads.fz)):
        line = model.rails[r]
        fw = f[line.dofs[W]]
        xs = line.x0 + np.arange(line.n_elements + 1) * line.element_length
        assert fw.sum() == pytest.approx(fz)
        assert (fw * xs).sum() + f[line.dofs[RW]].sum() == pytest.approx(fz * x)
        assert f[line.dofs[V]].sum() == pytest.approx(fy)
        assert f[line.dofs[PHI]].sum() == pytest.approx(e * fz - ts.rail.head_height * fy)


def test_sample_interpolates_nodal_values(model):
    """At a node the sample equals the nodal DOF; between nodes the cubic interpolation."""
    u = np.zeros(model.n_dofs)
    line = model.rails[1]
    u[line.dofs[W]] = np.sin(np.arange(line.n_elements + 1) * 0.3) * 1e-3
    u[line.dofs[PHI]] = 2e-3
    st = sample(model, u, u, [1, 1], [line.element_length * 7, 1.234])
    assert st.w[0] == pytest.approx(u[line.dofs[W][7]])
    assert st.phi[1] == pytest.approx(2e-3)
    assert st.w_dot[0] == pytest.approx(st.w[0])


def test_point_outside_raises(model):
    with pytest.raises(ModelBuildError):
        PointMapper(model).load_vector(RailLoads(np.array([0]), np.array([-1.0]), np.zeros(1),
                                                 np.zeros(1), np.ones(1)))
    with pytest.raises(ModelBuildError):
        PointMapper(model).load_vector(RailLoads(np.array([2]), np.array([1.0]), np.zeros(1),
                                                 np.zeros(1), np.ones(1)))


def test_lateral_load_rolls_rail_head_outwards(model):
    """A lateral force at the head (+y) moves the head +y: v - h phi > 0 (rail roll sign)."""
    loads = RailLoads(np.array([0]), np.array([3.0]), np.zeros(1), np.array([1e4]), np.zeros(1))
    u = static_solution(model, PointMapper(model).load_vector(loads))
    st = sample(model, u, None, [0], [3.0])
    assert st.v[0] - model.structure.rail.head_height * st.phi[0] > 0
    assert st.phi[0] < 0

