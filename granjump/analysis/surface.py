r"""The time-averaged free surface and its continuous three-segment fit.

The paper's jump starts where the averaged surface stops being parallel to the bed and ends
where its slope becomes constant. Rather than thresholds on a noisy derivative, the surface
h(x) over a window is fitted by the continuous piecewise-linear model

    h(x) = h_in + s_in (x − x_s)                        x ≤ x_s   (incoming flow)
         = h_in + (h_end − h_in)(x − x_s)/(x_e − x_s)   x_s < x < x_e   (the jump)
         = h_end + s_out (x − x_e)                      x ≥ x_e   (outgoing flow, constant slope)

with s_in = 0 (the paper's flat first segment, parallel to the bed) or free (a sloped first
segment: the incoming flow still thinning as it accelerates, so that h_in is the depth at
the toe itself). A sloped first segment is held to s_in ≤ 0 where the flow cannot thicken
(``thinning_only``): on a slope steeper than the bed friction the incoming flow accelerates,
and a rising first segment would only be the foot of the jump.

For fixed breakpoints (x_s, x_e) the model is linear in (h_in, h_end, s_out[, s_in]), so the
sum of squared residuals is minimised exactly by least squares (with s_in ≤ 0, the
unconstrained minimum if it obeys the bound, else the flat fit: a convex quadratic with one
linear bound has its minimum on the bound when the free minimum violates it); the
breakpoints are found by a grid search over the surface cells followed by a Nelder–Mead
refinement of that profiled sum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from granjump.analysis import segment_fit

#: penalty returned for breakpoints outside their allowed range (m², far above any residual sum)
_OUT_OF_RANGE = 1e30
#: relative slack on "the ramp is at least one cell long" for breakpoints on cell centres
_CELL_SLACK = 1e-9
#: the Nelder–Mead refinement stops at breakpoints this fine (fraction of a cell) ...
_BREAKPOINT_TOLERANCE = 1e-3
#: ... or at this relative change of the residual sum
_RESIDUAL_TOLERANCE = 1e-12


@dataclass(frozen=True)
class SurfaceFit:
    """The fitted jump geometry: breakpoints (m), levels (m), outgoing slope dh/dx (1), rms residual (m)."""

    x_start: float
    x_end: float
    h_in: float
    h_end: float
    slope_out: float
    rms: float
    slope_in: float = 0.0

    def height(self, x):
        """The fitted surface h(x) (m)."""
        basis = segment_basis(np.asarray(x, dtype=float), self.x_start, self.x_end, sloped=True)
        return basis @ np.array([self.h_in, self.h_end, self.slope_out, self.slope_in])


def mean_surface(free_surface: np.ndarray, min_occupied_fraction: float) -> np.ndarray:
    """Average the (snapshot, x) highest-grain surfaces over snapshots (m).

    A cell occupied in fewer than ``min_occupied_fraction`` of the snapshots is NaN.
    """
    snapshots = np.asarray(free_surface, dtype=float)
    occupied = np.isfinite(snapshots).sum(axis=0)
    total = np.where(occupied > 0, np.nansum(snapshots, axis=0), np.nan)
    enough = occupied >= max(1.0, min_occupied_fraction * snapshots.shape[0])
    return np.where(enough, total / np.maximum(occupied, 1), np.nan)


def segment_basis(x: np.ndarray, x_start, x_end, sloped: bool = False) -> np.ndarray:
    """The design matrix of the model (:func:`segment_fit.basis_row`) over the cells x: for one pair
    of breakpoints x_s < x_e, (..., 3) in (h_in, h_end, s_out), or with ``sloped`` (..., 4) in
    (h_in, h_end, s_out, s_in), over x's shape; for 1-D arrays of pairs (either may be one
    value), a stack (k, n, 3 or 4) over the 1-D cells x."""
    x = np.asarray(x, dtype=float)
    starts = np.atleast_1d(np.asarray(x_start, dtype=float))
    ends = np.atleast_1d(np.asarray(x_end, dtype=float))
    rows = np.empty((max(starts.size, ends.size), x.size, 4))
    segment_fit.fill_basis(x.ravel(), starts, ends, rows)
    basis = rows if np.ndim(x_start) or np.ndim(x_end) else rows[0].reshape(*x.shape, 4)
    return basis if sloped else np.ascontiguousarray(basis[..., :3])


def _solve(basis: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients (..., m) and residual sums (...) of h ≈ basis·c for a stack of designs (..., n, m)."""
    transposed = np.swapaxes(basis, -1, -2)
    coeffs = np.linalg.solve(transposed @ basis, (transposed @ h)[..., None])[..., 0]
    residual = (basis @ coeffs[..., None])[..., 0] - h
    return coeffs, (residual * residual).sum(axis=-1)


def _least_squares(basis: np.ndarray, h: np.ndarray, thinning_only: bool) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients (..., 4) in (h_in, h_end, s_out, s_in) and residual sums of a stack of designs.

    ``basis`` has 3 columns (flat first segment: s_in = 0) or 4 (sloped). With
    ``thinning_only`` a sloped fit whose s_in comes out positive is replaced by the flat fit.
    """
    if basis.shape[-1] == 3:
        coeffs, sse = _solve(basis, h)
        return np.concatenate([coeffs, np.zeros_like(coeffs[..., :1])], axis=-1), sse
    coeffs, sse = _solve(basis, h)
    if thinning_only:
        rising = coeffs[..., 3] > 0.0
        if np.any(rising):
            flat, flat_sse = _least_squares(basis[..., :3], h, False)
            coeffs = np.where(rising[..., None], flat, coeffs)
            sse = np.where(rising, flat_sse, sse)
    return coeffs, sse


def fit_three_segments(
    x: np.ndarray,
    h: np.ndarray,
    min_segment_cells: int,
    start_range: tuple[float, float] | None = None,
    end_range: tuple[float, float] | None = None,
    sloped: bool = False,
    thinning_only: bool = True,
) -> SurfaceFit:
    """Least-squares continuous three-segment fit of the surface h(x) (finite values only).

    Each of the incoming and outgoing segments keeps at least ``min_segment_cells`` cells;
    the ramp is at least one cell long. ``start_range`` and ``end_range`` (m) restrict the
    breakpoints' search (the bootstrap refits search near the nominal fit). ``sloped`` frees
    the first segment's slope (held ≤ 0 with ``thinning_only``; see the module docstring).
    """
    keep = np.isfinite(x) & np.isfinite(h)
    x, h = np.asarray(x, dtype=float)[keep], np.asarray(h, dtype=float)[keep]
    if x.size < 2 * min_segment_cells + 1:
        raise ValueError(f"{x.size} surface cells are too few for a three-segment fit")
    cell = float(np.median(np.diff(x)))
    lowest_start = x[min_segment_cells - 1]
    highest_end = x[-min_segment_cells]
    start_lo, start_hi = start_range if start_range else (lowest_start, highest_end)
    end_lo, end_hi = end_range if end_range else (lowest_start, highest_end)
    start_lo, end_hi = max(start_lo, lowest_start), min(end_hi, highest_end)

    def allowed(x_s: float, x_e: float) -> bool:
        return start_lo <= x_s <= start_hi and end_lo <= x_e <= end_hi and x_e - x_s >= cell

    starts = x[(x >= start_lo) & (x <= start_hi)]
    ends = x[(x >= end_lo) & (x <= end_hi)]
    best = (np.inf, np.nan, np.nan)
    for x_s in starts:
        candidates = ends[ends - x_s >= cell * (1.0 - _CELL_SLACK)]
        if candidates.size == 0:
            continue
        basis = segment_basis(x, x_s, candidates, sloped)
        _, sse = _least_squares(basis, h, thinning_only)
        i = int(np.argmin(sse))
        if sse[i] < best[0]:
            best = (float(sse[i]), float(x_s), float(candidates[i]))
    if not np.isfinite(best[0]):
        raise ValueError("no admissible breakpoints for a three-segment fit in the window")

    def profiled_sse(breaks: np.ndarray) -> float:
        x_s, x_e = float(breaks[0]), float(breaks[1])
        if not allowed(x_s, x_e):
            return _OUT_OF_RANGE
        return segment_fit.profiled_sse(x, h, x_s, x_e, sloped, thinning_only)

    simplex = np.array([[best[1], best[2]], [best[1] + 0.5 * cell, best[2]], [best[1], best[2] + 0.5 * cell]])
    result = minimize(
        profiled_sse,
        simplex[0],
        method="Nelder-Mead",
        options={
            "initial_simplex": simplex,
            "xatol": _BREAKPOINT_TOLERANCE * cell,
            "fatol": _RESIDUAL_TOLERANCE * (1.0 + best[0]),
        },
    )
    x_s, x_e = result.x if result.fun < best[0] else np.array(best[1:])
    coeffs, sse = _least_squares(segment_basis(x, x_s, x_e, sloped), h, thinning_only)
    return SurfaceFit(
        float(x_s),
        float(x_e),
        float(coeffs[0]),
        float(coeffs[1]),
        float(coeffs[2]),
        float(np.sqrt(sse / x.size)),
        float(coeffs[3]),
    )
