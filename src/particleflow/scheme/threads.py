"""How many threads the compiled loops use, chosen while the run goes (docs/performance.md).

On a quiet machine the parallel loops are fastest on every core. Next to other busy processes
they are not: every parallel loop ends at a barrier that waits for the slowest thread, and a
thread the OS has descheduled in favour of another process holds all the others up (one busy
process made the 2-thread step of the paper's case ten times slower). One thread then runs on
whichever core is free and pays no barrier.

:class:`ThreadPolicy` measures instead of guessing: it times windows of steps at the thread
count in use, tries the other count for one window now and then, and keeps whichever is faster.
A tried count that loses makes the next trial wait twice as long (so a steady machine pays a
share of a percent); a window half again slower or faster than the one the choice was made on
(another process started, or stopped) brings the next trial forward. ``PARTICLEFLOW_THREADS =
fixed`` in the environment keeps numba's thread count throughout.

Changing the thread count changes no result: the default models' parallel loops write each
particle's or row's value independently, and the linear solver runs serially, so a run's probe
table is the same to the bit with one thread or two (docs/performance.md).
"""

from __future__ import annotations

import os
import statistics

import numba as nb

#: steps timed per window; the median of a window is what is compared
WINDOW = 25
#: steps before the first window (compilation, the first AMG hierarchy)
SETTLE = 10
#: windows between trials: after a trial won, and at most (the first trial follows the first
#: window)
FIRST_INTERVAL, LONGEST_INTERVAL = 20, 320
#: a tried count must be this much faster to be taken
MARGIN = 0.9
#: a window this much slower or faster than the chosen one brings the next trial forward
CHANGE = 1.5


class ThreadPolicy:
    """Fixed at ``most`` threads (``adaptive=False``, or ``most`` = 1), or adapting between
    ``most`` and one thread. ``most`` defaults to numba's thread count when the policy is made,
    so a process that set fewer threads (a study's workers take one each) keeps to them."""

    def __init__(self, adaptive: bool | None = None, most: int | None = None):
        if adaptive is None:
            adaptive = os.environ.get("PARTICLEFLOW_THREADS", "adaptive") != "fixed"
        self.most = int(most or nb.get_num_threads())
        self.adaptive = adaptive and self.most > 1
        self.count = self.most
        self._times: list[float] = []
        self._seen = 0
        self._chosen_median: float | None = None
        self._interval = 1  # the first trial right after the first window
        self._windows_since_trial = 0
        self._trial: tuple[int, float] | None = None  # (count tried, median of the window before)
        self.history: list[tuple[int, int, float]] = []  # (step, count, window median s)

    def before_step(self) -> None:
        if nb.get_num_threads() != self.count:
            nb.set_num_threads(self.count)

    def after_step(self, step: int, seconds: float) -> None:
        if not self.adaptive:
            return
        self._seen += 1
        if self._seen <= SETTLE:
            return
        self._times.append(seconds)
        if len(self._times) < WINDOW:
            return
        median = statistics.median(self._times)
        self._times.clear()
        self.history.append((step, self.count, median))
        self._window_done(median)

    def _window_done(self, median: float) -> None:
        if self._trial is not None:
            previous_count, previous_median = self._trial
            self._trial = None
            if median < MARGIN * previous_median:
                self._chosen_median = median         # the tried count wins: keep it
                self._interval = FIRST_INTERVAL
            else:
                self.count = previous_count          # it lost: back, and wait longer next time
                self._chosen_median = previous_median
                self._interval = min(max(2 * self._interval, FIRST_INTERVAL),
                                     LONGEST_INTERVAL)
            self._windows_since_trial = 0
            return
        if self._chosen_median is None:
            self._chosen_median = median
        self._windows_since_trial += 1
        if not self._chosen_median / CHANGE < median < CHANGE * self._chosen_median:
            self._interval = 0                       # the machine changed: try again now
        if self._windows_since_trial >= self._interval:
            self._trial = (self.count, median)
            self.count = 1 if self.count == self.most else self.most
