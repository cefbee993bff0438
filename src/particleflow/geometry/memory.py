"""How much memory a case will need, estimated from its geometry before any particle is made,
and the refusal of a case the machine cannot hold."""

from __future__ import annotations

import os

from ..core.errors import CaseError

#: memory of a run: a fixed part (Python, numba, the compiled loops) and a part per particle
#: (state, neighbour lists, PPE matrix, AMG hierarchy). Measured (peak RSS after 12 steps of
#: the coarse sloshing case at 8, 4 and 2 mm: 208, 227, 294 MB for 4,108, 14,380 and 53,524
#: particles): 1.7-1.9 kB a particle; 2.5 kB leaves room for disordered flows' longer lists
MEMORY_BASE_BYTES, MEMORY_PER_PARTICLE_BYTES = 250e6, 2.5e3


def particle_bound(values: dict, layers: int) -> int:
    """An upper bound on the particles of a case: its tank's lattice with the wall layers."""
    tank, spacing = values["geometry"]["tank"], values["case"]["spacing"]
    across = round(tank["width"] / spacing) + 2 * layers
    up = round(tank["height"] / spacing) + 2 * layers
    return int(across) * int(up)


def available_memory() -> float | None:
    """Bytes of memory available now (Linux and most Unix); None where it cannot be read."""
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES")) * float(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def memory_bytes(particles: int) -> float:
    """The estimated memory of a run of this many particles."""
    return MEMORY_BASE_BYTES + MEMORY_PER_PARTICLE_BYTES * particles


def memory_estimate(values: dict, layers: int) -> tuple[int, float]:
    """(particle bound, estimated bytes) of a case."""
    count = particle_bound(values, layers)
    return count, memory_bytes(count)


def check_memory(values: dict, layers: int) -> None:
    """Refuse a case whose estimate exceeds ``health.memory_fraction`` of the memory available
    (a 100 m x 100 m tank at 10 mm, 10^8 particles, allocated until the machine ran out)."""
    count, needed = memory_estimate(values, layers)
    available = available_memory()
    share = values["health"]["memory_fraction"]
    if available is not None and needed > share * available:
        raise CaseError("geometry.tank", f"up to {count:,} particles need about "
                                         f"{needed / 1e9:.3g} GB; {available / 1e9:.3g} GB is "
                                         f"available and health.memory_fraction = {share} "
                                         f"allows {share * available / 1e9:.3g} GB")
