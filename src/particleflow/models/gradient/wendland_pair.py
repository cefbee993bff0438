"""Eq. 4's momentum-conserving pair form with a weight that keeps a compressed lattice stable.

Eq. 4 pushes every pair apart with a force proportional to (P_i + P_j) w(r)/r. Under pressure
such a lattice buckles when w is the number-density kernel (eq. 3 or Koshizuka's): the zig-zag
mode k l0 = (0, pi) has negative stiffness, is divergence-free and leaves n nearly unchanged, so
neither the projection nor the density term sees it, and still water goes noisy within 0.1 s
(docs/validation.md, "Still water: the paper's models are unstable"). With w(r) = -r dW/dr of
Wendland's C2 function W the pair force is exactly SPH's symmetric pressure force with a
Wendland kernel, which is stable under compression (Dehnen & Aly 2012), and the softest mode at
re = 2.1 l0 has a stiffness 250 times smaller in size (`python tools/pressure_pair_stiffness.py`).
-r dW/dr vanishes at r = 0, so two particles closing in would stop repelling (clumps of ten
formed in a tilted release); the weight is therefore held at its peak value inside q = 0.4,
which at re = 2.1 l0 lies below the lattice spacing and leaves the lattice stiffness unchanged.

Only the gradient changes: the number density, the free-surface test, the divergence and the
Laplacian keep the simulation's kernel. The operator stays exact for linear fields on a regular
lattice because n0 is taken with the same weight (``OwnWeightGradient``).
"""

import numba as nb
import numpy as np

from .momentum_conserving import OwnWeightGradient, weight_on_arrays


@nb.njit(cache=True, inline="always")
def wendland_pair_weight(r, re):
    """w(r) = -r dW/dr = 20 q^2 (1 - q)^3, q = r/re < 1, for W = (1 - q)^4 (1 + 4 q), held at
    its peak value for q < 2/5 so that the pair force w/r keeps growing as two particles close in."""
    if r >= re:
        return 0.0
    q = max(r / re, 0.4)
    return 20.0 * q * q * (1.0 - q) ** 3


#: the weight on arrays of distances, for lattice sums (n0, stiffness)
pair_weight_on_arrays = weight_on_arrays(wendland_pair_weight)


class WendlandPairGradient(OwnWeightGradient):
    """Eq. 4 with the weight -r W'(r) of Wendland C2 (SPH's pressure force); see the module."""

    name = "wendland-pair"
    reference = ("paper eq. 4 with the weight of Wendland C2 SPH (Wendland 1995; stability: "
                 "Dehnen & Aly, MNRAS 425 (2012) 1068); docs/validation.md")
    own_weight = staticmethod(wendland_pair_weight)
