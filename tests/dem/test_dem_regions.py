"""The threads' shares of the pair list: each region's pairs, in increasing index, whatever the blocks."""

import numpy as np
import pytest

from granjump.dem.regions import thread_pairs


@pytest.mark.parametrize("n_blocks", [1, 2, 3, 7])
@pytest.mark.parametrize("npairs", [0, 5, 400])
def test_thread_pairs_is_a_stable_sort_by_region(n_blocks, npairs):
    rng = np.random.default_rng(npairs + n_blocks)
    n, n_regions = 50, 3
    region = rng.integers(0, n_regions, n).astype(np.int32)
    pair_index = np.zeros((2, npairs + 10), dtype=np.int32)  # (room past npairs, as in the state)
    pair_index[0, :npairs] = np.sort(rng.integers(0, n, npairs))  # runs of one grain, as the scan writes
    rng.shuffle(pair_index[0, : npairs // 2])  # and some that are not
    pair_index[1, :npairs] = rng.integers(0, n, npairs)
    start, pairs = thread_pairs(pair_index, npairs, region, n_regions, n_blocks)
    owner = region[pair_index[0, :npairs]]
    expected = np.argsort(owner, kind="stable")
    assert np.array_equal(pairs, expected)
    assert np.array_equal(np.diff(start), np.bincount(owner, minlength=n_regions))
