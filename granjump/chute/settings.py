"""Every setting of the standing-jump scene: its default, unit, allowed range and meaning.

A run is defined by its physical parameters (:class:`RunParameters`: ζ, H, d, μ, e and the
seed) and by the scene's settings (:class:`SceneSettings`): material, geometry, gate control,
phase windows, sampling and guards. The defaults reproduce the set-up of Méjean, Faug & Einav
(2017, doi:10.1051/epjconf/201714003026) with the geometry and gate law that held a steady
jump in a YADE reference run of the set-up (docs/scene.md). Every setting is declared once,
with :func:`granjump.setting.setting`, and can be overridden from the configuration's
``scene:`` section or ``--set`` by its field name; :func:`scene_settings` checks names and
values and raises :class:`~granjump.errors.InputError` with one line naming what is wrong.
The rules between settings are in :func:`validate_settings`.

Lengths that must grow with the run are given as a floor in metres and a multiple of H or d:
the reservoir is ``max(reservoir_width_min_m, reservoir_width_over_H · H)`` wide, so that it keeps
feeding a wide exit (a reservoir too small for its exit emptied into a heap in the reference).

This module imports nothing heavier than the standard library and :mod:`granjump.setting`,
so that the workflow can generate its schema from :class:`SceneSettings` cheaply.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from granjump import jump_rise, steady
from granjump import setting as settings_as_data
from granjump.errors import InputError
from granjump.setting import setting

#: Wall-friction rules: ``min`` (the default) gives every grain–wall contact min(μ, μ_b),
#: YADE's default rule for a pair of frictional materials, tan(min(φ_grain, φ_wall)): the
#: paper ran YADE with μ and μ_b as "the friction coefficients for grain-grain and grain-wall
#: interactions", so a run at μ = 0.05 has a bed of 0.05; ``fixed`` gives it μ_b whatever μ.
WALL_FRICTION_RULES = ("fixed", "min")

#: How the gate goes from one opening to the next (see ``gate_motion``).
GATE_MOTIONS = ("velocity", "jump")


def effective_wall_friction(mu: float, settings: SceneSettings) -> float:
    """The friction coefficient of a grain–wall contact under ``settings.wall_friction_rule``."""
    return min(mu, settings.wall_friction) if settings.wall_friction_rule == "min" else settings.wall_friction


_POSITIVE = {"minimum": 0.0, "exclusive_minimum": True}
_FRACTION = {"minimum": 0.0, "maximum": 1.0}
_NON_NEGATIVE = {"minimum": 0.0}
_COUNT = {"minimum": 1}


@dataclass(frozen=True)
class RunParameters:
    """The swept physical parameters of one run (the paper's Table 1) and its seed."""

    zeta_deg: float
    H_m: float
    d_m: float
    mu: float
    e: float
    seed: int = 1
    run_id: str = ""

    @property
    def zeta_rad(self) -> float:
        """The incline slope ζ in radians."""
        return math.radians(self.zeta_deg)


@dataclass(frozen=True)
class SceneSettings:
    """The scene's settings; field names are the configuration keys (units in the suffix)."""

    # --- grains and contacts (the paper's Sec. 2.1) ---
    density_kg_m3: float = setting(2500.0, unit="kg m-3", **_POSITIVE, description="grain density rho_p")
    young_modulus_Pa: float = setting(
        1.0e6, unit="Pa", **_POSITIVE, description="Young's modulus E; k_n = E d / 2 with the nominal d"
    )
    tangential_stiffness_ratio: float = setting(
        0.3,
        unit="1",
        **_POSITIVE,
        description="k_s / k_n (the paper's nu, which it calls the Poisson coefficient: k_s = nu k_n)",
    )
    wall_friction: float = setting(
        0.25,
        unit="1",
        **_NON_NEGATIVE,
        description="mu_b, the walls' own friction coefficient (bed, reservoir, gate); see wall_friction_rule",
    )
    wall_friction_rule: str = setting(
        "min",
        unit="1",
        choices=WALL_FRICTION_RULES,
        description="friction of a grain-wall contact on every wall: min = min(mu, mu_b), YADE's pairing of two "
        "frictional materials (the paper's runs); fixed = mu_b whatever mu",
    )
    polydispersity: float = setting(
        0.15,
        unit="1",
        minimum=0.0,
        maximum=1.0,
        exclusive_maximum=True,
        description="diameters uniform in d (1 +- polydispersity)",
    )
    gravity_m_s2: float = setting(9.81, unit="m s-2", **_POSITIVE, description="gravitational acceleration g")
    collision_steps: float = setting(
        15.0,
        unit="1",
        minimum=5.0,
        description="time steps per collision: dt = t_c / collision_steps, t_c = pi sqrt(m_eff / k_n) of two "
        "nominal grains (granjump.dem.ContactLaw.collision_time; 3.03e-4 s at d = 4 cm, E = 1e6 Pa, the "
        "paper's 3e-4 s)",
    )

    # --- geometry (incline frame, x = 0 at the reservoir's exit) ---
    incline_length_m: float = setting(
        6.0, unit="m", **_POSITIVE, description="incline from the reservoir's exit to the gate"
    )
    reservoir_width_min_m: float = setting(1.0, unit="m", **_POSITIVE, description="the reservoir's smallest width")
    reservoir_width_over_H: float = setting(
        2.0, unit="1", **_POSITIVE, description="the reservoir is at least this many H wide"
    )
    reservoir_height_min_m: float = setting(2.5, unit="m", **_POSITIVE, description="the reservoir's smallest height")
    reservoir_height_over_H: float = setting(
        7.2, unit="1", **_POSITIVE, description="the reservoir is at least this many H tall (twice its fill)"
    )
    reservoir_fill_over_H: float = setting(
        3.6,
        unit="1",
        **_POSITIVE,
        description="fill level above the bed in H: the discharge grows with it (at H = 0.35 m, 21.5, 26.0 and "
        "30.1 kg/s at 1.7, 3.6 and 5.7 H), so it is held in proportion to the exit",
    )
    fill_area_fraction: float = setting(
        0.8, unit="1", **_FRACTION, description="packing assumed when counting the grains that fill the reservoir"
    )
    gate_height_min_m: float = setting(3.0, unit="m", **_POSITIVE, description="the gate's smallest height")
    gate_height_over_H: float = setting(3.0, unit="1", **_POSITIVE, description="the gate is at least this many H tall")
    tail_length_m: float = setting(1.0, unit="m", **_POSITIVE, description="bed continuing past the gate")
    recycle_offset_m: float = setting(
        0.3, unit="m", **_POSITIVE, description="grains past this distance beyond the gate are recycled"
    )
    slot_spacing_factor: float = setting(
        1.05, unit="1", minimum=1.0, description="insertion-slot spacing in largest grain diameters"
    )
    prefill_height_over_H: float = setting(
        1.5, unit="1", **_NON_NEGATIVE, description="height of the deposit laid against the closed gate, in H"
    )
    prefill_height_max_m: float = setting(
        0.6, unit="m", **_POSITIVE, description="the initial deposit's largest height"
    )
    fill_rows_per_period: int = setting(
        2, unit="1", **_COUNT, description="rows of reservoir slots filled with new grains per control period"
    )

    # --- the gate's servo (gate.py has the law) ---
    control_period_steps: int = setting(
        150, unit="1", **_COUNT, description="engine steps per control period (the paper's 150)"
    )
    flux_filter_periods: float = setting(
        6.0,
        unit="1",
        minimum=1.0,
        description="the fluxes' exponential average runs over this many periods at most (the reference's 6)",
    )
    flux_filter_flow_throughs: float = setting(
        0.05,
        unit="1",
        **_POSITIVE,
        description="... and over this many flow-through times once the gate is open, if fewer periods",
    )
    gain_flux: float = setting(0.5, unit="1", **_POSITIVE, description="gate law's gain on the flux mismatch")
    gain_holdup: float = setting(
        2.0,
        unit="1",
        **_POSITIVE,
        description="gate law's gain on the hold-up error; the hold-up relaxes to its set-point in "
        "gain_flux / gain_holdup flow-through times",
    )
    gate_step_max: float = setting(
        0.1, unit="1", **_POSITIVE, description="largest change of opening per period, in gate step lengths"
    )
    gate_speed_H_per_T: float = setting(
        13.0,
        unit="1",
        **_POSITIVE,
        description="speed scale of the gate law in H per flow-through time: its step length is this x H x "
        "control period / T (the reference law's d H / 0.35 m at the default point)",
    )
    gate_max_over_H: float = setting(2.0, unit="1", **_POSITIVE, description="largest gate opening, in H")
    gate_motion: str = setting(
        "velocity",
        unit="1",
        choices=GATE_MOTIONS,
        description="velocity: the gate moves at constant speed over each control period from its opening "
        "to the planned one, its contacts feeling that speed; jump: it is put at the planned opening at "
        "the period's start (the earlier scene's way)",
    )
    gate_open_over_H: float = setting(
        0.9, unit="1", **_POSITIVE, description="the gate opens to this many H (steady openings: 0.8-1.0 H)"
    )
    toe_target_fraction: float = setting(
        0.45, unit="1", **_FRACTION, description="where the outer loop places the toe, as a fraction of the incline"
    )
    open_incoming_over_d: float = setting(
        1.0, unit="1", **_POSITIVE, description="the gate opens once the flow reaching the deposit is this many d deep"
    )
    setpoint_flow_throughs: float = setting(
        0.5,
        unit="1",
        **_POSITIVE,
        description="time constant of the outer loop trimming the hold-up set-point to place the toe, in "
        "flow-through times M*/Q_in",
    )
    setpoint_deadband_over_d: float = setting(
        5.0,
        unit="1",
        **_NON_NEGATIVE,
        description="the outer loop rests while the toe is this many d from its target (well inside the settle "
        "window's toe allowance of steady_toe_travel_depths incoming depths, some 9 d at d = 4 cm)",
    )
    setpoint_min_fraction: float = setting(
        0.5,
        unit="1",
        minimum=0.0,
        maximum=1.0,
        exclusive_maximum=True,
        description="the set-point's lower bound, as a fraction of its opening value",
    )
    setpoint_max_fraction: float = setting(
        2.0, unit="1", minimum=1.0, exclusive_minimum=True, description="the set-point's upper bound, likewise"
    )

    # --- toe detector (toe.py) ---
    surface_cell_over_d: float = setting(1.0, unit="1", **_POSITIVE, description="free-surface cell width, in d")
    toe_smoothing_cells: int = setting(
        5, unit="1", **_COUNT, description="running mean of the surface over this many cells"
    )
    toe_filter_periods: float = setting(
        6.0, unit="1", minimum=1.0, description="exponential average of the surface over this many periods"
    )
    jump_rise_over_d: float = setting(
        jump_rise.RISE_OVER_D,
        unit="1",
        **_POSITIVE,
        description="a jump rises at least this many d above the incoming depth (granjump.jump_rise)",
    )
    jump_rise_fraction: float = setting(
        jump_rise.RISE_FRACTION, unit="1", **_FRACTION, description="... and at least this fraction of it"
    )
    toe_gate_margin_over_d: float = setting(
        3.0, unit="1", **_POSITIVE, description="the toe is sought upstream of this many d before the gate"
    )
    incoming_start_over_d: float = setting(
        10.0, unit="1", **_POSITIVE, description="the incoming flow is read from this many d past the exit"
    )
    toe_min_fraction: float = setting(
        0.05, unit="1", **_FRACTION, description="a toe upstream of this fraction of the incline means no jump"
    )
    toe_detected_min_fraction: float = setting(
        0.5, unit="1", **_FRACTION, description="fewest periods of the measurement with a toe, for a jump"
    )

    # --- phases, in flow-through times of the incline (hold-up mass / inflow) ---
    open_flow_throughs: float = setting(
        0.5, unit="1", **_POSITIVE, description="length of the open phase, in flow-through times"
    )
    steady_window_flow_throughs: float = setting(
        1.0, unit="1", **_POSITIVE, description="the settle phase judges windows this many flow-through times long"
    )
    measure_flow_throughs: float = setting(
        2.0, unit="1", **_POSITIVE, description="length of the measuring phase, in flow-through times"
    )
    max_measure_attempts: int = setting(
        3, unit="1", **_COUNT, description="measuring phases a run may start (a rejected one settles again)"
    )
    max_time_s: float = setting(120.0, unit="s", **_POSITIVE, description="a run ends not_steady at this time")
    fill_max_s: float = setting(
        40.0, unit="s", **_POSITIVE, description="a run ends no_jump if the gate has not opened by then"
    )
    flow_stop_fraction: float = setting(
        0.02, unit="1", **_FRACTION, description="an inflow under this fraction of its peak has stopped"
    )
    flow_stop_s: float = setting(
        2.0, unit="s", **_POSITIVE, description="... for this long, and the run ends flow_stopped"
    )

    # --- steady-state criteria over a window (settle) and the measuring phase (granjump.steady) ---
    steady_flux_tolerance: float = setting(
        steady.FLUX_TOLERANCE, unit="1", **_FRACTION, description="largest |mean outflow - mean inflow| / mean inflow"
    )
    steady_holdup_tolerance: float = setting(
        steady.HOLDUP_TOLERANCE,
        unit="1",
        **_FRACTION,
        description="largest drift of the hold-up over the window, relative to its mean",
    )
    steady_toe_travel_depths: float = setting(
        steady.TOE_TRAVEL_DEPTHS,
        unit="1",
        **_POSITIVE,
        description="largest toe travel over the window, in incoming depths",
    )
    steady_uniformity_tolerance: float = setting(
        steady.UNIFORMITY_TOLERANCE,
        unit="1",
        **_FRACTION,
        description="largest deviation of the column mass flux from its mean",
    )
    uniformity_exit_margin_over_d: float = setting(
        5.0, unit="1", **_POSITIVE, description="the flux uniformity is judged from this many d past the exit"
    )
    uniformity_gate_margin_over_d: float = setting(
        5.0, unit="1", **_POSITIVE, description="... to this many d before the gate"
    )
    toe_travel_average_s: float = setting(
        1.0, unit="s", **_POSITIVE, description="running mean of the toe position before its travel is taken"
    )
    settle_setpoint_fraction: float = setting(
        0.5,
        unit="1",
        **_POSITIVE,
        description="a settle window starts the measurement only when its mean hold-up is within this "
        "fraction of steady_holdup_tolerance of the set-point (see phases.settle_missed)",
    )
    thin_incoming_grains: float = setting(
        3.0,
        unit="1",
        **_POSITIVE,
        description="an incoming flow thinner than this many d is thin_incoming (a depth of a few grains is "
        "no continuum); deeper flows are steady or not by the steady criteria alone",
    )
    min_incoming_froude: float = setting(
        1.0, unit="1", **_POSITIVE, description="an incoming flow under this Froude number holds no jump"
    )

    # --- sampling while measuring ---
    field_sample_steps: int = setting(
        50, unit="1", **_COUNT, description="steps between field samples (must divide control_period_steps)"
    )
    surface_snapshots: int = setting(
        100, unit="1", **_COUNT, description="free-surface snapshots over the measuring phase (the paper's 100)"
    )
    field_dx_over_d: float = setting(2.0, unit="1", **_POSITIVE, description="field cell width along x, in d")
    field_dz_over_d: float = setting(0.5, unit="1", **_POSITIVE, description="field cell height along z, in d")
    frame_count: int = setting(
        30, unit="1", minimum=0, description="particle frames per measuring attempt (frames.py); 0 keeps none"
    )
    frame_interval_s: float = setting(
        0.0, unit="s", **_NON_NEGATIVE, description="time between frames; 0 spreads frame_count over the measurement"
    )
    frame_precision: float = setting(
        0.02,
        unit="1",
        **_POSITIVE,
        description="frames keep positions to this many d, velocities to this many sqrt(g d), spins sqrt(g/d)",
    )
    field_blocks: int = setting(
        10,
        unit="1",
        **_COUNT,
        description="time blocks of the measuring phase whose mass-flux fields are kept apart (the analysis' "
        "uncertainty of the streamfunction)",
    )
    block_dx_over_d: float = setting(1.0, unit="1", **_POSITIVE, description="time-block cell width along x, in d")
    block_dz_over_d: float = setting(0.5, unit="1", **_POSITIVE, description="time-block cell height along z, in d")
    block_height_over_H: float = setting(
        3.0,
        unit="1",
        **_POSITIVE,
        description="the time blocks' grid reaches this many H above the bed (within the gate)",
    )

    # --- guards and bounds of the input ---
    overlap_count_fraction: float = setting(
        0.3,
        unit="1",
        **_POSITIVE,
        description="contacts overlapping more than this fraction of the smaller radius are counted (a diagnostic)",
    )
    energy_tolerance: float = setting(
        0.05,
        unit="1",
        **_POSITIVE,
        description="a run stops as blow_up when the grains' kinetic plus potential energy exceeds the energy "
        "the scene has put in by this fraction of it (energy from nothing: a divergence)",
    )
    min_H_over_d: float = setting(4.0, unit="1", **_POSITIVE, description="the narrowest exit, in grains")
    min_reservoir_width_over_d: float = setting(
        5.0, unit="1", **_POSITIVE, description="the narrowest reservoir, in largest grains"
    )

    # --- running ---
    checkpoint_every_s: float = setting(120.0, unit="s", **_POSITIVE, description="wall time between checkpoints")
    progress_percent: float = setting(
        2.0, unit="1", **_POSITIVE, description="a progress line every this many percent of the planned time"
    )

    def replace(self, **changes: Any) -> SceneSettings:
        """A copy with some settings changed (validated)."""
        return validate_settings(dataclasses.replace(self, **changes))


#: The engine refuses a dt above t_c / 5 of its smallest grains (granjump.dem).
_ENGINE_STEPS_PER_COLLISION = 5.0

#: The configuration section the settings belong to (error messages name it).
SECTION = "scene"


def validate_settings(settings: SceneSettings) -> SceneSettings:
    """Check every setting's type and range, and the rules between settings; return the settings
    or raise a one-line InputError."""
    settings_as_data.check(settings, SECTION)
    if settings.control_period_steps % settings.field_sample_steps:
        raise InputError(
            f"scene.field_sample_steps = {settings.field_sample_steps} must divide "
            f"control_period_steps = {settings.control_period_steps}"
        )
    smallest = (1.0 - settings.polydispersity) ** 1.5  # t_c of the smallest grains over the nominal t_c
    if settings.collision_steps * smallest < _ENGINE_STEPS_PER_COLLISION:
        raise InputError(
            f"scene.collision_steps = {settings.collision_steps:g} gives the smallest grains (polydispersity "
            f"{settings.polydispersity:g}) fewer than {_ENGINE_STEPS_PER_COLLISION:g} steps per collision; use >= "
            f"{_ENGINE_STEPS_PER_COLLISION / smallest:.3g}"
        )
    if settings.fill_max_s > settings.max_time_s:
        raise InputError(f"scene.fill_max_s = {settings.fill_max_s} must not exceed max_time_s = {settings.max_time_s}")
    return settings


def scene_settings(overrides: Mapping[str, Any] | None = None) -> SceneSettings:
    """The default settings with ``overrides`` (configuration keys, numbers as a user writes
    them: ``"1e3"`` is 1000.0) applied and validated."""
    return validate_settings(settings_as_data.with_overrides(SceneSettings, overrides, SECTION))


def validate_parameters(params: RunParameters) -> RunParameters:
    """Check the physical ranges of one run's parameters (geometry checks are in geometry.py)."""
    checks = (
        ("zeta_deg", 0.0 < params.zeta_deg < 90.0, "must lie in (0, 90) degrees"),
        ("H_m", params.H_m > 0.0, "must be positive (m)"),
        ("d_m", params.d_m > 0.0, "must be positive (m)"),
        ("mu", params.mu >= 0.0, "must be >= 0"),
        ("e", 0.0 <= params.e <= 1.0, "must lie in [0, 1]"),
    )
    for name, ok, what in checks:
        value = getattr(params, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and ok):
            raise InputError(f"{name} = {value!r} {what}")
    if isinstance(params.seed, bool) or not isinstance(params.seed, int) or params.seed < 0:
        raise InputError(f"seed = {params.seed!r} must be a non-negative integer")
    return params
