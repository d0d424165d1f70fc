"""Signals: every metric + Welch PSD of a 12-channel float32 recording (10 min at 10 kHz)
against scipy.signal.welch alone on the same in-memory array; and the peak RSS of
``shearer-doe metrics`` on an HDF5 recording larger than 4 GB, in a child process."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import signal

from benchmarks._timing import best_time_s, report
from shearer_doe.signals import Channel, MetricSettings, channel_metrics

FS_HZ = 10_000.0
NPERSEG = 16_384


def _metrics_vs_welch() -> str:
    x = np.random.default_rng(0).normal(size=(12, int(FS_HZ * 600))).astype(np.float32)
    s = MetricSettings(nperseg=NPERSEG)

    def ours():
        for k in range(12):
            channel_metrics(Channel(f"c{k}", x[k], FS_HZ, unit="m/s^2"), s)

    def welch():
        signal.welch(x, fs=FS_HZ, nperseg=NPERSEG, axis=-1)

    return report(
        "all metrics + PSD, 12 ch x 10 min x 10 kHz",
        best_time_s(ours, repeat=3),
        "scipy.signal.welch alone",
        best_time_s(welch, repeat=3),
    )


def _big_file_rss(size_gb: float) -> str:
    import h5py

    n_ch = 12
    n = int(size_gb * 1e9 / 4 / n_ch) + 1
    with tempfile.TemporaryDirectory(dir=os.environ.get("BENCH_TMP")) as d:
        path = Path(d) / "big.h5"
        block = 1 << 22
        rng = np.random.default_rng(1)
        t0 = time.perf_counter()
        with h5py.File(path, "w") as f:
            g = f.create_group("channels")
            for k in range(n_ch):
                ds = g.create_dataset(f"ch{k}", shape=(n,), dtype=np.float32, chunks=(1 << 16,))
                ds.attrs["fs_hz"] = FS_HZ
                ds.attrs["unit"] = "m/s^2"
                for i in range(0, n, block):
                    m = min(block, n - i)
                    ds[i : i + m] = rng.standard_normal(m, dtype=np.float32)
        written = time.perf_counter() - t0
        # VmHWM belongs to the new address space; ru_maxrss would inherit the parent's peak
        code = (
            "import sys; from shearer_doe.cli import main; rc = main(sys.argv[1:]); "
            "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')]; "
            "print('RSS_KB', hwm[0].split()[1]); sys.exit(rc)"
        )
        t0 = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-c", code, "metrics", str(path), "--nperseg", str(NPERSEG)],
            capture_output=True,
            text=True,
            check=True,
        )
        took = time.perf_counter() - t0
        rss_kb = int(done.stdout.split("RSS_KB")[-1].split()[0])
        size = path.stat().st_size / 1e9
    return (
        f"metrics on a {size:.2f} GB HDF5 ({n_ch} x {n} float32): peak RSS "
        f"{rss_kb / 1024:.0f} MB (target < 500 MB), {took:.0f} s (file written in "
        f"{written:.0f} s)"
    )


def run() -> list[str]:
    """Return the printed lines of this benchmark."""
    lines = [_metrics_vs_welch()]
    size = float(os.environ.get("BENCH_BIG_GB", "4.2"))
    lines.append(_big_file_rss(size) if size > 0 else "big-file RSS check skipped")
    return lines
