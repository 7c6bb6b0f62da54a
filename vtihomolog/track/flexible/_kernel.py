"""Compiled (numba) kernels of the flexible-track time step: loads, Newmark step, sampling.

This is the fast path of :class:`~vtihomolog.track.flexible.stepper.NewmarkStepper` and
:class:`~vtihomolog.track.flexible.stepper.PointMapper` (``Backend.NUMBA``, the default). One call
of :func:`newmark_point_step` does what the numpy/scipy reference path does in ~40 numpy and
scipy calls:

1. scatter of the rail point loads to the nodal DOFs through the precomputed polynomial
   coefficients of the element shape functions (work-equivalent nodal loads, as
   :meth:`PointMapper.load_vector`);
2. the Newmark right-hand side ``f + M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a)`` with M
   and C in one CSR structure in the reverse Cuthill–McKee order of the factor
   (:func:`permuted_union_csr`);
3. forward and back substitution with the banded Cholesky factor ``U`` (``U^T U = K_eff``,
   computed once by scipy's ``cholesky_banded``; re-laid out row-wise by :func:`band_layout`);
4. the Newmark update of ``u, v, a`` and the finiteness check;
5. sampling of w, v, phi, their slopes and velocities at rail points.

The formulas are those of the reference path (stepper.py, which cites Newmark 1959 and the
shape functions of beams.py); only the summation order differs, so both paths agree to
round-off (tested in tests/unit/test_flexible_kernel.py). The substitution loops are compiled
with ``fastmath`` reassociation (vectorised dot products); no other fast-math flag is used, so
NaN and inf propagate and are detected.

Status codes returned by the kernels: :data:`OK`, :data:`NOT_FINITE` (the new displacement is
not finite; the state is left unchanged), :data:`OUTSIDE` (a point is outside the modelled
section), :data:`BAD_RAIL` (a rail index out of range), :data:`LATERAL_ON_VERTICAL` (a lateral
force given to a vertical-only model).
"""
from __future__ import annotations

import numpy as np
from numba import njit

OK, NOT_FINITE, OUTSIDE, BAD_RAIL, LATERAL_ON_VERTICAL = 0, 1, 2, 3, 4
#: rows of the sample array written by :func:`sample_points`
SAMPLE_ROWS = ("w", "v", "phi", "slope_w", "slope_v", "w_dot", "v_dot", "phi_dot")
N_SAMPLE = len(SAMPLE_ROWS)

_FM = {"reassoc", "contract", "nsz"}


def band_layout(cb: np.ndarray) -> tuple:
    """Upper band storage of scipy/LAPACK re-laid out for :func:`band_solve` (skyline rows).

    Parameters
    ----------
    cb : ndarray (bw + 1, n)
        Upper band storage of the Cholesky factor U (``U^T U = A``): ``cb[bw + i - j, j] =
        U[i, j]``.

    Returns
    -------
    fwd_val, fwd_ptr, fwd_start, inv_fwd, bwd_val, bwd_ptr, bwd_start, inv_bwd
        Forward rows: row j of ``U^T`` left of the diagonal in padded coordinates
        ``F[j, k] = U[j - nb + k, j]`` (k < nb; ``nb`` is bw rounded up to a multiple of 4, at
        least 4), stored from its envelope start ``fwd_start[j]`` (first possibly non-zero k,
        at most nb - 4) to k = nb - 1 as ``fwd_val[fwd_ptr[j]:fwd_ptr[j + 1]]``; ``inv_fwd``
        ``1 / U[j, j]``. Backward rows: the same for the back substitution in reversed order
        (r = n - 1 - i): ``B[r, k] = U[i, i + nb - k]``.

    Notes
    -----
    Entries with ``|U_ij| <= 1e-30 sqrt(|U_ii U_jj|)`` (fill-in of the factorisation that
    underflows to subnormal numbers, down to 1e-42 on the track matrices) are set to zero: their
    contribution is 14 orders of magnitude below round-off, and subnormal arithmetic would make
    the substitution several times slower. Storing each row from its envelope start halves the
    memory read per solve on the track matrices (the envelope is about half the band).
    """
    bw = cb.shape[0] - 1
    n = cb.shape[1]
    nb = max(4, 4 * ((bw + 3) // 4))
    d = np.abs(cb[bw])
    fwd = np.zeros((n, nb))
    bwd = np.zeros((n, nb))
    for dist in range(1, bw + 1):
        j = np.arange(dist, n)
        i = j - dist
        val = cb[bw - dist, j]                       # U[i, j], i = j - dist
        val = np.where(np.abs(val) <= 1e-30 * np.sqrt(d[i] * d[j]), 0.0, val)
        fwd[j, nb - dist] = val
        bwd[n - 1 - i, nb - dist] = val
    inv = 1.0 / cb[bw]

    def skyline(a):
        nz = np.concatenate([a[:, :nb - 4] != 0, np.ones((n, 1), bool)], axis=1)
        start = nz.argmax(axis=1).astype(np.int64)      # nb - 4 where the row is empty
        ptr = np.zeros(n + 1, np.int64)
        ptr[1:] = np.cumsum(nb - start)
        keep = np.arange(nb)[None, :] >= start[:, None]
        return np.ascontiguousarray(a[keep]), ptr, start

    fv, fp, fs = skyline(fwd)
    bv, bp, bs = skyline(bwd)
    return (fv, fp, fs, np.ascontiguousarray(inv), bv, bp, bs, np.ascontiguousarray(inv[::-1]))


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _lower_solve(val, ptr, start, inv, yp, nb):
    """In place ``yp[nb + j] <- (yp[nb + j] - sum_k F[j, k] yp[j + k]) inv[j]`` for j = 0..n-1,
    k from ``start[j]`` (skyline rows of :func:`band_layout`).

    The last 4 solved values are kept in registers, so the vectorised dot product over the
    older ones does not wait for the store of the value just computed.
    """
    n = inv.shape[0]
    r1 = r2 = r3 = r4 = 0.0
    for j in range(n):
        p0 = ptr[j]
        e = ptr[j + 1] - 4
        off = j + start[j] - p0         # yp index of val[q] is q + off
        s = 0.0
        for q in range(p0, e):
            s += val[q] * yp[q + off]
        s = s + val[e] * r4 + val[e + 1] * r3 + val[e + 2] * r2
        yj = (yp[nb + j] - s - val[e + 3] * r1) * inv[j]
        yp[nb + j] = yj
        r4 = r3
        r3 = r2
        r2 = r1
        r1 = yj


@njit(cache=True, error_model="numpy")
def band_solve(fwd_val, fwd_ptr, fwd_start, inv_fwd, bwd_val, bwd_ptr, bwd_start, inv_bwd, buf):
    """Solve ``U^T U x = b`` (:func:`band_layout`); ``buf`` (2, n + nb): b in ``buf[0, nb:]``
    on entry, x in ``buf[0, nb:]`` on return.

    Both substitutions are :func:`_lower_solve` (dot-product form); the back substitution runs
    on the reversed vector with the reversed rows.
    """
    n = inv_fwd.shape[0]
    nb = buf.shape[1] - n
    y = buf[0]
    z = buf[1]
    for k in range(nb):   # padding read by the dot products (zero, also after a NaN step)
        y[k] = 0.0
        z[k] = 0.0
    _lower_solve(fwd_val, fwd_ptr, fwd_start, inv_fwd, y, nb)
    for r in range(n):
        z[nb + r] = y[nb + n - 1 - r]
    _lower_solve(bwd_val, bwd_ptr, bwd_start, inv_bwd, z, nb)
    for r in range(n):
        y[nb + n - 1 - r] = z[nb + r]


@njit(cache=True, error_model="numpy")
def _element(x, x0, inv_len, ne):
    """Element index and local coordinate xi in [0, 1] of abscissa x; e = -1 if outside."""
    s = (x - x0) * inv_len
    if not (s >= -1e-9 and s <= ne + 1e-9):
        return -1, 0.0
    e = int(s)
    if e > ne - 1:
        e = ne - 1
    return e, s - e


@njit(cache=True, error_model="numpy")
def scatter_loads(idx_w, idx_v, idx_phi, coef, x0, inv_len, head_height,
                  rail, x, offset, fy, fz, f):
    """Add the work-equivalent nodal loads of rail point forces to ``f`` [N, N m].

    Parameters
    ----------
    idx_w, idx_v : int64 (n_rails, ne, 4)
        DOF indices [w_i, rw_i, w_j, rw_j] (vertical) and [v_i, rv_i, v_j, rv_j] of each element;
        ``idx_v`` of shape (0, 0, 4) for vertical-only models.
    idx_phi : int64 (n_rails, ne, 2)
        Torsion DOFs of each element (linear shape functions).
    coef : float (4, 4, 4)
        Polynomial coefficients in xi of N_w, dN_w/dx, N_v, dN_v/dx: ``N(xi) = [1, xi, xi^2,
        xi^3] @ coef[q]`` [-], [1/m].
    x0, inv_len : float
        Abscissa of the first node [m], 1 / element length [1/m].
    head_height : float
        Lever arm of the lateral force about the torsion centre [m].
    rail, x, offset, fy, fz : arrays (n_loads,)
        Rail index, abscissa [m], lateral offset of the vertical force [m], lateral and vertical
        force [N].
    f : float (n_dofs,)
        Load vector, added to.

    Returns
    -------
    int
        Status code (OK, OUTSIDE, BAD_RAIL, LATERAL_ON_VERTICAL); f is unchanged unless OK.
    """
    n_rails, ne = idx_w.shape[0], idx_w.shape[1]
    lateral = idx_v.shape[0] > 0
    npt = x.shape[0]
    for p in range(npt):
        if rail[p] < 0 or rail[p] >= n_rails:
            return BAD_RAIL
        e, xi = _element(x[p], x0, inv_len, ne)
        if e < 0:
            return OUTSIDE
        if not lateral and fy[p] != 0.0:
            return LATERAL_ON_VERTICAL
    for p in range(npt):
        r = rail[p]
        e, xi = _element(x[p], x0, inv_len, ne)
        x2 = xi * xi
        x3 = x2 * xi
        for k in range(4):
            nw = coef[0, 0, k] + xi * coef[0, 1, k] + x2 * coef[0, 2, k] + x3 * coef[0, 3, k]
            f[idx_w[r, e, k]] += nw * fz[p]
        if lateral:
            for k in range(4):
                nv = coef[2, 0, k] + xi * coef[2, 1, k] + x2 * coef[2, 2, k] + x3 * coef[2, 3, k]
                f[idx_v[r, e, k]] += nv * fy[p]
            torque = offset[p] * fz[p] - head_height * fy[p]
            f[idx_phi[r, e, 0]] += (1.0 - xi) * torque
            f[idx_phi[r, e, 1]] += xi * torque
    return OK


@njit(cache=True, error_model="numpy")
def sample_points(idx_w, idx_v, idx_phi, coef, x0, inv_len, u, v, rail, x, out):
    """Rail motion at points: ``out[:, p]`` = w, v, phi, slope_w, slope_v, w_dot, v_dot, phi_dot.

    Parameters as :func:`scatter_loads`; ``u``, ``v`` displacement and velocity DOF vectors
    [m, rad], [m/s, rad/s]; ``out`` float (8, n_points) [m, m, rad, -, -, m/s, m/s, rad/s]
    (lateral rows zero for vertical-only models). Returns the status code.
    """
    n_rails, ne = idx_w.shape[0], idx_w.shape[1]
    lateral = idx_v.shape[0] > 0
    for p in range(x.shape[0]):
        r = rail[p]
        if r < 0 or r >= n_rails:
            return BAD_RAIL
        e, xi = _element(x[p], x0, inv_len, ne)
        if e < 0:
            return OUTSIDE
        x2 = xi * xi
        x3 = x2 * xi
        w = sw = wd = 0.0
        for k in range(4):
            i = idx_w[r, e, k]
            nw = coef[0, 0, k] + xi * coef[0, 1, k] + x2 * coef[0, 2, k] + x3 * coef[0, 3, k]
            dn = coef[1, 0, k] + xi * coef[1, 1, k] + x2 * coef[1, 2, k] + x3 * coef[1, 3, k]
            w += u[i] * nw
            sw += u[i] * dn
            wd += v[i] * nw
        out[0, p] = w
        out[3, p] = sw
        out[5, p] = wd
        if lateral:
            lv = sv = vd = 0.0
            for k in range(4):
                i = idx_v[r, e, k]
                nv = coef[2, 0, k] + xi * coef[2, 1, k] + x2 * coef[2, 2, k] + x3 * coef[2, 3, k]
                dn = coef[3, 0, k] + xi * coef[3, 1, k] + x2 * coef[3, 2, k] + x3 * coef[3, 3, k]
                lv += u[i] * nv
                sv += u[i] * dn
                vd += v[i] * nv
            i0, i1 = idx_phi[r, e, 0], idx_phi[r, e, 1]
            out[1, p] = lv
            out[4, p] = sv
            out[6, p] = vd
            out[2, p] = u[i0] * (1.0 - xi) + u[i1] * xi
            out[7, p] = v[i0] * (1.0 - xi) + v[i1] * xi
        else:
            out[1, p] = out[2, p] = out[4, p] = out[6, p] = out[7, p] = 0.0
    return OK


def permuted_union_csr(M, C, perm):
    """M and C in the factor ordering, on the union of their sparsity patterns.

    Parameters
    ----------
    M, C : scipy.sparse matrix (n, n)
        Mass [kg] and damping [N s/m].
    perm : ndarray of int (n,)
        Factor ordering (row k of the factored system is DOF ``perm[k]``).

    Returns
    -------
    ptr, idx : ndarray of int64
        CSR structure of ``P^T (|M| + |C|) P`` (rows and columns in factor order).
    m_val, c_val : ndarray
        Values of M and C on that structure (zero where one of them has no entry) [kg], [N s/m].

    Notes
    -----
    In factor order the rows and the vector entries they read are contiguous (reverse
    Cuthill–McKee keeps the band narrow), and one pass reads both matrices.
    """
    import scipy.sparse as sp

    Mp = sp.csr_matrix(M)[perm][:, perm]
    Cp = sp.csr_matrix(C)[perm][:, perm]
    pattern = (abs(Mp) + abs(Cp)).tocsr()
    pattern.sort_indices()
    n = M.shape[0]
    rows = np.repeat(np.arange(n), np.diff(pattern.indptr))
    m_val = np.asarray(Mp[rows, pattern.indices]).ravel()
    c_val = np.asarray(Cp[rows, pattern.indices]).ravel()
    return (np.ascontiguousarray(pattern.indptr, np.int64), np.ascontiguousarray(pattern.indices, np.int64),
            np.ascontiguousarray(m_val, float), np.ascontiguousarray(c_val, float))


@njit(cache=True, error_model="numpy", inline="always")
def _newmark_rhs(ptr, idx, m_val, c_val, perm, coefs, x, work, f, with_f, y, nb):
    """Newmark right-hand side in factor order into ``y[nb:]``: ``f + M (a0 u + a2 v + a3 a) +
    C (a1 u + a4 v + a5 a)`` (without ``f`` unless ``with_f``); ``work`` (2, n) scratch."""
    n = perm.shape[0]
    a0, a1, a2, a3, a4, a5 = coefs[0], coefs[1], coefs[2], coefs[3], coefs[4], coefs[5]
    P = work[0]
    Q = work[1]
    for k in range(n):
        i = perm[k]
        ui, vi, ai = x[i], x[n + i], x[2 * n + i]
        P[k] = a0 * ui + a2 * vi + a3 * ai
        Q[k] = a1 * ui + a4 * vi + a5 * ai
    for k in range(n):
        sm = 0.0
        sc = 0.0
        for q in range(ptr[k], ptr[k + 1]):
            j = idx[q]
            sm += m_val[q] * P[j]
            sc += c_val[q] * Q[j]
        if with_f:
            y[nb + k] = f[perm[k]] + sm + sc
        else:
            y[nb + k] = sm + sc


@njit(cache=True, error_model="numpy")
def newmark_step(f, ptr, idx, m_val, c_val, perm, fv, fp, fs, fi, bv, bp, bs, bi, coefs, x, work, buf):
    """One average-acceleration Newmark step with the load vector f [N] (state x = [u, v, a]).

    Parameters
    ----------
    f : float (n,)
        Load at the end of the step [N, N m].
    ptr, idx, m_val, c_val : M [kg] and C [N s/m] in factor order (:func:`permuted_union_csr`).
    perm : int64 (n,)
        Factor ordering: row k of the factored system is DOF ``perm[k]``.
    fv, fp, fs, fi, bv, bp, bs, bi : banded factor of ``K + a1 C + a0 M`` (:func:`band_layout`).
    coefs : float (8,)
        a0, a1, a2, a3, a4, a5 [1/s^2, 1/s, 1/s, -, -, s], dt [s], gamma [-].
    x : float (3n,)
        State [u, v, a] in DOF order, updated in place unless the result is not finite.
    work : float (2, n)
        Scratch.
    buf : float (2, n + nb)
        Scratch of :func:`band_solve`.

    Returns
    -------
    int
        OK or NOT_FINITE.
    """
    n = perm.shape[0]
    nb = buf.shape[1] - n
    a0, a1, a2, a3, a4, a5, dt, g = (coefs[0], coefs[1], coefs[2], coefs[3], coefs[4],
                                     coefs[5], coefs[6], coefs[7])
    y = buf[0]
    _newmark_rhs(ptr, idx, m_val, c_val, perm, coefs, x, work, f, True, y, nb)
    band_solve(fv, fp, fs, fi, bv, bp, bs, bi, buf)
    total = 0.0
    for k in range(n):
        total += y[nb + k]
    if not np.isfinite(total):
        return NOT_FINITE
    for k in range(n):
        i = perm[k]
        un = y[nb + k]
        ui, vi, ai = x[i], x[n + i], x[2 * n + i]
        an = a0 * (un - ui) - a2 * vi - a3 * ai
        x[n + i] = vi + dt * ((1.0 - g) * ai + g * an)
        x[2 * n + i] = an
        x[i] = un
    return OK


@njit(cache=True, error_model="numpy")
def newmark_point_step(f, ptr, idx, m_val, c_val, perm, fv, fp, fs, fi, bv, bp, bs, bi, coefs, x,
                       work, buf, idx_w, idx_v, idx_phi, coef, geo, rail, xl, offset, fy, fz, out):
    """Scatter of rail point loads, Newmark step and sampling at the load points, in one call.

    ``f`` (n,) is overwritten with the load vector; ``geo`` = (x0 [m], 1/element length [1/m],
    head height [m]); ``out`` (8, n_loads) receives the rail motion at the load points after
    the step (as :func:`sample_points`). Other parameters as :func:`newmark_step` and
    :func:`scatter_loads`. Returns the status code; the state is unchanged unless OK.
    """
    n = perm.shape[0]
    for i in range(n):
        f[i] = 0.0
    st = scatter_loads(idx_w, idx_v, idx_phi, coef, geo[0], geo[1], geo[2], rail, xl, offset, fy, fz, f)
    if st != OK:
        return st
    st = newmark_step(f, ptr, idx, m_val, c_val, perm, fv, fp, fs, fi, bv, bp, bs, bi, coefs, x,
                      work, buf)
    if st != OK:
        return st
    return sample_points(idx_w, idx_v, idx_phi, coef, geo[0], geo[1], x[:n], x[n:2 * n], rail, xl, out)


# ---------------------------------------------------------------- implicit rail side
#: DOF slots of one element in a block of :func:`local_response` (per rail: w, rw, w, rw,
#: v, rv, v, rv, phi, phi; rail 1 follows rail 0)
BLOCK = 20


@njit(cache=True, error_model="numpy")
def scatter_generalized(idx_w, idx_v, idx_phi, coef, x0, inv_len, rail, x, g, scale, f):
    """Add ``scale`` times the nodal loads of generalised rail point loads ``g`` to ``f``.

    ``g`` (3, n_loads): lateral force [N], vertical force [N] and torque about the rail axis
    [N m] (the conjugates of v, w, phi at the point); other parameters as
    :func:`scatter_loads` (points already checked by the caller).
    """
    ne = idx_w.shape[1]
    lateral = idx_v.shape[0] > 0
    for p in range(x.shape[0]):
        r = rail[p]
        e, xi = _element(x[p], x0, inv_len, ne)
        x2 = xi * xi
        x3 = x2 * xi
        for k in range(4):
            nw = coef[0, 0, k] + xi * coef[0, 1, k] + x2 * coef[0, 2, k] + x3 * coef[0, 3, k]
            f[idx_w[r, e, k]] += scale * nw * g[1, p]
        if lateral:
            for k in range(4):
                nv = coef[2, 0, k] + xi * coef[2, 1, k] + x2 * coef[2, 2, k] + x3 * coef[2, 3, k]
                f[idx_v[r, e, k]] += scale * nv * g[0, p]
            f[idx_phi[r, e, 0]] += scale * (1.0 - xi) * g[2, p]
            f[idx_phi[r, e, 1]] += scale * xi * g[2, p]


@njit(cache=True, error_model="numpy")
def _point_rows(coef, lateral, r, xi, B, row):
    """Rows ``row..row+2`` (v, w, phi at the point) of B over the 20 block slots."""
    x2 = xi * xi
    x3 = x2 * xi
    c0 = 10 * r
    for q in range(BLOCK):
        B[row, q] = 0.0
        B[row + 1, q] = 0.0
        B[row + 2, q] = 0.0
    for k in range(4):
        B[row + 1, c0 + k] = coef[0, 0, k] + xi * coef[0, 1, k] + x2 * coef[0, 2, k] + x3 * coef[0, 3, k]
        if lateral:
            B[row, c0 + 4 + k] = coef[2, 0, k] + xi * coef[2, 1, k] + x2 * coef[2, 2, k] + x3 * coef[2, 3, k]
    if lateral:
        B[row + 2, c0 + 8] = 1.0 - xi
        B[row + 2, c0 + 9] = xi


@njit(cache=True, error_model="numpy")
def _solve_small(A, b, m):
    """In place Gaussian elimination with partial pivoting of the leading m x m system;
    solution in b. Returns False if singular."""
    for c in range(m):
        piv = c
        big = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                piv = r
        if not big > 0.0:
            return False
        if piv != c:
            for q in range(m):
                t = A[c, q]
                A[c, q] = A[piv, q]
                A[piv, q] = t
            t = b[c]
            b[c] = b[piv]
            b[piv] = t
        for r in range(c + 1, m):
            fac = A[r, c] / A[c, c]
            if fac != 0.0:
                for q in range(c, m):
                    A[r, q] -= fac * A[c, q]
                b[r] -= fac * b[c]
    for c in range(m - 1, -1, -1):
        s = b[c]
        for q in range(c + 1, m):
            s -= A[c, q] * b[q]
        b[c] = s / A[c, c]
    return True


@njit(cache=True, error_model="numpy")
def free_step(ptr, idx, m_val, c_val, perm, fv, fp, fs, fi, bv, bp, bs, bi, coefs, x, work, buf, uf):
    """Displacement ``uf`` [m, rad] at the end of a Newmark step without loads (state unchanged).

    ``K_eff uf = M (a0 u + a2 v + a3 a) + C (a1 u + a4 v + a5 a)``; parameters as
    :func:`newmark_step`. The step with loads f is ``uf + K_eff^-1 f`` (the track is linear),
    which :func:`loaded_update` completes. Returns OK or NOT_FINITE.
    """
    n = perm.shape[0]
    nb = buf.shape[1] - n
    y = buf[0]
    _newmark_rhs(ptr, idx, m_val, c_val, perm, coefs, x, work, uf, False, y, nb)
    band_solve(fv, fp, fs, fi, bv, bp, bs, bi, buf)
    total = 0.0
    for k in range(n):
        v = y[nb + k]
        total += v
        uf[perm[k]] = v
    if not np.isfinite(total):
        return NOT_FINITE
    return OK


@njit(cache=True, error_model="numpy")
def local_response(idx_w, idx_v, idx_phi, coef, geo, rail, xl, uf, flex, gen, kc, r_lin, r_out, load_out):
    """Rail motion under point loads linearised in it, at the end of a step, from local data only.

    The load on the rail at point p is ``gen_p - kc_p (r_p - r_lin_p)`` (generalised: lateral
    force [N], vertical force [N], torque about the rail axis [N m]; ``kc`` (n, 3, 3) [N/m,
    N/rad, N m/rad]; ``r = (v, w, phi)`` [m, m, rad]). With the unloaded end-of-step
    displacement ``uf`` (:func:`free_step`) the motion is ``r = B uf + D (g - kc r)``, ``g =
    gen + kc r_lin``, so per group of points in one element (the two wheels of a wheelset, or
    one point) ``(I + D kc) r = B uf + D g`` with ``D = B F[e] B^T`` (``flex`` (ne, 20, 20),
    :meth:`NewmarkStepper.element_flexibility`); groups farther apart are not coupled within
    one step. Writes ``r_out`` (3, n) and the load ``load_out`` (3, n) = ``g - kc r``. Returns
    the status code (OUTSIDE, BAD_RAIL, NOT_FINITE for a singular system).
    """
    x0, inv_len = geo[0], geo[1]
    n_rails, ne = idx_w.shape[0], idx_w.shape[1]
    lateral = idx_v.shape[0] > 0
    npt = xl.shape[0]
    for p in range(npt):
        if rail[p] < 0 or rail[p] >= n_rails or rail[p] > 1:
            return BAD_RAIL
        e, xi = _element(xl[p], x0, inv_len, ne)
        if e < 0:
            return OUTSIDE
    B = np.zeros((6, BLOCK))
    BF = np.zeros((6, BLOCK))
    D = np.zeros((6, 6))
    A = np.zeros((6, 6))
    rhs = np.zeros(6)
    g = np.zeros(6)
    p = 0
    while p < npt:
        m = 2 if (p + 1 < npt and rail[p] == 0 and rail[p + 1] == 1 and xl[p] == xl[p + 1]) else 1
        e, xi = _element(xl[p], x0, inv_len, ne)
        mm = 3 * m
        for j in range(m):
            _point_rows(coef, lateral, rail[p + j], xi, B, 3 * j)
        # B uf from the element's DOFs
        for j in range(m):
            r = rail[p + j]
            for a in range(3):
                s = 0.0
                for t in range(10):
                    bt = B[3 * j + a, 10 * r + t]
                    if bt != 0.0:
                        if t < 4:
                            dof = idx_w[r, e, t]
                        elif t < 8:
                            dof = idx_v[r, e, t - 4]
                        else:
                            dof = idx_phi[r, e, t - 8]
                        s += bt * uf[dof]
                rhs[3 * j + a] = s
        for rr in range(mm):
            for q in range(BLOCK):
                s = 0.0
                for t in range(BLOCK):
                    s += B[rr, t] * flex[e, t, q]
                BF[rr, q] = s
        for rr in range(mm):
            for c in range(mm):
                s = 0.0
                for t in range(BLOCK):
                    s += BF[rr, t] * B[c, t]
                D[rr, c] = s
        for j in range(m):
            pj = p + j
            for a in range(3):
                s = gen[a, pj]
                for b in range(3):
                    s += kc[pj, a, b] * r_lin[b, pj]
                g[3 * j + a] = s
        # A = I + D kc, rhs = B uf + D g
        for rr in range(mm):
            s = rhs[rr]
            for c in range(mm):
                s += D[rr, c] * g[c]
            rhs[rr] = s
            for c in range(mm):
                A[rr, c] = 1.0 if rr == c else 0.0
        for j in range(m):
            pj = p + j
            for b in range(3):
                for rr in range(mm):
                    s = 0.0
                    for a in range(3):
                        s += D[rr, 3 * j + a] * kc[pj, a, b]
                    A[rr, 3 * j + b] += s
        if not _solve_small(A, rhs, mm):
            return NOT_FINITE
        for j in range(m):
            pj = p + j
            for a in range(3):
                r_out[a, pj] = rhs[3 * j + a]
            for a in range(3):
                s = g[3 * j + a]
                for b in range(3):
                    s -= kc[pj, a, b] * rhs[3 * j + b]
                load_out[a, pj] = s
        p += m
    return OK


@njit(cache=True, error_model="numpy")
def loaded_update(f, coefs, x, uf, g_col, g_ptr, g_idx, g_val, idx_w, idx_v, idx_phi, coef, geo,
                  rail, xl, load, out):
    """Complete the Newmark step of :func:`free_step` with generalised point loads ``load``
    (3, n) [N, N, N m]: ``u = uf + K_eff^-1 B^T load`` from the truncated columns of
    ``K_eff^-1`` at the rail DOFs (``g_col`` DOF -> column or -1, CSR ``g_ptr, g_idx, g_val``
    [m/N, ...]), then v, a (Newmark) and the rail motion at the points into ``out`` (8, n)
    (:func:`sample_points`). ``f`` (n_dofs,) scratch. Returns the status code."""
    n = uf.shape[0]
    a0, a2, a3, dt, g = coefs[0], coefs[2], coefs[3], coefs[6], coefs[7]
    for i in range(n):
        f[i] = 0.0
    scatter_generalized(idx_w, idx_v, idx_phi, coef, geo[0], geo[1], rail, xl, load, 1.0, f)
    un = work_u = uf.copy()
    ne = idx_w.shape[1]
    lateral = idx_v.shape[0] > 0
    # the nodal loads are on the loaded elements' DOFs only: visit those (once each)
    for p in range(xl.shape[0]):
        r = rail[p]
        e, xi = _element(xl[p], geo[0], geo[1], ne)
        for t in range(10):
            if t < 4:
                d = idx_w[r, e, t]
            elif not lateral:
                break
            elif t < 8:
                d = idx_v[r, e, t - 4]
            else:
                d = idx_phi[r, e, t - 8]
            fd = f[d]
            if fd == 0.0:
                continue
            f[d] = 0.0                      # each DOF's load once
            c = g_col[d]
            for q in range(g_ptr[c], g_ptr[c + 1]):
                work_u[g_idx[q]] += fd * g_val[q]
    total = 0.0
    for i in range(n):
        total += un[i]
    if not np.isfinite(total):
        return NOT_FINITE
    for i in range(n):
        ui, vi, ai = x[i], x[n + i], x[2 * n + i]
        an = a0 * (un[i] - ui) - a2 * vi - a3 * ai
        x[n + i] = vi + dt * ((1.0 - g) * ai + g * an)
        x[2 * n + i] = an
        x[i] = un[i]
    return sample_points(idx_w, idx_v, idx_phi, coef, geo[0], geo[1], x[:n], x[n:2 * n], rail, xl, out)
