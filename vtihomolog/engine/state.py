"""Body states read from the engine's coordinate vectors, and the force-provider protocol.

Everything here is plain numpy (no exudyn import); :mod:`vtihomolog.engine.model` fills it from
the live coordinate views of the Exudyn system once per step.

Conventions
-----------
All arrays are over the *engine body index* ``b = 0 .. B-1`` (the order of ``vehicle.bodies``).
Positions, velocities, forces and torques are global (vehicle/track frame), at each body's
centre of mass. ``rotation[b]`` maps **vehicle-aligned body axes** to the global frame: it is the
identity in the reference configuration for every body, whatever internal orientation the engine
uses for the body's node (the wheelsets' nodes are turned so that their local z is the axle).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass
class BodyState:
    """Kinematic state of all bodies at one instant (views are refreshed in place).

    Attributes
    ----------
    time : float
        Time the state belongs to [s].
    position : ndarray, shape (B, 3)
        Centre-of-mass positions [m].
    rotation : ndarray, shape (B, 3, 3)
        Rotation matrices, vehicle-aligned body axes -> global [-].
    velocity : ndarray, shape (B, 3)
        Centre-of-mass velocities [m/s].
    angular_velocity : ndarray, shape (B, 3)
        Angular velocities in global axes [rad/s].
    """

    time: float
    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray

    def point_position(self, body: np.ndarray, local: np.ndarray) -> np.ndarray:
        """Global positions of body-fixed points.

        Parameters
        ----------
        body : ndarray of int, shape (P,)
            Engine body indices.
        local : ndarray, shape (P, 3)
            Points relative to the centre of mass, in vehicle-aligned body axes [m].

        Returns
        -------
        ndarray, shape (P, 3)
            Global positions [m].
        """
        return self.position[body] + np.einsum("pij,pj->pi", self.rotation[body], local)

    def point_velocity(self, body: np.ndarray, local: np.ndarray) -> np.ndarray:
        """Global velocities of body-fixed points [m/s] (same arguments as :meth:`point_position`)."""
        r = np.einsum("pij,pj->pi", self.rotation[body], local)
        return self.velocity[body] + np.cross(self.angular_velocity[body], r)


@runtime_checkable
class ForceProvider(Protocol):
    """A source of user forces evaluated once per time step inside the engine's single callback.

    Implementations keep their own state (e.g. the impact velocity of clearance joints) and
    update it in :meth:`compute`, which the engine calls once per step attempt with the state at
    the start of the step. A step whose Newton iteration fails is attempted again from the same
    state with half the step (another call); :class:`StepClock`, registered first, tells the
    providers after it the start and size of each attempt and whether it is such a retry.

    Attributes
    ----------
    bodies : ndarray of int
        Engine body indices the provider may load (others are ignored for speed).
    """

    bodies: np.ndarray

    def compute(self, t: float, state: BodyState) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(force[B, 3], torque[B, 3])`` about the centres of mass, global axes [N], [N m]."""
        ...


class StepClock:
    """Start and size of every engine step attempt, and whether it repeats a rejected one.

    The engine retries a time step whose Newton iteration fails with half the step (at most
    ``vtihomolog.engine.model.MAX_STEP_HALVINGS`` times) and calls the pre-step providers again
    for every attempt; it does not tell them the step size. This clock is the one place that
    works both out from the sequence of callback times: register it as the first force
    provider of the engine and let the other providers read it (they must not keep clocks of
    their own).

    Parameters
    ----------
    dt : float
        Nominal time step of the run [s], > 0.
    t0 : float
        Engine time at the start of the integration [s].

    Attributes
    ----------
    time : float
        Time passed by the engine to the current call: the END of the attempted step [s].
    start : float
        Start of the attempted step: the time of the state the providers receive [s].
    step_size : float
        Size of the attempted step, ``time - start`` [s].
    last_step : float
        Size of the last accepted step (the one that ended at ``start``) [s]; 0 before the first.
    is_retry : bool
        The previous attempt was rejected: this call repeats its start state with a smaller step.
    attempts, rejected, reduced : int
        Calls so far; attempts found rejected (retried steps); accepted steps shorter than
        ``dt`` (halved steps) [-].
    smallest_step : float
        Smallest accepted step [s] (inf before the first accepted step).

    Notes
    -----
    Exudyn 1.13.6 passes the pre-step callback the end time ``t_n + h`` of the step it is about
    to attempt, with the state still at ``t_n`` (the first call of a run gets ``t = dt``), and,
    after a failed Newton iteration, attempts the same step again from ``t_n`` with ``h / 2``
    (``timeIntegration.adaptiveStepDecrease``). So a call whose time is after the previous
    call's time starts where the previous attempt ended (that attempt was accepted); a call at a
    time not after the previous one starts where the previous attempt started (that attempt was
    rejected). Whether the LAST attempt of a run was accepted is known only from how the run
    ended (:meth:`finish`). After a halving the engine raises the step again by factors of 2
    once enough steps converged easily (``adaptiveStepRecoverySteps``,
    ``adaptiveStepRecoveryIterations``), so the step times need not return to the ``n dt``
    grid: the detailed LRV on mountain_3km (from s = 1500 m, 50 km/h) ran the last 0.685 s of a
    0.7 s run 0.875 dt off it (observed by logging the callback times).
    """

    #: the clock only advances the providers' knowledge of time; it applies no load
    applies_loads = False

    def __init__(self, dt: float, t0: float = 0.0):
        import math
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            from vtihomolog.errors import DefinitionError
            raise DefinitionError(f"dt must be > 0 s, got {dt!r}")
        self.bodies = np.zeros(0, int)
        self.dt = float(dt)
        self.t0 = float(t0)
        self.time = self.t0
        self.start = self.t0
        self.step_size = 0.0
        self.last_step = 0.0
        self.is_retry = False
        self.attempts = 0
        self.rejected = 0
        self.reduced = 0
        self.smallest_step = float("inf")
        self.finished = False
        self._end = self.t0
        self._zero = None
        # a step shorter than dt by more than round-off of the accumulated time counts as halved
        self._reduced_below = self.dt * (1.0 - 1e-6)

    def _accept(self) -> None:
        h = self.step_size
        self.last_step = h
        if h < self._reduced_below:
            self.reduced += 1
        if h < self.smallest_step:
            self.smallest_step = h

    def advance(self, t: float) -> None:
        """Take the engine's time of a new pre-step call (the end of the attempted step) [s].

        Raises
        ------
        ModelBuildError
            The call's time is not after the start of the step it would attempt (an engine
            that went back further than one step, or a clock fed twice per call).
        """
        t = float(t)
        if self.attempts == 0:
            start, retry = self.t0, False
        elif t > self.time:
            self._accept()             # the previous attempt was accepted
            start, retry = self.time, False
        else:
            self.rejected += 1         # the previous attempt was rejected: same start, smaller step
            start, retry = self.start, True
        if not t > start:
            from vtihomolog.errors import ModelBuildError
            raise ModelBuildError(f"engine step from t = {start!r} s to t = {t!r} s: the engine "
                                  "went back before the start of the step (or the step clock is "
                                  "advanced more than once per call)")
        self.start, self.is_retry = start, retry
        self.step_size = t - start
        self.time = t
        self.attempts += 1

    def compute(self, t: float, state: BodyState) -> tuple[np.ndarray, np.ndarray]:
        """Force-provider entry: :meth:`advance` to ``t``; no load (zeros)."""
        self.advance(t)
        if self._zero is None or self._zero.shape[0] != state.position.shape[0]:
            self._zero = np.zeros((state.position.shape[0], 3))
        return self._zero, self._zero

    def finish(self, last_accepted: bool) -> None:
        """Classify the last attempt of the run: accepted (the run reached its end or was stopped
        after a step) or rejected (the engine gave up on it). Idempotent."""
        if self.finished or self.attempts == 0:
            self.finished = True
            self._end = self.start if self.attempts == 0 else self._end
            return
        self.finished = True
        if last_accepted:
            self._accept()
            self._end = self.time
        else:
            self.rejected += 1
            self._end = self.start

    @property
    def accepted(self) -> int:
        """Accepted steps so far [-] (the current attempt counts once :meth:`finish` says so)."""
        return self.attempts - self.rejected - (0 if self.finished or self.attempts == 0 else 1)

    def summary(self) -> dict:
        """The step statistics for a run's metadata (counts [-], times [s])."""
        return {"nominal_step [s]": self.dt,
                "attempts [-]": self.attempts,
                "accepted_steps [-]": self.accepted,
                "retried_steps [-]": self.rejected,
                "halved_steps [-]": self.reduced,
                "smallest_step [s]": (self.smallest_step if self.smallest_step != float("inf")
                                      else None),
                "end_time [s]": self._end if self.finished else self.start}


# --------------------------------------------------------------------------------------------
# rotation parameterisations (vectorised); conventions of Exudyn's node types


def rotation_euler_parameters(e: np.ndarray) -> np.ndarray:
    """Rotation matrices from Euler parameters.

    Parameters
    ----------
    e : ndarray, shape (N, 4)
        Euler parameters ``[e0, e1, e2, e3]`` (e0 scalar part) [-].

    Returns
    -------
    ndarray, shape (N, 3, 3)
        Rotation matrices, body -> global [-].

    Notes
    -----
    Eq. (6.110) in [1] (the standard quaternion rotation matrix).

    References
    ----------
    [1] Nikravesh P.E. (1988) Computer-Aided Analysis of Mechanical Systems, Prentice-Hall.
    """
    e0, e1, e2, e3 = e.T
    # products once; 3x3 blocks assembled column-wise (small arrays: few numpy calls)
    e00, e11, e22, e33 = e0 * e0, e1 * e1, e2 * e2, e3 * e3
    e12, e13, e23 = e1 * e2, e1 * e3, e2 * e3
    e01, e02, e03 = e0 * e1, e0 * e2, e0 * e3
    A = np.stack([e00 + e11 - e22 - e33, 2 * (e12 - e03), 2 * (e13 + e02),
                  2 * (e12 + e03), e00 - e11 + e22 - e33, 2 * (e23 - e01),
                  2 * (e13 - e02), 2 * (e23 + e01), e00 - e11 - e22 + e33], axis=1)
    return A.reshape(-1, 3, 3)


def angular_velocity_euler_parameters(e: np.ndarray, e_t: np.ndarray) -> np.ndarray:
    """Global angular velocity ``omega = 2 G(e) e_t`` [rad/s] from Euler parameters and rates.

    Parameters
    ----------
    e : ndarray, shape (N, 4)
        Euler parameters [-].
    e_t : ndarray, shape (N, 4)
        Their time derivatives [1/s].

    Notes
    -----
    Eq. (6.98) in [1] of :func:`rotation_euler_parameters`.
    """
    e0, e1, e2, e3 = e.T
    d0, d1, d2, d3 = e_t.T
    return 2.0 * np.stack([-e1 * d0 + e0 * d1 - e3 * d2 + e2 * d3,
                           -e2 * d0 + e3 * d1 + e0 * d2 - e1 * d3,
                           -e3 * d0 - e2 * d1 + e1 * d2 + e0 * d3], axis=1)


def rotation_rxyz(a: np.ndarray) -> np.ndarray:
    """Rotation matrices ``Rx(a0) Ry(a1) Rz(a2)`` (Tait-Bryan, Exudyn's RotationRxyz node).

    Parameters
    ----------
    a : ndarray, shape (N, 3)
        Angles [rad].

    Returns
    -------
    ndarray, shape (N, 3, 3)
    """
    c0, c1, c2 = np.cos(a).T
    s0, s1, s2 = np.sin(a).T
    A = np.stack([c1 * c2, -c1 * s2, s1,
                  s0 * s1 * c2 + c0 * s2, -s0 * s1 * s2 + c0 * c2, -s0 * c1,
                  -c0 * s1 * c2 + s0 * s2, c0 * s1 * s2 + s0 * c2, c0 * c1], axis=1)
    return A.reshape(-1, 3, 3)


def angular_velocity_rxyz(a: np.ndarray, a_t: np.ndarray) -> np.ndarray:
    """Global angular velocity of ``Rx(a0) Ry(a1) Rz(a2)`` [rad/s].

    ``omega = ex a0_t + Rx(a0) ey a1_t + Rx(a0) Ry(a1) ez a2_t``.
    """
    c0, s0 = np.cos(a[:, 0]), np.sin(a[:, 0])
    c1, s1 = np.cos(a[:, 1]), np.sin(a[:, 1])
    d0, d1, d2 = a_t.T
    return np.stack([d0 + s1 * d2, c0 * d1 - s0 * c1 * d2, s0 * d1 + c0 * c1 * d2], axis=1)
