"""Compiled (numba) clearance-joint kernel, equivalent to :func:`clearance_joint_loads`.

The numpy function :func:`vtihomolog.joints.clearance.clearance_joint_loads` is the validated
reference; this module evaluates the same slice law in one compiled loop over the slices,
which removes the ~60 numpy calls per step (overhead-bound on ~100 slices). Select it with
``clearance_joint_loads(..., kernel="numba")`` or call :func:`clearance_joint_loads_numba`.

:func:`clearance_slice_load` (= :func:`slice_contact_geometry` + :func:`slice_contact_load`)
is the same law for one slice, on the rows of its two bodies: the building block of the
compiled Jacobian of the clearance user function (:mod:`vtihomolog.engine.connector_uf`).

Packed layout (built once per :class:`~vtihomolog.joints.clearance.ClearanceJointArrays` by
:func:`packed_arrays`): one float matrix and one int matrix per slice, so that a call passes
few arguments (numba's dispatcher costs ~0.1-0.3 us per argument).

References
----------
[1] Magalhaes H., Ambrosio J., Pombo J. (2016) Railway vehicle modelling for the
    vehicle-track interaction compatibility analysis. Proc IMechE Part K 230(3).
"""
from __future__ import annotations

import math
import weakref

import numpy as np
from numba import njit

# column indices of the float matrix of packed_arrays
_JP, _JA, _BP, _BA = 0, 3, 6, 9
(_STATION, _HALF, _RJ, _CL, _K, _N, _DAMP, _HYST, _MU, _V0, _INVDV, _FLOOR) = range(12, 24)
N_FLOAT = 24
# int matrix: body_i, body_j, on_journal, is_ln
N_INT = 4
#: columns of the diagnostics matrix of :func:`clearance_kernel`
DIAG_COLUMNS = ("penetration", "penetration_rate", "normal_force", "friction_force",
                "slip_speed", "in_contact", "axially_inside", "contact_point_x",
                "contact_point_y", "contact_point_z", "normal_x", "normal_y", "normal_z")
N_DIAG = len(DIAG_COLUMNS)
#: row length of the geometry output of :func:`slice_contact_geometry` (it writes the geometric
#: columns of the diagnostics layout :data:`DIAG_COLUMNS`)
GEO_SIZE = N_DIAG

_PACKED: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def packed_arrays(arrays) -> tuple[np.ndarray, np.ndarray]:
    """Per-slice data of a :class:`ClearanceJointArrays` as one float and one int matrix.

    Parameters
    ----------
    arrays : ClearanceJointArrays

    Returns
    -------
    fgeo : ndarray (S, 24)
        Journal point, journal axis, bearing point, bearing axis (body axes) [m], [-]; then
        station [m], half length of the non-carrying member [m], journal radius [m],
        clearance [m], stiffness [N/m^n], exponent [-], damping [N s/m], hysteresis factor
        3 (1 - c_e^2) / 4 [-], friction coefficient [-], v0 [m/s], 1 / (v1 - v0) [s/m],
        impact-velocity floor [m/s].
    igeo : ndarray (S, 4) of int64
        Journal body, bearing body, slice-on-journal flag, Lankarani-Nikravesh flag.

    Notes
    -----
    Cached per arrays object (the arrays are immutable).
    """
    hit = _PACKED.get(arrays)
    if hit is not None:
        return hit
    A = arrays
    f = np.column_stack([A.journal_point, A.journal_axis, A.bearing_point, A.bearing_axis,
                         A.station, A._half_other, A.journal_radius, A.clearance, A.stiffness,
                         A.exponent, A.damping, A.hysteresis, A.friction, A.v0, A._inv_dv,
                         A.impact_velocity_floor]).astype(float)
    i = np.column_stack([A.body_i, A.body_j, A.on_journal, A._is_ln]).astype(np.int64)
    out = (np.ascontiguousarray(f), np.ascontiguousarray(i))
    _PACKED[arrays] = out
    return out


@njit(cache=True, fastmath=False, nogil=True)
def clearance_kernel(fgeo, igeo, pos, rot, vel, om, iv, force, torque, new_iv, diag):  # pragma: no cover - compiled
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
    (5), (6) of [1]. The slice law is the one of :func:`slice_contact_geometry` and
    :func:`slice_contact_load` (also the building blocks of the compiled Jacobian of
    :mod:`vtihomolog.engine.connector_uf`); the kernel sums their loads over the slices in
    contact and fills the diagnostics (the penetration rate and slip speed of every slice once
    any slice is in contact, as the numpy reference does).
    """
    S = fgeo.shape[0]
    force[:, :] = 0.0
    torque[:, :] = 0.0
    any_contact = False
    # pass 1: geometry of every slice, written into the diagnostics rows
    for k in range(S):
        contact = slice_contact_geometry(k, fgeo, igeo, pos, rot, diag, k)
        diag[k, 1] = 0.0
        diag[k, 2] = 0.0
        diag[k, 3] = 0.0
        diag[k, 4] = 0.0
        diag[k, 5] = 1.0 if contact else 0.0
        new_iv[k] = 0.0
        if contact:
            any_contact = True
    if not any_contact:
        return False
    # pass 2: velocities of all slices (diagnostics), loads of the slices in contact
    load = np.empty(9)
    for k in range(S):
        if diag[k, 5] != 0.0:
            dd, fr, ft, speed, niv = slice_contact_load(k, fgeo, igeo, iv, pos, vel, om, diag, k,
                                                        load)
            bi = igeo[k, 0]
            bj = igeo[k, 1]
            force[bi, 0] += load[0]
            force[bi, 1] += load[1]
            force[bi, 2] += load[2]
            force[bj, 0] -= load[0]
            force[bj, 1] -= load[1]
            force[bj, 2] -= load[2]
            torque[bi, 0] += load[3]
            torque[bi, 1] += load[4]
            torque[bi, 2] += load[5]
            torque[bj, 0] += load[6]
            torque[bj, 1] += load[7]
            torque[bj, 2] += load[8]
            new_iv[k] = niv
        else:
            # out of contact the load is zero (adding it would not change the sums)
            dd, _, _, _, speed, _, _, _, _, _, _, _, _, _ = _slice_motion(k, igeo, pos, vel, om,
                                                                          diag, k)
            fr = 0.0
            ft = 0.0
        diag[k, 1] = dd
        diag[k, 2] = fr
        diag[k, 3] = ft
        diag[k, 4] = speed
    return True


class ClearanceKernel:
    """Preallocated numba evaluation of one :class:`ClearanceJointArrays` (engine fast path).

    Parameters
    ----------
    arrays : ClearanceJointArrays

    Notes
    -----
    :meth:`__call__` returns views of internal buffers that the next call overwrites.
    """

    def __init__(self, arrays):
        self.arrays = arrays
        self.fgeo, self.igeo = packed_arrays(arrays)
        S, B = arrays.n_slices, arrays.n_bodies
        self.force = np.zeros((B, 3))
        self.torque = np.zeros((B, 3))
        self._iv = [np.zeros(S), np.zeros(S)]
        self._flip = 0
        self.diag = np.zeros((S, N_DIAG))
        self.any_contact = False

    def __call__(self, pos, rot, vel, om, iv):
        """Evaluate; returns ``(force (B, 3) [N], torque (B, 3) [N m], new_iv (S,) [m/s])``."""
        self._flip ^= 1
        out_iv = self._iv[self._flip]          # never the array passed in as iv
        if out_iv is iv:
            self._flip ^= 1
            out_iv = self._iv[self._flip]
        self.any_contact = clearance_kernel(self.fgeo, self.igeo, pos, rot, vel, om, iv,
                                            self.force, self.torque, out_iv, self.diag)
        return self.force, self.torque, out_iv


def diagnostics_from_matrix(diag: np.ndarray):
    """:class:`~vtihomolog.joints.clearance.ClearanceDiagnostics` from the kernel's matrix."""
    from vtihomolog.joints.clearance import ClearanceDiagnostics
    d = np.array(diag, copy=True)
    return ClearanceDiagnostics(penetration=d[:, 0], penetration_rate=d[:, 1],
                                normal_force=d[:, 2], friction_force=d[:, 3],
                                slip_speed=d[:, 4], in_contact=d[:, 5] != 0.0,
                                axially_inside=d[:, 6] != 0.0, contact_point=d[:, 7:10],
                                normal=d[:, 10:13])


def clearance_joint_loads_numba(arrays, position, rotation, velocity, angular_velocity,
                                impact_velocity):
    """:func:`~vtihomolog.joints.clearance.clearance_joint_loads` evaluated by the numba kernel.

    Same parameters [m], [-], [m/s], [rad/s] and returns (force [N], torque [N m],
    new impact velocity [m/s], diagnostics) as the numpy reference, as fresh arrays.
    """
    from vtihomolog.errors import DefinitionError
    A = arrays
    S, B = A.n_slices, A.n_bodies
    pos = np.ascontiguousarray(position, dtype=float)
    rot = np.ascontiguousarray(rotation, dtype=float)
    vel = np.ascontiguousarray(velocity, dtype=float)
    om = np.ascontiguousarray(angular_velocity, dtype=float)
    iv = np.ascontiguousarray(impact_velocity, dtype=float)
    if pos.shape != (B, 3) or rot.shape != (B, 3, 3) or iv.shape != (S,) \
            or vel.shape != (B, 3) or om.shape != (B, 3):
        raise DefinitionError(f"expected position/velocity/angular_velocity ({B}, 3), rotation "
                              f"({B}, 3, 3) and impact_velocity ({S},); got {pos.shape}, "
                              f"{rot.shape} and {iv.shape}", key_path="position")
    fgeo, igeo = packed_arrays(A)
    force, torque, new_iv = np.zeros((B, 3)), np.zeros((B, 3)), np.zeros(S)
    diag = np.zeros((S, N_DIAG))
    clearance_kernel(fgeo, igeo, pos, rot, vel, om, iv, force, torque, new_iv, diag)
    return force, torque, new_iv, diagnostics_from_matrix(diag)


@njit(cache=True, fastmath=False, nogil=True)
def clearance_slice_load(k, fgeo, igeo, iv, pos, rot, vel, om, out):  # pragma: no cover - compiled
    """Load of one slice on its two bodies (numba), the per-slice term of :func:`clearance_kernel`.

    Parameters
    ----------
    k : int
        Slice row of ``fgeo`` / ``igeo``.
    fgeo, igeo : ndarray
        From :func:`packed_arrays`.
    iv : ndarray (S,)
        Stored impact velocity [m/s] (read only: the onset value is used, not stored).
    pos : ndarray (B, 3)
        Centre-of-mass positions, global [m].
    rot : ndarray (B, 3, 3)
        Rotation matrices body -> global [-].
    vel, om : ndarray (B, 3)
        Velocities [m/s] and angular velocities (global) [rad/s].
    out : ndarray (9,)
        Output: force on the journal body i = ``igeo[k, 0]`` [N] (the bearing body
        j = ``igeo[k, 1]`` gets its negative), torque on body i about its centre of mass
        [N m], torque on body j about its centre of mass [N m].

    Returns
    -------
    bool
        True if the slice is in contact (else ``out`` is zero).

    Notes
    -----
    The same operations, in the same order, as one slice of passes 1 and 2 of
    :func:`clearance_kernel` (Eqs. (2), (3), (5), (6) of [1]); the force of a slice depends on
    the poses and velocities of its two bodies only, which is what makes a per-slice Jacobian
    cheap (:mod:`vtihomolog.engine.connector_uf`). The kernel's sum over the slices of this
    load is its body load (tests/unit/test_clearance_jacobian.py).
    """
    geo = np.empty((1, GEO_SIZE))
    if not slice_contact_geometry(k, fgeo, igeo, pos, rot, geo, 0):
        for c in range(9):
            out[c] = 0.0
        return False
    slice_contact_load(k, fgeo, igeo, iv, pos, vel, om, geo, 0, out)
    return True


@njit(cache=True, fastmath=False, nogil=True, inline="always")
def slice_contact_geometry(k, fgeo, igeo, pos, rot, geo, g):  # pragma: no cover - compiled
    """Contact geometry of one slice (numba): the position-level half of
    :func:`clearance_slice_load`.

    Parameters
    ----------
    k : int
        Slice row of ``fgeo`` / ``igeo``.
    fgeo, igeo : ndarray
        From :func:`packed_arrays`.
    pos : ndarray (B, 3)
        Centre-of-mass positions, global [m].
    rot : ndarray (B, 3, 3)
        Rotation matrices body -> global [-].
    geo : ndarray (G, GEO_SIZE)
        Output, row ``g``, in the columns of :data:`DIAG_COLUMNS`: penetration [m] (0),
        axially-inside flag 0/1 [-] (6), contact point, global [m] (7-9), normal [-] (10-12);
        filled in and out of contact; the other columns are not touched. (The kernel passes its
        diagnostics matrix.)
    g : int
        Row of ``geo`` to write (a row index, not a row view: views cost reference counting
        in the slice loop).

    Returns
    -------
    bool
        True if the slice is in contact (axially inside and penetration > 0).

    Notes
    -----
    Steps 1-3 of :func:`vtihomolog.joints.clearance.clearance_joint_loads` (contact search on
    the slice, penetration, Eq. (2) of [1]); ``d0 = a_J - a_B`` is formed from the offsets and
    the (small) relative position before they are added to each other.
    """
    bi = igeo[k, 0]
    bj = igeo[k, 1]
    a = fgeo[k, _JA]
    b = fgeo[k, _JA + 1]
    c_ = fgeo[k, _JA + 2]
    uj0 = rot[bi, 0, 0] * a + rot[bi, 0, 1] * b + rot[bi, 0, 2] * c_
    uj1 = rot[bi, 1, 0] * a + rot[bi, 1, 1] * b + rot[bi, 1, 2] * c_
    uj2 = rot[bi, 2, 0] * a + rot[bi, 2, 1] * b + rot[bi, 2, 2] * c_
    a = fgeo[k, _BA]
    b = fgeo[k, _BA + 1]
    c_ = fgeo[k, _BA + 2]
    ub0 = rot[bj, 0, 0] * a + rot[bj, 0, 1] * b + rot[bj, 0, 2] * c_
    ub1 = rot[bj, 1, 0] * a + rot[bj, 1, 1] * b + rot[bj, 1, 2] * c_
    ub2 = rot[bj, 2, 0] * a + rot[bj, 2, 1] * b + rot[bj, 2, 2] * c_
    a = fgeo[k, _JP]
    b = fgeo[k, _JP + 1]
    c_ = fgeo[k, _JP + 2]
    ri0 = rot[bi, 0, 0] * a + rot[bi, 0, 1] * b + rot[bi, 0, 2] * c_
    ri1 = rot[bi, 1, 0] * a + rot[bi, 1, 1] * b + rot[bi, 1, 2] * c_
    ri2 = rot[bi, 2, 0] * a + rot[bi, 2, 1] * b + rot[bi, 2, 2] * c_
    a = fgeo[k, _BP]
    b = fgeo[k, _BP + 1]
    c_ = fgeo[k, _BP + 2]
    rj0 = rot[bj, 0, 0] * a + rot[bj, 0, 1] * b + rot[bj, 0, 2] * c_
    rj1 = rot[bj, 1, 0] * a + rot[bj, 1, 1] * b + rot[bj, 1, 2] * c_
    rj2 = rot[bj, 2, 0] * a + rot[bj, 2, 1] * b + rot[bj, 2, 2] * c_
    d00 = (ri0 - rj0) + (pos[bi, 0] - pos[bj, 0])
    d01 = (ri1 - rj1) + (pos[bi, 1] - pos[bj, 1])
    d02 = (ri2 - rj2) + (pos[bi, 2] - pos[bj, 2])
    cos = uj0 * ub0 + uj1 * ub1 + uj2 * ub2
    d0u = d00 * ub0 + d01 * ub1 + d02 * ub2
    st = fgeo[k, _STATION]
    if igeo[k, 2] != 0:
        t = st
        s = d0u + st * cos
        other = s
    else:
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
    dn = max(dist, 1e-300)
    n0 = e0 / dn
    n1 = e1 / dn
    n2 = e2 / dn
    rJ = fgeo[k, _RJ]
    geo[g, 0] = delta
    geo[g, 6] = 1.0 if inside else 0.0
    geo[g, 7] = (pos[bi, 0] + ri0) + tu0 + rJ * n0
    geo[g, 8] = (pos[bi, 1] + ri1) + tu1 + rJ * n1
    geo[g, 9] = (pos[bi, 2] + ri2) + tu2 + rJ * n2
    geo[g, 10] = n0
    geo[g, 11] = n1
    geo[g, 12] = n2
    return inside and delta > 0.0


@njit(cache=True, fastmath=False, nogil=True, inline="always")
def slice_contact_load(k, fgeo, igeo, iv, pos, vel, om, geo, g, out):  # pragma: no cover - compiled
    """Load of one slice in contact from its geometry (numba): the velocity-level half of
    :func:`clearance_slice_load`.

    Parameters
    ----------
    k : int
        Slice row of ``fgeo`` / ``igeo``.
    fgeo, igeo : ndarray
        From :func:`packed_arrays`.
    iv : ndarray (S,)
        Stored impact velocity [m/s] (read only).
    pos : ndarray (B, 3)
        Centre-of-mass positions, global [m].
    vel, om : ndarray (B, 3)
        Velocities [m/s] and angular velocities (global) [rad/s].
    geo : ndarray (G, GEO_SIZE)
        From :func:`slice_contact_geometry` (this slice in contact).
    g : int
        Row of ``geo``.
    out : ndarray (9,)
        Output: as :func:`clearance_slice_load`.

    Returns
    -------
    penetration_rate, normal_force, friction_force, slip_speed, impact_velocity : float
        [m/s], [N], [N], [m/s], [m/s]: the slice's diagnostics and its impact-velocity state
        for the next call (0 for the elastic-damped law).

    Notes
    -----
    Steps 4-5 of :func:`vtihomolog.joints.clearance.clearance_joint_loads`: normal force of
    Eq. (2) (elastic-damped) or Eq. (3) (Lankarani-Nikravesh, impact velocity captured at the
    onset) and the modified Coulomb friction of Eqs. (5)-(6) of [1].
    """
    dd, vt0, vt1, vt2, speed, ri0, ri1, ri2, rj0, rj1, rj2, n0, n1, n2 = _slice_motion(
        k, igeo, pos, vel, om, geo, g)
    delta = geo[g, 0]
    expo = fgeo[k, _N]
    fr = fgeo[k, _K] * (delta if expo == 1.0 else delta ** expo)
    floor = fgeo[k, _FLOOR]
    if igeo[k, 3] != 0:
        niv = iv[k] if iv[k] > 0.0 else max(dd, floor)
    else:
        niv = 0.0
    fr = fr * (1.0 + fgeo[k, _HYST] * dd / max(niv, floor))
    fr = fr + fgeo[k, _DAMP] * dd
    fr = max(fr, 0.0)
    cd = min(max((speed - fgeo[k, _V0]) * fgeo[k, _INVDV], 0.0), 1.0)
    ft = fgeo[k, _MU] * cd * fr
    qf = ft / max(speed, fgeo[k, _V0])
    f0 = -(fr * n0 + qf * vt0)
    f1 = -(fr * n1 + qf * vt1)
    f2 = -(fr * n2 + qf * vt2)
    out[0] = f0
    out[1] = f1
    out[2] = f2
    out[3] = ri1 * f2 - ri2 * f1
    out[4] = ri2 * f0 - ri0 * f2
    out[5] = ri0 * f1 - ri1 * f0
    out[6] = -(rj1 * f2 - rj2 * f1)
    out[7] = -(rj2 * f0 - rj0 * f2)
    out[8] = -(rj0 * f1 - rj1 * f0)
    return dd, fr, ft, speed, niv


@njit(cache=True, fastmath=False, nogil=True, inline="always")
def _slice_motion(k, igeo, pos, vel, om, geo, g):  # pragma: no cover - compiled
    """Relative motion at the contact point of slice ``k`` (numba): normal rate ``dd`` [m/s],
    tangential relative velocity ``vt`` [m/s], slip speed [m/s], lever arms of both bodies [m]
    and the normal [-] (from ``geo`` of :func:`slice_contact_geometry`)."""
    bi = igeo[k, 0]
    bj = igeo[k, 1]
    n0 = geo[g, 10]
    n1 = geo[g, 11]
    n2 = geo[g, 12]
    p0 = geo[g, 7]
    p1 = geo[g, 8]
    p2 = geo[g, 9]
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
    return dd, vt0, vt1, vt2, speed, ri0, ri1, ri2, rj0, rj1, rj2, n0, n1, n2
