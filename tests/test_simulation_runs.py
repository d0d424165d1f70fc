"""`simulate` and `run` end to end on short runs: recordings, resume, seeds, failures."""

import json
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest

from shearer_doe.cli import main
from shearer_doe.simulation_runs import run_seed, simulate_experiment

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
                "1,13",
                "--duration-s",
                "1.15",
                "--workers",
                "2",
            ]
        )
        == 0
    )
    first = capsys.readouterr().out
    assert "simulated runs [1, 13]" in first
    path = out / "recordings" / "run13.h5"
    with h5py.File(path, "r") as f:
        names = set(f["channels"])
        assert {"front_guide_x", "rear_flat_z", "normal_front_guide", "mesh_front"} <= names
        assert f["channels"]["front_guide_y"].attrs["fs_hz"] == 2000.0
        assert f["channels"]["front_guide_y"].attrs["unit"] == "m/s^2"
        assert f["channels"]["front_guide_y"].shape == (300,)
        params = json.loads(f.attrs["parameters"])
        assert params["condition"]["swing_deg"] == 4.0  # run 13 is oblique cutting
        assert f.attrs["seed"] == run_seed(20200628, 13)
        data = f["channels"]["front_guide_y"][()]
    assert np.all(np.isfinite(data)) and np.std(data) > 0
    mtime = path.stat().st_mtime_ns
    assert (
        main(["simulate", str(THESIS), "-o", str(out), "--runs", "1,13", "--duration-s", "1.15"])
        == 0
    )
    assert "unchanged and skipped: [1, 13]" in capsys.readouterr().out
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
    assert a["written"] == b["written"] == [2]
    _assert_same_channel(tmp_path / "a", tmp_path / "b", "rear_guide_z")


def test_bad_runs_option_and_missing_model(tmp_path, capsys):
    assert main(["simulate", str(THESIS), "-o", str(tmp_path / "o"), "--runs", "99"]) == 2
    assert "--runs" in capsys.readouterr().err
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


def test_dask_scheduler_gives_the_same_recordings(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        assert (
            main(
                [
                    "simulate",
                    str(THESIS),
                    "-o",
                    str(tmp_path / "d"),
                    "--runs",
                    "2",
                    "--duration-s",
                    "1.1",
                    "--scheduler",
                    cluster.scheduler_address,
                ]
            )
            == 0
        )
    simulate_experiment(THESIS, tmp_path / "p", runs=[2], duration_s=1.1, workers=1, progress=False)
    _assert_same_channel(tmp_path / "d", tmp_path / "p", "front_flat_z")


def test_fixed_simulation_parameters_reach_every_run(tmp_path, capsys):
    """`[simulation.parameters]`: one set of overrides for every run (the sweeps excite the
    prototype with drum loads scaled like its weight); a wrong key is a one-line error."""
    from shearer_doe.simulation_runs import _jobs
    from shearer_doe.workflow import plan_experiment

    exp = ROOT / "experiments" / "pitch-sweep" / "experiment.toml"
    jobs = _jobs(plan_experiment(exp), exp, tmp_path, None, None)
    assert {j.params["excitation"]["front_drum_load_scale"] for j in jobs} == {0.1}
    assert sorted(j.params["condition"]["pitch_deg"] for j in jobs) == [0, 3, 6, 9, 12]
    bad = tmp_path / "bad.toml"
    text = exp.read_text().replace("excitation.front_drum_load_scale", "excitation.drum_scale")
    bad.write_text(text.replace('"../../model/', f'"{ROOT}/model/'))
    assert main(["simulate", str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "simulation.parameters" in err and "drum_scale" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out" / "recordings").exists()
