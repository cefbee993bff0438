"""Stiffness of a compressed particle lattice under eq. 4's pressure pair forces, per weight.

    python tools/pressure_pair_stiffness.py

Prints the most negative eigenvalue of the lattice stiffness K over the Brillouin zone (see
particleflow.analysis.lattice_stiffness) for the pair weight of every registered kernel (eq. 4
as the paper writes it) and of the `wendland-pair` gradient, at several radii.
"""

from __future__ import annotations

from particleflow.analysis.lattice_stiffness import softest_mode
from particleflow.registry import default_registry
from particleflow.models.gradient.wendland_pair import pair_weight_on_arrays


def main() -> None:
    registry = default_registry()
    weights = [(name, registry.create("kernel", {"type": name})) for name in registry.names("kernel")]
    weights.append(("wendland-pair gradient", pair_weight_on_arrays))
    print(f"{'pair weight':<24}{'re/l0':>6}{'min eigenvalue of K':>22}{'at k l0':>18}")
    for name, weight in weights:
        for re in (1.6, 2.1, 2.5, 3.1, 4.0):
            worst, (kx, ky) = softest_mode(weight, re)
            print(f"{name:<24}{re:>6.1f}{worst:>22.3f}{f'({kx:.2f}, {ky:.2f})':>18}")


if __name__ == "__main__":
    main()
