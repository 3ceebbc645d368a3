"""The (x, z) grid of the coarse-grained fields: cell edges, centres, sizes and areas."""

from dataclasses import dataclass

import numpy as np

from granjump.errors import InputError

# Relative tolerance for "the span is a whole number of cells" on a periodic grid.
_WHOLE_CELLS_RTOL = 1e-9


def check_edges(edges, name):
    """Return ``edges`` as a float64 array (n+1,), n ≥ 1, finite and strictly increasing."""
    values = np.array(edges, dtype=np.float64)
    if values.ndim != 1 or values.shape[0] < 2:
        raise InputError(f"{name} must be a 1-D array of at least 2 edges, got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise InputError(f"{name} must be finite, got {values}")
    steps = np.diff(values)
    if np.any(steps <= 0.0):
        bad = int(np.argmax(steps <= 0.0))
        raise InputError(
            f"{name} must be strictly increasing, but {name}[{bad + 1}] = {values[bad + 1]} "
            f"≤ {name}[{bad}] = {values[bad]}"
        )
    return values


@dataclass(frozen=True)
class FieldGrid:
    """Rectangular cells [x_edges[l], x_edges[l+1]) × [z_edges[k], z_edges[k+1]).

    Per-cell arrays are shaped (nz, nx) (dimensions ``z`` × ``x`` of sim.nc). With
    ``periodic_x`` the x edges span exactly one period L = x_edges[-1] − x_edges[0]: grains,
    branch segments and contact points are wrapped into it.
    """

    x_edges: np.ndarray
    z_edges: np.ndarray
    periodic_x: bool = False

    def __post_init__(self):
        object.__setattr__(self, "x_edges", check_edges(self.x_edges, "x_edges"))
        object.__setattr__(self, "z_edges", check_edges(self.z_edges, "z_edges"))
        object.__setattr__(self, "periodic_x", bool(self.periodic_x))

    @classmethod
    def uniform(cls, x_min, x_max, dx, z_max, dz, z_min=0.0, periodic_x=False):
        """Cells exactly dx × dz from (x_min, z_min), as many as reach x_max and z_max.

        The last edges are x_min + nx·dx ≥ x_max and z_min + nz·dz ≥ z_max with
        nx = ⌈(x_max − x_min)/dx⌉, nz = ⌈(z_max − z_min)/dz⌉. A periodic grid needs
        (x_max − x_min)/dx to be a whole number, so that the cells tile the period.
        """
        for name, size in (("field_dx", dx), ("field_dz", dz)):
            if not (np.isfinite(size) and size > 0.0):
                raise InputError(f"{name} = {size} must be a positive length in metres")
        if not x_max > x_min:
            raise InputError(f"x_max = {x_max} must exceed x_min = {x_min}")
        if not z_max > z_min:
            raise InputError(f"z_max = {z_max} must exceed z_min = {z_min}")
        x_cells = (x_max - x_min) / dx
        nx = int(np.ceil(x_cells * (1.0 - _WHOLE_CELLS_RTOL)))
        if periodic_x and abs(x_cells - round(x_cells)) > _WHOLE_CELLS_RTOL * x_cells:
            raise InputError(
                f"a periodic grid needs a whole number of cells: period {x_max - x_min} m "
                f"/ field_dx {dx} m = {x_cells:.6g}"
            )
        nz = int(np.ceil((z_max - z_min) / dz * (1.0 - _WHOLE_CELLS_RTOL)))
        x_edges = x_min + dx * np.arange(nx + 1)
        if periodic_x:
            x_edges[-1] = x_max
        return cls(x_edges, z_min + dz * np.arange(nz + 1), periodic_x)

    @property
    def shape(self):
        """(nz, nx)."""
        return (self.z_edges.shape[0] - 1, self.x_edges.shape[0] - 1)

    @property
    def x(self):
        """Cell centres along x (nx,), m."""
        return 0.5 * (self.x_edges[1:] + self.x_edges[:-1])

    @property
    def z(self):
        """Cell centres along z (nz,), m."""
        return 0.5 * (self.z_edges[1:] + self.z_edges[:-1])

    @property
    def dx(self):
        """Cell widths (nx,), m."""
        return np.diff(self.x_edges)

    @property
    def dz(self):
        """Cell heights (nz,), m."""
        return np.diff(self.z_edges)

    @property
    def cell_area(self):
        """Cell areas dz ⊗ dx (nz, nx), m²."""
        return np.outer(self.dz, self.dx)

    @property
    def period(self):
        """The periodic length L along x, or 0.0 for an open grid (the kernels' convention)."""
        return float(self.x_edges[-1] - self.x_edges[0]) if self.periodic_x else 0.0
