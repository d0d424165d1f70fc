"""The command line: plan and arrays end to end, and every user-error case of issue #2."""

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from openpyxl import load_workbook

from shearer_doe.cli import main

ROOT = Path(__file__).resolve().parents[1]
THESIS = ROOT / "experiments" / "thesis-l16" / "experiment.toml"

GOOD = """
name = "t"
array = "auto"
seed = 3

[[factors]]
name = "A"
levels = [1, 2, 3]

[[factors]]
name = "B"
levels = ["x", "y", "z"]
"""


def _write(tmp_path, text):
    p = tmp_path / "experiment.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_plan_thesis_writes_csv_and_xlsx(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", str(THESIS), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "L16(4^5)" in printed and "e1" in printed
    plan = pd.read_csv(out / "plan.csv")
    assert {"run", "order", "replicate", "condition", "excitation", "friction", "speed"} <= set(
        plan.columns
    )
    assert len(plan) == 16
    assert set(plan["condition"]) == {"normal", "pitching", "rolling", "oblique"}
    assert set(plan["friction"]) == {"dry", "fine", "coarse", "wet"}
    assert sorted(plan["speed"].unique()) == [2, 4, 6, 8]
    wb = load_workbook(out / "plan.xlsx")
    assert wb.sheetnames == ["Run sheet", "Plan", "Assignment", "Levels"]
    ws = wb["Run sheet"]
    header = [c.value for c in ws[7]]
    assert header[:3] == ["order", "run", "replicate"] and "notes" in header
    orders = [ws.cell(row=r, column=1).value for r in range(8, 24)]
    assert orders == list(range(1, 17))
    assert not list(out.glob(".*.tmp"))


def test_arrays_json_lists_catalogue(capsys):
    assert main(["arrays", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    names = {a["name"]: a for a in data["arrays"]}
    assert names["L16(4^5)"]["runs"] == 16 and names["L16(4^5)"]["regular"]
    assert names["L12(2^11)"]["strength"] == 2 and not names["L12(2^11)"]["regular"]


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("name = 't'\n[[factors]\nname='A'", "TOML syntax error"),
        ("colour = 1\n" + GOOD, "unknown key `colour`; allowed keys are name"),
        (GOOD + "\n[[factors]]\nname = 'C'\nlevels = [1, 2]\nlevel = 3\n", "factors[2].level"),
        (GOOD.replace("levels = [1, 2, 3]", "levels = [1]"), "at least 2 levels"),
        (GOOD.replace('name = "B"', 'name = "A"'), "unique"),
        (GOOD.replace('array = "auto"', 'array = "L4(2^3)"'), "do not fit array L4(2^3)"),
        (GOOD.replace('array = "auto"', 'array = "L7"'), "`array` must be"),
        (GOOD.replace("seed = 3", "seed = -1"), "seed"),
        (GOOD.replace("levels = [1, 2, 3]", "levels = [1, 'a']"), "all numbers or all labels"),
        (
            'model = "m.toml"\n'
            + GOOD.replace("levels = [1, 2, 3]", 'levels = [1, 2, 3]\nparameter = "boot.size_m"'),
            "not a model parameter",
        ),
    ],
)
def test_user_errors_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, text, needle):
    spec = _write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["plan", str(spec), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert str(spec) in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


def test_missing_file_exits_2(tmp_path, capsys):
    assert main(["plan", str(tmp_path / "none.toml"), "-o", str(tmp_path / "o")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_console_script_help_and_error_without_traceback(tmp_path):
    exe = Path(sys.executable).with_name("shearer-doe")
    commands = ["plan", "arrays", "analyze", "inspect", "metrics", "ingest", "example-dataset"]
    for cmd in (["--help"], *[[c, "--help"] for c in commands]):
        done = subprocess.run([exe, *cmd], capture_output=True, text=True, check=False)
        assert done.returncode == 0 and "usage" in done.stdout
    done = subprocess.run(
        [sys.executable, "-m", "shearer_doe", "plan", str(tmp_path / "x.toml")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr.startswith("error: ") and "Traceback" not in done.stderr
