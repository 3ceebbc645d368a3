"""Which thread does which pair: x-bands of equal grain count, each thread's pairs, the grains it owns alone.

Grain p's region is the x-band it lies in (bands of nearly equal work, from a histogram of
x weighted by each grain's pairs); pair k belongs to the region of its grain a. A thread goes through its
pairs in increasing pair index, so a grain whose every pair belongs to one thread, its home,
gets its pair forces added by that thread alone, in increasing pair index: the serial
kernel's order. Only the grains at a band's edge (a pair of theirs in another band, or across
the periodic seam) are summed afterwards from the incidence table. Any banding gives the
same sums; bands only make the edges few (a chute is long along x).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from granjump.dem.blocks import block
from granjump.dem.layout import PAIR_A, PAIR_B, X
from granjump.jit import njit

#: histogram bins per region when the bands are placed (their work is even to about 1/this)
BINS_PER_REGION = 1024
#: ``home`` of a grain summed from the incidence table (its pairs belong to several threads)
EDGE = -1


@njit(parallel=True)
def x_regions(particle_fields, start, n_regions, n_blocks):
    """Region (n,) int32 of each grain: n_regions x-bands of nearly equal work.

    A grain weighs 1 + its number of pairs (``start``: the incidence table's, so a pair counts
    once for each of its grains): the pair phase's work follows the pairs, the kick-drift's
    the grains.
    """
    x = particle_fields[X]
    n = x.shape[0]
    region = np.zeros(n, dtype=np.int32)
    if n_regions == 1 or n == 0:
        return region
    lo_hi = np.empty((n_blocks, 2))
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        b_lo = math.inf
        b_hi = -math.inf
        for p in range(first, end):
            b_lo = min(b_lo, x[p])
            b_hi = max(b_hi, x[p])
        lo_hi[blk, 0] = b_lo
        lo_hi[blk, 1] = b_hi
    lo = math.inf
    hi = -math.inf
    for blk in range(n_blocks):
        lo = min(lo, lo_hi[blk, 0])
        hi = max(hi, lo_hi[blk, 1])
    n_bins = BINS_PER_REGION * n_regions
    width = (hi - lo) / n_bins if hi > lo else 1.0
    counts = np.zeros((n_blocks, n_bins), dtype=np.int64)
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for p in range(first, end):
            counts[blk, min(int((x[p] - lo) / width), n_bins - 1)] += 1 + start[p + 1] - start[p]
    weight = n + start[n]
    band_of_bin = np.empty(n_bins, dtype=np.int32)
    seen = 0
    band = 0
    for c in range(n_bins):
        total = 0
        for blk in range(n_blocks):
            total += counts[blk, c]
        while band < n_regions - 1 and seen >= (band + 1) * weight // n_regions:
            band += 1
        band_of_bin[c] = band
        seen += total
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        for p in range(first, end):
            region[p] = band_of_bin[min(int((x[p] - lo) / width), n_bins - 1)]
    return region


@njit(parallel=True)
def thread_pairs(pair_index, npairs, region, n_regions, n_blocks):
    """(start (n_regions + 1,), pairs (npairs,) int32): each region's pairs in increasing index.

    The list runs along x within each row of cells, so consecutive pairs mostly share a
    region: counts and write positions are kept in a register along each run of one region
    (a count in memory, incremented pair after pair, would chain every pair to the last).
    """
    pi = pair_index[PAIR_A]
    counts = np.zeros((n_blocks, n_regions), dtype=np.int64)
    for blk in prange(n_blocks):
        first, end = block(npairs, n_blocks, blk)
        if first == end:
            continue
        cur = region[pi[first]]
        run = 0
        for k in range(first, end):
            t = region[pi[k]]
            if t != cur:
                counts[blk, cur] += run
                cur = t
                run = 0
            run += 1
        counts[blk, cur] += run
    start = np.zeros(n_regions + 1, dtype=np.int64)
    offset = np.empty((n_blocks, n_regions), dtype=np.int64)
    for t in range(n_regions):
        total = 0
        for blk in range(n_blocks):
            total += counts[blk, t]
        start[t + 1] = start[t] + total
    for t in range(n_regions):
        at = start[t]
        for blk in range(n_blocks):
            offset[blk, t] = at
            at += counts[blk, t]
    pairs = np.empty(npairs, dtype=np.int32)
    for blk in prange(n_blocks):
        first, end = block(npairs, n_blocks, blk)
        if first == end:
            continue
        cur = region[pi[first]]
        at = offset[blk, cur]
        for k in range(first, end):
            t = region[pi[k]]
            if t != cur:
                offset[blk, cur] = at
                cur = t
                at = offset[blk, cur]
            pairs[at] = k
            at += 1
        offset[blk, cur] = at
    return start, pairs


@njit(parallel=True)
def homes(pair_index, npairs, region, start, entries, n_blocks):
    """(home (n,), slot (2 npairs,), n_slots): each grain's home region or EDGE, and where an edge
    grain's entry 2k + side is gathered (its entries in increasing pair index, grain after
    grain; −1 for the entries of grains with a home).

    A pair belongs to the region of its a, so a grain is at an edge when it is the b of a pair
    whose a lies in another region (the pairs crossing regions are few: they are found by
    blocks of pairs, then marked in order).
    """
    pi = pair_index[PAIR_A]
    pj = pair_index[PAIR_B]
    n = region.shape[0]
    crossing = np.zeros(n_blocks + 1, dtype=np.int64)
    for blk in prange(n_blocks):
        first, end = block(npairs, n_blocks, blk)
        c = 0
        for k in range(first, end):
            if region[pi[k]] != region[pj[k]]:
                c += 1
        crossing[blk + 1] = c
    for blk in range(n_blocks):
        crossing[blk + 1] += crossing[blk]
    cross = np.empty(crossing[n_blocks], dtype=np.int64)
    for blk in prange(n_blocks):
        first, end = block(npairs, n_blocks, blk)
        at = crossing[blk]
        for k in range(first, end):
            if region[pi[k]] != region[pj[k]]:
                cross[at] = k
                at += 1
    home = region.copy()
    for c in range(cross.shape[0]):
        home[pj[cross[c]]] = EDGE
    block_slots = np.zeros(n_blocks + 1, dtype=np.int64)
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        used = 0
        for p in range(first, end):
            if home[p] == EDGE:
                used += start[p + 1] - start[p]
        block_slots[blk + 1] = used
    for blk in range(n_blocks):
        block_slots[blk + 1] += block_slots[blk]
    slot = np.full(2 * npairs, -1, dtype=np.int32)
    for blk in prange(n_blocks):
        first, end = block(n, n_blocks, blk)
        at = block_slots[blk]
        for p in range(first, end):
            if home[p] == EDGE:
                for q in range(start[p], start[p + 1]):
                    slot[entries[q]] = at
                    at += 1
    return home, slot, block_slots[n_blocks]


@njit
def region_runs(region, n_regions):
    """Each region's rows as runs of consecutive rows: (first, end, start), region t's runs
    being first[start[t]:start[t + 1]] (each run first[j] ≤ row < end[j]), in increasing row order.

    The per-grain phases (kick-drift, wall candidates, walls) go by region, so that a thread
    touches the grains whose pairs it computes (their rows stay in its core's cache).
    """
    n = region.shape[0]
    start = np.zeros(n_regions + 1, dtype=np.int64)
    p = 0
    while p < n:
        q = p + 1
        while q < n and region[q] == region[p]:
            q += 1
        start[region[p] + 1] += 1
        p = q
    for t in range(n_regions):
        start[t + 1] += start[t]
    first = np.empty(start[n_regions], dtype=np.int64)
    end = np.empty(start[n_regions], dtype=np.int64)
    fill = start[:n_regions].copy()
    p = 0
    while p < n:
        q = p + 1
        while q < n and region[q] == region[p]:
            q += 1
        j = fill[region[p]]
        first[j] = p
        end[j] = q
        fill[region[p]] += 1
        p = q
    return first, end, start
