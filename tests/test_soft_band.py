"""The combined surface test's soft band (`band = "soft"`): the doubtful band's rows stay free
and are pulled to P = 0 by a share that is continuous in n*/n0, so no PPE row changes by a
whole condition in one step (docs/theory.md, "Single-step strikes")."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from particleflow.core.bundles import SurfaceInputs
from particleflow.core.sparse import FactoredMatrix
from particleflow.core.state import FLUID, WALL
from particleflow.io.case_file import build_simulation, load_case
from particleflow.models.free_surface.combined import CombinedSurface
from particleflow.scheme import stages
from particleflow.scheme.simulation import single_threaded_blas

from cases import EXAMPLES

STILL_20MM = ["case.spacing=0.02", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
              "time.dt=1e-3", "motion.amplitude=0", "output.progress_every=0"]

N0 = 4.0  # a power of two: n* / n0 gives back the ratio exactly


def _inputs(ratio, kind=None):
    ratio = np.asarray(ratio, dtype=np.float64)
    kind = np.full(ratio.size, FLUID, dtype=np.int8) if kind is None else kind
    return SurfaceInputs(np.zeros((ratio.size, 2)), ratio * N0, None, kind, 0.021, N0, None, 1.0)


def test_the_flags_band_gives_no_share():
    assert CombinedSurface().band_share(_inputs([0.9])) is None


@settings(max_examples=50, deadline=None)
@given(ratios=st.lists(st.floats(0.0, 1.5), min_size=2, max_size=20),
       low=st.floats(0.5, 0.85), width=st.floats(0.02, 0.3))
def test_the_soft_share_is_continuous_in_the_number_density_and_spans_the_band(ratios, low,
                                                                                 width):
    model = CombinedSurface(band="soft", beta_low=low, beta_high=min(low + width, 1.0))
    high = model.beta_high
    share = model.band_share(_inputs(ratios))
    ratios = np.asarray(ratios)
    assert np.all((share >= 0.0) & (share <= 1.0))
    assert np.all(share[(ratios >= high) | (ratios < low)] == 0.0)
    # Lipschitz in n*/n0 inside the band, with the band's slope; 1 at its lower edge
    inside = (ratios >= low) & (ratios < high)
    a, b = np.meshgrid(np.flatnonzero(inside), np.flatnonzero(inside))
    slope = 1.0 / (high - low)
    assert np.all(np.abs(share[a] - share[b]) <= slope * np.abs(ratios[a] - ratios[b]) + 1e-12)
    assert model.band_share(_inputs([low]))[0] > 1.0 - 1e-12
    assert model.band_share(_inputs([high - 1e-9]))[0] < 1e-6


def test_walls_take_no_share():
    kind = np.array([FLUID, WALL], dtype=np.int8)
    share = CombinedSurface(band="soft").band_share(_inputs([0.9, 0.9], kind))
    assert share[0] > 0.0 and share[1] == 0.0


def test_a_band_row_alone_takes_its_free_value_times_one_minus_its_share():
    diagonal = np.array([4.0, 2.0, 3.0])
    matrix = FactoredMatrix(None, np.diag(diagonal))
    share = np.array([0.0, 0.25, 0.999999])
    matrix.add_diagonal(stages._band_pull(matrix, share, np.ones(3, dtype=np.bool_)))
    rhs = np.array([8.0, 8.0, 9.0])
    solution = rhs / matrix.diagonal()
    assert np.allclose(solution[:2], (1.0 - share[:2]) * rhs[:2] / diagonal[:2])
    # at the band's lower edge a row is as good as a Dirichlet one
    assert solution[2] < 1e-3 * rhs[2] / diagonal[2]


def test_still_water_has_no_particle_in_the_band_and_runs_as_with_flags():
    # the row under a flat surface has n*/n0 = 0.99, the surface row 0.67: the band is empty,
    # so the soft band changes nothing where the water is calm
    pressures = []
    for band in ("flags", "soft"):
        sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", STILL_20MM + [
            "time.end=0.05", f"components.free_surface.band={band}"]))
        with single_threaded_blas():
            while not sim.finished:
                sim.step()
                if band == "soft":
                    assert not (sim.surface_share > 0.0).any()
        pressures.append(sim.state.pressure.copy())
    assert np.array_equal(pressures[0], pressures[1])


VIOLENT_20MM = STILL_20MM[:4] + ["time.end=2.4", "motion.amplitude=0.04"]


def _peak_pressure(band: str, dt: float) -> float:
    """The 99th percentile, over the steps after 1.5 s, of the fluid's largest pressure."""
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", VIOLENT_20MM + [
        f"time.dt={dt}", f"components.free_surface.band={band}"]))
    largest = []
    with single_threaded_blas():
        while not sim.finished:
            sim.step()
            if sim.state.time > 1.5:
                largest.append(sim.state.pressure[sim.fluid].max())
    return float(np.percentile(largest, 99))


@pytest.mark.slow
def test_with_the_soft_band_the_splashs_pressure_peaks_do_not_follow_one_over_dt():
    # a particle's row turning from Dirichlet to free removes its approach dv in one step,
    # P ~ rho dv l0 / dt: with flags the peaks nearly double when dt halves; the soft band
    # brings the condition in as n* rises through the band, over a time the flow sets, so its
    # peaks settle as dt falls (one realisation each: 18.5 -> 32.1 kPa with flags, 10.4 ->
    # 13.8 -> 13.2 kPa with the soft band at 1e-3, 5e-4, 2.5e-4 s; docs/theory.md)
    assert _peak_pressure("flags", 5e-4) / _peak_pressure("flags", 1e-3) > 1.5
    soft = [_peak_pressure("soft", dt) for dt in (1e-3, 5e-4, 2.5e-4)]
    assert soft[1] / soft[0] < 1.5
    assert soft[2] / soft[1] < 1.15


def _still_step(share_of=None, overrides=()):
    """The 20 mm still tank after 5 steps, one more step with ``share_of(sim)`` as the
    free-surface model's band share (None: the model's own), and the particles it names."""
    sim = build_simulation(load_case(EXAMPLES / "sloshing_coarse.toml", STILL_20MM + [
        "time.end=1.0", "components.free_surface.band=soft", *overrides]))
    with single_threaded_blas():
        for _ in range(5):
            sim.step()
        if share_of is not None:
            share = share_of(sim)
            sim.free_surface.band_share = lambda inputs: share
        sim.step()
    return sim


def _mid_depth(sim):
    """Three fluid particles at mid-depth in the middle of the tank."""
    position = sim.state.position
    fluid = np.flatnonzero(sim.fluid)
    distance = np.hypot(position[fluid, 0] - 0.4, position[fluid, 1] - 0.12)
    return fluid[np.argsort(distance)[:3]]


def test_the_pressure_stage_pulls_a_band_row_to_zero_and_a_zero_share_changes_nothing():
    # the stage's wiring, not the model: rows given a share near 1 stay free rows of the PPE
    # (their flags untouched) and come out near P = 0; an all-zero share is the flags' PPE
    plain = _still_step()
    chosen = _mid_depth(plain)

    def near_one(sim):
        share = np.zeros(sim.state.count)
        share[chosen] = 1.0 - 1e-9
        return share

    pulled = _still_step(near_one)
    zero = _still_step(lambda sim: np.zeros(sim.state.count))
    assert np.all(plain.state.pressure[chosen] > 1000.0)  # rho g (d - z) at 0.12 m: 1177 Pa
    assert not pulled.state.surface[chosen].any()
    assert np.all(np.abs(pulled.state.pressure[chosen]) < 1e-3 * plain.state.pressure[chosen])
    assert np.array_equal(zero.state.pressure, plain.state.pressure)


def _below_the_surface(sim):
    """Three fluid particles of the row beneath the surface row, mid-tank."""
    position = sim.state.position
    fluid = np.flatnonzero(sim.fluid & ~sim.state.surface)
    top = position[fluid, 1].max()
    row = fluid[np.abs(position[fluid, 1] - top) < 1e-9]
    return row[np.argsort(np.abs(position[row, 0] - 0.4))[:3]]


def _targets(sim, chosen):
    """t_i = (S P)_i: what the surface model extrapolates for ``chosen`` as surface
    particles, from this step's pressure (the band's and the surface's left out)."""
    state = sim.state
    band = np.zeros(state.count, dtype=np.bool_)
    band[chosen] = True
    dirichlet = state.surface & ~sim.fluid & ~sim.waterline
    fluid_surface = state.surface & (sim.fluid | sim.waterline) & ~dirichlet
    extrapolated = sim.surface_pressure.extrapolation(sim, fluid_surface | band, dirichlet)
    rows = sim.pressure_particles
    return (extrapolated @ state.pressure[rows])[sim.pressure_row[chosen]]


@pytest.mark.parametrize("surface_pressure", ["extrapolated", "zero"])
def test_a_band_row_pulled_to_the_surface_takes_the_surfaces_value_at_share_one(
        surface_pressure):
    # band_target = "surface": at share 1 the row is the surface's own condition, P = S P
    # (with the zero surface model, P = 0, the zero target's PPE to the bit)
    def _run(target, share_of=None):
        return _still_step(share_of, [f"components.free_surface.band_target={target}",
                                      f"components.surface_pressure.type={surface_pressure}"])

    chosen = _below_the_surface(_run("zero"))

    def near_one(sim):
        share = np.zeros(sim.state.count)
        share[chosen] = 1.0 - 1e-9
        return share

    to_zero, to_surface = _run("zero", near_one), _run("surface", near_one)
    if surface_pressure == "zero":
        assert np.array_equal(to_surface.state.pressure, to_zero.state.pressure)
        return
    target = _targets(to_surface, chosen)
    assert np.all(target > 20.0)  # about rho g l0 / 2 = 98 Pa at 20 mm
    assert np.all(np.abs(to_surface.state.pressure[chosen] - target) < 1e-2 * target)
    assert np.all(np.abs(to_zero.state.pressure[chosen]) < 1e-2 * target)
    # a zero share is the flags' PPE with either target
    untouched = [_run(t, lambda sim: np.zeros(sim.state.count)).state.pressure
                 for t in ("zero", "surface")]
    assert np.array_equal(untouched[0], untouched[1])
