"""granjump: standing jumps in granular flows down inclines.

A 2D discrete-element engine written with Numba (:mod:`granjump.dem`), the standing-jump scene
built on it (:mod:`granjump.chute`), coarse-graining (:mod:`granjump.fields`), the jump analysis
(:mod:`granjump.analysis`), closed-form theory (:mod:`granjump.theory`), the study design
(:mod:`granjump.design`) and figures (:mod:`granjump.plots`).
"""

__version__ = "0.1.0"
