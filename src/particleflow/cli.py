"""The command line: ``particleflow run | plot | plugins``."""

from __future__ import annotations

import argparse
import sys

from .core.errors import CaseError, SimulationError


def _run(args) -> int:
    from .io.case_file import load_case
    from .io.runner import run_case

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


def _plugins(args) -> int:
    from .core.params import REQUIRED
    from .core.registry import default_registry

    registry = default_registry()
    for family, entries in registry.families.items():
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
    run.add_argument("case", help="the case file (TOML)")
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
    except KeyboardInterrupt:
        print("particleflow: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
