"""Unit tests of vtihomolog.campaign run in the calling process (``workers=0``).

Worker processes, kills and Dask are in tests/integration/test_campaign_parallel.py.
"""
from __future__ import annotations

import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from vtihomolog.campaign import (STATUS_FILENAME, ProgressKind, RunStatus, execute_case,
                                 read_campaign_status, run_campaign)
from vtihomolog.definitions.campaign import load_campaign
from vtihomolog.errors import DefinitionError, SimulationStopped, StopInfo, StopReason
from vtihomolog.runfolder import (RunFolder, is_complete_run_folder, read_run_folder,
                                  signals_frame, write_run_folder)

CALLS: list[str] = []


def fake_run(case, out_dir: Path) -> None:
    """Writes a run folder whose signal depends on speed and seed; misbehaves by seed."""
    CALLS.append(case.id)
    seed = case.seed
    if seed == 2:
        raise DefinitionError("mass must be > 0 kg", "fake.yaml", "bodies[0].mass")
    if seed == 3:
        raise SimulationStopped(StopInfo(StopReason.DERAILED, 1.25, 17.5, "flange climb"))
    if seed == 4:
        raise ZeroDivisionError("a bug")
    if seed == 5:
        write_run_folder(out_dir, RunFolder(signals_frame([0.0], {"x [m]": [0.0]}), {},
                                            complete=False, message="diverged at t = 0.5 s"))
        return
    if seed == 6:
        return  # writes nothing
    t = np.linspace(0.0, 1.0, 11)
    v = case.speed if case.speed is not None else 7.0
    write_run_folder(out_dir, RunFolder(signals_frame(t, {"s [m]": v * t + seed}),
                                        {"id": case.id}))


def make_campaign(tmp_path: Path, seeds, speeds=(40,), **extra):
    doc = {"name": "unit", "standard": "EN 14363:2005",
           "vehicles": [{"vehicle": "lrv_magalhaes2016", "variants": ["simple"]}],
           "tracks": ["curve_r300"], "speeds": list(speeds), "seeds": list(seeds),
           "output": "out", **extra}
    p = tmp_path / "c.yaml"
    p.write_text(yaml.safe_dump(doc))
    return load_campaign(p)


@pytest.fixture(autouse=True)
def _clear_calls():
    CALLS.clear()


def test_failures_are_recorded_and_the_others_go_on(tmp_path):
    c = make_campaign(tmp_path, seeds=[1, 2, 3, 4, 5, 6, 7])
    res = run_campaign(c, fake_run, workers=0, stream=None)
    status = {r.case.seed: r for r in res.records}
    assert status[1].status is RunStatus.DONE and status[7].status is RunStatus.DONE
    assert is_complete_run_folder(status[7].folder)
    # bad input: type and message with file and key path
    assert status[2].status is RunStatus.FAILED
    assert status[2].reason.type == "DefinitionError"
    assert "fake.yaml: bodies[0].mass" in status[2].reason.message
    # simulation stopped: the stop information
    assert status[3].status is RunStatus.STOPPED
    assert status[3].reason.stop == {"reason": "derailed", "time": 1.25, "position": 17.5,
                                     "detail": "flange climb"}
    assert status[4].status is RunStatus.FAILED and status[4].reason.type == "ZeroDivisionError"
    assert "ZeroDivisionError" in status[4].reason.traceback
    assert status[5].status is RunStatus.STOPPED
    assert "diverged at t = 0.5 s" in status[5].reason.message
    assert status[6].status is RunStatus.FAILED and status[6].reason.type == "IncompleteRunFolder"
    assert not res.success
    assert res.counts() == {"done": 2, "stopped": 2, "failed": 3, "pending": 0, "reused": 0}
    assert "2 done" in res.message and "3 failed" in res.message

    saved = json.loads((Path(c.output) / STATUS_FILENAME).read_text())
    assert saved["counts"]["failed"] == 3
    entry = saved["runs"][status[3].case.id]
    assert entry["status"] == "stopped" and entry["reason"]["stop"]["reason"] == "derailed"
    assert entry["inputs"] == status[3].case.inputs()
    assert Path(c.output, entry["folder"]) == Path(status[3].folder)


def test_table_has_one_row_per_run(tmp_path):
    c = make_campaign(tmp_path, seeds=[1, 2], speeds=[40, "cruise"],
                      cruise={"max_speed": 60})
    res = run_campaign(c, fake_run, workers=0, stream=None)
    df = res.to_pandas()
    assert list(df.columns) == ["id", "vehicle", "variant", "track", "structure", "speed_mode",
                                "speed [km/h]", "seed", "status", "reason", "wall_time [s]",
                                "reused", "folder"]
    assert len(df) == 4
    assert list(df["id"]) == [k.id for k in c.cases]
    assert df["speed [km/h]"].iloc[0] == pytest.approx(40.0)
    assert math.isnan(df["speed [km/h]"].iloc[2]) and df["speed_mode"].iloc[2] == "cruise"
    assert list(df["status"]) == ["done", "failed", "done", "failed"]
    assert df["reason"].iloc[1].startswith("DefinitionError: ")
    assert (df["wall_time [s]"] >= 0).all()
    assert str(df["seed"].dtype) == "Int64"


def test_resume_skips_complete_runs_and_retries_failed(tmp_path):
    c = make_campaign(tmp_path, seeds=[1, 2, 3, 7])
    first = run_campaign(c, fake_run, workers=0, stream=None)
    assert len(CALLS) == 4
    CALLS.clear()
    again = run_campaign(c, fake_run, workers=0, stream=None)
    done_ids = {r.case.id for r in first.records if r.status is RunStatus.DONE}
    assert set(CALLS) == {k.id for k in c.cases} - done_ids  # only the failed ones
    reused = {r.case.id: r for r in again.records if r.reused}
    assert set(reused) == done_ids
    # the wall time of a reused run comes from the previous status file
    for r in first.records:
        if r.case.id in reused:
            assert reused[r.case.id].wall_time == pytest.approx(r.wall_time)
    CALLS.clear()
    kept = run_campaign(c, fake_run, workers=0, stream=None, retry_failed=False)
    assert CALLS == []
    assert [r.status for r in kept.records] == [r.status for r in first.records]
    assert kept.record(c.cases[1].id).reason.type == "DefinitionError"
    CALLS.clear()
    run_campaign(c, fake_run, workers=0, stream=None, resume=False)
    assert len(CALLS) == 4


def test_a_half_written_folder_is_recomputed(tmp_path):
    """A folder without status.json (a killed non-atomic write) and a leftover temporary
    sibling of an atomic write are not taken for complete and are cleared."""
    c = make_campaign(tmp_path, seeds=[1, 7])
    case = c.cases[0]
    folder = Path(c.output) / case.folder_name
    folder.mkdir(parents=True)
    (folder / "signals.parquet").write_bytes(b"partial")
    leftover = Path(c.output) / f".{case.folder_name}.abc123"
    leftover.mkdir()
    res = run_campaign(c, fake_run, workers=0, stream=None)
    assert set(CALLS) == {k.id for k in c.cases}
    assert res.success and not leftover.exists()
    assert read_run_folder(folder).signals["s [m]"].iloc[0] == pytest.approx(1.0)


def test_progress_events_and_lines(tmp_path):
    c = make_campaign(tmp_path, seeds=[1, 2, 7])
    events = []
    stream = io.StringIO()
    run_campaign(c, fake_run, workers=0, stream=stream, progress=events.append)
    kinds = [e.kind for e in events]
    assert kinds[0] is ProgressKind.CAMPAIGN_STARTED and kinds[-1] is ProgressKind.CAMPAIGN_FINISHED
    assert kinds.count(ProgressKind.RUN_STARTED) == 3
    finished = [e for e in events if e.kind is ProgressKind.RUN_FINISHED and e.record]
    assert [e.record.case.seed for e in finished] == [1, 2, 7]
    assert [e.finished for e in finished] == [1, 2, 3]
    assert all(e.total == 3 for e in events)
    text = stream.getvalue()
    assert text.count("started") == 3 and "FAILED" in text and "1 failed" in text
    assert text.splitlines() == [e.text for e in events]
    # on resume the complete runs are reported as kept
    events.clear()
    run_campaign(c, fake_run, workers=0, stream=None, progress=events.append)
    assert [e.kind for e in events].count(ProgressKind.RUN_SKIPPED) == 2


def test_execute_case_never_raises(tmp_path):
    c = make_campaign(tmp_path, seeds=[4])
    out = execute_case(fake_run, c.cases[0], str(tmp_path / "x"))
    assert out["status"] == "failed" and out["reason"]["type"] == "ZeroDivisionError"


def test_bad_arguments(tmp_path):
    c = make_campaign(tmp_path, seeds=[1])
    for bad in (-1, 1.5, True):
        with pytest.raises(DefinitionError):
            run_campaign(c, fake_run, workers=bad, stream=None)
    assert read_campaign_status(tmp_path / "nowhere") == {}
    with pytest.raises(DefinitionError, match="module-level function"):
        run_campaign(c, lambda case, out: None, workers=1, stream=None)
    with pytest.raises(DefinitionError):
        run_campaign(c, fake_run, workers=0, stream="stdout")


def test_unreachable_dask_scheduler_is_a_clear_error(tmp_path, monkeypatch):
    import vtihomolog.campaign as cm
    monkeypatch.setattr(cm, "DASK_CONNECT_TIMEOUT", "1s")
    c = make_campaign(tmp_path, seeds=[1])
    with pytest.raises(DefinitionError, match="cannot connect to the Dask scheduler"):
        run_campaign(c, fake_run, scheduler="tcp://127.0.0.1:9", stream=None)


def test_a_second_campaign_in_the_same_folder_is_refused(tmp_path):
    import subprocess
    import sys
    c = make_campaign(tmp_path, seeds=[1])
    Path(c.output).mkdir(parents=True)
    lock = Path(c.output) / ".campaign.lock"
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        lock.write_text(f"{sleeper.pid}\n")
        with pytest.raises(DefinitionError, match="another campaign"):
            run_campaign(c, fake_run, workers=0, stream=None)
    finally:
        sleeper.kill()
        sleeper.wait()
    # the lock of a dead process is stale: taken over, and removed at the end
    assert run_campaign(c, fake_run, workers=0, stream=None).success
    assert not lock.exists()


def test_longest_first_order():
    """Cases without a recorded wall time first in file order, then longest first (stable)."""
    from types import SimpleNamespace
    from vtihomolog.campaign import longest_first
    cases = [SimpleNamespace(label=x) for x in ("a", "b", "c", "d", "e")]
    order = longest_first(cases, {"a": 10.0, "b": 50.0, "d": 10.0})
    assert [c.label for c in order] == ["c", "e", "b", "a", "d"]


def test_runs_start_longest_first_by_the_recorded_wall_times(tmp_path):
    """A status file's wall times (here written by hand, as a previous campaign with other ids
    would leave them) decide the start order; the new status file keeps the history, updated
    with this campaign's wall times."""
    c = make_campaign(tmp_path, seeds=[1, 7, 8])
    by_seed = {k.seed: k for k in c.cases}
    out = Path(c.output)
    out.mkdir(parents=True)
    (out / STATUS_FILENAME).write_text(json.dumps({
        "format": 1, "runs": {},
        "wall_time_history": {by_seed[1].label: 5.0, by_seed[7].label: 90.0}}))
    run_campaign(c, fake_run, workers=0, stream=None)
    # seed 8 has no history (first), then seed 7 (90 s) before seed 1 (5 s)
    assert CALLS == [by_seed[8].id, by_seed[7].id, by_seed[1].id]
    saved = read_campaign_status(out)
    assert set(saved["wall_time_history"]) == {k.label for k in c.cases}
    assert saved["wall_time_history"][by_seed[7].label] == pytest.approx(
        saved["runs"][by_seed[7].id]["wall_time"])


def test_start_order_does_not_change_the_results(tmp_path):
    """The same campaign started in the opposite order gives the same run folders."""
    results = []
    for i, hist in enumerate(({}, None)):
        (tmp_path / str(i)).mkdir()
        c = make_campaign(tmp_path / str(i), seeds=[1, 7, 8])
        out = Path(c.output)
        out.mkdir(parents=True)
        if hist is None:
            hist = {k.label: float(n) for n, k in enumerate(c.cases)}  # reversed start order
        (out / STATUS_FILENAME).write_text(json.dumps({"format": 1, "runs": {},
                                                       "wall_time_history": hist}))
        CALLS.clear()
        res = run_campaign(c, fake_run, workers=0, stream=None)
        results.append((list(CALLS), {r.case.id: read_run_folder(r.folder).signals
                                      for r in res.records}))
    assert results[0][0] == list(reversed(results[1][0]))
    assert results[0][1].keys() == results[1][1].keys()
    for k in results[0][1]:
        assert results[0][1][k].equals(results[1][1][k])
