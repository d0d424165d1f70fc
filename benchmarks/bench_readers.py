"""Readers: the delimited-text reader on a 200 000 x 5 numeric block against
``pandas.read_csv(engine="c")`` on the same file, timed in the same run (target ratio <= 1.5).

The reader does more than the baseline (encoding and header-key detection, separator sniffing,
decimal-comma and partial-last-line checks, the sampling-rate key); the second line adds the
file's SHA-256 that :func:`~shearer_doe.io.readers.read_recording` stores with every channel.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from benchmarks._timing import best_time_s, report
from shearer_doe.io.readers import read_recording
from shearer_doe.io.text_readers import read_delimited

N_ROWS = 200_000
N_COLS = 5


def _write(path: Path, *, decimal_comma: bool) -> None:
    x = np.random.default_rng(0).normal(size=(N_ROWS, N_COLS))
    sep = ";" if decimal_comma else ","
    body = pd.DataFrame(x, columns=list("abcde")).to_csv(
        sep=sep, index=False, float_format="%.6f", decimal="," if decimal_comma else "."
    )
    path.write_text("# sampling rate: 2000 Hz\n" + body)


def _case(path: Path, *, decimal_comma: bool) -> list[str]:
    _write(path, decimal_comma=decimal_comma)
    kw = {"sep": ";", "decimal": ","} if decimal_comma else {}

    def baseline():
        pd.read_csv(path, skiprows=1, engine="c", **kw)

    ours = best_time_s(lambda: read_delimited(path), repeat=5)
    base = best_time_s(baseline, repeat=5)
    full = best_time_s(lambda: read_recording(path), repeat=5)
    label = "decimal comma" if decimal_comma else "decimal point"
    return [
        report(f"read_delimited, {N_ROWS} x {N_COLS}, {label}", ours, "pandas.read_csv(c)", base),
        report(f"read_recording (+ sha256), {label}", full, "pandas.read_csv(c)", base),
    ]


def run() -> list[str]:
    """Return the printed lines of this benchmark."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "block.csv"
        return _case(path, decimal_comma=False) + _case(path, decimal_comma=True)


if __name__ == "__main__":
    print("\n".join(run()))
