"""Range analysis (极差分析 / 直观分析): K sums, k means, range R, rank and the best level.

``K_ij`` is the sum of the observations at level i of column j and ``k_ij = K_ij / n_ij`` their
mean; ``R_j = max_i k_ij - min_i k_ij`` (Minitab's Delta). Many Chinese texts print the range of
the sums, ``max K - min K``; it is reported too, as ``R_K``, and ranks the same only when the
columns have equal level counts (``../shared/docs/doe.md`` §3.1). Rank 1 is the largest R among
factor and interaction columns; empty columns are reported with their R but not ranked (a large R
there points at an interaction or error effect).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from shearer_doe._options import GOALS
from shearer_doe.analysis.anova import as_observations
from shearer_doe.analysis.design_table import DesignTable, level_order
from shearer_doe.errors import InvalidParameterError

__all__ = ["GOALS", "RangeResult", "best_index", "range_analysis"]


def best_index(means: np.ndarray, goal: str, target: float | None = None) -> int | None:
    """Index of the best mean for ``goal``; None for ``nominal`` without a target."""
    if goal == "smaller":
        return int(np.argmin(means))
    if goal == "larger":
        return int(np.argmax(means))
    if target is None:
        return None
    return int(np.argmin(np.abs(means - target)))


@dataclass(frozen=True, slots=True)
class RangeResult:
    """Range analysis of one response.

    Attributes
    ----------
    response : str
    goal : {"smaller", "larger", "nominal"}
    table : pandas.DataFrame
        One row per design column: ``column``, ``source``, ``role``, ``levels`` (labels as in
        the table), ``n`` (observations per level), ``K``, ``k`` (lists, in level order), ``R``
        (from k), ``R_K`` (from K), ``rank`` (None for empty columns) and ``best_level``.
    cells : dict
        For each interaction source, ``{"factors", "levels_a", "levels_b", "means"`` (matrix),
        ``"best": (level_a, level_b), "best_mean"}``: the two-way table and its best cell.
    grand_mean : float
    """

    response: str
    goal: str
    table: pd.DataFrame
    cells: dict
    grand_mean: float

    def column(self, name: str) -> dict:
        """The row of design column ``name``, as a dict."""
        rows = self.table[self.table["column"] == name]
        if rows.empty:
            raise InvalidParameterError(
                f"`column` must be one of {self.table['column'].tolist()}; got {name!r}."
            )
        return rows.iloc[0].to_dict()


def _column_row(levels: pd.Series, obs: np.ndarray, goal: str, target: float | None) -> dict:
    order = level_order(levels)
    reps = obs.shape[1]
    K = [float(obs[(levels == lev).to_numpy()].sum()) for lev in order]
    n = [int((levels == lev).sum()) * reps for lev in order]
    k = [Ki / ni for Ki, ni in zip(K, n, strict=True)]
    best = best_index(np.array(k), goal, target)
    return {
        "levels": order,
        "n": n,
        "K": K,
        "k": k,
        "R": float(max(k) - min(k)),
        "R_K": float(max(K) - min(K)),
        "best_level": None if best is None else order[best],
    }


def _cells(design: DesignTable, obs: np.ndarray, goal: str, target: float | None) -> dict:
    out = {}
    means = obs.mean(axis=1)
    for s in design.sources:
        if s.role != "interaction":
            continue
        a, b = s.factors
        if a not in design.levels or b not in design.levels:
            continue
        la, lb = level_order(design.levels[a]), level_order(design.levels[b])
        grid = np.full((len(la), len(lb)), np.nan)
        for i, u in enumerate(la):
            for j, v in enumerate(lb):
                mask = ((design.levels[a] == u) & (design.levels[b] == v)).to_numpy()
                if mask.any():
                    grid[i, j] = means[mask].mean()
        flat = np.where(np.isnan(grid), np.inf if goal == "smaller" else -np.inf, grid).ravel()
        best = best_index(flat, goal, target)
        cell = None if best is None else (la[best // len(lb)], lb[best % len(lb)])
        out[s.name] = {
            "factors": (a, b),
            "levels_a": la,
            "levels_b": lb,
            "means": grid.tolist(),
            "best": cell,
            "best_mean": None if best is None else float(flat[best]),
        }
    return out


def range_analysis(
    design: DesignTable,
    y: np.ndarray | pd.Series | pd.DataFrame,
    *,
    response: str = "y",
    goal: str = "smaller",
    target: float | None = None,
) -> RangeResult:
    """K, k, R, rank and best level of every design column.

    Parameters
    ----------
    design : DesignTable
    y : array-like, shape (runs,) or (runs, replicates)
    response : str
    goal : {"smaller", "larger", "nominal"}
        Which mean is best; ``nominal`` needs ``target`` (else no best level is named).
    target : float, optional

    Returns
    -------
    RangeResult

    Raises
    ------
    InvalidParameterError
        For a bad goal or ``y``, or cell counts that are not proportional (missing runs): K and
        R are not defined then; use the ANOVA, which falls back to OLS.

    Examples
    --------
    >>> from shearer_doe.analysis.design_table import design_from_columns
    >>> t = pd.DataFrame({"A": [1, 1, 2, 2], "B": [1, 2, 1, 2]})
    >>> r = range_analysis(design_from_columns(t, ["A", "B"]), [1.0, 2.0, 5.0, 6.0])
    >>> r.column("A")["K"], r.column("A")["R"], r.column("A")["best_level"]
    ([3.0, 11.0], 4.0, 1)
    """
    if goal not in GOALS:
        raise InvalidParameterError(f"`goal` must be one of {list(GOALS)}; got {goal!r}.")
    obs = as_observations(y, design.n_runs)
    if not design.is_proportional():
        raise InvalidParameterError(
            "range analysis needs a complete orthogonal table; the cell counts are not "
            "proportional (missing runs?), so K and R are not reported."
        )
    rows = []
    for s in design.sources:
        for c in s.columns:
            row = {"column": c, "source": s.name, "role": s.role}
            row.update(_column_row(design.levels[c], obs, goal, target))
            if s.role == "empty":
                row["best_level"] = None
            rows.append(row)
    table = pd.DataFrame(rows, dtype=object)
    ranked = (table["role"] != "empty").to_numpy()
    ranks = pd.Series([r["R"] for r in rows])[ranked].rank(ascending=False, method="min")
    table["rank"] = None
    table.loc[ranked, "rank"] = [int(v) for v in ranks]
    return RangeResult(response, goal, table, _cells(design, obs, goal, target), float(obs.mean()))
