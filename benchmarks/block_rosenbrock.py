"""An L-stable W-method over the boots' local blocks against rk4 (issue #23, item 2's candidates).

ROS34PW2 (Rang & Angermann 2005: four stages, order 3 for any Jacobian, L-stable for the exact
one), with the Jacobian restricted to each boot's own block — a guiding boot with its drive
wheel and its bristles (18 states), a flat boot with its bristles (10) — by forward differences
of the compiled right-hand side, the same local state perturbed in every block at once (18
right-hand sides per Jacobian; the two wheels' angles, which the drive torque couples, in
different groups), refreshed every ``--refresh`` steps (``--refresh 1``: at every step); the
body's states are stepped explicitly (the rest of the Jacobian has eigenvalues of at most ~470
1/s at the full-scale operating point). The accelerations are recorded as rk4's are (Δv/Δt over
each internal sample). Printed, per run and step: the step taken (a run that diverges restarts
at half the step, as rk4's do), the largest relative boot-RMS difference against rk4 at 10 µs
(same seed, channels with at least 2 % of the run's largest RMS) and the wall time against rk4
at the experiment's own step.

    python -m benchmarks.block_rosenbrock [--experiment thesis-l16-full] [--runs 1 11]
        [--seconds 6] [--steps-us 178.6 156.25 125] [--refresh 5]
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import math
import time
from pathlib import Path

import numpy as np
from numba import njit

from benchmarks._boot_rms import worst_relative_error
from benchmarks.implicit_step import _lu, _solve
from shearer_doe.design import make_plan
from shearer_doe.dynamics import simulate
from shearer_doe.dynamics.jacobian import FD_STEP
from shearer_doe.dynamics.kernel import _record, initial_velocities, rhs
from shearer_doe.dynamics.layout import (
    N_DIAG,
    N_RECORD,
    V0,
    Z_FLANK,
    Z_TOP,
    boot_q,
    wheel_q,
)
from shearer_doe.dynamics.simulate import BOOT_CHANNELS
from shearer_doe.io import load_experiment
from shearer_doe.pipeline.simulation_runs import run_setups

ROOT = Path(__file__).resolve().parents[1]
_SIM = importlib.import_module("shearer_doe.dynamics.simulate")
GAMMA = 0.435866521508459
ALPHA = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [0.87173304301691801, 0.0, 0.0, 0.0],
        [0.84457060015369423, -0.11299064236484185, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]
)
GAMMAS = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [-0.87173304301691801, 0.0, 0.0, 0.0],
        [-0.90338057013044082, 0.054180672388095326, 0.0, 0.0],
        [0.24212380706095346, -1.2232505839045147, 0.54526025533510214, 0.0],
    ]
)
WEIGHTS = np.array([0.24212380706095346, -1.2232505839045147, 1.5452602553351020, GAMMA])


def boot_blocks() -> tuple[np.ndarray, np.ndarray]:
    """The state indices of each boot's block (4, 18; -1 padded) and the blocks' sizes."""
    out, size = -np.ones((4, 18), dtype=np.int64), np.zeros(4, dtype=np.int64)
    for i in range(4):
        q = [boot_q(i) + k for k in range(4)]
        if i == 0:
            q += [wheel_q(i) + k for k in range(3)]
        elif i == 1:  # the rear wheel first: its θ is not perturbed with the front wheel's
            q = [wheel_q(i) + k for k in range(3)] + q  # (the drive torque sees their mean)
        idx = q + [V0 + k for k in q] + [Z_TOP + 2 * i, Z_TOP + 2 * i + 1]
        if i < 2:
            idx += [Z_FLANK + 2 * i, Z_FLANK + 2 * i + 1]
        out[i, : len(idx)], size[i] = idx, len(idx)
    return out, size


@njit(cache=True, nogil=True)
def _block_jacobian(m, y, t, f0, blk, size, eps, jac, diag):  # pragma: no cover - compiled
    yy, fp = y.copy(), np.empty(y.size)
    for col in range(blk.shape[1]):
        for b in range(blk.shape[0]):
            if col < size[b]:
                yy[blk[b, col]] = y[blk[b, col]] + eps[blk[b, col]]
        rhs(t, yy, m, fp, diag)
        for b in range(blk.shape[0]):
            if col < size[b]:
                c = blk[b, col]
                for r in range(size[b]):
                    jac[b, r, col] = (fp[blk[b, r]] - f0[blk[b, r]]) / eps[c]
                yy[c] = y[c]


@njit(cache=True, nogil=True)
def _ros34pw2(m, y0, t0, dt, n_steps, every, rec, v_prev, blk, size, refresh, eps, al, ga, we):
    n, nb, mb = y0.size, blk.shape[0], blk.shape[1]  # pragma: no cover - compiled
    y = y0.copy()
    jac, w = np.zeros((nb, mb, mb)), np.zeros((nb, mb, mb))
    piv = np.zeros((nb, mb), dtype=np.int64)
    k, u, f, gk = np.zeros((4, n)), np.empty(n), np.empty(n), np.empty(n)
    diag, vec = np.zeros(N_DIAG), np.empty(mb)
    c = np.array([al[s].sum() for s in range(4)])
    row, interval = 0, every * dt
    for s in range(n_steps):
        t = t0 + s * dt
        rhs(t, y, m, f, diag)
        if s % every == 0 and row < rec.shape[0]:
            _record(row, y, diag, rec, v_prev, interval)
            row += 1
        if s % refresh == 0:
            _block_jacobian(m, y, t, f, blk, size, eps, jac, diag)
            for b in range(nb):
                for i in range(size[b]):
                    for j in range(size[b]):
                        w[b, i, j] = -GAMMA * dt * jac[b, i, j]
                    w[b, i, i] += 1.0
                _lu(w[b, : size[b], : size[b]], piv[b, : size[b]])
        for st in range(4):
            if st > 0:
                for q in range(n):
                    acc = y[q]
                    for j in range(st):
                        acc += al[st, j] * k[j, q]
                    u[q] = acc
                rhs(t + c[st] * dt, u, m, f, diag)
            for q in range(n):
                k[st, q] = dt * f[q]
                acc = 0.0
                for j in range(st):
                    acc += ga[st, j] * k[j, q]
                gk[q] = acc
            for b in range(nb):  # (I - γ h J_b) k = h f + h J_b Σ γ_ij k_j, block by block
                sz = size[b]
                if st > 0:
                    for r in range(sz):
                        acc = 0.0
                        for cc in range(sz):
                            acc += jac[b, r, cc] * gk[blk[b, cc]]
                        k[st, blk[b, r]] += dt * acc
                for r in range(sz):
                    vec[r] = k[st, blk[b, r]]
                _solve(w[b, :sz, :sz], piv[b, :sz], vec[:sz])
                for r in range(sz):
                    k[st, blk[b, r]] = vec[r]
        finite = True
        for q in range(n):
            y[q] += we[0] * k[0, q] + we[1] * k[1, q] + we[2] * k[2, q] + we[3] * k[3, q]
            finite = finite and math.isfinite(y[q])
        if not finite:
            return y, s
    return y, n_steps


def stepper(refresh: int):
    """A drop-in for ``integrate_rk4`` that steps with the block ROS34PW2."""
    blk, size = boot_blocks()

    def step(m, y0, *, t0_s, dt_s, n_steps, every, v_prev=None):
        rec = np.zeros((-(-n_steps // every), N_RECORD))
        if v_prev is None:
            v_prev = initial_velocities(m, t0_s, y0, every * dt_s)
        y, done = _ros34pw2(
            m, np.asarray(y0, float), float(t0_s), float(dt_s), int(n_steps), int(every), rec,
            v_prev, blk, size, int(refresh), FD_STEP, ALPHA, GAMMAS, WEIGHTS,
        )  # fmt: skip
        return y, rec, int(done)

    return step


def _boot_rms(setup, settings, step=None) -> tuple[dict[str, float], float, float]:
    original = _SIM.integrate_rk4
    _SIM.integrate_rk4 = step or original
    try:
        t0 = time.perf_counter()
        res = simulate(setup.params, settings, seed=setup.seed)
        wall = time.perf_counter() - t0
    finally:
        _SIM.integrate_rk4 = original
    return (
        {k: float(np.std(res.channels[k])) for k in BOOT_CHANNELS},
        wall,
        float(res.settings["dt_s"]),
    )


def run(
    experiment: str = "thesis-l16-full",
    runs=(1, 11),
    seconds: float = 6.0,
    steps_us=(178.6, 156.25, 125.0),
    refresh: int = 5,
):
    """Yield the printed lines."""
    plan = make_plan(load_experiment(ROOT / "experiments" / experiment / "experiment.toml"))
    step = stepper(refresh)
    for setup in run_setups(plan, runs=list(runs)):
        s = setup.settings
        head = 1.0 if s.fs_out_hz > 1000 else 5.0
        base = dataclasses.replace(
            s, duration_s=seconds + head, discard_s=head, target_rel_se=None, dt_s=1e-5
        )
        _boot_rms(setup, dataclasses.replace(base, duration_s=head + 0.2), step)  # compile
        ref, wall_ref, _ = _boot_rms(setup, base)
        own, wall_own, h_own = _boot_rms(setup, dataclasses.replace(base, dt_s=s.dt_s))
        _, err_own = worst_relative_error(own, ref)
        yield (
            f"{experiment} run {setup.run}: rk4 10 µs {wall_ref:.1f} s; rk4 {h_own * 1e6:.1f} µs "
            f"{wall_own:.2f} s, max |dRMS|/RMS {100 * err_own:.2f} %"
        )
        for h in steps_us:
            rms, wall, used = _boot_rms(setup, dataclasses.replace(base, dt_s=h * 1e-6), step)
            worst, err = worst_relative_error(rms, ref)
            yield (
                f"  ros34pw2 asked {h:g} µs, took {used * 1e6:.1f} µs (J every {refresh}): "
                f"max |dRMS|/RMS {100 * err:.2f} % ({worst}); wall {wall:.2f} s, "
                f"{wall_own / wall:.2f}x rk4's"
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="thesis-l16-full")
    ap.add_argument("--runs", type=int, nargs="+", default=[1, 11])
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--steps-us", type=float, nargs="+", default=[178.6, 156.25, 125.0])
    ap.add_argument("--refresh", type=int, default=5)
    args = ap.parse_args()
    for line in run(args.experiment, args.runs, args.seconds, args.steps_us, args.refresh):
        print(line, flush=True)


if __name__ == "__main__":
    main()
