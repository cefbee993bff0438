"""The probe interface: a measurement written as one column of probes.csv at every step.

A probe type is one class: its case-file ``type`` (``probe_type``), its parameters (``params``,
checked like a component's; ``name`` and ``type`` are every probe's), checks that need the
case (``check``), and ``read(simulation) -> float``. Built-ins and plugins register them
through the hook ``particleflow_probes``; a case file lists instances as ``[[probes]]``.
"""

from __future__ import annotations

from typing import Any, ClassVar

from .errors import CaseError
from .params import REQUIRED, Param

#: what every probe has
COMMON = {"name": Param(REQUIRED, "column name in probes.csv", kind=str),
          "type": Param("pressure", "probe type", kind=str)}


class Probe:
    probe_type: ClassVar[str] = ""
    params: ClassVar[dict[str, Param]] = {}
    reference: ClassVar[str] = ""

    def __init__(self, table: dict[str, Any], values: dict[str, Any]):
        """``table``: the probe's validated ``[[probes]]`` entry; ``values``: the case's."""
        self.name = table["name"]
        self.table = table

    @classmethod
    def schema(cls) -> dict[str, Param]:
        return {**COMMON, **cls.params}

    @classmethod
    def check(cls, table: dict[str, Any], values: dict[str, Any], where: str) -> None:
        """Refuse (CaseError) an entry that does not fit the case (a point outside the tank)."""

    def read(self, simulation) -> float:
        raise NotImplementedError


def inside_tank(value: float, top: float, where: str) -> None:
    """A tank-frame coordinate within [0, top] (to round-off)."""
    if not -1e-9 <= value <= top + 1e-9:
        raise CaseError(where, f"{value!r} m is outside the tank [0, {top}]")


def inside_baffle(point, values) -> str | None:
    """Where a tank-frame point lies inside a baffle plate (its root on the side wall
    included), a sentence saying so; else None. A pressure probe there reads the plate's face,
    not the water: at h/d = 0.2 the paper's P1 (52.5 mm) lies 3 mm above a thin plate, inside
    a plate of three rows at 4 or 8 mm."""
    tank = values["geometry"]["tank"]
    plate = tank.get("baffles")
    if not plate:
        return None
    half = 0.5 * plate["layers"] * values["case"]["spacing"]
    bottom, top = plate["placed_height"] - half, plate["placed_height"] + half
    x, y = float(point[0]), float(point[1])
    tolerance = 1e-9 * max(1.0, tank["width"])
    across = x <= plate["placed_width"] + tolerance or \
        x >= tank["width"] - plate["placed_width"] - tolerance
    if across and bottom + tolerance < y < top - tolerance:
        return (f"({x:g}, {y:g}) m lies inside a baffle plate (from {bottom:.4g} to {top:.4g} m "
                f"at this spacing): a probe there reads the plate's face, not the water")
    return None


class GaugeProbe(Probe):
    """A probe along the vertical through a tank-frame ``x`` (a wave gauge, a run-up wire)."""

    @classmethod
    def check(cls, table, values, where):
        inside_tank(table["x"], values["geometry"]["tank"]["width"], f"{where}.x")

    @staticmethod
    def frame(simulation):
        """The tank's frame now, as (origin, axes): tank-frame coordinates are
        (p - origin) . axes[:, k]."""
        state = simulation.state
        return simulation.motion.frame(state.time, state.position.shape[1])

