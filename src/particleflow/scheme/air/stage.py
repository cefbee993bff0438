"""The ``trapped-air`` stage: air pockets that the water closes off keep their gas, and press
on the water around them with the pressure its compression gives."""

from __future__ import annotations

import math

import numpy as np

from ...core.errors import CaseError, SimulationError
from ...core.params import Param
from ...core.pipeline import PluginStage
from ...probes.loops import lattice_sum
from .grid import nearest_pocket, occupancy, void_regions
from .pockets import Pocket, attach_small, bounding_boxes, classify, follow, volumes

#: the most cells the occupancy grid may have (8 bytes of occupancy and 8 of label each)
MAX_CELLS = 20_000_000

#: the occupancy level taken as the water's edge (the wave gauges' level, probes/elevation.py)
EDGE = 0.5


class TrappedAir(PluginStage):
    """Without air the void that an overturning wave closes off against a wall is empty: it
    collapses at no cost and the water lands on the wall uncushioned. This stage finds such
    pockets every step (the void of an occupancy grid, below), follows each one's gas (born
    at the open air's pressure, then p V^gamma constant: scheme/air/pockets.py) and leaves
    every pressure-carrying particle near a pocket its share q of the pocket's gauge pressure:
    the pocket's pressure up to ``full`` l0 from its void, falling smoothly to 0 at ``taper``
    l0 (``sim.air_pressure``). The pressure stage applies grad q as a known part of the
    pressure (in its difference form, sum_j (q_j - q_i) ...) and solves the PPE for the rest
    with the free surface at 0, so the water at a pocket's surface carries the pocket's
    pressure (docs/theory.md, "Trapped air").

    The void is where the occupancy, the Wendland sum of every particle (fluid and walls) over
    a full lattice's at the centres of cells of ``cell`` l0, falls below 1/2. Its regions that
    reach the grid's edge are the open air, and in a tank with a roof so is the largest region
    inside: the air above the water is taken as vented. Regions smaller than ``min_area`` l0^2
    are taken as water.

    What it is for, and what not: a pocket the water holds closed and whole (a bubble, air
    under a plate); in the violent sloshing case the pockets that the landing jet closes at 4 mm
    open and close again from step to step through gaps of a spacing, and the model then gives
    pockets of megapascals and the run blows up (docs/validation.md, "Air in the narrow
    plate's pocket"). It is not a default. Place it before the pressure stage::

        [[stages]]
        name = "trapped-air"
        before = "pressure"
    """

    name = "trapped-air"
    reference = ("adiabatic air pockets (cf. the bubble pressure models of VOF and SPH impact "
                 "studies, e.g. Bredmose et al., J. Fluid Mech. 641 (2009) 389); docs/theory.md")
    params = {
        "gamma": Param(1.4, "the gas's ratio of specific heats (adiabatic exponent)",
                       low=1.0, high=2.0),
        "atmospheric_pressure": Param(101325.0, "the open air's absolute pressure", unit="Pa",
                                      low=0.0, low_open=True),
        "cell": Param(0.5, "the occupancy grid's cell, in l0", low=0.1, high=1.0),
        "support": Param(2.0, "the occupancy kernel's radius, in l0", low=1.0, high=4.0),
        "min_area": Param(4.0, "the least area of a pocket, in l0^2 (smaller voids are "
                               "water)", low=0.0),
        "border": Param(1.5, "how far from its void a particle borders a pocket, in l0 (the "
                             "particles that tell a pocket from one step to the next)",
                        low=0.5, high=4.0),
        "full": Param(1.0, "the distance from a pocket's void within which a particle "
                           "carries its whole pressure, in l0", low=0.0, high=4.0),
        "taper": Param(4.0, "the distance at which a particle's share of a pocket's pressure "
                            "reaches 0, in l0", low=0.5, high=10.0),
    }

    def __init__(self, where: str = "", **values):
        super().__init__(where, **values)
        if self.taper <= self.full:
            raise CaseError(f"{where or 'stages.trapped-air'}.taper",
                            f"must exceed full ({self.full} l0), not {self.taper}")
        self.pockets: list[Pocket] = []
        self.closed = None  # whether the tank has a roof, holding air of its own

    def configure(self, values) -> None:
        tank = values.get("geometry", {}).get("tank")
        self.closed = bool(tank and tank.get("roof"))

    def __call__(self, sim) -> None:
        state, spacing = sim.state, sim.settings.spacing
        position = state.position
        cell = self.cell * spacing
        radius = self.support * spacing
        pad = radius + 2.0 * cell
        origin = position.min(axis=0) - pad
        nx, ny = (np.ceil((position.max(axis=0) + pad - origin) / cell)).astype(int)
        if nx * ny > MAX_CELLS:
            raise SimulationError(f"step {state.step + 1}: the particles span {nx} x {ny} "
                                  f"cells of {cell:g} m, more than the trapped-air grid's "
                                  f"{MAX_CELLS:,} (particles far from the water?)")
        phi = occupancy(position, origin, cell, int(nx), int(ny), radius,
                        lattice_sum(radius, spacing))
        label, cells, edge = void_regions(phi, EDGE)
        kind = classify(cells, edge, cell * cell, self.min_area * spacing ** 2, self.closed)
        count = int(kind.max()) + 1 if kind.size else 0
        if count <= 0:
            self.pockets = []
            sim.air_pressure, sim.air_pockets = None, []
            return
        attach_small(label, kind, origin, cell, self.border * spacing)
        reach = self.taper * spacing
        boxes = bounding_boxes(label, kind, count, int(math.ceil(reach / cell)))
        volume = volumes(phi, label, kind,
                         bounding_boxes(label, kind, count, int(math.ceil(pad / cell))),
                         origin, cell, radius + cell)
        near = np.zeros((int(nx), int(ny)), dtype=np.bool_)
        for x0, x1, y0, y1 in boxes:
            near[x0:x1, y0:y1] = True
        carriers = np.flatnonzero(sim.carries)
        at = np.floor((position[carriers] - origin) / cell).astype(np.int64)
        candidates = carriers[near[at[:, 0], at[:, 1]]]
        distance, nearest = nearest_pocket(position[candidates], origin, cell, label, kind,
                                           reach)
        ids = sim.original_index[candidates]
        bordering = distance <= self.border * spacing
        members = [ids[bordering & (nearest == c)] for c in range(count)]
        size = 1 + max([int(sim.original_index.max())] +
                       [int(p.members.max()) for p in self.pockets if p.members.size])
        owner_of = np.full(size, -1, dtype=np.int64)
        for k, pocket in enumerate(self.pockets):
            owner_of[pocket.members] = k
        self.pockets = follow(self.pockets, owner_of, members, volume, self.gamma,
                              self.atmospheric_pressure)
        gauge = np.array([p.pressure for p in self.pockets])
        share = self.share(distance / spacing)
        air = np.zeros(state.count)
        inside = nearest >= 0
        air[candidates[inside]] = gauge[nearest[inside]] * share[inside]
        sim.air_pressure = air if air.any() else None
        sim.air_pockets = self.pockets

    def share(self, distance):
        """A particle's share of its pocket's pressure at ``distance`` l0 from the void: 1 up
        to ``full``, a half cosine down to 0 at ``taper``."""
        t = np.clip((distance - self.full) / (self.taper - self.full), 0.0, 1.0)
        return 0.5 * (1.0 + np.cos(np.pi * t))

    def checkpoint_state(self) -> dict:
        counts = np.array([p.members.size for p in self.pockets], dtype=np.int64)
        return {"constant": np.array([p.constant for p in self.pockets]),
                "volume": np.array([p.volume for p in self.pockets]),
                "member_counts": counts,
                "members": (np.concatenate([p.members for p in self.pockets])
                            if self.pockets else np.zeros(0, dtype=np.int64))}

    def restore_state(self, arrays: dict) -> None:
        if not arrays:
            return
        keys = ("constant", "volume", "member_counts", "members")
        if any(key not in arrays for key in keys):
            raise ValueError("the checkpoint's trapped-air state is incomplete")
        counts, members = arrays["member_counts"], arrays["members"]
        sizes = {arrays[key].size for key in ("constant", "volume")}
        if (sizes != {counts.size} or counts.dtype.kind not in "iu" or members.ndim != 1
                or members.dtype.kind not in "iu" or int(counts.sum()) != members.size
                or (members.size and int(members.min()) < 0)
                or not np.all(np.isfinite(arrays["constant"]))
                or not np.all(arrays["volume"] > 0.0)):
            raise ValueError("the checkpoint's trapped-air pockets are not consistent")
        ends = np.cumsum(counts)
        members = np.split(arrays["members"].astype(np.int64), ends[:-1]) if ends.size else []
        self.pockets = [Pocket(float(c), float(v),
                               float(c / v ** self.gamma - self.atmospheric_pressure), m)
                        for c, v, m in zip(arrays["constant"], arrays["volume"], members)]
