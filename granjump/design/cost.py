"""Per-run requests for a scheduler: memory, runtime and priority from the scene's cost model.

The scene (``granjump.chute.estimate_cost``) knows how many grains and steps a run takes; this
module turns that into Snakemake ``resources`` (``mem_mb``, ``runtime`` in minutes) with the
throughput and margins of the configuration's ``resources`` section, and into priorities
that start the longest runs first.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

_SECONDS_PER_MINUTE = 60


def estimate_run_cost(run: Mapping[str, Any], scene: Mapping[str, Any]) -> dict[str, float]:
    """The scene's estimate for one run: ``n_particles``, ``steps``, ``particle_steps``."""
    from granjump.chute import estimate_cost

    params = {key: run[key] for key in ("zeta_deg", "H_m", "d_m", "mu", "e", "seed")}
    return dict(estimate_cost(params, dict(scene)))


def job_resources(cost: Mapping[str, float], settings: Mapping[str, float]) -> dict[str, int]:
    """``mem_mb`` and ``runtime`` (minutes) for a run of the given cost.

    runtime = max(floor, safety × particle_steps / throughput), memory = base + per-grain × grains.
    """
    seconds = cost["particle_steps"] / settings["particle_steps_per_s"]
    minutes = max(settings["runtime_min_minutes"], settings["runtime_safety_factor"] * seconds / _SECONDS_PER_MINUTE)
    mem_mb = settings["mem_mb_base"] + settings["mem_mb_per_particle"] * cost["n_particles"]
    return {"mem_mb": math.ceil(mem_mb), "runtime": math.ceil(minutes)}


def priorities(costs: Mapping[str, Mapping[str, float]]) -> dict[str, int]:
    """A priority per run id: its rank by cost, so the most expensive run has the highest priority."""
    order = sorted(costs, key=lambda run_id: (costs[run_id]["particle_steps"], run_id))
    return {run_id: rank for rank, run_id in enumerate(order)}
