"""Lab ingest: every run's recording through the dataset's channel map into response tables.

``ingest_experiment`` reads, maps and scales each run's channels, checks them, preprocesses
them, picks the steady window, computes the metrics per boot and axis (and the triaxial
resultant per boot), and returns the tidy table, the wide table for ``analyze`` and the bad
runs with their reasons. A bad run never stops the others, and nothing is dropped silently.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from shearer_doe.design.plan import Plan, make_plan
from shearer_doe.errors import InvalidParameterError, RecordingFormatError
from shearer_doe.io.config import load_experiment
from shearer_doe.io.dataset import BOOTS, DatasetSpec, load_dataset, map_channels
from shearer_doe.io.readers import read_recording
from shearer_doe.io.streams import STREAMABLE, stream_recording
from shearer_doe.signals.checks import check_channel, preprocess, steady_window
from shearer_doe.signals.metrics import (
    CHUNK_SAMPLES,
    MetricSettings,
    channel_metrics,
    metrics_from_chunks,
    resultant_metrics,
)
from shearer_doe.signals.recording import Channel

__all__ = [
    "METRICS",
    "IngestResult",
    "file_metrics",
    "ingest_experiment",
    "ingest_run",
    "responses_from_recordings",
    "wide_name",
]

METRICS = (
    "mean",
    "rms_ac",
    "rms_raw",
    "peak_ac",
    "peak_to_peak",
    "crest_factor",
    "kurtosis",
    "skewness",
    "impulse_factor",
    "shape_factor",
    "clearance_factor",
    "dominant_hz",
    "velocity_rms_m_s",
    "level_db",
)
_WIDE = {"rms_ac": "rms", "peak_ac": "peak"}
_UNITS = {
    "mean": "m/s^2",
    "rms_ac": "m/s^2",
    "rms_raw": "m/s^2",
    "peak_ac": "m/s^2",
    "peak_to_peak": "m/s^2",
    "dominant_hz": "Hz",
    "velocity_rms_m_s": "m/s",
    "level_db": "dB re 1 um/s^2",
}


def wide_name(metric: str, boot: str, axis: str) -> str:
    """Column of the wide table: ``rms_front_guide_y``, ``peak_rear_flat_x``, ..."""
    return f"{_WIDE.get(metric, metric)}_{boot}_{axis}"


@dataclass(frozen=True, slots=True)
class IngestResult:
    """Tables of one ingest: ``long`` (tidy), ``wide`` (for analyze), ``bad_runs``, ``notes``."""

    plan: Plan
    long: pd.DataFrame
    wide: pd.DataFrame
    bad_runs: pd.DataFrame
    notes: dict[int, list[str]]


def _prepare(chans: list[Channel], ds: DatasetSpec) -> tuple[list[Channel], list[str], tuple]:
    findings, notes = [], []
    band = ds.metrics.velocity_band_hz[1]
    for ch in chans:
        findings += check_channel(ch.name, ch.data, ch.fs_hz, band_hz=band)
    fatal = [f.message for f in findings if f.fatal]
    if fatal:
        raise RecordingFormatError("; ".join(fatal))
    notes += [f.message for f in findings]
    done = []
    for ch in chans:
        x, fs = preprocess(ch.data, ch.fs_hz, ds.processing)
        done.append(ch.replace(data=x, fs_hz=fs))
    if len({(c.fs_hz, c.n_samples) for c in done}) != 1:
        raise RecordingFormatError(
            "channels differ in rate or length; set "
            "lab.processing.resample_hz to bring them to one rate"
        )
    power = sum((c.data - c.data.mean()) ** 2 for c in done)
    t0, t1 = steady_window(power, done[0].fs_hz, ds.processing)
    fs = done[0].fs_hz
    cut = [c.replace(data=c.data[round(t0 * fs) : round(t1 * fs)]) for c in done]
    return cut, notes, (t0 + ds.processing.discard_s, t1 + ds.processing.discard_s)


def ingest_run(run: int, ds: DatasetSpec) -> tuple[list[dict], list[str]]:
    """Tidy metric rows of one run and its notes.

    Raises
    ------
    RecordingFormatError
        For anything that makes the run unusable (the message becomes its reason).
    """
    path = ds.path_of(run)
    fs_default = ds.fs_hz or next((m.fs_hz for m in ds.channels if m.fs_hz), None)
    rec = read_recording(path, fs_hz=fs_default)
    chans, notes = map_channels(rec, ds.channels)
    try:
        cut, more, (t0, t1) = _prepare(chans, ds)
    except InvalidParameterError as exc:
        raise RecordingFormatError(str(exc)) from None
    notes = list(rec.quirks) + notes + more
    settings = json.dumps(
        {"processing": ds.processing.to_dict(), "metrics": ds.metrics.to_dict()}, sort_keys=True
    )
    base = {"run": run, "t0_s": t0, "t1_s": t1, "source": str(path), "sha256": rec.sha256}
    rows = []
    for ch in cut:
        m = channel_metrics(ch, ds.metrics)
        boot, axis = ch.name.rsplit("_", 1)
        for key in METRICS:
            rows.append(
                {
                    **base,
                    "boot": boot,
                    "axis": axis,
                    "metric": key,
                    "value": m[key],
                    "unit": _UNITS.get(key, ""),
                    "settings": settings,
                }
            )
        for key, value in _band_metrics(m).items():
            rows.append(
                {
                    **base,
                    "boot": boot,
                    "axis": axis,
                    "metric": key,
                    "value": value,
                    "unit": "m/s^2",
                    "settings": settings,
                }
            )
    by_name = {c.name: c for c in cut}
    for boot in BOOTS:
        axes = [by_name.get(f"{boot}_{a}") for a in "xyz"]
        if all(a is not None for a in axes):
            r = resultant_metrics(*(a.data for a in axes))
            for key, value in r.items():
                rows.append(
                    {
                        **base,
                        "boot": boot,
                        "axis": "resultant",
                        "metric": key,
                        "value": value,
                        "unit": "m/s^2",
                        "settings": settings,
                    }
                )
    return rows, notes


def _band_metrics(m: dict) -> dict[str, float]:
    """Band RMS values as metrics: ``band_10-200hz`` for user bands, ``oct3_1000hz`` for the
    IEC one-third-octave bands (when ``lab.metrics.third_octaves`` is on)."""
    out = {f"band_{k}hz": v for k, v in m.get("band_rms", {}).items()}
    for band in m.get("third_octave", []):
        out[f"oct3_{band['nominal_hz']:g}hz"] = band["rms"]
    return out


def _wide(long: pd.DataFrame, plan: Plan) -> pd.DataFrame:
    factors = [f.name for f in plan.spec.factors]
    if long.empty:
        return pd.DataFrame(columns=["run", *factors])
    long = long.assign(
        column=[
            wide_name(m, b, a)
            for m, b, a in zip(long["metric"], long["boot"], long["axis"], strict=True)
        ]
    )
    wide = long.pivot_table(
        index="run", columns="column", values="value", aggfunc="first", sort=False
    ).reset_index()
    wide.columns.name = None
    return plan.table[["run", *factors]].merge(wide, on="run", how="inner")


LONG_COLUMNS = (
    "run",
    "boot",
    "axis",
    "metric",
    "value",
    "unit",
    "t0_s",
    "t1_s",
    "source",
    "sha256",
    "settings",
)


def _ingest_runs(plan: Plan, runs: list[int], ds: DatasetSpec) -> IngestResult:
    """Every run through :func:`ingest_run`; a failing run becomes a bad run with its reason."""
    rows, bad, notes = [], [], {}
    for run in runs:
        if run not in ds.files:
            bad.append({"run": run, "file": "", "reason": "no recording listed for this run"})
            continue
        try:
            run_rows, notes[run] = ingest_run(run, ds)
            rows += run_rows
        except (RecordingFormatError, InvalidParameterError) as exc:
            bad.append({"run": run, "file": ds.files[run], "reason": str(exc)})
    long = pd.DataFrame(rows, columns=list(LONG_COLUMNS))
    bad_runs = pd.DataFrame(bad, columns=["run", "file", "reason"])
    return IngestResult(plan, long, _wide(long, plan), bad_runs, notes)


def ingest_experiment(path: str | Path) -> IngestResult:
    """Ingest every run of an experiment's lab dataset.

    Raises
    ------
    ConfigError
        For a bad experiment file or ``[lab]`` table (before any run is read).
    """
    spec = load_experiment(path)
    plan = make_plan(spec)
    runs = plan.table["run"].tolist()
    ds = load_dataset(spec, runs)
    return _ingest_runs(plan, runs, ds)


def responses_from_recordings(
    plan: Plan, recordings: str | Path, *, processing=None, metrics=None
) -> IngestResult:
    """Response tables of simulated recordings (``run<NN>.h5`` with ``<boot>_<axis>`` channels
    in m/s²), through the same checks and metrics as lab data."""
    from shearer_doe.io.dataset import ChannelMap
    from shearer_doe.signals.checks import ProcessingSpec
    from shearer_doe.signals.metrics import MetricSettings

    runs = plan.table["run"].tolist()
    chans = tuple(ChannelMap(f"{b}_{a}", b, a, 1.0, unit="m/s^2") for b in BOOTS for a in "xyz")
    # the simulator already cut its start-up transient (simulation.discard_s)
    ds = DatasetSpec(
        Path(recordings),
        {r: f"run{r:02d}.h5" for r in runs},
        chans,
        processing or ProcessingSpec(min_duration_s=0.1),
        metrics or MetricSettings(),
    )
    return _ingest_runs(plan, runs, ds)


def file_metrics(
    path: str | Path,
    *,
    fs_hz: float | None = None,
    channels: list[str] | None = None,
    settings: MetricSettings | None = None,
) -> tuple[dict[str, dict], str, str, tuple[str, ...]]:
    """Metrics of every (or the named) channel of one recording file.

    Streamable formats (HDF5, TDMS) are read chunk by chunk, so memory stays bounded; the
    numbers are those of the in-memory path (:func:`~shearer_doe.signals.metrics.channel_metrics`).

    Returns
    -------
    (dict, str, str, tuple of str)
        Metrics per channel name, the source, its SHA-256 and the reader's quirks.

    Raises
    ------
    RecordingFormatError
        For an unreadable file, a missing channel, or samples no metric can use (NaN, too few).
    """
    path = Path(path)
    if path.suffix.lower() in STREAMABLE:
        rec = stream_recording(path, fs_hz=fs_hz)
        rec = rec.select(channels) if channels else rec
        sources = [(c.name, c.chunks, c.fs_hz, c.n_samples, c.unit) for c in rec.channels]
    else:
        rec = read_recording(path, fs_hz=fs_hz)
        rec = rec.select(channels) if channels else rec
        sources = [
            (c.name, _array_chunks(c.data), c.fs_hz, c.n_samples, c.unit) for c in rec.channels
        ]
    results = {}
    for name, chunks, fs, n, unit in sources:
        try:
            results[name] = metrics_from_chunks(
                chunks, fs, n_samples=n, unit=unit, name=name, settings=settings
            )
        except InvalidParameterError as exc:
            raise RecordingFormatError(f"{rec.source}: {exc}") from None
    return results, rec.source, rec.sha256, rec.quirks


def _array_chunks(x):
    def chunks():
        return (x[i : i + CHUNK_SAMPLES] for i in range(0, x.size, CHUNK_SAMPLES))

    return chunks
