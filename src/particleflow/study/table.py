"""The study's table: one row per case with its varied values and its metrics (CSV)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..io.atomic import write_atomic
from .spec import Study, value_label

#: metric columns in this order when present; any others follow, sorted
ORDER = ("max_runup_m", "roof_hit", "mean_ppe_iterations", "ms_per_step", "steps",
         "wall_seconds")


def metric_columns(rows: dict[str, dict]) -> list[str]:
    names = {k for row in rows.values() for k in row if k not in ("status", "error")}
    peaks = sorted(n for n in names if n.startswith("peak_"))
    gauges = sorted(n for n in names if n.startswith("max_") and n != "max_runup_m")
    known = [n for n in ORDER if n in names]
    rest = sorted(names - set(peaks) - set(gauges) - set(known))
    return peaks + gauges + known + rest


def write_table(path: Path, study: Study, rows: dict[str, dict]) -> None:
    """results.csv: id, variation, status, each varied path, the metrics, the peak window, error."""
    varied = study.varied_paths
    metrics = metric_columns(rows)
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["id", "variation", "status", *varied, *metrics, "after_s", "smooth_s", "error"])
    for case in study.cases:
        row = rows.get(case.id, {"status": "pending"})
        writer.writerow([case.id, case.variation, row["status"],
                         *(value_label(case.varied[p]) if p in case.varied else "" for p in varied),
                         *(_cell(row.get(m)) for m in metrics),
                         study.metrics["after"], study.metrics["smooth"], row.get("error", "")])
    write_atomic(path, buffer.getvalue())


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def read_table(path: str | Path) -> list[dict[str, str]]:
    """The rows of a results.csv; a table of an older version, whose ``variation`` column was
    named ``kind``, reads the same."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        if "variation" not in row and "kind" in row:
            row["variation"] = row.pop("kind")
    return rows
