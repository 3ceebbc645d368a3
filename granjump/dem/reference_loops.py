"""The machine's reference loops for :mod:`granjump.dem.scaling`: the same work on every thread.

``compute_loop`` runs the contact law (:func:`granjump.dem.contact_law.pair_force`) on each
thread's own block of synthetic contacts (small enough to stay in a core's cache);
``bandwidth_loop`` a triad over each thread's own rows (large enough to stream from memory).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from granjump.dem.contact_law import pair_force
from granjump.jit import njit

#: the synthetic contacts' fixed terms, a bench contact's: radii (m), relative velocity (m/s),
#: spins (rad/s), k_n, c_n, k_s, μ, dt; each contact's (dx, dz) is given, its overlap 2 r − d
RADII = (0.02, 0.021)
RELATIVE_VELOCITY = (0.1, -0.2)
SPINS = (1.0, -1.0)
KN, CN, KS, MU, DT = 2.0e4, 3.0, 6.0e3, 0.5, 3.0e-4
#: each component of a synthetic contact's (dx, dz), as a fraction of 2 r_a: centre distances
#: 0.71–1.06 of 2 r_a, most of the contacts overlapping
SEPARATION = (0.5, 0.75)


def synthetic_contacts(n_threads, n_contacts, seed):
    """(n_threads, 3, n_contacts): the same block of (dx, dz, F_t = 0) for every thread."""
    rng = np.random.default_rng(seed)
    contacts = np.zeros((n_threads, 3, n_contacts))
    lo, hi = SEPARATION
    contacts[:, :2] = rng.uniform(2.0 * RADII[0] * lo, 2.0 * RADII[0] * hi, (2, n_contacts))
    return contacts


@njit
def _contact_block(dx, dz, ft, repeats):
    total = 0.0
    ra, rb = RADII
    dvx, dvz = RELATIVE_VELOCITY
    wa, wb = SPINS
    for _ in range(repeats):
        for k in range(dx.shape[0]):
            d = math.sqrt(dx[k] * dx[k] + dz[k] * dz[k])
            fn, f, fxa, fza, la, lb = pair_force(
                dx[k], dz[k], d, 2.0 * ra - d, ra, rb, dvx, dvz, wa, wb, ft[k], KN, CN, KS, MU, DT
            )
            ft[k] = f
            total += fn + fxa + fza + la - lb
    return total


@njit(parallel=True)
def compute_loop(contacts, repeats):
    """Each thread its own block ``contacts[t]`` = (dx, dz, F_t) through the contact law; the blocks' sums."""
    n_threads = contacts.shape[0]
    sums = np.zeros(n_threads)
    for t in prange(n_threads):
        sums[t] = _contact_block(contacts[t, 0], contacts[t, 1], contacts[t, 2], repeats)
    return sums


@njit(parallel=True)
def bandwidth_loop(a, b, c, repeats):
    """Each thread its own rows: a[t] = b[t] + 1.5 c[t], ``repeats`` times."""
    for t in prange(a.shape[0]):
        for _ in range(repeats):
            for i in range(a.shape[1]):
                a[t, i] = b[t, i] + 1.5 * c[t, i]
