"""Eq. 4's momentum-conserving pair form with the weight of the quintic spline, whose
compressed square lattice is stable in every mode at re = 2.6-2.8 l0.

With w(r) = -r dW/dr the pair force (P_i + P_j) w/r^2 r_ij is SPH's symmetric pressure force,
and a lattice at pressure P has the stiffness P K(k), K the Hessian of sum_j W(r_j) over the
lattice (particleflow.analysis.lattice_stiffness). For Wendland's C2 (`wendland-pair`) the
softest mode at re = 2.1 l0 is a long diagonal shear wave of negative stiffness (-0.001 n0):
still water under its own weight shears out of the lattice within a second or two
(docs/theory.md). A stable lattice needs K >= 0 over the whole Brillouin zone and, for a fluid,
shear moduli near zero (they add an elastic restoring force the sloshing would feel). Of the
kernels scanned (Wendland C2/C4/C6, cubic, quintic, Gaussian; re from 2.0 to 3.6 l0,
``python tools/pressure_pair_stiffness.py --scan``) only C2 at 2.0 l0 and the quintic at
2.6-2.8 l0 have no negative mode; the quintic at 2.8 l0 has the smallest and most nearly
isotropic shear moduli (0.0009 / 0.0008 n0 on the axes / diagonals, against 0.0096 / 0.0175
for C2 at 2.0 l0). So its radius is 2.8 l0 unless a case sets ``[influence_radius] gradient``.

W(s) = (3 - s)^5 - 6 (2 - s)^5 + 15 (1 - s)^5 (each bracket taken where positive),
s = 3 r/re; w = -r dW/dr = s [5 (3 - s)^4 - 30 (2 - s)^4 + 75 (1 - s)^4]. As for
`wendland-pair`, w is held at its peak (q = r/re = 0.35031) closer in, so two particles closing
in keep repelling; at re >= 2.6 l0 that is inside the lattice spacing and changes no lattice
sum.
"""

import numba as nb
import numpy as np

from .momentum_conserving import OwnWeightGradient, weight_on_arrays

#: q = r/re of the weight's peak, below which it is held
PEAK = 0.3503062791911462


@nb.njit(cache=True, inline="always")
def quintic_pair_weight(r, re):
    """w(r) = -r dW/dr of the quintic spline with support re, held at its peak for q < PEAK."""
    if r >= re:
        return 0.0
    s = 3.0 * max(r / re, PEAK)
    value = 5.0 * (3.0 - s) ** 4
    if s < 2.0:
        value -= 30.0 * (2.0 - s) ** 4
    if s < 1.0:
        value += 75.0 * (1.0 - s) ** 4
    return s * value


#: the weight on arrays of distances, for lattice sums (n0, stiffness)
pair_weight_on_arrays = weight_on_arrays(quintic_pair_weight)


class QuinticPairGradient(OwnWeightGradient):
    """Eq. 4 with the weight -r W'(r) of the quintic spline (SPH's pressure force); see the
    module: a lattice under pressure stable in every mode at re = 2.6-2.8 l0."""

    name = "quintic-pair"
    radius = 2.8
    reference = ("paper eq. 4 with the weight of the quintic spline SPH kernel (Morris, Fox & "
                 "Zhu, J. Comput. Phys. 136 (1997) 214); lattice stability: docs/theory.md")
    own_weight = staticmethod(quintic_pair_weight)
