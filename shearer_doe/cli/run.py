"""``shearer-doe run``: plan, simulate, measure and analyse in one go (what ``make demo`` runs).

Exit code 0 when every run was simulated and measured, 1 when some failed (listed, with their
reasons in DIR/bad_runs.csv; the analysis is skipped, with the reason, when too few runs are
left), 2 for a user error.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from shearer_doe.cli._common import add_lang
from shearer_doe.cli.simulate import add_run_options, backend, report_failures

HELP = "plan, simulate, measure and analyse in one go"
DESCRIPTION = (
    "Plan, simulate every run, compute the responses and rank the factors; writes plan.csv, "
    "recordings/, responses.csv, analysis/ and the experiment report report/."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Register the arguments."""
    add_run_options(p)
    add_lang(p, "of the analysis pages and the experiment report")
    p.add_argument("--no-report", action="store_true", help="skip the experiment report (report/)")


def run(args: argparse.Namespace) -> int:
    """Run the whole experiment and report."""
    from shearer_doe.run import run_experiment

    result = run_experiment(
        args.experiment,
        args.output,
        duration_s=args.duration_s,
        **backend(args),
        report_lang=None if args.no_report else args.lang,
        lang=args.lang,
    )
    print(result.summary())
    return report_failures(result.failed, Path(args.output) / "bad_runs.csv")
