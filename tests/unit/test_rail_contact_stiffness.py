"""Contact stiffness of each wheel against the motion of its rail, and the coupling options and
time-grid rules of the implicit rail side.

``WheelRailContact.rail_contact_stiffness`` is the Newton matrix of the implicit rail side: per
loaded point ``k_i a_i a_i^T`` with the Hertz normal stiffness ``k_i = 3 N_H / (2 delta)``
(N proportional to delta^1.5, Johnson 1985 Eq. 4.15) along the normal seen in the rail
coordinates (v, w, phi). It is an approximation of the contact's Jacobian: the contact measures
vertical overlaps, splits a shared overlap between tread and flange points and searches the
point on curved profiles, none of which the matrix has. Reference here: the Jacobian of the
generalised rail load (lateral, vertical force, torque) by central finite differences through
the contact itself (full search and Hertz evaluation) in tread contact; measured: vertical
term 1317 vs 982 MN/m. Checked: the vertical term within 40 % of it and of the same sign
(what the Newton iteration needs: tests/integration/test_flexible_flange_dt.py checks that the
iterations converge).
"""
from __future__ import annotations

import sys

import numpy as np
import pytest

from conftest import REPO_ROOT
from vtihomolog.definitions import load_vehicle
from vtihomolog.errors import DefinitionError
from vtihomolog.track.flexible.coupling import (DEFAULT_NEWMARK_GAMMA, DEFAULT_RAIL_ITERATIONS,
                                                DEFAULT_RAIL_ITERATIONS_MAX,
                                                DEFAULT_RAIL_TOLERANCE, GRID_TOLERANCE, ContactTime,
                                                CouplingOptions, RailSide, RailVelocity, grid_cell)

sys.path.insert(0, str(REPO_ROOT / "tests" / "integration"))
from test_flexible_coupling_harness import run  # noqa: E402


def _tread_contact():
    v = load_vehicle("lrv_magalhaes2016", "simple")
    model, prov, rec, res = run(v, "tangent_500m", 50 / 3.6, 2e-4, 1e-4, "crts_ii", s0=20.0)
    return model, prov


def _fd_jacobian(c, state, h):
    """-d(load on rail)/d(v, w, phi) per wheel by central differences, (W, 2, 3, 3)."""
    p0 = c.rail_state.packed.copy().reshape(6, c.n_wheelsets, 2)

    def gen():
        out = np.zeros((3, c.n_wheelsets, 2))
        c.rail_load_resultants(out)
        fy, fz, e = out
        return np.stack([fy, fz, e * fz - h * fy])

    J = np.zeros((c.n_wheelsets, 2, 3, 3))
    for comp, step in ((0, 2e-7), (1, 2e-7), (2, 2e-6)):
        gs = []
        for sgn in (1.0, -1.0):
            d = np.zeros(3)
            d[comp] = sgn * step
            p = p0.copy()
            p[0] += d[0] - h * d[2]          # lateral of the profile origin: v - h phi
            p[1] += d[1]                     # vertical w
            p[2] += d[2]                     # roll phi
            c.rail_state.packed[:] = p.reshape(c.rail_state.packed.shape)
            c.compute(state.time, state)
            gs.append(gen())
        J[..., :, comp] = -(gs[0] - gs[1]).transpose(1, 2, 0) / (2.0 * step)
    c.rail_state.packed[:] = p0.reshape(c.rail_state.packed.shape)
    c.compute(state.time, state)
    return J


def test_vertical_stiffness_against_finite_differences_of_the_contact():
    model, prov = _tread_contact()
    c = prov.contact
    state = model.state()
    c.compute(state.time, state)
    K = c.rail_contact_stiffness(prov.h).copy()
    J = _fd_jacobian(c, state, prov.h)
    kw, jw = K[..., 1, 1], J[..., 1, 1]
    assert (jw > 5e8).all()                      # all eight wheels loaded, ~1 GN/m
    np.testing.assert_allclose(kw, jw, rtol=0.40)
    # the dominant term: the vertical row is dominated by its diagonal in both
    assert (np.abs(K[..., 1, 0]) < 0.1 * kw).all() and (np.abs(J[..., 1, 0]) < 0.1 * jw).all()


def test_damping_column_against_finite_differences_in_the_rail_vertical_velocity():
    """``velocity_gain`` adds the normal damping's dependence on the rail's vertical velocity:
    ``K(g) - K(0) = g * (-d load / d w_dot)``. Reference: central differences of the generalised
    rail load in ``RailState.vertical_velocity`` through the contact itself (N = N_H - c_n w_n,
    linear in the velocity while in contact; the creep forces follow N, which the matrix
    with ``creep=True`` scales with), and the closed form ``c_n cos^2(delta)`` per loaded
    point. Tolerance 2 % on the vertical term (measured 0.17 %)."""
    model, prov = _tread_contact()
    c = prov.contact
    state = model.state()
    c.compute(state.time, state)
    gain = 2.0 / 1e-4                                    # Newmark gamma / (beta dt) at 1e-4 s
    K0 = c.rail_contact_stiffness(prov.h, creep=True).copy()
    K1 = c.rail_contact_stiffness(prov.h, creep=True, velocity_gain=gain).copy()
    D = (K1 - K0) / gain                                 # [N s/m] columns of the damping
    p0 = c.rail_state.packed.copy()
    h = prov.h

    def gen():
        out = np.zeros((3, c.n_wheelsets, 2))
        c.rail_load_resultants(out)
        fy, fz, e = out
        return np.stack([fy, fz, e * fz - h * fy])

    dv = 1e-3                                            # [m/s]
    gs = []
    for sgn in (1.0, -1.0):
        p = p0.copy()
        p[4] += sgn * dv                                 # row 4: vertical_velocity
        c.rail_state.packed[:] = p
        c.compute(state.time, state)
        gs.append(gen())
    c.rail_state.packed[:] = p0
    c.compute(state.time, state)
    Jv = -(gs[0] - gs[1]).transpose(1, 2, 0) / (2.0 * dv)     # (W, 2, 3) column of w_dot
    cn = c.settings.normal_damping
    out = c.outputs()
    # closed form of the law: c_n cos^2(delta) per loaded point (vertical velocity along the
    # normal, normal force back to the vertical); two-point tread contact here
    closed = cn * (np.cos(out["contact_angle [rad]"]) ** 2 * out["in_contact [-]"]).sum(axis=-1)
    assert (out["n_contacts [-]"] >= 1).all()
    np.testing.assert_allclose(Jv[..., 1], closed, rtol=0.02)
    np.testing.assert_allclose(D[..., 1, 1], Jv[..., 1], rtol=0.02)
    # the lateral load's dependence (the rail's vertical velocity also changes the lateral
    # creepage on the inclined contact plane, which the matrix does not linearise) is small
    assert (np.abs(D[..., 0, 1]) < 0.1 * D[..., 1, 1]).all() and (np.abs(Jv[..., 0]) < 0.1 * Jv[..., 1]).all()
    # only the vertical column: the contact is given no lateral or roll rail velocity
    np.testing.assert_array_equal(D[..., :, 0], 0.0)
    np.testing.assert_array_equal(D[..., :, 2], 0.0)
    with pytest.raises(DefinitionError, match="velocity_gain"):
        c.rail_contact_stiffness(prov.h, velocity_gain=-1.0)


def test_stiffness_is_zero_without_contact_and_symmetric_without_creep():
    model, prov = _tread_contact()
    c = prov.contact
    K = c.rail_contact_stiffness(prov.h)
    np.testing.assert_allclose(K, np.swapaxes(K, -1, -2), rtol=1e-12, atol=0.0)
    assert (np.linalg.eigvalsh(K) > -1e-6 * np.abs(K).max()).all()   # positive semi-definite
    Kc = c.rail_contact_stiffness(prov.h, creep=True)
    assert np.abs(Kc - K).max() > 0.0                                 # creep part present
    with pytest.raises(DefinitionError):
        c.rail_contact_stiffness(prov.h, out=np.zeros((2, 3, 3)))


def test_coupling_options_of_the_rail_side():
    assert CouplingOptions().rail_side_used is RailSide.EXPLICIT
    end = CouplingOptions(contact_time=ContactTime.END)
    assert end.rail_side_used is RailSide.IMPLICIT
    assert end.rail_iterations_used == DEFAULT_RAIL_ITERATIONS
    assert CouplingOptions(contact_time=ContactTime.END, rail_velocity_cutoff=500.0).rail_side_used \
        is RailSide.EXPLICIT
    with pytest.raises(DefinitionError, match="needs contact_time END"):
        CouplingOptions(rail_side=RailSide.IMPLICIT)
    with pytest.raises(DefinitionError, match="rail_velocity_cutoff"):
        CouplingOptions(contact_time=ContactTime.END, rail_side=RailSide.IMPLICIT,
                        rail_velocity_cutoff=100.0)
    with pytest.raises(DefinitionError, match="rail_iterations"):
        CouplingOptions(contact_time=ContactTime.END, rail_iterations=0)
    with pytest.raises(DefinitionError, match="needs rail_side IMPLICIT"):
        CouplingOptions(contact_time=ContactTime.END, rail_side=RailSide.EXPLICIT, rail_iterations=2)
    with pytest.raises(DefinitionError, match="RailSide"):
        CouplingOptions(contact_time=ContactTime.END, rail_side="implicit")
    # the settling iterations: off by default (most = least = DEFAULT_RAIL_ITERATIONS), the
    # settling tolerance; an explicit rail_iterations alone keeps its fixed count; EXPLICIT has one
    assert end.rail_iterations_max_used == DEFAULT_RAIL_ITERATIONS_MAX
    assert end.rail_tolerance_used == DEFAULT_RAIL_TOLERANCE
    assert CouplingOptions(contact_time=ContactTime.END, rail_iterations=3).rail_iterations_max_used == 3
    assert CouplingOptions(contact_time=ContactTime.END, rail_iterations=1,
                           rail_iterations_max=5).rail_iterations_max_used == 5
    assert CouplingOptions().rail_iterations_max_used == 1
    with pytest.raises(DefinitionError, match="rail_iterations_max"):
        CouplingOptions(contact_time=ContactTime.END, rail_iterations=3, rail_iterations_max=2)
    with pytest.raises(DefinitionError, match="rail_iterations_max > 1 needs rail_side IMPLICIT"):
        CouplingOptions(rail_iterations_max=2)
    with pytest.raises(DefinitionError, match="rail_tolerance"):
        CouplingOptions(contact_time=ContactTime.END, rail_tolerance=-1e-6)
    assert end.rail_velocity_used is RailVelocity.VERTICAL
    assert CouplingOptions().rail_velocity_used is RailVelocity.NONE
    assert CouplingOptions(contact_time=ContactTime.END,
                           rail_velocity=RailVelocity.NONE).rail_velocity_used is RailVelocity.NONE
    with pytest.raises(DefinitionError, match="VERTICAL needs rail_side IMPLICIT"):
        CouplingOptions(rail_velocity=RailVelocity.VERTICAL)
    with pytest.raises(DefinitionError, match="RailVelocity"):
        CouplingOptions(contact_time=ContactTime.END, rail_velocity="vertical")
    # the track's Newmark rule: beta = gamma / 2, gamma from DEFAULT_NEWMARK_GAMMA
    assert end.newmark_gamma_used == DEFAULT_NEWMARK_GAMMA
    assert end.newmark_beta_used == DEFAULT_NEWMARK_GAMMA / 2
    avg = CouplingOptions(contact_time=ContactTime.END, newmark_gamma=0.5)
    assert (avg.newmark_beta_used, avg.newmark_gamma_used) == (0.25, 0.5)
    for bad in (0.49, 1.2, float("nan"), "0.55", True):
        with pytest.raises(DefinitionError, match="newmark_gamma"):
            CouplingOptions(contact_time=ContactTime.END, newmark_gamma=bad)


def test_grid_cell_counts_each_dt_interval_once():
    dt = 1e-4
    # on the grid, and just below a grid point by engine round-off: that point's cell
    assert grid_cell(0.0, dt) == 0
    assert grid_cell(5 * dt, dt) == 5
    assert grid_cell(5 * dt - 0.5 * GRID_TOLERANCE * dt, dt) == 5
    # a halved step's mid time, and an engine continuing half a step off the grid
    assert grid_cell(5.5 * dt, dt) == 5
    assert [grid_cell((k + 0.5) * dt, dt) for k in range(3)] == [0, 1, 2]


def test_rail_motion_change_is_the_largest_displacement_change():
    """The settling measure of the extra rail-side iterations: the largest of |dv|, |dw| and
    h |dphi| over the wheels [m] (closed form on three hand-made wheels)."""
    from vtihomolog.track.flexible._coupled_kernel import rail_motion_change
    r_prev = np.zeros((3, 3))
    r = np.zeros((3, 3))
    r[0, 0] = 2e-6          # lateral
    r[1, 1] = -3e-6         # vertical
    r[2, 2] = 5e-5          # roll [rad], times h = 0.1 m: 5e-6 m
    assert rail_motion_change(r, r_prev, 0.1) == pytest.approx(5e-6, rel=1e-12)
    assert rail_motion_change(r, r_prev, 0.01) == pytest.approx(3e-6, rel=1e-12)
    assert rail_motion_change(r_prev, r_prev, 0.1) == 0.0
