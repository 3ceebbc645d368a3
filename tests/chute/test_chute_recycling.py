"""Recycling and filling: free slots, exact conservation of grains and mass, no overlap."""

import numpy as np
import pytest

from granjump.chute.geometry import scene_geometry
from granjump.chute.recycling import (free_slot_mask, holdup_mass, net_crossing_mass, plan_refill,
                                      reservoir_target, slot_lattice)
from granjump.chute.settings import RunParameters, SceneSettings

PARAMS = RunParameters(zeta_deg=20.0, H_m=0.35, d_m=0.04, mu=0.5, e=0.5)
SETTINGS = SceneSettings()
GEOMETRY = scene_geometry(PARAMS, SETTINGS)


def grains(rng, n_reservoir, n_past):
    """A loose heap in the reservoir's lower part and some grains past the recycling line."""
    g = GEOMETRY
    slots = slot_lattice(g)
    low = slots[slots[:, 1] < 0.5 * g.fill_height]
    heap = low[rng.choice(low.shape[0], n_reservoir, replace=False)]
    past = np.column_stack([g.x_recycle + 0.05 + 0.05 * np.arange(n_past), np.full(n_past, 0.03)])
    positions = np.vstack([heap, past])
    radii = 0.5 * g.d * rng.uniform(0.85, 1.15, positions.shape[0])
    return positions, radii


def min_gap(positions, radii):
    dx = positions[:, None, :] - positions[None, :, :]
    distance = np.hypot(dx[..., 0], dx[..., 1])
    np.fill_diagonal(distance, np.inf)
    return float((distance - radii[:, None] - radii[None, :]).min())


def test_recycling_moves_every_grain_past_the_line_into_free_top_slots():
    rng = np.random.default_rng(7)
    positions, radii = grains(rng, 200, 25)
    refill = plan_refill(positions, GEOMETRY, SETTINGS, slot_lattice(GEOMETRY), rng, create=False)
    assert refill.recycled_ids.size == 25 and refill.waiting == 0 and refill.new_radii.size == 0
    after = positions.copy()
    after[refill.recycled_ids] = refill.recycled_positions
    assert np.all(after[:, 0] < 0.0)                                     # all back in the reservoir
    assert np.all(after[refill.recycled_ids, 1] >= GEOMETRY.fill_height)  # into the top band (free here)
    assert min_gap(after, radii) > 0.0


def test_a_full_band_sends_grains_below_it_and_a_full_reservoir_makes_them_wait():
    rng = np.random.default_rng(1)
    slots = slot_lattice(GEOMETRY)
    in_band = slots[:, 1] >= GEOMETRY.fill_height
    past = np.column_stack([GEOMETRY.x_recycle + 0.1 * np.arange(1, 6), np.full(5, 0.03)])
    positions = np.vstack([slots[in_band], past])    # every band slot taken
    refill = plan_refill(positions, GEOMETRY, SETTINGS, slots, rng, create=False)
    assert refill.recycled_ids.size == 5 and refill.waiting == 0
    highest_below = slots[~in_band, 1].max()
    assert np.all(refill.recycled_positions[:, 1] == highest_below)
    positions = np.vstack([slots, past])             # every slot taken
    refill = plan_refill(positions, GEOMETRY, SETTINGS, slots, rng, create=False)
    assert refill.recycled_ids.size == 0 and refill.waiting == 5


def test_filling_stops_at_the_reservoir_target():
    rng = np.random.default_rng(2)
    slots = slot_lattice(GEOMETRY)
    target = reservoir_target(GEOMETRY, SETTINGS)
    first = plan_refill(np.zeros((0, 2)), GEOMETRY, SETTINGS, slots, rng, create=True)
    columns = np.count_nonzero(slots[:, 1] == slots[0, 1])
    assert first.new_radii.size == SETTINGS.fill_rows_per_period * columns      # two rows at a time
    assert np.all(first.new_positions[:, 1] <= slots[columns, 1])                # the two lowest rows
    assert np.all((first.new_radii >= 0.85 * 0.02) & (first.new_radii <= 1.15 * 0.02))
    assert min_gap(first.new_positions, first.new_radii) > 0.0
    full = slots[:target]
    assert plan_refill(full, GEOMETRY, SETTINGS, slots, rng, create=True).new_radii.size == 0


def test_slots_keep_clear_of_the_walls():
    slots = slot_lattice(GEOMETRY)
    half = 0.5 * GEOMETRY.d_max
    assert slots[:, 0].min() - half >= -GEOMETRY.reservoir_width
    assert slots[:, 0].max() + half <= 0.0
    assert slots[:, 1].min() - half >= 0.0
    assert free_slot_mask(slots, np.zeros((0, 2)), GEOMETRY.slot_spacing).all()


def test_crossings_count_net_mass_both_ways():
    before = np.array([-0.1, -0.1, 0.1, 0.2])
    after = np.array([0.05, -0.05, -0.02, 0.3])
    masses = np.array([1.0, 2.0, 4.0, 8.0])
    assert net_crossing_mass(before, after, masses, 0.0) == pytest.approx(1.0 - 4.0)
    assert holdup_mass(np.column_stack([after, np.zeros(4)]), masses, 0.25) == pytest.approx(1.0)
