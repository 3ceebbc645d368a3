"""Contact forces on several threads, without a shared write and in the serial kernel's order.

Pair phase (one region per thread, :mod:`granjump.dem.regions`): each thread goes through its
pairs in increasing pair index, computes each contact once (the serial kernel's arithmetic,
:func:`granjump.dem.contact_law.pair_force`) and updates its history. A grain whose every pair
is this thread's (its home) gets the force added directly, as the serial kernel does. For a
grain at a region's edge, what the pair adds is written at the grain's entry of the incidence
table (:mod:`granjump.dem.incidence`; ``slot`` maps the entries of edge grains to rows of
``gathered``): ``gathered[slot[2k]]`` = (F_x, F_z, −l_a F_t) for a, ``gathered[slot[2k + 1]]``
= (−F_x, −F_z, −l_b F_t) for b; a pair that adds nothing this step holds (−0.0, −0.0, −0.0),
because x + (−0.0) = x exactly for every x, ±0 included (a +0.0 would turn −0.0 into +0.0),
and x − y = x + (−y) exactly. Grain phase (blocks of the grains at an edge or near a wall):
an edge grain adds its entries in order, i.e. in increasing pair index; then each meets its
candidate walls in wall order (:func:`granjump.dem.contact_law.wall_force`; wall history is
per grain) and writes its force once. Every grain's additions are the serial kernel's, in
the serial kernel's order, so the forces are bit-identical to it whatever the thread count.

Reductions are maxima and minima only: the largest overlap ratio, and the first blow-up in
the serial kernel's order (smallest pair index; then smallest wall, then row).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from granjump.dem.blocks import block
from granjump.dem.contact_law import dashpot, pair_force, pair_stiffness, wall_force, wall_stiffness
from granjump.dem.forces import (
    largest_overlap,
    pair_diverged,
    pair_event,
    segment_contact_face,
    wall_event,
    wall_setup,
)
from granjump.dem.geometry import period_of, wall_geometry, wall_shape
from granjump.dem.layout import (
    FX,
    FZ,
    OK,
    P_DAMPING_RATIO,
    P_DT,
    P_KN,
    P_MAXOV,
    P_MIN_FRICTION,
    P_MU,
    P_NU,
    P_RADIUS_STIFF,
    P_WALL_HALF_MASS,
    P_YOUNG,
    PAIR_A,
    PAIR_B,
    PAIR_DASHPOT,
    PAIR_FIELDS,
    PAIR_FN,
    PAIR_FT,
    PAIR_SHIFT,
    TQ,
    VX,
    VZ,
    M,
    R,
    W,
    X,
    Z,
)
from granjump.dem.regions import EDGE
from granjump.jit import njit

#: columns of a gathered entry: what a pair adds to one of its grains' F_x, F_z, τ
GATHER_FIELDS = 3


@njit
def _gather(gathered, q, fx, fz, tq):
    """An edge grain's entry q: what a pair adds to it (a call, kept out of the hot loop's registers)."""
    gathered[q, 0] = fx
    gathered[q, 1] = fz
    gathered[q, 2] = tq


@njit
def _ungather(gathered, slots):
    """A pair adds nothing to its edge grains any more: their entries (``slots``, −1: none) back to −0.0."""
    for side in range(2):
        q = slots[side]
        if q >= 0:
            for c in range(GATHER_FIELDS):
                gathered[q, c] = -0.0


@njit
def thread_order_room(n_pairs):
    """Room for ``n_pairs`` pairs in the threads' order: (index, fields, touching, slots, edge), uninitialised.

    A call's rebuilds reuse it (:func:`to_thread_order`): megabytes allocated at every
    rebuild would be fresh pages for the kernel to fault in at every rebuild.
    """
    return (
        np.empty((n_pairs, 2), dtype=np.uint32),
        np.empty((n_pairs, PAIR_FIELDS)),
        np.empty(n_pairs, dtype=np.int8),
        np.empty((n_pairs, 2), dtype=np.int32),
        np.empty(n_pairs, dtype=np.int8),
    )


@njit(parallel=True)
def to_thread_order(state, owned, slot, n_blocks, room):
    """The pair list in the threads' order (region after region): ((index, fields, touching, slots, edge), room).

    The five are the first rows of ``room`` (:func:`thread_order_room`), a larger room where
    it was too small.

    The pair phase walks its region's pairs contiguously there (a walk through an index
    array would cost a third more), a pair's rows (a, b as unsigned, no negative-index
    wrap-around) and fields (shift, c_n, F_t, F_n) side by side (two base pointers, not six,
    in a loop short of registers); the history goes back with :func:`from_thread_order`.
    slots[i] = the gathered rows of the pair's a and b (−1 for a grain with a home); edge[i] =
    1 if its a is an edge grain + 2 if its b is.
    """
    _owned_start, owned_pairs = owned
    n_work = owned_pairs.shape[0]
    if room[0].shape[0] < n_work:
        room = thread_order_room(n_work + n_work // 4)
    index = room[0][:n_work]
    fields = room[1][:n_work]
    touching = room[2][:n_work]
    slots = room[3][:n_work]
    edge = room[4][:n_work]
    # (the state's arrays taken out first: a named tuple must not enter a prange loop in numba 0.68)
    pair_index = state.pair_index
    pair_fields = state.pair_fields
    pair_touching = state.pair_touching
    for blk in prange(n_blocks):
        first, end = block(n_work, n_blocks, blk)
        for i in range(first, end):
            k = owned_pairs[i]
            index[i, 0] = pair_index[PAIR_A, k]
            index[i, 1] = pair_index[PAIR_B, k]
            for f in range(PAIR_FIELDS):
                fields[i, f] = pair_fields[f, k]
            touching[i] = pair_touching[k]
            slots[i, 0] = slot[2 * k]
            slots[i, 1] = slot[2 * k + 1]
            edge[i] = (1 if slot[2 * k] >= 0 else 0) + (2 if slot[2 * k + 1] >= 0 else 0)
    return (index, fields, touching, slots, edge), room


@njit(parallel=True)
def from_thread_order(state, owned, work, n_blocks):
    """The history (F_t, F_n, touching) of the threads' order back into the state's pair list."""
    _owned_start, owned_pairs = owned
    _index, fields, touching, _slots, _edge = work
    n_work = owned_pairs.shape[0]
    pair_fields = state.pair_fields
    pair_touching = state.pair_touching
    for blk in prange(n_blocks):
        first, end = block(n_work, n_blocks, blk)
        for i in range(first, end):
            k = owned_pairs[i]
            pair_fields[PAIR_FT, k] = fields[i, PAIR_FT]
            pair_fields[PAIR_FN, k] = fields[i, PAIR_FN]
            pair_touching[k] = touching[i]


@njit
def pair_run(pf, pairs, gathered, constants):
    """One thread's pairs (views starting at its first): contacts, history, forces (see the module).

    ``pf`` the particle fields; ``pairs`` = (index, fields, touching, slots, added, edge) of
    this region's pairs, in increasing pair index (see :func:`to_thread_order`);
    edge[k] = 1 if a is an edge grain + 2 if b is. A pair of two home grains (edge 0, nearly
    all) runs the serial kernel's loop body; the others add to their edge grains' gathered
    rows. Returns (largest δ / r_min, index of the first event in this run or −1, its code,
    its ratio).
    """
    x = pf[X]
    z = pf[Z]
    vx = pf[VX]
    vz = pf[VZ]
    w = pf[W]
    fx = pf[FX]
    fz = pf[FZ]
    tq = pf[TQ]
    r = pf[R]
    index, fields, touching, slots, added, edge = pairs
    dt, kn_nom, young, nu, mu, maxov, radius_stiff = constants
    worst = 0.0
    cut = 0.0
    event = -1
    event_code = OK
    event_ratio = 0.0
    cur = -1  # the a of the current run of pairs
    held = False  # whether its sums are held in (sx, sz, st): it is a home grain of this thread
    sx = 0.0
    sz = 0.0
    st = 0.0
    xa = 0.0
    za = 0.0
    ra = 0.0
    for k in range(index.shape[0]):
        a = index[k, 0]
        if a != cur:
            if held:
                fx[cur] = sx
                fz[cur] = sz
                tq[cur] = st
            cur = a
            held = (edge[k] & 1) == 0
            if held:
                sx = fx[a]
                sz = fz[a]
                st = tq[a]
            xa = x[a]
            za = z[a]
            ra = r[a]
        b = index[k, 1]
        dx = x[b] + fields[k, PAIR_SHIFT] - xa
        dz = z[b] - za
        rb = r[b]
        rsum = ra + rb
        d2 = dx * dx + dz * dz
        if d2 >= rsum * rsum:
            if touching[k] != 0:
                touching[k] = 0
                fields[k, PAIR_FT] = 0.0
                fields[k, PAIR_FN] = 0.0
            if edge[k] != 0 and added[k] != 0:  # it added to an edge grain last step, nothing now
                _ungather(gathered, slots[k])
                added[k] = 0
            continue
        d = math.sqrt(d2)
        delta = rsum - d
        rmin = min(ra, rb)
        worst, cut = largest_overlap(delta, rmin, worst, cut)
        if pair_diverged(delta, rmin, maxov):
            if event < 0:
                event = k
                event_code = pair_event(delta, rmin)
                event_ratio = delta / rmin
            if d == 0.0:  # no normal: no force (the run stops after this step)
                if edge[k] != 0 and added[k] != 0:
                    _ungather(gathered, slots[k])
                    added[k] = 0
                continue
        kn = pair_stiffness(kn_nom, young, ra, rb, radius_stiff)
        fn, ft, fxa, fza, tqa, tqb = pair_force(
            dx, dz, d, delta, ra, rb, vx[b] - vx[a], vz[b] - vz[a], w[a], w[b],
            fields[k, PAIR_FT], kn, fields[k, PAIR_DASHPOT], nu * kn, mu, dt,
        )  # fmt: skip
        fields[k, PAIR_FT] = ft
        fields[k, PAIR_FN] = fn
        touching[k] = 1
        code = edge[k]
        if code == 0:
            sx += fxa
            sz += fza
            st -= tqa
            fx[b] -= fxa
            fz[b] -= fza
            tq[b] -= tqb
            continue
        if code & 1 == 0:
            sx += fxa
            sz += fza
            st -= tqa
        else:
            _gather(gathered, slots[k, 0], fxa, fza, -tqa)
        if code & 2 == 0:
            fx[b] -= fxa
            fz[b] -= fza
            tq[b] -= tqb
        else:
            _gather(gathered, slots[k, 1], -fxa, -fza, -tqb)
        added[k] = 1
    if held:
        fx[cur] = sx
        fz[cur] = sz
        tq[cur] = st
    return worst, event, event_code, event_ratio


@njit(parallel=True)
def pair_phase(state, parameters, owned, work, gathered, added, n_blocks):
    """Every candidate pair's contact and force; returns (largest δ / r_min, first event (k, code, ratio)).

    ``owned`` = (start, pairs): region t's pairs, increasing, are pairs[start[t]:start[t + 1]],
    and ``work`` holds them in that order (:func:`to_thread_order`). The event's k is −1 when
    there was none. ``added[i]`` says whether pair i's gathered entries hold a force (else
    −0.0), so that a pair apart for many steps is not rewritten.
    """
    constants = (
        parameters[P_DT],
        parameters[P_KN],
        parameters[P_YOUNG],
        parameters[P_NU],
        parameters[P_MU],
        parameters[P_MAXOV],
        parameters[P_RADIUS_STIFF] != 0.0,
    )
    pf = state.particle_fields
    index, fields, touching, slots, edge = work
    owned_start, owned_pairs = owned
    n_regions = owned_start.shape[0] - 1
    block_worst = np.zeros(n_regions)
    block_event = np.full(n_regions, -1, dtype=np.int64)
    block_code = np.zeros(n_regions, dtype=np.int64)
    block_ratio = np.zeros(n_regions)
    for t in prange(n_regions):
        lo = owned_start[t]
        hi = owned_start[t + 1]
        pairs = (index[lo:hi], fields[lo:hi], touching[lo:hi], slots[lo:hi], added[lo:hi], edge[lo:hi])
        worst_t, event_t, code_t, ratio_t = pair_run(pf, pairs, gathered, constants)
        block_worst[t] = worst_t
        block_event[t] = owned_pairs[lo + event_t] if event_t >= 0 else -1
        block_code[t] = code_t
        block_ratio[t] = ratio_t
    worst = 0.0
    first = -1
    for t in range(n_regions):
        if block_worst[t] > worst:
            worst = block_worst[t]
        if block_event[t] >= 0 and (first < 0 or block_event[t] < block_event[first]):
            first = t
    if first < 0:
        return worst, -1, OK, 0.0
    return worst, block_event[first], block_code[first], block_ratio[first]


@njit
def wall_table(walls, mu, min_friction, r_max, period):
    """Each wall's per-step constants (see :func:`granjump.dem.forces.wall_setup`) as arrays."""
    n_walls = walls.shape[0]
    muw = np.empty(n_walls)
    velocity = np.empty((n_walls, 2))
    flags = np.empty((n_walls, 2), dtype=np.bool_)
    box = np.empty((n_walls, 4))
    for k in range(n_walls):
        m, vxw, vzw, moving, segment, x_lo, x_hi, z_lo, z_hi = wall_setup(walls, k, mu, min_friction, r_max, period)
        muw[k] = m
        velocity[k, 0] = vxw
        velocity[k, 1] = vzw
        flags[k, 0] = moving
        flags[k, 1] = segment
        box[k, 0] = x_lo
        box[k, 1] = x_hi
        box[k, 2] = z_lo
        box[k, 3] = z_hi
    return muw, velocity, flags, box


@njit(parallel=True)
def grain_phase(state, parameters, visit, start, home, slot, entries, gathered, candidate, r_max):
    """Sum each edge grain's gathered pair forces, add the wall contacts, write force and torque (``visit`` =
    (start, rows): a thread per region).

    Returns (largest wall δ / r, first wall event (row, wall, code, ratio)); row −1: none.
    """
    dt = parameters[P_DT]
    kn_nom = parameters[P_KN]
    young = parameters[P_YOUNG]
    nu = parameters[P_NU]
    damping_ratio = parameters[P_DAMPING_RATIO]
    maxov = parameters[P_MAXOV]
    radius_stiff = parameters[P_RADIUS_STIFF] != 0.0
    wall_half_mass = parameters[P_WALL_HALF_MASS] != 0.0
    period = period_of(parameters)
    walls = state.walls
    n_walls = walls.shape[0]
    muw, velocity, flags, box = wall_table(walls, parameters[P_MU], parameters[P_MIN_FRICTION] != 0.0, r_max, period)
    pf = state.particle_fields
    n = pf.shape[1]
    x = pf[X]
    z = pf[Z]
    vx = pf[VX]
    vz = pf[VZ]
    w = pf[W]
    fx = pf[FX]
    fz = pf[FZ]
    tq = pf[TQ]
    r = pf[R]
    m = pf[M]
    wft = state.wall_tangential_force
    wfn = state.wall_normal_force
    touching = state.wall_touching
    visit_start, visit_rows = visit
    n_blocks = visit_start.shape[0] - 1  # one per region
    block_worst = np.zeros(n_blocks)
    block_key = np.full(n_blocks, -1, dtype=np.int64)
    block_code = np.zeros(n_blocks, dtype=np.int64)
    block_ratio = np.zeros(n_blocks)
    for blk in prange(n_blocks):
        first = visit_start[blk]
        end = visit_start[blk + 1]
        worst_blk = 0.0
        key = -1
        for v in range(first, end):
            p = visit_rows[v]
            if home[p] == EDGE:
                sx = 0.0
                sz = 0.0
                st = 0.0
                if start[p + 1] > start[p]:
                    g0 = slot[entries[start[p]]]  # an edge grain's rows are consecutive
                    for q in range(g0, g0 + start[p + 1] - start[p]):
                        sx += gathered[q, 0]
                        sz += gathered[q, 1]
                        st += gathered[q, 2]
            else:  # added by its home thread in the pair phase
                sx = fx[p]
                sz = fz[p]
                st = tq[p]
            for kw in range(n_walls):
                if candidate[p, kw] == 0:
                    continue
                shape = wall_shape(walls, kw)
                delta = 0.0
                nx = 0.0
                nz = 0.0
                if box[kw, 0] <= x[p] <= box[kw, 1] and box[kw, 2] <= z[p] <= box[kw, 3]:
                    delta, nx, nz = wall_geometry(shape, x[p], z[p], r[p], period)
                if delta <= 0.0:
                    if touching[p, kw] != 0:
                        touching[p, kw] = 0
                        wft[p, kw] = 0.0
                        wfn[p, kw] = 0.0
                    continue
                ratio = delta / r[p]
                if ratio > worst_blk:
                    worst_blk = ratio
                crossed = False
                if flags[kw, 1]:
                    face, crossed = segment_contact_face(shape, x[p], z[p], touching[p, kw], period)
                    touching[p, kw] = face
                else:
                    touching[p, kw] = 1
                if ratio >= 1.0 or crossed or ratio > maxov:
                    here = kw * n + p
                    if key < 0 or here < key:
                        key = here
                        block_code[blk] = wall_event(ratio, crossed)
                        block_ratio[blk] = ratio
                kn = wall_stiffness(kn_nom, young, r[p], radius_stiff)
                meff = 0.5 * m[p] if wall_half_mass else m[p]
                if flags[kw, 0]:
                    dvx = velocity[kw, 0] - vx[p]
                    dvz = velocity[kw, 1] - vz[p]
                else:  # (−v, not 0 − v: the serial kernel's signed zeros)
                    dvx = -vx[p]
                    dvz = -vz[p]
                fn, ft, fxw, fzw, tqw = wall_force(
                    delta,
                    nx,
                    nz,
                    r[p],
                    dvx,
                    dvz,
                    w[p],
                    wft[p, kw],
                    kn,
                    dashpot(damping_ratio, meff, kn),
                    nu * kn,
                    muw[kw],
                    dt,
                )
                wft[p, kw] = ft
                wfn[p, kw] = fn
                sx += fxw
                sz += fzw
                st -= tqw
            fx[p] = sx
            fz[p] = sz
            tq[p] = st
        block_worst[blk] = worst_blk
        block_key[blk] = key
    worst = 0.0
    for blk in range(n_blocks):
        if block_worst[blk] > worst:
            worst = block_worst[blk]
    best = -1
    for blk in range(n_blocks):
        if block_key[blk] >= 0 and (best < 0 or block_key[blk] < block_key[best]):
            best = blk
    if best < 0:
        return worst, -1, -1, OK, 0.0
    return worst, block_key[best] % n, block_key[best] // n, block_code[best], block_ratio[best]
