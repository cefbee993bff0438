"""The lattice-stiffness argument behind the `wendland-pair` gradient (docs/validation.md).

Eq. 4 with the number-density kernel as pair weight makes a compressed square lattice buckle
(a negative eigenvalue of its stiffness K); the `wendland-pair` weight does not, at the default
gradient radius of 2.1 l0.
"""

from __future__ import annotations

import numpy as np

from particleflow.analysis.lattice_stiffness import softest_mode
from particleflow.models.gradient.wendland_pair import pair_weight_on_arrays

from particleflow.testing import component


def test_eq4_with_the_paper_kernel_has_a_buckling_mode_at_the_zig_zag():
    worst, (kx, ky) = softest_mode(component("kernel", "nonsingular"), 2.1, samples=9)
    assert worst < -0.5
    assert {round(kx, 2), round(ky, 2)} == {0.0, 3.14}


def test_the_wendland_pair_weight_leaves_the_lattice_250_times_stiffer():
    paper, _ = softest_mode(component("kernel", "nonsingular"), 2.1, samples=41)
    ours, _ = softest_mode(pair_weight_on_arrays, 2.1, samples=41)
    assert ours > -0.01
    assert abs(ours) * 250 < abs(paper)


def test_the_wendland_pair_weight_is_minus_r_dW_dr_beyond_its_peak_and_flat_inside():
    re = 1.0
    q = np.linspace(0.0, 1.2, 241)
    w = pair_weight_on_arrays(q, re)
    wendland = lambda x: (1 - x) ** 4 * (1 + 4 * x)
    outer = (q >= 0.4) & (q < 1.0)
    h = 1e-6
    slope = (wendland(q[outer] + h) - wendland(q[outer] - h)) / (2 * h)
    assert np.allclose(w[outer], -q[outer] * slope, rtol=1e-6, atol=1e-9)
    assert np.allclose(w[q < 0.4], w[np.argmin(np.abs(q - 0.4))])
    assert np.all(w[q >= 1.0] == 0.0)
    assert np.all(np.diff(w) <= 1e-12)  # so the pair force w/r grows as a pair closes in


def test_the_quintic_pair_weight_keeps_the_compressed_lattice_stable_in_every_mode():
    from particleflow.analysis.lattice_stiffness import lattice_weight_sum, shear_moduli
    from particleflow.models.gradient.quintic_pair import pair_weight_on_arrays as quintic
    for re in (2.6, 2.7, 2.8):
        worst, _ = softest_mode(quintic, re, samples=21)
        assert worst > -1e-9 * lattice_weight_sum(quintic, re)
    # at 2.8 l0 both long-wave shear stiffnesses are small and positive (a near-fluid lattice),
    # where Wendland C2 at its default 2.1 l0 shears out along the diagonal
    axis, diagonal = shear_moduli(quintic, 2.8)
    assert 0.0 < axis < 0.002 and 0.0 < diagonal < 0.002
    assert shear_moduli(pair_weight_on_arrays, 2.1)[1] < -0.005
    # and outside its window it is not stable: the choice of radius matters
    assert softest_mode(quintic, 2.3, samples=21)[0] < 0.0


def test_the_quintic_pair_weight_is_minus_r_dW_dr_beyond_its_peak_and_flat_inside():
    from particleflow.models.gradient.quintic_pair import PEAK
    from particleflow.models.gradient.quintic_pair import pair_weight_on_arrays as quintic
    q = np.linspace(0.0, 1.2, 241)
    w = quintic(q, 1.0)

    def spline(x):
        s = 3 * x
        return sum(c * np.maximum(a - s, 0.0) ** 5 for a, c in ((3, 1), (2, -6), (1, 15)))

    outer = (q >= PEAK) & (q < 1.0)
    h = 1e-6
    slope = (spline(q[outer] + h) - spline(q[outer] - h)) / (2 * h)
    assert np.allclose(w[outer], -q[outer] * slope, rtol=1e-6, atol=1e-6)
    assert np.allclose(w[q < PEAK], quintic(PEAK, 1.0))
    assert np.all(w[q >= 1.0] == 0.0)
    assert np.all(np.diff(w) <= 1e-9)


def test_a_particle_wall_pulls_a_sliding_column_back_with_a_force_proportional_to_pressure():
    """docs/validation.md, "What it is": eq. 4's fluid-wall pairs at one uniform pressure give
    the column next to the wall a force along the wall, periodic in its slide against the
    wall's rows (zero level with them and half a spacing off, odd about both) and restoring:
    the gradient leans the way the column slid, the force -grad P / rho back."""
    from particleflow.analysis.lattice_stiffness import wall_corrugation
    from particleflow.models.gradient.quintic_pair import pair_weight_on_arrays as quintic

    level, half = wall_corrugation(quintic, 2.8, 0.0), wall_corrugation(quintic, 2.8, 0.5)
    assert abs(level).max() < 1e-12 and abs(half[1]) < 1e-12
    along = [wall_corrugation(quintic, 2.8, s)[1] for s in (0.1, 0.25, 0.4, 0.6, 0.75, 0.9)]
    assert all(a > 1e-4 for a in along[:3]) and np.allclose(along[3:], [-a for a in along[2::-1]])
    # at P1's hydrostatic 1.84 kPa and l0 = 4 mm the largest pull, P / (rho l0) times the peak,
    # is 0.12 m/s^2: above the gentle forcing's 0.07 m/s^2 along the wall there
    assert 0.10 < 1840.0 / 1000.0 / 0.004 * max(along) < 0.14


def test_the_columns_beside_hold_a_sliding_column_as_the_walls_rows_do():
    from particleflow.analysis.lattice_stiffness import column_stiffness
    from particleflow.models.gradient.quintic_pair import pair_weight_on_arrays as quintic

    fluid, wall = column_stiffness(quintic, 2.8)
    assert fluid > 0.1 and wall > 0.1 and abs(fluid - wall) < 1e-9
