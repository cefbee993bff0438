"""A two-parameter study's metric as a markdown matrix (rows: the first grid axis, columns:
the second), optionally as a fraction of the base case, from its results.csv.

    python tools/sweep_table.py studies/baffle_sweep/results.csv peak_P1_Pa --fraction
    python tools/sweep_table.py studies/baffle_sweep/results.csv max_runup_m
    python tools/sweep_table.py A/results.csv B/results.csv peak_P1_Pa   # merged, A first

Cases not finished (yet) are shown as "-". With several tables (reports of the same grid),
each case is taken from the first table in which it is finished.
"""

from __future__ import annotations

import argparse

from particleflow.study.table import read_table


def _merged(tables: list[list[dict]]) -> list[dict]:
    chosen: dict[str, dict] = {}
    for table in tables:
        for row in table:
            if row["id"] not in chosen or (chosen[row["id"]]["status"] != "finished"
                                           and row["status"] == "finished"):
                chosen[row["id"]] = row
    return list(chosen.values())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tables", nargs="+", help="a study's results.csv (or several)")
    parser.add_argument("metric", help="a column, e.g. peak_P1_Pa")
    parser.add_argument("--fraction", action="store_true", help="divide by the base case's")
    args = parser.parse_args(argv)
    rows = _merged([read_table(path) for path in args.tables])
    grid = [r for r in rows if r["kind"] == "grid"]
    varied = [c for c in rows[0] if "." in c]  # dotted case paths; metric names have no dot
    if len(varied) != 2 or not grid:
        raise SystemExit("the table is not a two-parameter grid")
    first, second = varied
    base = next((r for r in rows if r["kind"] == "base" and r["status"] == "finished"), None)
    if args.fraction and (base is None or not base.get(args.metric)):
        raise SystemExit("--fraction needs a finished base case")
    reference = float(base[args.metric]) if args.fraction else 1.0
    firsts = sorted({r[first] for r in grid}, key=float)
    seconds = sorted({r[second] for r in grid}, key=float)
    cells = {(r[first], r[second]): r for r in grid}
    short = first.rsplit(".", 1)[-1], second.rsplit(".", 1)[-1]
    print(f"| {short[0]} \\ {short[1]} | " + " | ".join(seconds) + " |")
    print("|---" * (len(seconds) + 1) + "|")
    for a in firsts:
        line = []
        for b in seconds:
            row = cells.get((a, b))
            value = row.get(args.metric) if row and row["status"] == "finished" else ""
            if value in ("", None):
                line.append("-")
            elif value in ("True", "False"):
                line.append("yes" if value == "True" else "no")
            else:
                line.append(f"{float(value) / reference:.2f}")
        print(f"| {a} | " + " | ".join(line) + " |")
    if base is not None and base.get(args.metric) not in (None, "", "True", "False"):
        print(f"\n(base case: {args.metric} = {float(base[args.metric]):.4g})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
