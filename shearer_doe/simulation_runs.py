"""Running an experiment's plan on the model: one HDF5 recording per run, in parallel, resumable.

Each run's inputs (its parameters after the overrides, the simulation settings, its seed and
the package version) are hashed; a rerun skips every run whose recording carries the same hash,
so an interrupted plan resumes where it stopped. Seeds are derived from the experiment seed and
the run number only, so results do not depend on worker count or order. Recordings are written
atomically (temporary file, then rename).
"""

from __future__ import annotations

import hashlib
import json
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shearer_doe import __version__
from shearer_doe.design.plan import Plan, make_plan
from shearer_doe.dynamics.params import with_overrides
from shearer_doe.dynamics.simulate import SimSettings, simulate
from shearer_doe.errors import ConfigError, InvalidParameterError, SimulationError
from shearer_doe.io.config import load_experiment
from shearer_doe.io.model_files import read_parameters
from shearer_doe.io.tables import atomic_path

__all__ = ["RunJob", "run_seed", "simulate_experiment", "simulation_settings"]

SIM_KEYS = (
    "duration_s",
    "discard_s",
    "fs_out_hz",
    "method",
    "dt_s",
    "rtol",
    "atol",
    "max_step_s",
    "oversample",
    "preload",
    "max_rotation_rad",
)


def run_seed(experiment_seed: int, run: int) -> int:
    """Seed of one run, from the experiment seed and the run number only."""
    return int(np.random.SeedSequence([experiment_seed, run]).generate_state(1)[0])


def simulation_settings(spec, *, duration_s: float | None = None) -> SimSettings:
    """The ``[simulation]`` table as :class:`SimSettings` (unknown keys are errors)."""
    raw = dict(spec.simulation)
    raw.pop("common_random_numbers", None)
    raw.pop("parameters", None)
    unknown = sorted(set(raw) - set(SIM_KEYS))
    if unknown:
        raise ConfigError(
            f"{spec.source}: unknown key `simulation.{unknown[0]}`; allowed keys "
            f"are {', '.join(SIM_KEYS)}."
        )
    if duration_s is not None:
        raw["duration_s"] = duration_s
    try:
        return SimSettings(**raw)
    except (TypeError, InvalidParameterError) as exc:
        raise ConfigError(f"{spec.source}: `simulation`: {exc}") from None


@dataclass(frozen=True)
class RunJob:
    """Everything one worker needs for one run (picklable)."""

    run: int
    params: dict
    settings: dict
    seed: int
    path: str
    input_sha256: str


def _hash(params: dict, settings: dict, seed: int) -> str:
    blob = json.dumps(
        {"params": params, "settings": settings, "seed": seed, "version": __version__},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


def _done(path: Path, digest: str) -> bool:
    import h5py

    if not path.is_file():
        return False
    try:
        with h5py.File(path, "r") as f:
            return f.attrs.get("input_sha256", "") == digest
    except OSError:
        return False


def _execute(job: RunJob) -> tuple[int, str]:
    """Worker: simulate one run and write its recording atomically.

    Returns ``(run, path)``, or ``(run, "failed: <reason>")`` when the solver fails (the run
    is reported, the others go on).
    """
    import h5py

    from shearer_doe.dynamics.params import load_parameters

    try:
        result = simulate(load_parameters(job.params), SimSettings(**job.settings), seed=job.seed)
    except SimulationError as exc:
        return job.run, f"failed: {exc}"
    path = Path(job.path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        g = f.create_group("channels")
        for name, data in result.channels.items():
            d = g.create_dataset(name, data=np.asarray(data, dtype=np.float64))
            d.attrs["fs_hz"] = result.fs_hz
            d.attrs["unit"] = (
                "m/s^2"
                if name[-2:] in ("_x", "_y", "_z")
                else "m/s"
                if name == "speed_m_s"
                else "-"
                if name.startswith("stick_")
                else "rad"
                if name.endswith("_rad")
                else "N"
            )
        f.attrs.update(
            {
                "fs_hz": result.fs_hz,
                "run": job.run,
                "seed": job.seed,
                "input_sha256": job.input_sha256,
                "status": result.status,
                "message": result.message,
                "n_rhs_evals": result.n_rhs_evals,
                "parameters": json.dumps(job.params, sort_keys=True),
                "settings": json.dumps(job.settings, sort_keys=True),
                "versions": json.dumps(_versions(), sort_keys=True),
            }
        )
    return job.run, str(path)


def _versions() -> dict:
    import numba
    import scipy

    return {
        "shearer_doe": __version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
    }


def _jobs(plan: Plan, path: str | Path, outdir: Path, runs, duration_s) -> list[RunJob]:
    spec = plan.spec
    if not spec.model:
        raise ConfigError(f"{path}: `model` must name a parameter file for simulation.")
    base = read_parameters(spec.model)
    fixed = spec.simulation.get("parameters", {})
    if not isinstance(fixed, dict):
        raise ConfigError(
            f"{path}: `simulation.parameters` must be a table of parameter overrides; "
            f"got {fixed!r}."
        )
    flat = {}
    for key, value in fixed.items():  # "section.key" = v, or section = { key = v }
        if isinstance(value, dict):
            flat.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            flat[key] = value
    try:  # the same overrides for every run (e.g. how the lab excites the prototype)
        base = with_overrides(base, flat)
    except InvalidParameterError as exc:
        raise ConfigError(f"{path}: `simulation.parameters`: {exc}") from None
    settings = simulation_settings(spec, duration_s=duration_s).to_dict()
    wanted = list(plan.table["run"]) if runs is None else list(runs)
    unknown = sorted(set(wanted) - set(plan.table["run"]))
    if unknown:
        raise ConfigError(f"--runs must be runs of the plan (1..{len(plan.table)}); got {unknown}.")
    jobs = []
    for run in wanted:
        try:
            params = with_overrides(base, plan.settings(int(run)))
        except InvalidParameterError as exc:
            raise ConfigError(f"{path}: run {run}: {exc}") from None
        tree = {sec: dict(v) for sec, v in params.items()}
        # one-factor sweeps compare levels on the same excitation realisation when asked to
        common = bool(spec.simulation.get("common_random_numbers", False))
        seed = run_seed(spec.seed, 0 if common else int(run))
        jobs.append(
            RunJob(
                int(run),
                tree,
                settings,
                seed,
                str(outdir / "recordings" / f"run{int(run):02d}.h5"),
                _hash(tree, settings, seed),
            )
        )
    return jobs


def simulate_experiment(
    path: str | Path,
    outdir: str | Path,
    *,
    runs=None,
    duration_s: float | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> dict:
    """Simulate the plan's runs into ``outdir/recordings/run<NN>.h5``.

    Returns
    -------
    dict
        ``plan``, ``written`` (runs simulated now), ``skipped`` (unchanged, already done).
    """
    spec = load_experiment(path)
    plan = make_plan(spec)
    outdir = Path(outdir)
    jobs = _jobs(plan, path, outdir, runs, duration_s)
    todo = [j for j in jobs if not _done(Path(j.path), j.input_sha256)]
    skipped = [j.run for j in jobs if j not in todo]
    (outdir / "recordings").mkdir(parents=True, exist_ok=True)
    results = _dispatch(todo, workers, scheduler, progress)
    failed = {run: msg[len("failed: ") :] for run, msg in results if msg.startswith("failed: ")}
    written = sorted(run for run, msg in results if run not in failed)
    return {"plan": plan, "written": written, "skipped": skipped, "failed": failed}


def _dispatch(todo: list[RunJob], workers, scheduler, progress) -> list[tuple[int, str]]:
    from tqdm import tqdm

    if not todo:
        return []
    bar = tqdm(total=len(todo), desc="simulate", unit="run", disable=not progress or None)
    done: list[tuple[int, str]] = []
    if scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise ConfigError(
                "--scheduler needs the cluster extra: pip install 'shearer-doe[cluster]'."
            ) from None
        with Client(scheduler) as client:
            for fut in client.map(_execute, todo):
                done.append(fut.result())
                bar.update()
    elif (workers or os.cpu_count() or 1) == 1:
        for job in todo:
            done.append(_execute(job))
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count()) as pool:
            for fut in as_completed([pool.submit(_execute, j) for j in todo]):
                done.append(fut.result())
                bar.update()
    bar.close()
    return done
