"""Coupling of the flexible track (moving window) to the vehicle through the force callback.

:class:`FlexibleTrackContact` is one force provider (the engine's
:class:`~vtihomolog.engine.state.ForceProvider` protocol) made of the wheel–rail contact
(:class:`~vtihomolog.contact.wheel_rail.WheelRailContact`) and the moving-window FE track
(:class:`~vtihomolog.track.flexible.window.MovingWindowTrack`). Per engine step (pre-step
callback, vehicle state at the start of the step ``t_n``):

1. **Rail state at the wheels.** The track (state at ``t_n``) is sampled at the predicted contact
   coordinate of every wheel (rail 0 under the left wheel, rail 1 under the right), and turned
   into what the contact geometry takes (:class:`~vtihomolog.contact.wheel_rail.RailState`, track
   axes): the rail profile origin (top of rail on the rail centre line, ``head_height`` above the
   rail's torsion centre) moves by ``u_y = v - h phi`` laterally and ``u_z = w`` vertically, and
   the profile rolls by ``phi`` about it (point kinematics ``u_y = v - dz phi``,
   ``u_z = w + dy phi`` of the FE model). Rail roll and gauge widening therefore move the contact
   points and change the contact angles and rolling radii.
2. **Contact.** :meth:`WheelRailContact.compute` gives the loads on the wheelsets.
3. **Track step.** The equal and opposite loads on the rails
   (:meth:`WheelRailContact.rail_loads`, track axes) are combined per wheel (lateral and vertical
   sums; the vertical force acts at the load-weighted lateral position of the tread and flange
   points on the rail, so the torque about the torsion centre is kept) and advance the track one
   Newmark step to ``t_{n+1}`` at the wheel positions predicted for ``t_{n+1}``
   (``s_{n+1} = 2 s_n - s_{n-1}``); the window follows the leading wheelset by whole cells.

This is the staggered (explicit, one-step-lagged) coupling of the force callback with the same
step for both sub-systems: the vehicle carries the contact forces of ``t_n`` over its step, the
track gets them as its end-of-step load. With the vehicle state predicted to ``t_{n+1}``
(``ContactTime.END``, what ``run_case`` uses) the track steps first and, by default, takes the
contact force implicitly on its side (:class:`RailSide`): the load is linearised in the rail
motion under the wheels and solved for with the track step, with one Newton iteration, so stiff
flange contact on the light rail head needs no smaller step; the contact then sees the rails at
``t_{n+1}``. Its convergence with the step size is tested in
``tests/integration/test_flexible_coupling.py``. Optionally the track advances only every
``substeps``-th vehicle step with the step ``substeps * dt`` (loads averaged over the
skipped steps; rail state between track steps linearly extrapolated from the last track state
and its velocity).

References
----------
[1] Xu L., Xin L., Yu Z., Zhu Z. (2020) Construction of a dynamic model for the interaction
    between the versatile tracks and a vehicle. Engineering Structures 206, 110067 (seed 000:
    wheel–rail forces on the FE track at the moving contact points through the shape functions,
    moving-window "infinite" track, §3).
[2] Zhai W., Wang K., Cai C. (2009) Fundamentals of vehicle–track coupled dynamics. Vehicle
    System Dynamics 47(11), 1349–1376 (rail vertical, lateral and torsional motion entering the
    wheel–rail contact geometry; dynamic gauge widening).
[3] Magalhães H., Ambrósio J., Pombo J. (2016) Proc IMechE Part K 230(3), 251–267 (seed 003: the
    contact force provider of the multibody vehicle).
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from vtihomolog.contact.wheel_rail import _C
from vtihomolog.definitions.track_structure import TrackStructure
from vtihomolog.errors import DefinitionError, ModelBuildError
from vtihomolog.track.flexible.assembly import BZ, W as _W_COMP
from vtihomolog.track.flexible import _coupled_kernel as ck
from vtihomolog.track.flexible.stepper import (Backend, RailLoads, generalised_loads,
                                               newmark_spectral_radius)
from vtihomolog.track.flexible.window import (BACKLOG_TOLERANCE, DEFAULT_ABSORBING_ALPHA,
                                              DEFAULT_ABSORBING_LENGTH, DEFAULT_FRONT_LENGTH,
                                              DEFAULT_REAR_LENGTH, MovingWindowTrack)

__all__ = ["FlexibleTrackContact", "CouplingOptions", "ContactTime", "RailSide", "flexible_contact_for",
           "GAUGE_DEPTH", "GRID_TOLERANCE", "DEFAULT_RAIL_ITERATIONS", "DEFAULT_NEWMARK_GAMMA",
           "grid_cell", "grid_step"]

#: column of the contact's per-point work array that flags a point in contact
_IN_CONTACT = _C["in_contact"]

#: Depth of the gauge point below the rail top for the dynamic gauge widening [m] (EN 13848-1).
GAUGE_DEPTH = 0.014

#: Largest distance of an engine time from the dt grid that still counts as on the grid, as a
#: fraction of dt [-]. The engine accumulates its time (t += dt), so t_n drifts from n dt by
#: round-off growing like n^2 eps dt (4.7e-6 dt after 480 000 steps of 1.25e-5 s); a halved
#: step's times are at least dt / 2**6 (the engine's halving bound) off the grid.
GRID_TOLERANCE = 1e-3


#: Track steps per engine step with the implicit rail side (CouplingOptions.rail_iterations):
#: two (one Newton iteration) put the lateral flange force of the detailed LRV entering the
#: R 150 m curve of mountain_3km at dt = 1e-4 s within 1 % of the dt = 2.5e-5 s run (mean,
#: standard deviation, maximum); one gave a maximum 43 % high (docs/track_structures.md).
DEFAULT_RAIL_ITERATIONS = 2
#: Most track steps per engine step with the implicit rail side (CouplingOptions.
#: rail_iterations_max) when none is asked for: DEFAULT_RAIL_ITERATIONS, i.e. no settling
#: iterations by default. The settling iterations (up to 4 solves until the rail motion settles
#: to 1e-7 m) removed the flange-root chatter of the detailed LRV on the first 290 m of the
#: whole-line 40 km/h run (0 instead of 164 one-step separations, 0.021 instead of 0.63 Jacobian
#: updates per step) but not on the whole line (s = 560-640 m: 1217 zero-contact samples
#: against 0 with two fixed solves), so the default stays the validated one (docs/performance.md,
#: "Session 7"). The chatter was a self-excited oscillation of the rail's roll under the flange
#: contact; the track step's numerical damping (DEFAULT_NEWMARK_GAMMA) removes it without more
#: solves.
DEFAULT_RAIL_ITERATIONS_MAX = DEFAULT_RAIL_ITERATIONS
#: Settling criterion of the iterations beyond rail_iterations: largest change of the rail
#: motion under any wheel between the last two local solves [m] (lateral, vertical, and roll
#: times the load height; CouplingOptions.rail_tolerance). 1e-7 m is ~0.15 % of a 25 kN flange
#: force through the Hertz stiffness 3N/(2 delta) ~ 3.7e8 N/m; 1e-6 m still left 4 one-step
#: separations and 0.26 Jacobian updates per step on those 290 m (1e-7 m: none, 0.021).
DEFAULT_RAIL_TOLERANCE = 1.0e-7

#: Newmark gamma of the coupled track step (CouplingOptions.newmark_gamma), with beta = gamma / 2
#: (unconditionally stable; the rail's Newmark velocity update needs gamma = 2 beta). With the
#: average-acceleration rule (0.5), which adds no damping at any omega dt, the rail's roll under
#: a flange-root contact (roll modes from ~680 Hz, omega dt 1-3 at 2e-4 s, 4-14 % pad damping)
#: oscillated self-excited at ~2 kHz (estimated) by +-1 mrad from step to step; the contact
#: point moved over the flange root with it and the leading outer wheels lost contact for single
#: steps (164 times on the first 290 m of the study's 40 km/h run at dt = 2e-4 s, 7631 at 1e-4 s:
#: more as the step shrinks), with 0.6 Jacobian updates per step of the vehicle. 0.55 (spectral
#: radius 0.980 at omega dt = 1, stepper.newmark_spectral_radius) removes it at 2e-4, 1e-4 and
#: 5e-5 s and leaves a 100 Hz motion at 2e-4 s a damping ratio of ~0.3 %; docs/performance.md,
#: "Session 8".
DEFAULT_NEWMARK_GAMMA = 0.55

#: the implicit rail side in one compiled call (``_coupled_kernel``) where the contact and the
#: track are compiled; False runs the same operations as Python calls (the reference path of
#: tests/integration/test_flexible_fused_step.py)
FUSED_IMPLICIT_STEP = True


def grid_cell(t: float, dt: float) -> int:
    """Index n of the dt-grid cell ``[n dt, (n+1) dt)`` that contains engine time t.

    Times within ``GRID_TOLERANCE dt`` below a grid point count as that point (the engine's
    accumulated round-off).

    Parameters
    ----------
    t : float
        Engine time [s].
    dt : float
        Engine time step [s].
    """
    return int(np.floor(t / dt + GRID_TOLERANCE))


def grid_step(t, dt: float):
    """Index of the engine grid step at time t and whether t is on the grid.

    Parameters
    ----------
    t : float or array_like
        Engine time [s].
    dt : float
        Engine time step [s].

    Returns
    -------
    n : int or ndarray of int
        Nearest grid index ``round(t / dt)`` [-].
    on_grid : bool or ndarray of bool
        ``|t - n dt| <= GRID_TOLERANCE dt``.
    """
    t_arr = np.asarray(t, dtype=float)
    n = np.rint(t_arr / dt).astype(np.int64)
    on = np.abs(t_arr - n * dt) <= GRID_TOLERANCE * dt
    if t_arr.ndim == 0:
        return int(n), bool(on)
    return n, on


class ContactTime(enum.Enum):
    """When, within an engine step ``t_n -> t_{n+1}``, the vehicle state given to the
    provider belongs (the rail state is taken at the same time).

    START: the state at ``t_n`` (the engine's plain pre-step state): the contact sees the
    track at ``t_n``, then the track steps to ``t_{n+1}``.
    END: a state predicted to ``t_{n+1}`` (``vtihomolog.simulate.StepPredictor`` with
    fraction 1, the default of ``run_case``): the track first steps to ``t_{n+1}`` (loads
    extrapolated from the last two contact evaluations), then the contact sees it there.
    """

    START = "start_of_step"
    END = "end_of_step"


class RailSide(enum.Enum):
    """How the track step takes the contact force on the rails (``ContactTime.END`` only).

    EXPLICIT: the load extrapolated from the last two contact evaluations, ``2 F_n - F_{n-1}``
    (one contact evaluation per step).
    IMPLICIT: the contact is first evaluated on the predicted vehicle state and the rails at
    ``t_n`` (load ``F_0``, stiffness ``K_c``); the track step takes ``F_0 - K_c (r_{n+1} -
    r_n)`` with ``r_{n+1}``, the rail motion under the wheel, solved for with the step
    (:meth:`~vtihomolog.track.flexible.window.MovingWindowTrack.step_implicit`); then the
    contact is evaluated again on the rails at ``t_{n+1}`` for the vehicle (two evaluations
    per step). The explicit form lets the rail head under a stiff contact (flange contact: the
    rail's small lateral mass on the Hertz spring) grow at 1.5-2.5 kHz at dt = 1e-4 and 5e-5
    s, and its extrapolation doubles every jump of the contact load (contact moving between
    tread, gauge corner and flange) for one step; the implicit form has neither.
    """

    EXPLICIT = "explicit"
    IMPLICIT = "implicit"


class RailVelocity(enum.Enum):
    """Which rail velocities the contact is given on the implicit rail side (its normal damping
    ``N = N_H - c_n w_n`` and creepages use the rail's velocity at the contact).

    NONE: none; the normal damping then acts on the wheel's velocity against the undeflected
    rail, i.e. against the ground (docs/track_structures.md, "Rail velocity in the contact
    damping").
    VERTICAL: the rail's vertical velocity at the wheel, at ``t_{n+1}`` under the track's
    Newmark rule (``w_dot = gamma / (beta dt) (w - w_n) + (1 - gamma / beta) w_dot_n``) within
    the implicit iterations, linearised in the contact stiffness
    (``WheelRailContact.rail_contact_stiffness(velocity_gain=...)``), and the track's own
    velocity at ``t_{n+1}`` for the vehicle; no lateral or roll rail velocity (their lateral
    creep damping, ~5e5 N s/m on a rail of a few tens of kg, is not linearised and was unstable
    when fed back explicitly).
    """

    NONE = "none"
    VERTICAL = "vertical"


@dataclass(frozen=True)
class CouplingOptions:
    """Settings of :class:`FlexibleTrackContact` (all reported by its ``metadata``).

    Attributes
    ----------
    rear_length, front_length : float
        Track modelled behind the rearmost and ahead of the leading wheelset, absorbing zone
        included [m].
    absorbing_length : float
        Absorbing zone at each window end [m].
    absorbing_alpha : float
        Mass-proportional damping at the very ends [1/s].
    lateral : bool
        Model lateral bending and torsion of the rails (needed for rail roll and gauge widening).
    substeps : int
        Advance the track every ``substeps``-th vehicle step with the step ``substeps * dt``
        (1: every step, the reference).
    pad_every : int
        Evaluate the pad forces (maximum per pad over the passage, time series) and the probes
        every this many vehicle steps.
    history_every : int
        Store the rail motion under the wheels (and the contact's Q and Y if
        ``history_contact``) every this many steps; 0: no history.
    history_contact : bool
        Also store the contact's wheel loads Q and lateral forces Y in the history.
    pad_series_s : tuple of float
        Absolute track coordinates of pads whose force time series is stored (nearest pad,
        both rails) [m].
    probe_s : tuple of float
        Absolute track coordinates at which the sleeper (or slab, or support mass) vertical
        displacement and acceleration are stored while inside the window [m].
    extrapolate_loads : bool
        Give the track the end-of-step load predicted linearly from the contact loads of the
        last two steps (``2 F_n - F_{n-1}``) instead of ``F_n``. The plain one-step lag acts as a
        negative damping ``k_c dt`` of the contact spring on the rail; in a 24 m window it let
        the rail's pinned-pinned mode (~1.4 kHz on the 0.6 m sleeper spacing) grow (wheel-load
        ripple 0.09 -> 0.96 kN in 0.3 s); with the predictor the ripple stays at the 33 Hz
        sleeper-passing level.
    rail_velocity_cutoff : float
        The rail velocities at the contacts given to the contact (relative normal velocity of
        the contact damping, creepages) are low-pass filtered (first order) at this frequency
        [Hz]; 0 passes none, ``inf`` the raw Newmark velocities. The raw velocities contain the
        undamped high-frequency rail modes of the average-acceleration rule, and fed back
        through the contact's normal damping (explicit, one step lagged) they sustained an
        oscillation at about a quarter of the step frequency (2.5 kHz at dt = 1e-4 s, 5.7 kHz at
        5e-5 s: a numerical, not a physical mode).
    track_backend : Backend
        Implementation of the track step (``Backend.NUMBA``: compiled kernel, default;
        ``Backend.NUMPY``: the numpy/scipy reference path; same results to round-off).
    contact_time : ContactTime
        Time of the vehicle state the provider receives (START: ``t_n``, the default for a
        provider registered directly; END: predicted to ``t_{n+1}``, as ``run_case`` does);
        the rail state of the contact is taken at the same time. END needs ``substeps`` 1.
    rail_side : RailSide or None
        Contact force on the rails in the track step (:class:`RailSide`); None: IMPLICIT with
        ``contact_time`` END and ``rail_velocity_cutoff`` 0 (the run default), otherwise
        EXPLICIT (the only one START and rail velocities in the contact support). Resolved in
        :attr:`rail_side_used` (``metadata`` reports it).
    rail_iterations : int or None
        IMPLICIT only: track steps per engine step, each linearised about the rail motion of
        the one before (Newton iterations on the rail motion under the wheels; 1: the single
        linearly implicit step). None: :data:`DEFAULT_RAIL_ITERATIONS` for IMPLICIT, 1
        otherwise. With flange contact the contact point moves over the gauge corner with the
        rail roll, which the linearisation does not see; one iteration more makes dt = 1e-4 s
        reproduce the 2.5e-5 s solution (docs/track_structures.md, "Time-step limit").
        The least number of iterations when ``rail_iterations_max`` allows more.
    rail_iterations_max : int or None
        IMPLICIT only: most track steps per engine step; after ``rail_iterations`` the
        iteration goes on while the rail motion under a wheel changes by more than
        ``rail_tolerance`` between the last two. None: ``rail_iterations`` if that is given
        (a fixed count), else :data:`DEFAULT_RAIL_ITERATIONS_MAX` (= the fixed default count:
        no settling iterations unless asked for).
    rail_tolerance : float or None
        Settling criterion of those iterations [m] (see ``rail_iterations_max``). None:
        :data:`DEFAULT_RAIL_TOLERANCE`.
    rail_velocity : RailVelocity or None
        IMPLICIT only: rail velocities given to the contact (:class:`RailVelocity`). None:
        VERTICAL for IMPLICIT, NONE otherwise (EXPLICIT uses ``rail_velocity_cutoff``).
        Resolved in :attr:`rail_velocity_used`.
    newmark_gamma : float or None
        Newmark gamma of the track step, 0.5 <= gamma <= 1, with beta = gamma / 2 [-]
        (0.5: average acceleration, no numerical damping; larger: damping around
        ``omega dt ~ 1``, see :func:`~vtihomolog.track.flexible.stepper.newmark_spectral_radius`).
        None: :data:`DEFAULT_NEWMARK_GAMMA`. Resolved in :attr:`newmark_gamma_used`.
    """

    rear_length: float = DEFAULT_REAR_LENGTH
    front_length: float = DEFAULT_FRONT_LENGTH
    absorbing_length: float = DEFAULT_ABSORBING_LENGTH
    absorbing_alpha: float = DEFAULT_ABSORBING_ALPHA
    lateral: bool = True
    substeps: int = 1
    pad_every: int = 10
    history_every: int = 0
    history_contact: bool = False
    pad_series_s: tuple = ()
    probe_s: tuple = ()
    extrapolate_loads: bool = True
    rail_velocity_cutoff: float = 0.0
    track_backend: Backend = Backend.NUMBA
    contact_time: ContactTime = ContactTime.START
    rail_side: RailSide | None = None
    rail_iterations: int | None = None
    rail_velocity: RailVelocity | None = None
    rail_iterations_max: int | None = None
    rail_tolerance: float | None = None
    newmark_gamma: float | None = None

    @property
    def newmark_gamma_used(self) -> float:
        """``newmark_gamma``, or :data:`DEFAULT_NEWMARK_GAMMA` when None [-]."""
        return float(DEFAULT_NEWMARK_GAMMA if self.newmark_gamma is None else self.newmark_gamma)

    @property
    def newmark_beta_used(self) -> float:
        """Newmark beta of the track step, ``newmark_gamma_used / 2`` [-]."""
        return 0.5 * self.newmark_gamma_used

    @property
    def rail_velocity_used(self) -> RailVelocity:
        """``rail_velocity``, or its default for the rail side used when None."""
        if self.rail_velocity is not None:
            return self.rail_velocity
        return RailVelocity.VERTICAL if self.rail_side_used is RailSide.IMPLICIT else RailVelocity.NONE

    @property
    def rail_side_used(self) -> RailSide:
        """``rail_side``, or its default for ``contact_time`` when None."""
        if self.rail_side is not None:
            return self.rail_side
        implicit = self.contact_time is ContactTime.END and self.rail_velocity_cutoff == 0.0
        return RailSide.IMPLICIT if implicit else RailSide.EXPLICIT

    @property
    def rail_iterations_used(self) -> int:
        """``rail_iterations``, or its default for the rail side used when None."""
        if self.rail_iterations is not None:
            return int(self.rail_iterations)
        return DEFAULT_RAIL_ITERATIONS if self.rail_side_used is RailSide.IMPLICIT else 1

    @property
    def rail_iterations_max_used(self) -> int:
        """``rail_iterations_max``, or its default (see the class notes) when None."""
        if self.rail_iterations_max is not None:
            return int(self.rail_iterations_max)
        if self.rail_iterations is not None or self.rail_side_used is not RailSide.IMPLICIT:
            return self.rail_iterations_used
        return max(DEFAULT_RAIL_ITERATIONS_MAX, self.rail_iterations_used)

    @property
    def rail_tolerance_used(self) -> float:
        """``rail_tolerance``, or :data:`DEFAULT_RAIL_TOLERANCE` when None [m]."""
        return float(DEFAULT_RAIL_TOLERANCE if self.rail_tolerance is None else self.rail_tolerance)

    def __post_init__(self):
        if self.rail_side is not None and not isinstance(self.rail_side, RailSide):
            raise DefinitionError(f"CouplingOptions.rail_side must be a RailSide, got {self.rail_side!r}")
        if self.rail_side_used is RailSide.IMPLICIT and self.contact_time is not ContactTime.END:
            raise DefinitionError("CouplingOptions.rail_side IMPLICIT needs contact_time END")
        if self.rail_side_used is RailSide.IMPLICIT and self.rail_velocity_cutoff != 0.0:
            raise DefinitionError("CouplingOptions.rail_side IMPLICIT needs rail_velocity_cutoff 0 (its "
                                  "linearisation has no rail-velocity terms); use rail_side EXPLICIT")
        it = self.rail_iterations
        if it is not None and not (isinstance(it, (int, np.integer)) and it >= 1):
            raise DefinitionError(f"CouplingOptions.rail_iterations must be an int >= 1, got {it!r}")
        if self.rail_iterations_used > 1 and self.rail_side_used is not RailSide.IMPLICIT:
            raise DefinitionError("CouplingOptions.rail_iterations > 1 needs rail_side IMPLICIT")
        mx = self.rail_iterations_max
        if mx is not None and not (isinstance(mx, (int, np.integer)) and mx >= self.rail_iterations_used):
            raise DefinitionError("CouplingOptions.rail_iterations_max must be an int >= "
                                  f"rail_iterations ({self.rail_iterations_used}), got {mx!r}")
        if self.rail_iterations_max_used > 1 and self.rail_side_used is not RailSide.IMPLICIT:
            raise DefinitionError("CouplingOptions.rail_iterations_max > 1 needs rail_side IMPLICIT")
        tol = self.rail_tolerance
        if tol is not None and not (isinstance(tol, (int, float)) and np.isfinite(tol) and tol >= 0.0):
            raise DefinitionError(f"CouplingOptions.rail_tolerance must be >= 0 m, got {tol!r}")
        g = self.newmark_gamma
        if g is not None and not (isinstance(g, (int, float)) and not isinstance(g, bool)
                                  and 0.5 <= g <= 1.0):
            raise DefinitionError(f"CouplingOptions.newmark_gamma must be a number in [0.5, 1], got {g!r}")
        if self.rail_velocity is not None and not isinstance(self.rail_velocity, RailVelocity):
            raise DefinitionError(f"CouplingOptions.rail_velocity must be a RailVelocity, got {self.rail_velocity!r}")
        if self.rail_velocity_used is RailVelocity.VERTICAL and self.rail_side_used is not RailSide.IMPLICIT:
            raise DefinitionError("CouplingOptions.rail_velocity VERTICAL needs rail_side IMPLICIT "
                                  "(rail_side EXPLICIT gives rail velocities with rail_velocity_cutoff)")
        if not isinstance(self.contact_time, ContactTime):
            raise DefinitionError(f"CouplingOptions.contact_time must be a ContactTime, got {self.contact_time!r}")
        if self.contact_time is ContactTime.END and self.substeps != 1:
            raise DefinitionError("CouplingOptions.contact_time END needs substeps = 1")
        if not isinstance(self.track_backend, Backend):
            raise DefinitionError(f"CouplingOptions.track_backend must be a Backend, got {self.track_backend!r}")
        if not (self.rail_velocity_cutoff >= 0.0):
            raise DefinitionError(f"rail_velocity_cutoff must be >= 0 Hz, got {self.rail_velocity_cutoff!r}")
        for name in ("substeps", "pad_every"):
            v = getattr(self, name)
            if not (isinstance(v, (int, np.integer)) and v >= 1):
                raise DefinitionError(f"CouplingOptions.{name} must be an int >= 1, got {v!r}")
        if not (isinstance(self.history_every, (int, np.integer)) and self.history_every >= 0):
            raise DefinitionError(f"CouplingOptions.history_every must be an int >= 0, got {self.history_every!r}")


@dataclass
class _Series:
    t: list = field(default_factory=list)
    rows: list = field(default_factory=list)


def slots_unique(rail, slot) -> bool:
    """Whether every (rail, slot) pair occurs once.

    Parameters
    ----------
    rail, slot : ndarray of int (n,)
        Rail index (0, 1, ...) [-] and pad slot [-] of each pad.
    """
    rail = np.asarray(rail, np.int64)
    slot = np.asarray(slot, np.int64)
    # one integer per pair (rail indices 0..R-1): a 1-D unique, 19 us against 96 us with axis=1
    # for 230 pads (timeit)
    key = slot * (int(rail.max(initial=0)) + 1) + rail
    return bool(np.unique(key).size == key.size)


def update_extrema(maximum, minimum, rail, slot, values, unique: bool) -> None:
    """Running maximum and minimum per (rail, slot), in place.

    Parameters
    ----------
    maximum, minimum : ndarray (2, m)
        Extrema so far [unit of ``values``], indexed ``[rail, slot]``; updated.
    rail, slot : ndarray of int (n,)
        Rail index and slot of each value.
    values : ndarray (n,)
        New values (e.g. pad forces [N]).
    unique : bool
        :func:`slots_unique` of ``rail, slot``: True allows plain fancy indexing (one value per
        cell); with repeated cells ``ufunc.at`` (slower) keeps every value.
    """
    if unique:
        maximum[rail, slot] = np.maximum(maximum[rail, slot], values)
        minimum[rail, slot] = np.minimum(minimum[rail, slot], values)
    else:
        np.maximum.at(maximum, (rail, slot), values)
        np.minimum.at(minimum, (rail, slot), values)


class FlexibleTrackContact:
    """Wheel–rail contact on a moving-window flexible track, as one force provider.

    Parameters
    ----------
    contact : WheelRailContact
        Contact provider of the vehicle's wheelsets (its ``rail_state`` is set here each step).
    track : MovingWindowTrack
        Flexible track section, built with the same time step as the engine (``dt *
        options.substeps`` when sub-cycling).
    dt : float
        Engine time step [s].
    options : CouplingOptions or None

    Attributes
    ----------
    bodies : ndarray of int
        The wheelset bodies (those of ``contact``).

    Notes
    -----
    See the module docstring for the per-step scheme. Before the run: place the vehicle on the
    rigid rails, call :meth:`initialise_static` with that state (the track goes to rest in the
    static deflection under its contact loads; the contact sees the deflected rails), then add
    :meth:`vertical_offsets` to the z coordinates and start from that state.
    """

    def __init__(self, contact, track: MovingWindowTrack, dt: float,
                 options: CouplingOptions | None = None):
        self.options = options or CouplingOptions()
        if not dt > 0:
            raise DefinitionError(f"dt must be > 0 s, got {dt!r}")
        if abs(track.stepper.dt - dt * self.options.substeps) > 1e-12 * dt:
            raise ModelBuildError(f"the track steps with {track.stepper.dt:g} s, the coupling needs "
                                  f"dt x substeps = {dt * self.options.substeps:g} s")
        if track.structure.rails != 2:
            raise ModelBuildError("vehicle coupling needs a two-rail track structure")
        self.contact = contact
        self.track = track
        self.dt = float(dt)
        self.bodies = contact.bodies
        st = track.stepper
        self._vertical_velocity = self.options.rail_velocity_used is RailVelocity.VERTICAL
        if self._vertical_velocity and abs(st.gamma - 2.0 * st.beta) > 1e-12:
            # the velocity update then needs the rail acceleration at the wheel, not sampled
            raise ModelBuildError(f"rail_velocity VERTICAL needs a Newmark rule with gamma = 2 beta, "
                                  f"the track has beta {st.beta:g}, gamma {st.gamma:g}")
        #: d(w_dot_n+1)/d(w_n+1) of the track's Newmark rule [1/s] and the w_dot_n factor [-]
        self._velocity_gain = st.gamma / (st.beta * st.dt) if self._vertical_velocity else 0.0
        self._velocity_carry = 1.0 - st.gamma / st.beta
        Wn = contact.n_wheelsets
        self.n_wheelsets = Wn
        self._rail = np.tile(np.array([0, 1], np.int64), Wn)          # (2W,) wheel order w0l, w0r, ...
        self._side = np.tile(np.array([1.0, -1.0]), Wn)
        self.h = float(track.structure.rail.head_height)
        self.h_gauge = self.h - GAUGE_DEPTH
        s0 = np.asarray(contact.origin_s + contact.reference_x, float)
        self._s_prev = s0.copy()
        self._x_next = np.repeat(s0, 2)
        self._calls = 0
        self._acc_fy = np.zeros(2 * Wn)
        self._acc_fz = np.zeros(2 * Wn)
        self._acc_e = np.zeros(2 * Wn)
        self._acc_n = 0
        self._rs_cache = None
        self._smp = np.zeros((8, 2 * Wn))      # rail sample at the wheels (reused)
        self._raw = np.zeros((3, 2 * Wn))
        self._time = 0.0
        fc = self.options.rail_velocity_cutoff
        self._vel_filt = None
        self._vel_gain = 1.0 - np.exp(-2.0 * np.pi * fc * dt) if np.isfinite(fc) else 1.0
        # pad bookkeeping
        m = track.model
        self._pad_pitch = float(track.structure.fastening.spacing) if track.structure.fastening else track.cell_length
        self._pad_base = float(m.pad_x.min() + track.origin) if m.pad_x.size else 0.0
        self._pad_max = {"z": np.zeros((2, 16)), "y": np.zeros((2, 16))}
        self._pad_min = {"z": np.zeros((2, 16)), "y": np.zeros((2, 16))}
        self._pad_series = _Series()
        self._probe_series = _Series()
        self._history = _Series()
        self._probe_tags = self._support_dofs()
        #: rail loads of the last :meth:`initialise_static` (absolute coordinates)
        self.static_loads: RailLoads | None = None
        self._n_last = -1           # engine step index of the last track step
        self._step_time = -1.0      # engine time of the call that made that step
        self._snapshot = None       # (step index, state before that track step)
        self._last = None           # (s, fy, fz, e) of the last on-grid contact evaluation
        self._f_prev = None
        # implicit rail side: contact stiffness of the last evaluation (2W, 3, 3) and the rail
        # motion (v, w, phi) under the wheels it was evaluated at (3, 2W)
        self._kc = np.zeros((2 * Wn, 3, 3))
        self._r_lin = np.zeros((3, 2 * Wn))
        #: engine steps whose track step was rolled back and redone (retried engine steps)
        self.retried_steps = 0
        #: provider calls in a grid cell already stepped (halved engine steps, or the engine
        #: running off the grid after them: no track step)
        self.off_grid_calls = 0
        #: local solves of the implicit rail side, retried attempts included (metadata: per step)
        self.rail_solves = 0
        #: wheels in contact at one track step and without contact at the next (retried
        #: attempts not counted): the one-step separations of a chattering flange-root contact
        #: (docs/performance.md, Sessions 7 and 8); a lift-off counts once when it starts
        self.contact_separations = 0
        self._touching = None       # (W, 2) bool: wheels in contact at the last track step

    # ------------------------------------------------------------------ set-up
    def _support_dofs(self):
        """Vertical DOFs of the layer below the rail pads (sleepers, blocks, slab, masses)."""
        m = self.track.model
        tags = m.dof_tag.astype(str)
        prefer = (("sleeper", BZ), ("block0", BZ), ("baseplate0", BZ), ("slab", _W_COMP), ("mass0", _W_COMP))
        for tag, comp in prefer:
            sel = np.flatnonzero((tags == tag) & (m.dof_comp == comp))
            if sel.size:
                return tag, sel, m.dof_x[sel]
        return "", np.zeros(0, int), np.zeros(0)

    def wheel_coordinates(self) -> np.ndarray:
        """Track coordinate of each wheel's contact used for the next track sample, (W, 2) [m]."""
        return self._x_next.reshape(-1, 2).copy()

    def _glue_buffers(self):
        """Preallocated arrays of :meth:`_rail_state` and :meth:`_wheel_loads` (made on first
        use, reused every step)."""
        g = getattr(self, "_glue", None)
        if g is not None and g.contact is self.contact and g.track is self.track:
            return g
        from types import SimpleNamespace
        from vtihomolog.contact.wheel_rail import PackedRailState
        Wn, n = self.n_wheelsets, 2 * self.n_wheelsets
        rs = PackedRailState.zeros(Wn)
        c = self.contact
        # live views of the contact's results; a contact without them goes through rail_loads()
        views = (c.rail_load_buffers() if hasattr(c, "rail_load_buffers")
                 and hasattr(c, "rail_load_resultants") else None)
        wvp = np.zeros((3, n))
        g = SimpleNamespace(
            contact=c, track=self.track, rail_state=rs, packed=rs.packed.reshape(6, n),
            tmp=np.zeros(n), wvp=wvp, cache=(wvp[0], wvp[1], wvp[2]), views=views,
            lateral=bool(self.track.model.lateral))
        self._glue = g
        return g

    def _rail_state(self, sampled: bool = False):
        """Rail state at the wheels from the track sample at ``_x_next`` (``sampled``: from
        the rows already in the sample buffer, e.g. a rail motion solved but not yet stepped
        to; its slopes and velocities rows are then those of the last sample).

        Returns the coupling's :class:`~vtihomolog.contact.wheel_rail.PackedRailState`
        (the same object every call, overwritten by the next call): assigning it to the
        contact's ``rail_state`` is one block copy. Also sets the cache of :meth:`outputs`.
        """
        g = self._glue_buffers()
        # one compiled call (numba backend): w, v, phi, slopes, velocities at the wheels
        smp = self._smp if sampled else self.track.sample_array(self._rail, self._x_next, out=self._smp)
        wvp = g.wvp
        if self.options.substeps > 1 and self._acc_n:
            # between track steps: extrapolate with the rail velocity
            tau = self._acc_n * self.dt
            wvp[0] = smp[0] + tau * smp[5]
            wvp[1] = smp[1] + tau * smp[6]
            wvp[2] = smp[2] + tau * smp[7]
        else:
            np.copyto(wvp, smp[:3])          # the sample buffer is reused
        pk = g.packed                        # (6, 2W) rows of the RailState fields
        np.multiply(wvp[2], self.h, out=g.tmp)
        np.subtract(wvp[1], g.tmp, out=pk[0])        # lateral: v - h phi
        pk[1:3] = wvp[0:3:2]                          # vertical w, roll phi
        fc = self.options.rail_velocity_cutoff
        if fc == 0.0:
            pk[3:6] = 0.0
        else:
            w_dot, v_dot, phi_dot = smp[5], smp[6], smp[7]
            raw = self._raw
            np.multiply(phi_dot, -self.h, out=raw[0])
            raw[0] += v_dot
            raw[1] = w_dot
            raw[2] = phi_dot
            if not np.isfinite(fc):
                pk[3:6] = raw
            else:
                if self._vel_filt is None:
                    self._vel_filt = raw.copy()
                else:
                    self._vel_filt += self._vel_gain * (raw - self._vel_filt)
                pk[3:6] = self._vel_filt
        if self._vertical_velocity:
            pk[4] = smp[5]                   # the track's own w_dot at the wheels
        self._rs_cache = g.cache
        return g.rail_state

    def _wheel_loads(self, resultants=None):
        """Loads of the last contact evaluation on the rails, combined per wheel (2W,).

        Parameters
        ----------
        resultants : ndarray (3, 2W) or None
            The resultants ``fy``, ``fz``, ``e`` already formed by the compiled step's final
            contact evaluation (the same kernel on the same point loads, so bitwise equal to
            forming them again); None forms them from the contact.

        Returns new arrays ``s`` (W,) [m], ``fy``, ``fz`` (lateral + left, vertical + up, on
        the rail, track axes) [N] and ``e`` (lateral position of the vertical load on the
        rail, + left, the fz-weighted mean of the tread and flange points; 0 without load) [m]
        (:func:`vtihomolog.contact.wheel_rail.rail_load_resultants`).
        """
        g = self._glue_buffers()
        W = self.n_wheelsets
        out = np.empty((3, 2 * W))
        if resultants is not None:
            out[:] = resultants
            s = g.views[0].copy()
        elif g.views is not None:
            # compiled, from the contact's work arrays: no dict, no copies
            self.contact.rail_load_resultants(out.reshape(3, W, 2))
            s = g.views[0].copy()
        else:
            from vtihomolog.contact.wheel_rail import rail_load_resultants
            rl = self.contact.rail_loads()
            rail_load_resultants(rl["force_track [N]"], rl["rail_lateral [m]"],
                                 out.reshape(3, W, 2))
            s = np.asarray(rl["s [m]"], float).copy()
        fy, fz, e = out
        if not g.lateral:
            fy.fill(0.0)                # vertical-only track: the rails are laterally rigid
        return s, fy, fz, e

    def initialise_static(self, state, loads: RailLoads | None = None) -> RailLoads:
        """Put the track at rest in the static deflection under the wheel loads of ``state``.

        Parameters
        ----------
        state : BodyState
            Vehicle state (engine frame) at the start of the run, standing on the rails.
        loads : RailLoads or None
            Rail loads to use instead of the contact's loads in ``state`` (absolute coordinates).

        Returns
        -------
        RailLoads
            The loads the track was initialised with.

        Notes
        -----
        The contact is evaluated with the rail state it currently has (zero: the vehicle placed
        on rigid rails); its loads deflect the track; the contact then sees the deflected rails.
        Then lower the vehicle by :meth:`vertical_offsets`.
        """
        c = self.contact
        if loads is None:
            c.reset()
            c.compute(0.0, state)
            s, fy, fz, e = self._wheel_loads()
            x = np.repeat(s, 2)
            loads = RailLoads(self._rail.copy(), x, e, fy, fz)
            self._s_prev = np.asarray(s, float).copy()
            self._x_next = x.copy()
            # the leading wheel's own track coordinate, not the nominal one the window was
            # built with (they differ in curves)
            self.track.place(float(x.max()))
            # the run starts with these penetrations (vertical_offsets keeps them)
            self._update_rail_contact()
        else:
            self._x_next = np.asarray(loads.x, float).copy()
            self._kc[:] = 0.0
        self.track.initialise(loads)
        self.track.stepper.initial_acceleration(self.track.load_vector(loads))
        self._last = (np.asarray(loads.x, float).reshape(-1, 2)[:, 0].copy(),
                      np.asarray(loads.fy, float).copy(), np.asarray(loads.fz, float).copy(),
                      np.asarray(loads.lateral_offset, float).copy())
        self._f_prev = (self._last[1], self._last[2])
        self._n_last = -1
        self._step_time = -1.0
        self._snapshot = None
        self._vel_filt = None
        self.contact_separations = 0
        self._touching = None
        c.rail_state = self._rail_state()
        c.reset()
        self._r_lin[:] = self._smp[[1, 0, 2]]   # rail motion (v, w, phi) under the wheels at rest
        self._calls = 0
        self._acc_n = 0
        self.static_loads = loads
        if self.options.rail_side_used is RailSide.IMPLICIT:
            # the one-step flexibilities of the rail DOFs are computed once per run; here, with
            # the rest of the set-up, instead of inside the first step of the time integration
            self.track.stepper.element_flexibility(self.track.mapper)
        return loads

    def vertical_offsets(self, vehicle, body_index: dict | None = None) -> np.ndarray:
        """Vertical shift of every body that puts the vehicle onto the deflected rails.

        Call after :meth:`initialise_static` with the state it was given, add the result to the
        z coordinates of that state (engine frame; the run starts on level track) and start
        from there: each wheel then has the same penetration into its (deflected) rail as in the
        given state, so the contact loads are unchanged and the track is in static equilibrium
        with them.

        Parameters
        ----------
        vehicle : Vehicle
        body_index : dict or None
            Body name -> engine body index (None: the order of ``vehicle.bodies``).

        Returns
        -------
        ndarray, shape (B,)
            [m] (negative = down). A wheelset and its axleboxes (within 0.5 m in x) move with
            the mean rail deflection under its two wheels; the other bodies with the wheelset
            values interpolated linearly in x (nearest wheelset outside their span).

        Notes
        -----
        Lowering the whole vehicle rigidly instead (one offset for all bodies) does not work:
        the rail deflections under the wheelsets differ by a few per cent (sleeper position,
        neighbouring wheels), the Hertz contact is 10-20 times stiffer than the track, and
        the wheel loads would then differ by tens of per cent (measured: 25-116 kN instead of
        74 kN for the seed-000 car), which no settling time removes quickly.
        """
        from vtihomolog.definitions.vehicle import BodyKind
        if body_index is None:
            body_index = {b.name: i for i, b in enumerate(vehicle.bodies)}
        B = len(vehicle.bodies)
        x = np.zeros(B)
        for b in vehicle.bodies:
            x[body_index[b.name]] = float(b.position[0])
        d_ws = self.outputs()["rail_vertical [m]"].mean(axis=1)          # (W,) contact order
        ws_bodies = np.asarray(self.contact.bodies, int)
        xw = x[ws_bodies]
        out = np.full(B, np.nan)
        out[ws_bodies] = d_ws
        for b in vehicle.bodies:
            i = body_index[b.name]
            if b.kind is BodyKind.AXLEBOX:
                k = int(np.argmin(np.abs(xw - x[i])))
                if abs(xw[k] - x[i]) <= 0.5:
                    out[i] = d_ws[k]
        order = np.argsort(xw)
        rest = np.isnan(out)
        out[rest] = np.interp(x[rest], xw[order], d_ws[order])
        return out

    # ------------------------------------------------------------------ per step
    def compute(self, t: float, state):
        """Contact loads on the wheelsets and the track step of this engine step.

        Parameters
        ----------
        t : float
            Time passed by the engine: the start ``t_n`` of the step [s].
        state : BodyState
            Vehicle state at ``t_n`` (``ContactTime.START``) or predicted to ``t_{n+1}``
            (``ContactTime.END``).

        Returns
        -------
        force, torque : ndarray (B, 3)
            On the wheelsets, engine global axes [N], [N m].

        Notes
        -----
        The track steps once per cell ``[n dt, (n+1) dt)`` of the engine's dt grid, at the
        first call in the cell (:func:`grid_cell`). Further calls in a cell already stepped
        (the engine halved a step whose Newton iteration failed, or continues off the grid
        after such halvings: Exudyn grows the step back after a number of successful steps,
        wherever it then is) only evaluate the contact on the current rail state, so the
        track's clock stays within one dt of the engine's. A call at the very time of the
        call that stepped the track (the engine retries that step) first restores the track
        and the coupling to their state before that step, so a retried step is not stepped
        twice.
        """
        t = float(t)
        n = grid_cell(t, self.dt)
        retry = (self._snapshot is not None and n == self._n_last
                 and abs(t - self._step_time) <= GRID_TOLERANCE * self.dt)
        if retry:
            self._restore(self._snapshot[1])
            self.retried_steps += 1
        elif n <= self._n_last:
            self.off_grid_calls += 1
            c = self.contact
            c.rail_state = self._rail_state()
            return c.compute(t, state)
        elif self._n_last >= 0 and n > self._n_last + 1:
            raise ModelBuildError(f"the engine skipped steps {self._n_last + 1}..{n - 1} of the track")
        self._snapshot = (n, self._save())
        self._n_last = n
        self._step_time = t
        if self.options.contact_time is ContactTime.END:
            force, torque = self._compute_end(t, state)
        else:
            force, torque = self._compute_start(t, state)
        calls = self._calls
        o = self.options
        self._count_separations()
        if calls % o.pad_every == 0:
            self._record_pads(t)
        if o.history_every and calls % o.history_every == 0:
            self._record_history(t)
        return force, torque

    def _count_separations(self):
        """Add the wheels that lost their contact since the last track step (``_pt`` of the
        contact's final evaluation of this step) to :attr:`contact_separations`."""
        pt = self.contact._pt
        # a new array every step: the retry snapshot (_save) keeps the previous one
        in_contact = np.empty(pt.shape[:2], bool)
        # before the first step no wheel counts as touching, so none can have lost contact
        previous = self._touching if self._touching is not None else np.zeros(pt.shape[:2], bool)
        self.contact_separations += int(ck.wheels_in_contact(pt, _IN_CONTACT, previous, in_contact))
        self._touching = in_contact

    def _save(self):
        tr = self.track
        st = tr.stepper
        return (st.x.copy(), st.time, tr.origin, tr.n_shifts, getattr(tr, "_last_loads", None),
                self._s_prev.copy(), self._x_next.copy(), self._calls, self._f_prev, self._last,
                None if self._vel_filt is None else self._vel_filt.copy(),
                self._acc_fy.copy(), self._acc_fz.copy(), self._acc_e.copy(), self._acc_n,
                len(self._history.t), len(self._pad_series.t), len(self._probe_series.t),
                self.contact_separations, self._touching)
        # _kc and _r_lin are not state: every implicit step sets them from its first evaluation

    def _restore(self, snap):
        tr = self.track
        st = tr.stepper
        (x, st.time, tr.origin, tr.n_shifts, last_loads, s_prev, x_next, self._calls, self._f_prev,
         self._last, vel, afy, afz, ae, self._acc_n, nh, nps, npr, self.contact_separations,
         self._touching) = snap
        st.x[:] = x
        if last_loads is not None:
            tr._last_loads = last_loads
        self._s_prev[:] = s_prev
        self._x_next = x_next.copy()
        self._vel_filt = None if vel is None else vel.copy()
        self._acc_fy[:], self._acc_fz[:], self._acc_e[:] = afy, afz, ae
        for series, k in ((self._history, nh), (self._pad_series, nps), (self._probe_series, npr)):
            del series.t[k:]
            del series.rows[k:]
        self._rs_cache = None

    def _extrapolated(self, fy, fz, first):
        if self.options.extrapolate_loads and not first and self._f_prev is not None:
            # end-of-step load from the contact loads of the last two evaluations
            # (second-order predictor; removes the negative damping of a one-step lag)
            return 2.0 * fy - self._f_prev[0], 2.0 * fz - self._f_prev[1]
        return fy, fz

    def _compute_end(self, t, state):
        """ContactTime.END: track to ``t_{n+1}`` first, then the contact there."""
        if self._last is None:
            raise ModelBuildError("call initialise_static before the first step")
        s, fy, fz, e = self._last
        first = self._calls == 0
        ds = np.zeros_like(s) if first else s - self._s_prev
        x = np.repeat(s + ds, 2)
        c = self.contact
        self._x_next = x
        implicit = self.options.rail_side_used is RailSide.IMPLICIT
        if implicit and FUSED_IMPLICIT_STEP and self._fused_possible():
            force, torque = self._fused_implicit_step(t, state, x)
            s_new, fy_new, fz_new, e_new = self._wheel_loads(resultants=self._impl.res_flat)
        else:
            if implicit:
                self._implicit_track_step(t, state, x)      # leaves the rail sample at x in _smp
            else:
                fy_p, fz_p = self._extrapolated(fy, fz, first)
                self.track.step(RailLoads(self._rail, x, e, fy_p, fz_p), float(x.max()))
            c.rail_state = self._rail_state(sampled=True) if implicit else self._rail_state()
            force, torque = c.compute(t, state)
            s_new, fy_new, fz_new, e_new = self._wheel_loads()
        self._f_prev = (fy, fz)
        self._s_prev = np.asarray(s, float).copy()
        self._last = (np.asarray(s_new, float).copy(), fy_new, fz_new, e_new)
        self._calls += 1
        self._time = float(t)
        return force, torque

    def _implicit_track_step(self, t, state, x):
        """RailSide.IMPLICIT: the track step with the contact load linearised in the rail
        motion under the wheels, ``rail_iterations`` to ``rail_iterations_max`` times (Newton,
        stopped when the rail motion has settled to ``rail_tolerance``), see :class:`RailSide`.

        The contact is evaluated on the predicted vehicle state and the rails at ``t_n``
        (sampled at the wheels' predicted positions ``x``), the end-of-step rail motion under
        the wheels solved with that load and its stiffness
        (:meth:`NewmarkStepper.local_response`: element data only, no pass over the track),
        then the contact again on that motion, and so on; the last load completes the track
        step (:meth:`MovingWindowTrack.finish_step`).
        """
        c, tr, st, b = self._begin_implicit_step(x)
        rs = self._rail_state()
        vertical = self._vertical_velocity
        if vertical:
            smp = self._smp
            b.w_n[:] = smp[0]
            b.w_dot_n[:] = smp[5]
            # w_dot_n+1 of the rail left at w_n (the linearisation point of the first load)
            np.multiply(b.w_dot_n, self._velocity_carry, out=rs.vertical_velocity.reshape(-1))
        c.rail_state = rs
        c.compute(t, state)
        self._update_rail_contact()
        n_it = self.options.rail_iterations_used
        n_max = self.options.rail_iterations_max_used
        tol = self.options.rail_tolerance_used
        h = b.h
        gen, r, load = b.gen, b.r, b.load
        r_prev = self._r_lin.copy()
        for it in range(n_max):
            if b.views:
                c.rail_load_resultants(b.res)
                fy, fz, e = b.res_flat
            else:
                _, fy, fz, e = self._wheel_loads()
            generalised_loads(fy, fz, e, h, out=gen)
            if b.compiled:
                st.local_response_into(tr.mapper, self._rail, b.xl, gen, self._kc, self._r_lin, r, load)
            else:
                r[:], load[:] = st.local_response(tr.mapper, self._rail, b.xl, gen, self._kc, self._r_lin)
            self.rail_solves += 1
            if it + 1 >= n_max or (it + 1 >= n_it and ck.rail_motion_change(r, r_prev, h) <= tol):
                break
            r_prev[:] = r
            smp = self._smp
            smp[0] = r[1]
            smp[1] = r[0]
            smp[2] = r[2]
            rs = self._rail_state(sampled=True)
            if vertical:
                vz = rs.vertical_velocity.reshape(-1)
                np.subtract(r[1], b.w_n, out=vz)
                vz *= self._velocity_gain
                vz += self._velocity_carry * b.w_dot_n
            c.rail_state = rs
            c.compute(t, state)
            self._update_rail_contact()
        tr.finish_step(self._rail, x, load, out=self._smp)

    def _begin_implicit_step(self, x):
        """The window follows the leading wheel and the unloaded track step is made; the
        wheels' window abscissae go to the implicit buffers. Returns (contact, track, stepper,
        buffers)."""
        tr = self.track
        b = self._implicit_buffers()
        tr.begin_step(float(x.max()))
        np.subtract(x, tr.origin, out=b.xl)
        return self.contact, tr, tr.stepper, b

    def _fused_possible(self) -> bool:
        """The compiled single-call path applies: compiled contact (its work arrays) and track."""
        ok = getattr(self, "_fused_ok", None)
        if ok is None or ok[0] is not self.contact or ok[1] is not self.track:
            c, st = self.contact, self.track.stepper
            able = (getattr(c, "_fn", None) is not None and hasattr(c, "_static")
                    and self._implicit_buffers().compiled and self.options.substeps == 1)
            ok = (c, self.track, able)
            self._fused_ok = ok
        return ok[2]

    def _fused_implicit_step(self, t, state, x):
        """:meth:`_implicit_track_step` and the final contact evaluation in one compiled call
        (:func:`vtihomolog.track.flexible._coupled_kernel.implicit_rail_side`; bitwise the same
        results). Returns the contact's force and torque on the bodies (B, 3) [N], [N m]."""
        c, tr, st, b = self._begin_implicit_step(x)
        if st._flex is None:
            st._rail_inverse(tr.mapper)
        f = getattr(b, "fused", None)
        B = state.position.shape[0]
        if f is None or f.force.shape[0] != B:
            from types import SimpleNamespace
            n = 2 * self.n_wheelsets
            f = SimpleNamespace(
                force=np.zeros((B, 3)), torque=np.zeros((B, 3)), w_dot=np.zeros(n),
                status=np.zeros(5, np.int64), r_prev=np.zeros((3, n)),
                cols=np.array([_C["in_contact"], _C["penetration"], _C["contact_angle"],
                               _C["rail_lateral"], _C["N_hertz"], _C["N"]], np.int64))
            b.fused = f
        m = tr.mapper
        nn = st.n
        n_next = int(c.settings.newton_iterations)
        n_first = c._start_evaluation(t)
        vdamp = float(self._velocity_gain) * float(c.settings.normal_damping)
        ck.implicit_rail_side(
            c._static, c.bodies, state.position, state.rotation, state.velocity,
            state.angular_velocity, c._rail_packed, c._s, c._hint, n_first, n_next,
            c._ws, c._pt, c._pvec, c._F, c._T, f.force, f.torque, c._alarm, f.cols,
            m.kidx_w, m.kidx_v, m.kidx_phi, m.kcoef, m.kgeo, st.x[:nn], st.x[nn:2 * nn],
            self._rail, b.xl, st._uf, st._flex, st._f, st._kargs[13], st.x, *st._green,
            self._smp, self._kc.reshape(self.n_wheelsets, 2, 3, 3), self._kc, self._r_lin,
            b.res, b.gen, b.r, b.load, b.w_n, b.w_dot_n, f.w_dot, float(self.h), float(b.h),
            bool(tr.model.lateral), int(self.options.rail_iterations_used),
            bool(self._vertical_velocity), float(self._velocity_gain), float(self._velocity_carry),
            vdamp, f.status, int(self.options.rail_iterations_max_used),
            float(self.options.rail_tolerance_used), f.r_prev)
        code = f.status
        self.rail_solves += int(code[ck.ST_SOLVES])
        if code[ck.ST_SAMPLE] or code[ck.ST_LOCAL] or code[ck.ST_UPDATE]:
            bad = code[ck.ST_SAMPLE] or code[ck.ST_LOCAL] or code[ck.ST_UPDATE]
            if bad == st._k.NOT_FINITE:
                st._diverged()
            m.raise_status(int(bad), self._rail, b.xl)
        c._take_kernel_status(int(code[ck.ST_CONTACT]))
        if code[ck.ST_CONTACT] == 0:
            st.time += st.dt
            # for the next shift's consistent acceleration (as MovingWindowTrack.finish_step)
            tr._last_loads = (self._rail.copy(), np.array(x, float), b.load.copy())
            g = self._glue_buffers()
            np.copyto(g.wvp, self._smp[:3])
            self._rs_cache = g.cache
        return f.force, f.torque

    def _implicit_buffers(self):
        b = getattr(self, "_impl", None)
        if b is not None and b.track is self.track and b.contact is self.contact:
            return b
        from types import SimpleNamespace
        n = 2 * self.n_wheelsets
        c = self.contact
        views = hasattr(c, "rail_load_resultants") and hasattr(c, "rail_load_buffers")
        res = np.zeros((3, self.n_wheelsets, 2))
        st = self.track.stepper
        b = SimpleNamespace(track=self.track, contact=c, xl=np.zeros(n), gen=np.zeros((3, n)),
                            w_n=np.zeros(n), w_dot_n=np.zeros(n),
                            r=np.zeros((3, n)), load=np.zeros((3, n)), res=res,
                            res_flat=res.reshape(3, n), views=views,
                            h=float(self.track.mapper.kgeo[2]),
                            compiled=(st.backend is Backend.NUMBA
                                      and self.track.mapper.backend is Backend.NUMBA))
        self._impl = b
        return b

    def _update_rail_contact(self):
        """Contact stiffness and rail motion under the wheels of the evaluation just made."""
        smp = self._smp                    # the sample the contact was given: w, v, phi rows
        self._r_lin[0] = smp[1]
        self._r_lin[1] = smp[0]
        self._r_lin[2] = smp[2]
        kc = self.contact.rail_contact_stiffness(self.track.mapper.kgeo[2],
                                                 self._kc.reshape(self.n_wheelsets, 2, 3, 3),
                                                 velocity_gain=self._velocity_gain)
        if not self.track.model.lateral:
            kc[..., 0, :] = 0.0            # laterally rigid rails: vertical stiffness only
            kc[..., :, 0] = 0.0
            kc[..., 2, :] = 0.0
            kc[..., :, 2] = 0.0

    def _compute_start(self, t, state):
        """ContactTime.START: the contact on the track at ``t_n``, then the track step."""
        c = self.contact
        c.rail_state = self._rail_state()
        force, torque = c.compute(t, state)
        s, fy, fz, e = self._wheel_loads()
        first = self._calls == 0
        ds = np.zeros_like(s) if first else s - self._s_prev
        self._s_prev = np.asarray(s, float).copy()
        self._calls += 1
        self._time = float(t)
        k = self.options.substeps
        fy_p, fz_p = self._extrapolated(fy, fz, first)
        self._f_prev = (fy, fz)
        self._last = (np.asarray(s, float).copy(), fy, fz, e)
        fy, fz = fy_p, fz_p
        if k == 1:
            x = np.repeat(s + ds, 2)
            self.track.step(RailLoads(self._rail, x, e, fy, fz), float(x.max()))
            self._x_next = x
        else:
            self._acc_fy += fy
            self._acc_fz += fz
            self._acc_e += e * fz
            self._acc_n += 1
            if self._acc_n == k:
                fzm = self._acc_fz / k
                em = np.where(np.abs(self._acc_fz) > 0, self._acc_e / np.where(np.abs(self._acc_fz) > 0, self._acc_fz, 1.0), 0.0)
                x = np.repeat(s + ds * (0.5 * (k + 1)), 2)   # mid-interval load position
                self.track.step(RailLoads(self._rail, x, em, self._acc_fy / k, fzm), float(x.max()))
                self._acc_fy[:] = 0.0
                self._acc_fz[:] = 0.0
                self._acc_e[:] = 0.0
                self._acc_n = 0
            self._x_next = np.repeat(s + ds, 2)
        return force, torque

    # ------------------------------------------------------------------ outputs
    def _record_pads(self, t):
        x, rail, f = self.track.pad_forces()
        g = np.rint((x - self._pad_base) / self._pad_pitch).astype(np.int64)
        if g.min() < 0:
            raise ModelBuildError("pad index before the first pad: the window moved backwards")
        unique = slots_unique(rail, g)
        for d, arr in f.items():
            mx = self._pad_max[d]
            if g.max() >= mx.shape[1]:
                n = max(2 * mx.shape[1], int(g.max()) + 16)
                for store in (self._pad_max, self._pad_min):
                    old = store[d]
                    new = np.zeros((2, n))
                    new[:, :old.shape[1]] = old
                    store[d] = new
                mx = self._pad_max[d]
            update_extrema(mx, self._pad_min[d], rail, g, arr, unique)
        if self.options.pad_series_s:
            want = np.asarray(self.options.pad_series_s, float)
            row = []
            for sw in want:
                i = [int(np.argmin(np.abs(x - sw) + 1e9 * (rail != r))) for r in (0, 1)]
                inside = abs(x[i[0]] - sw) <= 0.5 * self._pad_pitch
                for ii in i:
                    row.append([x[ii], f["z"][ii], f.get("y", np.zeros_like(x))[ii]] if inside
                               else [np.nan, np.nan, np.nan])
            self._pad_series.t.append(float(t))
            self._pad_series.rows.append(row)
        if self.options.probe_s:
            tag, idx, xl = self._probe_tags
            st = self.track.stepper
            row = []
            for sp_ in self.options.probe_s:
                loc = sp_ - self.track.origin
                if idx.size and xl.min() - 1e-9 <= loc <= xl.max() + 1e-9:
                    j = idx[int(np.argmin(np.abs(xl - loc)))]
                    row.append([float(self.track.origin + self.track.model.dof_x[j]), st.u[j], st.a[j]])
                else:
                    row.append([np.nan, np.nan, np.nan])
            self._probe_series.t.append(float(t))
            self._probe_series.rows.append(row)

    def _record_history(self, t):
        out = self.outputs()
        if self.options.history_contact:
            co = self.contact.outputs()
            out["Q [N]"] = co["Q [N]"]
            out["Y [N]"] = co["Y [N]"]
        self._history.t.append(float(t))
        self._history.rows.append(out)

    def outputs(self) -> dict[str, np.ndarray]:
        """Rail motion under the wheels at the last track sample (copies).

        Returns
        -------
        dict
            Per wheel, shape (W, 2) (side 0 left, 1 right): ``rail_vertical [m]`` (rail top on the
            rail centre line, + up), ``rail_lateral [m]`` (rail top, + left), ``rail_roll [rad]``
            (right-handed about the track tangent), ``rail_lateral_gauge [m]`` (gauge point,
            14 mm below the top, + left), ``s_contact [m]``; per wheelset, shape (W,):
            ``gauge_widening [m]`` (dynamic gauge widening at the gauge points, positive wider).
        """
        if self._rs_cache is None:
            self._rail_state()
        w, v, phi = self._rs_cache
        W = self.n_wheelsets
        lat_g = (v - self.h_gauge * phi).reshape(W, 2)
        return {"rail_vertical [m]": w.reshape(W, 2).copy(),
                "rail_lateral [m]": (v - self.h * phi).reshape(W, 2),
                "rail_roll [rad]": phi.reshape(W, 2).copy(),
                "rail_lateral_gauge [m]": lat_g,
                "gauge_widening [m]": lat_g[:, 0] - lat_g[:, 1],
                "s_contact [m]": self._x_next.reshape(W, 2).copy()}

    def history(self) -> dict[str, np.ndarray]:
        """Stored outputs (``history_every``): ``time [s]`` (T,) and each key of :meth:`outputs`
        (plus ``Q [N]``, ``Y [N]`` with ``history_contact``) stacked to shape (T, ...)."""
        h = self._history
        out = {"time [s]": np.asarray(h.t)}
        if h.rows:
            for k in h.rows[0]:
                out[k] = np.stack([r[k] for r in h.rows])
        return out

    def passage_outputs(self) -> dict:
        """Pad forces and support motion over the passage.

        Returns
        -------
        dict
            ``pad_s [m]`` (n,) absolute pad coordinates, ``pad_max_z [N]``, ``pad_min_z [N]``
            (2, n) per rail (vertical compression positive), ``pad_max_y [N]``, ``pad_min_y [N]``
            (lateral force on the support, + left) for lateral models, only pads that were in
            the window; ``pad_series``: ``time [s]`` (T,), ``data`` (T, P, 2, 3) per chosen pad
            and rail ``[s [m], z [N], y [N]]`` (NaN while outside the window);
            ``probe_series``: ``time [s]``, ``data`` (T, Q, 3) ``[s [m], displacement [m],
            acceleration [m/s^2]]`` of the support DOF (``probe_layer``) nearest each probe.
        """
        n_seen = int(np.flatnonzero((self._pad_max["z"] != 0).any(axis=0)).max() + 1) \
            if (self._pad_max["z"] != 0).any() else 0
        out = {"pad_s [m]": self._pad_base + self._pad_pitch * np.arange(n_seen)}
        for d in self._pad_max:
            if d == "y" and not self.track.model.lateral:
                continue
            out[f"pad_max_{d} [N]"] = self._pad_max[d][:, :n_seen].copy()
            out[f"pad_min_{d} [N]"] = self._pad_min[d][:, :n_seen].copy()
        P = len(self.options.pad_series_s)
        ps = self._pad_series
        out["pad_series"] = {"time [s]": np.asarray(ps.t),
                             "data": np.asarray(ps.rows, float).reshape(len(ps.t), P, 2, 3)}
        pr = self._probe_series
        out["probe_series"] = {"time [s]": np.asarray(pr.t),
                               "data": np.asarray(pr.rows, float).reshape(len(pr.t), len(self.options.probe_s), 3)}
        out["probe_layer"] = self._probe_tags[0]
        return out

    # ------------------------------------------------------------------ passthrough
    def check_stop(self, t: float | None = None):
        """The contact's stop check (:meth:`WheelRailContact.check_stop`)."""
        return self.contact.check_stop(t)

    def metadata(self) -> dict:
        """Structure, window, absorbing settings, DOF count and every assumed value."""
        tr = self.track
        ts: TrackStructure = tr.structure
        o = self.options
        assumptions = [{"key_path": f"track.structure.{a.key_path}", "value": a.value,
                        "reason": a.reason, "unconfirmed": bool(a.unconfirmed)} for a in ts.assumptions]
        assumptions += [
            {"key_path": "track.coupling.scheme",
             "value": ("staggered: track stepped to t_n+1 with loads extrapolated from the last two "
                       "contact evaluations, then the contact on the predicted vehicle state and the "
                       "track at t_n+1" if o.contact_time is ContactTime.END else
                       "staggered: contact on the vehicle and track at t_n, then the track stepped "
                       "with the loads extrapolated to t_n+1"),
             "reason": "force-callback coupling (one call per engine step; a retried engine step "
                       "rolls the track back); convergence with dt tested "
                       "(tests/integration/test_flexible_coupling.py)", "unconfirmed": False},
            {"key_path": "track.coupling.rail_side", "value": o.rail_side_used.value,
             "reason": ("contact on the predicted vehicle and the rails at t_n, then the track step "
                        "with that load linearised in the rail motion under the wheel (Hertz "
                        "stiffness 3N/(2 delta)), then the contact again on the rails at t_n+1"
                        if o.rail_side_used is RailSide.IMPLICIT else
                        "contact load on the rails extrapolated, no stiffness correction"),
             "unconfirmed": False},
            {"key_path": "track.coupling.rail_iterations", "value": str(o.rail_iterations_used),
             "reason": "track steps per engine step, each linearised about the last rail motion "
                       "(implicit rail side; 2 reproduce the dt = 2.5e-5 s flange forces at 1e-4 s)",
             "unconfirmed": False},
            {"key_path": "track.coupling.rail_iterations_max",
             "value": (f"{o.rail_iterations_max_used} while the rail motion under a wheel changes by "
                       f"more than {o.rail_tolerance_used:g} m"
                       if o.rail_iterations_max_used > o.rail_iterations_used else
                       f"{o.rail_iterations_max_used} (no settling iterations)"),
             "reason": "settling iterations where the contact point moves over the flange root: an "
                       "option, not validated as a default (docs/performance.md, Session 7)",
             "unconfirmed": False},
            {"key_path": "track.coupling.rail_velocity", "value": o.rail_velocity_used.value,
             "reason": ("the contact's normal damping sees the rail's vertical velocity at the wheel "
                        "(Newmark velocity of the implicit iterations, linearised in the contact "
                        "stiffness); lateral and roll rail velocities are not given to the contact"
                        if o.rail_velocity_used is RailVelocity.VERTICAL else
                        "no rail velocity given to the contact: its normal damping acts on the wheel "
                        "velocity against the undeflected rail"
                        + ("" if o.rail_velocity_cutoff == 0.0 else
                           f" (rail velocities low-pass filtered at {o.rail_velocity_cutoff:g} Hz)")),
             "unconfirmed": False},
            {"key_path": "track.coupling.newmark_gamma",
             "value": f"gamma {tr.stepper.gamma:g}, beta {tr.stepper.beta:g}",
             "reason": ("numerical damping of the track step around omega dt ~ 1 (spectral radius "
                        f"{float(newmark_spectral_radius(1.0, tr.stepper.beta, tr.stepper.gamma)):.3f}"
                        " per step there): the rail's roll under a flange-root contact oscillated "
                        "self-excited with the average-acceleration rule and made one-step "
                        "contact losses (docs/performance.md, Session 8); first-order accurate"
                        if tr.stepper.gamma > 0.5 else
                        "average acceleration: no numerical damping, second-order accurate"),
             "unconfirmed": False},
            {"key_path": "track.coupling.substeps", "value": str(o.substeps),
             "reason": "track advanced every n-th vehicle step with averaged loads", "unconfirmed": False},
            {"key_path": "track.coupling.load_height", "value": f"{self.h:g} m above the torsion centre",
             "reason": "lateral wheel forces act at the rail top (head height) for tread and flange "
                       "contacts alike; the contact moments on the rail (spin) are not applied",
             "unconfirmed": True},
            {"key_path": "track.reference_frequency", "value": f"{ts.reference_frequency:g} Hz",
             "reason": "loss factors become viscous damping at this frequency in the time domain",
             "unconfirmed": True},
            {"key_path": "track.window.absorbing", "value": f"{o.absorbing_length:g} m, {o.absorbing_alpha:g} 1/s",
             "reason": "mass-proportional damping ramp at the window ends (docs/track_structures.md)",
             "unconfirmed": False},
            {"key_path": "track.coupling.pad_every", "value": f"{o.pad_every} steps",
             "reason": "sampling of the pad-force maxima and probes", "unconfirmed": False},
        ]
        return {"structure": ts.name, "kind": ts.kind.value, "source": ts.source,
                "references": list(ts.references),
                "window": {"rear_length [m]": o.rear_length, "front_length [m]": o.front_length,
                           "absorbing_length [m]": o.absorbing_length,
                           "absorbing_alpha [1/s]": o.absorbing_alpha, "length [m]": tr.length,
                           "n_cells": int(tr.model.n_cells), "cell_length [m]": tr.cell_length,
                           "n_dofs": int(tr.n_dofs), "lateral": bool(tr.model.lateral),
                           "rail_element_length [m]": float(ts.rail_element_length or tr.mapper.L),
                           "backlog_tolerance [cells]": BACKLOG_TOLERANCE},
                "time_step [s]": float(tr.stepper.dt), "substeps": o.substeps,
                "contact_time": o.contact_time.value, "rail_side": o.rail_side_used.value,
                "rail_iterations": o.rail_iterations_used,
                "rail_iterations_max": o.rail_iterations_max_used,
                "rail_tolerance [m]": o.rail_tolerance_used,
                "rail_solves_per_step": (float(self.rail_solves) / self._calls if self._calls
                                         else None),
                "rail_velocity": o.rail_velocity_used.value,
                "retried_steps": int(self.retried_steps),
                "contact_separations": int(self.contact_separations),
                "off_grid_calls": int(self.off_grid_calls),
                "integrator": (f"Newmark (beta {tr.stepper.beta:g}, gamma {tr.stepper.gamma:g})"
                               + (" average acceleration" if tr.stepper.gamma == 0.5
                                  and tr.stepper.beta == 0.25 else "")),
                "newmark_beta": float(tr.stepper.beta), "newmark_gamma": float(tr.stepper.gamma),
                "track_backend": tr.stepper.backend.value,
                "assumptions": assumptions}


def flexible_contact_for(vehicle, track, structure, irregularities=None, settings=None,
                         body_index: dict | None = None, dt: float = 1e-4, origin_s: float | None = None,
                         options: CouplingOptions | None = None) -> FlexibleTrackContact:
    """Wheel–rail contact of a vehicle on a flexible track structure.

    Parameters
    ----------
    vehicle : Vehicle
    track : Track
        Alignment, gauge, rails (as for :meth:`WheelRailContact.for_vehicle`).
    structure : TrackStructure or str
        Flexible structure (not ``rigid``), or its name / file for
        :func:`~vtihomolog.track.flexible.loader.load_track_structure`.
    irregularities : IrregularitySet or None
    settings : ContactSettings or None
    body_index : dict or None
        Body name -> engine body index.
    dt : float
        Engine time step [s].
    origin_s : float or None
        Track coordinate of the vehicle reference origin at the start [m].
    options : CouplingOptions or None

    Returns
    -------
    FlexibleTrackContact
        Not yet initialised: call :meth:`FlexibleTrackContact.initialise_static`.

    Raises
    ------
    DefinitionError
        The structure is rigid.
    """
    from vtihomolog.contact.wheel_rail import WheelRailContact
    from vtihomolog.track.flexible.loader import load_track_structure

    if not isinstance(structure, TrackStructure):
        structure = load_track_structure(structure)
    if structure.is_rigid:
        raise DefinitionError("flexible_contact_for needs a flexible structure; 'rigid' track "
                              "uses WheelRailContact alone")
    options = options or CouplingOptions()
    contact = WheelRailContact.for_vehicle(vehicle, track, irregularities, settings, body_index,
                                           origin_s=origin_s)
    s = contact.origin_s + contact.reference_x
    win = MovingWindowTrack(structure, dt * options.substeps, float(s.max()),
                            rear_length=options.rear_length, front_length=options.front_length,
                            vehicle_length=float(s.max() - s.min()), lateral=options.lateral,
                            absorbing_length=options.absorbing_length,
                            absorbing_alpha=options.absorbing_alpha, backend=options.track_backend,
                            newmark_beta=options.newmark_beta_used,
                            newmark_gamma=options.newmark_gamma_used)
    return FlexibleTrackContact(contact, win, dt, options)
