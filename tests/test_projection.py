"""The projection family: every model's PPE is a well-formed system whose pressure reduces the
velocity divergence it was solved for; the exact projection removes it and over-corrects no
mode, so the pressure of a violent run does not alternate from step to step."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.analysis.projection_growth import prepare, projection_spectrum
from particleflow.io.case_file import build_simulation, case_from_text, load_case
from particleflow.scheme import stages
from particleflow.scheme.simulation import single_threaded_blas

from cases import EXAMPLES, TINY_DAM_BREAK
from particleflow.testing import registered

#: the paper's tank at 20 mm, resonant and twice the paper's amplitude: violent within 3 s
VIOLENT = ["case.spacing=0.02", "geometry.tank.height=0.5", "geometry.tank.fill_depth=0.24",
           "time.dt=1e-3", "time.end=3.0", "motion.amplitude=0.04", "output.progress_every=0"]


def _dam_break_before_pressure(projection: dict, steps: int = 60, surface: str = "zero",
                               solver: str = "amg-cg", boundary: str = "wall-dummy"):
    """The tiny dam break just before a pressure stage; the surface rows are Dirichlet rows
    (``zero``) unless ``surface`` names another surface pressure model."""
    table = ", ".join(f"{k} = {v!r}".replace("'", '"') for k, v in projection.items())
    case = case_from_text(TINY_DAM_BREAK, [f"components.projection={{ {table} }}",
                                           f"components.surface_pressure.type={surface}",
                                           f"components.linear_solver.type={solver}",
                                           f"components.boundary.type={boundary}"])
    sim = build_simulation(case)
    with single_threaded_blas():
        for _ in range(steps):
            sim.step()
        prepare(sim)
    return sim


@pytest.mark.parametrize("name", registered("projection"))
def test_projection_system_is_well_formed_and_its_pressure_reduces_the_divergence(name):
    sim = _dam_break_before_pressure({"type": name})
    # the projection's own algebra: the clamp of negative pressure is a separate scheme option
    # that can undo any projection (here the exact one puts -2.8 kPa on the wall particle under
    # the column's separating toe; clamped, the divergence left is 100 % instead of 42 %:
    # docs/validation.md, "Ranking the remedies")
    sim.settings.clamp_negative_pressure = False
    dirichlet = sim.state.surface.copy()
    factored, anchored = stages._assemble(sim, dirichlet)
    matrix = factored.tocsr()
    rows = sim.pressure_particles
    boundary = dirichlet[rows]
    assert matrix.shape == (rows.size, rows.size) and matrix.has_sorted_indices
    assert anchored[boundary].all() and not stages._floating(matrix, anchored).any()
    block = matrix[np.flatnonzero(boundary)].toarray()
    assert np.count_nonzero(block) == boundary.sum()  # Dirichlet rows: their diagonal only
    if sim.projection.symmetric:
        assert abs(matrix - matrix.T).max() <= 1e-10 * abs(matrix).max()
    free = ~boundary
    inner = matrix[free][:, free].toarray()
    assert np.linalg.eigvals(inner).real.min() > 0.0
    # a projection that offers the correction's gradient offers the gradient model's own
    pressure = np.random.default_rng(3).random(sim.state.count) * sim.carries
    offered = sim.projection.correction_gradient(sim, pressure)
    assert offered is not None or name != "exact"  # its rows were built by the assembly above
    if offered is not None:
        applied = sim.gradient.apply(sim.neighbourhood("gradient"), pressure, sim.fluid,
                                     sim.carries)
        assert offered.shape == applied.shape
        assert np.allclose(offered[sim.fluid], applied[sim.fluid], rtol=0,
                           atol=1e-12 * np.abs(applied[sim.fluid]).max())
        # the divergence the source reads is the pair loop's at every target, fluid (from
        # the rows) and walls (by the pair loop) alike
        velocity = np.random.default_rng(4).standard_normal(sim.state.position.shape)
        every = sim.carries & ~dirichlet
        by_model = sim.gradient.divergence(sim.neighbourhood("gradient"), velocity, every,
                                           sim.carries, sim.fluid)
        by_projection = sim.projection.divergence(sim, velocity, every)
        assert np.allclose(by_projection, by_model, rtol=0, atol=1e-12 * np.abs(by_model).max())
        assert np.all(by_projection[~every] == 0.0) and (every & ~sim.fluid).any()
    target = sim.carries & ~dirichlet
    before = sim.projection.divergence(sim, sim.state.velocity, target)
    assert before.shape == (sim.state.count,) and np.all(before[~target] == 0.0)
    sim.pipeline.stage("pressure")(sim)
    sim.pipeline.stage("correction")(sim)
    after = sim.projection.divergence(sim, sim.state.velocity, target)
    assert np.linalg.norm(after) < 0.9 * np.linalg.norm(before)


def _unstabilised(surface: str = "zero"):
    """The tiny dam break run with the default blend, the check made with epsilon = 0 (run
    with epsilon = 0 the quintic pair's dam break blew up within six steps: the modes G hardly
    sees take unbounded pressures, docs/validation.md). Solved directly: with those modes the
    system is so ill-conditioned that CG may stop at 5 % of its residual after 500 iterations
    (it did with surface hysteresis), and the checks are of the algebra, not the solver."""
    sim = _dam_break_before_pressure({"type": "exact"}, surface=surface, solver="direct")
    sim.projection.stabilisation = 0.0
    return sim


def test_exact_projection_without_stabilisation_leaves_no_divergence():
    sim = _unstabilised()
    sim.settings.clamp_negative_pressure = False  # the clamp would break the linear problem
    target = sim.carries & ~sim.state.surface
    before = sim.projection.divergence(sim, sim.state.velocity, target)
    where = sim.state.position.copy()
    sim.pipeline.stage("pressure")(sim)
    sim.pipeline.stage("correction")(sim)
    sim.state.position = where  # the divergence at the positions the PPE was solved at
    after = sim.projection.divergence(sim, sim.state.velocity, target)
    assert np.linalg.norm(after) < 1e-4 * np.linalg.norm(before)


@pytest.mark.parametrize("correction", ["clamped", "solved"])
def test_the_correction_applies_the_solved_pressure_when_asked(correction):
    # with the clamp on, the clamped field leaves divergence where the solve went below zero
    # (the tiny dam break's separating toe); the solved field removes it as without the clamp
    sim = _unstabilised()
    assert sim.settings.clamp_negative_pressure
    sim.settings.correction_pressure = correction
    target = sim.carries & ~sim.state.surface
    before = sim.projection.divergence(sim, sim.state.velocity, target)
    where = sim.state.position.copy()
    sim.pipeline.stage("pressure")(sim)
    assert (sim.state.ppe_pressure < 0.0).any()
    sim.pipeline.stage("correction")(sim)
    sim.state.position = where
    left = np.linalg.norm(sim.projection.divergence(sim, sim.state.velocity, target))
    if correction == "solved":
        assert left < 1e-4 * np.linalg.norm(before)
    else:
        assert left > 1e-3 * np.linalg.norm(before)


def test_exact_projection_with_the_extrapolated_surface_is_an_orthogonal_projection():
    # with the surface rows extrapolated (P = S P) the system is S^T A S: the corrected
    # velocity is orthogonal to the range of G S, so S^T D u = 0 at every unknown row (and D u
    # = 0 exactly at the rows no surface row leans on)
    sim = _unstabilised(surface="extrapolated")
    sim.settings.clamp_negative_pressure = False
    # the waterline wall particles take the surface's pressure like the fluid's surface
    surface = sim.state.surface & (sim.fluid | sim.waterline)
    dirichlet = sim.state.surface & ~surface
    transfer = sim.surface_pressure.extrapolation(sim, surface, dirichlet)
    rows = sim.pressure_particles
    target = sim.carries & ~dirichlet
    before = sim.projection.divergence(sim, sim.state.velocity, target)[rows]
    where = sim.state.position.copy()
    sim.pipeline.stage("pressure")(sim)
    sim.pipeline.stage("correction")(sim)
    sim.state.position = where
    after = sim.projection.divergence(sim, sim.state.velocity, target)[rows]
    unknown = np.diff(transfer.tocsc().indptr) > 0
    assert surface.sum() > 10 and unknown.sum() > 50
    assert np.linalg.norm((transfer.T @ after)[unknown]) < 1e-4 * np.linalg.norm(
        (transfer.T @ before)[unknown])
    alone = unknown & (np.diff(transfer.tocsc().indptr) == 1)
    assert np.abs(after[alone]).max() < 1e-4 * np.abs(before).max()


@pytest.mark.parametrize("boundary", ["wall-dummy", "mirror"])
def test_exact_projection_over_corrects_no_mode_by_more_than_its_bound(boundary):
    # A = (1 - eps) G^T G + eps A_lap: mu in [0, 1/(1 - eps)], so the growth factor 1 - mu per
    # step lies in [-eps/(1 - eps), 1]: an alternating mode shrinks by that factor each step
    # (with mirror walls measured 0.0145-1.0031, every mode seen; wall-dummy 0-0.998)
    sim = _dam_break_before_pressure({"type": "exact"}, boundary=boundary)
    epsilon = sim.projection.stabilisation
    mu = projection_spectrum(sim).eigenvalues
    assert mu.real.max() <= 1.0 / (1.0 - epsilon) + 1e-8 and mu.real.min() > -1e-8
    # a divergence pattern with mu = 0 is one the correction cannot touch (outside the range
    # of G^T, where D u* = -G^T u* never lies in a tank at rest); every other one shrinks
    seen = mu.real > 1e-8
    assert seen.sum() > 0.9 * mu.size
    assert np.abs(1.0 - mu[seen]).max() < 1.0


def _alternation(projection: str, amplitude: float = 0.04) -> float:
    """Mean |P_k - (P_k-1 + P_k+1)/2| over mean P1 in the last half second of the run."""
    case = load_case(EXAMPLES / "sloshing_coarse.toml",
                     VIOLENT + [f"components.projection.type={projection}",
                                f"motion.amplitude={amplitude}"])
    sim = build_simulation(case)
    values = []
    with single_threaded_blas():
        while not sim.finished:
            sim.step()
            values.append(sim.probe_values[0])
    p1 = np.array(values[-500:])
    return float(np.abs(p1[1:-1] - 0.5 * (p1[:-2] + p1[2:])).mean() / p1.mean())


def test_violent_sloshing_pressure_does_not_alternate_with_the_exact_projection():
    # the package defaults (the exact projection, mirror walls, the soft band) alternate by
    # 0.012-0.024 of the mean over 35-45 mm (docs/validation.md, "The soft band"); the
    # paper's Laplacian PPE by 42 % in the same case
    assert _alternation("exact") < 0.1
    assert _alternation("laplacian") > 0.2


@pytest.mark.slow
def test_violent_sloshing_alternation_stays_low_over_three_amplitudes():
    # the violent stage is chaotic: a change of round-off alone (the correction's gradient
    # from the PPE's own rows, probes within 1e-9 Pa for 0.5 s) moved one realisation at 40 mm
    # from 0.055 to 0.087 of the mean with flags; the mean over amplitudes is the firmer bound
    ratios = [_alternation("exact", amplitude) for amplitude in (0.035, 0.04, 0.045)]
    assert np.mean(ratios) < 0.1


def test_exact_projection_matrix_is_the_normal_matrix_of_the_gradient():
    import scipy.sparse as sp

    sim = _unstabilised()
    hood = sim.neighbourhood("gradient")
    g = sim.gradient.matrix(hood, sim.fluid, sim.carries)
    # the matrix rows are the operator the correction applies
    pressure = np.random.default_rng(5).random(sim.state.count) * sim.carries
    applied = sim.gradient.apply(hood, pressure, sim.fluid, sim.carries)
    assert np.allclose(g @ pressure, applied.ravel(), rtol=0, atol=1e-12 * np.abs(applied).max())
    matrix = stages._assemble(sim, sim.state.surface)[0].tocsr()
    rows = sim.pressure_particles
    free = ~sim.state.surface[rows]
    g_free = g[:, rows[free]]
    expected = (g_free.T @ g_free).toarray()
    assert np.allclose(matrix[free][:, free].toarray(), expected, rtol=0, atol=1e-10 * expected.max())
    assert sp.isspmatrix_csr(matrix)
    # the Gram rows' loop sums U^T U's diagonal as a bincount over U's entries would, to the bit
    factored = stages._assemble(sim, sim.state.surface)[0]
    summed = np.bincount(factored.gram.indices, weights=factored.gram.data**2,
                         minlength=factored.shape[0])
    assert np.array_equal(factored.gram_diagonal(), summed)
    # its rows come in one group per particle with one column pattern, as the product assumes
    # without checking each step
    from particleflow.core.sparse import _blocked
    assert factored.gram_block == sim.state.dimensions
    assert _blocked(factored.gram.indptr, factored.gram.indices, factored.gram_block)


def test_the_exact_projection_corrects_with_the_rows_of_its_own_step_only():
    sim = _dam_break_before_pressure({"type": "exact"})
    pressure = np.ones(sim.state.count)
    sim.state.step += 1  # rows of an earlier step are stale: the correction builds its own
    assert sim.projection.correction_gradient(sim, pressure) is None
    sim.pipeline.stage("pressure")(sim)
    assert sim.projection.correction_gradient(sim, pressure) is not None


def test_the_hierarchy_built_from_the_laplacian_ppe_gives_the_same_pressure():
    # the exact projection's PPE offers its Laplacian part as the sparse matrix to build the
    # AMG hierarchy from: CG takes more iterations but converges to the same tolerance
    sim = _dam_break_before_pressure({"type": "exact"})
    sim.settings.clamp_negative_pressure = False
    results, start = {}, sim.state.ppe_pressure.copy()
    for source in ("matrix", "surrogate", "filtered"):
        sim.state.ppe_pressure = start.copy()  # the same warm start
        sim.linear_solver.hierarchy_from = source
        sim.linear_solver.tolerance = 1e-10
        sim.linear_solver.setup()
        sim.pipeline.stage("pressure")(sim)
        matrix, rhs, solution, free = sim.ppe_system
        built = sim.linear_solver._built_from
        results[source] = (sim.state.pressure.copy(), built.nnz, matrix.tocsr().nnz,
                           sim.solve_info.iterations)
    (p_matrix, nnz_matrix, full, its_matrix), (p_surrogate, nnz_surrogate, _, its_surrogate) = (
        results["matrix"], results["surrogate"])
    assert nnz_matrix == full and nnz_surrogate < 0.5 * full
    assert np.abs(p_surrogate - p_matrix).max() <= 1e-7 * np.abs(p_matrix).max()
    assert its_surrogate > its_matrix
    # the Gram matrix without its weak couplings: sparser than it, nearly its iterations
    p_filtered, nnz_filtered, _, its_filtered = results["filtered"]
    assert nnz_filtered < 0.6 * full
    assert np.abs(p_filtered - p_matrix).max() <= 1e-7 * np.abs(p_matrix).max()
    assert its_filtered < its_surrogate


def test_the_next_solve_starts_from_the_ppe_solution_before_the_clamp():
    # the clamp of negative pressures is a scheme option applied after the solve; warm-starting
    # the next solve from the clamped field cost CG three iterations of 26 in the violent stage
    sim = _dam_break_before_pressure({"type": "exact"})
    assert sim.settings.clamp_negative_pressure
    sim.pipeline.stage("pressure")(sim)
    raw, clamped = sim.state.ppe_pressure, sim.state.pressure
    assert (raw < 0.0).any()  # the tiny dam break's separating toe
    assert np.array_equal(clamped, np.maximum(raw, 0.0))
    seen = {}
    original = sim.linear_solver.solve

    def solve(matrix, rhs, x0):
        seen["x0"] = x0.copy()
        return original(matrix, rhs, x0)

    sim.linear_solver.solve = solve
    sim.pipeline.stage("pressure")(sim)
    free = sim.ppe_system[3]
    start = raw[sim.pressure_particles]
    assert (start[free] < 0.0).any()
    assert np.array_equal(seen["x0"][free], start[free])


def _gram_rows_in_order(start, column, vector, row_of, dirichlet, boundary, weight):
    """The Gram loop's arrays the plain way, in Python: the reference its sums must equal to
    the bit (a loop that sums in another order, as a parallel one would, fails; tried in the
    twenty-fourth session: a parallel fill with the sums after it took 4.2 ms against the
    serial loop's 3.4 at 4 mm, two threads)."""
    nrows, dim = boundary.size, vector.shape[1]
    column_square, gram_square = np.zeros(nrows), np.zeros(nrows)
    anchored = boundary.copy()
    indptr, indices, data = [0], [], []
    for i in range(start.size - 1):
        entries = range(start[i], start[i + 1])
        if not entries:
            continue
        free = [e for e in entries if not dirichlet[column[e]]]
        if len(free) < len(entries):
            anchored[[row_of[column[e]] for e in free]] = True
        for d in range(dim):
            for e in free:
                r = row_of[column[e]]
                indices.append(r)
                data.append(weight * vector[e, d])
                column_square[r] += vector[e, d] * vector[e, d]
                gram_square[r] += data[-1] * data[-1]
            indptr.append(len(indices))
    return (np.asarray(indptr), np.asarray(indices), np.asarray(data), column_square,
            gram_square, anchored)


def test_the_gram_loop_gives_the_plain_loops_arrays_to_the_bit():
    from particleflow.models.projection.exact import gram_rows_loop

    sim = _dam_break_before_pressure({"type": "exact"})
    (start, column, vector), _ = sim.projection._gradient_rows(sim)
    rows = sim.pressure_particles
    dirichlet = sim.state.surface.copy()
    assert dirichlet[rows].any() and not dirichlet[rows].all()
    args = (start, column, vector, sim.pressure_row, dirichlet, dirichlet[rows],
            np.sqrt(0.9))
    for got, want in zip(gram_rows_loop(*args), _gram_rows_in_order(*args)):
        assert np.array_equal(got, want)
