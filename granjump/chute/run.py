"""One standing-jump run: the scene built on the engine, stepped period by period.

A control period is ``control_period_steps`` = 150 engine steps in one Numba call, or, while
measuring, in calls of ``field_sample_steps`` = 50 with the fields sampled after each; the
gate moves to its planned opening at constant speed over the period (``gate_motion``), by
at most 0.1 of its step length but when it opens. :meth:`JumpRun.period`
is a short sequence of named steps: step the engine (:meth:`~JumpRun._step`), observe the
fluxes, hold-up and toe (:meth:`~JumpRun._observe`), let the phase machine and the
controller decide (:meth:`~JumpRun._control`), recycle and create grains
(:meth:`~JumpRun._refill`), record the period (:meth:`~JumpRun._record`) and judge a
measuring phase that has just ended (a rejected one is logged, and the next attempt samples
its fields and snapshots afresh). :class:`JumpRun` holds the whole state; :func:`simulate`
drives it to an outcome, writes a checkpoint every ``checkpoint_every_s`` of wall time, and
writes sim.nc (its attributes: :mod:`granjump.chute.attributes`), the particle frames
(:mod:`granjump.chute.frames`, taken at field samples) streamed into it as they are taken.
"""

from __future__ import annotations

import logging
import math
import time as wallclock
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from granjump import steady
from granjump.chute.attributes import input_attributes, outcome_attributes
from granjump.chute.checkpoint import checkpoint_path, fingerprint, load_checkpoint, save_checkpoint
from granjump.chute.energy import EnergyBudget, kinetic_energies, potential_energies
from granjump.chute.engine import contact_law, engine_options, run_walls, time_step
from granjump.chute.frames import (
    FrameWriter,
    frame_due,
    frame_packing,
    kept_frame_count,
    kept_frames_path,
    sample_interval,
)
from granjump.chute.gate import GateController, GateState, displaced_per_length
from granjump.chute.geometry import BED_WALL, GATE_WALL, SceneGeometry, scene_geometry
from granjump.chute.phases import (
    MEASURE,
    MEASURED,
    OPEN,
    PHASE_NAMES,
    Observation,
    PhaseMachine,
    PhaseState,
    final_status,
    settle_missed,
    steady_criteria,
    supercritical,
    toe_average_periods,
)
from granjump.chute.progress import Progress
from granjump.chute.recycling import (
    Refill,
    grain_radii,
    holdup_mass,
    incline_prefill,
    net_crossing_mass,
    plan_refill,
    slot_lattice,
    store_lattice,
)
from granjump.chute.sampling import TimeSeries, snapshot_due
from granjump.chute.settings import RunParameters, SceneSettings
from granjump.chute.toe import ToeReading, ToeTracker
from granjump.chute.writer import SimWriter
from granjump.dem import Simulation, Wall
from granjump.errors import SimulationError
from granjump.fields import BlockAccumulator, FieldAccumulator, FieldGrid, highest_grain_top
from granjump.provenance import atomic_output

LOG = logging.getLogger("granjump.chute")

#: Version of the checkpoint's layout; a checkpoint of another version is not resumed.
CHECKPOINT_VERSION = 10


#: The time series that :mod:`granjump.steady` judges, by its names there.
WINDOW_SERIES = {
    "time": "time",
    "inflow": "inflow_raw",
    "outflow": "outflow_raw",
    "holdup": "holdup_mass",
    "toe": "toe_position",
    "incoming_depth": "incoming_depth",
}


@dataclass(frozen=True)
class Stepped:
    """What the engine's steps of one period report: the largest overlap over them, the 99th
    percentile at the period's end (each over the smaller radius of the pair, over the grain's
    for a wall contact), the contacts then and how many of them overlap more than
    ``overlap_count_fraction`` (0.3).

    Overlaps of these soft grains are a recorded diagnostic, not a stop: a grain hitting the
    gate head-on at v = 6 m/s overlaps it by v sqrt(m / k_n) / r = 0.61 of its radius at
    E = 1e6 Pa, whatever its restitution, the physics of grains this soft (the paper's YADE
    runs went on through them), not a numerical failure."""

    overlap_max: float
    overlap_p99: float
    n_contacts: int
    n_above: int


@dataclass(frozen=True)
class Grains:
    """The grains at the period's end, by id: positions (m), velocities (m/s), masses (kg),
    radii (m), and each one's kinetic and potential energy (J)."""

    positions: np.ndarray
    velocities: np.ndarray
    masses: np.ndarray
    radii: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray


@dataclass(frozen=True)
class Flows:
    """One period's measured flows: raw discharges (kg/s), hold-up (kg) and the toe's reading."""

    inflow_raw: float
    outflow_raw: float
    holdup: float
    toe: ToeReading
    froude: float  # of the incoming flow, NaN without a toe


class JumpRun:
    """The whole state of one run; :meth:`period` advances it by one control period."""

    def __init__(self, params: RunParameters, settings: SceneSettings):
        self.params, self.settings = params, settings
        self.geometry: SceneGeometry = scene_geometry(params, settings)
        self.law = contact_law(params, settings)
        self.dt = time_step(self.law, settings)
        self.period_s = settings.control_period_steps * self.dt
        self.options = engine_options(settings)
        self.gravity = (
            settings.gravity_m_s2 * math.sin(params.zeta_rad),
            -settings.gravity_m_s2 * math.cos(params.zeta_rad),
        )
        self.grain_mass = float(self.law.mass(0.5 * params.d_m))
        self.criteria = steady_criteria(settings)
        self.toe_average_periods = toe_average_periods(settings, self.period_s)
        self.slots = slot_lattice(self.geometry)
        self.store_slots = store_lattice(self.geometry)
        g = self.geometry
        cell = settings.surface_cell_over_d * params.d_m
        self.surface_edges = np.arange(0.0, g.x_gate + 0.5 * cell, cell)
        self.surface_x = 0.5 * (self.surface_edges[1:] + self.surface_edges[:-1])
        # The run's evolving state (all of it checkpointed):
        self.rng = np.random.default_rng(params.seed)
        self.sim: Simulation | None = None
        self.gate = GateController(settings, g.H, params.d_m, g.incline_length, self.period_s, self.grain_mass)
        self.phases = PhaseMachine(settings, g.incline_length, self.gate.flux_floor, self.period_s, params.d_m)
        self.toe = ToeTracker(self.surface_x, g.x_gate, params.d_m, settings)
        self.series = TimeSeries()
        self.x_before = np.zeros(0)
        self.fields: FieldAccumulator | None = None
        self.blocks: BlockAccumulator | None = None
        self.snapshots: list[np.ndarray] = []
        self.snapshot_times: list[float] = []
        self.measure_samples = 0
        self.planned_samples = 0
        self.energy = EnergyBudget()
        self.contact_steps = 0.0
        self.engine_wall_s = 0.0  # wall time inside the engine's steps (a cost, not physics)
        self.x_energy_ref = g.x_gate + g.tail_length  # potential energy counted from the bed's end
        self.frames: FrameWriter | None = None  # set by simulate() to stream particle frames
        self.frame_interval = sample_interval(settings, settings.field_sample_steps * self.dt)

    # --- construction of the engine ---------------------------------------------------------

    def _walls(self) -> list[Wall]:
        return run_walls(self.geometry.walls(self.gate.state.opening), self.params, self.settings)

    def _first_grains(self) -> None:
        """Create the first grains, in the reservoir and against the gate, and the engine around them."""
        refill = plan_refill(
            np.zeros((0, 2)), self.geometry, self.settings, self.slots, self.store_slots, self.rng, create=True
        )
        deposit = incline_prefill(self.geometry, self.settings)
        positions = np.vstack([refill.new_positions, deposit])
        radii = np.concatenate(
            [refill.new_radii, grain_radii(deposit.shape[0], self.geometry, self.settings, self.rng)]
        )
        self.sim = Simulation(
            positions=positions,
            radii=radii,
            law=self.law,
            walls=self._walls(),
            gravity=self.gravity,
            dt=self.dt,
            options=self.options,
        )
        self.x_before = self.sim.positions[:, 0]
        self.energy.insert(self._potential(self.sim.positions, self.sim.masses))

    def _potential(self, positions: np.ndarray, masses: np.ndarray) -> np.ndarray:
        return potential_energies(positions, masses, self.gravity, self.x_energy_ref)

    # --- one control period -------------------------------------------------------------------

    def chunks(self, measuring: bool) -> list[int]:
        """Steps of each engine call in one period: one call, or one per field sample while measuring."""
        s = self.settings
        if measuring:
            return [s.field_sample_steps] * (s.control_period_steps // s.field_sample_steps)
        return [s.control_period_steps]

    def period(self) -> None:
        """Advance one control period and record it; a blow-up finishes the run with its outcome."""
        if self.sim is None:
            self._first_grains()
        stepped = self._step(measuring=self.phases.phase == MEASURE)
        if stepped is None:
            return
        grains = self._grains()
        if self._diverged(grains):
            return
        flows = self._observe(grains)
        obs = Observation(
            time=self.sim.time,
            inflow=self.gate.state.inflow,
            holdup=flows.holdup,
            toe_position=flows.toe.position,
            incoming_depth=flows.toe.incoming_depth,
        )
        phase_before = self._control(obs, flows)
        refill = self._refill(grains)
        self._record(phase_before, stepped, grains, flows, refill)
        if self.phases.state.status == MEASURED:
            self._judge_measurement(obs)

    def _step(self, measuring: bool) -> Stepped | None:
        """Move the gate to its planned opening and run the period's engine steps, sampling the
        fields while measuring. None when the engine stopped (the run is then finished)."""
        sim, gate = self.sim, self.gate.state
        overlap_max = 0.0
        if self.settings.gate_motion == "velocity":  # from where it stands to the planned opening
            speed = (gate.target - gate.opening) / self.period_s
            sim.set_wall(GATE_WALL, point=(self.geometry.x_gate, gate.opening), velocity=(0.0, speed))
        else:
            sim.set_wall(GATE_WALL, point=(self.geometry.x_gate, gate.target), velocity=(0.0, 0.0))
        contacts = None
        try:
            for steps in self.chunks(measuring):
                started = wallclock.perf_counter()
                sim.run(steps)
                self.engine_wall_s += wallclock.perf_counter() - started
                overlap_max = max(overlap_max, sim.largest_overlap)
                if measuring:
                    contacts = sim.contacts()
                    self._sample_fields(contacts)
        except SimulationError as err:
            self.phases.finish("blow_up", f"the engine stopped at t = {sim.time:.3f} s: {err}")
            return None
        # the period's end, as the contacts below
        _, overlap_p99, n_above = sim.overlap_stats(above=self.settings.overlap_count_fraction)
        n_contacts = len(contacts) if contacts is not None else sim.contact_count()
        gate.opening = float(sim.walls[GATE_WALL].point[1])  # the planned opening, to rounding
        self.contact_steps += n_contacts * self.settings.control_period_steps
        return Stepped(overlap_max, overlap_p99, n_contacts, n_above)

    def _grains(self) -> Grains:
        """The grains at the period's end, with their energies."""
        sim = self.sim
        positions, velocities, masses, radii = sim.positions, sim.velocities, sim.masses, sim.radii
        kinetic = kinetic_energies(velocities, sim.spins, masses, radii)
        return Grains(positions, velocities, masses, radii, kinetic, self._potential(positions, masses))

    def _diverged(self, grains: Grains) -> bool:
        """The energy test (:mod:`granjump.chute.energy`): a run whose grains hold more energy
        than the scene put in has diverged; it finishes as ``blow_up``."""
        mechanical = float(np.sum(grains.kinetic) + np.sum(grains.potential))
        excess = self.energy.excess(mechanical)
        if not excess > self.settings.energy_tolerance:
            return False
        self.phases.finish(
            "blow_up",
            f"energy grew without a source at t = {self.sim.time:.3f} s: the grains' kinetic plus potential "
            f"energy {mechanical:.4g} J exceeds the {self.energy.supplied:.4g} J the scene has put in by "
            f"{excess:.1%} (energy_tolerance {self.settings.energy_tolerance:g}): a numerical divergence",
        )
        return True

    def _observe(self, grains: Grains) -> Flows:
        """The period's discharges through the exit and under the gate (folded into the
        controller's filters), the hold-up, and the toe read from the free surface."""
        g, positions, masses = self.geometry, grains.positions, grains.masses
        x_after = positions[:, 0]
        inflow_raw = net_crossing_mass(self.x_before, x_after, masses, 0.0) / self.period_s
        outflow_raw = net_crossing_mass(self.x_before, x_after, masses, g.x_gate) / self.period_s
        self.gate.filter_fluxes(inflow_raw, outflow_raw)
        holdup = holdup_mass(positions, masses, g.x_gate)
        reading = self.toe.update(highest_grain_top(positions, grains.radii, self.surface_edges))
        start = self.settings.incoming_start_over_d * self.params.d_m
        froude = steady.incoming_froude_of_grains(
            x_after,
            grains.velocities[:, 0],
            masses,
            start,
            reading.position - start,
            reading.incoming_depth,
            -self.gravity[1],
        )
        return Flows(inflow_raw, outflow_raw, holdup, reading, froude)

    def _control(self, obs: Observation, flows: Flows) -> int:
        """The phase machine's step and the gate's: open it, hold it while the opening's transient
        lasts (the open phase), or servo it (trimming the set-point while settling); a measuring
        phase that starts here starts its sampling. Returns the phase the period ran in."""
        phase_before = self.phases.phase
        opened = self.phases.advance(obs, self._window_is_steady)
        if opened:
            self.gate.open(obs.holdup)
        elif self.gate.state.is_open and self.phases.phase != OPEN:  # the open phase holds the gate
            if self.phases.trimming:
                reading = flows.toe
                per_length = displaced_per_length(
                    obs.holdup, reading.surface_area, reading.gate_depth, reading.incoming_depth
                )
                may_add = supercritical(self._recent_froude(flows.froude), self.settings)
                self.gate.trim_setpoint(obs.toe_position, obs.holdup, per_length, may_add)
            self.gate.update(obs.holdup)
        if self.phases.phase == MEASURE and phase_before != MEASURE:
            self._start_measuring()
        return phase_before

    def _refill(self, grains: Grains) -> Refill:
        """Recycle the grains past the line, move grains between store and reservoir, create new
        ones while the phase allows, and count the energies they take and bring; the crossings
        of the next period are counted from here."""
        sim = self.sim
        refill = plan_refill(
            grains.positions, self.geometry, self.settings, self.slots, self.store_slots, self.rng, self.phases.creating
        )
        if refill.moved_ids.size:
            moved = refill.moved_ids
            self.energy.remove(grains.kinetic[moved] + grains.potential[moved])
            self.energy.insert(self._potential(refill.moved_positions, grains.masses[moved]))
            sim.teleport(moved, refill.moved_positions)
        if refill.new_radii.size:
            sim.add_particles(refill.new_positions, refill.new_radii)
            self.energy.insert(self._potential(refill.new_positions, self.law.mass(refill.new_radii)))
        self.x_before = sim.positions[:, 0]
        return refill

    def _record(self, phase_before: int, stepped: Stepped, grains: Grains, flows: Flows, refill: Refill) -> None:
        """Append the period to the time series."""
        sim, g, gate, st = self.sim, self.geometry, self.gate.state, self.phases.state
        self.series.append(
            time=sim.time,
            phase=phase_before,
            measure_attempt=st.measure_attempts if phase_before == MEASURE else 0,
            gate_opening=gate.opening,
            inflow=gate.inflow,
            inflow_raw=flows.inflow_raw,
            outflow=gate.outflow,
            outflow_raw=flows.outflow_raw,
            holdup_mass=flows.holdup,
            holdup_setpoint=gate.setpoint if gate.is_open else math.nan,
            toe_position=flows.toe.position,
            incoming_depth=flows.toe.incoming_depth,
            incoming_froude=flows.froude,
            kinetic_energy=float(np.sum(grains.kinetic)),
            potential_energy=float(np.sum(grains.potential)),
            energy_supplied=self.energy.supplied,
            overlap_max=stepped.overlap_max,
            overlap_p99=stepped.overlap_p99,
            n_contacts=stepped.n_contacts,
            n_contacts_above_overlap=stepped.n_above,
            n_particles=sim.n_particles,
            n_recycled=refill.recycled,
            n_from_store=refill.from_store,
            n_created=refill.new_radii.size,
            recycle_waiting=refill.waiting,
            reservoir_grains=int(np.count_nonzero((self.x_before >= -g.reservoir_width) & (self.x_before < 0.0))),
            store_grains=int(np.count_nonzero(self.x_before < -g.reservoir_width)),
        )

    # --- measuring -----------------------------------------------------------------------------

    def _start_measuring(self) -> None:
        """Begin a measuring attempt: fields, snapshots and sample counts start afresh."""
        self.fields = FieldAccumulator(self._field_grid(), bed_wall=BED_WALL)
        self.blocks = BlockAccumulator(self._block_grid(), self.settings.field_blocks)
        self.snapshots, self.snapshot_times, self.measure_samples = [], [], 0
        self.planned_samples = self.phases.measure_periods() * len(self.chunks(measuring=True))

    def _field_grid(self) -> FieldGrid:
        """The (x, z) grid of the fields: the incline, up to the gate's top edge."""
        g, s, d = self.geometry, self.settings, self.params.d_m
        return FieldGrid.uniform(0.0, g.x_gate, s.field_dx_over_d * d, g.gate_height, s.field_dz_over_d * d)

    def _block_grid(self) -> FieldGrid:
        """The time blocks' grid: cells about a grain, up to block_height_over_H · H (within the gate)."""
        g, s, d = self.geometry, self.settings, self.params.d_m
        top = min(g.gate_height, s.block_height_over_H * self.params.H_m)
        return FieldGrid.uniform(0.0, g.x_gate, s.block_dx_over_d * d, top, s.block_dz_over_d * d)

    def _sample_fields(self, contacts) -> None:
        sim = self.sim
        positions, velocities, radii, masses = sim.positions, sim.velocities, sim.radii, sim.masses
        n_blocks = self.blocks.n_blocks
        block = min(n_blocks - 1, self.measure_samples * n_blocks // max(self.planned_samples, 1))
        self.blocks.add_sample(positions, velocities, radii, masses, block)
        self.fields.add_sample(
            positions,
            velocities,
            radii,
            masses,
            contacts.i,
            contacts.wall,
            contacts.normal,
            contacts.normal_force,
            contacts.tangential_force,
            contacts.branch,
        )
        self.measure_samples += 1
        if snapshot_due(self.measure_samples, self.planned_samples, self.settings.surface_snapshots):
            self.snapshots.append(highest_grain_top(positions, radii, self.surface_edges))
            self.snapshot_times.append(sim.time)
        s = self.settings
        if self.frames is not None and frame_due(
            self.measure_samples, self.planned_samples, s.frame_count, self.frame_interval
        ):  # the gate where the engine has it now (it moves during the period)
            attempt, gate = self.phases.state.measure_attempts, float(sim.walls[GATE_WALL].point[1])
            self.frames.append(sim.time, attempt, positions, velocities, sim.spins, gate)

    def _window(self, t0: float, attempt: int | None = None) -> dict[str, np.ndarray]:
        """The periods after ``t0`` (or, given ``attempt``, those of that measuring attempt)."""
        keep = self.series.array("time") > t0 if attempt is None else self.series.array("measure_attempt") == attempt
        return {name: self.series.array(column)[keep] for name, column in WINDOW_SERIES.items()}

    def _figures(self, window: dict[str, np.ndarray]) -> dict[str, float]:
        return steady.window_figures(*(window[name] for name in steady.WINDOW_ARRAYS), self.toe_average_periods)

    def _recent_froude(self, now: float) -> float:
        """The incoming flow's Froude number over this period (``now``) and the previous ones of
        ``toe_travel_average_s`` (NaN where never measured)."""
        column = self.series.columns["incoming_froude"]
        recent = np.append(column[max(0, len(column) - self.toe_average_periods + 1) :], now)
        return float(np.nanmean(recent)) if np.isfinite(recent).any() else math.nan

    def _window_froude(self, window: dict[str, np.ndarray]) -> float:
        froude = self.series.array("incoming_froude")[-window["time"].size :]
        return float(np.nanmean(froude)) if np.isfinite(froude).any() else math.nan

    def _window_is_steady(self, t0: float) -> bool:
        """Whether the settle window since ``t0`` meets the steady criteria and is ready for a
        measurement to meet them too (:func:`~granjump.chute.phases.settle_missed`)."""
        window = self._window(t0)
        froude = self._window_froude(window)
        criteria = self.criteria
        if not supercritical(froude, self.settings):  # no jump to hold still: the measurement judges
            criteria = replace(criteria, toe_travel_depths=math.inf)
        if not steady.window_is_steady(window, self.toe_average_periods, criteria):
            return False
        figures = self._figures(window)
        return not settle_missed(figures, self.gate.state.setpoint, self.gate.x_target, self.settings, froude)

    # --- the outcome ---------------------------------------------------------------------------

    def _judge_measurement(self, obs: Observation) -> None:
        """Judge the measuring attempt that ended this period; the phase machine ends the run
        with the verdict or, rejecting it, goes back to settling (logged)."""
        s, g = self.settings, self.geometry
        figures, nonuniformity, _ = self._measurement()
        status, reason = final_status(
            figures, nonuniformity, self.params.d_m, g.incline_length, s, figures["incoming_froude"]
        )
        missed = bool(steady.missed_criteria(figures, self.criteria, nonuniformity))
        if self.phases.judge_measurement(status, reason, missed, obs):
            LOG.warning(
                "t = %.2f s: %s; settling again (%.2f s of max_time_s = %g s left)",
                obs.time,
                self.phases.state.last_rejection,
                s.max_time_s - obs.time,
                s.max_time_s,
            )

    def _measurement(self) -> tuple[dict[str, float], float, dict]:
        """(steady figures, flux non-uniformity, mean fields) over the last measuring attempt."""
        s, g, d = self.settings, self.geometry, self.params.d_m
        st = self.phases.state
        if st.measure_attempts:
            window = self._window(-math.inf, st.measure_attempts)
        else:  # judged over the last settle window, or the whole run if none was defined
            span = self.phases.settle_window() if math.isfinite(st.flow_through_time) else math.inf
            window = self._window(self.sim.time - span)
        figures = self._figures(window)
        if self.fields is None:
            self.fields = FieldAccumulator(self._field_grid(), bed_wall=BED_WALL)
        mean = self.fields.mean()
        grid = self.fields.grid
        nonuniformity = steady.flux_nonuniformity(
            grid.x,
            mean["mass_flux_x"],
            s.uniformity_exit_margin_over_d * d,
            g.x_gate - s.uniformity_gate_margin_over_d * d,
        )
        figures["incoming_froude"] = steady.incoming_froude(
            grid.x,
            mean["mass_flux_x"],
            mean["mass_density"],
            grid.dz,
            s.incoming_start_over_d * d,
            figures["toe_mean_m"] - s.incoming_start_over_d * d,
            figures["incoming_depth_m"],
            -self.gravity[1],
        )
        return figures, nonuniformity, mean

    def outcome(self) -> tuple[str, str, dict[str, float], float, dict]:
        """(status, reason, steady figures, flux non-uniformity, mean fields) of a finished run,
        the figures and fields those of its last measuring attempt."""
        figures, nonuniformity, mean = self._measurement()
        return self.phases.state.status, self.phases.state.reason, figures, nonuniformity, mean

    # --- checkpoints ----------------------------------------------------------------------------

    def state(self) -> dict:
        """Everything needed to resume bit-identically."""
        return {
            "sim": None if self.sim is None else self.sim.get_state(),
            "rng": self.rng.bit_generator.state,
            "gate": asdict(self.gate.state),
            "phases": asdict(self.phases.state),
            "toe_filtered": self.toe.filtered,
            "series": self.series.columns,
            "x_before": self.x_before,
            "fields": None if self.fields is None else self.fields.get_state(),
            "blocks": None if self.blocks is None else self.blocks.get_state(),
            "snapshots": self.snapshots,
            "snapshot_times": self.snapshot_times,
            "measure_samples": self.measure_samples,
            "planned_samples": self.planned_samples,
            "energy": asdict(self.energy),
            "contact_steps": self.contact_steps,
            "engine_wall_s": self.engine_wall_s,
        }

    def restore(self, state: dict) -> None:
        """Take up a state written by :meth:`state`."""
        self.gate.state = GateState(**state["gate"])
        if state["sim"] is not None:
            self.sim = Simulation.from_state(
                state["sim"], law=self.law, walls=self._walls(), gravity=self.gravity, dt=self.dt, options=self.options
            )
        self.rng.bit_generator.state = state["rng"]
        self.phases.state = PhaseState(**state["phases"])
        self.toe.filtered = None if state["toe_filtered"] is None else np.array(state["toe_filtered"])
        self.series = TimeSeries({k: list(v) for k, v in state["series"].items()})
        self.x_before = np.array(state["x_before"])
        self.fields = None if state["fields"] is None else FieldAccumulator.from_state(state["fields"])
        self.blocks = None if state["blocks"] is None else BlockAccumulator.from_state(state["blocks"])
        self.snapshots = [np.array(a) for a in state["snapshots"]]
        self.snapshot_times = list(state["snapshot_times"])
        self.measure_samples, self.planned_samples = state["measure_samples"], state["planned_samples"]
        self.energy = EnergyBudget(**state["energy"])
        self.contact_steps, self.engine_wall_s = state["contact_steps"], state["engine_wall_s"]


# --- the whole run, from empty (or a checkpoint) to sim.nc ----------------------------------------


def _final_arrays(run: JumpRun) -> tuple[dict, dict]:
    sim = run.sim
    positions, velocities = sim.positions, sim.velocities
    particles = {
        "particle_x": positions[:, 0],
        "particle_z": positions[:, 1],
        "particle_vx": velocities[:, 0],
        "particle_vz": velocities[:, 1],
        "particle_spin": sim.spins,
        "particle_radius": sim.radii,
    }
    surface = {
        "x_surface": run.surface_x,
        "snapshot_time": np.asarray(run.snapshot_times, dtype=float),
        "free_surface": (np.vstack(run.snapshots) if run.snapshots else np.zeros((0, run.surface_x.size))),
    }
    return particles, surface


def _frame_packing(run: JumpRun) -> dict:
    """The frames' packing for this run's scene (the gate at its highest)."""
    p, s = run.params, run.settings
    walls = run.geometry.walls(s.gate_max_over_H * p.H_m)
    min_radius = 0.5 * p.d_m * (1.0 - s.polydispersity)
    return frame_packing(
        [w.end_points() for w in walls], p.zeta_rad, p.d_m, min_radius, s.gravity_m_s2, s.frame_precision
    )


def simulate(params: RunParameters, settings: SceneSettings, output: str | Path, terminal: bool | None = None) -> dict:
    """Run the scene from empty (or its checkpoint) to an outcome and write ``output`` (sim.nc).

    Returns the outcome attributes. An outcome that is not a steady jump (blow-up, flow
    stopped, no jump, thin incoming flow, not steady) is recorded in the file, not raised.
    """
    run = JumpRun(params, settings)
    output = Path(output)
    ckpt, key = checkpoint_path(output), fingerprint(params, settings)
    stored = load_checkpoint(ckpt, CHECKPOINT_VERSION, key)
    kept = kept_frames_path(ckpt)
    if stored is not None and kept_frame_count(kept) < stored["frames_written"]:
        LOG.warning("%s lacks frames written before the checkpoint %s: starting afresh", kept, ckpt)
        stored = None
    if stored is None:
        kept.unlink(missing_ok=True)  # another run's, or a stale one
    wall_before = cpu_before = 0.0
    if stored is not None:
        run.restore(stored)
        wall_before, cpu_before = stored["wall_time_s"], stored["cpu_time_s"]
        LOG.info("resumed from %s at t = %.3f s", ckpt, run.sim.time if run.sim is not None else 0.0)
    progress = Progress(settings.max_time_s, settings.progress_percent, terminal)
    started = last_checkpoint = wallclock.perf_counter()
    cpu_started = wallclock.process_time()
    with atomic_output(output) as tmp:
        writer = SimWriter(tmp, input_attributes(run))
        run.frames = FrameWriter(writer.ds, _frame_packing(run))
        if stored is not None:
            run.frames.take_up(kept, stored["frames_written"])
            run.frames.unrecorded = stored["frame_values_unrecorded"]
        try:
            writer.append(run.series, force=True)
            particle_steps = float(np.sum(run.series.array("n_particles"))) * settings.control_period_steps
            recorded = len(run.series)
            while not run.phases.state.finished:
                was_measuring = run.phases.phase == MEASURE
                run.period()
                writer.append(run.series)
                if (run.phases.phase == MEASURE) != was_measuring and not run.phases.state.finished:
                    # the measuring phase's planned end, or, its measurement rejected, the run's limit again
                    progress.retarget(
                        run.phases.state.phase_end if run.phases.phase == MEASURE else settings.max_time_s
                    )
                now = wallclock.perf_counter()
                wall = wall_before + now - started
                if len(run.series) > recorded:  # a period that blew up records nothing
                    recorded = len(run.series)
                    row = run.series.row(-1)
                    particle_steps += row["n_particles"] * settings.control_period_steps
                    progress.update(
                        row["time"],
                        PHASE_NAMES[run.phases.phase],
                        row["inflow"],
                        row["outflow"],
                        row["gate_opening"],
                        particle_steps / wall,
                    )
                if now - last_checkpoint >= settings.checkpoint_every_s and not run.phases.state.finished:
                    state = run.state()
                    state["wall_time_s"] = wall
                    state["cpu_time_s"] = cpu_before + wallclock.process_time() - cpu_started
                    run.frames.keep(kept)  # the frames so far, before the checkpoint that counts them
                    state["frames_written"] = run.frames.count
                    state["frame_values_unrecorded"] = run.frames.unrecorded
                    save_checkpoint(ckpt, CHECKPOINT_VERSION, key, state)
                    last_checkpoint = now
            wall = wall_before + wallclock.perf_counter() - started
            cpu = cpu_before + wallclock.process_time() - cpu_started
            status, reason, figures, nonuniformity, mean = run.outcome()
            attrs = outcome_attributes(run, status, reason, figures, nonuniformity, wall, cpu)
            if run.frames.unrecorded:
                LOG.warning("%d frame values lay past their packing's bound and are missing", run.frames.unrecorded)
            writer.append(run.series, force=True)
            particles, surface = _final_arrays(run)
            walls = [(w.name, *w.end_points()) for w in run.geometry.walls(run.gate.state.opening)]
            blocks = None if run.blocks is None else (run.blocks.grid, run.blocks.means())
            writer.finish(attrs, surface, mean, run.fields.grid.x, run.fields.grid.z, particles, walls, blocks)
        finally:
            writer.close()
    progress.close(
        f"{output}: {status} ({reason}); {attrs['n_particles']} grains, {attrs['sim_time_s']:.2f} s "
        f"simulated in {wall:.1f} s wall, {attrs['particle_steps_per_s']:.3g} particle-steps/s"
    )
    ckpt.unlink(missing_ok=True)
    kept.unlink(missing_ok=True)
    return attrs
