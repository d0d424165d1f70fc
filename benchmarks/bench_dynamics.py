"""Simulation speed on the 1:10 model at the prototype's excitation (12 boot channels at
10 kHz): the compiled RK4 (default) and ETDRK4 integrators against a straightforward
solve_ivp (LSODA) on the numpy right-hand side of the same equations; then the whole thesis
L16 (16 runs x 10 s, with its own integrator settings) end to end through ``simulate`` on the
machine's cores.

The numpy baseline is timed on a short window and reported per simulated second (running it
for the full 10 s would take hours); every figure comes from this run.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from scipy.integrate import solve_ivp

from shearer_doe.dynamics import load_parameters, scale_parameters, with_overrides
from shearer_doe.dynamics.simulate import SimSettings, simulate
from shearer_doe.dynamics.system import build_model, initial_state, rhs
from shearer_doe.simulation_runs import simulate_experiment

SIM_S = 10.0
BASE_S = 0.01
ETD_DT_S = 1.25e-5  # etd4's step for the y/z channels (x under heavy stick-slip: 6.25 µs)
L16 = Path(__file__).resolve().parents[1] / "experiments" / "thesis-l16" / "experiment.toml"


def _timed(params, **kw) -> tuple[float, int]:
    s = SimSettings(duration_s=SIM_S, discard_s=2.0, fs_out_hz=10_000.0, **kw)
    t0 = time.perf_counter()
    r = simulate(params, s)
    return time.perf_counter() - t0, len(r.channels["front_guide_x"])


def _baseline_per_simulated_s(params) -> float:
    m = build_model(params, duration_s=BASE_S, seed=0)
    t0 = time.perf_counter()
    solve_ivp(
        rhs,
        (0, BASE_S),
        initial_state(m),
        method="LSODA",
        args=(m,),
        rtol=1e-5,
        atol=1e-9,
        max_step=2e-4,
    )
    return (time.perf_counter() - t0) / BASE_S


def _thesis_l16_s() -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        res = simulate_experiment(L16, out, duration_s=SIM_S, progress=False)
        wall = time.perf_counter() - t0
    if res["failed"]:
        raise RuntimeError(f"thesis L16 runs failed: {res['failed']}")
    return wall


def run() -> list[str]:
    """Return the printed lines of this benchmark."""
    # the prototype's excitation, as in the experiment files: the Cauchy-scaled drum loads
    # (scale 1) tip the 1:10 body over within 0.3 s
    prototype = {"excitation.front_drum_load_scale": 0.1, "excitation.rear_drum_load_scale": 0.1}
    params = with_overrides(scale_parameters(load_parameters({}))[0], prototype)
    for method in ("etd4", "rk4"):  # compile outside the timings
        simulate(params, SimSettings(duration_s=0.05, discard_s=0.0, method=method))
    rk4, n = _timed(params)
    etd, _ = _timed(params, method="etd4", dt_s=ETD_DT_S)
    base = _baseline_per_simulated_s(params) * SIM_S
    l16 = _thesis_l16_s()
    default = SimSettings()
    return [
        f"1:10 model, {SIM_S:g} s simulated, 12 boot channels at 10 kHz ({n} samples each)",
        f"{default.method} (dt {default.dt_s * 1e6:g} µs, default): {rk4:.1f} s wall, "
        f"real-time factor {SIM_S / rk4:.2f} (target >= 10)",
        f"etd4 (dt {ETD_DT_S * 1e6:g} µs): {etd:.1f} s wall, real-time factor "
        f"{SIM_S / etd:.2f}; etd4 / rk4 ratio {etd / rk4:.3f}",
        f"numpy rhs + solve_ivp LSODA: {base / SIM_S:.0f} s wall per simulated s; "
        f"rk4 / baseline ratio {rk4 / base:.5f}",
        f"thesis L16 (16 runs x {SIM_S:g} s) through simulate on {os.cpu_count()} workers: "
        f"{l16:.0f} s wall (target < 60 s)",
    ]
