"""A time step as an ordered list of named stages over one simulation.

A stage is any callable ``stage(simulation) -> None``. Stages can be replaced, inserted or removed
by name, so a user or a plugin can change one part of the scheme and keep the rest.
"""

from __future__ import annotations

import time
from typing import Callable

Stage = Callable[[object], None]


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

    def replace(self, name: str, stage: Stage) -> None:
        self._stages[self._index(name)] = (name, stage)

    def insert_before(self, anchor: str, name: str, stage: Stage) -> None:
        self._check_new(name)
        self._stages.insert(self._index(anchor), (name, stage))

    def insert_after(self, anchor: str, name: str, stage: Stage) -> None:
        self._check_new(name)
        self._stages.insert(self._index(anchor) + 1, (name, stage))

    def remove(self, name: str) -> None:
        del self._stages[self._index(name)]

    def stage(self, name: str) -> Stage:
        return self._stages[self._index(name)][1]

    def run(self, simulation) -> dict[str, float]:
        seconds = {}
        for name, stage in self._stages:
            start = time.perf_counter()
            stage(simulation)
            seconds[name] = time.perf_counter() - start
        return seconds
