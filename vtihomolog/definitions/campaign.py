"""Campaign definition files: a run matrix of vehicles, variants, tracks, speeds and seeds.

A campaign file (YAML, format in ``docs/campaign_format.md``) names the vehicles and their
variants, the tracks and track structures, the speeds (km/h values and the keyword
``cruise``), the irregularity seeds, the standard edition, the output folder and the run
settings. :func:`load_campaign` validates it and expands it into the cartesian product of
its axes, minus the explicit ``exclude`` entries: a tuple of frozen :class:`RunCase`.

Every :class:`RunCase` carries a stable identifier :attr:`RunCase.id`: the first 16 hex
digits of the SHA-256 of the canonical serialisation (:func:`canonical_json`) of its
complete inputs (:meth:`RunCase.inputs`): the *content* (SHA-256) of every referenced file
(vehicle, track, track structure, measured irregularities), the variant, the speed (or the
cruise-control settings), the seed, the standard edition, the run settings and the
vtihomolog version. Editing a vehicle file therefore changes the id of its runs; moving it,
or writing the keys of the campaign file in another order, does not.
"""
from __future__ import annotations

import enum
import hashlib
import itertools
import json
import math
import os
import re
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

from vtihomolog.definitions.sampling import DEFAULT_OUTPUT_RATE, steps_per_output
from vtihomolog.definitions.schema import Section, key_path, load_yaml
from vtihomolog.definitions.units import UnitSystem, closest
from vtihomolog.definitions.vehicle import Assumption
from vtihomolog.errors import DefinitionError

#: Version of the canonical serialisation of run inputs; bump it when :meth:`RunCase.inputs`
#: changes meaning, so that old run folders are not taken for new ones.
CASE_ID_FORMAT = 1
#: Number of hex digits of the SHA-256 kept in a run id (64 bits).
CASE_ID_LENGTH = 16
#: Keyword of the speeds list that asks for the cruise-control speed profile.
CRUISE = "cruise"
#: Units of bare numbers when the file has no ``units:`` mapping.
DEFAULT_UNITS = {"velocity": "km/h", "length": "m", "time": "s", "acceleration": "m/s^2",
                 "frequency": "Hz"}

_TOP_KEYS = {"name", "description", "units", "standard", "output", "vehicles", "variants",
             "tracks", "structures", "speeds", "seeds", "cruise", "run", "exclude", "notes"}
_TOP_REQUIRED = {"name", "standard", "vehicles", "tracks", "speeds"}
_VEHICLE_KEYS = {"vehicle", "variants"}
_TRACK_KEYS = {"track", "structures"}
_CRUISE_KEYS = {"acceleration", "deceleration", "min_speed", "max_speed",
                "allowed_noncompensated", "spacing"}
_RUN_KEYS = {"distance", "duration", "time_step", "output_rate", "options"}
_EXCLUDE_KEYS = {"vehicle", "variant", "track", "structure", "speed", "seed"}

#: Defaults of the cruise-control settings: (SI value, text, reason). Seed 003 §5 gives no
#: acceleration limits; these are comfort-oriented service values of light rail, unconfirmed.
CRUISE_DEFAULTS = {
    "acceleration": (0.5, "0.5 m/s^2", "cruise-control acceleration limit not given (seed 003 "
                     "§5 gives none): a gentle service value for a light rail vehicle"),
    "deceleration": (0.5, "0.5 m/s^2", "cruise-control deceleration limit not given (seed 003 "
                     "§5 gives none): a gentle service braking value for a light rail vehicle"),
    "min_speed": (10.0 / 3.6, "10 km/h", "lowest cruise speed not given: keeps the vehicle "
                  "moving where no speed balances the cant (e.g. uncanted curves)"),
}


class SpeedMode(enum.Enum):
    """How the running speed of a run is prescribed."""

    CONSTANT = "constant"   # a constant speed (simple driver, seed 003 Eqs. (7)-(10))
    CRUISE = "cruise"       # the cruise-control profile (seed 003 §5)


# ---------------------------------------------------------------------------------------
# canonical serialisation and hashing
# ---------------------------------------------------------------------------------------
def _canonical(obj: Any, where: str = "") -> Any:
    """Normalise ``obj`` to JSON types: enums -> value, tuples -> lists, -0.0 -> 0.0."""
    if isinstance(obj, enum.Enum):
        return _canonical(obj.value, where)
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        if not math.isfinite(obj):
            raise DefinitionError(f"cannot hash the non-finite number {obj!r}", None, where or None)
        return 0.0 if obj == 0.0 else float(obj)
    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            if not isinstance(k, str):
                raise DefinitionError(f"keys of hashed inputs must be texts, got {k!r}", None,
                                      where or None)
            out[k] = _canonical(v, key_path(where, k))
        return out
    if isinstance(obj, (list, tuple)):
        return [_canonical(v, key_path(where, i)) for i, v in enumerate(obj)]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return _canonical(obj.item(), where)
    raise DefinitionError(f"cannot hash a value of type {type(obj).__name__}: {obj!r}", None,
                          where or None)


def canonical_json(obj: Any) -> str:
    """The canonical serialisation of run inputs that :func:`inputs_id` hashes.

    JSON with keys sorted at every level, no whitespace (``separators=(",", ":")``), ASCII
    only, numbers as Python writes them (``repr``: the shortest text that reads back to the
    same float, so ``0.1`` stays ``0.1``), ``-0.0`` written as ``0.0``, tuples as lists,
    enums as their value; NaN and infinities are refused. Independent of dict insertion
    order, process, platform and ``PYTHONHASHSEED``.
    """
    return json.dumps(_canonical(obj), sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                      allow_nan=False)


def inputs_id(inputs: Mapping) -> str:
    """Short SHA-256 hex digest (:data:`CASE_ID_LENGTH` digits) of :func:`canonical_json`."""
    return hashlib.sha256(canonical_json(inputs).encode("ascii")).hexdigest()[:CASE_ID_LENGTH]


_CODE_FINGERPRINT: str | None = None


def code_fingerprint() -> str:
    """SHA-256 of the package's Python sources (relative path and bytes of every ``.py`` file
    of :mod:`vtihomolog`, sorted), computed once per process.

    Part of a run's inputs, so that a run made by other code is not taken for a finished run of
    this one (the package version alone did not change with the physics fixes of session 4).
    """
    global _CODE_FINGERPRINT
    if _CODE_FINGERPRINT is None:
        root = Path(__file__).resolve().parents[1]
        digest = hashlib.sha256()
        for f in sorted(root.rglob("*.py")):
            digest.update(f.relative_to(root).as_posix().encode("utf-8"))
            digest.update(f.read_bytes())
        _CODE_FINGERPRINT = digest.hexdigest()
    return _CODE_FINGERPRINT


def _file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 16), b""):
            digest.update(chunk)
    return digest.hexdigest()


# ---------------------------------------------------------------------------------------
# typed objects
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class InputFile:
    """A file whose content enters a run's inputs.

    Attributes
    ----------
    role : str
        ``"vehicle"``, ``"track"``, ``"structure"`` or ``"irregularities"``.
    name : str
        File name without folder and ``.yaml`` (the folder does not enter the id).
    path : str
        Absolute path (for the run function; not hashed).
    sha256 : str
        SHA-256 of the file's bytes.
    """

    role: str
    name: str
    path: str
    sha256: str

    @classmethod
    def of(cls, role: str, path: str | os.PathLike) -> "InputFile":
        p = Path(path).resolve()
        name = p.name[:-5] if p.name.endswith(".yaml") else p.name
        return cls(role, name, str(p), _file_sha256(p))


@dataclass(frozen=True)
class CruiseSettings:
    """Settings of the cruise-control speed profile (see
    :func:`vtihomolog.track.cruise_control.cruise_profile`, whose keyword arguments these are).

    Attributes
    ----------
    acceleration : float
        Largest acceleration [m/s^2], > 0.
    deceleration : float
        Largest deceleration (positive number) [m/s^2], > 0.
    min_speed : float
        Lowest speed [m/s], > 0.
    max_speed : float or None
        Highest speed [m/s] on top of the line's speed limits (None: the line's limits only).
    allowed_noncompensated : float
        Non-compensated acceleration the profile may use in curves [m/s^2], >= 0 (0: aim at
        the balancing speed).
    spacing : float
        Largest grid spacing of the profile [m].
    """

    acceleration: float = CRUISE_DEFAULTS["acceleration"][0]
    deceleration: float = CRUISE_DEFAULTS["deceleration"][0]
    min_speed: float = CRUISE_DEFAULTS["min_speed"][0]
    max_speed: float | None = None
    allowed_noncompensated: float = 0.0
    spacing: float = 1.0

    def as_kwargs(self) -> dict:
        """The settings as keyword arguments of ``cruise_profile``."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class RunSettings:
    """Settings of one simulated run that affect its results.

    Attributes
    ----------
    distance : float or None
        Distance to run [m] (None: the whole track, or ``duration``).
    duration : float or None
        Simulated time [s] (None: until ``distance`` or the end of the track).
    time_step : float or None
        Integration time step [s] (None: the run function's default).
    output_rate : float or None
        Sampling rate of the stored signals [Hz] (None: the run function's default).
    options : tuple of (str, value)
        Further options for the run function, sorted by name (texts, numbers, booleans, or a
        group of those stored as a sorted tuple of ``(name, value)`` pairs, e.g.
        ``track_window``; :func:`option_value` gives it back as a dict).
    """

    distance: float | None = None
    duration: float | None = None
    time_step: float | None = None
    output_rate: float | None = None
    options: tuple[tuple[str, Any], ...] = ()

    def options_dict(self) -> dict:
        """The options as a dict (groups as dicts)."""
        return {k: option_value(v) for k, v in self.options}


@dataclass(frozen=True)
class RunCase:
    """One run of a campaign: everything a run function needs, and its stable id.

    Build it with :meth:`create` (which resolves and hashes the files) or get it from
    :func:`load_campaign`. Speeds are SI [m/s].

    Attributes
    ----------
    vehicle : str
        Vehicle name (file name without ``.yaml``).
    variant : str
    track : str
        Track name (file name without ``.yaml``).
    structure : str
        Track-structure name: the campaign's choice, else the one the track file names,
        "" for none (rigid track as the run function defines it).
    speed_mode : SpeedMode
    speed : float or None
        Constant running speed [m/s]; None for cruise control.
    seed : int or None
        Irregularity seed replacing the track file's; None: the track file's seed.
    standard : str
        Standard edition for the assessment, e.g. ``"EN 14363:2005"``.
    settings : RunSettings
    cruise : CruiseSettings or None
        Cruise-control settings (only for ``speed_mode`` CRUISE).
    files : tuple of InputFile
        Vehicle, track, structure and data files, their paths and SHA-256.
    id : str
        :func:`inputs_id` of :meth:`inputs` (computed, not an argument).
    """

    vehicle: str
    variant: str
    track: str
    structure: str
    speed_mode: SpeedMode
    speed: float | None
    seed: int | None
    standard: str
    settings: RunSettings
    cruise: CruiseSettings | None
    files: tuple[InputFile, ...]
    id: str = field(init=False, compare=False)

    def __post_init__(self):
        if self.speed_mode is SpeedMode.CONSTANT:
            if self.speed is None or not (self.speed > 0 and math.isfinite(self.speed)):
                raise DefinitionError(f"a constant-speed run needs a speed > 0 m/s, "
                                      f"got {self.speed!r}")
            if self.cruise is not None:
                raise DefinitionError("a constant-speed run takes no cruise settings")
        elif self.speed is not None or self.cruise is None:
            raise DefinitionError("a cruise-control run takes cruise settings and no speed")
        roles = [f.role for f in self.files]
        for needed in ("vehicle", "track"):
            if needed not in roles:
                raise DefinitionError(f"a run case needs its {needed} file among its files")
        object.__setattr__(self, "id", inputs_id(self.inputs()))

    @classmethod
    def create(cls, vehicle: str | os.PathLike, variant: str, track: str | os.PathLike,
               speed: float | None, *, structure: str | os.PathLike | None = None,
               seed: int | None = None, standard: str = "EN 14363:2005",
               settings: RunSettings | None = None,
               cruise: CruiseSettings | None = None) -> "RunCase":
        """Resolve and hash the files of one run and build its case.

        Parameters
        ----------
        vehicle, track : str or path
            Shipped names or file paths.
        variant : str
            Vehicle variant (checked against the file's variants).
        speed : float or None
            Constant speed [m/s], or None for cruise control (then ``cruise`` defaults to
            :class:`CruiseSettings`).
        structure : str or path, optional
            Track-structure name or file; None: the one the track file names, if any.
        seed : int, optional
            Irregularity seed replacing the track file's.
        standard : str
        settings : RunSettings, optional
        cruise : CruiseSettings, optional

        Raises
        ------
        vtihomolog.errors.DefinitionError
            Unknown file, variant or structure (with the closest name).
        """
        from vtihomolog.definitions.vehicle_loader import list_variants, vehicle_path
        from vtihomolog.track.track_loader import load_track

        vfile = InputFile.of("vehicle", vehicle_path(vehicle))
        variants = list_variants(vfile.path)
        if variant not in variants:
            raise DefinitionError(f"unknown variant '{variant}' of vehicle {vfile.name} "
                                  f"(variants: {', '.join(variants)})", vfile.path, "variants",
                                  closest(variant, variants))
        trk = load_track(track)
        tfile = InputFile.of("track", trk.source_file)
        files = [vfile, tfile]
        if trk.irregularities.file:
            files.append(InputFile.of("irregularities", trk.irregularities.file))
        struct_name = ""
        chosen = structure if structure not in (None, "") else (trk.structure or None)
        if chosen is not None:
            from vtihomolog.track.flexible.loader import structure_path
            sfile = InputFile.of("structure", structure_path(chosen))
            files.append(sfile)
            struct_name = sfile.name
        if speed is None:
            mode, cruise = SpeedMode.CRUISE, cruise or CruiseSettings()
        else:
            mode = SpeedMode.CONSTANT
        return cls(vehicle=vfile.name, variant=variant, track=tfile.name, structure=struct_name,
                   speed_mode=mode, speed=None if speed is None else float(speed),
                   seed=seed, standard=standard, settings=settings or RunSettings(),
                   cruise=cruise, files=tuple(files))

    # -- identity ----------------------------------------------------------------------
    def inputs(self) -> dict:
        """The complete inputs of the run, as hashed into :attr:`id`.

        Contains the id format, the vtihomolog version and source fingerprint
        (:func:`code_fingerprint`), name and SHA-256 of every file,
        the variant, structure, speed (or cruise settings), seed, standard and settings;
        not the absolute paths nor the output folder, which do not affect results.
        """
        import vtihomolog

        speed: dict = {"mode": self.speed_mode.value}
        if self.speed_mode is SpeedMode.CONSTANT:
            speed["value"] = float(self.speed)
        else:
            speed["cruise"] = self.cruise.as_kwargs()
        s = self.settings
        return {
            "format": CASE_ID_FORMAT,
            "vtihomolog": vtihomolog.__version__,
            "code": code_fingerprint(),
            "files": sorted(({"role": f.role, "name": f.name, "sha256": f.sha256}
                             for f in self.files), key=lambda d: (d["role"], d["name"])),
            "vehicle": self.vehicle,
            "variant": self.variant,
            "track": self.track,
            "structure": self.structure,
            "speed": speed,
            "seed": self.seed,
            "standard": self.standard,
            "settings": {"distance": s.distance, "duration": s.duration,
                         "time_step": s.time_step, "output_rate": s.output_rate,
                         "options": {k: option_value(v) for k, v in s.options}},
        }

    # -- loading the definitions --------------------------------------------------------
    def load_vehicle(self):
        """The :class:`~vtihomolog.definitions.vehicle.Vehicle` of this run (its variant)."""
        from vtihomolog.definitions.vehicle_loader import load_vehicle
        return load_vehicle(self.vehicle_file, self.variant)

    def load_track(self):
        """The :class:`~vtihomolog.definitions.track.Track` of this run, with the campaign's
        structure and irregularity seed applied (``structure`` and ``irregularities.seed``
        replaced)."""
        import dataclasses

        from vtihomolog.track.track_loader import load_track
        track = load_track(self.track_file)
        changes = {}
        if self.structure != track.structure:
            changes["structure"] = self.structure_file or ""
        if self.seed is not None:
            changes["irregularities"] = dataclasses.replace(track.irregularities, seed=self.seed)
        return dataclasses.replace(track, **changes) if changes else track

    def load_structure(self):
        """The track structure of this run (``TrackStructure``), or None for none."""
        if not self.structure_file:
            return None
        from vtihomolog.track.flexible.loader import load_track_structure
        return load_track_structure(self.structure_file)

    # -- convenience -------------------------------------------------------------------
    def file(self, role: str) -> InputFile | None:
        """The input file of ``role`` (``"vehicle"``, ``"track"``, ...), or None."""
        for f in self.files:
            if f.role == role:
                return f
        return None

    @property
    def vehicle_file(self) -> str:
        return self.file("vehicle").path

    @property
    def track_file(self) -> str:
        return self.file("track").path

    @property
    def structure_file(self) -> str | None:
        f = self.file("structure")
        return f.path if f else None

    @property
    def speed_kmh(self) -> float | None:
        """Constant speed [km/h] (None for cruise control)."""
        return None if self.speed is None else self.speed * 3.6

    @property
    def speed_label(self) -> str:
        return CRUISE if self.speed is None else f"{self.speed * 3.6:g} km/h"

    @property
    def label(self) -> str:
        """Human-readable one-line description."""
        parts = [f"{self.vehicle}/{self.variant}", self.track]
        if self.structure:
            parts.append(f"[{self.structure}]")
        parts.append(self.speed_label)
        if self.seed is not None:
            parts.append(f"seed {self.seed}")
        return " ".join(parts)

    @property
    def folder_name(self) -> str:
        """Name of the run folder: a readable slug and the id."""
        speed = CRUISE if self.speed is None else f"{self.speed * 3.6:g}kmh"
        bits = [self.vehicle, self.variant, self.track, self.structure, speed,
                "" if self.seed is None else f"seed{self.seed}"]
        slug = "_".join(re.sub(r"[^A-Za-z0-9._]+", "-", b) for b in bits if b)
        return f"{slug[:80]}-{self.id}"


@dataclass(frozen=True)
class Campaign:
    """A validated campaign: its run matrix and where it writes.

    Attributes
    ----------
    name : str
    cases : tuple of RunCase
        The run matrix (cartesian product minus exclusions), in file order: vehicles,
        variants, tracks, structures, speeds, seeds (the last varies fastest).
    output : str
        Absolute output folder (relative paths in the file are relative to the file).
    standard : str
    description : str
    source_file : str
    assumptions : tuple of Assumption
        Values taken by default (e.g. cruise-control limits).
    notes : tuple of str
    """

    name: str
    cases: tuple[RunCase, ...]
    output: str
    standard: str = "EN 14363:2005"
    description: str = ""
    source_file: str = ""
    assumptions: tuple[Assumption, ...] = ()
    notes: tuple[str, ...] = ()

    def __post_init__(self):
        seen: dict[str, RunCase] = {}
        for c in self.cases:
            if c.id in seen:
                raise DefinitionError(f"two runs have identical inputs ({c.label}); remove the "
                                      f"duplicate", self.source_file or None)
            seen[c.id] = c

    def with_output(self, output: str | os.PathLike) -> "Campaign":
        """The same campaign writing to another folder."""
        import dataclasses
        return dataclasses.replace(self, output=str(Path(output).resolve()))

    def case(self, case_id: str) -> RunCase:
        for c in self.cases:
            if c.id == case_id:
                return c
        raise KeyError(case_id)


# ---------------------------------------------------------------------------------------
# loader
# ---------------------------------------------------------------------------------------
def _str_list(sec: Section, key: str, default=None) -> list[str] | None:
    if not sec.has(key):
        return default
    value = sec.raw(key)
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value or not all(
            isinstance(v, str) and v.strip() for v in value):
        raise sec.error("expected a non-empty list of names", key)
    if len(set(value)) != len(value):
        dup = next(v for v in value if value.count(v) > 1)
        raise sec.error(f"'{dup}' is listed twice", key)
    return list(value)


def _entries(top: Section, key: str, name_key: str, list_key: str, allowed: set[str]):
    """Items of ``vehicles`` / ``tracks``: a name, or a mapping {name_key, list_key}."""
    items = top.raw(key)
    if not isinstance(items, list) or not items:
        raise top.error("expected a non-empty list", key)
    out = []
    for i, item in enumerate(items):
        path = key_path(key_path(top.path, key), i)
        if isinstance(item, str):
            out.append((item, None, path))
            continue
        sec = Section(item, top.file, path, top.units)
        sec.check_keys(allowed, required={name_key})
        out.append((sec.get_str(name_key), _str_list(sec, list_key), path))
    return out


def _speeds(top: Section) -> list[float | None]:
    raw = top.raw("speeds")
    if not isinstance(raw, list) or not raw:
        raise top.error("expected a non-empty list of speeds (numbers, \"60 km/h\" or cruise)",
                        "speeds")
    out: list[float | None] = []
    for i, v in enumerate(raw):
        path = key_path(top.child("speeds"), i)
        if isinstance(v, str) and v.strip().lower() == CRUISE:
            value = None
        else:
            if isinstance(v, str) and closest(v.strip().lower(), [CRUISE]) and not any(
                    ch.isdigit() for ch in v):
                raise DefinitionError(f"unknown speed {v!r}", top.file, path, CRUISE)
            value = top.units.scalar(v, "velocity", path)
            if not (value > 0 and math.isfinite(value)):
                raise DefinitionError(f"a speed must be > 0, got {v!r}", top.file, path)
        if value in out or (value is not None and any(
                o is not None and math.isclose(o, value, rel_tol=1e-12) for o in out)):
            raise DefinitionError(f"speed {v!r} is listed twice", top.file, path)
        out.append(value)
    return out


def _seeds(top: Section) -> list[int | None]:
    if not top.has("seeds"):
        return [None]
    raw = top.raw("seeds")
    if not isinstance(raw, list) or not raw:
        raise top.error("expected a non-empty list of whole numbers >= 0", "seeds")
    for i, v in enumerate(raw):
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise DefinitionError(f"a seed must be a whole number >= 0, got {v!r}", top.file,
                                  key_path(top.child("seeds"), i))
    if len(set(raw)) != len(raw):
        raise top.error("a seed is listed twice", "seeds")
    return list(raw)


def _cruise(top: Section, needed: bool, assumptions: list) -> CruiseSettings | None:
    if not top.has("cruise"):
        if not needed:
            return None
        for key, (_, text, reason) in CRUISE_DEFAULTS.items():
            assumptions.append(Assumption(f"cruise.{key}", text, reason, unconfirmed=True))
        return CruiseSettings()
    sec = top.section("cruise")
    sec.check_keys(_CRUISE_KEYS)
    values = {}
    for key, (default, text, reason) in CRUISE_DEFAULTS.items():
        if sec.has(key):
            dim = "velocity" if key == "min_speed" else "acceleration"
            values[key] = sec.get_float(key, dim, minimum=0.0, exclusive=True)
        else:
            values[key] = default
            assumptions.append(Assumption(f"cruise.{key}", text, reason, unconfirmed=True))
    if sec.has("max_speed"):
        values["max_speed"] = sec.get_float("max_speed", "velocity", minimum=0.0, exclusive=True)
        if values["max_speed"] < values["min_speed"]:
            raise sec.error("max_speed must not be below min_speed", "max_speed")
    values["allowed_noncompensated"] = sec.get_float("allowed_noncompensated", "acceleration",
                                                     default=0.0, minimum=0.0)
    values["spacing"] = sec.get_float("spacing", "length", default=1.0, minimum=0.0,
                                      exclusive=True)
    return CruiseSettings(**values)


def _run_settings(top: Section) -> RunSettings:
    if not top.has("run"):
        return RunSettings()
    sec = top.section("run")
    sec.check_keys(_RUN_KEYS)
    kw = {}
    for key, dim in (("distance", "length"), ("duration", "time"), ("time_step", "time"),
                     ("output_rate", "frequency")):
        kw[key] = sec.get_float(key, dim, minimum=0.0, exclusive=True) if sec.has(key) else None
    if kw["time_step"] is not None:
        # refused here, before any run, rather than by every run of the matrix
        rate = kw["output_rate"] if kw["output_rate"] is not None else DEFAULT_OUTPUT_RATE
        try:
            steps_per_output(kw["time_step"], rate)
        except DefinitionError as exc:
            raise sec.error(f"{exc.reason} (output rate {rate:g} Hz"
                            f"{'' if kw['output_rate'] is not None else ', the default'})",
                            "time_step") from exc
    options = []
    if sec.has("options"):
        opt = sec.section("options")
        for k, v in opt.data.items():
            if not isinstance(k, str):
                raise opt.error(f"option names must be texts, got {k!r}")
            if isinstance(v, Mapping):
                # a group of settings (e.g. track_window: {rear_length: 12}): one level of
                # scalars, kept as sorted (name, value) pairs (hashable, order-free)
                sub = opt.section(k)
                pairs = []
                for kk, vv in sub.data.items():
                    if not isinstance(kk, str):
                        raise sub.error(f"option names must be texts, got {kk!r}")
                    _check_option_scalar(sub, kk, vv)
                    pairs.append((kk, vv))
                options.append((k, tuple(sorted(pairs))))
                continue
            _check_option_scalar(opt, k, v)
            options.append((k, v))
    return RunSettings(options=tuple(sorted(options, key=lambda kv: kv[0])), **kw)


def _check_option_scalar(sec: Section, key: str, value) -> None:
    if isinstance(value, float) and not math.isfinite(value):
        raise sec.error("must be a finite number", key)
    if not (value is None or isinstance(value, (str, int, float, bool))):
        raise sec.error(f"an option must be a text, number, true/false or a mapping of those, "
                        f"got {value!r}", key)


def option_value(value):
    """An option value of :attr:`RunSettings.options` as written: a group of settings (stored as
    sorted ``(name, value)`` pairs) as a dict, anything else unchanged."""
    if isinstance(value, tuple):
        return {k: v for k, v in value}
    return value


def _matches(case: RunCase, rule: dict) -> bool:
    for key, want in rule.items():
        if key == "speed":
            if (want is None) != (case.speed is None):
                return False
            if want is not None and not math.isclose(want, case.speed, rel_tol=1e-9):
                return False
        elif getattr(case, key) != want:
            return False
    return True


def _exclusions(top: Section, names: dict[str, set]) -> list[tuple[dict, str]]:
    rules = []
    for sec in top.sections("exclude"):
        sec.check_keys(_EXCLUDE_KEYS)
        if not sec.data:
            raise sec.error("an exclusion needs at least one of "
                            f"{', '.join(sorted(_EXCLUDE_KEYS))}")
        rule: dict = {}
        for key, value in sec.data.items():
            if key == "speed":
                if isinstance(value, str) and value.strip().lower() == CRUISE:
                    rule["speed"] = None
                else:
                    rule["speed"] = sec.get_float("speed", "velocity")
            elif key == "seed":
                rule["seed"] = sec.get_int("seed", minimum=0)
            else:
                text = sec.get_str(key)
                if text not in names[key]:
                    raise sec.error(f"'{text}' is not a {key} of this campaign "
                                    f"({', '.join(sorted(names[key]))})", key,
                                    closest(text, sorted(names[key])))
                rule[key] = text
        rules.append((rule, sec.path))
    return rules


def load_campaign(path: str | os.PathLike, output: str | os.PathLike | None = None) -> Campaign:
    """Load, validate and expand a campaign file.

    Parameters
    ----------
    path : str or path
        The campaign YAML file.
    output : str or path, optional
        Output folder overriding the file's ``output`` (e.g. the command line's ``--out``).

    Returns
    -------
    Campaign
        With its run matrix (:attr:`Campaign.cases`), ids computed from the content of every
        referenced file.

    Raises
    ------
    vtihomolog.errors.DefinitionError
        Unknown or misspelt keys (naming the file, the key path and the closest valid key),
        unknown vehicles, variants, tracks or structures (with the closest name), bad speeds,
        duplicates, exclusions that match no run, an empty matrix.
    vtihomolog.errors.UnitError
        Unknown units or units of the wrong dimension.
    """
    from vtihomolog.assess.limits import STANDARDS
    from vtihomolog.definitions.vehicle_loader import list_variants, vehicle_path
    from vtihomolog.track.track_loader import load_track

    path = Path(path).resolve()
    top = Section(load_yaml(path), file=str(path))
    top.check_keys(_TOP_KEYS, required=_TOP_REQUIRED)
    top.units = UnitSystem(top.raw("units", DEFAULT_UNITS), top.file)
    assumptions: list[Assumption] = []
    name = top.get_str("name")
    standard = top.get_str("standard")
    if standard not in STANDARDS:
        raise top.error(f"unknown standard edition {standard!r} (known: {', '.join(STANDARDS)})",
                        "standard", closest(standard, STANDARDS))
    base = path.parent

    def resolve(text: str) -> str:
        p = Path(text)
        # a path relative to the campaign file, else a shipped name
        if not p.is_absolute() and (base / p).is_file():
            return str(base / p)
        return text

    # vehicles and variants --------------------------------------------------------------
    default_variants = _str_list(top, "variants")
    vehicles = []  # (InputFile, [variants])
    for name_or_path, variants, where in _entries(top, "vehicles", "vehicle", "variants",
                                                  _VEHICLE_KEYS):
        try:
            vfile = InputFile.of("vehicle", vehicle_path(resolve(name_or_path)))
        except DefinitionError as exc:
            raise DefinitionError(exc.reason, top.file, where, exc.suggestion) from exc
        available = list_variants(vfile.path)
        chosen = variants or default_variants or list(available)
        for v in chosen:
            if v not in available:
                raise DefinitionError(f"vehicle {vfile.name} has no variant '{v}' "
                                      f"(variants: {', '.join(available)})", top.file,
                                      f"{where}.variants" if variants else "variants",
                                      closest(v, available))
        vehicles.append((vfile, chosen))

    # tracks and structures --------------------------------------------------------------
    default_structures = _str_list(top, "structures")
    tracks = []  # (track files, [structure InputFile or None])
    for name_or_path, structures, where in _entries(top, "tracks", "track", "structures",
                                                    _TRACK_KEYS):
        try:
            trk = load_track(resolve(name_or_path))
        except DefinitionError as exc:
            if exc.file and Path(exc.file).is_file():
                raise  # an error inside the track file: keep its location
            raise DefinitionError(exc.reason, top.file, where, exc.suggestion) from exc
        tfiles = [InputFile.of("track", trk.source_file)]
        if trk.irregularities.file:
            tfiles.append(InputFile.of("irregularities", trk.irregularities.file))
        chosen = structures or default_structures or ([trk.structure] if trk.structure else [None])
        sfiles = []
        from vtihomolog.track.flexible.loader import structure_path
        for s in chosen:
            if s is None:
                sfiles.append(None)
                continue
            try:
                sfiles.append(InputFile.of("structure", structure_path(resolve(s))))
            except DefinitionError as exc:
                raise DefinitionError(exc.reason, top.file,
                                      f"{where}.structures" if structures else "structures",
                                      exc.suggestion) from exc
        tracks.append((trk, tfiles, sfiles))

    speeds = _speeds(top)
    seeds = _seeds(top)
    cruise = _cruise(top, needed=None in speeds, assumptions=assumptions)
    if cruise is not None and None in speeds:
        for trk, _, _ in tracks:
            if not trk.speed_sections and cruise.max_speed is None:
                raise top.error(f"cruise control on track {trk.name}, which has no speed "
                                f"limits: give cruise.max_speed", "cruise"
                                if top.has("cruise") else "speeds")
    settings = _run_settings(top)

    cases = []
    for (vfile, variants), (trk, tfiles, sfiles) in itertools.product(vehicles, tracks):
        for variant, sfile, speed, seed in itertools.product(variants, sfiles, speeds, seeds):
            files = (vfile, *tfiles) + ((sfile,) if sfile is not None else ())
            cases.append(RunCase(
                vehicle=vfile.name, variant=variant, track=tfiles[0].name,
                structure=sfile.name if sfile is not None else "",
                speed_mode=SpeedMode.CRUISE if speed is None else SpeedMode.CONSTANT,
                speed=speed, seed=seed, standard=standard, settings=settings,
                cruise=cruise if speed is None else None, files=files))

    names = {"vehicle": {c.vehicle for c in cases}, "variant": {c.variant for c in cases},
             "track": {c.track for c in cases}, "structure": {c.structure for c in cases}}
    for rule, where in _exclusions(top, names):
        kept = [c for c in cases if not _matches(c, rule)]
        if len(kept) == len(cases):
            raise DefinitionError("this exclusion matches no run of the matrix", top.file, where)
        cases = kept
    if not cases:
        raise top.error("every run is excluded: the campaign is empty", "exclude")

    out_text = output if output is not None else top.raw("output", f"{name}_output")
    if not isinstance(out_text, (str, os.PathLike)):
        raise top.error(f"expected a folder path, got {out_text!r}", "output")
    out = Path(out_text)
    if not out.is_absolute():
        out = (Path.cwd() if output is not None else base) / out
    notes = top.raw("notes", [])
    if not isinstance(notes, list) or not all(isinstance(n, str) for n in notes):
        raise top.error("notes must be a list of texts", "notes")
    return Campaign(name=name, cases=tuple(cases), output=str(out.resolve()), standard=standard,
                    description=str(top.raw("description", "")).strip(), source_file=str(path),
                    assumptions=tuple(assumptions), notes=tuple(n.strip() for n in notes))


__all__ = ["Campaign", "RunCase", "RunSettings", "CruiseSettings", "InputFile", "SpeedMode",
           "load_campaign", "canonical_json", "inputs_id", "CASE_ID_FORMAT", "CASE_ID_LENGTH",
           "CRUISE", "CRUISE_DEFAULTS", "DEFAULT_UNITS"]
