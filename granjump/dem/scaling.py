"""The engine's thread scaling beside the machine's own, measured in alternating rounds.

A shared or virtual machine drifts by tens of per cent from one minute to the next, so one
timing per thread count says little. Each round times, for every thread count T in turn, a
block of engine steps on one scene (the result does not depend on T) and two reference loops
with the same work per thread (:mod:`granjump.dem.reference_loops`):

- ``compute``: the contact law on a few thousand synthetic contacts per thread, held in the
  core's cache: what T threads give to arithmetic alone;
- ``bandwidth``: a triad over three arrays of 32 MB per thread (1.5 GB at 16 threads), well
  past a core's cache: what T threads give to a loop that streams memory, as the kick-drift
  and the rebuild's copies do.

Speed-ups are the best time at one thread over the best at T (best against best: the
rounds the machine was quiet), beside the median of the rounds' own ratios. A reference's
speed-up is T times its work in the time one thread takes for its share, so a machine whose
cores are its own gives T to the compute loop.
"""

from __future__ import annotations

import time

import numpy as np

from granjump.dem.reference_loops import bandwidth_loop, compute_loop, synthetic_contacts
from granjump.dem.threads import get_threads, max_threads, set_threads
from granjump.errors import InputError

#: synthetic contacts per thread in the compute loop (three float64 arrays: in a core's cache)
COMPUTE_CONTACTS = 4096
#: float64 per array per thread in the bandwidth loop (three arrays of 32 MB: well past a core's cache)
BANDWIDTH_LENGTH = 1 << 22
#: what each reference loop's block of work lasts on one thread (s), set once by calibration
REFERENCE_SECONDS = 0.15


def thread_counts(largest: int) -> list[int]:
    """1, 2, 4, … below ``largest``, then ``largest`` itself."""
    counts = [1]
    while counts[-1] * 2 < largest:
        counts.append(counts[-1] * 2)
    if largest > 1:
        counts.append(largest)
    return counts


class _References:
    """The two reference loops' data for up to ``n_threads`` threads, and each loop's repeats."""

    def __init__(self, n_threads: int, seed: int = 1):
        self.contacts = synthetic_contacts(n_threads, COMPUTE_CONTACTS, seed)
        self.a = np.zeros((n_threads, BANDWIDTH_LENGTH))
        self.b = np.ones((n_threads, BANDWIDTH_LENGTH))
        self.c = np.ones((n_threads, BANDWIDTH_LENGTH))
        set_threads(1)
        self.compute_repeats = self._calibrate(lambda r: compute_loop(self.contacts[:1], r))
        self.bandwidth_repeats = self._calibrate(lambda r: bandwidth_loop(self.a[:1], self.b[:1], self.c[:1], r))

    @staticmethod
    def _calibrate(job) -> int:
        job(1)  # compiled
        start = time.perf_counter()
        job(1)
        once = max(time.perf_counter() - start, 1e-6)
        return max(1, round(REFERENCE_SECONDS / once))

    def compute(self, n_threads: int) -> float:
        self.contacts[:n_threads, 2] = 0.0
        start = time.perf_counter()
        compute_loop(self.contacts[:n_threads], self.compute_repeats)
        return time.perf_counter() - start

    def bandwidth(self, n_threads: int) -> float:
        start = time.perf_counter()
        bandwidth_loop(self.a[:n_threads], self.b[:n_threads], self.c[:n_threads], self.bandwidth_repeats)
        return time.perf_counter() - start


def measure_scaling(sim, steps: int, rounds: int, counts: list[int]) -> dict:
    """Alternating rounds on ``sim`` (already settled): per thread count, the engine's best rate and
    its speed-ups beside the reference loops' (see the module). Leaves the thread count as it was."""
    if rounds < 1 or steps < 1:
        raise InputError(f"--rounds = {rounds} and --steps = {steps} must both be >= 1")
    if not counts or counts[0] != 1 or max(counts) > max_threads():
        raise InputError(f"thread counts {counts} must start at 1 and stay within [1, {max_threads()}]")
    before = get_threads()
    n_particles = sim.positions.shape[0]
    references = _References(max(counts))
    times = {kind: {t: [] for t in counts} for kind in ("engine", "compute", "bandwidth")}
    for t in counts:  # each kernel compiled and warm at every count before the first round
        set_threads(t)
        sim.run(1)
    for _ in range(rounds):
        for t in counts:
            set_threads(t)
            start = time.perf_counter()
            sim.run(steps)
            times["engine"][t].append(time.perf_counter() - start)
            times["compute"][t].append(references.compute(t) / t)  # per thread's share of the work
            times["bandwidth"][t].append(references.bandwidth(t) / t)
    set_threads(before)
    rows = []
    for t in counts:
        row = {"threads": t, "engine_particle_steps_per_s": n_particles * steps / min(times["engine"][t])}
        for kind in ("engine", "compute", "bandwidth"):
            one = np.array(times[kind][1])
            here = np.array(times[kind][t])
            row[f"{kind}_speedup"] = float(one.min() / here.min())
            row[f"{kind}_speedup_median"] = float(np.median(one / here))
        rows.append(row)
    return {"n_particles": n_particles, "steps_per_round": steps, "rounds": rounds, "scaling": rows}


def scaling_table(result: dict) -> str:
    """The scaling as a text table (speed-ups best against best, the rounds' median in brackets)."""
    lines = [
        f"N = {result['n_particles']}, {result['rounds']} rounds of {result['steps_per_round']} steps;"
        " speed-up over one thread, best against best (median of the rounds)",
        f"{'threads':>7}  {'engine (particle-steps/s)':>25}  {'engine':>13}  {'compute':>13}  {'bandwidth':>13}",
    ]
    for row in result["scaling"]:
        cells = [
            f"{row[f'{kind}_speedup']:5.2f} ({row[f'{kind}_speedup_median']:4.2f})"
            for kind in ("engine", "compute", "bandwidth")
        ]
        lines.append(f"{row['threads']:>7}  {row['engine_particle_steps_per_s']:>25.3g}  " + "  ".join(cells))
    return "\n".join(lines)
