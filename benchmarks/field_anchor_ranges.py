"""The field anchor across the documented ranges of what sets the body bounce (issue #25).

At the field case (full scale, normal cutting, both drums, 4 m/min) nearly all of the body's
vertical response lies at the pick passing (~21 Hz), on the body bounce mode. The bounce rests
on [E] values with documented ranges (``../shared/docs/model.md`` §2.5, §3): the boot-body
connection stiffness k_conn 1e8-1e9 N/m (default 5e8) and the connection damping, as the ratio
it gives the bounce, 0.02-0.05 (§3's structural modal damping; default 0.03); the boots'
vertical contact stiffness (1e8-1e9 N/m, in series) is not varied. This study runs the field
case (3 seeds x 30 s, as :func:`benchmarks.claims.field_anchor`) at each end of those two
ranges, one at a time and both together, and prints the bounce frequency (closed form,
:func:`~shearer_doe.dynamics.system.body_bounce`) with the body's vertical RMS against the
171.83 mm/s² of the 2016 field test. It tunes nothing: it says which documented value, if any,
would bring the model to the field. Three more variants say what carries the response: the
picks per drum [E] at 48 (the pick line at 24 Hz, off the bounce), the drum-level fluctuation's
process of second order (its spectrum falls as f^-4, not f^-2, at the bounce), and both. The
rear flat boot's lowest force is that of the recorded
(anti-alias filtered, 200 Hz) channel: at a lift-off its samples can ring a little below zero,
though the contact force itself is never tensile (``tests/dynamics/test_system.py`` checks it
at every integrator step).

    python -m benchmarks.field_anchor_ranges [--seconds 30] [--workers 2]
"""

from __future__ import annotations

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from benchmarks.claims import FIELD_BODY_RMS_M_S2, field_case_settings, t_half_width
from shearer_doe.dynamics import simulate, with_overrides
from shearer_doe.dynamics.layout import V0
from shearer_doe.dynamics.system import body_bounce
from shearer_doe.io.model_files import read_parameters

ROOT = Path(__file__).resolve().parents[1]
FIELD_MM_S2 = 1000 * FIELD_BODY_RMS_M_S2  # the 2016 field test (model.md §1.4) [G]
VARIANTS = {
    "defaults (k_conn 5e8 N/m, zeta 0.03)": {},
    "k_conn 1e8 N/m (range's low end)": {"boot.connection_stiffness_n_per_m": 1e8},
    "k_conn 1e9 N/m (range's high end)": {"boot.connection_stiffness_n_per_m": 1e9},
    "zeta 0.05 (range's high end)": {"boot.connection_damping_ratio": 0.05},
    "zeta 0.02 (range's low end)": {"boot.connection_damping_ratio": 0.02},
    "k_conn 1e8 N/m and zeta 0.05": {
        "boot.connection_stiffness_n_per_m": 1e8,
        "boot.connection_damping_ratio": 0.05,
    },
    "k_conn 1e9 N/m and zeta 0.05": {
        "boot.connection_stiffness_n_per_m": 1e9,
        "boot.connection_damping_ratio": 0.05,
    },
    # what carries the response (the review of 2026-12-24): the pick line against the bounce,
    # and the drum-level fluctuation's f^-2 tail at the bounce
    "48 picks (pick line at 24 Hz)": {"excitation.picks": 48.0},
    "second-order fluctuation": {"excitation.fluctuation_order": 2},
    "48 picks, second-order fluctuation": {
        "excitation.picks": 48.0,
        "excitation.fluctuation_order": 2,
    },
}


def _one(args: tuple[dict, int, float]) -> tuple[float, float]:
    overrides, seed, seconds = args
    params = with_overrides(read_parameters(ROOT / "model" / "mg500-1130.toml"), overrides)
    c = simulate(params, field_case_settings(seconds), seed=seed).channels
    return float(c["body_y"].std()), float(np.min(c["normal_rear_flat"]))


def body_modes(params) -> dict[str, tuple[float, float]]:
    """Bounce and pitch of the body at the field case's operating point: (Hz, damping ratio).

    The eigenvalues of the compiled right-hand side's Jacobian at the steady operating point
    (straight rail, the loads at their mean); a mode is the body's bounce or pitch when that
    coordinate's velocity dominates its eigenvector among the body's.
    """
    from shearer_doe.dynamics.jacobian import jacobians
    from shearer_doe.dynamics.linear import operating_point
    from shearer_doe.dynamics.system import build_model

    quiet = {
        "excitation.fluctuation": 0.0,
        "excitation.coal_strength_cov": 0.0,
        "excitation.joint_angle_vertical_deg": 0.0,
        "excitation.joint_angle_lateral_deg": 0.0,
        "mesh.pitch_error_m": 0.0,
    }
    model = build_model(with_overrides(params, quiet), duration_s=3.0, seed=1)
    y = operating_point(model, 1.5)
    w, v = np.linalg.eig(jacobians(model.kernel, y, 1.5)[0])
    body_v = V0 + np.arange(6)  # the body's velocities
    out: dict[str, tuple[float, float]] = {}
    for k in np.argsort(np.abs(w)):
        lam = w[k]
        f_hz = abs(lam) / (2 * math.pi)
        if lam.imag <= 0 or not 5.0 < f_hz < 80.0:
            continue
        name = {1: "bounce", 5: "pitch"}.get(int(np.argmax(np.abs(v[body_v, k]))))
        if name and name not in out:
            out[name] = (f_hz, -lam.real / abs(lam))
    return out


def run(seconds: float = 30.0, workers: int = 2, seeds=(1, 2, 3)) -> list[str]:
    """Return the printed lines: one per variant."""
    base = read_parameters(ROOT / "model" / "mg500-1130.toml")
    jobs = [(o, seed, seconds) for o in VARIANTS.values() for seed in seeds]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(workers) as pool:
        results = list(pool.map(_one, jobs))
    lines = [
        f"field case, {len(seeds)} seeds x {seconds:g} s each, rk4 62.5 us; field "
        f"{FIELD_MM_S2:.2f} mm/s² (their 7-DOF model 153.06); {time.perf_counter() - t0:.0f} s wall"
    ]
    modes = body_modes(base)
    lines.append(
        "body modes at the field case's operating point (defaults): "
        + ", ".join(f"{n} {f:.1f} Hz (ζ {z:.3f})" for n, (f, z) in sorted(modes.items()))
    )
    for k, (name, overrides) in enumerate(VARIANTS.items()):
        rms = 1000 * np.array([r[0] for r in results[k * len(seeds) : (k + 1) * len(seeds)]])
        low = min(r[1] for r in results[k * len(seeds) : (k + 1) * len(seeds)])
        half = t_half_width(rms)
        omega, _ = body_bounce(with_overrides(base, overrides))
        lines.append(
            f"{name:40s} bounce {omega / (2 * math.pi):5.1f} Hz  body y RMS "
            f"{rms.mean():6.0f} ± {half:4.0f} mm/s²  ratio {rms.mean() / FIELD_MM_S2:4.2f}  "
            f"rear flat min {low / 1000:6.1f} kN (200-Hz record)"
        )
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    print("\n".join(run(a.seconds, a.workers)))


if __name__ == "__main__":
    main()
