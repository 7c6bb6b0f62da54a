"""Unit tests of vtihomolog.track.flexible._kernel (compiled track step) against the reference path.

The numpy/scipy path of stepper.py (``Backend.NUMPY``: scipy sparse mat-vecs, LAPACK dpbtrs,
``np.add.at``, fancy-index gathers) is the reference; its physics is validated elsewhere
(tests/unit/test_flexible_stepper.py, tests/validation/test_winkler_static.py,
tests/validation/test_moving_load_fryba.py). Tolerances: both paths evaluate the same formulas in a
different summation order (CSR rows vs scipy's, dot products in the substitutions vectorised and
reassociated vs LAPACK's), so they differ by round-off: ~1e-16 relative per operation, grown by
the conditioning of the effective matrix and by the Newmark recurrence over the steps (measured
2e-13 for displacements after 3000 steps). Accelerations ``a = 4/dt^2 (u_new - u) - ...`` amplify
the round-off of u by differencing, velocities by half of that.
"""
import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vtihomolog.errors import ModelBuildError, SimulationStopped, StopReason
from vtihomolog.track.flexible import _kernel
from vtihomolog.track.flexible.assembly import W
from vtihomolog.track.flexible.loader import load_track_structure
from vtihomolog.track.flexible.stepper import (Backend, NewmarkStepper, PointMapper, RailLoads,
                                               _factorise, sample)
from vtihomolog.track.flexible.structure import build_track_model
from vtihomolog.track.flexible.window import MovingWindowTrack


def _rel(a, b):
    """max |a - b| / max |b| (b the reference)."""
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


@pytest.fixture(scope="module")
def crts_runs():
    """CRTS II window (default lengths, 2295 DOF, lateral) with eight moving wheel loads, run
    2000 steps of 1e-4 s at 30 m/s (6 m: nine cell shifts) by both backends."""
    ts = load_track_structure("crts_ii")
    n_wheels, veh = 8, 10.8
    rail = np.tile([0, 1], n_wheels // 2)
    x0 = 30.0 - np.repeat(np.linspace(0.0, veh, n_wheels // 2), 2)
    rng = np.random.default_rng(3)
    phase = rng.uniform(0, 2 * np.pi, n_wheels)
    runs = {}
    for b in Backend:
        win = MovingWindowTrack(ts, 1e-4, 30.0, vehicle_length=veh, backend=b)
        fz0 = -np.full(n_wheels, 6e4)
        win.initialise(RailLoads(rail, x0, np.zeros(n_wheels), np.zeros(n_wheels), fz0))
        hist, smp = [], []
        for k in range(2000):
            x = x0 + 30.0 * 1e-4 * (k + 1)
            fz = fz0 * (1.0 + 0.2 * np.sin(2 * np.pi * 80.0 * k * 1e-4 + phase))
            fy = 5e3 * np.sin(2 * np.pi * 30.0 * k * 1e-4 + phase)
            e = 0.01 * np.cos(phase)
            smp.append(win.sample_array(rail, x).copy())
            win.step(RailLoads(rail, x, e, fy, fz), float(x.max()))
            if k % 100 == 99:
                st = win.stepper
                hist.append((st.u.copy(), st.v.copy(), st.a.copy()))
        runs[b] = dict(win=win, hist=hist, smp=np.array(smp))
    return runs


def test_compiled_step_matches_reference_over_2000_steps_with_cell_shifts(crts_runs):
    """Displacements of both paths agree to 1e-10 relative (round-off of a different summation
    order, see module docstring), velocities to 1e-9, accelerations to 1e-8, every 100 steps over
    2000 steps with 9 cell shifts of the window; the loads really deflect the track (~mm)."""
    ref, new = crts_runs[Backend.NUMPY], crts_runs[Backend.NUMBA]
    assert new["win"].stepper.backend is Backend.NUMBA
    assert ref["win"].stepper.backend is Backend.NUMPY
    assert new["win"].n_shifts == ref["win"].n_shifts >= 8
    assert new["win"].n_dofs == 2295
    for (u0, v0, a0), (u1, v1, a1) in zip(ref["hist"], new["hist"]):
        assert np.abs(u0).max() > 1e-4        # the wheel loads deflect the rails (not a zero state)
        assert _rel(u1, u0) <= 1e-10
        assert _rel(v1, v0) <= 1e-9
        assert _rel(a1, a0) <= 1e-8


def test_sampled_rail_states_match_reference(crts_runs):
    """Rail w, v, phi, slopes and velocities at the (moving) wheel positions before every step:
    each row agrees to 1e-10 relative to its maximum over the run."""
    s0, s1 = crts_runs[Backend.NUMPY]["smp"], crts_runs[Backend.NUMBA]["smp"]
    assert s0.shape == (2000, 8, 8)
    for r, name in enumerate(_kernel.SAMPLE_ROWS):
        assert np.abs(s0[:, r]).max() > 0, name
        assert _rel(s1[:, r], s0[:, r]) <= 1e-10, name


@pytest.fixture(scope="module", params=[True, False], ids=["lateral", "vertical"])
def ballasted(request):
    return build_track_model(load_track_structure("ballasted"), 10, lateral=request.param)


def _loads(m, rng, n):
    L, ne = m.rails[0].element_length, m.rails[0].n_elements
    x = rng.uniform(0.0, ne * L, n)
    x[:3] = [0.0, ne * L, 5 * L]                  # both ends and a node
    x[3] = x[4] = 2.37                            # two loads in one element
    fy = rng.normal(size=n) * 3e3 if m.lateral else np.zeros(n)
    return RailLoads(rng.integers(0, 2, n), x, rng.normal(size=n) * 0.02, fy,
                     -rng.uniform(3e4, 8e4, n))


def test_load_scatter_matches_np_add_at_and_keeps_resultants(ballasted):
    """Compiled scatter vs the reference ``np.add.at`` path: equal to 1e-12 relative; and the
    vertical nodal forces of each rail sum to its applied vertical forces (statics of the
    work-equivalent load, 1e-12)."""
    m = ballasted
    rng = np.random.default_rng(7)
    loads = _loads(m, rng, 12)
    f_ref = PointMapper(m, Backend.NUMPY).load_vector(loads)
    pm = PointMapper(m)
    assert pm.backend is Backend.NUMBA
    f = pm.load_vector(loads)
    assert _rel(f, f_ref) <= 1e-12
    for r in (0, 1):
        sel = loads.rail == r
        assert f[m.rails[r].dofs[W]].sum() == pytest.approx(loads.fz[sel].sum(), rel=1e-12)
    # adds to a given vector
    base = rng.normal(size=m.n_dofs)
    np.testing.assert_allclose(pm.load_vector(loads, out=base.copy()), base + f_ref, rtol=1e-12,
                               atol=1e-9)


def test_sample_matches_reference_and_interpolates_nodes(ballasted):
    """Compiled sampling vs the reference gather (1e-12 relative per row); at a node the vertical
    displacement equals the nodal DOF (shape-function property N_i(x_j) = delta_ij)."""
    m = ballasted
    rng = np.random.default_rng(11)
    u, v = rng.normal(size=m.n_dofs), rng.normal(size=m.n_dofs)
    loads = _loads(m, rng, 10)
    a = PointMapper(m, Backend.NUMPY).sample_array(u, v, loads.rail, loads.x)
    b = PointMapper(m).sample_array(u, v, loads.rail, loads.x)
    rows = range(8) if m.lateral else (0, 3, 5)
    for r in rows:
        assert _rel(b[r], a[r]) <= 1e-12, _kernel.SAMPLE_ROWS[r]
    if not m.lateral:
        assert np.all(b[[1, 2, 4, 6, 7]] == 0.0)
    line = m.rails[1]
    st = sample(m, u, None, [1], [5 * line.element_length], mapper=PointMapper(m))
    assert st.w[0] == pytest.approx(u[line.dofs[W][5]], rel=1e-12)
    assert st.w_dot[0] == 0.0


def test_band_solve_matches_splu_on_the_effective_track_matrix():
    """Compiled banded substitution vs SuperLU on K + a1 C + a0 M of the CRTS II model (dt 1e-4):
    1e-10 relative; the layout holds no subnormal numbers (they would slow the solve), each row
    is stored from its envelope start, and the envelope skips work."""
    m = build_track_model(load_track_structure("crts_ii"), 12)
    A = (m.K + 2e4 * m.damping_time_domain() + 4e8 * m.M).tocsc()
    fac = _factorise(A)
    nb = max(4, 4 * ((fac.bw + 3) // 4))
    layout = _kernel.band_layout(fac.cb)
    for val, ptr, start in (layout[0:3], layout[4:7]):
        assert not np.any((val != 0) & (np.abs(val) < np.finfo(float).tiny))
        np.testing.assert_array_equal(np.diff(ptr), nb - start)
        assert start.mean() > 0.2 * nb              # the envelope does skip work
    b = np.random.default_rng(2).normal(size=m.n_dofs)
    buf = np.zeros((2, m.n_dofs + nb))
    buf[0, nb:] = b[fac.perm]
    _kernel.band_solve(*layout, buf)
    x = np.empty(m.n_dofs)
    x[fac.perm] = buf[0, nb:]
    ref = spla.splu(A).solve(b)
    assert _rel(x, ref) <= 1e-10
    assert _rel(A @ x, b) <= 1e-10


@pytest.mark.parametrize("gamma", [0.5, 0.55])
def test_full_load_vector_step_matches_reference_with_damping(ballasted, gamma):
    """``NewmarkStepper.step(f)`` compiled vs reference on a damped track model, 300 steps of a
    random load history: u to 1e-10, v to 1e-9, a to 1e-8 relative; average acceleration and
    the numerically damped rule of the coupled runs (beta = gamma / 2)."""
    m = ballasted
    C = m.damping_time_domain()
    assert C.nnz > 0
    nm = dict(beta=gamma / 2.0, gamma=gamma)
    s0 = NewmarkStepper(m.M, C, m.K, 1e-4, backend=Backend.NUMPY, **nm)
    s1 = NewmarkStepper(m.M, C, m.K, 1e-4, **nm)
    assert s1.backend is Backend.NUMBA and s0.backend is Backend.NUMPY
    rng = np.random.default_rng(5)
    f = rng.normal(size=m.n_dofs) * 1e4
    for k in range(300):
        fk = f * np.sin(0.05 * k)
        s0.step(fk)
        s1.step(fk)
    assert np.abs(s0.u).max() > 0
    assert _rel(s1.u, s0.u) <= 1e-10
    assert _rel(s1.v, s0.v) <= 1e-9
    assert _rel(s1.a, s0.a) <= 1e-8
    assert s1.time == pytest.approx(s0.time)


def test_compiled_sdof_has_the_closed_form_period_elongation():
    """Undamped SDOF from u0 = 1 through the compiled step: u_n = cos(n w_bar dt),
    tan(w_bar dt / 2) = w dt / 2 (average acceleration; Hughes 1987, Sect. 9.3), to 1e-9."""
    k, m, dt = 4.0e6, 10.0, 2e-4
    s = NewmarkStepper(sp.csc_matrix([[m]]), sp.csc_matrix([[0.0]]), sp.csc_matrix([[k]]), dt)
    assert s.backend is Backend.NUMBA
    s.set_state(np.array([1.0]))
    s.initial_acceleration(np.zeros(1))
    for _ in range(300):
        s.step(np.zeros(1))
    wbar = 2.0 / dt * np.arctan(np.sqrt(k / m) * dt / 2.0)
    assert s.u[0] == pytest.approx(np.cos(300 * wbar * dt), abs=1e-9)
    assert abs(np.cos(300 * np.sqrt(k / m) * dt) - s.u[0]) > 1e-3


def test_default_backend_is_compiled_for_the_validation_paths():
    """The Winkler and Frýba validation tests call the public API with defaults
    (PointMapper, stepper.sample, MovingWindowTrack): those run the compiled kernels."""
    ts = dataclasses.replace(load_track_structure("rolland_continuous"), rail_element_length=0.1)
    win = MovingWindowTrack(ts, 1e-4, 0.0, rear_length=10, front_length=10, lateral=False,
                            absorbing_length=4)
    assert win.stepper.backend is Backend.NUMBA and win.mapper.backend is Backend.NUMBA
    assert PointMapper(win.model).backend is Backend.NUMBA


def test_bad_input_raises():
    """Points outside the section, bad rail index, lateral force on a vertical-only model, a
    backend that is not a Backend: ModelBuildError; a non-finite load: SimulationStopped
    (DIVERGED) with the state unchanged."""
    m = build_track_model(load_track_structure("ballasted"), 6, lateral=False)
    pm = PointMapper(m)
    one = np.ones(1)
    with pytest.raises(ModelBuildError, match="outside"):
        pm.load_vector(RailLoads(np.array([0]), np.array([-1.0]), 0 * one, 0 * one, one))
    with pytest.raises(ModelBuildError, match="rail index"):
        pm.sample_array(np.zeros(m.n_dofs), None, [2], [1.0])
    with pytest.raises(ModelBuildError, match="vertical-only"):
        pm.load_vector(RailLoads(np.array([0]), np.array([1.0]), 0 * one, one, one))
    with pytest.raises(ModelBuildError, match="Backend"):
        PointMapper(m, backend="numba")
    s = NewmarkStepper(m.M, m.damping_time_domain(), m.K, 1e-4)
    s.step(pm.load_vector(RailLoads(np.array([0]), np.array([1.0]), 0 * one, 0 * one, -1e4 * one)))
    before = s.x.copy()
    with pytest.raises(SimulationStopped) as exc:
        s.step_point_loads(pm, [0], [1.0], [0.0], [0.0], [np.nan])
    assert exc.value.info.reason is StopReason.DIVERGED
    np.testing.assert_array_equal(s.x, before)
    # the scratch buffers are not poisoned: the next finite step equals the reference
    r = NewmarkStepper(m.M, m.damping_time_domain(), m.K, 1e-4, backend=Backend.NUMPY)
    r.set_state(before[:s.n], before[s.n:2 * s.n], before[2 * s.n:])
    f = pm.load_vector(RailLoads(np.array([1]), np.array([2.0]), 0 * one, 0 * one, -2e4 * one))
    s.step(f)
    r.step(f)
    assert _rel(s.u, r.u) <= 1e-10
