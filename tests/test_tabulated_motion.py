"""A tabulated motion: a harmonic motion given as a table drives the tank as the harmonic motion
does, and bad records are refused with the line named."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.errors import CaseError
from particleflow.core.state import FLUID
from particleflow.io.case_file import build_simulation, case_from_text

from cases import COARSE_TANK
from particleflow.testing import component

A, OMEGA = 0.02, 5.39


def _record(path, times, values, header="time,value"):
    lines = ["# a harmonic surge", header] + [f"{float(t)!r},{float(v)!r}" for t, v in zip(times, values)]
    path.write_text("\n".join(lines) + "\n")
    return str(path)


@pytest.fixture
def harmonic_file(tmp_path):
    times = np.linspace(0.0, 2.0, 2001)
    # eq. 10 with the tank placed at t = 0: displacement A (1 - cos omega t)
    return _record(tmp_path / "surge.csv", times, -A * np.cos(OMEGA * times))


def test_a_harmonic_motion_given_as_a_table_moves_points_as_the_harmonic_motion(harmonic_file):
    tabulated = component("motion", "tabulated", file=harmonic_file, quantity="surge")
    harmonic = component("motion", "harmonic", amplitude=A, omega=OMEGA)
    points = np.random.default_rng(0).uniform(0.0, 0.8, (20, 2))
    for t in np.random.default_rng(1).uniform(0.0, 2.0, 25):
        moved, velocity = tabulated.rigid_transform(t, points)
        expected, expected_velocity = harmonic.rigid_transform(t, points)
        assert np.allclose(moved, expected, rtol=0, atol=1e-9)
        assert np.allclose(velocity, expected_velocity, rtol=0, atol=1e-6 * A * OMEGA)


def test_the_walls_of_a_run_follow_the_table(harmonic_file):
    runs = {}
    for name, motion in (("table", f'{{ type = "tabulated", file = "{harmonic_file}" }}'),
                         ("harmonic", f"{{ type = \"harmonic\", amplitude = {A}, omega = {OMEGA} }}")):
        sim = build_simulation(case_from_text(COARSE_TANK, [f"motion={motion}",
                                                            "time.end=0.5"]))
        for _ in range(12):
            sim.step()
        runs[name] = sim.state.position[sim.state.kind != FLUID]
    assert np.allclose(runs["table"], runs["harmonic"], rtol=0, atol=1e-9)


def test_a_roll_table_turns_the_tank_about_its_centre(tmp_path):
    times = np.linspace(0.0, 1.0, 1001)
    path = _record(tmp_path / "roll.csv", times, -0.05 * np.cos(OMEGA * times))
    tabulated = component("motion", "tabulated", file=path, quantity="roll", centre=[0.4, 0.25])
    roll = component("motion", "roll", amplitude=0.05, omega=OMEGA, centre=[0.4, 0.25])
    points = np.random.default_rng(2).uniform(0.0, 0.8, (10, 2))
    for t in (0.1, 0.37, 0.9):
        assert np.allclose(tabulated.rigid_transform(t, points)[0],
                           roll.rigid_transform(t, points)[0], atol=1e-9)
        assert np.allclose(tabulated.rigid_transform(t, points)[1],
                           roll.rigid_transform(t, points)[1], atol=1e-6)


@pytest.mark.parametrize("lines, message", [
    (["time,value", "0.0,0.0", "0.1,abc", "0.2,0.0", "0.3,0.0"], "line 3"),
    (["0.0,0.0", "0.1,0.0", "0.1,0.0", "0.2,0.0", "0.3,0.0"], "line 3: time 0.1 does not increase"),
    (["0.0,0.0", "0.1,0.0,5", "0.2,0.0", "0.3,0.0"], "line 2: expected two finite numbers"),
    (["0.0,0.0", "0.1,nan", "0.2,0.0", "0.3,0.0"], "line 2: expected two finite numbers"),
    (["0.0,0.0", "0.1,0.0", "0.2,0.0"], "3 rows"),
    (["0.5,0.0", "0.6,0.0", "0.7,0.0", "0.8,0.0"], "must cover t = 0"),
])
def test_bad_records_are_refused_with_the_line_named(tmp_path, lines, message):
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(CaseError, match=message):
        component("motion", "tabulated", file=str(path))


def test_a_missing_file_and_a_run_past_the_record_are_refused(tmp_path, harmonic_file):
    with pytest.raises(CaseError, match="cannot read"):
        component("motion", "tabulated", file=str(tmp_path / "nowhere.csv"))
    with pytest.raises(CaseError, match="time.end"):
        case_from_text(COARSE_TANK, [f'motion={{ type = "tabulated", file = "{harmonic_file}" }}',
                                     "time.end=3.0"])
    with pytest.raises(CaseError, match="needs a record"):
        component("motion", "tabulated", quantity="surge")
