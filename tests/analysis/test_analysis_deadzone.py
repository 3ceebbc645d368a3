"""The static heap against the gate: columns whose basal grains stand still, contiguous to the gate."""

import math

import numpy as np
import pytest

from granjump.analysis.deadzone import dead_zone_start, static_columns

Z = np.array([0.01, 0.03, 0.05, 0.07])
X = (np.arange(6) + 0.5) * 0.1


def test_static_columns_need_every_basal_grain_still():
    u = np.ones((4, 6))
    u[:2, 3:] = 0.0  # the two lowest cells still in the last three columns
    u[1, 3] = 0.5  # ... except one
    static = static_columns(Z, u, np.full((4, 6), 0.7), basal_height=0.04, static_speed=0.01, min_area_fraction=0.05)
    assert static.tolist() == [False, False, False, False, True, True]


def test_dead_zone_starts_at_the_upstream_edge_of_the_run_touching_the_gate():
    static = np.array([True, False, False, True, True, True])
    assert dead_zone_start(X, static, gate_x=0.6, cell=0.1) == pytest.approx(0.3, rel=1e-12)


def test_no_heap_when_the_gate_column_flows():
    assert math.isnan(dead_zone_start(X, np.array([True] * 5 + [False]), gate_x=0.6, cell=0.1))
