"""The clearance kernel after the de-duplication of the slice law: bitwise identical to before.

:func:`vtihomolog.joints._kernel.clearance_kernel` used to repeat the slice law inline; it now
calls :func:`~vtihomolog.joints._kernel.slice_contact_geometry` and
:func:`~vtihomolog.joints._kernel.slice_contact_load` (the functions of the compiled Jacobian).
Reference: the previous inline kernel, kept verbatim below (``_inline_kernel_reference``,
commit b4bfbda), itself checked against the numpy law of Eqs. (2)-(6) of Magalhaes, Ambrosio,
Pombo (2016), Proc IMechE K 230(3) in tests/unit/test_clearance_kernel.py. Tolerance: zero
(``np.array_equal``) on every output -- forces, torques, impact velocities, diagnostics -- for
random states with both contact laws, contact and free flight.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from vtihomolog.joints._kernel import (_BA, _BP, _CL, _DAMP, _FLOOR, _HALF, _HYST, _INVDV, _JA,
                                       _JP, _K, _MU, _N, _RJ, _STATION, _V0, N_DIAG,
                                       clearance_kernel, packed_arrays)

from test_clearance_kernel import mixed_arrays, rotation


@njit(cache=True, fastmath=False, nogil=True)
def _inline_kernel_reference(fgeo, igeo, pos, rot, vel, om, iv, force, torque, new_iv, diag):  # pragma: no cover - compiled
    """Slice loop of the clearance law (numba); outputs are written in place.

    Parameters
    ----------
    fgeo, igeo : ndarray
        From :func:`packed_arrays`.
    pos : ndarray (B, 3)
        Centre-of-mass positions, global [m].
    rot : ndarray (B, 3, 3)
        Rotation matrices body -> global [-].
    vel, om : ndarray (B, 3)
        Velocities [m/s] and angular velocities (global) [rad/s].
    iv : ndarray (S,)
        Stored impact velocity [m/s].
    force, torque : ndarray (B, 3)
        Output: body forces [N] and torques about the centres of mass [N m] (overwritten).
    new_iv : ndarray (S,)
        Output: impact-velocity state for the next call [m/s].
    diag : ndarray (S, 13)
        Output: diagnostics, columns :data:`DIAG_COLUMNS` (flags as 0/1).

    Returns
    -------
    bool
        True if any slice is in contact.

    Notes
    -----
    Steps 1-5 of :func:`vtihomolog.joints.clearance.clearance_joint_loads` per slice, in the
    same floating-point order where it matters (``d0 = a_J - a_B`` first); Eqs. (2), (3),
    (5), (6) of [1].
    """
    S = fgeo.shape[0]
    force[:, :] = 0.0
    torque[:, :] = 0.0
    any_contact = False
    # pass 1: geometry of every slice
    for k in range(S):
        bi = igeo[k, 0]
        bj = igeo[k, 1]
        uj0 = rot[bi, 0, 0] * fgeo[k, _JA] + rot[bi, 0, 1] * fgeo[k, _JA + 1] + rot[bi, 0, 2] * fgeo[k, _JA + 2]
        uj1 = rot[bi, 1, 0] * fgeo[k, _JA] + rot[bi, 1, 1] * fgeo[k, _JA + 1] + rot[bi, 1, 2] * fgeo[k, _JA + 2]
        uj2 = rot[bi, 2, 0] * fgeo[k, _JA] + rot[bi, 2, 1] * fgeo[k, _JA + 1] + rot[bi, 2, 2] * fgeo[k, _JA + 2]
        ub0 = rot[bj, 0, 0] * fgeo[k, _BA] + rot[bj, 0, 1] * fgeo[k, _BA + 1] + rot[bj, 0, 2] * fgeo[k, _BA + 2]
        ub1 = rot[bj, 1, 0] * fgeo[k, _BA] + rot[bj, 1, 1] * fgeo[k, _BA + 1] + rot[bj, 1, 2] * fgeo[k, _BA + 2]
        ub2 = rot[bj, 2, 0] * fgeo[k, _BA] + rot[bj, 2, 1] * fgeo[k, _BA + 1] + rot[bj, 2, 2] * fgeo[k, _BA + 2]
        ri0 = rot[bi, 0, 0] * fgeo[k, _JP] + rot[bi, 0, 1] * fgeo[k, _JP + 1] + rot[bi, 0, 2] * fgeo[k, _JP + 2]
        ri1 = rot[bi, 1, 0] * fgeo[k, _JP] + rot[bi, 1, 1] * fgeo[k, _JP + 1] + rot[bi, 1, 2] * fgeo[k, _JP + 2]
        ri2 = rot[bi, 2, 0] * fgeo[k, _JP] + rot[bi, 2, 1] * fgeo[k, _JP + 1] + rot[bi, 2, 2] * fgeo[k, _JP + 2]
        rj0 = rot[bj, 0, 0] * fgeo[k, _BP] + rot[bj, 0, 1] * fgeo[k, _BP + 1] + rot[bj, 0, 2] * fgeo[k, _BP + 2]
        rj1 = rot[bj, 1, 0] * fgeo[k, _BP] + rot[bj, 1, 1] * fgeo[k, _BP + 1] + rot[bj, 1, 2] * fgeo[k, _BP + 2]
        rj2 = rot[bj, 2, 0] * fgeo[k, _BP] + rot[bj, 2, 1] * fgeo[k, _BP + 1] + rot[bj, 2, 2] * fgeo[k, _BP + 2]
        # d0 = a_J - a_B = (R_i p_i - R_j p_j) + (x_i - x_j): offsets and the (small) relative
        # position are formed before they are added to each other
        d00 = (ri0 - rj0) + (pos[bi, 0] - pos[bj, 0])
        d01 = (ri1 - rj1) + (pos[bi, 1] - pos[bj, 1])
        d02 = (ri2 - rj2) + (pos[bi, 2] - pos[bj, 2])
        aj0 = pos[bi, 0] + ri0
        aj1 = pos[bi, 1] + ri1
        aj2 = pos[bi, 2] + ri2
        cos = uj0 * ub0 + uj1 * ub1 + uj2 * ub2
        d0u = d00 * ub0 + d01 * ub1 + d02 * ub2
        st = fgeo[k, _STATION]
        if igeo[k, 2] != 0:      # slice on the journal: t fixed, s by projection
            t = st
            s = d0u + st * cos
            other = s
        else:                    # slice on the bearing: s fixed, t by projection
            s = st
            t = (st - d0u) / cos
            other = t
        tu0 = t * uj0
        tu1 = t * uj1
        tu2 = t * uj2
        e0 = d00 + tu0 - s * ub0
        e1 = d01 + tu1 - s * ub1
        e2 = d02 + tu2 - s * ub2
        dist = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        delta = dist - fgeo[k, _CL]
        half = fgeo[k, _HALF]
        inside = abs(other - half) <= half
        contact = inside and delta > 0.0
        dn = max(dist, 1e-300)
        n0 = e0 / dn
        n1 = e1 / dn
        n2 = e2 / dn
        rJ = fgeo[k, _RJ]
        diag[k, 0] = delta
        diag[k, 1] = 0.0
        diag[k, 2] = 0.0
        diag[k, 3] = 0.0
        diag[k, 4] = 0.0
        diag[k, 5] = 1.0 if contact else 0.0
        diag[k, 6] = 1.0 if inside else 0.0
        diag[k, 7] = aj0 + tu0 + rJ * n0
        diag[k, 8] = aj1 + tu1 + rJ * n1
        diag[k, 9] = aj2 + tu2 + rJ * n2
        diag[k, 10] = n0
        diag[k, 11] = n1
        diag[k, 12] = n2
        new_iv[k] = 0.0
        if contact:
            any_contact = True
    if not any_contact:
        return False
    # pass 2: velocities and forces (all slices, as the reference does once any is in contact)
    for k in range(S):
        bi = igeo[k, 0]
        bj = igeo[k, 1]
        p0 = diag[k, 7]
        p1 = diag[k, 8]
        p2 = diag[k, 9]
        n0 = diag[k, 10]
        n1 = diag[k, 11]
        n2 = diag[k, 12]
        contact = diag[k, 5] != 0.0
        ri0 = p0 - pos[bi, 0]
        ri1 = p1 - pos[bi, 1]
        ri2 = p2 - pos[bi, 2]
        rj0 = p0 - pos[bj, 0]
        rj1 = p1 - pos[bj, 1]
        rj2 = p2 - pos[bj, 2]
        vi0 = vel[bi, 0] + (om[bi, 1] * ri2 - om[bi, 2] * ri1)
        vi1 = vel[bi, 1] + (om[bi, 2] * ri0 - om[bi, 0] * ri2)
        vi2 = vel[bi, 2] + (om[bi, 0] * ri1 - om[bi, 1] * ri0)
        vj0 = vel[bj, 0] + (om[bj, 1] * rj2 - om[bj, 2] * rj1)
        vj1 = vel[bj, 1] + (om[bj, 2] * rj0 - om[bj, 0] * rj2)
        vj2 = vel[bj, 2] + (om[bj, 0] * rj1 - om[bj, 1] * rj0)
        w0 = vi0 - vj0
        w1 = vi1 - vj1
        w2 = vi2 - vj2
        dd = w0 * n0 + w1 * n1 + w2 * n2
        vt0 = w0 - dd * n0
        vt1 = w1 - dd * n1
        vt2 = w2 - dd * n2
        speed = math.sqrt(vt0 * vt0 + vt1 * vt1 + vt2 * vt2)
        delta = diag[k, 0]
        pen = delta if contact else 0.0
        expo = fgeo[k, _N]
        fr = fgeo[k, _K] * (pen if expo == 1.0 else pen ** expo)     # pow(x, 1) == x exactly
        floor = fgeo[k, _FLOOR]
        if contact and igeo[k, 3] != 0:
            niv = iv[k] if iv[k] > 0.0 else max(dd, floor)
        else:
            niv = 0.0
        new_iv[k] = niv
        fr = fr * (1.0 + fgeo[k, _HYST] * dd / max(niv, floor))
        fr = fr + fgeo[k, _DAMP] * dd
        fr = max(fr, 0.0) if contact else 0.0
        cd = min(max((speed - fgeo[k, _V0]) * fgeo[k, _INVDV], 0.0), 1.0)
        ft = fgeo[k, _MU] * cd * fr
        q = ft / max(speed, fgeo[k, _V0])
        f0 = -(fr * n0 + q * vt0)
        f1 = -(fr * n1 + q * vt1)
        f2 = -(fr * n2 + q * vt2)
        diag[k, 1] = dd
        diag[k, 2] = fr
        diag[k, 3] = ft
        diag[k, 4] = speed
        force[bi, 0] += f0
        force[bi, 1] += f1
        force[bi, 2] += f2
        force[bj, 0] -= f0
        force[bj, 1] -= f1
        force[bj, 2] -= f2
        torque[bi, 0] += ri1 * f2 - ri2 * f1
        torque[bi, 1] += ri2 * f0 - ri0 * f2
        torque[bi, 2] += ri0 * f1 - ri1 * f0
        torque[bj, 0] -= rj1 * f2 - rj2 * f1
        torque[bj, 1] -= rj2 * f0 - rj0 * f2
        torque[bj, 2] -= rj0 * f1 - rj1 * f0
    return True


def _random_state(A, seed):
    rng = np.random.default_rng(seed)
    B = A.n_bodies
    noise = 1e-4 if seed % 4 == 0 else 8e-4      # every fourth: (mostly) free flight
    pos = rng.normal(0.0, noise, (B, 3))
    rot = np.array([rotation(rng, 4e-3 * noise / 8e-4) for _ in range(B)])
    vel = rng.normal(0.0, 0.05, (B, 3))
    om = rng.normal(0.0, 0.5, (B, 3))
    iv = np.where(rng.random(A.n_slices) < 0.5, 0.0, rng.uniform(1e-4, 0.2, A.n_slices))
    return pos, rot, vel, om, iv


def _both(A, state):
    fgeo, igeo = packed_arrays(A)
    S, B = A.n_slices, A.n_bodies
    out = []
    for fn in (_inline_kernel_reference, clearance_kernel):
        f, m, niv, d = np.full((B, 3), np.nan), np.full((B, 3), np.nan), np.full(S, np.nan), \
            np.full((S, N_DIAG), np.nan)
        hit = fn(fgeo, igeo, *state, f, m, niv, d)
        out.append((hit, f, m, niv, d))
    return out


@pytest.mark.parametrize("seed", range(60))
def test_kernel_is_bitwise_the_previous_inline_kernel(seed):
    """Random positions, rotations, velocities and impact velocities on joints of both laws
    (elastic-damped n = 1, 1.5; Lankarani-Nikravesh n = 1.5), both carriers: every output of
    the kernel is bit for bit the previous inline kernel's."""
    A = mixed_arrays()
    (h0, *ref), (h1, *new) = _both(A, _random_state(A, seed))
    assert h0 == h1
    for a, b in zip(ref, new):
        assert np.array_equal(a, b)


def test_random_states_cover_contact_free_flight_and_both_laws():
    """The cases above include states without contact, with contact of both laws and with
    non-zero forces, so that the comparison is not between zeros."""
    A = mixed_arrays()
    fgeo, igeo = packed_arrays(A)
    seen, ln_force, ed_force = set(), 0.0, 0.0
    for seed in range(60):
        (hit, f, m, niv, d), _ = _both(A, _random_state(A, seed))
        seen.add(bool(hit))
        c = d[:, 5] != 0
        ln_force = max(ln_force, float(d[c & (igeo[:, 3] != 0), 2].max(initial=0.0)))
        ed_force = max(ed_force, float(d[c & (igeo[:, 3] == 0), 2].max(initial=0.0)))
    assert seen == {True, False}
    assert ln_force > 10.0 and ed_force > 10.0
