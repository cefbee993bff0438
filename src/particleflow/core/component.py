"""The base of every swappable part: a family, a name, and validated parameters."""

from __future__ import annotations

from abc import ABC
from typing import Any, ClassVar

from .params import Param, check_table


class Component(ABC):
    """A named model of one family, built from a parameter table.

    Subclasses set ``family`` (through their family's interface), ``name`` (the name a case file
    uses), ``params`` (name -> :class:`Param`) and ``reference`` (where the model comes from).
    """

    family: ClassVar[str] = ""
    name: ClassVar[str] = ""
    params: ClassVar[dict[str, Param]] = {}
    reference: ClassVar[str] = ""
    #: parameters that make a valid instance for the contract tests, where the defaults alone
    #: do not (a model that needs a user's data file, for example)
    example: ClassVar[dict[str, Any]] = {}

    def __init__(self, **values: Any):
        where = f"components.{self.family}" if self.family else self.name
        self.parameters = check_table(values, self.params, where)
        for key, value in self.parameters.items():
            setattr(self, key.replace("-", "_"), value)
        self.setup()

    def setup(self) -> None:
        """Derived constants, once the parameters are known. Override if needed."""

    def checkpoint_state(self) -> dict[str, Any]:
        """What this component carries from one step to the next, as numpy arrays, for a
        checkpoint (io/checkpoint.py). Most components carry nothing."""
        return {}

    def restore_state(self, arrays: dict[str, Any]) -> None:
        """Take back what :meth:`checkpoint_state` gave, so a resumed run repeats the
        uninterrupted one to the last bit."""

    @classmethod
    def from_table(cls, table: dict[str, Any], path: str) -> "Component":
        values = check_table(table, cls.params, path, ignore=("type",))
        return cls(**values)

    def describe(self) -> dict[str, Any]:
        """What the manifest records: the family, the name and every parameter value."""
        return {"type": self.name, **self.parameters}

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters.items())
        return f"<{self.family} {self.name!r} {args}>"
