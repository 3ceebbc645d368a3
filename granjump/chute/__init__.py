"""granjump.chute — the standing-jump scene of Méjean, Faug & Einav (2017) on granjump's engine.

A reservoir kept full by recycling feeds a smooth frictional incline; a servo gate at its end
holds a standing jump. ``granjump simulate`` (:mod:`granjump.chute.cli`) runs it to sim.nc,
``granjump show`` (:mod:`granjump.chute.show`) draws it. Modules: ``settings`` (every setting),
``geometry`` (walls), ``gate`` (the servo law), ``recycling`` (slots, refill, fluxes),
``toe`` (the jump's toe), ``phases`` (fill, open, settle, measure; steady criteria),
``sampling`` and ``writer`` (what is recorded), ``checkpoint``, ``run`` (the loop), ``cost``.
"""

from granjump.chute.cost import estimate_cost

__all__ = ["estimate_cost"]
