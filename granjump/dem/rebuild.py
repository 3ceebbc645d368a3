"""The neighbour rebuild: history to the slots, x wrapped, cell binning, a re-sort now and then, the new list.

Every ``resort_interval`` steps (checked at a rebuild) the particle rows are permuted into
cell order, with everything kept per row (slots, wall history, ids), for memory locality.
"""

from __future__ import annotations

import math

import numpy as np

from granjump.dem.history import history_to_slots, restore_history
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
    XREF,
    ZREF,
    X,
    Z,
)
from granjump.dem.neighbours import bin_particles, build_pairs, cell_grid
from granjump.jit import njit


@njit
def _permute_rows(arr, order, n):
    tmp = arr[order[:n]].copy()
    arr[:n] = tmp


@njit
def resort(state, order):
    """Permute the particle columns, slot rows and wall-history rows into ``order`` (in place)."""
    pf = state.particle_fields
    n = pf.shape[1]
    tmp = np.empty(n, dtype=np.float64)
    for f in range(N_FIELDS):
        row = pf[f]
        for k in range(n):
            tmp[k] = row[order[k]]
        row[:n] = tmp
    _permute_rows(state.particle_id, order, n)
    _permute_rows(state.slot_partner, order, n)
    _permute_rows(state.slot_tangential_force, order, n)
    _permute_rows(state.slot_normal_force, order, n)
    _permute_rows(state.slot_count, order, n)
    _permute_rows(state.wall_tangential_force, order, n)
    _permute_rows(state.wall_normal_force, order, n)
    _permute_rows(state.wall_touching, order, n)


@njit
def rebuild(state, parameters, r_max, scratch):
    """Move history to slots, wrap, bin, maybe re-sort, build the list (through ``scratch``,
    :func:`granjump.dem.neighbours.pair_scratch`), restore history.

    Returns (state, scratch): new arrays where the slots, the pair list or the scratch had to grow.
    """
    periodic = parameters[P_PERIODIC] != 0.0
    xmin = parameters[P_XMIN]
    xmax = parameters[P_XMAX]
    skin_len = parameters[P_SKIN]
    counters = state.counters
    state = history_to_slots(state)
    pf = state.particle_fields
    n = pf.shape[1]
    x = pf[X]
    if periodic:
        length = xmax - xmin
        for p in range(n):
            if x[p] < xmin or x[p] >= xmax:
                x[p] -= length * math.floor((x[p] - xmin) / length)
    x0, z0, wx, wz, nx, nz, wrap = cell_grid(pf, n, 2.0 * r_max + skin_len, periodic, xmin, xmax)
    cell_start = np.empty(nx * nz + 1, dtype=np.int64)
    order = np.empty(n, dtype=np.int64)
    bin_particles(pf, n, x0, z0, wx, wz, nx, nz, cell_start, order)
    if counters[C_SINCE_SORT] >= counters[C_RESORT_INTERVAL]:
        resort(state, order)
        for k in range(n):
            order[k] = k
        counters[C_SINCE_SORT] = 0
    npairs, scratch, state = build_pairs(
        state, skin_len, periodic, xmin, xmax, nx, nz, wrap, cell_start, order, scratch
    )
    restore_history(state, parameters, npairs, scratch[0], scratch[1])
    counters[C_NPAIRS] = npairs
    pf[XREF, :n] = pf[X, :n]
    pf[ZREF, :n] = pf[Z, :n]
    counters[C_REBUILDS] += 1
    counters[C_REBUILD] = 0
    return state, scratch
