"""What limits the step: a linearly implicit (Rosenbrock) step against rk4 (issue #11).

The boot-local modes (2-4 kHz at 1:10) set rk4's step. An L-stable method can step over them;
this measures whether the boot RMS survives that. ROS2 (Verwer et al. 1999, a W-method:
second order for any Jacobian, L-stable for the exact one),

    (I - γ h J) k1 = f(t, y),   (I - γ h J) k2 = f(t + h, y + h k1) - 2 k1,
    y+ = y + h (3/2 k1 + 1/2 k2),   γ = 1 + 1/√2,

with J the compiled finite-difference Jacobian refreshed every ``--refresh`` steps, against rk4
at 25 µs on thesis-L16 runs (same seed, so one realisation integrated two ways). Printed:
each step's largest relative boot-RMS deviation and the wall time against rk4's.

    python -m benchmarks.implicit_step [--seconds 4] [--steps-us 10 25 50 100] [--refresh 20]
"""

from __future__ import annotations

import argparse
import importlib
import math
import time
from pathlib import Path

import numpy as np
from numba import njit

from shearer_doe.design import make_plan
from shearer_doe.dynamics import SimSettings, simulate
from shearer_doe.dynamics.jacobian import FD_STEP, _fd_jacobians
from shearer_doe.dynamics.kernel import _record, rhs
from shearer_doe.dynamics.layout import BOOTS, N_DIAG, N_RECORD
from shearer_doe.io import load_experiment
from shearer_doe.pipeline.simulation_runs import run_setups

ROOT = Path(__file__).resolve().parents[1]
NAMES = [f"{b}_{a}" for b in BOOTS for a in "xyz"]
GAMMA = 1.0 + 1.0 / math.sqrt(2.0)
_SIM = importlib.import_module("shearer_doe.dynamics.simulate")


@njit(cache=True, nogil=True)
def _lu(a, piv):  # pragma: no cover - compiled
    """In-place LU with partial pivoting (Doolittle)."""
    n = a.shape[0]
    for k in range(n):
        p, big = k, abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big, p = abs(a[i, k]), i
        piv[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
            f = a[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]


@njit(cache=True, nogil=True)
def _solve(a, piv, b):  # pragma: no cover - compiled
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@njit(cache=True, nogil=True)
def _ros2(m, y0, t0, dt, n_steps, every, rec, refresh, step):  # pragma: no cover - compiled
    y = y0.copy()
    n = y.size
    k1, k2, tmp = np.empty(n), np.empty(n), np.empty(n)
    diag = np.zeros(N_DIAG)
    w, piv = np.empty((n, n)), np.empty(n, np.int64)
    jac, djac = np.empty((n, n)), np.empty((N_DIAG, n))
    row = 0
    for s in range(n_steps):
        t = t0 + s * dt
        if s % refresh == 0:
            _fd_jacobians(m, y, t, step, jac, djac)
            for i in range(n):
                for j in range(n):
                    w[i, j] = -GAMMA * dt * jac[i, j]
                w[i, i] += 1.0
            _lu(w, piv)
        rhs(t, y, m, k1, diag)
        if s % every == 0 and row < rec.shape[0]:
            _record(row, y, k1, diag, rec)
            row += 1
        _solve(w, piv, k1)
        for k in range(n):
            tmp[k] = y[k] + dt * k1[k]
        rhs(t + dt, tmp, m, k2, diag)
        for k in range(n):
            k2[k] -= 2.0 * k1[k]
        _solve(w, piv, k2)
        finite = True
        for k in range(n):
            y[k] += dt * (1.5 * k1[k] + 0.5 * k2[k])
            finite = finite and math.isfinite(y[k])
        if not finite:
            return y, s
    return y, n_steps


def _ros2_stepper(refresh: int):
    """A drop-in for ``integrate_rk4`` that steps with ROS2."""

    def step(m, y0, *, t0_s, dt_s, n_steps, every):
        rec = np.zeros((-(-n_steps // every), N_RECORD))
        y, done = _ros2(
            m, np.asarray(y0, float), float(t0_s), float(dt_s), int(n_steps), int(every),
            rec, int(refresh), FD_STEP,
        )  # fmt: skip
        return y, rec, int(done)

    return step


def _run(setup, dt_s: float, settings: dict, stepper) -> tuple[dict, float]:
    original = _SIM.integrate_rk4
    _SIM.integrate_rk4 = stepper or original
    try:
        t0 = time.perf_counter()
        res = simulate(setup.params, SimSettings(dt_s=dt_s, **settings), seed=setup.seed)
        return {k: float(np.std(res.channels[k])) for k in NAMES}, time.perf_counter() - t0
    finally:
        _SIM.integrate_rk4 = original


def run(
    seconds: float = 4.0,
    runs=(1, 11),
    steps_us=(10.0, 25.0, 50.0, 100.0),
    refresh: int = 20,
):
    """Yield one line per L16 run and step: ROS2's boot-RMS deviation from rk4 at 25 µs."""
    plan = make_plan(load_experiment(ROOT / "experiments" / "thesis-l16" / "experiment.toml"))
    settings = dict(duration_s=seconds + 1.0, discard_s=1.0, fs_out_hz=2000.0)
    stepper = _ros2_stepper(refresh)
    for setup in run_setups(plan, runs=list(runs)):
        _run(setup, 1e-4, dict(settings, duration_s=1.2), stepper)  # compile
        ref, wall_ref = _run(setup, 25e-6, settings, None)
        yield f"L16 run {setup.run}: rk4 25 us reference, {wall_ref:.2f} s wall"
        for dt in steps_us:
            rms, wall = _run(setup, dt * 1e-6, settings, stepper)
            rel = {k: abs(rms[k] / ref[k] - 1) for k in NAMES}
            worst = max(rel, key=rel.get)
            yield (
                f"  ros2 {dt:5.1f} us (J every {refresh} steps): max |dRMS|/RMS "
                f"{100 * rel[worst]:7.2f} % ({worst}), wall ratio to rk4 25 us "
                f"{wall / wall_ref:5.2f}"
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--runs", type=int, nargs="+", default=[1, 11])
    ap.add_argument("--steps-us", type=float, nargs="+", default=[10.0, 25.0, 50.0, 100.0])
    ap.add_argument("--refresh", type=int, default=20, help="steps between Jacobians")
    args = ap.parse_args()
    for line in run(args.seconds, args.runs, args.steps_us, args.refresh):
        print(line, flush=True)


if __name__ == "__main__":
    main()
