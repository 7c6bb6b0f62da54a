"""Campaign engine: run a matrix of cases on local processes or a Dask cluster, resumably.

:func:`run_campaign` takes a :class:`~vtihomolog.definitions.campaign.Campaign` (see
:func:`~vtihomolog.definitions.campaign.load_campaign`) and a *run function* and runs every
case whose run folder is not complete yet.

The run-function contract
-------------------------
``run_function(case: RunCase, out_dir: pathlib.Path) -> None``

* writes the run folder at ``out_dir`` with :func:`vtihomolog.runfolder.write_run_folder`
  (atomic: a temporary sibling renamed into place), with ``complete=True`` when the run
  reached its end;
* raises :class:`~vtihomolog.errors.SimulationStopped` (stop information in ``info``) when the
  run stopped early, :class:`~vtihomolog.errors.DefinitionError` for bad input, anything else
  for other failures; it may instead write a folder with ``complete=False`` and return;
* is picklable, i.e. a module-level function (it is sent to worker processes or Dask
  workers; with Dask the workers must import its module and see ``out_dir``: a shared file
  system);
* is deterministic in its inputs (``case``): the case id is a hash of them, and a complete
  folder of the same id is never recomputed.

Layout of the output folder
---------------------------
``<output>/<case.folder_name>/``
    one run folder per case (:mod:`vtihomolog.runfolder`), named by a readable slug and the
    case id;
``<output>/campaign_status.json``
    written atomically after every finished run: for each case its status (done, stopped,
    failed, pending), the reason of a failure (exception type, message, stop information,
    traceback), the wall time, the folder and the complete hashed inputs.

Resuming: a case whose run folder is complete (:func:`~vtihomolog.runfolder.is_complete_run_folder`)
is not run again (``resume=True``, the default); its wall time is taken from the previous
status file. A killed run leaves no complete folder (atomic writes), so it is recomputed.
"""
from __future__ import annotations

import concurrent.futures as cf
import datetime as _dt
import enum
import json
import math
import multiprocessing
import os
import pickle
import shutil
import sys
import time
import traceback
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, TextIO

from vtihomolog.definitions.campaign import Campaign, RunCase
from vtihomolog.errors import DefinitionError, SimulationStopped
from vtihomolog.runfolder import STATUS_FILE, is_complete_run_folder

#: Name of the campaign status file in the output folder.
STATUS_FILENAME = "campaign_status.json"
#: Version of the status-file layout.
STATUS_FORMAT = 1
#: Modules imported once by the fork server of the local workers (see ``mp_context``).
FORKSERVER_PRELOAD = ("vtihomolog.campaign",)
#: How long to wait for a Dask scheduler to answer.
DASK_CONNECT_TIMEOUT = "20s"

RunFunction = Callable[[RunCase, Path], None]


class RunStatus(enum.Enum):
    """Outcome of one run."""

    DONE = "done"          # complete run folder
    STOPPED = "stopped"    # SimulationStopped (diverged, derailed, ...) or an incomplete folder
    FAILED = "failed"      # any other exception, or the worker process died
    PENDING = "pending"    # not run (campaign interrupted)


@dataclass(frozen=True)
class FailureReason:
    """Why a run did not finish.

    Attributes
    ----------
    type : str
        Exception class name (``"DefinitionError"``, ``"SimulationStopped"``,
        ``"WorkerDied"``, ``"IncompleteRunFolder"``, ...).
    message : str
    stop : dict or None
        For SimulationStopped: ``reason`` (StopReason value), ``time`` [s], ``position`` [m],
        ``detail``.
    traceback : str
    """

    type: str
    message: str
    stop: dict | None = None
    traceback: str = ""

    def summary(self) -> str:
        text = f"{self.type}: {self.message}"
        return text

    def to_dict(self) -> dict:
        return {"type": self.type, "message": self.message, "stop": self.stop,
                "traceback": self.traceback}

    @classmethod
    def from_dict(cls, d: dict | None) -> "FailureReason | None":
        if not d:
            return None
        return cls(str(d.get("type", "")), str(d.get("message", "")), d.get("stop"),
                   str(d.get("traceback", "")))


@dataclass(frozen=True)
class RunRecord:
    """What happened to one case.

    Attributes
    ----------
    case : RunCase
    status : RunStatus
    folder : str
        Absolute path of its run folder.
    wall_time : float
        Wall-clock time of the run [s] (NaN if unknown, e.g. a reused folder without a
        previous status entry, or a pending run).
    reused : bool
        True if a complete folder from an earlier campaign run was kept.
    reason : FailureReason or None
    """

    case: RunCase
    status: RunStatus
    folder: str
    wall_time: float = math.nan
    reused: bool = False
    reason: FailureReason | None = None


@dataclass(frozen=True)
class CampaignResult:
    """Outcome of :func:`run_campaign`.

    Attributes
    ----------
    campaign : Campaign
    records : tuple of RunRecord
        One per case, in the order of ``campaign.cases``.
    status_file : str
    wall_time : float
        Wall-clock time of the whole call [s].
    """

    campaign: Campaign
    records: tuple[RunRecord, ...]
    status_file: str
    wall_time: float

    @property
    def success(self) -> bool:
        """True if every run is done (complete run folder)."""
        return all(r.status is RunStatus.DONE for r in self.records)

    def counts(self) -> dict[str, int]:
        out = {s.value: 0 for s in RunStatus}
        for r in self.records:
            out[r.status.value] += 1
        out["reused"] = sum(r.reused for r in self.records)
        return out

    @property
    def message(self) -> str:
        return _summary_text(self.campaign.name, self.records)

    def record(self, case_id: str) -> RunRecord:
        for r in self.records:
            if r.case.id == case_id:
                return r
        raise KeyError(case_id)

    def to_pandas(self):
        """One row per run.

        Columns: ``id``, ``vehicle``, ``variant``, ``track``, ``structure``, ``speed_mode``,
        ``speed [km/h]`` (NaN for cruise control), ``seed`` (nullable integer), ``status``,
        ``reason``, ``wall_time [s]``, ``reused``, ``folder``.
        """
        import pandas as pd

        rows = [_row(r) for r in self.records]
        frame = pd.DataFrame(rows, columns=list(_row_columns()))
        frame["seed"] = frame["seed"].astype("Int64")
        return frame


def _row_columns():
    return ("id", "vehicle", "variant", "track", "structure", "speed_mode", "speed [km/h]",
            "seed", "status", "reason", "wall_time [s]", "reused", "folder")


def _row(r: RunRecord) -> dict:
    c = r.case
    return {"id": c.id, "vehicle": c.vehicle, "variant": c.variant, "track": c.track,
            "structure": c.structure, "speed_mode": c.speed_mode.value,
            "speed [km/h]": math.nan if c.speed is None else c.speed * 3.6,
            "seed": c.seed, "status": r.status.value,
            "reason": r.reason.summary() if r.reason else "", "wall_time [s]": r.wall_time,
            "reused": r.reused, "folder": r.folder}


class ProgressKind(enum.Enum):
    CAMPAIGN_STARTED = "campaign_started"
    RUN_SKIPPED = "run_skipped"      # complete folder reused
    RUN_STARTED = "run_started"
    RUN_FINISHED = "run_finished"
    CAMPAIGN_FINISHED = "campaign_finished"


@dataclass(frozen=True)
class ProgressEvent:
    """A progress report passed to the ``progress`` callback.

    Attributes
    ----------
    kind : ProgressKind
    text : str
        The line also written to the stream.
    case : RunCase or None
    record : RunRecord or None
        For RUN_SKIPPED and RUN_FINISHED.
    finished : int
        Runs finished so far, reused ones included [-].
    total : int
        Runs of the campaign [-].
    elapsed : float
        Wall time since the start of :func:`run_campaign` [s].
    """

    kind: ProgressKind
    text: str
    case: RunCase | None
    record: RunRecord | None
    finished: int
    total: int
    elapsed: float


# ---------------------------------------------------------------------------------------
# executing one run (in a worker)
# ---------------------------------------------------------------------------------------
def _clear_folder(folder: Path) -> None:
    """Remove a previous (incomplete or stale) folder and leftovers of a killed atomic write."""
    if folder.exists():
        shutil.rmtree(folder, ignore_errors=True)
    for leftover in folder.parent.glob(f".{folder.name}.*"):
        shutil.rmtree(leftover, ignore_errors=True)


def execute_case(run_function: RunFunction, case: RunCase, out_dir: str) -> dict:
    """Run one case with ``run_function`` and report its outcome; never raises.

    This is what a worker executes. Exceptions of the run function are caught and turned
    into a failure reason; a run function that returns without a complete folder at
    ``out_dir`` is reported as stopped (incomplete folder) or failed (no folder).

    Returns
    -------
    dict
        ``status`` (RunStatus value), ``reason`` (FailureReason as dict or None),
        ``wall_time`` [s].
    """
    folder = Path(out_dir)
    t0 = time.perf_counter()
    status, reason = RunStatus.DONE, None
    try:
        _clear_folder(folder)
        run_function(case, folder)
    except SimulationStopped as exc:
        info = exc.info
        status = RunStatus.STOPPED
        reason = FailureReason(type(exc).__name__, str(exc),
                               {"reason": info.reason.value, "time": float(info.time),
                                "position": float(info.position), "detail": info.detail},
                               traceback.format_exc())
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - one failing run must not stop the others
        status = RunStatus.FAILED
        reason = FailureReason(type(exc).__name__, str(exc), None, traceback.format_exc())
    wall = time.perf_counter() - t0
    if status is RunStatus.DONE and not is_complete_run_folder(folder):
        if (folder / STATUS_FILE).is_file():
            try:
                message = json.loads((folder / STATUS_FILE).read_text()).get("message", "")
            except (OSError, ValueError):
                message = "unreadable status file"
            status = RunStatus.STOPPED
            reason = FailureReason("IncompleteRunFolder",
                                   f"the run folder is marked incomplete: {message}")
        else:
            status = RunStatus.FAILED
            reason = FailureReason("IncompleteRunFolder",
                                   f"the run function returned without writing a complete run "
                                   f"folder at {folder}")
    return {"status": status.value, "reason": reason.to_dict() if reason else None,
            "wall_time": wall}


def _outcome_of(exc: BaseException) -> dict:
    """Outcome of a run whose execution failed outside the run function."""
    reason = FailureReason(type(exc).__name__, f"the run could not be executed: {exc}", None,
                           "".join(traceback.format_exception(exc)))
    return {"status": RunStatus.FAILED.value, "reason": reason.to_dict(), "wall_time": math.nan}


# ---------------------------------------------------------------------------------------
# executors
# ---------------------------------------------------------------------------------------
class _WorkerDied(Exception):
    """The process running a case died (killed, segfault, os._exit)."""


class _SerialExecutor:
    """Runs cases in the calling process, one at a time (``workers=0``)."""

    description = "the calling process"
    capacity = 1

    def submit(self, run_function, case, out_dir):
        fut: cf.Future = cf.Future()
        fut.set_result(execute_case(run_function, case, out_dir))
        return fut

    def wait(self, futures):
        return set(futures)

    def outcome(self, fut):
        return fut.result()

    def reset(self):
        pass

    def close(self):
        pass


class _LocalExecutor:
    """A ProcessPoolExecutor that is rebuilt when a worker process dies."""

    restart_on_death = True

    def __init__(self, workers: int, mp_context: str | None):
        self.capacity = workers
        if mp_context == "default":
            mp_context = ("forkserver" if "forkserver" in multiprocessing.get_all_start_methods()
                          else "spawn")
        self._ctx = multiprocessing.get_context(mp_context) if mp_context else None
        if mp_context == "forkserver":
            # imported once in the fork server, inherited by every worker it forks
            self._ctx.set_forkserver_preload(list(FORKSERVER_PRELOAD))
        self._pool: cf.ProcessPoolExecutor | None = None
        self.description = f"{workers} local worker process{'es' if workers > 1 else ''}"

    def submit(self, run_function, case, out_dir):
        if self._pool is None:
            self._pool = cf.ProcessPoolExecutor(max_workers=self.capacity, mp_context=self._ctx)
        try:
            return self._pool.submit(execute_case, run_function, case, out_dir)
        except cf.process.BrokenProcessPool as exc:
            # a worker died and broke the pool before its future was looked at: hand back a
            # failed future, so the case goes the way of every case in flight on a broken pool
            # (rerun in isolation) instead of the error ending the campaign
            fut: cf.Future = cf.Future()
            fut.set_exception(exc)
            return fut

    def wait(self, futures):
        return cf.wait(futures, return_when=cf.FIRST_COMPLETED).done

    def outcome(self, fut):
        try:
            return fut.result()
        except cf.process.BrokenProcessPool as exc:
            raise _WorkerDied(str(exc)) from exc
        except Exception as exc:  # noqa: BLE001 - e.g. a case that cannot be pickled
            return _outcome_of(exc)

    def reset(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def close(self):
        self.reset()


class _DaskExecutor:
    """Tasks on a dask.distributed cluster (the scheduler retries tasks of dead workers)."""

    restart_on_death = False

    def __init__(self, scheduler, workers: int | None):
        try:
            from dask.distributed import Client
        except ImportError as exc:
            raise DefinitionError("running a campaign on a Dask cluster needs dask.distributed: "
                                  "pip install \"dask[distributed]\"") from exc
        if isinstance(scheduler, Client):
            self._client, self._own = scheduler, False
        else:
            try:
                self._client, self._own = Client(str(scheduler), timeout=DASK_CONNECT_TIMEOUT), True
            except (OSError, TimeoutError) as exc:
                raise DefinitionError(f"cannot connect to the Dask scheduler at {scheduler}: "
                                      f"{exc}") from exc
        threads = sum(self._client.nthreads().values())
        if threads < 1:
            raise DefinitionError(f"the Dask cluster at {self._client.scheduler.address} has "
                                  f"no workers")
        self.capacity = threads if workers is None else min(workers, threads)
        self.description = (f"Dask cluster {self._client.scheduler.address} "
                            f"({len(self._client.nthreads())} workers, {threads} threads)")
        self._n = 0

    def submit(self, run_function, case, out_dir):
        self._n += 1
        return self._client.submit(execute_case, run_function, case, out_dir, pure=False,
                                   key=f"vtihomolog-run-{case.id}-{os.getpid()}-{self._n}")

    def wait(self, futures):
        from dask.distributed import wait
        return set(wait(list(futures), return_when="FIRST_COMPLETED").done)

    def outcome(self, fut):
        from distributed.scheduler import KilledWorker
        try:
            return fut.result()
        except KilledWorker as exc:
            raise _WorkerDied(str(exc)) from exc
        except Exception as exc:  # noqa: BLE001 - e.g. the worker cannot import the function
            return _outcome_of(exc)

    def reset(self):
        pass

    def close(self):
        if self._own:
            self._client.close()


def default_workers() -> int:
    """Number of cores this process may use (one local worker per core)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------------------------------
# status file
# ---------------------------------------------------------------------------------------
def status_path(output: str | os.PathLike) -> Path:
    return Path(output) / STATUS_FILENAME


def read_campaign_status(output: str | os.PathLike) -> dict:
    """The status file of a campaign output folder (empty dict if absent or unreadable)."""
    p = status_path(output)
    try:
        data = json.loads(p.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _wall_time_history(status: dict) -> dict[str, float]:
    """Wall time [s] of the last finished run of each case label in a status file: its
    ``wall_time_history`` merged with the wall times of its runs (these win)."""
    hist = status.get("wall_time_history")
    out = {str(k): float(v) for k, v in hist.items()
           if isinstance(v, (int, float)) and math.isfinite(v)} if isinstance(hist, dict) else {}
    runs = status.get("runs")
    for entry in (runs.values() if isinstance(runs, dict) else ()):
        if isinstance(entry, dict):
            wt, label = entry.get("wall_time"), entry.get("label")
            if isinstance(wt, (int, float)) and math.isfinite(wt) and isinstance(label, str):
                out[label] = float(wt)
    return out


def longest_first(cases, history: dict[str, float]) -> list:
    """The cases in the order to start them: cases without a recorded wall time first (in file
    order: they may be long), then by the wall time [s] of their label's last run, longest
    first (with as many workers as runs left, the campaign then ends soonest; a list
    scheduling rule, Graham R.L. (1969) SIAM J. Appl. Math. 17(2), 416-429)."""
    return sorted(cases, key=lambda c: -history.get(c.label, math.inf))


def _write_status(campaign: Campaign, records: dict[str, RunRecord],
                  history: dict[str, float] | None = None) -> Path:
    out = Path(campaign.output)
    out.mkdir(parents=True, exist_ok=True)
    runs = {}
    for case in campaign.cases:
        r = records[case.id]
        runs[case.id] = {
            "label": case.label, "vehicle": case.vehicle, "variant": case.variant,
            "track": case.track, "structure": case.structure,
            "speed_mode": case.speed_mode.value, "speed_kmh": case.speed_kmh, "seed": case.seed,
            "status": r.status.value, "reused": r.reused,
            "wall_time": None if math.isnan(r.wall_time) else r.wall_time,
            "reason": r.reason.to_dict() if r.reason else None,
            "folder": os.path.relpath(r.folder, out), "inputs": case.inputs(),
        }
    data = {"format": STATUS_FORMAT, "campaign": campaign.name,
            "source_file": campaign.source_file,
            "updated": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "counts": _counts(records.values()), "runs": runs}
    if history:
        data["wall_time_history"] = dict(sorted(history.items()))
    target = status_path(out)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, target)
    return target


LOCK_FILENAME = ".campaign.lock"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _acquire_lock(out: Path) -> Path:
    """Refuse a second campaign process writing into the same folder (stale locks of killed
    campaigns are taken over)."""
    lock = out / LOCK_FILENAME
    for _ in range(3):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                pid = int(lock.read_text().strip() or 0)
            except (OSError, ValueError):
                pid = 0
            if pid and pid != os.getpid() and _pid_alive(pid):
                raise DefinitionError(f"another campaign (process {pid}) is writing into {out}; "
                                      f"wait for it or remove {lock} if it is gone") from None
            lock.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as fh:
            fh.write(f"{os.getpid()}\n")
        return lock
    raise DefinitionError(f"cannot take the campaign lock {lock}")


def _counts(records) -> dict[str, int]:
    out = {s.value: 0 for s in RunStatus}
    n_reused = 0
    for r in records:
        out[r.status.value] += 1
        n_reused += r.reused
    out["reused"] = n_reused
    return out


def _summary_text(name: str, records) -> str:
    records = list(records)
    c = _counts(records)
    parts = [f"{c['done']} done" + (f" ({c['reused']} reused)" if c["reused"] else "")]
    for key in ("stopped", "failed", "pending"):
        if c[key]:
            parts.append(f"{c[key]} {key}")
    return f"campaign {name}: {len(records)} runs: " + ", ".join(parts)


def _fmt_time(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    if seconds < 60:
        return f"{seconds:.1f}s"
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


# ---------------------------------------------------------------------------------------
# the campaign loop
# ---------------------------------------------------------------------------------------
def run_campaign(campaign: Campaign, run_function: RunFunction, workers: int | None = None,
                 scheduler=None, progress: Callable[[ProgressEvent], None] | None = None, *,
                 resume: bool = True, retry_failed: bool = True,
                 stream: TextIO | None | str = "stderr",
                 mp_context: str | None = "default") -> CampaignResult:
    """Run every case of a campaign, skipping those already complete.

    Parameters
    ----------
    campaign : Campaign
        From :func:`~vtihomolog.definitions.campaign.load_campaign`; runs are written under
        ``campaign.output``.
    run_function : callable
        ``run_function(case, out_dir) -> None``, see the module docstring for the contract.
        If it has a ``check_case(case)`` attribute, that is called for every case before any
        run starts (it raises :class:`~vtihomolog.errors.DefinitionError` on bad run options).
    workers : int, optional
        Local worker processes [-]; default one per core. ``0`` runs the cases one after the
        other in the calling process (for debugging and profiling). With ``scheduler``, the
        largest number of runs in flight at once (default: the cluster's threads).
    scheduler : str or dask.distributed.Client, optional
        Address of a Dask scheduler (``"tcp://host:8786"``) or a connected client: run on
        that cluster instead of local processes. The workers must be able to import the run
        function's module and write to ``campaign.output``.
    progress : callable, optional
        Called with a :class:`ProgressEvent` for the campaign start, each run skipped,
        started and finished, and the campaign end.
    resume : bool
        Keep complete run folders of the same id (default). False reruns everything.
    retry_failed : bool
        Rerun cases recorded as failed or stopped in the previous status file (default).
        False carries their previous record over (e.g. a derailment that is a result).
    stream : text file, "stderr" or None
        Where the progress lines go (default: ``sys.stderr`` at call time; None for silence).
    mp_context : str or None
        Start method of local workers: ``"default"`` is ``"forkserver"`` where available
        (workers are forked from a clean single-threaded server that has imported
        :data:`FORKSERVER_PRELOAD`: fast to start and safe with threads in the parent, e.g.
        a Dask client), else ``"spawn"``; or any start method name; None for the platform
        default.

    Returns
    -------
    CampaignResult
        Records in the order of ``campaign.cases``; ``success`` is True if all are done.

    Raises
    ------
    vtihomolog.errors.DefinitionError
        Bad ``workers``; a run function that cannot be pickled; Dask not installed or the
        scheduler unreachable; another campaign process writing into the same folder (a lock
        file ``.campaign.lock`` holds its process id; stale locks are taken over).
    KeyboardInterrupt
        After writing the status file (unfinished runs pending) and stopping the workers.
    """
    t_start = time.perf_counter()
    if isinstance(stream, str):
        if stream != "stderr":
            raise DefinitionError(f"stream must be a text file, 'stderr' or None, got {stream!r}")
        stream = sys.stderr
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 0):
        raise DefinitionError(f"workers must be a whole number >= 0, got {workers!r}")
    check = getattr(run_function, "check_case", None)
    if callable(check):
        # refuse bad run options of any case before the first run starts
        for case in campaign.cases:
            try:
                check(case)
            except DefinitionError as exc:
                if exc.file:
                    raise
                raise DefinitionError(exc.reason, campaign.source_file or None, exc.key_path,
                                      exc.suggestion) from exc
    out = Path(campaign.output)
    out.mkdir(parents=True, exist_ok=True)
    lock = _acquire_lock(out)
    try:
        return _run(campaign, run_function, workers, scheduler, progress, resume, retry_failed,
                    stream, mp_context, t_start)
    finally:
        lock.unlink(missing_ok=True)


def _run(campaign, run_function, workers, scheduler, progress, resume, retry_failed, stream,
         mp_context, t_start) -> CampaignResult:
    out = Path(campaign.output)
    total = len(campaign.cases)
    status_before = read_campaign_status(out)
    previous = status_before.get("runs", {}) if resume else {}
    # wall times of earlier runs of the same cases (also under other ids: other code or
    # inputs) decide the start order; kept in the status file for the next campaign
    history = _wall_time_history(status_before)
    records: dict[str, RunRecord] = {}
    index = {c.id: i + 1 for i, c in enumerate(campaign.cases)}
    width = len(str(total))

    def emit(kind, text, case=None, record=None):
        finished = sum(r.status is not RunStatus.PENDING for r in records.values())
        if stream is not None:
            print(text, file=stream, flush=True)
        if progress is not None:
            progress(ProgressEvent(kind, text, case, record, finished, total,
                                   time.perf_counter() - t_start))

    to_run: list[RunCase] = []
    reused: list[RunRecord] = []
    for case in campaign.cases:
        folder = str(out / case.folder_name)
        prev = previous.get(case.id, {})
        if resume and is_complete_run_folder(folder):
            wt = prev.get("wall_time")
            rec = RunRecord(case, RunStatus.DONE, folder,
                            float(wt) if isinstance(wt, (int, float)) else math.nan, reused=True)
            records[case.id] = rec
            reused.append(rec)
        elif (resume and not retry_failed
              and prev.get("status") in (RunStatus.FAILED.value, RunStatus.STOPPED.value)):
            wt = prev.get("wall_time")
            rec = RunRecord(case, RunStatus(prev["status"]), folder,
                            float(wt) if isinstance(wt, (int, float)) else math.nan,
                            reused=True, reason=FailureReason.from_dict(prev.get("reason")))
            records[case.id] = rec
            reused.append(rec)
        else:
            records[case.id] = RunRecord(case, RunStatus.PENDING, folder)
            to_run.append(case)

    if scheduler is None and workers != 0 and to_run:
        try:
            pickle.dumps(run_function)
        except Exception as exc:  # noqa: BLE001 - pickle raises several types
            raise DefinitionError(f"the run function {run_function!r} cannot be sent to worker "
                                  f"processes: it must be a module-level function ({exc})") \
                from exc
    if scheduler is not None:
        executor = _DaskExecutor(scheduler, workers)
    elif workers == 0:
        executor = _SerialExecutor()
    else:
        n = default_workers() if workers is None else workers
        executor = _LocalExecutor(max(1, min(n, len(to_run) or 1)), mp_context)

    emit(ProgressKind.CAMPAIGN_STARTED,
         f"campaign {campaign.name}: {total} runs ({len(reused)} already finished, "
         f"{len(to_run)} to run) on {executor.description} -> {out}")
    for rec in reused:
        emit(ProgressKind.RUN_SKIPPED,
             f"[{index[rec.case.id]:>{width}}/{total}] kept     {rec.case.label} "
             f"({rec.status.value}, id {rec.case.id})", rec.case, rec)
    status_file = _write_status(campaign, records, history)

    t_runs = time.perf_counter()
    n_run_done = 0

    def finish(case: RunCase, outcome: dict):
        nonlocal n_run_done
        rec = RunRecord(case, RunStatus(outcome["status"]), records[case.id].folder,
                        float(outcome["wall_time"]), False,
                        FailureReason.from_dict(outcome.get("reason")))
        records[case.id] = rec
        if math.isfinite(rec.wall_time):
            history[case.label] = rec.wall_time
        _write_status(campaign, records, history)
        n_run_done += 1
        word = {"done": "done   ", "stopped": "STOPPED", "failed": "FAILED "}[rec.status.value]
        text = (f"[{index[case.id]:>{width}}/{total}] {word}  {case.label} in "
                f"{_fmt_time(rec.wall_time)}")
        if rec.reason:
            text += f": {rec.reason.summary()}"
        emit(ProgressKind.RUN_FINISHED, text, case, rec)
        left = sum(r.status is RunStatus.PENDING for r in records.values())
        # observed throughput (parallelism included) times the runs left
        eta = (time.perf_counter() - t_runs) / n_run_done * left
        emit(ProgressKind.RUN_FINISHED,
             f"  {_summary_text(campaign.name, records.values())}; elapsed "
             f"{_fmt_time(time.perf_counter() - t_start)}, about {_fmt_time(eta)} left",
             None, None)

    pending = deque(longest_first(to_run, history))
    suspects: list[RunCase] = []
    isolating = False
    inflight: dict = {}
    try:
        while True:
            capacity = 1 if isolating else executor.capacity
            while pending and len(inflight) < capacity:
                case = pending.popleft()
                emit(ProgressKind.RUN_STARTED,
                     f"[{index[case.id]:>{width}}/{total}] started  {case.label} "
                     f"(id {case.id})", case)
                inflight[executor.submit(run_function, case, records[case.id].folder)] = case
            if not inflight:
                if suspects:
                    # runs that were in flight when a worker died: rerun each alone, so
                    # that only the one that kills its worker is recorded as failed
                    isolating = True
                    pending.extend(suspects)
                    suspects.clear()
                    continue
                break
            for fut in executor.wait(list(inflight)):
                if fut not in inflight:
                    continue
                case = inflight.pop(fut)
                try:
                    outcome = executor.outcome(fut)
                except _WorkerDied as exc:
                    restart = getattr(executor, "restart_on_death", False)
                    if isolating or not restart or (not inflight and not suspects):
                        finish(case, {"status": RunStatus.FAILED.value, "wall_time": math.nan,
                                      "reason": FailureReason(
                                          "WorkerDied", f"the worker process running this case "
                                          f"died ({exc})").to_dict()})
                    else:
                        suspects.append(case)
                    if restart:
                        # a broken pool fails every future in flight: keep those that had
                        # finished, requeue the others
                        for other, other_case in list(inflight.items()):
                            if other.done() and not other.cancelled() and other.exception() is None:
                                finish(other_case, other.result())
                            else:
                                suspects.append(other_case)
                        inflight.clear()
                        executor.reset()
                    continue
                finish(case, outcome)
    except KeyboardInterrupt:
        executor.reset()
        _write_status(campaign, records, history)
        emit(ProgressKind.CAMPAIGN_FINISHED,
             f"interrupted: {_summary_text(campaign.name, records.values())}; "
             f"status in {status_file}")
        raise
    finally:
        executor.close()

    result = CampaignResult(campaign, tuple(records[c.id] for c in campaign.cases),
                            str(_write_status(campaign, records, history)),
                            time.perf_counter() - t_start)
    emit(ProgressKind.CAMPAIGN_FINISHED,
         f"{result.message}; wall time {_fmt_time(result.wall_time)}; status in "
         f"{result.status_file}")
    return result


__all__ = ["run_campaign", "execute_case", "CampaignResult", "RunRecord", "RunStatus",
           "FailureReason", "ProgressEvent", "ProgressKind", "read_campaign_status",
           "status_path", "default_workers", "STATUS_FILENAME", "RunFunction"]
