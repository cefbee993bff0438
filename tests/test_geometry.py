"""The generated tank and baffles: counts, positions, and each geometry the case file refuses."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.errors import CaseError
from particleflow.core.state import DUMMY, FLUID, WALL
from particleflow.io.case_file import build_simulation, case_from_text

from cases import COARSE_TANK

L0 = 0.02


#: the layouts counted here: one pressure-carrying wall layer and two dummies, the Wendland
#: pair's at 2.1 l0 (the default's wider gradient lays out more: tests/test_wall_layers.py,
#: tests/test_plate_faces.py)
ONE_WALL_LAYER = ['components.gradient.type="wendland-pair"', "components.boundary.pressure_layers=1"]


def particles(overrides=()):
    case = case_from_text(COARSE_TANK, ONE_WALL_LAYER + list(overrides))
    state = build_simulation(case).state
    return case, state.position, state.kind


def test_tank_with_roof_counts_layers_and_fluid_inside():
    _, position, kind = particles()
    nx, ny, rows, layers = 40, 25, 12, 3          # 0.8 m, 0.5 m, 0.24 m; 1 wall + 2 dummy
    fluid = position[kind == FLUID]
    assert fluid.shape[0] == nx * rows
    assert fluid[:, 0].min() == pytest.approx(0.5 * L0)
    assert fluid[:, 1].min() == pytest.approx(0.5 * L0)
    assert fluid[:, 1].max() == pytest.approx(0.24 - 0.5 * L0)
    assert (kind != FLUID).sum() == (nx + 2 * layers) * (ny + 2 * layers) - nx * ny
    assert (kind == WALL).sum() == (nx + 2) * (ny + 2) - nx * ny
    assert position[kind == WALL, 1].max() == pytest.approx(0.5 + 0.5 * L0)


@pytest.mark.parametrize("h_over_d, w_over_L", [(0.4, 0.2), (0.6, 0.3), (0.2, 0.1), (0.8, 0.4)])
def test_baffles_sit_at_h_reach_w_and_never_overlap_fluid(h_over_d, w_over_L):
    case, position, kind = particles([
        f"geometry.tank.baffles={{ h_over_d = {h_over_d}, w_over_L = {w_over_L} }}"])
    _, _, plain_kind = particles()
    width, depth = 0.8, 0.24
    h, w = h_over_d * depth, w_over_L * width
    inside = (position[:, 0] > 0) & (position[:, 0] < width) & (position[:, 1] > 0)
    plate = inside & (kind != FLUID) & (position[:, 1] < 0.5)
    left, right = plate & (position[:, 0] < width / 2), plate & (position[:, 0] > width / 2)
    layers = 3
    columns = round(w / L0)
    assert left.sum() == right.sum() == layers * columns
    # mid-plane within half a spacing of h; reach to the tip face exactly w (on the lattice)
    assert abs(position[left, 1].mean() - h) <= 0.5 * L0 + 1e-12
    assert position[left, 0].max() + 0.5 * L0 == pytest.approx(columns * L0)
    assert abs(columns * L0 - w) <= 0.5 * L0
    assert np.allclose(np.sort(position[right, 0]), np.sort(width - position[left, 0]))
    # faces and tip are wall particles, the core dummy
    assert set(kind[left].tolist()) == {WALL, DUMMY}
    top = position[left, 1].max()
    assert np.all(kind[left & np.isclose(position[:, 1], top)] == WALL)
    # fluid fills every other cell of the plain fill: none overlaps a plate or a wall
    fluid = position[kind == FLUID]
    solid = position[kind != FLUID]
    gap = np.min(np.linalg.norm(fluid[:, None, :] - solid[None, :, :], axis=2))
    assert gap == pytest.approx(L0)
    plate_in_fill = (position[plate, 1] < depth).sum()
    assert (plain_kind == FLUID).sum() - (kind == FLUID).sum() == plate_in_fill
    values = case.values["geometry"]["tank"]["baffles"]
    assert values["height"] == pytest.approx(h) and values["width"] == pytest.approx(w)


def test_baffles_in_metres_equal_the_relative_form():
    _, a, _ = particles(["geometry.tank.baffles={ h_over_d = 0.5, w_over_L = 0.2 }"])
    _, b, _ = particles(["geometry.tank.baffles={ height = 0.12, width = 0.16 }"])
    assert np.array_equal(a, b)


@pytest.mark.parametrize("baffles, path, words", [
    ("{ h_over_d = 2.0, w_over_L = 0.2 }", "geometry.tank.baffles.height", ["roof"]),
    ("{ height = 0.01, w_over_L = 0.2 }", "geometry.tank.baffles.height", ["above the bottom"]),
    ("{ h_over_d = 0.4, w_over_L = 0.5 }", "geometry.tank.baffles.w_over_L", ["< 0.5"]),
    ("{ h_over_d = 0.4, width = 0.4 }", "geometry.tank.baffles.width", ["plates would meet"]),
    ("{ h_over_d = 0.4, width = 0.005 }", "geometry.tank.baffles.width", ["less than one spacing"]),
    ("{ h_over_d = 0.4, height = 0.1, w_over_L = 0.2 }", "geometry.tank.baffles",
     ["exactly one of h_over_d and height"]),
    ("{ w_over_L = 0.2 }", "geometry.tank.baffles", ["exactly one", "neither"]),
    ("{ h_over_d = 0.4, w_over_l = 0.2 }", "geometry.tank.baffles.w_over_l", ["did you mean 'w_over_L'"]),
    ("{ h_over_d = 0.4, w_over_L = 0.2, layers = 1 }", "geometry.tank.baffles.layers", [">= 2"]),
])
def test_geometry_that_does_not_fit_is_refused(baffles, path, words):
    with pytest.raises(CaseError) as caught:
        case_from_text(COARSE_TANK, [f"geometry.tank.baffles={baffles}"])
    assert caught.value.path == path
    for word in words:
        assert word in caught.value.message, caught.value.message


@pytest.mark.parametrize("override, path, words", [
    ("geometry.tank.fill_depth=0.6", "geometry.tank.fill_depth", ["deeper than the tank"]),
    ("case.spacing=0.03", "geometry.tank.width", ["not a whole number of spacings"]),
    ("geometry.tank.fill_depth=0.25", "geometry.tank.fill_depth", ["not a whole number"]),
    # found by the case-file fuzzer: a width whose cell count overflows to infinity
    ("geometry.tank.width=2.6e306", "geometry.tank.width", ["more than 1,000,000"]),
    ("geometry.tank.width=40000.0", "geometry.tank.width", ["more than 1,000,000"]),
])
def test_tank_that_does_not_fit_is_refused(override, path, words):
    with pytest.raises(CaseError) as caught:
        case_from_text(COARSE_TANK, [override])
    assert caught.value.path == path
    for word in words:
        assert word in caught.value.message


def test_relative_height_needs_a_fill_depth():
    with pytest.raises(CaseError) as caught:
        case_from_text(COARSE_TANK, [
            "geometry.tank.fill_depth=0.0",
            "geometry.blocks=[{ origin = [0.0, 0.0], size = [0.16, 0.16] }]",
            "geometry.tank.baffles={ h_over_d = 0.4, w_over_L = 0.2 }"])
    assert "fill_depth" in caught.value.message
