"""The HTML report opened in a real browser (headless Chromium), when one is installed."""

import shutil
import subprocess
from pathlib import Path

import pytest

from shearer_doe.cli import main

REF = Path(__file__).resolve().parent / "reference"
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(BROWSER is None, reason="no chromium on PATH (apt install chromium)")
def test_report_renders_in_chromium(tmp_path):
    out = tmp_path / "rep"
    assert (
        main(
            [
                "analyze",
                str(REF / "porosity_yang_elhaik.csv"),
                "--columns",
                "A,B,AB,D,E,BD,G",
                "--replicates",
                "y1,y2",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    url = (out / "index.html").as_uri()
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"]
    dom = subprocess.run(
        [BROWSER, *flags, "--dump-dom", url],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    assert dom.count("<table") >= 3 and "<img" in dom and "anova" in dom
    shot = tmp_path / "shot.png"
    subprocess.run(
        [BROWSER, *flags, f"--screenshot={shot}", "--window-size=1200,2000", url],
        capture_output=True,
        timeout=120,
        check=True,
    )
    assert shot.read_bytes()[:4] == b"\x89PNG" and shot.stat().st_size > 10_000
