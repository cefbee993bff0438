"""Figures and tables of docs/validation.md, made from run folders.

    python tools/plot_validation.py dam-break RUNDIR --out docs/figures/dam_break_front.png
    python tools/plot_validation.py sloshing RUNDIR [RUNDIR ...] --labels A B --out PNG
    python tools/plot_validation.py peaks RUNDIR --omega 5.39

``peaks`` prints, per excitation period, the largest pressure at each probe and the largest
elevation at each gauge (a markdown table); ``sloshing`` overlays the probe histories of
several runs (e.g. two settings, or several resolutions).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from particleflow.io.probe_table import read_probes

DATA = Path(__file__).resolve().parents[1] / "docs" / "data"


def _manifest(folder: Path) -> dict:
    return json.loads((Path(folder) / "manifest.json").read_text())


def _save(figure: Figure, out: str) -> None:
    FigureCanvasAgg(figure)
    figure.savefig(out, dpi=100)
    print(f"wrote {out}")


def _reference(name: str) -> dict[str, np.ndarray]:
    """A reference CSV: '#' comment lines, then a header line, then numbers."""
    lines = [line for line in (DATA / name).read_text().splitlines()
             if line.strip() and not line.startswith("#")]
    values = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {key.strip(): values[:, k] for k, key in enumerate(lines[0].split(","))}


def dam_break(args) -> None:
    folder = Path(args.run)
    manifest, probes = _manifest(folder), read_probes(folder)
    block = manifest["case"]["geometry"]["blocks"][0]["size"]
    a, g = block[0], 9.81
    figure = Figure(figsize=(9, 3.6), layout="constrained")
    front_ax, column_ax = figure.subplots(1, 2)
    front = _reference("martin_moyce_1952.csv")
    front_ax.plot(front["T"], front["Z"], "ks", ms=4, label="Martin & Moyce 1952")
    front_ax.plot(probes["time"] * np.sqrt(2 * g / a), probes["front"] / a, label="particleflow")
    front_ax.set(xlabel="T = t sqrt(2g/a)", ylabel="Z = x/a", title="surge front", xlim=(0, 3.5),
                 ylim=(1, 4.2))
    if "column" in probes:
        height = _reference("martin_moyce_1952_height.csv")
        column_ax.plot(height["tau"], height["eta"], "ks", ms=4, label="Martin & Moyce 1952")
        column_ax.plot(probes["time"] * np.sqrt(g / a), probes["column"] / (2 * a),
                       label="particleflow")
        column_ax.set(xlabel="tau = t sqrt(g/a)", ylabel="eta = h/(2a)", title="column height",
                      xlim=(0, 3.5))
    for ax in (front_ax, column_ax):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    _save(figure, args.out)


def sloshing(args) -> None:
    labels = args.labels or [Path(r).name for r in args.runs]
    tables = [read_probes(r) for r in args.runs]
    names = [p["name"] for p in _manifest(args.runs[0])["case"]["probes"]
             if p["type"] == "pressure"]
    figure = Figure(figsize=(9, 2.0 * len(names) + 0.6), layout="constrained")
    axes = figure.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names):
        for label, table in zip(labels, tables):
            keep = (table["time"] >= args.start) & (table["time"] <= args.end)
            ax.plot(table["time"][keep], table[name][keep] / 1e3, lw=0.6, label=label)
        ax.set_ylabel(f"{name} (kPa)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("t (s)")
    _save(figure, args.out)


def peaks(args) -> None:
    manifest, table = _manifest(args.run), read_probes(args.run)
    period = 2 * np.pi / args.omega
    probes = manifest["case"]["probes"]
    columns = [p["name"] for p in probes if p["type"] in ("pressure", "elevation")]
    print("| period | " + " | ".join(
        f"{n} max ({'kPa' if p['type'] == 'pressure' else 'm'})" for n, p in
        zip(columns, [p for p in probes if p['type'] in ('pressure', 'elevation')])) + " |")
    print("|---" * (len(columns) + 1) + "|")
    t = table["time"]
    for k in range(int(t[-1] // period)):
        window = (t >= k * period) & (t < (k + 1) * period)
        cells = []
        for p in probes:
            if p["type"] == "pressure":
                cells.append(f"{np.nanmax(table[p['name']][window]) / 1e3:.2f}")
            elif p["type"] == "elevation":
                cells.append(f"{np.nanmax(table[p['name']][window]):.3f}")
        print(f"| {k + 1} ({k * period:.2f}-{(k + 1) * period:.2f} s) | " + " | ".join(cells)
              + " |")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    one = commands.add_parser("dam-break")
    one.add_argument("run")
    one.add_argument("--out", required=True)
    one.set_defaults(handler=dam_break)
    many = commands.add_parser("sloshing")
    many.add_argument("runs", nargs="+")
    many.add_argument("--labels", nargs="+")
    many.add_argument("--start", type=float, default=0.0)
    many.add_argument("--end", type=float, default=np.inf)
    many.add_argument("--out", required=True)
    many.set_defaults(handler=sloshing)
    table = commands.add_parser("peaks")
    table.add_argument("run")
    table.add_argument("--omega", type=float, default=5.39)
    table.set_defaults(handler=peaks)
    args = parser.parse_args(argv)
    args.handler(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
