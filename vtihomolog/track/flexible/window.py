"""Moving window: a finite track section that travels with the vehicle by whole periodic cells.

The FE model covers ``n_cells`` periodic cells (one support spacing, or one slab). Its matrices
are built once. When the vehicle reference has moved one cell past its anchor, the window
origin jumps forward by one cell and the state is *re-indexed*: every DOF takes the state of
the DOF of the same kind that sat one cell further ahead, so the matrices never change (the
cyclic calculation method of seed 000, §3, Eqs. (30)–(33) in [1]). The rearmost cell leaves the
model; the new front cell enters at static equilibrium with its neighbour (displacements from
``K_nn u_n = -K_no u_o``, zero velocity and acceleration). With the window long enough the front
is undisturbed, so this is the unloaded equilibrium to within the decay of the deflection bowl.

Absorbing ends: waves travelling out of the section would reflect from its free ends. A
mass-proportional damping ``c = alpha(x) M`` ramps up quadratically over ``absorbing_length``
at each end (0 inside, ``absorbing_alpha`` at the very end). A gradual ramp reflects little
(impedance changes slowly over a wavelength) and damps what enters it; mass-proportional damping
leaves the static deflection unchanged. The window convergence study (docs/track_structures.md)
fixes the default lengths.

References
----------
[1] Xu L., Xin L., Yu Z., Zhu Z. (2020) Construction of a dynamic model for the interaction between
    the versatile tracks and a vehicle. Engineering Structures 206, 110067.
[2] Semblat J.F., Lenti L., Gandomzadeh A. (2011) A simple multi-directional absorbing layer method
    to simulate elastic wave propagation in unbounded domains. Int. J. Numer. Meth. Engng 85,
    1543–1563 (Rayleigh-damped absorbing layers).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla

from vtihomolog.definitions.track_structure import TrackStructure
from vtihomolog.errors import ModelBuildError
from vtihomolog.track.flexible.stepper import (Backend, NewmarkStepper, PointMapper, RailLoads, RailState,
                                               generalised_loads, point_rows, rail_state_of)
from vtihomolog.track.flexible.structure import build_track_model

#: Default window: cells behind/ahead of the vehicle are set by these lengths [m]
#: (from the convergence study in docs/track_structures.md).
DEFAULT_REAR_LENGTH = 12.0
DEFAULT_FRONT_LENGTH = 12.0
DEFAULT_ABSORBING_LENGTH = 4.0
DEFAULT_ABSORBING_ALPHA = 2000.0
#: How far the vehicle reference may fall behind the window's anchor before
#: :meth:`MovingWindowTrack.follow` takes it for backward motion [cells] (the rear margin is
#: DEFAULT_REAR_LENGTH, ~20 cells).
BACKLOG_TOLERANCE = 0.1


def shift_map(model) -> tuple[np.ndarray, np.ndarray]:
    """Index map of a shift by one cell.

    Returns
    -------
    src : ndarray of int
        For each DOF of the shifted window, the index of the DOF of the old window at the same
        physical place (old abscissa = new abscissa + cell length), or -1 if it is new.
    new : ndarray of int
        Indices of the new DOFs (the entering cell).
    """
    Lc = model.cell_length
    scale = 1e6
    keys = {}
    for i, (t, c, x) in enumerate(zip(model.dof_tag, model.dof_comp, model.dof_x)):
        k = (t, int(c), int(round(x * scale)))
        if k in keys:
            raise ModelBuildError(f"two DOFs with the same identity {k}: cannot build the shift map")
        keys[k] = i
    src = np.full(model.n_dofs, -1, dtype=np.int64)
    for i, (t, c, x) in enumerate(zip(model.dof_tag, model.dof_comp, model.dof_x)):
        src[i] = keys.get((t, int(c), int(round((x + Lc) * scale))), -1)
    return src, np.flatnonzero(src < 0)


class MovingWindowTrack:
    """Flexible track section travelling with the vehicle.

    Parameters
    ----------
    structure : TrackStructure
    dt : float
        Time step [s].
    start_position : float
        Track coordinate of the vehicle reference (its leading wheelset) at the start [m].
    rear_length, front_length : float
        Track modelled behind the rearmost wheelset and ahead of the leading one, each including
        its absorbing zone [m]; the total is rounded up to whole cells.
    vehicle_length : float
        Distance from the leading to the rearmost wheelset [m].
    lateral : bool
        Model lateral bending and torsion as well.
    absorbing_length : float
        Absorbing zone length at each end [m].
    absorbing_alpha : float
        Mass-proportional damping at the ends [1/s].
    backend : Backend
        Implementation of the step, loads and sampling (``NUMBA`` default, ``NUMPY`` reference;
        see :class:`~vtihomolog.track.flexible.stepper.NewmarkStepper`).
    newmark_beta, newmark_gamma : float
        Newmark parameters of the track step [-] (default 1/4, 1/2: average acceleration;
        see :func:`~vtihomolog.track.flexible.stepper.newmark_spectral_radius`).

    Notes
    -----
    Coupling with a vehicle (explicit, once per step, e.g. in a pre-step callback): give the
    wheel–rail forces of the previous step to :meth:`step` with the contact points' track
    coordinates, then read :meth:`sample` at the contact points for the contact geometry.
    Coordinates passed to :meth:`step` and :meth:`sample` are absolute track coordinates.
    """

    def __init__(self, structure: TrackStructure, dt: float, start_position: float = 0.0, *,
                 rear_length: float = DEFAULT_REAR_LENGTH, front_length: float = DEFAULT_FRONT_LENGTH,
                 vehicle_length: float = 0.0, lateral: bool = True, absorbing_length: float = DEFAULT_ABSORBING_LENGTH,
                 absorbing_alpha: float = DEFAULT_ABSORBING_ALPHA, backend: Backend = Backend.NUMBA,
                 newmark_beta: float = 0.25, newmark_gamma: float = 0.5):
        Lc = structure.cell_length
        if rear_length <= absorbing_length or front_length <= absorbing_length or vehicle_length < 0:
            raise ModelBuildError("rear and front lengths must exceed the absorbing length, and the "
                                  "vehicle length must be >= 0")
        n_rear = int(np.ceil((rear_length + vehicle_length) / Lc - 1e-9))
        n_front = int(np.ceil(front_length / Lc - 1e-9))
        self.structure = structure
        self.cell_length = Lc
        self.model = build_track_model(structure, n_rear + n_front, lateral=lateral,
                                       absorbing_length=absorbing_length, absorbing_alpha=absorbing_alpha)
        m = self.model
        self.stepper = NewmarkStepper(m.M, m.damping_time_domain(), m.K, dt, beta=newmark_beta,
                                      gamma=newmark_gamma, backend=backend)
        self.mapper = PointMapper(m, backend=backend)
        self.backend = backend
        self.anchor = n_rear * Lc              # window abscissa of the vehicle reference
        self.origin = float(start_position) - self.anchor  # track coordinate of window x = 0
        self.src, self.new = shift_map(m)
        old = np.flatnonzero(self.src >= 0)
        K = m.K.tocsr()
        self._old = old
        self._K_no = K[self.new][:, old].tocsc()
        self._lu_nn = spla.splu(K[self.new][:, self.new].tocsc())
        self.n_shifts = 0
        self._lu_m = spla.splu(m.M.tocsc())
        self._C = self.stepper.C
        self._last_loads: RailLoads | None = None

    @property
    def n_dofs(self) -> int:
        return self.model.n_dofs

    @property
    def length(self) -> float:
        return self.model.length

    def local(self, s):
        """Window abscissa [m] of absolute track coordinates s [m]."""
        return np.asarray(s, dtype=float) - self.origin

    def shift(self) -> None:
        """Move the window forward by one cell (state re-indexed, new cell at static equilibrium)."""
        st = self.stepper
        n = st.n
        u, v, a = st.u.copy(), st.v.copy(), st.a.copy()
        src = self.src
        keep = src >= 0
        un, vn, an = np.zeros(n), np.zeros(n), np.zeros(n)
        un[keep], vn[keep], an[keep] = u[src[keep]], v[src[keep]], a[src[keep]]
        un[self.new] = -self._lu_nn.solve(self._K_no @ un[self._old])
        self.origin += self.cell_length
        # Re-indexing changes the equations of the DOFs next to both ends (rear: a neighbour
        # removed; front: a new one). Newmark's average-acceleration rule carries an acceleration
        # inconsistent with the equations of motion as an undamped Nyquist-frequency error, and
        # repeated shifts pump it up; so the acceleration is made consistent after each shift.
        f = self._last_load_vector()
        an = self._lu_m.solve(f - self._C @ vn - self.model.K @ un)
        st.set_state(un, vn, an)
        self.n_shifts += 1

    def follow(self, s_reference: float) -> int:
        """Shift by whole cells so the vehicle reference s [m] stays within one cell of the anchor.

        Returns
        -------
        int
            Number of shifts made.
        """
        k = 0
        while s_reference - self.origin >= self.anchor + self.cell_length:
            self.shift()
            k += 1
        # The reference may fall a little behind the anchor without having moved backwards:
        # a step the engine retries with halved steps is stepped on the track once, with the
        # window following the full step's predicted position; the next step's prediction
        # starts from the shorter progress actually made (seen: 1 um behind after a shift,
        # detailed LRV at 2e-4 s). Up to BACKLOG_TOLERANCE cells behind is accepted (the
        # window's margins are many cells); beyond it the vehicle really moved backwards.
        if s_reference - self.origin < self.anchor - BACKLOG_TOLERANCE * self.cell_length:
            raise ModelBuildError(
                f"the vehicle reference moved backwards out of the window (s = "
                f"{s_reference:.6f} m, {self.anchor - (s_reference - self.origin):.6f} m behind "
                f"the window's anchor)")
        return k

    def load_vector(self, loads: RailLoads) -> np.ndarray:
        loc = RailLoads(loads.rail, self.local(loads.x), loads.lateral_offset, loads.fy, loads.fz)
        return self.mapper.load_vector(loc)

    def place(self, s_reference: float) -> None:
        """Put the vehicle reference at track coordinate ``s_reference`` [m] on the anchor.

        For the start of a run only (before the first shift): the contact's track coordinates
        of the wheelsets (projections of their positions on the alignment) differ from the
        nominal ones the window was built with wherever the track is curved, and the first
        :meth:`step` must not find the reference behind the anchor.
        """
        if self.n_shifts:
            raise ModelBuildError("the window can only be placed before it has moved")
        self.origin = float(s_reference) - self.anchor

    def initialise(self, loads: RailLoads) -> None:
        """Start from the static deflection under ``loads`` (absolute coordinates), at rest."""
        f = self.load_vector(loads)
        u = spla.spsolve(self.model.K.tocsc(), f)
        self.stepper.set_state(u)
        self._last_loads = loads

    def step(self, loads: RailLoads, s_reference: float | None = None) -> None:
        """Advance one time step with rail forces at absolute track coordinates.

        Parameters
        ----------
        loads : RailLoads
            Forces on the rails at the end of the step; ``loads.x`` absolute [m].
        s_reference : float, optional
            Vehicle reference position at the end of the step [m]; the window follows it.
        """
        self.step_sample(loads, s_reference)

    def step_sample(self, loads: RailLoads, s_reference: float | None = None,
                    out: np.ndarray | None = None) -> np.ndarray:
        """:meth:`step`, returning the rail motion at the load points after the step.

        Parameters
        ----------
        loads : RailLoads
            As :meth:`step` (absolute coordinates).
        s_reference : float, optional
            As :meth:`step` [m].
        out : ndarray (8, n_loads) or None
            Array to write to.

        Returns
        -------
        ndarray (8, n_loads)
            Rows as :meth:`sample_array`.
        """
        if s_reference is not None:
            self.follow(s_reference)
        res = self.stepper.step_point_loads(self.mapper, loads.rail, self.local(loads.x),
                                            loads.lateral_offset, loads.fy, loads.fz, out)
        self._last_loads = loads
        return res

    def begin_step(self, s_reference: float | None = None) -> None:
        """Start a step whose loads are linearised in the rail motion (implicit rail side).

        Follows ``s_reference`` [m] (as :meth:`step`), then
        :meth:`NewmarkStepper.begin_step`; continue with :meth:`local_response` and
        :meth:`finish_step`.
        """
        if s_reference is not None:
            self.follow(s_reference)
        self.stepper.begin_step()

    def local_response(self, loads: RailLoads, kc, r_lin):
        """Rail motion under the loads at the end of the step begun by :meth:`begin_step`.

        Parameters
        ----------
        loads : RailLoads
            Contact loads at ``r = r_lin`` (absolute coordinates) [N], [m].
        kc : array_like (n_loads, 3, 3)
            Contact stiffness on the rail in (v, w, phi) [N/m, N/rad, N m/rad]
            (:meth:`vtihomolog.contact.wheel_rail.WheelRailContact.rail_contact_stiffness`).
        r_lin : array_like (3, n_loads)
            Rail motion (v, w, phi) under the loads the loads belong to [m, m, rad].

        Returns
        -------
        r, load : ndarray (3, n_loads)
            Rail motion (v, w, phi) at the end of the step [m, m, rad] and the load on the
            rail then, ``gen - kc (r - r_lin)`` [N, N, N m]
            (:meth:`NewmarkStepper.local_response`).
        """
        gen = generalised_loads(loads.fy, loads.fz, loads.lateral_offset, float(self.mapper.kgeo[2]))
        return self.stepper.local_response(self.mapper, loads.rail, self.local(loads.x), gen, kc, r_lin)

    def finish_step(self, rail, x, load, out: np.ndarray | None = None) -> np.ndarray:
        """Complete the step with generalised loads (the ``load`` of :meth:`local_response`).

        Parameters
        ----------
        rail : array_like of int
            Rail index per load.
        x : array_like
            Absolute track coordinate per load [m].
        load : array_like (3, n_loads)
            Lateral force [N], vertical force [N], torque about the rail axis [N m].
        out : ndarray (8, n_loads) or None

        Returns
        -------
        ndarray (8, n_loads)
            Rail motion at the load points after the step (rows of :meth:`sample_array`).
        """
        res = self.stepper.finish_step(self.mapper, rail, self.local(x), load, out)
        # for the next shift's consistent acceleration (converted there: shifts are rare)
        self._last_loads = (np.array(rail, np.int64), np.array(x, float), np.array(load, float))
        return res

    def _last_load_vector(self) -> np.ndarray:
        """Nodal load vector of the loads of the last step (RailLoads, or generalised point
        loads ``(rail, x, load)`` of :meth:`finish_step`) [N, N m]."""
        last = self._last_loads
        if last is None:
            return np.zeros(self.stepper.n)
        if isinstance(last, RailLoads):
            return self.load_vector(last)
        rail, x, load = last
        return np.asarray(point_rows(self.mapper, rail, self.local(x)).T @ load.T.ravel()).ravel()

    def sample_array(self, rail, s, out: np.ndarray | None = None) -> np.ndarray:
        """Rail motion at absolute track coordinates s [m] as an (8, n) array.

        Rows w [m], v [m], phi [rad], slope_w [-], slope_v [-], w_dot [m/s], v_dot [m/s],
        phi_dot [rad/s] (:meth:`PointMapper.sample_array`).
        """
        st = self.stepper
        return self.mapper.sample_array(st.u, st.v, rail, self.local(s), out)

    def sample(self, rail, s) -> RailState:
        """Rail displacement, rotation and velocity at absolute track coordinates s [m]."""
        return rail_state_of(self.sample_array(rail, s))

    def pad_forces(self) -> tuple[np.ndarray, np.ndarray, dict]:
        """Rail-pad forces of the current state.

        Returns
        -------
        x : ndarray
            Absolute track coordinate of each pad [m].
        rail : ndarray of int
            Rail index of each pad.
        forces : dict
            ``"z"`` vertical compression [N], ``"y"`` lateral force on the support [N]
            (see :meth:`TrackModel.pad_forces`).
        """
        st = self.stepper
        return self.model.pad_x + self.origin, self.model.pad_rail, self.model.pad_forces(st.u, st.v)
