"""Build an Exudyn multibody model of a :class:`~vtihomolog.definitions.vehicle.Vehicle`.

This module (with the rest of :mod:`vtihomolog.engine`) is the only place that imports exudyn.

Model
-----
* Rigid bodies: Euler-parameter nodes for carbody, bogie frames, axleboxes and other bodies;
  wheelsets with Tait-Bryan ``Rxyz`` nodes whose reference rotation ``Rx(-pi/2)`` turns the
  node's local z onto the axle (global y), so the spin is the third angle and stays away from
  the Rxyz singularity (EXUDYN_NOTES section 5.1: 1.9 instead of 6.8 Newton iterations per step
  for spinning Euler-parameter wheelsets). The engine maps inertia and body-fixed points from
  the vehicle-aligned body axes of the definition to the node axes (``p_node = R0^T p``,
  ``J_node = R0^T J R0``); everything the engine hands out is in vehicle-aligned axes again.
* Point-to-point spring-dampers: ``ObjectConnectorSpringDamper`` (line of action between the
  points, reference length = free length).
* Directional spring-dampers: along a **body-fixed** axis of body i with
  ``ObjectConnectorLinearSpringDamper`` (its axis is given in marker-0 coordinates and co-rotates
  with body i); along an **inertial** axis with ``ObjectConnectorCartesianSpringDamper`` (whose
  stiffness/offset vectors are in *global* axes) with stiffness on that axis only.
* Preloaded elements (free length None) get the free length from
  :func:`vtihomolog.model.assembly.static_preloads`.
* Ideal revolute joints: ``ObjectJointRevoluteZ`` (``mbs.CreateRevoluteJoint``).
* Simple driver (seed 003 Eqs. 7-10): ``ObjectConnectorCoordinate`` on the spin angle of the
  Rxyz wheelset node, offset ``omega t``, ``omega = v / r0``: a kinematic constraint.
* Supports (until the wheel-rail contact exists): per wheelset two stiff Cartesian
  spring-dampers to ground, at the axle points below the wheel-rail contact points (y = +-b).
  The points are on the axle, so the spin does not move them; the vehicle stands as on a roller
  rig (it does not translate, the wheelsets spin at ``v / r0``).
* Nonlinear elements (and clearance joints with ``ClearanceCoupling.PRE_STEP``): force
  providers evaluated in one pre-step callback that reads the live coordinate vectors (one
  compiled gather) and writes the generalised forces of all loaded bodies into one force-carrier
  ``ObjectGenericODE2`` (one ``forceVector`` write per step) (``ForceCoupling.PRE_STEP``;
  ``PRE_NEWTON`` evaluates them before every Newton residual, which measured ~20x slower with
  modified Newton because the provider forces are not in the Jacobian).
* Clearance joints (default ``ClearanceCoupling.USER_FUNCTION``): one ``ObjectGenericODE2``
  force user function on the joint bodies' nodes, evaluated by Exudyn in every residual and in
  the Jacobian (implicit), :mod:`vtihomolog.engine.connector_uf`; ~5x faster than the staggered
  provider at equal accuracy (docs/performance.md).
* Solver: implicit generalised-alpha, EigenSparse, modified Newton, no solution file, sensors
  stored internally. The Newton iteration of every step starts from the previous step's
  accelerations and Lagrange multipliers (``NewtonStart.PREVIOUS``,
  :func:`newton_start_previous`; Exudyn's own start is zero for both, which put the whole
  inertia and joint reaction forces into the first residual of every step). The clearance
  forces are written into their item's ``forceVector`` by the same pre-Newton callback
  (``connector_uf.ForceEvaluation.PRE_NEWTON``, the default since session 10: no Python lists;
  bitwise the same as the force user function). docs/performance.md ("Vehicle step: Newton
  start and clearance force evaluation", "Session 10").
"""
from __future__ import annotations

import enum
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import exudyn as exu
from exudyn.itemInterface import (LoadForceVector, LoadTorqueVector, MarkerBodyRigid,
                                  ObjectConnectorCartesianSpringDamper,
                                  ObjectConnectorLinearSpringDamper, ObjectGround, SensorBody,
                                  SensorNode)
from exudyn.rigidBodyUtilities import RigidBodyInertia, RotationMatrixX

from vtihomolog.definitions.vehicle import (AxisFrame, BodyKind, DirectionalSpringDamper,
                                            PiecewiseLinearElement, PointToPointSpringDamper,
                                            SaturatingDamper, Vehicle)
from vtihomolog.engine.state import (BodyState, ForceProvider, angular_velocity_euler_parameters,
                                     angular_velocity_rxyz, rotation_euler_parameters,
                                     rotation_rxyz)
from vtihomolog.errors import ModelBuildError, SimulationStopped, StopInfo, StopReason
from vtihomolog.model.assembly import axis_vector, element_geometry, static_preloads


class WheelsetNode(enum.Enum):
    """Rotation parameterisation of the wheelset nodes."""

    RXYZ = "rxyz"                            # Tait-Bryan, spin = third angle (default)
    EULER_PARAMETERS = "euler_parameters"    # for comparison only; no driver support


class ForceCoupling(enum.Enum):
    """When the force providers are evaluated."""

    PRE_STEP = "pre_step"        # once per step, state at the start of the step (staggered)
    PRE_NEWTON = "pre_newton"    # before every Newton residual (implicit in the forces; no
    # provider Jacobian, so modified Newton converges on a stale matrix). Providers with
    # step-to-step memory (LN impact velocity) then update it once per iteration.


class ClearanceCoupling(enum.Enum):
    """How the clearance joints enter the time step (issue 2 item 4; docs/performance.md)."""

    USER_FUNCTION = "user_function"  # implicit: one Exudyn item user function (GenericODE2
    # forceUserFunction, compiled kernel) in every residual and in the Jacobian (default:
    # ~5x faster than PRE_STEP at equal accuracy, benchmarks/bench_vehicle.py --coupling)
    PRE_STEP = "pre_step"            # staggered: a force provider in the engine's callback
    # (forces from the state at the start of the step; first-order error in dt)


class NewtonStart(enum.Enum):
    """Start value of the Newton iteration of a time step (docs/performance.md)."""

    PREVIOUS = "previous"  # a_{n+1} = a_n and the previous step's Lagrange multipliers
    # (newton_start_previous); default
    ZERO = "zero"          # Exudyn's own start: a_{n+1} = 0 and multipliers 0


@dataclass(frozen=True)
class EngineOptions:
    """Options of :func:`build_vehicle_model`.

    Attributes
    ----------
    wheelset_node : WheelsetNode
    supports : bool
        Hold every wheelset on stiff supports (stands in for the wheel-rail contact).
    support_stiffness : tuple of float
        Support stiffness per point in x, y, z [N/m].
    support_damping : tuple of float
        Support damping per point in x, y, z [N s/m].
    support_half_distance : float or None
        Lateral distance of the support points from the wheelset centre [m]; None = half the
        contact distance from the wheel data (back-to-back + 2 x 0.07 m to the tape circle),
        0.75 m without wheel data.
    drivers : bool
        Apply the vehicle's simple drivers.
    lock_all_spins : bool
        Prescribe ``phi = omega t`` on every wheelset, driven or not (used by the statics,
        where a free spin makes the stiffness matrix singular).
    spectral_radius : float
        Generalised-alpha spectral radius at infinity [-].
    sensor_period : float
        Sensor sampling period [s] (0.005 s = 200 Hz).
    clearance_stabiliser_stiffness : float
        Translational stiffness [N/m] put in parallel with every clearance joint; 0 in dynamics.
        The statics of ``check`` use a small value because a centred clearance joint has no
        stiffness and the static Newton matrix would be singular.
    nan_check : bool
        Check the state for NaN/inf after every step.
    clearance_joints : bool
        Evaluate the vehicle's clearance joints (force provider) in dynamic runs.
    coupling : ForceCoupling
        When the force providers are evaluated (default once per step).
    clearance_coupling : ClearanceCoupling
        How the clearance joints enter the step: implicit item user function (default) or the
        staggered force provider. With ``coupling=PRE_NEWTON`` the provider is used.
    newton_absolute_tolerance : float
        Newton convergence limit of the dynamic solver on the residual norm, in force units
        [N] (Exudyn ``newton.absoluteTolerance``).
    newton_relative_tolerance : float
        Newton convergence limit relative to the initial residual of the step [-]
        (Exudyn ``newton.relativeTolerance``).
    newton_max_iterations : int
        Largest number of Newton iterations per step [-] before the step is refused.
    newton_start : NewtonStart
        Start value of the Newton iteration of every time step of a dynamic run: the previous
        step's accelerations and Lagrange multipliers (default, :func:`newton_start_previous`)
        or Exudyn's zeros. The converged step solves the same equations either way.
    """

    wheelset_node: WheelsetNode = WheelsetNode.RXYZ
    supports: bool = True
    support_stiffness: tuple[float, float, float] = (1e8, 1e8, 1e9)
    support_damping: tuple[float, float, float] = (1e5, 1e5, 1e5)
    support_half_distance: float | None = None
    drivers: bool = True
    lock_all_spins: bool = False
    spectral_radius: float = 0.8
    sensor_period: float = 0.005
    clearance_stabiliser_stiffness: float = 0.0
    nan_check: bool = True
    clearance_joints: bool = True
    coupling: ForceCoupling = ForceCoupling.PRE_STEP
    clearance_coupling: ClearanceCoupling = ClearanceCoupling.USER_FUNCTION
    newton_absolute_tolerance: float = 1e-6
    newton_relative_tolerance: float = 1e-8
    newton_max_iterations: int = 25
    newton_start: NewtonStart = NewtonStart.PREVIOUS


#: Largest number of times a time step is halved when its Newton iteration fails [-].
MAX_STEP_HALVINGS = 6


@dataclass
class SimulationResult:
    """What a dynamic run produced.

    Attributes
    ----------
    time : ndarray
        Sensor sample times [s].
    sensors : dict[str, ndarray]
        Sensor name -> samples, shape (T, 3) (accelerations [m/s^2], angular velocities [rad/s]).
    steps : int
        Time steps accepted (halved steps count one each; rejected attempts not at all).
    wall_time : float
        Wall-clock time of the solver call [s].
    newton_iterations : int
        Newton iterations in total.
    jacobian_updates : int
    end_time : float
        Simulated time reached [s].
    """

    time: np.ndarray
    sensors: dict
    steps: int
    wall_time: float
    newton_iterations: int
    jacobian_updates: int
    end_time: float

    def to_pandas(self):
        import pandas as pd
        cols = {}
        for name, v in self.sensors.items():
            for k, c in enumerate("xyz"):
                cols[f"{name}_{c}"] = v[:, k]
        return pd.DataFrame(cols, index=pd.Index(self.time, name="time [s]"))


@dataclass
class ModalResult:
    """Complex eigenvalues of the linearised, constrained system.

    Attributes
    ----------
    eigenvalue : ndarray (n,) complex
        ``lambda = -zeta omega_n +- i omega_d`` [1/s] (one of each conjugate pair, Im >= 0).
    frequency : ndarray (n,)
        Undamped natural frequency ``|lambda| / 2 pi`` [Hz].
    damping_ratio : ndarray (n,)
        ``-Re(lambda) / |lambda|`` [-].
    body_motion : ndarray (n, B, 6) complex
        Mode shape per body: translation of the centre of mass and small rotation about the
        vehicle axes ``[x, y, z, rx, ry, rz]`` [m], [rad] (arbitrary scale).
    body_energy : ndarray (n, B, 6)
        Kinetic-energy share of each body and motion, ``m |v|^2`` and ``J_ii |w_i|^2``, normalised
        to sum 1 per mode [-].
    """

    eigenvalue: np.ndarray
    frequency: np.ndarray
    damping_ratio: np.ndarray
    body_motion: np.ndarray
    body_energy: np.ndarray


@dataclass
class _BodyMap:
    name: str
    index: int
    kind: BodyKind
    node: int
    obj: int
    ltg: np.ndarray
    R0: np.ndarray          # node reference rotation (node axes -> global) at the reference
    node_type: str          # "ep" or "rxyz"


class EngineModel:
    """An Exudyn model of a vehicle; built by :func:`build_vehicle_model`.

    The Exudyn system is private. Public access is by body name or engine body index (the order
    of ``vehicle.bodies``).
    """

    # How provider loads reach the engine (set before build_vehicle_model; benchmarks only):
    # "carrier" = one ObjectGenericODE2 forceVector write per step, "loads" = one
    # LoadForceVector + LoadTorqueVector per body (SetLoadParameter twice per body and step).
    _LOAD_WRITER = "carrier"
    _carrier = None
    _carrier_bodies: tuple = ()

    def __init__(self, vehicle: Vehicle, speed: float, options: EngineOptions):
        self.vehicle = vehicle
        self.speed = float(speed)
        self.options = options
        self._SC = exu.SystemContainer()
        self._mbs = self._SC.AddSystem()
        self._bodies: list[_BodyMap] = []
        self._index: dict[str, int] = {}
        self._providers: list[ForceProvider] = []
        self._loads: dict[int, tuple[int, int]] = {}
        self._supports: list[tuple[int, int, np.ndarray, np.ndarray]] = []  # (ws body, obj, local_v, ground point)
        self._elements: list[dict] = []
        self._sensor_ids: dict[str, int] = {}
        self._omega: dict[str, float] = {}
        # spin coordinate of each driven wheelset at the initial state (set_initial_state): the
        # driver prescribes spin0 + omega t, so a wheelset pitched by a gradient (its Rxyz spin
        # coordinate then holds the pitch) starts on its constraint
        self._spin0: dict[str, float] = {}
        self._keep: list = []
        self._stop: StopInfo | None = None
        self.assumptions: list[str] = []

    # ---------------------------------------------------------------- public maps
    @property
    def body_names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self._bodies)

    def clearance_jacobian(self) -> str | None:
        """How the Newton matrix gets the clearance-joint stiffness, for the run metadata:
        ``"compiled, forward differences"`` etc.; None without clearance user functions."""
        uf = getattr(self, "_clearance_uf", None)
        if uf is None:
            return None
        from vtihomolog.engine.connector_uf import JacobianMode
        if uf.jacobian is JacobianMode.COMPILED:
            return f"compiled, {uf.groups[0].differences.value} differences"
        return "Exudyn numerical differentiation of the force user function"

    def body_index(self, name: str) -> int:
        """Engine body index of a body name."""
        try:
            return self._index[name]
        except KeyError as exc:
            raise KeyError(f"no body '{name}' in the model") from exc

    def node_of(self, name: str) -> int:
        """Exudyn node number of a body."""
        return self._bodies[self.body_index(name)].node

    def object_of(self, name: str) -> int:
        """Exudyn object number of a body."""
        return self._bodies[self.body_index(name)].obj

    def ltg(self, name: str) -> np.ndarray:
        """Global ODE2 coordinate indices of a body's node (position first, then rotation)."""
        return self._bodies[self.body_index(name)].ltg.copy()

    @property
    def wheel_angular_speed(self) -> dict[str, float]:
        """Prescribed spin rate per constrained wheelset [rad/s]."""
        return dict(self._omega)

    @property
    def number_of_coordinates(self) -> int:
        return int(self._mbs.systemData.ODE2Size())

    # ---------------------------------------------------------------- state
    def _prepare_state_maps(self) -> None:
        ep = [b for b in self._bodies if b.node_type == "ep"]
        rx = [b for b in self._bodies if b.node_type == "rxyz"]
        self._ep_idx = np.array([b.index for b in ep], int)
        self._rx_idx = np.array([b.index for b in rx], int)
        L = np.array([b.ltg for b in ep], int).reshape(len(ep), 7)
        self._ep_pos, self._ep_rot = L[:, :3].ravel(), L[:, 3:].ravel()
        L = np.array([b.ltg for b in rx], int).reshape(len(rx), 6)
        self._rx_pos, self._rx_rot = L[:, :3].ravel(), L[:, 3:].ravel()
        # node axes -> vehicle-aligned body axes; only the Rxyz wheelsets are turned
        self._rx_R0T = np.array([b.R0.T for b in rx]).reshape(len(rx), 3, 3)
        self._qref = np.array(self._mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Reference))
        nb = len(self._bodies)
        self._state = BodyState(0.0, np.zeros((nb, 3)), np.zeros((nb, 3, 3)), np.zeros((nb, 3)),
                                np.zeros((nb, 3)))
        # compiled gather (vtihomolog.engine.providers.gather_body_state): node type and global
        # coordinate indices per body, and the node-axes -> body-axes rotation of every body
        from vtihomolog.engine.providers import NODE_EP, NODE_RXYZ
        bmap = np.full((nb, 8), -1, np.int64)
        for b in self._bodies:
            bmap[b.index, 0] = NODE_EP if b.node_type == "ep" else NODE_RXYZ
            bmap[b.index, 1:1 + b.ltg.size] = b.ltg
        self._bmap = bmap
        self._R0T = np.ascontiguousarray(np.array([b.R0.T for b in self._bodies], float).reshape(nb, 3, 3))
        # load carrier: per body its local indices in the carrier's forceVector and the global
        # indices of its rotation coordinates (vtihomolog.engine.providers.generalized_loads)
        wmap = np.full((nb, 12), -1, np.int64)
        off = 0
        if self._carrier is not None:
            ltg = np.asarray(self._mbs.systemData.GetObjectLTGODE2(self._carrier), int)
            for i in self._carrier_bodies:
                b = self._bodies[i]
                n = b.ltg.size
                if not np.array_equal(ltg[off:off + n], b.ltg):
                    raise ModelBuildError("load carrier coordinates do not match the body nodes")
                wmap[i, 0] = bmap[i, 0]
                wmap[i, 1:1 + n] = np.arange(off, off + n)
                wmap[i, 8:8 + n - 3] = b.ltg[3:]
                off += n
        self._wmap = wmap
        self._fvec = np.zeros(off)

    def state(self) -> BodyState:
        """Current body states (from the live coordinate vectors, one compiled call).

        Returns
        -------
        BodyState
            Refreshed in place on every call; copy what you keep.
        """
        from vtihomolog.engine.providers import gather_body_state
        sd = self._mbs.systemData
        s = self._state
        s.time = sd.GetTime()
        gather_body_state(sd.GetODE2Coordinates(copy=False), sd.GetODE2Coordinates_t(copy=False),
                          self._qref, self._bmap, self._R0T, s.position, s.rotation, s.velocity,
                          s.angular_velocity)
        return s

    def _state_numpy(self) -> BodyState:
        """:meth:`state` by the numpy rotation helpers of :mod:`vtihomolog.engine.state`
        (the reference of the compiled gather; a new BodyState)."""
        nb = len(self._bodies)
        s = BodyState(0.0, np.zeros((nb, 3)), np.zeros((nb, 3, 3)), np.zeros((nb, 3)),
                      np.zeros((nb, 3)))
        sd = self._mbs.systemData
        q = sd.GetODE2Coordinates(copy=False)
        v = sd.GetODE2Coordinates_t(copy=False)
        s.time = sd.GetTime()
        ref = self._qref
        if self._ep_idx.size:
            i, P, R = self._ep_idx, self._ep_pos, self._ep_rot
            n = i.size
            s.position[i] = (ref[P] + q[P]).reshape(n, 3)
            s.velocity[i] = v[P].reshape(n, 3)
            e = (ref[R] + q[R]).reshape(n, 4)
            s.rotation[i] = rotation_euler_parameters(e)
            s.angular_velocity[i] = angular_velocity_euler_parameters(e, v[R].reshape(n, 4))
        if self._rx_idx.size:
            i, P, R = self._rx_idx, self._rx_pos, self._rx_rot
            n = i.size
            s.position[i] = (ref[P] + q[P]).reshape(n, 3)
            s.velocity[i] = v[P].reshape(n, 3)
            a = (ref[R] + q[R]).reshape(n, 3)
            s.rotation[i] = rotation_rxyz(a) @ self._rx_R0T
            s.angular_velocity[i] = angular_velocity_rxyz(a, v[R].reshape(n, 3))
        return s

    def node_output(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """State of one body from Exudyn's own per-node getters (slow; for checks and debugging).

        Returns
        -------
        position [m], rotation (vehicle-aligned body axes -> global) [-], velocity [m/s],
        angular velocity (global) [rad/s]
            The same quantities :meth:`state` computes vectorised.
        """
        b = self._bodies[self.body_index(name)]
        mbs, O = self._mbs, exu.OutputVariableType
        R = np.asarray(mbs.GetNodeOutput(b.node, O.RotationMatrix), float).reshape(3, 3)
        return (np.asarray(mbs.GetNodeOutput(b.node, O.Position), float), R @ b.R0.T,
                np.asarray(mbs.GetNodeOutput(b.node, O.Velocity), float),
                np.asarray(mbs.GetNodeOutput(b.node, O.AngularVelocity), float))

    def set_initial_state(self, position, rotation, velocity, angular_velocity) -> None:
        """Set the initial (and current) state of every body for the next :meth:`simulate`.

        Parameters
        ----------
        position : array_like, shape (B, 3)
            Centre-of-mass positions, global [m].
        rotation : array_like, shape (B, 3, 3)
            Rotation matrices, vehicle-aligned body axes -> global [-].
        velocity : array_like, shape (B, 3)
            Centre-of-mass velocities, global [m/s].
        angular_velocity : array_like, shape (B, 3)
            Angular velocities, global axes [rad/s].

        Raises
        ------
        ModelBuildError
            Non-finite input, or an Rxyz wheelset node at its singular orientation (heading
            +-90 deg from the reference).

        Notes
        -----
        Euler-parameter nodes: ``e`` from the rotation matrix (Shepperd's method, ``e0 >= 0``),
        ``e_t = G(e)^T omega / 2`` (the inverse of Eq. (6.98) in [1] for unit ``e``). Rxyz nodes:
        angles of ``R_node = R R0`` for ``Rx(a0) Ry(a1) Rz(a2)``, rates from
        ``omega = G(a) a_t`` (:func:`~vtihomolog.engine.state.angular_velocity_rxyz`) solved for
        ``a_t``. Coordinates are stored relative to the reference configuration.

        References
        ----------
        [1] Nikravesh P.E. (1988) Computer-Aided Analysis of Mechanical Systems, Prentice-Hall.
        """
        B = len(self._bodies)
        try:
            P = np.asarray(position, float).reshape(B, 3)
            R = np.asarray(rotation, float).reshape(B, 3, 3)
            V = np.asarray(velocity, float).reshape(B, 3)
            W = np.asarray(angular_velocity, float).reshape(B, 3)
        except ValueError as exc:
            raise ModelBuildError(f"initial state arrays must have shapes ({B}, 3) and ({B}, 3, 3)") from exc
        if not all(np.isfinite(a).all() for a in (P, R, V, W)):
            raise ModelBuildError("initial state must be finite")
        ref = self._qref
        q = np.zeros(ref.size)
        v = np.zeros(ref.size)
        for b in self._bodies:
            L, i = b.ltg, b.index
            q[L[:3]] = P[i] - ref[L[:3]]
            v[L[:3]] = V[i]
            Rn = R[i] @ b.R0
            if b.node_type == "ep":
                e = _euler_parameters(Rn)
                q[L[3:]] = e - ref[L[3:]]
                e0, e1, e2, e3 = e
                G = np.array([[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]])
                v[L[3:]] = 0.5 * G.T @ W[i]
            else:
                a1 = math.asin(float(np.clip(Rn[0, 2], -1.0, 1.0)))
                if abs(math.cos(a1)) < 1e-6:
                    raise ModelBuildError(f"body '{b.name}': Rxyz node at its singular orientation")
                a0 = math.atan2(-Rn[1, 2], Rn[2, 2])
                a2 = math.atan2(-Rn[0, 1], Rn[0, 0])
                q[L[3:]] = np.array([a0, a1, a2]) - ref[L[3:]]
                c0, s0, c1, s1 = math.cos(a0), math.sin(a0), math.cos(a1), math.sin(a1)
                G = np.array([[1.0, 0.0, s1], [0.0, c0, -s0 * c1], [0.0, s0, c0 * c1]])
                v[L[3:]] = np.linalg.solve(G, W[i])
        self._spin0.clear()
        for b in self._bodies:
            if b.name in self._omega and b.node_type == "rxyz":
                self._spin0[b.name] = float(q[b.ltg[5]])
        sd = self._mbs.systemData
        for cfg in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            sd.SetODE2Coordinates(list(q), cfg)
            sd.SetODE2Coordinates_t(list(v), cfg)

    def request_stop(self, info: StopInfo) -> None:
        """Ask the running :meth:`simulate` to stop after the current step.

        For force providers that detect a stop condition (derailment, penetration): the step
        ends, :meth:`simulate` raises :class:`~vtihomolog.errors.SimulationStopped` with ``info``
        and the partial result. The first request of a run wins.
        """
        if self._stop is None:
            self._stop = info

    # ---------------------------------------------------------------- force providers
    @property
    def force_providers(self) -> tuple:
        """Registered force providers, in call order."""
        return tuple(self._providers)

    def add_force_provider(self, provider: ForceProvider) -> None:
        """Register a force provider; its loads are applied from the next step on.

        Parameters
        ----------
        provider : ForceProvider
            Called once per step with the state at the start of the step.
        """
        if not isinstance(provider, ForceProvider):
            raise TypeError("a force provider needs a 'bodies' attribute and a compute(t, state) method")
        for b in np.asarray(provider.bodies, int):
            if int(b) not in self._loads:
                raise ModelBuildError(f"force provider loads body {int(b)}, which has no load slot; "
                                      "declare the bodies at build time (load_bodies)")
        self._providers.append(provider)
        self._load_bodies = np.array(sorted({int(b) for p in self._providers
                                             for b in np.asarray(p.bodies, int)}), int)

    def _apply_providers(self, t: float) -> None:
        st = self.state()
        loads = []
        for p in self._providers:
            f, m = p.compute(t, st)
            # a provider with applies_loads=False only advances its own state (e.g. the
            # impact velocities of clearance joints that Exudyn evaluates implicitly, the
            # step clock, the recorder)
            if getattr(p, "applies_loads", True):
                loads.append((f, m))
        if len(loads) == 1:
            # the usual case (one contact provider): its arrays as they are, no sum
            F = np.ascontiguousarray(loads[0][0], dtype=float)
            M = np.ascontiguousarray(loads[0][1], dtype=float)
        else:
            nb = len(self._bodies)
            F = np.zeros((nb, 3))
            M = np.zeros((nb, 3))
            for f, m in loads:
                F += f
                M += m
        mbs = self._mbs
        if not self._load_bodies.size:
            return
        if not (np.isfinite(F).all() and np.isfinite(M).all()):
            # never hand a non-finite load to Exudyn: its fast module (no range checks) crashes
            # the process on the failing Newton step instead of reporting it
            bad = sorted({int(b) for b in np.flatnonzero(~(np.isfinite(F).all(axis=1)
                                                           & np.isfinite(M).all(axis=1)))})
            self.request_stop(StopInfo(StopReason.DIVERGED, float(t), self.speed * float(t),
                                       f"non-finite load from a force provider on bodies {bad}"))
            F = np.where(np.isfinite(F), F, 0.0)
            M = np.where(np.isfinite(M), M, 0.0)
        if self._carrier is not None:
            # one write: generalised forces of all loaded bodies into the carrier's forceVector
            # (~1 us, against ~1.5 us per SetLoadParameter and two per body)
            from vtihomolog.engine.providers import generalized_loads
            generalized_loads(F, M, mbs.systemData.GetODE2Coordinates(copy=False), self._qref,
                              self._wmap, self._load_bodies, self._fvec)
            mbs.SetObjectParameter(self._carrier, "forceVector", self._fvec)
            return
        for b in self._load_bodies:
            lf, lm = self._loads[int(b)]
            mbs.SetLoadParameter(lf, "loadVector", F[b])
            mbs.SetLoadParameter(lm, "loadVector", M[b])

    # ---------------------------------------------------------------- results of the statics
    def support_reactions(self) -> np.ndarray:
        """Forces of the supports on the wheelsets, per wheelset and side.

        Returns
        -------
        ndarray, shape (W, 2, 3)
            Global force on the wheelset at its left (index 0, +y) and right support [N];
            the z component is the wheel load.
        """
        if not self._supports:
            raise ModelBuildError("the model has no supports")
        st = self.state()
        k = np.asarray(self.options.support_stiffness, float)
        d = np.asarray(self.options.support_damping, float)
        out = []
        for (b, _obj, local_v, ground) in self._supports:
            bi = np.array([b])
            p = st.point_position(bi, local_v[None])[0]
            v = st.point_velocity(bi, local_v[None])[0]
            out.append(-(k * (p - ground) + d * v))
        return np.array(out).reshape(-1, 2, 3)

    @property
    def support_wheelsets(self) -> tuple[str, ...]:
        """Wheelset names in the order of :meth:`support_reactions`."""
        return tuple(self._bodies[s[0]].name for s in self._supports[::2])

    def element_states(self) -> list[dict]:
        """Deflection and tension of every linear element in the current state.

        Returns
        -------
        list of dict
            Keys ``name``, ``type``, ``deflection`` [m] (element coordinate minus its free value),
            ``tension`` [N] (positive pulls the attachment points together), ``preloaded`` (bool).
        """
        st = self.state()
        out = []
        for el in self._elements:
            bi, bj = np.array([el["bi"]]), np.array([el["bj"]])
            pi = st.point_position(bi, el["pi"][None])[0]
            pj = st.point_position(bj, el["pj"][None])[0]
            d = pj - pi
            if el["type"] == "point_to_point":
                u = float(np.linalg.norm(d))
            elif el["frame"] is AxisFrame.BODY_I:
                u = float(d @ (st.rotation[el["bi"]] @ el["axis"]))
            else:
                u = float(d @ el["axis"])
            defl = u - el["u_free"]
            out.append(dict(name=el["name"], type=el["type"], deflection=defl,
                            tension=el["k"] * defl, preloaded=el["preloaded"]))
        return out

    # ---------------------------------------------------------------- solvers
    def _settings(self, dt: float | None = None, duration: float | None = None):
        ss = exu.SimulationSettings()
        ss.solution.file.write = False
        ss.solution.sensors.writePeriod = self.options.sensor_period
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        ss.timeIntegration.verboseMode = 0
        ss.staticSolver.verboseMode = 0
        if dt is not None:
            n = int(round(duration / dt))
            ss.timeIntegration.numberOfSteps = n
            ss.timeIntegration.endTime = n * dt
            ss.timeIntegration.newton.useModifiedNewton = True
            # the default 1e-10 cannot be met by a residual of ~1e5 N forces that is already in
            # equilibrium (round-off), which made Newton fail and halve the step from a
            # static equilibrium; 1e-6 is still ~1e-11 of the wheel loads
            ss.timeIntegration.newton.absoluteTolerance = self.options.newton_absolute_tolerance
            ss.timeIntegration.newton.relativeTolerance = self.options.newton_relative_tolerance
            ss.timeIntegration.newton.maxIterations = int(self.options.newton_max_iterations)
            ss.timeIntegration.generalizedAlpha.spectralRadius = self.options.spectral_radius
            # a step whose Newton iteration fails is retried with half the step (Exudyn's
            # adaptive step), at most MAX_STEP_HALVINGS times, then the run stops
            # (SOLVER_FAILED); the default floor of 1e-8 s let a diverging run halve for ever.
            # The detailed LRV needs it: modified Newton fails at some clearance-joint impacts
            # at dt = 1e-4 s (~3 % of the steps are retried). Providers see the retries: a
            # pre-step call at a time not after the previous one (see the force-provider
            # protocol); the flexible track steps on its own dt grid and rolls back
            ss.timeIntegration.adaptiveStep = True
            ss.timeIntegration.minimumStepSize = dt / 2.0 ** MAX_STEP_HALVINGS * (1.0 - 1e-9)
        return ss

    def solve_static(self) -> None:
        """Bring the model to static equilibrium (Newton, ``mbs.SolveStatic``).

        The equilibrium becomes the initial state of later dynamic runs and linearisations.

        Raises
        ------
        SimulationStopped
            If the static solver fails (reason SOLVER_FAILED).
        """
        ss = self._settings()
        ss.staticSolver.newton.relativeTolerance = 1e-10
        ss.staticSolver.newton.absoluteTolerance = 1e-6
        ss.staticSolver.numberOfLoadSteps = 1
        try:
            ok = self._mbs.SolveStatic(ss, updateInitialValues=True)
        except (exu.SolverError, RuntimeError) as exc:
            hint = ""
            if self.vehicle.clearance_joints and not self.options.clearance_stabiliser_stiffness:
                hint = ("; centred clearance joints have no stiffness: build with "
                        "EngineOptions(clearance_stabiliser_stiffness=...) for statics")
            raise SimulationStopped(StopInfo(StopReason.SOLVER_FAILED, 0.0, 0.0,
                                             f"static solver: {exc}{hint}")) from exc
        if not ok:
            raise SimulationStopped(StopInfo(StopReason.SOLVER_FAILED, 0.0, 0.0, "static solver did not converge"))
        sd = self._mbs.systemData
        q = np.array(sd.GetODE2Coordinates(exu.ConfigurationType.Initial))
        if not np.all(np.isfinite(q)):
            raise SimulationStopped(StopInfo(StopReason.DIVERGED, 0.0, 0.0, "static solution not finite"))
        # The static solver evaluates the driver offsets at its end time (1 s) and leaves the
        # velocities at zero: put the spin angles back to the reference (the wheelsets are
        # axisymmetric and loaded on their axle only) and let every wheelset roll at v / r0
        # again, consistent with the driver constraints at t = 0.
        v = np.zeros_like(q)
        for b in self._bodies:
            if b.kind is BodyKind.WHEELSET and b.node_type == "rxyz":
                q[b.ltg[5]] = 0.0
                v[b.ltg[5]] = self.speed / _wheel_radius(self.vehicle, b.name)
        sd.SetODE2Coordinates(list(q), exu.ConfigurationType.Initial)
        sd.SetODE2Coordinates_t(list(v), exu.ConfigurationType.Initial)
        sd.SetODE2Coordinates(list(q), exu.ConfigurationType.Current)
        sd.SetODE2Coordinates_t(list(v), exu.ConfigurationType.Current)

    def linearise(self):
        """Linearise about the initial state (the static equilibrium after :meth:`solve_static`).

        Returns
        -------
        M, K, D : ndarray (n, n)
            Mass, stiffness and damping matrices of the ODE2 coordinates.
        N : ndarray (n, m)
            Orthonormal basis of the null space of the constraint Jacobian (columns); the
            constrained system is ``N^T M N``, ... in ``m`` independent coordinates.

        Notes
        -----
        The constraint-force contribution ``d(C_q^T lambda)/dq`` is not part of Exudyn's ODE2
        Jacobian; for ideal revolute joints carrying vertical load at the joint centre it is zero
        to first order, for the Euler-parameter normalisation it vanishes with its multiplier.
        """
        ss = self._settings()
        res = self._mbs.ComputeLinearizedSystem(ss, projectIntoConstraintNullspace=False,
                                                returnConstraintJacobian=True)
        M, K, D = (np.asarray(x) for x in res[:3])
        n = M.shape[0]
        if len(res) > 3 and len(res[3]):
            C = np.asarray(res[3])          # (n, nAE)
            U, s, _ = np.linalg.svd(C)
            rank = int((s > 1e-10 * max(s.max(), 1.0)).sum())
            N = U[:, rank:]
        else:
            N = np.eye(n)
        return M, K, D, N

    def modes(self) -> ModalResult:
        """Complex modes of the linearised system about the initial state.

        Returns
        -------
        ModalResult
            Modes sorted by undamped natural frequency; rigid-body (zero-frequency) modes included.
        """
        import scipy.linalg as sla
        M, K, D, N = self.linearise()
        Mr, Kr, Dr = N.T @ M @ N, N.T @ K @ N, N.T @ D @ N
        m = Mr.shape[0]
        # first-order form  [0 I; -M^-1 K  -M^-1 D]
        Minv = np.linalg.inv(Mr)
        A = np.block([[np.zeros((m, m)), np.eye(m)], [-Minv @ Kr, -Minv @ Dr]])
        lam, V = sla.eig(A)
        keep = lam.imag >= -1e-9
        # overdamped (real) pairs: keep each real root once
        lam, V = lam[keep], V[:, keep]
        wn = np.abs(lam)
        order = np.argsort(wn)
        lam, V, wn = lam[order], V[:, order], wn[order]
        zeta = np.where(wn > 0, -lam.real / np.where(wn > 0, wn, 1), 0.0)
        X = N @ V[:m]                       # full coordinates (n, modes)
        motion = self._body_motion(X)       # (modes, B, 6)
        energy = self._body_energy(motion)
        return ModalResult(lam, wn / (2 * np.pi), zeta, motion, energy)

    def _body_motion(self, X: np.ndarray) -> np.ndarray:
        """Mode shape in full coordinates -> [u, theta] per body in vehicle axes."""
        q0 = self._qref + np.array(self._mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial))
        nm = X.shape[1]
        out = np.zeros((nm, len(self._bodies), 6), complex)
        for b in self._bodies:
            L = b.ltg
            out[:, b.index, :3] = X[L[:3]].T
            rep = np.repeat(q0[L[3:]][None], nm, 0)
            if b.node_type == "ep":
                # small rotation theta = 2 G(e) de: the same linear map as the angular velocity
                out[:, b.index, 3:] = angular_velocity_euler_parameters(rep, X[L[3:]].T)
            else:
                out[:, b.index, 3:] = angular_velocity_rxyz(rep, X[L[3:]].T)
        return out

    def _body_energy(self, motion: np.ndarray) -> np.ndarray:
        w = np.zeros((len(self._bodies), 6))
        for b, body in zip(self._bodies, self.vehicle.bodies):
            J = np.asarray(body.inertia, float)
            w[b.index, :3] = body.mass
            w[b.index, 3:] = np.diag(J)
        e = np.abs(motion) ** 2 * w[None]
        tot = e.sum(axis=(1, 2), keepdims=True)
        return e / np.where(tot > 0, tot, 1.0)

    def simulate(self, duration: float, dt: float = 1e-4) -> SimulationResult:
        """Integrate from the initial state for ``duration`` [s] with step ``dt`` [s].

        Every call starts from the initial state: the reference configuration, or the static
        equilibrium after :meth:`solve_static`. Force providers are called once per step
        (pre-step callback, with the state at the start of the step). Before every Newton
        residual one pre-Newton callback sets the start value of the step (first residual of a
        step, ``EngineOptions.newton_start``) and, with
        ``connector_uf.ForceEvaluation.PRE_NEWTON``, writes the clearance forces of the current
        iterate; it is removed again at the end.

        Returns
        -------
        SimulationResult

        Raises
        ------
        SimulationStopped
            On NaN/inf in the state (DIVERGED) or solver failure (SOLVER_FAILED); ``partial``
            holds the :class:`SimulationResult` up to the stop.
        """
        if duration <= 0 or dt <= 0:
            raise ValueError("duration and dt must be > 0")
        ss = self._settings(dt, duration)
        self._stop = None
        mbs = self._mbs
        mbs.SetPreStepUserFunction(0)
        mbs.SetPreNewtonResidualUserFunction(0)
        sd = mbs.systemData
        start = None
        if self.options.newton_start is NewtonStart.PREVIOUS:
            start = _PreviousStart(sd, generalized_alpha_parameters(self.options.spectral_radius))
        uf = getattr(self, "_clearance_uf", None)
        forces = uf.residual_forces() if uf is not None else None   # None: Exudyn calls the UF
        pre_newton_providers = bool(self._providers) and self.options.coupling is ForceCoupling.PRE_NEWTON
        if self._providers and not pre_newton_providers:
            def pre(mbs_, t):
                self._apply_providers(t)
                return self._stop is None      # a provider may request a stop (request_stop)
            mbs.SetPreStepUserFunction(pre)
        if pre_newton_providers:
            # not called for the initial accelerations (EXUDYN_NOTES 1.6)
            ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
        if start is not None or forces is not None or pre_newton_providers:
            # one callback before every Newton residual: start value of the step (iteration 0
            # only), then the state-dependent forces at the current iterate
            def pre_newton(mbs_, t, newton_it, discontinuous_it):
                if start is not None and newton_it == 0:
                    start(t)
                if forces is not None:
                    forces()
                if pre_newton_providers:
                    self._apply_providers(t)
            mbs.SetPreNewtonResidualUserFunction(pre_newton)
        nan_check = self.options.nan_check
        self._accepted_steps = 0
        t_begin = float(mbs.systemData.GetTime())

        def post(mbs_, t):
            # called once per accepted step (not for the attempts Exudyn rejects and halves)
            # and once at the initial state
            if t > t_begin:
                self._accepted_steps += 1
            if self._stop is not None:         # requested by a provider (request_stop)
                return False
            if nan_check and not np.isfinite(sd.GetODE2Coordinates(copy=False)).all():
                self._stop = StopInfo(StopReason.DIVERGED, float(t), self.speed * float(t),
                                      "non-finite coordinates")
                return False
            return True
        mbs.SetPostStepUserFunction(post)
        t0 = _time.perf_counter()
        failure = None
        try:
            if forces is not None:
                # the item's forceVector replaces its force user function for this run, set
                # from the initial state for the initial accelerations, then before every
                # Newton residual
                forces.begin(exu.ConfigurationType.Initial)
            mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except (exu.SolverError, RuntimeError) as exc:
            failure = exc
        finally:
            mbs.SetPreNewtonResidualUserFunction(0)
            if forces is not None:
                forces.end()
        wall = _time.perf_counter() - t0
        result = self._collect(wall, dt)
        if failure is not None:
            t = float(mbs.systemData.GetTime())
            detail = str(failure)
            try:
                ok, msg = exu.SolverSuccess(mbs.sys["dynamicSolver"])
                if msg:
                    detail = f"{detail}: {msg}"
            except (KeyError, TypeError, ValueError):
                pass
            raise SimulationStopped(StopInfo(StopReason.SOLVER_FAILED, t, self.speed * t, detail),
                                    partial=result) from failure
        if self._stop is not None:
            raise SimulationStopped(self._stop, partial=result)
        return result

    def _collect(self, wall: float, dt: float) -> SimulationResult:
        mbs = self._mbs
        data = {}
        t = np.zeros(0)
        for name, s in self._sensor_ids.items():
            arr = np.asarray(mbs.GetSensorStoredData(s))
            if arr.ndim == 2 and arr.shape[0]:
                t = arr[:, 0]
                data[name] = arr[:, 1:4]
            else:
                data[name] = np.zeros((0, 3))
        solver = mbs.sys.get("dynamicSolver")
        it = getattr(solver, "it", None)
        steps = int(getattr(self, "_accepted_steps", 0))
        newton = int(getattr(it, "newtonStepsCount", 0)) if it is not None else 0
        jac = int(getattr(it, "newtonJacobiCount", 0)) if it is not None else 0
        return SimulationResult(t, data, steps, wall, newton, jac, float(mbs.systemData.GetTime()))


def generalized_alpha_parameters(spectral_radius: float) -> tuple[float, float, float, float]:
    """Parameters of Exudyn's generalised-alpha method for a spectral radius at infinity.

    Parameters
    ----------
    spectral_radius : float
        Spectral radius at infinity rho_inf [-], 0 <= rho_inf <= 1.

    Returns
    -------
    alpha_m, alpha_f, gamma, beta : float
        [-]: ``alpha_m = (2 rho - 1) / (rho + 1)``, ``alpha_f = rho / (rho + 1)``,
        ``gamma = 1/2 + alpha_f - alpha_m``, ``beta = (gamma + 1/2)^2 / 4``.

    Raises
    ------
    ModelBuildError
        If the spectral radius is outside [0, 1].

    Notes
    -----
    Eqs. (24)-(25) of [1] (with Exudyn's naming: its ``alphaF`` is the alpha_f of [1]); the
    values Exudyn prints for rho_inf = 0.8 are alpha_m = 1/3, alpha_f = 4/9, gamma = 11/18,
    beta = 0.308642 (tests/unit/test_engine_newton_start.py).

    References
    ----------
    [1] Chung J., Hulbert G.M. (1993) A time integration algorithm for structural dynamics with
        improved numerical dissipation: the generalized-alpha method. J. Appl. Mech. 60, 371-375.
    """
    rho = float(spectral_radius)
    if not 0.0 <= rho <= 1.0:
        raise ModelBuildError(f"spectral radius must be in [0, 1], got {rho!r}")
    am = (2.0 * rho - 1.0) / (rho + 1.0)
    af = rho / (rho + 1.0)
    gamma = 0.5 + af - am
    return am, af, gamma, 0.25 * (gamma + 0.5) ** 2


#: Exudyn's configurations read by the Newton start (looked up once, not per step)
_START_OF_STEP = exu.ConfigurationType.StartOfStep
_CURRENT = exu.ConfigurationType.Current


def newton_start_previous(system_data, step_size: float, parameters) -> None:
    """Start value ``a_{n+1} = a_n`` and previous multipliers for a step's Newton iteration.

    Parameters
    ----------
    system_data : exudyn SystemData
        ``mbs.systemData`` during a dynamic solve, right after Exudyn has set up its start
        value of the step (the first pre-Newton-residual call of the step).
    step_size : float
        Size of the current step h [s] (> 0).
    parameters : tuple of float
        ``(alpha_m, alpha_f, gamma, beta)`` [-] of :func:`generalized_alpha_parameters`.

    Notes
    -----
    Exudyn's generalised-alpha method (Algorithm 1 of [1]) starts the Newton iteration of a
    step with the accelerations ``a_{n+1} = 0`` and the Lagrange multipliers ``lambda = 0``
    (``CSolverBase::Newton``, ``ComputeNewtonUpdate(initial=true)``), the positions and
    velocities consistent with that through the integration formulas

        q_{n+1} = q_n + h v_n + h^2 (1/2 - beta) a*_n + h^2 beta a*_{n+1},
        v_{n+1} = v_n + h (1 - gamma) a*_n + h gamma a*_{n+1},
        (1 - alpha_m) a*_{n+1} = (1 - alpha_f) a_{n+1} + alpha_f a_n - alpha_m a*_n,

    (a* the algorithmic accelerations). Every Newton increment moves ``q, v, a`` together
    along these formulas. On a curve or a gradient every body accelerates and the joints carry
    the axle loads, so the first residual of every step was the whole inertia and reaction
    force (≈ 1.3e5 N for the LRV) and the modified Newton needed 2-3 iterations to bring it
    under the 10 N tolerance with a Jacobian that is many steps old.

    Here the start value is moved along the same formulas to ``a_{n+1} = a_n``:
    ``q += c_q a_n``, ``v += c_v a_n``, ``a = a_n`` with
    ``c_q = h^2 beta (1 - alpha_f) / (1 - alpha_m)`` and
    ``c_v = h gamma (1 - alpha_f) / (1 - alpha_m)`` (the derivatives of ``q_{n+1}``, ``v_{n+1}``
    with respect to ``a_{n+1}``), and ``lambda = lambda_n``. Only the start of the iteration
    changes; the converged step satisfies the same equations of motion, constraints and
    integration formulas (tests/unit/test_engine_newton_start.py checks a linear oscillator
    against an independent implementation of [1]). Exudyn's Newton restart (after divergence)
    resets to its own zero start and is not touched. The shift is added to Exudyn's start value
    (``a += a_n``), so it keeps the relations of whatever start Exudyn made; it assumes the
    plain (not Lie-group) update of the engine's Euler-parameter and Rxyz nodes and
    ``generalizedAlpha.useNewmark = False`` (both hold for every model the engine builds).

    References
    ----------
    [1] Arnold M., Bruls O. (2007) Convergence of the generalized-alpha scheme for constrained
        mechanical systems. Multibody System Dynamics 18, 185-202.
    """
    am, af, gamma, beta = parameters
    h = float(step_size)
    sd = system_data
    a0 = sd.GetODE2Coordinates_tt(_START_OF_STEP, copy=False)
    q = sd.GetODE2Coordinates(_CURRENT, copy=False)
    v = sd.GetODE2Coordinates_t(_CURRENT, copy=False)
    a = sd.GetODE2Coordinates_tt(_CURRENT, copy=False)
    q += (h * h * beta * (1.0 - af) / (1.0 - am)) * a0
    v += (h * gamma * (1.0 - af) / (1.0 - am)) * a0
    a += a0
    if sd.AEsize():
        lam = sd.GetAECoordinates(_CURRENT, copy=False)
        lam[:] = sd.GetAECoordinates(_START_OF_STEP, copy=False)


class _PreviousStart:
    """:func:`newton_start_previous` as the first pre-Newton call of every step."""

    def __init__(self, system_data, parameters):
        self.sd = system_data
        self.parameters = parameters

    def __call__(self, t: float) -> None:
        h = float(t) - self.sd.GetTime(_START_OF_STEP)
        if h > 0.0:
            newton_start_previous(self.sd, h, self.parameters)


# ==================================================================================== build

def _euler_parameters(R: np.ndarray) -> np.ndarray:
    """Unit Euler parameters ``[e0, e1, e2, e3]`` (e0 >= 0) of a rotation matrix (Shepperd)."""
    tr = float(np.trace(R))
    if tr > 0:
        w = math.sqrt(1.0 + tr) * 2
        e = [0.25 * w, (R[2, 1] - R[1, 2]) / w, (R[0, 2] - R[2, 0]) / w, (R[1, 0] - R[0, 1]) / w]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        w = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        e = [(R[2, 1] - R[1, 2]) / w, 0.25 * w, (R[0, 1] + R[1, 0]) / w, (R[0, 2] + R[2, 0]) / w]
    elif R[1, 1] > R[2, 2]:
        w = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        e = [(R[0, 2] - R[2, 0]) / w, (R[0, 1] + R[1, 0]) / w, 0.25 * w, (R[1, 2] + R[2, 1]) / w]
    else:
        w = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        e = [(R[1, 0] - R[0, 1]) / w, (R[0, 2] + R[2, 0]) / w, (R[1, 2] + R[2, 1]) / w, 0.25 * w]
    e = np.array(e, float)
    if e[0] < 0:
        e = -e
    return e / np.linalg.norm(e)


def _inertia_matrix(body) -> np.ndarray:
    J = np.asarray(body.inertia, float)
    if J.shape != (3, 3):
        raise ModelBuildError(f"body '{body.name}': inertia must be a 3x3 tensor")
    return J


def _wheel_radius(vehicle: Vehicle, ws_name: str) -> float:
    for w in vehicle.wheelsets:
        if w.wheelset == ws_name:
            return float(w.nominal_radius)
    # origin at rail-top level: the axle height is the rolling radius
    return float(vehicle.body(ws_name).position[2])


def _support_half_distance(vehicle: Vehicle, ws_name: str, options: EngineOptions) -> float:
    if options.support_half_distance is not None:
        return float(options.support_half_distance)
    for w in vehicle.wheelsets:
        if w.wheelset == ws_name and w.back_to_back > 0:
            # tape circle 70 mm outside the inner face of each wheel (EN 13715 S1002 geometry)
            return 0.5 * float(w.back_to_back) + 0.07
    return 0.75


def build_vehicle_model(vehicle: Vehicle, speed: float = 0.0, options: EngineOptions | None = None,
                        load_bodies: tuple[str, ...] | None = None, *,
                        travel: Callable[[float], float] | None = None,
                        travel_rate: Callable[[float], float] | None = None) -> EngineModel:
    """Build the Exudyn model of a vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        Validated vehicle definition.
    speed : float
        Running speed [m/s]; sets the prescribed wheelset spin ``omega = speed / r0``.
    options : EngineOptions or None
    load_bodies : tuple of str or None
        Bodies that get a force/torque load slot for force providers; None = every body.
    travel : callable or None
        Variable speed (cruise control): ``travel(t)`` = distance run since ``t = 0`` [m]; the
        driven wheelsets then follow ``phi(t) = travel(t) / r0`` [rad] instead of
        ``omega t``. Give it together with ``travel_rate``; None (default): constant ``speed``.
    travel_rate : callable or None
        ``travel_rate(t)`` = d travel / dt, the running speed [m/s] (the constraint's
        velocity offset ``omega(t) = travel_rate(t) / r0`` [rad/s]).

    Returns
    -------
    EngineModel
        Assembled, at the reference configuration.

    Raises
    ------
    ModelBuildError
        If the definition cannot be turned into a model.
    """
    options = options or EngineOptions()
    if not math.isfinite(speed):
        raise ModelBuildError("speed must be finite")
    if (travel is None) != (travel_rate is None):
        raise ModelBuildError("give travel and travel_rate together (variable-speed driver)")
    if travel is not None and not (callable(travel) and callable(travel_rate)):
        raise ModelBuildError("travel and travel_rate must be callables of the time [s]")
    model = EngineModel(vehicle, speed, options)
    mbs = model._mbs
    g = [0.0, 0.0, -float(vehicle.gravity)]
    ground = mbs.AddObject(ObjectGround())
    R_ws = RotationMatrixX(-np.pi / 2)

    # every wheelset starts rolling at omega = v / r0 (about +y for forward running), so the
    # spin constraint of a driven wheelset is consistent with the initial velocities
    # ---- bodies
    for i, body in enumerate(vehicle.bodies):
        if body.name in model._index:
            raise ModelBuildError(f"duplicate body name '{body.name}'")
        if not body.mass > 0:
            raise ModelBuildError(f"body '{body.name}': mass must be > 0")
        J = _inertia_matrix(body)
        is_ws = body.kind is BodyKind.WHEELSET
        if is_ws:
            R0 = np.array(R_ws)
            ntype = exu.NodeType.RotationRxyz if options.wheelset_node is WheelsetNode.RXYZ \
                else exu.NodeType.RotationEulerParameters
        else:
            R0 = np.eye(3)
            ntype = exu.NodeType.RotationEulerParameters
        Jn = R0.T @ J @ R0
        inertia = RigidBodyInertia(mass=float(body.mass), inertiaTensor=Jn)
        w0 = [0.0, float(speed) / _wheel_radius(vehicle, body.name), 0.0] if is_ws else [0.0, 0.0, 0.0]
        d = mbs.CreateRigidBody(name=body.name, referencePosition=list(map(float, body.position)),
                                referenceRotationMatrix=R0, inertia=inertia, gravity=g,
                                initialAngularVelocity=w0, nodeType=ntype, returnDict=True)
        node, obj = int(d["nodeNumber"]), int(d["bodyNumber"])
        bm = _BodyMap(body.name, i, body.kind, node, obj, np.zeros(0, int), R0,
                      "rxyz" if ntype == exu.NodeType.RotationRxyz else "ep")
        model._bodies.append(bm)
        model._index[body.name] = i

    def local(b: int, p) -> list[float]:
        return list(map(float, model._bodies[b].R0.T @ np.asarray(p, float)))

    def obj(b: int):
        # typed index: the Create* helpers take a plain int for a body, a NodeIndex for a node
        return exu.ObjectIndex(model._bodies[b].obj)

    # ---- linear elements (preloads from the linear statics)
    pre = static_preloads(vehicle)
    for el in vehicle.elements:
        if isinstance(el, (PointToPointSpringDamper, DirectionalSpringDamper)):
            gm = element_geometry(vehicle, el)
            u_free = pre.u_free[el.name]
            rec = dict(name=el.name, bi=gm.body_i, bj=gm.body_j, pi=np.asarray(el.point_i, float),
                       pj=np.asarray(el.point_j, float), k=float(el.stiffness), u_free=float(u_free),
                       preloaded=el.free_length is None)
            if isinstance(el, PointToPointSpringDamper):
                if u_free <= 0:
                    raise ModelBuildError(f"element '{el.name}': the preload needs a free length "
                                          f"{u_free:.4g} m <= 0")
                mbs.CreateSpringDamper(name=el.name, itemNumbers=[obj(gm.body_i), obj(gm.body_j)],
                                       localPosition0=local(gm.body_i, el.point_i),
                                       localPosition1=local(gm.body_j, el.point_j),
                                       referenceLength=float(u_free), stiffness=float(el.stiffness),
                                       damping=float(el.damping), show=False)
                rec.update(type="point_to_point", frame=None, axis=None)
            else:
                e = axis_vector(el.axis)
                if el.frame is AxisFrame.BODY_I:
                    m0 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=obj(gm.body_i),
                                                       localPosition=local(gm.body_i, el.point_i)))
                    m1 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=obj(gm.body_j),
                                                       localPosition=local(gm.body_j, el.point_j)))
                    mbs.AddObject(ObjectConnectorLinearSpringDamper(
                        name=el.name, markerNumbers=[m0, m1], stiffness=float(el.stiffness),
                        damping=float(el.damping), axisMarker0=local(gm.body_i, e),
                        offset=float(u_free)))
                else:
                    m0 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=obj(gm.body_i),
                                                       localPosition=local(gm.body_i, el.point_i)))
                    m1 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=obj(gm.body_j),
                                                       localPosition=local(gm.body_j, el.point_j)))
                    mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                        name=el.name, markerNumbers=[m0, m1], stiffness=[float(x) for x in el.stiffness * e],
                        damping=[float(x) for x in el.damping * e],
                        offset=[float(x) for x in u_free * e]))
                rec.update(type="directional", frame=el.frame, axis=e)
            model._elements.append(rec)
        elif isinstance(el, (PiecewiseLinearElement, SaturatingDamper)):
            pass  # force providers (vtihomolog.engine.providers)
        else:
            raise ModelBuildError(f"element '{getattr(el, 'name', el)}': type "
                                  f"{type(el).__name__} is not supported by the engine")

    # ---- revolute joints
    for j in vehicle.revolute_joints:
        try:
            bi, bj = model._index[j.body_i], model._index[j.body_j]
        except KeyError as exc:
            raise ModelBuildError(f"revolute joint '{j.name}': unknown body {exc}") from exc
        mbs.CreateRevoluteJoint(name=j.name, itemNumbers=[obj(bi), obj(bj)],
                                position=list(map(float, j.position)), axis=list(map(float, j.axis)),
                                useGlobalFrame=True, show=False)

    # ---- statics stabiliser for clearance joints
    if options.clearance_stabiliser_stiffness > 0:
        ks = float(options.clearance_stabiliser_stiffness)
        for cj in vehicle.clearance_joints:
            bi, bj = model._index[cj.body_i], model._index[cj.body_j]
            pi = 0.5 * (np.asarray(cj.p_i, float) + np.asarray(cj.q_i, float))
            pj_global = np.asarray(vehicle.bodies[bi].position, float) + pi
            pj = pj_global - np.asarray(vehicle.bodies[bj].position, float)
            mbs.CreateCartesianSpringDamper(itemNumbers=[obj(bi), obj(bj)], localPosition0=local(bi, pi),
                                            localPosition1=local(bj, pj), stiffness=[ks] * 3,
                                            damping=[0.0] * 3, show=False)
        model.assumptions.append(f"statics stabiliser {ks:g} N/m in every clearance joint")

    # ---- supports
    if options.supports:
        k = list(map(float, options.support_stiffness))
        c = list(map(float, options.support_damping))
        for b in model._bodies:
            if b.kind is not BodyKind.WHEELSET:
                continue
            half = _support_half_distance(vehicle, b.name, options)
            body = vehicle.bodies[b.index]
            for side in (+1.0, -1.0):
                lv = np.array([0.0, side * half, 0.0])
                gp = np.asarray(body.position, float) + lv
                m1 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b.obj, localPosition=local(b.index, lv)))
                m0 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=list(gp)))
                o = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                    markerNumbers=[m0, m1], stiffness=k, damping=c, offset=[0.0, 0.0, 0.0]))
                model._supports.append((b.index, o, lv, gp))

    # ---- drivers / spin constraints
    driven = {d.wheelset for d in vehicle.drivers} if options.drivers else set()
    if options.lock_all_spins:
        driven |= {b.name for b in model._bodies if b.kind is BodyKind.WHEELSET}
    for name in sorted(driven, key=lambda n: model._index.get(n, -1)):
        if name not in model._index:
            raise ModelBuildError(f"driver on unknown wheelset '{name}'")
        b = model._bodies[model._index[name]]
        if b.kind is not BodyKind.WHEELSET:
            raise ModelBuildError(f"driver on '{name}', which is not a wheelset")
        if b.node_type != "rxyz":
            raise ModelBuildError("the simple driver needs Rxyz wheelset nodes "
                                  "(EngineOptions.wheelset_node=WheelsetNode.RXYZ)")
        r0 = _wheel_radius(vehicle, name)
        if not r0 > 0:
            raise ModelBuildError(f"wheelset '{name}': nominal radius must be > 0")
        if travel is not None:
            # variable speed, seed 003 Eqs. (7)-(10) with omega t replaced by s(t) / r0
            model._omega[name] = float(travel_rate(0.0)) / r0
            mbs.CreateCoordinateConstraint(
                itemNumbers=[None, exu.NodeIndex(b.node)], coordinates=[None, 5],
                offsetUserFunction=lambda mbs_, t, itemNumber, lOffset, r=r0, n=name, z=model._spin0:
                z.get(n, 0.0) + travel(t) / r,
                offsetUserFunction_t=lambda mbs_, t, itemNumber, lOffset, r=r0: travel_rate(t) / r,
                show=False)
            continue
        omega = float(speed) / r0
        model._omega[name] = omega
        if omega == 0.0:
            mbs.CreateCoordinateConstraint(
                itemNumbers=[None, exu.NodeIndex(b.node)], coordinates=[None, 5],
                offsetUserFunction=lambda mbs_, t, itemNumber, lOffset, n=name, z=model._spin0: z.get(n, 0.0),
                offsetUserFunction_t=lambda mbs_, t, itemNumber, lOffset: 0.0, show=False)
        else:
            mbs.CreateCoordinateConstraint(
                itemNumbers=[None, exu.NodeIndex(b.node)], coordinates=[None, 5],
                offsetUserFunction=lambda mbs_, t, itemNumber, lOffset, w=omega, n=name, z=model._spin0:
                z.get(n, 0.0) + w * t,
                offsetUserFunction_t=lambda mbs_, t, itemNumber, lOffset, w=omega: w,
                show=False)

    # ---- load slots for force providers
    names = [b.name for b in model._bodies] if load_bodies is None else list(load_bodies)
    if model._LOAD_WRITER == "carrier":
        # one force carrier for all provider loads: an ObjectGenericODE2 on the loaded bodies'
        # nodes (no mass, stiffness or damping) whose forceVector gets the generalised forces,
        # one SetObjectParameter per step (EXUDYN_NOTES 4.1 'pnv'); measured ~1 us against
        # ~1.5 us per SetLoadParameter x 2 per body
        from exudyn.itemInterface import ObjectGenericODE2
        sel = sorted({model.body_index(n) for n in names})
        if sel:
            ncoord = sum(7 if model._bodies[i].node_type == "ep" else 6 for i in sel)
            model._carrier = int(mbs.AddObject(ObjectGenericODE2(
                nodeNumbers=[exu.NodeIndex(model._bodies[i].node) for i in sel],
                forceVector=[0.0] * ncoord)))
            model._carrier_bodies = tuple(sel)
        for i in sel:
            model._loads[i] = (-1, -1)
    else:
        for name in names:
            b = model._bodies[model.body_index(name)]
            mk = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b.obj, localPosition=[0.0, 0.0, 0.0]))
            lf = mbs.AddLoad(LoadForceVector(markerNumber=mk, loadVector=[0.0, 0.0, 0.0], bodyFixed=False))
            lm = mbs.AddLoad(LoadTorqueVector(markerNumber=mk, loadVector=[0.0, 0.0, 0.0], bodyFixed=False))
            model._loads[b.index] = (int(lf), int(lm))

    # ---- sensors
    for mp in vehicle.measurement_points:
        b = model._bodies[model.body_index(mp.body)]
        s = mbs.AddSensor(SensorBody(bodyNumber=b.obj, localPosition=local(b.index, mp.point),
                                     outputVariableType=exu.OutputVariableType.Acceleration,
                                     storeInternal=True, writeToFile=False))
        model._sensor_ids[f"acc_{mp.name}"] = int(s)
    for b in model._bodies:
        if b.kind is BodyKind.WHEELSET:
            s = mbs.AddSensor(SensorNode(nodeNumber=b.node,
                                         outputVariableType=exu.OutputVariableType.AngularVelocityLocal,
                                         storeInternal=True, writeToFile=False))
            model._sensor_ids[f"spin_{b.name}"] = int(s)

    try:
        mbs.Assemble()
    except Exception as exc:  # exudyn raises plain RuntimeError/ValueError
        raise ModelBuildError(f"Exudyn could not assemble the model: {exc}") from exc
    sd = mbs.systemData
    for b in model._bodies:
        b.ltg = np.array(sd.GetNodeLTGODE2(b.node), int)
    model._prepare_state_maps()

    # ---- the vehicle's own user forces
    if vehicle.clearance_joints and options.clearance_joints:
        if (options.clearance_coupling is ClearanceCoupling.USER_FUNCTION
                and options.coupling is ForceCoupling.PRE_STEP):
            # implicit: Exudyn evaluates the joints in every residual; the registered
            # ClearanceJointProvider only advances the impact velocities once per step
            from vtihomolog.engine.connector_uf import (UserFunctionLayout,
                                                        add_clearance_user_functions)
            add_clearance_user_functions(model, vehicle, UserFunctionLayout.VECTORISED)
        else:
            from vtihomolog.engine.providers import ClearanceJointProvider
            model.add_force_provider(ClearanceJointProvider(vehicle))
    if any(isinstance(e, (PiecewiseLinearElement, SaturatingDamper)) for e in vehicle.elements):
        from vtihomolog.engine.providers import NonlinearElementProvider
        model.add_force_provider(NonlinearElementProvider(vehicle))
    return model
