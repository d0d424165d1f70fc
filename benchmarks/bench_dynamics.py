"""Simulation speed: the compiled RK4 on the 1:10 default (12 boot channels at 10 kHz) against
a straightforward solve_ivp (LSODA) on the numpy right-hand side of the same equations.

The numpy baseline is timed on a short window and reported per simulated second (running it
for the full 10 s would take hours); both figures come from this run.
"""

from __future__ import annotations

import time

from scipy.integrate import solve_ivp

from shearer_doe.dynamics import load_parameters, scale_parameters
from shearer_doe.dynamics.simulate import SimSettings, simulate
from shearer_doe.dynamics.system import build_model, initial_state, rhs

SIM_S = 10.0
BASE_S = 0.01


def run() -> list[str]:
    """Return the printed lines of this benchmark."""
    params = scale_parameters(load_parameters({}))[0]
    simulate(params, SimSettings(duration_s=0.05, discard_s=0.0, fs_out_hz=10_000.0))  # compile
    t0 = time.perf_counter()
    r = simulate(params, SimSettings(duration_s=SIM_S, discard_s=2.0, fs_out_hz=10_000.0))
    fast = time.perf_counter() - t0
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
    base_per_s = (time.perf_counter() - t0) / BASE_S
    n = len(r.channels["front_guide_x"])
    return [
        f"rk4, 1:10 model, {SIM_S:g} s simulated, 12 boot channels at 10 kHz ({n} samples): "
        f"{fast:.1f} s wall, real-time factor {SIM_S / fast:.2f} (target >= 10)",
        f"numpy rhs + solve_ivp LSODA: {base_per_s:.0f} s wall per simulated s; "
        f"rk4 / baseline ratio {fast / (base_per_s * SIM_S):.4f}",
        f"thesis L16 (16 runs x {SIM_S:g} s) on 2 workers, estimated: {16 * fast / 2:.0f} s "
        "(target < 60 s)",
    ]
