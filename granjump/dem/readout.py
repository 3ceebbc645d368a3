"""Read-out kernels: the current contacts as flat arrays, their count, their overlap ratios and their summary.

One helper, :func:`contact_geometry`, walks the touching contacts (grain pairs in list
order, then wall contacts by grain row and wall) and gives each one's geometry; the table
and the overlap ratios are built on it, so they list the same contacts in the same order with
the same arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from granjump.dem.geometry import period_of, wall_geometry, wall_shape
from granjump.dem.layout import C_NPAIRS, PAIR_A, PAIR_B, PAIR_FN, PAIR_FT, PAIR_SHIFT, R, X, Z
from granjump.jit import njit


@njit
def contact_total(state):
    """How many contacts touched at the last force evaluation (grain pairs and wall contacts)."""
    total = 0
    touching = state.pair_touching
    for k in range(state.counters[C_NPAIRS]):
        total += touching[k]
    wall_touching = state.wall_touching
    for p in range(wall_touching.shape[0]):
        for w in range(wall_touching.shape[1]):
            if wall_touching[p, w] != 0:
                total += 1
    return total


@njit
def contact_geometry(state, parameters):
    """Rows and geometry of every touching contact: grain pairs first, then wall contacts.

    Returns (row_i, row_j, wall, source, normal (n, 2), overlap δ, branch (n, 2)). A pair is
    reported from its grain with the smaller permanent id (i): the normal and branch point
    from i towards j (minimum image), row_j is j's row, wall = −1 and source its index in the
    pair list. A wall contact has row_j = −1, wall its index, source = −1, the normal from
    the grain towards the wall and the branch to the contact point (the middle of the overlap).
    """
    pf = state.particle_fields
    pid = state.particle_id
    npairs = state.counters[C_NPAIRS]
    touching = state.pair_touching
    wall_touching = state.wall_touching
    walls = state.walls
    n = pf.shape[1]
    n_walls = walls.shape[0]
    period = period_of(parameters)
    total = contact_total(state)
    row_i = np.empty(total, dtype=np.int64)
    row_j = np.empty(total, dtype=np.int64)
    wall = np.empty(total, dtype=np.int64)
    source = np.empty(total, dtype=np.int64)
    normal = np.empty((total, 2), dtype=np.float64)
    overlap = np.empty(total, dtype=np.float64)
    branch = np.empty((total, 2), dtype=np.float64)
    x = pf[X]
    z = pf[Z]
    r = pf[R]
    c = 0
    for k in range(npairs):
        if touching[k] == 0:
            continue
        a = state.pair_index[PAIR_A, k]
        b = state.pair_index[PAIR_B, k]
        dx = x[b] + state.pair_fields[PAIR_SHIFT, k] - x[a]
        dz = z[b] - z[a]
        if pid[b] < pid[a]:  # report from the smaller id: n and the branch flip, F_t does not
            a, b = b, a
            dx = -dx
            dz = -dz
        d = math.sqrt(dx * dx + dz * dz)
        row_i[c] = a
        row_j[c] = b
        wall[c] = -1
        source[c] = k
        normal[c, 0] = dx / d
        normal[c, 1] = dz / d
        overlap[c] = r[a] + r[b] - d
        branch[c, 0] = dx
        branch[c, 1] = dz
        c += 1
    for p in range(n):
        for w in range(n_walls):
            if wall_touching[p, w] == 0:
                continue
            delta, nx, nz = wall_geometry(wall_shape(walls, w), x[p], z[p], r[p], period)
            row_i[c] = p
            row_j[c] = -1
            wall[c] = w
            source[c] = -1
            normal[c, 0] = nx
            normal[c, 1] = nz
            overlap[c] = delta
            arm = r[p] - 0.5 * delta
            branch[c, 0] = arm * nx
            branch[c, 1] = arm * nz
            c += 1
    return row_i, row_j, wall, source, normal, overlap, branch


@njit
def contact_table(state, parameters):
    """The contacts of the last force evaluation as flat arrays: grain pairs, then wall contacts.

    Returns (i, j, wall, normal (n, 2), F_n, F_t, δ, branch (n, 2)); ids are permanent ids,
    i the smaller of a pair; for a wall contact j = −1 (see :func:`contact_geometry`).
    """
    row_i, row_j, wall, source, normal, overlap, branch = contact_geometry(state, parameters)
    pid = state.particle_id
    total = row_i.shape[0]
    ci = np.empty(total, dtype=np.int64)
    cj = np.empty(total, dtype=np.int64)
    cfn = np.empty(total, dtype=np.float64)
    cft = np.empty(total, dtype=np.float64)
    for c in range(total):
        ci[c] = pid[row_i[c]]
        if wall[c] < 0:
            cj[c] = pid[row_j[c]]
            cfn[c] = state.pair_fields[PAIR_FN, source[c]]
            cft[c] = state.pair_fields[PAIR_FT, source[c]]
        else:
            cj[c] = -1
            cfn[c] = state.wall_normal_force[row_i[c], wall[c]]
            cft[c] = state.wall_tangential_force[row_i[c], wall[c]]
    return ci, cj, wall, normal, cfn, cft, overlap, branch


@njit
def overlap_ratios(state, parameters):
    """δ / r_min of each contact (δ / r for a wall contact), in :func:`contact_table`'s order."""
    row_i, row_j, wall, _source, _normal, overlap, _branch = contact_geometry(state, parameters)
    r = state.particle_fields[R]
    out = np.empty(row_i.shape[0], dtype=np.float64)
    for c in range(row_i.shape[0]):
        if wall[c] < 0:
            out[c] = overlap[c] / min(r[row_i[c]], r[row_j[c]])
        else:
            out[c] = overlap[c] / r[row_i[c]]
    return out


@njit
def percentile(values, q):
    """``np.percentile(values, q)`` (its default, linear method) bit for bit, by partial sorting;
    ``values`` non-empty, without NaN."""
    n = values.shape[0]
    virtual = (n - 1) * (q / 100.0)
    below = math.floor(virtual)
    i = min(max(int(below), 0), n - 1)
    j = min(i + 1, n - 1)
    gamma = virtual - below
    part = np.partition(values, i)
    a = part[i]
    b = a
    if j > i:
        b = part[j]
        for k in range(j + 1, n):
            b = min(b, part[k])
    diff = b - a
    if gamma >= 0.5:
        return b - diff * (1.0 - gamma)
    return a + diff * gamma


@njit
def overlap_summary(state, parameters, q, above):
    """(q-th percentile of the contacts' δ / r_min, how many exceed ``above``); (0.0, 0) without contacts."""
    ratio = overlap_ratios(state, parameters)
    if ratio.shape[0] == 0:
        return 0.0, 0
    count = 0
    for c in range(ratio.shape[0]):
        if ratio[c] > above:
            count += 1
    return percentile(ratio, q), count
