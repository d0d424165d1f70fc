"""S/N ratios against pyDOE3's compute_snr (a second library) and doe.md §3.5's closed forms."""

import numpy as np
import pytest
from pyDOE3 import compute_snr
from pyDOE3.doe_taguchi import TaguchiObjective

from shearer_doe.analysis import sn_ratio
from shearer_doe.errors import InvalidParameterError

Y = np.array([[9.5, 20.0, 14.1], [16.2, 24.2, 19.0], [3.0, 3.3, 2.9]])


@pytest.mark.parametrize(
    ("kind", "objective"),
    [
        ("larger", TaguchiObjective.LARGER_IS_BETTER),
        ("smaller", TaguchiObjective.SMALLER_IS_BETTER),
        ("nominal", TaguchiObjective.NOMINAL_IS_BEST),
    ],
)
def test_sn_equals_pydoe3(kind, objective):
    expected = [compute_snr(row, objective) for row in Y]
    np.testing.assert_allclose(sn_ratio(Y, kind), expected, rtol=1e-12)


def test_adjusted_and_variance_forms():
    n = Y.shape[1]
    s2 = Y.var(axis=1, ddof=1)
    sm = Y.sum(axis=1) ** 2 / n  # Taguchi's S_m
    np.testing.assert_allclose(sn_ratio(Y, "nominal-adjusted"), 10 * np.log10((sm - s2) / (n * s2)))
    np.testing.assert_allclose(sn_ratio(Y, "variance"), -10 * np.log10(s2))


def test_nominal_needs_replicates_and_larger_needs_nonzero():
    with pytest.raises(InvalidParameterError, match="at least 2 observations"):
        sn_ratio([1.0, 2.0], "nominal")
    with pytest.raises(InvalidParameterError, match="0"):
        sn_ratio([[1.0, 0.0]], "larger")
    with pytest.raises(InvalidParameterError, match="must be one of"):
        sn_ratio([[1.0, 2.0]], "best")
