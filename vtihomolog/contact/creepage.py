"""Creepages (longitudinal, lateral, spin) at the wheel-rail contact points.

Creepage is the relative (slip) velocity of the wheel material point at the contact with respect
to the rail material point there, resolved in the contact frame and divided by a reference speed:

``xi_x = w . t1 / V``, ``xi_y = w . t2 / V``, ``phi = (omega_w - omega_r) . n / V``, with
``w = v_c + omega_w x r - v_rail``.

The contact frame is given as a rotation matrix whose columns are, in the global (track) frame,
``t1`` (rolling direction), ``t2`` (lateral, in the tangent plane) and ``n`` (normal, pointing from
the rail into the wheel), right-handed (``t1 x t2 = n``). Sign: positive creepage means the wheel
surface moves faster than the rail in that direction; a creep force on the wheel opposes it.

References
----------
[1] Kalker J.J. (1990) Three-dimensional elastic bodies in rolling contact, Kluwer, §1.2
    (definition of creepage and spin as rigid slip divided by the rolling velocity).
[2] Shabana A.A., Zaazaa K.E., Sugiyama H. (2008) Railroad Vehicle Dynamics: A Computational
    Approach, CRC Press, ch. 5 (creepages as relative velocity of the contact
    points in the contact frame divided by the forward speed).
[3] Garg V.K., Dukkipati R.V. (1984) Dynamics of Railway Vehicle Systems, Academic Press, ch. 5
    (linearised creepages of a wheelset on conical wheels).
[4] Iwnicki S. (ed.) (2006) Handbook of Railway Vehicle Dynamics, CRC Press, ch. 4 and ch. 7.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtihomolog.errors import DefinitionError

__all__ = ["Creepages", "creepages", "creepages_linearised", "contact_frame"]


@dataclass(frozen=True)
class Creepages:
    """Creepages at each contact point.

    Attributes
    ----------
    longitudinal : ndarray
        xi_x [-].
    lateral : ndarray
        xi_y [-].
    spin : ndarray
        phi [1/m].
    slip_velocity : ndarray, shape (..., 3)
        Slip velocity w of the wheel over the rail in the contact frame (t1, t2, n) [m/s].
    """

    longitudinal: np.ndarray
    lateral: np.ndarray
    spin: np.ndarray
    slip_velocity: np.ndarray

    @property
    def slip_speed(self):
        """Magnitude of the tangential slip velocity [m/s]."""
        return np.hypot(self.slip_velocity[..., 0], self.slip_velocity[..., 1])


def contact_frame(contact_angle, yaw=0.0, side=1.0):
    """Contact frame for a contact angle on a wheel of the left or right side.

    Parameters
    ----------
    contact_angle : array_like
        Contact angle delta, positive when the normal leans towards the track centre (flange
        contact) [rad].
    yaw : array_like, optional
        Rotation of the rolling direction t1 about the vertical axis (e.g. rail direction in a
        curve, or the wheelset yaw if the frame is attached to the wheel) [rad].
    side : array_like, optional
        +1 for a left wheel (at +y), -1 for a right wheel [-].

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Columns ``t1, t2, n`` in the global frame (x forward, y left, z up).

    Notes
    -----
    For the left wheel the normal force on the wheel at flange contact points up and to the
    right, ``n = (0, -sin delta, cos delta)``; ``t2 = n x t1`` (this package's axes: x forward,
    y left, z up).
    """
    d = np.asarray(contact_angle, dtype=float)
    psi = np.asarray(yaw, dtype=float)
    s = np.asarray(side, dtype=float)
    d, psi, s = np.broadcast_arrays(d, psi, s)
    cp, sp = np.cos(psi), np.sin(psi)
    cd, sd = np.cos(d), s * np.sin(d)
    t1 = np.stack([cp, sp, np.zeros_like(cp)], axis=-1)
    lat = np.stack([-sp, cp, np.zeros_like(cp)], axis=-1)
    up = np.broadcast_to(np.array([0.0, 0.0, 1.0]), t1.shape)
    n = -sd[..., None] * lat + cd[..., None] * up
    t2 = cd[..., None] * lat + sd[..., None] * up
    return np.stack([t1, t2, n], axis=-1)


def _check_speed(reference_speed):
    v = np.asarray(reference_speed, dtype=float)
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise DefinitionError(
            f"creepage: the reference speed must be finite and > 0, got {v} [m/s] (creepages are "
            "undefined at standstill; regularise with a minimum speed)")
    return v


def creepages(contact_point, wheel_velocity, wheel_angular_velocity, frame, reference_speed,
              rail_velocity=0.0, rail_angular_velocity=0.0):
    """Creepages from the general rigid-body kinematics of wheel and rail (vector form).

    Parameters
    ----------
    contact_point : array_like, shape (..., 3)
        Contact point relative to the wheelset centre of mass, global axes [m].
    wheel_velocity : array_like, shape (..., 3)
        Velocity of the wheelset centre of mass, global axes [m/s].
    wheel_angular_velocity : array_like, shape (..., 3)
        Angular velocity of the wheelset (spin about the axle plus yaw and roll rates), global
        axes [rad/s].
    frame : array_like, shape (..., 3, 3)
        Contact frame, columns ``t1, t2, n`` in global axes (see :func:`contact_frame`) [-].
    reference_speed : array_like
        Reference (rolling) speed V > 0, usually the forward speed of the wheelset [m/s].
    rail_velocity : array_like, shape (..., 3), optional
        Velocity of the rail material point at the contact (flexible track) [m/s].
    rail_angular_velocity : array_like, shape (..., 3), optional
        Angular velocity of the rail at the contact [rad/s].

    Returns
    -------
    Creepages
        xi_x, xi_y [-], phi [1/m] and the slip velocity in the contact frame [m/s].

    Notes
    -----
    ``w = v + omega x r - v_rail``; ``xi = (w . t1, w . t2) / V``;
    ``phi = (omega - omega_rail) . n / V`` (§1.2 of [1]; ch. 5 of [2]).
    """
    r = np.asarray(contact_point, dtype=float)
    v = np.asarray(wheel_velocity, dtype=float)
    om = np.asarray(wheel_angular_velocity, dtype=float)
    fr = np.asarray(frame, dtype=float)
    speed = _check_speed(reference_speed)
    w_glob = v + np.cross(om, r) - np.asarray(rail_velocity, dtype=float)
    w_loc = np.einsum("...ji,...j->...i", fr, w_glob)
    om_rel = om - np.asarray(rail_angular_velocity, dtype=float)
    om_n = np.einsum("...j,...j->...", fr[..., :, 2], om_rel)
    return Creepages(longitudinal=w_loc[..., 0] / speed, lateral=w_loc[..., 1] / speed,
                     spin=om_n / speed, slip_velocity=w_loc)


def normal_approach_velocity(contact_point, wheel_velocity, wheel_angular_velocity, axle, normal,
                             rail_velocity=0.0):
    """Rate of approach of wheel and rail along the contact normal, without the wheel's spin.

    Parameters
    ----------
    contact_point : array_like, shape (..., 3)
        Contact point relative to the wheelset centre of mass, global axes [m].
    wheel_velocity : array_like, shape (..., 3)
        Velocity of the wheelset centre of mass, global axes [m/s].
    wheel_angular_velocity : array_like, shape (..., 3)
        Angular velocity of the wheelset, global axes [rad/s].
    axle : array_like, shape (..., 3)
        Unit vector of the wheelset axle (its axis of revolution), global axes [-].
    normal : array_like, shape (..., 3)
        Contact normal, global axes [-] (the ``n`` column of :func:`contact_frame`).
    rail_velocity : array_like, shape (..., 3), optional
        Velocity of the rail material point at the contact [m/s].

    Returns
    -------
    ndarray, shape (...)
        ``w_n = (v + (omega - (omega . e) e) x r - v_rail) . n`` [m/s]; negative while the
        wheel approaches the rail (the sign of the normal slip velocity of :func:`creepages`).

    Notes
    -----
    The penetration of a body of revolution does not depend on its angle of rotation about its
    own axis, so the spin ``(omega . e) e`` does not change it: its material velocity at the
    surface, ``omega_spin x r``, is tangent to the surface of revolution (the circles about the
    axis lie on it) and has no component along the exact surface normal. The contact frame of
    :func:`contact_frame` takes its normal in the track cross-section, while under yaw the
    contact point leads the axle by ``x`` (a few mm on the gauge corner), so the spin would give
    a spurious normal velocity ``~ Omega x cos(delta)`` along it (4.3 mm, 30 rad/s: 0.12 m/s, a
    12 kN normal damping force at 1e5 N s/m, which cancelled the Hertz force of the leading
    outer wheel of the seed-003 LRV in the R 150 m curve for single steps; docs/validation.md).
    The normal contact damping uses this rate (the creepages keep the whole angular velocity,
    Eq. (1.5) of [1]).
    """
    r = np.asarray(contact_point, dtype=float)
    om = np.asarray(wheel_angular_velocity, dtype=float)
    e = np.asarray(axle, dtype=float)
    om_ns = om - np.einsum("...j,...j->...", om, e)[..., None] * e
    w = np.asarray(wheel_velocity, dtype=float) + np.cross(om_ns, r) - np.asarray(rail_velocity, dtype=float)
    return np.einsum("...j,...j->...", w, np.asarray(normal, dtype=float))


def creepages_linearised(speed, lateral_velocity, yaw, yaw_rate, spin_velocity, rolling_radius,
                         lateral_position, contact_angle, side, vertical_velocity=0.0,
                         roll_rate=0.0):
    """Classic linearised creepages of a wheel on a wheelset (small yaw and roll).

    Parameters
    ----------
    speed : array_like
        Forward speed V of the wheelset, also the reference speed [m/s].
    lateral_velocity : array_like
        Lateral velocity dy/dt of the wheelset centre [m/s].
    yaw : array_like
        Yaw angle psi of the wheelset relative to the track [rad].
    yaw_rate : array_like
        d psi / dt [rad/s].
    spin_velocity : array_like
        Wheelset spin Omega about its axle, positive when rolling forward (about +y) [rad/s].
        Free rolling: ``Omega = V / r0`` with the nominal radius r0.
    rolling_radius : array_like
        Rolling radius r at the contact point [m].
    lateral_position : array_like
        Lateral distance l of the contact point from the wheelset centre, + left [m].
    contact_angle : array_like
        Contact angle delta (towards the track centre positive) [rad].
    side : array_like
        +1 left wheel, -1 right wheel [-].
    vertical_velocity : array_like, optional
        Vertical velocity of the wheelset centre dz/dt [m/s].
    roll_rate : array_like, optional
        Roll rate of the wheelset about x [rad/s].

    Returns
    -------
    Creepages
        Creepages in the contact frame of :func:`contact_frame` (``yaw = 0``: t1 along the track).

    Notes
    -----
    First-order expansion in psi of :func:`creepages` with the contact point at
    ``(0, l, -r)`` below the axle (cf. ch. 5 of [3] and ch. 7 of [4]):

    * ``xi_x = (V - Omega r - psi_dot l) / V``  (= ``1 - r/r0 - l psi_dot / V`` when
      ``Omega = V/r0``),
    * ``xi_y = [(y_dot - Omega r psi + r phi_dot) cos(delta_s) + (z_dot + l phi_dot) sin(delta_s)] / V``
      with ``delta_s = side * delta``,
    * ``phi = (-Omega sin(delta_s) + psi_dot cos(delta_s)) / V`` (= ``-sin(delta_s)/r0 +
      psi_dot cos(delta)/V`` in free rolling).
    """
    v = _check_speed(speed)
    yd = np.asarray(lateral_velocity, dtype=float)
    psi = np.asarray(yaw, dtype=float)
    psid = np.asarray(yaw_rate, dtype=float)
    om = np.asarray(spin_velocity, dtype=float)
    r = np.asarray(rolling_radius, dtype=float)
    ll = np.asarray(lateral_position, dtype=float)
    ds = np.asarray(side, dtype=float) * np.asarray(contact_angle, dtype=float)
    zd = np.asarray(vertical_velocity, dtype=float)
    phid = np.asarray(roll_rate, dtype=float)
    wx = v - om * r - psid * ll
    w_lat = yd - om * r * psi + r * phid
    w_up = zd + ll * phid
    cd, sd = np.cos(ds), np.sin(ds)
    wy = w_lat * cd + w_up * sd
    wn = -w_lat * sd + w_up * cd
    spin = (-om * sd + psid * cd) / v
    w = np.stack(np.broadcast_arrays(wx, wy, wn), axis=-1)
    return Creepages(longitudinal=wx / v, lateral=wy / v, spin=spin, slip_velocity=w)
