"""Clearance joints as Exudyn item user functions (implicit coupling), for the comparison of
issue 2 item 4 against the once-per-step force callback.

The default engine evaluates the clearance joints once per step in the pre-step callback
(:class:`vtihomolog.engine.providers.ClearanceJointProvider`, staggered: forces from the
state at the start of the step). Here the same slice law (the compiled kernel of
:mod:`vtihomolog.joints._kernel`, identical to
:func:`vtihomolog.joints.clearance.clearance_joint_loads`) is evaluated by Exudyn itself inside
every residual and, by numerical differentiation, in the Jacobian: the contact forces are
implicit in the time step.

Mechanism: an ``ObjectGenericODE2`` with no mass, stiffness or damping on the nodes of the
joint bodies, whose ``forceUserFunction(mbs, t, i, q, q_t)`` returns the generalised clearance
forces. Two layouts:

* :attr:`UserFunctionLayout.PER_JOINT`: one object per joint on the two bodies' nodes, i.e.
  one item user function per joint as a connector user function would be (Exudyn calls it
  per residual and ``2 n + 1`` times per Jacobian update, n = 13 or 14 coordinates);
* :attr:`UserFunctionLayout.VECTORISED`: one object for all joints (one call per residual).

Choice, why not ``ObjectConnectorRigidBodySpringDamper.springForceTorqueUserFunction``: it
hands the user function the relative displacement and Tait-Bryan rotation of two joint frames
and applies the returned 6-vector at the markers; the slice law needs the full pose of both
members (each slice has its own contact point and lever arm). Re-deriving the slice geometry
from the relative frame is possible but gives the same Python-call cost per joint; the
GenericODE2 user function applies the exact generalised forces ``G^T M`` of
:func:`vtihomolog.engine.providers.generalized_loads`.

Jacobian: by default (:data:`DEFAULT_JACOBIAN` = :attr:`JacobianMode.COMPILED`) every item
has a ``jacobianUserFunction`` that returns ``-(fODE2 df/dq + fODE2_t df/dq_t)`` (Exudyn wants
the derivative of the left-hand side; the force UF is on the right) as sparse triplets of its
nonzeros, computed in one compiled call (:func:`clearance_force_jacobian`: central differences per slice
in contact over the coordinates of its two bodies only). Without it Exudyn differentiates the
force UF numerically over all n coordinates, ``2 n + 1`` Python calls per Jacobian update
(155 for the detailed LRV's vectorised item, n = 77). Same Newton iterations and trajectory
to round-off (tests/unit/test_clearance_jacobian.py); docs/performance.md for the timings.

Impact velocity (Eq. (3) of seed 003): frozen during a step at the value of the start of the
step (onset is detected at every iterate as in the kernel) and advanced once per step by a
:class:`~vtihomolog.engine.providers.ClearanceJointProvider` registered with
``apply_loads=False``: it runs in the engine's pre-step callback on the converged state of
the previous step and owns the state that the user functions read.

This is the default of the engine (``EngineOptions.clearance_coupling =
ClearanceCoupling.USER_FUNCTION``, vectorised layout): at equal accuracy it was ~5x faster
than the staggered callback (docs/performance.md).

Force evaluation in a dynamic run (:class:`ForceEvaluation`; the default
:data:`DEFAULT_EVALUATION` is PRE_NEWTON): with :attr:`ForceEvaluation.PRE_NEWTON`, instead
of Exudyn calling the
force user function with ``q`` and ``q_t`` converted to Python lists, the engine's
pre-Newton-residual callback (called by Exudyn right before every residual, with the state of
that residual) computes the same forces from the live system vectors in one compiled call
(:func:`clearance_item_forces`) and writes them into the item's ``forceVector``; the item's
``forceUserFunction`` is switched off for the run and restored afterwards (the statics and the
linearisation still call it). Same forces bit for bit, same trajectories
(tests/unit/test_clearance_pre_newton.py).
"""
from __future__ import annotations

import enum

import numpy as np
import exudyn as exu
from numba import njit
from exudyn.itemInterface import ObjectGenericODE2

from vtihomolog.definitions.vehicle import Vehicle
from vtihomolog.engine.providers import (NODE_EP, NODE_RXYZ, body_state_row, gather_body_state,
                                         generalized_loads)
from vtihomolog.errors import ModelBuildError
from vtihomolog.joints.clearance import clearance_joint_arrays
from vtihomolog.joints._kernel import (GEO_SIZE, ClearanceKernel, clearance_kernel, packed_arrays,
                                       slice_contact_geometry, slice_contact_load)


class UserFunctionLayout(enum.Enum):
    """How the clearance joints are split into Exudyn item user functions."""

    PER_JOINT = "per_joint"      # one item (user function) per joint
    VECTORISED = "vectorised"    # one item for all joints


class ForceEvaluation(enum.Enum):
    """How Exudyn gets the clearance forces of a user-function item during a dynamic run."""

    PRE_NEWTON = "pre_newton"          # the engine's pre-Newton-residual callback writes them
    # into the item's forceVector from the live coordinates (one compiled call per residual;
    # needs JacobianMode.COMPILED); default (DEFAULT_EVALUATION)
    USER_FUNCTION = "user_function"    # Exudyn calls the item's forceUserFunction with q, q_t
    # as Python lists (also the only way with JacobianMode.NUMERICAL, whose differences call
    # it)


class JacobianMode(enum.Enum):
    """How Exudyn gets the Jacobian of the clearance forces of a user-function item."""

    COMPILED = "compiled"      # jacobianUserFunction: per-slice central differences in numba
    NUMERICAL = "numerical"    # no jacobianUserFunction: Exudyn differentiates the force UF


#: Jacobian of :func:`add_clearance_user_functions` when its ``jacobian`` argument is None
#: (the engine's call); set to :attr:`JacobianMode.NUMERICAL` to compare with Exudyn's own.
DEFAULT_JACOBIAN = JacobianMode.COMPILED
#: force evaluation of :func:`add_clearance_user_functions` when its ``evaluation`` argument is
#: None and the Jacobian is the compiled one (with the numerical one it is always
#: USER_FUNCTION). PRE_NEWTON since session 10: bitwise the same trajectories as USER_FUNCTION
#: (tests/unit/test_clearance_pre_newton.py) and about 6 us less per step in the clearance
#: forces alone, without Exudyn's conversion of q, q_t into Python lists (docs/performance.md,
#: "Session 10"); before, USER_FUNCTION was the default because PRE_NEWTON's 2-5 % gain under
#: load ("Vehicle step") was below the bar for changing it
DEFAULT_EVALUATION = ForceEvaluation.PRE_NEWTON
#: finite-difference steps of the compiled Jacobian: coordinates [m], [-], [rad] and their
#: rates [m/s], [1/s], [rad/s]; see :func:`clearance_force_jacobian`
STEP_COORDINATE = 1.0e-8
STEP_VELOCITY = 1.0e-7


class FiniteDifference(enum.Enum):
    """Difference scheme of the compiled clearance Jacobian (:func:`clearance_force_jacobian`)."""

    CENTRAL = "central"        # two load evaluations per coordinate, error O(h^2)
    FORWARD = "forward"        # one load evaluation per coordinate, error O(h)


#: scheme of the compiled clearance Jacobian when :func:`add_clearance_user_functions` is not
#: given one. The Jacobian only steers the modified Newton iteration: the residual, and so the
#: solution to the Newton tolerance, does not depend on it. FORWARD: half the slice-load
#: evaluations per update; 0-16 % less CPU for the detailed LRV in curves, where the guides'
#: friction made the Newton matrix be updated in ~half of the steps (docs/performance.md
#: "Session 7")
DEFAULT_DIFFERENCES = FiniteDifference.FORWARD


@njit(cache=True, nogil=True)
def _body_generalized(code, X, b, load, force_sign, moff, g):  # pragma: no cover - compiled
    """Generalised force on body ``b``'s coordinates ``X[b]`` of the force ``force_sign``
    ``load[0:3]`` [N] and the torque ``load[moff:moff + 3]`` [N m] (the per-body formulas of
    :func:`vtihomolog.engine.providers.generalized_loads`)."""
    g[0] = force_sign * load[0]
    g[1] = force_sign * load[1]
    g[2] = force_sign * load[2]
    m0, m1, m2 = load[moff], load[moff + 1], load[moff + 2]
    if code == NODE_EP:
        e0, e1, e2, e3 = X[b, 3], X[b, 4], X[b, 5], X[b, 6]
        g[3] = 2.0 * (-e1 * m0 - e2 * m1 - e3 * m2)
        g[4] = 2.0 * (e0 * m0 + e3 * m1 - e2 * m2)
        g[5] = 2.0 * (-e3 * m0 + e0 * m1 + e1 * m2)
        g[6] = 2.0 * (e2 * m0 - e1 * m1 + e0 * m2)
    else:
        c0, s0 = np.cos(X[b, 3]), np.sin(X[b, 3])
        c1, s1 = np.cos(X[b, 4]), np.sin(X[b, 4])
        g[3] = m0
        g[4] = c0 * m1 + s0 * m2
        g[5] = s1 * m0 - s0 * c1 * m1 + c0 * c1 * m2
        g[6] = 0.0


@njit(cache=True, nogil=True)
def clearance_force_jacobian(q, qt, qref, bmap, R0T, fgeo, igeo, iv, scale_q, scale_v,
                             h_q, h_v, out, forward=False):  # pragma: no cover - compiled
    """Jacobian of the generalised clearance forces, ``scale_q df/dq + scale_v df/dq_t`` (numba).

    Parameters
    ----------
    q, qt : ndarray (n,)
        The item's ODE2 coordinates relative to the reference [m], [-], [rad] and their rates
        [m/s], [1/s], [rad/s] (the arguments of the force user function).
    qref : ndarray (n,)
        Reference coordinates [m], [-], [rad].
    bmap : ndarray (B, 8) of int64
        Body map of :func:`vtihomolog.engine.providers.gather_body_state` (item-local indices).
    R0T : ndarray (B, 3, 3)
        Node axes -> vehicle-aligned body axes [-].
    fgeo, igeo : ndarray
        Slice data of :func:`vtihomolog.joints._kernel.packed_arrays`.
    iv : ndarray (S,)
        Stored (frozen) impact velocities [m/s].
    scale_q, scale_v : float
        Factors of the coordinate and velocity derivatives [-] (Exudyn passes
        ``-fODE2``, ``-fODE2_t`` through :meth:`_Group.jacobian`).
    h_q, h_v : float
        Difference steps of the coordinates [m], [-], [rad] and of the rates
        [m/s], [1/s], [rad/s].
    out : ndarray (n, n)
        Output, overwritten: ``out[r, c] = scale_q df_r/dq_c + scale_v df_r/dqt_c`` with
        ``f`` the generalised forces [N], [N m] of the force user function.
    forward : bool
        Forward differences (one load evaluation per coordinate, against the unperturbed
        load of the slice; truncation error O(h)) instead of central ones (two, O(h^2)).

    Returns
    -------
    int
        Number of slices in contact (the only ones differentiated).

    Notes
    -----
    A slice's load depends on the coordinates of its two bodies only, and is zero (with zero
    derivative) out of contact: only the slices in contact at ``(q, qt)`` are differentiated,
    each over the <= 14 coordinates and 14 rates of its bodies, by central differences of
    :func:`vtihomolog.joints._kernel.clearance_slice_load` (its geometry half is not repeated
    for the rate perturbations), followed by the generalised-force map ``G^T M`` (which itself
    depends on the rotation coordinates). Truncation error O(h^2) (O(h) with ``forward``).
    A slice out of contact at
    ``(q, qt)`` that a +h step would bring into contact is not differentiated (one-sided zero
    derivative at the kink); a slice in contact whose -h step opens it gets the one-sided
    average. The impact velocities stay frozen: the semantics of the force user function
    inside a step (Eq. (3) of [1]).

    References
    ----------
    [1] Magalhaes H., Ambrosio J., Pombo J. (2016) Railway vehicle modelling for the
        vehicle-track interaction compatibility analysis. Proc IMechE Part K 230(3).
    [2] Exudyn 1.13 ObjectGenericODE2: ``jacobianUserFunction`` returns the derivative of the
        left-hand side w.r.t. the coordinates times fODE2 and w.r.t. the velocities times
        fODE2_t; right-hand-side terms are subtracted.
    """
    B = bmap.shape[0]
    S = fgeo.shape[0]
    X = np.zeros((B, 7))
    XD = np.zeros((B, 7))
    nc = np.zeros(B, np.int64)
    pos = np.zeros((B, 3))
    rot = np.zeros((B, 3, 3))
    vel = np.zeros((B, 3))
    om = np.zeros((B, 3))
    for b in range(B):
        m = 0
        for c in range(7):
            i = bmap[b, 1 + c]
            if i >= 0:
                X[b, c] = qref[i] + q[i]
                XD[b, c] = qt[i]
                m += 1
        nc[b] = m
        body_state_row(bmap[b, 0], X, XD, b, R0T, pos, rot, vel, om)
    out[:, :] = 0.0
    load = np.zeros(9)
    geo0 = np.zeros((1, GEO_SIZE))
    geo = np.zeros((1, GEO_SIZE))
    gi = np.zeros(7)
    gj = np.zeros(7)
    gi0 = np.zeros(7)
    gj0 = np.zeros(7)
    n_contact = 0
    for k in range(S):
        bi = igeo[k, 0]
        bj = igeo[k, 1]
        if not slice_contact_geometry(k, fgeo, igeo, pos, rot, geo0, 0):
            continue
        n_contact += 1
        if forward:
            # the unperturbed generalised loads, subtracted from every perturbed one
            slice_contact_load(k, fgeo, igeo, iv, pos, vel, om, geo0, 0, load)
            _body_generalized(bmap[bi, 0], X, bi, load, 1.0, 3, gi0)
            _body_generalized(bmap[bj, 0], X, bj, load, -1.0, 6, gj0)
        for side in range(2):
            b = bi if side == 0 else bj
            for lvl in range(2):
                h = h_q if lvl == 0 else h_v
                fac = (scale_q if lvl == 0 else scale_v) / (h if forward else 2.0 * h)
                if fac == 0.0:
                    continue
                for c in range(nc[b]):
                    col = bmap[b, 1 + c]
                    for sgn_i in range(1 if forward else 2):
                        sgn = 1.0 - 2.0 * sgn_i
                        # perturb body b in place (its rows are restored below)
                        if lvl == 0:
                            x0 = X[b, c]
                            X[b, c] = x0 + sgn * h
                        else:
                            x0 = XD[b, c]
                            XD[b, c] = x0 + sgn * h
                        body_state_row(bmap[b, 0], X, XD, b, R0T, pos, rot, vel, om)
                        if lvl == 0:
                            if slice_contact_geometry(k, fgeo, igeo, pos, rot, geo, 0):
                                slice_contact_load(k, fgeo, igeo, iv, pos, vel, om, geo, 0, load)
                            else:
                                load[:] = 0.0
                        else:        # rates only: the geometry is the unperturbed one
                            slice_contact_load(k, fgeo, igeo, iv, pos, vel, om, geo0, 0, load)
                        _body_generalized(bmap[bi, 0], X, bi, load, 1.0, 3, gi)
                        _body_generalized(bmap[bj, 0], X, bj, load, -1.0, 6, gj)
                        if lvl == 0:
                            X[b, c] = x0
                        else:
                            XD[b, c] = x0
                        w = sgn * fac
                        if forward:
                            for r in range(nc[bi]):
                                gi[r] -= gi0[r]
                            for r in range(nc[bj]):
                                gj[r] -= gj0[r]
                        for r in range(nc[bi]):
                            out[bmap[bi, 1 + r], col] += w * gi[r]
                        for r in range(nc[bj]):
                            out[bmap[bj, 1 + r], col] += w * gj[r]
            body_state_row(bmap[b, 0], X, XD, b, R0T, pos, rot, vel, om)
    return n_contact


@njit(cache=True, nogil=True)
def clearance_item_forces(q, v, qref, bmap, R0T, wmap, bodies, fgeo, igeo, iv, pos, rot, vel,
                          om, force, torque, new_iv, diag, out):  # pragma: no cover - compiled
    """Generalised clearance forces of one item from the system coordinates (numba).

    The work of the force user function (:meth:`_Group.force`) in one compiled call:
    :func:`~vtihomolog.engine.providers.gather_body_state`,
    :func:`~vtihomolog.joints._kernel.clearance_kernel` and
    :func:`~vtihomolog.engine.providers.generalized_loads`, the same operations on the same
    numbers (so the same result bit for bit).

    Parameters
    ----------
    q, v : ndarray (N,)
        System ODE2 coordinates relative to the reference [m], [-], [rad] and their rates.
    qref : ndarray (N,)
        System reference coordinates.
    bmap : ndarray (B, 8) of int64
        Body map of ``gather_body_state`` with **system** coordinate indices.
    R0T : ndarray (B, 3, 3)
        Node axes -> vehicle-aligned body axes [-].
    wmap : ndarray (B, 12) of int64
        Map of ``generalized_loads``: item-local indices into ``out``, system indices of the
        rotation coordinates into ``q``.
    bodies : ndarray (B,) of int64
        ``arange(B)``.
    fgeo, igeo : ndarray
        Slice data of :func:`vtihomolog.joints._kernel.packed_arrays`.
    iv : ndarray (S,)
        Stored (frozen) impact velocities [m/s].
    pos, rot, vel, om, force, torque, new_iv, diag : ndarray
        Work arrays, overwritten (as in ``clearance_kernel``).
    out : ndarray (n,)
        Output: generalised forces on the item's coordinates [N], [N m].

    Returns
    -------
    bool
        True if any slice is in contact.
    """
    gather_body_state(q, v, qref, bmap, R0T, pos, rot, vel, om)
    any_contact = clearance_kernel(fgeo, igeo, pos, rot, vel, om, iv, force, torque, new_iv, diag)
    out[:] = 0.0
    generalized_loads(force, torque, q, qref, wmap, bodies, out)
    return any_contact


@njit(cache=True, nogil=True)
def _nonzero_triplets(J, out):  # pragma: no cover - compiled
    """Nonzero entries of ``J`` as (row, column, value) rows of ``out``; returns their count."""
    m = 0
    for r in range(J.shape[0]):
        for c in range(J.shape[1]):
            if J[r, c] != 0.0:
                out[m, 0] = r
                out[m, 1] = c
                out[m, 2] = J[r, c]
                m += 1
    return m


class _Group:
    """One GenericODE2 force item: a set of joints on a set of bodies (local numbering)."""

    def __init__(self, model, vehicle: Vehicle, joints, counter, owner, slices, jac_counter=None,
                 differences: FiniteDifference = DEFAULT_DIFFERENCES):
        idx = {b.name: k for k, b in enumerate(vehicle.bodies)}
        try:
            used = sorted({idx[j.body_i] for j in joints} | {idx[j.body_j] for j in joints})
        except KeyError as exc:
            raise ModelBuildError(f"clearance joint on unknown body {exc}") from exc
        self.sel = np.array(used, np.int64)                  # engine body indices
        local = {vehicle.bodies[b].name: k for k, b in enumerate(used)}
        ref = np.array([vehicle.bodies[b].position for b in used], float)
        self.arrays = clearance_joint_arrays(joints, local, ref)
        self.kernel = ClearanceKernel(self.arrays)
        self._owner = owner              # ClearanceJointProvider holding the impact velocities
        self._slices = slices            # this group's rows of the owner's slice arrays
        if not np.array_equal(owner.arrays.station[slices], self.arrays.station):
            raise ModelBuildError("clearance user function: slice layout mismatch")
        nb = len(used)
        bodies = [model._bodies[b] for b in used]
        n = sum(b.ltg.size for b in bodies)
        self.bmap = np.full((nb, 8), -1, np.int64)
        self.wmap = np.full((nb, 12), -1, np.int64)
        gl = np.zeros(n, np.int64)
        off = 0
        for k, b in enumerate(bodies):
            m = b.ltg.size
            code = NODE_EP if b.node_type == "ep" else NODE_RXYZ
            self.bmap[k, 0] = self.wmap[k, 0] = code
            self.bmap[k, 1:1 + m] = np.arange(off, off + m)
            self.wmap[k, 1:1 + m] = np.arange(off, off + m)
            self.wmap[k, 8:8 + m - 3] = np.arange(off + 3, off + m)
            gl[off:off + m] = b.ltg
            off += m
        self.global_ltg = gl
        # the same maps with system coordinate indices (clearance_item_forces)
        self.gbmap = self.bmap.copy()
        self.gwmap = self.wmap.copy()
        for k in range(nb):
            for c in range(1, 8):
                if self.bmap[k, c] >= 0:
                    self.gbmap[k, c] = gl[self.bmap[k, c]]
            for c in range(8, 12):
                if self.wmap[k, c] >= 0:
                    self.gwmap[k, c] = gl[self.wmap[k, c]]
        self.system_qref = np.ascontiguousarray(model._qref, dtype=float)
        self._out = np.zeros(n)
        self.item = -1                   # Exudyn object number, set when added
        self.qref = np.ascontiguousarray(model._qref[gl])
        self.R0T = np.ascontiguousarray(np.array([b.R0.T for b in bodies], float).reshape(nb, 3, 3))
        self.all_local = np.arange(nb, dtype=np.int64)
        self.pos, self.rot = np.zeros((nb, 3)), np.zeros((nb, 3, 3))
        self.vel, self.om = np.zeros((nb, 3)), np.zeros((nb, 3))
        self.n = n
        self._counter = counter
        self._jac_counter = jac_counter if jac_counter is not None else [0]
        self.fgeo, self.igeo = packed_arrays(self.arrays)
        self._jac = np.zeros((n, n))
        self._trip = np.zeros((n * n, 3))
        self.differences = FiniteDifference(differences)
        self.nodes = [exu.NodeIndex(b.node) for b in bodies]

    @property
    def iv(self) -> np.ndarray:
        """Stored impact velocities of this group's slices [m/s] (view of the owner's state)."""
        return self._owner.impact_velocity[self._slices]

    def force(self, mbs, t, item, q, q_t):
        self._counter[0] += 1
        q = np.asarray(q, dtype=float)
        qt = np.asarray(q_t, dtype=float)
        gather_body_state(q, qt, self.qref, self.bmap, self.R0T, self.pos, self.rot, self.vel,
                          self.om)
        F, M, _ = self.kernel(self.pos, self.rot, self.vel, self.om,
                              self._owner.impact_velocity[self._slices])
        out = np.zeros(self.n)
        generalized_loads(F, M, q, self.qref, self.wmap, self.all_local, out)
        return out

    def system_force(self, q, v):
        """:meth:`force` from the system coordinate vectors ``q``, ``v`` (N,) (e.g. the live
        views ``GetODE2Coordinates(copy=False)``); returns an internal buffer (n,) [N], [N m]
        that the next call overwrites."""
        self._counter[0] += 1
        k = self.kernel
        k.any_contact = clearance_item_forces(
            q, v, self.system_qref, self.gbmap, self.R0T, self.gwmap, self.all_local, self.fgeo,
            self.igeo, self._owner.impact_velocity[self._slices], self.pos, self.rot, self.vel,
            self.om, k.force, k.torque, k._iv[0], k.diag, self._out)
        return self._out

    def force_jacobian(self, q, q_t, scale_q=1.0, scale_v=0.0):
        """``scale_q df/dq + scale_v df/dq_t`` of :meth:`force` (n, n) [N/m], [N s/m] etc.

        A view of an internal buffer that the next call overwrites
        (:func:`clearance_force_jacobian`).
        """
        clearance_force_jacobian(np.asarray(q, dtype=float), np.asarray(q_t, dtype=float),
                                 self.qref, self.bmap, self.R0T, self.fgeo, self.igeo,
                                 self._owner.impact_velocity[self._slices], float(scale_q),
                                 float(scale_v), STEP_COORDINATE, STEP_VELOCITY, self._jac,
                                 self.differences is FiniteDifference.FORWARD)
        return self._jac

    def jacobian(self, mbs, t, item, q, q_t, fODE2, fODE2_t):
        """Exudyn ``jacobianUserFunction``: derivative of the left-hand side, i.e.
        ``-(fODE2 df/dq + fODE2_t df/dq_t)`` (the force UF is on the right-hand side)."""
        self._jac_counter[0] += 1
        J = self.force_jacobian(q, q_t, -fODE2, -fODE2_t)
        # sparse triplets of the nonzeros only (~1300 of 77 x 77 with 16 slices in contact),
        # so that no explicit zeros can enter the sparse system matrix and its factorisation
        m = _nonzero_triplets(J, self._trip)
        mc = exu.MatrixContainer()
        mc.SetWithSparseMatrix(self._trip[:m], self.n, self.n, False, 1.0)
        return mc


class ClearanceUserFunctions:
    """Handle of the clearance joints added as item user functions to an engine model.

    Attributes
    ----------
    layout : UserFunctionLayout
    items : list of int
        Exudyn object numbers of the force items.
    state_provider : ClearanceJointProvider
        The registered provider (``apply_loads=False``) that advances the impact velocities.
    calls : int
        Force evaluations so far: user-function calls (residuals and, with
        :attr:`JacobianMode.NUMERICAL`, Exudyn's Jacobian differencing) or, with
        :attr:`ForceEvaluation.PRE_NEWTON`, pre-Newton evaluations (one per residual).
    jacobian_calls : int
        Jacobian user-function calls so far (:attr:`JacobianMode.COMPILED`; else 0).
    jacobian : JacobianMode
    evaluation : ForceEvaluation
    """

    def __init__(self, layout, groups, items, counter, state_provider, jac_counter=None,
                 jacobian=JacobianMode.NUMERICAL, evaluation=ForceEvaluation.USER_FUNCTION,
                 mbs=None):
        self.layout = layout
        self.jacobian = jacobian
        self.evaluation = evaluation
        self._mbs = mbs
        self._jac_counter = jac_counter if jac_counter is not None else [0]
        self.groups = groups
        self.items = items
        self.state_provider = state_provider
        self._counter = counter

    @property
    def calls(self) -> int:
        return int(self._counter[0])

    @property
    def jacobian_calls(self) -> int:
        return int(self._jac_counter[0])

    def residual_forces(self):
        """The forces as the engine's pre-Newton-residual step, or None.

        Returns
        -------
        _ResidualForces or None
            With :attr:`ForceEvaluation.PRE_NEWTON`: an object whose ``begin(configuration)``
            switches the items from their force user function to their ``forceVector`` (set
            from the coordinates of that configuration), whose call evaluates all items from
            the current coordinates (one compiled call and one ``SetObjectParameter`` per item)
            and whose ``end()`` restores the user functions (the statics and the
            linearisation keep Exudyn's own calls). None with
            :attr:`ForceEvaluation.USER_FUNCTION`.
        """
        if self.evaluation is not ForceEvaluation.PRE_NEWTON:
            return None
        return _ResidualForces(self._mbs, self.groups)


class _ResidualForces:
    """Clearance forces written into the items' forceVector before every Newton residual."""

    def __init__(self, mbs, groups):
        self._mbs = mbs
        self._sd = mbs.systemData
        self._groups = groups

    def begin(self, configuration) -> None:
        mbs = self._mbs
        for g in self._groups:
            mbs.SetObjectParameter(g.item, "forceUserFunction", 0)
        sd = self._sd
        self._write(sd.GetODE2Coordinates(configuration, copy=False),
                    sd.GetODE2Coordinates_t(configuration, copy=False))

    def __call__(self) -> None:
        sd = self._sd
        self._write(sd.GetODE2Coordinates(copy=False), sd.GetODE2Coordinates_t(copy=False))

    def _write(self, q, v) -> None:
        mbs = self._mbs
        for g in self._groups:
            mbs.SetObjectParameter(g.item, "forceVector", g.system_force(q, v))

    def end(self) -> None:
        mbs = self._mbs
        for g in self._groups:
            mbs.SetObjectParameter(g.item, "forceUserFunction", g.force)
            mbs.SetObjectParameter(g.item, "forceVector", np.zeros(g.n))


def add_clearance_user_functions(model, vehicle: Vehicle,
                                 layout: UserFunctionLayout = UserFunctionLayout.PER_JOINT,
                                 jacobian: JacobianMode | None = None,
                                 evaluation: ForceEvaluation | None = None,
                                 differences: FiniteDifference | None = None
                                 ) -> ClearanceUserFunctions:
    """Add the vehicle's clearance joints to a built model as Exudyn item user functions.

    Parameters
    ----------
    model : EngineModel
        Built with ``EngineOptions(clearance_joints=False)`` (no clearance provider), so that the
        joints are not counted twice.
    vehicle : Vehicle
        The vehicle the model was built from.
    layout : UserFunctionLayout
        One item per joint, or one for all joints.
    jacobian : JacobianMode or None
        :attr:`JacobianMode.COMPILED`: each item gets a ``jacobianUserFunction``
        (:func:`clearance_force_jacobian`, one compiled call per Jacobian update);
        :attr:`JacobianMode.NUMERICAL`: none, Exudyn differentiates the force user function
        (``2 n + 1`` calls). None: :data:`DEFAULT_JACOBIAN` (COMPILED).
    evaluation : ForceEvaluation or None
        How the forces reach Exudyn in a dynamic run (:meth:`EngineModel.simulate`):
        :attr:`ForceEvaluation.PRE_NEWTON` (the engine's pre-Newton callback, one compiled call
        per residual from the live coordinates; needs the compiled Jacobian) or
        :attr:`ForceEvaluation.USER_FUNCTION` (Exudyn calls the force user function). Both
        give the same forces bit for bit (tests/unit/test_clearance_pre_newton.py); outside
        ``simulate`` (statics, linearisation) the force user function is used. None:
        :data:`DEFAULT_EVALUATION` with the compiled Jacobian, USER_FUNCTION with the
        numerical one.
    differences : FiniteDifference or None
        Difference scheme of the compiled Jacobian; None: :data:`DEFAULT_DIFFERENCES`.

    Returns
    -------
    ClearanceUserFunctions

    Raises
    ------
    ModelBuildError
        If the model already evaluates the clearance joints as a provider, or the vehicle has
        none, or PRE_NEWTON evaluation is asked for with the numerical Jacobian.

    Notes
    -----
    The model is re-assembled; body coordinates keep their indices (no node is added).
    """
    from vtihomolog.engine.providers import ClearanceJointProvider
    layout = UserFunctionLayout(layout)
    jacobian = JacobianMode(DEFAULT_JACOBIAN if jacobian is None else jacobian)
    if evaluation is None:
        evaluation = (DEFAULT_EVALUATION if jacobian is JacobianMode.COMPILED
                      else ForceEvaluation.USER_FUNCTION)
    evaluation = ForceEvaluation(evaluation)
    differences = FiniteDifference(DEFAULT_DIFFERENCES if differences is None else differences)
    if evaluation is ForceEvaluation.PRE_NEWTON and jacobian is not JacobianMode.COMPILED:
        # Exudyn's numerical Jacobian differentiates the force user function; a forceVector is
        # a constant to it, so the clearance stiffness would be missing from the Newton matrix
        raise ModelBuildError("ForceEvaluation.PRE_NEWTON needs JacobianMode.COMPILED")
    if any(isinstance(p, ClearanceJointProvider) for p in model.force_providers):
        raise ModelBuildError("the model already has the clearance joints as a force provider; "
                              "build it with EngineOptions(clearance_joints=False)")
    joints = list(vehicle.clearance_joints)
    if not joints:
        raise ModelBuildError("the vehicle has no clearance joints")
    counter = [0]
    jac_counter = [0]
    owner = ClearanceJointProvider(vehicle, apply_loads=False)
    if layout is UserFunctionLayout.PER_JOINT:
        sj = owner.arrays.slice_joint
        groups = []
        for k, j in enumerate(joints):
            rows = np.flatnonzero(sj == k)
            groups.append(_Group(model, vehicle, [j], counter, owner,
                                 slice(int(rows[0]), int(rows[-1]) + 1), jac_counter, differences))
    else:
        groups = [_Group(model, vehicle, joints, counter, owner, slice(0, owner.arrays.n_slices),
                         jac_counter, differences)]
    mbs = model._mbs
    items = []
    for g in groups:
        extra = {}
        if jacobian is JacobianMode.COMPILED:
            extra["jacobianUserFunction"] = g.jacobian
        o = mbs.AddObject(ObjectGenericODE2(nodeNumbers=g.nodes, forceVector=[0.0] * g.n,
                                            forceUserFunction=g.force, **extra))
        items.append(int(o))
        g.item = int(o)
    mbs.Assemble()
    sd = mbs.systemData
    for g, o in zip(groups, items):
        if not np.array_equal(np.asarray(sd.GetObjectLTGODE2(o), int), g.global_ltg):
            raise ModelBuildError("user-function item coordinates do not match the body nodes")
    if jacobian is JacobianMode.COMPILED:
        z = np.zeros(groups[0].n)
        groups[0].force_jacobian(z, z)      # compile / load the numba cache at build, not in a run
    if evaluation is ForceEvaluation.PRE_NEWTON:
        g0 = groups[0]
        c0 = counter[0]
        g0.system_force(np.zeros(model._qref.size), np.zeros(model._qref.size))
        counter[0] = c0
    model._prepare_state_maps()
    model._keep.append(groups)
    model.add_force_provider(owner)
    handle = ClearanceUserFunctions(layout, groups, items, counter, owner, jac_counter, jacobian,
                                    evaluation, mbs)
    model._clearance_uf = handle          # for benchmarks (calls per step)
    return handle
