"""The compiled velocity and position updates (scheme/updates.py) are numpy's masked
expressions to the bit, and the correction reports a non-finite result."""

from __future__ import annotations

import numpy as np

from particleflow.scheme.updates import correction_update, explicit_update


def _arrays(seed: int = 3, n: int = 40):
    rng = np.random.default_rng(seed)
    return (rng.normal(size=(n, 2)), rng.normal(size=(n, 2)), rng.normal(size=(n, 2)) * 1e3,
            rng.random(n) < 0.7)


def test_the_explicit_update_is_numpys_to_the_bit():
    position, velocity, viscous, fluid = _arrays()
    dt, nu, gravity = 1e-4, 1.01e-6, np.array([0.0, -9.81])
    want_velocity, want_position = velocity.copy(), position.copy()
    want_velocity[fluid] += dt * (nu * viscous[fluid] + gravity)
    want_position[fluid] += dt * want_velocity[fluid]
    explicit_update(position, velocity, viscous, fluid, dt, nu, gravity)
    assert np.array_equal(velocity, want_velocity)
    assert np.array_equal(position, want_position)


def test_the_correction_update_is_numpys_to_the_bit_and_reports_non_finite_values():
    position, velocity, gradient, fluid = _arrays(seed=4)
    dt, density = 1e-4, 1000.0
    want_velocity, want_position = velocity.copy(), position.copy()
    change = -dt / density * gradient[fluid]
    want_velocity[fluid] += change
    want_position[fluid] += dt * change
    assert correction_update(position, velocity, gradient, fluid, dt, density)
    assert np.array_equal(velocity, want_velocity)
    assert np.array_equal(position, want_position)
    position, velocity, gradient, fluid = _arrays(seed=4)
    gradient[np.flatnonzero(~fluid)[0], 0] = np.nan  # not a fluid row: neither read nor moved
    assert correction_update(position, velocity, gradient, fluid, dt, density)
    gradient[np.flatnonzero(fluid)[0], 1] = np.inf
    assert not correction_update(position, velocity, gradient, fluid, dt, density)
