"""Batch-means standard errors against the closed form for a Gaussian AR(1) process and
against the scatter of independent records."""

import math

import numpy as np
import pytest
from scipy.signal import lfilter

from shearer_doe._stats import batch_means


def _ar1(n, phi, rng):
    """Stationary Gaussian AR(1) of unit variance."""
    e = rng.standard_normal(n) * math.sqrt(1 - phi**2)
    e[0] = rng.standard_normal()
    return lfilter([1.0], [1.0, -phi], e)


def test_standard_error_of_a_correlated_record_matches_the_closed_form():
    """x Gaussian AR(1), unit variance, lag-1 φ: Cov(x_t², x_{t+k}²) = 2 φ^{2k}, so
    Var(mean x²) = (2/N)(1 + φ²)/(1 − φ²) and SE(rms) = SE(ms)/2 (delta method)."""
    phi, n, fs = 0.95, 400_000, 1000.0
    x = _ar1(n, phi, np.random.default_rng(1))
    r = batch_means(x, fs, batch_s=1.0)
    exact = math.sqrt(2 / n * (1 + phi**2) / (1 - phi**2)) / 2
    assert r.se == pytest.approx(exact, rel=0.2)  # ±20 %: the estimate's own scatter
    assert r.rms == pytest.approx(1.0, abs=5 * exact)
    assert r.n_batches >= 100 and abs(r.lag1) < 2 / math.sqrt(r.n_batches) + 0.1


def test_standard_error_predicts_the_scatter_of_independent_records():
    """Over 300 independent records the reported SE is the observed spread of the RMS."""
    rng = np.random.default_rng(2)
    rms, se = [], []
    for _ in range(300):
        r = batch_means(_ar1(20_000, 0.8, rng), 1000.0, batch_s=0.5)
        rms.append(r.rms)
        se.append(r.se)
    assert np.std(rms, ddof=1) == pytest.approx(np.mean(se), rel=0.15)


def test_batches_grow_until_they_are_uncorrelated():
    """A record correlated over 2 s: 1-s batches are correlated, so the batch doubles."""
    fs = 100.0
    x = _ar1(100_000, math.exp(-1 / (2.0 * fs)), np.random.default_rng(3))
    r = batch_means(x, fs, batch_s=0.25)
    assert r.batch_s > 0.25


def test_too_short_a_record_has_no_standard_error():
    r = batch_means(np.ones(50) + np.arange(50), 10.0)  # 5 s: fewer than 10 one-second batches
    assert math.isnan(r.se) and r.rms > 0
