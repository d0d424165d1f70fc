"""A small lab-format example dataset, so the whole lab path can be run and tested.

**The signals are a documented synthetic stand-in, not the walking-unit model** (issue #4 is
not built yet): per boot and axis, broadband noise plus pin-passing impacts (a decaying
180 Hz burst at the pin-mesh rate) plus drum pick-passing tones, with amplitudes that follow
the run's parameter overrides in the direction of the thesis's claims (model.md §4.3): pitch
raises the front boots' y, roll raises the flat boots' y and lowers the guides' y, swing raises
the front boots' x and y, haulage speed raises everything, coal powder lowers the friction
excitation. When the model lands, :func:`boot_signals` is the one function to replace.

The recordings are written as an acquisition system would: volts through a sensitivity in
mV/g, with a DC bias and ADC noise, in TDMS, UFF 58 or CSV, together with an
``experiment.toml`` whose ``[lab]`` table maps every channel.
"""

from __future__ import annotations

import gc
import re
import warnings
from pathlib import Path

import numpy as np

from shearer_doe.design.plan import make_plan
from shearer_doe.io.config import load_experiment
from shearer_doe.io.tables import atomic_path
from shearer_doe.signals.recording import STANDARD_GRAVITY_M_S2

__all__ = ["FORMATS", "boot_signals", "write_example_dataset"]

FORMATS = ("tdms", "uff", "csv")
_BOOTS = ("front_guide", "rear_guide", "front_flat", "rear_flat")
SENSITIVITY_MV_PER_G = 100.0
PIN_PITCH_M = 0.0147  # 1:10 prototype of a 147 mm pin pitch [E]


def _gain(overrides: dict, boot: str, axis: str) -> float:
    pitch = overrides.get("condition.pitch_deg", 0.0)
    roll = overrides.get("condition.roll_deg", 0.0)
    swing = overrides.get("condition.swing_deg", 0.0)
    front, guide = boot.startswith("front"), boot.endswith("guide")
    g = 1.0
    if axis == "y":
        g *= 1 + (0.08 * pitch if front else 0.02 * pitch)
        g *= 1 + (0.06 * roll if not guide else -0.04 * roll)
        g *= 1 + (0.05 * swing if front else -0.03 * swing)
    if axis == "x" and front:
        g *= 1 + 0.04 * swing
    return g


def boot_signals(
    overrides: dict, *, fs_hz: float, duration_s: float, rng: np.random.Generator
) -> dict[str, np.ndarray]:
    """Twelve synthetic acceleration channels (m/s²) named ``<boot>_<axis>`` for one run."""
    n = round(fs_hz * duration_s)
    t = np.arange(n) / fs_hz
    speed = overrides.get("operation.haulage_speed_m_min", 4.0)
    powder = overrides.get("three_body.powder_fraction", 0.0)
    moisture = overrides.get("three_body.moisture", 0.0)
    friction = (1 - 0.35 * powder) * (1 + 2.0 * moisture)
    mesh_hz = speed / 60 / PIN_PITCH_M
    impacts = np.zeros(n)
    for t_k in np.arange(rng.uniform(0, 1 / mesh_hz), duration_s, 1 / mesh_hz):
        k = int(t_k * fs_hz)
        m = min(n - k, int(0.05 * fs_hz))
        tau = t[:m]
        impacts[k : k + m] += np.exp(-tau / 0.008) * np.sin(2 * np.pi * 180 * tau)
    out = {}
    for boot in _BOOTS:
        drum = overrides.get(f"excitation.{boot.split('_')[0]}_drum_load_scale", 0.0)
        for axis in "xyz":
            amp = 0.05 * (speed / 4) ** 0.7 * friction * _gain(overrides, boot, axis)
            tone = 0.8 * drum * amp * np.sin(2 * np.pi * 35 * t + rng.uniform(0, 2 * np.pi))
            out[f"{boot}_{axis}"] = amp * rng.normal(size=n) + 3 * amp * impacts + tone
    return out


def _volts(a_m_s2: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    v = a_m_s2 / STANDARD_GRAVITY_M_S2 * SENSITIVITY_MV_PER_G / 1000
    return v + rng.normal(0.0025, 1e-5) + rng.normal(0, 2e-5, v.size)  # bias + ADC noise


def _write_tdms(path: Path, chans: dict[str, np.ndarray], fs_hz: float) -> None:
    from nptdms import ChannelObject, TdmsWriter

    with atomic_path(path) as tmp, TdmsWriter(str(tmp)) as w:
        w.write_segment(
            [
                ChannelObject(
                    "Dev1",
                    name,
                    data,
                    properties={
                        "wf_increment": 1.0 / fs_hz,
                        "wf_start_offset": 0.0,
                        "unit_string": "Volts",
                    },
                )
                for name, data in chans.items()
            ]
        )


def _write_uff(path: Path, chans: dict[str, np.ndarray], fs_hz: float) -> None:
    import pyuff

    sets = []
    for k, (name, data) in enumerate(chans.items()):
        sets.append(
            pyuff.prepare_58(
                binary=1,
                func_type=1,
                rsp_node=k // 3 + 1,
                rsp_dir="xyz".index(name[-1].lower()) + 1,
                ref_node=0,
                ref_dir=0,
                id1=name,
                data=data,
                x=np.arange(data.size) / fs_hz,
                abscissa_spacing=1,
                abscissa_min=0.0,
                abscissa_inc=1.0 / fs_hz,
                abscissa_spec_data_type=17,
                abscissa_axis_units_lab="s",
                ordinate_spec_data_type=0,
                ordinate_axis_units_lab="V",
                orddenom_spec_data_type=0,
                orddenom_axis_units_lab="",
                z_axis_spec_data_type=0,
                z_axis_axis_units_lab="",
            )
        )
    with atomic_path(path) as tmp, warnings.catch_warnings():
        # pyuff 2.5 leaves its append handle to the garbage collector: close it here
        warnings.simplefilter("ignore", ResourceWarning)
        tmp.unlink()
        pyuff.UFF(str(tmp)).write_sets(sets, mode="add")
        gc.collect()


def _write_csv(path: Path, chans: dict[str, np.ndarray], fs_hz: float) -> None:
    names = list(chans)
    table = np.column_stack([chans[n] for n in names])
    with atomic_path(path) as tmp:
        with tmp.open("w", encoding="utf-8") as fh:
            fh.write(f"# sampling rate: {fs_hz:g} Hz\n# unit: V\n")
            fh.write(",".join(names) + "\n")
            np.savetxt(fh, table, delimiter=",", fmt="%.7e")


_WRITERS = {"tdms": _write_tdms, "uff": _write_uff, "csv": _write_csv}


def _file_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "", name.title())


def _lab_toml(fmt: str, fs_hz: float, discard_s: float = 0.5) -> str:
    lines = [
        "[lab]",
        'folder = "lab"',
        f'pattern = "run{{run:02d}}.{fmt}"',
        "",
        "[lab.processing]",
        f"discard_s = {discard_s}",
        'window = "running-rms"',
        "tolerance = 0.25",
        "min_duration_s = 1.0",
        "highpass_hz = 2.0",
        "",
    ]
    for boot in _BOOTS:
        for axis in "xyz":
            name = f"{boot}_{axis}"
            lines += [
                "[[lab.channels]]",
                f'channel = "{_file_name(name)}"',
                f'boot = "{boot}"',
                f'axis = "+{axis}"',
                f"sensitivity_mv_per_g = {SENSITIVITY_MV_PER_G}",
                "",
            ]
    return "\n".join(lines)


def _without_lab(text: str) -> str:
    out, skipping = [], False
    for line in text.splitlines():
        head = re.match(r"^\s*\[\[?\s*([A-Za-z_.]+)", line)
        if head:
            skipping = head.group(1) == "lab" or head.group(1).startswith("lab.")
        if not skipping:
            out.append(line)
    return "\n".join(out).rstrip() + "\n"


def _simulated(plan, fs_hz: float, duration_s: float, seed: int | None) -> dict[int, dict]:
    """The 12 boot accelerations of every run simulated on the model (m/s²), through the same
    run set-up as ``simulate`` (:func:`~shearer_doe.simulation_runs.run_setups`)."""
    from dataclasses import replace

    from shearer_doe.dynamics.params import load_parameters
    from shearer_doe.dynamics.simulate import simulate
    from shearer_doe.simulation_runs import run_setups, simulation_settings

    base = simulation_settings(plan.spec)
    settings = replace(base, fs_out_hz=fs_hz, duration_s=base.discard_s + duration_s)
    out = {}
    for r in run_setups(plan, settings=settings, seed=seed):
        result = simulate(load_parameters(r.params), r.settings, seed=r.seed)
        out[r.run] = {f"{b}_{a}": result.channels[f"{b}_{a}"] for b in _BOOTS for a in "xyz"}
    return out


def write_example_dataset(
    experiment: str | Path,
    outdir: str | Path,
    *,
    fmt: str = "tdms",
    fs_hz: float = 2000.0,
    duration_s: float = 6.0,
    source: str = "synthetic",
    seed: int | None = None,
) -> Path:
    """Write ``outdir/experiment.toml`` and ``outdir/lab/run<NN>.<fmt>`` for every plan run.

    ``source="synthetic"`` uses :func:`boot_signals`; ``source="simulation"`` runs every plan
    row on the walking-unit model (its ``[simulation]`` settings, ``duration_s`` of output after
    the discarded start-up, output rate ``fs_hz``) and writes its boot accelerations as the lab
    would record them; ``seed`` replaces the experiment's seed for those runs (another
    realisation of the same plan: what a lab repeating the simulated runs would see).

    Returns
    -------
    Path
        The new experiment file (its model path is made absolute).
    """
    if fmt not in FORMATS:
        from shearer_doe.errors import ConfigError

        raise ConfigError(f"`--format` must be one of {list(FORMATS)}; got {fmt!r}.")
    experiment, outdir = Path(experiment), Path(outdir)
    spec = load_experiment(experiment)
    plan = make_plan(spec)
    lab = outdir / "lab"
    lab.mkdir(parents=True, exist_ok=True)
    if source not in ("synthetic", "simulation"):
        from shearer_doe.errors import ConfigError

        raise ConfigError(f"`--source` must be synthetic or simulation; got {source!r}.")
    simulated = _simulated(plan, fs_hz, duration_s, seed) if source == "simulation" else {}
    for _, row in plan.table.iterrows():
        run = int(row["run"])
        rng = np.random.default_rng(np.random.SeedSequence([spec.seed, run]))
        if source == "synthetic":
            acc = boot_signals(plan.settings(run), fs_hz=fs_hz, duration_s=duration_s, rng=rng)
        else:
            acc = simulated[run]
        volts = {_file_name(k): _volts(v, rng) for k, v in acc.items()}
        _WRITERS[fmt](lab / f"run{run:02d}.{fmt}", volts, fs_hz)
    text = _without_lab(experiment.read_text(encoding="utf-8"))
    if spec.model:
        text = re.sub(r"(?m)^model\s*=.*$", f'model = "{Path(spec.model).as_posix()}"', text)
    target = outdir / "experiment.toml"
    with atomic_path(target) as tmp:
        # simulated recordings already start after the model's start-up transient
        discard = 0.0 if source == "simulation" else 0.5
        tmp.write_text(text + "\n" + _lab_toml(fmt, fs_hz, discard), encoding="utf-8")
    return target
