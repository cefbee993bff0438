"""The explicit and correction stages' updates of the fluid's velocity and position, compiled.

Written with numpy over the fluid rows, each update made several masked copies of the
(N, dim) arrays (3.7-4.5 ms a step at 4 mm, measured: docs/performance.md). These loops do
numpy's arithmetic in numpy's order, so their results are numpy's to the bit
(tests/test_updates.py).
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True)
def _explicit_update(position, velocity, viscous, fluid, dt, viscosity, gravity):
    for i in range(position.shape[0]):
        if fluid[i]:
            for d in range(position.shape[1]):
                velocity[i, d] += dt * (viscosity * viscous[i, d] + gravity[d])
                position[i, d] += dt * velocity[i, d]


def explicit_update(position, velocity, viscous, fluid, dt, viscosity, gravity) -> None:
    """u* = u + dt (nu lap u + g), then r* = r + dt u* for the fluid (eq. 2 without the
    pressure), in place."""
    _explicit_update(position, velocity, np.ascontiguousarray(viscous, dtype=np.float64),
                     np.ascontiguousarray(fluid, dtype=np.bool_), float(dt), float(viscosity),
                     np.ascontiguousarray(gravity, dtype=np.float64))


@nb.njit(cache=True)
def _correction_update(position, velocity, gradient, fluid, dt, factor):
    finite = True
    for i in range(position.shape[0]):
        if fluid[i]:
            for d in range(position.shape[1]):
                change = factor * gradient[i, d]
                velocity[i, d] += change
                position[i, d] += dt * change
                if not (np.isfinite(velocity[i, d]) and np.isfinite(position[i, d])):
                    finite = False
    return finite


def correction_update(position, velocity, gradient, fluid, dt, density) -> bool:
    """u = u* - dt/rho grad P, r = r* + dt (u - u*) for the fluid (eq. 4's correction), in
    place; False where a fluid position or velocity is not finite afterwards."""
    return bool(_correction_update(position, velocity,
                                   np.ascontiguousarray(gradient, dtype=np.float64),
                                   np.ascontiguousarray(fluid, dtype=np.bool_), float(dt),
                                   -float(dt) / float(density)))
