"""Linear potential-flow sloshing of a 2-D rectangular tank in surge (docs/theory.md, "Forced
sloshing below resonance: the linear solution").

Tank frame: x in [0, L] from the left wall, z up from the bottom, still depth d. The tank's
displacement X(t) = A (1 - cos omega t) (the ``harmonic`` motion: at rest at t = 0). The
sloshing potential is phi = sum_n R_n(t) cos(k_n x) cosh(k_n z) / cosh(k_n d), k_n = n pi / L,
with R_n'' + omega_n^2 R_n = -c_n X''' (the time derivative of the dynamic surface condition
phi_t + g eta + x X'' = 0, with eta_t = phi_z), c_n = 2 ((-1)^n - 1) / (L k_n^2) (the cosine
series of x), omega_n^2 = g k_n tanh(k_n d); still and flat at t = 0: R_n(0) = 0 and
R_n'(0) = -c_n X''(0). Then

    eta(x, t)   = -(1/g) [sum_n R_n' cos(k_n x) + (x - L/2) X'']
    p - rho g (d - z) = -rho [sum_n R_n' cos(k_n x) cosh(k_n z)/cosh(k_n d) + (x - L/2) X'']
"""

from __future__ import annotations

import numpy as np

GRAVITY = 9.81


def _modes(width: float, depth: float, modes: int, gravity: float):
    n = np.arange(1, 2 * modes, 2, dtype=np.float64)  # odd modes: even ones are not forced
    k = n * np.pi / width
    omega_n = np.sqrt(gravity * k * np.tanh(k * depth))
    c = 2.0 * (np.cos(n * np.pi) - 1.0) / (width * k * k)
    return k, omega_n, c


def modal_rates(t, width, depth, amplitude, omega, modes=200, gravity=GRAVITY):
    """R_n'(t) (rows: times, columns: odd modes) and X''(t), for the harmonic surge."""
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))[:, None]
    k, omega_n, c = _modes(width, depth, modes, gravity)
    forcing = amplitude * omega**2
    # R_n = c_n F (w sin w t - w_n sin w_n t) / (w_n^2 - w^2), F = A w^2
    rate = c * forcing * (omega**2 * np.cos(omega * t) - omega_n**2 * np.cos(omega_n * t)) \
        / (omega_n**2 - omega**2)
    return rate, forcing * np.cos(omega * t[:, 0]), k, c


def surface_elevation(x, t, width, depth, amplitude, omega, modes=200, gravity=GRAVITY):
    """eta(x, t) above the still level, m."""
    # the series of x - L/2 summed exactly: it converges slowly (1/n^2) next to the walls
    rate, acceleration, k, c = modal_rates(t, width, depth, amplitude, omega, modes, gravity)
    return -((rate * np.cos(k * x)).sum(axis=1) + (x - 0.5 * width) * acceleration) / gravity


def dynamic_pressure(x, z, t, width, depth, amplitude, omega, density=1000.0, modes=200,
                     gravity=GRAVITY):
    """p - rho g (d - z) at (x, z) in the tank frame, Pa."""
    rate, acceleration, k, c = modal_rates(t, width, depth, amplitude, omega, modes, gravity)
    shape = np.cos(k * x) * np.cosh(k * z) / np.cosh(k * depth)
    return -density * ((rate * shape).sum(axis=1) + (x - 0.5 * width) * acceleration)


#: the comparison case (docs/validation.md, "Forced sloshing below resonance"): the paper's
#: tank, water 0.24 m deep (a whole number of rows at 20, 8 and 4 mm), A = 20 mm, omega = omega_1/2
WIDTH, DEPTH, AMPLITUDE = 0.8, 0.24, 0.02


def forced_overrides(spacing: float, dt: float, end: float, amplitude: float,
                     omega: float) -> list[str]:
    """``--set`` overrides of examples/sloshing_coarse.toml that make the comparison case."""
    # the roof (never reached at this amplitude) at a whole number of spacings below 0.5 m
    height = np.floor(0.5 / spacing + 1e-9) * spacing
    return [f"case.spacing={spacing}", f"geometry.tank.height={height:.6g}",
            f"geometry.tank.fill_depth={DEPTH}", f"time.dt={dt}", f"time.end={end}",
            f"motion.omega={omega}", f"motion.amplitude={amplitude}"]


def response_errors(time, response, theory, ends) -> list[float]:
    """max |response - theory| over 0 < t <= end for each of ``ends`` (s), as a fraction of the
    theory's largest magnitude over that window.

    The sample at t = 0 is left out: a run's record there is its initial state, before the
    forcing's acceleration X''(0) = A omega^2 has acted, while the theory at t = 0 is the instant
    after (the impulsive pressure -rho [(x - L/2) X''(0) + ...] of an incompressible fluid set
    in motion: -24 Pa at P1, 44 % of the theory's largest value until 0.5 s). From the first
    step on the two are the same instant's pressure (measured: 23.8 against 24.2 Pa at P1)."""
    errors = []
    for end in ends:
        window = (time > 0.0) & (time <= end + 1e-12)
        scale = float(np.abs(theory[window]).max()) or 1.0
        errors.append(float(np.abs(response[window] - theory[window]).max()) / scale)
    return errors
