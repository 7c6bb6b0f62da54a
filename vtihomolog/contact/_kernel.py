"""Fused numba kernel of the wheel-rail contact step (all wheels of all wheelsets at once).

This is the fast path of :class:`vtihomolog.contact.wheel_rail.WheelRailContact`
(``ContactSettings.kernel = Kernel.NUMBA``). It performs, in one compiled call, exactly the
operations of the numpy reference path of that class, which chains the validated pure functions
of :mod:`vtihomolog.contact` (geometry, hertz, creepage, creep, kalker); the tests check that both
paths agree. Differences that are not rounding:

* Hertz coefficients m, n, r come from a table of the exact elliptic-integral solution
  (:func:`vtihomolog.contact.hertz.hertz_shape`) against ``ln(rho)``, ``rho`` the curvature ratio,
  interpolated linearly in ``ln m``, ``ln n``, ``ln r`` (the accelerator allowed by issue 3; its
  error against the exact solution is tested, see :func:`hertz_table` in ``wheel_rail``);
* everything else (contact search of :func:`vtihomolog.contact.geometry.contact_search`, Kalker
  coefficient interpolation, Polach / Kalker + Shen-Hedrick-Elkins / Kalker linear laws,
  creepages) is the same formula, evaluated point by point.

All references are in the modules whose formulas are reproduced here; this module holds no new
physics. numba is imported lazily by ``wheel_rail`` so the package imports without it.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

_OFF_RAIL = -1.0
LAW_POLACH, LAW_KALKER_SHE, LAW_KALKER_LINEAR = 0, 1, 2


@njit(cache=True, error_model="numpy")
def _locate(nodes, s, hint):
    n = nodes.size
    i = hint
    if i < 0 or i > n - 2:
        i = 0
    if nodes[i] <= s < nodes[i + 1]:
        return i
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if nodes[mid] <= s:
            lo = mid
        else:
            hi = mid
    return min(lo, n - 2)


@njit(cache=True, error_model="numpy")
def track_eval(nodes, coef, inv_h, s, hint, out):
    """Track table at s: out = (x, y, z, heading, curvature, cant, gradient); returns the cell."""
    i = _locate(nodes, s, hint)
    t = (s - nodes[i]) * inv_h[i]
    for k in range(7):
        out[k] = ((coef[i, 3, k] * t + coef[i, 2, k]) * t + coef[i, 1, k]) * t + coef[i, 0, k]
    return i


@njit(cache=True, error_model="numpy")
def track_rotation(heading, cant, gradient, e, R):
    """R = Rz(heading) Ry(-pitch) Rx(phi), phi = -asin(cant/e) (TrackFrame.rotation)."""
    cps, sps = math.cos(heading), math.sin(heading)
    th = math.atan(gradient)
    cth, sth = math.cos(th), math.sin(th)
    ph = -math.asin(cant / e)
    cph, sph = math.cos(ph), math.sin(ph)
    R[0, 0] = cps * cth
    R[1, 0] = sps * cth
    R[2, 0] = sth
    R[0, 1] = -sps * cph - cps * sth * sph
    R[1, 1] = cps * cph - sps * sth * sph
    R[2, 1] = cth * sph
    R[0, 2] = sps * sph - cps * sth * cph
    R[1, 2] = -cps * sph - sps * sth * cph
    R[2, 2] = cth * cph


@njit(cache=True, error_model="numpy")
def _kalker(ab, kln, kcoef, lw, out):
    """Kalker C11, C22, C23, C33 at a/b (kalker_coefficients with nu fixed: weights lw)."""
    x = math.log(min(max(ab, 0.1), 10.0))
    n = kln.size
    i = 0
    while i < n - 2 and kln[i + 1] <= x:
        i += 1
    w = (x - kln[i]) / (kln[i + 1] - kln[i])
    for k in range(4):
        inv = 0.0
        for j in range(3):
            c = (1.0 - w) * kcoef[i, j, k] + w * kcoef[i + 1, j, k]
            inv += lw[j] / c
        out[k] = 1.0 / inv


@njit(cache=True, error_model="numpy", fastmath=True)
def _search(wu, wz, wdz, wddz, wz_min, split, min_sep, y0p, rstep, zp, dzp, ddzp, ry0, rz, rdz, rddz,
            ay, az, ph, ps, r0, u0, ry, rzo, rr, g, res, fq):
    """contact_search for one wheel; res[slot, :] = (found, pen, gstar, angle, r, u, yq, y, z, x,
    kw_lat, kw_lon, kr_lat); ``g``, ``fq`` (M,) scratch."""
    M = wu.size
    cph, sph, cps, sps = math.cos(ph), math.sin(ph), math.cos(ps), math.sin(ps)
    ex, ey, ez = -sps * cph, cps * cph, sph
    ax_, ay_, az_ = ez * ex, ez * ey, ez * ez - 1.0
    na = math.sqrt(ax_ * ax_ + ay_ * ay_ + az_ * az_)
    ax_, ay_, az_ = ax_ / na, ay_ / na, az_ / na
    bx, by, bz = ey * az_ - ez * ay_, ez * ax_ - ex * az_, ex * ay_ - ey * ax_
    cr, sr = math.cos(rr), math.sin(rr)
    oy, oz = ay - ry, az - rzo
    Y0, Z0 = cr * oy + sr * oz, -sr * oy + cr * oz
    EY, EZ = cr * ey + sr * ez, -sr * ey + cr * ez
    AY, AZ = cr * ay_ + sr * az_, -sr * ay_ + cr * az_
    BY, BZ = cr * by + sr * bz, -sr * by + cr * bz
    Rab = math.hypot(ax_, bx)
    ca, sa = ax_ / Rab, bx / Rab
    sig = -1.0 if sa > 0.0 else 1.0
    exr = ex / Rab
    Kp = zp.size
    inv_step = 1.0 / rstep
    # window of wheel points whose contact-locus point can lie on the rail grid: yq is
    # Y0 + (u0 + u) EY plus a term bounded by (r0 - z) |(AY, BY)|; points outside it have
    # g = -1 - zq < -0.5 (off the rail), which can be neither a contact nor a neighbour that
    # changes a local-maximum test of an on-rail point, so they are skipped (same result)
    K = rz.size
    bound = (r0 - wz_min) * math.hypot(AY, BY) + 3.0 * rstep
    wstep = wu[1] - wu[0]
    ylo = ry0 - bound
    yhi = ry0 + (K - 1) * rstep + bound
    if EY > 0.0:
        ulo = (ylo - Y0) / EY - u0
        uhi = (yhi - Y0) / EY - u0
        klo = max(int(math.floor((ulo - wu[0]) / wstep)) - 2, 0)
        khi = min(int(math.ceil((uhi - wu[0]) / wstep)) + 2, M - 1)
    else:
        klo, khi = 0, M - 1
    if klo > khi:
        for k in range(M):
            g[k] = -1e300
    else:
        # outside the window only its two neighbours are read (local-maximum tests, refinement)
        if klo > 0:
            g[klo - 1] = -1e300
        if khi < M - 1:
            g[khi + 1] = -1e300
    k1 = klo
    g1 = -1e300
    # two passes: the contact locus (no table look-up, so the loop vectorises) into fq and g,
    # then the rail table at the locus
    for k in range(klo, khi + 1):
        cb = min(max(-wdz[k] * exr, -1.0), 1.0)
        sb = math.sqrt(1.0 - cb * cb)
        ct = ca * cb - sig * sa * sb
        st = sa * cb + sig * ca * sb
        rad = r0 - wz[k]
        sax = u0 + wu[k]
        yq = Y0 + sax * EY + rad * (ct * AY + st * BY)
        g[k] = Z0 + sax * EZ + rad * (ct * AZ + st * BZ)
        fq[k] = (yq - y0p) * inv_step
    for k in range(klo, khi + 1):
        f = fq[k]
        j = int(f + 0.5)
        j = min(max(j, 0), Kp - 1)
        h = (f - j) * rstep
        g[k] = zp[j] + h * (dzp[j] + 0.5 * h * ddzp[j]) - g[k]
    # global maximum in a separate pass (keeps the evaluation loop free of loop-carried state)
    for k in range(klo, khi + 1):
        if g[k] > g1:
            g1, k1 = g[k], k
    # local maxima (interior, on the rail); first point = global maximum if it is one; second =
    # best other local maximum at least min_sep away on the wheel (geometry.contact_search)
    ok1 = 0 < k1 < M - 1 and g[k1] >= g[k1 - 1] and g[k1] > g[k1 + 1] and g[k1] > 0.5 * _OFF_RAIL
    k2 = 0
    g2 = -1e300
    for k in range(max(klo, 1), min(khi + 1, M - 1)):
        gk = g[k]
        if gk >= g[k - 1] and gk > g[k + 1] and gk > 0.5 * _OFF_RAIL \
                and abs(wu[k] - wu[k1]) >= min_sep and gk > g2:
            g2, k2 = gk, k
    ok2 = g2 > -1e299
    two = ok1 and ok2
    kp1 = k1 if ok1 else k2
    okp = ok1 or ok2
    one_is_tread = wu[kp1] >= split
    k1_field = wu[k1] > wu[k2]
    if two:
        kt = k1 if k1_field else k2
        kf = k2 if k1_field else k1
    else:
        kt = kf = kp1
    ft = two or (okp and one_is_tread)
    ff = two or (okp and not one_is_tread)
    # lowest interpenetration between the two points (geometry.shared_overlap_split)
    g_s = -1e300
    if two:
        g_s = 1e300
        for k in range(min(kt, kf), max(kt, kf) + 1):
            if g[k] < g_s:
                g_s = g[k]
    cosd = np.zeros(2)
    for slot in range(2):
        for q in range(res.shape[1]):
            res[slot, q] = 0.0
        if slot == 0:
            ks = kt
            found = ft
        else:
            ks = kf
            found = ff
        if not found:
            # geometry of an unfound slot is not used (the numpy path masks it)
            continue
        km = min(max(ks - 1, 0), M - 1)
        kp = min(max(ks + 1, 0), M - 1)
        g0, gm, gp = g[ks], g[km], g[kp]
        den = gm - 2.0 * g0 + gp
        t = 0.5 * (gm - gp) / den if den < 0.0 else 0.0
        t = min(max(t, -0.5), 0.5)
        gstar = g0 - 0.25 * (gm - gp) * t
        k2 = kp if t >= 0.0 else km
        w = abs(t)
        u_c = (1.0 - w) * wu[ks] + w * wu[k2]
        dzw = (1.0 - w) * wdz[ks] + w * wdz[k2]
        ddzw = (1.0 - w) * wddz[ks] + w * wddz[k2]
        r_c = r0 - ((1.0 - w) * wz[ks] + w * wz[k2])
        # slice quantities at ks and k2 (recomputed, as stored by the numpy search)
        yqv = 0.0
        ctv = 0.0
        stv = 0.0
        for q2 in range(2):
            kk = ks if q2 == 0 else k2
            ww = 1.0 - w if q2 == 0 else w
            cb = min(max(-wdz[kk] * exr, -1.0), 1.0)
            sb = math.sqrt(1.0 - cb * cb)
            ct = ca * cb - sig * sa * sb
            st = sa * cb + sig * ca * sb
            rad = r0 - wz[kk]
            sax = u0 + wu[kk]
            yqv += ww * (Y0 + sax * EY + rad * (ct * AY + st * BY))
            ctv += ww * ct
            stv += ww * st
        s_c = u0 + u_c
        y_c = ay + s_c * ey + r_c * (ctv * ay_ + stv * by)
        z_c = az + s_c * ez + r_c * (ctv * az_ + stv * bz)
        x_c = s_c * ex + r_c * (ctv * ax_ + stv * bx)
        fr = min(max((yqv - ry0) / rstep, 0.0), K - 1.0)
        jr = int(np.rint(fr))
        jr = min(max(jr, 0), K - 1)
        hr = (fr - jr) * rstep
        dzr = rdz[jr] + hr * rddz[jr]
        ddzr = rddz[jr]
        delta_r = math.atan(dzr)
        res[slot, 0] = 1.0
        cosd[slot] = math.cos(delta_r)
        res[slot, 1] = gstar * cosd[slot]
        res[slot, 2] = gstar
        res[slot, 3] = delta_r + rr
        res[slot, 4] = r_c
        res[slot, 5] = u_c
        res[slot, 6] = yqv
        res[slot, 7] = y_c
        res[slot, 8] = z_c
        res[slot, 9] = x_c
        res[slot, 10] = ddzw / (1.0 + dzw * dzw) ** 1.5
        res[slot, 11] = math.cos(math.atan(dzw)) / r_c
        res[slot, 12] = -ddzr / (1.0 + dzr * dzr) ** 1.5
    if two and g_s > 0.0:
        # connected interpenetration: split the shared layer (geometry.shared_overlap_split)
        p0 = max(res[0, 2] - g_s, 0.0)
        p1 = max(res[1, 2] - g_s, 0.0)
        tot = p0 + p1
        w0 = p1 / tot if tot > 0.0 else 0.5
        res[0, 1] = (res[0, 2] - g_s * w0) * cosd[0]
        res[1, 1] = (res[1, 2] - g_s * (1.0 - w0)) * cosd[1]


@njit(cache=True, error_model="numpy")
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, error_model="numpy")
def contact_step(
        # track table and placement
        nodes, coef, inv_h, cant_base, origin, Rg, hint,
        # irregularities
        has_irr, irr_data, irr_s0, irr_inv,
        # profiles
        wu, wz, wdz, wddz, wz_min, split, min_sep, y0p, rstep, zp, dzp, ddzp, ry0, rz, rdz, rddz,
        r0, tape, rail_origin_y, rail_top_z,
        # hertz table, kalker table
        h_inv, h_tab, e_star, k_min, kln, kcoef, lw,
        # law and parameters
        law, k_a, k_s, mu0, a_ratio, b_decay, mu_const, G, c_n, v_min,
        # state (engine frame), gathered per wheelset
        P_e, R_e, V_e, W_e,
        # rail state, per wheel (W, 2), track frame
        r_dy, r_dz, r_roll, r_vy, r_vz, r_vroll,
        # in/out
        s, n_newton,
        # outputs
        o_ws, o_pt, o_pvec, F_out, T_out):
    """One contact step for W wheelsets; see WheelRailContact for the meaning of the outputs.

    o_ws (W, 12): s, y, z, roll, yaw, V_ref, curvature, cant_angle, irr dzL, dzR, dyL, dyR
    o_pt (W, 2, 2, 24): per point, columns of wheel_rail.PT_COLUMNS
    o_pvec (W, 2, 2, 4, 3): contact point (global), force on rail (global), moment on rail
        (global), force on rail (track axes)
    Returns a status code: 0 ok, 1 s outside track, 2 s outside irregularities.
    """
    W = P_e.shape[0]
    M = wu.size
    g = np.empty(M)
    fq = np.empty(M)
    res = np.empty((2, 13))
    tr = np.empty(7)
    Rt = np.empty((3, 3))
    P = np.empty(3)
    V = np.empty(3)
    Om = np.empty(3)
    Rw = np.empty((3, 3))
    rvec = np.empty(3)
    om_ns = np.empty(3)
    wv = np.empty(3)
    tmp = np.empty(3)
    fw = np.empty(3)
    kal = np.empty(4)
    L = nodes[nodes.size - 1]
    status = 0
    nh = h_tab.shape[0]
    for i in range(W):
        F_out[i, 0] = F_out[i, 1] = F_out[i, 2] = 0.0
        T_out[i, 0] = T_out[i, 1] = T_out[i, 2] = 0.0
        # --- global (alignment) frame state
        for a in range(3):
            P[a] = origin[a]
            V[a] = 0.0
            Om[a] = 0.0
            for b in range(3):
                P[a] += Rg[a, b] * P_e[i, b]
                V[a] += Rg[a, b] * V_e[i, b]
                Om[a] += Rg[a, b] * W_e[i, b]
        for a in range(3):
            for b in range(3):
                acc = 0.0
                for c in range(3):
                    acc += Rg[a, c] * R_e[i, c, b]
                Rw[a, b] = acc
        # --- projection on the alignment: Newton on (P - c(s)) . t(s) = 0 with the track's
        # 3-D tangent t (gradient included: the wheelset centre lies in the cross-section
        # plane of its foot point, the plane the contact search works in)
        si = s[i]
        for it in range(n_newton):
            if not (si >= 0.0 and si <= L):
                status = 1
                break
            hint[i] = track_eval(nodes, coef, inv_h, si, hint[i], tr)
            dx, dy, dz = P[0] - tr[0], P[1] - tr[1], P[2] - tr[2]
            ch, sh = math.cos(tr[3]), math.sin(tr[3])
            cth = 1.0 / math.sqrt(1.0 + tr[6] * tr[6])
            sth = tr[6] * cth
            f = cth * (dx * ch + dy * sh) + sth * dz
            d = -dx * sh + dy * ch
            si = si + f * cth / (1.0 - tr[4] * d * cth * cth)
        if status != 0 or not (si >= 0.0 and si <= L):
            return 1
        s[i] = si
        hint[i] = track_eval(nodes, coef, inv_h, si, hint[i], tr)
        track_rotation(tr[3], tr[5], tr[6], cant_base, Rt)
        # wheelset pose relative to the track frame
        for a in range(3):
            tmp[a] = P[a] - tr[a]
        yrel = Rt[0, 1] * tmp[0] + Rt[1, 1] * tmp[1] + Rt[2, 1] * tmp[2]
        zrel = Rt[0, 2] * tmp[0] + Rt[1, 2] * tmp[1] + Rt[2, 2] * tmp[2]
        # axle direction (body y) in track axes
        e0 = Rt[0, 0] * Rw[0, 1] + Rt[1, 0] * Rw[1, 1] + Rt[2, 0] * Rw[2, 1]
        e1 = Rt[0, 1] * Rw[0, 1] + Rt[1, 1] * Rw[1, 1] + Rt[2, 1] * Rw[2, 1]
        e2 = Rt[0, 2] * Rw[0, 1] + Rt[1, 2] * Rw[1, 1] + Rt[2, 2] * Rw[2, 1]
        roll = math.asin(min(max(e2, -1.0), 1.0))
        yaw = math.atan2(-e0, e1)
        vfwd = Rt[0, 0] * V[0] + Rt[1, 0] * V[1] + Rt[2, 0] * V[2]
        vref = max(abs(vfwd), v_min)
        # irregularities at s
        zl = zr = yl = yr = 0.0
        if has_irr:
            x = (si - irr_s0) * irr_inv
            if not (x >= 0.0 and x <= irr_data.shape[0] - 1):
                return 2
            j = min(int(x), irr_data.shape[0] - 2)
            w = x - j
            zl = irr_data[j, 0] + w * (irr_data[j + 1, 0] - irr_data[j, 0])
            zr = irr_data[j, 1] + w * (irr_data[j + 1, 1] - irr_data[j, 1])
            yl = irr_data[j, 2] + w * (irr_data[j + 1, 2] - irr_data[j, 2])
            yr = irr_data[j, 3] + w * (irr_data[j + 1, 3] - irr_data[j, 3])
        ws = o_ws[i]
        ws[0], ws[1], ws[2], ws[3], ws[4], ws[5] = si, yrel, zrel, roll, yaw, vref
        ws[6], ws[7] = tr[4], -math.asin(tr[5] / cant_base)
        ws[8], ws[9], ws[10], ws[11] = zl, zr, yl, yr
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            rdy = (yl if side == 0 else yr) + r_dy[i, side]
            rdzv = (zl if side == 0 else zr) + r_dz[i, side]
            _search(wu, wz, wdz, wddz, wz_min, split, min_sep, y0p, rstep, zp, dzp, ddzp, ry0, rz, rdz, rddz,
                    sg * yrel - rail_origin_y, zrel, sg * roll, sg * yaw, r0[i], tape,
                    sg * rdy, rdzv - rail_top_z, sg * r_roll[i, side], g, res, fq)
            # rail velocity (track axes -> global) and angular velocity about the track tangent
            for slot in range(2):
                pt = o_pt[i, side, slot]
                for q in range(pt.size):
                    pt[q] = 0.0
                pv = o_pvec[i, side, slot]
                for q in range(4):
                    for a in range(3):
                        pv[q, a] = 0.0
                if res[slot, 0] == 0.0:
                    continue
                pen = res[slot, 1]
                delta = res[slot, 3]
                pt[0] = 1.0
                pt[2] = pen
                pt[3] = delta
                pt[4] = res[slot, 4]
                pt[5] = res[slot, 5]
                pt[6] = res[slot, 6]
                pt[23] = res[slot, 2]
                # contact point: pair -> track -> global
                xt = res[slot, 9]
                yt = sg * (res[slot, 7] + rail_origin_y)
                zt = res[slot, 8]
                for a in range(3):
                    pv[0, a] = tr[a] + Rt[a, 0] * xt + Rt[a, 1] * yt + Rt[a, 2] * zt
                    rvec[a] = pv[0, a] - P[a]
                pt[19] = xt
                pt[20] = yt
                pt[21] = zt
                if pen <= 0.0:
                    continue
                # contact frame (contact_frame with yaw 0) in track axes -> global
                cd, sd = math.cos(delta), sg * math.sin(delta)
                t1 = (Rt[0, 0], Rt[1, 0], Rt[2, 0])
                t2 = (cd * Rt[0, 1] + sd * Rt[0, 2], cd * Rt[1, 1] + sd * Rt[1, 2],
                      cd * Rt[2, 1] + sd * Rt[2, 2])
                nn = (-sd * Rt[0, 1] + cd * Rt[0, 2], -sd * Rt[1, 1] + cd * Rt[1, 2],
                      -sd * Rt[2, 1] + cd * Rt[2, 2])
                # slip velocity w = v + omega x r - v_rail
                _cross(Om, rvec, tmp)
                vr1, vr2 = r_vy[i, side], r_vz[i, side]
                for a in range(3):
                    wv[a] = V[a] + tmp[a] - (Rt[a, 1] * vr1 + Rt[a, 2] * vr2)
                w1 = wv[0] * t1[0] + wv[1] * t1[1] + wv[2] * t1[2]
                w2 = wv[0] * t2[0] + wv[1] * t2[1] + wv[2] * t2[2]
                # normal approach rate without the spin about the axle
                # (creepage.normal_approach_velocity: not a change of the penetration)
                osp = Om[0] * Rw[0, 1] + Om[1] * Rw[1, 1] + Om[2] * Rw[2, 1]
                for a in range(3):
                    om_ns[a] = Om[a] - osp * Rw[a, 1]
                _cross(om_ns, rvec, tmp)
                wn = 0.0
                for a in range(3):
                    wn += (V[a] + tmp[a] - (Rt[a, 1] * vr1 + Rt[a, 2] * vr2)) * nn[a]
                orl = r_vroll[i, side]
                omn = 0.0
                for a in range(3):
                    omn += (Om[a] - Rt[a, 0] * orl) * nn[a]
                xi_x, xi_y, phi = w1 / vref, w2 / vref, omn / vref
                # Hertz (table of the exact coefficients vs ln rho)
                kx = max(res[slot, 11], k_min)
                ky = max(res[slot, 10] + res[slot, 12], k_min)
                A, B = 0.5 * kx, 0.5 * ky
                lo, hi = min(A, B), max(A, B)
                csum = A + B
                xr = math.log(hi / lo) * h_inv
                jh = min(int(xr), nh - 2)
                wh = min(xr - jh, 1.0)
                lm = h_tab[jh, 0] + wh * (h_tab[jh + 1, 0] - h_tab[jh, 0])
                ln_ = h_tab[jh, 1] + wh * (h_tab[jh + 1, 1] - h_tab[jh, 1])
                lr = h_tab[jh, 2] + wh * (h_tab[jh + 1, 2] - h_tab[jh, 2])
                mco, nco, rco = math.exp(lm), math.exp(ln_), math.exp(lr)
                c_h = 4.0 * e_star / (3.0 * rco ** 1.5 * math.sqrt(csum))
                n_h = c_h * pen * math.sqrt(pen)
                nf = max(n_h - c_n * wn, 0.0)
                if nf > 0.0:
                    scale = (3.0 * nf / (4.0 * e_star * csum)) ** (1.0 / 3.0)
                else:
                    scale = 0.0
                if A <= B:
                    pa, pb = mco * scale, nco * scale
                else:
                    pa, pb = nco * scale, mco * scale
                # creep forces
                fx = fy = mz = 0.0
                mu_used = 0.0
                if nf > 0.0 and pa > 0.0 and pb > 0.0:
                    _kalker(pa / pb, kln, kcoef, lw, kal)
                    c11, c22, c23, c33 = kal[0], kal[1], kal[2], kal[3]
                    if law == LAW_POLACH:
                        syc = xi_y + phi * pa
                        if not abs(syc) > abs(xi_y):
                            syc = xi_y
                        sabs = math.hypot(xi_x, syc)
                        wslip = abs(vref * sabs)
                        mu = mu0 * ((1.0 - a_ratio) * math.exp(-b_decay * wslip) + a_ratio)
                        mu_used = mu
                        if sabs > 0.0:
                            qmu = nf * mu
                            s_tr = math.hypot(xi_x, xi_y)
                            cc = math.hypot(c11 * xi_x, c22 * xi_y) / (s_tr if s_tr > 0 else 1.0)
                            eps = 0.25 * G * math.pi * pa * pb * cc * sabs / qmu
                            kae = k_a * eps
                            ff = (2.0 * qmu / math.pi) * (kae / (1.0 + kae * kae)
                                                          + math.atan(k_s * eps))
                            fx = -ff * xi_x / sabs
                            fy = -ff * xi_y / sabs
                            gab = 1.0 + 6.3 * (1.0 - math.exp(-pa / pb))
                            em = (8.0 / 3.0) * G * pb * math.sqrt(pa * pb) * c23 * abs(syc) \
                                / (qmu * gab)
                            e2 = em * em
                            dd = (e2 - 1.0) / (e2 + 1.0)
                            km = abs(em) * (dd ** 3 / 3.0 - dd * dd / 2.0 + 1.0 / 6.0) \
                                - math.sqrt(max(1.0 - dd * dd, 0.0) ** 3) / 3.0
                            fy += (9.0 / 16.0) * pa * qmu * km * gab * phi / sabs
                    else:
                        ab = pa * pb
                        gab_ = G * ab
                        sq = math.sqrt(ab)
                        fx = -gab_ * c11 * xi_x
                        fy = -gab_ * (c22 * xi_y + sq * c23 * phi)
                        mz = gab_ * sq * (c23 * xi_y - sq * c33 * phi)
                        mu_used = mu_const
                        if law == LAW_KALKER_SHE:
                            lim = mu_const * nf
                            fa = math.hypot(fx, fy)
                            if fa > 0.0:
                                beta = fa / lim
                                if beta <= 3.0:
                                    sat = 1.0 - beta / 3.0 + beta * beta / 27.0
                                else:
                                    sat = 1.0 / beta
                                fx *= sat
                                fy *= sat
                                mz *= sat
                # force and moment on the wheel, global
                for a in range(3):
                    fw[a] = fx * t1[a] + fy * t2[a] + nf * nn[a]
                _cross(rvec, fw, tmp)
                for a in range(3):
                    F_out[i, a] += fw[a]
                    T_out[i, a] += tmp[a] + mz * nn[a]
                    pv[1, a] = -fw[a]
                    pv[2, a] = -mz * nn[a]
                for a in range(3):
                    pv[3, a] = -(Rt[0, a] * fw[0] + Rt[1, a] * fw[1] + Rt[2, a] * fw[2])
                if not nf > 0.0:
                    # lifted off by the damping term: outputs as the numpy path (masked, 0)
                    continue
                pt[1] = 1.0
                pt[7] = nf
                pt[8] = pa
                pt[9] = pb
                pt[10] = xi_x
                pt[11] = xi_y
                pt[12] = phi
                pt[13] = fx
                pt[14] = fy
                pt[15] = mz
                pt[16] = mu_used
                pt[17] = 1.0 if (res[slot, 11] < k_min or res[slot, 10] + res[slot, 12] < k_min) else 0.0
                pt[18] = wn
                pt[22] = n_h
        # back to the engine frame
        for a in range(3):
            tmp[a] = F_out[i, a]
            rvec[a] = T_out[i, a]
        for a in range(3):
            F_out[i, a] = Rg[0, a] * tmp[0] + Rg[1, a] * tmp[1] + Rg[2, a] * tmp[2]
            T_out[i, a] = Rg[0, a] * rvec[0] + Rg[1, a] * rvec[1] + Rg[2, a] * rvec[2]
    return status


@njit(cache=True, error_model="numpy")
def _alarms(o_ws, o_pt, rail_st, r0, sc, alarm):
    """Cheap per-step stop indicators: alarm = (code, wheelset, side) with code 0 none,
    1 penetration above the bound, 2 loaded contact at the flange tip, 3 flange tip past the rail
    crown without tread contact (criteria of WheelRailContact.check_stop)."""
    alarm[0] = alarm[1] = alarm[2] = 0
    W = o_ws.shape[0]
    code = 0
    for i in range(W):
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            for slot in range(2):
                pt = o_pt[i, side, slot]
                if pt[0] > 0.5 and pt[2] > sc[29] and code < 1:
                    code = 1
                    alarm[0], alarm[1], alarm[2] = 1, i, side
            if code == 0 and sc[30] > 0.5:
                for slot in range(2):
                    pt = o_pt[i, side, slot]
                    if pt[7] > sc[34] and pt[5] <= sc[31] + sc[33]:
                        code = 2
                        alarm[0], alarm[1], alarm[2] = 2, i, side
            if code == 0 and sc[30] > 0.5:
                roll = sg * o_ws[i, 3]
                yaw = sg * o_ws[i, 4]
                lat = o_ws[i, 10] if side == 0 else o_ws[i, 11]
                lat += rail_st[0, i, side]
                y_tip = (sg * o_ws[i, 1] - sc[11] + (sc[10] + sc[31]) * math.cos(roll) * math.cos(yaw)
                         + (r0[i] - sc[32]) * math.sin(roll))
                if y_tip - sg * lat > 0.0 and not o_pt[i, side, 0, 1] > 0.5:
                    code = 3
                    alarm[0], alarm[1], alarm[2] = 3, i, side


#: layout of the scalar parameter vector of :func:`contact_step_packed`
SC_FIELDS = ("cant_base", "has_irr", "irr_s0", "irr_inv", "wz_min", "split", "min_sep", "y0p",
             "rstep", "ry0", "tape", "rail_origin_y", "rail_top_z", "h_inv", "e_star", "k_min",
             "law", "k_a", "k_s", "mu0", "a_ratio", "b_decay", "mu_const", "G", "c_n", "v_min",
             "lw0", "lw1", "lw2", "max_pen", "has_flange", "tip_u", "tip_z", "tip_margin",
             "derail_min_load")


@njit(cache=True, error_model="numpy")
def contact_step_packed(nodes, coef, inv_h, frame0, irr_data, wgrid, rail_p, rail_r, r0, h_tab,
                        kln, kcoef, sc, idx, pos, rot, vel, angvel, rail_st, s, hint, n_newton,
                        o_ws, o_pt, o_pvec, F_ws, T_ws, force, torque, alarm):
    """:func:`contact_step` with packed arguments (few arguments = little dispatch overhead),
    reading the wheelset states from the full engine state arrays and writing the loads into
    the full (B, 3) force and torque arrays. Returns the status of :func:`contact_step`, or 3 if
    a state or a load is not finite."""
    W = idx.size
    P_e = np.empty((W, 3))
    V_e = np.empty((W, 3))
    W_e = np.empty((W, 3))
    R_e = np.empty((W, 3, 3))
    finite = True
    for i in range(W):
        b = idx[i]
        for a in range(3):
            P_e[i, a] = pos[b, a]
            V_e[i, a] = vel[b, a]
            W_e[i, a] = angvel[b, a]
            for c in range(3):
                R_e[i, a, c] = rot[b, a, c]
    for i in range(W):
        for a in range(3):
            if not (math.isfinite(P_e[i, a]) and math.isfinite(V_e[i, a])
                    and math.isfinite(W_e[i, a])):
                finite = False
            for c in range(3):
                if not math.isfinite(R_e[i, a, c]):
                    finite = False
    if not finite:
        return 3
    lw = np.empty(3)
    lw[0], lw[1], lw[2] = sc[26], sc[27], sc[28]
    st = contact_step(nodes, coef, inv_h, sc[0], frame0[0], frame0[1:], hint,
                      sc[1] > 0.5, irr_data, sc[2], sc[3],
                      wgrid[0], wgrid[1], wgrid[2], wgrid[3], sc[4], sc[5], sc[6], sc[7], sc[8],
                      rail_p[0], rail_p[1], rail_p[2], sc[9], rail_r[0], rail_r[1], rail_r[2],
                      r0, sc[10], sc[11], sc[12],
                      sc[13], h_tab, sc[14], sc[15], kln, kcoef, lw,
                      int(sc[16]), sc[17], sc[18], sc[19], sc[20], sc[21], sc[22], sc[23], sc[24],
                      sc[25], P_e, R_e, V_e, W_e,
                      rail_st[0], rail_st[1], rail_st[2], rail_st[3], rail_st[4], rail_st[5],
                      s, n_newton, o_ws, o_pt, o_pvec, F_ws, T_ws)
    if st != 0:
        return st
    _alarms(o_ws, o_pt, rail_st, r0, sc, alarm)
    for i in range(W):
        b = idx[i]
        for a in range(3):
            if not (math.isfinite(F_ws[i, a]) and math.isfinite(T_ws[i, a])):
                return 3
            force[b, a] += F_ws[i, a]
            torque[b, a] += T_ws[i, a]
    return 0


@njit(cache=True, error_model="numpy")
def rail_load_resultants(o_pvec, o_pt, c_rail_lateral, out):
    """Compiled twin of :func:`vtihomolog.contact.wheel_rail.rail_load_resultants` on the work
    arrays of :func:`contact_step_packed`: per wheel (i, side) ``out[0]`` lateral and ``out[1]``
    vertical sum of the two points' forces on the rail (track axes), ``out[2]`` the
    fz-weighted lateral position of the points on the rail (+ left; 0 without vertical load).
    Same operations in the same order as the numpy function (bitwise equal results)."""
    W = o_pvec.shape[0]
    for i in range(W):
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            f0 = o_pvec[i, side, 0, 3]
            f1 = o_pvec[i, side, 1, 3]
            fz = f0[2] + f1[2]
            num = (sg * o_pt[i, side, 0, c_rail_lateral]) * f0[2] \
                + (sg * o_pt[i, side, 1, c_rail_lateral]) * f1[2]
            out[0, i, side] = f0[1] + f1[1]
            out[1, i, side] = fz
            out[2, i, side] = num / fz if abs(fz) > 0.0 else 0.0


@njit(cache=True)
def rail_contact_stiffness(o_pvec, o_pt, c_in, c_pen, c_angle, c_rail_lateral, c_nh, c_n,
                           head_height, creep, vertical_damping, out):
    """Compiled :meth:`vtihomolog.contact.wheel_rail.WheelRailContact.rail_contact_stiffness`
    on the work arrays ``o_pvec``, ``o_pt``: ``out`` (W, 2, 3, 3) [N/m, N/rad, N m/rad].
    ``vertical_damping`` [N/m] is the normal damping times the rate of the rail's vertical
    velocity with its displacement (0: rail velocities not given to the contact)."""
    W = o_pt.shape[0]
    for i in range(W):
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            k = out[i, side]
            for a in range(3):
                for b in range(3):
                    k[a, b] = 0.0
            for slot in range(2):
                pt = o_pt[i, side, slot]
                pen = pt[c_pen]
                nf = pt[c_n]
                if pt[c_in] < 0.5 or not pen > 0.0 or not nf > 0.0:
                    continue
                kn = 1.5 * pt[c_nh] / pen
                d = pt[c_angle]
                ny = sg * math.sin(d)
                nz = -math.cos(d)
                ell = sg * pt[c_rail_lateral]
                av = (ny, nz, -head_height * ny + ell * nz)
                if creep:
                    f = o_pvec[i, side, slot, 3]
                    gv = (f[1] / nf, f[2] / nf, (-head_height * f[1] + ell * f[2]) / nf)
                else:
                    gv = av
                for a in range(3):
                    for b in range(3):
                        k[a, b] += kn * gv[a] * av[b]
                    # the normal damping sees the rail's vertical velocity only (no roll or
                    # lateral rail velocity is given to the contact): kinematics (0, nz, 0)
                    k[a, 1] += vertical_damping * gv[a] * nz
