r"""The servo gate: its opening moved every control period to hold the jump still.

Inner loop (every control period P of 150 steps; 0.045 s at d = 4 cm). With Q_in and Q_out
the net masses crossing the reservoir exit and the gate in the period, divided by its
length, each smoothed by an exponential average over n_f periods
(:math:`\bar Q \leftarrow \bar Q + (Q - \bar Q)/n_f`), M the hold-up mass on the incline, M*
its set-point and T = M*/Q̄_in the flow-through time:

.. math::

    \Delta g = \ell\,\Big[k_Q\,\frac{\bar Q_{in} - \bar Q_{out}}{\max(\bar Q_{in}, Q_{floor})}
               + k_M\,\frac{M - M^*}{M^*}\Big],\qquad |\Delta g| \le 0.1\,\ell,\qquad 0 \le g \le 2H,

    \ell = k_g\,H\,\frac{P}{T},\qquad n_f = \min\big(6,\ \max(1,\ 0.05\,T/P)\big),

with k_Q = ``gain_flux`` = 0.5, k_M = ``gain_holdup`` = 2.0, k_g = ``gate_speed_H_per_T`` = 13,
and Q_floor one nominal grain per period (so that a stopped inflow does not divide by zero).
Every time in the law is a fraction of T, so its dynamics are the same in flow-through times
for every run: the gate's speed scale ℓ/P = k_g H/T (k_g = 13 gives, at the default point's
T = 5.4 s, the YADE reference's ℓ = d · H/0.35 m; a gate speed fixed in metres per second left
the loop underdamped where T is short, the hold-up swinging by ±6 % at T = 1.7 s), and the
filter runs over 0.05 T (the reference's 6 periods, at most, before opening and where
T ≥ 5.4 s). The gate thus moves in proportion to the opening it holds (at H = 0.7 m a law in
units of d could not close the gate fast enough, the jump washed out and the incline's mass
flooded the reservoir).

What the law does, in the run's own time scale. With T = M*/Q̄_in the flow-through time,
(M − M*)/M* = (M − M*)/(T Q̄_in), so the bracket is k_Q (Q_out,wanted − Q̄_out)/Q̄_in with
Q_out,wanted = Q̄_in + (M − M*)/τ_M and τ_M = (k_Q / k_M) T: the gate moves towards the
opening that would drain the excess hold-up in τ_M. Summed over periods, the first term
integrates dM/dt and the second M − M*: a PI law on the hold-up expressed on the gate's
position, whose slow mode relaxes M to M* in about τ_M, a fixed fraction of the flow-through
time (0.25 T with the defaults, in practice about 0.3 T, the gate's own response taking part;
the YADE reference's k_M = 0.3 gave 1.7 T, and its runs took 3 to 8 T to settle). Matching
fluxes alone would leave the jump free to wander, since the discharge under a gate hardly
depends on the depth above it; the hold-up term pins the mass on the incline. Anti-windup:
the only integrator is the opening itself, and it is clamped to [0, 2H], with its rate
clamped to 0.1 ℓ per period.

Outer loop (before the measuring phase only, and only while the toe is detected): the set-
point is trimmed so that the toe sits at x_target = ``toe_target_fraction`` · L = 0.45 L,

.. math::

    \frac{dM^*}{dt} = \lambda\,\frac{x_{pred} - x_{target}}{\tau_x},\qquad
    x_{pred} = x_{toe} + \frac{M - M^*}{\lambda},\qquad
    \tau_x = \texttt{setpoint\_flow\_throughs}\cdot T = 0.5\,T,

with λ the hold-up the toe displaces per metre (:func:`displaced_per_length`: ρ̄ (h_gate − h_in),
measured from the free surface each period; 32 kg/m at the default point, 57 kg/m at
H = 1.1 m, where the mean M*/L is 24 and 64 kg/m) and x_pred the toe's position once the
hold-up has reached M* (so that the inner loop's lag does not wind the outer loop up). With
λ right, M* reaches the mass that puts the toe on its target in τ_x and M follows in τ_M:
two first-order lags, no overshoot. A dead band |x_pred − x_target| < 5 d (``setpoint_deadband_over_d``;
at 2 d the set-point kept moving while the settle window waited for the hold-up to reach it,
and 14 runs at d = 4 cm settled in 3.06 T on average, at 5 d in 2.31 T); M* kept within
[0.5, 2] times its value at opening (the reference at 15° wound it up eightfold once its toe
detector had lost the jump). The reference's loop, dM*/dt = M*(x_toe − x_target)/(L · 8 s),
took 1.3 to 3 T.

The gate opens to ``gate_open_over_H`` · H = 0.9 H when the filling deposit's toe has climbed
to x_target: the steady openings of the reference design lie at 0.8 to 1.0 H, and an opening
of H/2 held back, while the gate climbed, some 15 % of the hold-up, which the toe carried a
metre upstream. It stays there for the open phase (the runner does not servo it while the
deposit starts to flow), and the servo then starts, M* the hold-up at opening. The law
and its form are those with which a YADE reference run of the set-up held its jump
(docs/scene.md); its gains and the two time constants are this scene's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granjump.chute.settings import SceneSettings


def displaced_per_length(holdup: float, surface_area: float, gate_depth: float, incoming_depth: float) -> float:
    """λ = ρ̄ (h_gate − h_in), kg/m: the hold-up a toe displacement takes or gives per metre.

    The jump and the outgoing surface behind it, moved upstream by Δx and clipped at the gate,
    add a strip Δx long as deep as the deposit at the gate, h_gate, over the incoming flow of
    depth h_in, so ΔM = ρ̄ (h_gate − h_in) Δx, with ρ̄ = M / ∫h dx the hold-up's mean mass per
    unit area under the free surface. NaN when the surface gives no positive value.
    """
    if not (surface_area > 0.0 and gate_depth > incoming_depth):
        return float("nan")
    return holdup / surface_area * (gate_depth - incoming_depth)


@dataclass
class GateState:
    """Everything the controller remembers between periods (checkpointed as is)."""

    opening: float = 0.0  # g, m, where the gate stands
    target: float = 0.0  # where the next period moves it to, m
    inflow: float = 0.0  # filtered Q_in, kg/s
    outflow: float = 0.0  # filtered Q_out, kg/s
    setpoint: float = 0.0  # M*, kg
    setpoint_low: float = 0.0  # bounds of M*, kg
    setpoint_high: float = 0.0
    is_open: bool = False


class GateController:
    """The gate's PI law on hold-up and fluxes, and the outer loop placing the toe.

    ``period_s`` is the control period (s); ``grain_mass`` a nominal grain's mass (kg),
    which sets the flux floor Q_floor = grain_mass / period_s.
    """

    def __init__(
        self,
        settings: SceneSettings,
        H: float,
        d: float,
        incline_length: float,
        period_s: float,
        grain_mass: float,
        state: GateState | None = None,
    ):
        self.settings = settings
        self.H, self.d, self.incline_length, self.period_s = H, d, incline_length, period_s
        self.flux_floor = grain_mass / period_s
        self.state = state if state is not None else GateState()

    @property
    def x_target(self) -> float:
        """Where the outer loop places the toe (m from the exit)."""
        return self.settings.toe_target_fraction * self.incline_length

    @property
    def flow_through_time(self) -> float:
        """T = M* / Q̄_in (s), the controller's own flow-through time (inflow floored)."""
        return self.state.setpoint / max(self.state.inflow, self.flux_floor)

    @property
    def step_length(self) -> float:
        """ℓ = ``gate_speed_H_per_T`` · H · period / T (m): the gate law's length scale."""
        return self.settings.gate_speed_H_per_T * self.H * self.period_s / self.flow_through_time

    def filter_periods(self) -> float:
        """Periods of the fluxes' exponential average: ``flux_filter_flow_throughs`` of T once the
        gate is open, at most ``flux_filter_periods`` (and always before), at least one."""
        s = self.settings
        if not self.state.is_open:
            return s.flux_filter_periods
        span = s.flux_filter_flow_throughs * self.flow_through_time / self.period_s
        return min(s.flux_filter_periods, max(1.0, span))

    def filter_fluxes(self, inflow_raw: float, outflow_raw: float) -> None:
        """Fold one period's measured discharges (kg/s) into the exponential averages."""
        weight = 1.0 / self.filter_periods()
        self.state.inflow += weight * (inflow_raw - self.state.inflow)
        self.state.outflow += weight * (outflow_raw - self.state.outflow)

    def open(self, holdup: float) -> None:
        """Open the gate to ``gate_open_over_H`` · H and take the present hold-up as the set-point."""
        self.state.is_open = True
        self.state.target = self._clamp_opening(self.settings.gate_open_over_H * self.H)
        self.take_setpoint(holdup)

    def take_setpoint(self, holdup: float) -> None:
        """Take ``holdup`` as the set-point M*, its bounds the set fractions of it (anti-windup)."""
        s = self.settings
        self.state.setpoint = holdup
        self.state.setpoint_low = s.setpoint_min_fraction * holdup
        self.state.setpoint_high = s.setpoint_max_fraction * holdup

    def gate_step(self, holdup: float) -> float:
        """The change of opening the law asks for this period (m), rate-clamped; 0 while closed."""
        if not self.state.is_open:
            return 0.0
        s = self.settings
        flux_ref = max(self.state.inflow, self.flux_floor)
        mismatch = (self.state.inflow - self.state.outflow) / flux_ref
        excess = (holdup - self.state.setpoint) / self.state.setpoint
        step = self.step_length * (s.gain_flux * mismatch + s.gain_holdup * excess)
        limit = s.gate_step_max * self.step_length
        return float(np.clip(step, -limit, limit))

    def update(self, holdup: float) -> float:
        """Plan the next period's opening from this one's (m), kept within [0, 2H], and return it."""
        self.state.target = self._clamp_opening(self.state.opening + self.gate_step(holdup))
        return self.state.target

    def trim_setpoint(self, toe_position: float, holdup: float, per_length: float, may_add: bool = True) -> None:
        """One period of the outer loop: move M* so that the toe drifts to its target.

        ``per_length`` is the hold-up a toe displacement takes or gives per metre (kg/m,
        :func:`displaced_per_length`). The error is the toe's predicted position once the
        hold-up has reached M*, x_toe + (M − M*)/λ (more mass puts the toe upstream), and
        dM*/dt = λ (x_pred − x_target)/τ_x, τ_x = ``setpoint_flow_throughs`` · T. With
        ``may_add`` False (a subcritical incoming flow), M* may only fall.
        """
        s = self.settings
        if not self.state.is_open or not np.isfinite(toe_position):
            return
        setpoint = self.state.setpoint
        if not (np.isfinite(per_length) and per_length > 0.0):
            per_length = setpoint / self.incline_length
        error = toe_position + (holdup - setpoint) / per_length - self.x_target
        if abs(error) < s.setpoint_deadband_over_d * self.d:
            return
        if error > 0.0 and not may_add:
            return
        setpoint += per_length * error * self.period_s / (s.setpoint_flow_throughs * self.flow_through_time)
        self.state.setpoint = float(np.clip(setpoint, self.state.setpoint_low, self.state.setpoint_high))

    def _clamp_opening(self, opening: float) -> float:
        return float(np.clip(opening, 0.0, self.settings.gate_max_over_H * self.H))
