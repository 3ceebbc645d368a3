"""One place for the project's Numba flags, and an on-disk cache that knows its dependencies.

Numba's cache keys a compiled function on the content of *its own* source file only, yet a
kernel has its callees (contact law, neighbour search, layout constants) compiled into it: an
edit to ``granjump/dem/contact_law.py`` would leave a kernel of ``granjump/dem/forces.py``
stale. Here every function of a kernel package is keyed on the content of all that package's
kernel sources together, and of this module (``KERNEL_SOURCES``: per package, every module
with jitted code and every module those import; a test keeps the lists complete). A package's
stamp does not depend on another package's files, so the packages stay independent.

Flags: ``cache=True`` and ``fastmath=False`` (bit-identical, IEEE results; checked by the
determinism tests). ``parallel=True`` kernels are cached too; a cache written by several
processes at once can crash Numba (numba issue 4807), so compile once before starting many
processes (one short run warms the cache; see the engine's documentation).
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

from numba import njit as _numba_njit
from numba.core import caching

_ROOT = Path(__file__).resolve().parent
_THIS = Path(__file__).resolve()
#: kernel sources of each package, relative to that package's directory under granjump/
KERNEL_SOURCES = {
    "analysis": ("segment_fit.py",),
    "dem": (
        "blocks.py",
        "contact_law.py",
        "forces.py",
        "geometry.py",
        "history.py",
        "incidence.py",
        "integrate.py",
        "layout.py",
        "neighbours.py",
        "readout.py",
        "reference_loops.py",
        "regions.py",
        "rebuild.py",
        "state.py",
        "step.py",
        "threaded_forces.py",
        "threaded_rebuild.py",
        "threaded_step.py",
        "wall_lists.py",
        "walls.py",
    ),
    "fields": ("kernels.py",),
}
JIT_FLAGS = {"cache": True, "fastmath": False}


def source_stamp(directory: Path, names, extra: Path | None = None) -> bytes:
    """SHA-256 of the named files of ``directory`` (names and contents), and of ``extra``."""
    digest = hashlib.sha256()
    for name in names:
        digest.update(name.encode())
        digest.update((directory / name).read_bytes())
    if extra is not None:
        digest.update(extra.read_bytes())
    return digest.digest()


@cache
def _cached_stamp(package: str, mtimes: tuple) -> bytes:
    return source_stamp(_ROOT / package, KERNEL_SOURCES[package], _THIS)


def package_stamp(package: str) -> bytes:
    """The cache stamp of one kernel package (recomputed when a file's modification time changes)."""
    directory = _ROOT / package
    names = KERNEL_SOURCES[package]
    mtimes = (*((directory / name).stat().st_mtime_ns for name in names), _THIS.stat().st_mtime_ns)
    return _cached_stamp(package, mtimes)


def kernel_package(py_file) -> str | None:
    """The kernel package a source file belongs to (its directory under granjump/), or None."""
    try:
        path = Path(py_file).resolve()
    except (OSError, TypeError):
        return None
    if path.parent.parent != _ROOT or path.parent.name not in KERNEL_SOURCES:
        return None
    return path.parent.name


class _PackageUserDirLocator(caching.UserProvidedCacheLocator):
    """NUMBA_CACHE_DIR, stamped with the function's whole kernel package."""

    def get_source_stamp(self):
        return package_stamp(kernel_package(self._py_file))

    @classmethod
    def from_function(cls, py_func, py_file):
        return super().from_function(py_func, py_file) if kernel_package(py_file) else None


class _PackageInTreeLocator(caching.InTreeCacheLocator):
    """__pycache__, stamped with the function's whole kernel package."""

    def get_source_stamp(self):
        return package_stamp(kernel_package(self._py_file))

    @classmethod
    def from_function(cls, py_func, py_file):
        return super().from_function(py_func, py_file) if kernel_package(py_file) else None


for _locator in (_PackageInTreeLocator, _PackageUserDirLocator):
    if _locator not in caching.CacheImpl._locator_classes:
        caching.CacheImpl._locator_classes.insert(0, _locator)


def njit(*args, **kwargs):
    """``numba.njit`` with the project's flags (keywords given here win)."""
    flags = {**JIT_FLAGS, **kwargs}
    if args and callable(args[0]):
        return _numba_njit(**flags)(args[0])
    return _numba_njit(*args, **flags)
