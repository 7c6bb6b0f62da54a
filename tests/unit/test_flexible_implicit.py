"""Implicit rail side of the wheel-rail coupling (NewmarkStepper.begin_step / local_response /
finish_step, track/flexible/_kernel.py).

With the explicit rail side the track step gets the contact load extrapolated from the last two
contact evaluations; with the implicit rail side the load is linearised in the rail motion under
the wheel (contact stiffness) and solved for with the track step by a Woodbury update of the
constant factor, with one Newton iteration (as FlexibleTrackContact does). Checked here:

1. the Woodbury step equals the direct sparse solve of the stiffened Newmark system (the
   reference path), up to the neglected coupling of load groups 1.9 m apart within one step;
2. the element blocks of ``K_eff^-1`` are those of the dense inverse;
3. the scheme against the monolithic solution: a wheel mass pressed along a 60 degree flange
   normal onto the CRTS II track through a stiff linear contact spring, integrated (a) as one
   Newmark system of track + wheel (the reference, same discretisation), (b) staggered with the
   implicit rail side as in the coupling (contact load and stiffness at the predicted wheel and
   the rail at t_n, one Newton iteration), (c) staggered with the explicit extrapolated load. (b) follows (a) within
   2 % of the peak contact force over 20 ms at dt = 1e-4 s; (c) does not (it grows), i.e. the
   correction is what makes the stiff contact stable at this step;
4. the same with a contact damper against the rail's vertical velocity (RailVelocity.VERTICAL)
   on a tread normal, against the monolithic solution with that damper.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from vtihomolog.track.flexible.loader import load_track_structure
from vtihomolog.track.flexible.stepper import (Backend, NewmarkStepper, PointMapper,
                                               element_block_dofs, point_rows)
from vtihomolog.track.flexible.window import MovingWindowTrack

DT = 1e-4


@pytest.fixture(scope="module")
def window():
    return MovingWindowTrack(load_track_structure("crts_ii"), DT, 30.0, vehicle_length=10.0)


def _random_case(window, rng):
    m = window.model
    xs = np.repeat([8.13, 10.0, 17.31, 19.2], 2)
    rail = np.tile([0, 1], 4)
    npt = xs.size
    gen = rng.normal(size=(3, npt)) * np.array([[1e4], [6e4], [1e3]])
    kc = np.zeros((npt, 3, 3))
    for p in range(npt):
        a = rng.normal(size=(2, 3)) * np.array([1.0, 1.0, 0.1])
        kc[p] = 1e9 * a.T @ a
    r_n = rng.normal(size=(3, npt)) * 1e-4
    r_nm1 = r_n + rng.normal(size=(3, npt)) * 1e-6
    x0 = rng.normal(size=3 * m.n_dofs) * 1e-5
    return xs, rail, gen, kc, r_n, r_nm1, x0


def _implicit_step(stepper, mapper, rail, x, gen, kc, r_lin):
    """One track step with the load ``gen - kc (r - r_lin)``; returns the sample after it and
    ``kc r``."""
    stepper.begin_step()
    r, load = stepper.local_response(mapper, rail, x, gen, kc, r_lin)
    out = stepper.finish_step(mapper, rail, x, load)
    return out, np.einsum("pab,bp->ap", np.asarray(kc, float), r)


@pytest.mark.parametrize("gamma", [0.5, 0.55])
def test_woodbury_step_equals_the_stiffened_direct_solve(window, gamma):
    """Kernel (Woodbury, per-wheelset blocks) vs scipy spsolve of (K_eff + B^T Kc B) u = rhs;
    average acceleration and the numerically damped rule of the coupled runs (beta = gamma / 2)."""
    rng = np.random.default_rng(1)
    if gamma != 0.5:
        window = MovingWindowTrack(load_track_structure("crts_ii"), DT, 30.0, vehicle_length=10.0,
                                   newmark_beta=gamma / 2.0, newmark_gamma=gamma)
    m = window.model
    xs, rail, gen, kc, r_n, r_nm1, x0 = _random_case(window, rng)
    ref = NewmarkStepper(m.M, m.damping_time_domain(), m.K, DT, backend=Backend.NUMPY,
                         beta=gamma / 2.0, gamma=gamma)
    ref_map = PointMapper(m, backend=Backend.NUMPY)
    fast = window.stepper
    fast.x[:] = x0
    ref.x[:] = x0
    r_lin = 2.0 * r_n - r_nm1
    o1, z1 = _implicit_step(fast, window.mapper, rail, xs, gen, kc, r_lin)
    o2, z2 = _implicit_step(ref, ref_map, rail, xs, gen, kc, r_lin)
    # the groups 1.87 m apart are coupled within one step by ~1e-6 of the local flexibility
    for a, b in ((fast.x, ref.x), (z1, z2), (o1, o2)):
        assert np.abs(a - b).max() <= 2e-5 * np.abs(b).max()
    # and the correction matters: without the stiffness the step differs by far more
    plain = NewmarkStepper(m.M, m.damping_time_domain(), m.K, DT, backend=Backend.NUMPY,
                           beta=gamma / 2.0, gamma=gamma)
    plain.x[:] = x0
    o3, _ = _implicit_step(plain, ref_map, rail, xs, gen, np.zeros_like(kc), r_lin)
    assert np.abs(o3 - o2)[:3].max() > 0.1 * np.abs(o2[:3]).max()


def test_element_flexibility_is_the_block_of_the_inverse():
    """F[e] equals rows/columns of the dense inverse of K_eff at the element's DOFs (1e-9)."""
    w = MovingWindowTrack(load_track_structure("crts_ii"), DT, 8.0, rear_length=3.0,
                          front_length=3.0, absorbing_length=1.0)
    st = w.stepper
    F = st.element_flexibility(w.mapper)
    inv = np.linalg.inv(st._keff.toarray())
    J = element_block_dofs(w.mapper)
    for e in (0, J.shape[0] // 2, J.shape[0] - 1):
        ok = J[e] >= 0
        blk = inv[np.ix_(J[e][ok], J[e][ok])]
        np.testing.assert_allclose(F[e][np.ix_(ok, ok)], blk, rtol=1e-9, atol=1e-9 * np.abs(blk).max())


def _monolithic_and_staggered(window, k_c, n_steps, implicit, rail_side_load=50e3, m_w=600.0,
                              c_c=0.0, rail_velocity=True, angle_deg=60.0):
    """Wheel mass on a linear contact spring (and damper) along a flange normal, 3 ways (see
    module doc). The damper ``c_c`` [N s/m] acts on the wheel's normal velocity against the
    rail's vertical velocity seen along the normal (kinematics ``(0, n_z, 0)``, as the contact
    is given it with ``RailVelocity.VERTICAL``); ``rail_velocity=False`` gives the staggered
    scheme no rail velocity (``RailVelocity.NONE``: the damper acts on the wheel alone)."""
    m = window.model
    n = m.n_dofs
    h = float(window.mapper.kgeo[2])
    gamma = np.deg2rad(angle_deg)
    nvec = np.array([np.sin(gamma), -np.cos(gamma)])          # force on the left rail (y, z)
    ell = -0.03                                                 # gauge side of the left rail
    a = np.array([nvec[0], nvec[1], -h * nvec[0] + ell * nvec[1]])   # (v, w, phi)
    a_d = np.array([0.0, nvec[1], 0.0])                         # damper: rail vertical velocity
    xp = np.array([window.anchor])
    rail = np.array([0])
    Bp = point_rows(window.mapper, rail, xp)                   # rows v, w, phi
    aB = np.asarray(Bp.T @ a).ravel()
    adB = np.asarray(Bp.T @ a_d).ravel()
    # (a) monolithic: DOFs [track, wheel]; potential k/2 (u_w - aB.u)^2, damper force
    # c (u_w' - adB.u') along the normal
    Ka = sp.bmat([[m.K + k_c * sp.csr_matrix(np.outer(aB, aB)), sp.csr_matrix(-k_c * aB[:, None])],
                  [sp.csr_matrix(-k_c * aB[None, :]), sp.csr_matrix([[k_c]])]]).tocsc()
    Ma = sp.block_diag([m.M, sp.csr_matrix([[m_w]])]).tocsc()
    Ca = sp.bmat([[m.damping_time_domain() + c_c * sp.csr_matrix(np.outer(aB, adB)),
                   sp.csr_matrix(-c_c * aB[:, None])],
                  [sp.csr_matrix(-c_c * adB[None, :]), sp.csr_matrix([[c_c]])]]).tocsc()
    mono = NewmarkStepper(Ma, Ca, Ka, DT, backend=Backend.NUMPY)
    f = np.zeros(n + 1)
    f[-1] = rail_side_load
    N_mono = np.empty(n_steps)
    for i in range(n_steps):
        mono.step(f)
        N_mono[i] = (k_c * (mono.u[-1] - aB @ mono.u[:n])
                     + c_c * (mono.v[-1] - adB @ mono.v[:n]))
    # (b)/(c) staggered: track first, then the wheel's own implicit Newmark step against the
    # rail at t_n+1. (b) as FlexibleTrackContact with RailSide.IMPLICIT: the contact load and
    # stiffness at the wheel predicted to t_n+1 and the rail at t_n, the rail motion solved with
    # the load linearised in it (the damper through the Newmark velocity of the rail, gain
    # gamma / (beta dt) = 2 / dt), once more about that motion, then the step completed. (c) the
    # explicit rail side: the load extrapolated from the last two contact forces.
    tr = NewmarkStepper(m.M, m.damping_time_domain(), m.K, DT, backend=Backend.NUMBA)
    gain = 2.0 / DT if rail_velocity else 0.0
    kc = (k_c * np.outer(a, a) + c_c * gain * np.outer(a, a_d))[None]
    u = v = acc = 0.0
    N_n = N_nm1 = 0.0
    r_n = np.zeros((3, 1))
    wd_n = 0.0
    N_st = np.empty(n_steps)
    c = DT * DT / 4.0
    for i in range(n_steps):
        tr.begin_step()
        if implicit:
            u_pred = u + DT * v + 0.5 * DT * DT * acc          # end-of-step predictor
            v_pred = v + DT * acc
            r_lin = r_n
            for _ in range(2):                                 # DEFAULT_RAIL_ITERATIONS
                qd = a_d[1] * (gain * (r_lin[1, 0] - r_n[1, 0]) - wd_n) if rail_velocity else 0.0
                N_lin = k_c * (u_pred - float(a @ r_lin[:, 0])) + c_c * (v_pred - qd)
                r_lin, load = tr.local_response(window.mapper, rail, xp, (N_lin * a)[:, None], kc, r_lin)
        else:
            load = ((2.0 * N_n - N_nm1) * a)[:, None]
        out = tr.finish_step(window.mapper, rail, xp, load)
        r_new = out[[1, 0, 2]]
        wd_new = float(out[5, 0])
        q = float(a @ r_new[:, 0])
        qd = a_d[1] * wd_new if rail_velocity else 0.0
        # m acc1 = P - k (u1 - q) - c (v1 - qd); u1 = u + dt v + dt^2/4 (acc + acc1),
        # v1 = v + dt/2 (acc + acc1)
        acc1 = ((rail_side_load - k_c * (u + DT * v + c * acc - q) - c_c * (v + 0.5 * DT * acc - qd))
                / (m_w + k_c * c + 0.5 * DT * c_c))
        u1 = u + DT * v + c * (acc + acc1)
        v = v + 0.5 * DT * (acc + acc1)
        u, acc = u1, acc1
        N_nm1, N_n = N_n, k_c * (u - q) + c_c * (v - qd)
        r_n = r_new
        wd_n = wd_new
        N_st[i] = N_n
        if not np.isfinite(N_n) or abs(N_n) > 1e9:
            N_st[i:] = np.nan
            break
    return N_mono, N_st


@pytest.mark.parametrize("k_c", [2e8, 1e9])
def test_staggered_implicit_rail_side_follows_the_monolithic_solution(window, k_c):
    """Validation against the monolithic Newmark solution of track + wheel (2 % of the peak)."""
    n_steps = 200                                              # 20 ms
    N_mono, N_imp = _monolithic_and_staggered(window, k_c, n_steps, implicit=True)
    peak = np.abs(N_mono).max()
    assert peak > 50e3                                          # the step load overshoots
    assert np.nanmax(np.abs(N_imp - N_mono)) <= 0.02 * peak
    _, N_exp = _monolithic_and_staggered(window, k_c, n_steps, implicit=False)
    err_exp = np.abs(N_exp - N_mono)
    assert not np.all(np.isfinite(err_exp)) or np.nanmax(err_exp) > 0.2 * peak


@pytest.mark.parametrize("k_c", [2e8, 1e9])
def test_contact_damping_on_the_rail_velocity_follows_the_monolithic_solution(window, k_c):
    """The contact's normal damping against the rail's vertical velocity (RailVelocity.VERTICAL:
    the Newmark velocity of the rail within the implicit iterations, linearised with the gain
    gamma / (beta dt) in the contact stiffness) against the monolithic Newmark solution with the
    damper between wheel and rail: within 1.5 % of the peak force (measured 0.72 / 0.90 %) on a
    tread normal, damper 3e5 N s/m (two loaded points at the default 1e5 N s/m are 2e5). Without
    the rail velocity (RailVelocity.NONE, the damper against the ground) the error is > 3 %
    (measured 9.7 / 3.5 %): the damper is what the comparison sees."""
    n_steps = 200
    N_mono, N_vert = _monolithic_and_staggered(window, k_c, n_steps, implicit=True, c_c=3e5,
                                               angle_deg=0.0)
    peak = np.abs(N_mono).max()
    assert peak > 50e3
    assert np.nanmax(np.abs(N_vert - N_mono)) <= 0.015 * peak
    _, N_none = _monolithic_and_staggered(window, k_c, n_steps, implicit=True, c_c=3e5,
                                          angle_deg=0.0, rail_velocity=False)
    assert np.nanmax(np.abs(N_none - N_mono)) > 0.03 * peak
