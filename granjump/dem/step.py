"""The stepping kernel: many leapfrog steps in one Numba call.

Each step: (1) kick and drift (:mod:`granjump.dem.integrate`), with the spread of the
displacements since the last rebuild, and the moving walls' drift by V dt; (2) a neighbour
rebuild (:mod:`granjump.dem.rebuild`) when some grain has moved more than skin/2 relative to
a common shift (or when asked);
(3) the walls' candidate lists (:mod:`granjump.dem.wall_lists`) when they may have gone stale;
(4) pair and wall forces (:mod:`granjump.dem.forces`), with the overlap check.
"""

from __future__ import annotations

import math

import numpy as np

from granjump.dem.forces import pair_forces, report, wall_forces
from granjump.dem.integrate import drift_walls, fastest_wall, kick_drift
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
    S_CODE,
    R,
)
from granjump.dem.neighbours import pair_scratch
from granjump.dem.rebuild import rebuild
from granjump.dem.wall_lists import WALL_LIST_VALID, wall_lists
from granjump.jit import njit


@njit
def advance(state, parameters, n_steps, status, status_f):
    """Advance ``n_steps`` steps (see the module docstring).

    Returns (state, largest overlap ratio seen); the state's arrays are new objects only when
    they had to grow. On a blow-up ``status`` holds [code, internal index, partner key, step]
    and ``status_f[0]`` the overlap ratio, and the run stops after that step
    (counters[C_STEP] is the last completed step).
    """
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
    # wall candidate lists, made at this call's first step (walls may be moved between calls)
    # and at each rebuild, and again when some grain's displacement plus the walls' travel since
    # may reach WALL_LIST_VALID · margin
    margin = parameters_skin if parameters_skin > 0.0 else 0.5 * r_max
    n_walls = state.walls.shape[0]
    wall_list = np.empty((n_walls, n), dtype=np.int64)
    wall_count = np.zeros(n_walls, dtype=np.int64)
    wall_lists_made = False
    moved_at_lists = 0.0
    wall_step = fastest_wall(state.walls) * parameters[P_DT]  # the farthest any wall goes in a step
    wall_travel = 0.0  # since the lists were made
    scratch = pair_scratch(state.pair_index.shape[1], state.pair_index.dtype)  # the rebuilds' candidates
    for _ in range(n_steps):
        step = counters[C_STEP] + 1
        spread2, moved2, bad = kick_drift(state.particle_fields, parameters)
        drift_walls(state.walls, parameters[P_DT])
        wall_travel += wall_step
        if bad >= 0:
            report(status, status_f, BLOWUP_NAN, bad, EMPTY, step, 0.0)
            counters[C_STEP] = step
            break
        counters[C_SINCE_SORT] += 1
        if counters[C_REBUILD] != 0 or spread2 > half_skin2 or half_skin2 == 0.0:
            state, scratch = rebuild(state, parameters, r_max, scratch)
            wall_lists_made = False
            moved2 = 0.0  # the rebuild took the positions as the new reference
        moved = math.sqrt(moved2)
        if not wall_lists_made or moved + moved_at_lists + wall_travel >= WALL_LIST_VALID * margin:
            wall_lists(state, parameters, wall_list, wall_count, margin, r_max)
            wall_lists_made = True
            moved_at_lists = moved
            wall_travel = 0.0
        worst = max(worst, pair_forces(state, parameters, counters[C_NPAIRS], step, status, status_f))
        worst = max(worst, wall_forces(state, parameters, wall_list, wall_count, r_max, step, status, status_f))
        counters[C_STEP] = step
        if status[S_CODE] != OK:
            break
    return state, worst
