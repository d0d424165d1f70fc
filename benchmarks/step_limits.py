"""What limits rk4's step, and whether the fast-route candidates lift it (issue #23, item 2).

For each run: the eigenvalues of the compiled right-hand side's Jacobian, at the static
operating point and at states along an rk4 record (one every 50 ms), each turned into the
largest step at which rk4 stays stable for it (|R(hλ)| ≤ 1, R the rk4 polynomial); printed, the
smallest such step and the coordinates that dominate its mode. A positive real eigenvalue (a
physical instability, e.g. the friction's falling branch) bounds no step and is skipped.

``--massless`` gives the limit of the quasi-static candidate at the operating point: the boots
(and then also the wheels' x and y) massless, the reduced model's eigenvalues those of the
singular-perturbation limit.

``--mass-scaling`` measures the candidate explicit codes use to lift the step: raise the
inertia of the given boot coordinates (never their weight or the friction's bristle mass)
until every mode they carry allows ``--target-us`` at the operating point, then run rk4 at the
largest step dividing the internal sampling interval that the scaled spectrum allows, against
rk4 at 10 µs on the true model (same seed): the largest relative boot-RMS difference over the
channels whose RMS is at least 2 % of the run's largest, and the wall time against the
experiment's own step.

    python -m benchmarks.step_limits [--experiment thesis-l16] [--runs 1 6 11 16] [--seconds 3]
    python -m benchmarks.step_limits --massless --seconds 0.5
    python -m benchmarks.step_limits --mass-scaling y pitch --target-us 125
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import importlib
import math
import time
from pathlib import Path

import numpy as np

from benchmarks._boot_rms import worst_relative_error
from shearer_doe.design import make_plan
from shearer_doe.dynamics.jacobian import jacobians
from shearer_doe.dynamics.kernel import integrate_rk4
from shearer_doe.dynamics.layout import BOOTS, N_Q, N_STATE, V0, boot_q, wheel_q
from shearer_doe.dynamics.preload import static_state
from shearer_doe.dynamics.simulate import BOOT_CHANNELS
from shearer_doe.dynamics.system import build_model
from shearer_doe.io import load_experiment
from shearer_doe.pipeline.simulation_runs import run_setups

ROOT = Path(__file__).resolve().parents[1]
_SIM = importlib.import_module("shearer_doe.dynamics.simulate")
_AXES = {"x": 0, "y": 1, "z": 2, "pitch": 3}


def coordinate_names() -> list[str]:
    """A short name for every state (positions, ``v.`` velocities, ``z.`` bristles)."""
    q = ["body.x", "body.y", "body.z", "body.roll", "body.yaw", "body.pitch"]
    q += [f"{b}.{a}" for b in BOOTS for a in _AXES]
    q += [f"{w}_wheel.{a}" for w in ("front", "rear") for a in ("x", "y", "theta")]
    names = q + [f"v.{n}" for n in q]
    names += [f"z.{b}.{a}" for b in BOOTS for a in "xz"]
    names += [f"z.{b}_flank.{a}" for b in BOOTS[:2] for a in "xy"]
    assert len(names) == N_STATE
    return names


def rk4_step_limit_s(lam: complex) -> float:
    """The largest h with |R(h λ)| ≤ 1 for rk4 (inf for λ that bounds no step).

    A λ on the imaginary axis, or just right of it by the finite differences' noise (|Re λ| <
    1e-6 |λ|), is an undamped oscillation: bounded at 2√2 / |λ|. A λ further right is a
    physical instability, which bounds no step.
    """
    if lam.real >= 0.0:
        if lam.real < 1e-6 * abs(lam) and abs(lam.imag) > 0.0:
            return 2.0 * math.sqrt(2.0) / abs(lam)
        return math.inf

    def stable(h: float) -> bool:
        z = h * lam
        return abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) <= 1.0

    lo, hi = 0.0, 3.0 / abs(lam)
    if stable(hi):
        return math.inf
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def limiting_mode(jac: np.ndarray, names: list[str]) -> tuple[float, str]:
    """The smallest rk4 step limit of ``jac``'s eigenvalues and its mode's two largest states."""
    w, v = np.linalg.eig(jac)
    limits = np.array([rk4_step_limit_s(complex(x)) for x in w])
    k = int(np.argmin(limits))
    top = np.argsort(np.abs(v[:, k]))[::-1][:2]
    kind = "real" if abs(w[k].imag) < 1e-9 * abs(w[k]) else f"{abs(w[k]) / 2 / math.pi:.0f} Hz"
    return float(limits[k]), f"{'/'.join(names[i] for i in top)} ({kind})"


def trajectory_limits(model, y0, dt_s: float, seconds: float, names) -> tuple[np.ndarray, list]:
    """rk4 step limits at states 50 ms apart along an rk4 record at ``dt_s``.

    A record that diverges starts again at half the step (as the experiments' runs do).
    """
    for _ in range(5):
        try:
            return _limits_along(model, y0, dt_s, seconds, names)
        except FloatingPointError:
            dt_s /= 2.0
    raise RuntimeError(f"rk4 diverged down to {dt_s * 1e6:g} µs")


def _limits_along(model, y0, dt_s: float, seconds: float, names) -> tuple[np.ndarray, list]:
    n = round(0.05 / dt_s)
    y, t, limits, modes = y0, 0.0, [], []
    while t < seconds:
        y, _, done = integrate_rk4(model.kernel, y, t0_s=t, dt_s=dt_s, n_steps=n, every=n)
        if done < n:
            raise FloatingPointError
        t += n * dt_s
        h, mode = limiting_mode(jacobians(model.kernel, y, t)[0], names)
        limits.append(h)
        modes.append(mode)
    return np.array(limits), modes


def massless_limit(model, y0, coords: list[int], names) -> tuple[float, str]:
    """rk4's step limit of the model with ``coords`` massless (quasi-static), at ``y0``.

    The singular-perturbation limit of the quasi-static candidate: the generalised eigenvalues
    of (J_f, B), J_f the Jacobian with its acceleration rows times the masses (forces) and B the
    identity with the masses on the velocity rows, zero for ``coords``; the finite ones are the
    reduced model's. Returns the smallest limit and the state that dominates its mode.
    """
    from scipy.linalg import eig

    jac = jacobians(model.kernel, y0, 1.0)[0]
    mass = np.asarray(model.kernel.masses, dtype=float)
    a = jac.copy()
    a[V0 : 2 * N_Q] *= mass[:, None]
    b = np.eye(N_STATE)
    m = mass.copy()
    m[coords] = 0.0
    b[V0 : 2 * N_Q, V0 : 2 * N_Q] = np.diag(m)
    w, v = eig(a, b)
    limits = np.array([rk4_step_limit_s(complex(x)) if np.isfinite(x) else np.inf for x in w])
    k = int(np.argmin(limits))
    kind = "real" if abs(w[k].imag) < 1e-9 * abs(w[k]) else f"{abs(w[k]) / 2 / math.pi:.0f} Hz"
    return float(
        limits[k]
    ), f"{names[int(np.argmax(np.abs(v[:, k])))]} ({kind}, {w[k].real:.3g} 1/s)"


def scaled_inertias(model, y0, coords: list[int], target_s: float) -> np.ndarray:
    """Factors on the generalised masses (1 outside ``coords``) that let rk4 take ``target_s``.

    Raises each listed coordinate's inertia, step by step (at most 1.5x per pass), while a mode
    in which it carries at least 5 % of the kinetic energy (and the listed ones together at least
    30 %) limits rk4 below 1.1 x ``target_s`` at the operating point.
    """
    jac = jacobians(model.kernel, y0, 1.0)[0]
    mass = np.asarray(model.kernel.masses, dtype=float)
    f = np.ones(N_Q)
    for _ in range(60):
        js = jac.copy()
        js[V0 : 2 * N_Q] /= f[:, None]
        w, v = np.linalg.eig(js)
        up = np.ones(N_Q)
        for k, lam in enumerate(w):
            h = rk4_step_limit_s(complex(lam))
            if h >= 1.1 * target_s:
                continue
            e = mass * f * np.abs(v[V0 : 2 * N_Q, k]) ** 2
            if e.sum() == 0.0 or e[coords].sum() < 0.3 * e.sum():
                continue
            for c in coords:
                if e[c] >= 0.05 * e.sum():
                    up[c] = max(up[c], min(1.1 * target_s / h, 1.5))
        if (up == 1.0).all():
            break
        f *= up
    return f


def _boot_rms(setup, settings, factors=None) -> tuple[dict[str, float], float, float]:
    model = build_model(setup.params, duration_s=settings.cap_s + 1.0, seed=setup.seed)
    y0 = static_state(model)  # the true model's operating point
    if factors is not None:
        kernel = model.kernel._replace(masses=np.asarray(model.kernel.masses) * factors)
        model = dataclasses.replace(model, kernel=kernel)
    t0 = time.perf_counter()
    used, rows, *_ = _SIM._fixed_step_with_fallback(model, y0, settings)
    wall = time.perf_counter() - t0
    col = {name: k for k, (name, _) in enumerate(_SIM.CHANNELS)}
    rms = {n: float(np.std(rows[:, col[n]])) for n in BOOT_CHANNELS}
    return rms, wall, _SIM.step_used_s(used)


def _coords(axes: list[str]) -> list[int]:
    """The boots' coordinates on ``axes`` (and the wheels' y when ``y`` is one)."""
    out = [boot_q(i) + _AXES[a] for i in range(len(BOOTS)) for a in axes]
    if "y" in axes:
        out += [wheel_q(j) + 1 for j in range(2)]
    return out


def run(
    experiment: str = "thesis-l16",
    runs=(1, 6, 11, 16),
    seconds: float = 3.0,
    scale_axes=(),
    target_us: float = 125.0,
    massless: bool = True,
):
    """Yield the printed lines."""
    plan = make_plan(load_experiment(ROOT / "experiments" / experiment / "experiment.toml"))
    names = coordinate_names()
    for setup in run_setups(plan, runs=list(runs)):
        s = setup.settings
        model = build_model(setup.params, duration_s=seconds + 2.0, seed=setup.seed)
        y0 = static_state(model)
        h0, mode0 = limiting_mode(jacobians(model.kernel, y0, 1.0)[0], names)
        dt = _SIM.step_used_s(s)
        hs, modes = trajectory_limits(model, y0, min(dt, 0.5 * h0), seconds, names)
        common = collections.Counter(modes).most_common(2)
        yield (
            f"{experiment} run {setup.run}: operating point {h0 * 1e6:.0f} µs ({mode0}); along "
            f"{seconds:g} s: min {hs.min() * 1e6:.0f} µs, median {np.median(hs) * 1e6:.0f} µs; "
            f"most often {'; '.join(f'{m} x{c}' for m, c in common)}"
        )
        if massless:
            boots = [boot_q(i) + k for i in range(len(BOOTS)) for k in range(4)]
            h_b, mode_b = massless_limit(model, y0, boots, names)
            wheels = boots + [wheel_q(j) + k for j in range(2) for k in range(2)]
            h_w, mode_w = massless_limit(model, y0, wheels, names)
            yield (
                f"  quasi-static boots: rk4 limit {h_b * 1e6:.0f} µs ({mode_b}); with the wheels' "
                f"x, y too: {h_w * 1e6:.0f} µs ({mode_w})"
            )
        if not scale_axes:
            continue
        f = scaled_inertias(model, y0, _coords(scale_axes), target_us * 1e-6)
        js = jacobians(model.kernel, y0, 1.0)[0]
        js[V0 : 2 * N_Q] /= f[:, None]
        h_scaled, _ = limiting_mode(js, names)
        interval = 1.0 / (s.fs_out_hz * s.oversample)
        step = interval / math.ceil(interval / min(0.95 * h_scaled, target_us * 1e-6) - 1e-9)
        head, tail = (1.0, 1.0) if s.fs_out_hz > 1000 else (5.0, 5.0)
        base = dataclasses.replace(
            s, duration_s=seconds + head, discard_s=tail, target_rel_se=None, dt_s=1e-5
        )
        ref, wall_ref, _ = _boot_rms(setup, base)
        own, wall_own, h_own = _boot_rms(setup, dataclasses.replace(base, dt_s=s.dt_s))
        fast, wall_fast, h_fast = _boot_rms(setup, dataclasses.replace(base, dt_s=step), f)
        worst, err = worst_relative_error(fast, ref)
        _, err_own = worst_relative_error(own, ref)
        yield (
            f"  mass scaling {'+'.join(scale_axes)}: largest factor {f.max():.2f}, step "
            f"{step * 1e6:.1f} µs asked, {h_fast * 1e6:.1f} µs taken; max |dRMS|/RMS "
            f"{100 * err:.2f} % ({worst}) against rk4 10 µs (the experiment's own step "
            f"{h_own * 1e6:.1f} µs: {100 * err_own:.2f} %); wall {wall_fast:.1f} s against "
            f"{wall_own:.1f} s ({wall_own / wall_fast:.2f}x; reference {wall_ref:.0f} s)"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="thesis-l16")
    ap.add_argument("--runs", type=int, nargs="+", default=[1, 6, 11, 16])
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--mass-scaling", nargs="*", choices=list(_AXES), default=[])
    ap.add_argument("--target-us", type=float, default=125.0)
    ap.add_argument("--massless", action="store_true", help="the quasi-static boots' limit")
    args = ap.parse_args()
    lines = run(
        args.experiment, args.runs, args.seconds, args.mass_scaling, args.target_us, args.massless
    )
    for line in lines:
        print(line, flush=True)


if __name__ == "__main__":
    main()
