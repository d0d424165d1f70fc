"""Design layer: strength-2 checking and array selection, against naive references."""

from __future__ import annotations

import itertools
from collections import Counter

from benchmarks._timing import best_time_s, report
from shearer_doe.design import ExperimentSpec, Factor, get_array, list_arrays, select_array
from shearer_doe.design.arrays import check_strength2


def _naive_strength2(array) -> bool:
    rows = [tuple(r) for r in array.tolist()]
    for i, j in itertools.combinations(range(array.shape[1]), 2):
        counts = Counter((r[i], r[j]) for r in rows)
        if len(set(counts.values())) != 1:
            return False
    return True


def run() -> list[str]:
    """Return the printed lines of this benchmark."""
    arrays = [get_array(n) for n in list_arrays()]
    ours = best_time_s(lambda: [check_strength2(a) for a in arrays], repeat=3)
    naive = best_time_s(lambda: [_naive_strength2(a) for a in arrays], repeat=3)
    lines = [report("strength-2 check, whole catalogue", ours, "Counter-based check", naive)]
    spec = ExperimentSpec(
        "b", tuple(Factor(f"f{k}", (1, 2, 3, 4)) for k in range(4)), min_error_df=3
    )
    sel = best_time_s(lambda: select_array(spec), repeat=5)
    lines.append(report("select_array, 4 x 4-level factors", sel, "strength-2 check", ours))
    return lines
