"""The kernel cache stamp covers every module whose code ends up inside a compiled kernel."""

import re
from pathlib import Path

from granjump.dem.jit import KERNEL_SOURCES

PACKAGE = Path(__file__).resolve().parents[2] / "granjump" / "dem"


def test_kernel_sources_are_complete():
    jitted = {p.name for p in PACKAGE.glob("*.py") if "@njit" in p.read_text()}
    assert jitted <= set(KERNEL_SOURCES)
    for name in jitted:
        imported = re.findall(r"^from granjump\.dem\.(\w+) import", (PACKAGE / name).read_text(), re.M)
        assert {f"{m}.py" for m in imported} <= set(KERNEL_SOURCES), name
