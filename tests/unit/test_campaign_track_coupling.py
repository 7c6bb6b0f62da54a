"""Campaign option ``run.options.track_window``: the flexible-track window lengths of a campaign.

Checked: the mapping (metres, or texts with a length unit) becomes the ``track_coupling``
:class:`~vtihomolog.track.flexible.coupling.CouplingOptions` that ``run_case`` receives, with the
fields not given at their defaults; unknown fields, values that are not lengths and impossible
windows (a rear or front length not longer than the absorbing zone, which
``MovingWindowTrack`` cannot build; a negative absorbing zone; the option on rigid track) are
refused before the first run with the campaign file, the key path and the closest valid field;
the run id changes with the window and not with the order of its keys; the window asked for is
recorded in the run metadata (``settings.track_window [m]``).
"""
from __future__ import annotations

import dataclasses

import pytest

from conftest import REPO_ROOT
from vtihomolog.campaign import run_campaign
from vtihomolog.definitions.campaign import load_campaign
from vtihomolog.errors import DefinitionError
from vtihomolog.simulate import (build_metadata, campaign_run_options, prepare_case,
                                 run_campaign_case, track_window_options)
from vtihomolog.track.flexible.coupling import CouplingOptions

FLEXIBLE = REPO_ROOT / "tests/data/tracks/tangent_crts.yaml"     # CRTS II slab, 120 m

BASE = """
name: window
standard: "EN 14363:2005"
output: runs
vehicles:
  - {vehicle: lrv_magalhaes2016, variants: [simple]}
tracks:
  - {track: TRACK}
speeds: [50]
run:
  distance: 2
  options: {track_window: WINDOW}
"""


def _campaign(tmp_path, window: str, track=FLEXIBLE, name="c.yaml"):
    f = tmp_path / name
    f.write_text(BASE.replace("TRACK", str(track)).replace("WINDOW", window))
    return load_campaign(f), f


def _never(case, out_dir):  # pragma: no cover - must not be reached
    raise AssertionError("a run started")


_never.check_case = run_campaign_case.check_case


def test_window_becomes_the_coupling_options_of_the_run(tmp_path):
    camp, _ = _campaign(tmp_path, "{rear_length: 20, front_length: 15, absorbing_length: 5}")
    opts = campaign_run_options(camp.cases[0])
    assert set(opts) == {"track_coupling"}
    assert opts["track_coupling"] == dataclasses.replace(
        CouplingOptions(), rear_length=20.0, front_length=15.0, absorbing_length=5.0)
    assert camp.cases[0].settings.options_dict()["track_window"] == {
        "rear_length": 20, "front_length": 15, "absorbing_length": 5}


def test_fields_not_given_keep_the_defaults_and_units_are_read(tmp_path):
    camp, _ = _campaign(tmp_path, '{front_length: "1500 cm"}')
    c = campaign_run_options(camp.cases[0])["track_coupling"]
    d = CouplingOptions()
    assert c.front_length == pytest.approx(15.0, rel=1e-12)
    assert (c.rear_length, c.absorbing_length, c.absorbing_alpha) == (d.rear_length,
                                                                      d.absorbing_length,
                                                                      d.absorbing_alpha)


def test_misspelt_field_names_file_key_path_and_closest_before_running(tmp_path):
    camp, f = _campaign(tmp_path, "{rear_lenght: 20}")
    with pytest.raises(DefinitionError) as err:
        run_campaign(camp, _never, workers=0, stream=None)
    e = err.value
    assert e.key_path == "run.options.track_window.rear_lenght"
    assert e.suggestion == "rear_length"
    assert str(f) in str(e)
    assert not (tmp_path / "runs" / "campaign_status.json").exists()


@pytest.mark.parametrize("window, key, match", [
    ("{rear_length: 3}", "rear_length", "longer than the absorbing zone"),    # default zone 4 m
    ("{absorbing_length: 13}", "absorbing_length", "longer than the absorbing zone"),
    ("{front_length: 6, absorbing_length: 6}", "front_length", "longer than the absorbing zone"),
    ("{absorbing_length: -1}", "absorbing_length", ">= 0"),
    ('{rear_length: "long"}', "rear_length", "not a length"),
    ('{rear_length: "12 s"}', "rear_length", "not a length"),
    ("{rear_length: true}", "rear_length", "a length is needed"),
    ("{absorbing_alpha: 100}", "absorbing_alpha", "unknown track window field"),
])
def test_impossible_windows_are_refused_before_running(tmp_path, window, key, match):
    camp, f = _campaign(tmp_path, window)
    with pytest.raises(DefinitionError, match=match) as err:
        run_campaign(camp, _never, workers=0, stream=None)
    assert err.value.key_path == f"run.options.track_window.{key}"
    assert str(f) in str(err.value)


def test_a_window_needs_a_mapping():
    for bad in (12.0, "12", (), {}):
        with pytest.raises(ValueError):
            track_window_options(bad)


def test_a_window_on_rigid_track_is_refused_before_running(tmp_path):
    camp, f = _campaign(tmp_path, "{rear_length: 20}", track="tangent_500m")
    with pytest.raises(DefinitionError, match="flexible track structure") as err:
        run_campaign(camp, _never, workers=0, stream=None)
    assert err.value.key_path == "run.options.track_window"
    assert str(f) in str(err.value)


def test_the_run_id_follows_the_window(tmp_path):
    a, _ = _campaign(tmp_path, "{rear_length: 20, front_length: 15}", name="a.yaml")
    b, _ = _campaign(tmp_path, "{front_length: 15, rear_length: 20}", name="b.yaml")
    c, _ = _campaign(tmp_path, "{rear_length: 21, front_length: 15}", name="c.yaml")
    assert a.cases[0].id == b.cases[0].id
    assert a.cases[0].id != c.cases[0].id
    assert a.cases[0].inputs()["settings"]["options"]["track_window"] == {"front_length": 15,
                                                                          "rear_length": 20}


def test_the_window_reaches_run_case(tmp_path, monkeypatch):
    import vtihomolog.simulate as sim
    seen = {}

    class _Result:
        stop = None

    def fake_run_case(*args, **kwargs):
        seen.update(kwargs)
        return _Result()

    monkeypatch.setattr(sim, "run_case", fake_run_case)
    camp, _ = _campaign(tmp_path, "{rear_length: 20, front_length: 15, absorbing_length: 5}")
    sim.run_campaign_case(camp.cases[0], tmp_path / "r")
    assert seen["track_coupling"] == dataclasses.replace(
        CouplingOptions(), rear_length=20.0, front_length=15.0, absorbing_length=5.0)
    assert "track_window" not in seen


def test_the_window_asked_for_is_in_the_metadata():
    window = dataclasses.replace(CouplingOptions(), rear_length=20.0, front_length=15.0)
    case = prepare_case("lrv_magalhaes2016", FLEXIBLE, 50 / 3.6, "simple", distance=2.0,
                        start=20.0, track_coupling=window)
    meta = build_metadata(case, {}, None, None, {}, [])
    assert meta["settings"]["track_window [m]"] == {"rear_length": 20.0, "front_length": 15.0,
                                                    "absorbing_length": CouplingOptions().absorbing_length}
    plain = prepare_case("lrv_magalhaes2016", FLEXIBLE, 50 / 3.6, "simple", distance=2.0,
                         start=20.0)
    assert build_metadata(plain, {}, None, None, {}, [])["settings"]["track_window [m]"] is None
