"""The vehicle stands on the rails at starts on irregular track where the rigid lowering failed.

``run_case`` used to raise "cannot place the vehicle on the rails" at many starts of
mountain_3km and default_demo (German low-level irregularities, seed of the track file): the
whole vehicle was lowered rigidly by one offset while the rail heights under the four wheelsets
differ by up to ~4 mm, far more than the Hertz approach of ~0.1 mm that carries a wheel load
(Hertz: 23 kN on S1002 / 60E1 gives ~0.1 mm). :func:`vtihomolog.simulate.place_on_rails` now
puts every wheelset on its own rails first.

References
----------
* Equilibrium: the vertical contact forces carry the weight m g, tolerance 1e-6 m g (the
  ``tol`` of :func:`place_on_rails`; its Brent root on the lowering has xtol 1e-11 m, i.e.
  ~1e-2 N on a contact stiffness of ~1e9 N/m per wheel).
* Static wheel loads Q0 from the vehicle's static equilibrium (:func:`vtihomolog.check.check_vehicle`,
  seed 003 Table 1 masses): every wheel must carry more than 0.3 Q0 at the start (a loaded wheel,
  not one floating above its rail).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq

from vtihomolog.contact.wheel_rail import ContactSettings, WheelRailContact
from vtihomolog.definitions import load_vehicle
from vtihomolog.engine import BodyState
from vtihomolog.errors import ModelBuildError
from vtihomolog.simulate import (engine_frame, initial_state, place_on_rails, reference_body,
                                 run_case, static_wheel_loads, wheelset_indices)
from vtihomolog.track.irregularities import zero_irregularities
from vtihomolog.track.track_loader import load_track, track_irregularities

V40, V50 = 40 / 3.6, 50 / 3.6

#: (track, output start [m], speed [m/s], settle time [s]) where the rigid lowering failed
FAILING = [("mountain_3km", 1300.0, V40, 0.5),
           ("mountain_3km", 150.0, V50, 0.05), ("mountain_3km", 200.0, V50, 0.05),
           ("mountain_3km", 500.0, V50, 0.05), ("mountain_3km", 1000.0, V50, 0.05),
           ("mountain_3km", 1505.0, V50, 0.0), ("mountain_3km", 1510.0, V50, 0.0),
           ("default_demo", 60.0, V50, 0.0)]


@pytest.fixture(scope="module")
def vehicles():
    out = {}
    for variant in ("simple", "detailed"):
        v = load_vehicle("lrv_magalhaes2016", variant)
        out[variant] = (v, static_wheel_loads(v))
    return out


@pytest.fixture(scope="module")
def tracks():
    out = {}
    for name in ("mountain_3km", "default_demo"):
        tr = dataclasses.replace(load_track(name), structure=None)
        out[name] = (tr, track_irregularities(tr))
    return out


def _setup(vehicle, track, irr, start, speed, settle):
    """The contact and frame of :func:`vtihomolog.simulate.execute` for this start."""
    x = np.array([b.position[0] for b in vehicle.bodies])
    s0 = start - speed * settle - x[reference_body(vehicle)]
    body_index = {b.name: i for i, b in enumerate(vehicle.bodies)}
    wrc = WheelRailContact.for_vehicle(vehicle, track, irr, ContactSettings(), body_index,
                                       origin_s=s0)
    return wrc, s0, engine_frame(track, s0)


def _loads(wrc, vehicle, state):
    wrc.reset()
    F, _ = wrc.compute(0.0, state)
    fz = float(np.sum(np.asarray(F)[np.asarray(wrc.bodies, int), 2]))
    return fz, np.asarray(wrc.outputs()["Q [N]"], float)


def _q0(vehicle, q0):
    """Q0 per contact wheelset and side, (W, 2) [N], in the contact's wheelset order."""
    order = {vehicle.bodies[i].name: k + 1 for k, i in enumerate(wheelset_indices(vehicle))}
    return np.array([[q0[f"w{order[w.wheelset]}{side}"] for side in "lr"] for w in vehicle.wheelsets])


def _rigid_lowering(wrc, vehicle, track, s0, speed, frame, roll=None):
    """Reference: the former placement's lowering, one rigid dz (Brent in [-2, 5] mm), no lifts.
    Returns dz [m] or None when [-2, 5] mm does not bracket the weight."""
    W = vehicle.total_mass * vehicle.gravity

    def r(dz):
        st = BodyState(0.0, *initial_state(vehicle, track, s0, speed, dz, 0.0, *frame, roll=roll))
        return _loads(wrc, vehicle, st)[0] / W - 1.0
    if not r(-2e-3) < 0.0 < r(5e-3):
        return None
    return brentq(r, -2e-3, 5e-3, xtol=1e-11, rtol=1e-12)


def _former_placement(wrc, vehicle, track, s0, speed, frame, tol=1e-6, iterations=30):
    """Reference: the former placement as a whole (rigid lowering, then secant roll steps on
    Q_left - Q_right with a new lowering after each), written out independently here."""
    W = vehicle.total_mass * vehicle.gravity
    roll = {int(w): 0.0 for w in wrc.bodies}

    def q_of(dz, rl):
        st = BodyState(0.0, *initial_state(vehicle, track, s0, speed, dz, 0.0, *frame, roll=rl))
        return _loads(wrc, vehicle, st)[1]
    dz = _rigid_lowering(wrc, vehicle, track, s0, speed, frame, roll)
    for _ in range(iterations):
        q = q_of(dz, roll)
        imb = q[:, 0] - q[:, 1]
        if np.all(np.abs(imb) <= tol * W):
            break
        q2 = q_of(dz, {w: r + 1e-5 for w, r in roll.items()})
        slope = ((q2[:, 0] - q2[:, 1]) - imb) / 1e-5
        for k, w in enumerate(roll):
            roll[w] -= float(np.clip(imb[k] / slope[k], -2e-3, 2e-3))
        dz = _rigid_lowering(wrc, vehicle, track, s0, speed, frame, roll)
    return dz, roll


@pytest.mark.parametrize("variant", ["simple", "detailed"])
@pytest.mark.parametrize("track_name, start, speed, settle", FAILING)
def test_vehicle_stands_on_irregular_rails(vehicles, tracks, variant, track_name, start, speed,
                                           settle):
    """At every formerly failing start: the contact forces carry the weight (1e-6 m g), every
    wheel carries more than 0.3 Q0, left and right wheels of a wheelset are balanced (1e-6 m g,
    the ``tol`` of place_on_rails)."""
    vehicle, q0 = vehicles[variant]
    track, irr = tracks[track_name]
    wrc, s0, frame = _setup(vehicle, track, irr, start, speed, settle)
    dz, placement = place_on_rails(wrc, vehicle, track, s0, speed, 0.0, frame, BodyState)
    state = BodyState(0.0, *initial_state(vehicle, track, s0, speed, dz, 0.0, *frame,
                                          roll=placement))
    fz, q = _loads(wrc, vehicle, state)
    W = vehicle.total_mass * vehicle.gravity
    assert fz / W - 1.0 == pytest.approx(0.0, abs=1e-6)
    assert np.all(q > 0.3 * _q0(vehicle, q0)), q
    assert np.max(np.abs(q[:, 0] - q[:, 1])) <= 1e-6 * W
    # the wheelsets really stand at different heights here (what the rigid lowering missed)
    assert np.ptp(list(placement.lift.values())) > 0.5e-3


@pytest.mark.parametrize("track_name, start, speed, settle", [FAILING[0], FAILING[1]])
def test_the_rigid_lowering_cannot_place_it_there(vehicles, tracks, track_name, start, speed,
                                                  settle):
    """Reproduces the reported failure with the former method (reference implementation above):
    no rigid lowering within 2 mm up / 5 mm down carries the weight at these starts."""
    vehicle, _ = vehicles["simple"]
    track, irr = tracks[track_name]
    wrc, s0, frame = _setup(vehicle, track, irr, start, speed, settle)
    assert _rigid_lowering(wrc, vehicle, track, s0, speed, frame) is None


def test_a_start_that_worked_before_had_floating_wheelsets(vehicles, tracks):
    """mountain_3km start 60 m (settle 0.05 s at 50 km/h) worked with the rigid lowering, but the
    leading wheelset then carried nearly the whole vehicle and others floated (Q < 0.3 Q0):
    the new placement differs there on purpose (every wheel loaded, see the test above)."""
    vehicle, q0 = vehicles["simple"]
    track, irr = tracks["mountain_3km"]
    wrc, s0, frame = _setup(vehicle, track, irr, 60.0, V50, 0.05)
    dz = _rigid_lowering(wrc, vehicle, track, s0, V50, frame)
    assert dz is not None
    st = BodyState(0.0, *initial_state(vehicle, track, s0, V50, dz, 0.0, *frame))
    _, q = _loads(wrc, vehicle, st)
    assert np.any(q < 0.3 * _q0(vehicle, q0))
    dz_new, placement = place_on_rails(wrc, vehicle, track, s0, V50, 0.0, frame, BodyState)
    st = BodyState(0.0, *initial_state(vehicle, track, s0, V50, dz_new, 0.0, *frame,
                                       roll=placement))
    assert np.all(_loads(wrc, vehicle, st)[1] > 0.3 * _q0(vehicle, q0))


@pytest.mark.parametrize("variant", ["simple", "detailed"])
@pytest.mark.parametrize("track_name, start, speed, settle",
                         [("default_demo", 60.0, V50, 0.0), ("mountain_3km", 1300.0, V40, 0.5)])
def test_placement_unchanged_without_irregularities(vehicles, tracks, variant, track_name, start,
                                                    speed, settle):
    """Without irregularities (on the same alignment: cant ramp of default_demo at 60 m, R 150 m
    curve on a gradient of mountain_3km at 1300 m) every wheelset touches at the same height and
    the placement equals the former one (rigid lowering and roll balance, reference
    implementation above): every body position within 1e-6 m, every rotation within 1e-9, the
    wheelset lifts below 1e-9 m."""
    vehicle, _ = vehicles[variant]
    track, _ = tracks[track_name]
    irr = zero_irregularities(track.length)
    wrc, s0, frame = _setup(vehicle, track, irr, start, speed, settle)
    dz_old, roll_old = _former_placement(wrc, vehicle, track, s0, speed, frame)
    old = initial_state(vehicle, track, s0, speed, dz_old, 0.0, *frame, roll=roll_old)
    dz, placement = place_on_rails(wrc, vehicle, track, s0, speed, 0.0, frame, BodyState)
    new = initial_state(vehicle, track, s0, speed, dz, 0.0, *frame, roll=placement)
    np.testing.assert_allclose(new[0], old[0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(new[1], old[1], rtol=0, atol=1e-9)
    assert dz == pytest.approx(dz_old, abs=1e-6)
    assert max(abs(h) for h in placement.lift.values()) < 1e-9


def test_run_case_starts_where_it_failed():
    """The reported call: run_case at start 1300 m on mountain_3km (rigid track, default settling
    0.5 s at 40 km/h) ran into ModelBuildError; it now runs, and after the settling every wheel
    carries more than 0.3 Q0 over the recorded 0.2 m."""
    tr = dataclasses.replace(load_track("mountain_3km"), structure=None)
    res = run_case("lrv_magalhaes2016", tr, V40, "simple", None, dt=1e-4, start=1300.0,
                   distance=0.2)
    assert res.success
    df = res.to_pandas()
    q = df[[c for c in df.columns if c.endswith(".Q [N]")]]
    q0 = static_wheel_loads(load_vehicle("lrv_magalhaes2016", "simple"))
    for c in q.columns:
        assert q[c].min() > 0.3 * q0[c.split(".")[0]], c


def test_placement_error_is_a_model_build_error(vehicles, tracks):
    """A wheelset 0.3 m beside the track has a wheel without rail: ModelBuildError, not a crash."""
    vehicle, _ = vehicles["simple"]
    track, irr = tracks["default_demo"]
    wrc, s0, frame = _setup(vehicle, track, irr, 60.0, V50, 0.0)
    with pytest.raises(ModelBuildError, match="cannot place the vehicle"):
        place_on_rails(wrc, vehicle, track, s0, V50, 0.3, frame, BodyState)
