"""The machine a run or a benchmark ran on, as recorded beside its costs.

A run's wall time and throughput are figures of the machine as much as of the code, and its
trajectory is bit-identical only on one machine: with the same code and seed, another CPU model
may follow another trajectory (docs/benchmarks.md). sim.nc and ``granjump bench`` therefore
name the CPU, the vector extensions that numpy's and the bundled BLAS's code paths are chosen by,
the C library (whose mathematical functions Python's ``math`` calls), and the versions of the
libraries that compute. Nothing here runs at import time.
"""

from __future__ import annotations

import functools
import os
import platform

#: Vector extensions reported, when the CPU lists them, in this order: numpy dispatches its
#: loops and OpenBLAS its kernels on them (AVX-512 paths of transcendental functions are not
#: those of AVX2, and need not agree in the last bit).
SIMD_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl", "avx512bw")
_CPUINFO = "/proc/cpuinfo"


def _cpuinfo_field(name: str) -> str | None:
    """The first ``name : value`` line's value in /proc/cpuinfo, or None (no such file or line)."""
    try:
        with open(_CPUINFO) as fh:
            for line in fh:
                key, sep, value = line.partition(":")
                if sep and key.strip() == name:
                    return value.strip()
    except OSError:
        return None
    return None


def cpu_name() -> str:
    """The CPU's model name (/proc/cpuinfo), else what :mod:`platform` says, else ``"unknown"``."""
    return _cpuinfo_field("model name") or platform.processor() or "unknown"


def cpu_simd() -> str:
    """The :data:`SIMD_FLAGS` the CPU has, space-separated (``"unknown"`` without /proc/cpuinfo)."""
    flags = _cpuinfo_field("flags")
    if flags is None:
        return "unknown"
    present = set(flags.split())
    return " ".join(flag for flag in SIMD_FLAGS if flag in present)


def libc() -> str:
    """The C library Python runs on, e.g. ``"glibc 2.36"`` (``"unknown"`` if it cannot tell)."""
    name, version = platform.libc_ver()
    return f"{name} {version}" if name else "unknown"


@functools.cache
def machine_attrs() -> dict[str, str | int]:
    """The machine and the computing libraries, as file attributes (keys :data:`MACHINE_ATTRIBUTES`)."""
    import numba
    import numpy

    values = {
        "host_cpu": cpu_name(),
        "host_cpu_simd": cpu_simd(),
        "host_cpu_count": os.cpu_count() or 0,
        "host_libc": libc(),
        "python_version": platform.python_version(),
        "numpy_version": numpy.__version__,
        "numba_version": numba.__version__,
    }
    assert values.keys() == MACHINE_ATTRIBUTES.keys()
    return values


#: name -> (unit, meaning) of :func:`machine_attrs`' attributes.
MACHINE_ATTRIBUTES = {
    "host_cpu": ("", "CPU model of the machine that ran it (/proc/cpuinfo)"),
    "host_cpu_simd": ("", f"the vector extensions among {' '.join(SIMD_FLAGS)} that CPU has"),
    "host_cpu_count": ("1", "its logical CPUs"),
    "host_libc": ("", "its C library"),
    "python_version": ("", "Python's version"),
    "numpy_version": ("", "numpy's version"),
    "numba_version": ("", "Numba's version"),
}
