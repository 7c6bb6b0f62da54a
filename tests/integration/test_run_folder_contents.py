"""The run folder of a vehicle run has the columns, units and metadata of docs/run_folder.md.

One short run of the seed-003 light rail vehicle (variant simple) on the demo track (German
low-level irregularities), 0.3 s at 50 km/h after 0.2 s of settling.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from vtihomolog.runfolder import is_complete_run_folder, read_run_folder
from vtihomolog.simulate import run_case

WHEEL_QUANTITIES = ["Q [N]", "Y [N]", "N_tread [N]", "N_flange [N]", "contact [-]",
                    "y_rail_tread [m]", "y_rail_flange [m]", "angle_tread [rad]",
                    "angle_flange [rad]", "xi_x [-]", "xi_y [-]", "spin [1/m]"]
WHEELSET_QUANTITIES = ["y [m]", "yaw [rad]", "z [m]", "roll [rad]"]


@pytest.fixture(scope="module")
def lrv_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "lrv"
    res = run_case("lrv_magalhaes2016", "default_demo", 50 / 3.6, "simple", out, duration=0.3,
                   settle_time=0.2, start=30.0)
    return res, out


def test_status_and_signals(lrv_run):
    res, out = lrv_run
    assert res.success and is_complete_run_folder(out)
    rf = read_run_folder(out)
    df = rf.signals
    assert df.index.name == "time [s]"
    dt = np.diff(df.index.to_numpy())
    assert np.allclose(dt, 1 / 200.0)                       # 200 Hz (EN 14363)
    for c in ("s [m]", "speed [m/s]", "curvature [1/m]", "cant [m]", "segment [-]"):
        assert c in df.columns
    for w in range(1, 5):
        for side in "lr":
            for q in WHEEL_QUANTITIES:
                assert f"w{w}{side}.{q}" in df.columns
        for q in WHEELSET_QUANTITIES:
            assert f"ws{w}.{q}" in df.columns
    for mp in ("bogie_frame_above_w1", "bogie_frame_above_w4", "carbody_above_motor_bogie",
               "carbody_above_trailer_bogie"):
        for a in "xyz":
            assert f"{mp}.acc_{a} [m/s^2]" in df.columns
    assert np.isfinite(df.to_numpy()).all()
    # s advances with the speed; it starts where asked
    assert df["s [m]"].iloc[0] == pytest.approx(30.0, abs=0.02)
    assert np.allclose(np.diff(df["s [m]"]), 50 / 3.6 / 200.0, rtol=0.01)
    assert np.allclose(df["speed [m/s]"], 50 / 3.6, rtol=1e-3)
    # specific force minus g: on level track the vertical values swing about 0 (carbody bounce
    # on the irregularities), not about -g or +g; the lateral one is small
    for p in ("carbody_above_motor_bogie", "bogie_frame_above_w1"):
        assert abs(df[f"{p}.acc_z [m/s^2]"].mean()) < 1.0
        assert abs(df[f"{p}.acc_y [m/s^2]"].mean()) < 0.5
    # wheel loads sum to the weight on average (the first 30 m of the demo track are level)
    q = df.filter(like=".Q [N]").sum(axis=1)
    assert q.mean() == pytest.approx(18600 * 9.81, rel=0.02)


def test_metadata_keys(lrv_run):
    res, out = lrv_run
    meta = json.loads((out / "metadata.json").read_text())
    for k in ("vehicle", "track", "speed [m/s]", "irregularities", "bogie_masses [kg]",
              "static_wheel_loads [N]", "wheel_profile", "friction_coefficient",
              "measurement_points", "settings", "assumptions", "versions", "seed",
              "wheelset_positions [m]"):
        assert k in meta, k
    assert len(meta["vehicle"]["file sha256"]) == 64 and len(meta["track"]["file sha256"]) == 64
    assert meta["vehicle"]["variant"] == "simple"
    assert meta["speed [m/s]"] == pytest.approx(50 / 3.6)
    assert meta["seed"] == 1 and meta["irregularities"]["spectrum"] == "german_low"
    # bogie mass = frame 1700 + 2 wheelsets + 4 axleboxes of 50 kg (Table 1 of seed 003)
    assert meta["bogie_masses [kg]"]["bogie_motor"] == pytest.approx(1700 + 2 * 1075 + 4 * 50)
    assert meta["bogie_masses [kg]"]["bogie_trailer"] == pytest.approx(1700 + 2 * 625 + 4 * 50)
    assert set(meta["static_wheel_loads [N]"]) == {f"w{i}{s}" for i in range(1, 5) for s in "lr"}
    assert sum(meta["static_wheel_loads [N]"].values()) == pytest.approx(18600 * 9.81, rel=1e-3)
    assert 1.1 < meta["wheel_profile"]["flange_angle [rad]"] < 1.3     # S1002: about 70 deg
    assert 0.1 < meta["friction_coefficient"] < 0.6
    roles = {m["role"] for m in meta["measurement_points"].values()}
    assert roles == {"bogie_frame_above_outer_wheelset", "carbody_above_bogie"}
    assert "exudyn" in meta["versions"]
    assert meta["settings"]["dt [s]"] == 1e-4 and meta["settings"]["output_rate [Hz]"] == 200.0
    for a in meta["assumptions"]:
        assert {"key_path", "value", "reason", "unconfirmed"} <= set(a)
    paths = [a["key_path"] for a in meta["assumptions"]]
    assert any(p.startswith("vehicle.") for p in paths)
    assert any(p.startswith("track.") for p in paths)
    assert any(p.startswith("contact.") for p in paths)
    assert any(p.startswith("run.") for p in paths)
    assert meta["wheelset_positions [m]"]["1"] == pytest.approx(11.85 - 5.95)
    # time of the integration: the process's CPU time cannot exceed its wall time by more than
    # the other threads' share (none here: the engine and its callbacks run in this thread)
    assert meta["wall_time [s]"] > 0 and meta["cpu_time [s]"] > 0
    assert meta["cpu_time [s]"] <= 1.5 * meta["wall_time [s]"]
    assert res.solver["cpu_time"] == meta["cpu_time [s]"]
