"""Analysis layer: K-sum ANOVA against statsmodels OLS anova_lm on the same L16 data."""

from __future__ import annotations

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf
from statsmodels.stats.anova import anova_lm

from benchmarks._timing import best_time_s, report
from shearer_doe.analysis import anova, design_from_columns
from shearer_doe.analysis.anova import raw_sums_of_squares
from shearer_doe.design import get_array


def run() -> list[str]:
    """Return the printed lines of this benchmark."""
    levels = pd.DataFrame(get_array("L16(4^5)") + 1, columns=["A", "B", "C", "D", "e1"])
    y = np.random.default_rng(0).normal(size=(16, 3))
    design = design_from_columns(levels, list("ABCD"), empty=["e1"])
    frame = pd.DataFrame({f"t{c}": np.repeat(levels[c].to_numpy(), 3) for c in "ABCD"})
    frame["y"] = y.reshape(-1)

    def sm():
        anova_lm(smf.ols("y ~ C(tA) + C(tB) + C(tC) + C(tD)", data=frame).fit(), typ=2)

    ours = best_time_s(lambda: raw_sums_of_squares(design, y, check_ols=False), repeat=20)
    base = best_time_s(sm, repeat=20)
    full = best_time_s(lambda: anova(design, y), repeat=10)
    return [
        report("K-sum SS, L16 x 3 replicates", ours, "statsmodels ols + anova_lm typ 2", base),
        report("anova() incl. its OLS cross-check", full, "statsmodels ols + anova_lm typ 2", base),
    ]
