"""Chosen cases of one or more studies as a markdown table: each metric and its fraction of a
reference case, which may sit in another study's table (a baffled case at 4 mm against the
unbaffled 4 mm case of the resolution study, say).

    python tools/fraction_table.py peak_P1_Pa peak_P3_Pa \\
        --row "h/d 0.8, w/L 0.1, 8 mm" studies/baffle_sweep/results.csv \\
              h_over_d=0.8_w_over_L=0.1 base \\
        --row "h/d 0.8, w/L 0.1, 4 mm" studies/baffle_fine/results.csv \\
              h_over_d=0.8_w_over_L=0.1 studies/resolution/results.csv:spacing=0.004

Each --row is LABEL TABLE ID REFERENCE, where REFERENCE is an id in TABLE or TABLE:ID. A case
that has not finished is shown as "-".
"""

from __future__ import annotations

import argparse

from particleflow.study.table import read_table


def _row(table: str, case_id: str, cache: dict) -> dict | None:
    if table not in cache:
        cache[table] = {row["id"]: row for row in read_table(table)}
    row = cache[table].get(case_id)
    return row if row is not None and row["status"] == "finished" else None


def _value(row: dict | None, metric: str) -> float | None:
    if row is None or row.get(metric) in (None, ""):
        return None
    return float(row[metric])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("metrics", nargs="+", help="columns, e.g. peak_P1_Pa peak_P3_Pa")
    parser.add_argument("--row", nargs=4, action="append", required=True,
                        metavar=("LABEL", "TABLE", "ID", "REFERENCE"))
    args = parser.parse_args(argv)
    cache: dict[str, dict] = {}
    print("| case | " + " | ".join(f"{m} | fraction" for m in args.metrics) + " |")
    print("|---" * (1 + 2 * len(args.metrics)) + "|")
    for label, table, case_id, reference in args.row:
        ref_table, _, ref_id = reference.rpartition(":")
        case = _row(table, case_id, cache)
        ref = _row(ref_table or table, ref_id, cache)
        cells = []
        for metric in args.metrics:
            value, ref_value = _value(case, metric), _value(ref, metric)
            cells.append("-" if value is None else f"{value:.4g}")
            cells.append("-" if value is None or not ref_value else f"{value / ref_value:.2f}")
        print(f"| {label} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
