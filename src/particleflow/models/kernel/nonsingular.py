"""The non-singular kernel of MLParticle-SJTU (paper eq. 3)."""

import numba as nb

from ...core.interfaces import Kernel


@nb.njit(cache=True, inline="always")
def nonsingular_weight(r, re):
    """W(r) = re / (0.85 r + 0.15 re) - 1 for 0 <= r < re, else 0 (paper eq. 3)."""
    if r >= re:
        return 0.0
    return re / (0.85 * r + 0.15 * re) - 1.0


class NonsingularKernel(Kernel):
    name = "nonsingular"
    reference = "Zhang & Wan (MLParticle-SJTU); paper eq. 3"
    weight = nonsingular_weight
