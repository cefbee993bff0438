"""The non-linear potential-flow reference (analysis/nonlinear_sloshing.py) that docs/validation.md
sets the forced runs against: at order 1 it is the linear modal solution; at orders 2 and 3 a
free oscillation keeps its energy and its volume (a wrong sign in any of Zakharov's products
breaks the energy by 1e-3 to 6e-2 in this test, measured); the forced response's departure from
linear scales with the square of the amplitude; and it is converged in order and modes."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.analysis import linear_sloshing as linear
from particleflow.analysis.nonlinear_sloshing import simulate
from particleflow.analysis.sloshing_frequency import linear_frequency

WIDTH, DEPTH = linear.WIDTH, linear.DEPTH
OMEGA = 0.5 * linear_frequency(WIDTH, DEPTH)
PROBES = [(WIDTH, 0.0525), (WIDTH, 0.115)]
GAUGE = 0.796


def _forced(amplitude, order=3, modes=48, end=1.2):
    return simulate(WIDTH, DEPTH, amplitude, OMEGA, end, gauges=[GAUGE], probes=PROBES,
                    modes=modes, order=order, dt=1e-3)


def test_order_one_is_the_linear_modal_solution():
    solution = _forced(0.02, order=1, modes=64, end=0.8)
    t = solution.time
    for column, (x, z) in enumerate(PROBES):
        theory = linear.dynamic_pressure(x, z, t, WIDTH, DEPTH, 0.02, OMEGA)
        assert np.abs(solution.pressure[1:, column] - theory[1:]).max() \
            < 1e-3 * np.abs(theory).max()
    eta = linear.surface_elevation(GAUGE, t, WIDTH, DEPTH, 0.02, OMEGA)
    # 64 modes against the theory's 200 odd ones: the gauge 4 mm from the wall differs most
    assert np.abs(solution.elevation[:, 0] - eta).max() < 5e-3 * np.abs(eta).max()


@pytest.mark.parametrize("order", [2, 3])
def test_a_free_oscillation_keeps_its_energy_and_volume(order):
    def first_mode(x):
        return 0.02 * np.cos(np.pi * x / WIDTH) + 0.005 * np.cos(3 * np.pi * x / WIDTH)

    solution = simulate(WIDTH, DEPTH, 0.0, OMEGA, 1.0, modes=32, order=order, dt=1e-3,
                        initial_elevation=first_mode)
    energy = solution.energy
    assert energy[0] > 0.5  # J a metre: rho g / 2 int eta^2 dx = 0.83 J
    assert (energy.max() - energy.min()) < 1e-9 * energy.mean()
    assert np.abs(solution.volume).max() < 1e-12


def test_the_departure_from_linear_grows_with_the_square_of_the_amplitude():
    full, half = _forced(0.02), _forced(0.01)
    nonlinear = full.pressure - 2.0 * half.pressure  # A^2 r2 / 2 + O(A^3)
    quarter = _forced(0.005)
    nonlinear_half = half.pressure - 2.0 * quarter.pressure
    largest, largest_half = np.abs(nonlinear).max(axis=0), np.abs(nonlinear_half).max(axis=0)
    assert np.all(largest > 0.3)  # Pa: the second order is there ...
    assert np.allclose(largest / largest_half, 4.0, rtol=0.15)  # ... and quadratic
    theory = linear.dynamic_pressure(*PROBES[0], full.time, WIDTH, DEPTH, 0.02, OMEGA)
    assert largest[0] < 0.05 * np.abs(theory).max()  # and small at this amplitude


def test_converged_in_order_and_modes():
    base = _forced(0.02)
    for other in (_forced(0.02, order=2), _forced(0.02, modes=96)):
        assert np.abs(other.pressure - base.pressure).max() < 0.1  # Pa, of about 100
        assert np.abs(other.elevation - base.elevation).max() < 1e-4  # m, of about 0.014


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="positive"):
        simulate(WIDTH, -DEPTH, 0.02, OMEGA, 1.0)
    with pytest.raises(ValueError, match="modes"):
        simulate(WIDTH, DEPTH, 0.02, OMEGA, 1.0, modes=1)
