"""Exact disc–rectangle intersection area against closed-form cases."""

import math

import numpy as np
import pytest

from granjump.fields import disc_rectangle_area
from granjump.fields.kernels import _edges_below, deposit_discs

RADIUS = 0.02
DISC_AREA = math.pi * RADIUS**2
FAR = 1.0  # a rectangle edge well beyond the disc, m


def cap_area(h, r):
    """Area of the part of a disc of radius r above the line at height h from its centre."""
    return r * r * math.acos(h / r) - h * math.sqrt(r * r - h * h)


def test_disc_inside_rectangle_is_pi_r_squared():
    assert disc_rectangle_area(0.3, 0.4, RADIUS, 0.0, FAR, 0.0, FAR) == pytest.approx(DISC_AREA, rel=1e-15)


@pytest.mark.parametrize(
    "x0, x1, z0, z1",
    [
        (0.0, FAR, -FAR, FAR),
        (-FAR, 0.0, -FAR, FAR),
        (-FAR, FAR, 0.0, FAR),
        (-FAR, FAR, -FAR, 0.0),
    ],
)
def test_cut_through_centre_gives_half(x0, x1, z0, z1):
    assert disc_rectangle_area(0.0, 0.0, RADIUS, x0, x1, z0, z1) == pytest.approx(DISC_AREA / 2, rel=1e-14)


@pytest.mark.parametrize(
    "x0, x1, z0, z1",
    [
        (0.0, FAR, 0.0, FAR),
        (-FAR, 0.0, 0.0, FAR),
        (-FAR, 0.0, -FAR, 0.0),
        (0.0, FAR, -FAR, 0.0),
    ],
)
def test_corner_at_centre_gives_quarter(x0, x1, z0, z1):
    assert disc_rectangle_area(0.0, 0.0, RADIUS, x0, x1, z0, z1) == pytest.approx(DISC_AREA / 4, rel=1e-14)


@pytest.mark.parametrize("h", [-0.9 * RADIUS, -0.3 * RADIUS, 0.1 * RADIUS, 0.75 * RADIUS])
def test_cap_above_a_line(h):
    assert disc_rectangle_area(0.0, 0.0, RADIUS, -FAR, FAR, h, FAR) == pytest.approx(cap_area(h, RADIUS), rel=1e-13)
    # the same cap turned on its side
    assert disc_rectangle_area(0.0, 0.0, RADIUS, h, FAR, -FAR, FAR) == pytest.approx(cap_area(h, RADIUS), rel=1e-13)


def test_band_between_two_lines():
    lo, hi = -0.4 * RADIUS, 0.6 * RADIUS
    expected = cap_area(lo, RADIUS) - cap_area(hi, RADIUS)
    assert disc_rectangle_area(0.0, 0.0, RADIUS, -FAR, FAR, lo, hi) == pytest.approx(expected, rel=1e-13)


def test_small_rectangle_inside_disc_is_its_own_area():
    side = 0.3 * RADIUS
    assert disc_rectangle_area(0.0, 0.0, RADIUS, -side, side, -side, 0.5 * side) == pytest.approx(
        2 * side * 1.5 * side, rel=1e-13
    )


def test_disjoint_rectangle_is_zero():
    assert disc_rectangle_area(0.0, 0.0, RADIUS, RADIUS, FAR, -FAR, FAR) == 0.0
    # the corner square outside the disc but inside its bounding box
    corner = RADIUS * (1 - 1e-3)
    assert disc_rectangle_area(0.0, 0.0, RADIUS, corner, RADIUS, corner, RADIUS) == 0.0


def test_random_grids_sum_to_the_disc_area():
    rng = np.random.default_rng(7)
    for _ in range(50):
        cx, cz = rng.uniform(-RADIUS, RADIUS, 2)
        x_edges = np.sort(np.r_[-2 * RADIUS, rng.uniform(-2 * RADIUS, 2 * RADIUS, rng.integers(1, 6)), 2 * RADIUS])
        z_edges = np.sort(np.r_[-2 * RADIUS, rng.uniform(-2 * RADIUS, 2 * RADIUS, rng.integers(1, 6)), 2 * RADIUS])
        total = sum(
            disc_rectangle_area(cx, cz, RADIUS, x_edges[l], x_edges[l + 1], z_edges[k], z_edges[k + 1])
            for k in range(len(z_edges) - 1)
            for l in range(len(x_edges) - 1)
        )
        assert total == pytest.approx(DISC_AREA, rel=1e-13)


@pytest.mark.parametrize("side", ["bottom", "top", "left", "right"])
def test_rectangle_tangent_to_the_disc(side):
    """The disc's bounding box split at the centre: a level at ±r must not be read as a chord."""
    r, centre = 0.25, 0.5  # exactly representable, so the edges touch the disc exactly
    box = {
        "bottom": (0.25, 0.75, 0.25, 0.5),
        "top": (0.25, 0.75, 0.5, 0.75),
        "left": (0.25, 0.5, 0.25, 0.75),
        "right": (0.5, 0.75, 0.25, 0.75),
    }[side]
    assert disc_rectangle_area(centre, centre, r, *box) == pytest.approx(math.pi * r * r / 2, rel=1e-15)


def test_edges_a_rounding_error_inside_the_disc_lose_nothing():
    """Edges 0.08 and 0.12 around a disc at 0.1 of radius 0.02 sit within 1e-17 m of its rim."""
    total = disc_rectangle_area(0.1, 0.06, RADIUS, 0.08, 0.12, 0.04, 0.06) + disc_rectangle_area(
        0.1, 0.06, RADIUS, 0.08, 0.12, 0.06, 0.08
    )
    assert total == pytest.approx(DISC_AREA, rel=1e-15)


def _deposited_areas(cx, cz, r, x_edges, z_edges, period=0.0):
    """The areas ``deposit_discs`` gives one disc on a grid (its area sums after one sample)."""
    nz, nx = z_edges.size - 1, x_edges.size - 1
    sums = [np.zeros((nz, nx)) for _ in range(7)]
    deposit_discs(
        np.array([[cx, cz]]), np.zeros((1, 2)), np.array([r]), np.ones(1), x_edges, z_edges, period, *sums, True
    )
    return sums[0]


def test_deposit_cuts_each_disc_as_the_per_cell_area():
    """The deposit's corner-difference areas are the per-cell exact areas, cell by cell, to a
    few ulps of the disc's area; cells the disc misses get exactly nothing."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        r = rng.uniform(0.2, 1.5) * RADIUS
        x_edges = np.cumsum(np.r_[-3 * RADIUS, rng.uniform(0.2, 2.0, 12) * RADIUS])
        z_edges = np.cumsum(np.r_[-3 * RADIUS, rng.uniform(0.2, 2.0, 12) * RADIUS])
        cx = rng.uniform(x_edges[0], x_edges[-1])
        cz = rng.uniform(z_edges[0], z_edges[-1])
        areas = _deposited_areas(cx, cz, r, x_edges, z_edges)
        for k in range(z_edges.size - 1):
            for m in range(x_edges.size - 1):
                exact = disc_rectangle_area(cx, cz, r, x_edges[m], x_edges[m + 1], z_edges[k], z_edges[k + 1])
                assert abs(areas[k, m] - exact) <= 1e-13 * math.pi * r * r
                if exact == 0.0:
                    assert areas[k, m] == 0.0


def test_deposit_of_a_disc_on_a_cell_corner_and_inside_one_cell():
    x_edges = z_edges = np.array([-FAR, 0.0, FAR])
    quarters = _deposited_areas(0.0, 0.0, RADIUS, x_edges, z_edges)
    np.testing.assert_allclose(quarters, DISC_AREA / 4, rtol=1e-14)
    whole = _deposited_areas(0.3, 0.4, RADIUS, x_edges, z_edges)
    assert whole[1, 1] == pytest.approx(DISC_AREA, rel=1e-15)
    assert whole[0, 0] == whole[0, 1] == whole[1, 0] == 0.0


def test_edge_counts_are_searchsorted_on_any_grid():
    """The deposit's guessed-and-walked edge counts are numpy's, on uneven grids, at edges and beyond."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        edges = np.cumsum(np.r_[rng.uniform(-1, 1), rng.uniform(0.01, 1.0, rng.integers(1, 30)) ** 3])
        values = np.r_[edges, rng.uniform(edges[0] - 1, edges[-1] + 1, 50), -1e9, 1e9]
        per_width = (edges.size - 1) / (edges[-1] - edges[0])
        for value in values:
            for inclusive, side in ((True, "right"), (False, "left")):
                assert _edges_below(edges, value, inclusive, per_width) == np.searchsorted(edges, value, side=side)
