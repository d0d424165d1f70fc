"""Readers: one function per file format, each returning a :class:`Recording`.

Formats go through the libraries made for them: MAT v5 (scipy) and v7.3 (h5py), UFF 58/58b
(pyuff), NI TDMS (npTDMS), HDF5 (h5py), WAV (scipy), enDAQ IDE (idelib, optional). LabVIEW LVM
and delimited text have small parsers here, because the quirks of real files (a header sample
count that lies, decimal commas, GBK headers) need handling that generic readers do not have.
A file that cannot be read raises :class:`RecordingFormatError` naming the file and the problem.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

from shearer_doe.errors import RecordingFormatError
from shearer_doe.io import text_readers
from shearer_doe.signals.recording import Channel, Recording, snap_sampling_rate

__all__ = ["READERS", "file_sha256", "read_recording"]


def file_sha256(path: Path) -> str:
    """SHA-256 of a file, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _fs_or_fail(path: Path, fs_hz: float | None, why: str) -> float:
    if fs_hz is None:
        raise RecordingFormatError(
            f"{path}: {why}; give the sampling rate (--fs-hz, or fs_hz in the channel map). "
            "It is never guessed."
        )
    return fs_hz


# --- MAT ---------------------------------------------------------------------------------

_FS_NAMES = re.compile(r"^(fs|fs_hz|samplerate|sample_rate|sampling_rate|samplingrate|sr)$", re.I)


def _mat_arrays(path: Path) -> tuple[dict, str]:
    import scipy.io

    try:
        return scipy.io.loadmat(str(path), squeeze_me=False), "mat-v5"
    except NotImplementedError:
        pass  # v7.3: an HDF5 file
    except (ValueError, TypeError, OSError) as exc:
        raise RecordingFormatError(f"{path}: not a readable MAT file ({exc}).") from None
    import h5py

    out = {}
    try:
        with h5py.File(path, "r") as f:
            for key, obj in f.items():
                if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fiu":
                    out[key] = np.asarray(obj).T  # MATLAB stores column-major
    except OSError as exc:
        raise RecordingFormatError(f"{path}: not a readable MAT v7.3 file ({exc}).") from None
    return out, "mat-v7.3"


def read_mat(path: Path, *, fs_hz: float | None = None) -> Recording:
    """MAT v5/v7.3: every numeric vector of 8 or more samples is a channel (name = variable).

    A scalar variable called ``fs``, ``Fs``, ``SampleRate`` ... gives the sampling rate;
    otherwise ``fs_hz`` must be given (CWRU files carry none).
    """
    arrays, fmt = _mat_arrays(path)
    quirks = []
    file_fs = None
    channels = []
    for key, value in arrays.items():
        if (
            key.startswith("__")
            or not isinstance(value, np.ndarray)
            or value.dtype.kind not in "fiu"
        ):
            continue
        if value.size == 1 and _FS_NAMES.match(key):
            file_fs = float(value.reshape(-1)[0])
        elif value.ndim <= 2 and min(value.shape or (0,)) == 1 and value.size >= 8:
            channels.append((key, value.reshape(-1).astype(np.float64)))
    if not channels:
        raise RecordingFormatError(f"{path}: no numeric vector variables (channels) found.")
    if fs_hz is not None and file_fs is not None and abs(fs_hz - file_fs) > 1e-9 * file_fs:
        quirks.append(f"file says fs = {file_fs:g} Hz; the given {fs_hz:g} Hz is used")
    fs = fs_hz if fs_hz is not None else file_fs
    fs = _fs_or_fail(path, fs, "a MAT file carries no sampling rate")
    if fs_hz is None:
        quirks.append(f"sampling rate {fs:g} Hz from the file's variable")
    quirks.append("MAT files state no units: give them in the channel map")
    return Recording(
        tuple(Channel(k, v, fs) for k, v in channels), format=fmt, quirks=tuple(quirks)
    )


# --- UFF ---------------------------------------------------------------------------------

_UFF_KIND = {1: "time response", 4: "frequency response function", 9: "power spectral density"}


def _fix_label(label: str, raw_text: str) -> tuple[str, str]:
    """Recover a unit label that pyuff decoded with a replacement character (Latin-1 bytes)."""
    if "\ufffd" not in label:
        return label, ""
    pattern = re.escape(label).replace("\ufffd", ".")
    m = re.search(pattern, raw_text)
    fixed = m.group(0) if m else label.replace("\ufffd", "?")
    return fixed, f"unit label {fixed!r} was not UTF-8 (read as Latin-1)"


def read_uff(path: Path, *, fs_hz: float | None = None) -> Recording:
    """UFF dataset 58 / 58b: every time-response set (func_type 1) is a channel.

    Channel names come from ``id1`` (made unique with the set index); node and direction go to
    ``meta``. Spectra (PSD, FRF) are rejected with a clear message.
    """
    import pyuff

    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # pyuff raises bare Exceptions on corrupt files
        raise RecordingFormatError(f"{path}: not a readable UFF file ({exc}).") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    sets = [s for s in sets if s.get("type") == 58]
    if not sets:
        raise RecordingFormatError(f"{path}: no dataset 58 (function data) in the file.")
    raw_text = path.read_bytes().decode("latin-1")
    quirks: list[str] = []
    channels = []
    seen_dof: dict[tuple, int] = {}
    for k, s in enumerate(sets):
        kind = int(s.get("func_type", 0))
        unit, unit_note = _fix_label(str(s.get("ordinate_axis_units_lab", "")).strip(), raw_text)
        if kind != 1:
            raise RecordingFormatError(
                f"{path}: set {k} holds a {_UFF_KIND.get(kind, f'func_type {kind}')} in "
                f"{unit or 'unknown units'} (a spectrum), not time data; export time histories."
            )
        data = np.asarray(s["data"], dtype=np.float64)
        n_pts = int(s.get("num_pts", data.size))
        if n_pts != data.size:
            quirks.append(f"set {k}: header says {n_pts} points, {data.size} read")
        dx = float(s.get("abscissa_inc", 0.0))
        fs, note = snap_sampling_rate(1.0 / dx) if dx > 0 else (fs_hz, "")
        fs = _fs_or_fail(path, fs, f"set {k} has no abscissa increment")
        if note:
            quirks.append(f"set {k}: {note}")
        if unit_note and unit_note not in quirks:
            quirks.append(unit_note)
        dof = (s.get("rsp_node"), s.get("rsp_dir"))
        if dof in seen_dof:
            quirks.append(f"sets {seen_dof[dof]} and {k} share node/direction {dof}")
        seen_dof.setdefault(dof, k)
        name = str(s.get("id1", "")).strip() or f"set{k}"
        channels.append(
            Channel(
                name,
                data,
                fs,
                unit=unit,
                meta={
                    "set": k,
                    "node": s.get("rsp_node"),
                    "direction": s.get("rsp_dir"),
                    "spec_data_type": s.get("ordinate_spec_data_type"),
                },
            )
        )
    names = [c.name for c in channels]
    if len(set(names)) != len(names):
        channels = [c.replace(name=f"{c.name} [set {c.meta['set']}]") for c in channels]
        quirks.append("duplicate id1 names made unique with the set index")
    return Recording(tuple(channels), format="uff", quirks=tuple(quirks))


# --- TDMS --------------------------------------------------------------------------------


@contextlib.contextmanager
def _captured_warnings(logger_name: str):
    """Collect what a library logs at WARNING (npTDMS reports truncation only there)."""
    messages: list[str] = []

    class _Handler(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            messages.append(record.getMessage())

    # npTDMS gives every module logger its own stderr handler: silence those while capturing
    children = [
        logging.getLogger(n)
        for n in list(logging.root.manager.loggerDict)
        if n == logger_name or n.startswith(logger_name + ".")
    ]
    saved = [(lg, lg.handlers[:], lg.propagate) for lg in children]
    for lg in children:
        lg.handlers = []
        lg.propagate = True
    logger = logging.getLogger(logger_name)
    handler = _Handler(level=logging.WARNING)
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield messages
    finally:
        logger.removeHandler(handler)
        for lg, handlers, propagate in saved:
            lg.handlers, lg.propagate = handlers, propagate


def read_tdms(path: Path, *, fs_hz: float | None = None) -> Recording:
    """NI TDMS (npTDMS): every channel with data; DAQmx raw scaling is applied by npTDMS.

    Names are the channel names, prefixed by ``group/`` when the file has several groups.
    """
    from nptdms import TdmsFile

    with _captured_warnings("nptdms") as warned:
        try:
            tdms = TdmsFile.read(str(path))
        except Exception as exc:  # npTDMS raises ValueError/KeyError/struct.error on bad files
            raise RecordingFormatError(f"{path}: not a readable TDMS file ({exc}).") from None
    short = [w for w in warned if "less data than expected" in w or "Cropping data" in w]
    if short:
        raise RecordingFormatError(f"{path}: truncated TDMS file ({short[0]}).")
    groups = [g for g in tdms.groups() if any(len(c) for c in g.channels())]
    quirks: list[str] = []
    channels = []
    for g in groups:
        for c in g.channels():
            if not len(c):
                continue
            props = c.properties
            inc = props.get("wf_increment")
            fs, note = snap_sampling_rate(1.0 / float(inc)) if inc else (fs_hz, "")
            fs = _fs_or_fail(path, fs, f"channel {c.name!r} has no wf_increment")
            if note:
                quirks.append(f"{c.name}: {note}")
            name = c.name if len(groups) == 1 else f"{g.name}/{c.name}"
            if props.get("NI_ChannelName") not in (None, c.name):
                quirks.append(f"{name}: NI_ChannelName is {props['NI_ChannelName']!r}")
            if "NI_Scale[1]_Linear_Slope" in props:
                quirks.append(
                    f"{name}: DAQmx linear scale applied "
                    f"({props['NI_Scale[1]_Linear_Slope']:.5g} per count)"
                )
            unit = str(props.get("unit_string", props.get("NI_UnitDescription", "")))
            start = props.get("wf_start_time")
            channels.append(
                Channel(
                    name,
                    np.asarray(c[:], dtype=np.float64),
                    fs,
                    unit=unit,
                    start_s=float(props.get("wf_start_offset", 0.0)),
                    start_time="" if start is None else str(start),
                    meta={"group": g.name},
                )
            )
    if not channels:
        raise RecordingFormatError(f"{path}: the TDMS file holds no channel data.")
    return Recording(tuple(channels), format="tdms", quirks=_grouped_quirks(quirks))


def _grouped_quirks(quirks: list[str]) -> tuple[str, ...]:
    """Merge per-channel notes that say the same thing: 'a, b: note'."""
    by_note: dict[str, list[str]] = {}
    for q in quirks:
        name, _, note = q.partition(": ")
        by_note.setdefault(note, []).append(name)
    return tuple(
        f"{', '.join(names) if len(names) < 4 else f'{len(names)} channels'}: {note}"
        for note, names in by_note.items()
    )


# --- HDF5 (the toolkit's recordings, and generic files) -----------------------------------


def read_hdf5(path: Path, *, fs_hz: float | None = None) -> Recording:
    """HDF5: the toolkit's recording layout (``/channels/<name>`` datasets with ``fs_hz`` and
    ``unit`` attributes), or any file whose 1-D datasets carry an ``fs_hz`` attribute (or a
    root ``fs_hz``). Reads through :func:`stream_hdf5`."""
    channels = [
        Channel(
            st["name"],
            np.concatenate(list(st["chunks"]())) if st["n_samples"] else np.empty(0),
            st["fs_hz"],
            unit=st["unit"],
        )
        for st in stream_hdf5(path, fs_hz=fs_hz)
    ]
    return Recording(tuple(channels), format="hdf5")


# --- WAV, IDE ----------------------------------------------------------------------------


def read_wav(
    path: Path, *, fs_hz: float | None = None, calibration: float | None = None, unit: str = ""
) -> Recording:
    """WAV: one channel per track. Units are lost in WAV: without ``calibration`` (EU per
    count, or per unit of a float WAV) the data stay in counts and the quirk says so."""
    from scipy.io import wavfile

    try:
        rate, data = wavfile.read(str(path))
    except (ValueError, OSError) as exc:
        raise RecordingFormatError(f"{path}: not a readable WAV file ({exc}).") from None
    data = data.reshape(len(data), -1).astype(np.float64)
    quirks = []
    if calibration is None:
        unit, quirks = "counts", ["WAV carries no units: data left in counts (give a calibration)"]
    else:
        data = data * calibration
    return Recording(
        tuple(
            Channel(f"ch{k + 1}", data[:, k], float(rate), unit=unit) for k in range(data.shape[1])
        ),
        format="wav",
        quirks=tuple(quirks),
    )


def read_ide(path: Path, *, fs_hz: float | None = None) -> Recording:
    """enDAQ IDE through idelib (optional extra ``shearer-doe[ide]``)."""
    try:
        import idelib
    except ImportError:
        raise RecordingFormatError(
            f"{path}: reading enDAQ IDE files needs the optional extra: "
            "pip install 'shearer-doe[ide]'."
        ) from None
    try:
        doc = idelib.importFile(str(path))
    except Exception as exc:  # idelib raises many types on bad files
        raise RecordingFormatError(f"{path}: not a readable IDE file ({exc}).") from None
    channels, quirks = [], []
    for ch in doc.channels.values():
        for sub in ch.subchannels:
            events = sub.getSession()
            arr = events.arraySlice()
            if arr.shape[1] < 8:
                continue
            t_s = arr[0] * 1e-6
            fs = (arr.shape[1] - 1) / (t_s[-1] - t_s[0])
            jitter = np.ptp(np.diff(t_s)) * fs
            values = arr[1].astype(np.float64)
            name = f"{ch.id}.{sub.id} {sub.name}"
            if jitter > 0.01:
                grid = t_s[0] + np.arange(arr.shape[1]) / fs
                values = np.interp(grid, t_s, values)
                quirks.append(
                    f"{name}: non-uniform time stamps (spread {jitter:.0%} of a step) "
                    f"resampled onto a uniform grid at the effective {fs:.2f} Hz"
                )
            channels.append(
                Channel(
                    name,
                    values,
                    fs,
                    unit=str(sub.units[1] if sub.units else ""),
                    start_s=float(t_s[0]),
                )
            )
    doc.close()
    return Recording(tuple(channels), format="ide", quirks=tuple(quirks))


READERS: dict[str, Callable[..., Recording]] = {
    ".mat": read_mat,
    ".uff": read_uff,
    ".unv": read_uff,
    ".tdms": read_tdms,
    ".h5": read_hdf5,
    ".hdf5": read_hdf5,
    ".wav": read_wav,
    ".ide": read_ide,
    ".lvm": text_readers.read_lvm,
    ".csv": text_readers.read_delimited,
    ".txt": text_readers.read_delimited,
    ".tsv": text_readers.read_delimited,
}


def read_recording(path: str | Path, *, fs_hz: float | None = None, **options) -> Recording:
    """Read any supported recording; the reader is chosen by the file extension.

    Parameters
    ----------
    path : str or Path
    fs_hz : float, optional
        Sampling rate for formats that carry none (MAT, CSV without a time column).
    **options
        Reader options (``calibration`` and ``unit`` for WAV).

    Returns
    -------
    Recording
        Every channel carries ``source`` and ``sha256`` of the file.

    Raises
    ------
    RecordingFormatError
        Missing, empty, truncated or corrupt file; unknown extension; no sampling rate.
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingFormatError(f"{path}: no such file.")
    if path.stat().st_size == 0:
        raise RecordingFormatError(f"{path}: empty file.")
    reader = READERS.get(path.suffix.lower())
    if reader is None:
        raise RecordingFormatError(
            f"{path}: unknown extension {path.suffix!r}; readable: {sorted(READERS)}."
        )
    if fs_hz is not None and not (float(fs_hz) > 0 and np.isfinite(fs_hz)):
        raise RecordingFormatError(f"{path}: --fs-hz must be a positive number; got {fs_hz!r}.")
    rec = reader(path, fs_hz=fs_hz, **options)
    digest = file_sha256(path)
    chans = tuple(c.replace(source=str(path), sha256=digest) for c in rec.channels)
    return Recording(chans, str(path), digest, rec.format, rec.quirks)


STREAMABLE = (".h5", ".hdf5")


def stream_hdf5(
    path: str | Path, *, fs_hz: float | None = None, chunk_samples: int = 1 << 20
) -> list[dict]:
    """Channels of an HDF5 recording as re-iterable chunk streams (memory stays bounded).

    Returns
    -------
    list of dict
        ``name``, ``fs_hz``, ``unit``, ``n_samples`` and ``chunks`` (a callable returning a
        fresh iterator over float64 chunks of ``chunk_samples``), for
        :func:`shearer_doe.signals.metrics.metrics_from_chunks`.
    """
    import h5py

    path = Path(path)
    if not path.is_file() or path.stat().st_size == 0:
        raise RecordingFormatError(f"{path}: {'empty file' if path.is_file() else 'no such file'}.")
    out: list[dict] = []
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise RecordingFormatError(f"{path}: not a readable HDF5 file ({exc}).") from None
    with f:
        root_fs = f.attrs.get("fs_hz", fs_hz)
        base = f["channels"] if "channels" in f else f
        prefix = base.name.rstrip("/") + "/"

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.ndim == 1 and obj.dtype.kind in "fiu":
                fs = obj.attrs.get("fs_hz", root_fs)
                fs = _fs_or_fail(
                    path,
                    None if fs is None else float(fs),
                    f"dataset {name!r} has no fs_hz attribute",
                )
                unit = obj.attrs.get("unit", "")
                out.append(
                    {
                        "name": name,
                        "fs_hz": fs,
                        "n_samples": int(obj.shape[0]),
                        "unit": unit.decode() if isinstance(unit, bytes) else str(unit),
                        "chunks": _h5_chunks(path, prefix + name, int(obj.shape[0]), chunk_samples),
                    }
                )

        base.visititems(visit)
    if not out:
        raise RecordingFormatError(f"{path}: no 1-D numeric datasets (channels) found.")
    return out


def _h5_chunks(path: Path, key: str, n: int, size: int):
    def chunks():
        import h5py

        with h5py.File(path, "r") as f:
            ds = f[key]
            for start in range(0, n, size):
                yield ds[start : start + size].astype(np.float64)

    return chunks
