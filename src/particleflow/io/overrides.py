"""Overrides of case values by dotted path (``--set time.end=0.5``, ``{"time.end": 0.5}``)."""

from __future__ import annotations

import tomllib
from typing import Any

from ..core.errors import CaseError

def parse_value(text: str) -> Any:
    """A value given on the command line, read as TOML (``0.5``, ``"pnd"``, ``[1, 2]``).

    Bare words that are not TOML values are taken as strings, so ``type=pnd`` works.
    """
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except (tomllib.TOMLDecodeError, RecursionError, ValueError):
        return text


def set_dotted(table: dict, path: str, value: Any) -> None:
    """Set ``a.b.c`` (list items by index: ``probes.0.radius``) in a nested dict."""
    keys = path.split(".")
    if not path or any(not key for key in keys):
        raise CaseError(path, "an override needs a dotted path like time.end=0.5")
    node: Any = table
    for depth, key in enumerate(keys[:-1]):
        where = ".".join(keys[: depth + 1])
        if isinstance(node, list):
            node = _list_item(node, key, where)
            continue
        if key not in node:
            node[key] = {}
        node = node[key]
        if not isinstance(node, (dict, list)):
            raise CaseError(where, f"is a value ({node!r}), not a table")
    last = keys[-1]
    if isinstance(node, list):
        index = _index(node, last, path)
        node[index] = value
    else:
        node[last] = value


def _index(items: list, key: str, where: str) -> int:
    if not key.isdigit() or int(key) >= len(items):
        raise CaseError(where, f"{key!r} is not an index of this list of {len(items)} entries")
    return int(key)


def _list_item(items: list, key: str, where: str):
    return items[_index(items, key, where)]


def parse_overrides(overrides: list[str]) -> list[tuple[str, Any]]:
    out = []
    for item in overrides:
        if "=" not in item:
            raise CaseError(item, "an override must look like dotted.path=value")
        path, text = item.split("=", 1)
        out.append((path.strip(), parse_value(text.strip())))
    return out


def override_mapping(overrides) -> dict[str, Any]:
    """Overrides as the one form used past the command line: {dotted path: value}, in the
    order applied. Takes such a mapping, or ``path=value`` strings as the command line gives
    them (values read as TOML; a repeated path takes the last value, at the last place); a
    manifest written before the mapping existed holds such strings."""
    if isinstance(overrides, dict):
        return dict(overrides)
    out: dict[str, Any] = {}
    for path, value in parse_overrides(list(overrides)):
        out.pop(path, None)
        out[path] = value
    return out
