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
def restore_history(state, parameters, npairs):
    """Set each new pair's c_n, take its history back from the slots, touching pairs first.

    The list ends as a stable partition of the built one: the pairs touching now (compacted
    in place, in build order), then the others (in build order, through a buffer). The
    contact test in the force loop then branches predictably: contacts last many steps.
    """
    pair_index = state.pair_index
    pi = pair_index[PAIR_A]
    pj = pair_index[PAIR_B]
    ps = state.pair_fields[PAIR_SHIFT]
    pcn = state.pair_fields[PAIR_DASHPOT]
    pft = state.pair_fields[PAIR_FT]
    pfn = state.pair_fields[PAIR_FN]
    touching = state.pair_touching
    touch = np.empty(npairs, dtype=np.bool_)
    hist = np.empty((npairs, 3))
    slots = (state.slot_partner, state.slot_tangential_force, state.slot_normal_force, state.slot_count)
    pf = state.particle_fields
    parked_range(slots, state.particle_id, pf[R], pf[M], parameters, pair_index, 0, npairs, touch, hist, 0)
    rest_i = np.empty(npairs, dtype=pair_index.dtype)
    rest_j = np.empty(npairs, dtype=pair_index.dtype)
    rest_s = np.empty(npairs, dtype=np.float64)
    rest_cn = np.empty(npairs, dtype=np.float64)
    head = 0
    rest = 0
    for k in range(npairs):
        ka = pi[k]
        kb = pj[k]
        shift = ps[k]
        if touch[k]:
            pi[head] = ka
            pj[head] = kb
            ps[head] = shift
            pcn[head] = hist[k, 2]
            pft[head] = hist[k, 0]
            pfn[head] = hist[k, 1]
            touching[head] = 1
            head += 1
        else:
            rest_i[rest] = ka
            rest_j[rest] = kb
            rest_s[rest] = shift
            rest_cn[rest] = hist[k, 2]
            rest += 1
    for q in range(rest):
        k = head + q
        pi[k] = rest_i[q]
        pj[k] = rest_j[q]
        ps[k] = rest_s[q]
        pcn[k] = rest_cn[q]
        pft[k] = 0.0
        pfn[k] = 0.0
        touching[k] = 0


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
