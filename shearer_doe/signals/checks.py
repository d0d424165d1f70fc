"""Checks and preprocessing of one run's channels: findings, filters, resampling, and the
steady-state window. Pure functions on arrays; every setting is recorded in the result."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from shearer_doe.errors import InvalidParameterError

__all__ = [
    "Finding",
    "ProcessingSpec",
    "check_channel",
    "preprocess",
    "steady_window",
]


@dataclass(frozen=True, slots=True)
class Finding:
    """One result of a check: ``fatal`` findings leave the run out, with the message as reason."""

    code: str
    message: str
    fatal: bool


@dataclass(frozen=True, slots=True)
class ProcessingSpec:
    """How a run is prepared before its metrics; serialised next to every response.

    Attributes
    ----------
    discard_s : float
        Seconds cut at the start (start-up transient).
    window : {"running-rms", "fixed", "all"}
        Steady-state rule: the longest stretch whose running RMS (windows of ``window_s``) stays
        within ``tolerance`` of its median; a fixed ``[t0_s, t1_s]``; or everything.
    window_s, tolerance, t0_s, t1_s : float
    min_duration_s : float
        A run whose steady window is shorter is left out.
    highpass_hz, lowpass_hz : float or None
        Butterworth filters of ``filter_order``, run forward and backward (zero phase, so the
        effective order doubles and the gain at the cutoff is -6 dB).
    filter_order : int
    resample_hz : float or None
        Polyphase resampling (anti-aliased) to this rate.
    detrend : {"none", "linear"}
        ``"linear"`` removes a least-squares line (slow thermal drift of DC/MEMS channels)
        before filtering; the mean is always removed by the metrics themselves.
    """

    discard_s: float = 0.0
    window: str = "all"
    window_s: float = 1.0
    tolerance: float = 0.10
    t0_s: float = 0.0
    t1_s: float = 0.0
    min_duration_s: float = 1.0
    highpass_hz: float | None = None
    lowpass_hz: float | None = None
    filter_order: int = 4
    resample_hz: float | None = None
    detrend: str = "none"

    def __post_init__(self) -> None:
        if self.detrend not in ("none", "linear"):
            raise InvalidParameterError(
                f"`detrend` must be 'none' or 'linear'; got {self.detrend!r}."
            )
        if self.window not in ("running-rms", "fixed", "all"):
            raise InvalidParameterError(
                f"`window` must be 'running-rms', 'fixed' or 'all'; got {self.window!r}."
            )
        if self.window == "fixed" and not self.t1_s > self.t0_s >= 0:
            raise InvalidParameterError(
                f"a fixed window needs 0 <= t0_s < t1_s; got {self.t0_s}, {self.t1_s}."
            )
        for key in ("discard_s", "window_s", "tolerance", "min_duration_s"):
            if getattr(self, key) < 0:
                raise InvalidParameterError(f"`{key}` must be >= 0; got {getattr(self, key)}.")

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return asdict(self)


def _longest_run(mask: NDArray[np.bool_]) -> tuple[int, int]:
    """Start and end (exclusive) of the longest run of True."""
    best, start = (0, 0), None
    for k, ok in enumerate(np.append(mask, False)):
        if ok and start is None:
            start = k
        elif not ok and start is not None:
            if k - start > best[1] - best[0]:
                best = (start, k)
            start = None
    return best


def check_channel(
    name: str,
    x: NDArray,
    fs_hz: float,
    *,
    band_hz: float | None = None,
    clip_fraction: float = 1e-3,
) -> list[Finding]:
    """Dropouts (NaN, stuck samples), clipping, DC offset and the fs / band plausibility."""
    out = []
    bad = ~np.isfinite(x)
    if bad.any():
        out.append(Finding("nan", f"{name}: {int(bad.sum())} NaN/inf samples (dropouts)", True))
        return out
    if x.size > 2:
        same = np.r_[False, np.diff(x) == 0]
        stuck = int(np.sum(same))
        if stuck > max(10, 0.01 * x.size):
            out.append(
                Finding(
                    "stuck",
                    f"{name}: {stuck} repeated samples "
                    f"({stuck / x.size:.1%}; dropout or a dead sensor)",
                    True,
                )
            )
    top, bottom = x.max(), x.min()
    span = top - bottom
    if span > 0:
        at_edge = np.sum(x >= top - 1e-9 * span) + np.sum(x <= bottom + 1e-9 * span)
        if at_edge > max(4, clip_fraction * x.size):
            out.append(
                Finding(
                    "clipped",
                    f"{name}: {int(at_edge)} samples at the range limits (clipping / overload)",
                    True,
                )
            )
    rms_ac = float(np.std(x))
    if rms_ac > 0 and abs(float(np.mean(x))) > 5 * rms_ac:
        out.append(
            Finding(
                "dc",
                f"{name}: DC offset {np.mean(x):.3g} is over 5 x the ac RMS "
                "(bias or overload?); removed before the metrics",
                False,
            )
        )
    if band_hz is not None and band_hz > fs_hz / 2.56:
        out.append(
            Finding(
                "band",
                f"{name}: analysis band {band_hz:g} Hz exceeds fs/2.56 = "
                f"{fs_hz / 2.56:.4g} Hz; band-limited metrics stop there",
                False,
            )
        )
    return out


def preprocess(x: NDArray, fs_hz: float, spec: ProcessingSpec) -> tuple[NDArray, float]:
    """Discard the start, filter (zero phase) and resample; return the signal and its rate."""
    x = np.asarray(x, dtype=np.float64)[round(spec.discard_s * fs_hz) :]
    if spec.detrend == "linear":
        x = signal.detrend(x, type="linear")
    nyq = fs_hz / 2
    if spec.highpass_hz or spec.lowpass_hz:
        lo, hi = spec.highpass_hz, spec.lowpass_hz
        if (lo and lo >= nyq) or (hi and hi >= nyq):
            raise InvalidParameterError(f"filter cutoffs must be below {nyq:g} Hz; got {lo}, {hi}.")
        if lo and hi:
            sos = signal.butter(spec.filter_order, [lo, hi], "bandpass", fs=fs_hz, output="sos")
        elif lo:
            sos = signal.butter(spec.filter_order, lo, "highpass", fs=fs_hz, output="sos")
        else:
            sos = signal.butter(spec.filter_order, hi, "lowpass", fs=fs_hz, output="sos")
        x = signal.sosfiltfilt(sos, x)
    if spec.resample_hz and spec.resample_hz != fs_hz:
        from fractions import Fraction

        ratio = Fraction(spec.resample_hz / fs_hz).limit_denominator(1000)
        x = signal.resample_poly(x, ratio.numerator, ratio.denominator)
        fs_hz = fs_hz * ratio.numerator / ratio.denominator
    return x, fs_hz


def steady_window(power: NDArray, fs_hz: float, spec: ProcessingSpec) -> tuple[float, float]:
    """``[t0, t1]`` (s, from the start of the processed signal) by the rule of ``spec``.

    ``power`` is the sum of the squared, mean-removed channels of the run, so one window holds
    for all of them.

    Raises
    ------
    InvalidParameterError
        When the rule finds no window of ``min_duration_s``.
    """
    n = power.size
    duration = n / fs_hz
    if spec.window == "all":
        t0, t1 = 0.0, duration
    elif spec.window == "fixed":
        t0, t1 = spec.t0_s, min(spec.t1_s, duration)
    else:
        w = max(int(spec.window_s * fs_hz), 1)
        k = n // w
        if k < 1:
            raise InvalidParameterError(
                f"the run ({duration:.3g} s) is shorter than one "
                f"running-RMS window ({spec.window_s} s)."
            )
        rms = np.sqrt(power[: k * w].reshape(k, w).mean(axis=1))
        med = np.median(rms)
        ok = np.abs(rms - med) <= spec.tolerance * med
        a, b = _longest_run(ok)
        t0, t1 = a * w / fs_hz, b * w / fs_hz
    if t1 - t0 < spec.min_duration_s:
        raise InvalidParameterError(
            f"steady window [{t0:.3g}, {t1:.3g}] s by rule {spec.window!r} is shorter than "
            f"min_duration_s = {spec.min_duration_s} s"
        )
    return t0, t1
