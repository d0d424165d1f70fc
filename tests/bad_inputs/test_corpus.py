"""Every malformed input of the corpus (make_corpus.py) through the command line as a user types
it: the library raises the toolkit's error, stderr is one line naming the file, the exit code is
the documented one, and nothing is written."""

from pathlib import Path

import pytest
from make_corpus import build, cases_and_writers

from shearer_doe.cli import main
from shearer_doe.errors import ShearerDoeError

CASES = [c for c, _ in cases_and_writers()]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("bad_inputs")
    build(folder)
    return folder


def test_corpus_is_large_and_covers_every_kind():
    kinds = {c.kind for c in CASES}
    assert len(CASES) >= 50 and kinds == {"recording", "spec", "lab", "table"}
    exts = {Path(c.file).suffix for c in CASES if c.kind == "recording"}
    assert {".csv", ".txt", ".lvm", ".mat", ".tdms", ".h5", ".wav", ".uff"} <= exts


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_input_one_line_right_exit_nothing_written(case, corpus, tmp_path, capsys):
    bad = corpus / case.file
    with pytest.raises(case.error) as info:
        case.library(bad)
    assert isinstance(info.value, ShearerDoeError) and "\n" not in str(info.value)
    out = tmp_path / "out"
    argv = [a.format(d=corpus, out=out) for a in case.argv]
    assert main(argv) == case.exit_code
    captured = capsys.readouterr()
    err = captured.err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    assert "Traceback" not in err
    assert (case.needle or str(bad)) in err, err
    assert not out.exists(), f"{case.name} wrote {list(out.rglob('*'))}"
