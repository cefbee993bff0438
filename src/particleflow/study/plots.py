"""The study's plots: the sweep over two parameters (like the paper's Fig. 7), and, for
ablations, every variant's probe histories overlaid with a table of what moved."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..analysis.run_metrics import moving_mean
from ..io.atomic import write_atomic
from ..io.plots import save_figure
from ..io.probe_table import read_probes
from .folders import FINISHED, case_folder
from .spec import Study, value_label
from .table import metric_columns


def _pressure_probes(study: Study) -> list[str]:
    named = [p["name"] for p in study.cases[0].case.values["probes"] if p["type"] == "pressure"]
    chosen = study.plots["probes"] or named
    return [n for n in chosen if n in named]


def plot_study(study: Study, out: Path, rows: dict[str, dict]) -> list[Path]:
    folder = Path(out) / "plots"
    folder.mkdir(exist_ok=True)
    made = []
    probes = _pressure_probes(study)
    if len(study.grid) == 2 and probes:
        made.append(sweep_figure(study, rows, probes, folder / "sweep.png", fraction=False))
        if rows.get("base", {}).get("status") == FINISHED:
            made.append(sweep_figure(study, rows, probes, folder / "sweep_fraction.png",
                                     fraction=True))
    variants = [c for c in study.cases if c.variation != "grid"]
    if len(variants) >= 2 or (variants and not study.grid):
        if probes:
            made.append(history_figure(study, out, rows, probes, variants,
                                       folder / "histories.png"))
        made.append(ablation_table(study, rows, variants, folder / "ablation.md"))
    return [m for m in made if m is not None]


def sweep_figure(study: Study, rows, probes, target: Path, fraction: bool) -> Path | None:
    """Peak pressure per probe against each grid axis, one curve per value of the other."""
    axes_paths = list(study.grid)
    base = rows.get("base", {})
    figure = Figure(figsize=(10, 3.0 * len(probes) + 0.5), layout="constrained")
    panels = figure.subplots(len(probes), 2, squeeze=False)
    for row_index, probe in enumerate(probes):
        key = f"peak_{probe}_Pa"
        reference = base.get(key) if fraction else None
        if fraction and not reference:
            return None
        for column, (along, across) in enumerate([axes_paths, axes_paths[::-1]]):
            ax = panels[row_index, column]
            # a sequential colour map, so the curves read in the order of their parameter
            colours = _sequence(len(study.grid[across]))
            for colour, other in zip(colours, study.grid[across]):
                xs, ys = [], []
                for value in study.grid[along]:
                    case = next(c for c in study.cases if c.variation == "grid"
                                and c.varied[along] == value and c.varied[across] == other)
                    result = rows.get(case.id, {})
                    if result.get("status") == FINISHED and key in result:
                        xs.append(value)
                        ys.append(result[key] / reference if fraction else result[key] / 1e3)
                ax.plot(xs, ys, "o-", ms=3, color=colour,
                        label=f"{across.rsplit('.', 1)[-1]} = {value_label(other)}")
            if fraction:
                ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
            ax.set_xlabel(along.rsplit(".", 1)[-1])
            ax.set_ylabel(f"{probe} peak" + (" / unbaffled" if fraction else " (kPa)"))
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    after, smooth = study.metrics["after"], study.metrics["smooth"]
    figure.suptitle(f"{study.name}: peaks over t >= {after:g} s"
                    + (f", {smooth * 1e3:g} ms mean" if smooth else ", per-step values"))
    return save_figure(figure, target)


def _sequence(count: int) -> list:
    from matplotlib import colormaps

    return [colormaps["viridis"](0.9 * k / max(count - 1, 1)) for k in range(count)]


def history_figure(study: Study, out: Path, rows, probes, variants, target: Path) -> Path:
    """Every finished variant's pressure history at each probe, overlaid."""
    figure = Figure(figsize=(10, 2.2 * len(probes) + 0.6), layout="constrained")
    panels = figure.subplots(len(probes), 1, sharex=True, squeeze=False)[:, 0]
    smooth = study.metrics["smooth"]
    drawn = 0
    for case in variants:
        if rows.get(case.id, {}).get("status") != FINISHED:
            continue
        drawn += 1
        table = read_probes(case_folder(out, case))
        for ax, probe in zip(panels, probes):
            ax.plot(table["time"], moving_mean(table["time"], table[probe], smooth) / 1e3,
                    lw=0.8, label=case.id)
    for ax, probe in zip(panels, probes):
        ax.set_ylabel(f"{probe} (kPa)" + (f", {smooth * 1e3:g} ms mean" if smooth else ""))
        ax.grid(alpha=0.3)
    if drawn:  # a report before any case finished draws empty panels, without a legend
        panels[0].legend(fontsize=7, loc="upper left")
    panels[-1].set_xlabel("t (s)")
    return save_figure(figure, target)


def ablation_table(study: Study, rows, variants, target: Path) -> Path:
    """Markdown: each variant's metrics, and their change against the base case in per cent."""
    columns = [m for m in metric_columns({c.id: rows.get(c.id, {}) for c in variants})
               if m not in ("steps",)]
    base = rows.get("base", {})
    lines = ["| case | status | " + " | ".join(columns) + " |",
             "|---" * (len(columns) + 2) + "|"]
    for case in variants:
        row = rows.get(case.id, {})
        cells = []
        for name in columns:
            value = row.get(name)
            if value is None:
                cells.append("")
                continue
            text = _format(value)
            reference = base.get(name)
            if (case.id != "base" and isinstance(value, float) and isinstance(reference, float)
                    and reference != 0.0 and np.isfinite(reference)):
                text += f" ({100.0 * (value / reference - 1.0):+.1f} %)"
            cells.append(text)
        lines.append(f"| {case.id} | {row.get('status', 'pending')} | " + " | ".join(cells)
                     + " |")
    write_atomic(target, "\n".join(lines) + "\n")
    return target


def _format(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
