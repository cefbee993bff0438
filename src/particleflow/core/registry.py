"""Run-time selection of components by family and name (built on pluggy)."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any

import pluggy

from . import hookspecs
from .component import Component
from .errors import CaseError
from .interfaces import FAMILIES


@dataclass(frozen=True)
class Entry:
    cls: type[Component]
    distribution: str


def _add_named(known: dict, what: str, cls, base: type, name: str, distribution: str) -> None:
    if not (isinstance(cls, type) and issubclass(cls, base)) or not name:
        raise TypeError(f"{cls!r} must be a named subclass of {base.__name__}")
    if name in known and known[name].cls is not cls:
        raise TypeError(f"{what} {name!r} is registered twice: by {known[name].distribution} "
                        f"and {distribution}")
    known[name] = Entry(cls, distribution)


class Registry:
    """Every registered component, by family and name, with the distribution that provided it."""

    def __init__(self, builtins=(), load_entry_points: bool = True,
                 builtin_distribution: str = "built-in"):
        """``builtins``: modules that implement the hook themselves (the package's models,
        registered from above core: core imports nothing of the layers built on it), listed
        as from ``builtin_distribution``; then, with ``load_entry_points``, every installed
        plugin."""
        self.builtin_distribution = builtin_distribution
        self.plugin_manager = pluggy.PluginManager(hookspecs.PROJECT)
        self.plugin_manager.add_hookspecs(hookspecs)
        for module in builtins:
            self.plugin_manager.register(module, name=module.__name__)
        if load_entry_points:
            self.plugin_manager.load_setuptools_entrypoints(hookspecs.PROJECT)
        self.families: dict[str, dict[str, Entry]] = {family: {} for family in FAMILIES}
        #: stages plugins add to the time step, and probe types, by name
        self.stages: dict[str, Entry] = {}
        self.probes: dict[str, Entry] = {}
        self._collect()

    def _distribution_of(self, plugin) -> str:
        for registered, dist in self.plugin_manager.list_plugin_distinfo():
            if registered is plugin:
                return f"{dist.metadata['name']} {dist.version}"
        return self.builtin_distribution

    def _collect(self) -> None:
        for impl in self.plugin_manager.hook.particleflow_components.get_hookimpls():
            distribution = self._distribution_of(impl.plugin)
            for cls in impl.function() or ():
                self.add(cls, distribution)
        for impl in self.plugin_manager.hook.particleflow_stages.get_hookimpls():
            distribution = self._distribution_of(impl.plugin)
            for cls in impl.function() or ():
                self.add_stage(cls, distribution)
        for impl in self.plugin_manager.hook.particleflow_probes.get_hookimpls():
            distribution = self._distribution_of(impl.plugin)
            for cls in impl.function() or ():
                self.add_probe(cls, distribution)

    def add_stage(self, cls, distribution: str = "local") -> None:
        from .pipeline import PluginStage

        _add_named(self.stages, "stage", cls, PluginStage, cls.name if isinstance(cls, type)
                   else "", distribution)

    def add_probe(self, cls, distribution: str = "local") -> None:
        from .probe import Probe

        _add_named(self.probes, "probe type", cls, Probe, cls.probe_type if isinstance(cls, type)
                   else "", distribution)

    def add(self, cls: type[Component], distribution: str = "local") -> None:
        family = getattr(cls, "family", None)
        if family not in FAMILIES or not issubclass(cls, FAMILIES[family]):
            raise TypeError(f"{cls!r} must subclass one of the family interfaces "
                            f"({', '.join(FAMILIES)})")
        if not cls.name:
            raise TypeError(f"{cls!r} has no name")
        known = self.families[family]
        if cls.name in known and known[cls.name].cls is not cls:
            raise TypeError(f"{family} {cls.name!r} is registered twice: by "
                            f"{known[cls.name].distribution} and {distribution}")
        known[cls.name] = Entry(cls, distribution)

    def names(self, family: str) -> list[str]:
        return sorted(self.families[family])

    def get(self, family: str, name: Any, path: str | None = None) -> type[Component]:
        path = path or f"components.{family}.type"
        if family not in self.families:
            raise CaseError(path, f"unknown family {family!r}; known: {', '.join(FAMILIES)}")
        known = self.families[family]
        if not isinstance(name, str) or name not in known:
            close = difflib.get_close_matches(str(name), list(known), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise CaseError(path, f"{name!r} is not a registered {family}{hint}; "
                                  f"registered: {', '.join(self.names(family))}")
        return known[name].cls

    def create(self, family: str, table: dict[str, Any], path: str | None = None) -> Component:
        """Build a component from its case-file table ``{type = name, param = value, ...}``."""
        path = path or f"components.{family}"
        if not isinstance(table, dict):
            raise CaseError(path, f"got {table!r}; expected a table with a 'type' key")
        if "type" not in table:
            raise CaseError(f"{path}.type", f"missing; registered {family} names: "
                                            f"{', '.join(self.names(family))}")
        cls = self.get(family, table["type"], f"{path}.type")
        return cls.from_table(table, path)

