"""``vtihomolog assess`` and ``vtihomolog compare`` end to end on synthetic run folders.

Synthetic runs (vtihomolog.report.synthetic, docs/run_folder.md format): 10 m/s at 200 Hz
(0.05 m per sample), track tangent 60 m - transition 20 m - left curve 90 m (R = 300 m,
cant 0.06 m) - transition 20 m - tangent 60 m, bogie masses 2500 / 2600 kg, static wheel
load 35 kN, the outer wheel w1r without contact on samples 2500-2539 (s = 125.00-126.95 m).
"""
from __future__ import annotations

import argparse
import json
import math

import pandas as pd
import pytest

from vtihomolog.assess.run_assessment import assess_run
from vtihomolog.commands import assess as assess_cmd
from vtihomolog.commands import compare as compare_cmd
from vtihomolog.report.csv import read_cv_csv
from vtihomolog.report.synthetic import SyntheticRun, SyntheticTrack, write_synthetic_run

TRACK = SyntheticTrack(tangent_in=60.0, transition_in=20.0, curve=90.0, transition_out=20.0,
                       tangent_out=60.0)
LOSS = (("w1r", 2500, 2540, 0.004),)


def _parser():
    p = argparse.ArgumentParser(prog="vtihomolog")
    sub = p.add_subparsers(dest="command", required=True)
    assess_cmd.add_parser(sub)
    compare_cmd.add_parser(sub)
    return p


def _call(argv):
    args = _parser().parse_args(argv)
    return args.func(args)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return write_synthetic_run(tmp_path_factory.mktemp("runs") / "simple_36",
                               SyntheticRun(track=TRACK, losses=LOSS))


def test_assess_cli_writes_cv_csv_and_report(run_dir, capsys):
    assert _call(["assess", str(run_dir)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("PASS")
    assert (run_dir / "cv.csv").is_file() and (run_dir / "report.html").is_file()
    df = read_cv_csv(run_dir / "cv.csv")
    assert {"y+s", "y*s", "z*s", "y*q", "z*q", "y*rms", "z*rms", "y*qst", "y+instability",
            "y_over_q_2m", "sum_y_2m", "q_max", "Wz lateral", "N_MV",
            "contact_loss_length"} <= set(df["quantity"])


def test_orchestration_uses_run_metadata(run_dir):
    """Limits that depend on the run's metadata, by hand: ÿ⁺s limit 12 - m_b/5 [m/s², t]
    with the bogie of each measurement point (2.5 t -> 11.5, 2.6 t -> 11.48); instability
    half of it; ΣY limit 10 + 2 Q0/3 [kN] with Q0 = 35 kN -> 33.333 kN; Nadal limit for
    70° and μ = 0.36 -> (tan 70° - 0.36)/(1 + 0.36 tan 70°) (Nadal 1908). Tolerance 1e-9."""
    a = assess_run(run_dir)
    lim = {z.signal: z.limit.value for z in a.zone_cvs if z.quantity.value == "y+s"}
    assert lim["bogie_front_frame.acc_y"] == pytest.approx(11.5, abs=1e-9)
    assert lim["bogie_rear_frame.acc_y"] == pytest.approx(11.48, abs=1e-9)
    inst = {i.signal: i.limit.value for i in a.instability}
    assert inst["bogie_rear_frame.acc_y"] == pytest.approx(5.74, abs=1e-9)
    sy = [v for v in a.forces.values if v.criterion == "sum_y_2m"]
    assert len(sy) == 2 and {v.wheel for v in sy} == {"W1", "W2"}
    for v in sy:
        assert v.limit.value == pytest.approx((10.0 + 2.0 * 35.0 / 3.0) * 1e3, rel=1e-9)
    tg = math.tan(math.radians(70.0))
    assert a.forces.nadal == pytest.approx((tg - 0.36) / (1 + 0.36 * tg), rel=1e-12)
    # contact loss recorded as an unconfirmed assumption of the force criteria
    keys = {x["key_path"] for x in a.assumptions if x["unconfirmed"]}
    assert {"force criteria during contact loss", "contact_loss.q_min [N]",
            "contact_loss.e [m]", "limit.bogie_lateral_safety"} <= keys


def test_contact_loss_of_the_synthetic_run(run_dir):
    """Hand values: 40 samples of 0.05 m -> 2.0 m from the edge s = 124.975 m; left curve,
    so w1r is the outer wheel; ideal speed sqrt(9.81·0.06·300/1.5) = 10.85 m/s = 39.06 km/h;
    the worst instant is the middle sample 2519 (roll peak). Tolerance 1e-9 m, 1e-12 rel."""
    a = assess_run(run_dir)
    w = a.contact_loss.worst
    assert (w.wheel, w.wheel_position.value, w.curve_direction.value) == (
        "w1r", "outer", "left curve")
    assert w.length == pytest.approx(2.0, abs=1e-9)
    assert w.s_start == pytest.approx(124.975, abs=1e-9)
    assert w.ideal_speed == pytest.approx(math.sqrt(9.81 * 0.06 * 300.0 / 1.5), rel=1e-12)
    assert w.i_worst == 2519
    assert "contact loss: longest 2.00 m, w1r" in a.message


def test_missing_static_loads_are_estimated_and_flagged(tmp_path):
    d = write_synthetic_run(tmp_path / "r", SyntheticRun(track=TRACK, losses=()))
    meta = json.loads((d / "metadata.json").read_text())
    del meta["static_wheel_loads [N]"]
    del meta["friction_coefficient"]
    (d / "metadata.json").write_text(json.dumps(meta))
    a = assess_run(d)
    flagged = {x["key_path"] for x in a.assumptions if x["unconfirmed"]}
    assert {"static_wheel_loads [N].w1l/r", "friction_coefficient"} <= flagged
    # the estimate is the mean tangent Q: the synthetic loads average Q0 = 35 kN there
    assert a.forces.metadata["q0_per_wheelset_n"]["W1"] == pytest.approx(35000.0, rel=5e-3)
    assert a.contact_loss.intervals == []


def test_exceeded_limit_fails_the_assessment(tmp_path):
    """Dynamic parts scaled by 2.5: the carbody lateral rms CV (about 2.5 x 0.24 m/s² against
    0.5 m/s²) exceeds its limit, so the assessment is not passed and says which."""
    d = write_synthetic_run(tmp_path / "r", SyntheticRun(track=TRACK, losses=(), amplitude=2.5))
    a = assess_run(d)
    over = [z for z in a.zone_cvs if z.percent > 100.0]
    assert over and any(z.quantity.value == "y*rms" for z in over)
    assert a.success is False
    assert "limits exceeded" in a.message and "y*rms" in a.message


def test_exceeded_message_names_each_criterion_once(tmp_path):
    """Dynamic parts scaled by 6: two-sided values (y*s, z*s, ...) exceed with their F1, F2 and
    CV rows; the message names each criterion, signal and zone once, with its largest
    percentage."""
    d = write_synthetic_run(tmp_path / "r", SyntheticRun(track=TRACK, losses=(), amplitude=6.0))
    a = assess_run(d)
    df = a.to_pandas()
    pct = df["percent"].astype(float)
    over = df[pct > 100.0]
    assert over.groupby(["quantity", "signal", "zone"]).size().max() > 1   # the case tested
    entries = a.message.split("limits exceeded: ")[1].split("; contact loss")[0].split("; ")
    keys = [e.rsplit(" ", 2)[0] for e in entries]
    assert len(keys) == len(set(keys))
    assert len(keys) == over.groupby(["quantity", "signal", "zone"]).ngroups
    for e in entries:
        q, sig, zone, value, _ = e.split(" ")
        rows = df[(df.quantity == q) & (df.signal == sig) & (df.zone == zone)]
        assert float(value) == pytest.approx(pct[rows.index].max(), abs=0.5)


def test_assess_exit_codes(tmp_path, capsys):
    inc = write_synthetic_run(tmp_path / "inc", SyntheticRun(track=TRACK, losses=LOSS,
                                                             complete=False))
    assert _call(["assess", str(inc)]) == 1
    assert "run incomplete" in capsys.readouterr().out
    assert _call(["assess", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err


def test_compare_cli_two_variants_two_speeds(tmp_path, run_dir, capsys):
    """simple at 36 and 45 km/h, detailed (dynamic parts scaled by 0.7) at 36 km/h: the table
    has 3 runs x 2 zones; differences only at 36 km/h and equal to the table entries'
    difference; the scaled dynamics make every detailed ride rms CV lower."""
    simple45 = write_synthetic_run(tmp_path / "simple_45",
                                   SyntheticRun(track=TRACK, losses=LOSS, speed=12.5))
    detailed36 = write_synthetic_run(tmp_path / "detailed_36",
                                     SyntheticRun(track=TRACK, losses=LOSS, variant="detailed",
                                                  amplitude=0.7))
    out = tmp_path / "cmp"
    assert _call(["compare", str(run_dir), str(simple45), str(detailed36), "--out", str(out)]) == 0
    table = pd.read_csv(out / "compare.csv")
    runs = ["simple 36 km/h", "simple 45 km/h", "detailed 36 km/h"]
    assert [c for c in table.columns[3:]] == [f"{r} | {z} [% of limit]" for r in runs
                                              for z in ("tangent", "curve")]
    d = pd.read_csv(out / "compare_differences.csv")
    assert set(d["speed"]) == {"36 km/h"}
    for r in d.itertuples():
        row = table[(table.quantity == r.quantity) & (table.signal == r.signal)]
        a = row[f"simple 36 km/h | {r.zone} [% of limit]"].iloc[0]
        b = row[f"detailed 36 km/h | {r.zone} [% of limit]"].iloc[0]
        assert r.difference_pp == pytest.approx(b - a, abs=1e-9)
    assert (d[d.quantity.isin(["y*rms", "z*rms"])]["difference_pp"] < 0).all()
    html = (out / "compare.html").read_text(encoding="utf-8")
    assert "detailed - simple" in html
