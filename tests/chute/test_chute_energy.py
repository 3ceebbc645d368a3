"""The energy divergence test."""

import numpy as np
import pytest

from granjump.chute.energy import EnergyBudget, kinetic_energies, potential_energies
from granjump.chute.run import JumpRun
from granjump.chute.settings import RunParameters, scene_settings

SMALL = {
    "incline_length_m": 2.0,
    "reservoir_width_min_m": 0.4,
    "reservoir_height_min_m": 2.0,
    "gate_height_min_m": 0.6,
    "max_time_s": 50.0,
    "fill_max_s": 8.0,
    "toe_target_fraction": 0.65,
}
PARAMS = RunParameters(zeta_deg=20.0, H_m=0.2, d_m=0.04, mu=0.5, e=0.5, seed=5, run_id="small")


def test_energies_by_hand():
    g = (9.81 * np.sin(0.3), -9.81 * np.cos(0.3))
    pos = np.array([[1.0, 0.5], [3.0, 0.0]])
    m = np.array([2.0, 1.0])
    pe = potential_energies(pos, m, g, 3.0)
    assert pe == pytest.approx([2.0 * (g[0] * 2.0 - g[1] * 0.5), 0.0])
    ke = kinetic_energies(np.array([[3.0, 4.0], [0.0, 0.0]]), np.array([0.0, 10.0]), m, np.array([0.1, 0.2]))
    assert ke == pytest.approx([0.5 * 2.0 * 25.0, 0.5 * 0.4 * 1.0 * 0.04 * 100.0])
    budget = EnergyBudget(10.0)
    budget.insert(np.array([1.0, 2.0]))
    budget.remove(np.array([4.0]))
    assert budget.supplied == 9.0 and budget.excess(9.9) == pytest.approx(0.1)


def test_the_grains_never_hold_more_energy_than_was_put_in():
    run = JumpRun(PARAMS, scene_settings(SMALL))
    run._first_grains()
    initial = run.energy.supplied  # the grains laid at rest: their potential energy
    for _ in range(120):  # 5.5 s: filling, grains falling in the reservoir and down the incline
        run.period()
    assert not run.phases.state.finished
    mechanical = run.series.array("kinetic_energy") + run.series.array("potential_energy")
    supplied = run.series.array("energy_supplied")
    # supplied is counted after the period's refill, mechanical before: compare with the previous one
    assert np.all(mechanical[1:] <= supplied[:-1] * (1.0 + 1e-3))
    # the first period: grains laid at rest have hardly moved, little dissipated yet
    assert initial * (1.0 - 1e-2) < mechanical[0] <= initial
    assert run.series.array("kinetic_energy")[-1] > 5.0  # grains are falling and flowing


def test_energy_from_nothing_stops_the_run_as_blow_up():
    run = JumpRun(PARAMS, scene_settings(SMALL))
    for _ in range(20):
        run.period()
    sim = run.sim
    x, z = sim.positions.T
    deposit = (x > 1.4) & (x < 1.9)
    ids = np.flatnonzero(deposit & (z > z[deposit].max() - 0.03))  # the deposit's top row: nothing above them
    assert ids.size >= 5  # 5 x 38 J: more than the scene has put in so far
    # each sent upwards at 30 m/s, by no source the scene knows of: what a divergence does
    sim.teleport(ids, sim.positions[ids], velocities=np.tile([0.0, 30.0], (ids.size, 1)))
    run.period()
    st = run.phases.state
    assert st.finished and st.status == "blow_up"
    assert "energy grew without a source" in st.reason
