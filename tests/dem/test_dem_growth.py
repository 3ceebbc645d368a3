"""History survives when a grain owns more contacts than its initial slots; the list grows.

A big grain (id 0, the smaller id of every pair it is in) is held in a ring of 16 small fixed
grains and turned at a constant, locked spin: each contact's spring then builds
F_t = k_s ω l_big dt per step until it reaches μ F_n. Rebuilt every step, every contact's
history goes through the big grain's slots (16 > 8 initial slots).
"""

import math

import numpy as np

import granjump.dem.threads as engine_threads
from granjump.dem import ContactLaw, EngineOptions, Simulation, Wall, max_threads, set_threads
from granjump.dem.simulation import INITIAL_PAIRS_PER_GRAIN, INITIAL_SLOTS

R_BIG, R_SMALL, DELTA = 0.05, 0.01, 2.0e-4
RING = 16
OMEGA = 0.01
STEPS = 200
MU = 0.5


def law():
    return ContactLaw.from_material(
        young_modulus=1.0e6,
        nominal_diameter=0.04,
        restitution=0.5,
        tangential_ratio=0.3,
        friction=MU,
        density=2500.0,
    )


def ring_scene():
    angles = 2.0 * math.pi * np.arange(RING) / RING
    ring = (R_BIG + R_SMALL - DELTA) * np.column_stack((np.cos(angles), np.sin(angles)))
    xz = np.vstack(([0.0, 0.0], ring))
    r = np.r_[R_BIG, np.full(RING, R_SMALL)]
    blocked = np.ones((RING + 1, 3), dtype=bool)  # nothing moves; the big grain's spin is held
    dt = 1.0e-5
    sim = Simulation(
        xz,
        r,
        law(),
        gravity=(0.0, 0.0),
        dt=dt,
        spins=np.r_[OMEGA, np.zeros(RING)],
        blocked=blocked,
        options=EngineOptions(skin=0.0, resort_interval=1),
    )
    return sim, dt


def test_history_through_grown_slots():
    sim, dt = ring_scene()
    sim.run(STEPS)
    assert sim.rebuild_count == STEPS
    c = sim.contacts()
    assert len(c) == RING and np.all(c.i == 0)
    fn = law().normal_stiffness * DELTA
    expected = STEPS * law().tangential_stiffness * OMEGA * (R_BIG - 0.5 * DELTA) * dt
    assert expected < MU * fn  # still building: a lost history would show
    np.testing.assert_allclose(c.normal_force, fn, rtol=1e-9)
    np.testing.assert_allclose(c.tangential_force, expected, rtol=1e-9)
    assert sim._state.slot_partner.shape[1] > INITIAL_SLOTS


def test_the_threaded_kernel_grows_the_slots_as_the_serial_one(monkeypatch):
    """The threaded park (by region; edge grains by the incidence table) runs out of slots, grows them, parks again."""
    serial, _ = ring_scene()
    serial.run(STEPS)
    monkeypatch.setattr(engine_threads, "THREADED_FROM", 1)  # the threaded kernel, on 2 threads where there are
    threaded, _ = ring_scene()
    set_threads(min(2, max_threads()))
    try:
        threaded.run(STEPS)
    finally:
        set_threads(1)
    a, b = serial.get_state(), threaded.get_state()
    assert threaded._state.slot_partner.shape[1] > INITIAL_SLOTS
    for key, value in a.items():
        if isinstance(value, np.ndarray):
            assert value.tobytes() == b[key].tobytes(), key


def test_pair_list_grows_with_a_thick_skin():
    a = 0.0405  # triangular lattice: 12 neighbours within 2r + skin = 0.08, 6 pairs per grain
    i, k = np.meshgrid(np.arange(12), np.arange(12))
    xz = np.column_stack(((i + 0.5 * (k % 2)).ravel() * a, 0.021 + k.ravel() * a * math.sqrt(3.0) / 2.0))
    bed = Wall.plane(point=(0.0, 0.0), normal=(0.0, 1.0), friction=0.3)
    sim = Simulation(
        xz, np.full(len(xz), 0.02), law(), walls=[bed], gravity=(0.0, -9.81), options=EngineOptions(skin=1.0)
    )
    sim.run(300)
    assert sim._state.pair_index.shape[1] > INITIAL_PAIRS_PER_GRAIN * len(xz)
    pos = sim.positions
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).T)
    touching = {(p, q) for p, q in zip(*np.nonzero(d < 0.04), strict=True) if p < q}
    c = sim.contacts()
    assert touching and {(int(p), int(q)) for p, q in zip(c.i, c.j, strict=True) if q >= 0} == touching
