"""The overlap summary: the 99th percentile (numpy's, bit for bit) and the count above a fraction, of every contact."""

import math

import numpy as np
import pytest

from granjump.dem import ContactLaw, Simulation, Wall
from granjump.dem.readout import percentile
from granjump.errors import InputError


@pytest.mark.parametrize("q", [0.0, 37.5, 50.0, 99.0, 100.0])
def test_percentile_is_numpys_bit_for_bit(q):
    rng = np.random.default_rng(3)
    for n in [*range(1, 40), 101, 1000, 4391]:
        for values in (rng.random(n), rng.integers(0, 4, n) * 0.1, np.full(n, 0.25), rng.lognormal(-3.0, 1.0, n)):
            assert percentile(values, q) == np.percentile(values, q), (n, q)


def test_overlap_stats_summarise_the_contacts_table():
    """A pile in a box (plane bed and back, a segment at its end): p99 and the count above, by hand."""
    law = ContactLaw.from_material(
        young_modulus=1e5, nominal_diameter=0.04, restitution=0.3, tangential_ratio=0.3, friction=0.5, density=2500.0
    )
    rng = np.random.default_rng(7)
    x, z = np.meshgrid(0.03 + np.arange(12) * 0.05, 0.03 + np.arange(6) * 0.05)
    xz = np.column_stack((x.ravel(), z.ravel())) + rng.uniform(-2e-3, 2e-3, (72, 2))
    radii = 0.02 * (1.0 + 0.15 * (2.0 * rng.random(72) - 1.0))
    walls = [
        Wall.plane(point=(0.0, 0.0), normal=(0.0, 1.0), friction=0.3, name="bed"),
        Wall.plane(point=(0.0, 0.0), normal=(1.0, 0.0), friction=0.3, name="back"),
        Wall.segment(point=(0.63, 0.0), direction=(0.0, 1.0), length=0.4, friction=0.3, name="end"),
    ]
    sim = Simulation(xz, radii, law, walls=walls, gravity=(0.0, -9.81), dt=2e-4)
    sim.run(3000)
    c = sim.contacts()
    r = sim.radii
    r_min = np.where(c.j >= 0, np.minimum(r[c.i], r[np.maximum(c.j, 0)]), r[c.i])
    ratios = c.overlap / r_min
    assert len(c) > 100 and np.count_nonzero(c.j < 0) > 10
    fraction = float(np.median(ratios))  # about half of them above
    largest, p99, above = sim.overlap_stats(above=fraction)
    assert p99 == np.percentile(ratios, 99.0)
    assert above == np.count_nonzero(ratios > fraction) and 0 < above < len(c)
    assert largest >= ratios.max() > 0.0
    assert sim.overlap_stats()[2] == 0  # nothing is above an infinite fraction
    empty = Simulation([[0.0, 1.0]], [0.02], law, gravity=(0.0, 0.0))
    empty.run(10)
    assert empty.overlap_stats(above=0.0) == (0.0, 0.0, 0)
    with pytest.raises(InputError, match=r"above = nan must be a fraction >= 0"):
        sim.overlap_stats(above=math.nan)
    with pytest.raises(InputError, match=r"above = -0.1 must be a fraction >= 0"):
        sim.overlap_stats(above=-0.1)
