"""Tables written back as TOML text (the reader is the standard library's tomllib, which does
not write): a case built from a dict gets a text like a case file's, so its manifest can be
read back and its run resumed like any other."""

from __future__ import annotations

import json
import math
from typing import Any


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(item) for item in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"{value!r} ({type(value).__name__}) has no TOML form")


def _key(key: Any) -> str:
    key = str(key)
    bare = key and all(c.isascii() and (c.isalnum() or c in "-_") for c in key)
    return key if bare else json.dumps(key)


def dumps(table: dict) -> str:
    """TOML text whose ``tomllib.loads`` is ``table`` (one line per top-level key, nested
    tables and arrays of tables inline)."""
    return "".join(f"{_key(key)} = {_value(value)}\n" for key, value in table.items())
