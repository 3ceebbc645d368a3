"""The three-segment fit of the averaged free surface: start and end within one cell."""

import numpy as np
import pytest

from granjump.analysis import segment_fit
from granjump.analysis.surface import SurfaceFit, _least_squares, fit_three_segments, mean_surface, segment_basis

CELL = 0.04
X = (np.arange(110) + 0.5) * CELL + 1.0  # a window 4.4 m long, cells one grain wide


def piecewise(x_start, x_end, h_in, h_end, slope_out):
    return SurfaceFit(x_start, x_end, h_in, h_end, slope_out, 0.0).height(X)


def test_noise_free_surface_gives_back_every_parameter():
    truth = (2.513, 3.071, 0.12, 0.36, 0.04)
    fit = fit_three_segments(X, piecewise(*truth), min_segment_cells=3)
    got = (fit.x_start, fit.x_end, fit.h_in, fit.h_end, fit.slope_out)
    assert got == pytest.approx(truth, rel=1e-6, abs=1e-7)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize(
    "truth", [(2.513, 3.071, 0.12, 0.36, 0.04), (2.2, 3.5, 0.2, 0.5, 0.0), (3.01, 3.17, 0.1, 0.3, -0.02)]
)
def test_noisy_averaged_surface_gives_start_and_end_within_one_cell(seed, truth):
    rng = np.random.default_rng(seed)
    snapshots = piecewise(*truth)[None, :] + rng.normal(0.0, 0.5 * CELL, (100, X.size))
    fit = fit_three_segments(X, mean_surface(snapshots, 0.5), min_segment_cells=3)
    assert abs(fit.x_start - truth[0]) < CELL
    assert abs(fit.x_end - truth[1]) < CELL


def test_search_ranges_confine_the_breakpoints():
    h = piecewise(2.5, 3.1, 0.12, 0.36, 0.0)
    fit = fit_three_segments(X, h, 3, start_range=(1.5, 2.0), end_range=(3.4, 3.6))
    assert 1.5 <= fit.x_start <= 2.0 and 3.4 <= fit.x_end <= 3.6


def test_too_few_cells_are_refused():
    with pytest.raises(ValueError):
        fit_three_segments(X[:6], piecewise(2.5, 3.1, 0.1, 0.3, 0.0)[:6], min_segment_cells=3)


def test_rarely_occupied_cells_leave_the_average():
    snapshots = np.full((10, 3), np.nan)
    snapshots[:, 0] = 0.1
    snapshots[:4, 1] = 0.2  # occupied in 4 of 10 snapshots
    snapshots[:6, 2] = 0.3
    averaged = mean_surface(snapshots, 0.5)
    assert averaged[0] == pytest.approx(0.1)
    assert np.isnan(averaged[1])
    assert averaged[2] == pytest.approx(0.3)


def thinning(x_start, x_end, h_toe, h_end, slope_out, slope_in):
    return SurfaceFit(x_start, x_end, h_toe, h_end, slope_out, 0.0, slope_in).height(X)


def test_sloped_first_segment_gives_back_the_depth_at_the_toe():
    truth = (2.513, 3.071, 0.12, 0.36, 0.04, -0.03)  # the incoming flow thins by 3 cm per metre
    fit = fit_three_segments(X, thinning(*truth), 3, sloped=True)
    # the breakpoints to the refinement's tolerance (a thousandth of a cell), the rest to match
    assert (fit.x_start, fit.x_end) == pytest.approx(truth[:2], abs=1e-3 * CELL)
    assert (fit.h_in, fit.h_end, fit.slope_out, fit.slope_in) == pytest.approx(truth[2:], abs=1e-5)


@pytest.mark.parametrize("seed", range(3))
def test_a_flat_first_segment_sits_above_a_thinning_toe_and_the_sloped_one_does_not(seed):
    x_start, h_toe, slope_in = 3.2, 0.12, -0.03
    rng = np.random.default_rng(seed)
    snapshots = thinning(x_start, 3.8, h_toe, 0.36, 0.02, slope_in)[None, :] + rng.normal(0, 0.5 * CELL, (100, X.size))
    h = mean_surface(snapshots, 0.5)
    flat, sloped = fit_three_segments(X, h, 3), fit_three_segments(X, h, 3, sloped=True)
    # the flat level is the mean depth of the first segment, about half its thinning above the toe
    expected_flat = h_toe - slope_in * 0.5 * (x_start - X[0])
    assert flat.h_in == pytest.approx(expected_flat, abs=0.01)
    assert flat.h_in - h_toe > 0.02
    assert sloped.h_in == pytest.approx(h_toe, abs=0.005)
    assert sloped.slope_in == pytest.approx(slope_in, abs=0.004)
    assert abs(sloped.x_start - x_start) < CELL


def test_a_rising_first_segment_is_held_flat_where_the_flow_cannot_thicken():
    h = thinning(2.513, 3.071, 0.12, 0.36, 0.04, +0.02)
    held = fit_three_segments(X, h, 3, sloped=True)
    free = fit_three_segments(X, h, 3, sloped=True, thinning_only=False)
    assert held.slope_in == 0.0
    assert free.slope_in == pytest.approx(0.02, abs=1e-6)


@pytest.mark.parametrize("sloped, thinning_only", [(False, False), (True, False), (True, True)])
def test_the_compiled_residual_sum_is_the_least_squares_one(sloped, thinning_only):
    """The Nelder–Mead refinement's compiled residual sum equals numpy's least squares on the same
    design, at random breakpoints over a noisy jump, with rising and thinning first segments."""
    rng = np.random.default_rng(7)
    x = np.arange(0.02, 3.0, 0.04)
    truth = SurfaceFit(1.1, 1.9, 0.2, 0.55, -0.05, 0.0, 0.0)
    checked = 0
    for slope_in in (-0.08, 0.0, 0.06):
        h = truth.height(x) + slope_in * np.minimum(x - truth.x_start, 0.0) + 0.01 * rng.standard_normal(x.size)
        for _ in range(40):
            x_s = rng.uniform(0.2, 2.0)
            x_e = x_s + rng.uniform(0.05, 0.9)
            numpy_sse = _least_squares(segment_basis(x, x_s, x_e, sloped), h, thinning_only)[1]
            compiled = segment_fit.profiled_sse(x, h, x_s, x_e, sloped, thinning_only)
            assert compiled == pytest.approx(float(numpy_sse), rel=1e-9, abs=1e-15)
            checked += 1
    assert checked == 120


def test_the_design_matrix_is_the_three_segment_model():
    """segment_basis, one pair of breakpoints or a stack of them, is the model written out: level
    h_in, a straight ramp to h_end, a straight outgoing surface of slope s_out, and the sloped
    first segment's s_in (x − x_s) upstream of the toe."""
    x = np.arange(0.02, 3.0, 0.04)
    x_s, ends = 1.1, np.array([1.5, 1.9, 2.6])
    for x_e in ends:
        ramp = np.clip((x - x_s) / (x_e - x_s), 0.0, 1.0)
        expected = np.column_stack([1.0 - ramp, ramp, np.maximum(x - x_e, 0.0), np.minimum(x - x_s, 0.0)])
        np.testing.assert_array_equal(segment_basis(x, x_s, x_e, sloped=True), expected)
        np.testing.assert_array_equal(segment_basis(x, x_s, x_e), expected[:, :3])
    stack = segment_basis(x, x_s, ends, sloped=True)
    assert stack.shape == (ends.size, x.size, 4)
    for p, x_e in enumerate(ends):
        np.testing.assert_array_equal(stack[p], segment_basis(x, x_s, x_e, sloped=True))
    grid = x[:74].reshape(2, -1)  # SurfaceFit.height keeps the shape of its positions
    assert segment_basis(grid, x_s, 1.9, sloped=True).shape == (*grid.shape, 4)
