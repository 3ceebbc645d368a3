"""The contact law's parameters: stiffness, restitution with the no-tension cut-off, friction.

Normal force between two grains (the paper's Eq. 2), never attractive::

    F_n = max(0, k_n δ + c_n δ̇),      k_n = E d / 2,      k_s = ν k_n

with δ the overlap and d the nominal diameter. The dashpot is set per pair from a single
damping ratio ξ (a property of the restitution alone; ζ names the slope in this project)::

    c_n = 2 ξ sqrt(m_eff k_n),   m_eff = m_i m_j / (m_i + m_j)   (wall: m_eff = m_i)

ξ is chosen so that an isolated linear spring–dashpot collision *with the force cut off at
zero* restitutes exactly e (Schwager & Pöschel 2007, eq. 21; YADE's ``get_en_from_cn``).
With β = c_n / (2 m_eff) = ξ ω0, ω0 = sqrt(k_n / m_eff), ω = ω0 sqrt(1 − ξ²) and
Ω = ω0 sqrt(ξ² − 1)::

    ξ < 1/√2:        e = exp(−β/ω · (π − atan(2βω / (ω² − β²))))
    1/√2 ≤ ξ < 1:    e = exp(−β/ω · atan(−2βω / (ω² − β²)))
    ξ ≥ 1:           e = exp(−β/Ω · ln((β + Ω) / (β − Ω)))

e(ξ) falls monotonically from 1 (ξ = 0) towards 0 (ξ → ∞); it is inverted by Brent's method.
The textbook ξ = −ln e / sqrt(π² + ln² e) ignores the cut-off and restitutes more than e
(0.55 when asked for 0.5). T. Schwager & T. Pöschel, "Coefficient of restitution and
linear–dashpot model revisited", Granular Matter (2007), https://arxiv.org/abs/cond-mat/0701278.

The collision time is defined here once, for every other part to use
(:meth:`ContactLaw.collision_time`): the undamped half period t_c = π sqrt(m_eff / k_n) of
two equal grains, m_eff = m / 2. It does not depend on e, so a time step dt = t_c / n
(:meth:`ContactLaw.time_step`) is the same for every restitution (a damped contact with the
cut-off lasts a different time, a function of ξ; it is not what the time step is scaled by).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from granjump.errors import InputError

#: bracket for the damping-ratio root find; e(ξ_max) ≈ 1/(4 ξ_max²) is far below any usable e.
_DAMPING_RATIO_MAX = 1.0e4
#: relative tolerance of the root find on ξ
_DAMPING_RATIO_RTOL = 1.0e-14


def restitution_from_damping_ratio(damping_ratio: float) -> float:
    """Restitution e of a cut-off linear spring–dashpot collision with damping ratio ξ ≥ 0."""
    xi = damping_ratio
    if xi < 0.0:
        raise InputError(f"damping ratio = {xi} must be >= 0")
    if xi == 0.0:
        return 1.0
    if xi < 1.0:
        s = math.sqrt(1.0 - xi * xi)  # ω / ω0
        # both sub-critical branches in one: the angle is π − atan2(2ξs, 1 − 2ξ²)
        angle = math.pi - math.atan2(2.0 * xi * s, 1.0 - 2.0 * xi * xi)
        return math.exp(-xi / s * angle)
    if xi == 1.0:
        xi = math.nextafter(1.0, 2.0)
    big = math.sqrt(xi * xi - 1.0)  # Ω / ω0
    return math.exp(-xi / big * math.log((xi + big) / (xi - big)))


def damping_ratio_from_restitution(restitution: float) -> float:
    """Damping ratio ξ = c_n / (2 sqrt(m_eff k_n)) that restitutes e with the cut-off; e in (0, 1]."""
    if not (0.0 < restitution <= 1.0):
        raise InputError(f"restitution e = {restitution} is outside (0, 1] (e = 0 would need an infinite dashpot)")
    if restitution == 1.0:
        return 0.0
    from scipy.optimize import brentq  # here: scipy.optimize takes 0.7 s to import, a run needs it once

    return brentq(
        lambda z: restitution_from_damping_ratio(z) - restitution,
        0.0,
        _DAMPING_RATIO_MAX,
        rtol=_DAMPING_RATIO_RTOL,
        xtol=1e-300,
    )


@dataclass(frozen=True)
class ContactLaw:
    """Material and contact parameters shared by every grain.

    Attributes
    ----------
    young_modulus : E, Pa.
    nominal_diameter : d, m; k_n = E d / 2.
    restitution : e in (0, 1].
    tangential_ratio : ν, k_s = ν k_n.
    friction : μ, grain–grain Coulomb coefficient (walls carry their own).
    density : ρ_p, kg/m³; m = ρ_p (4/3) π r³.
    damping_ratio : ξ solved from e with the cut-off (derived, see the module docstring).
    """

    young_modulus: float
    nominal_diameter: float
    restitution: float
    tangential_ratio: float
    friction: float
    density: float
    damping_ratio: float

    @classmethod
    def from_material(
        cls,
        *,
        young_modulus: float,
        nominal_diameter: float,
        restitution: float,
        tangential_ratio: float,
        friction: float,
        density: float,
    ) -> ContactLaw:
        """Check the inputs and solve the damping ratio for the restitution."""
        for name, value in (
            ("young_modulus E", young_modulus),
            ("nominal_diameter d", nominal_diameter),
            ("density rho_p", density),
        ):
            if not (math.isfinite(value) and value > 0.0):
                raise InputError(f"{name} = {value} must be a finite number > 0")
        if not (math.isfinite(tangential_ratio) and tangential_ratio > 0.0):
            raise InputError(f"tangential_ratio nu = {tangential_ratio} must be a finite number > 0")
        if not (math.isfinite(friction) and friction >= 0.0):
            raise InputError(f"friction mu = {friction} must be a finite number >= 0")
        damping_ratio = damping_ratio_from_restitution(restitution)
        return cls(
            young_modulus=float(young_modulus),
            nominal_diameter=float(nominal_diameter),
            restitution=float(restitution),
            tangential_ratio=float(tangential_ratio),
            friction=float(friction),
            density=float(density),
            damping_ratio=float(damping_ratio),
        )

    @property
    def normal_stiffness(self) -> float:
        """k_n = E d / 2, N/m (nominal; see EngineOptions.radius_stiffness)."""
        return 0.5 * self.young_modulus * self.nominal_diameter

    @property
    def tangential_stiffness(self) -> float:
        """k_s = ν k_n, N/m."""
        return self.tangential_ratio * self.normal_stiffness

    def mass(self, radius):
        """m = ρ_p (4/3) π r³ (works on arrays)."""
        return self.density * (4.0 / 3.0) * math.pi * radius**3

    def collision_time(self, radius: float | None = None, *, radius_stiffness: bool = False) -> float:
        """t_c = π sqrt(m_eff / k_n), s, of two grains of ``radius`` (default: the nominal d/2).

        m_eff = m / 2; k_n is the nominal E d / 2, or E r with ``radius_stiffness`` (YADE's
        rule for two equal grains, see EngineOptions). The one definition of t_c in granjump.
        """
        r = 0.5 * self.nominal_diameter if radius is None else float(radius)
        if not (math.isfinite(r) and r > 0.0):
            raise InputError(f"radius = {radius} must be a finite number > 0")
        m_eff = 0.5 * float(self.mass(r))
        kn = self.young_modulus * r if radius_stiffness else self.normal_stiffness
        return math.pi * math.sqrt(m_eff / kn)

    def time_step(
        self, steps_per_collision: float, radius: float | None = None, *, radius_stiffness: bool = False
    ) -> float:
        """dt = t_c / ``steps_per_collision`` (see :meth:`collision_time`), s."""
        if not (math.isfinite(steps_per_collision) and steps_per_collision > 0.0):
            raise InputError(f"steps_per_collision = {steps_per_collision} must be a finite number > 0")
        return self.collision_time(radius, radius_stiffness=radius_stiffness) / steps_per_collision

    def as_dict(self) -> dict:
        """Every parameter, for provenance records."""
        out = asdict(self)
        out["normal_stiffness"] = self.normal_stiffness
        out["tangential_stiffness"] = self.tangential_stiffness
        return out
