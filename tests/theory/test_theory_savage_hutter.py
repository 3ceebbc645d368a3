"""Savage–Hutter k (Eq. 4) at chosen frictions against values worked by hand."""

import pytest

from granjump.theory import savage_hutter_k

# μ = 0.5, μ_b = 0.25: 1 + μ² = 1.25, (1 + μ_b²)/(1 + μ²) = 0.85, √0.15 = 0.3872983346
# μ = 1.0, μ_b = 0.25: 1 + μ² = 2,    (1 + μ_b²)/(1 + μ²) = 0.53125, √0.46875 = 0.6846531969
HAND_VALUES = [
    (0.5, 0.25, False, 2.5 * (1 - 0.3872983346) - 1),
    (0.5, 0.25, True, 2.5 * (1 + 0.3872983346) - 1),
    (1.0, 0.25, False, 4.0 * (1 - 0.6846531969) - 1),
    (1.0, 0.25, True, 4.0 * (1 + 0.6846531969) - 1),
]


@pytest.mark.parametrize("mu, mu_b, passive, expected", HAND_VALUES)
def test_savage_hutter_k_against_hand_values(mu, mu_b, passive, expected):
    assert savage_hutter_k(mu, mu_b, passive) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("passive", [False, True])
def test_k_is_one_below_the_bed_friction(passive):
    assert savage_hutter_k(0.1, 0.25, passive) == 1.0


def test_active_and_passive_meet_at_the_bed_friction():
    assert savage_hutter_k(0.25, 0.25, False) == pytest.approx(1.125, rel=1e-12)
    assert savage_hutter_k(0.25, 0.25, True) == pytest.approx(1.125, rel=1e-12)


def test_negative_friction_is_refused():
    with pytest.raises(ValueError):
        savage_hutter_k(-0.1, 0.25, True)
