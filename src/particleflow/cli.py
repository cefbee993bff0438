"""The command line: ``particleflow run | plot | study | table | plugins``."""

from __future__ import annotations

import argparse
import sys

from .core.errors import CaseError, RunInterrupted, SimulationError


def _run(args) -> int:
    from .io.case_file import load_case
    from .io.runner import resume_run, run_case

    if args.resume:
        if args.case or args.out:
            raise CaseError("--resume", "takes the run folder only: the case and the folder "
                                        "are the run's own")
        result = resume_run(args.resume, progress=not args.quiet, overrides=args.set or [])
    else:
        if not args.case:
            raise CaseError("case", "give a case file, or --resume RUNDIR")
        case = load_case(args.case, args.set or [])
        out = args.out or f"runs/{case.values['case']['name']}"
        result = run_case(case, out, progress=not args.quiet, overwrite=args.overwrite)
    print(f"finished {result.steps} steps in {result.wall_seconds:.1f} s; run folder: "
          f"{result.folder}")
    return 0


def _plot(args) -> int:
    from .io.plots import plot_run

    try:
        made = plot_run(args.folder, args.times)
    except FileNotFoundError as error:
        raise CaseError("RUNDIR", str(error)) from None
    for path in made:
        print(path)
    return 0


def _study(args) -> int:
    from .study.execute import run_study
    from .study.spec import load_study

    study = load_study(args.study)
    out = args.out or f"studies/{study.name}"
    if args.adopt:
        from .study.adopt import adopt

        taken = adopt(study, out, args.adopt)
        if not args.quiet:
            print(f"study {study.name}: {len(taken)} run folder(s) taken in as cases: "
                  + ", ".join(taken), file=sys.stderr)
    result = run_study(study, out, scheduler=args.scheduler, workers=args.workers,
                       progress=not args.quiet, run=not args.report)
    if args.report:
        print(f"study {study.name}: table {result.out / 'results.csv'}, plots in "
              f"{result.out / 'plots'}")
        return 0
    print(f"study {study.name}: {len(result.ran)} cases run, {len(result.skipped)} finished "
          f"before, {len(result.failed)} failed; table: {result.out / 'results.csv'}")
    return 1 if result.failed else 0


def _table(args) -> int:
    from .study.report import fraction_rows, sweep_matrix

    try:
        if args.shape == "sweep":
            print(sweep_matrix(args.tables, args.metric, args.fraction))
        else:
            print(fraction_rows(args.metrics, [tuple(row) for row in args.row]))
    except (OSError, KeyError, ValueError) as error:
        raise CaseError("TABLE", f"cannot make the table: {error}") from None
    return 0


def _plugins(args) -> int:
    from .core.params import REQUIRED
    from .registry import default_registry

    registry = default_registry()
    groups = dict(registry.families)
    groups["probes (listed with [[probes]])"] = registry.probes
    groups["stages (placed with [[stages]])"] = registry.stages
    for family, entries in groups.items():
        print(f"{family}:")
        for name in sorted(entries):
            entry = entries[name]
            print(f"  {name}  [{entry.distribution}]  {entry.cls.reference}")
            for pname, param in entry.cls.params.items():
                default = "required" if param.default is REQUIRED else repr(param.default)
                print(f"      {pname} = {default}  ({param.allowed()}) {param.doc}")
    return 0


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="particleflow",
                                  description="Particle simulations from named, swappable parts.")
    commands = top.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a case file into a run folder")
    run.add_argument("case", nargs="?", help="the case file (TOML)")
    run.add_argument("--resume", metavar="RUNDIR",
                     help="go on with an interrupted run from its last checkpoint")
    run.add_argument("--out", help="the run folder (default: runs/<case name>)")
    run.add_argument("--set", action="append", metavar="PATH=VALUE",
                     help="override a case value by its dotted path, e.g. time.end=0.5")
    run.add_argument("--overwrite", action="store_true", help="reuse a folder that holds a run")
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    run.set_defaults(handler=_run)
    plot = commands.add_parser("plot", help="draw the plots of a run folder into its plots/")
    plot.add_argument("folder", metavar="RUNDIR", help="a run folder")
    plot.add_argument("--times", type=float, nargs="+", metavar="T",
                      help="snapshot times to draw (default: the case's output.plot_times)")
    plot.set_defaults(handler=_plot)
    study = commands.add_parser("study", help="run a study's cases on Dask distributed")
    study.add_argument("study", help="the study file (TOML)")
    study.add_argument("--out", help="the study folder (default: studies/<study name>)")
    study.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a "
                            "local cluster)")
    study.add_argument("--workers", type=int, help="local cluster workers (default: cores)")
    study.add_argument("--quiet", action="store_true", help="no progress lines")
    study.add_argument("--report", action="store_true",
                       help="run nothing: table and plots from the cases finished so far")
    study.add_argument("--adopt", nargs="+", metavar="RUNDIR",
                       help="run folders made outside the study (particleflow run), each "
                            "linked in as the case whose values it ran; a run that matches no "
                            "case is refused")
    study.set_defaults(handler=_study)
    table = commands.add_parser("table", help="study results as the markdown tables the docs "
                                              "quote (docs/studies.md)")
    shapes = table.add_subparsers(dest="shape", required=True)
    sweep = shapes.add_parser("sweep", help="a two-parameter grid's metric as a matrix; several "
                                            "tables of one grid are merged, the first wins")
    sweep.add_argument("tables", nargs="+", help="a study's results.csv (or several)")
    sweep.add_argument("metric", help="a column, e.g. peak_P1_Pa")
    sweep.add_argument("--fraction", action="store_true", help="divide by the base case's")
    fraction = shapes.add_parser("fraction", help="chosen cases, each metric and its fraction "
                                                  "of a reference case")
    fraction.add_argument("metrics", nargs="+", help="columns, e.g. peak_P1_Pa peak_P3_Pa")
    fraction.add_argument("--row", nargs=4, action="append", required=True,
                          metavar=("LABEL", "TABLE", "ID", "REFERENCE"),
                          help="REFERENCE: an id in TABLE, or OTHER_TABLE:ID")
    table.set_defaults(handler=_table)
    plugins = commands.add_parser("plugins", help="list every registered component")
    plugins.set_defaults(handler=_plugins)
    return top


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.handler(args)
    except CaseError as error:
        print(f"particleflow: error: {error}", file=sys.stderr)
        return 2
    except SimulationError as error:
        print(f"particleflow: the run failed: {error}", file=sys.stderr)
        return 3
    except RunInterrupted as error:
        print(f"particleflow: {error}", file=sys.stderr)
        return 130 if error.signal_name == "SIGINT" else 143
    except KeyboardInterrupt:
        print("particleflow: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
