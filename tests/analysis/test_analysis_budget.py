"""Integrals along the bed, μ_e and the momentum budget, on cases with known answers."""

import math

import numpy as np
import pytest
from synthetic_sim import SyntheticJump, build_sim, column_state, momentum_resultant

from granjump.analysis.budget import effective_basal_friction, integrate_along_bed, interval_weights
from granjump.analysis.measure import measure_jump

DX = 0.08
X = (np.arange(20) + 0.5) * DX


def test_interval_weights_cut_partial_cells():
    weights = interval_weights(X, DX, 0.1, 0.3)
    assert weights.sum() == pytest.approx(0.2, rel=1e-12)
    assert weights[1] == pytest.approx(0.06, rel=1e-12)  # cell [0.08, 0.16] from 0.1


def test_integral_of_a_linear_profile_is_exact_on_whole_cells():
    assert integrate_along_bed(X, DX, 2.0 * X, 0.16, 0.8) == pytest.approx(0.8**2 - 0.16**2, rel=1e-12)


def test_effective_friction_of_a_uniform_ratio_is_that_ratio():
    normal = 100.0 + 30.0 * X
    assert effective_basal_friction(X, DX, 0.42 * normal, normal, 0.33, 1.21) == pytest.approx(0.42, rel=1e-12)


def test_unloaded_bed_has_no_friction():
    assert math.isnan(effective_basal_friction(X, DX, np.zeros_like(X), np.zeros_like(X), 0.2, 0.6))


def test_a_jump_whose_bed_shear_closes_each_slice_has_no_residual(default_measurement):
    assert abs(default_measurement.values["momentum_residual"]) < 1e-3


def test_a_bed_that_only_balances_gravity_leaves_the_jump_unbalanced_by_its_momentum_change(quick_settings):
    # With τ_b = tan ζ σ_b everywhere, weight and friction cancel slice by slice and the budget
    # is left with R = F(x₁) − F(x₂), F = ∫(ρu² + σ_xx) dz of the column model.
    spec = SyntheticJump(balanced_bed=False)
    measured = measure_jump(build_sim(spec), quick_settings)
    x_in, x_out = measured.values["station_x"], measured.values["station_x_star"]
    f_in, f_out = momentum_resultant(spec, x_in), momentum_resultant(spec, x_out)
    state = column_state(spec, x_in)
    pressure_in = 0.5 * state["k"] * state["rho"] * spec.g * math.cos(spec.zeta) * state["h"] ** 2
    expected = (f_in - f_out) / (f_in - pressure_in)
    assert abs(expected) > 0.03
    assert measured.values["momentum_residual"] == pytest.approx(expected, rel=0.02)
