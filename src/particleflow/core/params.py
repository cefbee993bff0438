"""Typed, validated parameters of components and case fields.

A :class:`Param` says what a value must be; :func:`check_table` applies a dict of them to one
TOML table, refusing unknown keys with the nearest known key suggested.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any

from .errors import CaseError

_TYPE_NAMES = {float: "a number", int: "an integer", bool: "true or false", str: "a string",
               list: "a list", dict: "a table"}


def shown(value: Any, longest: int = 80) -> str:
    """repr of a value for a message, cut to ``longest`` characters."""
    text = repr(value)
    return text if len(text) <= longest else text[:longest] + "..."


class _NotSaid:
    def __repr__(self):
        return "NOT_SAID"


#: a parameter's ``absent``: runs recorded without the key are no run of any value of it
NOT_SAID = _NotSaid()


@dataclass(frozen=True)
class Param:
    """One parameter: its default (``REQUIRED`` if it has none), type, range and meaning.

    ``kind`` is float, int, bool, str or list; ``length`` and ``item`` constrain lists;
    ``low``/``high`` bound numbers (``low_open``/``high_open`` exclude the bound);
    ``choices`` lists the allowed strings. ``absent`` is what a run recorded before the
    parameter existed ran with (a manifest that lacks the key), when the parameter was added
    later: a study then matches that run to a case that sets this value
    (study/spec.py, ``values_fingerprint``). ``NOT_SAID`` (the default) matches no such run.
    """

    default: Any
    doc: str
    kind: type = float
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple | None = None
    length: int | None = None
    item: type = float
    unit: str = ""
    absent: Any = NOT_SAID

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def allowed(self) -> str:
        text = _TYPE_NAMES.get(self.kind, self.kind.__name__)
        if self.kind is list:
            n = f"{self.length} " if self.length else ""
            text = f"a list of {n}" + ("numbers" if self.item is float else
                                        "integers" if self.item is int else "values")
        if self.choices:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        bounds = []
        if self.low is not None:
            bounds.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            bounds.append(f"{'<' if self.high_open else '<='} {self.high:g}")
        if bounds:
            text += " " + " and ".join(bounds)
        if self.unit:
            text += f" ({self.unit})"
        return text

    def validate(self, path: str, value: Any) -> Any:
        bad = CaseError(path, f"got {shown(value)}; expected {self.allowed()}")
        if self.kind is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise bad
            value = float(value)
            if not math.isfinite(value):
                raise bad
            self._check_range(value, bad)
        elif self.kind is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise bad
            self._check_range(value, bad)
        elif self.kind is bool:
            if not isinstance(value, bool):
                raise bad
        elif self.kind is str:
            if not isinstance(value, str):
                raise bad
            if self.choices and value not in self.choices:
                raise bad
        elif self.kind is list:
            if not isinstance(value, list) or (self.length and len(value) != self.length):
                raise bad
            item = Param(0.0, "", kind=self.item, low=self.low, high=self.high,
                         low_open=self.low_open, high_open=self.high_open)
            value = [item.validate(f"{path}[{k}]", v) for k, v in enumerate(value)]
        return value

    def _check_range(self, value, bad):
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            raise bad
        if self.high is not None and (value > self.high or (self.high_open and value == self.high)):
            raise bad


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()


def join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def suggest(key: str, known) -> str:
    close = difflib.get_close_matches(key, list(known), n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"unknown key {key!r}{hint} Known keys: {', '.join(sorted(known)) or '(none)'}"


def check_table(table: Any, params: dict[str, Param], path: str,
                ignore: tuple[str, ...] = ()) -> dict[str, Any]:
    """Validate one table against ``params``: fill defaults, refuse unknown or missing keys."""
    if not isinstance(table, dict):
        raise CaseError(path, f"got {table!r}; expected a table")
    for key in table:
        if key not in params and key not in ignore:
            raise CaseError(join(path, key), suggest(key, list(params) + list(ignore)))
    out = {}
    for key, param in params.items():
        if key in table:
            out[key] = param.validate(join(path, key), table[key])
        elif param.required:
            raise CaseError(join(path, key), f"missing; expected {param.allowed()}: {param.doc}")
        else:
            out[key] = param.default
    return out


_NAME_CHARACTERS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.+-=")


def check_folder_name(path: str, value: str, longest: int = 100) -> str:
    """A name that becomes a folder (``runs/NAME``, ``studies/NAME``): letters, digits and
    ``_ . + - =``, not starting with a dot, at most ``longest`` characters, so that it can never
    leave the folder it is put in (``..``, ``/``), hide, or exceed a file system's name limit."""
    if (not value or len(value) > longest or value.startswith(".")
            or not set(value) <= _NAME_CHARACTERS):
        shown = value if len(value) <= 60 else value[:60] + "..."
        raise CaseError(path, f"got {shown!r}; a name is 1 to {longest} letters, digits, "
                              f"'_', '.', '+', '-' or '=', not starting with '.'")
    return value
