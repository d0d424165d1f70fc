"""Text recordings: LabVIEW LVM and delimited text (CSV/TXT, DHDAS-style header blocks).

Both parsers are tolerant of what real files do — UTF-8 or GBK/GB18030 text, decimal commas,
header blocks of ``key: value`` lines, units in the column header — and strict about what
matters: the sampling rate comes from the file (a time column, ``Delta_X``, a header key) or
from the user, never from a default.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from shearer_doe.errors import RecordingFormatError
from shearer_doe.signals.recording import Channel, Recording, snap_sampling_rate, step_rtol

__all__ = ["HEADER_KEYS", "parse_header_value", "read_delimited", "read_lvm"]

# Header keys that give the sampling rate, the unit or the sensitivity, in the languages and
# spellings DAQ exports use (DHDAS writes Chinese keys; the table is meant to grow).
HEADER_KEYS: dict[str, tuple[str, ...]] = {
    "fs_hz": (
        "sampling rate",
        "sample rate",
        "sampling frequency",
        "samplerate",
        "fs",
        "data_rate",
        "rate",
        "采样频率",
        "采样率",
        "采样频率(hz)",
    ),
    "unit": ("unit", "units", "eu", "engineering unit", "工程单位", "单位"),
    "channel": ("channel", "channel name", "通道名", "通道"),
}
_TIME_NAMES = re.compile(r"^(time|t|x_value|timestamp|时间)\s*([\[(]\s*(s|ms|sec)\s*[\])])?$", re.I)
_NUMBER = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")


def _decode(path: Path) -> tuple[str, str]:
    raw = path.read_bytes()
    if b"\x00" in raw[:4096]:
        raise RecordingFormatError(f"{path}: binary data, expected a text recording.")
    for enc in ("utf-8-sig", "gb18030"):
        try:
            return raw.decode(enc), enc
        except UnicodeDecodeError:
            continue
    return raw.decode("latin-1"), "latin-1"


def parse_header_value(text: str) -> float | None:
    """A number with an optional unit: ``"2000 Hz"``, ``"2 kHz"``, ``"2,5 kHz"``, ``"1e3"``.

    Examples
    --------
    >>> parse_header_value("2.56 kHz"), parse_header_value("500Hz"), parse_header_value("n/a")
    (2560.0, 500.0, None)
    """
    m = re.match(r"^\s*([+-]?[\d.,]+(?:[eE][+-]?\d+)?)\s*(k?hz)?\s*$", text.strip(), re.I)
    if not m:
        return None
    try:
        value = float(m.group(1).replace(",", "."))
    except ValueError:
        return None
    return value * (1000.0 if (m.group(2) or "").lower() == "khz" else 1.0)


def _header_pairs(lines: list[str]) -> dict[str, str]:
    out = {}
    for line in lines:
        text = line.strip().lstrip("#%/").strip()
        m = re.match(r"^(?:config:\s*)?([^:=\t,;]+?)\s*[:=\t,;]\s*(.+)$", text, re.I)
        if m:
            out[m.group(1).strip().lower()] = m.group(2).strip()
    return out


def _lookup(pairs: dict[str, str], key: str) -> str | None:
    for alias in HEADER_KEYS[key]:
        if alias in pairs:
            return pairs[alias]
    return None


def _split(line: str, sep: str | None) -> list[str]:
    return [f.strip() for f in (line.split(sep) if sep else line.split())]


def _sniff(lines: list[str]) -> str | None:
    sample = [ln for ln in lines if ln.strip()][-20:]
    for sep in ("\t", ";", ","):
        counts = {ln.count(sep) for ln in sample}
        if len(counts) == 1 and counts.pop() > 0:
            return sep
    return None


def _is_numeric_row(fields: list[str]) -> bool:
    return bool(fields) and all(_NUMBER.match(f) for f in fields if f != "")


def _find_table(lines: list[str], sep: str | None) -> int:
    """Index of the column-header line: the last non-numeric line before numeric rows."""
    for i, line in enumerate(lines):
        if _is_numeric_row(_split(line, sep)) and line.strip():
            return i - 1
    return len(lines)


def _name_unit(field: str) -> tuple[str, str]:
    m = re.match(r"^(.*?)\s*[\[(]([^\])]*)[\])]\s*$", field)
    return (m.group(1).strip(), m.group(2).strip()) if m else (field.strip(), "")


def _to_float(rows: list[list[str]], decimal_comma: bool, path: Path, first_line: int):
    try:
        if decimal_comma:
            rows = [[f.replace(",", ".") for f in r] for r in rows]
        return np.array([[float(f) if f else np.nan for f in r] for r in rows], dtype=np.float64)
    except ValueError:
        for k, r in enumerate(rows):
            try:
                [float(f) for f in r if f]
            except ValueError:
                raise RecordingFormatError(
                    f"{path}: line {first_line + k + 1}: expected numbers; got {r!r}."
                ) from None
        raise


def _uniform_time(path: Path, t: np.ndarray, quirks: list[str]) -> tuple[float, np.ndarray | None]:
    """Sampling rate from a time column; resampling grid when the stamps jitter."""
    dt = np.diff(t)
    if dt.size == 0 or np.any(dt <= 0):
        raise RecordingFormatError(f"{path}: the time column is not strictly increasing.")
    step = float(np.median(dt))
    if np.max(dt) > 2.5 * step:
        k = int(np.argmax(dt))
        raise RecordingFormatError(
            f"{path}: the time column has a gap of {dt[k] / step:.1f} steps after t = {t[k]:g} s "
            "(dropout); cut the recording or fill the gap."
        )
    dev = float(np.max(np.abs(dt - step)) / step)
    mean_step = float((t[-1] - t[0]) / (t.size - 1))  # robust to jitter, unlike one diff
    fs, note = snap_sampling_rate(1.0 / mean_step)
    if note:
        quirks.append(note)
    if dev <= 1e-3:
        return fs, None
    quirks.append(
        f"non-uniform time stamps (up to {dev:.1%} of a step): resampled onto a "
        f"uniform {fs:g} Hz grid by linear interpolation"
    )
    return fs, t[0] + np.arange(int(np.floor((t[-1] - t[0]) * fs)) + 1) / fs


def read_delimited(path: Path, *, fs_hz: float | None = None) -> Recording:
    """CSV/TXT with an optional header block, a header row, and a time column or a rate key."""
    text, enc = _decode(path)
    lines = [ln for ln in text.splitlines()]
    if not any(ln.strip() for ln in lines):
        raise RecordingFormatError(f"{path}: empty file.")
    sep = _sniff(lines)
    head = _find_table(lines, sep)
    if head >= len(lines) - 1:
        raise RecordingFormatError(f"{path}: no numeric data rows found.")
    quirks = [] if enc.startswith("utf-8") else [f"text encoding {enc}"]
    pairs = _header_pairs(lines[: max(head, 0)])
    names = _split(lines[head], sep) if head >= 0 else []
    rows = [_split(ln, sep) for ln in lines[head + 1 :] if ln.strip()]
    width = max(len(r) for r in rows)
    rows = [r + [""] * (width - len(r)) for r in rows]
    decimal_comma = sep != "," and any("," in f for f in rows[0])
    if decimal_comma:
        quirks.append("decimal comma")
    data = _to_float(rows, decimal_comma, path, head + 1)
    names = (names + [f"ch{k + 1}" for k in range(len(names), width)])[:width]
    parsed = [_name_unit(n) for n in names]
    unit_default = _lookup(pairs, "unit") or ""
    time_idx = next(
        (
            k
            for k, (n, _) in enumerate(parsed)
            if _TIME_NAMES.match(names[k]) or _TIME_NAMES.match(n)
        ),
        None,
    )
    grid = None
    if time_idx is not None:
        t = data[:, time_idx] * (1e-3 if "ms" in names[time_idx].lower() else 1.0)
        fs, grid = _uniform_time(path, t, quirks)
        fs_src = "time column"
    else:
        header_fs = _lookup(pairs, "fs_hz")
        fs = fs_hz if fs_hz is not None else (parse_header_value(header_fs) if header_fs else None)
        if fs is None:
            raise RecordingFormatError(
                f"{path}: no time column and no sampling-rate key in the header; give the "
                "sampling rate (--fs-hz, or fs_hz in the channel map). It is never guessed."
            )
        fs_src = "argument" if fs_hz is not None else "header"
    quirks.append(f"sampling rate {fs:g} Hz from the {fs_src}")
    channels = []
    for k, (name, unit) in enumerate(parsed):
        if k == time_idx:
            continue
        y = data[:, k]
        if grid is not None:
            y = np.interp(grid, t, y)
        channels.append(Channel(name or f"ch{k + 1}", y, fs, unit=unit or unit_default))
    return Recording(tuple(channels), format="text", quirks=tuple(quirks))


def _lvm_blocks(lines: list[str]) -> tuple[dict, dict, int]:
    """File header, first channel header (key -> list of fields), index of the names line."""
    ends = [i for i, ln in enumerate(lines) if ln.startswith("***End_of_Header***")]
    if len(ends) < 2:
        raise RecordingFormatError("no LabVIEW ***End_of_Header*** blocks")
    file_head = {}
    for ln in lines[: ends[0]]:
        parts = ln.split("\t")
        if len(parts) >= 2:
            file_head[parts[0]] = parts[1]
    chan_head: dict[str, list[str]] = {}
    for ln in lines[ends[0] + 1 : ends[1]]:
        parts = ln.split("\t")
        if parts and parts[0]:
            chan_head[parts[0]] = parts[1:]
    return file_head, chan_head, ends[1] + 1


def read_lvm(path: Path, *, fs_hz: float | None = None) -> Recording:
    """LabVIEW Measurement file (single- or multi-segment, X column or not, decimal comma).

    Every data row in the file is read, whatever the ``Samples`` header says (real files append
    blocks under one header); the difference is reported as a quirk.
    """
    text, _ = _decode(path)
    lines = text.splitlines()
    if not lines or not lines[0].startswith("LabVIEW Measurement"):
        raise RecordingFormatError(
            f"{path}: not a LabVIEW measurement file (first line "
            f"{lines[0][:40] if lines else ''!r})."
        )
    try:
        file_head, chan_head, names_at = _lvm_blocks(lines)
    except RecordingFormatError as exc:
        raise RecordingFormatError(f"{path}: {exc}.") from None
    sep = "," if file_head.get("Separator", "Tab").lower().startswith("comma") else "\t"
    comma = file_head.get("Decimal_Separator", ".") == ","
    names = [n for n in lines[names_at].split(sep)[1:] if n and n != "Comment"]
    n_ch = len(names)
    rows = []
    for ln in lines[names_at + 1 :]:
        fields = ln.split(sep)
        values = fields[1 : 1 + n_ch]
        if len(values) == n_ch and all(_NUMBER.match(v.strip()) for v in values):
            rows.append([v.strip() for v in values])
    if not rows:
        raise RecordingFormatError(f"{path}: no data rows after the header.")
    data = _to_float(rows, comma, path, names_at + 1)
    quirks = ["decimal comma"] if comma else []
    said = [int(s) for s in chan_head.get("Samples", [])[:n_ch] if s.strip().isdigit()]
    if said and said[0] != data.shape[0]:
        quirks.append(
            f"header says Samples {said[0]} but the file holds {data.shape[0]} rows "
            "(appended blocks); all rows are read"
        )
    delta_text = chan_head.get("Delta_X", [""])[0]
    deltas = [parse_header_value(d) for d in chan_head.get("Delta_X", [])[:n_ch]]
    if not deltas or deltas[0] is None or deltas[0] <= 0:
        if fs_hz is None:
            raise RecordingFormatError(
                f"{path}: no Delta_X in the channel header; give the sampling rate (--fs-hz)."
            )
        fs = fs_hz
    else:
        fs, note = snap_sampling_rate(1.0 / deltas[0], rtol=1.01 * step_rtol(delta_text))
        if note:
            quirks.append(note)
    units = (chan_head.get("Y_Unit_Label", []) + [""] * n_ch)[:n_ch]
    channels = tuple(Channel(n, data[:, k], fs, unit=units[k].strip()) for k, n in enumerate(names))
    return Recording(channels, format="lvm", quirks=tuple(quirks))
