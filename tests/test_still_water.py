"""Still water in the paper's tank at 20 mm for 2 s: the default models keep it calm, the
paper's own (eq. 3 kernel in eq. 4, the vector surface test, the Laplacian PPE) do not; and
the wall pressure does not jump from one step to the next.

Measured mean fluid speed at 2.0 s: default 7.5e-5 m/s (mirror walls; wall-dummy walls with
the same projection 3.7e-4, and 0.0007 with the 'pressure' blend, the defaults before
2026-12-22); with P = 0 on the surface particles (`surface_pressure` `zero`) 0.033, and with
eq. 7's density term everywhere as well (the defaults before the surface was moved half a
spacing out) 0.059 (0.019 with the 'pressure' blend, whose Laplacian share damps the surface's
noise the increment blend lets through); paper preset 0.12 m/s.
The paper's models fail the bound of 0.05 m/s, the surface at the particles the calm bound of
0.004 m/s (docs/theory.md, "The free-surface pressure")."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.core.state import FLUID
from particleflow.io.case_file import build_simulation, load_case
from particleflow.scheme.simulation import single_threaded_blas

from cases import EXAMPLES

STILL_20MM = ["case.spacing=0.02", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
              "time.dt=1e-3", "time.end=2.0", "motion.amplitude=0", "output.progress_every=0"]
BOUND = 0.05
CALM = 0.004


def _run(extra):
    """Mean fluid speed at the end, and the largest step-to-step change of P1 after the
    first 10 steps (Pa)."""
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", STILL_20MM + extra))
    column = [p.name for p in sim.probes].index("P1")
    p1 = []
    with single_threaded_blas():
        while not sim.finished:
            sim.step()
            p1.append(sim.probe_values[column])
    fluid = sim.state.kind == FLUID
    jump = float(np.abs(np.diff(p1))[10:].max())
    return float(np.linalg.norm(sim.state.velocity[fluid], axis=1).mean()), jump


def _mean_speed_at_the_end(extra):
    return _run(extra)[0]


@pytest.fixture(scope="module")
def default_run():
    return _run([])


def test_still_water_stays_calm_with_the_default_models(default_run):
    assert default_run[0] < CALM


def test_the_wall_pressure_does_not_jump_in_still_water(default_run):
    # measured: 0.013 Pa with the default (mirror) walls, 0.07 Pa with wall-dummy's; with
    # wall-dummy walls, Koshizuka's number-density dry test (its waterline wall particles flip
    # between P = 0 and a PPE unknown while water presses on them) and the 'pressure' blend,
    # 6.3 Pa (the quintic pair's default) and 33 Pa (the Wendland pair's at 2.1 l0;
    # docs/validation.md, "Wet and dry walls"); the increment blend, whose steady pressure is
    # the exact projection's, brings that down to 0.08 Pa
    assert default_run[1] < 1.0
    assert _run(["components.boundary.type=wall-dummy", "components.projection.blend=pressure",
                 "components.boundary.dry_test=number-density"])[1] > 5.0


def test_still_water_with_the_surface_at_the_particles_fails_the_calm_bound():
    # the defaults before 2026-12-17: eq. 7's density term everywhere, P = 0 on the surface
    speed = _mean_speed_at_the_end(["components.surface_pressure.type=zero",
                                    "components.source.type=mixed",
                                    "components.source.near_surface=correct"])
    assert speed > CALM


def test_the_papers_models_fail_the_still_water_bound():
    assert _mean_speed_at_the_end(["scheme.preset=paper"]) > BOUND
