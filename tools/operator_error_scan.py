"""Worst operator error per unit of lattice disorder, for every registered kernel.

    python tools/operator_error_scan.py

Prints, per kernel and operator, max error / (perturbation x field scale) over 40 random
lattices; tests/test_operators.py bounds these ratios (GRADIENT_SLOPE, LAPLACIAN_SLOPE).
"""

import numpy as np

from particleflow.testing import component, interior, lattice, neighbourhood, registered


def main(samples: int = 40, spacing: float = 0.01) -> None:
    rng = np.random.default_rng(0)
    print(f"{'kernel':<16}{'operator':<22}{'worst ratio':>12}")
    for kernel_name in registered("kernel"):
        kernel = component("kernel", kernel_name)
        for gradient_name in registered("gradient"):
            worst = 0.0
            for seed in range(samples):
                delta = rng.uniform(0.001, 0.1)
                points = lattice(11, spacing, delta, seed)
                everyone = np.ones(len(points), bool)
                re = 2.1 * spacing
                inside = interior(points, spacing, re)
                a = rng.normal(size=2)
                field = points @ a + rng.uniform(-10, 10) * spacing * np.hypot(*a)
                gradient = component("gradient", gradient_name)
                out = gradient.apply(neighbourhood(points, spacing, re, kernel, gradient), field,
                                     inside, everyone)
                error = np.linalg.norm(out[inside] - a, axis=1)
                scale = np.linalg.norm(a) + np.abs(field[inside]) / spacing
                worst = max(worst, (error / scale / delta).max())
            print(f"{kernel_name:<16}{'gradient ' + gradient_name:<22}{worst:>12.2f}")
        for laplacian_name in registered("laplacian"):
            laplacian = component("laplacian", laplacian_name)
            worst = 0.0
            for seed in range(samples):
                delta = rng.uniform(0.001, 0.1)
                points = lattice(13, spacing, delta, seed)
                everyone = np.ones(len(points), bool)
                re = rng.choice([2.1, 3.1, 4.0]) * spacing
                inside = interior(points, spacing, re)
                a, b, c = rng.uniform(-5, 5, 3)
                x, y = (points - points.mean(axis=0)).T
                field = a * x**2 + b * y**2 + c * x * y
                out = laplacian.apply(neighbourhood(points, spacing, re, kernel, laplacian),
                                      field[:, None], inside, everyone)[:, 0]
                grad = np.hypot(2 * a * x + c * y, 2 * b * y + c * x)
                scale = abs(2 * (a + b)) + abs(a) + abs(b) + abs(c) + grad[inside] / spacing
                worst = max(worst, (np.abs(out[inside] - 2 * (a + b)) / scale / delta).max())
            print(f"{kernel_name:<16}{'laplacian ' + laplacian_name:<22}{worst:>12.2f}")


if __name__ == "__main__":
    main()
