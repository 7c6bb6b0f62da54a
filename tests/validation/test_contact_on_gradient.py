"""The contact on a gradient is the level contact rotated with the track.

Reference (closed form, rigid-body invariance): a wheelset placed on a straight track of
constant gradient g exactly as on level track relative to the track frame (centre h = R0 + dz
above the rail-top plane along the track's normal, axle along the track's lateral axis) must see
the same contact: the same track coordinate (its centre lies in the cross-section of its foot
point) and the same forces and moments about its centre in track axes. Until session 4 the
projection on the alignment was in plan: on a gradient it put the foot point h g behind
(13.8 mm here at 3 %, 9 mm for the LRV on the 2.4 % of mountain_3km), so every contact point lay
that far from the wheel along the track: a pitch moment N h g on the wheelset and, with the spin,
a spurious normal velocity ~ Omega h g of the contact damping (docs/validation.md). Tolerance:
1e-9 m on the coordinate, 1e-7 relative on forces and moments (round-off of the rotations).
"""
from __future__ import annotations

import sys

import numpy as np
import pytest

from conftest import REPO_ROOT
from vtihomolog.contact.wheel_rail import Kernel
from vtihomolog.definitions.track import VerticalProfile

sys.path.insert(0, str(REPO_ROOT / "tests" / "unit"))
from test_wheel_rail import R0, XS, body_state, provider, tangent_track, wheelsets  # noqa: E402

GRADIENT = 0.03
LATERAL = 0.002          # [m], tread contact on both wheels
DZ = -1.5e-4             # [m], below the touching height: loaded


def _track_axes_loads(p, P_e, R_e, V_e, Om_e, s0):
    """Force and moment on the wheelset in the track axes at s0, from a contact evaluation."""
    f, t = p.compute(0.0, body_state(P_e, R=R_e, V=V_e, Om=Om_e))
    v = p.table(np.array([s0]))
    Rt = p.table.rotation(v)[0]
    to_track = Rt.T @ p._Rg
    return to_track @ f[0], to_track @ t[0]


@pytest.mark.parametrize("kernel", list(Kernel))
def test_wheelset_on_a_gradient_sees_the_level_contact(kernel):
    s0 = 20.0 + XS[0]
    loads = []
    for vertical in (VerticalProfile(), VerticalProfile(0.0, GRADIENT)):
        p = provider(kernel, track=tangent_track(vertical=vertical), ws=wheelsets(1))
        v = p.table(np.array([s0]))
        Rt = p.table.rotation(v)[0]
        c = v[0, :3]
        rel = np.array([0.0, LATERAL, R0 + DZ])               # in track axes
        P_g = c + Rt @ rel
        P_e = (p._Rg.T @ (P_g - p._origin))[None]
        R_e = (p._Rg.T @ Rt)[None]
        # rolling forward at 20 m/s along the track with the matching spin
        V_e = (p._Rg.T @ (Rt @ np.array([20.0, 0.0, 0.0])))[None]
        Om_e = (p._Rg.T @ (Rt @ np.array([0.0, 20.0 / R0, 0.0])))[None]
        for _ in range(3):                                    # converge the foot point
            F, T = _track_axes_loads(p, P_e, R_e, V_e, Om_e, s0)
        assert p._s[0] == pytest.approx(s0, abs=1e-9)
        loads.append((F, T))
    (F0, T0), (F1, T1) = loads
    assert F0[2] > 40e3                                        # loaded
    np.testing.assert_allclose(F1, F0, rtol=1e-7, atol=1e-6 * abs(F0[2]))
    np.testing.assert_allclose(T1, T0, rtol=1e-7, atol=1e-6 * abs(F0[2]) * R0)
