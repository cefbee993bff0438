"""Probes: what a run records at every step.

``pressure``: the pressure at a point, averaged over the pressure-carrying particles (fluid and
wall) within ``radius`` of it with the linear weight 1 - r/radius. The weights are symmetric in
the offset, so a pressure field that is linear in space is read exactly from a symmetric
neighbourhood; free-surface particles (P = 0) take part like any other. The point is given in the
tank frame at t = 0 and moves with the tank.

``elevation``: the height of the liquid at x (both in the tank frame): the top of the highest
fluid particle (its centre + l0/2) within half a window of x. At a wall this is the run-up;
a splash above the gauge counts, as it would for a wave probe wire.

``extent``: the largest coordinate of any fluid particle along an axis (e.g. the surge front of a
dam break).
"""

from __future__ import annotations

import numpy as np

from ..core.state import FLUID


class PressureProbe:
    kind = "pressure"

    def __init__(self, name: str, position, radius: float):
        self.name = name
        self.position = np.asarray(position, dtype=np.float64)
        self.radius = radius

    def point(self, simulation) -> np.ndarray:
        """Where the probe is now: its tank-frame point carried by the tank's motion."""
        here, _ = simulation.motion.rigid_transform(simulation.state.time, self.position[None, :])
        return here[0]

    def read(self, simulation) -> float:
        state = simulation.state
        distance = np.linalg.norm(state.position - self.point(simulation), axis=1)
        weight = np.where(simulation.carries & (distance < self.radius),
                          1.0 - distance / self.radius, 0.0)
        total = weight.sum()
        return float(weight @ state.pressure / total) if total > 0 else float("nan")


class ElevationProbe:
    kind = "elevation"

    def __init__(self, name: str, x: float, window: float, spacing: float):
        self.name = name
        self.x = x
        self.window = window
        self.spacing = spacing

    def read(self, simulation) -> float:
        state = simulation.state
        fluid = simulation.motion.to_tank_frame(state.time, state.position[simulation.fluid])
        near = np.abs(fluid[:, 0] - self.x) <= 0.5 * self.window
        return float(fluid[near, 1].max() + 0.5 * self.spacing) if near.any() else 0.0


class ExtentProbe:
    kind = "extent"

    def __init__(self, name: str, axis: int):
        self.name = name
        self.axis = axis

    def read(self, simulation) -> float:
        state = simulation.state
        return float(state.position[state.kind == FLUID, self.axis].max())
