"""The ``shearer-doe`` command line: a thin layer over :mod:`shearer_doe.workflow`.

A :class:`~shearer_doe.errors.ShearerDoeError` (a user's mistake) becomes one line on stderr and
exit code 2; any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from shearer_doe import __version__
from shearer_doe.cli_analyze import add_analyze_command
from shearer_doe.cli_model import add_model_commands, add_simulation_commands
from shearer_doe.cli_signals import add_lab_commands, add_signal_commands
from shearer_doe.errors import ShearerDoeError

__all__ = ["main"]


def _cmd_arrays(args: argparse.Namespace) -> int:
    from shearer_doe.design.arrays import array_info, list_arrays

    infos = [array_info(n) for n in list_arrays()]
    if args.json:
        rows = [
            {
                "name": i.name,
                "runs": i.runs,
                "levels": list(i.levels),
                "columns": len(i.levels),
                "strength": i.strength,
                "regular": i.regular,
                "source": i.source,
            }
            for i in infos
        ]
        print(json.dumps({"arrays": rows}, indent=2))
        return 0
    print(f"{'array':<18} {'runs':>4} {'cols':>4} {'strength':>8}  regular  source")
    for i in infos:
        print(
            f"{i.name:<18} {i.runs:>4} {len(i.levels):>4} {i.strength:>8}  "
            f"{'yes' if i.regular else 'no':<7}  {i.source}"
        )
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    from shearer_doe.workflow import write_experiment_plan

    plan, written = write_experiment_plan(args.experiment, args.output)
    a = plan.assignment
    print(f"experiment {plan.spec.name}: {a.array_name}, {plan.n_runs} runs, {a.error_df} error df")
    print(f"why: {a.reason}")
    print(plan.assignment_table().to_string(index=False))
    factors = [f.name for f in plan.spec.factors]
    print(plan.table[["run", "order", "replicate", *factors]].to_string(index=False))
    for path in written.values():
        print(f"wrote {path}")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="shearer-doe",
        description="Orthogonal experiments on a coal shearer's walking unit: plan, run, analyse.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser(
        "arrays",
        help="list the orthogonal-array catalogue",
        description="List every catalogue array: runs, levels, strength, regular.",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_arrays)
    p = sub.add_parser(
        "plan",
        help="make the test plan and run sheet of an experiment",
        description="Choose the array, assign columns, and write plan.csv, "
        "plan.xlsx (run sheet) and assignment.csv.",
    )
    p.add_argument("experiment", help="experiment.toml")
    p.add_argument("-o", "--output", metavar="OUTDIR", help="output folder (reports/<name>)")
    p.set_defaults(func=_cmd_plan)
    add_analyze_command(sub)
    add_signal_commands(sub)
    add_lab_commands(sub)
    add_model_commands(sub)
    add_simulation_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code (0 ok, 2 user error)."""
    parser = _parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except ShearerDoeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into head & co.
        sys.stderr.close()
        return 0
