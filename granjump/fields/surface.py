"""The free surface of one snapshot: the top of the highest grain in each cell along x."""

import numpy as np

from granjump.errors import InputError
from granjump.fields.grid import check_edges


def highest_grain_top(positions, radii, x_edges):
    """Per cell [x_edges[l], x_edges[l+1]), max over grains p with centre x_p in it of z_p + r_p.

    positions (N, 2) m, radii (N,) m, x_edges (nx+1,) strictly increasing; returns (nx,) m,
    NaN where no grain's centre lies in the cell (grains beyond the edges are ignored).
    This is the paper's free-surface measure.
    """
    edges = check_edges(x_edges, "x_edges")
    positions = np.asarray(positions, dtype=np.float64)
    radii = np.asarray(radii, dtype=np.float64)
    if positions.ndim != 2 or positions.shape[1] != 2 or radii.shape != (positions.shape[0],):
        raise InputError(f"positions must be (N, 2) and radii (N,), got {positions.shape} and {radii.shape}")
    n_cells = edges.shape[0] - 1
    cell = np.searchsorted(edges, positions[:, 0], side="right") - 1
    inside = (cell >= 0) & (cell < n_cells)
    top = np.full(n_cells, -np.inf)
    np.maximum.at(top, cell[inside], positions[inside, 1] + radii[inside])
    top[np.isneginf(top)] = np.nan
    return top
