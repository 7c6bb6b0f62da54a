"""Constant-matrix Newmark-β time stepping of the track FE model, with loads at moving points.

The track is linear, so with the average-acceleration rule (β = 1/4, γ = 1/2: unconditionally
stable, no numerical damping) the effective matrix ``K + γ/(β dt) C + 1/(β dt²) M`` is constant:
it is factorised once (scipy ``splu``) and each step costs one sparse mat-vec and one pair of
triangular solves.

Rail loads (wheel–rail forces) act at points that move along the rails; they are distributed to
the nodal DOFs through the element shape functions (work-equivalent nodal loads), and rail
displacements, rotations and velocities are sampled at points the same way.

Two backends do the same per-step work (:class:`Backend`): ``NUMPY`` is the numpy/scipy reference
(sparse mat-vecs, LAPACK ``dpbtrs``, ``np.add.at``), ``NUMBA`` (default) the compiled kernels of
:mod:`vtihomolog.track.flexible._kernel` (one call per step for loads + step + sampling). Both
agree to round-off (tests/unit/test_flexible_kernel.py).

Other members of the family with ``β = γ/2`` and ``γ > 1/2`` stay unconditionally stable and
damp the motion numerically in the band ``ω dt ≈ 1``, first-order accurate
(:func:`newmark_spectral_radius`); the coupled runs use them to damp the rail's roll under a
flange contact (:data:`vtihomolog.track.flexible.coupling.DEFAULT_NEWMARK_GAMMA`).

References
----------
[1] Newmark N.M. (1959) A method of computation for structural dynamics. J. Eng. Mech. Div. ASCE
    85(EM3), 67–94 (Eqs. 4–5; average acceleration β = 1/4, γ = 1/2).
[2] Hughes T.J.R. (1987) The Finite Element Method: Linear Static and Dynamic Finite Element
    Analysis. Prentice-Hall, Sect. 9.1 (amplification matrix of the Newmark method, its
    invariants and spectral radius; equation numbers not checked).
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg import cholesky_banded
from scipy.linalg.lapack import dpbtrs
from scipy.sparse.csgraph import reverse_cuthill_mckee

from vtihomolog.errors import ModelBuildError, SimulationStopped, StopInfo, StopReason
from vtihomolog.track.flexible import beams
from vtihomolog.track.flexible.assembly import PHI, RV, RW, V, W
from vtihomolog.track.flexible.structure import TrackModel


#: Truncation of the columns of ``K_eff^-1`` at the rail DOFs used to add the contact loads to
#: the unloaded step (:meth:`NewmarkStepper.finish_step`): entries below this fraction of the
#: column's largest are dropped. The one-step response decays along the rail (0.2 m decay
#: length at dt = 1e-4 s on a 0.6 m sleeper track): 1e-9 keeps ~240 of 3375 entries per column
#: of the CRTS II window and changes the step by < 1e-8 of the load's own displacement.
GREEN_TOLERANCE = 1e-9


class Backend(enum.Enum):
    """Implementation of the track time step, load scatter and sampling."""

    NUMPY = "numpy"   # numpy / scipy reference path
    NUMBA = "numba"   # compiled kernels (track/flexible/_kernel.py)


def _kernel_module():
    try:
        from vtihomolog.track.flexible import _kernel
    except ImportError as exc:  # pragma: no cover - numba is a dependency
        raise ModelBuildError("the numba track kernel needs the package 'numba' (pip install "
                              "numba), or use backend=Backend.NUMPY") from exc
    return _kernel


def _check_backend(backend):
    if not isinstance(backend, Backend):
        raise ModelBuildError(f"backend must be a Backend, got {backend!r}")
    return backend


@dataclass(frozen=True)
class RailLoads:
    """Forces on the rails at moving points (all arrays of one length n_loads).

    Attributes
    ----------
    rail : ndarray of int
        Rail index (0 left, +y; 1 right).
    x : ndarray
        Abscissa of the contact point in window coordinates [m].
    lateral_offset : ndarray
        Lateral offset of the contact point from the rail torsion centre, +y [m].
    fy, fz : ndarray
        Force on the rail at the contact point, lateral (+y) and vertical (+z, i.e. a wheel
        pressing down gives fz < 0) [N].
    """

    rail: np.ndarray
    x: np.ndarray
    lateral_offset: np.ndarray
    fy: np.ndarray
    fz: np.ndarray


@dataclass(frozen=True)
class RailState:
    """Rail motion at sample points (arrays of n points).

    Attributes
    ----------
    w, v : ndarray
        Vertical and lateral displacement of the rail axis (torsion centre) [m].
    phi : ndarray
        Rail roll (torsion) angle, right-handed about x [rad].
    slope_w, slope_v : ndarray
        dw/dx and dv/dx [-].
    w_dot, v_dot, phi_dot : ndarray
        Velocities [m/s], [m/s], [rad/s].
    """

    w: np.ndarray
    v: np.ndarray
    phi: np.ndarray
    slope_w: np.ndarray
    slope_v: np.ndarray
    w_dot: np.ndarray
    v_dot: np.ndarray
    phi_dot: np.ndarray


class PointMapper:
    """Shape-function weights of rail points, vectorised over points, for loads and sampling.

    All rails share one mesh, so the element of a point and its shape-function values are
    computed with array operations; nodal loads are scattered with ``np.add.at`` and samples
    gathered by fancy indexing (no per-point Python loop: this sits in the time-step loop).
    With ``Backend.NUMBA`` the same formulas run in the compiled kernels, from the element DOF
    tables and the polynomial shape-function coefficients built here once.

    Parameters
    ----------
    model : TrackModel
    backend : Backend
        ``NUMBA`` (default) or ``NUMPY`` (reference) for :meth:`load_vector` and
        :meth:`sample_array`.
    """

    def __init__(self, model: TrackModel, backend: Backend = Backend.NUMBA):
        self.backend = _check_backend(backend)
        self.model = model
        self.lines = model.rails
        self.lateral = model.lateral
        l0 = self.lines[0]
        self.L = l0.element_length
        self.ne = l0.n_elements
        self.x0 = l0.x0
        self.n_rails = len(self.lines)
        comps = [W, RW] + ([V, RV, PHI] if self.lateral else [])
        table = {c: np.stack([ln.dofs[c] for ln in self.lines]) for c in comps}
        e = np.arange(self.ne)

        def elem(cw, cr):  # (n_rails, ne, 4) DOF indices of each element
            return np.stack([table[cw][:, e], table[cr][:, e], table[cw][:, e + 1], table[cr][:, e + 1]],
                            axis=-1)

        self._idx = {"w": elem(W, RW)}
        # polynomial coefficients in xi of the shape functions: N(xi) = [1, xi, xi^2, xi^3] @ C
        probe = np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])
        vand = np.vander(probe, 4, increasing=True)

        def coeffs(phi):
            Nw, _, dNw = beams.bending_shape(probe, self.L, phi)
            return np.linalg.solve(vand, Nw), np.linalg.solve(vand, dNw)

        self._coef = {"w": coeffs(l0.phi_vertical())}
        if self.lateral:
            self._idx["v"] = elem(V, RV)
            self._idx["phi"] = np.stack([table[PHI][:, e], table[PHI][:, e + 1]], axis=-1)
            self._coef["v"] = coeffs(l0.phi_lateral())
        self._cache_key = None
        self._cache = None
        # kernel tables: element DOFs (contiguous int64) and shape-function coefficients
        self.kidx_w = np.ascontiguousarray(self._idx["w"], dtype=np.int64)
        if self.lateral:
            self.kidx_v = np.ascontiguousarray(self._idx["v"], dtype=np.int64)
            self.kidx_phi = np.ascontiguousarray(self._idx["phi"], dtype=np.int64)
            cv = self._coef["v"]
        else:
            self.kidx_v = np.zeros((0, 0, 4), np.int64)
            self.kidx_phi = np.zeros((0, 0, 2), np.int64)
            cv = (np.zeros((4, 4)), np.zeros((4, 4)))
        self.kcoef = np.ascontiguousarray(np.stack([*self._coef["w"], *cv]), dtype=float)
        h = float(model.structure.rail.head_height) if self.lateral else 0.0
        self.kgeo = np.array([float(self.x0), 1.0 / self.L, h])
        self._k = _kernel_module() if self.backend is Backend.NUMBA else None

    def raise_status(self, status: int, rail, x) -> None:
        """Raise the error of a kernel status code (nothing for OK)."""
        if status == 0:          # _kernel.OK, checked first: this runs every step
            return
        k = _kernel_module()
        if status == k.OUTSIDE:
            raise ModelBuildError(f"rail point outside the modelled section "
                                  f"[{self.x0}, {self.x0 + self.ne * self.L}] m: {np.asarray(x)}")
        if status == k.BAD_RAIL:
            raise ModelBuildError(f"rail index out of range 0..{self.n_rails - 1}: {np.asarray(rail)}")
        if status == k.LATERAL_ON_VERTICAL:
            raise ModelBuildError("lateral rail forces given to a vertical-only track model")
        raise ModelBuildError(f"track kernel failed with status {status}")

    def weights(self, rail, x):
        """Dict quantity -> (idx, coef) arrays of shape (n, k) for w, slope_w, v, slope_v, phi."""
        rail = np.asarray(rail, dtype=np.int64)
        x = np.asarray(x, dtype=float)
        key = self._cache_key
        if key is not None and key[0].shape == rail.shape and np.array_equal(key[0], rail) \
                and np.array_equal(key[1], x):
            return self._cache
        s = (x - self.x0) * (1.0 / self.L)
        if s.size and (s.min() < -1e-9 or s.max() > self.ne + 1e-9):
            raise ModelBuildError(f"rail point outside the modelled section "
                                  f"[{self.x0}, {self.x0 + self.ne * self.L}] m: {x}")
        if rail.size and (rail.min() < 0 or rail.max() >= self.n_rails):
            raise ModelBuildError(f"rail index out of range 0..{self.n_rails - 1}: {rail}")
        e = np.minimum(s.astype(np.int64), self.ne - 1)
        xi = s - e
        X = np.vander(xi, 4, increasing=True)
        out = {}
        iw = self._idx["w"][rail, e]
        cw, cdw = self._coef["w"]
        out["w"], out["slope_w"] = (iw, X @ cw), (iw, X @ cdw)
        if self.lateral:
            iv = self._idx["v"][rail, e]
            cv, cdv = self._coef["v"]
            out["v"], out["slope_v"] = (iv, X @ cv), (iv, X @ cdv)
            out["phi"] = (self._idx["phi"][rail, e], np.stack([1.0 - xi, xi], axis=-1))
        self._cache_key = (rail.copy(), x.copy())
        self._cache = out
        return out

    def load_vector(self, loads: RailLoads, out: np.ndarray | None = None) -> np.ndarray:
        """Work-equivalent nodal load vector of point forces on the rails [N, N m].

        Parameters
        ----------
        loads : RailLoads
            Forces at points in model (window) coordinates.
        out : ndarray or None
            Vector to add the loads to (None: a new zero vector) [N, N m].

        Returns
        -------
        ndarray (n_dofs,)
            [N, N m].

        Notes
        -----
        A vertical force at lateral offset e from the torsion centre adds the torque e fz, a
        lateral force at the running surface (head height h above the torsion centre) adds
        -h fy (point kinematics ``u_y = v - dz phi``, ``u_z = w + dy phi``).
        """
        if self.backend is Backend.NUMPY:
            return self.load_vector_reference(loads, out)
        f = np.zeros(self.model.n_dofs) if out is None else out
        rail = np.ascontiguousarray(loads.rail, dtype=np.int64)
        x = np.ascontiguousarray(loads.x, dtype=float)
        st = self._k.scatter_loads(self.kidx_w, self.kidx_v, self.kidx_phi, self.kcoef,
                                   self.kgeo[0], self.kgeo[1], self.kgeo[2], rail, x,
                                   np.ascontiguousarray(loads.lateral_offset, dtype=float),
                                   np.ascontiguousarray(loads.fy, dtype=float),
                                   np.ascontiguousarray(loads.fz, dtype=float), f)
        self.raise_status(st, rail, x)
        return f

    def load_vector_reference(self, loads: RailLoads, out: np.ndarray | None = None) -> np.ndarray:
        """:meth:`load_vector` by the numpy reference path (``np.add.at``) [N, N m]."""
        f = np.zeros(self.model.n_dofs) if out is None else out
        wts = self.weights(loads.rail, loads.x)
        fz = np.asarray(loads.fz, dtype=float)
        idx, c = wts["w"]
        np.add.at(f, idx, c * fz[:, None])
        fy = np.asarray(loads.fy, dtype=float)
        if self.lateral:
            h = self.model.structure.rail.head_height
            idx, c = wts["v"]
            np.add.at(f, idx, c * fy[:, None])
            idx, c = wts["phi"]
            torque = np.asarray(loads.lateral_offset, dtype=float) * fz - h * fy
            np.add.at(f, idx, c * torque[:, None])
        elif np.any(fy != 0):
            raise ModelBuildError("lateral rail forces given to a vertical-only track model")
        return f

    def gather(self, vec: np.ndarray, rail, x) -> dict:
        """Values of w, slope_w, v, slope_v, phi at points from a DOF vector (numpy path)."""
        return {k: (vec[i] * c).sum(axis=1) for k, (i, c) in self.weights(rail, x).items()}

    def sample_array(self, u: np.ndarray, v: np.ndarray | None, rail, x,
                     out: np.ndarray | None = None) -> np.ndarray:
        """Rail motion at points as one array.

        Parameters
        ----------
        u, v : ndarray
            Displacement and velocity DOF vectors [m, rad], [m/s, rad/s] (v None: zero).
        rail : array_like of int
            Rail index per point.
        x : array_like
            Abscissa per point in model coordinates [m].
        out : ndarray (8, n) or None
            Array to write to.

        Returns
        -------
        ndarray (8, n)
            Rows w [m], v [m], phi [rad], slope_w [-], slope_v [-], w_dot [m/s], v_dot [m/s],
            phi_dot [rad/s] (lateral rows zero for vertical-only models).
        """
        rail = np.ascontiguousarray(np.atleast_1d(rail), dtype=np.int64)
        x = np.ascontiguousarray(np.atleast_1d(x), dtype=float)
        if out is None:
            out = np.empty((8, x.shape[0]))
        if self.backend is Backend.NUMPY:
            gu = self.gather(u, rail, x)
            gv = self.gather(v, rail, x) if v is not None else {}
            for r, key in enumerate(("w", "v", "phi", "slope_w", "slope_v")):
                out[r] = gu.get(key, 0.0)
            for r, key in enumerate(("w", "v", "phi")):
                out[5 + r] = gv.get(key, 0.0)
            return out
        if v is None:
            v = np.zeros_like(u)
        st = self._k.sample_points(self.kidx_w, self.kidx_v, self.kidx_phi, self.kcoef,
                                   self.kgeo[0], self.kgeo[1], u, v, rail, x, out)
        self.raise_status(st, rail, x)
        return out


def newmark_spectral_radius(omega_dt, beta: float = 0.25, gamma: float = 0.5):
    """Spectral radius of the Newmark amplification matrix of an undamped oscillator [-].

    Parameters
    ----------
    omega_dt : array_like
        Natural circular frequency times the time step, ``ω dt`` [-].
    beta, gamma : float
        Newmark parameters [-].

    Returns
    -------
    ndarray
        Largest modulus of the roots of ``λ² - 2 A1 λ + A2 = 0`` with
        ``A1 = 1 - (γ + 1/2) Ω² / (2 D)``, ``A2 = 1 - (γ - 1/2) Ω² / D``, ``D = 1 + β Ω²``,
        ``Ω = ω dt`` [-]: the factor by which a free vibration's amplitude shrinks per step
        (1: no numerical damping).

    Notes
    -----
    The amplification matrix of the Newmark method for ``M a + K u = 0`` and its invariants,
    Sect. 9.1 of [2] (ξ = 0). With ``β = γ/2`` the complex roots have modulus ``sqrt(A2)``,
    i.e. ``1 - (γ - 1/2) Ω² / (2 (1 + β Ω²))`` to first order: no damping at
    ``γ = 1/2`` (average acceleration), a damping ratio of about ``(γ - 1/2) Ω / 2`` at small
    ``Ω``.
    """
    W2 = np.square(np.asarray(omega_dt, float))
    D = 1.0 + beta * W2
    A1 = 1.0 - (gamma + 0.5) * W2 / (2.0 * D)
    A2 = 1.0 - (gamma - 0.5) * W2 / D
    disc = A1 * A1 - A2
    sq = np.sqrt(np.abs(disc))
    real = np.maximum(np.abs(A1 + sq), np.abs(A1 - sq))
    return np.where(disc < 0.0, np.sqrt(np.abs(A2)), real)


class _Banded:
    """Banded Cholesky factor of a reverse Cuthill–McKee-reordered SPD matrix."""

    def __init__(self, cb, perm):
        self.cb = cb
        self.bw = cb.shape[0] - 1
        self.perm = perm
        self.inv = np.empty_like(perm)
        self.inv[perm] = np.arange(perm.size)

    def __call__(self, b):
        y, info = dpbtrs(self.cb, b[self.perm])
        return y[self.inv]


def _factorise(A, any_bandwidth: bool = False):
    """Solver ``b -> A^-1 b`` for a constant sparse matrix.

    Symmetric positive definite matrices (the track's effective Newmark matrix) are reordered
    by reverse Cuthill–McKee and factorised as a banded Cholesky matrix (LAPACK dpbtrf/dpbtrs):
    the solve is then 2-3 times faster than SuperLU's on these long, narrow track matrices.
    Otherwise SuperLU (``splu``) is used. ``any_bandwidth``: use the banded factor for small
    matrices (n <= 64) whatever their bandwidth (the compiled step needs it).
    """
    A = sp.csc_matrix(A)
    n = A.shape[0]
    if abs(A - A.T).max() <= 1e-12 * abs(A).max():
        p = reverse_cuthill_mckee(A.tocsr(), symmetric_mode=True).astype(np.int64)
        Ap = A[p][:, p].tocoo()
        upper = Ap.row <= Ap.col
        bw = int((Ap.col - Ap.row)[upper].max())
        if bw < n // 4 or (any_bandwidth and n <= 64):
            ab = np.zeros((bw + 1, n))
            ab[bw + Ap.row[upper] - Ap.col[upper], Ap.col[upper]] = Ap.data[upper]
            try:
                cb = cholesky_banded(ab, lower=False)
            except np.linalg.LinAlgError as exc:
                raise ModelBuildError(f"effective track matrix is not positive definite: {exc}") from exc
            return _Banded(cb, p)
    try:
        lu = spla.splu(A, permc_spec="COLAMD")
    except RuntimeError as exc:
        raise ModelBuildError(f"effective track matrix is singular: {exc}") from exc
    return lu.solve


class NewmarkStepper:
    """Newmark integration of ``M a + C v + K u = f(t)`` (average acceleration by default).

    Parameters
    ----------
    M, C, K : scipy.sparse matrix
        Mass [kg], damping [N s/m], stiffness [N/m] (constant).
    dt : float
        Time step [s].
    beta, gamma : float
        Newmark parameters [-] (default 1/4, 1/2).

    backend : Backend
        ``NUMBA`` (default): the step runs in the compiled kernel
        (:func:`~vtihomolog.track.flexible._kernel.newmark_step`); ``NUMPY``: scipy sparse
        mat-vecs and LAPACK ``dpbtrs`` (the reference). A matrix that has no banded Cholesky
        factor (not symmetric positive definite, or wide band) is solved by SuperLU on the
        reference path; :attr:`backend` then says ``NUMPY``.

    Notes
    -----
    Eqs. (4)–(5) of [1] in the effective-stiffness form. The right-hand side terms
    ``M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a)`` cost one product with M and one with C.
    """

    def __init__(self, M, C, K, dt: float, beta: float = 0.25, gamma: float = 0.5,
                 backend: Backend = Backend.NUMBA):
        _check_backend(backend)
        if dt <= 0:
            raise ModelBuildError(f"time step must be > 0, got {dt}")
        self.dt = float(dt)
        self.beta, self.gamma = beta, gamma
        b, g = beta, gamma
        self.a0 = 1.0 / (b * dt * dt)
        self.a1 = g / (b * dt)
        self.a2 = 1.0 / (b * dt)
        self.a3 = 1.0 / (2.0 * b) - 1.0
        self.a4 = g / b - 1.0
        self.a5 = dt * (g / (2.0 * b) - 1.0)
        M, C, K = sp.csc_matrix(M), sp.csc_matrix(C), sp.csc_matrix(K)
        self.M, self.C, self.K = M, C, K
        keff = (K + self.a1 * C + self.a0 * M).tocsc()
        self._keff = keff
        self._flex = None
        self._green = None       # truncated columns of K_eff^-1 at the rail DOFs
        self._uf = None          # unloaded end-of-step displacement (begin_step)
        self._rhs_free = None
        self._solve = _factorise(keff, any_bandwidth=backend is Backend.NUMBA)
        self._Mr, self._Cr = M.tocsr(), C.tocsr()
        self._C_has = self._Cr.nnz > 0
        n = M.shape[0]
        self.n = n
        self.x = np.zeros(3 * n)  # stacked [u, v, a]
        self.time = 0.0
        if backend is Backend.NUMBA and not isinstance(self._solve, _Banded):
            backend = Backend.NUMPY
        self.backend = backend
        if backend is Backend.NUMBA:
            self._k = _kernel_module()
            layout = self._k.band_layout(self._solve.cb)
            nb = max(4, 4 * ((self._solve.bw + 3) // 4))
            perm = np.ascontiguousarray(self._solve.perm, np.int64)
            self._kargs = (*self._k.permuted_union_csr(M, C, perm), perm, *layout,
                           np.array([self.a0, self.a1, self.a2, self.a3, self.a4, self.a5, self.dt,
                                     self.gamma], float))
            self._work = np.zeros((2, n))
            self._buf = np.zeros((2, n + nb))
            self._f = np.zeros(n)

    @property
    def u(self):
        return self.x[:self.n]

    @property
    def v(self):
        return self.x[self.n:2 * self.n]

    @property
    def a(self):
        return self.x[2 * self.n:]

    def set_state(self, u, v=None, a=None):
        n = self.n
        self.x[:n] = u
        self.x[n:2 * n] = 0.0 if v is None else v
        self.x[2 * n:] = 0.0 if a is None else a

    def initial_acceleration(self, f):
        """Set a = M^-1 (f - C v - K u) (consistent initial acceleration)."""
        r = f - self.C @ self.v - self.K @ self.u
        self.x[2 * self.n:] = spla.spsolve(self.M.tocsc(), r)

    def _diverged(self):
        raise SimulationStopped(StopInfo(StopReason.DIVERGED, self.time, float("nan"),
                                         "track state not finite"))

    def step(self, f: np.ndarray) -> None:
        """Advance one step with the load vector ``f`` at the end of the step [N]."""
        if self.backend is Backend.NUMBA:
            f = np.ascontiguousarray(f, dtype=float)
            if f.shape != (self.n,):
                raise ModelBuildError(f"load vector of shape {f.shape}, expected ({self.n},)")
            if self._k.newmark_step(f, *self._kargs, self.x, self._work, self._buf) != self._k.OK:
                self._diverged()
            self.time += self.dt
            return
        self.step_reference(f)

    def step_point_loads(self, mapper: PointMapper, rail, x, lateral_offset, fy, fz,
                         out: np.ndarray | None = None) -> np.ndarray:
        """Advance one step with point forces on the rails; rail motion at the load points after it.

        Parameters
        ----------
        mapper : PointMapper
            Mapper of the model these matrices belong to.
        rail : array_like of int
            Rail index per load.
        x : array_like
            Abscissa per load in model coordinates [m].
        lateral_offset, fy, fz : array_like
            As :class:`RailLoads` [m], [N], [N].
        out : ndarray (8, n_loads) or None
            Array to write the sample to.

        Returns
        -------
        ndarray (8, n_loads)
            Rail motion at the load points after the step (rows of
            :meth:`PointMapper.sample_array`).

        Notes
        -----
        With ``Backend.NUMBA`` (stepper and mapper) this is one compiled call
        (:func:`~vtihomolog.track.flexible._kernel.newmark_point_step`); otherwise the reference
        path: :meth:`PointMapper.load_vector`, :meth:`step`, :meth:`PointMapper.sample_array`.
        """
        rail = np.ascontiguousarray(rail, dtype=np.int64)
        x = np.ascontiguousarray(x, dtype=float)
        if out is None:
            out = np.empty((8, x.shape[0]))
        if self.backend is Backend.NUMBA and mapper.backend is Backend.NUMBA:
            k = self._k
            st = k.newmark_point_step(self._f, *self._kargs, self.x, self._work, self._buf, mapper.kidx_w,
                                      mapper.kidx_v, mapper.kidx_phi, mapper.kcoef, mapper.kgeo,
                                      rail, x, np.ascontiguousarray(lateral_offset, dtype=float),
                                      np.ascontiguousarray(fy, dtype=float),
                                      np.ascontiguousarray(fz, dtype=float), out)
            if st == k.NOT_FINITE:
                self._diverged()
            mapper.raise_status(st, rail, x)
            self.time += self.dt
            return out
        f = mapper.load_vector(RailLoads(rail, x, lateral_offset, fy, fz))
        self.step(f)
        return mapper.sample_array(self.u, self.v, rail, x, out)

    def element_flexibility(self, mapper: PointMapper) -> np.ndarray:
        """Blocks of ``K_eff^-1`` over the rail DOFs of each element (one-step flexibility).

        Parameters
        ----------
        mapper : PointMapper
            Mapper of the model these matrices belong to (two rails).

        Returns
        -------
        ndarray (ne, 20, 20)
            ``F[e]`` = rows and columns of ``K_eff^-1`` [m/N, ...] at the DOFs of element e:
            per rail (0, then 1) w, rw, w, rw (vertical bending), v, rv, v, rv (lateral
            bending), phi, phi (torsion); zero where the model has no such DOF
            (vertical-only). Computed once (one substitution per rail DOF) and cached.

        Notes
        -----
        ``B F[e] B^T`` is the displacement at the points of element e caused by unit point
        loads there within one Newmark step, the ``D`` of
        :func:`~vtihomolog.track.flexible._kernel.local_response`.
        """
        if self._flex is None:
            self._rail_inverse(mapper)
        return self._flex

    def _rail_inverse(self, mapper: PointMapper) -> None:
        """Columns of ``K_eff^-1`` at the rail DOFs: element blocks (:meth:`element_flexibility`)
        and the columns truncated to ``|value| > GREEN_TOLERANCE max|column|`` (sparse, for
        the load update of :meth:`finish_step`)."""
        J = element_block_dofs(mapper)                     # (ne, 20), -1: no DOF
        ne = J.shape[0]
        dofs = np.unique(J[J >= 0])
        col = np.full(self.n, -1, np.int64)
        col[dofs] = np.arange(dofs.size)
        flex = np.zeros((ne, 20, 20))
        ptr = np.zeros(dofs.size + 1, np.int64)
        idx_parts, val_parts = [], []
        chunk = 256
        for c0 in range(0, dofs.size, chunk):
            cols = dofs[c0:c0 + chunk]
            E = np.zeros((self.n, cols.size))
            E[cols, np.arange(cols.size)] = 1.0
            X = np.asarray(self._solve(E))
            keep = np.abs(X) > GREEN_TOLERANCE * np.abs(X).max(axis=0)
            for q in range(cols.size):
                rows = np.flatnonzero(keep[:, q])
                idx_parts.append(rows)
                val_parts.append(X[rows, q])
                ptr[c0 + q + 1] = ptr[c0 + q] + rows.size
            for e in range(ne):
                rows = J[e]
                ok = rows >= 0
                for b in range(20):
                    j = rows[b]
                    if j < 0 or not (c0 <= col[j] < c0 + cols.size):
                        continue
                    flex[e, ok, b] = X[rows[ok], col[j] - c0]
        self._flex = np.ascontiguousarray(flex)
        self._green = (col, ptr, np.ascontiguousarray(np.concatenate(idx_parts), np.int64),
                       np.ascontiguousarray(np.concatenate(val_parts), float))

    def begin_step(self) -> None:
        """First part of a step with loads linearised in the rail motion: the end-of-step
        displacement without loads, ``uf = K_eff^-1 (M (...) + C (...))`` (state unchanged).

        Then :meth:`local_response` (any number of times) and :meth:`finish_step`.
        """
        if self._uf is None:
            self._uf = np.zeros(self.n)
        if self.backend is Backend.NUMBA:
            if self._k.free_step(*self._kargs, self.x, self._work, self._buf, self._uf) != self._k.OK:
                self._diverged()
            return
        rhs = self._history_rhs()
        self._uf[:] = self._solve(rhs)
        self._rhs_free = rhs
        if not np.isfinite(self._uf.sum()):
            self._diverged()

    def local_response(self, mapper: PointMapper, rail, x, gen, kc, r_lin):
        """Rail motion at the load points at the end of the step begun by :meth:`begin_step`,
        for loads linearised in it.

        Parameters
        ----------
        mapper : PointMapper
            Mapper of the model these matrices belong to.
        rail : array_like of int
            Rail index per load (0 or 1).
        x : array_like
            Abscissa per load in model coordinates [m].
        gen : array_like (3, n_loads)
            Load on the rail at ``r = r_lin``: lateral force [N], vertical force [N], torque
            about the rail axis [N m] (:func:`generalised_loads`).
        kc : array_like (n_loads, 3, 3)
            Contact stiffness on the rail in (v, w, phi) [N/m, N/rad, N m/rad]: the load is
            ``gen - kc (r - r_lin)``.
        r_lin : array_like (3, n_loads)
            Rail motion (v, w, phi) the load is linearised about [m, m, rad].

        Returns
        -------
        r : ndarray (3, n_loads)
            Rail motion (v, w, phi) at the points at the end of the step [m, m, rad].
        load : ndarray (3, n_loads)
            The load on the rail for that motion, ``gen - kc (r - r_lin)`` [N, N, N m]
            (give it to :meth:`finish_step`).

        Notes
        -----
        ``Backend.NUMBA``: from the element blocks of ``K_eff^-1``
        (:meth:`element_flexibility`) only (:func:`~vtihomolog.track.flexible._kernel.
        local_response`: Sherman-Morrison-Woodbury on the constant factor; points in
        different elements - different wheelsets - are not coupled within one step, the
        one-step flexibility decaying over ~0.2 m on a 0.6 m sleeper track at dt = 1e-4 s);
        ``Backend.NUMPY``: the reference, a sparse direct solve of the stiffened system with
        all couplings.
        """
        rail = np.ascontiguousarray(rail, dtype=np.int64)
        x = np.ascontiguousarray(x, dtype=float)
        npt = x.shape[0]
        gen = np.ascontiguousarray(gen, dtype=float).reshape(3, npt)
        kc = np.ascontiguousarray(kc, dtype=float).reshape(npt, 3, 3)
        r_lin = np.ascontiguousarray(r_lin, dtype=float).reshape(3, npt)
        r = np.empty((3, npt))
        load = np.empty((3, npt))
        if self.backend is Backend.NUMBA and mapper.backend is Backend.NUMBA:
            self.local_response_into(mapper, rail, x, gen, kc, r_lin, r, load)
            return r, load
        Bp = point_rows(mapper, rail, x)                   # (3 npt, n) sparse
        Kb = sp.block_diag([kc[p] for p in range(npt)], format="csr")
        g = gen + np.einsum("pab,bp->ap", kc, r_lin)
        A = (self._keff + Bp.T @ Kb @ Bp).tocsc()
        u = spla.spsolve(A, self._rhs_free + Bp.T @ g.T.ravel())
        r[:] = (Bp @ u).reshape(npt, 3).T
        load[:] = g - np.einsum("pab,bp->ap", kc, r)
        return r, load

    def local_response_into(self, mapper: PointMapper, rail, x, gen, kc, r_lin, r, load) -> None:
        """:meth:`local_response` into given arrays, compiled path only, without conversions
        (the per-step call of the coupling: int64 ``rail``, C-contiguous float arrays of the
        documented shapes)."""
        k = self._k
        if self._flex is None:
            self._rail_inverse(mapper)
        st = k.local_response(mapper.kidx_w, mapper.kidx_v, mapper.kidx_phi, mapper.kcoef, mapper.kgeo,
                              rail, x, self._uf, self._flex, gen, kc, r_lin, r, load)
        if st == k.NOT_FINITE:
            self._diverged()
        if st != k.OK:
            mapper.raise_status(st, rail, x)

    def finish_step(self, mapper: PointMapper, rail, x, load, out: np.ndarray | None = None) -> np.ndarray:
        """Complete the step begun by :meth:`begin_step` with generalised point loads.

        Parameters
        ----------
        mapper, rail, x
            As :meth:`local_response`.
        load : array_like (3, n_loads)
            Load on the rail per point [N, N, N m] (the ``load`` of :meth:`local_response`).
        out : ndarray (8, n_loads) or None
            Receives the rail motion at the points after the step.

        Returns
        -------
        ndarray (8, n_loads)
            Rows of :meth:`PointMapper.sample_array`.
        """
        rail = np.ascontiguousarray(rail, dtype=np.int64)
        x = np.ascontiguousarray(x, dtype=float)
        npt = x.shape[0]
        load = np.ascontiguousarray(load, dtype=float).reshape(3, npt)
        if out is None:
            out = np.empty((8, npt))
        if self.backend is Backend.NUMBA and mapper.backend is Backend.NUMBA:
            k = self._k
            if self._flex is None:
                self._rail_inverse(mapper)
            st = k.loaded_update(self._f, self._kargs[13], self.x, self._uf, *self._green,
                                 mapper.kidx_w, mapper.kidx_v, mapper.kidx_phi, mapper.kcoef,
                                 mapper.kgeo, rail, x, load, out)
            if st == k.NOT_FINITE:
                self._diverged()
            mapper.raise_status(st, rail, x)
            self.time += self.dt
            return out
        f = point_rows(mapper, rail, x).T @ load.T.ravel()
        self._accept(self._uf + self._solve(f))
        return mapper.sample_array(self.u, self.v, rail, x, out)

    def step_reference(self, f: np.ndarray) -> None:
        """:meth:`step` by the numpy/scipy reference path."""
        self._accept(self._solve(f + self._history_rhs()))

    def _history_rhs(self) -> np.ndarray:
        """``M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a)`` of the current state [N, N m]
        (reference path)."""
        n = self.n
        u, v, a = self.x[:n], self.x[n:2 * n], self.x[2 * n:]
        rhs = self._Mr @ (self.a0 * u + self.a2 * v + self.a3 * a)
        if self._C_has:
            rhs += self._Cr @ (self.a1 * u + self.a4 * v + self.a5 * a)
        return rhs

    def _accept(self, u_new: np.ndarray) -> None:
        """Newmark update of v and a for the end-of-step displacement ``u_new`` [m, rad] and
        the step's end (reference path)."""
        if not np.isfinite(u_new.sum()):
            self._diverged()
        n = self.n
        u, v, a = self.x[:n], self.x[n:2 * n], self.x[2 * n:]
        a_new = self.a0 * (u_new - u) - self.a2 * v - self.a3 * a
        v += self.dt * ((1.0 - self.gamma) * a + self.gamma * a_new)
        a[:] = a_new
        u[:] = u_new
        self.time += self.dt


def element_block_dofs(mapper: PointMapper) -> np.ndarray:
    """DOF indices of the 20 block slots of each element (-1: none), shape (ne, 20).

    Slots per rail (0, then 1): w, rw, w, rw, v, rv, v, rv, phi, phi (the layout of
    :meth:`NewmarkStepper.element_flexibility`).
    """
    if mapper.n_rails != 2:
        raise ModelBuildError("the implicit rail side needs a two-rail model")
    ne = mapper.ne
    J = np.full((ne, 20), -1, np.int64)
    for r in range(2):
        J[:, 10 * r:10 * r + 4] = mapper.kidx_w[r]
        if mapper.lateral:
            J[:, 10 * r + 4:10 * r + 8] = mapper.kidx_v[r]
            J[:, 10 * r + 8:10 * r + 10] = mapper.kidx_phi[r]
    return J


def point_rows(mapper: PointMapper, rail, x) -> sp.csr_matrix:
    """Sparse map from the DOF vector to (v, w, phi) at rail points, shape (3 n_points, n).

    Row ``3 p + (0, 1, 2)`` gives v [m], w [m], phi [rad] at point p (rail ``rail[p]``,
    model abscissa ``x[p]`` [m]) through the element shape functions, as
    :meth:`PointMapper.sample_array`; its transpose distributes generalised point loads.
    """
    w = mapper.weights(rail, x)
    npt = np.asarray(x).size
    rows, cols, vals = [], [], []
    for row, key in ((1, "w"), (0, "v"), (2, "phi")):
        if key not in w:                     # vertical-only model: no v, phi
            continue
        idx, coef = w[key]
        rows.append(np.repeat(3 * np.arange(npt) + row, idx.shape[1]))
        cols.append(idx.ravel())
        vals.append(coef.ravel())
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(3 * npt, mapper.model.n_dofs))


def generalised_loads(fy, fz, lateral_offset, head_height: float, out: np.ndarray | None = None) -> np.ndarray:
    """Rail point loads as (lateral force, vertical force, torque about the rail axis).

    Parameters
    ----------
    fy, fz : array_like
        Lateral (+y) and vertical (+z) force on the rail [N].
    lateral_offset : array_like
        Lateral position of the vertical force from the torsion centre, +y [m].
    head_height : float
        Height of the lateral force above the torsion centre [m].
    out : ndarray (3, n) or None
        Array to write to (the per-step call of the coupling).

    Returns
    -------
    ndarray (3, n)
        ``fy`` [N], ``fz`` [N], ``e fz - h fy`` [N m] (the torque of :func:`scatter_loads`).
    """
    fy = np.asarray(fy, float)
    fz = np.asarray(fz, float)
    if out is None:
        out = np.empty((3, fy.size))
    out[0] = fy
    out[1] = fz
    np.multiply(lateral_offset, fz, out=out[2])
    out[2] -= head_height * fy
    return out


def static_solution(model: TrackModel, f: np.ndarray) -> np.ndarray:
    """Static displacement ``K^-1 f`` of the track model [m, rad]."""
    return spla.spsolve(model.K.tocsc(), f)


def sample(model: TrackModel, u: np.ndarray, v: np.ndarray | None, rail, x,
           mapper: PointMapper | None = None) -> RailState:
    """Rail motion at points from the DOF vectors.

    Parameters
    ----------
    model : TrackModel
    u, v : ndarray
        Displacement and velocity DOF vectors [m, rad], [m/s, rad/s] (v None: zero).
    rail : array_like of int
        Rail index per point.
    x : array_like
        Abscissa per point in model coordinates [m].
    mapper : PointMapper, optional
        Reused mapper (saves its set-up in time loops).

    Returns
    -------
    RailState
    """
    pm = mapper if mapper is not None else PointMapper(model)
    return rail_state_of(pm.sample_array(u, v, np.atleast_1d(rail), np.atleast_1d(x)))


def rail_state_of(arr: np.ndarray) -> RailState:
    """:class:`RailState` of an (8, n) sample array (:meth:`PointMapper.sample_array`)."""
    return RailState(w=arr[0], v=arr[1], phi=arr[2], slope_w=arr[3], slope_v=arr[4],
                     w_dot=arr[5], v_dot=arr[6], phi_dot=arr[7])
