"""A time step as an ordered list of named stages over one simulation.

A stage is any callable ``stage(simulation) -> None``. Stages can be replaced, inserted or removed
by name, so a user or a plugin can change one part of the scheme and keep the rest.
"""

from __future__ import annotations

import time
from typing import Any, Callable, ClassVar

from .params import Param, check_table

Stage = Callable[[object], None]


class PluginStage:
    """A stage a plugin registers (hook ``particleflow_stages``): a ``name``, its ``params``
    (name -> :class:`Param`, validated like a component's), a ``reference``, and
    ``__call__(simulation)``, run once per time step where the case file places it."""

    name: ClassVar[str] = ""
    params: ClassVar[dict[str, Param]] = {}
    reference: ClassVar[str] = ""

    def __init__(self, where: str = "", **values: Any):
        self.parameters = check_table(values, self.params, where or f"stages.{self.name}")
        for key, value in self.parameters.items():
            setattr(self, key, value)

    def __call__(self, simulation) -> None:
        raise NotImplementedError

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, **self.parameters}

    def configure(self, values: dict[str, Any]) -> None:
        """Read what the stage needs of the case (its validated values) when the simulation
        is built; nothing by default."""

    def checkpoint_state(self) -> dict[str, Any]:
        """Arrays the stage carries from step to step, for checkpoints (none by default), so
        that a resumed run repeats the uninterrupted one."""
        return {}

    def restore_state(self, arrays: dict[str, Any]) -> None:
        """Take back what :meth:`checkpoint_state` gave (an empty table: a checkpoint written
        without it)."""


class Pipeline:
    def __init__(self, stages: list[tuple[str, Stage]]):
        self._stages: list[tuple[str, Stage]] = []
        for name, stage in stages:
            self.append(name, stage)

    @property
    def names(self) -> list[str]:
        return [name for name, _ in self._stages]

    def _index(self, name: str) -> int:
        for k, (existing, _) in enumerate(self._stages):
            if existing == name:
                return k
        raise KeyError(f"no stage {name!r}; stages: {', '.join(self.names)}")

    def _check_new(self, name: str) -> None:
        if name in self.names:
            raise KeyError(f"stage {name!r} already exists")

    def append(self, name: str, stage: Stage) -> None:
        self._check_new(name)
        self._stages.append((name, stage))

    def replace(self, name: str, stage: Stage, new_name: str | None = None) -> None:
        """Put ``stage`` in the place of stage ``name`` (under ``new_name`` if given)."""
        index = self._index(name)
        if new_name is not None and new_name != name:
            self._check_new(new_name)
        self._stages[index] = (new_name or name, stage)

    def insert_before(self, anchor: str, name: str, stage: Stage) -> None:
        self._check_new(name)
        self._stages.insert(self._index(anchor), (name, stage))

    def insert_after(self, anchor: str, name: str, stage: Stage) -> None:
        self._check_new(name)
        self._stages.insert(self._index(anchor) + 1, (name, stage))

    def remove(self, name: str) -> None:
        del self._stages[self._index(name)]

    def placed(self) -> list[tuple[str, PluginStage]]:
        """The registered stages placed in this time step, as (name, stage)."""
        return [(name, stage) for name, stage in self._stages if isinstance(stage, PluginStage)]

    def stage(self, name: str) -> Stage:
        return self._stages[self._index(name)][1]

    def run(self, simulation) -> dict[str, float]:
        seconds = {}
        for name, stage in self._stages:
            start = time.perf_counter()
            stage(simulation)
            seconds[name] = time.perf_counter() - start
        return seconds
