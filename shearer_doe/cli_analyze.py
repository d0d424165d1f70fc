"""``shearer-doe analyze``: range analysis, ANOVA, S/N and prediction of a table of runs."""

from __future__ import annotations

import argparse
from pathlib import Path

from shearer_doe._options import GOALS, POOL_RULES, SN_KINDS
from shearer_doe.errors import ConfigError, InvalidParameterError

__all__ = ["add_analyze_command"]

_MAX_PRINTED = 4


def _split(text: str | None) -> list[str] | None:
    return None if text is None else [t.strip() for t in text.split(",") if t.strip()]


def _settings(args: argparse.Namespace, cls):
    """The analysis settings; a bad combination names the flag (``--target`` ...)."""
    try:
        return cls(
            goal=args.goal,
            target=args.target,
            sn=args.sn,
            pool=args.pool,
            alpha=args.alpha,
            confirmation_runs=args.confirmation_runs,
        )
    except InvalidParameterError as exc:
        name = str(exc).split("`")[1] if str(exc).count("`") >= 2 else ""
        flag = f"--{name.replace('_', '-')}: " if name else ""
        raise ConfigError(f"{flag}{exc}") from None


def _run(args: argparse.Namespace) -> int:
    from shearer_doe import report, workflow
    from shearer_doe.analysis.summary import AnalysisSettings, contribution_matrix

    settings = _settings(args, AnalysisSettings)
    if args.plan or args.responses:
        if not (args.plan and args.responses) or args.table:
            raise ConfigError(
                "use either TABLE.csv --columns ... or --plan PLAN.csv --responses RESPONSES.csv."
            )
        analyses = workflow.analyze_plan(
            args.plan, args.responses, settings=settings, responses=_split(args.response)
        )
        source = f"{args.plan} + {args.responses}"
    else:
        if not args.table or not args.columns:
            raise ConfigError("give TABLE.csv with --columns A,B,... (or --plan and --responses).")
        analyses = workflow.analyze_table(
            args.table,
            _split(args.columns),
            response=args.response,
            replicates=_split(args.replicates),
            empty=_split(args.empty) or [],
            settings=settings,
        )
        source = args.table
    if len(analyses) <= _MAX_PRINTED:
        for a in analyses:
            print(report.format_analysis(a))
    else:
        matrix = contribution_matrix(analyses)
        wide = matrix.pivot(index="response", columns="source", values="contribution_pct")
        print(f"{len(analyses)} responses; percent contribution (SS/SS_T):")
        print(wide.round(1).to_string())
    meta = {
        "source": str(source),
        "settings": {"goal": args.goal, "sn": args.sn, "pool": args.pool, "alpha": args.alpha},
    }
    if args.json:
        print(f"wrote {report.write_json(report.results_dict(analyses, meta=meta), args.json)}")
    if args.output:
        files = report.write_analysis_report(
            analyses, Path(args.output), meta=meta, title=f"Factor analysis: {source}"
        )
        print(f"wrote {len(files)} files to {args.output} (open {files['index.html']})")
    return 0


def add_analyze_command(sub: argparse._SubParsersAction) -> None:
    """Register ``analyze`` on the top-level sub-parsers."""
    p = sub.add_parser(
        "analyze",
        help="range analysis, ANOVA, S/N and prediction of a table of runs",
        description="Analyse a table of runs (typed in from a paper, or a plan + responses): "
        "K/k/R range analysis, ANOVA with empty-column and replicate error and "
        "pooling, S/N ratios, prediction at the optimum.",
    )
    p.add_argument("table", nargs="?", help="CSV table, one row per run")
    p.add_argument("--columns", help="design columns in array order, e.g. A,B,AxB,C")
    p.add_argument("--response", help="response column (with --plan: comma list to select)")
    p.add_argument("--replicates", help="columns that repeat one run's measurement (error e2)")
    p.add_argument("--empty", help="empty columns (error e1), e.g. e1,e2")
    p.add_argument("--plan", help="plan.csv written by `shearer-doe plan`")
    p.add_argument("--responses", help="responses.csv with a `run` column")
    p.add_argument("--goal", choices=GOALS, default="smaller", help="which mean is best")
    p.add_argument("--target", type=float, help="target of a nominal goal")
    p.add_argument("--sn", choices=SN_KINDS, help="S/N ratio to analyse as well")
    p.add_argument(
        "--pool", default="none", help=f"pooling rule: {', '.join(POOL_RULES[:-1])} or manual:A,B"
    )
    p.add_argument("--alpha", type=float, default=0.05, help="level for retained effects")
    p.add_argument("--confirmation-runs", type=int, default=1, help="runs of a confirmation test")
    p.add_argument("--json", metavar="OUT.json", help="write the results as JSON")
    p.add_argument("-o", "--output", metavar="OUTDIR", help="write CSV, PNG, XLSX and HTML")
    p.set_defaults(func=_run)
