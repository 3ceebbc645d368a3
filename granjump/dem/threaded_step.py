"""The stepping kernel on several threads: :func:`granjump.dem.step.advance`'s steps, bit for bit.

Each step: the kick-drift by regions (a thread kicks the grains of the x-band whose pairs it
computes, so they stay in its core's cache; the displacement extremes and first non-finite
row are minima and maxima over the regions), the moving walls' drift, a rebuild when the serial kernel
would make one (:mod:`granjump.dem.threaded_rebuild`), the walls' candidate flags per grain
(the serial lists' rule, made at the same steps), then the pair and grain phases of
:mod:`granjump.dem.threaded_forces`. No float is summed across threads, so the state after a
step is the serial kernel's whatever the number of threads.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from granjump.dem.forces import report
from granjump.dem.geometry import period_of, segment_box, wall_shape
from granjump.dem.incidence import build_incidence
from granjump.dem.integrate import drift_walls, fastest_wall, kick_drift_range, spread_and_reach
from granjump.dem.layout import (
    BLOWUP_NAN,
    C_NPAIRS,
    C_REBUILD,
    C_SINCE_SORT,
    C_STEP,
    EMPTY,
    OK,
    P_DT,
    P_SKIN,
    PAIR_A,
    PAIR_B,
    S_CODE,
    R,
    X,
    Z,
)
from granjump.dem.regions import EDGE, homes, region_runs, thread_pairs, x_regions
from granjump.dem.threaded_forces import (
    GATHER_FIELDS,
    from_thread_order,
    grain_phase,
    pair_phase,
    thread_order_room,
    to_thread_order,
)
from granjump.dem.threaded_rebuild import rebuild_threaded
from granjump.dem.wall_lists import WALL_LIST_VALID, near_wall
from granjump.jit import njit


@njit(parallel=True)
def kick_drift_threaded(particle_fields, parameters, runs):
    """:func:`granjump.dem.integrate.kick_drift` by regions (``runs``, :func:`.regions.region_runs`):
    (h², D², first non-finite row or −1)."""
    run_first, run_end, run_start = runs
    n_regions = run_start.shape[0] - 1
    extremes = np.empty((n_regions, 4))
    first_bad = np.empty(n_regions, dtype=np.int64)
    for t in prange(n_regions):
        t_lo_x = math.inf
        t_hi_x = -math.inf
        t_lo_z = math.inf
        t_hi_z = -math.inf
        t_bad = -1
        for j in range(run_start[t], run_start[t + 1]):
            b_lo_x, b_hi_x, b_lo_z, b_hi_z, b_bad = kick_drift_range(
                particle_fields, parameters, run_first[j], run_end[j]
            )
            t_lo_x = min(t_lo_x, b_lo_x)
            t_hi_x = max(t_hi_x, b_hi_x)
            t_lo_z = min(t_lo_z, b_lo_z)
            t_hi_z = max(t_hi_z, b_hi_z)
            if b_bad >= 0 and (t_bad < 0 or b_bad < t_bad):
                t_bad = b_bad
        extremes[t, 0] = t_lo_x
        extremes[t, 1] = t_hi_x
        extremes[t, 2] = t_lo_z
        extremes[t, 3] = t_hi_z
        first_bad[t] = t_bad
    lo_x = math.inf
    hi_x = -math.inf
    lo_z = math.inf
    hi_z = -math.inf
    bad = -1
    for t in range(n_regions):
        lo_x = min(lo_x, extremes[t, 0])
        hi_x = max(hi_x, extremes[t, 1])
        lo_z = min(lo_z, extremes[t, 2])
        hi_z = max(hi_z, extremes[t, 3])
        if first_bad[t] >= 0 and (bad < 0 or first_bad[t] < bad):
            bad = first_bad[t]  # the smallest row, as the serial loop finds it
    spread2, reach2 = spread_and_reach(lo_x, hi_x, lo_z, hi_z)
    return spread2, reach2, bad


@njit(parallel=True)
def wall_candidates_threaded(state, parameters, candidate, margin, r_max, home, runs):
    """:func:`granjump.dem.wall_lists.wall_lists` as per-grain flags, candidate[p, k] = 1 near wall k,
    by regions (``runs``); returns the rows the grain phase visits, the edge grains and those
    near a wall, as (start, rows): region t's are rows[start[t]:start[t + 1]], increasing."""
    period = period_of(parameters)
    pf = state.particle_fields
    n = pf.shape[1]
    x = pf[X]
    z = pf[Z]
    r = pf[R]
    walls = state.walls
    n_walls = walls.shape[0]
    box = np.empty((n_walls, 4))
    for k in range(n_walls):
        box[k, 0], box[k, 1], box[k, 2], box[k, 3] = segment_box(wall_shape(walls, k), r_max + margin, period)
    touching = state.wall_touching
    wft = state.wall_tangential_force
    wfn = state.wall_normal_force
    run_first, run_end, run_start = runs
    n_regions = run_start.shape[0] - 1
    flags = np.empty(n, dtype=np.bool_)
    counts = np.zeros(n_regions + 1, dtype=np.int64)
    for t in prange(n_regions):
        c = 0
        for j in range(run_start[t], run_start[t + 1]):
            for p in range(np.uint64(run_first[j]), np.uint64(run_end[j])):  # (unsigned: no wrap-around)
                visit = home[p] == EDGE
                for k in range(n_walls):
                    shape = wall_shape(walls, k)
                    if near_wall(shape, x[p], z[p], r[p], box[k, 0], box[k, 1], box[k, 2], box[k, 3], period, margin):
                        candidate[p, k] = 1
                        visit = True
                    else:
                        candidate[p, k] = 0
                        if touching[p, k] != 0:
                            touching[p, k] = 0
                            wft[p, k] = 0.0
                            wfn[p, k] = 0.0
                flags[p] = visit
                c += visit
        counts[t + 1] = c
    for t in range(n_regions):
        counts[t + 1] += counts[t]
    rows = np.empty(counts[n_regions], dtype=np.uint32)  # (unsigned: no wrap-around where they index)
    for t in prange(n_regions):
        at = counts[t]
        for j in range(run_start[t], run_start[t + 1]):
            for p in range(run_first[j], run_end[j]):
                if flags[p]:
                    rows[at] = p
                    at += 1
    return counts, rows


@njit
def share_pairs(state, npairs, start, entries, n_blocks):
    """The threads' shares: ((start, pairs) per region, home, slot, n_slots, row runs); see :mod:`.regions`."""
    region = x_regions(state.particle_fields, start, n_blocks, n_blocks)
    owned = thread_pairs(state.pair_index, npairs, region, n_blocks, n_blocks)
    home, slot, n_slots = homes(state.pair_index, npairs, region, start, entries, n_blocks)
    return owned, home, slot, n_slots, region_runs(region, n_blocks)


@njit
def advance_threaded(state, parameters, n_steps, status, status_f, n_blocks):
    """:func:`granjump.dem.step.advance` on ``n_blocks`` blocks (one per thread; same arguments and result)."""
    parameters_skin = parameters[P_SKIN]
    half_skin2 = 0.25 * parameters_skin * parameters_skin
    counters = state.counters
    status[S_CODE] = OK
    worst = 0.0
    pf = state.particle_fields
    n = pf.shape[1]
    if n == 0:
        counters[C_STEP] += n_steps
        return state, worst
    r_max = pf[R, :n].max()
    margin = parameters_skin if parameters_skin > 0.0 else 0.5 * r_max
    n_walls = state.walls.shape[0]
    candidate = np.zeros((n, n_walls), dtype=np.int8)
    visit = (np.zeros(n_blocks + 1, dtype=np.int64), np.zeros(0, dtype=np.uint32))
    wall_lists_made = False
    moved_at_lists = 0.0
    wall_step = fastest_wall(state.walls) * parameters[P_DT]
    wall_travel = 0.0
    start, entries = build_incidence(state.pair_index, counters[C_NPAIRS], n, n_blocks)
    owned, home, slot, n_slots, runs = share_pairs(state, counters[C_NPAIRS], start, entries, n_blocks)
    room = thread_order_room(counters[C_NPAIRS] + counters[C_NPAIRS] // 4)
    work, room = to_thread_order(state, owned, slot, n_blocks, room)
    gathered = np.full((n_slots, GATHER_FIELDS), -0.0)
    added = np.zeros(counters[C_NPAIRS], dtype=np.int8)
    for _ in range(n_steps):
        step = counters[C_STEP] + 1
        spread2, moved2, bad = kick_drift_threaded(state.particle_fields, parameters, runs)
        drift_walls(state.walls, parameters[P_DT])
        wall_travel += wall_step
        if bad >= 0:
            report(status, status_f, BLOWUP_NAN, bad, EMPTY, step, 0.0)
            counters[C_STEP] = step
            break
        counters[C_SINCE_SORT] += 1
        if counters[C_REBUILD] != 0 or spread2 > half_skin2 or half_skin2 == 0.0:
            from_thread_order(state, owned, work, n_blocks)
            share = (work, owned[0], home)
            state, start, entries = rebuild_threaded(state, parameters, r_max, start, entries, share, n_blocks)
            owned, home, slot, n_slots, runs = share_pairs(state, counters[C_NPAIRS], start, entries, n_blocks)
            work, room = to_thread_order(state, owned, slot, n_blocks, room)
            gathered = np.full((n_slots, GATHER_FIELDS), -0.0)
            added = np.zeros(counters[C_NPAIRS], dtype=np.int8)
            wall_lists_made = False
            moved2 = 0.0  # the rebuild took the positions as the new reference
        moved = math.sqrt(moved2)
        if not wall_lists_made or moved + moved_at_lists + wall_travel >= WALL_LIST_VALID * margin:
            visit = wall_candidates_threaded(state, parameters, candidate, margin, r_max, home, runs)
            wall_lists_made = True
            moved_at_lists = moved
            wall_travel = 0.0
        worst_pairs, k_event, code, ratio = pair_phase(state, parameters, owned, work, gathered, added, n_blocks)
        if k_event >= 0:
            a = state.pair_index[PAIR_A, k_event]
            b = state.pair_index[PAIR_B, k_event]
            report(status, status_f, code, a, state.particle_id[b], step, ratio)
        worst = max(worst, worst_pairs)
        worst_walls, row, wall, code, ratio = grain_phase(
            state, parameters, visit, start, home, slot, entries, gathered, candidate, r_max
        )
        if row >= 0:
            report(status, status_f, code, row, -1 - wall, step, ratio)
        worst = max(worst, worst_walls)
        counters[C_STEP] = step
        if status[S_CODE] != OK:
            break
    from_thread_order(state, owned, work, n_blocks)
    return state, worst
