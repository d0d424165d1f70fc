"""One call per response: range analysis, ANOVA (pooled and unpooled), S/N and prediction.

:func:`analyze_response` composes the other analysis modules; :func:`contribution_matrix` puts
many responses side by side (every boot x axis x metric of a vibration test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shearer_doe._options import GOALS
from shearer_doe.analysis.anova import AnovaResult, anova, as_observations
from shearer_doe.analysis.design_table import DesignTable
from shearer_doe.analysis.prediction import Prediction, predict_optimum
from shearer_doe.analysis.range_analysis import RangeResult, range_analysis
from shearer_doe.analysis.sn import sn_ratio
from shearer_doe.errors import InvalidParameterError

__all__ = ["AnalysisSettings", "ResponseAnalysis", "analyze_response", "contribution_matrix"]


@dataclass(frozen=True, slots=True)
class AnalysisSettings:
    """How a response is analysed.

    Attributes
    ----------
    goal : {"smaller", "larger", "nominal"}
    target : float or None
        Target of a nominal goal.
    sn : str or None
        S/N kind (see :mod:`shearer_doe.analysis.sn`), or None for no S/N analysis.
    pool : str
        Pooling rule (see :func:`shearer_doe.analysis.anova.anova`).
    alpha : float
        Significance level that selects the retained effects of the prediction.
    confirmation_runs : int
        Runs of the confirmation experiment whose interval is reported.
    """

    goal: str = "smaller"
    target: float | None = None
    sn: str | None = None
    pool: str = "none"
    alpha: float = 0.05
    confirmation_runs: int = 1

    def __post_init__(self) -> None:
        if self.goal not in GOALS:
            raise InvalidParameterError(f"`goal` must be one of {list(GOALS)}; got {self.goal!r}.")
        if self.target is not None:
            if self.goal != "nominal":
                raise InvalidParameterError(
                    f"`target` applies only to goal 'nominal'; got goal {self.goal!r} with "
                    f"target {self.target!r}."
                )
            if not math.isfinite(self.target):
                raise InvalidParameterError(
                    f"`target` must be a finite number; got {self.target!r}."
                )
        if not 0 < self.alpha < 1:
            raise InvalidParameterError(f"`alpha` must be in (0, 1); got {self.alpha!r}.")
        if not isinstance(self.confirmation_runs, int) or self.confirmation_runs < 1:
            raise InvalidParameterError(
                f"`confirmation_runs` must be an integer >= 1; got {self.confirmation_runs!r}."
            )


@dataclass(frozen=True, slots=True)
class SnAnalysis:
    """S/N of every run and its range analysis, ANOVA and prediction (larger is better)."""

    kind: str
    values: np.ndarray
    range: RangeResult
    anova: AnovaResult
    prediction: Prediction | None


@dataclass(frozen=True, slots=True)
class ResponseAnalysis:
    """Everything known about one response.

    ``range`` and ``prediction`` are None when the data are unbalanced (missing runs).
    ``standard_errors`` holds, when known, each run's standard error of the response value
    (a simulated RMS's batch-means error), in the order of the observations.
    """

    response: str
    settings: AnalysisSettings
    range: RangeResult | None
    anova: AnovaResult
    sn: SnAnalysis | None
    prediction: Prediction | None
    warnings: tuple[str, ...] = field(default=())
    standard_errors: np.ndarray | None = None
    observations: np.ndarray | None = None

    def uncertainty(self) -> dict | None:
        """Summary of the per-run standard errors: ``median``, ``max`` (in the response's
        unit) and ``relative_median`` (SE over the value); with replicates also
        ``replicate_median``, the standard error of a run's mean from the replicates' spread
        (s/√r). None when neither is known."""
        obs = None if self.observations is None else np.asarray(self.observations, float)
        reps = obs is not None and obs.ndim == 2 and obs.shape[1] > 1
        if self.standard_errors is None and not reps:
            return None
        out: dict = {}
        if self.standard_errors is not None:
            se = np.asarray(self.standard_errors, dtype=float).ravel()
            y = obs.ravel() if obs is not None else np.full(se.size, np.nan)
            out.update(
                per_run=[float(v) for v in se],
                median=float(np.nanmedian(se)),
                max=float(np.nanmax(se)),
                relative_median=float(np.nanmedian(se / np.abs(y))),
            )
        if reps:
            spread = obs.std(axis=1, ddof=1) / np.sqrt(obs.shape[1])
            out["replicate_median"] = float(np.median(spread))
        return out

    def to_dict(self) -> dict:
        """The JSON shape of ``shearer-doe analyze --json`` for this response."""
        sn = None
        if self.sn is not None:
            sn = {
                "kind": self.sn.kind,
                "values": [float(v) for v in self.sn.values],
                "range": _range_dict(self.sn.range),
                "anova": self.sn.anova.unpooled.to_dict(),
                "anova_pooled": None
                if self.sn.anova.pooled is None
                else self.sn.anova.pooled.to_dict(),
                "prediction": None if self.sn.prediction is None else self.sn.prediction.to_dict(),
            }
        return {
            "goal": self.settings.goal,
            "range": None if self.range is None else _range_dict(self.range),
            "best_cells": None if self.range is None else _cells_dict(self.range),
            "anova": self.anova.unpooled.to_dict(),
            "anova_pooled": None if self.anova.pooled is None else self.anova.pooled.to_dict(),
            "method": self.anova.method,
            "ols_max_abs_diff": self.anova.ols_max_abs_diff,
            "sn": sn,
            "prediction": None if self.prediction is None else self.prediction.to_dict(),
            "warnings": list(self.warnings),
            "standard_errors": self.uncertainty(),
        }


def _range_dict(r: RangeResult) -> dict:
    out = {}
    for row in r.table.to_dict(orient="records"):
        out[row["column"]] = {
            "K": row["K"],
            "k": row["k"],
            "R": row["R"],
            "R_K": row["R_K"],
            "rank": row["rank"],
            "best_level": row["best_level"],
            "levels": row["levels"],
            "n": row["n"],
            "source": row["source"],
            "role": row["role"],
        }
    return out


def _cells_dict(r: RangeResult) -> dict:
    return {
        name: {
            "factors": list(c["factors"]),
            "best": None if c["best"] is None else list(c["best"]),
            "best_mean": c["best_mean"],
        }
        for name, c in r.cells.items()
    }


def _sn_analysis(design: DesignTable, obs: np.ndarray, s: AnalysisSettings) -> SnAnalysis:
    values = sn_ratio(obs, s.sn)
    rng = range_analysis(design, values, response=f"sn_{s.sn}", goal="larger")
    res = anova(design, values, response=f"sn_{s.sn}", pool=s.pool)
    pred = predict_optimum(
        rng, res.final, alpha=s.alpha, n_obs=design.n_runs, confirmation_runs=s.confirmation_runs
    )
    return SnAnalysis(s.sn, values, rng, res, pred)


def analyze_response(
    design: DesignTable,
    y: np.ndarray | pd.Series | pd.DataFrame,
    *,
    response: str = "y",
    settings: AnalysisSettings | None = None,
    standard_errors: np.ndarray | None = None,
) -> ResponseAnalysis:
    """Range analysis, ANOVA, optional S/N and the prediction at the optimum of one response.

    Parameters
    ----------
    design : DesignTable
    y : array-like, shape (runs,) or (runs, replicates)
    response : str
    settings : AnalysisSettings, optional
    standard_errors : array-like, optional
        Standard error of each observation (same shape as ``y``), reported beside it.

    Returns
    -------
    ResponseAnalysis
    """
    s = settings or AnalysisSettings()
    obs = as_observations(y, design.n_runs)
    res = anova(design, obs, response=response, pool=s.pool)
    notes = list(res.warnings)
    rng = pred = None
    if res.method == "k-sums":
        rng = range_analysis(design, obs, response=response, goal=s.goal, target=s.target)
        if s.goal != "nominal" or s.target is not None:
            pred = predict_optimum(
                rng,
                res.final,
                alpha=s.alpha,
                n_obs=obs.size,
                confirmation_runs=s.confirmation_runs,
                observed=obs,
            )
    else:
        notes.append("K, k, R and the prediction are not reported from unbalanced data")
    sn = _sn_analysis(design, obs, s) if s.sn and res.method == "k-sums" else None
    se = None
    if standard_errors is not None:
        se = np.asarray(standard_errors, dtype=float).reshape(obs.shape)
    return ResponseAnalysis(response, s, rng, res, sn, pred, tuple(notes), se, obs)


def contribution_matrix(analyses: list[ResponseAnalysis]) -> pd.DataFrame:
    """Factor x response table of percent contribution and rank.

    Returns
    -------
    pandas.DataFrame
        Tidy: ``response``, ``source``, ``contribution_pct`` (SS/SS_T x 100 in the final
        table), ``rank`` (1 = largest contribution within the response), ``mark``.
    """
    rows = []
    for a in analyses:
        table = a.anova.final.rows
        order = table["ss"].astype(float).rank(ascending=False, method="min").astype(int)
        for (_, r), rank in zip(table.iterrows(), order, strict=True):
            rows.append(
                {
                    "response": a.response,
                    "source": r["source"],
                    "contribution_pct": r["contribution_pct"],
                    "rank": int(rank),
                    "mark": r["mark"],
                }
            )
    return pd.DataFrame(rows, columns=["response", "source", "contribution_pct", "rank", "mark"])
