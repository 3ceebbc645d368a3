"""The scene's engine: the contact law, the walls and the options of one run, for granjump.dem."""

from __future__ import annotations

from granjump.chute.geometry import WallSpec
from granjump.chute.settings import RunParameters, SceneSettings, effective_wall_friction
from granjump.dem import ContactLaw, EngineOptions, Wall


def engine_walls(specs: list[WallSpec], friction: float) -> list[Wall]:
    """The engine's walls for the scene's wall specs, all with grain–wall friction ``friction``."""
    walls = []
    for spec in specs:
        if spec.kind == "plane":
            walls.append(Wall.plane(point=spec.point, normal=spec.vector, friction=friction, name=spec.name))
        else:
            walls.append(
                Wall.segment(
                    point=spec.point, direction=spec.vector, length=spec.length, friction=friction, name=spec.name
                )
            )
    return walls


def contact_law(params: RunParameters, settings: SceneSettings) -> ContactLaw:
    """The paper's contact law for this run (k_n = E d / 2, k_s = ν k_n, c_n from e)."""
    return ContactLaw.from_material(
        young_modulus=settings.young_modulus_Pa,
        nominal_diameter=params.d_m,
        restitution=params.e,
        tangential_ratio=settings.tangential_stiffness_ratio,
        friction=params.mu,
        density=settings.density_kg_m3,
    )


def time_step(law: ContactLaw, settings: SceneSettings) -> float:
    """dt = t_c / ``collision_steps``, t_c the engine's collision time of two nominal grains
    (:meth:`granjump.dem.ContactLaw.collision_time`): a change of E, ρ_p or d moves dt with it."""
    return law.time_step(settings.collision_steps)


def engine_options(settings: SceneSettings) -> EngineOptions:
    """The engine's options: its defaults, so that a run stops only on a divergence (a non-finite
    state, a grain's centre through a wall or inside another grain), never on an overlap: a large
    overlap of these soft grains is their physics, recorded (:class:`granjump.chute.run.Stepped`).
    (The wall-friction rule is the scene's: its walls carry the effective friction, see
    :func:`run_walls`.)"""
    return EngineOptions()


def run_walls(specs: list[WallSpec], params: RunParameters, settings: SceneSettings) -> list[Wall]:
    """The run's walls, each with the grain–wall friction of the settings' wall-friction rule."""
    return engine_walls(specs, effective_wall_friction(params.mu, settings))
