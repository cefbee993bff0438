"""Stiffness of a compressed particle lattice under eq. 4's pressure pair forces, per weight.

    python tools/pressure_pair_stiffness.py           # every registered kernel and pair gradient
    python tools/pressure_pair_stiffness.py --scan    # SPH kernel shapes, re = 2.0 .. 3.6 l0

Prints the most negative eigenvalue of the lattice stiffness K over the Brillouin zone (see
particleflow.analysis.lattice_stiffness) and, with ``--scan``, K over the lattice's weight sum
n0 with the two long-wave shear stiffnesses (axis, diagonal), for the pair weight -r dW/dr of
several SPH kernels W. A weight is stable when no mode is negative; a fluid wants both shear
stiffnesses near zero.
"""

from __future__ import annotations

import argparse

import numpy as np

from particleflow.analysis.lattice_stiffness import lattice_weight_sum, shear_moduli, softest_mode
from particleflow.models.gradient.quintic_pair import pair_weight_on_arrays as quintic_pair
from particleflow.models.gradient.wendland_pair import pair_weight_on_arrays as wendland_pair
from particleflow.registry import default_registry


def _support(function):
    """-r dW/dr as a weight w(r, re) (r in spacings), zero beyond re."""
    def weight(r, re):
        q = np.asarray(r, dtype=float) / re
        return np.where(q < 1.0, function(np.minimum(q, 1.0)), 0.0)
    return weight


#: -q dW/dq of each kernel shape W(q), q = r/re (constants dropped: n0 takes the same weight)
SHAPES = {
    "wendland C2": _support(lambda q: 20 * q**2 * (1 - q)**3),
    "wendland C4": _support(lambda q: 56 * q**2 * (1 + 5 * q) * (1 - q)**5),
    "wendland C6": _support(lambda q: 22 * q**2 * (16 * q**2 + 7 * q + 1) * (1 - q)**7),
    "cubic spline": _support(lambda q: np.where(2 * q < 1, 12 * q**2 - 18 * q**3,
                                                1.5 * q * (2 - 2 * q)**2)),
    "quintic spline": _support(lambda q: 3 * q * (5 * np.maximum(3 - 3 * q, 0)**4
                                                  - 30 * np.maximum(2 - 3 * q, 0)**4
                                                  + 75 * np.maximum(1 - 3 * q, 0)**4)),
    "gaussian (3 sigma)": _support(lambda q: 18 * q**2 * np.exp(-9 * q**2)),
}


def registered() -> None:
    registry = default_registry()
    weights = [(name, registry.create("kernel", {"type": name})) for name in registry.names("kernel")]
    weights += [("wendland-pair gradient", wendland_pair), ("quintic-pair gradient", quintic_pair)]
    print(f"{'pair weight':<24}{'re/l0':>6}{'min eigenvalue of K':>22}{'at k l0':>18}")
    for name, weight in weights:
        for re in (1.6, 2.1, 2.5, 2.8, 3.1, 4.0):
            worst, (kx, ky) = softest_mode(weight, re)
            print(f"{name:<24}{re:>6.1f}{worst:>22.3f}{f'({kx:.2f}, {ky:.2f})':>18}")


def scan() -> None:
    print(f"{'kernel W':<20}{'re/l0':>6}{'min K / n0':>12}{'at k l0':>15}{'shear, axis':>13}"
          f"{'diagonal':>10}  stable")
    for name, weight in SHAPES.items():
        for re in np.arange(2.0, 3.65, 0.1):
            worst, (kx, ky) = softest_mode(weight, re, samples=61)
            axis, diagonal = shear_moduli(weight, re)
            print(f"{name:<20}{re:>6.1f}{worst / lattice_weight_sum(weight, re):>12.5f}"
                  f"{f'({kx:.2f}, {ky:.2f})':>15}{axis:>13.4f}{diagonal:>10.4f}  "
                  f"{'yes' if worst > -1e-9 else ''}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scan", action="store_true", help="scan SPH kernel shapes and radii")
    if parser.parse_args().scan:
        scan()
    else:
        registered()


if __name__ == "__main__":
    main()
