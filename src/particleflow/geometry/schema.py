"""The case file's ``[geometry]``: the tank (with its baffles) and the fluid blocks, checked
against the spacing before any particle is made."""

from __future__ import annotations

from typing import Any

from ..core.errors import CaseError
from ..core.params import REQUIRED, Param, check_table, join, suggest
from .shapes import baffle_rows, cell_count

TANK = {
    "width": Param(REQUIRED, "inner width L", low=0.0, low_open=True, unit="m"),
    "height": Param(REQUIRED, "inner height H", low=0.0, low_open=True, unit="m"),
    "fill_depth": Param(0.0, "depth d of water filling the whole width (0: none)", low=0.0,
                        unit="m"),
    "roof": Param(False, "close the tank at the top", kind=bool),
}
BAFFLES = {
    "h_over_d": Param(None, "height of the plates' mid-plane over the fill depth", low=0.0,
                      low_open=True),
    "height": Param(None, "height of the plates' mid-plane above the bottom (instead of "
                          "h_over_d)", low=0.0, low_open=True, unit="m"),
    "w_over_L": Param(None, "reach of each plate into the tank over the tank width", low=0.0,
                      low_open=True, high=0.5, high_open=True),
    "width": Param(None, "reach of each plate into the tank (instead of w_over_L)", low=0.0,
                   low_open=True, unit="m"),
    "layers": Param(3, "plate thickness in lattice rows (wall, dummy core, wall)", kind=int,
                    low=2, high=20),
}
BLOCK = {
    "origin": Param(REQUIRED, "lower-left corner in the tank frame", kind=list, length=2,
                    unit="m"),
    "size": Param(REQUIRED, "width and height", kind=list, length=2, low=0.0, low_open=True,
                  unit="m"),
}


def check_geometry(raw: Any, spacing: float) -> dict:
    if raw is None:
        raise CaseError("geometry.tank", "missing; a case needs a tank")
    if not isinstance(raw, dict):
        raise CaseError("geometry", f"got {raw!r}; expected a table")
    for key in raw:
        if key not in ("tank", "blocks"):
            raise CaseError(join("geometry", key), suggest(key, ["tank", "blocks"]))
    if "tank" not in raw:
        raise CaseError("geometry.tank", "missing; a case needs a tank")
    tank = check_table(raw["tank"], TANK, "geometry.tank", ignore=("baffles",))
    cell_count(tank["width"], spacing, "geometry.tank.width")
    cell_count(tank["height"], spacing, "geometry.tank.height")
    if tank["fill_depth"] > tank["height"]:
        raise CaseError("geometry.tank.fill_depth", f"{tank['fill_depth']!r} m is deeper than the "
                                                    f"tank (height {tank['height']!r} m)")
    if tank["fill_depth"] > 0:
        cell_count(tank["fill_depth"], spacing, "geometry.tank.fill_depth")
    if "baffles" in raw["tank"]:
        tank["baffles"] = _baffles(raw["tank"]["baffles"], tank, spacing)
    blocks_raw = raw.get("blocks", [])
    if not isinstance(blocks_raw, list):
        raise CaseError("geometry.blocks", "expected a list of tables ([[geometry.blocks]])")
    blocks = []
    for k, block in enumerate(blocks_raw):
        where = f"geometry.blocks.{k}"
        block = check_table(block, BLOCK, where)
        for d, (low, size, top) in enumerate(zip(block["origin"], block["size"],
                                                 (tank["width"], tank["height"]))):
            if low < -1e-12 or low + size > top + 1e-9 * spacing:
                raise CaseError(f"{where}.origin", f"the block {block['origin']} + {block['size']}"
                                                   f" does not fit inside the tank [0, {top}] "
                                                   f"along axis {d}")
        blocks.append(block)
    if tank["fill_depth"] == 0 and not blocks:
        raise CaseError("geometry", "no fluid: give geometry.tank.fill_depth or [[geometry.blocks]]")
    return {"tank": tank, "blocks": blocks}


def _baffles(raw: Any, tank: dict, spacing: float) -> dict:
    """Resolve h/d, w/L or metres into one placement, refusing plates that do not fit."""
    where = "geometry.tank.baffles"
    baffles = check_table(raw, BAFFLES, where)
    for relative, absolute, scale, name in (("h_over_d", "height", tank["fill_depth"], "d"),
                                            ("w_over_L", "width", tank["width"], "L")):
        given = [k for k in (relative, absolute) if baffles[k] is not None]
        if len(given) != 1:
            raise CaseError(where, f"give exactly one of {relative} and {absolute} (got "
                                   f"{' and '.join(given) or 'neither'})")
        if given[0] == relative:
            if scale <= 0:
                raise CaseError(f"{where}.{relative}", f"needs geometry.tank.fill_depth ({name})"
                                                       f" > 0; give {absolute} in metres instead")
            baffles[absolute] = baffles[relative] * scale
        elif scale > 0:
            baffles[relative] = baffles[absolute] / scale
    height, reach, layers = baffles["height"], baffles["width"], baffles["layers"]
    first = baffle_rows(height, layers, spacing)
    bottom, top = first * spacing, (first + layers) * spacing
    if bottom < spacing - 1e-9 * spacing:
        raise CaseError(f"{where}.height", f"a plate of {layers} rows at {height:g} m reaches "
                                           f"down to {bottom:g} m: it must leave at least one "
                                           f"row of fluid above the bottom")
    if top > tank["height"] - spacing + 1e-9 * spacing:
        raise CaseError(f"{where}.height", f"a plate of {layers} rows at {height:g} m reaches "
                                           f"{top:g} m, at or above the roof ({tank['height']:g} m"
                                           f" less one row)")
    columns = int(round(reach / spacing))
    if columns < 1:
        raise CaseError(f"{where}.width", f"{reach:g} m is less than one spacing ({spacing:g} m)")
    if 2 * columns >= round(tank["width"] / spacing):
        raise CaseError(f"{where}.width", f"{reach:g} m is half the tank width "
                                          f"({tank['width']:g} m) or more: the plates would meet")
    baffles["placed_height"] = (first + 0.5 * layers) * spacing
    baffles["placed_width"] = columns * spacing
    return baffles
