"""Study results as the markdown tables docs/studies.md quotes (``particleflow table``):

- :func:`sweep_matrix`: a two-parameter study's metric as a matrix (rows: the first grid
  axis, columns: the second), optionally as a fraction of the base case; several tables of the
  same grid are merged, each case taken from the first table in which it finished;
- :func:`fraction_rows`: chosen cases of one or more studies, each metric and its fraction of a
  reference case that may sit in another study's table.

A case not finished (yet) shows as "-".
"""

from __future__ import annotations

from ..core.errors import CaseError
from .table import read_table


def _merged(tables: list[list[dict]]) -> list[dict]:
    chosen: dict[str, dict] = {}
    for table in tables:
        for row in table:
            if row["id"] not in chosen or (chosen[row["id"]]["status"] != "finished"
                                           and row["status"] == "finished"):
                chosen[row["id"]] = row
    return list(chosen.values())


def sweep_matrix(tables: list[str], metric: str, fraction: bool = False) -> str:
    rows = _merged([read_table(path) for path in tables])
    grid = [r for r in rows if r["variation"] == "grid"]
    varied = [c for c in rows[0] if "." in c] if rows else []  # case paths; metrics have none
    if len(varied) != 2 or not grid:
        raise CaseError("TABLE", "the table is not a two-parameter grid")
    first, second = varied
    base = next((r for r in rows if r["variation"] == "base" and r["status"] == "finished"), None)
    if fraction and (base is None or not base.get(metric)):
        raise CaseError("--fraction", "needs a finished base case")
    reference = float(base[metric]) if fraction else 1.0
    firsts = sorted({r[first] for r in grid}, key=float)
    seconds = sorted({r[second] for r in grid}, key=float)
    cells = {(r[first], r[second]): r for r in grid}
    short = first.rsplit(".", 1)[-1], second.rsplit(".", 1)[-1]
    lines = [f"| {short[0]} \\ {short[1]} | " + " | ".join(seconds) + " |",
             "|---" * (len(seconds) + 1) + "|"]
    for a in firsts:
        line = []
        for b in seconds:
            row = cells.get((a, b))
            value = row.get(metric) if row and row["status"] == "finished" else ""
            if value in ("", None):
                line.append("-")
            elif value in ("True", "False"):
                line.append("yes" if value == "True" else "no")
            else:
                line.append(f"{float(value) / reference:.2f}")
        lines.append(f"| {a} | " + " | ".join(line) + " |")
    if base is not None and base.get(metric) not in (None, "", "True", "False"):
        lines.append(f"\n(base case: {metric} = {float(base[metric]):.4g})")
    return "\n".join(lines)


def _finished(table: str, case_id: str, cache: dict) -> dict | None:
    if table not in cache:
        cache[table] = {row["id"]: row for row in read_table(table)}
    row = cache[table].get(case_id)
    return row if row is not None and row["status"] == "finished" else None


def _value(row: dict | None, metric: str) -> float | None:
    if row is None or row.get(metric) in (None, ""):
        return None
    return float(row[metric])


def fraction_rows(metrics: list[str], rows: list[tuple[str, str, str, str]]) -> str:
    """``rows``: (label, table, case id, reference), the reference an id in the same table or
    ``TABLE:ID``."""
    cache: dict[str, dict] = {}
    lines = ["| case | " + " | ".join(f"{m} | fraction" for m in metrics) + " |",
             "|---" * (1 + 2 * len(metrics)) + "|"]
    for label, table, case_id, reference in rows:
        ref_table, _, ref_id = reference.rpartition(":")
        case = _finished(table, case_id, cache)
        ref = _finished(ref_table or table, ref_id, cache)
        cells = []
        for metric in metrics:
            value, ref_value = _value(case, metric), _value(ref, metric)
            cells.append("-" if value is None else f"{value:.4g}")
            cells.append("-" if value is None or not ref_value else f"{value / ref_value:.2f}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
