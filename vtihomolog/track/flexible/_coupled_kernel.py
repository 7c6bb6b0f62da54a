"""One compiled call for the implicit rail side of a coupled step (numba).

:meth:`vtihomolog.track.flexible.coupling.FlexibleTrackContact._implicit_track_step` chains, per
engine step, three wheel-rail contact evaluations, two contact-stiffness evaluations, the local
solves of the track and the loaded track update; on the compiled backends each of them is one
compiled call, and what remains is the Python between them (rail-state packing, wrappers, small
numpy operations: ~100 us per step, docs/performance.md). :func:`implicit_rail_side` does the
same operations in the same order in one compiled call (after the unloaded track step, which the
window's cell shifts keep in Python). It holds no new physics and no new numerics: it calls the
same kernels (``contact_step_packed``, ``rail_load_resultants``, ``rail_contact_stiffness`` of
:mod:`vtihomolog.contact._kernel`; ``sample_points``, ``local_response``, ``loaded_update`` of
:mod:`vtihomolog.track.flexible._kernel`), so the results are bitwise those of the Python chain
(tests/integration/test_flexible_fused_step.py).
"""
from __future__ import annotations

from numba import njit

from vtihomolog.contact._kernel import (contact_step_packed, rail_contact_stiffness,
                                        rail_load_resultants)
from vtihomolog.track.flexible._kernel import OK, loaded_update, local_response, sample_points

#: status slots of :func:`implicit_rail_side` (ST_SOLVES: local solves made, not a status)
ST_CONTACT, ST_SAMPLE, ST_LOCAL, ST_UPDATE, ST_SOLVES = 0, 1, 2, 3, 4


@njit(cache=True, error_model="numpy")
def rail_motion_change(r, r_prev, h):
    """Largest change of the rail motion under a wheel between two local solves [m]:
    ``max_p max(|dv_p|, |dw_p|, h |dphi_p|)`` with ``r = (v, w, phi)`` (3, n) [m, m, rad] and
    ``h`` [m] the load height above the torsion centre (roll as the lateral motion of the rail
    top it causes)."""
    big = 0.0
    for p in range(r.shape[1]):
        d = max(abs(r[0, p] - r_prev[0, p]), abs(r[1, p] - r_prev[1, p]),
                abs(h * (r[2, p] - r_prev[2, p])))
        if d > big:
            big = d
    return big


@njit(cache=True, error_model="numpy")
def wheels_in_contact(pt, col, previous, out):
    """Wheels in contact after an evaluation, and how many of them lost it since the previous.

    ``pt`` (W, 2, P, columns) are the contact's point results, ``col`` the column of the
    in-contact flag (1 or 0 per point); a wheel is in contact if the flags of its P points add
    up to more than 0.5. Writes ``out`` (W, 2) [bool] and returns the number of wheels that
    were in contact in ``previous`` (W, 2) [bool] and are not in ``out`` [-].
    """
    lost = 0
    for i in range(pt.shape[0]):
        for side in range(pt.shape[1]):
            total = 0.0
            for k in range(pt.shape[2]):
                total += pt[i, side, k, col]
            out[i, side] = total > 0.5
            if previous[i, side] and not out[i, side]:
                lost += 1
    return lost


@njit(cache=True, error_model="numpy")
def _pack_rail_state(smp, h, rail_packed, vertical, w_dot):
    """Contact rail state (6, W, 2) from a track sample (8, 2W): lateral ``v - h phi``, vertical
    ``w``, roll ``phi``; velocities zero except the vertical one, ``w_dot`` (if ``vertical``)."""
    W = rail_packed.shape[1]
    for i in range(W):
        for side in range(2):
            p = 2 * i + side
            rail_packed[0, i, side] = smp[1, p] - smp[2, p] * h
            rail_packed[1, i, side] = smp[0, p]
            rail_packed[2, i, side] = smp[2, p]
            rail_packed[3, i, side] = 0.0
            rail_packed[4, i, side] = w_dot[p] if vertical else 0.0
            rail_packed[5, i, side] = 0.0


@njit(cache=True, error_model="numpy")
def _contact(cs, idx, pos, rot, vel, angvel, rail_packed, s, hint, n_it, o_ws, o_pt, o_pvec,
             F_ws, T_ws, force, torque, alarm):
    """One contact evaluation into zeroed ``force``, ``torque`` (as WheelRailContact.compute)."""
    for b in range(force.shape[0]):
        for a in range(3):
            force[b, a] = 0.0
            torque[b, a] = 0.0
    return contact_step_packed(cs[0], cs[1], cs[2], cs[3], cs[4], cs[5], cs[6], cs[7], cs[8],
                               cs[9], cs[10], cs[11], cs[12], idx, pos, rot, vel, angvel,
                               rail_packed, s, hint, n_it, o_ws, o_pt, o_pvec, F_ws, T_ws,
                               force, torque, alarm)


@njit(cache=True, error_model="numpy")
def _evaluate(smp, h_pack, vertical, w_dot, cs, idx, pos, rot, vel, angvel, rail_packed, s, hint,
              n_it, o_ws, o_pt, o_pvec, F_ws, T_ws, force, torque, alarm, status):
    """Rail state from the sample, then one contact evaluation; False (status set) if it failed."""
    _pack_rail_state(smp, h_pack, rail_packed, vertical, w_dot)
    st = _contact(cs, idx, pos, rot, vel, angvel, rail_packed, s, hint, n_it, o_ws, o_pt, o_pvec,
                  F_ws, T_ws, force, torque, alarm)
    if st != 0:
        status[ST_CONTACT] = st
        return False
    return True


@njit(cache=True, error_model="numpy")
def _stiffness(o_pvec, o_pt, cols, h_load, vdamp, lateral, kc4, kc, smp, r_lin):
    """Contact stiffness (2W, 3, 3) and the rail motion it belongs to (as
    ``FlexibleTrackContact._update_rail_contact``)."""
    n = smp.shape[1]
    for p in range(n):
        r_lin[0, p] = smp[1, p]
        r_lin[1, p] = smp[0, p]
        r_lin[2, p] = smp[2, p]
    rail_contact_stiffness(o_pvec, o_pt, cols[0], cols[1], cols[2], cols[3], cols[4], cols[5],
                           h_load, False, vdamp, kc4)
    if not lateral:
        for p in range(n):
            for q in range(3):
                kc[p, 0, q] = 0.0
                kc[p, q, 0] = 0.0
                kc[p, 2, q] = 0.0
                kc[p, q, 2] = 0.0


@njit(cache=True, error_model="numpy")
def implicit_rail_side(cs, idx, pos, rot, vel, angvel, rail_packed, s, hint, n_first, n_next,
                       o_ws, o_pt, o_pvec, F_ws, T_ws, force, torque, alarm, cols,
                       kidx_w, kidx_v, kidx_phi, kcoef, kgeo, u, v, rail, xl,
                       uf, flex, f_scr, coefs, xstate, g_col, g_ptr, g_idx, g_val,
                       smp, kc4, kc, r_lin, res, gen, r, load, w_n, w_dot_n, w_dot,
                       h_pack, h_load, lateral, n_iter, vertical, gain, carry, vdamp, status,
                       n_max, tol, r_prev):
    """The implicit rail side of one coupled step, after the unloaded track step (numba).

    The operations of ``FlexibleTrackContact._implicit_track_step`` and the final contact
    evaluation of ``_compute_end``, in their order: the track sampled at the wheels at t_n; the
    contact on the predicted vehicle and those rails (``n_first`` search iterations); its
    stiffness; at least ``n_iter`` and at most ``n_max`` times the generalised loads and the
    local solve, between them the contact again on the solved rail motion (after ``n_iter``
    solves the iteration stops once the rail motion under every wheel changed by at most
    ``tol`` between the last two solves: :func:`rail_motion_change`); the loaded track update;
    the contact on the rails at t_n+1, whose ``force``, ``torque`` the vehicle gets and whose
    resultants are in ``res``.

    Parameters are the arrays of those calls (see the coupling); ``r_prev`` (3, n) is scratch;
    ``status`` (5,) int64 receives the status codes of the contact, the sampling, the local
    solves and the update (slots ``ST_*``; the function returns early at the first non-zero
    one) and the number of local solves made (slot ``ST_SOLVES``).
    """
    for k in range(5):
        status[k] = 0
    n = xl.shape[0]
    st = sample_points(kidx_w, kidx_v, kidx_phi, kcoef, kgeo[0], kgeo[1], u, v, rail, xl, smp)
    if st != OK:
        status[ST_SAMPLE] = st
        return
    for p in range(n):
        w_n[p] = smp[0, p]
        w_dot_n[p] = smp[5, p]
        w_dot[p] = carry * smp[5, p]
    if not _evaluate(smp, h_pack, vertical, w_dot, cs, idx, pos, rot, vel, angvel, rail_packed, s,
                     hint, n_first, o_ws, o_pt, o_pvec, F_ws, T_ws, force, torque, alarm, status):
        return
    _stiffness(o_pvec, o_pt, cols, h_load, vdamp, lateral, kc4, kc, smp, r_lin)
    resv = res.reshape(3, n)
    for p in range(n):
        r_prev[0, p] = r_lin[0, p]
        r_prev[1, p] = r_lin[1, p]
        r_prev[2, p] = r_lin[2, p]
    for it in range(n_max):
        rail_load_resultants(o_pvec, o_pt, cols[3], res)
        for p in range(n):
            fy, fz, e = resv[0, p], resv[1, p], resv[2, p]
            gen[0, p] = fy
            gen[1, p] = fz
            gen[2, p] = e * fz
            gen[2, p] -= h_load * fy
        st = local_response(kidx_w, kidx_v, kidx_phi, kcoef, kgeo, rail, xl, uf, flex, gen, kc,
                            r_lin, r, load)
        if st != OK:
            status[ST_LOCAL] = st
            return
        status[ST_SOLVES] = it + 1
        if it + 1 >= n_max or (it + 1 >= n_iter
                               and rail_motion_change(r, r_prev, h_load) <= tol):
            break
        for p in range(n):
            r_prev[0, p] = r[0, p]
            r_prev[1, p] = r[1, p]
            r_prev[2, p] = r[2, p]
            smp[0, p] = r[1, p]
            smp[1, p] = r[0, p]
            smp[2, p] = r[2, p]
            vz = r[1, p] - w_n[p]
            vz *= gain
            vz += carry * w_dot_n[p]
            w_dot[p] = vz
        if not _evaluate(smp, h_pack, vertical, w_dot, cs, idx, pos, rot, vel, angvel,
                         rail_packed, s, hint, n_next, o_ws, o_pt, o_pvec, F_ws, T_ws, force,
                         torque, alarm, status):
            return
        _stiffness(o_pvec, o_pt, cols, h_load, vdamp, lateral, kc4, kc, smp, r_lin)
    st = loaded_update(f_scr, coefs, xstate, uf, g_col, g_ptr, g_idx, g_val, kidx_w, kidx_v,
                       kidx_phi, kcoef, kgeo, rail, xl, load, smp)
    if st != OK:
        status[ST_UPDATE] = st
        return
    for p in range(n):
        w_dot[p] = smp[5, p]
    if not _evaluate(smp, h_pack, vertical, w_dot, cs, idx, pos, rot, vel, angvel, rail_packed, s,
                     hint, n_next, o_ws, o_pt, o_pvec, F_ws, T_ws, force, torque, alarm, status):
        return
    rail_load_resultants(o_pvec, o_pt, cols[3], res)
