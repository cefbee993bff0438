"""Checks after every step: non-finite values, particles that left the domain, a PPE that did
not converge, a time step above the CFL bound of the current velocities.

Non-finite values are hard (the state is lost); the PPE and CFL checks are soft: ``on_ppe``
and ``on_cfl`` choose between stopping (``"stop"``) and a warning (``"warn"``). Fluid that left
the domain (spray over an open tank's wall) is removed and counted (``on_escape = "remove"``,
the default, as long-established particle codes do) until more than ``escape_limit`` of the
fluid has gone, and then stops the run, as ``"stop"`` does at once: a scheme that loses its
water by the percent has failed. A stop raises :class:`SimulationError` with the step, the
time, the particles and the values; the runner then keeps the last good checkpoint and writes
the bad state for a look.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.errors import SimulationError
from ..core.params import Param

SHOWN = 5  # particles named in a diagnostic

#: the case file's ``[health]`` options for the checks below (their one definition)
HEALTH_PARAMS = {
    "courant": Param(0.2, "largest |u| dt / l0 of the fluid", low=0.0, low_open=True),
    "on_cfl": Param("warn", "a time step above the CFL bound: stop or warn", kind=str,
                    choices=("stop", "warn")),
    "ppe_residual": Param(1e-5, "largest relative residual of a converged PPE", low=0.0,
                          low_open=True),
    "on_ppe": Param("stop", "a PPE that did not converge: stop or warn", kind=str,
                    choices=("stop", "warn")),
    "domain_margin": Param(0.5, "fluid further outside the tank than this times its size has "
                                "left the domain", low=0.0, low_open=True),
    "on_escape": Param("remove", "fluid that left the domain: remove it and go on (up to "
                                 "escape_limit) or stop", kind=str, choices=("remove", "stop")),
    "escape_limit": Param(0.01, "largest share of the fluid that may leave before the run "
                                "stops", low=0.0, high=1.0),
}


def _particles(indices, position, values=None, unit="") -> str:
    shown = []
    for i in indices[:SHOWN]:
        where = ", ".join(f"{x:.4g}" for x in position[i])
        value = f": {values[i]:.4g} {unit}".rstrip() if values is not None else ""
        shown.append(f"#{i} at ({where}) m{value}")
    more = f" and {len(indices) - SHOWN} more" if len(indices) > SHOWN else ""
    return "; ".join(shown) + more


def _worst_rows(sim) -> str:
    """Where a PPE that did not converge is furthest from its equations: the particles of the
    rows with the largest residual |b - A x|."""
    system = sim.ppe_system
    if system is None:
        return ""
    matrix, rhs, solution, free = system
    residual = np.where(free, np.abs(rhs - matrix @ solution), 0.0)
    worst = np.argsort(residual)[::-1][:SHOWN]
    worst = worst[residual[worst] > 0.0]
    if not worst.size:
        return ""
    particles = sim.pressure_particles[worst]
    values = np.zeros(sim.state.count)
    values[particles] = residual[worst]
    return "; largest residuals at particles " + _particles(particles, sim.state.position,
                                                            values)


@dataclass
class Health:
    courant: float = HEALTH_PARAMS["courant"].default
    on_cfl: str = HEALTH_PARAMS["on_cfl"].default
    ppe_residual: float = HEALTH_PARAMS["ppe_residual"].default
    on_ppe: str = HEALTH_PARAMS["on_ppe"].default
    domain_margin: float = HEALTH_PARAMS["domain_margin"].default
    on_escape: str = HEALTH_PARAMS["on_escape"].default
    escape_limit: float = HEALTH_PARAMS["escape_limit"].default
    warnings: dict[str, int] = field(default_factory=lambda: {"cfl": 0, "ppe": 0, "escape": 0})

    @classmethod
    def from_case(cls, table: dict) -> "Health":
        """From the case's ``[health]`` table (its keys for other checks, such as the memory
        estimate made before the case is built, left out)."""
        import dataclasses

        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in table.items() if k in names})

    def check(self, sim) -> list[str]:
        """Raise on a hard failure or a soft one set to stop; return the warnings."""
        state, s = sim.state, sim.settings
        where = f"step {state.step} (t = {state.time:.6g} s)"
        fluid = sim.fluid
        for name in ("position", "velocity", "pressure"):
            values = getattr(state, name)
            bad = ~np.isfinite(values.reshape(state.count, -1)).all(axis=1)
            if bad.any():
                raise SimulationError(f"{where}: non-finite {name} at "
                                      f"{np.count_nonzero(bad)} particles, "
                                      f"#{np.flatnonzero(bad)[:SHOWN].tolist()}")
        found, warnings = [], []
        info = sim.solve_info  # read before escaped particles are removed: it names rows
        if info is not None and info.residual > self.ppe_residual:
            found.append(("ppe", f"{where}: the PPE did not converge: relative residual "
                                 f"{info.residual:.3g} after {info.iterations} iterations "
                                 f"(bound {self.ppe_residual:g}){_worst_rows(sim)}"))
        low, high = self._domain(state)
        outside = np.flatnonzero(fluid & ((state.position < low) | (state.position > high))
                                 .any(axis=1))
        if outside.size:
            box = " x ".join(f"[{a:.4g}, {b:.4g}]" for a, b in zip(low, high))
            message = (f"{where}: {outside.size} fluid particles left the domain {box} m: "
                       f"{_particles(outside, state.position)}")
            gone = sim.removed.size + outside.size
            initial = int(fluid.sum()) + sim.removed.size
            if self.on_escape == "stop" or gone > self.escape_limit * initial:
                limit = ("" if self.on_escape == "stop" else
                         f" ({gone} of {initial} fluid particles gone, more than "
                         f"health.escape_limit = {self.escape_limit:g} of them)")
                raise SimulationError(message + limit)
            sim.remove_particles(outside)
            self.warnings["escape"] += 1
            warnings.append(message + f"; removed ({gone} gone in all)")
            state, fluid = sim.state, sim.fluid
        speed = np.linalg.norm(state.velocity[fluid], axis=1) if fluid.any() else np.zeros(1)
        fastest = int(np.argmax(speed))
        number = speed[fastest] * s.dt / s.spacing
        if number > self.courant:
            index = np.flatnonzero(fluid)[fastest]
            found.append(("cfl", f"{where}: time step {s.dt:g} s above the CFL bound "
                                 f"(Courant number {number:.3g} > {self.courant:g}; |u| = "
                                 f"{speed[fastest]:.4g} m/s at "
                                 f"{_particles([index], state.position)}; the bound needs "
                                 f"dt <= {self.courant * s.spacing / speed[fastest]:.3g} s)"))
        for kind, message in found:
            if (self.on_cfl if kind == "cfl" else self.on_ppe) == "stop":
                raise SimulationError(message)
            self.warnings[kind] += 1
            warnings.append(message)
        return warnings

    def _domain(self, state):
        """The tank's current box (its wall and dummy particles), widened by
        ``domain_margin`` times its size on every side."""
        boundary = state.is_boundary
        if not boundary.any():
            points = state.reference_position
        else:
            points = state.position[boundary]
        low, high = points.min(axis=0), points.max(axis=0)
        margin = self.domain_margin * np.maximum(high - low, 1e-12)
        return low - margin, high + margin
