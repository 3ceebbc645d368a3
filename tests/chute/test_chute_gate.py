"""The gate's servo law on a toy incline: a tank fed at a constant rate, emptied under the gate."""

import math

import numpy as np
import pytest

from granjump.chute.gate import GateController
from granjump.chute.settings import SceneSettings

H, D, L = 0.35, 0.04, 6.0
PERIOD = 0.045
GRAIN = 2500.0 * 4.0 / 3.0 * math.pi * (D / 2) ** 3


def controller(**changes):
    return GateController(SceneSettings(**changes), H, D, L, PERIOD, GRAIN)


def run_tank(gate, inflow, discharge_per_m, holdup, periods, rng, noise=0.2):
    """A tank whose outflow is set by the opening alone (as under a gate), with grain-count noise."""
    history = []
    for _ in range(periods):
        outflow = discharge_per_m * gate.state.opening
        noisy_in = inflow + rng.normal(0.0, noise * inflow)
        noisy_out = outflow + rng.normal(0.0, noise * inflow)
        holdup += (noisy_in - noisy_out) * PERIOD
        gate.filter_fluxes(noisy_in, noisy_out)
        gate.update(holdup)
        gate.state.opening = gate.state.target
        history.append((noisy_in, noisy_out, holdup))
    return np.array(history)


def test_servo_matches_outflow_to_inflow_and_holds_the_holdup():
    rng = np.random.default_rng(3)
    gate = controller()
    gate.filter_fluxes(30.0, 0.0)
    gate.open(holdup=400.0)
    gate.state.opening = gate.state.target
    # discharge 100 kg/s per metre of opening: matching 30 kg/s needs g = 0.3 m, not the initial H/2
    history = run_tank(gate, 30.0, 100.0, 400.0, 2000, rng)
    last = history[-500:]
    assert abs(last[:, 1].mean() - last[:, 0].mean()) / 30.0 < 0.03
    assert abs(last[:, 2].mean() - 400.0) / 400.0 < 0.02
    assert gate.state.opening == pytest.approx(0.3, rel=0.05)


def test_gate_step_is_rate_limited_and_opening_bounded():
    gate = controller()
    gate.open(holdup=100.0)
    gate.state.opening = gate.state.target
    gate.filter_fluxes(50.0, 0.0)
    assert gate.step_length == pytest.approx(13.0 * H * PERIOD / gate.flow_through_time)  # l = k_g H P / T
    assert gate.gate_step(holdup=1000.0) == pytest.approx(0.1 * gate.step_length)
    for _ in range(1000):
        gate.update(holdup=1000.0)
        gate.state.opening = gate.state.target
    assert gate.state.opening == pytest.approx(2.0 * H)
    for _ in range(5000):  # the inflow gone, T = M*/Q_floor is long and the gate slow
        gate.filter_fluxes(0.0, 50.0)
        gate.update(holdup=0.0)
        gate.state.opening = gate.state.target
    assert gate.state.opening == 0.0


def test_closed_gate_does_not_move():
    gate = controller()
    gate.filter_fluxes(50.0, 0.0)
    assert gate.update(holdup=1e6) == 0.0


def test_no_inflow_does_not_divide_by_zero():
    gate = controller()
    gate.open(holdup=100.0)
    gate.state.opening = gate.state.target
    assert math.isfinite(gate.gate_step(holdup=100.0))


def test_outer_loop_trims_towards_the_toe_target_within_bounds():
    gate = controller()
    gate.open(holdup=100.0)
    x_target = 0.45 * L
    gate.trim_setpoint(x_target + 1.0, 100.0, math.nan)  # toe too far downstream: more mass wanted
    assert gate.state.setpoint > 100.0
    gate.open(holdup=100.0)
    gate.trim_setpoint(x_target - 1.0, 100.0, math.nan)
    assert gate.state.setpoint < 100.0
    gate.open(holdup=100.0)
    gate.trim_setpoint(
        x_target + 0.9 * SceneSettings().setpoint_deadband_over_d * D, 100.0, math.nan
    )  # in the dead band
    assert gate.state.setpoint == 100.0
    gate.trim_setpoint(math.nan, 100.0, math.nan)  # toe lost: no wind-up
    assert gate.state.setpoint == 100.0
    for _ in range(100000):
        gate.trim_setpoint(L, 100.0, math.nan)
    assert gate.state.setpoint == pytest.approx(200.0)


def holdup_error_after(flow_throughs, inflow, holdup_set, excess, **changes):
    """|M − M*| / M* of a noise-free tank ``flow_throughs`` T = M*/Q_in after the hold-up stood
    ``excess`` above its set-point, the gate at the opening that matches the inflow."""
    rng = np.random.default_rng(0)
    gate = controller(**changes)
    gate.filter_fluxes(inflow, inflow)
    gate.filter_fluxes(inflow, inflow)
    gate.open(holdup=holdup_set)
    discharge_per_m = 100.0 * inflow / 30.0  # the same opening, 0.3 m, passes the inflow
    gate.state.opening = gate.state.target = inflow / discharge_per_m
    for _ in range(50):
        gate.filter_fluxes(inflow, inflow)
    periods = round(flow_throughs * holdup_set / inflow / PERIOD)
    history = run_tank(gate, inflow, discharge_per_m, holdup_set * (1.0 + excess), periods, rng, noise=0.0)
    return abs(history[-1, 2] - holdup_set) / holdup_set


def test_the_holdup_relaxes_in_a_fixed_number_of_flow_through_times():
    # tau_M = gain_flux / gain_holdup T = 0.5 T: a 10 % excess is under 1 % after 1.5 T, whatever T
    for inflow, holdup in ((30.0, 400.0), (60.0, 400.0), (30.0, 150.0)):  # T = 13.3 s, 6.7 s, 5 s
        assert holdup_error_after(1.5, inflow, holdup, 0.10) < 0.01, (inflow, holdup)
    # the reference's gain (0.3, tau_M = 1.7 T) is still above 3 % then
    assert holdup_error_after(1.5, 30.0, 400.0, 0.10, gain_holdup=0.3) > 0.03


def test_the_outer_loop_predicts_where_the_toe_will_stand():
    from granjump.chute.gate import displaced_per_length

    # lambda = rho (h_gate - h_in): 140 kg under 2.6 m2 of surface, a 0.78 m deposit over a 0.19 m flow
    assert displaced_per_length(140.0, 2.6, 0.78, 0.19) == pytest.approx(140.0 / 2.6 * 0.59)
    assert math.isnan(displaced_per_length(140.0, 2.6, 0.1, 0.19))  # no deposit: no estimate
    gate = controller()
    gate.filter_fluxes(30.0, 30.0)
    gate.open(holdup=100.0)
    x_target = 0.45 * L
    # the toe on its target, but 10 kg still to drain: the toe will move 0.5 m downstream at
    # 20 kg/m, so the set-point is raised
    gate.trim_setpoint(x_target, 110.0, 20.0)
    assert gate.state.setpoint > 100.0
    # the toe 0.5 m upstream with those 10 kg to drain: it will stand on its target, no change
    gate.open(holdup=100.0)
    gate.trim_setpoint(x_target - 0.5, 110.0, 20.0)
    assert gate.state.setpoint == 100.0
    # a subcritical flow: the set-point may fall, never rise
    gate.trim_setpoint(x_target + 1.0, 100.0, 20.0, may_add=False)
    assert gate.state.setpoint == 100.0
    gate.trim_setpoint(x_target - 1.0, 100.0, 20.0, may_add=False)
    assert gate.state.setpoint < 100.0


def test_toe_and_holdup_reach_their_targets_in_a_fixed_number_of_flow_through_times():
    """A tank whose toe stands where its hold-up puts it, x_toe = x_0 - M / lambda: from a hold-up
    5 % above the mass that puts the toe on its target (the toe 0.7 m or 0.3 m upstream, as in
    the scene after opening), both are there within 1.5 T."""
    for inflow, per_length in ((30.0, 30.0), (60.0, 30.0), (30.0, 60.0)):
        gate = controller()
        gate.filter_fluxes(inflow, inflow)
        gate.open(holdup=420.0)  # the hold-up at opening: 5 % too much
        gate.state.opening = gate.state.target = 0.3
        for _ in range(50):
            gate.filter_fluxes(inflow, inflow)
        x_target, m_target = 0.45 * L, 400.0
        x0 = x_target + m_target / per_length
        holdup, discharge_per_m = 420.0, inflow / 0.3
        periods = round(1.5 * m_target / inflow / PERIOD)
        for _ in range(periods):
            outflow = discharge_per_m * gate.state.opening
            holdup += (inflow - outflow) * PERIOD
            gate.filter_fluxes(inflow, outflow)
            gate.trim_setpoint(x0 - holdup / per_length, holdup, per_length)
            gate.update(holdup)
            gate.state.opening = gate.state.target
        toe = x0 - holdup / per_length
        # the toe within the dead band (and a little), the hold-up on its set-point
        assert abs(toe - x_target) < SceneSettings().setpoint_deadband_over_d * D + 0.04, (inflow, per_length)
        assert abs(holdup - gate.state.setpoint) / gate.state.setpoint < 0.005, (inflow, per_length)
