"""What ``shearer-doe run`` does: plan, simulate, measure, analyse and report, in one call.

The top of the library's layers: it composes :mod:`shearer_doe.pipeline` (plan, simulation,
responses) and :mod:`shearer_doe.report` (the analysis pages and the experiment report), which
neither of them may import.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from shearer_doe._options import BOOTS
from shearer_doe._summary import Block, ResultMixin, Summary
from shearer_doe.analysis.design_table import design_from_plan
from shearer_doe.analysis.summary import AnalysisSet, AnalysisSettings, analyze_response
from shearer_doe.design.plan import Plan
from shearer_doe.errors import ConfigError, FileSystemError, ShearerDoeError
from shearer_doe.i18n import check_lang, tr
from shearer_doe.io.experiment_meta import write_experiment_meta
from shearer_doe.io.publish import publish_together
from shearer_doe.io.tables import write_plan, write_tables
from shearer_doe.pipeline.ingest import (
    SE_SUFFIX,
    IngestResult,
    responses_from_recordings,
    rms_columns,
)
from shearer_doe.pipeline.simulation_runs import SimulationBatch, simulate_experiment

__all__ = ["ExperimentRun", "run_experiment"]

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class ExperimentRun(ResultMixin):
    """Everything :func:`run_experiment` did: the runs, the responses, the analyses, the report.

    Attributes
    ----------
    simulation : SimulationBatch
    responses : IngestResult
        Response tables of the recordings (``responses.wide`` has one row per measured run;
        ``responses.bad_runs`` the runs left out, a failed simulation's reason included).
    analyses : AnalysisSet or None
        None when the runs left after failures could not be analysed.
    report : Path or None
        The report's ``index.html`` (None without an analysis).
    needs_time_domain : dict of int to list of str
        Runs of the linear route whose assumptions do not hold, with the reasons.
    analysis_error : str or None
        Why there is no analysis (None when there is one).
    experiment_report : Path or None
        The experiment report's ``report/report.html`` (None when not asked for or without an
        analysis).
    """

    simulation: SimulationBatch
    responses: IngestResult
    analyses: AnalysisSet | None
    report: Path | None
    needs_time_domain: dict[int, list[str]]
    analysis_error: str | None = None
    experiment_report: Path | None = None

    @property
    def plan(self) -> Plan:
        """The experiment's plan."""
        return self.simulation.plan

    @property
    def failed(self) -> dict[int, str]:
        """Runs left out (failed to simulate or to measure), with the reason: ``bad_runs.csv``."""
        bad = self.responses.bad_runs
        return {int(r): str(why) for r, why in zip(bad["run"], bad["reason"], strict=True)}

    def relative_se(self) -> tuple[float, float]:
        """Median and worst relative standard error of a run's value.

        Median and worst (over the responses) median relative standard error of a run's
        value; NaN when no response carries standard errors.
        """
        rel = [
            u.relative_median
            for a in self.analyses or ()
            if (u := a.uncertainty()) is not None and math.isfinite(u.relative_median)
        ]
        if not rel:
            return float("nan"), float("nan")
        return float(pd.Series(rel).median()), float(max(rel))

    def to_frame(self) -> pd.DataFrame:
        """The contribution matrix of every analysed response (empty without an analysis)."""
        if self.analyses is None:
            return pd.DataFrame()
        return self.analyses.contribution_matrix()

    def summary(self) -> Summary:
        """Runs measured, responses analysed, the standard errors, runs that need attention."""
        measured = f"{len(self.responses.wide)} runs simulated and measured"
        if self.analyses is None:
            title = f"{measured}; no analysis: {self.analysis_error}"
        else:
            title = f"{measured}; analysis of {len(self.analyses)} responses in {self.report}"
        blocks = []
        median, worst = self.relative_se()
        if math.isfinite(median):
            blocks.append(
                Block(
                    "standard error of a run's boot RMS (batch means): median "
                    f"{100 * median:.1f} % of the value, worst response {100 * worst:.1f} %"
                )
            )
        notes = [
            f"run {run} needs the time-domain model: {'; '.join(reasons)}"
            for run, reasons in sorted(self.needs_time_domain.items())
        ]
        notes += [f"run {run} failed: {why}" for run, why in sorted(self.failed.items())]
        if self.experiment_report is not None:
            blocks.append(Block(f"experiment report: {self.experiment_report}"))
        return Summary(title, blocks, notes)


def _run_responses(res: IngestResult) -> list[str]:
    """The responses ``run`` analyses.

    The responses ``run`` analyses: every ``rms_<point>_<axis>``, and the stick-slip metrics
    where the runs differ in them.
    """
    from shearer_doe.signals.stick_slip import STICK_METRICS

    names = rms_columns(res.wide)
    names += [
        c
        for c in (f"{k}_{b}" for k in STICK_METRICS for b in BOOTS)
        if c in res.wide and res.wide[c].std() > 0
    ]
    return names


def run_experiment(
    path: str | Path,
    outdir: str | Path,
    *,
    duration_s: float | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    retries: int = 2,
    force: bool = False,
    progress: bool = True,
    report_lang: str | None = "en",
    lang: str = "en",
) -> ExperimentRun:
    """Plan, simulate, measure and analyse: what ``shearer-doe run`` does.

    Writes ``plan.csv``, ``recordings/``, the response tables and ``analysis/``; the RMS of every
    boot and axis is analysed (textbook pooling of MS below the error MS). ``workers``,
    ``scheduler``, ``retries``, ``force`` and ``progress`` are those of
    :func:`~shearer_doe.pipeline.simulation_runs.simulate_experiment`. Runs that failed (in the
    simulation or the measurement) are in ``bad_runs.csv`` with their reasons; when too few runs
    are left to analyse, the analysis is skipped and ``analysis_error`` says why.
    ``experiment.json`` is written beside the plan and, last, the experiment report ``report/``
    in ``report_lang`` (PNG figures; None: no report, see
    :func:`shearer_doe.report.build_report`); the analysis pages ``analysis/`` are in ``lang``
    (``"en"`` or ``"zh"``).

    Returns
    -------
    ExperimentRun

    Raises
    ------
    ConfigError
        For a bad experiment, or when no run could be measured and none failed (a plan whose
        failed runs leave nothing to analyse is an :class:`ExperimentRun` without analysis).
    """
    check_lang(lang)  # before the runs: a wrong language is a user's error, not a late one
    out = Path(outdir)
    sim = simulate_experiment(
        path,
        out,
        duration_s=duration_s,
        workers=workers,
        scheduler=scheduler,
        retries=retries,
        force=force,
        progress=progress,
    )
    plan = sim.plan
    res = _with_simulation_failures(responses_from_recordings(plan, sim.recordings), sim.failed)
    with publish_together(out, "responses"):  # the plan and its responses: all or none
        write_plan(plan, out)
        write_experiment_meta(path, plan, out, kind="simulation", recordings=res.recordings())
        write_tables(res.tables(), out)
    linear = {
        run: [n.removeprefix("linear route: ") for n in notes]
        for run, notes in res.notes.items()
        if any(n.startswith("linear route: ") for n in notes)
    }
    try:
        analyses, report_path = _analyse_simulated(plan, res, sim, out, lang)
    except ShearerDoeError as exc:
        if res.bad_runs.empty or isinstance(exc, FileSystemError):
            raise
        # the runs left cannot be analysed: the command still finished (exit 1, not 2)
        log.info("no analysis: %s", exc)
        return ExperimentRun(sim, res, None, None, linear, str(exc))
    experiment_report = None
    if report_lang is not None:
        from shearer_doe.report.inputs import build_report  # draws with matplotlib

        built = build_report(out, lang=report_lang, fig_formats=("png",))
        experiment_report = built["report.html"]
    return ExperimentRun(sim, res, analyses, report_path, linear, None, experiment_report)


def _with_simulation_failures(res: IngestResult, failed: dict[int, str]) -> IngestResult:
    """``res`` with the simulation's reason for each run that has no recording."""
    bad = res.bad_runs.copy()
    sim = bad["run"].isin(list(failed))
    bad.loc[sim, "reason"] = [f"simulation failed: {failed[r]}" for r in bad.loc[sim, "run"]]
    return dataclasses.replace(res, bad_runs=bad)


def _analyse_simulated(
    plan: Plan, res: IngestResult, sim: SimulationBatch, out: Path, lang: str = "en"
) -> tuple[AnalysisSet, Path]:
    """The analysis part of :func:`run_experiment`: the analyses and the report's index."""
    from shearer_doe.report.analysis_pages import write_analysis_report  # matplotlib

    if res.wide.empty:
        raise ConfigError(f"no run could be measured; see {out / 'bad_runs.csv'}.")
    # every run of the plan: a run that could not be measured is a run without a result
    rows = plan.table.reset_index(drop=True)
    wide = rows[["run"]].merge(res.wide, on="run", how="left")
    design = design_from_plan(rows)
    settings = AnalysisSettings(pool="ms-below-error")
    analyses = AnalysisSet(
        tuple(
            analyze_response(
                design,
                wide[n].to_numpy(dtype=float),
                response=n,
                settings=settings,
                standard_errors=(
                    wide[f"{n}{SE_SUFFIX}"].to_numpy(dtype=float)
                    if f"{n}{SE_SUFFIX}" in wide
                    else None
                ),
            )
            for n in _run_responses(res)
        ),
        str(sim.recordings),
        settings,
    )
    title = tr("title_simulated", lang, name=plan.spec.name)
    files = write_analysis_report(analyses, out / "analysis", title=title, lang=lang)
    return analyses, files["index.html"]
