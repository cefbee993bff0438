"""Forced sloshing well below resonance against linear potential flow (docs/theory.md)."""

from __future__ import annotations

import numpy as np

from particleflow.analysis.linear_sloshing import (dynamic_pressure, forced_overrides,
                                                   response_errors, surface_elevation)
from particleflow.analysis.sloshing_frequency import linear_frequency
from particleflow.io.case_file import build_simulation, load_case
from particleflow.scheme.simulation import single_threaded_blas

from cases import EXAMPLES

L, D, A, RHO, G = 0.8, 0.24, 0.02, 1000.0, 9.81


def test_the_linear_solution_starts_flat_keeps_volume_and_meets_its_surface_condition():
    x = np.linspace(0.0, L, 401)
    omega = 0.5 * linear_frequency(L, D)
    # flat at t = 0, to the truncation of the modal series (200 odd modes)
    assert np.allclose([surface_elevation(xi, 0.0, L, D, A, omega)[0] for xi in x], 0.0,
                       atol=5e-4 * A)
    for t in (0.13, 0.37, 1.2):
        eta = np.array([surface_elevation(xi, t, L, D, A, omega)[0] for xi in x])
        assert abs(np.trapezoid(eta, x)) < 1e-4 * np.abs(eta).max() * L  # no volume made
        # at the still surface the dynamic pressure is rho g eta (the linearised p = 0 at eta)
        p = np.array([dynamic_pressure(xi, D, t, L, D, A, omega)[0] for xi in x[::40]])
        assert np.allclose(p, RHO * G * eta[::40], rtol=1e-9, atol=1e-9 * np.abs(p).max())


def test_the_linear_response_grows_towards_resonance():
    omega_1 = linear_frequency(L, D)
    t = np.linspace(0.0, 3.0, 3001)
    peaks = [np.abs(surface_elevation(L, t, L, D, A, r * omega_1)).max() for r in (0.3, 0.5, 0.8)]
    assert peaks[0] < peaks[1] < peaks[2]


def _run(amplitude, spacing=0.02, dt=1e-3):
    omega = 0.5 * linear_frequency(L, D)
    case = load_case(EXAMPLES / "sloshing_coarse.toml",
                     forced_overrides(spacing, dt, 1.5, amplitude, omega)
                     + ["output.progress_every=0"])
    sim = build_simulation(case)
    rows = []
    with single_threaded_blas():
        while not sim.finished:
            sim.step()
            rows.append([sim.state.time] + list(sim.probe_values))
    rows = np.array(rows)
    return rows[:, 0], {p.name: rows[:, k + 1] for k, p in enumerate(sim.probes)}, omega


def test_forced_sloshing_below_resonance_follows_linear_theory_at_20_mm():
    # the response is the forced run less the still one (the discretisation's own hydrostatic
    # offset and start-up cancel); at 20 mm (12 rows of water) single steps are noisy, so the
    # pressure is compared as 10 ms means. Measured: P1 error 0.30 of the theory's largest
    # value with the exact projection (0.72 with the paper's PPE), elevation 0.40
    t, forced, omega = _run(A)
    _, still, _ = _run(0.0)
    theory = dynamic_pressure(L, 0.0525, t, L, D, A, omega)
    response = np.convolve(forced["P1"] - still["P1"], np.ones(10) / 10, mode="same")
    assert np.abs(response - theory)[5:-5].max() < 0.4 * np.abs(theory).max()
    eta = surface_elevation(L - 0.01, t, L, D, A, omega)
    gauge = forced["right_surface"] - still["right_surface"]
    assert np.abs(gauge - eta).max() < 0.5 * np.abs(eta).max()


def test_response_errors_leave_out_the_initial_state_only():
    # the record at t = 0 is the state before the forcing acts; the theory's t = 0 is the
    # impulsive start's pressure, a different instant (analysis.linear_sloshing.response_errors)
    t = np.linspace(0.0, 1.0, 101)
    theory = dynamic_pressure(L, 0.0525, t, L, D, A, 0.5 * linear_frequency(L, D))
    response = theory.copy()
    response[0] = 0.0
    assert response_errors(t, response, theory, [0.5, 1.0]) == [0.0, 0.0]
    response[1] += 0.1 * np.abs(theory[t <= 0.5]).max()
    errors = response_errors(t, response, theory, [0.5, 1.0])
    assert abs(errors[0] - 0.1) < 1e-12 and 0.0 < errors[1] < errors[0]
