"""The thesis's claims 5-14 (model.md §4.3) on the full-scale model, as measured.

The sweeps are ``experiments/{pitch,roll,swing}-sweep``: full factorials of one angle on the
MG500/1130 (where the thesis made them), five seeded replicates under common random numbers,
60 s records. Each claim is classified by ``shearer_doe.analysis.claims`` from the replicates'
relative slopes and their 95 % intervals. The expected classification is the one measured and
quoted in the README's claims table; a change of the model that moves a claim fails here, so the
table cannot silently go stale. Strict: no xfail.

The 75 runs take about 11 min on two cores (measured 2026-12-24); they are resumable and kept in
``$SHEARER_DOE_SWEEPS`` (default ``.cache/claims-sweeps``), so a rerun after an unrelated change
reuses them (the run key covers the parameters, the settings and the model code).
"""

import os
from pathlib import Path

import pytest

from benchmarks.claims import sweep_tables
from shearer_doe.analysis.claims import classify_claims

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow

MEASURED = {  # 2026-12-24 (part 3's loads, weighted slopes, TOST): five replicates each
    5: "contradicted",
    6: "contradicted",
    7: "unresolved",
    8: "reproduced",
    9: "contradicted",
    10: "contradicted",
    11: "contradicted",
    12: "contradicted",
    13: "unresolved",
    14: "contradicted",
}


@pytest.fixture(scope="module")
def classification():
    out = Path(os.environ.get("SHEARER_DOE_SWEEPS", ROOT / ".cache" / "claims-sweeps"))
    table = classify_claims(sweep_tables(out, workers=2))
    return table.groupby("claim")["classification"].first().to_dict()


@pytest.mark.parametrize("claim", sorted(MEASURED))
def test_claim_classification_is_the_measured_one(classification, claim):
    assert classification[claim] == MEASURED[claim]
