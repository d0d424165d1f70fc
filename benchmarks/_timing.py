"""Timing helpers: best-of-n wall time, and ratio rows against a baseline timed in the same run."""

from __future__ import annotations

import time
from collections.abc import Callable


def best_time_s(func: Callable[[], object], *, repeat: int = 5) -> float:
    """Best wall time of ``repeat`` calls, in seconds (the least noisy estimate on shared hosts)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - t0)
    return best


def report(name: str, ours_s: float, baseline_name: str, baseline_s: float) -> str:
    """One printed line: our time, the baseline's, and their ratio."""
    return (
        f"{name:<44} {ours_s * 1e3:10.2f} ms   {baseline_name:<34} {baseline_s * 1e3:10.2f} ms"
        f"   ratio {ours_s / baseline_s:7.2f}"
    )
