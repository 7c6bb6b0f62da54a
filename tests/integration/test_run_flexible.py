"""run_case on a flexible track: the structure named by the track file is coupled to the vehicle.

The LRV (simple) stands on a perfect straight CRTS II slab track and rolls a few metres. On level
tangent track with no irregularities the vertical wheel loads are the static loads of
``check`` (hand statics, seed 003 Table 1), so their mean over the record must equal the static
loads within 1 %: the flexible track only adds its static deflection (initialised under the same
loads), which does not change the load distribution of a statically determinate vehicle. A pad
under a wheel carries a share of that wheel's load (the beam-on-elastic-foundation support force
Q*beta*d/2 of Hetenyi (1946) is 30-60 % of Q for these stiffnesses), so the largest pad force over
the passage must lie between 10 % and 100 % of the largest static wheel load. The pad and support
time series at a probe coordinate the vehicle passes must show the same bound, and the slab under
it must deflect downwards while loaded.
"""
import numpy as np
import pytest

from conftest import REPO_ROOT
from vtihomolog.errors import DefinitionError
from vtihomolog.runfolder import read_run_folder
from vtihomolog.simulate import run_case

TRACK = REPO_ROOT / "tests/data/tracks/tangent_crts.yaml"


def test_lrv_on_crts_slab_track(tmp_path):
    probe = 24.0        # the leading wheelset passes it (reference at 20 m + half the vehicle)
    res = run_case("lrv_magalhaes2016", TRACK,
                   50 / 3.6, "simple", tmp_path / "run", distance=3.0, settle_time=0.2,
                   start=20.0, track_probes=[probe])
    assert res.success, res.message
    meta = res.run.metadata
    flex = meta["flexible_track"]
    assert flex["structure"]
    q0 = meta["static_wheel_loads [N]"]
    sig = res.to_pandas()
    for wheel, q_static in q0.items():
        col = f"{wheel}.Q [N]"
        assert col in sig.columns, col
        assert abs(sig[col].mean() / q_static - 1) < 0.01, (wheel, sig[col].mean(), q_static)
    pads = res.run.tables["track_pads"]
    pad_peak = max(pads.filter(like="pad_max_z").abs().to_numpy().max(),
                   pads.filter(like="pad_min_z").abs().to_numpy().max())
    q_max = max(q0.values())
    assert 0.1 * q_max < pad_peak < q_max, (pad_peak, q_max)
    summary = meta["flexible_track_passage"]
    assert max(summary["left"]["pad_max_z [N]"], summary["right"]["pad_max_z [N]"]) <= pad_peak
    # the run folder holds the same tables
    back = read_run_folder(tmp_path / "run")
    assert set(back.tables) == {"track_pads", "track_pad_series", "track_probes"}
    series = back.tables["track_pad_series"]
    z = series.filter(like=".z [N]").to_numpy()
    assert np.isfinite(z).any() and 0.1 * q_max < np.nanmax(np.abs(z)) < q_max
    assert np.nanmax(np.abs(series.filter(like=".s [m]").to_numpy() - probe)) <= 0.65 / 2 + 1e-9
    probes = back.tables["track_probes"]
    w = probes.filter(like=".w [m]").to_numpy()
    assert np.nanmin(w) < 0.0, "the support under a loaded pad must deflect downwards"
    assert np.isfinite(sig.filter(like=".acc_z").to_numpy()).all()
    # rail motion under the wheels is in the signals: on a perfect straight track the rails
    # deflect downwards under the static loads (rail_z < 0), without gauge widening
    rail_z = sig.filter(like=".rail_z [m]")
    assert rail_z.shape[1] == len(q0) and (rail_z.to_numpy() < 0).all()
    assert np.abs(sig.filter(like=".gauge_widening [m]").to_numpy()).max() < 1e-4


def test_track_probes_need_a_flexible_track():
    with pytest.raises(DefinitionError, match="flexible track structure"):
        run_case("lrv_magalhaes2016", "tangent_500m", 50 / 3.6, "simple", None, distance=3.0,
                 track_probes=[30.0])


def test_window_settings_reach_the_track_and_are_recorded(tmp_path):
    """run_case(track_coupling=...) builds the window with those lengths (recorded in the
    metadata), and keeps the run's own coupling choices (end-of-step contact time)."""
    from vtihomolog.track.flexible.coupling import CouplingOptions
    res = run_case("lrv_magalhaes2016", TRACK, 50 / 3.6, "simple", None, distance=1.0,
                   settle_time=0.05, start=20.0,
                   track_coupling=CouplingOptions(rear_length=8.0, front_length=8.0))
    assert res.success, res.message
    window = res.run.metadata["flexible_track"]["window"]
    assert window["rear_length [m]"] == 8.0 and window["front_length [m]"] == 8.0
    from vtihomolog.track.flexible.window import BACKLOG_TOLERANCE
    assert window["backlog_tolerance [cells]"] == BACKLOG_TOLERANCE
    assert res.run.metadata["flexible_track"]["contact_time"] == "end_of_step"
    from vtihomolog.engine.model import MAX_STEP_HALVINGS
    settings = res.run.metadata["settings"]
    assert settings["max_step_halvings [-]"] == MAX_STEP_HALVINGS
    assert settings["end_margin"] == "1 m + 0.5 % of the travel"
    with pytest.raises(DefinitionError, match="flexible track structure"):
        run_case("lrv_magalhaes2016", "tangent_500m", 50 / 3.6, "simple", None, distance=1.0,
                 track_coupling=CouplingOptions())
