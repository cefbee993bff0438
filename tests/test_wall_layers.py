"""The wall-dummy boundary's pressure-carrying layers: as many as a case asks for, the dummies
behind them still filling every radius, and the gradient sees them (docs/case-files.md).

A gradient radius beyond 2 l0 (the `quintic-pair` gradient wants 2.8 l0) reaches the second
layer behind a wall from the fluid next to it; with one carrying layer that fluid's gradient is
one-sided there, and the column next to the wall slid along it in still water (0.05 m/s within
0.3 s at 8 mm) where with two layers it stays at rest (docs/theory.md)."""

from __future__ import annotations

import numpy as np

from particleflow.core.state import DUMMY, FLUID, WALL
from particleflow.io.case_file import build_simulation, load_case

from cases import EXAMPLES

TANK_20MM = ["case.spacing=0.02", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
             "time.dt=1e-3", "time.end=0.01", "motion.amplitude=0", "output.progress_every=0",
             "components.boundary.type=wall-dummy"]


def _rows_left_of_the_tank(extra):
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", TANK_20MM + extra))
    state = sim.state
    # the particles beside the tank's left wall at mid-depth, from the fluid outwards
    band = np.abs(state.position[:, 1] - 0.11) < 1e-9
    order = np.argsort(-state.position[band, 0])
    kinds = state.kind[band][order]
    x = state.position[band, 0][order]
    left = x < 0.0
    return kinds[left], sim.carries[band][order][left], sim


def test_as_many_pressure_layers_as_the_gradient_reaches_by_default_and_one_when_asked():
    kinds, carries, _ = _rows_left_of_the_tank([])  # quintic-pair at 2.8 l0: two
    assert (kinds[:2] == WALL).all() and (kinds[2:] == DUMMY).all()
    assert carries[:2].all() and not carries[2:].any()
    kinds1, carries1, _ = _rows_left_of_the_tank(["components.boundary.pressure_layers=1"])
    assert kinds1[0] == WALL and (kinds1[1:] == DUMMY).all()
    assert carries1[0] and not carries1[1:].any()
    # behind the last carrying layer the dummies still fill a wall particle's number-density
    # radius (2.1 l0: two layers), and the fluid's 2.8 l0 gradient radius: four layers with
    # two carrying, three with one (the dummies' pressure enters no gradient)
    assert kinds.size == 4 and kinds1.size == 3


def _carried_weight_next_to_the_wall(extra):
    """The gradient's pair-weight sum over carrying neighbours, over n0, for the fluid particle
    next to the left wall at mid-depth."""
    _, _, sim = _rows_left_of_the_tank(extra)
    state = sim.state
    hood = sim.neighbourhood("gradient")
    weight = sim.gradient.pair_weight(sim.kernel)
    fluid = np.flatnonzero(sim.fluid)
    i = fluid[np.argmin(np.hypot(state.position[fluid, 0], state.position[fluid, 1] - 0.11))]
    r = np.hypot(*(state.position[sim.carries] - state.position[i]).T)
    r = r[(r > 0.0) & (r < hood.re)]
    return sum(weight(x, hood.re) for x in r) / hood.n0


def test_two_layers_fill_the_quintic_pair_gradient_radius_next_to_the_wall():
    quintic = ["components.gradient.type=quintic-pair", "influence_radius.gradient=2.8"]
    # the tank is 0.5 l0 from the fluid's first column: carriers at 1 and 2 l0 are in reach
    assert _carried_weight_next_to_the_wall(quintic + ["components.boundary.pressure_layers=1"]
                                            ) < 0.99
    full = _carried_weight_next_to_the_wall(quintic + ["components.boundary.pressure_layers=2"])
    assert abs(full - 1.0) < 1e-9


def _corner_kind(extra):
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", TANK_20MM + extra))
    corner = np.flatnonzero(np.all(np.abs(sim.state.position + 0.03) < 1e-9, axis=1))
    return int(sim.state.kind[corner[0]])


def test_the_inner_layers_corners_carry_pressure_only_within_the_gradients_radius():
    # the second layer's corner lies 2 sqrt(2) l0 from the nearest fluid lattice site: out of
    # a 2.8 l0 radius (a dummy, so it cannot turn wet and dry), in a 2.9 l0 one
    quintic = ["components.gradient.type=quintic-pair", "components.boundary.pressure_layers=2"]
    assert _corner_kind(quintic) == DUMMY
    assert _corner_kind(quintic + ["influence_radius.gradient=2.9"]) == WALL
    assert _corner_kind(["components.boundary.pressure_layers=1"]) == DUMMY  # one layer


def test_the_gradient_radius_follows_the_gradient_unless_the_case_gives_one():
    def radius(extra):
        return load_case(EXAMPLES / "sloshing_coarse.toml", TANK_20MM + extra
                         ).values["influence_radius"]["gradient"]
    assert radius([]) == 2.8  # the default gradient, quintic-pair
    assert radius(["components.gradient.type=wendland-pair"]) == 2.1
    assert radius(["components.gradient.type=quintic-pair"]) == 2.8
    assert radius(["components.gradient.type=quintic-pair", "influence_radius.gradient=2.6"]) == 2.6


def test_automatic_pressure_layers_reach_the_gradient_radius():
    for extra, layers in ((["components.gradient.type=quintic-pair"], 2),
                          (["influence_radius.gradient=2.1"], 2),
                          (["influence_radius.gradient=1.9"], 1)):
        case = load_case(EXAMPLES / "sloshing_coarse.toml",
                         TANK_20MM + extra + ["components.boundary.pressure_layers=0"])
        radii = {use: ratio * 0.02 for use, ratio in case.values["influence_radius"].items()}
        assert case.components["boundary"].layers(0.02, radii)[0] == layers
