"""A planted backflow region is found, with its area; a jump without one has none."""

import numpy as np
import pytest
from synthetic_sim import SyntheticJump, build_sim

from granjump.analysis.measure import measure_jump
from granjump.analysis.recirculation import backflow_area, backflow_mask


def test_planted_cells_are_found_and_counted():
    x = (np.arange(10) + 0.5) * 0.1
    u = np.ones((6, 10))
    u[2:4, 3:6] = -0.2
    mask = backflow_mask(x, u, np.full((6, 10), 0.7), 0.2, 0.8, 0.05)
    assert mask.sum() == 6
    assert backflow_area(mask, 0.1, 0.02) == pytest.approx(6 * 0.1 * 0.02)


def test_backflow_outside_the_jump_or_the_grains_is_ignored():
    x = (np.arange(10) + 0.5) * 0.1
    u = -np.ones((4, 10))
    phi = np.zeros((4, 10))
    phi[:, 8:] = 0.7  # grains flowing backwards only beyond the jump's end
    assert not backflow_mask(x, u, phi, 0.2, 0.6, 0.05).any()


def test_backflow_planted_in_a_synthetic_jump_is_detected_with_its_area(quick_settings):
    # cells of 0.08 m x 0.02 m with centres in x ∈ [2.58, 2.9], z ∈ [0.02, 0.12], all inside the flow
    spec = SyntheticJump(backflow=(2.58, 2.9, 0.02, 0.12, 0.3))
    measured = measure_jump(build_sim(spec), quick_settings)
    columns = 4  # centres 2.60, 2.68, 2.76, 2.84
    rows = 5  # centres 0.03 ... 0.11
    assert measured.values["recirculation"] == 1.0
    assert measured.values["recirculation_area"] == pytest.approx(columns * rows * 0.08 * 0.02, rel=1e-9)


def test_the_default_synthetic_jump_has_no_recirculation(default_measurement):
    assert default_measurement.values["recirculation"] == 0.0
    assert default_measurement.values["recirculation_area"] == 0.0
