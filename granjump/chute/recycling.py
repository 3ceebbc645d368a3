"""Keeping the reservoir full: free slots, recycling of grains past the gate, and filling.

Slots are the nodes of a square lattice over the reservoir's interior, spaced
``slot_spacing`` = 1.05 × the largest grain diameter, at least half a spacing from its walls.
A slot is free when no grain's centre lies within one spacing of it, so a grain of any radius
put there at rest overlaps nothing, neither a grain nor a wall nor a grain put in another slot.

- Recycling: grains whose centre has passed the recycling line (0.3 m past the gate) are
  moved, at rest and without spin, into free slots above the reservoir's fill level, the
  lowest first (the shortest fall onto the heap), in random order along a row; when that
  band is full, into the free slots below it, the highest first. The grains
  and their radii are the same, so the number of grains and the mass are conserved exactly.
  Grains that find no slot wait past the line and are counted (``recycle_waiting``).
- Filling: while the reservoir holds fewer grains than its target (the fill level's area at
  ``fill_area_fraction`` packing), new grains are created in free slots below the fill
  level, the lowest first (so that they hardly fall), at most ``fill_rows_per_period`` rows
  of slots per period, diameters uniform in d (1 ± polydispersity). The band above the fill
  level is kept for recycling. (Filling the whole reservoir at once with a loose lattice
  that then compacts by a third dropped its upper rows onto the lower ones: at H = 0.7 m,
  2.45 m of lattice pressed a bottom grain half a radius into the bed.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from granjump.chute.geometry import SceneGeometry
from granjump.chute.settings import SceneSettings


def slot_lattice(geometry: SceneGeometry) -> np.ndarray:
    """The (K, 2) slot centres, row by row from the lowest, x increasing along a row."""
    s = geometry.slot_spacing
    columns = int(math.floor((geometry.reservoir_width - s) / s)) + 1
    rows = int(math.floor((geometry.reservoir_height - s) / s)) + 1
    x = -geometry.reservoir_width + 0.5 * s + s * np.arange(columns)
    z = 0.5 * s + s * np.arange(rows)
    zz, xx = np.meshgrid(z, x, indexing="ij")
    return np.column_stack([xx.ravel(), zz.ravel()])


def free_slot_mask(slots: np.ndarray, positions: np.ndarray, spacing: float) -> np.ndarray:
    """True for slots with no grain centre closer than ``spacing``."""
    if positions.shape[0] == 0:
        return np.ones(slots.shape[0], dtype=bool)
    distance, _ = cKDTree(positions).query(slots, k=1, distance_upper_bound=spacing)
    return distance >= spacing


def order_slots(slots: np.ndarray, candidates: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices of the ``candidates`` slots, lowest row first, in random order along each row."""
    shuffled = candidates[rng.permutation(candidates.size)]
    return shuffled[np.argsort(slots[shuffled, 1], kind="stable")]


@dataclass(frozen=True)
class Refill:
    """One period's changes: grains moved back, grains created, and grains left waiting."""

    recycled_ids: np.ndarray        # (n,) ids moved into the reservoir
    recycled_positions: np.ndarray  # (n, 2)
    new_positions: np.ndarray       # (m, 2) grains to create
    new_radii: np.ndarray           # (m,)
    waiting: int                    # grains past the line that found no slot


def grains_to_recycle(positions: np.ndarray, geometry: SceneGeometry) -> np.ndarray:
    """Ids of grains whose centre has passed the recycling line."""
    return np.flatnonzero(positions[:, 0] > geometry.x_recycle)


def reservoir_target(geometry: SceneGeometry, settings: SceneSettings) -> int:
    """How many grains fill the reservoir to its fill level at ``fill_area_fraction`` packing."""
    p = settings.polydispersity
    mean_disc_area = math.pi * geometry.d ** 2 * (1.0 + p * p / 3.0) / 4.0  # <D^2> of a uniform D
    return int(settings.fill_area_fraction * geometry.reservoir_width * geometry.fill_height / mean_disc_area)


def plan_refill(positions: np.ndarray, geometry: SceneGeometry, settings: SceneSettings,
                slots: np.ndarray, rng: np.random.Generator, create: bool) -> Refill:
    """Decide this period's recycling and, if ``create``, filling (nothing is changed here)."""
    ids = grains_to_recycle(positions, geometry)
    staying = np.ones(positions.shape[0], dtype=bool)
    staying[ids] = False
    # only grains within a spacing of the reservoir's interior can block a slot
    near = staying & (positions[:, 0] < geometry.slot_spacing)
    free = free_slot_mask(slots, positions[near], geometry.slot_spacing)
    in_band = slots[:, 1] >= geometry.fill_height
    band = order_slots(slots, np.flatnonzero(free & in_band), rng)
    below = order_slots(slots, np.flatnonzero(free & ~in_band), rng)[::-1]
    candidates = np.concatenate([band, below])
    n_moved = min(ids.size, candidates.size)
    moved, used = ids[:n_moved], candidates[:n_moved]
    free[used] = False

    new_positions = np.zeros((0, 2))
    new_radii = np.zeros(0)
    if create:
        # grains still waiting past the line belong to the reservoir: creating more would overfill it
        in_reservoir = int(np.count_nonzero(positions[staying, 0] < 0.0)) + ids.size
        wanted = reservoir_target(geometry, settings) - in_reservoir
        columns = int(np.count_nonzero(slots[:, 1] == slots[0, 1]))
        wanted = min(wanted, settings.fill_rows_per_period * columns)
        if wanted > 0:
            chosen = order_slots(slots, np.flatnonzero(free & ~in_band), rng)[:wanted]
            new_positions = slots[chosen]
            new_radii = grain_radii(chosen.size, geometry, settings, rng)
    return Refill(moved, slots[used], new_positions, new_radii, int(ids.size - n_moved))


def incline_prefill(geometry: SceneGeometry, settings: SceneSettings) -> np.ndarray:
    """Centres of the deposit laid at rest against the closed gate at the start (``prefill_height_over_H``).

    A square lattice of slot spacing from the toe's target position to the gate, up to
    ``prefill_height_over_H`` · H but no higher than ``prefill_height_max_m`` (a taller loose
    lattice would fall onto itself as it compacts). Without it the first grains of the fill phase, a dilute
    front that has accelerated down the whole incline, strike the bare gate (at 30°, about
    6 m/s: an overlap over half a radius); with it they meet a deposit at the target, where
    the steady jump's toe will stand.
    """
    s = geometry.slot_spacing
    height = min(settings.prefill_height_over_H * geometry.H, settings.prefill_height_max_m)
    x_start = settings.toe_target_fraction * geometry.incline_length
    x = np.arange(x_start + 0.5 * s, geometry.x_gate - 0.5 * s, s)
    z = np.arange(0.5 * s, height - 0.5 * s, s)
    zz, xx = np.meshgrid(z, x, indexing="ij")
    return np.column_stack([xx.ravel(), zz.ravel()])


def grain_radii(count: int, geometry: SceneGeometry, settings: SceneSettings, rng: np.random.Generator) -> np.ndarray:
    """Radii of new grains: diameters uniform in d (1 ± polydispersity)."""
    p = settings.polydispersity
    return 0.5 * geometry.d * rng.uniform(1.0 - p, 1.0 + p, size=count)


def net_crossing_mass(x_before: np.ndarray, x_after: np.ndarray, masses: np.ndarray, x_line: float) -> float:
    """Mass that crossed ``x_line`` downslope minus the mass that crossed it upslope (kg)."""
    downslope = (x_before < x_line) & (x_after >= x_line)
    upslope = (x_before >= x_line) & (x_after < x_line)
    return float(masses[downslope].sum() - masses[upslope].sum())


def holdup_mass(positions: np.ndarray, masses: np.ndarray, x_gate: float) -> float:
    """Mass of the grains whose centre lies on the incline, between the exit and the gate (kg)."""
    on_incline = (positions[:, 0] >= 0.0) & (positions[:, 0] < x_gate)
    return float(masses[on_incline].sum())
