"""Taguchi signal-to-noise ratios (static), in dB, per run (``../shared/docs/doe.md`` §3.5).

* ``smaller``: η = -10 log10(mean(y²))
* ``larger``: η = -10 log10(mean(1/y²))
* ``nominal``: η = 10 log10(ȳ²/s²) (Minitab's default, "NTB II"; s with ddof = 1)
* ``nominal-adjusted``: η = 10 log10((ȳ² - s²/n)/s²) (Taguchi's original form)
* ``variance``: η = -10 log10(s²) ("NTB I")

A larger η is always better.
"""

from __future__ import annotations

import numpy as np

from shearer_doe._options import SN_KINDS
from shearer_doe.errors import InvalidParameterError

__all__ = ["SN_KINDS", "sn_ratio"]


def _check(y: np.ndarray, kind: str) -> np.ndarray:
    if kind not in SN_KINDS:
        raise InvalidParameterError(f"`sn` must be one of {list(SN_KINDS)}; got {kind!r}.")
    arr = np.asarray(y, dtype=float)
    arr = arr[:, None] if arr.ndim == 1 else arr
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError("S/N needs finite observations; got NaN or inf.")
    if kind in ("nominal", "nominal-adjusted", "variance") and arr.shape[1] < 2:
        raise InvalidParameterError(
            f"S/N {kind!r} needs at least 2 observations per run (replicates); got 1."
        )
    if kind == "larger" and np.any(arr == 0):
        raise InvalidParameterError("larger-the-better S/N is undefined for an observation of 0.")
    return arr


def sn_ratio(y: np.ndarray, kind: str) -> np.ndarray:
    """S/N ratio of every run.

    Parameters
    ----------
    y : array-like, shape (runs,) or (runs, observations)
    kind : {"smaller", "larger", "nominal", "nominal-adjusted", "variance"}

    Returns
    -------
    ndarray, shape (runs,), dB

    Raises
    ------
    InvalidParameterError
        Unknown kind; a nominal or variance S/N with one observation per run; a zero
        observation for ``larger``; zero scatter where s² divides.

    Examples
    --------
    >>> sn_ratio([[9.5, 20.0]], "larger").round(2)
    array([21.68])
    """
    arr = _check(y, kind)
    n = arr.shape[1]
    if kind == "smaller":
        return -10 * np.log10(np.mean(arr**2, axis=1))
    if kind == "larger":
        return -10 * np.log10(np.mean(1 / arr**2, axis=1))
    mean = arr.mean(axis=1)
    var = arr.var(axis=1, ddof=1)
    if np.any(var == 0):
        raise InvalidParameterError(f"S/N {kind!r} is undefined for a run with zero scatter.")
    if kind == "variance":
        return -10 * np.log10(var)
    if kind == "nominal":
        return 10 * np.log10(mean**2 / var)
    num = mean**2 - var / n
    if np.any(num <= 0):
        raise InvalidParameterError("nominal-adjusted S/N is undefined where ȳ² <= s²/n.")
    return 10 * np.log10(num / var)
