"""Neighbour search in O(N): cell binning by counting sort and a half-stencil pair list.

Cells are squares of side ≥ 2 r_max + skin laid over the grains' bounding box (over the
periodic box along x when periodic). Each cell looks at itself (pairs p < q in cell order)
and at four forward neighbours (+1, 0), (−1, +1), (0, +1), (+1, +1), so every pair is
visited once. With periodicity along x the cell columns wrap; when fewer than three columns
fit, one column spans the box and the pair's minimum image is taken directly.

A candidate pair (p, q) is kept when |x_q + shift − x_p| < r_p + r_q + skin; ``shift`` is
the periodic image offset added to x_q − x_p (0 without periodicity).
"""

from __future__ import annotations

import numpy as np

from granjump.dem.layout import PAIR_A, PAIR_B, R, X, Z
from granjump.dem.state import grown_pairs
from granjump.jit import njit

#: most cells per particle (a grain far from the rest enlarges the cells instead)
_MAX_CELLS_PER_PARTICLE = 4
_MIN_CELLS = 64
#: cells are a hair wider than the interaction range so that rounding never loses a pair
_CELL_MARGIN = 1.0 + 1e-9


@njit
def grain_bounds(pf, n):
    """(x_lo, x_hi, z_lo, z_hi): the extremes of the grains' centres."""
    x = pf[X]
    z = pf[Z]
    zlo = z[0]
    zhi = z[0]
    xlo = x[0]
    xhi = x[0]
    for p in range(1, n):
        if z[p] < zlo:
            zlo = z[p]
        if z[p] > zhi:
            zhi = z[p]
        if x[p] < xlo:
            xlo = x[p]
        if x[p] > xhi:
            xhi = x[p]
    return xlo, xhi, zlo, zhi


@njit
def grid_over(n, xlo, xhi, zlo, zhi, reach, periodic, xmin, xmax):
    """Grid over grains with these extremes: (x0, z0, width_x, width_z, nx, nz, wrap) (see :func:`cell_grid`)."""
    side = reach * _CELL_MARGIN
    if periodic:
        length = xmax - xmin
        nx = int(length / side)
        wrap = nx >= 3
        if not wrap:
            nx = 1
        x0 = xmin
        wx = length / nx
    else:
        nx = int((xhi - xlo) / side) + 1
        wrap = False
        x0 = xlo
        wx = side
    nz = int((zhi - zlo) / side) + 1
    wz = side
    cap = max(_MAX_CELLS_PER_PARTICLE * n, _MIN_CELLS)
    while nx * nz > cap:
        # a stray grain: coarsen the grid (still correct, only slower)
        if nz >= nx or periodic:
            wz *= 2.0
            nz = int((zhi - zlo) / wz) + 1
        else:
            wx *= 2.0
            nx = int((xhi - xlo) / wx) + 1
    return x0, zlo, wx, wz, nx, nz, wrap


@njit
def cell_grid(pf, n, reach, periodic, xmin, xmax):
    """Grid over the grains: (x0, z0, width_x, width_z, nx, nz, wrap).

    ``reach`` is the largest centre distance that can form a pair (2 r_max + skin).
    ``wrap`` is True when the columns wrap periodically (periodic and nx ≥ 3).
    """
    xlo, xhi, zlo, zhi = grain_bounds(pf, n)
    return grid_over(n, xlo, xhi, zlo, zhi, reach, periodic, xmin, xmax)


@njit
def bin_particles(pf, n, x0, z0, wx, wz, nx, nz, cell_start, order):
    """Counting sort of the grains into cells.

    Fills ``cell_start`` (nx·nz + 1,) with each cell's first slot in ``order`` (N,), which
    lists particle indices cell by cell, in increasing index within a cell (stable).
    Cell indices are clamped to the grid (monotone, so adjacency is kept).
    """
    x = pf[X]
    z = pf[Z]
    ncell = nx * nz
    cell_of = np.empty(n, dtype=np.int64)
    for c in range(ncell + 1):
        cell_start[c] = 0
    for p in range(n):
        cx = int((x[p] - x0) / wx)
        cz = int((z[p] - z0) / wz)
        cx = min(max(cx, 0), nx - 1)
        cz = min(max(cz, 0), nz - 1)
        c = cz * nx + cx
        cell_of[p] = c
        cell_start[c + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:ncell].copy()
    for p in range(n):
        c = cell_of[p]
        order[fill[c]] = p
        fill[c] += 1


@njit(inline="always")
def _scan_range(
    xs, zs, rs, order, a, xp, zp, rp, lo, hi, shift, length, minimum_image, out_index, out_shift, base, cap, count
):
    """Test a against the cell-ordered entries lo..hi−1; returns the new pair count.

    Each candidate is written at the next free position and kept by counting it only if it
    is a pair (no branch on the test: half the candidates are not pairs), so the position
    after the last pair may hold a candidate that is not one.
    """
    for b in range(lo, hi):
        dx = xs[b] - xp
        s = shift
        if minimum_image:
            s = -length * np.round(dx / length)
        dx += s
        dz = zs[b] - zp
        cut = rp + rs[b]
        if count < cap:
            out_index[PAIR_A, base + count] = order[a]
            out_index[PAIR_B, base + count] = order[b]
            out_shift[base + count] = s
        count += dx * dx + dz * dz < cut * cut
    return count


@njit
def scan_pairs(xs, zs, rs, order, skin, length, minimum_image, wrap, nx, nz, cell_start, cells, out, base, cap):
    """One pass of the half stencil for the grains of cells ``cells`` = (first, end) (row-major); returns the count.

    Works on cell-ordered copies (xs, zs, rs). ``out`` = (index (2, ·), shift (·,)): the pairs
    go to positions base, base + 1, ... while fewer than ``cap`` are found, and counting goes
    on past that (the position after the last pair may hold a candidate that is not one:
    scan into scratch). Away from the grid's x edges the stencil is two contiguous runs of cell
    order: the rest of cell (cx, cz) with cell (cx + 1, cz), and cells (cx − 1 .. cx + 1, cz + 1).
    """
    out_index, out_shift = out
    count = 0
    for c in range(cells[0], cells[1]):
        cz = c // nx
        cx = c - cz * nx
        above = c + nx
        interior = 0 < cx < nx - 1
        for a in range(cell_start[c], cell_start[c + 1]):
            xp = xs[a]
            zp = zs[a]
            rp = rs[a] + skin
            if interior:
                count = _scan_range(
                    xs, zs, rs, order, a, xp, zp, rp, a + 1, cell_start[c + 2], 0.0, length, minimum_image,
                    out_index, out_shift, base, cap, count,
                )  # fmt: skip
                if cz + 1 < nz:
                    lo = cell_start[above - 1]
                    hi = cell_start[above + 2]
                    count = _scan_range(
                        xs, zs, rs, order, a, xp, zp, rp, lo, hi, 0.0, length, minimum_image,
                        out_index, out_shift, base, cap, count,
                    )  # fmt: skip
                continue
            # at the x edges: (0, 0) later entries, (+1, 0), (−1, +1), (0, +1), (+1, +1)
            for k in range(5):
                if k == 0:
                    ox, oz = 0, 0
                elif k == 1:
                    ox, oz = 1, 0
                elif k == 2:
                    ox, oz = -1, 1
                elif k == 3:
                    ox, oz = 0, 1
                else:
                    ox, oz = 1, 1
                if minimum_image and ox != 0:
                    continue
                ncx = cx + ox
                ncz = cz + oz
                if ncz >= nz:
                    continue
                shift = 0.0
                if ncx < 0 or ncx >= nx:
                    if not wrap:
                        continue
                    if ncx < 0:
                        ncx += nx
                        shift = -length
                    else:
                        ncx -= nx
                        shift = length
                nc = ncz * nx + ncx
                lo = a + 1 if k == 0 else cell_start[nc]
                count = _scan_range(
                    xs, zs, rs, order, a, xp, zp, rp, lo, cell_start[nc + 1], shift, length, minimum_image,
                    out_index, out_shift, base, cap, count,
                )  # fmt: skip
    return count


@njit
def cell_ordered(pf, n, order):
    """Copies (x, z, r) of the grains in cell order (``order``), for the scans."""
    xs = np.empty(n)
    zs = np.empty(n)
    rs = np.empty(n)
    for a in range(n):
        p = order[a]
        xs[a] = pf[X, p]
        zs[a] = pf[Z, p]
        rs[a] = pf[R, p]
    return xs, zs, rs


@njit
def pair_scratch(capacity, index_dtype):
    """Scratch for :func:`build_pairs`: (index (2, capacity), shift (capacity,))."""
    return np.empty((2, capacity), dtype=index_dtype), np.empty(capacity)


@njit
def build_pairs(state, skin, periodic, xmin, xmax, nx, nz, wrap, cell_start, order, scratch):
    """Half-stencil candidate pairs closer than r_p + r_q + skin, into ``scratch`` (:func:`pair_scratch`).

    Returns (n_pairs, scratch, state): the rows (p, q) in scratch[0], the periodic shift in
    scratch[1]; scratch and the state's pair arrays are grown (not filled) when too small.
    """
    n = state.particle_fields.shape[1]
    xs, zs, rs = cell_ordered(state.particle_fields, n, order)
    length = xmax - xmin
    minimum_image = periodic and not wrap
    cells = (0, nx * nz)
    cap = scratch[1].shape[0]
    npairs = scan_pairs(
        xs, zs, rs, order, skin, length, minimum_image, wrap, nx, nz, cell_start, cells, scratch, 0, cap
    )
    if npairs > state.pair_index.shape[1]:
        state = grown_pairs(state, npairs + npairs // 4)
    if npairs > cap:
        scratch = pair_scratch(state.pair_index.shape[1], state.pair_index.dtype)
        cap = scratch[1].shape[0]
        scan_pairs(xs, zs, rs, order, skin, length, minimum_image, wrap, nx, nz, cell_start, cells, scratch, 0, cap)
    return npairs, scratch, state


@njit
def brute_force_pairs(pf, n, reach_extra, periodic, xmin, xmax):
    """O(N²) reference: all pairs p < q closer than r_p + r_q + reach_extra (minimum image).

    Returns an (n_pairs, 2) int64 array of (p, q); a test oracle for :func:`build_pairs`.
    """
    x = pf[X]
    z = pf[Z]
    r = pf[R]
    length = xmax - xmin
    buf = []
    for p in range(n):
        for q in range(p + 1, n):
            dx = x[q] - x[p]
            if periodic:
                dx -= length * np.round(dx / length)
            dz = z[q] - z[p]
            cut = r[p] + r[q] + reach_extra
            if dx * dx + dz * dz < cut * cut:
                buf.append((p, q))
    out = np.empty((len(buf), 2), dtype=np.int64)
    for k in range(len(buf)):
        out[k, 0] = buf[k][0]
        out[k, 1] = buf[k][1]
    return out
