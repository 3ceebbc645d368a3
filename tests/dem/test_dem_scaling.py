"""``granjump bench --scaling``: the rounds, the reference loops, and a scene the thread counts leave bit for bit."""

import json

import numpy as np
import pytest

from granjump.dem import bench, get_threads, max_threads, scaling, set_threads
from granjump.dem.reference_loops import _contact_block, bandwidth_loop, compute_loop
from granjump.dem.scaling import measure_scaling, thread_counts
from granjump.errors import InputError


@pytest.fixture
def small_references(monkeypatch):
    monkeypatch.setattr(scaling, "BANDWIDTH_LENGTH", 1 << 12)
    monkeypatch.setattr(scaling, "REFERENCE_SECONDS", 1e-3)


def test_thread_counts_double_up_to_the_largest():
    assert thread_counts(1) == [1]
    assert thread_counts(2) == [1, 2]
    assert thread_counts(6) == [1, 2, 4, 6]
    assert thread_counts(8) == [1, 2, 4, 8]


def test_compute_loop_gives_every_thread_the_same_work():
    rng = np.random.default_rng(3)
    block = rng.uniform(0.02, 0.03, (2, 64))
    contacts = np.zeros((3, 3, 64))
    contacts[:, :2] = block
    sums = compute_loop(contacts, 5)
    alone = _contact_block(block[0].copy(), block[1].copy(), np.zeros(64), 5)
    assert np.all(sums == alone) and np.isfinite(alone) and alone != 0.0
    assert np.all(contacts[:, 2] == contacts[0, 2]) and np.any(contacts[0, 2] != 0.0)  # F_t carried


def test_bandwidth_loop_is_a_triad():
    b = np.arange(12.0).reshape(2, 6)
    c = np.full((2, 6), 2.0)
    a = np.zeros((2, 6))
    bandwidth_loop(a, b, c, 2)
    assert np.array_equal(a, b + 3.0)


def test_scaling_rounds_leave_the_scene_as_a_serial_run(small_references):
    counts = [1, 2] if max_threads() >= 2 else [1]
    before = get_threads()
    sim = bench.chute_scene(400)
    sim.run(100)
    result = measure_scaling(sim, 30, 2, counts)
    assert get_threads() == before
    rows = result["scaling"]
    assert [row["threads"] for row in rows] == counts
    assert rows[0]["engine_speedup"] == 1.0 and rows[0]["compute_speedup_median"] == 1.0
    for row in rows:
        for key, value in row.items():
            assert np.isfinite(value) and value > 0.0, key
    serial = bench.chute_scene(400)
    set_threads(1)
    serial.run(100 + len(counts) + 2 * len(counts) * 30)  # settle, one warm step per count, the rounds
    set_threads(before)
    assert np.array_equal(sim.positions, serial.positions)
    assert np.array_equal(sim.velocities, serial.velocities)


def test_bench_scaling_prints_the_table_then_json(small_references, capsys):
    largest = min(2, max_threads())
    args = ["--particles", "200", "--steps", "10", "--settle", "10", "--scaling", "--rounds", "1"]
    assert bench.main([*args, "--threads", str(largest)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("N = 200, 1 rounds of 10 steps")
    result = json.loads(lines[-1])
    assert [row["threads"] for row in result["scaling"]] == thread_counts(largest)
    assert result["host_cpu_count"] >= 1 and result["host_cpu"] and result["settle_steps"] == 10


def test_scaling_rejects_bad_rounds_and_thread_counts(small_references):
    sim = bench.chute_scene(200)
    with pytest.raises(InputError, match="--rounds = 0"):
        measure_scaling(sim, 10, 0, [1])
    with pytest.raises(InputError, match="must start at 1"):
        measure_scaling(sim, 10, 1, [1, max_threads() + 1])
    with pytest.raises(InputError, match="threads = "):
        bench.main(["--particles", "200", "--scaling", "--threads", str(max_threads() + 1)])
