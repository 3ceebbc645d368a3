"""The three-segment surface model's design rows and its residual sum at fixed breakpoints, compiled.

:func:`basis_row` is the one home of the model's design row; :func:`fill_basis` lays rows out
for :func:`granjump.analysis.surface.segment_basis` (the grid search, the final fit and
:meth:`~granjump.analysis.surface.SurfaceFit.height`), and :func:`profiled_sse` uses it inside
its loops.

The Nelder–Mead refinement of :func:`granjump.analysis.surface.fit_three_segments` evaluates the
profiled residual sum some sixty times per fit and a run's analysis fits about two hundred
times (the nominal fit, its window shifts and the bootstrap); in numpy each evaluation is a
dozen small array operations. Here one pass over the cells accumulates the normal equations of
the linear least-squares problem in (h_in, h_end, s_out[, s_in]), Gaussian elimination with
partial pivoting solves them, and a second pass sums the squared residuals: the same problem
as :func:`granjump.analysis.surface._least_squares` (the model and its ``thinning_only`` rule
are described there), equal to it to rounding (``tests/analysis/test_analysis_surface.py``).
"""

from __future__ import annotations

import numpy as np

from granjump.jit import njit


@njit
def basis_row(x: float, x_start: float, x_end: float) -> tuple[float, float, float, float]:
    """The design row at x for breakpoints x_s < x_e, in (h_in, h_end, s_out, s_in):
    (1 − ramp, ramp, max(x − x_e, 0), min(x − x_s, 0)), ramp = (x − x_s)/(x_e − x_s) clipped to [0, 1]."""
    ramp = (x - x_start) / (x_end - x_start)
    ramp = min(max(ramp, 0.0), 1.0)
    return 1.0 - ramp, ramp, max(x - x_end, 0.0), min(x - x_start, 0.0)


@njit
def fill_basis(x: np.ndarray, x_start: np.ndarray, x_end: np.ndarray, out: np.ndarray) -> None:
    """The design rows (:func:`basis_row`) of the cells ``x`` (n) for each pair p of breakpoints
    (x_start[p], x_end[p]) into ``out`` (k, n, 4); a breakpoint array of one element serves every pair."""
    for p in range(out.shape[0]):
        x_s = x_start[0] if x_start.size == 1 else x_start[p]
        x_e = x_end[0] if x_end.size == 1 else x_end[p]
        for k in range(x.size):
            out[p, k, 0], out[p, k, 1], out[p, k, 2], out[p, k, 3] = basis_row(x[k], x_s, x_e)


@njit
def _solve_sse(x: np.ndarray, h: np.ndarray, x_start: float, x_end: float, m: int) -> tuple[float, float]:
    """Residual sum and the last coefficient of the least-squares fit on the first ``m`` columns
    (m = 3 flat, 4 sloped); (inf, 0) for a singular system."""
    a = np.zeros((4, 5))  # the normal equations, right-hand side in the last column
    for k in range(x.size):
        row = basis_row(x[k], x_start, x_end)
        for i in range(m):
            for j in range(m):
                a[i, j] += row[i] * row[j]
            a[i, 4] += row[i] * h[k]
    for col in range(m):  # elimination with partial pivoting
        pivot = col
        for r in range(col + 1, m):
            if abs(a[r, col]) > abs(a[pivot, col]):
                pivot = r
        if a[pivot, col] == 0.0:
            return np.inf, 0.0
        if pivot != col:
            for j in range(5):
                a[col, j], a[pivot, j] = a[pivot, j], a[col, j]
        for r in range(col + 1, m):
            factor = a[r, col] / a[col, col]
            for j in range(col, 5):
                a[r, j] -= factor * a[col, j]
    coeffs = np.zeros(4)
    for i in range(m - 1, -1, -1):
        total = a[i, 4]
        for j in range(i + 1, m):
            total -= a[i, j] * coeffs[j]
        coeffs[i] = total / a[i, i]
    sse = 0.0
    for k in range(x.size):
        row = basis_row(x[k], x_start, x_end)
        model = 0.0
        for i in range(m):
            model += row[i] * coeffs[i]
        residual = model - h[k]
        sse += residual * residual
    return sse, coeffs[m - 1]


@njit
def profiled_sse(
    x: np.ndarray, h: np.ndarray, x_start: float, x_end: float, sloped: bool, thinning_only: bool
) -> float:
    """Least residual sum of the model with breakpoints (x_start, x_end) over the cells (x, h):
    flat first segment, or ``sloped`` (with ``thinning_only`` a rising first segment is replaced
    by the flat fit)."""
    if not sloped:
        return _solve_sse(x, h, x_start, x_end, 3)[0]
    sse, slope_in = _solve_sse(x, h, x_start, x_end, 4)
    if thinning_only and slope_in > 0.0:
        return _solve_sse(x, h, x_start, x_end, 3)[0]
    return sse
