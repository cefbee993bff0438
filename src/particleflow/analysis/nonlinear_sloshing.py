"""Weakly non-linear potential-flow sloshing of a 2-D rectangular tank in surge: the high-order
spectral (HOS) method of Dommermuth & Yue (1987) and West et al. (1987) in the tank's cosine
modes (docs/theory.md, "The non-linear reference: a high-order spectral solution").

The same tank, frame and motion as :mod:`particleflow.analysis.linear_sloshing` (x in [0, L]
from the left wall, z up from the bottom, still depth d, X(t) = A (1 - cos omega t)), without
the linearisation: the free surface eta(x, t) and the potential on it, phi_s(x, t) =
phi(x, d + eta, t), follow Zakharov's form of the exact surface conditions,

    eta_t   = -eta_x phi_s,x + (1 + eta_x^2) W
    phi_s,t = -g eta - (x - L/2) X'' - phi_s,x^2 / 2 + (1 + eta_x^2) W^2 / 2

with W = phi_z on the surface. W is found by expanding phi = phi^(1) + ... + phi^(M) in the
wave slope, each phi^(m) a sum of the modes cos(k_n x) cosh(k_n z) / cosh(k_n d), k_n = n pi /
L (which meet the walls' and the bottom's conditions exactly), and the surface condition in a
Taylor series about z = d:

    phi^(1)(x, d) = phi_s,   phi^(m)(x, d) = -sum_{l=1}^{m-1} eta^l / l! d^l phi^(m-l) / dz^l

    W = sum_{m=1}^{M} sum_{l=0}^{M-m} eta^l / l! d^(l+1) phi^(m) / dz^(l+1)   at z = d

Every product is kept to order M and no further (West et al.'s consistent ordering): the
error is O((k eta)^(M+1)), and M = 1 is the linear solution. Products are formed on twice as
many points as modes and projected back (no aliasing of quadratic terms). The wall pressure
follows from Bernoulli's equation in the tank frame, p / rho = -phi_t - |grad phi|^2 / 2 -
g (z - d) - (x - L/2) X'', its phi_t by central differences of the probe's potential in time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .linear_sloshing import GRAVITY


def _depth_ratio(k, z, depth):
    """cosh(k z) / cosh(k d) and sinh(k z) / cosh(k d), without overflow at large k d."""
    scale = 1.0 + np.exp(-2.0 * k * depth)
    grow, decay = np.exp(k * (z - depth)), np.exp(-k * (z + depth))
    return (grow + decay) / scale, (grow - decay) / scale


class _Modes:
    """The cosine modes on a grid of ``points`` cell centres (a DCT-II grid, on which the
    first ``points`` cosines are orthogonal): grid values to mode amplitudes and back."""

    def __init__(self, width, depth, modes, points):
        self.k = np.arange(modes) * np.pi / width
        self.x = (np.arange(points) + 0.5) * width / points
        phase = np.outer(self.x, self.k)
        self.values = np.cos(phase)  # (points, modes): amplitudes to grid values
        self.slopes = -self.k * np.sin(phase)  # amplitudes to d/dx on the grid
        weights = np.full(modes, 2.0 / points)
        weights[0] = 1.0 / points
        self.project = (self.values * weights).T  # grid values to amplitudes, exact
        self.tanh = np.tanh(self.k * depth)

    def vertical(self, amplitudes, order):
        """d^order phi / dz^order at z = d on the grid, for the potential of ``amplitudes``."""
        factor = self.k**order * (self.tanh if order % 2 else 1.0)
        return self.values @ (amplitudes * factor)


@dataclass(frozen=True)
class NonlinearSolution:
    """A HOS run's series by time: ``elevation`` (m, one column per gauge), ``pressure`` (Pa,
    p - rho g (d - z), one column per probe), ``volume`` (m^2 a metre of tank above the still
    level: zero to round-off, as mass is conserved) and ``energy`` (J a metre of tank, kinetic
    rho/2 int phi_s eta_t dx and potential rho g/2 int eta^2 dx: constant without forcing)."""

    time: np.ndarray
    elevation: np.ndarray
    pressure: np.ndarray
    volume: np.ndarray
    energy: np.ndarray


def _rates(state, modes, order, acceleration, width, gravity):
    """d/dt of (eta's, phi_s's amplitudes), and the potential's amplitudes (all orders)."""
    n = state.size // 2
    eta_amp, phis_amp = state[:n], state[n:]
    eta = modes.values @ eta_amp
    eta_x, phis_x = modes.slopes @ eta_amp, modes.slopes @ phis_amp
    powers = [np.ones_like(eta)] + [eta**l / math.factorial(l) for l in range(1, order)]
    orders = [phis_amp]
    for m in range(2, order + 1):
        surface = -sum(powers[l] * modes.vertical(orders[m - l - 1], l) for l in range(1, m))
        orders.append(modes.project @ surface)
    # W by order, W^(q) = sum_{l+m=q} eta^l / l! d^(l+1) phi^(m) / dz^(l+1), and every product
    # kept to order M (West et al. 1987): M = 1 is the linear solution
    w = [sum(powers[l] * modes.vertical(orders[q - l - 1], l + 1) for l in range(q))
         for q in range(1, order + 1)]

    def up_to(limit, terms):
        return sum(terms[:max(limit, 0)], np.zeros_like(eta))

    def squares(limit):
        return sum((w[i] * w[j] for i in range(order) for j in range(order)
                    if i + j + 2 <= limit), np.zeros_like(eta))

    eta_x2 = eta_x**2
    eta_t = up_to(order, w) + eta_x2 * up_to(order - 2, w)
    phis_t = -gravity * eta - (modes.x - 0.5 * width) * acceleration
    if order >= 2:
        eta_t -= eta_x * phis_x
        phis_t += -0.5 * phis_x**2 + 0.5 * squares(order) + 0.5 * eta_x2 * squares(order - 2)
    return np.concatenate([modes.project @ eta_t, modes.project @ phis_t]), sum(orders)


def simulate(width, depth, amplitude, omega, end, gauges=(), probes=(), dt=5e-4, modes=128,
             order=3, density=1000.0, gravity=GRAVITY, initial_elevation=None
             ) -> NonlinearSolution:
    """Surge X(t) = A (1 - cos omega t) from still water to ``end`` (s), by fourth-order
    Runge-Kutta at ``dt``. ``gauges``: x (m) of the elevation series; ``probes``: (x, z) of
    the pressure series (points below the surface); ``modes`` cosines (k up to modes pi / L);
    expansion order ``order`` (1: the linear solution). The surface starts flat, or at
    ``initial_elevation(x)`` (m; at rest, for free oscillations with A = 0)."""
    if width <= 0.0 or depth <= 0.0 or dt <= 0.0 or end <= 0.0:
        raise ValueError("width, depth, dt and end must be positive")
    if modes < 2 or order < 1:
        raise ValueError("modes must be at least 2 and order at least 1")
    grid = _Modes(width, depth, modes, 2 * modes)
    steps = int(round(end / dt))
    time = np.arange(steps + 1) * dt
    gauges = np.asarray(gauges, dtype=np.float64).reshape(-1)
    probes = np.asarray(probes, dtype=np.float64).reshape(-1, 2)
    gauge_modes = np.cos(np.outer(gauges, grid.k))
    cosh_ratio, sinh_ratio = _depth_ratio(grid.k, probes[:, 1:2], depth)
    across = np.cos(np.outer(probes[:, 0], grid.k))
    probe_potential = across * cosh_ratio  # amplitudes to phi at the probes
    probe_dz = across * grid.k * sinh_ratio  # amplitudes to phi_z
    probe_dx = -np.sin(np.outer(probes[:, 0], grid.k)) * grid.k * cosh_ratio

    def forcing(t):
        return amplitude * omega**2 * np.cos(omega * t)

    def rates(t, y):
        return _rates(y, grid, order, forcing(t), width, gravity)

    state = np.zeros(2 * modes)
    if initial_elevation is not None:
        state[:modes] = grid.project @ np.asarray(initial_elevation(grid.x), dtype=np.float64)
    elevation = np.empty((steps + 1, gauges.size))
    phi = np.empty((steps + 1, len(probes)))
    kinetic = np.empty((steps + 1, len(probes)))
    volume = np.empty(steps + 1)
    energy = np.empty(steps + 1)
    cell = width / grid.x.size

    def record(step, y):
        """The series at ``step`` from state ``y``; returns d/dt y there (the next step's k1)."""
        change, potential = rates(time[step], y)
        eta, eta_t = grid.values @ y[:modes], grid.values @ change[:modes]
        energy[step] = 0.5 * density * cell * (np.dot(grid.values @ y[modes:], eta_t)
                                               + gravity * np.dot(eta, eta))
        elevation[step] = gauge_modes @ y[:modes]
        phi[step] = probe_potential @ potential
        if order >= 2:
            kinetic[step] = 0.5 * ((probe_dx @ potential)**2 + (probe_dz @ potential)**2)
        else:
            kinetic[step] = 0.0
        volume[step] = y[0] * width
        return change

    k1 = record(0, state)
    for step in range(steps):
        t = time[step]
        k2, _ = rates(t + 0.5 * dt, state + 0.5 * dt * k1)
        k3, _ = rates(t + 0.5 * dt, state + 0.5 * dt * k2)
        k4, _ = rates(t + dt, state + dt * k3)
        state = state + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.all(np.isfinite(state)):
            raise FloatingPointError(f"the HOS solution diverged at t = {time[step + 1]:.4f} s")
        k1 = record(step + 1, state)
    phi_t = np.gradient(phi, dt, axis=0, edge_order=2)
    lever = (probes[:, 0] - 0.5 * width)[None, :]
    pressure = -density * (phi_t + kinetic + lever * forcing(time)[:, None])
    return NonlinearSolution(time, elevation, pressure, volume, energy)
