"""The memory a scene will need and the memory the machine has, so a scene too large is
refused when its config is loaded, before anything is allocated."""

from __future__ import annotations

import os
from pathlib import Path

BYTES_PER_GRAIN = 4096
"""Memory a run needs per grain, an upper estimate. Measured (benchmarks/scale.py,
docs/performance.md, "Large collisions"): the state holds 0.6 KB per grain (12 float64
grain arrays, contact tables at 1.5 x max(initial contacts, grains), per-grain contact
lists, neighbour list, cell table), and a BCCA collision's peak resident size grows by
0.8 KB per grain at 2 x 131 072 grains (the state, the scene, what the set-up left; the copy
a chunk restarts from is in a temporary file there) and by up to 1.2 KB per grain at smaller
sizes (that copy, ~0.35 KB per grain, kept in memory below grainsim.restart.SPILL_BYTES); the
rest is room for the tables to double (denser scenes, compaction) and for the construction of
other aggregates."""


def _meminfo_available() -> int | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _cgroup_room() -> int | None:
    """What a cgroup v2 memory limit leaves (None without one)."""
    root = Path("/sys/fs/cgroup")
    try:
        limit = (root / "memory.max").read_text().strip()
        if limit == "max":
            return None
        return max(0, int(limit) - int((root / "memory.current").read_text().strip()))
    except (OSError, ValueError):
        return None


def available_memory() -> int | None:
    """Bytes this process can still allocate without swapping (Linux: MemAvailable, within any
    cgroup limit; elsewhere the free physical pages), or None when the system does not say."""
    known = [value for value in (_meminfo_available(), _cgroup_room()) if value is not None]
    if not known:
        try:
            known = [os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")]
        except (AttributeError, ValueError, OSError):
            return None
    return min(known)


def scene_bytes(n_grains: int) -> int:
    """The estimated memory of a run with ``n_grains`` grains (see BYTES_PER_GRAIN)."""
    return int(n_grains) * BYTES_PER_GRAIN


def size_text(nbytes: float) -> str:
    """'3.2 GB', '4.4 PB': a byte count for a message."""
    for unit, scale in (("PB", 1e15), ("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes / 1e3:.3g} kB"


def too_large(n_grains: int) -> str | None:
    """Why a scene of ``n_grains`` grains cannot run here, or None when it fits."""
    need = scene_bytes(n_grains)
    have = available_memory()
    if have is None or need <= have:
        return None
    return (
        f"{n_grains} grains would need about {size_text(need)} of memory "
        f"({BYTES_PER_GRAIN} bytes per grain); this machine has {size_text(have)} available"
    )
