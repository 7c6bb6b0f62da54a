"""Assessment of one run folder: every criterion of :mod:`vtihomolog.assess` on its signals.

``assess_run(run)`` reads the signals and metadata of a run folder (docs/run_folder.md) and
evaluates

* the EN 14363 simplified method (seed 003 Tables 7, 9) on every measurement point by its
  role: ``bogie_frame_above_outer_wheelset`` gives ÿ⁺ (lateral, ``acc_y``) with the mass of
  its bogie; ``carbody_above_bogie`` gives ÿ* and z̈* (``acc_y``, ``acc_z``); with the
  bogie-frame instability criterion;
* the force criteria (Y/Q, ΣY, Q_max, Y_qst, Q_qst, unloading, Nadal) per wheelset;
* ride comfort (Sperling Wz lateral and vertical, EN 12299 N_MV) on each carbody point;
* contact loss (:mod:`.contact_loss`).

Every value the assessment had to assume (missing metadata, thresholds, the geometric
constant of the ideal speed, unconfirmed limits) is listed in ``Assessment.assumptions`` with
an ``unconfirmed`` flag, next to the run's own assumptions.

Choices where the inputs are silent (recorded in ``assumptions``):

* signals from the measurement points are evaluated against the track coordinate of the
  vehicle reference point ``s [m]`` (the seed does not shift them);
* during contact loss Y/Q is undefined; those samples enter the 2 m sliding mean of Y/Q
  with Y/Q = 0 (Y is zero without contact); the interval itself is reported by the
  contact-loss analysis;
* Sperling and N_MV are evaluated over the whole record.

References
----------
[1] Magalhães H., Ambrósio J., Pombo J. (2016) Railway vehicle modelling for the
    vehicle-track interaction compatibility analysis. Proc IMechE Part K 230(3), 251-267.
[2] EN 14363:2005 Railway applications - Testing for the acceptance of running
    characteristics of railway vehicles.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from vtihomolog.errors import DefinitionError
from vtihomolog.runfolder import RunFolder, read_run_folder

from .comfort import Direction, SperlingMethod, n_mv, sperling
from .contact_loss import (CONTACT_POINT_DISTANCE, Q_MIN_DEFAULT, ContactLossResult,
                           find_contact_loss)
from .filters import Phase, sampling_frequency
from .forces import ForceCriteriaResult, force_criteria
from .limits import STANDARDS, VehicleCategory
from .simplified_method import Measurement, SimplifiedMethodResult, simplified_method
from .statistics import colour_class
from .zones import Zone

ROLE_BOGIE = "bogie_frame_above_outer_wheelset"
ROLE_CARBODY = "carbody_above_bogie"

#: Columns of the long CV table (``cv.csv``).
CV_COLUMNS = ["quantity", "signal", "zone", "statistic", "value", "unit", "limit", "percent",
              "class", "unconfirmed"]

#: Groups of seed 003 Table 12.
RUNNING_SAFETY = ("y+s", "y*s", "z*s")
RIDE = ("y*q", "z*q", "y*rms", "z*rms", "y*qst")

_UNIT_OF_QUANTITY = {"y_over_q_2m": "-", "y_over_q_nadal": "-", "wheel_unloading": "-",
                     "sum_y_2m": "N", "q_max": "N", "y_qst": "N", "q_qst": "N"}


@dataclass
class Assessment:
    """Every criterion of one run.

    Attributes
    ----------
    run : RunFolder
        The run assessed (signals, metadata, events, status).
    run_dir : pathlib.Path or None
        Folder it came from.
    standard : str
        Edition of EN 14363 used.
    vehicle_category : VehicleCategory
        Category for the limits.
    simplified : list of SimplifiedMethodResult
        One for the carbody points, one per bogie-frame point (each with its bogie mass).
    forces : ForceCriteriaResult or None
        Force criteria of all wheelsets (None if the run has no wheel forces).
    comfort : dict
        ``{point: {"wz_lateral": SperlingResult, "wz_vertical": SperlingResult,
        "n_mv": NmvResult or None}}``.
    contact_loss : ContactLossResult or None
        Contact-loss intervals (None if the run has no wheel columns).
    assumptions : list of dict
        Values assumed by the assessment: ``{key_path, value, reason, unconfirmed}``.
    notes : list of str
        What was not evaluated and why.
    success : bool
        The run is complete and no evaluated criterion exceeds its limit.
    message : str
        Summary: status, exceedances, worst contact loss.
    """

    run: RunFolder
    run_dir: Path | None
    standard: str
    vehicle_category: VehicleCategory
    simplified: list
    forces: ForceCriteriaResult | None
    comfort: dict
    contact_loss: ContactLossResult | None
    assumptions: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    success: bool = True
    message: str = "ok"

    # ------------------------------------------------------------------------------------------
    @property
    def zone_cvs(self) -> list:
        """All :class:`~.simplified_method.ZoneCV` of the run."""
        return [z for r in self.simplified for z in r.zone_cvs]

    @property
    def instability(self) -> list:
        return [i for r in self.simplified for i in r.instability]

    @property
    def sectioning(self):
        return self.simplified[0].sectioning if self.simplified else None

    def to_pandas(self) -> pd.DataFrame:
        """The long CV table (columns :data:`CV_COLUMNS`), SI units as in ``unit``.

        Rows: simplified-method values (per signal, quantity, zone; two-sided quantities
        with their F1 and F2 parts and the CV row whose statistic starts with ``CV``),
        instability, force criteria, comfort, and the longest contact loss.
        """
        parts = []
        for r in self.simplified:
            df = r.to_pandas()
            if not df.empty:
                df["unit"] = "m/s^2"
                parts.append(df)
        if self.forces is not None:
            df = self.forces.to_pandas()
            if not df.empty:
                df["unit"] = df["quantity"].map(_UNIT_OF_QUANTITY).fillna("")
                parts.append(df)
        for point, c in self.comfort.items():
            for key in ("wz_lateral", "wz_vertical"):
                parts.append(c[key].to_pandas(point).assign(unit="-"))
            if c.get("n_mv") is not None:
                parts.append(c["n_mv"].to_pandas(point).assign(unit="-"))
        if self.contact_loss is not None:
            w = self.contact_loss.worst
            row = {"quantity": "contact_loss_length", "signal": w.wheel if w else "all",
                   "zone": (w.curve_direction.value if w else "all"),
                   "statistic": ("longest interval without contact, starting at s = "
                                 f"{w.s_start:.1f} m" if w else "longest interval without contact"),
                   "value": w.length if w else 0.0, "unit": "m", "limit": None, "percent": None,
                   "class": None, "unconfirmed": None}
            parts.append(pd.DataFrame([row]))
        if not parts:
            return pd.DataFrame(columns=CV_COLUMNS)
        df = pd.concat([p for p in parts if not p.empty], ignore_index=True)
        for c in CV_COLUMNS:
            if c not in df.columns:
                df[c] = None
        return df[CV_COLUMNS]

    def cv_table(self) -> pd.DataFrame:
        """Only the characteristic values of the simplified method, one row per
        (signal, quantity, zone): the rows of :meth:`to_pandas` whose statistic starts with
        ``CV``."""
        df = self.to_pandas()
        return df[df["statistic"].astype(str).str.startswith("CV")].reset_index(drop=True)


def _assume(lst, key_path, value, reason, unconfirmed=True):
    lst.append({"key_path": key_path, "value": value, "reason": reason,
                "unconfirmed": bool(unconfirmed)})


def _measurement_points(meta) -> dict:
    mps = meta.get("measurement_points")
    if not mps:
        raise DefinitionError("metadata.json has no measurement_points (name -> body, role)")
    if isinstance(mps, list):
        try:
            mps = {m["name"]: m for m in mps}
        except (KeyError, TypeError) as exc:
            raise DefinitionError("metadata measurement_points: list entries need a name") from exc
    out = {}
    for name, m in mps.items():
        if not isinstance(m, dict) or "role" not in m:
            raise DefinitionError(f"metadata measurement_points.{name}: needs body and role")
        out[name] = m
    return out


def _wheelsets(columns) -> list[int]:
    pat = re.compile(r"^w(\d+)[lr]\.(Q|Y) \[N\]$")
    return sorted({int(m.group(1)) for c in columns if (m := pat.match(c))})


def _forces(sig, meta, standard, category, sectioning, q_min, assumptions, notes):
    wsets = _wheelsets(sig.columns)
    if not wsets:
        notes.append("no wheel force columns w<i><l/r>.Q/.Y [N]: force criteria not evaluated")
        return None
    wp = meta.get("wheel_profile") or {}
    gamma = wp.get("flange_angle [rad]")
    if gamma is None:
        gamma = np.radians(70.0)
        _assume(assumptions, "wheel_profile.flange_angle [rad]", f"{gamma:.5f} (70 deg)",
                "not in the run metadata; typical S1002 maximum flange angle")
    mu = meta.get("friction_coefficient")
    if mu is None:
        mu = 0.36
        _assume(assumptions, "friction_coefficient", 0.36,
                "not in the run metadata; value behind the Y/Q = 1.2 Nadal limit for 70 deg")
    q0s = meta.get("static_wheel_loads [N]") or {}
    t = sig.index.to_numpy(dtype=float)
    s = sig["s [m]"].to_numpy(dtype=float)
    values, meta_f, nadal, q0_used = [], None, None, {}
    patched = 0
    for w in wsets:
        cols = {side: (f"w{w}{lr}.Y [N]", f"w{w}{lr}.Q [N]") for side, lr in ((0, "l"), (1, "r"))}
        for yc, qc in cols.values():
            for c in (yc, qc):
                if c not in sig.columns:
                    raise DefinitionError(f"signals have wheelset {w} forces but lack {c}")
        y = np.stack([sig[cols[k][0]].to_numpy(dtype=float) for k in (0, 1)], axis=1)
        q = np.stack([sig[cols[k][1]].to_numpy(dtype=float) for k in (0, 1)], axis=1)
        lift = q <= q_min
        if lift.any():
            patched += int(lift.sum())
            y = np.where(lift, 0.0, y)
            q = np.where(lift, max(q_min, 1.0), q)
        fy = np.stack([-y[:, 0], y[:, 1]], axis=1)  # Y towards track centre -> along track y
        keys = [f"w{w}l", f"w{w}r"]
        if all(k in q0s for k in keys):
            q0 = float(np.mean([q0s[k] for k in keys]))
        else:
            zone = sectioning.zone if sectioning is not None else None
            m = (zone == Zone.TANGENT) if zone is not None else np.ones(s.size, bool)
            q0 = float(np.mean(q[m]))
            _assume(assumptions, f"static_wheel_loads [N].w{w}l/r", f"{q0:.1f}",
                    "not in the run metadata; mean simulated Q of the wheelset on tangent track")
        r = force_criteria(fy[:, None, :], q[:, None, :], t, s, q0, float(gamma), float(mu),
                           sectioning=sectioning, standard=standard, vehicle_category=category)
        for v in r.values:
            values.append(replace(v, wheel=v.wheel.replace("W1", f"W{w}", 1)))
        meta_f = dict(r.metadata)
        q0_used[f"W{w}"] = q0
        nadal = r.nadal
    meta_f.pop("q0_n", None)
    meta_f["q0_per_wheelset_n"] = q0_used
    if patched:
        _assume(assumptions, "force criteria during contact loss",
                f"Y/Q = 0 on {patched} samples with Q <= {q_min:g} N",
                "Y/Q is undefined without contact (Y = 0 there); the samples enter the 2 m "
                "sliding mean with Y/Q = 0; see the contact-loss table", unconfirmed=True)
    return ForceCriteriaResult(values=values, nadal=nadal, metadata=meta_f)


def assess_run(run: RunFolder | str | os.PathLike, standard: str = "EN 14363:2005",
               vehicle_category: VehicleCategory = VehicleCategory.PASSENGER, n_sections: int = 50,
               order: int = 4, phase: Phase = Phase.ZERO_PHASE, q_min: float = Q_MIN_DEFAULT,
               e: float = CONTACT_POINT_DISTANCE) -> Assessment:
    """Evaluate every criterion on one run folder.

    Parameters
    ----------
    run : RunFolder or path
        The run (or its folder).
    standard : str
        EN 14363 edition, ``"EN 14363:2005"`` or ``"EN 14363:2016"``.
    vehicle_category : VehicleCategory
        Category for the limits.
    n_sections : int
        Sections per zone [-] (seed 003: 50).
    order : int
        Butterworth prototype order of the filters [-].
    phase : Phase
        Zero-phase or causal filtering.
    q_min : float
        Contact-loss threshold on Q [N].
    e : float
        Distance between the rail contact points for the ideal speed [m].

    Returns
    -------
    Assessment
    """
    run_dir = None
    if not isinstance(run, RunFolder):
        run_dir = Path(run)
        if not (run_dir / "status.json").is_file():
            raise DefinitionError(f"{run_dir} is not a run folder (no status.json)")
        try:
            run = read_run_folder(run_dir)
        except (OSError, ValueError, KeyError) as exc:
            raise DefinitionError(f"cannot read run folder {run_dir}: {exc}") from exc
    if standard not in STANDARDS:
        raise DefinitionError(f"unknown standard edition {standard!r}; known: "
                              f"{', '.join(STANDARDS)}")
    if not isinstance(vehicle_category, VehicleCategory):
        raise DefinitionError("vehicle_category must be a VehicleCategory, got "
                              f"{vehicle_category!r}")
    sig, meta = run.signals, run.metadata
    need = ("s [m]", "curvature [1/m]", "cant [m]", "segment [-]")
    missing = [c for c in need if c not in sig.columns]
    if missing:
        raise DefinitionError(f"signals lack the track columns {missing}")
    t = sig.index.to_numpy(dtype=float)
    s = sig["s [m]"].to_numpy(dtype=float)
    seg = sig["segment [-]"].to_numpy()
    kappa = sig["curvature [1/m]"].to_numpy(dtype=float)
    fs = sampling_frequency(t)
    assumptions, notes = [], []
    _assume(assumptions, "assessment.signal_position",
            "measurement-point signals evaluated at the vehicle reference s [m]",
            "seed 003 does not shift signals to the position of the measuring point",
            unconfirmed=False)
    mps = _measurement_points(meta)
    masses = meta.get("bogie_masses [kg]") or {}
    common = dict(curvature=kappa, n=n_sections, standard=standard,
                  vehicle_category=vehicle_category, order=order, phase=phase)
    carbody = {}
    bogies = []
    for name, m in mps.items():
        role = m.get("role")
        if role == ROLE_CARBODY:
            for meas, col in ((Measurement.CARBODY_LATERAL, "acc_y"),
                              (Measurement.CARBODY_VERTICAL, "acc_z")):
                c = f"{name}.{col} [m/s^2]"
                if c not in sig.columns:
                    raise DefinitionError(f"measurement point {name} ({role}) has no signal {c}")
                carbody[f"{name}.{col}"] = (meas, sig[c].to_numpy(dtype=float))
        elif role == ROLE_BOGIE:
            c = f"{name}.acc_y [m/s^2]"
            if c not in sig.columns:
                raise DefinitionError(f"measurement point {name} ({role}) has no signal {c}")
            body = m.get("body")
            if body not in masses:
                raise DefinitionError(f"metadata bogie_masses [kg] has no mass for {body!r}, the "
                                      f"body of measurement point {name}",
                                      key_path="bogie_masses [kg]")
            bogies.append((name, float(masses[body]), sig[c].to_numpy(dtype=float)))
        else:
            notes.append(f"measurement point {name}: role {role!r} not used by EN 14363")
    simplified = []
    if carbody:
        simplified.append(simplified_method(carbody, t, s, seg, **common))
    for name, mass, x in bogies:
        simplified.append(simplified_method({f"{name}.acc_y": (Measurement.BOGIE_LATERAL, x)},
                                            t, s, seg, bogie_mass=mass, **common))
    if not simplified:
        notes.append("no measurement point with an EN 14363 role: simplified method not evaluated")
    for r in simplified:
        notes.extend(r.metadata.get("notes", []))
    sectioning = simplified[0].sectioning if simplified else None
    forces = _forces(sig, meta, standard, vehicle_category, sectioning, q_min, assumptions, notes)
    comfort = {}
    for name, m in mps.items():
        if m.get("role") != ROLE_CARBODY:
            continue
        ay = sig[f"{name}.acc_y [m/s^2]"].to_numpy(dtype=float)
        az = sig[f"{name}.acc_z [m/s^2]"].to_numpy(dtype=float)
        c = {"wz_lateral": sperling(ay, fs, Direction.LATERAL, SperlingMethod.CONTINUOUS_FILTER),
             "wz_vertical": sperling(az, fs, Direction.VERTICAL, SperlingMethod.CONTINUOUS_FILTER),
             "n_mv": None}
        xc = f"{name}.acc_x [m/s^2]"
        if xc not in sig.columns:
            notes.append(f"{name}: no {xc}; N_MV not evaluated")
        elif t[-1] - t[0] < 5.0:
            notes.append(f"{name}: record shorter than one 5 s block; N_MV not evaluated")
        else:
            c["n_mv"] = n_mv(sig[xc].to_numpy(dtype=float), ay, az, fs)
        comfort[name] = c
    offsets = meta.get("wheelset_positions [m]")
    wheel_cols = [c for c in sig.columns if re.match(r"^w\d+[lr]\.(Q|contact) ", c)]
    contact = None
    if wheel_cols:
        contact = find_contact_loss(sig, q_min=q_min, wheelset_offsets=offsets, e=e)
        _assume(assumptions, "contact_loss.q_min [N]", q_min,
                "normal force at or below which a wheel counts as lifted (tiny forces of a "
                "penalty contact before separation)", unconfirmed=True)
        _assume(assumptions, "contact_loss.e [m]", e,
                "distance between the rail contact points in the ideal speed sqrt(g h R / e) "
                "(standard gauge 1435 mm + rail head width)", unconfirmed=True)
        if not offsets:
            _assume(assumptions, "contact_loss.position", "vehicle reference point",
                    "metadata has no wheelset_positions [m]; contact-loss positions and curve "
                    "side refer to the reference point, not the wheel", unconfirmed=True)
    else:
        notes.append("no wheel columns: contact loss not evaluated")
    _assume(assumptions, "assessment.sperling_form", "continuous filter Wz = (∫2GB²df)^0.15",
            "form chosen for broadband signals; whole record", unconfirmed=False)
    for r in simplified:
        for z in r.zone_cvs:
            if z.limit.unconfirmed:
                _assume(assumptions, f"limit.{z.limit.criterion}",
                        f"{z.limit.value:g} {z.limit.unit}",
                        z.limit.provenance, unconfirmed=True)
    for r in simplified:
        for i in r.instability:
            if i.limit.unconfirmed:
                _assume(assumptions, f"limit.{i.limit.criterion}",
                        f"{i.limit.value:g} {i.limit.unit}",
                        i.limit.provenance, unconfirmed=True)
    if forces is not None:
        for v in forces.values:
            if v.limit is not None and v.limit.unconfirmed:
                _assume(assumptions, f"limit.{v.limit.criterion}",
                        f"{v.limit.value:g} {v.limit.unit} ({v.limit.expression})",
                        v.limit.provenance, unconfirmed=True)
    # unique limit assumptions only
    seen, uniq = set(), []
    for a in assumptions:
        key = (a["key_path"], str(a["value"]))
        if key not in seen:
            seen.add(key)
            uniq.append(a)
    assessment = Assessment(run=run, run_dir=run_dir, standard=standard,
                            vehicle_category=vehicle_category, simplified=simplified,
                            forces=forces, comfort=comfort, contact_loss=contact,
                            assumptions=uniq, notes=notes)
    df = assessment.to_pandas()
    pct = pd.to_numeric(df["percent"], errors="coerce")
    over = df.assign(percent=pct)[pct > 100.0]
    msgs = []
    if not run.complete:
        msgs.append(f"run incomplete: {run.message}")
    if not over.empty:
        # one entry per criterion, signal and zone: a two-sided value's F1, F2 and CV rows
        # would otherwise repeat it with their own percentages
        worst = over.groupby(["quantity", "signal", "zone"], sort=False)["percent"].max()
        msgs.append("limits exceeded: " + "; ".join(
            f"{q} {sig} {z} {p:.0f} %" for (q, sig, z), p in worst.items()))
    if contact is not None and contact.worst is not None:
        w = contact.worst
        msgs.append(f"contact loss: longest {w.length:.2f} m, {w.wheel} from s = {w.s_start:.1f} m "
                    f"({w.curve_direction.value}, {w.wheel_position.value} wheel)")
    assessment.success = bool(run.complete and over.empty)
    assessment.message = "; ".join(msgs) if msgs else "ok: all evaluated criteria within limits"
    return assessment


def percent_class(percent) -> str | None:
    """Colour class label of seed 003 Table 10 for a percentage, None for missing values."""
    if percent is None or not np.isfinite(percent):
        return None
    return colour_class(percent).value
