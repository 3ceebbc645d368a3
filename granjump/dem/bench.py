"""``granjump bench``: time the engine on the standard periodic chute (``--threads`` T, default 1).

The scene mirrors LAMMPS's granular chute benchmark (``bench/in.chute_lammps`` in the
repository, with its runner and README): N/20 columns × 20 layers on a square
lattice of spacing a = 1.15 d_max (origin (0.5 a, 0.6 a), layers between the bed at z = 0.05 m
and 0.05 + 20 a), x jittered uniformly by ±3 mm, d = 4 cm ± 15 % uniform, ρ_p = 2500,
k_n = 2e4 N/m, k_s = 0.3 k_n, e = 0.5, μ = 0.5, μ_b = 0.25 on a flat bed, ζ = 20°,
dt = 3e-4 s, periodic along x over N/20 · a. 2000 untimed steps (compilation included), then
the timed steps in one ``run`` call. The last line printed is one JSON object, with the thread
count (results do not depend on it, only the time does).

``--scaling`` measures the curve instead: one scene, ``--rounds`` rounds of ``--steps`` steps at
1, 2, 4, … threads up to ``--threads`` (default: all the process may use), each round beside
two reference loops of the machine's own (:mod:`granjump.dem.scaling`).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numba
import numpy as np

from granjump.dem import ContactLaw, EngineOptions, Simulation, Wall, get_threads, max_threads, set_threads
from granjump.dem.scaling import measure_scaling, scaling_table, thread_counts
from granjump.errors import InputError
from granjump.machine import machine_attrs

DIAMETER = 0.04
POLYDISPERSITY = 0.15
DENSITY = 2500.0
YOUNG = 1.0e6  # k_n = E d / 2 = 2e4 N/m
TANGENTIAL_RATIO = 0.3
RESTITUTION = 0.5
FRICTION = 0.5
BED_FRICTION = 0.25
SLOPE_DEG = 20.0
GRAVITY = 9.81
DT = 3.0e-4
LAYERS = 20
LATTICE_FACTOR = 1.15
LATTICE_ORIGIN = (0.5, 0.6)
BED_Z = 0.05
JITTER = 0.003
SEED = 4711


def chute_scene(
    n_particles: int, seed: int = SEED, options: EngineOptions = EngineOptions(), slope_deg: float = SLOPE_DEG
) -> Simulation:
    """The benchmark chute with ``n_particles`` grains (a multiple of 20), tilted by ``slope_deg``."""
    if n_particles <= 0 or n_particles % LAYERS:
        raise InputError(f"--particles = {n_particles} must be a positive multiple of {LAYERS}")
    rng = np.random.default_rng(seed)
    columns = n_particles // LAYERS
    spacing = LATTICE_FACTOR * DIAMETER * (1.0 + POLYDISPERSITY)
    x = (np.arange(columns) + LATTICE_ORIGIN[0]) * spacing
    layer0 = math.ceil(BED_Z / spacing - LATTICE_ORIGIN[1])
    z = (np.arange(layer0, layer0 + LAYERS) + LATTICE_ORIGIN[1]) * spacing
    xx, zz = np.meshgrid(x, z)
    xz = np.column_stack((xx.ravel(), zz.ravel()))
    xz[:, 0] += rng.uniform(-JITTER, JITTER, n_particles)
    radii = 0.5 * DIAMETER * (1.0 + POLYDISPERSITY * (2.0 * rng.random(n_particles) - 1.0))
    law = ContactLaw.from_material(
        young_modulus=YOUNG,
        nominal_diameter=DIAMETER,
        restitution=RESTITUTION,
        tangential_ratio=TANGENTIAL_RATIO,
        friction=FRICTION,
        density=DENSITY,
    )
    slope = math.radians(slope_deg)
    return Simulation(
        positions=xz,
        radii=radii,
        law=law,
        walls=[Wall.plane(point=(0.0, BED_Z), normal=(0.0, 1.0), friction=BED_FRICTION, name="bed")],
        gravity=(GRAVITY * math.sin(slope), -GRAVITY * math.cos(slope)),
        dt=DT,
        periodic_x=(0.0, columns * spacing),
        options=options,
    )


def _machine() -> dict:
    """The threading layer in use and the machine (:func:`granjump.machine.machine_attrs`)."""
    layer = numba.threading_layer() if get_threads() > 1 else "none (serial kernel)"
    return {"threading_layer": layer, **machine_attrs()}


def bench(n_particles: int, steps: int, settle: int, skin: float, threads: int = 1) -> dict:
    """Settle, then time ``steps`` steps on ``threads`` threads; returns the figures as a dict."""
    set_threads(threads)
    options = EngineOptions(skin=skin)
    sim = chute_scene(n_particles, options=options)
    sim.run(settle)
    rebuilds0 = sim.rebuild_count
    start = time.perf_counter()
    sim.run(steps)
    seconds = time.perf_counter() - start
    contacts = sim.contacts()
    n_wall = int(np.count_nonzero(contacts.j < 0))
    return {
        "particle_steps_per_s": n_particles * steps / seconds,
        "n_particles": n_particles,
        "steps": steps,
        "seconds": seconds,
        "contacts_per_particle": len(contacts) / n_particles,
        "wall_contacts_per_particle": n_wall / n_particles,
        "rebuilds_per_step": (sim.rebuild_count - rebuilds0) / steps if steps else 0.0,
        "settle_steps": settle,
        "skin_over_d": skin,
        "options": options.as_dict(),
        "mean_vx": float(sim.velocities[:, 0].mean()),
        "threads": get_threads(),
        **_machine(),
    }


def scaling(n_particles: int, steps: int, settle: int, skin: float, rounds: int, largest: int) -> dict:
    """Settle on one thread, then the thread scaling (:func:`granjump.dem.scaling.measure_scaling`)."""
    counts = thread_counts(largest)
    set_threads(largest)  # (checks the largest count before the scene is built)
    set_threads(1)
    options = EngineOptions(skin=skin)
    sim = chute_scene(n_particles, options=options)
    sim.run(settle)
    result = measure_scaling(sim, steps, rounds, counts)
    set_threads(largest)
    return {**result, "settle_steps": settle, "skin_over_d": skin, "options": options.as_dict(), **_machine()}


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="granjump bench", description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=4000, help="grains, a multiple of 20 (default 4000)")
    parser.add_argument("--steps", type=int, default=5000, help="timed steps (default 5000)")
    parser.add_argument("--settle", type=int, default=2000, help="untimed steps first (default 2000)")
    parser.add_argument("--skin", type=float, default=EngineOptions().skin, help="Verlet skin / d; 0 bins every step")
    parser.add_argument(
        "--threads", type=int, help="engine threads (default 1; with --scaling the most, default NUMBA_NUM_THREADS)"
    )
    parser.add_argument("--scaling", action="store_true", help="the curve over 1, 2, 4, … threads, in rounds")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of --steps at each thread count (default 5)")
    args = parser.parse_args(argv)
    if args.steps < 1 or args.settle < 0:
        raise InputError(f"--steps = {args.steps} must be >= 1 and --settle = {args.settle} >= 0")
    if args.scaling:
        largest = max_threads() if args.threads is None else args.threads
        result = scaling(args.particles, args.steps, args.settle, args.skin, args.rounds, largest)
        print(scaling_table(result))
    else:
        result = bench(args.particles, args.steps, args.settle, args.skin, 1 if args.threads is None else args.threads)
    print(json.dumps(result))
    return 0
