"""Property-based fuzzing: random bytes and mutated valid files either parse or raise the
toolkit's error, never another exception; the same for generated experiment TOML."""

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from make_corpus import X, _h5, _lvm, _mat5, _mat73, _tdms, _uff, _wav_scipy

from shearer_doe.design.factors import ExperimentSpec
from shearer_doe.errors import ShearerDoeError
from shearer_doe.io.config import load_experiment
from shearer_doe.io.readers import read_recording
from shearer_doe.signals.recording import Recording

EXTS = [".csv", ".txt", ".lvm", ".mat", ".tdms", ".h5", ".wav", ".uff"]
FUZZ = settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _valid(folder: Path) -> dict[str, bytes]:
    """One small valid file per format, written by its library."""
    writers = {
        ".csv": lambda p: p.write_text(
            "# fs: 500 Hz\na;b\n"
            + "".join(f"{v:.4f};{-v:.4f}\n".replace(".", ",") for v in X[:200])
        ),
        ".txt": lambda p: p.write_text(
            "time,a\n" + "".join(f"{k / 500},{v}\n" for k, v in enumerate(X[:200]))
        ),
        ".lvm": lambda p: _lvm(p, rows=100),
        ".mat": lambda p: _mat5(p, {"a": X[:200], "fs": 500.0, "s": {"b": X[:200], "name": "x"}}),
        ".tdms": lambda p: _tdms(p, {"a": X[:300], "b": X[:300]}),
        ".h5": lambda p: _h5(p, {"a": X[:300]}),
        ".wav": lambda p: _wav_scipy(p, (X[:300] * 1e4).astype(np.int16)),
        ".uff": lambda p: _uff(p, data=X[:60]),
    }
    out = {}
    for ext, write in writers.items():
        path = folder / f"v{ext}"
        write(path)
        out[ext] = path.read_bytes()
    return out


class _Seeds(dict):
    """The seed files; a short repr keeps hypothesis's reports readable."""

    def __repr__(self) -> str:
        return f"<{len(self)} seed files>"


@pytest.fixture(scope="module")
def valid_files(tmp_path_factory):
    files = _Seeds(_valid(tmp_path_factory.mktemp("valid")))
    folder = tmp_path_factory.mktemp("check")
    for ext, raw in files.items():  # the seeds themselves read, or the fuzz proves nothing
        (folder / f"v{ext}").write_bytes(raw)
        assert isinstance(read_recording(folder / f"v{ext}", fs_hz=500.0), Recording)
    return files


def _parse_or_toolkit_error(ext: str, raw: bytes) -> None:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"f{ext}"
        path.write_bytes(raw)
        try:
            rec = read_recording(path, fs_hz=500.0)
        except ShearerDoeError as exc:
            assert "\n" not in str(exc) and str(path) in str(exc)
        else:
            assert isinstance(rec, Recording) and rec.channels


@pytest.mark.parametrize("ext", EXTS)
@FUZZ
@given(raw=st.binary(min_size=0, max_size=2048))
def test_random_bytes(ext, raw):
    _parse_or_toolkit_error(ext, raw)


_MUTATION = st.one_of(
    st.tuples(st.just("flip"), st.integers(0, 10**9), st.integers(1, 255)),
    st.tuples(st.just("cut"), st.integers(0, 10**9), st.just(0)),
    st.tuples(st.just("insert"), st.integers(0, 10**9), st.integers(0, 255)),
    st.tuples(st.just("zero"), st.integers(0, 10**9), st.integers(1, 64)),
)


def _mutate(raw: bytes, mutations) -> bytes:
    b = bytearray(raw)
    for kind, pos, arg in mutations:
        if not b:
            break
        k = pos % len(b)
        if kind == "flip":
            b[k] ^= arg
        elif kind == "cut":
            del b[k:]
        elif kind == "insert":
            b[k:k] = bytes([arg]) * 8
        else:
            b[k : k + arg] = bytes(len(b[k : k + arg]))
    return bytes(b)


# MAT v5 is fuzzed in child processes below: scipy.io.loadmat itself segfaults on some
# corrupted v5 files (tests/bad_inputs/scipy_loadmat_segfault.mat), which would kill pytest.
IN_PROCESS = [e for e in EXTS if e != ".mat"]


@pytest.mark.parametrize("ext", IN_PROCESS)
@FUZZ
@given(mutations=st.lists(_MUTATION, min_size=1, max_size=4))
def test_mutated_valid_files(valid_files, ext, mutations):
    _parse_or_toolkit_error(ext, _mutate(valid_files[ext], mutations))


_CHILD = """
import sys
from pathlib import Path
from shearer_doe.errors import ShearerDoeError
from shearer_doe.io.readers import read_recording
for name in sys.argv[1:]:
    print(name, flush=True)
    try:
        read_recording(Path(name), fs_hz=500.0)
    except ShearerDoeError as exc:
        assert "\\n" not in str(exc) and name in str(exc), exc
"""


def test_mutated_mat_v5_in_child_processes(valid_files, tmp_path):
    """Byte-flipped MAT v5 files parse or raise the toolkit's error; the one other outcome
    seen is a segfault inside scipy's own loadmat (a scipy bug, reported, not ours to catch)."""
    import subprocess
    import sys

    rng = np.random.default_rng(11)
    names = []
    for k in range(60):
        path = tmp_path / f"m{k}.mat"
        path.write_bytes(_mutate(valid_files[".mat"], [("flip", int(rng.integers(10**9)), 255)]))
        names.append(str(path))
    names.append(str(Path(__file__).with_name("scipy_loadmat_segfault.mat")))
    crashes = 0
    while names:
        done = subprocess.run(
            [sys.executable, "-X", "faulthandler", "-c", _CHILD, *names],
            capture_output=True,
            text=True,
        )
        if done.returncode == 0:
            break
        assert done.returncode < 0, done.stderr  # an exception other than ours would be 1
        assert "scipy/io/matlab/_mio5.py" in done.stderr, done.stderr
        crashes += 1
        last = done.stdout.split()[-1]
        names = names[names.index(last) + 1 :]
    assert crashes >= 1  # the committed reproducer still crashes scipy: drop this guard then


def test_mat73_seed_reads_too(tmp_path):
    _mat73(tmp_path / "a.mat", {"a": X[:100], "fs": 100.0, "label": "z"})
    assert read_recording(tmp_path / "a.mat").names == ["a"]


# --- experiment TOML -------------------------------------------------------------------------

_KEYS = st.sampled_from(
    ["name", "array", "seed", "replicates", "model", "min_error_df", "description", "colour", "a b"]
)
_SCALARS = st.one_of(
    st.integers(-5, 20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.sampled_from(['"L4(2^3)"', '"auto"', '"full"', '"L9(3^4)"', '"x"', '""']),
    st.text(max_size=12),
)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return {"nan": "nan", "inf": "inf", "-inf": "-inf"}.get(str(v), repr(v))
    if isinstance(v, str) and not v.startswith('"'):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return str(v)


@st.composite
def _experiments(draw) -> str:
    lines = [
        f"{draw(_KEYS)} = {_toml_value(draw(_SCALARS))}" for _ in range(draw(st.integers(0, 4)))
    ]
    for _ in range(draw(st.integers(0, 4))):
        lines.append("[[factors]]")
        lines.append(f"name = {_toml_value(draw(st.text(max_size=6)))}")
        levels = draw(st.lists(_SCALARS, max_size=5))
        if draw(st.booleans()):
            lines.append(f"levels = [{', '.join(_toml_value(v) for v in levels)}]")
        if draw(st.booleans()):
            lines.append(f"{draw(st.sampled_from(['unit', 'parameter', 'column', 'weight']))} = 1")
    if draw(st.booleans()):
        lines.append(draw(st.text(max_size=30)))  # stray text: often a syntax error
    return "\n".join(lines) + "\n"


@settings(max_examples=150, deadline=None)
@given(text=_experiments())
def test_experiment_loader_on_generated_toml(text):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "experiment.toml"
        path.write_text(text, encoding="utf-8")
        try:
            spec = load_experiment(path)
        except ShearerDoeError as exc:
            assert "\n" not in str(exc), exc
            assert str(path) in str(exc)
        else:
            assert isinstance(spec, ExperimentSpec) and spec.factors


@settings(max_examples=60, deadline=None)
@given(raw=st.binary(max_size=400))
def test_experiment_loader_on_random_bytes(raw):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "experiment.toml"
        path.write_bytes(raw)
        try:
            load_experiment(path)
        except ShearerDoeError as exc:
            assert str(path) in str(exc)
