"""Snapshot figures: the colour scale is the fluid's, the particles that are coloured."""

from __future__ import annotations

import meshio
import numpy as np

from particleflow.core.state import FLUID, WALL
from particleflow.io.plots import snapshot_figure


def _mesh(fluid_pressure, wall_pressure):
    side = np.arange(10) * 0.01
    points = np.array(np.meshgrid(side, side)).reshape(2, -1).T
    kind = np.where(points[:, 1] < 0.015, WALL, FLUID).astype(np.int8)
    pressure = np.where(kind == FLUID, fluid_pressure * (1.0 - points[:, 1] / 0.1),
                        wall_pressure)
    return meshio.Mesh(np.column_stack([points, np.zeros(len(points))]), [],
                       point_data={"pressure": pressure, "kind": kind})


def test_a_plates_own_pressure_does_not_set_the_scale():
    # walls at 100 kPa beside water below 2 kPa: the scale ends at the water's top
    figure = snapshot_figure([("a", _mesh(2000.0, 1e5)), ("b", _mesh(1000.0, 5e4))], 0.01)
    coloured = [c for ax in figure.axes for c in ax.collections if c.get_array() is not None]
    tops = {round(c.norm.vmax, 6) for c in coloured if c.get_array().size}
    fluid = _mesh(2000.0, 1e5).point_data
    expected = np.percentile(fluid["pressure"][fluid["kind"] == FLUID], 99.5) / 1e3
    assert tops == {round(expected, 6)} and expected < 2.0
