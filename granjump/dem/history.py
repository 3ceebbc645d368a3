"""Contact history across neighbour rebuilds: the touching pairs' springs parked in per-grain slots.

At a rebuild every touching pair's (partner id, F_t, F_n) goes into the slots of its grain
with the smaller permanent id (:func:`history_to_slots`); the new list then takes each pair's
history back from there (:func:`restore_history`), so neither a rebuild nor a re-sort of the
rows loses a spring. Slots grow when a grain owns more touching pairs than there are slots.
"""

from __future__ import annotations

import numpy as np

from granjump.dem.contact_law import dashpot, pair_stiffness
from granjump.dem.layout import (
    C_NPAIRS,
    P_DAMPING_RATIO,
    P_KN,
    P_RADIUS_STIFF,
    P_YOUNG,
    PAIR_A,
    PAIR_B,
    PAIR_DASHPOT,
    PAIR_FN,
    PAIR_FT,
    PAIR_SHIFT,
    M,
    R,
)
from granjump.dem.state import grown_slots
from granjump.jit import njit


@njit
def _park(state):
    """One pass over the pairs: each touching pair's (other id, F_t, F_n) into its smaller-id grain's
    next slot while there is one; sets every grain's count (also past the slots) and returns the largest."""
    pid = state.particle_id
    n = pid.shape[0]
    npairs = state.counters[C_NPAIRS]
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
    for p in range(n):
        count[p] = 0
    most = 0
    for k in range(npairs):
        if touching[k] == 0:
            continue
        a = pi[k]
        b = pj[k]
        if pid[b] < pid[a]:
            a, b = b, a
        c = count[a]
        if c < width:
            partner[a, c] = pid[b]
            slot_ft[a, c] = pft[k]
            slot_fn[a, c] = pfn[k]
        count[a] = c + 1
        most = max(most, c + 1)
    return most


@njit
def history_to_slots(state):
    """Copy every touching pair's (other id, F_t, F_n) into the slots of its smaller-id grain.

    Returns the state, with wider slots (and the pass made again) when a grain owns more
    touching pairs than fit.
    """
    most = _park(state)
    if most > state.slot_partner.shape[1]:
        state = grown_slots(state, max(most, 2 * state.slot_partner.shape[1]))
        _park(state)
    return state


@njit(inline="always")
def pair_dashpot(parameters, ra, rb, ma, mb):
    """c_n = 2 ξ sqrt(m_eff k_n) of a grain pair."""
    kn = pair_stiffness(parameters[P_KN], parameters[P_YOUNG], ra, rb, parameters[P_RADIUS_STIFF] != 0.0)
    return dashpot(parameters[P_DAMPING_RATIO], ma * mb / (ma + mb), kn)


@njit
def parked_range(slots, pid, r, m, parameters, index, first, end, touch, hist, out):
    """History of new pairs first..end−1 of ``index`` (2, ·) from the slots, to touch[out + j], hist[out + j].

    ``slots`` = (partner, F_t, F_n, count) of the state. hist holds (F_t, F_n, c_n); touch is
    True when the pair touched at the last force evaluation (its smaller-id grain holds a slot
    keyed by the other's id). One call per block of pairs (a call per pair would pay for its
    many array arguments).
    """
    partner, slot_ft, slot_fn, count = slots
    for j in range(first, end):
        a = index[PAIR_A, j]
        b = index[PAIR_B, j]
        if pid[b] < pid[a]:
            a, b = b, a
        key = pid[b]
        t = False
        ft = 0.0
        fn = 0.0
        for s in range(count[a]):
            if partner[a, s] == key:
                t = True
                ft = slot_ft[a, s]
                fn = slot_fn[a, s]
                break
        q = out + j - first
        touch[q] = t
        hist[q, 0] = ft
        hist[q, 1] = fn
        hist[q, 2] = pair_dashpot(parameters, r[a], r[b], m[a], m[b])


@njit
def place_pairs(pair_index, pair_fields, touching, scratch_index, scratch_shift, touch, hist, src, k0, n, head, rest):
    """Pairs src..src+n−1 of the scratch (their history at touch[k0 + j], hist[k0 + j]) into the
    state's list (its ``pair_index``, ``pair_fields``, ``touching``): the touching ones from
    position ``head`` on, the others from ``rest`` on."""
    pi = pair_index[PAIR_A]
    pj = pair_index[PAIR_B]
    ps = pair_fields[PAIR_SHIFT]
    pcn = pair_fields[PAIR_DASHPOT]
    pft = pair_fields[PAIR_FT]
    pfn = pair_fields[PAIR_FN]
    one = np.uint64(1)
    # (unsigned positions: no negative-index wrap-around on the dozen arrays of this loop)
    hd = np.uint64(head)
    rs = np.uint64(rest)
    src0 = np.uint64(src)
    k_0 = np.uint64(k0)
    for j in range(np.uint64(n)):
        k = k_0 + j
        t = np.uint64(touch[k])  # (no branch: touching and not alternate at random in build order)
        dest = rs + (hd - rs) * t
        hd += t
        rs += one - t
        pft[dest] = hist[k, 0]  # (0.0 for a pair that does not touch)
        pfn[dest] = hist[k, 1]
        touching[dest] = touch[k]
        pi[dest] = scratch_index[0, src0 + j]
        pj[dest] = scratch_index[1, src0 + j]
        ps[dest] = scratch_shift[src0 + j]
        pcn[dest] = hist[k, 2]


@njit
def restore_history(state, parameters, npairs, scratch_index, scratch_shift):
    """The new pairs (scratch, in build order) into the state's list with their c_n and history
    from the slots, touching pairs first.

    The list is a stable partition of the built one: the pairs touching now, then the others,
    each in build order. The contact test in the force loop then branches predictably:
    contacts last many steps.
    """
    touch = np.empty(npairs, dtype=np.bool_)
    hist = np.empty((npairs, 3))
    slots = (state.slot_partner, state.slot_tangential_force, state.slot_normal_force, state.slot_count)
    pf = state.particle_fields
    parked_range(slots, state.particle_id, pf[R], pf[M], parameters, scratch_index, 0, npairs, touch, hist, 0)
    heads = 0
    for k in range(npairs):
        heads += touch[k]
    place_pairs(
        state.pair_index, state.pair_fields, state.pair_touching, scratch_index, scratch_shift, touch, hist,
        0, 0, npairs, 0, heads,
    )  # fmt: skip


@njit
def clear_pair_history(state, rows):
    """Forget the contact history of every listed pair that involves one of ``rows``."""
    n = state.particle_id.shape[0]
    hit = np.zeros(n, dtype=np.bool_)
    for q in range(rows.shape[0]):
        hit[rows[q]] = True
    pi = state.pair_index[PAIR_A]
    pj = state.pair_index[PAIR_B]
    for k in range(state.counters[C_NPAIRS]):
        if hit[pi[k]] or hit[pj[k]]:
            state.pair_touching[k] = 0
            state.pair_fields[PAIR_FT, k] = 0.0
            state.pair_fields[PAIR_FN, k] = 0.0
