"""How many threads the compiled loops use, chosen while the run goes (docs/performance.md).

On a quiet machine the parallel loops are fastest on every core. Next to other busy processes
they are not: every parallel loop ends at a barrier that waits for the slowest thread, and a
thread the OS has descheduled in favour of another process holds all the others up (next to
one busy process the 2-thread step of the paper's case took 88-115 ms against 55-74 quiet,
numba's omp layer; the one-thread step 65-67 ms either way: docs/performance.md). One thread
then runs on whichever core is free and pays no barrier.

:class:`ThreadPolicy` measures instead of guessing: it times windows of steps at the thread
count in use, tries the other count for one window now and then, and keeps it if its median
beats the median of the last few windows by a tenth.
A tried count that loses makes the next trial wait twice as long (so a steady machine pays a
share of a percent); a window half again slower than the recent ones on every thread (another
process started), or half again faster on one, brings the next trial forward. On one thread
the trials stay at least every thousand steps: a load that went away does not make a single
thread faster. ``PARTICLEFLOW_THREADS = fixed`` in the environment keeps numba's thread count
throughout.

Changing the thread count changes no result: the parallel loops write each particle's or row's
value on its own, the V-cycle CG runs serially, and the compiled Jacobi-CG sums its dot
products in fixed blocks (models/linear_solver/cg.py), so a run's probe table is the same to the
bit with one thread or two (docs/performance.md; tests/test_threads.py).
"""

from __future__ import annotations

import os
import statistics

import numba as nb

#: steps timed per window; the median of a window is what is compared
WINDOW = 25
#: steps before the first window (compilation, the first AMG hierarchy)
SETTLE = 10
#: windows between trials: after a trial won, at most on all threads, at most on one (the first
#: trial follows the first window)
FIRST_INTERVAL, LONGEST_INTERVAL, ONE_THREAD_INTERVAL = 20, 320, 40
#: a tried count must be this much faster to be taken
MARGIN = 0.9
#: a window this much slower (on all threads) or faster (on one) than the recent ones brings
#: the next trial forward
CHANGE = 1.5
#: windows at the chosen count whose median is the reference a trial must beat
RECENT = 4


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
        self._recent: list[float] = []   # window medians at the chosen count, newest last
        self._interval = 1  # the first trial right after the first window
        self._windows_since_trial = 0
        self._trial: int | None = None   # the count the current window is a trial of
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

    def _reference(self) -> float:
        return statistics.median(self._recent)

    def _window_done(self, median: float) -> None:
        if self._trial is not None:
            self._trial = None
            other = 1 if self.count == self.most else self.most
            if median < MARGIN * self._reference():
                self._recent = [median]              # the tried count wins: keep it
                self._interval = FIRST_INTERVAL
            else:
                self.count = other                   # it lost: back, and wait longer next time
                # (on one thread, not too long: a load that went away does not make a single
                # thread faster, so only a trial finds the free core again)
                longest = LONGEST_INTERVAL if other == self.most else ONE_THREAD_INTERVAL
                self._interval = min(max(2 * self._interval, FIRST_INTERVAL), longest)
            self._windows_since_trial = 0
            return
        self._recent = (self._recent + [median])[-RECENT:]
        self._windows_since_trial += 1
        reference = self._reference()
        # the machine changed in the direction the other count would answer: more load on
        # all threads (try one), or less on one (try all)
        if (self.count == self.most and median > CHANGE * reference) or \
                (self.count == 1 and median < reference / CHANGE):
            self._recent = [median]                  # the old windows no longer tell
            self._interval = 0
        if self._windows_since_trial >= self._interval:
            self._trial = self.count = 1 if self.count == self.most else self.most
