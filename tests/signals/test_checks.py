"""Checks, preprocessing and the steady window on signals with known answers."""

import math

import numpy as np
import pytest
from scipy import signal

from shearer_doe.signals import coherence_transmissibility, spectrogram
from shearer_doe.signals.checks import ProcessingSpec, check_channel, preprocess, steady_window

FS = 2000.0
T = np.arange(int(FS * 10)) / FS


def _codes(findings):
    return {f.code for f in findings}


def test_clean_sine_passes_and_clipped_sine_is_fatal():
    x = np.sin(2 * np.pi * 50 * T) + 0.01 * np.random.default_rng(0).normal(size=T.size)
    assert not [f for f in check_channel("a", x, FS) if f.fatal]
    clipped = np.clip(x, -0.8, 0.8)
    found = check_channel("a", clipped, FS)
    assert "clipped" in _codes(found) and any(f.fatal for f in found)


def test_nan_and_stuck_samples_are_dropouts():
    x = np.random.default_rng(1).normal(size=T.size)
    x[100] = np.nan
    assert "nan" in _codes(check_channel("a", x, FS))
    y = np.random.default_rng(1).normal(size=T.size)
    y[5000:6000] = y[5000]
    assert "stuck" in _codes(check_channel("a", y, FS))


def test_dc_offset_and_band_above_fs_over_2_56_are_warnings():
    x = 10 + 0.1 * np.random.default_rng(2).normal(size=T.size)
    found = check_channel("a", x, FS, band_hz=1000.0)
    assert {"dc", "band"} <= _codes(found) and not any(f.fatal for f in found)


def test_zero_phase_butterworth_is_minus_6_db_at_cutoff():
    fc = 100.0
    x = np.sin(2 * np.pi * fc * T)
    y, _ = preprocess(x, FS, ProcessingSpec(lowpass_hz=fc, filter_order=4))
    mid = slice(2000, -2000)
    gain = np.std(y[mid]) / np.std(x[mid])
    assert 20 * math.log10(gain) == pytest.approx(-6.02, abs=0.05)  # |H|² of a -3 dB design
    # zero phase: the filtered tone is in phase with the input
    assert np.corrcoef(x[mid], y[mid])[0, 1] > 0.9999


def test_polyphase_resampling_keeps_a_tone_and_records_the_rate():
    x = 2 * np.sin(2 * np.pi * 30 * T)
    y, fs = preprocess(x, FS, ProcessingSpec(resample_hz=500.0))
    assert fs == 500.0 and y.size == x.size // 4
    # within the pass-band ripple of resample_poly's default Kaiser (beta 5) filter
    assert np.std(y[200:-200]) == pytest.approx(2 / math.sqrt(2), rel=3e-3)


def test_linear_detrend_and_discard():
    x = 0.5 * T + np.sin(2 * np.pi * 20 * T)
    y, _ = preprocess(x, FS, ProcessingSpec(detrend="linear", discard_s=1.0))
    assert y.size == x.size - 2000
    # a least-squares line is removed: nothing of the 2.5e-4-per-sample trend is left
    assert abs(np.polyfit(np.arange(y.size), y, 1)[0]) < 1e-12


def test_running_rms_window_finds_the_steady_part():
    env = np.where(T < 3, T / 3, 1.0) * np.where(T > 8, 0.3, 1.0)  # ramp-up, steady, drop
    x = env * np.sin(2 * np.pi * 40 * T)
    spec = ProcessingSpec(window="running-rms", window_s=0.5, tolerance=0.1, min_duration_s=2)
    t0, t1 = steady_window(x**2, FS, spec)
    assert 2.5 <= t0 <= 3.0 and t1 == pytest.approx(8.0)
    with pytest.raises(ValueError, match="shorter than"):
        steady_window(x**2, FS, ProcessingSpec(window="running-rms", min_duration_s=7))


def test_fixed_window_and_bad_settings():
    assert steady_window(np.ones(T.size), FS, ProcessingSpec(window="fixed", t0_s=2, t1_s=5)) == (
        2,
        5,
    )
    with pytest.raises(ValueError, match="window"):
        ProcessingSpec(window="often")


def test_transmissibility_and_coherence_of_a_scaled_copy():
    rng = np.random.default_rng(3)
    x = rng.normal(size=T.size)
    y = 2.0 * x + 0.01 * rng.normal(size=T.size)
    r = coherence_transmissibility(x, y, FS, nperseg=512)
    band = (r["frequency_hz"] > 5) & (r["frequency_hz"] < 900)
    np.testing.assert_allclose(r["transmissibility"][band], 2.0, rtol=0.01)
    assert np.all(r["coherence"][band] > 0.99)


def test_spectrogram_tracks_a_chirp():
    x = signal.chirp(T, f0=50, t1=10, f1=450)
    f, t, sxx = spectrogram(x, FS, nperseg=256)
    peak = f[np.argmax(sxx, axis=0)]
    expected = 50 + 40 * t
    assert np.max(np.abs(peak - expected)) < 2 * (FS / 256)
