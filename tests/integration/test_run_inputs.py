"""Inputs that run_case refuses before simulating (clear DefinitionError)."""
from __future__ import annotations

from pathlib import Path

import pytest

from vtihomolog.errors import DefinitionError
from vtihomolog.simulate import MAX_HEADING_CHANGE, prepare_case

DATA = Path(__file__).resolve().parents[1] / "data"
WS = DATA / "vehicles" / "single_wheelset_s1002.yaml"


def test_heading_beyond_80_degrees_is_refused():
    """R 50 m over 100 m turns by 115 deg; the Rxyz wheelset nodes allow +-80 deg."""
    with pytest.raises(DefinitionError, match="heading"):
        prepare_case(WS, DATA / "tracks" / "tight_turn.yaml", 5.0)
    # the first 30 m + a few metres of the curve are fine
    case = prepare_case(WS, DATA / "tracks" / "tight_turn.yaml", 5.0, distance=40.0)
    assert case.distance == 40.0
    assert MAX_HEADING_CHANGE == pytest.approx(1.3962634, rel=1e-6)


@pytest.mark.parametrize("kwargs, match", [
    (dict(speed=0.0), "speed"),
    (dict(speed=-3.0), "speed"),
    (dict(speed=10.0, distance=600.0), "track end"),
    (dict(speed=10.0, distance=10.0, duration=1.0), "not both"),
    (dict(speed=10.0, start=0.5), "before the track start"),
    (dict(speed=10.0, output_rate=100.0), "200 Hz"),
    # 5 ms / 0.3 ms = 16.7 steps: samples not evenly spaced (the campaign of session 9 found
    # it only when the assessment refused the runs' time axes)
    (dict(speed=10.0, dt=3e-4), "not a whole number"),
    (dict(speed=10.0, dt=1e-4, output_rate=300.0), "not a whole number"),
    (dict(speed=10.0, dt=0.01), "shorter than the time step"),
])
def test_bad_run_inputs(kwargs, match):
    speed = kwargs.pop("speed")
    with pytest.raises(DefinitionError, match=match):
        prepare_case(WS, "tangent_500m", speed, **kwargs)


def test_default_distance_runs_to_the_track_end():
    case = prepare_case(WS, "tangent_500m", 10.0, settle_time=0.5)
    # rear wheelset 1 m after the start at t = 0, 5 m of settling; the leading wheelset stops
    # 1 m + 0.5 % of its travel (from s = 1 m: 499 m) before the end, against the few 0.01 % a
    # vehicle rolling on its actual radii covers beyond speed x time
    from vtihomolog.simulate import END_MARGIN, END_TRAVEL_FRACTION
    assert case.start == pytest.approx(6.0)
    assert case.start + case.distance == pytest.approx(500.0 - END_MARGIN - END_TRAVEL_FRACTION * 499.0)
    assert case.start + case.distance == pytest.approx(496.505)
