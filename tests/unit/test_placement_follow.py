"""Placement helpers: wheelsets on their own rails, frames and carbody following them.

Functions under test: :func:`vtihomolog.simulate.initial_state` (``lift``/``roll`` and the
rigid follow of :func:`vtihomolog.simulate._follow_supports`) and
:func:`vtihomolog.simulate._rail_touch` (each wheelset lifted and rolled until its wheels touch
their rails).

References
----------
* Rigid-body kinematics: a body that moves rigidly with its supports leaves the suspension
  between them undeformed (the attachment points keep their relative position), e.g.
  Shabana A.A. (2013) Dynamics of Multibody Systems, 4th ed., ch. 2 (rigid-body displacement
  field ``u(p) = d + (R - I)(p - q)``).
* Translation invariance of the contact geometry: raising both rail profiles by ``d`` raises
  the touching wheelset by exactly ``d``.
* Cross-level: a wheelset touching rails at heights ``zL``, ``zR`` rolls by
  ``(zL - zR) / (2 e)`` about its centre, ``2 e`` = nominal distance between the wheel-rail
  contact points, 1500 mm for 1435 mm gauge (EN 15302:2008+A1:2010 section 3, definition of the
  equivalent conicity: contact-point distance 2 e0 = 1500 mm); its centre rises by the mean
  ``(zL + zR) / 2``.
"""
from __future__ import annotations

import numpy as np
import pytest

from vtihomolog.contact.wheel_rail import ContactSettings, WheelRailContact
from vtihomolog.definitions import load_vehicle
from vtihomolog.engine import BodyState
from vtihomolog.errors import ModelBuildError
from vtihomolog.simulate import (RailPlacement, _rail_touch, engine_frame, initial_state,
                                 wheelset_groups)
from vtihomolog.track.irregularities import IrregularitySet
from vtihomolog.track.track_loader import load_track

S0 = 100.0
SPEED = 10.0


@pytest.fixture(scope="module")
def lrv():
    return load_vehicle("lrv_magalhaes2016", "simple")


@pytest.fixture(scope="module")
def tangent():
    return load_track("tangent_500m")


def _names(v):
    return {b.name: i for i, b in enumerate(v.bodies)}


def _attachment_offsets(v, pos, rot):
    """r_Pj - r_Pi of every two-point force element in the axes of body i [m], (E, 3): what the
    element deflects by; a rigid motion of both bodies together leaves it unchanged."""
    idx = _names(v)
    out = []
    for e in v.elements:
        if not hasattr(e, "point_i"):
            continue
        i, j = idx[e.body_i], idx[e.body_j]
        d = pos[j] + rot[j] @ np.asarray(e.point_j) - pos[i] - rot[i] @ np.asarray(e.point_i)
        out.append(rot[i].T @ d)
    return np.array(out)


def test_no_lift_no_roll_keeps_the_reference_state(lrv, tangent):
    """With zero lifts and rolls (explicit, or as an empty RailPlacement) the state is exactly the
    one without them: on level tangent track the reference configuration (tolerance 1e-12 m)."""
    fr = engine_frame(tangent, S0)
    base = initial_state(lrv, tangent, S0, SPEED, 0.0, 0.0, *fr)
    ws = list(wheelset_groups(lrv))
    zero = initial_state(lrv, tangent, S0, SPEED, 0.0, 0.0, *fr,
                         roll=RailPlacement({w: 0.0 for w in ws}, {w: 0.0 for w in ws}))
    for a, b in zip(base, zero):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(base[0], [b.position for b in lrv.bodies], atol=1e-12)


def _follow_case(lrv, tangent, lift, roll):
    fr = engine_frame(tangent, S0)
    pos0, rot0, _, _ = initial_state(lrv, tangent, S0, SPEED, 0.0, 0.0, *fr)
    pos, rot, vel, om = initial_state(lrv, tangent, S0, SPEED, 0.0, 0.0, *fr,
                                      roll=RailPlacement(roll, lift))
    d = _attachment_offsets(lrv, pos, rot) - _attachment_offsets(lrv, pos0, rot0)
    return pos0, pos, rot, d


def test_a_plane_rail_surface_moves_the_whole_vehicle_rigidly(lrv, tangent):
    """Wheelsets on a plane: lifts 1 mm + 0.4 mm/m x and rolls 2 mrad for all. The wheelset
    centres rise by their lift (1e-12 m), the axleboxes turn about the centre (closed form,
    1e-12 m), and no suspension element changes the relative position of its attachment points
    (the vehicle moves rigidly, Shabana ch. 2), measured in the axes of body i, below 1e-6 m
    (what remains are second-order terms, phi^2 ~ 4e-6 times the ~0.2 m element lengths).
    Without the follow the primary springs would deflect by ~1.5 mm."""
    idx = _names(lrv)
    w = [idx[f"wheelset_w{k}"] for k in (1, 2, 3, 4)]
    lift = {k: 1e-3 + 0.4e-3 * lrv.bodies[k].position[0] for k in w}
    roll = {k: 2e-3 for k in w}
    pos0, pos, rot, d = _follow_case(lrv, tangent, lift, roll)
    for k in w:
        np.testing.assert_allclose(pos[k] - pos0[k], [0.0, 0.0, lift[k]], atol=1e-12)
        for j in wheelset_groups(lrv)[k][1:]:       # axleboxes: rotated about the wheelset centre
            y = lrv.bodies[j].position[1]
            c, s = np.cos(roll[k]), np.sin(roll[k])
            np.testing.assert_allclose(pos[j] - pos[k], [0.0, y * c, y * s], atol=1e-12)
    assert np.max(np.abs(d)) < 1e-6
    # the bodies really moved (not a test of an unchanged state): the carbody centre rises by the
    # plane's height at its x (to 5e-6 m: the 2 mrad roll about the axle line 1.28 m below it
    # lowers it by 1.28 m x phi^2 / 2 = 2.6e-6 m) and moves aside by -phi x 1.28 m
    x_cb, z_cb = lrv.body("carbody").position[0], lrv.body("carbody").position[2]
    z_ax = lrv.body("wheelset_w1").position[2]
    assert pos[idx["carbody"], 2] - pos0[idx["carbody"], 2] == pytest.approx(
        1e-3 + 0.4e-3 * x_cb, abs=5e-6)
    assert pos[idx["carbody"], 1] - pos0[idx["carbody"], 1] == pytest.approx(
        -2e-3 * (z_cb - z_ax), abs=1e-6)
    np.testing.assert_allclose(np.linalg.det(rot), 1.0, atol=1e-12)


def test_frames_follow_their_own_wheelsets(lrv, tangent):
    """Lifts 3 / -1 / 0.5 / 2.5 mm (no common plane) and rolls +-1.5 mrad equal within a bogie:
    every primary element (frame - axlebox) keeps the relative position of its attachment points
    within 5e-6 m (second-order terms of the 2.1 mrad frame pitch over the 1.15 m levers:
    theta^2 / 2 x 1.15 m = 2.5e-6 m); without the follow they would deflect by up to 3 mm. The
    lifts ride along in the RailPlacement: the same state as with ``lift=`` given explicitly."""
    idx = _names(lrv)
    w = [idx[f"wheelset_w{k}"] for k in (1, 2, 3, 4)]
    lift = dict(zip(w, (3e-3, -1e-3, 0.5e-3, 2.5e-3)))
    roll = dict(zip(w, (1.5e-3, 1.5e-3, -1.5e-3, -1.5e-3)))
    pos0, pos, rot, d = _follow_case(lrv, tangent, lift, roll)
    elems = [e for e in lrv.elements if hasattr(e, "point_i")]
    primary = [n for n, e in enumerate(elems) if lrv.body(e.body_j).kind.value == "axlebox"]
    assert len(primary) >= 8
    assert np.max(np.abs(d[primary])) < 5e-6
    assert pos[idx["bogie_motor"], 2] - pos0[idx["bogie_motor"], 2] == pytest.approx(1e-3, abs=1e-6)
    fr = engine_frame(tangent, S0)
    again = initial_state(lrv, tangent, S0, SPEED, 0.0, 0.0, *fr, roll=dict(roll), lift=lift)
    np.testing.assert_array_equal(again[0], pos)


def test_twist_between_the_wheelsets_of_a_bogie_loads_the_primary_suspension_by_half(lrv, tangent):
    """Rolls +1 and -1 mrad on the two wheelsets of a bogie (a twist): the frame takes the mean
    roll (0), so each primary vertical spring at y = +-b deflects by +-b x 1 mrad (closed form:
    the axlebox point rises by y sin(phi) about the wheelset centre), tolerance 1e-9 m."""
    fr = engine_frame(tangent, S0)
    idx = _names(lrv)
    w1, w2 = idx["wheelset_w1"], idx["wheelset_w2"]
    roll = {w1: 1e-3, w2: -1e-3}
    pos0, rot0, _, _ = initial_state(lrv, tangent, S0, SPEED, 0.0, 0.0, *fr)
    pos, rot, _, _ = initial_state(lrv, tangent, S0, SPEED, 0.0, 0.0, *fr, roll=roll)
    d = _attachment_offsets(lrv, pos, rot) - _attachment_offsets(lrv, pos0, rot0)
    k = [n for n, e in enumerate(e for e in lrv.elements if hasattr(e, "point_i"))]
    elems = [e for e in lrv.elements if hasattr(e, "point_i")]
    checked = 0
    for n, e in zip(k, elems):
        if e.name.startswith("primary_outer_vertical_w1_") or e.name.startswith("primary_outer_vertical_w2_"):
            phi = roll[idx[e.body_j.replace("axlebox", "wheelset").rsplit("_", 1)[0]]]
            # point on the axlebox relative to the wheelset centre, rotated by phi about x
            y = lrv.body(e.body_j).position[1] + e.point_j[1]
            zr = lrv.body(e.body_j).position[2] + e.point_j[2] - lrv.body("wheelset_w1").position[2]
            assert d[n, 2] == pytest.approx(y * np.sin(phi) + zr * (np.cos(phi) - 1.0), abs=1e-9)
            checked += 1
    assert checked == 4


def _irregularities(zl, zr):
    s = np.arange(0.0, 500.0 + 1e-9, 0.05)
    data = np.zeros((s.size, 4))
    data[:, 0], data[:, 1] = zl(s), zr(s)
    return IrregularitySet(0.0, 0.05, data)


def _touch(v, track, irr, lateral=0.0):
    c = WheelRailContact.for_vehicle(v, track, irr, ContactSettings(), _names(v), origin_s=S0)
    lift, roll = _rail_touch(c, v, track, S0, SPEED, lateral, engine_frame(track, S0), BodyState)
    return lift, roll, c


def test_touch_is_translation_invariant(lrv, tangent):
    """Both rails raised by 2 mm everywhere: every wheelset touches exactly 2 mm higher than on the
    perfect track, with no roll (tolerance 1e-9 m, 1e-9 rad)."""
    h0, r0, _ = _touch(lrv, tangent, None)
    h, r, _ = _touch(lrv, tangent, _irregularities(lambda s: 2e-3 + 0 * s, lambda s: 2e-3 + 0 * s))
    for w in h0:
        assert h[w] - h0[w] == pytest.approx(2e-3, abs=1e-9)
        assert abs(r[w]) < 1e-9 and abs(r0[w]) < 1e-9


def test_touch_follows_the_rail_heights_under_each_wheelset(lrv, tangent):
    """Rail heights zL = 3 mm sin(2 pi s / 7 m), zR = 2 mm cos(2 pi s / 5 m) - 1 mm (up to 4 mm
    cross-level, different under each wheelset): each wheelset rises by (zL + zR) / 2 at its s
    relative to the perfect track (tolerance 5e-5 m: the rolled profiles move their contact
    points, ~1 % of the irregularity) and rolls by (zL - zR) / (1.5 m) (EN 15302 contact-point
    distance, tolerance 3 %). After the touch every wheel's gap or overlap is below 1e-9 m."""
    irr = _irregularities(lambda s: 3e-3 * np.sin(2 * np.pi * s / 7.0),
                          lambda s: 2e-3 * np.cos(2 * np.pi * s / 5.0) - 1e-3)
    h0, _, _ = _touch(lrv, tangent, None)
    h, r, c = _touch(lrv, tangent, irr)
    s_w = np.array([S0 + lrv.bodies[int(w)].position[0] for w in c.bodies])
    z = irr.at(s_w)
    spread = np.ptp(0.5 * (z[:, 0] + z[:, 1]))
    assert spread > 1e-3                       # the wheelsets really stand at different heights
    for k, w in enumerate(int(w) for w in c.bodies):
        assert h[w] - h0[w] == pytest.approx(0.5 * (z[k, 0] + z[k, 1]), abs=5e-5)
        assert r[w] == pytest.approx((z[k, 0] - z[k, 1]) / 1.5, rel=0.03)
    out = c.outputs()
    pen = np.where(out["found [-]"], out["penetration [m]"], -np.inf).max(axis=2)
    assert np.max(np.abs(pen)) < 1e-9


def test_touch_refuses_a_wheel_without_rail(lrv, tangent):
    """A wheelset offset 0.3 m sideways has a wheel beside its rail: a ModelBuildError naming it."""
    with pytest.raises(ModelBuildError, match="finds no rail"):
        _touch(lrv, tangent, None, lateral=0.3)
