"""The case file's ``[[stages]]``: stages that plugins registered, placed in the time step by
name, each with its own parameters (checked like a component's)::

    [[stages]]
    name = "settling-damping"   # a registered stage (`particleflow plugins` lists them)
    after = "correction"        # or before = "...", or replace = "..." (one of the three)
    until = 0.5                 # the stage's own parameters

The anchors are the MPS stages (``stages.mps_stages``) and the stages placed above it in the
file; an unknown name or anchor is an error that lists the known ones.
"""

from __future__ import annotations

import difflib
from typing import Any

from ..core.errors import CaseError
from ..core.pipeline import Pipeline
from .stages import mps_stages

PLACES = ("after", "before", "replace")


def _suggest(name, known) -> str:
    close = difflib.get_close_matches(str(name), list(known), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"{hint}; known: {', '.join(known) or 'none registered'}"


def check_stages(raw: Any, registry) -> list[dict]:
    """The validated ``[[stages]]`` list, in the case file's own form (``name``, the place and
    every parameter, defaults filled in), so that it validates again unchanged."""
    if not isinstance(raw, list) or not all(isinstance(item, dict) for item in raw):
        raise CaseError("stages", "expected a list of tables ([[stages]])")
    names = [name for name, _ in mps_stages()]
    checked = []
    for k, item in enumerate(raw):
        where = f"stages.{k}"
        name = item.get("name")
        if name not in registry.stages:
            raise CaseError(f"{where}.name", f"{name!r} is not a registered stage"
                                             + _suggest(name, sorted(registry.stages)))
        places = [place for place in PLACES if place in item]
        if len(places) != 1:
            raise CaseError(where, f"give exactly one of {', '.join(PLACES)} (the stage it "
                                   f"goes after, before or in place of)")
        place, anchor = places[0], item[places[0]]
        if anchor not in names:
            raise CaseError(f"{where}.{place}", f"no stage {anchor!r}" + _suggest(anchor, names))
        if place != "replace" and name in names:
            raise CaseError(f"{where}.name", f"stage {name!r} is already in the time step")
        params = {key: value for key, value in item.items() if key not in ("name", place)}
        stage = registry.stages[name].cls(where, **params)  # validates the parameters
        if place == "replace":
            names[names.index(anchor)] = name
        else:
            names.insert(names.index(anchor) + (place == "after"), name)
        checked.append({"name": name, place: anchor, **stage.parameters})
    return checked


def _split(entry: dict) -> tuple[str, str, dict]:
    place = next(p for p in PLACES if p in entry)
    params = {k: v for k, v in entry.items() if k not in ("name", place)}
    return place, entry[place], params


def build_pipeline(entries: list[dict], registry) -> Pipeline:
    """The MPS time step with the case's stages placed (entries from :func:`check_stages`)."""
    pipeline = Pipeline(mps_stages())
    for k, entry in enumerate(entries):
        place, anchor, params = _split(entry)
        stage = registry.stages[entry["name"]].cls(f"stages.{k}", **params)
        if place == "replace":
            pipeline.replace(anchor, stage, entry["name"])
        elif place == "after":
            pipeline.insert_after(anchor, entry["name"], stage)
        else:
            pipeline.insert_before(anchor, entry["name"], stage)
    return pipeline
