"""The contract of every family, checked for every registered implementation (plugins included)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings, strategies as st

from cases import lattice_disorder
from particleflow.core.interfaces import (FAMILIES, CollisionInputs, Neighbourhood, SourceInputs,
                                         SurfaceInputs, WallInputs)
from particleflow.core.lattice import (laplacian_lambda, reference_number_density,
                                       surface_vector_norm)
from particleflow.core.loops import neighbours_of, number_density, surface_neighbours
from particleflow.core.sparse import FactoredMatrix
from particleflow.core.state import DUMMY, FLUID, WALL

from particleflow.testing import (REGISTRY, component, find_neighbors, interior, lattice,
                                 neighbourhood, registered)

SPACING = 0.01


def test_every_family_has_a_registered_model():
    for family in FAMILIES:
        assert registered(family), family


@pytest.mark.parametrize("family", list(FAMILIES))
def test_every_model_builds_with_its_defaults_and_describes_itself(family):
    for name in registered(family):
        model = component(family, name)
        assert model.describe()["type"] == name
        assert isinstance(model, FAMILIES[family])


@pytest.mark.parametrize("family", list(FAMILIES))
def test_a_parameters_value_for_earlier_runs_is_one_it_accepts(family):
    # Param.absent stands in for a key an earlier run's manifest lacks: a value the parameter
    # would refuse could never have been what that run ran with
    from particleflow.core.params import NOT_SAID

    for name in registered(family):
        for key, param in REGISTRY.get(family, name).params.items():
            if param.absent is not NOT_SAID:
                param.validate(f"{family}.{name}.{key}", param.absent)


@pytest.mark.parametrize("name", registered("kernel"))
@settings(max_examples=60, deadline=None)
@given(re=st.floats(1e-3, 1.0), fractions=st.lists(st.floats(0.0, 2.0), min_size=2, max_size=20))
def test_kernel_contract(name, re, fractions):
    kernel = component("kernel", name)
    r = np.sort(np.array(fractions)) * re
    w = kernel(r, re)
    assert np.all(w >= 0.0)
    assert np.all(w[r >= re] == 0.0)
    inside = r < re
    assert np.all(np.diff(w[inside]) <= 1e-12 * max(1.0, w[inside].max(initial=0.0)))
    assert kernel(np.array([re]), re)[0] == 0.0


@pytest.mark.parametrize("name", registered("kernel"))
@settings(max_examples=40, deadline=None)
@given(re=st.floats(1e-3, 1.0), fractions=st.lists(st.floats(0.05, 0.95), min_size=1, max_size=10))
def test_kernel_derivative_is_the_slope_of_the_weight(name, re, fractions):
    kernel = component("kernel", name)
    if kernel.derivative is None:
        pytest.skip(f"{name} declares no derivative")
    r = np.array(fractions) * re
    step = 1e-6 * re
    quotient = (kernel(r + step, re) - kernel(r - step, re)) / (2.0 * step)
    slope = kernel.slope(r, re)
    assert np.allclose(slope, quotient, rtol=1e-5, atol=1e-6 * np.abs(quotient).max() + 1e-12)
    assert np.all(kernel.slope(np.array([re, 1.5 * re]), re) == 0.0)
    if kernel.second_derivative is not None:
        quotient = (kernel.slope(r + step, re) - kernel.slope(r - step, re)) / (2.0 * step)
        curvature = kernel.slope(r, re, order=2)
        assert np.allclose(curvature, quotient, rtol=1e-5,
                           atol=1e-6 * np.abs(quotient).max() + 1e-12)
        assert np.all(kernel.slope(np.array([re, 1.5 * re]), re, order=2) == 0.0)


def _regular_lattice():
    """A 12 x 12 lattice with the paper's kernel at re = 2.1 l0, and its interior mask."""
    kernel = component("kernel", "nonsingular")
    points = lattice(12, SPACING)
    re = 2.1 * SPACING
    neighbors = find_neighbors(points, re)
    n0 = reference_number_density(kernel, 2, SPACING, re)
    return kernel, points, re, neighbors, n0, interior(points, SPACING, re)


@pytest.mark.parametrize("name", registered("gradient"))
def test_gradient_of_a_constant_vanishes_inside_a_lattice(name):
    kernel, points, re, neighbors, n0, inside = _regular_lattice()
    gradient = component("gradient", name)
    hood = neighbourhood(points, SPACING, re, kernel, gradient, neighbors)
    out = gradient.apply(hood, np.full(len(points), 5.0), inside, np.ones(len(points), bool))
    assert out.shape == points.shape
    assert np.abs(out[inside]).max() < 1e-8 * 5.0 / SPACING
    assert np.all(out[~inside] == 0.0)


@pytest.mark.parametrize("name", registered("divergence"))
def test_divergence_of_a_linear_velocity_on_a_lattice(name):
    kernel, points, re, neighbors, n0, inside = _regular_lattice()
    velocity = points @ np.array([[0.7, 0.2], [-0.4, 1.5]])  # div = 0.7 + 1.5
    hood = Neighbourhood(points, neighbors, re, n0, kernel)
    out = component("divergence", name).apply(hood, velocity, inside)
    assert np.allclose(out[inside], 2.2, rtol=1e-10)


@pytest.mark.parametrize("name", registered("source"))
@settings(max_examples=20, deadline=None)
@given(dt=st.floats(1e-5, 1e-2), density=st.floats(1.0, 2000.0))
def test_source_vanishes_for_an_undisturbed_fluid_and_is_finite(name, dt, density):
    source = component("source", name)
    n0 = 6.0
    inside = lambda: np.zeros(10, dtype=np.bool_)  # noqa: E731 - no kernel cut by a surface
    still = SourceInputs(density, dt, np.full(10, n0), n0, lambda: np.zeros(10),
                         lambda: np.zeros(10), inside)
    assert np.allclose(source.rhs(still), 0.0)
    # converging at div u = -1: Dn/Dt = -n div u
    squeezed = SourceInputs(density, dt, np.full(10, 1.01 * n0), n0, lambda: np.full(10, -1.0),
                            lambda: np.full(10, 1.01 * n0), inside)
    rhs = np.asarray(source.rhs(squeezed))
    assert rhs.shape == (10,) and np.all(np.isfinite(rhs))
    # a compressed, converging fluid needs a positive pressure: lap P < 0
    assert np.all(rhs < 0.0)


def _block_with_surface():
    """A block of fluid on a lattice in empty space: every edge of it is a free surface."""
    points = lattice(14, SPACING)
    kind = np.full(len(points), FLUID, dtype=np.int8)
    return points, kind


def _block_surface_inputs():
    """The block's points, its surface test's inputs and the radius they were taken with."""
    kernel = component("kernel", "nonsingular")
    points, kind = _block_with_surface()
    re = 2.1 * SPACING
    neighbors = find_neighbors(points, re)
    n0 = reference_number_density(kernel, 2, SPACING, re)
    inputs = SurfaceInputs(points, number_density(points, neighbors, re, kernel), neighbors,
                           kind, re, n0, kernel, surface_vector_norm(kernel, 2, SPACING, re))
    return points, inputs, re


@pytest.mark.parametrize("name", registered("free_surface"))
def test_free_surface_finds_the_top_row_and_not_the_inside(name):
    points, inputs, re = _block_surface_inputs()
    kind = inputs.kind
    surface = np.asarray(component("free_surface", name).detect(inputs))
    assert surface.dtype == np.bool_ and surface.shape == (len(points),)
    top = np.isclose(points[:, 1], points[:, 1].max())
    assert surface[top].all()
    assert not surface[interior(points, SPACING, re)].any()
    dummy = kind.copy()
    dummy[:] = DUMMY
    inputs.kind = dummy
    assert not np.asarray(component("free_surface", name).detect(inputs)).any()


@pytest.mark.parametrize("name", registered("free_surface"))
def test_a_free_surface_band_share_is_none_or_a_share_of_the_fluid_zero_inside(name):
    points, inputs, re = _block_surface_inputs()
    share = component("free_surface", name).band_share(inputs)
    if share is None:
        return
    share = np.asarray(share)
    assert share.shape == (len(points),) and np.all((share >= 0.0) & (share <= 1.0))
    assert not share[interior(points, SPACING, re)].any()
    inputs.kind = np.full(len(points), DUMMY, dtype=np.int8)
    assert not np.asarray(component("free_surface", name).band_share(inputs)).any()


@pytest.mark.parametrize("name", registered("boundary"))
def test_boundary_fluid_carries_pressure_and_layers_fill_the_radius(name):
    boundary = component("boundary", name)
    kind = np.array([FLUID, WALL, DUMMY], dtype=np.int8)
    carries = np.asarray(boundary.carries_pressure(kind))
    assert carries[0]
    walls, dummies = boundary.layers(SPACING, {"number_density": 2.1 * SPACING,
                                               "gradient": 2.1 * SPACING,
                                               "laplacian": 3.1 * SPACING})
    assert walls >= 1 and walls + dummies + 1 > 3.1


def _wall_inputs(position, number_density, kind, n0, reach, fluid_surface=None):
    """A boundary's bundle on hand-placed particles, reach tests as the surface stage has
    them (no surface known unless ``fluid_surface`` is given)."""
    neighbors = find_neighbors(position, reach)
    kernel = component("kernel", "nonsingular")
    surface_in_reach = surface_weight = surface_rows = None
    if fluid_surface is not None:
        surface_in_reach = lambda: neighbours_of(position, neighbors, reach, kernel,  # noqa: E731
                                                 fluid_surface)
        surface_weight = lambda: surface_neighbours(position, neighbors, reach,  # noqa: E731
                                                    kernel, fluid_surface, SPACING)
        # no soft band here: each surface row counts whole, as its flag
        surface_rows = lambda: surface_neighbours(position, neighbors, reach,  # noqa: E731
                                                  kernel, fluid_surface.astype(float), SPACING)
    return WallInputs(number_density, kind, n0,
                      lambda: neighbours_of(position, neighbors, reach, kernel, kind == FLUID),
                      surface_in_reach, surface_weight, surface_rows)


@pytest.mark.parametrize("name", registered("boundary"))
def test_boundary_dries_only_wall_particles_and_keeps_a_full_one_wet(name):
    boundary = component("boundary", name)
    # along x: fluid at 0 and 10 l0, a wall 1 l0 from the first (full), one 5 l0 from both
    # (starved: no fluid within the reach of its pressure), a dummy between them
    kind = np.array([FLUID, WALL, WALL, DUMMY, FLUID], dtype=np.int8)
    position = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 0.0], [3.0, 0.0], [10.0, 0.0]]) * SPACING
    n0 = 10.0
    number_density = np.array([2.0, 11.0, 2.0, 2.0, 11.0])  # starved and compressed alike
    reach = 2.1 * SPACING
    inputs = _wall_inputs(position, number_density, kind, n0, reach)
    dry = np.asarray(boundary.dry(inputs))
    assert dry.dtype == np.bool_ and dry.shape == kind.shape
    assert not dry[[0, 3, 4]].any()      # fluid is the free-surface model's, dummies never
    assert dry[2] and not dry[1]         # a wall with no fluid against it is dry; a full one wet


@pytest.mark.parametrize("name, test", [("wall-dummy", "number-density"),
                                        ("wall-dummy", "waterline"),
                                        ("extrapolated", "no-fluid")])
def test_a_wall_particle_dries_by_its_models_test(name, test):
    # number-density: by n alone, so a waterline wall with fluid next to it can be dry;
    # waterline: short of n0 with fluid in reach, it takes the free surface's pressure;
    # no-fluid: wet while any fluid lies within the reach, whatever its number density says
    boundary = component("boundary", name, dry_test=test)
    reach = 2.1 * SPACING
    kind = np.array([FLUID, WALL, WALL, WALL], dtype=np.int8)
    position = np.array([[0.0, 0.0], [2.05, 0.0], [2.15, 0.0], [-1.0, 0.0]]) * SPACING
    inputs = _wall_inputs(position, np.array([5.0, 5.0, 5.0, 11.0]), kind, 10.0, reach)
    dry = np.asarray(boundary.dry(inputs)).tolist()
    waterline = boundary.waterline(inputs)
    assert dry == {"no-fluid": [False, False, True, False],
                   "number-density": [False, True, True, False],
                   "waterline": [False, False, True, False]}[test]
    if test == "waterline":
        assert np.asarray(waterline).tolist() == [False, True, False, False]
    else:
        assert waterline is None


@pytest.mark.parametrize("name", ["wall-dummy", "mirror"])
@pytest.mark.parametrize("waterline_test", ["near-surface", "short"])
def test_a_wall_short_of_neighbours_under_water_is_no_waterline(name, waterline_test):
    # two walls short of n0 with fluid in reach: one beside a free-surface particle (the
    # waterline), one beside interior fluid only (a plate's face in sparse flow under water):
    # 'near-surface' keeps the second an unknown, 'short' puts both at the waterline
    boundary = component("boundary", name, waterline_test=waterline_test)
    reach = 2.1 * SPACING
    kind = np.array([FLUID, WALL, FLUID, WALL], dtype=np.int8)
    position = np.array([[0.0, 0.0], [1.0, 0.0], [10.0, 0.0], [11.0, 0.0]]) * SPACING
    surface = np.array([True, False, False, False])
    inputs = _wall_inputs(position, np.array([5.0, 5.0, 11.0, 5.0]), kind, 10.0, reach,
                          surface)
    if name == "mirror":  # its waterline is the plates' only: make both walls plate particles
        boundary._plates = kind == WALL
    assert not np.asarray(boundary.dry(inputs)).any()
    assert np.asarray(boundary.waterline(inputs)).tolist() == (
        [False, True, False, False] if waterline_test == "near-surface"
        else [False, True, False, True])


@pytest.mark.parametrize("name", ["wall-dummy", "mirror"])
def test_a_soft_waterline_pulls_by_a_share_that_grows_continuously(name):
    # a short wall particle with a free-surface particle moved in from beyond the reach: no
    # hard waterline, and a share in [0, 1] that starts from 0 at the reach and grows as the
    # surface particle comes closer; none for a full wall or without a surface in reach
    boundary = component("boundary", name, waterline_test="soft")
    reach = 2.1 * SPACING
    shares = []
    for gap in (2.2, 2.09, 1.5, 1.0):
        kind = np.array([FLUID, WALL, WALL], dtype=np.int8)
        position = np.array([[0.0, 0.0], [gap, 0.0], [gap, -1.0]]) * SPACING
        inputs = _wall_inputs(position, np.array([5.0, 8.0, 11.0]), kind, 10.0, reach,
                              np.array([True, False, False]))
        if name == "mirror":
            boundary._plates = kind == WALL
        assert not np.asarray(boundary.waterline(inputs)).any()
        share = np.asarray(boundary.waterline_share(inputs))
        assert share[0] == 0.0 and share[2] == 0.0 and 0.0 <= share[1] <= 1.0
        shares.append(share[1])
    assert shares[0] == 0.0 and 0.0 < shares[1] < 0.01 and shares[1] < shares[2] < shares[3]
    # short by (0.97 - 0.8) / (0.97 - 0.8): the full shortfall at one spacing
    assert shares[3] == pytest.approx(1.0)
    assert component("boundary", name, waterline_test="short").waterline_share(inputs) is None


@pytest.mark.parametrize("name", registered("boundary"))
def test_boundary_waterline_is_none_or_wet_wall_particles(name):
    boundary = component("boundary", name)
    kind = np.array([FLUID, WALL, WALL, DUMMY], dtype=np.int8)
    position = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 0.0], [2.0, 0.0]]) * SPACING
    reach = 2.1 * SPACING
    inputs = _wall_inputs(position, np.array([5.0, 5.0, 2.0, 5.0]), kind, 10.0, reach)
    waterline = boundary.waterline(inputs)
    if waterline is not None:
        waterline = np.asarray(waterline)
        assert waterline.dtype == np.bool_ and waterline.shape == kind.shape
        assert not (waterline & (kind != WALL)).any()
        assert not (waterline & np.asarray(boundary.dry(inputs))).any()
    # a soft waterline's shares: none, or in [0, 1] on wet wall particles only
    share = boundary.waterline_share(_wall_inputs(position, np.array([5.0, 5.0, 2.0, 5.0]), kind,
                                                  10.0, reach, kind == FLUID))
    if share is not None:
        share = np.asarray(share)
        assert share.shape == kind.shape and ((share >= 0.0) & (share <= 1.0)).all()
        assert not (share[(kind != WALL) | np.asarray(boundary.dry(inputs))] > 0.0).any()


@pytest.mark.parametrize("name", registered("boundary"))
@settings(max_examples=8, deadline=None)
@given(time=st.floats(0.0, 2.0), level=st.floats(-5e3, 5e3))
def test_boundary_wall_pressure_from_the_fluid_is_exact_for_a_fluid_at_rest_in_its_frame(
        name, time, level):
    # a wall model that derives the walls' pressure from the fluid's (pressure_extrapolation)
    # must give every wet wall particle of a fluid at rest in the accelerating tank the
    # pressure of that fluid's field, P = rho (g - a) . r + level: the wall reads the fluid
    from particleflow.io.case_file import build_simulation, load_case
    from particleflow.scheme import stages

    from cases import EXAMPLES

    case = load_case(EXAMPLES / "hydrostatic.toml", [
        "case.spacing=0.02", f"components.boundary.type={name}", "motion.type=harmonic",
        "motion.amplitude=0.01", "motion.omega=5.0", "output.progress_every=0"])
    sim = build_simulation(case)
    sim.state.time = time
    stages.move_walls(sim)
    stages.neighbors(sim)
    dirichlet = np.zeros(sim.state.count, dtype=np.bool_)
    found = sim.boundary.pressure_extrapolation(sim, dirichlet)
    if found is None:
        return  # the walls' pressures are PPE unknowns
    transfer, head = found
    rows = sim.pressure_particles
    fluid_rows = sim.fluid[rows]
    dt = sim.settings.dt
    acceleration = (sim.motion.rigid_transform(time + dt + 1e-4, np.zeros((1, 2)))[1]
                    - sim.motion.rigid_transform(time + dt - 1e-4, np.zeros((1, 2)))[1])[0] / 2e-4
    load = sim.settings.density * (sim.settings.gravity - acceleration)
    position = sim.state.position[rows]
    field = position @ load + level
    dense = transfer.toarray()
    assert np.allclose(dense[np.ix_(fluid_rows, fluid_rows)], np.eye(fluid_rows.sum()))
    assert not dense[:, ~fluid_rows].any()            # no wall row is an unknown
    pressure = transfer @ np.where(fluid_rows, field, 0.0) + head
    wet = ~fluid_rows & (np.abs(dense).sum(axis=1) > 0)
    assert wet.sum() > 10
    assert np.allclose(pressure[wet], field[wet], rtol=1e-9, atol=1e-6 * np.abs(field).max())


def _images_case(name, overrides=()):
    """The hydrostatic tank at 20 mm with boundary ``name``, roofed and full (images in all
    four corners), its neighbours found; None when the model gives no images."""
    from particleflow.io.case_file import build_simulation, load_case
    from particleflow.scheme import stages

    from cases import EXAMPLES

    case = load_case(EXAMPLES / "hydrostatic.toml", [
        "case.spacing=0.02", f"components.boundary.type={name}", "geometry.tank.roof=true",
        "geometry.tank.height=0.24", "geometry.tank.fill_depth=0.24",
        "output.progress_every=0", *overrides])
    sim = build_simulation(case)
    stages.move_walls(sim)
    stages.neighbors(sim)
    return sim if sim.boundary.images(sim) is not None else None


@pytest.mark.parametrize("name", registered("boundary"))
@settings(max_examples=6, deadline=None)
@given(time=st.floats(0.0, 2.0), level=st.floats(-5e3, 5e3))
def test_boundary_images_continue_a_fluid_at_rest_in_its_accelerating_frame(name, time, level):
    # a wall of images carries the Neumann condition dP/dn = rho (g - a) . n across it: for
    # the field of a fluid at rest in the surging tank, P = rho (g - a) . r + level, every
    # image's pressure is that field at the image
    from particleflow.scheme import stages

    sim = _images_case(name, ["motion.type=harmonic", "motion.amplitude=0.01",
                              "motion.omega=5.0"])
    if sim is None:
        return  # walls of particles: the wall-pressure contract above
    sim.state.time = time
    stages.move_walls(sim)
    stages.neighbors(sim)
    t = time + sim.settings.dt
    acceleration = (sim.motion.rigid_transform(t + 1e-4, np.zeros((1, 2)))[1]
                    - sim.motion.rigid_transform(t - 1e-4, np.zeros((1, 2)))[1])[0] / 2e-4
    load = sim.settings.density * (sim.settings.gravity - acceleration)
    sim.state.pressure[:] = sim.state.position @ load + level
    sim.boundary.images(sim)  # this step's, as its pressure stage builds them
    points, pressure, _, _ = sim.boundary.pressure_points(sim)
    assert len(points) > 50
    assert np.allclose(pressure, points @ load + level, rtol=1e-9,
                       atol=1e-9 * (abs(level) + 1e3))


@pytest.mark.parametrize("name", registered("boundary"))
def test_boundary_images_make_the_exact_divergence_minus_the_gradients_transpose(name):
    # <u, G P> = -<P, D u> over the fluid for any P and u, the walls at rest, no head (no
    # gravity) and the exact projection alone (epsilon 0): the images' reflected velocity in D
    # is the transpose of their columns in G, corners included
    sim = _images_case(name, ["fluid.gravity=[0.0, 0.0]",
                              "components.projection.stabilisation=0.0"])
    if sim is None:
        return
    rng = np.random.default_rng(1)
    fluid = sim.fluid
    sim.state.position[fluid] += rng.uniform(-0.05, 0.05, (fluid.sum(), 2)) * 0.02
    from particleflow.scheme import stages

    stages.neighbors(sim)
    pressure = np.where(fluid, rng.normal(size=sim.state.count), 0.0)
    velocity = np.where(fluid[:, None], rng.normal(size=sim.state.velocity.shape), 0.0)
    projection = sim.projection
    projection.matrix(sim, np.zeros(sim.state.count, dtype=np.bool_))
    gradient = projection.correction_gradient(sim, pressure)
    divergence = projection.divergence(sim, velocity, fluid)
    left = np.einsum("id,id->", velocity[fluid], gradient[fluid])
    right = -np.dot(pressure[fluid], divergence[fluid])
    assert abs(left - right) < 1e-10 * np.abs(velocity[fluid]).sum() * np.abs(
        gradient[fluid]).max()


@pytest.mark.parametrize("name", registered("collision"))
def test_collision_keeps_separated_pairs_and_never_brings_pairs_closer(name):
    points = np.array([[0.0, 0.0], [0.3 * SPACING, 0.0], [5 * SPACING, 0.0], [6 * SPACING, 0.0]])
    velocity = np.array([[1.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [-1.0, 0.0]])
    kind = np.full(4, FLUID, dtype=np.int8)
    neighbors = find_neighbors(points, 2.1 * SPACING)
    before = velocity.copy()
    component("collision", name).apply(CollisionInputs(points, velocity, kind, neighbors, 1e-4,
                                                       SPACING))
    assert np.array_equal(velocity[2:], before[2:])  # l0 apart: untouched
    approach_before = before[0, 0] - before[1, 0]
    approach_after = velocity[0, 0] - velocity[1, 0]
    assert approach_after <= approach_before
    assert np.allclose(velocity[:2].sum(axis=0), before[:2].sum(axis=0))  # momentum kept


@pytest.mark.parametrize("name", registered("linear_solver"))
def test_linear_solver_solves_a_poisson_system(name):
    n = 30
    lap1d = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    matrix = sp.kronsum(lap1d, lap1d).tocsr()
    truth = np.random.default_rng(3).normal(size=n * n)
    rhs = matrix @ truth
    solver = REGISTRY.create("linear_solver", {"type": name, **(
        {"tolerance": 1e-12} if "tolerance" in REGISTRY.get("linear_solver", name).params else {})})
    x, info = solver.solve(matrix, rhs, np.zeros(n * n))
    assert np.linalg.norm(x - truth) / np.linalg.norm(truth) < 1e-8
    assert info.residual < 1e-10 and info.iterations >= 1


@pytest.mark.parametrize("name", registered("linear_solver"))
def test_linear_solver_solves_a_factored_system(name):
    """The exact projection hands its matrix over as U^T U + V + diag(d): every solver takes
    it (formed or applied from its factors) and finds the formed matrix's solution."""
    n = 30
    difference = sp.diags([-1.0, 1.0], [0, 1], shape=(n - 1, n))  # U^T U: the 1-D Laplacian
    gram = sp.kron(difference, sp.identity(n)).tocsr()  # only in x: V and d make it definite
    rest = 0.1 * sp.kronsum(sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n)),
                            sp.csr_matrix((n, n))).tocsr()
    factored = FactoredMatrix(gram, rest, np.full(n * n, 0.05))
    truth = np.random.default_rng(4).normal(size=n * n)
    rhs = factored.tocsr() @ truth
    solver = REGISTRY.create("linear_solver", {"type": name, **(
        {"tolerance": 1e-12} if "tolerance" in REGISTRY.get("linear_solver", name).params else {})})
    x, info = solver.solve(factored, rhs, np.zeros(n * n))
    assert np.linalg.norm(x - truth) / np.linalg.norm(truth) < 1e-8
    assert info.residual < 1e-10


@pytest.mark.parametrize("name", registered("motion"))
@settings(max_examples=20, deadline=None)
@given(t=st.floats(0.0, 10.0))
def test_motion_is_rigid_starts_in_place_and_velocity_is_the_rate(name, t):
    motion = component("motion", name)
    points = lattice(4, SPACING)
    at_start, _ = motion.rigid_transform(0.0, points)
    assert np.allclose(at_start, points, atol=1e-12)
    moved, velocity = motion.rigid_transform(t, points)
    distances = np.linalg.norm(points[:, None] - points[None], axis=-1)
    assert np.allclose(np.linalg.norm(moved[:, None] - moved[None], axis=-1), distances)
    h = 1e-6
    ahead, _ = motion.rigid_transform(t + h, points)
    behind, _ = motion.rigid_transform(max(t - h, 0.0), points)
    rate = (ahead - behind) / (t + h - max(t - h, 0.0))
    assert np.allclose(velocity, rate, atol=1e-5 * (1 + np.abs(velocity).max()))
    assert np.allclose(motion.to_tank_frame(t, moved), points, atol=1e-12)


def test_reference_lattice_constants_are_those_of_the_paper_setup():
    kernel = component("kernel", "nonsingular")
    n0 = reference_number_density(kernel, 2, SPACING, 2.1 * SPACING)
    # 4 neighbours at l0, 4 at sqrt(2) l0, 4 at 2 l0 (eq. 3)
    w = kernel(np.array([1.0, np.sqrt(2.0), 2.0]) * SPACING, 2.1 * SPACING)
    assert np.isclose(n0, 4 * w.sum())
    lam = laplacian_lambda(kernel, 2, SPACING, 2.1 * SPACING)
    assert np.isclose(lam, 4 * (w * np.array([1.0, 2.0, 4.0]) * SPACING**2).sum() / n0)


def _still_tank(shifting_name):
    from cases import COARSE_TANK
    from particleflow.io.case_file import build_simulation, case_from_text

    sim = build_simulation(case_from_text(COARSE_TANK + f'\n[components.shifting]\ntype = '
                                                       f'"{shifting_name}"\n'))
    sim.step()  # neighbours, number density and surface of the resting lattice
    return sim


@pytest.mark.parametrize("name", registered("shifting"))
def test_shifting_moves_only_fluid_and_evens_out_a_disordered_lattice(name):
    sim = _still_tank(name)
    state, spacing = sim.state, sim.settings.spacing
    fluid = sim.fluid
    # at rest on the lattice: the interior keeps its place and nothing gains speed
    state.velocity[:] = 0.0
    before = state.position.copy()
    sim.shifting.apply(sim)
    assert np.array_equal(state.position[~fluid], before[~fluid])
    assert np.abs(state.velocity).max() == 0.0
    moved = np.linalg.norm(state.position - before, axis=1)
    assert moved.max() <= 1e-9 * spacing
    # a disordered interior in a flow is evened out, never roughened (a uniform flow: the
    # shift may scale with the speed, and a uniform velocity field is carried unchanged)
    rng = np.random.default_rng(1)
    inside = fluid & (before[:, 1] < 0.12) & (before[:, 0] > 0.1) & (before[:, 0] < 0.7)
    state.position[:] = before
    state.velocity[fluid] = [0.3, 0.0]
    state.position[inside] += 0.05 * spacing * rng.uniform(-1, 1, (inside.sum(), 2))
    site = before[np.flatnonzero(inside)[0]]
    disorder = lattice_disorder(state.position[inside], site, spacing)
    for _ in range(20):
        sim.shifting.apply(sim)
    assert np.array_equal(state.position[~fluid], before[~fluid])
    assert lattice_disorder(state.position[inside], site, spacing) <= disorder * (1 + 1e-12)
