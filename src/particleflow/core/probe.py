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

