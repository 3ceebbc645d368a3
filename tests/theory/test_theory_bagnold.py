"""Eq. 3's Bagnold profile and its Boussinesq coefficient against the closed form."""

import numpy as np
import pytest

from granjump.theory import bagnold_beta, bagnold_shear_increment, bagnold_velocity

G, D = 9.81, 0.04
Z0 = 1.5 * D


def test_profile_slides_at_u_b_on_z0_and_gains_delta_at_the_surface():
    depth, u_b, a = 0.3, 0.8, 0.05
    assert bagnold_velocity(Z0, u_b, a, depth, D, Z0, G) == pytest.approx(u_b, rel=1e-14)
    top = bagnold_velocity(depth, u_b, a, depth, D, Z0, G)
    assert top - u_b == pytest.approx(bagnold_shear_increment(a, depth, D, Z0, G), rel=1e-14)


@pytest.mark.parametrize("u_b, a", [(0.0, 0.05), (0.8, 0.05), (2.0, 0.01)])
def test_beta_closed_form_matches_numerical_layer_average(u_b, a):
    depth = 0.3
    edges = np.linspace(Z0, depth, 200001)
    z = 0.5 * (edges[1:] + edges[:-1])
    u = bagnold_velocity(z, u_b, a, depth, D, Z0, G)
    numerical = np.mean(u**2) / np.mean(u) ** 2
    closed = bagnold_beta(u_b, bagnold_shear_increment(a, depth, D, Z0, G))
    assert closed == pytest.approx(numerical, rel=1e-7)


def test_beta_limits_no_slip_and_plug():
    assert bagnold_beta(0.0, 1.0) == pytest.approx(1.25, rel=1e-14)
    assert bagnold_beta(1.0, 0.0) == pytest.approx(1.0, rel=1e-14)
