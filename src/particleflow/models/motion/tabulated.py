"""A tank motion read from a measured record: time and displacement (surge, heave) or angle
(roll) in a CSV file, interpolated by a cubic spline."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from ...core.errors import CaseError
from ...core.interfaces import Motion
from ...core.params import Param

QUANTITIES = ("surge", "heave", "roll")


def read_record(path: str, where: str = "motion.file") -> tuple[np.ndarray, np.ndarray]:
    """Two columns, time (s) and value (m or rad), comma-separated; '#' lines and one header
    line are skipped. Any other line that is not two finite numbers is refused by its number,
    and so are times that do not increase."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise CaseError(where, f"cannot read {path!r}: {reason} (a relative path is taken from "
                               f"the folder particleflow runs in)") from None
    times, values, header_seen = [], [], False
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = [f.strip() for f in stripped.split(",")]
        try:
            numbers = [float(f) for f in fields]
        except ValueError:
            if not times and not header_seen:
                header_seen = True  # a header line of names
                continue
            raise CaseError(where, f"{path}, line {number}: {stripped[:60]!r} is not two "
                                   f"numbers (time, value)") from None
        if len(numbers) != 2 or not all(math.isfinite(v) for v in numbers):
            raise CaseError(where, f"{path}, line {number}: expected two finite numbers (time, "
                                   f"value), got {stripped[:60]!r}")
        if times and numbers[0] <= times[-1]:
            raise CaseError(where, f"{path}, line {number}: time {numbers[0]!r} does not "
                                   f"increase (previous {times[-1]!r})")
        times.append(numbers[0])
        values.append(numbers[1])
    if len(times) < 4:
        raise CaseError(where, f"{path}: {len(times)} rows; a spline needs at least 4")
    if times[0] > 0.0:
        raise CaseError(where, f"{path}: the record starts at t = {times[0]!r} s; it must "
                               f"cover t = 0")
    return np.array(times), np.array(values)


class TabulatedMotion(Motion):
    """Surge (x), heave (y) or roll (angle about ``centre``) from a measured record.

    The value is interpolated by a C2 cubic spline and the walls' velocity is the spline's own
    derivative, so velocity and position agree exactly. The tank is placed at its case-file
    position at t = 0: the motion applied is value(t) - value(0). A run must end within the
    record (checked before it starts).
    """

    name = "tabulated"
    reference = "measured motion records of sloshing experiments"
    params = {
        "file": Param("", "CSV of time (s), value (m, or rad for roll)", kind=str),
        "times": Param([], "the record inline instead of a file: times (s)", kind=list),
        "values": Param([], "the record inline: values (m, or rad for roll)", kind=list),
        "quantity": Param("surge", "what the value is", kind=str, choices=QUANTITIES),
        "centre": Param([0.4, 0.25], "roll centre in the tank frame at t = 0", kind=list,
                        length=2, unit="m"),
    }

    #: a valid instance for the contract tests (the defaults name no record)
    example = {"times": [0.0, 0.25, 0.5, 0.75, 1.0, 10.0], "values": [0.0, 0.01, 0.0, -0.01, 0.0, 0.0]}

    def setup(self):
        if bool(self.file) == bool(self.times or self.values):
            raise CaseError("motion.file", "a tabulated motion needs a record: file = "
                                           "'record.csv', or times = [...] and values = [...]")
        if self.file:
            times, values = read_record(self.file)
        else:
            times, values = self._inline()
        self._spline = CubicSpline(times, values)
        self._start = float(self._spline(0.0))
        self._end = float(times[-1])
        self._centre = np.asarray(self.centre, dtype=np.float64)

    def _inline(self) -> tuple[np.ndarray, np.ndarray]:
        times = np.asarray(self.times, dtype=np.float64)
        values = np.asarray(self.values, dtype=np.float64)
        if times.size != values.size or times.size < 4:
            raise CaseError("motion.values", f"times and values must be lists of one length, at "
                                             f"least 4 (got {times.size} and {values.size})")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
            raise CaseError("motion.values", "times and values must be finite numbers")
        if np.any(np.diff(times) <= 0) or times[0] > 0.0:
            raise CaseError("motion.times", "must increase and start at or before t = 0")
        return times, values

    def check_end_time(self, end: float) -> None:
        if end > self._end * (1 + 1e-12):
            raise CaseError("time.end", f"{end!r} s is past the end of the motion record "
                                        f"{self.file!r} ({self._end!r} s)")

    def value(self, t: float) -> tuple[float, float]:
        """The motion's value relative to t = 0 and its rate at time t."""
        return float(self._spline(t)) - self._start, float(self._spline(t, 1))

    def rigid_transform(self, t, points):
        value, rate = self.value(t)
        if self.quantity == "roll":
            if points.shape[1] != 2:
                raise CaseError("motion.quantity", "roll is a rotation in the plane: 2-D only")
            c, s = math.cos(value), math.sin(value)
            arm = points - self._centre
            turned = np.column_stack([c * arm[:, 0] - s * arm[:, 1],
                                      s * arm[:, 0] + c * arm[:, 1]])
            return self._centre + turned, rate * np.column_stack([-turned[:, 1], turned[:, 0]])
        axis = np.zeros(points.shape[1])
        axis[0 if self.quantity == "surge" else 1] = 1.0
        return points + value * axis, np.broadcast_to(rate * axis, points.shape).copy()
