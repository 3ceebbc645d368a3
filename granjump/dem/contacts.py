"""The current contacts as flat arrays (what ``Simulation.contacts()`` returns)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Contacts:
    """Contacts seen at the last force evaluation, n of them.

    i : (n,) int64, particle id (the smaller id of a grain pair).
    j : (n,) int64, the other particle id, or −1 for a wall contact.
    wall : (n,) int64, wall index, or −1 for a grain pair.
    normal : (n, 2) unit vector from i towards j (or towards the wall).
    normal_force : (n,) F_n ≥ 0, N.
    tangential_force : (n,) F_t, N, signed along ``tangent`` = (−n_z, n_x).
    overlap : (n,) δ, m.
    branch : (n, 2) from i's centre to j's centre (minimum image), or to the contact point
        (the middle of the overlap) for a wall contact.

    The force on i is −F_n·normal + F_t·tangent; j gets the opposite.
    """

    i: np.ndarray
    j: np.ndarray
    wall: np.ndarray
    normal: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    overlap: np.ndarray
    branch: np.ndarray

    @property
    def tangent(self) -> np.ndarray:
        """(n, 2) unit tangent t = (−n_z, n_x)."""
        return np.column_stack((-self.normal[:, 1], self.normal[:, 0]))

    @property
    def force_on_i(self) -> np.ndarray:
        """(n, 2) contact force on i, N."""
        return -self.normal_force[:, None] * self.normal + self.tangential_force[:, None] * self.tangent

    def __len__(self) -> int:
        return int(self.i.shape[0])
