"""The normal contact damping acts on the approach rate of wheel and rail, not on the wheel's spin.

Reference (closed form): the penetration of a body of revolution does not depend on its angle of
rotation about its axis, so in steady rolling at a fixed pose its rate is zero and the normal
force is the elastic (Hertz) force alone, N = N_H, whatever the spin. The contact frame takes
its normal in the track cross-section; the spin's material velocity ``Omega x r`` at the contact
point has a component along it as soon as the point lies off the axle's meridian plane. With
the contact point where it belongs that component is tiny (0.2 N of damping force in the case
below), but until session 4 the foot point on a gradient was found in plan and the contact
points lay h g from the wheel along the track: then the spin gave ~0.23 m/s at the gauge corner
of the seed-003 LRV in the R 150 m curve (a 23 kN damper force) and cancelled the leading outer
wheel's force in 8583 of ~38 000 steps of the 420 m section run (docs/validation.md §6;
tests/validation/test_contact_on_gradient.py checks the foot point). The damping now uses the
approach rate without the spin, which does not depend on where along the track the search puts
the point. Tolerances: round-off (1e-12 relative) for the invariance, which the former
definition fails here (its spin term must be non-zero: the check that the case tests something).
"""
from __future__ import annotations

import sys

import numpy as np
import pytest

from conftest import REPO_ROOT
from vtihomolog.contact.creepage import contact_frame, creepages, normal_approach_velocity
from vtihomolog.contact.wheel_rail import _C, Kernel

sys.path.insert(0, str(REPO_ROOT / "tests" / "unit"))
from test_wheel_rail import R0, XS, body_state, provider, rot, wheelsets  # noqa: E402

SPEED = 20.0        # [m/s]
YAW = 0.008         # [rad]


def test_normal_approach_velocity_closed_forms():
    rng = np.random.default_rng(3)
    r = rng.normal(size=(5, 3)) * 0.3
    e = rng.normal(size=(5, 3))
    e /= np.linalg.norm(e, axis=1)[:, None]
    n = rng.normal(size=(5, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    v = rng.normal(size=(5, 3))
    om_perp = np.cross(e, rng.normal(size=(5, 3)))            # no component along the axle
    zero = np.zeros((5, 3))
    # pure spin about the axle: no approach, whatever the point and the normal
    np.testing.assert_allclose(normal_approach_velocity(r, zero, 37.0 * e, e, n), 0.0, atol=1e-12)
    # translation: v . n; rail velocity subtracts
    np.testing.assert_allclose(normal_approach_velocity(r, v, zero, e, n), np.sum(v * n, axis=1),
                               rtol=1e-12)
    np.testing.assert_allclose(normal_approach_velocity(r, v, zero, e, n, rail_velocity=v), 0.0,
                               atol=1e-12)
    # rotation about other axes (yaw, roll rates) counts: (omega x r) . n
    np.testing.assert_allclose(normal_approach_velocity(r, zero, om_perp + 5.0 * e, e, n),
                               np.sum(np.cross(om_perp, r) * n, axis=1), rtol=1e-10)


def _gauge_corner(kernel, spin):
    """Wheelset yawed by 8 mrad, 5.6 mm to the left: gauge-corner contact on the left wheel
    (~48 kN at ~19 deg) and a light tread point; rolling at 20 m/s with ``spin`` x V / r0."""
    p = provider(kernel, ws=wheelsets(1))
    R = rot(0.0, YAW)[None]
    P = np.array([[XS[0], 0.0056, R0 + 3e-4]])
    om = (R[0] @ np.array([0.0, spin * SPEED / R0, 0.0]))[None]
    p.compute(0.0, body_state(P, R=R, V=np.array([[SPEED, 0.0, 0.0]]), Om=om))
    return p, P, R, om


@pytest.mark.parametrize("kernel", list(Kernel))
def test_steady_rolling_normal_force_is_the_hertz_force_whatever_the_spin(kernel):
    p, P, R, om = _gauge_corner(kernel, 1.0)
    pt = p._pt[0, 0]                                   # left wheel, slots tread / flange
    N, NH = pt[:, _C["N"]], pt[:, _C["N_hertz"]]
    angle = pt[:, _C["contact_angle"]]
    gauge = int(np.argmax(angle))
    assert N[gauge] > 20e3 and angle[gauge] > 0.25      # a loaded gauge-corner contact
    np.testing.assert_allclose(N[N > 0], NH[N > 0], rtol=1e-12)
    p0, *_ = _gauge_corner(kernel, 0.0)
    np.testing.assert_allclose(p0._pt[0, 0][:, _C["N"]], N, rtol=1e-12)
    # what the former normal slip velocity (whole angular velocity) would have added
    Pg = p._origin + P[0] @ p._Rg.T
    r = p._pvec[0, 0, gauge, 0] - Pg
    frame = p._Rg @ contact_frame(angle[gauge], 0.0, 1.0)
    cr = creepages(r, np.array([SPEED, 0.0, 0.0]) @ p._Rg.T, om[0] @ p._Rg.T, frame, SPEED)
    spurious = p.settings.normal_damping * abs(cr.slip_velocity[2])
    assert spurious > 1e-2 and spurious > 1e-12 * N[gauge] * 100
