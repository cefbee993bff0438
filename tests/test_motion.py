"""The tank's walls follow the prescribed motion exactly inside a running simulation."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.state import FLUID
from particleflow.io.case_file import build_simulation, case_from_text

from cases import COARSE_TANK

A, OMEGA = 0.02, 5.39


def run(motion_overrides, steps=12):
    case = case_from_text(COARSE_TANK, motion_overrides)
    sim = build_simulation(case)
    wall = sim.state.kind != FLUID
    start = sim.state.position[wall].copy()
    for _ in range(steps):
        sim.step()
    return sim, wall, start


def test_walls_follow_the_harmonic_motion_exactly():
    sim, wall, start = run(["motion.type=harmonic", f"motion.amplitude={A}",
                            f"motion.omega={OMEGA}"])
    t = sim.state.time
    # x = -A cos(omega t), the tank placed at x = -A at t = 0
    shift = -A * np.cos(OMEGA * t) - (-A)
    assert np.array_equal(sim.state.position[wall][:, 1], start[:, 1])
    assert np.allclose(sim.state.position[wall][:, 0], start[:, 0] + shift, rtol=0, atol=1e-15)
    assert np.allclose(sim.state.velocity[wall][:, 0], A * OMEGA * np.sin(OMEGA * t),
                       rtol=0, atol=1e-15)
    assert np.all(sim.state.velocity[wall][:, 1] == 0.0)


def test_roll_keeps_the_tank_rigid_and_turns_it_by_theta():
    sim, wall, start = run(["motion.type=roll", "motion.amplitude=0.1", "motion.omega=5.0",
                            "motion.centre=[0.4, 0.25]"], steps=20)
    moved = sim.state.position[wall]
    sample = np.random.default_rng(0).choice(len(start), 200, replace=False)
    before = np.linalg.norm(start[sample, None] - start[None, sample], axis=-1)
    after = np.linalg.norm(moved[sample, None] - moved[None, sample], axis=-1)
    assert np.allclose(after, before, rtol=0, atol=1e-12)
    theta = 0.1 * (1 - np.cos(5.0 * sim.state.time))
    arm0, arm1 = start[sample] - [0.4, 0.25], moved[sample] - [0.4, 0.25]
    turned = np.arctan2(arm1[:, 1], arm1[:, 0]) - np.arctan2(arm0[:, 1], arm0[:, 0])
    assert np.allclose(np.angle(np.exp(1j * turned)), theta, atol=1e-12)
    speed = np.linalg.norm(sim.state.velocity[wall][sample], axis=1)
    rate = 0.1 * 5.0 * np.sin(5.0 * sim.state.time)
    assert np.allclose(speed, abs(rate) * np.linalg.norm(arm1, axis=1), rtol=1e-12)
    assert theta > 1e-4 and sim.motion.to_tank_frame(sim.state.time, moved) == pytest.approx(start)


def test_a_direction_of_the_wrong_length_is_refused():
    from particleflow.core.errors import CaseError

    for direction in ("[1.0, 0.0, 1.0]", "[1.0]"):
        with pytest.raises(CaseError, match="motion.direction"):
            case_from_text(COARSE_TANK, ["motion.type=harmonic", f"motion.direction={direction}"])
