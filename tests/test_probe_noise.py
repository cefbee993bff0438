"""The noise measure of docs/validation.md ("Where the baffled tanks' noise is made"): the rms
of a raw probe record about its own 10 ms moving mean, on records whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from particleflow.analysis.run_metrics import probe_noise


def _record(noise):
    time = np.arange(0.0, 2.0, 2e-4)
    slow = 3000.0 + 1000.0 * np.sin(5.39 * time)  # the sloshing's own swing: kept by the mean
    return time, slow, slow + noise(time)


def test_an_alternation_is_all_noise_and_a_slow_swing_none():
    time, slow, noisy = _record(lambda t: 50.0 * (-1.0) ** np.arange(t.size))
    rms, mean_peak, raw_peak = probe_noise(time, noisy, 0.01, after=0.5)
    assert rms == pytest.approx(50.0, rel=0.01)
    assert mean_peak == pytest.approx(slow[time >= 0.5].max(), rel=1e-3)
    assert raw_peak == pytest.approx(slow[time >= 0.5].max() + 50.0, rel=1e-3)
    # the even window's half-step lag on the swing: below 0.1 % of it
    assert probe_noise(time, slow, 0.01, after=0.5)[0] < 1.0


def test_a_multi_step_ripple_counts_and_the_record_ends_do_not():
    # a ripple of 10 steps' period (the baffled tanks' noise lasts several steps) is noise to a
    # 10 ms mean; a jump at the very first sample (outside the kept samples) is not
    time, slow, noisy = _record(lambda t: 40.0 * np.sin(2.0 * np.pi * t / (10 * 2e-4)))
    noisy[0] += 1e6
    rms, _, raw_peak = probe_noise(time, noisy, 0.01)
    assert rms == pytest.approx(40.0 / np.sqrt(2.0), rel=0.02)
    assert raw_peak < 1e5
    with pytest.raises(ValueError, match="no samples"):
        probe_noise(time, noisy, 0.01, after=5.0)
