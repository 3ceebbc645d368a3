"""Closed forms of the jump study: Bélanger, the general jump relation, Savage–Hutter k, Bagnold profile."""

from granjump.theory.bagnold import bagnold_beta, bagnold_shear_increment, bagnold_velocity
from granjump.theory.jump_relation import belanger_ratio, general_jump_ratio, jump_relation_coefficients
from granjump.theory.savage_hutter import savage_hutter_k

__all__ = [
    "bagnold_beta",
    "bagnold_shear_increment",
    "bagnold_velocity",
    "belanger_ratio",
    "general_jump_ratio",
    "jump_relation_coefficients",
    "savage_hutter_k",
]
