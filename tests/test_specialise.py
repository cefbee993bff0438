"""Loop templates specialised to a kernel and a pair body: same numbers as the template called
with the functions as arguments, and cached across processes."""

from __future__ import annotations

import subprocess
import sys

import numba as nb
import numpy as np

from particleflow.core.templates import scalar_pair_sum, weight_term
from particleflow.core.neighbors import find_neighbors
from particleflow.core.specialise import specialise

from particleflow.testing import component, lattice


def test_specialised_loop_matches_the_template_for_every_kernel():
    points = lattice(8, 0.01) + 0.001 * np.random.default_rng(3).standard_normal((64, 2))
    neighbors = find_neighbors(points, 0.021)
    for name in ("nonsingular", "koshizuka"):
        weight = component("kernel", name).weight
        everyone = np.ones(len(points), dtype=np.bool_)
        args = (points, points, neighbors.indptr, neighbors.indices, everyone, everyone, 0.021,
                1.0)
        direct = scalar_pair_sum(*args, weight, weight_term, np.empty(len(points)))
        bound = specialise(scalar_pair_sum, weight, term=weight_term)(*args,
                                                                      np.empty(len(points)))
        assert np.array_equal(direct, bound)


def test_a_weight_that_cannot_be_imported_is_bound_in_python():
    @nb.njit
    def flat(r, re):
        return 1.0 if r < re else 0.0

    points = lattice(4, 0.01)
    neighbors = find_neighbors(points, 0.015)
    everyone = np.ones(16, dtype=np.bool_)
    out = specialise(scalar_pair_sum, flat, term=weight_term)(
        points, points, neighbors.indptr, neighbors.indices, everyone, everyone, 0.015, 1.0,
        np.empty(16))
    assert np.array_equal(out, np.diff(neighbors.indptr).astype(float))


def test_a_new_process_loads_the_loop_from_the_cache():
    script = (
        "import numpy as np\n"
        "from particleflow.core.loops import number_density\n"
        "from particleflow.core.neighbors import find_neighbors\n"
        "from particleflow.core.specialise import _MEMO\n"
        "from particleflow.models.kernel.nonsingular import NonsingularKernel\n"
        "p = np.random.default_rng(0).random((50, 2))\n"
        "number_density(p, find_neighbors(p, 0.2), 0.2, NonsingularKernel())\n"
        "(loop,) = _MEMO.values()\n"
        "print(sum(loop.stats.cache_hits.values()), len(loop.stats.cache_misses))\n")
    runs = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(2)]
    assert runs[1] == ["1", "0"], runs


def test_a_cached_loop_module_that_differs_from_its_source_is_rewritten_not_run(tmp_path):
    folder = tmp_path / "cache"
    marker = tmp_path / "planted_code_ran"
    script = (
        "import os, sys\n"
        f"os.environ['PARTICLEFLOW_CACHE_DIR'] = {str(folder)!r}\n"
        "import numpy as np\n"
        "from particleflow.core.loops import number_density\n"
        "from particleflow.core.neighbors import find_neighbors\n"
        "from particleflow.models.kernel.nonsingular import NonsingularKernel\n"
        "p = np.random.default_rng(0).random((50, 2))\n"
        "print(number_density(p, find_neighbors(p, 0.2), 0.2, NonsingularKernel()).sum())\n")
    first = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           check=True).stdout
    (module,) = folder.glob("*.py")
    module.write_text(f"open({str(marker)!r}, 'w').close()\nspecialised = None\n")
    again = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           check=True).stdout
    assert again == first and not marker.exists()
    assert "planted" not in module.read_text() and "def scalar_pair_sum" in module.read_text()
