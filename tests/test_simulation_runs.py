"""`simulate` and `run` end to end on short runs: recordings, resume, seeds, failures."""

import json
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest

from shearer_doe.cli import main
from shearer_doe.pipeline.simulation_runs import run_seed, simulate_experiment

ROOT = Path(__file__).resolve().parents[1]
THESIS = ROOT / "experiments" / "thesis-l16" / "experiment.toml"


def test_simulate_writes_recordings_and_resumes(tmp_path, capsys):
    out = tmp_path / "sim"
    assert (
        main(
            [
                "simulate",
                str(THESIS),
                "-o",
                str(out),
                "--runs",
                "1,16",
                "--duration-s",
                "1.15",
                "--workers",
                "2",
            ]
        )
        == 0
    )
    first = capsys.readouterr().out
    assert "simulated runs [1, 16]" in first
    path = out / "recordings" / "run16.h5"
    with h5py.File(path, "r") as f:
        names = set(f["channels"])
        assert {"front_guide_x", "rear_flat_z", "normal_front_guide", "mesh_front"} <= names
        assert f["channels"]["front_guide_y"].attrs["fs_hz"] == 2000.0
        assert f["channels"]["front_guide_y"].attrs["unit"] == "m/s^2"
        assert f["channels"]["front_guide_y"].shape == (300,)
        params = json.loads(f.attrs["parameters"])
        assert params["condition"]["swing_deg"] == 4.0  # run 16 is oblique cutting
        assert f.attrs["seed"] == run_seed(20200628, 16)
        # its step diverges within milliseconds at the L16's 62.5 µs: the run reran at half
        # the step, and the recording says so beside the request (which keys the run)
        assert json.loads(f.attrs["settings"])["dt_s"] == 6.25e-5
        assert json.loads(f.attrs["settings_used"])["dt_s"] == 3.125e-5
        assert "dt 31.25 µs" in f.attrs["message"]
        data = f["channels"]["front_guide_y"][()]
    assert np.all(np.isfinite(data)) and np.std(data) > 0
    mtime = path.stat().st_mtime_ns
    assert (
        main(["simulate", str(THESIS), "-o", str(out), "--runs", "1,16", "--duration-s", "1.15"])
        == 0
    )
    assert "unchanged and skipped: [1, 16]" in capsys.readouterr().out
    assert path.stat().st_mtime_ns == mtime  # not redone
    assert not list((out / "recordings").glob(".*.tmp"))


def _assert_same_channel(out_a: Path, out_b: Path, channel: str) -> None:
    """Run 2's recording of ``channel`` is bit for bit the same in both output folders."""
    with (
        h5py.File(out_a / "recordings/run02.h5") as fa,
        h5py.File(out_b / "recordings/run02.h5") as fb,
    ):
        np.testing.assert_array_equal(fa[f"channels/{channel}"][()], fb[f"channels/{channel}"][()])


def test_results_do_not_depend_on_worker_count(tmp_path):
    a = simulate_experiment(
        THESIS, tmp_path / "a", runs=[2], duration_s=1.1, workers=1, progress=False
    )
    b = simulate_experiment(
        THESIS, tmp_path / "b", runs=[2], duration_s=1.1, workers=2, progress=False
    )
    assert a.written == b.written == (2,) and not a.failed and not b.failed
    _assert_same_channel(tmp_path / "a", tmp_path / "b", "rear_guide_z")


def test_bad_runs_option_and_missing_model(tmp_path, capsys):
    assert main(["simulate", str(THESIS), "-o", str(tmp_path / "o"), "--runs", "99"]) == 2
    assert "--runs must be runs of the plan (1..16); got [99]" in capsys.readouterr().err
    exp = tmp_path / "e.toml"
    exp.write_text('name = "x"\n[[factors]]\nname = "A"\nlevels = [1, 2]\n')
    assert main(["simulate", str(exp), "-o", str(tmp_path / "o2")]) == 2
    assert "`model`" in capsys.readouterr().err


@pytest.mark.slow
def test_run_whole_thesis_plan(tmp_path):
    out = tmp_path / "run"
    assert main(["run", str(THESIS), "-o", str(out), "--duration-s", "1.5"]) == 0
    wide = pd.read_csv(out / "responses.csv")
    assert len(wide) == 16 and "rms_front_guide_y" in wide
    assert (out / "analysis" / "index.html").is_file()
    assert (out / "report" / "report.html").is_file() and (out / "experiment.json").is_file()


def _experiment(tmp_path, text: str) -> Path:
    exp = tmp_path / "e.toml"
    exp.write_text(text.replace("MODEL", (ROOT / "model" / "mg500-1130-1to10.toml").as_posix()))
    return exp


SWEEP = """name = "sweep"
array = "full"
seed = 7
replicates = 3
model = "MODEL"
[[factors]]
name = "roll"
levels = [0.0, 4.0]
parameter = "condition.roll_deg"
[simulation]
duration_s = 1.2
discard_s = 1.0
dt_s = 6.25e-5
"""


def test_fixed_simulation_parameters_reach_every_run(tmp_path, capsys):
    """`[simulation.parameters]`: one set of overrides for every run; a wrong key is a
    one-line error and nothing is written."""
    from shearer_doe.pipeline.simulation_runs import run_setups
    from shearer_doe.pipeline.workflow import plan_experiment

    text = SWEEP + '[simulation.parameters]\n"excitation.rear_drum_load_scale" = 0.5\n'
    setups = run_setups(plan_experiment(_experiment(tmp_path, text)))
    assert {s.params["excitation"]["rear_drum_load_scale"] for s in setups} == {0.5}
    assert sorted({s.params["condition"]["roll_deg"] for s in setups}) == [0.0, 4.0]
    bad = _experiment(tmp_path, text.replace("rear_drum_load_scale", "drum_scale"))
    assert main(["simulate", str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "simulation.parameters" in err and "drum_scale" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out" / "recordings").exists()


def test_seeds_under_common_random_numbers_share_a_realisation_per_replicate(tmp_path):
    """Issue #9: replicates are realisations, levels are compared on the same one. Without
    common random numbers every run has its own seed; with them, the runs of one replicate
    share theirs and the replicates differ (so the replicate error is not zero)."""
    from shearer_doe.pipeline.simulation_runs import realisation_seed, run_seed, run_setups
    from shearer_doe.pipeline.workflow import plan_experiment

    own = run_setups(plan_experiment(_experiment(tmp_path, SWEEP)))
    assert len({s.seed for s in own}) == len(own) == 6
    assert {s.seed for s in own} == {run_seed(7, s.run) for s in own}
    crn = SWEEP + "common_random_numbers = true\n"
    shared = run_setups(plan_experiment(_experiment(tmp_path, crn)))
    by_rep = {}
    for s in shared:
        by_rep.setdefault(s.replicate, set()).add(s.seed)
    assert all(len(seeds) == 1 for seeds in by_rep.values())  # levels share
    assert len({next(iter(v)) for v in by_rep.values()}) == 3  # replicates differ
    assert by_rep[2] == {realisation_seed(7, 2)}
    # and the simulations differ between replicates, agree between runs of one realisation
    from shearer_doe.dynamics import load_parameters, simulate

    a, b = (
        next(s for s in shared if s.replicate == r and s.params["condition"]["roll_deg"] == 0)
        for r in (1, 2)
    )
    ra = simulate(load_parameters(a.params), a.settings, seed=a.seed)
    rb = simulate(load_parameters(b.params), b.settings, seed=b.seed)
    assert not np.array_equal(ra.channels["front_guide_y"], rb.channels["front_guide_y"])


def test_a_failed_run_exits_1_and_keeps_the_others(tmp_path, capsys):
    """A run that fails (here: ten times the Cauchy-scaled cutting loads roll the 1:10 body past
    the small-angle limit the spec sets) is listed, the good runs are written, and the command
    exits 1 (not 0, not 2)."""
    text = SWEEP.replace("replicates = 3", "replicates = 1").replace(
        "discard_s = 1.0", "discard_s = 1.0\nmax_rotation_rad = 0.005"
    ) + (
        '[simulation.parameters]\n"excitation.source" = "drums"\n'
        '"excitation.rear_drum_load_scale" = 0.0\n'
    )
    text = text.replace(
        'levels = [0.0, 4.0]\nparameter = "condition.roll_deg"',
        'levels = [0.0, 10.0]\nparameter = "excitation.front_drum_load_scale"',
    )
    exp = _experiment(tmp_path, text)
    out = tmp_path / "o"
    assert main(["simulate", str(exp), "-o", str(out), "--workers", "1"]) == 1
    captured = capsys.readouterr()
    assert "run 2 failed" in captured.out and "1 run(s) failed: [2]" in captured.err
    assert "tipping" in captured.out + captured.err  # the reason, not a divergence
    assert (out / "recordings" / "run01.h5").is_file()
    assert not (out / "recordings" / "run02.h5").exists()


def test_run_writes_its_analysis_pages_in_the_language_asked(tmp_path):
    """`run --lang zh` (what `make demo` runs): the analysis pages of the simulated experiment
    are Chinese — headings, table headers, title — as `analyze --lang zh` writes them, not
    English with a Chinese report beside them."""
    exp = _experiment(tmp_path, SWEEP.replace("replicates = 3", "replicates = 2"))
    out = tmp_path / "zh"
    assert main(["run", str(exp), "-o", str(out), "--lang", "zh", "--no-report", "-q"]) == 0
    page = (out / "analysis" / "index.html").read_text(encoding="utf-8")
    assert 'lang="zh' in page and "仿真：sweep" in page
    assert "极差" in page and "Range R" not in page
    assert main(["run", str(exp), "-o", str(tmp_path / "en"), "--no-report", "-q"]) == 0
    english = (tmp_path / "en" / "analysis" / "index.html").read_text(encoding="utf-8")
    assert "Simulated sweep" in english and "极差" not in english
