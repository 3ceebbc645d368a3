"""sim.nc's global attributes: the run's inputs and derived constants, and its outcome and cost.

Every attribute written here is declared in :data:`ATTRIBUTES` with its unit and meaning
(the table docs/file-contracts.md is made from); the scene's settings are written too, each
under its own name, and are described by their declarations in
:class:`~granjump.chute.settings.SceneSettings`.
"""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import TYPE_CHECKING

import numpy as np

from granjump import steady
from granjump.chute.phases import MEASURE, PHASE_NAMES
from granjump.chute.recycling import reservoir_target
from granjump.chute.settings import effective_wall_friction
from granjump.dem import get_threads
from granjump.fields import COARSE_GRAINING
from granjump.machine import MACHINE_ATTRIBUTES, machine_attrs
from granjump.provenance import provenance_attrs

if TYPE_CHECKING:
    from granjump.chute.run import JumpRun

#: The gate law in words, recorded with every run.
GATE_LAW = (
    "dg = l [gain_flux (Qin - Qout)/max(Qin, Qfloor) + gain_holdup (M - M*)/M*], "
    "l = gate_speed_H_per_T H P / T, T = M*/Qin, P the control period, |dg| <= gate_step_max l, "
    "0 <= g <= gate_max_over_H H; Q averaged over min(flux_filter_periods, flux_filter_flow_throughs T / P) periods; "
    "dM*/dt = M* (x_toe - x_target)/(L setpoint_flow_throughs T), T = M*/Qin, outside a dead band, "
    "before measuring"
)

#: name -> (unit, meaning) of every attribute this module writes (besides the provenance and
#: the settings); ``{phase}_start_s`` stands for one per phase.
ATTRIBUTES = {
    "title": ("", "what the file is"),
    "run_id": ("", "the run's id (empty when the run was given by its parameters)"),
    "zeta_deg": ("degree", "incline slope"),
    "zeta_rad": ("rad", "incline slope"),
    "H_m": ("m", "height of the reservoir's exit above the bed"),
    "d_m": ("m", "nominal grain diameter"),
    "mu": ("1", "grain-grain friction coefficient"),
    "e": ("1", "normal restitution coefficient"),
    "seed": ("1", "seed of the random parts (grain sizes, slot order)"),
    "mu_b": ("1", "the walls' own friction coefficient mu_b"),
    "wall_friction_rule": ("", "min: a grain-wall contact has min(mu, mu_b) (YADE's pairing); fixed: mu_b"),
    "bed_friction_effective": ("1", "the friction of a grain-bed (and any grain-wall) contact under that rule"),
    "E_Pa": ("Pa", "Young's modulus"),
    "nu": ("1", "k_s / k_n (the paper's nu)"),
    "rho_p_kg_m3": ("kg m-3", "grain density"),
    "polydispersity": ("1", "diameters uniform in d (1 +- polydispersity)"),
    "g_m_s2": ("m s-2", "gravitational acceleration"),
    "incline_length_m": ("m", "incline from the reservoir's exit to the gate"),
    "reservoir_width_m": ("m", "the reservoir's inner width"),
    "reservoir_height_m": ("m", "the reservoir's inner height"),
    "reservoir_fill_height_m": ("m", "the level the reservoir is refilled to"),
    "gate_x_m": ("m", "the gate's position along the incline"),
    "gate_height_m": ("m", "the gate's height"),
    "recycle_x_m": ("m", "grains past this x are recycled"),
    "bed_end_x_m": ("m", "the bed's downstream end"),
    "slot_spacing_m": ("m", "spacing of the insertion slots"),
    "reservoir_target_grains": ("1", "grains that fill the reservoir to its fill level"),
    "surface_cell_m": ("m", "width of a free-surface cell"),
    "field_dx_m": ("m", "field cell width"),
    "field_dz_m": ("m", "field cell height"),
    "coarse_graining": ("", "how the fields are computed"),
    "toe_target_m": ("m", "where the outer loop places the toe"),
    "opt_radius_stiffness": ("1", "engine option: k_n from the two radii (1) or nominal (0)"),
    "opt_yade_wall_mass": ("1", "engine option: a wall contact's dashpot with m/2 (1)"),
    "opt_cundall_damping": ("1", "engine option: Cundall's non-viscous damping (1)"),
    "cundall_damping": ("1", "Cundall's damping coefficient (used only when opt_cundall_damping = 1)"),
    "opt_min_friction": (
        "1",
        "engine option: a wall contact's friction is min(mu, mu_wall) (1); the scene leaves it off and "
        "gives its walls bed_friction_effective",
    ),
    "engine_skin": ("1", "Verlet skin, in nominal diameters"),
    "k_n_N_m": ("N m-1", "normal stiffness E d / 2"),
    "k_s_N_m": ("N m-1", "tangential stiffness nu k_n"),
    "c_n_N_s_m": ("N s m-1", "normal dashpot of a pair of two nominal grains"),
    "damping_ratio": ("1", "the dashpot's damping ratio, solved for e with the no-tension cut-off"),
    "dt_s": ("s", "time step, t_c / collision_steps"),
    "t_c_s": ("s", "undamped collision time pi sqrt(m_eff / k_n) of two nominal grains"),
    "t_c_over_dt": ("1", "time steps per collision"),
    "t_c_damped_s": ("s", "collision time of two nominal grains with the dashpot"),
    "control_period_s": ("s", "length of a control period"),
    "gate_law": ("", "the gate law in words"),
    "status": ("", "outcome: steady, not_steady, no_jump, thin_incoming, flow_stopped or blow_up"),
    "status_reason": ("", "why, in a sentence"),
    "steady_flux_mismatch": ("1", "|mean outflow - mean inflow| / mean inflow over the measurement"),
    "steady_holdup_drift": ("1", "drift of the hold-up over the measurement, relative to its mean"),
    "steady_toe_travel_m": ("m", "travel of the toe over the measurement"),
    "steady_flux_nonuniformity": ("1", "largest deviation of the column mass flux from its mean"),
    "steady_inflow_kg_s": ("kg s-1", "mean inflow over the measurement"),
    "steady_outflow_kg_s": ("kg s-1", "mean outflow over the measurement"),
    "steady_toe_mean_m": ("m", "mean toe position over the measurement"),
    "incoming_depth_m": ("m", "mean incoming depth read by the toe detector over the measurement"),
    "incoming_depth_over_d": ("1", "the same in nominal diameters"),
    "incoming_froude": ("1", "Froude number of the incoming flow from the mean fields"),
    "steady_criteria_met": ("1", "1 when the measurement met every steady criterion"),
    "measure_start_s": ("s", "start of the last measuring attempt"),
    "measure_end_s": ("s", "end of the last measuring attempt"),
    "measure_attempts": ("1", "measuring phases started"),
    "flow_through_time_s": ("s", "hold-up / inflow at the start of the last phase"),
    "n_particles": ("1", "grains at the end"),
    "steps_total": ("1", "engine steps"),
    "sim_time_s": ("s", "simulated time"),
    "field_samples": ("1", "field samples of the last measuring attempt"),
    "particle_frames": ("1", "particle frames written, of every measuring attempt (granjump.chute.frames)"),
    "frame_values_unrecorded": ("1", "frame values the packed type could not hold, written missing (0 in a sound run)"),
    "surface_snapshots_taken": ("1", "free-surface snapshots of the last measuring attempt"),
    "wall_time_s": ("s", "wall time of the run"),
    "particle_steps_per_s": ("s-1", "grains x steps per second of wall time"),
    "contact_steps_per_s": ("s-1", "contacts x steps per second of wall time"),
    "cpu_time_s": ("s", "processor time of the run"),
    "particle_steps_per_cpu_s": ("s-1", "grains x steps per second of processor time"),
    "contact_steps_per_cpu_s": ("s-1", "contacts x steps per second of processor time"),
    "rebuild_count": ("1", "neighbour-list rebuilds"),
    "engine_wall_s": ("s", "wall time inside the engine's steps"),
    "engine_fraction": ("1", "engine_wall_s / wall_time_s"),
    "engine_threads": ("1", "engine threads (granjump simulate --threads; the results do not depend on it)"),
    **MACHINE_ATTRIBUTES,
    "measure_overlap_max": ("1", "largest overlap over the smaller radius in the last measuring attempt"),
    "measure_overlap_p99_max": ("1", "largest per-period 99th percentile of the overlaps in it"),
    "measure_n_contacts_above_overlap": (
        "1",
        "contacts above overlap_count_fraction of the smaller radius, summed over its periods' ends",
    ),
    "measure_n_contacts_above_overlap_mean": ("1", "the same per period"),
    "measure_contacts_above_overlap_fraction": ("1", "the same over all contacts at its periods' ends"),
    "time_in_{phase}_s": ("s", "simulated time spent in the phase (fill, open, settle, measure), all its stretches"),
    "time_in_{phase}_flow_throughs": ("1", "the same in flow-through times T = flow_through_time_s"),
    "measure_attempt_start_s": ("s", "start of each measuring attempt (an array)"),
    "measure_attempt_flow_throughs": ("1", "length of each measuring attempt in flow-through times (an array)"),
    "settle_phases": ("1", "settle phases (one more after each rejected measurement)"),
    "{phase}_start_s": ("s", "when the phase (fill, open, settle, measure) last started; NaN if never"),
}


def _finite_or_nan(value: float) -> float:
    return float(value) if np.isfinite(value) else math.nan


def input_attributes(run: JumpRun) -> dict:
    """sim.nc's global attributes for the inputs and the derived constants (and every setting)."""
    p, s, g, law, opt = run.params, run.settings, run.geometry, run.law, run.options
    k_n = law.normal_stiffness
    m_eff = 0.5 * run.grain_mass  # a pair of two nominal grains
    c_n = 2.0 * law.damping_ratio * math.sqrt(m_eff * k_n)
    omega = math.sqrt(k_n / m_eff) * math.sqrt(max(1.0 - law.damping_ratio**2, 0.0))
    t_c_damped = math.pi / omega if omega > 0 else math.inf
    t_c = law.collision_time()
    attrs = dict(provenance_attrs())
    attrs.update(
        {
            "title": "granjump standing-jump simulation (Mejean, Faug & Einav 2017 set-up)",
            "run_id": p.run_id,
            "zeta_deg": p.zeta_deg,
            "zeta_rad": p.zeta_rad,
            "H_m": p.H_m,
            "d_m": p.d_m,
            "mu": p.mu,
            "e": p.e,
            "seed": p.seed,
            "mu_b": s.wall_friction,
            "wall_friction_rule": s.wall_friction_rule,
            "bed_friction_effective": effective_wall_friction(p.mu, s),
            "E_Pa": s.young_modulus_Pa,
            "nu": s.tangential_stiffness_ratio,
            "rho_p_kg_m3": s.density_kg_m3,
            "polydispersity": s.polydispersity,
            "g_m_s2": s.gravity_m_s2,
            "incline_length_m": g.incline_length,
            "reservoir_width_m": g.reservoir_width,
            "reservoir_height_m": g.reservoir_height,
            "reservoir_fill_height_m": g.fill_height,
            "gate_x_m": g.x_gate,
            "gate_height_m": g.gate_height,
            "recycle_x_m": g.x_recycle,
            "bed_end_x_m": g.x_gate + g.tail_length,
            "slot_spacing_m": g.slot_spacing,
            "reservoir_target_grains": reservoir_target(g, s),
            "surface_cell_m": float(run.surface_edges[1] - run.surface_edges[0]),
            "field_dx_m": s.field_dx_over_d * p.d_m,
            "field_dz_m": s.field_dz_over_d * p.d_m,
            "coarse_graining": COARSE_GRAINING,
            "toe_target_m": run.gate.x_target,
            "opt_radius_stiffness": int(opt.radius_stiffness),
            "opt_yade_wall_mass": int(opt.yade_wall_mass),
            "opt_cundall_damping": int(opt.cundall_damping),
            "cundall_damping": opt.cundall_coefficient,
            "opt_min_friction": int(opt.min_friction),
            "engine_skin": opt.skin,
            "k_n_N_m": k_n,
            "k_s_N_m": law.tangential_stiffness,
            "c_n_N_s_m": c_n,
            "damping_ratio": law.damping_ratio,
            "dt_s": run.dt,
            "t_c_s": t_c,
            "t_c_over_dt": t_c / run.dt,
            "t_c_damped_s": t_c_damped,
            "control_period_steps": s.control_period_steps,
            "control_period_s": run.period_s,
            "gate_law": GATE_LAW,
        }
    )
    for name, value in asdict(s).items():
        attrs.setdefault(name, value)
    return attrs


def outcome_attributes(
    run: JumpRun, status: str, reason: str, figures: dict, nonuniformity: float, wall_time: float, cpu_time: float
) -> dict:
    """sim.nc's global attributes for the outcome, the steady figures and the costs."""
    st = run.phases.state
    steps = run.sim.step_count
    particle_steps = float(np.sum(run.series.array("n_particles"))) * run.settings.control_period_steps
    attrs = {
        "status": status,
        "status_reason": reason,
        "steady_flux_mismatch": _finite_or_nan(figures["flux_mismatch"]),
        "steady_holdup_drift": _finite_or_nan(figures["holdup_drift"]),
        "steady_toe_travel_m": _finite_or_nan(figures["toe_travel_m"]),
        "steady_flux_nonuniformity": _finite_or_nan(nonuniformity),
        "steady_inflow_kg_s": _finite_or_nan(figures["inflow_mean"]),
        "steady_outflow_kg_s": _finite_or_nan(figures["outflow_mean"]),
        "steady_toe_mean_m": _finite_or_nan(figures["toe_mean_m"]),
        "incoming_depth_m": _finite_or_nan(figures["incoming_depth_m"]),
        "incoming_depth_over_d": _finite_or_nan(figures["incoming_depth_m"] / run.params.d_m),
        "incoming_froude": _finite_or_nan(figures["incoming_froude"]),
        "steady_criteria_met": int(not steady.missed_criteria(figures, run.criteria, nonuniformity)),
        "measure_start_s": _finite_or_nan(st.measure_start),
        "measure_end_s": _finite_or_nan(st.measure_end),
        "measure_attempts": st.measure_attempts,
        "flow_through_time_s": _finite_or_nan(st.flow_through_time),
        "n_particles": run.sim.n_particles,
        "steps_total": steps,
        "sim_time_s": run.sim.time,
        "field_samples": run.measure_samples,
        "particle_frames": 0 if run.frames is None else run.frames.count,
        "frame_values_unrecorded": 0 if run.frames is None else run.frames.unrecorded,
        "surface_snapshots_taken": len(run.snapshots),
        "wall_time_s": wall_time,
        "particle_steps_per_s": particle_steps / wall_time if wall_time > 0 else math.nan,
        "contact_steps_per_s": run.contact_steps / wall_time if wall_time > 0 else math.nan,
        "cpu_time_s": cpu_time,
        "particle_steps_per_cpu_s": particle_steps / cpu_time if cpu_time > 0 else math.nan,
        "contact_steps_per_cpu_s": run.contact_steps / cpu_time if cpu_time > 0 else math.nan,
        "rebuild_count": run.sim.rebuild_count,
        "engine_wall_s": run.engine_wall_s,
        "engine_fraction": run.engine_wall_s / wall_time if wall_time > 0 else math.nan,
        "engine_threads": get_threads(),
        **machine_attrs(),
    }
    for name in PHASE_NAMES:
        attrs[f"{name}_start_s"] = _finite_or_nan(st.phase_starts.get(name, math.nan))
    attrs.update(overlap_attributes(run))
    attrs.update(phase_time_attributes(run))
    return attrs


def phase_segments(time: np.ndarray, phase: np.ndarray, attempt: np.ndarray) -> list[tuple[int, int, float, float]]:
    """The run's stretches of one phase (a measuring attempt its own): (phase, attempt, start s,
    simulated time s), in order; a period counts from the previous period's end."""
    starts = np.concatenate([[0.0], time[:-1]])
    segments: list[tuple[int, int, float, float]] = []
    for k in range(time.size):
        key = (int(phase[k]), int(attempt[k]))
        if segments and segments[-1][:2] == key:
            p, a, t0, span = segments[-1]
            segments[-1] = (p, a, t0, span + time[k] - starts[k])
        else:
            segments.append((*key, float(starts[k]), float(time[k] - starts[k])))
    return segments


def phase_time_attributes(run: JumpRun) -> dict:
    """Where the run spent its simulated time: each phase's total in seconds and in flow-through
    times T (the last phase's M / Q_in), and each measuring attempt's start and length."""
    series = run.series
    segments = phase_segments(series.array("time"), series.array("phase"), series.array("measure_attempt"))
    unit = run.phases.state.flow_through_time
    attrs = {}
    for index, name in enumerate(PHASE_NAMES):
        total = math.fsum(span for p, _, _, span in segments if p == index)
        attrs[f"time_in_{name}_s"] = total
        attrs[f"time_in_{name}_flow_throughs"] = _finite_or_nan(total / unit) if unit > 0 else math.nan
    attempts = [(t0, span) for p, _, t0, span in segments if p == MEASURE]
    attrs["measure_attempt_start_s"] = np.array([t0 for t0, _ in attempts], dtype=float)
    attrs["measure_attempt_flow_throughs"] = np.array(
        [span / unit if unit > 0 else math.nan for _, span in attempts], dtype=float
    )
    attrs["settle_phases"] = sum(1 for p, _, _, _ in segments if p == PHASE_NAMES.index("settle"))
    return attrs


def overlap_attributes(run: JumpRun) -> dict:
    """The overlaps over the last measuring attempt (NaN and 0 when none was measured)."""
    series = run.series
    measuring = series.array("measure_attempt") == run.phases.state.measure_attempts
    measuring &= series.array("phase") == MEASURE
    above = series.array("n_contacts_above_overlap")[measuring]
    contacts = series.array("n_contacts")[measuring]
    periods = int(np.count_nonzero(measuring))
    return {
        "measure_overlap_max": float(series.array("overlap_max")[measuring].max()) if periods else math.nan,
        "measure_overlap_p99_max": float(series.array("overlap_p99")[measuring].max()) if periods else math.nan,
        "measure_n_contacts_above_overlap": int(above.sum()),
        "measure_n_contacts_above_overlap_mean": float(above.mean()) if periods else math.nan,
        "measure_contacts_above_overlap_fraction": float(above.sum() / contacts.sum()) if contacts.sum() else math.nan,
    }
