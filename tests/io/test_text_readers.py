"""Delimited text and LVM through pandas' C parser: the numbers equal numpy's own parse of the
same text, and the header logic (encodings, keys, decimal comma, time column) is unchanged."""

import numpy as np
import pytest

from shearer_doe.errors import RecordingFormatError
from shearer_doe.io.readers import read_recording


def _block(rows=5000, cols=4, seed=0):
    return np.random.default_rng(seed).normal(size=(rows, cols))


def test_numbers_equal_numpys_parse_of_the_same_text(tmp_path):
    x = _block()
    body = "\n".join(",".join(f"{v:.9g}" for v in row) for row in x)
    path = tmp_path / "a.csv"
    path.write_text("# sampling rate: 2 kHz\nw,x,y,z\n" + body + "\n")
    rec = read_recording(path)
    expected = np.loadtxt(path, delimiter=",", skiprows=2)  # second opinion: numpy's loader
    for k, ch in enumerate(rec.channels):
        np.testing.assert_array_equal(ch.data, expected[:, k])
    assert rec.channels[0].fs_hz == 2000.0 and rec.names == ["w", "x", "y", "z"]


def test_decimal_comma_with_semicolons_and_a_partly_filled_last_line(tmp_path):
    """catman-style export: the last line holds only some of the fields (signal.md)."""
    x = np.round(_block(rows=300, cols=3), 6)
    lines = [";".join(f"{v:.6f}".replace(".", ",") for v in row) for row in x]
    lines.append(";".join(f"{v:.6f}".replace(".", ",") for v in x[0, :2]))  # partial
    path = tmp_path / "catman.txt"
    path.write_text("Sample rate = 500 Hz\nch1;ch2;ch3\n" + "\n".join(lines))
    rec = read_recording(path)
    assert [c.n_samples for c in rec.channels] == [300, 300, 300]
    np.testing.assert_allclose(rec.channel("ch2").data, x[:, 1], rtol=1e-15)
    assert "decimal comma" in rec.quirks
    assert any("last line partly filled (2 of 3 fields)" in q for q in rec.quirks)


def test_whitespace_separated_with_time_column_in_ms(tmp_path):
    t_ms = np.arange(400) * 0.5
    y = np.cos(2 * np.pi * 25 * t_ms / 1000)
    path = tmp_path / "w.txt"
    path.write_text(
        "time(ms)  acc\n" + "\n".join(f"{a:.3f}   {b:.8f}" for a, b in zip(t_ms, y, strict=True))
    )
    ch = read_recording(path).channel("acc")
    assert ch.fs_hz == 2000.0
    np.testing.assert_allclose(ch.data, np.round(y, 8), rtol=1e-15)


def test_trailing_separators_and_empty_fields(tmp_path):
    path = tmp_path / "t.csv"
    rows = [f"{k},{k * 2}," for k in range(50)]
    rows[10] = "10,,"
    path.write_text("# fs: 100 Hz\na,b\n" + "\n".join(rows))
    rec = read_recording(path)
    assert rec.names == ["a", "b"]
    assert np.isnan(rec.channel("b").data[10]) and rec.channel("b").data[11] == 22.0
    assert any("trailing separators" in q for q in rec.quirks)
    assert any("1 empty or missing fields" in q for q in rec.quirks)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("# fs: 100\na,b\n1,2\n3,4\n5,6,7\n8,9\n", "line 5: expected 2 fields; found 3"),
        ("# fs: 100\na,b\n1,2\n3,4\n5,x\n8,9\n", "line 5: expected numbers; found 'x'"),
        ("# fs: 100\na,b,c\n1,2\n3,4\n5,6\n", "names 3 columns"),
        ("# fs: -100\na,b\n1,2\n3,4\n5,6\n", "expected a positive sampling rate"),
        ("# fs: 100\na,b\n1,2\n", "expected at least 2 samples; found 1"),
        ("# fs: 100\na,b\n1,\n2,\n3,\n", "channel 'b': expected finite samples"),
        ("just a title\nand words\n", "expected rows of numbers"),
    ],
)
def test_bad_text_blocks_name_the_line(tmp_path, text, needle):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(RecordingFormatError, match=needle) as info:
        read_recording(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_lvm_multi_segment_falls_back_to_reading_every_block(tmp_path):
    head = (
        "LabVIEW Measurement\t\nSeparator\tTab\n***End_of_Header***\t\n\n"
        "Channels\t1\t\nSamples\t3\t\nDelta_X\t0.001\t\n***End_of_Header***\t\n"
        "X_Value\ta\tComment\n"
    )
    seg2 = "\nChannels\t1\t\nSamples\t3\t\nDelta_X\t0.001\t\n***End_of_Header***\t\nX_Value\ta\n"
    path = tmp_path / "m.lvm"
    path.write_text(head + "\t1.0\n\t2.0\n\t3.0\n" + seg2 + "\t4.0\n\t5.0\n\t6.0\n")
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.channel("a").data, [1, 2, 3, 4, 5, 6])
    assert rec.channels[0].fs_hz == 1000.0
    assert any("segment headers" in q for q in rec.quirks)
