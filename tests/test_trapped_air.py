"""The trapped-air stage (scheme/air): pockets found on the occupancy grid, their gas followed
by the adiabatic law, a submerged pocket that holds where without air the void fills, and runs
without pockets left to the bit as they were."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.api import case_from_dict
from particleflow.core.errors import CaseError
from particleflow.probes.loops import lattice_sum
from particleflow.scheme.air.grid import occupancy, void_regions
from particleflow.scheme.air.pockets import Pocket, classify, follow
from particleflow.scheme.air.stage import TrappedAir
from particleflow.scheme.build import build_simulation

SPACING = 0.01


def _lattice_with_hole(width=20, height=20, hole=(8, 6, 4, 4)):
    """Particle centres of a width x height lattice (cells of SPACING) less a hole
    (x0, y0, w, h in cells), and a closed ring of three wall layers around it."""
    x0, y0, w, h = hole
    points = []
    for i in range(-3, width + 3):
        for j in range(-3, height + 3):
            inside = 0 <= i < width and 0 <= j < height
            in_hole = x0 <= i < x0 + w and y0 <= j < y0 + h
            if not inside or not in_hole:
                points.append(((i + 0.5) * SPACING, (j + 0.5) * SPACING))
    return np.array(points)


def _regions(position, cell=0.5, support=2.0):
    radius = support * SPACING
    origin = position.min(axis=0) - radius - 2 * cell * SPACING
    top = position.max(axis=0) + radius + 2 * cell * SPACING
    nx, ny = np.ceil((top - origin) / (cell * SPACING)).astype(int)
    phi = occupancy(position, origin, cell * SPACING, int(nx), int(ny), radius,
                    lattice_sum(radius, SPACING))
    return phi, void_regions(phi, 0.5)


def test_the_grid_finds_a_hole_with_its_area():
    phi, (label, cells, edge) = _regions(_lattice_with_hole())
    cell_area = (0.5 * SPACING) ** 2
    assert phi.max() < 1.1 and np.median(phi[phi > 0.9]) == pytest.approx(1.0, abs=0.03)
    kind = classify(cells, edge, cell_area, 4 * SPACING ** 2, closed=False)
    pockets = np.flatnonzero(kind >= 0)
    assert pockets.size == 1 and kind[edge].tolist() == [-1] * int(edge.sum())
    # the void (phi < 1/2) of a hole of 4 x 4 missing particles: about its 16 cells of l0^2
    assert cells[pockets[0]] * cell_area == pytest.approx(16 * SPACING ** 2, rel=0.25)
    # in a tank with a roof the largest region inside is the air above the water, vented
    assert (classify(cells, edge, cell_area, 4 * SPACING ** 2, closed=True) >= 0).sum() == 0


def test_voids_smaller_than_the_least_area_are_water():
    _, (label, cells, edge) = _regions(_lattice_with_hole(hole=(8, 8, 1, 1)))
    kind = classify(cells, edge, (0.5 * SPACING) ** 2, 4 * SPACING ** 2, closed=False)
    assert (kind >= 0).sum() == 0


def _pocket(volume, pressure, members, gamma=1.4, atmosphere=1e5):
    absolute = atmosphere + pressure
    return Pocket(absolute * volume ** gamma, volume, pressure, np.asarray(members))


def test_a_pocket_keeps_p_v_gamma_and_shares_its_gas_when_it_splits():
    owner = np.full(20, -1)
    last = [_pocket(1.0, 0.0, np.arange(10))]
    owner[:10] = 0
    (squeezed,) = follow(last, owner, [np.arange(10)], np.array([0.9]), 1.4,
                         1e5)
    assert squeezed.pressure == pytest.approx(1e5 * (1 / 0.9) ** 1.4 - 1e5, rel=1e-12)
    halves = follow(last, owner, [np.arange(5), np.arange(5, 10)], np.array([0.45, 0.45]), 1.4,
                    1e5)
    assert [h.pressure for h in halves] == pytest.approx([squeezed.pressure] * 2, rel=1e-12)
    # a region no last pocket borders is born at the open air's pressure
    (new,) = follow(last, owner, [np.arange(12, 20)], np.array([0.5]), 1.4,
                    1e5)
    assert new.pressure == 0.0


def test_pockets_that_merge_take_their_volume_weighted_pressure():
    owner = np.full(20, -1)
    owner[:10], owner[10:] = 0, 1
    last = [_pocket(1.0, 1000.0, np.arange(10)), _pocket(3.0, 0.0, np.arange(10, 20))]
    (merged,) = follow(last, owner, [np.arange(20)], np.array([4.0]), 1.4,
                       1e5)
    assert merged.pressure == pytest.approx(250.0, rel=1e-9)


def test_taper_must_exceed_full():
    with pytest.raises(CaseError, match="taper"):
        TrappedAir("stages.0", full=2.0, taper=1.0)


def _submerged_pocket(air: bool, end: float):
    """Water 0.2 m deep in a 0.2 m tank at l0 = 10 mm, a 40 mm square void with its centre
    120 mm under the surface."""
    table = {
        "case": {"name": "pocket", "spacing": SPACING},
        "time": {"dt": 5e-4, "end": end},
        "geometry": {"tank": {"width": 0.2, "height": 0.3},
                     "blocks": [{"origin": [0, 0], "size": [0.2, 0.06]},
                                {"origin": [0, 0.1], "size": [0.2, 0.1]},
                                {"origin": [0, 0.06], "size": [0.08, 0.04]},
                                {"origin": [0.12, 0.06], "size": [0.08, 0.04]}]},
        "probes": [{"type": "air-pocket", "name": "pressure"},
                   {"type": "air-pocket", "name": "volume", "quantity": "volume"}],
        "output": {"every": 0.05, "progress_every": 0.0},
    }
    if air:
        table["stages"] = [{"name": "trapped-air", "before": "pressure"}]
    return build_simulation(case_from_dict(table))


def _in_void(sim):
    x, z = sim.state.position[sim.fluid].T
    return int(((x > 0.085) & (x < 0.115) & (z > 0.065) & (z < 0.095)).sum())


def test_a_submerged_pocket_holds_at_the_hydrostatic_head():
    sim = _submerged_pocket(True, 0.06)
    pressure, volume, inside = [], [], []
    while sim.state.time < 0.06 - 1e-9:
        sim.step()
        pressure.append(sim.probe_values[0])
        volume.append(sim.probe_values[1])
        inside.append(_in_void(sim))
    pressure, volume = np.array(pressure), np.array(volume)
    head = 1000.0 * 9.81 * 0.12  # at the void's centre
    # the gas, born at 0, overshoots and swings about the head (a period of about 15 ms)
    assert np.mean(pressure[20:]) == pytest.approx(head, rel=0.3)
    assert volume.min() > 0.95 * volume[0] and max(inside) <= 2  # without air: 8 or more


def test_without_air_the_void_fills():
    sim = _submerged_pocket(False, 0.06)
    inside = []
    while sim.state.time < 0.06 - 1e-9:
        sim.step()
        inside.append(_in_void(sim))
    assert max(inside) >= 8 and sim.probe_values == [0.0, 0.0]


def test_without_pockets_the_stage_leaves_a_run_to_the_bit():
    from particleflow.testing import TINY_DAM_BREAK
    import tomllib

    table = tomllib.loads(TINY_DAM_BREAK)
    table["time"]["end"] = 0.02
    runs = []
    for stages in ([], [{"name": "trapped-air", "before": "pressure"}]):
        sim = build_simulation(case_from_dict({**table, "stages": stages}))
        for _ in range(40):
            sim.step()
        runs.append((sim.state.position.copy(), sim.state.pressure.copy()))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])


def test_the_pockets_go_through_a_checkpoint():
    stage = TrappedAir("stages.0")
    stage.pockets = [_pocket(2e-3, 350.0, [4, 9, 11], atmosphere=101325.0),
                     _pocket(1e-3, -20.0, [1, 2], atmosphere=101325.0)]
    again = TrappedAir("stages.0")
    again.restore_state(stage.checkpoint_state())
    assert [(p.constant, p.volume, p.members.tolist()) for p in again.pockets] == \
        [(p.constant, p.volume, p.members.tolist()) for p in stage.pockets]
    # the gauge pressure is not kept: it follows from p V^gamma and the volume
    assert [p.pressure for p in again.pockets] == pytest.approx([350.0, -20.0], abs=1e-6)
    bad = stage.checkpoint_state()
    bad["members"] = np.array([4, 9, -1, 1, 2])
    with pytest.raises(ValueError, match="trapped-air"):
        again.restore_state(bad)


def test_a_run_with_a_pocket_resumes_to_the_bit(tmp_path):
    from particleflow.io.checkpoint import read_checkpoint, restore_checkpoint, write_checkpoint

    sim = _submerged_pocket(True, 0.03)
    for _ in range(20):
        sim.step()
    path = write_checkpoint(tmp_path, sim)
    assert sim.air_pockets and sim.air_pockets[0].pressure != 0.0
    for _ in range(20):
        sim.step()
    again = _submerged_pocket(True, 0.03)
    restore_checkpoint(again, read_checkpoint(path))
    for _ in range(20):
        again.step()
    assert np.array_equal(sim.state.position, again.state.position)
    assert np.array_equal(sim.state.pressure, again.state.pressure)
    assert again.probe_values == sim.probe_values


def test_a_particle_far_from_the_water_is_named_not_gridded():
    from particleflow.core.errors import SimulationError

    sim = _submerged_pocket(True, 0.01)
    sim.step()
    ((_, stage),) = sim.pipeline.placed()
    sim.state.position[0] = (1.0e3, 1.0e3)
    with pytest.raises(SimulationError, match="trapped-air grid"):
        stage(sim)


def test_a_piece_cut_off_a_pocket_stays_its_own():
    from particleflow.scheme.air.pockets import attach_small

    # a 4 x 4 hole (x 8-11, y 6-9 in cells of l0), a 2 x 2 hole one particle away from it
    # (x 13-14, y 7-8: too small to be a pocket), and a 2 x 2 hole far away (x 2-3, y 15-16)
    points = _lattice_with_hole()
    cells_of = np.floor(points / SPACING).astype(int)
    gone = np.zeros(len(points), dtype=bool)
    for x0, y0 in ((13, 7), (2, 15)):
        gone |= (cells_of[:, 0] >= x0) & (cells_of[:, 0] < x0 + 2) & \
            (cells_of[:, 1] >= y0) & (cells_of[:, 1] < y0 + 2)
    position = points[~gone]
    radius, cell = 2.0 * SPACING, 0.5 * SPACING
    origin = position.min(axis=0) - radius - 2 * cell
    phi, (label, cells, edge) = _regions(position)
    kind = classify(cells, edge, cell * cell, 4 * SPACING ** 2, closed=False)
    assert (kind >= 0).sum() == 1 and (kind == -2).sum() == 2

    def at(x, y):  # the region of the cell at (x, y) m
        return label[int((x - origin[0]) / cell), int((y - origin[1]) / cell)]

    attach_small(label, kind, origin, cell, 2.0 * SPACING)
    assert kind[at(0.14, 0.08)] == 0 and kind[at(0.03, 0.16)] == -2
