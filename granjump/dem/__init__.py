"""granjump.dem: a 2D spring–dashpot DEM engine in Numba (spheres in the x–z plane).

The public API (docs/engine-api.md): :class:`ContactLaw`, :class:`Wall`,
:class:`Simulation`, :class:`EngineOptions`, :class:`Contacts`.
"""

from granjump.dem.contacts import Contacts
from granjump.dem.material import ContactLaw
from granjump.dem.options import EngineOptions
from granjump.dem.simulation import Simulation
from granjump.dem.walls import Wall

__all__ = ["ContactLaw", "Contacts", "EngineOptions", "Simulation", "Wall"]
