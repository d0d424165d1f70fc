"""Do the simulated responses converge? Seeded replicates and the halves of one record.

For one setting (the 1:10 model at its defaults unless overridden), three seeds x ``T`` s:
per boot channel the RMS of each replicate, the spread across replicates, the difference of
the two halves of each record, the scatter of the 1-s block RMS and its lag-1 correlation;
plus the mean mesh forces against the haulage resistance of statics (friction + grade + mean
drum loads along x), and the fraction of time each flat boot is off its plate.

    python -m benchmarks.stationarity [--seconds 21] [--seeds 1,2,3] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.layout import BOOTS
from shearer_doe.dynamics.simulate import BOOT_CHANNELS, SimSettings, simulate


def _blocks(x: np.ndarray, fs: float) -> np.ndarray:
    n = int(fs)
    b = x[: (x.size // n) * n].reshape(-1, n)
    return np.sqrt(np.mean((b - x.mean()) ** 2, axis=1))


def measure(params, seeds, seconds: float, discard_s: float = 1.0) -> dict:
    """Per-seed statistics of every boot channel (see the module docstring)."""
    s = SimSettings(duration_s=seconds + discard_s, discard_s=discard_s)
    runs = {}
    for seed in seeds:
        t0 = time.perf_counter()
        r = simulate(params, s, seed=seed)
        c, fs = r.channels, r.fs_hz
        row = {"wall_s": time.perf_counter() - t0}
        for n in BOOT_CHANNELS:
            x = c[n] - c[n].mean()
            h = x.size // 2
            b = _blocks(c[n], fs)
            d = b - b.mean()
            row[n] = {
                "rms": float(np.sqrt(np.mean(x * x))),
                "halves": float(abs(np.std(x[:h]) - np.std(x[h:])) / np.std(x)),
                "block_cv": float(b.std() / b.mean()),
                "lag1": float(np.dot(d[:-1], d[1:]) / np.dot(d, d)),
                "se": r.standard_errors[n],
            }
        haul = sum(-c[f"friction_{b}"].mean() for b in BOOTS)
        row["mesh_mean_n"] = [float(c["mesh_front"].mean()), float(c["mesh_rear"].mean())]
        row["friction_sum_n"] = float(haul)
        row["flat_off"] = [float(np.mean(c[f"normal_{b}"] <= 0)) for b in BOOTS[2:]]
        row["speed_m_s"] = float(c["speed_m_s"].mean())
        runs[seed] = row
    return runs


def summarise(runs: dict) -> list[str]:
    """Printable summary lines."""
    seeds = list(runs)
    halves = [runs[s][n]["halves"] for s in seeds for n in BOOT_CHANNELS]
    cv = [runs[s][n]["block_cv"] for s in seeds for n in BOOT_CHANNELS]
    lag = [runs[s][n]["lag1"] for s in seeds for n in BOOT_CHANNELS]
    spread = []
    lines = []
    for n in BOOT_CHANNELS:
        rms = np.array([runs[s][n]["rms"] for s in seeds])
        spread.append(rms.std(ddof=1) / rms.mean())
        halves_pct = 100 * np.array([runs[s][n]["halves"] for s in seeds])
        lines.append(
            f"  {n:16s} rms {np.array2string(rms, precision=3)}  replicate spread "
            f"{100 * spread[-1]:5.1f} %  halves {np.array2string(halves_pct, precision=1)} %"
        )
    head = [
        f"replicates: spread of the boot RMS across seeds median {100 * np.median(spread):.1f} %"
        f", max {100 * np.max(spread):.1f} %",
        f"halves of one record: median {100 * np.median(halves):.1f} %, max "
        f"{100 * np.max(halves):.1f} %",
        f"1-s block RMS: scatter median {100 * np.median(cv):.1f} %, lag-1 correlation median "
        f"{np.median(lag):.2f}",
    ]
    for s in seeds:
        r = runs[s]
        head.append(
            f"seed {s}: mesh {r['mesh_mean_n'][0]:.0f} / {r['mesh_mean_n'][1]:.0f} N, friction "
            f"{r['friction_sum_n']:.0f} N, flat boots off the plate {r['flat_off']}, speed "
            f"{r['speed_m_s']:.4f} m/s, {r['wall_s']:.1f} s wall"
        )
    return head + lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--full-scale", action="store_true")
    ap.add_argument("--json")
    a = ap.parse_args()
    params = load_parameters({})
    if not a.full_scale:
        from shearer_doe.io.model_files import PROTOTYPE_OVERRIDES

        params = with_overrides(scale_parameters(params)[0], PROTOTYPE_OVERRIDES)
    over = {}
    for kv in a.set:
        k, _, v = kv.partition("=")
        try:
            over[k] = float(v)
        except ValueError:
            over[k] = v
    params = with_overrides(params, over)
    runs = measure(params, [int(s) for s in a.seeds.split(",")], a.seconds)
    for line in summarise(runs):
        print(line)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump({str(k): v for k, v in runs.items()}, fh, indent=1, default=float)


if __name__ == "__main__":
    main()
