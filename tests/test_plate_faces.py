"""The two faces of a baffle plate (core/faces.py): no pair reaches through a plate, the fluid
beside a plate sees a full neighbourhood of its own face's particles, and a plate's wall
particles count the plate behind them once."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.loops import number_density
from particleflow.core.neighbors import find_neighbors
from particleflow.core.state import DUMMY, FLUID, WALL
from particleflow.geometry import shapes
from particleflow.io.case_file import build_simulation, load_case

from cases import EXAMPLES

BAFFLED_20MM = ["case.spacing=0.02", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
                "time.dt=1e-3", "time.end=0.01", "motion.amplitude=0.01",
                "output.progress_every=0"]
WIDE = ["components.gradient.type=quintic-pair", "components.boundary.pressure_layers=2"]


def _baffled(extra):
    case = load_case(EXAMPLES / "fig4" / "baffles_h0.4_w0.2.toml", BAFFLED_20MM + extra)
    sim = build_simulation(case)
    sim.step()  # the walls moved: the faces follow the tank
    return sim


@pytest.mark.parametrize("carrying, twins", [(1, 0), (2, 1)])
def test_a_row_both_faces_need_is_laid_out_twice(carrying, twins):
    columns = 6
    position, kind, face, offset = shapes.baffles(0.8, 0.02, 0.1, columns * 0.02, 3, carrying)
    per_plate = 3 * columns + twins * (columns - carrying)
    assert position.shape == (2 * per_plate, 2)
    _, copies = np.unique(np.round(position / 0.01).astype(int), axis=0, return_counts=True)
    assert (copies <= 2).all() and (copies == 2).sum() == 2 * twins * (columns - carrying)
    assert (np.abs(face) == 2).sum() == 2 * 2 * twins * (columns - carrying)
    # a face's particles lie on its side of the mid-plane (the twins on it)
    assert (offset[face > 0] >= 0).all() and (offset[face < 0] <= 0).all()
    assert (offset[np.abs(face) == 2] == 0).all()
    # the tip columns belong to no face and carry pressure; so does a dummy core
    column = np.round(np.minimum(position[:, 0], 0.8 - position[:, 0]) / 0.02 - 0.5)
    tip = columns - column <= carrying
    assert (face[tip] == 0).all() and (kind[tip] == WALL).all()
    assert ((face[~tip] == 0) == (kind[~tip] == DUMMY)).all()


@pytest.mark.parametrize("extra", [[], WIDE])
def test_no_pair_reaches_through_a_plate(extra):
    sim = _baffled(extra)
    state, lists = sim.state, sim.neighbors
    owner = np.repeat(np.arange(state.count), np.diff(lists.indptr))
    other = lists.indices.astype(np.int64)
    pairs = set(zip(owner.tolist(), other.tolist()))
    assert all((j, i) in pairs for i, j in pairs)  # still symmetric
    both_faced = (state.face[owner] != 0) & (state.face[other] != 0)
    assert (np.sign(state.face[owner][both_faced]) == np.sign(state.face[other][both_faced])).all()
    # a fluid particle sees a face only from that face's side of the plate
    faced = (state.kind[owner] == FLUID) & (state.face[other] != 0)
    up = state.position[owner[faced], 1] - state.position[other[faced], 1] \
        + state.face_offset[other[faced]]
    assert ((up >= 0) == (state.face[other[faced]] > 0)).all()
    assert faced.any()


def test_the_fluid_above_a_plate_sees_a_full_neighbourhood_of_its_own_face():
    sim = _baffled(WIDE)
    state = sim.state
    re = sim.settings.radii["gradient"]
    top = state.position[state.face > 0, 1].max()
    fluid = np.flatnonzero(state.kind == FLUID)
    # one spacing above the left plate's fourth of eight columns (away from tip and root)
    above = state.position[fluid] - [0.07, top + 0.02]
    i = fluid[np.argmin(np.hypot(*above.T))]
    assert np.hypot(*(state.position[i] - [0.07, top + 0.02])) < 1e-3
    seen = sim.neighbors.of(i).astype(np.int64)
    seen = seen[np.hypot(*(state.position[seen] - state.position[i]).T) < re]
    lattice = [(a, b) for a in range(-3, 4) for b in range(-3, 4)
               if 0 < a * a + b * b < (re / 0.02) ** 2]
    assert seen.size == len(lattice)  # every lattice site once: no twin seen twice
    assert (state.face[seen] >= 0).all() and (state.face[seen] != 0).sum() == 8
    assert sim.carries[seen].all()  # the plate's second row carries this side's pressure


@pytest.mark.parametrize("extra", [[], WIDE])
def test_plate_walls_count_the_plate_behind_them_once(extra):
    sim = _baffled(extra)
    state = sim.state
    re = sim.settings.radii["number_density"]
    solid = state.kind != FLUID
    # the solid particles alone, with every twin but one taken out: the plate as one body
    single = solid & (state.face != -2)
    everything = find_neighbors(state.position[single], sim.settings.search_radius)
    full = number_density(state.position[single], everything, re, sim.kernel)
    solid_only = _restricted(sim.neighbors, solid), _restricted(sim.hidden_neighbors, solid)
    counted = sum(number_density(state.position, part, re, sim.kernel) for part in solid_only)
    plate = np.flatnonzero(single & (state.face != 0))
    index_in_single = np.cumsum(single) - 1
    assert np.allclose(counted[plate], full[index_in_single[plate]], rtol=1e-12)


def _restricted(lists, members):
    """The pairs of ``lists`` between ``members`` only."""
    from particleflow.core.neighbors import Neighbors

    owner = np.repeat(np.arange(lists.indptr.size - 1), np.diff(lists.indptr))
    keep = members[owner] & members[lists.indices.astype(np.int64)]
    counts = np.bincount(owner[keep], minlength=lists.indptr.size - 1)
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(lists.indptr.dtype)
    return Neighbors(indptr, lists.indices[keep], lists.radius)


def test_a_wall_probe_beside_a_plate_reads_its_own_side_only():
    from particleflow.probes.pressure import PressureProbe

    sim = _baffled(WIDE)
    state = sim.state
    top = state.position[state.face > 0, 1].max() + 0.01  # the plate's top face, tank frame
    bottom = state.position[state.face < 0, 1].min() - 0.01
    state.pressure[:] = 0.0
    state.pressure[state.face < 0] = 1e6  # the bottom face, its twins included
    values = sim_values(sim)
    above = PressureProbe({"name": "above", "type": "pressure", "position": [0.8, top + 0.005],
                           "radius": 2.1}, values)
    below = PressureProbe({"name": "below", "type": "pressure",
                           "position": [0.8, bottom - 0.005], "radius": 2.1}, values)
    assert above.read(sim) == 0.0  # the twins 1.25 l0 beneath the point are the other side's
    assert below.read(sim) > 1e5


def sim_values(sim):
    return {"case": {"spacing": sim.settings.spacing},
            "geometry": {"tank": {"width": 0.8, "height": 0.5}}}


@pytest.mark.parametrize("boundary", ["wall-dummy", "mirror"])
def test_a_baffled_run_resumes_from_a_checkpoint_to_the_bit(tmp_path, boundary):
    from particleflow.io.checkpoint import read_checkpoint, restore_checkpoint, write_checkpoint

    def build():
        return build_simulation(load_case(EXAMPLES / "fig4" / "baffles_h0.4_w0.2.toml",
                                          BAFFLED_20MM + WIDE
                                          + [f"components.boundary.type={boundary}"]))

    whole = build()
    for _ in range(10):
        whole.step()
    path = write_checkpoint(tmp_path, whole)
    for _ in range(10):
        whole.step()
    resumed = build()
    restore_checkpoint(resumed, read_checkpoint(path))
    for _ in range(10):
        resumed.step()
    assert np.array_equal(resumed.state.position, whole.state.position)
    assert resumed.probe_values == whole.probe_values


def test_a_pressure_probe_inside_a_plate_says_so(tmp_path):
    import json

    from particleflow.io.runner import run_case

    # at h/d = 0.2 the three-row plate of 8 mm spans 40-64 mm: the paper's P1 (52.5 mm) inside
    case = load_case(EXAMPLES / "fig4" / "baffles_h0.4_w0.2.toml",
                     ["case.spacing=0.008", "geometry.tank.height=0.496", "time.dt=2e-4",
                      "time.end=0.0004", "output.plots=false",
                      "geometry.tank.baffles={ h_over_d = 0.2, w_over_L = 0.2 }"])
    import io
    stream = io.StringIO()
    run_case(case, tmp_path / "run", progress=True, stream=stream)
    notices = json.loads((tmp_path / "run" / "manifest.json").read_text())["notices"]
    assert len(notices) == 1 and notices[0].startswith("probe P1:") and "inside" in notices[0]
    assert "note: probe P1:" in stream.getvalue()
    # at h/d = 0.4 (plate 88-112 mm) no probe is inside: P2 at 115 mm is 3 mm above it
    sim = build_simulation(load_case(EXAMPLES / "fig4" / "baffles_h0.4_w0.2.toml",
                                     ["case.spacing=0.008", "geometry.tank.height=0.496"]))
    assert not [p.notice for p in sim.probes if getattr(p, "notice", None)]


def test_the_tank_wall_behind_a_plate_root_carries_only_within_reach_of_fluid():
    # the second layer behind the root lies 2 sqrt(2) l0 from the nearest cell fluid can take,
    # just beyond 2.8 l0: as a wall particle it turned wet and dry every step (365 Pa at P1)
    sim = build_simulation(load_case(EXAMPLES / "fig4" / "baffles_h0.4_w0.2.toml",
                                     BAFFLED_20MM + WIDE))
    state = sim.state
    ref = state.reference_position
    plate = state.face != 0
    low, high = ref[plate, 1].min(), ref[plate, 1].max()
    middle = 0.5 * (low + high)
    second = np.isclose(ref[:, 0], -0.03) & (state.face == 0)
    behind = second & np.isclose(ref[:, 1], middle)
    assert behind.sum() == 1 and state.kind[behind][0] == DUMMY
    away = second & (np.abs(ref[:, 1] - middle) > 0.1) & (ref[:, 1] > 0.0) & (ref[:, 1] < 0.5)
    assert away.any() and (state.kind[away] == WALL).all()
