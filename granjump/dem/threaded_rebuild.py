"""The neighbour rebuild on several threads, with the serial rebuild's result exactly.

The same steps as :func:`granjump.dem.rebuild.rebuild`: each touching pair's history parked
in its owner's slots (by region: each thread its home grains' pairs in its own order, then
the edge grains through the incidence table; in increasing pair index, as the serial loop
does), x wrapped, the grains binned (serial: one counting sort), a re-sort now
and then, the half-stencil scan (by blocks of cells, balanced by their candidates; the blocks'
pairs follow each other in cell order), each new pair's history taken back, and the stable
partition touching-first (per block counts, then a scatter). The new incidence table is
returned with the state.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from granjump.dem.blocks import block
from granjump.dem.history import parked_range, place_pairs
from granjump.dem.incidence import build_incidence
from granjump.dem.layout import (
    C_NPAIRS,
    C_REBUILD,
    C_REBUILDS,
    C_RESORT_INTERVAL,
    C_SINCE_SORT,
    N_FIELDS,
    P_PERIODIC,
    P_SKIN,
    P_XMAX,
    P_XMIN,
    PAIR_A,
    PAIR_B,
    PAIR_FN,
    PAIR_FT,
    XREF,
    ZREF,
    M,
    R,
    X,
    Z,
)
from granjump.dem.neighbours import bin_particles, cell_ordered, grid_over, scan_pairs
from granjump.dem.regions import EDGE
from granjump.dem.state import grown_pairs, grown_slots
from granjump.jit import njit

#: first guess of a block's pairs per grain over the last list's (a block that overflows is scanned again)
_PAIRS_GUESS = 1.25
_PAIRS_SPARE = 2.0


@njit(parallel=True)
def _park_by_region(state, work, owned_start, home, start, entries, n_blocks):
    """Each touching pair's history into its smaller-id grain's slots, in increasing pair index.

    A grain with a home (:mod:`granjump.dem.regions`) has all its pairs in its region, where
    they are in increasing index: the region's thread parks them from the threads' order
    (``work``, the history of the last step). The edge grains' pairs, in several regions, go
    after, grain by grain through the incidence table (from the state's list, which holds the
    same history). Sets the slot counts; writes only the slots that exist and returns the
    most any grain needs.
    """
    index, fields, work_touching, _slots, _edge = work
    pid = state.particle_id
    n = pid.shape[0]
    pi = state.pair_index[PAIR_A]
    pj = state.pair_index[PAIR_B]
    touching = state.pair_touching
    count = state.slot_count
    partner = state.slot_partner
    slot_ft = state.slot_tangential_force
    slot_fn = state.slot_normal_force
    pft = state.pair_fields[PAIR_FT]
    pfn = state.pair_fields[PAIR_FN]
    width = partner.shape[1]
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for p in range(first, end):
            count[p] = 0
    n_regions = owned_start.shape[0] - 1
    most_of = np.zeros(n_regions + n_blocks, dtype=np.int64)
    for t in prange(n_regions):
        most_t = 0
        for i in range(owned_start[t], owned_start[t + 1]):
            if work_touching[i] == 0:
                continue
            a = index[i, 0]
            b = index[i, 1]
            if pid[b] < pid[a]:
                a, b = b, a
            if home[a] == EDGE:
                continue
            c = count[a]
            if c < width:
                partner[a, c] = pid[b]
                slot_ft[a, c] = fields[i, PAIR_FT]
                slot_fn[a, c] = fields[i, PAIR_FN]
            count[a] = c + 1
            most_t = max(most_t, c + 1)
        most_of[t] = most_t
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        most_blk = 0
        for p in range(first, end):
            if home[p] != EDGE:
                continue
            c = 0
            key = pid[p]
            for q in range(start[p], start[p + 1]):
                e = entries[q]
                k = e >> 1
                if touching[k] == 0:
                    continue
                other = pj[k] if e & 1 == 0 else pi[k]
                if key < pid[other]:
                    if c < width:
                        partner[p, c] = pid[other]
                        slot_ft[p, c] = pft[k]
                        slot_fn[p, c] = pfn[k]
                    c += 1
            count[p] = c
            most_blk = max(most_blk, c)
        most_of[n_regions + blk] = most_blk
    return most_of.max()


@njit
def history_to_slots_threaded(state, work, owned_start, home, start, entries, n_blocks):
    """:func:`granjump.dem.history.history_to_slots` by regions (one pass, a second one only when
    some grain needed more slots than there were)."""
    most = _park_by_region(state, work, owned_start, home, start, entries, n_blocks)
    if most > state.slot_partner.shape[1]:
        state = grown_slots(state, max(most, 2 * state.slot_partner.shape[1]))
        _park_by_region(state, work, owned_start, home, start, entries, n_blocks)
    return state


@njit(parallel=True)
def _permute_1d(arr, order, n, n_blocks):
    tmp = np.empty(n, dtype=arr.dtype)
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for k in range(first, end):
            tmp[k] = arr[order[k]]
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for k in range(first, end):
            arr[k] = tmp[k]


@njit(parallel=True)
def _permute_2d(arr, order, n, n_blocks):
    width = arr.shape[1]
    tmp = np.empty((n, width), dtype=arr.dtype)
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for k in range(first, end):
            for j in range(width):
                tmp[k, j] = arr[order[k], j]
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for k in range(first, end):
            for j in range(width):
                arr[k, j] = tmp[k, j]


@njit
def resort_threaded(state, order, n_blocks):
    """:func:`granjump.dem.rebuild.resort` on several threads."""
    pf = state.particle_fields
    n = pf.shape[1]
    for f in range(N_FIELDS):
        _permute_1d(pf[f], order, n, n_blocks)
    _permute_1d(state.particle_id, order, n, n_blocks)
    _permute_2d(state.slot_partner, order, n, n_blocks)
    _permute_2d(state.slot_tangential_force, order, n, n_blocks)
    _permute_2d(state.slot_normal_force, order, n, n_blocks)
    _permute_1d(state.slot_count, order, n, n_blocks)
    _permute_2d(state.wall_tangential_force, order, n, n_blocks)
    _permute_2d(state.wall_normal_force, order, n, n_blocks)
    _permute_2d(state.wall_touching, order, n, n_blocks)


@njit(parallel=True)
def _wrap_and_bounds(pf, periodic, xmin, xmax, n_blocks):
    """Wrap x into the periodic box (as the serial rebuild does); returns the centres' extremes."""
    n = pf.shape[1]
    x = pf[X]
    z = pf[Z]
    bounds = np.empty((n_blocks, 4))
    length = xmax - xmin
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        b_xlo = math.inf
        b_xhi = -math.inf
        b_zlo = math.inf
        b_zhi = -math.inf
        for p in range(first, end):
            if periodic and (x[p] < xmin or x[p] >= xmax):
                x[p] -= length * math.floor((x[p] - xmin) / length)
            b_xlo = min(b_xlo, x[p])
            b_xhi = max(b_xhi, x[p])
            b_zlo = min(b_zlo, z[p])
            b_zhi = max(b_zhi, z[p])
        bounds[blk, 0] = b_xlo
        bounds[blk, 1] = b_xhi
        bounds[blk, 2] = b_zlo
        bounds[blk, 3] = b_zhi
    xlo = math.inf
    xhi = -math.inf
    zlo = math.inf
    zhi = -math.inf
    for blk in range(n_blocks):
        xlo = min(xlo, bounds[blk, 0])
        xhi = max(xhi, bounds[blk, 1])
        zlo = min(zlo, bounds[blk, 2])
        zhi = max(zhi, bounds[blk, 3])
    return xlo, xhi, zlo, zhi


@njit(parallel=True)
def _cell_blocks(cell_start, nx, nz, n_blocks):
    """Cell ranges (n_blocks + 1,) splitting the scan into blocks of nearly equal work.

    A cell's work is its grains' candidates: each grain meets the later grains of its cell and
    those of the next cell along x and of the three cells above (the interior stencil of
    :func:`granjump.dem.neighbours.scan_pairs`), plus one for the grain itself. A dense bed
    under a loose surface has many more candidates per grain than the surface.
    """
    n_cells = nx * nz
    work = np.empty(n_cells + 1)
    work[0] = 0.0
    for blk in prange(n_blocks):
        first, end = block(n_cells, n_blocks, blk)
        for c in range(first, end):
            here = cell_start[c + 1] - cell_start[c]
            beside = cell_start[min(c + 2, n_cells)] - cell_start[c + 1]
            above = 0
            if c + nx < n_cells:
                above = cell_start[min(c + nx + 2, n_cells)] - cell_start[max(c + nx - 1, 0)]
            work[c + 1] = here * (1.0 + 0.5 * (here - 1) + beside + above)
    for c in range(n_cells):
        work[c + 1] += work[c]
    bounds = np.empty(n_blocks + 1, dtype=np.int64)
    bounds[0] = 0
    c = 0
    for blk in range(1, n_blocks):
        target = blk * work[n_cells] / n_blocks
        while c < n_cells and work[c] < target:
            c += 1
        bounds[blk] = c
    bounds[n_blocks] = n_cells
    return bounds


@njit(parallel=True)
def _scan_blocks(
    xs, zs, rs, order, skin, length, minimum_image, wrap, nx, nz, cell_start, cells, base, cap, out, counts
):
    n_blocks = counts.shape[0]
    for blk in prange(n_blocks):
        counts[blk] = scan_pairs(
            xs, zs, rs, order, skin, length, minimum_image, wrap, nx, nz, cell_start,
            (cells[blk], cells[blk + 1]), out, base[blk], cap[blk],
        )  # fmt: skip


@njit
def build_pairs_threaded(state, skin, periodic, xmin, xmax, nx, nz, wrap, cell_start, order, n_blocks):
    """The serial scan's pairs, in its order, by blocks of cells: (counts, bases, scratch index, scratch shift)."""
    pf = state.particle_fields
    n = pf.shape[1]
    xs, zs, rs = cell_ordered(pf, n, order)
    length = xmax - xmin
    minimum_image = periodic and not wrap
    cells = _cell_blocks(cell_start, nx, nz, n_blocks)
    per_grain = _PAIRS_GUESS * state.counters[C_NPAIRS] / max(n, 1) + _PAIRS_SPARE
    cap = np.empty(n_blocks, dtype=np.int64)
    for blk in range(n_blocks):
        cap[blk] = int(per_grain * (cell_start[cells[blk + 1]] - cell_start[cells[blk]])) + 16
    counts = np.zeros(n_blocks, dtype=np.int64)
    for _attempt in range(2):  # a guess, then the exact sizes if a block overflowed
        base = np.zeros(n_blocks, dtype=np.int64)
        for blk in range(1, n_blocks):
            base[blk] = base[blk - 1] + cap[blk - 1]
        total = base[n_blocks - 1] + cap[n_blocks - 1]
        scratch_index = np.empty((2, total), dtype=state.pair_index.dtype)
        scratch_shift = np.empty(total)
        out = (scratch_index, scratch_shift)
        _scan_blocks(
            xs, zs, rs, order, skin, length, minimum_image, wrap, nx, nz, cell_start, cells, base, cap, out, counts
        )
        overflow = False
        for blk in range(n_blocks):
            if counts[blk] > cap[blk]:
                overflow = True
        if not overflow:
            return counts, base, scratch_index, scratch_shift
        for blk in range(n_blocks):
            cap[blk] = max(counts[blk], 1)  # exact now
    return counts, base, scratch_index, scratch_shift


@njit(parallel=True)
def restore_history_threaded(state, parameters, counts, base, scratch_index, scratch_shift, n_blocks):
    """:func:`granjump.dem.history.restore_history` from the blocks' scratch pairs into the state's list.

    Returns the number of pairs and the state (with room for them).
    """
    n_blk = counts.shape[0]
    offset = np.zeros(n_blk + 1, dtype=np.int64)
    for blk in range(n_blk):
        offset[blk + 1] = offset[blk] + counts[blk]
    npairs = offset[n_blk]
    if npairs > state.pair_index.shape[1]:
        state = grown_pairs(state, npairs + npairs // 4)
    touch = np.empty(npairs, dtype=np.bool_)
    hist = np.empty((npairs, 3))
    heads = np.zeros(n_blk, dtype=np.int64)
    # (no named tuple inside a prange loop: numba 0.68 cannot lower one there)
    partner = state.slot_partner
    slot_ft = state.slot_tangential_force
    slot_fn = state.slot_normal_force
    slot_count = state.slot_count
    pid = state.particle_id
    r = state.particle_fields[R]
    m = state.particle_fields[M]
    for blk in prange(n_blk):
        slots = (partner, slot_ft, slot_fn, slot_count)
        parked_range(
            slots, pid, r, m, parameters, scratch_index, base[blk], base[blk] + counts[blk], touch, hist, offset[blk]
        )
        h_blk = 0
        for j in range(counts[blk]):
            if touch[offset[blk] + j]:
                h_blk += 1
        heads[blk] = h_blk
    head_at = np.zeros(n_blk, dtype=np.int64)
    rest_at = np.zeros(n_blk, dtype=np.int64)
    total_touching = 0
    for blk in range(n_blk):
        total_touching += heads[blk]
    h = 0
    rest = total_touching
    for blk in range(n_blk):
        head_at[blk] = h
        rest_at[blk] = rest
        h += heads[blk]
        rest += counts[blk] - heads[blk]
    pair_index = state.pair_index
    pair_fields = state.pair_fields
    pair_touching = state.pair_touching
    for blk in prange(n_blk):
        place_pairs(
            pair_index, pair_fields, pair_touching, scratch_index, scratch_shift, touch, hist,
            base[blk], offset[blk], counts[blk], head_at[blk], rest_at[blk],
        )  # fmt: skip
    return npairs, state


@njit(parallel=True)
def _set_reference(pf, n_blocks):
    n = pf.shape[1]
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for p in range(first, end):
            pf[XREF, p] = pf[X, p]
            pf[ZREF, p] = pf[Z, p]


@njit
def rebuild_threaded(state, parameters, r_max, start, entries, share, n_blocks):
    """:func:`granjump.dem.rebuild.rebuild` on several threads; returns (state, start, entries) of the new list.

    ``share`` = (work, region starts, home) of the list being replaced: the pairs in the
    threads' order (their history written back to the state's list too) and each grain's home.
    """
    periodic = parameters[P_PERIODIC] != 0.0
    xmin = parameters[P_XMIN]
    xmax = parameters[P_XMAX]
    skin_len = parameters[P_SKIN]
    counters = state.counters
    work, owned_start, home = share
    state = history_to_slots_threaded(state, work, owned_start, home, start, entries, n_blocks)
    pf = state.particle_fields
    n = pf.shape[1]
    xlo, xhi, zlo, zhi = _wrap_and_bounds(pf, periodic, xmin, xmax, n_blocks)
    x0, z0, wx, wz, nx, nz, wrap = grid_over(n, xlo, xhi, zlo, zhi, 2.0 * r_max + skin_len, periodic, xmin, xmax)
    cell_start = np.empty(nx * nz + 1, dtype=np.int64)
    order = np.empty(n, dtype=np.int64)
    bin_particles(pf, n, x0, z0, wx, wz, nx, nz, cell_start, order)
    if counters[C_SINCE_SORT] >= counters[C_RESORT_INTERVAL]:
        resort_threaded(state, order, n_blocks)
        for k in range(n):
            order[k] = k
        counters[C_SINCE_SORT] = 0
    counts, base, scratch_index, scratch_shift = build_pairs_threaded(
        state, skin_len, periodic, xmin, xmax, nx, nz, wrap, cell_start, order, n_blocks
    )
    npairs, state = restore_history_threaded(state, parameters, counts, base, scratch_index, scratch_shift, n_blocks)
    counters[C_NPAIRS] = npairs
    _set_reference(pf, n_blocks)
    counters[C_REBUILDS] += 1
    counters[C_REBUILD] = 0
    start, entries = build_incidence(state.pair_index, npairs, n, n_blocks)
    return state, start, entries
