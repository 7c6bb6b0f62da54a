"""One simulated run on rigid track: definitions -> engine -> wheel-rail contact -> run folder.

:func:`run_case` chains the pipeline of docs/DEVELOPING.md: it loads (or takes) a vehicle and a
track, builds the Exudyn model (:mod:`vtihomolog.engine`, the only place that imports exudyn),
registers the wheel-rail contact (:class:`vtihomolog.contact.wheel_rail.WheelRailContact`) as a
per-step force provider, places the vehicle on the track, integrates, and writes a run folder
(docs/run_folder.md) with the signals, metadata, events and status.

Placement and start
-------------------
* Frames: the engine's global frame is the alignment frame moved to the centre-line point of the
  vehicle-frame origin at the start and turned by the track heading there (the mapping of
  :class:`~vtihomolog.contact.wheel_rail.WheelRailContact`); a vehicle starting on level
  tangent track therefore starts at its reference configuration.
* Heading limit: the wheelsets' Tait-Bryan ``Rxyz`` nodes have their yaw as the middle angle,
  singular at +-90 deg from the start heading. A run whose covered track turns by more than
  :data:`MAX_HEADING_CHANGE` (80 deg) is refused before anything is simulated (a
  :class:`~vtihomolog.errors.DefinitionError` naming the coordinate): split such a route into
  runs of less than 80 deg of heading change each.
* Every wheelset (with its axleboxes) is put into the track frame at its own track coordinate
  ``s_b = s_origin + x_b`` (position, heading, cant, gradient); a bogie frame sits on the chord
  of its wheelsets and a carbody on the chord of its bogies (on a curve the carbody centre lies
  inside the centre line by the versine), each moving at the run speed along its heading with
  the yaw rate ``v kappa``; wheelsets roll at ``v / r0``.
* Vertical equilibrium (:func:`place_on_rails`): the suspension is preloaded by the engine for
  the reference configuration (wheelsets on rigid supports at nominal height); each wheelset
  (with its axleboxes) is first lifted and rolled onto its own rails (both wheels touching,
  on the contact's geometry with the rail irregularities under it) and the bogie frames and
  carbodies follow their wheelsets rigidly, as the preloaded suspension would; then the whole
  vehicle is lowered by the common offset at which the Hertz forces of the wheel-rail provider
  carry the weight (Brent's method on the provider's own force law), and each wheelset is
  rolled so that its two wheels carry equal loads (matters for an offset start on coned
  wheels). The remaining imbalance and the start of steady curving decay in a settling phase
  of ``settle_time`` that is simulated but excluded from the outputs.
* Constant speed: the vehicle's simple drivers prescribe the spin of the motor wheelsets
  (``omega = v / r0``, seed 003 Eqs. 7-10); the other wheelsets roll freely.
* Cruise control (``speed_profile``, seed 003 §5): the drivers follow
  ``phi(t) = travel(t) / r0`` with the distance ``travel(t)`` of a
  :class:`~vtihomolog.track.cruise_control.CruiseProfile` (:class:`ProfileTravel`); the
  settling phase runs at the profile's speed at the output start, so the recorded part
  follows the profile from its speed there.

Coupling
--------
The contact is one force provider of the engine's once-per-step (staggered) callback; its
forces are held constant over the step. The implicit integrator puts them into the equilibrium
at the end of the step, so they are evaluated at the state predicted to the end of the step
(:class:`StepPredictor`): evaluated at the start of the step, the one-step lag is a negative
damping of the wheel-on-Hertz-spring modes (k_c dt: the passenger car's wheelsets bounced with
growing amplitude at dt = 1e-4 s, the LRV's hopped on irregular track); the earlier mid-step
prediction left half of it (40 % of the physical damping of the passenger car's 195 Hz
mode remained).

Outputs
-------
A recording force provider (no force) is called once per step after the contact; at the output
rate it samples the track position of the carbody, the contact provider's per-wheel outputs
(wheel loads, contact points, creepages, wheelset displacements relative to the track frame)
and the rotations of the measurement-point bodies. The contact forces (Q, Y, N) are recorded
as their mean over the output period centred on the sample time (``output_averaging``,
default): the per-step forces (constant over each step) are summed over the steps whose
middle lies in ``[t_k - T/2, t_k + T/2)``. This is an anti-aliasing filter (box car,
``|H| = |sinc(f T)|``: 0.98 at 20 Hz, <= 0.11 at 180-220 Hz for T = 5 ms): instantaneous
200 Hz samples fold the wheelset-on-Hertz-spring resonance (100-250 Hz) below 20 Hz, where
the EN 14363 20 Hz low-pass cannot remove it, and made the filtered Q depend on dt
(docs/performance.md section 4). The samples are taken on the time-step grid, so the output
period must be a whole number of steps (:func:`~vtihomolog.definitions.sampling.steps_per_output`,
checked by :class:`RunSettings` before anything is simulated): 5 ms is 20 steps of 2.5e-4 s,
but 16.7 steps of 3e-4 s, whose samples would not be evenly spaced.

Retried engine steps: the engine retries a step whose Newton iteration fails from the same state
with half the step and calls the providers again for every attempt. One
:class:`~vtihomolog.engine.state.StepClock`, registered as the first provider, works out the
start and size of every attempt and whether it repeats a rejected one; the predictor uses the
true step sizes, the window means weigh every accepted step by its length and drop rejected
attempts (before, a retried step's forces were added twice and halved steps counted as full
ones: up to 2.4 kN, 10 % of Q0, in a 5 ms window of the detailed LRV). The counts are in the
metadata (``step_control``). Every
:data:`STOP_CHECK_EVERY` steps it asks the contact for a stop (derailment, penetration,
non-finite loads) and passes it to the engine (``EngineModel.request_stop``). With the
end-of-step contact coupling (:class:`StepPredictor`, default) the contact outputs belong to the
state one time step after the sample time (100 us at dt = 1e-4 s, 2 % of the 200 Hz period). The accelerometer sensors of the engine (global acceleration at the measurement points,
sampled at the same rate) are turned into the body-axes specific force at the end. A run that
stops (derailment, penetration, divergence, solver failure, interruption) keeps everything
recorded up to the stop: its run folder is written with ``complete = false`` and the reason.
Long runs also write a partial run folder (no accelerations yet, ``complete = false``) every
``checkpoint_interval`` seconds of wall time.
"""
from __future__ import annotations

import dataclasses
import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from vtihomolog.definitions.sampling import DEFAULT_OUTPUT_RATE, steps_per_output
from vtihomolog.definitions.track import IrregularitySource, Track
from vtihomolog.definitions.vehicle import BodyKind, Vehicle
from vtihomolog.errors import (DefinitionError, ModelBuildError, SimulationStopped, StopInfo,
                               StopReason)
from vtihomolog.runfolder import (RunFolder, file_sha256, signals_frame, software_versions,
                                  write_run_folder)

#: largest heading change of the covered track from the start heading [rad] (Rxyz wheelset nodes)
MAX_HEADING_CHANGE = math.radians(80.0)
#: default settling time before the outputs start [s]
DEFAULT_SETTLE_TIME = 0.5
#: margin between the vehicle's outer wheelsets and the track ends [m]
END_MARGIN = 1.0
#: extra margin ahead of the leading wheelset at the planned end, per metre of travel [-]: the
#: driven wheelsets roll on their actual rolling radii, not r0, so the vehicle covers up to a
#: few 0.01 % more than speed x time (the simple LRV ran 1 m past its plan on the 3.2 km
#: mountain_3km track at 50 km/h and left the track); 0.5 % is ten times that
END_TRAVEL_FRACTION = 0.005
#: the contact's stop check (derailment, penetration, non-finite loads) runs every this many
#: steps (1 ms at dt = 1e-4 s): it costs more than the contact kernel itself
STOP_CHECK_EVERY = 10
#: default Newton absolute tolerance of a run, on the residual norm [N]: 10 N (the engine's own
#: default is 1e-6 N) halves the Newton iterations per step with a change of the 20 Hz-filtered
#: wheel loads below 0.5 % of Q0 (docs/performance.md section 5; tests/validation/
#: test_run_dt_convergence.py)
DEFAULT_NEWTON_TOLERANCE = 10.0
#: default Newton relative tolerance of a run [-]
DEFAULT_NEWTON_RELATIVE_TOLERANCE = 1e-8

SEGMENT_CODE_DOC = "0 tangent, 1 transition, 2 curve"


# ============================================================================= inputs / results

@dataclass(frozen=True)
class RunSettings:
    """Numerical settings of a run.

    Attributes
    ----------
    dt : float
        Time step [s].
    output_rate : float
        Output (and sensor) sampling rate [Hz], >= 200 (EN 14363).
    settle_time : float
        Simulated time before the outputs start [s].
    spectral_radius : float
        Generalised-alpha spectral radius at infinity [-].
    checkpoint_interval : float
        Wall time between partial run-folder writes [s]; 0 disables them.
    contact_predictor : bool
        Evaluate the wheel-rail contact at the state predicted to the end of each step
        (:class:`StepPredictor`); False evaluates it at the start of the step.
    output_averaging : bool
        Record the contact forces (Q, Y, N) as their mean over the output period centred on
        the sample time (anti-aliasing, module docstring "Outputs"); False samples them.
    newton_tolerance : float
        Newton absolute tolerance of the engine on the residual norm [N]
        (:class:`~vtihomolog.engine.EngineOptions` ``newton_absolute_tolerance``).
    newton_relative_tolerance : float
        Newton tolerance relative to the initial residual of a step [-].
    track_probes : tuple of float
        Flexible track only: track coordinates [m] where the force time series of the nearest
        rail pads (both rails) and the displacement and acceleration of the support layer
        (sleeper, slab) are recorded while the window covers them (``track_pad_series`` and
        ``track_probes`` tables of the run folder). Empty: none.
    track_coupling : CouplingOptions or None
        Flexible track only: window lengths, absorbing zone, substeps, lateral model, backend
        (:class:`vtihomolog.track.flexible.coupling.CouplingOptions`); None: its defaults. The
        run sets ``history_every`` (output rate), ``contact_time`` (from ``contact_predictor``)
        and the probe coordinates itself.
    """

    dt: float = 1e-4
    output_rate: float = DEFAULT_OUTPUT_RATE
    settle_time: float = DEFAULT_SETTLE_TIME
    spectral_radius: float = 0.8
    checkpoint_interval: float = 120.0
    contact_predictor: bool = True
    output_averaging: bool = True
    newton_tolerance: float = DEFAULT_NEWTON_TOLERANCE
    newton_relative_tolerance: float = DEFAULT_NEWTON_RELATIVE_TOLERANCE
    track_probes: tuple = ()
    track_coupling: object | None = None

    def __post_init__(self):
        probes = tuple(self.track_probes)
        if not all(isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)
                   and math.isfinite(float(x)) for x in probes):
            raise DefinitionError(f"track_probes must be track coordinates in m, got {probes!r}")
        object.__setattr__(self, "track_probes", tuple(float(x) for x in probes))
        if not (self.newton_tolerance > 0 and self.newton_relative_tolerance > 0):
            raise DefinitionError(f"Newton tolerances must be > 0, got {self.newton_tolerance!r} N "
                                  f"and {self.newton_relative_tolerance!r}")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise DefinitionError(f"dt must be > 0 s, got {self.dt!r}")
        if not self.output_rate >= 200.0:
            raise DefinitionError(f"output_rate must be >= 200 Hz (EN 14363), got {self.output_rate!r}")
        steps_per_output(self.dt, self.output_rate)   # a whole number of steps per sample
        if not self.settle_time >= 0:
            raise DefinitionError(f"settle_time must be >= 0 s, got {self.settle_time!r}")


class ProfileTravel:
    """Distance run by the vehicle under a cruise-control profile, as the driver needs it.

    Engine time ``t`` starts with the settling phase of ``settle`` seconds, run at the
    profile speed ``v0 = v(s_start)``; after it the reference point follows the profile from
    ``s_start`` (profile time ``tau0 = t(s_start)``):

    ``travel(t) = v0 t`` for ``t <= settle``, else ``v0 settle + S(tau0 + t - settle) - s_start``

    with ``S(tau)`` the profile position (constant acceleration per cell, held at the last
    speed beyond its end). ``travel`` and its rate are continuous at ``settle`` (``S(tau0) =
    s_start``, ``dS/dtau = v0``).

    Parameters
    ----------
    profile : vtihomolog.track.cruise_control.CruiseProfile
    start : float
        Track coordinate of the reference point when the outputs start [m], inside the profile.
    settle : float
        Settling time before the outputs [s], >= 0.
    """

    def __init__(self, profile, start: float, settle: float):
        s = np.asarray(profile.s, float)
        if not (s[0] - 1e-9 <= start <= s[-1] + 1e-9):
            raise DefinitionError(f"start s = {start:g} m is outside the speed profile "
                                  f"[{s[0]:g}, {s[-1]:g}] m")
        self.profile = profile
        self.start = float(start)
        self.settle = float(settle)
        self._s = s.tolist()
        self._v = np.asarray(profile.speed, float).tolist()
        self._a = np.asarray(profile.acceleration, float).tolist()
        self._t = np.asarray(profile.time, float).tolist()
        self.tau0 = self.profile_time(self.start)
        self.v0 = float(profile.speed_at(self.start))
        if not self.v0 > 0:
            raise DefinitionError(f"the speed profile is at rest at the start s = {start:g} m")

    def profile_time(self, s: float) -> float:
        """Profile time at track coordinate ``s`` [s] (beyond the end: at the last speed)."""
        import bisect
        if s >= self._s[-1]:
            return self._t[-1] + (s - self._s[-1]) / self._v[-1]
        i = min(max(bisect.bisect_right(self._s, s) - 1, 0), len(self._s) - 2)
        ds, v, a = s - self._s[i], self._v[i], self._a[i]
        vs = math.sqrt(max(v * v + 2.0 * a * ds, 0.0))
        # ds = v tau + a tau^2 / 2  ->  tau = 2 ds / (v + v(s)) (no cancellation for a -> 0)
        return self._t[i] + (2.0 * ds / (v + vs) if v + vs > 0 else 0.0)

    def _state(self, tau: float) -> tuple[float, float]:
        import bisect
        t = self._t
        if tau >= t[-1]:
            return self._s[-1] + self._v[-1] * (tau - t[-1]), self._v[-1]
        i = min(max(bisect.bisect_right(t, tau) - 1, 0), len(t) - 2)
        h = tau - t[i]
        return self._s[i] + self._v[i] * h + 0.5 * self._a[i] * h * h, self._v[i] + self._a[i] * h

    def travel(self, t: float) -> float:
        """Distance run since ``t = 0`` [m]."""
        if t <= self.settle:
            return self.v0 * t
        return self.v0 * self.settle + self._state(self.tau0 + t - self.settle)[0] - self.start

    def rate(self, t: float) -> float:
        """Running speed ``d travel / dt`` [m/s]."""
        if t <= self.settle:
            return self.v0
        return self._state(self.tau0 + t - self.settle)[1]

    def recorded_duration(self, distance: float) -> float:
        """Time to run ``distance`` [m] from the output start [s]."""
        return self.profile_time(self.start + distance) - self.tau0

    def recorded_distance(self, duration: float) -> float:
        """Distance run in ``duration`` [s] from the output start [m]."""
        return self._state(self.tau0 + duration)[0] - self.start


@dataclass(frozen=True)
class RunCase:
    """Everything that defines one run (frozen; the inputs of :func:`run_case`).

    Attributes
    ----------
    vehicle : Vehicle
    track : Track
        As loaded (before the rigid move to the origin).
    speed : float
        Constant running speed [m/s], > 0.
    distance : float
        Recorded distance travelled by the vehicle reference point [m].
    start : float
        Track coordinate of the vehicle reference point when the outputs start [m].
    settings : RunSettings
    contact : object
        Contact settings (:class:`vtihomolog.contact.wheel_rail.ContactSettings`).
    seed : int or None
        Irregularity seed used (None: none or measured).
    initial_lateral_offset : float
        Lateral offset of every wheelset at the start, track frame, positive left [m].
    speed_profile : CruiseProfile or None
        Variable speed along the track (cruise control); ``speed`` is then its speed at
        ``start`` (the settling speed). None: constant ``speed``.
    """

    vehicle: Vehicle
    track: Track
    speed: float
    distance: float
    start: float
    settings: RunSettings
    contact: object
    seed: int | None = None
    initial_lateral_offset: float = 0.0
    speed_profile: object | None = None

    @property
    def duration(self) -> float:
        """Recorded duration [s]."""
        if self.speed_profile is not None:
            return ProfileTravel(self.speed_profile, self.start, self.settings.settle_time
                                 ).recorded_duration(self.distance)
        return self.distance / self.speed


@dataclass
class RunResult:
    """What :func:`run_case` returns.

    Attributes
    ----------
    success : bool
        True if the run reached its end.
    message : str
    stop : StopInfo or None
        Why and where it stopped early.
    folder : pathlib.Path or None
        The run folder written (None if no ``out_dir`` was given).
    run : RunFolder
        Signals, metadata, events, status in memory.
    wall_time : float
        Wall time of the integration [s].
    simulated_time : float
        Simulated time including the settling phase [s].
    solver : dict
        Solver figures: ``steps`` (simulated time / dt, as the engine reports it),
        ``newton_iterations``, ``jacobian_updates`` (absent if the engine returned nothing),
        ``cpu_time`` (CPU time of the process over the integration [s]; the engine and its
        callbacks run in this one thread, so on an idle machine it is close to the wall time),
        and from the run's step clock ``attempts`` (pre-step calls), ``accepted_steps``,
        ``retried_steps`` (attempts the engine rejected and retried with half the step) and
        ``halved_steps`` (accepted steps shorter than dt) [-]; the same with times in the
        metadata's ``step_control``.
    """

    success: bool
    message: str
    stop: StopInfo | None
    folder: Path | None
    run: RunFolder
    wall_time: float
    simulated_time: float
    solver: dict = field(default_factory=dict)

    @property
    def real_time_factor(self) -> float:
        """Wall time per simulated time [-]."""
        return self.wall_time / self.simulated_time if self.simulated_time > 0 else float("nan")

    def to_pandas(self):
        """The signals (:class:`pandas.DataFrame`, index ``time [s]``)."""
        return self.run.signals

    @property
    def metadata(self) -> dict:
        return self.run.metadata


# ============================================================================= geometry helpers

def reference_body(vehicle: Vehicle) -> int:
    """Index of the vehicle reference body: the carbody, else the heaviest body."""
    for i, b in enumerate(vehicle.bodies):
        if b.kind is BodyKind.CARBODY:
            return i
    return int(np.argmax([b.mass for b in vehicle.bodies]))


def wheelset_indices(vehicle: Vehicle) -> list[int]:
    """Body indices of the wheelsets with wheel data, leading (largest x) first."""
    names = [w.wheelset for w in vehicle.wheelsets]
    idx = [i for i, b in enumerate(vehicle.bodies) if b.name in names] if names else \
        [i for i, b in enumerate(vehicle.bodies) if b.kind is BodyKind.WHEELSET]
    return sorted(idx, key=lambda i: -vehicle.bodies[i].position[0])


def bogie_masses(vehicle: Vehicle) -> dict[str, float]:
    """Mass per bogie frame: the frame plus the wheelsets and axleboxes nearest to it in x [kg].

    Notes
    -----
    Wheelsets and axleboxes are assigned to the bogie frame with the closest longitudinal
    position (a bogie carries the wheelsets under it); EN 14363 uses this bogie mass in the
    limit of the bogie-frame lateral acceleration.
    """
    frames = [b for b in vehicle.bodies if b.kind is BodyKind.BOGIE_FRAME]
    out = {b.name: float(b.mass) for b in frames}
    if not frames:
        return out
    fx = np.array([b.position[0] for b in frames])
    for b in vehicle.bodies:
        if b.kind in (BodyKind.WHEELSET, BodyKind.AXLEBOX):
            k = int(np.argmin(np.abs(fx - b.position[0])))
            out[frames[k].name] += float(b.mass)
    return out


def flange_angle(profile_name: str) -> float:
    """Largest slope angle of the flange flank of a wheel profile (Nadal's flange angle) [rad].

    The flank is the part of the profile between the flange tip (its lowest point) and the
    tape line; the back of the flange is excluded. 0 for a profile without flange.
    """
    from vtihomolog.profiles.readers import load_profile
    from vtihomolog.profiles.profile import ProfileKind
    p = load_profile(profile_name, kind=ProfileKind.WHEEL)
    y, z = np.asarray(p.y, float), np.asarray(p.z, float)
    k = int(np.argmin(z))
    lo, hi = sorted((y[k], 0.0))
    m = (y >= lo) & (y <= hi)
    if m.sum() < 2 or y[k] == 0.0:
        return 0.0
    yy, zz = y[m], z[m]
    slope = np.abs(np.diff(zz) / np.diff(yy))
    slope = slope[np.isfinite(slope)]
    return float(np.arctan(slope.max())) if slope.size else 0.0


def check_heading(track: Track, s_start: float, s_lo: float, s_hi: float) -> None:
    """Refuse a covered track range whose heading leaves +-80 deg of the start heading.

    Parameters
    ----------
    track : Track
    s_start : float
        Track coordinate whose heading is the engine frame's x axis [m].
    s_lo, s_hi : float
        Covered range of track coordinates [m].

    Raises
    ------
    DefinitionError
        With the coordinate where the limit is exceeded.
    """
    from vtihomolog.track.alignment import track_frame
    s = np.linspace(s_lo, s_hi, max(2, int((s_hi - s_lo) / 0.5) + 1))
    f = track_frame(track, s)
    psi0 = float(track_frame(track, np.array([s_start])).heading[0])
    d = np.abs(f.heading - psi0)
    if np.any(d > MAX_HEADING_CHANGE):
        k = int(np.argmax(d > MAX_HEADING_CHANGE))
        raise DefinitionError(
            f"the track heading turns by {math.degrees(d[k]):.1f} deg at s = {s[k]:.1f} m, more than "
            f"{math.degrees(MAX_HEADING_CHANGE):.0f} deg from the start heading; the wheelsets' "
            "Tait-Bryan (Rxyz) nodes are singular at 90 deg: split the run into shorter ones",
            track.source_file or None)


def wheelset_groups(vehicle: Vehicle) -> dict[int, list[int]]:
    """Each wheelset body index -> itself and the axleboxes that ride on it.

    An axlebox belongs to the wheelset closest to it in x (within 0.5 m); the group moves as one
    rigid body when a wheelset is offset or rolled at the start (the bearings are joints).
    """
    ws = wheelset_indices(vehicle)
    groups = {i: [i] for i in ws}
    if not ws:
        return groups
    xw = np.array([vehicle.bodies[i].position[0] for i in ws])
    for j, b in enumerate(vehicle.bodies):
        if b.kind is BodyKind.AXLEBOX:
            k = int(np.argmin(np.abs(xw - b.position[0])))
            if abs(xw[k] - b.position[0]) < 0.5:
                groups[ws[k]].append(j)
    return groups


def supporting_bodies(vehicle: Vehicle) -> dict[int, list[int]]:
    """Bogie frame -> its wheelsets, carbody -> its bogie frames (body indices).

    A wheelset belongs to the bogie frame closest to it in x; a carbody rests on all bogie
    frames (on the wheelsets if it has no bogie).
    """
    ws = wheelset_indices(vehicle)
    frames = [i for i, b in enumerate(vehicle.bodies) if b.kind is BodyKind.BOGIE_FRAME]
    out: dict[int, list[int]] = {i: [] for i in frames}
    if frames:
        fx = np.array([vehicle.bodies[i].position[0] for i in frames])
        for w in ws:
            out[frames[int(np.argmin(np.abs(fx - vehicle.bodies[w].position[0])))]].append(w)
    for i, b in enumerate(vehicle.bodies):
        if b.kind is BodyKind.CARBODY:
            out[i] = list(frames) if frames else list(ws)
    return out


def _chord_placement(vehicle: Vehicle, f, base: np.ndarray, Rt: np.ndarray) -> None:
    """Put bogie frames and carbodies on the chord of their supports (in place).

    On a curve the wheelsets sit on the centre line, a bogie frame on the chord between its
    wheelsets and the carbody on the chord between its bogies (the versine of a 10 m bogie
    distance in R 300 m is 42 mm); ``base`` and the heading in ``Rt`` of those bodies are
    replaced by the chord point at the body's x and the chord direction. Cant and gradient stay
    those of the body's own track coordinate.
    """
    x = np.array([b.position[0] for b in vehicle.bodies])
    sup = supporting_bodies(vehicle)
    order = [i for i in sup if vehicle.bodies[i].kind is BodyKind.BOGIE_FRAME] + \
            [i for i in sup if vehicle.bodies[i].kind is BodyKind.CARBODY]
    for i in order:
        members = sup[i]
        if len(members) < 2:
            continue
        front = max(members, key=lambda j: x[j])
        rear = min(members, key=lambda j: x[j])
        if x[front] - x[rear] < 1e-6:
            continue
        d = base[front] - base[rear]
        lam = (x[i] - x[rear]) / (x[front] - x[rear])
        base[i] = base[rear] + lam * d
        psi = math.atan2(d[1], d[0])
        cps, sps = math.cos(psi), math.sin(psi)
        th = float(np.arctan(f.gradient[i]))
        ph = float(f.cant_angle[i])
        cth, sth, cph, sph = math.cos(th), math.sin(th), math.cos(ph), math.sin(ph)
        Rt[i] = np.array([[cps * cth, -sps * cph - cps * sth * sph, sps * sph - cps * sth * cph],
                          [sps * cth, cps * cph - sps * sth * sph, -cps * sph - sps * sth * cph],
                          [sth, cth * sph, cth * cph]])


def _rx(phi: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


class RailPlacement(dict):
    """Result of :func:`place_on_rails`: wheelset body index -> roll angle [rad] (a dict), plus
    the wheelset lifts.

    A plain dict of rolls as before, so ``initial_state(..., roll=placement)`` places every
    wheelset on its own rails without further arguments.

    Attributes
    ----------
    lift : dict
        Wheelset body index -> vertical offset of the wheelset and its axleboxes along its track
        normal, positive up, relative to the common lowering ``dz`` [m].
    """

    def __init__(self, roll=(), lift=None):
        super().__init__(roll)
        self.lift = {int(k): float(v) for k, v in dict(lift or {}).items()}


def _follow_supports(vehicle: Vehicle, local: np.ndarray, Rl: np.ndarray, lift: dict,
                     roll: dict) -> None:
    """Move bogie frames and carbodies with the lifts and rolls of their supports (in place).

    ``local`` (B, 3) is each body's position in its own track frame, ``Rl`` (B, 3, 3) its axes
    relative to that frame; the wheelsets' rows already hold their lift and roll. A body
    resting on supports (bogie frame on its wheelsets, carbody on its bogie frames,
    :func:`supporting_bodies`) is moved rigidly about the point ``q`` of the line through its
    front and rear support centres at its own x: ``q`` moves by the displacement of the
    support centres interpolated linearly in x, the body rolls by the interpolated roll of the
    supports and pitches by the slope of the line through their vertical displacements. The
    body points next to a support centre then move as that support does (a bogie frame rolls
    and pitches about the axle height, so the axlebox guides keep their position), and the
    axleboxes turn with their frame's pitch about their axle (the bearing axis). The suspension
    keeps the preload of the reference configuration up to the twist between two supports
    rolled differently and, between a carbody and its frames, the difference of their pitches.
    Frames are done before the carbodies, which rest on the frames' centres as moved.
    """
    if not any(lift.get(w, 0.0) or roll.get(w, 0.0) for w in set(lift) | set(roll)):
        return
    ref = np.array([b.position for b in vehicle.bodies], float)
    groups = wheelset_groups(vehicle)
    disp = {int(w): np.array([0.0, 0.0, float(lift.get(w, 0.0))]) for w in groups}
    ph = {int(w): float(roll.get(w, 0.0)) for w in groups}
    sup = supporting_bodies(vehicle)
    order = [i for i in sup if vehicle.bodies[i].kind is BodyKind.BOGIE_FRAME] + \
            [i for i in sup if vehicle.bodies[i].kind is BodyKind.CARBODY]
    for i in order:
        members = [j for j in sup[i] if j in disp]
        if not members:
            continue
        front = max(members, key=lambda j: ref[j, 0])
        rear = min(members, key=lambda j: ref[j, 0])
        span = ref[front, 0] - ref[rear, 0]
        lam = (ref[i, 0] - ref[rear, 0]) / span if span >= 1e-6 else 1.0
        d_q = disp[rear] + lam * (disp[front] - disp[rear])
        phi = ph[rear] + lam * (ph[front] - ph[rear])
        slope = (disp[front][2] - disp[rear][2]) / span if span >= 1e-6 else 0.0
        # q: support line at the body's x (track-frame lateral and vertical of the supports)
        a_q = ref[rear, 1:] + lam * (ref[front, 1:] - ref[rear, 1:])
        lever = np.array([0.0, ref[i, 1] - a_q[0], ref[i, 2] - a_q[1]])
        # nose up for a higher front support: a point dx ahead rises by slope * dx
        Ri = _ry(-math.atan(slope)) @ _rx(phi)
        d_i = d_q + Ri @ lever - lever
        local[i] += d_i
        Rl[i] = Ri
        disp[i], ph[i] = d_i, phi
        if vehicle.bodies[i].kind is BodyKind.BOGIE_FRAME and slope != 0.0:
            # the axleboxes turn with the frame about their axle (the bearing's axis), so the
            # primary elements between frame and axlebox keep their geometry
            Ry = _ry(-math.atan(slope))
            for w in members:
                for j in groups.get(w, [w])[1:]:
                    turn = Rl[w] @ Ry @ Rl[w].T
                    local[j] = local[w] + turn @ (local[j] - local[w])
                    Rl[j] = Rl[w] @ Ry


def initial_state(vehicle: Vehicle, track: Track, s_origin: float, speed: float, dz: float = 0.0,
                  lateral_offset: float = 0.0, frame_origin=None, frame_rotation=None,
                  roll: dict | None = None, lift: dict | None = None):
    """Global pose and velocities of every body placed on the track.

    Parameters
    ----------
    vehicle : Vehicle
    track : Track
    s_origin : float
        Track coordinate of the vehicle-frame origin [m].
    speed : float
        Forward speed [m/s].
    dz : float
        Rigid lowering of the whole vehicle along the track normal [m].
    lateral_offset : float
        Lateral offset of every wheelset (with its axleboxes) in the track frame [m].
    frame_origin, frame_rotation : ndarray or None
        Engine frame in the alignment frame (:func:`engine_frame`); None returns alignment axes.
    roll : dict or None
        Wheelset body index -> roll angle of the wheelset and its axleboxes about the wheelset
        centre, relative to the track frame (positive lifts the left wheel) [rad]. A
        :class:`RailPlacement` (from :func:`place_on_rails`) also carries the lifts.
    lift : dict or None
        Wheelset body index -> vertical offset of the wheelset and its axleboxes along its track
        normal, positive up, on top of ``-dz`` [m]; None takes ``roll.lift`` if ``roll`` is a
        :class:`RailPlacement`, else no lift.

    Returns
    -------
    position, rotation, velocity, angular_velocity : ndarray
        Shapes (B, 3), (B, 3, 3) (vehicle-aligned body axes -> global), (B, 3), (B, 3), in the
        engine frame if given [m], [-], [m/s], [rad/s].

    Notes
    -----
    Each body sits in the track frame at its own coordinate ``s_b = s_origin + x_b``: position
    ``c(s_b) + R(s_b) (0, y_b, z_b - dz)``, axes ``R(s_b)`` (heading, cant, gradient), velocity
    ``v t(s_b)``, angular velocity ``v kappa(s_b)`` about the vertical plus, for wheelsets, the
    rolling spin ``v / r0`` about the axle. A wheelset and its axleboxes are raised by their
    ``lift`` and rolled by their ``roll`` about the (raised) wheelset centre; bogie frames and
    carbodies follow their supports (:func:`_follow_supports`: a rigid motion about the line
    of the support centres, with the offset, roll and pitch interpolated from the supports,
    which keeps the suspension at its reference preload). With no lift and no roll the bodies
    sit exactly as described first.
    """
    from vtihomolog.track.alignment import track_frame
    B = len(vehicle.bodies)
    p_ref = np.array([b.position for b in vehicle.bodies], float)
    s_b = s_origin + p_ref[:, 0]
    f = track_frame(track, s_b)
    Rt = f.rotation()                                  # (B, 3, 3) track -> global
    base = f.position.copy()                           # rail-top centre-line point of each body
    _chord_placement(vehicle, f, base, Rt)
    local = np.column_stack([np.zeros(B), p_ref[:, 1], p_ref[:, 2] - dz])
    Rl = np.repeat(np.eye(3)[None], B, axis=0)         # body axes relative to the track frame
    groups = wheelset_groups(vehicle)
    if lift is None:
        lift = getattr(roll, "lift", None)
    lift = {int(k): float(v) for k, v in dict(lift or {}).items()}
    roll = {int(k): float(v) for k, v in dict(roll or {}).items()}
    for w, members in groups.items():
        up = np.array([0.0, 0.0, lift.get(w, 0.0)])
        c = local[w] + up
        Rw = _rx(roll.get(w, 0.0))
        for j in members:
            local[j] = c + Rw @ (local[j] + up - c)
            Rl[j] = Rw
            local[j, 1] += lateral_offset
    _follow_supports(vehicle, local, Rl, lift, roll)
    pos = base + np.einsum("bij,bj->bi", Rt, local)
    R = Rt @ Rl
    vel = speed * Rt[:, :, 0]
    omega = np.zeros((B, 3))
    omega[:, 2] = speed * f.curvature                  # yaw rate of the track frame
    for w in groups:
        name = vehicle.bodies[w].name
        r0 = vehicle.wheelset_data(name).nominal_radius
        omega[w] += (speed / r0) * R[w, :, 1]
    if frame_origin is not None:
        Rg = np.asarray(frame_rotation, float)
        pos = (pos - np.asarray(frame_origin, float)) @ Rg
        R = np.einsum("ji,bjk->bik", Rg, R)
        vel = vel @ Rg
        omega = omega @ Rg
    return pos, np.ascontiguousarray(R), vel, omega


def engine_frame(track: Track, origin_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Origin and rotation of the engine's global frame in the alignment frame.

    The engine frame is the alignment frame moved to the centre-line point at ``origin_s`` and
    turned by the heading there (not by cant or gradient), the mapping of
    :class:`vtihomolog.contact.wheel_rail.WheelRailContact`.

    Returns
    -------
    origin : ndarray (3,) [m]
    rotation : ndarray (3, 3)
        Engine axes -> alignment axes [-].
    """
    from vtihomolog.track.alignment import track_frame
    f = track_frame(track, np.array([origin_s]))
    c, s = math.cos(float(f.heading[0])), math.sin(float(f.heading[0]))
    return (np.array([f.x[0], f.y[0], f.z[0]]),
            np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))


# ============================================================================= coupling

def rotation_increment(omega: np.ndarray, h: float) -> np.ndarray:
    """Rotation matrices of a constant angular velocity over a time ``h`` (Rodrigues).

    Parameters
    ----------
    omega : ndarray, shape (N, 3)
        Angular velocities, global axes [rad/s].
    h : float
        Time [s].

    Returns
    -------
    ndarray, shape (N, 3, 3)
        ``exp(h [omega]x)`` [-].
    """
    w = np.asarray(omega, float)
    n = w.shape[0]
    nw = np.sqrt(np.einsum("ni,ni->n", w, w))
    th = nw * h
    small = th < 1e-6
    safe = np.where(small, 1.0, nw)
    # exp(h W) = I + (sin th / |w|) W + ((1 - cos th) / |w|^2) W^2, W = [omega]x; series below
    # 1e-6 rad (relative error of the series < 1e-13)
    ca = np.where(small, h * (1.0 - th * th / 6.0), np.sin(th) / safe)
    cb = np.where(small, h * h * (0.5 - th * th / 24.0), (1.0 - np.cos(th)) / (safe * safe))
    K = np.zeros((n, 9))
    K[:, _SKEW_SLOTS] = w[:, _SKEW_COMPONENTS] * _SKEW_SIGNS
    K = K.reshape(n, 3, 3)
    return _EYE3 + ca[:, None, None] * K + cb[:, None, None] * (K @ K)


_SKEW_SLOTS = np.array([1, 2, 3, 5, 6, 7])
_SKEW_COMPONENTS = np.array([2, 1, 2, 0, 1, 0])
_SKEW_SIGNS = np.array([-1.0, 1.0, 1.0, -1.0, -1.0, 1.0])
_EYE3 = np.eye(3)[None]


class StepPredictor:
    """Evaluate a force provider at the state predicted to ``t_n + fraction * dt``.

    The engine's staggered coupling calls the providers once per step with the state at the
    start of the step ``t_n`` and holds their forces constant over the step. The implicit
    generalised-alpha integrator puts that force into the equilibrium at the END of the step
    (the residual of ``q_{n+1}``), so a force sampled at ``t_n + theta dt`` lags the integrator's
    own force sampling by ``(1 - theta) dt``. For the stiff wheel-on-Hertz-spring modes this lag
    is a negative damping ``k_c (1 - theta) dt`` (``k_c`` the contact stiffness acting on the
    mode): the passenger car (1780 kg wheelsets, 2 x 1.34e9 N/m linearised Hertz stiffness at
    Q0 = 74 kN, 195 Hz) grows at +13 1/s (+19 1/s for the wheelset alone) with ``theta = 0`` at
    dt = 1e-4 s, keeps 40 % of the physical decay rate with ``theta = 1/2``, and decays at the
    physical rate
    ``c / (2 m)`` with ``theta = 1`` (default; ``tests/unit/test_contact_stability.py``).

    Parameters
    ----------
    provider : ForceProvider
        The provider to wrap (its ``bodies`` are the only ones predicted).
    dt : float
        Time step [s].
    fraction : float
        Prediction horizon theta as a fraction of the step [-], in [0, 1.5]; 1 (default) predicts
        to the end of the step, which removes the lag to first order.
    clock : vtihomolog.engine.state.StepClock or None
        The run's step clock (registered before this provider): the horizon is then
        ``fraction`` times the size of the ATTEMPTED step and the acceleration is the backward
        difference over the last ACCEPTED step, so halved and retried engine steps are predicted
        right. None: every call is taken as a new step of ``dt`` (once-per-step callers that
        never retry, e.g. tests).

    Notes
    -----
    With ``H = fraction * h_n`` (``h_n`` the size of the attempted step; ``dt`` without a clock)
    and the accelerations estimated by the backward difference of the velocities at the start
    of the last two accepted steps (``a = (v_n - v_{n-1}) / h_{n-1}``, zero on the first call;
    a retried attempt starts from the same ``v_n`` and keeps ``v_{n-1}``):
    ``x = x_n + v_n H + a H^2 / 2``, ``v = v_n + a H``, ``R = exp(H [omega_n + alpha H / 2]x) R_n``,
    ``omega = omega_n + alpha H``. Prediction of the interface state in partitioned (staggered)
    time integration: Felippa C.A., Park K.C., Farhat C. (2001) Partitioned analysis of coupled
    mechanical systems, Comput. Methods Appl. Mech. Engrg. 190, 3247-3270 (section on staggered
    solution procedures and predictors). The generalised-alpha method (force evaluated with
    ``q_{n+1}``): Arnold M., Brüls O. (2007) Convergence of the generalized-alpha scheme for
    constrained mechanical systems, Multibody Syst. Dyn. 18, 185-202. The lag ``(1 - theta) dt``
    was derived for the staggered force in that scheme and confirmed numerically (Exudyn 1.13.6,
    rho_inf = 0.6-1: decay rates +19.5 / -18.9 / -57.4 1/s for theta = 0 / 0.5 / 1 against the
    exact -56.2 1/s of a 1780 kg mass on 2.69e9 N/m and 2e5 N s/m at dt = 1e-4 s).
    Valid only for once-per-step calls (``ForceCoupling.PRE_STEP``).
    """

    def __init__(self, provider, dt: float, fraction: float = 1.0, clock=None):
        if not (dt > 0 and math.isfinite(dt)):
            raise DefinitionError(f"dt must be > 0 s, got {dt!r}")
        if not (0.0 <= fraction <= 1.5):
            raise DefinitionError(f"prediction fraction must be in [0, 1.5], got {fraction!r}")
        self.provider = provider
        self.bodies = np.asarray(provider.bodies, int)
        self.dt = float(dt)
        self.fraction = float(fraction)
        self.h = self.fraction * float(dt)
        self.clock = clock
        self._prev_v = None
        self._prev_w = None
        self._last_v = None
        self._last_w = None
        self._buf = None
        self._kernel = None
        self.use_numba = True

    def _horizon(self) -> tuple[float, float, bool]:
        """``(H, c, shift)``: prediction horizon [s], coefficient of ``v_n - v_{n-1}`` in the
        predicted velocity [-] and whether the start state is new (the previous call's step
        was accepted)."""
        ck = self.clock
        if ck is None:
            return self.h, self.fraction, True
        hh = self.fraction * ck.step_size
        # a = (v_n - v_{n-1}) / h_{n-1} with the true size of the last accepted step
        c = hh / ck.last_step if ck.last_step > 0.0 else 0.0
        return hh, c, not ck.is_retry

    def predict(self, state):
        """The predicted state of the provider's bodies (other rows of the returned arrays are
        not kept up to date; the returned object is reused by the next call)."""
        i = self.bodies
        if self._buf is None:
            self._buf = type(state)(state.time, state.position.copy(), state.rotation.copy(),
                                    state.velocity.copy(), state.angular_velocity.copy())
            self._prev_v = state.velocity[i].copy()
            self._prev_w = state.angular_velocity[i].copy()
            self._last_v = self._prev_v.copy()
            self._last_w = self._prev_w.copy()
            self._kernel = _predict_kernel() if self.use_numba else None
        h, th, shift = self._horizon()
        b = self._buf
        b.time = state.time
        if self._kernel is not None:
            self._kernel(i, state.position, state.rotation, state.velocity, state.angular_velocity,
                         self._prev_v, self._prev_w, self._last_v, self._last_w, shift, h, th,
                         b.position, b.rotation, b.velocity, b.angular_velocity)
            return b
        v, w = state.velocity[i], state.angular_velocity[i]
        if shift:
            # a new start state: the previous call's start state becomes v_{n-1}; a retried
            # step keeps both (its start state is the rejected attempt's)
            self._prev_v[:] = self._last_v
            self._prev_w[:] = self._last_w
            self._last_v[:] = v
            self._last_w[:] = w
        # a = (v_n - v_{n-1}) / h_{n-1}: the predicted velocity v_n + a H = v_n + c (v_n - v_{n-1})
        vp = v + th * (v - self._prev_v)
        wp = w + th * (w - self._prev_w)
        b.position[i] = state.position[i] + (0.5 * h) * (v + vp)    # x + v H + a H^2 / 2
        b.rotation[i] = rotation_increment(0.5 * (w + wp), h) @ state.rotation[i]
        b.velocity[i] = vp
        b.angular_velocity[i] = wp
        return b

    def compute(self, t: float, state):
        if self.clock is not None and self.clock.time != t:
            raise ModelBuildError("the step clock was not advanced for this call: register the "
                                  "StepClock as the first force provider")
        return self.provider.compute(t, self.predict(state))


class MidStepPredictor(StepPredictor):
    """:class:`StepPredictor` to the middle of the step (``fraction = 0.5``).

    The former default of the run coupling, kept for comparison: it leaves half a step of lag
    against the integrator's end-of-step force sampling (see :class:`StepPredictor`).

    Parameters
    ----------
    provider : ForceProvider
    dt : float
        Time step [s].
    """

    def __init__(self, provider, dt: float):
        super().__init__(provider, dt, fraction=0.5)


_KERNEL_CACHE: list = []


def _predict_kernel():
    """The compiled form of :meth:`StepPredictor.predict` (same formulas, numba), or None
    when numba is not importable (the numpy path is used then)."""
    if _KERNEL_CACHE:
        return _KERNEL_CACHE[0]
    try:
        from numba import njit
    except ImportError:  # pragma: no cover - numba is a dependency
        _KERNEL_CACHE.append(None)
        return None

    @njit(cache=True)
    def kernel(idx, pos, rot, vel, om, prev_v, prev_w, last_v, last_w, shift, h, th, out_pos,
               out_rot, out_vel, out_om):
        for k in range(idx.size):
            b = idx[k]
            wm = np.empty(3)
            for j in range(3):
                if shift:
                    prev_v[k, j] = last_v[k, j]
                    prev_w[k, j] = last_w[k, j]
                    last_v[k, j] = vel[b, j]
                    last_w[k, j] = om[b, j]
                vp = vel[b, j] + th * (vel[b, j] - prev_v[k, j])
                wp = om[b, j] + th * (om[b, j] - prev_w[k, j])
                out_pos[b, j] = pos[b, j] + 0.5 * h * (vel[b, j] + vp)
                wm[j] = 0.5 * (om[b, j] + wp)
                out_vel[b, j] = vp
                out_om[b, j] = wp
            nw = math.sqrt(wm[0] * wm[0] + wm[1] * wm[1] + wm[2] * wm[2])
            th_r = nw * h
            if th_r < 1e-6:
                ca = h * (1.0 - th_r * th_r / 6.0)
                cb = h * h * (0.5 - th_r * th_r / 24.0)
            else:
                ca = math.sin(th_r) / nw
                cb = (1.0 - math.cos(th_r)) / (nw * nw)
            K = np.zeros((3, 3))
            K[0, 1], K[0, 2], K[1, 0] = -wm[2], wm[1], wm[2]
            K[1, 2], K[2, 0], K[2, 1] = -wm[0], -wm[1], wm[0]
            E = np.eye(3) + ca * K + cb * (K @ K)
            for r in range(3):
                for c in range(3):
                    acc = 0.0
                    for m in range(3):
                        acc += E[r, m] * rot[b, m, c]
                    out_rot[b, r, c] = acc

    _KERNEL_CACHE.append(kernel)
    return kernel


# ============================================================================= recording

class OutputWindowMean:
    """Time-weighted means of a per-step signal over output windows centred on the sample times.

    The value passed for the step ``[tt, tt + h)`` is taken as constant over that step (the
    staggered coupling holds the contact forces constant over a step); window ``k`` is
    ``[t_k - T/2, t_k + T/2)``, ``t_k = t_start + k T``, and its mean is
    ``sum_i w_ik F_i / sum_i w_ik`` with ``w_ik`` the length of the overlap of step ``i`` with the
    window [s]: the exact mean of the piecewise-constant signal over the window. On the plain
    ``n dt`` grid (window edges on the grid) a step lies in the window that holds its middle and
    every step weighs ``dt``, the plain mean of the steps. Steps before ``t_start - T/2`` are
    ignored.

    Retried engine steps: the engine may reject an attempted step (Newton failure) and attempt
    it again from the same start with half the size. The last value added is held back until
    the next :meth:`add` commits it; :meth:`retract` drops it (the attempt was rejected), so a
    rejected attempt contributes nothing and a halved step weighs its own length.

    Parameters
    ----------
    t_start : float
        Time of sample 0 [s].
    period : float
        Output period T [s].
    dt : float
        Nominal time step [s]: the step length of :meth:`add` calls that give none.

    Notes
    -----
    The window mean is a box-car (moving-average) anti-aliasing filter applied before the
    decimation to the output rate, ``|H(f)| = |sin(pi f T) / (pi f T)|``: it has zeros at the
    multiples of the output rate, the frequencies that alias to 0 Hz (sampling-rate reduction
    by an integer factor behind a low-pass prefilter: Oppenheim A.V., Schafer R.W. (2010)
    Discrete-Time Signal Processing, 3rd ed., Pearson, chapter 4; the closed form above is the
    Fourier transform of the rectangular window of width T). It attenuates 0.98 at f = 0.1/T
    (20 Hz at 200 Hz) and <= 0.11 for |f - 1/T| <= 0.1/T, the band that folds below 20 Hz.
    The time weighting is that integral (the mean value of a step function over an interval)
    when the steps are of unequal length.
    """

    #: overlaps shorter than this fraction of a step are round-off of the accumulated engine
    #: time at a window edge, not a share of the step [-]
    EDGE_TOLERANCE = 1e-6

    def __init__(self, t_start: float, period: float, dt: float):
        if not (period > 0 and dt > 0):
            raise DefinitionError(f"period and dt must be > 0 s, got {period!r}, {dt!r}")
        self.t_start, self.period, self.dt = float(t_start), float(period), float(dt)
        self._win: int | None = None
        self._acc: list | None = None
        self._w = 0.0
        self._means: dict[int, tuple] = {}
        self._pending: tuple | None = None
        self.retracted = 0

    def add(self, tt: float, *values, step: float | None = None) -> None:
        """Add the values of the step ``[tt, tt + step)`` [s] (arrays of any unit; the number
        and shapes fixed over the run). ``step`` None: ``dt``. The previous value added is
        committed now (unless :meth:`retract` dropped it)."""
        h = self.dt if step is None else float(step)
        if not h > 0:
            raise DefinitionError(f"step length must be > 0 s, got {step!r}")
        self._commit()
        self._pending = (float(tt), h, tuple(np.array(v, float) for v in values))

    def retract(self) -> None:
        """Drop the value added last (its engine step attempt was rejected)."""
        if self._pending is not None:
            self._pending = None
            self.retracted += 1

    def _commit(self) -> None:
        p = self._pending
        if p is None:
            return
        self._pending = None
        tt, h, values = p
        T = self.period
        tol = self.EDGE_TOLERANCE * h
        # window k holds u = (t - t_start) / T + 1/2 in [k, k + 1)
        j0 = math.floor((tt + tol - self.t_start) / T + 0.5)
        j1 = math.floor((tt + h - tol - self.t_start) / T + 0.5)
        if j1 <= j0:
            self._put(j0, h, values)
            return
        for j in range(j0, j1 + 1):         # a step across a window edge (off the dt grid)
            lo = max(tt, self.t_start + (j - 0.5) * T)
            hi = min(tt + h, self.t_start + (j + 0.5) * T)
            if hi - lo > tol:
                self._put(j, hi - lo, values)

    def _put(self, j: int, w: float, values) -> None:
        if j != self._win:
            self._close()
            self._win = j
        if self._acc is None:
            self._acc = [w * v for v in values]
        else:
            for a, v in zip(self._acc, values):
                a += w * v
        self._w += w

    def _close(self) -> None:
        if self._w > 0 and self._win is not None and self._win >= 0:
            self._means[self._win] = tuple(a / self._w for a in self._acc)
        self._acc = None
        self._w = 0.0

    def means(self) -> dict[int, tuple]:
        """Sample index -> tuple of the window means (one per array passed to :meth:`add`);
        the last, still open window: the mean so far (with the value added last, which a
        later :meth:`retract` can still drop)."""
        saved = (self._win, None if self._acc is None else [a.copy() for a in self._acc],
                 self._w, dict(self._means), self._pending)
        self._commit()
        out = dict(self._means)
        if self._w > 0 and self._win is not None and self._win >= 0:
            out[self._win] = tuple(a / self._w for a in self._acc)
        self._win, self._acc, self._w, self._means, self._pending = saved
        return out


class _Recorder:
    """Force provider without force: samples the outputs at the output rate.

    Registered after the contact provider, so it is called once per engine step attempt after
    it, with the state at the start of the step; it also polls the contact's stop check every
    :data:`STOP_CHECK_EVERY` calls. Step starts and sizes come from the run's
    :class:`~vtihomolog.engine.state.StepClock` (``clock``; registered before every provider):

    * the force window means weigh every accepted step by its length and drop a rejected
      attempt (:class:`OutputWindowMean`);
    * sample ``k`` is taken at the first call whose start time is at or after its time stamp
      ``n_k dt`` (``n_k`` the first grid index at or after ``t_k``, the stamps of the plain
      grid): the state is then that of a time within one step after the stamp, also when
      halved steps left the engine's times off the ``n dt`` grid; a sample taken at an attempt
      that is then rejected is taken again at the retry (same state; the contact outputs of the
      accepted attempt).

    Without a ``clock`` the recorder keeps its own, fed by its own calls (pre-step coupling:
    the call's time is the end of the attempted step). ``step_offset`` is no longer used (the
    clock knows the start of the step); it is kept for callers.
    """

    #: the recorder only reads the state: the engine does not add its (zero) loads
    applies_loads = False

    def __init__(self, engine, contact, vehicle: Vehicle, track: Track, speed: float,
                 t_start: float, period: float, s_ref0: float, frame_origin, frame_rotation,
                 progress: Callable | None = None, checkpoint: Callable | None = None,
                 checkpoint_interval: float = 0.0, dt: float = 1e-4, step_offset: int = 0,
                 stop_check_every: int = STOP_CHECK_EVERY, average_forces: bool = True,
                 clock=None):
        from vtihomolog.track.alignment import FrameTable
        B = len(vehicle.bodies)
        self.bodies = np.zeros(0, int)
        self._zero = (np.zeros((B, 3)), np.zeros((B, 3)))
        self.engine = engine
        self.contact = contact
        self.frames = FrameTable(track)
        self.L = track.length
        self.speed = speed
        self.t_start = t_start
        self.period = period
        self.next_time = t_start
        self._k = 0
        self.origin = np.asarray(frame_origin, float)
        self.Rg = np.asarray(frame_rotation, float)
        self.ref = reference_body(vehicle)
        self.mp_bodies = sorted({engine.body_index(m.body) for m in vehicle.measurement_points})
        self.s_last = float(s_ref0)
        self.t_last = 0.0
        self.progress = progress
        self.checkpoint = checkpoint
        self.checkpoint_interval = checkpoint_interval
        self.wall_last_checkpoint = _time.perf_counter()
        self.rows: dict[str, list] = {k: [] for k in ("t", "s", "track", "outputs", "rot", "k")}
        self.stop: StopInfo | None = None
        self._check = getattr(contact, "check_stop", None)
        # in the engine's pre-step callback the state is that of the start of the step while
        # its time is already the end of the step: step_offset = -1 puts the sample right;
        # times are whole multiples of dt (no accumulated round-off in the time stamps)
        self.dt = float(dt)
        self.step_offset = int(step_offset)
        self.stop_check_every = max(1, int(stop_check_every))
        self._calls = 0
        self.contact_columns = contact_column_names(len(vehicle.wheelsets)) if contact is not None else []
        self._order = contact_wheelset_order(vehicle)
        # anti-aliasing of the force outputs: mean over the output period centred on the sample
        # (see the module docstring, "Outputs"); the forces are the first FORCE_COLUMNS blocks
        self.average_forces = bool(average_forces) and contact is not None and \
            hasattr(contact, "force_buffers")
        self._buffers = None
        self._window = OutputWindowMean(t_start, period, dt)
        if clock is None:
            from vtihomolog.engine.state import StepClock
            clock = StepClock(dt)
            self._own_clock = True
        else:
            self._own_clock = False
        self.clock = clock
        self._stamp_n = self._stamp_index(self.next_time)
        # (attempt number, state to undo) of the sample taken last, to retake it at a retry
        self._last_sample = None

    def _pack(self, out: dict) -> np.ndarray:
        """The contact outputs of one sample as one row in the order of ``contact_columns``."""
        o = self._order
        parts = []
        for key, slot, _ in CONTACT_COLUMNS.values():
            a = np.asarray(out[key], float)
            parts.append((a[..., slot] if slot is not None else a)[o].ravel())   # w1l, w1r, w2l, ...
        for key, _ in WHEELSET_COLUMNS.values():
            parts.append(np.asarray(out[key], float)[o])
        return np.concatenate(parts)

    def project(self, state, t: float) -> float:
        """Track coordinate of the reference body's centre [m] (Newton from the last value)."""
        p = self.origin + self.Rg @ state.position[self.ref]
        s = self.s_last + self.speed * (t - self.t_last)
        for _ in range(3):
            s = min(max(s, 0.0), self.L)
            f = self.frames(np.array([s]))
            d = p[:2] - np.array([f.x[0], f.y[0]])
            ch, sh = math.cos(f.heading[0]), math.sin(f.heading[0])
            lat = -d[0] * sh + d[1] * ch
            s = s + (d[0] * ch + d[1] * sh) / (1.0 - f.curvature[0] * lat)
        return float(min(max(s, 0.0), self.L))

    def _stamp_index(self, t_k: float) -> int:
        """Grid index of the time stamp of the sample due at ``t_k`` [s]: the first ``n`` with
        ``n dt >= t_k`` (1 ns tolerance, the stamps of the plain grid)."""
        return int(math.ceil((t_k - 1e-9) / self.dt))

    def compute(self, t: float, state):
        ck = self.clock
        if self._own_clock:
            ck.advance(t)
        elif ck.time != t:
            raise ModelBuildError("the step clock was not advanced for this call: register the "
                                  "StepClock as the first force provider")
        t0 = ck.start
        self._calls += 1
        if self._check is not None and self.stop is None and self._calls % self.stop_check_every == 0:
            info = self._check(t0)
            if info is not None:
                self.stop = StopInfo(info.reason, t0, self.project(state, t0), info.detail)
                self.engine.request_stop(self.stop)
        if self.average_forces:
            self._accumulate()
        if ck.is_retry and self._last_sample is not None and self._last_sample[0] == ck.attempts - 1:
            self._undo_sample()
        if t0 >= self._stamp_n * self.dt - 1e-3 * self.dt:
            tt = self._stamp_n * self.dt
            undo = (self._k, self.next_time, self._stamp_n, self.s_last, self.t_last)
            self.record(tt, state)
            self._last_sample = (ck.attempts, undo)
            while self.next_time <= tt + 1e-9:
                self._k += 1
                self.next_time = self.t_start + self._k * self.period
            self._stamp_n = self._stamp_index(self.next_time)
        return self._zero

    def _undo_sample(self) -> None:
        """Remove the sample taken at the attempt the engine rejected (it is taken again)."""
        _, (k, nxt, stamp, s_last, t_last) = self._last_sample
        for rows in self.rows.values():
            if rows:
                rows.pop()
        self._k, self.next_time, self._stamp_n, self.s_last, self.t_last = k, nxt, stamp, s_last, t_last
        self._last_sample = None

    def _accumulate(self) -> None:
        """Add this attempt's contact forces to the mean of the output window they fall in,
        dropping those of the attempt the engine rejected."""
        if self._buffers is None:
            self._buffers = self.contact.force_buffers()
        ck = self.clock
        if ck.is_retry:
            self._window.retract()
        self._window.add(ck.start, *self._buffers, step=ck.step_size)

    def finish(self, last_accepted: bool) -> None:
        """End of the run: drop the forces of the last attempt if the engine rejected it."""
        if not last_accepted and self.average_forces:
            self._window.retract()

    def output_rows(self) -> np.ndarray:
        """The contact outputs of all samples, shape (n, columns); with ``average_forces`` the
        force columns (Q, Y, N_tread, N_flange) are the window means (the last, still open
        window: the mean of the steps so far)."""
        n = len(self.rows["t"])
        if not (n and self.rows["outputs"]):
            return np.zeros((n, 0))
        arr = np.asarray(self.rows["outputs"], float).reshape(n, -1)
        if self.average_forces:
            means = self._window.means()
            o = self._order
            for i, k in enumerate(self.rows["k"]):
                m = means.get(k)
                if m is not None:
                    q, y, nn = self.contact.wheel_forces(*m)
                    v = np.concatenate((q[o].ravel(), y[o].ravel(), nn[..., 0][o].ravel(),
                                        nn[..., 1][o].ravel()))
                    arr[i, :v.size] = v
        return arr

    def record(self, t: float, state) -> None:
        s = self.project(state, t)
        self.s_last, self.t_last = s, t
        self.rows["k"].append(self._k)
        f = self.frames(np.array([s]))
        tangent = self.Rg.T @ f.rotation()[0, :, 0]
        self.rows["t"].append(t)
        self.rows["s"].append(s)
        self.rows["track"].append((float(state.velocity[self.ref] @ tangent), float(f.curvature[0]),
                                   float(f.cant[0]), float(f.kind[0])))
        self.rows["rot"].append(state.rotation[self.mp_bodies].copy())
        if self.contact is not None:
            self.rows["outputs"].append(self._pack(self.contact.outputs()))
        if self.progress is not None:
            self.progress(s, t)
        if self.checkpoint is not None and self.checkpoint_interval > 0:
            now = _time.perf_counter()
            if now - self.wall_last_checkpoint > self.checkpoint_interval:
                self.wall_last_checkpoint = now
                self.checkpoint()


# ============================================================================= signals

#: run-folder quantity -> (contact output key, slot or None, unit); per wheel, shape (W, 2[, 2])
CONTACT_COLUMNS = {
    "Q": ("Q [N]", None, "N"),
    "Y": ("Y [N]", None, "N"),
    "N_tread": ("N [N]", 0, "N"),
    "N_flange": ("N [N]", 1, "N"),
    "contact": ("n_contacts [-]", None, "-"),
    "y_rail_tread": ("rail_lateral [m]", 0, "m"),
    "y_rail_flange": ("rail_lateral [m]", 1, "m"),
    "angle_tread": ("contact_angle [rad]", 0, "rad"),
    "angle_flange": ("contact_angle [rad]", 1, "rad"),
    "xi_x": ("xi_x [-]", 0, "-"),
    "xi_y": ("xi_y [-]", 0, "-"),
    "spin": ("spin [1/m]", 0, "1/m"),
}
#: run-folder wheelset quantity -> (contact output key, unit); per wheelset, shape (W,)
WHEELSET_COLUMNS = {"y": ("y_ws [m]", "m"), "yaw": ("yaw_ws [rad]", "rad"),
                    "z": ("z_ws [m]", "m"), "roll": ("roll_ws [rad]", "rad")}


def contact_column_names(n_ws: int) -> list[str]:
    """Run-folder column names of the contact outputs, in the recorder's packing order."""
    names = []
    for q, (_, _, unit) in CONTACT_COLUMNS.items():
        names += [f"w{i + 1}{lr}.{q} [{unit}]" for i in range(n_ws) for lr in "lr"]
    for q, (_, unit) in WHEELSET_COLUMNS.items():
        names += [f"ws{i + 1}.{q} [{unit}]" for i in range(n_ws)]
    return names


def contact_wheelset_order(vehicle: Vehicle) -> np.ndarray:
    """Index into the contact provider's wheelsets (``vehicle.wheelsets`` order) for wheelset
    1, 2, ... of the run folder (leading first)."""
    xs = [vehicle.body(w.wheelset).position[0] for w in vehicle.wheelsets]
    return np.argsort(-np.asarray(xs), kind="stable")


def build_signals(rec: _Recorder, vehicle: Vehicle, engine, sensors=None):
    """Signals frame (docs/run_folder.md columns) from the recorder and the sensor data."""
    n = len(rec.rows["t"])
    t = np.asarray(rec.rows["t"], float)
    cols: dict[str, np.ndarray] = {}
    cols["s [m]"] = np.asarray(rec.rows["s"], float)
    tr = np.asarray(rec.rows["track"], float).reshape(n, 4)
    cols["speed [m/s]"] = tr[:, 0]
    cols["curvature [1/m]"] = tr[:, 1]
    cols["cant [m]"] = tr[:, 2]
    cols["segment [-]"] = tr[:, 3]
    # accelerations at the measurement points: body-axes specific force
    g = float(vehicle.gravity)
    if sensors is not None and n:
        ts = np.asarray(sensors.time, float)
        rot = np.asarray(rec.rows["rot"], float)
        for mp in vehicle.measurement_points:
            data = sensors.sensors.get(f"acc_{mp.name}")
            if data is None or len(data) == 0 or ts.size == 0:
                continue
            a = np.column_stack([np.interp(t, ts, data[:, k]) for k in range(3)])
            a[:, 2] += g
            k = rec.mp_bodies.index(engine.body_index(mp.body))
            fb = np.einsum("tji,tj->ti", rot[:, k], a)
            cols[f"{mp.name}.acc_x [m/s^2]"] = fb[:, 0]
            cols[f"{mp.name}.acc_y [m/s^2]"] = fb[:, 1]
            cols[f"{mp.name}.acc_z [m/s^2]"] = fb[:, 2] - g
    outs = rec.rows["outputs"]
    if n and outs:
        arr = rec.output_rows()
        for j, name in enumerate(rec.contact_columns):
            cols[name] = arr[:, j]
    return signals_frame(t, cols)


def flexible_track_columns(history: dict, vehicle: Vehicle, t: np.ndarray) -> dict:
    """Rail motion under the wheels as run-folder columns, sampled at the signal times.

    Parameters
    ----------
    history : dict
        :meth:`vtihomolog.track.flexible.coupling.FlexibleTrackContact.history`: ``time [s]``
        (T,) and per-wheel arrays (T, W, 2) / per-wheelset arrays (T, W) in the contact's
        wheelset order.
    vehicle : Vehicle
    t : ndarray
        Signal times [s].

    Returns
    -------
    dict
        ``w<i><l/r>.rail_z [m]`` (rail-top vertical displacement, + up), ``.rail_y [m]`` (rail-top
        lateral, + left), ``.rail_roll [rad]``, and ``ws<i>.gauge_widening [m]`` (dynamic gauge
        widening at the gauge points, + wider), wheelset 1 leading; linear interpolation of the
        stored track samples (taken at the output period).
    """
    th = np.asarray(history.get("time [s]", ()), float)
    if th.size < 2 or len(t) == 0:
        return {}
    order = contact_wheelset_order(vehicle)
    cols = {}
    per_wheel = {"rail_z": "rail_vertical [m]", "rail_y": "rail_lateral [m]",
                 "rail_roll": "rail_roll [rad]"}
    for short, key in per_wheel.items():
        arr = np.asarray(history[key], float)
        unit = key.split("[")[1]
        for i, w in enumerate(order):
            for side, lr in enumerate("lr"):
                cols[f"w{i + 1}{lr}.{short} [{unit}"] = np.interp(t, th, arr[:, w, side])
    gw = np.asarray(history["gauge_widening [m]"], float)
    for i, w in enumerate(order):
        cols[f"ws{i + 1}.gauge_widening [m]"] = np.interp(t, th, gw[:, w])
    return cols


def flexible_track_tables(passage: dict, probes: Sequence[float] = ()) -> dict:
    """Run-folder tables of the flexible track's passage outputs.

    Parameters
    ----------
    passage : dict
        :meth:`~vtihomolog.track.flexible.coupling.FlexibleTrackContact.passage_outputs`.
    probes : sequence of float
        The requested probe coordinates [m] (column names).

    Returns
    -------
    dict[str, pandas.DataFrame]
        ``track_pads`` (index ``s [m]`` of every pad the window passed; per rail ``left.`` /
        ``right.``: ``pad_max_z [N]``, ``pad_min_z [N]`` (compression positive) and, for lateral
        models, ``pad_max_y [N]``, ``pad_min_y [N]``); with probes also ``track_pad_series``
        (index ``time [s]``; ``pad@<s>.<rail>.s [m]``, ``.z [N]``, ``.y [N]``, NaN while the pad
        is outside the window) and ``track_probes`` (``probe@<s>.<layer>.s [m]``,
        ``.w [m]``, ``.acc_z [m/s^2]``).
    """
    import pandas as pd

    rails = ("left", "right")
    cols = {}
    for key, values in passage.items():
        if key.startswith("pad_m") and isinstance(values, np.ndarray) and values.ndim == 2:
            name, unit = key.split(" ")
            for r, side in enumerate(rails):
                cols[f"{side}.{name} {unit}"] = values[r]
    tables = {"track_pads": pd.DataFrame(cols, index=pd.Index(passage["pad_s [m]"], name="s [m]"))}
    if probes:
        ps = passage["pad_series"]
        data = ps["data"]
        cols = {}
        for p, sp_ in enumerate(probes):
            for r, side in enumerate(rails):
                for k, q in enumerate(("s [m]", "z [N]", "y [N]")):
                    cols[f"pad@{sp_:g}.{side}.{q}"] = data[:, p, r, k]
        tables["track_pad_series"] = pd.DataFrame(cols, index=pd.Index(ps["time [s]"], name="time [s]"))
        pr = passage["probe_series"]
        layer = passage.get("probe_layer", "") or "support"
        cols = {}
        for p, sp_ in enumerate(probes):
            for k, q in enumerate(("s [m]", "w [m]", "acc_z [m/s^2]")):
                cols[f"probe@{sp_:g}.{layer}.{q}"] = pr["data"][:, p, k]
        tables["track_probes"] = pd.DataFrame(cols, index=pd.Index(pr["time [s]"], name="time [s]"))
    return tables


def flexible_track_passage_summary(tables: dict) -> dict:
    """Largest pad forces of a passage and where they occurred, for the metadata.

    Returns
    -------
    dict
        ``pad_max_z [N]`` and ``at_s [m]`` (per rail), the table names written.
    """
    pads = tables["track_pads"]
    out = {"tables": sorted(tables)}
    for side in ("left", "right"):
        col = f"{side}.pad_max_z [N]"
        if col in pads and len(pads):
            i = int(np.argmax(pads[col].to_numpy()))
            out[side] = {"pad_max_z [N]": float(pads[col].iloc[i]), "at_s [m]": float(pads.index[i])}
    return out


def contact_loss_events(signals, q_min: float = 0.0) -> list[dict]:
    """Contact-loss intervals per wheel from the ``.contact`` columns.

    Returns
    -------
    list of dict
        ``{"kind": "contact_loss", "wheel", "t_start", "t_end", "s_start", "s_end"}``
        (times [s], track coordinates [m] of the vehicle reference point).
    """
    out = []
    if signals.empty:
        return out
    t = signals.index.to_numpy(float)
    s = signals["s [m]"].to_numpy(float)
    for c in signals.columns:
        if not c.endswith(".contact [-]"):
            continue
        lost = signals[c].to_numpy(float) <= q_min
        if not lost.any():
            continue
        edges = np.diff(np.concatenate([[0], lost.astype(int), [0]]))
        for i0, i1 in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1):
            out.append({"kind": "contact_loss", "wheel": c.split(".")[0], "t_start": float(t[i0]),
                        "t_end": float(t[i1]), "s_start": float(s[i0]), "s_end": float(s[i1]),
                        "i_start": int(i0), "i_end": int(i1)})
    return out


# ============================================================================= metadata

def _assumption_dicts(items, prefix: str) -> list[dict]:
    out = []
    for a in items or ():
        if isinstance(a, dict):
            d = dict(a)
        else:
            d = {"key_path": getattr(a, "key_path", ""), "value": str(getattr(a, "value", "")),
                 "reason": getattr(a, "reason", ""), "unconfirmed": bool(getattr(a, "unconfirmed", True))}
        d["key_path"] = f"{prefix}.{d.get('key_path', '')}" if prefix else d.get("key_path", "")
        out.append(d)
    return out


def _sha(path: str) -> str | None:
    try:
        return file_sha256(path) if path and Path(path).is_file() else None
    except OSError:
        return None


def build_metadata(case: RunCase, engine_versions: dict, contact, irregularities, q0: dict,
                   run_assumptions: list[dict], extra: dict | None = None,
                   clearance_jacobian: str | None = None) -> dict:
    """metadata.json content (keys of docs/run_folder.md); ``clearance_jacobian``: the
    engine's :meth:`EngineModel.clearance_jacobian` (None: no clearance joints)."""
    from vtihomolog.engine.model import MAX_STEP_HALVINGS, EngineOptions
    v, tr = case.vehicle, case.track
    ws = wheelset_indices(v)
    ref = reference_body(v)
    x_ref = v.bodies[ref].position[0]
    profiles = sorted({w.profile for w in v.wheelsets})
    wp: dict = {"name": profiles[0] if len(profiles) == 1 else profiles}
    try:
        wp["flange_angle [rad]"] = flange_angle(profiles[0])
    except Exception as exc:  # an unknown profile name is reported, not fatal for the run
        wp["flange_angle_error"] = str(exc)
    cmeta = contact.metadata() if contact is not None and hasattr(contact, "metadata") else {}
    csets = cmeta.get("settings", {}) if isinstance(cmeta, dict) else {}
    mu = None
    for key in ("polach_mu0", "friction"):
        if key in csets:
            mu = float(csets[key]["value"])
            break
    contact_assumptions = [
        {"key_path": f"contact.{k}", "value": f"{d.get('value')} {d.get('unit', '')}".strip(),
         "reason": str(d.get("source", "")), "unconfirmed": bool(d.get("unconfirmed", True))}
        for k, d in csets.items() if isinstance(d, dict)]
    irr_assumptions = []
    if irregularities is not None and getattr(irregularities, "unconfirmed", False):
        irr_assumptions.append({"key_path": "track.irregularities.spectrum",
                                "value": str(getattr(irregularities, "spectrum", "")),
                                "reason": "spectrum parameters flagged unconfirmed in the spectra table",
                                "unconfirmed": True})
    assumptions = (_assumption_dicts(v.assumptions, "vehicle")
                   + _assumption_dicts(tr.assumptions, "track") + irr_assumptions
                   + contact_assumptions + run_assumptions)
    irr = irregularities.metadata() if irregularities is not None else {"spectrum": "none"}
    irr_meta = {"spectrum": irr.get("spectrum"), "band": irr.get("wavelength_band_m"),
                "seed": irr.get("seed"), "unconfirmed": bool(irr.get("unconfirmed", False)),
                "details": irr}
    meta = {
        "vehicle": {"name": v.name, "variant": v.variant, "source": v.source,
                    "file": v.source_file, "file sha256": _sha(v.source_file),
                    "total_mass [kg]": v.total_mass, "notes": list(v.notes)},
        "track": {"name": tr.name, "file": tr.source_file, "file sha256": _sha(tr.source_file),
                  "length [m]": tr.length, "structure": tr.structure or "rigid",
                  "rail_profile": tr.rail_profile, "rail_inclination": tr.rail_inclination.value,
                  "gauge [m]": tr.gauge, "cant_base [m]": tr.cant_base, "notes": list(tr.notes)},
        "speed [m/s]": case.speed,
        "distance [m]": case.distance,
        "start [m]": case.start,
        "irregularities": irr_meta,
        "bogie_masses [kg]": bogie_masses(v),
        "static_wheel_loads [N]": q0,
        "wheel_profile": wp,
        "rail_profile": {"name": tr.rail_profile, "inclination": tr.rail_inclination.value},
        "friction_coefficient": mu,
        "measurement_points": {m.name: {"body": m.body, "role": m.role, "point [m]": list(m.point)}
                               for m in v.measurement_points},
        "wheelset_positions [m]": {str(k + 1): float(v.bodies[i].position[0] - x_ref)
                                   for k, i in enumerate(ws)},
        "wheelsets": {str(k + 1): v.bodies[i].name for k, i in enumerate(ws)},
        "reference_body": v.bodies[ref].name,
        "settings": {"dt [s]": case.settings.dt, "solver": "exudyn generalized-alpha, EigenSparse, modified Newton",
                     "clearance_jacobian": clearance_jacobian,
                     "spectral_radius [-]": case.settings.spectral_radius,
                     "newton_absolute_tolerance [N]": case.settings.newton_tolerance,
                     "newton_relative_tolerance [-]": case.settings.newton_relative_tolerance,
                     "output_averaging": bool(case.settings.output_averaging),
                     "output_rate [Hz]": case.settings.output_rate,
                     "settle_time [s]": case.settings.settle_time,
                     "initial_lateral_offset [m]": case.initial_lateral_offset,
                     "max_step_halvings [-]": MAX_STEP_HALVINGS,
                     # start value of every step's Newton iteration (EngineOptions default;
                     # the converged step is the same, the iteration count is not)
                     "newton_start": EngineOptions().newton_start.value,
                     # the flexible-track window asked for (run_case track_coupling, campaign
                     # run.options.track_window); None: the defaults (flexible_track.window
                     # holds the window used)
                     "track_window [m]": (None if case.settings.track_coupling is None else
                                          {k: float(getattr(case.settings.track_coupling, k))
                                           for k in TRACK_WINDOW_FIELDS}),
                     "end_margin": f"{END_MARGIN:g} m + {100 * END_TRAVEL_FRACTION:g} % of the travel",
                     "contact_coupling": ("once per step, at the end-of-step predicted state"
                                          if case.settings.contact_predictor
                                          else "once per step, at the start-of-step state"),
                     "contact": cmeta},
        "assumptions": assumptions,
        "versions": software_versions(engine_versions),
        "seed": case.seed,
        "segment_codes": SEGMENT_CODE_DOC,
    }
    if extra:
        meta.update(extra)
    return meta


# ============================================================================= the run

def _load_inputs(vehicle, track, variant):
    if not isinstance(vehicle, Vehicle):
        from vtihomolog.definitions import load_vehicle
        vehicle = load_vehicle(vehicle, variant=variant)
    elif variant is not None and variant != vehicle.variant:
        raise DefinitionError(f"vehicle is loaded in variant '{vehicle.variant}', run asks for '{variant}'")
    if not isinstance(track, Track):
        from vtihomolog.track.track_loader import load_track
        track = load_track(track)
    return vehicle, track


def _with_seed(track: Track, seed: int | None) -> Track:
    spec = track.irregularities
    if seed is None or spec.source is not IrregularitySource.SPECTRUM:
        return track
    return dataclasses.replace(track, irregularities=dataclasses.replace(spec, seed=int(seed)))


def static_wheel_loads(vehicle: Vehicle) -> dict[str, float]:
    """Static wheel loads Q0 of ``vtihomolog check`` per wheel label (w1l, w1r, ...) [N]."""
    from vtihomolog.check import check_vehicle
    res = check_vehicle(vehicle)
    order = {vehicle.bodies[i].name: k + 1 for k, i in enumerate(wheelset_indices(vehicle))}
    return {f"w{order[w.wheelset]}{w.side[0]}": float(w.load) for w in res.wheel_loads}


def _rail_touch(contact, vehicle, track, s_origin, speed, lateral_offset, frame, state_cls,
                iterations: int = 40, tol: float = 1e-9) -> tuple[dict, dict]:
    """Lift and roll of each wheelset at which both its wheels just touch their rails.

    Parameters
    ----------
    contact : WheelRailContact
    vehicle, track, s_origin, speed, lateral_offset, frame, state_cls
        As for :func:`place_on_rails`.
    iterations : int
        Largest number of Newton steps.
    tol : float
        Largest remaining normal interpenetration or gap of a wheel [m].

    Returns
    -------
    lift : dict
        Wheelset body index -> vertical offset along its track normal, positive up [m].
    roll : dict
        Wheelset body index -> roll angle relative to the track frame [rad].

    Raises
    ------
    ModelBuildError
        A wheel finds no rail below it, or the iteration does not converge.

    Notes
    -----
    The contact's own geometry (rail profiles, irregularities, rail displacements, wheel
    profile, the wheelset's lateral position) gives, per wheel, the largest normal
    interpenetration ``p`` of the wheel and rail profiles (negative: the gap) and the contact
    angle ``delta`` there. Raising the wheel by ``dh`` changes ``p`` by ``-dh cos(delta)``
    (the normal penetration is the vertical overlap times ``cos delta``, see
    :mod:`vtihomolog.contact.geometry`), so with the left and right corrections
    ``c = p / cos(delta)`` the Newton step is ``dlift = (c_l + c_r) / 2`` and
    ``droll = (c_l - c_r) / (2 e)``, ``e`` the lateral distance of the contact points from the
    wheelset centre (tape-line distance plus the contact position on the wheel profile).
    """
    ws = [int(w) for w in np.asarray(contact.bodies, int)]
    lift = {w: 0.0 for w in ws}
    roll = {w: 0.0 for w in ws}
    tape = float(getattr(contact, "tape", 0.5 * float(track.gauge) + 0.035))
    worst = math.inf
    for _ in range(iterations):
        pos, R, vel, om = initial_state(vehicle, track, s_origin, speed, 0.0, lateral_offset,
                                        *frame, roll=roll, lift=lift)
        contact.reset()
        contact.compute(0.0, state_cls(0.0, pos, R, vel, om))
        out = contact.outputs()
        found = np.asarray(out["found [-]"], bool)                     # (W, 2, 2)
        if not np.all(found.any(axis=2)):
            w, side = np.argwhere(~found.any(axis=2))[0]
            raise ModelBuildError(f"cannot place the vehicle on the rails: the "
                                  f"{('left', 'right')[side]} wheel of wheelset "
                                  f"'{vehicle.bodies[ws[w]].name}' finds no rail below it")
        pen = np.where(found, np.asarray(out["penetration [m]"], float), -np.inf)
        k = np.argmax(pen, axis=2)[..., None]
        p = np.take_along_axis(pen, k, 2)[..., 0]                       # (W, 2)
        delta = np.take_along_axis(np.asarray(out["contact_angle [rad]"], float), k, 2)[..., 0]
        u = np.take_along_axis(np.asarray(out["wheel_lateral [m]"], float), k, 2)[..., 0]
        worst = float(np.max(np.abs(p)))
        if not math.isfinite(worst):
            raise ModelBuildError("cannot place the vehicle on the rails: non-finite wheel-rail "
                                  "interpenetration")
        if worst <= tol:
            return lift, roll
        c = np.clip(p / np.maximum(np.cos(delta), 0.2), -5e-3, 5e-3)
        e = np.maximum(tape + u, 0.1)
        for n, w in enumerate(ws):
            lift[w] += 0.5 * float(c[n, 0] + c[n, 1])
            roll[w] += float(c[n, 0] - c[n, 1]) / float(e[n, 0] + e[n, 1])
    raise ModelBuildError(f"cannot place the vehicle on the rails: the wheels do not settle on "
                          f"their rails (largest gap or overlap {worst:.3g} m after {iterations} "
                          f"steps)")


def place_on_rails(contact, vehicle, track, s_origin, speed, lateral_offset, frame, state_cls,
                   iterations: int = 30, tol: float = 1e-6):
    """Vertical offset and wheelset lifts and rolls at which the vehicle stands on the rails.

    Parameters
    ----------
    contact : WheelRailContact
    vehicle, track, s_origin, speed, lateral_offset, frame
        As for :func:`initial_state`.
    state_cls : type
        :class:`vtihomolog.engine.BodyState`.
    iterations : int
        Largest number of roll updates.
    tol : float
        Relative tolerance of the left/right load balance and of the total load [-].

    Returns
    -------
    dz : float
        Common lowering of the vehicle [m].
    roll : RailPlacement
        Wheelset body index -> roll angle [rad] (a dict), with ``lift``: wheelset body index ->
        lift relative to the common lowering [m]. ``initial_state(..., dz, ..., roll=roll)``
        gives the placed state.

    Raises
    ------
    ModelBuildError
        A wheel finds no rail, or no common lowering within 2 mm up / 5 mm down from the
        touching position carries the weight.

    Notes
    -----
    1. Each wheelset (with its axleboxes) is put on its own rails: lifted and rolled until both
       its wheels just touch them (:func:`_rail_touch`, Newton steps on the contact's own
       geometry, which includes the vertical irregularities of the two rails at the wheelset,
       the rail displacements and the lateral position of the wheelset on the rail heads). The
       bogie frames and carbodies follow their wheelsets (:func:`initial_state`), as the
       preloaded suspension would. On a track without irregularities every wheelset touches at
       the same lift and the vehicle stays rigid.
    2. The whole vehicle is then lowered by the common ``dz`` so that the sum of the contact
       forces carries the weight (Brent's method on ``sum F_z(dz) / (m g) - 1`` with the
       provider's own Hertz law); each wheelset is rolled further so that its two wheels carry
       equal loads (secant steps on ``Q_left - Q_right``), which matters when the wheelset starts
       offset on coned or worn wheels, where the rolling radii differ.

    The per-wheelset load distribution along the vehicle follows from equal Hertz approaches of
    all wheelsets instead of the suspension's static distribution, and two wheelsets of a bogie
    rolled differently twist its primary suspension; this residual decays in the settling phase.
    A rigid lowering alone fails on irregular track: rail heights under the wheelsets differ by
    several mm (more than the Hertz approach of ~0.1 mm), so one wheelset carried the whole
    vehicle or sank mm deep while the others floated.
    """
    from scipy.optimize import brentq
    W = vehicle.total_mass * vehicle.gravity
    B = len(vehicle.bodies)
    ws_contact = np.asarray(contact.bodies, int)
    touch, roll = _rail_touch(contact, vehicle, track, s_origin, speed, lateral_offset, frame,
                              state_cls)
    h_mean = float(np.mean(list(touch.values())))
    lift = {w: h - h_mean for w, h in touch.items()}    # the mean goes into the common dz

    def forces(dz, rl):
        pos, R, vel, om = initial_state(vehicle, track, s_origin, speed, dz, lateral_offset, *frame,
                                        roll=rl, lift=lift)
        contact.reset()
        F, _ = contact.compute(0.0, state_cls(0.0, pos, R, vel, om))
        q = np.asarray(contact.outputs()["Q [N]"], float)
        return float(np.sum(np.asarray(F).reshape(B, 3)[ws_contact, 2])) / W - 1.0, q

    def solve_dz(rl):
        lo, hi = -h_mean - 2e-3, -h_mean + 5e-3
        rlo, rhi = forces(lo, rl)[0], forces(hi, rl)[0]
        if not (rlo < 0 < rhi):
            raise ModelBuildError(f"cannot place the vehicle on the rails: contact force / weight "
                                  f"- 1 is {rlo:+.3g} raised 2 mm and {rhi:+.3g} lowered 5 mm "
                                  f"from the wheelsets touching their rails")
        return float(brentq(lambda d: forces(d, rl)[0], lo, hi, xtol=1e-11, rtol=1e-12))

    dz = solve_dz(roll)
    h = 1e-5
    for _ in range(iterations):
        _, q = forces(dz, roll)
        imb = q[:, 0] - q[:, 1]
        if np.all(np.abs(imb) <= tol * W):
            break
        _, q2 = forces(dz, {w: r + h for w, r in roll.items()})
        slope = ((q2[:, 0] - q2[:, 1]) - imb) / h
        for k, w in enumerate(ws_contact):
            if slope[k] != 0 and np.isfinite(slope[k]):
                roll[int(w)] -= float(np.clip(imb[k] / slope[k], -2e-3, 2e-3))
        dz = solve_dz(roll)
    return dz, RailPlacement(roll, lift)


def prepare_case(vehicle, track, speed: float, variant: str | None = None, *,
                 duration: float | None = None, distance: float | None = None,
                 dt: float = 1e-4, output_rate: float = DEFAULT_OUTPUT_RATE, contact=None,
                 seed: int | None = None, settle_time: float = DEFAULT_SETTLE_TIME,
                 start: float | None = None, initial_lateral_offset: float = 0.0,
                 checkpoint_interval: float = 120.0, spectral_radius: float = 0.8,
                 contact_predictor: bool = True, output_averaging: bool = True,
                 newton_tolerance: float = DEFAULT_NEWTON_TOLERANCE,
                 newton_relative_tolerance: float = DEFAULT_NEWTON_RELATIVE_TOLERANCE,
                 speed_profile=None, track_probes: Sequence[float] = (),
                 track_coupling=None) -> RunCase:
    """Load and check the inputs of a run (everything :func:`run_case` refuses is raised here).

    Parameters are those of :func:`run_case`.

    Returns
    -------
    RunCase

    Raises
    ------
    DefinitionError
        Bad speed, distance beyond the track, the vehicle before the track start, a heading
        change over :data:`MAX_HEADING_CHANGE`.
    """
    vehicle, track0 = _load_inputs(vehicle, track, variant)
    if speed_profile is not None and speed is None:
        speed = float(speed_profile.speed[0])    # first guess of the settling speed
    try:
        speed = float(speed)
    except (TypeError, ValueError) as exc:
        raise DefinitionError(f"speed must be a number in m/s, got {speed!r}") from exc
    if not (math.isfinite(speed) and speed > 0):
        raise DefinitionError(f"speed must be > 0 m/s, got {speed!r}")
    if duration is not None and distance is not None:
        raise DefinitionError("give duration or distance, not both")
    settings = RunSettings(dt=dt, output_rate=output_rate, settle_time=settle_time,
                           spectral_radius=spectral_radius, checkpoint_interval=checkpoint_interval,
                           contact_predictor=bool(contact_predictor),
                           output_averaging=bool(output_averaging),
                           newton_tolerance=float(newton_tolerance),
                           newton_relative_tolerance=float(newton_relative_tolerance),
                           track_probes=tuple(track_probes), track_coupling=track_coupling)
    track0 = _with_seed(track0, seed)
    if track_coupling is not None:
        from vtihomolog.track.flexible.coupling import CouplingOptions
        if not isinstance(track_coupling, CouplingOptions):
            raise DefinitionError(f"track_coupling must be a CouplingOptions, got {track_coupling!r}")
        if not is_flexible_structure(track0.structure):
            raise DefinitionError("track_coupling needs a flexible track structure",
                                  track0.source_file or None, "track_coupling")
    if settings.track_probes:
        if not is_flexible_structure(track0.structure):
            raise DefinitionError(f"track_probes need a flexible track structure; the track "
                                  f"'{track0.name}' runs on '{track0.structure or 'rigid'}' track",
                                  track0.source_file or None, "track_probes")
        outside = [x for x in settings.track_probes if not 0.0 <= x <= track0.length]
        if outside:
            raise DefinitionError(f"track_probes outside the track [0, {track0.length:g}] m: {outside}",
                                  track0.source_file or None, "track_probes")
    if not vehicle.wheelsets:
        raise DefinitionError("the vehicle has no wheelset data (wheelsets:)", vehicle.source_file or None)
    if contact is None:
        from vtihomolog.contact.wheel_rail import ContactSettings
        contact = ContactSettings()
    x = np.array([b.position[0] for b in vehicle.bodies])
    x_ws = x[wheelset_indices(vehicle)]
    x_ref = x[reference_body(vehicle)]
    travel_settle = speed * settings.settle_time
    if speed_profile is not None:
        # the settling phase runs at the profile speed at the output start: the default start
        # depends on that speed (fixed point; the profile speed varies slowly over a few m)
        for _ in range(4 if start is None else 1):
            st = END_MARGIN + (x_ref - x_ws.min()) + travel_settle if start is None else start
            st = min(max(float(st), float(speed_profile.s[0])), float(speed_profile.s[-1]))
            speed = float(speed_profile.speed_at(st))
            if not speed > 0:
                raise DefinitionError(f"the speed profile is at rest at s = {st:g} m")
            travel_settle = speed * settings.settle_time
        if start is None:
            start = END_MARGIN + (x_ref - x_ws.min()) + travel_settle
    if start is None:
        start = END_MARGIN + (x_ref - x_ws.min()) + travel_settle
    start = float(start)
    travel = ProfileTravel(speed_profile, start, settings.settle_time) \
        if speed_profile is not None else None
    if travel is not None:
        speed = travel.v0
        travel_settle = speed * settings.settle_time
    s_origin0 = start - travel_settle - x_ref
    if s_origin0 + x.min() < 0:
        raise DefinitionError(f"start s = {start:g} m puts the vehicle before the track start "
                              f"(the settling phase travels {travel_settle:.2f} m)")
    s_lead0 = s_origin0 + x_ws.max()          # leading wheelset at the start of settling
    end_margin = END_MARGIN + END_TRAVEL_FRACTION * max(0.0, track0.length - s_lead0)
    s_front_max = track0.length - end_margin
    if duration is not None:
        if not duration > 0:
            raise DefinitionError(f"duration must be > 0 s, got {duration!r}")
        distance = (travel.recorded_distance(float(duration)) if travel is not None
                    else speed * float(duration))
    if distance is None:
        distance = s_front_max - (start + x_ws.max() - x_ref)
    distance = float(distance)
    if not distance > 0:
        raise DefinitionError(f"nothing to run: distance {distance:g} m")
    if start + x_ws.max() - x_ref + distance > s_front_max + 1e-9:
        raise DefinitionError(
            f"the leading wheelset would run past the track end: start {start:g} m + distance "
            f"{distance:g} m + {x_ws.max() - x_ref:.2f} m ahead of the reference > "
            f"{s_front_max:g} m ({track0.length:g} m track, {end_margin:.2f} m margin: "
            f"{END_MARGIN:g} m + {100 * END_TRAVEL_FRACTION:g} % of the travel)",
            track0.source_file or None)
    check_heading(track0, s_origin0, max(0.0, s_origin0 + x.min()),
                  min(track0.length, start + distance + x.max() - x_ref))
    seed_used = track0.irregularities.seed if track0.irregularities.source is IrregularitySource.SPECTRUM else None
    return RunCase(vehicle, track0, float(speed), distance, start, settings, contact,
                   seed=seed_used, initial_lateral_offset=float(initial_lateral_offset),
                   speed_profile=speed_profile)


def run_case(vehicle, track, speed: float, variant: str | None = None, out_dir=None, *,
             duration: float | None = None, distance: float | None = None, dt: float = 1e-4,
             output_rate: float = DEFAULT_OUTPUT_RATE, contact=None, seed: int | None = None,
             settle_time: float = DEFAULT_SETTLE_TIME, start: float | None = None,
             initial_lateral_offset: float = 0.0, irregularities=None,
             extra_providers: Sequence = (), progress: Callable | None = None,
             checkpoint_interval: float = 120.0, spectral_radius: float = 0.8,
             static_loads: dict | None = None, contact_predictor: bool = True,
             output_averaging: bool = True,
             newton_tolerance: float = DEFAULT_NEWTON_TOLERANCE,
             newton_relative_tolerance: float = DEFAULT_NEWTON_RELATIVE_TOLERANCE,
             speed_profile=None, profile_settings: dict | None = None,
             track_probes: Sequence[float] = (), track_coupling=None) -> RunResult:
    """Run a vehicle along a track (rigid, or flexible if the track names a structure) at constant
    speed, or following a cruise-control speed profile, and write a run folder.

    Parameters
    ----------
    vehicle : Vehicle or str or path
        Vehicle, or name/path for :func:`vtihomolog.definitions.load_vehicle`.
    track : Track or str or path
        Track, or name/path for :func:`vtihomolog.track.track_loader.load_track`.
    speed : float or None
        Constant running speed [m/s], > 0. Ignored (may be None) with ``speed_profile``.
    variant : str or None
        Vehicle variant when loading by name.
    out_dir : str or path or None
        Run folder to write (replaced if it exists); None keeps the result in memory only.
    duration, distance : float or None
        Recorded duration [s] or distance [m] (at most one); default: until the leading
        wheelset is 1 m before the track end.
    dt : float
        Time step [s].
    output_rate : float
        Output sampling rate [Hz], >= 200.
    contact : ContactSettings or None
        Wheel-rail contact settings (default
        :class:`vtihomolog.contact.wheel_rail.ContactSettings()`: Polach dry, numba kernel).
    seed : int or None
        Irregularity seed (replaces the track file's seed of generated irregularities).
    settle_time : float
        Simulated settling time before the outputs start [s].
    start : float or None
        Track coordinate of the vehicle reference point (carbody centre) when the outputs
        start [m]; default: rear wheelset 1 m after the track start at the start of settling.
    initial_lateral_offset : float
        Lateral offset of every wheelset at the start (track frame, positive left) [m].
    irregularities : IrregularitySet or None
        Use these instead of the track's own.
    extra_providers : sequence of ForceProvider
        Additional force providers (e.g. test loads), called after the contact each step.
    progress : callable or None
        ``progress(s, t)`` called at the output rate (e.g. :class:`vtihomolog.progress.Progress`).
    checkpoint_interval : float
        Wall time between partial run-folder writes [s] (0: none).
    spectral_radius : float
        Generalised-alpha spectral radius at infinity [-].
    static_loads : dict or None
        Static wheel loads Q0 per wheel label (``w1l`` ...) [N] for the metadata; default:
        computed by :func:`vtihomolog.check.check_vehicle`.
    contact_predictor : bool
        Evaluate the contact at the predicted end-of-step state (:class:`StepPredictor`, default).
    output_averaging : bool
        Record Q, Y, N as means over the output period (anti-aliasing, default) instead of
        samples.
    newton_tolerance : float
        Newton absolute tolerance on the residual norm [N].
    newton_relative_tolerance : float
        Newton tolerance relative to the initial residual of a step [-].
    speed_profile : vtihomolog.track.cruise_control.CruiseProfile or None
        Cruise control (seed 003 §5): the driven wheelsets follow the profile
        (:class:`ProfileTravel`); the settling phase runs at its speed at ``start``, the
        recorded duration is the profile's time to cover ``distance``. None: constant speed.
    profile_settings : dict or None
        How the profile was made (e.g. ``CruiseSettings.as_kwargs()``), for the metadata.
    track_probes : sequence of float
        Flexible track only: track coordinates [m] of the pads and support points whose time
        series are recorded (:class:`RunSettings`).
    track_coupling : CouplingOptions or None
        Flexible track only: window and coupling settings (:class:`RunSettings`).

    Returns
    -------
    RunResult
        ``success`` False with ``stop`` set if the run stopped early; the outputs up to the
        stop are kept (and written with ``complete = false``).

    Raises
    ------
    DefinitionError
        Invalid inputs (see :func:`prepare_case`).
    ModelBuildError
        The model or the contact cannot be built, or the vehicle cannot be placed.
    """
    case = prepare_case(vehicle, track, speed, variant, duration=duration, distance=distance,
                        dt=dt, output_rate=output_rate, contact=contact, seed=seed,
                        settle_time=settle_time, start=start,
                        initial_lateral_offset=initial_lateral_offset,
                        checkpoint_interval=checkpoint_interval, spectral_radius=spectral_radius,
                        contact_predictor=contact_predictor, output_averaging=output_averaging,
                        newton_tolerance=newton_tolerance,
                        newton_relative_tolerance=newton_relative_tolerance,
                        speed_profile=speed_profile, track_probes=track_probes,
                        track_coupling=track_coupling)
    return execute(case, out_dir, irregularities=irregularities, extra_providers=extra_providers,
                   progress=progress, static_loads=static_loads,
                   profile_settings=profile_settings)


def is_flexible_structure(structure: str) -> bool:
    """True if ``structure`` (name or file of a track structure, "" for none) is flexible."""
    if not structure:
        return False
    from vtihomolog.definitions.track_structure import TrackKind
    from vtihomolog.track.flexible.loader import load_track_structure
    return load_track_structure(structure).kind is not TrackKind.RIGID


def execute(case: RunCase, out_dir=None, *, irregularities=None, extra_providers: Sequence = (),
            progress: Callable | None = None, static_loads: dict | None = None,
            profile_settings: dict | None = None) -> RunResult:
    """Simulate a prepared :class:`RunCase` and write its run folder (see :func:`run_case`)."""
    from vtihomolog.contact.wheel_rail import WheelRailContact
    from vtihomolog.engine import (BodyState, EngineOptions, ForceCoupling, build_vehicle_model,
                                   engine_version)
    from vtihomolog.engine.state import StepClock
    from vtihomolog.track.track_loader import track_irregularities

    vehicle, trk, settings, speed = case.vehicle, case.track, case.settings, case.speed
    x = np.array([b.position[0] for b in vehicle.bodies])
    x_ref = x[reference_body(vehicle)]
    s_origin0 = case.start - speed * settings.settle_time - x_ref
    frame = engine_frame(trk, s_origin0)
    irr = irregularities if irregularities is not None else track_irregularities(trk)

    options = EngineOptions(supports=False, drivers=True, spectral_radius=settings.spectral_radius,
                            newton_absolute_tolerance=settings.newton_tolerance,
                            newton_relative_tolerance=settings.newton_relative_tolerance,
                            sensor_period=1.0 / settings.output_rate)
    travel = (ProfileTravel(case.speed_profile, case.start, settings.settle_time)
              if case.speed_profile is not None else None)
    if travel is None:
        model = build_vehicle_model(vehicle, speed, options)
    else:
        model = build_vehicle_model(vehicle, speed, options, travel=travel.travel,
                                    travel_rate=travel.rate)
    body_index = {b.name: model.body_index(b.name) for b in vehicle.bodies}
    flexible = is_flexible_structure(trk.structure)
    if flexible:
        # rails on pads over sleepers/slab in a moving window (vtihomolog.track.flexible): the
        # composite provider feeds the rail motion under each wheel into the contact and the
        # rail loads into the track, once per step
        from vtihomolog.track.flexible.coupling import (ContactTime, CouplingOptions,
                                                        flexible_contact_for)
        every = max(1, int(round(1.0 / (settings.output_rate * settings.dt))))
        track_provider = flexible_contact_for(vehicle, trk, trk.structure, irr, case.contact,
                                              body_index, settings.dt, origin_s=s_origin0,
                                              options=dataclasses.replace(
                                                  settings.track_coupling or CouplingOptions(),
                                                  history_every=every,
                                                  # the rail state at the time of the predicted
                                                  # vehicle state (end of step), see below
                                                  contact_time=(ContactTime.END
                                                                if settings.contact_predictor
                                                                else ContactTime.START),
                                                  pad_series_s=settings.track_probes,
                                                  probe_s=settings.track_probes))
        wrc = track_provider.contact
    else:
        wrc = WheelRailContact.for_vehicle(vehicle, trk, irr, case.contact, body_index,
                                           origin_s=s_origin0)
        track_provider = wrc

    # ---- placement: on the track, moving, lowered onto the (undeflected) rails
    dz, roll = place_on_rails(wrc, vehicle, trk, s_origin0, speed, case.initial_lateral_offset,
                              frame, BodyState)
    pos, R, vel, om = initial_state(vehicle, trk, s_origin0, speed, dz, case.initial_lateral_offset,
                                    *frame, roll=roll)
    if flexible:
        # the track starts in its static deflection under these wheel loads; the vehicle is
        # lowered onto the deflected rails body by body (a second rigid lowering would not do)
        track_provider.initialise_static(BodyState(0.0, pos, R, vel, om))
        pos[:, 2] += track_provider.vertical_offsets(vehicle, body_index)
    model.set_initial_state(pos, R, vel, om)
    wrc.reset()
    # the one place that works out the start and size of each engine step attempt (retried and
    # halved steps); called first, every later provider of this run reads it
    clock = StepClock(settings.dt)
    model.add_force_provider(clock)
    if settings.contact_predictor and model.options.coupling is ForceCoupling.PRE_STEP:
        model.add_force_provider(StepPredictor(track_provider, settings.dt, fraction=1.0,
                                               clock=clock))
    else:
        model.add_force_provider(track_provider)
    for p in extra_providers:
        model.add_force_provider(p)

    q0 = static_loads if static_loads is not None else static_wheel_loads(vehicle)
    run_assumptions = [
        {"key_path": "run.settle_time", "value": f"{settings.settle_time:g} s",
         "reason": "settling phase after the placement on the track, simulated but excluded "
                   "from the outputs", "unconfirmed": False},
        {"key_path": "run.placement",
         "value": (f"every wheelset on its own rails (lifts "
                   f"{', '.join(f'{v * 1e3:+.3f}' for v in getattr(roll, 'lift', {}).values()) or 'none'}"
                   f" mm), then the vehicle lowered by {dz * 1e3:.4f} mm"),
         "reason": "each wheelset lifted and rolled until both wheels touch their rails "
                   "(irregularities included), frames and carbodies following their supports, "
                   "then the Hertz contact forces carry the weight (root of sum F_z = m g)",
         "unconfirmed": False},
        {"key_path": "run.contact_coupling",
         "value": "end-of-step predictor" if settings.contact_predictor else "start of step",
         "reason": "numerical scheme: contact forces held constant over a step (staggered "
                   "coupling), evaluated at the state predicted to the end of the step, where the "
                   "implicit integrator applies them (no first-order lag)",
         "unconfirmed": False},
        {"key_path": "run.output_averaging",
         "value": ("Q, Y, N: mean over the output period centred on the sample time"
                   if settings.output_averaging else "Q, Y, N: instantaneous samples"),
         "reason": "anti-aliasing: the wheel loads carry the wheelset-on-Hertz-spring resonance "
                   "(100-250 Hz), which instantaneous 200 Hz samples fold below 20 Hz "
                   "(docs/performance.md section 4)", "unconfirmed": False},
        {"key_path": "run.driver", "value": "simple driver on the vehicle's motor wheelsets, "
                                            "others free",
         "reason": ("constant speed, seed 003 Eqs. 7-10" if travel is None else
                    "cruise control: phi(t) = s(t) / r0 from the speed profile, seed 003 §5 and "
                    "Eqs. 7-10 with omega t replaced by the profile"), "unconfirmed": False},
    ]
    profile_meta = {}
    if travel is not None:
        run_assumptions.append(
            {"key_path": "run.speed", "value": "cruise",
             "reason": "speed along the track minimising the non-compensated acceleration "
                       "within the line limits and the acceleration limits "
                       "(vtihomolog.track.cruise_control); settling at the profile speed at "
                       "the output start", "unconfirmed": False})
        from vtihomolog.definitions.campaign import CRUISE_DEFAULTS
        for key, val in (profile_settings or {}).items():
            d = CRUISE_DEFAULTS.get(key)
            if d is not None and val == d[0]:
                run_assumptions.append({"key_path": f"run.cruise.{key}", "value": d[1],
                                        "reason": d[2], "unconfirmed": True})
        prof = case.speed_profile
        profile_meta = {"speed_profile": {
            "law": "cruise",
            "settings": dict(profile_settings or {}),
            "s [m]": np.asarray(prof.s, float).tolist(),
            "speed [m/s]": np.asarray(prof.speed, float).tolist(),
            "acceleration [m/s^2]": np.asarray(prof.acceleration, float).tolist(),
            "limit [m/s]": np.asarray(prof.limit, float).tolist(),
            "target [m/s]": [float(x) if np.isfinite(x) else None
                             for x in np.asarray(prof.target, float)],
            "settle_speed [m/s]": travel.v0,
            "profile_time_at_start [s]": travel.tau0,
            "recorded_duration [s]": case.duration}}
    run_assumptions += [{"key_path": "engine", "value": a, "reason": "engine model choice",
                         "unconfirmed": False} for a in getattr(model, "assumptions", [])]
    versions = {"exudyn": engine_version()}
    holder: dict = {"stop": None, "wall": None, "cpu": None}

    def assemble(message: str, complete: bool, sensors=None) -> RunFolder:
        signals = build_signals(rec, vehicle, model, sensors)
        if flexible:
            for name, values in flexible_track_columns(track_provider.history(), vehicle,
                                                       signals.index.to_numpy()).items():
                signals[name] = values
        events = contact_loss_events(signals)
        st = holder["stop"]
        if st is not None:
            events.append({"kind": st.reason.value, "time": st.time, "position": st.position,
                           "detail": st.detail})
        meta = build_metadata(case, versions, wrc, irr, q0, run_assumptions,
                              clearance_jacobian=model.clearance_jacobian(),
                              extra={"wall_time [s]": holder["wall"], "cpu_time [s]": holder["cpu"],
                                     "placement_dz [m]": dz,
                                     "placement_roll [rad]": {vehicle.bodies[w].name: r
                                                              for w, r in roll.items()},
                                     "engine_origin_s [m]": s_origin0,
                                     "step_control": clock.summary(),
                                     **profile_meta,
                                     **({"flexible_track": track_provider.metadata()}
                                        if flexible else {})})
        tables = {}
        if flexible:
            tables = flexible_track_tables(track_provider.passage_outputs(), settings.track_probes)
            meta["flexible_track_passage"] = flexible_track_passage_summary(tables)
        return RunFolder(signals=signals, metadata=meta, events=events, complete=complete,
                         message=message, tables=tables)

    def checkpoint():
        if out_dir is not None:
            write_run_folder(out_dir, assemble("running: partial checkpoint (accelerations are "
                                               "written at the end)", False))

    rec = _Recorder(model, wrc, vehicle, trk, speed, settings.settle_time, 1.0 / settings.output_rate,
                    case.start - speed * settings.settle_time, frame[0], frame[1], progress,
                    checkpoint, settings.checkpoint_interval,
                    dt=settings.dt,
                    step_offset=-1 if model.options.coupling is ForceCoupling.PRE_STEP else 0,
                    average_forces=settings.output_averaging, clock=clock)
    model.add_force_provider(rec)

    total = settings.settle_time + case.duration
    t0 = _time.perf_counter()
    c0 = _time.process_time()
    stop: StopInfo | None = None
    sensors = None
    try:
        sensors = model.simulate(total, settings.dt)
    except SimulationStopped as exc:
        stop = rec.stop if rec.stop is not None else StopInfo(exc.info.reason, exc.info.time,
                                                              float(rec.s_last), exc.info.detail)
        sensors = exc.partial
    except KeyboardInterrupt:
        stop = StopInfo(StopReason.INTERRUPTED, float(rec.t_last), float(rec.s_last),
                        "keyboard interrupt")
    except Exception as exc:  # noqa: BLE001 - an error raised inside a callback
        # Exudyn turns an exception raised in a Python callback (e.g. the contact's "a wheelset
        # left the track") into its own error type; the engine then has no partial result, but
        # what the recorder holds is kept and the folder says why
        stop = StopInfo(StopReason.DIVERGED if isinstance(exc, ValueError) else StopReason.SOLVER_FAILED,
                        float(rec.t_last), float(rec.s_last),
                        f"{type(exc).__name__} in a callback: {str(exc).splitlines()[0] if str(exc) else ''}"
                        + "".join(f" | {line.strip()}" for line in str(exc).splitlines()[1:3]))
    wall = _time.perf_counter() - t0
    holder["wall"] = wall
    # CPU time of this process: on a shared machine less scattered than the wall time
    holder["cpu"] = _time.process_time() - c0
    holder["stop"] = stop
    # a run that ended normally accepted its last attempt; a stopped one did not complete it
    # (solver failure, stop requested in the pre-step callback, exception in a callback)
    clock.finish(stop is None)
    rec.finish(stop is None)
    if stop is None:
        message = "ok"
    else:
        message = (f"stopped: {stop.reason.value} at t = {stop.time:.4f} s, s = {stop.position:.2f} m"
                   + (f" ({stop.detail})" if stop.detail else ""))
    run = assemble(message, stop is None, sensors)
    folder = write_run_folder(out_dir, run) if out_dir is not None else None
    sim_t = float(sensors.end_time) if sensors is not None else float(rec.t_last)
    steps = clock.summary()
    solver = ({"steps": sensors.steps, "newton_iterations": sensors.newton_iterations,
               "jacobian_updates": sensors.jacobian_updates} if sensors is not None else {})
    solver.update({"cpu_time": holder["cpu"],
                   "attempts": steps["attempts [-]"], "accepted_steps": steps["accepted_steps [-]"],
                   "retried_steps": steps["retried_steps [-]"],
                   "halved_steps": steps["halved_steps [-]"]})
    return RunResult(stop is None, message, stop, folder, run, wall, sim_t, solver)


def _probe_list(value) -> tuple:
    if isinstance(value, bool):
        raise ValueError("a list of track coordinates is needed")
    if isinstance(value, (int, float)):
        return (float(value),)
    return tuple(float(x) for x in str(value).replace(";", ",").split(",") if x.strip())


def _as_bool(value) -> bool:
    if not isinstance(value, bool):
        raise ValueError("true or false is needed")
    return value


def _as_float(value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError("a number is needed")
    return float(value)


#: fields of the flexible-track window that a campaign sets with ``run.options.track_window``
#: (:class:`vtihomolog.track.flexible.coupling.CouplingOptions`), all lengths [m]
TRACK_WINDOW_FIELDS = ("rear_length", "front_length", "absorbing_length")


class _OptionError(ValueError):
    """A bad entry inside a group option: ``key`` is its path below the option."""

    def __init__(self, message: str, key: str | None = None, suggestion: str | None = None):
        super().__init__(message)
        self.key = key
        self.suggestion = suggestion


def _length(value, key: str) -> float:
    """A length [m]: a number in metres or a text with a length unit (``"12 m"``)."""
    from vtihomolog.definitions.units import to_si
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise _OptionError(f"a length is needed (a number in m or a text like '12 m'), got "
                           f"{value!r}", key)
    if isinstance(value, str):
        try:
            x = float(to_si(value, "length"))
        except DefinitionError as exc:
            raise _OptionError(f"{value!r} is not a length: {exc.reason}", key) from exc
    else:
        x = float(value)
    if not math.isfinite(x):
        raise _OptionError(f"must be a finite length, got {value!r}", key)
    return x


def track_window_options(value):
    """The flexible-track window of a campaign's ``run.options.track_window``.

    Parameters
    ----------
    value : mapping or tuple of (str, value) pairs
        Some of :data:`TRACK_WINDOW_FIELDS`: ``rear_length`` and ``front_length`` (track
        modelled behind the rearmost and ahead of the leading wheelset, absorbing zone included
        [m]) and ``absorbing_length`` (absorbing zone at each window end [m]); numbers in m or
        texts with a length unit. Fields not given keep the defaults of
        :class:`~vtihomolog.track.flexible.coupling.CouplingOptions`.

    Returns
    -------
    CouplingOptions
        With the given window lengths; the other fields at their defaults (the run sets its
        own ``history_every``, ``contact_time`` and probes).

    Raises
    ------
    ValueError
        (:class:`_OptionError`, with the key below the option and the closest valid field) An
        unknown field, a value that is not a length, ``absorbing_length < 0``, or a rear or
        front length not longer than the absorbing zone (the window must keep track outside
        its absorbing zones; :class:`~vtihomolog.track.flexible.window.MovingWindowTrack`
        refuses it too).
    """
    from vtihomolog.definitions.units import closest
    from vtihomolog.track.flexible.coupling import CouplingOptions
    if isinstance(value, tuple) and all(isinstance(p, tuple) and len(p) == 2 for p in value):
        items = dict(value)
    elif isinstance(value, dict):
        items = dict(value)
    else:
        raise _OptionError(f"a mapping of {', '.join(TRACK_WINDOW_FIELDS)} in m is needed, got "
                           f"{value!r}")
    if not items:
        raise _OptionError(f"give at least one of {', '.join(TRACK_WINDOW_FIELDS)} [m]")
    lengths = {}
    for key, val in items.items():
        if key not in TRACK_WINDOW_FIELDS:
            raise _OptionError(f"unknown track window field {key!r}; valid: "
                               f"{list(TRACK_WINDOW_FIELDS)}", str(key),
                               closest(str(key), TRACK_WINDOW_FIELDS))
        lengths[key] = _length(val, key)
    default = CouplingOptions()
    full = {k: lengths.get(k, getattr(default, k)) for k in TRACK_WINDOW_FIELDS}
    if full["absorbing_length"] < 0:
        raise _OptionError(f"must be >= 0 m, got {full['absorbing_length']:g} m", "absorbing_length")
    for k in ("rear_length", "front_length"):
        if not full[k] > full["absorbing_length"]:
            given = "" if "absorbing_length" in lengths else " (default)"
            raise _OptionError(f"{k} = {full[k]:g} m must be longer than the absorbing zone "
                               f"absorbing_length = {full['absorbing_length']:g} m{given}: the "
                               "window needs track outside its absorbing zones",
                               k if k in lengths else "absorbing_length")
    return dataclasses.replace(default, **full)


#: ``run.options`` of a campaign that :func:`run_campaign_case` passes on to :func:`run_case`
#: (SI units: m, s, N; ``track_probes`` as a comma-separated text of track coordinates [m];
#: ``track_window`` a mapping of :data:`TRACK_WINDOW_FIELDS` in m).
CAMPAIGN_RUN_OPTIONS = {
    "settle_time": _as_float, "start": _as_float, "initial_lateral_offset": _as_float,
    "spectral_radius": _as_float, "checkpoint_interval": _as_float,
    "contact_predictor": _as_bool, "output_averaging": _as_bool,
    "newton_tolerance": _as_float, "newton_relative_tolerance": _as_float,
    "track_probes": _probe_list, "track_window": track_window_options,
}
#: campaign option -> :func:`run_case` keyword, where they differ
CAMPAIGN_OPTION_KEYWORDS = {"track_window": "track_coupling"}
#: options that need a flexible track structure
_FLEXIBLE_ONLY_OPTIONS = ("track_window", "track_probes")


def campaign_run_options(case) -> dict:
    """The ``run.options`` of a campaign case as :func:`run_case` keyword arguments.

    ``track_window`` becomes ``track_coupling`` (a
    :class:`~vtihomolog.track.flexible.coupling.CouplingOptions`, :func:`track_window_options`).

    Raises
    ------
    DefinitionError
        An unknown option (the message names the closest valid one) or a value of the wrong
        kind; the error names the campaign file and the key path ``run.options.<name>``
        (``run.options.track_window.<field>`` inside the window).
    """
    from vtihomolog.definitions.units import closest

    file = getattr(case, "campaign_file", None) or None
    out = {}
    for name, value in case.settings.options:
        conv = CAMPAIGN_RUN_OPTIONS.get(name)
        if conv is None:
            raise DefinitionError(f"unknown run option {name!r}; valid: {sorted(CAMPAIGN_RUN_OPTIONS)}",
                                  file, f"run.options.{name}", closest(name, CAMPAIGN_RUN_OPTIONS))
        try:
            converted = conv(value)
        except _OptionError as exc:
            path = f"run.options.{name}" + (f".{exc.key}" if exc.key else "")
            raise DefinitionError(f"run option {path.split('.', 2)[2]}: {exc}", file, path,
                                  exc.suggestion) from exc
        except (TypeError, ValueError) as exc:
            raise DefinitionError(f"run option {name} = {value!r}: {exc}", file,
                                  f"run.options.{name}") from exc
        out[CAMPAIGN_OPTION_KEYWORDS.get(name, name)] = converted
    return out


def check_campaign_case(case) -> None:
    """Refuse bad ``run.options`` of a campaign case before simulating (see
    :func:`campaign_run_options`); ``track_window`` and ``track_probes`` also need a flexible
    track structure for the case."""
    campaign_run_options(case)
    names = [n for n, _ in case.settings.options if n in _FLEXIBLE_ONLY_OPTIONS]
    if names:
        structure = getattr(case, "structure_file", None) or ""
        if not is_flexible_structure(structure):
            raise DefinitionError(
                f"run option {names[0]} needs a flexible track structure, but run "
                f"{getattr(case, 'label', case)} is on rigid track (exclude its rigid runs, or "
                "run them in a campaign without this option)",
                getattr(case, "campaign_file", None) or None, f"run.options.{names[0]}")


def run_campaign_case(case, out_dir) -> None:
    """Campaign run function: simulate one :class:`vtihomolog.definitions.campaign.RunCase`.

    The contract of :func:`vtihomolog.campaign.run_campaign`: write the run folder at
    ``out_dir``; a run that stops early (derailment, divergence) raises
    :class:`~vtihomolog.errors.SimulationStopped` after its incomplete folder is written, so the
    campaign records the reason and goes on.

    Parameters
    ----------
    case : vtihomolog.definitions.campaign.RunCase
        Vehicle, variant, track (with the campaign's structure and seed applied), speed [m/s],
        run settings (distance [m], duration [s], time step [s], output rate [Hz]).
    out_dir : path
        Run folder to write.

    Raises
    ------
    vtihomolog.errors.DefinitionError
        Invalid inputs; for cruise control (``case.speed`` None) the profile is
        ``cruise_profile(case.load_track(), **case.cruise.as_kwargs())``
        (:mod:`vtihomolog.track.cruise_control`), realised through the simple driver.
    vtihomolog.errors.SimulationStopped
        If the run stopped before its end.
    """
    options = campaign_run_options(case)
    profile, psettings = None, None
    if case.speed is None:
        from vtihomolog.definitions.campaign import CruiseSettings
        from vtihomolog.track.cruise_control import cruise_profile
        psettings = (case.cruise if case.cruise is not None else CruiseSettings()).as_kwargs()
        profile = cruise_profile(case.load_track(), **psettings)
    s = case.settings
    kwargs = {"distance": s.distance, "duration": s.duration, "seed": case.seed}
    if s.time_step is not None:
        kwargs["dt"] = s.time_step
    if s.output_rate is not None:
        kwargs["output_rate"] = s.output_rate
    result = run_case(case.load_vehicle(), case.load_track(), case.speed, case.variant, out_dir,
                      speed_profile=profile, profile_settings=psettings, **kwargs, **options)
    if result.stop is not None:
        raise SimulationStopped(result.stop)


run_campaign_case.check_case = check_campaign_case
