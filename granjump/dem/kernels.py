"""The stepping kernel: many leapfrog steps in one Numba call, plus the read-out kernels.

Time integration (velocity Verlet written as leapfrog; ``pf[VX]`` holds v at t − dt/2)::

    a_n      = free · (F_n / m + g)             (spin: free_ω · τ_n / I)
    v_{n+½}  = v_{n−½} + a_n dt
    x_{n+1}  = x_n + v_{n+½} dt
    F_{n+1}  = contact forces at x_{n+1} with the velocities v_{n+½}

so the tangential increment k_s v_t dt uses the mid-step velocity. Velocities at t_n are
read as v_n = v_{n−½} + a_n dt / 2. Cundall damping (an option) multiplies each component of
a_n by 1 − λ sign(a_n v_n).

Each step: (1) kick, drift, free the history slots of contacts that ended at the last force
evaluation, largest displacement since the last rebuild; (2) rebuild the pair list when a grain
has moved more than skin/2 (or when asked), wrapping x into the periodic box and, every
``resort_interval`` steps, re-sorting the particle arrays into cell order; (3) pair and wall
forces, overlap check.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from granjump.dem.contact_law import (
    dashpot,
    normal_and_tangential,
    pair_stiffness,
    relative_velocity,
    wall_geometry,
    wall_stiffness,
)
from granjump.dem.layout import (
    BLOWUP_NAN,
    BLOWUP_OVERLAP,
    EMPTY,
    FREEW,
    FREEX,
    FREEZ,
    FX,
    FZ,
    INVI,
    INVM,
    M,
    M_NPAIRS,
    M_REBUILD,
    M_REBUILDS,
    M_RESORT_INTERVAL,
    M_SINCE_SORT,
    M_STEP,
    N_FIELDS,
    OK,
    P_CUNDALL,
    P_DT,
    P_GX,
    P_GZ,
    P_KN,
    P_MAXOV,
    P_MIN_FRICTION,
    P_MU,
    P_NU,
    P_PERIODIC,
    P_RADIUS_STIFF,
    P_SKIN,
    P_WALL_HALF_MASS,
    P_XMAX,
    P_XMIN,
    P_YOUNG,
    P_ZETA,
    R,
    S_CODE,
    S_INDEX,
    S_PARTNER,
    S_STEP,
    TQ,
    VX,
    VZ,
    W,
    X,
    XREF,
    Z,
    ZREF,
)
from granjump.dem.neighbours import bin_particles, build_pairs, cell_grid
from granjump.dem.walls import W_FRICTION


@njit(cache=True, inline="always")
def _damped(a, v_half, dt, lam):
    """Cundall: a (1 − λ sign(a v_n)) with v_n = v_{n−½} + a dt/2."""
    if lam == 0.0:
        return a
    s = a * (v_half + 0.5 * dt * a)
    if s > 0.0:
        return a * (1.0 - lam)
    if s < 0.0:
        return a * (1.0 + lam)
    return a


@njit(cache=True)
def accelerations(pf, n, par, out):
    """a_n (N, 3) = (a_x, a_z, dω/dt) from the stored forces, blocked DOFs and damping."""
    dt = par[P_DT]
    lam = par[P_CUNDALL]
    gx = par[P_GX]
    gz = par[P_GZ]
    for p in range(n):
        out[p, 0] = _damped(pf[FREEX, p] * (pf[FX, p] * pf[INVM, p] + gx), pf[VX, p], dt, lam)
        out[p, 1] = _damped(pf[FREEZ, p] * (pf[FZ, p] * pf[INVM, p] + gz), pf[VZ, p], dt, lam)
        out[p, 2] = _damped(pf[FREEW, p] * (pf[TQ, p] * pf[INVI, p]), pf[W, p], dt, lam)


@njit(cache=True)
def _grow_slots(skey, sft, sfn, sstamp, width):
    n = skey.shape[0]
    old = skey.shape[1]
    k2 = np.full((n, width), EMPTY, dtype=np.int64)
    t2 = np.zeros((n, width), dtype=np.float64)
    f2 = np.zeros((n, width), dtype=np.float64)
    s2 = np.full((n, width), -1, dtype=np.int64)
    k2[:, :old] = skey
    t2[:, :old] = sft
    f2[:, :old] = sfn
    s2[:, :old] = sstamp
    return k2, t2, f2, s2


@njit(cache=True)
def _resort(pf, pid, skey, sft, sfn, sstamp, scount, order, n):
    """Permute particle columns and slot rows into ``order`` (in place)."""
    tmp = np.empty(n, dtype=np.float64)
    for f in range(N_FIELDS):
        row = pf[f]
        for k in range(n):
            tmp[k] = row[order[k]]
        row[:n] = tmp
    itmp = pid[order[:n]].copy()
    pid[:n] = itmp
    skey[:n] = skey[order[:n]].copy()
    sft[:n] = sft[order[:n]].copy()
    sfn[:n] = sfn[order[:n]].copy()
    sstamp[:n] = sstamp[order[:n]].copy()
    scount[:n] = scount[order[:n]].copy()


@njit(cache=True)
def _rebuild(pf, pid, n, n_walls, par, meta, skey, sft, sfn, sstamp, scount, pi, pj, ps, skin_len, r_max):
    """Wrap, bin, maybe re-sort, build the pair list, make room in the history slots."""
    periodic = par[P_PERIODIC] != 0.0
    xmin = par[P_XMIN]
    xmax = par[P_XMAX]
    x = pf[X]
    if periodic:
        length = xmax - xmin
        for p in range(n):
            x[p] -= length * math.floor((x[p] - xmin) / length)
    x0, z0, wx, wz, nx, nz, wrap = cell_grid(pf, n, 2.0 * r_max + skin_len, periodic, xmin, xmax)
    cell_start = np.empty(nx * nz + 1, dtype=np.int64)
    order = np.empty(n, dtype=np.int64)
    bin_particles(pf, n, x0, z0, wx, wz, nx, nz, cell_start, order)
    if meta[M_SINCE_SORT] >= meta[M_RESORT_INTERVAL]:
        _resort(pf, pid, skey, sft, sfn, sstamp, scount, order, n)
        for k in range(n):
            order[k] = k
        meta[M_SINCE_SORT] = 0
    npairs, pi, pj, ps = build_pairs(
        pf, n, skin_len, periodic, xmin, xmax, x0, z0, wx, wz, nx, nz, wrap, cell_start, order, pi, pj, ps
    )
    meta[M_NPAIRS] = npairs
    # room for every contact the list can open before the next rebuild
    need = np.empty(n, dtype=np.int64)
    for p in range(n):
        need[p] = scount[p] + n_walls
    for k in range(npairs):
        p = pi[k]
        q = pj[k]
        if pid[p] < pid[q]:
            need[p] += 1
        else:
            need[q] += 1
    most = 0
    for p in range(n):
        if need[p] > most:
            most = need[p]
    if most > skey.shape[1]:
        skey, sft, sfn, sstamp = _grow_slots(skey, sft, sfn, sstamp, max(most, 2 * skey.shape[1]))
    for p in range(n):
        pf[XREF, p] = pf[X, p]
        pf[ZREF, p] = pf[Z, p]
    meta[M_REBUILDS] += 1
    meta[M_REBUILD] = 0
    return skey, sft, sfn, sstamp, pi, pj, ps


@njit(cache=True, inline="always")
def _slot(skey, sft, scount, a, key):
    """Index of a's slot for ``key``, opening a fresh one (F_t = 0) when there is none."""
    c = scount[a]
    for s in range(c):
        if skey[a, s] == key:
            return s
    skey[a, c] = key
    sft[a, c] = 0.0
    scount[a] = c + 1
    return c


@njit(cache=True)
def advance(pf, pid, n, walls, par, meta, skey, sft, sfn, sstamp, scount, pi, pj, ps, n_steps, status, status_f):
    """Advance ``n_steps`` steps (see the module docstring).

    Arrays as in :mod:`granjump.dem.layout`; ``walls`` (n_walls, WALL_FIELDS).
    Returns (skey, sft, sfn, sstamp, pi, pj, ps, largest overlap ratio seen); the arrays are
    new objects only when they had to grow. On a blow-up ``status`` holds
    [code, internal index, partner key, step] and ``status_f[0]`` the overlap ratio, and the
    run stops after that step (meta[M_STEP] is the last completed step).
    """
    dt = par[P_DT]
    gx = par[P_GX]
    gz = par[P_GZ]
    lam = par[P_CUNDALL]
    kn_nom = par[P_KN]
    young = par[P_YOUNG]
    nu = par[P_NU]
    zeta = par[P_ZETA]
    mu = par[P_MU]
    maxov = par[P_MAXOV]
    radius_stiff = par[P_RADIUS_STIFF] != 0.0
    wall_half_mass = par[P_WALL_HALF_MASS] != 0.0
    min_friction = par[P_MIN_FRICTION] != 0.0
    skin_len = par[P_SKIN]
    half_skin2 = 0.25 * skin_len * skin_len
    n_walls = walls.shape[0]
    status[S_CODE] = OK
    worst = 0.0
    if n == 0:
        meta[M_STEP] += n_steps
        return skey, sft, sfn, sstamp, pi, pj, ps, worst
    r_max = 0.0
    for p in range(n):
        if pf[R, p] > r_max:
            r_max = pf[R, p]

    for _ in range(n_steps):
        last = meta[M_STEP]
        step = last + 1
        x = pf[X]
        z = pf[Z]
        vx = pf[VX]
        vz = pf[VZ]
        w = pf[W]
        fx = pf[FX]
        fz = pf[FZ]
        tq = pf[TQ]
        # (1) kick, drift, free ended contacts, displacement since the rebuild
        maxd2 = 0.0
        bad = -1
        for p in range(n):
            c = scount[p]
            s = 0
            while s < c:
                if sstamp[p, s] != last:
                    c -= 1
                    skey[p, s] = skey[p, c]
                    sft[p, s] = sft[p, c]
                    sfn[p, s] = sfn[p, c]
                    sstamp[p, s] = sstamp[p, c]
                    skey[p, c] = EMPTY
                else:
                    s += 1
            scount[p] = c
            ax = _damped(pf[FREEX, p] * (fx[p] * pf[INVM, p] + gx), vx[p], dt, lam)
            az = _damped(pf[FREEZ, p] * (fz[p] * pf[INVM, p] + gz), vz[p], dt, lam)
            aw = _damped(pf[FREEW, p] * (tq[p] * pf[INVI, p]), w[p], dt, lam)
            vx[p] += ax * dt
            vz[p] += az * dt
            w[p] += aw * dt
            x[p] += vx[p] * dt
            z[p] += vz[p] * dt
            fx[p] = 0.0
            fz[p] = 0.0
            tq[p] = 0.0
            ddx = x[p] - pf[XREF, p]
            ddz = z[p] - pf[ZREF, p]
            d2 = ddx * ddx + ddz * ddz
            if d2 > maxd2:
                maxd2 = d2
            if not (math.isfinite(x[p]) and math.isfinite(z[p])) and bad < 0:
                bad = p
        if bad >= 0:
            status[S_CODE] = BLOWUP_NAN
            status[S_INDEX] = bad
            status[S_PARTNER] = EMPTY
            status[S_STEP] = step
            meta[M_STEP] = step
            break
        # (2) neighbour list
        meta[M_SINCE_SORT] += 1
        if meta[M_REBUILD] != 0 or maxd2 > half_skin2 or skin_len == 0.0:
            skey, sft, sfn, sstamp, pi, pj, ps = _rebuild(
                pf, pid, n, n_walls, par, meta, skey, sft, sfn, sstamp, scount, pi, pj, ps, skin_len, r_max
            )
            x = pf[X]
            z = pf[Z]
        r = pf[R]
        m = pf[M]
        # (3) forces: grain pairs
        npairs = meta[M_NPAIRS]
        for k in range(npairs):
            p = pi[k]
            q = pj[k]
            dx = x[q] + ps[k] - x[p]
            dz = z[q] - z[p]
            rsum = r[p] + r[q]
            d2 = dx * dx + dz * dz
            if d2 >= rsum * rsum:
                continue
            if pid[p] < pid[q]:
                a = p
                b = q
            else:
                a = q
                b = p
                dx = -dx
                dz = -dz
            d = math.sqrt(d2)
            delta = rsum - d
            ratio = delta / min(r[a], r[b])
            if ratio > worst:
                worst = ratio
            if (ratio > maxov or d == 0.0) and status[S_CODE] == OK:
                status[S_CODE] = BLOWUP_OVERLAP
                status[S_INDEX] = a
                status[S_PARTNER] = pid[b]
                status[S_STEP] = step
                status_f[0] = ratio
            if d == 0.0:
                continue
            nx = dx / d
            nz = dz / d
            tx = -nz
            tz = nx
            la = r[a] - 0.5 * delta
            lb = r[b] - 0.5 * delta
            vn, vt = relative_velocity(vx[b] - vx[a], vz[b] - vz[a], nx, nz, la, w[a], lb, w[b])
            kn = pair_stiffness(kn_nom, young, r[a], r[b], radius_stiff)
            cn = dashpot(zeta, m[a] * m[b] / (m[a] + m[b]), kn)
            s = _slot(skey, sft, scount, a, pid[b])
            fn, ft = normal_and_tangential(delta, vn, vt, sft[a, s], kn, cn, nu * kn, mu, dt)
            sft[a, s] = ft
            sfn[a, s] = fn
            sstamp[a, s] = step
            fxa = -fn * nx + ft * tx
            fza = -fn * nz + ft * tz
            fx[a] += fxa
            fz[a] += fza
            fx[b] -= fxa
            fz[b] -= fza
            tq[a] -= la * ft
            tq[b] -= lb * ft
        # walls
        for p in range(n):
            for k in range(n_walls):
                delta, nx, nz = wall_geometry(walls[k], x[p], z[p], r[p])
                if delta <= 0.0:
                    continue
                ratio = delta / r[p]
                if ratio > worst:
                    worst = ratio
                if ratio > maxov and status[S_CODE] == OK:
                    status[S_CODE] = BLOWUP_OVERLAP
                    status[S_INDEX] = p
                    status[S_PARTNER] = -1 - k
                    status[S_STEP] = step
                    status_f[0] = ratio
                tx = -nz
                tz = nx
                la = r[p] - 0.5 * delta
                vn, vt = relative_velocity(-vx[p], -vz[p], nx, nz, la, w[p], 0.0, 0.0)
                kn = wall_stiffness(kn_nom, young, r[p], radius_stiff)
                meff = 0.5 * m[p] if wall_half_mass else m[p]
                cn = dashpot(zeta, meff, kn)
                muw = walls[k, W_FRICTION]
                if min_friction and mu < muw:
                    muw = mu
                s = _slot(skey, sft, scount, p, -1 - k)
                fn, ft = normal_and_tangential(delta, vn, vt, sft[p, s], kn, cn, nu * kn, muw, dt)
                sft[p, s] = ft
                sfn[p, s] = fn
                sstamp[p, s] = step
                fx[p] += -fn * nx + ft * tx
                fz[p] += -fn * nz + ft * tz
                tq[p] -= la * ft
        meta[M_STEP] = step
        if status[S_CODE] != OK:
            break
    return skey, sft, sfn, sstamp, pi, pj, ps, worst


@njit(cache=True)
def contact_table(pf, pid, n, walls, par, skey, sft, sfn, sstamp, scount, row_of_pid, step):
    """The contacts seen at force evaluation ``step``, as flat arrays (owner = smaller id).

    Returns (i, j, wall, normal (n, 2), F_n, F_t, δ, branch (n, 2)); ids are permanent ids;
    for a wall contact j = −1, the branch runs from i's centre to the contact point (the
    middle of the overlap), otherwise to j's centre (minimum image).
    """
    periodic = par[P_PERIODIC] != 0.0
    length = par[P_XMAX] - par[P_XMIN]
    total = 0
    for p in range(n):
        for s in range(scount[p]):
            if sstamp[p, s] == step:
                total += 1
    ci = np.empty(total, dtype=np.int64)
    cj = np.empty(total, dtype=np.int64)
    cw = np.empty(total, dtype=np.int64)
    normal = np.empty((total, 2), dtype=np.float64)
    cfn = np.empty(total, dtype=np.float64)
    cft = np.empty(total, dtype=np.float64)
    overlap = np.empty(total, dtype=np.float64)
    branch = np.empty((total, 2), dtype=np.float64)
    k = 0
    x = pf[X]
    z = pf[Z]
    r = pf[R]
    for p in range(n):
        for s in range(scount[p]):
            if sstamp[p, s] != step:
                continue
            key = skey[p, s]
            ci[k] = pid[p]
            cfn[k] = sfn[p, s]
            cft[k] = sft[p, s]
            if key >= 0:
                q = row_of_pid[key]
                dx = x[q] - x[p]
                if periodic:
                    dx -= length * np.round(dx / length)
                dz = z[q] - z[p]
                d = math.sqrt(dx * dx + dz * dz)
                cj[k] = key
                cw[k] = -1
                normal[k, 0] = dx / d
                normal[k, 1] = dz / d
                overlap[k] = r[p] + r[q] - d
                branch[k, 0] = dx
                branch[k, 1] = dz
            else:
                wk = -1 - key
                delta, nx, nz = wall_geometry(walls[wk], x[p], z[p], r[p])
                cj[k] = -1
                cw[k] = wk
                normal[k, 0] = nx
                normal[k, 1] = nz
                overlap[k] = delta
                arm = r[p] - 0.5 * delta
                branch[k, 0] = arm * nx
                branch[k, 1] = arm * nz
            k += 1
    return ci, cj, cw, normal, cfn, cft, overlap, branch
