"""The first sloshing mode against linear theory (issue 3): a tilted release at 20 mm.

About 25-40 s on two cores (4,800 steps of 480 water particles); marked ``slow`` so that a quick
loop can skip it with ``-m "not slow"``; the default suite runs it.
"""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.analysis.sloshing_frequency import (crossing_period, linear_frequency,
                                                      measured_frequency, tilted_release_text)
from particleflow.io.case_file import case_from_text
from particleflow.io.runner import read_probes, run_case


def test_linear_frequency_of_the_papers_tank_is_5_39_rad_s():
    assert linear_frequency(0.8, 0.25) == pytest.approx(5.39, abs=0.005)


def test_crossing_period_of_a_noisy_sine():
    time = np.arange(0.0, 6.0, 1e-3)
    rng = np.random.default_rng(1)
    signal = np.sin(5.0 * time) + 0.05 * rng.standard_normal(time.size)
    period, count = crossing_period(time, signal, 0.3, 0.25 * 2 * np.pi / 5.0)
    assert count >= 8
    assert period == pytest.approx(2 * np.pi / 5.0, rel=0.01)


def test_first_mode_frequency_is_within_2_percent_of_linear_theory(tmp_path):
    width, depth = 0.8, 0.24
    case = case_from_text(tilted_release_text(0.02, 1e-3, 3.0, 4.8, width, depth))
    run_case(case, tmp_path, progress=False)
    measured, crossings = measured_frequency(read_probes(tmp_path), width, depth)
    assert crossings >= 6  # about three periods after the start-up
    # the default quintic pair: 1.012 of linear theory here (the Wendland pair, the default
    # until 2026-12-17, 1.017-1.028: docs/validation.md, "Natural frequency")
    assert measured == pytest.approx(linear_frequency(width, depth), rel=0.02)
